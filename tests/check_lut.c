/*
 * Views and tables: parameter checks, every entry of every kind of view against the exact
 * double-precision mapping, the geometry of each view checked against the world (a scene
 * rendered through the model and unwarped: a poster must read the right way round, the
 * pattern's vertical lines must stay vertical; a 3-D point must land where an independent
 * pinhole puts it; the ground view must keep floor distances), table files (round trip,
 * corruption, truncation, versions, foreign calibrations) and the two tools.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "catacal.h"
#include "testutil.h"

#define DEG (M_PI / 180.0)

/* the paper's mirror seen by a 640x480 camera (DESIGN.md 5) */
static void model_640(struct catacal_model *m)
{
	catacal_model_default(m);
	m->u0 = 319.68;
	m->v0 = 235.86;
	m->alpha = 391.44;
	m->dx = 0.6;
	m->dy = -0.4;
	m->dz = -3.7;
	m->psi = 0.3;
}

static struct catacal_view pano_view(void)
{
	struct catacal_view v;

	v.kind = CATACAL_VIEW_PANO;
	catacal_view_pano_default(&v.u.pano);
	return v;
}

static struct catacal_view persp_view(double yaw, double pitch, double roll, double hfov)
{
	struct catacal_view v;

	v.kind = CATACAL_VIEW_PERSPECTIVE;
	catacal_view_perspective_default(&v.u.perspective);
	v.u.perspective.yaw = yaw;
	v.u.perspective.pitch = pitch;
	v.u.perspective.roll = roll;
	v.u.perspective.hfov = hfov;
	return v;
}

static struct catacal_view ground_view(double h, double extent, double mpp, double heading)
{
	struct catacal_view v;

	v.kind = CATACAL_VIEW_GROUND;
	v.u.ground.camera_height_mm = h;
	v.u.ground.extent_mm = extent;
	v.u.ground.mm_per_px = mpp;
	v.u.ground.heading = heading;
	return v;
}

/* ---- parameters ---------------------------------------------------------------------- */

START_TEST(t_defaults_and_checks)
{
	struct catacal_view v;
	int w, h, i;

	v = pano_view();
	ck_assert_int_eq(catacal_view_size(&v, &w, &h), 0);
	ck_assert_int_eq(w, 1440);
	/* square pixels at the horizon: 1440 (tan 20 - tan -50) / 2 pi */
	ck_assert_int_eq(h, (int)(1440 * (tan(20 * DEG) + tan(50 * DEG)) / (2 * M_PI) + 0.5));
	v.kind = CATACAL_VIEW_EQUIRECT;
	catacal_view_equirect_default(&v.u.equirect);
	ck_assert_int_eq(catacal_view_size(&v, &w, &h), 0);
	ck_assert_int_eq(h, 280); /* 1440 * 70 / 360 */
	v = persp_view(0, 0, 0, 90 * DEG);
	ck_assert_int_eq(catacal_view_size(&v, &w, &h), 0);
	ck_assert(w == 640 && h == 480);
	v.kind = CATACAL_VIEW_GROUND;
	catacal_view_ground_default(&v.u.ground);
	ck_assert_int_eq(catacal_view_size(&v, &w, &h), 0);
	ck_assert(w == 400 && h == 400);

	/* each out-of-range field alone is refused */
	for (i = 0; i < 12; i++) {
		struct catacal_view_pano p;

		catacal_view_pano_default(&p);
		switch (i) {
		case 0: p.width = 0; break;
		case 1: p.width = CATACAL_LUT_MAX_DIM + 1; break;
		case 2: p.height = -1; break;
		case 3: p.azimuth_range = 0; break;
		case 4: p.azimuth_range = 7; break;
		case 5: p.elev_min = -M_PI / 2; break;
		case 6: p.elev_max = M_PI / 2; break;
		case 7: p.elev_max = p.elev_min; break;
		case 8: p.flip = 2; break;
		case 9: p.azimuth_start = NAN; break;
		case 10: p.elev_min = INFINITY; break;
		case 11: p.width = 8000, p.elev_min = -1.5, p.elev_max = 1.5; break; /* auto h */
		}
		ck_assert_msg(catacal_view_pano_check(&p) == CATACAL_E_LUT_VIEW, "pano case %d", i);
	}
	for (i = 0; i < 7; i++) {
		struct catacal_view_perspective p;

		catacal_view_perspective_default(&p);
		switch (i) {
		case 0: p.width = 0; break;
		case 1: p.height = CATACAL_LUT_MAX_DIM + 1; break;
		case 2: p.pitch = 1.6; break;
		case 3: p.hfov = 0.5 * DEG; break;
		case 4: p.hfov = 171 * DEG; break;
		case 5: p.yaw = NAN; break;
		case 6: p.roll = INFINITY; break;
		}
		ck_assert_msg(catacal_view_perspective_check(&p) == CATACAL_E_LUT_VIEW, "persp %d",
		              i);
	}
	for (i = 0; i < 6; i++) {
		struct catacal_view_ground g;

		catacal_view_ground_default(&g);
		switch (i) {
		case 0: g.camera_height_mm = 0; break;
		case 1: g.extent_mm = -1; break;
		case 2: g.mm_per_px = 0; break;
		case 3: g.mm_per_px = 1e-3; break; /* 2 000 000 px */
		case 4: g.heading = NAN; break;
		case 5: g.extent_mm = 1e-3; break; /* rounds to 0 px */
		}
		ck_assert_msg(catacal_view_ground_check(&g) == CATACAL_E_LUT_VIEW, "ground %d", i);
	}
	{
		struct catacal_view_equirect q;

		catacal_view_equirect_default(&q);
		q.elev_min = -M_PI / 2;
		q.elev_max = M_PI / 2;
		ck_assert_int_eq(catacal_view_equirect_check(&q), 0); /* poles are fine here */
		q.elev_max = 1.6;
		ck_assert_int_eq(catacal_view_equirect_check(&q), CATACAL_E_LUT_VIEW);
	}
	v.kind = (enum catacal_view_kind)9;
	ck_assert_int_eq(catacal_view_check(&v), CATACAL_E_LUT_VIEW);
	ck_assert_int_eq(catacal_view_check(NULL), CATACAL_E_INVAL);
	ck_assert_int_eq(catacal_view_pano_check(NULL), CATACAL_E_INVAL);
	ck_assert_str_eq(catacal_view_kind_name(CATACAL_VIEW_GROUND), "ground");
	ck_assert_str_eq(catacal_view_kind_name((enum catacal_view_kind)0), "unknown");

	/* sources and fractional bits */
	ck_assert_int_eq(catacal_lut_frac_bits(320, 240), 6);
	ck_assert_int_eq(catacal_lut_frac_bits(1024, 1024), 6);
	ck_assert_int_eq(catacal_lut_frac_bits(1280, 960), 5);
	ck_assert_int_eq(catacal_lut_frac_bits(2048, 16), 5);
	ck_assert_int_eq(catacal_lut_frac_bits(4096, 4096), 4);
	ck_assert_int_eq(catacal_lut_frac_bits(4097, 4), 0);
	ck_assert_int_eq(catacal_lut_frac_bits(1, 100), 0);
	{
		struct catacal_lut_source s;

		catacal_lut_source_default(&s, 640, 480);
		ck_assert_int_eq(catacal_lut_source_check(&s), 0);
		s.disc_radius_px = 30;
		s.rim_radius_px = 20;
		ck_assert_int_eq(catacal_lut_source_check(&s), CATACAL_E_LUT_VIEW);
		s.rim_radius_px = 0; /* no rim: any disc */
		ck_assert_int_eq(catacal_lut_source_check(&s), 0);
		s.disc_radius_px = -1;
		ck_assert_int_eq(catacal_lut_source_check(&s), CATACAL_E_LUT_VIEW);
		catacal_lut_source_default(&s, 5000, 480);
		ck_assert_int_eq(catacal_lut_source_check(&s), CATACAL_E_LUT_SIZE);
	}
}
END_TEST

START_TEST(t_build_refuses)
{
	struct catacal_model m;
	struct catacal_lut_source s;
	struct catacal_view v = pano_view();
	struct catacal_lut lut;
	uint32_t *buf = malloc(1440 * 400 * 4);

	model_640(&m);
	catacal_lut_source_default(&s, 640, 480);
	v.u.pano.height = 400;
	ck_assert_int_eq(catacal_lut_build(&m, &s, &v, buf, 1440 * 400 * 4 - 1, &lut),
	                 CATACAL_E_BUFFER);
	ck_assert_int_eq(catacal_lut_build(&m, &s, &v, NULL, 0, &lut), CATACAL_E_INVAL);
	m.k = 1.5;
	ck_assert_int_eq(catacal_lut_build(&m, &s, &v, buf, 1440 * 400 * 4, &lut),
	                 CATACAL_E_MODEL_K);
	model_640(&m);
	v.u.pano.azimuth_range = -1;
	ck_assert_int_eq(catacal_lut_build(&m, &s, &v, buf, 1440 * 400 * 4, &lut),
	                 CATACAL_E_LUT_VIEW);
	v = pano_view();
	s.width = 1;
	ck_assert_int_eq(catacal_lut_build(&m, &s, &v, buf, 1440 * 400 * 4, &lut),
	                 CATACAL_E_LUT_SIZE);
	free(buf);
}
END_TEST

/* ---- every entry against the exact mapping -------------------------------------------- */

/*
 * Distance, in fractional steps, from the exact position to the edge of the valid region
 * (for entries where the builder and the exact mapping disagree on validity: that is
 * only allowed on the boundary itself).
 */
static double boundary_margin(const struct catacal_model *m, const struct catacal_lut_source *s,
                              int fb, const double px[2])
{
	double sc = (double)(1 << fb), a = px[0] * sc + 0.5, b = px[1] * sc + 0.5, d;
	double du = px[0] - m->u0, dv = (px[1] - m->v0) / m->aspect, r = sqrt(du * du + dv * dv);

	d = fabs(a);
	d = fmin(d, fabs(a - (s->width - 1) * sc));
	d = fmin(d, fabs(b));
	d = fmin(d, fabs(b - (s->height - 1) * sc));
	if (s->rim_radius_px > 0)
		d = fmin(d, fabs(r - s->rim_radius_px) * sc);
	d = fmin(d, fabs(r - s->disc_radius_px) * sc);
	return d;
}

START_TEST(t_entries_exact)
{
	struct {
		double u0, v0, alpha, k, aspect;
		int sw, sh;
		double rim, disc;
	} models[] = {
		{159.84, 117.93, 195.72, 3.92, 1.0, 320, 240, 0, 0},       /* the paper's */
		{319.68, 235.86, 391.44, 3.92, 1.0, 640, 480, 230, 40},    /* rim and disc */
		{331.2, 229.4, 402.0, 5.1, 1.07, 640, 480, 0, 30},         /* other mirror */
		{640.4, 479.1, 782.9, 3.92, 1.0, 1280, 960, 0, 0},         /* F = 5 */
		{1300.0, 970.0, 1560.0, 3.92, 1.0, 2600, 1950, 0, 0},      /* F = 4 */
	};
	struct catacal_view views[10];
	int nv = 0, mi, vi;
	double worst = 0;
	long checked = 0, outside = 0, boundary = 0;

	views[nv] = pano_view();
	views[nv++].u.pano.width = 999;
	views[nv] = pano_view();
	views[nv].u.pano.flip = 1;
	views[nv].u.pano.azimuth_start = 1.0;
	views[nv].u.pano.azimuth_range = 2.5;
	views[nv].u.pano.elev_max = 40 * DEG; /* beyond the asymptote at 44 deg? no: 40 */
	views[nv++].u.pano.height = 301;
	views[nv].kind = CATACAL_VIEW_EQUIRECT;
	catacal_view_equirect_default(&views[nv].u.equirect);
	views[nv].u.equirect.elev_min = -90 * DEG;
	views[nv].u.equirect.elev_max = 60 * DEG; /* rows above the asymptote: outside */
	views[nv++].u.equirect.width = 777;
	views[nv++] = persp_view(0.0, 0.0, 0.0, 90 * DEG);
	views[nv++] = persp_view(1.0, -0.4, 0.3, 100 * DEG);
	views[nv++] = persp_view(-2.5, 1.1, -0.7, 60 * DEG); /* mostly above the mirror */
	views[nv++] = persp_view(0.3, -M_PI / 2, 0.0, 150 * DEG); /* straight down */
	views[nv++] = ground_view(300, 2000, 5, 0);
	views[nv++] = ground_view(120, 1700, 6.3, 2.2);
	for (mi = 0; mi < (int)(sizeof models / sizeof models[0]); mi++) {
		struct catacal_model m;
		struct catacal_lut_source s;

		catacal_model_default(&m);
		m.u0 = models[mi].u0;
		m.v0 = models[mi].v0;
		m.alpha = models[mi].alpha;
		m.k = models[mi].k;
		m.aspect = models[mi].aspect;
		catacal_lut_source_default(&s, models[mi].sw, models[mi].sh);
		s.rim_radius_px = models[mi].rim;
		s.disc_radius_px = models[mi].disc;
		for (vi = 0; vi < nv; vi++) {
			struct catacal_lut lut;
			double sc;
			int x, y, fb;

			ck_assert_int_eq(catacal_lut_make(&m, &s, &views[vi], &lut), 0);
			ck_assert_int_eq(catacal_lut_check(&lut, NULL), 0);
			fb = lut.frac_bits;
			sc = (double)(1 << fb);
			for (y = 0; y < lut.height; y++)
				for (x = 0; x < lut.width; x++) {
					uint32_t e = lut.entries[(size_t)y * lut.width + x];
					double px[2];
					int where, valid = e != CATACAL_LUT_OUTSIDE;

					if (catacal_lut_map(&m, &s, &views[vi], x, y, px, &where) != 0)
						ck_abort_msg("map failed at (%d, %d)", x, y);
					checked++;
					if (valid && where == CATACAL_LUT_INSIDE) {
						double du = fabs((double)(e & 0xFFFF) - px[0] * sc);
						double dv = fabs((double)(e >> 16) - px[1] * sc);

						worst = fmax(worst, fmax(du, dv));
						if (du > 0.5 + 1e-6 || dv > 0.5 + 1e-6)
							ck_abort_msg("model %d view %d (%d, %d): %.4f %.4f steps", mi,
							             vi, x, y, du, dv);
					} else if (valid != (where == CATACAL_LUT_INSIDE)) {
						double d = where == CATACAL_LUT_MISS
						                   ? 0
						                   : boundary_margin(&m, &s, fb, px);

						if (!(d < 1e-6))
							ck_abort_msg("model %d view %d (%d, %d): entry %s, exact %d, "
							             "%g steps from the boundary",
							             mi, vi, x, y, valid ? "valid" : "outside", where, d);
						boundary++;
					} else {
						outside++;
					}
				}
			catacal_lut_free(&lut);
		}
	}
	printf("entries: %ld checked against the exact mapping, worst %.6f fractional steps, "
	       "%ld outside, %ld on a boundary\n",
	       checked, worst, outside, boundary);
	ck_assert(worst <= 0.5 + 1e-6);
	ck_assert(outside > 1000 && boundary <= 3);
}
END_TEST

/* ---- the world, rendered ------------------------------------------------------------- */

/*
 * A scene around the camera, in R_c (mm): a poster on the wall X = 1000 facing the camera
 * and markings on the floor Z = -300. The poster's own coordinates are p (its right, as
 * seen by someone at F facing it: -Y, since R_c is right-handed with Z up) and q = Z. It
 * has a bright rectangle at its upper right, a mid-gray one at its lower left. The floor
 * has a bright disc ahead and to the right of the camera, a gray one behind and to the
 * left.
 */
static int scene(const double d[3])
{
	double tw = d[0] > 0 ? 1000.0 / d[0] : INFINITY, tf = d[2] < 0 ? -300.0 / d[2] : INFINITY;

	if (tw < tf) {
		double p = -tw * d[1], q = tw * d[2];

		if (p > 50 && p < 300 && q > 20 && q < 200)
			return 250;
		if (p > -300 && p < -50 && q > -300 && q < -100)
			return 150;
		return 60;
	}
	if (tf < INFINITY) {
		double X = tf * d[0], Y = tf * d[1];

		if (hypot(X - 500, Y + 500) < 120)
			return 250;
		if (hypot(X + 500, Y - 500) < 120)
			return 150;
		return 30;
	}
	return 0;
}

/* render a GREY8 frame of the scene (ss x ss samples per pixel) */
static void render_scene(const struct catacal_model *m, int w, int h, int ss,
                         int (*fn)(const struct catacal_model *, const double *),
                         struct catacal_image *img)
{
	int x, y, i, j;

	ck_assert_int_eq(catacal_image_alloc(img, CATACAL_PIXFMT_GREY8, w, h), 0);
	for (y = 0; y < h; y++)
		for (x = 0; x < w; x++) {
			double acc = 0;

			for (j = 0; j < ss; j++)
				for (i = 0; i < ss; i++) {
					double ray[3], u = x - 0.5 + (i + 0.5) / ss, v = y - 0.5 + (j + 0.5) / ss;

					if (catacal_model_backproject(m, u, v, ray) == 0)
						acc += fn(m, ray);
				}
			img->data[(size_t)y * img->stride + x] = (uint8_t)(acc / (ss * ss) + 0.5);
		}
}

static int scene_fn(const struct catacal_model *m, const double *ray)
{
	(void)m;
	return scene(ray);
}

/* centroid (column, row) of the pixels of columns [x0, x1) within +-10 of a level */
static int blob_in(const struct catacal_image *img, int level, int x0, int x1, double c[2])
{
	double sx = 0, sy = 0;
	long n = 0;
	int x, y;

	for (y = 0; y < img->height; y++)
		for (x = x0; x < x1; x++)
			if (abs(img->data[(size_t)y * img->stride + x] - level) <= 10) {
				sx += x;
				sy += y;
				n++;
			}
	c[0] = n ? sx / n : -1;
	c[1] = n ? sy / n : -1;
	return (int)(n > 50);
}

static int blob(const struct catacal_image *img, int level, double c[2])
{
	return blob_in(img, level, 0, img->width, c);
}

static void unwarp(const struct catacal_model *m, const struct catacal_image *src,
                   const struct catacal_view *v, struct catacal_image *out)
{
	struct catacal_lut_source s;
	struct catacal_lut lut;

	catacal_lut_source_default(&s, src->width, src->height);
	ck_assert_int_eq(catacal_lut_make(m, &s, v, &lut), 0);
	ck_assert_int_eq(catacal_image_alloc(out, CATACAL_PIXFMT_GREY8, lut.width, lut.height), 0);
	ck_assert_int_eq(catacal_remap(&lut, src, out, NULL), 0);
	catacal_lut_free(&lut);
}

START_TEST(t_views_read_like_the_world)
{
	struct catacal_model m;
	struct catacal_image src, out;
	struct catacal_view v;
	double bright[2], gray[2];
	int horizon;

	model_640(&m);
	render_scene(&m, 640, 480, 3, scene_fn, &src);
	if (getenv("CATACAL_TEST_KEEP"))
		catacal_pnm_write(tu_tmp("scene.pgm"), &src, NULL);

	/* panorama, the rows above the floor discs: the centre column looks along +X at the
	 * poster; its bright corner (the poster's upper right, azimuths -2.9 .. -16.7 deg) is
	 * right of the centre, at columns 731 .. 787, and above the horizon; its gray corner
	 * (lower left) left of the centre and below the horizon */
	v = pano_view();
	v.u.pano.elev_min = -20 * DEG;
	v.u.pano.elev_max = 20 * DEG;
	v.u.pano.height = 200;
	unwarp(&m, &src, &v, &out);
	horizon = 100;
	ck_assert(blob(&out, 250, bright) && blob(&out, 150, gray));
	printf("pano: bright corner at (%.1f, %.1f), gray at (%.1f, %.1f), centre 720, "
	       "horizon %d\n",
	       bright[0], bright[1], gray[0], gray[1], horizon);
	ck_assert(bright[0] > 731 && bright[0] < 787 && bright[1] < horizon);
	ck_assert(gray[0] > 1440 - 787 && gray[0] < 1440 - 731 && gray[1] > horizon);
	catacal_image_free(&out);
	v.u.pano.flip = 1; /* the mirror image: the corners change sides */
	unwarp(&m, &src, &v, &out);
	ck_assert(blob(&out, 250, bright) && blob(&out, 150, gray));
	ck_assert(bright[0] > 1439 - 787 && bright[0] < 1439 - 731 && bright[1] < horizon);
	ck_assert(gray[0] > 731 && gray[0] < 787);
	catacal_image_free(&out);
	/* the floor: the bright disc ahead right (azimuth -45 deg, column 899.5), the gray one
	 * behind left (+135 deg, column 179.5); each side searched alone, as the bright disc's
	 * edges pass through the gray level */
	v = pano_view();
	v.u.pano.elev_min = -40 * DEG;
	v.u.pano.elev_max = -20 * DEG;
	v.u.pano.height = 100;
	unwarp(&m, &src, &v, &out);
	ck_assert(blob_in(&out, 250, 720, 1440, bright) && blob_in(&out, 150, 0, 720, gray));
	{
		double none[2];

		ck_assert(!blob_in(&out, 250, 0, 720, none)); /* nothing bright behind left */
	}
	printf("pano, floor: bright disc at column %.1f, gray at %.1f\n", bright[0], gray[0]);
	ck_assert(fabs(bright[0] - 899.5) < 3 && fabs(gray[0] - 179.5) < 3);
	catacal_image_free(&out);

	/* perspective along +X: the poster's upper right is in the view's upper right, its
	 * lower left in the lower left */
	v = persp_view(0, 0, 0, 60 * DEG);
	unwarp(&m, &src, &v, &out);
	ck_assert(blob(&out, 250, bright) && blob_in(&out, 150, 0, 320, gray));
	printf("perspective: bright (%.1f, %.1f), gray (%.1f, %.1f)\n", bright[0], bright[1],
	       gray[0], gray[1]);
	ck_assert(bright[0] > 320 && bright[1] < 240);
	ck_assert(gray[0] < 320 && gray[1] > 240);
	catacal_image_free(&out);

	/* ground view, heading +X: the bright disc (ahead right) in the map's upper right, the
	 * gray one (behind left) in its lower left, 500 mm / 5 mm = 100 px from the centre
	 * along each axis */
	v = ground_view(300, 2000, 5, 0);
	unwarp(&m, &src, &v, &out);
	ck_assert(blob(&out, 250, bright) && blob_in(&out, 150, 0, 200, gray));
	printf("ground: bright (%.1f, %.1f), gray (%.1f, %.1f), centre 199.5\n", bright[0],
	       bright[1], gray[0], gray[1]);
	ck_assert(fabs(bright[0] - 299.5) < 2 && fabs(bright[1] - 99.5) < 2);
	ck_assert(fabs(gray[0] - 99.5) < 2 && fabs(gray[1] - 299.5) < 2);
	catacal_image_free(&out);
	catacal_image_free(&src);
}
END_TEST

/*
 * The pattern's vertical lines, with the pattern off-centre and rotated (Delta, psi):
 * every line is vertical in the world, so its azimuth seen from F is the same at every
 * height and it must be one column wide in the panorama, at the column of that azimuth.
 */
static const struct catacal_pattern *lines_pattern;

static int lines_fn(const struct catacal_model *m, const double *ray)
{
	const struct catacal_pattern *p = lines_pattern;
	double d[3], a, b, c, t, X, Y, Z, th, R = 0.5 * p->diameter_mm, best = 1e9;
	int j;

	catacal_model_dir_to_world(m, ray, d);
	/* |(dx, dy) + t (d0, d1)| = R */
	a = d[0] * d[0] + d[1] * d[1];
	b = 2 * (m->dx * d[0] + m->dy * d[1]);
	c = m->dx * m->dx + m->dy * m->dy - R * R;
	if (a < 1e-12)
		return 120;
	t = (-b + sqrt(b * b - 4 * a * c)) / (2 * a);
	X = m->dx + t * d[0];
	Y = m->dy + t * d[1];
	Z = m->dz + t * d[2];
	if (Z > 5 || Z < -45)
		return 120;
	th = atan2(Y, X);
	for (j = 0; j < p->vertical_lines; j++) {
		double dth = remainder(th - j * 2 * M_PI / p->vertical_lines, 2 * M_PI);

		best = fmin(best, fabs(dth) * R);
	}
	return best < 0.5 * p->line_width_mm ? 30 : 225;
}

START_TEST(t_pano_vertical_lines)
{
	struct catacal_model m;
	struct catacal_pattern pat;
	struct catacal_image src, out;
	struct catacal_view v = pano_view();
	double worst_dev = 0, worst_pos = 0, worst_tilt = 0, rms = 0;
	int j, nrms = 0;

	model_640(&m);
	catacal_pattern_default(&pat);
	pat.line_width_mm = 3; /* 4 to 9 px wide in the frame: little sampling error */
	ck_assert_int_eq(catacal_pattern_check(&pat), 0);
	lines_pattern = &pat;
	render_scene(&m, 640, 480, 4, lines_fn, &src);
	v.u.pano.elev_min = -50 * DEG;
	v.u.pano.elev_max = 5 * DEG;
	v.u.pano.height = 300;
	unwarp(&m, &src, &v, &out);
	for (j = 0; j < pat.vertical_lines; j++) {
		double pw[3], pc[3], phi, col, mean = 0, cols[300], scale[300];
		int y, n = 0;

		/* the line's azimuth seen from F, and its panorama column */
		catacal_pattern_point(&pat, j, 0, pw);
		catacal_model_world_to_mirror(&m, pw, pc);
		phi = atan2(pc[1], pc[0]);
		col = remainder(M_PI - phi, 2 * M_PI);
		if (col < 0)
			col += 2 * M_PI;
		col = col * 1440 / (2 * M_PI) - 0.5;
		for (y = 0; y < out.height; y++) {
			double sw = 0, sx = 0;
			int x;

			for (x = (int)col - 30; x <= (int)col + 30; x++) {
				int xx = (x + 1440) % 1440;
				double ink = 225.0 - out.data[(size_t)y * out.stride + xx];

				if (ink > 0) {
					sw += ink;
					sx += ink * x;
				}
			}
			if (sw < 500) /* above or below the band */
				continue;
			cols[n] = sx / sw;
			/* one panorama column is r(e) 2 pi / 1440 source pixels at this row */
			{
				double t = tan(5 * DEG) - (y + 0.5) * (tan(5 * DEG) + tan(50 * DEG)) / 300;

				ck_assert_int_eq(catacal_model_elevation_radius(&m, atan(t), &scale[n]), 0);
				scale[n] *= 2 * M_PI / 1440;
			}
			mean += cols[n++];
		}
		ck_assert_int_gt(n, 200);
		mean /= n;
		for (y = 0; y < n; y++) {
			worst_dev = fmax(worst_dev, fabs(cols[y] - mean) * scale[y]);
			rms += (cols[y] - mean) * (cols[y] - mean) * scale[y] * scale[y];
			nrms++;
		}
		/* a tilt or a bend: the top third against the bottom third */
		{
			double top = 0, bottom = 0;

			for (y = 0; y < n / 3; y++) {
				top += cols[y] / (n / 3);
				bottom += cols[n - 1 - y] / (n / 3);
			}
			worst_tilt = fmax(worst_tilt, fabs(top - bottom));
		}
		worst_pos = fmax(worst_pos, fabs(mean - col));
	}
	rms = sqrt(rms / nrms);
	printf("vertical lines: 17 lines, column wander over the rows %.3f source px RMS, %.3f "
	       "worst; top and bottom thirds %.3f columns apart at worst; mean column within "
	       "%.3f columns of the line's azimuth\n",
	       rms, worst_dev, worst_tilt, worst_pos);
	/* a wrong frame (Delta or psi applied, or the pattern frame used) would tilt or bend
	 * the lines by pixels; what is left is the sampling of the rendered lines and its
	 * bilinear interpolation, which wanders with the pixel grid's phase */
	ck_assert(worst_tilt < 0.05);
	ck_assert(worst_pos < 0.05);
	ck_assert(rms < 0.05);
	ck_assert(worst_dev < 0.15);
	catacal_image_free(&out);
	catacal_image_free(&src);
}
END_TEST

/* ---- the virtual pinhole ------------------------------------------------------------- */

/* rotate v about the unit axis a by angle t (Rodrigues) */
static void rotate(const double a[3], double t, const double v[3], double out[3])
{
	double c = cos(t), s = sin(t), d = a[0] * v[0] + a[1] * v[1] + a[2] * v[2];
	double x[3] = {a[1] * v[2] - a[2] * v[1], a[2] * v[0] - a[0] * v[2],
	               a[0] * v[1] - a[1] * v[0]};
	int i;

	for (i = 0; i < 3; i++)
		out[i] = v[i] * c + x[i] * s + a[i] * d * (1 - c);
}

/*
 * An independent pinhole: start from the camera looking along +X with its right along -Y
 * and its down along -Z (R_c is right-handed, Z up), roll about the optical axis, pitch
 * about the right axis (up is positive), yaw about +Z.
 */
static void pinhole_axes(double yaw, double pitch, double roll, double ax[3][3])
{
	const double z[3] = {0, 0, 1};
	double base[3][3] = {{0, -1, 0}, {0, 0, -1}, {1, 0, 0}}; /* right, down, forward */
	int i;

	for (i = 0; i < 3; i++) {
		double t1[3], t2[3];

		rotate(base[2], roll, base[i], t1);
		rotate(base[0], pitch, t1, t2);
		rotate(z, yaw, t2, ax[i]);
	}
}

/* bilinear interpolation of a table's decoded coordinates at a real position */
static int table_at(const struct catacal_lut *lut, double x, double y, double px[2])
{
	int x0 = (int)floor(x), y0 = (int)floor(y), i, j;
	double fx = x - x0, fy = y - y0;

	px[0] = px[1] = 0;
	if (x0 < 0 || y0 < 0 || x0 + 1 >= lut->width || y0 + 1 >= lut->height)
		return 0;
	for (j = 0; j < 2; j++)
		for (i = 0; i < 2; i++) {
			double q[2], wgt = (i ? fx : 1 - fx) * (j ? fy : 1 - fy);

			if (!catacal_lut_decode(lut, lut->entries[(size_t)(y0 + j) * lut->width + x0 + i],
			                        q))
				return 0;
			px[0] += wgt * q[0];
			px[1] += wgt * q[1];
		}
	return 1;
}

START_TEST(t_perspective_pinhole)
{
	struct catacal_model m;
	struct catacal_lut_source s;
	struct catacal_rng r;
	double worst = 0;
	int cam, n = 0;

	model_640(&m);
	catacal_lut_source_default(&s, 640, 480);
	catacal_rng_seed(&r, 21);
	for (cam = 0; cam < 12; cam++) {
		double yaw = catacal_rng_range(&r, -M_PI, M_PI), pitch = catacal_rng_range(&r, -1.2, 0.2);
		double roll = catacal_rng_range(&r, -0.8, 0.8), hfov = catacal_rng_range(&r, 0.6, 2.2);
		struct catacal_view v = persp_view(yaw, pitch, roll, hfov);
		double ax[3][3], f = 320 / tan(hfov / 2);
		struct catacal_lut lut;
		int k;

		if (cam == 0) /* the plain case first: ahead, level */
			v = persp_view(0, 0, 0, 90 * DEG), yaw = pitch = roll = 0, hfov = 90 * DEG,
			f = 320;
		pinhole_axes(yaw, pitch, roll, ax);
		ck_assert_int_eq(catacal_lut_make(&m, &s, &v, &lut), 0);
		for (k = 0; k < 300; k++) {
			/* a point in front of the camera, anywhere in its field */
			double a = catacal_rng_range(&r, -1, 1), b = catacal_rng_range(&r, -1, 1);
			double depth = catacal_rng_range(&r, 100, 5000), P[3], c[3], x, y;
			double want[2], got[2];
			int i;

			for (i = 0; i < 3; i++)
				P[i] = depth * (ax[2][i] + a * ax[0][i] + b * ax[1][i]);
			/* its pinhole pixel, from its camera coordinates */
			for (i = 0; i < 3; i++)
				c[i] = P[0] * ax[i][0] + P[1] * ax[i][1] + P[2] * ax[i][2];
			x = 319.5 + f * c[0] / c[2];
			y = 239.5 + f * c[1] / c[2];
			if (catacal_model_project_mirror(&m, P, want) != 0 || !table_at(&lut, x, y, got))
				continue;
			worst = fmax(worst, hypot(got[0] - want[0], got[1] - want[1]));
			n++;
		}
		catacal_lut_free(&lut);
	}
	{
		/* and the handedness spelled out: ahead (+X), to the right (-Y), up (+Z) */
		struct catacal_view v = persp_view(0, 0, 0, 90 * DEG);
		struct catacal_lut lut;
		double P[3] = {1000, -300, 200}, want[2], got[2];

		ck_assert_int_eq(catacal_lut_make(&m, &s, &v, &lut), 0);
		ck_assert_int_eq(catacal_model_project_mirror(&m, P, want), 0);
		ck_assert(table_at(&lut, 319.5 + 320 * 0.3, 239.5 - 320 * 0.2, got));
		ck_assert(hypot(got[0] - want[0], got[1] - want[1]) < 0.02);
		catacal_lut_free(&lut);
	}
	printf("pinhole: %d points, worst %.4f px between the table and the projection\n", n,
	       worst);
	ck_assert_int_gt(n, 1000);
	ck_assert(worst < 0.02);
}
END_TEST

/* ---- the ground view keeps floor distances -------------------------------------------- */

/*
 * How far from the true floor point a table entry may put a floor point d mm from the
 * foot of F: the entry is within 1 / 2^(F+1) px of the exact source pixel along u and v,
 * i.e. 0.71 / 2^F px in any direction; radially that moves the point by dd/dr times it
 * (d = h / tan(-e), r = r(e)), tangentially by d / r times it. Plus 0.01 mm of slack.
 */
static double floor_bound(const struct catacal_model *m, double h, double d, int fb)
{
	double e0 = -atan2(h, d), de = 1e-6, r0, r1, dd;

	ck_assert_int_eq(catacal_model_elevation_radius(m, e0, &r0), 0);
	ck_assert_int_eq(catacal_model_elevation_radius(m, e0 + de, &r1), 0);
	dd = fabs(h / tan(-(e0 + de)) - h / tan(-e0));
	return (dd / fabs(r1 - r0) + d / r0) * 0.71 / (1 << fb) + 0.01;
}

START_TEST(t_ground_distances)
{
	struct catacal_model m;
	struct catacal_lut_source s;
	struct catacal_rng r;
	double worst_pt = 0, worst_d = 0, worst_rel = 0, headings[2] = {0, 2.2};
	int hi, n = 0;

	model_640(&m);
	catacal_lut_source_default(&s, 640, 480);
	catacal_rng_seed(&r, 22);
	for (hi = 0; hi < 2; hi++) {
		const double h = 300, mpp = 4, heading = headings[hi];
		struct catacal_view v = ground_view(h, 2400, mpp, heading);
		struct catacal_lut lut;
		double up[2] = {cos(heading), sin(heading)}, right[2] = {sin(heading), -cos(heading)};
		int k;

		ck_assert_int_eq(catacal_lut_make(&m, &s, &v, &lut), 0);
		ck_assert_int_eq(lut.width, 600);
		for (k = 0; k < 4000; k++) {
			int x[2], y[2], i, ok = 1;
			double fp[2][2], want[2][2], bound[2];

			for (i = 0; i < 2; i++) {
				uint32_t e;
				double px[2], ray[3], t;

				x[i] = (int)catacal_rng_below(&r, 600);
				y[i] = (int)catacal_rng_below(&r, 600);
				e = lut.entries[(size_t)y[i] * 600 + x[i]];
				if (!catacal_lut_decode(&lut, e, px) ||
				    catacal_model_backproject(&m, px[0], px[1], ray) != 0 || ray[2] >= 0) {
					ok = 0;
					break;
				}
				/* where the source pixel's ray meets the floor */
				t = -h / ray[2];
				fp[i][0] = t * ray[0];
				fp[i][1] = t * ray[1];
				/* where the map says it is */
				want[i][0] = ((299.5 - y[i]) * up[0] + (x[i] - 299.5) * right[0]) * mpp;
				want[i][1] = ((299.5 - y[i]) * up[1] + (x[i] - 299.5) * right[1]) * mpp;
			}
			if (!ok)
				continue;
			for (i = 0; i < 2; i++) {
				double d = hypot(fp[i][0] - want[i][0], fp[i][1] - want[i][1]);

				bound[i] = floor_bound(&m, h, hypot(want[i][0], want[i][1]), lut.frac_bits);
				worst_pt = fmax(worst_pt, d / bound[i]);
			}
			{
				double dmap = hypot(x[0] - x[1], y[0] - y[1]) * mpp;
				double dfloor = hypot(fp[0][0] - fp[1][0], fp[0][1] - fp[1][1]);

				worst_d = fmax(worst_d, fabs(dmap - dfloor) / (bound[0] + bound[1]));
				if (dmap > 300)
					worst_rel = fmax(worst_rel, fabs(dmap - dfloor) / dmap);
			}
			n++;
		}
		catacal_lut_free(&lut);
	}
	printf("ground: %d point pairs, worst position error %.3f of its bound, worst distance "
	       "error %.3f of its bound, %.1e relative beyond 300 mm\n",
	       n, worst_pt, worst_d, worst_rel);
	ck_assert_int_gt(n, 3000);
	ck_assert(worst_pt <= 1.0);
	ck_assert(worst_d <= 1.0);
}
END_TEST

/* ---- files --------------------------------------------------------------------------- */

static void same_table(const struct catacal_lut *a, const struct catacal_lut *b)
{
	ck_assert_int_eq(a->width, b->width);
	ck_assert_int_eq(a->height, b->height);
	ck_assert_int_eq(a->frac_bits, b->frac_bits);
	ck_assert(a->source.width == b->source.width && a->source.height == b->source.height &&
	          a->source.rim_radius_px == b->source.rim_radius_px &&
	          a->source.disc_radius_px == b->source.disc_radius_px);
	ck_assert_int_eq(a->view.kind, b->view.kind);
	ck_assert(a->model_hash == b->model_hash);
	ck_assert(memcmp(a->entries, b->entries, (size_t)a->width * a->height * 4) == 0);
	switch (a->view.kind) {
	case CATACAL_VIEW_PANO:
	case CATACAL_VIEW_EQUIRECT: {
		/* field by field: the structs have padding */
		const struct catacal_view_pano *p = &a->view.u.pano, *q = &b->view.u.pano;

		if (a->view.kind == CATACAL_VIEW_EQUIRECT) {
			const struct catacal_view_equirect *pe = &a->view.u.equirect;
			const struct catacal_view_equirect *qe = &b->view.u.equirect;

			ck_assert(pe->width == qe->width && pe->height == qe->height &&
			          pe->azimuth_start == qe->azimuth_start &&
			          pe->azimuth_range == qe->azimuth_range &&
			          pe->elev_min == qe->elev_min && pe->elev_max == qe->elev_max &&
			          pe->flip == qe->flip);
			break;
		}
		ck_assert(p->width == q->width && p->height == q->height &&
		          p->azimuth_start == q->azimuth_start && p->azimuth_range == q->azimuth_range &&
		          p->elev_min == q->elev_min && p->elev_max == q->elev_max &&
		          p->flip == q->flip);
		break;
	}
	case CATACAL_VIEW_PERSPECTIVE: {
		const struct catacal_view_perspective *p = &a->view.u.perspective;
		const struct catacal_view_perspective *q = &b->view.u.perspective;

		ck_assert(p->width == q->width && p->height == q->height && p->yaw == q->yaw &&
		          p->pitch == q->pitch && p->roll == q->roll && p->hfov == q->hfov);
		break;
	}
	case CATACAL_VIEW_GROUND:
		ck_assert(a->view.u.ground.camera_height_mm == b->view.u.ground.camera_height_mm &&
		          a->view.u.ground.extent_mm == b->view.u.ground.extent_mm &&
		          a->view.u.ground.mm_per_px == b->view.u.ground.mm_per_px &&
		          a->view.u.ground.heading == b->view.u.ground.heading);
		break;
	}
}

START_TEST(t_file_round_trip)
{
	struct catacal_model m, other;
	struct catacal_lut_source s;
	struct catacal_view views[4];
	struct catacal_diag diag;
	int i;

	model_640(&m);
	catacal_lut_source_default(&s, 640, 480);
	s.rim_radius_px = 231.5;
	s.disc_radius_px = 33.25;
	views[0] = pano_view();
	views[0].u.pano.flip = 1;
	views[0].u.pano.width = 720;
	views[1].kind = CATACAL_VIEW_EQUIRECT;
	catacal_view_equirect_default(&views[1].u.equirect);
	views[1].u.equirect.width = 500;
	views[1].u.equirect.height = 123;
	views[2] = persp_view(0.4, -0.3, 0.1, 70 * DEG);
	views[3] = ground_view(250, 1500, 7.5, 0.7);
	for (i = 0; i < 4; i++) {
		struct catacal_lut a, b;
		const char *path = tu_tmp("rt.lut");

		ck_assert_int_eq(catacal_lut_make(&m, &s, &views[i], &a), 0);
		ck_assert_int_eq(catacal_lut_write(path, &a, &diag), 0);
		ck_assert_msg(catacal_lut_read(path, &m, &b, &diag) == 0, "%s", diag.msg);
		same_table(&a, &b);
		catacal_lut_free(&b);
		ck_assert_int_eq(catacal_lut_read(path, NULL, &b, &diag), 0);
		catacal_lut_free(&b);
		/* another calibration (psi and Delta do not matter, the intrinsics do) */
		other = m;
		other.psi += 1.0;
		other.dz += 5;
		ck_assert_int_eq(catacal_lut_read(path, &other, &b, &diag), 0);
		catacal_lut_free(&b);
		other = m;
		other.alpha += 0.01;
		ck_assert_int_eq(catacal_lut_read(path, &other, &b, &diag), CATACAL_E_LUT_MISMATCH);
		ck_assert_msg(strstr(diag.msg, "another calibration") != NULL, "%s", diag.msg);
		ck_assert_ptr_null(b.entries);
		catacal_lut_free(&a);
	}
}
END_TEST

/* write a table file's bytes after changing them, and read it back */
static int read_bytes(const uint8_t *data, size_t len, struct catacal_diag *diag)
{
	struct catacal_lut lut;
	const char *path = tu_tmp("bad.lut");
	int rc;

	tu_write_file(path, data, len);
	rc = catacal_lut_read(path, NULL, &lut, diag);
	if (rc == 0)
		catacal_lut_free(&lut);
	else
		ck_assert_ptr_null(lut.entries);
	return rc;
}

static uint32_t crc32_ref(const uint8_t *p, size_t n)
{
	uint32_t c = 0xFFFFFFFFu;
	size_t i;
	int k;

	for (i = 0; i < n; i++) {
		c ^= p[i];
		for (k = 0; k < 8; k++)
			c = c & 1 ? 0xEDB88320u ^ (c >> 1) : c >> 1;
	}
	return ~c;
}

/* fix the CRC after a deliberate change, as a careless or hostile writer would */
static void recrc(uint8_t *d, size_t len)
{
	uint32_t c = crc32_ref(d, len - 4);

	d[len - 4] = (uint8_t)c;
	d[len - 3] = (uint8_t)(c >> 8);
	d[len - 2] = (uint8_t)(c >> 16);
	d[len - 1] = (uint8_t)(c >> 24);
}

START_TEST(t_file_corrupt)
{
	struct catacal_model m;
	struct catacal_lut_source s;
	struct catacal_view v = persp_view(0.2, -0.4, 0, 80 * DEG);
	struct catacal_lut a;
	struct catacal_diag diag;
	struct catacal_rng r;
	char path[4200];
	uint8_t *good, *d;
	size_t len, cut, i;
	int k, rc;

	snprintf(path, sizeof path, "%s", tu_tmp("good.lut"));
	model_640(&m);
	catacal_lut_source_default(&s, 640, 480);
	v.u.perspective.width = 64;
	v.u.perspective.height = 48;
	ck_assert_int_eq(catacal_lut_make(&m, &s, &v, &a), 0);
	ck_assert_int_eq(catacal_lut_write(path, &a, &diag), 0);
	good = (uint8_t *)tu_read_file(path, &len);
	ck_assert_uint_eq(len, 128 + 4 * 64 * 48 + 4);
	ck_assert(memcmp(good, "CATACLUT", 8) == 0);
	/* the stored CRC is zlib's CRC-32 */
	ck_assert_uint_eq(crc32_ref(good, len - 4), (uint32_t)good[len - 4] |
	                                                  (uint32_t)good[len - 3] << 8 |
	                                                  (uint32_t)good[len - 2] << 16 |
	                                                  (uint32_t)good[len - 1] << 24);
	ck_assert_int_eq(read_bytes(good, len, &diag), 0);
	d = malloc(len + 8);

	/* one flipped bit anywhere: rejected (magic and version have their own messages) */
	catacal_rng_seed(&r, 31);
	for (k = 0; k < 300; k++) {
		size_t byte = k < 100 ? (size_t)k : catacal_rng_below(&r, (uint32_t)len);

		memcpy(d, good, len);
		d[byte] ^= (uint8_t)(1u << catacal_rng_below(&r, 8));
		rc = read_bytes(d, len, &diag);
		ck_assert_msg(rc != 0, "bit flip at byte %zu accepted", byte);
		if (byte < 8)
			ck_assert_int_eq(rc, CATACAL_E_CORRUPT);
		else if (byte >= 8 && byte < 12)
			ck_assert_int_eq(rc, CATACAL_E_VERSION);
		else if (byte >= 128)
			ck_assert_msg(rc == CATACAL_E_CORRUPT && strstr(diag.msg, "CRC"), "%zu: %s",
			              byte, diag.msg);
		ck_assert(strstr(diag.msg, "bad.lut") != NULL);
	}
	memcpy(d, good, len);
	d[200] ^= 4;
	ck_assert_int_eq(read_bytes(d, len, &diag), CATACAL_E_CORRUPT);
	ck_assert_msg(strstr(diag.msg, "CRC mismatch") != NULL, "%s", diag.msg);

	/* truncations */
	for (cut = 0; cut < len; cut += cut < 140 ? 1 : 997) {
		rc = read_bytes(good, cut, &diag);
		ck_assert_msg(rc == CATACAL_E_TRUNCATED, "cut at %zu: %d %s", cut, rc, diag.msg);
	}
	ck_assert_int_eq(read_bytes(good, len - 1, &diag), CATACAL_E_TRUNCATED);
	ck_assert_msg(strstr(diag.msg, "truncated") || strstr(diag.msg, "shorter"), "%s", diag.msg);
	/* trailing bytes */
	memcpy(d, good, len);
	memset(d + len, 0, 8);
	ck_assert_int_eq(read_bytes(d, len + 3, &diag), CATACAL_E_CORRUPT);
	ck_assert_msg(strstr(diag.msg, "trailing") != NULL, "%s", diag.msg);

	/* versions: newer, older, zero */
	for (k = 0; k < 3; k++) {
		static const uint32_t ver[3] = {2, 0, 0xFFFFFFFFu};

		memcpy(d, good, len);
		for (i = 0; i < 4; i++)
			d[8 + i] = (uint8_t)(ver[k] >> (8 * i));
		recrc(d, len);
		ck_assert_int_eq(read_bytes(d, len, &diag), CATACAL_E_VERSION);
		ck_assert_msg(strstr(diag.msg, "version") != NULL, "%s", diag.msg);
	}
	/* a valid CRC over bad contents: each is caught by its own check */
	memcpy(d, good, len);
	d[24] = 65; /* width 65: the file is too short for it */
	recrc(d, len);
	ck_assert_int_eq(read_bytes(d, len, &diag), CATACAL_E_TRUNCATED);
	memcpy(d, good, len);
	d[16] = 0x01, d[17] = 0x20; /* source width 8193 */
	recrc(d, len);
	ck_assert_int_eq(read_bytes(d, len, &diag), CATACAL_E_LUT_SIZE);
	memcpy(d, good, len);
	d[32] = 5; /* F 5 for a 640x480 source */
	recrc(d, len);
	ck_assert_int_eq(read_bytes(d, len, &diag), CATACAL_E_LUT);
	memcpy(d, good, len);
	d[36] = 9; /* view kind */
	recrc(d, len);
	ck_assert_int_eq(read_bytes(d, len, &diag), CATACAL_E_LUT_VIEW);
	memcpy(d, good, len);
	memset(d + 64 + 3 * 8, 0, 8); /* hfov 0 */
	recrc(d, len);
	ck_assert_int_eq(read_bytes(d, len, &diag), CATACAL_E_LUT_VIEW);
	memcpy(d, good, len);
	d[64 + 7 * 8 + 7] = 0x3F; /* an unused slot not zero */
	recrc(d, len);
	ck_assert_int_eq(read_bytes(d, len, &diag), CATACAL_E_LUT_VIEW);
	memcpy(d, good, len);
	d[128 + 4 * 100 + 0] = 0xFF; /* an entry past the last column */
	d[128 + 4 * 100 + 1] = 0xFE;
	recrc(d, len);
	ck_assert_int_eq(read_bytes(d, len, &diag), CATACAL_E_LUT_ENTRY);
	ck_assert_msg(strstr(diag.msg, "entry 100") != NULL, "%s", diag.msg);
	memcpy(d, good, len);
	d[12] = 64; /* header size */
	recrc(d, len);
	ck_assert_int_eq(read_bytes(d, len, &diag), CATACAL_E_CORRUPT);

	/* not a table at all, and no file */
	ck_assert_int_eq(read_bytes((const uint8_t *)"P5\n2 2\n255\nabcd", 15, &diag),
	                 CATACAL_E_TRUNCATED);
	memset(d, 'x', len);
	ck_assert_int_eq(read_bytes(d, len, &diag), CATACAL_E_CORRUPT);
	ck_assert_msg(strstr(diag.msg, "magic") != NULL, "%s", diag.msg);
	{
		struct catacal_lut b;

		ck_assert_int_eq(catacal_lut_read(tu_tmp("missing.lut"), NULL, &b, &diag),
		                 CATACAL_E_NOENT);
	}

	/* the writer refuses an invalid table and leaves the old file alone */
	a.entries[5] = 0xFFFF0000u;
	ck_assert_int_eq(catacal_lut_write(path, &a, &diag), CATACAL_E_LUT_ENTRY);
	free(good);
	good = (uint8_t *)tu_read_file(path, &len);
	ck_assert_msg(read_bytes(good, len, &diag) == 0, "%s", diag.msg);
	free(good);
	free(d);
	catacal_lut_free(&a);
}
END_TEST

/* ---- the tools ----------------------------------------------------------------------- */

START_TEST(t_tools)
{
	struct catacal_model m;
	struct catacal_params par;
	struct catacal_image src, out, yuyv;
	struct catacal_lut lut;
	struct catacal_diag diag;
	char *log;
	size_t i, len;
	int rc, x, y;

	model_640(&m);
	render_scene(&m, 640, 480, 1, scene_fn, &src);
	ck_assert_int_eq(catacal_pnm_write(tu_tmp("frame.pgm"), &src, &diag), 0);
	catacal_params_init(&par);
	par.model = m;
	par.width = 640;
	par.height = 480;
	ck_assert_int_eq(catacal_params_write(tu_tmp("cam.params"), &par, &diag), 0);

	rc = tu_run(&log, "%s/bin/catacal-lut '%s' --view pano --height 360 -o '%s'", BUILD_DIR,
	            tu_tmp("cam.params"), tu_tmp("pano.lut"));
	ck_assert_msg(rc == 0, "%s", log);
	free(log);
	ck_assert_int_eq(catacal_lut_read(tu_tmp("pano.lut"), &m, &lut, &diag), 0);
	ck_assert(lut.width == 1440 && lut.height == 360);
	rc = tu_run(&log, "%s/bin/catacal-unwarp '%s' '%s' -o '%s'", BUILD_DIR, tu_tmp("pano.lut"),
	            tu_tmp("frame.pgm"), tu_tmp("pano.pgm"));
	ck_assert_msg(rc == 0, "%s", log);
	free(log);
	/* the tool's output is the library's remap */
	ck_assert_int_eq(catacal_pnm_read(tu_tmp("pano.pgm"), CATACAL_PNM_ANY, &out, &diag), 0);
	{
		struct catacal_image ref;

		ck_assert_int_eq(catacal_image_alloc(&ref, CATACAL_PIXFMT_GREY8, 1440, 360), 0);
		ck_assert_int_eq(catacal_remap(&lut, &src, &ref, NULL), 0);
		ck_assert(memcmp(ref.data, out.data, 1440 * 360) == 0);
		catacal_image_free(&ref);
	}
	catacal_image_free(&out);

	/* a directory of frames */
	rc = tu_run(&log, "mkdir -p '%s' && cp '%s' '%s/a.pgm' && cp '%s' '%s/b.pgm' && "
	            "%s/bin/catacal-unwarp --nearest '%s' '%s' -o '%s'",
	            tu_tmp("in"), tu_tmp("frame.pgm"), tu_tmp("in"), tu_tmp("frame.pgm"),
	            tu_tmp("in"), BUILD_DIR, tu_tmp("pano.lut"), tu_tmp("in"), tu_tmp("outdir"));
	ck_assert_msg(rc == 0, "%s", log);
	free(log);
	ck_assert_int_eq(catacal_pnm_read(tu_tmp("outdir/b.pgm"), CATACAL_PNM_ANY, &out, &diag), 0);
	ck_assert(out.width == 1440 && out.height == 360);
	catacal_image_free(&out);

	/* a raw YUYV stream of 3 frames (Y = the scene, chroma varying) -> raw gray */
	ck_assert_int_eq(catacal_image_alloc(&yuyv, CATACAL_PIXFMT_YUYV, 640, 480), 0);
	for (y = 0; y < 480; y++)
		for (x = 0; x < 640; x++) {
			yuyv.data[y * yuyv.stride + 2 * x] = src.data[y * src.stride + x];
			yuyv.data[y * yuyv.stride + 2 * x + 1] = (uint8_t)(x + y);
		}
	{
		FILE *f = fopen(tu_tmp("stream.yuyv"), "wb");

		ck_assert_ptr_nonnull(f);
		for (i = 0; i < 3; i++)
			ck_assert_uint_eq(fwrite(yuyv.data, 1, 640 * 480 * 2, f), 640 * 480 * 2);
		fclose(f);
	}
	rc = tu_run(&log, "%s/bin/catacal-unwarp --yuyv '%s' '%s' -o '%s'", BUILD_DIR,
	            tu_tmp("pano.lut"), tu_tmp("stream.yuyv"), tu_tmp("stream.grey"));
	ck_assert_msg(rc == 0, "%s", log);
	free(log);
	{
		char *raw = tu_read_file(tu_tmp("stream.grey"), &len);
		struct catacal_image ref;

		ck_assert_uint_eq(len, 3 * 1440 * 360);
		ck_assert_int_eq(catacal_image_alloc(&ref, CATACAL_PIXFMT_GREY8, 1440, 360), 0);
		ck_assert_int_eq(catacal_remap(&lut, &src, &ref, NULL), 0);
		for (i = 0; i < 3; i++) /* Y is the gray frame: same bytes as the GREY8 remap */
			ck_assert(memcmp(raw + i * 1440 * 360, ref.data, 1440 * 360) == 0);
		catacal_image_free(&ref);
		free(raw);
	}
	/* the same stream to RGB24 over 3 threads (the remap pool): the library's remap */
	rc = tu_run(&log, "%s/bin/catacal-unwarp --yuyv --rgb -j 3 '%s' '%s' -o '%s'", BUILD_DIR,
	            tu_tmp("pano.lut"), tu_tmp("stream.yuyv"), tu_tmp("stream.rgb"));
	ck_assert_msg(rc == 0, "%s", log);
	ck_assert_msg(strstr(log, "3 threads") != NULL, "%s", log);
	free(log);
	{
		char *raw = tu_read_file(tu_tmp("stream.rgb"), &len);
		struct catacal_image ref;

		ck_assert_uint_eq(len, 3 * 1440 * 360 * 3);
		ck_assert_int_eq(catacal_image_alloc(&ref, CATACAL_PIXFMT_RGB24, 1440, 360), 0);
		ck_assert_int_eq(catacal_remap(&lut, &yuyv, &ref, NULL), 0);
		for (i = 0; i < 3; i++)
			ck_assert(memcmp(raw + i * 1440 * 360 * 3, ref.data, 1440 * 360 * 3) == 0);
		catacal_image_free(&ref);
		free(raw);
	}
	/* a stream whose length is not a whole number of frames is refused */
	{
		FILE *f = fopen(tu_tmp("stream.yuyv"), "ab");

		ck_assert_ptr_nonnull(f);
		fputc(0, f);
		fclose(f);
	}
	rc = tu_run(&log, "%s/bin/catacal-unwarp --yuyv '%s' '%s' -o '%s'", BUILD_DIR,
	            tu_tmp("pano.lut"), tu_tmp("stream.yuyv"), tu_tmp("stream2.grey"));
	ck_assert_int_ne(rc, 0);
	ck_assert_msg(strstr(log, "not a whole number of") != NULL, "%s", log);
	free(log);

	/* a frame of the wrong size, a table from another calibration */
	rc = tu_run(&log, "%s/bin/catacal-lut '%s' --view perspective --fov 70 --pitch -20 "
	            "--source 320x240 -o '%s' && %s/bin/catacal-unwarp '%s' '%s' -o '%s'",
	            BUILD_DIR, tu_tmp("cam.params"), tu_tmp("small.lut"), BUILD_DIR,
	            tu_tmp("small.lut"), tu_tmp("frame.pgm"), tu_tmp("x.pgm"));
	ck_assert_int_ne(rc, 0);
	ck_assert_msg(strstr(log, "640x480") && strstr(log, "320x240"), "%s", log);
	free(log);
	par.model.alpha += 1;
	ck_assert_int_eq(catacal_params_write(tu_tmp("other.params"), &par, &diag), 0);
	rc = tu_run(&log, "%s/bin/catacal-unwarp --params '%s' '%s' '%s' -o '%s'", BUILD_DIR,
	            tu_tmp("other.params"), tu_tmp("pano.lut"), tu_tmp("frame.pgm"),
	            tu_tmp("y.pgm"));
	ck_assert_int_ne(rc, 0);
	ck_assert_msg(strstr(log, "another calibration") != NULL, "%s", log);
	free(log);
	/* bad view options */
	rc = tu_run(&log, "%s/bin/catacal-lut '%s' --view perspective --fov 200 -o '%s'",
	            BUILD_DIR, tu_tmp("cam.params"), tu_tmp("z.lut"));
	ck_assert_int_ne(rc, 0);
	free(log);
	rc = tu_run(&log, "%s/bin/catacal-lut '%s' --view fisheye -o '%s'", BUILD_DIR,
	            tu_tmp("cam.params"), tu_tmp("z.lut"));
	ck_assert_int_ne(rc, 0);
	ck_assert_msg(strstr(log, "fisheye") != NULL, "%s", log);
	free(log);
	catacal_lut_free(&lut);
	catacal_image_free(&yuyv);
	catacal_image_free(&src);
}
END_TEST

/*
 * The perspective and ground builders' SIMD rows (AVX2, AVX-512) against their scalar
 * loop: tests/cross/lut_dump.c compiled with the core sources twice, the second time with
 * -DCATACAL_NO_SIMD; the 120 tables must be the same bits.
 */
START_TEST(t_builds_same_bits)
{
	char *out;
	int rc;

	rc = tu_run(&out,
	            "cd '%s' && mkdir -p '%s/lutdump' && for v in simd scalar; do "
	            "d=; [ $v = scalar ] && d=-DCATACAL_NO_SIMD; "
	            "cc -std=c99 -O2 -fno-math-errno $d -Iinclude tests/cross/lut_dump.c "
	            "src/core/lut.c src/core/model.c src/core/remap.c src/core/remap_x86.c "
	            "src/core/remap_neon.c src/core/image.c src/core/error.c -lm "
	            "-o '%s/lutdump/lut_dump-'$v && '%s/lutdump/lut_dump-'$v "
	            "'%s/lutdump/'$v.bin || exit 1; done && "
	            "cmp '%s/lutdump/simd.bin' '%s/lutdump/scalar.bin' && echo same",
	            TOP, BUILD_DIR, BUILD_DIR, BUILD_DIR, BUILD_DIR, BUILD_DIR, BUILD_DIR);
	ck_assert_msg(rc == 0 && strstr(out, "same"), "the SIMD rows differ (%d):\n%s", rc, out);
	printf("builds, SIMD rows against the scalar loop: %s", out);
	free(out);
}
END_TEST

Suite *catacal_suite_lut(void);

Suite *catacal_suite_lut(void)
{
	Suite *s = suite_create("lut");
	TCase *tc = tu_tcase("views", 120);

	tcase_add_test(tc, t_defaults_and_checks);
	tcase_add_test(tc, t_build_refuses);
	tcase_add_test(tc, t_entries_exact);
	tcase_add_test(tc, t_builds_same_bits);
	suite_add_tcase(s, tc);
	tc = tu_tcase("geometry", 120);
	tcase_add_test(tc, t_views_read_like_the_world);
	tcase_add_test(tc, t_pano_vertical_lines);
	tcase_add_test(tc, t_perspective_pinhole);
	tcase_add_test(tc, t_ground_distances);
	suite_add_tcase(s, tc);
	tc = tu_tcase("files", 60);
	tcase_add_test(tc, t_file_round_trip);
	tcase_add_test(tc, t_file_corrupt);
	tcase_add_test(tc, t_tools);
	suite_add_tcase(s, tc);
	return s;
}
