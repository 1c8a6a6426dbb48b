/*
 * catacal-lut: build an unwarp table for one view of a calibrated camera and write it.
 */
#include <getopt.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "catacal.h"
#include "tool.h"
#include "tool_status.h"

static void usage(void)
{
	printf("Usage: %s PARAMS --view KIND [VIEW OPTIONS] -o VIEW.lut\n"
	       "Build a lookup table that unwarps frames of the calibrated camera PARAMS.\n"
	       "Views are in the mirror frame: azimuth 0 along +u of the source image,\n"
	       "counter-clockwise seen from above; angles in degrees.\n\n"
	       "      --view KIND          pano (cylindrical), equirect, perspective or ground\n"
	       "                           (-v KIND: the old spelling, kept)\n"
	       "  -o, --output FILE        the table to write (atomically)\n"
	       "  -j, --json FILE          the summary as JSON (catacal_lut 1), also on failure\n"
	       "      --source WxH         frame size (default: the calibration's image size)\n"
	       "      --rim PX             mirror rim radius in the frame; beyond is outside\n"
	       "      --disc PX            camera reflection radius; nearer is outside\n"
	       "  pano, equirect:\n"
	       "      --width N            default 1440\n"
	       "      --height N           default: square pixels at the horizon\n"
	       "      --azimuth-start DEG  azimuth of the left edge (default 180)\n"
	       "      --azimuth-range DEG  default 360\n"
	       "      --elev-min DEG       bottom edge (default -50)\n"
	       "      --elev-max DEG       top edge (default 20)\n"
	       "      --flip               mirror image (default: reads like the world)\n"
	       "  perspective:\n"
	       "      --width N, --height N  default 640 x 480\n"
	       "      --yaw DEG            azimuth of the optical axis (default 0)\n"
	       "      --pitch DEG          elevation of the optical axis (default 0)\n"
	       "      --roll DEG           about the optical axis, right side down (default 0)\n"
	       "      --fov DEG            horizontal field of view (default 90)\n"
	       "  ground (bird's-eye view of the floor, like a map):\n"
	       "      --camera-height MM   height of the mirror focus above the floor (default 300)\n"
	       "      --extent MM          side of the square shown (default 2000)\n"
	       "      --mm-per-px MM       default 5\n"
	       "      --heading DEG        azimuth of the map's up direction (default 0)\n\n"
	       "  -q, --quiet              no summary\n"
	       "  -h, --help               this help\n"
	       "  -V, --version            version\n\n"
	       "PARAMS and FILE may be '-' (stdin, stdout; nothing else is then printed there).\n"
	       "PARAMS must be physically plausible for its image size (centre inside the image,\n"
	       "a focal length of a real lens, the horizon at least 1 px from the centre);\n"
	       "otherwise nothing is written and the old table is kept.\n"
	       TOOL_EXIT_HELP,
	       tool_name());
}

/* getopt values: the view options of catacal/lut.h from O_VIEW on */
enum { O_SOURCE = 256, O_VIEW = 512 };

static const struct option fixed[] = {
	{"view", required_argument, NULL, 'v'},
	{"output", required_argument, NULL, 'o'},
	{"json", required_argument, NULL, 'j'},
	{"source", required_argument, NULL, O_SOURCE},
	{"quiet", no_argument, NULL, 'q'},
	{"help", no_argument, NULL, 'h'},
	{"version", no_argument, NULL, 'V'},
};
enum { NFIXED = sizeof fixed / sizeof fixed[0] };

/* What the command line asks for. */
struct config {
	const char *input, *kind_name, *output, *source, *json;
	const char *given[CATACAL_VIEW_OPT_COUNT]; /* the view options' values, "" for a switch */
	int quiet;
};

/* The command line into @p g: the fixed options and one per view option of catacal/lut.h;
 * fails with status 2 on a bad one. */
static void parse_args(int argc, char **argv, struct config *g)
{
	struct option opts[NFIXED + CATACAL_VIEW_OPT_COUNT + 1];
	int c, i;

	memset(g, 0, sizeof *g);
	memset(opts, 0, sizeof opts);
	memcpy(opts, fixed, sizeof fixed);
	for (i = 0; i < CATACAL_VIEW_OPT_COUNT; i++) {
		int is_switch;

		opts[NFIXED + i].name = catacal_view_option_name(i, &is_switch, NULL);
		opts[NFIXED + i].has_arg = is_switch ? no_argument : required_argument;
		opts[NFIXED + i].val = O_VIEW + i;
	}
	tool_json_prescan(argc, argv, "catacal_lut", 1);
	tool_json_stage("usage");
	while ((c = getopt_long(argc, argv, "v:o:j:qhV", opts, NULL)) != -1) {
		switch (c) {
		case 'v': g->kind_name = optarg; break;
		case 'o': g->output = optarg; break;
		case 'j': g->json = optarg; break;
		case O_SOURCE: g->source = optarg; break;
		case 'q': g->quiet = 1; break;
		case 'h': usage(); exit(EXIT_SUCCESS);
		case 'V': tool_version();
		default:
			if (c >= O_VIEW && c < O_VIEW + CATACAL_VIEW_OPT_COUNT) {
				g->given[c - O_VIEW] = optarg ? optarg : "";
				break;
			}
			tool_fail(TOOL_EXIT_USAGE, "a bad option (try --help)");
		}
	}
	if (optind != argc - 1)
		tool_fail(TOOL_EXIT_USAGE, "expected one PARAMS file (try --help)");
	g->input = argv[optind];
	if (!g->kind_name)
		tool_fail(TOOL_EXIT_USAGE, "--view is required: pano, equirect, perspective or ground");
	if (!g->output)
		tool_fail(TOOL_EXIT_USAGE, "-o VIEW.lut is required");
	if (tool_is_std(g->output) && tool_is_std(g->json))
		tool_fail(TOOL_EXIT_USAGE, "only one output can be '-' (stdout)");
	if (tool_is_std(g->output) || tool_is_std(g->json))
		g->quiet = 1; /* the summary never mixed into an output on stdout */
}

/* The calibration (single-viewpoint or quasi-central), refused if absurd. */
static void read_camera(const char *path, struct catacal_params *params,
                        struct catacal_quasi *quasi)
{
	struct catacal_params_quasi qx; /* a quasi-central calibration (catacal/quasi.h) */
	struct catacal_diag diag;
	int rc;

	rc = catacal_params_read_quasi(tool_input(path), params, &qx, &diag);
	if (rc)
		tool_json_code(rc), tool_fail(TOOL_EXIT_INPUT, "%s", diag.msg);
	catacal_params_quasi_model(params, &qx, quasi);
	/* a finite but absurd model (u0 = 1e300, alpha = 1e-300, k = 1e308) makes no table */
	rc = catacal_validate_plausible(&params->model, params->width, params->height, NULL, &diag);
	if (rc)
		tool_json_code(rc),
		    tool_fail(TOOL_EXIT_INPUT, "%s: %s; no table written", path, diag.msg);
}

/* The view and the source frames as the options say, checked. */
static void make_view(const struct config *g, const struct catacal_params *params,
                      struct catacal_view *view, struct catacal_lut_source *src)
{
	struct catacal_diag diag;
	int sw = params->width, sh = params->height, i;

	if (catacal_view_kind_parse(g->kind_name, view))
		tool_fail(TOOL_EXIT_USAGE,
		          "--view %s: not a view (pano, equirect, perspective or ground)", g->kind_name);
	if (g->source)
		tool_parse_size("--source", g->source, CATACAL_LUT_MAX_SRC_DIM, &sw, &sh);
	catacal_lut_source_default(src, sw, sh);
	for (i = 0; i < CATACAL_VIEW_OPT_COUNT; i++) {
		int is_switch;
		const char *name = catacal_view_option_name(i, &is_switch, NULL);

		if (g->given[i] &&
		    catacal_view_option_set(view, src, i, is_switch ? NULL : g->given[i], &diag))
			tool_fail(TOOL_EXIT_USAGE, "--%s: %s", name, diag.msg);
	}
	if (catacal_lut_source_check(src))
		tool_fail(TOOL_EXIT_USAGE,
		          "source %dx%d, rim %g px, disc %g px: sides must be 2 .. %d and the rim "
		          "beyond the disc",
		          sw, sh, src->rim_radius_px, src->disc_radius_px, CATACAL_LUT_MAX_SRC_DIM);

	if (catacal_view_check(view))
		tool_fail(TOOL_EXIT_USAGE, "%s view: an option is out of range (see --help; %s)",
		          g->kind_name, catacal_view_option_ranges());
}

/* Build the table into its output, committed like every set (stale temps of killed runs go
 * first); the seconds it took. */
static double build_table(const char *output, const struct catacal_quasi *quasi,
                          const struct catacal_lut_source *src, const struct catacal_view *view,
                          struct catacal_lut *lut)
{
	struct catacal_file_set *set = catacal_file_set_new();
	struct catacal_diag diag;
	const char *staging;
	double t0, seconds;
	int rc;

	if (!set)
		tool_die("out of memory");
	staging = tool_stage(set, output);
	t0 = tool_now_s();
	rc = catacal_lut_make_file_quasi(staging, quasi, src, view, lut, &diag);
	seconds = tool_now_s() - t0;
	tool_json_code(rc);
	if (rc == CATACAL_E_IO)
		tool_fail(TOOL_EXIT_IO, "%s: %s", output, diag.msg);
	if (rc)
		tool_fail(rc == CATACAL_E_NOMEM ? TOOL_EXIT_FAILURE : TOOL_EXIT_INPUT,
		          "building the table: %s", catacal_strerror(rc));
	tool_json_stage("output");
	if (catacal_file_set_commit(set, &diag))
		tool_fail(TOOL_EXIT_IO, "%s", diag.msg);
	catacal_file_set_free(set);
	return seconds;
}

/* --json: what was built (catacal_lut 1). */
static void write_json(const struct config *g, const struct catacal_lut *lut,
                       const struct catacal_lut_source *src, size_t outside, double seconds)
{
	size_t n = (size_t)lut->width * (size_t)lut->height, len = 0;
	struct catacal_diag diag;
	char *buf = NULL;
	FILE *f;

	tool_json_target(NULL, "catacal_lut", 1);
	f = open_memstream(&buf, &len);
	if (!f)
		tool_die("out of memory");
	tool_json_head(f, 1);
	fprintf(f, ",\n  \"input\": ");
	tool_json_str(f, g->input);
	fprintf(f, ",\n  \"output\": ");
	tool_json_str(f, g->output);
	fprintf(f, ",\n  \"view\": ");
	tool_json_str(f, g->kind_name);
	fprintf(f, ",\n  \"width\": %d,\n  \"height\": %d,\n  \"source_width\": %d,\n"
	           "  \"source_height\": %d,\n  \"frac_bits\": %d,\n  \"outside_fraction\": ",
	        lut->width, lut->height, src->width, src->height, lut->frac_bits);
	tool_json_num(f, (double)outside / (double)n);
	fprintf(f, ",\n  \"bytes\": %zu,\n  \"seconds\": ", 128 + 4 * n + 4);
	tool_json_num(f, seconds);
	fprintf(f, "\n}\n");
	if (fclose(f) != 0)
		tool_die("out of memory");
	if (tool_is_std(g->json) ? fwrite(buf, 1, len, stdout) != len || fflush(stdout) != 0
	                         : catacal_file_write_atomic(g->json, buf, len, &diag) != CATACAL_OK)
		tool_fail(TOOL_EXIT_IO, "--json %s: %s", g->json,
		          tool_is_std(g->json) ? "write failed" : diag.msg);
	free(buf);
}

int main(int argc, char **argv)
{
	struct config g;
	struct catacal_params params;
	struct catacal_quasi quasi;
	struct catacal_lut_source src;
	struct catacal_view view;
	struct catacal_lut lut;
	double seconds;
	size_t n, i, outside = 0;

	tool_init(argv[0]);
	tool_set_usage_status(TOOL_EXIT_USAGE);
	parse_args(argc, argv, &g);
	tool_json_stage("input");
	read_camera(g.input, &params, &quasi);
	tool_json_stage("view");
	make_view(&g, &params, &view, &src);
	tool_json_stage("tables");
	seconds = build_table(g.output, &quasi, &src, &view, &lut);
	n = (size_t)lut.width * (size_t)lut.height;
	for (i = 0; i < n; i++)
		outside += lut.entries[i] == CATACAL_LUT_OUTSIDE;
	if (tool_flush_stdout())
		exit(TOOL_EXIT_IO);
	if (g.json)
		write_json(&g, &lut, &src, outside, seconds);
	if (!g.quiet)
		printf("%s: %s %dx%d from %dx%d frames, %d fractional bits, %.1f %% outside, "
		       "%zu bytes, built and written in %.2f ms%s\n",
		       g.output, g.kind_name, lut.width, lut.height, src.width, src.height,
		       lut.frac_bits, 100.0 * (double)outside / (double)n, 128 + 4 * n + 4,
		       1e3 * seconds,
		       catacal_quasi_is_aligned(&quasi) ? "" : " (quasi-central model: tilted mirror)");
	if (outside == n)
		tool_warn("every pixel of the view is outside the mirror or the frame");
	catacal_lut_free(&lut);
	return EXIT_SUCCESS;
}
