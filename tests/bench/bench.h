/*
 * Helpers for the benchmark programs (make bench): a monotonic clock and the median of
 * repeated runs. Benchmarks print tables; they assert nothing about time.
 */
#ifndef CATACAL_BENCH_H
#define CATACAL_BENCH_H

#include <stdlib.h>
#include <time.h>

static inline double bench_now(void)
{
	struct timespec ts;

	clock_gettime(CLOCK_MONOTONIC, &ts);
	return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static int bench_cmp_double(const void *a, const void *b)
{
	double x = *(const double *)a, y = *(const double *)b;

	return (x > y) - (x < y);
}

/* Median of n values (sorts them). */
static inline double bench_median(double *v, int n)
{
	qsort(v, (size_t)n, sizeof *v, bench_cmp_double);
	return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

/* Keep a value alive so the compiler cannot drop the work that made it. */
static volatile double bench_sink;

#endif /* CATACAL_BENCH_H */
