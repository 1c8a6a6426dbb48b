/*
 * Synthetic planar-board views (planar_synth.h).
 */
#include <math.h>
#include <string.h>

#include "planar_synth.h"

void ps_model(struct catacal_model *m, int with_lens)
{
	double xi = 0.85, gamma = 250.0;

	memset(m, 0, sizeof *m);
	m->u0 = 515.3;
	m->v0 = 384.6;
	m->k = 1.0 + 1.0 / sqrt(1.0 - xi * xi);
	m->alpha = gamma * (m->k - 1.0);
	m->aspect = 1.01;
	if (with_lens) {
		m->lens[CATACAL_LENS_K1] = -0.03;
		m->lens[CATACAL_LENS_K2] = 0.004;
		m->lens[CATACAL_LENS_P1] = 0.0006;
		m->lens[CATACAL_LENS_P2] = -0.0004;
	}
}

static void cross(const double a[3], const double b[3], double c[3])
{
	c[0] = a[1] * b[2] - a[2] * b[1];
	c[1] = a[2] * b[0] - a[0] * b[2];
	c[2] = a[0] * b[1] - a[1] * b[0];
}

static void unit(double a[3])
{
	double n = sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2]);

	a[0] /= n;
	a[1] /= n;
	a[2] /= n;
}

/* rotation vector of R (columns ex, ey, ez) */
static void rot_vector(const double ex[3], const double ey[3], const double ez[3],
                       double w[3])
{
	double r[9] = {ex[0], ey[0], ez[0], ex[1], ey[1], ez[1], ex[2], ey[2], ez[2]};
	double c = 0.5 * (r[0] + r[4] + r[8] - 1.0), th, s;
	double v[3] = {r[7] - r[5], r[2] - r[6], r[3] - r[1]};

	c = c > 1.0 ? 1.0 : (c < -1.0 ? -1.0 : c);
	th = acos(c);
	s = sin(th);
	/* placements never rotate by pi exactly: the board faces the camera */
	w[0] = v[0] * th / (2.0 * s);
	w[1] = v[1] * th / (2.0 * s);
	w[2] = v[2] * th / (2.0 * s);
}

int ps_views(const struct catacal_model *m, int width, int height, int cols, int rows,
             double square, int nviews, double sigma, struct catacal_rng *rng,
             struct catacal_planar_obs *obs, struct catacal_planar_view *views)
{
	int v, n = 0;

	for (v = 0; v < nviews; v++) {
		int tries, ok = 0;

		for (tries = 0; tries < 2000 && !ok; tries++) {
			double phi = 2.0 * M_PI * (v + catacal_rng_range(rng, -0.3, 0.3)) / nviews;
			double el = catacal_rng_range(rng, -45.0, 5.0) * M_PI / 180.0;
			double dist = catacal_rng_range(rng, 250.0, 500.0);
			double d[3] = {cos(el) * cos(phi), cos(el) * sin(phi), sin(el)};
			double ez[3], ex[3], ey[3], up[3] = {0, 0, 1}, c[3], tilt[3];
			struct catacal_planar_pose p;
			int i, j, k = n;

			/* the board's normal points away from the camera, tilted at random */
			for (i = 0; i < 3; i++)
				tilt[i] = catacal_rng_range(rng, -0.6, 0.6);
			for (i = 0; i < 3; i++)
				ez[i] = d[i] + tilt[i] * 0.6;
			unit(ez);
			cross(up, ez, ex);
			unit(ex);
			{ /* a random roll about the normal */
				double a = catacal_rng_range(rng, -M_PI, M_PI), t2[3];

				cross(ez, ex, t2);
				for (i = 0; i < 3; i++)
					ex[i] = cos(a) * ex[i] + sin(a) * t2[i];
			}
			cross(ez, ex, ey);
			for (i = 0; i < 3; i++)
				c[i] = dist * d[i] - (ex[i] * (cols - 1) + ey[i] * (rows - 1)) * square / 2;
			rot_vector(ex, ey, ez, p.rot);
			memcpy(p.t, c, sizeof c);
			ok = 1;
			for (j = 0; j < rows && ok; j++)
				for (i = 0; i < cols && ok; i++) {
					double px[2];

					if (catacal_planar_project(m, &p, i * square, j * square, px) !=
					        CATACAL_OK ||
					    px[0] < 2.0 || px[0] > width - 3.0 || px[1] < 2.0 ||
					    px[1] > height - 3.0 ||
					    hypot(px[0] - m->u0, px[1] - m->v0) < 60.0) {
						ok = 0;
						break;
					}
					obs[k].view = v;
					obs[k].x = i * square;
					obs[k].y = j * square;
					obs[k].u = px[0] + sigma * catacal_rng_normal(rng);
					obs[k].v = px[1] + sigma * catacal_rng_normal(rng);
					k++;
				}
			if (ok) {
				memset(&views[v], 0, sizeof views[v]);
				views[v].enabled = 1;
				views[v].pose = p;
				n = k;
			}
		}
		if (!ok)
			return -1;
	}
	return n;
}

int ps_cylinder(const struct catacal_model *m, const struct catacal_pattern *pat, int width,
                int height, double sigma, struct catacal_rng *rng, struct catacal_point *pts,
                int max)
{
	int i, j, n = 0;

	for (i = 0; i < pat->horizontal_lines; i++)
		for (j = 0; j < pat->vertical_lines && n < max; j++) {
			double pw[3], px[2];

			if (catacal_pattern_point(pat, j, i, pw) != CATACAL_OK ||
			    catacal_model_project(m, pw, px) != CATACAL_OK || px[0] < 2.0 ||
			    px[0] > width - 3.0 || px[1] < 2.0 || px[1] > height - 3.0 ||
			    hypot(px[0] - m->u0, px[1] - m->v0) < 30.0)
				continue;
			pts[n].line = j;
			pts[n].circle = i;
			memcpy(pts[n].pw, pw, sizeof pw);
			pts[n].px[0] = px[0] + sigma * catacal_rng_normal(rng);
			pts[n].px[1] = px[1] + sigma * catacal_rng_normal(rng);
			n++;
		}
	return n;
}

void ps_cylinder_setup(struct catacal_pattern *pat, struct catacal_model *m)
{
	catacal_pattern_default(pat);
	pat->diameter_mm = 110.0;
	pat->vertical_lines = 24;
	pat->horizontal_lines = 8;
	pat->spacing_mm = 12.0;
	m->dx = 0.4;
	m->dy = -0.3;
	m->dz = -30.0;
	m->psi = 0.3;
	m->tilt_x = m->tilt_y = 0.0;
}
