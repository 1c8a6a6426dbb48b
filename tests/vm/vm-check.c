/*
 * catacal-vm-check: comparisons for the check-vm cases (test code for the VM only).
 *
 *   catacal-vm-check same A.pgm B.pgm            exit 0 iff the rasters are identical
 *   catacal-vm-check same-raw RAW grey|yuyv|rgb W H A.pgm
 *                                                exit 0 iff A equals the raw frame (its Y
 *                                                samples for YUYV, BT.601 luma for RGB24),
 *                                                e.g. a frame written by v4l2-ctl
 *   catacal-vm-check rms A.pgm B.pgm             print the RMS difference (gray levels)
 *   catacal-vm-check noise W H SEED OUT.pgm      write a PGM of uniform random bytes
 *   catacal-vm-check mean-of M A.pgm IMG...      exit 0 iff A is, byte for byte, the mean
 *                                                of M frames (halves to even) each one
 *                                                of the IMGs: prints how many times each
 *                                                IMG was taken (tries every multiset)
 *   catacal-vm-check params TRUTH PARAMS         compare a calibration with the truth;
 *                                                exit 0 iff within the calibration issue's
 *                                                targets for 640x480 renders at noise 2:
 *                                                u0, v0 <= 0.05 px; gamma <= 0.1 %;
 *                                                k, alpha <= 1 %; residual RMS <= 0.05 px
 *
 * Differences are described on stdout (count, largest, first place) for the log.
 */
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "catacal.h"

/* Every image loaded, freed at exit (so that a sanitizer build reports no leak). */
static struct catacal_image *loaded[16];
static int nloaded;

static void free_loaded(void)
{
	while (nloaded > 0)
		catacal_image_free(loaded[--nloaded]);
}

static void load(const char *path, struct catacal_image *img)
{
	struct catacal_diag diag;

	if (nloaded == 0)
		atexit(free_loaded);
	if (nloaded == 16) {
		printf("too many images\n");
		exit(2);
	}
	if (catacal_pnm_read(path, CATACAL_PNM_ANY, img, &diag)) {
		printf("%s\n", diag.msg);
		exit(2);
	}
	loaded[nloaded++] = img;
	if (img->format != CATACAL_PIXFMT_GREY8) {
		printf("%s: not an 8-bit PGM\n", path);
		exit(2);
	}
}

/* Compare a gray raster with samples at data + y * stride + x * step. */
static int compare(const struct catacal_image *a, const uint8_t *b, size_t stride, int step)
{
	long ndiff = 0, first = -1;
	int x, y, worst = 0;

	for (y = 0; y < a->height; y++)
		for (x = 0; x < a->width; x++) {
			int d = abs((int)a->data[(size_t)y * a->stride + x] -
			            (int)b[(size_t)y * stride + (size_t)x * step]);

			if (d) {
				if (first < 0)
					first = (long)y * a->width + x;
				ndiff++;
				if (d > worst)
					worst = d;
			}
		}
	if (ndiff)
		printf("%ld of %d pixels differ (largest by %d, first at x=%ld y=%ld)\n", ndiff,
		       a->width * a->height, worst, first % a->width, first / a->width);
	else
		printf("identical: %d pixels\n", a->width * a->height);
	return ndiff ? 1 : 0;
}

#define MAX_IMGS 8

/* Is @p a the rounded mean of counts[i] copies of img[i]? */
static int is_mean(const struct catacal_image *a, const struct catacal_image *img,
                   const int *counts, int n, int m)
{
	int x, y, i;

	for (y = 0; y < a->height; y++)
		for (x = 0; x < a->width; x++) {
			unsigned sum = 0;

			unsigned q, r;

			for (i = 0; i < n; i++)
				sum += (unsigned)counts[i] * img[i].data[(size_t)y * img[i].stride + x];
			q = sum / (unsigned)m; /* nearest, halves to even: catacal_grab_mean() */
			r = sum % (unsigned)m;
			if (2 * r > (unsigned)m || (2 * r == (unsigned)m && (q & 1)))
				q++;
			if (a->data[(size_t)y * a->stride + x] != q)
				return 0;
		}
	return 1;
}

/* Try every way of choosing m frames among n images (counts summing to m). */
static int search(const struct catacal_image *a, const struct catacal_image *img, int *counts,
                  int n, int m, int i, int left)
{
	int c;

	if (i == n - 1) {
		counts[i] = left;
		return is_mean(a, img, counts, n, m);
	}
	for (c = left; c >= 0; c--) {
		counts[i] = c;
		if (search(a, img, counts, n, m, i + 1, left - c))
			return 1;
	}
	return 0;
}

static int mean_of(int m, const char *path, int n, char **paths)
{
	static struct catacal_image a, img[MAX_IMGS]; /* freed by free_loaded() at exit */
	int counts[MAX_IMGS], i, sq = 0;

	if (m < 1 || m > 16 || n < 1 || n > MAX_IMGS)
		return 2;
	load(path, &a);
	for (i = 0; i < n; i++) {
		load(paths[i], &img[i]);
		if (img[i].width != a.width || img[i].height != a.height)
			return 2;
	}
	if (!search(&a, img, counts, n, m, 0, m)) {
		printf("%s is not the mean of any %d of the %d images\n", path, m, n);
		return 1;
	}
	printf("%s is exactly the mean of", path);
	for (i = 0; i < n; i++) {
		printf(" %d x %s", counts[i], paths[i]);
		sq += counts[i] * counts[i];
	}
	printf("\nnoise of independent images divided by sqrt(sum count^2) / M = %.3f\n",
	       sqrt((double)sq) / m);
	return 0;
}

static double pct(double got, double want)
{
	return 100.0 * fabs(got - want) / fabs(want);
}

/* The calibration issue's error measures (DESIGN.md 2: psi modulo 2 pi / N_v, |Delta|). */
static int compare_params(const char *truth_path, const char *params_path)
{
	struct catacal_truth t;
	struct catacal_params p;
	struct catacal_diag diag;
	const struct catacal_model *a, *b;
	double xa, ga, xb, gb, du0, dv0, dk, dal, dg, dxi, ddelta, dpsi, period;
	int ok;

	if (catacal_truth_read(truth_path, &t, &diag)) {
		printf("%s\n", diag.msg);
		return 2;
	}
	if (catacal_params_read(params_path, &p, &diag)) {
		printf("%s\n", diag.msg);
		catacal_truth_free(&t);
		return 2;
	}
	a = &p.model;
	b = &t.params.model;
	if (catacal_model_to_unified(a, &xa, &ga) || catacal_model_to_unified(b, &xb, &gb)) {
		printf("cannot convert to the unified model\n");
		catacal_truth_free(&t);
		return 2;
	}
	du0 = fabs(a->u0 - b->u0);
	dv0 = fabs(a->v0 - b->v0);
	dk = pct(a->k, b->k);
	dal = pct(a->alpha, b->alpha);
	dg = pct(ga, gb);
	dxi = pct(xa, xb);
	ddelta = fabs(sqrt(a->dx * a->dx + a->dy * a->dy + a->dz * a->dz) -
	              sqrt(b->dx * b->dx + b->dy * b->dy + b->dz * b->dz));
	period = 2.0 * M_PI / t.pattern.vertical_lines;
	dpsi = fmod(fabs(a->psi - b->psi), period);
	if (dpsi > period / 2)
		dpsi = period - dpsi;
	printf("errors against the truth: u0 %.4f px, v0 %.4f px, k %.3f %%, alpha %.3f %%, "
	       "gamma %.4f %%, xi %.4f %%, |Delta| %.3f mm, psi %.4f deg (mod 360/%d)\n",
	       du0, dv0, dk, dal, dg, dxi, ddelta, dpsi * 180.0 / M_PI, t.pattern.vertical_lines);
	if (p.has_residuals)
		printf("reprojection: RMS %.4f px, max %.4f px over %d points\n", p.residual_rms_px,
		       p.residual_max_px, p.residual_points);
	else
		printf("reprojection: the parameters file has no residuals\n");
	ok = du0 <= 0.05 && dv0 <= 0.05 && dg <= 0.1 && dk <= 1.0 && dal <= 1.0 &&
	     p.has_residuals && p.residual_rms_px <= 0.05;
	printf("%s the targets (u0, v0 <= 0.05 px; gamma <= 0.1 %%; k, alpha <= 1 %%; RMS <= "
	       "0.05 px)\n", ok ? "within" : "OUTSIDE");
	catacal_truth_free(&t);
	return ok ? 0 : 1;
}

int main(int argc, char **argv)
{
	static struct catacal_image a, b; /* static: free_loaded() runs after main returns */

	if (argc == 4 && strcmp(argv[1], "same") == 0) {
		load(argv[2], &a);
		load(argv[3], &b);
		if (a.width != b.width || a.height != b.height) {
			printf("sizes differ: %dx%d and %dx%d\n", a.width, a.height, b.width, b.height);
			return 1;
		}
		return compare(&a, b.data, (size_t)b.stride, 1);
	}
	if (argc == 7 && strcmp(argv[1], "same-raw") == 0) {
		int yuyv = strcmp(argv[3], "yuyv") == 0, rgb = strcmp(argv[3], "rgb") == 0;
		int w = atoi(argv[4]), h = atoi(argv[5]), bpp = yuyv ? 2 : rgb ? 3 : 1, rc;
		size_t need, got, i;
		uint8_t *raw;
		FILE *f;

		load(argv[6], &a);
		if (a.width != w || a.height != h) {
			printf("%s is %dx%d, not %dx%d\n", argv[6], a.width, a.height, w, h);
			return 1;
		}
		need = (size_t)w * (size_t)h * (size_t)bpp;
		raw = malloc(need + 1);
		f = fopen(argv[2], "rb");
		if (!raw || !f) {
			printf("%s: cannot read\n", argv[2]);
			exit(2);
		}
		got = fread(raw, 1, need + 1, f);
		fclose(f);
		if (got < need) {
			printf("%s: %zu bytes, a frame is %zu\n", argv[2], got, need);
			free(raw);
			return 1;
		}
		if (rgb) /* BT.601 luma, independently of the library: (77 R + 150 G + 29 B) / 256 */
			for (i = 0; i < (size_t)w * (size_t)h; i++)
				raw[i] = (uint8_t)((77u * raw[3 * i] + 150u * raw[3 * i + 1] +
				                    29u * raw[3 * i + 2] + 128u) >> 8);
		rc = compare(&a, raw, (size_t)w * (rgb ? 1 : (size_t)bpp), rgb ? 1 : bpp);
		free(raw);
		return rc;
	}
	if (argc == 4 && strcmp(argv[1], "rms") == 0) {
		double s = 0;
		int x, y;

		load(argv[2], &a);
		load(argv[3], &b);
		if (a.width != b.width || a.height != b.height)
			return 1;
		for (y = 0; y < a.height; y++)
			for (x = 0; x < a.width; x++) {
				double d = (double)a.data[(size_t)y * a.stride + x] -
				           (double)b.data[(size_t)y * b.stride + x];

				s += d * d;
			}
		printf("%.3f\n", sqrt(s / ((double)a.width * a.height)));
		return 0;
	}
	if (argc == 6 && strcmp(argv[1], "noise") == 0) {
		struct catacal_diag diag;
		struct catacal_rng r;
		size_t i;
		int rc;

		if (catacal_image_alloc(&a, CATACAL_PIXFMT_GREY8, atoi(argv[2]), atoi(argv[3])))
			return 2;
		catacal_rng_seed(&r, (uint64_t)strtoull(argv[4], NULL, 10));
		for (i = 0; i < (size_t)a.width * (size_t)a.height; i++)
			a.data[i] = (uint8_t)(catacal_rng_u64(&r) >> 56);
		rc = catacal_pnm_write(argv[5], &a, &diag);
		if (rc)
			printf("%s\n", diag.msg);
		catacal_image_free(&a);
		return rc ? 2 : 0;
	}
	if (argc >= 5 && strcmp(argv[1], "mean-of") == 0)
		return mean_of(atoi(argv[2]), argv[3], argc - 4, argv + 4);
	if (argc == 4 && strcmp(argv[1], "params") == 0)
		return compare_params(argv[2], argv[3]);
	fprintf(stderr, "usage: see the comment at the top of tests/vm/vm-check.c\n");
	return 2;
}
