/*
 * End to end from images: render (catacal/render.h) -> detect (catacal/detect.h) ->
 * calibrate (catacal/calib.h), errors against the truth.
 *
 *  1. the bundled samples in data/;
 *  2. a detection sweep: 640x480 renders of random cameras (the paper's mirror family:
 *     k 3.5 .. 4.5, alpha 350 .. 430 px, centre within 30 px of the image centre, |Delta_xy|
 *     up to 1.5 mm, any psi), blur 0.7 px, at several noise levels: median and worst
 *     errors of u0, v0 (px), k, alpha, gamma, xi (%), |Delta| (mm), psi modulo 2 pi / N_v
 *     (deg), reprojection RMS (px), beside the paper's Table 5;
 *  3. the time of detect + chain on a 640x480 image, and of the whole tool.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "bench.h"
#include "catacal.h"

#define NE 9
#define SWEEP 24

static const char *const ename[NE] = {"u0 (px)",  "v0 (px)",   "k (%)",       "alpha (%)",
                                      "gamma (%)", "xi (%)",   "|Delta| (mm)", "psi (deg)",
                                      "RMS (px)"};

struct outcome {
	int ok;
	int points;
	double err[NE]; /* signed errors (RMS: the value) */
	double t_detect, t_solve;
};

/* Detect and calibrate one image against its truth. */
static void run(const struct catacal_image *img, const struct catacal_truth *t,
                struct outcome *out)
{
	struct catacal_detect_result *det = malloc(sizeof *det);
	struct catacal_point *pts = calloc(CATACAL_PATTERN_MAX_POINTS, sizeof *pts);
	struct catacal_calib_options o;
	struct catacal_calib_report rep;
	struct catacal_model e;
	const struct catacal_model *m = &t->params.model;
	double xi, gam, txi, tgam, t0, step;

	memset(out, 0, sizeof *out);
	if (!det || !pts) {
		free(det);
		free(pts);
		return;
	}
	t0 = bench_now();
	if (catacal_detect_image(img, &t->pattern, NULL, det, pts, CATACAL_PATTERN_MAX_POINTS))
		goto done;
	out->t_detect = bench_now() - t0;
	catacal_calib_options_default(&o);
	o.centre = CATACAL_CALIB_CENTRE_GIVEN;
	catacal_model_default(&e);
	e.u0 = det->centre[0];
	e.v0 = det->centre[1];
	e.aspect = m->aspect;
	t0 = bench_now();
	if (catacal_calib_solve(pts, det->npoints, &o, &e, &rep, NULL))
		goto done;
	out->t_solve = bench_now() - t0;
	catacal_model_to_unified(&e, &xi, &gam);
	catacal_model_to_unified(m, &txi, &tgam);
	step = 2.0 * M_PI / t->pattern.vertical_lines;
	out->err[0] = e.u0 - m->u0;
	out->err[1] = e.v0 - m->v0;
	out->err[2] = 100.0 * (e.k / m->k - 1.0);
	out->err[3] = 100.0 * (e.alpha / m->alpha - 1.0);
	out->err[4] = 100.0 * (gam / tgam - 1.0);
	out->err[5] = 100.0 * (xi / txi - 1.0);
	out->err[6] = sqrt(e.dx * e.dx + e.dy * e.dy + e.dz * e.dz) -
	              sqrt(m->dx * m->dx + m->dy * m->dy + m->dz * m->dz);
	out->err[7] = remainder(e.psi - m->psi, step) * 180.0 / M_PI;
	out->err[8] = rep.lm.rms_px;
	out->points = det->npoints;
	out->ok = 1;
done:
	free(det);
	free(pts);
}

static void print_row(const char *name, const struct outcome *o)
{
	int i;

	printf("| %s | %d |", name, o->points);
	for (i = 0; i < NE; i++)
		printf(" %+.4f |", o->err[i]);
	printf("\n");
}

static void bundled(void)
{
	static const char *const names[3] = {"paper-320x240", "modern-640x480", "hard-640x480"};
	int f, i;

	printf("bundled samples (data/), detect + chain, errors = estimate - truth:\n\n");
	printf("| image | points |");
	for (i = 0; i < NE; i++)
		printf(" %s |", ename[i]);
	printf("\n| --- | --- |");
	for (i = 0; i < NE; i++)
		printf(" --- |");
	printf("\n");
	for (f = 0; f < 3; f++) {
		char path[512];
		struct catacal_truth t;
		struct catacal_image img;
		struct outcome o;

		snprintf(path, sizeof path, "%s/data/%s.truth", CATACAL_TOP, names[f]);
		if (catacal_truth_read(path, &t, NULL))
			continue;
		snprintf(path, sizeof path, "%s/data/%s.pgm", CATACAL_TOP, names[f]);
		if (catacal_pnm_read(path, CATACAL_PNM_GREY8, &img, NULL)) {
			catacal_truth_free(&t);
			continue;
		}
		run(&img, &t, &o);
		if (o.ok)
			print_row(names[f], &o);
		else
			printf("| %s | failed |\n", names[f]);
		catacal_image_free(&img);
		catacal_truth_free(&t);
	}
	printf("\n");
}

static int cmp_abs(const void *a, const void *b)
{
	double x = fabs(*(const double *)a), y = fabs(*(const double *)b);

	return (x > y) - (x < y);
}

static void sweep(void)
{
	static const double noises[3] = {0.5, 2.0, 4.0};
	static double tdet[3 * SWEEP], tsol[3 * SWEEP];
	struct catacal_pattern pat;
	int k, s, i, nt = 0;

	catacal_pattern_default(&pat);
	printf("detection sweep: %d random 640x480 cameras per noise level (seeded), blur 0.7 px;\n"
	       "median |error| / worst |error| over the images that were detected:\n\n",
	       SWEEP);
	printf("| noise (gray levels) | detected |");
	for (i = 0; i < NE; i++)
		printf(" %s |", ename[i]);
	printf("\n| --- | --- |");
	for (i = 0; i < NE; i++)
		printf(" --- |");
	printf("\n");
	for (k = 0; k < 3; k++) {
		struct catacal_rng r;
		double err[NE][SWEEP];
		int ok = 0;

		catacal_rng_seed(&r, 100 + k);
		for (s = 0; s < SWEEP; s++) {
			struct catacal_render_options ro;
			struct catacal_model m;
			struct catacal_truth t;
			struct catacal_image img;
			struct outcome o;
			double rad = catacal_rng_range(&r, 0.0, 1.5), az = catacal_rng_range(&r, -M_PI, M_PI);

			catacal_model_default(&m);
			m.k = catacal_rng_range(&r, 3.5, 4.5);
			m.alpha = catacal_rng_range(&r, 350.0, 430.0);
			m.u0 = 319.5 + catacal_rng_range(&r, -30.0, 30.0);
			m.v0 = 239.5 + catacal_rng_range(&r, -20.0, 20.0);
			m.dx = rad * cos(az);
			m.dy = rad * sin(az);
			m.dz = catacal_rng_range(&r, -5.0, -2.5);
			m.psi = catacal_rng_range(&r, -M_PI, M_PI);
			catacal_render_options_default(&ro);
			ro.width = 640;
			ro.height = 480;
			ro.noise_sigma = noises[k];
			ro.blur_sigma_px = 0.7;
			ro.seed = 1000 * (k + 1) + s;
			if (catacal_render(&m, &pat, &ro, &img, NULL))
				continue;
			if (catacal_truth_make(&m, &pat, &ro, &t, NULL)) {
				catacal_image_free(&img);
				continue;
			}
			run(&img, &t, &o);
			if (o.ok) {
				for (i = 0; i < NE; i++)
					err[i][ok] = o.err[i];
				ok++;
				tdet[nt] = o.t_detect;
				tsol[nt] = o.t_solve;
				nt++;
			}
			catacal_truth_free(&t);
			catacal_image_free(&img);
		}
		printf("| %.1f | %d of %d |", noises[k], ok, SWEEP);
		for (i = 0; i < NE; i++) {
			if (!ok) {
				printf(" - |");
				continue;
			}
			qsort(err[i], (size_t)ok, sizeof(double), cmp_abs);
			printf(" %.4f / %.4f |", fabs(err[i][ok / 2]), fabs(err[i][ok - 1]));
		}
		printf("\n");
	}
	printf("\nthe paper's Table 5 (its synthetic 320x240 image): u0 0.4 %% (0.65 px), v0 0.9 %% "
	       "(1.09 px), k 4.3 %%, alpha 6.3 %%\n\n");
	if (nt > 0)
		printf("time on 640x480 (median over the %d detected sweep images, one thread): detect "
		       "%.2f ms, calibration chain %.3f ms\n\n",
		       nt, 1e3 * bench_median(tdet, nt), 1e3 * bench_median(tsol, nt));
}

/* The whole tool (read, detect, solve, cross-validation, jackknife, outputs) on a sample. */
static void tool_time(void)
{
	double t[9];
	char cmd[1024];
	int i;

	snprintf(cmd, sizeof cmd,
	         "%s/build/bin/catacal-calib -q %s/data/modern-640x480.pgm "
	         "> /dev/null 2>&1",
	         CATACAL_TOP, CATACAL_TOP);
	for (i = 0; i < 9; i++) {
		double t0 = bench_now();

		if (system(cmd) != 0) {
			printf("catacal-calib failed on data/modern-640x480.pgm\n");
			return;
		}
		t[i] = bench_now() - t0;
	}
	printf("catacal-calib end to end on data/modern-640x480.pgm (process start to exit, with "
	       "the default 100-fit cross-validation and the 85-fit jackknife), median of 9: "
	       "%.1f ms\n",
	       1e3 * bench_median(t, 9));
	snprintf(cmd, sizeof cmd,
	         "%s/build/bin/catacal-calib -q --crossval 15,0 --no-jackknife "
	         "%s/data/modern-640x480.pgm > /dev/null 2>&1",
	         CATACAL_TOP, CATACAL_TOP);
	for (i = 0; i < 9; i++) {
		double t0 = bench_now();

		if (system(cmd) != 0)
			return;
		t[i] = bench_now() - t0;
	}
	printf("the same without cross-validation and jackknife: %.1f ms\n", 1e3 * bench_median(t, 9));
}

int main(void)
{
	bundled();
	sweep();
	tool_time();
	return 0;
}
