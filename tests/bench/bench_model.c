/*
 * Cost of the model's primitives on one core: projection, projection with both
 * Jacobians, back-projection. Medians of 15 runs of 10^6 calls each.
 */
#include <math.h>
#include <stdio.h>

#include "bench.h"
#include "catacal/model.h"
#include "catacal/rng.h"

#define N 1000000
#define RUNS 15

static double pts[N / 100][3], pix[N / 100][2];

int main(void)
{
	struct catacal_model m;
	struct catacal_rng r;
	double t[RUNS], acc = 0.0;
	int run, i;

	catacal_model_default(&m);
	catacal_rng_seed(&r, 1);
	for (i = 0; i < N / 100; i++) {
		double a = catacal_rng_range(&r, -M_PI, M_PI), rad;

		pts[i][0] = 27.5 * cos(a);
		pts[i][1] = 27.5 * sin(a);
		pts[i][2] = catacal_rng_range(&r, -50, 0);
		rad = catacal_rng_range(&r, 0, 190);
		pix[i][0] = m.u0 + rad * cos(a);
		pix[i][1] = m.v0 + rad * sin(a);
	}
	printf("model primitives, paper's setup, one thread (median of %d x %d calls)\n", RUNS, N);
	printf("| primitive | ns per call |\n| --- | --- |\n");
	for (run = 0; run < RUNS; run++) {
		double t0 = bench_now(), px[2];

		for (i = 0; i < N; i++) {
			catacal_model_project(&m, pts[i % (N / 100)], px);
			acc += px[0];
		}
		t[run] = bench_now() - t0;
	}
	printf("| project (R_w point to pixel) | %.1f |\n", 1e9 * bench_median(t, RUNS) / N);
	for (run = 0; run < RUNS; run++) {
		double t0 = bench_now(), px[2], jp[16], jx[6];

		for (i = 0; i < N; i++) {
			catacal_model_project_jacobian(&m, pts[i % (N / 100)], px, jp, jx);
			acc += jp[3];
		}
		t[run] = bench_now() - t0;
	}
	printf("| project + 2x8 and 2x3 Jacobians | %.1f |\n", 1e9 * bench_median(t, RUNS) / N);
	for (run = 0; run < RUNS; run++) {
		double t0 = bench_now(), ray[3];

		for (i = 0; i < N; i++) {
			catacal_model_backproject(&m, pix[i % (N / 100)][0], pix[i % (N / 100)][1], ray);
			acc += ray[2];
		}
		t[run] = bench_now() - t0;
	}
	printf("| back-project (pixel to unit ray) | %.1f |\n", 1e9 * bench_median(t, RUNS) / N);
	bench_sink = acc;
	return 0;
}
