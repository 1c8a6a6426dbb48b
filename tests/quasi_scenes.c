/*
 * Scenes of the quasi-central model shared by its tests and benchmarks (quasi_scenes.h).
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "quasi_scenes.h"

struct catacal_quasi qs_camera(void)
{
	struct catacal_model m;
	struct catacal_quasi q;

	catacal_model_default(&m);
	m.u0 = 321.3;
	m.v0 = 238.6;
	m.alpha = 391.4;
	catacal_quasi_from_model(&q, &m, 30.0);
	return q;
}

void qs_set_tilt(struct catacal_quasi *q, double tilt, double az)
{
	q->tilt[0] = -tilt * sin(az);
	q->tilt[1] = tilt * cos(az);
}

void qs_render_opts(struct catacal_render_options *o, double tilt, double az, double px,
                    double py)
{
	catacal_render_options_default(o);
	o->width = 640;
	o->height = 480;
	o->mirror_c_mm = 30.0;
	o->mirror_tilt = tilt;
	o->mirror_tilt_azimuth = az;
	o->pinhole_offset_mm[0] = px;
	o->pinhole_offset_mm[1] = py;
}

void qs_quasi_of_render(const struct catacal_model *m, const struct catacal_render_options *o,
                        struct catacal_quasi *q)
{
	struct catacal_model mm = *m; /* m may be q's own */

	catacal_quasi_from_model(q, &mm, o->mirror_c_mm);
	qs_set_tilt(q, o->mirror_tilt, o->mirror_tilt_azimuth);
	q->pinhole[0] = o->pinhole_offset_mm[0];
	q->pinhole[1] = o->pinhole_offset_mm[1];
}

int qs_truth_points(const struct catacal_truth *t, double sigma, uint64_t seed,
                    struct catacal_point *pts, struct catacal_point *exact)
{
	struct catacal_rng rng;
	int k, n = 0;

	catacal_rng_seed(&rng, seed);
	for (k = 0; k < t->npoints; k++) {
		const struct catacal_truth_point *tp = &t->points[k];

		if (!tp->visible)
			continue;
		pts[n].line = tp->line;
		pts[n].circle = tp->circle;
		memcpy(pts[n].pw, tp->pw, sizeof pts[n].pw);
		pts[n].px[0] = tp->px[0];
		pts[n].px[1] = tp->px[1];
		if (exact)
			exact[n] = pts[n];
		pts[n].px[0] += sigma * catacal_rng_normal(&rng);
		pts[n].px[1] += sigma * catacal_rng_normal(&rng);
		n++;
	}
	return n;
}

/* the miss of pixel (u, v)'s traced ray: its direction (R_c) less the one that sees t */
static int render_miss(const struct catacal_quasi *truth, const struct catacal_pattern *p,
                       const struct catacal_render_options *o, double u, double v,
                       const double t[3], int is_point, double f[3])
{
	struct catacal_diag dg;
	double ow[3], dw[3], oc[3], dc[3], tip[3], n;
	int i;

	if (catacal_render_ray(&truth->m, p, o, u, v, ow, dw, &dg) != CATACAL_OK)
		return -1;
	for (i = 0; i < 3; i++)
		tip[i] = ow[i] + dw[i];
	catacal_model_world_to_mirror(&truth->m, ow, oc);
	catacal_model_world_to_mirror(&truth->m, tip, dc);
	for (i = 0; i < 3; i++)
		dc[i] -= oc[i];
	if (!is_point) {
		for (i = 0; i < 3; i++)
			f[i] = dc[i] - t[i];
		return 0;
	}
	n = sqrt(pow(t[0] - oc[0], 2) + pow(t[1] - oc[1], 2) + pow(t[2] - oc[2], 2));
	for (i = 0; i < 3; i++)
		f[i] = dc[i] - (t[i] - oc[i]) / n;
	return 0;
}

int qs_render_pixel(const struct catacal_quasi *truth, const struct catacal_pattern *p,
                    const struct catacal_render_options *o, const double t[3], int is_point,
                    double px[2])
{
	const double h = 1e-4;
	int it;

	for (it = 0; it < 20; it++) {
		double f[3], fu[3], fv[3], a00 = 0, a01 = 0, a11 = 0, b0 = 0, b1 = 0, det, su, sv;
		int i;

		if (render_miss(truth, p, o, px[0], px[1], t, is_point, f) ||
		    render_miss(truth, p, o, px[0] + h, px[1], t, is_point, fu) ||
		    render_miss(truth, p, o, px[0], px[1] + h, t, is_point, fv))
			return -1;
		for (i = 0; i < 3; i++) {
			double ju = (fu[i] - f[i]) / h, jv = (fv[i] - f[i]) / h;

			a00 += ju * ju;
			a01 += ju * jv;
			a11 += jv * jv;
			b0 += ju * f[i];
			b1 += jv * f[i];
		}
		det = a00 * a11 - a01 * a01;
		if (!(fabs(det) > 0.0))
			return -1;
		su = -(a11 * b0 - a01 * b1) / det;
		sv = -(a00 * b1 - a01 * b0) / det;
		px[0] += su;
		px[1] += sv;
		if (fabs(su) + fabs(sv) < 1e-9)
			return 0;
	}
	return -1;
}

int qs_lut_vs_truth(const struct catacal_lut *lut, const struct catacal_quasi *truth,
                    const struct catacal_pattern *p, const struct catacal_render_options *o,
                    int step, double *worst, int *valid)
{
	int x, y, is_point = lut->view.kind == CATACAL_VIEW_GROUND;

	*worst = 0.0;
	*valid = 0;
	for (y = 0; y < lut->height; y += step)
		for (x = 0; x < lut->width; x += step) {
			double t[3], px[2], tp[2], n;
			size_t i = (size_t)y * (size_t)lut->width + (size_t)x;

			if (!catacal_lut_decode(lut, lut->entries[i], px))
				continue;
			if (catacal_view_ray(&lut->view, x, y, t) != CATACAL_OK)
				return -1;
			if (!is_point) {
				n = sqrt(t[0] * t[0] + t[1] * t[1] + t[2] * t[2]);
				t[0] /= n;
				t[1] /= n;
				t[2] /= n;
			}
			tp[0] = px[0];
			tp[1] = px[1];
			if (qs_render_pixel(truth, p, o, t, is_point, tp))
				return -1;
			*worst = fmax(*worst, hypot(px[0] - tp[0], px[1] - tp[1]));
			(*valid)++;
		}
	return 0;
}
