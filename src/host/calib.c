/*
 * The calibration chain (DESIGN.md 4) and its Nelder-Mead stage. This is the only file
 * of catacal that includes <nlopt.h>.
 *
 * Nelder-Mead over (dz, k) is the paper's section 3.2 ("un processus d'optimisation non
 * linéaire"; the paper does not name the method, DESIGN.md 4 does). NLopt's
 * NLOPT_LN_NELDERMEAD is Nelder and Mead's simplex (Computer Journal 7, 1965) with
 * NLopt's handling of bound constraints (a point outside is moved onto the bound);
 * it can stall on a non-smooth cost, which is why the penalty for invisible points grows
 * with the violation instead of being a flat wall, and why the chain finishes with the
 * joint Levenberg-Marquardt.
 */
#include <math.h>
#include <nlopt.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "catacal/calib.h"
#include "host.h"

void catacal_calib_options_default(struct catacal_calib_options *o)
{
	catacal_solve_options_default(&o->solve);
	o->psi_method = CATACAL_CALIB_PSI_LINEAR;
	o->centre = CATACAL_CALIB_CENTRE_POINTS;
	o->refine = 1;
	o->k_start = 3.0;
	o->k_min = 2.001;
	o->k_max = 1000.0;
	o->k_step = 0.5;
	o->dz_step_mm = 0.0;
	o->nm_ftol_rel = 1e-13;
	o->nm_xtol_rel = 1e-10;
	o->nm_maxeval = 4000;
}

int catacal_calib_options_check(const struct catacal_calib_options *o, struct catacal_diag *diag)
{
	if (!o)
		return catacal_diag_set(diag, CATACAL_E_INVAL, "calib: no options");
	if (catacal_solve_options_check(&o->solve))
		return catacal_diag_set(diag, CATACAL_E_INVAL, "calib: a solver option is out of range");
	if (o->psi_method != CATACAL_CALIB_PSI_LINEAR && o->psi_method != CATACAL_CALIB_PSI_TRIPLETS)
		return catacal_diag_set(diag, CATACAL_E_INVAL, "calib: psi_method = %d: unknown",
		                        o->psi_method);
	if (o->centre != CATACAL_CALIB_CENTRE_POINTS && o->centre != CATACAL_CALIB_CENTRE_GIVEN)
		return catacal_diag_set(diag, CATACAL_E_INVAL, "calib: centre = %d: unknown",
		                        o->centre);
	if (o->refine != 0 && o->refine != 1)
		return catacal_diag_set(diag, CATACAL_E_INVAL, "calib: refine must be 0 or 1");
	if (!isfinite(o->k_min) || !isfinite(o->k_max) || !isfinite(o->k_start) ||
	    !(o->k_min > 2.0) || !(o->k_start > o->k_min) || !(o->k_max > o->k_start))
		return catacal_diag_set(diag, CATACAL_E_INVAL,
		                        "calib: need 2 < k_min (%g) < k_start (%g) < k_max (%g)",
		                        o->k_min, o->k_start, o->k_max);
	if (!isfinite(o->k_step) || !(o->k_step > 0.0) || !isfinite(o->dz_step_mm))
		return catacal_diag_set(diag, CATACAL_E_INVAL,
		                        "calib: k_step must be > 0 and dz_step_mm finite");
	if (!isfinite(o->nm_ftol_rel) || o->nm_ftol_rel < 0.0 || !isfinite(o->nm_xtol_rel) ||
	    o->nm_xtol_rel < 0.0)
		return catacal_diag_set(diag, CATACAL_E_INVAL, "calib: NM tolerances must be >= 0");
	if (o->nm_maxeval < 10 || o->nm_maxeval > 10000000)
		return catacal_diag_set(diag, CATACAL_E_INVAL, "calib: nm_maxeval = %d: need 10 .. 1e7",
		                        o->nm_maxeval);
	return CATACAL_OK;
}

const char *catacal_calib_stage_name(int stage)
{
	switch (stage) {
	case CATACAL_CALIB_STAGE_INPUT: return "input";
	case CATACAL_CALIB_STAGE_CENTRE: return "centre";
	case CATACAL_CALIB_STAGE_PSI: return "psi";
	case CATACAL_CALIB_STAGE_NM: return "nm";
	case CATACAL_CALIB_STAGE_LM: return "lm";
	case CATACAL_CALIB_STAGE_DONE: return "done";
	default: return "unknown";
	}
}

const char *catacal_calib_nlopt_string(int result)
{
	switch (result) {
	case NLOPT_FAILURE: return "NLOPT_FAILURE";
	case NLOPT_INVALID_ARGS: return "NLOPT_INVALID_ARGS";
	case NLOPT_OUT_OF_MEMORY: return "NLOPT_OUT_OF_MEMORY";
	case NLOPT_ROUNDOFF_LIMITED: return "NLOPT_ROUNDOFF_LIMITED";
	case NLOPT_FORCED_STOP: return "NLOPT_FORCED_STOP";
	case NLOPT_SUCCESS: return "NLOPT_SUCCESS";
	case NLOPT_STOPVAL_REACHED: return "NLOPT_STOPVAL_REACHED";
	case NLOPT_FTOL_REACHED: return "NLOPT_FTOL_REACHED";
	case NLOPT_XTOL_REACHED: return "NLOPT_XTOL_REACHED";
	case NLOPT_MAXEVAL_REACHED: return "NLOPT_MAXEVAL_REACHED";
	case NLOPT_MAXTIME_REACHED: return "NLOPT_MAXTIME_REACHED";
	default: return "unknown";
	}
}

struct nm_data {
	const struct catacal_point *pts;
	int n;
	const struct catacal_model *m;
	const struct catacal_wall *wall; /* the glass wall the points are seen through */
	int evals;
};

static double nm_cost(unsigned dim, const double *x, double *grad, void *data)
{
	struct nm_data *d = data;

	(void)dim;
	(void)grad; /* derivative-free: NLopt never asks */
	d->evals++;
	return catacal_solve_dzk_cost_wall(d->pts, d->n, d->m, d->wall, x[0], x[1], NULL);
}

int catacal_calib_nelder_mead(const struct catacal_point *pts, int n,
                              const struct catacal_calib_options *o, struct catacal_model *m,
                              struct catacal_calib_report *r, struct catacal_diag *diag)
{
	struct nm_data d;
	struct catacal_model mm;
	double zmin = HUGE_VAL, zmax = -HUGE_VAL, rmax = 0.0, size, x[2], lb[2], ub[2], step[2];
	double f = 0.0, alpha = 0.0, xtol_abs[2];
	nlopt_opt opt;
	nlopt_result res;
	int rc, nc, i;

	catacal_diag_clear(diag);
	rc = catacal_calib_options_check(o, diag);
	if (rc)
		return rc;
	rc = catacal_solve_check_points(pts, n, NULL, &nc);
	if (rc)
		return catacal_diag_set(diag, rc, "nm: %s", catacal_strerror(rc));
	if (nc < 3)
		return catacal_diag_set(diag, CATACAL_E_SOLVE_FEW_CIRCLES,
		                        "nm: points at only %d height(s): k, alpha and dz need 3", nc);
	if (!m)
		return catacal_diag_set(diag, CATACAL_E_INVAL, "nm: no model");
	for (i = 0; i < n; i++) {
		double rh = hypot(pts[i].pw[0], pts[i].pw[1]);

		zmin = fmin(zmin, pts[i].pw[2]);
		zmax = fmax(zmax, pts[i].pw[2]);
		rmax = fmax(rmax, rh);
	}
	size = (zmax - zmin) + rmax;
	if (!(size > 0.0))
		return catacal_diag_set(diag, CATACAL_E_SOLVE_DEGENERATE, "nm: the points have no extent");

	mm = *m;
	/* dz at the top point: every point on or below the horizon, visible for any k > 2 */
	x[0] = zmax;
	x[1] = o->k_start;
	lb[0] = zmin - 4.0 * size;
	ub[0] = zmax + 4.0 * size;
	lb[1] = o->k_min;
	ub[1] = o->k_max;
	step[0] = o->dz_step_mm > 0.0 ? o->dz_step_mm : 0.1 * size;
	step[1] = o->k_step;
	/* absolute floors so that dz near 0 mm still converges */
	xtol_abs[0] = 1e-12 * size;
	xtol_abs[1] = 1e-12;
	if (r) {
		r->nm_start[0] = x[0];
		r->nm_start[1] = x[1];
		r->nm_step[0] = step[0];
		r->nm_step[1] = step[1];
		memcpy(r->nm_lower, lb, sizeof lb);
		memcpy(r->nm_upper, ub, sizeof ub);
	}

	d.pts = pts;
	d.n = n;
	d.m = &mm;
	d.wall = &o->solve.wall;
	d.evals = 0;
	opt = nlopt_create(NLOPT_LN_NELDERMEAD, 2);
	if (!opt)
		return catacal_diag_set(diag, CATACAL_E_NOMEM, "nm: nlopt_create failed");
	if (nlopt_set_min_objective(opt, nm_cost, &d) < 0 || nlopt_set_lower_bounds(opt, lb) < 0 ||
	    nlopt_set_upper_bounds(opt, ub) < 0 || nlopt_set_initial_step(opt, step) < 0 ||
	    nlopt_set_ftol_rel(opt, o->nm_ftol_rel) < 0 ||
	    nlopt_set_xtol_rel(opt, o->nm_xtol_rel) < 0 || nlopt_set_xtol_abs(opt, xtol_abs) < 0 ||
	    nlopt_set_maxeval(opt, o->nm_maxeval) < 0) {
		nlopt_destroy(opt);
		return catacal_diag_set(diag, CATACAL_E_SOLVE_NLOPT, "nm: NLopt refused the settings");
	}
	res = nlopt_optimize(opt, x, &f);
	nlopt_destroy(opt);
	if (r) {
		r->nm_result = (int)res;
		r->nm_evaluations = d.evals;
		r->nm_cost = f;
	}
	if (res < 0)
		return catacal_diag_set(diag, CATACAL_E_SOLVE_NLOPT,
		                        "nm: Nelder-Mead failed (%s) after %d evaluations",
		                        catacal_calib_nlopt_string((int)res), d.evals);
	f = catacal_solve_dzk_cost_wall(pts, n, &mm, &o->solve.wall, x[0], x[1], &alpha);
	if (r)
		r->nm_cost = f;
	if (!(f < CATACAL_SOLVE_PENALTY) || !(alpha > 0.0))
		return catacal_diag_set(diag, CATACAL_E_SOLVE_INVISIBLE,
		                        "nm: no (dz, k) within dz [%g, %g] mm, k [%g, %g] keeps every "
		                        "point visible (is psi off by pi, or the image mirrored?)",
		                        lb[0], ub[0], lb[1], ub[1]);
	m->dz = x[0];
	m->k = x[1];
	m->alpha = alpha;
	return CATACAL_OK;
}

static double rms_error(const struct catacal_point *pts, int n, const struct catacal_model *m,
                        const struct catacal_wall *wall)
{
	double s = 0.0, px[2];
	int i;

	for (i = 0; i < n; i++) {
		if (catacal_pattern_project(m, wall, pts[i].pw, px))
			return HUGE_VAL;
		s += (pts[i].px[0] - px[0]) * (pts[i].px[0] - px[0]) +
		     (pts[i].px[1] - px[1]) * (pts[i].px[1] - px[1]);
	}
	return sqrt(s / n);
}

/* What to tell the user when a stage fails with a code. */
static const char *advice(int stage, int rc)
{
	switch (rc) {
	case CATACAL_E_SOLVE_FEW_POINTS:
		return "more of the pattern must be seen: check focus, lighting and the pattern file";
	case CATACAL_E_SOLVE_FEW_LINES:
		return "at least 3 vertical lines must be detected: check the pattern and the image";
	case CATACAL_E_SOLVE_FEW_CIRCLES:
		return "at least 3 circles must be detected: check the pattern's horizontal lines";
	case CATACAL_E_SOLVE_INVISIBLE:
		return "check that the points are matched to the right lines and circles, the "
		       "image is not mirrored and the pattern file describes the printed pattern";
	case CATACAL_E_SOLVE_SINGULAR:
		return "the points do not determine all 8 parameters: use more lines and circles";
	default: break;
	}
	if (stage == CATACAL_CALIB_STAGE_CENTRE)
		return "the radial lines do not meet: give the image centre or check detection";
	if (stage == CATACAL_CALIB_STAGE_PSI)
		return "check the centre and that line numbers increase with the image azimuth";
	return "check the correspondences";
}

/* What the stages of catacal_calib_solve() share. */
struct calib_run {
	const struct catacal_point *pts;
	int n;
	const struct catacal_calib_options *o;
	struct catacal_model mm; /* the model being solved */
	struct catacal_calib_report rep;
	struct catacal_diag *diag;
	int said; /* the failing stage wrote its own message into diag */
};

/* Stage 1: the options and the correspondences (at least 3 lines and 3 circles). */
static int stage_input(struct calib_run *c)
{
	int rc = catacal_calib_options_check(c->o, c->diag);

	if (rc) {
		c->said = 1;
		return rc;
	}
	if (!isfinite(c->mm.aspect) || !(c->mm.aspect > 0.0))
		return CATACAL_E_MODEL_ASPECT;
	c->rep.points = c->n;
	rc = catacal_solve_check_points(c->pts, c->n, &c->rep.lines, &c->rep.circles);
	if (rc)
		return rc;
	return c->rep.circles < 3 ? CATACAL_E_SOLVE_FEW_CIRCLES : CATACAL_OK;
}

/* Stage 2: the centre (u0, v0), from the radial lines or as given. */
static int stage_centre(struct calib_run *c)
{
	double centre[2];
	int rc;

	if (c->o->centre == CATACAL_CALIB_CENTRE_POINTS) {
		rc = catacal_solve_centre(c->pts, c->n, centre);
		if (rc)
			return rc;
		c->mm.u0 = centre[0];
		c->mm.v0 = centre[1];
	} else if (!isfinite(c->mm.u0) || !isfinite(c->mm.v0)) {
		return CATACAL_E_MODEL_NONFINITE;
	}
	c->rep.centre[0] = c->mm.u0;
	c->rep.centre[1] = c->mm.v0;
	return CATACAL_OK;
}

/* Stage 3: psi, dx, dy (linear, or robust over triplets). */
static int stage_psi(struct calib_run *c)
{
	size_t bytes;
	void *ws;
	int rc;

	if (c->o->psi_method != CATACAL_CALIB_PSI_TRIPLETS)
		return catacal_solve_psi_delta(c->pts, c->n, &c->mm, &c->rep.psi);
	bytes = catacal_solve_workspace_bytes(&c->o->solve);
	ws = malloc(bytes);
	if (!ws)
		return CATACAL_E_NOMEM;
	rc = catacal_solve_psi_delta_triplets(c->pts, c->n, &c->mm, &c->o->solve, ws, bytes,
	                                      &c->rep.psi);
	free(ws);
	return rc;
}

/* Stage 4: (dz, k) by Nelder-Mead, alpha in closed form: the paper's estimate. */
static int stage_paper(struct calib_run *c)
{
	int rc = catacal_calib_nelder_mead(c->pts, c->n, c->o, &c->mm, &c->rep, c->diag);

	if (rc) {
		c->said = 1;
		return rc;
	}
	c->rep.paper = c->mm;
	c->rep.paper_rms_px = rms_error(c->pts, c->n, &c->mm, &c->o->solve.wall);
	return CATACAL_OK;
}

/* Stage 5: the joint refinement (unless the options ask for the paper's steps only). */
static int stage_refine(struct calib_run *c)
{
	int rc;

	if (!c->o->refine)
		return CATACAL_OK;
	rc = catacal_solve_refine(c->pts, c->n, &c->mm, &c->o->solve, &c->rep.lm);
	if (rc == CATACAL_OK)
		c->rep.refined = 1;
	return rc;
}

int catacal_calib_solve(const struct catacal_point *pts, int n,
                        const struct catacal_calib_options *o, struct catacal_model *m,
                        struct catacal_calib_report *r, struct catacal_diag *diag)
{
	static int (*const stages[CATACAL_CALIB_STAGE_DONE])(struct calib_run *) = {
		[CATACAL_CALIB_STAGE_INPUT] = stage_input,
		[CATACAL_CALIB_STAGE_CENTRE] = stage_centre,
		[CATACAL_CALIB_STAGE_PSI] = stage_psi,
		[CATACAL_CALIB_STAGE_NM] = stage_paper,
		[CATACAL_CALIB_STAGE_LM] = stage_refine,
	};
	struct calib_run c;
	double t0, t;
	int rc = CATACAL_OK, stage;

	catacal_diag_clear(diag);
	memset(&c, 0, sizeof c);
	c.pts = pts;
	c.n = n;
	c.o = o;
	c.diag = diag;
	t0 = catacal__now_s();
	if (!m) {
		rc = catacal_calib_options_check(o, diag);
		if (rc == CATACAL_OK)
			rc = catacal_diag_set(diag, CATACAL_E_INVAL, "input: no model");
		c.rep.stage = CATACAL_CALIB_STAGE_INPUT;
		c.rep.time_s[0] = catacal__now_s() - t0;
		if (r)
			*r = c.rep;
		return rc;
	}
	c.mm = *m;
	for (stage = CATACAL_CALIB_STAGE_INPUT; stage < CATACAL_CALIB_STAGE_DONE; stage++) {
		t = catacal__now_s();
		rc = stages[stage](&c);
		c.rep.time_s[stage] = catacal__now_s() - t;
		if (rc)
			break;
	}
	if (rc && !c.said)
		catacal_diag_set(diag, rc, "%s stage: %s; %s", catacal_calib_stage_name(stage),
		                 catacal_strerror(rc), advice(stage, rc));
	c.rep.stage = rc ? stage : CATACAL_CALIB_STAGE_DONE;
	c.rep.time_s[0] = catacal__now_s() - t0;
	if (rc == CATACAL_OK)
		*m = c.mm;
	if (r)
		*r = c.rep;
	return rc;
}
