/*
 * x86-64 remap kernels: SSE2 (the x86-64 baseline) and AVX2, each giving the bytes of the
 * C kernels in remap.c exactly. Compiled with per-function target attributes so the rest
 * of the library keeps the baseline instruction set; the caller picks AVX2 only where the
 * CPU has it (catacal_simd_detect(), host).
 *
 * Per 8 output pixels, for entries E = U | V << 16:
 *   offsets  x + y stride = pmaddwd(E >> F per 16-bit half, [bpp, stride]), outside -> 0
 *   loads    the offsets go to general registers two at a time (movq) and the 2 x 2
 *            footprints are read with scalar loads, packed two pixels per 64-bit register
 *   weights  fx, fy = low F bits of each half; [S - fx, fx] as (fx ^ 0xFF..) + S + 1
 *   rows     h0 = p00 (S - fx) + p01 fx and h1 likewise (<= 255 * 64, fits int16):
 *            pmaddubsw (AVX2) or pmaddwd on unpacked bytes (SSE2)
 *   result   (h0 (S - fy) + h1 fy + S^2 / 2) >> 2F   (pmaddwd then a shift)
 * The 16-bit multiply-add needs the stride to fit an int16: wider sources use the C kernel.
 *
 * Why no vpgatherdd: measured on the development machine (AMD EPYC, 640x480 -> 1440x360),
 * scalar loads fed from movq beat AVX2 gathers, 1550 against 1200 Mpx/s for bilinear and
 * 3000 against 2400 for nearest, and they read exactly the footprint where a gather reads
 * 4 bytes per lane (which would pass the end of the frame on its last row).
 */
#include "remap_impl.h"

#if defined(__x86_64__) && defined(__GNUC__) && !defined(CATACAL_NO_SIMD)

#include <cpuid.h>
#include <immintrin.h>

#define OUTSIDE CATACAL_LUT_OUTSIDE

/* the 2 x 2 footprint of one pixel as bytes p00 p01 p10 p11 (GREY8, or YUYV Y samples) */
static inline uint32_t quad(const uint8_t *p, size_t st, int yuyv)
{
	uint16_t a, b;

	if (yuyv)
		return (uint32_t)p[0] | (uint32_t)p[2] << 8 | (uint32_t)p[st] << 16 |
		       (uint32_t)p[st + 2] << 24;
	cc_memcpy(&a, p, 2); /* little-endian: p[0] is the low byte */
	cc_memcpy(&b, p + st, 2);
	return (uint32_t)a | (uint32_t)b << 16;
}

/* footprints of the two pixels whose offsets are the halves of @p off2 */
static inline uint64_t quad2(const uint8_t *src, size_t st, uint64_t off2, int yuyv)
{
	return (uint64_t)quad(src + (uint32_t)off2, st, yuyv) |
	       (uint64_t)quad(src + (off2 >> 32), st, yuyv) << 32;
}

/*
 * nearest: the bytes at 8 offsets (spilled from SIMD to the stack and read back two per
 * 64-bit load: the loop is bound by its memory operations, and a pair load saves one per
 * two pixels) as one 64-bit store, then the outside pixels' fill (their offsets are 0).
 * Measured against the plain gather, both loops aligned to 64 bytes (tests/bench): 1.08x
 * best, 1.18x median (SSE2); one 32-bit load per offset gave 0.87 - 0.96x.
 */
static inline void byte8_store(const uint8_t *src, const uint64_t *off, unsigned outside,
                               uint8_t fill, uint8_t *out)
{
	uint64_t q0 = off[0], q1 = off[1], q2 = off[2], q3 = off[3];
	uint64_t w = (uint64_t)src[(uint32_t)q0] | (uint64_t)src[q0 >> 32] << 8 |
	             (uint64_t)src[(uint32_t)q1] << 16 | (uint64_t)src[q1 >> 32] << 24 |
	             (uint64_t)src[(uint32_t)q2] << 32 | (uint64_t)src[q2 >> 32] << 40 |
	             (uint64_t)src[(uint32_t)q3] << 48 | (uint64_t)src[q3 >> 32] << 56;

	cc_memcpy(out, &w, 8);
	for (; outside; outside &= outside - 1)
		out[__builtin_ctz(outside)] = fill;
}

/* nearest YUYV: the 4 bytes of the pairs at the offsets in @p off2 (two pixels) */
static inline uint64_t pair2(const uint8_t *src, uint64_t off2)
{
	uint32_t a, b;

	cc_memcpy(&a, src + (uint32_t)off2, 4);
	cc_memcpy(&b, src + (off2 >> 32), 4);
	return (uint64_t)a | (uint64_t)b << 32;
}

/* ---- SSE2 ---------------------------------------------------------------------------- */

__attribute__((target("sse2"))) static inline uint64_t sse2_lo64(__m128i v)
{
	return (uint64_t)_mm_cvtsi128_si64(v);
}

__attribute__((target("sse2"))) static inline uint64_t sse2_hi64(__m128i v)
{
	return (uint64_t)_mm_cvtsi128_si64(_mm_unpackhi_epi64(v, v));
}

/* 4 pixels of sse2_bilinear() at entries @p ev: their values as dwords, the fill outside */
__attribute__((target("sse2"))) static CC_ALWAYS_INLINE __m128i
sse2_bilinear4(const uint8_t *src, size_t st, int f, __m128i ev, int yuyv, __m128i fillv)
{
	const int s = 1 << f, bpp = yuyv ? 2 : 1;
	const __m128i cnt = _mm_cvtsi32_si128(f), cnt2 = _mm_cvtsi32_si128(2 * f);
	const __m128i fmask = _mm_set1_epi32((s - 1) * 0x10001);
	const __m128i mul = _mm_set1_epi32((int)(st << 16) | bpp);
	const __m128i xorw = _mm_set1_epi32(0xFFFF), addw = _mm_set1_epi32(s + 1);
	const __m128i rnd = _mm_set1_epi32(1 << (2 * f - 1)), ones = _mm_set1_epi32(-1);
	const __m128i zero = _mm_setzero_si128();
	__m128i o = _mm_cmpeq_epi32(ev, ones);
	__m128i of = _mm_andnot_si128(o, _mm_madd_epi16(_mm_srl_epi16(ev, cnt), mul));
	__m128i fr = _mm_and_si128(ev, fmask), p, wx, wy, lo, hi, h, r;

	p = _mm_set_epi64x((long long)quad2(src, st, sse2_hi64(of), yuyv),
	                   (long long)quad2(src, st, sse2_lo64(of), yuyv));
	/* [S - fx, fx] per pixel, then doubled for the two rows */
	wx = _mm_shufflehi_epi16(_mm_shufflelo_epi16(fr, 0xA0), 0xA0);
	wx = _mm_add_epi16(_mm_xor_si128(wx, xorw), addw);
	lo = _mm_madd_epi16(_mm_unpacklo_epi8(p, zero), _mm_unpacklo_epi32(wx, wx));
	hi = _mm_madd_epi16(_mm_unpackhi_epi8(p, zero), _mm_unpackhi_epi32(wx, wx));
	h = _mm_packs_epi32(lo, hi); /* [h0, h1] per pixel */
	wy = _mm_shufflehi_epi16(_mm_shufflelo_epi16(fr, 0xF5), 0xF5);
	wy = _mm_add_epi16(_mm_xor_si128(wy, xorw), addw);
	r = _mm_srl_epi32(_mm_add_epi32(_mm_madd_epi16(h, wy), rnd), cnt2);
	return _mm_or_si128(_mm_andnot_si128(o, r), _mm_and_si128(o, fillv));
}

__attribute__((target("sse2"))) static CC_ALWAYS_INLINE void
sse2_bilinear(const struct cc_rk *k, const uint32_t *e, int n, uint8_t *out, int yuyv)
{
	const uint8_t *src = k->src; /* locals: the stores to out may alias *k */
	const size_t st = k->stride;
	const int f = k->frac;
	const __m128i fillv = _mm_set1_epi32(k->fill[0]);
	int i, j;

	for (i = 0; i + 8 <= n; i += 8) {
		__m128i res[2];

		for (j = 0; j < 2; j++)
			res[j] = sse2_bilinear4(
				src, st, f, _mm_loadu_si128((const __m128i *)(const void *)(e + i + 4 * j)),
				yuyv, fillv);
		res[0] = _mm_packs_epi32(res[0], res[1]);
		_mm_storel_epi64((__m128i *)(void *)(out + i), _mm_packus_epi16(res[0], res[0]));
	}
	if (i < n)
		catacal__remap_c_kernel(yuyv ? CC_YUYV_G8_BILINEAR : CC_G8_BILINEAR)(k, e + i, n - i,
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

/* nearest: offsets in SIMD, scalar byte loads gathered into one 64-bit store */
__attribute__((target("sse2"))) static CC_ALWAYS_INLINE void
sse2_nearest(const struct cc_rk *k, const uint32_t *e, int n, uint8_t *out, int yuyv)
{
	const int f = k->frac, bpp = yuyv ? 2 : 1;
	const __m128i cnt = _mm_cvtsi32_si128(f);
	const __m128i half = _mm_set1_epi32((1 << (f - 1)) * 0x10001);
	const __m128i mul = _mm_set1_epi32((int)(k->stride << 16) | bpp);
	const __m128i ones = _mm_set1_epi32(-1);
	const uint8_t *src = k->src;
	int i;

	for (i = 0; i + 8 <= n; i += 8) {
		__m128i e0 = _mm_loadu_si128((const __m128i *)(const void *)(e + i));
		__m128i e1 = _mm_loadu_si128((const __m128i *)(const void *)(e + i + 4));
		__m128i o0 = _mm_cmpeq_epi32(e0, ones), o1 = _mm_cmpeq_epi32(e1, ones);
		uint64_t offs[4]; /* two offsets per element, the first in the low half */

		e0 = _mm_madd_epi16(_mm_srl_epi16(_mm_add_epi16(e0, half), cnt), mul);
		e1 = _mm_madd_epi16(_mm_srl_epi16(_mm_add_epi16(e1, half), cnt), mul);
		_mm_storeu_si128((__m128i *)(void *)offs, _mm_andnot_si128(o0, e0));
		_mm_storeu_si128((__m128i *)(void *)(offs + 2), _mm_andnot_si128(o1, e1));
		byte8_store(src, offs,
		            (unsigned)_mm_movemask_ps(_mm_castsi128_ps(o0)) |
		                    (unsigned)_mm_movemask_ps(_mm_castsi128_ps(o1)) << 4,
		            k->fill[0], out + i);
	}
	if (i < n)
		catacal__remap_c_kernel(yuyv ? CC_YUYV_G8_NEAREST : CC_G8_NEAREST)(k, e + i, n - i,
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

/*
 * RGB24 bilinear, one pixel per 128-bit step, in the four-weight form of the same integer
 * formula: p00 (S-fx)(S-fy) + p01 fx (S-fy) + p10 (S-fx) fy + p11 fx fy (the sum of the
 * two-pass form, multiplied out: identical bytes). A footprint row is 6 bytes
 * R0 G0 B0 R1 G1 B1, read as 4 + 2 bytes so nothing past it is touched; unpacking it with
 * itself shifted by 3 bytes pairs R0 R1, G0 G1, B0 B1 for pmaddwd. Each pixel is stored
 * as 4 bytes (R G B 0) whose 0 the next pixel overwrites, so the block stops one pixel
 * before the end of the row.
 */
static inline uint64_t rgb_row(const uint8_t *p)
{
	uint32_t a;
	uint16_t b;

	cc_memcpy(&a, p, 4);
	cc_memcpy(&b, p + 4, 2);
	return (uint64_t)a | (uint64_t)b << 32;
}

__attribute__((target("sse2"))) static inline __m128i rgb_pairs(uint64_t row, __m128i zero)
{
	__m128i r = _mm_cvtsi64_si128((long long)row);

	return _mm_unpacklo_epi8(_mm_unpacklo_epi8(r, _mm_srli_si128(r, 3)), zero);
}

__attribute__((target("sse2"))) static void
sse2_rgb_bilinear(const struct cc_rk *k, const uint32_t *e, int n, uint8_t *out)
{
	const int f = k->frac, s = 1 << f;
	const size_t st = k->stride;
	const __m128i cnt = _mm_cvtsi32_si128(f), cnt2 = _mm_cvtsi32_si128(2 * f);
	const __m128i fmask = _mm_set1_epi32((s - 1) * 0x10001);
	const __m128i mul = _mm_set1_epi32((int)(st << 16) | 3), sv = _mm_set1_epi16((short)s);
	const __m128i rnd = _mm_set1_epi32(1 << (2 * f - 1)), ones = _mm_set1_epi32(-1);
	const __m128i zero = _mm_setzero_si128(), low16 = _mm_set1_epi32(0xFFFF);
	const uint32_t fill = (uint32_t)k->fill[0] | (uint32_t)k->fill[1] << 8 |
	                      (uint32_t)k->fill[2] << 16;
	int i, j;

	for (i = 0; i + 4 < n; i += 4) {
		__m128i ev = _mm_loadu_si128((const __m128i *)(const void *)(e + i));
		__m128i o = _mm_cmpeq_epi32(ev, ones);
		__m128i of = _mm_andnot_si128(o, _mm_madd_epi16(_mm_srl_epi16(ev, cnt), mul));
		__m128i fr = _mm_and_si128(ev, fmask), ifr = _mm_sub_epi16(sv, fr), fx, fy, ifx, ify;
		__m128i wa, wb, res[4];
		uint32_t off[4], outside;

		/* words: fx, fy (and S - fx, S - fy) per pixel, each duplicated into its dword */
		fx = _mm_shufflehi_epi16(_mm_shufflelo_epi16(fr, 0xA0), 0xA0);
		fy = _mm_shufflehi_epi16(_mm_shufflelo_epi16(fr, 0xF5), 0xF5);
		ifx = _mm_shufflehi_epi16(_mm_shufflelo_epi16(ifr, 0xA0), 0xA0);
		ify = _mm_shufflehi_epi16(_mm_shufflelo_epi16(ifr, 0xF5), 0xF5);
		/* [S - fx, fx], then [w00, w01] and [w10, w11] per pixel (<= 4096: int16) */
		fx = _mm_or_si128(_mm_and_si128(ifx, low16), _mm_andnot_si128(low16, fx));
		wa = _mm_mullo_epi16(fx, ify);
		wb = _mm_mullo_epi16(fx, fy);
		_mm_storeu_si128((__m128i *)(void *)off, of);
		for (j = 0; j < 4; j++) {
			const uint8_t *p = k->src + off[j];
			__m128i a = rgb_pairs(rgb_row(p), zero), b = rgb_pairs(rgb_row(p + st), zero);
			__m128i w0, w1;

			switch (j) { /* the shuffle immediate must be a constant */
			case 0: w0 = _mm_shuffle_epi32(wa, 0x00), w1 = _mm_shuffle_epi32(wb, 0x00); break;
			case 1: w0 = _mm_shuffle_epi32(wa, 0x55), w1 = _mm_shuffle_epi32(wb, 0x55); break;
			case 2: w0 = _mm_shuffle_epi32(wa, 0xAA), w1 = _mm_shuffle_epi32(wb, 0xAA); break;
			default: w0 = _mm_shuffle_epi32(wa, 0xFF), w1 = _mm_shuffle_epi32(wb, 0xFF); break;
			}
			res[j] = _mm_add_epi32(_mm_madd_epi16(a, w0), _mm_madd_epi16(b, w1));
			res[j] = _mm_srl_epi32(_mm_add_epi32(res[j], rnd), cnt2); /* R G B x */
		}
		res[0] = _mm_packs_epi32(res[0], res[1]);
		res[2] = _mm_packs_epi32(res[2], res[3]);
		res[0] = _mm_packus_epi16(res[0], res[2]); /* R G B x, four pixels */
		outside = (uint32_t)_mm_movemask_ps(_mm_castsi128_ps(o));
		for (j = 0; j < 4; j++) {
			uint32_t px = (uint32_t)_mm_cvtsi128_si32(res[0]);

			if (outside & (1u << j))
				px = fill;
			cc_memcpy(out + 3 * (i + j), &px, 4); /* its 4th byte: the next pixel's R */
			res[0] = _mm_srli_si128(res[0], 4);
		}
	}
	if (i < n)
		catacal__remap_c_kernel(CC_RGB_BILINEAR)(k, e + i, n - i, out + 3 * i);
}

/*
 * YUYV -> RGB24 in SSE2 (no byte shuffle): the pixels' samples are gathered with scalar
 * loads (a dword per pixel and plane: the pair Y0 U Y1 V for nearest, the 2 x 2 footprint
 * of Y, U or V for bilinear, as yuyv_rgb_bilinear() picks them), the interpolation runs as
 * in sse2_bilinear(), BT.601 as in avx2_yuv_rgb(), and each pixel is stored as 4 bytes
 * whose last one the next pixel overwrites (so a block needs a pixel after it).
 */
__attribute__((target("sse2"))) static CC_ALWAYS_INLINE void
sse2_yuv_rgb(__m128i y, __m128i u, __m128i v, __m128i *r, __m128i *g, __m128i *b)
{
	const __m128i kr = _mm_set1_epi32(409 << 16 | 298);
	const __m128i kg = _mm_set1_epi32((int)((uint32_t)(uint16_t)-100 << 16 | 298));
	const __m128i kgv = _mm_set1_epi32((uint16_t)-208);
	const __m128i kb = _mm_set1_epi32(516 << 16 | 298);
	__m128i yu = _mm_or_si128(y, _mm_slli_epi32(u, 16));
	__m128i yv = _mm_or_si128(y, _mm_slli_epi32(v, 16));

	*r = _mm_add_epi32(_mm_madd_epi16(yv, kr), _mm_set1_epi32(-298 * 16 - 409 * 128 + 128));
	*g = _mm_add_epi32(_mm_add_epi32(_mm_madd_epi16(yu, kg), _mm_madd_epi16(v, kgv)),
	                   _mm_set1_epi32(-298 * 16 + 100 * 128 + 208 * 128 + 128));
	*b = _mm_add_epi32(_mm_madd_epi16(yu, kb), _mm_set1_epi32(-298 * 16 - 516 * 128 + 128));
	*r = _mm_srai_epi32(*r, 8);
	*g = _mm_srai_epi32(*g, 8);
	*b = _mm_srai_epi32(*b, 8);
}

/* 8 pixels, planes as two vectors of 4 (values to clamp to 0..255) -> 4-byte stores */
__attribute__((target("sse2"))) static CC_ALWAYS_INLINE void
sse2_store_rgb8(const __m128i r[2], const __m128i g[2], const __m128i b[2], const __m128i o[2],
                __m128i fill, uint8_t *out)
{
	const __m128i zero = _mm_setzero_si128();
	__m128i rr = _mm_packus_epi16(_mm_packs_epi32(r[0], r[1]), zero);
	__m128i gg = _mm_packus_epi16(_mm_packs_epi32(g[0], g[1]), zero);
	__m128i bb = _mm_packus_epi16(_mm_packs_epi32(b[0], b[1]), zero);
	__m128i rg = _mm_unpacklo_epi8(rr, gg), b0 = _mm_unpacklo_epi8(bb, zero), px[2];
	uint32_t w[8];
	int j;

	px[0] = _mm_unpacklo_epi16(rg, b0); /* R G B 0, pixels 0-3 */
	px[1] = _mm_unpackhi_epi16(rg, b0);
	for (j = 0; j < 2; j++)
		px[j] = _mm_or_si128(_mm_andnot_si128(o[j], px[j]), _mm_and_si128(o[j], fill));
	_mm_storeu_si128((__m128i *)(void *)w, px[0]);
	_mm_storeu_si128((__m128i *)(void *)(w + 4), px[1]);
	for (j = 0; j < 8; j++)
		cc_memcpy(out + 3 * j, &w[j], 4);
}

__attribute__((target("sse2"))) static void
sse2_yuyv_rgb_nearest(const struct cc_rk *k, const uint32_t *e, int n, uint8_t *out)
{
	const int f = k->frac;
	const __m128i cnt = _mm_cvtsi32_si128(f);
	const __m128i half = _mm_set1_epi32((1 << (f - 1)) * 0x10001);
	const __m128i mul = _mm_set1_epi32((int)(k->stride << 16) | 2);
	const __m128i xmask = _mm_set1_epi32((int)0xFFFFFFFE), ones = _mm_set1_epi32(-1);
	const __m128i one = _mm_set1_epi32(1), low = _mm_set1_epi32(0xFF);
	const __m128i fill = _mm_set1_epi32((int)((uint32_t)k->fill[0] | (uint32_t)k->fill[1] << 8 |
	                                          (uint32_t)k->fill[2] << 16));
	const uint8_t *src = k->src;
	int i, j;

	for (i = 0; i + 8 < n; i += 8) {
		__m128i o[2], r[2], g[2], b[2];

		for (j = 0; j < 2; j++) {
			__m128i ev = _mm_loadu_si128((const __m128i *)(const void *)(e + i + 4 * j));
			__m128i xy = _mm_srl_epi16(_mm_add_epi16(ev, half), cnt), off, d, odd, y;

			o[j] = _mm_cmpeq_epi32(ev, ones);
			off = _mm_andnot_si128(o[j], _mm_madd_epi16(_mm_and_si128(xy, xmask), mul));
			d = _mm_set_epi64x((long long)pair2(src, sse2_hi64(off)),
			                   (long long)pair2(src, sse2_lo64(off)));
			/* Y: byte 0 for an even x, byte 2 for an odd one */
			odd = _mm_cmpeq_epi32(_mm_and_si128(xy, one), one);
			y = _mm_or_si128(_mm_andnot_si128(odd, d), _mm_and_si128(odd, _mm_srli_epi32(d, 16)));
			sse2_yuv_rgb(_mm_and_si128(y, low), _mm_and_si128(_mm_srli_epi32(d, 8), low),
			             _mm_srli_epi32(d, 24), &r[j], &g[j], &b[j]);
		}
		sse2_store_rgb8(r, g, b, o, fill, out + 3 * i);
	}
	if (i < n)
		catacal__remap_c_kernel(CC_YUYV_RGB_NEAREST)(k, e + i, n - i, out + 3 * i);
}

/* the 2 x 2 footprints of U and V of one pixel (entry @p v, valid), as dwords, and the
 * first byte of its footprint's top row */
static inline const uint8_t *uv_quads(const uint8_t *src, size_t st, int f, uint32_t v,
                                      uint32_t *qu, uint32_t *qv)
{
	uint32_t x0 = (v & 0xFFFFu) >> f, a = 4 * (x0 >> 1) + 1, b = 4 * ((x0 + 1) >> 1) + 1;
	const uint8_t *r0 = src + (size_t)(v >> (16 + f)) * st, *r1 = r0 + st;

	*qu = (uint32_t)r0[a] | (uint32_t)r0[b] << 8 | (uint32_t)r1[a] << 16 | (uint32_t)r1[b] << 24;
	*qv = (uint32_t)r0[a + 2] | (uint32_t)r0[b + 2] << 8 | (uint32_t)r1[a + 2] << 16 |
	      (uint32_t)r1[b + 2] << 24;
	return r0 + 2 * x0;
}

/* the 2 x 2 footprints of Y, U and V of one pixel (entry @p v, valid), as dwords */
static inline void yuyv_quads(const uint8_t *src, size_t st, int f, uint32_t v, uint32_t *qy,
                              uint32_t *qu, uint32_t *qv)
{
	*qy = quad(uv_quads(src, st, f, v, qu, qv), st, 1);
}

/* bilinear of 4 footprints p (dwords p00 p01 p10 p11) with weights as in sse2_bilinear() */
__attribute__((target("sse2"))) static CC_ALWAYS_INLINE __m128i
sse2_lerp4(__m128i p, __m128i wx, __m128i wy, __m128i rnd, __m128i cnt2)
{
	const __m128i zero = _mm_setzero_si128();
	__m128i lo = _mm_madd_epi16(_mm_unpacklo_epi8(p, zero), _mm_unpacklo_epi32(wx, wx));
	__m128i hi = _mm_madd_epi16(_mm_unpackhi_epi8(p, zero), _mm_unpackhi_epi32(wx, wx));

	return _mm_srl_epi32(_mm_add_epi32(_mm_madd_epi16(_mm_packs_epi32(lo, hi), wy), rnd), cnt2);
}

__attribute__((target("sse2"))) static void
sse2_yuyv_rgb_bilinear(const struct cc_rk *k, const uint32_t *e, int n, uint8_t *out)
{
	const int f = k->frac, s = 1 << f;
	const __m128i cnt2 = _mm_cvtsi32_si128(2 * f);
	const __m128i fmask = _mm_set1_epi32((s - 1) * 0x10001);
	const __m128i xorw = _mm_set1_epi32(0xFFFF), addw = _mm_set1_epi32(s + 1);
	const __m128i rnd = _mm_set1_epi32(1 << (2 * f - 1)), ones = _mm_set1_epi32(-1);
	const __m128i fill = _mm_set1_epi32((int)((uint32_t)k->fill[0] | (uint32_t)k->fill[1] << 8 |
	                                          (uint32_t)k->fill[2] << 16));
	const uint8_t *src = k->src; /* locals: the stores to out may alias *k */
	const size_t st = k->stride;
	int i, j, m;

	for (i = 0; i + 8 < n; i += 8) {
		__m128i o[2], r[2], g[2], b[2];

		for (j = 0; j < 2; j++) {
			__m128i ev = _mm_loadu_si128((const __m128i *)(const void *)(e + i + 4 * j));
			__m128i fr = _mm_and_si128(ev, fmask), wx, wy, y, u, v;
			uint32_t qy[4], qu[4], qv[4];

			o[j] = _mm_cmpeq_epi32(ev, ones);
			for (m = 0; m < 4; m++) {
				uint32_t em = e[i + 4 * j + m];

				yuyv_quads(src, st, f, em == OUTSIDE ? 0 : em, &qy[m], &qu[m], &qv[m]);
			}
			/* [S - fx, fx] and [S - fy, fy] per pixel */
			wx = _mm_shufflehi_epi16(_mm_shufflelo_epi16(fr, 0xA0), 0xA0);
			wx = _mm_add_epi16(_mm_xor_si128(wx, xorw), addw);
			wy = _mm_shufflehi_epi16(_mm_shufflelo_epi16(fr, 0xF5), 0xF5);
			wy = _mm_add_epi16(_mm_xor_si128(wy, xorw), addw);
			y = sse2_lerp4(_mm_loadu_si128((const __m128i *)(const void *)qy), wx, wy, rnd, cnt2);
			u = sse2_lerp4(_mm_loadu_si128((const __m128i *)(const void *)qu), wx, wy, rnd, cnt2);
			v = sse2_lerp4(_mm_loadu_si128((const __m128i *)(const void *)qv), wx, wy, rnd, cnt2);
			sse2_yuv_rgb(y, u, v, &r[j], &g[j], &b[j]);
		}
		sse2_store_rgb8(r, g, b, o, fill, out + 3 * i);
	}
	if (i < n)
		catacal__remap_c_kernel(CC_YUYV_RGB_BILINEAR)(k, e + i, n - i, out + 3 * i);
}

/*
 * YUYV -> YUYV bilinear, SSE2: 8 pixels (4 output pairs) per step. Y of each pixel as in
 * sse2_bilinear(); the U, V of each pair at its chroma entry (the first pixel's, the
 * second's where the first is outside) as sse2_yuyv_rgb_bilinear() interpolates them;
 * then Y and U V interleaved into the 16 output bytes.
 */
__attribute__((target("sse2"))) static void
sse2_yuyv_yuyv_bilinear(const struct cc_rk *k, const uint32_t *e, int n, uint8_t *out)
{
	const int f = k->frac, s = 1 << f;
	const __m128i cnt2 = _mm_cvtsi32_si128(2 * f);
	const __m128i fmask = _mm_set1_epi32((s - 1) * 0x10001);
	const __m128i xorw = _mm_set1_epi32(0xFFFF), addw = _mm_set1_epi32(s + 1);
	const __m128i rnd = _mm_set1_epi32(1 << (2 * f - 1)), ones = _mm_set1_epi32(-1);
	const __m128i fy = _mm_set1_epi32(k->fill_yuv[0]), fu = _mm_set1_epi32(k->fill_yuv[1]);
	const __m128i fv = _mm_set1_epi32(k->fill_yuv[2]);
	const uint8_t *src = k->src; /* locals: the stores to out may alias *k */
	const size_t st = k->stride;
	int i, m;

	for (i = 0; i + 8 <= n; i += 8) {
		__m128i e0 = _mm_loadu_si128((const __m128i *)(const void *)(e + i));
		__m128i e1 = _mm_loadu_si128((const __m128i *)(const void *)(e + i + 4));
		__m128i y0 = sse2_bilinear4(src, st, f, e0, 1, fy);
		__m128i y1 = sse2_bilinear4(src, st, f, e1, 1, fy);
		/* the pairs' chroma entries: the even entries, the odd ones where those are outside */
		__m128i ce = _mm_castps_si128(_mm_shuffle_ps(_mm_castsi128_ps(e0), _mm_castsi128_ps(e1),
		                                             _MM_SHUFFLE(2, 0, 2, 0)));
		__m128i co = _mm_castps_si128(_mm_shuffle_ps(_mm_castsi128_ps(e0), _mm_castsi128_ps(e1),
		                                             _MM_SHUFFLE(3, 1, 3, 1)));
		__m128i oe = _mm_cmpeq_epi32(ce, ones), cv, oc, fr, wx, wy, u, v, yy, uv;
		uint32_t c[4], qu[4], qv[4];

		cv = _mm_or_si128(_mm_andnot_si128(oe, ce), _mm_and_si128(oe, co));
		oc = _mm_cmpeq_epi32(cv, ones);
		_mm_storeu_si128((__m128i *)(void *)c, _mm_andnot_si128(oc, cv));
		for (m = 0; m < 4; m++)
			(void)uv_quads(src, st, f, c[m], &qu[m], &qv[m]);
		fr = _mm_and_si128(cv, fmask);
		wx = _mm_shufflehi_epi16(_mm_shufflelo_epi16(fr, 0xA0), 0xA0);
		wx = _mm_add_epi16(_mm_xor_si128(wx, xorw), addw);
		wy = _mm_shufflehi_epi16(_mm_shufflelo_epi16(fr, 0xF5), 0xF5);
		wy = _mm_add_epi16(_mm_xor_si128(wy, xorw), addw);
		u = sse2_lerp4(_mm_loadu_si128((const __m128i *)(const void *)qu), wx, wy, rnd, cnt2);
		v = sse2_lerp4(_mm_loadu_si128((const __m128i *)(const void *)qv), wx, wy, rnd, cnt2);
		u = _mm_or_si128(_mm_andnot_si128(oc, u), _mm_and_si128(oc, fu));
		v = _mm_or_si128(_mm_andnot_si128(oc, v), _mm_and_si128(oc, fv));
		yy = _mm_packs_epi32(y0, y1);
		yy = _mm_packus_epi16(yy, yy);                          /* Y0 .. Y7 */
		uv = _mm_packs_epi32(u, v);
		uv = _mm_packus_epi16(uv, uv);                          /* U0 .. U3 V0 .. V3 */
		uv = _mm_unpacklo_epi8(uv, _mm_srli_si128(uv, 4));      /* U0 V0 .. U3 V3 */
		_mm_storeu_si128((__m128i *)(void *)(out + 2 * i), _mm_unpacklo_epi8(yy, uv));
	}
	if (i < n)
		catacal__remap_c_kernel(CC_YUYV_YUYV_BILINEAR)(k, e + i, n - i, out + 2 * i);
}

/*
 * RGBX32 (four bytes per pixel, no byte ever read outside a footprint: a footprint row is
 * exactly 8 bytes). Nearest: one dword per pixel, four per vector, the fill (R G B 0)
 * blended in. Bilinear SSE2: one pixel per 128-bit step in the four-weight form of
 * sse2_rgb_bilinear(), both footprint rows unpacked into (c, c + 4) byte pairs for
 * pmaddwd. Bilinear AVX2: the planes of avx2_rgb3_bilinear() with a fourth channel.
 */
static inline uint32_t rd32(const uint8_t *p)
{
	uint32_t a;

	cc_memcpy(&a, p, 4);
	return a;
}

__attribute__((target("sse2"))) static CC_ALWAYS_INLINE __m128i
rgbx4(const uint8_t *src, const uint64_t *off)
{
	return _mm_set_epi32((int)rd32(src + (off[1] >> 32)), (int)rd32(src + (uint32_t)off[1]),
	                     (int)rd32(src + (off[0] >> 32)), (int)rd32(src + (uint32_t)off[0]));
}

__attribute__((target("sse2"))) static void
sse2_rgbx_nearest(const struct cc_rk *k, const uint32_t *e, int n, uint8_t *out)
{
	const int f = k->frac;
	const __m128i cnt = _mm_cvtsi32_si128(f);
	const __m128i half = _mm_set1_epi32((1 << (f - 1)) * 0x10001);
	const __m128i mul = _mm_set1_epi32((int)(k->stride << 16) | 4);
	const __m128i ones = _mm_set1_epi32(-1);
	const __m128i fill = _mm_set1_epi32((int)((uint32_t)k->fill[0] | (uint32_t)k->fill[1] << 8 |
	                                          (uint32_t)k->fill[2] << 16));
	int i;

	for (i = 0; i + 8 <= n; i += 8) {
		__m128i e0 = _mm_loadu_si128((const __m128i *)(const void *)(e + i));
		__m128i e1 = _mm_loadu_si128((const __m128i *)(const void *)(e + i + 4));
		__m128i o0 = _mm_cmpeq_epi32(e0, ones), o1 = _mm_cmpeq_epi32(e1, ones), a, b;
		uint64_t off[4];

		e0 = _mm_madd_epi16(_mm_srl_epi16(_mm_add_epi16(e0, half), cnt), mul);
		e1 = _mm_madd_epi16(_mm_srl_epi16(_mm_add_epi16(e1, half), cnt), mul);
		_mm_storeu_si128((__m128i *)(void *)off, _mm_andnot_si128(o0, e0));
		_mm_storeu_si128((__m128i *)(void *)(off + 2), _mm_andnot_si128(o1, e1));
		a = rgbx4(k->src, off);
		b = rgbx4(k->src, off + 2);
		a = _mm_or_si128(_mm_andnot_si128(o0, a), _mm_and_si128(o0, fill));
		b = _mm_or_si128(_mm_andnot_si128(o1, b), _mm_and_si128(o1, fill));
		_mm_storeu_si128((__m128i *)(void *)(out + 4 * i), a);
		_mm_storeu_si128((__m128i *)(void *)(out + 4 * i + 16), b);
	}
	if (i < n)
		catacal__remap_c_kernel(CC_RGBX_NEAREST)(k, e + i, n - i, out + 4 * i);
}

/* one footprint row R0 G0 B0 X0 R1 G1 B1 X1 as words R0 R1 G0 G1 B0 B1 X0 X1 */
__attribute__((target("sse2"))) static inline __m128i rgbx_pairs(const uint8_t *p, __m128i zero)
{
	uint64_t row;
	__m128i r;

	cc_memcpy(&row, p, 8);
	r = _mm_cvtsi64_si128((long long)row);
	return _mm_unpacklo_epi8(_mm_unpacklo_epi8(r, _mm_srli_si128(r, 4)), zero);
}

__attribute__((target("sse2"))) static void
sse2_rgbx_bilinear(const struct cc_rk *k, const uint32_t *e, int n, uint8_t *out)
{
	const int f = k->frac, s = 1 << f;
	const size_t st = k->stride;
	const __m128i cnt = _mm_cvtsi32_si128(f), cnt2 = _mm_cvtsi32_si128(2 * f);
	const __m128i fmask = _mm_set1_epi32((s - 1) * 0x10001);
	const __m128i mul = _mm_set1_epi32((int)(st << 16) | 4), sv = _mm_set1_epi16((short)s);
	const __m128i rnd = _mm_set1_epi32(1 << (2 * f - 1)), ones = _mm_set1_epi32(-1);
	const __m128i zero = _mm_setzero_si128(), low16 = _mm_set1_epi32(0xFFFF);
	const __m128i fill = _mm_set1_epi32((int)((uint32_t)k->fill[0] | (uint32_t)k->fill[1] << 8 |
	                                          (uint32_t)k->fill[2] << 16));
	int i, j;

	for (i = 0; i + 4 <= n; i += 4) {
		__m128i ev = _mm_loadu_si128((const __m128i *)(const void *)(e + i));
		__m128i o = _mm_cmpeq_epi32(ev, ones);
		__m128i of = _mm_andnot_si128(o, _mm_madd_epi16(_mm_srl_epi16(ev, cnt), mul));
		__m128i fr = _mm_and_si128(ev, fmask), ifr = _mm_sub_epi16(sv, fr), fx, fy, ifx, ify;
		__m128i wa, wb, res[4];
		uint32_t off[4];

		/* as sse2_rgb_bilinear(): [w00, w01] and [w10, w11] per pixel */
		fx = _mm_shufflehi_epi16(_mm_shufflelo_epi16(fr, 0xA0), 0xA0);
		fy = _mm_shufflehi_epi16(_mm_shufflelo_epi16(fr, 0xF5), 0xF5);
		ifx = _mm_shufflehi_epi16(_mm_shufflelo_epi16(ifr, 0xA0), 0xA0);
		ify = _mm_shufflehi_epi16(_mm_shufflelo_epi16(ifr, 0xF5), 0xF5);
		fx = _mm_or_si128(_mm_and_si128(ifx, low16), _mm_andnot_si128(low16, fx));
		wa = _mm_mullo_epi16(fx, ify);
		wb = _mm_mullo_epi16(fx, fy);
		_mm_storeu_si128((__m128i *)(void *)off, of);
		for (j = 0; j < 4; j++) {
			const uint8_t *p = k->src + off[j];
			__m128i a = rgbx_pairs(p, zero), b = rgbx_pairs(p + st, zero), w0, w1;

			switch (j) { /* the shuffle immediate must be a constant */
			case 0: w0 = _mm_shuffle_epi32(wa, 0x00), w1 = _mm_shuffle_epi32(wb, 0x00); break;
			case 1: w0 = _mm_shuffle_epi32(wa, 0x55), w1 = _mm_shuffle_epi32(wb, 0x55); break;
			case 2: w0 = _mm_shuffle_epi32(wa, 0xAA), w1 = _mm_shuffle_epi32(wb, 0xAA); break;
			default: w0 = _mm_shuffle_epi32(wa, 0xFF), w1 = _mm_shuffle_epi32(wb, 0xFF); break;
			}
			res[j] = _mm_add_epi32(_mm_madd_epi16(a, w0), _mm_madd_epi16(b, w1));
			res[j] = _mm_srl_epi32(_mm_add_epi32(res[j], rnd), cnt2); /* R G B X */
		}
		res[0] = _mm_packs_epi32(res[0], res[1]);
		res[2] = _mm_packs_epi32(res[2], res[3]);
		res[0] = _mm_packus_epi16(res[0], res[2]); /* four pixels R G B X */
		res[0] = _mm_or_si128(_mm_andnot_si128(o, res[0]), _mm_and_si128(o, fill));
		_mm_storeu_si128((__m128i *)(void *)(out + 4 * i), res[0]);
	}
	if (i < n)
		catacal__remap_c_kernel(CC_RGBX_BILINEAR)(k, e + i, n - i, out + 4 * i);
}

/* ---- AVX2 ---------------------------------------------------------------------------- */

/* YUYV: 4 bytes from each footprint row, Y samples at bytes 0 and 2 of each */
static inline uint64_t yrows(const uint8_t *p, size_t st)
{
	uint32_t a, b;

	cc_memcpy(&a, p, 4); /* x0 <= width - 2: bytes 2 x0 .. 2 x0 + 3 are in the row */
	cc_memcpy(&b, p + st, 4);
	return (uint64_t)a | (uint64_t)b << 32;
}

/* the constants of the bilinear formula for F fractional bits, made once before a loop */
struct avx2_bl {
	__m256i fmask, addb, addw, rnd;
	__m128i cnt2;
};

__attribute__((target("avx2"))) static CC_ALWAYS_INLINE struct avx2_bl avx2_bl_make(int f)
{
	const int s = 1 << f;
	struct avx2_bl c;

	c.fmask = _mm256_set1_epi32((s - 1) * 0x10001);
	c.addb = _mm256_set1_epi32((s + 1) * 0x10001);
	c.addw = _mm256_set1_epi32(s + 1);
	c.rnd = _mm256_set1_epi32(1 << (2 * f - 1));
	c.cnt2 = _mm_cvtsi32_si128(2 * f);
	return c;
}

/* the weights of 8 entries for avx2_lerp(): [S - fx, fx] in each byte pair of a dword,
 * [S - fy, fy] in its two words */
__attribute__((target("avx2"))) static CC_ALWAYS_INLINE void
avx2_weights(__m256i ev, const struct avx2_bl *c, __m256i *wx, __m256i *wy)
{
	/* fx into all four bytes of its dword; fy into both words */
	const __m256i shx = _mm256_setr_epi8(0, 0, 0, 0, 4, 4, 4, 4, 8, 8, 8, 8, 12, 12, 12, 12,
	                                     0, 0, 0, 0, 4, 4, 4, 4, 8, 8, 8, 8, 12, 12, 12, 12);
	const __m256i shy = _mm256_setr_epi8(2, -1, 2, -1, 6, -1, 6, -1, 10, -1, 10, -1, 14, -1,
	                                     14, -1, 2, -1, 2, -1, 6, -1, 6, -1, 10, -1, 10, -1,
	                                     14, -1, 14, -1);
	const __m256i xorb = _mm256_set1_epi32(0x00FF00FF), xorw = _mm256_set1_epi32(0xFFFF);
	__m256i w = _mm256_and_si256(ev, c->fmask);

	*wx = _mm256_add_epi8(_mm256_xor_si256(_mm256_shuffle_epi8(w, shx), xorb), c->addb);
	*wy = _mm256_add_epi16(_mm256_xor_si256(_mm256_shuffle_epi8(w, shy), xorw), c->addw);
}

/* the bilinear formula of 8 footprints p (dwords p00 p01 p10 p11) */
__attribute__((target("avx2"))) static CC_ALWAYS_INLINE __m256i
avx2_lerp(__m256i p, __m256i wx, __m256i wy, const struct avx2_bl *c)
{
	return _mm256_srl_epi32(
		_mm256_add_epi32(_mm256_madd_epi16(_mm256_maddubs_epi16(p, wx), wy), c->rnd), c->cnt2);
}

/* 8 pixels of avx2_bilinear() at entries @p ev: their values as dwords, the fill outside */
__attribute__((target("avx2"))) static CC_ALWAYS_INLINE __m256i
avx2_bilinear8(const uint8_t *src, size_t st, int f, const struct avx2_bl *bl, __m256i ev,
               int yuyv, __m256i fillv)
{
	const __m128i cnt = _mm_cvtsi32_si128(f);
	const __m256i mul = _mm256_set1_epi32((int)(st << 16) | (yuyv ? 2 : 1));
	/* YUYV: two pixels per 128-bit lane as [top 4 bytes, bottom 4 bytes] each; their Y
	 * samples (bytes 0, 2, 4, 6) go to dwords 0-1 (first vector) or 2-3 (second) */
	const __m256i y0 = _mm256_setr_epi8(0, 2, 4, 6, 8, 10, 12, 14, -1, -1, -1, -1, -1, -1,
	                                    -1, -1, 0, 2, 4, 6, 8, 10, 12, 14, -1, -1, -1, -1,
	                                    -1, -1, -1, -1);
	const __m256i y1 = _mm256_setr_epi8(-1, -1, -1, -1, -1, -1, -1, -1, 0, 2, 4, 6, 8, 10,
	                                    12, 14, -1, -1, -1, -1, -1, -1, -1, -1, 0, 2, 4, 6,
	                                    8, 10, 12, 14);
	const __m256i ones = _mm256_set1_epi32(-1);
	__m256i o = _mm256_cmpeq_epi32(ev, ones);
	__m256i off = _mm256_andnot_si256(o, _mm256_madd_epi16(_mm256_srl_epi16(ev, cnt), mul));
	__m128i lo = _mm256_castsi256_si128(off), hi = _mm256_extracti128_si256(off, 1);
	uint64_t a = (uint64_t)_mm_cvtsi128_si64(lo), b = (uint64_t)_mm_extract_epi64(lo, 1);
	uint64_t c = (uint64_t)_mm_cvtsi128_si64(hi), d = (uint64_t)_mm_extract_epi64(hi, 1);
	__m256i p, wx, wy;

	if (yuyv) {
		__m256i v0 = _mm256_setr_epi64x(
			(long long)yrows(src + (uint32_t)a, st), (long long)yrows(src + (a >> 32), st),
			(long long)yrows(src + (uint32_t)c, st), (long long)yrows(src + (c >> 32), st));
		__m256i v1 = _mm256_setr_epi64x(
			(long long)yrows(src + (uint32_t)b, st), (long long)yrows(src + (b >> 32), st),
			(long long)yrows(src + (uint32_t)d, st), (long long)yrows(src + (d >> 32), st));

		p = _mm256_or_si256(_mm256_shuffle_epi8(v0, y0), _mm256_shuffle_epi8(v1, y1));
	} else {
		p = _mm256_setr_epi64x((long long)quad2(src, st, a, 0), (long long)quad2(src, st, b, 0),
		                       (long long)quad2(src, st, c, 0), (long long)quad2(src, st, d, 0));
	}
	avx2_weights(ev, bl, &wx, &wy);
	return _mm256_blendv_epi8(avx2_lerp(p, wx, wy, bl), fillv, o);
}

__attribute__((target("avx2"))) static CC_ALWAYS_INLINE void
avx2_bilinear(const struct cc_rk *k, const uint32_t *e, int n, uint8_t *out, int yuyv)
{
	const uint8_t *src = k->src; /* locals: the stores to out may alias *k */
	const size_t st = k->stride;
	const int f = k->frac;
	const struct avx2_bl bl = avx2_bl_make(f);
	const __m256i fillv = _mm256_set1_epi32(k->fill[0]);
	int i;

	for (i = 0; i + 8 <= n; i += 8) {
		__m256i r = avx2_bilinear8(src, st, f, &bl,
		                           _mm256_loadu_si256((const __m256i *)(const void *)(e + i)),
		                           yuyv, fillv);
		__m128i w = _mm_packs_epi32(_mm256_castsi256_si128(r), _mm256_extracti128_si256(r, 1));

		_mm_storel_epi64((__m128i *)(void *)(out + i), _mm_packus_epi16(w, w));
	}
	if (i < n)
		catacal__remap_c_kernel(yuyv ? CC_YUYV_G8_BILINEAR : CC_G8_BILINEAR)(k, e + i, n - i,
		                                                              out + i);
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

/* the bytes at 16 offsets (two per element of @p off, the first in the low half) in
 * order, the fill where @p o0 (pixels 0-7) or @p o1 (8-15) is set: pinsrb from memory,
 * one instruction per pixel, in two chains of 8 so they overlap */
__attribute__((target("avx2"))) static CC_ALWAYS_INLINE __m128i
avx2_bytes16(const uint8_t *src, const uint64_t *off, __m256i o0, __m256i o1, __m128i fillv)
{
	__m128i a = _mm_setzero_si128(), b = _mm_setzero_si128(), m;
	__m256i om;

#define CC_NEAR2(j)                                                                            \
	a = _mm_insert_epi8(a, src[(uint32_t)off[j]], 2 * (j));                                    \
	b = _mm_insert_epi8(b, src[off[j] >> 32], 2 * (j) + 1)
	CC_NEAR2(0);
	CC_NEAR2(1);
	CC_NEAR2(2);
	CC_NEAR2(3);
	CC_NEAR2(4);
	CC_NEAR2(5);
	CC_NEAR2(6);
	CC_NEAR2(7);
#undef CC_NEAR2
	/* the outside masks as bytes: packs give dwords o0 0-3, o1 0-3, o0 4-7, o1 4-7 */
	om = _mm256_packs_epi32(o0, o1);
	m = _mm_packs_epi16(_mm256_castsi256_si128(om), _mm256_extracti128_si256(om, 1));
	m = _mm_shuffle_epi32(m, _MM_SHUFFLE(3, 1, 2, 0));
	return _mm_blendv_epi8(_mm_or_si128(a, b), fillv, m);
}

/*
 * nearest, AVX2: 16 pixels per step; the offsets are spilled and read back two per 64-bit
 * load (as in byte8_store()), each byte goes straight into its vector lane (pinsrb from
 * memory: one instruction per pixel, no shift and or), two chains of 8 inserts so they
 * overlap, the outside pixels blended in, one 16-byte store. Measured against the plain
 * gather, both loops aligned to 64 bytes: 1.17 - 1.32x best, 1.37 - 1.46x median (640x480
 * source; 1.25x best at 1280x960), against 0.90 - 1.04x for the 8-pixel SSE2 form.
 */
__attribute__((target("avx2"))) static CC_ALWAYS_INLINE void
avx2_nearest(const struct cc_rk *k, const uint32_t *e, int n, uint8_t *out, int yuyv)
{
	const int f = k->frac, bpp = yuyv ? 2 : 1;
	const __m128i cnt = _mm_cvtsi32_si128(f);
	const __m256i half = _mm256_set1_epi32((1 << (f - 1)) * 0x10001);
	const __m256i mul = _mm256_set1_epi32((int)(k->stride << 16) | bpp);
	const __m256i ones = _mm256_set1_epi32(-1);
	const __m128i fillv = _mm_set1_epi8((char)k->fill[0]);
	const uint8_t *src = k->src;
	int i;

	for (i = 0; i + 16 <= n; i += 16) {
		__m256i e0 = _mm256_loadu_si256((const __m256i *)(const void *)(e + i));
		__m256i e1 = _mm256_loadu_si256((const __m256i *)(const void *)(e + i + 8));
		__m256i o0 = _mm256_cmpeq_epi32(e0, ones), o1 = _mm256_cmpeq_epi32(e1, ones);
		uint64_t off[8]; /* two offsets per element, the first in the low half */

		e0 = _mm256_madd_epi16(_mm256_srl_epi16(_mm256_add_epi16(e0, half), cnt), mul);
		e1 = _mm256_madd_epi16(_mm256_srl_epi16(_mm256_add_epi16(e1, half), cnt), mul);
		_mm256_storeu_si256((__m256i *)(void *)off, _mm256_andnot_si256(o0, e0));
		_mm256_storeu_si256((__m256i *)(void *)(off + 4), _mm256_andnot_si256(o1, e1));
		_mm_storeu_si128((__m128i *)(void *)(out + i), avx2_bytes16(src, off, o0, o1, fillv));
	}
	if (i < n)
		catacal__remap_c_kernel(yuyv ? CC_YUYV_G8_NEAREST : CC_G8_NEAREST)(k, e + i, n - i,
		                                                            out + i);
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

/* ---- three-channel output: RGB24 -> RGB24, YUYV -> RGB24 ---------------------------- */

/*
 * Nearest RGB24, any x86 (offsets in SSE2): each pixel is read as 4 bytes and stored as 4
 * bytes whose last one the next pixel overwrites, so a block needs a pixel after it in the
 * row, and the 4-byte read must end inside the frame: a block holding the frame's very last
 * pixel (offset > bytes - 4) is left to the C kernel. Outside pixels get the fill after
 * the block's stores.
 */
static inline void rgb_store8(const uint8_t *src, const uint32_t *off, unsigned outside,
                              const uint8_t fill[3], uint8_t *out)
{
	int j;

	for (j = 0; j < 8; j++) {
		uint32_t px;

		cc_memcpy(&px, src + off[j], 4);
		cc_memcpy(out + 3 * j, &px, 4);
	}
	for (; outside; outside &= outside - 1) {
		uint8_t *p = out + 3 * __builtin_ctz(outside);

		p[0] = fill[0];
		p[1] = fill[1];
		p[2] = fill[2];
	}
}

__attribute__((target("sse2"))) static void
sse2_rgb_nearest(const struct cc_rk *k, const uint32_t *e, int n, uint8_t *out)
{
	const int f = k->frac;
	const __m128i cnt = _mm_cvtsi32_si128(f);
	const __m128i half = _mm_set1_epi32((1 << (f - 1)) * 0x10001);
	const __m128i mul = _mm_set1_epi32((int)(k->stride << 16) | 3);
	const __m128i ones = _mm_set1_epi32(-1);
	const __m128i lim = _mm_set1_epi32((int)(k->bytes - 4));
	int i;

	for (i = 0; i + 8 < n; i += 8) {
		__m128i e0 = _mm_loadu_si128((const __m128i *)(const void *)(e + i));
		__m128i e1 = _mm_loadu_si128((const __m128i *)(const void *)(e + i + 4));
		__m128i o0 = _mm_cmpeq_epi32(e0, ones), o1 = _mm_cmpeq_epi32(e1, ones);
		uint32_t off[8];
		unsigned outside;

		e0 = _mm_andnot_si128(o0, _mm_madd_epi16(_mm_srl_epi16(_mm_add_epi16(e0, half), cnt), mul));
		e1 = _mm_andnot_si128(o1, _mm_madd_epi16(_mm_srl_epi16(_mm_add_epi16(e1, half), cnt), mul));
		if (_mm_movemask_epi8(_mm_or_si128(_mm_cmpgt_epi32(e0, lim), _mm_cmpgt_epi32(e1, lim)))) {
			catacal__remap_c_kernel(CC_RGB_NEAREST)(k, e + i, 8, out + 3 * i);
			continue;
		}
		_mm_storeu_si128((__m128i *)(void *)off, e0);
		_mm_storeu_si128((__m128i *)(void *)(off + 4), e1);
		outside = (unsigned)_mm_movemask_ps(_mm_castsi128_ps(o0)) |
		          (unsigned)_mm_movemask_ps(_mm_castsi128_ps(o1)) << 4;
		rgb_store8(k->src, off, outside, k->fill, out + 3 * i);
	}
	if (i < n)
		catacal__remap_c_kernel(CC_RGB_NEAREST)(k, e + i, n - i, out + 3 * i);
}

__attribute__((target("avx2"))) static void
avx2_rgb_nearest(const struct cc_rk *k, const uint32_t *e, int n, uint8_t *out)
{
	const int f = k->frac;
	const __m128i cnt = _mm_cvtsi32_si128(f);
	const __m256i half = _mm256_set1_epi32((1 << (f - 1)) * 0x10001);
	const __m256i mul = _mm256_set1_epi32((int)(k->stride << 16) | 3);
	const __m256i ones = _mm256_set1_epi32(-1);
	const __m256i lim = _mm256_set1_epi32((int)(k->bytes - 4));
	int i;

	for (i = 0; i + 8 < n; i += 8) {
		__m256i ev = _mm256_loadu_si256((const __m256i *)(const void *)(e + i));
		__m256i o = _mm256_cmpeq_epi32(ev, ones), off;
		uint32_t offs[8];

		off = _mm256_madd_epi16(_mm256_srl_epi16(_mm256_add_epi16(ev, half), cnt), mul);
		off = _mm256_andnot_si256(o, off);
		if (!_mm256_testz_si256(_mm256_cmpgt_epi32(off, lim), ones)) {
			catacal__remap_c_kernel(CC_RGB_NEAREST)(k, e + i, 8, out + 3 * i);
			continue;
		}
		_mm256_storeu_si256((__m256i *)(void *)offs, off);
		rgb_store8(k->src, offs, (unsigned)_mm256_movemask_ps(_mm256_castsi256_ps(o)),
		           k->fill, out + 3 * i);
	}
	if (i < n)
		catacal__remap_c_kernel(CC_RGB_NEAREST)(k, e + i, n - i, out + 3 * i);
}

/*
 * Bilinear RGB24 and YUYV -> RGB24, AVX2, 8 pixels per step, in planes. Each pixel's two
 * footprint rows are read as 8 bytes each (top in bytes 0-7, bottom in 8-15 of a 128-bit
 * lane; pixels m and m + 4 share a register), a byte shuffle puts each channel's 2 x 2
 * footprint into one dword (p00 p01 p10 p11, the layout of the grey kernel), a 4 x 4
 * transpose makes three planes of 8 pixels in order, and each plane goes through the grey
 * kernel's two multiply-adds. YUYV: a pixel's footprint starts at its pair (4 (x0 / 2));
 * for an odd x0 the Y samples are 2 bytes further and the second column's U, V come from
 * the next pair, so the shuffle control depends on the parity of x0. Then BT.601 in
 * 32-bit lanes, exactly as yuv_to_rgb(): the products are pmaddwd of (Y, V) or (Y, U)
 * word pairs, the clamp is the saturation of the two packs.
 * The 8-byte reads pass the footprint by up to 2 (RGB) or 4 (YUYV, even x0 = width - 2)
 * bytes: a block whose bottom-row read would pass the end of the frame goes to the C
 * kernel (the last row's last pixels only).
 */
__attribute__((target("avx2"))) static inline __m128i rows16(const uint8_t *p, size_t st)
{
	uint64_t a, b;

	cc_memcpy(&a, p, 8);
	cc_memcpy(&b, p + st, 8);
	return _mm_set_epi64x((long long)b, (long long)a);
}

__attribute__((target("avx2"))) static inline __m256i rows32(const uint8_t *src, size_t st,
                                                             uint32_t a, uint32_t b)
{
	return _mm256_inserti128_si256(_mm256_castsi128_si256(rows16(src + a, st)),
	                               rows16(src + b, st), 1);
}

/* the byte picks @p ctl of both footprint rows of pixels m and m + 4 (8 bytes each from
 * @p offs) into q[m], m = 0 .. 3; YUYV: @p delta added to a pixel's picks where @p odd */
__attribute__((target("avx2"))) static CC_ALWAYS_INLINE void
avx2_picks(const uint8_t *src, size_t st, const uint32_t *offs, __m256i ctl, int yuyv,
           __m256i odd, __m256i delta, __m256i q[4])
{
	int m;

	for (m = 0; m < 4; m++) {
		__m256i c = ctl;

		if (yuyv) {
			const __m256i idx = _mm256_setr_epi32(m, m, m, m, m + 4, m + 4, m + 4, m + 4);

			c = _mm256_add_epi8(c, _mm256_and_si256(_mm256_permutevar8x32_epi32(odd, idx),
			                                        delta));
		}
		q[m] = _mm256_shuffle_epi8(rows32(src, st, offs[m], offs[m + 4]), c);
	}
}

/* lanes of q[m] hold pixels (m, m + 4) as dwords [c0 c1 c2 c3]: transposed to the planes
 * c[0 .. 3] of 8 pixels in order */
__attribute__((target("avx2"))) static CC_ALWAYS_INLINE void avx2_planes(const __m256i q[4],
                                                                         __m256i c[4])
{
	__m256i t0 = _mm256_unpacklo_epi32(q[0], q[1]), t1 = _mm256_unpackhi_epi32(q[0], q[1]);
	__m256i t2 = _mm256_unpacklo_epi32(q[2], q[3]), t3 = _mm256_unpackhi_epi32(q[2], q[3]);

	c[0] = _mm256_unpacklo_epi64(t0, t2);
	c[1] = _mm256_unpackhi_epi64(t0, t2);
	c[2] = _mm256_unpacklo_epi64(t1, t3);
	c[3] = _mm256_unpackhi_epi64(t1, t3);
}

/* BT.601 limited range of 8 pixels (Y, U, V in 32-bit lanes), as yuv_to_rgb() before the
 * clamp: (298 (Y - 16) + ... + 128) >> 8 */
__attribute__((target("avx2"))) static CC_ALWAYS_INLINE void
avx2_yuv_rgb(__m256i y, __m256i u, __m256i v, __m256i *r, __m256i *g, __m256i *b)
{
	const __m256i kr = _mm256_set1_epi32(409 << 16 | 298);
	const __m256i kg = _mm256_set1_epi32((int)((uint32_t)(uint16_t)-100 << 16 | 298));
	const __m256i kgv = _mm256_set1_epi32((uint16_t)-208);
	const __m256i kb = _mm256_set1_epi32(516 << 16 | 298);
	__m256i yu = _mm256_or_si256(y, _mm256_slli_epi32(u, 16));
	__m256i yv = _mm256_or_si256(y, _mm256_slli_epi32(v, 16));

	*r = _mm256_add_epi32(_mm256_madd_epi16(yv, kr),
	                      _mm256_set1_epi32(-298 * 16 - 409 * 128 + 128));
	*g = _mm256_add_epi32(_mm256_add_epi32(_mm256_madd_epi16(yu, kg), _mm256_madd_epi16(v, kgv)),
	                      _mm256_set1_epi32(-298 * 16 + 100 * 128 + 208 * 128 + 128));
	*b = _mm256_add_epi32(_mm256_madd_epi16(yu, kb),
	                      _mm256_set1_epi32(-298 * 16 - 516 * 128 + 128));
	*r = _mm256_srai_epi32(*r, 8);
	*g = _mm256_srai_epi32(*g, 8);
	*b = _mm256_srai_epi32(*b, 8);
}

/* 8 pixels as three planes of bytes (values 0..255 or, YUYV, to be clamped) -> 24 bytes */
__attribute__((target("avx2"))) static CC_ALWAYS_INLINE void
avx2_store_rgb8(__m256i r, __m256i g, __m256i b, __m256i o, __m256i fr, __m256i fg,
                __m256i fb, uint8_t *out)
{
	const __m256i pick = _mm256_setr_epi8(0, 4, 8, 1, 5, 9, 2, 6, 10, 3, 7, 11, -1, -1, -1,
	                                      -1, 0, 4, 8, 1, 5, 9, 2, 6, 10, 3, 7, 11, -1, -1,
	                                      -1, -1);
	__m256i px;
	__m128i lo, hi;

	r = _mm256_blendv_epi8(r, fr, o);
	g = _mm256_blendv_epi8(g, fg, o);
	b = _mm256_blendv_epi8(b, fb, o);
	/* per lane: R0-3 G0-3 B0-3 B0-3, saturated to 0..255 */
	px = _mm256_packus_epi16(_mm256_packs_epi32(r, g), _mm256_packs_epi32(b, b));
	px = _mm256_shuffle_epi8(px, pick);
	lo = _mm256_castsi256_si128(px);
	hi = _mm256_extracti128_si256(px, 1);
	_mm_storeu_si128((__m128i *)(void *)out, lo); /* bytes 12-15 rewritten next */
	_mm_storel_epi64((__m128i *)(void *)(out + 12), hi);
	{
		uint32_t t = (uint32_t)_mm_cvtsi128_si32(_mm_srli_si128(hi, 8));

		cc_memcpy(out + 20, &t, 4);
	}
}

__attribute__((target("avx2"))) static CC_ALWAYS_INLINE void
avx2_rgb3_bilinear(const struct cc_rk *k, const uint32_t *e, int n, uint8_t *out, int yuyv)
{
	const int f = k->frac;
	const size_t st = k->stride;
	const struct avx2_bl bl = avx2_bl_make(f);
	const __m128i cnt = _mm_cvtsi32_si128(f);
	const __m256i mul = _mm256_set1_epi32((int)(st << 16) | (yuyv ? 2 : 3));
	const __m256i xmask = _mm256_set1_epi32(yuyv ? (int)0xFFFFFFFE : -1);
	/* the three 2 x 2 footprints of a pixel: RGB, or YUYV for an even x0; odd: + delta */
	const __m256i ctl = yuyv ? _mm256_setr_epi8(0, 2, 8, 10, 1, 1, 9, 9, 3, 3, 11, 11, -1, -1,
	                                            -1, -1, 0, 2, 8, 10, 1, 1, 9, 9, 3, 3, 11, 11,
	                                            -1, -1, -1, -1)
	                         : _mm256_setr_epi8(0, 3, 8, 11, 1, 4, 9, 12, 2, 5, 10, 13, -1, -1,
	                                            -1, -1, 0, 3, 8, 11, 1, 4, 9, 12, 2, 5, 10, 13,
	                                            -1, -1, -1, -1);
	const __m256i delta = _mm256_setr_epi8(2, 2, 2, 2, 0, 4, 0, 4, 0, 4, 0, 4, 0, 0, 0, 0, 2,
	                                       2, 2, 2, 0, 4, 0, 4, 0, 4, 0, 4, 0, 0, 0, 0);
	const __m256i ones = _mm256_set1_epi32(-1), one = _mm256_set1_epi32(1);
	const __m256i fr = _mm256_set1_epi32(k->fill[0]), fg = _mm256_set1_epi32(k->fill[1]);
	const __m256i fb = _mm256_set1_epi32(k->fill[2]);
	const long lim = (long)k->bytes - (long)st - 8; /* largest offset an 8-byte read allows */
	const __m256i limv = _mm256_set1_epi32((int)(lim < 0 ? 0 : lim));
	const uint8_t *src = k->src;
	const enum cc_kind ck = yuyv ? CC_YUYV_RGB_BILINEAR : CC_RGB_BILINEAR;
	int i;

	if (lim < 0) { /* a frame too small for any 8-byte read */
		catacal__remap_c_kernel(ck)(k, e, n, out);
		return;
	}
	for (i = 0; i + 8 <= n; i += 8) {
		__m256i ev = _mm256_loadu_si256((const __m256i *)(const void *)(e + i));
		__m256i o = _mm256_cmpeq_epi32(ev, ones), xy = _mm256_srl_epi16(ev, cnt), off, q[4];
		__m256i odd = _mm256_setzero_si256(), c[4], wx, wy;
		uint32_t offs[8];

		off = _mm256_andnot_si256(o, _mm256_madd_epi16(_mm256_and_si256(xy, xmask), mul));
		if (!_mm256_testz_si256(_mm256_cmpgt_epi32(off, limv), ones)) {
			catacal__remap_c_kernel(ck)(k, e + i, 8, out + 3 * i);
			continue;
		}
		if (yuyv) /* all ones where x0 is odd */
			odd = _mm256_cmpeq_epi32(_mm256_and_si256(xy, one), one);
		_mm256_storeu_si256((__m256i *)(void *)offs, off);
		avx2_picks(src, st, offs, ctl, yuyv, odd, delta, q);
		avx2_planes(q, c); /* c[3]: the picks' -1 bytes, unused */
		avx2_weights(ev, &bl, &wx, &wy);
		c[0] = avx2_lerp(c[0], wx, wy, &bl);
		c[1] = avx2_lerp(c[1], wx, wy, &bl);
		c[2] = avx2_lerp(c[2], wx, wy, &bl);
		if (yuyv)
			avx2_yuv_rgb(c[0], c[1], c[2], &c[0], &c[1], &c[2]);
		avx2_store_rgb8(c[0], c[1], c[2], o, fr, fg, fb, out + 3 * i);
	}
	if (i < n)
		catacal__remap_c_kernel(ck)(k, e + i, n - i, out + 3 * i);
}

__attribute__((target("avx2"))) static void
avx2_rgb_bilinear(const struct cc_rk *k, const uint32_t *e, int n, uint8_t *out)
{
	avx2_rgb3_bilinear(k, e, n, out, 0);
}

__attribute__((target("avx2"))) static void
avx2_yuyv_rgb_bilinear(const struct cc_rk *k, const uint32_t *e, int n, uint8_t *out)
{
	avx2_rgb3_bilinear(k, e, n, out, 1);
}

/* YUYV -> RGB24 nearest, AVX2: each pixel's pair Y0 U Y1 V read as one dword (inside its
 * row), Y taken by the parity of x, then BT.601 as above */
__attribute__((target("avx2"))) static void
avx2_yuyv_rgb_nearest(const struct cc_rk *k, const uint32_t *e, int n, uint8_t *out)
{
	const int f = k->frac;
	const __m128i cnt = _mm_cvtsi32_si128(f);
	const __m256i half = _mm256_set1_epi32((1 << (f - 1)) * 0x10001);
	const __m256i mul = _mm256_set1_epi32((int)(k->stride << 16) | 2);
	const __m256i xmask = _mm256_set1_epi32((int)0xFFFFFFFE), ones = _mm256_set1_epi32(-1);
	const __m256i one = _mm256_set1_epi32(1), low = _mm256_set1_epi32(0xFF);
	const __m256i fr = _mm256_set1_epi32(k->fill[0]), fg = _mm256_set1_epi32(k->fill[1]);
	const __m256i fb = _mm256_set1_epi32(k->fill[2]);
	const uint8_t *src = k->src;
	int i;

	for (i = 0; i + 8 <= n; i += 8) {
		__m256i ev = _mm256_loadu_si256((const __m256i *)(const void *)(e + i));
		__m256i o = _mm256_cmpeq_epi32(ev, ones), xy, off, d, y, u, v;
		__m128i lo, hi;
		uint64_t a, b, c, dd;

		xy = _mm256_srl_epi16(_mm256_add_epi16(ev, half), cnt);
		off = _mm256_andnot_si256(o, _mm256_madd_epi16(_mm256_and_si256(xy, xmask), mul));
		lo = _mm256_castsi256_si128(off);
		hi = _mm256_extracti128_si256(off, 1);
		a = (uint64_t)_mm_cvtsi128_si64(lo);
		b = (uint64_t)_mm_extract_epi64(lo, 1);
		c = (uint64_t)_mm_cvtsi128_si64(hi);
		dd = (uint64_t)_mm_extract_epi64(hi, 1);
		d = _mm256_setr_epi64x((long long)pair2(src, a), (long long)pair2(src, b),
		                       (long long)pair2(src, c), (long long)pair2(src, dd));
		/* Y: byte 0 for an even x, byte 2 for an odd one */
		y = _mm256_srlv_epi32(d, _mm256_slli_epi32(_mm256_and_si256(xy, one), 4));
		y = _mm256_and_si256(y, low);
		u = _mm256_and_si256(_mm256_srli_epi32(d, 8), low);
		v = _mm256_srli_epi32(d, 24);
		avx2_yuv_rgb(y, u, v, &y, &u, &v);
		avx2_store_rgb8(y, u, v, o, fr, fg, fb, out + 3 * i);
	}
	if (i < n)
		catacal__remap_c_kernel(CC_YUYV_RGB_NEAREST)(k, e + i, n - i, out + 3 * i);
}


__attribute__((target("avx2"))) static void
avx2_rgbx_nearest(const struct cc_rk *k, const uint32_t *e, int n, uint8_t *out)
{
	const int f = k->frac;
	const __m128i cnt = _mm_cvtsi32_si128(f);
	const __m256i half = _mm256_set1_epi32((1 << (f - 1)) * 0x10001);
	const __m256i mul = _mm256_set1_epi32((int)(k->stride << 16) | 4);
	const __m256i ones = _mm256_set1_epi32(-1);
	const __m256i fill = _mm256_set1_epi32((int)((uint32_t)k->fill[0] |
	                                             (uint32_t)k->fill[1] << 8 |
	                                             (uint32_t)k->fill[2] << 16));
	int i;

	for (i = 0; i + 8 <= n; i += 8) {
		__m256i ev = _mm256_loadu_si256((const __m256i *)(const void *)(e + i));
		__m256i o = _mm256_cmpeq_epi32(ev, ones), px;
		uint64_t off[4];

		ev = _mm256_madd_epi16(_mm256_srl_epi16(_mm256_add_epi16(ev, half), cnt), mul);
		_mm256_storeu_si256((__m256i *)(void *)off, _mm256_andnot_si256(o, ev));
		px = _mm256_inserti128_si256(_mm256_castsi128_si256(rgbx4(k->src, off)),
		                             rgbx4(k->src, off + 2), 1);
		_mm256_storeu_si256((__m256i *)(void *)(out + 4 * i), _mm256_blendv_epi8(px, fill, o));
	}
	if (i < n)
		catacal__remap_c_kernel(CC_RGBX_NEAREST)(k, e + i, n - i, out + 4 * i);
}

__attribute__((target("avx2"))) static void
avx2_rgbx_bilinear(const struct cc_rk *k, const uint32_t *e, int n, uint8_t *out)
{
	const int f = k->frac;
	const size_t st = k->stride;
	const struct avx2_bl bl = avx2_bl_make(f);
	const __m128i cnt = _mm_cvtsi32_si128(f);
	const __m256i mul = _mm256_set1_epi32((int)(st << 16) | 4);
	/* top row bytes 0-7, bottom 8-15: channel c's footprint is bytes c, c + 4, c + 8, c + 12 */
	const __m256i ctl = _mm256_setr_epi8(0, 4, 8, 12, 1, 5, 9, 13, 2, 6, 10, 14, 3, 7, 11, 15,
	                                     0, 4, 8, 12, 1, 5, 9, 13, 2, 6, 10, 14, 3, 7, 11, 15);
	const __m256i ones = _mm256_set1_epi32(-1), zero = _mm256_setzero_si256();
	const __m256i fill = _mm256_set1_epi32((int)((uint32_t)k->fill[0] |
	                                             (uint32_t)k->fill[1] << 8 |
	                                             (uint32_t)k->fill[2] << 16));
	const uint8_t *src = k->src;
	int i, m;

	for (i = 0; i + 8 <= n; i += 8) {
		__m256i ev = _mm256_loadu_si256((const __m256i *)(const void *)(e + i));
		__m256i o = _mm256_cmpeq_epi32(ev, ones), off, q[4], c[4], wx, wy;
		uint32_t offs[8];

		off = _mm256_andnot_si256(o, _mm256_madd_epi16(_mm256_srl_epi16(ev, cnt), mul));
		_mm256_storeu_si256((__m256i *)(void *)offs, off);
		avx2_picks(src, st, offs, ctl, 0, zero, zero, q);
		avx2_planes(q, c);
		avx2_weights(ev, &bl, &wx, &wy);
		for (m = 0; m < 4; m++)
			c[m] = avx2_lerp(c[m], wx, wy, &bl);
		c[0] = _mm256_or_si256(_mm256_or_si256(c[0], _mm256_slli_epi32(c[1], 8)),
		                       _mm256_or_si256(_mm256_slli_epi32(c[2], 16),
		                                       _mm256_slli_epi32(c[3], 24)));
		_mm256_storeu_si256((__m256i *)(void *)(out + 4 * i), _mm256_blendv_epi8(c[0], fill, o));
	}
	if (i < n)
		catacal__remap_c_kernel(CC_RGBX_BILINEAR)(k, e + i, n - i, out + 4 * i);
}

/*
 * YUYV -> YUYV nearest, AVX2: 16 pixels (8 output pairs) per step. The Y samples as in
 * avx2_nearest(); each pair's chroma entry (its first pixel's, or its second's where the
 * first is outside) from the even and odd entries deinterleaved, its pair Y0 U Y1 V read
 * as one dword, U and V kept; then Y and (U, V) interleaved into the 32 output bytes.
 */
__attribute__((target("avx2"))) static void
avx2_yuyv_yuyv_nearest(const struct cc_rk *k, const uint32_t *e, int n, uint8_t *out)
{
	const int f = k->frac;
	const __m128i cnt = _mm_cvtsi32_si128(f);
	const __m256i half = _mm256_set1_epi32((1 << (f - 1)) * 0x10001);
	const __m256i mul = _mm256_set1_epi32((int)(k->stride << 16) | 2);
	const __m256i ones = _mm256_set1_epi32(-1), low = _mm256_set1_epi32(0xFF);
	const __m256i deint = _mm256_setr_epi32(0, 2, 4, 6, 1, 3, 5, 7);
	const __m256i xpair = _mm256_set1_epi32((int)0xFFFFFFFE); /* 2 (U' & ~1): the pair */
	const __m128i fy = _mm_set1_epi8((char)k->fill_yuv[0]);
	const __m256i fuv = _mm256_set1_epi32(k->fill_yuv[1] | k->fill_yuv[2] << 8);
	const uint8_t *src = k->src;
	int i;

	for (i = 0; i + 16 <= n; i += 16) {
		__m256i e0 = _mm256_loadu_si256((const __m256i *)(const void *)(e + i));
		__m256i e1 = _mm256_loadu_si256((const __m256i *)(const void *)(e + i + 8));
		__m256i o0 = _mm256_cmpeq_epi32(e0, ones), o1 = _mm256_cmpeq_epi32(e1, ones);
		__m256i d0, d1, ev, od, c, oc, d, uv;
		__m128i y, cc;
		uint64_t off[8], po[4]; /* two offsets per element, the first in the low half */

		/* the pairs' chroma entries, in order */
		d0 = _mm256_permutevar8x32_epi32(e0, deint); /* e0 e2 e4 e6 | e1 e3 e5 e7 */
		d1 = _mm256_permutevar8x32_epi32(e1, deint);
		ev = _mm256_permute2x128_si256(d0, d1, 0x20);
		od = _mm256_permute2x128_si256(d0, d1, 0x31);
		c = _mm256_blendv_epi8(ev, od, _mm256_cmpeq_epi32(ev, ones));
		oc = _mm256_cmpeq_epi32(c, ones);
		c = _mm256_and_si256(_mm256_srl_epi16(_mm256_add_epi16(c, half), cnt), xpair);
		_mm256_storeu_si256((__m256i *)(void *)po, _mm256_andnot_si256(oc, _mm256_madd_epi16(c, mul)));
		/* the Y samples */
		e0 = _mm256_madd_epi16(_mm256_srl_epi16(_mm256_add_epi16(e0, half), cnt), mul);
		e1 = _mm256_madd_epi16(_mm256_srl_epi16(_mm256_add_epi16(e1, half), cnt), mul);
		_mm256_storeu_si256((__m256i *)(void *)off, _mm256_andnot_si256(o0, e0));
		_mm256_storeu_si256((__m256i *)(void *)(off + 4), _mm256_andnot_si256(o1, e1));
		y = avx2_bytes16(src, off, o0, o1, fy);
		/* the pairs' dwords Y0 U Y1 V -> U | V << 8, the fill where both are outside */
		d = _mm256_setr_epi32((int)rd32(src + (uint32_t)po[0]), (int)rd32(src + (po[0] >> 32)),
		                      (int)rd32(src + (uint32_t)po[1]), (int)rd32(src + (po[1] >> 32)),
		                      (int)rd32(src + (uint32_t)po[2]), (int)rd32(src + (po[2] >> 32)),
		                      (int)rd32(src + (uint32_t)po[3]), (int)rd32(src + (po[3] >> 32)));
		uv = _mm256_or_si256(_mm256_and_si256(_mm256_srli_epi32(d, 8), low),
		                     _mm256_slli_epi32(_mm256_srli_epi32(d, 24), 8));
		uv = _mm256_blendv_epi8(uv, fuv, oc);
		cc = _mm_packus_epi32(_mm256_castsi256_si128(uv), _mm256_extracti128_si256(uv, 1));
		_mm_storeu_si128((__m128i *)(void *)(out + 2 * i), _mm_unpacklo_epi8(y, cc));
		_mm_storeu_si128((__m128i *)(void *)(out + 2 * i + 16), _mm_unpackhi_epi8(y, cc));
	}
	if (i < n)
		catacal__remap_c_kernel(CC_YUYV_YUYV_NEAREST)(k, e + i, n - i, out + 2 * i);
}

/*
 * YUYV -> YUYV bilinear, AVX2: 16 pixels (8 output pairs) per step. Y of each pixel as in
 * avx2_bilinear() (two blocks of 8); the U, V of the 8 pairs at their chroma entries
 * (deinterleaved as in avx2_yuyv_yuyv_nearest()) as avx2_rgb3_bilinear() interpolates
 * them, its Y plane skipped; then interleaved into the 32 output bytes. A step whose
 * chroma reads (8 bytes per footprint row) would pass the end of the frame goes to the C
 * kernel.
 */
__attribute__((target("avx2"))) static void
avx2_yuyv_yuyv_bilinear(const struct cc_rk *k, const uint32_t *e, int n, uint8_t *out)
{
	const int f = k->frac;
	const size_t st = k->stride;
	const struct avx2_bl bl = avx2_bl_make(f);
	const __m128i cnt = _mm_cvtsi32_si128(f);
	const __m256i mul = _mm256_set1_epi32((int)(st << 16) | 2);
	const __m256i xmask = _mm256_set1_epi32((int)0xFFFFFFFE);
	/* U and V footprints from the pair's first byte (avx2_rgb3_bilinear()'s YUYV control
	 * without its Y dword), for an even x0; odd: + delta */
	const __m256i ctl = _mm256_setr_epi8(1, 1, 9, 9, 3, 3, 11, 11, -1, -1, -1, -1, -1, -1,
	                                     -1, -1, 1, 1, 9, 9, 3, 3, 11, 11, -1, -1, -1, -1,
	                                     -1, -1, -1, -1);
	const __m256i delta = _mm256_setr_epi8(0, 4, 0, 4, 0, 4, 0, 4, 0, 0, 0, 0, 0, 0, 0, 0, 0,
	                                       4, 0, 4, 0, 4, 0, 4, 0, 0, 0, 0, 0, 0, 0, 0);
	const __m256i ones = _mm256_set1_epi32(-1), one = _mm256_set1_epi32(1);
	const __m256i deint = _mm256_setr_epi32(0, 2, 4, 6, 1, 3, 5, 7);
	const __m256i fy = _mm256_set1_epi32(k->fill_yuv[0]);
	const __m256i fuv = _mm256_set1_epi32(k->fill_yuv[1] | k->fill_yuv[2] << 8);
	const long lim = (long)k->bytes - (long)st - 8; /* largest offset an 8-byte read allows */
	const __m256i limv = _mm256_set1_epi32((int)(lim < 0 ? 0 : lim));
	const uint8_t *src = k->src;
	int i;

	if (lim < 0) { /* a frame too small for any 8-byte read */
		catacal__remap_c_kernel(CC_YUYV_YUYV_BILINEAR)(k, e, n, out);
		return;
	}
	for (i = 0; i + 16 <= n; i += 16) {
		__m256i e0 = _mm256_loadu_si256((const __m256i *)(const void *)(e + i));
		__m256i e1 = _mm256_loadu_si256((const __m256i *)(const void *)(e + i + 8));
		__m256i d0 = _mm256_permutevar8x32_epi32(e0, deint), d1, ev, od, cv, oc, xy, off;
		__m256i odd, q[4], c[4], wx, wy, ya, yb, uv;
		__m128i y16, cc;
		uint32_t offs[8];

		d1 = _mm256_permutevar8x32_epi32(e1, deint);
		ev = _mm256_permute2x128_si256(d0, d1, 0x20);
		od = _mm256_permute2x128_si256(d0, d1, 0x31);
		cv = _mm256_blendv_epi8(ev, od, _mm256_cmpeq_epi32(ev, ones));
		oc = _mm256_cmpeq_epi32(cv, ones);
		xy = _mm256_srl_epi16(cv, cnt);
		off = _mm256_andnot_si256(oc, _mm256_madd_epi16(_mm256_and_si256(xy, xmask), mul));
		if (!_mm256_testz_si256(_mm256_cmpgt_epi32(off, limv), ones)) {
			catacal__remap_c_kernel(CC_YUYV_YUYV_BILINEAR)(k, e + i, 16, out + 2 * i);
			continue;
		}
		odd = _mm256_cmpeq_epi32(_mm256_and_si256(xy, one), one);
		_mm256_storeu_si256((__m256i *)(void *)offs, off);
		avx2_picks(src, st, offs, ctl, 1, odd, delta, q);
		avx2_planes(q, c); /* c[0]: U, c[1]: V of the 8 pairs; c[2], c[3] unused */
		avx2_weights(cv, &bl, &wx, &wy);
		c[0] = avx2_lerp(c[0], wx, wy, &bl);
		c[1] = avx2_lerp(c[1], wx, wy, &bl);
		uv = _mm256_blendv_epi8(_mm256_or_si256(c[0], _mm256_slli_epi32(c[1], 8)), fuv, oc);
		ya = avx2_bilinear8(src, st, f, &bl, e0, 1, fy);
		yb = avx2_bilinear8(src, st, f, &bl, e1, 1, fy);
		y16 = _mm_packus_epi16(
			_mm_packs_epi32(_mm256_castsi256_si128(ya), _mm256_extracti128_si256(ya, 1)),
			_mm_packs_epi32(_mm256_castsi256_si128(yb), _mm256_extracti128_si256(yb, 1)));
		cc = _mm_packus_epi32(_mm256_castsi256_si128(uv), _mm256_extracti128_si256(uv, 1));
		_mm_storeu_si128((__m128i *)(void *)(out + 2 * i), _mm_unpacklo_epi8(y16, cc));
		_mm_storeu_si128((__m128i *)(void *)(out + 2 * i + 16), _mm_unpackhi_epi8(y16, cc));
	}
	if (i < n)
		catacal__remap_c_kernel(CC_YUYV_YUYV_BILINEAR)(k, e + i, n - i, out + 2 * i);
}

int catacal__remap_x86_compiled(enum catacal_simd simd)
{
	return simd == CATACAL_SIMD_SSE2 || simd == CATACAL_SIMD_AVX2;
}

/* AVX2 needs the CPU's flag (leaf 7) and the OS saving the YMM state (OSXSAVE, XCR0) */
enum catacal_simd catacal__remap_x86_best(void)
{
	unsigned a, b, c, d, lo, hi;

	if (!__get_cpuid(1, &a, &b, &c, &d) || !(c & bit_OSXSAVE) || !(c & bit_AVX))
		return CATACAL_SIMD_SSE2;
	__asm__("xgetbv" : "=a"(lo), "=d"(hi) : "c"(0));
	(void)hi;
	if ((lo & 6) != 6 || !__get_cpuid_count(7, 0, &a, &b, &c, &d) || !(b & bit_AVX2))
		return CATACAL_SIMD_SSE2;
	return CATACAL_SIMD_AVX2;
}

/* AVX-512: the flags (leaf 7) and the OS saving the opmask and ZMM state (XCR0 bits 5-7) */
int catacal__x86_avx512(void)
{
	const unsigned need = bit_AVX512F | bit_AVX512DQ | bit_AVX512VL;
	unsigned a, b, c, d, lo, hi;

	if (catacal__remap_x86_best() != CATACAL_SIMD_AVX2)
		return 0;
	__asm__("xgetbv" : "=a"(lo), "=d"(hi) : "c"(0));
	(void)hi;
	return (lo & 0xE6) == 0xE6 && __get_cpuid_count(7, 0, &a, &b, &c, &d) && (b & need) == need;
}

cc_row_fn catacal__remap_x86_kernel(enum catacal_simd simd, enum cc_kind kind, size_t stride)
{
	if (stride > 32767) /* the offsets' multiply-add takes the stride as an int16 */
		return NULL;
	if (simd == CATACAL_SIMD_AVX2) {
		switch (kind) {
		case CC_G8_NEAREST: return avx2_g8_nearest;
		case CC_G8_BILINEAR: return avx2_g8_bilinear;
		case CC_YUYV_G8_NEAREST: return avx2_yuyv_g8_nearest;
		case CC_YUYV_G8_BILINEAR: return avx2_yuyv_g8_bilinear;
		case CC_RGB_NEAREST: return avx2_rgb_nearest;
		case CC_RGB_BILINEAR: return avx2_rgb_bilinear;
		case CC_YUYV_RGB_NEAREST: return avx2_yuyv_rgb_nearest;
		case CC_YUYV_RGB_BILINEAR: return avx2_yuyv_rgb_bilinear;
		case CC_RGBX_NEAREST: return avx2_rgbx_nearest;
		case CC_RGBX_BILINEAR: return avx2_rgbx_bilinear;
		case CC_YUYV_YUYV_NEAREST: return avx2_yuyv_yuyv_nearest;
		case CC_YUYV_YUYV_BILINEAR: return avx2_yuyv_yuyv_bilinear;
		default: break;
		}
	}
	if (simd == CATACAL_SIMD_SSE2 || simd == CATACAL_SIMD_AVX2) {
		switch (kind) {
		case CC_G8_NEAREST: return sse2_g8_nearest;
		case CC_G8_BILINEAR: return sse2_g8_bilinear;
		case CC_YUYV_G8_NEAREST: return sse2_yuyv_g8_nearest;
		case CC_YUYV_G8_BILINEAR: return sse2_yuyv_g8_bilinear;
		case CC_RGB_NEAREST: return sse2_rgb_nearest;
		case CC_RGB_BILINEAR: return sse2_rgb_bilinear;
		case CC_YUYV_RGB_NEAREST: return sse2_yuyv_rgb_nearest;
		case CC_YUYV_RGB_BILINEAR: return sse2_yuyv_rgb_bilinear;
		case CC_RGBX_NEAREST: return sse2_rgbx_nearest;
		case CC_RGBX_BILINEAR: return sse2_rgbx_bilinear;
		case CC_YUYV_YUYV_BILINEAR: return sse2_yuyv_yuyv_bilinear;
		default: break;
		}
	}
	return NULL;
}

#else /* no x86 SIMD in this build */

int catacal__remap_x86_compiled(enum catacal_simd simd)
{
	(void)simd;
	return 0;
}

enum catacal_simd catacal__remap_x86_best(void)
{
	return CATACAL_SIMD_NONE;
}

int catacal__x86_avx512(void)
{
	return 0;
}

cc_row_fn catacal__remap_x86_kernel(enum catacal_simd simd, enum cc_kind kind, size_t stride)
{
	(void)simd;
	(void)kind;
	(void)stride;
	return NULL;
}

#endif
