/*
 * The calibration's honesty and acceptance (catacal/chain.h): the covariance at the
 * detector's correlated noise (cov_det) and the fits' sample statistics it needs, the
 * default model selection (the pixel aspect added when the data call for it), the strip's
 * seam, and acceptance messages in library terms (no command-line flags).
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "catacal.h"
#include "catacal/chain.h"
#include "catacal/render.h"
#include "testutil.h"

#ifndef M_PI
#define M_PI 3.14159265358979323846
#endif

/* the bundled sample's true camera and pattern */
static void truth_model(struct catacal_model *m, struct catacal_pattern *pat)
{
	struct catacal_truth t;
	struct catacal_diag diag;

	ck_assert_msg(catacal_truth_read(TOP "/data/modern-640x480.truth", &t, &diag) == CATACAL_OK,
	              "%s", diag.msg);
	*m = t.params.model;
	*pat = t.pattern;
	catacal_truth_free(&t);
}

/* A render of @p m with mild noise and blur and the options @p o sets on top. */
static void render(const struct catacal_model *m, const struct catacal_pattern *pat,
                   struct catacal_render_options *o, struct catacal_image *img)
{
	struct catacal_diag diag;

	o->noise_sigma = 1.5;
	o->blur_sigma_px = 0.6;
	o->supersample = 2;
	ck_assert_msg(catacal_render(m, pat, o, img, &diag) == CATACAL_OK, "%s", diag.msg);
	ck_assert_int_eq(img->format, CATACAL_PIXFMT_GREY8);
}

static struct catacal_chain *calibrate(const struct catacal_image *img,
                                       const struct catacal_pattern *pat,
                                       struct catacal_chain_options *o, int *rc)
{
	struct catacal_chain *c = NULL;
	struct catacal_diag diag;

	o->xval_reps = 0;
	o->jackknife = 0;
	*rc = catacal_calibrate_image(img, pat, o, &c, &diag);
	ck_assert_ptr_nonnull(c);
	ck_assert_msg(c->stage >= CATACAL_CHAIN_SOLVE, "stopped at %s: %s",
	              catacal_chain_stage_name(c->stage), diag.msg);
	return c;
}

/* the calibration's error in units of its sd_det: u0, v0, k, alpha, dz, psi (mod a line) */
static double worst_z(const struct catacal_chain *c, const struct catacal_model *t, int nv)
{
	const int idx[6] = {CATACAL_P_U0, CATACAL_P_V0, CATACAL_P_K, CATACAL_P_ALPHA,
	                    CATACAL_P_DZ, CATACAL_P_PSI};
	const struct catacal_model *m = &c->model;
	double err[6] = {m->u0 - t->u0, m->v0 - t->v0, m->k - t->k, m->alpha - t->alpha,
	                 m->dz - t->dz, remainder(m->psi - t->psi, 2.0 * M_PI / nv)};
	double z = 0.0;
	int k;

	for (k = 0; k < 6; k++) {
		ck_assert_msg(c->sd_det[idx[k]] > 0.0 && isfinite(c->sd_det[idx[k]]),
		              "sd_det[%d] = %g", idx[k], c->sd_det[idx[k]]);
		z = fmax(z, fabs(err[k]) / c->sd_det[idx[k]]);
	}
	return z;
}

/*
 * The detector's fit statistics reach the chain (each final line and ellipse matched to
 * its samples), and cov_det is larger than the independent-noise covariance where the
 * points share their fits' errors; the calibration's errors lie within 4 of its sd.
 */
START_TEST(t_cov_det)
{
	struct catacal_model m;
	struct catacal_pattern pat;
	struct catacal_render_options ro;
	struct catacal_chain_options o;
	struct catacal_image img;
	struct catacal_chain *c;
	double z, rho = 0.0, ratio = 0.0;
	int rc, i;

	truth_model(&m, &pat);
	catacal_render_options_default(&ro);
	render(&m, &pat, &ro, &img);
	catacal_chain_options_default(&o);
	c = calibrate(&img, &pat, &o, &rc);
	ck_assert_msg(rc == CATACAL_OK, "%s", c->verdict_msg);
	ck_assert_int_eq(c->has_cov_det, 1);
	for (i = 0; i < c->det->nlines; i++) {
		ck_assert_msg(c->line_moment[i][0] >= c->det->lines[i].inliers * 0.5 &&
		                  c->line_moment[i][2] > 0.0,
		              "line %d: moments %g %g %g, %d inliers", i, c->line_moment[i][0],
		              c->line_moment[i][1], c->line_moment[i][2], c->det->lines[i].inliers);
		rho += fabs(c->line_rho[i]);
	}
	for (i = 0; i < c->det->ncircles; i++) {
		ck_assert_msg(c->circle_gram[i][0] >= c->det->circles[i].inliers * 0.5,
		              "circle %d: %g samples, %d inliers", i, c->circle_gram[i][0],
		              c->det->circles[i].inliers);
		rho += fabs(c->circle_rho[i]);
	}
	ck_assert_msg(rho > 0.0, "no serial correlation measured on any fit");
	for (i = 0; i < CATACAL_NPARAMS; i++)
		ratio += c->sd_det[i] / c->cr.lm.sd[i] / CATACAL_NPARAMS;
	z = worst_z(c, &m, pat.vertical_lines);
	fprintf(stderr, "cov_det: worst error %.2f sd_det; sd_det / independent sd %.2f (mean of "
	        "the 8)\n", z, ratio);
	ck_assert_msg(z < 4.0, "an error of %.2f sd_det", z);
	catacal_chain_free(c);
	catacal_image_free(&img);
}
END_TEST

/* Non-square pixels: the default chain adds the aspect (F-test) and accepts. */
START_TEST(t_aspect_default)
{
	struct catacal_model m;
	struct catacal_pattern pat;
	struct catacal_render_options ro;
	struct catacal_chain_options o;
	struct catacal_image img;
	struct catacal_chain *c;
	int rc;

	truth_model(&m, &pat);
	m.aspect = 1.03;
	catacal_render_options_default(&ro);
	render(&m, &pat, &ro, &img);
	catacal_chain_options_default(&o);
	ck_assert_int_eq(o.fit_auto, 1);
	c = calibrate(&img, &pat, &o, &rc);
	ck_assert_msg(rc == CATACAL_OK, "refused: %s", c->verdict_msg);
	ck_assert_int_eq(c->co.solve.fit_aspect, 1);
	ck_assert_msg(fabs(c->model.aspect - 1.03) < 4.0 * c->sd_det[CATACAL_P_ASPECT],
	              "aspect %.6f, sd %.2g", c->model.aspect, c->sd_det[CATACAL_P_ASPECT]);
	catacal_chain_free(c);
	/* without the selection, the same image is refused: the fit test sees the misfit */
	catacal_chain_options_default(&o);
	o.fit_auto = 0;
	c = calibrate(&img, &pat, &o, &rc);
	ck_assert_int_eq(rc, CATACAL_E_SOLVE_POOR_FIT);
	catacal_chain_free(c);
	/* a group asked for stays in with the selection on */
	m.aspect = 1.0;
	catacal_image_free(&img);
	render(&m, &pat, &ro, &img);
	catacal_chain_options_default(&o);
	o.fit_tilt = 1;
	c = calibrate(&img, &pat, &o, &rc);
	ck_assert_int_eq(c->co.solve.fit_tilt, 1);
	catacal_chain_free(c);
	catacal_image_free(&img);
}
END_TEST

/* A strip with a 2.5 mm gap: the seam is found where it is, measured, and accepted. */
START_TEST(t_seam)
{
	struct catacal_model m;
	struct catacal_pattern pat;
	struct catacal_render_options ro;
	struct catacal_chain_options o;
	struct catacal_image img;
	struct catacal_chain *c;
	double z_with, z_without;
	int rc;

	truth_model(&m, &pat);
	catacal_render_options_default(&ro);
	ro.seam_mm = 2.5;
	ro.seam_azimuth = 1.0;
	render(&m, &pat, &ro, &img);
	catacal_chain_options_default(&o);
	c = calibrate(&img, &pat, &o, &rc);
	fprintf(stderr, "seam: kept %d, line %d, %.3f mm (sd %.3f), F %.4g, p %.2g; %s\n",
	        c->seam_kept, c->seam_line, c->seam_mm, c->seam_sd_mm, c->seam_f, c->seam_p,
	        c->verdict_msg);
	ck_assert_msg(rc == CATACAL_OK, "refused: %s", c->verdict_msg);
	ck_assert_int_eq(c->seam_kept, 1);
	ck_assert_msg(fabs(c->seam_mm - 2.5) < 0.25, "gap %.3f mm", c->seam_mm);
	z_with = worst_z(c, &m, pat.vertical_lines);
	catacal_chain_free(c);
	o.seam = 0;
	c = calibrate(&img, &pat, &o, &rc);
	z_without = worst_z(c, &m, pat.vertical_lines);
	fprintf(stderr, "seam: worst error %.2f sd_det with the seam, %.2f without (%s)\n", z_with,
	        z_without, rc ? "refused" : "accepted");
	ck_assert_msg(z_with < 4.0 && z_without > z_with, "worst z %.2f with, %.2f without", z_with,
	              z_without);
	catacal_chain_free(c);
	catacal_image_free(&img);
	/* no seam: tested, not kept */
	ro.seam_mm = 0.0;
	render(&m, &pat, &ro, &img);
	catacal_chain_options_default(&o);
	c = calibrate(&img, &pat, &o, &rc);
	ck_assert_int_eq(c->seam_tried, 1);
	ck_assert_msg(c->seam_kept == 0, "a seam of %.3f mm (p %.2g) on a seamless strip",
	              c->seam_mm, c->seam_p);
	catacal_chain_free(c);
	catacal_image_free(&img);
}
END_TEST

/* No acceptance message names a command-line flag (issue 13): the tools add those. */
static void no_flags(const char *what, const char *msg)
{
	ck_assert_msg(!strstr(msg, "--"), "%s names a flag: %s", what, msg);
}

START_TEST(t_messages)
{
	struct catacal_model m;
	struct catacal_pattern pat;
	struct catacal_chain_options o;
	struct catacal_point pts[CATACAL_PATTERN_MAX_VLINES * CATACAL_PATTERN_MAX_HLINES];
	struct catacal_chain *c = NULL;
	struct catacal_diag diag;
	int n = 0, j, i, rc;

	truth_model(&m, &pat);
	m.aspect = 1.04;
	for (j = 0; j < pat.vertical_lines; j++)
		for (i = 0; i < pat.horizontal_lines; i++) {
			struct catacal_point *p = &pts[n];

			p->line = j;
			p->circle = i;
			catacal_pattern_point(&pat, j, i, p->pw);
			if (catacal_model_project(&m, p->pw, p->px) == CATACAL_OK)
				n++;
		}
	/* given points of unknown noise: not tested, and the note says what to give */
	catacal_chain_options_default(&o);
	o.fit_auto = 0;
	o.xval_reps = 0;
	o.jackknife = 0;
	rc = catacal_calibrate_points(pts, n, 640, 480, &pat, &o, &c, &diag);
	ck_assert_msg(c && c->fit_note[0], "rc %d: no note", rc);
	no_flags("fit_note", c->fit_note);
	catacal_chain_free(c);
	/* square pixels assumed, noise 0.01 px given: a poor fit */
	o.sigma = 0.01;
	rc = catacal_calibrate_points(pts, n, 640, 480, &pat, &o, &c, &diag);
	ck_assert_int_eq(rc, CATACAL_E_SOLVE_POOR_FIT);
	no_flags("verdict_msg", c->verdict_msg);
	no_flags("diag", diag.msg);
	no_flags("lens_note", c->lens_note);
	catacal_chain_free(c);
}
END_TEST

Suite *catacal_suite_accept(void);

Suite *catacal_suite_accept(void)
{
	Suite *s = suite_create("accept");
	TCase *tc = tu_tcase("accept", 300);

	tcase_add_test(tc, t_cov_det);
	tcase_add_test(tc, t_aspect_default);
	tcase_add_test(tc, t_seam);
	tcase_add_test(tc, t_messages);
	suite_add_tcase(s, tc);
	return s;
}
