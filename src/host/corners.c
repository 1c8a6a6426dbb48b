/*
 * The checkerboard corner finder (host; catacal/corners.h). A board seen in a convex
 * mirror is curved, small, rotated and unevenly scaled, so nothing here assumes straight
 * rows: corners are found one by one as saddle points and joined into a grid through their
 * nearest neighbours only.
 *
 *  1. candidates: local maxima of the saddle response -det(Hessian) of the image blurred
 *     by blur_px;
 *  2. each refined to a saddle of a quadratic fitted over 5 x 5 pixels, then kept only if
 *     a ring around it reads as an X-junction: exactly four bright/dark sectors, the
 *     bright ones (and the dark ones) facing each other, contrast >= min_contrast; the
 *     ring's four transitions give the two edge directions through the corner;
 *  3. grid growing from seeds: a neighbour is the nearest saddle near the position
 *     predicted from the local step (the previous step along that direction), one of
 *     whose edges runs along the step, and the segment between both must be a board edge
 *     (one side bright, the other dark, all along it). Directions and spacings are carried
 *     from node to node, so the grid may bend and shrink as much as the mirror makes it;
 *  4. holes and missing outer rows are predicted from their neighbours and searched again,
 *     until the grid has the board's size (or cannot grow);
 *  5. each corner is refined to the saddle of the image blurred at a scale matched to the
 *     local square size (a half turn about the corner maps an X of straight edges onto
 *     itself, so an isotropic blur does not move its saddle), whose fit residual gives
 *     the corner's standard deviation.
 */
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "catacal/corners.h"
#include "catacal/image.h"
#include "host.h"

#ifndef M_PI
#define M_PI 3.14159265358979323846
#endif

#define RING_N 32           /* samples on a ring */
#define GRID_HALF 130       /* grid indices of a growth: -GRID_HALF .. GRID_HALF */
#define GRID_SIDE (2 * GRID_HALF + 1)
#define MAX_SEEDS 60        /* growths tried */

struct fimg {
	int w, h;
	float *p;
};

struct saddle {
	double x, y;   /* position, px */
	double e[2][2]; /* the two edge directions (unit) */
	double resp;   /* saddle response at the candidate */
	double r;      /* ring radius that read it */
	int used;      /* in the grid being grown (growth id) */
};

struct node {
	int s;              /* saddle index, -1 for none */
	double ai[2], aj[2]; /* image directions of +i and +j (unit) */
	double si, sj;      /* local spacings along i and j, px */
};

struct finder {
	const struct catacal_corner_options *o;
	struct fimg raw, blur;
	struct saddle *sd;
	int nsd, capsd;
	int *hash_head, *hash_next; /* spatial hash of the saddles */
	int hcell, hw, hh;
	struct node *grid; /* GRID_SIDE x GRID_SIDE */
	int growth;
};

static double clampd(double x, double lo, double hi)
{
	return x < lo ? lo : x > hi ? hi : x;
}

static double sample(const struct fimg *im, double x, double y)
{
	int x0, y0;
	double fx, fy;
	const float *p;

	x = clampd(x, 0.0, im->w - 1.001);
	y = clampd(y, 0.0, im->h - 1.001);
	x0 = (int)x;
	y0 = (int)y;
	fx = x - x0;
	fy = y - y0;
	p = im->p + (size_t)y0 * (size_t)im->w + (size_t)x0;
	return (1 - fy) * ((1 - fx) * p[0] + fx * p[1]) + fy * ((1 - fx) * p[im->w] + fx * p[im->w + 1]);
}

static int gauss_blur(const struct fimg *src, struct fimg *dst, double sigma)
{
	int r = (int)ceil(3.0 * sigma), x, y, k, w = src->w, h = src->h;
	float *tmp, *ker;
	double sum = 0;

	if (r < 1)
		r = 1;
	tmp = malloc((size_t)w * (size_t)h * sizeof *tmp);
	ker = malloc((size_t)(2 * r + 1) * sizeof *ker);
	if (!tmp || !ker) {
		free(tmp);
		free(ker);
		return CATACAL_E_NOMEM;
	}
	for (k = -r; k <= r; k++)
		sum += ker[k + r] = (float)exp(-0.5 * k * k / (sigma * sigma));
	for (k = 0; k <= 2 * r; k++)
		ker[k] = (float)(ker[k] / sum);
	for (y = 0; y < h; y++)
		for (x = 0; x < w; x++) {
			double a = 0;

			for (k = -r; k <= r; k++) {
				int xx = x + k < 0 ? 0 : x + k >= w ? w - 1 : x + k;

				a += ker[k + r] * src->p[(size_t)y * w + xx];
			}
			tmp[(size_t)y * w + x] = (float)a;
		}
	for (y = 0; y < h; y++)
		for (x = 0; x < w; x++) {
			double a = 0;

			for (k = -r; k <= r; k++) {
				int yy = y + k < 0 ? 0 : y + k >= h ? h - 1 : y + k;

				a += ker[k + r] * tmp[(size_t)yy * w + x];
			}
			dst->p[(size_t)y * w + x] = (float)a;
		}
	free(tmp);
	free(ker);
	return CATACAL_OK;
}

/*
 * Saddle of the quadratic a x^2 + b xy + c y^2 + d x + e y + f least-squares fitted to the
 * blurred image over 5 x 5 pixels around the rounded (x, y), iterated while it moves to
 * another pixel. Returns 1 with (x, y) updated when the fit is a saddle near the start.
 */
static int saddle_fit_sd(const struct fimg *im, double *px, double *py, double *sd);

static int saddle_fit(const struct fimg *im, double *px, double *py)
{
	return saddle_fit_sd(im, px, py, NULL);
}

static int saddle_fit_sd(const struct fimg *im, double *px, double *py, double *sd)
{
	double x = *px, y = *py;
	int it;

	for (it = 0; it < 5; it++) {
		int cx = (int)floor(x + 0.5), cy = (int)floor(y + 0.5), dx, dy;
		double sxx = 0, sxy = 0, syy = 0, sx = 0, sy = 0, s0 = 0, a, b, c, d, e, det, ox, oy;

		if (cx < 2 || cy < 2 || cx > im->w - 3 || cy > im->h - 3)
			return 0;
		/* on the symmetric 5 x 5 grid the normal equations separate: closed forms */
		for (dy = -2; dy <= 2; dy++)
			for (dx = -2; dx <= 2; dx++) {
				double v = im->p[(size_t)(cy + dy) * im->w + (cx + dx)];

				sxx += v * dx * dx;
				syy += v * dy * dy;
				sxy += v * dx * dy;
				sx += v * dx;
				sy += v * dy;
				s0 += v;
			}
		/* sum dx^2 = 50, sum dx^4 = 170 (x5 rows), sum dx^2 dy^2 = 100 over 25 points */
		b = sxy / 100.0;
		d = sx / 50.0;
		e = sy / 50.0;
		{
			/* a, c, f: [170 100 50; 100 170 50; 50 50 25] [a c f] = [sxx syy s0] */
			double m = s0 / 25.0;

			/* subtract the mean: a (sxx - 2 m 25)... solved as the centred system */
			double sxxc = sxx - 50.0 * m, syyc = syy - 50.0 * m;

			/* centred: [70 0; 0 70] for a - c, and the symmetric part separately:
			 * sum (dx^2 - 2)^2 = 70, sum (dx^2 - 2)(dy^2 - 2) = 0 */
			a = sxxc / 70.0;
			c = syyc / 70.0;
		}
		det = 4.0 * a * c - b * b;
		if (!(det < 0.0))
			return 0;
		ox = (-2.0 * c * d + b * e) / det;
		oy = (-2.0 * a * e + b * d) / det;
		if (!isfinite(ox) || !isfinite(oy) || fabs(ox) > 2.0 || fabs(oy) > 2.0)
			return 0;
		x = cx + ox;
		y = cy + oy;
		if (sd) {
			/* residuals of the fit: cov(d, e) = s^2 / 50 each, the position -A^-1 (d, e) */
			double ss = 0, f0 = s0 / 25.0 - 2.0 * (a + c), ia, ib, ic, idet;

			for (dy = -2; dy <= 2; dy++)
				for (dx = -2; dx <= 2; dx++) {
					double v = im->p[(size_t)(cy + dy) * im->w + (cx + dx)];
					double r = v - (a * dx * dx + b * dx * dy + c * dy * dy + d * dx +
					                e * dy + f0);

					ss += r * r;
				}
			/* A = [2a b; b 2c], A^-1 A^-T trace */
			idet = 1.0 / det;
			ia = 2.0 * c * idet;
			ib = -b * idet;
			ic = 2.0 * a * idet;
			*sd = sqrt(0.5 * (ss / 19.0) / 50.0 * (ia * ia + 2.0 * ib * ib + ic * ic));
		}
		if (fabs(ox) <= 0.5 && fabs(oy) <= 0.5)
			break;
	}
	if (fabs(x - *px) > 3.0 || fabs(y - *py) > 3.0)
		return 0;
	*px = x;
	*py = y;
	return 1;
}

/*
 * The ring test at radius r: exactly four sectors alternating bright and dark, each at
 * least 3 of RING_N samples wide, the bright ones facing each other (and the dark ones),
 * bright minus dark >= min_contrast. Fills the two edge directions.
 */
static int ring_test(const struct fimg *im, double x, double y, double r, double min_contrast,
                     double e[2][2])
{
	double v[RING_N], lo = 1e30, hi = -1e30, mid, tr[4], mean[4] = {0}, cen[4][2] = {{0}};
	int sgn[RING_N], cnt[4] = {0}, k, nt = 0, start = -1, seg;

	if (x < r + 1 || y < r + 1 || x > im->w - r - 2 || y > im->h - r - 2)
		return 0;
	for (k = 0; k < RING_N; k++) {
		double t = 2.0 * M_PI * k / RING_N;

		v[k] = sample(im, x + r * cos(t), y + r * sin(t));
		lo = v[k] < lo ? v[k] : lo;
		hi = v[k] > hi ? v[k] : hi;
	}
	if (hi - lo < min_contrast)
		return 0;
	mid = 0.5 * (lo + hi);
	for (k = 0; k < RING_N; k++)
		sgn[k] = v[k] > mid;
	for (k = 0; k < RING_N; k++) {
		int k1 = (k + 1) % RING_N;

		if (sgn[k] != sgn[k1]) {
			double f = (mid - v[k]) / (v[k1] - v[k]);

			if (nt == 4)
				return 0;
			tr[nt++] = 2.0 * M_PI * (k + f) / RING_N;
			if (start < 0)
				start = k1;
		}
	}
	if (nt != 4)
		return 0;
	/* sectors in order from the first transition */
	seg = 0;
	for (k = 0; k < RING_N; k++) {
		int kk = (start + k) % RING_N;
		double t = 2.0 * M_PI * kk / RING_N;

		if (k > 0 && sgn[kk] != sgn[(kk + RING_N - 1) % RING_N])
			seg++;
		cnt[seg]++;
		mean[seg] += v[kk];
		cen[seg][0] += cos(t);
		cen[seg][1] += sin(t);
	}
	for (seg = 0; seg < 4; seg++) {
		if (cnt[seg] < 3)
			return 0;
		mean[seg] /= cnt[seg];
	}
	/* sectors 0 and 2 share a colour, 1 and 3 the other; they must face each other */
	for (seg = 0; seg < 2; seg++) {
		double c0 = cen[seg][0] * cen[seg + 2][0] + cen[seg][1] * cen[seg + 2][1];
		double n0 = hypot(cen[seg][0], cen[seg][1]) * hypot(cen[seg + 2][0], cen[seg + 2][1]);

		if (!(n0 > 0) || c0 / n0 > -0.6) /* within ~53 degrees of opposite */
			return 0;
	}
	if (fabs(0.5 * (mean[0] + mean[2]) - 0.5 * (mean[1] + mean[3])) < min_contrast)
		return 0;
	/* the two bright sectors alike, and the two dark ones: a black square, the white
	 * margin and a gray background beyond it make four sectors too, but unequal ones */
	{
		double con = fabs(0.5 * (mean[0] + mean[2]) - 0.5 * (mean[1] + mean[3]));

		if (fabs(mean[0] - mean[2]) > 0.5 * con || fabs(mean[1] - mean[3]) > 0.5 * con)
			return 0;
	}
	/* transitions 0 and 2 lie on one edge line, 1 and 3 on the other: on a ring centred on
	 * the corner they are opposite (the board's edges are straight at this scale) */
	for (k = 0; k < 2; k++) {
		double ux = cos(tr[k]) - cos(tr[k + 2]), uy = sin(tr[k]) - sin(tr[k + 2]);
		double n = hypot(ux, uy);

		if (!(n > 1.8)) /* more than ~52 degrees from opposite */
			return 0;
		e[k][0] = ux / n;
		e[k][1] = uy / n;
	}
	return 1;
}

/* The segment from saddle a to (bx, by) is a board edge: bright on one side, dark on the
 * other, at three places along it. */
static int edge_test(const struct fimg *im, double ax, double ay, double bx, double by,
                     double min_contrast)
{
	double dx = bx - ax, dy = by - ay, len = hypot(dx, dy), nx, ny, off, sum = 0;
	int k, sign = 0;

	if (!(len > 2.0))
		return 0;
	nx = -dy / len;
	ny = dx / len;
	off = 0.25 * len;
	for (k = 1; k <= 3; k++) {
		double t = 0.25 * k, cx = ax + t * dx, cy = ay + t * dy;
		double l = sample(im, cx + off * nx, cy + off * ny);
		double r = sample(im, cx - off * nx, cy - off * ny);
		int s = l > r ? 1 : -1;

		if (fabs(l - r) < 0.5 * min_contrast)
			return 0;
		if (sign && s != sign)
			return 0;
		sign = s;
		sum += fabs(l - r);
	}
	return sum / 3.0 >= min_contrast;
}

/* |cos| of the angle between the unit vector u and (dx, dy). */
static double cos_to(const double u[2], double dx, double dy)
{
	double n = hypot(dx, dy);

	return n > 0 ? fabs(u[0] * dx + u[1] * dy) / n : 0.0;
}

static void hash_build(struct finder *f)
{
	int k;

	for (k = 0; k < f->hw * f->hh; k++)
		f->hash_head[k] = -1;
	for (k = 0; k < f->nsd; k++) {
		int cx = (int)(f->sd[k].x / f->hcell), cy = (int)(f->sd[k].y / f->hcell);
		int c = cy * f->hw + cx;

		f->hash_next[k] = f->hash_head[c];
		f->hash_head[c] = k;
	}
}

/*
 * The saddle nearest to (px, py) within @p radius, not used by this growth, one of whose
 * edges runs along the step from (fx, fy) within 20 degrees and whose segment to (fx, fy)
 * is a board edge; -1 if none.
 */
static int find_near(struct finder *f, double fx, double fy, double px, double py,
                     double radius)
{
	int x0 = (int)((px - radius) / f->hcell), x1 = (int)((px + radius) / f->hcell);
	int y0 = (int)((py - radius) / f->hcell), y1 = (int)((py + radius) / f->hcell);
	int best = -1, cx, cy, k;
	double bestd = radius * radius;

	x0 = x0 < 0 ? 0 : x0;
	y0 = y0 < 0 ? 0 : y0;
	x1 = x1 >= f->hw ? f->hw - 1 : x1;
	y1 = y1 >= f->hh ? f->hh - 1 : y1;
	for (cy = y0; cy <= y1; cy++)
		for (cx = x0; cx <= x1; cx++)
			for (k = f->hash_head[cy * f->hw + cx]; k >= 0; k = f->hash_next[k]) {
				const struct saddle *s = &f->sd[k];
				double d2 = (s->x - px) * (s->x - px) + (s->y - py) * (s->y - py);
				double sx = s->x - fx, sy = s->y - fy;

				if (d2 >= bestd || s->used == f->growth)
					continue;
				if (cos_to(s->e[0], sx, sy) < 0.94 && cos_to(s->e[1], sx, sy) < 0.94)
					continue;
				if (!edge_test(&f->blur, fx, fy, s->x, s->y, f->o->min_contrast))
					continue;
				best = k;
				bestd = d2;
			}
	return best;
}

/* A saddle of the hash within 1.5 px of (x, y), or -1. */
static int find_existing(const struct finder *f, double x, double y)
{
	int cx0 = (int)((x - 1.5) / f->hcell), cx1 = (int)((x + 1.5) / f->hcell);
	int cy0 = (int)((y - 1.5) / f->hcell), cy1 = (int)((y + 1.5) / f->hcell), cx, cy, k;

	for (cy = cy0 < 0 ? 0 : cy0; cy <= cy1 && cy < f->hh; cy++)
		for (cx = cx0 < 0 ? 0 : cx0; cx <= cx1 && cx < f->hw; cx++)
			for (k = f->hash_head[cy * f->hw + cx]; k >= 0; k = f->hash_next[k])
				if (fabs(f->sd[k].x - x) < 1.5 && fabs(f->sd[k].y - y) < 1.5)
					return k;
	return -1;
}

static struct node *at(struct finder *f, int i, int j)
{
	if (i < -GRID_HALF || i > GRID_HALF || j < -GRID_HALF || j > GRID_HALF)
		return NULL;
	return &f->grid[(size_t)(j + GRID_HALF) * GRID_SIDE + (size_t)(i + GRID_HALF)];
}

/* Align saddle s's edges with the reference directions: out_i along ri, out_j along rj. */
static void align_axes(const struct saddle *s, const double ri[2], const double rj[2],
                       double out_i[2], double out_j[2])
{
	int a = fabs(s->e[0][0] * ri[0] + s->e[0][1] * ri[1]) >=
	                fabs(s->e[1][0] * ri[0] + s->e[1][1] * ri[1])
	            ? 0
	            : 1;
	double si = s->e[a][0] * ri[0] + s->e[a][1] * ri[1] >= 0 ? 1.0 : -1.0;
	double sj = s->e[1 - a][0] * rj[0] + s->e[1 - a][1] * rj[1] >= 0 ? 1.0 : -1.0;

	out_i[0] = si * s->e[a][0];
	out_i[1] = si * s->e[a][1];
	out_j[0] = sj * s->e[1 - a][0];
	out_j[1] = sj * s->e[1 - a][1];
}

struct extent {
	int i0, i1, j0, j1, n;
};

/* Grow a grid from saddle `seed`; returns the number of nodes. */
static int grow(struct finder *f, int seed, struct extent *ext)
{
	static const int di[4] = {1, -1, 0, 0}, dj[4] = {0, 0, 1, -1};
	int *queue, qh = 0, qt = 0, n = 0, k;
	struct saddle *s0 = &f->sd[seed];
	double sp[2] = {0, 0};
	struct node *nd;

	f->growth++;
	for (k = 0; k < GRID_SIDE * GRID_SIDE; k++)
		f->grid[k].s = -1;
	/* the seed's spacing along each edge: its nearest edge neighbour */
	for (k = 0; k < 2; k++) {
		double best = 1e30;
		int sgn;

		for (sgn = -1; sgn <= 1; sgn += 2) {
			double step, lo = 3.0, hi = 0.2 * (f->blur.w < f->blur.h ? f->blur.w : f->blur.h);

			for (step = lo; step < hi && step < best; step *= 1.25) {
				double px = s0->x + sgn * step * s0->e[k][0], py = s0->y + sgn * step * s0->e[k][1];
				int c = find_near(f, s0->x, s0->y, px, py, 0.3 * step);

				if (c >= 0) {
					double d = hypot(f->sd[c].x - s0->x, f->sd[c].y - s0->y);

					if (cos_to(s0->e[k], f->sd[c].x - s0->x, f->sd[c].y - s0->y) > 0.94 &&
					    d < best)
						best = d;
					break;
				}
			}
		}
		if (best > 1e29)
			return 0;
		sp[k] = best;
	}
	queue = malloc((size_t)GRID_SIDE * GRID_SIDE * sizeof *queue);
	if (!queue)
		return -1;
	nd = at(f, 0, 0);
	nd->s = seed;
	memcpy(nd->ai, s0->e[0], sizeof nd->ai);
	memcpy(nd->aj, s0->e[1], sizeof nd->aj);
	nd->si = sp[0];
	nd->sj = sp[1];
	s0->used = f->growth;
	ext->i0 = ext->i1 = ext->j0 = ext->j1 = 0;
	queue[qt++] = GRID_HALF * GRID_SIDE + GRID_HALF;
	n = 1;
	while (qh < qt) {
		int ci = queue[qh] % GRID_SIDE - GRID_HALF, cj = queue[qh] / GRID_SIDE - GRID_HALF;
		struct node *c = at(f, ci, cj);
		const struct saddle *cs = &f->sd[c->s];

		qh++;
		for (k = 0; k < 4; k++) {
			struct node *nb = at(f, ci + di[k], cj + dj[k]), *opp;
			const double *ax = di[k] ? c->ai : c->aj;
			double sgn = (di[k] + dj[k]) > 0 ? 1.0 : -1.0, space = di[k] ? c->si : c->sj;
			double px, py;
			int m;

			if (!nb || nb->s >= 0)
				continue;
			opp = at(f, ci - di[k], cj - dj[k]);
			if (opp && opp->s >= 0) {
				/* continue the previous step: follows the bend and the scale change */
				px = 2.0 * cs->x - f->sd[opp->s].x;
				py = 2.0 * cs->y - f->sd[opp->s].y;
			} else {
				px = cs->x + sgn * space * ax[0];
				py = cs->y + sgn * space * ax[1];
			}
			m = find_near(f, cs->x, cs->y, px, py, 0.4 * space);
			if (m < 0)
				continue;
			{
				struct saddle *ms = &f->sd[m];
				double step = hypot(ms->x - cs->x, ms->y - cs->y);

				if (step < 0.5 * space || step > 1.8 * space)
					continue;
				ms->used = f->growth;
				nb->s = m;
				align_axes(ms, c->ai, c->aj, nb->ai, nb->aj);
				nb->si = di[k] ? step : c->si;
				nb->sj = dj[k] ? step : c->sj;
				queue[qt++] = (cj + dj[k] + GRID_HALF) * GRID_SIDE + (ci + di[k] + GRID_HALF);
				n++;
				ext->i0 = ci + di[k] < ext->i0 ? ci + di[k] : ext->i0;
				ext->i1 = ci + di[k] > ext->i1 ? ci + di[k] : ext->i1;
				ext->j0 = cj + dj[k] < ext->j0 ? cj + dj[k] : ext->j0;
				ext->j1 = cj + dj[k] > ext->j1 ? cj + dj[k] : ext->j1;
			}
		}
	}
	free(queue);
	ext->n = n;
	return n;
}

static int add_saddle(struct finder *f, double x, double y, double resp, double r,
                      double e[2][2])
{
	struct saddle *s;

	if (f->nsd == f->capsd) {
		int cap = f->capsd ? 2 * f->capsd : 1024;
		struct saddle *ns = realloc(f->sd, (size_t)cap * sizeof *ns);

		if (!ns)
			return CATACAL_E_NOMEM;
		f->sd = ns;
		f->capsd = cap;
	}
	s = &f->sd[f->nsd++];
	s->x = x;
	s->y = y;
	s->resp = resp;
	s->r = r;
	memcpy(s->e, e, sizeof s->e);
	s->used = 0;
	return CATACAL_OK;
}

/* Read the saddle near (x, y): refine, ring test at the radii that fit spacing sp. */
static int read_saddle(const struct finder *f, double *x, double *y, double sp, double e[2][2],
                       double *radius)
{
	double radii[4] = {3.0, 5.0, 2.0, 0.0};
	int k;

	if (!saddle_fit(&f->blur, x, y))
		return 0;
	radii[3] = sp > 20.0 ? 0.25 * sp : 0.0; /* large squares, blurred: a wider ring */
	for (k = 0; k < 4; k++) {
		if (radii[k] <= 0.0 || (sp > 0 && radii[k] > 0.45 * sp && k > 0))
			continue;
		if (ring_test(&f->blur, *x, *y, radii[k], f->o->min_contrast, e)) {
			*radius = radii[k];
			return 1;
		}
	}
	return 0;
}

struct cand {
	float resp;
	int x, y;
};

static int by_resp(const void *a, const void *b)
{
	float ra = ((const struct cand *)a)->resp, rb = ((const struct cand *)b)->resp;

	return ra < rb ? 1 : ra > rb ? -1 : 0;
}

static int by_saddle_resp(const void *a, const void *b)
{
	double ra = ((const struct saddle *)a)->resp, rb = ((const struct saddle *)b)->resp;

	return ra < rb ? 1 : ra > rb ? -1 : 0;
}

/* Steps 1 and 2: the saddles of the image. */
static int find_saddles(struct finder *f, struct catacal_corner_info *info)
{
	int w = f->blur.w, h = f->blur.h, x, y, k, nc = 0, cap = 0, rc = CATACAL_OK;
	float *resp = calloc((size_t)w * (size_t)h, sizeof *resp);
	struct cand *c = NULL;
	const float *p = f->blur.p;

	if (!resp)
		return CATACAL_E_NOMEM;
	for (y = 1; y < h - 1; y++)
		for (x = 1; x < w - 1; x++) {
			size_t o = (size_t)y * w + x;
			double ixx = p[o + 1] - 2.0 * p[o] + p[o - 1];
			double iyy = p[o + w] - 2.0 * p[o] + p[o - w];
			double ixy = 0.25 * (p[o + w + 1] - p[o + w - 1] - p[o - w + 1] + p[o - w - 1]);
			double r = ixy * ixy - ixx * iyy;

			resp[o] = r > 0 ? (float)r : 0.0f;
		}
	for (y = 4; y < h - 4; y++)
		for (x = 4; x < w - 4; x++) {
			size_t o = (size_t)y * w + x;
			float r = resp[o];
			int dx, dy, ok = 1;

			if (r <= f->o->min_response)
				continue;
			for (dy = -2; dy <= 2 && ok; dy++)
				for (dx = -2; dx <= 2; dx++)
					if ((dx || dy) && (resp[o + (size_t)((long)dy * w + dx)] > r ||
					                   (resp[o + (size_t)((long)dy * w + dx)] == r &&
					                    (dy < 0 || (dy == 0 && dx < 0))))) {
						ok = 0;
						break;
					}
			if (!ok)
				continue;
			if (nc == cap) {
				int ncap = cap ? 2 * cap : 4096;
				struct cand *n2 = realloc(c, (size_t)ncap * sizeof *n2);

				if (!n2) {
					rc = CATACAL_E_NOMEM;
					goto out;
				}
				c = n2;
				cap = ncap;
			}
			c[nc].resp = r;
			c[nc].x = x;
			c[nc].y = y;
			nc++;
		}
	if (nc > 1)
		qsort(c, (size_t)nc, sizeof *c, by_resp);
	if (nc > f->o->max_candidates)
		nc = f->o->max_candidates;
	info->candidates = nc;
	for (k = 0; k < nc; k++) {
		double sx = c[k].x, sy = c[k].y, e[2][2], r;
		int j, dup = 0;

		if (!read_saddle(f, &sx, &sy, 0.0, e, &r))
			continue;
		for (j = 0; j < f->nsd; j++)
			if (fabs(f->sd[j].x - sx) < 1.5 && fabs(f->sd[j].y - sy) < 1.5) {
				dup = 1;
				break;
			}
		if (dup)
			continue;
		rc = add_saddle(f, sx, sy, c[k].resp, r, e);
		if (rc)
			goto out;
	}
	info->saddles = f->nsd;
out:
	free(resp);
	free(c);
	return rc;
}

/* Copy growth into `best` (the nodes of the grid). */
static void save_grid(struct finder *f, struct node *best)
{
	memcpy(best, f->grid, (size_t)GRID_SIDE * GRID_SIDE * sizeof *best);
}

/*
 * Step 4: predict the missing nodes inside the extent and, while the extent is smaller
 * than the board (cols x rows either way), one row or column beyond it; search each, and
 * keep those found. Returns the number added.
 */
static int fill_grid(struct finder *f, struct extent *ext, int want_i, int want_j)
{
	int added = 0, pass;

	for (pass = 0; pass < 2 * CATACAL_CORNERS_MAX_SIDE; pass++) {
		int i0 = ext->i0, i1 = ext->i1, j0 = ext->j0, j1 = ext->j1, i, j, got = 0;

		if (i1 - i0 + 1 < want_i) {
			i0--;
			i1++;
		}
		if (j1 - j0 + 1 < want_j) {
			j0--;
			j1++;
		}
		for (j = j0; j <= j1; j++)
			for (i = i0; i <= i1; i++) {
				struct node *nd = at(f, i, j), *a, *b;
				static const int di[4] = {1, -1, 0, 0}, dj[4] = {0, 0, 1, -1};
				double px = 0, py = 0, sp = 0;
				int k, m, np = 0, from = -1;

				if (!nd || nd->s >= 0)
					continue;
				/* predictions from two nodes in a row on each side, the step scaled by
				 * the ratio of the last two steps when a third node is there (the squares
				 * grow or shrink steadily across a board in a mirror) */
				for (k = 0; k < 4; k++) {
					struct node *cc;
					double ax, ay, ratio = 1.0;

					a = at(f, i + di[k], j + dj[k]);
					b = at(f, i + 2 * di[k], j + 2 * dj[k]);
					if (!a || !b || a->s < 0 || b->s < 0)
						continue;
					ax = f->sd[a->s].x - f->sd[b->s].x;
					ay = f->sd[a->s].y - f->sd[b->s].y;
					cc = at(f, i + 3 * di[k], j + 3 * dj[k]);
					if (cc && cc->s >= 0) {
						double l1 = hypot(ax, ay);
						double l2 = hypot(f->sd[b->s].x - f->sd[cc->s].x, f->sd[b->s].y - f->sd[cc->s].y);

						ratio = l2 > 0 ? clampd(l1 / l2, 0.7, 1.5) : 1.0;
					}
					px += f->sd[a->s].x + ratio * ax;
					py += f->sd[a->s].y + ratio * ay;
					sp += ratio * hypot(ax, ay);
					np++;
					from = k;
				}
				if (!np)
					continue;
				px /= np;
				py /= np;
				sp /= np;
				{
					double sx = px, sy = py, e[2][2], r;
					const struct saddle *fs;
					struct node *fn = at(f, i + di[from], j + dj[from]);

					fs = &f->sd[fn->s];
					/* a saddle found already near the prediction, else a new reading */
					m = find_near(f, fs->x, fs->y, px, py, 0.35 * sp);
					if (m >= 0) {
						sx = f->sd[m].x;
						sy = f->sd[m].y;
						r = f->sd[m].r;
						memcpy(e, f->sd[m].e, sizeof e);
					} else if (!read_saddle(f, &sx, &sy, sp, e, &r)) {
						continue;
					}
					if (hypot(sx - px, sy - py) > 0.35 * sp)
						continue;
					if (!edge_test(&f->blur, fs->x, fs->y, sx, sy, f->o->min_contrast))
						continue;
					m = find_existing(f, sx, sy);
					if (m >= 0 && f->sd[m].used == f->growth)
						continue; /* a corner of this grid already */
					if (m < 0) {
						if (add_saddle(f, sx, sy, 0.0, r, e))
							return added;
						m = f->nsd - 1;
					}
					/* add_saddle may move f->sd: take pointers again */
					fn = at(f, i + di[from], j + dj[from]);
					nd->s = m;
					f->sd[nd->s].used = f->growth;
					align_axes(&f->sd[nd->s], fn->ai, fn->aj, nd->ai, nd->aj);
					nd->si = fn->si;
					nd->sj = fn->sj;
					got++;
					ext->n++;
					ext->i0 = i < ext->i0 ? i : ext->i0;
					ext->i1 = i > ext->i1 ? i : ext->i1;
					ext->j0 = j < ext->j0 ? j : ext->j0;
					ext->j1 = j > ext->j1 ? j : ext->j1;
				}
			}
		added += got;
		if (!got)
			break;
	}
	return added;
}

/*
 * Step 5: the saddle of the image blurred at a scale matched to the squares. The X of two
 * straight edges is symmetric under a half turn about its corner, so any isotropic blur
 * keeps its saddle exactly at the corner: a blur of 0.08 x the local spacing (at least
 * blur_px, at most 6 px) averages noise and JPEG blocks away without moving the corner;
 * what remains is the bending of the edges and the unequal neighbouring squares within
 * the blur (a larger blur was measured worse on renders, docs/RESULTS.md). A patch around the corner is blurred and the
 * 5 x 5 saddle fit iterated on it.
 */
static int refine_scaled(const struct fimg *raw, double *px, double *py, double sigma,
                         double *sd)
{
	int r = (int)ceil(3.0 * sigma) + 5, w = 2 * r + 1, cx = (int)floor(*px + 0.5);
	int cy = (int)floor(*py + 0.5), x, y, ok;
	struct fimg patch, blurred;
	double lx, ly;

	if (cx - r < 0 || cy - r < 0 || cx + r >= raw->w || cy + r >= raw->h)
		return 0;
	patch.w = patch.h = blurred.w = blurred.h = w;
	patch.p = malloc((size_t)w * (size_t)w * sizeof *patch.p);
	blurred.p = malloc((size_t)w * (size_t)w * sizeof *blurred.p);
	if (!patch.p || !blurred.p) {
		free(patch.p);
		free(blurred.p);
		return 0;
	}
	for (y = 0; y < w; y++)
		for (x = 0; x < w; x++)
			patch.p[(size_t)y * w + x] = raw->p[(size_t)(cy - r + y) * raw->w + (cx - r + x)];
	ok = gauss_blur(&patch, &blurred, sigma) == CATACAL_OK;
	lx = *px - (cx - r);
	ly = *py - (cy - r);
	ok = ok && saddle_fit_sd(&blurred, &lx, &ly, sd) && fabs(lx - r) < 4.0 && fabs(ly - r) < 4.0;
	free(patch.p);
	free(blurred.p);
	if (!ok)
		return 0;
	*px = lx + (cx - r);
	*py = ly + (cy - r);
	return 1;
}

/*
 * The saddle fit's sigma as a standard deviation: the fit's residual propagated to the
 * position (saddle_fit_sd()) misses the blur's correlation between the 25 pixels and the
 * bias of a bent, unequal X; against the renders' truth (bench_joint (c): 640x480, squares
 * of about 8 px, noise 0 .. 8 gray levels, 6048 corners) the mean of (error / sigma)^2 per
 * coordinate was 1.57 .. 2.05, 1.83 pooled: sigma times sqrt(1.83). Heavier tails remain
 * (1 - 3 % beyond 3 sigma where a Gaussian has 0.27 %).
 */
#define SIGMA_SCALE 1.35

/* Nodes of grid row j (or column i when `col`) within the extent. */
static int line_count(struct finder *f, const struct extent *e, int col, int k)
{
	int n = 0, t;

	for (t = col ? e->j0 : e->i0; t <= (col ? e->j1 : e->i1); t++) {
		const struct node *nd = col ? at(f, k, t) : at(f, t, k);

		n += nd && nd->s >= 0;
	}
	return n;
}

static void line_drop(struct finder *f, struct extent *e, int col, int k)
{
	int t;

	for (t = col ? e->j0 : e->i0; t <= (col ? e->j1 : e->i1); t++) {
		struct node *nd = col ? at(f, k, t) : at(f, t, k);

		if (nd && nd->s >= 0) {
			nd->s = -1;
			e->n--;
		}
	}
}

/*
 * A grid larger than the board along a side whose outermost line is sparse (less than
 * half filled) has picked up junctions beyond the board (its margin against the
 * background): drop that line, the sparser end first, while the side is too long.
 */
static void trim_grid(struct finder *f, struct extent *e, int want_i, int want_j)
{
	while (e->i1 - e->i0 + 1 > want_i) {
		int a = line_count(f, e, 1, e->i0), b = line_count(f, e, 1, e->i1);
		int len = e->j1 - e->j0 + 1;

		if ((a <= b ? a : b) * 2 >= len)
			break;
		if (a <= b)
			line_drop(f, e, 1, e->i0++);
		else
			line_drop(f, e, 1, e->i1--);
	}
	while (e->j1 - e->j0 + 1 > want_j) {
		int a = line_count(f, e, 0, e->j0), b = line_count(f, e, 0, e->j1);
		int len = e->i1 - e->i0 + 1;

		if ((a <= b ? a : b) * 2 >= len)
			break;
		if (a <= b)
			line_drop(f, e, 0, e->j0++);
		else
			line_drop(f, e, 0, e->j1--);
	}
}

void catacal_corner_options_default(struct catacal_corner_options *o, int cols, int rows)
{
	if (!o)
		return;
	memset(o, 0, sizeof *o);
	o->cols = cols;
	o->rows = rows;
	o->blur_px = 1.0;
	o->min_contrast = 20.0;
	o->min_response = 0.5;
	o->max_candidates = 6000;
}

static int grey_float(const struct catacal_image *img, struct fimg *out)
{
	struct catacal_image g = {0, 0, 0, CATACAL_PIXFMT_GREY8, NULL};
	const struct catacal_image *src = img;
	int rc = CATACAL_OK, x, y;

	if (img->format != CATACAL_PIXFMT_GREY8) {
		rc = catacal_image_alloc(&g, CATACAL_PIXFMT_GREY8, img->width, img->height);
		if (rc)
			return rc;
		rc = catacal_image_convert(img, 65535, &g);
		if (rc) {
			catacal_image_free(&g);
			return rc;
		}
		src = &g;
	}
	out->w = img->width;
	out->h = img->height;
	out->p = malloc((size_t)out->w * (size_t)out->h * sizeof *out->p);
	if (!out->p)
		rc = CATACAL_E_NOMEM;
	else
		for (y = 0; y < out->h; y++)
			for (x = 0; x < out->w; x++)
				out->p[(size_t)y * out->w + x] = src->data[(size_t)y * src->stride + x];
	catacal_image_free(&g);
	return rc;
}

int catacal_corners_find(const struct catacal_image *img, const struct catacal_corner_options *o,
                         struct catacal_corner_view *view, struct catacal_corner_info *info,
                         struct catacal_diag *diag)
{
	struct finder f;
	struct catacal_corner_info inf;
	struct node *best = NULL, *spare = NULL;
	struct extent ext, bext = {0, 0, 0, 0, 0};
	int rc, k, seeds = 0, cols, rows;

	catacal_diag_clear(diag);
	memset(&inf, 0, sizeof inf);
	if (info)
		memset(info, 0, sizeof *info);
	if (!img || !o || !view)
		return catacal_diag_set(diag, CATACAL_E_INVAL, "corners: no image, options or output");
	view->n = 0;
	view->corners = NULL;
	rc = catacal_image_check(img);
	if (rc)
		return catacal_diag_set(diag, rc, "corners: invalid image view: %s",
		                        catacal_strerror(rc));
	if (o->cols < 2 || o->cols > CATACAL_CORNERS_MAX_SIDE || o->rows < 2 ||
	    o->rows > CATACAL_CORNERS_MAX_SIDE || !(o->blur_px >= 0.3 && o->blur_px <= 10.0) ||
	    !(o->min_contrast > 0.0 && o->min_contrast <= 255.0) ||
	    !(o->min_response >= 0.0 && o->min_response < 1e6) || o->max_candidates < 1 ||
	    o->max_candidates > 1000000)
		return catacal_diag_set(diag, CATACAL_E_CORNERS_OPTIONS,
		                        "corners: options out of range: board %dx%d (2 .. %d a side), "
		                        "blur %g px (0.3 .. 10), contrast %g (0 .. 255], response "
		                        "%g (>= 0), candidates %d (1 .. 1000000)",
		                        o->cols, o->rows, CATACAL_CORNERS_MAX_SIDE, o->blur_px,
		                        o->min_contrast, o->min_response, o->max_candidates);
	if (img->width < 16 || img->height < 16)
		return catacal_diag_set(diag, CATACAL_E_CORNERS_NONE,
		                        "corners: a %dx%d image is too small to hold a board",
		                        img->width, img->height);
	memset(&f, 0, sizeof f);
	f.o = o;
	rc = grey_float(img, &f.raw);
	if (rc)
		goto nomem;
	f.blur.w = f.raw.w;
	f.blur.h = f.raw.h;
	f.blur.p = malloc((size_t)f.raw.w * (size_t)f.raw.h * sizeof *f.blur.p);
	if (!f.blur.p || gauss_blur(&f.raw, &f.blur, o->blur_px))
		goto nomem;
	rc = find_saddles(&f, &inf);
	if (rc)
		goto nomem;
	if (f.nsd < 4) {
		rc = catacal_diag_set(diag, CATACAL_E_CORNERS_NONE,
		                      "corners: no checkerboard: %d saddle points in the image "
		                      "(%d candidates)",
		                      f.nsd, inf.candidates);
		goto out;
	}
	qsort(f.sd, (size_t)f.nsd, sizeof *f.sd, by_saddle_resp);
	f.hcell = 8;
	f.hw = f.raw.w / f.hcell + 1;
	f.hh = f.raw.h / f.hcell + 1;
	f.hash_head = malloc((size_t)f.hw * (size_t)f.hh * sizeof *f.hash_head);
	f.hash_next = malloc((size_t)f.nsd * 2 * sizeof *f.hash_next);
	f.grid = malloc((size_t)GRID_SIDE * GRID_SIDE * sizeof *f.grid);
	best = malloc((size_t)GRID_SIDE * GRID_SIDE * sizeof *best);
	spare = malloc((size_t)GRID_SIDE * GRID_SIDE * sizeof *spare);
	if (!f.hash_head || !f.hash_next || !f.grid || !best || !spare)
		goto nomem;
	hash_build(&f);
	/* the saddles in a grown grid are not tried as seeds again */
	{
		unsigned char *tried = calloc((size_t)f.nsd, 1);
		int nsd0 = f.nsd;

		if (!tried)
			goto nomem;
		for (k = 0; k < nsd0 && seeds < MAX_SEEDS; k++) {
			int n, ni, nj, wi, wj, k2, fits;

			if (tried[k])
				continue;
			seeds++;
			n = grow(&f, k, &ext);
			if (n < 0) {
				free(tried);
				goto nomem;
			}
			if (n < 4)
				continue;
			{
				int i, j;

				for (j = ext.j0; j <= ext.j1; j++)
					for (i = ext.i0; i <= ext.i1; i++) {
						struct node *nd = at(&f, i, j);

						if (nd->s >= 0 && nd->s < nsd0)
							tried[nd->s] = 1;
					}
			}
			ni = ext.i1 - ext.i0 + 1;
			nj = ext.j1 - ext.j0 + 1;
			/* the board's long side along the grid's long side */
			if ((ni >= nj) == (o->cols >= o->rows)) {
				wi = o->cols;
				wj = o->rows;
			} else {
				wi = o->rows;
				wj = o->cols;
			}
			/* a grid longer than the board both ways round (a spurious line on a nearly
			 * square board): the orientation whose trimming makes it fit */
			if (o->cols != o->rows && (ni > wi || nj > wj)) {
				struct extent e0 = ext;

				memcpy(spare, f.grid, (size_t)GRID_SIDE * GRID_SIDE * sizeof *spare);
				trim_grid(&f, &ext, wi, wj);
				if (ext.i1 - ext.i0 + 1 > wi || ext.j1 - ext.j0 + 1 > wj) {
					memcpy(f.grid, spare, (size_t)GRID_SIDE * GRID_SIDE * sizeof *spare);
					ext = e0;
					k2 = wi;
					wi = wj;
					wj = k2;
				}
			}
			trim_grid(&f, &ext, wi, wj);
			fill_grid(&f, &ext, wi, wj);
			trim_grid(&f, &ext, wi, wj);
			/* the sub-pixel saddles added may have grown the hash's array */
			{
				int *hn = realloc(f.hash_next, (size_t)(f.nsd + 1) * sizeof *hn);

				if (!hn) {
					free(tried);
					goto nomem;
				}
				f.hash_next = hn;
				hash_build(&f);
			}
			ni = ext.i1 - ext.i0 + 1;
			nj = ext.j1 - ext.j0 + 1;
			fits = (ni == o->cols && nj == o->rows) || (ni == o->rows && nj == o->cols);
			if (ext.n > bext.n) {
				save_grid(&f, best);
				bext = ext;
			}
			if (fits && ext.n == o->cols * o->rows)
				break;
		}
		free(tried);
	}
	inf.seeds = seeds;
	inf.grid_cols = bext.n ? bext.i1 - bext.i0 + 1 : 0;
	inf.grid_rows = bext.n ? bext.j1 - bext.j0 + 1 : 0;
	inf.grid_corners = bext.n;
	if (bext.n < 4) {
		rc = catacal_diag_set(diag, CATACAL_E_CORNERS_NONE,
		                      "corners: no checkerboard: %d saddle points, none joined into "
		                      "a grid (%d seeds tried)",
		                      f.nsd, seeds);
		goto out;
	}
	cols = inf.grid_cols;
	rows = inf.grid_rows;
	if (!((cols == o->cols && rows == o->rows) || (cols == o->rows && rows == o->cols))) {
		int larger = (cols > o->cols && cols > o->rows) || (rows > o->cols && rows > o->rows) ||
		             cols * rows > o->cols * o->rows;

		rc = catacal_diag_set(diag, larger ? CATACAL_E_CORNERS_SIZE : CATACAL_E_CORNERS_PARTIAL,
		                      larger ? "corners: the grid found spans %dx%d corners (%d found), "
		                               "more than the %dx%d board: wrong board size?"
		                             : "corners: only part of the board: a grid of %dx%d "
		                               "corners (%d found), the board has %dx%d",
		                      cols, rows, bext.n, o->cols, o->rows);
		goto out;
	}
	if (bext.n < o->cols * o->rows && !o->allow_partial) {
		rc = catacal_diag_set(diag, CATACAL_E_CORNERS_PARTIAL,
		                      "corners: only part of the board: %d of its %d corners found "
		                      "(grid %dx%d)",
		                      bext.n, o->cols * o->rows, cols, rows);
		goto out;
	}
	/* label: i along the board's cols; of the symmetric labellings the one whose corner
	 * (0, 0) is nearest to the image's top-left pixel */
	{
		int transpose = !(cols == o->cols && rows == o->rows), flip, bestflip = 0, i, j, n = 0;
		double bestd = 1e300;

		for (flip = 0; flip < (o->cols == o->rows ? 8 : 4); flip++) {
			int gi = (flip & 1) ? bext.i1 : bext.i0, gj = (flip & 2) ? bext.j1 : bext.j0;
			const struct node *nd =
			        &best[(size_t)(gj + GRID_HALF) * GRID_SIDE + (size_t)(gi + GRID_HALF)];

			if (nd->s >= 0) {
				double d = f.sd[nd->s].x + f.sd[nd->s].y;

				if (d < bestd) {
					bestd = d;
					bestflip = flip;
				}
			}
		}
		view->corners = calloc((size_t)bext.n, sizeof *view->corners);
		if (!view->corners)
			goto nomem;
		for (j = bext.j0; j <= bext.j1; j++)
			for (i = bext.i0; i <= bext.i1; i++) {
				const struct node *nd =
				        &best[(size_t)(j + GRID_HALF) * GRID_SIDE + (size_t)(i + GRID_HALF)];
				int li = (bestflip & 1) ? bext.i1 - i : i - bext.i0;
				int lj = (bestflip & 2) ? bext.j1 - j : j - bext.j0;
				int tr = bestflip >= 4 ? !transpose : transpose;
				struct catacal_corner *c;
				double x, y, sg = 0.0, sp;

				if (nd->s < 0)
					continue;
				c = &view->corners[n++];
				c->i = tr ? lj : li;
				c->j = tr ? li : lj;
				x = f.sd[nd->s].x;
				y = f.sd[nd->s].y;
				sp = nd->si < nd->sj ? nd->si : nd->sj;
				if (refine_scaled(&f.raw, &x, &y, clampd(0.08 * sp, o->blur_px, 6.0), &sg) &&
				    hypot(x - f.sd[nd->s].x, y - f.sd[nd->s].y) < 1.5) {
					c->u = x;
					c->v = y;
					c->sigma = SIGMA_SCALE * sg;
				} else {
					c->u = f.sd[nd->s].x;
					c->v = f.sd[nd->s].y;
					c->sigma = 0.0;
					inf.unrefined++;
				}
				c->u = clampd(c->u, -0.5, img->width - 0.5);
				c->v = clampd(c->v, -0.5, img->height - 0.5);
			}
		view->n = n;
	}
	rc = CATACAL_OK;
	goto out;
nomem:
	rc = catacal_diag_set(diag, CATACAL_E_NOMEM, "corners: out of memory");
	free(view->corners);
	view->corners = NULL;
	view->n = 0;
out:
	if (info)
		*info = inf;
	free(f.raw.p);
	free(f.blur.p);
	free(f.sd);
	free(f.hash_head);
	free(f.hash_next);
	free(f.grid);
	free(best);
	free(spare);
	return rc;
}
