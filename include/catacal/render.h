/**
 * @file catacal/render.h
 * @brief Synthetic images with known truth (host): what the camera would see of the
 *        pattern, and the exact pixels of every intersection.
 *
 * Scene (DESIGN.md 2 frames): every pixel is sampled S x S times; each sample is
 * back-projected to a ray from F, expressed in R_w (psi and Delta applied) and intersected
 * with the pattern's cylinder (radius diameter_mm / 2, axis = Z_w). Where the ray meets
 * the printed band (Z_w from top_z_mm + margin_mm down to the bottom line - margin_mm)
 * it sees white paper, or ink within line_width_mm / 2 of a vertical line (measured
 * along the cylinder) or of a horizontal line; above or below the band it sees the
 * background. Samples beyond the mirror rim (an image radius) see the dark mirror mount;
 * samples inside the camera's own reflection (a smaller image radius) see the dark
 * central disc the detector starts from; samples inside an occluded sector (an image
 * azimuth wedge between the two radii: a support rod, a mast) see the occluder.
 *
 * Imaging, in this order: sample average -> illumination (gain * (1 + gradient . (u -
 * u0, v - v0) / rim) * (1 - vignetting (r / rim)^2), + offset) -> Gaussian blur ->
 * Gaussian noise -> salt and pepper -> rounding to 8 bits with clamping. All randomness
 * (noise, salt and pepper, clutter) comes from one catacal_rng seeded with `seed`: the same
 * inputs give the same bytes.
 */
#ifndef CATACAL_RENDER_H
#define CATACAL_RENDER_H

#include <stdint.h>

#include "image.h"
#include "model.h"
#include "params.h"
#include "pattern.h"

#ifdef __cplusplus
extern "C" {
#endif

/** Most occluded sectors a render can have. */
#define CATACAL_RENDER_MAX_OCCLUDERS 4

/** How to render. Lengths in px, gray levels in 0..255, angles in rad. */
struct catacal_render_options {
	int width;            /**< image width, px; default 640 */
	int height;           /**< image height, px; default 480 */
	int supersample;      /**< S, samples per pixel side, 1 .. 16; default 4 */
	double rim_radius_px; /**< mirror rim image radius; <= 0: 0.98 x the asymptote radius
	                           (default 0) */
	double disc_radius_px; /**< radius of the camera's reflection; <= 0: 0.104 alpha
	                            (default 0; hides the paper's 6th circle, shows the 5th) */
	double paper;         /**< white paper, default 225 */
	double ink;           /**< printed lines, default 30 */
	double mount;         /**< mirror mount beyond the rim, default 12 */
	double disc;          /**< camera reflection, default 8 */
	double background;    /**< beyond the band, uniform level; default 120 */
	int clutter;          /**< 0: uniform background; 1: seeded random blocks of gray
	                           around `background` (+-80), fixed in the world; default 0 */
	double gain;          /**< illumination gain, default 1 */
	double offset;        /**< added after the gain, default 0 */
	double gradient[2];   /**< relative gain change per rim radius along u and v; default 0 */
	double vignetting;    /**< relative gain loss at the rim radius, 0 .. 1; default 0 */
	double blur_sigma_px; /**< Gaussian blur, 0 (none) .. 10; default 0 */
	double noise_sigma;   /**< Gaussian sensor noise, gray levels, 0 .. 100; default 0 */
	double salt_pepper;   /**< fraction of pixels forced to 0 or 255, 0 .. 0.5; default 0 */
	int occluders;        /**< number of occluded sectors, 0 .. CATACAL_RENDER_MAX_OCCLUDERS */
	double occluder_azimuth[CATACAL_RENDER_MAX_OCCLUDERS]; /**< wedge centre: image azimuth
	                                                            atan2(v - v0, u - u0) */
	double occluder_width[CATACAL_RENDER_MAX_OCCLUDERS];   /**< wedge width, 0 .. pi/2 */
	double occluder_level; /**< gray level of the occluders, default 20 */
	uint64_t seed;        /**< seeds the one generator; default 1 */
};

/** Fill @p o with the defaults listed in the struct. */
CATACAL_API void catacal_render_options_default(struct catacal_render_options *o);

/**
 * Validate options against the limits listed in the struct.
 * @return CATACAL_OK, CATACAL_E_INVAL or CATACAL_E_RENDER (with a message naming the
 *         option in @p diag).
 */
CATACAL_API int catacal_render_options_check(const struct catacal_render_options *o,
                                             struct catacal_diag *diag);

/**
 * Render the image the camera would see (host; allocates).
 * @param[out] img GREY8 of o->width x o->height; free with catacal_image_free().
 * @return CATACAL_OK, a model or pattern code, CATACAL_E_RENDER (bad options),
 *         CATACAL_E_RENDER_SCENE (no intersection of the pattern is visible: the pattern
 *         is entirely outside the mirror or the image) or CATACAL_E_NOMEM.
 */
CATACAL_API int catacal_render(const struct catacal_model *m, const struct catacal_pattern *p,
                               const struct catacal_render_options *o,
                               struct catacal_image *img, struct catacal_diag *diag);

/**
 * The noiseless scene as floats (host): samples averaged, illumination and blur applied,
 * before noise, salt and pepper and quantisation. @p out holds width * height floats,
 * row-major. Same return codes as catacal_render(). Useful as a reference image and to
 * check the supersampling's convergence.
 */
CATACAL_API int catacal_render_float(const struct catacal_model *m,
                                     const struct catacal_pattern *p,
                                     const struct catacal_render_options *o, float *out,
                                     struct catacal_diag *diag);

/* ---- ground truth ---------------------------------------------------------------------- */

/** One intersection of the pattern, projected exactly. */
struct catacal_truth_point {
	int line;     /**< vertical line j */
	int circle;   /**< circle i (0 = top, Z_w = top_z_mm) */
	double pw[3]; /**< R_w, mm */
	double px[2]; /**< exact projection (u, v); (0, 0) if it has none */
	int visible;  /**< 1 if a detector can see it: projects validly, lies inside the image
	                   by 2 px, between disc_radius + 2 px and rim_radius - 2 px from the
	                   centre, and not within 2 px of an occluded sector */
};

/** What a render was made from and where every intersection is. */
struct catacal_truth {
	struct catacal_params params;       /**< the model and image size (no sd, no residuals) */
	struct catacal_pattern pattern;     /**< the pattern */
	int npoints;                        /**< vertical_lines * horizontal_lines */
	int nvisible;                       /**< points with visible = 1 */
	struct catacal_truth_point *points; /**< line-major: index j * horizontal_lines + i */
};

/**
 * Compute the truth of a scene (host; allocates points). Same validation as
 * catacal_render(), including CATACAL_E_RENDER_SCENE when nothing is visible.
 * Free with catacal_truth_free().
 */
CATACAL_API int catacal_truth_make(const struct catacal_model *m,
                                   const struct catacal_pattern *p,
                                   const struct catacal_render_options *o,
                                   struct catacal_truth *t, struct catacal_diag *diag);

/** Release the points of @p t (NULL is fine). */
CATACAL_API void catacal_truth_free(struct catacal_truth *t);

/**
 * Write a truth file atomically: `catacal_truth = 1`, the `*.params` keys, the
 * `*.pattern` keys, then one `point = j i X_w Y_w Z_w u v visible` line per intersection
 * (17 significant digits).
 */
CATACAL_API int catacal_truth_write(const char *path, const struct catacal_truth *t,
                                    struct catacal_diag *diag);

/** Read a truth file (validated like the `*.params` and `*.pattern` readers). */
CATACAL_API int catacal_truth_read(const char *path, struct catacal_truth *t,
                                   struct catacal_diag *diag);

#ifdef __cplusplus
}
#endif

#endif /* CATACAL_RENDER_H */
