/*
 * Views and the lookup-table builders (see catacal/lut.h for the geometry and the entry
 * layout).
 *
 * Two computations of the same mapping live here on purpose. catacal_lut_map() is the
 * reference: catacal_view_ray() (the view's definition, written as plainly as possible)
 * followed by catacal_model_project_mirror(). The builders compute the same numbers the
 * fast way: the panoramas are separable (a radius per row from the elevation, a cosine and
 * a sine per column), the perspective and ground views have rays affine in the output
 * position and need one square root and one division per pixel, computed 4 (AVX2) or 8
 * (AVX-512) pixels at a time where the CPU has them, with the scalar loop's operations in
 * its order, so the entries are the same bits on every CPU. The tests compare the two
 * computations entry by entry.
 */
#include <string.h>

#include "catacal/lut.h"

#include "cmath.h"
#include "lut_int.h"

#define DEG (CC_PI / 180.0)

/* columns per block in the panorama builders: the block's cosines and sines sit on the
 * stack (2 x 128 doubles = 2 KiB) */
#define PANO_BLOCK 128

void catacal_view_pano_default(struct catacal_view_pano *v)
{
	v->width = 1440;
	v->height = 0;
	v->azimuth_start = CC_PI;
	v->azimuth_range = 2.0 * CC_PI;
	v->elev_min = -50.0 * DEG;
	v->elev_max = 20.0 * DEG;
	v->flip = 0;
}

void catacal_view_equirect_default(struct catacal_view_equirect *v)
{
	v->width = 1440;
	v->height = 0;
	v->azimuth_start = CC_PI;
	v->azimuth_range = 2.0 * CC_PI;
	v->elev_min = -50.0 * DEG;
	v->elev_max = 20.0 * DEG;
	v->flip = 0;
}

void catacal_view_perspective_default(struct catacal_view_perspective *v)
{
	v->width = 640;
	v->height = 480;
	v->yaw = 0.0;
	v->pitch = 0.0;
	v->roll = 0.0;
	v->hfov = 90.0 * DEG;
}

void catacal_view_ground_default(struct catacal_view_ground *v)
{
	v->camera_height_mm = 300.0;
	v->extent_mm = 2000.0;
	v->mm_per_px = 5.0;
	v->heading = 0.0;
}

static int dim_ok(int n)
{
	return n >= 1 && n <= CATACAL_LUT_MAX_DIM;
}

/* height of a panorama with square pixels at the horizon, or 0 if out of range */
static int auto_height(int width, double span, double range)
{
	double h = (double)width * span / range + 0.5;

	if (!(h >= 1.0))
		return 1;
	if (h > (double)CATACAL_LUT_MAX_DIM)
		return 0;
	return (int)h;
}

static int pano_height(const struct catacal_view_pano *v)
{
	if (v->height)
		return v->height;
	return auto_height(v->width, tan(v->elev_max) - tan(v->elev_min), v->azimuth_range);
}

static int equirect_height(const struct catacal_view_equirect *v)
{
	if (v->height)
		return v->height;
	return auto_height(v->width, v->elev_max - v->elev_min, v->azimuth_range);
}

static int ground_size(const struct catacal_view_ground *v)
{
	double n = v->extent_mm / v->mm_per_px + 0.5;

	if (!(n >= 1.0) || n > (double)CATACAL_LUT_MAX_DIM)
		return 0;
	return (int)n;
}

static int azimuths_ok(int width, int height, double start, double range, int flip)
{
	return dim_ok(width) && (height == 0 || dim_ok(height)) && cc_isfinite(start) &&
	       cc_isfinite(range) && range > 0.0 && range <= 2.0 * CC_PI + 1e-12 &&
	       (flip == 0 || flip == 1);
}

int catacal_view_pano_check(const struct catacal_view_pano *v)
{
	const double lim = CC_PI / 2.0 - 1e-3;

	if (!v)
		return CATACAL_E_INVAL;
	if (!azimuths_ok(v->width, v->height, v->azimuth_start, v->azimuth_range, v->flip))
		return CATACAL_E_LUT_VIEW;
	if (!cc_isfinite(v->elev_min) || !cc_isfinite(v->elev_max) || !(v->elev_min > -lim) ||
	    !(v->elev_max < lim) || !(v->elev_max > v->elev_min))
		return CATACAL_E_LUT_VIEW;
	if (pano_height(v) == 0)
		return CATACAL_E_LUT_VIEW;
	return CATACAL_OK;
}

int catacal_view_equirect_check(const struct catacal_view_equirect *v)
{
	const double lim = CC_PI / 2.0 + 1e-12;

	if (!v)
		return CATACAL_E_INVAL;
	if (!azimuths_ok(v->width, v->height, v->azimuth_start, v->azimuth_range, v->flip))
		return CATACAL_E_LUT_VIEW;
	if (!cc_isfinite(v->elev_min) || !cc_isfinite(v->elev_max) || !(v->elev_min >= -lim) ||
	    !(v->elev_max <= lim) || !(v->elev_max > v->elev_min))
		return CATACAL_E_LUT_VIEW;
	if (equirect_height(v) == 0)
		return CATACAL_E_LUT_VIEW;
	return CATACAL_OK;
}

int catacal_view_perspective_check(const struct catacal_view_perspective *v)
{
	if (!v)
		return CATACAL_E_INVAL;
	if (!dim_ok(v->width) || !dim_ok(v->height) || !cc_isfinite(v->yaw) ||
	    !cc_isfinite(v->pitch) || !cc_isfinite(v->roll) || !cc_isfinite(v->hfov))
		return CATACAL_E_LUT_VIEW;
	if (!(cc_fabs(v->pitch) <= CC_PI / 2.0 + 1e-12) || !(v->hfov >= 1.0 * DEG - 1e-12) ||
	    !(v->hfov <= 170.0 * DEG + 1e-12))
		return CATACAL_E_LUT_VIEW;
	return CATACAL_OK;
}

int catacal_view_ground_check(const struct catacal_view_ground *v)
{
	if (!v)
		return CATACAL_E_INVAL;
	if (!cc_isfinite(v->camera_height_mm) || !cc_isfinite(v->extent_mm) ||
	    !cc_isfinite(v->mm_per_px) || !cc_isfinite(v->heading) ||
	    !(v->camera_height_mm > 0.0) || !(v->extent_mm > 0.0) || !(v->mm_per_px > 0.0))
		return CATACAL_E_LUT_VIEW;
	if (ground_size(v) == 0)
		return CATACAL_E_LUT_VIEW;
	return CATACAL_OK;
}

int catacal_view_check(const struct catacal_view *v)
{
	if (!v)
		return CATACAL_E_INVAL;
	switch (v->kind) {
	case CATACAL_VIEW_PANO: return catacal_view_pano_check(&v->u.pano);
	case CATACAL_VIEW_EQUIRECT: return catacal_view_equirect_check(&v->u.equirect);
	case CATACAL_VIEW_PERSPECTIVE: return catacal_view_perspective_check(&v->u.perspective);
	case CATACAL_VIEW_GROUND: return catacal_view_ground_check(&v->u.ground);
	}
	return CATACAL_E_LUT_VIEW;
}

const char *catacal_view_kind_name(enum catacal_view_kind kind)
{
	switch (kind) {
	case CATACAL_VIEW_PANO: return "pano";
	case CATACAL_VIEW_EQUIRECT: return "equirect";
	case CATACAL_VIEW_PERSPECTIVE: return "perspective";
	case CATACAL_VIEW_GROUND: return "ground";
	}
	return "unknown";
}

int catacal_view_size(const struct catacal_view *v, int *width, int *height)
{
	int rc = catacal_view_check(v);

	*width = *height = 0;
	if (rc)
		return rc;
	switch (v->kind) {
	case CATACAL_VIEW_PANO:
		*width = v->u.pano.width;
		*height = pano_height(&v->u.pano);
		break;
	case CATACAL_VIEW_EQUIRECT:
		*width = v->u.equirect.width;
		*height = equirect_height(&v->u.equirect);
		break;
	case CATACAL_VIEW_PERSPECTIVE:
		*width = v->u.perspective.width;
		*height = v->u.perspective.height;
		break;
	case CATACAL_VIEW_GROUND:
		*width = *height = ground_size(&v->u.ground);
		break;
	}
	return CATACAL_OK;
}

/* azimuth of column position x of a panorama of the given width */
static double column_azimuth(double x, int width, double start, double range, int flip)
{
	if (flip)
		x = (double)(width - 1) - x;
	return start - (x + 0.5) * range / (double)width;
}

/* The axes of the virtual camera in R_c: right, down, forward (lut.h). */
static void perspective_axes(const struct catacal_view_perspective *v, double right[3],
                             double down[3], double fwd[3])
{
	double cy = cos(v->yaw), sy = sin(v->yaw), cp = cos(v->pitch), sp = sin(v->pitch);
	double cr = cos(v->roll), sr = sin(v->roll);
	double r0[3], d0[3];
	int i;

	fwd[0] = cp * cy;
	fwd[1] = cp * sy;
	fwd[2] = sp;
	r0[0] = sy;
	r0[1] = -cy;
	r0[2] = 0.0;
	/* d0 = fwd x r0 */
	d0[0] = fwd[1] * r0[2] - fwd[2] * r0[1];
	d0[1] = fwd[2] * r0[0] - fwd[0] * r0[2];
	d0[2] = fwd[0] * r0[1] - fwd[1] * r0[0];
	/* roll by the right-hand rule about fwd: r0 turns towards d0 */
	for (i = 0; i < 3; i++) {
		right[i] = cr * r0[i] + sr * d0[i];
		down[i] = cr * d0[i] - sr * r0[i];
	}
}

static double perspective_focal(const struct catacal_view_perspective *v)
{
	return 0.5 * (double)v->width / tan(0.5 * v->hfov);
}

/* map axes of the ground view in R_c: up (heading) and right (heading - pi/2) */
static void ground_axes(const struct catacal_view_ground *v, double up[3], double right[3])
{
	up[0] = cos(v->heading);
	up[1] = sin(v->heading);
	up[2] = 0.0;
	right[0] = up[1];
	right[1] = -up[0];
	right[2] = 0.0;
}

int catacal_view_ray(const struct catacal_view *v, double x, double y, double ray[3])
{
	int w, h, rc = catacal_view_size(v, &w, &h);
	double phi, e, t, c, n;

	ray[0] = ray[1] = ray[2] = 0.0;
	if (rc)
		return rc;
	switch (v->kind) {
	case CATACAL_VIEW_PANO: {
		const struct catacal_view_pano *p = &v->u.pano;
		double tmax = tan(p->elev_max), tmin = tan(p->elev_min);

		phi = column_azimuth(x, w, p->azimuth_start, p->azimuth_range, p->flip);
		t = tmax - (y + 0.5) * (tmax - tmin) / (double)h;
		e = atan(t);
		ray[0] = cos(e) * cos(phi);
		ray[1] = cos(e) * sin(phi);
		ray[2] = sin(e);
		break;
	}
	case CATACAL_VIEW_EQUIRECT: {
		const struct catacal_view_equirect *p = &v->u.equirect;

		phi = column_azimuth(x, w, p->azimuth_start, p->azimuth_range, p->flip);
		e = p->elev_max - (y + 0.5) * (p->elev_max - p->elev_min) / (double)h;
		ray[0] = cos(e) * cos(phi);
		ray[1] = cos(e) * sin(phi);
		ray[2] = sin(e);
		break;
	}
	case CATACAL_VIEW_PERSPECTIVE: {
		const struct catacal_view_perspective *p = &v->u.perspective;
		double right[3], down[3], fwd[3], f = perspective_focal(p), a, b;
		int i;

		perspective_axes(p, right, down, fwd);
		a = (x - 0.5 * (double)(w - 1)) / f;
		b = (y - 0.5 * (double)(h - 1)) / f;
		for (i = 0; i < 3; i++)
			ray[i] = fwd[i] + a * right[i] + b * down[i];
		n = cc_sqrt(ray[0] * ray[0] + ray[1] * ray[1] + ray[2] * ray[2]);
		for (i = 0; i < 3; i++)
			ray[i] /= n;
		break;
	}
	case CATACAL_VIEW_GROUND: {
		const struct catacal_view_ground *p = &v->u.ground;
		double up[3], right[3], mr, mu;
		int i;

		ground_axes(p, up, right);
		c = 0.5 * (double)(w - 1);
		mr = (x - c) * p->mm_per_px;
		mu = (c - y) * p->mm_per_px;
		for (i = 0; i < 2; i++)
			ray[i] = mu * up[i] + mr * right[i];
		ray[2] = -p->camera_height_mm;
		break;
	}
	}
	return CATACAL_OK;
}

void catacal_lut_source_default(struct catacal_lut_source *s, int width, int height)
{
	s->width = width;
	s->height = height;
	s->rim_radius_px = 0.0;
	s->disc_radius_px = 0.0;
}

int catacal_lut_frac_bits(int src_width, int src_height)
{
	int big = src_width > src_height ? src_width : src_height;

	if (src_width < 2 || src_height < 2 || big > CATACAL_LUT_MAX_SRC_DIM)
		return 0;
	if (big <= 1024)
		return 6;
	if (big <= 2048)
		return 5;
	return 4;
}

int catacal_lut_source_check(const struct catacal_lut_source *s)
{
	if (!s)
		return CATACAL_E_INVAL;
	if (catacal_lut_frac_bits(s->width, s->height) == 0)
		return CATACAL_E_LUT_SIZE;
	if (!cc_isfinite(s->rim_radius_px) || !cc_isfinite(s->disc_radius_px) ||
	    !(s->disc_radius_px >= 0.0) ||
	    (s->rim_radius_px > 0.0 && !(s->rim_radius_px > s->disc_radius_px)))
		return CATACAL_E_LUT_VIEW;
	return CATACAL_OK;
}

uint64_t catacal_lut_model_hash(const struct catacal_model *m)
{
	const double v[5] = {m->u0, m->v0, m->k, m->alpha, m->aspect};
	uint64_t h = 14695981039346656037ull, bits;
	int i, b;

	for (i = 0; i < 5 + (catacal_model_has_lens(m) ? 4 : 0); i++) {
		memcpy(&bits, i < 5 ? &v[i] : &m->lens[i - 5], sizeof bits);
		for (b = 0; b < 8; b++) {
			h ^= (bits >> (8 * b)) & 0xFFu;
			h *= 1099511628211ull;
		}
	}
	return h;
}

int catacal_lut_map(const struct catacal_model *m, const struct catacal_lut_source *src,
                    const struct catacal_view *view, double x, double y, double px[2],
                    int *where)
{
	struct enc e;
	double ray[3], du, dv;
	int rc, wh;

	px[0] = px[1] = 0.0;
	if (where)
		*where = CATACAL_LUT_MISS;
	rc = catacal_model_check(m);
	if (!rc)
		rc = catacal_lut_source_check(src);
	if (!rc)
		rc = catacal_view_ray(view, x, y, ray);
	if (rc)
		return rc;
	rc = catacal_model_project_mirror(m, ray, px);
	if (rc == CATACAL_E_POINT_ABOVE_ASYMPTOTE || rc == CATACAL_E_LENS_FOLD) {
		px[0] = px[1] = 0.0;
		return CATACAL_OK; /* MISS (the lens folds over there: no pixel sees it) */
	}
	if (rc)
		return rc;
	enc_init(&e, m, src, catacal_lut_frac_bits(src->width, src->height));
	du = px[0] - m->u0;
	dv = (px[1] - m->v0) / m->aspect;
	wh = radius_where(&e, du * du + dv * dv);
	if (wh == CATACAL_LUT_INSIDE &&
	    encode(&e, px[0] * e.s + 0.5, px[1] * e.s + 0.5) == CATACAL_LUT_OUTSIDE)
		wh = CATACAL_LUT_BORDER;
	if (where)
		*where = wh;
	return CATACAL_OK;
}

/* ---- builders ------------------------------------------------------------------------ */

static void fill_outside(uint32_t *row, int n)
{
	int i;

	for (i = 0; i < n; i++)
		row[i] = CATACAL_LUT_OUTSIDE;
}

/*
 * Panoramas (cylindrical and equirectangular): row y sees elevation e_y, whose image
 * radius is r_y = alpha cos e / (s - (k - 1) sin e) (catacal_model_elevation_radius());
 * column x sees azimuth phi_x; the source pixel is (u0 + r cos phi, v0 + aspect r sin phi).
 * tan_rows selects rows linear in tan(e) (cylindrical) rather than in e.
 */
static void build_panorama(const struct catacal_model *m, const struct enc *e, int w, int h,
                           double start, double range, int flip, double top, double bottom,
                           int tan_rows, uint32_t *entries)
{
	double cs[PANO_BLOCK], sn[PANO_BLOCK];
	int x0, x, y, n;

	for (x0 = 0; x0 < w; x0 += PANO_BLOCK) {
		n = w - x0 < PANO_BLOCK ? w - x0 : PANO_BLOCK;
		for (x = 0; x < n; x++) {
			double phi = column_azimuth((double)(x0 + x), w, start, range, flip);

			cs[x] = cos(phi);
			sn[x] = sin(phi);
		}
		for (y = 0; y < h; y++) {
			uint32_t *row = entries + (size_t)y * (size_t)w + (size_t)x0;
			double t = top - ((double)y + 0.5) * (top - bottom) / (double)h;
			double elev = tan_rows ? atan(t) : t, r, ru, rv;

			if (catacal_model_elevation_radius(m, elev, &r) != CATACAL_OK ||
			    radius_where(e, r * r) != CATACAL_LUT_INSIDE) {
				fill_outside(row, n);
				continue;
			}
			ru = r * e->s;
			rv = r * m->aspect * e->s;
			for (x = 0; x < n; x++)
				row[x] = encode(e, e->u0s + ru * cs[x], e->v0s + rv * sn[x]);
		}
	}
}

/*
 * build_planar()'s row loop, 4 pixels per step in AVX2 doubles: the same IEEE operations
 * in the same order (no FMA: the target is "avx2" only; sqrt and division are correctly
 * rounded in both; the division by S^2, a power of two, is a multiplication by its exact
 * inverse), so the entries are identical to the scalar loop's, bit for bit. NaN fails
 * every ordered comparison, as in the scalar tests. The row's tail (fewer than 4 pixels)
 * is left to the caller.
 */
#if defined(__x86_64__) && defined(__GNUC__) && !defined(CATACAL_NO_SIMD)
#include <immintrin.h>

#include "remap_impl.h"

#define PLANAR_AVX2 1

struct planar {
	double sk, k, k1, k2, as, aa, inv_s2;
};

__attribute__((target("avx2"))) static int planar_row_avx2(const struct planar *c,
                                                           const struct enc *e,
                                                           const double ry[3],
                                                           const double dx[3], int w,
                                                           uint32_t *row)
{
	const __m256d zero = _mm256_setzero_pd(), step = _mm256_set1_pd(4.0);
	const __m256d dx0 = _mm256_set1_pd(dx[0]), dx1 = _mm256_set1_pd(dx[1]);
	const __m256d dx2 = _mm256_set1_pd(dx[2]), r0 = _mm256_set1_pd(ry[0]);
	const __m256d r1 = _mm256_set1_pd(ry[1]), r2v = _mm256_set1_pd(ry[2]);
	const __m256d kk = _mm256_set1_pd(c->k), k2 = _mm256_set1_pd(c->k2);
	const __m256d sk = _mm256_set1_pd(c->sk), k1 = _mm256_set1_pd(c->k1);
	const __m256d as = _mm256_set1_pd(c->as), aa = _mm256_set1_pd(c->aa);
	const __m256d is2 = _mm256_set1_pd(c->inv_s2), rim2 = _mm256_set1_pd(e->rim2);
	const __m256d disc2 = _mm256_set1_pd(e->disc2), u0s = _mm256_set1_pd(e->u0s);
	const __m256d v0s = _mm256_set1_pd(e->v0s), umax = _mm256_set1_pd(e->umax);
	const __m256d vmax = _mm256_set1_pd(e->vmax);
	const __m128i outside = _mm_set1_epi32(-1);
	const int rim = e->rim2 >= 0.0;
	__m256d xv = _mm256_setr_pd(0.0, 1.0, 2.0, 3.0);
	int x;

	for (x = 0; x + 4 <= w; x += 4, xv = _mm256_add_pd(xv, step)) {
		__m256d X = _mm256_add_pd(r0, _mm256_mul_pd(xv, dx0));
		__m256d Y = _mm256_add_pd(r1, _mm256_mul_pd(xv, dx1));
		__m256d Z = _mm256_add_pd(r2v, _mm256_mul_pd(xv, dx2));
		__m256d h2 = _mm256_add_pd(_mm256_mul_pd(X, X), _mm256_mul_pd(Y, Y));
		__m256d rho2 = _mm256_add_pd(h2, _mm256_mul_pd(Z, Z)), q, rr, a, b, bad, ok;
		__m128i ia, ib, ent;

		/* (Z > 0 && Z Z k >= rho2 (k - 2)) || !(rho2 > 0) */
		bad = _mm256_and_pd(_mm256_cmp_pd(Z, zero, _CMP_GT_OQ),
		                    _mm256_cmp_pd(_mm256_mul_pd(_mm256_mul_pd(Z, Z), kk),
		                                  _mm256_mul_pd(rho2, k2), _CMP_GE_OQ));
		bad = _mm256_or_pd(bad, _mm256_cmp_pd(rho2, zero, _CMP_NGT_UQ));
		q = _mm256_div_pd(as, _mm256_sub_pd(_mm256_mul_pd(sk, _mm256_sqrt_pd(rho2)),
		                                    _mm256_mul_pd(k1, Z)));
		rr = _mm256_mul_pd(_mm256_mul_pd(_mm256_mul_pd(h2, q), q), is2);
		if (rim)
			bad = _mm256_or_pd(bad, _mm256_cmp_pd(rr, rim2, _CMP_GT_OQ));
		bad = _mm256_or_pd(bad, _mm256_cmp_pd(rr, disc2, _CMP_LT_OQ));
		a = _mm256_add_pd(u0s, _mm256_mul_pd(q, X));
		b = _mm256_add_pd(v0s, _mm256_mul_pd(_mm256_mul_pd(aa, q), Y));
		ok = _mm256_and_pd(_mm256_cmp_pd(a, zero, _CMP_GE_OQ), _mm256_cmp_pd(a, umax, _CMP_LT_OQ));
		ok = _mm256_and_pd(ok, _mm256_cmp_pd(b, zero, _CMP_GE_OQ));
		ok = _mm256_and_pd(ok, _mm256_cmp_pd(b, vmax, _CMP_LT_OQ));
		ok = _mm256_andnot_pd(bad, ok);
		/* where not ok the conversions may be garbage: replaced by OUTSIDE */
		ia = _mm256_cvttpd_epi32(_mm256_and_pd(a, ok));
		ib = _mm256_cvttpd_epi32(_mm256_and_pd(b, ok));
		ent = _mm_or_si128(ia, _mm_slli_epi32(ib, 16));
		{
			__m256i okl = _mm256_castpd_si256(ok);
			/* the low dword of each 64-bit mask, in order */
			__m128i m = _mm_castps_si128(_mm_shuffle_ps(
				_mm_castsi128_ps(_mm256_castsi256_si128(okl)),
				_mm_castsi128_ps(_mm256_extracti128_si256(okl, 1)), 0x88));

			ent = _mm_or_si128(_mm_and_si128(m, ent), _mm_andnot_si128(m, outside));
		}
		_mm_storeu_si128((__m128i *)(void *)(row + x), ent);
	}
	return x;
}

/* the same, 8 pixels per step in AVX-512 (masks for the tests): 2.2x the AVX2 rows on the
 * development machine (AMD EPYC, Zen 4: the 512-bit square root and division pay) */
__attribute__((target("avx512f,avx512dq,avx512vl"))) static int
planar_row_avx512(const struct planar *c, const struct enc *e, const double ry[3],
                  const double dx[3], int w, uint32_t *row)
{
	const __m512d zero = _mm512_setzero_pd(), step = _mm512_set1_pd(8.0);
	const __m512d dx0 = _mm512_set1_pd(dx[0]), dx1 = _mm512_set1_pd(dx[1]);
	const __m512d dx2 = _mm512_set1_pd(dx[2]), r0 = _mm512_set1_pd(ry[0]);
	const __m512d r1 = _mm512_set1_pd(ry[1]), r2v = _mm512_set1_pd(ry[2]);
	const __m512d kk = _mm512_set1_pd(c->k), k2 = _mm512_set1_pd(c->k2);
	const __m512d sk = _mm512_set1_pd(c->sk), k1 = _mm512_set1_pd(c->k1);
	const __m512d as = _mm512_set1_pd(c->as), aa = _mm512_set1_pd(c->aa);
	const __m512d is2 = _mm512_set1_pd(c->inv_s2), rim2 = _mm512_set1_pd(e->rim2);
	const __m512d disc2 = _mm512_set1_pd(e->disc2), u0s = _mm512_set1_pd(e->u0s);
	const __m512d v0s = _mm512_set1_pd(e->v0s), umax = _mm512_set1_pd(e->umax);
	const __m512d vmax = _mm512_set1_pd(e->vmax);
	const __m256i outside = _mm256_set1_epi32(-1);
	const int rim = e->rim2 >= 0.0;
	__m512d xv = _mm512_setr_pd(0.0, 1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0);
	int x;

	for (x = 0; x + 8 <= w; x += 8, xv = _mm512_add_pd(xv, step)) {
		__m512d X = _mm512_add_pd(r0, _mm512_mul_pd(xv, dx0));
		__m512d Y = _mm512_add_pd(r1, _mm512_mul_pd(xv, dx1));
		__m512d Z = _mm512_add_pd(r2v, _mm512_mul_pd(xv, dx2));
		__m512d h2 = _mm512_add_pd(_mm512_mul_pd(X, X), _mm512_mul_pd(Y, Y));
		__m512d rho2 = _mm512_add_pd(h2, _mm512_mul_pd(Z, Z)), q, rr, a, b;
		__mmask8 bad, ok;
		__m256i ent;

		bad = _mm512_cmp_pd_mask(Z, zero, _CMP_GT_OQ) &
		      _mm512_cmp_pd_mask(_mm512_mul_pd(_mm512_mul_pd(Z, Z), kk), _mm512_mul_pd(rho2, k2),
		                         _CMP_GE_OQ);
		bad |= _mm512_cmp_pd_mask(rho2, zero, _CMP_NGT_UQ);
		q = _mm512_div_pd(as, _mm512_sub_pd(_mm512_mul_pd(sk, _mm512_sqrt_pd(rho2)),
		                                    _mm512_mul_pd(k1, Z)));
		rr = _mm512_mul_pd(_mm512_mul_pd(_mm512_mul_pd(h2, q), q), is2);
		if (rim)
			bad |= _mm512_cmp_pd_mask(rr, rim2, _CMP_GT_OQ);
		bad |= _mm512_cmp_pd_mask(rr, disc2, _CMP_LT_OQ);
		a = _mm512_add_pd(u0s, _mm512_mul_pd(q, X));
		b = _mm512_add_pd(v0s, _mm512_mul_pd(_mm512_mul_pd(aa, q), Y));
		ok = _mm512_cmp_pd_mask(a, zero, _CMP_GE_OQ) & _mm512_cmp_pd_mask(a, umax, _CMP_LT_OQ) &
		     _mm512_cmp_pd_mask(b, zero, _CMP_GE_OQ) & _mm512_cmp_pd_mask(b, vmax, _CMP_LT_OQ) &
		     (__mmask8)~bad;
		ent = _mm256_or_si256(
			_mm512_cvttpd_epi32(_mm512_maskz_mov_pd(ok, a)),
			_mm256_slli_epi32(_mm512_cvttpd_epi32(_mm512_maskz_mov_pd(ok, b)), 16));
		ent = _mm256_mask_mov_epi32(outside, ok, ent);
		_mm256_storeu_si256((__m256i *)(void *)(row + x), ent);
	}
	return x;
}
#endif

/*
 * Perspective and ground views: the ray of pixel (x, y) is o + x dx + y dy (R_c, any
 * scale). Projection (DESIGN.md 3) with the asymptote test done explicitly.
 */
/* simd: 2 to run the rows through planar_row_avx512(), 1 through planar_row_avx2() (what
 * the CPU has), 0 for the scalar loop only */
static void build_planar(const struct catacal_model *m, const struct enc *e, int w, int h,
                         const double o[3], const double dx[3], const double dy[3],
                         uint32_t *entries, int simd)
{
	const double sk = cc_sqrt(m->k * (m->k - 2.0)), k1 = m->k - 1.0, k2 = m->k - 2.0;
	const double as = m->alpha * e->s, aa = m->aspect;
	int x, y;
#ifdef PLANAR_AVX2
	const struct planar c = {sk, m->k, k1, k2, as, aa, 1.0 / (e->s * e->s)};
#else
	(void)simd;
#endif

	for (y = 0; y < h; y++) {
		uint32_t *row = entries + (size_t)y * (size_t)w;
		double ry[3];

		ry[0] = o[0] + (double)y * dy[0];
		ry[1] = o[1] + (double)y * dy[1];
		ry[2] = o[2] + (double)y * dy[2];
		x = 0;
#ifdef PLANAR_AVX2
		if (simd == 2)
			x = planar_row_avx512(&c, e, ry, dx, w, row);
		else if (simd == 1)
			x = planar_row_avx2(&c, e, ry, dx, w, row);
#endif
		for (; x < w; x++) {
			double X = ry[0] + (double)x * dx[0], Y = ry[1] + (double)x * dx[1];
			double Z = ry[2] + (double)x * dx[2];
			double h2 = X * X + Y * Y, rho2 = h2 + Z * Z, q, r2;

			/* valid iff Z / rho < sqrt((k - 2) / k); rho2 == 0 is the focus itself */
			if ((Z > 0.0 && Z * Z * m->k >= rho2 * k2) || !(rho2 > 0.0)) {
				row[x] = CATACAL_LUT_OUTSIDE;
				continue;
			}
			q = as / (sk * cc_sqrt(rho2) - k1 * Z);
			r2 = h2 * q * q / (e->s * e->s);
			if (radius_where(e, r2) != CATACAL_LUT_INSIDE) {
				row[x] = CATACAL_LUT_OUTSIDE;
				continue;
			}
			row[x] = encode(e, e->u0s + q * X, e->v0s + aa * q * Y);
		}
	}
}

/*
 * A model with a camera lens: the fast builders above inline the lens-free projection, so
 * every entry is catacal_lut_map()'s, the view's ray projected through the lens.
 */
static void build_generic(const struct catacal_model *m, const struct enc *e,
                          const struct catacal_lut_source *src, const struct catacal_view *view,
                          int w, int h, uint32_t *entries)
{
	int x, y, where;
	double px[2];

	for (y = 0; y < h; y++)
		for (x = 0; x < w; x++) {
			uint32_t *q = entries + (size_t)y * (size_t)w + (size_t)x;

			*q = CATACAL_LUT_OUTSIDE;
			if (catacal_lut_map(m, src, view, (double)x, (double)y, px, &where) ==
			        CATACAL_OK &&
			    where == CATACAL_LUT_INSIDE)
				*q = encode(e, px[0] * e->s + 0.5, px[1] * e->s + 0.5);
		}
}

int catacal_lut_build(const struct catacal_model *m, const struct catacal_lut_source *src,
                      const struct catacal_view *view, uint32_t *entries,
                      size_t entries_bytes, struct catacal_lut *lut)
{
	struct enc e;
	int w, h, rc, fb, simd = 0;

	if (!m || !src || !view || !entries || !lut)
		return CATACAL_E_INVAL;
	rc = catacal_model_check(m);
	if (rc)
		return rc;
	rc = catacal_lut_source_check(src);
	if (rc)
		return rc;
	rc = catacal_view_size(view, &w, &h);
	if (rc)
		return rc;
	/* w, h <= 8192: the product fits size_t everywhere catacal builds */
	if (entries_bytes / sizeof(uint32_t) < (size_t)w * (size_t)h)
		return CATACAL_E_BUFFER;
	fb = catacal_lut_frac_bits(src->width, src->height);
	enc_init(&e, m, src, fb);
#ifdef PLANAR_AVX2
	if (view->kind == CATACAL_VIEW_PERSPECTIVE || view->kind == CATACAL_VIEW_GROUND)
		simd = catacal__x86_avx512() ? 2 : catacal__remap_x86_best() == CATACAL_SIMD_AVX2;
#endif

	if (catacal_model_has_lens(m))
		build_generic(m, &e, src, view, w, h, entries);
	else
	switch (view->kind) {
	case CATACAL_VIEW_PANO: {
		const struct catacal_view_pano *p = &view->u.pano;

		build_panorama(m, &e, w, h, p->azimuth_start, p->azimuth_range, p->flip,
		               tan(p->elev_max), tan(p->elev_min), 1, entries);
		break;
	}
	case CATACAL_VIEW_EQUIRECT: {
		const struct catacal_view_equirect *p = &view->u.equirect;

		build_panorama(m, &e, w, h, p->azimuth_start, p->azimuth_range, p->flip,
		               p->elev_max, p->elev_min, 0, entries);
		break;
	}
	case CATACAL_VIEW_PERSPECTIVE: {
		const struct catacal_view_perspective *p = &view->u.perspective;
		double right[3], down[3], fwd[3], o[3], dx[3], dy[3], f = perspective_focal(p);
		double cx = 0.5 * (double)(w - 1), cy = 0.5 * (double)(h - 1);
		int i;

		perspective_axes(p, right, down, fwd);
		for (i = 0; i < 3; i++) {
			dx[i] = right[i] / f;
			dy[i] = down[i] / f;
			o[i] = fwd[i] - cx * dx[i] - cy * dy[i];
		}
		build_planar(m, &e, w, h, o, dx, dy, entries, simd);
		break;
	}
	case CATACAL_VIEW_GROUND: {
		const struct catacal_view_ground *p = &view->u.ground;
		double up[3], right[3], o[3], dx[3], dy[3], c = 0.5 * (double)(w - 1);
		int i;

		ground_axes(p, up, right);
		for (i = 0; i < 3; i++) {
			dx[i] = p->mm_per_px * right[i];
			dy[i] = -p->mm_per_px * up[i];
			o[i] = -c * dx[i] - c * dy[i];
		}
		o[2] = -p->camera_height_mm;
		build_planar(m, &e, w, h, o, dx, dy, entries, simd);
		break;
	}
	}

	lut_record(lut, src, view, w, h, fb, catacal_lut_model_hash(m), entries);
	return CATACAL_OK;
}

int catacal_lut_build_pano(const struct catacal_model *m, const struct catacal_lut_source *src,
                           const struct catacal_view_pano *view, uint32_t *entries,
                           size_t entries_bytes, struct catacal_lut *lut)
{
	struct catacal_view v;

	if (!view)
		return CATACAL_E_INVAL;
	v.kind = CATACAL_VIEW_PANO;
	v.u.pano = *view;
	return catacal_lut_build(m, src, &v, entries, entries_bytes, lut);
}

int catacal_lut_build_equirect(const struct catacal_model *m,
                               const struct catacal_lut_source *src,
                               const struct catacal_view_equirect *view, uint32_t *entries,
                               size_t entries_bytes, struct catacal_lut *lut)
{
	struct catacal_view v;

	if (!view)
		return CATACAL_E_INVAL;
	v.kind = CATACAL_VIEW_EQUIRECT;
	v.u.equirect = *view;
	return catacal_lut_build(m, src, &v, entries, entries_bytes, lut);
}

int catacal_lut_build_perspective(const struct catacal_model *m,
                                  const struct catacal_lut_source *src,
                                  const struct catacal_view_perspective *view,
                                  uint32_t *entries, size_t entries_bytes,
                                  struct catacal_lut *lut)
{
	struct catacal_view v;

	if (!view)
		return CATACAL_E_INVAL;
	v.kind = CATACAL_VIEW_PERSPECTIVE;
	v.u.perspective = *view;
	return catacal_lut_build(m, src, &v, entries, entries_bytes, lut);
}

int catacal_lut_build_ground(const struct catacal_model *m,
                             const struct catacal_lut_source *src,
                             const struct catacal_view_ground *view, uint32_t *entries,
                             size_t entries_bytes, struct catacal_lut *lut)
{
	struct catacal_view v;

	if (!view)
		return CATACAL_E_INVAL;
	v.kind = CATACAL_VIEW_GROUND;
	v.u.ground = *view;
	return catacal_lut_build(m, src, &v, entries, entries_bytes, lut);
}

int catacal_lut_decode(const struct catacal_lut *lut, uint32_t entry, double px[2])
{
	uint32_t umax = (uint32_t)(lut->source.width - 1) << lut->frac_bits;
	uint32_t vmax = (uint32_t)(lut->source.height - 1) << lut->frac_bits;
	double s = (double)(1 << lut->frac_bits);

	px[0] = px[1] = 0.0;
	if (entry == CATACAL_LUT_OUTSIDE || (entry & 0xFFFFu) >= umax || (entry >> 16) >= vmax)
		return 0;
	px[0] = (double)(entry & 0xFFFFu) / s;
	px[1] = (double)(entry >> 16) / s;
	return 1;
}

int catacal_lut_check(const struct catacal_lut *lut, size_t *bad_index)
{
	uint32_t umax, vmax;
	size_t i, n;
	int w, h, rc;

	if (bad_index)
		*bad_index = 0;
	if (!lut || !lut->entries)
		return CATACAL_E_INVAL;
	rc = catacal_lut_source_check(&lut->source);
	if (rc)
		return rc;
	if (!dim_ok(lut->width) || !dim_ok(lut->height) ||
	    lut->frac_bits != catacal_lut_frac_bits(lut->source.width, lut->source.height))
		return CATACAL_E_LUT_SIZE;
	rc = catacal_view_size(&lut->view, &w, &h);
	if (rc)
		return rc;
	if (w != lut->width || h != lut->height)
		return CATACAL_E_LUT_SIZE;
	umax = (uint32_t)(lut->source.width - 1) << lut->frac_bits;
	vmax = (uint32_t)(lut->source.height - 1) << lut->frac_bits;
	n = (size_t)lut->width * (size_t)lut->height;
	for (i = 0; i < n; i++) {
		uint32_t e = lut->entries[i];

		if (e != CATACAL_LUT_OUTSIDE && ((e & 0xFFFFu) >= umax || (e >> 16) >= vmax)) {
			if (bad_index)
				*bad_index = i;
			return CATACAL_E_LUT_ENTRY;
		}
	}
	return CATACAL_OK;
}
