/*
 * The core's small dense linear algebra against constructed answers, and its small
 * kernels (order statistics, angle wrapping) exhaustively: every input of a small size.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "../src/core/angle.h"
#include "../src/core/linalg.h"
#include "../src/core/stats.h"
#include "catacal/rng.h"
#include "testutil.h"

/* A random SPD matrix M = B B^T + n I. */
static void random_spd(struct catacal_rng *r, double *m, int n)
{
	double b[CATACAL__LA_MAX * CATACAL__LA_MAX];
	int i, j, k;

	for (i = 0; i < n * n; i++)
		b[i] = catacal_rng_normal(r);
	for (i = 0; i < n; i++)
		for (j = 0; j < n; j++) {
			double s = i == j ? n : 0.0;

			for (k = 0; k < n; k++)
				s += b[i * n + k] * b[j * n + k];
			m[i * n + j] = s;
		}
}

START_TEST(t_cholesky_solve_inverse)
{
	struct catacal_rng r;
	int n, trial;

	catacal_rng_seed(&r, 3);
	for (n = 1; n <= CATACAL__LA_MAX; n++)
		for (trial = 0; trial < 20; trial++) {
			double m[256], l[256], inv[256], x[16], b[16], g[256], bb[16];
			int i, j, k;

			random_spd(&r, m, n);
			for (i = 0; i < n; i++)
				x[i] = catacal_rng_normal(&r);
			for (i = 0; i < n; i++) {
				b[i] = 0;
				for (j = 0; j < n; j++)
					b[i] += m[i * n + j] * x[j];
			}
			memcpy(l, m, sizeof(double) * n * n);
			ck_assert_int_eq(catacal__la_cholesky(l, n), 0);
			memcpy(bb, b, sizeof(double) * n);
			catacal__la_cholesky_solve(l, n, bb);
			for (i = 0; i < n; i++)
				ck_assert_double_eq_tol(bb[i], x[i], 1e-10);
			memcpy(g, m, sizeof(double) * n * n);
			memcpy(bb, b, sizeof(double) * n);
			ck_assert_int_eq(catacal__la_solve(g, n, bb), 0);
			for (i = 0; i < n; i++)
				ck_assert_double_eq_tol(bb[i], x[i], 1e-10);
			memcpy(inv, m, sizeof(double) * n * n);
			ck_assert_int_eq(catacal__la_spd_inverse(inv, n), 0);
			for (i = 0; i < n; i++)
				for (j = 0; j < n; j++) {
					double s = 0;

					for (k = 0; k < n; k++)
						s += m[i * n + k] * inv[k * n + j];
					ck_assert_double_eq_tol(s, i == j ? 1.0 : 0.0, 1e-10);
				}
		}
}
END_TEST

START_TEST(t_singular)
{
	double a[4] = {1, 2, 2, 4}, b[2] = {1, 2}, c[4] = {1, 2, 2, 4};

	ck_assert_int_eq(catacal__la_solve(a, 2, b), -1);
	ck_assert_int_eq(catacal__la_cholesky(c, 2), -1);
	ck_assert_int_eq(catacal__la_cholesky(c, 0), -1);
	ck_assert_int_eq(catacal__la_cholesky(c, CATACAL__LA_MAX + 1), -1);
}
END_TEST

START_TEST(t_eigen)
{
	struct catacal_rng r;
	int n, trial;

	catacal_rng_seed(&r, 4);
	for (n = 1; n <= CATACAL__LA_MAX; n++)
		for (trial = 0; trial < 20; trial++) {
			double m[256], a[256], w[16], v[256];
			int i, j, k;

			random_spd(&r, m, n);
			for (i = 0; i < n; i++) /* make it indefinite too */
				m[i * n + i] -= 1.5 * n;
			memcpy(a, m, sizeof(double) * n * n);
			ck_assert_int_eq(catacal__la_sym_eigen(a, n, w, v), 0);
			for (k = 0; k < n; k++) {
				if (k > 0)
					ck_assert(w[k] >= w[k - 1]);
				for (i = 0; i < n; i++) {
					double s = 0;

					for (j = 0; j < n; j++)
						s += m[i * n + j] * v[j * n + k];
					ck_assert_double_eq_tol(s, w[k] * v[i * n + k], 1e-9 * (1 + fabs(w[k])));
				}
			}
			for (i = 0; i < n; i++) /* orthonormal */
				for (j = 0; j < n; j++) {
					double s = 0;

					for (k = 0; k < n; k++)
						s += v[k * n + i] * v[k * n + j];
					ck_assert_double_eq_tol(s, i == j ? 1.0 : 0.0, 1e-12);
				}
		}
}
END_TEST

/* ---- order statistics: every permutation of n <= 7 distinct values and every word over
 * {0, 1, 2} of length <= 7 (all tie patterns), every k --------------------------------- */

#define STATS_MAXN 7

static int cmp_double(const void *a, const void *b)
{
	double x = *(const double *)a, y = *(const double *)b;

	return (x > y) - (x < y);
}

/* Every selection, median and MAD of one input against the sorted copy. */
static long check_stats_input(const double *x, int n)
{
	double sorted[STATS_MAXN], d[STATS_MAXN], strided[2 * STATS_MAXN], scratch[STATS_MAXN];
	double dev[STATS_MAXN], med, mad_ref, centre = x[0] + 0.25;
	float f[STATS_MAXN];
	long nsel = 0;
	int i, k;

	memcpy(sorted, x, sizeof(double) * n);
	qsort(sorted, n, sizeof sorted[0], cmp_double);
	for (k = 0; k < n; k++) {
		double vd;
		float vf;

		memcpy(d, x, sizeof(double) * n);
		for (i = 0; i < n; i++)
			f[i] = (float)x[i];
		vd = catacal__select_d(d, n, k);
		vf = catacal__select_f(f, n, k);
		ck_assert_msg(vd == sorted[k] && vf == (float)sorted[k],
		              "n %d k %d: select %g / %g, expected %g", n, k, vd, (double)vf,
		              sorted[k]);
		/* the partition the medians rely on */
		for (i = 0; i < n; i++) {
			ck_assert(i < k ? d[i] <= vd : i > k ? d[i] >= vd : d[i] == vd);
			ck_assert(i < k ? f[i] <= vf : i > k ? f[i] >= vf : f[i] == vf);
		}
		qsort(d, n, sizeof d[0], cmp_double); /* a permutation of the input */
		ck_assert(memcmp(d, sorted, sizeof(double) * n) == 0);
		nsel += 2;
	}
	med = n % 2 ? sorted[n / 2] : 0.5 * (sorted[n / 2 - 1] + sorted[n / 2]);
	memcpy(d, x, sizeof(double) * n);
	for (i = 0; i < n; i++)
		f[i] = (float)x[i];
	ck_assert_msg(catacal__median_d(d, n) == med, "n %d: median", n);
	ck_assert_msg(catacal__median_f(f, n) == (float)med, "n %d: median (float)", n);
	for (i = 0; i < n; i++) {
		strided[2 * i] = x[i];
		strided[2 * i + 1] = 1e300; /* must not be read */
		dev[i] = fabs(x[i] - centre);
	}
	qsort(dev, n, sizeof dev[0], cmp_double);
	mad_ref = 1.4826 * (n % 2 ? dev[n / 2] : 0.5 * (dev[n / 2 - 1] + dev[n / 2]));
	ck_assert_msg(catacal__mad_d(strided, 2, n, centre, scratch) == mad_ref, "n %d: MAD", n);
	return nsel;
}

/* Next permutation in lexicographic order; 0 after the last. */
static int next_permutation(int *p, int n)
{
	int i = n - 2, j, t;

	while (i >= 0 && p[i] >= p[i + 1])
		i--;
	if (i < 0)
		return 0;
	for (j = n - 1; p[j] <= p[i]; j--)
		;
	t = p[i], p[i] = p[j], p[j] = t;
	for (i++, j = n - 1; i < j; i++, j--)
		t = p[i], p[i] = p[j], p[j] = t;
	return 1;
}

START_TEST(t_stats_exhaustive)
{
	long inputs = 0, selections = 0;
	int n;

	for (n = 1; n <= STATS_MAXN; n++) {
		int p[STATS_MAXN], i, w, words = 1;
		double x[STATS_MAXN];

		for (i = 0; i < n; i++)
			p[i] = i;
		do { /* distinct values, not equally spaced, of both signs */
			for (i = 0; i < n; i++)
				x[i] = 1.5 * p[i] * p[i] - 3.25;
			selections += check_stats_input(x, n);
			inputs++;
		} while (next_permutation(p, n));
		for (i = 0; i < n; i++)
			words *= 3;
		for (w = 0; w < words; w++) { /* ties: every word over {0, 1, 2} */
			int c = w;

			for (i = 0; i < n; i++, c /= 3)
				x[i] = -0.5 + c % 3;
			selections += check_stats_input(x, n);
			inputs++;
		}
	}
	/* 5913 permutations + 3279 words over n = 1 .. 7 */
	ck_assert_int_eq(inputs, 5913 + 3279);
	printf("stats: %ld inputs (n = 1 .. %d), %ld selections checked\n", inputs, STATS_MAXN,
	       selections);
}
END_TEST

/* ---- angles --------------------------------------------------------------------------- */

START_TEST(t_angles)
{
	const double pi = 3.14159265358979323846;
	int i, j;

	/* every multiple of pi/8 from -64 pi to 64 pi, and points between them */
	for (i = -8 * 64 * 4; i <= 8 * 64 * 4; i++) {
		double a = i * pi / 32.0 + (i % 3) * 1e-3, w2 = catacal__wrap_2pi(a),
		       w1 = catacal__wrap_pi(a);
		double t2 = (a - w2) / (2.0 * pi), t1 = (a - w1) / (2.0 * pi);

		ck_assert_msg(w2 >= 0.0 && w2 < 2.0 * pi, "wrap_2pi(%.17g) = %.17g", a, w2);
		ck_assert_msg(w1 >= -pi && w1 < pi, "wrap_pi(%.17g) = %.17g", a, w1);
		/* the same angle: a whole number of turns away */
		ck_assert_msg(fabs(t2 - floor(t2 + 0.5)) < 1e-12, "wrap_2pi(%.17g)", a);
		ck_assert_msg(fabs(t1 - floor(t1 + 0.5)) < 1e-12, "wrap_pi(%.17g)", a);
		if (a >= -pi && a < pi)
			ck_assert(w1 == a); /* already in range: untouched */
		if (a >= 0.0 && a < 2.0 * pi)
			ck_assert(w2 == a);
		for (j = -3; j <= 3; j++) {
			double b = j * 0.7, d = catacal__angle_diff(a, b), t = (a - b - d) / (2 * pi);

			ck_assert_msg(d >= -pi && d < pi, "angle_diff(%.17g, %.17g) = %.17g", a, b, d);
			ck_assert(fabs(t - floor(t + 0.5)) < 1e-12);
		}
	}
	ck_assert(catacal__wrap_2pi(-1e-300) == 0.0); /* rounds up to 2 pi: 0 instead */
	ck_assert(catacal__wrap_pi(pi) < pi + 1e-12 && catacal__wrap_pi(pi) > -pi - 1e-12);
}
END_TEST

Suite *catacal_suite_linalg(void);
Suite *catacal_suite_linalg(void)
{
	Suite *s = suite_create("linalg");
	TCase *tc = tu_tcase("dense", 30);

	tcase_add_test(tc, t_cholesky_solve_inverse);
	tcase_add_test(tc, t_singular);
	tcase_add_test(tc, t_eigen);
	suite_add_tcase(s, tc);
	tc = tu_tcase("kernels", 30);
	tcase_add_test(tc, t_stats_exhaustive);
	tcase_add_test(tc, t_angles);
	suite_add_tcase(s, tc);
	return s;
}
