/*
 * The planar-target calibration (catacal/planar.h) against the Cramer-Rao bound: one fixed
 * set of 12 synthetic views of a 6 x 7 board (30 mm) around the VMR-like camera of
 * tests/planar_synth.c, the corners' noise drawn anew in each trial (sigma 0.3 px), the
 * whole calibration (linear start without a centre prior, LM, rejection) run each time.
 * Per parameter: bias, Monte Carlo standard deviation, the bound at the truth
 * (catacal_planar_covariance()) and their ratio (efficiency; 1 = the bound reached).
 * Also the rays: the angle between the calibration's and the truth's back-projected rays
 * (both in R_c) over the pixels the boards cover, mean and worst, median over the trials.
 *
 * Cases: A, no lens in the truth and none fitted (aspect fitted); B, a radial lens in the
 * truth and k1, k2 fitted; C, the full lens (k1, k2, p1, p2) in the truth and fitted.
 *
 *   bench_planar [TRIALS]     default 40
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "bench.h"
#include "catacal.h"
#include "planar_synth.h"
#include "planar_synth.c"

#define NV 12
#define COLS 6
#define ROWS 7
#define SQ 30.0
#define SIGMA 0.3

static void intr_of(const struct catacal_model *m, double q[CATACAL_PLANAR_NINTR])
{
	double km1 = m->k - 1.0;

	q[CATACAL_PLANAR_U0] = m->u0;
	q[CATACAL_PLANAR_V0] = m->v0;
	q[CATACAL_PLANAR_XI] = sqrt(m->k * (m->k - 2.0)) / km1;
	q[CATACAL_PLANAR_GAMMA] = m->alpha / km1;
	q[CATACAL_PLANAR_ASPECT] = m->aspect;
	q[CATACAL_PLANAR_K1] = m->lens[0] / (km1 * km1);
	q[CATACAL_PLANAR_K2] = m->lens[1] / (km1 * km1 * km1 * km1);
	q[CATACAL_PLANAR_P1] = m->lens[2] / km1;
	q[CATACAL_PLANAR_P2] = m->lens[3] / km1;
}

static double angle_deg(const double a[3], const double b[3])
{
	double c[3] = {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2],
	               a[0] * b[1] - a[1] * b[0]};

	return atan2(sqrt(c[0] * c[0] + c[1] * c[1] + c[2] * c[2]),
	             a[0] * b[0] + a[1] * b[1] + a[2] * b[2]) * 180.0 / M_PI;
}

/* R (row-major) nearest to m: Newton's polar iteration R <- (R + R^-T) / 2 */
static void polar(const double m[9], double r[9])
{
	int it, i;

	memcpy(r, m, 9 * sizeof(double));
	for (it = 0; it < 30; it++) {
		double c[9], det, it9[9];

		c[0] = r[4] * r[8] - r[5] * r[7];
		c[1] = r[5] * r[6] - r[3] * r[8];
		c[2] = r[3] * r[7] - r[4] * r[6];
		c[3] = r[2] * r[7] - r[1] * r[8];
		c[4] = r[0] * r[8] - r[2] * r[6];
		c[5] = r[1] * r[6] - r[0] * r[7];
		c[6] = r[1] * r[5] - r[2] * r[4];
		c[7] = r[2] * r[3] - r[0] * r[5];
		c[8] = r[0] * r[4] - r[1] * r[3];
		det = r[0] * c[0] + r[1] * c[1] + r[2] * c[2];
		for (i = 0; i < 9; i++) /* R^-T = cofactor / det */
			it9[i] = c[i] / det;
		for (i = 0; i < 9; i++)
			r[i] = 0.5 * (r[i] + it9[i]);
	}
}

/* Mean and worst ray angle at the exact corner pixels (the region the boards cover): as
 * they are (both in R_c), and after the rotation that best aligns the estimate's rays on
 * the truth's (the frame of a planar calibration is defined only by its rays; a board
 * pose absorbs a small rotation of it). */
static void ray_error(const struct catacal_model *t, const struct catacal_model *e,
                      const struct catacal_planar_obs *exact, int n, double *mean, double *max,
                      double *amean, double *amax)
{
	static double ra[NV * COLS * ROWS][3], rb[NV * COLS * ROWS][3];
	double s = 0.0, sa = 0.0, m[9] = {0}, rot[9];
	int i, j, l, k = 0;

	*max = *amax = 0.0;
	for (i = 0; i < n; i++) {
		if (catacal_model_backproject(t, exact[i].u, exact[i].v, ra[k]) ||
		    catacal_model_backproject(e, exact[i].u, exact[i].v, rb[k]))
			continue;
		for (j = 0; j < 3; j++)
			for (l = 0; l < 3; l++)
				m[j * 3 + l] += ra[k][j] * rb[k][l];
		k++;
	}
	polar(m, rot); /* rot maps rb onto ra */
	for (i = 0; i < k; i++) {
		double b2[3], g = angle_deg(ra[i], rb[i]);

		for (j = 0; j < 3; j++)
			b2[j] = rot[j * 3] * rb[i][0] + rot[j * 3 + 1] * rb[i][1] + rot[j * 3 + 2] * rb[i][2];
		s += g;
		*max = g > *max ? g : *max;
		g = angle_deg(ra[i], b2);
		sa += g;
		*amax = g > *amax ? g : *amax;
	}
	*mean = k ? s / k : -1.0;
	*amean = k ? sa / k : -1.0;
}

static void run_case(const char *name, int lens_truth, int fit_radial, int fit_tang,
                     int trials)
{
	static struct catacal_planar_obs exact[NV * COLS * ROWS], obs[NV * COLS * ROWS];
	static const char *const pname[CATACAL_PLANAR_NINTR] = {
		"u0 px", "v0 px", "xi", "gamma px", "aspect", "k1 (unified)", "k2 (unified)",
		"p1 (unified)", "p2 (unified)"};
	struct catacal_planar_view views[NV], truth_views[NV];
	struct catacal_planar_options o;
	struct catacal_model t;
	struct catacal_rng rng;
	double qt[CATACAL_PLANAR_NINTR], crb[CATACAL_PLANAR_NINTR];
	double sum[CATACAL_PLANAR_NINTR] = {0}, sum2[CATACAL_PLANAR_NINTR] = {0};
	double *rmean = malloc(sizeof(double) * trials), *rmax = malloc(sizeof(double) * trials);
	double *amean = malloc(sizeof(double) * trials), *amax = malloc(sizeof(double) * trials);
	size_t bytes = catacal_planar_workspace_bytes(NV);
	void *ws = malloc(bytes);
	int n, tr, i, ok = 0, rejected = 0, failed = 0;

	if (!ws || !rmean || !rmax || !amean || !amax) {
		fprintf(stderr, "out of memory\n");
		exit(1);
	}
	ps_model(&t, lens_truth);
	if (lens_truth == 1) { /* B: radial only */
		t.lens[CATACAL_LENS_P1] = t.lens[CATACAL_LENS_P2] = 0.0;
	}
	catacal_rng_seed(&rng, 2026);
	n = ps_views(&t, 1024, 768, COLS, ROWS, SQ, NV, 0.0, &rng, exact, truth_views);
	if (n < 0) {
		fprintf(stderr, "no scene\n");
		exit(1);
	}
	catacal_planar_options_default(&o);
	o.fit_radial = fit_radial;
	o.fit_tangential = fit_tang;
	if (catacal_planar_covariance(exact, n, truth_views, NV, &t, &o, SIGMA, ws, bytes, NULL,
	                              crb) != CATACAL_OK) {
		fprintf(stderr, "no bound\n");
		exit(1);
	}
	intr_of(&t, qt);
	for (tr = 0; tr < trials; tr++) {
		struct catacal_planar_report r;
		struct catacal_model m;
		double q[CATACAL_PLANAR_NINTR];

		for (i = 0; i < n; i++) {
			obs[i] = exact[i];
			obs[i].u += SIGMA * catacal_rng_normal(&rng);
			obs[i].v += SIGMA * catacal_rng_normal(&rng);
		}
		memcpy(views, truth_views, sizeof views);
		memset(&m, 0, sizeof m);
		if (catacal_planar_calibrate(obs, n, views, NV, &o, ws, bytes, &m, &r) != CATACAL_OK) {
			failed++;
			continue;
		}
		rejected += r.views_rejected;
		intr_of(&m, q);
		for (i = 0; i < CATACAL_PLANAR_NINTR; i++) {
			sum[i] += q[i] - qt[i];
			sum2[i] += (q[i] - qt[i]) * (q[i] - qt[i]);
		}
		ray_error(&t, &m, exact, n, &rmean[ok], &rmax[ok], &amean[ok], &amax[ok]);
		ok++;
	}
	printf("%s: %d trials (%d failed), %d views rejected in all (noise only: any is a "
	       "false rejection)\n", name, trials, failed, rejected);
	printf("| parameter | truth | bias | MC sd | CRB sd | MC sd / CRB |\n|---|---|---|---|---|---|\n");
	for (i = 0; i < CATACAL_PLANAR_NINTR && ok > 1; i++) {
		double mean = sum[i] / ok, sd = sqrt((sum2[i] - ok * mean * mean) / (ok - 1));

		if (crb[i] == 0.0)
			continue;
		printf("| %s | %.6g | %+.3g | %.3g | %.3g | %.2f |\n", pname[i], qt[i], mean, sd,
		       crb[i], sd / crb[i]);
	}
	if (ok > 0)
		printf("rays vs truth over the corners' pixels (medians over the trials): mean "
		       "%.4f deg, worst %.4f deg; after the best rotation: mean %.4f deg, worst "
		       "%.4f deg\n\n",
		       bench_median(rmean, ok), bench_median(rmax, ok), bench_median(amean, ok),
		       bench_median(amax, ok));
	free(amean);
	free(amax);
	free(ws);
	free(rmean);
	free(rmax);
}

int main(int argc, char **argv)
{
	int trials = argc > 1 ? atoi(argv[1]) : 40;

	if (trials < 2)
		trials = 2;
	printf("== planar calibration vs the Cramer-Rao bound (12 views, 6 x 7 corners, sigma "
	       "%.2f px)\n\n", SIGMA);
	run_case("A: no lens, aspect fitted", 0, 0, 0, trials);
	run_case("B: radial lens, k1 k2 fitted", 1, 1, 0, trials);
	run_case("C: full lens, k1 k2 p1 p2 fitted", 2, 1, 1, trials);
	return 0;
}
