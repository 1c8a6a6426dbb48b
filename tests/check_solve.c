/*
 * The core solvers (catacal/solve.h): exact recovery from exact correspondences, every
 * degeneracy with its code, psi against psi + pi, the closed-form alpha and the (dz, k)
 * penalty, the joint refinement, its covariance against Monte Carlo and the Cramer-Rao
 * bound of the reference data, Huber weights, the pixel aspect ratio.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "catacal/solve.h"
#include "synth.h"
#include "testutil.h"

#define NP CATACAL_NPARAMS

static const char *const pname[NP] = {"u0", "v0", "k", "alpha", "dx", "dy", "dz", "psi"};

static double wrap(double a)
{
	return remainder(a, 2.0 * M_PI);
}

/* Largest relative error of the 8 parameters (psi compared modulo 2 pi). */
static double worst_rel(const struct catacal_model *truth, const struct catacal_model *e,
                        int *which)
{
	double p[NP], q[NP], worst = 0.0;
	int i;

	catacal_model_get_params(truth, p);
	catacal_model_get_params(e, q);
	q[CATACAL_P_PSI] = p[CATACAL_P_PSI] + wrap(q[CATACAL_P_PSI] - p[CATACAL_P_PSI]);
	for (i = 0; i < NP; i++) {
		double rel = fabs(q[i] - p[i]) / fabs(p[i]);

		if (rel > worst) {
			worst = rel;
			if (which)
				*which = i;
		}
	}
	return worst;
}

START_TEST(t_options)
{
	struct catacal_solve_options o, bad;
	int i;

	catacal_solve_options_default(&o);
	ck_assert_int_eq(catacal_solve_options_check(&o), CATACAL_OK);
	ck_assert_int_eq(catacal_solve_options_check(NULL), CATACAL_E_INVAL);
	ck_assert_uint_eq(catacal_solve_workspace_bytes(&o), 500 * 32);
	for (i = 0; i < 9; i++) {
		bad = o;
		switch (i) {
		case 0: bad.min_sin = -0.1; break;
		case 1: bad.min_sin = 1.0; break;
		case 2: bad.triplets = 0; break;
		case 3: bad.triplets = CATACAL_SOLVE_MAX_TRIPLETS + 1; break;
		case 4: bad.reject_mad = 0.0; break;
		case 5: bad.lm_max_iter = 0; break;
		case 6: bad.lm_ftol = NAN; break;
		case 7: bad.lm_xtol = -1.0; break;
		case 8: bad.huber_px = -0.5; break;
		}
		ck_assert_msg(catacal_solve_options_check(&bad) == CATACAL_E_INVAL, "case %d", i);
		ck_assert_uint_eq(catacal_solve_workspace_bytes(&bad), 0);
	}
	for (i = CATACAL_SOLVE_STOP_NONE; i <= CATACAL_SOLVE_STOP_MAXITER; i++) {
		int j;

		for (j = 0; j < i; j++)
			ck_assert_str_ne(catacal_solve_stop_string(i), catacal_solve_stop_string(j));
	}
}
END_TEST

START_TEST(t_check_points)
{
	struct catacal_model m;
	struct catacal_point pts[85], bad[85];
	int n = synth_paper(0.0, NULL, &m, pts), lines = 0, circles = 0, i;

	ck_assert_int_eq(n, 85);
	ck_assert_int_eq(catacal_solve_check_points(pts, n, &lines, &circles), CATACAL_OK);
	ck_assert_int_eq(lines, 17);
	ck_assert_int_eq(circles, 5);
	ck_assert_int_eq(catacal_solve_check_points(NULL, n, NULL, NULL), CATACAL_E_INVAL);
	ck_assert_int_eq(catacal_solve_check_points(pts, 4, NULL, NULL), CATACAL_E_SOLVE_FEW_POINTS);
	/* the first 10 points are lines 0 and 1 only */
	ck_assert_int_eq(catacal_solve_check_points(pts, 10, &lines, NULL), CATACAL_E_SOLVE_FEW_LINES);
	ck_assert_int_eq(lines, 2);
	memcpy(bad, pts, sizeof pts);
	bad[7].px[1] = NAN;
	ck_assert_int_eq(catacal_solve_check_points(bad, n, NULL, NULL), CATACAL_E_NONFINITE);
	memcpy(bad, pts, sizeof pts);
	bad[3].pw[2] = INFINITY;
	ck_assert_int_eq(catacal_solve_check_points(bad, n, NULL, NULL), CATACAL_E_NONFINITE);
	for (i = 0; i < 4; i++) {
		memcpy(bad, pts, sizeof pts);
		if (i == 0)
			bad[5].line = -1;
		else if (i == 1)
			bad[5].line = CATACAL_PATTERN_MAX_VLINES;
		else if (i == 2)
			bad[5].circle = -3;
		else
			bad[5].circle = CATACAL_PATTERN_MAX_HLINES;
		ck_assert_int_eq(catacal_solve_check_points(bad, n, NULL, NULL), CATACAL_E_INVAL);
	}
}
END_TEST

/* Centre, psi and Delta from exact correspondences of random models. */
START_TEST(t_exact_steps)
{
	struct catacal_rng r;
	struct catacal_solve_options o;
	static struct catacal_point pts[33 * 6];
	double ws[4 * 500], worst_c = 0.0, worst_psi = 0.0, worst_d = 0.0, worst_t = 0.0;
	double worst_a = 0.0;
	int t;

	catacal_rng_seed(&r, 11);
	catacal_solve_options_default(&o);
	for (t = 0; t < 300; t++) {
		struct catacal_model m, e;
		struct catacal_psi_report pr;
		double c[2], alpha, cost;
		int n, lines = 3 + (int)catacal_rng_below(&r, 30);

		synth_random_model(&r, &m);
		n = synth_points(&m, lines, 6, 0.0, NULL, pts);
		ck_assert_int_ge(n, 9);
		ck_assert_int_eq(catacal_solve_centre(pts, n, c), CATACAL_OK);
		worst_c = fmax(worst_c, fmax(fabs(c[0] - m.u0), fabs(c[1] - m.v0)));

		e = m;
		e.psi = e.dx = e.dy = 0.0;
		ck_assert_int_eq(catacal_solve_psi_delta(pts, n, &e, &pr), CATACAL_OK);
		ck_assert_int_eq(pr.votes_negative, 0);
		ck_assert_int_eq(pr.votes_positive, n);
		ck_assert(pr.sv_ratio < 1e-10);
		worst_psi = fmax(worst_psi, fabs(wrap(e.psi - m.psi)));
		worst_d = fmax(worst_d, fmax(fabs(e.dx - m.dx), fabs(e.dy - m.dy)));

		e = m;
		e.psi = e.dx = e.dy = 0.0;
		ck_assert_int_eq(catacal_solve_psi_delta_triplets(pts, n, &e, &o, ws, sizeof ws, &pr),
		                 CATACAL_OK);
		ck_assert_int_gt(pr.triplets_used, 0);
		ck_assert_int_eq(pr.triplets_used + pr.triplets_rejected + pr.triplets_degenerate,
		                 pr.triplets_drawn);
		worst_t = fmax(worst_t, fabs(wrap(e.psi - m.psi)));
		worst_t = fmax(worst_t, fmax(fabs(e.dx - m.dx), fabs(e.dy - m.dy)));

		ck_assert_int_eq(catacal_solve_alpha(pts, n, &m, &alpha, &cost), CATACAL_OK);
		worst_a = fmax(worst_a, fabs(alpha - m.alpha) / m.alpha);
		ck_assert(cost < 1e-18 * n * m.alpha * m.alpha);
	}
	printf("exact steps: centre %.2g px, linear psi %.2g rad / Delta %.2g mm, triplets %.2g, "
	       "alpha %.2g relative\n",
	       worst_c, worst_psi, worst_d, worst_t, worst_a);
	ck_assert(worst_c < 1e-9);
	ck_assert(worst_psi < 1e-11);
	ck_assert(worst_d < 1e-9);
	ck_assert(worst_t < 1e-9);
	ck_assert(worst_a < 1e-12);
}
END_TEST

START_TEST(t_degenerate)
{
	struct catacal_model m, e;
	struct catacal_point pts[85], one[85];
	struct catacal_solve_options o;
	struct catacal_solve_report rep;
	double ws[4 * 500], c[2];
	int n = synth_paper(0.0, NULL, &m, pts), i, k = 0;

	catacal_solve_options_default(&o);
	/* two vertical lines (points 0..9) */
	e = m;
	ck_assert_int_eq(catacal_solve_psi_delta(pts, 10, &e, NULL), CATACAL_E_SOLVE_FEW_LINES);
	ck_assert_int_eq(catacal_solve_psi_delta_triplets(pts, 10, &e, &o, ws, sizeof ws, NULL),
	                 CATACAL_E_SOLVE_FEW_LINES);
	ck_assert_int_eq(catacal_solve_refine(pts, 10, &e, &o, &rep), CATACAL_E_SOLVE_FEW_LINES);
	ck_assert_int_eq(catacal_solve_centre(pts, 10, c), CATACAL_E_SOLVE_FEW_LINES);
	ck_assert_int_eq(memcmp(&e, &m, sizeof e), 0); /* untouched on failure */

	/* one point per line: no line has a direction, the centre is undefined */
	for (i = 0; i < n; i += 5)
		one[k++] = pts[i];
	ck_assert_int_eq(catacal_solve_centre(one, k, c), CATACAL_E_SOLVE_DEGENERATE);

	/* two heights (circles 0 and 1): k, alpha, dz cannot be separated */
	k = 0;
	for (i = 0; i < n; i++)
		if (pts[i].circle < 2)
			one[k++] = pts[i];
	ck_assert_int_eq(catacal_solve_refine(one, k, &e, &o, &rep), CATACAL_E_SOLVE_FEW_CIRCLES);

	/* every pixel at the centre: no direction at all */
	memcpy(one, pts, sizeof pts);
	for (i = 0; i < n; i++) {
		one[i].px[0] = m.u0;
		one[i].px[1] = m.v0;
	}
	ck_assert_int_eq(catacal_solve_psi_delta(one, n, &e, NULL), CATACAL_E_SOLVE_DEGENERATE);

	/* triplets: every pair rejected as too close (|D| ~ 0) */
	o.min_sin = 0.999;
	ck_assert_int_eq(catacal_solve_psi_delta_triplets(pts, n, &e, &o, ws, sizeof ws, NULL),
	                 CATACAL_E_SOLVE_DEGENERATE);
	o.min_sin = 0.05;
	ck_assert_int_eq(catacal_solve_psi_delta_triplets(pts, n, &e, &o, ws, sizeof ws - 8, NULL),
	                 CATACAL_E_BUFFER);
	ck_assert_int_eq(catacal_solve_psi_delta_triplets(pts, n, &e, &o, NULL, sizeof ws, NULL),
	                 CATACAL_E_BUFFER);

	/* invalid aspect */
	e = m;
	e.aspect = 0.0;
	ck_assert_int_eq(catacal_solve_psi_delta(pts, n, &e, NULL), CATACAL_E_MODEL_ASPECT);
}
END_TEST

/*
 * psi vs psi + pi: the lambda > 0 majority picks the right one near +-pi, and an image
 * rotated by 180 degrees about the centre gives psi + pi (DESIGN.md 2).
 */
START_TEST(t_psi_pi)
{
	static const double psis[] = {3.1, -3.1, M_PI - 1e-6, 1e-3, -1.6, 1.6};
	struct catacal_solve_options o;
	double ws[4 * 500];
	size_t i;

	catacal_solve_options_default(&o);
	for (i = 0; i < sizeof psis / sizeof psis[0]; i++) {
		struct catacal_model m, e;
		struct catacal_point pts[85];
		struct catacal_psi_report pr;
		int n, j, method;

		catacal_model_default(&m);
		m.psi = psis[i];
		n = synth_points(&m, 17, 5, 0.0, NULL, pts);
		for (method = 0; method < 2; method++) {
			e = m;
			e.psi = 0.0;
			ck_assert_int_eq(method ? catacal_solve_psi_delta_triplets(pts, n, &e, &o, ws,
			                                                           sizeof ws, &pr)
			                        : catacal_solve_psi_delta(pts, n, &e, &pr),
			                 CATACAL_OK);
			ck_assert_msg(fabs(wrap(e.psi - m.psi)) < 1e-10, "psi %g: got %g (method %d)",
			              m.psi, e.psi, method);
			ck_assert(e.psi >= -M_PI && e.psi < M_PI);
			ck_assert_int_eq(pr.votes_negative, 0);
		}
		/* rotate every pixel by 180 degrees about the centre */
		for (j = 0; j < n; j++) {
			pts[j].px[0] = 2.0 * m.u0 - pts[j].px[0];
			pts[j].px[1] = 2.0 * m.v0 - pts[j].px[1];
		}
		e = m;
		ck_assert_int_eq(catacal_solve_psi_delta(pts, n, &e, &pr), CATACAL_OK);
		ck_assert_msg(fabs(wrap(e.psi - m.psi - M_PI)) < 1e-10, "rotated: %g", e.psi);
		ck_assert(fabs(e.dx - m.dx) < 1e-9 && fabs(e.dy - m.dy) < 1e-9);
		ck_assert_int_eq(pr.votes_negative, 0);
	}
}
END_TEST

START_TEST(t_alpha_and_penalty)
{
	struct catacal_model m, e;
	struct catacal_point pts[85];
	double alpha, cost, prev = 0.0, c;
	int n = synth_paper(0.0, NULL, &m, pts), i;

	/* cost at the truth is 0 and its alpha is the truth's */
	c = catacal_solve_dzk_cost(pts, n, &m, m.dz, m.k, &alpha);
	ck_assert(c < 1e-20);
	ck_assert_double_eq_tol(alpha, m.alpha, 1e-10);
	/* elsewhere it is positive, and the closed-form alpha beats its neighbours */
	e = m;
	e.dz = m.dz + 0.5;
	e.k = m.k + 0.2;
	ck_assert_int_eq(catacal_solve_alpha(pts, n, &e, &alpha, &cost), CATACAL_OK);
	ck_assert(cost > 1.0);
	ck_assert_double_eq_tol(catacal_solve_dzk_cost(pts, n, &m, e.dz, e.k, NULL), cost,
	                        1e-9 * cost);
	for (i = -1; i <= 1; i += 2) {
		struct catacal_model f = e;
		double px[2], s = 0.0;
		int j;

		f.alpha = alpha * (1.0 + 1e-4 * i);
		for (j = 0; j < n; j++) {
			catacal_model_project(&f, pts[j].pw, px);
			s += (px[0] - pts[j].px[0]) * (px[0] - pts[j].px[0]) +
			     (px[1] - pts[j].px[1]) * (px[1] - pts[j].px[1]);
		}
		ck_assert(s > cost);
	}
	/* k <= 2, non-finite input: large, finite, growing with the violation */
	for (i = 0; i < 4; i++) {
		double k = i == 0 ? 2.0 : i == 1 ? 1.5 : i == 2 ? -100.0 : -1e300;

		c = catacal_solve_dzk_cost(pts, n, &m, m.dz, k, &alpha);
		ck_assert(isfinite(c) && c >= CATACAL_SOLVE_PENALTY);
		ck_assert(c >= prev);
		ck_assert(alpha == 0.0);
		prev = c;
	}
	ck_assert(isfinite(catacal_solve_dzk_cost(pts, n, &m, NAN, m.k, NULL)));
	ck_assert(isfinite(catacal_solve_dzk_cost(pts, n, &m, m.dz, INFINITY, NULL)));
	ck_assert(catacal_solve_dzk_cost(pts, n, &m, NAN, NAN, NULL) >= CATACAL_SOLVE_PENALTY);
	/* invisible points: dz so low that the top circle is above the asymptote */
	e = m;
	e.dz = -60.0;
	ck_assert_int_eq(catacal_solve_alpha(pts, n, &e, &alpha, &cost), CATACAL_E_SOLVE_INVISIBLE);
	c = catacal_solve_dzk_cost(pts, n, &m, -60.0, m.k, NULL);
	ck_assert(isfinite(c) && c >= CATACAL_SOLVE_PENALTY);
	ck_assert(catacal_solve_dzk_cost(pts, n, &m, -200.0, m.k, NULL) > c);
	/* psi off by pi: the best alpha would be negative */
	e = m;
	e.psi += M_PI;
	ck_assert_int_eq(catacal_solve_alpha(pts, n, &e, &alpha, &cost), CATACAL_E_SOLVE_DEGENERATE);
	ck_assert(catacal_solve_dzk_cost(pts, n, &e, m.dz, m.k, NULL) >= CATACAL_SOLVE_PENALTY);
	e = m;
	e.k = 1.9;
	ck_assert_int_eq(catacal_solve_alpha(pts, n, &e, &alpha, &cost), CATACAL_E_MODEL_K);
}
END_TEST

/* The joint refinement from a poor start, on exact data of random models. */
START_TEST(t_refine_exact)
{
	struct catacal_rng r;
	struct catacal_solve_options o;
	static struct catacal_point pts[17 * 6];
	double worst = 0.0;
	int t, which = 0, maxit = 0;

	catacal_rng_seed(&r, 5);
	catacal_solve_options_default(&o);
	for (t = 0; t < 200; t++) {
		struct catacal_model m, e;
		struct catacal_solve_report rep;
		int n, w = 0;
		double rel;

		synth_random_model(&r, &m);
		n = synth_points(&m, 17, 6, 0.0, NULL, pts);
		e = m;
		e.u0 += 1.5;
		e.v0 -= 1.0;
		e.k *= 1.03;
		e.alpha *= 0.97;
		e.dx += 0.2;
		e.dy -= 0.1;
		e.dz += 0.3;
		e.psi += 0.01;
		ck_assert_int_eq(catacal_solve_refine(pts, n, &e, &o, &rep), CATACAL_OK);
		ck_assert_int_gt(rep.stop, CATACAL_SOLVE_STOP_NONE);
		ck_assert_int_ne(rep.stop, CATACAL_SOLVE_STOP_MAXITER);
		ck_assert(rep.cost < rep.cost_initial);
		ck_assert(rep.rms_px < 1e-9);
		ck_assert_int_eq(rep.dof, 2 * n - NP);
		rel = worst_rel(&m, &e, &w);
		if (rel > worst) {
			worst = rel;
			which = w;
		}
		if (rep.iterations > maxit)
			maxit = rep.iterations;
	}
	printf("refine, exact data, 200 random models: worst relative error %.2g (%s), at most %d "
	       "iterations\n",
	       worst, pname[which], maxit);
	ck_assert(worst < 1e-9);
}
END_TEST

/* Reference values per 1 px of sigma from tests/data/paper_setup.json (crlb_std_per_px_sigma). */
static int read_crlb(const char *size, double out[NP])
{
	char *json = tu_read_file(TOP "/tests/data/paper_setup.json", NULL), *p;
	int i;

	if (!json)
		return -1;
	p = strstr(json, "\"crlb_std_per_px_sigma\"");
	if (p)
		p = strstr(p, size);
	for (i = 0; p && i < NP; i++) {
		char key[16];

		snprintf(key, sizeof key, "\"%s\":", pname[i]);
		p = strstr(p, key);
		if (p && sscanf(p + strlen(key), "%lf", &out[i]) != 1)
			p = NULL;
	}
	free(json);
	return p ? 0 : -1;
}

START_TEST(t_crlb_reference)
{
	struct catacal_model m;
	struct catacal_point pts[85];
	double ref[NP], sd[NP], cov[NP * NP];
	int n = synth_paper(0.0, NULL, &m, pts), i, size;

	for (size = 0; size < 2; size++) {
		struct catacal_point big[85];

		ck_assert_int_eq(read_crlb(size ? "\"640x480\"" : "\"320x240\"", ref), 0);
		ref[CATACAL_P_PSI] *= M_PI / 180.0; /* degrees in the file */
		if (size) {
			/* twice the resolution: centre and focal double */
			m.u0 = 319.68;
			m.v0 = 235.86;
			m.alpha = 391.44;
			synth_points(&m, 17, 5, 0.0, NULL, big);
			ck_assert_int_eq(catacal_solve_covariance(big, n, &m, 1.0, cov, sd), CATACAL_OK);
		} else {
			ck_assert_int_eq(catacal_solve_covariance(pts, n, &m, 1.0, cov, sd), CATACAL_OK);
		}
		for (i = 0; i < NP; i++) {
			ck_assert_msg(fabs(sd[i] - ref[i]) <= 1e-6 * ref[i], "%s %s: %.10g, reference %.10g",
			              size ? "640x480" : "320x240", pname[i], sd[i], ref[i]);
			ck_assert_double_eq_tol(cov[i * NP + i], sd[i] * sd[i], 1e-12 * sd[i] * sd[i]);
		}
	}
	ck_assert_int_eq(catacal_solve_covariance(pts, n, &m, -1.0, cov, sd), CATACAL_E_INVAL);
}
END_TEST

/*
 * Monte Carlo: the refinement's spread over noisy data matches the Cramer-Rao bound
 * (it is efficient), and the covariance it reports from the residuals matches too.
 * 400 trials: the sample standard deviation is within ~3.5 % (1 sigma) of the truth, so
 * a 12 % tolerance is a 3.4-sigma test.
 */
START_TEST(t_covariance_vs_monte_carlo)
{
	const double sigma = 0.1;
	struct catacal_model m;
	struct catacal_point exact[85], pts[85];
	struct catacal_solve_options o;
	struct catacal_rng r;
	double crb[NP], p[NP], sum[NP] = {0}, sum2[NP] = {0}, rep_sd[NP] = {0}, sig = 0.0;
	int n = synth_paper(0.0, NULL, &m, exact), t, i;
	const int T = 400;

	catacal_solve_options_default(&o);
	ck_assert_int_eq(catacal_solve_covariance(exact, n, &m, sigma, NULL, crb), CATACAL_OK);
	catacal_model_get_params(&m, p);
	catacal_rng_seed(&r, 99);
	for (t = 0; t < T; t++) {
		struct catacal_model e = m;
		struct catacal_solve_report rep;
		double q[NP];

		for (i = 0; i < n; i++) {
			pts[i] = exact[i];
			pts[i].px[0] += sigma * catacal_rng_normal(&r);
			pts[i].px[1] += sigma * catacal_rng_normal(&r);
		}
		ck_assert_int_eq(catacal_solve_refine(pts, n, &e, &o, &rep), CATACAL_OK);
		catacal_model_get_params(&e, q);
		for (i = 0; i < NP; i++) {
			double d = q[i] - p[i];

			sum[i] += d;
			sum2[i] += d * d;
			rep_sd[i] += rep.sd[i] / T;
		}
		sig += rep.sigma_px / T;
	}
	for (i = 0; i < NP; i++) {
		double mean = sum[i] / T, sd = sqrt((sum2[i] - T * mean * mean) / (T - 1));

		printf("covariance: %-5s CRB %.4g  Monte Carlo sd %.4g (%.3f)  reported sd %.4g "
		       "(%.3f)\n",
		       pname[i], crb[i], sd, sd / crb[i], rep_sd[i], rep_sd[i] / crb[i]);
		ck_assert_msg(fabs(sd / crb[i] - 1.0) < 0.12, "%s: MC sd %g vs CRB %g", pname[i], sd,
		              crb[i]);
		ck_assert_msg(fabs(rep_sd[i] / crb[i] - 1.0) < 0.05, "%s: reported %g vs CRB %g",
		              pname[i], rep_sd[i], crb[i]);
		ck_assert_msg(fabs(mean) < 4.0 * crb[i] / sqrt(T), "%s biased: %g", pname[i], mean);
	}
	ck_assert_double_eq_tol(sig, sigma, 0.03 * sigma);
}
END_TEST

/* Huber weights keep three gross outliers from pulling the fit. */
START_TEST(t_huber)
{
	struct catacal_model m, plain, robust;
	struct catacal_point pts[85];
	struct catacal_solve_options o;
	struct catacal_solve_report rp, rr;
	struct catacal_rng r;
	int n;

	catacal_rng_seed(&r, 3);
	n = synth_paper(0.05, &r, &m, pts);
	pts[3].px[0] += 12.0;
	pts[40].px[1] -= 9.0;
	pts[77].px[0] += 7.0;
	catacal_solve_options_default(&o);
	plain = robust = m;
	ck_assert_int_eq(catacal_solve_refine(pts, n, &plain, &o, &rp), CATACAL_OK);
	o.huber_px = 0.3;
	ck_assert_int_eq(catacal_solve_refine(pts, n, &robust, &o, &rr), CATACAL_OK);
	printf("huber: u0 error %.3g px plain, %.3g px with Huber; %d points downweighted\n",
	       fabs(plain.u0 - m.u0), fabs(robust.u0 - m.u0), rr.downweighted);
	ck_assert_int_ge(rr.downweighted, 3);
	ck_assert_int_eq(rp.downweighted, 0);
	ck_assert(hypot(robust.u0 - m.u0, robust.v0 - m.v0) <
	          0.25 * hypot(plain.u0 - m.u0, plain.v0 - m.v0));
	ck_assert(fabs(robust.k - m.k) < 0.2 * fabs(plain.k - m.k) + 0.02);
}
END_TEST

/* A non-square pixel aspect is honoured by every step; ignoring it leaves a residual. */
START_TEST(t_aspect)
{
	struct catacal_model m, e;
	struct catacal_point pts[85];
	struct catacal_solve_options o;
	struct catacal_solve_report rep;
	double c[2], alpha;
	int n;

	catacal_model_default(&m);
	m.aspect = 1.12;
	n = synth_points(&m, 17, 5, 0.0, NULL, pts);
	catacal_solve_options_default(&o);
	ck_assert_int_eq(catacal_solve_centre(pts, n, c), CATACAL_OK);
	ck_assert(fabs(c[0] - m.u0) < 1e-9 && fabs(c[1] - m.v0) < 1e-9);
	e = m;
	e.psi = e.dx = e.dy = 0.0;
	ck_assert_int_eq(catacal_solve_psi_delta(pts, n, &e, NULL), CATACAL_OK);
	ck_assert(fabs(wrap(e.psi - m.psi)) < 1e-11);
	ck_assert(fabs(e.dx - m.dx) < 1e-9 && fabs(e.dy - m.dy) < 1e-9);
	ck_assert_int_eq(catacal_solve_alpha(pts, n, &m, &alpha, NULL), CATACAL_OK);
	ck_assert_double_eq_tol(alpha, m.alpha, 1e-9);
	e = m;
	e.k += 0.1;
	ck_assert_int_eq(catacal_solve_refine(pts, n, &e, &o, &rep), CATACAL_OK);
	ck_assert(worst_rel(&m, &e, NULL) < 1e-9);
	ck_assert_double_eq(e.aspect, 1.12);
	/* the same points solved as square pixels cannot fit */
	e = m;
	e.aspect = 1.0;
	ck_assert_int_eq(catacal_solve_refine(pts, n, &e, &o, &rep), CATACAL_OK);
	ck_assert(rep.rms_px > 1.0);
}
END_TEST


/*
 * The pixel aspect as a 9th parameter: recovered exactly from the pattern itself on exact
 * data from a square-pixel start, with its covariance; the 8-parameter block of the
 * report is the extended covariance's.
 */
START_TEST(t_fit_aspect)
{
	struct catacal_model m, e;
	struct catacal_point pts[85];
	struct catacal_solve_options o;
	struct catacal_solve_report rep;
	double cov[CATACAL_NPARAMS_EXT * CATACAL_NPARAMS_EXT], sd[CATACAL_NPARAMS_EXT];
	int n, i, j;

	catacal_model_default(&m);
	m.aspect = 1.03;
	n = synth_points(&m, 17, 5, 0.0, NULL, pts);
	catacal_solve_options_default(&o);
	o.fit_aspect = 1;
	e = m;
	e.aspect = 1.0;
	e.k += 0.05;
	ck_assert_int_eq(catacal_solve_refine(pts, n, &e, &o, &rep), CATACAL_OK);
	ck_assert_int_eq(rep.nfit, 9);
	ck_assert_int_eq(rep.dof, 2 * n - 9);
	ck_assert_double_eq_tol(e.aspect, 1.03, 1e-10);
	ck_assert(worst_rel(&m, &e, NULL) < 1e-9);
	ck_assert(rep.rms_px < 1e-9);
	for (i = 0; i < NP; i++)
		for (j = 0; j < NP; j++)
			ck_assert(rep.cov[i * NP + j] == rep.cov_ext[i * CATACAL_NPARAMS_EXT + j]);
	/* the Cramer-Rao bound with the aspect free: finite, and the tilts are not in it */
	ck_assert_int_eq(catacal_solve_covariance_ext(pts, n, &m, &o, 0.1, cov, sd), CATACAL_OK);
	printf("fit aspect: CRB sd(aspect) %.3g at 0.1 px (paper setup, 85 points)\n",
	       sd[CATACAL_P_ASPECT]);
	ck_assert(sd[CATACAL_P_ASPECT] > 0.0 && sd[CATACAL_P_ASPECT] < 0.01);
	ck_assert_double_eq(sd[CATACAL_P_TILT_X], 0.0);
	/* held (the default): the aspect does not move and the fit shows it */
	o.fit_aspect = 0;
	e = m;
	e.aspect = 1.0;
	ck_assert_int_eq(catacal_solve_refine(pts, n, &e, &o, &rep), CATACAL_OK);
	ck_assert_int_eq(rep.nfit, 8);
	ck_assert_double_eq(e.aspect, 1.0);
	ck_assert(rep.rms_px > 0.3);
	o.fit_aspect = 2;
	ck_assert_int_eq(catacal_solve_options_check(&o), CATACAL_E_INVAL);
}
END_TEST

/* The pattern's two tilts: absorbed when fitted, biasing k and alpha when held at 0. */
START_TEST(t_fit_tilt)
{
	struct catacal_model m, e;
	struct catacal_point pts[85];
	struct catacal_solve_options o;
	struct catacal_solve_report rep;
	int n;

	catacal_model_default(&m);
	m.tilt_x = 0.6 * M_PI / 180.0;
	m.tilt_y = -0.8 * M_PI / 180.0;
	n = synth_points(&m, 17, 5, 0.0, NULL, pts);
	ck_assert_int_eq(n, 85);
	catacal_solve_options_default(&o);
	e = m;
	e.tilt_x = e.tilt_y = 0.0;
	ck_assert_int_eq(catacal_solve_refine(pts, n, &e, &o, &rep), CATACAL_OK);
	printf("tilt (0.6, -0.8) deg held at 0: k %+.3f %%, alpha %+.3f %%, rms %.3f px\n",
	       100 * (e.k / m.k - 1), 100 * (e.alpha / m.alpha - 1), rep.rms_px);
	ck_assert(rep.rms_px > 0.01);
	o.fit_tilt = 1;
	e = m;
	e.tilt_x = e.tilt_y = 0.0;
	ck_assert_int_eq(catacal_solve_refine(pts, n, &e, &o, &rep), CATACAL_OK);
	ck_assert_int_eq(rep.nfit, 10);
	ck_assert_double_eq_tol(e.tilt_x, m.tilt_x, 1e-10);
	ck_assert_double_eq_tol(e.tilt_y, m.tilt_y, 1e-10);
	ck_assert(worst_rel(&m, &e, NULL) < 1e-8);
	ck_assert(rep.sd_ext[CATACAL_P_TILT_X] >= 0.0);
	/* all three free at once */
	o.fit_aspect = 1;
	m.aspect = 1.02;
	n = synth_points(&m, 17, 5, 0.0, NULL, pts);
	e = m;
	e.aspect = 1.0;
	e.tilt_x = e.tilt_y = 0.0;
	ck_assert_int_eq(catacal_solve_refine(pts, n, &e, &o, &rep), CATACAL_OK);
	ck_assert_int_eq(rep.nfit, 11);
	ck_assert_double_eq_tol(e.aspect, 1.02, 1e-10);
	ck_assert_double_eq_tol(e.tilt_x, m.tilt_x, 1e-9);
	ck_assert(worst_rel(&m, &e, NULL) < 1e-8);
}
END_TEST

Suite *catacal_suite_solve(void);

Suite *catacal_suite_solve(void)
{
	Suite *s = suite_create("solve");
	TCase *tc = tu_tcase("core", 60);

	tcase_add_test(tc, t_options);
	tcase_add_test(tc, t_check_points);
	tcase_add_test(tc, t_exact_steps);
	tcase_add_test(tc, t_degenerate);
	tcase_add_test(tc, t_psi_pi);
	tcase_add_test(tc, t_alpha_and_penalty);
	tcase_add_test(tc, t_refine_exact);
	tcase_add_test(tc, t_crlb_reference);
	tcase_add_test(tc, t_covariance_vs_monte_carlo);
	tcase_add_test(tc, t_huber);
	tcase_add_test(tc, t_aspect);
	tcase_add_test(tc, t_fit_aspect);
	tcase_add_test(tc, t_fit_tilt);
	suite_add_tcase(s, tc);
	return s;
}
