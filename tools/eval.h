/*
 * Shared by catacal-detect and the detection benchmark (not part of the library): compare
 * detected correspondences with a render's ground truth.
 */
#ifndef CATACAL_TOOL_EVAL_H
#define CATACAL_TOOL_EVAL_H

#include "catacal.h"

/** How a set of detected points compares with the truth. */
struct eval_stats {
	int shift;        /* line index shift s: detected j is true line (j + s) mod N_v */
	int npoints;      /* detected points */
	int nvisible;     /* visible truth points */
	int matched;      /* detected points whose truth point (after the shift) is within
	                     max_err px */
	int wrong;        /* detected points that are not (wrong labels, or off by > max_err) */
	int invisible;    /* detected points whose truth point is not "visible" */
	double rms;       /* RMS error over the matched points, px */
	double max;       /* largest error over the matched points, px */
	double mean_dx;   /* mean error along u, px (bias) */
	double mean_dy;   /* mean error along v, px */
	double circle_rms[CATACAL_PATTERN_MAX_HLINES]; /* RMS per circle index, px */
	int circle_n[CATACAL_PATTERN_MAX_HLINES];
};

/**
 * Compare: find the line shift that makes the most points agree (a constant shift is the
 * labelling freedom of a symmetric grid), then count and measure. A point agrees if its
 * truth point is within @p max_err px.
 */
void eval_points(const struct catacal_truth *t, const struct catacal_point *pts, int n,
                 double max_err, struct eval_stats *s);

#endif /* CATACAL_TOOL_EVAL_H */
