/*
 * The seeded sweep of scenes (tools/sweep.h).
 */
#include <math.h>
#include <string.h>

#include "sweep.h"

#ifndef M_PI
#define M_PI 3.14159265358979323846
#endif

void sweep_ranges_default(struct sweep_ranges *s)
{
	s->width = 640;
	s->height = 480;
	s->k_lo = 2.5;
	s->k_hi = 6.0;
	s->fill_lo = 0.40;
	s->fill_hi = 0.95;
	s->centre_max_px = 80.0;
	s->delta_xy_max_mm = 2.0;
	s->dz_lo = -6.0;
	s->dz_hi = -1.0;
	s->noise_lo = 0.0;
	s->noise_hi = 8.0;
	s->blur_lo = 0.0;
	s->blur_hi = 1.5;
	s->gradient_max = 0.3;
	s->vignetting_max = 0.4;
	s->occluders_max = 2;
	s->occluder_deg_lo = 3.0;
	s->occluder_deg_hi = 15.0;
	s->clutter_fraction = 0.3;
}

/* Mean image radius of the top circle for alpha = 1, centre at 0. */
static double top_radius_unit(const struct catacal_model *m, const struct catacal_pattern *pat)
{
	struct catacal_model u = *m;
	double sum = 0.0, pw[3], px[2];
	int k, n = 0, nv = 64;

	u.alpha = 1.0;
	u.u0 = u.v0 = 0.0;
	for (k = 0; k < nv; k++) {
		double a = 2.0 * M_PI * k / nv;

		pw[0] = 0.5 * pat->diameter_mm * cos(a);
		pw[1] = 0.5 * pat->diameter_mm * sin(a);
		pw[2] = pat->top_z_mm;
		if (catacal_model_project(&u, pw, px) == CATACAL_OK) {
			sum += sqrt(px[0] * px[0] + px[1] * px[1]);
			n++;
		}
	}
	return n ? sum / n : 1.0;
}

void sweep_scene(const struct sweep_ranges *s, const struct catacal_pattern *pat, uint64_t seed,
                 int index, struct catacal_model *m, struct catacal_render_options *o,
                 double *fill_out)
{
	struct catacal_rng rng;
	double a, rr, fill;
	int k;

	catacal_rng_seed(&rng, seed * 1000003u + (uint64_t)index);
	catacal_model_default(m);
	catacal_render_options_default(o);
	o->width = s->width;
	o->height = s->height;
	m->k = catacal_rng_range(&rng, s->k_lo, s->k_hi);
	a = catacal_rng_range(&rng, 0.0, 2.0 * M_PI);
	rr = s->centre_max_px * sqrt(catacal_rng_uniform(&rng));
	m->u0 = 0.5 * (s->width - 1) + rr * cos(a);
	m->v0 = 0.5 * (s->height - 1) + rr * sin(a);
	a = catacal_rng_range(&rng, 0.0, 2.0 * M_PI);
	rr = s->delta_xy_max_mm * sqrt(catacal_rng_uniform(&rng));
	m->dx = rr * cos(a);
	m->dy = rr * sin(a);
	m->dz = catacal_rng_range(&rng, s->dz_lo, s->dz_hi);
	m->psi = catacal_rng_range(&rng, 0.0, 2.0 * M_PI);
	fill = catacal_rng_range(&rng, s->fill_lo, s->fill_hi);
	m->alpha = fill * 0.5 * s->height / top_radius_unit(m, pat);
	o->noise_sigma = catacal_rng_range(&rng, s->noise_lo, s->noise_hi);
	o->blur_sigma_px = catacal_rng_range(&rng, s->blur_lo, s->blur_hi);
	o->gradient[0] = catacal_rng_range(&rng, -s->gradient_max, s->gradient_max);
	o->gradient[1] = catacal_rng_range(&rng, -s->gradient_max, s->gradient_max);
	o->vignetting = catacal_rng_range(&rng, 0.0, s->vignetting_max);
	o->occluders = (int)catacal_rng_below(&rng, (uint32_t)s->occluders_max + 1u);
	for (k = 0; k < o->occluders; k++) {
		o->occluder_azimuth[k] = catacal_rng_range(&rng, 0.0, 2.0 * M_PI);
		o->occluder_width[k] =
			catacal_rng_range(&rng, s->occluder_deg_lo, s->occluder_deg_hi) * M_PI / 180.0;
	}
	o->clutter = catacal_rng_uniform(&rng) < s->clutter_fraction;
	o->seed = seed * 7919u + (uint64_t)index + 1u;
	if (fill_out)
		*fill_out = fill;
}
