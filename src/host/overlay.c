/*
 * Pictures of a detection (host): the image in colour with the centre, the fitted lines
 * and ellipses, the points, their labels and magnified residual vectors drawn over it.
 * The library writes no file; the tools write the picture with catacal_pnm_write().
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "catacal/detect.h"

#ifndef M_PI
#define M_PI 3.14159265358979323846
#endif

struct canvas {
	struct catacal_image *img;
};

static void put(struct canvas *c, int x, int y, const uint8_t rgb[3])
{
	uint8_t *p;

	if (x < 0 || y < 0 || x >= c->img->width || y >= c->img->height)
		return;
	p = c->img->data + (size_t)y * (size_t)c->img->stride + 3u * (size_t)x;
	p[0] = rgb[0];
	p[1] = rgb[1];
	p[2] = rgb[2];
}

/* A straight segment, one pixel wide (DDA on the longer axis); skipped if not finite. */
static void segment(struct canvas *c, double x0, double y0, double x1, double y1,
                    const uint8_t rgb[3])
{
	double dx = x1 - x0, dy = y1 - y0, len = fabs(dx) > fabs(dy) ? fabs(dx) : fabs(dy);
	int k, n;

	if (!isfinite(len) || len > 1e5)
		return;
	n = (int)ceil(len);
	if (n < 1)
		n = 1;
	for (k = 0; k <= n; k++)
		put(c, (int)floor(x0 + dx * k / n + 0.5), (int)floor(y0 + dy * k / n + 0.5), rgb);
}

static void cross(struct canvas *c, double x, double y, int size, const uint8_t rgb[3])
{
	segment(c, x - size, y, x + size, y, rgb);
	segment(c, x, y - size, x, y + size, rgb);
}

static void ellipse(struct canvas *c, const struct catacal_detect_ellipse *e, const uint8_t rgb[3])
{
	double ca = cos(e->angle), sa = sin(e->angle), px = 0, py = 0;
	int k, n = (int)(2.0 * M_PI * e->a) + 16;

	if (!(e->a > 0.0) || !(e->b > 0.0) || n > 100000)
		return;
	for (k = 0; k <= n; k++) {
		double t = 2.0 * M_PI * k / n, x = e->a * cos(t), y = e->b * sin(t);
		double u = e->centre[0] + ca * x - sa * y, v = e->centre[1] + sa * x + ca * y;

		if (k > 0)
			segment(c, px, py, u, v, rgb);
		px = u;
		py = v;
	}
}

/* 3x5 glyphs: digits, ',' and '-'; bit 2 is the left column. */
static const uint8_t glyphs[12][5] = {
	{7, 5, 5, 5, 7}, {2, 6, 2, 2, 7}, {7, 1, 7, 4, 7}, {7, 1, 7, 1, 7}, {5, 5, 7, 1, 1},
	{7, 4, 7, 1, 7}, {7, 4, 7, 5, 7}, {7, 1, 1, 1, 1}, {7, 5, 7, 5, 7}, {7, 5, 7, 1, 7},
	{0, 0, 0, 2, 4}, {0, 0, 7, 0, 0},
};

static void text(struct canvas *c, int x, int y, const char *s, int scale, const uint8_t rgb[3])
{
	for (; *s; s++, x += 4 * scale) {
		int g = *s >= '0' && *s <= '9' ? *s - '0' : *s == ',' ? 10 : *s == '-' ? 11 : -1, r,
		    col, i, j;

		if (g < 0)
			continue;
		for (r = 0; r < 5; r++)
			for (col = 0; col < 3; col++)
				if (glyphs[g][r] & (4 >> col))
					for (i = 0; i < scale; i++)
						for (j = 0; j < scale; j++)
							put(c, x + col * scale + i, y + r * scale + j, rgb);
	}
}

void catacal_overlay_options_default(struct catacal_overlay_options *o)
{
	o->draw_lines = 1;
	o->draw_ellipses = 1;
	o->draw_centre = 1;
	o->draw_labels = 1;
	o->magnify = 20.0;
}

int catacal_overlay_draw(const struct catacal_image *img, const struct catacal_detect_result *r,
                         const struct catacal_point *points, int n, const double *residuals,
                         const struct catacal_overlay_options *o, struct catacal_image *out)
{
	static const uint8_t green[3] = {40, 220, 40}, cyan[3] = {0, 200, 255},
	                     red[3] = {255, 40, 40}, yellow[3] = {255, 230, 0},
	                     magenta[3] = {255, 0, 255}, orange[3] = {255, 140, 0};
	struct catacal_overlay_options def;
	struct canvas c;
	int rc, k, scale;

	if (!img || !r || !out || (n > 0 && !points) || n < 0)
		return CATACAL_E_INVAL;
	if (img->format != CATACAL_PIXFMT_GREY8)
		return CATACAL_E_IMAGE_FORMAT;
	if (!o) {
		catacal_overlay_options_default(&def);
		o = &def;
	}
	rc = catacal_image_alloc(out, CATACAL_PIXFMT_RGB24, img->width, img->height);
	if (rc)
		return rc;
	rc = catacal_image_convert(img, 0, out);
	if (rc) {
		catacal_image_free(out);
		return rc;
	}
	c.img = out;
	scale = img->width >= 600 ? 2 : 1;
	if (o->draw_ellipses)
		for (k = 0; k < r->ncircles && k < CATACAL_DETECT_MAX_CIRCLES; k++)
			ellipse(&c, &r->circles[k], cyan);
	if (o->draw_lines)
		for (k = 0; k < r->nlines && k < CATACAL_DETECT_MAX_LINES; k++) {
			const struct catacal_detect_line *l = &r->lines[k];

			segment(&c, l->point[0] + l->r_min * l->dir[0], l->point[1] + l->r_min * l->dir[1],
			        l->point[0] + l->r_max * l->dir[0], l->point[1] + l->r_max * l->dir[1],
			        green);
		}
	if (o->draw_centre) {
		cross(&c, r->centre_init[0], r->centre_init[1], 3 * scale, orange);
		cross(&c, r->centre[0], r->centre[1], 6 * scale, red);
	}
	for (k = 0; k < n; k++) {
		const struct catacal_point *q = &points[k];

		cross(&c, q->px[0], q->px[1], 2 * scale, red);
		if (residuals && o->magnify > 0.0)
			segment(&c, q->px[0], q->px[1], q->px[0] + o->magnify * residuals[2 * k],
			        q->px[1] + o->magnify * residuals[2 * k + 1], magenta);
		if (o->draw_labels) {
			char label[32];

			snprintf(label, sizeof label, "%d,%d", q->line, q->circle);
			text(&c, (int)floor(q->px[0]) + 3 * scale, (int)floor(q->px[1]) + 2 * scale, label,
			     scale, yellow);
		}
	}
	return CATACAL_OK;
}
