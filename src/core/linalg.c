/*
 * Small dense linear algebra: Cholesky, Gaussian elimination, Jacobi eigenvalues.
 * Textbook algorithms (Golub and Van Loan, "Matrix Computations", 4th ed.: 4.2 Cholesky,
 * 3.4 partial pivoting, 8.5 the cyclic Jacobi method), sized for n <= 16 where their
 * O(n^3) cost is a few microseconds and their robustness matters more than speed.
 */
#include "linalg.h"

#include "cmath.h"

int catacal__la_cholesky(double *a, int n)
{
	int i, j, k;

	if (n < 1 || n > CATACAL__LA_MAX)
		return -1;
	for (j = 0; j < n; j++) {
		double d = a[j * n + j];

		for (k = 0; k < j; k++)
			d -= a[j * n + k] * a[j * n + k];
		if (!(d > 0.0) || !cc_isfinite(d))
			return -1;
		d = cc_sqrt(d);
		a[j * n + j] = d;
		for (i = j + 1; i < n; i++) {
			double s = a[i * n + j];

			for (k = 0; k < j; k++)
				s -= a[i * n + k] * a[j * n + k];
			a[i * n + j] = s / d;
		}
		for (i = j + 1; i < n; i++)
			a[j * n + i] = 0.0;
	}
	return 0;
}

void catacal__la_cholesky_solve(const double *l, int n, double *b)
{
	int i, k;

	for (i = 0; i < n; i++) {
		double s = b[i];

		for (k = 0; k < i; k++)
			s -= l[i * n + k] * b[k];
		b[i] = s / l[i * n + i];
	}
	for (i = n - 1; i >= 0; i--) {
		double s = b[i];

		for (k = i + 1; k < n; k++)
			s -= l[k * n + i] * b[k];
		b[i] = s / l[i * n + i];
	}
}

int catacal__la_spd_inverse(double *a, int n)
{
	double l[CATACAL__LA_MAX * CATACAL__LA_MAX], col[CATACAL__LA_MAX];
	int i, j;

	if (n < 1 || n > CATACAL__LA_MAX)
		return -1;
	for (i = 0; i < n * n; i++)
		l[i] = a[i];
	if (catacal__la_cholesky(l, n))
		return -1;
	for (j = 0; j < n; j++) {
		for (i = 0; i < n; i++)
			col[i] = i == j ? 1.0 : 0.0;
		catacal__la_cholesky_solve(l, n, col);
		for (i = 0; i < n; i++)
			a[i * n + j] = col[i];
	}
	/* symmetrise the rounding */
	for (i = 0; i < n; i++)
		for (j = i + 1; j < n; j++)
			a[i * n + j] = a[j * n + i] = 0.5 * (a[i * n + j] + a[j * n + i]);
	return 0;
}

int catacal__la_solve(double *a, int n, double *b)
{
	int i, j, k;
	double scale = 0.0;

	if (n < 1 || n > CATACAL__LA_MAX)
		return -1;
	for (i = 0; i < n * n; i++)
		scale = cc_fabs(a[i]) > scale ? cc_fabs(a[i]) : scale;
	if (!(scale > 0.0) || !cc_isfinite(scale))
		return -1;
	for (k = 0; k < n; k++) {
		int p = k;
		double best = cc_fabs(a[k * n + k]);

		for (i = k + 1; i < n; i++)
			if (cc_fabs(a[i * n + k]) > best) {
				best = cc_fabs(a[i * n + k]);
				p = i;
			}
		if (!(best > 1e-14 * scale))
			return -1;
		if (p != k) {
			double t;

			for (j = 0; j < n; j++) {
				t = a[k * n + j];
				a[k * n + j] = a[p * n + j];
				a[p * n + j] = t;
			}
			t = b[k];
			b[k] = b[p];
			b[p] = t;
		}
		for (i = k + 1; i < n; i++) {
			double f = a[i * n + k] / a[k * n + k];

			for (j = k; j < n; j++)
				a[i * n + j] -= f * a[k * n + j];
			b[i] -= f * b[k];
		}
	}
	for (i = n - 1; i >= 0; i--) {
		double s = b[i];

		for (j = i + 1; j < n; j++)
			s -= a[i * n + j] * b[j];
		b[i] = s / a[i * n + i];
	}
	return 0;
}

int catacal__la_sym_eigen(double *a, int n, double *w, double *v)
{
	int i, j, k, sweep;

	if (n < 1 || n > CATACAL__LA_MAX)
		return -1;
	for (i = 0; i < n; i++)
		for (j = 0; j < n; j++)
			v[i * n + j] = i == j ? 1.0 : 0.0;
	for (sweep = 0; sweep < 100; sweep++) {
		double off = 0.0, diag = 0.0;

		for (i = 0; i < n; i++) {
			diag += a[i * n + i] * a[i * n + i];
			for (j = i + 1; j < n; j++)
				off += a[i * n + j] * a[i * n + j];
		}
		if (!cc_isfinite(off) || !cc_isfinite(diag))
			return -1;
		if (off <= 1e-30 * diag || off == 0.0)
			break;
		for (i = 0; i < n; i++)
			for (j = i + 1; j < n; j++) {
				double aij = a[i * n + j], theta, t, c, s;

				if (aij == 0.0)
					continue;
				theta = (a[j * n + j] - a[i * n + i]) / (2.0 * aij);
				t = (theta >= 0 ? 1.0 : -1.0) /
				    (cc_fabs(theta) + cc_sqrt(theta * theta + 1.0));
				c = 1.0 / cc_sqrt(t * t + 1.0);
				s = t * c;
				for (k = 0; k < n; k++) { /* columns i, j */
					double aki = a[k * n + i], akj = a[k * n + j];

					a[k * n + i] = c * aki - s * akj;
					a[k * n + j] = s * aki + c * akj;
				}
				for (k = 0; k < n; k++) { /* rows i, j */
					double aik = a[i * n + k], ajk = a[j * n + k];

					a[i * n + k] = c * aik - s * ajk;
					a[j * n + k] = s * aik + c * ajk;
				}
				for (k = 0; k < n; k++) {
					double vki = v[k * n + i], vkj = v[k * n + j];

					v[k * n + i] = c * vki - s * vkj;
					v[k * n + j] = s * vki + c * vkj;
				}
			}
	}
	if (sweep == 100)
		return -1;
	for (i = 0; i < n; i++)
		w[i] = a[i * n + i];
	/* sort ascending, moving the vectors along */
	for (i = 0; i < n; i++) {
		int m = i;

		for (j = i + 1; j < n; j++)
			if (w[j] < w[m])
				m = j;
		if (m != i) {
			double t = w[i];

			w[i] = w[m];
			w[m] = t;
			for (k = 0; k < n; k++) {
				t = v[k * n + i];
				v[k * n + i] = v[k * n + m];
				v[k * n + m] = t;
			}
		}
	}
	return 0;
}

void catacal__la_accumulate(double *ata, double *atb, const double *row, double y, double wt,
                           int n)
{
	int i, j;

	for (i = 0; i < n; i++) {
		double ri = wt * row[i];

		for (j = 0; j < n; j++)
			ata[i * n + j] += ri * row[j];
		if (atb)
			atb[i] += ri * y;
	}
}
