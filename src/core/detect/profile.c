/*
 * Profiles across a curve and the dark ridge on them: what every fit sample of the
 * detector is (DESIGN.md 4, "Detection as built").
 *
 * The fits do not use thresholded pixels (the paper keeps "the darkest pixels" of a zone
 * and fits them): across the zone, at every step along the line or circle, a short
 * profile is sampled (bilinear, PROF_DS apart), its darkest sample is located, and the
 * sample is the darkness-weighted centroid of the dark ridge around it (darkness above the
 * local paper level, which is read on both flanks). A profile is kept only when the ridge
 * is darker than its flanks by min_contrast and the flanks agree: that rejects the
 * line/circle crossings (the whole profile is dark there), the occluders and the
 * background beyond the pattern, which the paper left to the robust fit alone. The
 * centroid of a blurred, symmetric ridge is its centre line, to a small fraction of a
 * pixel, where a set of thresholded pixels is not.
 */
#include "internal.h"

int catacal__detect_profile(const struct catacal_image *img, double px, double py, double ux,
                            double uy, double t0, double ds, int n, float *out)
{
	double x0 = px + t0 * ux, y0 = py + t0 * uy, x1 = x0 + (n - 1) * ds * ux,
	       y1 = y0 + (n - 1) * ds * uy;
	int k;

	const uint8_t *d = img->data;
	size_t st = (size_t)img->stride;
	double dx = ds * ux, dy = ds * uy, x = x0, y = y0;

	if (!inside(img, x0, y0) || !inside(img, x1, y1))
		return 0;
	for (k = 0; k < n; k++, x += dx, y += dy) {
		int ix = (int)x, iy = (int)y;
		float fx = (float)(x - ix), fy = (float)(y - iy);
		const uint8_t *q = d + (size_t)iy * st + (size_t)ix;
		float top = q[0] + fx * (float)(q[1] - q[0]);
		float bot = q[st] + fx * (float)(q[st + 1] - q[st]);

		out[k] = top + fy * (bot - top);
	}
	return 1;
}

static double mean_of(const float *g, int a, int b) /* [a, b) */
{
	double s = 0.0;
	int k;

	for (k = a; k < b; k++)
		s += g[k];
	return s / (double)(b - a);
}

/*
 * Locate the dark ridge whose darkest sample lies in [klo, khi] of g[0..n-1] (samples at
 * t = t0 + k ds). Returns 1 and fills *out when the ridge is darker than its flanks by
 * min_contrast and the flanks agree to half the contrast; 0 otherwise.
 */
int catacal__detect_ridge_find(const float *g, int n, double t0, double ds, int klo, int khi,
                               double min_contrast, double margin, struct ridge *out)
{
	int m = (int)(margin / ds + 0.999), nb = (int)(PROF_BASE / ds + 0.5), kmin, a, b, lo, hi,
	    it, k;
	double gmin, gmax, bl, br, c0, level, cen = 0.0, contrast;

	if (nb < 1)
		nb = 1;
	if (klo < 0)
		klo = 0;
	if (khi > n - 1)
		khi = n - 1;
	if (klo > khi || n < 2 * nb + 3)
		return 0;
	kmin = klo;
	for (k = klo + 1; k <= khi; k++)
		if (g[k] < g[kmin])
			kmin = k;
	gmin = g[kmin];
	gmax = g[0];
	for (k = 1; k < n; k++)
		if (g[k] > gmax)
			gmax = g[k];
	c0 = gmax - gmin;
	if (!(c0 >= min_contrast))
		return 0;
	level = gmin + 0.5 * c0;
	for (a = kmin; a > 0 && g[a - 1] < level; a--)
		;
	for (b = kmin; b < n - 1 && g[b + 1] < level; b++)
		;
	lo = a - m;
	hi = b + m;
	for (it = 0; it < 3; it++) {
		double sw = 0.0, swk = 0.0, half;

		if (lo - nb < 0 || hi + nb > n - 1)
			return 0;
		bl = mean_of(g, lo - nb, lo);
		br = mean_of(g, hi + 1, hi + 1 + nb);
		contrast = (bl < br ? bl : br) - gmin;
		if (!(contrast >= min_contrast) || cc_fabs(bl - br) > 0.5 * contrast)
			return 0;
		for (k = lo; k <= hi; k++) {
			double base = bl + (br - bl) * (double)(k - lo + 1) / (double)(hi - lo + 2);
			double w = base - g[k];

			if (w > 0.0) {
				sw += w;
				swk += w * (double)k;
			}
		}
		if (!(sw > 0.0))
			return 0;
		cen = swk / sw;
		/* next window: symmetric about the centroid */
		half = (cen - lo > hi - cen ? cen - lo : hi - cen);
		lo = (int)cc_floor(cen - half + 0.5);
		hi = (int)cc_floor(cen + half + 0.5);
	}
	out->pos = t0 + cen * ds;
	out->contrast = contrast;
	out->flank_in = bl;
	out->flank_out = br;
	out->width = (double)(b - a + 1) * ds;
	return 1;
}

/*
 * The camera's disc next to a circle (issue 10 item 3). The disc is dark and its edge, a
 * step blurred like everything else, darkens the first pixels outside it, where the
 * innermost circle often lies: a ridge profile there has no paper on its inner flank. The
 * edge is modelled rather than the profile dropped: measured on the profile's own ray (the
 * disc's level D inside it, the paper's P outside, the half-way crossing t_e near where
 * the disc's fitted circle says), the blurred step D + (P - D) Phi((t - t_e) / sigma), with
 * sigma the blur measured on the disc's edge (stage DISC), is taken out of the samples, so
 * that the disc reads as paper. The ridge must then lie outside the edge: its half-contrast
 * extent starts DISC_RIDGE_CLEAR blur sigmas beyond t_e at least (internal.h).
 */

/* Where the ray from (cx, cy) along (ux, uy) leaves the disc's fitted circle; -1 if the
 * ray does not start inside it. */
static double disc_exit(const struct catacal_detect_result *r, double cx, double cy, double ux,
                        double uy)
{
	double wx = cx - r->centre_init[0], wy = cy - r->centre_init[1], b = wx * ux + wy * uy,
	       q = b * b - (wx * wx + wy * wy) + r->disc_radius * r->disc_radius;

	if (!(r->disc_radius > 0.0) || q < 0.0)
		return -1.0;
	return -b + cc_sqrt(q);
}

int catacal__detect_profile_radial(const struct catacal_image *img,
                                   const struct catacal_detect_result *r, double cx, double cy,
                                   double ux, double uy, double t0, int n, float *out,
                                   struct disc_edge *e)
{
	double sigma = r->blur_px > 0.3 ? r->blur_px : 0.3, te0, te, d, pv, half, a, b;
	float fine[64];
	int k, nf, found = 0;

	e->near = 0;
	te0 = disc_exit(r, cx, cy, ux, uy);
	if (te0 < 0.0 || t0 >= te0 + DISC_CLEARANCE_SIGMAS * sigma)
		return catacal__detect_profile(img, cx, cy, ux, uy, t0, PROF_DS, n, out);
	/* the profile must reach beyond the edge's blur, onto paper or the ridge */
	if (t0 + (n - 1) * PROF_DS < te0 + 4.0 * sigma + 2.0 || te0 - 3.0 * sigma - 3.0 < 0.5)
		return 0;
	if (!catacal__detect_profile(img, cx, cy, ux, uy, t0, PROF_DS, n, out))
		return 0;
	/* a first paper level, for the crossing: the second brightest sample beyond the blur */
	a = b = -1.0;
	for (k = 0; k < n; k++)
		if (t0 + k * PROF_DS > te0 + 3.0 * sigma) {
			if (out[k] > a) {
				b = a;
				a = out[k];
			} else if (out[k] > b) {
				b = out[k];
			}
		}
	pv = b >= 0.0 ? b : a;
	/* the disc's level, and the edge's half-way crossing, on a fine profile across it */
	nf = (int)((6.0 * sigma + 5.0) / 0.25) + 1;
	if (nf > 64)
		nf = 64;
	if (!catacal__detect_profile(img, cx, cy, ux, uy, te0 - 3.0 * sigma - 3.0, 0.25, nf, fine))
		return 0;
	d = (fine[0] + fine[4] + fine[8]) / 3.0;
	if (!(pv - d > 0.0))
		return 0;
	half = 0.5 * (d + pv);
	te = 0.0;
	for (k = 9; k < nf; k++)
		if (fine[k - 1] < half && fine[k] >= half) {
			te = te0 - 3.0 * sigma - 3.0 + 0.25 * (k - 1) +
			     0.25 * (half - fine[k - 1]) / (fine[k] - fine[k - 1]);
			found = 1;
			break;
		}
	/* the edge is where the disc's circle says, to the blur and a pixel */
	if (!found || cc_fabs(te - te0) > 2.0 * sigma + 1.0)
		return 0;
	e->near = 1;
	e->te = te;
	e->disc = d;
	e->paper = pv;
	e->sigma = sigma;
	e->t0 = t0;
	return 1;
}

int catacal__detect_ridge_find_disc(const float *g, int n, double t0, double ds, int klo,
                                    int khi, double min_contrast, double margin,
                                    const struct disc_edge *e, float *tmp, struct ridge *out)
{
	double pv;
	int it, k;

	if (!e->near)
		return catacal__detect_ridge_find(g, n, t0, ds, klo, khi, min_contrast, margin, out);
	/* the step added back must leave the disc at the level of the ridge's own flank, which
	 * is what the ridge's baseline reads on the other side: the paper level is that flank,
	 * found again after a first pass (the brightest samples would set it high by the
	 * noise, and tilt the baseline) */
	pv = e->paper;
	for (it = 0; it < 3; it++) {
		for (k = 0; k < n; k++) {
			double z = (t0 + k * ds - e->te) / (e->sigma * 1.4142135623730951);

			tmp[k] = g[k] + (z < 4.0 ? (float)((pv - e->disc) * 0.5 * erfc(z)) : 0.0f);
		}
		if (!catacal__detect_ridge_find(tmp, n, t0, ds, klo, khi, min_contrast, margin, out))
			return 0;
		if (cc_fabs(out->flank_out - pv) < 0.5)
			break;
		pv = out->flank_out;
	}
	return out->pos - 0.5 * out->width >= e->te + DISC_RIDGE_CLEAR * e->sigma;
}

double catacal__detect_ridge_margin(const struct catacal_detect_result *r)
{
	double m = PROF_MARGIN_SIGMAS * r->blur_px;

	return m > PROF_MARGIN_MIN ? m : PROF_MARGIN_MIN;
}

double catacal__detect_min_contrast(const struct catacal_detect_params *p,
                                    const struct catacal_detect_result *r)
{
	double mc = p->min_contrast * (r->bright_level - r->dark_level);

	if (mc < 4.0 * r->noise_sigma)
		mc = 4.0 * r->noise_sigma;
	return mc;
}
