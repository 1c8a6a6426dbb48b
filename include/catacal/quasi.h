/**
 * @file catacal/quasi.h
 * @brief The quasi-central camera: the single-viewpoint model plus the mirror's pose
 *        relative to the camera (core, freestanding).
 *
 * Thread safety: pure functions of caller-owned values: thread-safe.
 *
 * Geometry (R_c as in catacal/model.h: origin at the mirror's focus F, +Z up):
 *
 * - The mirror is the upper sheet (2Z + c > 0) of the hyperboloid
 *       (2Z + c)^2 - 2 (k - 2)(X^2 + Y^2) = c^2 (k - 2) / k
 *   in its own frame (foci at F and (0, 0, -c)), rotated about F by the rotation vector
 *   (tilt[0], tilt[1], 0) of R_c: the mirror axis points along
 *   (sin t cos a, sin t sin a, cos t) with t = |tilt| and tilt = t (-sin a, cos a).
 * - The camera pinhole is at (pinhole[0], pinhole[1], -c) in R_c; the camera's axes are
 *   R_c's, its principal point (u0, v0), focal alpha along u and aspect * alpha along v.
 * - A pixel's ray: the pinhole ray along (x, y, 1) meets the mirror at M and is reflected;
 *   the ray leaves M (not F). Without a camera lens (x, y) = ((u - u0) / alpha, (v - v0) /
 *   (aspect alpha)); with one (m.lens, a fixed input calibrated beforehand, catacal/model.h)
 *   those are its distorted coordinates, undistorted first (catacal_model_lens_undistort()):
 *   back-projection undistorts then traces, forward projection solves for the pinhole
 *   ray's (x, y) and then applies the lens (catacal_model_lens_distort()).
 *
 * With tilt = pinhole = 0 every ray passes through F and the projection is
 * catacal_model_project()'s for any c (DESIGN.md 3). Otherwise the rays' origins are
 * points of the mirror, whose size is set by c in mm, while the pattern and the pose are
 * in mm too: the focal distance c between the foci is the one physical scale the
 * single-viewpoint model never needed, and it must be given (measured from the mirror's
 * drawing; it is not identifiable from one image together with the offsets).
 *
 * The axial offset of the pinhole (along Z) is not a parameter: on one cylinder image it
 * is the same as a change of k and alpha (correlation -1.000, issue 11).
 *
 * Mapping of the renderer (catacal/render.h): mirror_c_mm = c, tilt = mirror_tilt *
 * (-sin(mirror_tilt_azimuth), cos(mirror_tilt_azimuth)), pinhole = pinhole_offset_mm[0..1]
 * (pinhole_offset_mm[2] = 0).
 */
#ifndef CATACAL_QUASI_H
#define CATACAL_QUASI_H

#include <stddef.h>
#include <stdint.h>

#include "common.h"
#include "lut.h"
#include "model.h"

#ifdef __cplusplus
extern "C" {
#endif

/** Parameters of a quasi-central model: the 11 extended ones, then the 4 below. */
#define CATACAL_QUASI_NPARAMS 15

/** Index of the quasi-central parameters after the enum catacal_param ones. */
enum catacal_quasi_param {
	CATACAL_Q_TILT_X = 11, /**< tilt[0], rad */
	CATACAL_Q_TILT_Y = 12, /**< tilt[1], rad */
	CATACAL_Q_PIN_X = 13,  /**< pinhole[0], mm */
	CATACAL_Q_PIN_Y = 14   /**< pinhole[1], mm */
};

/** A quasi-central camera (caller-owned value; check with catacal_quasi_check()). */
struct catacal_quasi {
	struct catacal_model m; /**< the single-viewpoint part: intrinsics and pattern pose */
	double c_mm;            /**< distance between the mirror's foci, mm, > 0 (fixed input) */
	double tilt[2];         /**< the mirror's rotation vector about F (x, y of R_c), rad,
	                             |tilt| < 0.3 */
	double pinhole[2];      /**< lateral pinhole offset from (0, 0, -c), mm, each
	                             |.| < c / 2 */
};

/** Set @p q to @p m (copied) with focal distance @p c_mm and no tilt or offset. */
CATACAL_API void catacal_quasi_from_model(struct catacal_quasi *q, const struct catacal_model *m,
                                          double c_mm);

/**
 * Validate @p q.
 * @return CATACAL_OK, CATACAL_E_INVAL (NULL), a code of catacal_model_check() or
 *         CATACAL_E_QUASI (c, tilt or offset non-finite or out of range). A camera lens
 *         (m.lens) is part of the model (issue 11 item 4): CATACAL_E_QUASI_LENS is no
 *         longer returned.
 */
CATACAL_API int catacal_quasi_check(const struct catacal_quasi *q);

/** Copy the 15 parameters into @p p (enum catacal_param, then enum catacal_quasi_param). */
CATACAL_API void catacal_quasi_get_params(const struct catacal_quasi *q,
                                          double p[CATACAL_QUASI_NPARAMS]);

/** Set the 15 parameters from @p p (c_mm is left unchanged). */
CATACAL_API void catacal_quasi_set_params(struct catacal_quasi *q,
                                          const double p[CATACAL_QUASI_NPARAMS]);

/**
 * Back-project a pixel exactly: pinhole ray, mirror hit, reflection.
 * @param[out] origin the mirror point the ray leaves, R_c, mm; zeroed on failure.
 * @param[out] dir    unit direction of the reflected ray, R_c; zeroed on failure.
 * @return CATACAL_OK, a code of catacal_quasi_check(), CATACAL_E_PIXEL_NONFINITE,
 *         CATACAL_E_LENS_FOLD (the camera lens cannot be undone there) or
 *         CATACAL_E_QUASI_MISS (the pinhole ray misses the mirror's upper sheet).
 */
CATACAL_API int catacal_quasi_backproject(const struct catacal_quasi *q, double u, double v,
                                          double origin[3], double dir[3]);

/**
 * Project a point of R_c: Gauss-Newton on the camera's normalised coordinates (x, y) (the
 * two unknowns of the reflection point on the quadric) from the single-viewpoint
 * projection, minimising |(P - M) / |P - M| - dir|, with step halving where a step leaves
 * the mirror or increases the miss. Converged when the step is below 1e-12 (x, y units:
 * 1e-12 alpha px) and the miss below 1e-10 with the point ahead on the ray; a point
 * behind the mirror's surface (the focus F lies inside the mirror) has no projection.
 * With a camera lens the unknowns are the pinhole ray's undistorted (x, y); the lens maps
 * the solution to the pixel.
 * @param[out] px (u, v); (0, 0) on failure.
 * @return CATACAL_OK, a code of catacal_quasi_check(), CATACAL_E_POINT_NONFINITE, a code of
 *         catacal_model_project_mirror() for the start (CATACAL_E_POINT_AT_FOCUS,
 *         CATACAL_E_POINT_ABOVE_ASYMPTOTE, CATACAL_E_LENS_FOLD), CATACAL_E_LENS_FOLD (the
 *         lens folds over at the solution) or CATACAL_E_QUASI_NOCONVERGE.
 */
CATACAL_API int catacal_quasi_project_mirror(const struct catacal_quasi *q, const double pc[3],
                                             double px[2]);

/** Project a point of the pattern frame R_w (catacal_model_world_to_mirror(), then above). */
CATACAL_API int catacal_quasi_project(const struct catacal_quasi *q, const double pw[3],
                                      double px[2]);

/**
 * Project and give d(u, v)/d(parameters), row-major 2 x CATACAL_QUASI_NPARAMS, by central
 * differences (steps: 1e-3 px for u0, v0, alpha; 1e-5 for k; 1e-4 mm for Delta and the
 * pinhole; 1e-6 rad for psi and the tilts; 1e-6 for aspect), through the camera lens's
 * own Jacobian when there is one. Verified against catacal_model_project_jacobian_ext()
 * (aligned) and a five-point stencil, with and without a lens (tests).
 * Same return codes as catacal_quasi_project(); outputs zeroed on failure.
 */
CATACAL_API int catacal_quasi_project_jacobian(const struct catacal_quasi *q,
                                               const double pw[3], double px[2],
                                               double jp[2 * CATACAL_QUASI_NPARAMS]);

/** 1 if @p q has neither a mirror tilt nor a pinhole offset (every ray through F), else 0. */
CATACAL_API int catacal_quasi_is_aligned(const struct catacal_quasi *q);

/**
 * Project a scene point at infinity: the pixel whose reflected ray has the direction
 * @p dir (R_c, any length > 0), whatever the mirror point it leaves. The method is
 * catacal_quasi_project_mirror()'s with the miss dir / |dir| - ray direction.
 * @param[out] px (u, v); (0, 0) on failure.
 * @return CATACAL_OK, a code of catacal_quasi_check(), CATACAL_E_POINT_NONFINITE,
 *         CATACAL_E_POINT_AT_FOCUS (a zero direction), CATACAL_E_POINT_ABOVE_ASYMPTOTE
 *         (the single-viewpoint start) or CATACAL_E_QUASI_NOCONVERGE.
 */
CATACAL_API int catacal_quasi_project_dir(const struct catacal_quasi *q, const double dir[3],
                                          double px[2]);

/** How well the single-viewpoint approximation of catacal_quasi_svp_approx() fits. */
struct catacal_quasi_approx {
	int samples;    /**< pixels compared (12 rings x 48 azimuths, less those that miss) */
	double rms_px;  /**< RMS over the samples of |SVP image of the pixel's ray - pixel|, px */
	double max_px;  /**< largest such error, px */
	double max_deg; /**< largest angle between the SVP ray and the extended ray, degrees */
	double frame_tilt[2]; /**< the rotation of the approximation's frame from R_c
	                           (tilt_x, tilt_y as in catacal/model.h), rad */
};

/**
 * The best single-viewpoint approximation of @p q for scene points at infinity (what
 * OpenCV's and Kalibr's unified models can hold): u0, v0, k, alpha, a rotation of the
 * frame (a tilted mirror's single-viewpoint frame follows the mirror's axis) and the
 * lens's k1, p1, p2 (the camera is rotated relative to the mirror's axis: a keystone the
 * radtan terms of both formats take up in part; k2 stays @p q's, 0) fitted by
 * Levenberg-Marquardt so that the single-viewpoint images of the directions of @p q's rays
 * match their pixels, on 12 rings x 48 azimuths between @p r_min_px and @p r_max_px about
 * @p q's centre (px along u; <= 0: 0.15 and 0.9 times the asymptote radius). What is left
 * is the part no single viewpoint explains (the rays leave the mirror at different
 * points), stated in @p out.
 * @param[out] m   the approximation: its intrinsics and lens, @p q's aspect, and the
 *                 pattern's pose in the approximation's frame (psi, tilt_x, tilt_y
 *                 composed with the frame's rotation; Delta is @p q's).
 * @param[out] out its errors against @p q over the same samples.
 * @return CATACAL_OK, CATACAL_E_INVAL (NULL, radii not 0 < min < max), a code of
 *         catacal_quasi_check() or CATACAL_E_QUASI_NOCONVERGE (fewer than 8 samples).
 */
CATACAL_API int catacal_quasi_svp_approx(const struct catacal_quasi *q, double r_min_px,
                                         double r_max_px, struct catacal_model *m,
                                         struct catacal_quasi_approx *out);

/**
 * The model hash of tables built from @p q (catacal/lut.h): catacal_lut_model_hash() of
 * its intrinsics when @p q is aligned (the same tables as the single-viewpoint model),
 * else that hash continued (FNV-1a) over c, the tilt and the pinhole offset.
 */
CATACAL_API uint64_t catacal_quasi_lut_hash(const struct catacal_quasi *q);

/**
 * catacal_lut_map() for the extended model: the panorama and perspective views see scene
 * points at infinity (catacal_quasi_project_dir() of the view's direction), the ground
 * view the floor point itself (catacal_quasi_project_mirror(), exact for the floor plane
 * however far the rays' origins are from F). Rim and disc radii are about (u0, v0).
 * @return CATACAL_OK (also when nothing is seen: @p where says why), CATACAL_E_INVAL, a
 *         code of catacal_quasi_check(), catacal_lut_source_check() or catacal_view_check().
 */
CATACAL_API int catacal_quasi_lut_map(const struct catacal_quasi *q,
                                      const struct catacal_lut_source *src,
                                      const struct catacal_view *view, double x, double y,
                                      double px[2], int *where);

/**
 * catacal_lut_build() for the extended model (core, no allocation): every entry is
 * catacal_quasi_lut_map()'s, Newton's method started from the row's previous pixel. An
 * aligned @p q builds catacal_lut_build()'s table. lut->model_hash is
 * catacal_quasi_lut_hash(); write the table with catacal_lut_write_quasi() so the file
 * records the model. Cost: a Newton solve per pixel (bench_quasi).
 * @return as catacal_lut_build(), or a code of catacal_quasi_check().
 */
CATACAL_API int catacal_quasi_lut_build(const struct catacal_quasi *q,
                                        const struct catacal_lut_source *src,
                                        const struct catacal_view *view, uint32_t *entries,
                                        size_t entries_bytes, struct catacal_lut *lut);

/** Which camera model built a table (catacal_lut_read_quasi()). */
enum catacal_lut_model_kind {
	CATACAL_LUT_MODEL_SVP = 0,  /**< single viewpoint: table file version 1 */
	CATACAL_LUT_MODEL_QUASI = 1 /**< quasi-central: version 2 (catacal_lut_write_quasi()) */
};

/**
 * Write a table built by catacal_quasi_lut_build() (host): catacal_lut_write()'s layout,
 * but, for a model that is not aligned, format version 2 with the header's last view slot
 * (byte 120, unused by every view) = 1.0: the file records that the quasi-central model
 * made it (and lut->model_hash which one). An aligned @p q writes a version-1 file, the
 * same bytes as catacal_lut_write(). Readers before this release refuse version 2 with
 * "table format version 2".
 * @return catacal_lut_write()'s codes, CATACAL_E_INVAL (no valid @p q) or
 *         CATACAL_E_LUT_MISMATCH (lut->model_hash is not catacal_quasi_lut_hash(q)).
 */
CATACAL_API int catacal_lut_write_quasi(const char *path, const struct catacal_lut *lut,
                                        const struct catacal_quasi *q,
                                        struct catacal_diag *diag);

/**
 * Read a table file of either version (host; catacal_lut_read() reads both too), checking
 * the hash against catacal_quasi_lut_hash(@p expect) when @p expect is not NULL.
 * @param[out] model_kind enum catacal_lut_model_kind of the file, or NULL.
 * @return catacal_lut_read()'s codes (CATACAL_E_VERSION: version 2 without its mark).
 */
CATACAL_API int catacal_lut_read_quasi(const char *path, const struct catacal_quasi *expect,
                                       struct catacal_lut *lut, int *model_kind,
                                       struct catacal_diag *diag);

/**
 * catacal_lut_make_file() for the extended model (host): the checks, then
 * catacal_quasi_lut_build() and catacal_lut_write_quasi(); an aligned @p q is
 * catacal_lut_make_file() of its model (the same file).
 * @return catacal_lut_make_file()'s codes or a code of catacal_quasi_check().
 */
CATACAL_API int catacal_lut_make_file_quasi(const char *path, const struct catacal_quasi *q,
                                            const struct catacal_lut_source *src,
                                            const struct catacal_view *view,
                                            struct catacal_lut *out, struct catacal_diag *diag);

/**
 * catacal_lut_make() for the extended model (host): catacal_quasi_lut_build() into
 * malloc'd entries; an aligned @p q is catacal_lut_make() of its model (the same table).
 * Write it with catacal_lut_write_quasi(); free it with catacal_lut_free().
 * @return CATACAL_OK, CATACAL_E_INVAL (NULL), a code of catacal_quasi_check(),
 *         catacal_lut_build()'s codes or CATACAL_E_NOMEM; @p lut is empty on failure.
 */
CATACAL_API int catacal_lut_make_quasi(const struct catacal_quasi *q,
                                       const struct catacal_lut_source *src,
                                       const struct catacal_view *view, struct catacal_lut *lut);

/** Which parameters a quasi-central fit frees (the 8 of catacal_param always). */
struct catacal_quasi_fit_options {
	int fit_tilt;          /**< 1: the mirror tilt (2) */
	int fit_pinhole;       /**< 1: the lateral pinhole offset (2) */
	int fit_aspect;        /**< 1: the pixel aspect */
	int fit_pattern_tilt;  /**< 1: the pattern's tilts (2) */
	int max_iterations;    /**< LM iterations, 1 .. 1000; default 50 */
	double f_test_alpha;   /**< level of the F-test against the model without the
	                            extension, 0 < . < 1; default 0.01 */
};

/** The outcome of catacal_quasi_fit(). */
struct catacal_quasi_fit_report {
	int iterations;                   /**< LM iterations done */
	int nfree;                        /**< free parameters */
	double rms_px;                    /**< residual RMS over the 2 n coordinates, px */
	double rms_start_px;              /**< same, at the start (usually the SVP solution) */
	double sd[CATACAL_QUASI_NPARAMS]; /**< Cramér-Rao sd (s^2 (J^T J)^-1), 0 if fixed */
	double f_stat;                    /**< F statistic of the extension vs the start's fixed
	                                       extension (the start refitted without it; scaled
	                                       by catacal_quasi_fit_sources()) */
	double p_value;                   /**< its p-value */
	int keep;                         /**< 1: the F-test keeps the extension (p < alpha) */
};

/** Defaults: tilt free, nothing else optional, 50 iterations, alpha 0.01. */
CATACAL_API void catacal_quasi_fit_options_default(struct catacal_quasi_fit_options *o);

/**
 * Levenberg-Marquardt over the 8 parameters and the options' extensions from @p q (usually
 * catacal_quasi_from_model() of the single-viewpoint solution), then the F-test of the
 * extension (tilt, pinhole) against the same fit without it. @p q receives the
 * extended fit when the test keeps it, else the fit without the extension (the report's
 * figures are those of the extended fit in both cases, @c keep says which was kept).
 * Freestanding: the normal equations are accumulated point by point, nothing allocates.
 * @return CATACAL_OK, CATACAL_E_INVAL (NULL, bad options), CATACAL_E_SOLVE_FEW_POINTS
 *         (2 n <= free parameters), a code of catacal_quasi_check(),
 *         CATACAL_E_SOLVE_SINGULAR or CATACAL_E_QUASI_NOCONVERGE (a point failed to project
 *         at the start).
 */
CATACAL_API int catacal_quasi_fit(const struct catacal_point *pts, int n,
                                  const struct catacal_quasi_fit_options *o,
                                  struct catacal_quasi *q, struct catacal_quasi_fit_report *r);

/**
 * catacal_quasi_fit() with the F-test's error count: @p sources independent errors among
 * the 2 n coordinates (points on one line or circle share the detector's fit error;
 * catacal_validate_detect_noise() counts 2 per line and 5 per circle), so the statistic
 * is F nu / (2 n - p) against F(ext, nu), nu = sources - p (the Satterthwaite scaling
 * of the goodness-of-fit test, catacal/validate.h). @p sources <= 0 or >= 2 n: 2 n, which
 * is catacal_quasi_fit(). The report's f_stat and p_value are the scaled ones.
 * @return as catacal_quasi_fit().
 */
CATACAL_API int catacal_quasi_fit_sources(const struct catacal_point *pts, int n,
                                          const struct catacal_quasi_fit_options *o,
                                          int sources, struct catacal_quasi *q,
                                          struct catacal_quasi_fit_report *r);

#ifdef __cplusplus
}
#endif

#endif /* CATACAL_QUASI_H */
