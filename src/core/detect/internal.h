/*
 * Internal to the core's detector (src/core/detect/): the workspace, the context every
 * stage runs on, and the helpers the stage files share. Not exported.
 *
 * The files follow the paper's section 4 (DESIGN.md 4), one per stage or kernel:
 *   run.c          parameters, result, ctx_open (validation, once), the pipeline table
 *   workspace.c    the workspace layout
 *   profile.c      profiles across a curve and the dark ridge on them
 *   disc.c         1 CLASSIFY, 2 DISC
 *   lines.c        3 ANGULAR, 4 LINES, 5 CENTRE
 *   circles.c      6 RADIAL, 7 ELLIPSES
 *   match.c        8 INTERSECT, 9 MATCH
 *   band.c         the band-centre correction MATCH applies
 *   heading.c      the heading mark MATCH reads last
 *   refine.c       every crossing measured again on its own pixels, the end of MATCH
 *   rim.c          the pixel aspect ratio from the mirror rim
 *   acc.c          fuzzy accumulators, trend, modes, medians
 *   fit_line.c     robust line fit (Hinich and Talwar 1975)
 *   fit_ellipse.c  robust ellipse fit, line x ellipse
 */
#ifndef CATACAL_CORE_DETECT_INTERNAL_H
#define CATACAL_CORE_DETECT_INTERNAL_H

#include <stddef.h>
#include <stdint.h>

#include "catacal/detect.h"

#include "../angle.h"
#include "../cmath.h"

#define TWO_PI (2.0 * CC_PI)

/* Profile geometry, px: samples PROF_DS apart; around a ridge a blur margin of
 * PROF_MARGIN_SIGMAS blur sigmas (at least PROF_MARGIN_MIN), then flanks of PROF_BASE that
 * give the local paper level. */
#define PROF_DS 1.0
#define PROF_MARGIN_SIGMAS 2.2
#define PROF_MARGIN_MIN 1.0
#define PROF_BASE 1.0
#define PROF_MAX 512

/* Circle profiles start this many blur sigmas outside the disc's edge. */
#define DISC_CLEARANCE_SIGMAS 3.0

/* ---- the workspace (workspace.c) ----------------------------------------------------- */

struct ws {
	uint8_t *lut;        /* 256: gray level -> membership of "dark", 0 .. 255 */
	uint16_t *grid;      /* gw x gh chamfer distances (disc search) */
	int gw, gh, gf;      /* grid size and the pixels per grid cell side */
	double *ang_vote;    /* CATACAL_DETECT_MAX_ANGULAR_CELLS */
	float *ang_trend, *ang_resid;
	double *rad_vote, *rad_norm; /* CATACAL_DETECT_MAX_RADIAL_CELLS */
	float *rad_trend, *rad_resid;
	float *scratch;      /* median window and fit scratch: scap floats */
	float *sxy;          /* samples: 2 * scap floats */
	float *saux;         /* per sample: the step coordinate (radius or azimuth) */
	float *swid;         /* per sample: the ridge's width below half contrast, px */
	uint8_t *skeep;      /* scap flags */
	int scap;
};

/** Lay the workspace out over @p ws; CATACAL_E_DETECT_WORKSPACE if it is too small. */
int catacal__detect_ws_get(const struct catacal_image *img, void *ws, size_t bytes,
                           struct ws *w);

/* ---- the context of one detection (run.c) -------------------------------------------- */

struct detect_ctx {
	const struct catacal_image *img;
	const struct catacal_pattern *pat;
	const struct catacal_detect_params *p;
	struct ws w;
	struct catacal_detect_result *r;
	struct catacal_point *points; /* INTERSECT and MATCH only */
	int max_points;
};

/** Record a failure of @p stage in @p r; returns @p code. */
static inline int fail(struct catacal_detect_result *r, int stage, int code, const char *detail,
                       int found, int expected)
{
	r->status = code;
	r->failed_stage = stage;
	r->detail = detail;
	r->found = found;
	r->expected = expected;
	return code;
}

/** The debug callback with an accumulator (cells 0: just "stage done"). */
void catacal__detect_debug_acc(const struct detect_ctx *c, int stage, int cells, double origin,
                               double step, const double *value, const float *trend,
                               const float *resid);

/** The debug callback with the samples of one fit. */
void catacal__detect_debug_fit(const struct detect_ctx *c, int stage, int item, int n,
                               const float *xy, const uint8_t *keep);

/* The stages, each on an open context (validated once by run.c's ctx_open). */
int catacal__detect_classify(struct detect_ctx *c);
int catacal__detect_disc(struct detect_ctx *c);
int catacal__detect_angular(struct detect_ctx *c);
int catacal__detect_lines(struct detect_ctx *c);
int catacal__detect_centre(struct detect_ctx *c);
int catacal__detect_radial(struct detect_ctx *c);
int catacal__detect_ellipses(struct detect_ctx *c);
int catacal__detect_intersect(struct detect_ctx *c);
int catacal__detect_match(struct detect_ctx *c);
/* The end of MATCH (heading.c): the heading mark, if the pattern has one. */
int catacal__detect_heading(struct detect_ctx *c);

/**
 * The local refinement of @p n matched points (labels of @p r) on @p img (refine.c):
 * each point is set to its refined crossing (or the global one), with its covariance
 * (@p cov: 3 per point, or NULL) and what was refined (@p how: n flags, or NULL).
 * @p store (16-byte aligned, or NULL) keeps the first pass's fits for the second when it
 * holds 2 n of its fits; otherwise the second pass samples again (the same fits).
 * Returns the number of points refined in at least one coordinate, or a negative code.
 */
int catacal__detect_refine_points(const struct catacal_image *img,
                                  const struct catacal_pattern *pat,
                                  const struct catacal_detect_params *p,
                                  const struct catacal_detect_result *r,
                                  struct catacal_point *points, int n, double *cov, int *how,
                                  void *store, size_t store_bytes);

/* ---- small helpers (inline: the accumulators call some once per pixel) --------------- */

/*
 * atan2 into [0, 2 pi), |error| < 3e-7 rad, with one division: the angular accumulator
 * calls it once per pixel. atan z on [0, 1] is an odd polynomial of degree 13, fitted by
 * least squares at 4000 Chebyshev nodes (coefficients computed for catacal).
 */
static inline double fast_atan2(double y, double x)
{
	double ax = cc_fabs(x), ay = cc_fabs(y), z, z2, a;
	int swap = ay > ax;

	if (ax == 0.0 && ay == 0.0)
		return 0.0;
	z = swap ? ax / ay : ay / ax; /* [0, 1] */
	z2 = z * z;
	a = z * (0.99999663429407926 +
	         z2 * (-0.33318301433094605 +
	               z2 * (0.19813199511692223 +
	                     z2 * (-0.1324746748331932 +
	                           z2 * (0.079810165852111384 +
	                                 z2 * (-0.033725014574595744 + z2 * 0.0068423127161035269))))));
	if (swap)
		a = 0.5 * CC_PI - a;
	if (x < 0.0)
		a = CC_PI - a;
	if (y < 0.0)
		a = TWO_PI - a;
	return a >= TWO_PI ? 0.0 : a;
}

/* Natural logarithm of x > 0 (normal numbers), |error| < 1e-9. */
static inline double fast_ln(double x)
{
	union {
		double d;
		uint64_t u;
	} b;
	double s, s2;
	int e;

	b.d = x;
	e = (int)((b.u >> 52) & 0x7ff) - 1023;
	b.u = (b.u & 0x000fffffffffffffULL) | 0x3ff0000000000000ULL; /* mantissa in [1, 2) */
	if (b.d > 1.4142135623730951) {
		b.d *= 0.5;
		e++;
	}
	s = (b.d - 1.0) / (b.d + 1.0); /* |s| <= 0.172 */
	s2 = s * s;
	return (double)e * 0.6931471805599453 +
	       2.0 * s * (1.0 + s2 * (1.0 / 3.0 + s2 * (0.2 + s2 * (1.0 / 7.0 + s2 * (1.0 / 9.0)))));
}

/* the detector's short names for the core's angle wrappers (../angle.h) */
#define wrap_angle catacal__wrap_2pi /* into [0, 2 pi) */
#define angle_diff catacal__angle_diff /* a - b into [-pi, pi) */

static inline int odd_at_least_3(double x)
{
	int w = (int)(x + 0.5);

	if (w < 3)
		w = 3;
	return w | 1;
}

/* Bilinear gray level at (x, y); the caller guarantees 0 <= x < w - 1, 0 <= y < h - 1. */
static inline float bilinear(const struct catacal_image *img, double x, double y)
{
	int ix = (int)x, iy = (int)y;
	double fx = x - ix, fy = y - iy;
	const uint8_t *p = img->data + (size_t)iy * (size_t)img->stride + (size_t)ix;
	double top = p[0] + fx * (p[1] - p[0]);
	double bot = p[img->stride] + fx * (p[img->stride + 1] - p[img->stride]);

	return (float)(top + fy * (bot - top));
}

static inline int inside(const struct catacal_image *img, double x, double y)
{
	return x >= 0.0 && y >= 0.0 && x < (double)(img->width - 1) &&
	       y < (double)(img->height - 1);
}

/* Angular width of a printed vertical line seen from the cylinder axis, rad. */
static inline double line_angular_width(const struct catacal_pattern *pat)
{
	return pat->line_width_mm / (0.5 * pat->diameter_mm);
}

/* ---- profiles and ridges (profile.c) ------------------------------------------------- */

/* A dark ridge across a profile. */
struct ridge {
	double pos;      /* centre, in the profile's t units (px) */
	double contrast; /* paper level minus the darkest sample, gray levels */
	double width;    /* px below half contrast */
	double flank_in, flank_out; /* the paper levels read on the flanks (low t, high t) */
};

/** Sample n points p + (t0 + k ds) u; 0 if any falls outside the image. */
int catacal__detect_profile(const struct catacal_image *img, double px, double py, double ux,
                            double uy, double t0, double ds, int n, float *out);

/* The camera disc's blurred edge on one radial profile (profile.c). */
struct disc_edge {
	int near;     /* 0: the profile stays clear of the disc (the rest is unset) */
	double te;    /* the edge's half-way crossing, in the profile's t (px) */
	double disc;  /* the disc's level, gray levels */
	double paper; /* a first paper level outside it */
	double sigma; /* the edge's blur, px */
	double t0;    /* the profile's start */
};

/**
 * A radial profile from (cx, cy) along the unit (ux, uy), n samples PROF_DS apart from t0;
 * where it comes within DISC_CLEARANCE_SIGMAS blur sigmas of the camera disc, the disc's
 * edge measured on it into *e (e->near 1). 0 if the profile leaves the image or the disc's
 * edge is not seen where its fitted circle says.
 */
int catacal__detect_profile_radial(const struct catacal_image *img,
                                   const struct catacal_detect_result *r, double cx, double cy,
                                   double ux, double uy, double t0, int n, float *out,
                                   struct disc_edge *e);

/**
 * catacal__detect_ridge_find() on a profile of catacal__detect_profile_radial(): with the
 * disc near, its modelled edge is taken out (into tmp[0..n-1]) and the ridge's
 * half-contrast extent must start DISC_RIDGE_CLEAR blur sigmas outside the edge
 * (profile.c).
 */
int catacal__detect_ridge_find_disc(const float *g, int n, double t0, double ds, int klo,
                                    int khi, double min_contrast, double margin,
                                    const struct disc_edge *e, float *tmp, struct ridge *out);

/*
 * How far outside the disc's edge a ridge must start, in blur sigmas (the fits' samples
 * and the junction probes alike: a junction is reported only where its circle was
 * sampled). At 3 the Gaussian step's own tail is 0.1 % of the step, and what the model
 * gets wrong about the edge (its sigma, a blur that is not Gaussian, the chroma of a
 * colour JPEG) no longer moves the centroid by more than the noise: on the bundled renders
 * samples at 1.5 sigmas were off by 0.2 px, at 3 within the noise.
 */
#define DISC_RIDGE_CLEAR 3.0

/** The dark ridge whose darkest sample lies in [klo, khi] of g[0..n-1] (profile.c). */
int catacal__detect_ridge_find(const float *g, int n, double t0, double ds, int klo, int khi,
                               double min_contrast, double margin, struct ridge *out);

/** Blur margin kept on each side of a ridge, px. */
double catacal__detect_ridge_margin(const struct catacal_detect_result *r);

/** Smallest ridge contrast a sample needs, gray levels: min_contrast of the levels, at
 *  least 4 noise sigmas. */
double catacal__detect_min_contrast(const struct catacal_detect_params *p,
                                    const struct catacal_detect_result *r);

/* ---- accumulator helpers (acc.c) ----------------------------------------------------- */

/** Median of a[0..n-1], n >= 1 (reorders a). */
float catacal__detect_median(float *a, int n);

/** Noise level of a residual: 1.4826 MAD over all cells (scratch: cells floats). */
double catacal__detect_resid_sigma(const float *res, int cells, float *scratch);

/** Keep the modes that reach `frac` of the typical (median) height of the strongest
 *  `top`; returns how many are kept. */
int catacal__detect_modes_filter(struct catacal_detect_mode *m, int n, int top, double frac);

/* ---- ellipses (fit_ellipse.c) -------------------------------------------------------- */

/** Axes and orientation of an ellipse from its M. */
void catacal__detect_ellipse_axes(struct catacal_detect_ellipse *e);

/** Distance from (cx, cy) along (ux, uy) to the ellipse; < 0 if none. */
double catacal__detect_ray_to_ellipse(const struct catacal_detect_ellipse *e, double cx,
                                      double cy, double ux, double uy);

/* ---- matching (match.c) -------------------------------------------------------------- */

/**
 * The lines in idx[0 .. *n - 1] (positions in r->lines, by azimuth) on the lattice of the
 * pattern's nv azimuths: while a gap between neighbours is not a whole number of spacings
 * (to 0.3), drop the end whose removal leaves whole gaps (the weaker mode if both do); one
 * gap alone off the lattice that no drop mends is kept (the strip's seam). Records a MATCH
 * failure when no drop helps or fewer than min_lines would be left.
 */
int catacal__detect_lattice(struct catacal_detect_result *r, int nv, int min_lines, int *idx,
                            int *n);

/* ---- the band-centre correction (band.c) --------------------------------------------- */

/** Bias of each circle's measured radius (rho[i] at height z[i]), px; -1 (biases 0) if the
 *  radial model does not describe the circles. */
int catacal__detect_band_bias(const struct catacal_pattern *pat, const double *z,
                              const double *rho, int n, double *bias);

#endif /* CATACAL_CORE_DETECT_INTERNAL_H */
