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

#include "catacal/imageio.h"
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

/* Windows / dark objects (each) and bars / cables (each) a render can have. */
#define RENDER_MAX_PATCHES 8
#define RENDER_MAX_BARS 4
/* The default distance between the mirror's foci when rays are traced, mm. */
#define RENDER_DEFAULT_C_MM 30.0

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

/* The options of real cameras and targets (render.h lists the ranges). */
static int check_real(const struct catacal_render_options *o, struct catacal_diag *diag)
{
	static const struct {
		const char *name;
		size_t off;
		double lo, hi;
		const char *range;
	} r[] = {
#define R(f, lo, hi, txt) {#f, offsetof(struct catacal_render_options, f), lo, hi, txt}
		R(lens_k1, -1.0, 1.0, "-1 .. 1"),
		R(lens_k2, -1.0, 1.0, "-1 .. 1"),
		R(lens_p1, -0.1, 0.1, "-0.1 .. 0.1"),
		R(lens_p2, -0.1, 0.1, "-0.1 .. 0.1"),
		R(defocus_rim_px, 0.0, 10.0, "0 .. 10 px"),
		R(motion_blur, 0.0, 0.1, "0 .. 0.1 rad"),
		R(mirror_c_mm, -1e6, 1e4, "<= 10000 mm (<= 0: 50)"),
		R(mirror_tilt, 0.0, 0.2, "0 .. 0.2 rad"),
		R(mirror_tilt_azimuth, -1e3, 1e3, "finite, |.| <= 1000 rad"),
		R(pinhole_offset_mm[0], -5.0, 5.0, "-5 .. 5 mm"),
		R(pinhole_offset_mm[1], -5.0, 5.0, "-5 .. 5 mm"),
		R(pinhole_offset_mm[2], -5.0, 5.0, "-5 .. 5 mm"),
		R(pattern_tilt[0], -0.2, 0.2, "-0.2 .. 0.2 rad"),
		R(pattern_tilt[1], -0.2, 0.2, "-0.2 .. 0.2 rad"),
		R(helix_pitch_mm, -20.0, 20.0, "-20 .. 20 mm per turn"),
		R(seam_mm, -20.0, 20.0, "-20 .. 20 mm"),
		R(seam_azimuth, -1e3, 1e3, "finite, |.| <= 1000 rad"),
		R(diameter_error_mm, -10.0, 10.0, "-10 .. 10 mm"),
		R(line_width_var, 0.0, 0.9, "0 .. 0.9"),
		R(exposure_ev, -4.0, 4.0, "-4 .. 4 stops"),
		R(read_noise_e, 0.0, 1000.0, "0 .. 1000 electrons"),
		R(tint[0], 0.0, 4.0, "0 .. 4"),
		R(tint[1], 0.0, 4.0, "0 .. 4"),
		R(tint[2], 0.0, 4.0, "0 .. 4"),
		R(highlight, 0.0, 1000.0, "0 .. 1000 gray levels"),
#undef R
	};
	size_t i;

	for (i = 0; i < sizeof r / sizeof r[0]; i++) {
		double v = *(const double *)(const void *)((const char *)o + r[i].off);

		if (!in_range(v, r[i].lo, r[i].hi))
			return bad(diag, r[i].name, v, r[i].range);
	}
	if (!(o->full_well == 0.0 || in_range(o->full_well, 100.0, 1e6)))
		return bad(diag, "full_well", o->full_well, "0 (none) or 100 .. 1e6 electrons");
	if (!(o->light_ratio == 0.0 || in_range(o->light_ratio, 1.0, 1000.0)))
		return bad(diag, "light_ratio", o->light_ratio, "0 (off) or 1 .. 1000");
	if (!in_range(o->light_azimuth, -1e3, 1e3))
		return bad(diag, "light_azimuth", o->light_azimuth, "finite, |.| <= 1000 rad");
	if (!(o->iso_gain == 0.0 || in_range(o->iso_gain, 1.0, 64.0)))
		return bad(diag, "iso_gain", o->iso_gain, "0 (1) or 1 .. 64");
	if (o->bayer != 0 && o->bayer != 1)
		return bad(diag, "bayer", o->bayer, "0 or 1");
	if (o->colour != 0 && o->colour != 1)
		return bad(diag, "colour", o->colour, "0 or 1");
	if (o->windows < 0 || o->windows > RENDER_MAX_PATCHES)
		return bad(diag, "windows", o->windows, "0 .. 8");
	if (o->dark_objects < 0 || o->dark_objects > RENDER_MAX_PATCHES)
		return bad(diag, "dark_objects", o->dark_objects, "0 .. 8");
	if (o->bars < 0 || o->bars > RENDER_MAX_BARS)
		return bad(diag, "bars", o->bars, "0 .. 4");
	if (o->cables < 0 || o->cables > RENDER_MAX_BARS)
		return bad(diag, "cables", o->cables, "0 .. 4");
	if (o->jpeg_quality < 0 || o->jpeg_quality > 100)
		return bad(diag, "jpeg_quality", o->jpeg_quality, "0 (none) .. 100");
	if (o->jpeg_subsampling != 0 && o->jpeg_subsampling != 444 && o->jpeg_subsampling != 422 &&
	    o->jpeg_subsampling != 420)
		return bad(diag, "jpeg_subsampling", o->jpeg_subsampling, "0, 444, 422 or 420");
	return CATACAL_OK;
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
	int k, rc;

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
	rc = check_real(o, diag);
	if (rc)
		return rc;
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

	/* ---- real cameras and targets (all unused when `general` is 0) ---- */
	int general;          /* 1: the lens, a traced mirror or a real strip: look() */
	int lens, traced;
	/* traced mirror: (2Z + c)^2 - 2 (k - 2)(X^2 + Y^2) = c^2 (k - 2) / k in its frame */
	double c, qk, qr;     /* c, 2 (k - 2), c^2 (k - 2) / k */
	double rm[9];         /* mirror frame -> R_c, row-major: X_c = rm X_m */
	double pin[3];        /* camera pinhole in R_c */
	double rim_rho;       /* the mirror's rim: radius in its frame, mm */
	double cam_r;         /* the camera's body seen in the mirror: radius at the pinhole, mm */
	double rw[9];         /* R_c -> R_w directions: Rz(psi) Rx(tilt_x) Ry(tilt_y) */
	struct catacal_wall wall_s; /* the glass wall under the real strip (radius R) */
	/* the strip: P_w = rt P_s; cylinder of radius R in R_s */
	double rt[9];
	double R, C;          /* real radius and circumference, mm */
	double seam_az;       /* R_s azimuth of the seam */
	int seam_line;        /* label of the first line after the seam */
	double L, q;          /* strip length and line spacing along it, mm */
	double cb, sb;        /* helix angle: the lines rise C tan(b) = pitch per turn */
	double wv_base[CATACAL_PATTERN_MAX_VLINES], wv_ph[CATACAL_PATTERN_MAX_VLINES];
	double wh_base[CATACAL_PATTERN_MAX_HLINES], wh_ph[CATACAL_PATTERN_MAX_HLINES];
	/* image-space extras (both paths) */
	int npatch;           /* windows then dark objects, in (azimuth, Z) beyond the band */
	double patch[2 * RENDER_MAX_PATCHES][5]; /* az centre, az half width, z0, z1, level */
	int nbars;            /* bars then cables: unit normal, offset, half width, level */
	double bar[2 * RENDER_MAX_BARS][5];
	double hl_u, hl_v, hl_s; /* the highlight: centre and sigma, px */
};

/* ---- real cameras and targets: geometry ------------------------------------------- */

/* y = A x (3 x 3 row-major), and y = A^T x. */
static void mul3(const double a[9], const double x[3], double y[3])
{
	double t0 = a[0] * x[0] + a[1] * x[1] + a[2] * x[2];
	double t1 = a[3] * x[0] + a[4] * x[1] + a[5] * x[2];
	double t2 = a[6] * x[0] + a[7] * x[1] + a[8] * x[2];

	y[0] = t0;
	y[1] = t1;
	y[2] = t2;
}

static void mul3t(const double a[9], const double x[3], double y[3])
{
	double t0 = a[0] * x[0] + a[3] * x[1] + a[6] * x[2];
	double t1 = a[1] * x[0] + a[4] * x[1] + a[7] * x[2];
	double t2 = a[2] * x[0] + a[5] * x[1] + a[8] * x[2];

	y[0] = t0;
	y[1] = t1;
	y[2] = t2;
}

/* Rotation by angle @p a about the unit axis @p n (Rodrigues), row-major. */
static void rot_axis(const double n[3], double a, double r[9])
{
	double c = cos(a), s = sin(a), v = 1.0 - c;

	r[0] = c + n[0] * n[0] * v;
	r[1] = n[0] * n[1] * v - n[2] * s;
	r[2] = n[0] * n[2] * v + n[1] * s;
	r[3] = n[1] * n[0] * v + n[2] * s;
	r[4] = c + n[1] * n[1] * v;
	r[5] = n[1] * n[2] * v - n[0] * s;
	r[6] = n[2] * n[0] * v - n[1] * s;
	r[7] = n[2] * n[1] * v + n[0] * s;
	r[8] = c + n[2] * n[2] * v;
}

/* The lens (render.h): distorted normalised coordinates of (x, y), and the Jacobian. */
static void distort(const struct catacal_render_options *o, double x, double y, double d[2],
                    double j[4])
{
	double r2 = x * x + y * y, rad = 1.0 + r2 * (o->lens_k1 + r2 * o->lens_k2);
	double g = 2.0 * o->lens_k1 + 4.0 * o->lens_k2 * r2;
	double p1 = o->lens_p1, p2 = o->lens_p2;

	d[0] = x * rad + 2.0 * p1 * x * y + p2 * (r2 + 2.0 * x * x);
	d[1] = y * rad + p1 * (r2 + 2.0 * y * y) + 2.0 * p2 * x * y;
	if (j) {
		j[0] = rad + g * x * x + 2.0 * p1 * y + 6.0 * p2 * x;
		j[1] = g * x * y + 2.0 * p1 * x + 2.0 * p2 * y;
		j[2] = g * x * y + 2.0 * p1 * x + 2.0 * p2 * y;
		j[3] = rad + g * y * y + 6.0 * p1 * y + 2.0 * p2 * x;
	}
}

/*
 * Invert the lens by Newton's method from (xd, yd). Fails (-1) where the distortion folds
 * over (Jacobian not positive) or does not converge: such pixels see no mirror.
 */
static int undistort(const struct catacal_render_options *o, double xd, double yd, double *x,
                     double *y)
{
	double r2 = xd * xd + yd * yd, g = 1.0 + r2 * (o->lens_k1 + r2 * o->lens_k2);
	double u = g > 0.2 ? xd / g : xd, v = g > 0.2 ? yd / g : yd, d[2], j[4], det, du, dv;
	int it;

	for (it = 0; it < 30; it++) {
		distort(o, u, v, d, j);
		det = j[0] * j[3] - j[1] * j[2];
		if (!(det > 1e-6))
			return -1;
		d[0] -= xd;
		d[1] -= yd;
		du = (j[3] * d[0] - j[1] * d[1]) / det;
		dv = (j[0] * d[1] - j[2] * d[0]) / det;
		u -= du;
		v -= dv;
		if (fabs(du) + fabs(dv) < 1e-13 * (1.0 + fabs(u) + fabs(v))) {
			distort(o, u, v, d, j);
			if (!(j[0] * j[3] - j[1] * j[2] > 1e-6))
				return -1;
			*x = u;
			*y = v;
			return 0;
		}
	}
	return -1;
}

/*
 * The mirror hit of a ray (o, d) given in the mirror's frame: the upper sheet of the
 * hyperboloid (2Z + c)^2 - 2 (k - 2)(X^2 + Y^2) = c^2 (k - 2) / k (foci at F = 0 and at
 * (0, 0, -c); the sheet with 2Z + c > 0 is the mirror). Returns the smallest t > 0 on it,
 * or -1.
 */
static double quadric_hit(const struct scene *sc, const double o[3], const double d[3])
{
	double A = 2.0 * o[2] + sc->c, B = 2.0 * d[2];
	double a = B * B - sc->qk * (d[0] * d[0] + d[1] * d[1]);
	double b = 2.0 * A * B - 2.0 * sc->qk * (o[0] * d[0] + o[1] * d[1]);
	double cc = A * A - sc->qk * (o[0] * o[0] + o[1] * o[1]) - sc->qr;
	double t[2], best = -1.0, disc, q;
	int n = 0, i;

	if (fabs(a) < 1e-14 * (B * B + 1e-300)) {
		if (b == 0.0)
			return -1.0;
		t[n++] = -cc / b;
	} else {
		disc = b * b - 4.0 * a * cc;
		if (disc < 0.0)
			return -1.0;
		q = -0.5 * (b + (b >= 0 ? sqrt(disc) : -sqrt(disc)));
		t[n++] = q / a;
		if (q != 0.0)
			t[n++] = cc / q;
	}
	for (i = 0; i < n; i++)
		if (t[i] > 1e-9 && A + B * t[i] > 0.0 && (best < 0.0 || t[i] < best))
			best = t[i];
	return best;
}

/*
 * The real ray of the camera direction (x, y, 1) (normalised, undistorted) from the
 * pinhole: the mirror point M and the reflected unit direction r in R_c, the mirror-frame
 * radius of M and where the reflected ray passes the pinhole's plane. -1: no mirror.
 */
static int trace_mirror(const struct scene *sc, double x, double y, double mc[3], double rc[3],
                        double *rho, double *cam)
{
	double d[3] = {x, y, 1.0}, om[3], dm[3], mm[3], n[3], nn, dn, t, r[3];

	mul3t(sc->rm, sc->pin, om);
	mul3t(sc->rm, d, dm);
	t = quadric_hit(sc, om, dm);
	if (!(t > 0.0))
		return -1;
	mm[0] = om[0] + t * dm[0];
	mm[1] = om[1] + t * dm[1];
	mm[2] = om[2] + t * dm[2];
	n[0] = -sc->qk * mm[0];
	n[1] = -sc->qk * mm[1];
	n[2] = 2.0 * (2.0 * mm[2] + sc->c);
	nn = n[0] * n[0] + n[1] * n[1] + n[2] * n[2];
	dn = 2.0 * (dm[0] * n[0] + dm[1] * n[1] + dm[2] * n[2]) / nn;
	r[0] = dm[0] - dn * n[0];
	r[1] = dm[1] - dn * n[1];
	r[2] = dm[2] - dn * n[2];
	nn = sqrt(r[0] * r[0] + r[1] * r[1] + r[2] * r[2]);
	r[0] /= nn;
	r[1] /= nn;
	r[2] /= nn;
	*rho = sqrt(mm[0] * mm[0] + mm[1] * mm[1]);
	mul3(sc->rm, mm, mc);
	mul3(sc->rm, r, rc);
	if (rc[2] < -1e-12) {
		double s = (sc->pin[2] - mc[2]) / rc[2];

		*cam = hypot(mc[0] + s * rc[0] - sc->pin[0], mc[1] + s * rc[1] - sc->pin[1]);
	} else {
		*cam = INFINITY;
	}
	return 0;
}

/* What a sample sees, in the general path. */
struct look {
	double rimc;   /* >= 0: beyond the rim (px for the closed form, mm when traced) */
	double discc;  /* <= 0: inside the camera's reflection (same units) */
	int side;      /* the ray meets the cylinder's side */
	int on_strip;  /* ... on the paper (not in the seam's gap) */
	double z, az;  /* R_s height and azimuth of the hit (the background's coordinates) */
	double t, h;   /* strip coordinates: along (0 mid-strip) and across (Z of the lines) */
	double o[3], d[3]; /* the ray in R_w */
};

/* Wrap an angle to (-pi, pi]. */
static double wrap(double a);

/*
 * The general path's look through pixel (u, v): lens, mirror (closed form or traced), the
 * real strip. Returns -1 if the pixel sees no mirror (mount), else 0.
 */
static int look(const struct scene *sc, double u, double v, struct look *lk)
{
	const struct catacal_model *m = sc->m;
	double x = (u - m->u0) / m->alpha, y = (v - m->v0) / (m->aspect * m->alpha);
	double oc[3], dc[3], os[3], ds[3], a, b, c, disc, t, ps[3], sp;

	if (sc->lens && undistort(sc->o, x, y, &x, &y))
		return -1;
	if (sc->traced) {
		double rho, cam;

		if (trace_mirror(sc, x, y, oc, dc, &rho, &cam))
			return -1;
		lk->rimc = rho - sc->rim_rho;
		lk->discc = cam - sc->cam_r;
	} else {
		double mx = m->alpha * x, my = m->alpha * y, r2 = mx * mx + my * my, n;

		if (!(r2 < sc->lim2))
			return -1;
		lk->rimc = sqrt(r2) - sc->rim;
		lk->discc = sqrt(r2) - sc->disc;
		oc[0] = oc[1] = oc[2] = 0.0;
		dc[0] = mx;
		dc[1] = my;
		dc[2] = (sc->sk2 * r2 - sc->a2) / (sqrt(sc->sk2 * (sc->a2 + r2)) + sc->k1a);
		n = sqrt(dc[0] * dc[0] + dc[1] * dc[1] + dc[2] * dc[2]);
		dc[0] /= n;
		dc[1] /= n;
		dc[2] /= n;
	}
	/* R_c -> R_w (the model's pose, its tilts included) -> R_s */
	mul3(sc->rw, oc, lk->o);
	lk->o[0] += m->dx;
	lk->o[1] += m->dy;
	lk->o[2] += m->dz;
	mul3(sc->rw, dc, lk->d);
	mul3t(sc->rt, lk->o, os);
	mul3t(sc->rt, lk->d, ds);
	lk->side = lk->on_strip = 0;
	/* the cylinder's side, from inside */
	a = ds[0] * ds[0] + ds[1] * ds[1];
	if (a < 1e-18)
		return 0;
	c = sc->R - sc->wall_s.thickness_mm;
	if (os[0] * os[0] + os[1] * os[1] >= c * c)
		return 0; /* the mirror point is outside the glass: it sees the room */
	if (sc->wall_s.thickness_mm > 0.0) {
		/* through the glass wall (catacal/pattern.h), onto the print */
		if (catacal_wall_trace(&sc->wall_s, os, ds, ps) != CATACAL_OK)
			return 0;
	} else {
		b = 2.0 * (os[0] * ds[0] + os[1] * ds[1]);
		c = os[0] * os[0] + os[1] * os[1] - sc->R * sc->R;
		disc = b * b - 4.0 * a * c;
		t = (-b + sqrt(disc)) / (2.0 * a);
		if (!(t > 0.0))
			return 0;
		ps[0] = os[0] + t * ds[0];
		ps[1] = os[1] + t * ds[1];
		ps[2] = os[2] + t * ds[2];
	}
	lk->side = 1;
	lk->z = ps[2];
	lk->az = atan2(ps[1], ps[0]);
	/* strip coordinates: arc from the seam's opposite, then the helix's rotation */
	sp = sc->R * wrap(lk->az - sc->seam_az - M_PI);
	lk->t = sp * sc->cb + lk->z * sc->sb;
	lk->h = lk->z * sc->cb - sp * sc->sb;
	{
		/*
		 * The same point of the glass one turn earlier or later along the strip: where
		 * the ends overlap the strip's start lies on the glass, under its end, and is
		 * what the mirror sees (the smallest t); in a gap there is no paper.
		 */
		double t0 = lk->t, h0 = lk->h;
		int kk;

		for (kk = -1; kk <= 1; kk++) {
			double tc = t0 + kk * sc->C * sc->cb, hc = h0 - kk * sc->C * sc->sb;

			if (fabs(tc) <= 0.5 * sc->L && (!lk->on_strip || tc < lk->t)) {
				lk->t = tc;
				lk->h = hc;
				lk->on_strip = 1;
			}
		}
	}
	return 0;
}

/* Along-strip coordinate of the centre of strip line m (0 .. N_v - 1 from the seam). */
static double strip_line_t(const struct scene *sc, int m)
{
	return -0.5 * sc->L + (m + 0.5) * sc->q;
}

/* The strip line (0 .. N_v - 1 from the seam) of label j. */
static int strip_index(const struct scene *sc, int j)
{
	int n = sc->p->vertical_lines;

	return ((j - sc->seam_line) % n + n) % n;
}

/* Seeded placement of the image-space extras and the line width phases. */
static void scene_place(struct scene *sc)
{
	const struct catacal_render_options *o = sc->o;
	const double scale = o->height / 480.0;
	struct catacal_rng rng;
	int k;

	catacal_rng_seed(&rng, o->seed ^ 0x5ce7e5eedull);
	for (k = 0; k < sc->p->vertical_lines; k++) {
		sc->wv_base[k] = catacal_rng_range(&rng, -1.0, 1.0);
		sc->wv_ph[k] = catacal_rng_range(&rng, 0.0, 2.0 * M_PI);
	}
	for (k = 0; k < sc->p->horizontal_lines; k++) {
		sc->wh_base[k] = catacal_rng_range(&rng, -1.0, 1.0);
		sc->wh_ph[k] = catacal_rng_range(&rng, 0.0, 2.0 * M_PI);
	}
	sc->npatch = 0;
	for (k = 0; k < o->windows + o->dark_objects; k++) {
		double *pa = sc->patch[sc->npatch++];
		int above = catacal_rng_uniform(&rng) < 0.7, win = k < o->windows;
		double gap = catacal_rng_range(&rng, 1.0, 20.0), hgt = catacal_rng_range(&rng, 10.0, 80.0);

		pa[0] = catacal_rng_range(&rng, -M_PI, M_PI);
		pa[1] = catacal_rng_range(&rng, 5.0, 30.0) * M_PI / 180.0;
		pa[2] = above ? sc->band_top + gap : sc->band_bottom - gap - hgt;
		pa[3] = pa[2] + hgt;
		pa[4] = win ? catacal_rng_range(&rng, 235.0, 255.0) : catacal_rng_range(&rng, 0.0, 25.0);
	}
	sc->nbars = 0;
	for (k = 0; k < o->bars + o->cables; k++) {
		double *b = sc->bar[sc->nbars++];
		double ang = catacal_rng_range(&rng, 0.0, 2.0 * M_PI);
		double rr = catacal_rng_range(&rng, sc->disc, 0.9 * sc->rim);
		double th = catacal_rng_range(&rng, 0.0, M_PI);
		double pu = sc->m->u0 + rr * cos(ang), pv = sc->m->v0 + rr * sin(ang);
		int bar = k < o->bars;

		b[0] = -sin(th);
		b[1] = cos(th);
		b[2] = b[0] * pu + b[1] * pv;
		b[3] = 0.5 * scale * (bar ? catacal_rng_range(&rng, 3.0, 12.0)
		                          : catacal_rng_range(&rng, 1.0, 2.5));
		b[4] = bar ? o->occluder_level : catacal_rng_range(&rng, 10.0, 60.0);
	}
	{
		double ang = catacal_rng_range(&rng, 0.0, 2.0 * M_PI);
		double rr = catacal_rng_range(&rng, 1.5 * sc->disc,
		                              fmax(1.5 * sc->disc, fmin(0.95 * sc->rim, 0.5 * o->height)));

		sc->hl_u = sc->m->u0 + rr * cos(ang);
		sc->hl_v = sc->m->v0 + rr * sin(ang);
		sc->hl_s = catacal_rng_range(&rng, 0.02, 0.06) * sc->rim;
	}
}

static int scene_init_real(struct scene *sc, struct catacal_diag *diag)
{
	const struct catacal_render_options *o = sc->o;
	const struct catacal_model *m = sc->m;
	const struct catacal_pattern *p = sc->p;
	static const double ex[3] = {1, 0, 0}, ey[3] = {0, 1, 0};
	double rx[9], ry[9], beta;
	int i, j, k, n = p->vertical_lines;

	sc->lens = o->lens_k1 != 0.0 || o->lens_k2 != 0.0 || o->lens_p1 != 0.0 || o->lens_p2 != 0.0;
	sc->traced = o->mirror_tilt != 0.0 || o->pinhole_offset_mm[0] != 0.0 ||
	             o->pinhole_offset_mm[1] != 0.0 || o->pinhole_offset_mm[2] != 0.0;
	sc->general = sc->lens || sc->traced || o->pattern_tilt[0] != 0.0 ||
	              o->pattern_tilt[1] != 0.0 || o->helix_pitch_mm != 0.0 || o->seam_mm != 0.0 ||
	              o->diameter_error_mm != 0.0 || o->line_width_var != 0.0;
	/* the pose's rotation, the columns of catacal_model_dir_to_world() */
	for (j = 0; j < 3; j++) {
		double e[3] = {j == 0, j == 1, j == 2}, col[3];

		catacal_model_dir_to_world(m, e, col);
		for (i = 0; i < 3; i++)
			sc->rw[3 * i + j] = col[i];
	}
	/* the real strip's radius, and the wall under it */
	sc->R = catacal_pattern_radius(p) + 0.5 * o->diameter_error_mm;
	sc->wall_s = sc->wall;
	sc->wall_s.radius_mm = sc->R;
	if (!(sc->R - sc->wall_s.thickness_mm > 0.0))
		return catacal_diag_set(diag, CATACAL_E_RENDER,
		                        "render: diameter %.3f mm + error %.3f mm leaves no glass",
		                        p->diameter_mm, o->diameter_error_mm);
	/* the mirror */
	sc->c = o->mirror_c_mm > 0 ? o->mirror_c_mm : RENDER_DEFAULT_C_MM;
	sc->qk = 2.0 * (m->k - 2.0);
	sc->qr = sc->c * sc->c * (m->k - 2.0) / m->k;
	{
		double ax[3] = {-sin(o->mirror_tilt_azimuth), cos(o->mirror_tilt_azimuth), 0.0};

		rot_axis(ax, o->mirror_tilt, sc->rm);
	}
	sc->pin[0] = o->pinhole_offset_mm[0];
	sc->pin[1] = o->pinhole_offset_mm[1];
	sc->pin[2] = -sc->c + o->pinhole_offset_mm[2];
	{
		/* rim and camera radii: those of the aligned mirror at the rim and disc radii */
		static const double id[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1};
		struct scene al = *sc;
		double mc[3], rc[3], rho, cam;

		memcpy(al.rm, id, sizeof id);
		al.pin[0] = al.pin[1] = 0.0;
		al.pin[2] = -sc->c;
		if (trace_mirror(&al, sc->rim / m->alpha, 0.0, mc, rc, &rho, &cam))
			return catacal_diag_set(diag, CATACAL_E_RENDER,
			                        "render: the rim radius %.2f px is beyond the mirror",
			                        sc->rim);
		/* the mirror fits in the glass: a mount holds it at 0.95 of the glass's radius */
		sc->rim_rho = fmin(rho, 0.95 * (sc->R - sc->wall_s.thickness_mm));
		if (trace_mirror(&al, sc->disc / m->alpha, 0.0, mc, rc, &rho, &cam) || !isfinite(cam))
			return catacal_diag_set(diag, CATACAL_E_RENDER,
			                        "render: the disc radius %.2f px does not see the camera",
			                        sc->disc);
		sc->cam_r = cam;
	}
	/* the strip */
	rot_axis(ex, o->pattern_tilt[0], rx);
	rot_axis(ey, o->pattern_tilt[1], ry);
	for (i = 0; i < 3; i++)
		for (j = 0; j < 3; j++) {
			double acc = 0.0;

			for (k = 0; k < 3; k++)
				acc += ry[3 * i + k] * rx[3 * k + j];
			sc->rt[3 * i + j] = acc;
		}
	sc->C = 2.0 * M_PI * sc->R;
	{
		/* the seam lies between the two lines around seam_azimuth */
		double f = floor(wrap(o->seam_azimuth) / sc->az_step + 0.5 + 1e-9);
		int js = ((int)f % n + n) % n;

		sc->seam_line = js;
		sc->seam_az = (js - 0.5) * sc->az_step;
	}
	sc->L = sc->C - o->seam_mm;
	sc->q = sc->L / n;
	if (!(sc->q > p->line_width_mm))
		return catacal_diag_set(diag, CATACAL_E_RENDER,
		                        "render: a seam of %.2f mm leaves no room for %d lines", o->seam_mm,
		                        n);
	beta = atan(o->helix_pitch_mm / sc->C);
	sc->cb = cos(beta);
	sc->sb = sin(beta);
	scene_place(sc);
	return CATACAL_OK;
}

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
	return scene_init_real(sc, diag);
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

/* Coverage of a sample at (du, dv) from the centre (aspect removed) by the occluders. */
static double occluder_cover(const struct scene *sc, double du, double dv, double fw)
{
	double c_occ = 0.0;
	int k;

	for (k = 0; k < sc->o->occluders; k++) {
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
	return c_occ;
}

/*
 * The background with the windows and dark objects: patches in (azimuth, Z) of the
 * cylinder's coordinates, beyond the band, box-filtered with the footprints fz, fa (mm).
 */
static double scene_background(const struct scene *sc, double z, double az, double fz,
                               double fa)
{
	double val = background(sc, z, az);
	int k;

	for (k = 0; k < sc->npatch; k++) {
		const double *pa = sc->patch[k];
		double arc = sc->R * wrap(az - pa[0]), half = sc->R * pa[1];
		double c = overlap(z, fz, pa[2], pa[3]) * overlap(arc, fa, -half, half);

		val += c * (pa[4] - val);
	}
	return val;
}

/* Bars and cables in front of everything: the sample value @p val as they leave it. */
static double front(const struct scene *sc, double u, double v, double fw, double val)
{
	int k;

	for (k = 0; k < sc->nbars; k++) {
		const double *b = sc->bar[k];
		double dist = fabs(b[0] * u + b[1] * v - b[2]) - b[3];
		double c = overlap(dist, fw * fmax(fabs(b[0]), fabs(b[1])), -INFINITY, 0.0);

		val += c * (b[4] - val);
	}
	return val;
}

/* Relative width of a line at phase coordinate x (mm along it), base b, phase ph. */
static double width_factor(const struct scene *sc, double b, double ph, double x, double period)
{
	return 1.0 + sc->o->line_width_var * (0.5 * b + 0.5 * sin(2.0 * M_PI * x / period + ph));
}

/* The general path's footprint (struct footprint's rule, for every coordinate of look). */
struct footprint2 {
	double h_mm, t_mm;   /* strip coordinates, per pixel */
	double z_mm, arc_mm; /* background coordinates */
	double rim, disc;    /* rimc and discc */
};

static double fdiff(double a, double b, double c, double period, double h)
{
	double d1 = b - a, d2 = c - a;

	if (period > 0) {
		d1 = remainder(d1, period);
		d2 = remainder(d2, period);
	}
	return fmax(fabs(d1), fabs(d2)) / h;
}

static void pixel_footprint2(const struct scene *sc, double u, double v, struct footprint2 *fp)
{
	struct look a, b, c;
	const double h = 0.25;

	memset(fp, 0, sizeof *fp);
	if (look(sc, u, v, &a) || look(sc, u + h, v, &b) || look(sc, u, v + h, &c))
		return;
	fp->rim = fdiff(a.rimc, b.rimc, c.rimc, 0, h);
	fp->disc = isfinite(a.discc) && isfinite(b.discc) && isfinite(c.discc)
	                   ? fdiff(a.discc, b.discc, c.discc, 0, h)
	                   : 0.0;
	if (!a.side || !b.side || !c.side)
		return;
	fp->z_mm = fdiff(a.z, b.z, c.z, 0, h);
	fp->arc_mm = sc->R * fdiff(a.az, b.az, c.az, 2.0 * M_PI, h);
	if (a.on_strip && b.on_strip && c.on_strip) {
		fp->h_mm = fdiff(a.h, b.h, c.h, 0, h);
		fp->t_mm = fdiff(a.t, b.t, c.t, sc->C * sc->cb, h);
	}
}

/* The general path's sample (sample()'s layers, with look()). */
static double sample2(const struct scene *sc, double u, double v, double fw,
                      const struct footprint2 *fp)
{
	const struct catacal_render_options *o = sc->o;
	const struct catacal_pattern *p = sc->p;
	double du = u - sc->m->u0, dv = (v - sc->m->v0) / sc->m->aspect;
	double c_mount, c_disc, c_occ = 0.0, val = 0.0;
	struct look lk;

	if (look(sc, u, v, &lk))
		return o->mount;
	c_mount = overlap(lk.rimc, fw * fp->rim, 0.0, INFINITY);
	c_disc = isfinite(lk.discc) ? overlap(lk.discc, fw * fp->disc, -INFINITY, 0.0) : 0.0;
	if (du != 0.0 || dv != 0.0)
		c_occ = occluder_cover(sc, du, dv, fw);
	if (c_mount < 1.0 && c_disc < 1.0 && c_occ < 1.0) {
		if (!lk.side) {
			val = o->background; /* out of the glass's top or from outside it: the room */
		} else {
			double fz = fw * fp->h_mm, fa = fw * fp->t_mm;
			double c_band = lk.on_strip ? overlap(lk.h, fz, sc->band_bottom, sc->band_top) : 0.0;
			double bg = c_band < 1.0 ? scene_background(sc, lk.z, lk.az, fw * fp->z_mm,
			                                            fw * fp->arc_mm)
			                         : 0.0;
			double paper = 0.0;

			if (c_band > 0.0) {
				double fi = floor((p->top_z_mm - lk.h) / p->spacing_mm + 0.5), fm;
				double zi, c_h, c_v, ink, hw;
				int i, mi;

				if (fi < 0)
					fi = 0;
				if (fi > p->horizontal_lines - 1)
					fi = p->horizontal_lines - 1;
				i = (int)fi;
				zi = p->top_z_mm - fi * p->spacing_mm;
				hw = o->line_width_var == 0.0
				             ? sc->half_width
				             : sc->half_width *
				                       width_factor(sc, sc->wh_base[i], sc->wh_ph[i], lk.t, 61.0);
				c_h = overlap(lk.h - zi, fz, -hw, hw);
				fm = floor((lk.t + 0.5 * sc->L) / sc->q);
				mi = fm < 0 ? 0 : fm > p->vertical_lines - 1 ? p->vertical_lines - 1 : (int)fm;
				hw = o->line_width_var == 0.0
				             ? sc->half_width
				             : sc->half_width *
				                       width_factor(sc, sc->wv_base[mi], sc->wv_ph[mi], lk.h, 23.0);
				c_v = overlap(lk.t - strip_line_t(sc, mi), fa, -hw, hw);
				ink = c_h + c_v - c_h * c_v;
				if (p->heading_mark == CATACAL_HEADING_DOUBLE) {
					/* the heading mark: beside line 0, towards line 1 */
					int m0 = strip_index(sc, 0);
					double hm = CATACAL_HEADING_WIDTH *
					            (o->line_width_var == 0.0
					                     ? sc->half_width
					                     : sc->half_width * width_factor(sc, sc->wv_base[m0],
					                                                     sc->wv_ph[m0], lk.h,
					                                                     23.0));
					double c_m = overlap(lk.t - strip_line_t(sc, m0) -
					                             CATACAL_HEADING_OFFSET * sc->q,
					                     fa, -hm, hm);

					ink += c_m - ink * c_m;
				}
				paper = o->paper + (o->ink - o->paper) * ink;
			}
			val = c_band * paper + (1.0 - c_band) * bg;
		}
	}
	val = c_occ * o->occluder_level + (1.0 - c_occ) * val;
	val = c_disc * o->disc + (1.0 - c_disc) * val;
	return c_mount * o->mount + (1.0 - c_mount) * val;
}

/* The value of one sample at (u, v), footprint fw px. */
static double sample(const struct scene *sc, double u, double v, double fw,
                     const struct footprint *fp)
{
	const struct catacal_render_options *o = sc->o;
	double du = u - sc->m->u0, dv = (v - sc->m->v0) / sc->m->aspect;
	double r = sqrt(du * du + dv * dv);
	double c_mount, c_disc, c_occ = 0.0, scene_val = 0.0, z, az, fr;

	/* the radius grows along (du, dv) / r: its footprint is fw max(|cos|, |sin|) */
	fr = r > 0 ? fw * fmax(fabs(du), fabs(dv)) / r : fw;
	c_mount = overlap(r, fr, sc->rim, INFINITY);
	c_disc = overlap(r, fr, -INFINITY, sc->disc);
	if (r > 0)
		c_occ = occluder_cover(sc, du, dv, fw);
	if (c_mount < 1.0 && c_disc < 1.0 && c_occ < 1.0) {
		if (hit(sc, u, v, &z, &az)) {
			scene_val = o->mount; /* beyond the asymptote: nothing but the mount */
		} else {
			double fz = fw * fp->z_mm, fa = fw * fp->arc_mm;
			double c_band = overlap(z, fz, sc->band_bottom, sc->band_top);
			double bg = c_band < 1.0 ? scene_background(sc, z, az, fz, fa) : 0.0;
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
				if (p->heading_mark == CATACAL_HEADING_DOUBLE) {
					/* the heading mark: beside line 0, towards line 1 */
					double hm = CATACAL_HEADING_WIDTH * sc->half_width;
					double c_m = overlap(sc->radius *
					                             wrap(az - CATACAL_HEADING_OFFSET * sc->az_step),
					                     fa, -hm, hm);

					ink += c_m - ink * c_m;
				}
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

/*
 * Defocus growing towards the rim: sigma(r) = s0 + s1 (r / rim)^2. The image is blurred at
 * levels of sigma 0.5 px apart (at most 16; each level the last one blurred by the difference,
 * as Gaussians compose) and each pixel interpolates linearly between
 * the two levels around its own sigma.
 */
static int radial_blur(const struct scene *sc, float *img)
{
	const struct catacal_render_options *o = sc->o;
	const int w = o->width, h = o->height;
	const size_t n = (size_t)w * (size_t)h;
	double rmax = 0.0, smin, smax, step;
	float *tmp, *acc;
	int x, y, l, nl;
	size_t i;

	for (i = 0; i < 4; i++) {
		double du = (i & 1 ? w - 1 : 0) - sc->m->u0, dv = (i & 2 ? h - 1 : 0) - sc->m->v0;

		rmax = fmax(rmax, hypot(du, dv / sc->m->aspect));
	}
	smin = o->blur_sigma_px;
	smax = smin + o->defocus_rim_px * (rmax / sc->rim) * (rmax / sc->rim);
	nl = (int)ceil((smax - smin) / 0.5) + 1;
	if (nl > 16)
		nl = 16;
	if (nl < 2)
		nl = 2;
	step = (smax - smin) / (nl - 1);
	tmp = malloc(n * sizeof *tmp);
	acc = calloc(n, sizeof *acc);
	if (!tmp || !acc) {
		free(tmp);
		free(acc);
		return -1;
	}
	memcpy(tmp, img, n * sizeof *tmp);
	for (l = 0; l < nl; l++) {
		/* Gaussians compose: level l is level l - 1 blurred by sqrt(s_l^2 - s_(l-1)^2) */
		double sl = smin + l * step, sp = l ? smin + (l - 1) * step : 0.0;

		if (blur(tmp, w, h, sqrt(sl * sl - sp * sp))) {
			free(tmp);
			free(acc);
			return -1;
		}
		for (y = 0; y < h; y++)
			for (x = 0; x < w; x++) {
				double du = x - sc->m->u0, dv = (y - sc->m->v0) / sc->m->aspect;
				double rr = (du * du + dv * dv) / (sc->rim * sc->rim);
				double f = (o->defocus_rim_px * rr) / step - l, wt;

				wt = fabs(f) < 1.0 ? 1.0 - fabs(f) : 0.0;
				if (l == nl - 1 && f > 0)
					wt = 1.0; /* beyond the last level (cannot happen but for rounding) */
				i = (size_t)y * (size_t)w + (size_t)x;
				acc[i] += (float)(wt * tmp[i]);
			}
	}
	memcpy(img, acc, n * sizeof *img);
	free(tmp);
	free(acc);
	return 0;
}

/* Bilinear value of @p img at (u, v), borders clamped. */
static double bilinear_clamped(const float *img, int w, int h, double u, double v)
{
	int x0, y0, x1, y1;
	double fx, fy;

	u = u < 0 ? 0 : u > w - 1 ? w - 1 : u;
	v = v < 0 ? 0 : v > h - 1 ? h - 1 : v;
	x0 = (int)u;
	y0 = (int)v;
	x1 = x0 + 1 < w ? x0 + 1 : x0;
	y1 = y0 + 1 < h ? y0 + 1 : y0;
	fx = u - x0;
	fy = v - y0;
	return (1 - fy) * ((1 - fx) * img[(size_t)y0 * w + x0] + fx * img[(size_t)y0 * w + x1]) +
	       fy * ((1 - fx) * img[(size_t)y1 * w + x0] + fx * img[(size_t)y1 * w + x1]);
}

/*
 * Rotational motion blur: the mean of the image rotated about (u0, v0) by angles evenly
 * spread over [-a/2, a/2], one sample per pixel of arc at the farthest corner (each
 * bilinear, so the streak is continuous). Symmetric,
 * so a crossing's streak stays centred on where it is without motion.
 */
static int motion_blur(const struct scene *sc, float *img)
{
	const struct catacal_render_options *o = sc->o;
	const int w = o->width, h = o->height;
	const size_t n = (size_t)w * (size_t)h;
	double rmax = hypot(w, h), u0 = sc->m->u0, v0 = sc->m->v0;
	int x, y, k, ns = (int)ceil(o->motion_blur * rmax) + 1;
	double *ca, *sa;
	float *src;

	if (ns > 257)
		ns = 257;
	if (ns < 2)
		return 0;
	src = malloc(n * sizeof *src);
	ca = malloc((size_t)ns * sizeof *ca);
	sa = malloc((size_t)ns * sizeof *sa);
	if (!src || !ca || !sa) {
		free(src);
		free(ca);
		free(sa);
		return -1;
	}
	memcpy(src, img, n * sizeof *src);
	for (k = 0; k < ns; k++) {
		double a = o->motion_blur * ((double)k / (ns - 1) - 0.5);

		ca[k] = cos(a);
		sa[k] = sin(a);
	}
	for (y = 0; y < h; y++)
		for (x = 0; x < w; x++) {
			double du = x - u0, dv = y - v0, acc = 0.0;

			for (k = 0; k < ns; k++)
				acc += bilinear_clamped(src, w, h, u0 + ca[k] * du - sa[k] * dv,
				                        v0 + sa[k] * du + ca[k] * dv);
			img[(size_t)y * (size_t)w + (size_t)x] = (float)(acc / ns);
		}
	free(src);
	free(ca);
	free(sa);
	return 0;
}

static int render_float(const struct scene *sc, float *out, struct catacal_diag *diag)
{
	const struct catacal_render_options *o = sc->o;
	const int s = o->supersample;
	const double fw = 1.0 / s;
	int x, y, i, j;

	for (y = 0; y < o->height; y++)
		for (x = 0; x < o->width; x++) {
			struct footprint fp = {0.0, 0.0};
			struct footprint2 fp2 = {0.0, 0.0, 0.0, 0.0, 0.0, 0.0};
			double acc = 0.0, val, du, dv, r, illum;

			if (sc->general)
				pixel_footprint2(sc, x, y, &fp2);
			else
				pixel_footprint(sc, x, y, &fp);
			for (j = 0; j < s; j++)
				for (i = 0; i < s; i++) {
					double su = x + (i + 0.5) * fw - 0.5, sv = y + (j + 0.5) * fw - 0.5;
					double sval = sc->general ? sample2(sc, su, sv, fw, &fp2)
					                          : sample(sc, su, sv, fw, &fp);

					acc += sc->nbars ? front(sc, su, sv, fw, sval) : sval;
				}
			val = acc / (s * s);
			du = x - sc->m->u0;
			dv = (y - sc->m->v0) / sc->m->aspect;
			r = sqrt(du * du + dv * dv) / sc->rim;
			illum = o->gain * (1.0 + (o->gradient[0] * du + o->gradient[1] * dv) / sc->rim) *
			        (1.0 - o->vignetting * r * r);
			if (o->light_ratio > 0.0)
				illum *= pow(o->light_ratio, 0.5 * (du * cos(o->light_azimuth) +
				                                    dv * sin(o->light_azimuth)) / sc->rim);
			val = val * illum + o->offset;
			if (o->highlight > 0.0) {
				double hu = x - sc->hl_u, hv = y - sc->hl_v;

				val += o->highlight * exp(-0.5 * (hu * hu + hv * hv) / (sc->hl_s * sc->hl_s));
			}
			out[(size_t)y * (size_t)o->width + (size_t)x] = (float)val;
		}
	if (o->defocus_rim_px > 0.0 ? radial_blur(sc, out)
	                            : blur(out, o->width, o->height, o->blur_sigma_px))
		return catacal_diag_set(diag, CATACAL_E_NOMEM, "render: out of memory");
	if (o->motion_blur > 0.0 && motion_blur(sc, out))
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

/* ---- the sensor of real cameras ------------------------------------------------------ */

/* Does the render need sensor()? (Else the original noise and quantisation.) */
static int sensor_real(const struct catacal_render_options *o)
{
	return o->exposure_ev != 0.0 || o->full_well > 0.0 || o->bayer || o->colour ||
	       o->tint[0] != 0.0 || o->tint[1] != 0.0 || o->tint[2] != 0.0;
}

static uint8_t quantise(double v)
{
	v = floor(v + 0.5);
	return (uint8_t)(v < 0 ? 0 : v > 255 ? 255 : v);
}

/* RGGB: the channel (0 R, 1 G, 2 B) of pixel (x, y). */
static int cfa(int x, int y)
{
	return (y & 1) ? ((x & 1) ? 2 : 1) : ((x & 1) ? 1 : 0);
}

/* Reflect an index into 0 .. n - 1 keeping its parity (the CFA's phase). */
static int reflect(int i, int n)
{
	if (i < 0)
		i = -i;
	if (i >= n)
		i = 2 * (n - 1) - i;
	return i < 0 ? 0 : i >= n ? n - 1 : i;
}

/* Bilinear demosaic of an RGGB mosaic into interleaved RGB. */
static void demosaic(const uint8_t *raw, int w, int h, uint8_t *rgb)
{
	int x, y, c;

	for (y = 0; y < h; y++)
		for (x = 0; x < w; x++) {
			int own = cfa(x, y);
			uint8_t *out = rgb + 3 * ((size_t)y * (size_t)w + (size_t)x);

			for (c = 0; c < 3; c++) {
				double acc = 0.0;
				int dx, dy, cnt = 0;

				if (c == own) {
					out[c] = raw[(size_t)y * (size_t)w + (size_t)x];
					continue;
				}
				/* the nearest neighbours of channel c: 2 or 4 (G: N S E W; R, B: a row,
				   a column or the diagonals) */
				for (dy = -1; dy <= 1; dy++)
					for (dx = -1; dx <= 1; dx++) {
						int xx = reflect(x + dx, w), yy = reflect(y + dy, h);

						if ((dx || dy) && cfa(x + dx < 0 ? -(x + dx) : x + dx,
						                      y + dy < 0 ? -(y + dy) : y + dy) == c &&
						    (c != 1 || dx == 0 || dy == 0)) {
							acc += raw[(size_t)yy * (size_t)w + (size_t)xx];
							cnt++;
						}
					}
				out[c] = quantise(cnt ? acc / cnt : 0.0);
			}
		}
}

/*
 * The sensor: exposure (x 2^ev), white balance tints, an RGGB mosaic or three planes,
 * shot noise (Poisson, as a Gaussian of variance the electron count) and read noise in
 * electrons, the Gaussian noise and salt and pepper of the closed form, clipping and
 * 8-bit quantisation, the bilinear demosaic; then RGB24 or its luminance in GREY8.
 */
static int sensor(const struct scene *sc, const float *f, struct catacal_image *img,
                  struct catacal_diag *diag)
{
	const struct catacal_render_options *o = sc->o;
	const int w = o->width, h = o->height;
	const size_t n = (size_t)w * (size_t)h;
	const int planes = o->bayer ? 1 : o->colour ? 3 : 1;
	const double expo = pow(2.0, o->exposure_ev);
	const double e_per_level = o->full_well / (255.0 * (o->iso_gain > 0 ? o->iso_gain : 1.0));
	double tint[3];
	struct catacal_rng rng;
	uint8_t *raw, *rgb = NULL;
	size_t i;
	int c, rc;

	for (c = 0; c < 3; c++)
		tint[c] = o->tint[0] == 0.0 && o->tint[1] == 0.0 && o->tint[2] == 0.0 ? 1.0 : o->tint[c];
	raw = malloc(n * (size_t)planes);
	if (o->bayer)
		rgb = malloc(3 * n);
	if (!raw || (o->bayer && !rgb)) {
		free(raw);
		free(rgb);
		return catacal_diag_set(diag, CATACAL_E_NOMEM, "render: out of memory");
	}
	catacal_rng_seed(&rng, o->seed);
	for (i = 0; i < n; i++)
		for (c = 0; c < planes; c++) {
			int ch = o->bayer ? cfa((int)(i % (size_t)w), (int)(i / (size_t)w)) : c;
			double val = f[i] * expo * (planes == 1 && !o->bayer ? 1.0 : tint[ch]);

			if (o->full_well > 0.0) {
				double e = (val > 0 ? val : 0.0) * e_per_level;

				e += sqrt(e) * catacal_rng_normal(&rng) + o->read_noise_e * catacal_rng_normal(&rng);
				val = e / e_per_level;
			}
			if (o->noise_sigma > 0.0)
				val += o->noise_sigma * catacal_rng_normal(&rng);
			if (o->salt_pepper > 0.0 && catacal_rng_uniform(&rng) < o->salt_pepper)
				val = catacal_rng_uniform(&rng) < 0.5 ? 0.0 : 255.0;
			raw[i * (size_t)planes + (size_t)c] = quantise(val);
		}
	if (o->bayer) {
		demosaic(raw, w, h, rgb);
		free(raw);
		raw = rgb;
	}
	rc = catacal_image_alloc(img, o->colour ? CATACAL_PIXFMT_RGB24 : CATACAL_PIXFMT_GREY8, w, h);
	if (rc) {
		free(raw);
		return catacal_diag_set(diag, rc, "render: cannot allocate %dx%d", w, h);
	}
	for (i = 0; i < n; i++) {
		uint8_t *row = img->data + (i / (size_t)w) * (size_t)img->stride;
		size_t x = i % (size_t)w;

		if (o->colour) {
			memcpy(row + 3 * x, raw + 3 * i, 3);
		} else if (o->bayer) {
			const uint8_t *q = raw + 3 * i;

			row[x] = quantise(0.299 * q[0] + 0.587 * q[1] + 0.114 * q[2]);
		} else {
			row[x] = raw[i];
		}
	}
	free(raw);
	return CATACAL_OK;
}

/*
 * JPEG / MJPEG compression: the image encoded at jpeg_quality with the chroma subsampling
 * asked for (colour images; gray ones are one-component JPEGs) and decoded again, in place.
 */
static int jpeg_round_trip(const struct catacal_render_options *o, struct catacal_image *img,
                           struct catacal_diag *diag)
{
	enum catacal_jpeg_chroma ch = o->jpeg_subsampling == 444   ? CATACAL_JPEG_444
	                              : o->jpeg_subsampling == 422 ? CATACAL_JPEG_422
	                                                           : CATACAL_JPEG_420;
	struct catacal_image dec;
	unsigned char *buf = NULL;
	size_t len = 0;
	int rc;

	if (o->jpeg_quality <= 0)
		return CATACAL_OK;
	rc = catacal_jpeg_encode(img, o->jpeg_quality, ch, &buf, &len, diag);
	if (rc == CATACAL_OK)
		rc = catacal_jpeg_decode(buf, len,
		                         img->format == CATACAL_PIXFMT_RGB24 ? CATACAL_WANT_RGB24
		                                                             : CATACAL_WANT_GREY8,
		                         0, "render", &dec, diag);
	free(buf);
	catacal_image_free(img);
	if (rc)
		return rc;
	*img = dec;
	return CATACAL_OK;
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
	if (rc == CATACAL_OK && sensor_real(o)) {
		rc = sensor(&sc, f, img, diag);
		free(f);
		return rc ? rc : jpeg_round_trip(o, img, diag);
	}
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
	return jpeg_round_trip(o, img, diag);
}

/* ---- ground truth --------------------------------------------------------------------- */

/*
 * Where crossing (line j, circle i) really appears, in the general path: Newton's method
 * on the pixel until look() sees the centre of strip line j crossing the centre of
 * horizontal line i (their strip coordinates), the Jacobian by central differences, from
 * the closed-form projection of the nominal point with the lens applied. Also the real
 * R_w point of the crossing. -1 if it does not converge (the crossing is not seen: hidden
 * under the strip's overlap, beyond the mirror).
 */
static int solve_crossing(const struct scene *sc, int j, int i, const double pw[3],
                          double px[2], double pr[3])
{
	const struct catacal_model *m = sc->m;
	const double e = 1e-4;
	double tm = strip_line_t(sc, strip_index(sc, j)), zi = catacal_pattern_circle_z(sc->p, i);
	double sp, z, az, ps[3];
	int it;

	if (catacal_pattern_project(m, &sc->wall, pw, px) != CATACAL_OK)
		return -1;
	if (sc->lens) {
		double d[2];

		distort(sc->o, (px[0] - m->u0) / m->alpha, (px[1] - m->v0) / (m->aspect * m->alpha), d,
		        NULL);
		px[0] = m->u0 + m->alpha * d[0];
		px[1] = m->v0 + m->aspect * m->alpha * d[1];
	}
	for (it = 0; it < 50; it++) {
		struct look l0, lu0, lu1, lv0, lv1;
		double f0, f1, ja, jb, jc, jd, det, su, sv, n;

		if (look(sc, px[0], px[1], &l0) || !l0.on_strip)
			return -1;
		f0 = l0.t - tm;
		f1 = l0.h - zi;
		if (fabs(f0) + fabs(f1) < 1e-11)
			break;
		if (look(sc, px[0] + e, px[1], &lu1) || look(sc, px[0] - e, px[1], &lu0) ||
		    look(sc, px[0], px[1] + e, &lv1) || look(sc, px[0], px[1] - e, &lv0) ||
		    !lu1.on_strip || !lu0.on_strip || !lv1.on_strip || !lv0.on_strip)
			return -1;
		ja = (lu1.t - lu0.t) / (2 * e);
		jb = (lv1.t - lv0.t) / (2 * e);
		jc = (lu1.h - lu0.h) / (2 * e);
		jd = (lv1.h - lv0.h) / (2 * e);
		det = ja * jd - jb * jc;
		if (!(fabs(det) > 1e-300) || !isfinite(det))
			return -1;
		su = (jd * f0 - jb * f1) / det;
		sv = (ja * f1 - jc * f0) / det;
		n = hypot(su, sv);
		if (n > 10.0) {
			su *= 10.0 / n;
			sv *= 10.0 / n;
		}
		px[0] -= su;
		px[1] -= sv;
		if (!isfinite(px[0]) || !isfinite(px[1]))
			return -1;
	}
	if (it == 50)
		return -1;
	sp = sc->cb * tm - sc->sb * zi;
	z = sc->sb * tm + sc->cb * zi;
	az = sc->seam_az + M_PI + sp / sc->R;
	ps[0] = sc->R * cos(az);
	ps[1] = sc->R * sin(az);
	ps[2] = z;
	mul3(sc->rt, ps, pr);
	return 0;
}

/* Distance (px) from the nearest bar or cable edge; +inf without them. */
static double bar_margin(const struct scene *sc, const double px[2])
{
	double mg = INFINITY;
	int k;

	for (k = 0; k < sc->nbars; k++) {
		const double *b = sc->bar[k];

		mg = fmin(mg, fabs(b[0] * px[0] + b[1] * px[1] - b[2]) - b[3]);
	}
	return mg;
}

static int count_visible(const struct catacal_model *m, const struct catacal_pattern *p,
                         const struct catacal_render_options *o, const struct scene *sc,
                         struct catacal_truth_point *pts)
{
	const double margin = 2.0;
	int i, j, k, nvis = 0;

	for (j = 0; j < p->vertical_lines; j++)
		for (i = 0; i < p->horizontal_lines; i++) {
			struct catacal_truth_point *t = &pts[j * p->horizontal_lines + i];
			double du, dv, r, th, mg, mdisc, mrim;
			int vis;

			t->line = j;
			t->circle = i;
			catacal_pattern_point(p, j, i, t->pw);
			memcpy(t->pr, t->pw, sizeof t->pr);
			t->visible = 0;
			t->margin = -1.0;
			if (sc->general ? solve_crossing(sc, j, i, t->pw, t->px, t->pr)
			                : catacal_pattern_project(m, &sc->wall, t->pw, t->px) != CATACAL_OK) {
				t->px[0] = t->px[1] = 0.0;
				continue;
			}
			du = t->px[0] - m->u0;
			dv = (t->px[1] - m->v0) / m->aspect;
			r = sqrt(du * du + dv * dv);
			if (sc->general) {
				struct look lk;
				struct footprint2 fp;

				look(sc, t->px[0], t->px[1], &lk);
				pixel_footprint2(sc, t->px[0], t->px[1], &fp);
				mdisc = fp.disc > 0 ? lk.discc / fp.disc : isfinite(lk.discc) ? 0.0 : INFINITY;
				mrim = fp.rim > 0 ? -lk.rimc / fp.rim : 0.0;
			} else {
				mdisc = r - sc->disc;
				mrim = sc->rim - r;
			}
			mg = fmin(fmin(t->px[0], o->width - 1 - t->px[0]),
			          fmin(t->px[1], o->height - 1 - t->px[1]));
			mg = fmin(mg, fmin(mdisc, mrim));
			th = atan2(dv, du);
			for (k = 0; k < o->occluders; k++)
				mg = fmin(mg, (fabs(wrap(th - sc->occ_az[k])) - sc->occ_half[k]) * r);
			mg = fmin(mg, bar_margin(sc, t->px));
			if (sc->general) {
				vis = mg >= margin;
			} else {
				/* the closed form's rule, as it always was */
				vis = t->px[0] >= margin && t->px[0] <= o->width - 1 - margin &&
				      t->px[1] >= margin && t->px[1] <= o->height - 1 - margin &&
				      r > sc->disc + margin && r < sc->rim - margin;
				for (k = 0; vis && k < o->occluders; k++)
					if (fabs(wrap(th - sc->occ_az[k])) <= sc->occ_half[k] + margin / r)
						vis = 0;
				vis = vis && bar_margin(sc, t->px) >= margin;
			}
			t->margin = mg;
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
	t->render = *o;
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

int catacal_render_ray(const struct catacal_model *m, const struct catacal_pattern *p,
                       const struct catacal_render_options *o, double u, double v,
                       double origin[3], double dir[3], struct catacal_diag *diag)
{
	struct scene sc;
	struct look lk;
	int rc;

	if (!origin || !dir)
		return catacal_diag_set(diag, CATACAL_E_INVAL, "render: no output ray");
	rc = scene_init(&sc, m, p, o, diag);
	if (rc)
		return rc;
	if (!isfinite(u) || !isfinite(v) || look(&sc, u, v, &lk))
		return catacal_diag_set(diag, CATACAL_E_RENDER_SCENE,
		                        "render: pixel (%g, %g) sees no mirror", u, v);
	memcpy(origin, lk.o, sizeof lk.o);
	memcpy(dir, lk.d, sizeof lk.d);
	return CATACAL_OK;
}

/* ---- a planar checkerboard seen in the mirror (issue 17) -------------------------------- */

void catacal_render_board_default(struct catacal_render_board *b, int cols, int rows,
                                  double square_mm)
{
	if (!b)
		return;
	memset(b, 0, sizeof *b);
	b->cols = cols;
	b->rows = rows;
	b->square_mm = square_mm;
	b->margin_squares = 0.5;
	b->centre[0] = 300.0;
	b->centre[2] = -100.0;
	b->white = -1.0;
	b->black = -1.0;
}

/* The board's axes in R_w: a along i, c along j, n its normal (towards F before the tilts). */
static int board_axes(const struct catacal_model *m, const struct catacal_render_board *b,
                      double a[3], double c[3], double n[3])
{
	double f[3] = {m->dx, m->dy, m->dz}, r[9], t[3], len;
	int k;

	for (k = 0; k < 3; k++)
		n[k] = f[k] - b->centre[k];
	len = sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
	if (!(len > 1e-6))
		return -1;
	for (k = 0; k < 3; k++)
		n[k] /= len;
	/* a horizontal in-plane axis, c = n x a */
	a[0] = -n[1];
	a[1] = n[0];
	a[2] = 0.0;
	len = hypot(a[0], a[1]);
	if (len < 1e-9) {
		a[0] = 1.0;
		a[1] = 0.0;
	} else {
		a[0] /= len;
		a[1] /= len;
	}
	c[0] = n[1] * a[2] - n[2] * a[1];
	c[1] = n[2] * a[0] - n[0] * a[2];
	c[2] = n[0] * a[1] - n[1] * a[0];
	/* roll about n, then the tilts about the board's own axes */
	rot_axis(n, b->roll, r);
	mul3(r, a, t);
	memcpy(a, t, sizeof t);
	mul3(r, c, t);
	memcpy(c, t, sizeof t);
	rot_axis(a, b->tilt[0], r);
	mul3(r, c, t);
	memcpy(c, t, sizeof t);
	mul3(r, n, t);
	memcpy(n, t, sizeof t);
	rot_axis(c, b->tilt[1], r);
	mul3(r, a, t);
	memcpy(a, t, sizeof t);
	mul3(r, n, t);
	memcpy(n, t, sizeof t);
	return 0;
}

int catacal_render_board_point(const struct catacal_model *m, const struct catacal_render_board *b,
                               double x, double y, double pw[3])
{
	double a[3], c[3], n[3];
	double xc = 0.5 * (b->cols - 1) * b->square_mm, yc = 0.5 * (b->rows - 1) * b->square_mm;
	int k;

	if (!m || !b || !pw || board_axes(m, b, a, c, n))
		return CATACAL_E_INVAL;
	for (k = 0; k < 3; k++)
		pw[k] = b->centre[k] + (x - xc) * a[k] + (y - yc) * c[k];
	return CATACAL_OK;
}

static int board_check(const struct catacal_model *m, const struct catacal_render_board *b,
                       struct catacal_diag *diag)
{
	double a[3], c[3], n[3];

	if (!b)
		return catacal_diag_set(diag, CATACAL_E_INVAL, "render: no board");
	if (b->cols < 2 || b->cols > CATACAL_CORNERS_MAX_SIDE || b->rows < 2 ||
	    b->rows > CATACAL_CORNERS_MAX_SIDE || !(b->square_mm > 0.0 && b->square_mm < 1e4) ||
	    !(b->margin_squares >= 0.0 && b->margin_squares <= 5.0) || !isfinite(b->centre[0]) ||
	    !isfinite(b->centre[1]) || !isfinite(b->centre[2]) || !(fabs(b->roll) <= 10.0) ||
	    !(fabs(b->tilt[0]) <= 1.3) || !(fabs(b->tilt[1]) <= 1.3) || !(b->white <= 255.0) ||
	    !(b->black <= 255.0))
		return catacal_diag_set(diag, CATACAL_E_RENDER,
		                        "render: board out of range: %dx%d inner corners (2 .. %d), "
		                        "square %g mm (> 0), margin %g squares (0 .. 5), tilts %g, %g "
		                        "rad (|t| <= 1.3), roll %g rad, levels <= 255, a finite centre",
		                        b->cols, b->rows, CATACAL_CORNERS_MAX_SIDE, b->square_mm,
		                        b->margin_squares, b->tilt[0], b->tilt[1], b->roll);
	if (board_axes(m, b, a, c, n))
		return catacal_diag_set(diag, CATACAL_E_RENDER_SCENE,
		                        "render: the board's centre is at the mirror's focus");
	return CATACAL_OK;
}

int catacal_render_board(const struct catacal_model *m, const struct catacal_render_board *b,
                         const struct catacal_render_options *o, struct catacal_image *img,
                         struct catacal_corner_view *truth, struct catacal_diag *diag)
{
	double a[3], c[3], n[3], f[3], rim, disc, white, black, sq, xc, yc;
	const int S = o ? o->supersample : 1;
	struct catacal_rng rng;
	float *buf = NULL;
	int rc, x, y, i, j, nt = 0, box[4];
	size_t px;

	catacal_diag_clear(diag);
	if (img)
		memset(img, 0, sizeof *img);
	if (truth) {
		truth->n = 0;
		truth->corners = NULL;
	}
	if (!m || !o || (!img && !truth))
		return catacal_diag_set(diag, CATACAL_E_INVAL, "render: no model, options or output");
	rc = catacal_model_check(m);
	if (rc)
		return catacal_diag_set(diag, rc, "render: invalid model: %s", catacal_strerror(rc));
	rc = catacal_render_options_check(o, diag);
	if (rc)
		return rc;
	rc = board_check(m, b, diag);
	if (rc)
		return rc;
	board_axes(m, b, a, c, n);
	f[0] = m->dx;
	f[1] = m->dy;
	f[2] = m->dz;
	sq = b->square_mm;
	xc = 0.5 * (b->cols - 1) * sq;
	yc = 0.5 * (b->rows - 1) * sq;
	rim = o->rim_radius_px > 0 ? o->rim_radius_px : 0.98 * catacal_model_asymptote_radius(m);
	disc = o->disc_radius_px > 0 ? o->disc_radius_px : 0.104 * m->alpha;
	white = b->white >= 0 ? b->white : o->paper;
	black = b->black >= 0 ? b->black : o->ink;
	if (truth) {
		truth->corners = calloc((size_t)(b->cols * b->rows), sizeof *truth->corners);
		if (!truth->corners)
			return catacal_diag_set(diag, CATACAL_E_NOMEM, "render: out of memory");
		for (j = 0; j < b->rows; j++)
			for (i = 0; i < b->cols; i++) {
				double pw[3], uv[2], du, dv;
				int k;

				for (k = 0; k < 3; k++)
					pw[k] = b->centre[k] + (i * sq - xc) * a[k] + (j * sq - yc) * c[k];
				if (catacal_model_project(m, pw, uv) != CATACAL_OK)
					continue;
				du = uv[0] - m->u0;
				dv = (uv[1] - m->v0) / m->aspect;
				/* seen: 3 px or more inside the image, the rim and outside the disc (a
				 * corner half under the disc is not a corner any more) */
				if (!(uv[0] >= 3.0 && uv[0] <= o->width - 4.0 && uv[1] >= 3.0 &&
				      uv[1] <= o->height - 4.0) ||
				    hypot(du, dv) >= rim - 3.0 || hypot(du, dv) <= disc + 3.0)
					continue;
				truth->corners[nt].i = i;
				truth->corners[nt].j = j;
				truth->corners[nt].u = uv[0];
				truth->corners[nt].v = uv[1];
				truth->corners[nt].sigma = 0.0;
				nt++;
			}
		truth->n = nt;
		if (nt == 0) {
			free(truth->corners);
			truth->corners = NULL;
			return catacal_diag_set(diag, CATACAL_E_RENDER_SCENE,
			                        "render: no corner of the board is seen in the mirror");
		}
	}
	if (!img)
		return CATACAL_OK;
	buf = malloc((size_t)o->width * (size_t)o->height * sizeof *buf);
	if (!buf)
		goto nomem;
	/* the board's image is inside the box of its outline's projections (pixels outside it
	 * are traced only when part of the outline does not project) */
	{
		double mg = (1.0 + b->margin_squares) * sq, lo[2] = {1e30, 1e30}, hi[2] = {-1e30, -1e30};
		int e, q, all = 1;

		for (e = 0; e < 4 && all; e++)
			for (q = 0; q <= 64 && all; q++) {
				double t = q / 64.0, bx, by, pw[3], uv[2];
				int k;

				bx = e < 2 ? -mg + t * ((b->cols - 1) * sq + 2 * mg) : (e == 2 ? -mg : (b->cols - 1) * sq + mg);
				by = e >= 2 ? -mg + t * ((b->rows - 1) * sq + 2 * mg) : (e == 0 ? -mg : (b->rows - 1) * sq + mg);
				for (k = 0; k < 3; k++)
					pw[k] = b->centre[k] + (bx - xc) * a[k] + (by - yc) * c[k];
				if (catacal_model_project(m, pw, uv) != CATACAL_OK) {
					all = 0;
					break;
				}
				for (k = 0; k < 2; k++) {
					lo[k] = uv[k] < lo[k] ? uv[k] : lo[k];
					hi[k] = uv[k] > hi[k] ? uv[k] : hi[k];
				}
			}
		/* the outline of a board seen whole bounds its image; the margin of 3 px covers the
		 * bending of the outline between the 65 points of a side */
		box[0] = all ? (int)floor(lo[0]) - 3 : 0;
		box[1] = all ? (int)floor(lo[1]) - 3 : 0;
		box[2] = all ? (int)ceil(hi[0]) + 3 : o->width - 1;
		box[3] = all ? (int)ceil(hi[1]) + 3 : o->height - 1;
	}
	for (y = 0; y < o->height; y++)
		for (x = 0; x < o->width; x++) {
			double acc = 0.0;
			int sx, sy, inbox = x >= box[0] && x <= box[2] && y >= box[1] && y <= box[3];

			for (sy = 0; sy < S; sy++)
				for (sx = 0; sx < S; sx++) {
					double u = x - 0.5 + (sx + 0.5) / S, v = y - 0.5 + (sy + 0.5) / S;
					double du = u - m->u0, dv = (v - m->v0) / m->aspect, r = hypot(du, dv);
					double ray[3], den, t, p[3], bx, by, val = o->background;
					int k;

					if (r >= rim) {
						acc += o->mount;
						continue;
					}
					if (r <= disc) {
						acc += o->disc;
						continue;
					}
					if (inbox && catacal_model_backproject_world(m, u, v, ray) == CATACAL_OK &&
					    fabs(den = ray[0] * n[0] + ray[1] * n[1] + ray[2] * n[2]) > 1e-12 &&
					    (t = ((b->centre[0] - f[0]) * n[0] + (b->centre[1] - f[1]) * n[1] +
					          (b->centre[2] - f[2]) * n[2]) / den) > 0.0) {
						double mg = (1.0 + b->margin_squares) * sq;

						for (k = 0; k < 3; k++)
							p[k] = f[k] + t * ray[k] - b->centre[k];
						bx = p[0] * a[0] + p[1] * a[1] + p[2] * a[2] + xc;
						by = p[0] * c[0] + p[1] * c[1] + p[2] * c[2] + yc;
						if (bx >= -mg && by >= -mg && bx <= (b->cols - 1) * sq + mg &&
						    by <= (b->rows - 1) * sq + mg) {
							int ci = (int)floor(bx / sq) + 1, cj = (int)floor(by / sq) + 1;

							if (ci < 0 || cj < 0 || ci > b->cols || cj > b->rows)
								val = white; /* the margin */
							else
								val = ((ci + cj) & 1) ? white : black;
						}
					}
					acc += val;
				}
			buf[(size_t)y * o->width + x] = (float)(o->gain * acc / (S * S) + o->offset);
		}
	if (blur(buf, o->width, o->height, o->blur_sigma_px))
		goto nomem;
	rc = catacal_image_alloc(img, CATACAL_PIXFMT_GREY8, o->width, o->height);
	if (rc) {
		free(buf);
		if (truth) {
			free(truth->corners);
			truth->corners = NULL;
			truth->n = 0;
		}
		return catacal_diag_set(diag, rc, "render: cannot allocate %dx%d", o->width, o->height);
	}
	catacal_rng_seed(&rng, o->seed);
	for (px = 0; px < (size_t)o->width * (size_t)o->height; px++) {
		double val = buf[px];

		if (o->noise_sigma > 0.0)
			val += o->noise_sigma * catacal_rng_normal(&rng);
		if (o->salt_pepper > 0.0 && catacal_rng_uniform(&rng) < o->salt_pepper)
			val = catacal_rng_uniform(&rng) < 0.5 ? 0.0 : 255.0;
		img->data[(px / (size_t)o->width) * (size_t)img->stride + px % (size_t)o->width] =
		        quantise(val);
	}
	free(buf);
	rc = jpeg_round_trip(o, img, diag);
	if (rc && truth) {
		free(truth->corners);
		truth->corners = NULL;
		truth->n = 0;
	}
	return rc;
nomem:
	free(buf);
	if (truth) {
		free(truth->corners);
		truth->corners = NULL;
		truth->n = 0;
	}
	return catacal_diag_set(diag, CATACAL_E_NOMEM, "render: out of memory");
}
