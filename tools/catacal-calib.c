/*
 * catacal-calib: calibrate a hyperbolic catadioptric camera from one image of the
 * cylindrical pattern (or from correspondences), and report how good the result is.
 *
 * Stages (each timed, each failure named with what to try):
 *   1. input       read the image, or the correspondences of --points / --truth
 *   2. detection   correspondences from the image (catacal_detect_image(), detect.h)
 *   3. solve       the calibration chain of catacal/calib.h: centre, psi, dx, dy,
 *                  (dz, k) by Nelder-Mead, joint Levenberg-Marquardt
 *   4. validation  residuals, cross-validation, jackknife (catacal/validate.h)
 *   4b. acceptance physically plausible, and the goodness-of-fit test (catacal/chain.h)
 *   5. output      parameters, report, JSON, overlay, OpenCV and Kalibr exports, committed
 *                  as a set (catacal_file_set_*): all or none
 */
#include <getopt.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "catacal.h"
#include "catacal/calib.h"
#include "catacal/export.h"
#include "catacal/solve.h"
#include "catacal/validate.h"
#include "tool.h"
#include "tool_status.h"

#define DEG (180.0 / M_PI)

struct config {
	const char *image;        /* IMAGE argument, or NULL */
	const char *points;       /* --points */
	const char *truth;        /* --truth */
	const char *pattern;      /* --pattern */
	const char *output;       /* -o */
	const char *report;       /* --report ("-": stdout) */
	const char *json;         /* --json */
	const char *overlay;      /* --overlay */
	const char *opencv;       /* --export-opencv */
	const char *kalibr;       /* --export-kalibr */
	const char *rostopic;     /* --rostopic */
	struct catacal_chain_options chain; /* --aspect, --centre, --psi, --paper-only, --huber,
	                                     --crossval, --no-jackknife, --seed */
	double noise;             /* --noise */
	double mirror_c_mm;       /* --mirror-tilt C: the quasi-central fit, foci C mm apart */
	int pinhole_offset;       /* --pinhole-offset: also the lateral pinhole offset */
	int force;                /* --force */
	int quiet;                /* -q */
};

static void usage(void)
{
	printf("Usage: %s [OPTIONS] IMAGE\n"
	       "       %s [OPTIONS] --points FILE | --truth FILE [IMAGE]\n"
	       "Calibrate a hyperbolic catadioptric camera from one image of the cylindrical\n"
	       "pattern, or from correspondences.\n\n"
	       "Input:\n"
	       "  -p, --pattern FILE        pattern file (default: the paper's 55 mm, 17 x 6)\n"
	       "  -P, --points FILE         correspondences (a catacal_points file, as written by\n"
	       "                            catacal-detect -o) instead of detecting them\n"
	       "  -T, --truth FILE          the visible points of a render's truth file instead\n"
	       "                            (with --points or --truth an IMAGE only serves --overlay)\n"
	       "      --aspect A|rim        pixel aspect ratio alpha_v / alpha_u (default 1), or\n"
	       "                            'rim': measured on the image of the mirror rim\n"
	       "      --centre U,V          use this image centre instead of the lines' intersection\n"
	       "      --noise SIGMA         add Gaussian noise of SIGMA px to the points (testing)\n"
	       "      --sigma PX            measurement noise of --points/--truth points, px per\n"
	       "                            coordinate, for the fit test (default: --noise; detected\n"
	       "                            points: predicted from the detector's own fits)\n"
	       "Solver:\n"
	       "      --psi linear|triplets psi, dx, dy solver (default linear)\n"
	       "      --paper-only          the paper's steps only, no joint refinement\n"
	       "      --huber PX            Huber threshold on the reprojection error (default 0: off)\n"
	       "      --fit-aspect          estimate the pixel aspect in the joint fit (from --aspect)\n"
	       "      --fit-tilt            estimate the pattern's two tilts in the joint fit\n"
	       "      --fit auto            add the aspect and/or the tilts only when the data call\n"
	       "                            for them (F-test of the nested fits, level 0.01)\n"
	       "      --fit none            fit only the model asked for: no aspect, tilts or seam\n"
	       "                            added by a test (the default is auto)\n"
	       "      --lens K1,K2,P1,P2    the camera lens, calibrated beforehand (OpenCV radtan\n"
	       "                            distCoeffs; a fixed input, not fitted)\n"
	       "      --mirror-tilt C       also fit the mirror's tilt about its focus (quasi-central\n"
	       "                            model; C = distance between the mirror's foci, mm) and\n"
	       "                            report it when an F-test (1 %%) calls for it; the output\n"
	       "                            files keep the single-viewpoint model\n"
	       "      --pinhole-offset      with --mirror-tilt: also the lateral pinhole offset\n"
	       "      --crossval N,M        cross-validation: fit N points, M times (default 15,100;\n"
	       "                            M = 0: off)\n"
	       "      --no-jackknife        skip the jackknife\n"
	       "      --seed S              seeds the cross-validation and --noise (default 1)\n"
	       , tool_name(), tool_name());
	fputs("Output:\n"
	       "  -o, --output FILE         calibration (*.params)\n"
	       "  -r, --report FILE         human-readable report (default: stdout; '-' = stdout)\n"
	       "  -j, --json FILE           the same as JSON\n"
	       "      --overlay FILE        the image with points (green) and reprojections (red), as\n"
	       "                            FILE's extension says: .png, .jpg, .jpeg, .ppm, .pnm\n"
	       "      --export-opencv FILE  OpenCV cv::omnidir FileStorage YAML\n"
	       "      --export-kalibr FILE  Kalibr camchain YAML (camera_model: omni)\n"
	       "      --rostopic TOPIC      rostopic of the Kalibr export (default /cam0/image_raw)\n"
	       "      --force               write a calibration the acceptance refused, marked as\n"
	       "                            forced in the params and the JSON\n"
	       "  -q, --quiet               no report on stdout (files are still written)\n"
	       "  -h, --help                this help\n"
	       "  -V, --version             version\n\n"
	       "Any FILE or IMAGE may be '-': stdin for one input (an image of any of the\n"
	       "formats, read by its content), stdout for one output (no text report is then\n"
	       "printed there: catacal-grab -o - | catacal-calib -j - -).\n\n"
	       "Acceptance: the calibration (-o and the exports) is written only when it is\n"
	       "physically plausible for the image and pattern and the model explains the data\n"
	       "(a chi-square test of its residuals against the measurement noise at the 0.001\n"
	       "level, and a residual over twice the noise); otherwise the report, JSON and\n"
	       "overlay say why, the old calibration files are kept, and the exit status is 5\n"
	       "or 6 (also with --force, which writes them).\n"
	       "All outputs are committed together: a failure leaves every old output as it was.\n\n"
	       TOOL_EXIT_HELP,
	       stdout);
}

static void parse_config(int argc, char **argv, struct config *c)
{
	enum {
		O_ASPECT = 256, O_CENTRE, O_NOISE, O_PSI, O_PAPER, O_HUBER, O_XVAL, O_NOJK,
		O_SEED, O_OVERLAY, O_OPENCV, O_KALIBR, O_ROSTOPIC, O_SIGMA, O_FORCE, O_FIT_ASPECT,
		O_FIT_TILT, O_LENS, O_FIT, O_MIRROR_TILT, O_PINHOLE_OFFSET
	};
	static const struct option opts[] = {
		{"pattern", required_argument, NULL, 'p'},
		{"points", required_argument, NULL, 'P'},
		{"truth", required_argument, NULL, 'T'},
		{"aspect", required_argument, NULL, O_ASPECT},
		{"centre", required_argument, NULL, O_CENTRE},
		{"noise", required_argument, NULL, O_NOISE},
		{"psi", required_argument, NULL, O_PSI},
		{"paper-only", no_argument, NULL, O_PAPER},
		{"huber", required_argument, NULL, O_HUBER},
		{"fit-aspect", no_argument, NULL, O_FIT_ASPECT},
		{"fit-tilt", no_argument, NULL, O_FIT_TILT},
		{"lens", required_argument, NULL, O_LENS},
		{"fit", required_argument, NULL, O_FIT},
		{"mirror-tilt", required_argument, NULL, O_MIRROR_TILT},
		{"pinhole-offset", no_argument, NULL, O_PINHOLE_OFFSET},
		{"crossval", required_argument, NULL, O_XVAL},
		{"no-jackknife", no_argument, NULL, O_NOJK},
		{"seed", required_argument, NULL, O_SEED},
		{"output", required_argument, NULL, 'o'},
		{"report", required_argument, NULL, 'r'},
		{"json", required_argument, NULL, 'j'},
		{"overlay", required_argument, NULL, O_OVERLAY},
		{"export-opencv", required_argument, NULL, O_OPENCV},
		{"export-kalibr", required_argument, NULL, O_KALIBR},
		{"rostopic", required_argument, NULL, O_ROSTOPIC},
		{"sigma", required_argument, NULL, O_SIGMA},
		{"force", no_argument, NULL, O_FORCE},
		{"quiet", no_argument, NULL, 'q'},
		{"help", no_argument, NULL, 'h'},
		{"version", no_argument, NULL, 'V'},
		{NULL, 0, NULL, 0},
	};
	double v[2];
	int ch;

	memset(c, 0, sizeof *c);
	catacal_chain_options_default(&c->chain);
	tool_json_prescan(argc, argv, "catacal_calib", 1);
	tool_json_stage("usage");
	while ((ch = getopt_long(argc, argv, "p:P:T:o:r:j:qhV", opts, NULL)) != -1) {
		switch (ch) {
		case 'p': c->pattern = optarg; break;
		case 'P': c->points = optarg; break;
		case 'T': c->truth = optarg; break;
		case O_ASPECT:
			if (strcmp(optarg, "rim") == 0) {
				c->chain.aspect_rim = 1;
				break;
			}
			c->chain.aspect = tool_parse_double("--aspect", optarg);
			if (!(c->chain.aspect >= 0.5 && c->chain.aspect <= 2.0))
				tool_fail(TOOL_EXIT_USAGE, "--aspect: %g is not a pixel aspect ratio (0.5 .. 2, or 'rim')",
				         c->chain.aspect);
			break;
		case O_FIT:
			if (strcmp(optarg, "auto") == 0)
				c->chain.fit_auto = 1;
			else if (strcmp(optarg, "none") == 0)
				c->chain.fit_auto = 0, c->chain.seam = 0; /* nothing added */
			else
				tool_fail(TOOL_EXIT_USAGE, "--fit: expected 'auto' or 'none'");
			break;
		case O_LENS: {
			struct catacal_model lm;

			catacal_model_default(&lm);
			if (tool_parse_list("--lens", optarg, c->chain.lens, 4) != 4)
				tool_fail(TOOL_EXIT_USAGE, "--lens: expected K1,K2,P1,P2 (OpenCV radtan)");
			memcpy(lm.lens, c->chain.lens, sizeof lm.lens);
			if (catacal_model_check(&lm))
				tool_fail(TOOL_EXIT_USAGE, "--lens %s: %s", optarg,
				          catacal_strerror(CATACAL_E_MODEL_LENS));
			c->chain.has_lens = 1;
			break;
		}
		case O_CENTRE:
			if (tool_parse_list("--centre", optarg, c->chain.centre, 2) != 2)
				tool_fail(TOOL_EXIT_USAGE, "--centre: expected U,V");
			c->chain.has_centre = 1;
			break;
		case O_NOISE:
			c->noise = tool_parse_double("--noise", optarg);
			if (c->noise < 0.0 || c->noise > 100.0)
				tool_fail(TOOL_EXIT_USAGE, "--noise: %g px is out of range (0 .. 100)", c->noise);
			break;
		case O_PSI:
			if (strcmp(optarg, "linear") == 0)
				c->chain.psi_method = CATACAL_CALIB_PSI_LINEAR;
			else if (strcmp(optarg, "triplets") == 0)
				c->chain.psi_method = CATACAL_CALIB_PSI_TRIPLETS;
			else
				tool_fail(TOOL_EXIT_USAGE, "--psi: '%s' is not 'linear' or 'triplets'", optarg);
			break;
		case O_PAPER: c->chain.refine = 0; break;
		case O_FIT_ASPECT: c->chain.fit_aspect = 1; break;
		case O_FIT_TILT: c->chain.fit_tilt = 1; break;
		case O_MIRROR_TILT:
			c->mirror_c_mm = tool_parse_double("--mirror-tilt", optarg);
			if (!(c->mirror_c_mm > 0.0 && c->mirror_c_mm <= 1e5))
				tool_fail(TOOL_EXIT_USAGE, "--mirror-tilt: the focal distance must be 0 .. 1e5 mm");
			break;
		case O_PINHOLE_OFFSET: c->pinhole_offset = 1; break;
		case O_HUBER:
			c->chain.huber = tool_parse_double("--huber", optarg);
			if (c->chain.huber < 0.0)
				tool_fail(TOOL_EXIT_USAGE, "--huber: must be >= 0 px");
			break;
		case O_XVAL:
			if (tool_parse_list("--crossval", optarg, v, 2) != 2 || v[0] != floor(v[0]) ||
			    v[1] != floor(v[1]) || v[0] < CATACAL_SOLVE_MIN_POINTS || v[1] < 0 ||
			    v[1] > 100000)
				tool_fail(TOOL_EXIT_USAGE, "--crossval: expected N,M with N >= %d and 0 <= M <= 100000",
				         CATACAL_SOLVE_MIN_POINTS);
			c->chain.xval_points = (int)v[0];
			c->chain.xval_reps = (int)v[1];
			break;
		case O_NOJK: c->chain.jackknife = 0; break;
		case O_SEED:
			c->chain.seed = (unsigned long)tool_parse_int("--seed", optarg, 0, 2147483647);
			break;
		case 'o': c->output = optarg; break;
		case 'r': c->report = optarg; break;
		case 'j': c->json = optarg; break;
		case O_OVERLAY: c->overlay = optarg; break;
		case O_OPENCV: c->opencv = optarg; break;
		case O_KALIBR: c->kalibr = optarg; break;
		case O_ROSTOPIC: c->rostopic = optarg; break;
		case O_SIGMA:
			c->chain.sigma = tool_parse_double("--sigma", optarg);
			if (!(c->chain.sigma > 0.0 && c->chain.sigma <= 100.0))
				tool_fail(TOOL_EXIT_USAGE, "--sigma: %g px is out of range (> 0 .. 100)",
				          c->chain.sigma);
			break;
		case O_FORCE: c->force = 1; break;
		case 'q': c->quiet = 1; break;
		case 'h': usage(); exit(EXIT_SUCCESS);
		case 'V': tool_version();
		default: tool_fail(TOOL_EXIT_USAGE, "a bad option (try --help)");
		}
	}
	if (optind < argc)
		c->image = argv[optind++];
	if (optind < argc)
		tool_fail(TOOL_EXIT_USAGE, "unexpected argument '%s' (try --help)", argv[optind]);
	if (!c->image && !c->points && !c->truth)
		tool_fail(TOOL_EXIT_USAGE, "expected an IMAGE, --points FILE or --truth FILE (try --help)");
	if (c->points && c->truth)
		tool_fail(TOOL_EXIT_USAGE, "--points and --truth: give one source of correspondences");
	if (c->pinhole_offset && !(c->mirror_c_mm > 0.0))
		tool_fail(TOOL_EXIT_USAGE, "--pinhole-offset needs --mirror-tilt C");
	if (c->overlay && !c->image)
		tool_fail(TOOL_EXIT_USAGE, "--overlay needs the IMAGE to draw on");
	/* '-': stdin for one input, stdout for one output */
	if (tool_is_std(c->image) + tool_is_std(c->points) + tool_is_std(c->truth) +
	        tool_is_std(c->pattern) > 1)
		tool_fail(TOOL_EXIT_USAGE, "only one input can be '-' (stdin)");
	if (tool_is_std(c->output) + tool_is_std(c->report) + tool_is_std(c->json) +
	        tool_is_std(c->overlay) + tool_is_std(c->opencv) + tool_is_std(c->kalibr) > 1)
		tool_fail(TOOL_EXIT_USAGE, "only one output can be '-' (stdout)");
	if (tool_is_std(c->report) || tool_is_std(c->json))
		tool_claim_stdout(tool_is_std(c->json) ? "--json" : "--report");
	if (c->json) /* from here a failure writes its JSON there too */
		tool_json_target(c->json, "catacal_calib", 1);
	tool_json_stage("input");
	/* added to the points by the chain, which tests the fit against it */
	c->chain.noise = c->noise;
}

/* The detection (or the given points) with each point's residual vector, magnified. */
static int write_overlay(const char *target, const char *path, const struct catacal_image *img,
                         const struct catacal_detect_result *res, const struct catacal_model *m,
                         const struct catacal_point *pts, int n, struct catacal_diag *diag)
{
	struct catacal_image pic;
	double *resid = calloc((size_t)(2 * n > 0 ? 2 * n : 1), sizeof *resid);
	int i, rc;

	if (!resid) {
		snprintf(diag->msg, sizeof diag->msg, "out of memory");
		return CATACAL_E_NOMEM;
	}
	for (i = 0; i < n; i++) {
		double px[2];

		if (catacal_model_project(m, pts[i].pw, px) == CATACAL_OK) {
			resid[2 * i] = px[0] - pts[i].px[0];
			resid[2 * i + 1] = px[1] - pts[i].px[1];
		}
	}
	rc = catacal_overlay_draw(img, res, pts, n, resid, NULL, &pic);
	free(resid);
	if (rc) {
		snprintf(diag->msg, sizeof diag->msg, "%s", catacal_strerror(rc));
		return rc;
	}
	rc = tool_write_image(target, path, &pic, diag); /* the format by target's extension */
	catacal_image_free(&pic);
	return rc;
}

/* ---- the report ------------------------------------------------------------------------- */

struct result {
	const struct config *cfg;
	const struct catacal_pattern *pat;
	int width, height;
	struct catacal_chain *ch; /* points, detection, calibration, validation */
	double t_input, t_detect, t_validate, t_output, t_total;
	int accepted; /* catacal_chain_accept() passed */
	int forced;   /* refused, written anyway (--force) */
};

static const char *const pnames[CATACAL_NPARAMS] = {"u0", "v0", "k", "alpha", "dx", "dy", "dz",
                                                    "psi"};
static const char *const punits[CATACAL_NPARAMS] = {"px", "px", "", "px", "mm", "mm", "mm",
                                                    "deg"};

/* A parameter for people: psi in degrees. */
static double show(int i, double v)
{
	return i == CATACAL_P_PSI ? v * DEG : v;
}

/* The acceptance: plausibility, the goodness-of-fit test, the verdict. */
static void report_verdict(FILE *f, const struct result *r)
{
	const struct catacal_fit_test *ft = &r->ch->fit;

	fprintf(f, "\nacceptance\n");
	if (ft->tested)
		fprintf(f,
		        "  goodness of fit: residual %.4f px against a measurement noise of %.4f px "
		        "per coordinate (%s): %.3g times the noise; chi-square %.4g for %d degrees "
		        "of freedom (%d effective), p = %.3g (refused below %g and above %g times)\n",
		        ft->rms_px, ft->noise_px,
		        r->ch->detected ? "predicted from the detector's line and ellipse fits"
		                       : "given",
		        ft->ratio, ft->chi2, ft->dof, ft->nu, ft->p_value, ft->level, ft->min_ratio);
	else
		fprintf(f, "  goodness of fit: %s\n", r->ch->fit_note);
	if (r->ch->quasi_kept && r->ch->fit_svp.tested)
		fprintf(f, "  (the single-viewpoint model alone: %.3g times the noise, p = %.3g)\n",
		        r->ch->fit_svp.ratio, r->ch->fit_svp.p_value);
	if (r->ch->model_note[0])
		fprintf(f, "  model: %s\n", r->ch->model_note);
	if (r->ch->lens_note[0])
		fprintf(f, "  WARNING: %s\n", r->ch->lens_note);
	else if (r->ch->lens_probed)
		fprintf(f, "  camera lens probe: no lens called for (best k1 %.3f, k2 %.3f, p = %.2g; "
		           "a lens below what the data resolve can still bend the rays)\n",
		        r->ch->lens.k1, r->ch->lens.k2, r->ch->lens.p_value);
	if (r->accepted)
		fprintf(f, "  verdict: accepted (physically plausible%s)\n",
		        ft->tested ? ", and the model explains the data" : "");
	else
		fprintf(f, "  verdict: REFUSED%s: %s\n",
		        r->forced ? " (written anyway: --force)" : "", r->ch->verdict_msg);
}

static void report_text(FILE *f, const struct result *r)
{
	const struct config *c = r->cfg;
	const struct catacal_calib_report *cr = &r->ch->cr;
	double p[CATACAL_NPARAMS], pp[CATACAL_NPARAMS], xi, gamma;
	int i;

	catacal_model_get_params(&r->ch->model, p);
	catacal_model_get_params(&cr->paper, pp);
	catacal_model_to_unified(&r->ch->model, &xi, &gamma);
	fprintf(f, "catacal-calib %s: %s %s\n", CATACAL_VERSION_STRING,
	        c->points ? "correspondences" : c->truth ? "render truth" : "image",
	        c->points ? c->points : c->truth ? c->truth : c->image);
	if (r->ch->detected) {
		char line[256];

		fprintf(f, "detection: %s\n", catacal_detect_describe(r->ch->det, line, sizeof line));
		fprintf(f, "detection: centre (%.4f, %.4f) px, lines %.4f px RMS from it\n",
		        r->ch->det->centre[0], r->ch->det->centre[1], r->ch->det->centre_rms_px);
	} else {
		fprintf(f, "detection: not run (correspondences given)\n");
	}
	fprintf(f, "input: %d points on %d vertical lines and %d circles", r->ch->n, cr->lines,
	        cr->circles);
	if (r->width > 0)
		fprintf(f, ", image %dx%d", r->width, r->height);
	fprintf(f, ", pixel aspect %.6g (%s)\n", r->ch->model.aspect,
	        c->chain.aspect_rim ? "measured on the mirror rim" : "given");
	if (c->noise > 0.0)
		fprintf(f, "input: Gaussian noise of %g px added to the pixels (--noise, seed %lu)\n",
		        c->noise, c->chain.seed);

	fprintf(f, "\ncalibration (the paper's Table 4 quantities; sd from the joint covariance)\n");
	fprintf(f, "  %-8s %16s %12s   %16s\n", "", "result", "sd", "paper's steps");
	for (i = 0; i < CATACAL_NPARAMS; i++) {
		char name[24];

		snprintf(name, sizeof name, "%s%s%s", pnames[i], *punits[i] ? " " : "", punits[i]);
		if (cr->refined)
			fprintf(f, "  %-8s %16.6f %12.6f   %16.6f\n", name, show(i, p[i]),
			        show(i, cr->lm.sd[i]), show(i, pp[i]));
		else
			fprintf(f, "  %-8s %16.6f %12s   %16.6f\n", name, show(i, p[i]), "-",
			        show(i, pp[i]));
	}
	if (c->chain.fit_auto) {
		static const char *const gname[2] = {"aspect", "tilts"};
		int g;

		for (g = 0; g < 2; g++)
			if (r->ch->sel_tried[g])
				fprintf(f, "  --fit auto: %-6s F = %.3g, F(%d, %d), p = %.3g: %s\n",
				        gname[g], r->ch->sel_f[g], r->ch->sel_df[g][0], r->ch->sel_df[g][1],
				        r->ch->sel_p[g],
				        (g == 0 ? r->ch->co.solve.fit_aspect : r->ch->co.solve.fit_tilt)
				                ? "added"
				                : "not needed");
	}
	if (cr->refined && (c->chain.fit_aspect || r->ch->co.solve.fit_aspect))
		fprintf(f, "  %-8s %16.6f %12.6f   (fitted)\n", "aspect", r->ch->model.aspect,
		        cr->lm.sd_ext[CATACAL_P_ASPECT]);
	if (cr->refined && (c->chain.fit_tilt || r->ch->co.solve.fit_tilt))
		fprintf(f, "  tilt deg %7.4f, %7.4f (sd %.4f, %.4f; fitted)\n",
		        r->ch->model.tilt_x * 180.0 / M_PI, r->ch->model.tilt_y * 180.0 / M_PI,
		        cr->lm.sd_ext[CATACAL_P_TILT_X] * 180.0 / M_PI,
		        cr->lm.sd_ext[CATACAL_P_TILT_Y] * 180.0 / M_PI);
	if (catacal_model_has_lens(&r->ch->model))
		fprintf(f, "  camera lens (given): k1 %.6g, k2 %.6g, p1 %.6g, p2 %.6g\n",
		        r->ch->model.lens[0], r->ch->model.lens[1], r->ch->model.lens[2],
		        r->ch->model.lens[3]);
	if (r->ch->wall.thickness_mm > 0.0)
		fprintf(f, "  seen through a glass wall of %.4g mm, index %.4g (the pattern file)\n",
		        r->ch->wall.thickness_mm, r->ch->wall.index);
	fprintf(f, "  |Delta_xy| = %.4f mm; psi is defined modulo 360/%d = %.4f deg (line 0 is "
	           "arbitrary)\n",
	        hypot(r->ch->model.dx, r->ch->model.dy), r->pat->vertical_lines,
	        360.0 / r->pat->vertical_lines);
	fprintf(f, "  unified model: xi = %.8f", xi);
	if (cr->refined)
		fprintf(f, " (sd %.2g)", cr->lm.sd_xi);
	fprintf(f, ", gamma = %.6f px", gamma);
	if (cr->refined)
		fprintf(f, " (sd %.4g); corr(k, alpha) = %.4f: prefer gamma to alpha", cr->lm.sd_gamma,
		        cr->lm.corr_k_alpha);
	fprintf(f, "\n  horizon radius %.3f px, asymptote radius %.3f px\n",
	        catacal_model_horizon_radius(&r->ch->model), catacal_model_asymptote_radius(&r->ch->model));

	fprintf(f, "\nreprojection errors (%d points)\n", r->ch->res.points);
	fprintf(f, "  mean %.4f px, RMS %.4f px, max %.4f px (line %d, circle %d)\n", r->ch->res.mean_px,
	        r->ch->res.rms_px, r->ch->res.max_px, r->ch->pts[r->ch->res.worst].line,
	        r->ch->pts[r->ch->res.worst].circle);
	if (cr->refined)
		fprintf(f, "  residual sigma per coordinate %.4f px (%d degrees of freedom)\n",
		        cr->lm.sigma_px, cr->lm.dof);
	fprintf(f, "  paper's steps alone: RMS %.4f px\n", cr->paper_rms_px);
	report_verdict(f, r);
	if (r->ch->has_xval)
		fprintf(f,
		        "\ncross-validation (fit %d random points, test the other %d, %d times, seed "
		        "%lu)\n"
		        "  test error: mean %.4f px (median of the fits %.4f, worst fit %.4f), largest "
		        "%.4f px (mean of the fits' largest %.4f)\n"
		        "  fits: %d succeeded, %d failed, %d draws redrawn (too few lines or circles)\n",
		        r->ch->xv.fit_points, r->ch->xv.test_points, r->ch->xv.repetitions + r->ch->xv.failures, c->chain.seed,
		        r->ch->xv.mean_test_px, r->ch->xv.median_test_px, r->ch->xv.worst_mean_px, r->ch->xv.max_test_px,
		        r->ch->xv.mean_max_px, r->ch->xv.repetitions, r->ch->xv.failures, r->ch->xv.redraws);
	if (r->ch->has_jk) {
		fprintf(f, "\njackknife (%d leave-one-out fits, %d failed)\n", r->ch->jk.n, r->ch->jk.failures);
		fprintf(f, "  %-8s %14s %12s\n", "", "bias", "jackknife sd");
		for (i = 0; i < CATACAL_NPARAMS; i++) {
			char name[24];

			snprintf(name, sizeof name, "%s%s%s", pnames[i], *punits[i] ? " " : "", punits[i]);
			fprintf(f, "  %-8s %14.6g %12.6g\n", name, show(i, r->ch->jk.bias[i]),
			        show(i, r->ch->jk.sd[i]));
		}
		fprintf(f, "  chi-square of the bias %.4g (%d dof), p = %.4g%s\n", r->ch->jk.chi2, r->ch->jk.dof,
		        r->ch->jk.p_value, r->ch->jk.p_value < 0.05 ? ": the bias is significant" : "");
	}

	fprintf(f, "\nsolver\n");
	fprintf(f, "  centre: %s (%.4f, %.4f) px\n",
	        c->chain.has_centre  ? "given (--centre)"
	        : r->ch->detected ? "the detector's least-squares intersection of the fitted lines"
	                      : "least-squares intersection of the lines through the points",
	        cr->centre[0], cr->centre[1]);
	if (c->chain.psi_method == CATACAL_CALIB_PSI_TRIPLETS)
		fprintf(f, "  psi, dx, dy: %d triplets drawn, %d degenerate, %d rejected, %d averaged\n",
		        cr->psi.triplets_drawn, cr->psi.triplets_degenerate, cr->psi.triplets_rejected,
		        cr->psi.triplets_used);
	else
		fprintf(f, "  psi, dx, dy: linear solver, singular value ratio %.3g\n",
		        cr->psi.sv_ratio);
	fprintf(f, "  points in front of the focus: %d of %d\n", cr->psi.votes_positive,
	        cr->psi.votes_positive + cr->psi.votes_negative);
	fprintf(f, "  (dz, k): Nelder-Mead %s after %d evaluations, cost %.6g px^2\n",
	        catacal_calib_nlopt_string(cr->nm_result), cr->nm_evaluations, cr->nm_cost);
	if (cr->refined)
		fprintf(f, "  joint refinement: %s after %d iterations (%d evaluations), cost %.6g -> "
		           "%.6g px^2%s\n",
		        catacal_solve_stop_string(cr->lm.stop), cr->lm.iterations, cr->lm.evaluations,
		        cr->lm.cost_initial, cr->lm.cost,
		        cr->lm.downweighted ? " (Huber)" : "");
	else
		fprintf(f, "  joint refinement: skipped (--paper-only)\n");

	fprintf(f, "\ntimings (ms)\n");
	if (r->ch->detected) {
		fprintf(f, "  detection stages:");
		for (i = 0; i < CATACAL_DETECT_NSTAGES; i++)
			fprintf(f, " %s %.3f", catacal_detect_stage_name(i), 1e3 * r->ch->det->seconds[i]);
		fprintf(f, "\n");
	}
	fprintf(f, "  input %.3f, detection %.3f, centre %.3f, psi %.3f, nm %.3f, lm %.3f, "
	           "validation %.3f, output %.3f, total %.3f\n",
	        1e3 * r->t_input, 1e3 * r->t_detect, 1e3 * cr->time_s[CATACAL_CALIB_STAGE_CENTRE],
	        1e3 * cr->time_s[CATACAL_CALIB_STAGE_PSI], 1e3 * cr->time_s[CATACAL_CALIB_STAGE_NM],
	        1e3 * cr->time_s[CATACAL_CALIB_STAGE_LM], 1e3 * r->t_validate, 1e3 * r->t_output,
	        1e3 * r->t_total);
	if (r->cfg->mirror_c_mm > 0.0) {
		const struct catacal_quasi_fit_report *q = &r->ch->qrep;
		const struct catacal_quasi *qq = &r->ch->quasi;

		fprintf(f, "\nquasi-central extension (--mirror-tilt %g mm%s)\n", r->cfg->mirror_c_mm,
		        r->cfg->pinhole_offset ? ", --pinhole-offset" : "");
		if (!r->ch->quasi_tried) {
			fprintf(f, "  not fitted\n");
		} else if (r->ch->quasi_rc != CATACAL_OK) {
			fprintf(f, "  failed: %s\n", catacal_strerror(r->ch->quasi_rc));
		} else {
			fprintf(f, "  mirror tilt %.4f deg towards azimuth %.2f deg (x %.4f, y %.4f deg, "
			           "sd %.4f, %.4f)\n",
			        hypot(qq->tilt[0], qq->tilt[1]) * DEG,
			        atan2(-qq->tilt[0], qq->tilt[1]) * DEG, qq->tilt[0] * DEG,
			        qq->tilt[1] * DEG, q->sd[CATACAL_Q_TILT_X] * DEG,
			        q->sd[CATACAL_Q_TILT_Y] * DEG);
			if (r->cfg->pinhole_offset)
				fprintf(f, "  pinhole offset %.4f, %.4f mm (sd %.4f, %.4f)\n", qq->pinhole[0],
				        qq->pinhole[1], q->sd[CATACAL_Q_PIN_X], q->sd[CATACAL_Q_PIN_Y]);
			fprintf(f, "  RMS per coordinate %.4f px with the extension, %.4f px single-viewpoint; F = %.4g, "
			           "p = %.3g: %s\n",
			        q->rms_px, q->rms_start_px, q->f_stat, q->p_value,
			        !q->keep ? "the single-viewpoint model is kept (the tilt is not significant)"
			        : r->ch->quasi_kept ? "the data call for the extension: the calibration is "
			                              "the quasi-central model (written and exported)"
			                            : "the data call for the extension, but it does not "
			                              "explain them either (refused)");
			if (q->keep)
				fprintf(f, "  extended model: u0 %.4f, v0 %.4f px, k %.6f, alpha %.4f px, "
				           "dz %.4f mm\n",
				        qq->m.u0, qq->m.v0, qq->m.k, qq->m.alpha, qq->m.dz);
		}
	}
}

static void jparams_inline(FILE *f, const double *v)
{
	int i;

	fprintf(f, "{");
	for (i = 0; i < CATACAL_NPARAMS; i++) {
		fprintf(f, "%s\"%s\": ", i ? ", " : "", pnames[i]);
		tool_json_num(f, v[i]);
	}
	fprintf(f, "}");
}

static void jparams(FILE *f, const char *key, const double *v, int last)
{
	fprintf(f, "  \"%s\": ", key);
	jparams_inline(f, v);
	fprintf(f, "%s\n", last ? "" : ",");
}

static void report_json(FILE *f, const struct result *r)
{
	const struct catacal_calib_report *cr = &r->ch->cr;
	double p[CATACAL_NPARAMS], pp[CATACAL_NPARAMS], xi, gamma;
	int i;

	catacal_model_get_params(&r->ch->model, p);
	catacal_model_get_params(&cr->paper, pp);
	catacal_model_to_unified(&r->ch->model, &xi, &gamma);
	tool_json_head(f, r->accepted);
	if (!r->accepted) { /* refused: the same "error" as a failure's (exit status 5 or 6) */
		fprintf(f, ",\n  \"error\": {\"exit_status\": %d, \"code\": %d, \"code_text\": ",
		        r->ch->accept_rc == CATACAL_E_SOLVE_POOR_FIT ? TOOL_EXIT_POOR_FIT
		                                                     : TOOL_EXIT_CALIB,
		        r->ch->accept_rc);
		tool_json_str(f, catacal_strerror(r->ch->accept_rc));
		fprintf(f, ", \"stage\": \"accept\", \"message\": ");
		tool_json_str(f, r->ch->verdict_msg);
		fprintf(f, "}");
	}
	fprintf(f, ",\n  \"input\": ");
	tool_json_str(f, r->cfg->points ? r->cfg->points : r->cfg->truth ? r->cfg->truth : r->cfg->image);
	fprintf(f, ",\n  \"detected\": %s", r->ch->detected ? "true" : "false");
	fprintf(f, ",\n  \"image_width\": %d,\n  \"image_height\": %d,\n", r->width, r->height);
	fprintf(f, "  \"units\": \"px, mm, rad\",\n");
	jparams(f, "model", p, 0);
	fprintf(f, "  \"aspect\": ");
	tool_json_num(f, r->ch->model.aspect);
	fprintf(f, ",\n");
	if (cr->refined)
		jparams(f, "sd", cr->lm.sd, 0);
	else
		fprintf(f, "  \"sd\": null,\n");
	jparams(f, "paper_steps", pp, 0);
	fprintf(f, "  \"xi\": ");
	tool_json_num(f, xi);
	fprintf(f, ", \"gamma\": ");
	tool_json_num(f, gamma);
	fprintf(f, ", \"sd_xi\": ");
	cr->refined ? tool_json_num(f, cr->lm.sd_xi) : (void)fprintf(f, "null");
	fprintf(f, ", \"sd_gamma\": ");
	cr->refined ? tool_json_num(f, cr->lm.sd_gamma) : (void)fprintf(f, "null");
	fprintf(f, ",\n  \"covariance\": ");
	if (cr->refined) {
		fprintf(f, "[");
		for (i = 0; i < CATACAL_NPARAMS * CATACAL_NPARAMS; i++) {
			fprintf(f, "%s", i ? ", " : "");
			tool_json_num(f, cr->lm.cov[i]);
		}
		fprintf(f, "]");
	} else {
		fprintf(f, "null");
	}
	fprintf(f, ",\n  \"residuals\": {\"points\": %d, \"mean_px\": ", r->ch->res.points);
	tool_json_num(f, r->ch->res.mean_px);
	fprintf(f, ", \"rms_px\": ");
	tool_json_num(f, r->ch->res.rms_px);
	fprintf(f, ", \"max_px\": ");
	tool_json_num(f, r->ch->res.max_px);
	fprintf(f, ", \"sigma_px\": ");
	cr->refined ? tool_json_num(f, cr->lm.sigma_px) : (void)fprintf(f, "null");
	fprintf(f, "},\n");
	if (r->ch->has_xval) {
		fprintf(f, "  \"crossval\": {\"fit_points\": %d, \"test_points\": %d, \"fits\": %d, "
		           "\"failures\": %d, \"mean_test_px\": ",
		        r->ch->xv.fit_points, r->ch->xv.test_points, r->ch->xv.repetitions, r->ch->xv.failures);
		tool_json_num(f, r->ch->xv.mean_test_px);
		fprintf(f, ", \"median_test_px\": ");
		tool_json_num(f, r->ch->xv.median_test_px);
		fprintf(f, ", \"max_test_px\": ");
		tool_json_num(f, r->ch->xv.max_test_px);
		fprintf(f, "},\n");
	} else {
		fprintf(f, "  \"crossval\": null,\n");
	}
	if (r->ch->has_jk) {
		fprintf(f, "  \"jackknife\": {\"fits\": %d, \"failures\": %d, \"chi2\": ", r->ch->jk.n,
		        r->ch->jk.failures);
		tool_json_num(f, r->ch->jk.chi2);
		fprintf(f, ", \"dof\": %d, \"p_value\": ", r->ch->jk.dof);
		tool_json_num(f, r->ch->jk.p_value);
		fprintf(f, ", \"bias\": ");
		jparams_inline(f, r->ch->jk.bias);
		fprintf(f, ", \"sd\": ");
		jparams_inline(f, r->ch->jk.sd);
		fprintf(f, "},\n");
	} else {
		fprintf(f, "  \"jackknife\": null,\n");
	}
	fprintf(f, "  \"acceptance\": {\"accepted\": %s, \"forced\": %s, \"verdict\": ",
	        r->accepted ? "true" : "false", r->forced ? "true" : "false");
	tool_json_str(f, r->accepted ? "accepted"
	        : r->ch->verdict == CATACAL_CHAIN_POOR_FIT ? "poor_fit" : "implausible");
	fprintf(f, ", \"message\": ");
	tool_json_str(f, r->ch->verdict_msg);
	fprintf(f, ", \"model\": ");
	tool_json_str(f, r->ch->quasi_kept ? "quasi_central" : "single_viewpoint");
	fprintf(f, ", \"model_note\": ");
	tool_json_str(f, r->ch->model_note);
	if (r->ch->quasi_tried && r->ch->quasi_rc == CATACAL_OK) {
		const struct catacal_quasi *qq = &r->ch->quasi;

		fprintf(f, ", \"quasi\": {\"selected\": %s, \"kept\": %s, \"mirror_c_mm\": ",
		        r->ch->qrep.keep ? "true" : "false", r->ch->quasi_kept ? "true" : "false");
		tool_json_num(f, qq->c_mm);
		fprintf(f, ", \"tilt_rad\": [");
		tool_json_num(f, qq->tilt[0]);
		fprintf(f, ", ");
		tool_json_num(f, qq->tilt[1]);
		fprintf(f, "], \"pinhole_mm\": [");
		tool_json_num(f, qq->pinhole[0]);
		fprintf(f, ", ");
		tool_json_num(f, qq->pinhole[1]);
		fprintf(f, "], \"f_stat\": ");
		tool_json_num(f, r->ch->qrep.f_stat);
		fprintf(f, ", \"p_value\": ");
		tool_json_num(f, r->ch->qrep.p_value);
		fprintf(f, ", \"rms_px\": ");
		tool_json_num(f, r->ch->qrep.rms_px);
		fprintf(f, ", \"svp_rms_px\": ");
		tool_json_num(f, r->ch->qrep.rms_start_px);
		if (r->ch->quasi_kept && r->ch->fit_svp.tested) {
			fprintf(f, ", \"svp_fit_ratio\": ");
			tool_json_num(f, r->ch->fit_svp.ratio);
		}
		fprintf(f, "}");
	}
	fprintf(f, ", \"lens_warning\": ");
	tool_json_str(f, r->ch->lens_note);
	if (r->ch->lens_probed) {
		fprintf(f, ", \"lens_probe\": {\"k1\": ");
		tool_json_num(f, r->ch->lens.k1);
		fprintf(f, ", \"k2\": ");
		tool_json_num(f, r->ch->lens.k2);
		fprintf(f, ", \"p_value\": ");
		tool_json_num(f, r->ch->lens.p_value);
		fprintf(f, ", \"suspected\": %s, \"ray_max_deg\": ", r->ch->lens.suspected ? "true" : "false");
		tool_json_num(f, r->ch->lens.ray_max_deg);
		fprintf(f, "}");
	}
	fprintf(f, ", \"fit_tested\": %s", r->ch->fit.tested ? "true" : "false");
	if (r->ch->fit.tested) {
		fprintf(f, ", \"fit_ratio\": ");
		tool_json_num(f, r->ch->fit.ratio);
		fprintf(f, ", \"noise_px\": ");
		tool_json_num(f, r->ch->fit.noise_px);
		fprintf(f, ", \"residual_px\": ");
		tool_json_num(f, r->ch->fit.rms_px);
		fprintf(f, ", \"chi2\": ");
		tool_json_num(f, r->ch->fit.chi2);
		fprintf(f, ", \"dof\": %d, \"effective_dof\": %d, \"p_value\": ", r->ch->fit.dof,
		        r->ch->fit.nu);
		tool_json_num(f, r->ch->fit.p_value);
		fprintf(f, ", \"level\": ");
		tool_json_num(f, r->ch->fit.level);
	} else {
		fprintf(f, ", \"fit_note\": ");
		tool_json_str(f, r->ch->fit_note);
	}
	fprintf(f, "},\n");
	fprintf(f, "  \"solver\": {\"nm_result\": ");
	tool_json_str(f, catacal_calib_nlopt_string(cr->nm_result));
	fprintf(f, ", \"nm_evaluations\": %d, \"lm_stop\": ", cr->nm_evaluations);
	tool_json_str(f, cr->refined ? catacal_solve_stop_string(cr->lm.stop) : "skipped");
	fprintf(f, ", \"lm_iterations\": %d},\n", cr->refined ? cr->lm.iterations : 0);
	fprintf(f, "  \"points\": [\n");
	for (i = 0; i < r->ch->n; i++) {
		const struct catacal_point *pt = &r->ch->pts[i];

		fprintf(f, "    {\"line\": %d, \"circle\": %d, \"X\": ", pt->line, pt->circle);
		tool_json_num(f, pt->pw[0]);
		fprintf(f, ", \"Y\": ");
		tool_json_num(f, pt->pw[1]);
		fprintf(f, ", \"Z\": ");
		tool_json_num(f, pt->pw[2]);
		fprintf(f, ", \"u\": ");
		tool_json_num(f, pt->px[0]);
		fprintf(f, ", \"v\": ");
		tool_json_num(f, pt->px[1]);
		fprintf(f, ", \"residual_px\": ");
		tool_json_num(f, r->ch->errors[i]);
		fprintf(f, "}%s\n", i + 1 < r->ch->n ? "," : "");
	}
	fprintf(f, "  ],\n  \"timings_s\": {\"input\": ");
	tool_json_num(f, r->t_input);
	fprintf(f, ", \"detection\": ");
	tool_json_num(f, r->t_detect);
	for (i = CATACAL_CALIB_STAGE_CENTRE; i <= CATACAL_CALIB_STAGE_LM; i++) {
		fprintf(f, ", \"%s\": ", catacal_calib_stage_name(i));
		tool_json_num(f, cr->time_s[i]);
	}
	fprintf(f, ", \"validation\": ");
	tool_json_num(f, r->t_validate);
	fprintf(f, ", \"total\": ");
	tool_json_num(f, r->t_total);
	fprintf(f, "}\n}\n");
}

/* Write text made by @p fn to the staging file @p path, or to stdout for "-". */
static void emit(const char *path, void (*fn)(FILE *, const struct result *),
                 const struct result *r)
{
	struct catacal_diag diag;
	char *buf = NULL;
	size_t len = 0;
	FILE *f;

	if (!path) {
		fn(stdout, r);
		return;
	}
	f = open_memstream(&buf, &len);
	if (!f)
		tool_die("output: out of memory");
	fn(f, r);
	if (fclose(f) != 0 || !buf)
		tool_die("output: out of memory");
	if (catacal_file_write_atomic(path, buf, len, &diag))
		tool_fail(TOOL_EXIT_IO, "output stage: %s", diag.msg);
	free(buf);
}

/* The staging file of output @p target in @p set ("-": NULL, stdout). */
static const char *stage_output(struct catacal_file_set *set, const char *target)
{
	struct catacal_diag diag;
	const char *staging;

	if (tool_is_std(target))
		return tool_stage(set, target); /* copied to stdout after the commit */
	if (catacal_file_set_add(set, target, &staging, &diag))
		tool_fail(TOOL_EXIT_IO, "output stage: %s (nothing written)", diag.msg);
	return staging;
}

/* A comment at the end of a forced *.params file (readers skip comments). */
static void mark_forced(const char *staging, const struct result *r)
{
	FILE *f = fopen(staging, "a");

	if (!f || fprintf(f, "# FORCED (catacal-calib --force): the acceptance refused this "
	                     "calibration: %s\n",
	                  r->ch->verdict_msg) < 0 ||
	    fclose(f) != 0)
		tool_fail(TOOL_EXIT_IO, "output stage: cannot mark the forced calibration");
}

int main(int argc, char **argv)
{
	struct config cfg;
	struct catacal_pattern pat;
	struct catacal_image img = {0};
	struct catacal_point *pts = NULL;
	struct catacal_diag diag;
	struct catacal_file_set *set;
	struct result r;
	double t0, t;
	int rc, n = 0, i, accept_rc, has_pattern;

	tool_init(argv[0]);
	tool_set_usage_status(TOOL_EXIT_USAGE);
	parse_config(argc, argv, &cfg);
	cfg.chain.mirror_c_mm = cfg.mirror_c_mm; /* the quasi-central extension in the chain */
	cfg.chain.pinhole_offset = cfg.pinhole_offset;
	if (cfg.chain.aspect_rim && (cfg.points || cfg.truth || !cfg.image))
		tool_fail(TOOL_EXIT_USAGE,
		          "--aspect rim measures the rim on the IMAGE it detects the pattern in; with "
		          "--points or --truth give --aspect A");
	memset(&r, 0, sizeof r);
	r.cfg = &cfg;
	r.pat = &pat;
	t0 = tool_now_s();

	if (cfg.overlay && !tool_is_std(cfg.overlay) &&
	    catacal_filetype_of_name(cfg.overlay) == CATACAL_FILETYPE_UNKNOWN)
		tool_fail(TOOL_EXIT_USAGE, "--overlay %s: unknown image file extension: name it .png, "
		          ".jpg, .jpeg, .pgm, .ppm or .pnm", cfg.overlay);

	/* Stage 1: input */
	catacal_pattern_default(&pat);
	has_pattern = cfg.pattern || (!cfg.points && !cfg.truth);
	if (cfg.pattern && (rc = catacal_pattern_read(tool_input(cfg.pattern), &pat, &diag)))
		tool_json_code(rc), tool_fail(TOOL_EXIT_INPUT, "input stage: %s", diag.msg);
	if (cfg.image && (rc = tool_read_image(cfg.image, CATACAL_WANT_GREY8, &img, &diag)))
		tool_json_code(rc), tool_fail(TOOL_EXIT_INPUT, "input stage: %s", diag.msg);
	if (cfg.points &&
	    (rc = catacal_points_read(tool_input(cfg.points), &r.width, &r.height, &pts, &n, &diag)))
		tool_json_code(rc), tool_fail(TOOL_EXIT_INPUT, "input stage: %s", diag.msg);
	if (cfg.truth) {
		struct catacal_truth truth;

		if ((rc = catacal_truth_read(tool_input(cfg.truth), &truth, &diag)))
			tool_json_code(rc), tool_fail(TOOL_EXIT_INPUT, "input stage: %s", diag.msg);
		pts = calloc((size_t)(truth.npoints > 0 ? truth.npoints : 1), sizeof *pts);
		if (!pts)
			tool_die("input stage: out of memory");
		for (i = 0; i < truth.npoints; i++)
			if (truth.points[i].visible) {
				pts[n].line = truth.points[i].line;
				pts[n].circle = truth.points[i].circle;
				memcpy(pts[n].pw, truth.points[i].pw, sizeof pts[n].pw);
				memcpy(pts[n].px, truth.points[i].px, sizeof pts[n].px);
				n++;
			}
		r.width = truth.params.width;
		r.height = truth.params.height;
		if (!cfg.pattern) {
			pat = truth.pattern; /* the pattern the truth was rendered with */
			has_pattern = 1;
		}
		catacal_truth_free(&truth);
	}
	if (img.data) {
		if (r.width && (r.width != img.width || r.height != img.height))
			tool_fail(TOOL_EXIT_INPUT,
			          "input stage: %s is %dx%d but the correspondences are for %dx%d",
			          cfg.image, img.width, img.height, r.width, r.height);
		r.width = img.width;
		r.height = img.height;
	}
	r.t_input = tool_now_s() - t0;

	/* Stages 2-4: detection (and the pixel aspect on the mirror rim), or the given points;
	   the solver chain (through the pattern's glass wall); validation and acceptance */
	if (!pts) {
		rc = catacal_calibrate_image(&img, &pat, &cfg.chain, &r.ch, &diag);
	} else {
		rc = catacal_calibrate_points(pts, n, r.width, r.height, has_pattern ? &pat : NULL,
		                              &cfg.chain, &r.ch, &diag);
		free(pts);
	}
	if (!r.ch)
		tool_die("out of memory");
	tool_json_code(rc);
	tool_json_stage(catacal_chain_stage_name(r.ch->stage));
	pts = r.ch->pts;
	n = r.ch->n;
	if (rc && r.ch->stage <= CATACAL_CHAIN_POINTS) {
		int status = rc == CATACAL_E_NOMEM ? TOOL_EXIT_FAILURE : TOOL_EXIT_NOT_FOUND;

		if (r.ch->stage == CATACAL_CHAIN_POINTS)
			tool_fail(rc == CATACAL_E_NOMEM ? TOOL_EXIT_FAILURE : TOOL_EXIT_INPUT,
			          "input stage: %s", diag.msg);
		if (r.ch->detect_step == CATACAL_CHAIN_ASPECT)
			tool_fail(status, "aspect stage: %s: give --aspect A instead", diag.msg);
		if (r.ch->detect_step == CATACAL_CHAIN_REDETECT)
			tool_fail(status, "detection stage (aspect %.5f): %s; look at what was found "
			          "with --overlay, and check --pattern", r.ch->aspect, diag.msg);
		tool_fail(status, "detection stage: %s; look at what was found with --overlay, and "
		          "check --pattern", diag.msg);
	}
	if (!r.ch->detected && img.data) /* nothing detected: the overlay shows the given points */
		catacal_detect_result_init(r.ch->det, &img, &pat);
	r.t_detect = r.ch->seconds[CATACAL_CHAIN_DETECT] + r.ch->seconds[CATACAL_CHAIN_ASPECT] +
	             r.ch->seconds[CATACAL_CHAIN_REDETECT] + r.ch->seconds[CATACAL_CHAIN_POINTS];
	if (rc && r.ch->stage == CATACAL_CHAIN_SOLVE)
		tool_fail(rc == CATACAL_E_NOMEM ? TOOL_EXIT_FAILURE : TOOL_EXIT_CALIB, "solve: %s",
		          diag.msg);

	if (r.ch->quasi_tried && r.ch->quasi_rc != CATACAL_OK)
		tool_warn("--mirror-tilt: %s", catacal_strerror(r.ch->quasi_rc));
	if (r.ch->lens_note[0])
		tool_warn("%s", r.ch->lens_note);

	if (r.ch->xval_note[0])
		tool_warn("%s", r.ch->xval_note);
	if (r.ch->jk_note[0])
		tool_warn("%s", r.ch->jk_note);
	accept_rc = r.ch->accept_rc;
	r.accepted = accept_rc == CATACAL_OK;
	r.forced = !r.accepted && cfg.force;
	r.t_validate = r.ch->seconds[CATACAL_CHAIN_VALIDATE] + r.ch->seconds[CATACAL_CHAIN_ACCEPT];
	if (r.ch->cr.refined && r.ch->cr.lm.stop == CATACAL_SOLVE_STOP_MAXITER)
		tool_warn("the joint refinement hit its iteration limit: the result may be inexact");
	tool_json_stage("output");
	tool_json_code(0);

	/* Stage 5: output, as a set: every file staged, then all renamed, or none */
	t = tool_now_s();
	set = catacal_file_set_new();
	if (!set)
		tool_die("out of memory");
	if ((r.accepted || r.forced) && (cfg.output || cfg.opencv || cfg.kalibr)) {
		struct catacal_params params;
		struct catacal_params_quasi qx;
		const char *staging;

		catacal_chain_params_quasi(r.ch, r.width, r.height, &params, &qx);
		if (cfg.output) {
			staging = stage_output(set, cfg.output);
			if (catacal_params_write_quasi(staging, &params, &qx, &diag))
				tool_fail(TOOL_EXIT_IO, "output stage: %s: %s", cfg.output, diag.msg);
			if (r.forced)
				mark_forced(staging, &r);
		}
		if (cfg.opencv &&
		    catacal_export_opencv_quasi(stage_output(set, cfg.opencv), &params, &qx, &diag))
			tool_fail(TOOL_EXIT_IO, "output stage: %s: %s", cfg.opencv, diag.msg);
		if (cfg.kalibr &&
		    catacal_export_kalibr_quasi(stage_output(set, cfg.kalibr), &params, &qx, cfg.rostopic,
		                                &diag))
			tool_fail(TOOL_EXIT_IO, "output stage: %s: %s", cfg.kalibr, diag.msg);
	}
	if (cfg.overlay && write_overlay(cfg.overlay, stage_output(set, cfg.overlay), &img, r.ch->det,
	                                 &r.ch->model, pts, n, &diag))
		tool_fail(TOOL_EXIT_IO, "output stage: overlay %s: %s", cfg.overlay, diag.msg);
	r.t_output = tool_now_s() - t;
	r.t_total = tool_now_s() - t0;
	if (cfg.json && !tool_is_std(cfg.json))
		emit(stage_output(set, cfg.json), report_json, &r);
	if (cfg.report && !tool_is_std(cfg.report))
		emit(stage_output(set, cfg.report), report_text, &r);
	if (catacal_file_set_commit(set, &diag))
		tool_fail(TOOL_EXIT_IO, "output stage: %s (no output changed)", diag.msg);
	catacal_file_set_free(set);
	if (cfg.json && !tool_is_std(cfg.json))
		tool_json_target(NULL, "catacal_calib", 1); /* written: a later failure keeps it */
	if (tool_flush_stdout())
		exit(TOOL_EXIT_IO);
	if (tool_is_std(cfg.json)) {
		tool_json_target(NULL, "catacal_calib", 1);
		report_json(stdout, &r);
	}
	if (tool_is_std(cfg.report))
		report_text(stdout, &r);
	else if (!cfg.report && !cfg.quiet && !tool_stdout_taken())
		report_text(stdout, &r); /* never mixed into an output on stdout */

	catacal_image_free(&img);
	if (r.accepted) {
		catacal_chain_free(r.ch); /* also frees pts */
		return TOOL_EXIT_OK;
	}
	/* the verdict lives in the chain: warn before it is freed */
	if (r.forced)
		tool_warn("--force: writing a refused calibration (marked as forced): %s",
		          r.ch->verdict_msg);
	else
		tool_warn("%s; nothing written%s", r.ch->verdict_msg,
		          cfg.output || cfg.opencv || cfg.kalibr ? " (the old calibration files are kept)"
		                                                 : "");
	catacal_chain_free(r.ch);
	return accept_rc == CATACAL_E_SOLVE_POOR_FIT ? TOOL_EXIT_POOR_FIT : TOOL_EXIT_CALIB;
}
