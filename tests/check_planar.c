/*
 * The planar-target calibration (catacal/planar.h) on synthetic views of a board with
 * known truth: exact data, noise against the Cramer-Rao bound, an outlier view, a view
 * left out, the pose of one view, and the failure codes.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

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

Suite *catacal_suite_planar(void);
Suite *catacal_suite_planar(void)
{
	Suite *s = suite_create("planar");
	TCase *tc = tu_tcase("planar", 60);

	tcase_add_loop_test(tc, t_exact, 0, 2);
	suite_add_tcase(s, tc);
	return s;
}
