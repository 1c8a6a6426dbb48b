/*
 * The calibration chain (catacal/calib.h) on synthetic correspondences:
 *
 *  1. exact correspondences of 1000 random models: the worst relative error of every
 *     parameter (the chain must recover them to 1e-9);
 *  2. Monte Carlo on the paper's setup (85 points, Gaussian noise sigma = 0.1 px on u and v)
 *     and on a 640x480 camera: each parameter's RMS error against the Cramer-Rao bound
 *     computed from the Jacobian, efficiency = bound variance / mean squared error, for the
 *     joint refinement and for the paper's steps alone (linear and triplet psi);
 *  3. the time of the chain on 85 points, per stage (median of repeated runs).
 *
 * `bench_solve --chain N` only runs the chain N times on the paper's setup (for
 * valgrind --tool=callgrind instruction counts).
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "bench.h"
#include "catacal/calib.h"
#include "catacal/solve.h"
/* the synthetic correspondences of the test suites (one translation unit per benchmark) */
#include "synth.c"

#define NP CATACAL_NPARAMS
#define TRIALS 4000
#define SIGMA 0.1

static const char *const pname[NP] = {"u0 (px)", "v0 (px)", "k", "alpha (px)", "dx (mm)",
                                      "dy (mm)", "dz (mm)", "psi (deg)"};

static double show(int i, double v)
{
	return i == CATACAL_P_PSI ? v * 180.0 / M_PI : v;
}

static void start_model(struct catacal_model *m)
{
	catacal_model_default(m);
	m->aspect = 1.0;
}

static void exact_recovery(void)
{
	static struct catacal_point pts[24 * 6];
	struct catacal_rng r;
	struct catacal_calib_options o;
	double worst[2][NP] = {{0}};
	int t, i, method, fails[2] = {0, 0}, minpts = 1000, maxpts = 0;

	catacal_rng_seed(&r, 1);
	catacal_calib_options_default(&o);
	for (t = 0; t < 1000; t++) {
		struct catacal_model m;
		double p[NP];
		int n, lines = 5 + (int)catacal_rng_below(&r, 20);
		int circles = 3 + (int)catacal_rng_below(&r, 4);

		synth_random_model(&r, &m);
		n = synth_points(&m, lines, circles, 0.0, NULL, pts);
		minpts = n < minpts ? n : minpts;
		maxpts = n > maxpts ? n : maxpts;
		catacal_model_get_params(&m, p);
		for (method = 0; method < 2; method++) {
			struct catacal_model e;
			double q[NP];

			o.psi_method = method ? CATACAL_CALIB_PSI_TRIPLETS : CATACAL_CALIB_PSI_LINEAR;
			start_model(&e);
			if (catacal_calib_solve(pts, n, &o, &e, NULL, NULL)) {
				fails[method]++;
				continue;
			}
			catacal_model_get_params(&e, q);
			q[CATACAL_P_PSI] = p[CATACAL_P_PSI] +
			                   remainder(q[CATACAL_P_PSI] - p[CATACAL_P_PSI], 2.0 * M_PI);
			for (i = 0; i < NP; i++)
				worst[method][i] = fmax(worst[method][i], fabs(q[i] - p[i]) / fabs(p[i]));
		}
	}
	printf("exact correspondences, 1000 random models (k 2.3..12, alpha 150..900 px, "
	       "5..24 lines x 3..6 circles = %d..%d points), whole chain:\n\n",
	       minpts, maxpts);
	printf("| parameter | worst relative error, linear psi | worst relative error, triplet psi |\n");
	printf("| --- | --- | --- |\n");
	for (i = 0; i < NP; i++)
		printf("| %s | %.1e | %.1e |\n", pname[i], worst[0][i], worst[1][i]);
	printf("| failures | %d | %d |\n\n", fails[0], fails[1]);
}

struct mc {
	double se[NP], sum[NP];
	int fails;
};

static void monte_carlo(const char *title, const struct catacal_model *truth)
{
	static const char *const methods[3] = {"joint LM", "paper's steps, linear psi",
	                                       "paper's steps, triplets"};
	struct catacal_point exact[85], pts[85];
	struct catacal_rng r;
	struct mc mc[3];
	double crb[NP], p[NP], half;
	int n, t, i, k;

	n = synth_points(truth, 17, 5, 0.0, NULL, exact);
	catacal_solve_covariance(exact, n, truth, SIGMA, NULL, crb);
	catacal_model_get_params(truth, p);
	memset(mc, 0, sizeof mc);
	catacal_rng_seed(&r, 42);
	for (t = 0; t < TRIALS; t++) {
		for (i = 0; i < n; i++) {
			pts[i] = exact[i];
			pts[i].px[0] += SIGMA * catacal_rng_normal(&r);
			pts[i].px[1] += SIGMA * catacal_rng_normal(&r);
		}
		for (k = 0; k < 3; k++) {
			struct catacal_calib_options o;
			struct catacal_model e;
			double q[NP];

			catacal_calib_options_default(&o);
			o.refine = k == 0;
			o.psi_method = k == 2 ? CATACAL_CALIB_PSI_TRIPLETS : CATACAL_CALIB_PSI_LINEAR;
			start_model(&e);
			e.aspect = truth->aspect;
			if (catacal_calib_solve(pts, n, &o, &e, NULL, NULL)) {
				mc[k].fails++;
				continue;
			}
			catacal_model_get_params(&e, q);
			for (i = 0; i < NP; i++) {
				double d = q[i] - p[i];

				if (i == CATACAL_P_PSI)
					d = remainder(d, 2.0 * M_PI);
				mc[k].se[i] += d * d;
				mc[k].sum[i] += d;
			}
		}
	}
	/* the efficiency estimate's 95 % half-width, relative: 1.96 sqrt(2 / T) */
	half = 1.96 * sqrt(2.0 / TRIALS);
	printf("%s: %d points, sigma %.2f px, %d trials (efficiency = CRB variance / MSE, "
	       "+-%.0f %% at 95 %%)\n\n",
	       title, n, SIGMA, TRIALS, 100.0 * half);
	printf("| parameter | CRB sd |");
	for (k = 0; k < 3; k++)
		printf(" %s: RMS error | efficiency |", methods[k]);
	printf("\n| --- | --- |");
	for (k = 0; k < 3; k++)
		printf(" --- | --- |");
	printf("\n");
	for (i = 0; i < NP; i++) {
		printf("| %s | %.4g |", pname[i], show(i, crb[i]));
		for (k = 0; k < 3; k++) {
			double mse = mc[k].se[i] / (TRIALS - mc[k].fails);

			printf(" %.4g | %.2f |", show(i, sqrt(mse)), crb[i] * crb[i] / mse);
		}
		printf("\n");
	}
	printf("| failures | |");
	for (k = 0; k < 3; k++)
		printf(" %d | |", mc[k].fails);
	printf("\n\nbias / CRB sd, joint LM:");
	for (i = 0; i < NP; i++)
		printf(" %s %+.3f", pname[i], mc[0].sum[i] / (TRIALS - mc[0].fails) / crb[i]);
	printf("\n\n");
}

static void timing(void)
{
	enum { RUNS = 301 };
	static double t[7][RUNS];
	struct catacal_point pts[85];
	struct catacal_model m;
	struct catacal_rng r;
	int n, run, k, iters[RUNS], evals[RUNS];
	static const char *const names[7] = {"input checks", "centre", "psi, dx, dy (linear)",
	                                     "(dz, k) Nelder-Mead", "joint LM", "whole chain",
	                                     "whole chain, triplet psi"};

	catacal_rng_seed(&r, 7);
	n = synth_paper(SIGMA, &r, &m, pts);
	for (run = 0; run < RUNS; run++) {
		struct catacal_calib_options o;
		struct catacal_calib_report rep;
		struct catacal_model e;
		double t0;

		catacal_calib_options_default(&o);
		start_model(&e);
		t0 = bench_now();
		catacal_calib_solve(pts, n, &o, &e, &rep, NULL);
		t[5][run] = bench_now() - t0;
		for (k = 0; k < 5; k++)
			t[k][run] = rep.time_s[k + 1];
		iters[run] = rep.lm.iterations;
		evals[run] = rep.nm_evaluations;
		o.psi_method = CATACAL_CALIB_PSI_TRIPLETS;
		start_model(&e);
		t0 = bench_now();
		catacal_calib_solve(pts, n, &o, &e, &rep, NULL);
		t[6][run] = bench_now() - t0;
	}
	printf("time of the chain on the paper's 85 points (sigma %.1f px), one thread, median of "
	       "%d runs; %d Nelder-Mead evaluations, %d LM iterations:\n\n",
	       SIGMA, RUNS, evals[0], iters[0]);
	printf("| stage | median time (us) |\n| --- | --- |\n");
	for (k = 0; k < 7; k++)
		printf("| %s | %.1f |\n", names[k], 1e6 * bench_median(t[k], RUNS));
	printf("\n");
}

int main(int argc, char **argv)
{
	struct catacal_model m;

	if (argc == 3 && strcmp(argv[1], "--chain") == 0) {
		struct catacal_point pts[85];
		struct catacal_rng r;
		int i, n, runs = atoi(argv[2]);

		catacal_rng_seed(&r, 7);
		n = synth_paper(SIGMA, &r, &m, pts);
		for (i = 0; i < runs; i++) {
			struct catacal_calib_options o;
			struct catacal_model e;

			catacal_calib_options_default(&o);
			start_model(&e);
			catacal_calib_solve(pts, n, &o, &e, NULL, NULL);
			bench_sink = e.u0;
		}
		return 0;
	}
	exact_recovery();
	catacal_model_default(&m);
	monte_carlo("the paper's setup (Table 4 model, 320x240)", &m);
	m.u0 = 319.68;
	m.v0 = 235.86;
	m.alpha = 391.44;
	m.dx = 0.6;
	m.dy = -0.4;
	m.dz = -3.7;
	m.psi = 0.3;
	monte_carlo("a 640x480 camera, the paper's mirror (data/modern-640x480)", &m);
	timing();
	return 0;
}
