/*
 * Planar calibration, host side (catacal/planar.h): observations from a corner file,
 * the workspace allocated, leave-one-view-out.
 */
#include <stdlib.h>
#include <string.h>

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

	catacal__diag_clear(diag);
	if (obs)
		*obs = NULL;
	if (n)
		*n = 0;
	if (!s || !obs || !n)
		return catacal__diag_set(diag, CATACAL_E_INVAL, "planar: no corner set or outputs");
	rc = catacal_corners_check(s, diag);
	if (rc)
		return rc;
	if (s->nviews > CATACAL_PLANAR_MAX_VIEWS)
		return catacal__diag_set(diag, CATACAL_E_INVAL,
		                        "planar: %d views, more than the %d a calibration takes",
		                        s->nviews, CATACAL_PLANAR_MAX_VIEWS);
	for (v = 0; v < s->nviews; v++)
		total += s->views[v].n;
	if (total == 0)
		return catacal__diag_set(diag, CATACAL_E_PLANAR_FEW_CORNERS,
		                        "planar: the corner set has no corner in any of its %d views",
		                        s->nviews);
	o = malloc((size_t)total * sizeof *o);
	if (!o)
		return catacal__diag_set(diag, CATACAL_E_NOMEM, "planar: out of memory");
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

	catacal__diag_clear(diag);
	if (bytes == 0)
		return catacal__diag_set(diag, CATACAL_E_INVAL, "planar: %d views (1 .. %d)", nviews,
		                        CATACAL_PLANAR_MAX_VIEWS);
	ws = malloc(bytes);
	if (!ws)
		return catacal__diag_set(diag, CATACAL_E_NOMEM, "planar: out of memory");
	rc = catacal_planar_calibrate(obs, n, views, nviews, o, ws, bytes, m, r);
	free(ws);
	if (rc)
		return catacal__diag_set(diag, rc, "planar calibration over %d views: %s", nviews,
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

	catacal__diag_clear(diag);
	if (folds_failed)
		*folds_failed = 0;
	if (!obs || !views || !o || !pred_px || bytes == 0)
		return catacal__diag_set(diag, CATACAL_E_INVAL, "planar lovo: bad arguments");
	w = malloc((size_t)nviews * sizeof *w);
	ws = malloc(bytes);
	if (!w || !ws) {
		free(w);
		free(ws);
		return catacal__diag_set(diag, CATACAL_E_NOMEM, "planar lovo: out of memory");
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
