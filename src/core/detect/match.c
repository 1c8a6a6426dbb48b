/*
 * Stages 8 and 9 of the detector (the paper's section 4): the intersections of every line
 * with every ellipse, each checked locally, and the labels (lines in azimuth order, the
 * largest circle the top one), the band-centre correction (band.c) and the final points.
 */
#include <string.h>

#include "internal.h"
#include "../linalg.h"

/* ---- 8. intersections --------------------------------------------------------------- */

/* One radial probe of a circle at azimuth phi: the ridge within `tol` of the ellipse. */
static int probe_circle(const struct catacal_image *img, const struct catacal_detect_result *r,
                        const struct catacal_detect_ellipse *e, double phi, double hw,
                        double mc, double tol)
{
	float prof[PROF_MAX], tmp[PROF_MAX];
	double ux = cos(phi), uy = sin(phi), rc, h, margin = catacal__detect_ridge_margin(r);
	int np;
	struct ridge rd;
	struct disc_edge de;

	rc = catacal__detect_ray_to_ellipse(e, r->centre[0], r->centre[1], ux, uy);
	if (rc < 0.0)
		return 0;
	h = hw + tol + margin + PROF_BASE + 1.0;
	np = (int)(2.0 * h / PROF_DS) + 1;
	if (np > PROF_MAX)
		return 0;
	/* near the disc, its blurred edge is modelled and taken out (profile.c) */
	if (!catacal__detect_profile_radial(img, r, r->centre[0], r->centre[1], ux, uy, rc - h, np,
	                                    prof, &de))
		return 0;
	if (!catacal__detect_ridge_find_disc(prof, np, rc - h, PROF_DS,
	                                     (int)((h - hw - tol) / PROF_DS),
	                                     (int)((h + hw + tol) / PROF_DS + 0.999), mc, margin, &de,
	                                     tmp, &rd))
		return 0;
	return cc_fabs(rd.pos - rc) <= tol;
}

/* One perpendicular probe of a line at distance rr from the centre. */
static int probe_line(const struct catacal_image *img, const struct catacal_detect_result *r,
                      const struct catacal_detect_line *l, double rr, double hw, double mc,
                      double tol)
{
	float prof[PROF_MAX];
	double qx = l->point[0] + rr * l->dir[0], qy = l->point[1] + rr * l->dir[1], nx = -l->dir[1],
	       ny = l->dir[0], h, margin = catacal__detect_ridge_margin(r);
	int np;
	struct ridge rd;

	h = hw + tol + margin + PROF_BASE + 1.0;
	np = (int)(2.0 * h / PROF_DS) + 1;
	if (np > PROF_MAX)
		return 0;
	if (!catacal__detect_profile(img, qx, qy, nx, ny, -h, PROF_DS, np, prof))
		return 0;
	if (!catacal__detect_ridge_find(prof, np, -h, PROF_DS, (int)((h - hw - tol) / PROF_DS),
	                                (int)((h + hw + tol) / PROF_DS + 0.999), mc, margin, &rd))
		return 0;
	return cc_fabs(rd.pos) <= tol;
}

/*
 * Is the junction of line l and circle e seen? Two probes of the circle on each side of
 * the line (just beyond the line's width and blur), two of the line on each side of the
 * circle; on each side, one of the two must find its ridge within JUNCTION_TOL of the
 * fitted curve (an occluder or the image's end on one side fails both there; a single
 * probe that noise or JPEG blocks throw off does not drop the point).
 */
#define JUNCTION_TOL 0.5

static int junction_supported(const struct catacal_image *img, const struct catacal_pattern *pat,
                              const struct catacal_detect_params *p,
                              const struct catacal_detect_result *r,
                              const struct catacal_detect_line *l,
                              const struct catacal_detect_ellipse *e, const double px[2])
{
	double rho = cc_sqrt((px[0] - r->centre[0]) * (px[0] - r->centre[0]) +
	                     (px[1] - r->centre[1]) * (px[1] - r->centre[1])),
	       phi = wrap_angle(atan2(px[1] - r->centre[1], px[0] - r->centre[0])),
	       margin = catacal__detect_ridge_margin(r), lw = 0.5 * line_angular_width(pat) * rho,
	       mc = catacal__detect_min_contrast(p, r), cw, side;
	int s, k;

	/* circle's nominal half width: the width / spacing ratio of its local scale */
	cw = 0.5 * pat->line_width_mm / pat->spacing_mm * 0.3 * rho + 0.5;
	for (s = -1; s <= 1; s += 2) {
		int circle_seen = 0, line_seen = 0, line_tried = 0;

		for (k = 1; k <= 2; k++) {
			side = lw + margin + PROF_BASE + 1.0 + 1.5 * k;
			circle_seen |= probe_circle(img, r, e, phi + s * side / rho, cw, mc, JUNCTION_TOL);
			side = cw + margin + PROF_BASE + 1.0 + 1.5 * k;
			/* inside the innermost circle the disc may leave no room: then the outer
			 * side alone vouches for the line */
			if (s < 0 && rho - side < r->disc_radius + margin + 2.0)
				continue;
			line_tried = 1;
			line_seen |= probe_line(img, r, l, rho + s * side,
			                        0.5 * line_angular_width(pat) * (rho + s * side) + 0.5, mc,
			                        JUNCTION_TOL);
		}
		if (!circle_seen || (line_tried && !line_seen))
			return 0;
	}
	return 1;
}

int catacal__detect_intersect(struct detect_ctx *c)
{
	const struct catacal_image *img = c->img;
	const struct catacal_pattern *pat = c->pat;
	const struct catacal_detect_params *p = c->p;
	struct catacal_detect_result *r = c->r;
	struct catacal_point *points = c->points;
	int max_points = c->max_points;
	int i, j, n = 0;

	if (!points || max_points < r->nlines * r->ncircles)
		return fail(r, CATACAL_DETECT_STAGE_INTERSECT, CATACAL_E_BUFFER,
		            "the points array is shorter than lines x circles", max_points,
		            r->nlines * r->ncircles);
	r->points_unsupported = 0;
	for (j = 0; j < r->nlines; j++)
		for (i = 0; i < r->ncircles; i++) {
			struct catacal_point *q = &points[n];

			q->line = j;
			q->circle = i;
			q->pw[0] = q->pw[1] = q->pw[2] = 0.0;
			if (catacal_detect_intersect_line_ellipse(&r->lines[j], &r->circles[i],
			                                          r->centre, q->px))
				return fail(r, CATACAL_DETECT_STAGE_INTERSECT, CATACAL_E_DETECT_INTERSECT,
				            "a fitted line does not cross a fitted ellipse", j, i);
			if (!junction_supported(img, pat, p, r, &r->lines[j], &r->circles[i], q->px)) {
				r->points_unsupported++;
				continue;
			}
			n++;
		}
	r->npoints = n;
	r->count[CATACAL_DETECT_STAGE_INTERSECT] = n;
	return CATACAL_OK;
}

/* ---- 9. matching -------------------------------------------------------------------- */

/* The azimuth gap from line idx[a] to line idx[b] (positions modulo n, b after a), in
 * spacings. */
static double gap_spacings(const struct catacal_detect_result *r, const int *idx, int n, int a,
                           int b, double spacing)
{
	double g;

	a = ((a % n) + n) % n;
	b = ((b % n) + n) % n;
	g = r->lines[idx[b]].azimuth - r->lines[idx[a]].azimuth;
	if (g <= 0.0)
		g += TWO_PI;
	return g / spacing;
}

/* Is that gap a whole number (>= 1) of spacings, to 0.3 spacing? */
static int gap_whole(const struct catacal_detect_result *r, const int *idx, int n, int a, int b,
                     double spacing)
{
	double g = gap_spacings(r, idx, n, a, b, spacing);
	int ng = (int)cc_floor(g + 0.5);

	return ng >= 1 && cc_fabs(g - ng) <= 0.3;
}

/*
 * Lines: in azimuth order, the gaps are whole multiples of the spacing (occluded lines
 * leave gaps of 2, 3 ... spacings). A line off that lattice (an occluder that passed for a
 * line) makes a gap that is not: of its two ends, drop the one whose removal leaves whole
 * gaps, the stronger mode if both do. Dropped lines stay in r->lines (index -1) until the
 * points are relabelled.
 *
 * One gap alone off the lattice, that no drop mends, is the strip's seam (a gap or an
 * overlap where its ends meet, hand-wrapped: any fraction of a cell; the other cells then
 * shrink or grow a little, which the 0.3 allows). It is kept, and counts as the nearest
 * whole number of spacings: the lines go round once, so the gaps add up to vertical_lines
 * spacings exactly, and match_lines()' sum check refuses a seam counted wrong (with every
 * other gap within 0.3 of whole, one seam miscounted by a spacing cannot add up).
 */
int catacal__detect_lattice(struct catacal_detect_result *r, int nv, int min_lines, int *idx,
                            int *n)
{
	int k, na = *n;
	double spacing = TWO_PI / nv;

	for (;;) {
		int bad = -1, cand[2], ok[2], e, drop;

		for (k = 0; k < na && bad < 0; k++)
			if (!gap_whole(r, idx, na, k, k + 1, spacing))
				bad = k;
		if (bad < 0)
			break;
		if (na <= min_lines)
			return fail(r, CATACAL_DETECT_STAGE_MATCH, CATACAL_E_DETECT_MATCH,
			            "the gap between two neighbouring lines is not a whole number of "
			            "line spacings",
			            idx[bad], nv);
		cand[0] = bad;
		cand[1] = (bad + 1) % na;
		for (e = 0; e < 2; e++) {
			int prev = cand[e] - 1, next = cand[e] + 1;

			ok[e] = gap_whole(r, idx, na, prev, next, spacing) &&
			        gap_whole(r, idx, na, prev - 1, prev, spacing) &&
			        gap_whole(r, idx, na, next, next + 1, spacing);
		}
		if (!ok[0] && !ok[1]) {
			/* the strip's seam: its one gap is off the lattice, the others whole */
			int nbad = 0;

			for (k = 0; k < na; k++)
				nbad += !gap_whole(r, idx, na, k, k + 1, spacing);
			if (nbad == 1 && gap_spacings(r, idx, na, bad, bad + 1, spacing) >= 0.5)
				break;
			return fail(r, CATACAL_DETECT_STAGE_MATCH, CATACAL_E_DETECT_MATCH,
			            "the gap between two neighbouring lines is not a whole number of "
			            "line spacings",
			            idx[bad], nv);
		}
		drop = ok[0] && ok[1] ? (r->lines[idx[cand[0]]].strength >
		                                 r->lines[idx[cand[1]]].strength
		                             ? cand[0]
		                             : cand[1])
		                      : ok[0] ? cand[0] : cand[1];
		for (k = drop; k + 1 < na; k++)
			idx[k] = idx[k + 1];
		na--;
		r->lines_rejected++;
	}
	*n = na;
	return CATACAL_OK;
}

static int match_lines(struct detect_ctx *c)
{
	struct catacal_detect_result *r = c->r;
	int k, nv = c->pat->vertical_lines, sum = 0, na, rc, idx[CATACAL_DETECT_MAX_LINES];
	double spacing = TWO_PI / nv;

	for (k = 0; k < r->nlines; k++) {
		idx[k] = k;
		r->lines[k].index = -1;
	}
	na = r->nlines;
	/* the typical gap between neighbours is a whole number of spacings, or the image shows
	 * another pattern (a 12-line cylinder read with a 17-line file: 1.42 spacings) */
	if (na >= 3) {
		float gaps[CATACAL_DETECT_MAX_LINES];
		double med;

		for (k = 0; k < na; k++) {
			double g = (k + 1 < na ? r->lines[k + 1].azimuth : r->lines[0].azimuth + TWO_PI) -
			           r->lines[k].azimuth;

			gaps[k] = (float)(g / spacing);
		}
		med = catacal__detect_median(gaps, na);
		if (cc_fabs(med - cc_floor(med + 0.5)) > 0.3 || med < 0.7)
			return fail(r, CATACAL_DETECT_STAGE_MATCH, CATACAL_E_DETECT_PATTERN,
			            "the lines are not spaced as the pattern's vertical_lines says (found: "
			            "the typical gap in hundredths of a spacing)",
			            (int)(100.0 * med + 0.5), nv);
	}
	rc = catacal__detect_lattice(r, nv, c->p->min_lines, idx, &na);
	if (rc)
		return rc;
	r->lines[idx[0]].index = 0;
	for (k = 0; k < na; k++) {
		double a = r->lines[idx[k]].azimuth,
		       b = k + 1 < na ? r->lines[idx[k + 1]].azimuth : r->lines[idx[0]].azimuth + TWO_PI;
		int ng = (int)cc_floor((b - a) / spacing + 0.5);

		sum += ng;
		if (k + 1 < na)
			r->lines[idx[k + 1]].index = r->lines[idx[k]].index + ng;
	}
	if (sum != nv)
		return fail(r, CATACAL_DETECT_STAGE_MATCH, CATACAL_E_DETECT_LINE_COUNT,
		            "the gaps between the lines do not add up to the pattern's vertical_lines",
		            sum, nv);
	r->line_shift = 0;
	return CATACAL_OK;
}

/*
 * How far beyond the largest circle the band's outer edge may lie, in units of the gap d0
 * between the two largest circles, for the largest to be the top one. Image gaps between
 * successive circles grow outwards by a factor g per spacing (g = d0 / d1, measured from
 * the three largest circles); with the radius growing as g^z between circles (z in
 * spacings), the edge lies (g^mu - 1) g / (g - 1) d0 beyond a present top circle (mu =
 * margin / spacing) and (g^(1 + mu) - 1) g / (g - 1) d0 beyond circle 1 when the top one is
 * missing. The limit is the geometric mean of the two. With two circles only, g = 1.9 (the
 * steepest of the bundled cameras; the old fixed rule 0.6 + 1.9 mu).
 */
static double top_gap_limit(const struct catacal_detect_result *r, double mu)
{
	double g = 1.9, present, missing;

	if (r->ncircles >= 3) {
		double r0 = cc_sqrt(r->circles[0].a * r->circles[0].b),
		       r1 = cc_sqrt(r->circles[1].a * r->circles[1].b),
		       r2 = cc_sqrt(r->circles[2].a * r->circles[2].b);

		if (r1 - r2 > 0.0)
			g = (r0 - r1) / (r1 - r2);
		/* the order check below rejects g outside 1 / 0.85 .. 1 / 0.35 */
		g = g < 1.15 ? 1.15 : g > 3.0 ? 3.0 : g;
	}
	present = (exp(mu * log(g)) - 1.0) * g / (g - 1.0);
	missing = (exp((1.0 + mu) * log(g)) - 1.0) * g / (g - 1.0);
	return cc_sqrt(present * missing);
}

/*
 * The band's outer edge again, now that the circles are known: a line whose seen part
 * stops on the largest circle (within the ring's nominal half width and the blur) did not
 * end there — it was cut (the border right after a wide circle) — unless the pattern has
 * no margin. Such ends are left out; 0 if none is left.
 */
static double band_outer_again(const struct detect_ctx *c)
{
	const struct catacal_pattern *pat = c->pat;
	const struct catacal_detect_result *r = c->r;
	double ends[CATACAL_DETECT_MAX_LINES], r0, half;
	int k, i, j, n = 0;

	if (r->ncircles < 2 || pat->margin_mm < 0.2 * pat->spacing_mm)
		return r->band_outer_px;
	r0 = cc_sqrt(r->circles[0].a * r->circles[0].b);
	half = 0.5 * pat->line_width_mm / pat->spacing_mm *
	               (r0 - cc_sqrt(r->circles[1].a * r->circles[1].b)) +
	       catacal__detect_ridge_margin(r) + 2.0;
	for (k = 0; k < r->nlines; k++)
		if (!r->lines[k].clipped && r->lines[k].index >= 0 &&
		    cc_fabs(r->lines[k].r_max - r0) > half)
			ends[n++] = r->lines[k].r_max;
	for (i = 1; i < n; i++) {
		double v = ends[i];

		for (j = i - 1; j >= 0 && ends[j] > v; j--)
			ends[j + 1] = ends[j];
		ends[j + 1] = v;
	}
	return n > 0 ? ends[n / 2] : 0.0;
}

/*
 * Is the image just beyond where the lines end as dark as their ink? Then they end at the
 * mirror's rim (the dark mount beyond it) or at a black background, and their end says
 * nothing about the top circle: when the rim cuts the band, a missing top circle leaves
 * the gap a present one would.
 *
 * Read at each line's own end, so that nothing is assumed about where the band's edge lies
 * between the lines (an ellipse off the centre, a helical wrap, a rim that is not
 * concentric): a profile across the line END_OFF inside its seen end gives the ink (the
 * ridge's darkest level) and the paper (its flanks), a profile as wide on its continuation
 * END_OFF beyond gives what lies there (its median). Each line says how far beyond lies
 * from the ink towards the paper, (beyond - ink) / (paper - ink): a ratio, so a one-sided
 * light that scales the three alike does not change it. "As dark as the ink" = the median
 * over the lines is within a tenth of the way. Lines cut by the image border say nothing,
 * nor those whose continuation is read on a circle (within its nominal half width and the
 * offset: the line stopped at a wide top circle just before the border).
 */
static int beyond_is_dark(const struct detect_ctx *c)
{
	const struct catacal_pattern *pat = c->pat;
	const struct catacal_detect_result *r = c->r;
	double margin = catacal__detect_ridge_margin(r), off = 2.0 * margin + 2.0,
	       mc = catacal__detect_min_contrast(c->p, r), wang = line_angular_width(pat);
	float v[CATACAL_DETECT_MAX_LINES], prof[PROF_MAX];
	int k, m = 0;

	if (r->ncircles < 2)
		return 0;
	for (k = 0; k < r->nlines; k++) {
		const struct catacal_detect_line *l = &r->lines[k];
		double rr, hw, h, ink, paper, beyond, nx = -l->dir[1], ny = l->dir[0];
		int np, i;
		struct ridge rd;

		if (l->clipped || l->index < 0)
			continue;
		/* a circle where beyond is read (within its nominal half width and the offset):
		 * the line stopped at it, a wide top circle just before the border */
		for (i = 0; i < r->ncircles; i++) {
			double di = catacal__detect_ray_to_ellipse(&r->circles[i], r->centre[0],
			                                           r->centre[1], l->dir[0], l->dir[1]),
			       d = i + 1 < r->ncircles
			                   ? di - catacal__detect_ray_to_ellipse(&r->circles[i + 1],
			                                                         r->centre[0], r->centre[1],
			                                                         l->dir[0], l->dir[1])
			                   : 0.3 * di;

			if (di > 0.0 && cc_fabs(l->r_max + off - di) <
			                        0.5 * pat->line_width_mm / pat->spacing_mm * d + off)
				break;
		}
		if (i < r->ncircles)
			continue;
		rr = l->r_max - off;
		if (!(rr > r->disc_radius))
			continue;
		hw = 0.5 * wang * l->r_max + 1.0;
		h = hw + margin + PROF_BASE + 1.0;
		np = (int)(2.0 * h / PROF_DS) + 1;
		if (np > PROF_MAX)
			continue;
		/* the line just inside its end: ink and paper */
		if (!catacal__detect_profile(c->img, l->point[0] + rr * l->dir[0],
		                             l->point[1] + rr * l->dir[1], nx, ny, -h, PROF_DS, np,
		                             prof) ||
		    !catacal__detect_ridge_find(prof, np, -h, PROF_DS, (int)((h - hw) / PROF_DS),
		                                (int)((h + hw) / PROF_DS + 0.999), mc, margin, &rd))
			continue;
		paper = 0.5 * (rd.flank_in + rd.flank_out);
		ink = (rd.flank_in < rd.flank_out ? rd.flank_in : rd.flank_out) - rd.contrast;
		/* what its continuation sees beyond the end */
		rr = l->r_max + off;
		if (!catacal__detect_profile(c->img, l->point[0] + rr * l->dir[0],
		                             l->point[1] + rr * l->dir[1], nx, ny, -h, PROF_DS, np,
		                             prof))
			continue;
		for (i = 0; i < np; i++)
			c->w.scratch[i] = prof[i];
		beyond = catacal__detect_median(c->w.scratch, np);
		v[m++] = (float)((beyond - ink) / (paper - ink));
	}
	if (m < 3)
		return 0;
	return catacal__detect_median(v, m) <= 0.1;
}

/*
 * Circles: the largest is the top one, if nothing fits between it and the band's outer
 * edge (where the lines end); then no gaps.
 */
static int match_circles(struct detect_ctx *c)
{
	const struct catacal_pattern *pat = c->pat;
	struct catacal_detect_result *r = c->r;
	int i, nc = r->ncircles;
	double gap_top, d0, mu, limit;

	if (nc > pat->horizontal_lines)
		return fail(r, CATACAL_DETECT_STAGE_MATCH, CATACAL_E_DETECT_CIRCLE_ORDER,
		            "more circles than the pattern's horizontal_lines", nc,
		            pat->horizontal_lines);
	r->band_outer_px = band_outer_again(c);
	if (!(r->band_outer_px > 0.0))
		return fail(r, CATACAL_DETECT_STAGE_MATCH, CATACAL_E_DETECT_BORDER,
		            "no line ends inside the image: the top circle cannot be told from the "
		            "ones below",
		            0, 1);
	if (beyond_is_dark(c))
		return fail(r, CATACAL_DETECT_STAGE_MATCH, CATACAL_E_DETECT_BORDER,
		            "the lines end where the image turns as dark as the ink all around (the "
		            "mirror's rim?), not at the band's edge: the top circle cannot be told",
		            (int)(r->band_outer_px + 0.5), 0);
	if (nc >= 2) {
		double r0 = cc_sqrt(r->circles[0].a * r->circles[0].b),
		       r1 = cc_sqrt(r->circles[1].a * r->circles[1].b);

		mu = pat->margin_mm / pat->spacing_mm;
		d0 = r0 - r1;
		gap_top = r->band_outer_px - r0;
		limit = top_gap_limit(r, mu) * d0;
		if (gap_top > limit)
			return fail(r, CATACAL_DETECT_STAGE_MATCH, CATACAL_E_DETECT_CIRCLE_ORDER,
			            "the largest circle found is too far inside the band's outer edge to "
			            "be the top circle",
			            (int)(gap_top + 0.5), (int)(limit + 0.5));
		for (i = 0; i + 2 < nc; i++) {
			double ra = cc_sqrt(r->circles[i].a * r->circles[i].b),
			       rb = cc_sqrt(r->circles[i + 1].a * r->circles[i + 1].b),
			       rcc = cc_sqrt(r->circles[i + 2].a * r->circles[i + 2].b);
			double q = (rb - rcc) / (ra - rb);

			if (q < 0.35 || q > 0.85)
				return fail(r, CATACAL_DETECT_STAGE_MATCH, CATACAL_E_DETECT_CIRCLE_ORDER,
				            "the gaps between successive circles do not shrink steadily",
				            i + 1, nc);
		}
	}
	for (i = 0; i < nc; i++)
		r->circles[i].index = i;
	r->circles_matched = nc;
	return CATACAL_OK;
}

/* The band-centre bias (band.c): shrink each ellipse about its centre, intersect again. */
static int correct_band(struct detect_ctx *c)
{
	const struct catacal_pattern *pat = c->pat;
	struct catacal_detect_result *r = c->r;
	struct catacal_point *points = c->points;
	double z[CATACAL_DETECT_MAX_CIRCLES], rho[CATACAL_DETECT_MAX_CIRCLES],
	       bias[CATACAL_DETECT_MAX_CIRCLES];
	int i, k, nc = r->ncircles;

	if (!c->p->correct_band || nc < 2)
		return CATACAL_OK;
	for (i = 0; i < nc; i++) {
		z[i] = catacal_pattern_circle_z(pat, i);
		rho[i] = cc_sqrt(r->circles[i].a * r->circles[i].b / c->p->aspect);
	}
	if (catacal__detect_band_bias(pat, z, rho, nc, bias) != 0)
		return CATACAL_OK;
	for (i = 0; i < nc; i++) {
		struct catacal_detect_ellipse *e = &r->circles[i];
		double f = rho[i] / (rho[i] - bias[i]);

		e->m[0] *= f * f;
		e->m[1] *= f * f;
		e->m[2] *= f * f;
		catacal__detect_ellipse_axes(e);
		e->band_bias_px = bias[i];
	}
	for (k = 0; k < r->npoints; k++)
		if (catacal_detect_intersect_line_ellipse(&r->lines[points[k].line],
		                                          &r->circles[points[k].circle], r->centre,
		                                          points[k].px))
			return fail(r, CATACAL_DETECT_STAGE_MATCH, CATACAL_E_DETECT_INTERSECT,
			            "a line does not cross a corrected ellipse", points[k].line,
			            points[k].circle);
	return CATACAL_OK;
}

/* Points: pattern labels, inside the image by border_px, line-major; then the lines off
 * the lattice are dropped for good. */
static int relabel_points(struct detect_ctx *c)
{
	struct catacal_detect_result *r = c->r;
	struct catacal_point *points = c->points;
	double b = c->p->border_px;
	int k, j, i, n = 0;

	for (k = 0; k < r->npoints; k++) {
		struct catacal_point q = points[k];

		if (!(q.px[0] >= b && q.px[1] >= b && q.px[0] <= c->img->width - 1 - b &&
		      q.px[1] <= c->img->height - 1 - b))
			continue;
		j = r->lines[q.line].index;
		i = r->circles[q.circle].index;
		if (j < 0)
			continue; /* a dropped line */
		q.line = j;
		q.circle = i;
		catacal_pattern_point(c->pat, j, i, q.pw);
		points[n++] = q;
	}
	r->npoints = n;
	r->count[CATACAL_DETECT_STAGE_MATCH] = n;
	for (k = 0, j = 0; k < r->nlines; k++)
		if (r->lines[k].index >= 0)
			r->lines[j++] = r->lines[k];
	r->nlines = j;
	if (n == 0)
		return fail(r, CATACAL_DETECT_STAGE_MATCH, CATACAL_E_DETECT_BORDER,
		            "no intersection lies inside the image", 0, 1);
	/* a detection that succeeds must be one the solver can use: its points on min_circles
	 * circles at least (the border and the junction checks may leave a circle without) */
	{
		int on[CATACAL_DETECT_MAX_CIRCLES] = {0}, nc = 0;

		for (k = 0; k < n; k++)
			if (points[k].circle >= 0 && points[k].circle < CATACAL_DETECT_MAX_CIRCLES &&
			    !on[points[k].circle]++)
				nc++;
		if (nc < c->p->min_circles)
			return fail(r, CATACAL_DETECT_STAGE_MATCH, CATACAL_E_DETECT_FEW_CIRCLES,
			            "the intersections found lie on fewer circles than min_circles (the "
			            "calibration needs 3)",
			            nc, c->p->min_circles);
	}
	return CATACAL_OK;
}

int catacal__detect_match(struct detect_ctx *c)
{
	struct catacal_detect_result *r = c->r;
	int rc;

	if (!c->points || c->max_points < r->npoints)
		return fail(r, CATACAL_DETECT_STAGE_MATCH, CATACAL_E_BUFFER,
		            "the points array is shorter than the intersections", c->max_points,
		            r->npoints);
	rc = match_lines(c);
	if (!rc)
		rc = match_circles(c);
	if (!rc)
		rc = correct_band(c);
	if (!rc)
		rc = relabel_points(c);
	return rc;
}
