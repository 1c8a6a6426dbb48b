/*
 * Synthetic correspondences for the solver suites and benchmarks: the paper's pattern
 * seen through a known model, with optional Gaussian pixel noise.
 */
#ifndef CATACAL_TEST_SYNTH_H
#define CATACAL_TEST_SYNTH_H

#include "catacal/model.h"
#include "catacal/pattern.h"
#include "catacal/rng.h"

/**
 * The intersections of the paper's pattern (55 mm, 10 mm spacing) with @p lines vertical
 * lines and @p circles circles (Z_w = 0, -10, ...) that project through @p m, with noise
 * of @p sigma px on u and v drawn from @p r (may be NULL when sigma is 0). @p out holds
 * lines * circles points. Returns how many were written.
 */
int synth_points(const struct catacal_model *m, int lines, int circles, double sigma,
                 struct catacal_rng *r, struct catacal_point *out);

/**
 * A random model whose parameters are all well away from 0 (so relative errors mean
 * something): k in [2.3, 12], alpha in [150, 900] px, centre in [150, 600] px,
 * |dx|, |dy| in [0.2, 2] mm, |dz| in [1, 8] mm, |psi| in [0.2, 3.0] rad, aspect 1.
 */
void synth_random_model(struct catacal_rng *r, struct catacal_model *m);

/** The paper's setup: Table 4 model, 17 lines x 5 visible circles = 85 points. */
int synth_paper(double sigma, struct catacal_rng *r, struct catacal_model *m,
                struct catacal_point out[85]);

#endif /* CATACAL_TEST_SYNTH_H */
