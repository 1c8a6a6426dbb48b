/*
 * ARM AdvSIMD (NEON, AArch64) remap kernels, giving the bytes of the C kernels in remap.c
 * exactly. NEON has no gather: the 2 x 2 footprints are loaded with scalar loads into
 * vector lanes, the fractions and the two interpolation passes run 8 pixels at a time in
 * widening multiplies (u8 x u8 -> u16 for the rows, u16 x u16 -> u32 for the column).
 * The nearest kernels are the C ones: a gather of bytes gains nothing from NEON.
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
