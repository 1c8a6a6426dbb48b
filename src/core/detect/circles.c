/*
 * Stages 6 and 7 of the detector (the paper's section 4): the fuzzy radial accumulator and
 * its modes, and a robust ellipse fit per circle.
 */
#include <string.h>

#include "internal.h"
#include "../linalg.h"

/* ---- 6. the fuzzy radial accumulator ------------------------------------------------ */

/*
 * Cells are equally spaced in ln(r) rather than in r (a departure from the paper): the
 * images of circles equally spaced in height are close to a geometric progression, so one
 * window fits them all. The second, membership-only accumulator counts the pixels of each
 * ring; the quotient is the ring's mean darkness (the paper's normalisation).
 *
 * The trend is a running low quantile rather than the median (a departure): about the
 * axis, a circle's ring is spread by its ellipse's offset, up to +-6 % of the radius when
 * |Delta_xy| = 2 mm (exact projections), and between two peaks ("horns") at its extremes;
 * rings then fill up to ~60 % of the gaps, which are >= 20 % in radius (ln r >= 0.18).
 * Modes closer than RADIAL_MIN_GAP are one circle.
 */
#define RADIAL_QUANTILE 0.2
#define RADIAL_MIN_GAP 0.14
int catacal__detect_radial(struct detect_ctx *c)
{
	const struct catacal_image *img = c->img;
	const struct catacal_pattern *pat = c->pat;
	const struct catacal_detect_params *p = c->p;
	struct catacal_detect_result *r = c->r;
	struct ws *w = &c->w;
	struct catacal_detect_mode modes[CATACAL_DETECT_MAX_CIRCLES];
	struct catacal_detect_acc acc;
	int x, y, k, cells, nm, window, x0, x1, y0, y1, sep;
	double cx, cy, rin, rout, lo, step, sigma, inv;

	if (pat->horizontal_lines > CATACAL_DETECT_MAX_CIRCLES)
		return fail(r, CATACAL_DETECT_STAGE_RADIAL, CATACAL_E_UNSUPPORTED,
		            "the pattern has more circles than CATACAL_DETECT_MAX_CIRCLES",
		            pat->horizontal_lines, CATACAL_DETECT_MAX_CIRCLES);
	cx = r->centre[0];
	cy = r->centre[1];
	rin = r->disc_radius + 1.0;
	if (r->band_outer_px > rin) /* and beyond: a wide circle where the lines stop */
		rout = 1.25 * r->band_outer_px;
	else
		rout = cc_sqrt((double)img->width * img->width + (double)img->height * img->height);
	step = p->radial_step;
	lo = fast_ln(rin);
	cells = (int)((fast_ln(rout) - lo) / step) + 2;
	if (cells > CATACAL_DETECT_MAX_RADIAL_CELLS) {
		cells = CATACAL_DETECT_MAX_RADIAL_CELLS;
		step = (fast_ln(rout) - lo) / (cells - 2);
	}
	if (cells < 8)
		return fail(r, CATACAL_DETECT_STAGE_RADIAL, CATACAL_E_DETECT_FEW_CIRCLES,
		            "no room between the disc and the band's outer edge", 0,
		            p->min_circles);
	inv = 1.0 / step;
	catacal_detect_acc_init(&acc, cells, 0, lo, step, w->rad_vote, w->rad_norm);
	x0 = (int)(cx - rout);
	x1 = (int)(cx + rout) + 1;
	y0 = (int)(cy - rout);
	y1 = (int)(cy + rout) + 1;
	x0 = x0 < 0 ? 0 : x0;
	y0 = y0 < 0 ? 0 : y0;
	x1 = x1 > img->width - 1 ? img->width - 1 : x1;
	y1 = y1 > img->height - 1 ? img->height - 1 : y1;
	for (y = y0; y <= y1; y++) {
		const uint8_t *row = img->data + (size_t)y * (size_t)img->stride;
		double dy = y - cy, dy2 = dy * dy, rin2 = rin * rin, rout2 = rout * rout;

		for (x = x0; x <= x1; x++) {
			double dx = x - cx, r2 = dx * dx + dy2, t, f, mu;
			int c0;

			if (r2 < rin2 || r2 > rout2)
				continue;
			t = (0.5 * fast_ln(r2) - lo) * inv;
			c0 = (int)t;
			if (c0 >= cells - 1)
				continue;
			f = t - c0;
			mu = w->lut[row[x]];
			w->rad_vote[c0] += (1.0 - f) * mu;
			w->rad_vote[c0 + 1] += f * mu;
			w->rad_norm[c0] += 1.0 - f;
			w->rad_norm[c0 + 1] += f;
		}
	}
	for (k = 0; k < cells; k++)
		w->rad_vote[k] = w->rad_norm[k] > 0.25 ? w->rad_vote[k] / (255.0 * w->rad_norm[k]) : 0.0;

	window = odd_at_least_3(p->radial_trend / step);
	if (window >= cells)
		window = (cells - 1) | 1;
	if (window < 3)
		window = 3;
	catacal_detect_acc_trend(w->rad_vote, cells, 0, window, RADIAL_QUANTILE, w->rad_trend,
	                         w->rad_resid, w->scratch);
	/* the noise of the residual inside the lines' extent (beyond it: the band's edge) */
	{
		int cin = cells;

		if (r->band_outer_px > rin)
			cin = (int)((fast_ln(r->band_outer_px) - lo) / step) + 1;
		if (cin > cells || cin < 8)
			cin = cells;
		sigma = catacal__detect_resid_sigma(w->rad_resid, cin, w->scratch);
	}
	sep = (int)(RADIAL_MIN_GAP / step + 0.5);
	nm = catacal_detect_acc_modes(w->rad_resid, cells, 0, 5.0 * sigma > 0.02 ? 5.0 * sigma : 0.02,
	                              sep, modes, CATACAL_DETECT_MAX_CIRCLES);
	{
		/* keep the modes that reach mode_min_height of the typical strength of the
		 * strongest horizontal_lines modes inside the lines' extent (the extension beyond
		 * it, for a wide top circle, also holds the band's edge, a strong step) */
		double hin[CATACAL_DETECT_MAX_CIRCLES], lim = fast_ln(r->band_outer_px);
		int nin = 0, kept = 0;

		for (k = 0; k < nm; k++)
			if (!(r->band_outer_px > rin) || lo + modes[k].position * step <= lim)
				hin[nin++] = modes[k].height;
		if (nin > pat->horizontal_lines)
			nin = pat->horizontal_lines;
		for (k = 0; k < nm && nin > 0; k++)
			if (modes[k].height >= p->mode_min_height * hin[nin / 2])
				modes[kept++] = modes[k];
		nm = kept;
	}
	/* by decreasing radius */
	for (k = 1; k < nm; k++) {
		struct catacal_detect_mode v = modes[k];
		int j;

		for (j = k - 1; j >= 0 && modes[j].position < v.position; j--)
			modes[j + 1] = modes[j];
		modes[j + 1] = v;
	}
	r->ncircles = 0;
	for (k = 0; k < nm; k++) {
		struct catacal_detect_ellipse *e = &r->circles[r->ncircles];
		double rad = exp(lo + modes[k].position * step),
		       inner = exp(lo + (modes[k].position - 0.5 * modes[k].width - 1.0) * step);

		/* a circle whose ring peaks on the disc's blurred edge cannot be measured; one
		 * whose ring only touches it can (the ellipse fit models the edge) */
		if (rad < r->disc_radius + DISC_CLEARANCE_SIGMAS * r->blur_px)
			continue;
		/* near and beyond where the lines end: the band's edge (paper to background) is
		 * a step, whose residual stays up beyond it; a circle is a ridge, whose residual
		 * falls back (a wide top circle where the lines stop, near the image border).
		 * Beyond the lines' end, only a ring that starts where they stop. */
		if (r->band_outer_px > rin && rad > 0.97 * r->band_outer_px &&
		    (pat->margin_mm >= 0.2 * pat->spacing_mm || rad > r->band_outer_px)) {
			int after = modes[k].hi + 2;

			if (after >= cells || w->rad_resid[after] > 0.5 * modes[k].height ||
			    inner > r->band_outer_px + 2.0 * catacal__detect_ridge_margin(r))
				continue;
		}
		memset(e, 0, sizeof *e);
		e->radius_hough = rad;
		e->strength = modes[k].height;
		e->index = -1;
		r->ncircles++;
	}
	r->count[CATACAL_DETECT_STAGE_RADIAL] = r->ncircles;
	catacal__detect_debug_acc(c, CATACAL_DETECT_STAGE_RADIAL, cells, lo, step, w->rad_vote,
	                          w->rad_trend, w->rad_resid);
	/* two modes are enough to go on: ELLIPSES seeks the circles below them (extend_inward) */
	if (r->ncircles < (p->min_circles < 2 ? p->min_circles : 2))
		return fail(r, CATACAL_DETECT_STAGE_RADIAL, CATACAL_E_DETECT_FEW_CIRCLES,
		            "fewer modes in the radial accumulator than min_circles", r->ncircles,
		            p->min_circles);
	return CATACAL_OK;
}

/* ---- 7. robust ellipse fits --------------------------------------------------------- */

/*
 * The images of the pattern's circles are round to 0.1 % (a/b - 1 <= 0.0011 for
 * |Delta_xy| = 2 mm on a 55 mm pattern, from exact projections); the fits take a prior of
 * 0.4 % on the relative anisotropy of M (~2 (a/b - 1)), which pins the shape of short arcs
 * and is negligible for arcs around the centre.
 */
#define ELLIPSE_ROUNDNESS 0.004
#define CIRCLE_RMS_FACTOR 6.0

/*
 * Robust ellipse fit of n samples in w->sxy with the roundness prior, in coordinates where
 * the pixels are square (v / aspect); init (may be NULL) and the result in image pixels.
 */
static int fit_ellipse_px(struct ws *w, int n, double aspect,
                          const struct catacal_detect_params *p,
                          const struct catacal_detect_ellipse *init,
                          struct catacal_detect_ellipse *out)
{
	struct catacal_detect_ellipse in, res = *out;
	int k, rc;

	for (k = 0; k < n; k++)
		w->sxy[2 * k + 1] = (float)(w->sxy[2 * k + 1] / aspect);
	if (init) {
		in = *init;
		in.centre[1] /= aspect;
		in.m[1] *= aspect;
		in.m[2] *= aspect * aspect;
	}
	rc = catacal_detect_fit_ellipse(w->sxy, n, init ? &in : NULL, p->talwar_cutoff,
	                                ELLIPSE_ROUNDNESS, w->scratch, &res, w->skeep);
	for (k = 0; k < n; k++)
		w->sxy[2 * k + 1] = (float)(w->sxy[2 * k + 1] * aspect);
	if (rc)
		return rc;
	res.centre[1] *= aspect;
	res.m[1] /= aspect;
	res.m[2] /= aspect * aspect;
	/* rms_px stays measured in the square-pixel frame (within a factor aspect) */
	catacal__detect_ellipse_axes(&res);
	*out = res;
	return CATACAL_OK;
}

/* y = A x for symmetric 2 x 2 A = (a0 a1; a1 a2). */
static void sym_apply(const double a[3], double x0, double x1, double *y0, double *y1)
{
	*y0 = a[0] * x0 + a[1] * x1;
	*y1 = a[1] * x0 + a[2] * x1;
}

/* B A B for symmetric 2 x 2 A and B (into out, may alias neither). */
static void sym_sandwich(const double b[3], const double a[3], double out[3])
{
	double c0 = a[0] * b[0] + a[1] * b[1], c1 = a[0] * b[1] + a[1] * b[2],
	       c2 = a[1] * b[0] + a[2] * b[1], c3 = a[1] * b[1] + a[2] * b[2]; /* A B */

	out[0] = b[0] * c0 + b[1] * c2;
	out[1] = b[0] * c1 + b[1] * c3;
	out[2] = b[1] * c1 + b[2] * c3;
}

/*
 * fit_ellipse_px() with the shape of `shape` in place of the pixel aspect: the samples are
 * mapped by T = (M / sqrt(det M))^(1/2) of shape's M about its centre, which makes that
 * ellipse a circle, fitted there with the roundness prior and mapped back. A short arc
 * (the circle next to the disc) then takes the stretch of the circle above it, whatever
 * makes it (the pixel aspect, the lens, a tilt), instead of being held round.
 */
static int fit_ellipse_shaped(struct ws *w, int n, const struct catacal_detect_ellipse *shape,
                              const struct catacal_detect_params *p,
                              const struct catacal_detect_ellipse *init,
                              struct catacal_detect_ellipse *out)
{
	struct catacal_detect_ellipse in, res = *out;
	double det = shape->m[0] * shape->m[2] - shape->m[1] * shape->m[1], t[3], ti[3], s, q,
	       o0 = shape->centre[0], o1 = shape->centre[1], x, y, mm[3];
	int k, rc;

	if (!(det > 0.0) || !(shape->m[0] > 0.0))
		return CATACAL_E_DETECT_ELLIPSE_FIT;
	/* the unit-determinant square root: (N + I) / sqrt(tr N + 2), N = M / sqrt(det M) */
	q = cc_sqrt(det);
	t[0] = shape->m[0] / q;
	t[1] = shape->m[1] / q;
	t[2] = shape->m[2] / q;
	s = cc_sqrt(t[0] + t[2] + 2.0);
	t[0] = (t[0] + 1.0) / s;
	t[1] /= s;
	t[2] = (t[2] + 1.0) / s;
	ti[0] = t[2]; /* det T = 1 */
	ti[1] = -t[1];
	ti[2] = t[0];
	for (k = 0; k < n; k++) {
		sym_apply(t, w->sxy[2 * k] - o0, w->sxy[2 * k + 1] - o1, &x, &y);
		w->sxy[2 * k] = (float)(x + o0);
		w->sxy[2 * k + 1] = (float)(y + o1);
	}
	if (init) {
		in = *init;
		sym_apply(t, init->centre[0] - o0, init->centre[1] - o1, &x, &y);
		in.centre[0] = x + o0;
		in.centre[1] = y + o1;
		sym_sandwich(ti, init->m, in.m);
	}
	rc = catacal_detect_fit_ellipse(w->sxy, n, init ? &in : NULL, p->talwar_cutoff,
	                                ELLIPSE_ROUNDNESS, w->scratch, &res, w->skeep);
	for (k = 0; k < n; k++) {
		sym_apply(ti, w->sxy[2 * k] - o0, w->sxy[2 * k + 1] - o1, &x, &y);
		w->sxy[2 * k] = (float)(x + o0);
		w->sxy[2 * k + 1] = (float)(y + o1);
	}
	if (rc)
		return rc;
	sym_apply(ti, res.centre[0] - o0, res.centre[1] - o1, &x, &y);
	res.centre[0] = x + o0;
	res.centre[1] = y + o1;
	sym_sandwich(t, res.m, mm);
	res.m[0] = mm[0];
	res.m[1] = mm[1];
	res.m[2] = mm[2];
	/* rms_px stays measured in the mapped frame (within its stretch, a few %) */
	catacal__detect_ellipse_axes(&res);
	*out = res;
	return CATACAL_OK;
}

/* The fit of ellipse_zone(): with the shape of another circle, or the pixel aspect. */
static int fit_zone(struct ws *w, int n, const struct catacal_detect_ellipse *shape,
                    double aspect, const struct catacal_detect_params *p,
                    const struct catacal_detect_ellipse *init,
                    struct catacal_detect_ellipse *out)
{
	return shape ? fit_ellipse_shaped(w, n, shape, p, init, out)
	             : fit_ellipse_px(w, n, aspect, p, init, out);
}

/* Is azimuth phi (about the centre) within `half` of a line? lines sorted by azimuth. */
static int near_line(const struct catacal_detect_result *r, double phi, double extra_px,
                     double radius, double wang)
{
	int k;

	for (k = 0; k < r->nlines; k++) {
		double d = cc_fabs(angle_diff(phi, r->lines[k].azimuth));

		if (d * radius < 0.5 * wang * radius + extra_px)
			return 1;
	}
	return 0;
}

/* A walk around a circle: radial profiles about the refined centre. */
struct circle_walk_spec {
	const struct catacal_detect_ellipse *guide; /* the profiles' middle, or NULL: rguide */
	double rguide;    /* the circle's radius, px (the middle without a guide; the steps) */
	double arc;       /* azimuth step, px of arc */
	double hin, hout; /* the profile spans [rc - hin, rc + hout], px */
	double sin_, sout; /* the ridge's darkest sample is searched in [rc - sin_, rc + sout] */
	double wang;      /* angular width of the lines, rad (their crossings are skipped) */
};

/*
 * Sample one circle: radial profiles about the refined centre at azimuth steps of ~arc px
 * (coarser if the buffer is short), skipping the line crossings; rc is where the profile's
 * ray meets the guide, or rguide. Returns the count; *mean_width is the ridges' mean width.
 */
static int circle_walk(const struct detect_ctx *c, const struct circle_walk_spec *s,
                       double *mean_width)
{
	const struct catacal_image *img = c->img;
	const struct catacal_detect_result *r = c->r;
	const struct ws *w = &c->w;
	const struct catacal_detect_ellipse *guide = s->guide;
	float prof[PROF_MAX], tmp[PROF_MAX];
	double rguide = s->rguide, arc = s->arc, hin = s->hin, hout = s->hout, sin_ = s->sin_,
	       sout = s->sout, wang = s->wang;
	double cx = r->centre[0], cy = r->centre[1], dphi, phi, mc, widths_sum = 0.0,
	       margin = catacal__detect_ridge_margin(r);
	int n = 0, nsteps, k, np, klo, khi;

	*mean_width = 0.0;
	if (sin_ < 0.0 || sout < 0.0 || hin < sin_ || hout < sout)
		return 0;
	mc = catacal__detect_min_contrast(c->p, r);
	nsteps = (int)(TWO_PI * rguide / arc);
	if (nsteps > w->scap)
		nsteps = w->scap;
	if (nsteps < 16)
		nsteps = 16;
	dphi = TWO_PI / nsteps;
	np = (int)((hin + hout) / PROF_DS) + 1;
	if (np > PROF_MAX)
		np = PROF_MAX;
	klo = (int)cc_floor((hin - sin_) / PROF_DS);
	khi = (int)cc_floor((hin + sout) / PROF_DS + 0.999);
	for (k = 0; k < nsteps; k++) {
		double ux, uy, rc, t0;
		struct ridge rd;
		struct disc_edge de;

		phi = k * dphi;
		if (near_line(r, phi, margin + PROF_BASE + 1.0, rguide, wang))
			continue;
		ux = cos(phi);
		uy = sin(phi);
		rc = guide ? catacal__detect_ray_to_ellipse(guide, cx, cy, ux, uy) : rguide;
		if (rc < 0.0)
			continue;
		t0 = rc - hin;
		/* near the disc, its blurred edge is modelled and taken out of the profile */
		if (!catacal__detect_profile_radial(img, r, cx, cy, ux, uy, t0, np, prof, &de) ||
		    !catacal__detect_ridge_find_disc(prof, np, t0, PROF_DS, klo, khi, mc, margin, &de,
		                                     tmp, &rd))
			continue;
		w->sxy[2 * n] = (float)(cx + rd.pos * ux);
		w->sxy[2 * n + 1] = (float)(cy + rd.pos * uy);
		w->saux[n] = (float)phi;
		widths_sum += rd.width;
		n++;
	}
	if (n)
		*mean_width = widths_sum / n;
	return n;
}

static double coverage_of(const struct ws *w, int n)
{
	uint8_t bins[90];
	int k, c = 0;

	for (k = 0; k < 90; k++)
		bins[k] = 0;
	for (k = 0; k < n; k++)
		if (w->skeep[k]) {
			int b = (int)(w->saux[k] / TWO_PI * 90.0);

			bins[b < 0 ? 0 : b > 89 ? 89 : b] = 1;
		}
	for (k = 0; k < 90; k++)
		c += bins[k];
	return c / 90.0;
}

/*
 * Where one circle is sought: the ridge's darkest sample within [rh - sin_, rh + sout] of
 * the radius rh (on the guide ellipse if there is one, else about the refined centre), the
 * profiles reaching gin / gout towards the neighbours (the gaps to them, px).
 */
struct circle_zone {
	double rh, gin, gout;
	const struct catacal_detect_ellipse *guide; /* NULL: the circle rh about the centre */
	const struct catacal_detect_ellipse *shape; /* the fits' shape (fit_ellipse_shaped);
	                                               NULL: the pixel aspect */
};

/*
 * Fit the circle of zone z with the pixel aspect `aspect`: the two walks and fits, and the
 * checks. 1 and *out (from *init, its accumulator fields) if kept; item: for the debug hook.
 */
static int ellipse_zone(struct detect_ctx *c, const struct circle_zone *z,
                        const struct catacal_detect_ellipse *init, int item, double aspect,
                        struct catacal_detect_ellipse *out)
{
	const struct catacal_pattern *pat = c->pat;
	const struct catacal_detect_params *p = c->p;
	struct catacal_detect_result *r = c->r;
	struct ws *w = &c->w;
	struct catacal_detect_ellipse e = *init, fit;
	struct circle_walk_spec cw;
	double rh = z->rh, gin = z->gin, gout = z->gout, hin, hout, sin_, sout, wnom, ext, width,
	       dc, mean_r, wang = line_angular_width(pat);
	int n;

	/* zone: the darkest sample within 40 % of the way to the neighbouring circles
	 * (or the disc); the profile reaches beyond it by the circle's nominal half
	 * width (the pattern's width / spacing ratio of the local gap), the blur margin
	 * and the flanks, but not into the disc nor onto the next circle */
	if (gin > rh - r->disc_radius)
		gin = rh - r->disc_radius;
	wnom = pat->line_width_mm / pat->spacing_mm * 0.5 * (gin + gout);
	ext = 0.5 * wnom + catacal__detect_ridge_margin(r) + PROF_BASE + 0.5;
	sin_ = 0.4 * gin;
	sout = 0.4 * gout;
	hin = sin_ + ext;
	/* the profiles may reach into the disc (its edge is modelled), not beyond half
	 * its radius */
	if (hin > rh - 0.5 * r->disc_radius)
		hin = rh - 0.5 * r->disc_radius;
	if (sin_ > hin)
		sin_ = hin;
	hout = sout + ext;
	if (hout > 0.85 * gout)
		hout = 0.85 * gout;
	if (hin > 120.0)
		hin = 120.0;
	if (hout > 120.0)
		hout = 120.0;
	if (sin_ > hin)
		sin_ = hin;
	if (sout > hout)
		sout = hout;
	/* pass 1: the whole zone; algebraic start, then the geometric fit */
	cw.guide = z->guide;
	cw.rguide = rh;
	cw.arc = 2.0;
	cw.hin = hin;
	cw.hout = hout;
	cw.sin_ = sin_;
	cw.sout = sout;
	cw.wang = wang;
	n = circle_walk(c, &cw, &width);
	if (n < 12)
		return 0;
	fit = e;
	if (fit_zone(w, n, z->shape, aspect, p, NULL, &fit)) {
		/* start from the accumulator's circle instead */
		struct catacal_detect_ellipse c0 = e;

		c0.centre[0] = r->centre[0];
		c0.centre[1] = r->centre[1];
		c0.m[0] = 1.0 / (rh * rh);
		c0.m[2] = 1.0 / (rh * rh * aspect * aspect);
		c0.m[1] = 0.0;
		if (fit_zone(w, n, z->shape, aspect, p, &c0, &fit))
			return 0;
	}
	/* pass 2: narrow profiles about the fitted ellipse */
	{
		double s2 = 0.5 * width + 1.0, h = s2 + catacal__detect_ridge_margin(r) + PROF_BASE + 1.0;

		cw.guide = &fit;
		cw.arc = 1.0;
		cw.hin = cw.hout = h;
		cw.sin_ = cw.sout = s2;
		n = circle_walk(c, &cw, &width);
	}
	if (n < 12 || fit_zone(w, n, z->shape, aspect, p, &fit, &fit))
		return 0;
	fit.samples = n;
	fit.coverage = coverage_of(w, n);
	dc = cc_sqrt((fit.centre[0] - r->centre[0]) * (fit.centre[0] - r->centre[0]) +
	             (fit.centre[1] - r->centre[1]) * (fit.centre[1] - r->centre[1]));
	mean_r = cc_sqrt(fit.a * fit.b / (aspect > 1.0 ? aspect : 1.0 / aspect));
	if (fit.inliers < 12 || fit.coverage < 0.1 ||
	    fit.b < 0.8 * fit.a * (aspect < 1.0 ? aspect : 1.0 / aspect) ||
	    dc > 0.15 * rh + 3.0 || mean_r < rh - sin_ - 2.0 || mean_r > rh + sout + 2.0)
		return 0;
	fit.index = -1;
	*out = fit;
	/* the debug hook sees every fit kept (item: the circle's place in the radial list) */
	catacal__detect_debug_fit(c, CATACAL_DETECT_STAGE_ELLIPSES, item, n, w->sxy, w->skeep);
	return 1;
}

/*
 * Fit circle k (its accumulator radius rads[k], the neighbours' in rads[]) with the pixel
 * aspect `aspect`. 1 and *out if kept.
 */
static int ellipse_one(struct detect_ctx *c, int k, const double *rads, int nrads,
                       double aspect, struct catacal_detect_ellipse *out)
{
	struct catacal_detect_result *r = c->r;
	struct circle_zone z;

	z.rh = rads[k];
	z.gout = k > 0 ? rads[k - 1] - z.rh : 0.3 * z.rh;
	z.gin = k + 1 < nrads ? z.rh - rads[k + 1] : z.rh - r->disc_radius;
	z.guide = NULL;
	z.shape = NULL;
	return ellipse_zone(c, &z, &r->circles[k], k, aspect, out);
}

/*
 * The shape the well-covered circles show, as a pixel aspect sqrt(M11 / M22) (their
 * median; circles covered on COVERED_ARC of the turn at least, 2 or more of them), or 0.
 * The roundness prior holds a short arc's shape to the aspect it is fitted with: when the
 * image's circles are stretched (pixels not square and the aspect not given), a short arc
 * (the circle next to the disc) must be fitted with the stretch the others measured.
 */
#define COVERED_ARC 0.7
static double measured_aspect(const struct catacal_detect_result *r, const uint8_t *ok,
                              const struct catacal_detect_ellipse *fits, int n)
{
	float v[CATACAL_DETECT_MAX_CIRCLES];
	int k, m = 0;

	(void)r;
	for (k = 0; k < n; k++)
		if (ok[k] && fits[k].coverage >= COVERED_ARC && fits[k].m[0] > 0.0 &&
		    fits[k].m[2] > 0.0)
			v[m++] = (float)cc_sqrt(fits[k].m[0] / fits[k].m[2]);
	return m >= 2 ? catacal__detect_median(v, m) : 0.0;
}

/* Mean radius of a fitted circle in square pixels (v / aspect), px. */
static double mean_radius(const struct catacal_detect_ellipse *e, double aspect)
{
	return cc_sqrt(e->a * e->b / aspect);
}

/*
 * The circles below the innermost one fitted that the radial accumulator did not give
 * (DESIGN.md 4, "Detection as built"): next to the camera's disc a circle's ring merges
 * with the disc's blurred edge in the accumulator, or its ring, spread by its ellipse's
 * offset from the centre, is too faint to make a mode. The circles' images are nested
 * ellipses whose gaps shrink inwards by a slowly varying ratio q (the match stage
 * requires 0.35 .. 0.85 between neighbours; on the sweep's renders successive ratios
 * differ by a few hundredths): from the three innermost circles, the next one is sought
 * where the ratio puts it, on profiles guided by the innermost ellipse scaled to the
 * predicted radius, with the zone of any other circle (40 % of the gaps each way). It is
 * kept only if it agrees with the others: its gap ratio within EXTEND_Q_TOL of the last
 * one, its centre within 0.5 px + EXTEND_CENTRE px per pixel of gap from the innermost's
 * (the centres drift slowly with the radius: 0.02 px per px of radius on the sweep's
 * renders) and its scatter no larger than CIRCLE_RMS_FACTOR times the median of the
 * circles'. Its fits take the shape of the innermost circle (fit_ellipse_shaped): the
 * arc next to the disc is short, and held round by the prior it missed the stretch of a
 * lens or a tilt (4 % at 320x240: points 0.23 px off, 0.055 px with the shape). Stops at
 * the first circle not found: a circle labelled out of turn would shift the labels of
 * every circle below it (MATCH labels them in order). With two circles only, the next is
 * sought over the whole range of ratios MATCH accepts.
 */
#define EXTEND_Q_TOL 0.15
#define EXTEND_Q_MIN 0.35
#define EXTEND_Q_MAX 0.85
#define EXTEND_CENTRE 0.25
static int extend_inward(struct detect_ctx *c, int kept, double aspect)
{
	const struct catacal_pattern *pat = c->pat;
	struct catacal_detect_result *r = c->r;

	while (kept >= 2 && kept < pat->horizontal_lines && kept < CATACAL_DETECT_MAX_CIRCLES) {
		const struct catacal_detect_ellipse *e1 = &r->circles[kept - 2],
		                                    *e2 = &r->circles[kept - 1];
		struct catacal_detect_ellipse guide = *e2, init, fit;
		struct circle_zone z;
		float v[CATACAL_DETECT_MAX_CIRCLES];
		double r1 = mean_radius(e1, aspect), r2 = mean_radius(e2, aspect), q, rn, f, rf, qn,
		       dc, med, qtol = EXTEND_Q_TOL;
		int k;

		if (kept >= 3) {
			q = (r1 - r2) / (mean_radius(&r->circles[kept - 3], aspect) - r1);
			if (!(q >= EXTEND_Q_MIN && q <= EXTEND_Q_MAX))
				break;
		} else {
			/* two circles: no ratio yet; the whole range the match stage allows */
			q = 0.5 * (EXTEND_Q_MIN + EXTEND_Q_MAX);
			qtol = 0.5 * (EXTEND_Q_MAX - EXTEND_Q_MIN);
		}
		if (!(r1 - r2 > 0.0))
			break;
		rn = r2 - q * (r1 - r2);
		/* the predicted circle must show outside the disc (its zone's outer part) */
		if (rn + 0.4 * (r2 - rn) < r->disc_radius + DISC_CLEARANCE_SIGMAS * r->blur_px)
			break;
		f = r2 / rn;
		guide.m[0] *= f * f;
		guide.m[1] *= f * f;
		guide.m[2] *= f * f;
		catacal__detect_ellipse_axes(&guide);
		memset(&init, 0, sizeof init);
		init.radius_hough = rn;
		init.index = -1;
		z.rh = rn;
		z.gout = r2 - rn;
		z.gin = q * z.gout;
		if (kept == 2) /* the zone spans the ratios EXTEND_Q_MIN .. EXTEND_Q_MAX */
			z.gin = z.gout = qtol * (r1 - r2) / 0.4;
		z.guide = &guide;
		z.shape = e2;
		if (!ellipse_zone(c, &z, &init, kept, aspect, &fit))
			break;
		rf = mean_radius(&fit, aspect);
		qn = (r2 - rf) / (r1 - r2);
		dc = cc_sqrt((fit.centre[0] - e2->centre[0]) * (fit.centre[0] - e2->centre[0]) +
		             (fit.centre[1] - e2->centre[1]) * (fit.centre[1] - e2->centre[1]));
		for (k = 0; k < kept; k++)
			v[k] = (float)r->circles[k].rms_px;
		med = catacal__detect_median(v, kept);
		if (cc_fabs(qn - q) > qtol || dc > 0.5 + EXTEND_CENTRE * (r2 - rf) ||
		    fit.rms_px > CIRCLE_RMS_FACTOR * med)
			break;
		r->circles[kept++] = fit;
	}
	return kept;
}

int catacal__detect_ellipses(struct detect_ctx *c)
{
	const struct catacal_pattern *pat = c->pat;
	const struct catacal_detect_params *p = c->p;
	struct catacal_detect_result *r = c->r;
	struct catacal_detect_ellipse fits[CATACAL_DETECT_MAX_CIRCLES];
	uint8_t ok[CATACAL_DETECT_MAX_CIRCLES];
	int k, kept = 0, n = r->ncircles;
	double rads[CATACAL_DETECT_MAX_CIRCLES], am;

	for (k = 0; k < n; k++)
		rads[k] = r->circles[k].radius_hough;
	r->circles_rejected = 0;
	for (k = 0; k < n; k++)
		ok[k] = (uint8_t)ellipse_one(c, k, rads, n, p->aspect, &fits[k]);
	/* the short arcs again, with the stretch the long ones show, if the prior would not
	 * allow it (DESIGN.md 4) */
	am = measured_aspect(r, ok, fits, n);
	if (am > 0.0 && cc_fabs(am / p->aspect - 1.0) > 0.5 * ELLIPSE_ROUNDNESS)
		for (k = 0; k < n; k++)
			if (!ok[k] || fits[k].coverage < COVERED_ARC)
				ok[k] = (uint8_t)ellipse_one(c, k, rads, n, am, &fits[k]);
	for (k = 0; k < n; k++) {
		if (!ok[k]) {
			r->circles_rejected++;
			continue;
		}
		r->circles[kept] = fits[k];
		kept++;
	}
	/*
	 * Every circle's samples are ridge centroids under the same blur and noise: their
	 * scatter about the fit (rms_px) is of one size, within the spread of contrast and
	 * arc length (a factor 2 or so on the bundled renders). A fit whose scatter is
	 * CIRCLE_RMS_FACTOR times the median of the circles' is not a circle of the pattern
	 * (a bar or a cable whose edge the walk followed for a tenth of a turn): dropped.
	 */
	if (kept >= 3) {
		float v[CATACAL_DETECT_MAX_CIRCLES];
		double med;
		int j = 0;

		for (k = 0; k < kept; k++)
			v[k] = (float)r->circles[k].rms_px;
		med = catacal__detect_median(v, kept);
		for (k = 0; k < kept; k++) {
			if (r->circles[k].rms_px > CIRCLE_RMS_FACTOR * med) {
				r->circles_rejected++;
				continue;
			}
			r->circles[j++] = r->circles[k];
		}
		kept = j;
	}
	kept = extend_inward(c, kept, am > 0.0 ? am : p->aspect);
	r->ncircles = kept;
	r->count[CATACAL_DETECT_STAGE_ELLIPSES] = kept;
	/* issue 15 D10: say so before the points array (sized for the pattern) is too short */
	if (kept > pat->horizontal_lines)
		return fail(r, CATACAL_DETECT_STAGE_ELLIPSES, CATACAL_E_DETECT_PATTERN,
		            "more circles in the image than the pattern's horizontal_lines: is the "
		            "pattern file the one printed?",
		            kept, pat->horizontal_lines);
	if (kept < p->min_circles && n < p->min_circles)
		return fail(r, CATACAL_DETECT_STAGE_ELLIPSES, CATACAL_E_DETECT_FEW_CIRCLES,
		            "fewer modes in the radial accumulator than min_circles, and no circle "
		            "found below them",
		            kept, p->min_circles);
	if (kept < p->min_circles)
		return fail(r, CATACAL_DETECT_STAGE_ELLIPSES, CATACAL_E_DETECT_ELLIPSE_FIT,
		            "the ellipse fits left fewer circles than min_circles", kept,
		            p->min_circles);
	return CATACAL_OK;
}
