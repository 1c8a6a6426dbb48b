/*
 * The renderer and the ground truth: intersections are dark and their cells white,
 * renders are deterministic and converge with supersampling, bad options and impossible
 * scenes are refused, truth files round-trip and bad ones are rejected, and the bundled
 * data are what data/make-data.sh makes.
 */
#include <math.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "catacal/render.h"
#include "testutil.h"

static double bilinear(const struct catacal_image *img, double u, double v)
{
	int x = (int)floor(u), y = (int)floor(v);
	double fx = u - x, fy = v - y;
	const uint8_t *p = img->data + (size_t)y * (size_t)img->stride + (size_t)x;

	return (1 - fx) * (1 - fy) * p[0] + fx * (1 - fy) * p[1] + (1 - fx) * fy * p[img->stride] +
	       fx * fy * p[img->stride + 1];
}

/*
 * At every visible intersection the image is darker than at the centres of the four
 * neighbouring white cells (those that are visible themselves). Returns the number of
 * comparisons made.
 */
static int check_dark_junctions(const struct catacal_image *img, const struct catacal_truth *t,
                                const struct catacal_render_options *o)
{
	const struct catacal_pattern *p = &t->pattern;
	double step = 2 * M_PI / p->vertical_lines, r = 0.5 * p->diameter_mm;
	int k, s, n = 0;

	for (k = 0; k < t->npoints; k++) {
		const struct catacal_truth_point *q = &t->points[k];
		double dark;

		if (!q->visible)
			continue;
		dark = bilinear(img, q->px[0], q->px[1]);
		for (s = 0; s < 4; s++) {
			double az = atan2(q->pw[1], q->pw[0]) + (s & 1 ? 0.5 : -0.5) * step;
			double dz = q->circle == 0 && (s & 2)                      ? 0.5 * p->margin_mm
			            : q->circle == p->horizontal_lines - 1 && !(s & 2) ? -0.5 * p->margin_mm
			            : (s & 2)                                          ? 0.5 * p->spacing_mm
			                                                               : -0.5 * p->spacing_mm;
			double pw[3] = {r * cos(az), r * sin(az), q->pw[2] + dz}, px[2], du, dv, rad, th;
			int j, occluded = 0;

			if (catacal_model_project(&t->params.model, pw, px) != CATACAL_OK)
				continue;
			du = px[0] - t->params.model.u0;
			dv = px[1] - t->params.model.v0;
			rad = hypot(du, dv);
			th = atan2(dv, du);
			for (j = 0; j < o->occluders; j++)
				if (fabs(remainder(th - o->occluder_azimuth[j], 2 * M_PI)) <
				    0.5 * o->occluder_width[j] + 3.0 / rad)
					occluded = 1;
			/* the cell centre must be in the image and in the mirror, not in the disc */
			if (occluded || px[0] < 2 || px[1] < 2 || px[0] > img->width - 3 ||
			    px[1] > img->height - 3 || rad < 0.104 * t->params.model.alpha + 3 ||
			    rad > 0.98 * catacal_model_asymptote_radius(&t->params.model) - 3)
				continue;
			ck_assert_msg(dark < bilinear(img, px[0], px[1]),
			              "intersection (%d, %d) at (%.2f, %.2f) = %.1f is not darker than its "
			              "cell %d at (%.2f, %.2f) = %.1f",
			              q->line, q->circle, q->px[0], q->px[1], dark, s, px[0], px[1],
			              bilinear(img, px[0], px[1]));
			n++;
		}
	}
	return n;
}

static void modern_scene(struct catacal_model *m, struct catacal_render_options *o)
{
	catacal_model_default(m);
	m->u0 = 319.68;
	m->v0 = 235.86;
	m->alpha = 391.44;
	m->dx = 0.6;
	m->dy = -0.4;
	m->dz = -3.7;
	m->psi = 0.3;
	catacal_render_options_default(o);
	o->noise_sigma = 2;
	o->blur_sigma_px = 0.7;
}

START_TEST(t_dark_junctions)
{
	struct catacal_model m;
	struct catacal_pattern p;
	struct catacal_render_options o;
	struct catacal_image img;
	struct catacal_truth t;
	struct catacal_diag d;
	int n;

	catacal_pattern_default(&p);
	modern_scene(&m, &o);
	o.occluders = 2;
	o.occluder_azimuth[0] = 1.0;
	o.occluder_width[0] = 0.2;
	o.occluder_azimuth[1] = -2.5;
	o.occluder_width[1] = 0.3;
	o.vignetting = 0.4;
	o.gradient[0] = 0.2;
	o.clutter = 1;
	ck_assert_int_eq(catacal_render(&m, &p, &o, &img, &d), CATACAL_OK);
	ck_assert_int_eq(catacal_truth_make(&m, &p, &o, &t, &d), CATACAL_OK);
	ck_assert_int_eq(t.npoints, 102);
	ck_assert_int_lt(t.nvisible, 85); /* the occluders hide some */
	ck_assert_int_gt(t.nvisible, 60);
	n = check_dark_junctions(&img, &t, &o);
	ck_assert_int_gt(n, 3 * t.nvisible);
	catacal_truth_free(&t);
	catacal_image_free(&img);
}
END_TEST

START_TEST(t_truth_is_the_model)
{
	struct catacal_model m;
	struct catacal_pattern p;
	struct catacal_render_options o;
	struct catacal_truth t;
	struct catacal_diag d;
	int k, vis = 0;

	catacal_pattern_default(&p);
	catacal_model_default(&m);
	catacal_render_options_default(&o);
	o.width = 320;
	o.height = 240;
	ck_assert_int_eq(catacal_truth_make(&m, &p, &o, &t, &d), CATACAL_OK);
	/* the paper's setup: 85 of the 102 intersections (the 6th circle is in the disc) */
	ck_assert_int_eq(t.nvisible, 85);
	for (k = 0; k < t.npoints; k++) {
		double px[2];

		ck_assert_int_eq(catacal_model_project(&m, t.points[k].pw, px), CATACAL_OK);
		ck_assert_double_eq(px[0], t.points[k].px[0]);
		ck_assert_double_eq(px[1], t.points[k].px[1]);
		ck_assert_int_eq(t.points[k].visible, t.points[k].circle < 5);
		vis += t.points[k].visible;
	}
	ck_assert_int_eq(vis, t.nvisible);
	catacal_truth_free(&t);
}
END_TEST

START_TEST(t_deterministic)
{
	struct catacal_model m;
	struct catacal_pattern p;
	struct catacal_render_options o;
	struct catacal_image a, b, c;
	struct catacal_diag d;

	catacal_pattern_default(&p);
	modern_scene(&m, &o);
	o.salt_pepper = 0.01;
	o.clutter = 1;
	ck_assert_int_eq(catacal_render(&m, &p, &o, &a, &d), CATACAL_OK);
	ck_assert_int_eq(catacal_render(&m, &p, &o, &b, &d), CATACAL_OK);
	ck_assert_mem_eq(a.data, b.data, catacal_image_bytes(&a));
	o.seed = 2;
	ck_assert_int_eq(catacal_render(&m, &p, &o, &c, &d), CATACAL_OK);
	ck_assert(memcmp(a.data, c.data, catacal_image_bytes(&a)) != 0);
	catacal_image_free(&a);
	catacal_image_free(&b);
	catacal_image_free(&c);
}
END_TEST

/* S = 8 and S = 16 agree to less than one gray level everywhere. */
START_TEST(t_converges)
{
	struct catacal_model m;
	struct catacal_pattern p;
	struct catacal_render_options o;
	struct catacal_diag d;
	float *f8, *f16;
	int pass;

	catacal_pattern_default(&p);
	catacal_model_default(&m);
	catacal_render_options_default(&o);
	o.width = 320;
	o.height = 240;
	f8 = malloc(sizeof *f8 * 320 * 240);
	f16 = malloc(sizeof *f16 * 320 * 240);
	for (pass = 0; pass < 2; pass++) {
		double worst = 0, mean = 0;
		size_t i;

		o.clutter = pass;
		o.occluders = pass;
		o.occluder_azimuth[0] = 0.7;
		o.occluder_width[0] = 0.15;
		o.supersample = 8;
		ck_assert_int_eq(catacal_render_float(&m, &p, &o, f8, &d), CATACAL_OK);
		o.supersample = 16;
		ck_assert_int_eq(catacal_render_float(&m, &p, &o, f16, &d), CATACAL_OK);
		for (i = 0; i < 320 * 240; i++) {
			worst = fmax(worst, fabs(f8[i] - f16[i]));
			mean += fabs(f8[i] - f16[i]);
		}
		printf("render: S = 8 vs 16 (%s): max %.3f, mean %.5f gray levels\n",
		       pass ? "clutter, occluder" : "plain", worst, mean / (320 * 240));
		ck_assert_msg(worst < 1.0, "S = 8 and S = 16 differ by %.3f gray levels", worst);
	}
	free(f8);
	free(f16);
}
END_TEST

START_TEST(t_bad_options)
{
	static const struct {
		const char *what;
		int field;
		double value;
	} cases[] = {
		{"supersample", 0, 0},   {"supersample", 0, 17},  {"width", 1, 0},
		{"height", 2, 20000},    {"noise_sigma", 3, -1},  {"noise_sigma", 3, NAN},
		{"blur_sigma_px", 4, 11}, {"gain", 5, INFINITY},  {"paper", 6, 256},
		{"occluders", 7, 5},     {"occluder_width", 8, 0}, {"vignetting", 9, 1.5},
		{"salt_pepper", 10, 0.6}, {"clutter", 11, 2},     {"gradient", 12, NAN},
		{"disc", 13, 500},
	};
	struct catacal_model m;
	struct catacal_pattern p;
	size_t i;

	catacal_pattern_default(&p);
	catacal_model_default(&m);
	for (i = 0; i < sizeof cases / sizeof cases[0]; i++) {
		struct catacal_render_options o;
		struct catacal_image img;
		struct catacal_diag d;
		int rc;

		catacal_render_options_default(&o);
		o.width = 320;
		o.height = 240;
		switch (cases[i].field) {
		case 0: o.supersample = (int)cases[i].value; break;
		case 1: o.width = (int)cases[i].value; break;
		case 2: o.height = (int)cases[i].value; break;
		case 3: o.noise_sigma = cases[i].value; break;
		case 4: o.blur_sigma_px = cases[i].value; break;
		case 5: o.gain = cases[i].value; break;
		case 6: o.paper = cases[i].value; break;
		case 7: o.occluders = (int)cases[i].value; break;
		case 8: o.occluders = 1; o.occluder_width[0] = cases[i].value; break;
		case 9: o.vignetting = cases[i].value; break;
		case 10: o.salt_pepper = cases[i].value; break;
		case 11: o.clutter = (int)cases[i].value; break;
		case 12: o.gradient[1] = cases[i].value; break;
		case 13: o.disc_radius_px = cases[i].value; break;
		}
		rc = catacal_render(&m, &p, &o, &img, &d);
		ck_assert_msg(rc == CATACAL_E_RENDER, "%s: got %d", cases[i].what, rc);
		ck_assert_msg(strstr(d.msg, cases[i].what) != NULL, "%s: message '%s'", cases[i].what,
		              d.msg);
		ck_assert_ptr_null(img.data);
	}
}
END_TEST

START_TEST(t_impossible_scenes)
{
	struct catacal_model m;
	struct catacal_pattern p;
	struct catacal_render_options o;
	struct catacal_image img;
	struct catacal_truth t;
	struct catacal_diag d;

	catacal_pattern_default(&p);
	catacal_render_options_default(&o);
	o.width = 320;
	o.height = 240;
	/* pattern far above the mirror: every point is above the asymptote */
	catacal_model_default(&m);
	m.dz = -2000;
	ck_assert_int_eq(catacal_render(&m, &p, &o, &img, &d), CATACAL_E_RENDER_SCENE);
	ck_assert(strstr(d.msg, "no intersection") != NULL);
	ck_assert_int_eq(catacal_truth_make(&m, &p, &o, &t, &d), CATACAL_E_RENDER_SCENE);
	ck_assert_ptr_null(t.points);
	/* the mirror far outside the image */
	catacal_model_default(&m);
	m.u0 = -5000;
	ck_assert_int_eq(catacal_render(&m, &p, &o, &img, &d), CATACAL_E_RENDER_SCENE);
	/* the focus outside the pattern's cylinder */
	catacal_model_default(&m);
	m.dx = 40;
	ck_assert_int_eq(catacal_render(&m, &p, &o, &img, &d), CATACAL_E_RENDER_SCENE);
	ck_assert(strstr(d.msg, "cylinder") != NULL);
	/* invalid model and pattern keep their own codes */
	catacal_model_default(&m);
	m.k = 1;
	ck_assert_int_eq(catacal_render(&m, &p, &o, &img, &d), CATACAL_E_MODEL_K);
	catacal_model_default(&m);
	p.vertical_lines = 2;
	ck_assert_int_eq(catacal_render(&m, &p, &o, &img, &d), CATACAL_E_PATTERN);
}
END_TEST

START_TEST(t_truth_files)
{
	struct catacal_model m;
	struct catacal_pattern p;
	struct catacal_render_options o;
	struct catacal_truth t, u;
	struct catacal_diag d;
	const char *path = tu_tmp("a.truth");
	int k;

	catacal_pattern_default(&p);
	modern_scene(&m, &o);
	ck_assert_int_eq(catacal_truth_make(&m, &p, &o, &t, &d), CATACAL_OK);
	ck_assert_int_eq(catacal_truth_write(path, &t, &d), CATACAL_OK);
	ck_assert_int_eq(catacal_truth_read(path, &u, &d), CATACAL_OK);
	ck_assert_mem_eq(&t.params, &u.params, sizeof t.params);
	/* field by field: the struct has padding since the wall's print_face */
	ck_assert(t.pattern.diameter_mm == u.pattern.diameter_mm);
	ck_assert_int_eq(t.pattern.vertical_lines, u.pattern.vertical_lines);
	ck_assert_int_eq(t.pattern.horizontal_lines, u.pattern.horizontal_lines);
	ck_assert(t.pattern.spacing_mm == u.pattern.spacing_mm);
	ck_assert(t.pattern.line_width_mm == u.pattern.line_width_mm);
	ck_assert(t.pattern.top_z_mm == u.pattern.top_z_mm);
	ck_assert(t.pattern.margin_mm == u.pattern.margin_mm);
	ck_assert(t.pattern.wall_mm == u.pattern.wall_mm);
	ck_assert(t.pattern.wall_index == u.pattern.wall_index);
	ck_assert_int_eq(t.pattern.print_face, u.pattern.print_face);
	ck_assert_int_eq(t.npoints, u.npoints);
	ck_assert_int_eq(t.nvisible, u.nvisible);
	for (k = 0; k < t.npoints; k++) {
		ck_assert_int_eq(t.points[k].line, u.points[k].line);
		ck_assert_int_eq(t.points[k].circle, u.points[k].circle);
		ck_assert_int_eq(t.points[k].visible, u.points[k].visible);
		ck_assert_mem_eq(t.points[k].pw, u.points[k].pw, sizeof t.points[k].pw);
		ck_assert_mem_eq(t.points[k].px, u.points[k].px, sizeof t.points[k].px);
	}
	catacal_truth_free(&u);
	catacal_truth_free(&t);
	catacal_truth_free(NULL);
}
END_TEST

/* Edits of a good truth file, each rejected with its code and the line it is on. */
START_TEST(t_truth_malformed)
{
	static const struct {
		const char *what, *from, *to, *needle;
		int code;
	} edits[] = {
		{"no version", "catacal_truth = 2", "", "'catacal_truth = 2'", CATACAL_E_VERSION},
		{"newer version", "catacal_truth = 2", "catacal_truth = 9", ":2:", CATACAL_E_VERSION},
		{"bad point", "point = 0 0 27.5", "point = 0 0 x27.5", ":", CATACAL_E_PARSE},
		{"bad visible", "\npoint = 0 1 ", "\npoint = 0 0 27.5 0 0 1 1 2 2 27.5 0 0\npoint = 0 1 ",
		 ":", CATACAL_E_PARSE},
		{"old point", "\npoint = 0 1 ", "\npoint = 0 0 27.5 0 0 1 1 1\npoint = 0 1 ",
		 "margin Xr Yr Zr", CATACAL_E_PARSE},
		{"wrong place", "point = 0 0 27.5 0 0", "point = 0 0 27.6 0 0", "not where",
		 CATACAL_E_RANGE},
		{"off the pattern", "point = 0 0 27.5", "point = 0 9 27.5", "not on", CATACAL_E_RANGE},
		{"twice", "\npoint = 0 1 ", "\npoint = 0 0 27.5 0 0 1 1 1 2 27.5 0 0\npoint = 0 1 ",
		 "twice", CATACAL_E_KEY},
		{"unknown key", "catacal_truth = 2", "catacal_truth = 2\ncolour = 3", ":3:",
		 CATACAL_E_KEY},
		{"unknown render key", "catacal_truth = 2", "catacal_truth = 2\nrender_x = 3", ":3:",
		 CATACAL_E_KEY},
		{"bad render key", "render_seam_mm = 0 0", "render_seam_mm = 0", "2 numbers",
		 CATACAL_E_PARSE},
		{"render out of range", "render_line_width_var = 0", "render_line_width_var = 5",
		 "line_width_var", CATACAL_E_RANGE},
		{"bad params", "\nk = ", "\nk = 1.5 #", ":", CATACAL_E_MODEL_K},
		{"bad pattern", "vertical_lines = 17", "vertical_lines = two", ":", CATACAL_E_PARSE},
	};
	struct catacal_model m;
	struct catacal_pattern p;
	struct catacal_render_options o;
	struct catacal_truth t;
	struct catacal_diag d;
	const char *good = tu_tmp("good.truth"), *bad = tu_tmp("bad.truth");
	char *text;
	size_t i;

	catacal_pattern_default(&p);
	modern_scene(&m, &o);
	m.k = 3.92;
	ck_assert_int_eq(catacal_truth_make(&m, &p, &o, &t, &d), CATACAL_OK);
	ck_assert_int_eq(catacal_truth_write(good, &t, &d), CATACAL_OK);
	catacal_truth_free(&t);
	text = tu_read_file(good, NULL);
	ck_assert_ptr_nonnull(text);
	for (i = 0; i < sizeof edits / sizeof edits[0]; i++) {
		char *at = strstr(text, edits[i].from), *mod;
		size_t fl = strlen(edits[i].from), tl = strlen(edits[i].to), n = strlen(text);
		int rc;

		ck_assert_msg(at != NULL, "%s: '%s' not in the file", edits[i].what, edits[i].from);
		mod = malloc(n - fl + tl + 1);
		memcpy(mod, text, (size_t)(at - text));
		memcpy(mod + (at - text), edits[i].to, tl);
		strcpy(mod + (at - text) + tl, at + fl);
		tu_write_file(bad, mod, strlen(mod));
		free(mod);
		rc = catacal_truth_read(bad, &t, &d);
		ck_assert_msg(rc == edits[i].code, "%s: got %d (%s)", edits[i].what, rc, d.msg);
		ck_assert_msg(strstr(d.msg, "bad.truth") && strstr(d.msg, edits[i].needle),
		              "%s: message '%s'", edits[i].what, d.msg);
		ck_assert_ptr_null(t.points);
	}
	/* truncated: the last point missing */
	*strrchr(text, '\n') = '\0';
	*(strrchr(text, '\n') + 1) = '\0';
	tu_write_file(bad, text, strlen(text));
	ck_assert_int_eq(catacal_truth_read(bad, &t, &d), CATACAL_E_TRUNCATED);
	free(text);
}
END_TEST

/* The bundled images are exactly what data/make-data.sh renders, and look right. */
START_TEST(t_bundled_data)
{
	static const char *const names[] = {"paper-320x240", "modern-640x480", "hard-640x480"};
	char *out;
	size_t i;
	int rc;

	rc = tu_run(&out, "mkdir -p '%s/data' && cp '%s'/data/*.pattern '%s'/data/*.params '%s/data' && "
	            "'%s/data/make-data.sh' '%s/bin/catacal-render' '%s/data'",
	            tu_tmpdir(), TOP, TOP, tu_tmpdir(), TOP, BUILD_DIR, tu_tmpdir());
	ck_assert_msg(rc == 0, "make-data.sh failed:\n%s", out);
	free(out);
	for (i = 0; i < 3; i++) {
		struct catacal_truth t;
		struct catacal_image img;
		struct catacal_render_options o;
		struct catacal_diag d;

		rc = tu_run(&out, "cmp '%s/data/%s.pgm' '%s/data/%s.pgm' && cmp '%s/data/%s.truth' "
		            "'%s/data/%s.truth'",
		            TOP, names[i], tu_tmpdir(), names[i], TOP, names[i], tu_tmpdir(),
		            names[i]);
		ck_assert_msg(rc == 0, "data/%s differs from a fresh render: %s", names[i], out);
		free(out);
		catacal_render_options_default(&o);
		if (i == 2) { /* the mast of data/make-data.sh */
			o.occluders = 1;
			o.occluder_azimuth[0] = 72.7 * M_PI / 180;
			o.occluder_width[0] = 10 * M_PI / 180;
		}
		{
			char path[4200];

			snprintf(path, sizeof path, "%s/data/%s.truth", TOP, names[i]);
			ck_assert_int_eq(catacal_truth_read(path, &t, &d), CATACAL_OK);
			snprintf(path, sizeof path, "%s/data/%s.pgm", TOP, names[i]);
			ck_assert_int_eq(catacal_pnm_read(path, CATACAL_PNM_GREY8, &img, &d), CATACAL_OK);
		}
		ck_assert_int_eq(img.width, t.params.width);
		ck_assert_int_gt(check_dark_junctions(&img, &t, &o), 3 * t.nvisible);
		catacal_image_free(&img);
		catacal_truth_free(&t);
	}
}
END_TEST

START_TEST(t_tool)
{
	char *out;
	int rc;

	rc = tu_run(&out, "'%s/bin/catacal-render' --noise 3 -o '%s' -t '%s'", BUILD_DIR,
	            tu_tmp("t.pgm"), tu_tmp("t.truth"));
	ck_assert_msg(rc == 0, "%s", out);
	free(out);
	rc = tu_run(&out, "head -c 15 '%s'", tu_tmp("t.pgm"));
	ck_assert_str_eq(out, "P5\n320 240\n255\n");
	free(out);
	rc = tu_run(&out, "'%s/bin/catacal-render' -S 0 -o '%s'", BUILD_DIR, tu_tmp("x.pgm"));
	ck_assert_int_ne(rc, 0);
	ck_assert(strstr(out, "--supersample") != NULL);
	free(out);
	rc = tu_run(&out, "'%s/bin/catacal-render' --delta 0,0,-5000 -o '%s'", BUILD_DIR,
	            tu_tmp("x.pgm"));
	ck_assert_int_ne(rc, 0);
	ck_assert(strstr(out, "no intersection") != NULL);
	free(out);
	rc = tu_run(&out, "'%s/bin/catacal-render' --k 2 -o '%s'", BUILD_DIR, tu_tmp("x.pgm"));
	ck_assert_int_ne(rc, 0);
	ck_assert(strstr(out, "k must be > 2") != NULL);
	free(out);
	rc = tu_run(&out, "'%s/bin/catacal-render' --centre 3 -o '%s'", BUILD_DIR, tu_tmp("x.pgm"));
	ck_assert_int_ne(rc, 0);
	free(out);
	rc = tu_run(&out, "test -e '%s'", tu_tmp("x.pgm")); /* no partial output */
	ck_assert_int_ne(rc, 0);
	free(out);
	/* the real cameras' options: documented, used, refused out of range */
	rc = tu_run(&out, "'%s/bin/catacal-render' --help", BUILD_DIR);
	ck_assert_int_eq(rc, 0);
	{
		static const char *const opts[] = {
			"--lens", "--defocus-rim", "--motion-blur", "--mirror-c", "--mirror-tilt",
			"--pinhole-offset", "--pattern-tilt", "--helix", "--seam", "--diameter-error",
			"--line-width-var", "--exposure", "--shot-noise", "--bayer", "--colour", "--tint",
			"--highlight", "--light", "--windows", "--dark-objects", "--bars", "--cables", "--jpeg",
			"--aspect",
		};
		size_t i;

		for (i = 0; i < sizeof opts / sizeof opts[0]; i++)
			ck_assert_msg(strstr(out, opts[i]) != NULL, "--help lacks %s", opts[i]);
	}
	free(out);
	rc = tu_run(&out, "'%s/bin/catacal-render' --mirror-tilt 1,30 --lens -0.1,0.01 --seam 1.5,20 "
	            "--bayer --colour --jpeg 75,422 -o '%s' -t '%s' && head -c 2 '%s' && "
	            "grep -c '^render_seam_mm = 1.5 ' '%s'",
	            BUILD_DIR, tu_tmp("c.ppm"), tu_tmp("c.truth"), tu_tmp("c.ppm"), tu_tmp("c.truth"));
	ck_assert_msg(rc == 0, "%s", out);
	ck_assert_str_eq(out, "P61\n");
	free(out);
	rc = tu_run(&out, "'%s/bin/catacal-render' --mirror-tilt 20,0 -o '%s'", BUILD_DIR,
	            tu_tmp("x.pgm"));
	ck_assert_int_ne(rc, 0);
	ck_assert_msg(strstr(out, "mirror_tilt") != NULL, "%s", out);
	free(out);
}
END_TEST


/* ---- real cameras and targets ---------------------------------------------------------- */

/* The lens is OpenCV's radtan on (x, y) = ((u - u0) / alpha, (v - v0) / (aspect alpha)). */
START_TEST(t_lens_convention)
{
	struct catacal_model m;
	struct catacal_pattern p;
	struct catacal_render_options o;
	struct catacal_truth t;
	struct catacal_diag d;
	int k, n = 0;

	catacal_pattern_default(&p);
	modern_scene(&m, &o);
	m.aspect = 1.03;
	o.lens_k1 = -0.2;
	o.lens_k2 = 0.03;
	o.lens_p1 = 0.001;
	o.lens_p2 = -0.002;
	ck_assert_int_eq(catacal_truth_make(&m, &p, &o, &t, &d), CATACAL_OK);
	for (k = 0; k < t.npoints; k++) {
		const struct catacal_truth_point *q = &t.points[k];
		double px[2], x, y, r2, rad, xd, yd;

		if (catacal_model_project(&m, q->pw, px) != CATACAL_OK)
			continue;
		x = (px[0] - m.u0) / m.alpha;
		y = (px[1] - m.v0) / (m.aspect * m.alpha);
		r2 = x * x + y * y;
		rad = 1 + o.lens_k1 * r2 + o.lens_k2 * r2 * r2;
		xd = x * rad + 2 * o.lens_p1 * x * y + o.lens_p2 * (r2 + 2 * x * x);
		yd = y * rad + o.lens_p1 * (r2 + 2 * y * y) + 2 * o.lens_p2 * x * y;
		ck_assert_msg(fabs(q->px[0] - (m.u0 + m.alpha * xd)) < 1e-6 &&
		                  fabs(q->px[1] - (m.v0 + m.aspect * m.alpha * yd)) < 1e-6,
		              "point (%d, %d): truth (%.9f, %.9f), radtan (%.9f, %.9f)", q->line,
		              q->circle, q->px[0], q->px[1], m.u0 + m.alpha * xd,
		              m.v0 + m.aspect * m.alpha * yd);
		/* the lens moves it: the truth is not the closed form */
		ck_assert(hypot(q->px[0] - px[0], q->px[1] - px[1]) > 0.01);
		n++;
	}
	ck_assert_int_gt(n, 80);
	catacal_truth_free(&t);
}
END_TEST

/* Cylinder x^2 + y^2 = r^2 met from inside by the ray o + t d, t > 0. */
static void cyl(const double o[3], const double d[3], double r, double out[3])
{
	double a = d[0] * d[0] + d[1] * d[1], b = 2 * (o[0] * d[0] + o[1] * d[1]);
	double c = o[0] * o[0] + o[1] * o[1] - r * r, t = (-b + sqrt(b * b - 4 * a * c)) / (2 * a);
	int i;

	for (i = 0; i < 3; i++)
		out[i] = o[i] + t * d[i];
}

/*
 * The traced mirror: aligned, its rays are the closed form's (through F, same direction);
 * misaligned, the real ray of each truth pixel meets the glass where the truth says the
 * crossing really is, and that is the labelled point on a cylinder of the real diameter.
 */
START_TEST(t_traced_mirror)
{
	struct catacal_model m;
	struct catacal_pattern p;
	struct catacal_render_options o;
	struct catacal_truth t;
	struct catacal_diag d;
	double org[3], dir[3], ref[3], worst = 0.0;
	int k, n = 0, i, j;

	catacal_pattern_default(&p);
	modern_scene(&m, &o);
	o.mirror_tilt = 1e-15; /* traced, but aligned */
	for (i = 0; i < 9; i++)
		for (j = 0; j < 9; j++) {
			double u = 120 + 50 * i, v = 40 + 50 * j, w[3], dist, c;

			if (catacal_model_backproject_world(&m, u, v, ref) != CATACAL_OK)
				continue;
			ck_assert_int_eq(catacal_render_ray(&m, &p, &o, u, v, org, dir, &d), CATACAL_OK);
			/* direction and the line through Delta (F) */
			c = dir[0] * ref[0] + dir[1] * ref[1] + dir[2] * ref[2];
			ck_assert_msg(c > 1 - 1e-12, "pixel (%g, %g): cos %.15f", u, v, c);
			w[0] = m.dx - org[0];
			w[1] = m.dy - org[1];
			w[2] = m.dz - org[2];
			dist = hypot(hypot(w[1] * dir[2] - w[2] * dir[1], w[2] * dir[0] - w[0] * dir[2]),
			             w[0] * dir[1] - w[1] * dir[0]);
			ck_assert_msg(dist < 1e-9, "pixel (%g, %g): the ray misses F by %g mm", u, v, dist);
			n++;
		}
	ck_assert_int_gt(n, 40);
	o.mirror_tilt = 1.2 * M_PI / 180;
	o.mirror_tilt_azimuth = 0.7;
	o.pinhole_offset_mm[0] = 0.3;
	o.pinhole_offset_mm[1] = -0.2;
	o.pinhole_offset_mm[2] = 0.4;
	o.lens_k1 = 0.05;
	o.diameter_error_mm = 0.5;
	ck_assert_int_eq(catacal_truth_make(&m, &p, &o, &t, &d), CATACAL_OK);
	ck_assert_int_gt(t.nvisible, 70);
	for (k = 0, n = 0; k < t.npoints; k++) {
		const struct catacal_truth_point *q = &t.points[k];
		double hitp[3], px[2], e, rr = hypot(q->pr[0], q->pr[1]);

		if (!q->visible)
			continue;
		ck_assert_int_eq(catacal_render_ray(&m, &p, &o, q->px[0], q->px[1], org, dir, &d),
		                 CATACAL_OK);
		cyl(org, dir, 0.5 * (p.diameter_mm + o.diameter_error_mm), hitp);
		e = hypot(hypot(hitp[0] - q->pr[0], hitp[1] - q->pr[1]), hitp[2] - q->pr[2]);
		worst = fmax(worst, e);
		ck_assert_msg(e < 1e-6, "point (%d, %d): the real ray meets the glass %g mm away",
		              q->line, q->circle, e);
		/* the real point: the label's azimuth and height, on the real cylinder */
		ck_assert(fabs(rr - 27.75) < 1e-9 && fabs(q->pr[2] - q->pw[2]) < 1e-9);
		ck_assert(fabs(remainder(atan2(q->pr[1], q->pr[0]) - atan2(q->pw[1], q->pw[0]),
		                         2 * M_PI)) < 1e-9);
		/* and not where the closed form puts it */
		ck_assert_int_eq(catacal_model_project(&m, q->pw, px), CATACAL_OK);
		ck_assert(hypot(px[0] - q->px[0], px[1] - q->px[1]) > 0.2);
		n++;
	}
	ck_assert_int_eq(n, t.nvisible);
	catacal_truth_free(&t);
	/* a 2 mm glass wall under the print: aligned, the truth is the wall's projection */
	p.wall_mm = 2.0;
	o.diameter_error_mm = 0.0;
	o.lens_k1 = 0.0;
	memset(o.pinhole_offset_mm, 0, sizeof o.pinhole_offset_mm);
	o.mirror_tilt = 1e-15;
	ck_assert_int_eq(catacal_truth_make(&m, &p, &o, &t, &d), CATACAL_OK);
	for (k = 0, n = 0; k < t.npoints; k++) {
		const struct catacal_truth_point *q = &t.points[k];
		struct catacal_wall w;
		double px[2];

		catacal_pattern_wall(&p, &w);
		if (!q->visible)
			continue;
		ck_assert_int_eq(catacal_pattern_project(&m, &w, q->pw, px), CATACAL_OK);
		ck_assert_msg(hypot(px[0] - q->px[0], px[1] - q->px[1]) < 1e-6,
		              "point (%d, %d): traced (%.9f, %.9f), the wall's projection (%.9f, %.9f)",
		              q->line, q->circle, q->px[0], q->px[1], px[0], px[1]);
		n++;
	}
	ck_assert_int_gt(n, 70);
	catacal_truth_free(&t);
	/* misaligned: the real ray refracted through the wall reaches the real crossing */
	o.mirror_tilt = 1.0 * M_PI / 180;
	o.pinhole_offset_mm[0] = 0.3;
	ck_assert_int_eq(catacal_truth_make(&m, &p, &o, &t, &d), CATACAL_OK);
	for (k = 0, n = 0; k < t.npoints; k++) {
		const struct catacal_truth_point *q = &t.points[k];
		struct catacal_wall w;
		double hitp[3];

		catacal_pattern_wall(&p, &w);
		if (!q->visible)
			continue;
		ck_assert_int_eq(catacal_render_ray(&m, &p, &o, q->px[0], q->px[1], org, dir, &d),
		                 CATACAL_OK);
		ck_assert_int_eq(catacal_wall_trace(&w, org, dir, hitp), CATACAL_OK);
		ck_assert_msg(hypot(hypot(hitp[0] - q->pr[0], hitp[1] - q->pr[1]), hitp[2] - q->pr[2]) <
		                  1e-6,
		              "point (%d, %d) misses the print through the wall", q->line, q->circle);
		n++;
	}
	ck_assert_int_gt(n, 70);
	catacal_truth_free(&t);
}
END_TEST

/*
 * A real strip (tilted, helical, with a seam, uneven lines) behind a lens and a tilted
 * mirror: at every visible crossing of the truth the noiseless image is dark (ink), and
 * the real point lies on the tilted cylinder where the seam and the helix put it.
 */
START_TEST(t_real_strip)
{
	struct catacal_model m;
	struct catacal_pattern p;
	struct catacal_render_options o;
	struct catacal_truth t;
	struct catacal_diag d;
	float *f;
	int k, n = 0, seam_line_moved = 0;

	catacal_pattern_default(&p);
	modern_scene(&m, &o);
	o.noise_sigma = 0;
	o.blur_sigma_px = 0;
	o.mirror_tilt = 0.8 * M_PI / 180;
	o.lens_k1 = -0.1;
	o.pattern_tilt[0] = 0.01;
	o.pattern_tilt[1] = -0.012;
	o.helix_pitch_mm = 2.5;
	o.seam_mm = 1.5;
	o.seam_azimuth = 1.0;
	o.line_width_var = 0.5;
	ck_assert_int_eq(catacal_truth_make(&m, &p, &o, &t, &d), CATACAL_OK);
	ck_assert_int_gt(t.nvisible, 70);
	f = malloc(sizeof *f * 640 * 480);
	ck_assert_int_eq(catacal_render_float(&m, &p, &o, f, &d), CATACAL_OK);
	for (k = 0; k < t.npoints; k++) {
		const struct catacal_truth_point *q = &t.points[k];
		int x = (int)floor(q->px[0] + 0.5), y = (int)floor(q->px[1] + 0.5);
		double ps[3], ct = cos(o.pattern_tilt[0]), st = sin(o.pattern_tilt[0]);
		double cy = cos(o.pattern_tilt[1]), sy = sin(o.pattern_tilt[1]), a[3];

		if (!q->visible)
			continue;
		ck_assert_msg(f[y * 640 + x] < 0.5 * (o.paper + o.ink),
		              "crossing (%d, %d) at (%.2f, %.2f): %.1f is not ink", q->line, q->circle,
		              q->px[0], q->px[1], f[y * 640 + x]);
		/* P_s = Rx^T Ry^T P_w: on the strip's cylinder of the file's radius */
		a[0] = cy * q->pr[0] - sy * q->pr[2];
		a[1] = q->pr[1];
		a[2] = sy * q->pr[0] + cy * q->pr[2];
		ps[0] = a[0];
		ps[1] = ct * a[1] + st * a[2];
		ps[2] = -st * a[1] + ct * a[2];
		ck_assert_msg(fabs(hypot(ps[0], ps[1]) - 27.5) < 1e-9, "radius %.12f",
		              hypot(ps[0], ps[1]));
		/* the helix: heights within half a pitch of the nominal */
		ck_assert(fabs(ps[2] - q->pw[2]) <= 0.5 * o.helix_pitch_mm + 1e-9);
		seam_line_moved += fabs(remainder(atan2(ps[1], ps[0]) - atan2(q->pw[1], q->pw[0]),
		                                  2 * M_PI)) * 27.5 > 0.5;
		n++;
	}
	ck_assert_int_eq(n, t.nvisible);
	/* the seam's gap moves the lines next to it by about 0.75 mm */
	ck_assert_int_gt(seam_line_moved, 0);
	free(f);
	catacal_truth_free(&t);
}
END_TEST

/* The sensor and scene factors: seeded, bounded, and doing what they say. */
START_TEST(t_real_sensor)
{
	struct catacal_model m;
	struct catacal_pattern p;
	struct catacal_render_options o, o2;
	struct catacal_image a, b, c;
	struct catacal_truth t, t2;
	struct catacal_diag d;
	double diff = 0.0;
	size_t i;

	catacal_pattern_default(&p);
	modern_scene(&m, &o);
	o.full_well = 5000;
	o.iso_gain = 2;
	o.read_noise_e = 5;
	o.exposure_ev = 0.7;
	o.bayer = 1;
	o.colour = 1;
	o.tint[0] = 1.3;
	o.tint[1] = 1.0;
	o.tint[2] = 0.7;
	o.highlight = 300;
	o.windows = 2;
	o.dark_objects = 2;
	o.bars = 1;
	o.cables = 2;
	o.defocus_rim_px = 1.5;
	o.motion_blur = 0.003;
	ck_assert_int_eq(catacal_render(&m, &p, &o, &a, &d), CATACAL_OK);
	ck_assert_int_eq(a.format, CATACAL_PIXFMT_RGB24);
	ck_assert_int_eq(catacal_render(&m, &p, &o, &b, &d), CATACAL_OK);
	ck_assert_mem_eq(a.data, b.data, (size_t)a.stride * (size_t)a.height);
	catacal_image_free(&b);
	/* the tint: red above blue on the paper; over-exposed paper clips */
	{
		long sr = 0, sb = 0, clip = 0;

		for (i = 0; i < (size_t)a.width * (size_t)a.height; i++) {
			sr += a.data[3 * i];
			sb += a.data[3 * i + 2];
			clip += a.data[3 * i] == 255;
		}
		ck_assert_int_gt(sr, sb + sb / 4);
		ck_assert_int_gt(clip, 1000);
	}
	catacal_image_free(&a);
	/* another seed moves the bars: the truth's visibility follows them */
	o2 = o;
	o2.seed = 2;
	ck_assert_int_eq(catacal_truth_make(&m, &p, &o, &t, &d), CATACAL_OK);
	ck_assert_int_eq(catacal_truth_make(&m, &p, &o2, &t2, &d), CATACAL_OK);
	ck_assert_int_lt(t.nvisible, 85);
	for (i = 0; i < (size_t)t.npoints; i++) {
		ck_assert_double_eq(t.points[i].px[0], t2.points[i].px[0]);
		ck_assert_int_eq(t.points[i].visible, t.points[i].margin >= 2.0);
	}
	catacal_truth_free(&t);
	catacal_truth_free(&t2);
	/* JPEG at quality 50: close to the original, not equal */
	catacal_render_options_default(&o);
	modern_scene(&m, &o);
	ck_assert_int_eq(catacal_render(&m, &p, &o, &a, &d), CATACAL_OK);
	o.jpeg_quality = 50;
	ck_assert_int_eq(catacal_render(&m, &p, &o, &c, &d), CATACAL_OK);
	ck_assert_int_eq(c.format, CATACAL_PIXFMT_GREY8);
	for (i = 0; i < (size_t)a.width * (size_t)a.height; i++)
		diff += fabs((double)a.data[i] - c.data[i]);
	diff /= (double)a.width * a.height;
	ck_assert_msg(diff > 0.3 && diff < 6.0, "JPEG q50 mean difference %.2f", diff);
	catacal_image_free(&a);
	catacal_image_free(&c);
}
END_TEST

/* A format 1 truth file (before the real cameras) is still read. */
START_TEST(t_truth_version1)
{
	struct catacal_model m;
	struct catacal_pattern p;
	struct catacal_render_options o;
	struct catacal_truth t, u;
	struct catacal_diag d;
	const char *path = tu_tmp("v2.truth"), *old = tu_tmp("v1.truth");
	char *text, *out, *line, *w;
	int k;

	catacal_pattern_default(&p);
	modern_scene(&m, &o);
	ck_assert_int_eq(catacal_truth_make(&m, &p, &o, &t, &d), CATACAL_OK);
	ck_assert_int_eq(catacal_truth_write(path, &t, &d), CATACAL_OK);
	text = tu_read_file(path, NULL);
	ck_assert_ptr_nonnull(text);
	out = calloc(strlen(text) + 1, 1);
	/* format 1: version 1, no render keys, points without margin and real point */
	for (line = strtok(text, "\n"), w = out; line; line = strtok(NULL, "\n")) {
		if (strncmp(line, "render_", 7) == 0)
			continue;
		if (strcmp(line, "catacal_truth = 2") == 0)
			line = "catacal_truth = 1";
		if (strncmp(line, "point = ", 8) == 0) {
			char *sp = line;
			int fields = 0;

			while ((sp = strchr(sp + 1, ' ')) && ++fields < 10)
				;
			if (sp)
				*sp = '\0';
		}
		w += sprintf(w, "%s\n", line);
	}
	tu_write_file(old, out, strlen(out));
	ck_assert_int_eq(catacal_truth_read(old, &u, &d), CATACAL_OK);
	ck_assert_int_eq(u.nvisible, t.nvisible);
	for (k = 0; k < t.npoints; k++) {
		ck_assert_double_eq(u.points[k].px[0], t.points[k].px[0]);
		ck_assert_double_eq(u.points[k].pr[2], t.points[k].pw[2]);
		ck_assert(u.points[k].margin == (t.points[k].visible ? 2.0 : -1.0));
	}
	catacal_truth_free(&u);
	/* format 1 has no render keys */
	{
		const char *key = "catacal_truth = 1\n", *at = strstr(out, key);
		size_t head = (size_t)(at - out) + strlen(key);
		char *mod = malloc(strlen(out) + 64);

		memcpy(mod, out, head);
		sprintf(mod + head, "render_seam_mm = 0 0\n%s", out + head);
		tu_write_file(old, mod, strlen(mod));
		free(mod);
	}
	ck_assert_int_eq(catacal_truth_read(old, &u, &d), CATACAL_E_KEY);
	ck_assert(strstr(d.msg, "render_seam_mm") != NULL);
	free(out);
	free(text);
	catacal_truth_free(&t);
}
END_TEST

/* Each new option out of range is refused with its name. */
START_TEST(t_real_bad_options)
{
	static const struct {
		const char *name;
		size_t off;
		double v;
	} bad_d[] = {
#define B(f, v) {#f, offsetof(struct catacal_render_options, f), v}
		B(lens_k1, 1.5), B(lens_p2, -0.2), B(defocus_rim_px, 11), B(motion_blur, 0.2),
		B(mirror_tilt, -0.1), B(mirror_tilt, NAN), B(pinhole_offset_mm[2], 6),
		B(pattern_tilt[1], 0.3), B(helix_pitch_mm, 25), B(seam_mm, -21),
		B(diameter_error_mm, INFINITY), B(line_width_var, 0.95), B(exposure_ev, 5),
		B(full_well, 50), B(iso_gain, 0.5), B(read_noise_e, -1), B(tint[2], 5),
		B(highlight, -3), B(light_ratio, 0.5), B(light_azimuth, NAN),
#undef B
	};
	struct catacal_render_options o;
	struct catacal_diag d;
	size_t i;

	for (i = 0; i < sizeof bad_d / sizeof bad_d[0]; i++) {
		catacal_render_options_default(&o);
		memcpy((char *)&o + bad_d[i].off, &bad_d[i].v, sizeof(double));
		ck_assert_int_eq(catacal_render_options_check(&o, &d), CATACAL_E_RENDER);
		ck_assert_msg(strstr(d.msg, bad_d[i].name) != NULL, "%s: '%s'", bad_d[i].name, d.msg);
	}
	catacal_render_options_default(&o);
	o.bars = 5;
	ck_assert_int_eq(catacal_render_options_check(&o, &d), CATACAL_E_RENDER);
	o.bars = 0;
	o.jpeg_subsampling = 411;
	ck_assert_int_eq(catacal_render_options_check(&o, &d), CATACAL_E_RENDER);
	ck_assert(strstr(d.msg, "jpeg_subsampling") != NULL);
	o.jpeg_subsampling = 0;
	o.bayer = 2;
	ck_assert_int_eq(catacal_render_options_check(&o, &d), CATACAL_E_RENDER);
	o.bayer = 0;
	ck_assert_int_eq(catacal_render_options_check(&o, &d), CATACAL_OK);
}
END_TEST

Suite *catacal_suite_render(void);
Suite *catacal_suite_render(void)
{
	Suite *s = suite_create("render");
	TCase *tc = tu_tcase("scene", 120);

	tcase_add_test(tc, t_dark_junctions);
	tcase_add_test(tc, t_truth_is_the_model);
	tcase_add_test(tc, t_deterministic);
	tcase_add_test(tc, t_converges);
	tcase_add_test(tc, t_bad_options);
	tcase_add_test(tc, t_impossible_scenes);
	tcase_add_test(tc, t_lens_convention);
	tcase_add_test(tc, t_traced_mirror);
	tcase_add_test(tc, t_real_strip);
	tcase_add_test(tc, t_real_sensor);
	tcase_add_test(tc, t_real_bad_options);
	suite_add_tcase(s, tc);
	tc = tu_tcase("files", 120);
	tcase_add_test(tc, t_truth_files);
	tcase_add_test(tc, t_truth_malformed);
	tcase_add_test(tc, t_truth_version1);
	tcase_add_test(tc, t_bundled_data);
	tcase_add_test(tc, t_tool);
	suite_add_tcase(s, tc);
	return s;
}
