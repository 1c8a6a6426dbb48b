/*
 * The quasi-central model through the tools and the daemon (issue 11): a tilted mirror is
 * calibrated, its calibration saved, its tables built and frames unwarped by catacal-calib,
 * catacal-lut, catacal-unwarp and catacal-robotd, and the tables they write are compared
 * with the renderer's ray-traced truth.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "catacal.h"
#include "quasi_scenes.h"
#include "testutil.h"

#define DEG (M_PI / 180.0)

/* an image of the scene @p o of camera @p m into @p path, and its truth into @p truth */
static void render_files(const struct catacal_model *m, const struct catacal_render_options *o,
                         const char *path, const char *truth)
{
	struct catacal_pattern p;
	struct catacal_image img = {0};
	struct catacal_truth t;
	struct catacal_diag dg;

	catacal_pattern_default(&p);
	ck_assert_msg(catacal_render(m, &p, o, &img, &dg) == CATACAL_OK, "%s", dg.msg);
	ck_assert_msg(catacal_pnm_write(path, &img, &dg) == CATACAL_OK, "%s", dg.msg);
	catacal_image_free(&img);
	if (truth) {
		ck_assert_msg(catacal_truth_make(m, &p, o, &t, &dg) == CATACAL_OK, "%s", dg.msg);
		ck_assert_msg(catacal_truth_write(truth, &t, &dg) == CATACAL_OK, "%s", dg.msg);
		catacal_truth_free(&t);
	}
}

/* the table @p path, of the quasi-central calibration @p q, against the traced truth */
static double table_vs_truth(const char *path, const struct catacal_quasi *q,
                             const struct catacal_quasi *truth,
                             const struct catacal_render_options *o, int *kind)
{
	struct catacal_pattern p;
	struct catacal_lut lut;
	struct catacal_diag dg;
	double worst;
	int valid;

	catacal_pattern_default(&p);
	ck_assert_msg(catacal_lut_read_quasi(path, q, &lut, kind, &dg) == CATACAL_OK, "%s", dg.msg);
	ck_assert_int_eq(qs_lut_vs_truth(&lut, truth, &p, o, 7, &worst, &valid), 0);
	ck_assert_msg(valid > 200, "%s: %d entries compared", path, valid);
	catacal_lut_free(&lut);
	return worst;
}

/* catacal-calib (from the truth's crossings), catacal-lut, catacal-unwarp on a mirror
   tilted 1 deg with the pinhole 0.3 mm off: saved, tabled, unwarped, tables <= 0.05 px
   from the traced truth */
START_TEST(t_tools_tilted)
{
	struct catacal_quasi truth = qs_camera(), q;
	struct catacal_render_options o;
	struct catacal_params pp;
	struct catacal_params_quasi xx;
	struct catacal_diag dg;
	const char *img = tu_tmp("tilt.pgm"), *tf = tu_tmp("tilt.truth");
	const char *pf = tu_tmp("tilt.params"), *pano = tu_tmp("pano.lut");
	const char *ground = tu_tmp("ground.lut"), *uo = tu_tmp("pano.pgm");
	const char *bad = tu_tmp("bad.params");
	char *out = NULL;
	double w;
	int rc, kind;

	qs_render_opts(&o, 1.0 * DEG, 40.0 * DEG, 0.3 * cos(2.0), 0.3 * sin(2.0));
	o.blur_sigma_px = 0.7;
	qs_quasi_of_render(&truth.m, &o, &truth);
	render_files(&truth.m, &o, img, tf);
	/* the crossings with the detector's noise on such renders (0.003 px per coordinate) */
	rc = tu_run(&out, "%s/bin/catacal-calib --truth %s --noise 0.003 --mirror-tilt 30 "
	            "--pinhole-offset -q -o %s", BUILD_DIR, tf, pf);
	ck_assert_msg(rc == 0, "catacal-calib exit %d: %s", rc, out);
	free(out);
	ck_assert_int_eq(catacal_params_read_quasi(pf, &pp, &xx, &dg), CATACAL_OK);
	ck_assert_int_eq(xx.has_quasi, 1);
	catacal_params_quasi_model(&pp, &xx, &q);
	ck_assert_msg(fabs(hypot(q.tilt[0], q.tilt[1]) / DEG - 1.0) < 0.05, "tilt %g deg",
	              hypot(q.tilt[0], q.tilt[1]) / DEG);
	/* the tables of the saved calibration */
	rc = tu_run(&out, "%s/bin/catacal-lut %s --view pano --width 720 -o %s", BUILD_DIR, pf,
	            pano);
	ck_assert_msg(rc == 0, "catacal-lut exit %d: %s", rc, out);
	free(out);
	rc = tu_run(&out, "%s/bin/catacal-lut %s --view ground --camera-height 120 --extent 600 "
	            "--mm-per-px 3 -o %s", BUILD_DIR, pf, ground);
	ck_assert_msg(rc == 0, "catacal-lut exit %d: %s", rc, out);
	free(out);
	w = table_vs_truth(pano, &q, &truth, &o, &kind);
	ck_assert_int_eq(kind, CATACAL_LUT_MODEL_QUASI);
	ck_assert_msg(w <= 0.05, "pano table %.4f px from the traced truth", w);
	w = table_vs_truth(ground, &q, &truth, &o, &kind);
	ck_assert_msg(w <= 0.05, "ground table %.4f px from the traced truth", w);
	/* catacal-unwarp takes the quasi-central calibration and its table */
	rc = tu_run(&out, "%s/bin/catacal-unwarp --params %s %s %s -o %s", BUILD_DIR, pf, pano, img,
	            uo);
	ck_assert_msg(rc == 0, "catacal-unwarp exit %d: %s", rc, out);
	free(out);
	{
		struct catacal_image src = {0}, got = {0}, want = {0};
		struct catacal_lut lut;

		ck_assert_int_eq(catacal_image_read(img, CATACAL_WANT_GREY8, 0, &src, &dg), CATACAL_OK);
		ck_assert_int_eq(catacal_image_read(uo, CATACAL_WANT_GREY8, 0, &got, &dg), CATACAL_OK);
		ck_assert_int_eq(catacal_lut_read_quasi(pano, &q, &lut, NULL, &dg), CATACAL_OK);
		ck_assert_int_eq(catacal_image_alloc(&want, CATACAL_PIXFMT_GREY8, lut.width, lut.height),
		                 CATACAL_OK);
		ck_assert_int_eq(catacal_remap(&lut, &src, &want, NULL), CATACAL_OK);
		ck_assert_int_eq(got.width, want.width);
		ck_assert_int_eq(got.height, want.height);
		ck_assert(memcmp(got.data, want.data, (size_t)want.stride * want.height) == 0);
		catacal_lut_free(&lut);
		catacal_image_free(&src);
		catacal_image_free(&got);
		catacal_image_free(&want);
	}
	/* ... and refuses the table with another calibration: another tilt, or the
	   single-viewpoint part alone */
	xx.tilt[0] += 1e-3;
	ck_assert_int_eq(catacal_params_write_quasi(bad, &pp, &xx, &dg), CATACAL_OK);
	rc = tu_run(&out, "%s/bin/catacal-unwarp --params %s %s %s -o %s", BUILD_DIR, bad, pano, img,
	            uo);
	ck_assert_msg(rc == 3 && strstr(out, "built from another calibration"), "exit %d: %s", rc,
	              out);
	free(out);
	ck_assert_int_eq(catacal_params_write(bad, &pp, &dg), CATACAL_OK);
	rc = tu_run(&out, "%s/bin/catacal-unwarp --params %s %s %s -o %s", BUILD_DIR, bad, pano, img,
	            uo);
	ck_assert_msg(rc == 3, "exit %d: %s", rc, out);
	free(out);
}
END_TEST

/* the daemon's configuration for image @p img installing into @p dir */
static const char *daemon_conf(const char *name, const char *img, const char *dir,
                               const char *extra)
{
	const char *cf = tu_tmp(name);
	char text[2048];
	int n;

	n = snprintf(text, sizeof text,
	             "catacal_robotd = 1\ndevice = file:%s\npattern = %s/data/paper.pattern\n"
	             "install_dir = %s\nview.pano = pano\nview.pano.width = 720\n"
	             "view.floor = ground\nview.floor.camera-height = 120\nview.floor.extent = 600\n"
	             "view.floor.mm-per-px = 3\n%s",
	             img, TOP, dir, extra);
	tu_write_file(cf, text, (size_t)n);
	return cf;
}

/* The installed set in @p dir: its calibration into @p q (has_quasi into *has_quasi); its
   two tables read as of that calibration (the model kind each file records must be
   @p want_kind), each equal to the table catacal_lut_make_quasi() builds from the
   installed file, and against the traced truth into worst[]. */
static void installed_set(const char *dir, const struct catacal_quasi *truth,
                          const struct catacal_render_options *o, int want_kind,
                          struct catacal_quasi *q, int *has_quasi, double worst[2])
{
	struct catacal_params pp;
	struct catacal_params_quasi xx;
	struct catacal_diag dg;
	char path[1024];
	int i, kind;

	snprintf(path, sizeof path, "%s/current/camera.params", dir);
	ck_assert_msg(catacal_params_read_quasi(path, &pp, &xx, &dg) == CATACAL_OK, "%s", dg.msg);
	*has_quasi = xx.has_quasi;
	/* a single-viewpoint reader takes the file only when it holds that model */
	ck_assert_int_eq(catacal_params_read(path, &pp, &dg),
	                 xx.has_quasi ? CATACAL_E_PARAMS_QUASI : CATACAL_OK);
	catacal_params_quasi_model(&pp, &xx, q);
	for (i = 0; i < 2; i++) {
		struct catacal_lut lut, ref;

		snprintf(path, sizeof path, "%s/current/%s.lut", dir, i ? "floor" : "pano");
		worst[i] = table_vs_truth(path, q, truth, o, &kind);
		ck_assert_int_eq(kind, want_kind);
		ck_assert_int_eq(catacal_lut_read_quasi(path, q, &lut, NULL, &dg), CATACAL_OK);
		ck_assert_int_eq(catacal_lut_make_quasi(q, &lut.source, &lut.view, &ref), CATACAL_OK);
		ck_assert_int_eq(ref.width, lut.width);
		ck_assert_int_eq(ref.height, lut.height);
		ck_assert(memcmp(ref.entries, lut.entries,
		                 (size_t)lut.width * (size_t)lut.height * sizeof *lut.entries) == 0);
		catacal_lut_free(&lut);
		catacal_lut_free(&ref);
	}
}

/* catacal-robotd --once from rendered images (blur 0.7, noise 1): an aligned mirror keeps
   the single-viewpoint set; a mirror tilted 0.1 deg is refused without mirror_c_mm and,
   with it, installs the quasi-central calibration and its tables (format 2), as near the
   traced truth as the aligned camera's set */
START_TEST(t_daemon_tilted)
{
	struct catacal_quasi truth = qs_camera(), q;
	struct catacal_render_options o;
	char robotd[1024], path[1024], *out = NULL;
	const char *img = tu_tmp("d.pgm"), *aligned = tu_tmp("a.pgm");
	const char *dq = tu_tmp("inst-q"), *ds = tu_tmp("inst-s"), *da = tu_tmp("inst-a");
	double wq[2], wa[2], tilt;
	int rc, hq;

	snprintf(robotd, sizeof robotd, "%s/bin/catacal-robotd", BUILD_DIR);
	if (access(robotd, X_OK) != 0) {
		fprintf(stderr, "t_daemon_tilted: no %s (built without libgpiod): not run\n", robotd);
		return;
	}
	/* the aligned camera: the F-test keeps the single-viewpoint model */
	qs_render_opts(&o, 0.0, 0.0, 0.0, 0.0);
	o.blur_sigma_px = 0.7;
	o.noise_sigma = 1.0;
	render_files(&truth.m, &o, aligned, NULL);
	rc = tu_run(&out, "%s --once --no-gpio -c %s", robotd,
	            daemon_conf("a.conf", aligned, da, "mirror_c_mm = 30\n"));
	ck_assert_msg(rc == 0, "catacal-robotd exit %d: %s", rc, out);
	ck_assert_msg(!strstr(out, "quasi-central"), "%s", out);
	free(out);
	installed_set(da, &truth, &o, CATACAL_LUT_MODEL_SVP, &q, &hq, wa);
	ck_assert_int_eq(hq, 0);
	/* the tilted mirror */
	qs_render_opts(&o, 0.1 * DEG, 40.0 * DEG, 0.0, 0.0);
	o.blur_sigma_px = 0.7;
	o.noise_sigma = 1.0;
	qs_quasi_of_render(&truth.m, &o, &truth);
	render_files(&truth.m, &o, img, NULL);
	rc = tu_run(&out, "%s --once --no-gpio -c %s", robotd, daemon_conf("s.conf", img, ds, ""));
	ck_assert_msg(rc == 1 && strstr(out, "failed at the poor fit stage"), "exit %d: %s", rc,
	              out);
	free(out);
	snprintf(path, sizeof path, "%s/current", ds);
	ck_assert_int_ne(access(path, F_OK), 0);
	rc = tu_run(&out, "%s --once --no-gpio -c %s", robotd,
	            daemon_conf("q.conf", img, dq, "mirror_c_mm = 30\n"));
	ck_assert_msg(rc == 0, "catacal-robotd exit %d: %s", rc, out);
	ck_assert_msg(strstr(out, "quasi-central model: the mirror is tilted"), "%s", out);
	ck_assert_msg(strstr(out, "(quasi-central model, table format 2)"), "%s", out);
	free(out);
	installed_set(dq, &truth, &o, CATACAL_LUT_MODEL_QUASI, &q, &hq, wq);
	ck_assert_int_eq(hq, 1);
	tilt = hypot(q.tilt[0], q.tilt[1]) / DEG;
	fprintf(stderr, "daemon: tilt %.4f deg towards %.1f deg; tables from the traced truth: "
	        "pano %.4f, floor %.4f px (aligned camera: %.4f, %.4f px)\n", tilt,
	        atan2(-q.tilt[0], q.tilt[1]) / DEG, wq[0], wq[1], wa[0], wa[1]);
	ck_assert_msg(fabs(tilt - 0.1) < 0.01, "tilt %.4f deg", tilt);
	ck_assert_msg(wq[1] <= 0.05, "floor table %.4f px from the traced truth", wq[1]);
	ck_assert_msg(wq[0] <= 1.5 * wa[0] && wq[1] <= 1.5 * wa[1],
	              "tilted set %.4f / %.4f px, aligned %.4f / %.4f px", wq[0], wq[1], wa[0],
	              wa[1]);
}
END_TEST

Suite *catacal_suite_quasi2(void);
Suite *catacal_suite_quasi2(void)
{
	Suite *s = suite_create("quasi2");
	TCase *tc = tcase_create("tools");

	tcase_set_timeout(tc, 300);
	tcase_add_test(tc, t_tools_tilted);
	tcase_add_test(tc, t_daemon_tilted);
	suite_add_tcase(s, tc);
	return s;
}
