/*
 * Scenes for the detector's robustness tests (see detect_scenes.h).
 */
#include "detect_scenes.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#ifndef M_PI
#define M_PI 3.14159265358979323846
#endif

void dscene_default(struct dscene *s)
{
	memset(s, 0, sizeof *s);
	catacal_model_default(&s->m);
	s->m.u0 = 319.68;
	s->m.v0 = 235.86;
	s->m.k = 3.92;
	s->m.alpha = 391.44;
	s->m.dx = 0.6;
	s->m.dy = -0.4;
	s->m.dz = -3.7;
	s->m.psi = 0.3;
	s->m.aspect = 1.0;
	catacal_pattern_default(&s->pat);
	catacal_render_options_default(&s->o);
	s->o.noise_sigma = 2.0;
	s->o.blur_sigma_px = 0.7;
	s->o.seed = 2;
	s->checker_dist_mm = 150.0;
}

/* Separable Gaussian blur of a w x h float image in place (edges clamped). */
static void gauss(float *img, int w, int h, double sigma)
{
	int rad = (int)ceil(3.5 * sigma), x, y, k, n = w > h ? w : h;
	double *ker, *line;

	if (!(sigma > 0.05))
		return;
	ker = malloc(sizeof *ker * (size_t)(2 * rad + 1));
	line = malloc(sizeof *line * (size_t)n);
	{
		double s = 0.0;

		for (k = -rad; k <= rad; k++)
			s += ker[k + rad] = exp(-0.5 * k * k / (sigma * sigma));
		for (k = 0; k <= 2 * rad; k++)
			ker[k] /= s;
	}
	for (y = 0; y < h; y++) {
		for (x = 0; x < w; x++)
			line[x] = img[(size_t)y * w + x];
		for (x = 0; x < w; x++) {
			double s = 0.0;

			for (k = -rad; k <= rad; k++) {
				int xx = x + k < 0 ? 0 : x + k >= w ? w - 1 : x + k;

				s += ker[k + rad] * line[xx];
			}
			img[(size_t)y * w + x] = (float)s;
		}
	}
	for (x = 0; x < w; x++) {
		for (y = 0; y < h; y++)
			line[y] = img[(size_t)y * w + x];
		for (y = 0; y < h; y++) {
			double s = 0.0;

			for (k = -rad; k <= rad; k++) {
				int yy = y + k < 0 ? 0 : y + k >= h ? h - 1 : y + k;

				s += ker[k + rad] * line[yy];
			}
			img[(size_t)y * w + x] = (float)s;
		}
	}
	free(ker);
	free(line);
}

static float sample(const float *img, int w, int h, double x, double y)
{
	int ix, iy;
	double fx, fy;

	if (x < 0.0)
		x = 0.0;
	if (y < 0.0)
		y = 0.0;
	if (x > w - 1.001)
		x = w - 1.001;
	if (y > h - 1.001)
		y = h - 1.001;
	ix = (int)x;
	iy = (int)y;
	fx = x - ix;
	fy = y - iy;
	const float *p = img + (size_t)iy * w + ix;

	return (float)((1 - fy) * ((1 - fx) * p[0] + fx * p[1]) + fy * ((1 - fx) * p[w] + fx * p[w + 1]));
}

static double rim_radius(const struct dscene *s)
{
	return s->o.rim_radius_px > 0.0 ? s->o.rim_radius_px
	                                : 0.98 * catacal_model_asymptote_radius(&s->m);
}

static double disc_radius(const struct dscene *s)
{
	return s->o.disc_radius_px > 0.0 ? s->o.disc_radius_px : 0.104 * s->m.alpha;
}

static double wrap2pi(double a)
{
	a = fmod(a, 2.0 * M_PI);
	return a < 0.0 ? a + 2.0 * M_PI : a;
}

/* The planar checkerboard: every pixel's ray from the mirror, 2 x 2 samples. */
static void checkerboard(const struct dscene *s, float *out)
{
	int w = s->o.width, h = s->o.height, x, y, i, j;
	double rim = rim_radius(s), disc = disc_radius(s);

	for (y = 0; y < h; y++)
		for (x = 0; x < w; x++) {
			double acc = 0.0;

			for (j = 0; j < 2; j++)
				for (i = 0; i < 2; i++) {
					double u = x - 0.25 + 0.5 * i, v = y - 0.25 + 0.5 * j, ray[3],
					       r = hypot(u - s->m.u0, v - s->m.v0), val = s->o.background;

					if (r < disc)
						val = s->o.disc;
					else if (r > rim)
						val = s->o.mount;
					else if (catacal_model_backproject_world(&s->m, u, v, ray) == 0 &&
					         ray[0] > 1e-6) {
						double t = (s->checker_dist_mm - s->m.dx) / ray[0],
						       yy = s->m.dy + t * ray[1], zz = s->m.dz + t * ray[2];
						int c = ((int)floor(yy / 20.0) + (int)floor(zz / 20.0)) & 1;

						if (fabs(yy) < 200.0 && fabs(zz) < 200.0)
							val = c ? s->o.paper : s->o.ink;
					}
					acc += val;
				}
			out[(size_t)y * w + x] = (float)(acc / 4.0);
		}
}

int dscene_make(const struct dscene *s, struct catacal_image *img, struct catacal_truth *t)
{
	struct catacal_render_options o = s->o;
	int w = o.width, h = o.height, rc = CATACAL_OK, x, y, k;
	size_t n = (size_t)w * (size_t)h;
	float *f = malloc(sizeof *f * n), *g = NULL;
	struct catacal_rng rng;
	double rim = rim_radius(s);

	if (!f)
		return CATACAL_E_NOMEM;
	o.blur_sigma_px = 0.0;
	o.noise_sigma = 0.0;
	o.salt_pepper = 0.0;
	if (s->checkerboard) {
		checkerboard(s, f);
	} else if (s->width_sectors > 1) {
		/* the line width varies along the print: one render per width, composited by
		 * sectors of image azimuth */
		g = malloc(sizeof *g * n);
		for (k = 0; k < s->width_sectors && rc == CATACAL_OK; k++) {
			struct catacal_pattern p = s->pat;

			p.line_width_mm = s->width_lo + (s->width_hi - s->width_lo) * k /
			                                    (s->width_sectors - 1);
			rc = catacal_render_float(&s->m, &p, &o, g, NULL);
			for (y = 0; y < h && rc == CATACAL_OK; y++)
				for (x = 0; x < w; x++) {
					double a = wrap2pi(atan2(y - s->m.v0, x - s->m.u0));
					/* sectors in a scrambled order: widths vary irregularly */
					int sec = (int)(a / (2.0 * M_PI) * s->width_sectors);

					if ((sec * 7 + 3) % s->width_sectors == k)
						f[(size_t)y * w + x] = g[(size_t)y * w + x];
				}
		}
	} else {
		rc = catacal_render_float(&s->m, &s->pat, &o, f, NULL);
	}
	if (rc) {
		free(f);
		free(g);
		return rc;
	}
	if (s->seam_gap_mm > 0.0) {
		/* with Delta_xy = 0 the image azimuth about (u0, v0) is the world azimuth plus
		 * psi: a gap of seam_gap_mm at seam_azimuth, every other angle compressed by c */
		double gap = s->seam_gap_mm / (0.5 * s->pat.diameter_mm),
		       c = (2.0 * M_PI - gap) / (2.0 * M_PI), disc = disc_radius(s);

		if (!g)
			g = malloc(sizeof *g * n);
		memcpy(g, f, sizeof *g * n);
		for (y = 0; y < h; y++)
			for (x = 0; x < w; x++) {
				double dx = x - s->m.u0, dy = y - s->m.v0, r = hypot(dx, dy),
				       tout = wrap2pi(atan2(dy, dx) - s->seam_azimuth), tsrc, a;

				if (tout < gap) {
					if (r > disc && r < rim)
						f[(size_t)y * w + x] = (float)o.background;
					continue;
				}
				tsrc = (tout - gap) / c;
				a = s->seam_azimuth + tsrc;
				f[(size_t)y * w + x] =
					sample(g, w, h, s->m.u0 + r * cos(a), s->m.v0 + r * sin(a));
			}
	}
	if (s->light_px > 0.0) {
		double ca = cos(s->light_azimuth), sa = sin(s->light_azimuth);

		for (y = 0; y < h; y++)
			for (x = 0; x < w; x++)
				f[(size_t)y * w + x] *= (float)exp(
					-((x - s->m.u0) * ca + (y - s->m.v0) * sa) / s->light_px);
	}
	gauss(f, w, h, s->o.blur_sigma_px);
	if (s->defocus_rim_px > 0.0) {
		/* levels of extra blur 0 .. defocus_rim_px, interpolated by (r / rim)^2 */
		enum { LEVELS = 8 };
		float *lv[LEVELS + 1];
		int i;

		for (i = 0; i <= LEVELS; i++) {
			lv[i] = malloc(sizeof *lv[i] * n);
			memcpy(lv[i], f, sizeof *f * n);
			gauss(lv[i], w, h, s->defocus_rim_px * i / LEVELS);
		}
		for (y = 0; y < h; y++)
			for (x = 0; x < w; x++) {
				double r = hypot(x - s->m.u0, y - s->m.v0), q = r / rim * (r / rim) * LEVELS;
				int i0 = (int)q;
				size_t at = (size_t)y * w + x;

				if (i0 >= LEVELS) {
					f[at] = lv[LEVELS][at];
					continue;
				}
				q -= i0;
				f[at] = (float)((1.0 - q) * lv[i0][at] + q * lv[i0 + 1][at]);
			}
		for (i = 0; i <= LEVELS; i++)
			free(lv[i]);
	}
	if (s->rot_blur_deg > 0.0) {
		double ang = s->rot_blur_deg * M_PI / 180.0;
		int ns = (int)ceil(ang * rim * 2.0) + 1, i;

		if (ns < 9)
			ns = 9;
		if (!g)
			g = malloc(sizeof *g * n);
		memcpy(g, f, sizeof *g * n);
		for (y = 0; y < h; y++)
			for (x = 0; x < w; x++) {
				double dx = x - s->m.u0, dy = y - s->m.v0, acc = 0.0;

				for (i = 0; i < ns; i++) {
					double a = ang * ((double)i / (ns - 1) - 0.5), ca = cos(a), sa = sin(a);

					acc += sample(g, w, h, s->m.u0 + ca * dx - sa * dy,
					              s->m.v0 + sa * dx + ca * dy);
				}
				f[(size_t)y * w + x] = (float)(acc / ns);
			}
	}
	rc = catacal_image_alloc(img, CATACAL_PIXFMT_GREY8, w, h);
	if (rc == CATACAL_OK) {
		catacal_rng_seed(&rng, s->o.seed);
		for (y = 0; y < h; y++)
			for (x = 0; x < w; x++) {
				double v = f[(size_t)y * w + x] + s->o.noise_sigma * catacal_rng_normal(&rng);

				img->data[(size_t)y * img->stride + x] =
					(uint8_t)(v < 0.0 ? 0 : v > 255.0 ? 255 : floor(v + 0.5));
			}
	}
	free(f);
	free(g);
	if (rc || !t || s->checkerboard)
		return rc;
	rc = catacal_truth_make(&s->m, &s->pat, &s->o, t, NULL);
	if (rc == CATACAL_OK && s->seam_gap_mm > 0.0) {
		double gap = s->seam_gap_mm / (0.5 * s->pat.diameter_mm),
		       c = (2.0 * M_PI - gap) / (2.0 * M_PI);

		for (k = 0; k < t->npoints; k++) {
			struct catacal_truth_point *q = &t->points[k];
			double dx = q->px[0] - s->m.u0, dy = q->px[1] - s->m.v0, r = hypot(dx, dy),
			       a = s->seam_azimuth + gap + c * wrap2pi(atan2(dy, dx) - s->seam_azimuth);

			q->px[0] = s->m.u0 + r * cos(a);
			q->px[1] = s->m.v0 + r * sin(a);
			if (q->px[0] < 2.0 || q->px[1] < 2.0 || q->px[0] > w - 3.0 || q->px[1] > h - 3.0)
				q->visible = 0;
		}
	}
	return rc;
}
