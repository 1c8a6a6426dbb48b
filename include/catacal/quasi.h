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
 * - A pixel's ray: the pinhole ray along ((u - u0) / alpha, (v - v0) / (aspect alpha), 1)
 *   meets the mirror at M and is reflected; the ray leaves M (not F).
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

#include "common.h"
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
 *         CATACAL_E_QUASI (c, tilt or offset non-finite or out of range).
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
 * @return CATACAL_OK, a code of catacal_quasi_check(), CATACAL_E_PIXEL_NONFINITE or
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
 * @param[out] px (u, v); (0, 0) on failure.
 * @return CATACAL_OK, a code of catacal_quasi_check(), CATACAL_E_POINT_NONFINITE, a code of
 *         catacal_model_project_mirror() for the start (CATACAL_E_POINT_AT_FOCUS,
 *         CATACAL_E_POINT_ABOVE_ASYMPTOTE) or CATACAL_E_QUASI_NOCONVERGE.
 */
CATACAL_API int catacal_quasi_project_mirror(const struct catacal_quasi *q, const double pc[3],
                                             double px[2]);

/** Project a point of the pattern frame R_w (catacal_model_world_to_mirror(), then above). */
CATACAL_API int catacal_quasi_project(const struct catacal_quasi *q, const double pw[3],
                                      double px[2]);

/**
 * Project and give d(u, v)/d(parameters), row-major 2 x CATACAL_QUASI_NPARAMS, by central
 * differences (steps: 1e-3 px for u0, v0, alpha; 1e-5 for k; 1e-4 mm for Delta and the
 * pinhole; 1e-6 rad for psi and the tilts; 1e-6 for aspect). Verified against
 * catacal_model_project_jacobian_ext() (aligned) and a five-point stencil (tests).
 * Same return codes as catacal_quasi_project(); outputs zeroed on failure.
 */
CATACAL_API int catacal_quasi_project_jacobian(const struct catacal_quasi *q,
                                               const double pw[3], double px[2],
                                               double jp[2 * CATACAL_QUASI_NPARAMS]);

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
	                                       extension (the start refitted without it) */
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

#ifdef __cplusplus
}
#endif

#endif /* CATACAL_QUASI_H */
