/*
 * Synthetic correspondences (see synth.h).
 */
#include <math.h>
#include <string.h>

#include "synth.h"

int synth_points(const struct catacal_model *m, int lines, int circles, double sigma,
                 struct catacal_rng *r, struct catacal_point *out)
{
	struct catacal_pattern pat;
	int i, j, n = 0;

	catacal_pattern_default(&pat);
	pat.vertical_lines = lines;
	pat.horizontal_lines = circles;
	for (j = 0; j < lines; j++)
		for (i = 0; i < circles; i++) {
			struct catacal_point *p = &out[n];

			p->line = j;
			p->circle = i;
			catacal_pattern_point(&pat, j, i, p->pw);
			if (catacal_model_project(m, p->pw, p->px) != CATACAL_OK)
				continue;
			if (sigma > 0.0) {
				p->px[0] += sigma * catacal_rng_normal(r);
				p->px[1] += sigma * catacal_rng_normal(r);
			}
			n++;
		}
	return n;
}

static double away(struct catacal_rng *r, double lo, double hi)
{
	double v = catacal_rng_range(r, lo, hi);

	return catacal_rng_below(r, 2) ? v : -v;
}

void synth_random_model(struct catacal_rng *r, struct catacal_model *m)
{
	catacal_model_default(m);
	m->k = catacal_rng_range(r, 2.3, 12.0);
	m->alpha = catacal_rng_range(r, 150.0, 900.0);
	m->u0 = catacal_rng_range(r, 150.0, 600.0);
	m->v0 = catacal_rng_range(r, 150.0, 600.0);
	m->dx = away(r, 0.2, 2.0);
	m->dy = away(r, 0.2, 2.0);
	m->dz = away(r, 1.0, 8.0);
	m->psi = away(r, 0.2, 3.0);
	m->aspect = 1.0;
}

int synth_paper(double sigma, struct catacal_rng *r, struct catacal_model *m,
                struct catacal_point out[85])
{
	catacal_model_default(m);
	return synth_points(m, 17, 5, sigma, r, out);
}
