/*
 * x86 remap kernels: SSE2 (the x86-64 baseline) and AVX2 (hardware gathers), each giving
 * the bytes of the C kernels in remap.c exactly. Compiled with per-function target
 * attributes so the rest of the library keeps the baseline instruction set; the caller
 * picks AVX2 only where the CPU has it (catacal_simd_detect(), host).
 *
 * Bilinear arithmetic, 8 output pixels per step, for entries E = U | V << 16:
 *   offsets  x + y stride = pmaddwd(E >> F per 16-bit half, [bpp, stride])
 *   weights  fx, fy = low F bits of each half; [S - fx, fx] as (fx ^ 0xFF..) + S + 1
 *   rows     h0 = p00 (S - fx) + p01 fx and h1 likewise (<= 255 * 64, fits int16)
 *   result   (h0 (S - fy) + h1 fy + S^2 / 2) >> 2F   (pmaddwd then a shift)
 * The 16-bit multiply-add needs the stride to fit an int16: wider sources use the C kernel.
 *
 * Gathers: SSE2 has none; its kernels store the offsets and load the 2 x 2 footprint with
 * scalar loads. AVX2's vpgatherdd reads 4 bytes per lane where GREY8 needs 2, so a block
 * whose reads could pass the end of the source (the last row's last columns) is done by
 * the C kernel; the test is one compare per 8 pixels.
 */
#include <string.h>

#include "remap_impl.h"

#if (defined(__x86_64__) || defined(__i386__)) && defined(__GNUC__) && \
	!defined(CATACAL_NO_SIMD)

#include <immintrin.h>

#define OUTSIDE CATACAL_LUT_OUTSIDE

/* ---- SSE2 ---------------------------------------------------------------------------- */

/* The 2 x 2 footprint of one pixel as bytes p00 p01 p10 p11 (GREY8, or YUYV Y samples). */
static inline uint32_t quad(const uint8_t *p, size_t st, int yuyv)
{
	uint16_t a, b;

	if (yuyv)
		return (uint32_t)p[0] | (uint32_t)p[2] << 8 | (uint32_t)p[st] << 16 |
		       (uint32_t)p[st + 2] << 24;
	memcpy(&a, p, 2);
	memcpy(&b, p + st, 2);
	return (uint32_t)a | (uint32_t)b << 16; /* little-endian: p[0] is the low byte */
}

__attribute__((target("sse2"))) static inline void
sse2_bilinear(const struct cc_rk *k, const uint32_t *e, int n, uint8_t *out, int yuyv)
{
	const int f = k->frac, s = 1 << f, bpp = yuyv ? 2 : 1;
	const size_t st = k->stride;
	const __m128i cnt = _mm_cvtsi32_si128(f), cnt2 = _mm_cvtsi32_si128(2 * f);
	const __m128i fmask = _mm_set1_epi32((s - 1) * 0x10001);
	const __m128i mul = _mm_set1_epi32((int)(st << 16) | bpp);
	const __m128i xorw = _mm_set1_epi32(0xFFFF), addw = _mm_set1_epi32(s + 1);
	const __m128i rnd = _mm_set1_epi32(1 << (2 * f - 1)), ones = _mm_set1_epi32(-1);
	const __m128i zero = _mm_setzero_si128(), fillv = _mm_set1_epi32(k->fill[0]);
	int i, j;

	for (i = 0; i + 8 <= n; i += 8) {
		__m128i ev[2], res[2];
		uint32_t off[8], q[8];

		ev[0] = _mm_loadu_si128((const __m128i *)(const void *)(e + i));
		ev[1] = _mm_loadu_si128((const __m128i *)(const void *)(e + i + 4));
		for (j = 0; j < 2; j++) {
			__m128i o = _mm_cmpeq_epi32(ev[j], ones);
			__m128i of = _mm_madd_epi16(_mm_srl_epi16(ev[j], cnt), mul);

			_mm_storeu_si128((__m128i *)(void *)(off + 4 * j), _mm_andnot_si128(o, of));
		}
		for (j = 0; j < 8; j++)
			q[j] = quad(k->src + off[j], st, yuyv);
		for (j = 0; j < 2; j++) {
			__m128i o = _mm_cmpeq_epi32(ev[j], ones);
			__m128i p = _mm_loadu_si128((const __m128i *)(const void *)(q + 4 * j));
			__m128i fr = _mm_and_si128(ev[j], fmask);
			__m128i wx, wy, lo, hi, h, r;

			/* [S - fx, fx] per pixel, then doubled for the two rows */
			wx = _mm_shufflehi_epi16(_mm_shufflelo_epi16(fr, 0xA0), 0xA0);
			wx = _mm_add_epi16(_mm_xor_si128(wx, xorw), addw);
			lo = _mm_madd_epi16(_mm_unpacklo_epi8(p, zero), _mm_unpacklo_epi32(wx, wx));
			hi = _mm_madd_epi16(_mm_unpackhi_epi8(p, zero), _mm_unpackhi_epi32(wx, wx));
			h = _mm_packs_epi32(lo, hi); /* [h0, h1] per pixel */
			wy = _mm_shufflehi_epi16(_mm_shufflelo_epi16(fr, 0xF5), 0xF5);
			wy = _mm_add_epi16(_mm_xor_si128(wy, xorw), addw);
			r = _mm_srl_epi32(_mm_add_epi32(_mm_madd_epi16(h, wy), rnd), cnt2);
			res[j] = _mm_or_si128(_mm_andnot_si128(o, r), _mm_and_si128(o, fillv));
		}
		res[0] = _mm_packs_epi32(res[0], res[1]);
		_mm_storel_epi64((__m128i *)(void *)(out + i), _mm_packus_epi16(res[0], res[0]));
	}
	if (i < n)
		cc_remap_c_kernel(yuyv ? CC_YUYV_G8_BILINEAR : CC_G8_BILINEAR)(k, e + i, n - i,
		                                                              out + i);
}

__attribute__((target("sse2"))) static void
sse2_g8_bilinear(const struct cc_rk *k, const uint32_t *e, int n, uint8_t *out)
{
	sse2_bilinear(k, e, n, out, 0);
}

__attribute__((target("sse2"))) static void
sse2_yuyv_g8_bilinear(const struct cc_rk *k, const uint32_t *e, int n, uint8_t *out)
{
	sse2_bilinear(k, e, n, out, 1);
}

/* nearest: offsets 8 at a time in SIMD, scalar byte loads, outside pixels patched after */
__attribute__((target("sse2"))) static inline void
sse2_nearest(const struct cc_rk *k, const uint32_t *e, int n, uint8_t *out, int yuyv)
{
	const int f = k->frac, bpp = yuyv ? 2 : 1;
	const __m128i cnt = _mm_cvtsi32_si128(f);
	const __m128i half = _mm_set1_epi32((1 << (f - 1)) * 0x10001);
	const __m128i mul = _mm_set1_epi32((int)(k->stride << 16) | bpp);
	const __m128i ones = _mm_set1_epi32(-1);
	const uint8_t *src = k->src;
	int i, j;

	for (i = 0; i + 8 <= n; i += 8) {
		__m128i e0 = _mm_loadu_si128((const __m128i *)(const void *)(e + i));
		__m128i e1 = _mm_loadu_si128((const __m128i *)(const void *)(e + i + 4));
		__m128i o0 = _mm_cmpeq_epi32(e0, ones), o1 = _mm_cmpeq_epi32(e1, ones);
		uint32_t off[8];
		int m;

		e0 = _mm_madd_epi16(_mm_srl_epi16(_mm_add_epi16(e0, half), cnt), mul);
		e1 = _mm_madd_epi16(_mm_srl_epi16(_mm_add_epi16(e1, half), cnt), mul);
		_mm_storeu_si128((__m128i *)(void *)off, _mm_andnot_si128(o0, e0));
		_mm_storeu_si128((__m128i *)(void *)(off + 4), _mm_andnot_si128(o1, e1));
		for (j = 0; j < 8; j++)
			out[i + j] = src[off[j]];
		m = _mm_movemask_epi8(_mm_packs_epi32(o0, o1));
		if (m)
			for (j = 0; j < 8; j++)
				if (m & (1 << (2 * j)))
					out[i + j] = k->fill[0];
	}
	if (i < n)
		cc_remap_c_kernel(yuyv ? CC_YUYV_G8_NEAREST : CC_G8_NEAREST)(k, e + i, n - i,
		                                                            out + i);
}

__attribute__((target("sse2"))) static void
sse2_g8_nearest(const struct cc_rk *k, const uint32_t *e, int n, uint8_t *out)
{
	sse2_nearest(k, e, n, out, 0);
}

__attribute__((target("sse2"))) static void
sse2_yuyv_g8_nearest(const struct cc_rk *k, const uint32_t *e, int n, uint8_t *out)
{
	sse2_nearest(k, e, n, out, 1);
}

/* ---- AVX2 ---------------------------------------------------------------------------- */

/* last offset from which a 4-byte read (and one a stride below, for bilinear) stays
 * inside the source; -1 if none does */
static inline int gather_limit(const struct cc_rk *k, int rows)
{
	long long lim = (long long)k->bytes - 4 - (rows > 1 ? (long long)k->stride : 0);

	return lim < 0 ? -1 : (int)lim;
}

__attribute__((target("avx2"))) static inline void
avx2_bilinear(const struct cc_rk *k, const uint32_t *e, int n, uint8_t *out, int yuyv)
{
	const int f = k->frac, s = 1 << f, bpp = yuyv ? 2 : 1;
	const enum cc_kind kind = yuyv ? CC_YUYV_G8_BILINEAR : CC_G8_BILINEAR;
	const size_t st = k->stride;
	const __m128i cnt = _mm_cvtsi32_si128(f), cnt2 = _mm_cvtsi32_si128(2 * f);
	const __m256i fmask = _mm256_set1_epi32((s - 1) * 0x10001);
	const __m256i mul = _mm256_set1_epi32((int)(st << 16) | bpp);
	const __m256i lim = _mm256_set1_epi32(gather_limit(k, 2));
	/* fx into all four bytes of its dword; fy into both words */
	const __m256i shx = _mm256_setr_epi8(0, 0, 0, 0, 4, 4, 4, 4, 8, 8, 8, 8, 12, 12, 12, 12,
	                                     0, 0, 0, 0, 4, 4, 4, 4, 8, 8, 8, 8, 12, 12, 12, 12);
	const __m256i shy = _mm256_setr_epi8(2, -1, 2, -1, 6, -1, 6, -1, 10, -1, 10, -1, 14, -1,
	                                     14, -1, 2, -1, 2, -1, 6, -1, 6, -1, 10, -1, 10, -1,
	                                     14, -1, 14, -1);
	/* YUYV: Y samples at bytes 0 and 2 of each gathered dword, upper row to bytes 0-1,
	 * lower row to bytes 2-3 */
	const __m256i yt = _mm256_setr_epi8(0, 2, -1, -1, 4, 6, -1, -1, 8, 10, -1, -1, 12, 14,
	                                    -1, -1, 0, 2, -1, -1, 4, 6, -1, -1, 8, 10, -1, -1,
	                                    12, 14, -1, -1);
	const __m256i yb = _mm256_setr_epi8(-1, -1, 0, 2, -1, -1, 4, 6, -1, -1, 8, 10, -1, -1,
	                                    12, 14, -1, -1, 0, 2, -1, -1, 4, 6, -1, -1, 8, 10,
	                                    -1, -1, 12, 14);
	const __m256i xorb = _mm256_set1_epi32(0x00FF00FF), addb = _mm256_set1_epi32((s + 1) * 0x10001);
	const __m256i xorw = _mm256_set1_epi32(0xFFFF), addw = _mm256_set1_epi32(s + 1);
	const __m256i low16 = _mm256_set1_epi32(0xFFFF);
	const __m256i rnd = _mm256_set1_epi32(1 << (2 * f - 1)), ones = _mm256_set1_epi32(-1);
	const __m256i fillv = _mm256_set1_epi32(k->fill[0]);
	const int *top = (const int *)(const void *)k->src;
	const int *bot = (const int *)(const void *)(k->src + st);
	int i;

	for (i = 0; i + 8 <= n; i += 8) {
		__m256i ev = _mm256_loadu_si256((const __m256i *)(const void *)(e + i));
		__m256i o = _mm256_cmpeq_epi32(ev, ones);
		__m256i off = _mm256_andnot_si256(o, _mm256_madd_epi16(_mm256_srl_epi16(ev, cnt), mul));
		__m256i t, b, p, fr, wx, wy, r;
		__m128i w;

		if (_mm256_movemask_epi8(_mm256_cmpgt_epi32(off, lim))) {
			cc_remap_c_kernel(kind)(k, e + i, 8, out + i);
			continue;
		}
		t = _mm256_i32gather_epi32(top, off, 1);
		b = _mm256_i32gather_epi32(bot, off, 1);
		if (yuyv)
			p = _mm256_or_si256(_mm256_shuffle_epi8(t, yt), _mm256_shuffle_epi8(b, yb));
		else
			p = _mm256_or_si256(_mm256_and_si256(t, low16), _mm256_slli_epi32(b, 16));
		fr = _mm256_and_si256(ev, fmask);
		wx = _mm256_shuffle_epi8(fr, shx);
		wx = _mm256_add_epi8(_mm256_xor_si256(wx, xorb), addb); /* S-fx, fx, S-fx, fx */
		wy = _mm256_shuffle_epi8(fr, shy);
		wy = _mm256_add_epi16(_mm256_xor_si256(wy, xorw), addw); /* S-fy, fy */
		r = _mm256_madd_epi16(_mm256_maddubs_epi16(p, wx), wy);
		r = _mm256_srl_epi32(_mm256_add_epi32(r, rnd), cnt2);
		r = _mm256_blendv_epi8(r, fillv, o);
		w = _mm_packs_epi32(_mm256_castsi256_si128(r), _mm256_extracti128_si256(r, 1));
		_mm_storel_epi64((__m128i *)(void *)(out + i), _mm_packus_epi16(w, w));
	}
	if (i < n)
		cc_remap_c_kernel(kind)(k, e + i, n - i, out + i);
}

__attribute__((target("avx2"))) static void
avx2_g8_bilinear(const struct cc_rk *k, const uint32_t *e, int n, uint8_t *out)
{
	avx2_bilinear(k, e, n, out, 0);
}

__attribute__((target("avx2"))) static void
avx2_yuyv_g8_bilinear(const struct cc_rk *k, const uint32_t *e, int n, uint8_t *out)
{
	avx2_bilinear(k, e, n, out, 1);
}

__attribute__((target("avx2"))) static inline void
avx2_nearest(const struct cc_rk *k, const uint32_t *e, int n, uint8_t *out, int yuyv)
{
	const int f = k->frac, bpp = yuyv ? 2 : 1;
	const enum cc_kind kind = yuyv ? CC_YUYV_G8_NEAREST : CC_G8_NEAREST;
	const __m128i cnt = _mm_cvtsi32_si128(f);
	const __m256i half = _mm256_set1_epi32((1 << (f - 1)) * 0x10001);
	const __m256i mul = _mm256_set1_epi32((int)(k->stride << 16) | bpp);
	const __m256i lim = _mm256_set1_epi32(gather_limit(k, 1));
	const __m256i ones = _mm256_set1_epi32(-1), byte = _mm256_set1_epi32(0xFF);
	const __m256i fillv = _mm256_set1_epi32(k->fill[0]);
	const int *src = (const int *)(const void *)k->src;
	int i;

	for (i = 0; i + 8 <= n; i += 8) {
		__m256i ev = _mm256_loadu_si256((const __m256i *)(const void *)(e + i));
		__m256i o = _mm256_cmpeq_epi32(ev, ones), off, g;
		__m128i w;

		off = _mm256_srl_epi16(_mm256_add_epi16(ev, half), cnt);
		off = _mm256_andnot_si256(o, _mm256_madd_epi16(off, mul));
		if (_mm256_movemask_epi8(_mm256_cmpgt_epi32(off, lim))) {
			cc_remap_c_kernel(kind)(k, e + i, 8, out + i);
			continue;
		}
		g = _mm256_and_si256(_mm256_i32gather_epi32(src, off, 1), byte);
		g = _mm256_blendv_epi8(g, fillv, o);
		w = _mm_packs_epi32(_mm256_castsi256_si128(g), _mm256_extracti128_si256(g, 1));
		_mm_storel_epi64((__m128i *)(void *)(out + i), _mm_packus_epi16(w, w));
	}
	if (i < n)
		cc_remap_c_kernel(kind)(k, e + i, n - i, out + i);
}

__attribute__((target("avx2"))) static void
avx2_g8_nearest(const struct cc_rk *k, const uint32_t *e, int n, uint8_t *out)
{
	avx2_nearest(k, e, n, out, 0);
}

__attribute__((target("avx2"))) static void
avx2_yuyv_g8_nearest(const struct cc_rk *k, const uint32_t *e, int n, uint8_t *out)
{
	avx2_nearest(k, e, n, out, 1);
}

int cc_remap_x86_compiled(enum catacal_simd simd)
{
	return simd == CATACAL_SIMD_SSE2 || simd == CATACAL_SIMD_AVX2;
}

cc_row_fn cc_remap_x86_kernel(enum catacal_simd simd, enum cc_kind kind, size_t stride)
{
	if (stride > 32767) /* the offsets' multiply-add takes the stride as an int16 */
		return NULL;
	if (simd == CATACAL_SIMD_AVX2) {
		switch (kind) {
		case CC_G8_NEAREST: return avx2_g8_nearest;
		case CC_G8_BILINEAR: return avx2_g8_bilinear;
		case CC_YUYV_G8_NEAREST: return avx2_yuyv_g8_nearest;
		case CC_YUYV_G8_BILINEAR: return avx2_yuyv_g8_bilinear;
		default: break;
		}
	}
	if (simd == CATACAL_SIMD_SSE2 || simd == CATACAL_SIMD_AVX2) {
		switch (kind) {
		case CC_G8_NEAREST: return sse2_g8_nearest;
		case CC_G8_BILINEAR: return sse2_g8_bilinear;
		case CC_YUYV_G8_NEAREST: return sse2_yuyv_g8_nearest;
		case CC_YUYV_G8_BILINEAR: return sse2_yuyv_g8_bilinear;
		default: break;
		}
	}
	return NULL;
}

#else /* no x86 SIMD in this build */

int cc_remap_x86_compiled(enum catacal_simd simd)
{
	(void)simd;
	return 0;
}

cc_row_fn cc_remap_x86_kernel(enum catacal_simd simd, enum cc_kind kind, size_t stride)
{
	(void)simd;
	(void)kind;
	(void)stride;
	return NULL;
}

#endif
