/*
 * Synthetic planar-board views for the planar suite and the planar Monte Carlo: a board
 * of cols x rows corners placed around a catadioptric camera, projected through a model
 * (catacal/planar.h), with Gaussian pixel noise.
 */
#ifndef CATACAL_TESTS_PLANAR_SYNTH_H
#define CATACAL_TESTS_PLANAR_SYNTH_H

#include "catacal/planar.h"
#include "catacal/rng.h"

/** A VMR-like camera: 1024 x 768, xi 0.85, gamma 250 px, aspect 1.01, a small lens. */
void ps_model(struct catacal_model *m, int with_lens);

/**
 * Place @p nviews boards (cols x rows corners, square mm) at random around the camera
 * (azimuths spread over the circle, elevations -45 .. +5 deg, 250 .. 500 mm away, tilted
 * up to 35 deg), keeping only placements whose every corner projects inside a width x
 * height image, and fill @p obs (cols * rows * nviews entries) with the exact pixels plus
 * noise of @p sigma px. @p views get enabled = 1 and the true poses.
 * @return the number of observations, or -1 if no placement was found for a view.
 */
int ps_views(const struct catacal_model *m, int width, int height, int cols, int rows,
             double square, int nviews, double sigma, struct catacal_rng *rng,
             struct catacal_planar_obs *obs, struct catacal_planar_view *views);

/**
 * The points of cylinder pattern @p pat seen by @p m (its pose dx .. tilts) inside a width x
 * height image (2 px from the border, 30 px from the centre), plus noise of @p sigma px,
 * into @p pts (at most @p max). @return how many.
 */
int ps_cylinder(const struct catacal_model *m, const struct catacal_pattern *pat, int width,
                int height, double sigma, struct catacal_rng *rng, struct catacal_point *pts,
                int max);

/** The cylinder pattern and pose ps_cylinder() is used with in the joint tests: 24 lines,
 *  8 circles 12 mm apart on a 110 mm glass, F 30 mm below the top circle. */
void ps_cylinder_setup(struct catacal_pattern *pat, struct catacal_model *m);

#endif
