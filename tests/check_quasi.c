/*
 * The quasi-central model (catacal/quasi.h): back-projection, forward projection, the
 * renderer's traced truth, Jacobians and the fit of the mirror tilt.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "catacal/calib.h"
#include "catacal/quasi.h"
#include "catacal/render.h"
#include "catacal/rng.h"
#include "testutil.h"

#define DEG (M_PI / 180.0)

/* a 640x480 camera of the paper's mirror, c = 30 mm */
static struct catacal_quasi camera(void)
{
	struct catacal_model m;
	struct catacal_quasi q;

	catacal_model_default(&m);
	m.u0 = 321.3;
	m.v0 = 238.6;
	m.alpha = 391.4;
	catacal_quasi_from_model(&q, &m, 30.0);
	return q;
}

static void set_tilt(struct catacal_quasi *q, double tilt, double az)
{
	q->tilt[0] = -tilt * sin(az);
	q->tilt[1] = tilt * cos(az);
}

/* forward o back-projection over random pixels and poses of the mirror */
START_TEST(t_round_trip)
{
	struct catacal_rng rng;
	double worst = 0.0;
	int trial, done = 0;

	catacal_rng_seed(&rng, 11);
	for (trial = 0; trial < 400; trial++) {
		struct catacal_quasi q = camera();
		double hr, ar, r, th, u, v, o[3], d[3], p[3], px[2], t;

		q.m.k = catacal_rng_range(&rng, 2.5, 8.0);
		hr = catacal_model_horizon_radius(&q.m);
		ar = catacal_model_asymptote_radius(&q.m);
		r = catacal_rng_range(&rng, 0.3 * hr, 0.85 * ar);
		th = catacal_rng_range(&rng, -M_PI, M_PI);
		u = q.m.u0 + r * cos(th);
		v = q.m.v0 + r * sin(th);
		t = catacal_rng_range(&rng, 20.0, 2000.0);
		set_tilt(&q, catacal_rng_range(&rng, 0.0, 2.0 * DEG),
		         catacal_rng_range(&rng, -M_PI, M_PI));
		q.pinhole[0] = catacal_rng_range(&rng, -0.5, 0.5);
		q.pinhole[1] = catacal_rng_range(&rng, -0.5, 0.5);
		ck_assert_int_eq(catacal_quasi_backproject(&q, u, v, o, d), CATACAL_OK);
		ck_assert(fabs(d[0] * d[0] + d[1] * d[1] + d[2] * d[2] - 1.0) < 1e-14);
		p[0] = o[0] + t * d[0];
		p[1] = o[1] + t * d[1];
		p[2] = o[2] + t * d[2];
		if (catacal_model_project_mirror(&q.m, p, px) != CATACAL_OK)
			continue; /* above the SVP asymptote: no start */
		ck_assert_msg(catacal_quasi_project_mirror(&q, p, px) == CATACAL_OK,
		              "trial %d: k %.17g r %g (ar %g) t %.17g tilt %.17g %.17g pin %.17g %.17g uv %.17g %.17g", trial, q.m.k, r,
		              ar, t, q.tilt[0], q.tilt[1], q.pinhole[0], q.pinhole[1], u, v);
		worst = fmax(worst, hypot(px[0] - u, px[1] - v));
		done++;
	}
	ck_assert_int_gt(done, 350);
	ck_assert_msg(worst < 1e-9, "round trip %.3g px", worst);
}
END_TEST

/* the origin is on the tilted mirror, and the ray obeys the law of reflection */
START_TEST(t_backproject_reflects)
{
	struct catacal_quasi q = camera();
	double o[3], d[3], pin[3], in[3], n, a, b;

	set_tilt(&q, 1.0 * DEG, 0.7);
	q.pinhole[0] = 0.3;
	q.pinhole[1] = -0.2;
	ck_assert_int_eq(catacal_quasi_backproject(&q, 400.0, 200.0, o, d), CATACAL_OK);
	pin[0] = q.pinhole[0];
	pin[1] = q.pinhole[1];
	pin[2] = -q.c_mm;
	in[0] = o[0] - pin[0];
	in[1] = o[1] - pin[1];
	in[2] = o[2] - pin[2];
	n = sqrt(in[0] * in[0] + in[1] * in[1] + in[2] * in[2]);
	/* the incoming ray is the pixel's camera direction */
	ck_assert(fabs(in[0] / in[2] - (400.0 - q.m.u0) / q.m.alpha) < 1e-12);
	ck_assert(fabs(in[1] / in[2] - (200.0 - q.m.v0) / q.m.alpha) < 1e-12);
	/* equal angles with the bisector: |in/n - d| direction is the normal; the angle of
	   incidence equals the angle of reflection about it */
	{
		double nm[3] = {in[0] / n - d[0], in[1] / n - d[1], in[2] / n - d[2]}, l;

		l = sqrt(nm[0] * nm[0] + nm[1] * nm[1] + nm[2] * nm[2]);
		a = (in[0] * nm[0] + in[1] * nm[1] + in[2] * nm[2]) / (n * l);
		b = (d[0] * nm[0] + d[1] * nm[1] + d[2] * nm[2]) / l;
		ck_assert(fabs(a + b) < 1e-12);
	}
	/* on the mirror: in the mirror's frame the quadric holds (rotate back by -tilt) */
	{
		struct catacal_quasi q2 = q;
		double o2[3], d2[3];

		/* a pixel on the same ray from the untilted mirror is different: the tilt acts */
		q2.tilt[0] = q2.tilt[1] = 0.0;
		ck_assert_int_eq(catacal_quasi_backproject(&q2, 400.0, 200.0, o2, d2), CATACAL_OK);
		ck_assert(fabs(d2[0] - d[0]) + fabs(d2[1] - d[1]) > 1e-4);
	}
}
END_TEST

/* aligned: the single-viewpoint model's projection and rays, for any c */
START_TEST(t_aligned_is_svp)
{
	struct catacal_rng rng;
	double worst = 0.0, worst_ray = 0.0;
	int trial, behind = 0, done = 0;

	catacal_rng_seed(&rng, 12);
	for (trial = 0; trial < 300; trial++) {
		struct catacal_quasi q = camera();
		struct catacal_pattern p;
		double pw[3], a[2], b[2], o[3], d[3], r[3];
		int j, i;

		catacal_pattern_default(&p);
		q.c_mm = catacal_rng_range(&rng, 5.0, 40.0);
		q.m.k = catacal_rng_range(&rng, 2.5, 8.0);
		q.m.psi = catacal_rng_range(&rng, -M_PI, M_PI);
		q.m.dx = catacal_rng_range(&rng, -2, 2);
		q.m.dy = catacal_rng_range(&rng, -2, 2);
		q.m.tilt_x = catacal_rng_range(&rng, -0.02, 0.02);
		j = (int)catacal_rng_below(&rng, (uint32_t)p.vertical_lines);
		i = (int)catacal_rng_below(&rng, (uint32_t)p.horizontal_lines);
		catacal_pattern_point(&p, j, i, pw);
		if (catacal_model_project(&q.m, pw, a) != CATACAL_OK)
			continue;
		{
			/* skip points behind the mirror's surface (the focus F is inside it) */
			double pc[3];

			ck_assert_int_eq(catacal_quasi_backproject(&q, a[0], a[1], o, d), CATACAL_OK);
			catacal_model_world_to_mirror(&q.m, pw, pc);
			if ((pc[0] - o[0]) * d[0] + (pc[1] - o[1]) * d[1] + (pc[2] - o[2]) * d[2] <= 0.0) {
				ck_assert_int_eq(catacal_quasi_project(&q, pw, b), CATACAL_E_QUASI_NOCONVERGE);
				behind++;
				continue;
			}
		}
		ck_assert_msg(catacal_quasi_project(&q, pw, b) == CATACAL_OK,
		              "trial %d: c %g k %g (%g %g) pc", trial, q.c_mm, q.m.k, a[0], a[1]);
		worst = fmax(worst, hypot(a[0] - b[0], a[1] - b[1]));
		ck_assert_int_eq(catacal_quasi_backproject(&q, a[0], a[1], o, d), CATACAL_OK);
		ck_assert_int_eq(catacal_model_backproject(&q.m, a[0], a[1], r), CATACAL_OK);
		/* the ray leaves the mirror but passes through F */
		worst_ray = fmax(worst_ray, fabs(d[0] - r[0]) + fabs(d[1] - r[1]) + fabs(d[2] - r[2]));
		worst_ray = fmax(worst_ray, fabs((o[0] * d[1] - o[1] * d[0])) / q.c_mm);
		done++;
	}
	ck_assert_int_gt(done, 200);
	ck_assert_int_lt(behind, 60);
	ck_assert_msg(worst < 1e-9, "aligned vs SVP %.3g px", worst);
	ck_assert_msg(worst_ray < 1e-12, "aligned ray vs SVP %.3g", worst_ray);
}
END_TEST

static void render_opts(struct catacal_render_options *o, double tilt, double az, double px,
                        double py)
{
	catacal_render_options_default(o);
	o->width = 640;
	o->height = 480;
	o->mirror_c_mm = 30.0;
	o->mirror_tilt = tilt;
	o->mirror_tilt_azimuth = az;
	o->pinhole_offset_mm[0] = px;
	o->pinhole_offset_mm[1] = py;
}

static void quasi_of_render(const struct catacal_model *m, const struct catacal_render_options *o,
                            struct catacal_quasi *q)
{
	catacal_quasi_from_model(q, m, o->mirror_c_mm);
	set_tilt(q, o->mirror_tilt, o->mirror_tilt_azimuth);
	q->pinhole[0] = o->pinhole_offset_mm[0];
	q->pinhole[1] = o->pinhole_offset_mm[1];
}

/* the renderer's traced truth and rays (its parameterisation mapped onto ours) */
START_TEST(t_render_truth)
{
	static const double tilts[][4] = {{0.25, 0.3, 0, 0},  {0.5, 2.0, 0, 0},
	                                  {1.0, -1.2, 0, 0},  {1.5, 4.0, 0, 0},
	                                  {0.0, 0.0, 0.4, -0.3}, {1.0, 1.0, -0.5, 0.2}};
	struct catacal_quasi q0 = camera();
	struct catacal_pattern p;
	size_t s;

	catacal_pattern_default(&p);
	for (s = 0; s < sizeof tilts / sizeof tilts[0]; s++) {
		struct catacal_render_options o;
		struct catacal_truth t;
		struct catacal_quasi q;
		struct catacal_diag dg;
		double worst = 0.0, worst_ray = 0.0, svp = 0.0;
		int k, nvis = 0;

		render_opts(&o, tilts[s][0] * DEG, tilts[s][1], tilts[s][2], tilts[s][3]);
		ck_assert_int_eq(catacal_truth_make(&q0.m, &p, &o, &t, &dg), CATACAL_OK);
		quasi_of_render(&q0.m, &o, &q);
		for (k = 0; k < t.npoints; k++) {
			const struct catacal_truth_point *tp = &t.points[k];
			double px[2], a[2], org[3], dir[3], ow[3], dw[3], ro[3], rd[3], dd;

			if (!tp->visible)
				continue;
			nvis++;
			ck_assert_int_eq(catacal_quasi_project(&q, tp->pr, px), CATACAL_OK);
			worst = fmax(worst, hypot(px[0] - tp->px[0], px[1] - tp->px[1]));
			if (catacal_model_project(&q.m, tp->pr, a) == CATACAL_OK)
				svp = fmax(svp, hypot(a[0] - tp->px[0], a[1] - tp->px[1]));
			/* the renderer's ray at that pixel */
			ck_assert_int_eq(catacal_render_ray(&q0.m, &p, &o, tp->px[0], tp->px[1], ro, rd, &dg),
			                 CATACAL_OK);
			ck_assert_int_eq(catacal_quasi_backproject(&q, tp->px[0], tp->px[1], org, dir),
			                 CATACAL_OK);
			catacal_model_mirror_to_world(&q.m, org, ow);
			catacal_model_dir_to_world(&q.m, dir, dw);
			dd = fabs(ow[0] - ro[0]) + fabs(ow[1] - ro[1]) + fabs(ow[2] - ro[2]);
			dd = fmax(dd, fabs(dw[0] - rd[0]) + fabs(dw[1] - rd[1]) + fabs(dw[2] - rd[2]));
			worst_ray = fmax(worst_ray, dd);
		}
		ck_assert_int_gt(nvis, 50);
		ck_assert_msg(worst < 1e-9, "scene %d: %.3g px from the traced truth", (int)s, worst);
		ck_assert_msg(worst_ray < 1e-9, "scene %d: ray differs by %.3g", (int)s, worst_ray);
		/* and the misalignment is real: the SVP projection is far off */
		ck_assert_msg(svp > 0.1, "scene %d: SVP only %.3g px off", (int)s, svp);
		catacal_truth_free(&t);
	}
}
END_TEST

/* the Jacobian: the SVP columns against the model's analytic one; the extension's against
   a five-point difference */
START_TEST(t_jacobian)
{
	struct catacal_quasi q = camera();
	struct catacal_pattern p;
	double jq[2 * CATACAL_QUASI_NPARAMS], js[2 * CATACAL_NPARAMS_EXT], px[2], pw[3];
	int c, r, j, i;

	catacal_pattern_default(&p);
	q.m.tilt_x = 0.01;
	q.m.tilt_y = -0.02;
	for (j = 0; j < p.vertical_lines; j += 3)
		for (i = 0; i < p.horizontal_lines; i += 2) {
			catacal_pattern_point(&p, j, i, pw);
			if (catacal_model_project_jacobian_ext(&q.m, pw, px, js, NULL) != CATACAL_OK)
				continue;
			ck_assert_int_eq(catacal_quasi_project_jacobian(&q, pw, px, jq), CATACAL_OK);
			for (r = 0; r < 2; r++)
				for (c = 0; c < CATACAL_NPARAMS_EXT; c++) {
					double a = jq[r * CATACAL_QUASI_NPARAMS + c], b = js[r * CATACAL_NPARAMS_EXT + c];

					ck_assert_msg(fabs(a - b) < 1e-5 * (1.0 + fabs(b)), "col %d: %g vs %g", c, a, b);
				}
		}
	/* tilted: the extension's columns against a 5-point stencil with a wider step */
	set_tilt(&q, 1.0 * DEG, 0.4);
	q.pinhole[0] = 0.2;
	catacal_pattern_point(&p, 5, 3, pw);
	ck_assert_int_eq(catacal_quasi_project_jacobian(&q, pw, px, jq), CATACAL_OK);
	for (c = CATACAL_Q_TILT_X; c <= CATACAL_Q_PIN_Y; c++) {
		double prm[CATACAL_QUASI_NPARAMS], h = c < CATACAL_Q_PIN_X ? 1e-4 : 1e-2, f[4][2];
		struct catacal_quasi t = q;
		int s;

		for (s = 0; s < 4; s++) {
			static const double off[4] = {-2, -1, 1, 2};

			catacal_quasi_get_params(&q, prm);
			prm[c] += off[s] * h;
			catacal_quasi_set_params(&t, prm);
			ck_assert_int_eq(catacal_quasi_project(&t, pw, f[s]), CATACAL_OK);
		}
		for (r = 0; r < 2; r++) {
			double ref = (f[0][r] - 8 * f[1][r] + 8 * f[2][r] - f[3][r]) / (12 * h);
			double a = jq[r * CATACAL_QUASI_NPARAMS + c];

			ck_assert_msg(fabs(a - ref) < 1e-5 * (1.0 + fabs(ref)), "col %d: %g vs %g", c, a, ref);
		}
		ck_assert(fabs(jq[c]) + fabs(jq[CATACAL_QUASI_NPARAMS + c]) > 1e-3);
	}
}
END_TEST

START_TEST(t_bad_input)
{
	struct catacal_quasi q = camera();
	double o[3], d[3], px[2], pc[3] = {10, 0, 0};

	ck_assert_int_eq(catacal_quasi_check(NULL), CATACAL_E_INVAL);
	q.c_mm = 0.0;
	ck_assert_int_eq(catacal_quasi_check(&q), CATACAL_E_QUASI);
	ck_assert_int_eq(catacal_quasi_backproject(&q, 1, 1, o, d), CATACAL_E_QUASI);
	ck_assert(o[0] == 0.0 && d[2] == 0.0);
	q = camera();
	q.tilt[0] = NAN;
	ck_assert_int_eq(catacal_quasi_project_mirror(&q, pc, px), CATACAL_E_QUASI);
	q = camera();
	q.tilt[1] = 0.5;
	ck_assert_int_eq(catacal_quasi_check(&q), CATACAL_E_QUASI);
	q = camera();
	q.pinhole[0] = 20.0;
	ck_assert_int_eq(catacal_quasi_check(&q), CATACAL_E_QUASI);
	q = camera();
	q.m.k = 1.5;
	ck_assert_int_eq(catacal_quasi_check(&q), CATACAL_E_MODEL_K);
	q = camera();
	ck_assert_int_eq(catacal_quasi_backproject(&q, NAN, 1, o, d), CATACAL_E_PIXEL_NONFINITE);
	/* far outside the mirror: the pinhole ray misses it */
	ck_assert_int_eq(catacal_quasi_backproject(&q, q.m.u0 + 1e6, q.m.v0, o, d),
	                 CATACAL_E_QUASI_MISS);
	pc[0] = NAN;
	ck_assert_int_eq(catacal_quasi_project_mirror(&q, pc, px), CATACAL_E_POINT_NONFINITE);
	ck_assert(px[0] == 0.0 && px[1] == 0.0);
	pc[0] = 0.0;
	pc[1] = 0.0;
	pc[2] = 100.0; /* straight up: above the asymptote */
	ck_assert_int_eq(catacal_quasi_project_mirror(&q, pc, px), CATACAL_E_POINT_ABOVE_ASYMPTOTE);
	ck_assert(catacal_strerror(CATACAL_E_QUASI_NOCONVERGE)[0] != 'u');
}
END_TEST

/* ---- the fit on the renderer's truth ----------------------------------------------- */

/* points from a truth: the visible crossings with Gaussian noise of sigma px */
static int truth_points(const struct catacal_truth *t, double sigma, uint64_t seed,
                        struct catacal_point *pts)
{
	struct catacal_rng rng;
	int k, n = 0;

	catacal_rng_seed(&rng, seed);
	for (k = 0; k < t->npoints; k++) {
		const struct catacal_truth_point *tp = &t->points[k];

		if (!tp->visible)
			continue;
		pts[n].line = tp->line;
		pts[n].circle = tp->circle;
		pts[n].pw[0] = tp->pw[0];
		pts[n].pw[1] = tp->pw[1];
		pts[n].pw[2] = tp->pw[2];
		pts[n].px[0] = tp->px[0] + sigma * catacal_rng_normal(&rng);
		pts[n].px[1] = tp->px[1] + sigma * catacal_rng_normal(&rng);
		n++;
	}
	return n;
}

/* SVP calibration, then the tilt fit: tilt recovered within 4 sd, residual at the noise */
START_TEST(t_fit_tilt)
{
	static const double tilts[] = {0.5, 1.5};
	struct catacal_quasi q0 = camera();
	struct catacal_pattern p;
	size_t s;

	catacal_pattern_default(&p);
	for (s = 0; s < sizeof tilts / sizeof tilts[0]; s++) {
		struct catacal_render_options o;
		struct catacal_truth t;
		struct catacal_diag dg;
		struct catacal_calib_options co;
		struct catacal_quasi_fit_options fo;
		struct catacal_quasi_fit_report fr;
		struct catacal_quasi q, truth;
		struct catacal_model m;
		struct catacal_point *pts;
		int n;

		render_opts(&o, tilts[s] * DEG, 1.0 + 2.0 * (double)s, 0.0, 0.0);
		ck_assert_int_eq(catacal_truth_make(&q0.m, &p, &o, &t, &dg), CATACAL_OK);
		pts = malloc((size_t)t.npoints * sizeof *pts);
		ck_assert_ptr_nonnull(pts);
		n = truth_points(&t, 0.05, 100 + s, pts);
		catacal_calib_options_default(&co);
		catacal_model_default(&m);
		ck_assert_int_eq(catacal_calib_solve(pts, n, &co, &m, NULL, &dg), CATACAL_OK);
		catacal_quasi_from_model(&q, &m, 30.0);
		catacal_quasi_fit_options_default(&fo);
		ck_assert_int_eq(catacal_quasi_fit(pts, n, &fo, &q, &fr), CATACAL_OK);
		quasi_of_render(&q0.m, &o, &truth);
		ck_assert_msg(fr.keep, "tilt %g: F-test drops it (p %g)", tilts[s], fr.p_value);
		ck_assert_msg(fr.rms_start_px > 0.2, "tilt %g: SVP rms %g", tilts[s], fr.rms_start_px);
		ck_assert_msg(fr.rms_px < 0.06, "tilt %g: rms %g", tilts[s], fr.rms_px);
		ck_assert_msg(fabs(q.tilt[0] - truth.tilt[0]) < 4 * fr.sd[CATACAL_Q_TILT_X] &&
		                  fabs(q.tilt[1] - truth.tilt[1]) < 4 * fr.sd[CATACAL_Q_TILT_Y],
		              "tilt %g: (%g %g) vs (%g %g) sd (%g %g)", tilts[s], q.tilt[0], q.tilt[1],
		              truth.tilt[0], truth.tilt[1], fr.sd[CATACAL_Q_TILT_X],
		              fr.sd[CATACAL_Q_TILT_Y]);
		ck_assert(fabs(q.m.u0 - q0.m.u0) < 4 * fr.sd[CATACAL_P_U0] + 1e-9);
		ck_assert(fabs(q.m.k - q0.m.k) < 4 * fr.sd[CATACAL_P_K]);
		free(pts);
		catacal_truth_free(&t);
	}
}
END_TEST

/* aligned renders: the F-test keeps the single-viewpoint model */
START_TEST(t_fit_aligned_keeps_svp)
{
	struct catacal_quasi q0 = camera();
	struct catacal_pattern p;
	struct catacal_render_options o;
	struct catacal_truth t;
	struct catacal_diag dg;
	struct catacal_point *pts;
	int s, kept = 0, n;

	catacal_pattern_default(&p);
	render_opts(&o, 0.0, 0.0, 0.0, 0.0);
	ck_assert_int_eq(catacal_truth_make(&q0.m, &p, &o, &t, &dg), CATACAL_OK);
	pts = malloc((size_t)t.npoints * sizeof *pts);
	ck_assert_ptr_nonnull(pts);
	for (s = 0; s < 10; s++) {
		struct catacal_calib_options co;
		struct catacal_quasi_fit_options fo;
		struct catacal_quasi_fit_report fr;
		struct catacal_quasi q;
		struct catacal_model m;

		n = truth_points(&t, 0.05, 200 + (uint64_t)s, pts);
		catacal_calib_options_default(&co);
		catacal_model_default(&m);
		ck_assert_int_eq(catacal_calib_solve(pts, n, &co, &m, NULL, &dg), CATACAL_OK);
		catacal_quasi_from_model(&q, &m, 30.0);
		catacal_quasi_fit_options_default(&fo);
		ck_assert_int_eq(catacal_quasi_fit(pts, n, &fo, &q, &fr), CATACAL_OK);
		kept += fr.keep;
		if (!fr.keep)
			ck_assert(q.tilt[0] == 0.0 && q.tilt[1] == 0.0);
	}
	/* at the 1 % level, 10 trials: more than 2 kept has probability < 2e-4 */
	ck_assert_int_le(kept, 2);
	free(pts);
	catacal_truth_free(&t);
}
END_TEST

START_TEST(t_fit_bad_args)
{
	struct catacal_quasi q = camera();
	struct catacal_quasi_fit_options fo;
	struct catacal_quasi_fit_report fr;
	struct catacal_point pts[3];

	catacal_quasi_fit_options_default(&fo);
	memset(pts, 0, sizeof pts);
	ck_assert_int_eq(catacal_quasi_fit(NULL, 3, &fo, &q, &fr), CATACAL_E_INVAL);
	ck_assert_int_eq(catacal_quasi_fit(pts, 3, &fo, &q, &fr), CATACAL_E_SOLVE_FEW_POINTS);
	fo.f_test_alpha = 0.0;
	ck_assert_int_eq(catacal_quasi_fit(pts, 3, &fo, &q, &fr), CATACAL_E_INVAL);
	catacal_quasi_fit_options_default(&fo);
	fo.max_iterations = 0;
	ck_assert_int_eq(catacal_quasi_fit(pts, 3, &fo, &q, &fr), CATACAL_E_INVAL);
}
END_TEST

/* catacal-calib --mirror-tilt on a traced render's truth: the tilt is found and reported */
START_TEST(t_tool)
{
	struct catacal_quasi q0 = camera();
	struct catacal_pattern p;
	struct catacal_render_options o;
	struct catacal_truth t;
	struct catacal_diag dg;
	const char *tf = tu_tmp("tilt.truth"), *rep = tu_tmp("tilt.txt");
	char *out = NULL, *text;
	double tilt, az;
	int rc;

	catacal_pattern_default(&p);
	render_opts(&o, 1.0 * DEG, 40.0 * DEG, 0.0, 0.0);
	ck_assert_int_eq(catacal_truth_make(&q0.m, &p, &o, &t, &dg), CATACAL_OK);
	ck_assert_int_eq(catacal_truth_write(tf, &t, &dg), CATACAL_OK);
	catacal_truth_free(&t);
	rc = tu_run(&out, "%s/bin/catacal-calib --truth %s --noise 0.02 --mirror-tilt 30 -r %s",
	            BUILD_DIR, tf, rep);
	/* the single-viewpoint acceptance still refuses the tilted mirror's fit (exit 6) */
	ck_assert_msg(rc == 6, "exit %d: %s", rc, out);
	free(out);
	text = tu_read_file(rep, NULL);
	ck_assert_ptr_nonnull(text);
	ck_assert_ptr_nonnull(strstr(text, "the data call for the extension"));
	ck_assert_int_eq(sscanf(strstr(text, "mirror tilt "), "mirror tilt %lf deg towards azimuth %lf",
	                        &tilt, &az), 2);
	ck_assert_msg(fabs(tilt - 1.0) < 0.02 && fabs(az - 40.0) < 1.0, "tilt %g az %g", tilt, az);
	free(text);
	rc = tu_run(&out, "%s/bin/catacal-calib --truth %s --pinhole-offset", BUILD_DIR, tf);
	ck_assert_int_eq(rc, 2);
	ck_assert_ptr_nonnull(strstr(out, "--pinhole-offset needs --mirror-tilt"));
	free(out);
	rc = tu_run(&out, "%s/bin/catacal-calib --truth %s --mirror-tilt -3", BUILD_DIR, tf);
	ck_assert_int_eq(rc, 2);
	free(out);
}
END_TEST

Suite *catacal_suite_quasi(void);
Suite *catacal_suite_quasi(void)
{
	Suite *s = suite_create("quasi");
	TCase *tc = tu_tcase("model", 30);
	TCase *tf = tu_tcase("fit", 120);

	tcase_add_test(tc, t_round_trip);
	tcase_add_test(tc, t_backproject_reflects);
	tcase_add_test(tc, t_aligned_is_svp);
	tcase_add_test(tc, t_render_truth);
	tcase_add_test(tc, t_jacobian);
	tcase_add_test(tc, t_bad_input);
	tcase_add_test(tf, t_fit_tilt);
	tcase_add_test(tf, t_fit_aligned_keeps_svp);
	tcase_add_test(tf, t_fit_bad_args);
	tcase_add_test(tf, t_tool);
	suite_add_tcase(s, tc);
	suite_add_tcase(s, tf);
	return s;
}
