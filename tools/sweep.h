/*
 * The seeded sweep of scenes the detector is measured on (not part of the library; used by
 * the detection benchmark and the detection tests): random cameras and imaging conditions
 * within the ranges of issue 4.
 */
#ifndef CATACAL_TOOL_SWEEP_H
#define CATACAL_TOOL_SWEEP_H

#include <stdint.h>

#include "catacal.h"

/** Ranges of the sweep. */
struct sweep_ranges {
	int width, height;       /* image size, px */
	double k_lo, k_hi;       /* mirror parameter */
	double fill_lo, fill_hi; /* top circle's image diameter / image height */
	double centre_max_px;    /* (u0, v0) within this distance of the image centre */
	double delta_xy_max_mm;  /* |(dx, dy)| */
	double dz_lo, dz_hi;     /* mm */
	double noise_lo, noise_hi; /* gray levels */
	double blur_lo, blur_hi; /* px */
	double gradient_max;     /* |gradient u|, |gradient v| per rim radius */
	double vignetting_max;   /* 0 .. 1 */
	int occluders_max;       /* 0 .. 2 sectors */
	double occluder_deg_lo, occluder_deg_hi; /* widths */
	double clutter_fraction; /* share of scenes with a cluttered background */
};

/** Issue 4's ranges at 640x480 (see the implementation for the values). */
void sweep_ranges_default(struct sweep_ranges *s);

/**
 * Scene @p index of the sweep seeded by @p seed: fills the model and the render options
 * (everything drawn from one catacal_rng seeded with seed * 1000003 + index). The render's
 * own seed is set too. @p fill_out (may be NULL) receives the fill drawn.
 */
void sweep_scene(const struct sweep_ranges *s, const struct catacal_pattern *pat, uint64_t seed,
                 int index, struct catacal_model *m, struct catacal_render_options *o,
                 double *fill_out);

#endif /* CATACAL_TOOL_SWEEP_H */
