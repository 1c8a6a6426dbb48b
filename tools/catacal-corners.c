/*
 * catacal-corners: find a planar checkerboard in images and write the corner file
 * (include/catacal/corners.h).
 */
#include <getopt.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "catacal.h"
#include "tool.h"
#include "tool_status.h"

static void usage(void)
{
	printf("Usage: %s --board COLSxROWS --square MM [OPTIONS] IMAGE... [-o FILE]\n"
	       "Find a planar checkerboard of COLS x ROWS inner corners in each IMAGE (PNG,\n"
	       "JPEG, PGM or PPM; all of one size) and write their corners to FILE in the\n"
	       "catacal_corners text format. The finder joins saddle points through their\n"
	       "nearest neighbours, so boards bent and shrunk by a mirror are found. An image\n"
	       "where the board is not found whole is kept in the file with no corners.\n"
	       "\n"
	       "Options:\n"
	       "      --board CxR        inner corners of the board (each 2 .. 64); required\n"
	       "      --square MM        square size in mm (> 0); required\n"
	       "  -o, --output FILE      write the corner file (atomically; \"-\": stdout)\n"
	       "  -j, --json FILE        what was found, as JSON (catacal_corners 1; \"-\":\n"
	       "                         stdout): per image the corners or why not; also on\n"
	       "                         failure (exit status, code, stage)\n"
	       "      --blur PX          Gaussian blur before the saddle response (default 1)\n"
	       "      --contrast LEVELS  least bright/dark difference at a corner (default 20)\n"
	       "      --partial          accept boards with holes (the corners found)\n"
	       "  -v, --verbose          print what the finder saw in each image\n"
	       "  -q, --quiet            print only the errors\n"
	       "  -h, --help             this help\n"
	       "  -V, --version          version\n"
	       "\n"
	       "One line per image on stdout: 'IMAGE: N corners' or 'IMAGE: not found: why'\n"
	       "(none when an output goes to stdout). An IMAGE '-' is read from stdin.\n"
	       "Exit status: 0 the board was found in at least one image; 2 bad option or\n"
	       "argument; 3 unreadable or invalid image (or images of different sizes); 4 the\n"
	       "board was found in no image; 7 the output cannot be written (the old one kept);\n"
	       "1 other failure (out of memory).\n",
	       tool_name());
}

enum { OPT_BOARD = 256, OPT_SQUARE, OPT_BLUR, OPT_CONTRAST, OPT_PARTIAL };

/* What the finder said about one image, for the JSON. */
struct outcome {
	int rc;                        /* catacal_corners_find()'s code */
	char msg[CATACAL_DIAG_MAX];    /* its message when not found */
	struct catacal_corner_info info;
};

static void write_json(FILE *f, const struct catacal_corner_set *set,
                       const struct outcome *res, int found, const struct catacal_corner_options *o)
{
	int k, c;

	tool_json_head(f, found > 0);
	if (!found) /* exit status 4: the failure's members, and what each image said */
		fprintf(f, ",\n  \"error\": {\"exit_status\": %d, \"code\": %d, \"code_text\": ",
		        TOOL_EXIT_NOT_FOUND, CATACAL_E_CORNERS_NONE),
		    tool_json_str(f, catacal_strerror(CATACAL_E_CORNERS_NONE)),
		    fprintf(f, ", \"stage\": \"find\", \"message\": \"the board was found in no image\"}");
	fprintf(f, ",\n  \"board\": {\"cols\": %d, \"rows\": %d, \"square_mm\": ", set->cols,
	        set->rows);
	tool_json_num(f, set->square_mm);
	fprintf(f, "},\n  \"image_width\": %d,\n  \"image_height\": %d,\n", set->width, set->height);
	fprintf(f, "  \"options\": {\"blur_px\": ");
	tool_json_num(f, o->blur_px);
	fprintf(f, ", \"min_contrast\": ");
	tool_json_num(f, o->min_contrast);
	fprintf(f, ", \"partial\": %s},\n", o->allow_partial ? "true" : "false");
	fprintf(f, "  \"images\": %d,\n  \"found\": %d,\n  \"views\": [", set->nviews, found);
	for (k = 0; k < set->nviews; k++) {
		const struct catacal_corner_view *w = &set->views[k];
		const struct outcome *r = &res[k];

		fprintf(f, "%s\n    {\"image\": ", k ? "," : "");
		tool_json_str(f, w->image);
		fprintf(f, ", \"found\": %s, \"code\": %d, \"message\": ",
		        r->rc == CATACAL_OK ? "true" : "false", r->rc);
		if (r->rc == CATACAL_OK)
			fprintf(f, "null");
		else
			tool_json_str(f, r->msg);
		fprintf(f, ",\n     \"candidates\": %d, \"saddles\": %d, \"grids\": %d, "
		           "\"largest_grid\": [%d, %d, %d], \"unrefined\": %d,\n     \"corners\": [",
		        r->info.candidates, r->info.saddles, r->info.seeds, r->info.grid_cols,
		        r->info.grid_rows, r->info.grid_corners, r->info.unrefined);
		for (c = 0; c < w->n; c++) {
			const struct catacal_corner *q = &w->corners[c];

			fprintf(f, "%s[%d, %d, ", c ? ", " : "", q->i, q->j);
			tool_json_num(f, q->u);
			fprintf(f, ", ");
			tool_json_num(f, q->v);
			fprintf(f, ", ");
			tool_json_num(f, q->sigma);
			fprintf(f, "]");
		}
		fprintf(f, "]}");
	}
	fprintf(f, "\n  ],\n  \"corner_fields\": [\"i\", \"j\", \"u_px\", \"v_px\", \"sigma_px\"]\n}\n");
}

/* The staging file of output @p target in @p fs ("-": stdout, copied after the commit). */
static const char *stage(struct catacal_file_set *fs, const char *target)
{
	struct catacal_diag diag;
	const char *staging;

	if (tool_is_std(target))
		return tool_stage(fs, target);
	if (catacal_file_set_add(fs, target, &staging, &diag))
		tool_fail(TOOL_EXIT_IO, "output stage: %s (nothing written)", diag.msg);
	return staging;
}

static void emit_json(const char *staging, const struct catacal_corner_set *set,
                      const struct outcome *res, int found, const struct catacal_corner_options *o)
{
	FILE *f = fopen(staging, "w");

	if (!f)
		tool_fail(TOOL_EXIT_IO, "output stage: %s: cannot open", staging);
	write_json(f, set, res, found, o);
	if (fclose(f) != 0)
		tool_fail(TOOL_EXIT_IO, "output stage: %s: write failed", staging);
}

int main(int argc, char **argv)
{
	static const struct option opts[] = {
		{"board", required_argument, NULL, OPT_BOARD},
		{"square", required_argument, NULL, OPT_SQUARE},
		{"output", required_argument, NULL, 'o'},
		{"json", required_argument, NULL, 'j'},
		{"blur", required_argument, NULL, OPT_BLUR},
		{"contrast", required_argument, NULL, OPT_CONTRAST},
		{"partial", no_argument, NULL, OPT_PARTIAL},
		{"verbose", no_argument, NULL, 'v'},
		{"quiet", no_argument, NULL, 'q'},
		{"help", no_argument, NULL, 'h'},
		{"version", no_argument, NULL, 'V'},
		{NULL, 0, NULL, 0},
	};
	struct catacal_corner_options o;
	struct catacal_corner_set set;
	struct catacal_diag diag;
	struct outcome *res;
	struct catacal_file_set *fs;
	const char *out = NULL, *json = NULL;
	int c, k, cols = 0, rows = 0, verbose = 0, quiet = 0, found = 0, partial = 0;
	double square = 0.0, blur = -1.0, contrast = -1.0;

	tool_init(argv[0]);
	tool_set_usage_status(TOOL_EXIT_USAGE);
	tool_json_prescan(argc, argv, "catacal_corners", 1);
	tool_json_stage("usage");
	while ((c = getopt_long(argc, argv, "o:j:vqhV", opts, NULL)) != -1) {
		switch (c) {
		case OPT_BOARD:
			tool_parse_size("--board", optarg, CATACAL_CORNERS_MAX_SIDE, &cols, &rows);
			if (cols < 2 || rows < 2)
				tool_fail(TOOL_EXIT_USAGE, "--board %s: each side needs 2 .. %d inner corners",
				          optarg, CATACAL_CORNERS_MAX_SIDE);
			break;
		case OPT_SQUARE:
			square = tool_parse_double("--square", optarg);
			if (!(square > 0.0))
				tool_fail(TOOL_EXIT_USAGE, "--square %s: must be > 0 mm", optarg);
			break;
		case 'o': out = optarg; break;
		case 'j': json = optarg; break;
		case OPT_BLUR: blur = tool_parse_double("--blur", optarg); break;
		case OPT_CONTRAST: contrast = tool_parse_double("--contrast", optarg); break;
		case OPT_PARTIAL: partial = 1; break;
		case 'v': verbose = 1; break;
		case 'q': quiet = 1; break;
		case 'h': usage(); return 0;
		case 'V': tool_version();
		default: fprintf(stderr, "Try '%s --help'.\n", tool_name()); return TOOL_EXIT_USAGE;
		}
	}
	if (!cols || !(square > 0.0))
		tool_fail(TOOL_EXIT_USAGE, "--board and --square are required (try --help)");
	if (optind >= argc)
		tool_fail(TOOL_EXIT_USAGE, "no IMAGE given (try --help)");
	if (argc - optind > CATACAL_CORNERS_MAX_VIEWS)
		tool_fail(TOOL_EXIT_USAGE, "%d images: at most %d", argc - optind,
		          CATACAL_CORNERS_MAX_VIEWS);
	if (tool_is_std(out) + tool_is_std(json) > 1)
		tool_fail(TOOL_EXIT_USAGE, "only one output can be '-' (stdout)");
	for (k = optind, c = 0; k < argc; k++)
		c += tool_is_std(argv[k]);
	if (c > 1)
		tool_fail(TOOL_EXIT_USAGE, "only one IMAGE can be '-' (stdin)");
	if (tool_is_std(json))
		tool_claim_stdout("--json");
	if (json) /* from here a failure writes its JSON there too */
		tool_json_target(json, "catacal_corners", 1);
	if (tool_is_std(json) || tool_is_std(out))
		quiet = 1; /* the per-image lines would mix into the output */
	catacal_corner_options_default(&o, cols, rows);
	if (blur >= 0.0)
		o.blur_px = blur;
	if (contrast >= 0.0)
		o.min_contrast = contrast;
	o.allow_partial = partial;
	memset(&set, 0, sizeof set);
	set.cols = cols;
	set.rows = rows;
	set.square_mm = square;
	set.nviews = argc - optind;
	set.views = calloc((size_t)set.nviews, sizeof *set.views);
	res = calloc((size_t)set.nviews, sizeof *res);
	if (!set.views || !res)
		tool_fail(TOOL_EXIT_FAILURE, "out of memory");
	if (o.min_contrast > 255.0 || o.min_contrast <= 0.0 || o.blur_px < 0.3 || o.blur_px > 10.0)
		tool_fail(TOOL_EXIT_USAGE, "--blur must be 0.3 .. 10 px, --contrast in (0, 255]");
	tool_json_stage("input");
	for (k = 0; k < set.nviews; k++) {
		const char *path = argv[optind + k];
		struct catacal_corner_view *w = &set.views[k];
		struct catacal_corner_info info;
		struct catacal_image img;
		int rc;

		if (strlen(path) >= sizeof w->image)
			tool_fail(TOOL_EXIT_USAGE, "%s: the name is longer than %d bytes", path,
			          CATACAL_CORNERS_NAME_MAX - 1);
		strcpy(w->image, path);
		tool_json_stage("input");
		rc = tool_read_image(path, CATACAL_WANT_GREY8, &img, &diag);
		if (rc)
			tool_json_code(rc), tool_fail(rc == CATACAL_E_NOMEM ? TOOL_EXIT_FAILURE
			                                                   : TOOL_EXIT_INPUT,
			                              "%s", diag.msg);
		if (k == 0) {
			set.width = img.width;
			set.height = img.height;
		} else if (img.width != set.width || img.height != set.height) {
			catacal_image_free(&img);
			tool_fail(TOOL_EXIT_INPUT, "%s: %dx%d, but %s is %dx%d: the views of one corner "
			          "file come from one camera",
			          path, img.width, img.height, set.views[0].image, set.width, set.height);
		}
		tool_json_stage("find");
		memset(&info, 0, sizeof info);
		rc = catacal_corners_find(&img, &o, w, &info, &diag);
		catacal_image_free(&img);
		res[k].rc = rc;
		res[k].info = info;
		if (rc)
			snprintf(res[k].msg, sizeof res[k].msg, "%s", diag.msg);
		if (rc == CATACAL_E_NOMEM)
			tool_json_code(rc), tool_fail(TOOL_EXIT_FAILURE, "%s: %s", path, diag.msg);
		if (rc == CATACAL_E_CORNERS_OPTIONS || rc == CATACAL_E_INVAL)
			tool_json_code(rc), tool_fail(TOOL_EXIT_USAGE, "%s", diag.msg);
		if (rc == CATACAL_OK) {
			found++;
			if (!quiet)
				printf("%s: %d corners\n", path, w->n);
		} else if (!quiet) {
			printf("%s: not found: %s\n", path, diag.msg);
		}
		if (verbose)
			printf("#   %d candidates, %d saddles, %d grids grown, largest %dx%d with %d "
			       "corners, %d not refined\n",
			       info.candidates, info.saddles, info.seeds, info.grid_cols, info.grid_rows,
			       info.grid_corners, info.unrefined);
	}
	/* outputs as a set: every file staged, then all renamed, or none */
	tool_json_stage("output");
	tool_json_code(0);
	fs = catacal_file_set_new();
	if (!fs)
		tool_fail(TOOL_EXIT_FAILURE, "out of memory");
	if (out && catacal_corners_write(stage(fs, out), &set, &diag) != CATACAL_OK)
		tool_fail(diag.msg[0] && strstr(diag.msg, "nothing written") ? TOOL_EXIT_FAILURE
		                                                              : TOOL_EXIT_IO,
		          "%s", diag.msg);
	if (json && !tool_is_std(json))
		emit_json(stage(fs, json), &set, res, found, &o);
	if (catacal_file_set_commit(fs, &diag))
		tool_fail(TOOL_EXIT_IO, "output stage: %s (no output changed)", diag.msg);
	catacal_file_set_free(fs);
	if (json && !tool_is_std(json))
		tool_json_target(NULL, "catacal_corners", 1); /* written: a later failure keeps it */
	if (tool_flush_stdout())
		exit(TOOL_EXIT_IO);
	if (tool_is_std(json)) {
		tool_json_target(NULL, "catacal_corners", 1);
		write_json(stdout, &set, res, found, &o);
	}
	if (!quiet)
		printf("# board %dx%d found in %d of %d images\n", cols, rows, found, set.nviews);
	catacal_corners_free(&set);
	free(res);
	return found ? TOOL_EXIT_OK : TOOL_EXIT_NOT_FOUND;
}
