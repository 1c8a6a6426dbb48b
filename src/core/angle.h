/*
 * Internal to the core: wrapping angles (radians) into one turn. Static inline, for the
 * detector's inner loops and the solvers alike. Not exported from the shared library.
 */
#ifndef CATACAL_CORE_ANGLE_H
#define CATACAL_CORE_ANGLE_H

#include "cmath.h"

/** @p a wrapped into [0, 2 pi); a finite @p a that rounds to 2 pi gives 0. */
static inline double catacal__wrap_2pi(double a)
{
	const double two_pi = 2.0 * CC_PI;

	a -= two_pi * cc_floor(a / two_pi);
	return a >= two_pi ? 0.0 : a;
}

/** @p a wrapped into [-pi, pi); @p a already in range is returned as it is. */
static inline double catacal__wrap_pi(double a)
{
	const double two_pi = 2.0 * CC_PI;

	if (a >= -CC_PI && a < CC_PI)
		return a;
	a -= two_pi * cc_floor((a + CC_PI) / two_pi);
	/* the subtraction rounds: for some a (-122.52211349000193 is one) it lands an ulp
	 * outside; the angle is then -pi to within rounding */
	return a >= -CC_PI && a < CC_PI ? a : -CC_PI;
}

/** a - b wrapped into [-pi, pi) (through catacal__wrap_2pi, as the detector compares). */
static inline double catacal__angle_diff(double a, double b)
{
	return catacal__wrap_2pi(a - b + CC_PI) - CC_PI;
}

#endif /* CATACAL_CORE_ANGLE_H */
