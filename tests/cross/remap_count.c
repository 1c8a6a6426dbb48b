/*
 * The work whose instructions tests/cross/count.sh counts under qemu-aarch64: RUNS remaps
 * of a 360x90 cylindrical panorama of a 640x480 frame of the paper's mirror, with one
 * kernel variant and one format pair. Links the core only.
 *
 *   remap_count VARIANT PAIR INTERP RUNS
 *     VARIANT c | neon | sse2 | avx2    PAIR grey8 | rgb24 | rgbx32 | yuyv-grey8 |
 *                                            yuyv-rgb24 | yuyv-yuyv
 *     INTERP  nearest | bilinear        prints the output pixels of one remap
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "catacal/lut.h"
#include "catacal/rng.h"

int main(int argc, char **argv)
{
	static const struct {
		const char *name;
		enum catacal_pixfmt in, out;
	} pairs[] = {
		{"grey8", CATACAL_PIXFMT_GREY8, CATACAL_PIXFMT_GREY8},
		{"rgb24", CATACAL_PIXFMT_RGB24, CATACAL_PIXFMT_RGB24},
		{"yuyv-grey8", CATACAL_PIXFMT_YUYV, CATACAL_PIXFMT_GREY8},
		{"yuyv-rgb24", CATACAL_PIXFMT_YUYV, CATACAL_PIXFMT_RGB24},
		{"rgbx32", CATACAL_PIXFMT_RGBX32, CATACAL_PIXFMT_RGBX32},
		{"yuyv-yuyv", CATACAL_PIXFMT_YUYV, CATACAL_PIXFMT_YUYV},
	};
	const int np = (int)(sizeof pairs / sizeof pairs[0]);
	static const enum catacal_simd simds[] = {CATACAL_SIMD_NONE, CATACAL_SIMD_SSE2,
	                                          CATACAL_SIMD_AVX2, CATACAL_SIMD_NEON};
	struct catacal_model m;
	struct catacal_lut_source ls;
	struct catacal_view v;
	struct catacal_lut lut;
	struct catacal_remap_options o;
	struct catacal_image src, dst;
	struct catacal_rng r;
	uint8_t *sm, *dm;
	uint32_t *entries;
	size_t i, sn;
	int p, s, runs;

	if (argc != 5)
		return 2;
	for (p = 0; p < np && strcmp(argv[2], pairs[p].name) != 0; p++)
		;
	for (s = 0; s < 4 && strcmp(argv[1], catacal_simd_name(simds[s])) != 0; s++)
		;
	runs = atoi(argv[4]);
	if (p == np || s == 4 || runs < 0 || !catacal_simd_compiled(simds[s]))
		return 2;
	catacal_model_default(&m);
	m.u0 = 319.68;
	m.v0 = 235.86;
	m.alpha = 391.44;
	catacal_lut_source_default(&ls, 640, 480);
	v.kind = CATACAL_VIEW_PANO;
	catacal_view_pano_default(&v.u.pano);
	v.u.pano.width = 360;
	v.u.pano.height = 90;
	entries = malloc(360 * 90 * sizeof *entries);
	sn = (size_t)640 * 480 * (size_t)catacal_pixfmt_bytes(pairs[p].in);
	sm = malloc(sn);
	dm = malloc((size_t)360 * 90 * 4);
	if (!entries || !sm || !dm)
		return 2;
	if (catacal_lut_build(&m, &ls, &v, entries, 360 * 90 * sizeof *entries, &lut) != CATACAL_OK)
		return 2;
	catacal_rng_seed(&r, 5);
	for (i = 0; i < sn; i++)
		sm[i] = (uint8_t)catacal_rng_below(&r, 256);
	if (catacal_image_view(&src, pairs[p].in, 640, 480, 0, sm) != CATACAL_OK ||
	    catacal_image_view(&dst, pairs[p].out, 360, 90, 0, dm) != CATACAL_OK)
		return 2;
	catacal_remap_options_default(&o);
	o.simd = simds[s];
	o.interp = strcmp(argv[3], "nearest") == 0 ? CATACAL_INTERP_NEAREST : CATACAL_INTERP_BILINEAR;
	for (; runs > 0; runs--)
		if (catacal_remap(&lut, &src, &dst, &o) != CATACAL_OK)
			return 1;
	printf("%d\n", lut.width * lut.height);
	free(entries);
	free(sm);
	free(dm);
	return 0;
}
