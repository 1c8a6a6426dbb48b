/*
 * Scenes for the detector's robustness tests: a catacal_render() image post-processed with
 * what the renderer does not draw (yet) — a line width varying along the print, a seam gap
 * in the strip, a defocus growing towards the rim, a rotational motion blur — and the
 * negative scenes (a planar checkerboard seen in the mirror). Each comes with its truth.
 */
#ifndef CATACAL_TEST_DETECT_SCENES_H
#define CATACAL_TEST_DETECT_SCENES_H

#include "catacal.h"

struct dscene {
	struct catacal_model m;
	struct catacal_pattern pat;
	struct catacal_render_options o; /* blur_sigma_px and noise are applied after the
	                                    post-processing below */
	int width_sectors;          /* > 1: the line width varies along the print, sector by
	                               sector of image azimuth, from width_lo to width_hi mm */
	double width_lo, width_hi;
	double seam_gap_mm;         /* > 0: the strip's ends leave a gap (needs dx = dy = 0):
	                               every cell shrinks so that one spacing is cell + gap, and
	                               the glass shows through the gap (background level) */
	double seam_azimuth;        /* image azimuth of the gap's start, rad */
	double defocus_rim_px;      /* > 0: extra Gaussian blur growing as (r / rim)^2 up to this
	                               sigma at the rim radius */
	double rot_blur_deg;        /* > 0: rotational motion blur about (u0, v0), total angle */
	double light_px;            /* > 0: a one-sided light: the illumination falls off as
	                               exp(-d / light_px) with d the distance from (u0, v0)
	                               along light_azimuth (brighter behind, clipped at 255) */
	double light_azimuth;
	int checkerboard;           /* 1: no cylinder, a planar checkerboard (the plane X_w =
	                               checker_dist_mm, 20 mm squares) seen in the mirror */
	double checker_dist_mm;
};

/** Defaults: the modern-640x480 camera (k 3.92, alpha 391.44, Delta (0.6, -0.4, -3.7)),
 *  the paper's pattern, noise 2, blur 0.7, nothing else. */
void dscene_default(struct dscene *s);

/** Render @p s into @p img (GREY8, allocated) and its truth @p t (may be NULL; not for
 *  the checkerboard). @return CATACAL_OK or the renderer's code. */
int dscene_make(const struct dscene *s, struct catacal_image *img, struct catacal_truth *t);

#endif /* CATACAL_TEST_DETECT_SCENES_H */
