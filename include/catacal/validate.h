/**
 * @file catacal/validate.h
 * @brief How good a calibration is (host): reprojection errors, the paper's
 *        cross-validation, the jackknife and its chi-square test of the bias.
 *
 * The paper's section 5: the mean reprojection error over the 85 points (0.11 px, max
 * 1.81 px on its real image); 15 random points fitted, the other 70 tested, 100 times
 * (~0.3 px mean, ~2.3 px max); a jackknife over the 85 leave-one-out fits with a
 * chi-square test of the bias (0.0043). Everything random is drawn from catacal_rng with
 * the seed given: the same inputs give the same numbers.
 */
#ifndef CATACAL_VALIDATE_H
#define CATACAL_VALIDATE_H

#include <stdint.h>

#include "calib.h"
#include "model.h"
#include "pattern.h"

#ifdef __cplusplus
extern "C" {
#endif

/** Reprojection errors |projected - observed| (2-D, px) over a set of points. */
struct catacal_residuals {
	int points;     /**< points measured */
	double mean_px; /**< mean error */
	double rms_px;  /**< root mean square error */
	double max_px;  /**< largest error */
	int worst;      /**< index of the point with the largest error */
};

/**
 * Reprojection errors of @p m over @p pts.
 * @param[out] errors per-point errors (n values), or NULL.
 * @return CATACAL_OK, CATACAL_E_INVAL, a model code, or CATACAL_E_SOLVE_INVISIBLE (a
 *         point does not project: @p out is not filled).
 */
CATACAL_API int catacal_validate_residuals(const struct catacal_model *m,
                                           const struct catacal_point *pts, int n,
                                           double *errors, struct catacal_residuals *out);

/** The cross-validation's settings. */
struct catacal_crossval_options {
	int fit_points;  /**< points drawn for each fit, >= CATACAL_SOLVE_MIN_POINTS and < n;
	                      default 15 (the paper's) */
	int repetitions; /**< fits, 1 .. 100000; default 100 (the paper's) */
	uint64_t seed;   /**< seeds the draws; default 1 */
	int max_redraws; /**< per repetition, draws rejected because they hold fewer than 3
	                      lines or 3 heights (they cannot be fitted), >= 0; default 1000 */
};

/** Fill @p o with the defaults listed in the struct. */
CATACAL_API void catacal_crossval_options_default(struct catacal_crossval_options *o);

/** Cross-validation results (errors on the points left out of each fit). */
struct catacal_crossval {
	int repetitions;        /**< fits that succeeded (their errors are below) */
	int failures;           /**< fits whose solver chain failed (not in the statistics) */
	int redraws;            /**< draws rejected for too few lines or heights */
	int fit_points;         /**< points per fit */
	int test_points;        /**< points per test, n - fit_points */
	double mean_test_px;    /**< mean over the fits of the mean test error */
	double median_test_px;  /**< median over the fits of the mean test error */
	double worst_mean_px;   /**< largest mean test error of one fit */
	double mean_max_px;     /**< mean over the fits of the largest test error */
	double max_test_px;     /**< largest test error of all fits */
	double mean_fit_rms_px; /**< mean over the fits of the RMS error on the fitted points */
};

/**
 * The paper's cross-validation: @p o->repetitions times, draw o->fit_points distinct
 * points at random, calibrate on them with catacal_calib_solve() (options @p co, start
 * @p start: its aspect, and its centre with CATACAL_CALIB_CENTRE_GIVEN), and measure the
 * reprojection errors of the other points.
 * @return CATACAL_OK, CATACAL_E_INVAL (with the reason in @p diag), CATACAL_E_NOMEM, or
 *         CATACAL_E_SOLVE when no fit succeeded.
 */
CATACAL_API int catacal_validate_crossval(const struct catacal_point *pts, int n,
                                          const struct catacal_calib_options *co,
                                          const struct catacal_model *start,
                                          const struct catacal_crossval_options *o,
                                          struct catacal_crossval *out,
                                          struct catacal_diag *diag);

/** Jackknife results (paper section 5; Lecoutre and Tassi 1987). */
struct catacal_jackknife {
	int n;                                  /**< leave-one-out fits (one per point) */
	int failures;                           /**< leave-one-out fits that failed */
	double full[CATACAL_NPARAMS];           /**< T_n: the fit on all points */
	double mean[CATACAL_NPARAMS];           /**< mean of the leave-one-out fits T_(n-1)^i */
	double estimate[CATACAL_NPARAMS];       /**< J(T_n) = n T_n - (n - 1) mean */
	double bias[CATACAL_NPARAMS];           /**< T_n - J(T_n) = (n - 1) (mean - T_n) */
	double cov[CATACAL_NPARAMS * CATACAL_NPARAMS]; /**< jackknife covariance of T_n,
	                                            (n - 1) / n sum (T^i - mean)(T^i - mean)^T */
	double sd[CATACAL_NPARAMS];             /**< its diagonal's square roots */
	double chi2;                            /**< bias^T cov^-1 bias */
	int dof;                                /**< 8 */
	double p_value;                         /**< P(chi-square(8) >= chi2): small values say
	                                             the bias is significant */
};

/**
 * Jackknife: calibrate on all points and on every leave-one-out subset (options @p co,
 * start @p start as in catacal_validate_crossval()); psi values are compared modulo 2 pi
 * around the full fit's.
 * @return CATACAL_OK, CATACAL_E_INVAL, CATACAL_E_NOMEM, the full fit's error code, or
 *         CATACAL_E_SOLVE_SINGULAR (the jackknife covariance is singular: fewer than 9
 *         successful leave-one-out fits or identical ones).
 */
CATACAL_API int catacal_validate_jackknife(const struct catacal_point *pts, int n,
                                           const struct catacal_calib_options *co,
                                           const struct catacal_model *start,
                                           struct catacal_jackknife *out,
                                           struct catacal_diag *diag);

/** P(X >= x) for X chi-square with @p dof >= 1 degrees of freedom (exact, by recursion). */
CATACAL_API double catacal_validate_chi2_sf(double x, int dof);

/** The angle between the rays of two models over a part of the image (catacal_ray_error). */
struct catacal_ray_error {
	int samples;     /**< pixels back-projected by both models */
	int failed;      /**< pixels one of the models cannot back-project (beyond its asymptote) */
	double mean_deg; /**< mean angle between the two rays, degrees */
	double max_deg;  /**< largest angle, degrees */
	double worst_u;  /**< the pixel of the largest angle */
	double worst_v;
};

/**
 * The angle between the rays that @p ref (e.g. the truth) and @p m (e.g. a calibration)
 * assign to the same pixels: what a calibration error costs a user of the unwarp tables.
 *
 * Pixels are sampled on @p rings circles of radii r_min_px .. r_max_px (px along u,
 * centred on ref's (u0, v0), squeezed by ref's aspect along v) times @p spokes azimuths;
 * each is back-projected by both models in the mirror frame R_c, which is fixed to the
 * camera, so the pattern's pose and labelling play no part. A useful field is from the
 * camera's own reflection (the dark disc) out to the mirror rim; r_max_px <= 0 means
 * 0.98 x ref's asymptote radius. Pixels that either model cannot back-project are counted
 * in `failed`, not in the statistics.
 * @return CATACAL_OK, CATACAL_E_INVAL (NULL, rings or spokes outside 1 .. 10000, radii not
 *         0 <= r_min <= r_max), or a model code from catacal_model_check().
 */
CATACAL_API int catacal_ray_error(const struct catacal_model *ref, const struct catacal_model *m,
                                  double r_min_px, double r_max_px, int rings, int spokes,
                                  struct catacal_ray_error *out);

#ifdef __cplusplus
}
#endif

#endif /* CATACAL_VALIDATE_H */
