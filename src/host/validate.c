/*
 * Validation statistics (paper section 5): residuals, cross-validation, jackknife.
 *
 * The jackknife follows Lecoutre and Tassi (1987), the paper's reference: leave-one-out
 * estimates T^i, their mean Tbar, the bias estimate (n - 1)(Tbar - T_n), the jackknife
 * estimate J = n T_n - (n - 1) Tbar and the covariance (n - 1)/n sum (T^i - Tbar)(T^i -
 * Tbar)^T. The paper's "chi-square test of the bias" is read as the Mahalanobis norm
 * bias^T V^-1 bias against chi-square(8); the paper gives the value (0.0043) but not the
 * statistic's definition, so this is our reading.
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "../core/linalg.h"
#include "catacal/rng.h"
#include "catacal/quasi.h"
#include "catacal/validate.h"
#include "host.h"

#define NP CATACAL_NPARAMS
#define PI 3.14159265358979323846

int catacal_validate_residuals(const struct catacal_model *m, const struct catacal_point *pts,
                               int n, double *errors, struct catacal_residuals *out)
{
	double sum = 0.0, sum2 = 0.0, mx = 0.0;
	int i, rc, worst = 0;

	if (!pts || n < 1 || !out)
		return CATACAL_E_INVAL;
	rc = catacal_model_check(m);
	if (rc)
		return rc;
	for (i = 0; i < n; i++) {
		double px[2], e;

		if (catacal_model_project(m, pts[i].pw, px))
			return CATACAL_E_SOLVE_INVISIBLE;
		e = hypot(px[0] - pts[i].px[0], px[1] - pts[i].px[1]);
		if (errors)
			errors[i] = e;
		sum += e;
		sum2 += e * e;
		if (e > mx) {
			mx = e;
			worst = i;
		}
	}
	out->points = n;
	out->mean_px = sum / n;
	out->rms_px = sqrt(sum2 / n);
	out->max_px = mx;
	out->worst = worst;
	return CATACAL_OK;
}

void catacal_crossval_options_default(struct catacal_crossval_options *o)
{
	o->fit_points = 15;
	o->repetitions = 100;
	o->seed = 1;
	o->max_redraws = 1000;
}

/* Can the chain fit this subset at all: 3 lines, 3 heights, and (for the centre from the
 * points) 2 lines with 2 points each? */
static int fittable(const struct catacal_point *pts, int n, int centre_from_points)
{
	int count[CATACAL_PATTERN_MAX_VLINES], lines, circles, i, two = 0;

	if (catacal_solve_check_points(pts, n, &lines, &circles) || circles < 3)
		return 0;
	if (!centre_from_points)
		return 1;
	memset(count, 0, sizeof count);
	for (i = 0; i < n; i++)
		if (++count[pts[i].line] == 2)
			two++;
	return two >= 2;
}

static int cmp_double(const void *a, const void *b)
{
	double x = *(const double *)a, y = *(const double *)b;

	return (x > y) - (x < y);
}

int catacal_validate_crossval(const struct catacal_point *pts, int n,
                              const struct catacal_calib_options *co,
                              const struct catacal_model *start,
                              const struct catacal_crossval_options *o,
                              struct catacal_crossval *out, struct catacal_diag *diag)
{
	struct catacal_rng rng;
	struct catacal_point *fit = NULL, *test = NULL;
	struct catacal_crossval res;
	double *means = NULL;
	int *idx = NULL, rep, i, rc = CATACAL_OK, nfit, ntest;

	catacal_diag_clear(diag);
	if (!pts || !co || !start || !o || !out)
		return catacal_diag_set(diag, CATACAL_E_INVAL, "crossval: missing argument");
	rc = catacal_calib_options_check(co, diag);
	if (rc)
		return rc;
	if (o->fit_points < CATACAL_SOLVE_MIN_POINTS || o->fit_points >= n)
		return catacal_diag_set(diag, CATACAL_E_INVAL,
		                        "crossval: fit_points = %d: need %d .. %d (n - 1)", o->fit_points,
		                        CATACAL_SOLVE_MIN_POINTS, n - 1);
	if (o->repetitions < 1 || o->repetitions > 100000 || o->max_redraws < 0)
		return catacal_diag_set(diag, CATACAL_E_INVAL,
		                        "crossval: repetitions must be 1 .. 100000, max_redraws >= 0");
	nfit = o->fit_points;
	ntest = n - nfit;
	idx = malloc((size_t)n * sizeof *idx);
	fit = malloc((size_t)nfit * sizeof *fit);
	test = malloc((size_t)ntest * sizeof *test);
	means = malloc((size_t)o->repetitions * sizeof *means);
	if (!idx || !fit || !test || !means) {
		rc = catacal_diag_set(diag, CATACAL_E_NOMEM, "crossval: out of memory");
		goto out;
	}
	memset(&res, 0, sizeof res);
	res.fit_points = nfit;
	res.test_points = ntest;
	catacal_rng_seed(&rng, o->seed);
	for (rep = 0; rep < o->repetitions; rep++) {
		struct catacal_model m = *start;
		struct catacal_calib_report cr;
		struct catacal_residuals tr;
		double errs_max = 0.0;
		int draws;

		for (draws = 0;; draws++) {
			/* a partial Fisher-Yates shuffle: the first nfit indices are the fit set */
			for (i = 0; i < n; i++)
				idx[i] = i;
			for (i = 0; i < nfit; i++) {
				int j = i + (int)catacal_rng_below(&rng, (uint32_t)(n - i)), t = idx[i];

				idx[i] = idx[j];
				idx[j] = t;
			}
			for (i = 0; i < nfit; i++)
				fit[i] = pts[idx[i]];
			if (fittable(fit, nfit, co->centre == CATACAL_CALIB_CENTRE_POINTS))
				break;
			if (draws == o->max_redraws) {
				rc = catacal_diag_set(diag, CATACAL_E_INVAL,
				                      "crossval: %d random draws of %d points never held 3 "
				                      "lines and 3 heights: draw more points",
				                      o->max_redraws + 1, nfit);
				goto out;
			}
			res.redraws++;
		}
		for (i = 0; i < ntest; i++)
			test[i] = pts[idx[nfit + i]];
		if (catacal_calib_solve(fit, nfit, co, &m, &cr, NULL) ||
		    catacal_validate_residuals(&m, test, ntest, NULL, &tr)) {
			res.failures++;
			continue;
		}
		errs_max = tr.max_px;
		means[res.repetitions++] = tr.mean_px;
		res.mean_test_px += tr.mean_px;
		res.mean_max_px += errs_max;
		res.worst_mean_px = fmax(res.worst_mean_px, tr.mean_px);
		res.max_test_px = fmax(res.max_test_px, errs_max);
		res.mean_fit_rms_px += cr.refined ? cr.lm.rms_px : cr.paper_rms_px;
	}
	if (res.repetitions == 0) {
		rc = catacal_diag_set(diag, CATACAL_E_SOLVE, "crossval: all %d fits failed",
		                      res.failures);
		goto out;
	}
	res.mean_test_px /= res.repetitions;
	res.mean_max_px /= res.repetitions;
	res.mean_fit_rms_px /= res.repetitions;
	qsort(means, (size_t)res.repetitions, sizeof *means, cmp_double);
	res.median_test_px = res.repetitions % 2
	                         ? means[res.repetitions / 2]
	                         : 0.5 * (means[res.repetitions / 2 - 1] + means[res.repetitions / 2]);
	*out = res;
	rc = CATACAL_OK;
out:
	free(idx);
	free(fit);
	free(test);
	free(means);
	return rc;
}

double catacal_validate_chi2_sf(double x, int dof)
{
	/*
	 * Q(x; 1) = erfc(sqrt(x / 2)), Q(x; 2) = exp(-x / 2), and
	 * Q(x; k + 2) = Q(x; k) + (x / 2)^(k / 2) exp(-x / 2) / Gamma(k / 2 + 1).
	 */
	double h = 0.5 * x, q, term;
	int k;

	if (dof < 1 || !(x >= 0.0))
		return dof < 1 || isnan(x) ? NAN : 1.0;
	if (dof % 2) {
		q = erfc(sqrt(h));
		term = sqrt(h) * exp(-h) / (0.5 * sqrt(PI)); /* h^(1/2) e^-h / Gamma(3/2) */
		k = 1;
	} else {
		q = exp(-h);
		term = h * exp(-h); /* h e^-h / Gamma(2) */
		k = 2;
	}
	for (; k + 2 <= dof; k += 2) {
		q += term;
		term *= h / (0.5 * k + 1.0); /* Gamma(k/2 + 2) = (k/2 + 1) Gamma(k/2 + 1) */
	}
	return q > 1.0 ? 1.0 : q;
}

int catacal_validate_jackknife(const struct catacal_point *pts, int n,
                               const struct catacal_calib_options *co,
                               const struct catacal_model *start, struct catacal_jackknife *out,
                               struct catacal_diag *diag)
{
	struct catacal_jackknife res;
	struct catacal_model m;
	struct catacal_point *sub = NULL;
	double *est = NULL, inv[NP * NP], d[NP], b[NP];
	int rc, i, j, k, good = 0;

	catacal_diag_clear(diag);
	if (!pts || !co || !start || !out || n < CATACAL_SOLVE_MIN_POINTS + 1)
		return catacal_diag_set(diag, CATACAL_E_INVAL, "jackknife: missing argument or n < %d",
		                        CATACAL_SOLVE_MIN_POINTS + 1);
	memset(&res, 0, sizeof res);
	m = *start;
	rc = catacal_calib_solve(pts, n, co, &m, NULL, diag);
	if (rc)
		return rc;
	catacal_model_get_params(&m, res.full);
	sub = malloc((size_t)(n - 1) * sizeof *sub);
	est = malloc((size_t)n * NP * sizeof *est);
	if (!sub || !est) {
		rc = catacal_diag_set(diag, CATACAL_E_NOMEM, "jackknife: out of memory");
		goto out;
	}
	for (i = 0; i < n; i++) {
		struct catacal_model mi = *start;
		double *t = est + (size_t)good * NP;

		memcpy(sub, pts, (size_t)i * sizeof *sub);
		memcpy(sub + i, pts + i + 1, (size_t)(n - 1 - i) * sizeof *sub);
		if (catacal_calib_solve(sub, n - 1, co, &mi, NULL, NULL)) {
			res.failures++;
			continue;
		}
		catacal_model_get_params(&mi, t);
		/* psi modulo 2 pi around the full fit */
		t[CATACAL_P_PSI] = res.full[CATACAL_P_PSI] +
		                   remainder(t[CATACAL_P_PSI] - res.full[CATACAL_P_PSI], 2.0 * PI);
		good++;
	}
	res.n = good;
	res.dof = NP;
	if (good < NP + 1) {
		rc = catacal_diag_set(diag, CATACAL_E_SOLVE_SINGULAR,
		                      "jackknife: only %d of %d leave-one-out fits succeeded", good, n);
		goto out;
	}
	for (k = 0; k < NP; k++) {
		double s = 0.0;

		for (i = 0; i < good; i++)
			s += est[(size_t)i * NP + k];
		res.mean[k] = s / good;
		res.bias[k] = (good - 1) * (res.mean[k] - res.full[k]);
		res.estimate[k] = res.full[k] - res.bias[k];
	}
	for (j = 0; j < NP; j++)
		for (k = 0; k < NP; k++) {
			double s = 0.0;

			for (i = 0; i < good; i++)
				s += (est[(size_t)i * NP + j] - res.mean[j]) *
				     (est[(size_t)i * NP + k] - res.mean[k]);
			res.cov[j * NP + k] = s * (good - 1) / good;
		}
	for (k = 0; k < NP; k++)
		res.sd[k] = sqrt(res.cov[k * NP + k]);

	/* chi2 = b^T V^-1 b, V scaled to unit diagonal first (mm against radians) */
	for (k = 0; k < NP; k++) {
		if (!(res.cov[k * NP + k] > 0.0)) {
			rc = catacal_diag_set(diag, CATACAL_E_SOLVE_SINGULAR,
			                      "jackknife: parameter %d does not vary between the fits", k);
			goto out;
		}
		d[k] = 1.0 / res.sd[k];
		b[k] = res.bias[k] * d[k];
	}
	for (j = 0; j < NP; j++)
		for (k = 0; k < NP; k++)
			inv[j * NP + k] = res.cov[j * NP + k] * d[j] * d[k];
	if (catacal__la_spd_inverse(inv, NP)) {
		rc = catacal_diag_set(diag, CATACAL_E_SOLVE_SINGULAR,
		                      "jackknife: the covariance of the fits is singular");
		goto out;
	}
	res.chi2 = 0.0;
	for (j = 0; j < NP; j++)
		for (k = 0; k < NP; k++)
			res.chi2 += b[j] * inv[j * NP + k] * b[k];
	res.p_value = catacal_validate_chi2_sf(res.chi2, res.dof);
	*out = res;
	rc = CATACAL_OK;
out:
	free(sub);
	free(est);
	return rc;
}

/* ---- acceptance ------------------------------------------------------------------------- */

int catacal_validate_plausible(const struct catacal_model *m, int width, int height,
                               const struct catacal_pattern *pattern, struct catacal_diag *diag)
{
	struct catacal_model_limits l;
	int rc, which = CATACAL_LIMIT_NONE;

	catacal_diag_clear(diag);
	rc = catacal_model_limits(width, height, pattern, &l);
	if (rc)
		return catacal_diag_set(diag, rc, "plausibility: image %dx%d or pattern invalid: %s",
		                        width, height, catacal_strerror(rc));
	rc = catacal_model_plausible(m, &l, &which);
	if (rc && rc != CATACAL_E_MODEL_IMPLAUSIBLE)
		return catacal_diag_set(diag, rc, "the calibration is invalid: %s",
		                        catacal_strerror(rc));
	switch (which) {
	case CATACAL_LIMIT_NONE: return CATACAL_OK;
	case CATACAL_LIMIT_CENTRE_U:
	case CATACAL_LIMIT_CENTRE_V:
		return catacal_diag_set(diag, rc,
		                        "physically implausible: the centre (%.6g, %.6g) px is not inside "
		                        "the %dx%d image",
		                        m->u0, m->v0, width, height);
	case CATACAL_LIMIT_ALPHA:
		return catacal_diag_set(diag, rc,
		                        "physically implausible: the focal length alpha = %.6g px (aspect "
		                        "%.6g) is outside %.4g .. %.4g px, the range of lenses with a 1 to "
		                        "150 degree field of view on a %dx%d image",
		                        m->alpha, m->aspect, l.alpha_min, l.alpha_max, width, height);
	case CATACAL_LIMIT_ASPECT:
		return catacal_diag_set(diag, rc,
		                        "physically implausible: the pixel aspect %.6g is outside 0.5 .. 2",
		                        m->aspect);
	case CATACAL_LIMIT_HORIZON:
		return catacal_diag_set(diag, rc,
		                        "physically implausible: with k = %.6g and alpha = %.6g px the "
		                        "horizon would image %.3g px from the centre (at least 1 px)",
		                        m->k, m->alpha, catacal_model_horizon_radius(m));
	case CATACAL_LIMIT_DELTA_XY:
		return catacal_diag_set(diag, rc,
		                        "physically implausible: the mirror focus is %.4g mm off the axis "
		                        "of the pattern, outside its %.4g mm cylinder",
		                        hypot(m->dx, m->dy), pattern->diameter_mm);
	case CATACAL_LIMIT_DZ:
		return catacal_diag_set(diag, rc,
		                        "physically implausible: the mirror focus is at dz = %.6g mm, "
		                        "outside %.4g .. %.4g mm around the pattern",
		                        m->dz, l.dz_min_mm, l.dz_max_mm);
	default:
		return catacal_diag_set(diag, rc, "physically implausible: %s",
		                        catacal_model_limit_name(which));
	}
}

int catacal_validate_labels(const struct catacal_model *m, const struct catacal_point *pts,
                            int n, double *rms_px, double *spacing_px, struct catacal_diag *diag)
{
	double *proj = NULL, *near = NULL, sum2 = 0.0, rms, spacing;
	int i, j, k = 0, rc;

	catacal_diag_clear(diag);
	if (!pts || n < 2)
		return catacal_diag_set(diag, CATACAL_E_INVAL, "labels: fewer than 2 points");
	rc = catacal_model_check(m);
	if (rc)
		return catacal_diag_set(diag, rc, "labels: %s", catacal_strerror(rc));
	proj = malloc((size_t)n * 2 * sizeof *proj);
	near = malloc((size_t)n * sizeof *near);
	if (!proj || !near) {
		rc = catacal_diag_set(diag, CATACAL_E_NOMEM, "labels: out of memory");
		goto out;
	}
	for (i = 0; i < n; i++) {
		if (catacal_model_project(m, pts[i].pw, proj + 2 * i)) {
			rc = catacal_diag_set(diag, CATACAL_E_SOLVE_INVISIBLE,
			                      "labels: point %d does not project", i);
			goto out;
		}
		sum2 += (proj[2 * i] - pts[i].px[0]) * (proj[2 * i] - pts[i].px[0]) +
		        (proj[2 * i + 1] - pts[i].px[1]) * (proj[2 * i + 1] - pts[i].px[1]);
	}
	rms = sqrt(sum2 / n);
	/* each point's nearest neighbouring crossing among the points */
	for (i = 0; i < n; i++) {
		double best = HUGE_VAL;

		for (j = 0; j < n; j++) {
			int dl = abs(pts[i].line - pts[j].line), dc = abs(pts[i].circle - pts[j].circle);

			if (j == i || !((dl == 1 && dc == 0) || (dl == 0 && dc == 1)))
				continue;
			best = fmin(best, hypot(proj[2 * i] - proj[2 * j], proj[2 * i + 1] - proj[2 * j + 1]));
		}
		if (isfinite(best))
			near[k++] = best;
	}
	if (k == 0) {
		rc = CATACAL_OK; /* no neighbours: nothing to compare with */
		spacing = 0.0;
		goto done;
	}
	qsort(near, (size_t)k, sizeof *near, cmp_double);
	spacing = k % 2 ? near[k / 2] : 0.5 * (near[k / 2 - 1] + near[k / 2]);
	rc = CATACAL_OK;
	if (!(rms < 0.5 * spacing))
		rc = catacal_diag_set(diag, CATACAL_E_MODEL_IMPLAUSIBLE,
		                      "the points are not the pattern's crossings: the reprojection "
		                      "error (RMS %.4g px) is not below half the distance between "
		                      "neighbouring crossings (%.4g px), so the points' labels mean "
		                      "nothing",
		                      rms, spacing);
done:
	if (rms_px)
		*rms_px = rms;
	if (spacing_px)
		*spacing_px = spacing;
out:
	free(proj);
	free(near);
	return rc;
}

static const struct catacal_detect_line *find_line(const struct catacal_detect_result *d, int j)
{
	int i;

	for (i = 0; i < d->nlines && i < CATACAL_DETECT_MAX_LINES; i++)
		if (d->lines[i].index == j)
			return &d->lines[i];
	return NULL;
}

static const struct catacal_detect_ellipse *find_circle(const struct catacal_detect_result *d,
                                                        int c)
{
	int i;

	for (i = 0; i < d->ncircles && i < CATACAL_DETECT_MAX_CIRCLES; i++)
		if (d->circles[i].index == c)
			return &d->circles[i];
	return NULL;
}

/* The variance of a mean of AR(1) samples against independent ones, rho in 0 .. 0.9. */
static double ar1_factor(double rho)
{
	rho = rho > 0.0 ? (rho < 0.9 ? rho : 0.9) : 0.0;
	return (1.0 + rho) / (1.0 - rho);
}

int catacal_validate_detect_noise(const struct catacal_detect_result *det,
                                  const struct catacal_point *pts, int n, double u0, double v0,
                                  const double *line_rho, const double *circle_rho,
                                  double *var_t, double *var_r, int *sources)
{
	unsigned char line_used[CATACAL_DETECT_MAX_LINES], circle_used[CATACAL_DETECT_MAX_CIRCLES];
	int i, count = 0;

	if (!det || !pts || n < 1 || !var_t || !var_r)
		return CATACAL_E_INVAL;
	memset(line_used, 0, sizeof line_used);
	memset(circle_used, 0, sizeof circle_used);
	for (i = 0; i < n; i++) {
		const struct catacal_detect_line *l = find_line(det, pts[i].line);
		const struct catacal_detect_ellipse *e = find_circle(det, pts[i].circle);
		double r, mid, len, t, s2;

		if (!l || !e || l->inliers < 3 || e->inliers < 6 || !(l->rms_px >= 0.0) ||
		    !(e->rms_px >= 0.0))
			return CATACAL_E_RANGE;
		r = hypot(pts[i].px[0] - u0, pts[i].px[1] - v0);
		mid = 0.5 * (l->r_min + l->r_max);
		len = l->r_max - l->r_min;
		t = r - mid;
		/* rms is sqrt(RSS / n): RSS / (n - 2) is the unbiased sample variance */
		s2 = l->rms_px * l->rms_px * l->inliers / (l->inliers - 2.0);
		var_t[i] = s2 / l->inliers * (1.0 + (len > 0.0 ? 12.0 * t * t / (len * len) : 0.0));
		s2 = e->rms_px * e->rms_px * e->inliers / (e->inliers - 5.0);
		var_r[i] = 5.0 * s2 / e->inliers;
		var_t[i] *= ar1_factor(line_rho ? line_rho[l - det->lines] : 0.0);
		var_r[i] *= ar1_factor(circle_rho ? circle_rho[e - det->circles] : 0.0);
		if (!(var_t[i] > 0.0) || !(var_r[i] > 0.0) || !isfinite(var_t[i]) ||
		    !isfinite(var_r[i]))
			return CATACAL_E_RANGE;
		if (!line_used[l - det->lines]) {
			line_used[l - det->lines] = 1;
			count += 2;
		}
		if (!circle_used[e - det->circles]) {
			circle_used[e - det->circles] = 1;
			count += 5;
		}
	}
	if (sources)
		*sources = count;
	return CATACAL_OK;
}

/* The test of either model: @p q (quasi-central) when not NULL, else @p m. */
static int fit_test(const struct catacal_model *m, const struct catacal_quasi *q,
                    const struct catacal_point *pts, int n, const double *var_t,
                    const double *var_r, double sigma_px, int sources, int nfit, int nmax,
                    struct catacal_fit_test *out)
{
	struct catacal_fit_test t;
	double sum_e2 = 0.0, sum_var = 0.0;
	int i, rc;

	if (nfit <= 0)
		nfit = CATACAL_NPARAMS;
	if (!pts || !out || 2 * n <= nfit || nfit > nmax || (!var_t != !var_r) ||
	    (!var_t && !(sigma_px > 0.0 && isfinite(sigma_px))))
		return CATACAL_E_INVAL;
	rc = q ? catacal_quasi_check(q) : catacal_model_check(m);
	if (rc)
		return rc;
	if (q)
		m = &q->m;
	memset(&t, 0, sizeof t);
	for (i = 0; i < n; i++) {
		double px[2], ru, rv, r, cu, cv, et, er, vt, vr;

		if (q ? catacal_quasi_project(q, pts[i].pw, px) : catacal_model_project(m, pts[i].pw, px))
			return CATACAL_E_SOLVE_INVISIBLE;
		ru = pts[i].px[0] - m->u0;
		rv = pts[i].px[1] - m->v0;
		r = hypot(ru, rv);
		cu = r > 0.0 ? ru / r : 1.0;
		cv = r > 0.0 ? rv / r : 0.0;
		er = (px[0] - pts[i].px[0]) * cu + (px[1] - pts[i].px[1]) * cv;
		et = -(px[0] - pts[i].px[0]) * cv + (px[1] - pts[i].px[1]) * cu;
		vt = var_t ? var_t[i] : sigma_px * sigma_px;
		vr = var_r ? var_r[i] : sigma_px * sigma_px;
		if (!(vt > 0.0) || !(vr > 0.0))
			return CATACAL_E_INVAL;
		t.chi2 += et * et / vt + er * er / vr;
		sum_e2 += et * et + er * er;
		sum_var += vt + vr;
	}
	t.tested = 1;
	t.points = n;
	t.rms_px = sqrt(sum_e2 / (2.0 * n));
	t.noise_px = sqrt(sum_var / (2.0 * n));
	t.dof = 2 * n - nfit;
	t.ratio = sqrt(t.chi2 / t.dof);
	t.nu = (sources > 0 && sources < 2 * n ? sources : 2 * n) - nfit;
	if (t.nu < 1)
		t.nu = 1;
	t.p_value = catacal_validate_chi2_sf(t.nu * t.chi2 / t.dof, t.nu);
	t.level = CATACAL_FIT_LEVEL;
	t.min_ratio = CATACAL_FIT_MIN_RATIO;
	t.poor = t.p_value < t.level && t.ratio > t.min_ratio;
	*out = t;
	return CATACAL_OK;
}

int catacal_validate_fit_test(const struct catacal_model *m, const struct catacal_point *pts,
                              int n, const double *var_t, const double *var_r, double sigma_px,
                              int sources, int nfit, struct catacal_fit_test *out)
{
	if (!m)
		return CATACAL_E_INVAL;
	return fit_test(m, NULL, pts, n, var_t, var_r, sigma_px, sources, nfit,
	                CATACAL_NPARAMS_EXT, out);
}

int catacal_validate_fit_test_quasi(const struct catacal_quasi *q,
                                    const struct catacal_point *pts, int n,
                                    const double *var_t, const double *var_r, double sigma_px,
                                    int sources, int nfit, struct catacal_fit_test *out)
{
	if (!q)
		return CATACAL_E_INVAL;
	return fit_test(NULL, q, pts, n, var_t, var_r, sigma_px, sources, nfit,
	                CATACAL_QUASI_NPARAMS, out);
}

/* ---- the camera lens probe (issue 11 item 4) ------------------------------------------- */

/*
 * The regularised incomplete beta function I_x(a, b) by its continued fraction (modified
 * Lentz), using the symmetry I_x(a, b) = 1 - I_{1-x}(b, a) where the fraction converges
 * slowly.
 */
static double beta_cf(double x, double a, double b)
{
	double c = 1.0, d = 1.0 - (a + b) * x / (a + 1.0), h, num, del;
	int m;

	if (fabs(d) < 1e-300)
		d = 1e-300;
	d = 1.0 / d;
	h = d;
	for (m = 1; m <= 500; m++) {
		num = m * (b - m) * x / ((a + 2.0 * m - 1.0) * (a + 2.0 * m));
		d = 1.0 + num * d;
		c = 1.0 + num / c;
		d = fabs(d) < 1e-300 ? 1e300 : 1.0 / d;
		if (fabs(c) < 1e-300)
			c = 1e-300;
		h *= d * c;
		num = -(a + m) * (a + b + m) * x / ((a + 2.0 * m) * (a + 2.0 * m + 1.0));
		d = 1.0 + num * d;
		c = 1.0 + num / c;
		d = fabs(d) < 1e-300 ? 1e300 : 1.0 / d;
		if (fabs(c) < 1e-300)
			c = 1e-300;
		del = d * c;
		h *= del;
		if (fabs(del - 1.0) < 1e-15)
			break;
	}
	return h;
}

static double inc_beta(double x, double a, double b)
{
	double front;

	if (!(x > 0.0))
		return 0.0;
	if (!(x < 1.0))
		return 1.0;
	front = exp(lgamma(a + b) - lgamma(a) - lgamma(b) + a * log(x) + b * log1p(-x));
	if (x < (a + 1.0) / (a + b + 2.0))
		return front * beta_cf(x, a, b) / a;
	return 1.0 - front * beta_cf(1.0 - x, b, a) / b;
}

double catacal_validate_f_sf(double f, int d1, int d2)
{
	if (d1 < 1 || d2 < 1 || isnan(f))
		return NAN;
	if (!(f > 0.0))
		return 1.0;
	return inc_beta((double)d2 / (d2 + d1 * f), 0.5 * d2, 0.5 * d1);
}

/* The residual sum of squares of the refit from @p start with the lens coefficient
   @p coef (enum catacal_lens_coef) = @p v. */
static double sse_with(const struct catacal_point *pts, int n, const struct catacal_model *start,
                       const struct catacal_solve_options *so, int coef, double v,
                       struct catacal_model *out)
{
	struct catacal_solve_report r;
	struct catacal_model m = *start;

	m.lens[coef] = v;
	if (catacal_solve_refine(pts, n, &m, so, &r) != CATACAL_OK)
		return -1.0;
	if (out)
		*out = m;
	return r.rms_px * r.rms_px * n; /* rms over points of the 2-D error: the SSE / n */
}

/*
 * The profile of the SSE over one radial coefficient: a grid from 0 outwards (each refit
 * started from its neighbour's), then golden-section search around the grid's best.
 * @return the best SSE (s0 if none is better), its value in *best_v, model in *best.
 */
static double profile(const struct catacal_point *pts, int n, const struct catacal_model *cur,
                      const struct catacal_solve_options *so, int coef, double step, int nneg,
                      int npos, double s0, double *best_v, struct catacal_model *best)
{
	const double g = 0.5 * (sqrt(5.0) - 1.0);
	struct catacal_model t, r;
	double sb = s0, lo, hi, a, b, fa, fb, k, s;
	int dir, i;

	*best = *cur;
	*best_v = 0.0;
	for (dir = -1; dir <= 1; dir += 2) {
		t = *cur;
		for (i = 1; i <= (dir < 0 ? nneg : npos); i++) {
			k = dir * step * i;
			s = sse_with(pts, n, &t, so, coef, k, &r);
			if (s < 0.0)
				break;
			t = r;
			if (s < sb) {
				sb = s;
				*best = r;
				*best_v = k;
			}
		}
	}
	lo = *best_v - step;
	hi = *best_v + step;
	a = hi - g * (hi - lo);
	b = lo + g * (hi - lo);
	t = *best;
	fa = sse_with(pts, n, &t, so, coef, a, NULL);
	fb = sse_with(pts, n, &t, so, coef, b, NULL);
	for (i = 0; i < 30 && fa >= 0.0 && fb >= 0.0; i++) {
		if (fa < fb) {
			hi = b;
			b = a;
			fb = fa;
			a = hi - g * (hi - lo);
			fa = sse_with(pts, n, &t, so, coef, a, NULL);
		} else {
			lo = a;
			a = b;
			fa = fb;
			b = lo + g * (hi - lo);
			fb = sse_with(pts, n, &t, so, coef, b, NULL);
		}
	}
	k = 0.5 * (lo + hi);
	s = sse_with(pts, n, &t, so, coef, k, &r);
	if (s >= 0.0 && s < sb) {
		sb = s;
		*best = r;
		*best_v = k;
	}
	return sb;
}

int catacal_validate_lens_probe(const struct catacal_point *pts, int n,
                                const struct catacal_model *m,
                                const struct catacal_solve_options *so, int sources,
                                struct catacal_lens_probe *out)
{
	struct catacal_solve_options def;
	struct catacal_model cur, b1, b2;
	struct catacal_ray_error re;
	double s0, s1, s2, v1, v2, sb, p1, p2;
	int rc, nfit, dof, nu;

	if (!pts || !m || !out)
		return CATACAL_E_INVAL;
	memset(out, 0, sizeof *out);
	rc = catacal_model_check(m);
	if (rc)
		return rc;
	if (catacal_model_has_lens(m))
		return CATACAL_E_INVAL; /* a lens given: nothing to probe */
	if (!so) {
		catacal_solve_options_default(&def);
		so = &def;
	}
	nfit = CATACAL_NPARAMS + (so->fit_aspect ? 1 : 0) + (so->fit_tilt ? 2 : 0) + 1;
	if (2 * n <= nfit + 1)
		return CATACAL_E_SOLVE_FEW_POINTS;
	s0 = sse_with(pts, n, m, so, CATACAL_LENS_K1, 0.0, &cur);
	if (s0 < 0.0)
		return CATACAL_E_SOLVE;
	s1 = profile(pts, n, &cur, so, CATACAL_LENS_K1, CATACAL_LENS_PROBE_STEP,
	             CATACAL_LENS_PROBE_STEPS_NEG, CATACAL_LENS_PROBE_STEPS_POS, s0, &v1, &b1);
	s2 = profile(pts, n, &cur, so, CATACAL_LENS_K2, CATACAL_LENS_PROBE_STEP,
	             CATACAL_LENS_PROBE_STEPS_K2, CATACAL_LENS_PROBE_STEPS_K2, s0, &v2, &b2);
	out->tested = 1;
	/* the F-test of one coefficient, errors shared along lines and circles as in the fit
	   test: F nu / dof against F(1, nu); two coefficients tried: Bonferroni, 2 p */
	dof = 2 * n - nfit;
	nu = sources > 0 && sources < 2 * n ? sources - nfit : dof;
	if (nu < 1)
		nu = 1;
	out->df2 = nu;
	p1 = s1 > 0.0 ? catacal_validate_f_sf(fmax(0.0, (s0 - s1) / (s1 / dof) * nu / dof), 1, nu)
	              : 1.0;
	p2 = s2 > 0.0 ? catacal_validate_f_sf(fmax(0.0, (s0 - s2) / (s2 / dof) * nu / dof), 1, nu)
	              : 1.0;
	out->coef = p2 < p1 ? CATACAL_LENS_K2 : CATACAL_LENS_K1;
	out->value = p2 < p1 ? v2 : v1;
	out->k1 = v1;
	out->k2 = v2;
	sb = p2 < p1 ? s2 : s1;
	out->with_lens = p2 < p1 ? b2 : b1;
	out->rms0_px = sqrt(s0 / (2.0 * n));
	out->rms1_px = sqrt(sb / (2.0 * n));
	out->f_stat = sb > 0.0 ? fmax(0.0, (s0 - sb) / (sb / dof) * nu / dof) : 0.0;
	out->p_value = fmin(1.0, 2.0 * fmin(p1, p2));
	out->level = CATACAL_LENS_PROBE_LEVEL;
	out->suspected = out->p_value < out->level;
	/* what is at stake: the rays of the two explanations over the field */
	if (catacal_ray_error(&out->with_lens, &cur, 0.1 * out->with_lens.alpha, 0.0, 20, 72, &re) ==
	    CATACAL_OK) {
		out->ray_mean_deg = re.mean_deg;
		out->ray_max_deg = re.max_deg;
	}
	return CATACAL_OK;
}
