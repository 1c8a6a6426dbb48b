/*
 * catacal-detect: find the pattern in an image and print its correspondences
 * (include/catacal/detect.h).
 */
#include <getopt.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#ifndef M_PI
#define M_PI 3.14159265358979323846
#endif

#include "catacal.h"
#include "eval.h"
#include "tool.h"
#include "tool_status.h"

static void usage(void)
{
	printf("Usage: %s [OPTIONS] IMAGE\n"
	       "Detect the cylindrical pattern in IMAGE (PNG, JPEG, PGM or PPM) and print the\n"
	       "intersections it found: 'j i X_w Y_w Z_w u v' per line (mm, px).\n"
	       "\n"
	       "Options:\n"
	       "  -p, --pattern FILE     the printed pattern (*.pattern; default: the paper's)\n"
	       "  -o, --output FILE      write the points to FILE (catacal_points text format;\n"
	       "      --points FILE      the old name of -o)\n"
	       "  -j, --json FILE        the result as JSON (catacal_detect 1), also on failure\n"
	       "      --overlay FILE     write a picture of the detection (.png, .jpg, .ppm)\n"
	       "      --truth FILE       compare with a render's ground truth (catacal-render -t)\n"
	       "      --stages           print the time and count of every stage\n"
	       "  -v, --verbose          print the lines and ellipses found\n"
	       "      --rim              also estimate the pixel aspect ratio from the mirror rim\n"
	       "      --aspect A         pixel aspect ratio alpha_v / alpha_u (default 1)\n"
	       "  -q, --quiet            do not print the points\n"
	       "  -h, --help             this help\n"
	       "  -V, --version          version\n"
	       "\n"
	       "Any FILE or IMAGE may be '-': stdin for one input, stdout for one output (then\n"
	       "nothing else is printed there).\n\n"
	       TOOL_EXIT_HELP,
	       tool_name());
}

/* --rim's answer, for the JSON */
struct rim_result {
	int asked, rc;
	double aspect;
};

/* The detection as JSON (catacal_detect 1), to @p path ("-": stdout), atomically. */
static void write_json(const char *path, const char *input, const struct catacal_image *img,
                       const struct catacal_detect_result *res, const struct catacal_point *pts,
                       int rc, const struct rim_result *rim)
{
	struct catacal_diag diag;
	char *buf = NULL, line[512];
	size_t len = 0;
	FILE *f = open_memstream(&buf, &len);
	int k;

	if (!f)
		tool_die("out of memory");
	tool_json_head(f, rc == CATACAL_OK);
	if (rc)
		fprintf(f, ",\n  \"error\": {\"exit_status\": 1, \"code\": %d, \"code_text\": ", rc),
		    tool_json_str(f, catacal_strerror(rc)), fprintf(f, ", \"stage\": "),
		    tool_json_str(f, catacal_detect_stage_name(res->failed_stage)),
		    fprintf(f, ", \"message\": "),
		    tool_json_str(f, catacal_detect_describe(res, line, sizeof line)), fprintf(f, "}");
	fprintf(f, ",\n  \"input\": ");
	tool_json_str(f, input);
	fprintf(f, ",\n  \"image_width\": %d,\n  \"image_height\": %d,\n  \"summary\": ",
	        img->width, img->height);
	tool_json_str(f, catacal_detect_describe(res, line, sizeof line));
	fprintf(f, ",\n  \"centre\": [");
	tool_json_num(f, res->centre[0]);
	fprintf(f, ", ");
	tool_json_num(f, res->centre[1]);
	fprintf(f, "],\n  \"lines\": %d,\n  \"circles\": %d,\n  \"stages\": [", res->nlines,
	        res->ncircles);
	for (k = 0; k < CATACAL_DETECT_NSTAGES; k++) {
		fprintf(f, "%s{\"name\": \"%s\", \"seconds\": ", k ? ", " : "",
		        catacal_detect_stage_name(k));
		tool_json_num(f, res->seconds[k]);
		fprintf(f, ", \"count\": %d}", res->count[k]);
	}
	fprintf(f, "],\n  \"rim_aspect\": ");
	if (rim->asked && rim->rc == CATACAL_OK)
		tool_json_num(f, rim->aspect);
	else
		fprintf(f, "null");
	fprintf(f, ",\n  \"points\": [");
	for (k = 0; rc == CATACAL_OK && k < res->npoints; k++) {
		fprintf(f, "%s\n    {\"line\": %d, \"circle\": %d, \"X\": ", k ? "," : "",
		        pts[k].line, pts[k].circle);
		tool_json_num(f, pts[k].pw[0]);
		fprintf(f, ", \"Y\": ");
		tool_json_num(f, pts[k].pw[1]);
		fprintf(f, ", \"Z\": ");
		tool_json_num(f, pts[k].pw[2]);
		fprintf(f, ", \"u\": ");
		tool_json_num(f, pts[k].px[0]);
		fprintf(f, ", \"v\": ");
		tool_json_num(f, pts[k].px[1]);
		fprintf(f, "}");
	}
	fprintf(f, "\n  ]\n}\n");
	if (fclose(f) != 0)
		tool_die("out of memory");
	if (tool_is_std(path)) {
		if (fwrite(buf, 1, len, stdout) != len || fflush(stdout) != 0)
			tool_die_perror("stdout");
	} else if (catacal_file_write_atomic(path, buf, len, &diag)) {
		tool_die("%s", diag.msg);
	}
	free(buf);
}

enum { OPT_PATTERN = 256, OPT_OVERLAY, OPT_TRUTH, OPT_STAGES, OPT_RIM, OPT_ASPECT };

static const struct option opts[] = {
	{"pattern", required_argument, NULL, 'p'},
	{"output", required_argument, NULL, 'o'},
	{"points", required_argument, NULL, 'o'},
	{"json", required_argument, NULL, 'j'},
	{"overlay", required_argument, NULL, OPT_OVERLAY},
	{"truth", required_argument, NULL, OPT_TRUTH},
	{"stages", no_argument, NULL, OPT_STAGES},
	{"verbose", no_argument, NULL, 'v'},
	{"rim", no_argument, NULL, OPT_RIM},
	{"aspect", required_argument, NULL, OPT_ASPECT},
	{"quiet", no_argument, NULL, 'q'},
	{"help", no_argument, NULL, 'h'},
	{"version", no_argument, NULL, 'V'},
	{NULL, 0, NULL, 0},
};

/* What the command line asks for. */
struct config {
	const char *image, *pattern_path, *points_path, *overlay_path, *truth_path, *json_path;
	int quiet, stages, verbose, rim;
	struct catacal_detect_params params;
	FILE *out; /* the text: /dev/null when an output has stdout */
};

/* The command line into @p g, its defaults first; fails with status 2 on a bad one. */
static void parse_args(int argc, char **argv, struct config *g)
{
	int c;

	memset(g, 0, sizeof *g);
	g->out = stdout;
	catacal_detect_params_default(&g->params);
	g->params.clock = catacal_detect_host_clock;
	while ((c = getopt_long(argc, argv, "p:o:j:qvhV", opts, NULL)) != -1) {
		switch (c) {
		case 'p': g->pattern_path = optarg; break;
		case 'j': g->json_path = optarg; break;
		case 'o': g->points_path = optarg; break;
		case OPT_OVERLAY: g->overlay_path = optarg; break;
		case OPT_TRUTH: g->truth_path = optarg; break;
		case OPT_STAGES: g->stages = 1; break;
		case 'q': g->quiet = 1; break;
		case 'v': g->verbose = 1; break;
		case OPT_RIM: g->rim = 1; break;
		case OPT_ASPECT: g->params.aspect = tool_parse_double("--aspect", optarg); break;
		case 'h': usage(); exit(0);
		case 'V': tool_version();
		default: tool_fail(TOOL_EXIT_USAGE, "a bad option (try --help)");
		}
	}
	if (optind != argc - 1)
		tool_fail(TOOL_EXIT_USAGE, "one IMAGE expected (try --help)");
	g->image = argv[optind];
	if (tool_is_std(g->image) + tool_is_std(g->pattern_path) + tool_is_std(g->truth_path) > 1)
		tool_fail(TOOL_EXIT_USAGE, "only one input can be '-' (stdin)");
	if (tool_is_std(g->points_path) + tool_is_std(g->overlay_path) + tool_is_std(g->json_path) >
	    1)
		tool_fail(TOOL_EXIT_USAGE, "only one output can be '-' (stdout)");
	if (tool_is_std(g->json_path))
		tool_claim_stdout("--json");
	if (tool_is_std(g->json_path) || tool_is_std(g->points_path) ||
	    tool_is_std(g->overlay_path)) {
		g->out = fopen("/dev/null", "w"); /* text never mixed into an output on stdout */
		if (!g->out)
			tool_die_perror("/dev/null");
	}
}

/* --stages: the time and count of every stage. */
static void print_stages(FILE *out, const struct catacal_detect_result *res)
{
	double total = 0.0;
	int k;

	fprintf(out, "# stage        ms  count\n");
	for (k = 0; k < CATACAL_DETECT_NSTAGES; k++) {
		total += res->seconds[k];
		fprintf(out, "# %-10s %6.2f  %d\n", catacal_detect_stage_name(k),
		        1e3 * res->seconds[k], res->count[k]);
	}
	fprintf(out, "# total      %6.2f\n", 1e3 * total);
}

/* --verbose: the levels, the lines and the ellipses found. */
static void print_found(FILE *out, const struct catacal_detect_result *res)
{
	int k;

	fprintf(out, "# levels: dark %.0f, bright %.0f, noise %.2f; disc (%.3f, %.3f) radius %.2f, "
	       "blur %.2f px\n",
	       res->dark_level, res->bright_level, res->noise_sigma, res->centre_init[0],
	       res->centre_init[1], res->disc_radius, res->blur_px);
	for (k = 0; k < res->nlines; k++) {
		const struct catacal_detect_line *l = &res->lines[k];

		fprintf(out, "# line %2d: j %2d azimuth %8.4f deg, hough %8.4f, strength %8.1f, r "
		       "%.1f..%.1f%s, %d/%d samples, rms %.3f px\n",
		       k, l->index, l->azimuth * 180 / M_PI, l->theta_hough * 180 / M_PI,
		       l->strength, l->r_min, l->r_max, l->clipped ? " (clipped)" : "",
		       l->inliers, l->samples, l->rms_px);
	}
	for (k = 0; k < res->ncircles; k++) {
		const struct catacal_detect_ellipse *e = &res->circles[k];

		fprintf(out, "# circle %d: i %d hough r %.2f strength %.3f; centre (%.3f, %.3f) "
		        "a %.3f b %.3f, %d/%d samples, rms %.3f px, coverage %.2f\n",
		        k, e->index, e->radius_hough, e->strength, e->centre[0], e->centre[1], e->a,
		        e->b, e->inliers, e->samples, e->rms_px, e->coverage);
	}
	fprintf(out, "# band outer edge %.1f px; %d lines and %d circles rejected\n",
	       res->band_outer_px, res->lines_rejected, res->circles_rejected);
}

/* --rim: the pixel aspect ratio from the mirror's rim (after a detection, @p rc OK). */
static void measure_rim(FILE *out, const struct catacal_image *img,
                        const struct catacal_detect_result *res, int rc, struct rim_result *rim)
{
	struct catacal_detect_ellipse e;
	size_t bytes = catacal_detect_workspace_bytes(img->width, img->height);
	void *ws = malloc(bytes);
	double aspect;
	int rrc;

	if (!ws)
		tool_die("out of memory");
	rrc = rc == CATACAL_OK ? catacal_detect_rim_aspect(img, res->centre, res->band_outer_px, ws,
	                                                   bytes, &e, &aspect)
	                       : rc;
	rim->rc = rrc;
	rim->aspect = aspect;
	if (rrc == CATACAL_OK)
		fprintf(out, "# rim: centre (%.3f, %.3f), axes %.3f x %.3f px, %d rays; aspect "
		       "alpha_v/alpha_u %.5f\n",
		       e.centre[0], e.centre[1], e.a, e.b, e.samples, aspect);
	else
		fprintf(out, "# rim: %s\n", catacal_strerror(rrc));
	free(ws);
}

/* --truth: the points against a render's ground truth. */
static void compare_truth(FILE *out, const char *path, const struct catacal_detect_result *res,
                          const struct catacal_point *pts, int npoints)
{
	struct catacal_truth t;
	struct eval_stats s;
	struct catacal_diag diag;
	int k;

	if (catacal_truth_read(tool_input(path), &t, &diag))
		tool_fail(TOOL_EXIT_INPUT, "%s", diag.msg);
	eval_points(&t, pts, npoints, 1.0, &s);
	fprintf(out, "# truth: %d points (%d visible in the truth), %d agree within 1 px, %d do "
	       "not, %d not visible in the truth; line shift %d\n",
	       s.npoints, s.nvisible, s.matched, s.wrong, s.invisible, s.shift);
	fprintf(out, "# error: rms %.4f px, max %.4f px, mean (%+.4f, %+.4f) px\n", s.rms, s.max,
	       s.mean_dx, s.mean_dy);
	for (k = 0; k < t.pattern.horizontal_lines; k++)
		if (s.circle_n[k])
			fprintf(out, "#   circle %d: %d points, rms %.4f px\n", k, s.circle_n[k],
			       s.circle_rms[k]);
	fprintf(out, "# centre error (%+.4f, %+.4f) px\n", res->centre[0] - t.params.model.u0,
	       res->centre[1] - t.params.model.v0);
	catacal_truth_free(&t);
}

/* -o and --overlay: the points (after a detection) and the picture. */
static void write_outputs(const struct config *g, const struct catacal_image *img,
                          const struct catacal_detect_result *res,
                          const struct catacal_point *pts, int rc)
{
	struct catacal_image pic;
	struct catacal_diag diag;

	if (g->points_path && rc == CATACAL_OK &&
	    catacal_points_write(tool_stage(NULL, g->points_path), img->width, img->height, pts,
	                         res->npoints, &diag))
		tool_fail(TOOL_EXIT_IO, "%s", diag.msg);
	if (g->overlay_path) {
		if (catacal_overlay_draw(img, res, pts, rc == CATACAL_OK ? res->npoints : 0, NULL,
		                         NULL, &pic) != CATACAL_OK)
			tool_die("cannot draw the overlay");
		if (tool_is_std(g->overlay_path)
		        ? tool_write_image("-", tool_stage(NULL, "-"), &pic, &diag)
		        : catacal_image_write(g->overlay_path, &pic, 0, &diag))
			tool_fail(TOOL_EXIT_IO, "%s", diag.msg);
		catacal_image_free(&pic);
	}
}

int main(int argc, char **argv)
{
	struct config g;
	struct catacal_detect_result *res;
	struct catacal_pattern pat;
	struct catacal_image img;
	struct catacal_point *pts;
	struct catacal_diag diag;
	char line[512];
	struct rim_result rim = {0, 0, 0.0};
	int rc, k;

	tool_init(argv[0]);
	tool_json_prescan(argc, argv, "catacal_detect", 1);
	tool_json_stage("usage");
	parse_args(argc, argv, &g);

	/* Step 1. The inputs: the pattern and the image. */
	tool_json_stage("input");
	if (g.pattern_path) {
		if ((rc = catacal_pattern_read(tool_input(g.pattern_path), &pat, &diag)))
			tool_json_code(rc), tool_fail(TOOL_EXIT_INPUT, "%s", diag.msg);
	} else {
		catacal_pattern_default(&pat);
	}
	if ((rc = tool_read_image(g.image, CATACAL_WANT_GREY8, &img, &diag)))
		tool_json_code(rc), tool_fail(rc == CATACAL_E_NOMEM ? TOOL_EXIT_FAILURE : TOOL_EXIT_INPUT,
		                              "%s", diag.msg);

	/* Step 2. Detect. */
	res = malloc(sizeof *res);
	pts = calloc((size_t)catacal_pattern_points(&pat), sizeof *pts);
	if (!res || !pts)
		tool_die("out of memory");
	if (catacal_detect_params_check(&g.params))
		tool_fail(TOOL_EXIT_USAGE, "--aspect must be in 0.5 .. 2");
	rc = catacal_detect_image(&img, &pat, &g.params, res, pts, catacal_pattern_points(&pat));

	/* Step 3. The text: what was found, the points, the rim, the truth. */
	if (g.stages)
		print_stages(g.out, res);
	fprintf(g.out, "# %s: %s\n", g.image, catacal_detect_describe(res, line, sizeof line));
	if (g.verbose)
		print_found(g.out, res);
	if (rc == CATACAL_OK && !g.quiet)
		for (k = 0; k < res->npoints; k++)
			fprintf(g.out, "%d %d %.3f %.3f %.3f %.4f %.4f\n", pts[k].line,
			        pts[k].circle, pts[k].pw[0], pts[k].pw[1], pts[k].pw[2], pts[k].px[0],
			        pts[k].px[1]);
	rim.asked = g.rim;
	if (g.rim)
		measure_rim(g.out, &img, res, rc, &rim);
	if (g.truth_path)
		compare_truth(g.out, g.truth_path, res, pts, rc == CATACAL_OK ? res->npoints : 0);

	/* Step 4. The outputs, the JSON last. */
	tool_json_stage("output");
	write_outputs(&g, &img, res, pts, rc);
	if (tool_flush_stdout())
		exit(TOOL_EXIT_IO);
	if (g.json_path) {
		tool_json_target(NULL, "catacal_detect", 1);
		write_json(g.json_path, g.image, &img, res, pts, rc, &rim);
	}
	if (g.out != stdout)
		fclose(g.out);
	catacal_image_free(&img);
	free(pts);
	free(res);
	if (rc == CATACAL_OK)
		return TOOL_EXIT_OK;
	return rc == CATACAL_E_NOMEM ? TOOL_EXIT_FAILURE : TOOL_EXIT_NOT_FOUND;
}
