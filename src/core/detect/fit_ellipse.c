/*
 * Robust ellipse fit (algebraic start, geometric Levenberg-Marquardt refinement with
 * Hinich-Talwar rejection and an optional roundness prior), and a line x ellipse.
 */
#include "internal.h"
#include "../linalg.h"

/* ---- robust ellipse fit ------------------------------------------------------------- */

/*
 * Work in normalised coordinates x' = (x - m) / s (m = mean of the points, s = their RMS
 * distance to it) so that the normal equations are well conditioned. An ellipse is
 * (x - c)^T M (x - c) = 1; its parameters here are p = (c_x, c_y, M11, M12, M22).
 *
 * Geometric distance: with y = x - c, q = y^T M y, z = M y,
 *     d = (q - sqrt(q)) / |z|
 * which is exactly |y| - r for a circle of radius r and agrees with the orthogonal distance
 * to first order in the eccentricity and in d (for the near-circles the pattern makes, far
 * below 0.001 px).
 */
struct ell {
	double c[2];
	double m[3];
};

static int ell_distance(const struct ell *e, double x, double y, double *d, double jac[5])
{
	double y1 = x - e->c[0], y2 = y - e->c[1];
	double z1 = e->m[0] * y1 + e->m[1] * y2, z2 = e->m[1] * y1 + e->m[2] * y2;
	double q = y1 * z1 + y2 * z2, g = cc_sqrt(z1 * z1 + z2 * z2), sq;

	if (!(q > 1e-12) || !(g > 1e-12))
		return -1;
	sq = cc_sqrt(q);
	*d = (q - sq) / g;
	if (jac) {
		double ddq = (1.0 - 0.5 / sq) / g, ddg = -(q - sq) / (g * g);
		/* dq/dp and dg/dp */
		double dq[5], dg[5];
		int k;

		dq[0] = -2.0 * z1;
		dq[1] = -2.0 * z2;
		dq[2] = y1 * y1;
		dq[3] = 2.0 * y1 * y2;
		dq[4] = y2 * y2;
		dg[0] = -(z1 * e->m[0] + z2 * e->m[1]) / g;
		dg[1] = -(z1 * e->m[1] + z2 * e->m[2]) / g;
		dg[2] = z1 * y1 / g;
		dg[3] = (z1 * y2 + z2 * y1) / g;
		dg[4] = z2 * y2 / g;
		for (k = 0; k < 5; k++)
			jac[k] = ddq * dq[k] + ddg * dg[k];
	}
	return 0;
}

static int ell_valid(const struct ell *e)
{
	return cc_isfinite(e->c[0]) && cc_isfinite(e->c[1]) && e->m[0] > 0.0 && e->m[2] > 0.0 &&
	       e->m[0] * e->m[2] - e->m[1] * e->m[1] > 0.0;
}

/* Algebraic fit: A x^2 + B xy + C y^2 + D x + E y + F = 0 with A + C = 1. */
static int ell_algebraic(const float *xy, int n, const uint8_t *keep, double mx, double my,
                         double s, struct ell *e)
{
	double ata[25] = {0}, atb[5] = {0}, row[5];
	double a, b, c, d, f, det, qc;
	int i, cnt = 0;

	for (i = 0; i < n; i++) {
		double x, y;

		if (keep && !keep[i])
			continue;
		x = (xy[2 * i] - mx) / s;
		y = (xy[2 * i + 1] - my) / s;
		row[0] = y * y - x * x;
		row[1] = x * y;
		row[2] = x;
		row[3] = y;
		row[4] = 1.0;
		catacal__la_accumulate(ata, atb, row, -x * x, 1.0, 5);
		cnt++;
	}
	if (cnt < 6 || catacal__la_cholesky(ata, 5))
		return -1;
	catacal__la_cholesky_solve(ata, 5, atb);
	c = atb[0];
	b = atb[1];
	a = 1.0 - c;
	d = atb[2];
	f = atb[4];
	det = a * c - 0.25 * b * b;
	if (!(det > 0.0))
		return -1; /* not an ellipse */
	/* centre: -0.5 A2^-1 (D, E) */
	e->c[0] = -0.5 * (c * d - 0.5 * b * atb[3]) / det;
	e->c[1] = -0.5 * (a * atb[3] - 0.5 * b * d) / det;
	qc = f + 0.5 * (d * e->c[0] + atb[3] * e->c[1]);
	if (a < 0.0) { /* make A2 positive definite */
		a = -a;
		b = -b;
		c = -c;
		qc = -qc;
	}
	if (!(qc < 0.0))
		return -1;
	e->m[0] = a / -qc;
	e->m[1] = 0.5 * b / -qc;
	e->m[2] = c / -qc;
	return ell_valid(e) ? 0 : -1;
}

/* The roundness prior: two pseudo-residuals w (M11 - M22) and w 2 M12, w = sigma /
 * (roundness * mean0); wp = 0 for none. */
struct prior {
	double wp;
};

static double prior_cost(const struct ell *e, const struct prior *pr)
{
	double a = pr->wp * (e->m[0] - e->m[2]), b = pr->wp * 2.0 * e->m[1];

	return a * a + b * b;
}

/* Sum of squared geometric distances over the kept points (+ the prior); -1 if undefined. */
static double ell_cost(const struct ell *e, const float *xy, int n, const uint8_t *keep, double mx,
                       double my, double s, const struct prior *pr)
{
	double ss = prior_cost(e, pr), d;
	int i;

	for (i = 0; i < n; i++) {
		if (!keep[i])
			continue;
		if (ell_distance(e, (xy[2 * i] - mx) / s, (xy[2 * i + 1] - my) / s, &d, NULL))
			return -1.0;
		ss += d * d;
	}
	return ss;
}

/* Levenberg-Marquardt on the geometric distances of the kept points. */
static int ell_geometric(struct ell *e, const float *xy, int n, const uint8_t *keep, double mx,
                         double my, double s, const struct prior *pr)
{
	double lambda = 1e-3, cost = ell_cost(e, xy, n, keep, mx, my, s, pr);
	int it;

	if (cost < 0.0)
		return -1;
	for (it = 0; it < 40; it++) {
		double ata[25] = {0}, atb[5] = {0}, jac[5], d, a2[25], step[5], nc = -1.0;
		struct ell t = *e;
		int i, k, tries;

		for (i = 0; i < n; i++) {
			if (!keep[i])
				continue;
			if (ell_distance(e, (xy[2 * i] - mx) / s, (xy[2 * i + 1] - my) / s, &d, jac))
				return -1;
			catacal__la_accumulate(ata, atb, jac, -d, 1.0, 5);
		}
		if (pr->wp > 0.0) {
			double row[5] = {0.0, 0.0, pr->wp, 0.0, -pr->wp};

			catacal__la_accumulate(ata, atb, row, -pr->wp * (e->m[0] - e->m[2]), 1.0, 5);
			row[2] = row[4] = 0.0;
			row[3] = 2.0 * pr->wp;
			catacal__la_accumulate(ata, atb, row, -pr->wp * 2.0 * e->m[1], 1.0, 5);
		}
		for (tries = 0; tries < 12; tries++) {
			for (k = 0; k < 25; k++)
				a2[k] = ata[k];
			for (k = 0; k < 5; k++) {
				a2[k * 6] += lambda * (ata[k * 6] > 1e-30 ? ata[k * 6] : 1e-30);
				step[k] = atb[k];
			}
			if (catacal__la_cholesky(a2, 5)) {
				lambda *= 10.0;
				continue;
			}
			catacal__la_cholesky_solve(a2, 5, step);
			t.c[0] = e->c[0] + step[0];
			t.c[1] = e->c[1] + step[1];
			t.m[0] = e->m[0] + step[2];
			t.m[1] = e->m[1] + step[3];
			t.m[2] = e->m[2] + step[4];
			nc = ell_valid(&t) ? ell_cost(&t, xy, n, keep, mx, my, s, pr) : -1.0;
			if (nc >= 0.0 && nc <= cost)
				break;
			lambda *= 10.0;
		}
		if (tries == 12)
			break; /* no decrease possible: at the minimum to rounding */
		*e = t;
		lambda = lambda * 0.1 > 1e-9 ? lambda * 0.1 : 1e-9;
		if (cost - nc <= 1e-10 * cost + 1e-30) {
			cost = nc;
			break;
		}
		cost = nc;
	}
	return 0;
}

int catacal_detect_fit_ellipse(const float *xy, int n, const struct catacal_detect_ellipse *init,
                               double cutoff, double roundness, float *scratch,
                               struct catacal_detect_ellipse *out, uint8_t *keep)
{
	double mx = 0.0, my = 0.0, s = 0.0, ss = 0.0, l1, l2, tr, det, disc, d;
	struct prior pr = {0.0};
	struct ell e;
	int i, it, cnt;

	if (!xy || !scratch || !out || !keep || n < 0 || !(cutoff > 0.0) || !(roundness >= 0.0) ||
	    !cc_isfinite(roundness))
		return CATACAL_E_INVAL;
	if (n < 6)
		return CATACAL_E_DETECT_ELLIPSE_FIT;
	for (i = 0; i < n; i++) {
		mx += xy[2 * i];
		my += xy[2 * i + 1];
	}
	mx /= n;
	my /= n;
	for (i = 0; i < n; i++) {
		double dx = xy[2 * i] - mx, dy = xy[2 * i + 1] - my;

		s += dx * dx + dy * dy;
	}
	s = cc_sqrt(s / n);
	if (!(s > 1e-6))
		return CATACAL_E_DETECT_ELLIPSE_FIT;

	if (init) {
		e.c[0] = (init->centre[0] - mx) / s;
		e.c[1] = (init->centre[1] - my) / s;
		e.m[0] = init->m[0] * s * s;
		e.m[1] = init->m[1] * s * s;
		e.m[2] = init->m[2] * s * s;
		if (!ell_valid(&e))
			return CATACAL_E_INVAL;
	} else if (ell_algebraic(xy, n, NULL, mx, my, s, &e)) {
		return CATACAL_E_DETECT_ELLIPSE_FIT;
	}

	for (i = 0; i < n; i++)
		keep[i] = 2;
	for (it = 0; it < 20; it++) {
		double sc;
		int changed = 0;

		for (i = 0; i < n; i++) {
			if (ell_distance(&e, (xy[2 * i] - mx) / s, (xy[2 * i + 1] - my) / s, &d, NULL))
				d = 1e30;
			scratch[i] = (float)cc_fabs(d);
		}
		sc = 1.4826 * catacal__detect_median(scratch, n);
		if (sc < 0.01 / s)
			sc = 0.01 / s;
		cnt = 0;
		for (i = 0; i < n; i++) {
			uint8_t k;

			if (ell_distance(&e, (xy[2 * i] - mx) / s, (xy[2 * i + 1] - my) / s, &d, NULL))
				d = 1e30;
			k = cc_fabs(d) <= cutoff * sc;
			changed |= k != keep[i];
			keep[i] = k;
			cnt += k;
		}
		if (cnt < 6)
			return CATACAL_E_DETECT_ELLIPSE_FIT;
		if (!changed)
			break;
		if (roundness > 0.0) /* the prior at the data's robust scale */
			pr.wp = sc / (roundness * 0.5 * (e.m[0] + e.m[2]));
		if (ell_geometric(&e, xy, n, keep, mx, my, s, &pr) || !ell_valid(&e))
			return CATACAL_E_DETECT_ELLIPSE_FIT;
	}

	cnt = 0;
	for (i = 0; i < n; i++)
		if (keep[i]) {
			if (ell_distance(&e, (xy[2 * i] - mx) / s, (xy[2 * i + 1] - my) / s, &d, NULL))
				return CATACAL_E_DETECT_ELLIPSE_FIT;
			ss += d * d;
			cnt++;
		}
	out->centre[0] = mx + s * e.c[0];
	out->centre[1] = my + s * e.c[1];
	out->m[0] = e.m[0] / (s * s);
	out->m[1] = e.m[1] / (s * s);
	out->m[2] = e.m[2] / (s * s);
	/* axes: eigenvalues l1 <= l2 of M give a = 1/sqrt(l1), b = 1/sqrt(l2) */
	tr = out->m[0] + out->m[2];
	det = out->m[0] * out->m[2] - out->m[1] * out->m[1];
	disc = cc_sqrt(0.25 * tr * tr - det > 0.0 ? 0.25 * tr * tr - det : 0.0);
	l1 = 0.5 * tr - disc;
	l2 = 0.5 * tr + disc;
	if (!(l1 > 0.0))
		return CATACAL_E_DETECT_ELLIPSE_FIT;
	out->a = 1.0 / cc_sqrt(l1);
	out->b = 1.0 / cc_sqrt(l2);
	/* eigenvector of l1: (m12, l1 - m11) or (l1 - m22, m12) */
	out->angle = atan2(l1 - out->m[0], out->m[1]);
	if (cc_fabs(out->m[1]) < 1e-300 && cc_fabs(l1 - out->m[0]) < 1e-300)
		out->angle = out->m[0] <= out->m[2] ? 0.0 : 0.5 * CC_PI;
	if (out->angle < 0.0)
		out->angle += CC_PI;
	if (out->angle >= CC_PI)
		out->angle -= CC_PI;
	out->rms_px = s * cc_sqrt(ss / cnt);
	out->inliers = cnt;
	if (!cc_isfinite(out->rms_px) || !cc_isfinite(out->a))
		return CATACAL_E_DETECT_ELLIPSE_FIT;
	return CATACAL_OK;
}

/* ---- line x ellipse ----------------------------------------------------------------- */

int catacal_detect_intersect_line_ellipse(const struct catacal_detect_line *l,
                                          const struct catacal_detect_ellipse *e,
                                          const double from[2], double px[2])
{
	double p1, p2, d1, d2, md1, md2, a, b, c, disc, t1, t2, t;

	if (!l || !e || !from || !px)
		return CATACAL_E_INVAL;
	/* points x = from' + t dir, from' = the foot of `from` on the line */
	d1 = l->dir[0];
	d2 = l->dir[1];
	t = (from[0] - l->point[0]) * d1 + (from[1] - l->point[1]) * d2;
	p1 = l->point[0] + t * d1 - e->centre[0];
	p2 = l->point[1] + t * d2 - e->centre[1];
	md1 = e->m[0] * d1 + e->m[1] * d2;
	md2 = e->m[1] * d1 + e->m[2] * d2;
	a = d1 * md1 + d2 * md2;
	b = 2.0 * (p1 * md1 + p2 * md2);
	c = p1 * (e->m[0] * p1 + e->m[1] * p2) + p2 * (e->m[1] * p1 + e->m[2] * p2) - 1.0;
	disc = b * b - 4.0 * a * c;
	if (!(a > 0.0) || !(disc >= 0.0) || !cc_isfinite(disc))
		return CATACAL_E_DETECT_INTERSECT;
	disc = cc_sqrt(disc);
	/* the stable pair of roots */
	{
		double qq = -0.5 * (b + (b >= 0.0 ? disc : -disc));

		t1 = qq / a;
		t2 = qq != 0.0 ? c / qq : -t1;
	}
	if (t1 < t2) {
		double tmp = t1;

		t1 = t2;
		t2 = tmp;
	}
	if (!(t1 > 0.0))
		return CATACAL_E_DETECT_INTERSECT;
	px[0] = e->centre[0] + p1 + t1 * d1;
	px[1] = e->centre[1] + p2 + t1 * d2;
	return CATACAL_OK;
}

void catacal__detect_ellipse_axes(struct catacal_detect_ellipse *e)
{
	double tr = e->m[0] + e->m[2], det = e->m[0] * e->m[2] - e->m[1] * e->m[1], disc, l1, l2;

	disc = 0.25 * tr * tr - det;
	disc = cc_sqrt(disc > 0.0 ? disc : 0.0);
	l1 = 0.5 * tr - disc;
	l2 = 0.5 * tr + disc;
	e->a = l1 > 0.0 ? 1.0 / cc_sqrt(l1) : 0.0;
	e->b = l2 > 0.0 ? 1.0 / cc_sqrt(l2) : 0.0;
	e->angle = cc_fabs(e->m[1]) < 1e-300 && cc_fabs(l1 - e->m[0]) < 1e-300
	                   ? (e->m[0] <= e->m[2] ? 0.0 : 0.5 * CC_PI)
	                   : atan2(l1 - e->m[0], e->m[1]);
	if (e->angle < 0.0)
		e->angle += CC_PI;
	if (e->angle >= CC_PI)
		e->angle -= CC_PI;
}

double catacal__detect_ray_to_ellipse(const struct catacal_detect_ellipse *e, double cx,
                                      double cy, double ux, double uy)
{
	struct catacal_detect_line l;
	double from[2] = {cx, cy}, px[2];

	l.point[0] = cx;
	l.point[1] = cy;
	l.dir[0] = ux;
	l.dir[1] = uy;
	if (catacal_detect_intersect_line_ellipse(&l, e, from, px))
		return -1.0;
	return cc_sqrt((px[0] - cx) * (px[0] - cx) + (px[1] - cy) * (px[1] - cy));
}
