/**
 * @file catacal/render.h
 * @brief Synthetic images with known truth (host): what the camera would see of the
 *        pattern, and the exact pixels of every intersection.
 *
 * Thread safety: reentrant: each render works on its own options, generator and image.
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
 *
 * Real cameras and targets (the options after `seed`, all off by default: with them off
 * the renders and truths are the ones above, byte for byte). A sample's pixel is first
 * undistorted (the lens, OpenCV radtan, inverted by Newton's method), then:
 * - aligned mirror: the closed-form back-projection from F;
 * - misaligned mirror (tilt or pinhole offset): a real ray is traced from the pinhole at
 *   (0, 0, -c) + offset along (x, y, 1) (camera axes = R_c's, principal point (u0, v0)),
 *   intersected with the mirror, the upper sheet (2Z + c > 0) of the hyperboloid
 *       (2Z + c)^2 - 2 (k - 2)(X^2 + Y^2) = c^2 (k - 2) / k
 *   in the mirror's frame (foci at F = 0 and (0, 0, -c); this is the surface whose
 *   single-viewpoint projection is the model's, for any c), rotated by mirror_tilt about
 *   F, and reflected. The mirror's rim is then where the aligned mirror meets the rim
 *   radius, or 0.95 of the glass's radius if that is smaller; the dark disc is the camera
 *   body (the disc's radius seen from the aligned mirror) wherever the reflected ray
 *   comes back to the pinhole's plane;
 * - the ray in R_w meets the strip's cylinder (radius (diameter_mm + diameter_error_mm)
 *   / 2, axis tilted by pattern_tilt) in strip coordinates: along the strip t and across
 *   it h (rotated by the helix angle atan(pitch / circumference)), the strip 2 pi R -
 *   seam_mm long starting half a gap after the seam, its N_v lines evenly spaced on it,
 *   where the ends overlap the strip's start seen (it lies on the glass);
 * - image-space layers in front: the wedges (occluders) and the bars and cables.
 * Then the highlight (added after the illumination), the blur (sigma growing to the rim
 * with defocus_rim_px), the rotational motion blur, and the sensor: exposure, tints, the
 * RGGB mosaic, shot and read noise, the Gaussian noise, salt and pepper, 8 bits, the
 * bilinear demosaic, RGB24 or its luminance, and the JPEG round trip.
 *
 * The truth of such a scene: each crossing's pixel is where the centres of its two lines
 * are seen, found by Newton's method on the pixel through the same back-projection the
 * renderer samples with (the closed-form projection, lens applied, as the start); the
 * motion and defocus blurs are symmetric and leave it in place. Crossings that do not
 * converge (hidden under the seam's overlap, outside the mirror) have no projection.
 */
#ifndef CATACAL_RENDER_H
#define CATACAL_RENDER_H

#include <stdint.h>

#include "corners.h"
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

	/*
	 * ---- real cameras and targets (issue 10, 11): every value 0 / off by default, which
	 * renders exactly what the fields above render. Whatever is drawn at random (line
	 * width phases, windows, bars, the highlight's place) comes from `seed`. ----
	 */
	/* the camera lens, OpenCV's radtan convention on the normalised pinhole coordinates
	   x = (u - u0) / alpha, y = (v - v0) / (aspect alpha) of the undistorted image:
	   x_d = x (1 + k1 r^2 + k2 r^4) + 2 p1 x y + p2 (r^2 + 2 x^2),
	   y_d = y (1 + k1 r^2 + k2 r^4) + p1 (r^2 + 2 y^2) + 2 p2 x y,  r^2 = x^2 + y^2;
	   the pixel aspect is the model's `aspect` */
	double lens_k1;        /**< radial, -1 .. 1 */
	double lens_k2;        /**< radial, -1 .. 1 */
	double lens_p1;        /**< tangential, -0.1 .. 0.1 */
	double lens_p2;        /**< tangential, -0.1 .. 0.1 */
	double defocus_rim_px; /**< defocus growing to the rim: blur sigma(r) = blur_sigma_px +
	                            defocus_rim_px (r / rim)^2, 0 .. 10 */
	double motion_blur;    /**< rotational motion blur: total angle swept about (u0, v0)
	                            during the exposure, rad, 0 .. 0.1 */
	/* a misaligned mirror: real rays are traced (pinhole, hyperboloid, reflection) */
	double mirror_c_mm;    /**< distance between the mirror's foci, mm; <= 0: 30 (only used
	                            when the mirror is misaligned) */
	double mirror_tilt;    /**< rotation of the mirror about its focus F, rad, 0 .. 0.2 */
	double mirror_tilt_azimuth; /**< direction in R_c towards which the mirror axis tilts */
	double pinhole_offset_mm[3]; /**< camera pinhole minus its ideal place (0, 0, -c), in
	                                  R_c: lateral x, y and axial z, mm, each -5 .. 5 */
	/* the target as people make it */
	double pattern_tilt[2]; /**< strip axis rotated about X_w, then Y_w (about R_w's
	                             origin), rad, each -0.2 .. 0.2 */
	double helix_pitch_mm; /**< helical wrap: the lines rise this much per turn, -20 .. 20 */
	double seam_mm;        /**< where the strip's ends meet: a gap (> 0, bare glass) or an
	                            overlap (< 0), mm, -20 .. 20; the other cells shrink or grow
	                            evenly (the strip is 2 pi R - seam long) */
	double seam_azimuth;   /**< R_w azimuth of the seam, rad; it is moved to the middle
	                            between the two lines nearest to it */
	double diameter_error_mm; /**< the render's cylinder is diameter_mm + this, -10 .. 10 */
	double line_width_var; /**< relative line width change along the print (smooth, per
	                            line phases from the seed), 0 .. 0.9 */
	/* photometry */
	double exposure_ev;    /**< exposure change, stops (x 2^ev before clipping), -4 .. 4 */
	double full_well;      /**< shot noise: electrons at gray level 255 (at iso_gain 1);
	                            0: none, else 100 .. 1e6 */
	double iso_gain;       /**< sensor gain: electrons per gray level / iso_gain; 0 or 1 ..
	                            64 (0: 1) */
	double read_noise_e;   /**< read noise, electrons rms (needs full_well), 0 .. 1000 */
	int bayer;             /**< 1: an RGGB Bayer mosaic, bilinear demosaic; default 0 */
	int colour;            /**< 1: catacal_render() gives RGB24 (else the luminance
	                            0.299 R + 0.587 G + 0.114 B as GREY8); default 0 */
	double tint[3];        /**< white balance gains of R, G, B, 0 .. 4 each; all 0: 1 */
	double light_ratio;    /**< a one-sided light: the illumination is multiplied by
	                            light_ratio^(((u - u0, v - v0) . l) / (2 rim)), l the unit
	                            vector at light_azimuth (image azimuth): ratio light_ratio
	                            between the bright and the dark side of the rim; 0 (off) or
	                            1 .. 1000 */
	double light_azimuth;  /**< where the light comes from, rad (image azimuth) */
	double highlight;      /**< specular highlight on the mirror: peak gray levels added,
	                            0 .. 1000; place and size from the seed */
	int windows;           /**< bright windows seen in the mirror outside the band, 0 .. 8 */
	int dark_objects;      /**< dark objects seen in the mirror outside the band, 0 .. 8 */
	int bars;              /**< support bars across the image (straight, 3 .. 12 px wide at
	                            640x480, scaled with the image), 0 .. 4 */
	int cables;            /**< cables across the image (straight, 1 .. 2.5 px wide at
	                            640x480), 0 .. 4 */
	int jpeg_quality;      /**< JPEG compression round trip, 0 (none) or 1 .. 100 */
	int jpeg_subsampling;  /**< chroma of the JPEG: 444, 422 or 420; 0: 420 */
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
	                   centre, and not within 2 px of an occluded sector (or a bar) */
	double margin; /**< px from the nearest edge a detector cannot see across (image border,
	                    disc, rim, occluder, bar); -1 if it has no projection (truth format
	                    1: -1 when invisible, 2 when visible) */
	double pr[3]; /**< where the crossing really is in R_w, mm (diameter error, strip tilt,
	                   helix, seam applied; = pw in truth format 1) */
};

/** What a render was made from and where every intersection is. */
struct catacal_truth {
	struct catacal_params params;       /**< the model and image size (no sd, no residuals) */
	struct catacal_pattern pattern;     /**< the pattern */
	int npoints;                        /**< vertical_lines * horizontal_lines */
	int nvisible;                       /**< points with visible = 1 */
	struct catacal_truth_point *points; /**< line-major: index j * horizontal_lines + i */
	struct catacal_render_options render; /**< the render's options; a truth file carries
	                                           the geometric ones (lens, mirror, strip; the
	                                           others are the defaults when read) */
};

/**
 * The real ray that pixel (@p u, @p v) of a render sees: through the lens (undistorted),
 * from the pinhole to the mirror and reflected (traced when the mirror is misaligned, the
 * closed form otherwise), expressed in R_w (the pattern's nominal frame).
 * @param[out] origin where the ray leaves the mirror (F for an aligned mirror), mm.
 * @param[out] dir    unit direction.
 * @return CATACAL_OK, the validation codes of catacal_render(), or CATACAL_E_RENDER_SCENE
 *         if the pixel sees no mirror (beyond the asymptote, or the lens cannot be
 *         inverted there).
 */
CATACAL_API int catacal_render_ray(const struct catacal_model *m,
                                   const struct catacal_pattern *p,
                                   const struct catacal_render_options *o, double u, double v,
                                   double origin[3], double dir[3], struct catacal_diag *diag);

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
 * Write a truth file atomically: `catacal_truth = 2`, the `*.params` keys, the
 * `*.pattern` keys, the render's geometric options (`render_lens = k1 k2 p1 p2`,
 * `render_defocus_rim_px`, `render_motion_blur_rad`, `render_mirror_c_mm`,
 * `render_mirror_tilt_rad = tilt azimuth`, `render_pinhole_offset_mm = x y z`,
 * `render_pattern_tilt_rad = about_x about_y`, `render_helix_pitch_mm`,
 * `render_seam_mm = gap azimuth_rad`, `render_diameter_error_mm`, `render_line_width_var`),
 * then one `point = j i X_w Y_w Z_w u v visible margin Xr Yr Zr` line per intersection
 * (17 significant digits): the labels' nominal R_w point, where the crossing appears in
 * the image, the visibility, its margin (px) and where the crossing really is (R_w, mm).
 * Format 1 (`point = j i X_w Y_w Z_w u v visible`, no render keys) is still read.
 */
CATACAL_API int catacal_truth_write(const char *path, const struct catacal_truth *t,
                                    struct catacal_diag *diag);

/** Read a truth file (validated like the `*.params` and `*.pattern` readers). */
CATACAL_API int catacal_truth_read(const char *path, struct catacal_truth *t,
                                   struct catacal_diag *diag);

/* ---- a planar checkerboard seen in the mirror (host) ----------------------------------- */

/**
 * A planar checkerboard for catacal_render_board(): (cols + 1) x (rows + 1) squares with
 * a white margin, inner corner (i, j) at board point (i, j) * square_mm (the corner file's
 * labelling, catacal/corners.h), placed in R_w.
 */
struct catacal_render_board {
	int cols;              /**< inner corners along i, 2 .. CATACAL_CORNERS_MAX_SIDE */
	int rows;              /**< inner corners along j */
	double square_mm;      /**< square size, mm, > 0 */
	double margin_squares; /**< white margin around the squares, in squares, 0 .. 5
	                            (default 0.5) */
	double centre[3];      /**< centre of the inner-corner grid in R_w, mm (default
	                            (300, 0, -100): beside and below the mirror) */
	double roll;           /**< rotation about the board's normal, rad (|roll| <= 10) */
	double tilt[2];        /**< the board faces F (its normal points at the mirror's focus
	                            Delta, its i axis horizontal), then is rotated by roll, then
	                            tilted about its i axis by tilt[0] and about its j axis by
	                            tilt[1], rad, each |t| <= 1.3 */
	double white;          /**< gray level of the white squares and margin; < 0: the render
	                            options' paper (default -1) */
	double black;          /**< of the black squares; < 0: the options' ink (default -1) */
};

/** Defaults (listed in the struct) for a board of @p cols x @p rows inner corners. */
CATACAL_API void catacal_render_board_default(struct catacal_render_board *b, int cols,
                                              int rows, double square_mm);

/**
 * Where board point (@p x, @p y) (mm, in the board's plane; corner (i, j) is at (i, j) *
 * square_mm) lies in R_w, mm.
 * @return CATACAL_OK or CATACAL_E_INVAL (NULL, or the board's centre at the focus).
 */
CATACAL_API int catacal_render_board_point(const struct catacal_model *m,
                                           const struct catacal_render_board *b, double x,
                                           double y, double pw[3]);

/**
 * Render a planar checkerboard seen in the mirror (host; allocates), with the truth of
 * every corner: the image position by the model's own projection (catacal_model_project(),
 * the model's lens included). Each pixel is the average of S x S samples whose rays
 * (catacal_model_backproject_world()) meet the board's plane; beyond the rim radius the
 * mirror mount, inside the disc radius the camera's reflection, elsewhere the options'
 * uniform background. Of the options, the image size, supersample, rim and disc radii, the
 * levels (paper, ink, background, mount, disc), gain, offset, blur, noise, salt and
 * pepper, seed and JPEG round trip are used; the others (the cylinder's strip, the
 * misaligned mirror, the sensor models) do not apply to a board.
 * @param[out] img   GREY8 of o->width x o->height, or NULL for the truth alone.
 * @param[out] truth the corners 3 px or more inside the image and the rim and outside the
 *                   disc (sigma 0),
 *                   malloc'd, or NULL.
 * @return CATACAL_OK, CATACAL_E_INVAL, a model code, CATACAL_E_RENDER (options or board
 *         out of range), CATACAL_E_RENDER_SCENE (no corner seen) or CATACAL_E_NOMEM.
 */
CATACAL_API int catacal_render_board(const struct catacal_model *m,
                                     const struct catacal_render_board *b,
                                     const struct catacal_render_options *o,
                                     struct catacal_image *img,
                                     struct catacal_corner_view *truth,
                                     struct catacal_diag *diag);

#ifdef __cplusplus
}
#endif

#endif /* CATACAL_RENDER_H */
