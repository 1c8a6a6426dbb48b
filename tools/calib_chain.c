/*
 * The calibration chain of catacal-calib (see calib_chain.h).
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "calib_chain.h"

void calib_chain_options_default(struct calib_chain_options *o)
{
	memset(o, 0, sizeof *o);
	o->aspect = 1.0;
	o->psi_method = CATACAL_CALIB_PSI_LINEAR;
	o->refine = 1;
	o->xval_points = 15;
	o->xval_reps = 100;
	o->jackknife = 1;
	o->seed = 1;
}

int calib_chain_init(struct calib_chain *c)
{
	memset(c, 0, sizeof *c);
	c->det = calloc(1, sizeof *c->det);
	return c->det ? CATACAL_OK : CATACAL_E_NOMEM;
}

void calib_chain_free(struct calib_chain *c)
{
	free(c->det);
	free(c->pts);
	free(c->errors);
	c->det = NULL;
	c->pts = NULL;
	c->errors = NULL;
}

/* One detection with the pixel aspect @p aspect. */
static int detect(struct calib_chain *c, const struct catacal_image *img,
		  const struct catacal_pattern *pat, double aspect, struct catacal_diag *diag)
{
	struct catacal_detect_params dp;
	int max = catacal_pattern_points(pat), rc;

	free(c->pts);
	c->n = 0;
	c->pts = calloc((size_t)(max > 0 ? max : 1), sizeof *c->pts);
	if (!c->pts) {
		snprintf(diag->msg, sizeof diag->msg, "out of memory");
		return CATACAL_E_NOMEM;
	}
	catacal_detect_params_default(&dp);
	dp.clock = catacal_detect_host_clock;
	dp.aspect = aspect;
	rc = catacal_detect_image(img, pat, &dp, c->det, c->pts, max);
	if (rc) {
		char why[CATACAL_DIAG_MAX - 80];

		snprintf(diag->msg, sizeof diag->msg,
			 "%s; look at what was found with --overlay, and check --pattern",
			 catacal_detect_describe(c->det, why, sizeof why));
		return rc;
	}
	c->n = c->det->npoints;
	return CATACAL_OK;
}

/*
 * The pixel aspect ratio from the mirror rim (paper 2.2), around the centre of a first
 * detection and beyond the printed band.
 */
static int rim_aspect(const struct catacal_image *img, const struct catacal_detect_result *res,
		      double *aspect, struct catacal_diag *diag)
{
	size_t bytes = catacal_detect_workspace_bytes(img->width, img->height);
	void *ws = malloc(bytes ? bytes : 1);
	int rc;

	if (!ws) {
		snprintf(diag->msg, sizeof diag->msg, "out of memory");
		return CATACAL_E_NOMEM;
	}
	rc = catacal_detect_rim_aspect(img, res->centre, res->band_outer_px, ws, bytes, NULL,
				       aspect);
	free(ws);
	if (rc)
		snprintf(diag->msg, sizeof diag->msg,
			 "the mirror rim is not seen well enough to measure the pixel aspect (%s): "
			 "give --aspect A instead",
			 catacal_strerror(rc));
	return rc;
}

/*
 * The detector also gives the centre (its least-squares intersection of the fitted
 * lines), which starts the chain.
 */
int calib_chain_detect(struct calib_chain *c, const struct catacal_image *img,
		       const struct catacal_pattern *pat, const struct calib_chain_options *o,
		       struct catacal_diag *diag)
{
	int rc;

	c->detected = 1;
	catacal_pattern_wall(pat, &c->wall);
	c->aspect = o->aspect;
	c->detect_step = CALIB_CHAIN_DETECT;
	rc = detect(c, img, pat, c->aspect, diag);
	if (rc || !o->aspect_rim)
		return rc;
	c->detect_step = CALIB_CHAIN_ASPECT;
	rc = rim_aspect(img, c->det, &c->aspect, diag);
	if (rc)
		return rc;
	/* detect again: the ellipse fits expect circles stretched by the aspect */
	if (fabs(c->aspect - 1.0) > 1e-4) {
		c->detect_step = CALIB_CHAIN_REDETECT;
		rc = detect(c, img, pat, c->aspect, diag);
	}
	return rc;
}

/*
 * Residuals of the calibration. Through a glass wall the model images each point's wall
 * crossing (catacal_wall_refract()), so those are what the residuals compare.
 */
static int wall_residuals(struct calib_chain *c)
{
	const double f[3] = {c->model.dx, c->model.dy, c->model.dz};
	struct catacal_point *q;
	int i, rc;

	if (!(c->wall.thickness_mm > 0.0))
		return catacal_validate_residuals(&c->model, c->pts, c->n, c->errors, &c->res);
	q = malloc((size_t)(c->n > 0 ? c->n : 1) * sizeof *q);
	if (!q)
		return CATACAL_E_NOMEM;
	for (i = 0; i < c->n; i++) {
		q[i] = c->pts[i];
		rc = catacal_wall_refract(&c->wall, f, c->pts[i].pw, q[i].pw, NULL, NULL);
		if (rc) {
			free(q);
			return rc;
		}
	}
	rc = catacal_validate_residuals(&c->model, q, c->n, c->errors, &c->res);
	free(q);
	return rc;
}

int calib_chain_solve(struct calib_chain *c, const struct calib_chain_options *o,
		      struct catacal_diag *diag)
{
	int rc;

	catacal_calib_options_default(&c->co);
	c->co.psi_method = o->psi_method;
	c->co.refine = o->refine;
	c->co.solve.huber_px = o->huber;
	c->co.solve.wall = c->wall; /* the points are seen through the pattern's glass wall */
	c->co.solve.fit_aspect = o->fit_aspect;
	c->co.solve.fit_tilt = o->fit_tilt;
	catacal_model_default(&c->model);
	c->model.aspect = c->detected ? c->aspect : o->aspect;
	c->co.centre = CATACAL_CALIB_CENTRE_POINTS;
	if (o->has_centre) {
		c->co.centre = CATACAL_CALIB_CENTRE_GIVEN;
		c->model.u0 = o->centre[0];
		c->model.v0 = o->centre[1];
	} else if (c->detected) {
		/* the detector's intersection of the fitted lines uses every line pixel */
		c->co.centre = CATACAL_CALIB_CENTRE_GIVEN;
		c->model.u0 = c->det->centre[0];
		c->model.v0 = c->det->centre[1];
	}
	c->start = c->model;
	rc = catacal_calib_solve(c->pts, c->n, &c->co, &c->model, &c->cr, diag);
	if (rc)
		return rc;
	free(c->errors);
	c->errors = calloc((size_t)(c->n > 0 ? c->n : 1), sizeof *c->errors);
	if (!c->errors) {
		snprintf(diag->msg, sizeof diag->msg, "validation: out of memory");
		return CATACAL_E_NOMEM;
	}
	rc = wall_residuals(c);
	if (rc)
		snprintf(diag->msg, sizeof diag->msg, "validation: residuals: %s",
			 catacal_strerror(rc));
	return rc;
}

void calib_chain_validate(struct calib_chain *c, const struct calib_chain_options *o)
{
	struct catacal_diag diag;

	c->has_xval = c->has_jk = 0;
	c->xval_note[0] = c->jk_note[0] = '\0';
	if (o->xval_reps > 0) {
		struct catacal_crossval_options xo;

		catacal_crossval_options_default(&xo);
		xo.fit_points = o->xval_points;
		xo.repetitions = o->xval_reps;
		xo.seed = o->seed;
		if (xo.fit_points >= c->n)
			snprintf(
			    c->xval_note, sizeof c->xval_note,
			    "cross-validation skipped: %d points, cannot fit %d and test the rest",
			    c->n, xo.fit_points);
		else if (catacal_validate_crossval(c->pts, c->n, &c->co, &c->start, &xo, &c->xv,
						   &diag))
			snprintf(c->xval_note, sizeof c->xval_note, "cross-validation skipped: %s",
				 diag.msg);
		else
			c->has_xval = 1;
	}
	if (o->jackknife) {
		if (catacal_validate_jackknife(c->pts, c->n, &c->co, &c->start, &c->jk, &diag))
			snprintf(c->jk_note, sizeof c->jk_note, "jackknife skipped: %s", diag.msg);
		else
			c->has_jk = 1;
	}
}

void calib_chain_params(const struct calib_chain *c, int width, int height,
			struct catacal_params *p)
{
	catacal_params_init(p);
	p->model = c->model;
	p->width = width;
	p->height = height;
	p->has_sd = c->cr.refined;
	if (p->has_sd)
		memcpy(p->sd, c->cr.lm.sd, sizeof p->sd);
	if (p->has_sd && c->co.solve.fit_aspect)
		p->sd_aspect = c->cr.lm.sd_ext[CATACAL_P_ASPECT];
	if (p->has_sd && c->co.solve.fit_tilt) {
		p->sd_tilt[0] = c->cr.lm.sd_ext[CATACAL_P_TILT_X];
		p->sd_tilt[1] = c->cr.lm.sd_ext[CATACAL_P_TILT_Y];
	}
	p->has_residuals = 1;
	p->residual_mean_px = c->res.mean_px;
	p->residual_rms_px = c->res.rms_px;
	p->residual_max_px = c->res.max_px;
	p->residual_points = c->res.points;
}
