/*
 * Stages 3, 4 and 5 of the detector (the paper's section 4): the fuzzy angular
 * accumulator and its modes, a robust fit per radial line, and the centre as the
 * least-squares intersection of the lines.
 */
#include <string.h>

#include "internal.h"
#include "../linalg.h"

/* ---- 3. the fuzzy angular accumulator ----------------------------------------------- */

int catacal__detect_angular(struct detect_ctx *c)
{
	const struct catacal_image *img = c->img;
	const struct catacal_pattern *pat = c->pat;
	const struct catacal_detect_params *p = c->p;
	struct catacal_detect_result *r = c->r;
	struct ws *w = &c->w;
	struct catacal_detect_mode modes[CATACAL_DETECT_MAX_LINES];
	struct catacal_detect_acc acc;
	int x, y, k, cells = p ? p->angular_cells : 0, nm, window, sep, nv, x0, x1, y0, y1;
	double cx, cy, rin, rin2, rmax, rmax2, step, inv, spacing_cells, sigma, floor_h;

	nv = pat->vertical_lines;
	if (nv > CATACAL_DETECT_MAX_LINES)
		return fail(r, CATACAL_DETECT_STAGE_ANGULAR, CATACAL_E_UNSUPPORTED,
		            "the pattern has more vertical lines than CATACAL_DETECT_MAX_LINES", nv,
		            CATACAL_DETECT_MAX_LINES);
	cx = r->centre_init[0];
	cy = r->centre_init[1];
	step = TWO_PI / cells;
	inv = 1.0 / step;
	catacal_detect_acc_init(&acc, cells, 1, 0.0, step, w->ang_vote, NULL);
	/* skip the disc and its blurred edge; stop at the circle inscribed in the image, so
	 * that every direction has the same extent (the image's corners would otherwise add
	 * broad humps of background) */
	rin = 1.1 * r->disc_radius + 2.0;
	rin2 = rin * rin;
	rmax = cx < cy ? cx : cy;
	if (img->width - 1 - cx < rmax)
		rmax = img->width - 1 - cx;
	if (img->height - 1 - cy < rmax)
		rmax = img->height - 1 - cy;
	if (rmax < 3.0 * rin)
		rmax = 3.0 * rin;
	rmax2 = rmax * rmax;
	y0 = (int)(cy - rmax);
	y1 = (int)(cy + rmax) + 1;
	x0 = (int)(cx - rmax);
	x1 = (int)(cx + rmax) + 1;
	y0 = y0 < 0 ? 0 : y0;
	x0 = x0 < 0 ? 0 : x0;
	y1 = y1 > img->height - 1 ? img->height - 1 : y1;
	x1 = x1 > img->width - 1 ? img->width - 1 : x1;
	for (y = y0; y <= y1; y++) {
		const uint8_t *row = img->data + (size_t)y * (size_t)img->stride;
		double dy = y - cy, dy2 = dy * dy;

		for (x = x0; x <= x1; x++) {
			unsigned mu = w->lut[row[x]];
			double dx, t, f, d2;
			int c0, c1;

			if (!mu)
				continue;
			dx = x - cx;
			d2 = dx * dx + dy2;
			if (d2 < rin2 || d2 > rmax2)
				continue;
			t = fast_atan2(dy, dx) * inv;
			c0 = (int)t;
			f = t - c0;
			if (c0 >= cells)
				c0 -= cells;
			c1 = c0 + 1 == cells ? 0 : c0 + 1;
			w->ang_vote[c0] += (1.0 - f) * mu;
			w->ang_vote[c1] += f * mu;
		}
	}
	for (k = 0; k < cells; k++)
		w->ang_vote[k] *= 1.0 / 255.0;

	/* trend: a running median narrower than the line spacing (the paper's section 5) */
	spacing_cells = cells / (double)nv;
	window = odd_at_least_3(p->angular_trend * spacing_cells);
	if (window > cells)
		window = cells | 1;
	catacal_detect_acc_trend(w->ang_vote, cells, 1, window, 0.5, w->ang_trend, w->ang_resid,
	                         w->scratch);
	/* a mode must stand out of the noise (5 robust sigmas) and reach 5 % of the trend:
	 * lines reach 60 .. 100 % of it on the bundled samples, the ripple of a smooth
	 * accumulator (image corners, rings) far less */
	sigma = catacal__detect_resid_sigma(w->ang_resid, cells, w->scratch);
	for (k = 0; k < cells; k++)
		w->scratch[k] = w->ang_trend[k];
	floor_h = 0.05 * catacal__detect_median(w->scratch, cells);
	sep = (int)(0.5 * spacing_cells);
	nm = catacal_detect_acc_modes(w->ang_resid, cells, 1,
	                              5.0 * sigma > floor_h ? 5.0 * sigma : floor_h, sep, modes,
	                              CATACAL_DETECT_MAX_LINES);
	nm = catacal__detect_modes_filter(modes, nm, nv, p->mode_min_height);
	r->nlines = nm;
	for (k = 0; k < nm; k++) {
		struct catacal_detect_line *l = &r->lines[k];

		l->theta_hough = wrap_angle(modes[k].position * step);
		l->strength = modes[k].height;
		l->index = -1;
	}
	r->count[CATACAL_DETECT_STAGE_ANGULAR] = nm;
	catacal__detect_debug_acc(c, CATACAL_DETECT_STAGE_ANGULAR, cells, 0.0, step, w->ang_vote,
	                          w->ang_trend, w->ang_resid);
	if (nm < p->min_lines)
		return fail(r, CATACAL_DETECT_STAGE_ANGULAR, CATACAL_E_DETECT_FEW_LINES,
		            "fewer modes in the angular accumulator than min_lines", nm, p->min_lines);
	return CATACAL_OK;
}

/* ---- 4. robust line fits ------------------------------------------------------------ */

/* A walk along a line: p + r u, r = r0, r0 + step, ... */
struct walk {
	double p[2], u[2]; /* a point of the line and its unit direction */
	double r0, step;   /* first radius and the step, px */
	double e0, e1;     /* how far off the line the ridge may be: e0 + e1 r, px */
	double wang;       /* the line's angular width: it is r * wang wide */
	double sector_half; /* half the sector zone, rad: the profiles stay inside it */
};

/* Where a walk ended. */
struct walk_end {
	double r_stop; /* the last radius inside the image or the band */
	int at_border; /* 1: the walk left the image; 0: it ran past the band */
};

/*
 * Walk along the line k->p + r k->u until the profile leaves the image, one profile across
 * (along n = (-u_y, u_x)) per step. Samples go to w->sxy (their r to w->saux, their width
 * to w->swid). Returns the count.
 */
static int line_walk(const struct detect_ctx *c, const struct walk *k, struct walk_end *end)
{
	const struct catacal_image *img = c->img;
	const struct catacal_detect_result *r = c->r;
	const struct ws *w = &c->w;
	float prof[PROF_MAX];
	double px = k->p[0], py = k->p[1], ux = k->u[0], uy = k->u[1], r0 = k->r0, step = k->step,
	       e0 = k->e0, e1 = k->e1, wang = k->wang, sector_half = k->sector_half;
	double nx = -uy, ny = ux, rr, mc = catacal__detect_min_contrast(c->p, r),
	       margin = catacal__detect_ridge_margin(r), last = -1.0;
	double *r_stop = &end->r_stop;
	int *at_border = &end->at_border;
	int n = 0;
	/* how much wider than printed the line looks so far: a print's line width varies along
	 * the strip, and profiles sized for the nominal width would lose a wide line's flanks
	 * and end it early (its end is the band's outer edge, which labels the circles) */
	double grow = 1.0;

	*r_stop = r0;
	*at_border = 1;
	for (rr = r0;; rr += step) {
		double e = e0 + e1 * rr, half_w = 0.5 * wang * rr * grow, hmax = sector_half * rr, H,
		       qx, qy;
		int np, klo, khi;
		struct ridge rd;

		H = half_w + e + margin + PROF_BASE + 1.0;
		if (H > hmax)
			H = hmax;
		qx = px + rr * ux;
		qy = py + rr * uy;
		if (!inside(img, qx, qy))
			break;
		/* past the band: nothing for a stretch longer than any circle crossing */
		if (last > 0.0 && rr - last > 40.0 + 0.5 * last) {
			*at_border = 0;
			break;
		}
		*r_stop = rr;
		if (H < half_w + margin + PROF_BASE + 0.5)
			continue; /* too near the centre for a clean profile */
		np = 2 * (int)(H / PROF_DS) + 1;
		if (np > PROF_MAX)
			np = PROF_MAX | 1;
		if (!catacal__detect_profile(img, qx, qy, nx, ny, -(np / 2) * PROF_DS, PROF_DS, np,
		                             prof))
			break; /* the profile leaves the image: the line reaches the border here */
		klo = np / 2 - (int)((e + half_w) / PROF_DS + 0.5);
		khi = np / 2 + (int)((e + half_w) / PROF_DS + 0.5);
		if (!catacal__detect_ridge_find(prof, np, -(np / 2) * PROF_DS, PROF_DS, klo, khi, mc,
		                                margin, &rd))
			continue;
		if (n >= w->scap)
			break;
		w->sxy[2 * n] = (float)(qx + rd.pos * nx);
		w->sxy[2 * n + 1] = (float)(qy + rd.pos * ny);
		w->saux[n] = (float)rr;
		w->swid[n] = (float)rd.width;
		last = rr;
		n++;
		if (wang * rr >= 2.0) {
			double q = 1.25 * rd.width / (wang * rr);

			grow = 0.8 * grow + 0.2 * (q > 1.0 ? (q < 2.5 ? q : 2.5) : 1.0);
		}
	}
	return n;
}

/*
 * Median ratio of the measured ridge width to the printed line's image width r * wang,
 * over the inliers where that width is well above the blur (0 if too few): about 1 for a
 * line of the pattern (+-7 % for |Delta_xy| = 2 mm), more for a mast.
 */
static double width_ratio(const struct ws *w, int n, double wang, double blur)
{
	int k, m = 0;

	for (k = 0; k < n; k++) {
		double we = w->saux[k] * wang;

		if (w->skeep[k] && we >= 3.0 && we >= 4.0 * blur)
			w->scratch[m++] = (float)(w->swid[k] / we);
	}
	return m >= 10 ? catacal__detect_median(w->scratch, m) : 0.0;
}

/* Radius below which 95 % of the inliers lie (samples come by increasing radius). */
static double inlier_far(const struct ws *w, int n)
{
	int k, total = 0, seen = 0;

	for (k = 0; k < n; k++)
		total += w->skeep[k];
	for (k = n - 1; k >= 0; k--)
		if (w->skeep[k] && ++seen > total / 20)
			return w->saux[k];
	return 0.0;
}

/* Outermost radius of the contiguous run of inliers from the inside (gaps up to the
 * crossing of a wide circle are bridged). */
static void inlier_extent(const struct ws *w, int n, double *rmin, double *rmax)
{
	int k;
	double last = -1.0;

	*rmin = -1.0;
	*rmax = -1.0;
	for (k = 0; k < n; k++) {
		double rr = w->saux[k];

		if (!w->skeep[k])
			continue;
		if (last >= 0.0 && rr - last > 12.0 + 0.2 * last)
			break;
		if (*rmin < 0.0)
			*rmin = rr;
		last = rr;
	}
	*rmax = last;
}

static void line_from_fit(struct catacal_detect_line *l, const struct catacal_detect_linefit *f,
                          double cx, double cy, double ux_hint, double uy_hint)
{
	double t;

	l->dir[0] = f->n[1];
	l->dir[1] = -f->n[0];
	if (l->dir[0] * ux_hint + l->dir[1] * uy_hint < 0.0) {
		l->dir[0] = -l->dir[0];
		l->dir[1] = -l->dir[1];
	}
	/* the point of the line nearest to (cx, cy) */
	t = (cx - f->n[0] * f->d) * l->dir[0] + (cy - f->n[1] * f->d) * l->dir[1];
	l->point[0] = f->n[0] * f->d + t * l->dir[0];
	l->point[1] = f->n[1] * f->d + t * l->dir[1];
	l->azimuth = wrap_angle(atan2(l->dir[1], l->dir[0]));
	l->rms_px = f->rms;
	l->inliers = f->inliers;
}

/* Fewest inliers per px of a line's visible length (one sample per px). */
#define LINE_MIN_SEEN 0.33
/* Widest a line may look, relative to the typical line's width (at least the printed). */
#define LINE_MAX_WIDTH_RATIO 1.4

int catacal__detect_lines(struct detect_ctx *c)
{
	const struct catacal_pattern *pat = c->pat;
	const struct catacal_detect_params *p = c->p;
	struct catacal_detect_result *r = c->r;
	struct ws *w = &c->w;
	int k, kept = 0, nv;
	double cx, cy, wang, spacing, sector_half, r0, ends[CATACAL_DETECT_MAX_LINES],
	       far[CATACAL_DETECT_MAX_LINES], stop[CATACAL_DETECT_MAX_LINES],
	       wide[CATACAL_DETECT_MAX_LINES];
	int nends = 0;

	nv = pat->vertical_lines;
	cx = r->centre_init[0];
	cy = r->centre_init[1];
	wang = line_angular_width(pat);
	spacing = TWO_PI / nv;
	sector_half = p->sector * 0.5 * spacing;
	r0 = r->disc_radius + 2.0;
	r->lines_rejected = 0;
	for (k = 0; k < r->nlines; k++) {
		struct catacal_detect_line l = r->lines[k];
		struct catacal_detect_linefit init, fit;
		double ux = cos(l.theta_hough), uy = sin(l.theta_hough), rstop, rmin, rmax, off;
		struct walk wk;
		struct walk_end end;
		int n, border;

		/* pass 1: around the accumulator's line through the initial centre; the
		 * angle is known to a cell, the centre to a pixel or two */
		wk.p[0] = cx;
		wk.p[1] = cy;
		wk.u[0] = ux;
		wk.u[1] = uy;
		wk.r0 = r0;
		wk.step = 2.0;
		wk.e0 = 2.0;
		wk.e1 = 1.5 * TWO_PI / p->angular_cells;
		wk.wang = wang;
		wk.sector_half = sector_half;
		n = line_walk(c, &wk, &end);
		init.n[0] = -uy;
		init.n[1] = ux;
		init.d = init.n[0] * cx + init.n[1] * cy;
		if (n < 8 || catacal_detect_fit_line(w->sxy, n, &init, p->talwar_cutoff, w->scratch,
		                                     &fit, w->skeep)) {
			r->lines_rejected++;
			continue;
		}
		line_from_fit(&l, &fit, cx, cy, ux, uy);
		/* pass 2: narrow profiles around the fitted line */
		wk.p[0] = l.point[0];
		wk.p[1] = l.point[1];
		wk.u[0] = l.dir[0];
		wk.u[1] = l.dir[1];
		wk.step = 1.0;
		wk.e0 = 1.0;
		wk.e1 = 0.0;
		n = line_walk(c, &wk, &end);
		rstop = end.r_stop;
		border = end.at_border;
		init = fit;
		if (n < 8 || catacal_detect_fit_line(w->sxy, n, &init, p->talwar_cutoff, w->scratch,
		                                     &fit, w->skeep)) {
			r->lines_rejected++;
			continue;
		}
		line_from_fit(&l, &fit, cx, cy, l.dir[0], l.dir[1]);
		l.samples = n;
		inlier_extent(w, n, &rmin, &rmax);
		/* a line of the pattern passes through the disc's centre, and is as wide as
		 * printed: a mast a little wider than a line is not one */
		off = cc_fabs(fit.n[0] * cx + fit.n[1] * cy - fit.d);
		if (fit.inliers < 12 || rmax < 0.0 || off > 3.0 + 0.1 * r->disc_radius) {
			r->lines_rejected++;
			continue;
		}
		wide[kept] = width_ratio(w, n, wang, r->blur_px);
		l.r_min = rmin;
		l.r_max = rmax;
		/* the line's end is seen unless the image border comes right after it */
		l.clipped = border && rstop - rmax < 4.0 + 2.0 * r->blur_px;
		far[kept] = inlier_far(w, n);
		stop[kept] = rstop;
		r->lines[kept] = l;
		catacal__detect_debug_fit(c, CATACAL_DETECT_STAGE_LINES, kept, n, w->sxy, w->skeep);
		kept++;
	}
	/* as wide as printed: the print's width varies along a strip and from strip to strip,
	 * so a line is compared with the typical line found (the median ratio, at least 1); a
	 * sector occluder (a mast) is wider than that */
	{
		float ratios[CATACAL_DETECT_MAX_LINES];
		double typical = 1.0;
		int m = 0, nr = 0;

		for (k = 0; k < kept; k++)
			if (wide[k] > 0.0)
				ratios[nr++] = (float)wide[k];
		if (nr >= 3 && catacal__detect_median(ratios, nr) > typical)
			typical = catacal__detect_median(ratios, nr);
		for (k = 0; k < kept; k++) {
			if (wide[k] > LINE_MAX_WIDTH_RATIO * typical) {
				r->lines_rejected++;
				continue;
			}
			r->lines[m] = r->lines[k];
			far[m] = far[k];
			stop[m] = stop[k];
			m++;
		}
		kept = m;
	}
	r->nlines = kept;
	/* by increasing azimuth */
	for (k = 1; k < kept; k++) {
		struct catacal_detect_line v = r->lines[k];
		double fv = far[k], sv = stop[k];
		int j;

		for (j = k - 1; j >= 0 && r->lines[j].azimuth > v.azimuth; j--) {
			r->lines[j + 1] = r->lines[j];
			far[j + 1] = far[j];
			stop[j + 1] = stop[j];
		}
		r->lines[j + 1] = v;
		far[j + 1] = fv;
		stop[j + 1] = sv;
	}
	/* the printed band ends where the lines end (those whose end is in the image) */
	for (k = 0; k < kept; k++)
		if (!r->lines[k].clipped)
			ends[nends++] = r->lines[k].r_max;
	r->band_outer_px = 0.0;
	if (nends > 0) {
		int i, j;

		for (i = 1; i < nends; i++) {
			double v = ends[i];

			for (j = i - 1; j >= 0 && ends[j] > v; j--)
				ends[j + 1] = ends[j];
			ends[j + 1] = v;
		}
		r->band_outer_px = ends[nends / 2];
		/* what runs on far beyond the band is not a line of the pattern: an occluder
		 * (a mast) as narrow as a line looks like one, but reaches the rim; one a little
		 * wider than a line passes for one only near the disc, where the blur margins
		 * dominate: a line is seen over at least a third of its visible length */
		if (nends >= 3) {
			int m = 0;

			for (k = 0; k < kept; k++) {
				double vis = (stop[k] < r->band_outer_px ? stop[k] : r->band_outer_px) - r0;

				if (far[k] > 1.15 * r->band_outer_px + 5.0 ||
				    r->lines[k].inliers < LINE_MIN_SEEN * vis) {
					r->lines_rejected++;
					continue;
				}
				r->lines[m++] = r->lines[k];
			}
			kept = m;
			r->nlines = kept;
		}
	}
	r->count[CATACAL_DETECT_STAGE_LINES] = kept;
	if (kept < p->min_lines)
		return fail(r, CATACAL_DETECT_STAGE_LINES, CATACAL_E_DETECT_LINE_FIT,
		            "the robust fits left fewer lines than min_lines", kept, p->min_lines);
	if (kept > nv) {
		/* more lines than printed: a seam gap in the strip (the glass behind it is dark),
		 * an occluder as narrow as a line. Keep those on the pattern's lattice of
		 * azimuths, which one irregular spacing (the seam's, up to 0.3 cell) leaves */
		int idx[CATACAL_DETECT_MAX_LINES], na = kept;

		for (k = 0; k < kept; k++)
			idx[k] = k;
		if (catacal__detect_lattice(r, nv, p->min_lines, idx, &na) == CATACAL_OK &&
		    na <= nv) {
			for (k = 0; k < na; k++)
				r->lines[k] = r->lines[idx[k]];
			kept = na;
			r->nlines = kept;
			r->count[CATACAL_DETECT_STAGE_LINES] = kept;
		}
		if (kept > nv)
			return fail(r, CATACAL_DETECT_STAGE_LINES, CATACAL_E_DETECT_LINE_COUNT,
			            "more radial lines than the pattern's vertical_lines, even on its "
			            "lattice of azimuths",
			            kept, nv);
	}
	return CATACAL_OK;
}

/* ---- 5. centre refinement ----------------------------------------------------------- */

/*
 * Where the lines meet. The lines of an ideal camera meet in the image of the mirror axis;
 * three things make real ones miss it (DESIGN.md 4):
 *  - a helical or slanted wrap turns every printed line by the same small angle: each
 *    image line then passes the centre at the same signed distance delta (a swirl; 2 px at
 *    1280x960 for a wrap rising 2.3 mm per turn). The centre of the swirl is where the
 *    lines would meet without it;
 *  - a tilted mirror or an off-axis pinhole (a non-central camera) moves each line by a
 *    small amount that varies with its azimuth (0.1 .. 0.2 px for 1.5 deg or 0.5 mm at
 *    640x480);
 *  - the noise of each line's fit, which its samples give: sd_j = rms_j / sqrt(n_j) times
 *    the lever arm from the middle of its samples to the centre.
 * So the centre c and delta solve, by least squares, n_j . (c - p_j) = delta for every
 * line (n_j the left normal of its outward direction, p_j a point of it); delta is left
 * out (0) when the lines cover too little of the circle to tell it from the centre. A
 * line whose residual exceeds 4 robust sigmas of the residuals, 4 sd_j of its own noise
 * and half a pixel is not a line of the pattern (a mast, a cable): dropped, and the
 * solution recomputed.
 */

/* Standard deviation of line l's distance to a point at radius 0 (its fit's noise), px. */
static double line_offset_sd(const struct catacal_detect_line *l)
{
	double len = l->r_max - l->r_min, mid = 0.5 * (l->r_max + l->r_min), n = l->inliers;

	if (!(len > 1.0) || n < 2.0)
		return l->rms_px;
	/* the intercept's variance at distance mid from the samples' centroid, samples
	 * spread evenly over len: sigma^2 / n (1 + 12 mid^2 / len^2) */
	return l->rms_px / cc_sqrt(n) * cc_sqrt(1.0 + 12.0 * mid * mid / (len * len));
}

/*
 * Least squares over the lines with use[k]: the centre c and, if swirl, the common signed
 * distance *delta (else 0). Returns -1 when the lines do not determine the centre (too few
 * or nearly parallel); *swirl_ok says whether delta could be told from the centre.
 */
static int centre_solve(const struct catacal_detect_result *r, const uint8_t *use, int swirl,
                        double c[2], double *delta, int *swirl_ok)
{
	double ata[9] = {0}, atb[3] = {0}, a2[4], b2[2], det, sn[2] = {0.0, 0.0};
	int k, n = 0;

	for (k = 0; k < r->nlines; k++) {
		const struct catacal_detect_line *l = &r->lines[k];
		double row[3] = {-l->dir[1], l->dir[0], -1.0};

		if (!use[k])
			continue;
		catacal__la_accumulate(ata, atb, row, row[0] * l->point[0] + row[1] * l->point[1],
		                      1.0, 3);
		sn[0] += row[0];
		sn[1] += row[1];
		n++;
	}
	det = ata[0] * ata[4] - ata[1] * ata[3];
	if (n < 2 || !(det > 1e-6 * n * n))
		return -1;
	/* delta is told from the centre if it costs less than 4x its variance with the lines
	 * evenly around: Schur complement n - sn^T (N^T N)^-1 sn >= n / 4 */
	*swirl_ok = 0;
	if (swirl && n >= 4) {
		double q = (ata[4] * sn[0] * sn[0] - 2.0 * ata[1] * sn[0] * sn[1] +
		            ata[0] * sn[1] * sn[1]) / det;

		*swirl_ok = n - q >= 0.25 * n;
	}
	if (*swirl_ok) {
		double a3[9], b3[3];

		memcpy(a3, ata, sizeof a3);
		memcpy(b3, atb, sizeof b3);
		if (catacal__la_solve(a3, 3, b3) == 0 && cc_isfinite(b3[0]) && cc_isfinite(b3[1]) &&
		    cc_isfinite(b3[2])) {
			c[0] = b3[0];
			c[1] = b3[1];
			*delta = b3[2];
			return 0;
		}
		*swirl_ok = 0;
	}
	a2[0] = ata[0];
	a2[1] = ata[1];
	a2[2] = ata[3];
	a2[3] = ata[4];
	b2[0] = atb[0];
	b2[1] = atb[1];
	c[0] = (a2[3] * b2[0] - a2[1] * b2[1]) / det;
	c[1] = (a2[0] * b2[1] - a2[2] * b2[0]) / det;
	*delta = 0.0;
	return 0;
}

/* Signed distance of line l to c (positive: c left of the outward direction), px. */
static double line_signed_dist(const struct catacal_detect_line *l, const double c[2])
{
	return -l->dir[1] * (c[0] - l->point[0]) + l->dir[0] * (c[1] - l->point[1]);
}

int catacal__detect_centre(struct detect_ctx *ctx)
{
	const struct catacal_detect_params *p = ctx->p;
	struct catacal_detect_result *r = ctx->r;
	uint8_t use[CATACAL_DETECT_MAX_LINES];
	double c[2] = {0.0, 0.0}, res[CATACAL_DETECT_MAX_LINES], sd[CATACAL_DETECT_MAX_LINES],
	       delta = 0.0, ss = 0.0;
	int k, it, m, swirl_ok = 0;

	for (k = 0; k < r->nlines; k++) {
		use[k] = 1;
		sd[k] = line_offset_sd(&r->lines[k]);
	}
	for (it = 0; it < 8; it++) {
		float sorted[CATACAL_DETECT_MAX_LINES];
		double sc;
		int changed = 0;

		m = 0;
		for (k = 0; k < r->nlines; k++)
			m += use[k];
		if (m < p->min_lines ||
		    centre_solve(r, use, 1, c, &delta, &swirl_ok))
			return fail(r, CATACAL_DETECT_STAGE_CENTRE, CATACAL_E_DETECT_CENTRE,
			            "the lines are too few or too close to parallel to meet in a point",
			            m, p->min_lines);
		m = 0;
		for (k = 0; k < r->nlines; k++) {
			res[k] = line_signed_dist(&r->lines[k], c) - delta;
			if (use[k])
				sorted[m++] = (float)cc_fabs(res[k]);
		}
		sc = 4.0 * 1.4826 * catacal__detect_median(sorted, m);
		for (k = 0; k < r->nlines; k++) {
			double lim = sc > 4.0 * sd[k] ? sc : 4.0 * sd[k];
			uint8_t u = cc_fabs(res[k]) <= (lim > 0.5 ? lim : 0.5);

			changed |= u != use[k];
			use[k] = u;
		}
		if (!changed)
			break;
	}
	/* drop the lines that do not pass through the centre */
	m = 0;
	ss = 0.0;
	for (k = 0; k < r->nlines; k++) {
		if (!use[k]) {
			r->lines_rejected++;
			continue;
		}
		ss += res[k] * res[k];
		r->lines[m++] = r->lines[k];
	}
	r->nlines = m;
	r->centre[0] = c[0];
	r->centre[1] = c[1];
	r->centre_rms_px = m > 0 ? cc_sqrt(ss / m) : 0.0;
	r->count[CATACAL_DETECT_STAGE_CENTRE] = m;
	if (m < p->min_lines)
		return fail(r, CATACAL_DETECT_STAGE_CENTRE, CATACAL_E_DETECT_CENTRE,
		            "fewer than min_lines lines pass through a common point", m, p->min_lines);
	if (r->centre_rms_px > 1.5 ||
	    cc_sqrt((c[0] - r->centre_init[0]) * (c[0] - r->centre_init[0]) +
	            (c[1] - r->centre_init[1]) * (c[1] - r->centre_init[1])) > r->disc_radius)
		return fail(r, CATACAL_DETECT_STAGE_CENTRE, CATACAL_E_DETECT_CENTRE,
		            "the lines meet farther than 1.5 px RMS from a point, or outside the disc",
		            m, p->min_lines);
	/* extents and azimuths about the refined centre */
	for (k = 0; k < m; k++) {
		struct catacal_detect_line *l = &r->lines[k];
		double t = (c[0] - l->point[0]) * l->dir[0] + (c[1] - l->point[1]) * l->dir[1];

		l->point[0] += t * l->dir[0];
		l->point[1] += t * l->dir[1];
	}
	return CATACAL_OK;
}
