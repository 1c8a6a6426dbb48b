/*
 * The remap: options, the checks done once per call, and the portable C row kernels,
 * which are the reference every SIMD variant reproduces byte for byte.
 *
 * Entries are trusted (catacal_lut_check() vouches for them): a valid entry has its 2 x 2
 * footprint inside the source, so (U >> F) + 1 <= width - 1 and (V >> F) + 1 <= height - 1
 * and no kernel needs a bounds test per pixel. Checking every entry on every frame would
 * cost as much as the nearest-neighbour remap itself.
 */
#include "catacal/lut.h"

#include "remap_impl.h"

/*
 * The best variant this CPU runs. The core has no globals to cache it in, and asking the
 * CPU costs time (CPUID traps to the hypervisor in a virtual machine: 1.4 us measured),
 * so the answer is asked once where a caller keeps it: catacal_remap_options_default()
 * stores it in the options, which a caller builds once and passes with every frame. Only
 * CATACAL_SIMD_AUTO set by hand (or NULL options) asks again on every call.
 */
static enum catacal_simd best_variant(void)
{
	enum catacal_simd s = catacal__remap_x86_best();

	if (s != CATACAL_SIMD_NONE)
		return s;
	if (catacal__remap_neon_compiled())
		return CATACAL_SIMD_NEON;
	return CATACAL_SIMD_NONE;
}

void catacal_remap_options_default(struct catacal_remap_options *o)
{
	o->interp = CATACAL_INTERP_BILINEAR;
	o->simd = best_variant();
	o->fill[0] = o->fill[1] = o->fill[2] = 0;
}

const char *catacal_simd_name(enum catacal_simd s)
{
	switch (s) {
	case CATACAL_SIMD_AUTO: return "auto";
	case CATACAL_SIMD_NONE: return "c";
	case CATACAL_SIMD_SSE2: return "sse2";
	case CATACAL_SIMD_AVX2: return "avx2";
	case CATACAL_SIMD_NEON: return "neon";
	}
	return "unknown";
}

int catacal_simd_compiled(enum catacal_simd s)
{
	switch (s) {
	case CATACAL_SIMD_AUTO:
	case CATACAL_SIMD_NONE: return 1;
	case CATACAL_SIMD_SSE2:
	case CATACAL_SIMD_AVX2: return catacal__remap_x86_compiled(s);
	case CATACAL_SIMD_NEON: return catacal__remap_neon_compiled();
	}
	return 0;
}

int catacal_remap_options_check(const struct catacal_remap_options *o)
{
	if (!o)
		return CATACAL_E_INVAL;
	if (o->interp != CATACAL_INTERP_NEAREST && o->interp != CATACAL_INTERP_BILINEAR)
		return CATACAL_E_INVAL;
	if (!catacal_simd_compiled(o->simd))
		return (unsigned)o->simd <= (unsigned)CATACAL_SIMD_NEON ? CATACAL_E_UNSUPPORTED
		                                                        : CATACAL_E_INVAL;
	return CATACAL_OK;
}

/* ---- the portable kernels ------------------------------------------------------------ */

#define OUTSIDE CATACAL_LUT_OUTSIDE

static void g8_nearest(const struct cc_rk *k, const uint32_t *e, int n, uint8_t *out)
{
	const uint32_t half = (1u << (k->frac - 1)) * 0x10001u;
	const int f = k->frac;
	int i;

	for (i = 0; i < n; i++) {
		uint32_t v = e[i];

		if (v == OUTSIDE) {
			out[i] = k->fill[0];
			continue;
		}
		v += half; /* U + S/2 <= 65535: no carry into V */
		out[i] = k->src[(size_t)(v >> (16 + f)) * k->stride + ((v & 0xFFFFu) >> f)];
	}
}

/* one channel of the bilinear formula: a, b on the upper row, c, d below */
static inline uint8_t bilerp(uint32_t a, uint32_t b, uint32_t c, uint32_t d, uint32_t fx,
                             uint32_t fy, int f)
{
	const uint32_t s = 1u << f;
	uint32_t h0 = a * (s - fx) + b * fx, h1 = c * (s - fx) + d * fx;

	return (uint8_t)((h0 * (s - fy) + h1 * fy + (1u << (2 * f - 1))) >> (2 * f));
}

static void g8_bilinear(const struct cc_rk *k, const uint32_t *e, int n, uint8_t *out)
{
	const int f = k->frac;
	const uint32_t m = (1u << f) - 1u;
	const size_t st = k->stride;
	int i;

	for (i = 0; i < n; i++) {
		uint32_t v = e[i], U = v & 0xFFFFu, V = v >> 16;
		const uint8_t *p;

		if (v == OUTSIDE) {
			out[i] = k->fill[0];
			continue;
		}
		p = k->src + (size_t)(V >> f) * st + (U >> f);
		out[i] = bilerp(p[0], p[1], p[st], p[st + 1], U & m, V & m, f);
	}
}

static void rgb_nearest(const struct cc_rk *k, const uint32_t *e, int n, uint8_t *out)
{
	const uint32_t half = (1u << (k->frac - 1)) * 0x10001u;
	const int f = k->frac;
	int i;

	for (i = 0; i < n; i++, out += 3) {
		uint32_t v = e[i];
		const uint8_t *p;

		if (v == OUTSIDE) {
			out[0] = k->fill[0];
			out[1] = k->fill[1];
			out[2] = k->fill[2];
			continue;
		}
		v += half;
		p = k->src + (size_t)(v >> (16 + f)) * k->stride + 3 * ((v & 0xFFFFu) >> f);
		out[0] = p[0];
		out[1] = p[1];
		out[2] = p[2];
	}
}

static void rgb_bilinear(const struct cc_rk *k, const uint32_t *e, int n, uint8_t *out)
{
	const int f = k->frac;
	const uint32_t m = (1u << f) - 1u;
	const size_t st = k->stride;
	int i, c;

	for (i = 0; i < n; i++, out += 3) {
		uint32_t v = e[i], U = v & 0xFFFFu, V = v >> 16;
		const uint8_t *p;

		if (v == OUTSIDE) {
			out[0] = k->fill[0];
			out[1] = k->fill[1];
			out[2] = k->fill[2];
			continue;
		}
		p = k->src + (size_t)(V >> f) * st + 3 * (U >> f);
		for (c = 0; c < 3; c++)
			out[c] = bilerp(p[c], p[c + 3], p[st + c], p[st + c + 3], U & m, V & m, f);
	}
}

static void yuyv_g8_nearest(const struct cc_rk *k, const uint32_t *e, int n, uint8_t *out)
{
	const uint32_t half = (1u << (k->frac - 1)) * 0x10001u;
	const int f = k->frac;
	int i;

	for (i = 0; i < n; i++) {
		uint32_t v = e[i];

		if (v == OUTSIDE) {
			out[i] = k->fill[0];
			continue;
		}
		v += half;
		out[i] = k->src[(size_t)(v >> (16 + f)) * k->stride + 2 * ((v & 0xFFFFu) >> f)];
	}
}

static void yuyv_g8_bilinear(const struct cc_rk *k, const uint32_t *e, int n, uint8_t *out)
{
	const int f = k->frac;
	const uint32_t m = (1u << f) - 1u;
	const size_t st = k->stride;
	int i;

	for (i = 0; i < n; i++) {
		uint32_t v = e[i], U = v & 0xFFFFu, V = v >> 16;
		const uint8_t *p;

		if (v == OUTSIDE) {
			out[i] = k->fill[0];
			continue;
		}
		p = k->src + (size_t)(V >> f) * st + 2 * (U >> f);
		out[i] = bilerp(p[0], p[2], p[st], p[st + 2], U & m, V & m, f);
	}
}

static inline uint8_t clamp8(int32_t t)
{
	/* t is a value times 256: negatives are 0 whatever the rounding; written as selects
	 * (no branch: on camera data the sign is as unpredictable as the data) */
	t = t < 0 ? 0 : t >> 8;
	return (uint8_t)(t > 255 ? 255 : t);
}

/* BT.601 limited range (what V4L2 YUYV cameras send), the usual 8-bit integer form */
static inline void yuv_to_rgb(int y, int u, int v, uint8_t *out)
{
	int32_t c = y - 16, d = u - 128, e = v - 128;

	out[0] = clamp8(298 * c + 409 * e + 128);
	out[1] = clamp8(298 * c - 100 * d - 208 * e + 128);
	out[2] = clamp8(298 * c + 516 * d + 128);
}

static void yuyv_rgb_nearest(const struct cc_rk *k, const uint32_t *e, int n, uint8_t *out)
{
	const uint32_t half = (1u << (k->frac - 1)) * 0x10001u;
	const int f = k->frac;
	int i;

	for (i = 0; i < n; i++, out += 3) {
		uint32_t v = e[i], x;
		const uint8_t *row;

		if (v == OUTSIDE) {
			out[0] = k->fill[0];
			out[1] = k->fill[1];
			out[2] = k->fill[2];
			continue;
		}
		v += half;
		x = (v & 0xFFFFu) >> f;
		row = k->src + (size_t)(v >> (16 + f)) * k->stride;
		yuv_to_rgb(row[2 * x], row[4 * (x >> 1) + 1], row[4 * (x >> 1) + 3], out);
	}
}

static void yuyv_rgb_bilinear(const struct cc_rk *k, const uint32_t *e, int n, uint8_t *out)
{
	const int f = k->frac;
	const uint32_t m = (1u << f) - 1u;
	int i;

	for (i = 0; i < n; i++, out += 3) {
		uint32_t v = e[i], U = v & 0xFFFFu, V = v >> 16, x0, x1, fx, fy;
		const uint8_t *r0, *r1;
		uint8_t y, cu, cv;

		if (v == OUTSIDE) {
			out[0] = k->fill[0];
			out[1] = k->fill[1];
			out[2] = k->fill[2];
			continue;
		}
		x0 = U >> f;
		x1 = x0 + 1;
		fx = U & m;
		fy = V & m;
		r0 = k->src + (size_t)(V >> f) * k->stride;
		r1 = r0 + k->stride;
		/* every pixel carries the chroma of its pair: U at 4 (x / 2) + 1, V at + 3 */
		y = bilerp(r0[2 * x0], r0[2 * x1], r1[2 * x0], r1[2 * x1], fx, fy, f);
		cu = bilerp(r0[4 * (x0 >> 1) + 1], r0[4 * (x1 >> 1) + 1], r1[4 * (x0 >> 1) + 1],
		            r1[4 * (x1 >> 1) + 1], fx, fy, f);
		cv = bilerp(r0[4 * (x0 >> 1) + 3], r0[4 * (x1 >> 1) + 3], r1[4 * (x0 >> 1) + 3],
		            r1[4 * (x1 >> 1) + 3], fx, fy, f);
		yuv_to_rgb(y, cu, cv, out);
	}
}

/* RGBX32: four channels; an outside pixel is the fill colour with 0 in its fourth byte */
static void rgbx_nearest(const struct cc_rk *k, const uint32_t *e, int n, uint8_t *out)
{
	const uint32_t half = (1u << (k->frac - 1)) * 0x10001u;
	const int f = k->frac;
	int i;

	for (i = 0; i < n; i++, out += 4) {
		uint32_t v = e[i];

		if (v == OUTSIDE) {
			out[0] = k->fill[0];
			out[1] = k->fill[1];
			out[2] = k->fill[2];
			out[3] = 0;
			continue;
		}
		v += half;
		cc_memcpy(out, k->src + (size_t)(v >> (16 + f)) * k->stride + 4 * ((v & 0xFFFFu) >> f),
		          4);
	}
}

static void rgbx_bilinear(const struct cc_rk *k, const uint32_t *e, int n, uint8_t *out)
{
	const int f = k->frac;
	const uint32_t m = (1u << f) - 1u;
	const size_t st = k->stride;
	int i, c;

	for (i = 0; i < n; i++, out += 4) {
		uint32_t v = e[i], U = v & 0xFFFFu, V = v >> 16;
		const uint8_t *p;

		if (v == OUTSIDE) {
			out[0] = k->fill[0];
			out[1] = k->fill[1];
			out[2] = k->fill[2];
			out[3] = 0;
			continue;
		}
		p = k->src + (size_t)(V >> f) * st + 4 * (U >> f);
		for (c = 0; c < 4; c++)
			out[c] = bilerp(p[c], p[c + 4], p[st + c], p[st + c + 4], U & m, V & m, f);
	}
}

/*
 * YUYV -> YUYV: output pixels in pairs (n is even: a YUYV row's width). Each pixel's Y
 * is that of YUYV -> GREY8; the pair's U and V are those YUYV -> RGB24 gives its first
 * pixel (the second's when the first is outside); outside samples take the fill colour
 * in BT.601 (fill_yuv).
 */
static void yuyv_yuyv_nearest(const struct cc_rk *k, const uint32_t *e, int n, uint8_t *out)
{
	const uint32_t half = (1u << (k->frac - 1)) * 0x10001u;
	const int f = k->frac;
	int i, j;

	for (i = 0; i + 1 < n; i += 2, out += 4) {
		uint32_t c = e[i] != OUTSIDE ? e[i] : e[i + 1], x;
		const uint8_t *row;

		for (j = 0; j < 2; j++) {
			uint32_t v = e[i + j];

			if (v == OUTSIDE) {
				out[2 * j] = k->fill_yuv[0];
				continue;
			}
			v += half;
			out[2 * j] = k->src[(size_t)(v >> (16 + f)) * k->stride + 2 * ((v & 0xFFFFu) >> f)];
		}
		if (c == OUTSIDE) {
			out[1] = k->fill_yuv[1];
			out[3] = k->fill_yuv[2];
			continue;
		}
		c += half;
		x = (c & 0xFFFFu) >> f;
		row = k->src + (size_t)(c >> (16 + f)) * k->stride;
		out[1] = row[4 * (x >> 1) + 1];
		out[3] = row[4 * (x >> 1) + 3];
	}
}

static void yuyv_yuyv_bilinear(const struct cc_rk *k, const uint32_t *e, int n, uint8_t *out)
{
	const int f = k->frac;
	const uint32_t m = (1u << f) - 1u;
	const size_t st = k->stride;
	int i, j;

	for (i = 0; i + 1 < n; i += 2, out += 4) {
		uint32_t c = e[i] != OUTSIDE ? e[i] : e[i + 1], U, V, x0, x1, a0, a1;
		const uint8_t *r0, *r1;

		for (j = 0; j < 2; j++) {
			uint32_t v = e[i + j];
			const uint8_t *p;

			if (v == OUTSIDE) {
				out[2 * j] = k->fill_yuv[0];
				continue;
			}
			U = v & 0xFFFFu;
			V = v >> 16;
			p = k->src + (size_t)(V >> f) * st + 2 * (U >> f);
			out[2 * j] = bilerp(p[0], p[2], p[st], p[st + 2], U & m, V & m, f);
		}
		if (c == OUTSIDE) {
			out[1] = k->fill_yuv[1];
			out[3] = k->fill_yuv[2];
			continue;
		}
		U = c & 0xFFFFu;
		V = c >> 16;
		x0 = U >> f;
		x1 = x0 + 1;
		a0 = 4 * (x0 >> 1);
		a1 = 4 * (x1 >> 1);
		r0 = k->src + (size_t)(V >> f) * st;
		r1 = r0 + st;
		out[1] = bilerp(r0[a0 + 1], r0[a1 + 1], r1[a0 + 1], r1[a1 + 1], U & m, V & m, f);
		out[3] = bilerp(r0[a0 + 3], r0[a1 + 3], r1[a0 + 3], r1[a1 + 3], U & m, V & m, f);
	}
}

cc_row_fn catacal__remap_c_kernel(enum cc_kind kind)
{
	switch (kind) {
	case CC_G8_NEAREST: return g8_nearest;
	case CC_G8_BILINEAR: return g8_bilinear;
	case CC_RGB_NEAREST: return rgb_nearest;
	case CC_RGB_BILINEAR: return rgb_bilinear;
	case CC_YUYV_G8_NEAREST: return yuyv_g8_nearest;
	case CC_YUYV_G8_BILINEAR: return yuyv_g8_bilinear;
	case CC_YUYV_RGB_NEAREST: return yuyv_rgb_nearest;
	case CC_YUYV_RGB_BILINEAR: return yuyv_rgb_bilinear;
	case CC_RGBX_NEAREST: return rgbx_nearest;
	case CC_RGBX_BILINEAR: return rgbx_bilinear;
	case CC_YUYV_YUYV_NEAREST: return yuyv_yuyv_nearest;
	case CC_YUYV_YUYV_BILINEAR: return yuyv_yuyv_bilinear;
	}
	return g8_nearest;
}

/* ---- the driver ---------------------------------------------------------------------- */

static int kind_of(enum catacal_pixfmt in, enum catacal_pixfmt out, enum catacal_interp interp,
                   enum cc_kind *kind)
{
	int bl = interp == CATACAL_INTERP_BILINEAR;

	if (in == CATACAL_PIXFMT_GREY8 && out == CATACAL_PIXFMT_GREY8)
		*kind = bl ? CC_G8_BILINEAR : CC_G8_NEAREST;
	else if (in == CATACAL_PIXFMT_RGB24 && out == CATACAL_PIXFMT_RGB24)
		*kind = bl ? CC_RGB_BILINEAR : CC_RGB_NEAREST;
	else if (in == CATACAL_PIXFMT_YUYV && out == CATACAL_PIXFMT_GREY8)
		*kind = bl ? CC_YUYV_G8_BILINEAR : CC_YUYV_G8_NEAREST;
	else if (in == CATACAL_PIXFMT_YUYV && out == CATACAL_PIXFMT_RGB24)
		*kind = bl ? CC_YUYV_RGB_BILINEAR : CC_YUYV_RGB_NEAREST;
	else if (in == CATACAL_PIXFMT_RGBX32 && out == CATACAL_PIXFMT_RGBX32)
		*kind = bl ? CC_RGBX_BILINEAR : CC_RGBX_NEAREST;
	else if (in == CATACAL_PIXFMT_YUYV && out == CATACAL_PIXFMT_YUYV)
		*kind = bl ? CC_YUYV_YUYV_BILINEAR : CC_YUYV_YUYV_NEAREST;
	else
		return CATACAL_E_UNSUPPORTED;
	return CATACAL_OK;
}

/* BT.601 limited range from RGB, the usual 8-bit integer form (offsets keep sums >= 0) */
static void rgb_to_yuv(const uint8_t rgb[3], uint8_t yuv[3])
{
	const uint32_t r = rgb[0], g = rgb[1], b = rgb[2];

	yuv[0] = (uint8_t)((66 * r + 129 * g + 25 * b + 4224) >> 8);
	yuv[1] = (uint8_t)((32896 + 112 * b - 38 * r - 74 * g) >> 8);
	yuv[2] = (uint8_t)((32896 + 112 * r - 94 * g - 18 * b) >> 8);
}

static enum catacal_simd resolve(enum catacal_simd s)
{
	return s != CATACAL_SIMD_AUTO ? s : best_variant();
}

static cc_row_fn pick(enum catacal_simd s, enum cc_kind kind, size_t stride)
{
	cc_row_fn fn = NULL;

	s = resolve(s);
	switch (s) {
	case CATACAL_SIMD_SSE2:
	case CATACAL_SIMD_AVX2: fn = catacal__remap_x86_kernel(s, kind, stride); break;
	case CATACAL_SIMD_NEON: fn = catacal__remap_neon_kernel(kind, stride); break;
	case CATACAL_SIMD_AUTO:
	case CATACAL_SIMD_NONE: break;
	}
	return fn ? fn : catacal__remap_c_kernel(kind);
}

int catacal_remap_rows(const struct catacal_lut *lut, const struct catacal_image *src,
                       struct catacal_image *dst, int row_begin, int row_end,
                       const struct catacal_remap_options *o)
{
	struct catacal_remap_options def;
	struct cc_rk k;
	enum cc_kind kind;
	cc_row_fn fn;
	int rc, y;

	if (!lut || !lut->entries || !src || !dst)
		return CATACAL_E_INVAL;
	if (!o) {
		catacal_remap_options_default(&def);
		o = &def;
	}
	rc = catacal_remap_options_check(o);
	if (rc)
		return rc;
	rc = catacal_image_check(src);
	if (!rc)
		rc = catacal_image_check(dst);
	if (rc)
		return rc;
	if (lut->frac_bits != catacal_lut_frac_bits(lut->source.width, lut->source.height) ||
	    lut->width < 1 || lut->height < 1 || lut->width > CATACAL_LUT_MAX_DIM ||
	    lut->height > CATACAL_LUT_MAX_DIM)
		return CATACAL_E_LUT_SIZE;
	if (src->width != lut->source.width || src->height != lut->source.height ||
	    dst->width != lut->width || dst->height != lut->height)
		return CATACAL_E_LUT_MISMATCH;
	rc = kind_of(src->format, dst->format, o->interp, &kind);
	if (rc)
		return rc;
	if (row_begin < 0 || row_end > lut->height || row_begin > row_end)
		return CATACAL_E_INVAL;

	k.src = src->data;
	k.stride = (size_t)src->stride;
	k.bytes = catacal_image_bytes(src);
	k.frac = lut->frac_bits;
	k.fill[0] = o->fill[0];
	k.fill[1] = o->fill[1];
	k.fill[2] = o->fill[2];
	rgb_to_yuv(o->fill, k.fill_yuv);
	fn = pick(o->simd, kind, k.stride);
	for (y = row_begin; y < row_end; y++)
		fn(&k, lut->entries + (size_t)y * (size_t)lut->width, lut->width,
		   dst->data + (size_t)y * (size_t)dst->stride);
	return CATACAL_OK;
}

int catacal_remap(const struct catacal_lut *lut, const struct catacal_image *src,
                  struct catacal_image *dst, const struct catacal_remap_options *o)
{
	return catacal_remap_rows(lut, src, dst, 0, lut ? lut->height : 0, o);
}
