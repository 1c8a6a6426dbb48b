/*
 * ARM AdvSIMD (NEON, AArch64) remap kernels, giving the bytes of the C kernels in remap.c
 * exactly. NEON has no gather: the 2 x 2 footprints are loaded with scalar loads into
 * vector lanes, the fractions and the two interpolation passes run 8 pixels at a time in
 * widening multiplies (u8 x u8 -> u16 for the rows, u16 x u16 -> u32 for the column).
 * The nearest kernels are the C ones: a gather of bytes gains nothing from NEON. RGB24
 * and YUYV -> RGB24 bilinear gather with table lookups, run the same passes on three
 * planes and store with vst3.
 */
#include "remap_impl.h"

#if defined(__aarch64__) && defined(__ARM_NEON) && !defined(CATACAL_NO_SIMD)

#include <arm_neon.h>

#define OUTSIDE CATACAL_LUT_OUTSIDE

/* p00 | p01 << 8 of one row of a footprint (GREY8, or the Y samples of YUYV) */
static inline uint16_t pair(const uint8_t *p, int yuyv)
{
	uint16_t a;

	if (yuyv)
		return (uint16_t)(p[0] | p[2] << 8);
	cc_memcpy(&a, p, 2); /* little-endian: p[0] is the low byte */
	return a;
}

static CC_ALWAYS_INLINE void neon_bilinear(const struct cc_rk *k, const uint32_t *e, int n, uint8_t *out,
                                 int yuyv)
{
	const int f = k->frac, bpp = yuyv ? 2 : 1;
	const uint32_t s = 1u << f;
	const size_t st = k->stride;
	const uint16x8_t fm = vdupq_n_u16((uint16_t)(s - 1)), s16 = vdupq_n_u16((uint16_t)s);
	const uint8x8_t s8 = vdup_n_u8((uint8_t)s);
	const uint32x4_t rnd = vdupq_n_u32(1u << (2 * f - 1)), ones = vdupq_n_u32(OUTSIDE);
	const uint32x4_t fillv = vdupq_n_u32(k->fill[0]);
	const int32x4_t shr = vdupq_n_s32(-2 * f);
	int i, j;

	for (i = 0; i + 8 <= n; i += 8) {
		uint32x4_t e0 = vld1q_u32(e + i), e1 = vld1q_u32(e + i + 4);
		uint16_t t[8], b[8];
		uint16x8_t tv, bv, u, v, fx, fy, h0, h1, ify;
		uint8x8_t fx8, ifx8;
		uint32x4_t rlo, rhi;

		for (j = 0; j < 8; j++) {
			uint32_t ej = e[i + j] == OUTSIDE ? 0 : e[i + j];
			const uint8_t *p = k->src + (size_t)(ej >> (16 + f)) * st +
			                   (size_t)bpp * ((ej & 0xFFFFu) >> f);

			t[j] = pair(p, yuyv);
			b[j] = pair(p + st, yuyv);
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
		vst1_u8(out + i, vmovn_u16(vcombine_u16(vmovn_u32(rlo), vmovn_u32(rhi))));
	}
	if (i < n)
		cc_remap_c_kernel(yuyv ? CC_YUYV_G8_BILINEAR : CC_G8_BILINEAR)(k, e + i, n - i,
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
static CC_ALWAYS_INLINE void neon_tbl_bilinear(const struct cc_rk *k, const uint32_t *e, int n,
                                               uint8_t *out, int yuyv)
{
	/* RGB24: bytes (c, c + 3) of each pixel's 8; YUYV (from the pair's first byte): Y
	 * (0, 2), U (1, 1), V (3, 3) for an even x0, + (2, 2), (0, 4), (0, 4) for an odd one */
	static const uint8_t pick[2][3][16] = {
		{{0, 3, 8, 11, 16, 19, 24, 27, 32, 35, 40, 43, 48, 51, 56, 59},
		 {1, 4, 9, 12, 17, 20, 25, 28, 33, 36, 41, 44, 49, 52, 57, 60},
		 {2, 5, 10, 13, 18, 21, 26, 29, 34, 37, 42, 45, 50, 53, 58, 61}},
		{{0, 2, 8, 10, 16, 18, 24, 26, 32, 34, 40, 42, 48, 50, 56, 58},
		 {1, 1, 9, 9, 17, 17, 25, 25, 33, 33, 41, 41, 49, 49, 57, 57},
		 {3, 3, 11, 11, 19, 19, 27, 27, 35, 35, 43, 43, 51, 51, 59, 59}},
	};
	const int f = k->frac;
	const uint32_t s = 1u << f;
	const size_t st = k->stride;
	const long lim = (long)k->bytes - (long)st - 8;
	const enum cc_kind ck = yuyv ? CC_YUYV_RGB_BILINEAR : CC_RGB_BILINEAR;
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
	const uint8x8_t f2 = vdup_n_u8(k->fill[2]);
	const uint8x16_t p0 = vld1q_u8(pick[yuyv][0]), p1 = vld1q_u8(pick[yuyv][1]);
	const uint8x16_t p2 = vld1q_u8(pick[yuyv][2]);
	int i, m;

	if (lim < 0) {
		cc_remap_c_kernel(ck)(k, e, n, out);
		return;
	}
	for (i = 0; i + 8 <= n; i += 8) {
		uint32x4_t e0 = vld1q_u32(e + i), e1 = vld1q_u32(e + i + 4);
		uint32x4_t o0 = vceqq_u32(e0, ones), o1 = vceqq_u32(e1, ones), a0, a1;
		uint32_t off[8];
		uint8x16x4_t top, bot;
		uint16x8_t u, v, fx, fy, ify, ch[3];
		uint8x16_t q0 = p0, q1 = p1, q2 = p2;
		uint8x8_t fx8, ifx8, o8;
		uint8x8x3_t px;

		/* offsets: (V >> F) stride + 3 (U >> F), or + 2 ((U >> F) & ~1) for YUYV; 0 outside */
		a0 = vandq_u32(vshlq_u32(vandq_u32(e0, vdupq_n_u32(0xFFFFu)), shf), umask);
		a1 = vandq_u32(vshlq_u32(vandq_u32(e1, vdupq_n_u32(0xFFFFu)), shf), umask);
		a0 = vmlaq_n_u32(vmulq_n_u32(a0, yuyv ? 2 : 3), vshlq_u32(e0, shv), (uint32_t)st);
		a1 = vmlaq_n_u32(vmulq_n_u32(a1, yuyv ? 2 : 3), vshlq_u32(e1, shv), (uint32_t)st);
		a0 = vbicq_u32(a0, o0);
		a1 = vbicq_u32(a1, o1);
		if (vmaxvq_u32(vorrq_u32(vcgtq_u32(a0, limv), vcgtq_u32(a1, limv)))) {
			cc_remap_c_kernel(ck)(k, e + i, 8, out + 3 * i);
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
		if (yuyv)
			neon_yuv_rgb8(ch, &px);
		else {
			px.val[0] = vmovn_u16(ch[0]);
			px.val[1] = vmovn_u16(ch[1]);
			px.val[2] = vmovn_u16(ch[2]);
		}
		o8 = vmovn_u16(vcombine_u16(vmovn_u32(o0), vmovn_u32(o1)));
		px.val[0] = vbsl_u8(o8, f0, px.val[0]);
		px.val[1] = vbsl_u8(o8, f1, px.val[1]);
		px.val[2] = vbsl_u8(o8, f2, px.val[2]);
		vst3_u8(out + 3 * i, px);
	}
	if (i < n)
		cc_remap_c_kernel(ck)(k, e + i, n - i, out + 3 * i);
}

static void neon_rgb_bilinear(const struct cc_rk *k, const uint32_t *e, int n, uint8_t *out)
{
	neon_tbl_bilinear(k, e, n, out, 0);
}

static void neon_yuyv_rgb_bilinear(const struct cc_rk *k, const uint32_t *e, int n,
                                       uint8_t *out)
{
	neon_tbl_bilinear(k, e, n, out, 1);
}

int cc_remap_neon_compiled(void)
{
	return 1;
}

cc_row_fn cc_remap_neon_kernel(enum cc_kind kind, size_t stride)
{
	(void)stride;
	switch (kind) {
	case CC_G8_BILINEAR: return neon_g8_bilinear;
	case CC_YUYV_G8_BILINEAR: return neon_yuyv_g8_bilinear;
	case CC_RGB_BILINEAR: return neon_rgb_bilinear;
	case CC_YUYV_RGB_BILINEAR: return neon_yuyv_rgb_bilinear;
	default: return NULL;
	}
}

#else /* no NEON in this build */

int cc_remap_neon_compiled(void)
{
	return 0;
}

cc_row_fn cc_remap_neon_kernel(enum cc_kind kind, size_t stride)
{
	(void)kind;
	(void)stride;
	return NULL;
}

#endif
