/*
 * Planar calibration, host side (catacal/planar.h): observations from a corner file,
 * the workspace allocated, leave-one-view-out.
 */
#include <stdlib.h>
#include <string.h>

#include "catacal/calib.h"
#include "catacal/corners.h"
#include "catacal/planar.h"

#include "host.h"

int catacal_planar_obs_from_corners(const struct catacal_corner_set *s,
                                    struct catacal_planar_obs **obs, int *n,
                                    struct catacal_diag *diag)
{
	struct catacal_planar_obs *o;
	long total = 0;
	int v, k, rc, i = 0;

	catacal_diag_clear(diag);
	if (obs)
		*obs = NULL;
	if (n)
		*n = 0;
	if (!s || !obs || !n)
		return catacal_diag_set(diag, CATACAL_E_INVAL, "planar: no corner set or outputs");
	rc = catacal_corners_check(s, diag);
	if (rc)
		return rc;
	if (s->nviews > CATACAL_PLANAR_MAX_VIEWS)
		return catacal_diag_set(diag, CATACAL_E_INVAL,
		                        "planar: %d views, more than the %d a calibration takes",
		                        s->nviews, CATACAL_PLANAR_MAX_VIEWS);
	for (v = 0; v < s->nviews; v++)
		total += s->views[v].n;
	if (total == 0)
		return catacal_diag_set(diag, CATACAL_E_PLANAR_FEW_CORNERS,
		                        "planar: the corner set has no corner in any of its %d views",
		                        s->nviews);
	o = malloc((size_t)total * sizeof *o);
	if (!o)
		return catacal_diag_set(diag, CATACAL_E_NOMEM, "planar: out of memory");
	for (v = 0; v < s->nviews; v++)
		for (k = 0; k < s->views[v].n; k++) {
			const struct catacal_corner *c = &s->views[v].corners[k];

			o[i].view = v;
			o[i].x = c->i * s->square_mm;
			o[i].y = c->j * s->square_mm;
			o[i].u = c->u;
			o[i].v = c->v;
			i++;
		}
	*obs = o;
	*n = (int)total;
	return CATACAL_OK;
}

int catacal_planar_run(const struct catacal_planar_obs *obs, int n,
                       struct catacal_planar_view *views, int nviews,
                       const struct catacal_planar_options *o, struct catacal_model *m,
                       struct catacal_planar_report *r, struct catacal_diag *diag)
{
	size_t bytes = catacal_planar_workspace_bytes(nviews);
	void *ws;
	int rc;

	catacal_diag_clear(diag);
	if (bytes == 0)
		return catacal_diag_set(diag, CATACAL_E_INVAL, "planar: %d views (1 .. %d)", nviews,
		                        CATACAL_PLANAR_MAX_VIEWS);
	ws = malloc(bytes);
	if (!ws)
		return catacal_diag_set(diag, CATACAL_E_NOMEM, "planar: out of memory");
	rc = catacal_planar_calibrate(obs, n, views, nviews, o, ws, bytes, m, r);
	free(ws);
	if (rc)
		return catacal_diag_set(diag, rc, "planar calibration over %d views: %s", nviews,
		                        catacal_strerror(rc));
	return CATACAL_OK;
}

int catacal_planar_lovo(const struct catacal_planar_obs *obs, int n,
                        const struct catacal_planar_view *views, int nviews,
                        const struct catacal_planar_options *o, double *pred_px,
                        int *folds_failed, struct catacal_diag *diag)
{
	struct catacal_planar_view *w;
	size_t bytes = catacal_planar_workspace_bytes(nviews);
	void *ws;
	int v, k, failed = 0;

	catacal_diag_clear(diag);
	if (folds_failed)
		*folds_failed = 0;
	if (!obs || !views || !o || !pred_px || bytes == 0)
		return catacal_diag_set(diag, CATACAL_E_INVAL, "planar lovo: bad arguments");
	w = malloc((size_t)nviews * sizeof *w);
	ws = malloc(bytes);
	if (!w || !ws) {
		free(w);
		free(ws);
		return catacal_diag_set(diag, CATACAL_E_NOMEM, "planar lovo: out of memory");
	}
	for (v = 0; v < nviews; v++) {
		struct catacal_model m;
		int rc;

		pred_px[v] = -1.0;
		if (views[v].status != CATACAL_PLANAR_VIEW_USED)
			continue;
		for (k = 0; k < nviews; k++) {
			w[k] = views[k];
			w[k].enabled = views[k].status == CATACAL_PLANAR_VIEW_USED && k != v;
		}
		memset(&m, 0, sizeof m);
		rc = catacal_planar_calibrate(obs, n, w, nviews, o, ws, bytes, &m, NULL);
		if (rc == CATACAL_OK && w[v].status == CATACAL_PLANAR_VIEW_DISABLED &&
		    w[v].rms_px >= 0.0)
			pred_px[v] = w[v].rms_px;
		else
			failed++;
	}
	free(w);
	free(ws);
	if (folds_failed)
		*folds_failed = failed;
	return CATACAL_OK;
}

/* one joint fit from a start: model @p start, views' poses in @p w (enabled as @p views) */
static int joint_from(const struct catacal_planar_obs *obs, int n,
                      const struct catacal_planar_view *views, struct catacal_planar_view *w,
                      int nviews, const struct catacal_point *pts, int npts,
                      const struct catacal_planar_joint_options *o, void *ws, size_t bytes,
                      struct catacal_model *m, struct catacal_planar_joint_report *r)
{
	int v;

	for (v = 0; v < nviews; v++)
		w[v].enabled = views[v].enabled;
	return catacal_planar_joint(obs, n, w, nviews, pts, npts, o, ws, bytes, m, r);
}

int catacal_planar_joint_run(const struct catacal_planar_obs *obs, int n,
                             struct catacal_planar_view *views, int nviews,
                             const struct catacal_point *pts, int npts,
                             const struct catacal_planar_joint_options *o,
                             struct catacal_model *m, struct catacal_planar_joint_report *r,
                             struct catacal_planar_joint_alone *alone, struct catacal_diag *diag)
{
	struct catacal_planar_joint_alone al;
	struct catacal_planar_joint_options fo;
	struct catacal_planar_joint_report jr[2];
	struct catacal_planar_options po;
	struct catacal_calib_options co;
	struct catacal_calib_report crep;
	struct catacal_planar_view *w[2] = {NULL, NULL};
	struct catacal_model ms[2];
	size_t bytes = catacal_planar_joint_workspace_bytes(nviews);
	void *ws = NULL;
	int rc, k, v, best = -1, rcs[2] = {-1, -1};

	catacal_diag_clear(diag);
	memset(&al, 0, sizeof al);
	if (!obs || !views || !pts || !o || !m || bytes == 0)
		return catacal_diag_set(diag, CATACAL_E_INVAL, "joint: bad arguments");
	if ((rc = catacal_planar_joint_options_check(o)))
		return catacal_diag_set(diag, rc, "joint: options out of range");
	w[0] = calloc((size_t)nviews, sizeof *w[0]);
	w[1] = calloc((size_t)nviews, sizeof *w[1]);
	ws = malloc(bytes);
	if (!w[0] || !w[1] || !ws) {
		rc = catacal_diag_set(diag, CATACAL_E_NOMEM, "joint: out of memory");
		goto out;
	}
	/* the views alone */
	catacal_planar_options_default(&po);
	po.fit_aspect = o->planar.fit_aspect;
	po.fit_radial = o->planar.fit_radial;
	po.fit_tangential = o->planar.fit_tangential;
	po.lm_max_iter = o->planar.lm_max_iter;
	po.lm_ftol = o->planar.lm_ftol;
	po.reject_ratio = o->planar.reject_ratio;
	po.min_views = o->planar.min_views;
	for (v = 0; v < nviews; v++)
		w[0][v].enabled = views[v].enabled;
	memset(&al.planar, 0, sizeof al.planar);
	al.planar_rc = catacal_planar_calibrate(obs, n, w[0], nviews, &po, ws, bytes, &al.planar,
	                                        &al.planar_report);
	/* the cylinder alone, with the views' aspect */
	catacal_calib_options_default(&co);
	co.solve.fit_tilt = o->fit_tilt;
	memset(&al.cylinder, 0, sizeof al.cylinder);
	al.cylinder.aspect = al.planar_rc == CATACAL_OK ? al.planar.aspect : 1.0;
	al.cyl_rc = catacal_calib_solve(pts, npts, &co, &al.cylinder, &crep, NULL);
	if (al.cyl_rc != CATACAL_OK || !crep.refined) {
		rc = catacal_diag_set(diag, CATACAL_E_JOINT_CYLINDER,
		                       "joint: the cylinder's %d points alone: %s", npts,
		                       catacal_strerror(al.cyl_rc ? al.cyl_rc : CATACAL_E_SOLVE_SINGULAR));
		goto out;
	}
	al.cyl_sigma_px = crep.lm.sigma_px;
	/* the two starts, weighted by the separate fits' sigmas */
	fo = *o;
	fo.sigma_cyl_px = al.cyl_sigma_px > 1e-6 ? al.cyl_sigma_px : 1e-6;
	fo.sigma_board_px = al.planar_rc == CATACAL_OK && al.planar_report.sigma_px > 1e-6
	                            ? al.planar_report.sigma_px : 0.1;
	for (k = 0; k < 2; k++) {
		ms[k] = al.cylinder;
		if (k == 0) {
			if (al.planar_rc != CATACAL_OK)
				continue;
			ms[k] = al.planar;
			ms[k].dx = al.cylinder.dx;
			ms[k].dy = al.cylinder.dy;
			ms[k].dz = al.cylinder.dz;
			ms[k].psi = al.cylinder.psi;
			if (!o->fit_k2)
				ms[k].lens[CATACAL_LENS_K2] = 0.0; /* held at 0, not at the views' value */
			memcpy(w[1], w[0], (size_t)nviews * sizeof *w[1]);
		} else {
			for (v = 0; v < nviews; v++) /* the views posed on the cylinder's model */
				if (catacal_planar_pose(obs, n, v, &ms[k], &w[1][v].pose, NULL) != CATACAL_OK)
					memset(&w[1][v].pose, 0, sizeof w[1][v].pose);
		}
		rcs[k] = joint_from(obs, n, views, w[1], nviews, pts, npts, &fo, ws, bytes, &ms[k],
		                    &jr[k]);
		if (rcs[k] == CATACAL_OK && (best < 0 || jr[k].chi2 < jr[best].chi2)) {
			best = k;
			memcpy(views, w[1], (size_t)nviews * sizeof *views); /* the winner's poses */
		}
	}
	if (best < 0) {
		rc = catacal_diag_set(diag, rcs[1], "joint fit of %d views and %d cylinder points: %s",
		                       nviews, npts, catacal_strerror(rcs[1]));
		goto out;
	}
	al.start = best;
	/* the winner refitted with the sigmas asked for */
	for (v = 0; v < nviews; v++)
		w[1][v] = views[v];
	ms[0] = ms[best];
	rc = joint_from(obs, n, views, w[1], nviews, pts, npts, o, ws, bytes, &ms[0], &jr[0]);
	if (rc) {
		catacal_diag_set(diag, rc, "joint fit of %d views and %d cylinder points: %s", nviews,
		                  npts, catacal_strerror(rc));
		goto out;
	}
	for (v = 0; v < nviews; v++) {
		int en = views[v].enabled;

		views[v] = w[1][v];
		views[v].enabled = en;
	}
	*m = ms[0];
	if (r)
		*r = jr[0];
out:
	if (alone)
		*alone = al;
	free(w[0]);
	free(w[1]);
	free(ws);
	return rc;
}
