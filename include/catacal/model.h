/**
 * @file catacal/model.h
 * @brief The hyperbolic catadioptric camera model (core, freestanding).
 *
 * Thread safety: pure functions of caller-owned values: thread-safe.
 *
 * Conventions (DESIGN.md 2, fixed for every module and file):
 *
 * - Pixels: origin at the centre of the top-left pixel, u to the right, v down. A pixel's
 *   centre has integer coordinates.
 * - Mirror frame R_c: origin at the mirror's inner focus F (the single viewpoint); +Z from
 *   the camera towards the mirror (up); +X along +u, +Y along +v. The camera pinhole is at
 *   (0, 0, -c); c drops out of every formula and is not a parameter.
 * - Pattern frame R_w: origin on the cylinder axis at the height of the top circle, Z_w up,
 *   vertical line j at azimuth j * 2 pi / N_v.
 * - Extrinsics: P_w = Rz(psi) P_c + Delta, i.e. P_c = Rz(-psi) (P_w - Delta), with
 *   Delta = (dx, dy, dz) the position of F in R_w, in mm. The Z axes are parallel, unless
 *   the optional tilts are set: P_w = Rz(psi) Rx(tilt_x) Ry(tilt_y) P_c + Delta, so
 *   P_c = Ry(-tilt_y) Rx(-tilt_x) Rz(-psi) (P_w - Delta) and the pattern's axis points
 *   along (-cos tilt_x sin tilt_y, sin tilt_x, cos tilt_x cos tilt_y) in R_c, whatever psi.
 * - Units: mm, pixels, radians.
 *
 * Projection (DESIGN.md 3; verified by ray tracing, replaces the paper's eq. 4-6):
 *
 *     s = sqrt(k (k - 2)),  rho = |P_c|
 *     u - u0 = alpha * X / (s rho - (k - 1) Z)
 *     v - v0 = aspect * alpha * Y / (s rho - (k - 1) Z)
 *     valid iff Z / rho < sqrt((k - 2) / k)            (below the mirror asymptote)
 *
 * Back-projection of a pixel, with m = ((u - u0), (v - v0) / aspect) and r = |m|:
 *
 *     ray ~ (m_x, m_y, sqrt(k (k - 2) (alpha^2 + r^2)) - (k - 1) alpha)
 *     valid iff r < alpha * sqrt(2 / (k - 2))          (inside the asymptote radius)
 *
 * The horizon (Z = 0) images at radius alpha / s.
 *
 * The camera lens (optional, `lens`; all 0: none, the formulas above): a lens calibrated
 * beforehand (e.g. by OpenCV's calibrateCamera) in OpenCV's radtan convention, applied to
 * the normalised pinhole coordinates x = X / (s rho - (k - 1) Z), y = Y / (same):
 *
 *     x_d = x (1 + k1 r^2 + k2 r^4) + 2 p1 x y + p2 (r^2 + 2 x^2)
 *     y_d = y (1 + k1 r^2 + k2 r^4) + p1 (r^2 + 2 y^2) + 2 p2 x y,    r^2 = x^2 + y^2
 *     u = u0 + alpha x_d,  v = v0 + aspect alpha y_d
 *
 * (the renderer's lens, catacal/render.h). Back-projection inverts it by Newton's method
 * first. The lens is a fixed input, never fitted: one cylinder image cannot tell k1 from
 * k and alpha. Where the lens folds over (its Jacobian not positive) the model fails with
 * CATACAL_E_LENS_FOLD. The horizon, asymptote and elevation radii below are those of the
 * undistorted image (the lens not applied).
 */
#ifndef CATACAL_MODEL_H
#define CATACAL_MODEL_H

#include "common.h"

#ifdef __cplusplus
extern "C" {
#endif

/** Number of calibrated parameters, in the order of enum catacal_param. */
#define CATACAL_NPARAMS 8

/**
 * The 8 parameters and the optional ones (aspect, tilt_x, tilt_y), in enum catacal_param
 * order: the size of extended Jacobians and covariances.
 */
#define CATACAL_NPARAMS_EXT 11

/** Index of each parameter in parameter vectors, Jacobian columns and covariances. */
enum catacal_param {
	CATACAL_P_U0 = 0,    /**< u0, px */
	CATACAL_P_V0 = 1,    /**< v0, px */
	CATACAL_P_K = 2,     /**< k, dimensionless, > 2 */
	CATACAL_P_ALPHA = 3, /**< alpha, px */
	CATACAL_P_DX = 4,    /**< dx, mm */
	CATACAL_P_DY = 5,    /**< dy, mm */
	CATACAL_P_DZ = 6,    /**< dz, mm */
	CATACAL_P_PSI = 7,   /**< psi, rad */
	CATACAL_P_ASPECT = 8, /**< aspect (optional, extended vectors only) */
	CATACAL_P_TILT_X = 9, /**< tilt_x, rad (optional, extended vectors only) */
	CATACAL_P_TILT_Y = 10 /**< tilt_y, rad (optional, extended vectors only) */
};

/**
 * The camera: intrinsics (u0, v0, k, alpha, aspect) and the pattern pose (dx, dy, dz, psi).
 * A transparent, caller-owned value; check it with catacal_model_check().
 */
struct catacal_model {
	double u0;     /**< image of the mirror axis, px (u) */
	double v0;     /**< image of the mirror axis, px (v) */
	double k;      /**< mirror parameter, > 2 (k -> 2: plane; large k: flat-ish, long focus) */
	double alpha;  /**< camera focal length along u, px (> 0) */
	double dx;     /**< mirror focus F in R_w, mm */
	double dy;     /**< mirror focus F in R_w, mm */
	double dz;     /**< mirror focus F in R_w, mm (F below the top circle: dz < 0) */
	double psi;    /**< rotation of R_c about Z relative to R_w, rad */
	double aspect; /**< alpha_v / alpha_u, 1 for square pixels (not one of the 8 parameters) */
	double tilt_x; /**< pattern tilt: rotation about X, rad, |tilt_x| < pi / 2; default 0 */
	double tilt_y; /**< pattern tilt: rotation about Y, rad, |tilt_y| < pi / 2; default 0 */
	double lens[4]; /**< camera lens k1, k2, p1, p2 (OpenCV radtan, see above), a fixed input;
	                     |k1|, |k2| <= 10, |p1|, |p2| <= 1; default all 0: none */
};

/** Index of each lens coefficient in catacal_model.lens. */
enum catacal_lens_coef { CATACAL_LENS_K1 = 0, CATACAL_LENS_K2 = 1, CATACAL_LENS_P1 = 2,
	                 CATACAL_LENS_P2 = 3 };

/**
 * Set @p m to the paper's Table 4 calibration (DESIGN.md 5): u0 = 159.84, v0 = 117.93,
 * k = 3.92, alpha = 195.72, dx = -0.16, dy = 0.08, dz = -3.71 mm, psi = 18.05 deg,
 * aspect = 1, no tilt, no lens. A useful default for 320x240 images of the paper's mirror.
 */
CATACAL_API void catacal_model_default(struct catacal_model *m);

/**
 * Validate a model.
 * @return CATACAL_OK, CATACAL_E_INVAL (NULL), CATACAL_E_MODEL_NONFINITE,
 *         CATACAL_E_MODEL_K (k <= 2), CATACAL_E_MODEL_ALPHA (alpha <= 0) or
 *         CATACAL_E_MODEL_ASPECT (aspect <= 0) or CATACAL_E_MODEL_LENS (a lens coefficient
 *         not finite or out of range).
 */
CATACAL_API int catacal_model_check(const struct catacal_model *m);

/** 1 if @p m has a camera lens (a non-zero coefficient), else 0. */
CATACAL_API int catacal_model_has_lens(const struct catacal_model *m);

/**
 * The lens of @p m on normalised pinhole coordinates (@p x, @p y): @p xd the distorted
 * coordinates and, if not NULL, @p jac = d(xd)/d(x, y), row-major 2 x 2. Without a lens
 * xd = (x, y) and jac = I. Pure arithmetic, no check.
 */
CATACAL_API void catacal_model_lens_distort(const struct catacal_model *m, double x, double y,
                                            double xd[2], double jac[4]);

/**
 * Invert the lens: the normalised pinhole coordinates @p x whose distortion is (@p xd_x,
 * @p xd_y), by Newton's method from the radial first guess (at most 50 steps, converged
 * when a step is below 1e-14 of the coordinates; the Jacobian must stay positive).
 * @return CATACAL_OK, CATACAL_E_PIXEL_NONFINITE or CATACAL_E_LENS_FOLD (the lens folds
 *         over there or Newton's method did not converge; @p x set to (0, 0)).
 */
CATACAL_API int catacal_model_lens_undistort(const struct catacal_model *m, double xd_x,
                                             double xd_y, double x[2]);

/** Which physical limit a model breaks (catacal_model_plausible()). */
enum catacal_model_limit {
	CATACAL_LIMIT_NONE = 0,
	CATACAL_LIMIT_CENTRE_U,  /**< u0 outside the image */
	CATACAL_LIMIT_CENTRE_V,  /**< v0 outside the image */
	CATACAL_LIMIT_ALPHA,     /**< alpha (or aspect * alpha) outside the focal range */
	CATACAL_LIMIT_ASPECT,    /**< pixel aspect outside 0.5 .. 2 */
	CATACAL_LIMIT_HORIZON,   /**< k so large that the horizon images within 1 px of the
	                              centre */
	CATACAL_LIMIT_DELTA_XY,  /**< the focus outside the pattern's cylinder */
	CATACAL_LIMIT_DZ,        /**< the focus too far above or below the pattern */
	CATACAL_LIMIT_PATTERN    /**< no crossing of the pattern images inside the image */
};

/* the limits hold a pattern; pattern.h includes this header after its own types */
#include "pattern.h"

/**
 * The physical ranges of a calibration of a @p width x @p height image of @p pattern
 * (derived, not fitted to any data set; the reasons in model.c):
 *
 * - centre: inside the image, -0.5 .. width - 0.5 and -0.5 .. height - 0.5 (the camera
 *   looks along the mirror's axis and sees its own reflection there);
 * - alpha and aspect * alpha: between R / tan(75 deg) and R / tan(0.5 deg), R the half
 *   diagonal: the camera's diagonal field of view between 1 and 150 degrees, the range of
 *   lenses a pinhole describes (wider is a fisheye);
 * - aspect: 0.5 .. 2;
 * - k: the horizon images at least 1 px from the centre (alpha / sqrt(k (k - 2)) >= 1 px);
 * - with a pattern: |Delta_xy| < diameter / 2 (the mirror and its focus are inside the
 *   glass the pattern is wrapped on); dz within 4 pattern sizes (height + radius) of the
 *   pattern's heights, the solver's search box; some crossing of the pattern images
 *   inside the image.
 */
struct catacal_model_limits {
	int width, height;        /**< image size, px */
	double u_min, u_max;      /**< centre u0 range, px */
	double v_min, v_max;      /**< centre v0 range, px */
	double alpha_min;         /**< px */
	double alpha_max;         /**< px */
	double aspect_min;        /**< 0.5 */
	double aspect_max;        /**< 2 */
	double horizon_min_px;    /**< 1 */
	int has_pattern;          /**< 1: the pattern limits below apply */
	double delta_xy_max_mm;   /**< diameter / 2 */
	double dz_min_mm;         /**< mm */
	double dz_max_mm;         /**< mm */
	/* the pattern's geometry, for the last check (catacal/pattern.h) */
	double diameter_mm;       /**< cylinder diameter */
	double top_z_mm;          /**< Z_w of the top circle */
	double spacing_mm;        /**< between circles */
	int vertical_lines;       /**< lines */
	int horizontal_lines;     /**< circles */
};

/**
 * Fill @p l for a @p width x @p height image (1 .. CATACAL_IMAGE_MAX_DIM) and, if not
 * NULL, @p pattern (valid).
 * @return CATACAL_OK, CATACAL_E_INVAL (NULL @p l, a size out of range) or
 *         CATACAL_E_PATTERN.
 */
CATACAL_API int catacal_model_limits(int width, int height,
                                     const struct catacal_pattern *pattern,
                                     struct catacal_model_limits *l);

/**
 * Is @p m physically plausible within @p l? A model may pass catacal_model_check() (finite,
 * k > 2, alpha > 0) and still be absurd (u0 = 1e300, alpha = 1e-300, k = 1e308).
 * @param[out] which the enum catacal_model_limit broken (CATACAL_LIMIT_NONE if none), or
 *             NULL.
 * @return CATACAL_OK, a code of catacal_model_check(), CATACAL_E_INVAL (NULL @p l) or
 *         CATACAL_E_MODEL_IMPLAUSIBLE.
 */
CATACAL_API int catacal_model_plausible(const struct catacal_model *m,
                                        const struct catacal_model_limits *l, int *which);

/** A constant English phrase for an enum catacal_model_limit ("the centre u0", ...). */
CATACAL_API const char *catacal_model_limit_name(int which);

/** Copy the 8 parameters into @p p in enum catacal_param order. */
CATACAL_API void catacal_model_get_params(const struct catacal_model *m,
                                          double p[CATACAL_NPARAMS]);

/** Set the 8 parameters from @p p (enum catacal_param order); aspect is left unchanged. */
CATACAL_API void catacal_model_set_params(struct catacal_model *m,
                                          const double p[CATACAL_NPARAMS]);

/**
 * Copy the 11 extended parameters (the 8, aspect, tilt_x, tilt_y) into @p p.
 */
CATACAL_API void catacal_model_get_params_ext(const struct catacal_model *m,
                                              double p[CATACAL_NPARAMS_EXT]);

/** Set the 11 extended parameters from @p p (enum catacal_param order). */
CATACAL_API void catacal_model_set_params_ext(struct catacal_model *m,
                                              const double p[CATACAL_NPARAMS_EXT]);

/** P_c = Ry(-tilt_y) Rx(-tilt_x) Rz(-psi) (P_w - Delta): pattern frame to mirror frame. */
CATACAL_API void catacal_model_world_to_mirror(const struct catacal_model *m,
                                               const double pw[3], double pc[3]);

/** P_w = Rz(psi) Rx(tilt_x) Ry(tilt_y) P_c + Delta: mirror frame to pattern frame. */
CATACAL_API void catacal_model_mirror_to_world(const struct catacal_model *m,
                                               const double pc[3], double pw[3]);

/** Rotate a direction from R_c to R_w (Rz(psi) Rx(tilt_x) Ry(tilt_y), no translation). */
CATACAL_API void catacal_model_dir_to_world(const struct catacal_model *m,
                                            const double dc[3], double dw[3]);

/**
 * Project a point given in the mirror frame R_c to a pixel.
 * @param[out] px (u, v); set to (0, 0) on failure.
 * @return CATACAL_OK, a model code from catacal_model_check(), CATACAL_E_POINT_NONFINITE,
 *         CATACAL_E_POINT_AT_FOCUS, CATACAL_E_POINT_ABOVE_ASYMPTOTE or, with a lens,
 *         CATACAL_E_LENS_FOLD (the point images where the lens folds over).
 */
CATACAL_API int catacal_model_project_mirror(const struct catacal_model *m,
                                             const double pc[3], double px[2]);

/**
 * Project a point given in the pattern frame R_w (same results as project_mirror).
 * Also returns CATACAL_E_MODEL_NONFINITE for a non-finite tilt and CATACAL_E_MODEL_TILT for
 * |tilt| >= pi / 2.
 */
CATACAL_API int catacal_model_project(const struct catacal_model *m, const double pw[3],
                                      double px[2]);

/**
 * Project a pattern-frame point and give the analytic Jacobians of the pixel.
 * @param[out] px    (u, v), or NULL.
 * @param[out] jp    d(u, v)/d(parameters), row-major 2 x 8 in enum catacal_param order
 *                   (psi in radians), or NULL.
 * @param[out] jx    d(u, v)/d(X_w, Y_w, Z_w), row-major 2 x 3, or NULL.
 * Outputs are zeroed on failure. Same return codes as catacal_model_project().
 */
CATACAL_API int catacal_model_project_jacobian(const struct catacal_model *m,
                                               const double pw[3], double px[2],
                                               double jp[2 * CATACAL_NPARAMS],
                                               double jx[2 * 3]);

/**
 * catacal_model_project_jacobian() with the extended parameter set.
 * @param[out] jp d(u, v)/d(parameters), row-major 2 x CATACAL_NPARAMS_EXT in enum
 *                catacal_param order (the first 8 columns are catacal_model_project_
 *                jacobian()'s; then d/d aspect, d/d tilt_x, d/d tilt_y in rad), or NULL.
 * Same outputs and return codes as catacal_model_project_jacobian().
 */
CATACAL_API int catacal_model_project_jacobian_ext(const struct catacal_model *m,
                                                   const double pw[3], double px[2],
                                                   double jp[2 * CATACAL_NPARAMS_EXT],
                                                   double jx[2 * 3]);

/**
 * Back-project a pixel to the unit direction of its ray from F, in R_c.
 * @param[out] ray unit vector; set to (0, 0, 0) on failure.
 * @return CATACAL_OK, a model code, CATACAL_E_PIXEL_NONFINITE,
 *         CATACAL_E_PIXEL_BEYOND_ASYMPTOTE or, with a lens, CATACAL_E_LENS_FOLD.
 */
CATACAL_API int catacal_model_backproject(const struct catacal_model *m, double u, double v,
                                          double ray[3]);

/** Back-project a pixel to a unit direction in R_w (the ray starts at Delta). */
CATACAL_API int catacal_model_backproject_world(const struct catacal_model *m, double u,
                                                double v, double ray[3]);

/** Image radius of the horizon (Z = 0 in R_c), alpha / sqrt(k (k - 2)), in px along u. */
CATACAL_API double catacal_model_horizon_radius(const struct catacal_model *m);

/** Image radius of the mirror asymptote, alpha * sqrt(2 / (k - 2)), in px along u. */
CATACAL_API double catacal_model_asymptote_radius(const struct catacal_model *m);

/**
 * Image radius (px along u) of the directions at elevation @p elev (rad, above the
 * horizontal plane of R_c): alpha cos(e) / (s - (k - 1) sin(e)).
 * @return CATACAL_OK or CATACAL_E_POINT_ABOVE_ASYMPTOTE when sin(e) >= sqrt((k-2)/k).
 */
CATACAL_API int catacal_model_elevation_radius(const struct catacal_model *m, double elev,
                                               double *radius);

/**
 * Conversion to the unified (Geyer / Mei) sphere model used by OpenCV cv::omnidir and
 * Kalibr "omni" (DESIGN.md 3), exact:
 *
 *     xi = sqrt(k (k - 2)) / (k - 1),       gamma = alpha / (k - 1)
 *     k  = 1 + 1 / sqrt(1 - xi^2),          alpha = gamma / sqrt(1 - xi^2)
 *
 * Sign convention: Mei's sphere z axis points from F towards the camera (z_mei = -Z).
 * With the proper rotation diag(1, -1, -1) between the frames the unified model needs
 * fx = +gamma and fy = -gamma (times aspect); a Mei calibration with two positive focal
 * lengths describes our frame reflected, because a catadioptric image is a mirror image.
 * The exporters (catacal/export.h) write the matching rotation.
 *
 * @return CATACAL_OK or a model code.
 */
CATACAL_API int catacal_model_to_unified(const struct catacal_model *m, double *xi,
                                         double *gamma);

/**
 * k and alpha from xi in (0, 1) and gamma > 0.
 * @return CATACAL_OK, CATACAL_E_UNIFIED_XI or CATACAL_E_UNIFIED_GAMMA (outputs untouched).
 */
CATACAL_API int catacal_model_from_unified(double xi, double gamma, double *k, double *alpha);

#ifdef __cplusplus
}
#endif

#endif /* CATACAL_MODEL_H */
