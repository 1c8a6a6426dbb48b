/*
 * The core's small dense linear algebra against constructed answers.
 */
#include <math.h>
#include <string.h>

#include "../src/core/linalg.h"
#include "catacal/rng.h"
#include "testutil.h"

/* A random SPD matrix M = B B^T + n I. */
static void random_spd(struct catacal_rng *r, double *m, int n)
{
	double b[CATACAL_LA_MAX * CATACAL_LA_MAX];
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
	for (n = 1; n <= CATACAL_LA_MAX; n++)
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
			ck_assert_int_eq(catacal_la_cholesky(l, n), 0);
			memcpy(bb, b, sizeof(double) * n);
			catacal_la_cholesky_solve(l, n, bb);
			for (i = 0; i < n; i++)
				ck_assert_double_eq_tol(bb[i], x[i], 1e-10);
			memcpy(g, m, sizeof(double) * n * n);
			memcpy(bb, b, sizeof(double) * n);
			ck_assert_int_eq(catacal_la_solve(g, n, bb), 0);
			for (i = 0; i < n; i++)
				ck_assert_double_eq_tol(bb[i], x[i], 1e-10);
			memcpy(inv, m, sizeof(double) * n * n);
			ck_assert_int_eq(catacal_la_spd_inverse(inv, n), 0);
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

	ck_assert_int_eq(catacal_la_solve(a, 2, b), -1);
	ck_assert_int_eq(catacal_la_cholesky(c, 2), -1);
	ck_assert_int_eq(catacal_la_cholesky(c, 0), -1);
	ck_assert_int_eq(catacal_la_cholesky(c, CATACAL_LA_MAX + 1), -1);
}
END_TEST

START_TEST(t_eigen)
{
	struct catacal_rng r;
	int n, trial;

	catacal_rng_seed(&r, 4);
	for (n = 1; n <= CATACAL_LA_MAX; n++)
		for (trial = 0; trial < 20; trial++) {
			double m[256], a[256], w[16], v[256];
			int i, j, k;

			random_spd(&r, m, n);
			for (i = 0; i < n; i++) /* make it indefinite too */
				m[i * n + i] -= 1.5 * n;
			memcpy(a, m, sizeof(double) * n * n);
			ck_assert_int_eq(catacal_la_sym_eigen(a, n, w, v), 0);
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

Suite *catacal_suite_linalg(void);
Suite *catacal_suite_linalg(void)
{
	Suite *s = suite_create("linalg");
	TCase *tc = tu_tcase("dense", 30);

	tcase_add_test(tc, t_cholesky_solve_inverse);
	tcase_add_test(tc, t_singular);
	tcase_add_test(tc, t_eigen);
	suite_add_tcase(s, tc);
	return s;
}
