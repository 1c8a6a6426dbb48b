/*
 * Robust line fit (Hinich and Talwar 1975, "A simple method for robust regression", JASA
 * 70: least squares that drops the residuals beyond a cutoff, iterated), orthogonal, from
 * a given line or a deterministic least-median-of-squares start.
 */
#include "internal.h"

/* ---- robust line fit (Hinich-Talwar) ------------------------------------------------ */

/* Orthogonal least squares over the kept points. */
static int tls_line(const float *xy, int n, const uint8_t *keep, struct catacal_detect_linefit *f)
{
	double mx = 0.0, my = 0.0, sxx = 0.0, sxy = 0.0, syy = 0.0, th;
	int i, cnt = 0;

	for (i = 0; i < n; i++)
		if (keep[i]) {
			mx += xy[2 * i];
			my += xy[2 * i + 1];
			cnt++;
		}
	if (cnt < 2)
		return -1;
	mx /= cnt;
	my /= cnt;
	for (i = 0; i < n; i++)
		if (keep[i]) {
			double dx = xy[2 * i] - mx, dy = xy[2 * i + 1] - my;

			sxx += dx * dx;
			sxy += dx * dy;
			syy += dy * dy;
		}
	if (!(sxx + syy > 1e-12))
		return -1;
	th = 0.5 * atan2(2.0 * sxy, sxx - syy); /* direction of the largest spread */
	f->n[0] = -sin(th);
	f->n[1] = cos(th);
	f->d = f->n[0] * mx + f->n[1] * my;
	f->inliers = cnt;
	return 0;
}

static double line_residual(const struct catacal_detect_linefit *f, const float *p)
{
	return f->n[0] * p[0] + f->n[1] * p[1] - f->d;
}

/* Median |residual| of all points to a line. */
static double line_mad(const float *xy, int n, const struct catacal_detect_linefit *f,
                       float *scratch)
{
	int i;

	for (i = 0; i < n; i++)
		scratch[i] = (float)cc_fabs(line_residual(f, xy + 2 * i));
	return catacal__detect_median(scratch, n);
}

/* Deterministic least-median-of-squares start over pairs of points. */
static int lmeds_line(const float *xy, int n, float *scratch, struct catacal_detect_linefit *best)
{
	unsigned state = 12345u;
	double best_med = -1.0;
	int k, tries = n * (n - 1) / 2 < 300 ? n * (n - 1) / 2 : 300;

	for (k = 0; k < tries; k++) {
		struct catacal_detect_linefit f;
		int i, j;
		double dx, dy, len, med;

		state = state * 1103515245u + 12345u;
		i = (int)((state >> 8) % (unsigned)n);
		state = state * 1103515245u + 12345u;
		j = (int)((state >> 8) % (unsigned)n);
		if (i == j)
			continue;
		dx = xy[2 * j] - xy[2 * i];
		dy = xy[2 * j + 1] - xy[2 * i + 1];
		len = cc_sqrt(dx * dx + dy * dy);
		if (!(len > 1e-9))
			continue;
		f.n[0] = -dy / len;
		f.n[1] = dx / len;
		f.d = f.n[0] * xy[2 * i] + f.n[1] * xy[2 * i + 1];
		med = line_mad(xy, n, &f, scratch);
		if (best_med < 0.0 || med < best_med) {
			best_med = med;
			*best = f;
		}
	}
	return best_med < 0.0 ? -1 : 0;
}

int catacal_detect_fit_line(const float *xy, int n, const struct catacal_detect_linefit *init,
                            double cutoff, float *scratch, struct catacal_detect_linefit *out,
                            uint8_t *keep)
{
	struct catacal_detect_linefit f;
	double ss = 0.0;
	int it, i, cnt;

	if (!xy || !scratch || !out || !keep || n < 0 || !(cutoff > 0.0))
		return CATACAL_E_INVAL;
	if (n < 2)
		return CATACAL_E_DETECT_LINE_FIT;
	if (init) {
		f = *init;
	} else if (lmeds_line(xy, n, scratch, &f)) {
		return CATACAL_E_DETECT_LINE_FIT;
	}
	for (i = 0; i < n; i++)
		keep[i] = 2; /* "unknown": the first pass always counts as a change */
	for (it = 0; it < 50; it++) {
		double s = 1.4826 * line_mad(xy, n, &f, scratch);
		int changed = 0;

		if (s < 0.01)
			s = 0.01;
		cnt = 0;
		for (i = 0; i < n; i++) {
			uint8_t k = cc_fabs(line_residual(&f, xy + 2 * i)) <= cutoff * s;

			changed |= k != keep[i];
			keep[i] = k;
			cnt += k;
		}
		if (cnt < 2)
			return CATACAL_E_DETECT_LINE_FIT;
		if (!changed)
			break;
		if (tls_line(xy, n, keep, &f))
			return CATACAL_E_DETECT_LINE_FIT;
	}
	cnt = 0;
	for (i = 0; i < n; i++)
		if (keep[i]) {
			double r = line_residual(&f, xy + 2 * i);

			ss += r * r;
			cnt++;
		}
	f.inliers = cnt;
	f.rms = cc_sqrt(ss / cnt);
	if (!cc_isfinite(f.d) || !cc_isfinite(f.rms))
		return CATACAL_E_DETECT_LINE_FIT;
	*out = f;
	return CATACAL_OK;
}
