/**
 * @file catacal/solve.h
 * @brief The calibration solvers (core, freestanding): from correspondences to a model.
 *
 * Thread safety: reentrant: all state lives in the caller's workspace and outputs.
 *
 * DESIGN.md 4, in the order the calibration chain (catacal/calib.h) calls them:
 *
 * 1. catacal_solve_centre(): (u0, v0) as the least-squares intersection of the radial
 *    lines fitted to the points of each vertical line (an image of a vertical line is a
 *    straight line through the image of the mirror axis, whatever Delta is).
 * 2. catacal_solve_psi_delta() (the recommended linear N-point solver) or
 *    catacal_solve_psi_delta_triplets() (the paper's section 3.1, corrected, with robust
 *    statistics over many triplets): psi, dx, dy for a given centre. dz plays no role.
 * 3. catacal_solve_alpha() and catacal_solve_dzk_cost(): for a given (dz, k) the focal
 *    alpha is linear, so it has a closed form; the host minimises the remaining cost over
 *    (dz, k) with Nelder-Mead (paper 3.2).
 * 4. catacal_solve_refine(): joint Levenberg-Marquardt over all 8 parameters (beyond the
 *    paper, required: the paper's steps alone lose a factor ~2 in the centre's standard
 *    deviation), with the covariance of the result.
 *
 * Input: an array of struct catacal_point (catacal/pattern.h): `line` and `circle` name the
 * vertical line and the height of the intersection, `pw` its R_w coordinates in mm, `px`
 * the pixel where it is seen (DESIGN.md 2 conventions). The pixel aspect ratio is taken
 * from the model (model.aspect, alpha_v / alpha_u, not estimated here): every solver
 * divides v - v0 by it before using the square-pixel geometry, and the residuals stay in
 * pixels.
 *
 * Requirements checked by every solver, with their codes:
 * - n >= CATACAL_SOLVE_MIN_POINTS (CATACAL_E_SOLVE_FEW_POINTS);
 * - at least 3 distinct vertical lines (CATACAL_E_SOLVE_FEW_LINES);
 * - the (dz, k, alpha) stage and the joint refinement: at least 3 distinct heights
 *   (CATACAL_E_SOLVE_FEW_CIRCLES: two heights give two radii for three unknowns);
 * - finite coordinates (CATACAL_E_NONFINITE), line in [0, CATACAL_PATTERN_MAX_VLINES),
 *   circle in [0, CATACAL_PATTERN_MAX_HLINES) (CATACAL_E_INVAL).
 *
 * Memory: catacal_solve_centre(), catacal_solve_psi_delta(), catacal_solve_alpha(),
 * catacal_solve_dzk_cost(), catacal_solve_refine() and catacal_solve_covariance() work in
 * O(1) memory: their deepest stack is catacal_solve_refine()'s, about 7.6 kB (its own
 * 5.4 kB frame: normal matrices sized for the 11 extended parameters and the report with
 * its 11 x 11 covariance; plus the 2.2 kB of the SPD inverse; measured with -fstack-usage
 * on a Cortex-M7 at -Os). Only the
 * triplet solver needs a workspace, catacal_solve_workspace_bytes() = 32 bytes per triplet
 * (16 kB with the default 500 triplets). Nothing allocates. Code size of the solvers:
 * 9.0 kB on a Cortex-M7 (-Os), and 3.4 kB for the glass wall (src/core/refract.c).
 */
#ifndef CATACAL_SOLVE_H
#define CATACAL_SOLVE_H

#include <stdint.h>

#include "model.h"
#include "pattern.h"

#ifdef __cplusplus
extern "C" {
#endif

/** Fewest correspondences any solver accepts (the joint refinement has 8 unknowns). */
#define CATACAL_SOLVE_MIN_POINTS 5

/** Most triplets the triplet solver draws (its workspace is 32 bytes per triplet). */
#define CATACAL_SOLVE_MAX_TRIPLETS 100000

/**
 * Cost returned by catacal_solve_dzk_cost() for an impossible (dz, k): at least this
 * value, growing with how far the parameters are from a valid region so that a
 * derivative-free minimiser is led back. Finite, never NaN.
 */
#define CATACAL_SOLVE_PENALTY 1e20

/** How the solvers work. Fill with catacal_solve_options_default(). */
struct catacal_solve_options {
	double min_sin;     /**< pixel directions of two points whose |sin(angle)| is below this
	                         are too close to a double root (|D| ~ 0) to pair in a triplet;
	                         0 .. 1; default 0.05 (2.9 degrees) */
	int triplets;       /**< triplets the triplet solver draws, 1 .. CATACAL_SOLVE_MAX_TRIPLETS;
	                         default 500 (16 kB of workspace) */
	uint64_t seed;      /**< seeds the triplet draw (deterministic); default 1 */
	double reject_mad;  /**< the triplet solver drops estimates farther than this many
	                         robust standard deviations (1.4826 MAD) from the median, > 0;
	                         default 3 */
	int lm_max_iter;    /**< Levenberg-Marquardt iterations, 1 .. 10000; default 200 */
	double lm_ftol;     /**< stop when the cost decreases by less than this fraction, >= 0;
	                         default 1e-14 */
	double lm_xtol;     /**< stop when every parameter moves by less than this fraction of
	                         (|value| + 1 in its unit), >= 0; default 1e-12 */
	double huber_px;    /**< Huber threshold on each point's reprojection error, px: points
	                         beyond it get weight huber_px / error (robust against
	                         outliers); 0 = plain least squares (default). Typical 3 x the
	                         detection noise, e.g. 0.5 */
	struct catacal_wall wall; /**< the glass wall between the mirror and the print
	                         (catacal_pattern_wall() of the pattern file); every stage that
	                         projects pattern points (alpha, the (dz, k) cost, the joint LM,
	                         the covariances) projects them through it. Default: none
	                         (thickness 0). An input, never fitted: its thickness is 99.8 %
	                         correlated with alpha and dz */
	int fit_aspect;     /**< 1: the joint LM also fits the pixel aspect alpha_v / alpha_u
	                         (a 9th parameter, from the pattern itself), starting from
	                         m->aspect; 0: aspect held (default) */
	int fit_tilt;       /**< 1: the joint LM also fits the pattern's tilts tilt_x, tilt_y
	                         (catacal/model.h), starting from m->tilt_x, m->tilt_y; 0: held
	                         (default) */
};

/** Fill @p o with the defaults listed in the struct. */
CATACAL_API void catacal_solve_options_default(struct catacal_solve_options *o);

/** @return CATACAL_OK, CATACAL_E_INVAL (NULL or a field out of its documented range). */
CATACAL_API int catacal_solve_options_check(const struct catacal_solve_options *o);

/**
 * Workspace bytes the triplet solver needs with these options (32 per triplet), or 0 if
 * @p o is NULL or invalid.
 */
CATACAL_API size_t catacal_solve_workspace_bytes(const struct catacal_solve_options *o);

/**
 * Validate the correspondences: count, finiteness, index ranges; count the distinct
 * vertical lines and heights (circle indices).
 * @param[out] lines, circles  distinct counts, or NULL.
 * @return CATACAL_OK, CATACAL_E_INVAL, CATACAL_E_NONFINITE, CATACAL_E_SOLVE_FEW_POINTS or
 *         CATACAL_E_SOLVE_FEW_LINES. (Too few heights is left to the stages that need them.)
 */
CATACAL_API int catacal_solve_check_points(const struct catacal_point *pts, int n, int *lines,
                                           int *circles);

/**
 * The image of the mirror axis as the least-squares intersection of the radial lines:
 * per vertical line with at least 2 points a total-least-squares line through its pixels,
 * then the point nearest to all of them (each line weighted equally).
 * @param[out] centre (u0, v0), px; untouched on failure.
 * @return CATACAL_OK, a catacal_solve_check_points() code, or CATACAL_E_SOLVE_DEGENERATE
 *         (fewer than 2 non-parallel lines with 2 distinct pixels each).
 */
CATACAL_API int catacal_solve_centre(const struct catacal_point *pts, int n, double centre[2]);

/** What the psi, dx, dy solvers saw. */
struct catacal_psi_report {
	int points;            /**< correspondences used */
	int lines;             /**< distinct vertical lines */
	int votes_positive;    /**< points in front (lambda > 0) with the chosen psi */
	int votes_negative;    /**< points behind; the chosen psi has the majority */
	double sv_ratio;       /**< linear solver: smallest / second-smallest singular value
	                            of the scaled system (0 for exact data; near 1 means no
	                            solution stands out) */
	int triplets_drawn;    /**< triplet solver: triplets tried */
	int triplets_degenerate; /**< rejected: a pair with |D| ~ 0 or no defined psi */
	int triplets_rejected; /**< dropped by the robust statistics */
	int triplets_used;     /**< averaged into the result */
};

/**
 * psi, dx, dy by the linear N-point radial-alignment solver (DESIGN.md 4). With centred,
 * square-pixel m = (u - u0, (v - v0) / aspect) and the horizontal part (X, Y) of each
 * point, every point gives the row [X m_y - Y m_x, X m_x + Y m_y, -m_y, m_x] . w = 0,
 * w = (cos psi, sin psi, p, q), (p, q) = Rz(-psi) (dx, dy). Rows are scaled by 1 / |m| and
 * the world by the pattern radius; w is the right singular vector of the smallest singular
 * value (Givens QR then one-sided Jacobi SVD: no squared condition number); psi vs psi +
 * pi is decided by the majority of lambda > 0 (a point lies on its pixel's side of F).
 *
 * Uses m->u0, m->v0, m->aspect; sets m->psi (in [-pi, pi)), m->dx, m->dy; leaves the rest.
 * Points within 1e-9 px of the centre carry no direction and are skipped.
 * @param[out] r report, or NULL.
 * @return CATACAL_OK, a catacal_solve_check_points() code, a model code (aspect), or
 *         CATACAL_E_SOLVE_DEGENERATE (the null space is not one-dimensional); @p m is
 *         untouched on failure.
 */
CATACAL_API int catacal_solve_psi_delta(const struct catacal_point *pts, int n,
                                        struct catacal_model *m,
                                        struct catacal_psi_report *r);

/**
 * psi, dx, dy by the paper's triplet formula, corrected (DESIGN.md 4: T = P' - P; with a
 * common base point P the X-terms of eq. 18 vanish):
 *
 *     tan psi = (D N1'' - D'' N1) / (D'' N2 - D N2'')
 *     N1 = m'_y T_x - m'_x T_y,  N2 = m'_x T_x + m'_y T_y,  D = m'_x m_y - m_x m'_y
 *
 * and the same for (P, P''). The sign of (cos psi, sin psi) makes lambda = (cos psi N1 +
 * sin psi N2) / D positive for both pairs (triplets where the two disagree are
 * degenerate); then Delta = P - lambda Rz(psi) m. The paper's "robust statistics over
 * many triplets": o->triplets triplets of points on three different vertical lines are
 * drawn with a generator seeded by o->seed, pairs with |sin| < o->min_sin rejected; the
 * estimates farther than o->reject_mad robust standard deviations from the median (in
 * psi, dx or dy) are dropped and the rest averaged.
 *
 * Same inputs and outputs as catacal_solve_psi_delta().
 * @param ws, ws_bytes  workspace of at least catacal_solve_workspace_bytes(o) bytes,
 *                      aligned for double.
 * @return as catacal_solve_psi_delta(), or CATACAL_E_BUFFER, or CATACAL_E_SOLVE_DEGENERATE
 *         (no usable triplet).
 */
CATACAL_API int catacal_solve_psi_delta_triplets(const struct catacal_point *pts, int n,
                                                 struct catacal_model *m,
                                                 const struct catacal_solve_options *o,
                                                 void *ws, size_t ws_bytes,
                                                 struct catacal_psi_report *r);

/**
 * The best focal alpha for the other parameters of @p m (alpha itself is ignored): the
 * pixel is linear in alpha, so alpha = sum(G . m) / sum(G . G) with G the projection for
 * alpha = 1 (v scaled by aspect) and m the centred pixel (DESIGN.md 4).
 * @param[out] alpha  px; @param[out] cost  sum of squared residuals with it, px^2 (either
 *             may be NULL).
 * @return CATACAL_OK, a check code, a model code (k <= 2 etc.),
 *         CATACAL_E_SOLVE_INVISIBLE (a point is above the asymptote for this k, dz) or
 *         CATACAL_E_SOLVE_DEGENERATE (the best alpha is not positive).
 */
CATACAL_API int catacal_solve_alpha(const struct catacal_point *pts, int n,
                                    const struct catacal_model *m, double *alpha,
                                    double *cost);

/**
 * The cost minimised over (dz, k) by Nelder-Mead: the sum of squared reprojection errors
 * (px^2) of @p m with dz and k replaced and alpha in closed form. For k <= 2, an invisible
 * point or a non-positive alpha it returns CATACAL_SOLVE_PENALTY times (1 + how far the
 * parameters are from valid): large, finite, never NaN.
 * @param[out] alpha the closed-form alpha (0 when penalised), or NULL.
 */
CATACAL_API double catacal_solve_dzk_cost(const struct catacal_point *pts, int n,
                                          const struct catacal_model *m, double dz, double k,
                                          double *alpha);

/**
 * catacal_solve_alpha() for pattern points seen through a glass wall (catacal/pattern.h):
 * G is the projection of each point's wall crossing (catacal_wall_refract() from F =
 * (dx, dy, dz)) and honours the model's tilts. @p wall NULL or of thickness 0: exactly
 * catacal_solve_alpha(). A point without a refracted path counts as invisible.
 */
CATACAL_API int catacal_solve_alpha_wall(const struct catacal_point *pts, int n,
                                         const struct catacal_model *m,
                                         const struct catacal_wall *wall, double *alpha,
                                         double *cost);

/**
 * catacal_solve_dzk_cost() through a glass wall (the crossings move with dz, so they are
 * recomputed at each evaluation). @p wall NULL or of thickness 0: exactly
 * catacal_solve_dzk_cost().
 */
CATACAL_API double catacal_solve_dzk_cost_wall(const struct catacal_point *pts, int n,
                                               const struct catacal_model *m,
                                               const struct catacal_wall *wall, double dz,
                                               double k, double *alpha);

/** Why catacal_solve_refine() stopped (positive: success, NLopt-style). */
enum catacal_solve_stop {
	CATACAL_SOLVE_STOP_NONE = 0,    /**< not run */
	CATACAL_SOLVE_STOP_FTOL = 1,    /**< relative cost decrease below lm_ftol */
	CATACAL_SOLVE_STOP_XTOL = 2,    /**< relative step below lm_xtol */
	CATACAL_SOLVE_STOP_ZERO = 3,    /**< the residuals vanished (exact data) */
	CATACAL_SOLVE_STOP_DAMPING = 4, /**< no step decreases the cost any more (round-off) */
	CATACAL_SOLVE_STOP_MAXITER = 5  /**< lm_max_iter iterations done: not converged */
};

/** A constant English phrase for a stop reason. */
CATACAL_API const char *catacal_solve_stop_string(int stop);

/** What the joint refinement did and how certain its result is. */
struct catacal_solve_report {
	int stop;                     /**< enum catacal_solve_stop */
	int iterations;               /**< accepted + rejected steps */
	int evaluations;              /**< cost evaluations (each one pass over the points) */
	int points;                   /**< correspondences */
	int dof;                      /**< degrees of freedom, 2 points - 8 */
	double cost_initial;          /**< cost at the start: sum of squared errors, px^2
	                                   (Huber cost when huber_px > 0) */
	double cost;                  /**< cost at the end */
	double rms_px;                /**< RMS of the 2-D reprojection errors, px */
	double sigma_px;              /**< residual standard deviation per coordinate,
	                                   sqrt(weighted SSR / dof), px */
	int downweighted;             /**< points with Huber weight < 1 at the end */
	double cov[CATACAL_NPARAMS * CATACAL_NPARAMS]; /**< covariance of the 8 model
	                                   parameters (enum catacal_param order, psi in rad):
	                                   (J^T W J)^-1 sigma^2 */
	double sd[CATACAL_NPARAMS];   /**< square roots of cov's diagonal */
	double xi, gamma;             /**< unified model of the result (catacal_model_to_unified) */
	double sd_xi, sd_gamma;       /**< their standard deviations (gamma is a parameter of
	                                   the refinement, xi a function of k) */
	double corr_k_alpha;          /**< correlation of k and alpha (about 0.99: why the
	                                   refinement works with gamma) */
	int nfit;                     /**< parameters fitted: 8, + 1 with fit_aspect, + 2 with
	                                   fit_tilt (dof = 2 points - nfit) */
	double cov_ext[CATACAL_NPARAMS_EXT * CATACAL_NPARAMS_EXT]; /**< covariance of the 11
	                                   extended parameters (enum catacal_param order; the
	                                   rows and columns of the parameters held are 0); cov
	                                   is its first 8 x 8 block */
	double sd_ext[CATACAL_NPARAMS_EXT]; /**< square roots of cov_ext's diagonal */
};

/**
 * Joint Levenberg-Marquardt over all 8 parameters (DESIGN.md 4, beyond the paper),
 * starting from @p m. Parametrisation (u0, v0, k, gamma = alpha / (k - 1), dx, dy, dz,
 * psi): k and alpha are 0.99 correlated, k and gamma are not (condition number 157 ->
 * 33). Analytic Jacobian (catacal_model_project_jacobian()), Marquardt's diagonal
 * scaling, steps that leave k <= 2 or a point invisible are rejected like steps that raise
 * the cost. With o->huber_px > 0, iteratively reweighted Huber cost. m->aspect and the
 * tilts are held unless o->fit_aspect / o->fit_tilt free them (then 9 to 11 parameters,
 * analytic Jacobian columns too). Pattern points are projected through o->wall.
 *
 * @param[in,out] m start on entry, the result on exit (psi wrapped into [-pi, pi)); left
 *               unchanged on failure.
 * @param[out] r  report (covariance from the final Jacobian), or NULL.
 * @return CATACAL_OK (also when r->stop is CATACAL_SOLVE_STOP_MAXITER: the result is the
 *         best found, flagged), a check code, CATACAL_E_SOLVE_FEW_CIRCLES, a model code
 *         for an invalid start, CATACAL_E_SOLVE_INVISIBLE (a point cannot be projected at
 *         the start) or CATACAL_E_SOLVE_SINGULAR (J^T J is singular: the points do not
 *         determine the 8 parameters).
 */
CATACAL_API int catacal_solve_refine(const struct catacal_point *pts, int n,
                                     struct catacal_model *m,
                                     const struct catacal_solve_options *o,
                                     struct catacal_solve_report *r);

/**
 * Covariance (J^T J)^-1 sigma^2 of the 8 parameters at @p m for i.i.d. Gaussian pixel
 * noise of standard deviation @p sigma_px on u and v: the Cramer-Rao bound of any
 * unbiased estimator from these points (the pixels of @p pts are not used, only their
 * 3-D points).
 * @param[out] cov 8 x 8 (enum catacal_param order), @param[out] sd its diagonal's square
 *             roots (either may be NULL).
 * @return CATACAL_OK, a check code, a model code, CATACAL_E_SOLVE_INVISIBLE or
 *         CATACAL_E_SOLVE_SINGULAR.
 */
CATACAL_API int catacal_solve_covariance(const struct catacal_point *pts, int n,
                                         const struct catacal_model *m, double sigma_px,
                                         double cov[CATACAL_NPARAMS * CATACAL_NPARAMS],
                                         double sd[CATACAL_NPARAMS]);

/**
 * catacal_solve_covariance() for the parameter set and the wall of @p o (o->fit_aspect,
 * o->fit_tilt, o->wall): the Cramer-Rao bound of the 8 to 11 fitted parameters.
 * @param[out] cov CATACAL_NPARAMS_EXT^2 (enum catacal_param order; rows and columns of
 *             held parameters are 0), @param[out] sd its diagonal's square roots (either
 *             may be NULL).
 * @return as catacal_solve_covariance(), or CATACAL_E_INVAL for bad options.
 */
CATACAL_API int catacal_solve_covariance_ext(
	const struct catacal_point *pts, int n, const struct catacal_model *m,
	const struct catacal_solve_options *o, double sigma_px,
	double cov[CATACAL_NPARAMS_EXT * CATACAL_NPARAMS_EXT], double sd[CATACAL_NPARAMS_EXT]);

#ifdef __cplusplus
}
#endif

#endif /* CATACAL_SOLVE_H */
