/*
 * Internal to the core's detector (detect.c, detect_fit.c): shared helpers. Not exported.
 */
#ifndef CATACAL_CORE_DETECT_INTERNAL_H
#define CATACAL_CORE_DETECT_INTERNAL_H

/** Median of a[0..n-1], n >= 1 (reorders a). */
float catacal_detect_median_(float *a, int n);

#endif /* CATACAL_CORE_DETECT_INTERNAL_H */
