/*
 * The crossings refined on the image (catacal_detect_refine(); issues 10 and 11).
 *
 * INTERSECT places a crossing where a straight line fitted to a whole radial line meets an
 * ellipse fitted to a whole circle. That is exact only for the ideal single-viewpoint
 * camera: a tilted mirror, a pinhole off the focus, a lens, a tilted or helical wrap bend
 * the radial lines and make the circles other curves than ellipses, and the global fits
 * then miss the crossings by up to a few tenths of a pixel, an error shared by every point
 * of one line or circle.
 *
 * Here each crossing is measured again from the pixels around it. Both ink strokes that
 * cross there are sampled on their own, on either side of the junction: the line by
 * profiles across it at steps along it, the circle by radial profiles at steps around it
 * (the detector's ridge centroid, profile.c), each sample's ridge taken as its offset from
 * the global curve. The samples reach half-way to the neighbouring crossings on each side
 * (so no two crossings share a sample), stay clear of the other stroke by its half width
 * and the blur margin, and their profiles stay within half-way to the neighbouring
 * strokes (a circle next to this one that was not detected is extrapolated from the
 * spacings). A robust (Hinich-Talwar) straight line, or quadratic where its curvature is
 * significant, in the position along the stroke fitted to the offsets gives the stroke's
 * local offset from its global curve at the crossing, and its slope; the two local curves
 * then meet at the refined crossing. Nothing about the camera is assumed.
 *
 * The offsets of one stroke's crossings are then shrunk towards its global curve by
 * empirical Bayes (shrink()): on an ideal camera's image their mean square is the fits'
 * own noise and the crossings stay where the global fits put them; where the global curve
 * misfits they move by nearly all of their offset.
 *
 * A stroke whose fit does not hold (too few samples on either side of the junction: an
 * occluder, the image border, the disc; an offset or slope beyond what a ridge search
 * within REF_TOL can mean) keeps its global curve, with the global fit's variance; so a
 * crossing is refined in both, one or none of its coordinates, and never moved by what is
 * not its own ink.
 */
#include <string.h>

#include "internal.h"

/* Samples per stroke on each side of the crossing, at most (a longer reach is sampled
 * more sparsely). */
#define REF_MAX_SIDE 8
/* Samples are at least this far apart along a stroke, px; a longer reach spreads its
 * REF_MAX_SIDE samples over it (neighbours 1 px apart share blurred pixels: their errors
 * are correlated, and each costs a profile). */
#define REF_STEP 1.0
/* Samples reach this fraction of the distance to the neighbouring crossing. */
#define REF_REACH 0.5
/* A sample's ridge must lie within REF_TOL of the global curve, px: the junction check of
 * INTERSECT (JUNCTION_TOL 0.5) found it there, and REF_TOL leaves room for the bias the
 * refinement is for. */
#define REF_TOL 1.0
/* Fewest kept samples on each side of the junction. */
#define REF_MIN_SIDE 3
/* The robust fit's cutoff, robust standard deviations (the fits' Hinich-Talwar). */
#define REF_CUTOFF 3.0
/* A quadratic is kept when its curvature is this many sd from 0 (a false alarm in 370
 * strokes: an extrapolated quadratic is the noisiest estimate of the offset). */
#define REF_CURV_T 3.0
/*
 * The refined points' errors against the renders' truth exceed what their fits' residuals
 * predict: on ideal-camera renders (bundled data, noise, blur, JPEG, occluders, lens; 22
 * images, the global curves right there) the median of the mean squared error over the
 * predicted variance is 3.0 (1.7 .. 5). An error common to both sides of a crossing (the
 * ridge centroid's bias at one pixel phase, the band correction) that no fit of that
 * crossing's samples can see. Measured, and applied to every fit's variance.
 */
#define REF_VAR_SCALE 3.0
/* Fewest strokes whose sides' step measures the samples' correlated error. */
#define REF_MIN_STEPS 8
/* Lag-1 correlation of consecutive samples: clipped to this (the validation's AR(1)). */
#define REF_RHO_MAX 0.9

/* The samples of one stroke: position along it and offset from its global curve, px. */
struct ref_samples {
	double s[2 * REF_MAX_SIDE];
	double y[2 * REF_MAX_SIDE];
	double width[2 * REF_MAX_SIDE]; /* the ridge's width below half contrast, px */
	int n;
};

/* What the local fit of one stroke says at the crossing. */
struct ref_stroke {
	int ok;
	double c0;    /* offset of the stroke from its global curve at the crossing, px */
	double c1;    /* its slope along the stroke */
	double var0;  /* variance of c0, px^2 */
	double width; /* median ridge width of the samples, px (0 if none) */
	double step2, step_var; /* the squared step between the sides and its white-noise
	                           variance (0: not measured) */
	double white_var;       /* var0 for independent samples (no AR(1) factor) */
};

/* Solve the symmetric positive definite k x k system g x = b (k <= 4) by Cholesky; also
 * the diagonal of g's inverse. 0 on success. */
static int spd_solve(double g[4][4], const double *b, int k, double *x, double *inv_diag)
{
	double l[4][4] = {{0.0}}, z[4], e[4], w[4];
	int i, j, m, pass;

	for (i = 0; i < k; i++)
		for (j = 0; j <= i; j++) {
			double s = g[i][j];

			for (m = 0; m < j; m++)
				s -= l[i][m] * l[j][m];
			if (i == j) {
				if (!(s > 1e-12 * (g[0][0] > 1.0 ? g[0][0] : 1.0)))
					return -1;
				l[i][i] = cc_sqrt(s);
			} else {
				l[i][j] = s / l[j][j];
			}
		}
	for (pass = 0; pass <= k; pass++) {
		const double *rhs = b;
		double *out = pass ? w : x;

		if (pass) {
			e[0] = e[1] = e[2] = e[3] = 0.0;
			e[pass - 1] = 1.0;
			rhs = e;
		}
		for (i = 0; i < k; i++) {
			double s = rhs[i];

			for (m = 0; m < i; m++)
				s -= l[i][m] * z[m];
			z[i] = s / l[i][i];
		}
		for (i = k - 1; i >= 0; i--) {
			double s = z[i];

			for (m = i + 1; m < k; m++)
				s -= l[m][i] * out[m];
			out[i] = s / l[i][i];
		}
		if (pass)
			inv_diag[pass - 1] = w[pass - 1];
	}
	return 0;
}

/*
 * Least squares of y on 1, u (, u^2 for deg 2) (, and a step H = [s > 0] if step), u = s /
 * scale, over the kept samples: the coefficients c (in s units: c0 + c1 s + c2 s^2; c[3]
 * the step) and the diagonal of the inverse normal matrix (inv[3] the step's, in u units).
 */
static int poly_ls_step(const struct ref_samples *sm, const uint8_t *keep, int deg, int step,
                        double scale, double *c, double *inv_diag)
{
	double g[4][4] = {{0.0}}, b[4] = {0.0, 0.0, 0.0, 0.0}, x[4], iv[4];
	int i, j, q, k = deg + 1 + (step != 0);

	for (i = 0; i < sm->n; i++) {
		double u = sm->s[i] / scale, f[4];

		if (!keep[i])
			continue;
		f[0] = 1.0;
		f[1] = u;
		f[2] = u * u;
		if (step)
			f[deg + 1] = sm->s[i] > 0.0 ? 1.0 : 0.0;
		for (j = 0; j < k; j++) {
			b[j] += f[j] * sm->y[i];
			for (q = 0; q <= j; q++)
				g[j][q] += f[j] * f[q];
		}
	}
	for (j = 0; j < k; j++)
		for (q = j + 1; q < k; q++)
			g[j][q] = g[q][j];
	if (spd_solve(g, b, k, x, iv))
		return -1;
	c[0] = x[0];
	c[1] = deg >= 1 ? x[1] / scale : 0.0;
	c[2] = deg == 2 ? x[2] / (scale * scale) : 0.0;
	c[3] = step ? x[deg + 1] : 0.0;
	inv_diag[0] = iv[0];
	inv_diag[1] = deg >= 1 ? iv[1] : 0.0;
	inv_diag[2] = deg == 2 ? iv[2] : 0.0;
	inv_diag[3] = step ? iv[deg + 1] : 0.0;
	return 0;
}

static int poly_ls(const struct ref_samples *sm, const uint8_t *keep, int deg, double scale,
                   double *c, double *inv_diag)
{
	return poly_ls_step(sm, keep, deg, 0, scale, c, inv_diag);
}

static double poly_at(const double *c, double s)
{
	return c[0] + s * (c[1] + s * c[2]);
}

/* Kept samples below and above s = 0, and their residual sum of squares. */
static double kept_rss(const struct ref_samples *sm, const uint8_t *keep, const double *c,
                       int *lo, int *hi)
{
	double rss = 0.0;
	int i;

	*lo = *hi = 0;
	for (i = 0; i < sm->n; i++)
		if (keep[i]) {
			double e = sm->y[i] - poly_at(c, sm->s[i]);

			rss += e * e;
			*lo += sm->s[i] < 0.0;
			*hi += sm->s[i] > 0.0;
		}
	return rss;
}

/*
 * The robust local fit of one stroke: Hinich-Talwar, the cutoff at REF_CUTOFF x 1.4826
 * MAD of all residuals (floored at 0.01 px), on a quadratic when the samples surround the
 * crossing (REF_MIN_SIDE on each side, 8 in all), kept only where its curvature is
 * significant (REF_CURV_T sd: the deviation of a global fit bends over the window; where
 * it does not the straight line halves the variance). When only one side is seen (the
 * side of the disc, an occluder; REF_MIN_SIDE samples there at least) the offset is
 * extrapolated to the crossing: a straight line if its slope is significant, else the
 * mean offset.
 */
static void stroke_fit(const struct ref_samples *sm, struct ref_stroke *out)
{
	uint8_t keep[2 * REF_MAX_SIDE];
	float res[2 * REF_MAX_SIDE];
	double c[4] = {0.0, 0.0, 0.0, 0.0}, inv[4] = {0.0, 0.0, 0.0, 0.0}, scale = 1.0, rss, num = 0.0, rho,
	       s2;
	int i, it, cnt, lo = 0, hi = 0, deg, prev, two;

	memset(out, 0, sizeof *out);
	if (sm->n < REF_MIN_SIDE)
		return;
	for (i = 0; i < sm->n; i++) {
		keep[i] = 1;
		if (cc_fabs(sm->s[i]) > scale)
			scale = cc_fabs(sm->s[i]);
		res[i] = (float)sm->width[i];
		lo += sm->s[i] < 0.0;
		hi += sm->s[i] > 0.0;
	}
	out->width = catacal__detect_median(res, sm->n);
	two = lo >= REF_MIN_SIDE && hi >= REF_MIN_SIDE;
	deg = two ? (sm->n >= 8 ? 2 : 1) : (sm->n >= 2 * REF_MIN_SIDE ? 1 : 0);
	for (it = 0; it < 10; it++) {
		double sig;
		int changed = 0;

		if (poly_ls(sm, keep, deg, scale, c, inv))
			return;
		for (i = 0; i < sm->n; i++)
			res[i] = (float)cc_fabs(sm->y[i] - poly_at(c, sm->s[i]));
		sig = 1.4826 * catacal__detect_median(res, sm->n);
		if (sig < 0.01)
			sig = 0.01;
		for (i = 0; i < sm->n; i++) {
			uint8_t k = cc_fabs(sm->y[i] - poly_at(c, sm->s[i])) <= REF_CUTOFF * sig;

			changed |= k != keep[i];
			keep[i] = k;
		}
		if (!changed)
			break;
	}
	if (poly_ls(sm, keep, deg, scale, c, inv))
		return;
	rss = kept_rss(sm, keep, c, &lo, &hi);
	for (i = 0, cnt = 0; i < sm->n; i++)
		cnt += keep[i];
	/* the highest term only where significant: the curvature (both sides), the slope of
	 * a one-sided fit (whose intercept it extrapolates); in u units, c_k scale^k against
	 * its variance s2 inv[k] */
	while (deg > (two ? 1 : 0) && cnt > deg + 1) {
		double ck = deg == 2 ? c[2] * scale * scale : c[1] * scale;

		s2 = rss / (cnt - (deg + 1));
		if (ck * ck > REF_CURV_T * REF_CURV_T * s2 * inv[deg])
			break;
		deg--;
		if (poly_ls(sm, keep, deg, scale, c, inv))
			return;
		rss = kept_rss(sm, keep, c, &lo, &hi);
	}
	if (cnt < deg + 3)
		return;
	two = lo >= REF_MIN_SIDE && hi >= REF_MIN_SIDE;
	if (!two && (deg > 1 || (lo < REF_MIN_SIDE && hi < REF_MIN_SIDE)))
		return;
	/* lag-1 correlation of the residuals of neighbouring kept samples (the samples are
	 * stored outwards on each side, so neighbours are consecutive on one side) */
	prev = -1;
	for (i = 0; i < sm->n; i++) {
		if (!keep[i])
			continue;
		if (prev >= 0 && (sm->s[prev] < 0.0) == (sm->s[i] < 0.0))
			num += (sm->y[prev] - poly_at(c, sm->s[prev])) * (sm->y[i] - poly_at(c, sm->s[i]));
		prev = i;
	}
	rho = rss > 0.0 ? num / rss : 0.0;
	rho = rho > 0.0 ? (rho < REF_RHO_MAX ? rho : REF_RHO_MAX) : 0.0;
	out->c0 = c[0];
	out->c1 = c[1];
	s2 = rss / (cnt - (deg + 1));
	out->var0 = s2 * inv[0] * (1.0 + rho) / (1.0 - rho);
	out->white_var = s2 * inv[0];
	/* do the two sides agree? The step between them, fitted with the same slope and
	 * curvature, against its variance for independent samples: pooled over the image's
	 * strokes (refine_points), the ratio says how far the samples' errors are from white
	 * (a pixel-phase bias of the ridge centroid varies slowly along a stroke) */
	if (lo >= REF_MIN_SIDE && hi >= REF_MIN_SIDE && cnt > deg + 3) {
		double cs[4], is[4];

		if (!poly_ls_step(sm, keep, deg, 1, scale, cs, is)) {
			out->step2 = cs[3] * cs[3];
			out->step_var = s2 * is[3];
		}
	}
	/* a variance floor: the ridge centroid of 8-bit pixels (quantisation, 1/12 gray
	 * level over the contrast, is far below) */
	if (out->var0 < 1e-8)
		out->var0 = 1e-8;
	if (out->white_var < 1e-8)
		out->white_var = 1e-8;
	out->ok = cc_isfinite(out->c0) && cc_isfinite(out->c1) && cc_isfinite(out->var0) &&
	          cc_fabs(out->c0) <= REF_TOL && cc_fabs(out->c1) <= 0.5;
}

/* Everything the sampling of one crossing needs. */
struct ref_site {
	const struct catacal_image *img;
	const struct catacal_detect_result *r;
	const struct catacal_detect_line *l;
	const struct catacal_detect_ellipse *e;
	double p0[2];     /* the global crossing */
	double a[2], b[2]; /* along the line (outwards), across it */
	double rho, phi;  /* polar position of p0 about the centre */
	double mc, margin;
	double line_w;    /* the line's angular width, rad */
	double line_room; /* how far a profile across the line may reach, rad */
};

/* Line samples at s in [s_min, s_max] on the side sign (+1 outwards, -1 inwards). */
static void line_side(const struct ref_site *q, int sign, double s_min, double s_max,
                      struct ref_samples *sm)
{
	float prof[PROF_MAX];
	double step = REF_STEP, s;
	int k, cnt = 0;

	if (s_max < s_min)
		return;
	if ((s_max - s_min) / (REF_MAX_SIDE - 1) > step)
		step = (s_max - s_min) / (REF_MAX_SIDE - 1);
	for (k = 0, s = s_min; s <= s_max + 1e-9 && cnt < REF_MAX_SIDE; k++, s = s_min + k * step) {
		double ss = sign * s, hw = 0.5 * q->line_w * (q->rho + ss) + 0.5,
		       h = hw + REF_TOL + q->margin + PROF_BASE + 1.0,
		       x = q->p0[0] + ss * q->a[0], y = q->p0[1] + ss * q->a[1];
		int np = (int)(2.0 * h / PROF_DS) + 1;
		struct ridge rd;

		/* the profile stays within half-way to the neighbouring lines (a third of the
		 * way to line 1 on line 0 with a heading mark) */
		if (h > q->line_room * (q->rho + ss))
			continue;
		if (np > PROF_MAX || !catacal__detect_profile(q->img, x, y, q->b[0], q->b[1], -h,
		                                              PROF_DS, np, prof))
			continue;
		if (!catacal__detect_ridge_find(prof, np, -h, PROF_DS, (int)((h - hw - REF_TOL) / PROF_DS),
		                                (int)((h + hw + REF_TOL) / PROF_DS + 0.999), q->mc,
		                                q->margin, &rd) ||
		    cc_fabs(rd.pos) > REF_TOL)
			continue;
		sm->s[sm->n] = ss;
		sm->y[sm->n] = rd.pos;
		sm->width[sm->n] = rd.width;
		sm->n++;
		cnt++;
	}
}

/* Circle samples at arc length t in [t_min, t_max] on the side sign (+1: increasing
 * azimuth): the radial ridge's offset from the ellipse, less the band-centre bias. */
static void circle_side(const struct ref_site *q, int sign, double t_min, double t_max,
                        double cw, double room, struct ref_samples *sm)
{
	float prof[PROF_MAX], tmp[PROF_MAX];
	double step = REF_STEP, t;
	int k, cnt = 0;

	if (t_max < t_min || cw + REF_TOL + q->margin + PROF_BASE + 1.0 > room)
		return;
	if ((t_max - t_min) / (REF_MAX_SIDE - 1) > step)
		step = (t_max - t_min) / (REF_MAX_SIDE - 1);
	for (k = 0, t = t_min; t <= t_max + 1e-9 && cnt < REF_MAX_SIDE; k++, t = t_min + k * step) {
		double tt = sign * t, ph = q->phi + tt / q->rho, ux = cos(ph), uy = sin(ph), rc,
		       h = cw + REF_TOL + q->margin + PROF_BASE + 1.0, off;
		int np = (int)(2.0 * h / PROF_DS) + 1;
		struct ridge rd;
		struct disc_edge de;

		rc = catacal__detect_ray_to_ellipse(q->e, q->r->centre[0], q->r->centre[1], ux, uy);
		if (rc < 0.0 || np > PROF_MAX ||
		    !catacal__detect_profile_radial(q->img, q->r, q->r->centre[0], q->r->centre[1], ux,
		                                    uy, rc - h, np, prof, &de))
			continue;
		/* by the disc its modelled edge is taken out of the profile: right for the global
		 * fit's many samples, not exact enough for a few (the crossing keeps its ellipse) */
		if (de.near)
			continue;
		if (!catacal__detect_ridge_find_disc(prof, np, rc - h, PROF_DS,
		                                     (int)((h - cw - REF_TOL) / PROF_DS),
		                                     (int)((h + cw + REF_TOL) / PROF_DS + 0.999), q->mc,
		                                     q->margin, &de, tmp, &rd))
			continue;
		off = rd.pos - rc - q->e->band_bias_px;
		if (cc_fabs(off) > REF_TOL)
			continue;
		sm->s[sm->n] = tt;
		sm->y[sm->n] = off;
		sm->width[sm->n] = rd.width;
		sm->n++;
		cnt++;
	}
}

static const struct catacal_detect_line *line_of(const struct catacal_detect_result *r, int j)
{
	int k;

	for (k = 0; k < r->nlines && k < CATACAL_DETECT_MAX_LINES; k++)
		if (r->lines[k].index == j)
			return &r->lines[k];
	return NULL;
}

static const struct catacal_detect_ellipse *circle_of(const struct catacal_detect_result *r,
                                                      int i)
{
	int k;

	for (k = 0; k < r->ncircles && k < CATACAL_DETECT_MAX_CIRCLES; k++)
		if (r->circles[k].index == i)
			return &r->circles[k];
	return NULL;
}

static double dist2(const double *a, const double *b)
{
	return cc_sqrt((a[0] - b[0]) * (a[0] - b[0]) + (a[1] - b[1]) * (a[1] - b[1]));
}

/* Distance from p0 to where line l meets circle i, px; -1 if that circle is not there. */
static double to_circle(const struct catacal_detect_result *r, const struct catacal_detect_line *l,
                        int i, const double *p0)
{
	const struct catacal_detect_ellipse *e = circle_of(r, i);
	double px[2];

	if (!e || catacal_detect_intersect_line_ellipse(l, e, r->centre, px))
		return -1.0;
	return dist2(px, p0);
}

/* Distance from p0 to where line j meets circle e, px; -1 if that line is not there. */
static double to_line(const struct catacal_detect_result *r, const struct catacal_detect_ellipse *e,
                      int j, const double *p0)
{
	const struct catacal_detect_line *l = line_of(r, j);
	double px[2];

	if (!l || catacal_detect_intersect_line_ellipse(l, e, r->centre, px))
		return -1.0;
	return dist2(px, p0);
}

static double clamp(double x, double lo, double hi)
{
	return x < lo ? lo : x > hi ? hi : x;
}

/* Distance along line l between its crossings with circles i1 and i2; -1 if either is
 * missing. */
static double far_spacing(const struct catacal_detect_result *r,
                          const struct catacal_detect_line *l, int i1, int i2)
{
	const struct catacal_detect_ellipse *e1 = circle_of(r, i1);
	double p1[2];

	if (!e1 || catacal_detect_intersect_line_ellipse(l, e1, r->centre, p1))
		return -1.0;
	return to_circle(r, l, i2, p1);
}

/* The local fits of one crossing and what the 2x2 solve needs. */
struct ref_point {
	double p0[2], a[2], b[2], u0[2], tau[2], kappa;
	struct ref_stroke fl, fc;
	double vg_line, vg_circle; /* the global fits' variances across the line, the circle */
	int line_k, circle_k;      /* positions in r->lines, r->circles */
};

/* The local fits of the crossing @p pt into @p o; with @p known (the two fits of an
 * earlier call) only the geometry is computed again. */
static int point_fits(const struct catacal_image *img, const struct catacal_pattern *pat,
                      const struct catacal_detect_params *p, const struct catacal_detect_result *r,
                      const struct catacal_point *pt, const struct ref_stroke *known,
                      struct ref_point *o)
{
	int nv = pat->vertical_lines;
	struct ref_site q;
	struct ref_samples sl, sc;
	struct ref_stroke fl, fc;
	const struct catacal_detect_line *l = line_of(r, pt->line);
	const struct catacal_detect_ellipse *e = circle_of(r, pt->circle);
	double u0[2], tau[2], g[2], gu, d_out, d_in, d_prev, d_next, cw, lw, spacing, s_min, t_min,
	       room, reach_out, reach_in, reach_prev, reach_next, lmid, llen, tl;

	if (!l || !e)
		return CATACAL_E_RANGE;
	memset(&q, 0, sizeof q);
	q.img = img;
	q.r = r;
	q.l = l;
	q.e = e;
	if (catacal_detect_intersect_line_ellipse(l, e, r->centre, q.p0))
		return CATACAL_E_DETECT_INTERSECT;
	q.a[0] = l->dir[0];
	q.a[1] = l->dir[1];
	q.b[0] = -l->dir[1];
	q.b[1] = l->dir[0];
	u0[0] = q.p0[0] - r->centre[0];
	u0[1] = q.p0[1] - r->centre[1];
	q.rho = cc_sqrt(u0[0] * u0[0] + u0[1] * u0[1]);
	if (!(q.rho > 1.0))
		return CATACAL_E_RANGE;
	u0[0] /= q.rho;
	u0[1] /= q.rho;
	tau[0] = -u0[1];
	tau[1] = u0[0];
	q.phi = atan2(u0[1], u0[0]);
	q.mc = catacal__detect_min_contrast(p, r);
	q.margin = catacal__detect_ridge_margin(r);
	q.line_w = line_angular_width(pat);
	q.line_room = 0.5 * TWO_PI / nv;
	if (pat->heading_mark != CATACAL_HEADING_NONE && pt->line == 0)
		q.line_room = TWO_PI / nv / 3.0 - 0.5 * CATACAL_HEADING_WIDTH * q.line_w;

	/* the neighbouring crossings: along the line (circles i - 1 outwards, i + 1
	 * inwards) and around the circle (lines j - 1, j + 1) */
	d_out = to_circle(r, l, pt->circle - 1, q.p0);
	d_in = to_circle(r, l, pt->circle + 1, q.p0);
	/* a circle of the pattern next to this one that was not detected (the one by the
	 * disc, mostly) is still ink: its distance from the spacings further out or in
	 * (the image's radial spacing changes smoothly: geometric extrapolation) */
	if (d_in < 0.0 && pt->circle + 1 < pat->horizontal_lines && d_out > 0.0) {
		double d2 = far_spacing(r, l, pt->circle - 1, pt->circle - 2);

		d_in = d2 > 0.0 ? d_out * clamp(d_out / d2, 0.3, 1.0) : d_out;
		/* inside the disc's edge it is the disc, which the radial profiles model */
		if (q.rho - d_in < r->disc_radius + DISC_CLEARANCE_SIGMAS * r->blur_px)
			d_in = -1.0;
	}
	if (d_out < 0.0 && pt->circle > 0 && d_in > 0.0) {
		double d2 = far_spacing(r, l, pt->circle + 1, pt->circle + 2);

		d_out = d2 > 0.0 ? d_in * clamp(d_in / d2, 1.0, 3.0) : d_in;
	}
	room = 1e9;
	if (d_in > 0.0)
		room = 0.5 * d_in;
	if (d_out > 0.0 && 0.5 * d_out < room)
		room = 0.5 * d_out;
	d_prev = to_line(r, e, (pt->line + nv - 1) % nv, q.p0);
	d_next = to_line(r, e, (pt->line + 1) % nv, q.p0);
	spacing = TWO_PI / nv * q.rho;
	if (d_prev < 0.0)
		d_prev = spacing;
	if (d_next < 0.0)
		d_next = spacing;
	/* the circle's nominal half width: the printed width over the spacing, of the
	 * distance to a neighbouring circle (the lines': their angular width) */
	cw = 0.5 * pat->line_width_mm / pat->spacing_mm *
	     (d_out > 0.0 && d_in > 0.0 ? 0.5 * (d_out + d_in) : d_out > 0.0 ? d_out : d_in) +
	     0.5;
	if (d_out < 0.0 && d_in < 0.0)
		cw = 0.5 * pat->line_width_mm / (0.5 * pat->diameter_mm) * q.rho + 0.5;
	lw = 0.5 * q.line_w * q.rho + 0.5;
	/* where the line's samples may reach: its own fitted extent, clear of the disc */
	reach_out = d_out > 0.0 ? REF_REACH * d_out : l->r_max - q.rho;
	reach_in = d_in > 0.0 ? REF_REACH * d_in : q.rho - l->r_min;
	if (q.rho - reach_in < r->disc_radius + DISC_CLEARANCE_SIGMAS * r->blur_px + 2.0)
		reach_in = q.rho - (r->disc_radius + DISC_CLEARANCE_SIGMAS * r->blur_px + 2.0);
	reach_prev = REF_REACH * d_prev;
	reach_next = REF_REACH * d_next;
	/* the heading mark, a third of a spacing after line 0 */
	if (pat->heading_mark != CATACAL_HEADING_NONE && pt->line == 0) {
		double m = d_next / 3.0 - (0.5 * CATACAL_HEADING_WIDTH * q.line_w * q.rho + 0.5) -
		           q.margin - 1.0;

		if (m < reach_next)
			reach_next = m;
	}

	/* the line first, clear of the circle's nominal width; then the circle, clear of
	 * the line's measured width; the line again if the circle is wider than assumed */
	if (known) {
		fl = known[0];
		fc = known[1];
		goto fitted;
	}
	s_min = cw + q.margin + 1.0;
	sl.n = 0;
	line_side(&q, -1, s_min, reach_in, &sl);
	line_side(&q, +1, s_min, reach_out, &sl);
	stroke_fit(&sl, &fl);
	if (fl.width > 0.0 && 0.5 * fl.width + 0.5 > lw)
		lw = 0.5 * fl.width + 0.5;
	t_min = lw + q.margin + 1.0;
	sc.n = 0;
	circle_side(&q, -1, t_min, reach_prev, cw, room, &sc);
	circle_side(&q, +1, t_min, reach_next, cw, room, &sc);
	stroke_fit(&sc, &fc);
	if (fc.width > 0.0 && 0.5 * fc.width + 0.5 > cw + 0.5) {
		cw = 0.5 * fc.width + 0.5;
		s_min = cw + q.margin + 1.0;
		sl.n = 0;
		line_side(&q, -1, s_min, reach_in, &sl);
		line_side(&q, +1, s_min, reach_out, &sl);
		stroke_fit(&sl, &fl);
	}

fitted:
	/* the global fits' variances for a stroke that keeps its global curve (as
	 * catacal_validate_detect_noise() computes them, without the AR(1) factor) */
	lmid = 0.5 * (l->r_min + l->r_max);
	llen = l->r_max - l->r_min;
	tl = q.rho - lmid;
	o->vg_line = l->inliers > 2 ? l->rms_px * l->rms_px / (l->inliers - 2.0) *
	                                  (1.0 + (llen > 0.0 ? 12.0 * tl * tl / (llen * llen) : 0.0))
	                            : 1.0;
	o->vg_circle = e->inliers > 5 ? 5.0 * e->rms_px * e->rms_px / (e->inliers - 5.0) : 1.0;
	g[0] = e->m[0] * (q.p0[0] - e->centre[0]) + e->m[1] * (q.p0[1] - e->centre[1]);
	g[1] = e->m[1] * (q.p0[0] - e->centre[0]) + e->m[2] * (q.p0[1] - e->centre[1]);
	gu = g[0] * u0[0] + g[1] * u0[1];
	o->kappa = cc_fabs(gu) > 1e-12 ? (g[0] * tau[0] + g[1] * tau[1]) / gu : 0.0;
	o->p0[0] = q.p0[0];
	o->p0[1] = q.p0[1];
	o->a[0] = q.a[0];
	o->a[1] = q.a[1];
	o->b[0] = q.b[0];
	o->b[1] = q.b[1];
	o->u0[0] = u0[0];
	o->u0[1] = u0[1];
	o->tau[0] = tau[0];
	o->tau[1] = tau[1];
	o->fl = fl;
	o->fc = fc;
	o->line_k = (int)(l - r->lines);
	o->circle_k = (int)(e - r->circles);
	return CATACAL_OK;
}

/* Per stroke (a line or a circle): the sums over its crossings' local fits. */
struct ref_prior {
	double c2, v, vw; /* offsets squared, variances (AR(1)), variances (white) */
	int n;
};

/* Per kind of stroke (lines, circles) over the image: the steps between the sides. */
struct ref_white {
	double step2, step_var;
	int n;
};

static void prior_add(struct ref_prior *pr, struct ref_white *wh, const struct ref_stroke *f)
{
	if (!f->ok)
		return;
	pr->c2 += f->c0 * f->c0;
	pr->v += f->var0;
	pr->vw += f->white_var;
	pr->n++;
	if (f->step_var > 0.0) {
		wh->step2 += f->step2;
		wh->step_var += f->step_var;
		wh->n++;
	}
}

/* How much the samples' errors exceed white noise, from the steps (>= 1); 0 when too few
 * strokes measured it. */
static double white_factor(const struct ref_white *wh)
{
	double k;

	if (wh->n < REF_MIN_STEPS || !(wh->step_var > 0.0))
		return 0.0;
	k = wh->step2 / wh->step_var;
	return k > 1.0 ? k : 1.0;
}

/*
 * The variance of a stroke's offset: the white-noise variance times the image's factor
 * (white_factor()), or the AR(1) one without it, times REF_VAR_SCALE. Then empirical
 * Bayes over the crossings of one stroke: their offsets c0 are the global curve's local
 * misfit plus each fit's error; the misfit's mean square is tau^2 = mean c0^2 - mean var0
 * (0 when the global curve explains them, as for the ideal camera). Each offset is shrunk
 * to c0 tau^2 / (tau^2 + var0), and its mean square error is
 * w^2 var0 + (1 - w)^2 (tau^2 + the global fit's variance).
 */
static void shrink(const struct ref_prior *pr, double kw, struct ref_stroke *f, double vg)
{
	double tau2, w;

	if (!f->ok) {
		f->c0 = f->c1 = 0.0;
		f->var0 = vg;
		return;
	}
	if (kw > 0.0)
		f->var0 = kw * f->white_var;
	f->var0 *= REF_VAR_SCALE;
	tau2 = pr->n > 0 ? (pr->c2 - REF_VAR_SCALE * (kw > 0.0 ? kw * pr->vw : pr->v)) / pr->n
	                 : 0.0;
	if (tau2 < 0.0)
		tau2 = 0.0;
	w = tau2 / (tau2 + f->var0);
	f->c0 *= w;
	f->c1 *= w;
	f->var0 = w * w * f->var0 + (1.0 - w) * (1.0 - w) * (tau2 + vg);
}

int catacal__detect_refine_points(const struct catacal_image *img,
                                  const struct catacal_pattern *pat,
                                  const struct catacal_detect_params *p,
                                  const struct catacal_detect_result *r,
                                  struct catacal_point *points, int n, double *cov, int *how,
                                  void *store, size_t store_bytes)
{
	struct ref_stroke *fits = store && store_bytes / (2 * sizeof *fits) >= (size_t)n
	                              ? (struct ref_stroke *)store
	                              : NULL;
	struct ref_prior lines[CATACAL_DETECT_MAX_LINES], circles[CATACAL_DETECT_MAX_CIRCLES];
	struct ref_white wl, wc;
	double kl, kc;
	int k, refined = 0, rc;

	memset(lines, 0, sizeof lines);
	memset(circles, 0, sizeof circles);
	memset(&wl, 0, sizeof wl);
	memset(&wc, 0, sizeof wc);
	/* the local fits' offsets, per stroke; then again, each shrunk by its stroke's */
	for (k = 0; k < n; k++) {
		struct ref_point o;

		rc = point_fits(img, pat, p, r, &points[k], NULL, &o);
		if (rc)
			return rc;
		if (fits) {
			fits[2 * k] = o.fl;
			fits[2 * k + 1] = o.fc;
		}
		prior_add(&lines[o.line_k], &wl, &o.fl);
		prior_add(&circles[o.circle_k], &wc, &o.fc);
	}
	kl = white_factor(&wl);
	kc = white_factor(&wc);
	for (k = 0; k < n; k++) {
		struct catacal_point *pt = &points[k];
		struct ref_point o;
		double a11, a12, a21, a22, det, v1, v2, i11, i12, i21, i22, dx, dy;
		int h = 0;

		rc = point_fits(img, pat, p, r, pt, fits ? fits + 2 * k : NULL, &o);
		if (rc)
			return rc;
		h = (o.fl.ok ? CATACAL_DETECT_REFINED_LINE : 0) |
		    (o.fc.ok ? CATACAL_DETECT_REFINED_CIRCLE : 0);
		shrink(&lines[o.line_k], kl, &o.fl, o.vg_line);
		shrink(&circles[o.circle_k], kc, &o.fc, o.vg_circle);
		v1 = o.fl.var0;
		v2 = o.fc.var0;
		/* the crossing of the local curves, p0 + d:
		 *   line:   b . d - c1 (a . d) = c0
		 *   circle: the radial offset from the ellipse at d, (u0 + o.kappa tau) . d, minus
		 *           the local slope d1 (tau . d), = d0
		 * with o.kappa = (g . tau) / (g . u0), g the ellipse's gradient at p0 */
		a11 = o.b[0] - o.fl.c1 * o.a[0];
		a12 = o.b[1] - o.fl.c1 * o.a[1];
		a21 = o.u0[0] + (o.kappa - o.fc.c1) * o.tau[0];
		a22 = o.u0[1] + (o.kappa - o.fc.c1) * o.tau[1];
		det = a11 * a22 - a12 * a21;
		if (!(cc_fabs(det) > 0.1)) {
			h = 0; /* the strokes run nearly parallel: keep the global crossing */
			o.fl.c0 = o.fc.c0 = 0.0;
			a11 = o.b[0];
			a12 = o.b[1];
			a21 = o.u0[0];
			a22 = o.u0[1];
			det = a11 * a22 - a12 * a21;
			if (!(cc_fabs(det) > 1e-6))
				return CATACAL_E_DETECT_INTERSECT;
		}
		i11 = a22 / det;
		i12 = -a12 / det;
		i21 = -a21 / det;
		i22 = a11 / det;
		dx = i11 * o.fl.c0 + i12 * o.fc.c0;
		dy = i21 * o.fl.c0 + i22 * o.fc.c0;
		if (!(dx * dx + dy * dy <= 2.0 * REF_TOL * REF_TOL) ||
		    !(o.p0[0] + dx >= p->border_px && o.p0[1] + dy >= p->border_px &&
		      o.p0[0] + dx <= img->width - 1 - p->border_px &&
		      o.p0[1] + dy <= img->height - 1 - p->border_px)) {
			h = 0;
			dx = dy = 0.0;
		}
		pt->px[0] = o.p0[0] + dx;
		pt->px[1] = o.p0[1] + dy;
		if (cov) {
			cov[3 * k + 0] = i11 * i11 * v1 + i12 * i12 * v2;
			cov[3 * k + 1] = i11 * i21 * v1 + i12 * i22 * v2;
			cov[3 * k + 2] = i21 * i21 * v1 + i22 * i22 * v2;
		}
		if (how)
			how[k] = h;
		refined += h != 0;
	}
	return refined;
}

int catacal_detect_refine(const struct catacal_image *img, const struct catacal_pattern *pattern,
                          const struct catacal_detect_params *params, void *ws, size_t ws_bytes,
                          const struct catacal_detect_result *r, struct catacal_point *points,
                          int n, double *cov, int *how)
{
	struct catacal_detect_params defaults;
	struct ws w;
	int rc;

	if (!img || !pattern || !r || (!points && n > 0) || n < 0)
		return CATACAL_E_INVAL;
	if (!params) {
		catacal_detect_params_default(&defaults);
		params = &defaults;
	}
	rc = catacal_image_check(img);
	if (!rc && img->format != CATACAL_PIXFMT_GREY8)
		rc = CATACAL_E_IMAGE_FORMAT;
	if (!rc)
		rc = catacal_pattern_check(pattern);
	if (!rc)
		rc = catacal_detect_params_check(params);
	if (rc)
		return rc;
	if (r->status != CATACAL_OK || r->width != img->width || r->height != img->height ||
	    r->nlines < 1 || r->ncircles < 1)
		return CATACAL_E_INVAL;
	if (catacal__detect_ws_get(img, ws, ws_bytes, &w))
		return CATACAL_E_DETECT_WORKSPACE;
	rc = catacal__detect_refine_points(img, pattern, params, r, points, n, cov, how, w.sxy,
	                                   2 * (size_t)w.scap * sizeof *w.sxy);
	return rc < 0 ? rc : CATACAL_OK;
}
