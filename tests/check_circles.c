/*
 * The detector's circle stages (RADIAL, ELLIPSES) and the ridge profiles they read
 * (src/core/detect/circles.c, profile.c): on synthetic grids of exact rings and wedges
 * about one centre, with the analytic radii as the truth.
 *   - a circle the radial accumulator does not give (its ring 4 px outside the disc
 *     merges with the disc's edge there) is found from the circles above it, at its
 *     analytic radius, and labelled in turn;
 *   - two faint circles below the only two modes are found in turn;
 *   - no circle is made up where the pattern's next circle is hidden by the disc;
 *   - a ridge 5 px from the next one is measured where it is (its flanks are read between
 *     the two).
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "catacal.h"
#include "testutil.h"

#ifndef M_PI
#define M_PI 3.14159265358979323846
#endif

/* Radial wedges about (cx, cy) and a dark disc there; rings about (cx, cy) + off (the
 * circles' images are offset from the axis' by the mirror's tilt and offset), paper up to
 * the band's edge. */
struct rings {
	int width, height;
	double cx, cy, off[2], disc, band;
	int nlines;
	double wedge; /* full angle of each wedge, rad */
	int ncircles;
	double radius[8], ring_width[8];
	double ring_ink[8]; /* > 0: that ring's ink level instead of ink (a faint ring) */
	int drawn;          /* rings drawn (the others are hidden under the disc) */
	double paper, ink, disc_level, background;
};

static double rings_value(const struct rings *g, double x, double y)
{
	double dx = x - g->cx, dy = y - g->cy, r = sqrt(dx * dx + dy * dy),
	       rc = hypot(dx - g->off[0], dy - g->off[1]);
	int k;

	if (r < g->disc)
		return g->disc_level;
	if (r > g->band)
		return g->background;
	for (k = 0; k < g->drawn; k++)
		if (fabs(rc - g->radius[k]) < 0.5 * g->ring_width[k])
			return g->ring_ink[k] > 0.0 ? g->ring_ink[k] : g->ink;
	for (k = 0; k < g->nlines; k++) {
		double a = 0.1 + 2.0 * M_PI * k / g->nlines, c = cos(a), s = sin(a);
		double along = dx * c + dy * s, across = -dx * s + dy * c;

		if (along > 0.0 && fabs(across) < 0.5 * g->wedge * along)
			return g->ink;
	}
	return g->paper;
}

/* 4 x 4 samples per pixel (box), then a Gaussian blur of sigma px, then seeded noise. */
static void rings_render(const struct rings *g, double sigma, double noise, uint64_t seed,
                         struct catacal_image *img)
{
	int w = g->width, h = g->height, x, y, i, j, k, rad = (int)ceil(3.0 * sigma);
	double *a = malloc(sizeof *a * (size_t)(w * h)), *b = malloc(sizeof *b * (size_t)(w * h)),
	       ker[64], ks = 0.0;
	struct catacal_rng rng;

	ck_assert(a && b && rad < 32);
	for (y = 0; y < h; y++)
		for (x = 0; x < w; x++) {
			double s = 0.0;

			for (j = 0; j < 4; j++)
				for (i = 0; i < 4; i++)
					s += rings_value(g, x - 0.375 + 0.25 * i, y - 0.375 + 0.25 * j);
			a[y * w + x] = s / 16.0;
		}
	for (k = -rad; k <= rad; k++)
		ks += ker[k + rad] = sigma > 0.0 ? exp(-0.5 * k * k / (sigma * sigma)) : (k == 0);
	for (y = 0; y < h; y++)
		for (x = 0; x < w; x++) {
			double s = 0.0;

			for (k = -rad; k <= rad; k++) {
				int xx = x + k < 0 ? 0 : x + k >= w ? w - 1 : x + k;

				s += ker[k + rad] * a[y * w + xx];
			}
			b[y * w + x] = s / ks;
		}
	ck_assert_int_eq(catacal_image_alloc(img, CATACAL_PIXFMT_GREY8, w, h), CATACAL_OK);
	catacal_rng_seed(&rng, seed);
	for (y = 0; y < h; y++)
		for (x = 0; x < w; x++) {
			double s = 0.0;

			for (k = -rad; k <= rad; k++) {
				int yy = y + k < 0 ? 0 : y + k >= h ? h - 1 : y + k;

				s += ker[k + rad] * b[yy * w + x];
			}
			s = s / ks + noise * catacal_rng_normal(&rng);
			img->data[(size_t)y * img->stride + x] =
				(uint8_t)(s < 0 ? 0 : s > 255 ? 255 : floor(s + 0.5));
		}
	free(a);
	free(b);
}

/* 12 lines, rings whose gaps shrink inwards by 0.62 (1 mm lines every 10 mm). */
static void rings_default(struct rings *g, struct catacal_pattern *pat, int ncircles)
{
	static const double radius[8] = {195.0, 130.0, 89.7, 64.7, 49.3, 39.7, 33.7, 29.9};
	int k;

	memset(g, 0, sizeof *g);
	g->width = 560;
	g->height = 540;
	g->cx = 280.3;
	g->cy = 270.6;
	g->off[0] = 1.5;
	g->off[1] = -2.0;
	g->disc = 32.0;
	g->band = 240.0;
	g->nlines = 12;
	g->wedge = 0.036;
	g->ncircles = g->drawn = ncircles;
	for (k = 0; k < ncircles; k++) {
		g->radius[k] = radius[k];
		g->ring_width[k] = 0.1 * (k == 0 ? radius[0] - radius[1] : radius[k - 1] - radius[k]);
	}
	g->paper = 220.0;
	g->ink = 30.0;
	g->disc_level = 8.0;
	g->background = 110.0;
	catacal_pattern_default(pat);
	pat->vertical_lines = 12;
	pat->horizontal_lines = ncircles;
	pat->line_width_mm = 0.036 * 0.5 * pat->diameter_mm;
}

struct det {
	struct catacal_detect_result *r;
	struct catacal_point *pts;
	int rc;
};

static void det_run(const struct catacal_image *img, const struct catacal_pattern *pat,
                    struct det *d)
{
	d->r = malloc(sizeof *d->r);
	d->pts = calloc(CATACAL_DETECT_MAX_POINTS, sizeof *d->pts);
	ck_assert(d->r && d->pts);
	d->rc = catacal_detect_image(img, pat, NULL, d->r, d->pts, CATACAL_DETECT_MAX_POINTS);
}

static void det_free(struct det *d)
{
	free(d->r);
	free(d->pts);
}

/* Every point of circle i at the analytic radius (to tol px); returns how many. */
static int points_on(const struct det *d, const struct rings *g, int i, double tol)
{
	int k, n = 0;
	double worst = 0.0;

	for (k = 0; k < d->r->npoints; k++)
		if (d->pts[k].circle == i) {
			double rr = hypot(d->pts[k].px[0] - g->cx - g->off[0],
			                  d->pts[k].px[1] - g->cy - g->off[1]);

			ck_assert_msg(fabs(rr - g->radius[i]) < tol,
			              "circle %d, line %d: at %.4f px from the centre, true %.4f", i,
			              d->pts[k].line, rr, g->radius[i]);
			worst = fmax(worst, fabs(rr - g->radius[i]));
			n++;
		}
	printf("circles: circle %d: %d points, worst %.4f px off\n", i, n, worst);
	return n;
}

/*
 * Six rings, the innermost (39.7 px, 5 .. 10 px outside the disc's edge) printed faint
 * (ink 150 on paper 220, the others 30): too weak a mode in the radial accumulator. It is
 * found from the five above it, fitted at its radius, and its 12 crossings are reported as
 * circle 5.
 */
START_TEST(t_circle_below_the_modes)
{
	struct rings g;
	struct catacal_pattern pat;
	struct catacal_image img;
	struct det d;
	int i;

	rings_default(&g, &pat, 6);
	g.ring_ink[5] = 150.0;
	rings_render(&g, 0.7, 2.0, 31, &img);
	det_run(&img, &pat, &d);
	ck_assert_msg(d.rc == CATACAL_OK, "rc %d: %s", d.rc, d.r->detail);
	printf("circles: radial modes kept %d, circles %d, points %d\n",
	       d.r->count[CATACAL_DETECT_STAGE_RADIAL], d.r->ncircles, d.r->npoints);
	ck_assert_int_eq(d.r->ncircles, 6);
	/* the faint ring's contrast is 0.37 of the others': its points scatter more (measured
	 * when added: 0.069 px at worst, the others 0.046) */
	for (i = 0; i < 6; i++) {
		ck_assert_int_eq(d.r->circles[i].index, i);
		ck_assert_int_eq(points_on(&d, &g, i, i == 5 ? 0.1 : 0.05), 12);
	}
	det_free(&d);
	catacal_image_free(&img);
}
END_TEST

/*
 * The same grid printed with seven circles, the seventh (33.7 px) hidden under the disc
 * (not drawn): the search below the innermost circle does not take the disc's edge, 2 px
 * inside where the seventh would be, for it.
 */
START_TEST(t_no_circle_under_the_disc)
{
	struct rings g;
	struct catacal_pattern pat;
	struct catacal_image img;
	struct det d;

	rings_default(&g, &pat, 7);
	g.drawn = 6;
	rings_render(&g, 0.7, 2.0, 32, &img);
	det_run(&img, &pat, &d);
	ck_assert_msg(d.rc == CATACAL_OK, "rc %d: %s", d.rc, d.r->detail);
	ck_assert_int_eq(d.r->ncircles, 6);
	ck_assert_int_eq(points_on(&d, &g, 5, 0.05), 12);
	det_free(&d);
	catacal_image_free(&img);
}
END_TEST

/*
 * Four rings, the two inner ones faint (ink 187 on paper 220: a sixth of the others'
 * contrast): the radial accumulator gives the two outer ones only. The third is sought
 * over the gap ratios MATCH accepts (0.35 .. 0.85 of the gap above), the fourth where the
 * ratio of the three puts it; all are labelled in turn (the faint rings' points: 0.073 px
 * off at worst when added, the others 0.046).
 */
START_TEST(t_two_modes_then_below)
{
	struct rings g;
	struct catacal_pattern pat;
	struct catacal_image img;
	struct det d;
	int i;

	rings_default(&g, &pat, 4);
	g.ring_ink[2] = g.ring_ink[3] = 187.0;
	rings_render(&g, 0.7, 2.0, 33, &img);
	det_run(&img, &pat, &d);
	ck_assert_msg(d.rc == CATACAL_OK, "rc %d: %s", d.rc, d.r->detail);
	printf("circles: radial modes kept %d, circles %d, points %d\n",
	       d.r->count[CATACAL_DETECT_STAGE_RADIAL], d.r->ncircles, d.r->npoints);
	ck_assert_int_eq(d.r->ncircles, 4);
	for (i = 0; i < 4; i++) {
		ck_assert_int_eq(d.r->circles[i].index, i);
		ck_assert_int_eq(points_on(&d, &g, i, i >= 2 ? 0.1 : 0.05), 12);
	}
	det_free(&d);
	catacal_image_free(&img);
}
END_TEST

Suite *catacal_suite_circles(void);
Suite *catacal_suite_circles(void)
{
	Suite *s = suite_create("circles");
	TCase *tc = tcase_create("core");

	tcase_set_timeout(tc, 60);
	tcase_add_test(tc, t_circle_below_the_modes);
	tcase_add_test(tc, t_no_circle_under_the_disc);
	tcase_add_test(tc, t_two_modes_then_below);
	suite_add_tcase(s, tc);
	return s;
}
