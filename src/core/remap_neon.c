/*
 * ARM AdvSIMD (NEON, AArch64) remap kernels, giving the bytes of the C kernels in remap.c
 * exactly. NEON has no gather: the 2 x 2 footprints are loaded with scalar loads into
 * vector lanes, the fractions and the two interpolation passes run 8 pixels at a time in
 * widening multiplies (u8 x u8 -> u16 for the rows, u16 x u16 -> u32 for the column).
 * RGB24, RGBX32 and YUYV -> RGB24 bilinear gather with table lookups, run the same passes
 * on three (four) planes and store with vst3 (vst4). The nearest kernels compute 8
 * offsets at a time in vector lanes and gather with scalar loads, two offsets per 64-bit
 * read (what bounds a gather is its memory operations).
 */
#include "remap_impl.h"

#if defined(__aarch64__) && defined(__ARM_NEON) && !defined(CATACAL_NO_SIMD)

#include <arm_neon.h>

#define OUTSIDE CATACAL_LUT_OUTSIDE

/* p00 | p01 << 8 of one row of a footprint (GREY8, or the Y samples of YUYV: bytes 0 and
 * 2 of a 4-byte read, inside the row since x0 <= width - 2) */
static inline uint16_t pair(const uint8_t *p, int yuyv)
{
	uint16_t a;
	uint32_t w;

	if (yuyv) {
		cc_memcpy(&w, p, 4);
		return (uint16_t)((w & 0xFFu) | ((w >> 8) & 0xFF00u));
	}
	cc_memcpy(&a, p, 2); /* little-endian: p[0] is the low byte */
	return a;
}

/* 8 pixels of neon_bilinear() at entries @p e: their values, the fill outside */
static CC_ALWAYS_INLINE uint8x8_t neon_bilinear8(const uint8_t *src, size_t st, int f,
                                                 const uint32_t *e, int yuyv, uint8_t fill)
{
	const uint32_t s = 1u << f, bpp = yuyv ? 2 : 1;
	const uint16x8_t fm = vdupq_n_u16((uint16_t)(s - 1)), s16 = vdupq_n_u16((uint16_t)s);
	const uint8x8_t s8 = vdup_n_u8((uint8_t)s);
	const uint32x4_t rnd = vdupq_n_u32(1u << (2 * f - 1)), ones = vdupq_n_u32(OUTSIDE);
	const uint32x4_t fillv = vdupq_n_u32(fill), lo16 = vdupq_n_u32(0xFFFFu);
	const int32x4_t shr = vdupq_n_s32(-2 * f), shf = vdupq_n_s32(-f), shv = vdupq_n_s32(-16 - f);
	uint32x4_t e0 = vld1q_u32(e), e1 = vld1q_u32(e + 4), a0, a1;
	uint16_t t[8], b[8];
	uint64_t off[4]; /* two offsets per element, the first in the low half */
	uint16x8_t tv, bv, u, v, fx, fy, h0, h1, ify;
	uint8x8_t fx8, ifx8;
	uint32x4_t rlo, rhi;
	int j;

	/* offsets (V >> F) stride + bpp (U >> F) in vector lanes, 0 outside */
	a0 = vmlaq_n_u32(vmulq_n_u32(vshlq_u32(vandq_u32(e0, lo16), shf), bpp), vshlq_u32(e0, shv),
	                 (uint32_t)st);
	a1 = vmlaq_n_u32(vmulq_n_u32(vshlq_u32(vandq_u32(e1, lo16), shf), bpp), vshlq_u32(e1, shv),
	                 (uint32_t)st);
	vst1q_u64(off, vreinterpretq_u64_u32(vbicq_u32(a0, vceqq_u32(e0, ones))));
	vst1q_u64(off + 2, vreinterpretq_u64_u32(vbicq_u32(a1, vceqq_u32(e1, ones))));
	for (j = 0; j < 4; j++) {
		const uint8_t *p = src + (uint32_t)off[j], *q = src + (off[j] >> 32);

		t[2 * j] = pair(p, yuyv);
		b[2 * j] = pair(p + st, yuyv);
		t[2 * j + 1] = pair(q, yuyv);
		b[2 * j + 1] = pair(q + st, yuyv);
	}
	tv = vld1q_u16(t);
	bv = vld1q_u16(b);
	u = vcombine_u16(vmovn_u32(e0), vmovn_u32(e1));
	v = vcombine_u16(vshrn_n_u32(e0, 16), vshrn_n_u32(e1, 16));
	fx = vandq_u16(u, fm);
	fy = vandq_u16(v, fm);
	fx8 = vmovn_u16(fx);
	ifx8 = vsub_u8(s8, fx8);
	h0 = vmlal_u8(vmull_u8(vmovn_u16(tv), ifx8), vshrn_n_u16(tv, 8), fx8);
	h1 = vmlal_u8(vmull_u8(vmovn_u16(bv), ifx8), vshrn_n_u16(bv, 8), fx8);
	ify = vsubq_u16(s16, fy);
	rlo = vmlal_u16(vmull_u16(vget_low_u16(h0), vget_low_u16(ify)), vget_low_u16(h1),
	                vget_low_u16(fy));
	rhi = vmlal_u16(vmull_u16(vget_high_u16(h0), vget_high_u16(ify)), vget_high_u16(h1),
	                vget_high_u16(fy));
	rlo = vshlq_u32(vaddq_u32(rlo, rnd), shr);
	rhi = vshlq_u32(vaddq_u32(rhi, rnd), shr);
	rlo = vbslq_u32(vceqq_u32(e0, ones), fillv, rlo);
	rhi = vbslq_u32(vceqq_u32(e1, ones), fillv, rhi);
	return vmovn_u16(vcombine_u16(vmovn_u32(rlo), vmovn_u32(rhi)));
}

static CC_ALWAYS_INLINE void neon_bilinear(const struct cc_rk *k, const uint32_t *e, int n,
                                           uint8_t *out, int yuyv)
{
	const uint8_t *src = k->src; /* locals: the stores to out may alias *k */
	const size_t st = k->stride;
	const int f = k->frac;
	const uint8_t fill = k->fill[0];
	int i;

	for (i = 0; i + 8 <= n; i += 8)
		vst1_u8(out + i, neon_bilinear8(src, st, f, e + i, yuyv, fill));
	if (i < n)
		catacal__remap_c_kernel(yuyv ? CC_YUYV_G8_BILINEAR : CC_G8_BILINEAR)(k, e + i, n - i,
		                                                              out + i);
}

static void neon_g8_bilinear(const struct cc_rk *k, const uint32_t *e, int n, uint8_t *out)
{
	neon_bilinear(k, e, n, out, 0);
}

static void neon_yuyv_g8_bilinear(const struct cc_rk *k, const uint32_t *e, int n,
                                  uint8_t *out)
{
	neon_bilinear(k, e, n, out, 1);
}

/*
 * Three-channel output, bilinear: the same widening multiplies as neon_bilinear() run per
 * channel (neon_lerp()) and vst3 interleaves the three planes into RGB24; YUYV -> RGB24
 * converts the interpolated Y, U, V with BT.601 in 32-bit lanes and a saturating narrow
 * (the clamp of yuv_to_rgb()).
 */
static inline uint16x8_t neon_lerp(uint16x8_t tv, uint16x8_t bv, uint8x8_t fx8, uint8x8_t ifx8,
                                   uint16x8_t fy, uint16x8_t ify, uint32x4_t rnd, int32x4_t shr)
{
	uint16x8_t h0 = vmlal_u8(vmull_u8(vmovn_u16(tv), ifx8), vshrn_n_u16(tv, 8), fx8);
	uint16x8_t h1 = vmlal_u8(vmull_u8(vmovn_u16(bv), ifx8), vshrn_n_u16(bv, 8), fx8);
	uint32x4_t lo = vmlal_u16(vmull_u16(vget_low_u16(h0), vget_low_u16(ify)), vget_low_u16(h1),
	                          vget_low_u16(fy));
	uint32x4_t hi = vmlal_u16(vmull_u16(vget_high_u16(h0), vget_high_u16(ify)),
	                          vget_high_u16(h1), vget_high_u16(fy));

	lo = vshlq_u32(vaddq_u32(lo, rnd), shr);
	hi = vshlq_u32(vaddq_u32(hi, rnd), shr);
	return vcombine_u16(vmovn_u32(lo), vmovn_u32(hi));
}

/* (298 (Y - 16) + cu U + cv V + 128 + ...) >> 8 of 4 pixels, as yuv_to_rgb() before the clamp */
static inline int32x4_t neon_bt601(int32x4_t c, int32x4_t d, int32x4_t e, int32_t kd,
                                   int32_t ke)
{
	int32x4_t t = vmlaq_n_s32(vmlaq_n_s32(vmulq_n_s32(c, 298), d, kd), e, ke);

	return vshrq_n_s32(vaddq_s32(t, vdupq_n_s32(128)), 8);
}

static inline uint8x8_t neon_clamp8(int32x4_t lo, int32x4_t hi)
{
	return vqmovun_s16(vcombine_s16(vmovn_s32(lo), vmovn_s32(hi)));
}

/* BT.601 of 8 interpolated Y, U, V (16-bit lanes) into RGB24 planes, as yuv_to_rgb() */
static inline void neon_yuv_rgb8(const uint16x8_t ch[3], uint8x8x3_t *px)
{
	int32x4_t yl = vsubq_s32(vreinterpretq_s32_u32(vmovl_u16(vget_low_u16(ch[0]))),
	                         vdupq_n_s32(16));
	int32x4_t yh = vsubq_s32(vreinterpretq_s32_u32(vmovl_u16(vget_high_u16(ch[0]))),
	                         vdupq_n_s32(16));
	int32x4_t ul = vsubq_s32(vreinterpretq_s32_u32(vmovl_u16(vget_low_u16(ch[1]))),
	                         vdupq_n_s32(128));
	int32x4_t uh = vsubq_s32(vreinterpretq_s32_u32(vmovl_u16(vget_high_u16(ch[1]))),
	                         vdupq_n_s32(128));
	int32x4_t vl = vsubq_s32(vreinterpretq_s32_u32(vmovl_u16(vget_low_u16(ch[2]))),
	                         vdupq_n_s32(128));
	int32x4_t vh = vsubq_s32(vreinterpretq_s32_u32(vmovl_u16(vget_high_u16(ch[2]))),
	                         vdupq_n_s32(128));

	px->val[0] = neon_clamp8(neon_bt601(yl, ul, vl, 0, 409), neon_bt601(yh, uh, vh, 0, 409));
	px->val[1] = neon_clamp8(neon_bt601(yl, ul, vl, -100, -208),
	                         neon_bt601(yh, uh, vh, -100, -208));
	px->val[2] = neon_clamp8(neon_bt601(yl, ul, vl, 516, 0), neon_bt601(yh, uh, vh, 516, 0));
}

/*
 * RGB24 and YUYV -> RGB24 bilinear with table lookups: each pixel's two footprint rows
 * are read as 8 bytes (RGB24: R0 G0 B0 R1 G1 B1 and 2 more; YUYV: from the first byte of
 * x0's pair), four pixels' rows fill a 64-byte table, and one tbl per channel and row
 * picks the (p00, p01) byte pairs of all 8 pixels at once (YUYV: the picks of a pixel
 * with an odd x0 move, as in the AVX2 kernel). The 8-byte reads pass the footprint by up
 * to 2 (RGB24) or 4 (YUYV) bytes: a block whose bottom-row read would pass the end of the
 * frame goes to the C kernel (the last row's last pixels only).
 */
enum { TBL_RGB = 0, TBL_YUYV = 1, TBL_RGBX = 2 };

static CC_ALWAYS_INLINE void neon_tbl_bilinear(const struct cc_rk *k, const uint32_t *e, int n,
                                               uint8_t *out, int mode)
{
	/* RGB24: bytes (c, c + 3) of each pixel's 8; YUYV (from the pair's first byte): Y
	 * (0, 2), U (1, 1), V (3, 3) for an even x0, + (2, 2), (0, 4), (0, 4) for an odd one;
	 * RGBX32: (c, c + 4), four channels */
	static const uint8_t pick[3][4][16] = {
		{{0, 3, 8, 11, 16, 19, 24, 27, 32, 35, 40, 43, 48, 51, 56, 59},
		 {1, 4, 9, 12, 17, 20, 25, 28, 33, 36, 41, 44, 49, 52, 57, 60},
		 {2, 5, 10, 13, 18, 21, 26, 29, 34, 37, 42, 45, 50, 53, 58, 61},
		 {0}},
		{{0, 2, 8, 10, 16, 18, 24, 26, 32, 34, 40, 42, 48, 50, 56, 58},
		 {1, 1, 9, 9, 17, 17, 25, 25, 33, 33, 41, 41, 49, 49, 57, 57},
		 {3, 3, 11, 11, 19, 19, 27, 27, 35, 35, 43, 43, 51, 51, 59, 59},
		 {0}},
		{{0, 4, 8, 12, 16, 20, 24, 28, 32, 36, 40, 44, 48, 52, 56, 60},
		 {1, 5, 9, 13, 17, 21, 25, 29, 33, 37, 41, 45, 49, 53, 57, 61},
		 {2, 6, 10, 14, 18, 22, 26, 30, 34, 38, 42, 46, 50, 54, 58, 62},
		 {3, 7, 11, 15, 19, 23, 27, 31, 35, 39, 43, 47, 51, 55, 59, 63}},
	};
	const int yuyv = mode == TBL_YUYV, rgbx = mode == TBL_RGBX;
	const uint32_t bpp = yuyv ? 2 : rgbx ? 4 : 3, obpp = rgbx ? 4 : 3; /* source, output */
	const int f = k->frac;
	const uint32_t s = 1u << f;
	const size_t st = k->stride;
	const long lim = (long)k->bytes - (long)st - 8;
	const enum cc_kind ck = yuyv ? CC_YUYV_RGB_BILINEAR : rgbx ? CC_RGBX_BILINEAR
	                                                            : CC_RGB_BILINEAR;
	const uint16x8_t fm = vdupq_n_u16((uint16_t)(s - 1)), s16 = vdupq_n_u16((uint16_t)s);
	const uint16x8_t one16 = vdupq_n_u16(1);
	const uint16x8_t dy = vdupq_n_u16(0x0202), duv = vdupq_n_u16(0x0400);
	const uint8x8_t s8 = vdup_n_u8((uint8_t)s);
	const uint32x4_t rnd = vdupq_n_u32(1u << (2 * f - 1)), ones = vdupq_n_u32(OUTSIDE);
	const uint32x4_t umask = vdupq_n_u32(yuyv ? 0xFFFEu : 0xFFFFu);
	const uint32x4_t limv = vdupq_n_u32((uint32_t)(lim < 0 ? 0 : lim));
	const int16x8_t shf16 = vdupq_n_s16((int16_t)-f);
	const int32x4_t shr = vdupq_n_s32(-2 * f), shf = vdupq_n_s32(-f), shv = vdupq_n_s32(-16 - f);
	const uint8x8_t f0 = vdup_n_u8(k->fill[0]), f1 = vdup_n_u8(k->fill[1]);
	const uint8x8_t f2 = vdup_n_u8(k->fill[2]), f3 = vdup_n_u8(0);
	const uint8x16_t p0 = vld1q_u8(pick[mode][0]), p1 = vld1q_u8(pick[mode][1]);
	const uint8x16_t p2 = vld1q_u8(pick[mode][2]), p3 = vld1q_u8(pick[mode][3]);
	int i, m;

	if (lim < 0) {
		catacal__remap_c_kernel(ck)(k, e, n, out);
		return;
	}
	for (i = 0; i + 8 <= n; i += 8) {
		uint32x4_t e0 = vld1q_u32(e + i), e1 = vld1q_u32(e + i + 4);
		uint32x4_t o0 = vceqq_u32(e0, ones), o1 = vceqq_u32(e1, ones), a0, a1;
		uint32_t off[8];
		uint8x16x4_t top, bot;
		uint16x8_t u, v, fx, fy, ify, ch[4];
		uint8x16_t q0 = p0, q1 = p1, q2 = p2;
		uint8x8_t fx8, ifx8, o8;
		uint8x8x3_t px;
		uint8x8x4_t px4;

		/* offsets: (V >> F) stride + bpp (U >> F) (YUYV: 2 ((U >> F) & ~1)); 0 outside */
		a0 = vandq_u32(vshlq_u32(vandq_u32(e0, vdupq_n_u32(0xFFFFu)), shf), umask);
		a1 = vandq_u32(vshlq_u32(vandq_u32(e1, vdupq_n_u32(0xFFFFu)), shf), umask);
		a0 = vmlaq_n_u32(vmulq_n_u32(a0, bpp), vshlq_u32(e0, shv), (uint32_t)st);
		a1 = vmlaq_n_u32(vmulq_n_u32(a1, bpp), vshlq_u32(e1, shv), (uint32_t)st);
		a0 = vbicq_u32(a0, o0);
		a1 = vbicq_u32(a1, o1);
		if (vmaxvq_u32(vorrq_u32(vcgtq_u32(a0, limv), vcgtq_u32(a1, limv)))) {
			catacal__remap_c_kernel(ck)(k, e + i, 8, out + obpp * (size_t)i);
			continue;
		}
		vst1q_u32(off, a0);
		vst1q_u32(off + 4, a1);
		for (m = 0; m < 4; m++) {
			const uint8_t *pa = k->src + off[2 * m], *pb = k->src + off[2 * m + 1];

			top.val[m] = vcombine_u8(vld1_u8(pa), vld1_u8(pb));
			bot.val[m] = vcombine_u8(vld1_u8(pa + st), vld1_u8(pb + st));
		}
		u = vcombine_u16(vmovn_u32(e0), vmovn_u32(e1));
		v = vcombine_u16(vshrn_n_u32(e0, 16), vshrn_n_u32(e1, 16));
		if (yuyv) { /* odd x0: move each pixel's picks (a u16 lane) by the deltas */
			uint16x8_t odd = vceqq_u16(vandq_u16(vshlq_u16(u, shf16), one16), one16);

			q0 = vreinterpretq_u8_u16(vaddq_u16(vreinterpretq_u16_u8(p0), vandq_u16(odd, dy)));
			q1 = vreinterpretq_u8_u16(vaddq_u16(vreinterpretq_u16_u8(p1), vandq_u16(odd, duv)));
			q2 = vreinterpretq_u8_u16(vaddq_u16(vreinterpretq_u16_u8(p2), vandq_u16(odd, duv)));
		}
		fx = vandq_u16(u, fm);
		fy = vandq_u16(v, fm);
		fx8 = vmovn_u16(fx);
		ifx8 = vsub_u8(s8, fx8);
		ify = vsubq_u16(s16, fy);
		ch[0] = neon_lerp(vreinterpretq_u16_u8(vqtbl4q_u8(top, q0)),
		                  vreinterpretq_u16_u8(vqtbl4q_u8(bot, q0)), fx8, ifx8, fy, ify, rnd, shr);
		ch[1] = neon_lerp(vreinterpretq_u16_u8(vqtbl4q_u8(top, q1)),
		                  vreinterpretq_u16_u8(vqtbl4q_u8(bot, q1)), fx8, ifx8, fy, ify, rnd, shr);
		ch[2] = neon_lerp(vreinterpretq_u16_u8(vqtbl4q_u8(top, q2)),
		                  vreinterpretq_u16_u8(vqtbl4q_u8(bot, q2)), fx8, ifx8, fy, ify, rnd, shr);
		o8 = vmovn_u16(vcombine_u16(vmovn_u32(o0), vmovn_u32(o1)));
		if (rgbx) {
			ch[3] = neon_lerp(vreinterpretq_u16_u8(vqtbl4q_u8(top, p3)),
			                  vreinterpretq_u16_u8(vqtbl4q_u8(bot, p3)), fx8, ifx8, fy, ify,
			                  rnd, shr);
			px4.val[0] = vbsl_u8(o8, f0, vmovn_u16(ch[0]));
			px4.val[1] = vbsl_u8(o8, f1, vmovn_u16(ch[1]));
			px4.val[2] = vbsl_u8(o8, f2, vmovn_u16(ch[2]));
			px4.val[3] = vbsl_u8(o8, f3, vmovn_u16(ch[3]));
			vst4_u8(out + 4 * i, px4);
			continue;
		}
		if (yuyv)
			neon_yuv_rgb8(ch, &px);
		else {
			px.val[0] = vmovn_u16(ch[0]);
			px.val[1] = vmovn_u16(ch[1]);
			px.val[2] = vmovn_u16(ch[2]);
		}
		px.val[0] = vbsl_u8(o8, f0, px.val[0]);
		px.val[1] = vbsl_u8(o8, f1, px.val[1]);
		px.val[2] = vbsl_u8(o8, f2, px.val[2]);
		vst3_u8(out + 3 * i, px);
	}
	if (i < n)
		catacal__remap_c_kernel(ck)(k, e + i, n - i, out + obpp * (size_t)i);
}

static void neon_rgb_bilinear(const struct cc_rk *k, const uint32_t *e, int n, uint8_t *out)
{
	neon_tbl_bilinear(k, e, n, out, TBL_RGB);
}

static void neon_yuyv_rgb_bilinear(const struct cc_rk *k, const uint32_t *e, int n,
                                       uint8_t *out)
{
	neon_tbl_bilinear(k, e, n, out, TBL_YUYV);
}

static void neon_rgbx_bilinear(const struct cc_rk *k, const uint32_t *e, int n, uint8_t *out)
{
	neon_tbl_bilinear(k, e, n, out, TBL_RGBX);
}

/*
 * Nearest: 8 entries per step; offsets (V' stride + bpp U', with U' V' the rounded
 * coordinates; YUYV -> RGB24: the pixel's pair, 4 (U' / 2)) in vector lanes, 0 outside,
 * spilled and read back two per 64-bit load. GREY8 and YUYV -> GREY8: the 8 bytes
 * merged in a register, the outside ones blended in. RGB24 and RGBX32: each pixel is one
 * 4-byte load and store (RGB24: the store's 4th byte is the next pixel's R, so the block
 * stops before the row's last pixel and a read that would pass the frame's end sends the
 * block to the C kernel), the outside pixels filled after. YUYV -> RGB24: the pairs'
 * dwords, Y by the parity of x, BT.601 as in the bilinear kernel, vst3.
 */
static CC_ALWAYS_INLINE void neon_offsets8(const struct cc_rk *k, const uint32_t *e,
                                           uint32_t bpp, int pair, uint64_t off[4],
                                           uint32x4_t o[2], uint32x4_t x[2])
{
	const int f = k->frac;
	const uint32x4_t half = vdupq_n_u32((1u << (f - 1)) * 0x10001u);
	const uint32x4_t ones = vdupq_n_u32(OUTSIDE), lo16 = vdupq_n_u32(0xFFFFu);
	const int32x4_t shf = vdupq_n_s32(-f), shv = vdupq_n_s32(-16 - f);
	int j;

	for (j = 0; j < 2; j++) {
		uint32x4_t ev = vld1q_u32(e + 4 * j), a = vaddq_u32(ev, half), u;

		o[j] = vceqq_u32(ev, ones);
		x[j] = vshlq_u32(vandq_u32(a, lo16), shf);
		u = pair ? vandq_u32(x[j], vdupq_n_u32(~1u)) : x[j];
		a = vmlaq_n_u32(vmulq_n_u32(u, bpp), vshlq_u32(a, shv), (uint32_t)k->stride);
		vst1q_u64(off + 2 * j, vreinterpretq_u64_u32(vbicq_u32(a, o[j])));
	}
}

static CC_ALWAYS_INLINE void neon_nearest(const struct cc_rk *k, const uint32_t *e, int n,
                                          uint8_t *out, int yuyv)
{
	const uint8_t *src = k->src;
	const uint8x8_t fillv = vdup_n_u8(k->fill[0]);
	int i;

	for (i = 0; i + 8 <= n; i += 8) {
		uint64_t off[4], q0, q1, q2, q3, w;
		uint32x4_t o[2], x[2];
		uint8x8_t o8;

		neon_offsets8(k, e + i, yuyv ? 2 : 1, 0, off, o, x);
		q0 = off[0];
		q1 = off[1];
		q2 = off[2];
		q3 = off[3];
		w = (uint64_t)src[(uint32_t)q0] | (uint64_t)src[q0 >> 32] << 8 |
		    (uint64_t)src[(uint32_t)q1] << 16 | (uint64_t)src[q1 >> 32] << 24 |
		    (uint64_t)src[(uint32_t)q2] << 32 | (uint64_t)src[q2 >> 32] << 40 |
		    (uint64_t)src[(uint32_t)q3] << 48 | (uint64_t)src[q3 >> 32] << 56;
		o8 = vmovn_u16(vcombine_u16(vmovn_u32(o[0]), vmovn_u32(o[1])));
		vst1_u8(out + i, vbsl_u8(o8, fillv, vcreate_u8(w)));
	}
	if (i < n)
		catacal__remap_c_kernel(yuyv ? CC_YUYV_G8_NEAREST : CC_G8_NEAREST)(k, e + i, n - i,
		                                                            out + i);
}

static void neon_g8_nearest(const struct cc_rk *k, const uint32_t *e, int n, uint8_t *out)
{
	neon_nearest(k, e, n, out, 0);
}

static void neon_yuyv_g8_nearest(const struct cc_rk *k, const uint32_t *e, int n,
                                 uint8_t *out)
{
	neon_nearest(k, e, n, out, 1);
}

static CC_ALWAYS_INLINE void neon_copy4(const uint8_t *src, const uint64_t *off, uint8_t *out,
                                        size_t bpp)
{
	int j;

	for (j = 0; j < 4; j++) {
		uint32_t a, b;

		cc_memcpy(&a, src + (uint32_t)off[j], 4);
		cc_memcpy(&b, src + (off[j] >> 32), 4);
		cc_memcpy(out + bpp * (size_t)(2 * j), &a, 4);
		cc_memcpy(out + bpp * (size_t)(2 * j + 1), &b, 4);
	}
}

static CC_ALWAYS_INLINE void neon_fill(uint32x4_t o0, uint32x4_t o1, const uint8_t fill[3],
                                       int rgbx, uint8_t *out)
{
	uint32_t m[8];
	int j;

	if (!vmaxvq_u32(vorrq_u32(o0, o1)))
		return;
	vst1q_u32(m, o0);
	vst1q_u32(m + 4, o1);
	for (j = 0; j < 8; j++)
		if (m[j]) {
			uint8_t *p = out + (rgbx ? 4 : 3) * j;

			p[0] = fill[0];
			p[1] = fill[1];
			p[2] = fill[2];
			if (rgbx)
				p[3] = 0;
		}
}

static void neon_rgb_nearest(const struct cc_rk *k, const uint32_t *e, int n, uint8_t *out)
{
	const uint64_t lim = k->bytes - 4; /* largest offset a 4-byte read allows */
	int i;

	if (k->bytes < 4) { /* a frame too small for any 4-byte read */
		catacal__remap_c_kernel(CC_RGB_NEAREST)(k, e, n, out);
		return;
	}
	for (i = 0; i + 8 < n; i += 8) {
		uint64_t off[4];
		uint32x4_t o[2], x[2];
		int j, far = 0;

		neon_offsets8(k, e + i, 3, 0, off, o, x);
		for (j = 0; j < 4; j++)
			far |= (uint32_t)off[j] > lim || (off[j] >> 32) > lim;
		if (far) {
			catacal__remap_c_kernel(CC_RGB_NEAREST)(k, e + i, 8, out + 3 * i);
			continue;
		}
		neon_copy4(k->src, off, out + 3 * i, 3);
		neon_fill(o[0], o[1], k->fill, 0, out + 3 * i);
	}
	if (i < n)
		catacal__remap_c_kernel(CC_RGB_NEAREST)(k, e + i, n - i, out + 3 * i);
}

static void neon_rgbx_nearest(const struct cc_rk *k, const uint32_t *e, int n, uint8_t *out)
{
	int i;

	for (i = 0; i + 8 <= n; i += 8) {
		uint64_t off[4];
		uint32x4_t o[2], x[2];

		neon_offsets8(k, e + i, 4, 0, off, o, x);
		neon_copy4(k->src, off, out + 4 * i, 4);
		neon_fill(o[0], o[1], k->fill, 1, out + 4 * i);
	}
	if (i < n)
		catacal__remap_c_kernel(CC_RGBX_NEAREST)(k, e + i, n - i, out + 4 * i);
}

static void neon_yuyv_rgb_nearest(const struct cc_rk *k, const uint32_t *e, int n,
                                  uint8_t *out)
{
	const uint8x8_t f0 = vdup_n_u8(k->fill[0]), f1 = vdup_n_u8(k->fill[1]);
	const uint8x8_t f2 = vdup_n_u8(k->fill[2]);
	const uint32x4_t low = vdupq_n_u32(0xFFu), one = vdupq_n_u32(1);
	int i, j;

	for (i = 0; i + 8 <= n; i += 8) {
		uint64_t off[4];
		uint32_t d[8];
		uint32x4_t o[2], x[2], y[2], u[2], v[2];
		uint16x8_t ch[3];
		uint8x8x3_t px;
		uint8x8_t o8;

		neon_offsets8(k, e + i, 2, 1, off, o, x);
		for (j = 0; j < 4; j++) {
			cc_memcpy(&d[2 * j], k->src + (uint32_t)off[j], 4);
			cc_memcpy(&d[2 * j + 1], k->src + (off[j] >> 32), 4);
		}
		for (j = 0; j < 2; j++) {
			uint32x4_t dv = vld1q_u32(d + 4 * j);
			/* Y: byte 0 for an even x, byte 2 for an odd one */
			int32x4_t sh = vnegq_s32(vreinterpretq_s32_u32(vshlq_n_u32(vandq_u32(x[j], one), 4)));

			y[j] = vandq_u32(vshlq_u32(dv, sh), low);
			u[j] = vandq_u32(vshrq_n_u32(dv, 8), low);
			v[j] = vshrq_n_u32(dv, 24);
		}
		ch[0] = vcombine_u16(vmovn_u32(y[0]), vmovn_u32(y[1]));
		ch[1] = vcombine_u16(vmovn_u32(u[0]), vmovn_u32(u[1]));
		ch[2] = vcombine_u16(vmovn_u32(v[0]), vmovn_u32(v[1]));
		neon_yuv_rgb8(ch, &px);
		o8 = vmovn_u16(vcombine_u16(vmovn_u32(o[0]), vmovn_u32(o[1])));
		px.val[0] = vbsl_u8(o8, f0, px.val[0]);
		px.val[1] = vbsl_u8(o8, f1, px.val[1]);
		px.val[2] = vbsl_u8(o8, f2, px.val[2]);
		vst3_u8(out + 3 * i, px);
	}
	if (i < n)
		catacal__remap_c_kernel(CC_YUYV_RGB_NEAREST)(k, e + i, n - i, out + 3 * i);
}

/* YUYV -> YUYV nearest: the Y samples as neon_nearest(), each pair's U, V (at its chroma
 * entry, as yuyv_yuyv_nearest()) read one pair at a time, then zipped into Y U Y V */
static void neon_yuyv_yuyv_nearest(const struct cc_rk *k, const uint32_t *e, int n,
                                   uint8_t *out)
{
	const int f = k->frac;
	const uint32_t half = (1u << (f - 1)) * 0x10001u;
	const uint8_t *src = k->src;
	const uint8x8_t fy = vdup_n_u8(k->fill_yuv[0]);
	int i, j;

	for (i = 0; i + 8 <= n; i += 8) {
		uint64_t off[4], q0, q1, q2, q3, w, c8 = 0;
		uint32x4_t o[2], x[2];
		uint8x8_t o8;
		uint8x8x2_t z;

		neon_offsets8(k, e + i, 2, 0, off, o, x);
		q0 = off[0];
		q1 = off[1];
		q2 = off[2];
		q3 = off[3];
		w = (uint64_t)src[(uint32_t)q0] | (uint64_t)src[q0 >> 32] << 8 |
		    (uint64_t)src[(uint32_t)q1] << 16 | (uint64_t)src[q1 >> 32] << 24 |
		    (uint64_t)src[(uint32_t)q2] << 32 | (uint64_t)src[q2 >> 32] << 40 |
		    (uint64_t)src[(uint32_t)q3] << 48 | (uint64_t)src[q3 >> 32] << 56;
		for (j = 0; j < 4; j++) {
			uint32_t c = e[i + 2 * j] != OUTSIDE ? e[i + 2 * j] : e[i + 2 * j + 1], xx;
			uint64_t uv = (uint64_t)(k->fill_yuv[1] | k->fill_yuv[2] << 8);

			if (c != OUTSIDE) {
				const uint8_t *p;

				c += half;
				xx = (c & 0xFFFFu) >> f;
				p = src + (size_t)(c >> (16 + f)) * k->stride + 4 * (xx >> 1);
				uv = (uint64_t)(p[1] | p[3] << 8);
			}
			c8 |= uv << (16 * j);
		}
		o8 = vmovn_u16(vcombine_u16(vmovn_u32(o[0]), vmovn_u32(o[1])));
		z = vzip_u8(vbsl_u8(o8, fy, vcreate_u8(w)), vcreate_u8(c8));
		vst1_u8(out + 2 * i, z.val[0]);
		vst1_u8(out + 2 * i + 8, z.val[1]);
	}
	if (i < n)
		catacal__remap_c_kernel(CC_YUYV_YUYV_NEAREST)(k, e + i, n - i, out + 2 * i);
}

/*
 * YUYV -> YUYV bilinear: 8 pixels (4 output pairs) per step. Y as neon_bilinear8(); each
 * pair's U and V footprints (at its chroma entry, as yuyv_yuyv_bilinear()) read with
 * scalar loads into the lanes of one vector, U in lanes 0-3 and V in 4-7, both lerped by
 * the chroma entries' fractions in one neon_lerp(); then zipped into Y U Y V.
 */
static void neon_yuyv_yuyv_bilinear(const struct cc_rk *k, const uint32_t *e, int n,
                                    uint8_t *out)
{
	const uint8_t *src = k->src; /* locals: the stores to out may alias *k */
	const size_t st = k->stride;
	const int f = k->frac;
	const uint32_t s = 1u << f;
	const uint16x8_t fm = vdupq_n_u16((uint16_t)(s - 1)), s16 = vdupq_n_u16((uint16_t)s);
	const uint8x8_t s8 = vdup_n_u8((uint8_t)s);
	const uint32x4_t rnd = vdupq_n_u32(1u << (2 * f - 1)), ones = vdupq_n_u32(OUTSIDE);
	const int32x4_t shr = vdupq_n_s32(-2 * f);
	const uint8x8_t fuv = vcreate_u8(0x01010101ull * k->fill_yuv[1] | /* U x 4, V x 4 */
	                                 0x0101010100000000ull * k->fill_yuv[2]);
	const uint8_t fill_y = k->fill_yuv[0];
	int i, j;

	for (i = 0; i + 8 <= n; i += 8) {
		uint32_t c[4];
		uint16_t t[8], b[8];
		uint32x4_t cv, oc;
		uint16x8_t u, v, fx, fy, ch;
		uint8x8_t y, uv, fx8, o8;

		for (j = 0; j < 4; j++) {
			uint32_t cj = e[i + 2 * j] != OUTSIDE ? e[i + 2 * j] : e[i + 2 * j + 1];
			uint32_t w = cj == OUTSIDE ? 0 : cj, x0 = (w & 0xFFFFu) >> f;
			uint32_t a = 4 * (x0 >> 1) + 1, bb = 4 * ((x0 + 1) >> 1) + 1;
			const uint8_t *r0 = src + (size_t)(w >> (16 + f)) * st, *r1 = r0 + st;

			c[j] = cj;
			t[j] = (uint16_t)(r0[a] | r0[bb] << 8);
			b[j] = (uint16_t)(r1[a] | r1[bb] << 8);
			t[j + 4] = (uint16_t)(r0[a + 2] | r0[bb + 2] << 8);
			b[j + 4] = (uint16_t)(r1[a + 2] | r1[bb + 2] << 8);
		}
		y = neon_bilinear8(src, st, f, e + i, 1, fill_y);
		cv = vld1q_u32(c);
		oc = vceqq_u32(cv, ones);
		u = vcombine_u16(vmovn_u32(cv), vmovn_u32(cv));
		v = vcombine_u16(vshrn_n_u32(cv, 16), vshrn_n_u32(cv, 16));
		fx = vandq_u16(u, fm);
		fy = vandq_u16(v, fm);
		fx8 = vmovn_u16(fx);
		ch = neon_lerp(vld1q_u16(t), vld1q_u16(b), fx8, vsub_u8(s8, fx8), fy, vsubq_u16(s16, fy),
		               rnd, shr); /* U0 .. U3 V0 .. V3 */
		o8 = vmovn_u16(vcombine_u16(vmovn_u32(oc), vmovn_u32(oc)));
		uv = vbsl_u8(o8, fuv, vmovn_u16(ch));
		uv = vzip1_u8(uv, vext_u8(uv, uv, 4)); /* U0 V0 .. U3 V3 */
		{
			uint8x8x2_t z = vzip_u8(y, uv);

			vst1_u8(out + 2 * i, z.val[0]);
			vst1_u8(out + 2 * i + 8, z.val[1]);
		}
	}
	if (i < n)
		catacal__remap_c_kernel(CC_YUYV_YUYV_BILINEAR)(k, e + i, n - i, out + 2 * i);
}

int catacal__remap_neon_compiled(void)
{
	return 1;
}

cc_row_fn catacal__remap_neon_kernel(enum cc_kind kind, size_t stride)
{
	(void)stride;
	switch (kind) {
	case CC_G8_BILINEAR: return neon_g8_bilinear;
	case CC_YUYV_G8_BILINEAR: return neon_yuyv_g8_bilinear;
	case CC_RGB_BILINEAR: return neon_rgb_bilinear;
	case CC_YUYV_RGB_BILINEAR: return neon_yuyv_rgb_bilinear;
	case CC_RGBX_BILINEAR: return neon_rgbx_bilinear;
	case CC_G8_NEAREST: return neon_g8_nearest;
	case CC_YUYV_G8_NEAREST: return neon_yuyv_g8_nearest;
	case CC_RGB_NEAREST: return neon_rgb_nearest;
	case CC_RGBX_NEAREST: return neon_rgbx_nearest;
	case CC_YUYV_RGB_NEAREST: return neon_yuyv_rgb_nearest;
	case CC_YUYV_YUYV_NEAREST: return neon_yuyv_yuyv_nearest;
	case CC_YUYV_YUYV_BILINEAR: return neon_yuyv_yuyv_bilinear;
	default: return NULL;
	}
}

#else /* no NEON in this build */

int catacal__remap_neon_compiled(void)
{
	return 0;
}

cc_row_fn catacal__remap_neon_kernel(enum cc_kind kind, size_t stride)
{
	(void)kind;
	(void)stride;
	return NULL;
}

#endif
