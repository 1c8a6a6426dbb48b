/*
 * Planar-target calibration (catacal/planar.h; DESIGN.md 7): many views of a flat board,
 * one pose per view, the hyperbolic model with pixel aspect and camera lens.
 *
 * The linear start needs no image-centre prior. A central camera whose mirror is a surface
 * of revolution about its axis images a point on the radial line through the centre in
 * the direction of (X_c, Y_c) (the aspect scales v, the radial part of the lens keeps the
 * direction; the tangential part breaks it slightly, which only the LM sees). For a board
 * point P_b = (x, y, 0) that makes m^T F (x, y, 1)^T = 0 with F = [e]_x-like 3 x 3 of rank
 * 2 whose left null vector is the centre, the "radial fundamental matrix" of Hartley and
 * Kang (PAMI 29(8), 2007). A pinhole camera has no such F (every F with H^T F skew fits):
 * the centre is found only because the mirror bends the rays, and it is as good as the
 * bending is strong. Each view's F is estimated linearly (normalised DLT), the centre is
 * the common left null vector of all of them, then refined by minimising the radial
 * misalignment of every view over the centre (a 2-D pattern search; each evaluation is
 * one 6 x 6 eigenproblem per view).
 *
 * With the centre fixed the radial rows of each pose follow linearly, the third row and
 * the scale from the orthonormality of a rotation's first two columns (two candidates,
 * the sign of (r31, r32)), t3 and a degree-4 polynomial of the radial profile jointly and
 * linearly (Scaramuzza, Martinelli, Siegwart, "A toolbox for easily calibrating
 * omnidirectional cameras", IROS 2006, section IV; their polynomial is here only a
 * stepping stone). The rays of that start give (xi, gamma) of the unified form of the
 * model: gamma is linear for a given xi, xi is searched on (0, 1). Then every pose again
 * from the model's rays (catacal_planar_pose()) and the joint Levenberg-Marquardt.
 *
 * Weak points: the start assumes square pixels and no lens (the LM frees them); a view
 * whose board covers a small patch of the image carries little of the centre (its F is
 * nearly that of a pinhole) but is weighted like the others in the first centre estimate;
 * the pattern search refines it. A mirror that is not a hyperboloid (OpenCV's xi > 1 on a
 * set) is fitted by the nearest hyperboloid plus the lens, and its residuals say so.
 */
#include <math.h>
#include <string.h>

#include "catacal/planar.h"
#include "catacal/solve.h"

#include "cmath.h"
#include "linalg.h"

#define NI CATACAL_PLANAR_NINTR
#define NE CATACAL_NPARAMS_EXT

/* Per-view state in the caller's workspace. */
struct vstate {
	double r[9], t[3];    /* pose */
	double rn[9], tn[3];  /* trial pose */
	double b[NI * 6];     /* J_intr^T J_pose */
	double c[36];         /* J_pose^T J_pose */
	double l[36];         /* Cholesky factor of the damped c */
	double y[6 * NI];     /* damped c^-1 b^T */
	double g[6];          /* J_pose^T e */
	double d[6];          /* step */
	double ssr;           /* sum of squared residuals */
	double sb;            /* board coordinate scale of the linear start, mm */
	double rms;           /* RMS, px, for the outlier rule */
	int n;                /* corners */
	int active;           /* in the fit */
	int rejected;         /* dropped by the outlier rule */
	int pad;
};

size_t catacal_planar_workspace_bytes(int nviews)
{
	if (nviews < 1 || nviews > CATACAL_PLANAR_MAX_VIEWS)
		return 0;
	return (size_t)nviews * sizeof(struct vstate);
}

void catacal_planar_options_default(struct catacal_planar_options *o)
{
	if (!o)
		return;
	o->init = 1;
	o->fit_aspect = 1;
	o->fit_radial = 1;
	o->fit_tangential = 0;
	o->fit_intrinsics = 1;
	o->lm_max_iter = 200;
	o->lm_ftol = 1e-12;
	o->reject_ratio = 3.0;
	o->min_views = 3;
}

static int is_flag(int v)
{
	return v == 0 || v == 1;
}

int catacal_planar_options_check(const struct catacal_planar_options *o)
{
	if (!o)
		return CATACAL_E_PLANAR;
	if (!is_flag(o->init) || !is_flag(o->fit_aspect) ||
	    !(o->fit_radial >= 0 && o->fit_radial <= CATACAL_PLANAR_RADIAL_K1) ||
	    !is_flag(o->fit_tangential) || !is_flag(o->fit_intrinsics))
		return CATACAL_E_PLANAR;
	if (o->init && !o->fit_intrinsics) /* a computed start is not a calibration */
		return CATACAL_E_PLANAR;
	if (o->lm_max_iter < 1 || o->lm_max_iter > 10000)
		return CATACAL_E_PLANAR;
	if (!(o->lm_ftol >= 0.0) || !cc_isfinite(o->lm_ftol))
		return CATACAL_E_PLANAR;
	if (!(o->reject_ratio == 0.0 || (o->reject_ratio > 1.0 && cc_isfinite(o->reject_ratio))))
		return CATACAL_E_PLANAR;
	if (o->min_views < 2 || o->min_views > CATACAL_PLANAR_MAX_VIEWS)
		return CATACAL_E_PLANAR;
	return CATACAL_OK;
}

/* ---- rotations ---- */

void catacal_planar_rotation(const double rot[3], double r[9])
{
	double th2 = rot[0] * rot[0] + rot[1] * rot[1] + rot[2] * rot[2];
	double a, b, th;
	double k[9];
	int i, j, l;

	if (th2 < 1e-16) { /* series: sin(th)/th and (1 - cos th)/th^2 */
		a = 1.0 - th2 / 6.0;
		b = 0.5 - th2 / 24.0;
	} else {
		th = cc_sqrt(th2);
		a = sin(th) / th;
		b = (1.0 - cos(th)) / th2;
	}
	k[0] = 0.0;     k[1] = -rot[2]; k[2] = rot[1];
	k[3] = rot[2];  k[4] = 0.0;     k[5] = -rot[0];
	k[6] = -rot[1]; k[7] = rot[0];  k[8] = 0.0;
	for (i = 0; i < 3; i++)
		for (j = 0; j < 3; j++) {
			double kk = 0.0;

			for (l = 0; l < 3; l++)
				kk += k[i * 3 + l] * k[l * 3 + j];
			r[i * 3 + j] = (i == j ? 1.0 : 0.0) + a * k[i * 3 + j] + b * kk;
		}
}

/* The rotation vector of a rotation matrix (the inverse of catacal_planar_rotation()). */
static void rot_log(const double r[9], double w[3])
{
	double c = 0.5 * (r[0] + r[4] + r[8] - 1.0);
	double v[3] = {r[7] - r[5], r[2] - r[6], r[3] - r[1]};
	double s = 0.5 * cc_sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
	double th;
	int i;

	c = c > 1.0 ? 1.0 : (c < -1.0 ? -1.0 : c);
	th = atan2(s, c);
	if (s > 1e-6) {
		for (i = 0; i < 3; i++)
			w[i] = v[i] * th / (2.0 * s);
	} else if (c > 0.0) { /* near identity */
		for (i = 0; i < 3; i++)
			w[i] = 0.5 * v[i];
	} else { /* near pi: the axis from (R + I) / 2 = a a^T */
		double d[3] = {0.5 * (r[0] + 1.0), 0.5 * (r[4] + 1.0), 0.5 * (r[8] + 1.0)};
		int big = d[0] > d[1] ? (d[0] > d[2] ? 0 : 2) : (d[1] > d[2] ? 1 : 2);
		double a[3], n;

		a[big] = cc_sqrt(d[big] > 0.0 ? d[big] : 0.0);
		for (i = 0; i < 3; i++)
			if (i != big)
				a[i] = 0.5 * (r[i * 3 + big] + r[big * 3 + i]) / (2.0 * a[big]);
		n = cc_sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2]);
		for (i = 0; i < 3; i++)
			w[i] = a[i] / n * th;
		/* the sign of the axis from the small antisymmetric part */
		if (w[0] * v[0] + w[1] * v[1] + w[2] * v[2] < 0.0)
			for (i = 0; i < 3; i++)
				w[i] = -w[i];
	}
}

/* r <- the rotation nearest to r (Frobenius): r (r^T r)^(-1/2). @return 0 or -1. */
static int rot_nearest(double r[9])
{
	double mtm[9], w[3], v[9], is[9], out[9];
	int i, j, l;

	for (i = 0; i < 3; i++)
		for (j = 0; j < 3; j++) {
			double s = 0.0;

			for (l = 0; l < 3; l++)
				s += r[l * 3 + i] * r[l * 3 + j];
			mtm[i * 3 + j] = s;
		}
	if (catacal__la_sym_eigen(mtm, 3, w, v) != 0 || !(w[0] > 1e-12 * w[2]))
		return -1;
	for (i = 0; i < 3; i++)
		for (j = 0; j < 3; j++) {
			double s = 0.0;

			for (l = 0; l < 3; l++)
				s += v[i * 3 + l] * v[j * 3 + l] / cc_sqrt(w[l]);
			is[i * 3 + j] = s;
		}
	for (i = 0; i < 3; i++)
		for (j = 0; j < 3; j++) {
			double s = 0.0;

			for (l = 0; l < 3; l++)
				s += r[i * 3 + l] * is[l * 3 + j];
			out[i * 3 + j] = s;
		}
	memcpy(r, out, sizeof out);
	return 0;
}

/* r <- Rot(w) r */
static void rot_left(const double w[3], const double r[9], double out[9])
{
	double e[9];
	int i, j, l;

	catacal_planar_rotation(w, e);
	for (i = 0; i < 3; i++)
		for (j = 0; j < 3; j++) {
			double s = 0.0;

			for (l = 0; l < 3; l++)
				s += e[i * 3 + l] * r[l * 3 + j];
			out[i * 3 + j] = s;
		}
}

/* ---- the intrinsics q = (u0, v0, xi, gamma, aspect, k1, k2, p1, p2) ---- */

static int intr_valid(const double q[NI])
{
	int i;

	for (i = 0; i < NI; i++)
		if (!cc_isfinite(q[i]))
			return 0;
	return q[CATACAL_PLANAR_XI] > 1e-6 && q[CATACAL_PLANAR_XI] < 1.0 - 1e-9 &&
	       q[CATACAL_PLANAR_GAMMA] > 0.0 && q[CATACAL_PLANAR_ASPECT] > 0.0;
}

static void intr_to_model(const double q[NI], struct catacal_model *m)
{
	double xi = q[CATACAL_PLANAR_XI];

	memset(m, 0, sizeof *m);
	m->u0 = q[CATACAL_PLANAR_U0];
	m->v0 = q[CATACAL_PLANAR_V0];
	m->k = 1.0 + 1.0 / cc_sqrt(1.0 - xi * xi);
	m->alpha = q[CATACAL_PLANAR_GAMMA] * (m->k - 1.0);
	m->aspect = q[CATACAL_PLANAR_ASPECT];
	{ /* the lens of q is on the unified plane, x_u = (k - 1) x (see lens_scale) */
		double km1 = m->k - 1.0;

		m->lens[CATACAL_LENS_K1] = q[CATACAL_PLANAR_K1] * km1 * km1;
		m->lens[CATACAL_LENS_K2] = q[CATACAL_PLANAR_K2] * km1 * km1 * km1 * km1;
		m->lens[CATACAL_LENS_P1] = q[CATACAL_PLANAR_P1] * km1;
		m->lens[CATACAL_LENS_P2] = q[CATACAL_PLANAR_P2] * km1;
	}
}

/* q from a model; CATACAL_OK or a model code. */
static int intr_from_model(const struct catacal_model *m, double q[NI])
{
	int rc = catacal_model_check(m);

	if (rc)
		return rc;
	q[CATACAL_PLANAR_U0] = m->u0;
	q[CATACAL_PLANAR_V0] = m->v0;
	q[CATACAL_PLANAR_XI] = cc_sqrt(m->k * (m->k - 2.0)) / (m->k - 1.0);
	q[CATACAL_PLANAR_GAMMA] = m->alpha / (m->k - 1.0);
	q[CATACAL_PLANAR_ASPECT] = m->aspect;
	{
		double km1 = m->k - 1.0;

		q[CATACAL_PLANAR_K1] = m->lens[CATACAL_LENS_K1] / (km1 * km1);
		q[CATACAL_PLANAR_K2] = m->lens[CATACAL_LENS_K2] / (km1 * km1 * km1 * km1);
		q[CATACAL_PLANAR_P1] = m->lens[CATACAL_LENS_P1] / km1;
		q[CATACAL_PLANAR_P2] = m->lens[CATACAL_LENS_P2] / km1;
	}
	return CATACAL_OK;
}

static void pose_apply(const double r[9], const double t[3], const double pb[3], double pc[3],
                       double rx[3])
{
	int i;

	for (i = 0; i < 3; i++) {
		rx[i] = r[i * 3] * pb[0] + r[i * 3 + 1] * pb[1] + r[i * 3 + 2] * pb[2];
		pc[i] = rx[i] + t[i];
	}
}

/*
 * Project a point @p pb of a target (a board: z = 0; the cylinder: its R_w point) seen
 * with pose (r, t); with @p ji (2 x NI) and @p jpose (2 x 6) the Jacobians in the LM
 * parameters (the pose perturbed on the left: R <- Rot(d) R, t <- t + dt).
 */
static int proj3(const struct catacal_model *m, const double r[9], const double t[3],
                 const double pb[3], double px[2], double ji[2 * NI], double jpose[12])
{
	double pc[3], rx[3], jp[2 * NE], jx[6];
	int rc, i;

	pose_apply(r, t, pb, pc, rx);
	if (!ji)
		return catacal_model_project_mirror(m, pc, px);
	rc = catacal_model_project_jacobian_ext(m, pc, px, jp, jx);
	if (rc)
		return rc;
	{
		double k = m->k, a = m->alpha, as = m->aspect;
		double xi = cc_sqrt(k * (k - 2.0)) / (k - 1.0), gam = a / (k - 1.0);
		double om = 1.0 - xi * xi, dk = xi / (om * cc_sqrt(om));
		double rho = cc_sqrt(pc[0] * pc[0] + pc[1] * pc[1] + pc[2] * pc[2]);
		double den = cc_sqrt(k * (k - 2.0)) * rho - (k - 1.0) * pc[2];
		double xn = pc[0] / den, yn = pc[1] / den, r2 = xn * xn + yn * yn;

		for (i = 0; i < 2; i++) {
			const double *row = jp + i * NE;
			double *o = ji + i * NI;

			o[CATACAL_PLANAR_U0] = row[CATACAL_P_U0];
			o[CATACAL_PLANAR_V0] = row[CATACAL_P_V0];
			o[CATACAL_PLANAR_XI] = (row[CATACAL_P_K] + gam * row[CATACAL_P_ALPHA]) * dk;
			o[CATACAL_PLANAR_GAMMA] = (k - 1.0) * row[CATACAL_P_ALPHA];
			o[CATACAL_PLANAR_ASPECT] = row[CATACAL_P_ASPECT];
		}
		/* d px / d(model lens), then to the unified-plane coefficients of q: model
		 * lens = q (k - 1)^(2, 4, 1, 1), which also moves with xi through k */
		double lj[2][4] = {{a * xn * r2, a * xn * r2 * r2, a * 2.0 * xn * yn,
		                    a * (r2 + 2.0 * xn * xn)},
		                   {as * a * yn * r2, as * a * yn * r2 * r2,
		                    as * a * (r2 + 2.0 * yn * yn), as * a * 2.0 * xn * yn}};
		double km1 = k - 1.0, sc[4], dsc[4];

		sc[0] = km1 * km1;
		sc[1] = sc[0] * sc[0];
		sc[2] = sc[3] = km1;
		dsc[0] = 2.0 * km1;
		dsc[1] = 4.0 * km1 * km1 * km1;
		dsc[2] = dsc[3] = 1.0;
		for (i = 0; i < 2; i++) {
			double *o = ji + i * NI;
			int l;

			for (l = 0; l < 4; l++) {
				o[CATACAL_PLANAR_K1 + l] = lj[i][l] * sc[l];
				o[CATACAL_PLANAR_XI] += lj[i][l] * (m->lens[l] / sc[l]) * dsc[l] * dk;
			}
		}
	}
	for (i = 0; i < 2; i++) {
		const double *j = jx + i * 3;
		double *o = jpose + i * 6;

		/* d(j . (d x Rx))/dd = Rx x j */
		o[0] = rx[1] * j[2] - rx[2] * j[1];
		o[1] = rx[2] * j[0] - rx[0] * j[2];
		o[2] = rx[0] * j[1] - rx[1] * j[0];
		o[3] = j[0];
		o[4] = j[1];
		o[5] = j[2];
	}
	return CATACAL_OK;
}

/* proj3() of board point (x, y, 0) */
static int proj(const struct catacal_model *m, const double r[9], const double t[3], double x,
                double y, double px[2], double ji[2 * NI], double jpose[12])
{
	const double pb[3] = {x, y, 0.0};

	return proj3(m, r, t, pb, px, ji, jpose);
}

int catacal_planar_project(const struct catacal_model *m,
                           const struct catacal_planar_pose *pose, double x, double y,
                           double px[2])
{
	struct catacal_model mm;
	double r[9];

	if (px)
		px[0] = px[1] = 0.0;
	if (!m || !pose || !px)
		return CATACAL_E_INVAL;
	mm = *m;
	mm.dx = mm.dy = mm.dz = mm.psi = mm.tilt_x = mm.tilt_y = 0.0;
	catacal_planar_rotation(pose->rot, r);
	return proj(&mm, r, pose->t, x, y, px, NULL, NULL);
}

/* ---- input ---- */

static int obs_check(const struct catacal_planar_obs *obs, int n, int nviews)
{
	int i;

	if (!obs || n < 1 || nviews < 1 || nviews > CATACAL_PLANAR_MAX_VIEWS)
		return CATACAL_E_INVAL;
	for (i = 0; i < n; i++) {
		if (obs[i].view < 0 || obs[i].view >= nviews)
			return CATACAL_E_INVAL;
		if (!cc_isfinite(obs[i].x) || !cc_isfinite(obs[i].y) || !cc_isfinite(obs[i].u) ||
		    !cc_isfinite(obs[i].v))
			return CATACAL_E_NONFINITE;
	}
	return CATACAL_OK;
}

/* ---- pose of one view on fixed intrinsics ---- */

/* Smallest eigenvector of a symmetric n x n matrix (destroyed). @return 0 or -1. */
static int smallest_eigvec(double *a, int n, double *vec, double *w0, double *w1)
{
	double w[CATACAL__LA_MAX], v[CATACAL__LA_MAX * CATACAL__LA_MAX];
	int i;

	if (catacal__la_sym_eigen(a, n, w, v) != 0)
		return -1;
	for (i = 0; i < n; i++)
		vec[i] = v[i * n];
	if (w0)
		*w0 = w[0];
	if (w1)
		*w1 = w[1];
	return 0;
}

/* Pose-only LM on one view; r, t in/out. @return CATACAL_OK or a code; *ssr the cost. */
static int pose_lm(const struct catacal_planar_obs *obs, int n, int view,
                   const struct catacal_model *m, double r[9], double t[3], double *ssr_out,
                   int *cnt_out)
{
	double lambda = 1e-3, ssr = 0.0;
	int iter, i, cnt = 0;

	for (iter = 0; iter < 100; iter++) {
		double c[36], g[6], px[2], ji[2 * NI], jp[12];
		int a, b, try_;

		memset(c, 0, sizeof c);
		memset(g, 0, sizeof g);
		ssr = 0.0;
		cnt = 0;
		for (i = 0; i < n; i++) {
			int rc;

			if (obs[i].view != view)
				continue;
			rc = proj(m, r, t, obs[i].x, obs[i].y, px, ji, jp);
			if (rc)
				return CATACAL_E_PLANAR_INVISIBLE;
			{
				double e[2] = {obs[i].u - px[0], obs[i].v - px[1]};

				ssr += e[0] * e[0] + e[1] * e[1];
				catacal__la_accumulate(c, g, jp, e[0], 1.0, 6);
				catacal__la_accumulate(c, g, jp + 6, e[1], 1.0, 6);
			}
			cnt++;
		}
		for (try_ = 0; try_ < 30; try_++) {
			double l[36], d[6], rn[9], tn[3], s2 = 0.0;
			int ok = 1;

			memcpy(l, c, sizeof l);
			for (a = 0; a < 6; a++)
				l[a * 6 + a] += lambda * (c[a * 6 + a] > 0.0 ? c[a * 6 + a] : 1.0);
			if (catacal__la_cholesky(l, 6) != 0) {
				lambda *= 10.0;
				continue;
			}
			memcpy(d, g, sizeof d);
			catacal__la_cholesky_solve(l, 6, d);
			rot_left(d, r, rn);
			for (b = 0; b < 3; b++)
				tn[b] = t[b] + d[3 + b];
			for (i = 0; i < n && ok; i++) {
				if (obs[i].view != view)
					continue;
				if (proj(m, rn, tn, obs[i].x, obs[i].y, px, NULL, NULL) != CATACAL_OK) {
					ok = 0;
					break;
				}
				s2 += (obs[i].u - px[0]) * (obs[i].u - px[0]) +
				      (obs[i].v - px[1]) * (obs[i].v - px[1]);
			}
			if (ok && s2 <= ssr) {
				double rel = (ssr - s2) / (ssr > 0.0 ? ssr : 1.0);

				memcpy(r, rn, sizeof rn);
				memcpy(t, tn, sizeof tn);
				lambda = lambda * 0.1 > 1e-12 ? lambda * 0.1 : 1e-12;
				ssr = s2;
				if (rel < 1e-14 || s2 == 0.0)
					goto done;
				break;
			}
			lambda *= 10.0;
		}
		if (try_ == 30)
			break; /* no step lowers the cost: at the minimum to round-off */
	}
done:
	if (ssr_out)
		*ssr_out = ssr;
	if (cnt_out)
		*cnt_out = cnt;
	return CATACAL_OK;
}

int catacal_planar_pose(const struct catacal_planar_obs *obs, int n, int view,
                        const struct catacal_model *m, struct catacal_planar_pose *pose,
                        double *rms_px)
{
	struct catacal_model mm;
	double ata[81], atb[9], h[9], hh[9], r[9], t[3];
	double cx = 0.0, cy = 0.0, sc = 0.0, lam, vote = 0.0, ssr;
	int i, j, cnt = 0, rc;

	if (rms_px)
		*rms_px = -1.0;
	if (!obs || !m || !pose || n < 1 || view < 0)
		return CATACAL_E_INVAL;
	rc = catacal_model_check(m);
	if (rc)
		return rc;
	mm = *m;
	mm.dx = mm.dy = mm.dz = mm.psi = mm.tilt_x = mm.tilt_y = 0.0;
	for (i = 0; i < n; i++) {
		if (obs[i].view != view)
			continue;
		if (!cc_isfinite(obs[i].x) || !cc_isfinite(obs[i].y) || !cc_isfinite(obs[i].u) ||
		    !cc_isfinite(obs[i].v))
			return CATACAL_E_NONFINITE;
		cx += obs[i].x;
		cy += obs[i].y;
		cnt++;
	}
	if (cnt < 4)
		return CATACAL_E_PLANAR_FEW_CORNERS;
	cx /= cnt;
	cy /= cnt;
	for (i = 0; i < n; i++)
		if (obs[i].view == view)
			sc += cc_sqrt((obs[i].x - cx) * (obs[i].x - cx) +
			              (obs[i].y - cy) * (obs[i].y - cy));
	sc = sc / cnt;
	if (!(sc > 0.0))
		return CATACAL_E_PLANAR_INIT;
	/* d x (H p) = 0 for the ray d of each corner, p = ((x - cx) / sc, (y - cy) / sc, 1) */
	memset(ata, 0, sizeof ata);
	memset(atb, 0, sizeof atb);
	for (i = 0; i < n; i++) {
		double d[3], p[3], row[9];
		int a, b;

		if (obs[i].view != view)
			continue;
		if (catacal_model_backproject(&mm, obs[i].u, obs[i].v, d) != CATACAL_OK)
			return CATACAL_E_PLANAR_INIT;
		p[0] = (obs[i].x - cx) / sc;
		p[1] = (obs[i].y - cy) / sc;
		p[2] = 1.0;
		for (a = 0; a < 3; a++) { /* row a of [d]_x H p: d_{a+1} (H p)_{a+2} - ... */
			int a1 = (a + 1) % 3, a2 = (a + 2) % 3;

			for (b = 0; b < 9; b++)
				row[b] = 0.0;
			for (b = 0; b < 3; b++) {
				row[a2 * 3 + b] = d[a1] * p[b];
				row[a1 * 3 + b] = -d[a2] * p[b];
			}
			catacal__la_accumulate(ata, atb, row, 0.0, 1.0, 9);
		}
	}
	if (smallest_eigvec(ata, 9, hh, NULL, NULL) != 0)
		return CATACAL_E_PLANAR_INIT;
	/* undo the normalisation: H = Hn T, T p_mm = p_n */
	for (i = 0; i < 3; i++) {
		h[i * 3] = hh[i * 3] / sc;
		h[i * 3 + 1] = hh[i * 3 + 1] / sc;
		h[i * 3 + 2] = hh[i * 3 + 2] - (hh[i * 3] * cx + hh[i * 3 + 1] * cy) / sc;
	}
	for (i = 0; i < n; i++) {
		double d[3], q[3];

		if (obs[i].view != view)
			continue;
		catacal_model_backproject(&mm, obs[i].u, obs[i].v, d);
		for (j = 0; j < 3; j++)
			q[j] = h[j * 3] * obs[i].x + h[j * 3 + 1] * obs[i].y + h[j * 3 + 2];
		vote += (d[0] * q[0] + d[1] * q[1] + d[2] * q[2]) > 0.0 ? 1.0 : -1.0;
	}
	{
		double n1 = cc_sqrt(h[0] * h[0] + h[3] * h[3] + h[6] * h[6]);
		double n2 = cc_sqrt(h[1] * h[1] + h[4] * h[4] + h[7] * h[7]);

		if (!(n1 > 0.0 && n2 > 0.0))
			return CATACAL_E_PLANAR_INIT;
		lam = (vote < 0.0 ? -2.0 : 2.0) / (n1 + n2);
	}
	for (i = 0; i < 3; i++) {
		r[i * 3] = lam * h[i * 3];
		r[i * 3 + 1] = lam * h[i * 3 + 1];
		t[i] = lam * h[i * 3 + 2];
	}
	r[2] = r[3] * r[7] - r[6] * r[4];
	r[5] = r[6] * r[1] - r[0] * r[7];
	r[8] = r[0] * r[4] - r[3] * r[1];
	if (rot_nearest(r) != 0)
		return CATACAL_E_PLANAR_INIT;
	rc = pose_lm(obs, n, view, &mm, r, t, &ssr, &cnt);
	if (rc)
		return rc;
	rot_log(r, pose->rot);
	memcpy(pose->t, t, sizeof t);
	if (rms_px)
		*rms_px = cc_sqrt(ssr / cnt);
	return CATACAL_OK;
}

/* ---- the linear start ---- */

/* The radial misalignment of view v for centre (u0, v0): the 6-vector h of the radial
 * rows [r11 r12 t1; r21 r22 t2] (board coordinates divided by @p sb), and the ratio of the
 * two smallest eigenvalues of its normal matrix. */
static int radial_fit(const struct catacal_planar_obs *obs, int n, int view, double u0,
                      double v0, double sb, double h[6], double *cost)
{
	double ata[36], atb[6], w0, w1, vote = 0.0;
	int i, cnt = 0;

	memset(ata, 0, sizeof ata);
	memset(atb, 0, sizeof atb);
	for (i = 0; i < n; i++) {
		double mu, mv, rr, row[6], x, y;

		if (obs[i].view != view)
			continue;
		mu = obs[i].u - u0;
		mv = obs[i].v - v0;
		rr = cc_sqrt(mu * mu + mv * mv);
		if (!(rr > 1e-9))
			continue;
		mu /= rr;
		mv /= rr;
		x = obs[i].x / sb;
		y = obs[i].y / sb;
		/* mu (h2 . p) - mv (h1 . p) = 0 */
		row[0] = -mv * x;
		row[1] = -mv * y;
		row[2] = -mv;
		row[3] = mu * x;
		row[4] = mu * y;
		row[5] = mu;
		catacal__la_accumulate(ata, atb, row, 0.0, 1.0, 6);
		cnt++;
	}
	if (cnt < 6 || smallest_eigvec(ata, 6, h, &w0, &w1) != 0 || !(w1 > 0.0))
		return -1;
	for (i = 0; i < n; i++) {
		double x, y;

		if (obs[i].view != view)
			continue;
		x = obs[i].x / sb;
		y = obs[i].y / sb;
		vote += ((obs[i].u - u0) * (h[0] * x + h[1] * y + h[2]) +
		         (obs[i].v - v0) * (h[3] * x + h[4] * y + h[5])) > 0.0 ? 1.0 : -1.0;
	}
	if (vote < 0.0)
		for (i = 0; i < 6; i++)
			h[i] = -h[i];
	/* the smallest eigenvalue alone would prefer a centre at infinity, where every
	 * direction is the same and h2 = 0 fits any board (a 3-D null space); its ratio to
	 * the next one measures how well one radial pose stands out */
	*cost = w0 / w1;
	return 0;
}

static double centre_cost(const struct catacal_planar_obs *obs, int n,
                          const struct vstate *vs, int nviews, double u0,
                          double v0)
{
	double total = 0.0, h[6], c;
	int v;

	for (v = 0; v < nviews; v++) {
		if (!vs[v].active)
			continue;
		if (radial_fit(obs, n, v, u0, v0, vs[v].sb, h, &c) != 0)
			return 1e300;
		total += c;
	}
	return total;
}

/* The centre: the common left null vector of every view's F, refined by pattern search. */
static int init_centre(const struct catacal_planar_obs *obs, int n, struct vstate *vs,
                       int nviews, double centre[2])
{
	double mu = 0.0, mv = 0.0, ms = 0.0, msum[9], cn[3], step, best;
	int i, v, cnt = 0, views = 0, iter;

	for (i = 0; i < n; i++)
		if (vs[obs[i].view].active) {
			mu += obs[i].u;
			mv += obs[i].v;
			cnt++;
		}
	if (cnt < 1)
		return -1;
	mu /= cnt;
	mv /= cnt;
	for (i = 0; i < n; i++)
		if (vs[obs[i].view].active)
			ms += cc_sqrt((obs[i].u - mu) * (obs[i].u - mu) + (obs[i].v - mv) * (obs[i].v - mv));
	ms /= cnt;
	if (!(ms > 0.0))
		return -1;
	memset(msum, 0, sizeof msum);
	for (v = 0; v < nviews; v++) {
		double ata[81], atb[9], f[9], bx = 0.0, by = 0.0, bs = 0.0, nrm = 0.0;
		int a, b, c, k = 0;

		if (!vs[v].active)
			continue;
		for (i = 0; i < n; i++)
			if (obs[i].view == v) {
				bx += obs[i].x;
				by += obs[i].y;
				k++;
			}
		bx /= k;
		by /= k;
		for (i = 0; i < n; i++)
			if (obs[i].view == v)
				bs += cc_sqrt((obs[i].x - bx) * (obs[i].x - bx) +
				              (obs[i].y - by) * (obs[i].y - by));
		bs /= k;
		vs[v].sb = bs > 0.0 ? bs : 1.0;
		if (!(bs > 0.0))
			continue;
		memset(ata, 0, sizeof ata);
		memset(atb, 0, sizeof atb);
		for (i = 0; i < n; i++) {
			double m3[3], p3[3], row[9];

			if (obs[i].view != v)
				continue;
			m3[0] = (obs[i].u - mu) / ms;
			m3[1] = (obs[i].v - mv) / ms;
			m3[2] = 1.0;
			p3[0] = (obs[i].x - bx) / bs;
			p3[1] = (obs[i].y - by) / bs;
			p3[2] = 1.0;
			for (a = 0; a < 3; a++)
				for (b = 0; b < 3; b++)
					row[a * 3 + b] = m3[a] * p3[b];
			catacal__la_accumulate(ata, atb, row, 0.0, 1.0, 9);
		}
		if (smallest_eigvec(ata, 9, f, NULL, NULL) != 0)
			continue;
		for (a = 0; a < 9; a++)
			nrm += f[a] * f[a];
		nrm = cc_sqrt(nrm);
		for (a = 0; a < 3; a++)
			for (b = 0; b < 3; b++) {
				double s = 0.0;

				for (c = 0; c < 3; c++)
					s += f[a * 3 + c] * f[b * 3 + c];
				msum[a * 3 + b] += s / (nrm * nrm);
			}
		views++;
	}
	if (views < 1 || smallest_eigvec(msum, 3, cn, NULL, NULL) != 0 || !(cc_fabs(cn[2]) > 1e-12))
		return -1;
	centre[0] = mu + ms * cn[0] / cn[2];
	centre[1] = mv + ms * cn[1] / cn[2];
	if (!cc_isfinite(centre[0]) || !cc_isfinite(centre[1]))
		return -1;
	/* pattern search on the radial misalignment, from the F estimate and from the
	 * corners' centroid (corners seen in a mirror surround its axis); the better wins */
	{
		double start[2][2] = {{centre[0], centre[1]}, {mu, mv}}, bestc = 1e300;
		int s0;

		for (s0 = 0; s0 < 2; s0++) {
			double c0[2] = {start[s0][0], start[s0][1]};

			best = centre_cost(obs, n, vs, nviews, c0[0], c0[1]);
			step = 0.05 * ms;
			for (iter = 0; iter < 400 && step > 1e-4 * ms; iter++) {
				const int du[4] = {1, -1, 0, 0}, dv[4] = {0, 0, 1, -1};
				int d, moved = 0;

				for (d = 0; d < 4; d++) {
					double cu = c0[0] + step * du[d], cvv = c0[1] + step * dv[d];
					double c = centre_cost(obs, n, vs, nviews, cu, cvv);

					if (c < best) {
						best = c;
						c0[0] = cu;
						c0[1] = cvv;
						moved = 1;
						break;
					}
				}
				if (!moved)
					step *= 0.5;
			}
			if (best < bestc) {
				bestc = best;
				centre[0] = c0[0];
				centre[1] = c0[1];
			}
		}
		best = bestc;
	}
	return best < 1e300 ? 0 : -1;
}

/* One view's pose candidates from its radial rows (Scaramuzza's step): 0 .. 2 written. */
static int pose_candidates(const double hs[6], double sb, double r[2][9], double t[2][3])
{
	double h1[3] = {hs[0] / sb, hs[1] / sb, hs[2]}, h2[3] = {hs[3] / sb, hs[4] / sb, hs[5]};
	double a = h1[0] * h1[0] + h2[0] * h2[0], b = h1[1] * h1[1] + h2[1] * h2[1];
	double p = h1[0] * h1[1] + h2[0] * h2[1], dd = a * b - p * p, mu, disc, r31, r32, lam;
	int s;

	disc = (a + b) * (a + b) - 4.0 * dd;
	disc = disc > 0.0 ? disc : 0.0;
	if (!(a + b > 0.0))
		return 0;
	mu = 2.0 / ((a + b) + cc_sqrt(disc)); /* the smaller root of dd mu^2 - (a+b) mu + 1 */
	lam = cc_sqrt(mu);
	r31 = 1.0 - mu * a;
	r32 = 1.0 - mu * b;
	r31 = cc_sqrt(r31 > 0.0 ? r31 : 0.0);
	r32 = cc_sqrt(r32 > 0.0 ? r32 : 0.0);
	if (p > 0.0) /* r31 r32 = -mu p */
		r32 = -r32;
	for (s = 0; s < 2; s++) {
		double sg = s ? -1.0 : 1.0, *rr = r[s];

		rr[0] = lam * h1[0];
		rr[1] = lam * h1[1];
		rr[3] = lam * h2[0];
		rr[4] = lam * h2[1];
		rr[6] = sg * r31;
		rr[7] = sg * r32;
		rr[2] = rr[3] * rr[7] - rr[6] * rr[4];
		rr[5] = rr[6] * rr[1] - rr[0] * rr[7];
		rr[8] = rr[0] * rr[4] - rr[3] * rr[1];
		t[s][0] = lam * h1[2];
		t[s][1] = lam * h2[2];
		t[s][2] = 0.0;
	}
	return 2;
}

/* The polynomial rows of one view with pose candidate (r, t3 unknown): accumulate the
 * normal equations of (b0, b2, b3, b4, t3). */
static void poly_accumulate(const struct catacal_planar_obs *obs, int n, int view,
                            const double r[9], const double t[3], double u0, double v0,
                            double rs, double ata[25], double atb[5], double *yy)
{
	int i;

	for (i = 0; i < n; i++) {
		double xc, yc, z0, rho, rr, q, row[5];

		if (obs[i].view != view)
			continue;
		xc = r[0] * obs[i].x + r[1] * obs[i].y + t[0];
		yc = r[3] * obs[i].x + r[4] * obs[i].y + t[1];
		z0 = r[6] * obs[i].x + r[7] * obs[i].y;
		rho = cc_sqrt(xc * xc + yc * yc);
		rr = cc_sqrt((obs[i].u - u0) * (obs[i].u - u0) + (obs[i].v - v0) * (obs[i].v - v0));
		if (!(rr > 1e-9))
			continue;
		q = rr / rs;
		/* r (z0 + t3) = rho f(r), divided by r: t3 - rho f / r = -z0 */
		row[0] = -rho / rr;
		row[1] = -rho * q * q / rr;
		row[2] = -rho * q * q * q / rr;
		row[3] = -rho * q * q * q * q / rr;
		row[4] = 1.0;
		catacal__la_accumulate(ata, atb, row, -z0, 1.0, 5);
		*yy += z0 * z0;
	}
}

/* cov(Z_c / rho_xy, image radius) over a view's corners. */
static double elevation_slope(const struct catacal_planar_obs *obs, int n, int view,
                              const double r[9], const double t[3], const double centre[2])
{
	double se = 0.0, sr = 0.0, ser = 0.0;
	int i, cnt = 0;

	for (i = 0; i < n; i++) {
		double pc[3], rx[3], e, rr;

		if (obs[i].view != view)
			continue;
		pose_apply(r, t, (const double[3]){obs[i].x, obs[i].y, 0.0}, pc, rx);
		e = pc[2] / cc_sqrt(pc[0] * pc[0] + pc[1] * pc[1] + 1e-300);
		rr = cc_sqrt((obs[i].u - centre[0]) * (obs[i].u - centre[0]) +
		             (obs[i].v - centre[1]) * (obs[i].v - centre[1]));
		se += e;
		sr += rr;
		ser += e * rr;
		cnt++;
	}
	return cnt ? ser / cnt - (se / cnt) * (sr / cnt) : 0.0;
}

/* The other candidate of pose_candidates(): (r31, r32) negated. */
static void candidate_flip(double r[9])
{
	r[6] = -r[6];
	r[7] = -r[7];
	r[2] = r[3] * r[7] - r[6] * r[4];
	r[5] = r[6] * r[1] - r[0] * r[7];
	r[8] = r[0] * r[4] - r[3] * r[1];
}

/* The polynomial shared by the active views and each view's t3 (set in vs[].t[2]), t3
 * eliminated per view (Schur). @return the residual sum of squares (mm^2), 1e300 if
 * singular; *out receives it too. */
static double joint_poly(const struct catacal_planar_obs *obs, int n, struct vstate *vs,
                         int nviews, const double centre[2], double rs, double *out)
{
	double nbb[16], nbr[4], bcoef[4], total = 0.0;
	int v, a, b;

	memset(nbb, 0, sizeof nbb);
	memset(nbr, 0, sizeof nbr);
	*out = 1e300;
	for (v = 0; v < nviews; v++) {
		double ata[25], atb[5], yy = 0.0;

		if (!vs[v].active)
			continue;
		memset(ata, 0, sizeof ata);
		memset(atb, 0, sizeof atb);
		poly_accumulate(obs, n, v, vs[v].r, vs[v].t, centre[0], centre[1], rs, ata, atb,
		                &yy);
		if (!(ata[24] > 0.0))
			return 1e300;
		for (a = 0; a < 4; a++) {
			for (b = 0; b < 4; b++)
				nbb[a * 4 + b] += ata[a * 5 + b] - ata[a * 5 + 4] * ata[b * 5 + 4] / ata[24];
			nbr[a] += atb[a] - ata[a * 5 + 4] * atb[4] / ata[24];
		}
		total += yy - atb[4] * atb[4] / ata[24];
	}
	memcpy(bcoef, nbr, sizeof bcoef);
	if (catacal__la_solve(nbb, 4, bcoef) != 0)
		return 1e300;
	for (a = 0; a < 4; a++)
		total -= nbr[a] * bcoef[a];
	for (v = 0; v < nviews; v++) {
		double ata[25], atb[5], yy = 0.0;

		if (!vs[v].active)
			continue;
		memset(ata, 0, sizeof ata);
		memset(atb, 0, sizeof atb);
		poly_accumulate(obs, n, v, vs[v].r, vs[v].t, centre[0], centre[1], rs, ata, atb, &yy);
		vs[v].t[2] = atb[4];
		for (a = 0; a < 4; a++)
			vs[v].t[2] -= ata[a * 5 + 4] * bcoef[a];
		vs[v].t[2] /= ata[24];
	}
	*out = total;
	return total;
}

/* The unified (xi, gamma) and, with @p lens, the radial lens (k1, k2 on the unified plane)
 * that best map the start's rays to the radii: r = gamma D(g), g = sqrt(1 - dz^2) /
 * (xi - dz) for unit rays (dz their Z), D(g) = g (1 + k1 g^2 + k2 g^4). For a given xi
 * that is linear in (gamma, gamma k1, gamma k2). @p c receives (gamma, k1, k2).
 * @return the sum of squared radius errors (px^2), 1e300 where a ray is beyond xi, the
 * system is singular or the lens leaves the model's limits. */
static double xi_cost(const struct catacal_planar_obs *obs, int n, const struct vstate *vs,
                      const double centre[2], double xi, int lens, double c[3])
{
	double ata[9], atb[3], srr = 0.0, x[3], a[9], cost, km1;
	int i, nl = lens ? 3 : 1;

	memset(ata, 0, sizeof ata);
	memset(atb, 0, sizeof atb);
	for (i = 0; i < n; i++) {
		const struct vstate *p = &vs[obs[i].view];
		double pc[3], rx[3], nrm, dz, g, rr, row[3];

		if (!p->active)
			continue;
		pose_apply(p->r, p->t, (const double[3]){obs[i].x, obs[i].y, 0.0}, pc, rx);
		nrm = cc_sqrt(pc[0] * pc[0] + pc[1] * pc[1] + pc[2] * pc[2]);
		dz = pc[2] / nrm;
		if (!(xi - dz > 1e-9))
			return 1e300;
		rr = cc_sqrt((obs[i].u - centre[0]) * (obs[i].u - centre[0]) +
		             (obs[i].v - centre[1]) * (obs[i].v - centre[1]));
		g = cc_sqrt(1.0 - dz * dz) / (xi - dz);
		row[0] = g;
		row[1] = g * g * g;
		row[2] = g * g * g * g * g;
		catacal__la_accumulate(ata, atb, row, rr, 1.0, nl);
		srr += rr * rr;
	}
	memcpy(a, ata, sizeof a);
	memcpy(x, atb, sizeof x);
	if (nl == 1) {
		if (!(ata[0] > 0.0))
			return 1e300;
		x[0] = atb[0] / ata[0];
	} else if (catacal__la_solve(a, nl, x) != 0) {
		return 1e300;
	}
	if (!(x[0] > 0.0))
		return 1e300;
	cost = srr;
	for (i = 0; i < nl; i++)
		cost -= atb[i] * x[i];
	c[0] = x[0];
	c[1] = nl > 1 ? x[1] / x[0] : 0.0;
	c[2] = nl > 1 ? x[2] / x[0] : 0.0;
	km1 = 1.0 / cc_sqrt(1.0 - xi * xi); /* k - 1: the model's limits on the lens */
	if (!(cc_fabs(c[1] * km1 * km1) <= 10.0) || !(cc_fabs(c[2] * km1 * km1 * km1 * km1) <= 10.0))
		return 1e300;
	return cost;
}

/* (xi, gamma) and, with @p lens, the radial lens from the start's rays: xi_cost() on a grid
 * over (0, 1), then golden section; q's XI, GAMMA, K1, K2 set. @return 0 or -1. */
static int xi_search(const struct catacal_planar_obs *obs, int n, const struct vstate *vs,
                     const double centre[2], int lens, double q[NI])
{
	double best = 1e300, bxi = 0.0, bc[3] = {0.0, 0.0, 0.0}, lo, hi;
	int k;

	for (k = 0; k <= 200; k++) {
		double xi = 0.005 + 0.99 * k / 200.0, cf[3], c = xi_cost(obs, n, vs, centre, xi, lens, cf);

		if (c < best) {
			best = c;
			bxi = xi;
			memcpy(bc, cf, sizeof bc);
		}
	}
	if (!(best < 1e300))
		return -1;
	lo = bxi - 0.99 / 200.0;
	hi = bxi + 0.99 / 200.0;
	lo = lo > 1e-4 ? lo : 1e-4;
	hi = hi < 0.9999 ? hi : 0.9999;
	for (k = 0; k < 60; k++) {
		double x1 = hi - 0.618034 * (hi - lo), x2 = lo + 0.618034 * (hi - lo), c1f[3], c2f[3];
		double c1 = xi_cost(obs, n, vs, centre, x1, lens, c1f);
		double c2 = xi_cost(obs, n, vs, centre, x2, lens, c2f);

		if (c1 < c2)
			hi = x2;
		else
			lo = x1;
		if (c1 < best) {
			best = c1;
			bxi = x1;
			memcpy(bc, c1f, sizeof bc);
		}
		if (c2 < best) {
			best = c2;
			bxi = x2;
			memcpy(bc, c2f, sizeof bc);
		}
	}
	q[CATACAL_PLANAR_XI] = bxi;
	q[CATACAL_PLANAR_GAMMA] = bc[0];
	q[CATACAL_PLANAR_K1] = bc[1];
	q[CATACAL_PLANAR_K2] = bc[2];
	return 0;
}

static int init_intrinsics(const struct catacal_planar_obs *obs, int n, struct vstate *vs,
                           int nviews, double q[NI], double *q_lens,
                           struct catacal_planar_report *rep)
{
	double centre[2], rs = 0.0;
	double best = 1e300;
	int i, v, k;

	if (init_centre(obs, n, vs, nviews, centre) != 0)
		return CATACAL_E_PLANAR_INIT;
	for (i = 0; i < n; i++)
		if (vs[obs[i].view].active) {
			double rr = cc_sqrt((obs[i].u - centre[0]) * (obs[i].u - centre[0]) +
			                    (obs[i].v - centre[1]) * (obs[i].v - centre[1]));

			rs = rr > rs ? rr : rs;
		}
	if (!(rs > 0.0))
		return CATACAL_E_PLANAR_INIT;
	/* per view: the radial rows and the two candidates, which the view alone cannot tell
	 * apart (flipping (r31, r32) and t3 flips Z_c and the polynomial's sign); the one in
	 * which a ray's elevation grows with the image radius, as it does on any convex
	 * mirror seen from below, is taken */
	for (v = 0; v < nviews; v++) {
		double hs[6], c, rc[2][9], tc[2][3], ata[25], atb[5], yy = 0.0;

		if (!vs[v].active)
			continue;
		if (radial_fit(obs, n, v, centre[0], centre[1], vs[v].sb, hs, &c) != 0)
			return CATACAL_E_PLANAR_INIT;
		if (pose_candidates(hs, vs[v].sb, rc, tc) == 0)
			return CATACAL_E_PLANAR_INIT;
		memset(ata, 0, sizeof ata);
		memset(atb, 0, sizeof atb);
		poly_accumulate(obs, n, v, rc[0], tc[0], centre[0], centre[1], rs, ata, atb, &yy);
		/* a view over a narrow band of radii cannot hold the whole polynomial: its own
		 * fit keeps (b0, b2) and t3 only; where even that is singular, the joint fit's
		 * flips below decide */
		{
			double a3[9] = {ata[0], ata[1], ata[4], ata[5], ata[6], ata[9], ata[20], ata[21],
			                ata[24]};
			double b3[3] = {atb[0], atb[1], atb[4]};

			k = 0;
			if (catacal__la_solve(a3, 3, b3) == 0) {
				tc[0][2] = b3[2];
				k = elevation_slope(obs, n, v, rc[0], tc[0], centre) < 0.0;
			}
		}
		memcpy(vs[v].r, rc[k], sizeof rc[k]);
		memcpy(vs[v].t, tc[k], sizeof tc[k]);
	}
	/* the shared polynomial, then one pass flipping any view that fits it better
	 * flipped (a view covering a narrow band of radii has a weak slope) */
	if (!(joint_poly(obs, n, vs, nviews, centre, rs, &best) < 1e300))
		return CATACAL_E_PLANAR_INIT;
	for (k = 0; k < 3; k++) { /* passes, until no view flips */
		int flipped = 0;

		for (v = 0; v < nviews; v++) {
			double c;

			if (!vs[v].active)
				continue;
			candidate_flip(vs[v].r);
			c = joint_poly(obs, n, vs, nviews, centre, rs, &c);
			if (c < best) {
				best = c;
				flipped++;
			} else {
				candidate_flip(vs[v].r);
			}
		}
		if (!flipped)
			break;
	}
	if (!(joint_poly(obs, n, vs, nviews, centre, rs, &best) < 1e300))
		return CATACAL_E_PLANAR_INIT;
	for (v = 0; v < nviews; v++)
		if (vs[v].active && rot_nearest(vs[v].r) != 0)
			return CATACAL_E_PLANAR_INIT;
	q[CATACAL_PLANAR_U0] = centre[0];
	q[CATACAL_PLANAR_V0] = centre[1];
	q[CATACAL_PLANAR_ASPECT] = 1.0;
	for (i = CATACAL_PLANAR_K1; i < NI; i++)
		q[i] = 0.0;
	if (xi_search(obs, n, vs, centre, 0, q) != 0)
		return CATACAL_E_PLANAR_INIT;
	if (rep) {
		rep->init_centre[0] = centre[0];
		rep->init_centre[1] = centre[1];
		rep->init_xi = q[CATACAL_PLANAR_XI];
		rep->init_gamma = q[CATACAL_PLANAR_GAMMA];
	}
	if (q_lens) { /* the same with the radial lens; a copy of q where that fails */
		memcpy(q_lens, q, sizeof(double) * NI);
		if (xi_search(obs, n, vs, centre, 1, q_lens) != 0)
			memcpy(q_lens, q, sizeof(double) * NI);
	}
	return CATACAL_OK;
}

/* ---- the joint LM ---- */

/*
 * The cylinder of a joint fit (catacal_planar_joint()): its points in R_w, seen with the
 * pose of state vs[nviews] (P_c = R P_w + t), and the weights of the two kinds of residual.
 * NULL in a planar fit: the board residuals weigh 1.
 */
struct cylset {
	const struct catacal_point *pts;
	int n;
	int fit_tilt; /* 0: the pose rotates about Z only (R = Rz(-psi)) */
	double w;     /* weight of a cylinder residual, 1 / sigma^2 */
	double wp;    /* weight of a board residual */
};

/* states in the LM: the views, and the cylinder's pose after them */
static int nstates(int nviews, const struct cylset *cy)
{
	return nviews + (cy != NULL);
}

static void fit_mask(const struct catacal_planar_options *o, int fit[NI])
{
	int i, on = o->fit_intrinsics;

	for (i = 0; i < NI; i++)
		fit[i] = on;
	fit[CATACAL_PLANAR_ASPECT] = on && o->fit_aspect;
	fit[CATACAL_PLANAR_K1] = on && o->fit_radial;
	fit[CATACAL_PLANAR_K2] = on && o->fit_radial == 1;
	fit[CATACAL_PLANAR_P1] = fit[CATACAL_PLANAR_P2] = on && o->fit_tangential;
}

/* Normal equations at (q, poses): A (NI x NI), ga, and per view b, c, g, ssr.
 * @return CATACAL_OK or CATACAL_E_PLANAR_INVISIBLE. */
static void accumulate_row(double a[NI * NI], double ga[NI], struct vstate *s, double *jr,
                           const double *pr, double e, double w, const int fit[NI])
{
	int j, l;

	for (j = 0; j < NI; j++)
		if (!fit[j])
			jr[j] = 0.0;
	catacal__la_accumulate(a, ga, jr, e, w, NI);
	catacal__la_accumulate(s->c, s->g, pr, e, w, 6);
	for (j = 0; j < NI; j++)
		for (l = 0; l < 6; l++)
			s->b[j * 6 + l] += w * jr[j] * pr[l];
}

/* The cylinder's rows; without the tilts its rotation about X and Y is held (the
 * normal equations' rows and columns of those two set to the identity). */
static int build_cyl(const struct cylset *cy, struct vstate *s, const struct catacal_model *m,
                     const int fit[NI], double a[NI * NI], double ga[NI])
{
	int i, k, l;

	for (i = 0; i < cy->n; i++) {
		double px[2], ji[2 * NI], jp[12], e[2];

		if (proj3(m, s->r, s->t, cy->pts[i].pw, px, ji, jp) != CATACAL_OK)
			return CATACAL_E_PLANAR_INVISIBLE;
		e[0] = cy->pts[i].px[0] - px[0];
		e[1] = cy->pts[i].px[1] - px[1];
		s->ssr += e[0] * e[0] + e[1] * e[1];
		for (k = 0; k < 2; k++)
			accumulate_row(a, ga, s, ji + k * NI, jp + k * 6, e[k], cy->w, fit);
	}
	if (!cy->fit_tilt)
		for (k = 0; k < 2; k++) {
			for (l = 0; l < 6; l++)
				s->c[k * 6 + l] = s->c[l * 6 + k] = 0.0;
			s->c[k * 6 + k] = 1.0;
			s->g[k] = 0.0;
			for (l = 0; l < NI; l++)
				s->b[l * 6 + k] = 0.0;
		}
	return CATACAL_OK;
}

static int build(const struct catacal_planar_obs *obs, int n, struct vstate *vs, int nviews,
                 const struct cylset *cy, const double q[NI], const int fit[NI],
                 double a[NI * NI], double ga[NI], double *ssr)
{
	struct catacal_model m;
	double wp = cy ? cy->wp : 1.0;
	int i, v;

	intr_to_model(q, &m);
	memset(a, 0, sizeof(double) * NI * NI);
	memset(ga, 0, sizeof(double) * NI);
	for (v = 0; v < nstates(nviews, cy); v++) {
		memset(vs[v].b, 0, sizeof vs[v].b);
		memset(vs[v].c, 0, sizeof vs[v].c);
		memset(vs[v].g, 0, sizeof vs[v].g);
		vs[v].ssr = 0.0;
	}
	*ssr = 0.0;
	for (i = 0; i < n; i++) {
		struct vstate *s = &vs[obs[i].view];
		double px[2], ji[2 * NI], jp[12], e[2];
		int k;

		if (!s->active)
			continue;
		if (proj(&m, s->r, s->t, obs[i].x, obs[i].y, px, ji, jp) != CATACAL_OK)
			return CATACAL_E_PLANAR_INVISIBLE;
		e[0] = obs[i].u - px[0];
		e[1] = obs[i].v - px[1];
		s->ssr += e[0] * e[0] + e[1] * e[1];
		for (k = 0; k < 2; k++)
			accumulate_row(a, ga, s, ji + k * NI, jp + k * 6, e[k], wp, fit);
	}
	for (v = 0; v < nviews; v++)
		if (vs[v].active)
			*ssr += wp * vs[v].ssr;
	if (cy) {
		int rc = build_cyl(cy, &vs[nviews], &m, fit, a, ga);

		if (rc)
			return rc;
		*ssr += cy->w * vs[nviews].ssr;
	}
	return CATACAL_OK;
}

/* Reduced (Schur) system with damping lambda: solves for da and every view's d.
 * With @p s_out, the undamped reduced matrix is left there (lambda must be 0).
 * @return 0 or -1 (not positive definite). */
static int schur_solve(struct vstate *vs, int nviews, const double a[NI * NI],
                       const double ga[NI], const int fit[NI], double lambda, double da[NI],
                       double s_out[NI * NI])
{
	double s[NI * NI], rhs[NI];
	int v, i, j, l;

	memcpy(s, a, sizeof s);
	memcpy(rhs, ga, sizeof rhs);
	for (i = 0; i < NI; i++) {
		if (!fit[i]) {
			for (j = 0; j < NI; j++)
				s[i * NI + j] = s[j * NI + i] = 0.0;
			s[i * NI + i] = 1.0;
			rhs[i] = 0.0;
		} else {
			s[i * NI + i] += lambda * s[i * NI + i];
		}
	}
	for (v = 0; v < nviews; v++) {
		struct vstate *p = &vs[v];
		double z[6];

		if (!p->active)
			continue;
		memcpy(p->l, p->c, sizeof p->l);
		for (i = 0; i < 6; i++)
			p->l[i * 6 + i] += lambda * p->l[i * 6 + i];
		if (catacal__la_cholesky(p->l, 6) != 0)
			return -1;
		for (j = 0; j < NI; j++) { /* y = c^-1 b^T, column j */
			double col[6];

			for (l = 0; l < 6; l++)
				col[l] = p->b[j * 6 + l];
			catacal__la_cholesky_solve(p->l, 6, col);
			for (l = 0; l < 6; l++)
				p->y[l * NI + j] = col[l];
		}
		memcpy(z, p->g, sizeof z);
		catacal__la_cholesky_solve(p->l, 6, z);
		for (i = 0; i < NI; i++) {
			if (!fit[i])
				continue;
			for (j = 0; j < NI; j++) {
				double acc = 0.0;

				if (!fit[j])
					continue;
				for (l = 0; l < 6; l++)
					acc += p->b[i * 6 + l] * p->y[l * NI + j];
				s[i * NI + j] -= acc;
			}
			for (l = 0; l < 6; l++)
				rhs[i] -= p->b[i * 6 + l] * z[l];
		}
	}
	if (s_out)
		memcpy(s_out, s, sizeof s);
	if (catacal__la_cholesky(s, NI) != 0)
		return -1;
	memcpy(da, rhs, sizeof rhs);
	catacal__la_cholesky_solve(s, NI, da);
	for (v = 0; v < nviews; v++) {
		struct vstate *p = &vs[v];

		if (!p->active)
			continue;
		for (l = 0; l < 6; l++) {
			double acc = p->g[l];

			for (j = 0; j < NI; j++)
				acc -= p->b[j * 6 + l] * da[j];
			p->d[l] = acc;
		}
		catacal__la_cholesky_solve(p->l, 6, p->d);
	}
	return 0;
}

static int trial_cost(const struct catacal_planar_obs *obs, int n, struct vstate *vs,
                      int nviews, const struct cylset *cy, const double q[NI], double *ssr)
{
	struct catacal_model m;
	double wp = cy ? cy->wp : 1.0, sc = 0.0;
	int i;

	if (!intr_valid(q))
		return -1;
	intr_to_model(q, &m);
	if (catacal_model_check(&m) != CATACAL_OK) /* the model's lens limits */
		return -1;
	*ssr = 0.0;
	for (i = 0; i < n; i++) {
		const struct vstate *s = &vs[obs[i].view];
		double px[2];

		if (!s->active)
			continue;
		if (proj(&m, s->rn, s->tn, obs[i].x, obs[i].y, px, NULL, NULL) != CATACAL_OK)
			return -1;
		*ssr += (obs[i].u - px[0]) * (obs[i].u - px[0]) +
		        (obs[i].v - px[1]) * (obs[i].v - px[1]);
	}
	*ssr *= wp;
	for (i = 0; cy && i < cy->n; i++) {
		const struct vstate *s = &vs[nviews];
		const double *ob = cy->pts[i].px;
		double px[2];

		if (proj3(&m, s->rn, s->tn, cy->pts[i].pw, px, NULL, NULL) != CATACAL_OK)
			return -1;
		sc += (ob[0] - px[0]) * (ob[0] - px[0]) + (ob[1] - px[1]) * (ob[1] - px[1]);
	}
	*ssr += cy ? cy->w * sc : 0.0;
	return 0;
}

/* Project q's lens onto the model's limits (|k1|, |k2| <= 10, |p1|, |p2| <= 1 on the
 * pinhole plane, catacal_model_check()): a step that would cross a limit moves along it
 * instead of being refused, or the LM stalls against it (measured: MiniOmni stuck at
 * k2 = 10 with p1, p2 unable to move). */
static void lens_clamp(double q[NI])
{
	double xi = q[CATACAL_PLANAR_XI], km1, sc[4], lim[4] = {10.0, 10.0, 1.0, 1.0};
	int l;

	if (!(xi > 0.0 && xi < 1.0))
		return; /* intr_valid() refuses it */
	km1 = 1.0 / cc_sqrt(1.0 - xi * xi);
	sc[0] = km1 * km1;
	sc[1] = sc[0] * sc[0];
	sc[2] = sc[3] = km1;
	for (l = 0; l < 4; l++) {
		double b = lim[l] * (1.0 - 1e-12) / sc[l];

		if (q[CATACAL_PLANAR_K1 + l] > b)
			q[CATACAL_PLANAR_K1 + l] = b;
		else if (q[CATACAL_PLANAR_K1 + l] < -b)
			q[CATACAL_PLANAR_K1 + l] = -b;
	}
}

/* LM over q and the active views' poses. @return CATACAL_OK or a code. */
static int lm(const struct catacal_planar_obs *obs, int n, struct vstate *vs, int nviews,
              const struct cylset *cy, double q[NI], const int fit[NI],
              const struct catacal_planar_options *o, int *iters, int *stop, double *ssr_out,
              double *ssr_start)
{
	double a[NI * NI], ga[NI], ssr, lambda = 1e-3;
	int iter = 0, rc, v, j, nv = nstates(nviews, cy);

	rc = build(obs, n, vs, nviews, cy, q, fit, a, ga, &ssr);
	if (rc)
		return rc;
	if (ssr_start)
		*ssr_start = ssr;
	*stop = CATACAL_SOLVE_STOP_MAXITER;
	while (iter < o->lm_max_iter) {
		double da[NI], qn[NI], s2;

		iter++;
		if (ssr == 0.0) {
			*stop = CATACAL_SOLVE_STOP_ZERO;
			break;
		}
		if (schur_solve(vs, nv, a, ga, fit, lambda, da, NULL) != 0) {
			lambda *= 10.0;
			if (lambda > 1e16) {
				*stop = CATACAL_SOLVE_STOP_DAMPING;
				break;
			}
			continue;
		}
		for (j = 0; j < NI; j++)
			qn[j] = q[j] + da[j];
		lens_clamp(qn);
		for (v = 0; v < nv; v++) {
			if (!vs[v].active)
				continue;
			rot_left(vs[v].d, vs[v].r, vs[v].rn);
			for (j = 0; j < 3; j++)
				vs[v].tn[j] = vs[v].t[j] + vs[v].d[3 + j];
		}
		if (trial_cost(obs, n, vs, nviews, cy, qn, &s2) == 0 && s2 <= ssr) {
			double rel = (ssr - s2) / ssr;

			memcpy(q, qn, sizeof qn);
			for (v = 0; v < nv; v++) {
				if (!vs[v].active)
					continue;
				memcpy(vs[v].r, vs[v].rn, sizeof vs[v].r);
				memcpy(vs[v].t, vs[v].tn, sizeof vs[v].t);
			}
			rc = build(obs, n, vs, nviews, cy, q, fit, a, ga, &ssr);
			if (rc)
				return rc;
			lambda = lambda * 0.1 > 1e-12 ? lambda * 0.1 : 1e-12;
			if (rel < o->lm_ftol) {
				*stop = CATACAL_SOLVE_STOP_FTOL;
				break;
			}
		} else {
			lambda *= 10.0;
			if (lambda > 1e16) {
				*stop = CATACAL_SOLVE_STOP_DAMPING;
				break;
			}
		}
	}
	*iters += iter;
	*ssr_out = ssr;
	return CATACAL_OK;
}

/* Covariance of the intrinsics and sd of each active pose at the current state,
 * scaled by sigma2. @return CATACAL_OK or CATACAL_E_PLANAR_SINGULAR. */
static int covariance(const struct catacal_planar_obs *obs, int n, struct vstate *vs,
                      int nviews, const struct cylset *cy, const double q[NI],
                      const int fit[NI], double sigma2, double cov[NI * NI],
                      struct catacal_planar_view *views, double cyl_sd[6])
{
	double a[NI * NI], ga[NI], da[NI], s[NI * NI], ssr;
	int v, i, j, l, rc, nv = nstates(nviews, cy);

	rc = build(obs, n, vs, nviews, cy, q, fit, a, ga, &ssr);
	if (rc)
		return rc;
	if (schur_solve(vs, nv, a, ga, fit, 0.0, da, s) != 0)
		return CATACAL_E_PLANAR_SINGULAR;
	if (catacal__la_spd_inverse(s, NI) != 0)
		return CATACAL_E_PLANAR_SINGULAR;
	for (i = 0; i < NI; i++)
		for (j = 0; j < NI; j++)
			cov[i * NI + j] = fit[i] && fit[j] ? s[i * NI + j] * sigma2 : 0.0;
	if (!views)
		return CATACAL_OK;
	for (v = 0; v < nv; v++) {
		struct vstate *p = &vs[v];
		double *sd = v < nviews ? views[v].sd : cyl_sd;

		if (!p->active || !sd)
			continue;
		for (l = 0; l < 6; l++) { /* c^-1 + y s^-1 y^T, diagonal */
			double e[6] = {0, 0, 0, 0, 0, 0}, acc;

			e[l] = 1.0;
			catacal__la_cholesky_solve(p->l, 6, e);
			acc = e[l];
			for (i = 0; i < NI; i++)
				for (j = 0; j < NI; j++)
					if (fit[i] && fit[j])
						acc += p->y[l * NI + i] * s[i * NI + j] * p->y[l * NI + j];
			sd[l] = acc > 0.0 ? cc_sqrt(acc * sigma2) : 0.0;
		}
		if (v == nviews && !cy->fit_tilt)
			sd[0] = sd[1] = 0.0; /* held */
	}
	return CATACAL_OK;
}

/* Views with enough corners and enabled: active. @return how many. */
static int count_views(const struct catacal_planar_obs *obs, int n,
                       const struct catacal_planar_view *views, struct vstate *vs, int nviews)
{
	int i, v, act = 0;

	for (v = 0; v < nviews; v++) {
		memset(&vs[v], 0, sizeof vs[v]);
		vs[v].r[0] = vs[v].r[4] = vs[v].r[8] = 1.0;
	}
	for (i = 0; i < n; i++)
		vs[obs[i].view].n++;
	for (v = 0; v < nviews; v++) {
		vs[v].active = views[v].enabled && vs[v].n >= CATACAL_PLANAR_MIN_CORNERS;
		act += vs[v].active;
	}
	return act;
}

static int setup(const struct catacal_planar_obs *obs, int n,
                 const struct catacal_planar_view *views, int nviews,
                 const struct catacal_planar_options *o, void *ws, size_t ws_bytes)
{
	int rc = obs_check(obs, n, nviews);

	if (rc)
		return rc;
	if (!views || !ws)
		return CATACAL_E_INVAL;
	rc = catacal_planar_options_check(o);
	if (rc)
		return rc;
	if (ws_bytes < catacal_planar_workspace_bytes(nviews) ||
	    ((size_t)ws % sizeof(double)) != 0)
		return CATACAL_E_BUFFER;
	return CATACAL_OK;
}

/* CATACAL_OK if every active corner projects with intrinsics q and the current poses. */
static int start_projects(const struct catacal_planar_obs *obs, int n, const struct vstate *vs,
                          const double q[NI])
{
	struct catacal_model m;
	int i;

	intr_to_model(q, &m);
	if (catacal_model_check(&m) != CATACAL_OK)
		return CATACAL_E_PLANAR_INVISIBLE;
	for (i = 0; i < n; i++) {
		const struct vstate *p = &vs[obs[i].view];
		double px[2];

		if (p->active && proj(&m, p->r, p->t, obs[i].x, obs[i].y, px, NULL, NULL) != CATACAL_OK)
			return CATACAL_E_PLANAR_INVISIBLE;
	}
	return CATACAL_OK;
}

/* Every active view's pose from the rays of intrinsics q (catacal_planar_pose()); a view
 * whose pose fails keeps the one it had. */
static void repose(const struct catacal_planar_obs *obs, int n, struct vstate *vs, int nviews,
                   const double q[NI])
{
	struct catacal_model mm;
	int v;

	intr_to_model(q, &mm);
	for (v = 0; v < nviews; v++) {
		struct catacal_planar_pose p;

		if (!vs[v].active)
			continue;
		if (catacal_planar_pose(obs, n, v, &mm, &p, NULL) == CATACAL_OK) {
			catacal_planar_rotation(p.rot, vs[v].r);
			memcpy(vs[v].t, p.t, sizeof p.t);
		}
	}
}

/* The per-view rejection rule: if the active view with the largest RMS exceeds
 * reject_ratio times the median view RMS (and more than min_views are active), it is
 * made inactive. @return 1 if a view was dropped. */
static int reject_worst(struct vstate *vs, int nviews, const struct catacal_planar_options *o,
                        int *act)
{
	double med = 0.0, worst = -1.0;
	int wv = -1, k = 0, a, b, v;

	if (!(o->reject_ratio > 0.0) || *act <= o->min_views)
		return 0;
	for (v = 0; v < nviews; v++)
		if (vs[v].active) {
			vs[v].rms = cc_sqrt(vs[v].ssr / vs[v].n);
			if (vs[v].rms > worst) {
				worst = vs[v].rms;
				wv = v;
			}
			k++;
		}
	/* the median view RMS (lower median for even counts): the value with at most
	 * (k - 1) / 2 smaller ones and at most k / 2 larger ones */
	for (a = 0; a < nviews; a++) {
		int below = 0, above = 0;

		if (!vs[a].active)
			continue;
		for (b = 0; b < nviews; b++)
			if (vs[b].active) {
				below += vs[b].rms < vs[a].rms;
				above += vs[b].rms > vs[a].rms;
			}
		if (below <= (k - 1) / 2 && above <= k / 2) {
			med = vs[a].rms;
			break;
		}
	}
	if (!(worst > o->reject_ratio * med))
		return 0;
	vs[wv].active = 0;
	vs[wv].rejected = 1;
	(*act)--;
	return 1;
}

/* sd of the intrinsics from their covariance, and of k and alpha (first order:
 * k = 1 + (1 - xi^2)^-1/2, alpha = gamma (k - 1)) */
static void intr_sd(const double q[NI], const double cov[NI * NI], double sd[NI],
                    double *sd_k, double *sd_alpha)
{
	double xi = q[CATACAL_PLANAR_XI], om = 1.0 - xi * xi, dk = xi / (om * cc_sqrt(om));
	double km1 = 1.0 / cc_sqrt(om), gam = q[CATACAL_PLANAR_GAMMA];
	double cxx = cov[CATACAL_PLANAR_XI * NI + CATACAL_PLANAR_XI];
	double cgg = cov[CATACAL_PLANAR_GAMMA * NI + CATACAL_PLANAR_GAMMA];
	double cxg = cov[CATACAL_PLANAR_XI * NI + CATACAL_PLANAR_GAMMA];
	double va = km1 * km1 * cgg + gam * gam * dk * dk * cxx + 2.0 * km1 * gam * dk * cxg;
	int i;

	for (i = 0; i < NI; i++)
		sd[i] = cov[i * NI + i] > 0.0 ? cc_sqrt(cov[i * NI + i]) : 0.0;
	*sd_k = cc_sqrt(dk * dk * cxx);
	*sd_alpha = va > 0.0 ? cc_sqrt(va) : 0.0;
}

/* The views' results: status, pose and RMS; those not in the fit posed on model @p m. */
static void views_out(const struct catacal_planar_obs *obs, int n, const struct vstate *vs,
                      struct catacal_planar_view *views, int nviews,
                      const struct catacal_model *m)
{
	int v;

	for (v = 0; v < nviews; v++) {
		struct catacal_planar_view *w = &views[v];

		w->corners = vs[v].n;
		if (vs[v].active) {
			w->status = CATACAL_PLANAR_VIEW_USED;
			rot_log(vs[v].r, w->pose.rot);
			memcpy(w->pose.t, vs[v].t, sizeof w->pose.t);
			w->rms_px = cc_sqrt(vs[v].ssr / vs[v].n);
			continue;
		}
		w->status = vs[v].rejected ? CATACAL_PLANAR_VIEW_REJECTED
		            : !w->enabled ? CATACAL_PLANAR_VIEW_DISABLED : CATACAL_PLANAR_VIEW_FEW;
		if (catacal_planar_pose(obs, n, v, m, &w->pose, &w->rms_px) != CATACAL_OK) {
			memset(&w->pose, 0, sizeof w->pose); /* no pose: rms_px -1 says so */
			w->rms_px = -1.0;
		}
	}
}

int catacal_planar_calibrate(const struct catacal_planar_obs *obs, int n,
                             struct catacal_planar_view *views, int nviews,
                             const struct catacal_planar_options *o, void *ws,
                             size_t ws_bytes, struct catacal_model *m,
                             struct catacal_planar_report *r)
{
	struct vstate *vs = ws;
	struct catacal_planar_report rep;
	double q[NI], ssr = 0.0, ssr0 = 0.0;
	int fit[NI], rc, v, act, pts, i;

	if (!m)
		return CATACAL_E_INVAL;
	rc = setup(obs, n, views, nviews, o, ws, ws_bytes);
	if (rc)
		return rc;
	memset(&rep, 0, sizeof rep);
	act = count_views(obs, n, views, vs, nviews);
	if (act < o->min_views)
		return CATACAL_E_PLANAR_FEW_VIEWS;
	fit_mask(o, fit);
	if (o->init) {
		double ql[NI], s2, best_ssr = 1e300;
		int it, st, k, win = 0;

		rc = init_intrinsics(obs, n, vs, nviews, q, fit[CATACAL_PLANAR_K1] ? ql : NULL, &rep);
		if (rc)
			return rc;
		/* With the lens fitted, two starts: the mirror alone (the lens 0), and the mirror
		 * with the radial lens fitted to the same rays; the ridge between lens and mirror
		 * (xi against k1, k2) has local minima, and either start can be the one that
		 * reaches the lower one. Each runs the LM; the lower cost wins and is refitted
		 * below (with the outlier rule). */
		if (fit[CATACAL_PLANAR_K1]) {
			double qs[2][NI];

			memcpy(qs[0], q, sizeof qs[0]);
			memcpy(qs[1], ql, sizeof qs[1]);
			if (!fit[CATACAL_PLANAR_K2])
				qs[1][CATACAL_PLANAR_K2] = 0.0; /* held at 0, not at the start's */
			for (k = 0; k < 2; k++) {
				memcpy(q, qs[k], sizeof qs[k]);
				repose(obs, n, vs, nviews, q);
				if (start_projects(obs, n, vs, q) != CATACAL_OK)
					continue;
				it = 0;
				if (lm(obs, n, vs, nviews, NULL, q, fit, o, &it, &st, &s2, NULL) == CATACAL_OK &&
				    s2 < best_ssr) {
					best_ssr = s2;
					win = k;
				}
				rep.iterations += it;
			}
			memcpy(q, qs[win], sizeof qs[win]);
		}
		repose(obs, n, vs, nviews, q);
		if (start_projects(obs, n, vs, q) != CATACAL_OK)
			return CATACAL_E_PLANAR_INVISIBLE;
	} else {
		rc = intr_from_model(m, q);
		if (rc)
			return rc;
		for (v = 0; v < nviews; v++) {
			catacal_planar_rotation(views[v].pose.rot, vs[v].r);
			memcpy(vs[v].t, views[v].pose.t, sizeof vs[v].t);
		}
		rep.init_centre[0] = q[0];
		rep.init_centre[1] = q[1];
		rep.init_xi = q[CATACAL_PLANAR_XI];
		rep.init_gamma = q[CATACAL_PLANAR_GAMMA];
	}
	for (;;) {
		rc = lm(obs, n, vs, nviews, NULL, q, fit, o, &rep.iterations, &rep.stop, &ssr, &ssr0);
		if (rc)
			return rc;
		if (!reject_worst(vs, nviews, o, &act))
			break;
		rep.views_rejected++;
	}
	pts = 0;
	for (v = 0; v < nviews; v++)
		if (vs[v].active)
			pts += vs[v].n;
	rep.views_used = act;
	rep.points = pts;
	rep.nfit = 6 * act;
	for (i = 0; i < NI; i++)
		rep.nfit += fit[i];
	rep.dof = 2 * pts - rep.nfit;
	if (rep.dof < 1)
		return CATACAL_E_PLANAR_SINGULAR;
	rep.rms_px = cc_sqrt(ssr / pts);
	rep.init_rms_px = cc_sqrt(ssr0 / pts);
	rep.sigma_px = cc_sqrt(ssr / rep.dof);
	for (v = 0; v < nviews; v++)
		memset(views[v].sd, 0, sizeof views[v].sd);
	rc = covariance(obs, n, vs, nviews, NULL, q, fit, rep.sigma_px * rep.sigma_px, rep.cov,
	                views, NULL);
	if (rc)
		return rc;
	intr_sd(q, rep.cov, rep.sd, &rep.sd_k, &rep.sd_alpha);
	intr_to_model(q, m);
	views_out(obs, n, vs, views, nviews, m);
	if (r)
		*r = rep;
	return CATACAL_OK;
}

int catacal_planar_covariance(const struct catacal_planar_obs *obs, int n,
                              const struct catacal_planar_view *views, int nviews,
                              const struct catacal_model *m,
                              const struct catacal_planar_options *o, double sigma_px,
                              void *ws, size_t ws_bytes, double cov[NI * NI], double sd[NI])
{
	struct vstate *vs = ws;
	double q[NI], c[NI * NI];
	int fit[NI], rc, v, i;

	if (!m)
		return CATACAL_E_INVAL;
	rc = setup(obs, n, views, nviews, o, ws, ws_bytes);
	if (rc)
		return rc;
	if (!(sigma_px > 0.0) || !cc_isfinite(sigma_px))
		return CATACAL_E_INVAL;
	rc = intr_from_model(m, q);
	if (rc)
		return rc;
	if (count_views(obs, n, views, vs, nviews) < 1)
		return CATACAL_E_PLANAR_FEW_VIEWS;
	for (v = 0; v < nviews; v++) {
		catacal_planar_rotation(views[v].pose.rot, vs[v].r);
		memcpy(vs[v].t, views[v].pose.t, sizeof vs[v].t);
	}
	fit_mask(o, fit);
	rc = covariance(obs, n, vs, nviews, NULL, q, fit, sigma_px * sigma_px, c, NULL, NULL);
	if (rc)
		return rc;
	if (cov)
		memcpy(cov, c, sizeof c);
	if (sd)
		for (i = 0; i < NI; i++)
			sd[i] = c[i * NI + i] > 0.0 ? cc_sqrt(c[i * NI + i]) : 0.0;
	return CATACAL_OK;
}

/* ---- one cylinder image and planar views in one fit ---- */

void catacal_planar_joint_options_default(struct catacal_planar_joint_options *o)
{
	if (!o)
		return;
	memset(o, 0, sizeof *o);
	catacal_planar_options_default(&o->planar);
	o->planar.init = 0;
	o->fit_tilt = 0;
	o->sigma_board_px = 0.0;
	o->sigma_cyl_px = 0.0;
	o->sigma_rounds = 8;
	o->fit_k2 = 0;
}

int catacal_planar_joint_options_check(const struct catacal_planar_joint_options *o)
{
	struct catacal_planar_options po;

	if (!o)
		return CATACAL_E_JOINT;
	po = o->planar;
	po.init = 0;
	po.fit_intrinsics = 1; /* the planar rule "init = 0 with intrinsics held" is moot */
	if (catacal_planar_options_check(&po) != CATACAL_OK || !is_flag(o->fit_tilt) ||
	    !is_flag(o->planar.fit_intrinsics))
		return CATACAL_E_JOINT;
	if (!cc_isfinite(o->sigma_board_px) || o->sigma_board_px < 0.0 ||
	    !cc_isfinite(o->sigma_cyl_px) || o->sigma_cyl_px < 0.0)
		return CATACAL_E_JOINT;
	if (o->sigma_rounds < 1 || o->sigma_rounds > 100 || !is_flag(o->fit_k2))
		return CATACAL_E_JOINT;
	return CATACAL_OK;
}

size_t catacal_planar_joint_workspace_bytes(int nviews)
{
	if (nviews < 1 || nviews > CATACAL_PLANAR_MAX_VIEWS)
		return 0;
	return (size_t)(nviews + 1) * sizeof(struct vstate);
}

/* The cylinder pose of @p m as P_c = R P_w + t (tilts dropped unless @p tilt). */
static void cyl_pose_from_model(const struct catacal_model *m, int tilt, double r[9],
                                double t[3])
{
	struct catacal_model mm = *m;
	int i, j;

	if (!tilt)
		mm.tilt_x = mm.tilt_y = 0.0;
	catacal_model_world_to_mirror(&mm, (const double[3]){0.0, 0.0, 0.0}, t);
	for (j = 0; j < 3; j++) {
		double e[3] = {0.0, 0.0, 0.0}, c[3];

		e[j] = 1.0;
		catacal_model_world_to_mirror(&mm, e, c);
		for (i = 0; i < 3; i++)
			r[i * 3 + j] = c[i] - t[i];
	}
}

/* Back: R^T = Rz(psi) Rx(tilt_x) Ry(tilt_y), Delta = -R^T t (catacal/model.h). */
static void cyl_pose_to_model(const double r[9], const double t[3], int tilt,
                              struct catacal_model *m)
{
	double tx = 0.0, ty = 0.0, a[9], z00, z10;

	if (tilt) {
		double s = r[1 * 3 + 2];

		tx = asin(s > 1.0 ? 1.0 : s < -1.0 ? -1.0 : s);
		ty = atan2(-r[0 * 3 + 2], r[2 * 3 + 2]);
	}
	/* A = Rx(tx) Ry(ty); Rz(psi) = R^T A^T: its first column from rows of R^T and A */
	{
		double cx = cos(tx), sx = sin(tx), cy = cos(ty), sy = sin(ty);

		a[0] = cy, a[1] = 0.0, a[2] = sy;
		a[3] = sx * sy, a[4] = cx, a[5] = -sx * cy;
		a[6] = -cx * sy, a[7] = sx, a[8] = cx * cy;
	}
	/* (R^T A^T)[i][0] = sum_k R^T[i][k] A[0][k] = sum_k r[k][i] a[0][k] */
	z00 = r[0] * a[0] + r[3] * a[1] + r[6] * a[2];
	z10 = r[1] * a[0] + r[4] * a[1] + r[7] * a[2];
	m->psi = atan2(z10, z00);
	m->tilt_x = tx;
	m->tilt_y = ty;
	/* Delta = -R^T t */
	m->dx = -(r[0] * t[0] + r[3] * t[1] + r[6] * t[2]);
	m->dy = -(r[1] * t[0] + r[4] * t[1] + r[7] * t[2]);
	m->dz = -(r[2] * t[0] + r[5] * t[1] + r[8] * t[2]);
}

/* sigma^2 of one kind of residual: its SSR over its share of the redundancy (its 2 n
 * values, less its own poses' parameters and its share of the intrinsics) */
static double kind_var(double ssr, int values, int own, int nintr, int values_all)
{
	double red = values - own - nintr * (double)values / values_all;

	return red > 1.0 ? ssr / red : ssr / values;
}

/* The weights of the two kinds from the current residuals (those whose sigma is given
 * keep theirs), @p nintr intrinsics shared among them. */
static void joint_weights(const struct vstate *vs, int nviews, const struct cylset *cy,
                          const struct catacal_planar_joint_options *o, int nintr, double *wc,
                          double *wb)
{
	double sb = 0.0, fl = 1e-12;
	int v, nb = 0, own = 0, all;

	for (v = 0; v < nviews; v++)
		if (vs[v].active) {
			sb += vs[v].ssr;
			nb += vs[v].n;
			own += 6;
		}
	all = 2 * (nb + cy->n);
	*wb = o->sigma_board_px > 0.0 ? cy->wp : 1.0 / (kind_var(sb, 2 * nb, own, nintr, all) + fl);
	*wc = o->sigma_cyl_px > 0.0 ? cy->w
	                            : 1.0 / (kind_var(vs[nviews].ssr, 2 * cy->n, cy->fit_tilt ? 6 : 4,
	                                              nintr, all) + fl);
}

int catacal_planar_joint(const struct catacal_planar_obs *obs, int n,
                         struct catacal_planar_view *views, int nviews,
                         const struct catacal_point *pts, int npts,
                         const struct catacal_planar_joint_options *o, void *ws,
                         size_t ws_bytes, struct catacal_model *m,
                         struct catacal_planar_joint_report *r)
{
	struct vstate *vs = ws, *cs;
	struct catacal_planar_joint_report rep;
	struct catacal_planar_options po;
	struct cylset cy;
	double q[NI], ssr = 0.0, ssr0 = 0.0;
	int fit[NI], hold[NI], rc, v, i, act, nintr = 0, rounds = 0, bpts, it = 0, st;

	if (!m || !views || !ws || !pts || npts < CATACAL_SOLVE_MIN_POINTS)
		return CATACAL_E_INVAL;
	rc = obs_check(obs, n, nviews);
	if (rc)
		return rc;
	rc = catacal_planar_joint_options_check(o);
	if (rc)
		return rc;
	for (i = 0; i < npts; i++)
		if (!cc_isfinite(pts[i].pw[0]) || !cc_isfinite(pts[i].pw[1]) ||
		    !cc_isfinite(pts[i].pw[2]) || !cc_isfinite(pts[i].px[0]) ||
		    !cc_isfinite(pts[i].px[1]))
			return CATACAL_E_NONFINITE;
	if (ws_bytes < catacal_planar_joint_workspace_bytes(nviews) ||
	    ((size_t)ws % sizeof(double)) != 0)
		return CATACAL_E_BUFFER;
	rc = intr_from_model(m, q);
	if (rc)
		return rc;
	po = o->planar;
	memset(&rep, 0, sizeof rep);
	act = count_views(obs, n, views, vs, nviews);
	if (act < po.min_views)
		return CATACAL_E_PLANAR_FEW_VIEWS;
	for (v = 0; v < nviews; v++) {
		catacal_planar_rotation(views[v].pose.rot, vs[v].r);
		memcpy(vs[v].t, views[v].pose.t, sizeof vs[v].t);
	}
	cs = &vs[nviews];
	memset(cs, 0, sizeof *cs);
	cs->active = 1;
	cs->n = npts;
	cyl_pose_from_model(m, o->fit_tilt, cs->r, cs->t);
	cy.pts = pts;
	cy.n = npts;
	cy.fit_tilt = o->fit_tilt;
	cy.w = o->sigma_cyl_px > 0.0 ? 1.0 / (o->sigma_cyl_px * o->sigma_cyl_px) : 1.0;
	cy.wp = o->sigma_board_px > 0.0 ? 1.0 / (o->sigma_board_px * o->sigma_board_px) : 1.0;
	fit_mask(&po, fit);
	if (!o->fit_k2)
		fit[CATACAL_PLANAR_K2] = 0;
	for (i = 0; i < NI; i++)
		nintr += fit[i];
	/* the poses first, on the intrinsics given: a start of the intrinsics from another
	 * fit leaves every pose a little off, which the joint LM need not untangle */
	memset(hold, 0, sizeof hold);
	rc = lm(obs, n, vs, nviews, &cy, q, hold, &po, &it, &st, &ssr, &ssr0);
	if (rc)
		return rc;
	rep.iterations = it;
	/* a sigma to estimate starts from those residuals: with equal weights the many board
	 * corners would outweigh the cylinder's precise points and the first fit could slide
	 * along the lens-mirror ridge before the weights are right */
	joint_weights(vs, nviews, &cy, o, 0, &cy.w, &cy.wp);
	for (;;) {
		int changed = 0;

		rc = lm(obs, n, vs, nviews, &cy, q, fit, &po, &rep.iterations, &rep.stop, &ssr,
		        &ssr0);
		if (rc)
			return rc;
		if (rounds < o->sigma_rounds) { /* variance components */
			double wb, wc;

			joint_weights(vs, nviews, &cy, o, nintr, &wc, &wb);
			if (cc_fabs(wb / cy.wp - 1.0) > 1e-3 || cc_fabs(wc / cy.w - 1.0) > 1e-3) {
				cy.wp = wb;
				cy.w = wc;
				rounds++;
				changed = 1;
			}
		}
		if (!changed && reject_worst(vs, nviews, &po, &act)) {
			rep.views_rejected++;
			changed = 1;
		}
		if (!changed)
			break;
	}
	rep.sigma_rounds = rounds;
	bpts = 0;
	for (v = 0; v < nviews; v++)
		if (vs[v].active)
			bpts += vs[v].n;
	rep.views_used = act;
	rep.board_points = bpts;
	rep.cyl_points = npts;
	rep.nfit = nintr + 6 * act + (o->fit_tilt ? 6 : 4);
	rep.dof = 2 * (bpts + npts) - rep.nfit;
	if (rep.dof < 1)
		return CATACAL_E_PLANAR_SINGULAR;
	{
		double sb = 0.0;

		for (v = 0; v < nviews; v++)
			if (vs[v].active)
				sb += vs[v].ssr;
		rep.board_rms_px = bpts ? cc_sqrt(sb / bpts) : 0.0;
	}
	rep.cyl_rms_px = cc_sqrt(cs->ssr / npts);
	rep.sigma_board_px = 1.0 / cc_sqrt(cy.wp);
	rep.sigma_cyl_px = 1.0 / cc_sqrt(cy.w);
	rep.chi2 = ssr;
	for (v = 0; v < nviews; v++)
		memset(views[v].sd, 0, sizeof views[v].sd);
	rc = covariance(obs, n, vs, nviews, &cy, q, fit, 1.0, rep.cov, views, rep.cyl_sd);
	if (rc)
		return rc;
	intr_sd(q, rep.cov, rep.sd, &rep.sd_k, &rep.sd_alpha);
	intr_to_model(q, m);
	cyl_pose_to_model(cs->r, cs->t, o->fit_tilt, m);
	views_out(obs, n, vs, views, nviews, m);
	if (r)
		*r = rep;
	return CATACAL_OK;
}
