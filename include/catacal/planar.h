/**
 * @file catacal/planar.h
 * @brief Planar-target calibration (core, freestanding): many views of a flat board.
 *
 * Thread safety: reentrant: all state lives in the caller's workspace and outputs.
 *
 * The camera is the hyperbolic model of catacal/model.h: centre (u0, v0), mirror k, focal
 * alpha, pixel aspect and the camera lens (k1, k2, p1, p2, OpenCV radtan on the normalised
 * pinhole coordinates). A planar board (a checkerboard) is seen in V views; each view has
 * its own pose, P_c = R P_b + t, with P_b = (x, y, 0) the corner on the board in mm and
 * P_c the point in the mirror frame R_c (DESIGN.md 2). Unlike one cylinder image, many
 * views at many distances and tilts can separate the camera lens from the mirror.
 *
 * The fit (DESIGN.md 7):
 *
 * 1. Centre without a prior: the image of any point lies on the radial line through the
 *    centre and (X_c, Y_c) (a central, axially symmetric camera; the aspect only scales
 *    v), so every view gives a 3 x 3 rank-2 matrix F with m^T F (x, y, 1)^T = 0 whose left
 *    null vector is the centre (Hartley and Kang, "Parameter-free radial distortion
 *    correction with centre of distortion estimation", PAMI 29(8), 2007). The common left
 *    null vector of all views' F, then a pattern search on the views' radial misalignment
 *    from it and from the corners' centroid.
 * 2. Per view, the 2 x 3 "radial" part of the pose [r11 r12 t1; r21 r22 t2] by a linear
 *    fit, completed to a rotation by its orthonormality (two sign candidates), then t3
 *    and a degree-4 polynomial of the radial profile jointly and linearly over all views
 *    (Scaramuzza, Martinelli, Siegwart, IROS 2006, section IV), the signs chosen so that
 *    elevation grows with the radius and the joint fit is best.
 * 3. (xi, gamma), and with the lens (k1, k2), from the rays of step 2: linear for each xi,
 *    xi searched on (0, 1). Every pose again from the model's rays (catacal_planar_pose()).
 * 4. Joint Levenberg-Marquardt over the intrinsics and the 6 V pose parameters (Schur
 *    complement: the normal matrix is never formed whole), with the covariance. With the
 *    lens fitted it runs from the lens-free and from the lens start; the lower cost wins.
 * 5. Per-view outlier rejection: the view with the largest RMS is dropped while it
 *    exceeds reject_ratio times the median view RMS, and the fit repeated.
 *
 * Views left out (disabled, too few corners, rejected) get their pose fitted on the final
 * intrinsics (catacal_planar_pose()), so their RMS is a prediction: calibrating with one
 * view disabled gives its leave-one-view-out error.
 *
 * The LM parameters: (u0, v0, xi, gamma, aspect, k1, k2, p1, p2) with xi =
 * sqrt(k (k - 2)) / (k - 1) in (0, 1) and gamma = alpha / (k - 1) (model.h), so a mirror
 * close to a paraboloid (k -> infinity) stays a finite parameter and k, alpha (0.99
 * correlated) are not fitted directly. The lens coefficients of the fit (and of its
 * covariance) are those on the unified plane x_u = (k - 1) x, OpenCV omnidir's convention:
 * model.lens = (k1 (k - 1)^2, k2 (k - 1)^4, p1 (k - 1), p2 (k - 1)); the same image, but a
 * lens that stays finite as the mirror nears a paraboloid (on the pinhole plane the camera's
 * field shrinks like 1 / (k - 1) and its coefficients grow without bound). The model's
 * limits (|model.lens k| <= 10, |p| <= 1) bound the fit.
 *
 * Memory: catacal_planar_workspace_bytes() for V views (1768 bytes per view on x86-64); the
 * deepest stack is about 10 kB (x86-64 -O2, -fstack-usage: catacal_planar_calibrate() 4.5 kB
 * calling catacal_planar_pose() 4.2 kB, then the model). Nothing allocates.
 */
#ifndef CATACAL_PLANAR_H
#define CATACAL_PLANAR_H

#include <stddef.h>

#include "model.h"

#ifdef __cplusplus
extern "C" {
#endif

/** Most views in one planar calibration. */
#define CATACAL_PLANAR_MAX_VIEWS 1000
/** Fewest corners a view needs to take part (the linear centre step has 8 unknowns). */
#define CATACAL_PLANAR_MIN_CORNERS 8
/** catacal_planar_options.fit_radial: k1 only (k2 held), added in 0.3.0 */
#define CATACAL_PLANAR_RADIAL_K1 2
/** Intrinsic parameters of the planar fit, in enum catacal_planar_param order. */
#define CATACAL_PLANAR_NINTR 9

/** Index of each intrinsic in catacal_planar_report.cov and .sd. */
enum catacal_planar_param {
	CATACAL_PLANAR_U0 = 0,     /**< px */
	CATACAL_PLANAR_V0 = 1,     /**< px */
	CATACAL_PLANAR_XI = 2,     /**< unified xi = sqrt(k (k - 2)) / (k - 1), in (0, 1) */
	CATACAL_PLANAR_GAMMA = 3,  /**< gamma = alpha / (k - 1), px */
	CATACAL_PLANAR_ASPECT = 4, /**< alpha_v / alpha_u */
	CATACAL_PLANAR_K1 = 5,     /**< lens radial, unified plane (k1 / (k - 1)^2 of model.lens) */
	CATACAL_PLANAR_K2 = 6,     /**< lens radial, unified plane (k2 / (k - 1)^4) */
	CATACAL_PLANAR_P1 = 7,     /**< lens tangential, unified plane (p1 / (k - 1)) */
	CATACAL_PLANAR_P2 = 8      /**< lens tangential, unified plane (p2 / (k - 1)) */
};

/** One corner seen in one view. */
struct catacal_planar_obs {
	int view;     /**< view index, 0 .. nviews - 1 */
	double x, y;  /**< the corner on the board (z = 0), mm */
	double u, v;  /**< where it is seen, px (DESIGN.md 2) */
};

/** A view's pose: P_c = R P_b + t. */
struct catacal_planar_pose {
	double rot[3]; /**< rotation vector (axis times angle, rad) of R */
	double t[3];   /**< translation, mm: the board origin in R_c */
};

/** Why a view is not in the final fit. */
enum catacal_planar_view_status {
	CATACAL_PLANAR_VIEW_USED = 0,      /**< in the final fit */
	CATACAL_PLANAR_VIEW_DISABLED = 1,  /**< the caller left it out (enabled = 0) */
	CATACAL_PLANAR_VIEW_FEW = 2,       /**< fewer than CATACAL_PLANAR_MIN_CORNERS corners */
	CATACAL_PLANAR_VIEW_REJECTED = 3   /**< dropped as an outlier (reject_ratio) */
};

/** Per view: input flag and results. */
struct catacal_planar_view {
	int enabled;    /**< in: 1 to use the view, 0 to leave it out (its pose and RMS are
	                     still predicted from the others) */
	int status;     /**< out: enum catacal_planar_view_status */
	int corners;    /**< out: its corners in the observations */
	struct catacal_planar_pose pose; /**< out: pose (fitted with the intrinsics if used,
	                     on the final intrinsics otherwise); in, with init = 0 */
	double rms_px;  /**< out: RMS of its 2-D reprojection errors, px; -1 when no pose could
	                     be fitted (a view left out with fewer than 4 corners, or
	                     degenerate ones: then pose is all 0) */
	double sd[6];   /**< out: standard deviations of the pose: the rotation as a small
	                     rotation vector (rad) applied on the left, then t (mm); 0 for
	                     views not used */
};

/** How the planar fit works. Fill with catacal_planar_options_default(). */
struct catacal_planar_options {
	int init;           /**< 1: the linear start (steps 1-3) computes the start; 0: start
	                         from the model and the views' poses given (default 1) */
	int fit_aspect;     /**< 1: fit the pixel aspect (default 1) */
	int fit_radial;     /**< 1: fit the lens's k1, k2 (default 1); 0: hold them;
	                         CATACAL_PLANAR_RADIAL_K1 (2): fit k1, hold k2 at 0 (with
	                         init) or at the model's (init = 0) */
	int fit_tangential; /**< 1: fit the lens's p1, p2 (default 0: hold them) */
	int fit_intrinsics; /**< 0: hold every intrinsic (those of the model given), fit only
	                         the poses; needs init = 0 (default 1) */
	int lm_max_iter;    /**< LM iterations per fit, 1 .. 10000 (default 200) */
	double lm_ftol;     /**< stop when the cost decreases by less than this fraction,
	                         >= 0 (default 1e-12) */
	double reject_ratio; /**< drop the worst view while its RMS exceeds this many times
	                         the median view RMS, > 1; 0: never reject (default 3) */
	int min_views;      /**< fewest views in the fit, 2 .. CATACAL_PLANAR_MAX_VIEWS; the
	                         rejection stops there (default 3) */
};

/** What the planar fit did. */
struct catacal_planar_report {
	int views_used;     /**< views in the final fit */
	int views_rejected; /**< dropped by the outlier rule */
	int points;         /**< corners in the final fit */
	int nfit;           /**< parameters fitted: intrinsics + 6 per view */
	int dof;            /**< 2 points - nfit */
	int iterations;     /**< LM iterations, summed over the fits */
	int stop;           /**< enum catacal_solve_stop of the last fit (catacal/solve.h) */
	double init_centre[2]; /**< the centre of the linear start, px */
	double init_xi, init_gamma; /**< the start's unified parameters */
	double init_rms_px; /**< RMS at the start of the last fit, px */
	double rms_px;      /**< RMS of the 2-D reprojection errors of the views used, px */
	double sigma_px;    /**< residual standard deviation per coordinate, sqrt(SSR/dof) */
	double cov[CATACAL_PLANAR_NINTR * CATACAL_PLANAR_NINTR]; /**< covariance of the
	                         intrinsics (enum catacal_planar_param order; rows and columns
	                         of held ones 0), sigma_px^2 (J^T J)^-1 with the poses
	                         marginalised */
	double sd[CATACAL_PLANAR_NINTR]; /**< square roots of its diagonal */
	double sd_k, sd_alpha; /**< standard deviations of k and alpha (first order) */
};

/** Fill @p o with the defaults listed in the struct. */
CATACAL_API void catacal_planar_options_default(struct catacal_planar_options *o);

/** @return CATACAL_OK or CATACAL_E_PLANAR (NULL or a field out of its range). */
CATACAL_API int catacal_planar_options_check(const struct catacal_planar_options *o);

/**
 * Workspace bytes for @p nviews views (1 .. CATACAL_PLANAR_MAX_VIEWS), or 0 out of range.
 */
CATACAL_API size_t catacal_planar_workspace_bytes(int nviews);

/** Rotation matrix (row-major 3 x 3) of a rotation vector (Rodrigues). */
CATACAL_API void catacal_planar_rotation(const double rot[3], double r[9]);

/**
 * Project board point (@p x, @p y, 0) mm seen with pose @p pose through @p m (only its
 * intrinsics are used: u0, v0, k, alpha, aspect, lens; its cylinder pose is ignored).
 * @return as catacal_model_project_mirror().
 */
CATACAL_API int catacal_planar_project(const struct catacal_model *m,
                                       const struct catacal_planar_pose *pose, double x,
                                       double y, double px[2]);

/**
 * Calibrate from the corners of @p nviews views (the numbered steps above).
 * @param obs, n       the corners, any order; obs[i].view in 0 .. nviews - 1.
 * @param views        nviews entries; `enabled` read (and, with o->init = 0, `pose`).
 * @param ws, ws_bytes workspace of at least catacal_planar_workspace_bytes(nviews),
 *                     aligned for double.
 * @param[in,out] m    the intrinsics: the result on exit (dx, dy, dz, psi, tilts set to
 *                     0); read as the start with o->init = 0, and for the intrinsics
 *                     held. Untouched on failure.
 * @param[out] r       report, or NULL.
 * @return CATACAL_OK, CATACAL_E_INVAL (NULL, n < 1, a view index out of range),
 *         CATACAL_E_NONFINITE (a coordinate), CATACAL_E_BUFFER, CATACAL_E_PLANAR (options),
 *         CATACAL_E_PLANAR_FEW_VIEWS (fewer than o->min_views views with enough
 *         corners), CATACAL_E_PLANAR_INIT (the linear start found no centre or no
 *         consistent mirror), CATACAL_E_PLANAR_INVISIBLE (a corner cannot be projected
 *         from the start), CATACAL_E_PLANAR_SINGULAR (the views do not determine the
 *         parameters fitted), or a model code for an invalid start (o->init = 0).
 */
CATACAL_API int catacal_planar_calibrate(const struct catacal_planar_obs *obs, int n,
                                         struct catacal_planar_view *views, int nviews,
                                         const struct catacal_planar_options *o, void *ws,
                                         size_t ws_bytes, struct catacal_model *m,
                                         struct catacal_planar_report *r);

/**
 * The pose of one view on fixed intrinsics: the corners' rays (catacal_model_backproject())
 * give a plane-to-ray homography (linear), decomposed into a pose, refined by
 * Levenberg-Marquardt on the pixel errors. Only the observations with obs[i].view ==
 * @p view are used.
 * @param[out] pose  the pose; @param[out] rms_px  its RMS, px (may be NULL).
 * @return CATACAL_OK, CATACAL_E_INVAL, CATACAL_E_NONFINITE, a model code,
 *         CATACAL_E_PLANAR_FEW_CORNERS (fewer than 4 corners in the view),
 *         CATACAL_E_PLANAR_INIT (a corner does not back-project, or no homography),
 *         CATACAL_E_PLANAR_SINGULAR.
 */
CATACAL_API int catacal_planar_pose(const struct catacal_planar_obs *obs, int n, int view,
                                    const struct catacal_model *m,
                                    struct catacal_planar_pose *pose, double *rms_px);

/**
 * The Cramer-Rao bound of the intrinsics for these board points seen with model @p m and
 * the views' poses (views[].pose, views with enabled = 0 or too few corners left out),
 * for i.i.d. Gaussian noise of @p sigma_px on u and v, the parameters fitted as @p o says
 * (the poses always fitted). The pixels in @p obs are not used.
 * @param[out] cov  enum catacal_planar_param order (held rows and columns 0);
 * @param[out] sd   its diagonal's square roots (either may be NULL).
 * @return as catacal_planar_calibrate().
 */
CATACAL_API int catacal_planar_covariance(const struct catacal_planar_obs *obs, int n,
                                          const struct catacal_planar_view *views,
                                          int nviews, const struct catacal_model *m,
                                          const struct catacal_planar_options *o,
                                          double sigma_px, void *ws, size_t ws_bytes,
                                          double cov[CATACAL_PLANAR_NINTR *
                                                     CATACAL_PLANAR_NINTR],
                                          double sd[CATACAL_PLANAR_NINTR]);

/* ---- one cylinder image and planar views in one fit (issue 17 item 3) ---- */

/*
 * The joint fit: the board corners of the views and the pattern points of one cylinder
 * image (catacal/pattern.h, the correspondences catacal-calib uses; no glass wall) of the
 * SAME camera, one model: the intrinsics (u0, v0, xi, gamma, aspect, lens) shared, one
 * pose per view and the cylinder's pose (psi, dx, dy, dz and, on request, its tilts). The
 * cylinder's many points of small noise pin the mirror and the centre; the views, at many
 * distances and tilts, separate the lens from the mirror, which one cylinder image cannot.
 * The residuals are weighted by 1 / sigma^2 of their kind (given, or estimated from the
 * residuals of each kind: variance components, re-estimated until they change by less than
 * 0.1 %), so the covariance is sigma-scaled (J^T W J)^-1 with every pose marginalised.
 * Per-view rejection as in catacal_planar_calibrate(); the cylinder is never rejected.
 */

/** How the joint fit works. Fill with catacal_planar_joint_options_default(). */
struct catacal_planar_joint_options {
	struct catacal_planar_options planar; /**< the intrinsics fitted (fit_aspect, fit_radial,
	                         fit_tangential, fit_intrinsics), the LM, the rejection and
	                         min_views; `init` is not used: the fit starts from the model
	                         and the views' poses given (catacal_planar_joint_run() finds
	                         them) */
	int fit_tilt;          /**< 1: the cylinder's tilt_x, tilt_y fitted; 0: held at 0
	                            (default 0) */
	double sigma_board_px; /**< standard deviation of a board corner's u and v, px, > 0;
	                            0: estimated from the board residuals (default 0) */
	double sigma_cyl_px;   /**< the same for a cylinder point; 0: estimated (default 0) */
	int sigma_rounds;      /**< most re-weightings when a sigma is estimated, 1 .. 100
	                            (default 8) */
	int fit_k2;            /**< with planar.fit_radial: 1 fits k2 too; 0 holds it at the
	                            start's (catacal_planar_joint_run(): at 0). Default 0: with
	                            k2 free the lens and the mirror trade along a ridge the views
	                            hardly bound (measured, docs/RESULTS.md: rays 0.09 deg off
	                            with it, 0.008 deg without, 24 views of a k 3.92 mirror) */
};

/** What the joint fit did. */
struct catacal_planar_joint_report {
	int views_used;      /**< board views in the final fit */
	int views_rejected;  /**< dropped by the outlier rule */
	int board_points;    /**< board corners in the final fit */
	int cyl_points;      /**< cylinder points */
	int nfit;            /**< parameters fitted: intrinsics + cylinder pose + 6 per view */
	int dof;             /**< 2 (board_points + cyl_points) - nfit */
	int iterations;      /**< LM iterations, summed */
	int stop;            /**< enum catacal_solve_stop of the last LM */
	int sigma_rounds;    /**< re-weightings made */
	double board_rms_px; /**< RMS of the board reprojection errors (views used), px */
	double cyl_rms_px;   /**< RMS of the cylinder reprojection errors, px */
	double sigma_board_px; /**< the board weight's sigma: given, or estimated */
	double sigma_cyl_px;   /**< the cylinder weight's sigma: given, or estimated */
	double chi2;         /**< weighted sum of squared residuals at the end */
	double cov[CATACAL_PLANAR_NINTR * CATACAL_PLANAR_NINTR]; /**< covariance of the
	                          intrinsics (enum catacal_planar_param order, held ones 0),
	                          (J^T W J)^-1 with every pose marginalised */
	double sd[CATACAL_PLANAR_NINTR]; /**< square roots of its diagonal */
	double sd_k, sd_alpha; /**< standard deviations of k and alpha (first order) */
	double cyl_sd[6];    /**< standard deviations of the cylinder pose P_c = R P_w + t: a
	                          small rotation vector applied to R on the left (rad; its Z
	                          part is psi's sd; X, Y 0 with the tilts held), then t (mm) */
};

/** Fill @p o with the defaults listed in the struct. */
CATACAL_API void catacal_planar_joint_options_default(struct catacal_planar_joint_options *o);

/** @return CATACAL_OK or CATACAL_E_JOINT (NULL or a field out of its range). */
CATACAL_API int catacal_planar_joint_options_check(const struct catacal_planar_joint_options *o);

/** Workspace bytes of catacal_planar_joint() for @p nviews views (1 ..
 *  CATACAL_PLANAR_MAX_VIEWS), or 0 out of range. */
CATACAL_API size_t catacal_planar_joint_workspace_bytes(int nviews);

/**
 * The joint Levenberg-Marquardt (see above) from the start given.
 * @param obs, n, views, nviews  the board corners and views, as catacal_planar_calibrate()
 *                     with init = 0: views[].pose is the start of each enabled view.
 * @param pts, npts    the cylinder's points (pw in R_w, px), at least
 *                     CATACAL_SOLVE_MIN_POINTS.
 * @param[in,out] m    in: the start, the intrinsics and the cylinder pose (dx, dy, dz,
 *                     psi; tilts too with fit_tilt, else taken as 0); out: the result.
 *                     Untouched on failure.
 * @param[out] r       report, or NULL.
 * @return CATACAL_OK, CATACAL_E_INVAL (NULL, n < 1, npts too small, a view index out of
 *         range), CATACAL_E_NONFINITE, CATACAL_E_BUFFER, CATACAL_E_JOINT (options), a
 *         model code for the start, CATACAL_E_PLANAR_FEW_VIEWS, CATACAL_E_PLANAR_INVISIBLE
 *         (a point cannot be projected from the start), CATACAL_E_PLANAR_SINGULAR.
 */
CATACAL_API int catacal_planar_joint(const struct catacal_planar_obs *obs, int n,
                                     struct catacal_planar_view *views, int nviews,
                                     const struct catacal_point *pts, int npts,
                                     const struct catacal_planar_joint_options *o, void *ws,
                                     size_t ws_bytes, struct catacal_model *m,
                                     struct catacal_planar_joint_report *r);

/* ---- host: corner files, allocation, leave-one-view-out ---- */

struct catacal_corner_set;

/**
 * The observations of a corner set (catacal/corners.h; host): corner (i, j) of view v
 * becomes {v, i * square_mm, j * square_mm, u, v}, in file order.
 * @param[out] obs  malloc'd array of *n entries (free()); NULL when *n = 0.
 * @return CATACAL_OK, CATACAL_E_INVAL, CATACAL_E_CORNERS_SET (catacal_corners_check()
 *         refused the set, @p diag says where), CATACAL_E_PLANAR_FEW_CORNERS (no corner at
 *         all) or CATACAL_E_NOMEM.
 */
CATACAL_API int catacal_planar_obs_from_corners(const struct catacal_corner_set *s,
                                                struct catacal_planar_obs **obs, int *n,
                                                struct catacal_diag *diag);

/**
 * catacal_planar_calibrate() with its workspace allocated (host); the same arguments and
 * codes, plus CATACAL_E_NOMEM; @p diag says what failed.
 */
CATACAL_API int catacal_planar_run(const struct catacal_planar_obs *obs, int n,
                                   struct catacal_planar_view *views, int nviews,
                                   const struct catacal_planar_options *o,
                                   struct catacal_model *m, struct catacal_planar_report *r,
                                   struct catacal_diag *diag);

/**
 * Leave-one-view-out prediction errors (host): for every view whose status in @p views
 * (the full fit's result) is CATACAL_PLANAR_VIEW_USED, calibrate on the other views
 * (views left out of the full fit stay out), fit that view's pose on the resulting
 * intrinsics and take the RMS of its corners (catacal_planar_pose()): the error of
 * predicting a view the calibration has not seen, given only its pose.
 * @param[out] pred_px  nviews entries: the RMS, px, or -1 for views not used in the full
 *                      fit and for folds that failed.
 * @param[out] folds_failed  how many folds failed (may be NULL).
 * @return CATACAL_OK (also when some folds failed), CATACAL_E_INVAL or CATACAL_E_NOMEM.
 */
CATACAL_API int catacal_planar_lovo(const struct catacal_planar_obs *obs, int n,
                                    const struct catacal_planar_view *views, int nviews,
                                    const struct catacal_planar_options *o, double *pred_px,
                                    int *folds_failed, struct catacal_diag *diag);

/** The separate fits behind catacal_planar_joint_run()'s start, for comparison. */
struct catacal_planar_joint_alone {
	int planar_rc;                   /**< catacal_planar_calibrate()'s code on the views */
	struct catacal_model planar;     /**< its model (when planar_rc is CATACAL_OK) */
	struct catacal_planar_report planar_report; /**< its report */
	int cyl_rc;                      /**< catacal_calib_solve()'s code on the points */
	struct catacal_model cylinder;   /**< its model, the aspect taken from the views' fit
	                                      (1 without it), no lens (when cyl_rc is OK) */
	double cyl_sigma_px;             /**< its residual sigma, px */
	int start;                       /**< the start the joint fit kept: 0 the planar fit's
	                                      intrinsics with the cylinder's pose, 1 the cylinder
	                                      fit's model */
};

/**
 * One cylinder image and planar views in one fit (host): the views calibrated alone
 * (catacal_planar_calibrate(), defaults but o->planar's fit flags and LM), the cylinder
 * alone (catacal_calib_solve(), the aspect of the views' fit), then catacal_planar_joint()
 * from two starts, the views' intrinsics with the cylinder's pose and the cylinder's model
 * (the views posed on it), weighted by the separate fits' sigmas; the lower cost is refitted
 * with @p o's sigmas (given or estimated).
 * @param pts, npts   the cylinder's correspondences (catacal_points_read(), the detector),
 *                    a print without glass wall.
 * @param[out] m      the model: intrinsics and the cylinder's pose.
 * @param[out] r      report, or NULL; @param[out] alone  the separate fits, or NULL.
 * @return as catacal_planar_joint(), CATACAL_E_JOINT_CYLINDER (the cylinder alone
 *         failed), CATACAL_E_NOMEM; @p diag says what failed.
 */
CATACAL_API int catacal_planar_joint_run(const struct catacal_planar_obs *obs, int n,
                                         struct catacal_planar_view *views, int nviews,
                                         const struct catacal_point *pts, int npts,
                                         const struct catacal_planar_joint_options *o,
                                         struct catacal_model *m,
                                         struct catacal_planar_joint_report *r,
                                         struct catacal_planar_joint_alone *alone,
                                         struct catacal_diag *diag);

#ifdef __cplusplus
}
#endif

#endif /* CATACAL_PLANAR_H */
