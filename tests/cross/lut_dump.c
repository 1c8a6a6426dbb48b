/*
 * The perspective and ground tables of 3 models x 40 views (sizes, angles, rim, disc,
 * F = 6 and 5) written to a file, for t_builds_same_bits (check_lut.c): built once with
 * the core's SIMD rows and once with -DCATACAL_NO_SIMD (the scalar loop), the two files
 * must be identical. Links the core sources directly.
 *
 *   lut_dump OUT     prints the entry count and the row kernel the CPU ran
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>

#include "catacal/lut.h"

/* internal to the core (remap_impl.h) */
int catacal__x86_avx512(void);
enum catacal_simd catacal__remap_x86_best(void);

int main(int argc, char **argv)
{
	FILE *f;
	long n = 0;
	int mi, vi;

	if (argc != 2 || !(f = fopen(argv[1], "wb")))
		return 2;
	for (mi = 0; mi < 3; mi++) {
		const double s = mi == 0 ? 1 : mi == 1 ? 2 : 4, deg = 3.14159265358979 / 180;
		struct catacal_model m;
		struct catacal_lut_source src;

		catacal_model_default(&m);
		m.u0 = 159.84 * s;
		m.v0 = 117.93 * s;
		m.alpha = 195.72 * s;
		m.aspect = mi == 2 ? 1.07 : 1.0;
		m.k = mi == 1 ? 5.1 : 3.92;
		catacal_lut_source_default(&src, (int)(320 * s), (int)(240 * s));
		if (mi == 1) {
			src.rim_radius_px = 230;
			src.disc_radius_px = 40;
		}
		for (vi = 0; vi < 40; vi++) {
			struct catacal_view v;
			struct catacal_lut lut;
			uint32_t *e;
			int w, h;

			if (vi % 4 == 3) {
				v.kind = CATACAL_VIEW_GROUND;
				catacal_view_ground_default(&v.u.ground);
				v.u.ground.camera_height_mm = 100 + vi * 17;
				v.u.ground.heading = vi * 0.3;
				v.u.ground.mm_per_px = 3 + vi % 5;
			} else {
				v.kind = CATACAL_VIEW_PERSPECTIVE;
				catacal_view_perspective_default(&v.u.perspective);
				v.u.perspective.width = 97 + vi * 13;
				v.u.perspective.height = 61 + vi * 7;
				v.u.perspective.yaw = vi * 0.7;
				v.u.perspective.pitch = -1.5 + vi * 0.075;
				v.u.perspective.roll = vi * 0.2 - 1;
				v.u.perspective.hfov = (20 + vi * 3.5) * deg;
			}
			if (catacal_view_size(&v, &w, &h) != CATACAL_OK)
				return 1;
			e = malloc((size_t)w * (size_t)h * sizeof *e);
			if (!e || catacal_lut_build(&m, &src, &v, e, (size_t)w * h * sizeof *e, &lut))
				return 1;
			fwrite(e, sizeof *e, (size_t)w * (size_t)h, f);
			n += (long)w * h;
			free(e);
		}
	}
	if (fclose(f) != 0)
		return 2;
	printf("%ld entries, rows: %s\n", n,
	       catacal__x86_avx512() ? "avx512" : catacal__remap_x86_best() == CATACAL_SIMD_AVX2 ? "avx2" : "scalar");
	return 0;
}
