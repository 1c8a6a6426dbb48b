/**
 * @file catacal/chain.h
 * @brief One image (or its correspondences) in, a checked calibration out (host): the
 *        chain that catacal-calib and the onboard daemon run.
 *
 * catacal_calibrate_image() runs, in order, timing each stage (enum catacal_chain_stage):
 *
 *     detect    the pattern's correspondences (catacal_detect_image(), detect.h); with
 *               aspect_rim the pixel aspect measured on the mirror rim, and the pattern
 *               detected again with it
 *     solve     the solver chain of catacal/calib.h started from the detector's centre,
 *               then the residuals (through the pattern's glass wall, if it has one)
 *     validate  cross-validation and the jackknife (catacal/validate.h); they only report
 *     accept    physically plausible, and the goodness-of-fit test against the
 *               measurement noise predicted from the detector's own fits
 *
 * and hands back a struct catacal_chain with the model, its covariance (cr.lm), the
 * residuals, the validation, the verdict and every stage's diagnostics. A program that
 * links libcatacal calibrates an image in a few lines:
 *
 *     struct catacal_chain *c = NULL;
 *     int rc = catacal_calibrate_image(&img, &pat, NULL, &c, &diag);
 *     if (rc == CATACAL_OK) use(&c->model);
 *     else fprintf(stderr, "%s: %s\n", catacal_chain_stage_name(c ? c->stage : 0), diag.msg);
 *     catacal_chain_free(c);
 *
 * The stages are also public, for callers that put something between them (given
 * points, added noise, their own thresholds): catacal_chain_new(), catacal_chain_detect()
 * or catacal_chain_set_points(), catacal_chain_solve(), catacal_chain_validate(),
 * catacal_chain_accept(), catacal_chain_params().
 *
 * ABI: struct catacal_chain_options carries its size (set by
 * catacal_chain_options_default()); struct catacal_chain is allocated by the library only
 * (catacal_chain_new(), catacal_calibrate_image()) and new fields are only ever appended,
 * so neither breaks a program built against an older header. Never embed or copy a
 * struct catacal_chain.
 *
 * Thread safety: reentrant: every call works on the caller's objects only; distinct
 * chains may run in distinct threads at once.
 */
#ifndef CATACAL_CHAIN_H
#define CATACAL_CHAIN_H

#include <stddef.h>

#include "calib.h"
#include "common.h"
#include "detect.h"
#include "image.h"
#include "params.h"
#include "pattern.h"
#include "quasi.h"
#include "validate.h"

#ifdef __cplusplus
extern "C" {
#endif

/** How to calibrate (catacal-calib's options; the daemon's configuration keys). */
struct catacal_chain_options {
	size_t size;	    /**< sizeof (struct catacal_chain_options) as the caller was built
			         (set by catacal_chain_options_default(); do not change) */
	double aspect;	    /**< pixel aspect ratio alpha_v / alpha_u, 0.5 .. 2; default 1 */
	int aspect_rim;	    /**< 1: measure the aspect on the image of the mirror rim instead
			         (needs a detection); default 0 */
	int has_centre;	    /**< 1: use centre[] instead of the detector's centre */
	double centre[2];   /**< (u0, v0), px */
	int psi_method;	    /**< enum catacal_calib_psi; default CATACAL_CALIB_PSI_LINEAR */
	int refine;	    /**< 0: the paper's steps only, no joint refinement; default 1 */
	double huber;	    /**< Huber threshold, px; default 0: off */
	int xval_points;    /**< cross-validation fits this many points; default 15 */
	int xval_reps;	    /**< ... this many times; 0: off; default 100 */
	int jackknife;	    /**< 0: no jackknife; default 1 */
	unsigned long seed; /**< seeds the cross-validation and the added noise; default 1 */
	int fit_aspect;	    /**< 1: the joint fit estimates the pixel aspect; default 0 */
	int fit_tilt;	    /**< 1: the joint fit estimates the pattern's tilts; default 0 */
	double sigma;	    /**< measurement noise of given (not detected) points, px per
			         coordinate, for the fit test; 0: unknown (then noise, if set;
			         else the fit is not tested); default 0 */
	double noise;       /**< Gaussian noise of this many px per coordinate added to the
			         points (detected or given) before solving, seeded by seed (for
			         testing); the fit test accounts for it. 0 .. 100; default 0 */
	int fit_auto;       /**< 1: add the aspect and/or the tilts only when the F-test of the
			         nested fits calls for them (CATACAL_CHAIN_SELECT_LEVEL; a group
			         fit_aspect or fit_tilt asks for is always in); 0: exactly the
			         groups asked for. Default 1 (since 0.3.1: a camera with non-square
			         pixels or a strip wrapped at a slight tilt is calibrated, not
			         refused) */
	int has_lens;       /**< 1: the camera lens lens[] is given, a fixed input */
	double lens[4];     /**< k1, k2, p1, p2, OpenCV radtan (catacal/model.h) */
	/* appended after 0.2.0 */
	double mirror_c_mm; /**< > 0: also fit the quasi-central extension (the mirror's tilt
	                         about its focus, catacal/quasi.h), the foci this far apart,
	                         mm (0 .. 1e5); the F-test selects it; default 0: off */
	int pinhole_offset; /**< with mirror_c_mm: the lateral pinhole offset too; default 0 */
	int lens_probe;     /**< 1: probe an accepted calibration without a given lens for a
	                         camera lens the model absorbs (catacal_validate_lens_probe()):
	                         a warning (c->lens_note), not a refusal; default 1 */
	/* appended after 0.3.0 */
	int seam;           /**< 1: the F-test may add the strip's seam to the model (the lines'
	                         pitch differs from 2 pi / N where the strip's ends meet with a
	                         gap or an overlap; c->seam_*); 0: the pattern file's even
	                         spacing; default 1 */
};

/** Fill @p o with the defaults above (and o->size). */
CATACAL_API void catacal_chain_options_default(struct catacal_chain_options *o);

/** The stages of the chain, in order: where it stopped (struct catacal_chain.stage). */
enum catacal_chain_stage {
	CATACAL_CHAIN_DETECT = 0,   /**< the detection */
	CATACAL_CHAIN_ASPECT = 1,   /**< the pixel aspect on the mirror rim (aspect_rim) */
	CATACAL_CHAIN_REDETECT = 2, /**< the detection again, with that aspect */
	CATACAL_CHAIN_POINTS = 3,   /**< given correspondences (catacal_chain_set_points()) */
	CATACAL_CHAIN_SOLVE = 4,    /**< the solver chain and the residuals */
	CATACAL_CHAIN_VALIDATE = 5, /**< cross-validation, jackknife (never fails) */
	CATACAL_CHAIN_ACCEPT = 6,   /**< plausibility and the goodness-of-fit test */
	CATACAL_CHAIN_DONE = 7,     /**< every stage passed: the calibration is accepted */
	CATACAL_CHAIN_NSTAGES = 8
};

/** Short name of a stage ("detect", "aspect", "redetect", "points", "solve", "validate",
 *  "accept", "done"; "?" for another value). */
CATACAL_API const char *catacal_chain_stage_name(int stage);

/** What catacal_chain_accept() decided. */
enum catacal_chain_verdict {
	CATACAL_CHAIN_ACCEPTED = 0,    /**< plausible, and the fit passes (or was not tested) */
	CATACAL_CHAIN_IMPLAUSIBLE = 1, /**< a parameter outside its physical range */
	CATACAL_CHAIN_POOR_FIT = 2     /**< the residuals are far above the measurement noise */
};

/**
 * What the chain found. Allocated by the library only (catacal_chain_new(),
 * catacal_calibrate_image()); freed with catacal_chain_free(). Fields are appended in
 * later versions, never moved.
 */
struct catacal_chain {
	/* where the chain stopped */
	int stage;			     /**< enum catacal_chain_stage reached: the one that
					          failed, or CATACAL_CHAIN_DONE */
	int rc;				     /**< CATACAL_OK or that stage's code */
	char msg[CATACAL_DIAG_MAX];	     /**< what failed (as the diag), or "" */
	double seconds[CATACAL_CHAIN_NSTAGES]; /**< wall time of each stage, s */
	/* the detection */
	struct catacal_detect_result *det; /**< the detection (about 14 kB), also on failure;
	                                        its per-stage times, counts and failed stage */
	int detected;			   /**< 1 if the points come from the detector */
	int detect_step;		   /**< the detection step reached (DETECT, ASPECT,
					        REDETECT) */
	double aspect;			   /**< the pixel aspect detected with: given or measured */
	struct catacal_point *pts;	   /**< the correspondences (owned) */
	int n;				   /**< their number */
	struct catacal_wall wall;	   /**< the pattern's glass wall (zeroed: none) */
	/* the serial correlation of the detector's fit residuals, per fitted line and circle
	   (index into det->lines, det->circles), measured while detecting */
	double line_rho[CATACAL_DETECT_MAX_LINES];
	double circle_rho[CATACAL_DETECT_MAX_CIRCLES];
	/* the calibration */
	struct catacal_calib_options co; /**< the solver options used */
	struct catacal_model start;	 /**< the model the solver started from */
	struct catacal_model model;	 /**< the calibration */
	struct catacal_calib_report cr;	 /**< the solver's report; cr.lm the covariance */
	struct catacal_residuals res;	 /**< reprojection errors */
	double *errors;			 /**< per point, px (owned) */
	/* fit_auto: the F-tests of the groups tried (0: aspect, 1: tilts) */
	int sel_tried[2]; /**< 1: that group was tested */
	double sel_f[2];  /**< F = ((SSE_0 - SSE_1) / q) / (SSE_1 / (2 n - p_1)) nu / (2 n - p_1):
	                       nu = sources - p_1 independent errors (2 per line and 5 per circle
	                       of the detection, catacal_validate_detect_noise(); 2 n - p_1 for
	                       given points or added noise) */
	int sel_df[2][2]; /**< its degrees of freedom (q, nu) */
	double sel_p[2];  /**< P(F(q, nu) >= F) */
	/* the validation */
	int has_xval;			      /**< xv is valid */
	struct catacal_crossval xv;	      /**< cross-validation */
	char xval_note[CATACAL_DIAG_MAX + 40]; /**< why cross-validation was skipped, or "" */
	int has_jk;			      /**< jk is valid */
	struct catacal_jackknife jk;	      /**< the jackknife */
	char jk_note[CATACAL_DIAG_MAX + 40];   /**< why the jackknife was skipped, or "" */
	/* the acceptance */
	int verdict;			   /**< enum catacal_chain_verdict */
	int accept_rc;			   /**< catacal_chain_accept()'s code */
	struct catacal_fit_test fit;	   /**< the goodness-of-fit test (fit.tested 0: not run) */
	char fit_note[CATACAL_DIAG_MAX];   /**< why the fit was not tested, or "" */
	char verdict_msg[CATACAL_DIAG_MAX + 400]; /**< why it was refused, for people; or "" */
	int lens_suspected; /**< 1: a strong camera lens explains what the plain model cannot */
	double lens_k1;	    /**< the probe's k1 (a hint only: one image cannot measure it) */
	double lens_ratio;  /**< the fit test's ratio with that lens */
	/* appended after 0.2.0: the quasi-central extension (options mirror_c_mm) */
	int quasi_tried;    /**< 1: the extension was fitted (stage solve) */
	int quasi_rc;       /**< catacal_quasi_fit_sources()'s code (its failure is no failure
	                         of the chain: the single-viewpoint model stays) */
	struct catacal_quasi quasi; /**< the fit the F-test kept (the extension zero if it
	                                 dropped it) */
	struct catacal_quasi_fit_report qrep; /**< the extended fit and its F-test */
	int quasi_kept;     /**< 1: the F-test selected the extension and the acceptance tested
	                         the extended model: the calibration is c->quasi
	                         (catacal_chain_params_quasi()); c->model, c->res stay the
	                         single-viewpoint fit's */
	struct catacal_fit_test fit_svp; /**< with quasi_kept: the single-viewpoint model's
	                                      fit test (c->fit is the extended model's) */
	char model_note[CATACAL_DIAG_MAX + 200]; /**< which model and why, for people */
	/* the lens probe of an accepted calibration (options lens_probe) */
	int lens_probed;    /**< 1: probed (lens holds the result) */
	struct catacal_lens_probe lens; /**< the probe */
	char lens_note[CATACAL_DIAG_MAX + 200]; /**< a warning for people when the probe finds
	                                             a lens, or "" */
	/* appended after 0.3.0: the covariance at the detector's correlated noise. A detected
	   point is where a fitted line meets a fitted ellipse, so the points of one line or
	   circle share that fit's error: the independent-noise covariance cr.lm.cov is too
	   optimistic (measured on renders: 1.1 .. 2.5 times in sd) */
	double line_moment[CATACAL_DETECT_MAX_LINES][3]; /**< per fitted line (index into
	                        det->lines): its inliers, their mean position along the line
	                        from its point (px) and the sum of their squared deviations
	                        from that mean (px^2), measured while detecting */
	double circle_gram[CATACAL_DETECT_MAX_CIRCLES][25]; /**< per fitted ellipse: the sum over
	                        its inliers of h h^T, h = (1, cos a, sin a, cos 2a, sin 2a) of
	                        their angle a about its centre (5 x 5, row-major) */
	int has_cov_det;    /**< 1: cov_det is valid (detected points, the joint fit ran) */
	double cov_det[CATACAL_NPARAMS_EXT * CATACAL_NPARAMS_EXT]; /**< the calibration's
	                        covariance (enum catacal_param order; rows and columns of
	                        parameters held are 0) when each fitted line's offset and
	                        angle and each ellipse's five radial modes (their least-squares
	                        errors at the fits' own residuals, widened for the residuals'
	                        serial correlation) move every point of that line or ellipse
	                        together: (J^T J)^-1 J^T S J (J^T J)^-1, S the points' covariance */
	double sd_det[CATACAL_NPARAMS_EXT]; /**< square roots of cov_det's diagonal */
	/* the strip's seam (options seam): a strip 2 pi R - g long wrapped around the glass
	   spaces its N lines by (2 pi R - g) / N, so the lines' azimuths are those of the file
	   plus (m - (N - 1) / 2) dp, m = 0 .. N - 1 counted from the first line after the seam,
	   dp = -g / (N R) */
	int vertical_lines; /**< N of the pattern the points are of (0: unknown, no seam fit) */
	int seam_tried;     /**< 1: the seam was fitted and tested */
	int seam_kept;      /**< 1: the F-test kept it: c->pts carry the seam's azimuths, and
	                         the model, its covariance and the residuals are the fit's with
	                         it */
	int seam_line;      /**< the label of the first line after the seam */
	double seam_mm;     /**< the gap g (> 0; < 0: the ends overlap), mm at the lines' radius */
	double seam_sd_mm;  /**< its sd (at the fit's own residual) */
	double seam_f;      /**< the F statistic of the nested fits (1, nu degrees of freedom,
	                         nu counting the detector's independent errors as sel_f) */
	double seam_p;      /**< its p-value times N (the seam's place was chosen among N) */
	/* appended after 0.3.0: each detected point's own noise (catacal_detect_refine()) */
	double *point_cov; /**< 3 per point: var_u, cov_uv, var_v, px^2 (owned); NULL for given
	                        points or when the refinement gave none (the fit test then uses
	                        the global fits' noise, catacal_validate_detect_noise()) */
	int *point_how;    /**< per point: CATACAL_DETECT_REFINED_LINE | _CIRCLE (owned) */
};

/**
 * Calibrate from one image: detect, solve, validate, accept (see the file comment).
 * @param img   the image, GREY8 (catacal_image_read() with CATACAL_WANT_GREY8)
 * @param pat   the printed pattern (catacal_pattern_default() for the paper's)
 * @param o     options, or NULL for the defaults
 * @param[out] out  the chain, allocated, also on failure (then out->stage, out->rc and
 *                  out->det say what failed); NULL only when even that allocation fails.
 *                  Free with catacal_chain_free().
 * @param[out] diag what failed and where, or NULL
 * @return CATACAL_OK (accepted); the detector's or the solver's code; CATACAL_E_NOMEM;
 *         CATACAL_E_INVAL / CATACAL_E_VERSION for bad options; or, with the
 *         calibration done but refused, CATACAL_E_MODEL_IMPLAUSIBLE (or another model
 *         code) or CATACAL_E_SOLVE_POOR_FIT (out->stage CATACAL_CHAIN_ACCEPT).
 */
CATACAL_API int catacal_calibrate_image(const struct catacal_image *img,
					const struct catacal_pattern *pat,
					const struct catacal_chain_options *o,
					struct catacal_chain **out, struct catacal_diag *diag);

/**
 * Calibrate from given correspondences: as catacal_calibrate_image() without the
 * detection. The fit is tested only with o->sigma (or o->noise) set.
 * @param pts, n  the correspondences (copied)
 * @param width, height  the image they come from, px (for the plausibility test)
 * @param pat   their pattern (its glass wall, its limits), or NULL: no wall, and the
 *              pattern's limits are not checked
 * @return as catacal_calibrate_image().
 */
CATACAL_API int catacal_calibrate_points(const struct catacal_point *pts, int n, int width,
					 int height, const struct catacal_pattern *pat,
					 const struct catacal_chain_options *o,
					 struct catacal_chain **out, struct catacal_diag *diag);

/** An empty chain (the detection result allocated), or NULL when out of memory. */
CATACAL_API struct catacal_chain *catacal_chain_new(void);

/** Free @p c and everything it owns (NULL is fine). */
CATACAL_API void catacal_chain_free(struct catacal_chain *c);

/**
 * Stage detect: the correspondences of @p img (GREY8) for pattern @p pat into c->pts,
 * c->n, detected with the pixel aspect of @p o; with o->aspect_rim the aspect is
 * measured on the mirror rim around that detection (c->aspect) and, if it is not 1, the
 * pattern detected again with it; then o->noise added. c->det says what was found, also
 * on failure; c->wall is the pattern's.
 * @return CATACAL_OK or the detector's code, with c->detect_step the step that failed and
 *         @p diag (or NULL) saying what failed.
 */
CATACAL_API int catacal_chain_detect(struct catacal_chain *c, const struct catacal_image *img,
				     const struct catacal_pattern *pat,
				     const struct catacal_chain_options *o,
				     struct catacal_diag *diag);

/**
 * Given correspondences instead of a detection: @p pts (copied, @p n of them) into c,
 * then o->noise added; c->wall from @p pat (NULL: no wall).
 * @return CATACAL_OK, CATACAL_E_INVAL (n < 0, pts NULL with n > 0, bad options) or
 *         CATACAL_E_NOMEM.
 */
CATACAL_API int catacal_chain_set_points(struct catacal_chain *c,
					 const struct catacal_point *pts, int n,
					 const struct catacal_pattern *pat,
					 const struct catacal_chain_options *o,
					 struct catacal_diag *diag);

/**
 * Stage solve: the solver chain on c->pts with the pixel aspect of the detection (else
 * o->aspect): started from the given centre, else from the detector's (when the points
 * were detected), else from the lines through the points; then the residuals. With
 * o->fit_auto the optional groups (the aspect, the two tilts) are added one at a time by
 * the F-test of the nested fits (CATACAL_CHAIN_SELECT_LEVEL; c->sel_*).
 * @return CATACAL_OK or the chain's code, with @p diag naming the stage.
 */
CATACAL_API int catacal_chain_solve(struct catacal_chain *c,
				    const struct catacal_chain_options *o,
				    struct catacal_diag *diag);

/**
 * The model selection's level: a parameter group joins the model when the F-test of the
 * nested least-squares fits rejects "the group is not needed" at this level (chosen before
 * any measurement; the groups are tried in turn, the most significant first).
 */
#define CATACAL_CHAIN_SELECT_LEVEL 0.01

/** P(X >= f) for X ~ F(d1, d2), d1, d2 >= 1 (regularised incomplete beta); 1 for f <= 0. */
CATACAL_API double catacal_chain_f_sf(double f, int d1, int d2);

/**
 * Stage validate: cross-validation and the jackknife as @p o asks. They only report: a
 * skipped one leaves its note (xval_note, jk_note) and is no failure.
 */
CATACAL_API void catacal_chain_validate(struct catacal_chain *c,
					const struct catacal_chain_options *o);

/**
 * Stage accept, the one rule of the tools and the daemon: the calibration is physically
 * plausible for a @p width x @p height image of @p pat (NULL: the pattern's limits are
 * skipped; catacal_validate_plausible()), and the model explains the data: the
 * goodness-of-fit test (catacal_validate_fit_test()) against the measurement noise,
 * predicted from the detector's own line and ellipse fits for detected points (plus
 * o->noise), or o->sigma (else o->noise) for given points (not tested when 0).
 * A refused calibration without a given lens is probed for a strong camera lens: the
 * chain again with radial lenses k1 = -0.6 .. 0.4 (step 0.05) given; if one of them is
 * plausible and passes the same fit test, the lens is the likely cause and the refusal
 * says so (c->lens_suspected; CATACAL_E_SOLVE_POOR_FIT, the poor-fit verdict).
 * With o->mirror_c_mm and the extension selected by its F-test (c->qrep.keep), the test
 * is the extended model's (catacal_validate_fit_test_quasi(), plausibility of its
 * single-viewpoint part): a tilted mirror the extended model explains is accepted with
 * c->quasi_kept, c->model_note saying which model and why, c->fit_svp the refused
 * single-viewpoint test. An accepted calibration without a given lens is then probed for
 * a camera lens the model absorbs (o->lens_probe; c->lens_note warns, the verdict stays).
 * Fills c->verdict, c->accept_rc, c->fit, c->fit_note and c->verdict_msg.
 * @return CATACAL_OK, CATACAL_E_MODEL_IMPLAUSIBLE (or another model code) or
 *         CATACAL_E_SOLVE_POOR_FIT.
 */
CATACAL_API int catacal_chain_accept(struct catacal_chain *c,
				     const struct catacal_chain_options *o, int width,
				     int height, const struct catacal_pattern *pat);

/**
 * The *.params record of the calibration with its quasi-central part: @p p as
 * catacal_chain_params() but, with c->quasi_kept, the model c->quasi.m, and @p x the
 * extension (its sd, the F-test, both residuals); x->has_quasi 0 otherwise. Write them
 * with catacal_params_write_quasi(), export with catacal_export_opencv_quasi().
 */
CATACAL_API void catacal_chain_params_quasi(const struct catacal_chain *c, int width,
                                            int height, struct catacal_params *p,
                                            struct catacal_params_quasi *x);

/** The *.params record of the calibration, for a @p width x @p height image. */
CATACAL_API void catacal_chain_params(const struct catacal_chain *c, int width, int height,
				      struct catacal_params *p);

#ifdef __cplusplus
}
#endif

#endif /* CATACAL_CHAIN_H */
