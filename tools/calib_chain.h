/*
 * The calibration chain as catacal-calib runs it, with its defaults, for catacal-calib and
 * the onboard daemon (firmware/): detection, the solver chain of catacal/calib.h started
 * from the detector's centre, the residuals, cross-validation and the jackknife, and the
 * *.params record of the result. Nothing here exits or prints.
 */
#ifndef CATACAL_CALIB_CHAIN_H
#define CATACAL_CALIB_CHAIN_H

#include "catacal.h"
#include "catacal/calib.h"
#include "catacal/validate.h"

/** How to calibrate: catacal-calib's options. */
struct calib_chain_options {
	double aspect;	    /* pixel aspect ratio alpha_v / alpha_u (--aspect), 0.5 .. 2;
			       default 1 */
	int aspect_rim;	    /* 1: measure it on the image of the mirror rim instead (--aspect
			       rim; needs a detection); default 0 */
	int has_centre;	    /* 1: use centre[] (--centre) instead of the detector's */
	double centre[2];   /* (u0, v0), px */
	int psi_method;	    /* enum catacal_calib_psi (--psi); default linear */
	int refine;	    /* 0 with --paper-only; default 1 */
	double huber;	    /* Huber threshold, px (--huber); default 0: off */
	int xval_points;    /* cross-validation fits this many points (--crossval N,M); 15 */
	int xval_reps;	    /* ... this many times; 0: off; default 100 */
	int jackknife;	    /* 0 with --no-jackknife; default 1 */
	unsigned long seed; /* seeds the cross-validation (--seed); default 1 */
	int fit_aspect;	    /* 1: the joint fit estimates the pixel aspect (--fit-aspect) */
	int fit_tilt;	    /* 1: the joint fit estimates the pattern's tilts (--fit-tilt) */
	double sigma;	    /* measurement noise of given (not detected) points, px per
			       coordinate (--sigma); 0: unknown, the fit is not tested */
	double added_noise; /* noise added to the points after detection (--noise), px */
	int fit_auto;       /* 1: choose aspect / tilts by the F-test (--fit auto) */
	int has_lens;       /* 1: the camera lens lens[] is given (--lens), a fixed input */
	double lens[4];     /* k1, k2, p1, p2, OpenCV radtan (catacal/model.h) */
};

/** Fill @p o with catacal-calib's defaults. */
void calib_chain_options_default(struct calib_chain_options *o);

/** The steps of calib_chain_detect(), to say which one failed. */
enum calib_chain_step {
	CALIB_CHAIN_DETECT = 0,	 /* the detection */
	CALIB_CHAIN_ASPECT = 1,	 /* the pixel aspect on the mirror rim */
	CALIB_CHAIN_REDETECT = 2 /* the detection again, with that aspect */
};

/** What the chain found. calib_chain_init() first, calib_chain_free() at the end. */
struct calib_chain {
	struct catacal_detect_result *det; /* the detection (about 14 kB, allocated) */
	int detected;			   /* 1 if the points come from the detector */
	int detect_step;		   /* enum calib_chain_step reached */
	double aspect;			   /* the pixel aspect detected with: given or measured */
	struct catacal_point *pts;	   /* the correspondences (allocated) */
	int n;
	struct catacal_calib_options co; /* the solver options used */
	struct catacal_model start;	 /* the model the chain started from */
	struct catacal_model model;	 /* the calibration */
	struct catacal_calib_report cr;	 /* the solver's report */
	struct catacal_residuals res;	 /* reprojection errors */
	double *errors;			 /* per point, px (allocated) */
	int has_xval;			 /* xv is valid */
	struct catacal_crossval xv;
	char xval_note[CATACAL_DIAG_MAX + 40]; /* why cross-validation was skipped, or "" */
	int has_jk;			       /* jk is valid */
	struct catacal_jackknife jk;
	char jk_note[CATACAL_DIAG_MAX + 40]; /* why the jackknife was skipped, or "" */
	struct catacal_wall wall; /* the pattern's glass wall (catacal_pattern_wall(); set by
	                             calib_chain_detect(), or by the caller); zeroed: none */
	/* the serial correlation of the detector's fit residuals, per fitted line and circle
	   (index into det->lines, det->circles), measured while detecting */
	double line_rho[CATACAL_DETECT_MAX_LINES];
	double circle_rho[CATACAL_DETECT_MAX_CIRCLES];
	/* calib_chain_accept() */
	int verdict;			   /* enum calib_chain_verdict */
	struct catacal_fit_test fit;	   /* the goodness-of-fit test (fit.tested 0: not run) */
	char fit_note[CATACAL_DIAG_MAX];   /* why the fit was not tested, or "" */
	char verdict_msg[CATACAL_DIAG_MAX + 400]; /* why it was refused, for people; or "" */
	/* --fit auto: the F-tests of the groups tried (0: aspect, 1: tilts), and the choice */
	int sel_tried[2];   /* 1: that group was tested */
	double sel_f[2];    /* F = ((SSE_0 - SSE_1) / q) / (SSE_1 / (2 n - p_1)) */
	int sel_df[2][2];   /* its degrees of freedom (q, 2 n - p_1) */
	double sel_p[2];    /* P(F(q, 2 n - p_1) >= F) */
	/* the lens probe of a refused calibration (calib_chain_accept()) */
	int lens_suspected;  /* 1: a strong camera lens explains what the plain model cannot */
	double lens_k1;      /* the probe's k1 (a hint only: k1 is not identifiable) */
	double lens_ratio;   /* the fit test's ratio with that lens */
};

/** What calib_chain_accept() decided. */
enum calib_chain_verdict {
	CALIB_CHAIN_ACCEPTED = 0,    /* plausible, and the fit passes (or was not tested) */
	CALIB_CHAIN_IMPLAUSIBLE = 1, /* a parameter outside its physical range */
	CALIB_CHAIN_POOR_FIT = 2     /* the residuals are far above the measurement noise */
};

/** Allocate the detection result. @return CATACAL_OK or CATACAL_E_NOMEM. */
int calib_chain_init(struct calib_chain *c);

/** Free everything the chain allocated (a zeroed or initialised chain is fine). */
void calib_chain_free(struct calib_chain *c);

/**
 * Stage 2, detection: the correspondences of @p img (GREY8) for pattern @p pat into
 * c->pts, c->n, detected with the pixel aspect of @p o; with o->aspect_rim the aspect is
 * measured on the mirror rim around that detection (c->aspect) and, if it is not 1, the
 * pattern detected again with it. c->det says what was found, also on failure.
 * @return CATACAL_OK or the detector's code, with c->detect_step the step that failed and
 *         @p diag saying what failed and what to look at.
 */
int calib_chain_detect(struct calib_chain *c, const struct catacal_image *img,
		       const struct catacal_pattern *pat, const struct calib_chain_options *o,
		       struct catacal_diag *diag);

/**
 * Stage 3, the solver chain on c->pts with the pixel aspect of the detection (else
 * o->aspect): started from the given centre, else from the detector's (when the points
 * were detected), else from the lines through the points; then the residuals. With
 * o->fit_auto the optional groups (the aspect, the two tilts) are added one at a time by
 * the F-test of the nested fits (CALIB_CHAIN_SELECT_LEVEL; c->sel_*), from the plain model.
 * @return CATACAL_OK or the chain's code, with @p diag naming the stage and what to try.
 */
int calib_chain_solve(struct calib_chain *c, const struct calib_chain_options *o,
		      struct catacal_diag *diag);

/**
 * The model selection's level: a parameter group joins the model when the F-test of the
 * nested least-squares fits rejects "the group is not needed" at this level (chosen before
 * any measurement; the groups are tried in turn, the most significant first).
 */
#define CALIB_CHAIN_SELECT_LEVEL 0.01

/** P(X >= f) for X ~ F(d1, d2), d1, d2 >= 1 (regularised incomplete beta); 1 for f <= 0. */
double calib_chain_f_sf(double f, int d1, int d2);

/**
 * Stage 4, validation: cross-validation and the jackknife as @p o asks. They only
 * report: a skipped one leaves its note (xval_note, jk_note) and is no failure.
 */
void calib_chain_validate(struct calib_chain *c, const struct calib_chain_options *o);

/**
 * Stage 4b, acceptance, the one rule of the tools and the daemon: the calibration is
 * physically plausible for a @p width x @p height image of @p pat (NULL: the pattern's
 * limits are skipped; catacal_validate_plausible()), and the model explains the data:
 * the goodness-of-fit test (catacal_validate_fit_test()) against the measurement noise,
 * predicted from the detector's own line and ellipse fits for detected points
 * (plus o->added_noise), or o->sigma for given points (not tested when 0).
 * A refused calibration without a given lens is probed for a strong camera lens: the
 * chain again with radial lenses k1 = -0.6 .. 0.4 (step 0.05) given; if one of them is
 * plausible and passes the same fit test, the lens is the likely cause and the refusal
 * says so (c->lens_suspected; CATACAL_E_SOLVE_POOR_FIT, the poor-fit verdict).
 * Fills c->verdict, c->fit, c->fit_note and c->verdict_msg.
 * @return CATACAL_OK, CATACAL_E_MODEL_IMPLAUSIBLE (or another model code) or
 *         CATACAL_E_SOLVE_POOR_FIT.
 */
int calib_chain_accept(struct calib_chain *c, const struct calib_chain_options *o, int width,
		       int height, const struct catacal_pattern *pat);

/** The *.params record of the calibration, for a @p width x @p height image. */
void calib_chain_params(const struct calib_chain *c, int width, int height,
			struct catacal_params *p);

#endif /* CATACAL_CALIB_CHAIN_H */
