/*
 * Stages 1 and 2 of the detector (the paper's section 4): the fuzzy classification of the
 * gray levels, and the central dark disc (the camera's own reflection) that gives the
 * initial centre, its radius and the blur of its edge.
 */
#include <string.h>

#include "internal.h"
#include "../linalg.h"

/* ---- 1. fuzzy classification -------------------------------------------------------- */

/*
 * The paper gives dark (its lines) the value 1 and white 0, "which amounts to inverting the
 * gray levels". We do the same through a table built from the histogram: membership 1 at
 * or below the dark level (2nd percentile), 0 at or above the paper level less three noise
 * sigmas (the 98th percentile is the brightest paper), linear between. Pixels of clean
 * paper then vote nothing, which also spares the accumulators most of the work.
 */
int catacal__detect_classify(struct detect_ctx *c)
{
	const struct catacal_image *img = c->img;
	struct catacal_detect_result *r = c->r;
	struct ws *w = &c->w;
	uint32_t hist[256], dh[256];
	uint64_t n = 0, nd = 0, acc;
	int x, y, g, dark = 0, bright = 255;
	double sigma, white, med;

	for (g = 0; g < 256; g++)
		hist[g] = dh[g] = 0;
	for (y = 0; y < img->height; y++) {
		const uint8_t *row = img->data + (size_t)y * (size_t)img->stride;

		for (x = 0; x < img->width; x++)
			hist[row[x]]++;
		if (y & 1)
			continue;
		for (x = 0; x + 1 < img->width; x++) {
			int d = row[x + 1] - row[x];

			dh[d < 0 ? -d : d]++;
		}
	}
	n = (uint64_t)img->width * (uint64_t)img->height;
	for (g = 0; g < 256; g++)
		nd += dh[g];
	/* percentiles */
	for (acc = 0, g = 0; g < 256; g++) {
		acc += hist[g];
		if (acc * 100 >= n * 2) {
			dark = g;
			break;
		}
	}
	for (acc = 0, g = 255; g >= 0; g--) {
		acc += hist[g];
		if (acc * 100 >= n * 2) {
			bright = g;
			break;
		}
	}
	/* noise: median |horizontal difference| (interpolated within its bin) of N(0, 2 s^2)
	 * is 0.6745 sqrt(2) s; edges are too few to move the median */
	med = 0.0;
	if (nd > 0) {
		for (acc = 0, g = 0; g < 256; g++) {
			if ((acc + dh[g]) * 2 >= nd) {
				med = g + ((double)nd / 2.0 - (double)acc) / (double)dh[g] - 0.5;
				break;
			}
			acc += dh[g];
		}
	}
	sigma = med > 0.0 ? med / (0.6745 * 1.4142135623730951) : 0.0;
	r->dark_level = dark;
	r->bright_level = bright;
	r->noise_sigma = sigma;
	r->count[CATACAL_DETECT_STAGE_CLASSIFY] = (int)(n > 0x7fffffff ? 0x7fffffff : n);
	if ((double)(bright - dark) < 16.0 || (double)(bright - dark) < 6.0 * sigma)
		return fail(r, CATACAL_DETECT_STAGE_CLASSIFY, CATACAL_E_DETECT_CONTRAST,
		            "the dark and bright gray levels (2nd and 98th percentiles) are closer than "
		            "16 levels or 6 noise sigmas",
		            bright - dark, (int)(16.0 > 6.0 * sigma ? 16.0 : 6.0 * sigma + 0.5));
	white = bright - 3.0 * sigma;
	if (white < 0.5 * (dark + bright))
		white = 0.5 * (dark + bright);
	for (g = 0; g < 256; g++) {
		double mu = (white - g) / (white - dark);

		mu = mu < 0.0 ? 0.0 : mu > 1.0 ? 1.0 : mu;
		w->lut[g] = (uint8_t)(255.0 * mu + 0.5);
	}
	return CATACAL_OK;
}

/* ---- 2. the central disc ------------------------------------------------------------ */

/* Lower quartile of a[0..n-1] (reorders a; a small insertion sort, n <= 64). */
static float select_quartile(float *a, int n)
{
	int i, j;

	for (i = 1; i < n; i++) {
		float v = a[i];

		for (j = i - 1; j >= 0 && a[j] > v; j--)
			a[j + 1] = a[j];
		a[j + 1] = v;
	}
	return a[n / 4];
}

/*
 * The paper takes the barycentre of the central dark zone. That zone is not isolated: the
 * radial lines, and any occluder, are dark and touch it, and would pull a pixel barycentre.
 * We find the disc as the most "inner" dark point (largest chamfer distance to any
 * non-dark cell on a coarse grid) that is round (the distance falls off in every
 * direction, which a wedge or a ring does not do), then cast 64 rays from it to its edge
 * and fit a circle robustly to the edge points. For a uniform disc that circle's centre
 * is its barycentre.
 */
#define DISC_RAYS 64
#define DISC_CANDIDATES 16

static void chamfer(uint16_t *d, int gw, int gh)
{
	int x, y;

	/* dark cells start "far"; cells beyond the grid count as not dark, so a border cell
	 * is at most one cell (3) from the outside */
	for (y = 0; y < gh; y++)
		for (x = 0; x < gw; x++) {
			uint16_t *c = &d[y * gw + x];
			unsigned v;

			if (!*c)
				continue;
			if (x == 0 || y == 0 || x == gw - 1 || y == gh - 1) {
				*c = 3;
				continue;
			}
			v = *c;
			if (d[y * gw + x - 1] + 3u < v)
				v = d[y * gw + x - 1] + 3u;
			if (d[(y - 1) * gw + x] + 3u < v)
				v = d[(y - 1) * gw + x] + 3u;
			if (d[(y - 1) * gw + x - 1] + 4u < v)
				v = d[(y - 1) * gw + x - 1] + 4u;
			if (d[(y - 1) * gw + x + 1] + 4u < v)
				v = d[(y - 1) * gw + x + 1] + 4u;
			*c = (uint16_t)v;
		}
	for (y = gh - 2; y >= 1; y--)
		for (x = gw - 2; x >= 1; x--) {
			uint16_t *c = &d[y * gw + x];
			unsigned v = *c;

			if (!v)
				continue;
			if (d[y * gw + x + 1] + 3u < v)
				v = d[y * gw + x + 1] + 3u;
			if (d[(y + 1) * gw + x] + 3u < v)
				v = d[(y + 1) * gw + x] + 3u;
			if (d[(y + 1) * gw + x + 1] + 4u < v)
				v = d[(y + 1) * gw + x + 1] + 4u;
			if (d[(y + 1) * gw + x - 1] + 4u < v)
				v = d[(y + 1) * gw + x - 1] + 4u;
			*c = (uint16_t)v;
		}
}

/* Chamfer distance at a grid point (0 outside). */
static unsigned grid_at(const struct ws *w, int x, int y)
{
	if (x < 0 || y < 0 || x >= w->gw || y >= w->gh)
		return 0;
	return w->grid[y * w->gw + x];
}

/* The distance falls off around (x, y) in at least 14 of 16 directions. */
static int grid_round(const struct ws *w, int x, int y, unsigned peak)
{
	double rho = 0.5 * (double)peak / 3.0; /* cells */
	int k, ok = 0;

	if (rho < 1.0)
		rho = 1.0;
	for (k = 0; k < 16; k++) {
		double a = TWO_PI * k / 16.0;
		int gx = (int)cc_floor(x + rho * cos(a) + 0.5), gy = (int)cc_floor(y + rho * sin(a) + 0.5);

		if ((double)grid_at(w, gx, gy) <= (double)peak - 0.5 * 3.0 * rho)
			ok++;
	}
	return ok >= 14;
}

/* Edge of the disc from centre (cx, cy) with a guessed radius; robust circle fit. */
static int disc_edge(const struct catacal_image *img, const struct catacal_detect_result *r,
                     double cx, double cy, double rguess, double *ox, double *oy, double *orad,
                     int *nkept)
{
	double er[DISC_RAYS], ex[DISC_RAYS], ey[DISC_RAYS], level, inner = 0.0, sorted[DISC_RAYS];
	int k, n = 0, it, i, j, cnt = 0;
	uint8_t keep[DISC_RAYS];

	/* the disc's own level: mean of a small square at the centre */
	for (j = -1; j <= 1; j++)
		for (i = -1; i <= 1; i++) {
			double x = cx + i * 0.3 * rguess, y = cy + j * 0.3 * rguess;

			if (!inside(img, x, y))
				return -1;
			inner += bilinear(img, x, y);
			cnt++;
		}
	inner /= cnt;
	/* first crossing of a quarter of the way to the brightest level on the ray (read on
	 * each ray: under a one-sided light the paper's level varies around the disc), then
	 * the half-way crossing between the disc and what lies just outside it (paper, or the
	 * gray background below the printed band, which rings the disc when k is small) */
	for (k = 0; k < DISC_RAYS; k++) {
		double a = TWO_PI * k / DISC_RAYS, ux = cos(a), uy = sin(a), prev = inner, t, g = inner,
		       top = inner;

		er[k] = -1.0;
		for (t = 0.5; t < 3.0 * rguess + 4.0; t += 0.5) {
			double x = cx + t * ux, y = cy + t * uy;

			if (!inside(img, x, y))
				break;
			g = bilinear(img, x, y);
			if (g > top)
				top = g;
		}
		if (!(top - inner >= 4.0 * r->noise_sigma && top - inner >= 4.0))
			continue;
		level = inner + 0.25 * (top - inner);
		g = inner;
		for (t = 0.5; t < 3.0 * rguess + 4.0; t += 0.5) {
			double x = cx + t * ux, y = cy + t * uy;

			if (!inside(img, x, y))
				break;
			g = bilinear(img, x, y);
			if (g >= level)
				break;
			prev = g;
		}
		if (g >= level && t < 3.0 * rguess + 4.0) {
			double out = g, half, t1 = t, x, y, gp = prev;
			int s;

			/* the outside level: where the rise ends, within 4 px */
			for (s = 1; s <= 8; s++) {
				x = cx + (t1 + 0.5 * s) * ux;
				y = cy + (t1 + 0.5 * s) * uy;
				if (!inside(img, x, y))
					break;
				g = bilinear(img, x, y);
				if (g <= out + 1.0)
					break;
				out = g;
			}
			half = 0.5 * (inner + out);
			/* the half-way crossing, searched from 2 px inside the first crossing */
			t = t1 - 2.0 > 0.5 ? t1 - 2.0 : 0.5;
			gp = -1.0;
			for (; t < t1 + 4.0; t += 0.25) {
				x = cx + t * ux;
				y = cy + t * uy;
				if (!inside(img, x, y))
					break;
				g = bilinear(img, x, y);
				if (gp >= 0.0 && gp < half && g >= half) {
					er[k] = t - 0.25 + 0.25 * (half - gp) / (g - gp);
					break;
				}
				gp = g;
			}
		}
		if (er[k] > 0.0) {
			ex[n] = cx + er[k] * ux;
			ey[n] = cy + er[k] * uy;
			sorted[n] = er[k];
			n++;
		}
	}
	if (n < DISC_RAYS / 2)
		return -1;
	/* median ray length; rays into lines and occluders are longer */
	for (i = 1; i < n; i++) {
		double v = sorted[i];

		for (j = i - 1; j >= 0 && sorted[j] > v; j--)
			sorted[j + 1] = sorted[j];
		sorted[j + 1] = v;
	}
	{
		double med = sorted[n / 2];

		for (k = 0; k < n; k++) {
			double rr = cc_sqrt((ex[k] - cx) * (ex[k] - cx) + (ey[k] - cy) * (ey[k] - cy));

			keep[k] = cc_fabs(rr - med) <= 0.15 * med + 1.0;
		}
	}
	/* Kasa circle fit, then Hinich-Talwar-style rejection, a few rounds */
	for (it = 0; it < 5; it++) {
		double ata[9] = {0}, atb[3] = {0}, row[3], res[DISC_RAYS], mad[DISC_RAYS], s;
		int m = 0, changed = 0;

		for (k = 0; k < n; k++) {
			if (!keep[k])
				continue;
			row[0] = ex[k] - cx;
			row[1] = ey[k] - cy;
			row[2] = 1.0;
			catacal__la_accumulate(ata, atb, row, row[0] * row[0] + row[1] * row[1], 1.0,
			                      3);
			m++;
		}
		if (m < DISC_RAYS / 3 || catacal__la_cholesky(ata, 3))
			return -1;
		catacal__la_cholesky_solve(ata, 3, atb);
		*ox = cx + 0.5 * atb[0];
		*oy = cy + 0.5 * atb[1];
		s = atb[2] + 0.25 * (atb[0] * atb[0] + atb[1] * atb[1]);
		if (!(s > 0.0))
			return -1;
		*orad = cc_sqrt(s);
		for (k = 0, m = 0; k < n; k++) {
			res[k] = cc_sqrt((ex[k] - *ox) * (ex[k] - *ox) + (ey[k] - *oy) * (ey[k] - *oy)) -
			         *orad;
			mad[m++] = cc_fabs(res[k]);
		}
		for (i = 1; i < m; i++) {
			double v = mad[i];

			for (j = i - 1; j >= 0 && mad[j] > v; j--)
				mad[j + 1] = mad[j];
			mad[j + 1] = v;
		}
		s = 1.4826 * mad[m / 2];
		if (s < 0.05)
			s = 0.05;
		for (k = 0; k < n; k++) {
			uint8_t kk = cc_fabs(res[k]) <= 3.0 * s;

			changed |= kk != keep[k];
			keep[k] = kk;
		}
		if (!changed)
			break;
	}
	/* a disc is round: its edge fits a circle to a fraction of a pixel (a square blob of
	 * dark texture does not) */
	*nkept = 0;
	{
		double ss = 0.0;

		for (k = 0; k < n; k++)
			if (keep[k]) {
				double d = cc_sqrt((ex[k] - *ox) * (ex[k] - *ox) + (ey[k] - *oy) * (ey[k] - *oy)) -
				           *orad;

				ss += d * d;
				*nkept += 1;
			}
		if (*nkept < DISC_RAYS / 2 || cc_sqrt(ss / *nkept) > 0.3 + 0.03 * *orad)
			return -1;
	}
	return 0;
}

/*
 * Blur of the disc's edge: on rays whose edge is where the circle says, the distance
 * between the 25 % and 75 % crossings of a blurred step is 1.349 sigma for a Gaussian.
 * The profile spans +-3 px about the edge (a circle of the pattern can lie just outside
 * it and widen some rays): the lower quartile over the rays, or 0.7 px if too few rays
 * qualify.
 */
static double disc_blur(const struct catacal_image *img, double cx, double cy, double rad,
                        float *scratch)
{
	int k, n = 0;

	for (k = 0; k < DISC_RAYS; k++) {
		double a = TWO_PI * (k + 0.5) / DISC_RAYS, ux = cos(a), uy = sin(a), lo, hi, t25 = -1.0,
		       t75 = -1.0, t50 = -1.0, prev;
		float g[25];
		int i;

		if (!catacal__detect_profile(img, cx, cy, ux, uy, rad - 3.0, 0.25, 25, g))
			continue;
		lo = hi = g[0];
		for (i = 0; i < 25; i++) {
			if (g[i] < lo)
				lo = g[i];
			if (g[i] > hi)
				hi = g[i];
		}
		if (!(hi - lo > 10.0))
			continue;
		prev = g[0];
		for (i = 1; i < 25; i++) {
			double l25 = lo + 0.25 * (hi - lo), l50 = lo + 0.5 * (hi - lo),
			       l75 = lo + 0.75 * (hi - lo), x = rad - 3.0 + 0.25 * i;

			if (t25 < 0.0 && g[i] >= l25)
				t25 = x - 0.25 * (g[i] - l25) / (g[i] - prev);
			if (t50 < 0.0 && g[i] >= l50)
				t50 = x - 0.25 * (g[i] - l50) / (g[i] - prev);
			if (t75 < 0.0 && g[i] >= l75) {
				t75 = x - 0.25 * (g[i] - l75) / (g[i] - prev);
				break;
			}
			prev = g[i];
		}
		if (t25 < 0.0 || t75 < 0.0 || cc_fabs(t50 - rad) > 1.0)
			continue;
		scratch[n++] = (float)((t75 - t25) / 1.349);
	}
	if (n < DISC_RAYS / 4)
		return 0.7;
	return select_quartile(scratch, n);
}

/*
 * The dark cells at one threshold: a cell is dark if the mean of its f x f block is below
 * thr (block sums in the float scratch: exact, gw <= its length); then the chamfer
 * distances.
 */
static void grid_dark(const struct catacal_image *img, struct ws *w, double thr)
{
	int f = w->gf, gx, gy;

	for (gy = 0; gy < w->gh; gy++) {
		int y0 = gy * f, y1 = y0 + f < img->height ? y0 + f : img->height, x, y;
		float *sum = w->scratch;

		for (gx = 0; gx < w->gw; gx++)
			sum[gx] = 0.0f;
		for (y = y0; y < y1; y++) {
			const uint8_t *row = img->data + (size_t)y * (size_t)img->stride;

			for (x = 0; x < img->width; x++)
				sum[x / f] += (float)row[x];
		}
		for (gx = 0; gx < w->gw; gx++) {
			int cw = (gx + 1) * f <= img->width ? f : img->width - gx * f;

			w->grid[gy * w->gw + gx] = (double)sum[gx] < thr * cw * (y1 - y0) ? 60000u : 0u;
		}
	}
	chamfer(w->grid, w->gw, w->gh);
}

/*
 * The candidates on the grid: the round local maxima of the distance within the search
 * radius, the DISC_CANDIDATES deepest first into tried[][] (grid x, y, distance). The
 * deepest dark cells alone are not enough: when the band is small in a dark frame, the
 * background around it is dark and deeper than the disc, and its ridges would use up
 * every try.
 */
static int grid_candidates(const struct catacal_image *img, const struct ws *w, double search,
                           double min_radius, double tried[DISC_CANDIDATES][3])
{
	double icx = 0.5 * (img->width - 1), icy = 0.5 * (img->height - 1);
	int f = w->gf, gx, gy, n = 0;

	for (gy = 0; gy < w->gh; gy++) {
		double cy = (gy + 0.5) * f - 0.5 - icy;

		for (gx = 0; gx < w->gw; gx++) {
			double cx = (gx + 0.5) * f - 0.5 - icx;
			unsigned v = w->grid[gy * w->gw + gx];
			int k, dx, dy, is_max = 1;

			if (v == 0 || (double)v / 3.0 * f < min_radius ||
			    cx * cx + cy * cy > search * search)
				continue;
			if (n == DISC_CANDIDATES && (double)v <= tried[n - 1][2])
				continue;
			for (dy = -1; dy <= 1 && is_max; dy++)
				for (dx = -1; dx <= 1; dx++) {
					unsigned u = grid_at(w, gx + dx, gy + dy);

					/* plateaus: the first cell in scan order stands for them */
					if (u > v || (u == v && (dy < 0 || (dy == 0 && dx < 0)))) {
						is_max = 0;
						break;
					}
				}
			if (!is_max || !grid_round(w, gx, gy, v))
				continue;
			/* insert by decreasing depth */
			k = n < DISC_CANDIDATES ? n++ : DISC_CANDIDATES - 1;
			for (; k > 0 && tried[k - 1][2] < (double)v; k--) {
				tried[k][0] = tried[k - 1][0];
				tried[k][1] = tried[k - 1][1];
				tried[k][2] = tried[k - 1][2];
			}
			tried[k][0] = gx;
			tried[k][1] = gy;
			tried[k][2] = (double)v;
		}
	}
	return n;
}

/*
 * The thresholds of the coarse grid, as fractions of the way from the dark level to the
 * bright one: the midpoint first, then lower ones. Under a one-sided light the paper on
 * the dim side is below the midpoint (a light ratio of 30 puts it at 1/30 of the bright
 * paper) and the disc merges with it there; at some lower threshold the disc is a dark
 * island again. Each level's candidates are checked by disc_edge(), whose levels are
 * read on each ray (nothing global decides).
 */
#define DISC_LEVELS 5

int catacal__detect_disc(struct detect_ctx *c)
{
	const struct catacal_image *img = c->img;
	const struct catacal_detect_params *p = c->p;
	struct catacal_detect_result *r = c->r;
	struct ws *w = &c->w;
	int cand, f, level, ntried = 0, total = 0;
	double search, tried[DISC_CANDIDATES][3], frac = 0.5;

	f = w->gf;
	search = p->centre_search * 0.5 * (img->width < img->height ? img->width : img->height);
	for (level = 0; level < DISC_LEVELS; level++, frac *= 0.5) {
		double thr = r->dark_level + frac * (r->bright_level - r->dark_level);

		/* a threshold within 3 noise sigmas of the dark level is noise */
		if (level > 0 && thr < r->dark_level + 3.0 * r->noise_sigma)
			break;
		grid_dark(img, w, thr);
		ntried = grid_candidates(img, w, search, p->disc_min_radius_px, tried);
		total += ntried;
		for (cand = 0; cand < ntried; cand++) {
			int nkept;
			double px, py, ox, oy, orad, rguess = tried[cand][2] / 3.0 * f;

			px = (tried[cand][0] + 0.5) * f - 0.5;
			py = (tried[cand][1] + 0.5) * f - 0.5;
			if (disc_edge(img, r, px, py, rguess, &ox, &oy, &orad, &nkept))
				continue;
			/* a second pass from the fitted centre makes the rays radial */
			if (disc_edge(img, r, ox, oy, orad, &ox, &oy, &orad, &nkept))
				continue;
			if (orad < p->disc_min_radius_px)
				continue;
			r->centre_init[0] = ox;
			r->centre_init[1] = oy;
			r->disc_radius = orad;
			r->blur_px = disc_blur(img, ox, oy, orad, w->scratch);
			r->count[CATACAL_DETECT_STAGE_DISC] = nkept;
			return CATACAL_OK;
		}
	}
	return fail(r, CATACAL_DETECT_STAGE_DISC, CATACAL_E_DETECT_NO_DISC,
	            "no round dark region of at least disc_min_radius_px near the image centre",
	            total, 1);
}
