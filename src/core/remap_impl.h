/*
 * Internal to the core: what a row kernel of the remap needs, and the SIMD variants'
 * entry points. Nothing here is exported.
 *
 * A row kernel maps n consecutive entries to n output pixels. Every variant computes
 * exactly the integer formulas written in the C kernels (remap.c) and reads only the
 * footprints the entries name; a SIMD variant hands the tail of a row (fewer than its
 * block of pixels) to the C kernel.
 */
#ifndef CATACAL_CORE_REMAP_IMPL_H
#define CATACAL_CORE_REMAP_IMPL_H

#include <stddef.h>
#include <stdint.h>

#include "catacal/lut.h"

/* kernels specialised by a constant flag must really be inlined into each caller */
#if defined(__GNUC__)
#define CC_ALWAYS_INLINE inline __attribute__((always_inline))
#else
#define CC_ALWAYS_INLINE inline
#endif

/* -ffreestanding turns memcpy into a call; the builtin keeps a 2-byte copy one load */
#if defined(__GNUC__)
#define cc_memcpy(d, s, n) __builtin_memcpy(d, s, n)
#else
#include <string.h>
#define cc_memcpy(d, s, n) memcpy(d, s, n)
#endif

struct cc_rk {
	const uint8_t *src; /* first byte of the source frame */
	size_t stride;      /* bytes between source rows */
	size_t bytes;       /* readable bytes from src: (height - 1) stride + width bpp */
	int frac;           /* F */
	uint8_t fill[3];    /* outside colour */
	uint8_t fill_yuv[3]; /* the same colour in BT.601 Y, U, V (YUYV output) */
};

typedef void (*cc_row_fn)(const struct cc_rk *k, const uint32_t *e, int n, uint8_t *out);

/* kernel kinds: (source format, output format, interpolation) */
enum cc_kind {
	CC_G8_NEAREST,
	CC_G8_BILINEAR,
	CC_RGB_NEAREST,
	CC_RGB_BILINEAR,
	CC_YUYV_G8_NEAREST,
	CC_YUYV_G8_BILINEAR,
	CC_YUYV_RGB_NEAREST,
	CC_YUYV_RGB_BILINEAR,
	CC_RGBX_NEAREST,
	CC_RGBX_BILINEAR,
	CC_YUYV_YUYV_NEAREST,
	CC_YUYV_YUYV_BILINEAR
};

/* the portable kernels (remap.c) */
cc_row_fn catacal__remap_c_kernel(enum cc_kind kind);

/*
 * The SIMD kernel of a kind for a source stride, or NULL when the variant has none (the
 * C kernel is then used). Defined in remap_x86.c and remap_neon.c; they return NULL for
 * variants not compiled into this build.
 */
cc_row_fn catacal__remap_x86_kernel(enum catacal_simd simd, enum cc_kind kind, size_t stride);
cc_row_fn catacal__remap_neon_kernel(enum cc_kind kind, size_t stride);

/* the best x86 variant this CPU and OS run (CPUID, XGETBV), or CATACAL_SIMD_NONE */
enum catacal_simd catacal__remap_x86_best(void);

/* 1 if this CPU and OS run AVX-512 F, DQ and VL (the table builders' rows) */
int catacal__x86_avx512(void);

/* 1 if this build has the variant */
int catacal__remap_x86_compiled(enum catacal_simd simd);
int catacal__remap_neon_compiled(void);

#endif /* CATACAL_CORE_REMAP_IMPL_H */
