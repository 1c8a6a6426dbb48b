/*
 * The camera lens given as input (catacal/model.h `lens`, issue 11 item 4): OpenCV radtan
 * on the normalised pinhole coordinates. Its inverse, the projection and back-projection
 * through it, the extended Jacobian against finite differences, the renderer's own lens
 * (an independent implementation) against the model's rays, the params file keys, and a
 * calibration of exact points through a lens, given, recovering the truth.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "catacal.h"
#include "catacal/chain.h"
#include "catacal/rng.h"
#include "testutil.h"

#define NE CATACAL_NPARAMS_EXT

static void lens_model(struct catacal_model *m, double k1, double k2, double p1, double p2)
{
	catacal_model_default(m);
	m->u0 = 319.68;
	m->v0 = 235.86;
	m->alpha = 391.44;
	m->dx = 0.6;
	m->dy = -0.4;
	m->dz = -3.7;
	m->psi = 0.3;
	m->lens[0] = k1;
	m->lens[1] = k2;
	m->lens[2] = p1;
	m->lens[3] = p2;
}

static const double lenses[][4] = {
	{-0.3, 0, 0, 0}, {-0.1, 0.03, 0, 0}, {0.03, 0, 0, 0}, {0.1, -0.02, 0, 0},
	{-0.05, 0, 0.002, -0.001}, {0.2, 0.1, -0.01, 0.005},
};
#define NLENS ((int)(sizeof lenses / sizeof lenses[0]))

/* distort(undistort(x)) = x wherever the lens does not fold; and fold is an error */
START_TEST(t_undistort_inverse)
{
	struct catacal_model m;
	double worst = 0.0;
	int l, i, j, n = 0, fold = 0;

	for (l = 0; l < NLENS; l++) {
		lens_model(&m, lenses[l][0], lenses[l][1], lenses[l][2], lenses[l][3]);
		for (i = 0; i < 40; i++)
			for (j = 0; j < 36; j++) {
				double r = 1.1 * (i + 0.5) / 40, a = 2 * M_PI * j / 36, x[2], d[2], b[2];
				double jac[4];

				x[0] = r * cos(a);
				x[1] = r * sin(a);
				catacal_model_lens_distort(&m, x[0], x[1], d, jac);
				if (!(jac[0] * jac[3] - jac[1] * jac[2] > 1e-3))
					continue; /* at or beyond the fold */
				ck_assert_int_eq(catacal_model_lens_undistort(&m, d[0], d[1], b), CATACAL_OK);
				worst = fmax(worst, hypot(b[0] - x[0], b[1] - x[1]));
				n++;
			}
	}
	printf("lens: %d undistortions, worst error %.2g (normalised)\n", n, worst);
	ck_assert_int_gt(n, 5000);
	ck_assert_msg(worst < 1e-12, "undistortion off by %g", worst);
	/* k1 = -0.3 folds at r = 1 / sqrt(0.9) (d(r (1 + k1 r^2))/dr = 0): beyond, no inverse */
	lens_model(&m, -0.3, 0, 0, 0);
	{
		double b[2];
		/* the largest distorted radius is 2/3 r_fold; more is not reachable */
		for (i = 0; i < 10; i++)
			fold += catacal_model_lens_undistort(&m, 0.75 + 0.05 * i, 0.0, b) ==
			        CATACAL_E_LENS_FOLD;
		ck_assert_int_eq(fold, 10);
		ck_assert_int_eq(catacal_model_lens_undistort(&m, NAN, 0.0, b),
		                 CATACAL_E_PIXEL_NONFINITE);
	}
}
END_TEST

/* project(backproject(pixel)) = pixel through every lens; no lens: the old formulas */
START_TEST(t_round_trip)
{
	struct catacal_model m, plain;
	double worst = 0.0;
	int l, i, j, n = 0;

	for (l = 0; l < NLENS; l++) {
		lens_model(&m, lenses[l][0], lenses[l][1], lenses[l][2], lenses[l][3]);
		for (i = 0; i < 30; i++)
			for (j = 0; j < 24; j++) {
				double r = 0.97 * catacal_model_asymptote_radius(&m) * (i + 0.5) / 30;
				double a = 2 * M_PI * j / 24, ray[3], px[2], u, v;
				int rc;

				u = m.u0 + r * cos(a);
				v = m.v0 + r * sin(a);
				rc = catacal_model_backproject(&m, u, v, ray);
				if (rc == CATACAL_E_LENS_FOLD || rc == CATACAL_E_PIXEL_BEYOND_ASYMPTOTE)
					continue;
				ck_assert_int_eq(rc, CATACAL_OK);
				ck_assert_int_eq(catacal_model_project_mirror(&m, ray, px), CATACAL_OK);
				worst = fmax(worst, hypot(px[0] - u, px[1] - v));
				n++;
			}
	}
	printf("lens: %d round trips, worst %.2g px\n", n, worst);
	ck_assert_int_gt(n, 3000);
	ck_assert_msg(worst < 1e-8, "round trip off by %g px", worst);
	/* all zero: exactly the lens-free model */
	lens_model(&plain, 0, 0, 0, 0);
	ck_assert_int_eq(catacal_model_has_lens(&plain), 0);
	lens_model(&m, 0.05, 0, 0, 0);
	ck_assert_int_eq(catacal_model_has_lens(&m), 1);
	{
		const double pc[3] = {30.0, -12.0, -20.0};
		double a[2], b[2], xn[2], den, s = sqrt(m.k * (m.k - 2)), rho = sqrt(900 + 144 + 400);

		ck_assert_int_eq(catacal_model_project_mirror(&plain, pc, a), CATACAL_OK);
		ck_assert_int_eq(catacal_model_project_mirror(&m, pc, b), CATACAL_OK);
		den = s * rho - (m.k - 1) * pc[2];
		xn[0] = pc[0] / den;
		xn[1] = pc[1] / den;
		ck_assert_double_eq_tol(a[0], m.u0 + m.alpha * xn[0], 1e-9);
		/* radial only: the image moves along the radius by 1 + k1 r^2 */
		ck_assert_double_eq_tol(b[0] - m.u0,
		                        (a[0] - m.u0) * (1 + 0.05 * (xn[0] * xn[0] + xn[1] * xn[1])),
		                        1e-9);
	}
	/* a bad lens is refused */
	lens_model(&m, NAN, 0, 0, 0);
	ck_assert_int_eq(catacal_model_check(&m), CATACAL_E_MODEL_LENS);
	lens_model(&m, 0, 0, 2.0, 0);
	ck_assert_int_eq(catacal_model_check(&m), CATACAL_E_MODEL_LENS);
}
END_TEST

static void fd_ext(const struct catacal_model *m, const double pw[3], int col, double h,
                   double fd[2])
{
	static const double step[4] = {1, -1, 2, -2}, w[4] = {8, -8, -1, 1};
	double p[NE], px[2];
	int i;

	fd[0] = fd[1] = 0.0;
	for (i = 0; i < 4; i++) {
		struct catacal_model mm = *m;

		catacal_model_get_params_ext(m, p);
		p[col] += step[i] * h;
		catacal_model_set_params_ext(&mm, p);
		ck_assert_int_eq(catacal_model_project(&mm, pw, px), CATACAL_OK);
		fd[0] += w[i] * px[0] / (12 * h);
		fd[1] += w[i] * px[1] / (12 * h);
	}
}

/* the extended Jacobian (11 parameters, the point) through a lens, by finite differences */
START_TEST(t_jacobians)
{
	struct catacal_rng r;
	double worst_p = 0.0, worst_x = 0.0;
	int n, checked = 0;

	catacal_rng_seed(&r, 4242);
	for (n = 0; n < 600; n++) {
		struct catacal_model m;
		double pw[3], px[2], jp[2 * NE], jx[6], p[NE], ray[3], rad, th, t, dist;
		int col, row, l = n % NLENS;

		lens_model(&m, lenses[l][0], lenses[l][1], lenses[l][2], lenses[l][3]);
		m.aspect = catacal_rng_range(&r, 0.9, 1.1);
		m.tilt_x = catacal_rng_range(&r, -0.05, 0.05);
		m.tilt_y = catacal_rng_range(&r, -0.05, 0.05);
		m.k = catacal_rng_range(&r, 3.0, 6.0);
		rad = 0.6 * catacal_model_asymptote_radius(&m) * sqrt(catacal_rng_uniform(&r));
		th = catacal_rng_range(&r, -M_PI, M_PI);
		if (catacal_model_backproject_world(&m, m.u0 + rad * cos(th),
		                                    m.v0 + m.aspect * rad * sin(th), ray))
			continue;
		t = catacal_rng_range(&r, 20.0, 200.0);
		pw[0] = m.dx + t * ray[0];
		pw[1] = m.dy + t * ray[1];
		pw[2] = m.dz + t * ray[2];
		ck_assert_int_eq(catacal_model_project_jacobian_ext(&m, pw, px, jp, jx), CATACAL_OK);
		catacal_model_get_params_ext(&m, p);
		dist = t;
		for (col = 0; col < NE; col++) {
			double h = col >= CATACAL_P_DX && col <= CATACAL_P_DZ ? 1e-4 * dist
			           : col == CATACAL_P_PSI || col >= CATACAL_P_TILT_X ? 1e-5
			                                                            : 1e-5 * fabs(p[col]);
			double fd[2];

			fd_ext(&m, pw, col, h, fd);
			for (row = 0; row < 2; row++)
				worst_p = fmax(worst_p, fabs(fd[row] - jp[row * NE + col]) /
				                            fmax(fmax(fabs(fd[row]), fabs(jp[row * NE + col])),
				                                 1e-5));
		}
		for (col = 0; col < 3; col++) {
			double h = 1e-4 * dist, fd[2] = {0, 0}, q[3];
			static const double step[4] = {1, -1, 2, -2}, w[4] = {8, -8, -1, 1};
			int i;

			for (i = 0; i < 4; i++) {
				memcpy(q, pw, sizeof q);
				q[col] += step[i] * h;
				ck_assert_int_eq(catacal_model_project(&m, q, px), CATACAL_OK);
				fd[0] += w[i] * px[0] / (12 * h);
				fd[1] += w[i] * px[1] / (12 * h);
			}
			for (row = 0; row < 2; row++)
				worst_x = fmax(worst_x, fabs(fd[row] - jx[row * 3 + col]) /
				                            fmax(fmax(fabs(fd[row]), fabs(jx[row * 3 + col])),
				                                 1e-5));
		}
		checked++;
	}
	printf("lens jacobians: %d points, worst relative difference %.2g (parameters), %.2g "
	       "(point)\n",
	       checked, worst_p, worst_x);
	ck_assert_int_gt(checked, 400);
	ck_assert_msg(worst_p < 1e-6, "parameter Jacobian off by %g", worst_p);
	ck_assert_msg(worst_x < 1e-6, "point Jacobian off by %g", worst_x);
}
END_TEST

/* the renderer's lens (its own code, render.c) sees the same rays as the model's */
START_TEST(t_renderer_agrees)
{
	struct catacal_render_options ro;
	struct catacal_pattern pat;
	struct catacal_model m, plain;
	double worst = 0.0;
	int l, i, j, n = 0;

	catacal_pattern_default(&pat);
	for (l = 0; l < NLENS; l++) {
		if (fabs(lenses[l][2]) > 0.1 || fabs(lenses[l][3]) > 0.1)
			continue;
		lens_model(&m, lenses[l][0], lenses[l][1], lenses[l][2], lenses[l][3]);
		lens_model(&plain, 0, 0, 0, 0);
		catacal_render_options_default(&ro);
		ro.lens_k1 = lenses[l][0];
		ro.lens_k2 = lenses[l][1];
		ro.lens_p1 = lenses[l][2];
		ro.lens_p2 = lenses[l][3];
		for (i = 0; i < 12; i++)
			for (j = 0; j < 12; j++) {
				double r = 0.9 * catacal_model_asymptote_radius(&m) * (i + 0.5) / 12;
				double a = 2 * M_PI * j / 12, o[3], dr[3], dm[3], e;

				if (catacal_render_ray(&plain, &pat, &ro, m.u0 + r * cos(a), m.v0 + r * sin(a),
				                       o, dr, NULL) != CATACAL_OK)
					continue;
				ck_assert_int_eq(catacal_model_backproject_world(&m, m.u0 + r * cos(a),
				                                                 m.v0 + r * sin(a), dm),
				                 CATACAL_OK);
				e = acos(fmin(1.0, dr[0] * dm[0] + dr[1] * dm[1] + dr[2] * dm[2]));
				worst = fmax(worst, e);
				n++;
			}
	}
	printf("lens vs renderer: %d rays, worst %.2g rad\n", n, worst);
	ck_assert_int_gt(n, 500);
	ck_assert_msg(worst < 1e-7, "model and renderer lenses differ by %g rad", worst);
}
END_TEST

/* params: lens keys written only when set, read back exactly; a bad value names its line */
START_TEST(t_params_keys)
{
	struct catacal_params p, q;
	struct catacal_diag diag;
	const char *path = tu_tmp("lens.params");
	char *text;
	FILE *f;
	long len;

	catacal_params_init(&p);
	lens_model(&p.model, -0.123456789, 0.0123, 0.00045, -0.00067);
	p.width = 640;
	p.height = 480;
	ck_assert_int_eq(catacal_params_write(path, &p, &diag), CATACAL_OK);
	ck_assert_int_eq(catacal_params_read(path, &q, &diag), CATACAL_OK);
	ck_assert(memcmp(q.model.lens, p.model.lens, sizeof q.model.lens) == 0);
	/* without a lens no key is written */
	lens_model(&p.model, 0, 0, 0, 0);
	ck_assert_int_eq(catacal_params_write(path, &p, &diag), CATACAL_OK);
	f = fopen(path, "rb");
	ck_assert_ptr_nonnull(f);
	fseek(f, 0, SEEK_END);
	len = ftell(f);
	rewind(f);
	text = calloc(1, (size_t)len + 64);
	ck_assert_ptr_nonnull(text);
	ck_assert_int_eq((long)fread(text, 1, (size_t)len, f), len);
	fclose(f);
	ck_assert_ptr_null(strstr(text, "lens_"));
	strcat(text, "lens_k2 = 11\n");
	ck_assert_int_eq(catacal_params_parse(text, "x.params", &q, &diag), CATACAL_E_MODEL_LENS);
	ck_assert_ptr_nonnull(strstr(diag.msg, "x.params:"));
	free(text);
}
END_TEST

/* exact points through a strong lens, given: the chain recovers the truth */
START_TEST(t_calibrate_given)
{
	struct catacal_pattern pat;
	struct catacal_point pts[CATACAL_PATTERN_MAX_POINTS];
	struct catacal_calib_options o;
	struct catacal_calib_report rep;
	struct catacal_diag diag;
	struct catacal_model m, e;
	int j, i, n = 0, l;

	catacal_pattern_default(&pat);
	for (l = 0; l < NLENS; l++) {
		lens_model(&m, lenses[l][0], lenses[l][1], lenses[l][2], lenses[l][3]);
		n = 0;
		for (j = 0; j < pat.vertical_lines; j++)
			for (i = 0; i < pat.horizontal_lines; i++) {
				pts[n].line = j;
				pts[n].circle = i;
				catacal_pattern_point(&pat, j, i, pts[n].pw);
				if (catacal_model_project(&m, pts[n].pw, pts[n].px) == CATACAL_OK &&
				    hypot(pts[n].px[0] - m.u0, pts[n].px[1] - m.v0) > 0.104 * m.alpha)
					n++;
			}
		ck_assert_int_gt(n, 40);
		catacal_calib_options_default(&o);
		catacal_model_default(&e);
		memcpy(e.lens, m.lens, sizeof e.lens);
		ck_assert_int_eq(catacal_calib_solve(pts, n, &o, &e, &rep, &diag), CATACAL_OK);
		ck_assert_msg(fabs(e.k / m.k - 1) < 1e-6 && fabs(e.alpha / m.alpha - 1) < 1e-6 &&
		                      fabs(e.u0 - m.u0) < 1e-5 && fabs(e.dz - m.dz) < 1e-5,
		              "lens %d: k %.9g alpha %.9g u0 %.9g dz %.9g (rms %g)", l, e.k, e.alpha,
		              e.u0, e.dz, rep.lm.rms_px);
		ck_assert(memcmp(e.lens, m.lens, sizeof e.lens) == 0);
	}
}
END_TEST

/* unwarp tables with a lens take the exact path: every entry is catacal_lut_map()'s */
START_TEST(t_lut_through_lens)
{
	struct catacal_model m, plain;
	struct catacal_lut_source src;
	struct catacal_view views[2];
	struct catacal_lut lut, lut0;
	uint32_t *e = NULL, *e0 = NULL;
	int vi, x, y, checked = 0, moved = 0;

	lens_model(&m, -0.2, 0.02, 0.001, -0.001);
	lens_model(&plain, 0, 0, 0, 0);
	catacal_lut_source_default(&src, 640, 480);
	views[0].kind = CATACAL_VIEW_PANO;
	catacal_view_pano_default(&views[0].u.pano);
	views[0].u.pano.width = 360;
	views[1].kind = CATACAL_VIEW_PERSPECTIVE;
	catacal_view_perspective_default(&views[1].u.perspective);
	for (vi = 0; vi < 2; vi++) {
		int w, h;
		double s;

		ck_assert_int_eq(catacal_view_size(&views[vi], &w, &h), CATACAL_OK);
		e = realloc(e, sizeof *e * (size_t)w * (size_t)h);
		e0 = realloc(e0, sizeof *e0 * (size_t)w * (size_t)h);
		ck_assert_ptr_nonnull(e);
		ck_assert_ptr_nonnull(e0);
		ck_assert_int_eq(catacal_lut_build(&m, &src, &views[vi], e, sizeof *e * (size_t)w * h,
		                                   &lut),
		                 CATACAL_OK);
		ck_assert_int_eq(catacal_lut_build(&plain, &src, &views[vi], e0,
		                                   sizeof *e0 * (size_t)w * h, &lut0),
		                 CATACAL_OK);
		ck_assert(lut.model_hash != lut0.model_hash);
		s = (double)(1 << lut.frac_bits);
		for (y = 0; y < h; y += 7)
			for (x = 0; x < w; x += 5) {
				uint32_t q = e[(size_t)y * w + x];
				double px[2];
				int where;

				ck_assert_int_eq(catacal_lut_map(&m, &src, &views[vi], x, y, px, &where),
				                 CATACAL_OK);
				if (where != CATACAL_LUT_INSIDE) {
					ck_assert_uint_eq(q, CATACAL_LUT_OUTSIDE);
					continue;
				}
				ck_assert_uint_ne(q, CATACAL_LUT_OUTSIDE);
				ck_assert(fabs((q & 0xFFFFu) / s - px[0]) <= 0.5 / s + 1e-9);
				ck_assert(fabs((q >> 16) / s - px[1]) <= 0.5 / s + 1e-9);
				moved += q != e0[(size_t)y * w + x];
				checked++;
			}
	}
	printf("lens tables: %d entries checked, %d differ from the lens-free table\n", checked,
	       moved);
	ck_assert_int_gt(checked, 1000);
	ck_assert_int_gt(moved, checked / 2);
	free(e);
	free(e0);
}
END_TEST

/* the F distribution's tail against closed forms */
START_TEST(t_f_sf)
{
	double worst = 0.0, f;
	int d;

	for (f = 0.01; f < 50.0; f *= 1.7) {
		for (d = 1; d <= 400; d = d * 3 + 1)
			/* F(2, d): (1 + 2 f / d)^(-d / 2) */
			worst = fmax(worst, fabs(catacal_chain_f_sf(f, 2, d) - pow(1.0 + 2.0 * f / d, -0.5 * d)));
		/* F(1, 1) = Cauchy^2: 1 - (2 / pi) atan(sqrt f) */
		worst = fmax(worst, fabs(catacal_chain_f_sf(f, 1, 1) - (1.0 - 2.0 / M_PI * atan(sqrt(f)))));
		/* P(F(a, b) >= f) = 1 - P(F(b, a) >= 1 / f) */
		worst = fmax(worst, fabs(catacal_chain_f_sf(f, 3, 150) + catacal_chain_f_sf(1.0 / f, 150, 3) - 1.0));
	}
	printf("F tail: worst difference from closed forms %.2g\n", worst);
	ck_assert_msg(worst < 1e-12, "F tail off by %g", worst);
	ck_assert_double_eq(catacal_chain_f_sf(0.0, 1, 10), 1.0);
}
END_TEST

/* exact points + noise, given sigma: --fit auto keeps the plain model, adds a real aspect */
static int auto_pick(double aspect, double tilt, unsigned seed, struct catacal_chain **chp)
{
	struct catacal_chain *ch = catacal_chain_new();
	struct catacal_point *pts;
	struct catacal_chain_options o;
	struct catacal_pattern pat;
	struct catacal_diag diag;
	struct catacal_model m;
	struct catacal_rng r;
	int j, i, n = 0;

	catacal_pattern_default(&pat);
	lens_model(&m, 0, 0, 0, 0);
	m.aspect = aspect;
	m.tilt_x = tilt;
	ck_assert_ptr_nonnull(ch);
	*chp = ch;
	pts = calloc(CATACAL_PATTERN_MAX_POINTS, sizeof *pts);
	ck_assert_ptr_nonnull(pts);
	catacal_rng_seed(&r, seed);
	for (j = 0; j < pat.vertical_lines; j++)
		for (i = 0; i < pat.horizontal_lines; i++) {
			struct catacal_point *q = &pts[n];

			q->line = j;
			q->circle = i;
			catacal_pattern_point(&pat, j, i, q->pw);
			if (catacal_model_project(&m, q->pw, q->px) != CATACAL_OK ||
			    hypot(q->px[0] - m.u0, q->px[1] - m.v0) < 0.104 * m.alpha)
				continue;
			q->px[0] += 0.05 * catacal_rng_normal(&r);
			q->px[1] += 0.05 * catacal_rng_normal(&r);
			n++;
		}
	catacal_chain_options_default(&o);
	o.fit_auto = 1;
	o.sigma = 0.05;
	ck_assert_int_eq(catacal_chain_set_points(ch, pts, n, NULL, &o, &diag), CATACAL_OK);
	free(pts);
	ck_assert_int_eq(catacal_chain_solve(ch, &o, &diag), CATACAL_OK);
	return ch->co.solve.fit_aspect + 2 * ch->co.solve.fit_tilt;
}

START_TEST(t_fit_auto)
{
	struct catacal_chain *ch;
	int pick;

	pick = auto_pick(1.0, 0.0, 11, &ch);
	printf("fit auto, aligned: aspect p = %.3g, tilts p = %.3g -> %d\n", ch->sel_p[0], ch->sel_p[1],
	       pick);
	ck_assert_int_eq(ch->sel_tried[0] + ch->sel_tried[1], 2);
	ck_assert_int_eq(ch->sel_df[0][0], 1);
	ck_assert_int_eq(ch->sel_df[1][0], 2);
	ck_assert_int_eq(ch->sel_df[0][1], 2 * ch->n - 9);
	ck_assert_int_eq(pick, 0);
	catacal_chain_free(ch);
	pick = auto_pick(1.03, 0.0, 12, &ch);
	printf("fit auto, aspect 1.03: aspect p = %.3g -> %d, aspect %.5f\n", ch->sel_p[0], pick,
	       ch->model.aspect);
	ck_assert_int_eq(pick & 1, 1);
	ck_assert(fabs(ch->model.aspect - 1.03) < 1e-3);
	catacal_chain_free(ch);
	pick = auto_pick(1.0, 0.015, 13, &ch);
	printf("fit auto, tilt 0.86 deg: tilts p = %.3g -> %d\n", ch->sel_p[1], pick);
	ck_assert_int_eq(pick & 2, 2);
	catacal_chain_free(ch);
}
END_TEST

/* the lens probe of an accepted calibration: a mild lens the plain model absorbs is found
   (k1 and k2), none is claimed without a lens; the rays at stake are stated */
START_TEST(t_lens_probe)
{
	static const double cases[][3] = {{0.0, 0.0, 0}, {-0.1, 0.0, 1}, {0.0, 0.08, 1}};
	struct catacal_pattern pat;
	struct catacal_point pts[CATACAL_PATTERN_MAX_POINTS];
	size_t c;

	catacal_pattern_default(&pat);
	for (c = 0; c < sizeof cases / sizeof cases[0]; c++) {
		struct catacal_calib_options o;
		struct catacal_diag diag;
		struct catacal_model m, e;
		struct catacal_lens_probe lp;
		struct catacal_rng rng;
		int j, i, n = 0;

		lens_model(&m, cases[c][0], cases[c][1], 0.0, 0.0);
		catacal_rng_seed(&rng, 40 + c);
		for (j = 0; j < pat.vertical_lines; j++)
			for (i = 0; i < pat.horizontal_lines; i++) {
				pts[n].line = j;
				pts[n].circle = i;
				catacal_pattern_point(&pat, j, i, pts[n].pw);
				if (catacal_model_project(&m, pts[n].pw, pts[n].px) == CATACAL_OK &&
				    hypot(pts[n].px[0] - m.u0, pts[n].px[1] - m.v0) > 0.104 * m.alpha) {
					pts[n].px[0] += 0.005 * catacal_rng_normal(&rng);
					pts[n].px[1] += 0.005 * catacal_rng_normal(&rng);
					n++;
				}
			}
		catacal_calib_options_default(&o);
		catacal_model_default(&e);
		ck_assert_int_eq(catacal_calib_solve(pts, n, &o, &e, NULL, &diag), CATACAL_OK);
		ck_assert_int_eq(catacal_validate_lens_probe(pts, n, &e, &o.solve, 0, &lp), CATACAL_OK);
		ck_assert_int_eq(lp.tested, 1);
		ck_assert_msg(lp.suspected == (int)cases[c][2], "case %d: p %g (k1 %g, k2 %g)", (int)c,
		              lp.p_value, lp.k1, lp.k2);
		ck_assert(lp.rms1_px <= lp.rms0_px && lp.p_value >= 0.0 && lp.p_value <= 1.0);
		if (cases[c][2]) {
			/* the rays of the two explanations differ, and the probe's is the closer to
			   the truth (k1 and k2 are nearly interchangeable here: either may win) */
			struct catacal_ray_error r_plain, r_lens;

			ck_assert_msg(lp.ray_max_deg > 0.1, "case %d: rays %g deg", (int)c,
			              lp.ray_max_deg);
			ck_assert_int_eq(catacal_ray_error(&m, &e, 0.1 * m.alpha, 0.0, 10, 36, &r_plain),
			                 CATACAL_OK);
			ck_assert_int_eq(catacal_ray_error(&m, &lp.with_lens, 0.1 * m.alpha, 0.0, 10, 36,
			                                   &r_lens),
			                 CATACAL_OK);
			ck_assert_msg(r_lens.mean_deg < 0.5 * r_plain.mean_deg,
			              "case %d: rays %g deg with the probe's lens, %g without", (int)c,
			              r_lens.mean_deg, r_plain.mean_deg);
		}
		/* a lens given: nothing to probe */
		e.lens[0] = 0.01;
		ck_assert_int_eq(catacal_validate_lens_probe(pts, n, &e, &o.solve, 0, &lp),
		                 CATACAL_E_INVAL);
	}
}
END_TEST

Suite *catacal_suite_lens(void);
Suite *catacal_suite_lens(void)
{
	Suite *s = suite_create("lens");
	TCase *tc = tcase_create("core");

	tcase_set_timeout(tc, 60);
	tcase_add_test(tc, t_undistort_inverse);
	tcase_add_test(tc, t_round_trip);
	tcase_add_test(tc, t_jacobians);
	tcase_add_test(tc, t_renderer_agrees);
	tcase_add_test(tc, t_params_keys);
	tcase_add_test(tc, t_calibrate_given);
	tcase_add_test(tc, t_lut_through_lens);
	tcase_add_test(tc, t_f_sf);
	tcase_add_test(tc, t_fit_auto);
	tcase_add_test(tc, t_lens_probe);
	suite_add_tcase(s, tc);
	return s;
}
