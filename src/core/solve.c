/*
 * Calibration, first steps (DESIGN.md 4; paper section 3.1): the checks every solver
 * shares, the centre from the radial lines, and psi, dx, dy.
 *
 * The paper's section 3.1 derives psi, dx, dy from pairs of points sharing a base point.
 * Its text defines T = P - P' where eqs. (11)-(15) need T = P' - P, Table 1's coefficient
 * C for dx lacks (uv' + u'v) T_y, eq. (18)'s "DD'" is DD'', and with a common base point
 * the X-terms cancel altogether; catacal_solve_psi_delta_triplets() implements the
 * corrected closed form. The paper then suggests averaging many triplets with robust
 * statistics; here that is the median and MAD rejection. The recommended solver is the
 * linear one (catacal_solve_psi_delta()): every point constrains psi, dx, dy through the
 * radial alignment of its pixel with its horizontal position, all at once.
 */
#include <string.h>

#include "catacal/rng.h"
#include "catacal/solve.h"

#include "angle.h"
#include "cmath.h"
#include "stats.h"

void catacal_solve_options_default(struct catacal_solve_options *o)
{
	o->min_sin = 0.05;
	o->triplets = 500;
	o->seed = 1;
	o->reject_mad = 3.0;
	o->lm_max_iter = 200;
	o->lm_ftol = 1e-14;
	o->lm_xtol = 1e-12;
	o->huber_px = 0.0;
	catacal_wall_none(&o->wall);
	o->fit_aspect = 0;
	o->fit_tilt = 0;
}

int catacal_solve_options_check(const struct catacal_solve_options *o)
{
	if (!o)
		return CATACAL_E_INVAL;
	if (!(o->min_sin >= 0.0 && o->min_sin < 1.0))
		return CATACAL_E_INVAL;
	if (o->triplets < 1 || o->triplets > CATACAL_SOLVE_MAX_TRIPLETS)
		return CATACAL_E_INVAL;
	if (!(o->reject_mad > 0.0) || !cc_isfinite(o->reject_mad))
		return CATACAL_E_INVAL;
	if (o->lm_max_iter < 1 || o->lm_max_iter > 10000)
		return CATACAL_E_INVAL;
	if (!(o->lm_ftol >= 0.0) || !cc_isfinite(o->lm_ftol) || !(o->lm_xtol >= 0.0) ||
	    !cc_isfinite(o->lm_xtol))
		return CATACAL_E_INVAL;
	if (!(o->huber_px >= 0.0) || !cc_isfinite(o->huber_px))
		return CATACAL_E_INVAL;
	if (catacal_wall_check(&o->wall) != CATACAL_OK)
		return CATACAL_E_INVAL;
	if ((o->fit_aspect != 0 && o->fit_aspect != 1) || (o->fit_tilt != 0 && o->fit_tilt != 1))
		return CATACAL_E_INVAL;
	return CATACAL_OK;
}

/* Per triplet: psi, dx, dy, and one scratch double for the medians. */
#define TRIPLET_DOUBLES 4

size_t catacal_solve_workspace_bytes(const struct catacal_solve_options *o)
{
	if (catacal_solve_options_check(o) != CATACAL_OK)
		return 0;
	return (size_t)o->triplets * TRIPLET_DOUBLES * sizeof(double);
}

int catacal_solve_check_points(const struct catacal_point *pts, int n, int *lines,
                               int *circles)
{
	/* bit sets of the indices seen: 256 + 64 bits on the stack */
	uint32_t lseen[CATACAL_PATTERN_MAX_VLINES / 32], cseen[CATACAL_PATTERN_MAX_HLINES / 32];
	int i, nl = 0, nc = 0;

	if (!pts || n < 0)
		return CATACAL_E_INVAL;
	if (n < CATACAL_SOLVE_MIN_POINTS)
		return CATACAL_E_SOLVE_FEW_POINTS;
	memset(lseen, 0, sizeof lseen);
	memset(cseen, 0, sizeof cseen);
	for (i = 0; i < n; i++) {
		const struct catacal_point *p = &pts[i];
		int l = p->line, c = p->circle;

		if (!cc_isfinite(p->pw[0]) || !cc_isfinite(p->pw[1]) || !cc_isfinite(p->pw[2]) ||
		    !cc_isfinite(p->px[0]) || !cc_isfinite(p->px[1]))
			return CATACAL_E_NONFINITE;
		if (l < 0 || l >= CATACAL_PATTERN_MAX_VLINES || c < 0 ||
		    c >= CATACAL_PATTERN_MAX_HLINES)
			return CATACAL_E_INVAL;
		if (!(lseen[l / 32] & (1u << (l % 32)))) {
			lseen[l / 32] |= 1u << (l % 32);
			nl++;
		}
		if (!(cseen[c / 32] & (1u << (c % 32)))) {
			cseen[c / 32] |= 1u << (c % 32);
			nc++;
		}
	}
	if (lines)
		*lines = nl;
	if (circles)
		*circles = nc;
	return nl < 3 ? CATACAL_E_SOLVE_FEW_LINES : CATACAL_OK;
}

/*
 * Centre: one total-least-squares line per vertical line (through the centroid of its
 * pixels, along the principal direction of their scatter), then the point minimising the
 * sum of squared distances to the lines. Looping over line indices and then over points
 * costs CATACAL_PATTERN_MAX_VLINES passes but needs no workspace; for the pattern sizes
 * the tools use (<= a few hundred points) that is microseconds.
 */
int catacal_solve_centre(const struct catacal_point *pts, int n, double centre[2])
{
	double a[4] = {0.0, 0.0, 0.0, 0.0}, b[2] = {0.0, 0.0}, det, tr;
	int rc, nl = 0, l, i, maxline = 0;

	rc = catacal_solve_check_points(pts, n, NULL, NULL);
	if (rc)
		return rc;
	for (i = 0; i < n; i++)
		if (pts[i].line > maxline)
			maxline = pts[i].line;
	for (l = 0; l <= maxline; l++) {
		double su = 0.0, sv = 0.0, suu = 0.0, suv = 0.0, svv = 0.0, mu, mv;
		double theta, nx, ny, d;
		int cnt = 0;

		for (i = 0; i < n; i++)
			if (pts[i].line == l) {
				su += pts[i].px[0];
				sv += pts[i].px[1];
				cnt++;
			}
		if (cnt < 2)
			continue;
		mu = su / cnt;
		mv = sv / cnt;
		for (i = 0; i < n; i++)
			if (pts[i].line == l) {
				double du = pts[i].px[0] - mu, dv = pts[i].px[1] - mv;

				suu += du * du;
				suv += du * dv;
				svv += dv * dv;
			}
		if (!(suu + svv > 1e-18))
			continue; /* all pixels of this line coincide: no direction */
		/* principal direction angle of the 2 x 2 scatter matrix */
		theta = 0.5 * atan2(2.0 * suv, suu - svv);
		nx = -sin(theta);
		ny = cos(theta);
		d = nx * mu + ny * mv;
		a[0] += nx * nx;
		a[1] += nx * ny;
		a[3] += ny * ny;
		b[0] += nx * d;
		b[1] += ny * d;
		nl++;
	}
	if (nl < 2)
		return CATACAL_E_SOLVE_DEGENERATE;
	det = a[0] * a[3] - a[1] * a[1];
	tr = a[0] + a[3];
	/* det / tr^2 = sin^2 of the spread of the normals (1/4 at best): refuse near-parallel */
	if (!(det > 1e-8 * tr * tr))
		return CATACAL_E_SOLVE_DEGENERATE;
	centre[0] = (a[3] * b[0] - a[1] * b[1]) / det;
	centre[1] = (a[0] * b[1] - a[1] * b[0]) / det;
	return CATACAL_OK;
}

/* RMS horizontal radius of the points: the world scale of the linear system. */
static double world_scale(const struct catacal_point *pts, int n)
{
	double s = 0.0;
	int i;

	for (i = 0; i < n; i++)
		s += pts[i].pw[0] * pts[i].pw[0] + pts[i].pw[1] * pts[i].pw[1];
	s = cc_sqrt(s / n);
	return s > 0.0 ? s : 1.0;
}

/* Count the points in front of F (lambda > 0) for psi (c, s) and (p, q) = Rz(-psi) Delta. */
static void vote(const struct catacal_point *pts, int n, const struct catacal_model *m,
                 double c, double s, double p, double q, int *pos, int *neg)
{
	int i;

	*pos = *neg = 0;
	for (i = 0; i < n; i++) {
		double mx = pts[i].px[0] - m->u0, my = (pts[i].px[1] - m->v0) / m->aspect;
		double X = pts[i].pw[0], Y = pts[i].pw[1];
		double xc = c * X + s * Y - p, yc = -s * X + c * Y - q, dot = xc * mx + yc * my;

		if (dot > 0.0)
			(*pos)++;
		else if (dot < 0.0)
			(*neg)++;
	}
}

/* Store psi, Delta = Rz(psi) (p, q), with (c, s) of unit norm. */
static void set_psi_delta(struct catacal_model *m, double c, double s, double p, double q)
{
	m->psi = catacal__wrap_pi(atan2(s, c));
	m->dx = c * p - s * q;
	m->dy = s * p + c * q;
}

/*
 * Linear solver. The rows are reduced on the fly by Givens rotations into a 4 x 4
 * upper-triangular R with R^T R = A^T A (so no N x 4 matrix is stored), and R is
 * diagonalised by one-sided Jacobi (Hestenes): its singular values are those of A, its
 * right singular vectors are accurate to eps * cond(A), not eps * cond(A)^2 as an
 * eigenvector of A^T A would be.
 */
int catacal_solve_psi_delta(const struct catacal_point *pts, int n, struct catacal_model *m,
                            struct catacal_psi_report *r)
{
	double R[4][4], V[4][4], sv[4], w[4], ws, norm, smax;
	int rc, i, j, k, nl, sweep, used = 0, imin, i2, pos, neg;

	rc = catacal_solve_check_points(pts, n, &nl, NULL);
	if (rc)
		return rc;
	if (!m)
		return CATACAL_E_INVAL;
	if (!cc_isfinite(m->u0) || !cc_isfinite(m->v0) || !cc_isfinite(m->aspect))
		return CATACAL_E_MODEL_NONFINITE;
	if (!(m->aspect > 0.0))
		return CATACAL_E_MODEL_ASPECT;
	ws = world_scale(pts, n);
	memset(R, 0, sizeof R);
	for (i = 0; i < n; i++) {
		double mx = pts[i].px[0] - m->u0, my = (pts[i].px[1] - m->v0) / m->aspect;
		double X = pts[i].pw[0] / ws, Y = pts[i].pw[1] / ws, mn = cc_sqrt(mx * mx + my * my);
		double row[4];

		if (!(mn > 1e-9))
			continue;
		mx /= mn;
		my /= mn;
		row[0] = X * my - Y * mx;
		row[1] = X * mx + Y * my;
		row[2] = -my;
		row[3] = mx;
		used++;
		for (j = 0; j < 4; j++) {
			double h, c, s;

			if (row[j] == 0.0)
				continue;
			h = cc_sqrt(R[j][j] * R[j][j] + row[j] * row[j]);
			c = R[j][j] / h;
			s = row[j] / h;
			R[j][j] = h;
			for (k = j + 1; k < 4; k++) {
				double t = R[j][k];

				R[j][k] = c * t + s * row[k];
				row[k] = -s * t + c * row[k];
			}
			row[j] = 0.0;
		}
	}
	if (used < 3)
		return CATACAL_E_SOLVE_DEGENERATE;

	/* one-sided Jacobi on the columns of R */
	memset(V, 0, sizeof V);
	for (i = 0; i < 4; i++)
		V[i][i] = 1.0;
	for (sweep = 0; sweep < 60; sweep++) {
		int rotated = 0;

		for (j = 0; j < 3; j++)
			for (k = j + 1; k < 4; k++) {
				double al = 0.0, be = 0.0, ga = 0.0, zeta, t, c, s;

				for (i = 0; i < 4; i++) {
					al += R[i][j] * R[i][j];
					be += R[i][k] * R[i][k];
					ga += R[i][j] * R[i][k];
				}
				if (!(cc_fabs(ga) > 1e-15 * cc_sqrt(al * be)))
					continue;
				rotated = 1;
				zeta = (be - al) / (2.0 * ga);
				t = (zeta >= 0.0 ? 1.0 : -1.0) / (cc_fabs(zeta) + cc_sqrt(1.0 + zeta * zeta));
				c = 1.0 / cc_sqrt(1.0 + t * t);
				s = c * t;
				for (i = 0; i < 4; i++) {
					double a = R[i][j], b = R[i][k];

					R[i][j] = c * a - s * b;
					R[i][k] = s * a + c * b;
					a = V[i][j];
					b = V[i][k];
					V[i][j] = c * a - s * b;
					V[i][k] = s * a + c * b;
				}
			}
		if (!rotated)
			break;
	}
	smax = 0.0;
	for (j = 0; j < 4; j++) {
		double s2 = 0.0;

		for (i = 0; i < 4; i++)
			s2 += R[i][j] * R[i][j];
		sv[j] = cc_sqrt(s2);
		if (sv[j] > smax)
			smax = sv[j];
	}
	imin = 0;
	for (j = 1; j < 4; j++)
		if (sv[j] < sv[imin])
			imin = j;
	i2 = imin == 0 ? 1 : 0;
	for (j = 0; j < 4; j++)
		if (j != imin && sv[j] < sv[i2])
			i2 = j;
	/* a second (near-)null direction: psi and Delta are not determined */
	if (!(sv[i2] > 1e-9 * smax))
		return CATACAL_E_SOLVE_DEGENERATE;
	for (i = 0; i < 4; i++)
		w[i] = V[i][imin];
	norm = cc_sqrt(w[0] * w[0] + w[1] * w[1]);
	if (!(norm > 1e-6))
		return CATACAL_E_SOLVE_DEGENERATE; /* the null vector has no rotation part */
	for (i = 0; i < 4; i++)
		w[i] /= norm;
	w[2] *= ws;
	w[3] *= ws;
	vote(pts, n, m, w[0], w[1], w[2], w[3], &pos, &neg);
	if (neg > pos) {
		/* psi + pi: the points were behind F; Delta does not change */
		for (i = 0; i < 4; i++)
			w[i] = -w[i];
		k = pos;
		pos = neg;
		neg = k;
	}
	set_psi_delta(m, w[0], w[1], w[2], w[3]);
	if (r) {
		memset(r, 0, sizeof *r);
		r->points = used;
		r->lines = nl;
		r->votes_positive = pos;
		r->votes_negative = neg;
		r->sv_ratio = sv[imin] / sv[i2];
	}
	return CATACAL_OK;
}

/* Median of x[0], x[stride], ... (copied into @p scratch, n doubles). */
static double median(const double *x, int stride, int n, double *scratch)
{
	int i;

	for (i = 0; i < n; i++)
		scratch[i] = x[i * stride];
	return catacal__median_d(scratch, n);
}

/* Unit, centred, square-pixel direction of a point's pixel; 0 if it is at the centre. */
static int pixel_dir(const struct catacal_model *m, const struct catacal_point *p, double d[2])
{
	double mx = p->px[0] - m->u0, my = (p->px[1] - m->v0) / m->aspect;
	double mn = cc_sqrt(mx * mx + my * my);

	if (!(mn > 1e-9))
		return 0;
	d[0] = mx / mn;
	d[1] = my / mn;
	return 1;
}

/*
 * One triplet (P, P', P''), base point P: psi and Delta, or 0 if degenerate. With unit
 * directions the lambdas are in mm (the distance of the point from the mirror axis).
 */
static int triplet(const struct catacal_model *m, const struct catacal_point *p0,
                   const struct catacal_point *p1, const struct catacal_point *p2,
                   double min_sin, double out[3])
{
	double d0[2], d1[2], d2[2], t1[2], t2[2], D1, D2, N11, N12, N21, N22, num, den, h;
	double c, s, l1, l2;

	if (!pixel_dir(m, p0, d0) || !pixel_dir(m, p1, d1) || !pixel_dir(m, p2, d2))
		return 0;
	D1 = d1[0] * d0[1] - d0[0] * d1[1];
	D2 = d2[0] * d0[1] - d0[0] * d2[1];
	/* both pairs must be well apart (|D| ~ 0: lambda undefined); P' and P'' lie on two
	 * different vertical lines, so their equations differ even when opposite */
	if (cc_fabs(D1) < min_sin || cc_fabs(D2) < min_sin)
		return 0;
	t1[0] = p1->pw[0] - p0->pw[0]; /* T = P' - P (the paper prints P - P') */
	t1[1] = p1->pw[1] - p0->pw[1];
	t2[0] = p2->pw[0] - p0->pw[0];
	t2[1] = p2->pw[1] - p0->pw[1];
	N11 = d1[1] * t1[0] - d1[0] * t1[1];
	N12 = d1[0] * t1[0] + d1[1] * t1[1];
	N21 = d2[1] * t2[0] - d2[0] * t2[1];
	N22 = d2[0] * t2[0] + d2[1] * t2[1];
	num = D1 * N21 - D2 * N11;
	den = D2 * N12 - D1 * N22;
	h = cc_sqrt(num * num + den * den);
	if (!(h > 1e-12 * (cc_sqrt(t1[0] * t1[0] + t1[1] * t1[1]) +
	                   cc_sqrt(t2[0] * t2[0] + t2[1] * t2[1]))))
		return 0;
	c = den / h;
	s = num / h;
	l1 = (c * N11 + s * N12) / D1;
	if (l1 < 0.0) {
		c = -c;
		s = -s;
		l1 = -l1;
	}
	l2 = (c * N21 + s * N22) / D2;
	if (!(l1 > 0.0) || !(l2 > 0.0))
		return 0;
	out[0] = atan2(s, c);
	/* Delta = P - lambda Rz(psi) m */
	out[1] = p0->pw[0] - l1 * (c * d0[0] - s * d0[1]);
	out[2] = p0->pw[1] - l1 * (s * d0[0] + c * d0[1]);
	return 1;
}

int catacal_solve_psi_delta_triplets(const struct catacal_point *pts, int n,
                                     struct catacal_model *m,
                                     const struct catacal_solve_options *o, void *ws,
                                     size_t ws_bytes, struct catacal_psi_report *r)
{
	struct catacal_rng rng;
	double *est, *scratch, med[3], sd[3], sum[3] = {0.0, 0.0, 0.0}, ref = 0.0, c, s;
	int rc, nl, t, good = 0, degenerate = 0, kept = 0, i, pos, neg;

	rc = catacal_solve_check_points(pts, n, &nl, NULL);
	if (rc)
		return rc;
	rc = catacal_solve_options_check(o);
	if (rc)
		return rc;
	if (!m)
		return CATACAL_E_INVAL;
	if (!cc_isfinite(m->u0) || !cc_isfinite(m->v0) || !cc_isfinite(m->aspect))
		return CATACAL_E_MODEL_NONFINITE;
	if (!(m->aspect > 0.0))
		return CATACAL_E_MODEL_ASPECT;
	if (!ws || ws_bytes < catacal_solve_workspace_bytes(o))
		return CATACAL_E_BUFFER;
	est = (double *)ws;
	scratch = est + 3 * o->triplets;

	catacal_rng_seed(&rng, o->seed);
	for (t = 0; t < o->triplets; t++) {
		int a = (int)catacal_rng_below(&rng, (uint32_t)n), b, cc, tries;

		/* P' and P'' on two other vertical lines (there are at least 3) */
		for (tries = 0, b = a; tries < 64 && pts[b].line == pts[a].line; tries++)
			b = (int)catacal_rng_below(&rng, (uint32_t)n);
		for (tries = 0, cc = a;
		     tries < 64 && (pts[cc].line == pts[a].line || pts[cc].line == pts[b].line);
		     tries++)
			cc = (int)catacal_rng_below(&rng, (uint32_t)n);
		if (pts[b].line == pts[a].line || pts[cc].line == pts[a].line ||
		    pts[cc].line == pts[b].line ||
		    !triplet(m, &pts[a], &pts[b], &pts[cc], o->min_sin, est + 3 * good)) {
			degenerate++;
			continue;
		}
		/* psi relative to the first estimate, so that the statistics do not see the cut */
		if (good == 0)
			ref = est[0];
		est[3 * good] = catacal__wrap_pi(est[3 * good] - ref);
		good++;
	}
	if (good == 0)
		return CATACAL_E_SOLVE_DEGENERATE;

	for (i = 0; i < 3; i++) {
		med[i] = median(est + i, 3, good, scratch);
		sd[i] = catacal__mad_d(est + i, 3, good, med[i], scratch);
	}
	for (t = 0; t < good; t++) {
		int ok = 1;

		for (i = 0; i < 3; i++)
			if (cc_fabs(est[3 * t + i] - med[i]) > o->reject_mad * sd[i])
				ok = 0;
		if (!ok)
			continue;
		for (i = 0; i < 3; i++)
			sum[i] += est[3 * t + i];
		kept++;
	}
	if (kept == 0) {
		/* every estimate is an outlier in some coordinate: fall back to the medians */
		for (i = 0; i < 3; i++)
			sum[i] = med[i];
	} else {
		for (i = 0; i < 3; i++)
			sum[i] /= kept;
	}
	m->psi = catacal__wrap_pi(sum[0] + ref);
	m->dx = sum[1];
	m->dy = sum[2];
	c = cos(m->psi);
	s = sin(m->psi);
	vote(pts, n, m, c, s, c * m->dx + s * m->dy, -s * m->dx + c * m->dy, &pos, &neg);
	if (r) {
		memset(r, 0, sizeof *r);
		r->points = n;
		r->lines = nl;
		r->votes_positive = pos;
		r->votes_negative = neg;
		r->triplets_drawn = o->triplets;
		r->triplets_degenerate = degenerate;
		r->triplets_rejected = good - kept;
		r->triplets_used = kept;
	}
	return CATACAL_OK;
}
