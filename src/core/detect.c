/*
 * The pattern detector: the paper's section 4 (Comby et al. 2005), stage by stage, as
 * DESIGN.md 4 states it. Where this code departs from the paper, the comment at the stage
 * says so and why.
 *
 * Samples. The fits do not use thresholded pixels (the paper keeps "the darkest pixels"
 * of a zone and fits them): across the zone, at every step along the line or circle, a
 * short profile is sampled (bilinear, 0.5 px apart), its darkest sample is located, and
 * the sample is the darkness-weighted centroid of the dark ridge around it (darkness above
 * the local paper level, which is read on both flanks). A profile is kept only when the
 * ridge is darker than its flanks by min_contrast and the flanks agree: that rejects the
 * line/circle crossings (the whole profile is dark there), the occluders and the
 * background beyond the pattern, which the paper left to the robust fit alone. The
 * centroid of a blurred, symmetric ridge is its centre line, to a small fraction of a
 * pixel, where a set of thresholded pixels is not.
 */
#include "catacal/detect.h"

#include <string.h>

#include "cmath.h"
#include "detect_internal.h"
#include "linalg.h"

#define TWO_PI (2.0 * CC_PI)

/* Profile geometry, px: samples 0.5 px apart; around a ridge a blur margin of
 * PROF_MARGIN_SIGMAS blur sigmas (at least PROF_MARGIN_MIN), then flanks of PROF_BASE that
 * give the local paper level. */
#define PROF_DS 1.0
#define PROF_MARGIN_SIGMAS 2.2
#define PROF_MARGIN_MIN 1.0
#define PROF_BASE 1.0
#define PROF_MAX 512

/* ---- small helpers ------------------------------------------------------------------ */

/*
 * atan2 into [0, 2 pi), |error| < 3e-7 rad, with one division: the angular accumulator
 * calls it once per pixel. atan z on [0, 1] is an odd polynomial of degree 13, fitted by
 * least squares at 4000 Chebyshev nodes (coefficients computed for catacal).
 */
static double fast_atan2(double y, double x)
{
	double ax = cc_fabs(x), ay = cc_fabs(y), z, z2, a;
	int swap = ay > ax;

	if (ax == 0.0 && ay == 0.0)
		return 0.0;
	z = swap ? ax / ay : ay / ax; /* [0, 1] */
	z2 = z * z;
	a = z * (0.99999663429407926 +
	         z2 * (-0.33318301433094605 +
	               z2 * (0.19813199511692223 +
	                     z2 * (-0.1324746748331932 +
	                           z2 * (0.079810165852111384 +
	                                 z2 * (-0.033725014574595744 + z2 * 0.0068423127161035269))))));
	if (swap)
		a = 0.5 * CC_PI - a;
	if (x < 0.0)
		a = CC_PI - a;
	if (y < 0.0)
		a = TWO_PI - a;
	return a >= TWO_PI ? 0.0 : a;
}

/* Natural logarithm of x > 0 (normal numbers), |error| < 1e-9. */
static double fast_ln(double x)
{
	union {
		double d;
		uint64_t u;
	} b;
	double s, s2;
	int e;

	b.d = x;
	e = (int)((b.u >> 52) & 0x7ff) - 1023;
	b.u = (b.u & 0x000fffffffffffffULL) | 0x3ff0000000000000ULL; /* mantissa in [1, 2) */
	if (b.d > 1.4142135623730951) {
		b.d *= 0.5;
		e++;
	}
	s = (b.d - 1.0) / (b.d + 1.0); /* |s| <= 0.172 */
	s2 = s * s;
	return (double)e * 0.6931471805599453 +
	       2.0 * s * (1.0 + s2 * (1.0 / 3.0 + s2 * (0.2 + s2 * (1.0 / 7.0 + s2 * (1.0 / 9.0)))));
}

static double wrap_angle(double a)
{
	a -= TWO_PI * cc_floor(a / TWO_PI);
	return a >= TWO_PI ? 0.0 : a;
}

/* a - b wrapped into [-pi, pi) */
static double angle_diff(double a, double b)
{
	double d = wrap_angle(a - b + CC_PI) - CC_PI;

	return d;
}

static int odd_at_least_3(double x)
{
	int w = (int)(x + 0.5);

	if (w < 3)
		w = 3;
	return w | 1;
}

/* Bilinear gray level at (x, y); the caller guarantees 0 <= x < w - 1, 0 <= y < h - 1. */
static float bilinear(const struct catacal_image *img, double x, double y)
{
	int ix = (int)x, iy = (int)y;
	double fx = x - ix, fy = y - iy;
	const uint8_t *p = img->data + (size_t)iy * (size_t)img->stride + (size_t)ix;
	double top = p[0] + fx * (p[1] - p[0]);
	double bot = p[img->stride] + fx * (p[img->stride + 1] - p[img->stride]);

	return (float)(top + fy * (bot - top));
}

static int inside(const struct catacal_image *img, double x, double y)
{
	return x >= 0.0 && y >= 0.0 && x < (double)(img->width - 1) &&
	       y < (double)(img->height - 1);
}

/* Sample n points p + (t0 + k ds) u; 0 if any falls outside the image. */
static int profile(const struct catacal_image *img, double px, double py, double ux, double uy,
                   double t0, double ds, int n, float *out)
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

/* A dark ridge across a profile. */
struct ridge {
	double pos;      /* centre, in the profile's t units (px) */
	double contrast; /* paper level minus the darkest sample, gray levels */
	double width;    /* px below half contrast */
};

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
static int ridge_find(const float *g, int n, double t0, double ds, int klo, int khi,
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

/* ---- workspace ---------------------------------------------------------------------- */

struct ws {
	uint8_t *lut;        /* 256: gray level -> membership of "dark", 0 .. 255 */
	uint16_t *grid;      /* gw x gh chamfer distances (disc search) */
	int gw, gh, gf;      /* grid size and the pixels per grid cell side */
	double *ang_vote;    /* CATACAL_DETECT_MAX_ANGULAR_CELLS */
	float *ang_trend, *ang_resid;
	double *rad_vote, *rad_norm; /* CATACAL_DETECT_MAX_RADIAL_CELLS */
	float *rad_trend, *rad_resid;
	float *scratch;      /* median window and fit scratch: scap floats */
	float *sxy;          /* samples: 2 * scap floats */
	float *saux;         /* per sample: the step coordinate (radius or azimuth) */
	float *swid;         /* per sample: the ridge's width below half contrast, px */
	uint8_t *skeep;      /* scap flags */
	int scap;
};

static int grid_factor(int width, int height)
{
	int f = 1;

	while ((size_t)((width + f - 1) / f) * (size_t)((height + f - 1) / f) >
	       CATACAL_DETECT_MAX_GRID_CELLS)
		f++;
	return f;
}

static int sample_capacity(int width, int height)
{
	double diag = cc_sqrt((double)width * width + (double)height * height);

	/* a circle's arcs inside the image are shorter than its perimeter 2 (w + h); one sample
	 * per px of arc, plus one per px along a line (< the diagonal) */
	return 2 * (width + height) + (int)(2.0 * diag) + 64;
}

static size_t align16(size_t x)
{
	return (x + 15u) & ~(size_t)15u;
}

/* Byte offsets of every array; returns the total. */
static size_t ws_layout(int width, int height, uint8_t *base, struct ws *w)
{
	int gf = grid_factor(width, height), gw = (width + gf - 1) / gf, gh = (height + gf - 1) / gf;
	int scap = sample_capacity(width, height), smax = scap;
	size_t off = 0;

	if (smax < 2 * CATACAL_DETECT_MAX_RADIAL_CELLS)
		smax = 2 * CATACAL_DETECT_MAX_RADIAL_CELLS;
	if (smax < 2 * CATACAL_DETECT_MAX_ANGULAR_CELLS)
		smax = 2 * CATACAL_DETECT_MAX_ANGULAR_CELLS;
#define PLACE(field, type, count)                                                          \
	do {                                                                               \
		off = align16(off);                                                        \
		if (w)                                                                     \
			w->field = (type *)(void *)(base + off);                           \
		off += sizeof(type) * (size_t)(count);                                     \
	} while (0)
	PLACE(ang_vote, double, CATACAL_DETECT_MAX_ANGULAR_CELLS);
	PLACE(rad_vote, double, CATACAL_DETECT_MAX_RADIAL_CELLS);
	PLACE(rad_norm, double, CATACAL_DETECT_MAX_RADIAL_CELLS);
	PLACE(ang_trend, float, CATACAL_DETECT_MAX_ANGULAR_CELLS);
	PLACE(ang_resid, float, CATACAL_DETECT_MAX_ANGULAR_CELLS);
	PLACE(rad_trend, float, CATACAL_DETECT_MAX_RADIAL_CELLS);
	PLACE(rad_resid, float, CATACAL_DETECT_MAX_RADIAL_CELLS);
	PLACE(scratch, float, smax);
	PLACE(sxy, float, 2 * scap);
	PLACE(saux, float, scap);
	PLACE(swid, float, scap);
	PLACE(grid, uint16_t, (size_t)gw * (size_t)gh);
	PLACE(skeep, uint8_t, scap);
	PLACE(lut, uint8_t, 256);
#undef PLACE
	if (w) {
		w->gw = gw;
		w->gh = gh;
		w->gf = gf;
		w->scap = scap;
	}
	return align16(off) + 16; /* + 16: room to align the base */
}

size_t catacal_detect_workspace_bytes(int width, int height)
{
	if (width < 8 || height < 8 || width > CATACAL_IMAGE_MAX_DIM ||
	    height > CATACAL_IMAGE_MAX_DIM)
		return 0;
	return ws_layout(width, height, NULL, NULL);
}

static int ws_get(const struct catacal_image *img, void *ws, size_t bytes, struct ws *w)
{
	uint8_t *base;
	size_t need = catacal_detect_workspace_bytes(img->width, img->height);

	if (!ws || need == 0 || bytes < need)
		return CATACAL_E_DETECT_WORKSPACE;
	base = (uint8_t *)ws;
	base += (16u - ((uintptr_t)base & 15u)) & 15u;
	ws_layout(img->width, img->height, base, w);
	return CATACAL_OK;
}

/* ---- parameters, result ------------------------------------------------------------- */

void catacal_detect_params_default(struct catacal_detect_params *p)
{
	p->angular_cells = 1024;
	p->radial_step = 0.004;
	p->angular_trend = 0.5;
	p->radial_trend = 0.3;
	p->mode_min_height = 0.25;
	p->centre_search = 0.6;
	p->disc_min_radius_px = 6.0;
	p->talwar_cutoff = 3.0;
	p->sector = 0.8;
	p->min_contrast = 0.12;
	p->min_lines = 3;
	p->min_circles = 2;
	p->border_px = 2.0;
	p->aspect = 1.0;
	p->correct_band = 1;
	p->clock = NULL;
	p->clock_user = NULL;
	p->debug = NULL;
	p->debug_user = NULL;
}

static int in(double v, double lo, double hi)
{
	return cc_isfinite(v) && v >= lo && v <= hi;
}

int catacal_detect_params_check(const struct catacal_detect_params *p)
{
	if (!p)
		return CATACAL_E_INVAL;
	if (p->angular_cells < 64 || p->angular_cells > CATACAL_DETECT_MAX_ANGULAR_CELLS ||
	    !in(p->radial_step, 0.0005, 0.05) || !in(p->angular_trend, 0.1, 0.9) ||
	    !in(p->radial_trend, 0.05, 1.0) || !in(p->mode_min_height, 0.01, 1.0) ||
	    !in(p->centre_search, 0.05, 1.5) || !in(p->disc_min_radius_px, 2.0, 1e6) ||
	    !in(p->talwar_cutoff, 1.5, 10.0) || !in(p->sector, 0.1, 1.0) ||
	    !in(p->min_contrast, 0.01, 1.0) || p->min_lines < 3 ||
	    p->min_lines > CATACAL_DETECT_MAX_LINES || p->min_circles < 1 ||
	    p->min_circles > CATACAL_DETECT_MAX_CIRCLES || !in(p->border_px, 0.0, 1e6) ||
	    !in(p->aspect, 0.5, 2.0) || (p->correct_band != 0 && p->correct_band != 1))
		return CATACAL_E_INVAL;
	return CATACAL_OK;
}

const char *catacal_detect_stage_name(int stage)
{
	switch (stage) {
	case CATACAL_DETECT_STAGE_CLASSIFY: return "classify";
	case CATACAL_DETECT_STAGE_DISC: return "disc";
	case CATACAL_DETECT_STAGE_ANGULAR: return "angular";
	case CATACAL_DETECT_STAGE_LINES: return "lines";
	case CATACAL_DETECT_STAGE_CENTRE: return "centre";
	case CATACAL_DETECT_STAGE_RADIAL: return "radial";
	case CATACAL_DETECT_STAGE_ELLIPSES: return "ellipses";
	case CATACAL_DETECT_STAGE_INTERSECT: return "intersect";
	case CATACAL_DETECT_STAGE_MATCH: return "match";
	case CATACAL_DETECT_STAGE_NONE: return "none";
	default: return "unknown";
	}
}

void catacal_detect_result_init(struct catacal_detect_result *r, const struct catacal_image *img,
                                const struct catacal_pattern *pattern)
{
	int k;

	if (!r)
		return;
	memset(r, 0, sizeof *r);
	r->status = CATACAL_OK;
	r->failed_stage = CATACAL_DETECT_STAGE_NONE;
	r->detail = "";
	r->found = -1;
	r->expected = -1;
	if (img) {
		r->width = img->width;
		r->height = img->height;
	}
	if (pattern) {
		r->lines_expected = pattern->vertical_lines;
		r->circles_expected = pattern->horizontal_lines;
	}
	for (k = 0; k < CATACAL_DETECT_MAX_LINES; k++)
		r->lines[k].index = -1;
	for (k = 0; k < CATACAL_DETECT_MAX_CIRCLES; k++)
		r->circles[k].index = -1;
}

static int fail(struct catacal_detect_result *r, int stage, int code, const char *detail,
                int found, int expected)
{
	r->status = code;
	r->failed_stage = stage;
	r->detail = detail;
	r->found = found;
	r->expected = expected;
	return code;
}

/* Common argument checks of every stage; fills *w. */
static int stage_begin(const struct catacal_image *img, const struct catacal_pattern *pat,
                       const struct catacal_detect_params *p, void *ws, size_t bytes,
                       struct catacal_detect_result *r, struct ws *w, int stage)
{
	int rc;

	if (!img || !pat || !p || !r)
		return CATACAL_E_INVAL;
	rc = catacal_image_check(img);
	if (rc)
		return fail(r, stage, rc, "invalid image view", -1, -1);
	if (img->format != CATACAL_PIXFMT_GREY8)
		return fail(r, stage, CATACAL_E_IMAGE_FORMAT, "the detector needs a GREY8 image", -1,
		            -1);
	rc = catacal_pattern_check(pat);
	if (rc)
		return fail(r, stage, rc, "invalid pattern", -1, -1);
	rc = catacal_detect_params_check(p);
	if (rc)
		return fail(r, stage, rc, "invalid detection parameters", -1, -1);
	rc = ws_get(img, ws, bytes, w);
	if (rc)
		return fail(r, stage, rc, "workspace smaller than catacal_detect_workspace_bytes()",
		            (int)(bytes > 0x7fffffff ? 0x7fffffff : bytes),
		            (int)catacal_detect_workspace_bytes(img->width, img->height));
	r->width = img->width;
	r->height = img->height;
	return CATACAL_OK;
}

static void debug_acc(const struct catacal_detect_params *p, int stage,
                      const struct catacal_image *img, const struct catacal_detect_result *r,
                      int cells, double origin, double step, const double *value,
                      const float *trend, const float *resid)
{
	struct catacal_detect_debug d = {0};

	if (!p->debug)
		return;
	d.stage = stage;
	d.result = r;
	d.image = img;
	d.cells = cells;
	d.origin = origin;
	d.step = step;
	d.value = value;
	d.trend = trend;
	d.residual = resid;
	d.item = -1;
	p->debug(p->debug_user, &d);
}

static void debug_fit(const struct catacal_detect_params *p, int stage,
                      const struct catacal_image *img, const struct catacal_detect_result *r,
                      int item, int n, const float *xy, const uint8_t *keep)
{
	struct catacal_detect_debug d = {0};

	if (!p->debug)
		return;
	d.stage = stage;
	d.result = r;
	d.image = img;
	d.cells = 0;
	d.item = item;
	d.nsamples = n;
	d.sample_uv = xy;
	d.inlier = keep;
	p->debug(p->debug_user, &d);
}

/* ---- 1. fuzzy classification -------------------------------------------------------- */

/*
 * The paper gives dark (its lines) the value 1 and white 0, "which amounts to inverting the
 * gray levels". We do the same through a table built from the histogram: membership 1 at
 * or below the dark level (2nd percentile), 0 at or above the paper level less three noise
 * sigmas (the 98th percentile is the brightest paper), linear between. Pixels of clean
 * paper then vote nothing, which also spares the accumulators most of the work.
 */
int catacal_detect_classify(const struct catacal_image *img, const struct catacal_pattern *pat,
                            const struct catacal_detect_params *p, void *ws, size_t bytes,
                            struct catacal_detect_result *r)
{
	uint32_t hist[256], dh[256];
	struct ws w;
	uint64_t n = 0, nd = 0, acc;
	int rc, x, y, g, dark = 0, bright = 255;
	double sigma, white, med;

	rc = stage_begin(img, pat, p, ws, bytes, r, &w, CATACAL_DETECT_STAGE_CLASSIFY);
	if (rc)
		return rc;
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
		w.lut[g] = (uint8_t)(255.0 * mu + 0.5);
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
	/* first crossing of a quarter of the way to white, then the half-way crossing between
	 * the disc and what lies just outside it (paper, or the gray background below the
	 * printed band, which rings the disc when k is small) */
	level = inner + 0.25 * (r->bright_level - inner);
	for (k = 0; k < DISC_RAYS; k++) {
		double a = TWO_PI * k / DISC_RAYS, ux = cos(a), uy = sin(a), prev = inner, t, g = inner;

		er[k] = -1.0;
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
			catacal_la_accumulate(ata, atb, row, row[0] * row[0] + row[1] * row[1], 1.0,
			                      3);
			m++;
		}
		if (m < DISC_RAYS / 3 || catacal_la_cholesky(ata, 3))
			return -1;
		catacal_la_cholesky_solve(ata, 3, atb);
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

		if (!profile(img, cx, cy, ux, uy, rad - 3.0, 0.25, 25, g))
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

int catacal_detect_disc(const struct catacal_image *img, const struct catacal_pattern *pat,
                        const struct catacal_detect_params *p, void *ws, size_t bytes,
                        struct catacal_detect_result *r)
{
	struct ws w;
	int rc, gx, gy, cand, f;
	double thr, icx, icy, search, tried[16][3];
	int ntried = 0;

	rc = stage_begin(img, pat, p, ws, bytes, r, &w, CATACAL_DETECT_STAGE_DISC);
	if (rc)
		return rc;
	f = w.gf;
	thr = r->dark_level + 0.5 * (r->bright_level - r->dark_level);
	/* coarse grid: a cell is dark if the mean of its f x f block is below the midpoint
	 * (block sums in the float scratch: exact, gw <= its length) */
	for (gy = 0; gy < w.gh; gy++) {
		int y0 = gy * f, y1 = y0 + f < img->height ? y0 + f : img->height, x, y;
		float *sum = w.scratch;

		for (gx = 0; gx < w.gw; gx++)
			sum[gx] = 0.0f;
		for (y = y0; y < y1; y++) {
			const uint8_t *row = img->data + (size_t)y * (size_t)img->stride;

			for (x = 0; x < img->width; x++)
				sum[x / f] += (float)row[x];
		}
		for (gx = 0; gx < w.gw; gx++) {
			int cw = (gx + 1) * f <= img->width ? f : img->width - gx * f;

			w.grid[gy * w.gw + gx] = (double)sum[gx] < thr * cw * (y1 - y0) ? 60000u : 0u;
		}
	}
	chamfer(w.grid, w.gw, w.gh);

	icx = 0.5 * (img->width - 1);
	icy = 0.5 * (img->height - 1);
	search = p->centre_search * 0.5 * (img->width < img->height ? img->width : img->height);
	for (cand = 0; cand < 16; cand++) {
		unsigned best = 0;
		int bx = -1, by = -1, k, nkept;
		double px, py, ox, oy, orad, rguess;

		for (gy = 0; gy < w.gh; gy++) {
			double cy = (gy + 0.5) * f - 0.5 - icy;

			for (gx = 0; gx < w.gw; gx++) {
				double cx = (gx + 0.5) * f - 0.5 - icx;
				unsigned v = w.grid[gy * w.gw + gx];

				if (v <= best || cx * cx + cy * cy > search * search)
					continue;
				for (k = 0; k < ntried; k++) {
					double dx = gx - tried[k][0], dy = gy - tried[k][1];

					if (dx * dx + dy * dy <= tried[k][2] * tried[k][2])
						break;
				}
				if (k < ntried)
					continue;
				best = v;
				bx = gx;
				by = gy;
			}
		}
		rguess = (double)best / 3.0 * f;
		if (bx < 0 || rguess < p->disc_min_radius_px)
			break;
		tried[ntried][0] = bx;
		tried[ntried][1] = by;
		tried[ntried][2] = (double)best / 3.0 + 1.0;
		ntried++;
		if (!grid_round(&w, bx, by, best))
			continue;
		px = (bx + 0.5) * f - 0.5;
		py = (by + 0.5) * f - 0.5;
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
		r->blur_px = disc_blur(img, ox, oy, orad, w.scratch);
		r->count[CATACAL_DETECT_STAGE_DISC] = nkept;
		return CATACAL_OK;
	}
	return fail(r, CATACAL_DETECT_STAGE_DISC, CATACAL_E_DETECT_NO_DISC,
	            "no round dark region of at least disc_min_radius_px near the image centre",
	            ntried, 1);
}

/* Blur margin kept on each side of a ridge, px. */
static double ridge_margin(const struct catacal_detect_result *r)
{
	double m = PROF_MARGIN_SIGMAS * r->blur_px;

	return m > PROF_MARGIN_MIN ? m : PROF_MARGIN_MIN;
}

/* ---- 3. the fuzzy angular accumulator ----------------------------------------------- */

/* Angular width of a printed vertical line seen from the cylinder axis, rad. */
static double line_angular_width(const struct catacal_pattern *pat)
{
	return pat->line_width_mm / (0.5 * pat->diameter_mm);
}

/* Noise level of a residual: 1.4826 MAD over all cells (scratch: cells floats). */
static double resid_sigma(const float *res, int cells, float *scratch)
{
	double med;
	int k;

	for (k = 0; k < cells; k++)
		scratch[k] = res[k];
	med = catacal_detect_median_(scratch, cells);
	for (k = 0; k < cells; k++)
		scratch[k] = (float)cc_fabs(res[k] - med);
	return 1.4826 * catacal_detect_median_(scratch, cells);
}

/* Keep the modes that reach `frac` of the typical (median) height of the strongest `top`. */
static int modes_filter(struct catacal_detect_mode *m, int n, int top, double frac)
{
	double h[CATACAL_DETECT_MAX_CIRCLES + CATACAL_DETECT_MAX_LINES], ref;
	int k, nt = n < top ? n : top, kept = 0;

	if (n == 0)
		return 0;
	for (k = 0; k < nt; k++)
		h[k] = m[k].height; /* modes come by decreasing height */
	ref = h[nt / 2];
	for (k = 0; k < n; k++)
		if (m[k].height >= frac * ref)
			m[kept++] = m[k];
	return kept;
}

int catacal_detect_angular(const struct catacal_image *img, const struct catacal_pattern *pat,
                           const struct catacal_detect_params *p, void *ws, size_t bytes,
                           struct catacal_detect_result *r)
{
	struct catacal_detect_mode modes[CATACAL_DETECT_MAX_LINES];
	struct catacal_detect_acc acc;
	struct ws w;
	int rc, x, y, k, cells = p ? p->angular_cells : 0, nm, window, sep, nv, x0, x1, y0, y1;
	double cx, cy, rin, rin2, rmax, rmax2, step, inv, spacing_cells, sigma, floor_h;

	rc = stage_begin(img, pat, p, ws, bytes, r, &w, CATACAL_DETECT_STAGE_ANGULAR);
	if (rc)
		return rc;
	nv = pat->vertical_lines;
	if (nv > CATACAL_DETECT_MAX_LINES)
		return fail(r, CATACAL_DETECT_STAGE_ANGULAR, CATACAL_E_UNSUPPORTED,
		            "the pattern has more vertical lines than CATACAL_DETECT_MAX_LINES", nv,
		            CATACAL_DETECT_MAX_LINES);
	cx = r->centre_init[0];
	cy = r->centre_init[1];
	step = TWO_PI / cells;
	inv = 1.0 / step;
	catacal_detect_acc_init(&acc, cells, 1, 0.0, step, w.ang_vote, NULL);
	/* skip the disc and its blurred edge; stop at the circle inscribed in the image, so
	 * that every direction has the same extent (the image's corners would otherwise add
	 * broad humps of background) */
	rin = 1.1 * r->disc_radius + 2.0;
	rin2 = rin * rin;
	rmax = cx < cy ? cx : cy;
	if (img->width - 1 - cx < rmax)
		rmax = img->width - 1 - cx;
	if (img->height - 1 - cy < rmax)
		rmax = img->height - 1 - cy;
	if (rmax < 3.0 * rin)
		rmax = 3.0 * rin;
	rmax2 = rmax * rmax;
	y0 = (int)(cy - rmax);
	y1 = (int)(cy + rmax) + 1;
	x0 = (int)(cx - rmax);
	x1 = (int)(cx + rmax) + 1;
	y0 = y0 < 0 ? 0 : y0;
	x0 = x0 < 0 ? 0 : x0;
	y1 = y1 > img->height - 1 ? img->height - 1 : y1;
	x1 = x1 > img->width - 1 ? img->width - 1 : x1;
	for (y = y0; y <= y1; y++) {
		const uint8_t *row = img->data + (size_t)y * (size_t)img->stride;
		double dy = y - cy, dy2 = dy * dy;

		for (x = x0; x <= x1; x++) {
			unsigned mu = w.lut[row[x]];
			double dx, t, f, d2;
			int c0, c1;

			if (!mu)
				continue;
			dx = x - cx;
			d2 = dx * dx + dy2;
			if (d2 < rin2 || d2 > rmax2)
				continue;
			t = fast_atan2(dy, dx) * inv;
			c0 = (int)t;
			f = t - c0;
			if (c0 >= cells)
				c0 -= cells;
			c1 = c0 + 1 == cells ? 0 : c0 + 1;
			w.ang_vote[c0] += (1.0 - f) * mu;
			w.ang_vote[c1] += f * mu;
		}
	}
	for (k = 0; k < cells; k++)
		w.ang_vote[k] *= 1.0 / 255.0;

	/* trend: a running median narrower than the line spacing (the paper's section 5) */
	spacing_cells = cells / (double)nv;
	window = odd_at_least_3(p->angular_trend * spacing_cells);
	if (window > cells)
		window = cells | 1;
	catacal_detect_acc_trend(w.ang_vote, cells, 1, window, 0.5, w.ang_trend, w.ang_resid,
	                         w.scratch);
	/* a mode must stand out of the noise (5 robust sigmas) and reach 5 % of the trend:
	 * lines reach 60 .. 100 % of it on the bundled samples, the ripple of a smooth
	 * accumulator (image corners, rings) far less */
	sigma = resid_sigma(w.ang_resid, cells, w.scratch);
	for (k = 0; k < cells; k++)
		w.scratch[k] = w.ang_trend[k];
	floor_h = 0.05 * catacal_detect_median_(w.scratch, cells);
	sep = (int)(0.5 * spacing_cells);
	nm = catacal_detect_acc_modes(w.ang_resid, cells, 1,
	                              5.0 * sigma > floor_h ? 5.0 * sigma : floor_h, sep, modes,
	                              CATACAL_DETECT_MAX_LINES);
	nm = modes_filter(modes, nm, nv, p->mode_min_height);
	r->nlines = nm;
	for (k = 0; k < nm; k++) {
		struct catacal_detect_line *l = &r->lines[k];

		l->theta_hough = wrap_angle(modes[k].position * step);
		l->strength = modes[k].height;
		l->index = -1;
	}
	r->count[CATACAL_DETECT_STAGE_ANGULAR] = nm;
	debug_acc(p, CATACAL_DETECT_STAGE_ANGULAR, img, r, cells, 0.0, step, w.ang_vote,
	          w.ang_trend, w.ang_resid);
	if (nm < p->min_lines)
		return fail(r, CATACAL_DETECT_STAGE_ANGULAR, CATACAL_E_DETECT_FEW_LINES,
		            "fewer modes in the angular accumulator than min_lines", nm, p->min_lines);
	return CATACAL_OK;
}

/* ---- 4. robust line fits ------------------------------------------------------------ */

/*
 * Walk along p + r u, r = r0 .. until the profile leaves the image, one profile across
 * (along n = (-u_y, u_x)) per px. `e0 + e1 r` is how far off the line may be; its width
 * is r * wang. Samples go to w->sxy (their r to w->saux). Returns the count; *r_stop is
 * where the walk left the image.
 */
static int line_walk(const struct catacal_image *img, const struct catacal_detect_params *p,
                     const struct catacal_detect_result *r, struct ws *w, double px, double py,
                     double ux, double uy, double r0, double step, double e0, double e1,
                     double wang, double sector_half, double *r_stop, int *at_border)
{
	float prof[PROF_MAX];
	double nx = -uy, ny = ux, rr, mc = p->min_contrast * (r->bright_level - r->dark_level),
	       margin = ridge_margin(r), last = -1.0;
	int n = 0;

	if (mc < 4.0 * r->noise_sigma)
		mc = 4.0 * r->noise_sigma;
	*r_stop = r0;
	*at_border = 1;
	for (rr = r0;; rr += step) {
		double e = e0 + e1 * rr, half_w = 0.5 * wang * rr, hmax = sector_half * rr, H, qx, qy;
		int np, klo, khi;
		struct ridge rd;

		H = half_w + e + margin + PROF_BASE + 1.0;
		if (H > hmax)
			H = hmax;
		qx = px + rr * ux;
		qy = py + rr * uy;
		if (!inside(img, qx, qy))
			break;
		/* past the band: nothing for a stretch longer than any circle crossing */
		if (last > 0.0 && rr - last > 40.0 + 0.5 * last) {
			*at_border = 0;
			break;
		}
		*r_stop = rr;
		if (H < half_w + margin + PROF_BASE + 0.5)
			continue; /* too near the centre for a clean profile */
		np = 2 * (int)(H / PROF_DS) + 1;
		if (np > PROF_MAX)
			np = PROF_MAX | 1;
		if (!profile(img, qx, qy, nx, ny, -(np / 2) * PROF_DS, PROF_DS, np, prof))
			break; /* the profile leaves the image: the line reaches the border here */
		klo = np / 2 - (int)((e + half_w) / PROF_DS + 0.5);
		khi = np / 2 + (int)((e + half_w) / PROF_DS + 0.5);
		if (!ridge_find(prof, np, -(np / 2) * PROF_DS, PROF_DS, klo, khi, mc, margin, &rd))
			continue;
		if (n >= w->scap)
			break;
		w->sxy[2 * n] = (float)(qx + rd.pos * nx);
		w->sxy[2 * n + 1] = (float)(qy + rd.pos * ny);
		w->saux[n] = (float)rr;
		w->swid[n] = (float)rd.width;
		last = rr;
		n++;
	}
	return n;
}

/*
 * Median ratio of the measured ridge width to the printed line's image width r * wang,
 * over the inliers where that width is well above the blur (0 if too few): about 1 for a
 * line of the pattern (+-7 % for |Delta_xy| = 2 mm), more for a mast.
 */
static double width_ratio(const struct ws *w, int n, double wang, double blur)
{
	int k, m = 0;

	for (k = 0; k < n; k++) {
		double we = w->saux[k] * wang;

		if (w->skeep[k] && we >= 3.0 && we >= 4.0 * blur)
			w->scratch[m++] = (float)(w->swid[k] / we);
	}
	return m >= 10 ? catacal_detect_median_(w->scratch, m) : 0.0;
}

/* Radius below which 95 % of the inliers lie (samples come by increasing radius). */
static double inlier_far(const struct ws *w, int n)
{
	int k, total = 0, seen = 0;

	for (k = 0; k < n; k++)
		total += w->skeep[k];
	for (k = n - 1; k >= 0; k--)
		if (w->skeep[k] && ++seen > total / 20)
			return w->saux[k];
	return 0.0;
}

/* Outermost radius of the contiguous run of inliers from the inside (gaps up to the
 * crossing of a wide circle are bridged). */
static void inlier_extent(const struct ws *w, int n, double *rmin, double *rmax)
{
	int k;
	double last = -1.0;

	*rmin = -1.0;
	*rmax = -1.0;
	for (k = 0; k < n; k++) {
		double rr = w->saux[k];

		if (!w->skeep[k])
			continue;
		if (last >= 0.0 && rr - last > 12.0 + 0.2 * last)
			break;
		if (*rmin < 0.0)
			*rmin = rr;
		last = rr;
	}
	*rmax = last;
}

static void line_from_fit(struct catacal_detect_line *l, const struct catacal_detect_linefit *f,
                          double cx, double cy, double ux_hint, double uy_hint)
{
	double t;

	l->dir[0] = f->n[1];
	l->dir[1] = -f->n[0];
	if (l->dir[0] * ux_hint + l->dir[1] * uy_hint < 0.0) {
		l->dir[0] = -l->dir[0];
		l->dir[1] = -l->dir[1];
	}
	/* the point of the line nearest to (cx, cy) */
	t = (cx - f->n[0] * f->d) * l->dir[0] + (cy - f->n[1] * f->d) * l->dir[1];
	l->point[0] = f->n[0] * f->d + t * l->dir[0];
	l->point[1] = f->n[1] * f->d + t * l->dir[1];
	l->azimuth = wrap_angle(atan2(l->dir[1], l->dir[0]));
	l->rms_px = f->rms;
	l->inliers = f->inliers;
}

/* Fewest inliers per px of a line's visible length (one sample per px). */
#define LINE_MIN_SEEN 0.33
/* Widest a line may look, relative to its printed width. */
#define LINE_MAX_WIDTH_RATIO 1.25

int catacal_detect_lines(const struct catacal_image *img, const struct catacal_pattern *pat,
                         const struct catacal_detect_params *p, void *ws, size_t bytes,
                         struct catacal_detect_result *r)
{
	struct ws w;
	int rc, k, kept = 0, nv;
	double cx, cy, wang, spacing, sector_half, r0, ends[CATACAL_DETECT_MAX_LINES],
	       far[CATACAL_DETECT_MAX_LINES], stop[CATACAL_DETECT_MAX_LINES];
	int nends = 0;

	rc = stage_begin(img, pat, p, ws, bytes, r, &w, CATACAL_DETECT_STAGE_LINES);
	if (rc)
		return rc;
	nv = pat->vertical_lines;
	cx = r->centre_init[0];
	cy = r->centre_init[1];
	wang = line_angular_width(pat);
	spacing = TWO_PI / nv;
	sector_half = p->sector * 0.5 * spacing;
	r0 = r->disc_radius + 2.0;
	r->lines_rejected = 0;
	for (k = 0; k < r->nlines; k++) {
		struct catacal_detect_line l = r->lines[k];
		struct catacal_detect_linefit init, fit;
		double ux = cos(l.theta_hough), uy = sin(l.theta_hough), rstop, rmin, rmax, off;
		int n, border;

		/* pass 1: around the accumulator's line through the initial centre; the
		 * angle is known to a cell, the centre to a pixel or two */
		n = line_walk(img, p, r, &w, cx, cy, ux, uy, r0, 2.0, 2.0,
		              1.5 * TWO_PI / p->angular_cells, wang, sector_half, &rstop, &border);
		init.n[0] = -uy;
		init.n[1] = ux;
		init.d = init.n[0] * cx + init.n[1] * cy;
		if (n < 8 || catacal_detect_fit_line(w.sxy, n, &init, p->talwar_cutoff, w.scratch,
		                                     &fit, w.skeep)) {
			r->lines_rejected++;
			continue;
		}
		line_from_fit(&l, &fit, cx, cy, ux, uy);
		/* pass 2: narrow profiles around the fitted line */
		n = line_walk(img, p, r, &w, l.point[0], l.point[1], l.dir[0], l.dir[1], r0, 1.0, 1.0,
		              0.0, wang, sector_half, &rstop, &border);
		init = fit;
		if (n < 8 || catacal_detect_fit_line(w.sxy, n, &init, p->talwar_cutoff, w.scratch,
		                                     &fit, w.skeep)) {
			r->lines_rejected++;
			continue;
		}
		line_from_fit(&l, &fit, cx, cy, l.dir[0], l.dir[1]);
		l.samples = n;
		inlier_extent(&w, n, &rmin, &rmax);
		/* a line of the pattern passes through the disc's centre, and is as wide as
		 * printed: a mast a little wider than a line is not one */
		off = cc_fabs(fit.n[0] * cx + fit.n[1] * cy - fit.d);
		if (fit.inliers < 12 || rmax < 0.0 || off > 3.0 + 0.1 * r->disc_radius ||
		    width_ratio(&w, n, wang, r->blur_px) > LINE_MAX_WIDTH_RATIO) {
			r->lines_rejected++;
			continue;
		}
		l.r_min = rmin;
		l.r_max = rmax;
		/* the line's end is seen unless the image border comes right after it */
		l.clipped = border && rstop - rmax < 4.0 + 2.0 * r->blur_px;
		far[kept] = inlier_far(&w, n);
		stop[kept] = rstop;
		r->lines[kept] = l;
		debug_fit(p, CATACAL_DETECT_STAGE_LINES, img, r, kept, n, w.sxy, w.skeep);
		kept++;
	}
	r->nlines = kept;
	/* by increasing azimuth */
	for (k = 1; k < kept; k++) {
		struct catacal_detect_line v = r->lines[k];
		double fv = far[k], sv = stop[k];
		int j;

		for (j = k - 1; j >= 0 && r->lines[j].azimuth > v.azimuth; j--) {
			r->lines[j + 1] = r->lines[j];
			far[j + 1] = far[j];
			stop[j + 1] = stop[j];
		}
		r->lines[j + 1] = v;
		far[j + 1] = fv;
		stop[j + 1] = sv;
	}
	/* the printed band ends where the lines end (those whose end is in the image) */
	for (k = 0; k < kept; k++)
		if (!r->lines[k].clipped)
			ends[nends++] = r->lines[k].r_max;
	r->band_outer_px = 0.0;
	if (nends > 0) {
		int i, j;

		for (i = 1; i < nends; i++) {
			double v = ends[i];

			for (j = i - 1; j >= 0 && ends[j] > v; j--)
				ends[j + 1] = ends[j];
			ends[j + 1] = v;
		}
		r->band_outer_px = ends[nends / 2];
		/* what runs on far beyond the band is not a line of the pattern: an occluder
		 * (a mast) as narrow as a line looks like one, but reaches the rim; one a little
		 * wider than a line passes for one only near the disc, where the blur margins
		 * dominate: a line is seen over at least a third of its visible length */
		if (nends >= 3) {
			int m = 0;

			for (k = 0; k < kept; k++) {
				double vis = (stop[k] < r->band_outer_px ? stop[k] : r->band_outer_px) - r0;

				if (far[k] > 1.15 * r->band_outer_px + 5.0 ||
				    r->lines[k].inliers < LINE_MIN_SEEN * vis) {
					r->lines_rejected++;
					continue;
				}
				r->lines[m++] = r->lines[k];
			}
			kept = m;
			r->nlines = kept;
		}
	}
	r->count[CATACAL_DETECT_STAGE_LINES] = kept;
	if (kept < p->min_lines)
		return fail(r, CATACAL_DETECT_STAGE_LINES, CATACAL_E_DETECT_LINE_FIT,
		            "the robust fits left fewer lines than min_lines", kept, p->min_lines);
	if (kept > nv)
		return fail(r, CATACAL_DETECT_STAGE_LINES, CATACAL_E_DETECT_LINE_COUNT,
		            "more radial lines than the pattern's vertical_lines", kept, nv);
	return CATACAL_OK;
}

/* ---- 5. centre refinement ----------------------------------------------------------- */

/*
 * The least-squares intersection of all the fitted lines (DESIGN.md 4: better than the
 * paper's barycentre of the pairwise intersections, which weighs nearly parallel pairs
 * as much as orthogonal ones). A line farther than max(0.5 px, 4 robust sigmas) from the
 * intersection is dropped and the intersection recomputed.
 */
int catacal_detect_centre(const struct catacal_image *img, const struct catacal_pattern *pat,
                          const struct catacal_detect_params *p, void *ws, size_t bytes,
                          struct catacal_detect_result *r)
{
	struct ws w;
	uint8_t use[CATACAL_DETECT_MAX_LINES];
	double c[2] = {0.0, 0.0}, dist[CATACAL_DETECT_MAX_LINES], ss = 0.0;
	int rc, k, it, n = 0, m;

	rc = stage_begin(img, pat, p, ws, bytes, r, &w, CATACAL_DETECT_STAGE_CENTRE);
	if (rc)
		return rc;
	for (k = 0; k < r->nlines; k++)
		use[k] = 1;
	for (it = 0; it < 5; it++) {
		double a[4] = {0}, b[2] = {0}, det, sc, sorted[CATACAL_DETECT_MAX_LINES] = {0};
		int changed = 0, i, j;

		n = 0;
		for (k = 0; k < r->nlines; k++) {
			const struct catacal_detect_line *l = &r->lines[k];
			double nx = -l->dir[1], ny = l->dir[0], d = nx * l->point[0] + ny * l->point[1];

			if (!use[k])
				continue;
			a[0] += nx * nx;
			a[1] += nx * ny;
			a[3] += ny * ny;
			b[0] += nx * d;
			b[1] += ny * d;
			n++;
		}
		det = a[0] * a[3] - a[1] * a[1];
		if (n < p->min_lines || !(det > 1e-6 * n * n))
			return fail(r, CATACAL_DETECT_STAGE_CENTRE, CATACAL_E_DETECT_CENTRE,
			            "the lines are too few or too close to parallel to meet in a point",
			            n, p->min_lines);
		c[0] = (a[3] * b[0] - a[1] * b[1]) / det;
		c[1] = (a[0] * b[1] - a[1] * b[0]) / det;
		m = 0;
		for (k = 0; k < r->nlines; k++) {
			const struct catacal_detect_line *l = &r->lines[k];

			dist[k] = cc_fabs(-l->dir[1] * (c[0] - l->point[0]) + l->dir[0] * (c[1] - l->point[1]));
			if (use[k])
				sorted[m++] = dist[k];
		}
		for (i = 1; i < m; i++) {
			double v = sorted[i];

			for (j = i - 1; j >= 0 && sorted[j] > v; j--)
				sorted[j + 1] = sorted[j];
			sorted[j + 1] = v;
		}
		sc = 4.0 * 1.4826 * sorted[m / 2];
		if (sc < 0.5)
			sc = 0.5;
		for (k = 0; k < r->nlines; k++) {
			uint8_t u = dist[k] <= sc;

			changed |= u != use[k];
			use[k] = u;
		}
		if (!changed)
			break;
	}
	/* drop the lines that do not pass through the centre */
	m = 0;
	ss = 0.0;
	for (k = 0; k < r->nlines; k++) {
		if (!use[k]) {
			r->lines_rejected++;
			continue;
		}
		ss += dist[k] * dist[k];
		r->lines[m++] = r->lines[k];
	}
	r->nlines = m;
	r->centre[0] = c[0];
	r->centre[1] = c[1];
	r->centre_rms_px = m > 0 ? cc_sqrt(ss / m) : 0.0;
	r->count[CATACAL_DETECT_STAGE_CENTRE] = m;
	if (m < p->min_lines)
		return fail(r, CATACAL_DETECT_STAGE_CENTRE, CATACAL_E_DETECT_CENTRE,
		            "fewer than min_lines lines pass through a common point", m, p->min_lines);
	if (r->centre_rms_px > 1.5 ||
	    cc_sqrt((c[0] - r->centre_init[0]) * (c[0] - r->centre_init[0]) +
	            (c[1] - r->centre_init[1]) * (c[1] - r->centre_init[1])) > r->disc_radius)
		return fail(r, CATACAL_DETECT_STAGE_CENTRE, CATACAL_E_DETECT_CENTRE,
		            "the lines meet farther than 1.5 px RMS from a point, or outside the disc",
		            m, p->min_lines);
	/* extents and azimuths about the refined centre */
	for (k = 0; k < m; k++) {
		struct catacal_detect_line *l = &r->lines[k];
		double t = (c[0] - l->point[0]) * l->dir[0] + (c[1] - l->point[1]) * l->dir[1];

		l->point[0] += t * l->dir[0];
		l->point[1] += t * l->dir[1];
	}
	return CATACAL_OK;
}

/* ---- 6. the fuzzy radial accumulator ------------------------------------------------ */

/*
 * Cells are equally spaced in ln(r) rather than in r (a departure from the paper): the
 * images of circles equally spaced in height are close to a geometric progression, so one
 * window fits them all. The second, membership-only accumulator counts the pixels of each
 * ring; the quotient is the ring's mean darkness (the paper's normalisation).
 *
 * The trend is a running low quantile rather than the median (a departure): about the
 * axis, a circle's ring is spread by its ellipse's offset, up to +-6 % of the radius when
 * |Delta_xy| = 2 mm (exact projections), and between two peaks ("horns") at its extremes;
 * rings then fill up to ~60 % of the gaps, which are >= 20 % in radius (ln r >= 0.18).
 * Modes closer than RADIAL_MIN_GAP are one circle.
 */
#define RADIAL_QUANTILE 0.2
#define RADIAL_MIN_GAP 0.14
int catacal_detect_radial(const struct catacal_image *img, const struct catacal_pattern *pat,
                          const struct catacal_detect_params *p, void *ws, size_t bytes,
                          struct catacal_detect_result *r)
{
	struct catacal_detect_mode modes[CATACAL_DETECT_MAX_CIRCLES];
	struct catacal_detect_acc acc;
	struct ws w;
	int rc, x, y, k, cells, nm, window, x0, x1, y0, y1, sep;
	double cx, cy, rin, rout, lo, step, sigma, inv;

	rc = stage_begin(img, pat, p, ws, bytes, r, &w, CATACAL_DETECT_STAGE_RADIAL);
	if (rc)
		return rc;
	if (pat->horizontal_lines > CATACAL_DETECT_MAX_CIRCLES)
		return fail(r, CATACAL_DETECT_STAGE_RADIAL, CATACAL_E_UNSUPPORTED,
		            "the pattern has more circles than CATACAL_DETECT_MAX_CIRCLES",
		            pat->horizontal_lines, CATACAL_DETECT_MAX_CIRCLES);
	cx = r->centre[0];
	cy = r->centre[1];
	rin = r->disc_radius + 1.0;
	if (r->band_outer_px > rin)
		rout = r->band_outer_px;
	else
		rout = cc_sqrt((double)img->width * img->width + (double)img->height * img->height);
	step = p->radial_step;
	lo = fast_ln(rin);
	cells = (int)((fast_ln(rout) - lo) / step) + 2;
	if (cells > CATACAL_DETECT_MAX_RADIAL_CELLS) {
		cells = CATACAL_DETECT_MAX_RADIAL_CELLS;
		step = (fast_ln(rout) - lo) / (cells - 2);
	}
	if (cells < 8)
		return fail(r, CATACAL_DETECT_STAGE_RADIAL, CATACAL_E_DETECT_FEW_CIRCLES,
		            "no room between the disc and the band's outer edge", 0,
		            p->min_circles);
	inv = 1.0 / step;
	catacal_detect_acc_init(&acc, cells, 0, lo, step, w.rad_vote, w.rad_norm);
	x0 = (int)(cx - rout);
	x1 = (int)(cx + rout) + 1;
	y0 = (int)(cy - rout);
	y1 = (int)(cy + rout) + 1;
	x0 = x0 < 0 ? 0 : x0;
	y0 = y0 < 0 ? 0 : y0;
	x1 = x1 > img->width - 1 ? img->width - 1 : x1;
	y1 = y1 > img->height - 1 ? img->height - 1 : y1;
	for (y = y0; y <= y1; y++) {
		const uint8_t *row = img->data + (size_t)y * (size_t)img->stride;
		double dy = y - cy, dy2 = dy * dy, rin2 = rin * rin, rout2 = rout * rout;

		for (x = x0; x <= x1; x++) {
			double dx = x - cx, r2 = dx * dx + dy2, t, f, mu;
			int c0;

			if (r2 < rin2 || r2 > rout2)
				continue;
			t = (0.5 * fast_ln(r2) - lo) * inv;
			c0 = (int)t;
			if (c0 >= cells - 1)
				continue;
			f = t - c0;
			mu = w.lut[row[x]];
			w.rad_vote[c0] += (1.0 - f) * mu;
			w.rad_vote[c0 + 1] += f * mu;
			w.rad_norm[c0] += 1.0 - f;
			w.rad_norm[c0 + 1] += f;
		}
	}
	for (k = 0; k < cells; k++)
		w.rad_vote[k] = w.rad_norm[k] > 0.25 ? w.rad_vote[k] / (255.0 * w.rad_norm[k]) : 0.0;

	window = odd_at_least_3(p->radial_trend / step);
	if (window >= cells)
		window = (cells - 1) | 1;
	if (window < 3)
		window = 3;
	catacal_detect_acc_trend(w.rad_vote, cells, 0, window, RADIAL_QUANTILE, w.rad_trend,
	                         w.rad_resid, w.scratch);
	sigma = resid_sigma(w.rad_resid, cells, w.scratch);
	sep = (int)(RADIAL_MIN_GAP / step + 0.5);
	nm = catacal_detect_acc_modes(w.rad_resid, cells, 0, 5.0 * sigma > 0.02 ? 5.0 * sigma : 0.02,
	                              sep, modes, CATACAL_DETECT_MAX_CIRCLES);
	nm = modes_filter(modes, nm, pat->horizontal_lines, p->mode_min_height);
	/* by decreasing radius */
	for (k = 1; k < nm; k++) {
		struct catacal_detect_mode v = modes[k];
		int j;

		for (j = k - 1; j >= 0 && modes[j].position < v.position; j--)
			modes[j + 1] = modes[j];
		modes[j + 1] = v;
	}
	r->ncircles = 0;
	for (k = 0; k < nm; k++) {
		struct catacal_detect_ellipse *e = &r->circles[r->ncircles];
		double rad = exp(lo + modes[k].position * step),
		       inner = exp(lo + (modes[k].position - 0.5 * modes[k].width - 1.0) * step);

		/* a circle whose band touches the disc cannot be measured; the band's edge
		 * (paper to background) is no circle */
		if (inner < r->disc_radius + 2.0)
			continue;
		if (r->band_outer_px > 0.0 && pat->margin_mm >= 0.2 * pat->spacing_mm &&
		    rad > 0.97 * r->band_outer_px)
			continue;
		memset(e, 0, sizeof *e);
		e->radius_hough = rad;
		e->strength = modes[k].height;
		e->index = -1;
		r->ncircles++;
	}
	r->count[CATACAL_DETECT_STAGE_RADIAL] = r->ncircles;
	debug_acc(p, CATACAL_DETECT_STAGE_RADIAL, img, r, cells, lo, step, w.rad_vote, w.rad_trend,
	          w.rad_resid);
	if (r->ncircles < p->min_circles)
		return fail(r, CATACAL_DETECT_STAGE_RADIAL, CATACAL_E_DETECT_FEW_CIRCLES,
		            "fewer modes in the radial accumulator than min_circles", r->ncircles,
		            p->min_circles);
	return CATACAL_OK;
}

/* ---- 7. robust ellipse fits --------------------------------------------------------- */

/*
 * The images of the pattern's circles are round to 0.1 % (a/b - 1 <= 0.0011 for
 * |Delta_xy| = 2 mm on a 55 mm pattern, from exact projections); the fits take a prior of
 * 0.4 % on the relative anisotropy of M (~2 (a/b - 1)), which pins the shape of short arcs
 * and is negligible for arcs around the centre.
 */
#define ELLIPSE_ROUNDNESS 0.004

/* Circle profiles start this many blur sigmas outside the disc's edge. */
#define DISC_CLEARANCE_SIGMAS 3.0

/* Axes and orientation of an ellipse from its M. */
static void ellipse_axes(struct catacal_detect_ellipse *e)
{
	double tr = e->m[0] + e->m[2], det = e->m[0] * e->m[2] - e->m[1] * e->m[1], disc, l1, l2;

	disc = 0.25 * tr * tr - det;
	disc = cc_sqrt(disc > 0.0 ? disc : 0.0);
	l1 = 0.5 * tr - disc;
	l2 = 0.5 * tr + disc;
	e->a = l1 > 0.0 ? 1.0 / cc_sqrt(l1) : 0.0;
	e->b = l2 > 0.0 ? 1.0 / cc_sqrt(l2) : 0.0;
	e->angle = cc_fabs(e->m[1]) < 1e-300 && cc_fabs(l1 - e->m[0]) < 1e-300
	                   ? (e->m[0] <= e->m[2] ? 0.0 : 0.5 * CC_PI)
	                   : atan2(l1 - e->m[0], e->m[1]);
	if (e->angle < 0.0)
		e->angle += CC_PI;
	if (e->angle >= CC_PI)
		e->angle -= CC_PI;
}

/*
 * Robust ellipse fit of n samples in w->sxy with the roundness prior, in coordinates where
 * the pixels are square (v / aspect); init (may be NULL) and the result in image pixels.
 */
static int fit_ellipse_px(struct ws *w, int n, double aspect, const struct catacal_detect_params *p,
                          const struct catacal_detect_ellipse *init,
                          struct catacal_detect_ellipse *out)
{
	struct catacal_detect_ellipse in, res = *out;
	int k, rc;

	for (k = 0; k < n; k++)
		w->sxy[2 * k + 1] = (float)(w->sxy[2 * k + 1] / aspect);
	if (init) {
		in = *init;
		in.centre[1] /= aspect;
		in.m[1] *= aspect;
		in.m[2] *= aspect * aspect;
	}
	rc = catacal_detect_fit_ellipse(w->sxy, n, init ? &in : NULL, p->talwar_cutoff,
	                                ELLIPSE_ROUNDNESS, w->scratch, &res, w->skeep);
	for (k = 0; k < n; k++)
		w->sxy[2 * k + 1] = (float)(w->sxy[2 * k + 1] * aspect);
	if (rc)
		return rc;
	res.centre[1] *= aspect;
	res.m[1] /= aspect;
	res.m[2] /= aspect * aspect;
	/* rms_px stays measured in the square-pixel frame (within a factor aspect) */
	ellipse_axes(&res);
	*out = res;
	return CATACAL_OK;
}

/* Distance from (cx, cy) along (ux, uy) to the ellipse; < 0 if none. */
static double ray_to_ellipse(const struct catacal_detect_ellipse *e, double cx, double cy,
                             double ux, double uy)
{
	struct catacal_detect_line l;
	double from[2] = {cx, cy}, px[2];

	l.point[0] = cx;
	l.point[1] = cy;
	l.dir[0] = ux;
	l.dir[1] = uy;
	if (catacal_detect_intersect_line_ellipse(&l, e, from, px))
		return -1.0;
	return cc_sqrt((px[0] - cx) * (px[0] - cx) + (px[1] - cy) * (px[1] - cy));
}

/* Is azimuth phi (about the centre) within `half` of a line? lines sorted by azimuth. */
static int near_line(const struct catacal_detect_result *r, double phi, double extra_px,
                     double radius, double wang)
{
	int k;

	for (k = 0; k < r->nlines; k++) {
		double d = cc_fabs(angle_diff(phi, r->lines[k].azimuth));

		if (d * radius < 0.5 * wang * radius + extra_px)
			return 1;
	}
	return 0;
}

/*
 * Sample one circle: radial profiles about the refined centre at azimuth steps of ~1 px of
 * arc (coarser if the buffer is short), skipping the line crossings. The profile of
 * azimuth phi spans [rc - hin, rc + hout], rc from `guide` (an ellipse) or the constant
 * `rguide`; the ridge's darkest sample is searched in [rc - sin_, rc + sout].
 */
static int circle_walk(const struct catacal_image *img, const struct catacal_detect_params *p,
                       const struct catacal_detect_result *r, struct ws *w,
                       const struct catacal_detect_ellipse *guide, double rguide, double arc,
                       double hin, double hout, double sin_, double sout, double wang,
                       double *mean_width)
{
	float prof[PROF_MAX];
	double cx = r->centre[0], cy = r->centre[1], dphi, phi, mc, widths_sum = 0.0,
	       margin = ridge_margin(r);
	int n = 0, nsteps, k, np, klo, khi;

	*mean_width = 0.0;
	if (sin_ < 0.0 || sout < 0.0 || hin < sin_ || hout < sout)
		return 0;
	mc = p->min_contrast * (r->bright_level - r->dark_level);
	if (mc < 4.0 * r->noise_sigma)
		mc = 4.0 * r->noise_sigma;
	nsteps = (int)(TWO_PI * rguide / arc);
	if (nsteps > w->scap)
		nsteps = w->scap;
	if (nsteps < 16)
		nsteps = 16;
	dphi = TWO_PI / nsteps;
	np = (int)((hin + hout) / PROF_DS) + 1;
	if (np > PROF_MAX)
		np = PROF_MAX;
	klo = (int)cc_floor((hin - sin_) / PROF_DS);
	khi = (int)cc_floor((hin + sout) / PROF_DS + 0.999);
	for (k = 0; k < nsteps; k++) {
		double ux, uy, rc, t0;
		struct ridge rd;

		phi = k * dphi;
		if (near_line(r, phi, margin + PROF_BASE + 1.0, rguide, wang))
			continue;
		ux = cos(phi);
		uy = sin(phi);
		rc = guide ? ray_to_ellipse(guide, cx, cy, ux, uy) : rguide;
		if (rc < 0.0)
			continue;
		t0 = rc - hin;
		/* the disc's blurred edge would darken the inner flank */
		if (t0 < r->disc_radius + DISC_CLEARANCE_SIGMAS * r->blur_px)
			continue;
		if (!profile(img, cx, cy, ux, uy, t0, PROF_DS, np, prof))
			continue;
		if (!ridge_find(prof, np, t0, PROF_DS, klo, khi, mc, margin, &rd))
			continue;
		w->sxy[2 * n] = (float)(cx + rd.pos * ux);
		w->sxy[2 * n + 1] = (float)(cy + rd.pos * uy);
		w->saux[n] = (float)phi;
		widths_sum += rd.width;
		n++;
	}
	if (n)
		*mean_width = widths_sum / n;
	return n;
}

static double coverage_of(const struct ws *w, int n)
{
	uint8_t bins[90];
	int k, c = 0;

	for (k = 0; k < 90; k++)
		bins[k] = 0;
	for (k = 0; k < n; k++)
		if (w->skeep[k]) {
			int b = (int)(w->saux[k] / TWO_PI * 90.0);

			bins[b < 0 ? 0 : b > 89 ? 89 : b] = 1;
		}
	for (k = 0; k < 90; k++)
		c += bins[k];
	return c / 90.0;
}

int catacal_detect_ellipses(const struct catacal_image *img, const struct catacal_pattern *pat,
                            const struct catacal_detect_params *p, void *ws, size_t bytes,
                            struct catacal_detect_result *r)
{
	struct ws w;
	int rc, k, kept = 0;
	double wang, rads[CATACAL_DETECT_MAX_CIRCLES];

	rc = stage_begin(img, pat, p, ws, bytes, r, &w, CATACAL_DETECT_STAGE_ELLIPSES);
	if (rc)
		return rc;
	wang = line_angular_width(pat);
	for (k = 0; k < r->ncircles; k++)
		rads[k] = r->circles[k].radius_hough;
	r->circles_rejected = 0;
	for (k = 0; k < r->ncircles; k++) {
		struct catacal_detect_ellipse e = r->circles[k], fit;
		double rh = rads[k], gin, gout, hin, hout, sin_, sout, wnom, ext, width, dc, mean_r;
		int n;

		/* zone: the darkest sample within 40 % of the way to the neighbouring circles
		 * (or the disc); the profile reaches beyond it by the circle's nominal half
		 * width (the pattern's width / spacing ratio of the local gap), the blur margin
		 * and the flanks, but not into the disc nor onto the next circle */
		gout = k > 0 ? rads[k - 1] - rh : 0.3 * rh;
		gin = k + 1 < r->ncircles ? rh - rads[k + 1] : rh - r->disc_radius;
		if (gin > rh - r->disc_radius)
			gin = rh - r->disc_radius;
		wnom = pat->line_width_mm / pat->spacing_mm * 0.5 * (gin + gout);
		ext = 0.5 * wnom + ridge_margin(r) + PROF_BASE + 0.5;
		sin_ = 0.4 * gin;
		sout = 0.4 * gout;
		hin = sin_ + ext;
		if (hin > rh - r->disc_radius - DISC_CLEARANCE_SIGMAS * r->blur_px)
			hin = rh - r->disc_radius - DISC_CLEARANCE_SIGMAS * r->blur_px;
		if (sin_ > hin)
			sin_ = hin;
		hout = sout + ext;
		if (hout > 0.85 * gout)
			hout = 0.85 * gout;
		if (hin > 120.0)
			hin = 120.0;
		if (hout > 120.0)
			hout = 120.0;
		if (sin_ > hin)
			sin_ = hin;
		if (sout > hout)
			sout = hout;
		/* pass 1: the whole zone; algebraic start, then the geometric fit */
		n = circle_walk(img, p, r, &w, NULL, rh, 2.0, hin, hout, sin_, sout, wang, &width);
		if (n < 12) {
			r->circles_rejected++;
			continue;
		}
		fit = e;
		if (fit_ellipse_px(&w, n, p->aspect, p, NULL, &fit)) {
			/* start from the accumulator's circle instead */
			struct catacal_detect_ellipse c0 = e;

			c0.centre[0] = r->centre[0];
			c0.centre[1] = r->centre[1];
			c0.m[0] = 1.0 / (rh * rh);
			c0.m[2] = 1.0 / (rh * rh * p->aspect * p->aspect);
			c0.m[1] = 0.0;
			if (fit_ellipse_px(&w, n, p->aspect, p, &c0, &fit)) {
				r->circles_rejected++;
				continue;
			}
		}
		/* pass 2: narrow profiles about the fitted ellipse */
		{
			double s2 = 0.5 * width + 1.0, h = s2 + ridge_margin(r) + PROF_BASE + 1.0;

			n = circle_walk(img, p, r, &w, &fit, rh, 1.0, h, h, s2, s2, wang, &width);
		}
		if (n < 12 || fit_ellipse_px(&w, n, p->aspect, p, &fit, &fit)) {
			r->circles_rejected++;
			continue;
		}
		fit.samples = n;
		fit.coverage = coverage_of(&w, n);
		dc = cc_sqrt((fit.centre[0] - r->centre[0]) * (fit.centre[0] - r->centre[0]) +
		             (fit.centre[1] - r->centre[1]) * (fit.centre[1] - r->centre[1]));
		mean_r = cc_sqrt(fit.a * fit.b / (p->aspect > 1.0 ? p->aspect : 1.0 / p->aspect));
		if (fit.inliers < 12 || fit.coverage < 0.1 ||
		    fit.b < 0.8 * fit.a * (p->aspect < 1.0 ? p->aspect : 1.0 / p->aspect) ||
		    dc > 0.15 * rh + 3.0 || mean_r < rh - sin_ - 2.0 || mean_r > rh + sout + 2.0) {
			r->circles_rejected++;
			continue;
		}
		fit.index = -1;
		r->circles[kept] = fit;
		debug_fit(p, CATACAL_DETECT_STAGE_ELLIPSES, img, r, kept, n, w.sxy, w.skeep);
		kept++;
	}
	r->ncircles = kept;
	r->count[CATACAL_DETECT_STAGE_ELLIPSES] = kept;
	if (kept < p->min_circles)
		return fail(r, CATACAL_DETECT_STAGE_ELLIPSES, CATACAL_E_DETECT_ELLIPSE_FIT,
		            "the ellipse fits left fewer circles than min_circles", kept,
		            p->min_circles);
	return CATACAL_OK;
}

/* ---- 8. intersections --------------------------------------------------------------- */

/* One radial probe of a circle at azimuth phi: the ridge within `tol` of the ellipse. */
static int probe_circle(const struct catacal_image *img, const struct catacal_detect_result *r,
                        const struct catacal_detect_ellipse *e, double phi, double hw,
                        double mc, double tol)
{
	float prof[PROF_MAX];
	double ux = cos(phi), uy = sin(phi), rc, h, margin = ridge_margin(r);
	int np;
	struct ridge rd;

	rc = ray_to_ellipse(e, r->centre[0], r->centre[1], ux, uy);
	if (rc < 0.0)
		return 0;
	h = hw + tol + margin + PROF_BASE + 1.0;
	np = (int)(2.0 * h / PROF_DS) + 1;
	if (np > PROF_MAX || rc - h < r->disc_radius + DISC_CLEARANCE_SIGMAS * r->blur_px)
		return 0;
	if (!profile(img, r->centre[0], r->centre[1], ux, uy, rc - h, PROF_DS, np, prof))
		return 0;
	if (!ridge_find(prof, np, rc - h, PROF_DS, (int)((h - hw - tol) / PROF_DS),
	                (int)((h + hw + tol) / PROF_DS + 0.999), mc, margin, &rd))
		return 0;
	return cc_fabs(rd.pos - rc) <= tol;
}

/* One perpendicular probe of a line at distance rr from the centre. */
static int probe_line(const struct catacal_image *img, const struct catacal_detect_result *r,
                      const struct catacal_detect_line *l, double rr, double hw, double mc,
                      double tol)
{
	float prof[PROF_MAX];
	double qx = l->point[0] + rr * l->dir[0], qy = l->point[1] + rr * l->dir[1], nx = -l->dir[1],
	       ny = l->dir[0], h, margin = ridge_margin(r);
	int np;
	struct ridge rd;

	h = hw + tol + margin + PROF_BASE + 1.0;
	np = (int)(2.0 * h / PROF_DS) + 1;
	if (np > PROF_MAX)
		return 0;
	if (!profile(img, qx, qy, nx, ny, -h, PROF_DS, np, prof))
		return 0;
	if (!ridge_find(prof, np, -h, PROF_DS, (int)((h - hw - tol) / PROF_DS),
	                (int)((h + hw + tol) / PROF_DS + 0.999), mc, margin, &rd))
		return 0;
	return cc_fabs(rd.pos) <= tol;
}

/*
 * Is the junction of line l and circle e seen? Two probes of the circle on each side of
 * the line (just beyond the line's width and blur), two of the line on each side of the
 * circle; all must find their ridge within JUNCTION_TOL of the fitted curve.
 */
#define JUNCTION_TOL 0.5

static int junction_supported(const struct catacal_image *img, const struct catacal_pattern *pat,
                              const struct catacal_detect_params *p,
                              const struct catacal_detect_result *r,
                              const struct catacal_detect_line *l,
                              const struct catacal_detect_ellipse *e, const double px[2])
{
	double rho = cc_sqrt((px[0] - r->centre[0]) * (px[0] - r->centre[0]) +
	                     (px[1] - r->centre[1]) * (px[1] - r->centre[1])),
	       phi = wrap_angle(atan2(px[1] - r->centre[1], px[0] - r->centre[0])),
	       margin = ridge_margin(r), lw = 0.5 * line_angular_width(pat) * rho, mc, cw, side;
	int s, k;


	mc = p->min_contrast * (r->bright_level - r->dark_level);
	if (mc < 4.0 * r->noise_sigma)
		mc = 4.0 * r->noise_sigma;
	/* circle's nominal half width: the width / spacing ratio of its local scale */
	cw = 0.5 * pat->line_width_mm / pat->spacing_mm * 0.3 * rho + 0.5;
	for (s = -1; s <= 1; s += 2)
		for (k = 1; k <= 2; k++) {
			side = lw + margin + PROF_BASE + 1.0 + 1.5 * k;
			if (!probe_circle(img, r, e, phi + s * side / rho, cw, mc, JUNCTION_TOL))
				return 0;
			side = cw + margin + PROF_BASE + 1.0 + 1.5 * k;
			/* inside the innermost circle the disc may leave no room: then the outer
			 * side alone vouches for the line */
			if (s < 0 && rho - side < r->disc_radius + margin + 2.0)
				continue;
			if (!probe_line(img, r, l, rho + s * side,
			                0.5 * line_angular_width(pat) * (rho + s * side) + 0.5, mc,
			                JUNCTION_TOL))
				return 0;
		}
	return 1;
}

int catacal_detect_intersect(const struct catacal_image *img, const struct catacal_pattern *pat,
                             const struct catacal_detect_params *p, void *ws, size_t bytes,
                             struct catacal_detect_result *r, struct catacal_point *points,
                             int max_points)
{
	struct ws w;
	int rc, i, j, n = 0;

	rc = stage_begin(img, pat, p, ws, bytes, r, &w, CATACAL_DETECT_STAGE_INTERSECT);
	if (rc)
		return rc;
	if (!points || max_points < r->nlines * r->ncircles)
		return fail(r, CATACAL_DETECT_STAGE_INTERSECT, CATACAL_E_BUFFER,
		            "the points array is shorter than lines x circles", max_points,
		            r->nlines * r->ncircles);
	r->points_unsupported = 0;
	for (j = 0; j < r->nlines; j++)
		for (i = 0; i < r->ncircles; i++) {
			struct catacal_point *q = &points[n];

			q->line = j;
			q->circle = i;
			q->pw[0] = q->pw[1] = q->pw[2] = 0.0;
			if (catacal_detect_intersect_line_ellipse(&r->lines[j], &r->circles[i],
			                                          r->centre, q->px))
				return fail(r, CATACAL_DETECT_STAGE_INTERSECT, CATACAL_E_DETECT_INTERSECT,
				            "a fitted line does not cross a fitted ellipse", j, i);
			if (!junction_supported(img, pat, p, r, &r->lines[j], &r->circles[i], q->px)) {
				r->points_unsupported++;
				continue;
			}
			n++;
		}
	r->npoints = n;
	r->count[CATACAL_DETECT_STAGE_INTERSECT] = n;
	return CATACAL_OK;
}

/* ---- 9. matching -------------------------------------------------------------------- */

/*
 * The band-centre bias. A horizontal line printed between Z - h and Z + h images as a
 * ring between r(Z - h) and r(Z + h); the detector measures its middle, which differs from
 * r(Z) by (r(Z + h) + r(Z - h)) / 2 - r(Z) ~ r'' h^2 / 2 (0.13 px on the top circle of a
 * k = 2.5 mirror filling 95 % of a 480 px image). With Delta_xy = 0 the camera's model
 * gives (DESIGN.md 3) r(Z) = A R / (s sqrt(R^2 + (Z - dz)^2) - (k - 1)(Z - dz)),
 * s = sqrt(k (k - 2)); A, k and dz are fitted to the circles found (Levenberg-Marquardt,
 * numerical derivatives) and the term computed from the fit. Exact projections show the
 * bias recovered to ~1 % from 3 circles. With 2 circles ln r is taken linear in Z.
 */
static double band_model(const double q[3], double R, double z)
{
	double k = q[1], s = cc_sqrt(k * (k - 2.0)), zc = z - q[2];

	return exp(q[0]) * R / (s * cc_sqrt(R * R + zc * zc) - (k - 1.0) * zc);
}

static double band_cost(const double q[3], double R, const double *z, const double *rho, int n)
{
	double ss = 0.0;
	int i;

	if (!(q[1] > 2.02) || !(q[1] < 100.0))
		return -1.0;
	for (i = 0; i < n; i++) {
		double m = band_model(q, R, z[i]) - rho[i];

		if (!cc_isfinite(m))
			return -1.0;
		ss += m * m;
	}
	return ss;
}

static int band_fit(double R, const double *z, const double *rho, int n, double q[3])
{
	double lambda = 1e-3, cost;
	int it, i, j;

	q[1] = 4.0;
	q[2] = z[0] - 3.0;
	q[0] = 0.0;
	q[0] = cc_isfinite(band_model(q, R, z[0])) ? fast_ln(rho[0] / band_model(q, R, z[0])) : 0.0;
	cost = band_cost(q, R, z, rho, n);
	if (cost < 0.0)
		return -1;
	for (it = 0; it < 200; it++) {
		double ata[9] = {0}, atb[3] = {0}, a2[9], st[3], t[3], nc = -1.0;
		int tries;

		for (i = 0; i < n; i++) {
			double row[3], f0 = band_model(q, R, z[i]);

			for (j = 0; j < 3; j++) {
				double qq[3] = {q[0], q[1], q[2]}, d = j == 0 ? 1e-6 : 1e-5;

				qq[j] += d;
				row[j] = (band_model(qq, R, z[i]) - f0) / d;
			}
			catacal_la_accumulate(ata, atb, row, rho[i] - f0, 1.0, 3);
		}
		for (tries = 0; tries < 20; tries++) {
			for (j = 0; j < 9; j++)
				a2[j] = ata[j];
			for (j = 0; j < 3; j++) {
				a2[4 * j] += lambda * (ata[4 * j] > 1e-30 ? ata[4 * j] : 1e-30);
				st[j] = atb[j];
			}
			if (catacal_la_cholesky(a2, 3) == 0) {
				catacal_la_cholesky_solve(a2, 3, st);
				for (j = 0; j < 3; j++)
					t[j] = q[j] + st[j];
				nc = band_cost(t, R, z, rho, n);
				if (nc >= 0.0 && nc <= cost)
					break;
			}
			lambda *= 10.0;
		}
		if (tries == 20)
			break;
		for (j = 0; j < 3; j++)
			q[j] = t[j];
		lambda = lambda * 0.3 > 1e-12 ? lambda * 0.3 : 1e-12;
		if (cost - nc <= 1e-14 * cost + 1e-20)
			break;
		cost = nc;
	}
	return cc_isfinite(q[0]) && q[1] > 2.02 ? 0 : -1;
}

/* Bias of each circle's measured radius (rho[i] at height z[i]), px; 0 on failure. */
static int band_bias(const struct catacal_pattern *pat, const double *z, const double *rho, int n,
                     double *bias)
{
	double R = 0.5 * pat->diameter_mm, h = 0.5 * pat->line_width_mm, q[3], corr[CATACAL_DETECT_MAX_CIRCLES];
	int i, pass;

	for (i = 0; i < n; i++)
		bias[i] = 0.0;
	if (n == 2) { /* ln r linear in z: r'' = r (ln r')^2 */
		double g = (fast_ln(rho[0]) - fast_ln(rho[1])) / (z[0] - z[1]);

		for (i = 0; i < 2; i++)
			bias[i] = rho[i] * g * g * h * h / 2.0;
		return 0;
	}
	if (n < 2)
		return -1;
	/* fit to the measured radii, then once more to the corrected ones */
	for (i = 0; i < n; i++)
		corr[i] = rho[i];
	for (pass = 0; pass < 2; pass++) {
		double ss = 0.0;

		if (band_fit(R, z, corr, n, q))
			return -1;
		for (i = 0; i < n; i++) {
			double m = band_model(q, R, z[i]);

			ss += (m - corr[i]) * (m - corr[i]);
			bias[i] = 0.5 * (band_model(q, R, z[i] + h) + band_model(q, R, z[i] - h)) - m;
			corr[i] = rho[i] - bias[i];
		}
		/* the model must describe the circles (their radii are good to ~0.05 px) */
		if (cc_sqrt(ss / n) > 0.5) {
			for (i = 0; i < n; i++)
				bias[i] = 0.0;
			return -1;
		}
	}
	for (i = 0; i < n; i++)
		if (!cc_isfinite(bias[i]) || cc_fabs(bias[i]) > 0.02 * rho[i]) {
			for (i = 0; i < n; i++)
				bias[i] = 0.0;
			return -1;
		}
	return 0;
}

/* Is the azimuth gap from line idx[a] to line idx[b] (positions modulo n, b after a) a
 * whole number (>= 1) of spacings, to 0.3 spacing? */
static int gap_whole(const struct catacal_detect_result *r, const int *idx, int n, int a, int b,
                     double spacing)
{
	double g;
	int ng;

	a = ((a % n) + n) % n;
	b = ((b % n) + n) % n;
	g = r->lines[idx[b]].azimuth - r->lines[idx[a]].azimuth;
	if (g <= 0.0)
		g += TWO_PI;
	g /= spacing;
	ng = (int)cc_floor(g + 0.5);
	return ng >= 1 && cc_fabs(g - ng) <= 0.3;
}

int catacal_detect_match(const struct catacal_image *img, const struct catacal_pattern *pat,
                         const struct catacal_detect_params *p, void *ws, size_t bytes,
                         struct catacal_detect_result *r, struct catacal_point *points,
                         int max_points)
{
	struct ws w;
	int rc, k, j, i, n, nv = pat ? pat->vertical_lines : 0, sum = 0, nc, na,
	                  idx[CATACAL_DETECT_MAX_LINES];
	double spacing, gap_top, d0, mu;

	rc = stage_begin(img, pat, p, ws, bytes, r, &w, CATACAL_DETECT_STAGE_MATCH);
	if (rc)
		return rc;
	if (!points || max_points < r->npoints)
		return fail(r, CATACAL_DETECT_STAGE_MATCH, CATACAL_E_BUFFER,
		            "the points array is shorter than the intersections", max_points,
		            r->npoints);
	/* lines: in azimuth order, the gaps are whole multiples of the spacing (occluded
	 * lines leave gaps of 2, 3 ... spacings). A line off that lattice (an occluder that
	 * passed for a line) makes a gap that is not: of its two ends, drop the one whose
	 * removal leaves whole gaps, the stronger mode if both do. Dropped lines stay in
	 * r->lines (index -1) until the points are relabelled. */
	spacing = TWO_PI / nv;
	for (k = 0; k < r->nlines; k++) {
		idx[k] = k;
		r->lines[k].index = -1;
	}
	na = r->nlines;
	for (;;) {
		int bad = -1, cand[2], ok[2], c, drop;

		for (k = 0; k < na && bad < 0; k++)
			if (!gap_whole(r, idx, na, k, k + 1, spacing))
				bad = k;
		if (bad < 0)
			break;
		if (na <= p->min_lines)
			return fail(r, CATACAL_DETECT_STAGE_MATCH, CATACAL_E_DETECT_MATCH,
			            "the gap between two neighbouring lines is not a whole number of "
			            "line spacings",
			            idx[bad], nv);
		cand[0] = bad;
		cand[1] = (bad + 1) % na;
		for (c = 0; c < 2; c++) {
			int prev = cand[c] - 1, next = cand[c] + 1;

			ok[c] = gap_whole(r, idx, na, prev, next, spacing) &&
			        gap_whole(r, idx, na, prev - 1, prev, spacing) &&
			        gap_whole(r, idx, na, next, next + 1, spacing);
		}
		if (!ok[0] && !ok[1])
			return fail(r, CATACAL_DETECT_STAGE_MATCH, CATACAL_E_DETECT_MATCH,
			            "the gap between two neighbouring lines is not a whole number of "
			            "line spacings",
			            idx[bad], nv);
		drop = ok[0] && ok[1] ? (r->lines[idx[cand[0]]].strength >
		                                 r->lines[idx[cand[1]]].strength
		                             ? cand[0]
		                             : cand[1])
		                      : ok[0] ? cand[0] : cand[1];
		for (k = drop; k + 1 < na; k++)
			idx[k] = idx[k + 1];
		na--;
		r->lines_rejected++;
	}
	r->lines[idx[0]].index = 0;
	for (k = 0; k < na; k++) {
		double a = r->lines[idx[k]].azimuth,
		       b = k + 1 < na ? r->lines[idx[k + 1]].azimuth : r->lines[idx[0]].azimuth + TWO_PI;
		int ng = (int)cc_floor((b - a) / spacing + 0.5);

		sum += ng;
		if (k + 1 < na)
			r->lines[idx[k + 1]].index = r->lines[idx[k]].index + ng;
	}
	if (sum != nv)
		return fail(r, CATACAL_DETECT_STAGE_MATCH, CATACAL_E_DETECT_LINE_COUNT,
		            "the gaps between the lines do not add up to the pattern's vertical_lines",
		            sum, nv);
	r->line_shift = 0;

	/* circles: the largest is the top one, if nothing fits between it and the band's
	 * outer edge (where the lines end); then no gaps */
	nc = r->ncircles;
	if (nc > pat->horizontal_lines)
		return fail(r, CATACAL_DETECT_STAGE_MATCH, CATACAL_E_DETECT_CIRCLE_ORDER,
		            "more circles than the pattern's horizontal_lines", nc,
		            pat->horizontal_lines);
	if (!(r->band_outer_px > 0.0))
		return fail(r, CATACAL_DETECT_STAGE_MATCH, CATACAL_E_DETECT_BORDER,
		            "no line ends inside the image: the top circle cannot be told from the "
		            "ones below",
		            0, 1);
	if (nc >= 2) {
		double r0 = cc_sqrt(r->circles[0].a * r->circles[0].b),
		       r1 = cc_sqrt(r->circles[1].a * r->circles[1].b);

		mu = pat->margin_mm / pat->spacing_mm;
		d0 = r0 - r1;
		gap_top = r->band_outer_px - r0;
		/* a present top circle: gap_top / d0 <= ~1.9 mu; a missing one: >= ~1.5 + 1.9 mu */
		if (gap_top > (0.6 + 1.9 * mu) * d0)
			return fail(r, CATACAL_DETECT_STAGE_MATCH, CATACAL_E_DETECT_CIRCLE_ORDER,
			            "the largest circle found is too far inside the band's outer edge to "
			            "be the top circle",
			            (int)(gap_top + 0.5), (int)((0.6 + 1.9 * mu) * d0 + 0.5));
		for (i = 0; i + 2 < nc; i++) {
			double ra = cc_sqrt(r->circles[i].a * r->circles[i].b),
			       rb = cc_sqrt(r->circles[i + 1].a * r->circles[i + 1].b),
			       rcc = cc_sqrt(r->circles[i + 2].a * r->circles[i + 2].b);
			double q = (rb - rcc) / (ra - rb);

			if (q < 0.35 || q > 0.85)
				return fail(r, CATACAL_DETECT_STAGE_MATCH, CATACAL_E_DETECT_CIRCLE_ORDER,
				            "the gaps between successive circles do not shrink steadily",
				            i + 1, nc);
		}
	}
	for (i = 0; i < nc; i++)
		r->circles[i].index = i;
	r->circles_matched = nc;

	/* the band-centre bias: shrink each ellipse about its centre, then intersect again */
	if (p->correct_band && nc >= 2) {
		double z[CATACAL_DETECT_MAX_CIRCLES], rho[CATACAL_DETECT_MAX_CIRCLES],
		       bias[CATACAL_DETECT_MAX_CIRCLES];

		for (i = 0; i < nc; i++) {
			z[i] = catacal_pattern_circle_z(pat, i);
			rho[i] = cc_sqrt(r->circles[i].a * r->circles[i].b / p->aspect);
		}
		if (band_bias(pat, z, rho, nc, bias) == 0) {
			for (i = 0; i < nc; i++) {
				struct catacal_detect_ellipse *e = &r->circles[i];
				double f = rho[i] / (rho[i] - bias[i]);

				e->m[0] *= f * f;
				e->m[1] *= f * f;
				e->m[2] *= f * f;
				ellipse_axes(e);
				e->band_bias_px = bias[i];
			}
			for (k = 0; k < r->npoints; k++)
				if (catacal_detect_intersect_line_ellipse(&r->lines[points[k].line],
				                                          &r->circles[points[k].circle],
				                                          r->centre, points[k].px))
					return fail(r, CATACAL_DETECT_STAGE_MATCH, CATACAL_E_DETECT_INTERSECT,
					            "a line does not cross a corrected ellipse", points[k].line,
					            points[k].circle);
		}
	}

	/* points: pattern labels, inside the image, line-major */
	n = 0;
	for (k = 0; k < r->npoints; k++) {
		struct catacal_point q = points[k];
		double b = p->border_px;

		if (!(q.px[0] >= b && q.px[1] >= b && q.px[0] <= img->width - 1 - b &&
		      q.px[1] <= img->height - 1 - b))
			continue;
		j = r->lines[q.line].index;
		i = r->circles[q.circle].index;
		if (j < 0)
			continue; /* a dropped line */
		q.line = j;
		q.circle = i;
		catacal_pattern_point(pat, j, i, q.pw);
		points[n++] = q;
	}
	r->npoints = n;
	r->count[CATACAL_DETECT_STAGE_MATCH] = n;
	/* now drop the lines off the lattice for good */
	for (k = 0, j = 0; k < r->nlines; k++)
		if (r->lines[k].index >= 0)
			r->lines[j++] = r->lines[k];
	r->nlines = j;
	if (n == 0)
		return fail(r, CATACAL_DETECT_STAGE_MATCH, CATACAL_E_DETECT_BORDER,
		            "no intersection lies inside the image", 0, 1);
	return CATACAL_OK;
}

/* ---- the pipeline ------------------------------------------------------------------- */

int catacal_detect_run(const struct catacal_image *img, const struct catacal_pattern *pattern,
                       const struct catacal_detect_params *params, void *ws, size_t ws_bytes,
                       struct catacal_detect_result *result, struct catacal_point *points,
                       int max_points)
{
	struct catacal_detect_params defaults;
	const struct catacal_detect_params *p = params;
	int rc = CATACAL_OK, s;
	double t0, t1;

	if (!result)
		return CATACAL_E_INVAL;
	catacal_detect_result_init(result, img, pattern);
	if (!img || !pattern) {
		result->status = CATACAL_E_INVAL;
		result->failed_stage = CATACAL_DETECT_STAGE_CLASSIFY;
		result->detail = "NULL image or pattern";
		return CATACAL_E_INVAL;
	}
	if (!p) {
		catacal_detect_params_default(&defaults);
		p = &defaults;
	}
	t0 = p->clock ? p->clock(p->clock_user) : 0.0;
	for (s = 0; s < CATACAL_DETECT_NSTAGES && rc == CATACAL_OK; s++) {
		switch (s) {
		case CATACAL_DETECT_STAGE_CLASSIFY:
			rc = catacal_detect_classify(img, pattern, p, ws, ws_bytes, result);
			break;
		case CATACAL_DETECT_STAGE_DISC:
			rc = catacal_detect_disc(img, pattern, p, ws, ws_bytes, result);
			break;
		case CATACAL_DETECT_STAGE_ANGULAR:
			rc = catacal_detect_angular(img, pattern, p, ws, ws_bytes, result);
			break;
		case CATACAL_DETECT_STAGE_LINES:
			rc = catacal_detect_lines(img, pattern, p, ws, ws_bytes, result);
			break;
		case CATACAL_DETECT_STAGE_CENTRE:
			rc = catacal_detect_centre(img, pattern, p, ws, ws_bytes, result);
			break;
		case CATACAL_DETECT_STAGE_RADIAL:
			rc = catacal_detect_radial(img, pattern, p, ws, ws_bytes, result);
			break;
		case CATACAL_DETECT_STAGE_ELLIPSES:
			rc = catacal_detect_ellipses(img, pattern, p, ws, ws_bytes, result);
			break;
		case CATACAL_DETECT_STAGE_INTERSECT:
			rc = catacal_detect_intersect(img, pattern, p, ws, ws_bytes, result, points,
			                              max_points);
			break;
		case CATACAL_DETECT_STAGE_MATCH:
			rc = catacal_detect_match(img, pattern, p, ws, ws_bytes, result, points,
			                          max_points);
			break;
		}
		t1 = p->clock ? p->clock(p->clock_user) : 0.0;
		result->seconds[s] = t1 - t0;
		t0 = t1;
		if (rc == CATACAL_OK && s != CATACAL_DETECT_STAGE_ANGULAR &&
		    s != CATACAL_DETECT_STAGE_RADIAL && s != CATACAL_DETECT_STAGE_LINES &&
		    s != CATACAL_DETECT_STAGE_ELLIPSES)
			debug_acc(p, s, img, result, 0, 0.0, 0.0, NULL, NULL, NULL);
	}
	if (rc != CATACAL_OK) {
		result->npoints = 0;
		if (result->status == CATACAL_OK) { /* argument errors before a stage began */
			result->status = rc;
			result->failed_stage = s - 1;
			result->detail = "invalid argument";
		}
	}
	return rc;
}

/* ---- pixel aspect ratio from the mirror rim ----------------------------------------- */

#define RIM_RAYS 180
#define RIM_AXIS (25.0 * CC_PI / 180.0)

/*
 * The paper's 2.2: with non-square pixels the mirror's circular rim images as an ellipse
 * whose vertical to horizontal diameter ratio is alpha_v / alpha_u. Along each ray, from
 * the image border inwards, the mount beyond the rim is uniformly dark: the rim is where
 * the ray first climbs out of that dark run by a clear step; its sub-pixel position is
 * the half-way crossing between the levels on both sides.
 */
int catacal_detect_rim_aspect(const struct catacal_image *img, const double centre[2],
                              double r_min, void *ws, size_t ws_bytes,
                              struct catacal_detect_ellipse *rim, double *aspect)
{
	struct ws w;
	struct catacal_detect_ellipse e;
	float prof[PROF_MAX * 8];
	int rc, k, n = 0, axes[2] = {0, 0};

	if (!img || !centre || !aspect || !cc_isfinite(centre[0]) || !cc_isfinite(centre[1]) ||
	    !(r_min >= 0.0))
		return CATACAL_E_INVAL;
	rc = catacal_image_check(img);
	if (rc)
		return rc;
	if (img->format != CATACAL_PIXFMT_GREY8)
		return CATACAL_E_IMAGE_FORMAT;
	rc = ws_get(img, ws, ws_bytes, &w);
	if (rc)
		return rc;
	for (k = 0; k < RIM_RAYS; k++) {
		double a = TWO_PI * k / RIM_RAYS, ux = cos(a), uy = sin(a), len, mount, inner, mid, t;
		int np, i, j;

		/* the ray from r_min to 1 px inside the border */
		len = 1e30;
		if (ux > 1e-12)
			len = (img->width - 2 - centre[0]) / ux;
		else if (ux < -1e-12)
			len = (1.0 - centre[0]) / ux;
		if (uy > 1e-12 && (img->height - 2 - centre[1]) / uy < len)
			len = (img->height - 2 - centre[1]) / uy;
		else if (uy < -1e-12 && (1.0 - centre[1]) / uy < len)
			len = (1.0 - centre[1]) / uy;
		np = (int)(len - r_min);
		if (np < 24)
			continue;
		if (np > PROF_MAX * 8)
			np = PROF_MAX * 8;
		if (!profile(img, centre[0], centre[1], ux, uy, len - (np - 1), 1.0, np, prof))
			continue;
		/* the dark run at the border end: the mount (its level: the outermost samples) */
		mount = 0.0;
		for (i = np - 4; i < np; i++)
			mount += prof[i];
		mount *= 0.25;
		for (j = np - 1; j > 0 && prof[j] < mount + 20.0; j--)
			;
		if (j < 8 || np - 1 - j < 4)
			continue; /* no dark run, or the rim is right at the border */
		inner = 0.0;
		for (i = j - 7; i <= j - 3; i++)
			inner += prof[i];
		inner /= 5.0;
		if (!(inner - mount > 40.0))
			continue; /* no clear step: an occluder or a dark scene inside the rim */
		mid = 0.5 * (inner + mount);
		for (i = j - 3; i < np - 1 && prof[i + 1] >= mid; i++)
			;
		if (i >= np - 1 || !(prof[i] > prof[i + 1]))
			continue;
		t = (len - (np - 1)) + i + (prof[i] - mid) / (prof[i] - prof[i + 1]);
		if (n >= w.scap)
			break;
		w.sxy[2 * n] = (float)(centre[0] + t * ux);
		w.sxy[2 * n + 1] = (float)(centre[1] + t * uy);
		/* near the axes (within 25 deg): what the diameters along u and v rest on */
		if (cc_fabs(angle_diff(a, 0.0)) < RIM_AXIS || cc_fabs(angle_diff(a, CC_PI)) < RIM_AXIS)
			axes[0]++;
		if (cc_fabs(angle_diff(a, 0.5 * CC_PI)) < RIM_AXIS ||
		    cc_fabs(angle_diff(a, 1.5 * CC_PI)) < RIM_AXIS)
			axes[1]++;
		n++;
	}
	if (n < RIM_RAYS / 4 || axes[0] < 4 || axes[1] < 4)
		return CATACAL_E_DETECT_RIM;
	memset(&e, 0, sizeof e);
	if (catacal_detect_fit_ellipse(w.sxy, n, NULL, 3.0, 0.0, w.scratch, &e, w.skeep) ||
	    e.inliers < RIM_RAYS / 4)
		return CATACAL_E_DETECT_RIM;
	e.samples = n;
	e.index = -1;
	/* half-height / half-width of (x - c)^T M (x - c) = 1 is sqrt(M11 / M22) */
	*aspect = cc_sqrt(e.m[0] / e.m[2]);
	if (rim)
		*rim = e;
	return CATACAL_OK;
}
