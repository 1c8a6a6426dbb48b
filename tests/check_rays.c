/*
 * catacal_ray_error(): the angle between the rays of two models over the mirror's field.
 */
#include <math.h>

#include "catacal/validate.h"
#include "testutil.h"

static struct catacal_model paper(void)
{
	struct catacal_model m;
	catacal_model_default(&m);
	return m;
}

START_TEST(t_identical)
{
	struct catacal_model a = paper(), b = paper();
	struct catacal_ray_error e;
	b.psi += 1.0; /* the pose plays no part: rays are compared in R_c */
	b.dz += 3.0;
	ck_assert_int_eq(catacal_ray_error(&a, &b, 20.0, 0.0, 16, 64, &e), CATACAL_OK);
	ck_assert_int_eq(e.samples, 16 * 64);
	ck_assert_int_eq(e.failed, 0);
	ck_assert(e.max_deg < 1e-9);
}
END_TEST

/* a centre shift of d px at radius r: the angle is the one between two pixels' rays,
   computed here from the back-projection formula by hand at a single pixel */
START_TEST(t_centre_shift_matches_hand)
{
	struct catacal_model a = paper(), b = paper();
	struct catacal_ray_error e;
	double s = sqrt(a.k * (a.k - 2.0)), r = 80.0, d = 1.0;
	double ra[3], rb[3], na, nb, dot, want;
	b.u0 += d;
	/* one ring, one spoke: azimuth pi (j + 0.5 = 0.5 of 1 spoke -> pi), pixel at u0 - r */
	ck_assert_int_eq(catacal_ray_error(&a, &b, r, r, 1, 1, &e), CATACAL_OK);
	ck_assert_int_eq(e.samples, 1);
	/* ref pixel m = (-r, 0) ; shifted model sees (-r - d, 0) */
	ra[0] = -r;
	ra[1] = 0.0;
	ra[2] = sqrt(s * s * (a.alpha * a.alpha + r * r)) - (a.k - 1.0) * a.alpha;
	rb[0] = -r - d;
	rb[1] = 0.0;
	rb[2] = sqrt(s * s * (a.alpha * a.alpha + (r + d) * (r + d))) - (a.k - 1.0) * a.alpha;
	na = sqrt(ra[0] * ra[0] + ra[2] * ra[2]);
	nb = sqrt(rb[0] * rb[0] + rb[2] * rb[2]);
	dot = (ra[0] * rb[0] + ra[2] * rb[2]) / (na * nb);
	want = acos(dot) * 180.0 / M_PI;
	ck_assert(fabs(e.mean_deg - want) < 1e-6 * want + 1e-9);
	ck_assert(e.mean_deg > 0.1); /* 1 px at 80 px is a fraction of a degree, not nothing */
}
END_TEST

START_TEST(t_grows_with_error)
{
	struct catacal_model a = paper(), b = paper(), c = paper();
	struct catacal_ray_error eb, ec;
	b.alpha *= 1.01;
	c.alpha *= 1.05;
	ck_assert_int_eq(catacal_ray_error(&a, &b, 20.0, 0.0, 8, 32, &eb), CATACAL_OK);
	ck_assert_int_eq(catacal_ray_error(&a, &c, 20.0, 0.0, 8, 32, &ec), CATACAL_OK);
	ck_assert(eb.mean_deg > 0.0);
	ck_assert(ec.mean_deg > 3.0 * eb.mean_deg);
	ck_assert(ec.max_deg >= ec.mean_deg);
}
END_TEST

START_TEST(t_beyond_asymptote_counted)
{
	struct catacal_model a = paper(), b = paper();
	struct catacal_ray_error e;
	b.alpha *= 0.5; /* half the asymptote radius: the outer pixels have no ray in b */
	ck_assert_int_eq(catacal_ray_error(&a, &b, 10.0, 0.0, 10, 8, &e), CATACAL_OK);
	ck_assert(e.failed > 0);
	ck_assert_int_eq(e.samples + e.failed, 80);
}
END_TEST

START_TEST(t_bad_args)
{
	struct catacal_model a = paper(), b = paper();
	struct catacal_ray_error e;
	ck_assert_int_eq(catacal_ray_error(NULL, &b, 0, 0, 1, 1, &e), CATACAL_E_INVAL);
	ck_assert_int_eq(catacal_ray_error(&a, &b, 0, 0, 1, 1, NULL), CATACAL_E_INVAL);
	ck_assert_int_eq(catacal_ray_error(&a, &b, 0, 0, 0, 1, &e), CATACAL_E_INVAL);
	ck_assert_int_eq(catacal_ray_error(&a, &b, 50, 40, 1, 1, &e), CATACAL_E_INVAL);
	ck_assert_int_eq(catacal_ray_error(&a, &b, -1, 40, 1, 1, &e), CATACAL_E_INVAL);
	b.k = 1.5;
	ck_assert_int_eq(catacal_ray_error(&a, &b, 0, 0, 1, 1, &e), CATACAL_E_MODEL_K);
}
END_TEST

Suite *catacal_suite_rays(void);
Suite *catacal_suite_rays(void)
{
	Suite *s = suite_create("rays");
	TCase *tc = tu_tcase("ray_error", 10);
	tcase_add_test(tc, t_identical);
	tcase_add_test(tc, t_centre_shift_matches_hand);
	tcase_add_test(tc, t_grows_with_error);
	tcase_add_test(tc, t_beyond_asymptote_counted);
	tcase_add_test(tc, t_bad_args);
	suite_add_tcase(s, tc);
	return s;
}
