/*
 * Exporters (catacal/export.h): the unified-model view is exact (checked here with Mei's
 * formula), and a real client — Python's cv2.omnidir loading the FileStorage YAML, and
 * the Kalibr intrinsics through the same projection — reproduces catacal's projections of
 * the pattern points to 1e-6 px.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "catacal.h"
#include "catacal/detect.h"
#include "catacal/export.h"
#include "synth.h"
#include "testutil.h"

/* Mei's projection with the exported values, written out by hand; the exported pose is
   that of the mirrored pattern, object points (X_w, -Y_w, Z_w) (catacal/export.h). */
static void mei_project(const struct catacal_unified *u, const double pw[3], double px[2])
{
	double p[3], n, x, y, q[3] = {pw[0], -pw[1], pw[2]};
	int i;

	for (i = 0; i < 3; i++)
		p[i] = u->r[3 * i] * q[0] + u->r[3 * i + 1] * q[1] + u->r[3 * i + 2] * q[2] +
		       u->tvec[i];
	n = sqrt(p[0] * p[0] + p[1] * p[1] + p[2] * p[2]);
	x = p[0] / (p[2] + u->xi * n);
	y = p[1] / (p[2] + u->xi * n);
	px[0] = u->k[0] * x + u->k[1] * y + u->k[2];
	px[1] = u->k[4] * y + u->k[5];
}

/* The Rodrigues vector's rotation (angle pi) equals r. */
static double rodrigues_error(const struct catacal_unified *u)
{
	double th = sqrt(u->rvec[0] * u->rvec[0] + u->rvec[1] * u->rvec[1] + u->rvec[2] * u->rvec[2]);
	double a[3], worst = 0.0;
	int i, j;

	for (i = 0; i < 3; i++)
		a[i] = u->rvec[i] / th;
	for (i = 0; i < 3; i++)
		for (j = 0; j < 3; j++) {
			double r = cos(th) * (i == j) + (1.0 - cos(th)) * a[i] * a[j];

			if ((i + 1) % 3 == j)
				r -= sin(th) * a[3 - i - j];
			else if ((j + 1) % 3 == i)
				r += sin(th) * a[3 - i - j];
			worst = fmax(worst, fabs(r - u->r[3 * i + j]));
		}
	return worst;
}

START_TEST(t_unified_exact)
{
	struct catacal_rng r;
	static struct catacal_point pts[17 * 6];
	double worst = 0.0, worst_rot = 0.0;
	int t;

	catacal_rng_seed(&r, 17);
	for (t = 0; t < 200; t++) {
		struct catacal_model m;
		struct catacal_unified u;
		int n, i;

		synth_random_model(&r, &m);
		m.aspect = catacal_rng_range(&r, 0.85, 1.2);
		n = synth_points(&m, 17, 6, 0.0, NULL, pts);
		ck_assert_int_eq(catacal_export_unified(&m, &u), CATACAL_OK);
		ck_assert_double_eq_tol(u.k[4], m.aspect * u.gamma, 1e-12 * u.gamma);
		ck_assert(u.k[0] > 0.0 && u.k[4] > 0.0);
		ck_assert(u.xi > 0.0 && u.xi < 1.0);
		for (i = 0; i < n; i++) {
			double px[2];

			mei_project(&u, pts[i].pw, px);
			worst = fmax(worst, fmax(fabs(px[0] - pts[i].px[0]), fabs(px[1] - pts[i].px[1])));
		}
		worst_rot = fmax(worst_rot, rodrigues_error(&u));
	}
	printf("unified: worst |Mei - catacal| %.2g px, Rodrigues vs R %.2g\n", worst, worst_rot);
	ck_assert(worst < 1e-9);
	ck_assert(worst_rot < 1e-12);
}
END_TEST

/* One calibration through both exports and cv2.omnidir.projectPoints. */
static void opencv_roundtrip(const struct catacal_model *m, int w, int h, const char *tag)
{
	struct catacal_params p;
	struct catacal_point pts[17 * 6];
	struct catacal_diag d;
	char name[3][64], *out;
	int n, rc;

	snprintf(name[0], sizeof name[0], "%s-opencv.yaml", tag);
	snprintf(name[1], sizeof name[1], "%s-kalibr.yaml", tag);
	snprintf(name[2], sizeof name[2], "%s.points", tag);
	catacal_params_init(&p);
	p.model = *m;
	p.width = w;
	p.height = h;
	n = synth_points(m, 17, 6, 0.0, NULL, pts);
	ck_assert_int_eq(catacal_export_opencv(tu_tmp(name[0]), &p, &d), CATACAL_OK);
	ck_assert_int_eq(catacal_export_kalibr(tu_tmp(name[1]), &p, NULL, &d), CATACAL_OK);
	ck_assert_int_eq(catacal_points_write(tu_tmp(name[2]), w, h, pts, n, &d), CATACAL_OK);
	rc = tu_run(&out, "%s %s/tests/opencv_check.py %s %s %s 1e-6", CATACAL_PYTHON, TOP,
	            tu_tmp(name[0]), tu_tmp(name[1]), tu_tmp(name[2]));
	printf("%s: %s", tag, out);
	ck_assert_msg(rc == 0, "%s: %s", tag, out);
	free(out);
}

START_TEST(t_opencv_client)
{
	struct catacal_model m;
	struct catacal_rng r;
	int t;

	catacal_model_default(&m);
	opencv_roundtrip(&m, 320, 240, "paper");
	m.u0 = 319.68;
	m.v0 = 235.86;
	m.alpha = 391.44;
	m.dx = 0.6;
	m.dy = -0.4;
	m.dz = -3.7;
	m.psi = 2.9;
	m.aspect = 1.07;
	opencv_roundtrip(&m, 640, 480, "aspect");
	catacal_rng_seed(&r, 23);
	for (t = 0; t < 3; t++) {
		char tag[32];

		synth_random_model(&r, &m);
		snprintf(tag, sizeof tag, "random%d", t);
		opencv_roundtrip(&m, 1280, 960, tag);
	}
}
END_TEST

/* A camera lens given: D = (k1 / (k-1)^2, k2 / (k-1)^4, p1 / (k-1), p2 / (k-1)) in Mei's
   normalised coordinates, checked by cv2.omnidir.projectPoints. */
START_TEST(t_opencv_lens)
{
	struct catacal_model m;

	catacal_model_default(&m);
	m.u0 = 319.68;
	m.v0 = 235.86;
	m.alpha = 391.44;
	m.psi = 2.9;
	m.aspect = 1.07;
	m.lens[0] = -0.21;
	m.lens[1] = 0.043;
	m.lens[2] = 0.0017;
	m.lens[3] = -0.0023;
	opencv_roundtrip(&m, 640, 480, "lens");
}
END_TEST

/* The OpenCV check fails when the export is wrong: flip fy's sign in the file (the old,
   negative-focal convention is now a wrong file). */
START_TEST(t_opencv_check_can_fail)
{
	struct catacal_model m;
	struct catacal_params p;
	struct catacal_point pts[85];
	struct catacal_diag d;
	char *yaml, *pos, *out, num[64], *flipped;
	struct catacal_unified u;
	size_t len;
	int n = synth_paper(0.0, NULL, &m, pts), rc;

	catacal_params_init(&p);
	ck_assert_int_eq(catacal_export_opencv(tu_tmp("f.yaml"), &p, &d), CATACAL_OK);
	ck_assert_int_eq(catacal_export_kalibr(tu_tmp("f-k.yaml"), &p, "/omni/image", &d),
	                 CATACAL_OK);
	ck_assert_int_eq(catacal_points_write(tu_tmp("f.points"), 320, 240, pts, n, &d), CATACAL_OK);
	yaml = tu_read_file(tu_tmp("f.yaml"), &len);
	ck_assert_ptr_nonnull(yaml);
	catacal_export_unified(&p.model, &u);
	snprintf(num, sizeof num, "%.17g", u.k[4]);
	pos = strstr(yaml, num);
	ck_assert_ptr_nonnull(pos);
	flipped = malloc(len + 2);
	ck_assert_ptr_nonnull(flipped);
	memcpy(flipped, yaml, (size_t)(pos - yaml));
	flipped[pos - yaml] = '-'; /* +gamma -> -gamma */
	memcpy(flipped + (pos - yaml) + 1, pos, len - (size_t)(pos - yaml));
	tu_write_file(tu_tmp("f.yaml"), flipped, len + 1);
	free(flipped);
	free(yaml);
	rc = tu_run(&out, "%s %s/tests/opencv_check.py %s %s %s", CATACAL_PYTHON, TOP,
	            tu_tmp("f.yaml"), tu_tmp("f-k.yaml"), tu_tmp("f.points"));
	ck_assert_msg(rc == 1, "expected a mismatch: %s", out);
	free(out);
	yaml = tu_read_file(tu_tmp("f-k.yaml"), NULL);
	ck_assert_ptr_nonnull(strstr(yaml, "rostopic: /omni/image"));
	ck_assert_ptr_nonnull(strstr(yaml, "camera_model: omni"));
	free(yaml);
}
END_TEST

START_TEST(t_export_refuses)
{
	struct catacal_params p;
	struct catacal_diag d;

	catacal_params_init(&p);
	p.model.k = 1.5;
	ck_assert_int_eq(catacal_export_opencv(tu_tmp("bad.yaml"), &p, &d), CATACAL_E_MODEL_K);
	ck_assert_ptr_nonnull(strstr(d.msg, "refusing"));
	ck_assert_ptr_null(tu_read_file(tu_tmp("bad.yaml"), NULL));
	catacal_params_init(&p);
	p.width = 0;
	ck_assert_int_eq(catacal_export_kalibr(tu_tmp("bad.yaml"), &p, NULL, &d), CATACAL_E_RANGE);
	catacal_params_init(&p);
	ck_assert_int_eq(catacal_export_kalibr(tu_tmp("bad.yaml"), &p, "a: b", &d), CATACAL_E_INVAL);
	ck_assert_int_eq(catacal_export_kalibr(tu_tmp("bad.yaml"), &p, "", &d), CATACAL_E_INVAL);
	ck_assert_int_eq(catacal_export_opencv(NULL, &p, &d), CATACAL_E_INVAL);
	ck_assert_int_eq(catacal_export_opencv(tu_tmp("nodir/x.yaml"), &p, &d), CATACAL_E_IO);
	ck_assert_ptr_null(tu_read_file(tu_tmp("bad.yaml"), NULL));
}
END_TEST

Suite *catacal_suite_export(void);

Suite *catacal_suite_export(void)
{
	Suite *s = suite_create("export");
	TCase *tc = tu_tcase("unified", 60);

	tcase_add_test(tc, t_unified_exact);
	tcase_add_test(tc, t_export_refuses);
	suite_add_tcase(s, tc);
	/* each case starts Python and imports cv2 several times: a hang guard, not a speed test
	   (on a loaded machine one import took over 10 s) */
	tc = tu_tcase("opencv", 300);
	tcase_add_test(tc, t_opencv_client);
	tcase_add_test(tc, t_opencv_check_can_fail);
	tcase_add_test(tc, t_opencv_lens);
	suite_add_tcase(s, tc);
	return s;
}
