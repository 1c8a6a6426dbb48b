/*
 * The calibration chain in the library (catacal/chain.h): one call from an image or from
 * points, the same result as catacal-calib, the stage a failure stops at, the options'
 * size, and an outside program of a few lines built through pkg-config. Also the view
 * options as text (catacal/lut.h, host).
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "catacal.h"
#include "testutil.h"

/* the bundled 640x480 sample and its pattern (the paper's, the default) */
static void sample(struct catacal_image *img, struct catacal_pattern *pat)
{
	struct catacal_diag diag;

	ck_assert_msg(catacal_image_read(TOP "/data/modern-640x480.pgm", CATACAL_WANT_GREY8, 0,
	                                 img, &diag) == CATACAL_OK,
	              "%s", diag.msg);
	ck_assert_msg(catacal_pattern_read(TOP "/data/paper.pattern", pat, &diag) == CATACAL_OK,
	              "%s", diag.msg);
}

/* the model of a *.params file catacal-calib wrote */
static void tool_model(const char *args, struct catacal_params *p)
{
	const char *out = tu_tmp("tool.params");
	char *log;
	struct catacal_diag diag;
	int rc;

	rc = tu_run(&log, "'%s'/bin/catacal-calib -q %s -o '%s'", BUILD_DIR, args, out);
	ck_assert_msg(rc == 0, "catacal-calib %s: %d\n%s", args, rc, log);
	free(log);
	ck_assert_msg(catacal_params_read(out, p, &diag) == CATACAL_OK, "%s", diag.msg);
}

static void same_model(const struct catacal_model *a, const struct catacal_model *b)
{
	double pa[CATACAL_NPARAMS], pb[CATACAL_NPARAMS];
	int i;

	catacal_model_get_params(a, pa);
	catacal_model_get_params(b, pb);
	for (i = 0; i < CATACAL_NPARAMS; i++)
		ck_assert_msg(pa[i] == pb[i], "parameter %d: %.17g against %.17g", i, pa[i], pb[i]);
	ck_assert(a->aspect == b->aspect);
}

START_TEST(t_calibrate_image)
{
	struct catacal_image img;
	struct catacal_pattern pat;
	struct catacal_chain *c = NULL;
	struct catacal_params p, tp;
	struct catacal_diag diag;
	int s;

	sample(&img, &pat);
	ck_assert_int_eq(catacal_calibrate_image(&img, &pat, NULL, &c, &diag), CATACAL_OK);
	ck_assert_ptr_nonnull(c);
	ck_assert_int_eq(c->stage, CATACAL_CHAIN_DONE);
	ck_assert_int_eq(c->rc, CATACAL_OK);
	ck_assert_str_eq(c->msg, "");
	ck_assert_int_eq(c->verdict, CATACAL_CHAIN_ACCEPTED);
	ck_assert(c->detected && c->n == c->det->npoints && c->n >= 60);
	ck_assert(c->cr.refined && c->fit.tested && !c->fit.poor);
	ck_assert(c->has_xval && c->has_jk);
	ck_assert(c->res.points == c->n && c->res.rms_px < 0.1);
	for (s = 0; s < CATACAL_NPARAMS; s++)
		ck_assert(c->cr.lm.sd[s] > 0.0 && c->cr.lm.cov[s * CATACAL_NPARAMS + s] > 0.0);
	ck_assert(c->seconds[CATACAL_CHAIN_DETECT] > 0.0 && c->seconds[CATACAL_CHAIN_SOLVE] > 0.0);
	printf("chain: modern-640x480: %d points, rms %.4f px; detect %.1f ms, solve %.1f ms, "
	       "validate %.1f ms, accept %.1f ms\n",
	       c->n, c->res.rms_px, 1e3 * c->seconds[CATACAL_CHAIN_DETECT],
	       1e3 * c->seconds[CATACAL_CHAIN_SOLVE], 1e3 * c->seconds[CATACAL_CHAIN_VALIDATE],
	       1e3 * c->seconds[CATACAL_CHAIN_ACCEPT]);
	/* the same calibration as the tool's, to the last bit */
	catacal_chain_params(c, img.width, img.height, &p);
	tool_model("-p '" TOP "/data/paper.pattern' '" TOP "/data/modern-640x480.pgm'", &tp);
	same_model(&p.model, &tp.model);
	ck_assert(p.residual_rms_px == tp.residual_rms_px);
	catacal_chain_free(c);
	catacal_image_free(&img);
}
END_TEST

/* the stages one by one give what the one call gives */
START_TEST(t_stages)
{
	struct catacal_chain_options o;
	struct catacal_image img;
	struct catacal_pattern pat;
	struct catacal_chain *one = NULL, *c;
	struct catacal_diag diag;

	sample(&img, &pat);
	catacal_chain_options_default(&o);
	o.xval_reps = 20;
	o.jackknife = 0;
	ck_assert_int_eq(catacal_calibrate_image(&img, &pat, &o, &one, &diag), CATACAL_OK);
	ck_assert(one->has_xval && !one->has_jk);
	ck_assert_int_eq(one->xv.repetitions, 20);
	c = catacal_chain_new();
	ck_assert_ptr_nonnull(c);
	ck_assert_int_eq(catacal_chain_detect(c, &img, &pat, &o, &diag), CATACAL_OK);
	ck_assert_int_eq(c->stage, CATACAL_CHAIN_DETECT);
	ck_assert_int_eq(catacal_chain_solve(c, &o, &diag), CATACAL_OK);
	ck_assert_int_eq(c->stage, CATACAL_CHAIN_SOLVE);
	catacal_chain_validate(c, &o);
	ck_assert_int_eq(catacal_chain_accept(c, &o, img.width, img.height, &pat), CATACAL_OK);
	ck_assert_int_eq(c->stage, CATACAL_CHAIN_DONE);
	same_model(&c->model, &one->model);
	ck_assert(c->xv.mean_test_px == one->xv.mean_test_px);
	ck_assert(c->fit.ratio == one->fit.ratio);
	catacal_chain_free(c);
	catacal_chain_free(one);
	catacal_image_free(&img);
}
END_TEST

/* a failure says where: the detection of a flat image, the solver on too few points */
START_TEST(t_failure_stage)
{
	struct catacal_image img;
	struct catacal_pattern pat;
	struct catacal_chain *c = NULL;
	struct catacal_point pts[4];
	struct catacal_diag diag;
	int rc;

	catacal_pattern_default(&pat);
	ck_assert_int_eq(catacal_image_alloc(&img, CATACAL_PIXFMT_GREY8, 320, 240), CATACAL_OK);
	memset(img.data, 128, (size_t)img.stride * 240);
	rc = catacal_calibrate_image(&img, &pat, NULL, &c, &diag);
	ck_assert_int_eq(rc, CATACAL_E_DETECT_CONTRAST);
	ck_assert_ptr_nonnull(c);
	ck_assert_int_eq(c->stage, CATACAL_CHAIN_DETECT);
	ck_assert_int_eq(c->rc, rc);
	ck_assert_str_eq(c->msg, diag.msg);
	ck_assert_msg(strstr(diag.msg, "contrast") && !strstr(diag.msg, "--"), "%s", diag.msg);
	ck_assert_int_eq(c->det->failed_stage, CATACAL_DETECT_STAGE_CLASSIFY);
	ck_assert_str_eq(catacal_chain_stage_name(c->stage), "detect");
	catacal_chain_free(c);
	catacal_image_free(&img);

	memset(pts, 0, sizeof pts);
	c = NULL;
	rc = catacal_calibrate_points(pts, 4, 640, 480, NULL, NULL, &c, &diag);
	ck_assert_int_eq(rc, CATACAL_E_SOLVE_FEW_POINTS);
	ck_assert_int_eq(c->stage, CATACAL_CHAIN_SOLVE);
	ck_assert_str_eq(catacal_chain_stage_name(c->stage), "solve");
	catacal_chain_free(c);
	c = NULL;
	ck_assert_int_eq(catacal_calibrate_points(NULL, 3, 640, 480, NULL, NULL, &c, &diag),
	                 CATACAL_E_INVAL);
	ck_assert_int_eq(c->stage, CATACAL_CHAIN_POINTS);
	catacal_chain_free(c);
	ck_assert_int_eq(catacal_calibrate_image(&img, &pat, NULL, NULL, &diag), CATACAL_E_INVAL);
	ck_assert_str_eq(catacal_chain_stage_name(-1), "?");
	ck_assert_str_eq(catacal_chain_stage_name(CATACAL_CHAIN_NSTAGES), "?");
	catacal_chain_free(NULL);
}
END_TEST

/* given points: as catacal-calib --truth; too much noise for the sigma given: refused */
START_TEST(t_points)
{
	struct catacal_chain_options o;
	struct catacal_truth t;
	struct catacal_point *pts;
	struct catacal_chain *c = NULL;
	struct catacal_params tp;
	struct catacal_diag diag;
	int i, n = 0, rc;

	ck_assert_int_eq(catacal_truth_read(TOP "/data/modern-640x480.truth", &t, &diag),
	                 CATACAL_OK);
	pts = calloc((size_t)t.npoints, sizeof *pts);
	ck_assert_ptr_nonnull(pts);
	for (i = 0; i < t.npoints; i++)
		if (t.points[i].visible) {
			pts[n].line = t.points[i].line;
			pts[n].circle = t.points[i].circle;
			memcpy(pts[n].pw, t.points[i].pw, sizeof pts[n].pw);
			memcpy(pts[n].px, t.points[i].px, sizeof pts[n].px);
			n++;
		}
	catacal_chain_options_default(&o);
	o.noise = 0.1;
	rc = catacal_calibrate_points(pts, n, t.params.width, t.params.height, &t.pattern, &o, &c,
	                              &diag);
	ck_assert_msg(rc == CATACAL_OK, "%s", diag.msg);
	ck_assert(!c->detected && c->n == n && c->fit.tested && !c->fit.poor);
	tool_model("--noise 0.1 -T '" TOP "/data/modern-640x480.truth'", &tp);
	same_model(&c->model, &tp.model);
	catacal_chain_free(c);

	/* 1 px of noise on points said to be good to 0.02 px */
	o.noise = 1.0;
	o.sigma = 0.02;
	o.xval_reps = 0;
	o.jackknife = 0;
	c = NULL;
	rc = catacal_calibrate_points(pts, n, t.params.width, t.params.height, &t.pattern, &o, &c,
	                              &diag);
	ck_assert_int_eq(rc, CATACAL_E_SOLVE_POOR_FIT);
	ck_assert_int_eq(c->stage, CATACAL_CHAIN_ACCEPT);
	ck_assert_int_eq(c->accept_rc, rc);
	ck_assert_int_eq(c->verdict, CATACAL_CHAIN_POOR_FIT);
	ck_assert(c->fit.tested && c->fit.poor && c->fit.ratio > 10.0);
	ck_assert(c->cr.refined && c->res.rms_px > 0.5); /* the calibration is there */
	ck_assert_msg(strstr(diag.msg, "poor fit"), "%s", diag.msg);
	catacal_chain_free(c);
	free(pts);
	catacal_truth_free(&t);
}
END_TEST

/* the options carry their size: too small or too large (a newer caller) is refused */
START_TEST(t_options_size)
{
	struct catacal_chain_options o;
	struct catacal_image img;
	struct catacal_pattern pat;
	struct catacal_chain *c = NULL;
	struct catacal_diag diag;

	catacal_pattern_default(&pat);
	ck_assert_int_eq(catacal_image_alloc(&img, CATACAL_PIXFMT_GREY8, 64, 48), CATACAL_OK);
	catacal_chain_options_default(&o);
	ck_assert_uint_eq(o.size, sizeof o);
	o.size = 8;
	ck_assert_int_eq(catacal_calibrate_image(&img, &pat, &o, &c, &diag), CATACAL_E_INVAL);
	ck_assert_int_eq(c->stage, CATACAL_CHAIN_DETECT);
	ck_assert_msg(strstr(diag.msg, "catacal_chain_options_default"), "%s", diag.msg);
	catacal_chain_free(c);
	o.size = sizeof o + 8;
	ck_assert_int_eq(catacal_calibrate_image(&img, &pat, &o, &c, &diag), CATACAL_E_VERSION);
	catacal_chain_free(c);
	catacal_chain_options_default(&o);
	o.aspect = 3.0;
	ck_assert_int_eq(catacal_calibrate_image(&img, &pat, &o, &c, &diag), CATACAL_E_INVAL);
	catacal_chain_free(c);
	catacal_chain_options_default(&o);
	o.noise = NAN;
	ck_assert_int_eq(catacal_calibrate_image(&img, &pat, &o, &c, &diag), CATACAL_E_INVAL);
	catacal_chain_free(c);
	catacal_image_free(&img);
}
END_TEST

/* an outside program of fewer than 20 lines calibrates an image through pkg-config */
static const char outside_program[] =
	"#include <catacal.h>\n"
	"#include <stdio.h>\n"
	"int main(int argc, char **argv)\n"
	"{\n"
	"\tstruct catacal_image img;\n"
	"\tstruct catacal_pattern pat;\n"
	"\tstruct catacal_chain *c = NULL;\n"
	"\tstruct catacal_diag d;\n"
	"\tif (argc != 2 || catacal_image_read(argv[1], CATACAL_WANT_GREY8, 0, &img, &d)) return 2;\n"
	"\tcatacal_pattern_default(&pat);\n"
	"\tint rc = catacal_calibrate_image(&img, &pat, NULL, &c, &d);\n"
	"\tif (rc) fprintf(stderr, \"%s: %s\\n\", catacal_chain_stage_name(c ? c->stage : 0), d.msg);\n"
	"\telse printf(\"%.17g %.17g %.17g %.17g\\n\", c->model.u0, c->model.v0, c->model.k, c->model.alpha);\n"
	"\tcatacal_chain_free(c);\n"
	"\tcatacal_image_free(&img);\n"
	"\treturn rc ? 1 : 0;\n"
	"}\n";

START_TEST(t_outside_program)
{
	const char *dest = tu_tmp("dest"), *src = tu_tmp("calibrate.c");
	struct catacal_params tp;
	double v[4];
	char *out;
	int rc, lines = 0;
	const char *s;

	for (s = outside_program; *s; s++)
		lines += *s == '\n';
	ck_assert_int_le(lines, 20);
	rc = tu_run(&out, "make -s -C '%s' BUILD='%s' PREFIX=/opt/cc DESTDIR='%s' install", TOP,
	            BUILD_DIR, dest);
	ck_assert_msg(rc == 0, "make install failed:\n%s", out);
	free(out);
	tu_write_file(src, outside_program, strlen(outside_program));
	rc = tu_run(&out,
	            "cd '%s' && export PKG_CONFIG_SYSROOT_DIR='%s' "
	            "PKG_CONFIG_PATH='%s/opt/cc/lib/pkgconfig' && cc -std=c99 -Wall -Werror %s "
	            "calibrate.c -o calibrate $(pkg-config --cflags --libs catacal) "
	            "-Wl,-rpath,'%s/opt/cc/lib' && ./calibrate '%s/data/modern-640x480.pgm' && "
	            "! ./calibrate /dev/null",
	            tu_tmpdir(), dest, dest, CATACAL_TEST_CFLAGS, dest, TOP);
	ck_assert_msg(rc == 0, "outside program: %d\n%s", rc, out);
	ck_assert_msg(sscanf(out, "%lg %lg %lg %lg", &v[0], &v[1], &v[2], &v[3]) == 4, "%s", out);
	free(out);
	tool_model("'" TOP "/data/modern-640x480.pgm'", &tp);
	ck_assert(v[0] == tp.model.u0 && v[1] == tp.model.v0 && v[2] == tp.model.k &&
	          v[3] == tp.model.alpha);
	/* and a failure names its stage */
	{
		static char flat[15 + 320 * 240];

		memcpy(flat, "P5 320 240 255\n", 15);
		memset(flat + 15, 128, sizeof flat - 15);
		tu_write_file(tu_tmp("flat.pgm"), flat, sizeof flat);
	}
	rc = tu_run(&out, "cd '%s' && ./calibrate flat.pgm", tu_tmpdir());
	ck_assert_msg(rc == 1 && strstr(out, "detect: stage classify: too little contrast"), "%d: %s", rc, out);
	free(out);
}
END_TEST

START_TEST(t_view_options)
{
	struct catacal_view v;
	struct catacal_lut_source src;
	struct catacal_diag diag;
	const char *name;
	unsigned kinds;
	int id, sw, n = 0;

	for (id = 0; (name = catacal_view_option_name(id, &sw, &kinds)); id++) {
		ck_assert_int_eq(catacal_view_option_find(name), id);
		ck_assert(kinds != 0);
		n += sw;
	}
	ck_assert_int_eq(id, CATACAL_VIEW_OPT_COUNT);
	ck_assert_int_eq(n, 1); /* flip */
	ck_assert_int_eq(catacal_view_option_find("no-such"), CATACAL_E_KEY);
	ck_assert_int_eq(catacal_view_kind_parse("cube", &v), CATACAL_E_INVAL);
	ck_assert_int_eq(catacal_view_kind_parse("pano", &v), CATACAL_OK);
	ck_assert_int_eq(v.kind, CATACAL_VIEW_PANO);
	catacal_lut_source_default(&src, 640, 480);
	id = catacal_view_option_find("elev-min");
	ck_assert_int_eq(catacal_view_option_set(&v, &src, id, "-45", &diag), CATACAL_OK);
	ck_assert(fabs(v.u.pano.elev_min + M_PI / 4) < 1e-15);
	ck_assert_int_eq(catacal_view_option_set(&v, &src, id, "abc", &diag), CATACAL_E_PARSE);
	ck_assert_str_eq(diag.msg, "'abc' is not a finite number");
	ck_assert_int_eq(catacal_view_option_set(&v, &src, catacal_view_option_find("width"),
	                                         "0", &diag),
	                 CATACAL_E_RANGE);
	ck_assert_int_eq(catacal_view_option_set(&v, &src, catacal_view_option_find("fov"), "90",
	                                         &diag),
	                 CATACAL_E_KEY);
	ck_assert_str_eq(diag.msg, "does not apply to a pano view");
	ck_assert_int_eq(catacal_view_option_set(&v, &src, catacal_view_option_find("flip"), NULL,
	                                         &diag),
	                 CATACAL_OK);
	ck_assert_int_eq(v.u.pano.flip, 1);
	ck_assert_int_eq(catacal_view_option_set(&v, &src, catacal_view_option_find("flip"), "no",
	                                         &diag),
	                 CATACAL_OK);
	ck_assert_int_eq(v.u.pano.flip, 0);
	ck_assert_int_eq(catacal_view_option_set(&v, &src, 99, "1", &diag), CATACAL_E_KEY);
	ck_assert(strstr(catacal_view_option_ranges(), "field of view") != NULL);
}
END_TEST

/* a table file in one call: the same table as catacal_lut_make(); a bad view writes nothing */
START_TEST(t_lut_make_file)
{
	const char *path = tu_tmp("pano.lut");
	struct catacal_params p;
	struct catacal_lut_source src;
	struct catacal_view v;
	struct catacal_lut made, built, back;
	struct catacal_diag diag;
	char *before;
	size_t len, cells;

	ck_assert_int_eq(catacal_params_read(TOP "/data/paper.params", &p, &diag), CATACAL_OK);
	catacal_lut_source_default(&src, p.width, p.height);
	ck_assert_int_eq(catacal_view_kind_parse("pano", &v), CATACAL_OK);
	v.u.pano.width = 400;
	v.u.pano.height = 100;
	ck_assert_int_eq(catacal_lut_make_file(path, &p.model, &src, &v, &made, &diag), CATACAL_OK);
	ck_assert_int_eq(catacal_lut_make(&p.model, &src, &v, &built), CATACAL_OK);
	ck_assert_int_eq(catacal_lut_read(path, &p.model, &back, &diag), CATACAL_OK);
	cells = (size_t)built.width * (size_t)built.height;
	ck_assert(made.width == 400 && back.width == 400 && back.height == built.height);
	ck_assert(memcmp(made.entries, built.entries, cells * 4) == 0);
	ck_assert(memcmp(back.entries, built.entries, cells * 4) == 0);
	catacal_lut_free(&made);
	catacal_lut_free(&built);
	catacal_lut_free(&back);
	/* refused before anything is written: the old file stays */
	before = tu_read_file(path, &len);
	ck_assert_ptr_nonnull(before);
	v.u.pano.elev_max = 2.0; /* beyond +-89.9 deg */
	ck_assert_int_eq(catacal_lut_make_file(path, &p.model, &src, &v, &made, &diag),
	                 CATACAL_E_LUT_VIEW);
	ck_assert_msg(strstr(diag.msg, path) && strstr(diag.msg, "pano view"), "%s", diag.msg);
	ck_assert_ptr_null(made.entries);
	v.u.pano.elev_max = 0.2;
	src.width = 1; /* sides are 2 .. CATACAL_LUT_MAX_SRC_DIM */
	ck_assert_int_ne(catacal_lut_make_file(path, &p.model, &src, &v, NULL, &diag), CATACAL_OK);
	ck_assert_msg(strstr(diag.msg, "source"), "%s", diag.msg);
	catacal_lut_source_default(&src, p.width, p.height);
	p.model.k = 1.0;
	ck_assert_int_eq(catacal_lut_make_file(path, &p.model, &src, &v, NULL, &diag),
	                 CATACAL_E_MODEL_K);
	{
		size_t len2;
		char *after = tu_read_file(path, &len2);

		ck_assert(after && len2 == len && memcmp(before, after, len) == 0);
		free(after);
	}
	free(before);
	ck_assert_int_eq(catacal_lut_make_file(NULL, &p.model, &src, &v, NULL, &diag),
	                 CATACAL_E_INVAL);
}
END_TEST

/* '-' for stdin and stdout: the same calibration through a pipe; JSON alone on stdout */
START_TEST(t_pipes)
{
	const char *file = tu_tmp("file.params"), *piped = tu_tmp("piped.params");
	const char *json = tu_tmp("out.json");
	char *out, *a, *b;
	size_t la, lb;
	int rc;

	rc = tu_run(&out, "'%s'/bin/catacal-calib -q -o '%s' '%s'/data/modern-640x480.pgm",
	            BUILD_DIR, file, TOP);
	ck_assert_msg(rc == 0, "%s", out);
	free(out);
	rc = tu_run(&out, "cat '%s'/data/modern-640x480.pgm | '%s'/bin/catacal-calib -o - - > '%s'",
	            TOP, BUILD_DIR, piped);
	ck_assert_msg(rc == 0, "%s", out);
	free(out);
	a = tu_read_file(file, &la);
	b = tu_read_file(piped, &lb);
	ck_assert(a && b && la == lb && memcmp(a, b, la) == 0);
	free(a);
	free(b);
	/* the pattern from stdin, the JSON report on stdout: only JSON there */
	rc = tu_run(&out, "'%s'/bin/catacal-calib -p - -j - '%s'/data/modern-640x480.pgm < "
	            "'%s'/data/paper.pattern > '%s' && " CATACAL_PYTHON " -c 'import json, sys; "
	            "d = json.load(open(sys.argv[1])); print(d[\"model\"][\"u0\"])' '%s'",
	            BUILD_DIR, TOP, TOP, json, json);
	ck_assert_msg(rc == 0 && strstr(out, "319.68"), "%d: %s", rc, out);
	free(out);
	/* one output on stdout, one input from stdin */
	rc = tu_run(&out, "'%s'/bin/catacal-calib -o - -j - '%s'/data/modern-640x480.pgm",
	            BUILD_DIR, TOP);
	ck_assert_msg(rc == 2 && strstr(out, "only one output can be '-'"), "%d: %s", rc, out);
	free(out);
	rc = tu_run(&out, "'%s'/bin/catacal-calib -p - - < /dev/null", BUILD_DIR);
	ck_assert_msg(rc == 2 && strstr(out, "only one input can be '-'"), "%d: %s", rc, out);
	free(out);
	/* a table from a calibration on stdin to stdout, then a frame through it both ways */
	rc = tu_run(&out, "cd '%s' && B='%s'/bin && $B/catacal-lut -q '%s'/data/paper.params "
	            "--view pano --height 100 -o file.lut && $B/catacal-lut - --view pano "
	            "--height 100 -o - < '%s'/data/paper.params > piped.lut && cmp file.lut piped.lut "
	            "&& $B/catacal-unwarp -q file.lut '%s'/data/paper-320x240.pgm -o file.pgm && "
	            "$B/catacal-unwarp -q piped.lut - -o - < '%s'/data/paper-320x240.pgm > piped.pgm "
	            "&& cmp file.pgm piped.pgm && head -c 2 piped.pgm",
	            tu_tmpdir(), BUILD_DIR, TOP, TOP, TOP, TOP);
	ck_assert_msg(rc == 0 && strcmp(out, "P5") == 0, "%d: %s", rc, out);
	free(out);
}
END_TEST

/* @p cmd writes JSON to the file @p json; python prints the members @p keys (a Python
   expression over d) and checks that the file holds nothing else than one document */
static char *json_of(const char *cmd, const char *json, const char *expr, int *status)
{
	char *out;
	int rc;

	rc = tu_run(&out, "( %s )", cmd); /* its stderr stays out of a redirected stdout */
	*status = rc;
	free(out);
	rc = tu_run(&out, CATACAL_PYTHON " -c 'import json, sys; d = json.load(open(sys.argv[1])); "
	            "print(%s)' '%s'", expr, json);
	ck_assert_msg(rc == 0, "%s: %s: not one JSON document:\n%s", cmd, json, out);
	return out;
}

/* JSON on every outcome: success, refusal, failure at a stage, a bad option */
START_TEST(t_json)
{
	const char *json = tu_tmp("out.json");
	char cmd[4096], *out;
	int status;

	snprintf(cmd, sizeof cmd, "'%s'/bin/catacal-calib -q -j '%s' '%s'/data/modern-640x480.pgm",
	         BUILD_DIR, json, TOP);
	out = json_of(cmd, json, "d[\"catacal_calib\"], d[\"ok\"], d[\"tool\"], "
	              "d[\"acceptance\"][\"verdict\"]", &status);
	ck_assert_msg(status == 0 && strstr(out, "1 True catacal-calib accepted"), "%s", out);
	free(out);
	/* the detection fails: exit 4, stage and code in the JSON */
	tu_write_file(tu_tmp("noise.pgm"), "P5 64 48 255\n", 13);
	snprintf(cmd, sizeof cmd, "head -c 3072 /dev/urandom | cat '%s' - > '%s' && "
	         "'%s'/bin/catacal-calib -j '%s' '%s'", tu_tmp("noise.pgm"), tu_tmp("n.pgm"),
	         BUILD_DIR, json, tu_tmp("n.pgm"));
	out = json_of(cmd, json, "d[\"ok\"], d[\"error\"][\"exit_status\"], "
	              "d[\"error\"][\"stage\"], d[\"error\"][\"code\"] < -99", &status);
	ck_assert_msg(status == 4 && strstr(out, "False 4 detect True"), "%d: %s", status, out);
	free(out);
	/* refused: exit 6, the verdict as the error */
	snprintf(cmd, sizeof cmd, "'%s'/bin/catacal-calib --noise 2 --sigma 0.05 -T "
	         "'%s'/data/paper-320x240.truth -j '%s'", BUILD_DIR, TOP, json);
	out = json_of(cmd, json, "d[\"ok\"], d[\"error\"][\"exit_status\"], "
	              "d[\"error\"][\"stage\"], d[\"error\"][\"code\"], "
	              "d[\"acceptance\"][\"verdict\"]", &status);
	ck_assert_msg(status == 6 && strstr(out, "False 6 accept -149 poor_fit"), "%d: %s", status,
	              out);
	free(out);
	/* a bad option value, wherever -j stands: exit 2, stage usage */
	snprintf(cmd, sizeof cmd, "'%s'/bin/catacal-calib --aspect 3 -j '%s' x.pgm", BUILD_DIR,
	         json);
	out = json_of(cmd, json, "d[\"ok\"], d[\"error\"][\"exit_status\"], "
	              "d[\"error\"][\"stage\"], d[\"error\"][\"code\"]", &status);
	ck_assert_msg(status == 2 && strstr(out, "False 2 usage None"), "%d: %s", status, out);
	free(out);
	/* JSON alone on stdout, also on failure */
	snprintf(cmd, sizeof cmd, "'%s'/bin/catacal-calib -j - /nonexistent.pgm > '%s'", BUILD_DIR,
	         json);
	out = json_of(cmd, json, "d[\"error\"][\"stage\"], d[\"error\"][\"exit_status\"]",
	              &status);
	ck_assert_msg(status == 3 && strstr(out, "input 3"), "%d: %s", status, out);
	free(out);
	/* catacal-detect: the points, or the detector's failed stage */
	snprintf(cmd, sizeof cmd, "'%s'/bin/catacal-detect -j - '%s'/data/paper-320x240.pgm > '%s'",
	         BUILD_DIR, TOP, json);
	out = json_of(cmd, json, "d[\"catacal_detect\"], d[\"ok\"], len(d[\"points\"]), "
	              "d[\"lines\"]", &status);
	ck_assert_msg(status == 0 && strstr(out, "1 True 68 17"), "%d: %s", status, out);
	free(out);
	snprintf(cmd, sizeof cmd, "'%s'/bin/catacal-detect -q -j '%s' '%s'", BUILD_DIR, json,
	         tu_tmp("n.pgm"));
	out = json_of(cmd, json, "d[\"ok\"], d[\"error\"][\"code\"] < -99, len(d[\"points\"])",
	              &status);
	ck_assert_msg(status == 4 && strstr(out, "False True 0"), "%d: %s", status, out);
	free(out);
	/* catacal-lut and catacal-unwarp (whose old -j N still means threads) */
	snprintf(cmd, sizeof cmd, "cd '%s' && '%s'/bin/catacal-lut '%s'/data/paper.params --view "
	         "perspective -o p.lut -j '%s' && '%s'/bin/catacal-unwarp -j 2 p.lut "
	         "'%s'/data/paper-320x240.pgm -o p.pgm", tu_tmpdir(), BUILD_DIR, TOP, json,
	         BUILD_DIR, TOP);
	out = json_of(cmd, json, "d[\"catacal_lut\"], d[\"ok\"], d[\"width\"], d[\"view\"]",
	              &status);
	ck_assert_msg(status == 0 && strstr(out, "1 True 640 perspective"), "%d: %s", status, out);
	free(out);
	snprintf(cmd, sizeof cmd, "cd '%s' && '%s'/bin/catacal-unwarp -j 2 --json '%s' p.lut "
	         "'%s'/data/paper-320x240.pgm -o p.pgm", tu_tmpdir(), BUILD_DIR, json, TOP);
	out = json_of(cmd, json, "d[\"catacal_unwarp\"], d[\"ok\"], d[\"threads\"], "
	              "d[\"frames\"]", &status);
	ck_assert_msg(status == 0 && strstr(out, "1 True 2 1"), "%d: %s", status, out);
	free(out);
	/* catacal-grab: the camera that is not there, with the grabber's code */
	snprintf(cmd, sizeof cmd, "'%s'/bin/catacal-grab -d /dev/video99 -o x.pgm -j '%s'",
	         BUILD_DIR, json);
	out = json_of(cmd, json, "d[\"catacal_grab\"], d[\"ok\"], d[\"error\"][\"code\"], "
	              "d[\"error\"][\"stage\"]", &status);
	ck_assert_msg(status == 1 && strstr(out, "1 False -201 camera"), "%d: %s", status, out);
	free(out);
	/* catacal-robotd --status (built with libgpiod only): nothing, then one set installed */
	snprintf(cmd, sizeof cmd, "%s/bin/catacal-robotd", BUILD_DIR);
	if (access(cmd, X_OK) == 0) {
		const char *conf = tu_tmp("r.conf");
		char text[1024];

		snprintf(text, sizeof text,
		         "catacal_robotd = 1\ndevice = file:%s/data/modern-640x480.pgm\n"
		         "pattern = %s/data/paper.pattern\ninstall_dir = %s\nview.p = pano\n"
		         "view.p.height = 100\n", TOP, TOP, tu_tmp("inst"));
		tu_write_file(conf, text, strlen(text));
		snprintf(cmd, sizeof cmd, "'%s'/bin/catacal-robotd -c '%s' --status -j - > '%s'",
		         BUILD_DIR, conf, json);
		out = json_of(cmd, json, "d[\"catacal_robotd\"], d[\"ok\"], d[\"current\"]", &status);
		ck_assert_msg(status == 0 && strstr(out, "1 True None"), "%d: %s", status, out);
		free(out);
		snprintf(cmd, sizeof cmd, "'%s'/bin/catacal-robotd -c '%s' --once --no-gpio && "
		         "'%s'/bin/catacal-robotd -c '%s' --status --json '%s'", BUILD_DIR, conf,
		         BUILD_DIR, conf, json);
		out = json_of(cmd, json, "d[\"ok\"], d[\"current\"][\"name\"], "
		              "sorted(f[\"name\"] for f in d[\"current\"][\"files\"])", &status);
		ck_assert_msg(status == 0 && strstr(out, "True gen-000001 ['camera.params', "
		                                         "'capture.pgm', 'p.lut', 'points.txt']"),
		              "%d: %s", status, out);
		free(out);
	} else {
		printf("chain: no catacal-robotd in this build (GPIO=no): its --status -j not run\n");
	}
	snprintf(cmd, sizeof cmd, "'%s'/bin/catacal-lut '%s'/data/paper.params --view pano "
	         "--elev-max 95 -o x.lut -j '%s'", BUILD_DIR, TOP, json);
	out = json_of(cmd, json, "d[\"ok\"], d[\"error\"][\"exit_status\"], "
	              "d[\"error\"][\"stage\"]", &status);
	ck_assert_msg(status == 2 && strstr(out, "False 2 view"), "%d: %s", status, out);
	free(out);
}
END_TEST

/* make install: the unit and the configuration with the installed paths (the
   configuration passes --check-config where it lands), the pattern, the docs; make
   uninstall removes exactly those, and keeps an edited configuration */
START_TEST(t_make_install)
{
	const char *prefix = tu_tmp("prefix");
	char robotd[4096], *out;
	int rc, daemon;

	snprintf(robotd, sizeof robotd, "%s/bin/catacal-robotd", BUILD_DIR);
	daemon = access(robotd, X_OK) == 0;
	rc = tu_run(&out, "make -s -C '%s' BUILD='%s' PREFIX='%s' install", TOP, BUILD_DIR, prefix);
	ck_assert_msg(rc == 0, "make install:\n%s", out);
	free(out);
	rc = tu_run(&out, "cd '%s' && test -f share/catacal/paper.pattern && "
	            "test -f share/doc/catacal/README.md && test -f share/doc/catacal/MANUAL.md && "
	            "test -f share/doc/catacal/robotd.md && test -f share/man/man7/catacal.7 && "
	            "test -f share/man/man1/catacal-calib.1", prefix);
	ck_assert_msg(rc == 0, "installed tree incomplete:\n%s", out);
	free(out);
	if (daemon) {
		rc = tu_run(&out, "cd '%s' && grep -q '^ExecStart=%s/bin/catacal-robotd -c "
		            "%s/etc/catacal/robotd.conf$' lib/systemd/system/catacal-robotd.service && "
		            "bin/catacal-robotd -c etc/catacal/robotd.conf --check-config && "
		            "cmp etc/catacal/robotd.conf share/catacal/robotd.conf.example",
		            prefix, prefix, prefix);
		ck_assert_msg(rc == 0 && strstr(out, "pattern: ") && strstr(out, "17 vertical lines"),
		              "the installed configuration:\n%s", out);
		free(out);
		if (tu_run(NULL, "command -v systemd-analyze >/dev/null") == 0) {
			rc = tu_run(&out, "systemd-analyze verify '%s/lib/systemd/system/"
			            "catacal-robotd.service'", prefix);
			ck_assert_msg(rc == 0 && !*out, "systemd-analyze verify: %d\n%s", rc, out);
			free(out);
		}
	}
	/* a file of the user's in an installed directory, an edited configuration: both stay */
	tu_write_file(tu_tmp("prefix/share/doc/catacal/NOTES"), "mine\n", 5);
	if (daemon)
		ck_assert_int_eq(tu_run(NULL, "echo 'min_points = 40' >> '%s/etc/catacal/robotd.conf'",
		                        prefix), 0);
	rc = tu_run(&out, "make -s -C '%s' BUILD='%s' PREFIX='%s' uninstall && cd '%s' && "
	            "find . -type f -o -type l | sort", TOP, BUILD_DIR, prefix, prefix);
	ck_assert_msg(rc == 0, "make uninstall:\n%s", out);
	ck_assert_msg(strstr(out, "./share/doc/catacal/NOTES\n") != NULL, "%s", out);
	if (daemon)
		ck_assert_msg(strstr(out, "was edited: kept") &&
		              strstr(out, "./etc/catacal/robotd.conf\n"), "%s", out);
	ck_assert_msg(!strstr(out, "./bin/") && !strstr(out, "./lib/") && !strstr(out, "./include/") &&
	              !strstr(out, "./share/man/") && !strstr(out, "paper.pattern") &&
	              !strstr(out, "README.md"), "uninstall left:\n%s", out);
	free(out);
	/* unedited, it goes */
	if (daemon) {
		rc = tu_run(&out, "rm '%s/etc/catacal/robotd.conf' && make -s -C '%s' BUILD='%s' "
		            "PREFIX='%s' install >/dev/null && make -s -C '%s' BUILD='%s' PREFIX='%s' "
		            "uninstall >/dev/null && test ! -e '%s/etc/catacal'", prefix, TOP, BUILD_DIR,
		            prefix, TOP, BUILD_DIR, prefix, prefix);
		ck_assert_msg(rc == 0, "%s", out);
		free(out);
	}
}
END_TEST

/* the one vocabulary, and the old spellings that still work */
START_TEST(t_vocabulary)
{
	char *out;
	int rc;

	/* render: -p takes the pattern, and (the old spelling) a *.params file by its content */
	rc = tu_run(&out, "cd '%s' && B='%s'/bin && $B/catacal-render -p '%s'/data/paper.params "
	            "-o old.pgm && $B/catacal-render --params '%s'/data/paper.params -p "
	            "'%s'/data/paper.pattern -o - > new.pgm && cmp old.pgm new.pgm && "
	            "$B/catacal-render -p '%s'/data/paper.params --pattern '%s'/data/paper.pattern "
	            "-o again.pgm && cmp old.pgm again.pgm",
	            tu_tmpdir(), BUILD_DIR, TOP, TOP, TOP, TOP, TOP);
	ck_assert_msg(rc == 0, "%s", out);
	free(out);
	/* pattern: -o FILE by extension; -o portrait the old --orientation; -p the input */
	rc = tu_run(&out, "cd '%s' && B='%s'/bin && $B/catacal-pattern -q -o a.svg && "
	            "$B/catacal-pattern -q --svg b.svg && cmp a.svg b.svg && "
	            "$B/catacal-pattern -q -p - -o c.pattern < '%s'/data/paper.pattern && "
	            "$B/catacal-pattern -q -P a3 -o portrait -o d.pdf && "
	            "$B/catacal-pattern -q -P a3 --orientation portrait --pdf e.pdf && cmp d.pdf e.pdf "
	            "&& grep -q '^diameter_mm = 55' c.pattern", tu_tmpdir(), BUILD_DIR, TOP);
	ck_assert_msg(rc == 0, "%s", out);
	free(out);
	rc = tu_run(&out, "'%s'/bin/catacal-pattern -o x.txt", BUILD_DIR);
	ck_assert_msg(rc != 0 && strstr(out, "name the output .svg, .ps, .pdf or .pattern"), "%s",
	              out);
	free(out);
	/* detect: -p, -o (--points kept) */
	rc = tu_run(&out, "cd '%s' && B='%s'/bin && $B/catacal-detect -q -p '%s'/data/paper.pattern "
	            "-o a.pts '%s'/data/paper-320x240.pgm && $B/catacal-detect -q --pattern "
	            "'%s'/data/paper.pattern --points b.pts '%s'/data/paper-320x240.pgm && "
	            "cmp a.pts b.pts", tu_tmpdir(), BUILD_DIR, TOP, TOP, TOP, TOP);
	ck_assert_msg(rc == 0, "%s", out);
	free(out);
	/* every tool answers -h and -V */
	rc = tu_run(&out, "cd '%s'/bin && for t in catacal-*; do ./$t -h | grep -q Usage && "
	            "./$t -V | grep -q catacal || { echo $t; exit 1; }; done", BUILD_DIR);
	ck_assert_msg(rc == 0, "%s", out);
	free(out);
}
END_TEST

Suite *catacal_suite_chain(void);
Suite *catacal_suite_chain(void)
{
	Suite *s = suite_create("chain");
	TCase *tc = tu_tcase("chain", 120);

	tcase_add_test(tc, t_calibrate_image);
	tcase_add_test(tc, t_stages);
	tcase_add_test(tc, t_failure_stage);
	tcase_add_test(tc, t_points);
	tcase_add_test(tc, t_options_size);
	tcase_add_test(tc, t_view_options);
	tcase_add_test(tc, t_lut_make_file);
	tcase_add_test(tc, t_pipes);
	tcase_add_test(tc, t_json);
	tcase_add_test(tc, t_vocabulary);
	suite_add_tcase(s, tc);
	tc = tu_tcase("outside", 240);
	tcase_add_test(tc, t_outside_program);
	tcase_add_test(tc, t_make_install);
	suite_add_tcase(s, tc);
	return s;
}
