/*
 * The camera model: the paper's setup reproduced, round trips, Jacobians, every invalid
 * input with its own code, the unified-model conversion.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "catacal/model.h"
#include "catacal/pattern.h"
#include "catacal/rng.h"
#include "testutil.h"

#define DEG (M_PI / 180.0)

static void paper_model(struct catacal_model *m)
{
	catacal_model_default(m);
}

/* A random valid model: k in [2.05, 12], alpha in [40, 1200] px, any centre, psi, Delta. */
static void random_model(struct catacal_rng *r, struct catacal_model *m, int with_aspect)
{
	m->k = catacal_rng_range(r, 2.05, 12.0);
	m->alpha = catacal_rng_range(r, 40.0, 1200.0);
	m->u0 = catacal_rng_range(r, -50.0, 1500.0);
	m->v0 = catacal_rng_range(r, -50.0, 1500.0);
	m->dx = catacal_rng_range(r, -5.0, 5.0);
	m->dy = catacal_rng_range(r, -5.0, 5.0);
	m->dz = catacal_rng_range(r, -20.0, 20.0);
	m->psi = catacal_rng_range(r, -M_PI, M_PI);
	m->aspect = with_aspect ? catacal_rng_range(r, 0.8, 1.25) : 1.0;
	m->tilt_x = 0.0;
	m->tilt_y = 0.0;
	memset(m->lens, 0, sizeof m->lens);
}

START_TEST(t_default_is_table4)
{
	struct catacal_model m;

	paper_model(&m);
	ck_assert_int_eq(catacal_model_check(&m), CATACAL_OK);
	ck_assert_double_eq(m.u0, 159.84);
	ck_assert_double_eq(m.k, 3.92);
	ck_assert_double_eq_tol(m.psi, 18.05 * DEG, 1e-15);
	ck_assert_double_eq_tol(catacal_model_horizon_radius(&m), 71.34138875856006, 1e-10);
	ck_assert_double_eq_tol(catacal_model_asymptote_radius(&m), 199.7558885239682, 1e-10);
}
END_TEST

/* tests/data/paper_vectors.txt is flattened from the reference paper_setup.json. */
START_TEST(t_paper_vectors)
{
	struct catacal_model m;
	char *text = tu_read_file(TOP "/tests/data/paper_vectors.txt", NULL), *line, *save = NULL;
	int nproj = 0, nback = 0;
	double worst_px = 0.0, worst_ray = 0.0;

	ck_assert_ptr_nonnull(text);
	paper_model(&m);
	for (line = strtok_r(text, "\n", &save); line; line = strtok_r(NULL, "\n", &save)) {
		if (line[0] == 'P') {
			int j, i;
			double pw[3], u, v, px[2];

			ck_assert_int_eq(sscanf(line, "P %d %d %lf %lf %lf %lf %lf", &j, &i, &pw[0],
			                        &pw[1], &pw[2], &u, &v),
			                 7);
			ck_assert_int_eq(catacal_model_project(&m, pw, px), CATACAL_OK);
			worst_px = fmax(worst_px, fmax(fabs(px[0] - u), fabs(px[1] - v)));
			nproj++;
		} else if (line[0] == 'B') {
			double u, v, d[3], ray[3];
			int k;

			ck_assert_int_eq(sscanf(line, "B %lf %lf %lf %lf %lf", &u, &v, &d[0], &d[1],
			                        &d[2]),
			                 5);
			ck_assert_int_eq(catacal_model_backproject(&m, u, v, ray), CATACAL_OK);
			for (k = 0; k < 3; k++)
				worst_ray = fmax(worst_ray, fabs(ray[k] - d[k]));
			nback++;
		}
	}
	free(text);
	ck_assert_int_eq(nproj, 85);
	ck_assert_int_eq(nback, 6);
	ck_assert_msg(worst_px < 1e-9, "projection differs by %g px", worst_px);
	ck_assert_msg(worst_ray < 1e-12, "back-projection differs by %g", worst_ray);
}
END_TEST

/*
 * The paper's Table 3: with Table 4's parameters and dx = dy = 0 the circles at
 * Z_w = 0 .. -40 mm image at 82.43, 56.21, 39.79, 29.71, 23.31 px.
 */
START_TEST(t_table3_radii)
{
	static const double expect[5] = {82.43, 56.21, 39.79, 29.71, 23.31};
	static const double measured[5] = {82.47, 56.28, 39.76, 29.70, 23.37};
	struct catacal_model m;
	struct catacal_pattern pat;
	int i, j;

	paper_model(&m);
	m.dx = m.dy = 0.0;
	catacal_pattern_default(&pat);
	for (i = 0; i < 5; i++) {
		double r0 = -1.0;

		for (j = 0; j < pat.vertical_lines; j++) {
			double pw[3], px[2], r;

			catacal_pattern_point(&pat, j, i, pw);
			ck_assert_int_eq(catacal_model_project(&m, pw, px), CATACAL_OK);
			r = hypot(px[0] - m.u0, px[1] - m.v0);
			if (r0 < 0)
				r0 = r;
			ck_assert_double_eq_tol(r, r0, 1e-9); /* a circle when Delta_xy = 0 */
		}
		ck_assert_msg(fabs(r0 - expect[i]) <= 0.01, "circle %d: %.4f px, Table 3 %.2f", i,
		              r0, expect[i]);
		printf("table3: Z_w = %4.0f mm  model %.4f px  paper %.2f px  measured %.2f px  "
		       "model - measured %+.4f px\n",
		       catacal_pattern_circle_z(&pat, i), r0, expect[i], measured[i], r0 - measured[i]);
	}
}
END_TEST

START_TEST(t_frames_inverse)
{
	struct catacal_rng r;
	int n;

	catacal_rng_seed(&r, 11);
	for (n = 0; n < 1000; n++) {
		struct catacal_model m;
		double pw[3], pc[3], back[3], d[3], dw[3];
		int k;

		random_model(&r, &m, 0);
		for (k = 0; k < 3; k++)
			pw[k] = catacal_rng_range(&r, -100, 100);
		catacal_model_world_to_mirror(&m, pw, pc);
		catacal_model_mirror_to_world(&m, pc, back);
		for (k = 0; k < 3; k++)
			ck_assert_double_eq_tol(back[k], pw[k], 1e-12);
		/* Delta is F in R_w: the origin of R_c maps to Delta */
		d[0] = d[1] = d[2] = 0.0;
		catacal_model_mirror_to_world(&m, d, back);
		ck_assert_double_eq_tol(back[0], m.dx, 1e-15);
		ck_assert_double_eq_tol(back[2], m.dz, 1e-15);
		/* directions rotate without translation, preserving length */
		catacal_model_dir_to_world(&m, pc, dw);
		ck_assert_double_eq_tol(hypot(hypot(dw[0], dw[1]), dw[2]),
		                        hypot(hypot(pc[0], pc[1]), pc[2]), 1e-9);
	}
}
END_TEST

/*
 * projection(back-projection(pixel)) = pixel over 10^5 random valid pixels of random
 * models, both in R_c and through R_w (the ray's point at a random distance from F).
 */
START_TEST(t_round_trip)
{
	struct catacal_rng r;
	double worst = 0.0, worst_w = 0.0, worst_rel_radius = 0.0;
	int n;

	catacal_rng_seed(&r, 12345);
	for (n = 0; n < 100000; n++) {
		struct catacal_model m;
		double rmax, rad, th, u, v, ray[3], px[2], rw[3], pw[3], t;

		random_model(&r, &m, n % 4 == 3);
		rmax = catacal_model_asymptote_radius(&m);
		/* up to 99.9 % of the asymptote radius, uniform over the disc */
		rad = rmax * 0.999 * sqrt(catacal_rng_uniform(&r));
		th = catacal_rng_range(&r, -M_PI, M_PI);
		u = m.u0 + rad * cos(th);
		v = m.v0 + m.aspect * rad * sin(th);
		ck_assert_int_eq(catacal_model_backproject(&m, u, v, ray), CATACAL_OK);
		ck_assert_double_eq_tol(ray[0] * ray[0] + ray[1] * ray[1] + ray[2] * ray[2], 1.0,
		                        1e-14);
		ck_assert_int_eq(catacal_model_project_mirror(&m, ray, px), CATACAL_OK);
		worst = fmax(worst, hypot(px[0] - u, px[1] - v));
		worst_rel_radius = fmax(worst_rel_radius, hypot(px[0] - u, px[1] - v) / rmax);

		ck_assert_int_eq(catacal_model_backproject_world(&m, u, v, rw), CATACAL_OK);
		t = catacal_rng_range(&r, 10.0, 1000.0);
		pw[0] = m.dx + t * rw[0];
		pw[1] = m.dy + t * rw[1];
		pw[2] = m.dz + t * rw[2];
		ck_assert_int_eq(catacal_model_project(&m, pw, px), CATACAL_OK);
		worst_w = fmax(worst_w, hypot(px[0] - u, px[1] - v));
	}
	printf("round trip: worst %.3g px in R_c, %.3g px through R_w (10^5 pixels)\n", worst,
	       worst_w);
	ck_assert_msg(worst < 1e-9, "R_c round trip off by %g px", worst);
	ck_assert_msg(worst_w < 1e-8, "R_w round trip off by %g px", worst_w);
	ck_assert(worst_rel_radius < 1e-11);
}
END_TEST

/*
 * Fourth-order central differences, (8 (f(h) - f(-h)) - (f(2h) - f(-2h))) / 12h, with steps
 * of 1e-4 of each quantity's scale: truncation ~1e-16, rounding ~1e-11 relative.
 */
static void fd_param(const struct catacal_model *m, const double pw[3], int col, double h,
                     double fd[2])
{
	static const double step[4] = {1, -1, 2, -2}, w[4] = {8, -8, -1, 1};
	double p[8], px[2];
	int i;

	fd[0] = fd[1] = 0.0;
	for (i = 0; i < 4; i++) {
		struct catacal_model mm = *m;

		catacal_model_get_params(m, p);
		p[col] += step[i] * h;
		catacal_model_set_params(&mm, p);
		ck_assert_int_eq(catacal_model_project(&mm, pw, px), CATACAL_OK);
		fd[0] += w[i] * px[0] / (12 * h);
		fd[1] += w[i] * px[1] / (12 * h);
	}
}

static void fd_point(const struct catacal_model *m, const double pw[3], int col, double h,
                     double fd[2])
{
	static const double step[4] = {1, -1, 2, -2}, w[4] = {8, -8, -1, 1};
	double q[3], px[2];
	int i;

	fd[0] = fd[1] = 0.0;
	for (i = 0; i < 4; i++) {
		memcpy(q, pw, sizeof q);
		q[col] += step[i] * h;
		ck_assert_int_eq(catacal_model_project(m, q, px), CATACAL_OK);
		fd[0] += w[i] * px[0] / (12 * h);
		fd[1] += w[i] * px[1] / (12 * h);
	}
}

/* Relative difference; entries below 1e-6 px per unit (the difference noise) count as 0. */
static double jac_diff(double fd, double an)
{
	return fabs(fd - an) / fmax(fmax(fabs(fd), fabs(an)), 1e-6);
}

/* Central finite differences of the projection, relative agreement 1e-6. */
START_TEST(t_jacobians)
{
	struct catacal_rng r;
	double worst_p = 0.0, worst_x = 0.0;
	int n, checked = 0;

	catacal_rng_seed(&r, 777);
	for (n = 0; n < 2000; n++) {
		struct catacal_model m;
		double pw[3], pc[3], px[2], jp[16], jx[6], p[8];
		double rad, th, t, ray[3], dist;
		int col, row;

		random_model(&r, &m, n % 3 == 2);
		/* a visible point: back-project a random pixel and go some way along the ray */
		rad = catacal_model_asymptote_radius(&m) * 0.95 * sqrt(catacal_rng_uniform(&r));
		th = catacal_rng_range(&r, -M_PI, M_PI);
		ck_assert_int_eq(catacal_model_backproject_world(&m, m.u0 + rad * cos(th),
		                                                 m.v0 + m.aspect * rad * sin(th), ray),
		                 CATACAL_OK);
		t = catacal_rng_range(&r, 20.0, 200.0);
		pw[0] = m.dx + t * ray[0];
		pw[1] = m.dy + t * ray[1];
		pw[2] = m.dz + t * ray[2];
		catacal_model_world_to_mirror(&m, pw, pc);
		/* keep away from the asymptote, where differences cross the validity edge */
		if (pc[2] / hypot(hypot(pc[0], pc[1]), pc[2]) > 0.95 * sqrt((m.k - 2) / m.k))
			continue;
		ck_assert_int_eq(catacal_model_project_jacobian(&m, pw, px, jp, jx), CATACAL_OK);
		catacal_model_get_params(&m, p);
		dist = hypot(hypot(pc[0], pc[1]), pc[2]);
		for (col = 0; col < 8; col++) {
			/* steps on the scale of each quantity: lengths relative to |P_c| */
			double h = col >= CATACAL_P_DX && col <= CATACAL_P_DZ ? 1e-4 * dist
			           : col == CATACAL_P_PSI                     ? 1e-4
			                                                      : 1e-4 * fabs(p[col]);
			double fd[2];

			fd_param(&m, pw, col, h, fd);
			for (row = 0; row < 2; row++)
				worst_p = fmax(worst_p, jac_diff(fd[row], jp[row * 8 + col]));
		}
		for (col = 0; col < 3; col++) {
			double h = 1e-4 * dist, fd[2];

			fd_point(&m, pw, col, h, fd);
			for (row = 0; row < 2; row++)
				worst_x = fmax(worst_x, jac_diff(fd[row], jx[row * 3 + col]));
		}
		checked++;
	}
	printf("jacobians: %d points, worst relative difference %.2g (parameters), %.2g "
	       "(point)\n",
	       checked, worst_p, worst_x);
	ck_assert_int_gt(checked, 1000);
	ck_assert_msg(worst_p < 1e-6, "parameter Jacobian off by %g (relative)", worst_p);
	ck_assert_msg(worst_x < 1e-6, "point Jacobian off by %g (relative)", worst_x);
}
END_TEST

/* The projection's derivative columns that must be exactly 0 or 1. */
START_TEST(t_jacobian_structure)
{
	struct catacal_model m;
	double pw[3] = {27.5, 0.0, -20.0}, jp[16], px[2], jn[16];

	paper_model(&m);
	ck_assert_int_eq(catacal_model_project_jacobian(&m, pw, px, jp, NULL), CATACAL_OK);
	ck_assert_double_eq(jp[CATACAL_P_U0], 1.0);
	ck_assert_double_eq(jp[CATACAL_P_V0], 0.0);
	ck_assert_double_eq(jp[8 + CATACAL_P_U0], 0.0);
	ck_assert_double_eq(jp[8 + CATACAL_P_V0], 1.0);
	/* outputs zeroed on failure, never NaN */
	pw[2] = 1e6;
	memset(jn, 0xff, sizeof jn);
	ck_assert_int_eq(catacal_model_project_jacobian(&m, pw, px, jn, NULL),
	                 CATACAL_E_POINT_ABOVE_ASYMPTOTE);
	ck_assert_double_eq(jn[3], 0.0);
	ck_assert_double_eq(px[0], 0.0);
}
END_TEST

/* Table-driven: each bad model gives its own code. */
START_TEST(t_invalid_models)
{
	static const struct {
		int field; /* 0 k, 1 alpha, 2 u0, 3 aspect, 4 psi, 5 dz */
		double value;
		int code;
	} cases[] = {
		{0, 2.0, CATACAL_E_MODEL_K},          {0, 1.5, CATACAL_E_MODEL_K},
		{0, -3.0, CATACAL_E_MODEL_K},         {0, NAN, CATACAL_E_MODEL_NONFINITE},
		{0, INFINITY, CATACAL_E_MODEL_NONFINITE}, {1, 0.0, CATACAL_E_MODEL_ALPHA},
		{1, -195.0, CATACAL_E_MODEL_ALPHA},   {1, INFINITY, CATACAL_E_MODEL_NONFINITE},
		{2, NAN, CATACAL_E_MODEL_NONFINITE},  {3, 0.0, CATACAL_E_MODEL_ASPECT},
		{3, -1.0, CATACAL_E_MODEL_ASPECT},    {4, -INFINITY, CATACAL_E_MODEL_NONFINITE},
		{5, NAN, CATACAL_E_MODEL_NONFINITE},
	};
	size_t i;

	for (i = 0; i < sizeof cases / sizeof cases[0]; i++) {
		struct catacal_model m;
		double pw[3] = {27.5, 0, -10}, px[2] = {1, 1}, ray[3] = {1, 1, 1}, xi, g;

		paper_model(&m);
		switch (cases[i].field) {
		case 0: m.k = cases[i].value; break;
		case 1: m.alpha = cases[i].value; break;
		case 2: m.u0 = cases[i].value; break;
		case 3: m.aspect = cases[i].value; break;
		case 4: m.psi = cases[i].value; break;
		case 5: m.dz = cases[i].value; break;
		}
		ck_assert_int_eq(catacal_model_check(&m), cases[i].code);
		ck_assert_int_eq(catacal_model_project(&m, pw, px), cases[i].code);
		ck_assert(px[0] == 0.0 && px[1] == 0.0);
		ck_assert_int_eq(catacal_model_backproject(&m, 160, 120, ray), cases[i].code);
		ck_assert(ray[0] == 0.0 && ray[1] == 0.0 && ray[2] == 0.0);
		ck_assert_int_eq(catacal_model_to_unified(&m, &xi, &g), cases[i].code);
	}
	ck_assert_int_eq(catacal_model_check(NULL), CATACAL_E_INVAL);
}
END_TEST

START_TEST(t_invalid_points_and_pixels)
{
	struct catacal_model m;
	double px[2], ray[3], s, lim, rad;
	double at_focus[3] = {0, 0, 0}, nan_pt[3] = {1, NAN, 0}, inf_pt[3] = {INFINITY, 0, 0};
	double above[3] = {0, 0, 10}, asym[3], between[3], just_below[3];

	paper_model(&m);
	ck_assert_int_eq(catacal_model_project_mirror(&m, at_focus, px), CATACAL_E_POINT_AT_FOCUS);
	ck_assert_int_eq(catacal_model_project_mirror(&m, nan_pt, px), CATACAL_E_POINT_NONFINITE);
	ck_assert_int_eq(catacal_model_project_mirror(&m, inf_pt, px), CATACAL_E_POINT_NONFINITE);
	ck_assert_int_eq(catacal_model_project(&m, nan_pt, px), CATACAL_E_POINT_NONFINITE);
	ck_assert_int_eq(catacal_model_project_mirror(&m, above, px),
	                 CATACAL_E_POINT_ABOVE_ASYMPTOTE);
	/* exactly on the asymptote: Z / rho = sqrt((k-2)/k) */
	lim = sqrt((m.k - 2.0) / m.k);
	asym[0] = sqrt(1 - lim * lim);
	asym[1] = 0;
	asym[2] = lim;
	ck_assert_int_eq(catacal_model_project_mirror(&m, asym, px),
	                 CATACAL_E_POINT_ABOVE_ASYMPTOTE);
	/* between the asymptote and xi the printed formula gives a finite radius: refused */
	s = sqrt(m.k * (m.k - 2.0)) / (m.k - 1.0);
	between[2] = 0.5 * (lim + s);
	between[0] = sqrt(1 - between[2] * between[2]);
	between[1] = 0;
	ck_assert_int_eq(catacal_model_project_mirror(&m, between, px),
	                 CATACAL_E_POINT_ABOVE_ASYMPTOTE);
	ck_assert(px[0] == 0.0 && px[1] == 0.0);
	just_below[2] = lim * (1 - 1e-9);
	just_below[0] = sqrt(1 - just_below[2] * just_below[2]);
	just_below[1] = 0;
	ck_assert_int_eq(catacal_model_project_mirror(&m, just_below, px), CATACAL_OK);
	ck_assert(isfinite(px[0]) && px[0] > m.u0 + 0.99 * catacal_model_asymptote_radius(&m));

	/* tiny and huge points are scaled, not overflowed */
	{
		double tiny[3] = {1e-300, 1e-300, -1e-300}, huge[3] = {1e300, 1e300, -1e300};
		double pt[2], ph[2];

		ck_assert_int_eq(catacal_model_project_mirror(&m, tiny, pt), CATACAL_OK);
		ck_assert_int_eq(catacal_model_project_mirror(&m, huge, ph), CATACAL_OK);
		ck_assert_double_eq_tol(pt[0], ph[0], 1e-9);
	}

	rad = catacal_model_asymptote_radius(&m);
	ck_assert_int_eq(catacal_model_backproject(&m, m.u0 + rad, m.v0, ray),
	                 CATACAL_E_PIXEL_BEYOND_ASYMPTOTE);
	ck_assert_int_eq(catacal_model_backproject(&m, m.u0, m.v0 - 2 * rad, ray),
	                 CATACAL_E_PIXEL_BEYOND_ASYMPTOTE);
	ck_assert(ray[0] == 0.0 && ray[1] == 0.0 && ray[2] == 0.0);
	ck_assert_int_eq(catacal_model_backproject(&m, m.u0 + rad * 0.999999, m.v0, ray),
	                 CATACAL_OK);
	ck_assert_int_eq(catacal_model_backproject(&m, NAN, 1, ray), CATACAL_E_PIXEL_NONFINITE);
	ck_assert_int_eq(catacal_model_backproject(&m, 1, -INFINITY, ray),
	                 CATACAL_E_PIXEL_NONFINITE);
	ck_assert_int_eq(catacal_model_backproject_world(&m, NAN, 1, ray),
	                 CATACAL_E_PIXEL_NONFINITE);

	/* the centre pixel looks straight down at the camera, the horizon radius sideways */
	ck_assert_int_eq(catacal_model_backproject(&m, m.u0, m.v0, ray), CATACAL_OK);
	ck_assert_double_eq_tol(ray[2], -1.0, 1e-15);
	ck_assert_int_eq(catacal_model_backproject(&m, m.u0 + catacal_model_horizon_radius(&m),
	                                           m.v0, ray),
	                 CATACAL_OK);
	ck_assert_double_eq_tol(ray[2], 0.0, 1e-15);
	ck_assert_double_eq_tol(ray[0], 1.0, 1e-15);
}
END_TEST

START_TEST(t_elevation_radius)
{
	struct catacal_model m;
	double rad, e, px[2];
	int n;

	paper_model(&m);
	ck_assert_int_eq(catacal_model_elevation_radius(&m, 0.0, &rad), CATACAL_OK);
	ck_assert_double_eq_tol(rad, catacal_model_horizon_radius(&m), 1e-12);
	for (n = -80; n < 44; n += 3) {
		double pc[3];

		e = n * DEG;
		pc[0] = 0;
		pc[1] = cos(e);
		pc[2] = sin(e);
		ck_assert_int_eq(catacal_model_elevation_radius(&m, e, &rad), CATACAL_OK);
		ck_assert_int_eq(catacal_model_project_mirror(&m, pc, px), CATACAL_OK);
		ck_assert_double_eq_tol(px[1] - m.v0, rad, 1e-9);
	}
	ck_assert_int_eq(catacal_model_elevation_radius(&m, 44.5 * DEG, &rad),
	                 CATACAL_E_POINT_ABOVE_ASYMPTOTE);
	ck_assert_double_eq(rad, 0.0);
	ck_assert_int_eq(catacal_model_elevation_radius(&m, NAN, &rad), CATACAL_E_POINT_NONFINITE);
}
END_TEST

START_TEST(t_unified)
{
	struct catacal_model m;
	struct catacal_rng r;
	double xi, gamma, k, alpha;
	int n;

	paper_model(&m);
	ck_assert_int_eq(catacal_model_to_unified(&m, &xi, &gamma), CATACAL_OK);
	ck_assert_double_eq_tol(xi, 0.9395303123003971, 1e-15);
	ck_assert_double_eq_tol(gamma, 67.02739726027397, 1e-12);
	catacal_rng_seed(&r, 5);
	for (n = 0; n < 10000; n++) {
		m.k = catacal_rng_range(&r, 2.001, 50.0);
		m.alpha = catacal_rng_range(&r, 10.0, 5000.0);
		ck_assert_int_eq(catacal_model_to_unified(&m, &xi, &gamma), CATACAL_OK);
		ck_assert(xi > 0 && xi < 1);
		ck_assert_int_eq(catacal_model_from_unified(xi, gamma, &k, &alpha), CATACAL_OK);
		ck_assert_msg(tu_reldiff(k, m.k, 0) < 1e-12, "k %.17g -> %.17g", m.k, k);
		ck_assert(tu_reldiff(alpha, m.alpha, 0) < 1e-12);
	}
	/*
	 * The unified model with fx = gamma, fy = -gamma, proper rotation diag(1,-1,-1)
	 * (DESIGN.md 3) reproduces our projection exactly: x_s = P/|P| in Mei's frame
	 * (x, -y, -z); pixel = f * x_s / (z_s + xi).
	 */
	paper_model(&m);
	catacal_model_to_unified(&m, &xi, &gamma);
	for (n = 0; n < 1000; n++) {
		double pc[3], px[2], rho, xs, ys, zs, um, vm;

		pc[0] = catacal_rng_range(&r, -100, 100);
		pc[1] = catacal_rng_range(&r, -100, 100);
		pc[2] = catacal_rng_range(&r, -100, 20);
		if (catacal_model_project_mirror(&m, pc, px) != CATACAL_OK)
			continue;
		rho = sqrt(pc[0] * pc[0] + pc[1] * pc[1] + pc[2] * pc[2]);
		xs = pc[0] / rho;
		ys = -pc[1] / rho;
		zs = -pc[2] / rho;
		um = m.u0 + gamma * xs / (zs + xi);
		vm = m.v0 - gamma * ys / (zs + xi);
		ck_assert_double_eq_tol(um, px[0], 1e-9);
		ck_assert_double_eq_tol(vm, px[1], 1e-9);
	}
	ck_assert_int_eq(catacal_model_from_unified(0.0, 1, &k, &alpha), CATACAL_E_UNIFIED_XI);
	ck_assert_int_eq(catacal_model_from_unified(1.0, 1, &k, &alpha), CATACAL_E_UNIFIED_XI);
	ck_assert_int_eq(catacal_model_from_unified(NAN, 1, &k, &alpha), CATACAL_E_UNIFIED_XI);
	ck_assert_int_eq(catacal_model_from_unified(0.5, 0, &k, &alpha), CATACAL_E_UNIFIED_GAMMA);
	ck_assert_int_eq(catacal_model_from_unified(0.5, INFINITY, &k, &alpha),
	                 CATACAL_E_UNIFIED_GAMMA);
}
END_TEST

Suite *catacal_suite_model(void);
Suite *catacal_suite_model(void)
{
	Suite *s = suite_create("model");
	TCase *tc = tu_tcase("paper", 10);

	tcase_add_test(tc, t_default_is_table4);
	tcase_add_test(tc, t_paper_vectors);
	tcase_add_test(tc, t_table3_radii);
	suite_add_tcase(s, tc);
	tc = tu_tcase("geometry", 60);
	tcase_add_test(tc, t_frames_inverse);
	tcase_add_test(tc, t_round_trip);
	tcase_add_test(tc, t_jacobians);
	tcase_add_test(tc, t_jacobian_structure);
	tcase_add_test(tc, t_elevation_radius);
	tcase_add_test(tc, t_unified);
	suite_add_tcase(s, tc);
	tc = tu_tcase("limits", 10);
	tcase_add_test(tc, t_invalid_models);
	tcase_add_test(tc, t_invalid_points_and_pixels);
	suite_add_tcase(s, tc);
	return s;
}
