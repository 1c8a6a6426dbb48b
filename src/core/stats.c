/*
 * Order statistics of small arrays (stats.h): selection and median written once, for float
 * and double, through STATS_KERNELS; the MAD built on them.
 */
#include "stats.h"

#include "cmath.h"

/* Selection and median for element type T, as stats.h states them. Hoare's partition:
 * after select, a[0..k-1] <= a[k] <= a[k+1..n-1]; so for even n the lower middle element
 * is the largest of a[0..n/2-1] once a[n/2] is in place (one pass, not a second select). */
#define STATS_KERNELS(T, select, median)                                                   \
	T select(T *a, int n, int k)                                                           \
	{                                                                                      \
		int lo = 0, hi = n - 1;                                                            \
                                                                                               \
		while (lo < hi) {                                                                  \
			T pivot = a[lo + (hi - lo) / 2];                                           \
			int i = lo, j = hi;                                                        \
                                                                                               \
			while (i <= j) {                                                           \
				while (a[i] < pivot)                                               \
					i++;                                                       \
				while (a[j] > pivot)                                               \
					j--;                                                       \
				if (i <= j) {                                                      \
					T t = a[i];                                                \
                                                                                               \
					a[i] = a[j];                                               \
					a[j] = t;                                                  \
					i++;                                                       \
					j--;                                                       \
				}                                                                  \
			}                                                                          \
			if (k <= j)                                                                \
				hi = j;                                                            \
			else if (k >= i)                                                           \
				lo = i;                                                            \
			else                                                                       \
				break;                                                             \
		}                                                                                  \
		return a[k];                                                                       \
	}                                                                                          \
                                                                                               \
	T median(T *a, int n)                                                                  \
	{                                                                                      \
		T hi = select(a, n, n / 2), lo;                                                    \
		int i;                                                                             \
                                                                                               \
		if (n & 1)                                                                         \
			return hi;                                                                 \
		lo = a[0];                                                                         \
		for (i = 1; i < n / 2; i++)                                                        \
			if (a[i] > lo)                                                             \
				lo = a[i];                                                         \
		return (T)0.5 * (lo + hi);                                                         \
	}

STATS_KERNELS(float, catacal__select_f, catacal__median_f)
STATS_KERNELS(double, catacal__select_d, catacal__median_d)

double catacal__mad_d(const double *x, int stride, int n, double centre, double *scratch)
{
	int i;

	for (i = 0; i < n; i++)
		scratch[i] = cc_fabs(x[i * stride] - centre);
	return 1.4826 * catacal__median_d(scratch, n);
}
