/*
 * The glass wall (src/core/refract.c): the refracted path against an independent ray
 * trace with Snell's law, the Jacobians of the wall crossing and of the projection
 * through it (extended parameters: aspect and tilts) against finite differences, steep
 * rays, invalid input, and calibration through the wall unbiased on exact data.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "catacal/calib.h"
#include "catacal/params.h"
#include "catacal/render.h"
#include "catacal/model.h"
#include "catacal/pattern.h"
#include "catacal/rng.h"
#include "testutil.h"

#define NE CATACAL_NPARAMS_EXT

static double dot3(const double a[3], const double b[3])
{
	return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

/*
 * Independent trace (not the library's): from F towards Q, Snell at the inner cylinder
 * in the plane of incidence written with sines (n1 sin t1 = n2 sin t2, the refracted ray
 * in the plane of the incident ray and the normal), then the crossing of the outer
 * cylinder by bisection on the radius.
 */
static void brute_trace(const struct catacal_wall *w, const double f[3], const double q[3],
                        double out[3])
{
	double e[3], nrm[3], tang[3], ct, st, st2, ct2, d[3], lo = 0.0, hi = 10.0 * w->radius_mm;
	double tn;
	int i, it;

	for (i = 0; i < 3; i++)
		e[i] = q[i] - f[i];
	tn = sqrt(dot3(e, e));
	for (i = 0; i < 3; i++)
		e[i] /= tn;
	nrm[0] = q[0] / hypot(q[0], q[1]);
	nrm[1] = q[1] / hypot(q[0], q[1]);
	nrm[2] = 0.0;
	ct = dot3(e, nrm);
	for (i = 0; i < 3; i++)
		tang[i] = e[i] - ct * nrm[i];
	st = sqrt(dot3(tang, tang));
	st2 = st / w->index;
	ct2 = sqrt(1.0 - st2 * st2);
	for (i = 0; i < 3; i++)
		d[i] = ct2 * nrm[i] + (st > 0.0 ? st2 * tang[i] / st : 0.0);
	for (it = 0; it < 200; it++) {
		double mid = 0.5 * (lo + hi), x = q[0] + mid * d[0], y = q[1] + mid * d[1];

		if (hypot(x, y) < w->radius_mm)
			lo = mid;
		else
			hi = mid;
	}
	for (i = 0; i < 3; i++)
		out[i] = q[i] + 0.5 * (lo + hi) * d[i];
}

/* A random wall, F near the axis, P on the print at an elevation from F in [lo, hi] deg. */
static void random_case(struct catacal_rng *r, struct catacal_wall *w, double f[3],
                        double p[3], double lo_deg, double hi_deg)
{
	double a, el, h;

	w->radius_mm = catacal_rng_range(r, 15.0, 45.0);
	w->thickness_mm = catacal_rng_range(r, 0.3, 4.0);
	w->index = catacal_rng_range(r, 1.3, 1.9);
	f[0] = catacal_rng_range(r, -2.0, 2.0);
	f[1] = catacal_rng_range(r, -2.0, 2.0);
	f[2] = catacal_rng_range(r, -20.0, 20.0);
	a = catacal_rng_range(r, -M_PI, M_PI);
	el = catacal_rng_range(r, lo_deg, hi_deg) * M_PI / 180.0;
	p[0] = w->radius_mm * cos(a);
	p[1] = w->radius_mm * sin(a);
	h = hypot(p[0] - f[0], p[1] - f[1]);
	p[2] = f[2] + h * tan(el);
}

/* The solved crossing sends the refracted ray onto P (both traces), and obeys Snell. */
START_TEST(t_refract_vs_trace)
{
	struct catacal_rng r;
	double worst = 0.0, worst_lib = 0.0, worst_snell = 0.0, worst_r = 0.0;
	int n;

	catacal_rng_seed(&r, 4242);
	for (n = 0; n < 20000; n++) {
		struct catacal_wall w;
		double f[3], p[3], q[3], land[3], d[3], ea[3], eb[3], nrm[3], t[3], ta, tb;
		int i;

		random_case(&r, &w, f, p, -80.0, 60.0);
		ck_assert_int_eq(catacal_wall_refract(&w, f, p, q, NULL, NULL), CATACAL_OK);
		worst_r = fmax(worst_r, fabs(hypot(q[0], q[1]) - (w.radius_mm - w.thickness_mm)));
		brute_trace(&w, f, q, land);
		worst = fmax(worst, sqrt((land[0] - p[0]) * (land[0] - p[0]) +
		                         (land[1] - p[1]) * (land[1] - p[1]) +
		                         (land[2] - p[2]) * (land[2] - p[2])));
		for (i = 0; i < 3; i++)
			d[i] = q[i] - f[i];
		ck_assert_int_eq(catacal_wall_trace(&w, f, d, land), CATACAL_OK);
		worst_lib = fmax(worst_lib, sqrt((land[0] - p[0]) * (land[0] - p[0]) +
		                                 (land[1] - p[1]) * (land[1] - p[1]) +
		                                 (land[2] - p[2]) * (land[2] - p[2])));
		/* Snell, vector form: the tangential parts of e_air and n e_glass are equal */
		ta = sqrt(dot3(d, d));
		for (i = 0; i < 3; i++) {
			ea[i] = d[i] / ta;
			eb[i] = p[i] - q[i];
		}
		tb = sqrt(dot3(eb, eb));
		nrm[0] = q[0] / hypot(q[0], q[1]);
		nrm[1] = q[1] / hypot(q[0], q[1]);
		nrm[2] = 0.0;
		for (i = 0; i < 3; i++)
			t[i] = ea[i] - w.index * eb[i] / tb;
		ta = dot3(t, nrm);
		for (i = 0; i < 3; i++)
			t[i] -= ta * nrm[i];
		worst_snell = fmax(worst_snell, sqrt(dot3(t, t)));
	}
	printf("refract: 20000 paths, elevations -80..60 deg: landing %.2g mm (independent "
	       "trace), %.2g mm (catacal_wall_trace), Snell %.2g, radius %.2g mm\n",
	       worst, worst_lib, worst_snell, worst_r);
	ck_assert_msg(worst < 1e-9, "the refracted ray lands %g mm from P", worst);
	ck_assert_msg(worst_lib < 1e-9, "catacal_wall_trace lands %g mm from P", worst_lib);
	ck_assert_msg(worst_snell < 1e-12, "Snell's law off by %g", worst_snell);
	ck_assert(worst_r < 1e-11);
}
END_TEST

/* The forward trace inverted: P = trace(F, d) refracts back to a Q on the ray. */
START_TEST(t_trace_round_trip)
{
	struct catacal_rng r;
	double worst = 0.0;
	int n;

	catacal_rng_seed(&r, 99);
	for (n = 0; n < 5000; n++) {
		struct catacal_wall w;
		double f[3], p[3], d[3], q[3], land[3], c[3], cn;
		int i;

		random_case(&r, &w, f, p, -80.0, 60.0);
		for (i = 0; i < 3; i++)
			d[i] = p[i] - f[i]; /* any direction that goes out through the side */
		ck_assert_int_eq(catacal_wall_trace(&w, f, d, land), CATACAL_OK);
		ck_assert_double_eq_tol(hypot(land[0], land[1]), w.radius_mm, 1e-9);
		ck_assert_int_eq(catacal_wall_refract(&w, f, land, q, NULL, NULL), CATACAL_OK);
		/* Q - F parallel to d */
		for (i = 0; i < 3; i++)
			q[i] -= f[i];
		c[0] = q[1] * d[2] - q[2] * d[1];
		c[1] = q[2] * d[0] - q[0] * d[2];
		c[2] = q[0] * d[1] - q[1] * d[0];
		cn = sqrt(dot3(c, c)) / (sqrt(dot3(q, q)) * sqrt(dot3(d, d)));
		worst = fmax(worst, cn);
	}
	ck_assert_msg(worst < 1e-11, "trace then refract: direction off by %g rad", worst);
}
END_TEST

/* dQ/dF and dQ/dP against 4th-order central differences. */
START_TEST(t_refract_jacobian)
{
	static const double st[4] = {1, -1, 2, -2}, wt[4] = {8, -8, -1, 1};
	struct catacal_rng r;
	double worst = 0.0;
	int n;

	catacal_rng_seed(&r, 31337);
	for (n = 0; n < 500; n++) {
		struct catacal_wall w;
		double f[3], p[3], q[3], jf[9], jp[9];
		int v, c, i, k;

		random_case(&r, &w, f, p, -75.0, 50.0);
		ck_assert_int_eq(catacal_wall_refract(&w, f, p, q, jf, jp), CATACAL_OK);
		for (v = 0; v < 2; v++)
			for (c = 0; c < 3; c++) {
				double fd[3] = {0, 0, 0}, h = 1e-4;

				for (i = 0; i < 4; i++) {
					double ff[3], pp[3], qq[3];

					memcpy(ff, f, sizeof ff);
					memcpy(pp, p, sizeof pp);
					(v == 0 ? ff : pp)[c] += st[i] * h;
					ck_assert_int_eq(catacal_wall_refract(&w, ff, pp, qq, NULL, NULL),
					                 CATACAL_OK);
					for (k = 0; k < 3; k++)
						fd[k] += wt[i] * qq[k] / (12 * h);
				}
				for (k = 0; k < 3; k++) {
					double an = (v == 0 ? jf : jp)[3 * k + c];

					worst = fmax(worst, fabs(fd[k] - an));
				}
			}
	}
	printf("refract: dQ/dF, dQ/dP against finite differences: worst %.2g\n", worst);
	ck_assert_msg(worst < 1e-7, "wall Jacobian off by %g", worst);
}
END_TEST

static void random_model(struct catacal_rng *r, struct catacal_model *m)
{
	catacal_model_default(m);
	m->u0 = catacal_rng_range(r, 150.0, 500.0);
	m->v0 = catacal_rng_range(r, 150.0, 500.0);
	m->k = catacal_rng_range(r, 2.5, 10.0);
	m->alpha = catacal_rng_range(r, 150.0, 900.0);
	m->dx = catacal_rng_range(r, -1.5, 1.5);
	m->dy = catacal_rng_range(r, -1.5, 1.5);
	m->dz = catacal_rng_range(r, -8.0, 3.0);
	m->psi = catacal_rng_range(r, -M_PI, M_PI);
	m->aspect = catacal_rng_range(r, 0.9, 1.1);
	m->tilt_x = catacal_rng_range(r, -0.05, 0.05);
	m->tilt_y = catacal_rng_range(r, -0.05, 0.05);
}

/*
 * d(u, v)/d(11 parameters) and d(u, v)/d(pw) of catacal_pattern_project_jacobian(), with
 * and without a wall, against 4th-order central differences of catacal_pattern_project().
 */
START_TEST(t_project_jacobian)
{
	static const double st[4] = {1, -1, 2, -2}, wt[4] = {8, -8, -1, 1};
	static const double scale[NE] = {1, 1, 0.01, 1, 0.01, 0.01, 0.01, 1e-4, 1e-4, 1e-4, 1e-4};
	struct catacal_rng r;
	double worst_p = 0.0, worst_x = 0.0;
	int n, checked = 0;

	catacal_rng_seed(&r, 2718);
	for (n = 0; n < 600; n++) {
		struct catacal_model m;
		struct catacal_wall w;
		const struct catacal_wall *wp = n % 3 == 0 ? NULL : &w;
		double pw[3], px[2], jp[2 * NE], jx[6], a = catacal_rng_range(&r, -M_PI, M_PI);
		int c, i, k;

		random_model(&r, &m);
		w.radius_mm = 27.5;
		w.thickness_mm = catacal_rng_range(&r, 0.5, 3.0);
		w.index = 1.5;
		pw[0] = 27.5 * cos(a);
		pw[1] = 27.5 * sin(a);
		pw[2] = catacal_rng_range(&r, -45.0, 0.0);
		if (catacal_pattern_project_jacobian(&m, wp, pw, px, jp, jx) != CATACAL_OK)
			continue;
		checked++;
		for (c = 0; c < NE; c++) {
			double fd[2] = {0, 0}, h = scale[c];

			for (i = 0; i < 4; i++) {
				double p[NE], q[2];
				struct catacal_model mm = m;

				catacal_model_get_params_ext(&m, p);
				p[c] += st[i] * h;
				catacal_model_set_params_ext(&mm, p);
				ck_assert_int_eq(catacal_pattern_project(&mm, wp, pw, q), CATACAL_OK);
				for (k = 0; k < 2; k++)
					fd[k] += wt[i] * q[k] / (12 * h);
			}
			for (k = 0; k < 2; k++)
				worst_p = fmax(worst_p, fabs(fd[k] - jp[k * NE + c]) /
				                            fmax(fabs(fd[k]), 1.0));
		}
		for (c = 0; c < 3; c++) {
			double fd[2] = {0, 0}, h = 1e-3;

			for (i = 0; i < 4; i++) {
				double p[3], q[2];

				memcpy(p, pw, sizeof p);
				p[c] += st[i] * h;
				ck_assert_int_eq(catacal_pattern_project(&m, wp, p, q), CATACAL_OK);
				for (k = 0; k < 2; k++)
					fd[k] += wt[i] * q[k] / (12 * h);
			}
			for (k = 0; k < 2; k++)
				worst_x = fmax(worst_x, fabs(fd[k] - jx[3 * k + c]) / fmax(fabs(fd[k]), 1.0));
		}
	}
	printf("pattern projection Jacobians (%d points, tilts, aspect, walls): worst %.2g "
	       "(parameters), %.2g (point)\n",
	       checked, worst_p, worst_x);
	ck_assert_int_gt(checked, 500);
	ck_assert_msg(worst_p < 1e-6, "parameter Jacobian off by %g", worst_p);
	ck_assert_msg(worst_x < 1e-6, "point Jacobian off by %g", worst_x);
}
END_TEST

/*
 * Tilted frames: world_to_mirror and mirror_to_world are inverse, the pattern's axis points
 * along the documented direction in R_c, and back-projection through R_w (the renderer's
 * path) returns the ray towards the projected point.
 */
START_TEST(t_tilt_frames)
{
	struct catacal_rng r;
	double worst_inv = 0.0, worst_ray = 0.0, worst_axis = 0.0;
	int n;

	catacal_rng_seed(&r, 5150);
	for (n = 0; n < 2000; n++) {
		struct catacal_model m;
		double pw[3], pc[3], back[3], px[2], ray[3], d[3], ez[3] = {0, 0, 1}, ax[3], dn, c[3];
		double a = catacal_rng_range(&r, -M_PI, M_PI);
		int i;

		random_model(&r, &m);
		pw[0] = 27.5 * cos(a);
		pw[1] = 27.5 * sin(a);
		pw[2] = catacal_rng_range(&r, -45.0, 0.0);
		catacal_model_world_to_mirror(&m, pw, pc);
		catacal_model_mirror_to_world(&m, pc, back);
		for (i = 0; i < 3; i++)
			worst_inv = fmax(worst_inv, fabs(back[i] - pw[i]));
		/* the axis: R_w's Z in R_c is (-cos tx sin ty, sin tx, cos tx cos ty) */
		catacal_model_dir_to_world(&m, ez, ax); /* R_c's Z in R_w, the inverse direction */
		{
			double zc[3] = {-cos(m.tilt_x) * sin(m.tilt_y), sin(m.tilt_x),
			                cos(m.tilt_x) * cos(m.tilt_y)}, w[3];

			catacal_model_dir_to_world(&m, zc, w);
			worst_axis = fmax(worst_axis, fabs(w[0]) + fabs(w[1]) + fabs(w[2] - 1.0));
		}
		(void)ax;
		if (catacal_model_project(&m, pw, px) != CATACAL_OK)
			continue;
		ck_assert_int_eq(catacal_model_backproject_world(&m, px[0], px[1], ray), CATACAL_OK);
		for (i = 0; i < 3; i++)
			d[i] = pw[i] - (i == 0 ? m.dx : i == 1 ? m.dy : m.dz);
		dn = sqrt(dot3(d, d));
		c[0] = (ray[1] * d[2] - ray[2] * d[1]) / dn;
		c[1] = (ray[2] * d[0] - ray[0] * d[2]) / dn;
		c[2] = (ray[0] * d[1] - ray[1] * d[0]) / dn;
		ck_assert(dot3(ray, d) > 0.0);
		worst_ray = fmax(worst_ray, sqrt(dot3(c, c)));
	}
	ck_assert_msg(worst_inv < 1e-12, "tilted frames not inverse: %g mm", worst_inv);
	ck_assert_msg(worst_axis < 1e-14, "pattern axis off by %g", worst_axis);
	ck_assert_msg(worst_ray < 1e-10, "back-projection misses the point by %g rad", worst_ray);
	{
		struct catacal_model m;
		double pw[3] = {27.5, 0, -10}, px[2];

		catacal_model_default(&m);
		m.tilt_x = NAN;
		ck_assert_int_eq(catacal_model_project(&m, pw, px), CATACAL_E_MODEL_NONFINITE);
		m.tilt_x = 2.0;
		ck_assert_int_eq(catacal_model_project(&m, pw, px), CATACAL_E_MODEL_TILT);
	}
}
END_TEST

/* Without a wall (NULL or thickness 0) the projection is the model's, bit for bit. */
START_TEST(t_no_wall_is_model)
{
	struct catacal_model m;
	struct catacal_wall w;
	struct catacal_pattern pat;
	double pw[3], a[2], b[2], c[2], ja[16], jb[2 * NE];
	int j, i, k;

	catacal_model_default(&m);
	catacal_pattern_default(&pat);
	catacal_pattern_wall(&pat, &w);
	ck_assert_double_eq(w.thickness_mm, 0.0);
	ck_assert_double_eq(w.radius_mm, 27.5);
	for (j = 0; j < 17; j++)
		for (i = 0; i < 5; i++) {
			ck_assert_int_eq(catacal_pattern_point(&pat, j, i, pw), CATACAL_OK);
			ck_assert_int_eq(catacal_model_project(&m, pw, a), CATACAL_OK);
			ck_assert_int_eq(catacal_pattern_project(&m, &w, pw, b), CATACAL_OK);
			ck_assert_int_eq(catacal_pattern_project(&m, NULL, pw, c), CATACAL_OK);
			ck_assert(a[0] == b[0] && a[1] == b[1] && a[0] == c[0] && a[1] == c[1]);
			ck_assert_int_eq(catacal_model_project_jacobian(&m, pw, NULL, ja, NULL),
			                 CATACAL_OK);
			ck_assert_int_eq(catacal_pattern_project_jacobian(&m, &w, pw, NULL, jb, NULL),
			                 CATACAL_OK);
			for (k = 0; k < 8; k++)
				ck_assert(ja[k] == jb[k] && ja[8 + k] == jb[NE + k]);
		}
}
END_TEST

/* A wall moves the crossings by pixels; the inner print face sits wall_mm further in. */
START_TEST(t_pattern_wall_keys)
{
	struct catacal_pattern pat;
	struct catacal_wall w;
	struct catacal_model m;
	double pw[3], a[2], b[2];

	catacal_pattern_default(&pat);
	pat.wall_mm = 2.0;
	ck_assert_int_eq(catacal_pattern_check(&pat), CATACAL_OK);
	catacal_pattern_wall(&pat, &w);
	ck_assert_double_eq(w.thickness_mm, 2.0);
	ck_assert_double_eq(w.index, 1.5);
	ck_assert_int_eq(catacal_pattern_point(&pat, 3, 2, pw), CATACAL_OK);
	ck_assert_double_eq_tol(hypot(pw[0], pw[1]), 27.5, 1e-12);
	catacal_model_default(&m);
	ck_assert_int_eq(catacal_model_project(&m, pw, a), CATACAL_OK);
	ck_assert_int_eq(catacal_pattern_project(&m, &w, pw, b), CATACAL_OK);
	/* 320x240: the wall pulls the point towards the axis by a visible amount */
	ck_assert(hypot(a[0] - b[0], a[1] - b[1]) > 0.3);
	pat.print_face = CATACAL_PRINT_INNER;
	catacal_pattern_wall(&pat, &w);
	ck_assert_double_eq(w.thickness_mm, 0.0);
	ck_assert_double_eq(w.radius_mm, 25.5);
	ck_assert_int_eq(catacal_pattern_point(&pat, 3, 2, pw), CATACAL_OK);
	ck_assert_double_eq_tol(hypot(pw[0], pw[1]), 25.5, 1e-12);
	pat.wall_mm = 27.5;
	ck_assert_int_eq(catacal_pattern_check(&pat), CATACAL_E_PATTERN);
	pat.wall_mm = -1.0;
	ck_assert_int_eq(catacal_pattern_check(&pat), CATACAL_E_PATTERN);
	pat.wall_mm = 1.0;
	pat.wall_index = 0.9;
	ck_assert_int_eq(catacal_pattern_check(&pat), CATACAL_E_PATTERN);
	pat.wall_index = 1.5;
	pat.print_face = 7;
	ck_assert_int_eq(catacal_pattern_check(&pat), CATACAL_E_PATTERN);
}
END_TEST

/* The pattern file's wall keys: round trip, defaults, errors with the line. */
START_TEST(t_pattern_file)
{
	static const char head[] = "catacal_pattern = 1\ndiameter_mm = 60\nvertical_lines = 17\n"
	                           "horizontal_lines = 6\nspacing_mm = 10\nline_width_mm = 1\n";
	struct catacal_pattern p, q;
	struct catacal_diag d;
	char text[512];

	catacal_pattern_default(&p);
	p.wall_mm = 2.5;
	p.wall_index = 1.47;
	p.print_face = CATACAL_PRINT_INNER;
	ck_assert_int_eq(catacal_pattern_write(tu_tmp("a.pattern"), &p, &d), CATACAL_OK);
	ck_assert_int_eq(catacal_pattern_read(tu_tmp("a.pattern"), &q, &d), CATACAL_OK);
	ck_assert_mem_eq(&p, &q, sizeof p);
	/* without the keys: no wall */
	ck_assert_int_eq(catacal_pattern_parse(head, "h", &q, &d), CATACAL_OK);
	ck_assert_double_eq(q.wall_mm, 0.0);
	ck_assert_double_eq(q.wall_index, 1.5);
	ck_assert_int_eq(q.print_face, CATACAL_PRINT_OUTER);
	snprintf(text, sizeof text, "%swall_mm = 3\nprint_face = outer\n", head);
	ck_assert_int_eq(catacal_pattern_parse(text, "h", &q, &d), CATACAL_OK);
	ck_assert_double_eq(q.wall_mm, 3.0);
	snprintf(text, sizeof text, "%swall_mm = 3\nprint_face = sideways\n", head);
	ck_assert_int_eq(catacal_pattern_parse(text, "h", &q, &d), CATACAL_E_RANGE);
	ck_assert_msg(strstr(d.msg, "h:8") && strstr(d.msg, "print_face"), "%s", d.msg);
	snprintf(text, sizeof text, "%swall_mm = 31\n", head);
	ck_assert_int_eq(catacal_pattern_parse(text, "h", &q, &d), CATACAL_E_PATTERN);
	ck_assert_msg(strstr(d.msg, "h:7") && strstr(d.msg, "wall_mm"), "%s", d.msg);
	snprintf(text, sizeof text, "%swall_index = 0.8\n", head);
	ck_assert_int_eq(catacal_pattern_parse(text, "h", &q, &d), CATACAL_E_PATTERN);
}
END_TEST

START_TEST(t_invalid)
{
	struct catacal_wall w = {27.5, 2.0, 1.5};
	double f[3] = {0.1, 0.2, -3.0}, p[3] = {27.5, 0.0, -10.0}, q[3], d[3] = {1, 0, 0};

	ck_assert_int_eq(catacal_wall_refract(&w, f, p, q, NULL, NULL), CATACAL_OK);
	f[0] = 26.0; /* F beyond the inner face */
	ck_assert_int_eq(catacal_wall_refract(&w, f, p, q, NULL, NULL), CATACAL_E_WALL_INSIDE);
	ck_assert_int_eq(catacal_wall_trace(&w, f, d, q), CATACAL_E_WALL_INSIDE);
	ck_assert(q[0] == 0.0 && q[1] == 0.0 && q[2] == 0.0);
	f[0] = 0.1;
	p[0] = 20.0; /* P inside the inner face */
	ck_assert_int_eq(catacal_wall_refract(&w, f, p, q, NULL, NULL), CATACAL_E_WALL_INSIDE);
	p[0] = NAN;
	ck_assert_int_eq(catacal_wall_refract(&w, f, p, q, NULL, NULL), CATACAL_E_POINT_NONFINITE);
	p[0] = 27.5;
	d[0] = 0.0;
	d[2] = 1.0; /* vertical: never reaches the wall */
	ck_assert_int_eq(catacal_wall_trace(&w, f, d, q), CATACAL_E_WALL_NO_PATH);
	w.thickness_mm = 27.5;
	ck_assert_int_eq(catacal_wall_check(&w), CATACAL_E_WALL);
	ck_assert_int_eq(catacal_wall_refract(&w, f, p, q, NULL, NULL), CATACAL_E_WALL);
	w.thickness_mm = 2.0;
	w.index = 0.5;
	ck_assert_int_eq(catacal_wall_check(&w), CATACAL_E_WALL);
	w.index = NAN;
	ck_assert_int_eq(catacal_wall_check(&w), CATACAL_E_WALL);
	ck_assert_int_eq(catacal_wall_check(NULL), CATACAL_E_INVAL);
	ck_assert_str_ne(catacal_strerror(CATACAL_E_WALL_NO_PATH), catacal_strerror(CATACAL_E_WALL));
}
END_TEST

/*
 * The chain on exact correspondences seen through a 2 mm wall at 640x480: with the wall
 * given it recovers the truth; without it k, alpha and dz are biased (the figure).
 */
START_TEST(t_calib_through_wall)
{
	struct catacal_pattern pat;
	struct catacal_wall w;
	struct catacal_model truth, m;
	struct catacal_calib_options o;
	struct catacal_calib_report rep;
	struct catacal_point pts[85];
	int j, i, n = 0;

	catacal_pattern_default(&pat);
	pat.wall_mm = 2.0;
	catacal_pattern_wall(&pat, &w);
	catacal_model_default(&truth);
	truth.u0 = 319.68;
	truth.v0 = 235.86;
	truth.alpha = 391.44;
	for (j = 0; j < 17; j++)
		for (i = 0; i < 5; i++) {
			pts[n].line = j;
			pts[n].circle = i;
			catacal_pattern_point(&pat, j, i, pts[n].pw);
			ck_assert_int_eq(catacal_pattern_project(&truth, &w, pts[n].pw, pts[n].px),
			                 CATACAL_OK);
			n++;
		}
	catacal_calib_options_default(&o);
	catacal_model_default(&m);
	ck_assert_int_eq(catacal_calib_solve(pts, n, &o, &m, &rep, NULL), CATACAL_OK);
	printf("2 mm wall, not modelled: k %+.2f %%, alpha %+.2f %%, dz %+.3f mm, rms %.3f px\n",
	       100 * (m.k / truth.k - 1), 100 * (m.alpha / truth.alpha - 1), m.dz - truth.dz,
	       rep.lm.rms_px);
	ck_assert(fabs(m.alpha / truth.alpha - 1) > 0.03);
	o.solve.wall = w;
	catacal_model_default(&m);
	ck_assert_int_eq(catacal_calib_solve(pts, n, &o, &m, &rep, NULL), CATACAL_OK);
	printf("2 mm wall, modelled: k %+.2g %%, alpha %+.2g %%, dz %+.2g mm, rms %.2g px\n",
	       100 * (m.k / truth.k - 1), 100 * (m.alpha / truth.alpha - 1), m.dz - truth.dz,
	       rep.lm.rms_px);
	ck_assert_double_eq_tol(m.k, truth.k, 1e-7);
	ck_assert_double_eq_tol(m.alpha, truth.alpha, 1e-5);
	ck_assert_double_eq_tol(m.dz, truth.dz, 1e-7);
	ck_assert_double_eq_tol(m.u0, truth.u0, 1e-7);
	ck_assert(rep.lm.rms_px < 1e-8);
}
END_TEST

/*
 * catacal-calib takes the wall from the pattern file: the truth of a render through a
 * 2 mm wall calibrates to the truth with the wall's pattern file, and is biased without.
 */
START_TEST(t_tool_wall)
{
	struct catacal_pattern pat;
	struct catacal_model m;
	struct catacal_render_options ro;
	struct catacal_truth t;
	struct catacal_params got;
	struct catacal_diag d;
	char *out = NULL;
	int rc;

	catacal_pattern_default(&pat);
	pat.wall_mm = 2.0;
	catacal_model_default(&m);
	m.u0 = 319.68;
	m.v0 = 235.86;
	m.alpha = 391.44;
	catacal_render_options_default(&ro);
	ck_assert_int_eq(catacal_truth_make(&m, &pat, &ro, &t, &d), CATACAL_OK);
	ck_assert_int_eq(catacal_truth_write(tu_tmp("w.truth"), &t, &d), CATACAL_OK);
	catacal_truth_free(&t);
	ck_assert_int_eq(catacal_pattern_write(tu_tmp("w.pattern"), &pat, &d), CATACAL_OK);
	rc = tu_run(&out, "%s/bin/catacal-calib --truth %s --pattern %s -o %s --no-jackknife "
	            "--crossval 15,0", BUILD_DIR, tu_tmp("w.truth"), tu_tmp("w.pattern"),
	            tu_tmp("w.params"));
	ck_assert_msg(rc == 0, "catacal-calib failed: %s", out);
	ck_assert_msg(strstr(out, "glass wall of 2 mm") != NULL, "report: %s", out);
	free(out);
	ck_assert_int_eq(catacal_params_read(tu_tmp("w.params"), &got, &d), CATACAL_OK);
	ck_assert_double_eq_tol(got.model.k, m.k, 1e-6);
	ck_assert_double_eq_tol(got.model.alpha, m.alpha, 1e-4);
	ck_assert_double_eq_tol(got.model.dz, m.dz, 1e-6);
	ck_assert(got.residual_rms_px < 1e-6);
	/* the same crossings with the plain pattern: biased, with a small residual */
	pat.wall_mm = 0.0;
	ck_assert_int_eq(catacal_pattern_write(tu_tmp("p.pattern"), &pat, &d), CATACAL_OK);
	rc = tu_run(&out, "%s/bin/catacal-calib --truth %s --pattern %s -o %s --no-jackknife "
	            "--crossval 15,0", BUILD_DIR, tu_tmp("w.truth"), tu_tmp("p.pattern"),
	            tu_tmp("p.params"));
	free(out);
	/* the truth file's own pattern has the wall: a different pattern is refused or biased */
	if (rc == 0) {
		ck_assert_int_eq(catacal_params_read(tu_tmp("p.params"), &got, &d), CATACAL_OK);
		ck_assert(fabs(got.model.alpha / m.alpha - 1.0) > 0.05);
	}
}
END_TEST

/*
 * The acceptance sees the points through the wall too: a detected render through a 2 mm
 * wall is accepted with the wall's pattern file (it was refused as a poor fit, 228 times
 * the noise, when the fit test compared the paper's points instead of their wall
 * crossings), and refused with the plain pattern, whose model cannot explain it.
 */
START_TEST(t_tool_wall_accepted)
{
	struct catacal_pattern pat;
	struct catacal_diag d;
	char *out = NULL;
	int rc;

	catacal_pattern_default(&pat);
	pat.wall_mm = 2.0;
	ck_assert_int_eq(catacal_pattern_write(tu_tmp("wa.pattern"), &pat, &d), CATACAL_OK);
	pat.wall_mm = 0.0;
	ck_assert_int_eq(catacal_pattern_write(tu_tmp("pa.pattern"), &pat, &d), CATACAL_OK);
	rc = tu_run(&out, "%s/bin/catacal-render -p %s --size 640x480 --centre 319.68,235.86 "
	            "--alpha 391.44 --noise 2 --blur 0.7 -o %s", BUILD_DIR, tu_tmp("wa.pattern"),
	            tu_tmp("wa.pgm"));
	ck_assert_msg(rc == 0, "catacal-render failed: %s", out);
	free(out);
	rc = tu_run(&out, "%s/bin/catacal-calib %s -p %s -o %s -q --no-jackknife", BUILD_DIR,
	            tu_tmp("wa.pgm"), tu_tmp("wa.pattern"), tu_tmp("wa.params"));
	ck_assert_msg(rc == 0, "with the wall's pattern: exit %d: %s", rc, out);
	free(out);
	rc = tu_run(&out, "%s/bin/catacal-calib %s -p %s -o %s -q --no-jackknife", BUILD_DIR,
	            tu_tmp("wa.pgm"), tu_tmp("pa.pattern"), tu_tmp("pa.params"));
	ck_assert_msg(rc == 6 && strstr(out, "poor fit"),
	              "without the wall: exit %d, expected 6 (poor fit): %s", rc, out);
	free(out);
}
END_TEST

Suite *catacal_suite_refract(void);
Suite *catacal_suite_refract(void)
{
	Suite *s = suite_create("refract");
	TCase *tc = tu_tcase("wall", 60);

	tcase_add_test(tc, t_refract_vs_trace);
	tcase_add_test(tc, t_trace_round_trip);
	tcase_add_test(tc, t_refract_jacobian);
	tcase_add_test(tc, t_project_jacobian);
	tcase_add_test(tc, t_tilt_frames);
	tcase_add_test(tc, t_no_wall_is_model);
	tcase_add_test(tc, t_pattern_wall_keys);
	tcase_add_test(tc, t_pattern_file);
	tcase_add_test(tc, t_invalid);
	tcase_add_test(tc, t_calib_through_wall);
	tcase_add_test(tc, t_tool_wall_accepted);
	suite_add_tcase(s, tc);
	tc = tu_tcase("tool", 60);
	tcase_add_test(tc, t_tool_wall);
	suite_add_tcase(s, tc);
	return s;
}
