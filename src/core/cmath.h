/*
 * Internal to the core: libm functions by name, inlined where the compiler can.
 *
 * The core is compiled with -ffreestanding, which turns off GCC's built-in knowledge of
 * libm; without it sqrt() is an out-of-line call. __builtin_* restores the inline
 * instruction (with -fno-math-errno) and falls back to the libm call elsewhere.
 */
#ifndef CATACAL_CORE_CMATH_H
#define CATACAL_CORE_CMATH_H

#include <math.h>

#if defined(__GNUC__)
#define cc_sqrt(x) __builtin_sqrt(x)
#define cc_fabs(x) __builtin_fabs(x)
#define cc_floor(x) __builtin_floor(x)
#define cc_isfinite(x) __builtin_isfinite(x)
#define cc_isnan(x) __builtin_isnan(x)
#else
#define cc_sqrt(x) sqrt(x)
#define cc_fabs(x) fabs(x)
#define cc_floor(x) floor(x)
#define cc_isfinite(x) isfinite(x)
#define cc_isnan(x) isnan(x)
#endif

#define CC_PI 3.14159265358979323846

#endif /* CATACAL_CORE_CMATH_H */
