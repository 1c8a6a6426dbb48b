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
	out->width = (double)(b - a + 1) * ds;
	return 1;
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
