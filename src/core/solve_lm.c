/*
 * Calibration, last steps (DESIGN.md 4; paper section 3.2 and beyond): alpha in closed
 * form for a given (dz, k), the (dz, k) cost the host's Nelder-Mead minimises, and the
 * joint Levenberg-Marquardt refinement with its covariance.
 *
 * The paper finds alpha for a given (dz, k) through the reflection angle (its eqs. 19-20,
 * whose physical root is the "-" one, not "+"). Since the pixel is linear in alpha, the
 * least-squares alpha is simply sum(G . m) / sum(G . G); no angle is needed. The paper
 * stops after (dz, k); measured on synthetic correspondences, that leaves the centre a
 * factor ~2 above its Cramer-Rao bound, which the joint refinement removes.
 *
 * Levenberg-Marquardt: K. Madsen, H. B. Nielsen, O. Tingleff, "Methods for non-linear
 * least squares problems", 2nd ed., IMM DTU 2004, section 3.2, with Marquardt's scaling
 * diag(J^T J) and Nielsen's damping update from the gain ratio. Weak point: no
 * trust-region geometry, so from a poor start (a few % off in k when k ~ 10) it needs
 * some 30 iterations; in the chain it starts from the analytic + Nelder-Mead estimate,
 * close to the minimum, and takes a handful.
 */
#include <string.h>

#include "catacal/solve.h"

#include "angle.h"
#include "cmath.h"
#include "linalg.h"

#define NP CATACAL_NPARAMS
#define NE CATACAL_NPARAMS_EXT

/* What a (dz, k) evaluation needs once, not per point. */
struct unit_setup {
	const struct catacal_model *m;
	const struct catacal_wall *wall; /* NULL: no refraction */
	double c, s;   /* cos psi, sin psi */
	double sk;     /* sqrt(k (k - 2)) */
	double lim;    /* sqrt((k - 2) / k): Z / rho of the asymptote */
	int general;   /* a wall or a tilt: unit_projection_general() */
	int lens;      /* the model has a camera lens */
};

static void unit_setup_init(struct unit_setup *u, const struct catacal_model *m,
                            const struct catacal_wall *wall)
{
	u->m = m;
	u->wall = wall && wall->thickness_mm != 0.0 ? wall : NULL;
	u->general = u->wall || m->tilt_x != 0.0 || m->tilt_y != 0.0;
	u->lens = catacal_model_has_lens(m);
	u->c = cos(m->psi);
	u->s = sin(m->psi);
	u->sk = cc_sqrt(m->k * (m->k - 2.0));
	u->lim = cc_sqrt((m->k - 2.0) / m->k);
}

/*
 * Projection of one point for alpha = 1, (X, aspect Y) / (s rho - (k - 1) Z), or 0 with
 * @p viol > 0 saying how far above the asymptote the point is (Z / rho - its limit).
 */
static inline int unit_finish(const struct unit_setup *u, double x, double y, double z,
                              double g[2], double *viol)
{
	const struct catacal_model *m = u->m;
	const double rho = cc_sqrt(x * x + y * y + z * z);
	double den;

	if (!(rho > 0.0)) {
		*viol = 1.0;
		return 0;
	}
	if (z / rho >= u->lim) {
		*viol = z / rho - u->lim + 1e-3;
		return 0;
	}
	den = u->sk * rho - (m->k - 1.0) * z;
	if (u->lens) {
		/* the lens acts on the normalised coordinates: (u - u0) / alpha stays linear */
		double d[2], j[4];

		catacal_model_lens_distort(m, x / den, y / den, d, j);
		if (!(j[0] * j[3] - j[1] * j[2] > 1e-6)) {
			*viol = 1e-3;
			return 0;
		}
		g[0] = d[0];
		g[1] = m->aspect * d[1];
		*viol = 0.0;
		return 1;
	}
	g[0] = x / den;
	g[1] = m->aspect * y / den;
	*viol = 0.0;
	return 1;
}

/* Through the glass wall, or with the pattern tilted: the general (slower) path. */
static int unit_projection_general(const struct unit_setup *u, const double pw[3],
                                   double g[2], double *viol)
{
	const struct catacal_model *m = u->m;
	double q[3], pc[3];

	q[0] = pw[0];
	q[1] = pw[1];
	q[2] = pw[2];
	if (u->wall) {
		/* the mirror sees the print where the refracted path crosses the inner face */
		const double f[3] = {m->dx, m->dy, m->dz};

		if (catacal_wall_refract(u->wall, f, pw, q, NULL, NULL) != CATACAL_OK) {
			*viol = 1.0;
			return 0;
		}
	}
	catacal_model_world_to_mirror(m, q, pc);
	return unit_finish(u, pc[0], pc[1], pc[2], g, viol);
}

static inline int unit_projection(const struct unit_setup *u, const double pw[3],
                                  double g[2], double *viol)
{
	const struct catacal_model *m = u->m;
	double x, y;

	if (u->general)
		return unit_projection_general(u, pw, g, viol);
	x = pw[0] - m->dx;
	y = pw[1] - m->dy;
	/* P_c = Rz(-psi) (P_w - Delta), as catacal_model_world_to_mirror() */
	return unit_finish(u, u->c * x + u->s * y, -u->s * x + u->c * y, pw[2] - m->dz, g, viol);
}

/*
 * alpha and the cost in two passes: the one-pass form sum|m|^2 - (sum G.m)^2 / sum G.G
 * cancels catastrophically near a perfect fit, which would stop Nelder-Mead early.
 * @return 0, or the number of invisible points (their violations summed into @p viol).
 */
static int alpha_and_cost(const struct catacal_point *pts, int n, const struct catacal_model *m,
                          const struct catacal_wall *wall, double *alpha, double *cost,
                          double *viol, double *cosine)
{
	struct unit_setup u;
	double sgm = 0.0, sgg = 0.0, smm = 0.0, a, c = 0.0, v, g[2];
	int i, bad = 0;

	unit_setup_init(&u, m, wall);
	*viol = 0.0;
	for (i = 0; i < n; i++) {
		double mx = pts[i].px[0] - m->u0, my = pts[i].px[1] - m->v0;

		if (!unit_projection(&u, pts[i].pw, g, &v)) {
			bad++;
			*viol += v;
			continue;
		}
		sgm += g[0] * mx + g[1] * my;
		sgg += g[0] * g[0] + g[1] * g[1];
		smm += mx * mx + my * my;
	}
	if (bad)
		return bad;
	*cosine = sgg > 0.0 && smm > 0.0 ? sgm / cc_sqrt(sgg * smm) : 0.0;
	a = sgg > 0.0 ? sgm / sgg : 0.0;
	for (i = 0; i < n; i++) {
		double ru, rv;

		unit_projection(&u, pts[i].pw, g, &v);
		ru = pts[i].px[0] - m->u0 - a * g[0];
		rv = pts[i].px[1] - m->v0 - a * g[1];
		c += ru * ru + rv * rv;
	}
	*alpha = a;
	*cost = c;
	return 0;
}

int catacal_solve_alpha(const struct catacal_point *pts, int n, const struct catacal_model *m,
                        double *alpha, double *cost)
{
	return catacal_solve_alpha_wall(pts, n, m, NULL, alpha, cost);
}

int catacal_solve_alpha_wall(const struct catacal_point *pts, int n,
                             const struct catacal_model *m, const struct catacal_wall *wall,
                             double *alpha, double *cost)
{
	struct catacal_model mm;
	double a, c, viol, cosine;
	int rc;

	rc = catacal_solve_check_points(pts, n, NULL, NULL);
	if (rc)
		return rc;
	if (!m)
		return CATACAL_E_INVAL;
	mm = *m;
	mm.alpha = 1.0; /* ignored: only its validity is checked below */
	rc = catacal_model_check(&mm);
	if (rc)
		return rc;
	if (wall && (rc = catacal_wall_check(wall)) != CATACAL_OK)
		return rc;
	if (alpha_and_cost(pts, n, &mm, wall, &a, &c, &viol, &cosine))
		return CATACAL_E_SOLVE_INVISIBLE;
	if (!(a > 0.0))
		return CATACAL_E_SOLVE_DEGENERATE;
	if (alpha)
		*alpha = a;
	if (cost)
		*cost = c;
	return CATACAL_OK;
}

double catacal_solve_dzk_cost(const struct catacal_point *pts, int n,
                              const struct catacal_model *m, double dz, double k,
                              double *alpha)
{
	return catacal_solve_dzk_cost_wall(pts, n, m, NULL, dz, k, alpha);
}

double catacal_solve_dzk_cost_wall(const struct catacal_point *pts, int n,
                                   const struct catacal_model *m,
                                   const struct catacal_wall *wall, double dz, double k,
                                   double *alpha)
{
	struct catacal_model mm;
	double a = 0.0, c = 0.0, viol = 0.0, cosine = 0.0;
	int bad;

	if (alpha)
		*alpha = 0.0;
	if (!pts || n < 1 || !m)
		return 100.0 * CATACAL_SOLVE_PENALTY;
	if (!cc_isfinite(dz) || !cc_isfinite(k))
		return 100.0 * CATACAL_SOLVE_PENALTY;
	if (!(k > 2.0))
		/* grows as k goes further below 2, bounded so it stays finite */
		return CATACAL_SOLVE_PENALTY * (2.0 + (2.0 - k < 1e6 ? 2.0 - k : 1e6));
	mm = *m;
	mm.dz = dz;
	mm.k = k;
	mm.alpha = 1.0;
	if (catacal_model_check(&mm) != CATACAL_OK ||
	    (wall && catacal_wall_check(wall) != CATACAL_OK))
		return 100.0 * CATACAL_SOLVE_PENALTY;
	bad = alpha_and_cost(pts, n, &mm, wall, &a, &c, &viol, &cosine);
	if (bad)
		return CATACAL_SOLVE_PENALTY * (1.0 + (double)bad / n + (viol < 1e6 ? viol : 1e6));
	if (!(a > 0.0) || !cc_isfinite(c))
		/* the pattern would be seen inverted: psi is off by pi */
		return CATACAL_SOLVE_PENALTY * (1.0 + (1.0 - cosine));
	if (alpha)
		*alpha = a;
	return c;
}

const char *catacal_solve_stop_string(int stop)
{
	switch (stop) {
	case CATACAL_SOLVE_STOP_NONE: return "not run";
	case CATACAL_SOLVE_STOP_FTOL: return "relative cost decrease below tolerance";
	case CATACAL_SOLVE_STOP_XTOL: return "relative step below tolerance";
	case CATACAL_SOLVE_STOP_ZERO: return "residuals vanished";
	case CATACAL_SOLVE_STOP_DAMPING: return "no step decreases the cost (round-off limit)";
	case CATACAL_SOLVE_STOP_MAXITER: return "iteration limit reached (not converged)";
	default: return "unknown stop reason";
	}
}

/*
 * The refinement's parameters q = (u0, v0, k, gamma, dx, dy, dz, psi, aspect, tilt_x,
 * tilt_y), gamma = alpha / (k - 1): k and alpha are 0.99 correlated, k and gamma much
 * less. Only the fitted ones (struct fitset) move; the others keep the start's values.
 */
static void model_to_q(const struct catacal_model *m, double q[NE])
{
	catacal_model_get_params_ext(m, q);
	q[CATACAL_P_ALPHA] = m->alpha / (m->k - 1.0);
}

static void q_to_model(const double q[NE], const struct catacal_model *base,
                       struct catacal_model *m)
{
	double p[NE];

	*m = *base; /* what is not in q: the lens */
	memcpy(p, q, sizeof p);
	p[CATACAL_P_ALPHA] = q[CATACAL_P_ALPHA] * (q[CATACAL_P_K] - 1.0);
	catacal_model_set_params_ext(m, p);
}

/* Which of the 11 parameters are fitted: the 8, then aspect, then the two tilts. */
struct fitset {
	int n;
	int idx[NE];
};

static void fitset_init(struct fitset *f, const struct catacal_solve_options *o)
{
	int i;

	f->n = 0;
	for (i = 0; i < NP; i++)
		f->idx[f->n++] = i;
	if (o->fit_aspect)
		f->idx[f->n++] = CATACAL_P_ASPECT;
	if (o->fit_tilt) {
		f->idx[f->n++] = CATACAL_P_TILT_X;
		f->idx[f->n++] = CATACAL_P_TILT_Y;
	}
}

/* Huber weight of a point with 2-D error e (1 inside the threshold), and its cost term. */
static double huber_weight(double e, double h)
{
	return h > 0.0 && e > h ? h / e : 1.0;
}

static double huber_cost(double e2, double h)
{
	double e;

	if (!(h > 0.0) || e2 <= h * h)
		return e2;
	e = cc_sqrt(e2);
	return 2.0 * h * e - h * h;
}

/*
 * Cost at q (sum of squared errors, or the Huber cost), and optionally the weighted
 * normal equations jtj = J^T W J, g = J^T W r (fs->n x fs->n, fs->n) of the residuals
 * r = observed - projected, in the q parametrisation. @return 0, or -1 if q is not a
 * valid model or a point does not project.
 */
static int evaluate(const struct catacal_point *pts, int n, const double q[NE],
                    const struct catacal_model *base, const struct catacal_wall *wall, const struct fitset *fs, double huber,
                    double *cost, double *sse, double *jtj, double *g, int *down)
{
	struct catacal_model m;
	double c = 0.0, s = 0.0, jp[2 * NE], px[2], red[NE];
	const double km1 = q[CATACAL_P_K] - 1.0, gam = q[CATACAL_P_ALPHA];
	const int nf = fs->n;
	int i, j, l;

	if (!(q[CATACAL_P_K] > 2.0) || !(gam > 0.0))
		return -1;
	q_to_model(q, base, &m);
	if (catacal_model_check(&m) != CATACAL_OK)
		return -1;
	if (jtj) {
		memset(jtj, 0, sizeof(double) * nf * nf);
		memset(g, 0, sizeof(double) * nf);
		*down = 0;
	}
	for (i = 0; i < n; i++) {
		double ru, rv, e2, w;

		if (catacal_pattern_project_jacobian(&m, wall, pts[i].pw, px, jtj ? jp : NULL, NULL))
			return -1;
		ru = pts[i].px[0] - px[0];
		rv = pts[i].px[1] - px[1];
		e2 = ru * ru + rv * rv;
		c += huber_cost(e2, huber);
		w = huber_weight(cc_sqrt(e2), huber);
		s += w * e2;
		if (!jtj)
			continue;
		if (w < 1.0)
			(*down)++;
		for (j = 0; j < 2; j++) {
			double *row = jp + j * NE;

			/* to q: d/dk at fixed gamma, d/dgamma */
			row[CATACAL_P_K] += gam * row[CATACAL_P_ALPHA];
			row[CATACAL_P_ALPHA] *= km1;
			for (l = 0; l < nf; l++)
				red[l] = row[fs->idx[l]];
			catacal__la_accumulate(jtj, g, red, j == 0 ? ru : rv, w, nf);
		}
	}
	if (!cc_isfinite(c))
		return -1;
	*cost = c;
	if (sse)
		*sse = s;
	return 0;
}

/*
 * cov_model = T C T^T for the q covariance C (NE x NE), where T = d(model) / d(q) is the
 * identity but for alpha = gamma (k - 1): d alpha = gamma dk + (k - 1) dgamma. Only the
 * alpha row and column change.
 */
static void covariance_to_model(const double q[NE], const double *cq, double *out)
{
	const int K = CATACAL_P_K, A = CATACAL_P_ALPHA;
	const double tk = q[A], tg = q[K] - 1.0;
	int j;

	memcpy(out, cq, sizeof(double) * NE * NE);
	for (j = 0; j < NE; j++)
		if (j != A) {
			double v = tk * cq[K * NE + j] + tg * cq[A * NE + j];

			out[A * NE + j] = v;
			out[j * NE + A] = v;
		}
	out[A * NE + A] = tk * tk * cq[K * NE + K] + 2.0 * tk * tg * cq[K * NE + A] +
	                  tg * tg * cq[A * NE + A];
}

/*
 * Invert J^T J (nf x nf) after scaling it to unit diagonal (its entries span many decades:
 * pixels against radians); returns -1 if it is not positive definite.
 */
static int scaled_inverse(double *a, int nf)
{
	double d[NE];
	int i, j;

	for (i = 0; i < nf; i++) {
		if (!(a[i * nf + i] > 0.0))
			return -1;
		d[i] = 1.0 / cc_sqrt(a[i * nf + i]);
	}
	for (i = 0; i < nf; i++)
		for (j = 0; j < nf; j++)
			a[i * nf + j] *= d[i] * d[j];
	if (catacal__la_spd_inverse(a, nf))
		return -1;
	for (i = 0; i < nf; i++)
		for (j = 0; j < nf; j++)
			a[i * nf + j] *= d[i] * d[j];
	return 0;
}

/* The fitted block @p a (nf x nf, scaled by s2) into a full NE x NE q covariance. */
static void expand(const struct fitset *fs, const double *a, double s2, double *cq)
{
	int i, j;

	memset(cq, 0, sizeof(double) * NE * NE);
	for (i = 0; i < fs->n; i++)
		for (j = 0; j < fs->n; j++)
			cq[fs->idx[i] * NE + fs->idx[j]] = a[i * fs->n + j] * s2;
}

int catacal_solve_refine(const struct catacal_point *pts, int n, struct catacal_model *m,
                         const struct catacal_solve_options *o, struct catacal_solve_report *r)
{
	double q[NE], qn[NE], jtj[NE * NE], g[NE], a[NE * NE], step[NE], cq[NE * NE];
	double cost, cost0, cost_new = 0.0, sse, lambda = 1e-3, nu = 2.0;
	struct catacal_solve_report rep;
	struct catacal_model out;
	struct fitset fs;
	const struct catacal_wall *wall;
	int rc, nc, iter, i, nf, down = 0, evals = 0, stop = CATACAL_SOLVE_STOP_MAXITER;

	rc = catacal_solve_check_points(pts, n, NULL, &nc);
	if (rc)
		return rc;
	if (nc < 3)
		return CATACAL_E_SOLVE_FEW_CIRCLES;
	rc = catacal_solve_options_check(o);
	if (rc)
		return rc;
	rc = catacal_model_check(m);
	if (rc)
		return rc;
	wall = &o->wall;
	fitset_init(&fs, o);
	nf = fs.n;
	model_to_q(m, q);
	memset(&rep, 0, sizeof rep);
	evals++;
	if (evaluate(pts, n, q, m, wall, &fs, o->huber_px, &cost, &sse, jtj, g, &down))
		return CATACAL_E_SOLVE_INVISIBLE;
	cost0 = cost;

	for (iter = 0; iter < o->lm_max_iter; iter++) {
		double pred = 0.0;
		int small = 1, ok;

		if (cost <= 1e-28 * n) {
			stop = CATACAL_SOLVE_STOP_ZERO;
			break;
		}
		memcpy(a, jtj, sizeof(double) * nf * nf);
		for (i = 0; i < nf; i++)
			a[i * nf + i] += lambda * (jtj[i * nf + i] > 0.0 ? jtj[i * nf + i] : 1.0);
		memcpy(step, g, sizeof(double) * nf);
		if (catacal__la_cholesky(a, nf)) {
			ok = 0;
		} else {
			catacal__la_cholesky_solve(a, nf, step);
			memcpy(qn, q, sizeof qn);
			for (i = 0; i < nf; i++) {
				const int pi = fs.idx[i];
				int j;

				qn[pi] = q[pi] + step[i];
				if (cc_fabs(step[i]) > o->lm_xtol * (cc_fabs(q[pi]) + 1.0))
					small = 0;
				/* predicted decrease of the (weighted) sum of squares: 2 d.g - d.JtJ.d */
				pred += 2.0 * step[i] * g[i];
				for (j = 0; j < nf; j++)
					pred -= step[i] * jtj[i * nf + j] * step[j];
			}
			evals++;
			ok = evaluate(pts, n, qn, m, wall, &fs, o->huber_px, &cost_new, NULL, NULL, NULL,
			              NULL) == 0 &&
			     cost_new < cost;
		}
		if (ok) {
			double decrease = (cost - cost_new) / cost;
			double rho = pred > 0.0 ? (cost - cost_new) / pred : 1.0, f;

			memcpy(q, qn, sizeof q);
			evals++;
			evaluate(pts, n, q, m, wall, &fs, o->huber_px, &cost, &sse, jtj, g, &down);
			/* Nielsen's damping update: shrink lambda by up to 3 when the model predicts well */
			f = 2.0 * rho - 1.0;
			f = 1.0 - f * f * f;
			lambda *= f > 1.0 / 3.0 ? f : 1.0 / 3.0;
			if (lambda < 1e-15)
				lambda = 1e-15;
			nu = 2.0;
			if (small) {
				stop = CATACAL_SOLVE_STOP_XTOL;
				iter++;
				break;
			}
			if (decrease < o->lm_ftol) {
				stop = CATACAL_SOLVE_STOP_FTOL;
				iter++;
				break;
			}
		} else {
			if (small) {
				/* even a negligible step does not help: we are at the minimum */
				stop = CATACAL_SOLVE_STOP_XTOL;
				iter++;
				break;
			}
			lambda *= nu;
			nu *= 2.0;
			if (lambda > 1e16) {
				stop = CATACAL_SOLVE_STOP_DAMPING;
				iter++;
				break;
			}
		}
	}
	q[CATACAL_P_PSI] = catacal__wrap_pi(q[CATACAL_P_PSI]);

	/* covariance from the final Jacobian (psi's wrap does not change it) */
	rep.stop = stop;
	rep.iterations = iter;
	rep.evaluations = evals;
	rep.points = n;
	rep.nfit = nf;
	rep.dof = 2 * n - nf;
	rep.cost_initial = cost0;
	rep.cost = cost;
	rep.downweighted = down;
	memcpy(a, jtj, sizeof(double) * nf * nf);
	if (scaled_inverse(a, nf))
		return CATACAL_E_SOLVE_SINGULAR;
	rep.sigma_px = rep.dof > 0 ? cc_sqrt(sse / rep.dof) : 0.0;
	expand(&fs, a, rep.sigma_px * rep.sigma_px, cq);
	covariance_to_model(q, cq, rep.cov_ext);
	for (i = 0; i < NE; i++)
		rep.sd_ext[i] = cc_sqrt(rep.cov_ext[i * NE + i] > 0.0 ? rep.cov_ext[i * NE + i] : 0.0);
	for (i = 0; i < NP; i++) {
		memcpy(rep.cov + i * NP, rep.cov_ext + i * NE, sizeof(double) * NP);
		rep.sd[i] = rep.sd_ext[i];
	}
	q_to_model(q, m, &out);
	if (catacal_model_check(&out))
		return CATACAL_E_SOLVE;
	catacal_model_to_unified(&out, &rep.xi, &rep.gamma);
	rep.sd_gamma = cc_sqrt(cq[CATACAL_P_ALPHA * NE + CATACAL_P_ALPHA]);
	rep.sd_xi = rep.sd[CATACAL_P_K] / (rep.xi * (out.k - 1.0) * (out.k - 1.0) * (out.k - 1.0));
	rep.corr_k_alpha =
		rep.sd[CATACAL_P_K] > 0.0 && rep.sd[CATACAL_P_ALPHA] > 0.0
			? rep.cov[CATACAL_P_K * NP + CATACAL_P_ALPHA] /
			      (rep.sd[CATACAL_P_K] * rep.sd[CATACAL_P_ALPHA])
			: 0.0;
	{
		/* RMS of the 2-D errors (not the Huber cost) */
		double px[2], s2 = 0.0;

		for (i = 0; i < n; i++) {
			double du, dv;

			catacal_pattern_project(&out, wall, pts[i].pw, px);
			du = pts[i].px[0] - px[0];
			dv = pts[i].px[1] - px[1];
			s2 += du * du + dv * dv;
		}
		rep.rms_px = cc_sqrt(s2 / n);
	}
	*m = out;
	if (r)
		*r = rep;
	return CATACAL_OK;
}

int catacal_solve_covariance_ext(const struct catacal_point *pts, int n,
                                 const struct catacal_model *m,
                                 const struct catacal_solve_options *o, double sigma_px,
                                 double cov[NE * NE], double sd[NE])
{
	double q[NE], jtj[NE * NE], g[NE], cq[NE * NE], c[NE * NE], cost;
	struct fitset fs;
	int rc, i, down;

	rc = catacal_solve_check_points(pts, n, NULL, NULL);
	if (rc)
		return rc;
	rc = catacal_model_check(m);
	if (rc)
		return rc;
	if (catacal_solve_options_check(o))
		return CATACAL_E_INVAL;
	if (!(sigma_px >= 0.0) || !cc_isfinite(sigma_px))
		return CATACAL_E_INVAL;
	fitset_init(&fs, o);
	model_to_q(m, q);
	if (evaluate(pts, n, q, m, &o->wall, &fs, 0.0, &cost, NULL, jtj, g, &down))
		return CATACAL_E_SOLVE_INVISIBLE;
	if (scaled_inverse(jtj, fs.n))
		return CATACAL_E_SOLVE_SINGULAR;
	expand(&fs, jtj, sigma_px * sigma_px, cq);
	covariance_to_model(q, cq, c);
	if (cov)
		memcpy(cov, c, sizeof c);
	if (sd)
		for (i = 0; i < NE; i++)
			sd[i] = cc_sqrt(c[i * NE + i] > 0.0 ? c[i * NE + i] : 0.0);
	return CATACAL_OK;
}

int catacal_solve_covariance(const struct catacal_point *pts, int n,
                             const struct catacal_model *m, double sigma_px,
                             double cov[NP * NP], double sd[NP])
{
	struct catacal_solve_options o;
	double c[NE * NE], s[NE];
	int rc, i;

	catacal_solve_options_default(&o);
	rc = catacal_solve_covariance_ext(pts, n, m, &o, sigma_px, c, s);
	if (rc)
		return rc;
	if (cov)
		for (i = 0; i < NP; i++)
			memcpy(cov + i * NP, c + i * NE, sizeof(double) * NP);
	if (sd)
		memcpy(sd, s, sizeof(double) * NP);
	return CATACAL_OK;
}
