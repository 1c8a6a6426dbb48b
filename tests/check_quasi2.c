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
   with it, installs the quasi-central calibration and its tables (format 2), those
   catacal-lut builds from the installed file and catacal-calib's calibration byte for byte */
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
	/* catacal-calib writes the same calibration from the same image, byte for byte */
	{
		const char *cp = tu_tmp("calib.params");
		char *x, *y;
		size_t nx, ny;

		rc = tu_run(&out, "%s/bin/catacal-calib --pattern %s/data/paper.pattern --mirror-tilt 30 "
		            "-q -o %s %s", BUILD_DIR, TOP, cp, img);
		ck_assert_msg(rc == 0, "catacal-calib exit %d: %s", rc, out);
		free(out);
		snprintf(path, sizeof path, "%s/current/camera.params", dq);
		x = tu_read_file(cp, &nx);
		y = tu_read_file(path, &ny);
		ck_assert(x && y && nx == ny && memcmp(x, y, nx) == 0);
		free(x);
		free(y);
	}
	/* a cross-validation threshold cannot judge the quasi-central model: said, not ignored */
	rc = tu_run(&out, "%s --once --no-gpio -c %s", robotd,
	            daemon_conf("x.conf", img, tu_tmp("inst-x"),
	                        "mirror_c_mm = 30\nmax_crossval_px = 0.5\n"));
	ck_assert_msg(rc == 1 && strstr(out, "the cross-validation is of the single-viewpoint model"),
	              "exit %d: %s", rc, out);
	free(out);
	/* the strip is straight: the model selection must not add its tilts beside the mirror's
	   (after main's 18:55 merge it did, p = 0.009, and the tables were then as far off as
	   that wrong model: pano 0.16, floor 0.10 px, docs/RESULTS.md); with the scene's model
	   the installed tables are as near the traced truth as the aligned camera's */
	ck_assert_msg(q.m.tilt_x == 0.0 && q.m.tilt_y == 0.0,
	              "the selection kept strip tilts (%.3f, %.3f deg) on a straight strip",
	              q.m.tilt_x / DEG, q.m.tilt_y / DEG);
	ck_assert_msg(wq[1] <= 0.05, "floor table %.4f px from the traced truth", wq[1]);
	ck_assert_msg(wq[0] <= 1.5 * wa[0] && wq[1] <= 1.5 * wa[1],
	              "tilted set %.4f / %.4f px, aligned %.4f / %.4f px", wq[0], wq[1], wa[0],
	              wa[1]);
}
END_TEST

/* ---- a camera lens given with the quasi-central model (issue 11 item 4) ------------------ */

/* lenses of the renderer (OpenCV radtan): strong barrel, pincushion with k2, tangential */
static const double lenses[][4] = {
	{-0.3, 0.0, 0.0, 0.0}, {0.1, 0.05, 0.0, 0.0}, {-0.1, 0.03, 0.002, -0.001}};
#define NLENSES ((int)(sizeof lenses / sizeof lenses[0]))

static void set_lens(struct catacal_quasi *q, struct catacal_render_options *o, const double l[4])
{
	memcpy(q->m.lens, l, sizeof q->m.lens);
	o->lens_k1 = l[0];
	o->lens_k2 = l[1];
	o->lens_p1 = l[2];
	o->lens_p2 = l[3];
}

/* the angle between q's and the truth's rays over the field (0.15 .. 0.9 of the asymptote
   radius, 20 rings x 64 azimuths), degrees: mean and max */
static void ray_error(const struct catacal_quasi *truth, const struct catacal_quasi *q,
                      double *mean, double *max)
{
	double ar = catacal_model_asymptote_radius(&truth->m), acc = 0.0;
	int i, j, n = 0;

	*max = 0.0;
	for (i = 0; i < 20; i++)
		for (j = 0; j < 64; j++) {
			double r = ar * (0.15 + 0.75 * i / 19.0), th = 2.0 * M_PI * j / 64.0;
			double u = truth->m.u0 + r * cos(th), v = truth->m.v0 + r * sin(th);
			double o0[3], d0[3], o1[3], d1[3], x[3], a;

			if (catacal_quasi_backproject(truth, u, v, o0, d0) != CATACAL_OK ||
			    catacal_quasi_backproject(q, u, v, o1, d1) != CATACAL_OK)
				continue;
			x[0] = d0[1] * d1[2] - d0[2] * d1[1];
			x[1] = d0[2] * d1[0] - d0[0] * d1[2];
			x[2] = d0[0] * d1[1] - d0[1] * d1[0];
			a = atan2(sqrt(x[0] * x[0] + x[1] * x[1] + x[2] * x[2]),
			          d0[0] * d1[0] + d0[1] * d1[1] + d0[2] * d1[2]) / DEG;
			acc += a;
			*max = fmax(*max, a);
			n++;
		}
	ck_assert_int_gt(n, 600);
	*mean = acc / n;
}

/* through a lens and a tilted mirror with an offset pinhole: the model's projections are
   the renderer's traced crossings, its back-projections the renderer's rays, and its
   tables the traced truth's (<= 0.05 px) */
START_TEST(t_lens_truth)
{
	struct catacal_pattern p;
	int l;

	catacal_pattern_default(&p);
	for (l = 0; l < NLENSES; l++) {
		struct catacal_quasi q = qs_camera();
		struct catacal_render_options o;
		struct catacal_truth t;
		struct catacal_diag dg;
		struct catacal_lut_source src;
		double worst = 0.0, worst_ray = 0.0, svp = 0.0;
		int k, nvis = 0, kind;

		qs_render_opts(&o, 1.0 * DEG, 0.7 + l, 0.3, -0.2);
		qs_quasi_of_render(&q.m, &o, &q);
		set_lens(&q, &o, lenses[l]);
		ck_assert_int_eq(catacal_quasi_check(&q), CATACAL_OK);
		ck_assert_msg(catacal_truth_make(&q.m, &p, &o, &t, &dg) == CATACAL_OK, "%s", dg.msg);
		for (k = 0; k < t.npoints; k++) {
			const struct catacal_truth_point *tp = &t.points[k];
			double px[2], a[2], org[3], dir[3], ow[3], dw[3], ro[3], rd[3], dd;
			struct catacal_quasi nolens = q;

			if (!tp->visible)
				continue;
			nvis++;
			ck_assert_int_eq(catacal_quasi_project(&q, tp->pr, px), CATACAL_OK);
			worst = fmax(worst, hypot(px[0] - tp->px[0], px[1] - tp->px[1]));
			/* the lens matters: the same camera without it is far off */
			memset(nolens.m.lens, 0, sizeof nolens.m.lens);
			ck_assert_int_eq(catacal_quasi_project(&nolens, tp->pr, a), CATACAL_OK);
			svp = fmax(svp, hypot(a[0] - tp->px[0], a[1] - tp->px[1]));
			ck_assert_int_eq(catacal_render_ray(&q.m, &p, &o, tp->px[0], tp->px[1], ro, rd, &dg),
			                 CATACAL_OK);
			ck_assert_int_eq(catacal_quasi_backproject(&q, tp->px[0], tp->px[1], org, dir),
			                 CATACAL_OK);
			catacal_model_mirror_to_world(&q.m, org, ow);
			catacal_model_dir_to_world(&q.m, dir, dw);
			dd = fabs(ow[0] - ro[0]) + fabs(ow[1] - ro[1]) + fabs(ow[2] - ro[2]);
			dd = fmax(dd, fabs(dw[0] - rd[0]) + fabs(dw[1] - rd[1]) + fabs(dw[2] - rd[2]));
			worst_ray = fmax(worst_ray, dd);
		}
		catacal_truth_free(&t);
		ck_assert_int_gt(nvis, 50);
		ck_assert_msg(worst < 1e-8, "lens %d: %.3g px from the traced crossings", l, worst);
		ck_assert_msg(worst_ray < 1e-9, "lens %d: rays differ by %.3g", l, worst_ray);
		ck_assert_msg(svp > 1.0, "lens %d: without the lens only %.3g px off", l, svp);
		/* the tables */
		catacal_lut_source_default(&src, 640, 480);
		src.disc_radius_px = 40.0;
		for (kind = 0; kind < 2; kind++) {
			struct catacal_view v;
			struct catacal_lut lut;
			double w;
			int valid;

			memset(&v, 0, sizeof v);
			if (kind == 0) {
				v.kind = CATACAL_VIEW_PANO;
				catacal_view_pano_default(&v.u.pano);
				v.u.pano.width = 360;
			} else {
				v.kind = CATACAL_VIEW_GROUND;
				catacal_view_ground_default(&v.u.ground);
				v.u.ground.camera_height_mm = 120.0;
				v.u.ground.extent_mm = 600.0;
				v.u.ground.mm_per_px = 4.0;
			}
			ck_assert_int_eq(catacal_lut_make_quasi(&q, &src, &v, &lut), CATACAL_OK);
			ck_assert(lut.model_hash == catacal_quasi_lut_hash(&q));
			ck_assert_int_eq(qs_lut_vs_truth(&lut, &q, &p, &o, 5, &w, &valid), 0);
			ck_assert_int_gt(valid, 200);
			ck_assert_msg(w <= 0.05, "lens %d view %d: %.4f px from the traced truth", l, kind,
			              w);
			catacal_lut_free(&lut);
		}
	}
}
END_TEST

/* the Jacobian through the lens: every column against a five-point stencil of the full
   projection (tilted, offset); near alignment the implicit-function columns against the
   single-viewpoint model's analytic Jacobian with the same lens */
START_TEST(t_lens_jacobian)
{
	static const double steps[CATACAL_QUASI_NPARAMS] = {1e-2, 1e-2, 1e-4, 1e-2, 1e-3,
	                                                    1e-3, 1e-3, 1e-5, 1e-5, 1e-5,
	                                                    1e-5, 1e-4, 1e-4, 1e-2, 1e-2};
	struct catacal_pattern p;
	int l, j, i, c, r, n = 0;

	catacal_pattern_default(&p);
	for (l = 0; l < NLENSES; l++) {
		struct catacal_quasi q = qs_camera(), a;
		struct catacal_render_options o;
		double jq[2 * CATACAL_QUASI_NPARAMS], js[2 * CATACAL_NPARAMS_EXT], px[2], pw[3];

		qs_render_opts(&o, 0.0, 0.0, 0.0, 0.0);
		set_lens(&q, &o, lenses[l]);
		q.m.tilt_x = 0.01;
		q.m.tilt_y = -0.02;
		/* a tilt of 1e-9 rad: not aligned (the implicit path), the same projection */
		a = q;
		a.tilt[0] = 1e-9;
		for (j = 0; j < p.vertical_lines; j += 3)
			for (i = 0; i < p.horizontal_lines; i += 2) {
				catacal_pattern_point(&p, j, i, pw);
				if (catacal_model_project_jacobian_ext(&q.m, pw, px, js, NULL) != CATACAL_OK)
					continue;
				ck_assert_int_eq(catacal_quasi_project_jacobian(&a, pw, px, jq), CATACAL_OK);
				for (r = 0; r < 2; r++)
					for (c = 0; c < CATACAL_NPARAMS_EXT; c++) {
						double x = jq[r * CATACAL_QUASI_NPARAMS + c];
						double y = js[r * CATACAL_NPARAMS_EXT + c];

						ck_assert_msg(fabs(x - y) < 1e-4 * (1.0 + fabs(y)),
						              "lens %d col %d row %d: %.9g vs %.9g", l, c, r, x, y);
					}
			}
		qs_set_tilt(&q, 1.0 * DEG, 0.4 + l);
		q.pinhole[0] = 0.2;
		q.pinhole[1] = -0.1;
		for (j = 0; j < p.vertical_lines; j += 4)
			for (i = 0; i < p.horizontal_lines; i += 2) {
				catacal_pattern_point(&p, j, i, pw);
				if (catacal_quasi_project_jacobian(&q, pw, px, jq) != CATACAL_OK)
					continue;
				n++;
				for (c = 0; c < CATACAL_QUASI_NPARAMS; c++) {
					double prm[CATACAL_QUASI_NPARAMS], h = steps[c], f[4][2];
					struct catacal_quasi t = q;
					int s;

					for (s = 0; s < 4; s++) {
						static const double off[4] = {-2, -1, 1, 2};

						catacal_quasi_get_params(&q, prm);
						prm[c] += off[s] * h;
						catacal_quasi_set_params(&t, prm);
						ck_assert_int_eq(catacal_quasi_project(&t, pw, f[s]), CATACAL_OK);
					}
					for (r = 0; r < 2; r++) {
						double ref = (f[0][r] - 8 * f[1][r] + 8 * f[2][r] - f[3][r]) / (12 * h);
						double x = jq[r * CATACAL_QUASI_NPARAMS + c];

						ck_assert_msg(fabs(x - ref) < 2e-5 * (1.0 + fabs(ref)),
						              "lens %d point %d/%d col %d row %d: %.9g vs %.9g", l, j,
						              i, c, r, x, ref);
					}
				}
			}
	}
	ck_assert_int_gt(n, 30);
}
END_TEST

/* The chain on @p pts with lens @p lens given (NULL: none), the extension free, the
   points' noise @p sigma: the calibration into @p q (the single-viewpoint model when the
   extension was not kept), @p ch kept for the caller (free it). @return the chain's code. */
static int lens_chain(const struct catacal_point *pts, int n, const double *lens, double sigma,
                      struct catacal_chain **ch, struct catacal_quasi *q)
{
	struct catacal_pattern p;
	struct catacal_chain_options co;
	struct catacal_diag dg;
	int rc;

	catacal_pattern_default(&p);
	catacal_chain_options_default(&co);
	co.sigma = sigma;
	co.mirror_c_mm = 30.0;
	co.has_lens = lens != NULL;
	if (lens)
		memcpy(co.lens, lens, sizeof co.lens);
	co.xval_reps = 0;
	co.jackknife = 0;
	*ch = NULL;
	rc = catacal_calibrate_points(pts, n, 640, 480, &p, &co, ch, &dg);
	ck_assert_ptr_nonnull(*ch);
	if ((*ch)->quasi_kept)
		*q = (*ch)->quasi;
	else
		catacal_quasi_from_model(q, &(*ch)->model, 30.0);
	return rc;
}

/* RMS of q against the real crossings, px per coordinate */
static double rms_real(const struct catacal_quasi *q, const struct catacal_point *exact, int n)
{
	double acc = 0.0, px[2];
	int k;

	for (k = 0; k < n; k++) {
		ck_assert_int_eq(catacal_quasi_project(q, exact[k].pw, px), CATACAL_OK);
		acc += pow(px[0] - exact[k].px[0], 2) + pow(px[1] - exact[k].px[1], 2);
	}
	return sqrt(acc / (2.0 * n));
}

/* calibration with the lens given, a render's crossings through each lens and a mirror
   tilted 1 deg: from the exact crossings the chain recovers the truth (residual, rays);
   with 0.02 px of noise the quasi-central model is kept, the tilt, centre and k are within
   4 sd of the truth and the residual against the real crossings is below the noise */
START_TEST(t_lens_fit)
{
	struct catacal_pattern p;
	int l;

	catacal_pattern_default(&p);
	for (l = 0; l < NLENSES; l++) {
		struct catacal_quasi truth = qs_camera(), q;
		struct catacal_render_options o;
		struct catacal_chain *ch;
		struct catacal_truth t;
		struct catacal_diag dg;
		struct catacal_point *pts, *exact;
		const struct catacal_quasi_fit_report *fr;
		double mean, max, r;
		int n, rc;

		qs_render_opts(&o, 1.0 * DEG, 2.0 + l, 0.0, 0.0);
		qs_quasi_of_render(&truth.m, &o, &truth);
		set_lens(&truth, &o, lenses[l]);
		ck_assert_msg(catacal_truth_make(&truth.m, &p, &o, &t, &dg) == CATACAL_OK, "%s", dg.msg);
		pts = malloc((size_t)t.npoints * sizeof *pts);
		exact = malloc((size_t)t.npoints * sizeof *exact);
		ck_assert(pts && exact);
		n = qs_truth_points(&t, 0.02, 300 + (uint64_t)l, pts, exact);
		/* the exact crossings */
		rc = lens_chain(exact, n, lenses[l], 0.02, &ch, &q);
		ck_assert_msg(rc == CATACAL_OK && ch->quasi_kept, "lens %d exact: %s, kept %d", l,
		              catacal_strerror(rc), ch->quasi_kept);
		r = rms_real(&q, exact, n);
		ray_error(&truth, &q, &mean, &max);
		ck_assert_msg(r < 1e-4 && max < 0.005, "lens %d exact: %.3g px, rays up to %.3g deg",
		              l, r, max);
		catacal_chain_free(ch);
		/* with noise */
		rc = lens_chain(pts, n, lenses[l], 0.02, &ch, &q);
		ck_assert_msg(rc == CATACAL_OK && ch->quasi_kept, "lens %d: %s, kept %d", l,
		              catacal_strerror(rc), ch->quasi_kept);
		fr = &ch->qrep;
		r = rms_real(&q, exact, n);
		ray_error(&truth, &q, &mean, &max);
		fprintf(stderr,
		        "lens %d given: rms %.4f px (real crossings %.4f px), tilt error %.4f deg "
		        "(sd %.4f), u0 %+.3f px (sd %.3f), k %+.5f (sd %.5f), rays mean %.4f max %.4f "
		        "deg\n",
		        l, fr->rms_px, r,
		        hypot(q.tilt[0] - truth.tilt[0], q.tilt[1] - truth.tilt[1]) / DEG,
		        hypot(fr->sd[CATACAL_Q_TILT_X], fr->sd[CATACAL_Q_TILT_Y]) / DEG,
		        q.m.u0 - truth.m.u0, fr->sd[CATACAL_P_U0], q.m.k - truth.m.k,
		        fr->sd[CATACAL_P_K], mean, max);
		ck_assert(fabs(q.tilt[0] - truth.tilt[0]) < 4 * fr->sd[CATACAL_Q_TILT_X] &&
		          fabs(q.tilt[1] - truth.tilt[1]) < 4 * fr->sd[CATACAL_Q_TILT_Y]);
		ck_assert(fabs(q.m.u0 - truth.m.u0) < 4 * fr->sd[CATACAL_P_U0]);
		ck_assert(fabs(q.m.v0 - truth.m.v0) < 4 * fr->sd[CATACAL_P_V0]);
		ck_assert(fabs(q.m.k - truth.m.k) < 4 * fr->sd[CATACAL_P_K]);
		ck_assert(fabs(q.m.alpha - truth.m.alpha) < 4 * fr->sd[CATACAL_P_ALPHA]);
		ck_assert_msg(r < 0.02, "lens %d: %.4f px from the real crossings", l, r);
		catacal_chain_free(ch);
		/* the same points without the lens: what the lens costs when it is not given */
		rc = lens_chain(pts, n, NULL, 0.02, &ch, &q);
		ray_error(&truth, &q, &mean, &max);
		fprintf(stderr, "lens %d not given: %s%s, rays mean %.4f max %.4f deg\n", l,
		        rc == CATACAL_OK ? "accepted" : catacal_strerror(rc),
		        ch->quasi_kept ? " (quasi-central)" : "", mean, max);
		catacal_chain_free(ch);
		free(pts);
		free(exact);
		catacal_truth_free(&t);
	}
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
	tc = tcase_create("lens");
	tcase_set_timeout(tc, 300);
	tcase_add_test(tc, t_lens_truth);
	tcase_add_test(tc, t_lens_jacobian);
	tcase_add_test(tc, t_lens_fit);
	suite_add_tcase(s, tc);
	return s;
}
