/*
 * Standalone check of the remap variants against the C kernels, for targets the Check
 * suite cannot run natively: the remap suite cross-compiles it with the core for AArch64
 * and runs it under qemu-aarch64 (t_neon_under_qemu). Links the core only.
 *
 *   remap_variants [CASES]     exit 0 and "<variant>: identical ..." lines, or exit 1
 *
 * Then reads at the very end of the frame: each source ends at a PROT_NONE page and the
 * table points at its last rows and columns; a kernel reading one byte too far dies of
 * SIGSEGV (qemu-user maps the guard page like the kernel does).
 */
#ifndef _DEFAULT_SOURCE
#define _DEFAULT_SOURCE
#endif
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/mman.h>
#include <unistd.h>

#include "catacal/lut.h"
#include "catacal/rng.h"

static const struct {
	enum catacal_pixfmt in, out;
} pairs[] = {
	{CATACAL_PIXFMT_GREY8, CATACAL_PIXFMT_GREY8},
	{CATACAL_PIXFMT_RGB24, CATACAL_PIXFMT_RGB24},
	{CATACAL_PIXFMT_YUYV, CATACAL_PIXFMT_GREY8},
	{CATACAL_PIXFMT_YUYV, CATACAL_PIXFMT_RGB24},
	{CATACAL_PIXFMT_RGBX32, CATACAL_PIXFMT_RGBX32},
	{CATACAL_PIXFMT_YUYV, CATACAL_PIXFMT_YUYV},
};
#define NPAIRS ((int)(sizeof pairs / sizeof pairs[0]))

static uint8_t *random_frame(struct catacal_rng *r, struct catacal_image *img,
                             enum catacal_pixfmt fmt, int w, int h, int pad)
{
	int bpp = catacal_pixfmt_bytes(fmt), stride = w * bpp + pad;
	size_t n = (size_t)stride * (size_t)(h - 1) + (size_t)(w * bpp), i;
	uint8_t *mem = malloc(n);

	if (!mem)
		exit(2);
	for (i = 0; i < n; i++)
		mem[i] = (uint8_t)catacal_rng_below(r, 256);
	if (catacal_image_view(img, fmt, w, h, stride, mem) != CATACAL_OK)
		exit(2);
	return mem;
}

/* every variant on a frame that ends where a PROT_NONE page begins; 0 or exits */
static int guard_page(struct catacal_rng *r)
{
	static const enum catacal_simd all[] = {CATACAL_SIMD_NONE, CATACAL_SIMD_SSE2,
	                                        CATACAL_SIMD_AVX2, CATACAL_SIMD_NEON};
	const size_t page = (size_t)sysconf(_SC_PAGESIZE);
	int p, v, interp, runs = 0;

	for (p = 0; p < NPAIRS; p++) {
		int w = 64, h = 48, bpp = catacal_pixfmt_bytes(pairs[p].in);
		size_t bytes = (size_t)w * (size_t)h * (size_t)bpp, span, i;
		uint8_t *map, *data, out[40 * 8 * 4];
		struct catacal_image src, dst;
		struct catacal_lut lut;
		uint32_t entries[40 * 8];

		span = (bytes + page - 1) / page * page;
		map = mmap(NULL, span + page, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS,
		           -1, 0);
		if (map == MAP_FAILED || mprotect(map + span, page, PROT_NONE) != 0)
			return 2;
		data = map + span - bytes;
		for (i = 0; i < bytes; i++)
			data[i] = (uint8_t)catacal_rng_below(r, 256);
		memset(&lut, 0, sizeof lut);
		catacal_lut_source_default(&lut.source, w, h);
		lut.frac_bits = catacal_lut_frac_bits(w, h);
		lut.width = 40;
		lut.height = 8;
		lut.view.kind = CATACAL_VIEW_PERSPECTIVE;
		catacal_view_perspective_default(&lut.view.u.perspective);
		lut.view.u.perspective.width = 40;
		lut.view.u.perspective.height = 8;
		lut.entries = entries;
		for (i = 0; i < 320; i++) /* the last two rows' last columns, largest fractions */
			entries[i] = (((uint32_t)(w - 1) << lut.frac_bits) - 1 -
			              catacal_rng_below(r, 3u << lut.frac_bits)) |
			             (((uint32_t)(h - 1) << lut.frac_bits) - 1 -
			              catacal_rng_below(r, 2u << lut.frac_bits)) << 16;
		if (catacal_lut_check(&lut, NULL) != CATACAL_OK ||
		    catacal_image_view(&src, pairs[p].in, w, h, 0, data) != CATACAL_OK ||
		    catacal_image_view(&dst, pairs[p].out, 40, 8, 0, out) != CATACAL_OK)
			return 2;
		for (interp = 0; interp < 2; interp++)
			for (v = 0; v < 4; v++) {
				struct catacal_remap_options o;

				if (!catacal_simd_compiled(all[v]))
					continue;
				catacal_remap_options_default(&o);
				o.interp = (enum catacal_interp)interp;
				o.simd = all[v];
				if (catacal_remap(&lut, &src, &dst, &o) != CATACAL_OK)
					return 2;
				runs++;
			}
		munmap(map, span + page);
	}
	printf("guard page: %d remaps of the frame's last bytes, no read past its end\n", runs);
	return 0;
}

int main(int argc, char **argv)
{
	static const enum catacal_simd all[] = {CATACAL_SIMD_AUTO, CATACAL_SIMD_SSE2,
	                                        CATACAL_SIMD_NEON};
	int cases = argc > 1 ? atoi(argv[1]) : 200, it, v, ran[3] = {0, 0, 0};
	long pixels = 0;
	struct catacal_rng r;

	catacal_rng_seed(&r, 99);
	for (it = 0; it < cases; it++) {
		int pair = it % NPAIRS, big = it % 5 == 4;
		int sw = 2 + (int)catacal_rng_below(&r, big ? 3000 : 300);
		int sh = 2 + (int)catacal_rng_below(&r, big ? 100 : 300);
		int w = 1 + (int)catacal_rng_below(&r, 90), h = 1 + (int)catacal_rng_below(&r, 6);
		struct catacal_image src, dst, ref;
		struct catacal_remap_options o;
		struct catacal_lut lut;
		uint8_t *ms, *md, *mr;
		uint32_t umax, vmax;
		size_t i, n = (size_t)w * (size_t)h, row;
		int y;

		if (pairs[pair].in == CATACAL_PIXFMT_YUYV)
			sw += sw & 1;
		if (pairs[pair].out == CATACAL_PIXFMT_YUYV)
			w += w & 1;
		n = (size_t)w * (size_t)h;
		ms = random_frame(&r, &src, pairs[pair].in, sw, sh, (int)catacal_rng_below(&r, 9));
		md = random_frame(&r, &dst, pairs[pair].out, w, h, 0);
		mr = random_frame(&r, &ref, pairs[pair].out, w, h, 0);
		memset(&lut, 0, sizeof lut);
		catacal_lut_source_default(&lut.source, sw, sh);
		lut.frac_bits = catacal_lut_frac_bits(sw, sh);
		lut.width = w;
		lut.height = h;
		lut.view.kind = CATACAL_VIEW_PERSPECTIVE;
		catacal_view_perspective_default(&lut.view.u.perspective);
		lut.view.u.perspective.width = w;
		lut.view.u.perspective.height = h;
		lut.entries = malloc(n * sizeof *lut.entries);
		if (!lut.entries)
			return 2;
		umax = (uint32_t)(sw - 1) << lut.frac_bits;
		vmax = (uint32_t)(sh - 1) << lut.frac_bits;
		for (i = 0; i < n; i++) {
			uint32_t c = catacal_rng_below(&r, 16);
			uint32_t U = c == 1 ? umax - 1 : catacal_rng_below(&r, umax);
			uint32_t V = c == 2 ? vmax - 1 : catacal_rng_below(&r, vmax);

			lut.entries[i] = c == 0 ? CATACAL_LUT_OUTSIDE : U | V << 16;
		}
		if (catacal_lut_check(&lut, NULL) != CATACAL_OK)
			return 2;
		catacal_remap_options_default(&o);
		o.interp = (it / NPAIRS) & 1 ? CATACAL_INTERP_BILINEAR : CATACAL_INTERP_NEAREST;
		o.fill[0] = 7;
		o.fill[1] = 200;
		o.fill[2] = 91;
		o.simd = CATACAL_SIMD_NONE;
		if (catacal_remap(&lut, &src, &ref, &o) != CATACAL_OK)
			return 2;
		row = (size_t)w * (size_t)catacal_pixfmt_bytes(pairs[pair].out);
		for (v = 0; v < 3; v++) {
			if (!catacal_simd_compiled(all[v]))
				continue;
			o.simd = all[v];
			if (catacal_remap(&lut, &src, &dst, &o) != CATACAL_OK)
				return 2;
			for (y = 0; y < h; y++)
				if (memcmp(dst.data + (size_t)y * dst.stride,
				           ref.data + (size_t)y * ref.stride, row) != 0) {
					printf("%s differs from C: %s -> %s %s, %dx%d source, F %d\n",
					       catacal_simd_name(all[v]), catacal_pixfmt_name(pairs[pair].in),
					       catacal_pixfmt_name(pairs[pair].out),
					       o.interp ? "bilinear" : "nearest", sw, sh, lut.frac_bits);
					return 1;
				}
			ran[v]++;
			pixels += (long)n;
		}
		free(lut.entries);
		free(ms);
		free(md);
		free(mr);
	}
	for (v = 0; v < 3; v++)
		if (ran[v])
			printf("%s: identical to C over %d random tables\n", catacal_simd_name(all[v]),
			       ran[v]);
	printf("%ld output pixels compared\n", pixels);
	return guard_page(&r);
}
