/*
 * catacal-planar: calibrate the catadioptric camera from many views of a planar board
 * (a corner file, catacal/corners.h), with per-view outlier rejection and, on request,
 * leave-one-view-out prediction errors (catacal/planar.h).
 *
 * A tool of its own rather than an option block of catacal-calib: catacal-calib's input is
 * one image of the cylinder and its stages (detection, the cylinder solver, the
 * validation of one image, the acceptance rules) have no planar counterpart; this one
 * reads corners and writes the same *.params, so every later tool takes its output.
 *
 * With --cylinder IMAGE (or --cylinder-points FILE) one cylinder image of the same camera
 * joins the views in one fit (catacal_planar_joint_run()): here rather than in
 * catacal-calib because the views are what the cylinder lacks (the lens), and the board
 * corners stay the main input; the *.params then also holds the cylinder's pose.
 */
#include <getopt.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "catacal.h"
#include "catacal/corners.h"
#include "tool.h"
#include "tool_status.h"

struct config {
	const char *input;
	const char *cyl_image;  /* --cylinder */
	const char *cyl_points; /* --cylinder-points */
	const char *pattern;    /* -p */
	const char *output; /* -o *.params */
	const char *json;   /* --json, "-" stdout */
	int lovo;
	int quiet;
	struct catacal_planar_options po;
	struct catacal_planar_joint_options jo;
};

struct result {
	const struct config *cfg;
	struct catacal_corner_set set;
	struct catacal_planar_obs *obs;
	int n;
	struct catacal_planar_view *views;
	struct catacal_model model;
	struct catacal_planar_report rep;
	double *lovo;      /* nviews, or NULL */
	int lovo_failed;
	/* the joint fit with a cylinder */
	int joint;
	struct catacal_point *pts;
	int npts;
	struct catacal_planar_joint_report jrep;
	struct catacal_planar_joint_alone alone;
};

static void usage(void)
{
	printf("Usage: %s [OPTIONS] CORNERS\n"
	       "Calibrate the camera from the board corners of many views (a *.corners file)\n"
	       "with the hyperbolic model, the pixel aspect and the camera lens.\n\n"
	       "  -o, --output FILE      the calibration (*.params, pose fields 0; \"-\": stdout)\n"
	       "  -j, --json FILE        the result as JSON (catacal_planar 1; \"-\": stdout):\n"
	       "                         intrinsics with covariance, every view's pose, RMS and\n"
	       "                         status; also on failure (exit status, code, stage)\n"
	       "  -l, --lovo             leave-one-view-out: calibrate without each view, fit\n"
	       "                         its pose on those intrinsics, report its RMS\n"
	       "      --no-aspect        hold the pixel aspect at 1\n"
	       "      --no-radial        hold the lens's k1, k2 at 0\n"
	       "      --k1-only          fit the lens's k1, hold k2 at 0\n"
	       "      --tangential       also fit the lens's p1, p2\n"
	       "      --reject-ratio R   drop the worst view while its RMS exceeds R times the\n"
	       "                         median view RMS (> 1; 0: never; default 3)\n"
	       "      --min-views N      fewest views kept (default 3)\n"
	       "      --max-iter N       LM iterations per fit (default 200)\n"
	       "      --cylinder IMAGE   one image of the cylindrical pattern seen by the SAME\n"
	       "                         camera: one joint fit (the cylinder pins the mirror,\n"
	       "                         the views the lens); the output then has its pose\n"
	       "      --cylinder-points FILE  its correspondences instead (catacal-detect -o)\n"
	       "  -p, --pattern FILE     the cylinder's pattern (default: the paper's; no glass\n"
	       "                         wall)\n"
	       "      --fit-tilt         fit the cylinder's tilts too\n"
	       "  -q, --quiet            no summary\n"
	       "  -h, --help             this help\n"
	       "  -V, --version          version\n\n"
	       "The centre needs no prior: it is found from the corners alone (DESIGN.md 7).\n"
	       TOOL_EXIT_HELP,
	       tool_name());
}

enum { O_NO_ASPECT = 256, O_NO_RADIAL, O_TANGENTIAL, O_REJECT, O_MIN_VIEWS, O_MAX_ITER,
       O_CYL, O_CYL_POINTS, O_FIT_TILT, O_K1_ONLY };

static void parse_config(int argc, char **argv, struct config *c)
{
	static const struct option longopts[] = {
		{"output", required_argument, NULL, 'o'},
		{"json", required_argument, NULL, 'j'},
		{"lovo", no_argument, NULL, 'l'},
		{"no-aspect", no_argument, NULL, O_NO_ASPECT},
		{"no-radial", no_argument, NULL, O_NO_RADIAL},
		{"k1-only", no_argument, NULL, O_K1_ONLY},
		{"tangential", no_argument, NULL, O_TANGENTIAL},
		{"reject-ratio", required_argument, NULL, O_REJECT},
		{"min-views", required_argument, NULL, O_MIN_VIEWS},
		{"max-iter", required_argument, NULL, O_MAX_ITER},
		{"cylinder", required_argument, NULL, O_CYL},
		{"cylinder-points", required_argument, NULL, O_CYL_POINTS},
		{"pattern", required_argument, NULL, 'p'},
		{"fit-tilt", no_argument, NULL, O_FIT_TILT},
		{"quiet", no_argument, NULL, 'q'},
		{"help", no_argument, NULL, 'h'},
		{"version", no_argument, NULL, 'V'},
		{NULL, 0, NULL, 0}};
	int ch;

	memset(c, 0, sizeof *c);
	catacal_planar_options_default(&c->po);
	catacal_planar_joint_options_default(&c->jo);
	tool_json_prescan(argc, argv, "catacal_planar", 1);
	tool_json_stage("usage");
	while ((ch = getopt_long(argc, argv, "o:j:lp:qhV", longopts, NULL)) != -1) {
		switch (ch) {
		case 'o': c->output = optarg; break;
		case 'j': c->json = optarg; break;
		case 'l': c->lovo = 1; break;
		case O_NO_ASPECT: c->po.fit_aspect = 0; break;
		case O_NO_RADIAL: c->po.fit_radial = 0; break;
		case O_K1_ONLY: c->po.fit_radial = CATACAL_PLANAR_RADIAL_K1; break;
		case O_TANGENTIAL: c->po.fit_tangential = 1; break;
		case O_REJECT:
			c->po.reject_ratio = tool_parse_double("--reject-ratio", optarg);
			if (!(c->po.reject_ratio == 0.0 || c->po.reject_ratio > 1.0))
				tool_fail(TOOL_EXIT_USAGE, "--reject-ratio %s: expected 0 or > 1", optarg);
			break;
		case O_MIN_VIEWS:
			c->po.min_views = tool_parse_int("--min-views", optarg, 2,
			                                 CATACAL_PLANAR_MAX_VIEWS);
			break;
		case O_MAX_ITER:
			c->po.lm_max_iter = tool_parse_int("--max-iter", optarg, 1, 10000);
			break;
		case O_CYL: c->cyl_image = optarg; break;
		case O_CYL_POINTS: c->cyl_points = optarg; break;
		case 'p': c->pattern = optarg; break;
		case O_FIT_TILT: c->jo.fit_tilt = 1; break;
		case 'q': c->quiet = 1; break;
		case 'h': usage(); exit(TOOL_EXIT_OK);
		case 'V': tool_version();
		default: fprintf(stderr, "Try '%s --help'.\n", tool_name()); exit(TOOL_EXIT_USAGE);
		}
	}
	if (optind != argc - 1)
		tool_fail(TOOL_EXIT_USAGE, "expected one corner file (try --help)");
	c->input = argv[optind];
	if (c->cyl_image && c->cyl_points)
		tool_fail(TOOL_EXIT_USAGE, "--cylinder and --cylinder-points: give one");
	if ((c->pattern || c->jo.fit_tilt) && !c->cyl_image && !c->cyl_points)
		tool_fail(TOOL_EXIT_USAGE, "--pattern and --fit-tilt need --cylinder or --cylinder-points");
	if (c->lovo && (c->cyl_image || c->cyl_points))
		tool_fail(TOOL_EXIT_USAGE, "--lovo is for the views alone (not with a cylinder)");
	if (tool_is_std(c->input) + tool_is_std(c->cyl_image) + tool_is_std(c->cyl_points) +
	        tool_is_std(c->pattern) > 1)
		tool_fail(TOOL_EXIT_USAGE, "only one input can be '-' (stdin)");
	c->jo.planar = c->po;
	c->jo.planar.init = 0;
	if (tool_is_std(c->output) + tool_is_std(c->json) > 1)
		tool_fail(TOOL_EXIT_USAGE, "only one output can be '-' (stdout)");
	if (tool_is_std(c->json))
		tool_claim_stdout("--json");
	if (c->json) /* from here a failure writes its JSON there too */
		tool_json_target(c->json, "catacal_planar", 1);
	tool_json_stage("input");
}

static const char *status_name(int s)
{
	switch (s) {
	case CATACAL_PLANAR_VIEW_USED: return "used";
	case CATACAL_PLANAR_VIEW_DISABLED: return "disabled";
	case CATACAL_PLANAR_VIEW_FEW: return "too few corners";
	case CATACAL_PLANAR_VIEW_REJECTED: return "rejected";
	default: return "unknown";
	}
}

/* median, max and RMS of the non-negative entries */
static void stats(const double *x, int n, double *med, double *max, double *rms, int *cnt)
{
	double *tmp = malloc((size_t)(n > 0 ? n : 1) * sizeof *tmp), ss = 0.0;
	int i, k = 0, a, b;

	if (!tmp)
		tool_die("out of memory");
	*max = 0.0;
	for (i = 0; i < n; i++)
		if (x[i] >= 0.0) {
			tmp[k++] = x[i];
			ss += x[i] * x[i];
			*max = x[i] > *max ? x[i] : *max;
		}
	for (a = 1; a < k; a++)
		for (b = a; b > 0 && tmp[b - 1] > tmp[b]; b--) {
			double t = tmp[b];

			tmp[b] = tmp[b - 1];
			tmp[b - 1] = t;
		}
	*med = k ? (k % 2 ? tmp[k / 2] : 0.5 * (tmp[k / 2 - 1] + tmp[k / 2])) : -1.0;
	*rms = k ? sqrt(ss / k) : -1.0;
	*cnt = k;
	free(tmp);
}

static void model_json(FILE *f, const struct catacal_model *m)
{
	fprintf(f, "{\"u0_px\": ");
	tool_json_num(f, m->u0);
	fprintf(f, ", \"v0_px\": ");
	tool_json_num(f, m->v0);
	fprintf(f, ", \"k\": ");
	tool_json_num(f, m->k);
	fprintf(f, ", \"alpha_px\": ");
	tool_json_num(f, m->alpha);
	fprintf(f, ", \"aspect\": ");
	tool_json_num(f, m->aspect);
	fprintf(f, ", \"lens\": [");
	tool_json_num(f, m->lens[0]);
	fprintf(f, ", ");
	tool_json_num(f, m->lens[1]);
	fprintf(f, ", ");
	tool_json_num(f, m->lens[2]);
	fprintf(f, ", ");
	tool_json_num(f, m->lens[3]);
	fprintf(f, "]}");
}

/* the joint fit's own members: the cylinder, the weights, the separate fits */
static void joint_json(FILE *f, const struct result *r)
{
	const struct catacal_planar_joint_report *j = &r->jrep;
	const struct catacal_model *m = &r->model;
	int i;

	fprintf(f, "  \"joint\": {\"cylinder\": ");
	tool_json_str(f, r->cfg->cyl_image ? r->cfg->cyl_image : r->cfg->cyl_points);
	fprintf(f, ", \"cylinder_points\": %d, \"fit_tilt\": %s, \"start\": \"%s\",\n", j->cyl_points,
	        r->cfg->jo.fit_tilt ? "true" : "false", r->alone.start ? "cylinder" : "planar");
	fprintf(f, "    \"board_rms_px\": ");
	tool_json_num(f, j->board_rms_px);
	fprintf(f, ", \"cylinder_rms_px\": ");
	tool_json_num(f, j->cyl_rms_px);
	fprintf(f, ", \"sigma_board_px\": ");
	tool_json_num(f, j->sigma_board_px);
	fprintf(f, ", \"sigma_cylinder_px\": ");
	tool_json_num(f, j->sigma_cyl_px);
	fprintf(f, ", \"sigma_rounds\": %d, \"chi2\": ", j->sigma_rounds);
	tool_json_num(f, j->chi2);
	fprintf(f, ",\n    \"cylinder_pose\": {\"dx_mm\": ");
	tool_json_num(f, m->dx);
	fprintf(f, ", \"dy_mm\": ");
	tool_json_num(f, m->dy);
	fprintf(f, ", \"dz_mm\": ");
	tool_json_num(f, m->dz);
	fprintf(f, ", \"psi_rad\": ");
	tool_json_num(f, m->psi);
	fprintf(f, ", \"tilt_x_rad\": ");
	tool_json_num(f, m->tilt_x);
	fprintf(f, ", \"tilt_y_rad\": ");
	tool_json_num(f, m->tilt_y);
	fprintf(f, "},\n    \"cylinder_pose_sd\": [");
	for (i = 0; i < 6; i++)
		fprintf(f, "%s", i ? ", " : ""), tool_json_num(f, j->cyl_sd[i]);
	fprintf(f, "],\n    \"cylinder_alone\": ");
	model_json(f, &r->alone.cylinder);
	fprintf(f, ",\n    \"cylinder_alone_sigma_px\": ");
	tool_json_num(f, r->alone.cyl_sigma_px);
	fprintf(f, ",\n    \"planar_alone_code\": %d", r->alone.planar_rc);
	if (r->alone.planar_rc == CATACAL_OK) {
		fprintf(f, ",\n    \"planar_alone\": ");
		model_json(f, &r->alone.planar);
	}
	fprintf(f, "},\n");
}

static void report_json(FILE *f, const struct result *r)
{
	static const char *const names[CATACAL_PLANAR_NINTR] = {
		"u0_px", "v0_px", "xi", "gamma_px", "aspect", "k1_unified", "k2_unified", "p1_unified",
		"p2_unified"};
	const struct catacal_model *m = &r->model;
	const struct catacal_planar_report *p = &r->rep;
	double xi, gamma;
	int i, j, v;

	catacal_model_to_unified(m, &xi, &gamma);
	tool_json_head(f, 1);
	fprintf(f, ",\n  \"input\": ");
	tool_json_str(f, r->cfg->input);
	fprintf(f, ",\n  \"image_width\": %d,\n  \"image_height\": %d,\n", r->set.width,
	        r->set.height);
	fprintf(f, "  \"board\": {\"cols\": %d, \"rows\": %d, \"square_mm\": %.17g},\n", r->set.cols,
	        r->set.rows, r->set.square_mm);
	fprintf(f, "  \"options\": {\"fit_aspect\": %d, \"fit_radial\": %d, \"fit_tangential\": %d, "
	           "\"reject_ratio\": %.17g, \"min_views\": %d},\n",
	        r->cfg->po.fit_aspect, r->cfg->po.fit_radial, r->cfg->po.fit_tangential,
	        r->cfg->po.reject_ratio, r->cfg->po.min_views);
	fprintf(f, "  \"model\": {\"u0_px\": %.17g, \"v0_px\": %.17g, \"k\": %.17g, \"alpha_px\": "
	           "%.17g, \"aspect\": %.17g, \"xi\": %.17g, \"gamma_px\": %.17g, \"lens\": "
	           "[%.17g, %.17g, %.17g, %.17g]},\n",
	        m->u0, m->v0, m->k, m->alpha, m->aspect, xi, gamma, m->lens[0], m->lens[1],
	        m->lens[2], m->lens[3]);
	{
		double km1 = m->k - 1.0;

		fprintf(f, "  \"lens_unified\": [%.17g, %.17g, %.17g, %.17g],\n", m->lens[0] / (km1 * km1),
		        m->lens[1] / (km1 * km1 * km1 * km1), m->lens[2] / km1, m->lens[3] / km1);
	}
	fprintf(f, "  \"sd\": {");
	for (i = 0; i < CATACAL_PLANAR_NINTR; i++)
		fprintf(f, "\"%s\": %.17g, ", names[i], p->sd[i]);
	fprintf(f, "\"k\": %.17g, \"alpha_px\": %.17g},\n", p->sd_k, p->sd_alpha);
	fprintf(f, "  \"covariance_order\": [");
	for (i = 0; i < CATACAL_PLANAR_NINTR; i++)
		fprintf(f, "%s\"%s\"", i ? ", " : "", names[i]);
	fprintf(f, "],\n  \"covariance\": [");
	for (i = 0; i < CATACAL_PLANAR_NINTR; i++) {
		fprintf(f, "%s\n    [", i ? "," : "");
		for (j = 0; j < CATACAL_PLANAR_NINTR; j++)
			fprintf(f, "%s%.17g", j ? ", " : "", p->cov[i * CATACAL_PLANAR_NINTR + j]);
		fprintf(f, "]");
	}
	fprintf(f, "],\n");
	fprintf(f, "  \"fit\": {\"views\": %d, \"views_used\": %d, \"views_rejected\": %d, "
	           "\"points\": %d, \"parameters\": %d, \"dof\": %d, \"rms_px\": %.17g, "
	           "\"sigma_px\": %.17g, \"iterations\": %d, \"stop\": ",
	        r->set.nviews, p->views_used, p->views_rejected, p->points, p->nfit, p->dof,
	        p->rms_px, p->sigma_px, p->iterations);
	tool_json_str(f, catacal_solve_stop_string(p->stop));
	fprintf(f, ",\n          \"init_centre_px\": [%.17g, %.17g], \"init_xi\": %.17g, "
	           "\"init_gamma_px\": %.17g},\n",
	        p->init_centre[0], p->init_centre[1], p->init_xi, p->init_gamma);
	if (r->joint)
		joint_json(f, r);
	if (r->lovo) {
		double med, max, rms;
		int cnt;

		stats(r->lovo, r->set.nviews, &med, &max, &rms, &cnt);
		fprintf(f, "  \"lovo\": {\"folds\": %d, \"folds_failed\": %d, \"median_px\": %.17g, "
		           "\"rms_px\": %.17g, \"max_px\": %.17g},\n",
		        cnt, r->lovo_failed, med, rms, max);
	}
	fprintf(f, "  \"views\": [");
	for (v = 0; v < r->set.nviews; v++) {
		const struct catacal_planar_view *w = &r->views[v];

		fprintf(f, "%s\n    {\"image\": ", v ? "," : "");
		tool_json_str(f, r->set.views[v].image);
		fprintf(f, ", \"status\": \"%s\", \"corners\": %d, \"rms_px\": %.17g",
		        status_name(w->status), w->corners, w->rms_px);
		if (r->lovo)
			fprintf(f, ", \"lovo_px\": %.17g", r->lovo[v]);
		fprintf(f, ", \"rot\": [%.17g, %.17g, %.17g], \"t_mm\": [%.17g, %.17g, %.17g], "
		           "\"sd\": [%.6g, %.6g, %.6g, %.6g, %.6g, %.6g]}",
		        w->pose.rot[0], w->pose.rot[1], w->pose.rot[2], w->pose.t[0], w->pose.t[1],
		        w->pose.t[2], w->sd[0], w->sd[1], w->sd[2], w->sd[3], w->sd[4], w->sd[5]);
	}
	fprintf(f, "\n  ]\n}\n");
}

static void report_text(FILE *f, const struct result *r)
{
	const struct catacal_model *m = &r->model;
	const struct catacal_planar_report *p = &r->rep;
	double xi, gamma;
	int v;

	catacal_model_to_unified(m, &xi, &gamma);
	fprintf(f, "%s: %d views of a %d x %d board (%.6g mm), %d x %d images\n", r->cfg->input,
	        r->set.nviews, r->set.cols, r->set.rows, r->set.square_mm, r->set.width,
	        r->set.height);
	fprintf(f, "  start (no centre prior): centre (%.2f, %.2f) px, xi %.4f, gamma %.2f px\n",
	        p->init_centre[0], p->init_centre[1], p->init_xi, p->init_gamma);
	fprintf(f, "  views used %d (rejected %d), %d corners, RMS %.4f px, sigma %.4f px, "
	           "%d iterations (%s)\n",
	        p->views_used, p->views_rejected, p->points, p->rms_px, p->sigma_px, p->iterations,
	        catacal_solve_stop_string(p->stop));
	fprintf(f, "  centre    u0 %.3f +- %.3f px, v0 %.3f +- %.3f px\n", m->u0,
	        p->sd[CATACAL_PLANAR_U0], m->v0, p->sd[CATACAL_PLANAR_V0]);
	fprintf(f, "  mirror    xi %.5f +- %.5f, gamma %.3f +- %.3f px (k %.4f +- %.4f, alpha "
	           "%.3f +- %.3f px)\n",
	        xi, p->sd[CATACAL_PLANAR_XI], gamma, p->sd[CATACAL_PLANAR_GAMMA], m->k, p->sd_k,
	        m->alpha, p->sd_alpha);
	fprintf(f, "  aspect    %.6f +- %.6f\n", m->aspect, p->sd[CATACAL_PLANAR_ASPECT]);
	{ /* the fit's lens is on the unified plane (omnidir's D), the model's on the pinhole
	   * plane: lens = D (k - 1)^(2, 4, 1, 1) */
		double km1 = m->k - 1.0, sc[4] = {km1 * km1, km1 * km1 * km1 * km1, km1, km1};

		fprintf(f, "  lens      unified plane: k1 %.5g +- %.2g, k2 %.5g +- %.2g, p1 %.4g +- %.2g, "
		           "p2 %.4g +- %.2g\n",
		        m->lens[0] / sc[0], p->sd[CATACAL_PLANAR_K1], m->lens[1] / sc[1],
		        p->sd[CATACAL_PLANAR_K2], m->lens[2] / sc[2], p->sd[CATACAL_PLANAR_P1],
		        m->lens[3] / sc[3], p->sd[CATACAL_PLANAR_P2]);
		fprintf(f, "            pinhole plane (the params file): k1 %.5g, k2 %.5g, p1 %.4g, "
		           "p2 %.4g\n", m->lens[0], m->lens[1], m->lens[2], m->lens[3]);
	}
	if (r->joint) {
		const struct catacal_planar_joint_report *j = &r->jrep;

		fprintf(f, "  cylinder  %s: %d points, RMS %.4f px (sigma %.4f px; the board's %.4f "
		           "px), start from the %s fit\n",
		        r->cfg->cyl_image ? r->cfg->cyl_image : r->cfg->cyl_points, j->cyl_points,
		        j->cyl_rms_px, j->sigma_cyl_px, j->sigma_board_px,
		        r->alone.start ? "cylinder's" : "views'");
		fprintf(f, "            pose dx %.4f dy %.4f dz %.4f mm, psi %.5f rad, tilts %.5f %.5f "
		           "rad\n", m->dx, m->dy, m->dz, m->psi, m->tilt_x, m->tilt_y);
		fprintf(f, "  alone     cylinder: k %.4f, alpha %.3f px, centre (%.3f, %.3f); views: ",
		        r->alone.cylinder.k, r->alone.cylinder.alpha, r->alone.cylinder.u0,
		        r->alone.cylinder.v0);
		if (r->alone.planar_rc == CATACAL_OK)
			fprintf(f, "k %.4f, alpha %.3f px, centre (%.3f, %.3f)\n", r->alone.planar.k,
			        r->alone.planar.alpha, r->alone.planar.u0, r->alone.planar.v0);
		else
			fprintf(f, "failed (%s)\n", catacal_strerror(r->alone.planar_rc));
	}
	for (v = 0; v < r->set.nviews; v++) {
		const struct catacal_planar_view *w = &r->views[v];

		fprintf(f, "  view %-3d %-24.24s %-15s %3d corners, RMS %.4f px", v,
		        r->set.views[v].image, status_name(w->status), w->corners, w->rms_px);
		if (r->lovo && r->lovo[v] >= 0.0)
			fprintf(f, ", left out %.4f px", r->lovo[v]);
		fputc('\n', f);
	}
	if (r->lovo) {
		double med, max, rms;
		int cnt;

		stats(r->lovo, r->set.nviews, &med, &max, &rms, &cnt);
		fprintf(f, "  leave-one-view-out: %d folds (%d failed), median %.4f px, RMS %.4f px, "
		           "worst %.4f px\n",
		        cnt, r->lovo_failed, med, rms, max);
	}
}

static void emit(const char *staging, void (*fn)(FILE *, const struct result *),
                 const struct result *r)
{
	FILE *f = fopen(staging, "w");

	if (!f)
		tool_fail(TOOL_EXIT_IO, "output stage: %s: cannot open", staging);
	fn(f, r);
	if (fclose(f) != 0)
		tool_fail(TOOL_EXIT_IO, "output stage: %s: write failed", staging);
}

/* exit with the status of a library failure: out of memory 1, else @p status */
static TOOL_NORETURN void fail_rc(int rc, int status, const char *msg)
{
	tool_json_code(rc);
	tool_fail(rc == CATACAL_E_NOMEM ? TOOL_EXIT_FAILURE : status, "%s", msg);
}

/* The cylinder's correspondences: detected in --cylinder IMAGE with the pattern, or read
 * from --cylinder-points; of the views' image size. */
static void read_cylinder(const struct config *c, struct result *r)
{
	struct catacal_pattern pat;
	struct catacal_diag diag;
	int rc, w = 0, h = 0;

	catacal_pattern_default(&pat);
	if (c->pattern && (rc = catacal_pattern_read(tool_input(c->pattern), &pat, &diag)))
		fail_rc(rc, TOOL_EXIT_INPUT, diag.msg);
	if (pat.wall_mm > 0.0) {
		tool_json_code(CATACAL_E_JOINT);
		tool_fail(TOOL_EXIT_INPUT, "%s: a glass wall of %g mm: the joint fit projects the "
		          "cylinder without refraction (a print without wall only)",
		          c->pattern, pat.wall_mm);
	}
	if (c->cyl_points) {
		if ((rc = catacal_points_read(tool_input(c->cyl_points), &w, &h, &r->pts, &r->npts,
		                              &diag)))
			fail_rc(rc, TOOL_EXIT_INPUT, diag.msg);
	} else {
		struct catacal_chain_options co;
		struct catacal_chain *ch = catacal_chain_new();
		struct catacal_image img;

		if (!ch)
			tool_die("out of memory");
		if ((rc = tool_read_image(c->cyl_image, CATACAL_WANT_GREY8, &img, &diag)))
			fail_rc(rc, TOOL_EXIT_INPUT, diag.msg);
		w = img.width;
		h = img.height;
		tool_json_stage("detect");
		catacal_chain_options_default(&co);
		if ((rc = catacal_chain_detect(ch, &img, &pat, &co, &diag))) {
			char msg[CATACAL_DIAG_MAX + 256];

			snprintf(msg, sizeof msg, "%s: %s", c->cyl_image, diag.msg);
			fail_rc(rc, TOOL_EXIT_NOT_FOUND, msg);
		}
		catacal_image_free(&img);
		r->npts = ch->n;
		r->pts = malloc((size_t)(ch->n > 0 ? ch->n : 1) * sizeof *r->pts);
		if (!r->pts)
			tool_die("out of memory");
		memcpy(r->pts, ch->pts, (size_t)ch->n * sizeof *r->pts);
		catacal_chain_free(ch);
	}
	if (w != r->set.width || h != r->set.height) {
		tool_json_code(CATACAL_E_JOINT_MISMATCH);
		tool_fail(TOOL_EXIT_INPUT, "%s: %dx%d, but the views of %s are %dx%d: one camera, one "
		          "image size", c->cyl_image ? c->cyl_image : c->cyl_points, w, h, c->input,
		          r->set.width, r->set.height);
	}
	r->joint = 1;
}

/* The joint report in the planar report's terms (the board's figures), for the outputs
 * both kinds share. */
static void joint_to_report(struct result *r)
{
	const struct catacal_planar_joint_report *j = &r->jrep;
	struct catacal_planar_report *p = &r->rep;

	memset(p, 0, sizeof *p);
	p->views_used = j->views_used;
	p->views_rejected = j->views_rejected;
	p->points = j->board_points;
	p->nfit = j->nfit;
	p->dof = j->dof;
	p->iterations = j->iterations;
	p->stop = j->stop;
	p->rms_px = j->board_rms_px;
	p->sigma_px = j->sigma_board_px;
	memcpy(p->cov, j->cov, sizeof p->cov);
	memcpy(p->sd, j->sd, sizeof p->sd);
	p->sd_k = j->sd_k;
	p->sd_alpha = j->sd_alpha;
	if (r->alone.planar_rc == CATACAL_OK) {
		p->init_centre[0] = r->alone.planar_report.init_centre[0];
		p->init_centre[1] = r->alone.planar_report.init_centre[1];
		p->init_xi = r->alone.planar_report.init_xi;
		p->init_gamma = r->alone.planar_report.init_gamma;
	}
	p->init_rms_px = -1.0;
}

/* The staging file of output @p target in @p set ("-": stdout, copied after the commit). */
static const char *stage_output(struct catacal_file_set *set, const char *target)
{
	struct catacal_diag diag;
	const char *staging;

	if (tool_is_std(target))
		return tool_stage(set, target);
	if (catacal_file_set_add(set, target, &staging, &diag))
		tool_fail(TOOL_EXIT_IO, "output stage: %s (nothing written)", diag.msg);
	return staging;
}

int main(int argc, char **argv)
{
	struct config cfg;
	struct result r;
	struct catacal_diag diag;
	struct catacal_file_set *set;
	int rc, v;

	tool_init(argv[0]);
	tool_set_usage_status(TOOL_EXIT_USAGE);
	parse_config(argc, argv, &cfg);
	memset(&r, 0, sizeof r);
	r.cfg = &cfg;
	if ((rc = catacal_corners_read(tool_input(cfg.input), &r.set, &diag)))
		fail_rc(rc, TOOL_EXIT_INPUT, diag.msg);
	if (r.set.nviews < 1)
		tool_fail(TOOL_EXIT_INPUT, "%s: no views", cfg.input);
	if ((rc = catacal_planar_obs_from_corners(&r.set, &r.obs, &r.n, &diag))) {
		char msg[CATACAL_DIAG_MAX + 256];

		snprintf(msg, sizeof msg, "%s: %s", cfg.input, diag.msg);
		fail_rc(rc, TOOL_EXIT_INPUT, msg);
	}
	r.views = calloc((size_t)r.set.nviews, sizeof *r.views);
	if (!r.views)
		tool_die("out of memory");
	for (v = 0; v < r.set.nviews; v++)
		r.views[v].enabled = 1;
	if (cfg.cyl_image || cfg.cyl_points)
		read_cylinder(&cfg, &r);
	tool_json_stage("calibrate");
	if (r.joint) {
		if ((rc = catacal_planar_joint_run(r.obs, r.n, r.views, r.set.nviews, r.pts, r.npts,
		                                   &cfg.jo, &r.model, &r.jrep, &r.alone, &diag))) {
			char msg[CATACAL_DIAG_MAX + 256];

			snprintf(msg, sizeof msg, "%s: %s", cfg.input, diag.msg);
			fail_rc(rc, TOOL_EXIT_CALIB, msg);
		}
		joint_to_report(&r);
	} else if ((rc = catacal_planar_run(r.obs, r.n, r.views, r.set.nviews, &cfg.po, &r.model,
	                                    &r.rep, &diag))) {
		char msg[CATACAL_DIAG_MAX + 256];

		snprintf(msg, sizeof msg, "%s: %s", cfg.input, diag.msg);
		fail_rc(rc, TOOL_EXIT_CALIB, msg);
	}
	if (r.rep.stop == CATACAL_SOLVE_STOP_MAXITER)
		tool_warn("the joint refinement hit its iteration limit: the result may be inexact");
	if (cfg.lovo) {
		tool_json_stage("lovo");
		r.lovo = malloc((size_t)r.set.nviews * sizeof *r.lovo);
		if (!r.lovo)
			tool_die("out of memory");
		if ((rc = catacal_planar_lovo(r.obs, r.n, r.views, r.set.nviews, &cfg.po, r.lovo,
		                              &r.lovo_failed, &diag)))
			fail_rc(rc, TOOL_EXIT_CALIB, diag.msg);
		if (r.lovo_failed)
			tool_warn("leave-one-view-out: %d of the folds failed", r.lovo_failed);
	}

	/* outputs as a set: every file staged, then all renamed, or none */
	tool_json_stage("output");
	tool_json_code(0);
	set = catacal_file_set_new();
	if (!set)
		tool_die("out of memory");
	if (cfg.output) {
		struct catacal_params params;

		catacal_params_init(&params);
		params.model = r.model;
		params.width = r.set.width;
		params.height = r.set.height;
		params.has_residuals = false;
		params.sd_aspect = cfg.po.fit_aspect ? r.rep.sd[CATACAL_PLANAR_ASPECT] : 0.0;
		if (r.joint && cfg.jo.fit_tilt) { /* the left rotation X, Y: the tilts to first order */
			params.sd_tilt[0] = r.jrep.cyl_sd[0];
			params.sd_tilt[1] = r.jrep.cyl_sd[1];
		}
		if (catacal_params_write(stage_output(set, cfg.output), &params, &diag))
			tool_fail(TOOL_EXIT_IO, "output stage: %s: %s", cfg.output, diag.msg);
	}
	if (cfg.json && !tool_is_std(cfg.json))
		emit(stage_output(set, cfg.json), report_json, &r);
	if (catacal_file_set_commit(set, &diag))
		tool_fail(TOOL_EXIT_IO, "output stage: %s (no output changed)", diag.msg);
	catacal_file_set_free(set);
	if (cfg.json && !tool_is_std(cfg.json))
		tool_json_target(NULL, "catacal_planar", 1); /* written: a later failure keeps it */
	if (tool_flush_stdout())
		exit(TOOL_EXIT_IO);
	if (tool_is_std(cfg.json)) {
		tool_json_target(NULL, "catacal_planar", 1);
		report_json(stdout, &r);
	} else if (!cfg.quiet && !tool_stdout_taken()) {
		report_text(stdout, &r); /* never mixed into an output on stdout */
	}
	free(r.lovo);
	free(r.pts);
	free(r.views);
	free(r.obs);
	catacal_corners_free(&r.set);
	return TOOL_EXIT_OK;
}
