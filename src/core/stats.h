/*
 * Internal to the core: order statistics of small arrays (selection, median, MAD), in
 * float for the detector's scratch and in double for the solvers. Nothing allocates; each
 * function reorders its array in place. Not exported from the shared library.
 */
#ifndef CATACAL_CORE_STATS_H
#define CATACAL_CORE_STATS_H

/**
 * The @p k-th smallest of a[0..n-1], 0 <= k < n, n >= 1: Hoare's selection (C. A. R.
 * Hoare, "Algorithm 65: Find", CACM 4(7), 1961) with the middle element as pivot.
 * Reorders @p a so that a[i] <= a[k] for i < k and a[i] >= a[k] for i > k. Expected
 * O(n); the middle pivot keeps sorted and reversed input linear, and no input here is
 * adversarial. NaNs are not allowed.
 */
float catacal__select_f(float *a, int n, int k);
double catacal__select_d(double *a, int n, int k);

/**
 * Median of a[0..n-1], n >= 1 (reorders @p a): the middle element for odd n, the mean of
 * the two middle ones for even n (in the array's precision).
 */
float catacal__median_f(float *a, int n);
double catacal__median_d(double *a, int n);

/**
 * 1.4826 x the median absolute deviation of x[0], x[stride], ... x[(n-1) stride] from
 * @p centre: a robust standard deviation (1.4826 = 1 / Phi^-1(3/4) makes it consistent for
 * a normal distribution). @p scratch holds n doubles; n >= 1.
 */
double catacal__mad_d(const double *x, int stride, int n, double centre, double *scratch);

#endif /* CATACAL_CORE_STATS_H */
