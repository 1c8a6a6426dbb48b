/*
 * The calibration chain and validation (catacal/calib.h, catacal/validate.h): exact
 * recovery through every stage, stage-named failures, the Nelder-Mead report, the
 * paper's steps against the joint refinement, deterministic cross-validation and
 * jackknife, the chi-square tail, correspondence files, and the catacal-calib tool.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "catacal.h"
#include "catacal/calib.h"
#include "catacal/detect.h"
#include "catacal/render.h"
#include "catacal/validate.h"
#include "synth.h"
#include "testutil.h"

#define NP CATACAL_NPARAMS
#define TOOL BUILD_DIR "/bin/catacal-calib"

static const char *const pname[NP] = {"u0", "v0", "k", "alpha", "dx", "dy", "dz", "psi"};

static void start_model(struct catacal_model *m)
{
	/* nothing but the aspect is used with the centre from the points: poison the rest */
	catacal_model_default(m);
	m->u0 = m->v0 = m->k = m->alpha = m->dx = m->dy = m->dz = m->psi = -1e9;
	m->aspect = 1.0;
}

/* Exact correspondences of random models: every parameter back to 1e-9 relative. */
START_TEST(t_chain_exact)
{
	static struct catacal_point pts[24 * 6];
	struct catacal_rng r;
	struct catacal_calib_options o;
	double worst[2][NP] = {{0}};
	int t, i, method, maxev = 0;

	catacal_rng_seed(&r, 2024);
	catacal_calib_options_default(&o);
	for (t = 0; t < 150; t++) {
		struct catacal_model m;
		double p[NP];
		int n, lines = 5 + (int)catacal_rng_below(&r, 20), circles = 3 + (int)catacal_rng_below(&r, 4);

		synth_random_model(&r, &m);
		n = synth_points(&m, lines, circles, 0.0, NULL, pts);
		catacal_model_get_params(&m, p);
		for (method = 0; method < 2; method++) {
			struct catacal_model e;
			struct catacal_calib_report rep;
			struct catacal_diag d;
			double q[NP];

			o.psi_method = method ? CATACAL_CALIB_PSI_TRIPLETS : CATACAL_CALIB_PSI_LINEAR;
			start_model(&e);
			ck_assert_msg(catacal_calib_solve(pts, n, &o, &e, &rep, &d) == CATACAL_OK,
			              "model %d: %s", t, d.msg);
			ck_assert_int_eq(rep.stage, CATACAL_CALIB_STAGE_DONE);
			ck_assert_int_gt(rep.nm_result, 0);
			ck_assert_int_eq(rep.refined, 1);
			catacal_model_get_params(&e, q);
			q[CATACAL_P_PSI] = p[CATACAL_P_PSI] + remainder(q[CATACAL_P_PSI] - p[CATACAL_P_PSI],
			                                                2.0 * M_PI);
			for (i = 0; i < NP; i++)
				worst[method][i] = fmax(worst[method][i], fabs(q[i] - p[i]) / fabs(p[i]));
			if (rep.nm_evaluations > maxev)
				maxev = rep.nm_evaluations;
		}
	}
	for (method = 0; method < 2; method++) {
		printf("chain exact (%s psi), 150 random models:", method ? "triplet" : "linear");
		for (i = 0; i < NP; i++) {
			printf(" %s %.1e", pname[i], worst[method][i]);
			ck_assert_msg(worst[method][i] < 1e-9, "%s: %g", pname[i], worst[method][i]);
		}
		printf("\n");
	}
	printf("chain exact: at most %d Nelder-Mead evaluations\n", maxev);
}
END_TEST

/* Failures name their stage and say what to try; the model is left alone. */
START_TEST(t_chain_failures)
{
	struct catacal_model m, e, keep;
	struct catacal_point pts[85], sub[85];
	struct catacal_calib_options o;
	struct catacal_calib_report rep;
	struct catacal_diag d;
	int n = synth_paper(0.0, NULL, &m, pts), i, k = 0;

	catacal_calib_options_default(&o);
	start_model(&e);
	keep = e;
	ck_assert_int_eq(catacal_calib_solve(pts, 10, &o, &e, &rep, &d), CATACAL_E_SOLVE_FEW_LINES);
	ck_assert_int_eq(rep.stage, CATACAL_CALIB_STAGE_INPUT);
	ck_assert_ptr_nonnull(strstr(d.msg, "input stage"));
	ck_assert_ptr_nonnull(strstr(d.msg, "3 vertical lines"));
	ck_assert_int_eq(memcmp(&e, &keep, sizeof e), 0);
	ck_assert_int_eq(catacal_calib_solve(pts, 3, &o, &e, &rep, &d), CATACAL_E_SOLVE_FEW_POINTS);
	for (i = 0; i < n; i++)
		if (pts[i].circle < 2)
			sub[k++] = pts[i];
	ck_assert_int_eq(catacal_calib_solve(sub, k, &o, &e, &rep, &d), CATACAL_E_SOLVE_FEW_CIRCLES);
	ck_assert_ptr_nonnull(strstr(d.msg, "circles"));
	/* one point per line: no line to intersect */
	k = 0;
	for (i = 0; i < n; i++)
		if (pts[i].circle == pts[i].line % 5)
			sub[k++] = pts[i];
	ck_assert_int_ge(k, 17);
	ck_assert_int_eq(catacal_calib_solve(sub, k, &o, &e, &rep, &d), CATACAL_E_SOLVE_DEGENERATE);
	ck_assert_int_eq(rep.stage, CATACAL_CALIB_STAGE_CENTRE);
	ck_assert_ptr_nonnull(strstr(d.msg, "centre stage"));
	/* an image read out mirrored (u reversed): nothing fits with positive alpha, or badly */
	memcpy(sub, pts, sizeof pts);
	for (i = 0; i < n; i++)
		sub[i].px[0] = 2.0 * m.u0 - sub[i].px[0];
	i = catacal_calib_solve(sub, n, &o, &e, &rep, &d);
	ck_assert(i != CATACAL_OK || rep.lm.rms_px > 1.0);
	/* bad options */
	o.nm_maxeval = 5;
	ck_assert_int_eq(catacal_calib_solve(pts, n, &o, &e, &rep, &d), CATACAL_E_INVAL);
	ck_assert_ptr_nonnull(strstr(d.msg, "nm_maxeval"));
	catacal_calib_options_default(&o);
	o.k_start = 1.5;
	ck_assert_int_eq(catacal_calib_solve(pts, n, &o, &e, &rep, &d), CATACAL_E_INVAL);
	for (i = CATACAL_CALIB_STAGE_INPUT; i <= CATACAL_CALIB_STAGE_DONE; i++)
		ck_assert_str_ne(catacal_calib_stage_name(i), "unknown");
}
END_TEST

/* A centre given by the caller (the detector's) is used, and the refinement corrects it. */
START_TEST(t_centre_given)
{
	struct catacal_model m, e;
	struct catacal_point pts[85];
	struct catacal_calib_options o;
	struct catacal_calib_report rep;
	struct catacal_diag d;
	int n = synth_paper(0.0, NULL, &m, pts);

	catacal_calib_options_default(&o);
	o.centre = CATACAL_CALIB_CENTRE_GIVEN;
	start_model(&e);
	e.u0 = m.u0 + 0.8;
	e.v0 = m.v0 - 0.5;
	ck_assert_int_eq(catacal_calib_solve(pts, n, &o, &e, &rep, &d), CATACAL_OK);
	ck_assert_double_eq(rep.centre[0], m.u0 + 0.8); /* the stage kept it */
	ck_assert_double_eq(rep.centre[1], m.v0 - 0.5);
	ck_assert(fabs(rep.paper.u0 - m.u0 - 0.8) < 1e-12); /* the paper's steps do not move it */
	ck_assert(rep.paper_rms_px > 0.1);
	ck_assert(fabs(e.u0 - m.u0) < 1e-9 && fabs(e.v0 - m.v0) < 1e-9);
	ck_assert(fabs(e.k - m.k) < 1e-9 * m.k);
	start_model(&e);
	e.u0 = NAN;
	ck_assert_int_eq(catacal_calib_solve(pts, n, &o, &e, &rep, &d), CATACAL_E_MODEL_NONFINITE);
	ck_assert_int_eq(rep.stage, CATACAL_CALIB_STAGE_CENTRE);
}
END_TEST

/* NLopt's result code and evaluation count reach the report; psi + pi is refused. */
START_TEST(t_nm_report)
{
	struct catacal_model m, e;
	struct catacal_point pts[85];
	struct catacal_calib_options o;
	struct catacal_calib_report rep;
	struct catacal_diag d;
	int n = synth_paper(0.0, NULL, &m, pts);

	catacal_calib_options_default(&o);
	memset(&rep, 0, sizeof rep);
	e = m;
	e.k = e.alpha = e.dz = 0.0;
	ck_assert_int_eq(catacal_calib_nelder_mead(pts, n, &o, &e, &rep, &d), CATACAL_OK);
	printf("nm: %s after %d evaluations, cost %.3g; k %.12f dz %.12f\n",
	       catacal_calib_nlopt_string(rep.nm_result), rep.nm_evaluations, rep.nm_cost, e.k, e.dz);
	ck_assert(rep.nm_result == 3 || rep.nm_result == 4); /* FTOL or XTOL reached */
	ck_assert_int_gt(rep.nm_evaluations, 20);
	ck_assert_int_le(rep.nm_evaluations, o.nm_maxeval);
	ck_assert(fabs(e.k - m.k) < 1e-7 && fabs(e.dz - m.dz) < 1e-6 &&
	          fabs(e.alpha - m.alpha) < 1e-5);
	ck_assert_double_eq(rep.nm_start[0], 0.0); /* the top circle's height */
	ck_assert_double_eq(rep.nm_start[1], 3.0);
	ck_assert(rep.nm_lower[1] > 2.0 && rep.nm_upper[1] == o.k_max);
	ck_assert(rep.nm_lower[0] < -40.0 && rep.nm_upper[0] > 0.0);

	o.nm_maxeval = 10;
	e = m;
	ck_assert_int_eq(catacal_calib_nelder_mead(pts, n, &o, &e, &rep, &d), CATACAL_OK);
	ck_assert_int_eq(rep.nm_result, 5); /* NLOPT_MAXEVAL_REACHED */
	ck_assert_str_eq(catacal_calib_nlopt_string(rep.nm_result), "NLOPT_MAXEVAL_REACHED");
	ck_assert_int_eq(rep.nm_evaluations, 10);
	ck_assert_str_eq(catacal_calib_nlopt_string(-4), "NLOPT_ROUNDOFF_LIMITED");
	ck_assert_str_eq(catacal_calib_nlopt_string(77), "unknown");

	catacal_calib_options_default(&o);
	e = m;
	e.psi += M_PI;
	ck_assert_int_eq(catacal_calib_nelder_mead(pts, n, &o, &e, &rep, &d),
	                 CATACAL_E_SOLVE_INVISIBLE);
	ck_assert_ptr_nonnull(strstr(d.msg, "psi"));
	ck_assert(isfinite(rep.nm_cost));
}
END_TEST

/*
 * The paper's steps against the joint refinement on noisy data: the refinement's
 * centre is closer to the truth on average (DESIGN.md 4: ~2.2x smaller spread).
 */
START_TEST(t_paper_vs_joint)
{
	struct catacal_rng r;
	struct catacal_calib_options o;
	double se_paper = 0.0, se_joint = 0.0;
	int t;

	catacal_rng_seed(&r, 8);
	catacal_calib_options_default(&o);
	for (t = 0; t < 100; t++) {
		struct catacal_model m, e;
		struct catacal_point pts[85];
		struct catacal_calib_report rep;
		int n = synth_paper(0.1, &r, &m, pts);

		start_model(&e);
		ck_assert_int_eq(catacal_calib_solve(pts, n, &o, &e, &rep, NULL), CATACAL_OK);
		se_paper += pow(rep.paper.u0 - m.u0, 2) + pow(rep.paper.v0 - m.v0, 2);
		se_joint += pow(e.u0 - m.u0, 2) + pow(e.v0 - m.v0, 2);
		ck_assert(rep.lm.rms_px <= rep.paper_rms_px + 1e-12);
		ck_assert(rep.time_s[0] > 0.0);
	}
	printf("centre RMS error over 100 noisy fits: paper's steps %.4f px, joint %.4f px (%.2fx)\n",
	       sqrt(se_paper / 200), sqrt(se_joint / 200), sqrt(se_paper / se_joint));
	ck_assert(se_paper > 2.0 * se_joint);
}
END_TEST

START_TEST(t_residuals)
{
	struct catacal_model m;
	struct catacal_point pts[85];
	struct catacal_residuals res;
	double err[85];
	int n = synth_paper(0.0, NULL, &m, pts);

	pts[10].px[0] += 3.0;
	pts[11].px[1] -= 4.0;
	ck_assert_int_eq(catacal_validate_residuals(&m, pts, n, err, &res), CATACAL_OK);
	ck_assert_int_eq(res.points, 85);
	ck_assert_int_eq(res.worst, 11);
	ck_assert_double_eq_tol(res.max_px, 4.0, 1e-9);
	ck_assert_double_eq_tol(res.mean_px, 7.0 / 85, 1e-9);
	ck_assert_double_eq_tol(res.rms_px, sqrt(25.0 / 85), 1e-9);
	ck_assert_double_eq_tol(err[10], 3.0, 1e-9);
	m.k = 1.0;
	ck_assert_int_eq(catacal_validate_residuals(&m, pts, n, err, &res), CATACAL_E_MODEL_K);
	catacal_model_default(&m);
	m.dz = -80.0;
	ck_assert_int_eq(catacal_validate_residuals(&m, pts, n, err, &res),
	                 CATACAL_E_SOLVE_INVISIBLE);
}
END_TEST

START_TEST(t_crossval)
{
	struct catacal_model m, start;
	struct catacal_point pts[85];
	struct catacal_calib_options co;
	struct catacal_crossval_options xo;
	struct catacal_crossval a, b, c;
	struct catacal_diag d;
	struct catacal_rng r;
	int n;

	catacal_rng_seed(&r, 4);
	n = synth_paper(0.1, &r, &m, pts);
	catacal_calib_options_default(&co);
	catacal_crossval_options_default(&xo);
	ck_assert_int_eq(xo.fit_points, 15);
	ck_assert_int_eq(xo.repetitions, 100);
	start_model(&start);
	ck_assert_int_eq(catacal_validate_crossval(pts, n, &co, &start, &xo, &a, &d), CATACAL_OK);
	memset(&b, 0x5a, sizeof b);
	ck_assert_int_eq(catacal_validate_crossval(pts, n, &co, &start, &xo, &b, &d), CATACAL_OK);
	ck_assert_int_eq(memcmp(&a, &b, sizeof a), 0); /* same seed, same numbers */
	xo.seed = 2;
	ck_assert_int_eq(catacal_validate_crossval(pts, n, &co, &start, &xo, &c, &d), CATACAL_OK);
	ck_assert(c.mean_test_px != a.mean_test_px);
	printf("crossval (sigma 0.1 px): mean test error %.4f px, median %.4f, max %.4f; fit RMS "
	       "%.4f; %d fits, %d failed, %d redrawn\n",
	       a.mean_test_px, a.median_test_px, a.max_test_px, a.mean_fit_rms_px, a.repetitions,
	       a.failures, a.redraws);
	ck_assert_int_eq(a.repetitions + a.failures, 100);
	ck_assert_int_eq(a.test_points, 70);
	/* testing on unseen points costs more than the noise level, and not absurdly more */
	ck_assert(a.mean_test_px > 0.1 && a.mean_test_px < 0.3);
	ck_assert(a.max_test_px >= a.worst_mean_px && a.worst_mean_px >= a.mean_test_px);
	xo.fit_points = 85;
	ck_assert_int_eq(catacal_validate_crossval(pts, n, &co, &start, &xo, &a, &d),
	                 CATACAL_E_INVAL);
	ck_assert_ptr_nonnull(strstr(d.msg, "fit_points"));
	xo.fit_points = 4;
	ck_assert_int_eq(catacal_validate_crossval(pts, n, &co, &start, &xo, &a, &d),
	                 CATACAL_E_INVAL);
}
END_TEST

START_TEST(t_jackknife)
{
	struct catacal_model m, start, e;
	struct catacal_point pts[85];
	struct catacal_calib_options co;
	struct catacal_calib_report rep;
	struct catacal_jackknife a, b;
	struct catacal_diag d;
	struct catacal_rng r;
	int n, i;

	catacal_rng_seed(&r, 6);
	n = synth_paper(0.1, &r, &m, pts);
	catacal_calib_options_default(&co);
	start_model(&start);
	ck_assert_int_eq(catacal_validate_jackknife(pts, n, &co, &start, &a, &d), CATACAL_OK);
	ck_assert_int_eq(catacal_validate_jackknife(pts, n, &co, &start, &b, &d), CATACAL_OK);
	ck_assert_int_eq(memcmp(&a, &b, sizeof a), 0);
	ck_assert_int_eq(a.n, 85);
	ck_assert_int_eq(a.failures, 0);
	ck_assert_int_eq(a.dof, 8);
	ck_assert(a.chi2 >= 0.0 && a.p_value >= 0.0 && a.p_value <= 1.0);
	ck_assert_double_eq_tol(a.p_value, catacal_validate_chi2_sf(a.chi2, 8), 1e-15);
	e = start;
	ck_assert_int_eq(catacal_calib_solve(pts, n, &co, &e, &rep, NULL), CATACAL_OK);
	printf("jackknife: chi2 %.4g, p %.4g; sd jackknife / covariance:", a.chi2, a.p_value);
	for (i = 0; i < NP; i++) {
		double ratio = a.sd[i] / rep.lm.sd[i];

		printf(" %s %.2f", pname[i], ratio);
		/* the jackknife's sd estimates the same spread as the covariance */
		ck_assert_msg(ratio > 0.6 && ratio < 1.6, "%s: jackknife sd %g, covariance %g",
		              pname[i], a.sd[i], rep.lm.sd[i]);
		ck_assert_double_eq_tol(a.estimate[i], a.full[i] - a.bias[i], 1e-12 * fabs(a.full[i]) + 1e-15);
	}
	printf("\n");
	ck_assert_int_eq(catacal_validate_jackknife(pts, 5, &co, &start, &a, &d), CATACAL_E_INVAL);
}
END_TEST

START_TEST(t_chi2_sf)
{
	/* closed forms: dof 1 erfc(sqrt(x/2)), dof 2 exp(-x/2), dof 4 exp(-x/2)(1 + x/2) */
	ck_assert_double_eq_tol(catacal_validate_chi2_sf(1.0, 1), erfc(sqrt(0.5)), 1e-15);
	ck_assert_double_eq_tol(catacal_validate_chi2_sf(2.0, 2), exp(-1.0), 1e-15);
	ck_assert_double_eq_tol(catacal_validate_chi2_sf(3.0, 4), exp(-1.5) * 2.5, 1e-15);
	/* tables: P(chi2(8) >= 15.507) = 0.05, P(chi2(5) >= 11.070) = 0.05 */
	ck_assert_double_eq_tol(catacal_validate_chi2_sf(15.5073, 8), 0.05, 1e-5);
	ck_assert_double_eq_tol(catacal_validate_chi2_sf(11.0705, 5), 0.05, 1e-5);
	ck_assert_double_eq(catacal_validate_chi2_sf(0.0, 8), 1.0);
	ck_assert(isnan(catacal_validate_chi2_sf(1.0, 0)));
}
END_TEST

/*
 * Closed loop on the bundled 640x480 renders (noise sigma 2 and 6): detect, calibrate,
 * compare with the truth against the targets (u0, v0 <= 0.05 px, gamma <= 0.1 %,
 * k and alpha <= 1 %, reprojection RMS <= 0.05 px; and psi within 0.01 deg, Rz(-psi) Delta
 * within 0.01 mm, where 0.0002 deg and 0.0015 mm are measured). psi is compared modulo
 * 2 pi / N_v and
 * Delta by its length and by Rz(-psi) Delta (DESIGN.md 2: line 0 is arbitrary).
 */
START_TEST(t_end_to_end)
{
	static const char *const names[] = {"modern-640x480", "hard-640x480"};
	size_t f;

	for (f = 0; f < sizeof names / sizeof names[0]; f++) {
		char path[512];
		struct catacal_truth t;
		struct catacal_image img;
		struct catacal_detect_result *det = malloc(sizeof *det);
		struct catacal_point *pts = calloc(CATACAL_PATTERN_MAX_POINTS, sizeof *pts);
		struct catacal_calib_options o;
		struct catacal_calib_report rep;
		struct catacal_model e, m;
		struct catacal_diag d;
		double xi, gam, txi, tgam, dpsi, step, pe[2], pt[2];

		ck_assert_ptr_nonnull(det);
		ck_assert_ptr_nonnull(pts);
		snprintf(path, sizeof path, "%s/data/%s.truth", TOP, names[f]);
		ck_assert_int_eq(catacal_truth_read(path, &t, &d), CATACAL_OK);
		snprintf(path, sizeof path, "%s/data/%s.pgm", TOP, names[f]);
		ck_assert_int_eq(catacal_pnm_read(path, CATACAL_PNM_GREY8, &img, &d), CATACAL_OK);
		ck_assert_int_eq(catacal_detect_image(&img, &t.pattern, NULL, det, pts,
		                                      CATACAL_PATTERN_MAX_POINTS),
		                 CATACAL_OK);
		catacal_calib_options_default(&o);
		o.centre = CATACAL_CALIB_CENTRE_GIVEN;
		catacal_model_default(&e);
		e.u0 = det->centre[0];
		e.v0 = det->centre[1];
		ck_assert_msg(catacal_calib_solve(pts, det->npoints, &o, &e, &rep, &d) == CATACAL_OK,
		              "%s: %s", names[f], d.msg);
		m = t.params.model;
		catacal_model_to_unified(&e, &xi, &gam);
		catacal_model_to_unified(&m, &txi, &tgam);
		step = 2.0 * M_PI / t.pattern.vertical_lines;
		dpsi = remainder(e.psi - m.psi, step);
		/* Rz(-psi) Delta does not depend on which line is line 0 (DESIGN.md 2) */
		pe[0] = cos(e.psi) * e.dx + sin(e.psi) * e.dy;
		pe[1] = -sin(e.psi) * e.dx + cos(e.psi) * e.dy;
		pt[0] = cos(m.psi) * m.dx + sin(m.psi) * m.dy;
		pt[1] = -sin(m.psi) * m.dx + cos(m.psi) * m.dy;
		printf("end to end %s: %d points; u0 %+.4f px, v0 %+.4f px, k %+.3f %%, alpha %+.3f %%, "
		       "gamma %+.3f %%, xi %+.4f %%, |Delta| %+.4f mm, psi %+.4f deg (mod 360/%d), "
		       "Rz(-psi) Delta off by %.4f mm, RMS %.4f px\n",
		       names[f], det->npoints, e.u0 - m.u0, e.v0 - m.v0, 100 * (e.k / m.k - 1),
		       100 * (e.alpha / m.alpha - 1), 100 * (gam / tgam - 1), 100 * (xi / txi - 1),
		       hypot(e.dx, e.dy) - hypot(m.dx, m.dy), dpsi * 180 / M_PI,
		       t.pattern.vertical_lines, hypot(pe[0] - pt[0], pe[1] - pt[1]), rep.lm.rms_px);
		ck_assert(fabs(e.u0 - m.u0) <= 0.05 && fabs(e.v0 - m.v0) <= 0.05);
		ck_assert(fabs(gam / tgam - 1) <= 0.001);
		ck_assert(fabs(e.k / m.k - 1) <= 0.01 && fabs(e.alpha / m.alpha - 1) <= 0.01);
		ck_assert(rep.lm.rms_px <= 0.05);
		ck_assert(fabs(dpsi) < 0.01 * M_PI / 180);
		ck_assert(hypot(pe[0] - pt[0], pe[1] - pt[1]) < 0.01); /* mm */
		catacal_image_free(&img);
		catacal_truth_free(&t);
		free(det);
		free(pts);
	}
}
END_TEST

/* ---- the tool ---------------------------------------------------------------------------- */

START_TEST(t_tool_errors)
{
	char *out;
	int rc;

	rc = tu_run(&out, "%s", TOOL);
	ck_assert_int_eq(rc, 1);
	ck_assert_ptr_nonnull(strstr(out, "expected an IMAGE, --points FILE or --truth FILE"));
	free(out);
	rc = tu_run(&out, "%s --points %s/nope.points", TOOL, tu_tmpdir());
	ck_assert_int_eq(rc, 1);
	ck_assert_ptr_nonnull(strstr(out, "input stage"));
	ck_assert_ptr_nonnull(strstr(out, "nope.points"));
	free(out);
	rc = tu_run(&out, "%s %s/nope.pgm", TOOL, tu_tmpdir());
	ck_assert_int_eq(rc, 1);
	ck_assert_ptr_nonnull(strstr(out, "nope.pgm"));
	free(out);
	rc = tu_run(&out, "%s --bogus", TOOL);
	ck_assert_int_eq(rc, 1);
	ck_assert_ptr_nonnull(strstr(out, "--help"));
	free(out);
	rc = tu_run(&out, "%s --points x --aspect 0", TOOL);
	ck_assert_int_eq(rc, 1);
	ck_assert_ptr_nonnull(strstr(out, "--aspect"));
	free(out);
	rc = tu_run(&out, "%s --points x --psi quadratic", TOOL);
	ck_assert_int_eq(rc, 1);
	ck_assert_ptr_nonnull(strstr(out, "--psi"));
	free(out);
	rc = tu_run(&out, "%s --points x --crossval 3,10", TOOL);
	ck_assert_int_eq(rc, 1);
	ck_assert_ptr_nonnull(strstr(out, "--crossval"));
	free(out);
	rc = tu_run(&out, "%s --truth %s/data/paper-320x240.truth --overlay x.ppm", TOOL, TOP);
	ck_assert_int_eq(rc, 1);
	ck_assert_ptr_nonnull(strstr(out, "--overlay needs the IMAGE"));
	free(out);
	rc = tu_run(&out, "%s --points a --truth b", TOOL);
	ck_assert_int_eq(rc, 1);
	ck_assert_ptr_nonnull(strstr(out, "give one source"));
	free(out);
	/* an image without the pattern: the detection stage says what it did not find */
	{
		struct catacal_image img;
		struct catacal_diag d;

		ck_assert_int_eq(catacal_image_alloc(&img, CATACAL_PIXFMT_GREY8, 320, 240), CATACAL_OK);
		memset(img.data, 128, 320 * 240);
		ck_assert_int_eq(catacal_pnm_write(tu_tmp("grey.pgm"), &img, &d), CATACAL_OK);
		catacal_image_free(&img);
		rc = tu_run(&out, "%s %s", TOOL, tu_tmp("grey.pgm"));
		ck_assert_int_eq(rc, 1);
		ck_assert_ptr_nonnull(strstr(out, "detection stage"));
		ck_assert_ptr_nonnull(strstr(out, "--overlay"));
		free(out);
	}
	/* correspondences for another image size than the image */
	rc = tu_run(&out, "%s --truth %s/data/modern-640x480.truth %s/data/paper-320x240.pgm", TOOL,
	            TOP, TOP);
	ck_assert_int_eq(rc, 1);
	ck_assert_ptr_nonnull(strstr(out, "are for 640x480"));
	free(out);
	/* too few lines: the solver stage says so */
	{
		const char *p = tu_tmp("two.points");
		static const char two[] = "catacal_points = 1\nimage_width = 320\nimage_height = 240\n"
		                          "count = 6\n"
		                          "point = 0 0 27.5 0 0 238 92\npoint = 0 1 27.5 0 -10 213 100\n"
		                          "point = 0 2 27.5 0 -20 197 105\npoint = 1 0 25 11 0 220 50\n"
		                          "point = 1 1 25 11 -10 200 70\npoint = 1 2 25 11 -20 190 80\n";

		tu_write_file(p, two, sizeof two - 1);
		rc = tu_run(&out, "%s --points %s", TOOL, p);
		ck_assert_int_eq(rc, 1);
		ck_assert_ptr_nonnull(strstr(out, "solve: input stage"));
		ck_assert_ptr_nonnull(strstr(out, "3 vertical lines"));
		free(out);
	}
}
END_TEST

/* The tool's outputs: params, report, JSON (read by Python's json), overlay. */
START_TEST(t_tool_outputs)
{
	struct catacal_params params;
	struct catacal_diag d;
	char *out, *report;
	int rc;

	rc = tu_run(&out,
	            "%s --truth %s/data/modern-640x480.truth --noise 0.1 %s/data/modern-640x480.pgm "
	            "-o %s -r %s -j %s --overlay %s --crossval 15,20",
	            TOOL, TOP, TOP, tu_tmp("m.params"), tu_tmp("m.txt"), tu_tmp("m.json"),
	            tu_tmp("m.ppm"));
	ck_assert_msg(rc == 0, "%s", out);
	free(out);
	ck_assert_int_eq(catacal_params_read(tu_tmp("m.params"), &params, &d), CATACAL_OK);
	ck_assert(params.has_sd && params.has_residuals);
	ck_assert_int_eq(params.width, 640);
	ck_assert_int_eq(params.residual_points, 85);
	ck_assert(fabs(params.model.u0 - 319.68) < 5.0 * params.sd[CATACAL_P_U0] + 1e-9);
	ck_assert(fabs(params.model.k - 3.92) < 5.0 * params.sd[CATACAL_P_K]);
	report = tu_read_file(tu_tmp("m.txt"), NULL);
	ck_assert_ptr_nonnull(report);
	ck_assert_ptr_nonnull(strstr(report, "u0 px"));
	ck_assert_ptr_nonnull(strstr(report, "xi = "));
	ck_assert_ptr_nonnull(strstr(report, "gamma = "));
	ck_assert_ptr_nonnull(strstr(report, "cross-validation (fit 15 random points, test the other 70, 20 times"));
	ck_assert_ptr_nonnull(strstr(report, "chi-square of the bias"));
	ck_assert_ptr_nonnull(strstr(report, "Nelder-Mead NLOPT_"));
	ck_assert_ptr_nonnull(strstr(report, "timings (ms)"));
	free(report);
	rc = tu_run(&out,
	            "%s -c \"import json,sys; d=json.load(open('%s')); m=d['model']; "
	            "assert len(d['points'])==85 and set(m)=={'u0','v0','k','alpha','dx','dy','dz','psi'}; "
	            "assert abs(m['psi']-0.3)<0.01 and abs(d['xi']-0.93953)<0.01 and d['sd']['u0']>0; "
	            "assert all(set(p)=={'line','circle','X','Y','Z','u','v','residual_px'} for p in d['points']); "
	            "assert d['jackknife']['dof']==8 and d['crossval']['fits']==20; "
	            "assert d['timings_s']['total']>0; print('json ok')\"",
	            CATACAL_PYTHON, tu_tmp("m.json"));
	ck_assert_msg(rc == 0, "%s", out);
	free(out);
	{
		struct catacal_image img;

		ck_assert_int_eq(catacal_pnm_read(tu_tmp("m.ppm"), CATACAL_PNM_ANY, &img, &d),
		                 CATACAL_OK);
		ck_assert_int_eq(img.format, CATACAL_PIXFMT_RGB24);
		ck_assert_int_eq(img.width, 640);
		catacal_image_free(&img);
	}
	/* --paper-only: no covariance in the JSON, the params have no sd */
	rc = tu_run(&out,
	            "%s -q --paper-only --psi triplets --no-jackknife --crossval 15,0 --truth "
	            "%s/data/paper-320x240.truth -o %s -j %s",
	            TOOL, TOP, tu_tmp("p.params"), tu_tmp("p.json"));
	ck_assert_msg(rc == 0, "%s", out);
	free(out);
	ck_assert_int_eq(catacal_params_read(tu_tmp("p.params"), &params, &d), CATACAL_OK);
	ck_assert(!params.has_sd);
	ck_assert(fabs(params.model.u0 - 159.84) < 1e-6); /* exact points */
	rc = tu_run(&out, "%s -c \"import json; d=json.load(open('%s')); assert d['sd'] is None\"",
	            CATACAL_PYTHON, tu_tmp("p.json"));
	ck_assert_msg(rc == 0, "%s", out);
	free(out);
}
END_TEST

/*
 * Non-square pixels (aspect 1.04) measured on the mirror rim: --aspect rim recovers the
 * ratio and the calibration, where assuming square pixels does not.
 */
START_TEST(t_tool_aspect_rim)
{
	static const char params_text[] =
		"catacal_params = 1\nimage_width = 640\nimage_height = 480\nu0_px = 321.3\n"
		"v0_px = 238.1\nk = 3.92\nalpha_px = 391.44\ndx_mm = 0.6\ndy_mm = -0.4\n"
		"dz_mm = -3.7\npsi_rad = 0.3\naspect = 1.04\n";
	struct catacal_params got, square;
	struct catacal_diag d;
	char *out;
	int rc;

	tu_write_file(tu_tmp("asp.params"), params_text, strlen(params_text));
	rc = tu_run(&out, "%s/bin/catacal-render -p %s --noise 2 --blur 0.7 --rim 220 -o %s",
	            BUILD_DIR, tu_tmp("asp.params"), tu_tmp("asp.pgm"));
	ck_assert_msg(rc == 0, "%s", out);
	free(out);
	rc = tu_run(&out, "%s -q --aspect rim --crossval 15,0 --no-jackknife %s -o %s -r %s", TOOL,
	            tu_tmp("asp.pgm"), tu_tmp("asp.out"), tu_tmp("asp.txt"));
	ck_assert_msg(rc == 0, "%s", out);
	free(out);
	ck_assert_int_eq(catacal_params_read(tu_tmp("asp.out"), &got, &d), CATACAL_OK);
	ck_assert_msg(fabs(got.model.aspect - 1.04) < 1e-3, "aspect %.5f", got.model.aspect);
	ck_assert_msg(fabs(got.model.u0 - 321.3) < 0.05 && fabs(got.model.v0 - 238.1) < 0.05,
	              "centre (%.3f, %.3f)", got.model.u0, got.model.v0);
	ck_assert_msg(fabs(got.model.k / 3.92 - 1) < 0.01, "k %.4f", got.model.k);
	out = tu_read_file(tu_tmp("asp.txt"), NULL);
	ck_assert_ptr_nonnull(strstr(out, "measured on the mirror rim"));
	free(out);
	/* assuming square pixels fits far worse */
	rc = tu_run(&out, "%s -q --crossval 15,0 --no-jackknife %s -o %s", TOOL, tu_tmp("asp.pgm"),
	            tu_tmp("sq.out"));
	free(out);
	if (rc == 0) {
		ck_assert_int_eq(catacal_params_read(tu_tmp("sq.out"), &square, &d), CATACAL_OK);
		ck_assert_double_gt(square.residual_rms_px, 10 * got.residual_rms_px);
	}
	/* no image, no rim */
	rc = tu_run(&out, "%s --aspect rim --truth %s/data/modern-640x480.truth -o %s", TOOL, TOP,
	            tu_tmp("x.params"));
	ck_assert_int_ne(rc, 0);
	ck_assert_ptr_nonnull(strstr(out, "--aspect rim"));
	free(out);
}
END_TEST

Suite *catacal_suite_calib(void);

Suite *catacal_suite_calib(void)
{
	Suite *s = suite_create("calib");
	TCase *tc = tu_tcase("chain", 120);
	TCase *tv = tu_tcase("validate", 120);
	TCase *tt = tu_tcase("tool", 120);

	tcase_add_test(tc, t_chain_exact);
	tcase_add_test(tc, t_chain_failures);
	tcase_add_test(tc, t_centre_given);
	tcase_add_test(tc, t_nm_report);
	tcase_add_test(tc, t_paper_vs_joint);
	tcase_add_test(tc, t_end_to_end);
	suite_add_tcase(s, tc);
	tcase_add_test(tv, t_residuals);
	tcase_add_test(tv, t_crossval);
	tcase_add_test(tv, t_jackknife);
	tcase_add_test(tv, t_chi2_sf);
	suite_add_tcase(s, tv);
	tcase_add_test(tt, t_tool_errors);
	tcase_add_test(tt, t_tool_outputs);
	tcase_add_test(tt, t_tool_aspect_rim);
	suite_add_tcase(s, tt);
	return s;
}
