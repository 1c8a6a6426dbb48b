/*
 * The quasi-central camera (catacal/quasi.h): exact back-projection through a tilted
 * mirror and an offset pinhole, forward projection by Gauss-Newton on the reflection
 * point, and a Levenberg-Marquardt fit of the extension from one image.
 * Freestanding: no allocation, no I/O, no globals.
 */
#include "catacal/quasi.h"

#include "cmath.h"
#include "linalg.h"
#include "lut_int.h"

/* Limits of the extension (quasi.h). */
#define QUASI_TILT_MAX 0.3
#define QUASI_C_MAX 1e5

/* Rotation by the vector (w0, w1, 0) (Rodrigues), row-major. */
static void rot_vec(const double w[2], double r[9])
{
	double t = cc_sqrt(w[0] * w[0] + w[1] * w[1]), n0, n1, c, s, v;

	if (t < 1e-300) {
		r[0] = r[4] = r[8] = 1.0;
		r[1] = r[2] = r[3] = r[5] = r[6] = r[7] = 0.0;
		return;
	}
	n0 = w[0] / t;
	n1 = w[1] / t;
	c = cos(t);
	s = sin(t);
	v = 1.0 - c;
	r[0] = c + n0 * n0 * v;
	r[1] = n0 * n1 * v;
	r[2] = n1 * s;
	r[3] = n1 * n0 * v;
	r[4] = c + n1 * n1 * v;
	r[5] = -n0 * s;
	r[6] = -n1 * s;
	r[7] = n0 * s;
	r[8] = c;
}

static void mul(const double r[9], const double a[3], double b[3])
{
	b[0] = r[0] * a[0] + r[1] * a[1] + r[2] * a[2];
	b[1] = r[3] * a[0] + r[4] * a[1] + r[5] * a[2];
	b[2] = r[6] * a[0] + r[7] * a[1] + r[8] * a[2];
}

static void mul_t(const double r[9], const double a[3], double b[3])
{
	b[0] = r[0] * a[0] + r[3] * a[1] + r[6] * a[2];
	b[1] = r[1] * a[0] + r[4] * a[1] + r[7] * a[2];
	b[2] = r[2] * a[0] + r[5] * a[1] + r[8] * a[2];
}

/* What back-projection needs, precomputed once per model. */
struct qsetup {
	double r[9];    /* mirror frame -> R_c */
	double om[3];   /* the pinhole in the mirror frame */
	double c, qk, qr;
	double u0, v0, ia, iav; /* 1 / alpha, 1 / (aspect alpha) */
	const struct catacal_model *m; /* its lens (catacal/model.h), when lens */
	int lens;
};

/* the lens's Jacobian must stay positive, as catacal_model_project()'s (model.c) */
#define LENS_MIN_DET 1e-6

static void qsetup_init(struct qsetup *s, const struct catacal_quasi *q)
{
	double o[3] = {q->pinhole[0], q->pinhole[1], -q->c_mm};

	rot_vec(q->tilt, s->r);
	mul_t(s->r, o, s->om);
	s->c = q->c_mm;
	s->qk = 2.0 * (q->m.k - 2.0);
	s->qr = q->c_mm * q->c_mm * (q->m.k - 2.0) / q->m.k;
	s->u0 = q->m.u0;
	s->v0 = q->m.v0;
	s->ia = 1.0 / q->m.alpha;
	s->iav = 1.0 / (q->m.aspect * q->m.alpha);
	s->m = &q->m;
	s->lens = catacal_model_has_lens(&q->m);
}

/*
 * A pixel's pinhole ray: its normalised coordinates (x, y) (the ray (x, y, 1)), the
 * camera lens undone. @return CATACAL_OK or catacal_model_lens_undistort()'s code.
 */
static int to_xy(const struct qsetup *s, double u, double v, double xy[2])
{
	double xd = (u - s->u0) * s->ia, yd = (v - s->v0) * s->iav;

	if (!s->lens) {
		xy[0] = xd;
		xy[1] = yd;
		return CATACAL_OK;
	}
	return catacal_model_lens_undistort(s->m, xd, yd, xy);
}

/*
 * The pixel of the pinhole ray (x, y, 1), the lens applied, and with @p jac (or NULL)
 * d(x_d, y_d)/d(x, y) (identity without a lens). @return CATACAL_OK or
 * CATACAL_E_LENS_FOLD (the lens folds over there).
 */
static int to_px(const struct qsetup *s, double x, double y, double px[2], double jac[4])
{
	double d[2], j[4];

	if (!s->lens) {
		px[0] = s->u0 + x / s->ia;
		px[1] = s->v0 + y / s->iav;
		if (jac) {
			jac[0] = jac[3] = 1.0;
			jac[1] = jac[2] = 0.0;
		}
		return CATACAL_OK;
	}
	catacal_model_lens_distort(s->m, x, y, d, j);
	if (!(j[0] * j[3] - j[1] * j[2] > LENS_MIN_DET))
		return CATACAL_E_LENS_FOLD;
	px[0] = s->u0 + d[0] / s->ia;
	px[1] = s->v0 + d[1] / s->iav;
	if (jac) {
		jac[0] = j[0];
		jac[1] = j[1];
		jac[2] = j[2];
		jac[3] = j[3];
	}
	return CATACAL_OK;
}

/*
 * The reflected ray of the camera direction (x, y, 1): mirror point mc and unit direction
 * rc in R_c. -1 if the pinhole ray misses the mirror's upper sheet.
 */
static int trace(const struct qsetup *s, double x, double y, double mc[3], double rc[3])
{
	double d[3] = {x, y, 1.0}, dm[3], mm[3], n[3], rr[3], nn, dn, t = -1.0, tt[2];
	double A, B, a, b, cc, disc, qq;
	int k, nt = 0;

	mul_t(s->r, d, dm);
	A = 2.0 * s->om[2] + s->c;
	B = 2.0 * dm[2];
	a = B * B - s->qk * (dm[0] * dm[0] + dm[1] * dm[1]);
	b = 2.0 * A * B - 2.0 * s->qk * (s->om[0] * dm[0] + s->om[1] * dm[1]);
	cc = A * A - s->qk * (s->om[0] * s->om[0] + s->om[1] * s->om[1]) - s->qr;
	if (cc_fabs(a) < 1e-14 * (B * B + 1e-300)) {
		if (b == 0.0)
			return -1;
		tt[nt++] = -cc / b;
	} else {
		disc = b * b - 4.0 * a * cc;
		if (!(disc >= 0.0))
			return -1;
		qq = -0.5 * (b + (b >= 0 ? cc_sqrt(disc) : -cc_sqrt(disc)));
		tt[nt++] = qq / a;
		if (qq != 0.0)
			tt[nt++] = cc / qq;
	}
	for (k = 0; k < nt; k++)
		if (tt[k] > 1e-9 && A + B * tt[k] > 0.0 && (t < 0.0 || tt[k] < t))
			t = tt[k];
	if (!(t > 0.0) || !cc_isfinite(t))
		return -1;
	for (k = 0; k < 3; k++)
		mm[k] = s->om[k] + t * dm[k];
	n[0] = -s->qk * mm[0];
	n[1] = -s->qk * mm[1];
	n[2] = 2.0 * (2.0 * mm[2] + s->c);
	nn = n[0] * n[0] + n[1] * n[1] + n[2] * n[2];
	dn = 2.0 * (dm[0] * n[0] + dm[1] * n[1] + dm[2] * n[2]) / nn;
	for (k = 0; k < 3; k++)
		rr[k] = dm[k] - dn * n[k];
	nn = cc_sqrt(rr[0] * rr[0] + rr[1] * rr[1] + rr[2] * rr[2]);
	if (!(nn > 0.0))
		return -1;
	rr[0] /= nn;
	rr[1] /= nn;
	rr[2] /= nn;
	mul(s->r, mm, mc);
	mul(s->r, rr, rc);
	return 0;
}

void catacal_quasi_from_model(struct catacal_quasi *q, const struct catacal_model *m,
                              double c_mm)
{
	if (!q || !m)
		return;
	q->m = *m;
	q->c_mm = c_mm;
	q->tilt[0] = q->tilt[1] = 0.0;
	q->pinhole[0] = q->pinhole[1] = 0.0;
}

int catacal_quasi_check(const struct catacal_quasi *q)
{
	int rc;

	if (!q)
		return CATACAL_E_INVAL;
	rc = catacal_model_check(&q->m);
	if (rc != CATACAL_OK)
		return rc;
	if (!cc_isfinite(q->c_mm) || !(q->c_mm > 0.0) || q->c_mm > QUASI_C_MAX ||
	    !cc_isfinite(q->tilt[0]) || !cc_isfinite(q->tilt[1]) ||
	    !cc_isfinite(q->pinhole[0]) || !cc_isfinite(q->pinhole[1]))
		return CATACAL_E_QUASI;
	if (!(q->tilt[0] * q->tilt[0] + q->tilt[1] * q->tilt[1] < QUASI_TILT_MAX * QUASI_TILT_MAX))
		return CATACAL_E_QUASI;
	if (!(cc_fabs(q->pinhole[0]) < 0.5 * q->c_mm) || !(cc_fabs(q->pinhole[1]) < 0.5 * q->c_mm))
		return CATACAL_E_QUASI;
	return CATACAL_OK;
}

void catacal_quasi_get_params(const struct catacal_quasi *q, double p[CATACAL_QUASI_NPARAMS])
{
	catacal_model_get_params_ext(&q->m, p);
	p[CATACAL_Q_TILT_X] = q->tilt[0];
	p[CATACAL_Q_TILT_Y] = q->tilt[1];
	p[CATACAL_Q_PIN_X] = q->pinhole[0];
	p[CATACAL_Q_PIN_Y] = q->pinhole[1];
}

void catacal_quasi_set_params(struct catacal_quasi *q, const double p[CATACAL_QUASI_NPARAMS])
{
	catacal_model_set_params_ext(&q->m, p);
	q->tilt[0] = p[CATACAL_Q_TILT_X];
	q->tilt[1] = p[CATACAL_Q_TILT_Y];
	q->pinhole[0] = p[CATACAL_Q_PIN_X];
	q->pinhole[1] = p[CATACAL_Q_PIN_Y];
}

int catacal_quasi_backproject(const struct catacal_quasi *q, double u, double v,
                              double origin[3], double dir[3])
{
	struct qsetup s;
	double xy[2];
	int rc = catacal_quasi_check(q), k;

	for (k = 0; k < 3; k++)
		origin[k] = dir[k] = 0.0;
	if (rc != CATACAL_OK)
		return rc;
	if (!cc_isfinite(u) || !cc_isfinite(v))
		return CATACAL_E_PIXEL_NONFINITE;
	qsetup_init(&s, q);
	/* the lens undone first, then the pinhole ray traced */
	rc = to_xy(&s, u, v, xy);
	if (rc != CATACAL_OK)
		return rc;
	if (trace(&s, xy[0], xy[1], origin, dir)) {
		for (k = 0; k < 3; k++)
			origin[k] = dir[k] = 0.0;
		return CATACAL_E_QUASI_MISS;
	}
	return CATACAL_OK;
}

/*
 * The miss of the ray of (x, y) at the target p: (p - M) / |p - M| - dir for a point,
 * p - dir for a unit direction (dir_mode: a scene point at infinity, lut.h views).
 * -1: no ray.
 */
static int miss(const struct qsetup *s, const double p[3], int dir_mode, double x, double y,
                double f[3], double *along)
{
	double mc[3], rc[3], d[3], n;

	if (trace(s, x, y, mc, rc))
		return -1;
	if (dir_mode) {
		f[0] = p[0] - rc[0];
		f[1] = p[1] - rc[1];
		f[2] = p[2] - rc[2];
		*along = rc[0] * p[0] + rc[1] * p[1] + rc[2] * p[2];
		return 0;
	}
	d[0] = p[0] - mc[0];
	d[1] = p[1] - mc[1];
	d[2] = p[2] - mc[2];
	n = cc_sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
	if (!(n > 0.0))
		return -1;
	/* zero only when the point is ahead on the ray (the line's far side is not) */
	f[0] = d[0] / n - rc[0];
	f[1] = d[1] / n - rc[1];
	f[2] = d[2] / n - rc[2];
	*along = (rc[0] * d[0] + rc[1] * d[1] + rc[2] * d[2]) / n;
	return 0;
}

static double norm3(const double f[3])
{
	return cc_sqrt(f[0] * f[0] + f[1] * f[1] + f[2] * f[2]);
}

/*
 * Gauss-Newton on (x, y) from the start in px[]; the result in px[]. A step that leaves
 * the mirror or increases the miss is halved (up to 40 times).
 */
static int solve_point(const struct qsetup *s, const double p[3], int dir_mode, double px[2])
{
	const double h = 1e-7;
	double x, y, xy[2];
	double f[3], fx[3], fy[3], fn[3], al, tmp, e;
	int it, k, half;

	/* the unknowns are the pinhole ray's (x, y): the lens only maps the solution to pixels
	   (a start where the lens cannot be undone starts from its distorted coordinates) */
	if (to_xy(s, px[0], px[1], xy) != CATACAL_OK) {
		xy[0] = (px[0] - s->u0) * s->ia;
		xy[1] = (px[1] - s->v0) * s->iav;
	}
	x = xy[0];
	y = xy[1];

	/* a start beyond the tilted mirror's edge moves in towards the axis */
	for (it = 0; it < 60 && miss(s, p, dir_mode, x, y, f, &al); it++) {
		x *= 0.95;
		y *= 0.95;
	}
	if (it == 60)
		return CATACAL_E_QUASI_NOCONVERGE;
	e = norm3(f);
	for (it = 0; it < 60; it++) {
		double a00 = 0, a01 = 0, a11 = 0, b0 = 0, b1 = 0, det, sx, sy, en = 0.0;

		if (miss(s, p, dir_mode, x + h, y, fx, &tmp) || miss(s, p, dir_mode, x, y + h, fy, &tmp))
			return CATACAL_E_QUASI_NOCONVERGE;
		for (k = 0; k < 3; k++) {
			double jx = (fx[k] - f[k]) / h, jy = (fy[k] - f[k]) / h;

			a00 += jx * jx;
			a01 += jx * jy;
			a11 += jy * jy;
			b0 += jx * f[k];
			b1 += jy * f[k];
		}
		det = a00 * a11 - a01 * a01;
		if (!(det > 0.0) || !cc_isfinite(det))
			return CATACAL_E_QUASI_NOCONVERGE;
		sx = -(a11 * b0 - a01 * b1) / det;
		sy = -(a00 * b1 - a01 * b0) / det;
		if (!cc_isfinite(sx) || !cc_isfinite(sy))
			return CATACAL_E_QUASI_NOCONVERGE;
		for (half = 0; half < 40; half++) {
			if (miss(s, p, dir_mode, x + sx, y + sy, fn, &tmp) == 0) {
				en = norm3(fn);
				if (en <= e || en < 1e-14)
					break;
			}
			sx *= 0.5;
			sy *= 0.5;
		}
		if (half == 40)
			return CATACAL_E_QUASI_NOCONVERGE;
		x += sx;
		y += sy;
		f[0] = fn[0];
		f[1] = fn[1];
		f[2] = fn[2];
		e = en;
		al = tmp;
		if (cc_fabs(sx) + cc_fabs(sy) < 1e-12) {
			/* converged: the ray must pass through the point, forwards */
			if (!(al > 0.0) || !(e < 1e-10))
				return CATACAL_E_QUASI_NOCONVERGE;
			return to_px(s, x, y, px, NULL);
		}
	}
	return CATACAL_E_QUASI_NOCONVERGE;
}

static int project_mirror(const struct catacal_quasi *q, const struct qsetup *s,
                          const double pc[3], double px[2])
{
	int rc = catacal_model_project_mirror(&q->m, pc, px);

	if (rc == CATACAL_OK)
		rc = solve_point(s, pc, 0, px);
	if (rc != CATACAL_OK)
		px[0] = px[1] = 0.0;
	return rc;
}

int catacal_quasi_project_mirror(const struct catacal_quasi *q, const double pc[3],
                                 double px[2])
{
	struct qsetup s;
	int rc = catacal_quasi_check(q);

	px[0] = px[1] = 0.0;
	if (rc != CATACAL_OK)
		return rc;
	if (!cc_isfinite(pc[0]) || !cc_isfinite(pc[1]) || !cc_isfinite(pc[2]))
		return CATACAL_E_POINT_NONFINITE;
	qsetup_init(&s, q);
	return project_mirror(q, &s, pc, px);
}

int catacal_quasi_project(const struct catacal_quasi *q, const double pw[3], double px[2])
{
	double pc[3], tmp[2];
	int rc;

	px[0] = px[1] = 0.0;
	if (!q)
		return CATACAL_E_INVAL;
	/* the pose's validation (tilts) and codes are the model's */
	rc = catacal_model_project(&q->m, pw, tmp);
	if (rc != CATACAL_OK && rc != CATACAL_E_POINT_ABOVE_ASYMPTOTE &&
	    rc != CATACAL_E_POINT_AT_FOCUS)
		return rc;
	catacal_model_world_to_mirror(&q->m, pw, pc);
	return catacal_quasi_project_mirror(q, pc, px);
}

/* No tilt, no offset: every ray through F (the single-viewpoint model, quasi.h). */
static int aligned(const struct catacal_quasi *q)
{
	return q->tilt[0] == 0.0 && q->tilt[1] == 0.0 && q->pinhole[0] == 0.0 &&
	       q->pinhole[1] == 0.0;
}

/* Central-difference steps of the 15 parameters (quasi.h). */
static const double qstep[CATACAL_QUASI_NPARAMS] = {1e-3, 1e-3, 1e-5, 1e-3, 1e-4, 1e-4, 1e-4,
                                                    1e-6, 1e-6, 1e-6, 1e-6, 1e-6, 1e-6, 1e-4,
                                                    1e-4};

/*
 * d(x, y)/d(p) at a solution of the reflection (the implicit function theorem): the miss
 * F(x, y; p) is 0 there, so J_xy d(x, y) + F_p dp = 0 and d(x, y) = -(J^T J)^-1 J^T F_p
 * (3 equations, 2 unknowns, consistent). J_xy and F_p by central differences of the miss
 * at the fixed solution: two traces per parameter instead of two Newton solves.
 */
static int jacobian_implicit(const struct catacal_quasi *q, const double pw[3], const int *idx,
                             int nc, double *jp, double px[2])
{
	const double hx = 1e-6;
	double p[CATACAL_QUASI_NPARAMS], pc[3], f1[3], f2[3], jx[3], jy[3], tmp, xy[2], lj[4];
	double a00 = 0.0, a01 = 0.0, a11 = 0.0, det, x, y, xd, yd, chk[2];
	struct catacal_quasi t = *q;
	struct qsetup s;
	int c, k, rc;

	rc = catacal_quasi_project(q, pw, px);
	if (rc != CATACAL_OK)
		return rc;
	qsetup_init(&s, q);
	catacal_model_world_to_mirror(&q->m, pw, pc);
	/* the pinhole ray's (x, y) (the lens undone) and the lens's d(x_d, y_d)/d(x, y) there */
	xd = (px[0] - s.u0) * s.ia;
	yd = (px[1] - s.v0) * s.iav;
	rc = to_xy(&s, px[0], px[1], xy);
	if (rc == CATACAL_OK)
		rc = to_px(&s, xy[0], xy[1], chk, lj);
	if (rc != CATACAL_OK)
		return rc;
	x = xy[0];
	y = xy[1];
	if (miss(&s, pc, 0, x + hx, y, f1, &tmp) || miss(&s, pc, 0, x - hx, y, f2, &tmp))
		return CATACAL_E_QUASI_NOCONVERGE;
	for (k = 0; k < 3; k++)
		jx[k] = (f1[k] - f2[k]) / (2.0 * hx);
	if (miss(&s, pc, 0, x, y + hx, f1, &tmp) || miss(&s, pc, 0, x, y - hx, f2, &tmp))
		return CATACAL_E_QUASI_NOCONVERGE;
	for (k = 0; k < 3; k++) {
		jy[k] = (f1[k] - f2[k]) / (2.0 * hx);
		a00 += jx[k] * jx[k];
		a01 += jx[k] * jy[k];
		a11 += jy[k] * jy[k];
	}
	det = a00 * a11 - a01 * a01;
	if (!(det > 0.0) || !cc_isfinite(det))
		return CATACAL_E_QUASI_NOCONVERGE;
	catacal_quasi_get_params(q, p);
	for (c = 0; c < nc; c++) {
		int i = idx[c];
		double du = 0.0, dv = 0.0;

		switch (i) {
		case CATACAL_P_U0: du = 1.0; break;
		case CATACAL_P_V0: dv = 1.0; break;
		case CATACAL_P_ALPHA:
			du = xd;
			dv = q->m.aspect * yd;
			break;
		case CATACAL_P_ASPECT: dv = q->m.alpha * yd; break;
		default: {
			/* k, the pose and the extension move the miss at the fixed (x, y) */
			double p0 = p[i], h = qstep[i], b0 = 0.0, b1 = 0.0, fp, dx, dy;
			struct qsetup st;
			double pt[3];

			for (k = 0; k < 2; k++) {
				p[i] = p0 + (k ? -h : h);
				catacal_quasi_set_params(&t, p);
				qsetup_init(&st, &t);
				catacal_model_world_to_mirror(&t.m, pw, pt);
				if (miss(&st, pt, 0, x, y, k ? f2 : f1, &tmp)) {
					p[i] = p0;
					return CATACAL_E_QUASI_NOCONVERGE;
				}
			}
			p[i] = p0;
			for (k = 0; k < 3; k++) {
				fp = (f1[k] - f2[k]) / (2.0 * h);
				b0 += jx[k] * fp;
				b1 += jy[k] * fp;
			}
			dx = -(a11 * b0 - a01 * b1) / det;
			dy = -(a00 * b1 - a01 * b0) / det;
			/* through the lens: d(x_d, y_d) = lj d(x, y) */
			du = q->m.alpha * (lj[0] * dx + lj[1] * dy);
			dv = q->m.aspect * q->m.alpha * (lj[2] * dx + lj[3] * dy);
			break;
		}
		}
		jp[c] = du;
		jp[nc + c] = dv;
	}
	return CATACAL_OK;
}

/* d(u, v)/d(p[idx[c]]) for the nc columns in idx; jp row-major 2 x nc; the pixel in px. */
static int jacobian_cols(const struct catacal_quasi *q, const double pw[3], const int *idx,
                         int nc, double *jp, double px[2])
{
	int c, rc;

	if (aligned(q)) {
		/* the single-viewpoint model's analytic Jacobian, when no column moves the mirror */
		double je[2 * CATACAL_NPARAMS_EXT];

		for (c = 0; c < nc && idx[c] < CATACAL_NPARAMS_EXT; c++)
			;
		if (c == nc) {
			rc = catacal_model_project_jacobian_ext(&q->m, pw, px, je, NULL);
			if (rc != CATACAL_OK)
				return rc;
			for (c = 0; c < nc; c++) {
				jp[c] = je[idx[c]];
				jp[nc + c] = je[CATACAL_NPARAMS_EXT + idx[c]];
			}
			return CATACAL_OK;
		}
	}
	return jacobian_implicit(q, pw, idx, nc, jp, px);
}

int catacal_quasi_project_jacobian(const struct catacal_quasi *q, const double pw[3],
                                   double px[2], double jp[2 * CATACAL_QUASI_NPARAMS])
{
	int idx[CATACAL_QUASI_NPARAMS], i, rc;
	double tmp[2];

	if (!px)
		px = tmp;
	for (i = 0; i < CATACAL_QUASI_NPARAMS; i++)
		idx[i] = i;
	if (jp)
		rc = jacobian_cols(q, pw, idx, CATACAL_QUASI_NPARAMS, jp, px);
	else
		rc = catacal_quasi_project(q, pw, px);
	if (rc != CATACAL_OK) {
		px[0] = px[1] = 0.0;
		if (jp)
			for (i = 0; i < 2 * CATACAL_QUASI_NPARAMS; i++)
				jp[i] = 0.0;
	}
	return rc;
}

int catacal_quasi_is_aligned(const struct catacal_quasi *q)
{
	return q && aligned(q);
}

int catacal_quasi_project_dir(const struct catacal_quasi *q, const double dir[3], double px[2])
{
	struct qsetup s;
	double d[3], n;
	int rc = catacal_quasi_check(q);

	px[0] = px[1] = 0.0;
	if (rc != CATACAL_OK)
		return rc;
	if (!cc_isfinite(dir[0]) || !cc_isfinite(dir[1]) || !cc_isfinite(dir[2]))
		return CATACAL_E_POINT_NONFINITE;
	n = cc_sqrt(dir[0] * dir[0] + dir[1] * dir[1] + dir[2] * dir[2]);
	if (!(n > 0.0))
		return CATACAL_E_POINT_AT_FOCUS;
	d[0] = dir[0] / n;
	d[1] = dir[1] / n;
	d[2] = dir[2] / n;
	/* the start: the single-viewpoint image of the direction (every ray through F) */
	rc = catacal_model_project_mirror(&q->m, d, px);
	if (rc == CATACAL_OK && !aligned(q)) {
		qsetup_init(&s, q);
		rc = solve_point(&s, d, 1, px);
	}
	if (rc != CATACAL_OK)
		px[0] = px[1] = 0.0;
	return rc;
}

/* ---- the best single-viewpoint approximation ------------------------------------------ */

#define APPROX_RINGS 12
#define APPROX_SPOKES 48

/* The sample pixel (ring i, spoke j) of the field r_min .. r_max about q's centre. */
static void approx_pixel(const struct catacal_quasi *q, double r_min, double r_max, int i, int j,
                         double *u, double *v)
{
	double r = r_min + (r_max - r_min) * (i + 0.5) / APPROX_RINGS;
	double a = 2.0 * CC_PI * (j + 0.5) / APPROX_SPOKES;

	*u = q->m.u0 + r * cos(a);
	*v = q->m.v0 + q->m.aspect * r * sin(a);
}

/*
 * The parameters of the approximation: u0, v0, k, alpha, the frame's rotation, then the
 * lens's k1, p1, p2 (a camera rotated relative to the mirror's axis makes a keystone, which
 * the radtan terms of the exports take up in part).
 */
#define NA 9
static const int approx_idx[6] = {CATACAL_P_U0, CATACAL_P_V0, CATACAL_P_K, CATACAL_P_ALPHA,
                                  CATACAL_P_TILT_X, CATACAL_P_TILT_Y};
static const int approx_lens[NA - 6] = {CATACAL_LENS_K1, CATACAL_LENS_P1, CATACAL_LENS_P2};

/*
 * Sum of squared pixel errors of the SVP model @p m on the samples, and with @p ata,
 * @p atb the normal equations of approx_idx[] (NULL: the cost only). The directions of q's
 * rays (R_c) are m's pattern-frame points: m's pose is zero but for its tilts, the
 * rotation of the approximation's frame. -1: a sample the SVP model cannot project.
 */
static double approx_cost(const struct catacal_quasi *q, double r_min, double r_max,
                          const struct catacal_model *m, double *ata, double *atb, int *nsamp)
{
	double sum = 0.0, o[3], d[3], u, v, px[2], je[2 * CATACAL_NPARAMS_EXT], row[2][NA];
	int i, j, k, ns = 0;

	if (ata) {
		for (k = 0; k < NA * NA; k++)
			ata[k] = 0.0;
		for (k = 0; k < NA; k++)
			atb[k] = 0.0;
	}
	for (i = 0; i < APPROX_RINGS; i++)
		for (j = 0; j < APPROX_SPOKES; j++) {
			approx_pixel(q, r_min, r_max, i, j, &u, &v);
			if (catacal_quasi_backproject(q, u, v, o, d) != CATACAL_OK)
				continue;
			if (catacal_model_project_jacobian_ext(m, d, px, ata ? je : NULL, NULL) !=
			    CATACAL_OK)
				return -1.0;
			sum += (px[0] - u) * (px[0] - u) + (px[1] - v) * (px[1] - v);
			if (ata) {
				for (k = 0; k < 6; k++) {
					row[0][k] = je[approx_idx[k]];
					row[1][k] = je[CATACAL_NPARAMS_EXT + approx_idx[k]];
				}
				/* the lens's columns by central differences */
				for (k = 6; k < NA; k++) {
					struct catacal_model t = *m;
					double a[2], b[2], hl = 1e-6;

					t.lens[approx_lens[k - 6]] += hl;
					if (catacal_model_project(&t, d, a) != CATACAL_OK)
						return -1.0;
					t.lens[approx_lens[k - 6]] -= 2.0 * hl;
					if (catacal_model_project(&t, d, b) != CATACAL_OK)
						return -1.0;
					row[0][k] = (a[0] - b[0]) / (2.0 * hl);
					row[1][k] = (a[1] - b[1]) / (2.0 * hl);
				}
				catacal__la_accumulate(ata, atb, row[0], u - px[0], 1.0, NA);
				catacal__la_accumulate(ata, atb, row[1], v - px[1], 1.0, NA);
			}
			ns++;
		}
	if (nsamp)
		*nsamp = ns;
	return sum;
}

/* R = Ry(-tilt_y) Rx(-tilt_x) Rz(-psi), row-major (catacal_model_world_to_mirror()). */
static void pose_rot(double tx, double ty, double psi, double r[9])
{
	double a = -tx, b = -ty, c = -psi, ca = cos(a), sa = sin(a), cb = cos(b), sb = sin(b);
	double cz = cos(c), sz = sin(c);
	double m[9] = {cb, sb * sa, sb * ca, 0.0, ca, -sa, -sb, cb * sa, cb * ca};
	int i;

	for (i = 0; i < 3; i++) {
		r[3 * i] = m[3 * i] * cz + m[3 * i + 1] * sz;
		r[3 * i + 1] = -m[3 * i] * sz + m[3 * i + 1] * cz;
		r[3 * i + 2] = m[3 * i + 2];
	}
}

/* The inverse: tilt_x, tilt_y, psi of a rotation R = Ry(-ty) Rx(-tx) Rz(-psi). */
static void pose_unrot(const double r[9], double *tx, double *ty, double *psi)
{
	double a = asin(r[5] > 1.0 ? -1.0 : r[5] < -1.0 ? 1.0 : -r[5]), b = atan2(r[2], r[8]);
	double ca = cos(a), sa = sin(a), cb = cos(b), sb = sin(b);
	/* Rz(c) = (Ry(b) Rx(a))^T R: its (1, 0) and (0, 0) entries */
	double m00 = cb * r[0] - sb * r[6];
	double m10 = sb * sa * r[0] + ca * r[3] + cb * sa * r[6];

	*tx = -a;
	*ty = -b;
	*psi = -atan2(m10, m00);
}

int catacal_quasi_svp_approx(const struct catacal_quasi *q, double r_min_px, double r_max_px,
                             struct catacal_model *m, struct catacal_quasi_approx *out)
{
	struct catacal_model cur, t;
	double ata[NA * NA], atb[NA], a[NA * NA], b[NA], c0, c1 = 0.0, lambda = 1e-3, o[3], d[3];
	double ray[3];
	double sum = 0.0, mx = 0.0, mxd = 0.0, u, v, px[2], ra[9], rq[9], rr[9];
	int rc, it, i, j, k, ns = 0, ok;

	if (!q || !m || !out)
		return CATACAL_E_INVAL;
	for (i = 0; i < (int)sizeof *out; i++)
		((unsigned char *)out)[i] = 0;
	rc = catacal_quasi_check(q);
	if (rc != CATACAL_OK)
		return rc;
	if (!(r_max_px > 0.0))
		r_max_px = 0.9 * catacal_model_asymptote_radius(&q->m);
	if (!(r_min_px > 0.0))
		r_min_px = 0.15 * catacal_model_asymptote_radius(&q->m);
	if (!cc_isfinite(r_min_px) || !cc_isfinite(r_max_px) || !(r_min_px < r_max_px))
		return CATACAL_E_INVAL;
	/* q's intrinsics; the pose zero but for the frame's rotation (the tilts), started at
	   the mirror's tilt (the mirror axis is where a single-viewpoint frame sees it) */
	cur = q->m;
	cur.dx = cur.dy = cur.dz = cur.psi = 0.0;
	cur.tilt_x = q->tilt[0];
	cur.tilt_y = q->tilt[1];
	c0 = approx_cost(q, r_min_px, r_max_px, &cur, ata, atb, &ns);
	if (c0 < 0.0 || ns < 8)
		return CATACAL_E_QUASI_NOCONVERGE;
	for (it = 0; it < 50; it++) {
		while (lambda < 1e10) {
			double p[CATACAL_NPARAMS_EXT];

			for (i = 0; i < NA * NA; i++)
				a[i] = ata[i];
			for (i = 0; i < NA; i++) {
				a[(NA + 1) * i] *= 1.0 + lambda;
				b[i] = atb[i];
			}
			if (catacal__la_cholesky(a, NA) == 0) {
				catacal__la_cholesky_solve(a, NA, b);
				t = cur;
				catacal_model_get_params_ext(&t, p);
				for (i = 0; i < 6; i++)
					p[approx_idx[i]] += b[i];
				catacal_model_set_params_ext(&t, p);
				for (i = 6; i < NA; i++)
					t.lens[approx_lens[i - 6]] += b[i];
				if (catacal_model_check(&t) == CATACAL_OK) {
					c1 = approx_cost(q, r_min_px, r_max_px, &t, NULL, NULL, NULL);
					if (c1 >= 0.0 && c1 <= c0)
						break;
				}
			}
			lambda *= 10.0;
		}
		if (lambda >= 1e10)
			break;
		ok = c0 - c1 > 1e-14 * c0 + 1e-24;
		cur = t;
		c0 = c1;
		lambda = lambda * 0.1 > 1e-12 ? lambda * 0.1 : 1e-12;
		if (!ok)
			break;
		if (approx_cost(q, r_min_px, r_max_px, &cur, ata, atb, &ns) < 0.0)
			return CATACAL_E_QUASI_NOCONVERGE;
	}
	/* the figures of the approximation over the samples */
	ns = 0;
	for (i = 0; i < APPROX_RINGS; i++)
		for (j = 0; j < APPROX_SPOKES; j++) {
			double e, c, x0, x1, x2;

			approx_pixel(q, r_min_px, r_max_px, i, j, &u, &v);
			if (catacal_quasi_backproject(q, u, v, o, d) != CATACAL_OK ||
			    catacal_model_project(&cur, d, px) != CATACAL_OK ||
			    catacal_model_backproject_world(&cur, u, v, ray) != CATACAL_OK)
				continue;
			e = (px[0] - u) * (px[0] - u) + (px[1] - v) * (px[1] - v);
			sum += e;
			mx = cc_sqrt(e) > mx ? cc_sqrt(e) : mx;
			/* the angle, accurate near 0: atan2(|ray x d|, ray . d) */
			c = ray[0] * d[0] + ray[1] * d[1] + ray[2] * d[2];
			x0 = ray[1] * d[2] - ray[2] * d[1];
			x1 = ray[2] * d[0] - ray[0] * d[2];
			x2 = ray[0] * d[1] - ray[1] * d[0];
			e = atan2(cc_sqrt(x0 * x0 + x1 * x1 + x2 * x2), c);
			mxd = e > mxd ? e : mxd;
			ns++;
		}
	if (ns == 0)
		return CATACAL_E_QUASI_NOCONVERGE;
	out->samples = ns;
	out->rms_px = cc_sqrt(sum / ns);
	out->max_px = mx;
	out->max_deg = mxd * 180.0 / CC_PI;
	out->frame_tilt[0] = cur.tilt_x;
	out->frame_tilt[1] = cur.tilt_y;
	/* the pattern's pose in the approximation's frame: its rotation after q's */
	*m = q->m;
	m->u0 = cur.u0;
	m->v0 = cur.v0;
	m->k = cur.k;
	m->alpha = cur.alpha;
	for (i = 0; i < 4; i++)
		m->lens[i] = cur.lens[i];
	pose_rot(cur.tilt_x, cur.tilt_y, 0.0, ra);
	pose_rot(q->m.tilt_x, q->m.tilt_y, q->m.psi, rq);
	for (i = 0; i < 3; i++)
		for (j = 0; j < 3; j++) {
			rr[3 * i + j] = 0.0;
			for (k = 0; k < 3; k++)
				rr[3 * i + j] += ra[3 * i + k] * rq[3 * k + j];
		}
	pose_unrot(rr, &m->tilt_x, &m->tilt_y, &m->psi);
	return CATACAL_OK;
}

/* ---- tables from the extended model (catacal/lut.h views) ----------------------------- */

uint64_t catacal_quasi_lut_hash(const struct catacal_quasi *q)
{
	const double v[5] = {q->c_mm, q->tilt[0], q->tilt[1], q->pinhole[0], q->pinhole[1]};
	uint64_t h = catacal_lut_model_hash(&q->m), bits;
	int i, b;

	if (aligned(q))
		return h; /* the single-viewpoint tables, whatever c */
	for (i = 0; i < 5; i++) {
		for (b = 0; b < 8; b++)
			((unsigned char *)&bits)[b] = ((const unsigned char *)&v[i])[b];
		for (b = 0; b < 8; b++) {
			h ^= (bits >> (8 * b)) & 0xFFu;
			h *= 1099511628211ull;
		}
	}
	return h;
}

/* What a view shows at a ray of catacal_view_ray(): a floor point, or a direction. */
static int view_is_point(const struct catacal_view *view)
{
	return view->kind == CATACAL_VIEW_GROUND;
}

/* Classify the source pixel px (enum catacal_lut_where) and encode it (lut_int.h). */
static int lut_classify(const struct catacal_quasi *q, const struct enc *e, const double px[2],
                        uint32_t *entry)
{
	double du = px[0] - q->m.u0, dv = (px[1] - q->m.v0) / q->m.aspect;
	int wh = radius_where(e, du * du + dv * dv);

	*entry = CATACAL_LUT_OUTSIDE;
	if (wh != CATACAL_LUT_INSIDE)
		return wh;
	*entry = encode(e, px[0] * e->s + 0.5, px[1] * e->s + 0.5);
	return *entry == CATACAL_LUT_OUTSIDE ? CATACAL_LUT_BORDER : CATACAL_LUT_INSIDE;
}

/*
 * The source pixel of target t (a floor point or a unit direction) from the start pixel
 * @p start (NULL: the single-viewpoint projection). 0, or -1 when no pixel sees it.
 */
static int lut_solve(const struct catacal_quasi *q, const struct qsetup *s, const double t[3],
                     int dir_mode, const double *start, double px[2])
{
	if (start) {
		px[0] = start[0];
		px[1] = start[1];
		if (solve_point(s, t, dir_mode, px) == CATACAL_OK)
			return 0;
	}
	if (catacal_model_project_mirror(&q->m, t, px) != CATACAL_OK)
		return -1;
	return solve_point(s, t, dir_mode, px) == CATACAL_OK ? 0 : -1;
}

/* The view's target at (x, y): ray[] becomes a unit direction unless the view is planar. */
static int view_target(const struct catacal_view *view, double x, double y, double t[3])
{
	int rc = catacal_view_ray(view, x, y, t);
	double n;

	if (rc != CATACAL_OK || view_is_point(view))
		return rc;
	n = cc_sqrt(t[0] * t[0] + t[1] * t[1] + t[2] * t[2]);
	t[0] /= n;
	t[1] /= n;
	t[2] /= n;
	return CATACAL_OK;
}

int catacal_quasi_lut_map(const struct catacal_quasi *q, const struct catacal_lut_source *src,
                          const struct catacal_view *view, double x, double y, double px[2],
                          int *where)
{
	struct qsetup s;
	struct enc en;
	double t[3];
	uint32_t e;
	int rc, wh;

	if (!px)
		return CATACAL_E_INVAL;
	px[0] = px[1] = 0.0;
	if (where)
		*where = CATACAL_LUT_MISS;
	if (!q || !src || !view)
		return CATACAL_E_INVAL;
	rc = catacal_quasi_check(q);
	if (!rc)
		rc = catacal_lut_source_check(src);
	if (!rc)
		rc = view_target(view, x, y, t);
	if (rc)
		return rc;
	qsetup_init(&s, q);
	if (lut_solve(q, &s, t, !view_is_point(view), NULL, px)) {
		px[0] = px[1] = 0.0;
		return CATACAL_OK; /* MISS */
	}
	enc_init(&en, &q->m, src, catacal_lut_frac_bits(src->width, src->height));
	wh = lut_classify(q, &en, px, &e);
	if (where)
		*where = wh;
	return CATACAL_OK;
}

int catacal_quasi_lut_build(const struct catacal_quasi *q, const struct catacal_lut_source *src,
                            const struct catacal_view *view, uint32_t *entries,
                            size_t entries_bytes, struct catacal_lut *lut)
{
	struct qsetup s;
	struct enc en;
	double t[3], px[2], prev[2] = {0.0, 0.0};
	int w, h, rc, fb, x, y, have, dir_mode;

	if (!q || !src || !view || !entries || !lut)
		return CATACAL_E_INVAL;
	rc = catacal_quasi_check(q);
	if (rc)
		return rc;
	if (aligned(q))
		return catacal_lut_build(&q->m, src, view, entries, entries_bytes, lut);
	rc = catacal_lut_source_check(src);
	if (rc)
		return rc;
	rc = catacal_view_size(view, &w, &h);
	if (rc)
		return rc;
	if (entries_bytes / sizeof(uint32_t) < (size_t)w * (size_t)h)
		return CATACAL_E_BUFFER;
	fb = catacal_lut_frac_bits(src->width, src->height);
	enc_init(&en, &q->m, src, fb);
	qsetup_init(&s, q);
	dir_mode = !view_is_point(view);
	for (y = 0; y < h; y++) {
		have = 0;
		for (x = 0; x < w; x++) {
			uint32_t *e = entries + (size_t)y * (size_t)w + (size_t)x;

			*e = CATACAL_LUT_OUTSIDE;
			/* the row's previous solution starts Newton's method (a neighbour) */
			if (view_target(view, (double)x, (double)y, t) != CATACAL_OK ||
			    lut_solve(q, &s, t, dir_mode, have ? prev : NULL, px)) {
				have = 0;
				continue;
			}
			prev[0] = px[0];
			prev[1] = px[1];
			have = 1;
			lut_classify(q, &en, px, e);
		}
	}
	lut_record(lut, src, view, w, h, fb, catacal_quasi_lut_hash(q), entries);
	return CATACAL_OK;
}

/* ---- the fit ------------------------------------------------------------------------- */

void catacal_quasi_fit_options_default(struct catacal_quasi_fit_options *o)
{
	if (!o)
		return;
	o->fit_tilt = 1;
	o->fit_pinhole = 0;
	o->fit_aspect = 0;
	o->fit_pattern_tilt = 0;
	o->max_iterations = 50;
	o->f_test_alpha = 0.01;
}

/* Sum of squared residuals; -1 if a point does not project. */
static double cost(const struct catacal_point *pts, int n, const struct catacal_quasi *q)
{
	double s = 0.0, px[2];
	int i;

	if (catacal_quasi_check(q) != CATACAL_OK)
		return -1.0;
	for (i = 0; i < n; i++) {
		/* aligned: the closed form, equal to the traced projection (tests: 1e-9 px) */
		if ((aligned(q) ? catacal_model_project(&q->m, pts[i].pw, px)
		                : catacal_quasi_project(q, pts[i].pw, px)) != CATACAL_OK)
			return -1.0;
		s += (px[0] - pts[i].px[0]) * (px[0] - pts[i].px[0]) +
		     (px[1] - pts[i].px[1]) * (px[1] - pts[i].px[1]);
	}
	return s;
}

/* LM over the parameters idx[0 .. nf - 1]; the normal matrix at the end in ata. */
static int lm(const struct catacal_point *pts, int n, const int *idx, int nf, int maxit,
              struct catacal_quasi *q, double *ssr, int *iters, double *ata_out)
{
	double ata[CATACAL_QUASI_NPARAMS * CATACAL_QUASI_NPARAMS], atb[CATACAL_QUASI_NPARAMS];
	double a[CATACAL_QUASI_NPARAMS * CATACAL_QUASI_NPARAMS], b[CATACAL_QUASI_NPARAMS];
	double jp[2 * CATACAL_QUASI_NPARAMS], p[CATACAL_QUASI_NPARAMS], lambda = 1e-3;
	double c0 = cost(pts, n, q), c1 = 0.0;
	int it, i, j, rc, ok;

	if (c0 < 0.0)
		return CATACAL_E_QUASI_NOCONVERGE;
	for (it = 0; it < maxit; it++) {
		for (i = 0; i < nf * nf; i++)
			ata[i] = 0.0;
		for (i = 0; i < nf; i++)
			atb[i] = 0.0;
		for (i = 0; i < n; i++) {
			double px[2];

			rc = jacobian_cols(q, pts[i].pw, idx, nf, jp, px);
			if (rc != CATACAL_OK)
				return rc;
			catacal__la_accumulate(ata, atb, jp, pts[i].px[0] - px[0], 1.0, nf);
			catacal__la_accumulate(ata, atb, jp + nf, pts[i].px[1] - px[1], 1.0, nf);
		}
		ok = 0;
		while (lambda < 1e10) {
			struct catacal_quasi t = *q;

			for (i = 0; i < nf * nf; i++)
				a[i] = ata[i];
			for (i = 0; i < nf; i++) {
				a[i * nf + i] *= 1.0 + lambda;
				b[i] = atb[i];
			}
			if (catacal__la_cholesky(a, nf) == 0) {
				catacal__la_cholesky_solve(a, nf, b);
				catacal_quasi_get_params(q, p);
				for (i = 0; i < nf; i++)
					p[idx[i]] += b[i];
				catacal_quasi_set_params(&t, p);
				c1 = cost(pts, n, &t);
				if (c1 >= 0.0 && c1 <= c0) {
					*q = t;
					lambda = lambda * 0.1 > 1e-12 ? lambda * 0.1 : 1e-12;
					ok = 1;
					break;
				}
			}
			lambda *= 10.0;
		}
		if (!ok || c0 - c1 <= 1e-12 * c0 + 1e-30) {
			if (ok)
				c0 = c1;
			it++;
			break;
		}
		c0 = c1;
	}
	*ssr = c0;
	*iters = it;
	/* the normal matrix at the solution (for the covariance) */
	for (i = 0; i < nf * nf; i++)
		ata[i] = 0.0;
	for (i = 0; i < n; i++) {
		double px[2];

		rc = jacobian_cols(q, pts[i].pw, idx, nf, jp, px);
		if (rc != CATACAL_OK)
			return rc;
		catacal__la_accumulate(ata, atb, jp, 0.0, 1.0, nf);
		catacal__la_accumulate(ata, atb, jp + nf, 0.0, 1.0, nf);
	}
	for (i = 0; i < nf; i++)
		for (j = 0; j < nf; j++)
			ata_out[i * nf + j] = ata[i * nf + j];
	return CATACAL_OK;
}

/* P(F > f) for F(d1, d2), d1 even: I_x(d2 / 2, d1 / 2), x = d2 / (d2 + d1 f). */
static double f_survival(double f, int d1, int d2)
{
	double x, a = 0.5 * d2, term = 1.0, sum = 1.0;
	int j;

	if (!(f > 0.0))
		return 1.0;
	x = d2 / (d2 + d1 * f);
	for (j = 1; j < d1 / 2; j++) {
		term *= (a + j - 1) / j * (1.0 - x);
		sum += term;
	}
	return exp(a * log(x)) * sum;
}

int catacal_quasi_fit(const struct catacal_point *pts, int n,
                      const struct catacal_quasi_fit_options *o, struct catacal_quasi *q,
                      struct catacal_quasi_fit_report *r)
{
	return catacal_quasi_fit_sources(pts, n, o, 0, q, r);
}

int catacal_quasi_fit_sources(const struct catacal_point *pts, int n,
                              const struct catacal_quasi_fit_options *o, int sources,
                              struct catacal_quasi *q, struct catacal_quasi_fit_report *r)
{
	int idx[CATACAL_QUASI_NPARAMS], nb = 0, nf, i, rc, it0 = 0, it1 = 0, ext;
	double ata[CATACAL_QUASI_NPARAMS * CATACAL_QUASI_NPARAMS], ssr0, ssr1, s2;
	struct catacal_quasi q0, q1;

	if (!pts || !o || !q || !r || n < 0 || o->max_iterations < 1 ||
	    o->max_iterations > 1000 || !(o->f_test_alpha > 0.0 && o->f_test_alpha < 1.0))
		return CATACAL_E_INVAL;
	for (i = 0; i < (int)sizeof *r; i++)
		((unsigned char *)r)[i] = 0;
	rc = catacal_quasi_check(q);
	if (rc != CATACAL_OK)
		return rc;
	for (i = 0; i < CATACAL_NPARAMS; i++)
		idx[nb++] = i;
	if (o->fit_aspect)
		idx[nb++] = CATACAL_P_ASPECT;
	if (o->fit_pattern_tilt) {
		idx[nb++] = CATACAL_P_TILT_X;
		idx[nb++] = CATACAL_P_TILT_Y;
	}
	nf = nb;
	if (o->fit_tilt) {
		idx[nf++] = CATACAL_Q_TILT_X;
		idx[nf++] = CATACAL_Q_TILT_Y;
	}
	if (o->fit_pinhole) {
		idx[nf++] = CATACAL_Q_PIN_X;
		idx[nf++] = CATACAL_Q_PIN_Y;
	}
	ext = nf - nb;
	if (2 * n <= nf)
		return CATACAL_E_SOLVE_FEW_POINTS;
	r->rms_start_px = 0.0;
	ssr0 = cost(pts, n, q);
	if (ssr0 < 0.0)
		return CATACAL_E_QUASI_NOCONVERGE;
	r->rms_start_px = cc_sqrt(ssr0 / (2.0 * n));
	/* the nested fit without the extension (the extension as given, normally none) */
	q0 = *q;
	if (o->fit_tilt)
		q0.tilt[0] = q0.tilt[1] = 0.0;
	if (o->fit_pinhole)
		q0.pinhole[0] = q0.pinhole[1] = 0.0;
	rc = lm(pts, n, idx, nb, o->max_iterations, &q0, &ssr0, &it0, ata);
	if (rc != CATACAL_OK)
		return rc;
	q1 = q0;
	ssr1 = ssr0;
	if (ext > 0) {
		rc = lm(pts, n, idx, nf, o->max_iterations, &q1, &ssr1, &it1, ata);
		if (rc != CATACAL_OK)
			return rc;
	}
	r->iterations = it0 + it1;
	r->nfree = nf;
	r->rms_px = cc_sqrt(ssr1 / (2.0 * n));
	if (catacal__la_spd_inverse(ata, nf))
		return CATACAL_E_SOLVE_SINGULAR;
	s2 = ssr1 / (2 * n - nf);
	for (i = 0; i < nf; i++)
		r->sd[idx[i]] = cc_sqrt(s2 * ata[i * nf + i]);
	if (ext > 0 && ssr1 > 0.0) {
		/* the errors of points on one line or circle are shared: with nu = sources - nf
		   independent errors instead of 2 n - nf, F nu / (2 n - nf) follows F(ext, nu)
		   (the Satterthwaite scaling of catacal_validate_fit_test()) */
		int dof = 2 * n - nf, nu = sources > 0 && sources < 2 * n ? sources - nf : dof;

		if (nu < 1)
			nu = 1;
		r->f_stat = ((ssr0 - ssr1) / ext) / (ssr1 / dof) * ((double)nu / dof);
		r->p_value = f_survival(r->f_stat, ext, nu);
		r->keep = r->p_value < o->f_test_alpha;
	} else {
		r->p_value = 1.0;
	}
	*q = r->keep ? q1 : q0;
	return CATACAL_OK;
}
