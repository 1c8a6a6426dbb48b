/**
 * @file catacal/calib.h
 * @brief The calibration chain (host): correspondences in, model and report out, and the
 *        (dz, k) Nelder-Mead stage. (Correspondence files: catacal_points_read() in
 *        catacal/detect.h.)
 *
 * Thread safety: reentrant: every call works on the caller's objects and its own NLopt
 * object, so distinct calibrations may run in distinct threads at once.
 *
 * catacal_calib_solve() runs DESIGN.md 4 in order, timing and reporting every stage:
 *
 *     1. input     check the correspondences (>= 3 lines, >= 3 heights, finite values)
 *     2. centre    (u0, v0): least-squares intersection of the radial lines
 *                  (catacal_solve_centre()), or the centre given in the model
 *     3. psi       psi, dx, dy: linear solver (default) or the paper's triplets
 *     4. nm        (dz, k) by Nelder-Mead (NLopt NLOPT_LN_NELDERMEAD), alpha in closed form
 *     5. lm        joint Levenberg-Marquardt over all 8 parameters, covariance
 *
 * Stages 2-4 are the paper's method ("the paper's steps"); stage 5 is catacal's addition,
 * which brings every parameter to its Cramer-Rao bound. The pixel aspect ratio is not
 * estimated: it is taken from the model passed in (model.aspect, 1 for square pixels;
 * the detector can measure it from the mirror rim, paper 2.2) and applied by every stage.
 *
 * NLopt is used through this module only; no NLopt type appears in a public header, and
 * NLopt's result codes are reported as plain ints (catacal_calib_nlopt_string()).
 */
#ifndef CATACAL_CALIB_H
#define CATACAL_CALIB_H

#include "model.h"
#include "pattern.h"
#include "solve.h"

#ifdef __cplusplus
extern "C" {
#endif

/** The stages of the chain, in order (a report names the one that failed). */
enum catacal_calib_stage {
	CATACAL_CALIB_STAGE_INPUT = 1,  /**< checking the correspondences */
	CATACAL_CALIB_STAGE_CENTRE = 2, /**< (u0, v0) from the radial lines */
	CATACAL_CALIB_STAGE_PSI = 3,    /**< psi, dx, dy */
	CATACAL_CALIB_STAGE_NM = 4,     /**< (dz, k) by Nelder-Mead, alpha in closed form */
	CATACAL_CALIB_STAGE_LM = 5,     /**< joint Levenberg-Marquardt */
	CATACAL_CALIB_STAGE_DONE = 6    /**< every stage succeeded */
};

/** Short name of a stage ("input", "centre", "psi", "nm", "lm", "done"). */
CATACAL_API const char *catacal_calib_stage_name(int stage);

/** Which psi, dx, dy solver the chain uses. */
enum catacal_calib_psi {
	CATACAL_CALIB_PSI_LINEAR = 0,  /**< linear N-point solver (catacal_solve_psi_delta()) */
	CATACAL_CALIB_PSI_TRIPLETS = 1 /**< the paper's triplets with robust statistics */
};

/** Where the chain's centre comes from. */
enum catacal_calib_centre {
	CATACAL_CALIB_CENTRE_POINTS = 0, /**< least-squares intersection of the lines through
	                                      the points of each vertical line (default) */
	CATACAL_CALIB_CENTRE_GIVEN = 1   /**< the u0, v0 of the model passed in (e.g. the
	                                      detector's intersection of the fitted lines) */
};

/** How to calibrate. Fill with catacal_calib_options_default(). */
struct catacal_calib_options {
	struct catacal_solve_options solve; /**< the core solvers' options (defaults there) */
	int psi_method;     /**< enum catacal_calib_psi; default CATACAL_CALIB_PSI_LINEAR */
	int centre;         /**< enum catacal_calib_centre; default CATACAL_CALIB_CENTRE_POINTS */
	int refine;         /**< 1: finish with the joint LM (default); 0: the paper's steps
	                         only (for comparison; worse centre, no covariance) */
	double k_start;     /**< Nelder-Mead start for k, > 2; default 3 (paper 3.2) */
	double k_min;       /**< lower bound for k, > 2; default 2.001 */
	double k_max;       /**< upper bound for k, > k_start; default 1000 */
	double k_step;      /**< initial simplex step in k, > 0; default 0.5 */
	double dz_step_mm;  /**< initial simplex step in dz, mm; <= 0: a tenth of the pattern's
	                         size (height + radius); default 0 */
	double nm_ftol_rel; /**< NLopt relative cost tolerance, >= 0; default 1e-13 */
	double nm_xtol_rel; /**< NLopt relative (dz, k) tolerance, >= 0; default 1e-10 */
	int nm_maxeval;     /**< NLopt evaluation limit, 10 .. 10^7; default 4000 */
};

/** Fill @p o with the defaults listed in the struct. */
CATACAL_API void catacal_calib_options_default(struct catacal_calib_options *o);

/** @return CATACAL_OK or CATACAL_E_INVAL (with the field named in @p diag). */
CATACAL_API int catacal_calib_options_check(const struct catacal_calib_options *o,
                                            struct catacal_diag *diag);

/** What the chain did, stage by stage. */
struct catacal_calib_report {
	int stage;                     /**< enum catacal_calib_stage: the one that failed, or
	                                    CATACAL_CALIB_STAGE_DONE */
	int points, lines, circles;    /**< correspondences, distinct lines and heights */
	double centre[2];              /**< (u0, v0) after the centre stage, px */
	struct catacal_psi_report psi; /**< the psi, dx, dy stage */
	int nm_result;                 /**< NLopt's result code (nlopt_result as an int;
	                                    positive: success, negative: failure) */
	int nm_evaluations;            /**< cost evaluations NLopt made */
	double nm_cost;                /**< (dz, k) cost at the end of Nelder-Mead, px^2 */
	double nm_start[2];            /**< (dz, k) start */
	double nm_step[2];             /**< (dz, k) initial simplex step */
	double nm_lower[2];            /**< (dz, k) lower bounds */
	double nm_upper[2];            /**< (dz, k) upper bounds */
	struct catacal_model paper;    /**< the model after stage 4: the paper's steps alone */
	double paper_rms_px;           /**< its RMS reprojection error, px */
	int refined;                   /**< 1 if stage 5 ran (lm is valid) */
	struct catacal_solve_report lm; /**< the joint refinement, with the covariance */
	double time_s[CATACAL_CALIB_STAGE_DONE]; /**< wall-clock seconds per stage, indexed by
	                                    enum catacal_calib_stage; [0] is the total */
};

/**
 * Calibrate from correspondences.
 * @param[in,out] m  in: aspect (always used) and, with CATACAL_CALIB_CENTRE_GIVEN, u0 and
 *                   v0; out: the calibration (untouched on failure).
 * @param[out] r     report (filled as far as the chain got, also on failure), or NULL.
 * @param[out] diag  on failure: the stage, what went wrong and what to try.
 * @return CATACAL_OK, CATACAL_E_INVAL, a catacal_solve_* code
 *         (CATACAL_E_SOLVE_FEW_POINTS, _FEW_LINES, _FEW_CIRCLES, _DEGENERATE, _SINGULAR,
 *         _INVISIBLE), CATACAL_E_SOLVE_NLOPT or CATACAL_E_NOMEM.
 */
CATACAL_API int catacal_calib_solve(const struct catacal_point *pts, int n,
                                    const struct catacal_calib_options *o,
                                    struct catacal_model *m, struct catacal_calib_report *r,
                                    struct catacal_diag *diag);

/**
 * Stage 4 alone: minimise catacal_solve_dzk_cost() over (dz, k) by NLopt's Nelder-Mead
 * with finite bounds (k in [k_min, k_max]; dz within 4 pattern sizes of the pattern's
 * heights), the explicit initial step and the tolerances of @p o, starting from
 * k = k_start and dz = the highest point's Z_w (every point on or below the horizon:
 * visible for any k). Sets m->dz, m->k and the closed-form m->alpha.
 * @param[in,out] m  u0, v0, psi, dx, dy, aspect in; dz, k, alpha out.
 * @param[out] r     nm_* fields are filled, or NULL.
 * @return CATACAL_OK, CATACAL_E_INVAL, CATACAL_E_SOLVE_FEW_CIRCLES, CATACAL_E_SOLVE_NLOPT
 *         (NLopt failed: r->nm_result says how) or CATACAL_E_SOLVE_INVISIBLE (no (dz, k)
 *         in the bounds keeps every point visible with a positive alpha).
 */
CATACAL_API int catacal_calib_nelder_mead(const struct catacal_point *pts, int n,
                                          const struct catacal_calib_options *o,
                                          struct catacal_model *m,
                                          struct catacal_calib_report *r,
                                          struct catacal_diag *diag);

/** NLopt's name for a result code ("NLOPT_XTOL_REACHED", ...), or "unknown". */
CATACAL_API const char *catacal_calib_nlopt_string(int result);

#ifdef __cplusplus
}
#endif

#endif /* CATACAL_CALIB_H */
