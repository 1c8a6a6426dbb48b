/*
 * Internal to the core's solvers (not exported).
 */
#ifndef CATACAL_CORE_SOLVE_INTERNAL_H
#define CATACAL_CORE_SOLVE_INTERNAL_H

/** @p a wrapped into [-pi, pi). */
double catacal_solve_wrap_pi(double a);

#endif /* CATACAL_CORE_SOLVE_INTERNAL_H */
