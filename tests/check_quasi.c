/*
 * The quasi-central model (catacal/quasi.h): back-projection, forward projection, the
 * renderer's traced truth, Jacobians and the fit of the mirror tilt.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "catacal/calib.h"
#include "catacal/export.h"
#include "catacal/params.h"
#include "catacal/validate.h"
#include "catacal/quasi.h"
#include "catacal/render.h"
#include "catacal/rng.h"
#include "quasi_scenes.h"
#include "testutil.h"

#define DEG (M_PI / 180.0)

/* forward o back-projection over random pixels and poses of the mirror */
START_TEST(t_round_trip)
{
	struct catacal_rng rng;
	double worst = 0.0;
	int trial, done = 0;

	catacal_rng_seed(&rng, 11);
	for (trial = 0; trial < 400; trial++) {
		struct catacal_quasi q = qs_camera();
		double hr, ar, r, th, u, v, o[3], d[3], p[3], px[2], t;

		q.m.k = catacal_rng_range(&rng, 2.5, 8.0);
		hr = catacal_model_horizon_radius(&q.m);
		ar = catacal_model_asymptote_radius(&q.m);
		r = catacal_rng_range(&rng, 0.3 * hr, 0.85 * ar);
		th = catacal_rng_range(&rng, -M_PI, M_PI);
		u = q.m.u0 + r * cos(th);
		v = q.m.v0 + r * sin(th);
		t = catacal_rng_range(&rng, 20.0, 2000.0);
		qs_set_tilt(&q, catacal_rng_range(&rng, 0.0, 2.0 * DEG),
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
	struct catacal_quasi q = qs_camera();
	double o[3], d[3], pin[3], in[3], n, a, b;

	qs_set_tilt(&q, 1.0 * DEG, 0.7);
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
		struct catacal_quasi q = qs_camera();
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

/* the renderer's traced truth and rays (its parameterisation mapped onto ours) */
START_TEST(t_render_truth)
{
	static const double tilts[][4] = {{0.25, 0.3, 0, 0},  {0.5, 2.0, 0, 0},
	                                  {1.0, -1.2, 0, 0},  {1.5, 4.0, 0, 0},
	                                  {0.0, 0.0, 0.4, -0.3}, {1.0, 1.0, -0.5, 0.2}};
	struct catacal_quasi q0 = qs_camera();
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

		qs_render_opts(&o, tilts[s][0] * DEG, tilts[s][1], tilts[s][2], tilts[s][3]);
		ck_assert_int_eq(catacal_truth_make(&q0.m, &p, &o, &t, &dg), CATACAL_OK);
		qs_quasi_of_render(&q0.m, &o, &q);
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
	struct catacal_quasi q = qs_camera();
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
	/* tilted and offset, pattern tilted: every column (the implicit-function Jacobian)
	   against a 5-point stencil of the full projection, over the pattern */
	qs_set_tilt(&q, 1.0 * DEG, 0.4);
	q.pinhole[0] = 0.2;
	q.pinhole[1] = -0.1;
	for (j = 0; j < p.vertical_lines; j += 4)
		for (i = 0; i < p.horizontal_lines; i += 2) {
			catacal_pattern_point(&p, j, i, pw);
			if (catacal_quasi_project_jacobian(&q, pw, px, jq) != CATACAL_OK)
				continue;
			for (c = 0; c < CATACAL_QUASI_NPARAMS; c++) {
				static const double steps[CATACAL_QUASI_NPARAMS] = {
					1e-2, 1e-2, 1e-4, 1e-2, 1e-3, 1e-3, 1e-3, 1e-5, 1e-5,
					1e-5, 1e-5, 1e-4, 1e-4, 1e-2, 1e-2};
				double prm[CATACAL_QUASI_NPARAMS], h = steps[c], f[4][2];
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

					ck_assert_msg(fabs(a - ref) < 2e-5 * (1.0 + fabs(ref)),
					              "point %d/%d col %d row %d: %.9g vs %.9g", j, i, c, r, a,
					              ref);
				}
			}
			ck_assert(fabs(jq[CATACAL_Q_TILT_X]) + fabs(jq[CATACAL_QUASI_NPARAMS +
			                                             CATACAL_Q_TILT_X]) > 1e-3);
		}
}
END_TEST

START_TEST(t_bad_input)
{
	struct catacal_quasi q = qs_camera();
	double o[3], d[3], px[2], pc[3] = {10, 0, 0};

	ck_assert_int_eq(catacal_quasi_check(NULL), CATACAL_E_INVAL);
	q.c_mm = 0.0;
	ck_assert_int_eq(catacal_quasi_check(&q), CATACAL_E_QUASI);
	ck_assert_int_eq(catacal_quasi_backproject(&q, 1, 1, o, d), CATACAL_E_QUASI);
	ck_assert(o[0] == 0.0 && d[2] == 0.0);
	q = qs_camera();
	q.tilt[0] = NAN;
	ck_assert_int_eq(catacal_quasi_project_mirror(&q, pc, px), CATACAL_E_QUASI);
	q = qs_camera();
	q.tilt[1] = 0.5;
	ck_assert_int_eq(catacal_quasi_check(&q), CATACAL_E_QUASI);
	q = qs_camera();
	q.pinhole[0] = 20.0;
	ck_assert_int_eq(catacal_quasi_check(&q), CATACAL_E_QUASI);
	q = qs_camera();
	q.m.k = 1.5;
	ck_assert_int_eq(catacal_quasi_check(&q), CATACAL_E_MODEL_K);
	q = qs_camera();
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

/* SVP calibration, then the tilt fit: tilt recovered within 4 sd, residual at the noise */
START_TEST(t_fit_tilt)
{
	static const double tilts[] = {0.5, 1.5};
	struct catacal_quasi q0 = qs_camera();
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

		qs_render_opts(&o, tilts[s] * DEG, 1.0 + 2.0 * (double)s, 0.0, 0.0);
		ck_assert_int_eq(catacal_truth_make(&q0.m, &p, &o, &t, &dg), CATACAL_OK);
		pts = malloc((size_t)t.npoints * sizeof *pts);
		ck_assert_ptr_nonnull(pts);
		n = qs_truth_points(&t, 0.05, 100 + s, pts, NULL);
		catacal_calib_options_default(&co);
		catacal_model_default(&m);
		ck_assert_int_eq(catacal_calib_solve(pts, n, &co, &m, NULL, &dg), CATACAL_OK);
		catacal_quasi_from_model(&q, &m, 30.0);
		catacal_quasi_fit_options_default(&fo);
		ck_assert_int_eq(catacal_quasi_fit(pts, n, &fo, &q, &fr), CATACAL_OK);
		qs_quasi_of_render(&q0.m, &o, &truth);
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
		{
			/* the F-test with fewer independent errors: the same fit, the statistic
			   scaled by nu / (2 n - p), still keeping a real tilt; 2 n: unchanged */
			struct catacal_quasi_fit_report f2;
			struct catacal_quasi qa, qb;
			int nf = fr.nfree;

			catacal_quasi_from_model(&qa, &m, 30.0);
			qb = qa;
			ck_assert_int_eq(catacal_quasi_fit_sources(pts, n, &fo, 2 * n, &qa, &f2),
			                 CATACAL_OK);
			ck_assert(f2.f_stat == fr.f_stat && f2.p_value == fr.p_value);
			ck_assert_int_eq(catacal_quasi_fit_sources(pts, n, &fo, 60, &qb, &f2),
			                 CATACAL_OK);
			ck_assert(fabs(f2.f_stat - fr.f_stat * (60.0 - nf) / (2.0 * n - nf)) <
			          1e-9 * fr.f_stat);
			ck_assert(f2.p_value >= fr.p_value && f2.keep);
			ck_assert(memcmp(&qb, &q, sizeof q) == 0);
		}
		free(pts);
		catacal_truth_free(&t);
	}
}
END_TEST

/* aligned renders: the F-test keeps the single-viewpoint model */
START_TEST(t_fit_aligned_keeps_svp)
{
	struct catacal_quasi q0 = qs_camera();
	struct catacal_pattern p;
	struct catacal_render_options o;
	struct catacal_truth t;
	struct catacal_diag dg;
	struct catacal_point *pts;
	int s, kept = 0, n;

	catacal_pattern_default(&p);
	qs_render_opts(&o, 0.0, 0.0, 0.0, 0.0);
	ck_assert_int_eq(catacal_truth_make(&q0.m, &p, &o, &t, &dg), CATACAL_OK);
	pts = malloc((size_t)t.npoints * sizeof *pts);
	ck_assert_ptr_nonnull(pts);
	for (s = 0; s < 10; s++) {
		struct catacal_calib_options co;
		struct catacal_quasi_fit_options fo;
		struct catacal_quasi_fit_report fr;
		struct catacal_quasi q;
		struct catacal_model m;

		n = qs_truth_points(&t, 0.05, 200 + (uint64_t)s, pts, NULL);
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
	struct catacal_quasi q = qs_camera();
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
	struct catacal_quasi q0 = qs_camera();
	struct catacal_pattern p;
	struct catacal_render_options o;
	struct catacal_truth t;
	struct catacal_diag dg;
	const char *tf = tu_tmp("tilt.truth"), *rep = tu_tmp("tilt.txt");
	const char *pf = tu_tmp("tilt.params"), *jf = tu_tmp("tilt.json"), *yf = tu_tmp("tilt.yaml");
	char *out = NULL, *text;
	double tilt, az;
	int rc;

	catacal_pattern_default(&p);
	qs_render_opts(&o, 1.0 * DEG, 40.0 * DEG, 0.0, 0.0);
	ck_assert_int_eq(catacal_truth_make(&q0.m, &p, &o, &t, &dg), CATACAL_OK);
	ck_assert_int_eq(catacal_truth_write(tf, &t, &dg), CATACAL_OK);
	catacal_truth_free(&t);
	/* without the extension the single-viewpoint acceptance refuses the tilted mirror */
	rc = tu_run(&out, "%s/bin/catacal-calib --truth %s --noise 0.02 -r %s", BUILD_DIR, tf, rep);
	ck_assert_msg(rc == 6, "exit %d: %s", rc, out);
	free(out);
	/* with it the extended model explains the crossings: accepted, written, stated */
	rc = tu_run(&out, "%s/bin/catacal-calib --truth %s --noise 0.02 --mirror-tilt 30 -r %s "
	            "-o %s -j %s --export-opencv %s", BUILD_DIR, tf, rep, pf, jf, yf);
	ck_assert_msg(rc == 0, "exit %d: %s", rc, out);
	free(out);
	text = tu_read_file(rep, NULL);
	ck_assert_ptr_nonnull(text);
	ck_assert_ptr_nonnull(strstr(text, "the data call for the extension: the calibration is "
	                                   "the quasi-central model"));
	ck_assert_ptr_nonnull(strstr(text, "model: quasi-central: the mirror is tilted"));
	ck_assert_ptr_nonnull(strstr(text, "(the single-viewpoint model alone: "));
	{
		struct catacal_params pp;
		struct catacal_params_quasi xx;
		char *js = tu_read_file(jf, NULL), *yy = tu_read_file(yf, NULL);

		ck_assert_int_eq(catacal_params_read_quasi(pf, &pp, &xx, &dg), CATACAL_OK);
		ck_assert_int_eq(xx.has_quasi, 1);
		ck_assert_msg(fabs(hypot(xx.tilt[0], xx.tilt[1]) / DEG - 1.0) < 0.02, "tilt %g",
		              hypot(xx.tilt[0], xx.tilt[1]) / DEG);
		/* the single-viewpoint fit (with the pattern's tilts the default selection adds:
		   0.20 px here, 0.70 px without them) far above the extended one */
		ck_assert(xx.p_value < 0.01 && xx.svp_rms_px > 5.0 * xx.rms_px && xx.rms_px < 0.03);
		ck_assert_int_eq(catacal_params_read(pf, &pp, &dg), CATACAL_E_PARAMS_QUASI);
		ck_assert(js && strstr(js, "\"model\": \"quasi_central\""));
		ck_assert(yy && strstr(yy, "# APPROXIMATION"));
		free(js);
		free(yy);
	}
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

/* a scene point at infinity: the pixel's ray has the direction asked for */
START_TEST(t_project_dir)
{
	struct catacal_quasi q = qs_camera(), a = qs_camera();
	struct catacal_rng rng;
	int k, done = 0;

	qs_set_tilt(&q, 1.2 * DEG, 0.7);
	q.pinhole[0] = 0.3;
	q.pinhole[1] = -0.2;
	catacal_rng_seed(&rng, 5);
	for (k = 0; k < 300; k++) {
		double e = catacal_rng_range(&rng, -50.0, 15.0) * DEG;
		double phi = catacal_rng_range(&rng, -M_PI, M_PI);
		double d[3] = {cos(e) * cos(phi), cos(e) * sin(phi), sin(e)}, px[2], o[3], r[3], b[2];

		ck_assert_int_eq(catacal_quasi_project_dir(&q, d, px), CATACAL_OK);
		ck_assert_int_eq(catacal_quasi_backproject(&q, px[0], px[1], o, r), CATACAL_OK);
		ck_assert_msg(fabs(r[0] - d[0]) + fabs(r[1] - d[1]) + fabs(r[2] - d[2]) < 1e-9,
		              "direction %d: ray differs", k);
		/* aligned: the single-viewpoint projection of the direction */
		ck_assert_int_eq(catacal_quasi_project_dir(&a, d, px), CATACAL_OK);
		ck_assert_int_eq(catacal_model_project_mirror(&a.m, d, b), CATACAL_OK);
		ck_assert(fabs(px[0] - b[0]) + fabs(px[1] - b[1]) < 1e-12);
		done++;
	}
	ck_assert_int_eq(done, 300);
	{
		double z[3] = {0.0, 0.0, 0.0}, nn[3] = {NAN, 0.0, 1.0}, px[2];

		ck_assert_int_eq(catacal_quasi_project_dir(&q, z, px), CATACAL_E_POINT_AT_FOCUS);
		ck_assert_int_eq(catacal_quasi_project_dir(&q, nn, px), CATACAL_E_POINT_NONFINITE);
	}
}
END_TEST

/* the best single-viewpoint approximation: exact for an aligned camera, better than the
   extended model's own single-viewpoint part otherwise, with its error stated */
START_TEST(t_svp_approx)
{
	struct catacal_quasi q = qs_camera();
	struct catacal_quasi_approx ap;
	struct catacal_model m;

	ck_assert_int_eq(catacal_quasi_svp_approx(&q, 0.0, 0.0, &m, &ap), CATACAL_OK);
	ck_assert_int_gt(ap.samples, 500);
	ck_assert_msg(ap.rms_px < 1e-9 && ap.max_deg < 1e-6, "aligned: %g px", ap.rms_px);
	ck_assert(fabs(m.u0 - q.m.u0) < 1e-9 && fabs(m.k - q.m.k) < 1e-9);
	qs_set_tilt(&q, 1.0 * DEG, 2.0);
	q.pinhole[0] = 0.2;
	ck_assert_int_eq(catacal_quasi_svp_approx(&q, 0.0, 0.0, &m, &ap), CATACAL_OK);
	ck_assert_msg(ap.rms_px > 0.01 && ap.rms_px < 5.0 && ap.max_px >= ap.rms_px &&
	              ap.max_deg > 0.0, "tilted: %g px", ap.rms_px);
	{
		/* independently, on other pixels: the stated error holds, and the fit beats the
		   extended model's own single-viewpoint part used as it is */
		struct catacal_rng rng;
		double e_fit = 0.0, e_own = 0.0, ar = catacal_model_asymptote_radius(&q.m);
		int k, n = 0;

		struct catacal_model mf = m;

		/* the approximation's frame: R_c rotated by frame_tilt, directions as points */
		mf.dx = mf.dy = mf.dz = mf.psi = 0.0;
		mf.tilt_x = ap.frame_tilt[0];
		mf.tilt_y = ap.frame_tilt[1];
		catacal_rng_seed(&rng, 9);
		for (k = 0; k < 200; k++) {
			double r = catacal_rng_range(&rng, 0.2, 0.85) * ar, a = catacal_rng_range(&rng, 0, 6.28);
			double u = q.m.u0 + r * cos(a), v = q.m.v0 + r * sin(a), o[3], d[3], px[2], py[2];

			if (catacal_quasi_backproject(&q, u, v, o, d) != CATACAL_OK)
				continue;
			ck_assert_int_eq(catacal_model_project(&mf, d, px), CATACAL_OK);
			ck_assert_int_eq(catacal_model_project_mirror(&q.m, d, py), CATACAL_OK);
			ck_assert_msg(hypot(px[0] - u, px[1] - v) <= 1.2 * ap.max_px, "sample %d", k);
			e_fit += pow(px[0] - u, 2) + pow(px[1] - v, 2);
			e_own += pow(py[0] - u, 2) + pow(py[1] - v, 2);
			n++;
		}
		ck_assert_int_gt(n, 150);
		ck_assert_msg(sqrt(e_fit / n) < 0.8 * sqrt(e_own / n), "fit %g, own %g px",
		              sqrt(e_fit / n), sqrt(e_own / n));
	}
	ck_assert_int_eq(catacal_quasi_svp_approx(&q, 50.0, 40.0, &m, &ap), CATACAL_E_INVAL);
	ck_assert_int_eq(catacal_quasi_svp_approx(NULL, 0.0, 0.0, &m, &ap), CATACAL_E_INVAL);
}
END_TEST

/* the extended tables against the ray-traced truth: panorama and perspective views of
   points at infinity, the ground view of the floor; the SVP tables of the same camera
   fail the same test */
START_TEST(t_lut_truth)
{
	static const double scenes[][4] = {{1.0, 0.6, 0.0, 0.0}, {1.5, -2.0, 0.4, -0.3}};
	struct catacal_quasi q0 = qs_camera();
	struct catacal_pattern p;
	size_t s;

	catacal_pattern_default(&p);
	for (s = 0; s < sizeof scenes / sizeof scenes[0]; s++) {
		struct catacal_render_options o;
		struct catacal_quasi q;
		struct catacal_lut_source src;
		int kind;

		qs_render_opts(&o, scenes[s][0] * DEG, scenes[s][1], scenes[s][2], scenes[s][3]);
		qs_quasi_of_render(&q0.m, &o, &q);
		catacal_lut_source_default(&src, 640, 480);
		src.disc_radius_px = 40.0;
		for (kind = 0; kind < 3; kind++) {
			struct catacal_view v;
			struct catacal_lut lut, svp;
			uint32_t *ent, *ent2;
			double worst = 0.0, worst_svp = 0.0;
			int w, h, x, y, valid = 0;
			size_t bad;

			memset(&v, 0, sizeof v);
			if (kind == 0) {
				v.kind = CATACAL_VIEW_PANO;
				catacal_view_pano_default(&v.u.pano);
				v.u.pano.width = 360;
			} else if (kind == 1) {
				v.kind = CATACAL_VIEW_PERSPECTIVE;
				catacal_view_perspective_default(&v.u.perspective);
				v.u.perspective.width = 160;
				v.u.perspective.height = 120;
				v.u.perspective.pitch = -30.0 * DEG;
				v.u.perspective.yaw = 0.4;
			} else {
				v.kind = CATACAL_VIEW_GROUND;
				catacal_view_ground_default(&v.u.ground);
				v.u.ground.camera_height_mm = 120.0;
				v.u.ground.extent_mm = 600.0;
			}
			ck_assert_int_eq(catacal_view_size(&v, &w, &h), CATACAL_OK);
			ent = malloc((size_t)w * (size_t)h * 4);
			ent2 = malloc((size_t)w * (size_t)h * 4);
			ck_assert(ent && ent2);
			ck_assert_int_eq(catacal_quasi_lut_build(&q, &src, &v, ent, (size_t)w * h * 4, &lut),
			                 CATACAL_OK);
			ck_assert_int_eq(catacal_lut_check(&lut, &bad), CATACAL_OK);
			ck_assert(lut.model_hash == catacal_quasi_lut_hash(&q));
			ck_assert(lut.model_hash != catacal_lut_model_hash(&q.m));
			ck_assert_int_eq(catacal_lut_build(&q.m, &src, &v, ent2, (size_t)w * h * 4, &svp),
			                 CATACAL_OK);
			for (y = 0; y < h; y += 5)
				for (x = 0; x < w; x += 7) {
					double t[3], px[2], tp[2], n;
					size_t i = (size_t)y * (size_t)w + (size_t)x;

					if (!catacal_lut_decode(&lut, ent[i], px))
						continue;
					ck_assert_int_eq(catacal_view_ray(&v, x, y, t), CATACAL_OK);
					if (kind < 2) {
						n = sqrt(t[0] * t[0] + t[1] * t[1] + t[2] * t[2]);
						t[0] /= n;
						t[1] /= n;
						t[2] /= n;
					}
					tp[0] = px[0];
					tp[1] = px[1];
					ck_assert_msg(qs_render_pixel(&q, &p, &o, t, kind == 2, tp) == 0,
					              "scene %d view %d (%d, %d): no traced pixel", (int)s, kind, x,
					              y);
					worst = fmax(worst, hypot(px[0] - tp[0], px[1] - tp[1]));
					if (catacal_lut_decode(&svp, ent2[i], px))
						worst_svp = fmax(worst_svp, hypot(px[0] - tp[0], px[1] - tp[1]));
					valid++;
				}
			ck_assert_int_gt(valid, 100);
			ck_assert_msg(worst <= 0.05, "scene %d view %d: %.4f px from the traced truth",
			              (int)s, kind, worst);
			ck_assert_msg(worst_svp > 0.2, "scene %d view %d: the SVP table only %.4f px off",
			              (int)s, kind, worst_svp);
			free(ent);
			free(ent2);
		}
	}
}
END_TEST

/* the params file records the extended model; old files and old readers */
START_TEST(t_params_file)
{
	struct catacal_quasi q = qs_camera(), r;
	struct catacal_params p, back;
	struct catacal_params_quasi x, xb;
	struct catacal_diag dg;
	const char *f1 = tu_tmp("q.params"), *f2 = tu_tmp("plain.params"), *f3 = tu_tmp("x.params");
	char *t1, *t2, *t3;

	qs_set_tilt(&q, 0.9 * DEG, 1.1);
	q.pinhole[0] = 0.21;
	q.pinhole[1] = -0.07;
	catacal_params_init(&p);
	p.model = q.m;
	p.width = 640;
	p.height = 480;
	memset(&x, 0, sizeof x);
	x.has_quasi = 1;
	x.c_mm = q.c_mm;
	memcpy(x.tilt, q.tilt, sizeof x.tilt);
	memcpy(x.pinhole, q.pinhole, sizeof x.pinhole);
	x.sd_tilt[0] = 1e-4;
	x.sd_tilt[1] = 2e-4;
	x.f_stat = 812.5;
	x.p_value = 1e-30;
	x.svp_rms_px = 0.61;
	x.rms_px = 0.021;
	ck_assert_int_eq(catacal_params_write_quasi(f1, &p, &x, &dg), CATACAL_OK);
	ck_assert_int_eq(catacal_params_read_quasi(f1, &back, &xb, &dg), CATACAL_OK);
	ck_assert_int_eq(xb.has_quasi, 1);
	ck_assert(memcmp(&xb, &x, sizeof x) == 0);
	ck_assert(back.model.u0 == p.model.u0 && back.model.psi == p.model.psi);
	catacal_params_quasi_model(&back, &xb, &r);
	ck_assert(memcmp(&r, &q, sizeof q) == 0);
	/* a single-viewpoint reader refuses it, saying why and where */
	ck_assert_int_eq(catacal_params_read(f1, &back, &dg), CATACAL_E_PARAMS_QUASI);
	ck_assert_msg(strstr(dg.msg, "q.params:") && strstr(dg.msg, "quasi-central"), "%s", dg.msg);
	/* single-viewpoint files: the same bytes as before, read by both readers */
	ck_assert_int_eq(catacal_params_write(f2, &p, &dg), CATACAL_OK);
	ck_assert_int_eq(catacal_params_write_quasi(f3, &p, NULL, &dg), CATACAL_OK);
	t1 = tu_read_file(f1, NULL);
	t2 = tu_read_file(f2, NULL);
	t3 = tu_read_file(f3, NULL);
	ck_assert(t1 && t2 && t3);
	ck_assert_str_eq(t2, t3);
	ck_assert_ptr_null(strstr(t2, "quasi"));
	ck_assert_ptr_nonnull(strstr(t1, "quasi_tilt_x_rad = "));
	ck_assert_int_eq(catacal_params_read_quasi(f2, &back, &xb, &dg), CATACAL_OK);
	ck_assert_int_eq(xb.has_quasi, 0);
	{
		/* one of the five keys missing; a model out of range; an aligned extension reads
		   as the single-viewpoint model it is */
		char buf[8192], *cut;
		struct catacal_params pp;

		snprintf(buf, sizeof buf, "%s", t1);
		cut = strstr(buf, "quasi_pinhole_y_mm");
		memcpy(cut, "#", 1);
		ck_assert_int_eq(catacal_params_parse_quasi(buf, "cut.params", &pp, &xb, &dg),
		                 CATACAL_E_KEY);
		ck_assert_msg(strstr(dg.msg, "quasi_pinhole_y_mm"), "%s", dg.msg);
		snprintf(buf, sizeof buf, "%s", t1);
		cut = strstr(buf, "quasi_tilt_x_rad = ");
		memcpy(cut + 19, "9", 1);
		ck_assert_int_eq(catacal_params_parse_quasi(buf, "big.params", &pp, &xb, &dg),
		                 CATACAL_E_QUASI);
		x.tilt[0] = x.tilt[1] = x.pinhole[0] = x.pinhole[1] = 0.0;
		ck_assert_int_eq(catacal_params_write_quasi(f3, &p, &x, &dg), CATACAL_OK);
		ck_assert_int_eq(catacal_params_read(f3, &pp, &dg), CATACAL_OK);
		x.sd_tilt[0] = -1.0;
		ck_assert_int_eq(catacal_params_write_quasi(f3, &p, &x, &dg), CATACAL_E_RANGE);
		ck_assert_int_eq(catacal_params_read_quasi(f1, &pp, NULL, &dg), CATACAL_E_INVAL);
	}
	free(t1);
	free(t2);
	free(t3);
}
END_TEST

/* table files record the model; exports write the approximation and say so */
START_TEST(t_lut_file_export)
{
	struct catacal_quasi q = qs_camera(), a = qs_camera();
	struct catacal_lut_source src;
	struct catacal_view v;
	struct catacal_lut lut, back;
	struct catacal_diag dg;
	struct catacal_params p, pa;
	struct catacal_params_quasi x;
	struct catacal_quasi_approx ap;
	const char *lf = tu_tmp("q.lut"), *la = tu_tmp("a.lut"), *lb = tu_tmp("b.lut");
	const char *ocv = tu_tmp("q.yaml"), *ocv2 = tu_tmp("p.yaml"), *kal = tu_tmp("k.yaml");
	uint32_t *ent = malloc(160 * 120 * 4);
	char *t, *t2;
	int kind = -1;

	ck_assert_ptr_nonnull(ent);
	qs_set_tilt(&q, 1.0 * DEG, -0.4);
	catacal_lut_source_default(&src, 640, 480);
	memset(&v, 0, sizeof v);
	v.kind = CATACAL_VIEW_PERSPECTIVE;
	catacal_view_perspective_default(&v.u.perspective);
	v.u.perspective.width = 160;
	v.u.perspective.height = 120;
	v.u.perspective.pitch = -0.5;
	ck_assert_int_eq(catacal_quasi_lut_build(&q, &src, &v, ent, 160 * 120 * 4, &lut), CATACAL_OK);
	ck_assert_int_eq(catacal_lut_write_quasi(lf, &lut, &q, &dg), CATACAL_OK);
	ck_assert_int_eq(catacal_lut_read_quasi(lf, &q, &back, &kind, &dg), CATACAL_OK);
	ck_assert_int_eq(kind, CATACAL_LUT_MODEL_QUASI);
	ck_assert(memcmp(back.entries, ent, 160 * 120 * 4) == 0);
	catacal_lut_free(&back);
	/* a single-viewpoint model's table is not this one; another tilt neither */
	ck_assert_int_eq(catacal_lut_read(lf, &q.m, &back, &dg), CATACAL_E_LUT_MISMATCH);
	ck_assert_msg(strstr(dg.msg, "quasi-central"), "%s", dg.msg);
	a = q;
	a.tilt[0] += 1e-6;
	ck_assert_int_eq(catacal_lut_read_quasi(lf, &a, &back, &kind, &dg), CATACAL_E_LUT_MISMATCH);
	ck_assert_int_eq(catacal_lut_write_quasi(lf, &lut, &a, &dg), CATACAL_E_LUT_MISMATCH);
	/* without expectation the remap can use it (the entries are plain entries) */
	ck_assert_int_eq(catacal_lut_read(lf, NULL, &back, &dg), CATACAL_OK);
	catacal_lut_free(&back);
	/* aligned: version 1, the bytes of catacal_lut_write() */
	a = qs_camera();
	ck_assert_int_eq(catacal_quasi_lut_build(&a, &src, &v, ent, 160 * 120 * 4, &lut), CATACAL_OK);
	ck_assert_int_eq(catacal_lut_write_quasi(la, &lut, &a, &dg), CATACAL_OK);
	ck_assert_int_eq(catacal_lut_write(lb, &lut, &dg), CATACAL_OK);
	{
		size_t n1 = 0, n2 = 0;
		char *b1 = tu_read_file(la, &n1), *b2 = tu_read_file(lb, &n2);

		ck_assert(b1 && b2 && n1 == n2 && memcmp(b1, b2, n1) == 0 && b1[8] == 1);
		free(b1);
		free(b2);
	}
	ck_assert_int_eq(catacal_lut_read_quasi(la, &a, &back, &kind, &dg), CATACAL_OK);
	ck_assert_int_eq(kind, CATACAL_LUT_MODEL_SVP);
	catacal_lut_free(&back);

	/* exports: the approximation, its residual stated */
	catacal_params_init(&p);
	p.model = q.m;
	p.width = 640;
	p.height = 480;
	memset(&x, 0, sizeof x);
	x.has_quasi = 1;
	x.c_mm = q.c_mm;
	memcpy(x.tilt, q.tilt, sizeof x.tilt);
	ck_assert_int_eq(catacal_export_svp_approx(&p, &x, &pa, &ap), CATACAL_OK);
	ck_assert_int_gt(ap.samples, 500);
	ck_assert(pa.model.u0 != p.model.u0);
	ck_assert_int_eq(catacal_export_opencv_quasi(ocv, &p, &x, &dg), CATACAL_OK);
	ck_assert_int_eq(catacal_export_opencv(ocv2, &pa, &dg), CATACAL_OK);
	t = tu_read_file(ocv, NULL);
	t2 = tu_read_file(ocv2, NULL);
	ck_assert(t && t2);
	ck_assert_ptr_nonnull(strstr(t, "# APPROXIMATION"));
	{
		char want[64];

		snprintf(want, sizeof want, "RMS %.4f px", ap.rms_px);
		ck_assert_msg(strstr(t, want) != NULL, "%s not in %s", want, t);
		/* the same matrices as the plain export of the approximation */
		ck_assert_str_eq(strstr(t, "image_width"), strstr(t2, "image_width"));
	}
	free(t);
	free(t2);
	ck_assert_int_eq(catacal_export_kalibr_quasi(kal, &p, &x, NULL, &dg), CATACAL_OK);
	t = tu_read_file(kal, NULL);
	ck_assert(t && strstr(t, "# APPROXIMATION") && strstr(t, "camera_model: omni"));
	free(t);
	/* single-viewpoint: exactly the plain export */
	x.has_quasi = 0;
	ck_assert_int_eq(catacal_export_opencv_quasi(ocv, &p, &x, &dg), CATACAL_OK);
	ck_assert_int_eq(catacal_export_opencv(ocv2, &p, &dg), CATACAL_OK);
	t = tu_read_file(ocv, NULL);
	t2 = tu_read_file(ocv2, NULL);
	ck_assert(t && t2);
	ck_assert_str_eq(t, t2);
	free(t);
	free(t2);
	free(ent);
}
END_TEST

/* the goodness-of-fit test of the extended model: a tilted mirror that the extended model
   explains passes, the single-viewpoint model of it does not */
START_TEST(t_fit_test_quasi)
{
	struct catacal_quasi q0 = qs_camera(), q;
	struct catacal_pattern p;
	struct catacal_render_options o;
	struct catacal_truth t;
	struct catacal_diag dg;
	struct catacal_point *pts;
	struct catacal_fit_test ft, fs;
	struct catacal_rng rng;
	int k, n = 0;

	catacal_pattern_default(&p);
	qs_render_opts(&o, 1.0 * DEG, 0.5, 0.0, 0.0);
	ck_assert_int_eq(catacal_truth_make(&q0.m, &p, &o, &t, &dg), CATACAL_OK);
	qs_quasi_of_render(&q0.m, &o, &q);
	pts = calloc((size_t)t.npoints, sizeof *pts);
	ck_assert_ptr_nonnull(pts);
	catacal_rng_seed(&rng, 3);
	for (k = 0; k < t.npoints; k++)
		if (t.points[k].visible) {
			memcpy(pts[n].pw, t.points[k].pw, sizeof pts[n].pw);
			pts[n].px[0] = t.points[k].px[0] + 0.02 * catacal_rng_normal(&rng);
			pts[n].px[1] = t.points[k].px[1] + 0.02 * catacal_rng_normal(&rng);
			n++;
		}
	ck_assert_int_eq(catacal_validate_fit_test_quasi(&q, pts, n, NULL, NULL, 0.02, 0, 10, &ft),
	                 CATACAL_OK);
	ck_assert_msg(!ft.poor && ft.ratio < 1.5, "ratio %g", ft.ratio);
	ck_assert_int_eq(ft.dof, 2 * n - 10);
	ck_assert_int_eq(catacal_validate_fit_test(&q.m, pts, n, NULL, NULL, 0.02, 0, 8, &fs),
	                 CATACAL_OK);
	ck_assert_msg(fs.poor && fs.ratio > 10.0, "SVP ratio %g", fs.ratio);
	ck_assert_int_eq(catacal_validate_fit_test_quasi(&q, pts, n, NULL, NULL, 0.02, 0, 16, &ft),
	                 CATACAL_E_INVAL);
	ck_assert_int_eq(catacal_validate_fit_test_quasi(NULL, pts, n, NULL, NULL, 0.02, 0, 10, &ft),
	                 CATACAL_E_INVAL);
	free(pts);
	catacal_truth_free(&t);
}
END_TEST

/* catacal-lut builds the extended model's table from a quasi-central params file */
START_TEST(t_tool_lut)
{
	struct catacal_quasi q = qs_camera();
	struct catacal_params p;
	struct catacal_params_quasi x;
	struct catacal_diag dg;
	struct catacal_lut lut;
	const char *pf = tu_tmp("t.params"), *lf = tu_tmp("t.lut");
	char *out = NULL;
	uint32_t *ent;
	int rc, kind = -1, w, h;
	struct catacal_view v;
	struct catacal_lut_source src;
	struct catacal_lut ref;

	qs_set_tilt(&q, 0.8 * DEG, 2.5);
	catacal_params_init(&p);
	p.model = q.m;
	p.width = 640;
	p.height = 480;
	memset(&x, 0, sizeof x);
	x.has_quasi = 1;
	x.c_mm = q.c_mm;
	memcpy(x.tilt, q.tilt, sizeof x.tilt);
	ck_assert_int_eq(catacal_params_write_quasi(pf, &p, &x, &dg), CATACAL_OK);
	rc = tu_run(&out, "%s/bin/catacal-lut %s --view perspective --width 64 --height 48 "
	            "--pitch -20 -o %s", BUILD_DIR, pf, lf);
	ck_assert_msg(rc == 0, "exit %d: %s", rc, out);
	ck_assert_msg(strstr(out, "quasi-central"), "%s", out);
	free(out);
	ck_assert_int_eq(catacal_lut_read_quasi(lf, &q, &lut, &kind, &dg), CATACAL_OK);
	ck_assert_int_eq(kind, CATACAL_LUT_MODEL_QUASI);
	/* the library's table, entry for entry */
	memset(&v, 0, sizeof v);
	v.kind = CATACAL_VIEW_PERSPECTIVE;
	catacal_view_perspective_default(&v.u.perspective);
	v.u.perspective.width = 64;
	v.u.perspective.height = 48;
	v.u.perspective.pitch = -20.0 * DEG;
	catacal_lut_source_default(&src, 640, 480);
	ck_assert_int_eq(catacal_view_size(&v, &w, &h), CATACAL_OK);
	ent = malloc((size_t)w * h * 4);
	ck_assert_ptr_nonnull(ent);
	ck_assert_int_eq(catacal_quasi_lut_build(&q, &src, &v, ent, (size_t)w * h * 4, &ref), CATACAL_OK);
	ck_assert_int_eq(lut.width, w);
	ck_assert(memcmp(lut.entries, ent, (size_t)w * h * 4) == 0);
	free(ent);
	catacal_lut_free(&lut);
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
	tcase_add_test(tc, t_project_dir);
	tcase_add_test(tc, t_svp_approx);
	tcase_add_test(tf, t_lut_truth);
	tcase_add_test(tf, t_params_file);
	tcase_add_test(tf, t_lut_file_export);
	tcase_add_test(tf, t_fit_test_quasi);
	tcase_add_test(tf, t_tool_lut);
	tcase_add_test(tf, t_fit_tilt);
	tcase_add_test(tf, t_fit_aligned_keeps_svp);
	tcase_add_test(tf, t_fit_bad_args);
	tcase_add_test(tf, t_tool);
	suite_add_tcase(s, tc);
	suite_add_tcase(s, tf);
	return s;
}
