/*
 * Building blocks of the detector (the paper's section 4): fuzzy 1-D accumulators, the
 * running median (or low quantile) that estimates their trend, mode extraction, and the
 * medians the stages share. Nothing allocates: callers pass scratch memory.
 */
#include "internal.h"

#include "../stats.h"

/* ---- fuzzy accumulators ------------------------------------------------------------- */

int catacal_detect_acc_init(struct catacal_detect_acc *a, int cells, int periodic, double origin,
                            double step, double *vote, double *norm)
{
	int k;

	if (!a || !vote || cells < 3 || !(step > 0.0) || !cc_isfinite(step) ||
	    !cc_isfinite(origin))
		return CATACAL_E_INVAL;
	a->cells = cells;
	a->periodic = periodic ? 1 : 0;
	a->origin = origin;
	a->step = step;
	a->vote = vote;
	a->norm = norm;
	for (k = 0; k < cells; k++)
		vote[k] = 0.0;
	if (norm)
		for (k = 0; k < cells; k++)
			norm[k] = 0.0;
	return CATACAL_OK;
}

void catacal_detect_acc_vote(struct catacal_detect_acc *a, double x, double weight)
{
	double t = (x - a->origin) / a->step, f;
	int k, k1;

	if (!cc_isfinite(t))
		return;
	if (a->periodic) {
		double c = (double)a->cells;

		t -= c * cc_floor(t / c); /* [0, cells) */
		if (!(t < c))
			t = 0.0;
	} else if (t < 0.0 || t > (double)(a->cells - 1)) {
		return;
	}
	k = (int)t;
	f = t - (double)k;
	k1 = k + 1;
	if (k1 >= a->cells)
		k1 = a->periodic ? 0 : k; /* non-periodic: t == cells - 1 exactly, f == 0 */
	a->vote[k] += (1.0 - f) * weight;
	a->vote[k1] += f * weight;
	if (a->norm) {
		a->norm[k] += 1.0 - f;
		a->norm[k1] += f;
	}
}

float catacal__detect_median(float *a, int n)
{
	return catacal__median_f(a, n);
}

/* acc_trend() by a selection per cell (non-finite values; the reference of the running form) */
static int trend_select(const double *value, int cells, int periodic, int window,
                        double quantile, float *trend, float *residual, float *scratch)
{
	int half = window / 2, i, j;

	for (i = 0; i < cells; i++) {
		int n = 0;
		float med;

		for (j = i - half; j <= i + half; j++) {
			int k = j;

			if (periodic)
				k = ((k % cells) + cells) % cells;
			else if (k < 0 || k >= cells)
				continue;
			scratch[n++] = (float)value[k];
		}
		med = quantile == 0.5 ? catacal__median_f(scratch, n)
		                      : catacal__select_f(scratch, n, (int)(quantile * (n - 1) + 0.5));
		if (trend)
			trend[i] = med;
		if (residual)
			residual[i] = (float)value[i] - med;
	}
	return CATACAL_OK;
}

/* the first index of sorted s[0..n-1] whose value is not below x */
static int lower_bound(const float *s, int n, float x)
{
	int lo = 0, hi = n;

	while (lo < hi) {
		int mid = lo + (hi - lo) / 2;

		if (s[mid] < x)
			lo = mid + 1;
		else
			hi = mid;
	}
	return lo;
}

/* sorted s[0..n-1]: one element equal to @p out (present) replaced by @p in, or (out_ok 0)
 * @p in inserted, or (in_ok 0) @p out removed; returns the new count */
static int window_step(float *s, int n, int out_ok, float out, int in_ok, float in)
{
	int p, q;

	if (out_ok) {
		p = lower_bound(s, n, out);
		if (in_ok) { /* slide the elements between the two places by one */
			if (in > out) {
				for (q = p; q + 1 < n && s[q + 1] < in; q++)
					s[q] = s[q + 1];
			} else {
				for (q = p; q > 0 && s[q - 1] > in; q--)
					s[q] = s[q - 1];
			}
			s[q] = in;
			return n;
		}
		for (q = p; q + 1 < n; q++)
			s[q] = s[q + 1];
		return n - 1;
	}
	if (!in_ok)
		return n;
	for (q = n; q > 0 && s[q - 1] > in; q--)
		s[q] = s[q - 1];
	s[q] = in;
	return n + 1;
}

/* the statistic acc_trend() takes of a window of n values (sorted @p s), as
 * catacal__median_f() and catacal__select_f() give it */
static float window_stat(const float *s, int n, double quantile)
{
	if (quantile == 0.5)
		return n & 1 ? s[n / 2] : (float)0.5 * (s[n / 2 - 1] + s[n / 2]);
	return s[(int)(quantile * (n - 1) + 0.5)];
}

/*
 * The running statistic: the window's values are kept sorted in @p scratch and each step
 * to the next cell replaces the value leaving by the one entering (a search and a shift
 * of the values between them), instead of a selection over the whole window per cell.
 * Order statistics of the same values, so the same results as selecting afresh; a
 * non-finite value (which has no place in an order) sends the whole call to the
 * selection per cell.
 */
int catacal_detect_acc_trend(const double *value, int cells, int periodic, int window,
                             double quantile, float *trend, float *residual, float *scratch)
{
	int half = window / 2, i, j, n = 0;

	if (!value || !scratch || cells < 3 || window < 3 || !(window & 1) || !(quantile >= 0.0) ||
	    !(quantile <= 1.0))
		return CATACAL_E_INVAL;
	if (periodic && window > cells)
		return CATACAL_E_INVAL;
	for (i = 0; i < cells && cc_isfinite((float)value[i]); i++)
		;
	if (i < cells)
		return trend_select(value, cells, periodic, window, quantile, trend, residual, scratch);
	/* the window of cell 0 */
	for (j = -half; j <= half; j++) {
		int k = j;

		if (periodic)
			k = ((k % cells) + cells) % cells;
		else if (k < 0 || k >= cells)
			continue;
		n = window_step(scratch, n, 0, 0.0f, 1, (float)value[k]);
	}
	for (i = 0;; i++) {
		float med = window_stat(scratch, n, quantile);
		int ko = i - half, ki = i + half + 1, out_ok = 1, in_ok = 1;

		if (trend)
			trend[i] = med;
		if (residual)
			residual[i] = (float)value[i] - med;
		if (i + 1 == cells)
			break;
		if (periodic) {
			ko = ((ko % cells) + cells) % cells;
			ki = ki % cells;
		} else {
			out_ok = ko >= 0;
			in_ok = ki < cells;
		}
		n = window_step(scratch, n, out_ok, out_ok ? (float)value[ko] : 0.0f, in_ok,
		                in_ok ? (float)value[ki] : 0.0f);
	}
	return CATACAL_OK;
}

/* Circular (or plain) distance between cells. */
static int cell_dist(int a, int b, int cells, int periodic)
{
	int d = a > b ? a - b : b - a;

	if (periodic && cells - d < d)
		d = cells - d;
	return d;
}

static int wrap(int k, int cells, int periodic, int *ok)
{
	if (periodic)
		return ((k % cells) + cells) % cells;
	*ok = k >= 0 && k < cells;
	return k;
}

int catacal_detect_acc_modes(const float *residual, int cells, int periodic, double min_height,
                             int min_separation, struct catacal_detect_mode *modes,
                             int max_modes)
{
	int nm = 0, reach;

	if (!residual || !modes || cells < 3 || max_modes < 1)
		return 0;
	if (min_separation < 1)
		min_separation = 1;
	reach = min_separation / 2 > 1 ? min_separation / 2 : 1;

	/* repeatedly take the highest local maximum that is far enough from those taken */
	while (nm < max_modes) {
		int best = -1, i, m;
		float bh = (float)min_height;
		double sw = 0.0, swk = 0.0, half, width;
		int lo, hi, k, ok;

		for (i = 0; i < cells; i++) {
			float r = residual[i], rl, rr;

			if (!(r > bh))
				continue;
			ok = 1;
			k = wrap(i - 1, cells, periodic, &ok);
			rl = ok ? residual[k] : -1e30f;
			ok = 1;
			k = wrap(i + 1, cells, periodic, &ok);
			rr = ok ? residual[k] : -1e30f;
			if (!(r > rl && r >= rr))
				continue;
			for (m = 0; m < nm; m++)
				if (cell_dist(i, (int)(modes[m].position + 0.5) % cells, cells,
				              periodic) < min_separation)
					break;
			if (m < nm)
				continue;
			best = i;
			bh = r;
		}
		if (best < 0)
			break;

		/* extent: while the residual stays positive, within reach */
		for (lo = best; best - lo < reach; lo--) {
			ok = 1;
			k = wrap(lo - 1, cells, periodic, &ok);
			if (!ok || !(residual[k] > 0.0f))
				break;
		}
		for (hi = best; hi - best < reach; hi++) {
			ok = 1;
			k = wrap(hi + 1, cells, periodic, &ok);
			if (!ok || !(residual[k] > 0.0f))
				break;
		}
		/* membership-weighted mean over the mode (unwrapped cell numbers) */
		for (i = lo; i <= hi; i++) {
			double r;

			ok = 1;
			r = residual[wrap(i, cells, periodic, &ok)];
			if (r > 0.0) {
				sw += r;
				swk += r * (double)i;
			}
		}
		/* width at half height, the crossings interpolated linearly */
		half = 0.5 * (double)bh;
		width = 0.0;
		{
			double xl = (double)lo, xr = (double)hi, prev = bh, cur;

			for (i = best - 1; i >= lo; i--) {
				ok = 1;
				cur = residual[wrap(i, cells, periodic, &ok)];
				if (cur < half) {
					xl = (double)i + (half - cur) / (prev - cur);
					break;
				}
				prev = cur;
			}
			prev = bh;
			for (i = best + 1; i <= hi; i++) {
				ok = 1;
				cur = residual[wrap(i, cells, periodic, &ok)];
				if (cur < half) {
					xr = (double)i - (half - cur) / (prev - cur);
					break;
				}
				prev = cur;
			}
			width = xr - xl;
		}
		modes[nm].position = sw > 0.0 ? swk / sw : (double)best;
		if (periodic) {
			double c = (double)cells;

			modes[nm].position -= c * cc_floor(modes[nm].position / c);
		}
		modes[nm].height = bh;
		modes[nm].mass = sw;
		modes[nm].width = width;
		ok = 1;
		modes[nm].lo = wrap(lo, cells, periodic, &ok);
		modes[nm].hi = wrap(hi, cells, periodic, &ok);
		nm++;
	}
	return nm;
}

/* ---- helpers of the stages' accumulators ---------------------------------------------- */

double catacal__detect_resid_sigma(const float *res, int cells, float *scratch)
{
	double med;
	int k;

	for (k = 0; k < cells; k++)
		scratch[k] = res[k];
	med = catacal__detect_median(scratch, cells);
	for (k = 0; k < cells; k++)
		scratch[k] = (float)cc_fabs(res[k] - med);
	return 1.4826 * catacal__detect_median(scratch, cells);
}

int catacal__detect_modes_filter(struct catacal_detect_mode *m, int n, int top, double frac)
{
	double h[CATACAL_DETECT_MAX_CIRCLES + CATACAL_DETECT_MAX_LINES], ref;
	int k, nt = n < top ? n : top, kept = 0;

	if (n == 0)
		return 0;
	for (k = 0; k < nt; k++)
		h[k] = m[k].height; /* modes come by decreasing height */
	ref = h[nt / 2];
	for (k = 0; k < n; k++)
		if (m[k].height >= frac * ref)
			m[kept++] = m[k];
	return kept;
}
