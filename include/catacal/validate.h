/**
 * @file catacal/validate.h
 * @brief How good a calibration is (host): reprojection errors, the paper's
 *        cross-validation, the jackknife and its chi-square test of the bias.
 *
 * Thread safety: reentrant (no global state); distinct validations may run in distinct
 * threads.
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
#include "detect.h"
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

/* ---- acceptance: plausibility and the goodness-of-fit test (issue 15, issue 11 item 1) -- */

/**
 * The physical plausibility of @p m for a @p width x @p height image of @p pattern (NULL:
 * the pattern limits are skipped): catacal_model_limits() and catacal_model_plausible(),
 * with a sentence naming the parameter, its value and its range in @p diag.
 * @return CATACAL_OK, a code of catacal_model_check(), CATACAL_E_INVAL or
 *         CATACAL_E_MODEL_IMPLAUSIBLE.
 */
CATACAL_API int catacal_validate_plausible(const struct catacal_model *m, int width, int height,
                                           const struct catacal_pattern *pattern,
                                           struct catacal_diag *diag);

/**
 * Are the points the pattern's crossings at all? A point's label (line j, circle i) is only
 * defined while its error is below half the distance to the neighbouring crossings in the
 * image: beyond, the label could as well be the neighbour's. So the RMS reprojection error
 * of @p m must be below half the median distance between the projections of neighbouring
 * crossings (adjacent line on the same circle, adjacent circle on the same line) among
 * @p pts. A bound from the pattern's image, not from any noise figure; it needs no noise
 * estimate, so it also holds for given points whose noise is unknown.
 * @param[out] rms_px, spacing_px the RMS error and the median neighbour distance (or NULL).
 * @return CATACAL_OK, CATACAL_E_INVAL, a model code, CATACAL_E_SOLVE_INVISIBLE, or
 *         CATACAL_E_MODEL_IMPLAUSIBLE (with the figures in @p diag).
 */
CATACAL_API int catacal_validate_labels(const struct catacal_model *m,
                                        const struct catacal_point *pts, int n,
                                        double *rms_px, double *spacing_px,
                                        struct catacal_diag *diag);

/**
 * The measurement noise of detected points, predicted from the detector's own fits
 * (independently of any calibration). Point i is line j x circle c; its tangential error
 * comes from line j's fit, its radial error from circle c's: with s the fit's RMS
 * residual over n inliers,
 *   var_t = s_j^2 / (n_j - 2) (1 + 12 t^2 / L^2)   (a straight-line fit: t the position
 *           along the line from the middle of its inliers, L their extent)
 *   var_r = 5 s_c^2 / (n_c - 5)                     (a 5-parameter ellipse fit: the mean
 *           leverage 5 / n)
 * per coordinate, px^2. Radial and tangential are about (@p u0, @p v0). Consecutive samples
 * of a fit are not independent (they are one pixel apart and share blurred pixels): with
 * rho the lag-1 correlation of a fit's residuals (@p line_rho, @p circle_rho, indexed like
 * det->lines and det->circles; NULL: 0), each variance is multiplied by
 * (1 + rho) / (1 - rho), the AR(1) effective-sample-size factor (rho clipped to 0 .. 0.9).
 * @param[out] var_t, var_r n values each.
 * @param[out] sources the number of independent noise sources behind the points: 2 per
 *             line and 5 per circle used (errors of points on one line are correlated).
 * @return CATACAL_OK, CATACAL_E_INVAL, or CATACAL_E_RANGE when a point's line or circle is
 *         not in @p det or its fit has too few inliers to give a noise.
 */
CATACAL_API int catacal_validate_detect_noise(const struct catacal_detect_result *det,
                                              const struct catacal_point *pts, int n,
                                              double u0, double v0, const double *line_rho,
                                              const double *circle_rho, double *var_t,
                                              double *var_r, int *sources);

/** The goodness-of-fit test's result. */
struct catacal_fit_test {
	int tested;        /**< 1 if run; 0 when no measurement noise is known */
	int points;        /**< n */
	double rms_px;     /**< RMS residual per coordinate, px */
	double noise_px;   /**< RMS predicted measurement noise per coordinate, px */
	double chi2;       /**< sum over points of e_t^2 / var_t + e_r^2 / var_r */
	int dof;           /**< 2 n - nfit */
	double ratio;      /**< sqrt(chi2 / dof): the residual in units of the noise; ~1 when the
	                        model explains the data */
	int nu;            /**< effective degrees of freedom, min(2 n, sources) - nfit */
	double p_value;    /**< P(chi-square(nu) >= nu * chi2 / dof) */
	double level;      /**< CATACAL_FIT_LEVEL */
	double min_ratio;  /**< CATACAL_FIT_MIN_RATIO */
	int poor;          /**< 1: the model does not explain the data: p_value < level and
	                        ratio > min_ratio */
};

/**
 * The test's level: a calibration whose model is right is refused once in 1000. It is a
 * false-alarm rate chosen before any measurement, not a threshold fitted to renders.
 */
#define CATACAL_FIT_LEVEL 1e-3

/**
 * And the misfit must matter: a residual more than twice the noise, i.e. a model error at
 * least sqrt(3) = 1.7 times the noise itself. The chi-square test alone detects model
 * errors far below the noise, and the detector's own small systematic errors (measured:
 * the residual of aligned renders is 1.1 .. 1.5 times the predicted noise) would refuse
 * good calibrations; a misaligned mirror, a wrong pattern file or non-square pixels give
 * ratios of 10 to 1000 (tests/stress/fit_rates.sh).
 */
#define CATACAL_FIT_MIN_RATIO 2.0

/**
 * Goodness of fit of @p m to @p pts against their measurement noise: the residual of each
 * point split into its radial and tangential parts about the model's centre, each divided
 * by its predicted variance (@p var_t, @p var_r, or @p sigma_px^2 for every point when they
 * are NULL), summed: chi2. If the model is right and the noise is as predicted, chi2 / dof
 * is about 1 and nu chi2 / dof follows chi-square(nu) (Satterthwaite: points sharing a
 * line or circle share its fit's error, so only @p sources of the 2 n errors are
 * independent; @p sources <= 0 means all 2 n). Refused (poor) when p < CATACAL_FIT_LEVEL
 * and sqrt(chi2 / dof) > CATACAL_FIT_MIN_RATIO. @p nfit: the parameters the calibration
 * fitted (8 .. CATACAL_NPARAMS_EXT; <= 0: 8), dof = 2 n - nfit.
 * @return CATACAL_OK (also when poor: see out->poor), CATACAL_E_INVAL (2 n <= nfit, or no
 *         positive variance), a model code, or CATACAL_E_SOLVE_INVISIBLE.
 */
CATACAL_API int catacal_validate_fit_test(const struct catacal_model *m,
                                          const struct catacal_point *pts, int n,
                                          const double *var_t, const double *var_r,
                                          double sigma_px, int sources, int nfit,
                                          struct catacal_fit_test *out);

struct catacal_quasi;

/**
 * catacal_validate_fit_test() of a quasi-central model (catacal/quasi.h): the residuals
 * are catacal_quasi_project()'s, the radial and tangential directions about q->m's centre,
 * and @p nfit counts the extension's parameters too (8 .. CATACAL_QUASI_NPARAMS; <= 0: 8).
 * Used when the model-selection test kept the extension, so a tilted mirror the extended
 * model explains passes while one it does not explain is still refused.
 * @return as catacal_validate_fit_test(), with catacal_quasi_check()'s codes.
 */
CATACAL_API int catacal_validate_fit_test_quasi(const struct catacal_quasi *q,
                                                const struct catacal_point *pts, int n,
                                                const double *var_t, const double *var_r,
                                                double sigma_px, int sources, int nfit,
                                                struct catacal_fit_test *out);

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

/** P(F >= f) for F with (@p d1, @p d2) degrees of freedom (NaN for d1 or d2 < 1). */
CATACAL_API double catacal_validate_f_sf(double f, int d1, int d2);

/** Level of the lens probe's F-test: chosen before any measurement, as the selection's. */
#define CATACAL_LENS_PROBE_LEVEL 0.01
/** The probe's grid of k1: steps of 0.05 from 0 down 12 steps and up 8 (-0.6 .. 0.4). */
#define CATACAL_LENS_PROBE_STEP 0.05
#define CATACAL_LENS_PROBE_STEPS_NEG 12
#define CATACAL_LENS_PROBE_STEPS_POS 8
/** ... and of k2: the same steps, 6 each way (-0.3 .. 0.3). */
#define CATACAL_LENS_PROBE_STEPS_K2 6

/** What catacal_validate_lens_probe() found. */
struct catacal_lens_probe {
	int tested;           /**< 1 if run */
	int coef;             /**< the coefficient that explains the data best:
	                           CATACAL_LENS_K1 or CATACAL_LENS_K2 */
	double value;         /**< its value (a hint: one image cannot tell a radial lens from
	                           k and alpha well) */
	double k1;            /**< the best k1 alone (k2 = 0) */
	double k2;            /**< the best k2 alone (k1 = 0) */
	double rms0_px;       /**< residual RMS per coordinate without a lens, px */
	double rms1_px;       /**< with that coefficient, px */
	double f_stat;        /**< F of that one coefficient, scaled for shared errors */
	int df2;              /**< its denominator degrees of freedom, nu */
	double p_value;       /**< 2 P(F(1, nu) >= F), the better of the two (Bonferroni), <= 1 */
	double level;         /**< CATACAL_LENS_PROBE_LEVEL */
	int suspected;        /**< 1: p_value < level: the data call for a camera lens */
	double ray_mean_deg;  /**< angle between the rays of the two explanations (no lens, that
	                           coefficient) from 0.1 alpha to 0.98 of the asymptote radius */
	double ray_max_deg;
	struct catacal_model with_lens; /**< the calibration with that coefficient */
};

/**
 * Would a camera lens explain the data better than @p m (no lens)? A lens with radial
 * distortion k1 is nearly a change of k and alpha on one cylinder image, so a mild lens
 * leaves a small residual and passes the fit test while its rays go astray. The probe
 * refits (catacal_solve_refine(), options @p so or the defaults, wall and optional
 * parameters as there) with k1 (k2 = 0), then k2 (k1 = 0), held on the grids above and
 * refined by golden section, and tests the better with the nested F-test (one parameter,
 * two tried: twice its p-value), its statistic scaled by nu / (2 n - p) for @p sources
 * independent errors (catacal_validate_detect_noise(); <= 0: 2 n). A
 * significant k1 means the data show a lens the model absorbs; the ray angle between the
 * two explanations says what is at stake. It cannot show a lens the data do not
 * distinguish (bench_lens measures where that is).
 * @return CATACAL_OK, CATACAL_E_INVAL (NULL, @p m has a lens), a model code,
 *         CATACAL_E_SOLVE_FEW_POINTS or CATACAL_E_SOLVE (the refit of @p m failed).
 */
CATACAL_API int catacal_validate_lens_probe(const struct catacal_point *pts, int n,
                                            const struct catacal_model *m,
                                            const struct catacal_solve_options *so,
                                            int sources, struct catacal_lens_probe *out);

#ifdef __cplusplus
}
#endif

#endif /* CATACAL_VALIDATE_H */
