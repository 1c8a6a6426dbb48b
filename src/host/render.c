/*
 * The synthetic camera: what a hyperbolic catadioptric camera sees of the cylindrical
 * pattern (include/catacal/render.h states the scene and the imaging chain).
 *
 * Antialiasing. Each of the S x S samples of a pixel is not a point sample of a hard-edged
 * scene but the exact one-dimensional box-filtered value across the nearest edge: the
 * sample's footprint (1/S px) is mapped to the pattern's coordinates (Z_w and arc length
 * along the cylinder) through the local derivatives of the mapping, measured once per
 * pixel, and the coverage of each line, of the band and of the image-space regions (rim,
 * disc, occluders) is the overlap of that footprint with the feature. Samples therefore
 * vary continuously across edges, and the S x S average converges like a midpoint rule
 * (S = 8 and S = 16 agree to a small fraction of a gray level) instead of like a coverage
 * count (errors of contrast / S at every edge).
 */
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "catacal/render.h"
#include "catacal/rng.h"
#include "host.h"

#ifndef M_PI
#define M_PI 3.14159265358979323846
#endif

/* Clutter: value noise on a grid of 24 azimuth cells and 6 mm in Z, +-80 gray levels. */
#define CLUTTER_AZ_CELLS 24
#define CLUTTER_Z_MM 6.0
#define CLUTTER_AMPLITUDE 80.0

void catacal_render_options_default(struct catacal_render_options *o)
{
	memset(o, 0, sizeof *o);
	o->width = 640;
	o->height = 480;
	o->supersample = 4;
	o->rim_radius_px = 0.0;
	o->disc_radius_px = 0.0;
	o->paper = 225.0;
	o->ink = 30.0;
	o->mount = 12.0;
	o->disc = 8.0;
	o->background = 120.0;
	o->clutter = 0;
	o->gain = 1.0;
	o->offset = 0.0;
	o->vignetting = 0.0;
	o->blur_sigma_px = 0.0;
	o->noise_sigma = 0.0;
	o->salt_pepper = 0.0;
	o->occluders = 0;
	o->occluder_level = 20.0;
	o->seed = 1;
}

static int bad(struct catacal_diag *diag, const char *what, double v, const char *range)
{
	return catacal_diag_set(diag, CATACAL_E_RENDER, "render: %s = %g: must be %s", what, v,
	                        range);
}

static int in_range(double v, double lo, double hi)
{
	return isfinite(v) && v >= lo && v <= hi;
}

int catacal_render_options_check(const struct catacal_render_options *o,
                                 struct catacal_diag *diag)
{
	static const struct {
		const char *name;
		size_t off;
	} levels[] = {
		{"paper", offsetof(struct catacal_render_options, paper)},
		{"ink", offsetof(struct catacal_render_options, ink)},
		{"mount", offsetof(struct catacal_render_options, mount)},
		{"disc", offsetof(struct catacal_render_options, disc)},
		{"background", offsetof(struct catacal_render_options, background)},
		{"occluder_level", offsetof(struct catacal_render_options, occluder_level)},
	};
	size_t i;
	int k;

	catacal_diag_clear(diag);
	if (!o)
		return catacal_diag_set(diag, CATACAL_E_INVAL, "render: no options");
	if (o->width < 1 || o->width > CATACAL_IMAGE_MAX_DIM)
		return bad(diag, "width", o->width, "1 .. 16384");
	if (o->height < 1 || o->height > CATACAL_IMAGE_MAX_DIM)
		return bad(diag, "height", o->height, "1 .. 16384");
	if (o->supersample < 1 || o->supersample > 16)
		return bad(diag, "supersample", o->supersample, "1 .. 16");
	if (!isfinite(o->rim_radius_px))
		return bad(diag, "rim_radius_px", o->rim_radius_px, "finite (<= 0: default)");
	if (!isfinite(o->disc_radius_px))
		return bad(diag, "disc_radius_px", o->disc_radius_px, "finite (<= 0: default)");
	for (i = 0; i < sizeof levels / sizeof levels[0]; i++) {
		double v = *(const double *)(const void *)((const char *)o + levels[i].off);

		if (!in_range(v, 0.0, 255.0))
			return bad(diag, levels[i].name, v, "a gray level 0 .. 255");
	}
	if (o->clutter != 0 && o->clutter != 1)
		return bad(diag, "clutter", o->clutter, "0 or 1");
	if (!in_range(o->gain, 0.0, 100.0))
		return bad(diag, "gain", o->gain, "0 .. 100");
	if (!in_range(o->offset, -255.0, 255.0))
		return bad(diag, "offset", o->offset, "-255 .. 255");
	if (!in_range(o->gradient[0], -1.0, 1.0) || !in_range(o->gradient[1], -1.0, 1.0))
		return bad(diag, "gradient", isfinite(o->gradient[0]) ? o->gradient[1] : o->gradient[0],
		           "-1 .. 1 per rim radius");
	if (!in_range(o->vignetting, 0.0, 1.0))
		return bad(diag, "vignetting", o->vignetting, "0 .. 1");
	if (!in_range(o->blur_sigma_px, 0.0, 10.0))
		return bad(diag, "blur_sigma_px", o->blur_sigma_px, "0 .. 10");
	if (!in_range(o->noise_sigma, 0.0, 100.0))
		return bad(diag, "noise_sigma", o->noise_sigma, "0 .. 100");
	if (!in_range(o->salt_pepper, 0.0, 0.5))
		return bad(diag, "salt_pepper", o->salt_pepper, "0 .. 0.5");
	if (o->occluders < 0 || o->occluders > CATACAL_RENDER_MAX_OCCLUDERS)
		return bad(diag, "occluders", o->occluders, "0 .. 4");
	for (k = 0; k < o->occluders; k++) {
		if (!isfinite(o->occluder_azimuth[k]))
			return bad(diag, "occluder_azimuth", o->occluder_azimuth[k], "finite");
		if (!(o->occluder_width[k] > 0.0) || !(o->occluder_width[k] <= M_PI / 2))
			return bad(diag, "occluder_width", o->occluder_width[k], "in (0, pi/2]");
	}
	return CATACAL_OK;
}

/* ---- the scene ------------------------------------------------------------------------ */

struct scene {
	const struct catacal_model *m;
	const struct catacal_pattern *p;
	const struct catacal_render_options *o;
	double cpsi, spsi;    /* Rz(psi) */
	double radius;        /* cylinder radius, mm */
	struct catacal_wall wall; /* the glass wall the print is seen through (catacal_pattern_wall) */
	double band_top;      /* Z_w of the printed band's edges */
	double band_bottom;
	double half_width;    /* half line width, mm */
	double az_step;       /* 2 pi / N_v */
	double rim, disc;     /* image radii, px */
	double sk2, a2, k1a;  /* k (k - 2), alpha^2, (k - 1) alpha: the back-projection */
	double lim2;          /* squared asymptote radius */
	double occ_az[CATACAL_RENDER_MAX_OCCLUDERS], occ_half[CATACAL_RENDER_MAX_OCCLUDERS];
	/* per occluder: unit vectors of its centre and its two edges, edge footprints */
	double occ_dir[CATACAL_RENDER_MAX_OCCLUDERS][2];
	double occ_e0[CATACAL_RENDER_MAX_OCCLUDERS][2], occ_e1[CATACAL_RENDER_MAX_OCCLUDERS][2];
	uint64_t clutter_seed;
};

static int scene_init(struct scene *sc, const struct catacal_model *m,
                      const struct catacal_pattern *p, const struct catacal_render_options *o,
                      struct catacal_diag *diag)
{
	int rc, k;

	catacal_diag_clear(diag);
	rc = catacal_model_check(m);
	if (rc)
		return catacal_diag_set(diag, rc, "render: model: %s", catacal_strerror(rc));
	rc = catacal_pattern_check(p);
	if (rc)
		return catacal_diag_set(diag, rc, "render: pattern: %s", catacal_strerror(rc));
	rc = catacal_render_options_check(o, diag);
	if (rc)
		return rc;
	sc->m = m;
	sc->p = p;
	sc->o = o;
	sc->cpsi = cos(m->psi);
	sc->spsi = sin(m->psi);
	sc->radius = catacal_pattern_radius(p);
	catacal_pattern_wall(p, &sc->wall);
	sc->band_top = p->top_z_mm + p->margin_mm;
	sc->band_bottom = catacal_pattern_circle_z(p, p->horizontal_lines - 1) - p->margin_mm;
	sc->half_width = 0.5 * p->line_width_mm;
	sc->az_step = 2.0 * M_PI / p->vertical_lines;
	sc->sk2 = m->k * (m->k - 2.0);
	sc->a2 = m->alpha * m->alpha;
	sc->k1a = (m->k - 1.0) * m->alpha;
	sc->lim2 = sc->a2 * 2.0 / (m->k - 2.0);
	sc->rim = o->rim_radius_px > 0 ? o->rim_radius_px : 0.98 * catacal_model_asymptote_radius(m);
	sc->disc = o->disc_radius_px > 0 ? o->disc_radius_px : 0.104 * m->alpha;
	if (sc->disc >= sc->rim)
		return catacal_diag_set(diag, CATACAL_E_RENDER,
		                        "render: disc radius %.2f px is not inside the rim radius "
		                        "%.2f px",
		                        sc->disc, sc->rim);
	for (k = 0; k < o->occluders; k++) {
		double a = o->occluder_azimuth[k], h = 0.5 * o->occluder_width[k];

		sc->occ_az[k] = a;
		sc->occ_half[k] = h;
		sc->occ_dir[k][0] = cos(a);
		sc->occ_dir[k][1] = sin(a);
		sc->occ_e0[k][0] = cos(a - h);
		sc->occ_e0[k][1] = sin(a - h);
		sc->occ_e1[k][0] = cos(a + h);
		sc->occ_e1[k][1] = sin(a + h);
	}
	sc->clutter_seed = o->seed ^ 0xc1a77e5ull;
	return CATACAL_OK;
}

/* Length of [a - w/2, a + w/2] inside [lo, hi], divided by w (w > 0), or 0/1 for w = 0. */
static double overlap(double a, double w, double lo, double hi)
{
	double l, h;

	if (!(w > 1e-12))
		return a >= lo && a <= hi ? 1.0 : 0.0;
	l = a - 0.5 * w > lo ? a - 0.5 * w : lo;
	h = a + 0.5 * w < hi ? a + 0.5 * w : hi;
	return h > l ? (h - l) / w : 0.0;
}

/* Wrap an angle to (-pi, pi]. */
static double wrap(double a)
{
	a = fmod(a, 2.0 * M_PI);
	if (a > M_PI)
		a -= 2.0 * M_PI;
	else if (a <= -M_PI)
		a += 2.0 * M_PI;
	return a;
}

/*
 * Where the ray through pixel (u, v) meets the cylinder: Z_w and the azimuth in R_w.
 * Returns 0, or -1 if the pixel has no ray or the ray does not leave through the side.
 */
static int hit(const struct scene *sc, double u, double v, double *z, double *az)
{
	double rc[3], d[3], a, b, c, disc, t, r2;

	/* catacal_model_backproject() with the scene's constants (unnormalised ray) */
	rc[0] = u - sc->m->u0;
	rc[1] = (v - sc->m->v0) / sc->m->aspect;
	r2 = rc[0] * rc[0] + rc[1] * rc[1];
	if (!(r2 < sc->lim2))
		return -1;
	rc[2] = (sc->sk2 * r2 - sc->a2) / (sqrt(sc->sk2 * (sc->a2 + r2)) + sc->k1a);
	d[0] = sc->cpsi * rc[0] - sc->spsi * rc[1];
	d[1] = sc->spsi * rc[0] + sc->cpsi * rc[1];
	d[2] = rc[2];
	if (sc->m->tilt_x != 0.0 || sc->m->tilt_y != 0.0)
		catacal_model_dir_to_world(sc->m, rc, d); /* a tilted pattern */
	if (sc->wall.thickness_mm > 0.0) {
		/* through the glass wall: refracted at its inner face, onto the print */
		const double f[3] = {sc->m->dx, sc->m->dy, sc->m->dz};
		double pt[3];

		if (catacal_wall_trace(&sc->wall, f, d, pt) != CATACAL_OK)
			return -1;
		*z = pt[2];
		*az = atan2(pt[1], pt[0]);
		return 0;
	}
	/* |(dx, dy) + t (d0, d1)| = R, t > 0; F is inside the cylinder (checked by callers) */
	a = d[0] * d[0] + d[1] * d[1];
	if (a < 1e-18)
		return -1;
	b = 2.0 * (sc->m->dx * d[0] + sc->m->dy * d[1]);
	c = sc->m->dx * sc->m->dx + sc->m->dy * sc->m->dy - sc->radius * sc->radius;
	disc = b * b - 4.0 * a * c;
	if (disc < 0.0)
		return -1;
	t = (-b + sqrt(disc)) / (2.0 * a);
	if (!(t > 0.0))
		return -1;
	*z = sc->m->dz + t * d[2];
	*az = atan2(sc->m->dy + t * d[1], sc->m->dx + t * d[0]);
	return 0;
}

static uint64_t mix64(uint64_t z)
{
	z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
	z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
	return z ^ (z >> 31);
}

/* A gray level in background +- amplitude for clutter grid node (i, j). */
static double clutter_node(const struct scene *sc, long i, long j)
{
	uint64_t h = mix64(sc->clutter_seed ^ mix64((uint64_t)i * 0x9e3779b97f4a7c15ull ^
	                                            (uint64_t)j * 0xd1b54a32d192ed03ull));
	double x = (double)(h >> 11) * (1.0 / 9007199254740992.0);
	double g = sc->o->background + CLUTTER_AMPLITUDE * (2.0 * x - 1.0);

	return g < 0 ? 0 : g > 255 ? 255 : g;
}

/* Seen above or below the band: a uniform gray, or smooth clutter fixed in the world. */
static double background(const struct scene *sc, double z, double az)
{
	double fu, fz;
	long i0, j0, i1;

	if (!sc->o->clutter)
		return sc->o->background;
	fu = (az + M_PI) / (2.0 * M_PI) * CLUTTER_AZ_CELLS;
	fz = z / CLUTTER_Z_MM;
	i0 = (long)floor(fu);
	j0 = (long)floor(fz);
	fu -= (double)i0;
	fz -= (double)j0;
	i1 = (i0 + 1) % CLUTTER_AZ_CELLS;
	i0 %= CLUTTER_AZ_CELLS;
	return (1 - fu) * (1 - fz) * clutter_node(sc, i0, j0) + fu * (1 - fz) * clutter_node(sc, i1, j0) +
	       (1 - fu) * fz * clutter_node(sc, i0, j0 + 1) + fu * fz * clutter_node(sc, i1, j0 + 1);
}

/*
 * Footprint of a sample in the pattern's coordinates: how far Z_w and the arc length move
 * over one pixel along the image axis where they move most, max(|d/du|, |d/dv|), measured
 * at the pixel centre. With that width the box-filtered value, sampled at the spacing 1/S
 * along that axis, sums to the exact area coverage of a straight edge (one sample sits on
 * the ramp, and the ramp's width is the spacing). 0 where it cannot be measured: the
 * sample then uses hard edges.
 */
struct footprint {
	double z_mm;   /* per pixel */
	double arc_mm; /* per pixel */
};

static void pixel_footprint(const struct scene *sc, double u, double v, struct footprint *fp)
{
	double z0, a0, zu, au, zv, av;
	const double h = 0.25;

	fp->z_mm = fp->arc_mm = 0.0;
	if (hit(sc, u, v, &z0, &a0) || hit(sc, u + h, v, &zu, &au) || hit(sc, u, v + h, &zv, &av))
		return;
	fp->z_mm = fmax(fabs(zu - z0), fabs(zv - z0)) / h;
	fp->arc_mm = sc->radius * fmax(fabs(wrap(au - a0)), fabs(wrap(av - a0))) / h;
}

/* The value of one sample at (u, v), footprint fw px. */
static double sample(const struct scene *sc, double u, double v, double fw,
                     const struct footprint *fp)
{
	const struct catacal_render_options *o = sc->o;
	double du = u - sc->m->u0, dv = (v - sc->m->v0) / sc->m->aspect;
	double r = sqrt(du * du + dv * dv);
	double c_mount, c_disc, c_occ = 0.0, scene_val = 0.0, z, az, fr;
	int k;

	/* the radius grows along (du, dv) / r: its footprint is fw max(|cos|, |sin|) */
	fr = r > 0 ? fw * fmax(fabs(du), fabs(dv)) / r : fw;
	c_mount = overlap(r, fr, sc->rim, INFINITY);
	c_disc = overlap(r, fr, -INFINITY, sc->disc);
	for (k = 0; k < o->occluders && r > 0; k++) {
		/*
		 * Signed distance (px) from the wedge, negative inside: the larger of the
		 * distances beyond its two edges (each the cross product with the edge's unit
		 * vector); points behind the centre are far outside. The footprint is that of the
		 * edge that decides, fw max(|cos|, |sin|) of its normal.
		 */
		const double *e0 = sc->occ_e0[k], *e1 = sc->occ_e1[k];
		double d0 = e0[1] * du - e0[0] * dv, d1 = e1[0] * dv - e1[1] * du, dist, fo, c;

		if (sc->occ_dir[k][0] * du + sc->occ_dir[k][1] * dv <= 0.0)
			continue;
		if (d0 > d1) {
			dist = d0;
			fo = fw * fmax(fabs(e0[0]), fabs(e0[1]));
		} else {
			dist = d1;
			fo = fw * fmax(fabs(e1[0]), fabs(e1[1]));
		}
		c = overlap(dist, fo, -INFINITY, 0.0);
		c_occ = c_occ + c - c_occ * c;
	}
	if (c_mount < 1.0 && c_disc < 1.0 && c_occ < 1.0) {
		if (hit(sc, u, v, &z, &az)) {
			scene_val = o->mount; /* beyond the asymptote: nothing but the mount */
		} else {
			double fz = fw * fp->z_mm, fa = fw * fp->arc_mm;
			double c_band = overlap(z, fz, sc->band_bottom, sc->band_top);
			double bg = c_band < 1.0 ? background(sc, z, az) : 0.0;
			double paper = 0.0;

			if (c_band > 0.0) {
				const struct catacal_pattern *p = sc->p;
				double fi = floor((p->top_z_mm - z) / p->spacing_mm + 0.5);
				double zi, c_h = 0.0, c_v, ink;

				if (fi < 0)
					fi = 0;
				if (fi > p->horizontal_lines - 1)
					fi = p->horizontal_lines - 1;
				zi = p->top_z_mm - fi * p->spacing_mm;
				c_h = overlap(z - zi, fz, -sc->half_width, sc->half_width);
				c_v = overlap(sc->radius *
				                      (az - sc->az_step * floor(az / sc->az_step + 0.5)),
				              fa, -sc->half_width, sc->half_width);
				ink = c_h + c_v - c_h * c_v;
				paper = o->paper + (o->ink - o->paper) * ink;
			}
			scene_val = c_band * paper + (1.0 - c_band) * bg;
		}
	}
	/* layers, front to back: mount beyond the rim, the camera's disc, occluders, scene */
	scene_val = c_occ * o->occluder_level + (1.0 - c_occ) * scene_val;
	scene_val = c_disc * o->disc + (1.0 - c_disc) * scene_val;
	return c_mount * o->mount + (1.0 - c_mount) * scene_val;
}

/* Separable Gaussian blur with clamped borders, in place. */
static int blur(float *img, int w, int h, double sigma)
{
	int rad = (int)ceil(4.0 * sigma), x, y, k, n = w > h ? w : h;
	double *ker, sum = 0.0;
	float *line;

	if (sigma <= 0.0)
		return 0;
	ker = malloc(sizeof *ker * (size_t)(2 * rad + 1));
	line = malloc(sizeof *line * (size_t)n);
	if (!ker || !line) {
		free(ker);
		free(line);
		return -1;
	}
	for (k = -rad; k <= rad; k++)
		sum += ker[k + rad] = exp(-0.5 * k * k / (sigma * sigma));
	for (k = 0; k <= 2 * rad; k++)
		ker[k] /= sum;
	for (y = 0; y < h; y++) {
		float *row = img + (size_t)y * (size_t)w;

		for (x = 0; x < w; x++) {
			double s = 0.0;

			for (k = -rad; k <= rad; k++) {
				int xx = x + k < 0 ? 0 : x + k >= w ? w - 1 : x + k;

				s += ker[k + rad] * row[xx];
			}
			line[x] = (float)s;
		}
		memcpy(row, line, sizeof *line * (size_t)w);
	}
	for (x = 0; x < w; x++) {
		for (y = 0; y < h; y++) {
			double s = 0.0;

			for (k = -rad; k <= rad; k++) {
				int yy = y + k < 0 ? 0 : y + k >= h ? h - 1 : y + k;

				s += ker[k + rad] * img[(size_t)yy * (size_t)w + (size_t)x];
			}
			line[y] = (float)s;
		}
		for (y = 0; y < h; y++)
			img[(size_t)y * (size_t)w + (size_t)x] = line[y];
	}
	free(ker);
	free(line);
	return 0;
}

/* How many intersections a detector could see (the truth's visibility rule). */
static int count_visible(const struct catacal_model *m, const struct catacal_pattern *p,
                         const struct catacal_render_options *o, const struct scene *sc,
                         struct catacal_truth_point *pts);

static int render_float(const struct scene *sc, float *out, struct catacal_diag *diag)
{
	const struct catacal_render_options *o = sc->o;
	const int s = o->supersample;
	const double fw = 1.0 / s;
	int x, y, i, j;

	for (y = 0; y < o->height; y++)
		for (x = 0; x < o->width; x++) {
			struct footprint fp;
			double acc = 0.0, val, du, dv, r, illum;

			pixel_footprint(sc, x, y, &fp);
			for (j = 0; j < s; j++)
				for (i = 0; i < s; i++)
					acc += sample(sc, x + (i + 0.5) * fw - 0.5, y + (j + 0.5) * fw - 0.5, fw,
					              &fp);
			val = acc / (s * s);
			du = x - sc->m->u0;
			dv = (y - sc->m->v0) / sc->m->aspect;
			r = sqrt(du * du + dv * dv) / sc->rim;
			illum = o->gain * (1.0 + (o->gradient[0] * du + o->gradient[1] * dv) / sc->rim) *
			        (1.0 - o->vignetting * r * r);
			out[(size_t)y * (size_t)o->width + (size_t)x] = (float)(val * illum + o->offset);
		}
	if (blur(out, o->width, o->height, o->blur_sigma_px))
		return catacal_diag_set(diag, CATACAL_E_NOMEM, "render: out of memory");
	return CATACAL_OK;
}

static int scene_visible(const struct catacal_model *m, const struct catacal_pattern *p,
                         const struct catacal_render_options *o, const struct scene *sc,
                         struct catacal_diag *diag)
{
	struct catacal_truth_point *pts;
	int n;

	if (m->dx * m->dx + m->dy * m->dy >=
	    (sc->radius - sc->wall.thickness_mm) * (sc->radius - sc->wall.thickness_mm))
		return catacal_diag_set(diag, CATACAL_E_RENDER_SCENE,
		                        "render: the mirror focus (dx, dy) = (%.2f, %.2f) mm is not "
		                        "inside the %.2f mm pattern cylinder",
		                        m->dx, m->dy, p->diameter_mm);
	pts = calloc((size_t)catacal_pattern_points(p), sizeof *pts);
	if (!pts)
		return catacal_diag_set(diag, CATACAL_E_NOMEM, "render: out of memory");
	n = count_visible(m, p, o, sc, pts);
	free(pts);
	if (n == 0)
		return catacal_diag_set(diag, CATACAL_E_RENDER_SCENE,
		                        "render: no intersection of the pattern is visible in the "
		                        "%dx%d image between the disc (%.1f px) and the rim (%.1f px) "
		                        "radii: check dz, alpha and the centre",
		                        o->width, o->height, sc->disc, sc->rim);
	return CATACAL_OK;
}

/* A scene ready to render: valid inputs, and something of the pattern visible. */
static int scene_open(struct scene *sc, const struct catacal_model *m,
                      const struct catacal_pattern *p, const struct catacal_render_options *o,
                      struct catacal_diag *diag)
{
	int rc = scene_init(sc, m, p, o, diag);

	return rc ? rc : scene_visible(m, p, o, sc, diag);
}

int catacal_render_float(const struct catacal_model *m, const struct catacal_pattern *p,
                         const struct catacal_render_options *o, float *out,
                         struct catacal_diag *diag)
{
	struct scene sc;
	int rc;

	if (!out)
		return catacal_diag_set(diag, CATACAL_E_INVAL, "render: no output buffer");
	rc = scene_open(&sc, m, p, o, diag);
	if (rc)
		return rc;
	return render_float(&sc, out, diag);
}

int catacal_render(const struct catacal_model *m, const struct catacal_pattern *p,
                   const struct catacal_render_options *o, struct catacal_image *img,
                   struct catacal_diag *diag)
{
	struct catacal_rng rng;
	struct scene sc;
	float *f;
	size_t n, i;
	int rc;

	if (!img)
		return catacal_diag_set(diag, CATACAL_E_INVAL, "render: no output image");
	memset(img, 0, sizeof *img);
	rc = scene_open(&sc, m, p, o, diag);
	if (rc)
		return rc;
	n = (size_t)o->width * (size_t)o->height;
	f = malloc(n * sizeof *f);
	if (!f)
		return catacal_diag_set(diag, CATACAL_E_NOMEM, "render: out of memory");
	rc = render_float(&sc, f, diag);
	if (rc == CATACAL_OK && (rc = catacal_image_alloc(img, CATACAL_PIXFMT_GREY8, o->width,
	                                                  o->height)))
		catacal_diag_set(diag, rc, "render: cannot allocate %dx%d", o->width, o->height);
	if (rc) {
		free(f);
		return rc;
	}
	catacal_rng_seed(&rng, o->seed);
	for (i = 0; i < n; i++) {
		double val = f[i];

		if (o->noise_sigma > 0.0)
			val += o->noise_sigma * catacal_rng_normal(&rng);
		if (o->salt_pepper > 0.0 && catacal_rng_uniform(&rng) < o->salt_pepper)
			val = catacal_rng_uniform(&rng) < 0.5 ? 0.0 : 255.0;
		val = floor(val + 0.5);
		img->data[i] = (uint8_t)(val < 0 ? 0 : val > 255 ? 255 : val);
	}
	free(f);
	return CATACAL_OK;
}

/* ---- ground truth --------------------------------------------------------------------- */

static int count_visible(const struct catacal_model *m, const struct catacal_pattern *p,
                         const struct catacal_render_options *o, const struct scene *sc,
                         struct catacal_truth_point *pts)
{
	const double margin = 2.0;
	int i, j, k, nvis = 0;

	for (j = 0; j < p->vertical_lines; j++)
		for (i = 0; i < p->horizontal_lines; i++) {
			struct catacal_truth_point *t = &pts[j * p->horizontal_lines + i];
			double du, dv, r, th;
			int vis;

			t->line = j;
			t->circle = i;
			catacal_pattern_point(p, j, i, t->pw);
			t->visible = 0;
			if (catacal_pattern_project(m, &sc->wall, t->pw, t->px) != CATACAL_OK)
				continue;
			du = t->px[0] - m->u0;
			dv = (t->px[1] - m->v0) / m->aspect;
			r = sqrt(du * du + dv * dv);
			vis = t->px[0] >= margin && t->px[0] <= o->width - 1 - margin &&
			      t->px[1] >= margin && t->px[1] <= o->height - 1 - margin &&
			      r > sc->disc + margin && r < sc->rim - margin;
			th = atan2(dv, du);
			for (k = 0; vis && k < o->occluders; k++)
				if (fabs(wrap(th - sc->occ_az[k])) <= sc->occ_half[k] + margin / r)
					vis = 0;
			t->visible = vis;
			nvis += vis;
		}
	return nvis;
}

int catacal_truth_make(const struct catacal_model *m, const struct catacal_pattern *p,
                       const struct catacal_render_options *o, struct catacal_truth *t,
                       struct catacal_diag *diag)
{
	struct scene sc;
	int rc;

	if (!t)
		return catacal_diag_set(diag, CATACAL_E_INVAL, "truth: no output");
	memset(t, 0, sizeof *t);
	rc = scene_open(&sc, m, p, o, diag);
	if (rc)
		return rc;
	t->npoints = catacal_pattern_points(p);
	t->points = calloc((size_t)t->npoints, sizeof *t->points);
	if (!t->points) {
		t->npoints = 0;
		return catacal_diag_set(diag, CATACAL_E_NOMEM, "truth: out of memory");
	}
	catacal_params_init(&t->params);
	t->params.model = *m;
	t->params.width = o->width;
	t->params.height = o->height;
	t->pattern = *p;
	t->nvisible = count_visible(m, p, o, &sc, t->points);
	return CATACAL_OK;
}

void catacal_truth_free(struct catacal_truth *t)
{
	if (!t)
		return;
	free(t->points);
	t->points = NULL;
	t->npoints = t->nvisible = 0;
}
