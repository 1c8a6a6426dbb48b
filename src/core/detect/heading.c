/*
 * The heading mark (catacal/pattern.h, DESIGN.md 4 and 6): when the pattern has one, the
 * end of MATCH finds the doubled line and turns the labels so that it is line 0 (the
 * result's line_shift says by how many lines); a mark on the other side of its line is a
 * strip printed mirrored (or wrapped inside out), a mark nowhere to be seen a failure.
 *
 * The search needs no threshold of its own: between every two neighbouring lines j and
 * j + 1, at every radius where both are seen, a profile is sampled along the chord from
 * line j to line j + 1 (the strip is locally affine: the mark, a third of a spacing from
 * line j, images a third of the way along the chord). A chord votes for "mark after j"
 * when a dark ridge (the detector's own ridge test: darker than both flanks by the
 * detection's min_contrast, flanks that agree) lies within HEAD_TOL of a third of the way,
 * no wider than a thin line can look, and for "mark before j + 1" (mirrored) at two
 * thirds. The circles crossing the chords, the occluders and the noise leave chords
 * without a ridge; the mark's gap is the one where most chords see one, and it must stand
 * out: no other gap or side may have half its share.
 *
 * Line 0 itself may be hidden (an occluder, a bar, a line the LINES stage lost): a gap of
 * g spacings between two lines seen (g - 1 lines between them not found, g <=
 * HEAD_MAX_GAP) is searched at each of its g places, so the mark is used wherever it is
 * visible, and line 0 is then a line not seen. When no place sees it, the failure says
 * whether part of the band could not be searched at all.
 */
#include "internal.h"

/* How far from its place the mark's ridge may lie, in line spacings. */
#define HEAD_TOL 0.08
/* Fewest chords a gap needs to be judged, and shortest chord, px. */
#define HEAD_MIN_CHORDS 10
#define HEAD_MIN_CHORD_PX 8.0
/* Chords sampled per gap, at most. */
#define HEAD_MAX_CHORDS 200
/* Share of the chords that must see the mark, and the most any other place may have
 * relative to the mark's share. */
#define HEAD_MIN_SHARE 0.3
#define HEAD_RIVAL 0.5
/* Widest gap searched, in spacings (lines between it not seen). */
#define HEAD_MAX_GAP 4

/* The point of line l at distance rr from the centre c (l->point is the foot of the
 * perpendicular from c after CENTRE). */
static void line_at(const struct catacal_detect_line *l, const double c[2], double rr,
                    double q[2])
{
	double dx = l->point[0] - c[0], dy = l->point[1] - c[1], d2 = dx * dx + dy * dy,
	       t = rr * rr > d2 ? cc_sqrt(rr * rr - d2) : 0.0;

	q[0] = l->point[0] + t * l->dir[0];
	q[1] = l->point[1] + t * l->dir[1];
}

/*
 * Chords from line a to line b, g >= 1 spacings apart on the print (g - 1 lines between
 * them not seen: occluded, or lost): how many were sampled, and how many show a thin
 * ridge where the mark would lie after the m-th line of the gap (hits[2 m], a third of a
 * spacing after it) and before the (m + 1)-th (hits[2 m + 1], mirrored: two thirds), m =
 * 0 .. g - 1. The place on the chord comes from the azimuth: the mark at a fraction f of
 * the angle theta between the two lines (seen from the centre) lies at 1/2 + tan((f -
 * 1/2) theta) / (2 tan(theta / 2)) of the chord (the strip between the two lines is
 * locally a circle about the centre; for one spacing this is f to 0.002).
 */
static int gap_votes(const struct detect_ctx *c, const struct catacal_detect_line *a,
                     const struct catacal_detect_line *b, int g, int *hits)
{
	const struct catacal_detect_result *r = c->r;
	const struct catacal_pattern *pat = c->pat;
	float prof[PROF_MAX];
	double rlo = a->r_min > b->r_min ? a->r_min : b->r_min,
	       rhi = a->r_max < b->r_max ? a->r_max : b->r_max, step, rr,
	       mc = catacal__detect_min_contrast(c->p, r), margin = catacal__detect_ridge_margin(r),
	       cell = TWO_PI * catacal_pattern_radius(pat) / pat->vertical_lines,
	       clear = r->disc_radius + DISC_CLEARANCE_SIGMAS * r->blur_px,
	       theta = angle_diff(b->azimuth, a->azimuth), tol = HEAD_TOL / g;
	int tested = 0, i;

	for (i = 0; i < 2 * g; i++)
		hits[i] = 0;
	if (theta <= 0.0)
		theta += TWO_PI;
	if (rlo < clear)
		rlo = clear;
	if (!(rhi > rlo) || !(theta < 0.9 * CC_PI))
		return 0;
	step = (rhi - rlo) / HEAD_MAX_CHORDS;
	if (step < 1.0)
		step = 1.0;
	for (rr = rlo; rr <= rhi; rr += step) {
		double pa[2], pb[2], ux, uy, len, ds, we, wmax;
		int n, s;

		line_at(a, r->centre, rr, pa);
		line_at(b, r->centre, rr, pb);
		ux = pb[0] - pa[0];
		uy = pb[1] - pa[1];
		len = cc_sqrt(ux * ux + uy * uy);
		if (!(len >= HEAD_MIN_CHORD_PX * g))
			continue;
		ux /= len;
		uy /= len;
		n = (int)(len / PROF_DS) + 1;
		if (n > PROF_MAX)
			n = PROF_MAX;
		ds = len / (n - 1);
		if (!catacal__detect_profile(c->img, pa[0], pa[1], ux, uy, 0.0, ds, n, prof))
			continue;
		tested++;
		/* the mark's width here (the chord is g cells long), and the widest a ridge of
		 * it may look below half contrast: blurred, sampled */
		we = CATACAL_HEADING_WIDTH * pat->line_width_mm * len / (g * cell);
		wmax = 1.5 * we + 2.5 * r->blur_px + 2.0 * ds;
		for (i = 0; i < 2 * g; i++) {
			double f = ((i >> 1) + ((i & 1) ? 1.0 - CATACAL_HEADING_OFFSET
			                                 : CATACAL_HEADING_OFFSET)) / g,
			       t0 = 0.5 + 0.5 * tan((f - 0.5) * theta) / tan(0.5 * theta);
			int klo = (int)cc_floor((t0 - tol) * (n - 1)),
			    khi = (int)cc_floor((t0 + tol) * (n - 1)) + 1;
			struct ridge rd;

			s = catacal__detect_ridge_find(prof, n, 0.0, ds, klo, khi, mc, margin, &rd);
			if (s && cc_fabs(rd.pos / len - t0) <= tol && rd.width <= wmax)
				hits[i]++;
		}
	}
	return tested;
}

/* Reverse elements [i, j) (three reversals turn an array: element k comes first). */
static void reverse_lines(struct catacal_detect_line *l, int i, int j)
{
	for (j--; i < j; i++, j--) {
		struct catacal_detect_line t = l[i];

		l[i] = l[j];
		l[j] = t;
	}
}

static void reverse_points(struct catacal_point *p, int i, int j)
{
	for (j--; i < j; i++, j--) {
		struct catacal_point t = p[i];

		p[i] = p[j];
		p[j] = t;
	}
}

int catacal__detect_heading(struct detect_ctx *c)
{
	const struct catacal_pattern *pat = c->pat;
	struct catacal_detect_result *r = c->r;
	int nv = pat->vertical_lines, k, best_k = -1, best_s = 0, best_m = 0, shift, first,
	    searched = 0;
	double best = 0.0, rival = 0.0;

	r->line_shift = 0;
	if (pat->heading_mark == CATACAL_HEADING_NONE)
		return CATACAL_OK;
	for (k = 0; k < r->nlines; k++) {
		const struct catacal_detect_line *a = &r->lines[k], *b = &r->lines[(k + 1) % r->nlines];
		int hits[2 * HEAD_MAX_GAP], tested, i,
		    g = ((b->index - a->index) % nv + nv) % nv;

		if (g < 1 || g > HEAD_MAX_GAP)
			continue; /* the lines between are not seen over too wide a stretch */
		tested = gap_votes(c, a, b, g, hits);
		if (tested < HEAD_MIN_CHORDS)
			continue;
		for (i = 0; i < 2 * g; i++) {
			double share = (double)hits[i] / tested;

			if (share > best) {
				rival = best;
				best = share;
				best_k = k;
				best_m = i >> 1;
				best_s = i & 1;
			} else if (share > rival) {
				rival = share;
			}
		}
		searched += g;
	}
	if (best_k < 0 || best < HEAD_MIN_SHARE) {
		if (searched < nv)
			return fail(r, CATACAL_DETECT_STAGE_MATCH, CATACAL_E_DETECT_HEADING,
			            "the pattern has a heading mark (line 0 doubled by a thinner line) and "
			            "none is seen; part of the band could not be searched (occluded, or "
			            "its lines not found): found and expected, the spacings searched and "
			            "the pattern's lines",
			            searched, nv);
		return fail(r, CATACAL_DETECT_STAGE_MATCH, CATACAL_E_DETECT_HEADING,
		            "the pattern has a heading mark (line 0 doubled by a thinner line) and "
		            "none is seen beside any line (found: the best share of chords that see "
		            "it, in percent)",
		            (int)(100.0 * best + 0.5), (int)(100.0 * HEAD_MIN_SHARE + 0.5));
	}
	if (rival > HEAD_RIVAL * best)
		return fail(r, CATACAL_DETECT_STAGE_MATCH, CATACAL_E_DETECT_HEADING,
		            "two places look like the heading mark (found and expected: the shares "
		            "of chords that see the best and the second, in percent)",
		            (int)(100.0 * best + 0.5), (int)(100.0 * rival + 0.5));
	if (best_s == 1)
		return fail(r, CATACAL_DETECT_STAGE_MATCH, CATACAL_E_DETECT_MIRRORED,
		            "the heading mark lies on the wrong side of its line: the strip is "
		            "printed mirrored or wrapped inside out, or the image is flipped (found: "
		            "the line it doubles, as labelled before the mark was read)",
		            (r->lines[best_k].index + best_m + 1) % nv, 0);
	/* the marked line becomes line 0 (it may be one not seen: best_m lines after line
	 * best_k), and the lowest label comes first (lines and points) */
	shift = (r->lines[best_k].index + best_m) % nv;
	first = 0;
	for (k = 0; k < r->nlines; k++) {
		r->lines[k].index = ((r->lines[k].index - shift) % nv + nv) % nv;
		if (r->lines[k].index < r->lines[first].index)
			first = k;
	}
	reverse_lines(r->lines, 0, first);
	reverse_lines(r->lines, first, r->nlines);
	reverse_lines(r->lines, 0, r->nlines);
	/* the points come line-major in the lines' order: where the labels wrap is line 0's */
	first = 0;
	for (k = 0; k < r->npoints; k++) {
		struct catacal_point *q = &c->points[k];

		q->line = ((q->line - shift) % nv + nv) % nv;
		catacal_pattern_point(pat, q->line, q->circle, q->pw);
		if (k > 0 && first == 0 && q->line < c->points[k - 1].line)
			first = k;
	}
	if (first > 0) {
		reverse_points(c->points, 0, first);
		reverse_points(c->points, first, r->npoints);
		reverse_points(c->points, 0, r->npoints);
	}
	r->line_shift = shift;
	return CATACAL_OK;
}
