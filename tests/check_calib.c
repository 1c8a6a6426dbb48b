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
#include <sys/stat.h>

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

/* --fit: the model selection is the default; "none" fits only the model asked for */
START_TEST(t_tool_fit_none)
{
	char *out;
	int rc;

	rc = tu_run(&out, "%s --truth %s/data/paper-320x240.truth", TOOL, TOP);
	ck_assert_int_eq(rc, 0);
	ck_assert_ptr_nonnull(strstr(out, "--fit auto: aspect"));
	ck_assert_ptr_nonnull(strstr(out, "--fit auto: tilts"));
	free(out);
	rc = tu_run(&out, "%s --truth %s/data/paper-320x240.truth --fit none", TOOL, TOP);
	ck_assert_int_eq(rc, 0);
	ck_assert_ptr_null(strstr(out, "--fit auto"));
	ck_assert_ptr_nonnull(strstr(out, "u0"));
	free(out);
	rc = tu_run(&out, "%s --truth %s/data/paper-320x240.truth --fit bogus", TOOL, TOP);
	ck_assert_int_eq(rc, 2);
	ck_assert_ptr_nonnull(strstr(out, "--fit: expected 'auto' or 'none'"));
	free(out);
}
END_TEST

START_TEST(t_tool_errors)
{
	char *out;
	int rc;

	rc = tu_run(&out, "%s", TOOL);
	ck_assert_int_eq(rc, 2);
	ck_assert_ptr_nonnull(strstr(out, "expected an IMAGE, --points FILE or --truth FILE"));
	free(out);
	rc = tu_run(&out, "%s --points %s/nope.points", TOOL, tu_tmpdir());
	ck_assert_int_eq(rc, 3);
	ck_assert_ptr_nonnull(strstr(out, "input stage"));
	ck_assert_ptr_nonnull(strstr(out, "nope.points"));
	free(out);
	rc = tu_run(&out, "%s %s/nope.pgm", TOOL, tu_tmpdir());
	ck_assert_int_eq(rc, 3);
	ck_assert_ptr_nonnull(strstr(out, "nope.pgm"));
	free(out);
	rc = tu_run(&out, "%s --bogus", TOOL);
	ck_assert_int_eq(rc, 2);
	ck_assert_ptr_nonnull(strstr(out, "--help"));
	free(out);
	rc = tu_run(&out, "%s --points x --aspect 0", TOOL);
	ck_assert_int_eq(rc, 2);
	ck_assert_ptr_nonnull(strstr(out, "--aspect"));
	free(out);
	rc = tu_run(&out, "%s --points x --psi quadratic", TOOL);
	ck_assert_int_eq(rc, 2);
	ck_assert_ptr_nonnull(strstr(out, "--psi"));
	free(out);
	rc = tu_run(&out, "%s --points x --crossval 3,10", TOOL);
	ck_assert_int_eq(rc, 2);
	ck_assert_ptr_nonnull(strstr(out, "--crossval"));
	free(out);
	rc = tu_run(&out, "%s --truth %s/data/paper-320x240.truth --overlay x.ppm", TOOL, TOP);
	ck_assert_int_eq(rc, 2);
	ck_assert_ptr_nonnull(strstr(out, "--overlay needs the IMAGE"));
	free(out);
	rc = tu_run(&out, "%s --points a --truth b", TOOL);
	ck_assert_int_eq(rc, 2);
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
		ck_assert_int_eq(rc, 4);
		ck_assert_ptr_nonnull(strstr(out, "detection stage"));
		ck_assert_ptr_nonnull(strstr(out, "--overlay"));
		free(out);
	}
	/* correspondences for another image size than the image */
	rc = tu_run(&out, "%s --truth %s/data/modern-640x480.truth %s/data/paper-320x240.pgm", TOOL,
	            TOP, TOP);
	ck_assert_int_eq(rc, 3);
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
		ck_assert_int_eq(rc, 5);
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
 * ratio and the calibration; so does the default model selection from the pattern.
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
	/* the fit test may find the measured aspect's residual above the noise (exit 6): the
	 * calibration is checked anyway (--force writes it) */
	rc = tu_run(&out,
	            "%s -q --force --aspect rim --crossval 15,0 --no-jackknife %s -o %s -r %s",
	            TOOL, tu_tmp("asp.pgm"), tu_tmp("asp.out"), tu_tmp("asp.txt"));
	ck_assert_msg(rc == 0 || rc == 6, "%s", out);
	free(out);
	ck_assert_int_eq(catacal_params_read(tu_tmp("asp.out"), &got, &d), CATACAL_OK);
	ck_assert_msg(fabs(got.model.aspect - 1.04) < 1e-3, "aspect %.5f", got.model.aspect);
	ck_assert_msg(fabs(got.model.u0 - 321.3) < 0.05 && fabs(got.model.v0 - 238.1) < 0.05,
	              "centre (%.3f, %.3f)", got.model.u0, got.model.v0);
	ck_assert_msg(fabs(got.model.k / 3.92 - 1) < 0.01, "k %.4f", got.model.k);
	out = tu_read_file(tu_tmp("asp.txt"), NULL);
	ck_assert_ptr_nonnull(strstr(out, "measured on the mirror rim"));
	free(out);
	/* without a measured aspect the default model selection (fit_auto, issue 11 item 4)
	 * estimates it from the pattern itself: accepted, the same aspect and centre */
	rc = tu_run(&out, "%s -q --crossval 15,0 --no-jackknife %s -o %s -j %s", TOOL,
	            tu_tmp("asp.pgm"), tu_tmp("sq.out"), tu_tmp("sq.json"));
	ck_assert_msg(rc == 0, "%s", out);
	free(out);
	ck_assert_int_eq(catacal_params_read(tu_tmp("sq.out"), &square, &d), CATACAL_OK);
	ck_assert_msg(fabs(square.model.aspect - 1.04) < 1e-3, "aspect %.5f", square.model.aspect);
	ck_assert_msg(fabs(square.model.u0 - 321.3) < 0.05 && fabs(square.model.v0 - 238.1) < 0.05,
	              "centre (%.3f, %.3f)", square.model.u0, square.model.v0);
	rc = tu_run(&out,
	            "%s -c \"import json; a=json.load(open('%s'))['acceptance']; "
	            "assert a['verdict']=='accepted' and a['accepted'], a\"",
	            CATACAL_PYTHON, tu_tmp("sq.json"));
	ck_assert_msg(rc == 0, "%s", out);
	free(out);
	/* no image, no rim */
	rc = tu_run(&out, "%s --aspect rim --truth %s/data/modern-640x480.truth -o %s", TOOL, TOP,
	            tu_tmp("x.params"));
	ck_assert_int_ne(rc, 0);
	ck_assert_ptr_nonnull(strstr(out, "--aspect rim"));
	free(out);
}
END_TEST

/* ---- acceptance (issue 15: D1, D3, D5, D8; issue 11 item 1; issue 13 item 5) ------------- */

/* D5: finite but absurd models are refused by the plausibility check, real ones pass. */
START_TEST(t_plausible)
{
	static const struct {
		int field; /* 0 u0, 1 v0, 2 alpha, 3 k, 4 dx, 5 dz, 6 aspect */
		double value;
		int which;
	} bad[] = {
	    {0, 1e300, CATACAL_LIMIT_CENTRE_U},   {0, -3.0, CATACAL_LIMIT_CENTRE_U},
	    {1, 240.0, CATACAL_LIMIT_CENTRE_V},   {2, 1e-300, CATACAL_LIMIT_ALPHA},
	    {2, 7.2e10, CATACAL_LIMIT_ALPHA},     {2, 30.0, CATACAL_LIMIT_ALPHA},
	    {3, 1e308, CATACAL_LIMIT_HORIZON},    {3, 6.3e8, CATACAL_LIMIT_HORIZON},
	    {4, 27.6, CATACAL_LIMIT_DELTA_XY},    {5, 1e6, CATACAL_LIMIT_DZ},
	    {6, 3.0, CATACAL_LIMIT_ASPECT},
	};
	struct catacal_model_limits l;
	struct catacal_pattern pat;
	struct catacal_model m;
	struct catacal_diag d;
	size_t i;
	int which;

	catacal_pattern_default(&pat);
	ck_assert_int_eq(catacal_model_limits(320, 240, &pat, &l), CATACAL_OK);
	catacal_model_default(&m);
	ck_assert_int_eq(catacal_model_plausible(&m, &l, &which), CATACAL_OK);
	ck_assert_int_eq(which, CATACAL_LIMIT_NONE);
	for (i = 0; i < sizeof bad / sizeof bad[0]; i++) {
		catacal_model_default(&m);
		switch (bad[i].field) {
		case 0: m.u0 = bad[i].value; break;
		case 1: m.v0 = bad[i].value; break;
		case 2: m.alpha = bad[i].value; break;
		case 3: m.k = bad[i].value; break;
		case 4: m.dx = bad[i].value; break;
		case 5: m.dz = bad[i].value; break;
		default: m.aspect = bad[i].value; break;
		}
		ck_assert_int_eq(catacal_model_check(&m), CATACAL_OK); /* finite, k > 2, alpha > 0 */
		ck_assert_msg(catacal_model_plausible(&m, &l, &which) == CATACAL_E_MODEL_IMPLAUSIBLE &&
		                  which == bad[i].which,
		              "case %zu: which %d, expected %d", i, which, bad[i].which);
		ck_assert_int_eq(catacal_validate_plausible(&m, 320, 240, &pat, &d),
		                 CATACAL_E_MODEL_IMPLAUSIBLE);
		ck_assert_ptr_nonnull(strstr(d.msg, "physically implausible"));
	}
	/* the pattern wholly outside the image: the focus 400 mm below it */
	catacal_model_default(&m);
	m.dz = -400.0;
	ck_assert_int_eq(catacal_model_plausible(&m, &l, &which), CATACAL_E_MODEL_IMPLAUSIBLE);
	/* without a pattern only the image limits apply */
	ck_assert_int_eq(catacal_model_limits(320, 240, NULL, &l), CATACAL_OK);
	ck_assert_int_eq(catacal_model_plausible(&m, &l, &which), CATACAL_OK);
	/* every bundled render's truth is plausible */
	{
		static const char *const names[] = {"paper-320x240", "modern-640x480", "hard-640x480"};
		struct catacal_truth t;
		char path[512];

		for (i = 0; i < 3; i++) {
			snprintf(path, sizeof path, "%s/data/%s.truth", TOP, names[i]);
			ck_assert_int_eq(catacal_truth_read(path, &t, &d), CATACAL_OK);
			ck_assert_msg(catacal_validate_plausible(&t.params.model, t.params.width,
			                                         t.params.height, &t.pattern, &d) == 0,
			              "%s: %s", names[i], d.msg);
			catacal_truth_free(&t);
		}
	}
	ck_assert_int_eq(catacal_model_limits(0, 240, NULL, &l), CATACAL_E_INVAL);
}
END_TEST

/* The goodness-of-fit statistic on exact points with known Gaussian noise. */
START_TEST(t_fit_test)
{
	struct catacal_truth t;
	struct catacal_diag d;
	struct catacal_point *pts;
	struct catacal_fit_test ft;
	struct catacal_rng rng;
	int i, n = 0, rep, poor = 0;

	ck_assert_int_eq(catacal_truth_read(TOP "/data/modern-640x480.truth", &t, &d), CATACAL_OK);
	pts = calloc((size_t)t.npoints, sizeof *pts);
	ck_assert_ptr_nonnull(pts);
	for (i = 0; i < t.npoints; i++)
		if (t.points[i].visible) {
			pts[n].line = t.points[i].line;
			pts[n].circle = t.points[i].circle;
			memcpy(pts[n].pw, t.points[i].pw, sizeof pts[n].pw);
			memcpy(pts[n].px, t.points[i].px, sizeof pts[n].px);
			n++;
		}
	/* the true model, noise 0.1 px: chi2 / dof about 1, never poor */
	catacal_rng_seed(&rng, 7);
	for (rep = 0; rep < 50; rep++) {
		struct catacal_point *q = malloc((size_t)n * sizeof *q);

		ck_assert_ptr_nonnull(q);
		memcpy(q, pts, (size_t)n * sizeof *q);
		for (i = 0; i < n; i++) {
			q[i].px[0] += 0.1 * catacal_rng_normal(&rng);
			q[i].px[1] += 0.1 * catacal_rng_normal(&rng);
		}
		ck_assert_int_eq(catacal_validate_fit_test(&t.params.model, q, n, NULL, NULL, 0.1, 0, 0,
		                                           &ft),
		                 CATACAL_OK);
		ck_assert(ft.tested && ft.dof == 2 * n - 8 && ft.nu == 2 * n - 8);
		ck_assert_double_lt(fabs(ft.noise_px - 0.1), 1e-12);
		ck_assert_double_gt(ft.ratio, 0.8);
		ck_assert_double_lt(ft.ratio, 1.3);
		poor += ft.poor;
		free(q);
	}
	ck_assert_int_eq(poor, 0);
	/* a wrong model (k off by 2 %): the residual is many times the noise */
	{
		struct catacal_model m = t.params.model;

		m.k *= 1.02;
		ck_assert_int_eq(catacal_validate_fit_test(&m, pts, n, NULL, NULL, 0.1, 0, 0, &ft),
		                 CATACAL_OK);
		ck_assert(ft.poor);
		ck_assert_double_gt(ft.ratio, 5.0);
		ck_assert_double_lt(ft.p_value, 1e-6);
	}
	ck_assert_int_eq(
	    catacal_validate_fit_test(&t.params.model, pts, n, NULL, NULL, 0.0, 0, 0, &ft),
	    CATACAL_E_INVAL);
	free(pts);
	catacal_truth_free(&t);
}
END_TEST

/* D1, D8: points that no camera makes are refused with exit 5, and -o is not touched. */
START_TEST(t_tool_implausible)
{
	struct catacal_pattern pat;
	struct catacal_rng rng;
	char *out, *text;
	FILE *f;
	int rc, i, j;

	catacal_pattern_default(&pat);
	catacal_rng_seed(&rng, 3);
	f = fopen(tu_tmp("random.points"), "w");
	ck_assert_ptr_nonnull(f);
	fprintf(f, "catacal_points = 1\nimage_width = 640\nimage_height = 480\ncount = 85\n");
	for (i = 0; i < 5; i++)
		for (j = 0; j < 17; j++) {
			double pw[3];

			ck_assert_int_eq(catacal_pattern_point(&pat, j, i, pw), CATACAL_OK);
			fprintf(f, "point = %d %d %.17g %.17g %.17g %.6f %.6f\n", j, i, pw[0], pw[1], pw[2],
			        639.0 * catacal_rng_uniform(&rng), 479.0 * catacal_rng_uniform(&rng));
		}
	fclose(f);
	tu_write_file(tu_tmp("old.params"), "old\n", 4);
	rc = tu_run(&out, "%s -q --crossval 15,0 --no-jackknife --points %s -o %s", TOOL,
	            tu_tmp("random.points"), tu_tmp("old.params"));
	ck_assert_msg(rc == 5, "exit %d: %s", rc, out);
	ck_assert_ptr_nonnull(strstr(out, "old calibration files are kept") ? out
	                                                                     : strstr(out, "solve"));
	free(out);
	text = tu_read_file(tu_tmp("old.params"), NULL);
	ck_assert_str_eq(text, "old\n");
	free(text);

	/* D8: a 2x2 image with points at u = 600 */
	{
		static const char tiny[] = "catacal_points = 1\nimage_width = 2\nimage_height = 2\n"
		                           "count = 1\npoint = 0 0 27.5 0 0 600 1\n";
		struct catacal_point *p;
		struct catacal_diag d;
		int n, w, h;

		tu_write_file(tu_tmp("tiny.points"), tiny, sizeof tiny - 1);
		ck_assert_int_eq(catacal_points_read(tu_tmp("tiny.points"), &w, &h, &p, &n, &d),
		                 CATACAL_E_RANGE);
		ck_assert_ptr_nonnull(strstr(d.msg, "outside the declared 2x2 image"));
		rc = tu_run(&out, "%s -q --points %s -o %s", TOOL, tu_tmp("tiny.points"),
		            tu_tmp("old.params"));
		ck_assert_int_eq(rc, 3);
		free(out);
	}
}
END_TEST

/*
 * D3: the outputs are a set. An overlay that cannot be written (a FIFO) fails the run before
 * anything changes: the old params stay. And a wrong pattern file is a poor fit (exit 6):
 * the report and the JSON say so in words, the old params stay.
 */
START_TEST(t_tool_output_set)
{
	char *out, *text;
	int rc;

	tu_write_file(tu_tmp("keep.params"), "old\n", 4);
	ck_assert_int_eq(mkfifo(tu_tmp("fifo.ppm"), 0600), 0);
	rc = tu_run(&out,
	            "%s -q --crossval 15,0 --no-jackknife %s/data/modern-640x480.pgm -o %s "
	            "--overlay %s",
	            TOOL, TOP, tu_tmp("keep.params"), tu_tmp("fifo.ppm"));
	ck_assert_msg(rc == 7, "exit %d: %s", rc, out);
	ck_assert_ptr_nonnull(strstr(out, "not a regular file"));
	free(out);
	text = tu_read_file(tu_tmp("keep.params"), NULL);
	ck_assert_str_eq(text, "old\n");
	free(text);
	/* the same run with a writable overlay: every output is written */
	rc = tu_run(&out,
	            "%s -q --crossval 15,0 --no-jackknife %s/data/modern-640x480.pgm -o %s "
	            "--overlay %s -j %s",
	            TOOL, TOP, tu_tmp("keep.params"), tu_tmp("ov.ppm"), tu_tmp("ok.json"));
	ck_assert_msg(rc == 0, "exit %d: %s", rc, out);
	free(out);
	text = tu_read_file(tu_tmp("keep.params"), NULL);
	ck_assert_ptr_nonnull(strstr(text, "catacal_params"));
	free(text);
	rc = tu_run(&out,
	            "%s -c \"import json; a=json.load(open('%s'))['acceptance']; "
	            "assert a['accepted'] and a['fit_tested'] and a['fit_ratio'] < 2, a\"",
	            CATACAL_PYTHON, tu_tmp("ok.json"));
	ck_assert_msg(rc == 0, "%s", out);
	free(out);

	/* a pattern file 5 %% off in spacing */
	{
		static const char wrong[] = "catacal_pattern = 1\ndiameter_mm = 55\nvertical_lines = 17\n"
		                            "horizontal_lines = 6\nspacing_mm = 10.5\nline_width_mm = 1\n"
		                            "top_z_mm = 0\nmargin_mm = 5\n";

		tu_write_file(tu_tmp("wrong.pattern"), wrong, sizeof wrong - 1);
		tu_write_file(tu_tmp("keep.params"), "old\n", 4);
		rc = tu_run(&out,
		            "%s -q --crossval 15,0 --no-jackknife -p %s %s/data/modern-640x480.pgm -o %s "
		            "-r %s -j %s",
		            TOOL, tu_tmp("wrong.pattern"), TOP, tu_tmp("keep.params"), tu_tmp("w.txt"),
		            tu_tmp("w.json"));
		ck_assert_msg(rc == 6, "exit %d: %s", rc, out);
		ck_assert_ptr_nonnull(strstr(out, "times the measurement noise"));
		ck_assert_ptr_nonnull(strstr(out, "the pattern is not what its file says"));
		free(out);
		text = tu_read_file(tu_tmp("keep.params"), NULL);
		ck_assert_str_eq(text, "old\n");
		free(text);
		text = tu_read_file(tu_tmp("w.txt"), NULL);
		ck_assert_ptr_nonnull(strstr(text, "verdict: REFUSED: poor fit"));
		free(text);
		rc = tu_run(&out,
		            "%s -c \"import json; a=json.load(open('%s'))['acceptance']; "
		            "assert a['verdict']=='poor_fit' and not a['accepted'] and a['fit_ratio']>2\"",
		            CATACAL_PYTHON, tu_tmp("w.json"));
		ck_assert_msg(rc == 0, "%s", out);
		free(out);
	}
	/* --help lists the exit statuses */
	rc = tu_run(&out, "%s --help", TOOL);
	ck_assert_int_eq(rc, 0);
	ck_assert_ptr_nonnull(strstr(out, "6 poor fit"));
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
	tcase_add_test(tt, t_tool_fit_none);
	tcase_add_test(tt, t_tool_outputs);
	tcase_add_test(tt, t_tool_aspect_rim);
	tcase_add_test(tt, t_tool_implausible);
	tcase_add_test(tt, t_tool_output_set);
	tcase_add_test(tv, t_plausible);
	tcase_add_test(tv, t_fit_test);
	suite_add_tcase(s, tt);
	return s;
}
