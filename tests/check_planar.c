/*
 * The planar-target calibration (catacal/planar.h) on synthetic views of a board with
 * known truth: exact data, noise against the Cramer-Rao bound, an outlier view, a view
 * left out, the pose of one view, and the failure codes.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "catacal/corners.h"
#include "catacal/detect.h"
#include "catacal/params.h"
#include "catacal/planar.h"
#include "planar_synth.h"
#include "testutil.h"

#define NV 12
#define COLS 6
#define ROWS 7
#define SQ 30.0

struct scene {
	struct catacal_model truth;
	struct catacal_planar_obs obs[NV * COLS * ROWS];
	struct catacal_planar_view views[NV];
	int n;
	void *ws;
	size_t ws_bytes;
};

static void scene_make(struct scene *s, int lens, double sigma, uint64_t seed)
{
	struct catacal_rng rng;

	ps_model(&s->truth, lens);
	catacal_rng_seed(&rng, seed);
	s->n = ps_views(&s->truth, 1024, 768, COLS, ROWS, SQ, NV, sigma, &rng, s->obs, s->views);
	ck_assert_int_eq(s->n, NV * COLS * ROWS);
	s->ws_bytes = catacal_planar_workspace_bytes(NV);
	ck_assert(s->ws_bytes > 0);
	s->ws = malloc(s->ws_bytes);
	ck_assert_ptr_nonnull(s->ws);
}

static void intr_of(const struct catacal_model *m, double q[CATACAL_PLANAR_NINTR])
{
	q[CATACAL_PLANAR_U0] = m->u0;
	q[CATACAL_PLANAR_V0] = m->v0;
	q[CATACAL_PLANAR_XI] = sqrt(m->k * (m->k - 2.0)) / (m->k - 1.0);
	q[CATACAL_PLANAR_GAMMA] = m->alpha / (m->k - 1.0);
	q[CATACAL_PLANAR_ASPECT] = m->aspect;
	memcpy(q + CATACAL_PLANAR_K1, m->lens, 4 * sizeof(double));
}

/* Exact corners: the linear start and the LM give back the truth. */
START_TEST(t_exact)
{
	static struct scene s;
	struct catacal_planar_options o;
	struct catacal_planar_report r;
	struct catacal_model m;
	double qt[CATACAL_PLANAR_NINTR], qe[CATACAL_PLANAR_NINTR];
	int rc, i, lens = _i;

	scene_make(&s, lens, 0.0, 11 + lens);
	catacal_planar_options_default(&o);
	o.fit_tangential = lens;
	memset(&m, 0, sizeof m);
	rc = catacal_planar_calibrate(s.obs, s.n, s.views, NV, &o, s.ws, s.ws_bytes, &m, &r);
	ck_assert_msg(rc == CATACAL_OK, "%s", catacal_strerror(rc));
	intr_of(&s.truth, qt);
	intr_of(&m, qe);
	fprintf(stderr, "exact lens=%d: start centre (%.3f, %.3f) xi %.4f gamma %.2f rms0 %.3g -> "
	        "rms %.2e px, %d iterations\n", lens, r.init_centre[0], r.init_centre[1],
	        r.init_xi, r.init_gamma, r.init_rms_px, r.rms_px, r.iterations);
	ck_assert_int_eq(r.views_used, NV);
	ck_assert(r.rms_px < 1e-6);
	/* the start alone: centre within 2 px without any prior */
	ck_assert(hypot(r.init_centre[0] - s.truth.u0, r.init_centre[1] - s.truth.v0) < 2.0);
	for (i = 0; i < CATACAL_PLANAR_NINTR; i++)
		ck_assert_msg(fabs(qe[i] - qt[i]) < 1e-6 * (1.0 + fabs(qt[i])), "param %d: %.9g vs %.9g",
		              i, qe[i], qt[i]);
	for (i = 0; i < NV; i++) {
		ck_assert_int_eq(s.views[i].status, CATACAL_PLANAR_VIEW_USED);
		ck_assert(s.views[i].rms_px < 1e-6);
	}
	free(s.ws);
}
END_TEST

/* Noise of 0.3 px: every fitted intrinsic within 4 of its Cramer-Rao standard deviations
 * of the truth. Case 0: no lens, the lens held (a well-conditioned fit): the reported
 * standard deviations are also those of the bound. Case 1: the full lens fitted, where the
 * centre and the tangential terms trade (the bound on u0 grows to ~1.4 px) and xi with
 * the radial terms: the covariance then changes visibly between the estimate and the
 * truth, so only the errors are checked (the Monte Carlo efficiency is in
 * tests/bench/bench_planar.c). */
START_TEST(t_noise_crb)
{
	static struct scene s;
	struct catacal_planar_options o;
	struct catacal_planar_report r;
	struct catacal_model m;
	double qt[CATACAL_PLANAR_NINTR], qe[CATACAL_PLANAR_NINTR], crb[CATACAL_PLANAR_NINTR];
	const double sigma = 0.3;
	int rc, i, lens = _i;

	scene_make(&s, lens, sigma, 5);
	catacal_planar_options_default(&o);
	o.fit_radial = lens;
	o.fit_tangential = lens;
	rc = catacal_planar_covariance(s.obs, s.n, s.views, NV, &s.truth, &o, sigma, s.ws,
	                               s.ws_bytes, NULL, crb);
	ck_assert_msg(rc == CATACAL_OK, "%s", catacal_strerror(rc));
	memset(&m, 0, sizeof m);
	rc = catacal_planar_calibrate(s.obs, s.n, s.views, NV, &o, s.ws, s.ws_bytes, &m, &r);
	ck_assert_msg(rc == CATACAL_OK, "%s", catacal_strerror(rc));
	intr_of(&s.truth, qt);
	intr_of(&m, qe);
	/* the model's lens is on the pinhole plane, the fit's on the unified plane */
	for (i = 0; i < 4; i++) {
		double km1t = s.truth.k - 1.0, km1e = m.k - 1.0, p = i == 0 ? 2 : i == 1 ? 4 : 1;

		qt[CATACAL_PLANAR_K1 + i] /= pow(km1t, p);
		qe[CATACAL_PLANAR_K1 + i] /= pow(km1e, p);
	}
	ck_assert_int_eq(r.views_used, NV);
	ck_assert_msg(fabs(r.sigma_px - sigma) < 0.1 * sigma, "sigma %.4f", r.sigma_px);
	for (i = 0; i < CATACAL_PLANAR_NINTR; i++) {
		int fitted = i < CATACAL_PLANAR_K1 || lens;

		fprintf(stderr, "lens %d param %d: error %+.3g, crb sd %.3g, reported sd %.3g\n", lens,
		        i, qe[i] - qt[i], crb[i], r.sd[i]);
		if (!fitted) {
			ck_assert(crb[i] == 0.0 && r.sd[i] == 0.0 && qe[i] == qt[i]);
			continue;
		}
		ck_assert(crb[i] > 0.0);
		ck_assert_msg(fabs(qe[i] - qt[i]) < 4.0 * crb[i], "param %d: error %.3g, bound %.3g", i,
		              qe[i] - qt[i], crb[i]);
		if (!lens)
			ck_assert_msg(r.sd[i] > 0.8 * crb[i] && r.sd[i] < 1.25 * crb[i],
			              "param %d: sd %.3g vs bound %.3g", i, r.sd[i], crb[i]);
	}
	free(s.ws);
}
END_TEST

/* A view whose corners are off by 3 px is rejected; the others fit to the noise. */
START_TEST(t_outlier_view)
{
	static struct scene s;
	struct catacal_planar_options o;
	struct catacal_planar_report r;
	struct catacal_model m;
	struct catacal_rng rng;
	int rc, i, bad = 4;

	scene_make(&s, 0, 0.2, 9);
	catacal_rng_seed(&rng, 77);
	for (i = 0; i < s.n; i++)
		if (s.obs[i].view == bad) {
			s.obs[i].u += 3.0 * catacal_rng_normal(&rng);
			s.obs[i].v += 3.0 * catacal_rng_normal(&rng);
		}
	catacal_planar_options_default(&o);
	memset(&m, 0, sizeof m);
	rc = catacal_planar_calibrate(s.obs, s.n, s.views, NV, &o, s.ws, s.ws_bytes, &m, &r);
	ck_assert_msg(rc == CATACAL_OK, "%s", catacal_strerror(rc));
	ck_assert_int_eq(r.views_rejected, 1);
	ck_assert_int_eq(r.views_used, NV - 1);
	ck_assert_int_eq(s.views[bad].status, CATACAL_PLANAR_VIEW_REJECTED);
	ck_assert(s.views[bad].rms_px > 2.0); /* its pose on the final intrinsics */
	/* the RMS of 2-D errors is sqrt(2) sigma, less the fitted parameters' share */
	ck_assert_msg(r.rms_px < 1.1 * sqrt(2.0) * 0.2, "rms %.3f", r.rms_px);
	ck_assert(fabs(m.u0 - s.truth.u0) < 4.0 * r.sd[CATACAL_PLANAR_U0]);
	ck_assert(fabs(m.v0 - s.truth.v0) < 4.0 * r.sd[CATACAL_PLANAR_V0]);
	/* with rejection off the bad view stays and spoils the fit */
	o.reject_ratio = 0.0;
	rc = catacal_planar_calibrate(s.obs, s.n, s.views, NV, &o, s.ws, s.ws_bytes, &m, &r);
	ck_assert_int_eq(rc, CATACAL_OK);
	ck_assert_int_eq(r.views_used, NV);
	ck_assert(r.rms_px > 0.5);
	free(s.ws);
}
END_TEST

/* A view left out is predicted: its pose on the others' intrinsics fits it to the noise;
 * the host's leave-one-view-out gives every view such a figure. */
START_TEST(t_left_out)
{
	static struct scene s;
	struct catacal_planar_options o;
	struct catacal_planar_report r;
	struct catacal_model m;
	struct catacal_diag d;
	double pred[NV], truth_t[NV][3];
	int rc, i, failed = -1;

	scene_make(&s, 0, 0.2, 21);
	for (i = 0; i < NV; i++)
		memcpy(truth_t[i], s.views[i].pose.t, sizeof truth_t[i]);
	catacal_planar_options_default(&o);
	s.views[3].enabled = 0;
	memset(&m, 0, sizeof m);
	rc = catacal_planar_calibrate(s.obs, s.n, s.views, NV, &o, s.ws, s.ws_bytes, &m, &r);
	ck_assert_msg(rc == CATACAL_OK, "%s", catacal_strerror(rc));
	ck_assert_int_eq(r.views_used, NV - 1);
	ck_assert_int_eq(s.views[3].status, CATACAL_PLANAR_VIEW_DISABLED);
	/* 2-D RMS of a view predicted with its pose fitted: about sqrt(2) sigma */
	ck_assert_msg(s.views[3].rms_px > 0.6 * sqrt(2.0) * 0.2 &&
	              s.views[3].rms_px < 1.5 * sqrt(2.0) * 0.2, "%.3f", s.views[3].rms_px);
	s.views[3].enabled = 1;
	rc = catacal_planar_run(s.obs, s.n, s.views, NV, &o, &m, &r, &d);
	ck_assert_msg(rc == CATACAL_OK, "%s", d.msg);
	rc = catacal_planar_lovo(s.obs, s.n, s.views, NV, &o, pred, &failed, &d);
	ck_assert_msg(rc == CATACAL_OK, "%s", d.msg);
	ck_assert_int_eq(failed, 0);
	for (i = 0; i < NV; i++)
		ck_assert_msg(pred[i] > 0.6 * sqrt(2.0) * 0.2 && pred[i] < 1.5 * sqrt(2.0) * 0.2,
		              "view %d: %.3f", i, pred[i]);
	/* the fitted poses are the true ones, within 5 of their standard deviations */
	for (i = 0; i < NV; i++) {
		int k;

		for (k = 0; k < 3; k++) {
			ck_assert(s.views[i].sd[3 + k] > 0.0);
			ck_assert_msg(fabs(s.views[i].pose.t[k] - truth_t[i][k]) < 5.0 * s.views[i].sd[3 + k],
			              "view %d t%d: %.3f vs %.3f (sd %.3f)", i, k, s.views[i].pose.t[k],
			              truth_t[i][k], s.views[i].sd[3 + k]);
		}
	}
	free(s.ws);
}
END_TEST

/* The pose of one view on the true intrinsics, from exact corners. */
START_TEST(t_pose)
{
	static struct scene s;
	struct catacal_planar_pose p;
	double rms, ra[9], rb[9];
	int v, k;

	scene_make(&s, 1, 0.0, 3);
	for (v = 0; v < NV; v++) {
		ck_assert_int_eq(catacal_planar_pose(s.obs, s.n, v, &s.truth, &p, &rms), CATACAL_OK);
		ck_assert(rms < 1e-8);
		catacal_planar_rotation(p.rot, ra);
		catacal_planar_rotation(s.views[v].pose.rot, rb);
		for (k = 0; k < 9; k++)
			ck_assert(fabs(ra[k] - rb[k]) < 1e-9);
		for (k = 0; k < 3; k++)
			ck_assert(fabs(p.t[k] - s.views[v].pose.t[k]) < 1e-6);
	}
	ck_assert_int_eq(catacal_planar_pose(s.obs, 3, 0, &s.truth, &p, &rms),
	                 CATACAL_E_PLANAR_FEW_CORNERS);
	ck_assert(rms == -1.0);
	ck_assert_int_eq(catacal_planar_pose(s.obs, s.n, NV, &s.truth, &p, &rms),
	                 CATACAL_E_PLANAR_FEW_CORNERS);
	ck_assert_int_eq(catacal_planar_pose(NULL, s.n, 0, &s.truth, &p, &rms), CATACAL_E_INVAL);
	free(s.ws);
}
END_TEST

/* Bad input: the exact codes. */
START_TEST(t_errors)
{
	static struct scene s;
	struct catacal_planar_options o, d;
	struct catacal_model m;
	double keep;
	int rc, i;

	scene_make(&s, 0, 0.1, 4);
	catacal_planar_options_default(&d);
	ck_assert_int_eq(catacal_planar_options_check(&d), CATACAL_OK);
	ck_assert_int_eq(catacal_planar_options_check(NULL), CATACAL_E_PLANAR);
	o = d;
	o.reject_ratio = 1.0;
	ck_assert_int_eq(catacal_planar_options_check(&o), CATACAL_E_PLANAR);
	o = d;
	o.min_views = 1;
	ck_assert_int_eq(catacal_planar_options_check(&o), CATACAL_E_PLANAR);
	o = d;
	o.fit_intrinsics = 0; /* with init = 1 */
	ck_assert_int_eq(catacal_planar_options_check(&o), CATACAL_E_PLANAR);
	o = d;
	o.lm_max_iter = 0;
	ck_assert_int_eq(catacal_planar_calibrate(s.obs, s.n, s.views, NV, &o, s.ws, s.ws_bytes,
	                                          &m, NULL), CATACAL_E_PLANAR);
	ck_assert_int_eq(catacal_planar_workspace_bytes(0), 0);
	ck_assert_int_eq(catacal_planar_workspace_bytes(CATACAL_PLANAR_MAX_VIEWS + 1), 0);
	ck_assert_int_eq(catacal_planar_calibrate(s.obs, s.n, s.views, NV, &d, s.ws,
	                                          s.ws_bytes - 1, &m, NULL), CATACAL_E_BUFFER);
	ck_assert_int_eq(catacal_planar_calibrate(s.obs, s.n, s.views, NV, &d, NULL, s.ws_bytes,
	                                          &m, NULL), CATACAL_E_INVAL);
	ck_assert_int_eq(catacal_planar_calibrate(s.obs, 0, s.views, NV, &d, s.ws, s.ws_bytes, &m,
	                                          NULL), CATACAL_E_INVAL);
	s.obs[5].view = NV;
	ck_assert_int_eq(catacal_planar_calibrate(s.obs, s.n, s.views, NV, &d, s.ws, s.ws_bytes,
	                                          &m, NULL), CATACAL_E_INVAL);
	s.obs[5].view = 0;
	keep = s.obs[7].u;
	s.obs[7].u = NAN;
	ck_assert_int_eq(catacal_planar_calibrate(s.obs, s.n, s.views, NV, &d, s.ws, s.ws_bytes,
	                                          &m, NULL), CATACAL_E_NONFINITE);
	s.obs[7].u = keep;
	/* too few views: all but two disabled */
	for (i = 2; i < NV; i++)
		s.views[i].enabled = 0;
	ck_assert_int_eq(catacal_planar_calibrate(s.obs, s.n, s.views, NV, &d, s.ws, s.ws_bytes,
	                                          &m, NULL), CATACAL_E_PLANAR_FEW_VIEWS);
	for (i = 0; i < NV; i++)
		s.views[i].enabled = 1;
	/* a view with 7 corners (spread over the board: its pose stays determined) takes no
	 * part in the fit and says why */
	{
		static struct catacal_planar_obs few[NV * COLS * ROWS];
		int k = 0;

		for (i = 0; i < s.n; i++) {
			int ci = (int)(s.obs[i].x / SQ + 0.5), cj = (int)(s.obs[i].y / SQ + 0.5);

			if (s.obs[i].view != 2 || ((ci == 0 || ci == COLS - 1) &&
			                           (cj == 0 || cj == 3 || cj == ROWS - 1)) ||
			    (ci == 2 && cj == 2))
				few[k++] = s.obs[i];
		}
		rc = catacal_planar_calibrate(few, k, s.views, NV, &d, s.ws, s.ws_bytes, &m, NULL);
		ck_assert_msg(rc == CATACAL_OK, "%s", catacal_strerror(rc));
		ck_assert_int_eq(s.views[2].status, CATACAL_PLANAR_VIEW_FEW);
		ck_assert_int_eq(s.views[2].corners, 7);
		ck_assert(s.views[2].rms_px >= 0.0 && s.views[2].rms_px < 1.5 * sqrt(2.0) * 0.1);
	}
	free(s.ws);
}
END_TEST

/* The host path: a corner file written, read by catacal-planar, its *.params and JSON. */
START_TEST(t_tool)
{
	static struct scene s;
	struct catacal_corner_set set;
	struct catacal_params p;
	struct catacal_diag d;
	struct catacal_planar_obs *obs = NULL;
	const char *cf = tu_tmp("views.corners"), *pf = tu_tmp("planar.params");
	const char *jf = tu_tmp("planar.json");
	char *out = NULL, *json;
	int v, i, k, n2 = 0, rc;

	scene_make(&s, 0, 0.1, 8);
	memset(&set, 0, sizeof set);
	set.cols = COLS;
	set.rows = ROWS;
	set.square_mm = SQ;
	set.width = 1024;
	set.height = 768;
	set.nviews = NV;
	set.views = calloc(NV, sizeof *set.views);
	ck_assert_ptr_nonnull(set.views);
	for (v = 0; v < NV; v++) {
		snprintf(set.views[v].image, sizeof set.views[v].image, "view%02d.png", v);
		set.views[v].corners = calloc(COLS * ROWS, sizeof(struct catacal_corner));
		ck_assert_ptr_nonnull(set.views[v].corners);
		for (i = 0, k = 0; i < s.n; i++)
			if (s.obs[i].view == v) {
				struct catacal_corner *c = &set.views[v].corners[k++];

				c->i = (int)(s.obs[i].x / SQ + 0.5);
				c->j = (int)(s.obs[i].y / SQ + 0.5);
				c->u = s.obs[i].u;
				c->v = s.obs[i].v;
			}
		set.views[v].n = k;
	}
	ck_assert_int_eq(catacal_planar_obs_from_corners(&set, &obs, &n2, &d), CATACAL_OK);
	ck_assert_int_eq(n2, s.n);
	for (i = 0; i < n2; i++) /* same order: views in turn, corners as written */
		ck_assert(obs[i].view == s.obs[i].view && fabs(obs[i].x - s.obs[i].x) < 1e-12 &&
		          obs[i].u == s.obs[i].u);
	free(obs);
	ck_assert_msg(catacal_corners_write(cf, &set, &d) == CATACAL_OK, "%s", d.msg);
	catacal_corners_free(&set);
	rc = tu_run(&out, "'%s/bin/catacal-planar' -q --lovo -o '%s' --json '%s' '%s'", BUILD_DIR,
	            pf, jf, cf);
	ck_assert_msg(rc == 0, "exit %d: %s", rc, out);
	free(out);
	ck_assert_msg(catacal_params_read(pf, &p, &d) == CATACAL_OK, "%s", d.msg);
	ck_assert_msg(fabs(p.model.u0 - s.truth.u0) < 1.0 && fabs(p.model.v0 - s.truth.v0) < 1.0,
	              "centre (%.3f, %.3f)", p.model.u0, p.model.v0);
	ck_assert(fabs(p.model.aspect - s.truth.aspect) < 0.005);
	ck_assert_int_eq(p.width, 1024);
	json = tu_read_file(jf, NULL);
	ck_assert_ptr_nonnull(json);
	ck_assert_msg(strstr(json, "\"views_used\": 12,") != NULL, "%s", json);
	ck_assert(strstr(json, "\"lovo\": {\"folds\": 12, \"folds_failed\": 0") != NULL);
	free(json);
	/* a missing file: exit 3 (input), nothing written */
	rc = tu_run(&out, "'%s/bin/catacal-planar' -q -o '%s' '%s'", BUILD_DIR,
	            tu_tmp("none.params"), tu_tmp("missing.corners"));
	ck_assert_msg(rc == 3, "exit %d: %s", rc, out);
	free(out);
	ck_assert_ptr_null(tu_read_file(tu_tmp("none.params"), NULL));
	/* JSON on stdout: one document, no text mixed in; also on failure, with the status */
	rc = tu_run(&out, "{ '%s/bin/catacal-planar' -j - '%s' 2>/dev/null; }", BUILD_DIR, cf);
	ck_assert_msg(rc == 0 && out[0] == '{' && strstr(out, "\"catacal_planar\": 1,") &&
	                      strstr(out, "\"ok\": true") && strcmp(out + strlen(out) - 2, "}\n") == 0,
	              "exit %d: %s", rc, out);
	free(out);
	rc = tu_run(&out, "{ '%s/bin/catacal-planar' -j - '%s' 2>/dev/null; }", BUILD_DIR,
	            tu_tmp("missing.corners"));
	ck_assert_msg(rc == 3 && out[0] == '{' && strstr(out, "\"ok\": false") &&
	                      strstr(out, "\"exit_status\": 3") && strstr(out, "\"stage\": \"input\""),
	              "exit %d: %s", rc, out);
	free(out);
	rc = tu_run(&out, "{ '%s/bin/catacal-planar' --min-views 99 -j - '%s' 2>/dev/null; }",
	            BUILD_DIR, cf);
	ck_assert_msg(rc == 5 && strstr(out, "\"exit_status\": 5, \"code\": -271") &&
	                      strstr(out, "\"stage\": \"calibrate\""),
	              "exit %d: %s", rc, out);
	free(out);
	{ /* with the cylinder's points of the same camera: the joint fit, the pose written */
		static struct catacal_point pts[400];
		struct catacal_pattern pat;
		struct catacal_model t = s.truth;
		struct catacal_rng rng;
		const char *ptf = tu_tmp("cyl.points"), *pj = tu_tmp("joint.params");
		int np;

		ps_cylinder_setup(&pat, &t);
		catacal_rng_seed(&rng, 3);
		np = ps_cylinder(&t, &pat, 1024, 768, 0.02, &rng, pts, 400);
		ck_assert_int_eq(catacal_points_write(ptf, 1024, 768, pts, np, &d), CATACAL_OK);
		rc = tu_run(&out, "{ '%s/bin/catacal-planar' --cylinder-points '%s' -o '%s' -j - '%s' "
		            "2>/dev/null; }", BUILD_DIR, ptf, pj, cf);
		ck_assert_msg(rc == 0 && strstr(out, "\"joint\": {") && strstr(out, "\"ok\": true"),
		              "exit %d: %s", rc, out);
		free(out);
		ck_assert_msg(catacal_params_read(pj, &p, &d) == CATACAL_OK, "%s", d.msg);
		ck_assert_msg(fabs(p.model.dz - t.dz) < 0.3 && fabs(p.model.psi - t.psi) < 1e-3 &&
		                      fabs(p.model.u0 - t.u0) < 0.05,
		              "dz %.3f psi %.5f u0 %.3f", p.model.dz, p.model.psi, p.model.u0);
		/* another image size: refused as input (3) */
		ck_assert_int_eq(catacal_points_write(ptf, 640, 480, pts, 0, &d), CATACAL_OK);
		rc = tu_run(&out, "{ '%s/bin/catacal-planar' --cylinder-points '%s' -j - '%s' "
		            "2>/dev/null; }", BUILD_DIR, ptf, cf);
		ck_assert_msg(rc == 3 && strstr(out, "\"code\": -278"), "exit %d: %s", rc, out);
		free(out);
		rc = tu_run(&out, "'%s/bin/catacal-planar' --lovo --cylinder-points '%s' '%s'",
		            BUILD_DIR, ptf, cf);
		ck_assert_msg(rc == 2, "exit %d: %s", rc, out);
		free(out);
	}
	rc = tu_run(&out, "{ '%s/bin/catacal-planar' --reject-ratio 0.5 -j - '%s' 2>/dev/null; }",
	            BUILD_DIR, cf);
	ck_assert_msg(rc == 2 && strstr(out, "\"exit_status\": 2") && strstr(out, "\"stage\": \"usage\""),
	              "exit %d: %s", rc, out);
	free(out);
	free(s.ws);
}
END_TEST

/* fit_radial = CATACAL_PLANAR_RADIAL_K1: k1 fitted, k2 held at 0; values beyond refused. */
START_TEST(t_k1_only)
{
	static struct scene s;
	struct catacal_planar_options o;
	struct catacal_planar_report r;
	struct catacal_model m;
	int rc;

	scene_make(&s, 0, 0.1, 21);
	catacal_planar_options_default(&o);
	o.fit_radial = CATACAL_PLANAR_RADIAL_K1;
	ck_assert_int_eq(catacal_planar_options_check(&o), CATACAL_OK);
	memset(&m, 0, sizeof m);
	rc = catacal_planar_calibrate(s.obs, s.n, s.views, NV, &o, s.ws, s.ws_bytes, &m, &r);
	ck_assert_msg(rc == CATACAL_OK, "%s", catacal_strerror(rc));
	ck_assert(m.lens[CATACAL_LENS_K2] == 0.0 && r.sd[CATACAL_PLANAR_K2] == 0.0);
	ck_assert(r.sd[CATACAL_PLANAR_K1] > 0.0);
	ck_assert_int_eq(r.nfit, 6 + 6 * NV);
	ck_assert(fabs(m.u0 - s.truth.u0) < 4.0 * r.sd[CATACAL_PLANAR_U0]);
	o.fit_radial = CATACAL_PLANAR_RADIAL_K1 + 1;
	ck_assert_int_eq(catacal_planar_options_check(&o), CATACAL_E_PLANAR);
	free(s.ws);
}
END_TEST

/* The unified-plane intrinsics of a model, as the planar fit's covariance orders them. */
static void intr_unified(const struct catacal_model *m, double q[CATACAL_PLANAR_NINTR])
{
	double km1 = m->k - 1.0;

	intr_of(m, q);
	q[CATACAL_PLANAR_K1] /= km1 * km1;
	q[CATACAL_PLANAR_K2] /= km1 * km1 * km1 * km1;
	q[CATACAL_PLANAR_P1] /= km1;
	q[CATACAL_PLANAR_P2] /= km1;
}

/* One cylinder image and board views of one camera with a lens: the joint fit gets every
 * intrinsic within 4 of its reported sd, estimates both kinds' noise, and the cylinder
 * alone (no lens) is far off in k; with _i = 1 the cylinder tilted and its tilts fitted,
 * and a view spoiled by +-1.5 px is rejected. */
START_TEST(t_joint)
{
	static struct catacal_planar_obs obs[NV * COLS * ROWS];
	static struct catacal_point pts[400];
	struct catacal_planar_view views[NV];
	struct catacal_planar_joint_options o;
	struct catacal_planar_joint_report r;
	struct catacal_planar_joint_alone al;
	struct catacal_pattern pat;
	struct catacal_model t, m;
	struct catacal_diag d;
	struct catacal_rng rng;
	double qt[CATACAL_PLANAR_NINTR], qe[CATACAL_PLANAR_NINTR];
	int n, np, rc, i, tilt = _i;

	ps_model(&t, 1);
	t.lens[CATACAL_LENS_P1] = t.lens[CATACAL_LENS_P2] = 0.0;
	ps_cylinder_setup(&pat, &t);
	if (tilt) {
		t.tilt_x = 0.012;
		t.tilt_y = -0.02;
	}
	catacal_rng_seed(&rng, 5 + (uint64_t)tilt);
	n = ps_views(&t, 1024, 768, COLS, ROWS, SQ, NV, 0.1, &rng, obs, views);
	np = ps_cylinder(&t, &pat, 1024, 768, 0.02, &rng, pts, 400);
	ck_assert_int_eq(n, NV * COLS * ROWS);
	ck_assert_int_gt(np, 100);
	if (tilt)
		for (i = 0; i < n; i++)
			if (obs[i].view == 4)
				obs[i].u += i % 2 ? 1.5 : -1.5; /* no pose absorbs it */
	catacal_planar_joint_options_default(&o);
	o.fit_tilt = tilt;
	o.fit_k2 = 1; /* the truth has a k2 */
	rc = catacal_planar_joint_run(obs, n, views, NV, pts, np, &o, &m, &r, &al, &d);
	ck_assert_msg(rc == CATACAL_OK, "%s", d.msg);
	intr_unified(&t, qt);
	intr_unified(&m, qe);
	for (i = 0; i < 7; i++) {
		fprintf(stderr, "joint tilt=%d param %d: error %+.3g, sd %.3g\n", tilt, i,
		        qe[i] - qt[i], r.sd[i]);
		ck_assert_msg(fabs(qe[i] - qt[i]) < 4.0 * r.sd[i] && r.sd[i] > 0.0, "param %d", i);
	}
	fprintf(stderr, "joint tilt=%d: sigma board %.4f cyl %.4f, rms %.4f %.4f, k %.4f (cylinder "
	        "alone %.4f, truth %.4f), pose (%.3f %.3f %.3f) psi %.5f tilts %.5f %.5f\n", tilt,
	        r.sigma_board_px, r.sigma_cyl_px, r.board_rms_px, r.cyl_rms_px, m.k,
	        al.cylinder.k, t.k, m.dx, m.dy, m.dz, m.psi, m.tilt_x, m.tilt_y);
	ck_assert(fabs(r.sigma_board_px / 0.1 - 1.0) < 0.2 && fabs(r.sigma_cyl_px / 0.02 - 1.0) < 0.2);
	ck_assert(fabs(al.cylinder.k - t.k) > 10.0 * r.sd_k); /* the lens the cylinder cannot see */
	ck_assert(fabs(m.k - t.k) < 4.0 * r.sd_k);
	ck_assert(fabs(m.dx - t.dx) < 0.05 && fabs(m.dy - t.dy) < 0.05 && fabs(m.dz - t.dz) < 0.3);
	ck_assert(fabs(m.psi - t.psi) < 4.0 * r.cyl_sd[2] + 1e-9);
	ck_assert(fabs(m.tilt_x - t.tilt_x) < 1e-3 && fabs(m.tilt_y - t.tilt_y) < 1e-3);
	ck_assert_int_eq(r.cyl_points, np);
	ck_assert_int_eq(r.views_rejected, tilt);
	ck_assert_int_eq(views[4].status, tilt ? CATACAL_PLANAR_VIEW_REJECTED : CATACAL_PLANAR_VIEW_USED);
	ck_assert_int_eq(r.nfit, 7 + 6 * (NV - tilt) + (tilt ? 6 : 4));
	/* errors: options, too few cylinder points, a bad start */
	o.sigma_cyl_px = -1.0;
	ck_assert_int_eq(catacal_planar_joint_run(obs, n, views, NV, pts, np, &o, &m, &r, NULL, &d),
	                 CATACAL_E_JOINT);
	catacal_planar_joint_options_default(&o);
	ck_assert_int_eq(catacal_planar_joint_run(obs, n, views, NV, pts, 3, &o, &m, &r, NULL, &d),
	                 CATACAL_E_JOINT_CYLINDER);
	{
		void *ws = malloc(catacal_planar_joint_workspace_bytes(NV));

		ck_assert_ptr_nonnull(ws);
		m.k = 1.5;
		ck_assert_int_eq(catacal_planar_joint(obs, n, views, NV, pts, np, &o, ws,
		                                      catacal_planar_joint_workspace_bytes(NV), &m, &r),
		                 CATACAL_E_MODEL_K);
		ck_assert_int_eq(catacal_planar_joint(obs, n, views, NV, pts, np, &o, ws, 8, &m, &r),
		                 CATACAL_E_BUFFER);
		free(ws);
	}
}
END_TEST

Suite *catacal_suite_planar(void);
Suite *catacal_suite_planar(void)
{
	Suite *s = suite_create("planar");
	TCase *tc = tu_tcase("planar", 60);

	tcase_add_loop_test(tc, t_exact, 0, 2);
	tcase_add_loop_test(tc, t_noise_crb, 0, 2);
	tcase_add_test(tc, t_outlier_view);
	tcase_add_test(tc, t_left_out);
	tcase_add_test(tc, t_pose);
	tcase_add_test(tc, t_errors);
	tcase_add_test(tc, t_tool);
	tcase_add_loop_test(tc, t_joint, 0, 2);
	tcase_add_test(tc, t_k1_only);
	suite_add_tcase(s, tc);
	return s;
}
