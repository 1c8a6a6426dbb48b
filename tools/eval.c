/*
 * Detected points against a render's ground truth (tools/eval.h).
 */
#include <math.h>
#include <string.h>

#include "eval.h"

static double err_of(const struct catacal_truth *t, const struct catacal_point *q, int shift,
                     double *dx, double *dy)
{
	int nv = t->pattern.vertical_lines, nh = t->pattern.horizontal_lines;
	int j = ((q->line + shift) % nv + nv) % nv;
	const struct catacal_truth_point *tp;

	if (q->circle < 0 || q->circle >= nh)
		return INFINITY;
	tp = &t->points[j * nh + q->circle];
	*dx = q->px[0] - tp->px[0];
	*dy = q->px[1] - tp->px[1];
	return sqrt(*dx * *dx + *dy * *dy);
}

void eval_points(const struct catacal_truth *t, const struct catacal_point *pts, int n,
                 double max_err, struct eval_stats *s)
{
	int nv = t->pattern.vertical_lines, nh = t->pattern.horizontal_lines, sh, k, best = -1;
	double ss = 0.0, sx = 0.0, sy = 0.0, css[CATACAL_PATTERN_MAX_HLINES] = {0};

	memset(s, 0, sizeof *s);
	s->npoints = n;
	s->nvisible = t->nvisible;
	for (sh = 0; sh < nv; sh++) {
		int good = 0;

		for (k = 0; k < n; k++) {
			double dx, dy;

			good += err_of(t, &pts[k], sh, &dx, &dy) <= max_err;
		}
		if (good > best) {
			best = good;
			s->shift = sh;
		}
	}
	for (k = 0; k < n; k++) {
		double dx, dy, e = err_of(t, &pts[k], s->shift, &dx, &dy);
		int j = ((pts[k].line + s->shift) % nv + nv) % nv;

		if (!(e <= max_err)) {
			s->wrong++;
			continue;
		}
		if (!t->points[j * nh + pts[k].circle].visible)
			s->invisible++;
		s->matched++;
		ss += e * e;
		sx += dx;
		sy += dy;
		if (e > s->max)
			s->max = e;
		css[pts[k].circle] += e * e;
		s->circle_n[pts[k].circle]++;
	}
	if (s->matched) {
		s->rms = sqrt(ss / s->matched);
		s->mean_dx = sx / s->matched;
		s->mean_dy = sy / s->matched;
	}
	for (k = 0; k < nh && k < CATACAL_PATTERN_MAX_HLINES; k++)
		s->circle_rms[k] = s->circle_n[k] ? sqrt(css[k] / s->circle_n[k]) : 0.0;
}
