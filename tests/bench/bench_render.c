/*
 * Renderer speed: one thread, median of 5 renders per scene.
 */
#include <math.h>
#include <stdio.h>

#include "bench.h"
#include "catacal/render.h"

#define RUNS 5

static double time_render(const struct catacal_model *m, const struct catacal_pattern *p,
                          const struct catacal_render_options *o)
{
	double t[RUNS];
	int i;

	for (i = 0; i < RUNS; i++) {
		struct catacal_image img;
		double t0 = bench_now();

		if (catacal_render(m, p, o, &img, NULL) != CATACAL_OK)
			return NAN;
		t[i] = bench_now() - t0;
		catacal_image_free(&img);
	}
	return bench_median(t, RUNS);
}

int main(void)
{
	struct catacal_model paper, modern;
	struct catacal_pattern p;
	struct catacal_render_options o;
	int s;

	catacal_pattern_default(&p);
	catacal_model_default(&paper);
	modern = paper;
	modern.u0 = 319.68;
	modern.v0 = 235.86;
	modern.alpha = 391.44;
	modern.dx = 0.6;
	modern.dy = -0.4;
	modern.dz = -3.7;
	modern.psi = 0.3;

	printf("catacal_render, one thread, median of %d (time includes noise and blur)\n", RUNS);
	printf("| scene | size | S | ms |\n| --- | --- | --- | --- |\n");
	catacal_render_options_default(&o);
	o.width = 320;
	o.height = 240;
	o.noise_sigma = 1;
	o.blur_sigma_px = 0.5;
	printf("| paper (data/paper-320x240) | 320x240 | 4 | %.0f |\n",
	       1e3 * time_render(&paper, &p, &o));
	catacal_render_options_default(&o);
	o.noise_sigma = 2;
	o.blur_sigma_px = 0.7;
	for (s = 1; s <= 8; s *= 2) {
		o.supersample = s;
		printf("| modern (data/modern-640x480) | 640x480 | %d | %.0f |\n", s,
		       1e3 * time_render(&modern, &p, &o));
	}
	o.supersample = 4;
	o.noise_sigma = 6;
	o.blur_sigma_px = 1.2;
	o.vignetting = 0.5;
	o.gradient[0] = 0.3;
	o.gradient[1] = -0.2;
	o.clutter = 1;
	o.occluders = 1;
	o.occluder_azimuth[0] = 1.27;
	o.occluder_width[0] = 0.17;
	modern.u0 = 368;
	modern.v0 = 276;
	printf("| hard (clutter, occluder, blur 1.2) | 640x480 | 4 | %.0f |\n",
	       1e3 * time_render(&modern, &p, &o));
	return 0;
}
