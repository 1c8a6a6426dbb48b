/*
 * The glass wall between the mirror and the print (catacal/pattern.h): where a refracted
 * path from the mirror focus F to a point P of the print crosses the wall's inner face,
 * with its Jacobians, the forward trace the renderer uses, and the projection of pattern
 * points through the wall.
 *
 * The print touches the outer face of a glass tube, so a ray from F crosses air, refracts
 * once at the inner face (radius r = R - t) and goes straight through the glass to the
 * print at radius R. What is solved, exactly and in 3-D: the crossing Q(phi, z) =
 * (r cos phi, r sin phi, z) of the inner cylinder that makes the optical path
 * L = |Q - F| + n |P - Q| stationary (Fermat; equivalent to Snell's law with the cylinder's
 * normal at Q). F is off the axis by |Delta_xy|, so the path is not in a plane through the
 * axis and the azimuth of Q is an unknown too: a 2-D Newton iteration, not a 1-D one. L is
 * a minimum there (the second variation of both terms is positive on the thin wall), so
 * each Newton step is damped by backtracking on L, which keeps steep rays (beyond about
 * -60 degrees, where the straight-segment start is far from Q) converging.
 */
#include "catacal/pattern.h"

#include "cmath.h"

#define REFRACT_MAX_ITER 60

void catacal_wall_none(struct catacal_wall *w)
{
	w->radius_mm = 1.0;
	w->thickness_mm = 0.0;
	w->index = 1.5;
}

int catacal_wall_check(const struct catacal_wall *w)
{
	if (!w)
		return CATACAL_E_INVAL;
	if (!cc_isfinite(w->radius_mm) || !cc_isfinite(w->thickness_mm) || !cc_isfinite(w->index))
		return CATACAL_E_WALL;
	if (w->thickness_mm == 0.0)
		return CATACAL_OK; /* no wall, whatever the rest says (a zeroed struct is "none") */
	if (!(w->radius_mm > 0.0) || !(w->thickness_mm >= 0.0) ||
	    !(w->thickness_mm < w->radius_mm) || !(w->index >= 1.0) || !(w->index <= 4.0))
		return CATACAL_E_WALL;
	return CATACAL_OK;
}

/* One point Q(phi, z) of the inner face and what the Newton iteration needs there. */
struct path {
	double q[3];     /* Q */
	double qs[2][3]; /* dQ/dphi, dQ/dz */
	double ea[3];    /* (Q - F) / |Q - F| */
	double eb[3];    /* (P - Q) / |P - Q| */
	double da, db;   /* |Q - F|, |P - Q| */
	double len;      /* optical path L */
	double g[2];     /* dL/d(phi, z) */
	double h[3];     /* Hessian: h00, h01, h11 */
};

static double dot3(const double a[3], const double b[3])
{
	return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

static int path_eval(double r, double n, const double f[3], const double p[3], double phi,
                     double z, int hessian, struct path *o)
{
	const double c = cos(phi), s = sin(phi);
	double a[3], b[3], t[3];
	int i;

	o->q[0] = r * c;
	o->q[1] = r * s;
	o->q[2] = z;
	o->qs[0][0] = -r * s;
	o->qs[0][1] = r * c;
	o->qs[0][2] = 0.0;
	o->qs[1][0] = 0.0;
	o->qs[1][1] = 0.0;
	o->qs[1][2] = 1.0;
	for (i = 0; i < 3; i++) {
		a[i] = o->q[i] - f[i];
		b[i] = p[i] - o->q[i];
	}
	o->da = cc_sqrt(dot3(a, a));
	o->db = cc_sqrt(dot3(b, b));
	if (!(o->da > 0.0) || !(o->db > 0.0) || !cc_isfinite(o->da) || !cc_isfinite(o->db))
		return -1;
	for (i = 0; i < 3; i++) {
		o->ea[i] = a[i] / o->da;
		o->eb[i] = b[i] / o->db;
		t[i] = o->ea[i] - n * o->eb[i];
	}
	o->len = o->da + n * o->db;
	o->g[0] = dot3(t, o->qs[0]);
	o->g[1] = dot3(t, o->qs[1]);
	if (hessian) {
		const double a0 = dot3(o->ea, o->qs[0]), a1 = dot3(o->ea, o->qs[1]);
		const double b0 = dot3(o->eb, o->qs[0]), b1 = dot3(o->eb, o->qs[1]);
		/* d2Q/dphi2 = (-r cos phi, -r sin phi, 0); the other second derivatives vanish */
		const double qpp[3] = {-r * c, -r * s, 0.0};

		o->h[0] = (r * r - a0 * a0) / o->da + n * (r * r - b0 * b0) / o->db + dot3(t, qpp);
		o->h[1] = -a0 * a1 / o->da - n * b0 * b1 / o->db;
		o->h[2] = (1.0 - a1 * a1) / o->da + n * (1.0 - b1 * b1) / o->db;
	}
	return 0;
}

/* |(f_xy) + t (d_xy)| = r with t > 0, for f strictly inside: the outgoing root. */
static double cylinder_exit(const double f[3], const double d[3], double r)
{
	const double a = d[0] * d[0] + d[1] * d[1];
	const double b = 2.0 * (f[0] * d[0] + f[1] * d[1]);
	const double c = f[0] * f[0] + f[1] * f[1] - r * r;
	const double disc = b * b - 4.0 * a * c;
	const double sq = cc_sqrt(disc > 0.0 ? disc : 0.0);

	/* c < 0: the roots have opposite signs; the positive one without cancellation */
	return b >= 0.0 ? -2.0 * c / (b + sq) : (sq - b) / (2.0 * a);
}

static void zero(double *v, int n)
{
	int i;

	if (v)
		for (i = 0; i < n; i++)
			v[i] = 0.0;
}

int catacal_wall_refract(const struct catacal_wall *w, const double f[3], const double p[3],
                         double q[3], double dq_df[9], double dq_dp[9])
{
	struct path pa, pt;
	double r, n, phi, z, d[3], t, det, ds[2][3];
	int rc, i, j, it, done = 0;

	zero(q, 3);
	zero(dq_df, 9);
	zero(dq_dp, 9);
	rc = catacal_wall_check(w);
	if (rc)
		return rc;
	if (!f || !p || !q)
		return CATACAL_E_INVAL;
	if (!cc_isfinite(f[0]) || !cc_isfinite(f[1]) || !cc_isfinite(f[2]) ||
	    !cc_isfinite(p[0]) || !cc_isfinite(p[1]) || !cc_isfinite(p[2]))
		return CATACAL_E_POINT_NONFINITE;
	r = w->radius_mm - w->thickness_mm;
	n = w->index;
	if (!(f[0] * f[0] + f[1] * f[1] < r * r) || !(p[0] * p[0] + p[1] * p[1] > r * r))
		return CATACAL_E_WALL_INSIDE;
	if (w->thickness_mm == 0.0) {
		for (i = 0; i < 3; i++)
			q[i] = p[i];
		if (dq_dp)
			dq_dp[0] = dq_dp[4] = dq_dp[8] = 1.0;
		return CATACAL_OK;
	}

	/* start: where the straight segment F P crosses the inner face */
	for (i = 0; i < 3; i++)
		d[i] = p[i] - f[i];
	t = cylinder_exit(f, d, r);
	phi = atan2(f[1] + t * d[1], f[0] + t * d[0]);
	z = f[2] + t * d[2];

	if (path_eval(r, n, f, p, phi, z, 1, &pa))
		return CATACAL_E_WALL_NO_PATH;
	for (it = 0; it < REFRACT_MAX_ITER; it++) {
		double step[2], gd, lam = 1.0;
		int k;

		/* gradient in the metric of arc length (r phi) and z: dimensionless */
		if (cc_fabs(pa.g[0]) / r + cc_fabs(pa.g[1]) < 1e-13) {
			done = 1;
			break;
		}
		det = pa.h[0] * pa.h[2] - pa.h[1] * pa.h[1];
		if (pa.h[0] > 0.0 && det > 0.0) {
			step[0] = -(pa.h[2] * pa.g[0] - pa.h[1] * pa.g[1]) / det;
			step[1] = -(pa.h[0] * pa.g[1] - pa.h[1] * pa.g[0]) / det;
		} else {
			/* not convex here: steepest descent, one wall thickness per unit gradient */
			step[0] = -pa.g[0] / (r * r) * w->thickness_mm;
			step[1] = -pa.g[1] * w->thickness_mm;
		}
		gd = pa.g[0] * step[0] + pa.g[1] * step[1];
		/* backtracking on L; the accepted point's derivatives serve the next step */
		for (k = 0; k < 60; k++) {
			if (path_eval(r, n, f, p, phi + lam * step[0], z + lam * step[1], 1, &pt) == 0 &&
			    pt.len <= pa.len + 1e-4 * lam * gd + 4e-16 * pa.len)
				break;
			lam *= 0.5;
		}
		if (k == 60)
			break; /* no decrease along a descent direction: round-off level */
		phi += lam * step[0];
		z += lam * step[1];
		pa = pt;
		if (cc_fabs(r * lam * step[0]) + cc_fabs(lam * step[1]) <
		    1e-15 * (w->radius_mm + cc_fabs(z))) {
			/* the step is below round-off: converged if the gradient is small */
			done = cc_fabs(pa.g[0]) / r + cc_fabs(pa.g[1]) < 1e-10;
			break;
		}
	}
	if (!done && !(cc_fabs(pa.g[0]) / r + cc_fabs(pa.g[1]) < 1e-10))
		return CATACAL_E_WALL_NO_PATH;
	det = pa.h[0] * pa.h[2] - pa.h[1] * pa.h[1];
	if (!(pa.h[0] > 0.0) || !(det > 0.0))
		return CATACAL_E_WALL_NO_PATH; /* not a minimum: no well-defined path */
	for (i = 0; i < 3; i++)
		q[i] = pa.q[i];
	if (!dq_df && !dq_dp)
		return CATACAL_OK;

	/*
	 * Implicit function: d(phi, z)/d theta = -H^-1 d g / d theta, with
	 * d g_i / d F = -(qs_i - ea (ea . qs_i)) / da and
	 * d g_i / d P = -n (qs_i - eb (eb . qs_i)) / db; then dQ/d theta = [qs_0 qs_1] ds.
	 */
	for (j = 0; j < 2; j++) {
		double *out = j == 0 ? dq_df : dq_dp;
		const double *e = j == 0 ? pa.ea : pa.eb;
		const double sc = j == 0 ? 1.0 / pa.da : n / pa.db;
		double dg[2][3];
		int k;

		if (!out)
			continue;
		for (i = 0; i < 2; i++) {
			const double eq = dot3(e, pa.qs[i]);

			for (k = 0; k < 3; k++)
				dg[i][k] = -(pa.qs[i][k] - e[k] * eq) * sc;
		}
		for (k = 0; k < 3; k++) {
			ds[0][k] = -(pa.h[2] * dg[0][k] - pa.h[1] * dg[1][k]) / det;
			ds[1][k] = -(pa.h[0] * dg[1][k] - pa.h[1] * dg[0][k]) / det;
		}
		for (i = 0; i < 3; i++)
			for (k = 0; k < 3; k++)
				out[3 * i + k] = pa.qs[0][i] * ds[0][k] + pa.qs[1][i] * ds[1][k];
	}
	return CATACAL_OK;
}

int catacal_wall_trace(const struct catacal_wall *w, const double f[3], const double d[3],
                       double p[3])
{
	double r, dn, e[3], q[3], nrm[3], c1, eta, c2, tdir[3], t, hor;
	int rc, i;

	zero(p, 3);
	rc = catacal_wall_check(w);
	if (rc)
		return rc;
	if (!f || !d || !p)
		return CATACAL_E_INVAL;
	if (!cc_isfinite(f[0]) || !cc_isfinite(f[1]) || !cc_isfinite(f[2]) ||
	    !cc_isfinite(d[0]) || !cc_isfinite(d[1]) || !cc_isfinite(d[2]))
		return CATACAL_E_POINT_NONFINITE;
	r = w->radius_mm - w->thickness_mm;
	if (!(f[0] * f[0] + f[1] * f[1] < r * r))
		return CATACAL_E_WALL_INSIDE;
	dn = cc_sqrt(dot3(d, d));
	hor = cc_sqrt(d[0] * d[0] + d[1] * d[1]);
	if (!(dn > 0.0) || !(hor > 1e-12 * dn))
		return CATACAL_E_WALL_NO_PATH;
	for (i = 0; i < 3; i++)
		e[i] = d[i] / dn;
	t = cylinder_exit(f, e, r);
	for (i = 0; i < 3; i++)
		q[i] = f[i] + t * e[i];
	if (w->thickness_mm == 0.0) {
		for (i = 0; i < 3; i++)
			p[i] = q[i];
		return CATACAL_OK;
	}
	/* Snell at the inner face, air (1) to glass (index); the normal N points outwards */
	nrm[0] = q[0] / r;
	nrm[1] = q[1] / r;
	nrm[2] = 0.0;
	c1 = dot3(e, nrm);
	eta = 1.0 / w->index;
	c2 = cc_sqrt(1.0 - eta * eta * (1.0 - c1 * c1));
	for (i = 0; i < 3; i++)
		tdir[i] = eta * e[i] + (c2 - eta * c1) * nrm[i];
	t = cylinder_exit(q, tdir, w->radius_mm);
	if (!cc_isfinite(t) || !(t >= 0.0))
		return CATACAL_E_WALL_NO_PATH;
	for (i = 0; i < 3; i++)
		p[i] = q[i] + t * tdir[i];
	return CATACAL_OK;
}

static int no_wall(const struct catacal_wall *w)
{
	return !w || w->thickness_mm == 0.0;
}

int catacal_pattern_project(const struct catacal_model *m, const struct catacal_wall *w,
                            const double pw[3], double px[2])
{
	double f[3], q[3];
	int rc;

	if (no_wall(w))
		return catacal_model_project(m, pw, px);
	px[0] = px[1] = 0.0;
	rc = catacal_model_check(m);
	if (rc)
		return rc;
	if (!pw)
		return CATACAL_E_INVAL;
	f[0] = m->dx;
	f[1] = m->dy;
	f[2] = m->dz;
	rc = catacal_wall_refract(w, f, pw, q, NULL, NULL);
	if (rc)
		return rc;
	return catacal_model_project(m, q, px);
}

int catacal_pattern_project_jacobian(const struct catacal_model *m,
                                     const struct catacal_wall *w, const double pw[3],
                                     double px[2], double jp[2 * CATACAL_NPARAMS_EXT],
                                     double jx[2 * 3])
{
	enum { NE = CATACAL_NPARAMS_EXT };
	double f[3], q[3], df[9], dp[9], jq[6];
	int rc, i, k, l;

	if (no_wall(w))
		return catacal_model_project_jacobian_ext(m, pw, px, jp, jx);
	zero(jp, 2 * NE);
	zero(jx, 6);
	zero(px, 2);
	rc = catacal_model_check(m);
	if (rc)
		return rc;
	if (!pw)
		return CATACAL_E_INVAL;
	f[0] = m->dx;
	f[1] = m->dy;
	f[2] = m->dz;
	rc = catacal_wall_refract(w, f, pw, q, jp ? df : NULL, jx ? dp : NULL);
	if (rc)
		return rc;
	rc = catacal_model_project_jacobian_ext(m, q, px, jp, jq);
	if (rc)
		return rc;
	for (i = 0; i < 2; i++) {
		/* d/dDelta: the model's at fixed Q plus d(u, v)/dQ dQ/dF (F = Delta) */
		if (jp)
			for (l = 0; l < 3; l++) {
				double s = 0.0;

				for (k = 0; k < 3; k++)
					s += jq[3 * i + k] * df[3 * k + l];
				jp[i * NE + CATACAL_P_DX + l] += s;
			}
		if (jx)
			for (l = 0; l < 3; l++) {
				double s = 0.0;

				for (k = 0; k < 3; k++)
					s += jq[3 * i + k] * dp[3 * k + l];
				jx[3 * i + l] = s;
			}
	}
	return CATACAL_OK;
}
