/*
 * The pattern detector: each building block and stage on inputs with known answers
 * (accumulator peaks, a line fit with 30 % outliers, ellipse fits on exact and noisy
 * points, intersections, a synthetic grid of exact wedges and rings), the closed loop on
 * the bundled renders against their truth, every failure mode on crafted images, the
 * rim's aspect ratio, the points file, the overlay and the tool.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "catacal.h"
#include "detect_scenes.h"
#include "eval.h"
#include "testutil.h"

#ifndef M_PI
#define M_PI 3.14159265358979323846
#endif

/* ---- a synthetic grid: exact wedges and rings, no camera model ----------------------- */

struct grid_scene {
	int width, height;
	double cx, cy;          /* common centre, px */
	double disc;            /* disc radius, px */
	double band;            /* paper (and the wedges) end here, px */
	int nlines;
	double theta[32];       /* wedge centre angles, rad */
	double wedge;           /* wedge full angle, rad */
	double line_offset[32]; /* lateral offset of each wedge's axis from the centre, px */
	int ncircles;
	double radius[16];      /* ring radii, px */
	double ring_width[16];  /* ring widths, px */
	double gray_from, gray_to; /* paper is mid-gray between these radii (0, 0: nowhere) */
	double paper, ink, background;
};

static double scene_value(const struct grid_scene *g, double x, double y)
{
	double dx = x - g->cx, dy = y - g->cy, r = sqrt(dx * dx + dy * dy), a;
	int k;

	if (r < g->disc)
		return 5.0;
	if (r > g->band)
		return g->background;
	for (k = 0; k < g->ncircles; k++)
		if (fabs(r - g->radius[k]) < 0.5 * g->ring_width[k])
			return g->ink;
	a = atan2(dy, dx);
	for (k = 0; k < g->nlines; k++) {
		/* distance to the wedge's axis, the wedge widening as r * angle */
		double c = cos(g->theta[k]), s = sin(g->theta[k]);
		double along = dx * c + dy * s, across = -dx * s + dy * c - g->line_offset[k];

		(void)a;
		if (along > 0.0 && fabs(across) < 0.5 * g->wedge * along)
			return g->ink;
	}
	return r > g->gray_from && r < g->gray_to ? g->background : g->paper;
}

/* Render with 4 x 4 samples per pixel and mild seeded noise. */
static void scene_render(const struct grid_scene *g, struct catacal_image *img, double noise,
                         uint64_t seed)
{
	struct catacal_rng rng;
	int x, y, i, j;

	ck_assert_int_eq(catacal_image_alloc(img, CATACAL_PIXFMT_GREY8, g->width, g->height),
	                 CATACAL_OK);
	catacal_rng_seed(&rng, seed);
	for (y = 0; y < g->height; y++)
		for (x = 0; x < g->width; x++) {
			double s = 0.0;

			for (j = 0; j < 4; j++)
				for (i = 0; i < 4; i++)
					s += scene_value(g, x - 0.375 + 0.25 * i, y - 0.375 + 0.25 * j);
			s = s / 16.0 + noise * catacal_rng_normal(&rng);
			img->data[(size_t)y * img->stride + x] =
				(uint8_t)(s < 0 ? 0 : s > 255 ? 255 : floor(s + 0.5));
		}
}

/* 12 lines, 4 rings about (210.3, 200.6); the matching pattern. */
static void scene_default(struct grid_scene *g, struct catacal_pattern *pat)
{
	static const double radius[4] = {150.0, 102.0, 72.0, 54.0};
	int k;

	memset(g, 0, sizeof *g);
	g->width = 420;
	g->height = 400;
	g->cx = 210.3;
	g->cy = 200.6;
	g->disc = 30.0;
	g->band = 187.5;
	g->nlines = 12;
	g->wedge = 0.036;
	for (k = 0; k < g->nlines; k++)
		g->theta[k] = 0.1 + 2.0 * M_PI * k / g->nlines;
	g->ncircles = 4;
	for (k = 0; k < 4; k++) {
		g->radius[k] = radius[k];
		/* a tenth of the local gap, like 1 mm lines every 10 mm */
		g->ring_width[k] = 0.1 * (k == 0 ? radius[0] - radius[1] : radius[k - 1] - radius[k]);
	}
	g->paper = 220.0;
	g->ink = 30.0;
	g->background = 110.0;
	catacal_pattern_default(pat);
	pat->vertical_lines = 12;
	pat->horizontal_lines = 4;
	pat->line_width_mm = 0.036 * 0.5 * pat->diameter_mm;
}

struct detect_fixture {
	struct catacal_detect_params p;
	void *ws;
	size_t bytes;
	struct catacal_detect_result *r;
	struct catacal_point *pts;
};

static void fixture_open(struct detect_fixture *f, const struct catacal_image *img)
{
	catacal_detect_params_default(&f->p);
	f->bytes = catacal_detect_workspace_bytes(img->width, img->height);
	ck_assert_uint_gt(f->bytes, 0);
	f->ws = malloc(f->bytes);
	f->r = malloc(sizeof *f->r);
	f->pts = calloc(CATACAL_DETECT_MAX_POINTS, sizeof *f->pts);
	ck_assert(f->ws && f->r && f->pts);
}

static void fixture_close(struct detect_fixture *f)
{
	free(f->ws);
	free(f->r);
	free(f->pts);
}

/* ---- parameters --------------------------------------------------------------------- */

START_TEST(t_params)
{
	struct catacal_detect_params p, q;

	catacal_detect_params_default(&p);
	ck_assert_int_eq(catacal_detect_params_check(&p), CATACAL_OK);
	ck_assert_int_eq(catacal_detect_params_check(NULL), CATACAL_E_INVAL);
#define BAD(field, value)                                                                  \
	do {                                                                               \
		q = p;                                                                     \
		q.field = value;                                                           \
		ck_assert_msg(catacal_detect_params_check(&q) == CATACAL_E_INVAL,          \
		              #field " = " #value " accepted");                            \
	} while (0)
	BAD(angular_cells, 63);
	BAD(angular_cells, CATACAL_DETECT_MAX_ANGULAR_CELLS + 1);
	BAD(radial_step, 0.0);
	BAD(radial_step, NAN);
	BAD(angular_trend, 0.95);
	BAD(radial_trend, 0.0);
	BAD(mode_min_height, 0.0);
	BAD(centre_search, 2.0);
	BAD(disc_min_radius_px, 1.0);
	BAD(talwar_cutoff, 1.0);
	BAD(sector, 1.5);
	BAD(min_contrast, 0.0);
	BAD(min_lines, 2);
	BAD(min_circles, 0);
	BAD(border_px, -1.0);
#undef BAD
	ck_assert_str_eq(catacal_detect_stage_name(CATACAL_DETECT_STAGE_ELLIPSES), "ellipses");
	ck_assert_str_eq(catacal_detect_stage_name(CATACAL_DETECT_STAGE_NONE), "none");
	ck_assert_str_eq(catacal_detect_stage_name(99), "unknown");
	ck_assert_uint_eq(catacal_detect_workspace_bytes(0, 10), 0);
	ck_assert_uint_eq(catacal_detect_workspace_bytes(10, CATACAL_IMAGE_MAX_DIM + 1), 0);
	printf("workspace: %zu bytes at 640x480, %zu at 1280x960; result %zu bytes\n",
	       catacal_detect_workspace_bytes(640, 480), catacal_detect_workspace_bytes(1280, 960),
	       sizeof(struct catacal_detect_result));
}
END_TEST

/* ---- accumulators ------------------------------------------------------------------- */

START_TEST(t_acc_peaks)
{
	/* votes spread over a few cells; the mode is their mean to 0.01 cell */
	static const double centres[] = {123.37, 0.21, 511.93, 256.5, 17.0};
	double vote[512], res_d[512];
	float res[512], trend[512], scratch[1024];
	struct catacal_detect_acc a;
	struct catacal_detect_mode m[8];
	size_t c;
	int k, n;

	for (c = 0; c < sizeof centres / sizeof centres[0]; c++) {
		double sum = 0.0, sw = 0.0, mean, d;

		ck_assert_int_eq(catacal_detect_acc_init(&a, 512, 1, 0.0, 1.0, vote, NULL), CATACAL_OK);
		for (k = 0; k < 200; k++) {
			/* an asymmetric cloud: the mode is its weighted mean, not its peak */
			double x = centres[c] - 2.0 + 4.5 * ((k * 37) % 200) / 200.0, wt = 1.0 + (k % 3);

			catacal_detect_acc_vote(&a, x, wt);
			sum += wt * x;
			sw += wt;
		}
		mean = sum / sw;
		for (k = 0; k < 512; k++)
			res[k] = (float)vote[k];
		n = catacal_detect_acc_modes(res, 512, 1, 0.5, 40, m, 8);
		ck_assert_int_eq(n, 1);
		d = m[0].position - (mean >= 512.0 ? mean - 512.0 : mean);
		if (d > 256.0)
			d -= 512.0;
		if (d < -256.0)
			d += 512.0;
		ck_assert_msg(fabs(d) < 0.01, "peak at %.4f, mean %.4f", m[0].position, mean);
	}
	/* non-periodic: votes beyond the ends are ignored; two modes found by height */
	ck_assert_int_eq(catacal_detect_acc_init(&a, 100, 0, 10.0, 0.5, vote, NULL), CATACAL_OK);
	catacal_detect_acc_vote(&a, 5.0, 1.0);
	catacal_detect_acc_vote(&a, 70.0, 1.0);
	for (k = 0; k < 100; k++)
		ck_assert_double_eq(vote[k], 0.0);
	for (k = 0; k < 50; k++) {
		catacal_detect_acc_vote(&a, 20.13, 2.0);
		catacal_detect_acc_vote(&a, 40.71, 1.0);
	}
	for (k = 0; k < 100; k++)
		res[k] = (float)vote[k];
	n = catacal_detect_acc_modes(res, 100, 0, 0.5, 10, m, 8);
	ck_assert_int_eq(n, 2);
	ck_assert(fabs(10.0 + 0.5 * m[0].position - 20.13) < 0.005);
	ck_assert(fabs(10.0 + 0.5 * m[1].position - 40.71) < 0.005);
	ck_assert(m[0].height > m[1].height);

	/* the running median removes a trend and keeps narrow peaks; a low quantile keeps the
	 * floor under peaks that fill most of the window */
	for (k = 0; k < 512; k++)
		res_d[k] = 10.0 + 5.0 * sin(2.0 * M_PI * k / 512.0) + (k % 64 == 7 ? 30.0 : 0.0);
	ck_assert_int_eq(catacal_detect_acc_trend(res_d, 512, 1, 15, 0.5, trend, res, scratch),
	                 CATACAL_OK);
	for (k = 0; k < 512; k++) {
		double base = 10.0 + 5.0 * sin(2.0 * M_PI * k / 512.0);

		ck_assert_msg(fabs(trend[k] - base) < 0.5, "trend %d: %g vs %g", k, trend[k], base);
		ck_assert(fabs(res[k] - (k % 64 == 7 ? 30.0 : 0.0)) < 0.5);
	}
	for (k = 0; k < 512; k++)
		res_d[k] = (k % 20) < 12 ? 5.0 : 1.0; /* peaks fill 60 % */
	ck_assert_int_eq(catacal_detect_acc_trend(res_d, 512, 1, 61, 0.2, trend, NULL, scratch),
	                 CATACAL_OK);
	for (k = 0; k < 512; k++)
		ck_assert_double_eq_tol(trend[k], 1.0, 1e-6);
	ck_assert_int_eq(catacal_detect_acc_trend(res_d, 512, 1, 4, 0.5, trend, NULL, scratch),
	                 CATACAL_E_INVAL);
	ck_assert_int_eq(catacal_detect_acc_init(&a, 2, 1, 0.0, 1.0, vote, NULL), CATACAL_E_INVAL);
}
END_TEST

/* the running statistic of catacal_detect_acc_trend() against sorting every window afresh:
 * every cell count 3 .. 40 and 512, every odd window up to cells + 4 (non-periodic) or
 * cells (periodic), five quantiles, values with many ties or none */
static int cmp_float(const void *a, const void *b)
{
	float x = *(const float *)a, y = *(const float *)b;

	return (x > y) - (x < y);
}

START_TEST(t_acc_trend_running)
{
	static const double qs[] = {0.5, 0.2, 0.0, 1.0, 0.35};
	static double v[512];
	static float trend[512], res[512], scratch[520], win[520];
	uint64_t st = 12345;
	long checked = 0;
	int cells, w, q, per, k, j, ties;

	for (cells = 3; cells <= 512; cells = cells == 40 ? 512 : cells + 1)
		for (ties = 0; ties < 2; ties++) {
			for (k = 0; k < cells; k++) {
				st = st * 6364136223846793005ull + 1442695040888963407ull;
				v[k] = ties ? (double)((st >> 33) % 5) - 2.0
				            : (double)(st >> 11) * 0x1.0p-53 * 200.0 - 100.0;
			}
			for (per = 0; per < 2; per++)
				for (w = 3; w <= (per ? cells : cells + 4) && w <= 101; w += 2)
					for (q = 0; q < 5; q++) {
						ck_assert_int_eq(catacal_detect_acc_trend(v, cells, per, w, qs[q],
						                                          trend, res, scratch),
						                 CATACAL_OK);
						for (k = 0; k < cells; k++) {
							int n = 0;
							float ref;

							for (j = k - w / 2; j <= k + w / 2; j++)
								if (per)
									win[n++] = (float)v[((j % cells) + cells) % cells];
								else if (j >= 0 && j < cells)
									win[n++] = (float)v[j];
							qsort(win, (size_t)n, sizeof *win, cmp_float);
							ref = qs[q] == 0.5
							              ? (n & 1 ? win[n / 2]
							                       : 0.5f * (win[n / 2 - 1] + win[n / 2]))
							              : win[(int)(qs[q] * (n - 1) + 0.5)];
							ck_assert_msg(trend[k] == ref && res[k] == (float)v[k] - ref,
							              "cells %d window %d periodic %d q %g cell %d: %g "
							              "vs %g",
							              cells, w, per, qs[q], k, trend[k], ref);
							checked++;
						}
					}
		}
	printf("acc_trend: %ld cells compared with sorted windows, all identical\n", checked);
}
END_TEST

/* ---- fits --------------------------------------------------------------------------- */

START_TEST(t_line_fit_outliers)
{
	/* 140 points on a line with 0.05 px noise, 60 (30 %) scattered around it */
	float xy[400], scratch[200];
	uint8_t keep[200];
	struct catacal_detect_linefit f, init;
	struct catacal_rng rng;
	double th = 0.7, nx = -sin(th), ny = cos(th), d = 12.5;
	int k, pass;

	catacal_rng_seed(&rng, 7);
	for (k = 0; k < 200; k++) {
		double t = catacal_rng_range(&rng, -100.0, 100.0), x, y;

		if (k % 10 < 7) {
			double e = 0.05 * catacal_rng_normal(&rng);

			x = t * cos(th) + (d + e) * nx;
			y = t * sin(th) + (d + e) * ny;
		} else {
			x = catacal_rng_range(&rng, -100.0, 100.0);
			y = catacal_rng_range(&rng, -100.0, 100.0);
		}
		xy[2 * k] = (float)x;
		xy[2 * k + 1] = (float)y;
	}
	for (pass = 0; pass < 2; pass++) {
		double dd;

		init.n[0] = -sin(th + 0.05);
		init.n[1] = cos(th + 0.05);
		init.d = d + 3.0;
		ck_assert_int_eq(catacal_detect_fit_line(xy, 200, pass ? &init : NULL, 3.0, scratch, &f,
		                                         keep),
		                 CATACAL_OK);
		if (f.n[0] * nx + f.n[1] * ny < 0.0) {
			f.n[0] = -f.n[0];
			f.n[1] = -f.n[1];
			f.d = -f.d;
		}
		dd = atan2(f.n[1], f.n[0]) - atan2(ny, nx);
		ck_assert_msg(fabs(dd) < 2e-4, "angle off by %g rad", dd);
		ck_assert_msg(fabs(f.d - d) < 0.02, "offset %g vs %g", f.d, d);
		ck_assert_int_ge(f.inliers, 135);
		ck_assert_int_le(f.inliers, 150);
		ck_assert(f.rms < 0.1);
	}
	ck_assert_int_eq(catacal_detect_fit_line(xy, 1, NULL, 3.0, scratch, &f, keep),
	                 CATACAL_E_DETECT_LINE_FIT);
	for (k = 0; k < 20; k++)
		xy[k] = 3.0f;
	ck_assert_int_eq(catacal_detect_fit_line(xy, 10, NULL, 3.0, scratch, &f, keep),
	                 CATACAL_E_DETECT_LINE_FIT);
}
END_TEST

static void ellipse_points(float *xy, int n, double cx, double cy, double a, double b, double ang,
                           double noise, double arc, struct catacal_rng *rng)
{
	int k;

	for (k = 0; k < n; k++) {
		double t = arc * k / n, x = a * cos(t), y = b * sin(t), e, gx, gy, gn;

		/* noise along the normal */
		gx = b * cos(t);
		gy = a * sin(t);
		gn = sqrt(gx * gx + gy * gy);
		e = rng ? noise * catacal_rng_normal(rng) : 0.0;
		x += e * gx / gn;
		y += e * gy / gn;
		xy[2 * k] = (float)(cx + cos(ang) * x - sin(ang) * y);
		xy[2 * k + 1] = (float)(cy + sin(ang) * x + cos(ang) * y);
	}
}

START_TEST(t_ellipse_fits)
{
	static float xy[2 * 1000], scratch[1000];
	static uint8_t keep[1000];
	struct catacal_detect_ellipse e;
	struct catacal_rng rng;
	double da;
	int k, n;

	/* exact points of a clearly elliptic ellipse: recovered to float precision */
	ellipse_points(xy, 360, 301.25, 188.5, 80.0, 55.0, 0.3, 0.0, 2.0 * M_PI, NULL);
	ck_assert_int_eq(catacal_detect_fit_ellipse(xy, 360, NULL, 3.0, 0.0, scratch, &e, keep),
	                 CATACAL_OK);
	ck_assert_double_eq_tol(e.centre[0], 301.25, 2e-4);
	ck_assert_double_eq_tol(e.centre[1], 188.5, 2e-4);
	ck_assert_double_eq_tol(e.a, 80.0, 2e-4);
	ck_assert_double_eq_tol(e.b, 55.0, 2e-4);
	ck_assert_double_eq_tol(e.angle, 0.3, 1e-5);
	ck_assert(e.rms_px < 1e-4);

	/* a near-circle (the pattern's case) with 0.1 px noise and 20 % outliers */
	catacal_rng_seed(&rng, 3);
	n = 1000;
	ellipse_points(xy, n, 320.4, 240.7, 150.3, 150.1, 1.1, 0.1, 2.0 * M_PI, &rng);
	for (k = 0; k < n; k += 5) {
		xy[2 * k] += (float)catacal_rng_range(&rng, -8.0, 8.0);
		xy[2 * k + 1] += (float)catacal_rng_range(&rng, -8.0, 8.0);
	}
	ck_assert_int_eq(catacal_detect_fit_ellipse(xy, n, NULL, 3.0, 0.004, scratch, &e, keep),
	                 CATACAL_OK);
	ck_assert_msg(fabs(e.centre[0] - 320.4) < 0.02 && fabs(e.centre[1] - 240.7) < 0.02,
	              "centre (%g, %g)", e.centre[0], e.centre[1]);
	ck_assert_msg(fabs(e.a - 150.3) < 0.03 && fabs(e.b - 150.1) < 0.03, "axes %g %g", e.a, e.b);
	ck_assert(e.rms_px > 0.07 && e.rms_px < 0.13);
	ck_assert_int_ge(e.inliers, 780);

	/* a short arc (60 deg): without the roundness prior the shape wanders, with it the
	 * circle is held */
	catacal_rng_seed(&rng, 4);
	ellipse_points(xy, 200, 100.0, 100.0, 60.0, 60.0, 0.0, 0.1, M_PI / 3.0, &rng);
	ck_assert_int_eq(catacal_detect_fit_ellipse(xy, 200, NULL, 3.0, 0.004, scratch, &e, keep),
	                 CATACAL_OK);
	da = fabs(e.a - e.b);
	ck_assert_msg(da < 0.6, "prior: a - b = %g", da);
	ck_assert(fabs(e.centre[0] - 100.0) < 2.0 && fabs(e.centre[1] - 100.0) < 2.0);

	ck_assert_int_eq(catacal_detect_fit_ellipse(xy, 5, NULL, 3.0, 0.0, scratch, &e, keep),
	                 CATACAL_E_DETECT_ELLIPSE_FIT);
	ck_assert_int_eq(catacal_detect_fit_ellipse(xy, 200, NULL, 3.0, -1.0, scratch, &e, keep),
	                 CATACAL_E_INVAL);
	for (k = 0; k < 40; k++) { /* collinear points: no ellipse */
		xy[2 * k] = (float)k;
		xy[2 * k + 1] = (float)(2 * k);
	}
	ck_assert_int_eq(catacal_detect_fit_ellipse(xy, 40, NULL, 3.0, 0.0, scratch, &e, keep),
	                 CATACAL_E_DETECT_ELLIPSE_FIT);
}
END_TEST

START_TEST(t_intersect)
{
	struct catacal_detect_line l;
	struct catacal_detect_ellipse e;
	double from[2] = {100.0, 100.0}, px[2], a = 30.0 * M_PI / 180.0;

	memset(&l, 0, sizeof l);
	memset(&e, 0, sizeof e);
	e.centre[0] = 100.0;
	e.centre[1] = 100.0;
	e.m[0] = e.m[2] = 1.0 / (50.0 * 50.0);
	l.point[0] = 100.0 - 20.0 * cos(a); /* any point of the line */
	l.point[1] = 100.0 - 20.0 * sin(a);
	l.dir[0] = cos(a);
	l.dir[1] = sin(a);
	ck_assert_int_eq(catacal_detect_intersect_line_ellipse(&l, &e, from, px), CATACAL_OK);
	ck_assert_double_eq_tol(px[0], 100.0 + 50.0 * cos(a), 1e-9);
	ck_assert_double_eq_tol(px[1], 100.0 + 50.0 * sin(a), 1e-9);
	/* an ellipse x^2/40^2 + y^2/20^2 = 1, the line y = 10 from (0, 10) along +x */
	e.centre[0] = e.centre[1] = 0.0;
	e.m[0] = 1.0 / 1600.0;
	e.m[2] = 1.0 / 400.0;
	l.point[0] = -5.0;
	l.point[1] = 10.0;
	l.dir[0] = 1.0;
	l.dir[1] = 0.0;
	from[0] = 0.0;
	from[1] = 10.0;
	ck_assert_int_eq(catacal_detect_intersect_line_ellipse(&l, &e, from, px), CATACAL_OK);
	ck_assert_double_eq_tol(px[0], 40.0 * sqrt(0.75), 1e-9);
	ck_assert_double_eq_tol(px[1], 10.0, 1e-12);
	/* a line that misses */
	l.point[1] = 25.0;
	from[1] = 25.0;
	ck_assert_int_eq(catacal_detect_intersect_line_ellipse(&l, &e, from, px),
	                 CATACAL_E_DETECT_INTERSECT);
}
END_TEST

/* ---- the stages on a synthetic grid ------------------------------------------------- */

START_TEST(t_stages_synthetic)
{
	struct grid_scene g;
	struct catacal_pattern pat;
	struct catacal_image img;
	struct detect_fixture f;
	struct catacal_detect_result *r;
	int k, j, i, found[12] = {0};
	double worst = 0.0;

	scene_default(&g, &pat);
	scene_render(&g, &img, 2.0, 11);
	fixture_open(&f, &img);
	r = f.r;
	catacal_detect_result_init(r, &img, &pat);

	ck_assert_int_eq(catacal_detect_classify(&img, &pat, &f.p, f.ws, f.bytes, r), CATACAL_OK);
	ck_assert(r->dark_level < 40.0 && r->bright_level > 215.0);
	ck_assert_msg(r->noise_sigma > 1.5 && r->noise_sigma < 2.6, "noise %g", r->noise_sigma);

	ck_assert_int_eq(catacal_detect_disc(&img, &pat, &f.p, f.ws, f.bytes, r), CATACAL_OK);
	ck_assert_msg(hypot(r->centre_init[0] - g.cx, r->centre_init[1] - g.cy) < 0.1,
	              "disc centre (%g, %g)", r->centre_init[0], r->centre_init[1]);
	ck_assert_double_eq_tol(r->disc_radius, g.disc, 0.3);

	ck_assert_int_eq(catacal_detect_angular(&img, &pat, &f.p, f.ws, f.bytes, r), CATACAL_OK);
	ck_assert_int_eq(r->nlines, 12);
	for (k = 0; k < r->nlines; k++)
		for (j = 0; j < 12; j++) {
			double d = fabs(remainder(r->lines[k].theta_hough - g.theta[j], 2.0 * M_PI));

			if (d < 0.5 * 2.0 * M_PI / 1024.0) /* within half a cell */
				found[j]++;
		}
	for (j = 0; j < 12; j++)
		ck_assert_msg(found[j] == 1, "line %d found %d times by the accumulator", j, found[j]);

	ck_assert_int_eq(catacal_detect_lines(&img, &pat, &f.p, f.ws, f.bytes, r), CATACAL_OK);
	ck_assert_int_eq(r->nlines, 12);
	for (k = 0; k < 12; k++) {
		const struct catacal_detect_line *l = &r->lines[k];
		/* the fitted line passes through the true centre at a true angle */
		double dist = fabs(-l->dir[1] * (g.cx - l->point[0]) + l->dir[0] * (g.cy - l->point[1]));
		double da = fabs(remainder(l->azimuth - g.theta[k], 2.0 * M_PI));

		ck_assert_msg(dist < 0.03, "line %d misses the centre by %g px", k, dist);
		ck_assert_msg(da < 2e-4, "line %d off by %g rad", k, da);
		ck_assert(!l->clipped);
	}
	ck_assert_double_eq_tol(r->band_outer_px, g.band, 2.0);

	ck_assert_int_eq(catacal_detect_centre(&img, &pat, &f.p, f.ws, f.bytes, r), CATACAL_OK);
	ck_assert_msg(hypot(r->centre[0] - g.cx, r->centre[1] - g.cy) < 0.01, "centre (%g, %g)",
	              r->centre[0], r->centre[1]);

	ck_assert_int_eq(catacal_detect_radial(&img, &pat, &f.p, f.ws, f.bytes, r), CATACAL_OK);
	ck_assert_int_eq(r->ncircles, 4);
	for (k = 0; k < 4; k++)
		ck_assert_msg(fabs(r->circles[k].radius_hough - g.radius[k]) < 0.01 * g.radius[k],
		              "mode %d at %g px", k, r->circles[k].radius_hough);

	ck_assert_int_eq(catacal_detect_ellipses(&img, &pat, &f.p, f.ws, f.bytes, r), CATACAL_OK);
	ck_assert_int_eq(r->ncircles, 4);
	for (k = 0; k < 4; k++) {
		const struct catacal_detect_ellipse *e = &r->circles[k];

		ck_assert_msg(fabs(e->a - g.radius[k]) < 0.03 && fabs(e->b - g.radius[k]) < 0.03,
		              "circle %d: axes %g %g, true %g", k, e->a, e->b, g.radius[k]);
		ck_assert(hypot(e->centre[0] - g.cx, e->centre[1] - g.cy) < 0.03);
	}

	ck_assert_int_eq(catacal_detect_intersect(&img, &pat, &f.p, f.ws, f.bytes, r, f.pts,
	                                          CATACAL_DETECT_MAX_POINTS),
	                 CATACAL_OK);
	ck_assert_int_eq(r->npoints, 48);
	ck_assert_int_eq(catacal_detect_match(&img, &pat, &f.p, f.ws, f.bytes, r, f.pts,
	                                      CATACAL_DETECT_MAX_POINTS),
	                 CATACAL_OK);
	ck_assert_int_eq(r->npoints, 48);
	ck_assert_int_eq(r->circles_matched, 4);
	for (k = 0; k < r->npoints; k++) {
		const struct catacal_point *q = &f.pts[k];
		double ex, ey, e;

		j = q->line;
		i = q->circle;
		ck_assert(j >= 0 && j < 12 && i >= 0 && i < 4);
		/* line 0 is the first at or after azimuth 0: here the wedge at 0.1 rad */
		ex = g.cx + g.radius[i] * cos(g.theta[j]);
		ey = g.cy + g.radius[i] * sin(g.theta[j]);
		e = hypot(q->px[0] - ex, q->px[1] - ey);
		if (e > worst)
			worst = e;
		ck_assert_int_eq(k, j * 4 + i); /* line-major */
	}
	ck_assert_msg(worst < 0.05, "worst intersection %.4f px", worst);
	printf("synthetic grid: 48 intersections, worst error %.4f px\n", worst);
	fixture_close(&f);
	catacal_image_free(&img);
}
END_TEST

/* The debug callback sees every stage, the accumulators and the fit samples. */
struct seen {
	int stages[CATACAL_DETECT_NSTAGES], fits, acc_cells[CATACAL_DETECT_NSTAGES];
};

static void on_debug(void *user, const struct catacal_detect_debug *d)
{
	struct seen *s = user;

	ck_assert(d->stage >= 0 && d->stage < CATACAL_DETECT_NSTAGES);
	ck_assert(d->result != NULL && d->image != NULL);
	s->stages[d->stage]++;
	if (d->cells > 0) {
		ck_assert(d->value && d->trend && d->residual);
		s->acc_cells[d->stage] = d->cells;
	}
	if (d->item >= 0) {
		ck_assert(d->nsamples > 0 && d->sample_uv && d->inlier);
		s->fits++;
	}
}

static double fake_clock(void *user)
{
	double *t = user;

	return *t += 0.001;
}

START_TEST(t_run_debug_clock)
{
	struct grid_scene g;
	struct catacal_pattern pat;
	struct catacal_image img;
	struct detect_fixture f;
	struct seen s;
	double t = 0.0;
	char buf[400];
	int k;

	scene_default(&g, &pat);
	scene_render(&g, &img, 1.0, 12);
	fixture_open(&f, &img);
	memset(&s, 0, sizeof s);
	f.p.debug = on_debug;
	f.p.debug_user = &s;
	f.p.clock = fake_clock;
	f.p.clock_user = &t;
	ck_assert_int_eq(catacal_detect_run(&img, &pat, &f.p, f.ws, f.bytes, f.r, f.pts,
	                                    CATACAL_DETECT_MAX_POINTS),
	                 CATACAL_OK);
	for (k = 0; k < CATACAL_DETECT_NSTAGES; k++) {
		ck_assert_msg(s.stages[k] >= 1, "stage %s not reported", catacal_detect_stage_name(k));
		ck_assert_double_eq_tol(f.r->seconds[k], 0.001, 1e-12);
		ck_assert_int_gt(f.r->count[k], 0);
	}
	ck_assert_int_eq(s.acc_cells[CATACAL_DETECT_STAGE_ANGULAR], 1024);
	ck_assert_int_gt(s.acc_cells[CATACAL_DETECT_STAGE_RADIAL], 100);
	ck_assert_int_eq(s.fits, 12 + 4);
	ck_assert_int_eq(f.r->status, CATACAL_OK);
	ck_assert_int_eq(f.r->failed_stage, CATACAL_DETECT_STAGE_NONE);
	catacal_detect_describe(f.r, buf, sizeof buf);
	ck_assert_msg(strstr(buf, "detected 48 points") != NULL, "%s", buf);
	/* the workspace may be at any alignment */
	ck_assert_int_eq(catacal_detect_run(&img, &pat, NULL, (char *)f.ws + 1, f.bytes - 1, f.r,
	                                    f.pts, CATACAL_DETECT_MAX_POINTS),
	                 f.bytes - 1 >= catacal_detect_workspace_bytes(img.width, img.height)
	                         ? CATACAL_OK
	                         : CATACAL_E_DETECT_WORKSPACE);
	fixture_close(&f);
	catacal_image_free(&img);
}
END_TEST

/* ---- the closed loop on the bundled renders ----------------------------------------- */

START_TEST(t_closed_loop_data)
{
	/* requirements: no wrong label, no point the truth calls invisible, at least 75 % of
	 * the visible points, RMS and worst errors in px */
	static const struct {
		const char *name;
		double max_rms, max_err;
	} cases[] = {
		{"paper-320x240", 0.03, 0.08},
		{"modern-640x480", 0.03, 0.08},
		{"hard-640x480", 0.04, 0.10},
	};
	struct catacal_pattern pat;
	size_t c;

	ck_assert_int_eq(catacal_pattern_read(TOP "/data/paper.pattern", &pat, NULL), CATACAL_OK);
	for (c = 0; c < sizeof cases / sizeof cases[0]; c++) {
		char path[512];
		struct catacal_image img;
		struct catacal_truth t;
		struct catacal_detect_result *r = malloc(sizeof *r);
		struct catacal_point pts[CATACAL_PATTERN_MAX_HLINES * 17];
		struct eval_stats s;
		int rc;

		snprintf(path, sizeof path, "%s/data/%s.pgm", TOP, cases[c].name);
		ck_assert_int_eq(catacal_pnm_read(path, CATACAL_PNM_GREY8, &img, NULL), CATACAL_OK);
		snprintf(path, sizeof path, "%s/data/%s.truth", TOP, cases[c].name);
		ck_assert_int_eq(catacal_truth_read(path, &t, NULL), CATACAL_OK);
		rc = catacal_detect_image(&img, &pat, NULL, r, pts, (int)(sizeof pts / sizeof pts[0]));
		ck_assert_msg(rc == CATACAL_OK, "%s: %s", cases[c].name, catacal_strerror(rc));
		eval_points(&t, pts, r->npoints, 1.0, &s);
		printf("closed loop %s: %d points (%d visible), %d wrong, %d not visible, rms %.4f px, "
		       "max %.4f px, centre error %.4f px\n",
		       cases[c].name, s.npoints, s.nvisible, s.wrong, s.invisible, s.rms, s.max,
		       hypot(r->centre[0] - t.params.model.u0, r->centre[1] - t.params.model.v0));
		ck_assert_int_ge(4 * s.npoints, 3 * s.nvisible);
		ck_assert_int_eq(s.wrong, 0);
		ck_assert_int_eq(s.invisible, 0);
		ck_assert_double_le(s.rms, cases[c].max_rms);
		ck_assert_double_le(s.max, cases[c].max_err);
		ck_assert_double_le(hypot(r->centre[0] - t.params.model.u0,
		                          r->centre[1] - t.params.model.v0),
		                    0.05);
		/* the top circle is circle 0 and the circles found come in order */
		ck_assert_int_eq(r->circles[0].index, 0);
		catacal_truth_free(&t);
		catacal_image_free(&img);
		free(r);
	}
}
END_TEST

/* ---- failures on crafted images ----------------------------------------------------- */

static int run_on(const struct catacal_image *img, const struct catacal_pattern *pat,
                  struct catacal_detect_result *r, int expect_stage, int expect_code)
{
	struct catacal_point *pts = calloc(CATACAL_DETECT_MAX_POINTS, sizeof *pts);
	char buf[400];
	int rc = catacal_detect_image(img, pat, NULL, r, pts, CATACAL_DETECT_MAX_POINTS);

	catacal_detect_describe(r, buf, sizeof buf);
	printf("  failure case: %s\n", buf);
	ck_assert_msg(rc == expect_code, "got %d (%s), expected %d (%s): %s", rc,
	              catacal_strerror(rc), expect_code, catacal_strerror(expect_code), buf);
	ck_assert_int_eq(r->status, rc);
	ck_assert_int_eq(r->failed_stage, expect_stage);
	ck_assert_int_eq(r->npoints, 0);
	ck_assert(r->detail && r->detail[0]);
	free(pts);
	return rc;
}

START_TEST(t_fail_blank_and_noise)
{
	struct catacal_pattern pat;
	struct catacal_image img;
	struct catacal_detect_result *r = malloc(sizeof *r);
	struct catacal_rng rng;
	size_t k;

	catacal_pattern_default(&pat);
	ck_assert_int_eq(catacal_image_alloc(&img, CATACAL_PIXFMT_GREY8, 320, 240), CATACAL_OK);
	memset(img.data, 128, 320 * 240);
	run_on(&img, &pat, r, CATACAL_DETECT_STAGE_CLASSIFY, CATACAL_E_DETECT_CONTRAST);
	/* pixel noise, uniform or Gaussian: no contrast above the noise */
	catacal_rng_seed(&rng, 5);
	for (k = 0; k < 320 * 240; k++)
		img.data[k] = (uint8_t)catacal_rng_below(&rng, 256);
	run_on(&img, &pat, r, CATACAL_DETECT_STAGE_CLASSIFY, CATACAL_E_DETECT_CONTRAST);
	for (k = 0; k < 320 * 240; k++) {
		double v = 128.0 + 40.0 * catacal_rng_normal(&rng);

		img.data[k] = (uint8_t)(v < 0 ? 0 : v > 255 ? 255 : v);
	}
	run_on(&img, &pat, r, CATACAL_DETECT_STAGE_CLASSIFY, CATACAL_E_DETECT_CONTRAST);
	/* noise of coarser grain (random 6 x 6 tiles, mild pixel noise): contrast, but no
	 * round dark region of the disc's size */
	{
		uint8_t tiles[54][41];
		int x, y;

		for (y = 0; y < 41; y++)
			for (x = 0; x < 54; x++)
				tiles[x][y] = (uint8_t)catacal_rng_below(&rng, 256);
		for (y = 0; y < 240; y++)
			for (x = 0; x < 320; x++) {
				double v = tiles[x / 6][y / 6] + 2.0 * catacal_rng_normal(&rng);

				img.data[y * 320 + x] = (uint8_t)(v < 0 ? 0 : v > 255 ? 255 : v);
			}
	}
	run_on(&img, &pat, r, CATACAL_DETECT_STAGE_DISC, CATACAL_E_DETECT_NO_DISC);
	catacal_image_free(&img);
	free(r);
}
END_TEST

START_TEST(t_fail_crafted_grids)
{
	struct grid_scene g, g0;
	struct catacal_pattern pat, pat0;
	struct catacal_image img;
	struct catacal_detect_result *r = malloc(sizeof *r);
	int k;

	scene_default(&g0, &pat0);

	/* a pattern with 3 lines, detected as the 12-line pattern: the gaps are 4 spacings,
	 * they add up to 12, and only 3 lines carry points... that is a valid view of a
	 * 12-line grid with 9 lines hidden; with the lines at 120 deg of a 17-line pattern
	 * the gaps are 5.67 spacings: no labelling exists, another pattern */
	g = g0;
	pat = pat0;
	g.nlines = 3;
	for (k = 0; k < 3; k++)
		g.theta[k] = 0.1 + 2.0 * M_PI * k / 3.0;
	scene_render(&g, &img, 1.0, 21);
	pat.vertical_lines = 17;
	run_on(&img, &pat, r, CATACAL_DETECT_STAGE_MATCH, CATACAL_E_DETECT_PATTERN);
	catacal_image_free(&img);

	/* a disc on plain paper: the angular accumulator has no modes */
	g = g0;
	g.nlines = 0;
	g.ncircles = 0;
	scene_render(&g, &img, 1.0, 22);
	run_on(&img, &pat0, r, CATACAL_DETECT_STAGE_ANGULAR, CATACAL_E_DETECT_FEW_LINES);
	catacal_image_free(&img);

	/* rings but no lines: the rings' moire on the pixel grid gives weak modes along the
	 * axes, which the line fits reject */
	g = g0;
	g.nlines = 0;
	scene_render(&g, &img, 1.0, 22);
	run_on(&img, &pat0, r, CATACAL_DETECT_STAGE_LINES, CATACAL_E_DETECT_LINE_FIT);
	catacal_image_free(&img);

	/* two lines: whatever else the accumulator offers, the fits keep fewer than min_lines */
	g = g0;
	g.nlines = 2;
	scene_render(&g, &img, 1.0, 22);
	run_on(&img, &pat0, r, CATACAL_DETECT_STAGE_LINES, CATACAL_E_DETECT_LINE_FIT);
	catacal_image_free(&img);

	/* more lines than the pattern has */
	g = g0;
	pat = pat0;
	pat.vertical_lines = 8;
	scene_render(&g, &img, 1.0, 23);
	run_on(&img, &pat, r, CATACAL_DETECT_STAGE_LINES, CATACAL_E_DETECT_LINE_COUNT);
	catacal_image_free(&img);

	/* lines that miss the centre alternately by +-2.5 px: no common point */
	g = g0;
	for (k = 0; k < g.nlines; k++)
		g.line_offset[k] = k % 2 ? 2.5 : -2.5;
	scene_render(&g, &img, 1.0, 24);
	run_on(&img, &pat0, r, CATACAL_DETECT_STAGE_CENTRE, CATACAL_E_DETECT_CENTRE);
	catacal_image_free(&img);

	/* no circles at all */
	g = g0;
	g.ncircles = 0;
	scene_render(&g, &img, 1.0, 25);
	run_on(&img, &pat0, r, CATACAL_DETECT_STAGE_RADIAL, CATACAL_E_DETECT_FEW_CIRCLES);
	catacal_image_free(&img);

	/* two rings, each between white and gray paper: the radial accumulator finds them,
	 * but no profile across them has flanks that agree, so no ellipse is fitted */
	g = g0;
	g.ncircles = 2;
	g.gray_from = g.radius[1];
	g.gray_to = g.radius[0];
	scene_render(&g, &img, 1.0, 26);
	run_on(&img, &pat0, r, CATACAL_DETECT_STAGE_ELLIPSES, CATACAL_E_DETECT_ELLIPSE_FIT);
	catacal_image_free(&img);

	/* a middle circle missing: the gaps do not shrink steadily */
	g = g0;
	g.radius[2] = g.radius[3];
	g.ring_width[2] = g.ring_width[3];
	g.ncircles = 3;
	scene_render(&g, &img, 1.0, 27);
	run_on(&img, &pat0, r, CATACAL_DETECT_STAGE_MATCH, CATACAL_E_DETECT_CIRCLE_ORDER);
	catacal_image_free(&img);

	/* the top circle missing: too far inside the band's edge */
	g = g0;
	for (k = 0; k < 3; k++) {
		g.radius[k] = g0.radius[k + 1];
		g.ring_width[k] = g0.ring_width[k + 1];
	}
	g.ncircles = 3;
	scene_render(&g, &img, 1.0, 28);
	run_on(&img, &pat0, r, CATACAL_DETECT_STAGE_MATCH, CATACAL_E_DETECT_CIRCLE_ORDER);
	catacal_image_free(&img);

	/* the pattern cut by the image border: no line ends inside the image */
	g = g0;
	g.band = 400.0;
	scene_render(&g, &img, 1.0, 29);
	run_on(&img, &pat0, r, CATACAL_DETECT_STAGE_MATCH, CATACAL_E_DETECT_BORDER);
	catacal_image_free(&img);
	free(r);
}
END_TEST

START_TEST(t_fail_arguments)
{
	struct grid_scene g;
	struct catacal_pattern pat, bad;
	struct catacal_image img, rgb;
	struct detect_fixture f;
	struct catacal_detect_params p;

	scene_default(&g, &pat);
	scene_render(&g, &img, 1.0, 31);
	fixture_open(&f, &img);
	ck_assert_int_eq(catacal_detect_run(&img, &pat, NULL, f.ws, 100, f.r, f.pts, 1000),
	                 CATACAL_E_DETECT_WORKSPACE);
	ck_assert_int_eq(f.r->failed_stage, CATACAL_DETECT_STAGE_CLASSIFY);
	ck_assert_int_eq(catacal_detect_run(&img, &pat, NULL, NULL, f.bytes, f.r, f.pts, 1000),
	                 CATACAL_E_DETECT_WORKSPACE);
	ck_assert_int_eq(catacal_detect_run(&img, &pat, NULL, f.ws, f.bytes, f.r, f.pts, 10),
	                 CATACAL_E_BUFFER);
	ck_assert_int_eq(f.r->failed_stage, CATACAL_DETECT_STAGE_INTERSECT);
	ck_assert_int_eq(catacal_detect_run(NULL, &pat, NULL, f.ws, f.bytes, f.r, f.pts, 1000),
	                 CATACAL_E_INVAL);
	ck_assert_int_eq(catacal_detect_run(&img, &pat, NULL, f.ws, f.bytes, NULL, f.pts, 1000),
	                 CATACAL_E_INVAL);
	bad = pat;
	bad.vertical_lines = 1;
	ck_assert_int_eq(catacal_detect_run(&img, &bad, NULL, f.ws, f.bytes, f.r, f.pts, 1000),
	                 CATACAL_E_PATTERN);
	bad = pat;
	bad.vertical_lines = CATACAL_DETECT_MAX_LINES + 1;
	bad.line_width_mm = 0.1;
	ck_assert_int_eq(catacal_detect_run(&img, &bad, NULL, f.ws, f.bytes, f.r, f.pts, 1000),
	                 CATACAL_E_UNSUPPORTED);
	catacal_detect_params_default(&p);
	p.min_lines = 1;
	ck_assert_int_eq(catacal_detect_run(&img, &pat, &p, f.ws, f.bytes, f.r, f.pts, 1000),
	                 CATACAL_E_INVAL);
	ck_assert_int_eq(catacal_image_alloc(&rgb, CATACAL_PIXFMT_RGB24, 64, 64), CATACAL_OK);
	ck_assert_int_eq(catacal_detect_run(&rgb, &pat, NULL, f.ws, f.bytes, f.r, f.pts, 1000),
	                 CATACAL_E_IMAGE_FORMAT);
	catacal_image_free(&rgb);
	fixture_close(&f);
	catacal_image_free(&img);
}
END_TEST

/* Issue 15 D10: a pattern with fewer circles than the image names the mismatch (it said
 * "buffer or workspace too small" when the points array had the pattern's size). */
START_TEST(t_fail_fewer_circles_than_image)
{
	struct catacal_pattern pat;
	struct catacal_image img;
	struct catacal_detect_result *r = malloc(sizeof *r);
	struct catacal_point *pts;
	char buf[400];
	int rc;

	ck_assert_int_eq(catacal_pattern_read(TOP "/data/paper.pattern", &pat, NULL), CATACAL_OK);
	ck_assert_int_eq(catacal_pnm_read(TOP "/data/modern-640x480.pgm", CATACAL_PNM_GREY8, &img,
	                                  NULL),
	                 CATACAL_OK);
	pat.horizontal_lines = 3; /* the image shows 5 of the 6 printed circles, 4+ are found */
	pts = calloc((size_t)catacal_pattern_points(&pat), sizeof *pts);
	rc = catacal_detect_image(&img, &pat, NULL, r, pts, catacal_pattern_points(&pat));
	catacal_detect_describe(r, buf, sizeof buf);
	printf("  D10: %s\n", buf);
	ck_assert_msg(rc == CATACAL_E_DETECT_PATTERN, "got %d (%s): %s", rc, catacal_strerror(rc),
	              buf);
	ck_assert_int_eq(r->failed_stage, CATACAL_DETECT_STAGE_ELLIPSES);
	ck_assert_int_eq(r->found, r->ncircles);
	ck_assert_int_gt(r->found, 3);
	ck_assert_int_eq(r->expected, 3);
	ck_assert(strstr(buf, "horizontal_lines") != NULL);
	free(pts);
	free(r);
	catacal_image_free(&img);
}
END_TEST

/* ---- robustness (issue 10): renders with one factor each, and the negative set -------- */

static void scene_scale(struct dscene *s, double f)
{
	s->o.width = (int)(640 * f + 0.5);
	s->o.height = (int)(480 * f + 0.5);
	s->m.u0 = (s->m.u0 + 0.5) * f - 0.5;
	s->m.v0 = (s->m.v0 + 0.5) * f - 0.5;
	s->m.alpha *= f;
}

/*
 * Each case: detection succeeds, no wrong label, no point the truth calls invisible, at
 * least min_recall of the visible points (margin 2 px), RMS against the truth below
 * max_rms. The bounds are about 1.5 x what was measured when the case was added (in the
 * comment: RMS, recall).
 */
START_TEST(t_robust_factors)
{
	static const struct {
		const char *name;
		double max_rms, min_recall;
	} cases[] = {
		{"one-sided light (exp(-d / 120 px))", 0.04, 0.75},   /* 0.0249, 80 % */
		{"linear gradient 0.85 per rim radius", 0.02, 0.75},  /* 0.0106, 80 % */
		{"defocus growing to 4 px at the rim", 0.015, 0.75},  /* 0.0070, 80 % */
		{"rotational blur 0.3 deg at 1280x960", 0.012, 0.9},  /* 0.0056, 100 % */
		{"2592x1944", 0.012, 0.65},                           /* 0.0063, 73 % */
		{"line width 0.6 .. 1.6 mm along the print", 0.07, 0.45}, /* 0.0456, 51 % */
		{"wide top circle at the border (k 2.4)", 0.02, 0.7}, /* 0.0106, 79 %; was 75 wrong */
		{"seam gap 1 mm, glass dark behind", 0.015, 0.75},    /* 0.0082, 80 %; was 18 lines */
	};
	size_t c;

	for (c = 0; c < sizeof cases / sizeof cases[0]; c++) {
		struct dscene s;
		struct catacal_image img;
		struct catacal_truth t;
		struct catacal_detect_result *r = malloc(sizeof *r);
		struct catacal_point *pts = calloc(CATACAL_DETECT_MAX_POINTS, sizeof *pts);
		struct eval_stats st;
		char buf[400];
		int rc;

		dscene_default(&s);
		switch (c) {
		case 0: s.light_px = 120.0; break;
		case 1: s.o.gradient[0] = 0.85; break;
		case 2: s.defocus_rim_px = 4.0; break;
		case 3:
			scene_scale(&s, 2.0);
			s.rot_blur_deg = 0.3;
			break;
		case 4:
			scene_scale(&s, 4.05);
			s.o.supersample = 2;
			s.o.blur_sigma_px = 1.5;
			break;
		case 5:
			s.width_sectors = 8;
			s.width_lo = 0.6;
			s.width_hi = 1.6;
			break;
		case 6:
			s.m.k = 2.4;
			s.m.alpha = 250.0;
			s.pat.margin_mm = 8.0;
			s.o.noise_sigma = 4.0;
			break;
		case 7:
			s.m.dx = s.m.dy = 0.0;
			s.seam_gap_mm = 1.0;
			s.seam_azimuth = 1.0;
			s.o.background = 70.0;
			break;
		}
		ck_assert_int_eq(dscene_make(&s, &img, &t), CATACAL_OK);
		rc = catacal_detect_image(&img, &s.pat, NULL, r, pts, CATACAL_DETECT_MAX_POINTS);
		catacal_detect_describe(r, buf, sizeof buf);
		ck_assert_msg(rc == CATACAL_OK, "%s: %s", cases[c].name, buf);
		eval_points(&t, pts, r->npoints, 1.0, &st);
		printf("robust %-42s %3d of %3d visible, %d wrong, rms %.4f px, max %.4f px\n",
		       cases[c].name, st.matched, st.nvisible, st.wrong, st.rms, st.max);
		ck_assert_msg(st.wrong == 0 && st.invisible == 0, "%s: %d wrong, %d invisible",
		              cases[c].name, st.wrong, st.invisible);
		ck_assert_msg(st.matched >= cases[c].min_recall * st.nvisible, "%s: recall %d of %d",
		              cases[c].name, st.matched, st.nvisible);
		ck_assert_msg(st.rms <= cases[c].max_rms, "%s: rms %.4f px", cases[c].name, st.rms);
		catacal_truth_free(&t);
		catacal_image_free(&img);
		free(pts);
		free(r);
	}
}
END_TEST

/* The negative set: each fails cleanly, with a detection code, a stage and a reason (blank
 * images and pure noise: t_fail_blank_and_noise). */
START_TEST(t_robust_negative)
{
	struct dscene s;
	struct catacal_image img;
	struct catacal_pattern p17;
	struct catacal_detect_result *r = malloc(sizeof *r);
	struct catacal_point *pts = calloc(CATACAL_DETECT_MAX_POINTS, sizeof *pts);
	char buf[400];
	int rc, c;

	for (c = 0; c < 3; c++) {
		dscene_default(&s);
		p17 = s.pat;
		if (c == 0) {
			s.checkerboard = 1; /* a planar checkerboard seen in the mirror */
		} else if (c == 1) {
			s.pat.vertical_lines = 12; /* a 12-line cylinder, read with a 17-line file */
		} else {
			s.o.blur_sigma_px = 15.0; /* hopelessly defocused */
		}
		ck_assert_int_eq(dscene_make(&s, &img, NULL), CATACAL_OK);
		rc = catacal_detect_image(&img, &p17, NULL, r, pts, CATACAL_DETECT_MAX_POINTS);
		catacal_detect_describe(r, buf, sizeof buf);
		printf("  negative %d: %s\n", c, buf);
		ck_assert_msg(rc <= CATACAL_E_DETECT && rc >= CATACAL_E_DETECT_HEADING, "%d: %s", c,
		              buf);
		ck_assert_int_eq(r->status, rc);
		ck_assert(r->failed_stage >= 0 && r->failed_stage < CATACAL_DETECT_NSTAGES);
		ck_assert_int_eq(r->npoints, 0);
		ck_assert(r->detail && r->detail[0]);
		if (c == 1)
			ck_assert_int_eq(rc, CATACAL_E_DETECT_PATTERN);
		catacal_image_free(&img);
	}
	free(pts);
	free(r);
}
END_TEST

/* The mirror's rim cuts the band below the top circle: the lines end at the rim, the top
 * circle is not seen. No label may be wrong: fail, or label right. */
START_TEST(t_robust_rim_cuts_band)
{
	struct dscene s;
	struct catacal_image img;
	struct catacal_truth t;
	struct catacal_detect_result *r = malloc(sizeof *r);
	struct catacal_point *pts = calloc(CATACAL_DETECT_MAX_POINTS, sizeof *pts);
	struct eval_stats st;
	char buf[400];
	int rc;

	dscene_default(&s);
	s.o.rim_radius_px = 140.0; /* between the images of circles 0 (163 px) and 1 (111 px) */
	ck_assert_int_eq(dscene_make(&s, &img, &t), CATACAL_OK);
	rc = catacal_detect_image(&img, &s.pat, NULL, r, pts, CATACAL_DETECT_MAX_POINTS);
	catacal_detect_describe(r, buf, sizeof buf);
	printf("  rim cuts the band: %s\n", buf);
	if (rc == CATACAL_OK) {
		eval_points(&t, pts, r->npoints, 1.0, &st);
		ck_assert_msg(st.wrong == 0, "%d wrong labels", st.wrong);
	} else {
		ck_assert(r->detail && r->detail[0]);
		ck_assert_int_eq(r->npoints, 0);
	}
	catacal_truth_free(&t);
	catacal_image_free(&img);
	free(pts);
	free(r);
}
END_TEST

/* ---- the circle next to the camera's disc, the one-sided light, the circle count ------ */

/*
 * A ring 3.4 px outside the disc (its inner edge; the disc's blurred edge reaches into the
 * profiles of that ring): the disc's edge is modelled in the profiles, so the ring is
 * fitted and its 12 intersections reported, at the analytic radius.
 */
START_TEST(t_circle_next_to_disc)
{
	static const double radius[5] = {150.0, 102.0, 72.0, 54.0, 42.0};
	struct grid_scene g;
	struct catacal_pattern pat;
	struct catacal_image img;
	struct detect_fixture f;
	int k, on4 = 0;

	scene_default(&g, &pat);
	g.ncircles = 5;
	for (k = 0; k < 5; k++) {
		g.radius[k] = radius[k];
		g.ring_width[k] = 0.1 * (k == 0 ? radius[0] - radius[1] : radius[k - 1] - radius[k]);
	}
	g.disc = 38.0; /* the innermost ring spans 41.4 .. 42.6 px */
	pat.horizontal_lines = 5;
	scene_render(&g, &img, 2.0, 21);
	fixture_open(&f, &img);
	ck_assert_int_eq(catacal_detect_run(&img, &pat, &f.p, f.ws, f.bytes, f.r, f.pts,
	                                    CATACAL_DETECT_MAX_POINTS),
	                 CATACAL_OK);
	ck_assert_int_eq(f.r->ncircles, 5);
	ck_assert_msg(fabs(f.r->circles[4].a - 42.0) < 0.05 && fabs(f.r->circles[4].b - 42.0) < 0.05,
	              "innermost ring: axes %g %g, true 42", f.r->circles[4].a, f.r->circles[4].b);
	for (k = 0; k < f.r->npoints; k++)
		if (f.pts[k].circle == 4) {
			double d = hypot(f.pts[k].px[0] - g.cx, f.pts[k].px[1] - g.cy);

			ck_assert_msg(fabs(d - 42.0) < 0.05, "point %d at %g px from the centre", k, d);
			on4++;
		}
	ck_assert_int_eq(on4, 12);
	fixture_close(&f);
	catacal_image_free(&img);
}
END_TEST

/*
 * A strong one-sided light (the paper 30 times brighter on one side of the rim than on the
 * other): the dim paper is darker than the midpoint of the image's levels, where the disc
 * stage used to merge it with the disc ("no central dark disc").
 */
START_TEST(t_disc_one_sided_light)
{
	static const double azimuth[3] = {0.3, 2.2, 4.4};
	int c;

	for (c = 0; c < 3; c++) {
		struct dscene s;
		struct catacal_image img;
		struct catacal_truth t;
		struct catacal_detect_result *r = malloc(sizeof *r);
		struct catacal_point *pts = calloc(CATACAL_DETECT_MAX_POINTS, sizeof *pts);
		struct eval_stats st;
		char buf[400];
		int rc;

		dscene_default(&s);
		s.o.light_ratio = 30.0;
		s.o.light_azimuth = azimuth[c];
		ck_assert_int_eq(dscene_make(&s, &img, &t), CATACAL_OK);
		rc = catacal_detect_image(&img, &s.pat, NULL, r, pts, CATACAL_DETECT_MAX_POINTS);
		catacal_detect_describe(r, buf, sizeof buf);
		ck_assert_msg(rc == CATACAL_OK, "light from %g rad: %s", azimuth[c], buf);
		ck_assert_msg(hypot(r->centre_init[0] - s.m.u0, r->centre_init[1] - s.m.v0) < 1.0,
		              "disc at (%g, %g), camera centre (%g, %g)", r->centre_init[0],
		              r->centre_init[1], s.m.u0, s.m.v0);
		eval_points(&t, pts, r->npoints, 1.0, &st);
		printf("one-sided light 30 from %.1f rad: %d of %d visible, %d wrong, rms %.4f px\n",
		       azimuth[c], st.matched, st.nvisible, st.wrong, st.rms);
		ck_assert_int_eq(st.wrong, 0);
		ck_assert_int_eq(st.invisible, 0);
		catacal_truth_free(&t);
		catacal_image_free(&img);
		free(pts);
		free(r);
	}
}
END_TEST

/*
 * A detection that succeeds can be calibrated: with 2 rings in the image (the solver needs
 * 3 circles) the default parameters fail with CATACAL_E_DETECT_FEW_CIRCLES; asked for 2
 * (min_circles), the same image is detected.
 */
START_TEST(t_min_circles)
{
	struct grid_scene g;
	struct catacal_pattern pat;
	struct catacal_image img;
	struct detect_fixture f;
	int rc;

	scene_default(&g, &pat);
	g.ncircles = 2;
	pat.horizontal_lines = 2;
	scene_render(&g, &img, 2.0, 23);
	fixture_open(&f, &img);
	ck_assert_int_eq(f.p.min_circles, 3);
	rc = catacal_detect_run(&img, &pat, &f.p, f.ws, f.bytes, f.r, f.pts,
	                        CATACAL_DETECT_MAX_POINTS);
	ck_assert_int_eq(rc, CATACAL_E_DETECT_FEW_CIRCLES);
	ck_assert_int_eq(f.r->npoints, 0);
	ck_assert(f.r->detail && f.r->detail[0]);
	f.p.min_circles = 2;
	rc = catacal_detect_run(&img, &pat, &f.p, f.ws, f.bytes, f.r, f.pts,
	                        CATACAL_DETECT_MAX_POINTS);
	ck_assert_msg(rc == CATACAL_OK, "min_circles 2: %s", catacal_strerror(rc));
	ck_assert_int_eq(f.r->npoints, 24);
	fixture_close(&f);
	catacal_image_free(&img);
}
END_TEST

/* ---- the rim's aspect ratio ------------------------------------------------------- */

START_TEST(t_rim_aspect)
{
	static const double aspects[] = {1.0, 1.04, 0.95};
	struct catacal_pattern pat;
	size_t c;

	catacal_pattern_default(&pat);
	for (c = 0; c < sizeof aspects / sizeof aspects[0]; c++) {
		struct catacal_model m;
		struct catacal_render_options o;
		struct catacal_image img;
		struct catacal_detect_ellipse rim;
		struct catacal_detect_params p;
		struct catacal_detect_result *r = malloc(sizeof *r);
		struct catacal_point *pts = calloc(CATACAL_PATTERN_MAX_POINTS, sizeof *pts);
		size_t bytes;
		void *ws;
		double aspect = 0.0;

		/* a 640x480 camera seeing the whole rim (radius 190 px along u) */
		catacal_model_default(&m);
		m.u0 = 321.3;
		m.v0 = 238.6;
		m.alpha = 300.0;
		m.aspect = aspects[c];
		catacal_render_options_default(&o);
		o.rim_radius_px = 190.0;
		o.noise_sigma = 2.0;
		o.blur_sigma_px = 0.7;
		o.seed = 51 + c;
		ck_assert_int_eq(catacal_render(&m, &pat, &o, &img, NULL), CATACAL_OK);
		bytes = catacal_detect_workspace_bytes(img.width, img.height);
		ws = malloc(bytes);
		/* the detector with the aspect ratio, then the rim about its centre */
		catacal_detect_params_default(&p);
		p.aspect = aspects[c];
		ck_assert_int_eq(catacal_detect_run(&img, &pat, &p, ws, bytes, r, pts,
		                                    CATACAL_PATTERN_MAX_POINTS),
		                 CATACAL_OK);
		ck_assert_int_eq(catacal_detect_rim_aspect(&img, r->centre, r->band_outer_px, ws, bytes,
		                                           &rim, &aspect),
		                 CATACAL_OK);
		printf("rim: true aspect %.4f, measured %.5f (rim a %.2f b %.2f, %d rays)\n",
		       aspects[c], aspect, rim.a, rim.b, rim.samples);
		ck_assert_msg(fabs(aspect - aspects[c]) < 0.002, "aspect %.5f, true %.4f", aspect,
		              aspects[c]);
		ck_assert(fabs(rim.centre[0] - m.u0) < 0.2 && fabs(rim.centre[1] - m.v0) < 0.2);
		/* no rim in the image: the default rim (0.98 x the asymptote) is far outside */
		if (c == 0) {
			struct catacal_image img2;

			o.rim_radius_px = 0.0;
			ck_assert_int_eq(catacal_render(&m, &pat, &o, &img2, NULL), CATACAL_OK);
			ck_assert_int_eq(catacal_detect_rim_aspect(&img2, r->centre, r->band_outer_px, ws,
			                                           bytes, &rim, &aspect),
			                 CATACAL_E_DETECT_RIM);
			catacal_image_free(&img2);
			ck_assert_int_eq(catacal_detect_rim_aspect(&img, NULL, 0.0, ws, bytes, &rim,
			                                           &aspect),
			                 CATACAL_E_INVAL);
			ck_assert_int_eq(catacal_detect_rim_aspect(&img, r->centre, 0.0, ws, 10, &rim,
			                                           &aspect),
			                 CATACAL_E_DETECT_WORKSPACE);
		}
		free(ws);
		free(r);
		free(pts);
		catacal_image_free(&img);
	}
}
END_TEST

/* ---- files, overlay, tool ----------------------------------------------------------- */

START_TEST(t_points_file)
{
	struct catacal_point in[3] = {
		{0, 0, {27.5, 0.0, 0.0}, {412.25, 240.5}},
		{1, 2, {26.0, 8.9, -20.0}, {350.125, 251.0625}},
		{16, 4, {26.0, -8.9, -40.0}, {0.5, 479.25}},
	},
	                    *out = NULL;
	static const char *const bad[] = {
		"image_width = 10\n",
		"catacal_points = 2\nimage_width = 10\nimage_height = 10\ncount = 0\n",
		"catacal_points = 1\nimage_width = 10\nimage_height = 10\npoint = 0 0 1 2 3 4 5\n",
		"catacal_points = 1\nimage_width = 10\nimage_height = 10\ncount = 1\n",
		"catacal_points = 1\nimage_width = 10\nimage_height = 10\ncount = 1\npoint = 0 0 1 2 3 "
		"4\n",
		"catacal_points = 1\nimage_width = 10\nimage_height = 10\ncount = 1\npoint = 0 0 1 2 3 "
		"4 nan\n",
		"catacal_points = 1\nimage_width = 10\nimage_height = 10\ncount = 1\npoint = -1 0 1 2 "
		"3 4 5\n",
		"catacal_points = 1\nimage_width = 10\nimage_height = 10\ncount = 0\npoint = 0 0 1 2 3 "
		"4 5\n",
		"catacal_points = 1\nimage_width = 10\nimage_height = 10\ncount = 0\nwhat = 3\n",
		"catacal_points = 1\nimage_width = 0\nimage_height = 10\ncount = 0\n",
	};
	struct catacal_diag diag;
	int n, w, h, k;
	size_t b;

	ck_assert_int_eq(catacal_points_write(tu_tmp("p.txt"), 640, 480, in, 3, &diag), CATACAL_OK);
	ck_assert_int_eq(catacal_points_read(tu_tmp("p.txt"), &w, &h, &out, &n, &diag), CATACAL_OK);
	ck_assert_int_eq(n, 3);
	ck_assert_int_eq(w, 640);
	ck_assert_int_eq(h, 480);
	for (k = 0; k < 3; k++) {
		ck_assert_int_eq(out[k].line, in[k].line);
		ck_assert_int_eq(out[k].circle, in[k].circle);
		ck_assert_double_eq(out[k].px[0], in[k].px[0]);
		ck_assert_double_eq(out[k].px[1], in[k].px[1]);
		ck_assert_double_eq(out[k].pw[2], in[k].pw[2]);
	}
	free(out);
	for (b = 0; b < sizeof bad / sizeof bad[0]; b++) {
		tu_write_file(tu_tmp("bad.txt"), bad[b], strlen(bad[b]));
		out = NULL;
		ck_assert_msg(catacal_points_read(tu_tmp("bad.txt"), NULL, NULL, &out, &n, &diag) < 0,
		              "accepted bad file %zu", b);
		ck_assert_msg(diag.msg[0] != '\0', "no message for bad file %zu", b);
		ck_assert_ptr_null(out);
	}
	in[1].px[0] = NAN;
	ck_assert_int_eq(catacal_points_write(tu_tmp("q.txt"), 640, 480, in, 3, &diag),
	                 CATACAL_E_NONFINITE);
}
END_TEST

START_TEST(t_overlay_and_tool)
{
	struct grid_scene g;
	struct catacal_pattern pat;
	struct catacal_image img, pic;
	struct catacal_detect_result *r = malloc(sizeof *r);
	struct catacal_point pts[100];
	double res[200];
	const uint8_t *p;
	char *out;
	int rc, k, lines = 0;

	scene_default(&g, &pat);
	scene_render(&g, &img, 1.0, 41);
	ck_assert_int_eq(catacal_detect_image(&img, &pat, NULL, r, pts, 100), CATACAL_OK);
	for (k = 0; k < 2 * r->npoints; k++)
		res[k] = 0.05;
	ck_assert_int_eq(catacal_overlay_draw(&img, r, pts, r->npoints, res, NULL, &pic),
	                 CATACAL_OK);
	ck_assert_int_eq(pic.format, CATACAL_PIXFMT_RGB24);
	/* the refined centre's cross is red */
	p = pic.data + (size_t)floor(r->centre[1] + 0.5) * pic.stride +
	    3 * (size_t)floor(r->centre[0] + 0.5);
	ck_assert(p[0] == 255 && p[1] == 40 && p[2] == 40);
	catacal_image_free(&pic);
	ck_assert_int_eq(catacal_overlay_draw(NULL, r, pts, 1, NULL, NULL, &pic), CATACAL_E_INVAL);

	/* the tool on the bundled modern sample */
	rc = tu_run(&out, "'%s/bin/catacal-detect' --pattern '%s/data/paper.pattern' -o '%s' "
	                  "--overlay '%s' --truth '%s/data/modern-640x480.truth' "
	                  "'%s/data/modern-640x480.pgm'",
	            BUILD_DIR, TOP, tu_tmp("pts.txt"), tu_tmp("ov.ppm"), TOP, TOP);
	ck_assert_msg(rc == 0, "%s", out);
	for (k = 0; out[k]; k++)
		if ((k == 0 || out[k - 1] == '\n') && out[k] != '#')
			lines++;
	ck_assert_int_ge(lines, 68);
	ck_assert_msg(strstr(out, " 0 do not,") != NULL, "%s", out);
	free(out);
	rc = tu_run(&out, "head -c 2 '%s'", tu_tmp("ov.ppm"));
	ck_assert_int_eq(rc, 0);
	ck_assert_str_eq(out, "P6");
	free(out);
	rc = tu_run(&out, "'%s/bin/catacal-detect' -q '%s/data/paper.pattern'", BUILD_DIR, TOP);
	ck_assert_msg(rc == 3, "a pattern file as the image: exit %d, expected 3 (input): %s", rc,
	              out);
	free(out);
	rc = tu_run(&out, "'%s/bin/catacal-detect' -q --bogus x.pgm", BUILD_DIR);
	ck_assert_msg(rc == 2, "a bad option: exit %d, expected 2 (usage): %s", rc, out);
	free(out);
	catacal_image_free(&img);
	free(r);
}
END_TEST

/* ---- the heading mark (issue 10 item 5): line 0 doubled, found, mirrored, missing ---- */

/* Flip a GREY8 image left-right: the image of the mirrored world (a strip printed
 * mirrored, seen by a camera whose centre column is mirrored too). */
static void flip_columns(struct catacal_image *img)
{
	int x, y;

	for (y = 0; y < img->height; y++) {
		uint8_t *row = img->data + (size_t)y * (size_t)img->stride;

		for (x = 0; x < img->width / 2; x++) {
			uint8_t t = row[x];

			row[x] = row[img->width - 1 - x];
			row[img->width - 1 - x] = t;
		}
	}
}

/* Scenes with the mark, over the pattern's turn and real-camera factors: line 0 is the
 * doubled line (the truth's labels with no shift), no label wrong; mirrored, the detector
 * says so; a pattern file declaring a mark the image lacks fails cleanly. */
START_TEST(t_heading_mark)
{
	static const double psi_deg[] = {0.0, 7.0, 25.0, 100.0, 171.0, 250.0, 333.0};
	struct catacal_detect_result *r = malloc(sizeof *r);
	struct catacal_point *pts = calloc(CATACAL_DETECT_MAX_POINTS, sizeof *pts);
	int c, found = 0, mirrored = 0, ncases = (int)(sizeof psi_deg / sizeof psi_deg[0]) + 4;

	for (c = 0; c < ncases; c++) {
		struct dscene s;
		struct catacal_image img;
		struct catacal_truth t;
		struct catacal_pattern plain;
		struct eval_stats st;
		char buf[400];
		int rc, k, np = (int)(sizeof psi_deg / sizeof psi_deg[0]);

		dscene_default(&s);
		s.pat.heading_mark = CATACAL_HEADING_DOUBLE;
		s.m.psi = psi_deg[c % np] * (M_PI / 180.0);
		if (c == np)
			scene_scale(&s, 0.5); /* 320x240 */
		else if (c == np + 1)
			s.o.helix_pitch_mm = 1.0;
		else if (c == np + 2)
			s.o.line_width_var = 0.5;
		else if (c == np + 3) {
			s.o.mirror_tilt = 0.5 * (M_PI / 180.0);
			s.o.mirror_tilt_azimuth = 0.7;
		}
		ck_assert_int_eq(dscene_make(&s, &img, &t), CATACAL_OK);
		rc = catacal_detect_image(&img, &s.pat, NULL, r, pts, CATACAL_DETECT_MAX_POINTS);
		catacal_detect_describe(r, buf, sizeof buf);
		ck_assert_msg(rc == CATACAL_OK, "case %d: %s", c, buf);
		eval_points(&t, pts, r->npoints, 1.0, &st);
		printf("heading case %2d: %3d of %3d visible, %d wrong, shift %d (line_shift %d)\n", c,
		       st.matched, st.nvisible, st.wrong, st.shift, r->line_shift);
		ck_assert_msg(st.wrong == 0 && st.shift == 0, "case %d: %d wrong, shift %d", c,
		              st.wrong, st.shift);
		ck_assert(r->line_shift >= 0 && r->line_shift < s.pat.vertical_lines);
		ck_assert_int_eq(r->lines[0].index, 0);
		for (k = 1; k < r->npoints; k++) /* line-major from line 0 */
			ck_assert_int_ge(pts[k].line, pts[k - 1].line);
		found++;
		/* without the key the same image detects as before (the mark is not a line) */
		plain = s.pat;
		plain.heading_mark = CATACAL_HEADING_NONE;
		rc = catacal_detect_image(&img, &plain, NULL, r, pts, CATACAL_DETECT_MAX_POINTS);
		catacal_detect_describe(r, buf, sizeof buf);
		ck_assert_msg(rc == CATACAL_OK, "case %d without the key: %s", c, buf);
		eval_points(&t, pts, r->npoints, 1.0, &st);
		ck_assert_int_eq(st.wrong, 0);
		ck_assert_int_eq(r->line_shift, 0);
		/* mirrored */
		flip_columns(&img);
		rc = catacal_detect_image(&img, &s.pat, NULL, r, pts, CATACAL_DETECT_MAX_POINTS);
		catacal_detect_describe(r, buf, sizeof buf);
		ck_assert_msg(rc == CATACAL_E_DETECT_MIRRORED, "case %d mirrored: %s", c, buf);
		ck_assert_int_eq(r->status, rc);
		ck_assert_int_eq(r->failed_stage, CATACAL_DETECT_STAGE_MATCH);
		ck_assert_int_eq(r->npoints, 0);
		mirrored++;
		catacal_truth_free(&t);
		catacal_image_free(&img);
	}
	printf("heading mark: found %d of %d, mirrored recognised %d of %d\n", found, ncases,
	       mirrored, ncases);
	{
		/* a pattern file that declares a mark the image does not have */
		struct dscene s;
		struct catacal_image img;
		struct catacal_pattern marked;
		char buf[400];
		int rc;

		dscene_default(&s);
		ck_assert_int_eq(dscene_make(&s, &img, NULL), CATACAL_OK);
		marked = s.pat;
		marked.heading_mark = CATACAL_HEADING_DOUBLE;
		rc = catacal_detect_image(&img, &marked, NULL, r, pts, CATACAL_DETECT_MAX_POINTS);
		catacal_detect_describe(r, buf, sizeof buf);
		printf("  no mark in the image: %s\n", buf);
		ck_assert_int_eq(rc, CATACAL_E_DETECT_HEADING);
		ck_assert_int_eq(r->npoints, 0);
		ck_assert(r->detail && r->detail[0]);
		catacal_image_free(&img);
	}
	free(pts);
	free(r);
}
END_TEST

/* The pattern file's key: parsed, written back, checked. */
START_TEST(t_heading_pattern_file)
{
	static const char *const base = "catacal_pattern = 1\ndiameter_mm = 55\nvertical_lines = "
	                                "17\nhorizontal_lines = 6\nspacing_mm = 10\n";
	struct catacal_pattern p, q;
	struct catacal_diag diag;
	char text[512];

	snprintf(text, sizeof text, "%sline_width_mm = 1\nheading_mark = double\n", base);
	ck_assert_int_eq(catacal_pattern_parse(text, "t", &p, &diag), CATACAL_OK);
	ck_assert_int_eq(p.heading_mark, CATACAL_HEADING_DOUBLE);
	ck_assert_int_eq(catacal_pattern_write(tu_tmp("h.pattern"), &p, &diag), CATACAL_OK);
	ck_assert_int_eq(catacal_pattern_read(tu_tmp("h.pattern"), &q, &diag), CATACAL_OK);
	ck_assert_int_eq(q.heading_mark, CATACAL_HEADING_DOUBLE);
	snprintf(text, sizeof text, "%sline_width_mm = 1\nheading_mark = none\n", base);
	ck_assert_int_eq(catacal_pattern_parse(text, "t", &p, &diag), CATACAL_OK);
	ck_assert_int_eq(p.heading_mark, CATACAL_HEADING_NONE);
	/* no key: no mark, and a file without one is written as before (no key) */
	snprintf(text, sizeof text, "%sline_width_mm = 1\n", base);
	ck_assert_int_eq(catacal_pattern_parse(text, "t", &p, &diag), CATACAL_OK);
	ck_assert_int_eq(p.heading_mark, CATACAL_HEADING_NONE);
	ck_assert_int_eq(catacal_pattern_write(tu_tmp("n.pattern"), &p, &diag), CATACAL_OK);
	{
		size_t len;
		char *f = tu_read_file(tu_tmp("n.pattern"), &len);

		ck_assert_ptr_null(strstr(f, "heading_mark"));
		free(f);
	}
	snprintf(text, sizeof text, "%sline_width_mm = 1\nheading_mark = yes\n", base);
	ck_assert_int_eq(catacal_pattern_parse(text, "t", &p, &diag), CATACAL_E_RANGE);
	ck_assert_ptr_nonnull(strstr(diag.msg, "heading_mark"));
	/* 2 mm lines 10.2 mm apart: the mark would touch line 0 */
	snprintf(text, sizeof text, "%sline_width_mm = 2\nheading_mark = double\n", base);
	ck_assert_int_eq(catacal_pattern_parse(text, "t", &p, &diag), CATACAL_E_PATTERN);
	ck_assert_ptr_nonnull(strstr(diag.msg, "heading_mark"));
	catacal_pattern_default(&p);
	ck_assert_int_eq(p.heading_mark, CATACAL_HEADING_NONE);
	p.heading_mark = 2;
	ck_assert_int_eq(catacal_pattern_check(&p), CATACAL_E_PATTERN);
}
END_TEST

Suite *catacal_suite_detect(void);
Suite *catacal_suite_detect(void)
{
	Suite *s = suite_create("detect");
	TCase *tc = tu_tcase("blocks", 30);

	tcase_add_test(tc, t_params);
	tcase_add_test(tc, t_acc_peaks);
	tcase_add_test(tc, t_acc_trend_running);
	tcase_add_test(tc, t_line_fit_outliers);
	tcase_add_test(tc, t_ellipse_fits);
	tcase_add_test(tc, t_intersect);
	suite_add_tcase(s, tc);
	tc = tu_tcase("stages", 60);
	tcase_add_test(tc, t_stages_synthetic);
	tcase_add_test(tc, t_run_debug_clock);
	tcase_add_test(tc, t_closed_loop_data);
	suite_add_tcase(s, tc);
	tc = tu_tcase("failures", 120);
	tcase_add_test(tc, t_fail_blank_and_noise);
	tcase_add_test(tc, t_fail_crafted_grids);
	tcase_add_test(tc, t_fail_arguments);
	tcase_add_test(tc, t_fail_fewer_circles_than_image);
	suite_add_tcase(s, tc);
	tc = tu_tcase("robust", 300);
	tcase_add_test(tc, t_robust_factors);
	tcase_add_test(tc, t_robust_negative);
	tcase_add_test(tc, t_robust_rim_cuts_band);
	tcase_add_test(tc, t_circle_next_to_disc);
	tcase_add_test(tc, t_disc_one_sided_light);
	tcase_add_test(tc, t_min_circles);
	suite_add_tcase(s, tc);
	tc = tu_tcase("files", 60);
	tcase_add_test(tc, t_rim_aspect);
	tcase_add_test(tc, t_points_file);
	tcase_add_test(tc, t_overlay_and_tool);
	suite_add_tcase(s, tc);
	tc = tu_tcase("heading", 300);
	tcase_add_test(tc, t_heading_mark);
	tcase_add_test(tc, t_heading_pattern_file);
	suite_add_tcase(s, tc);
	return s;
}
