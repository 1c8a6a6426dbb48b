/*
 * catacal_detect_refine() (src/core/detect/refine.c): every crossing measured again on its
 * own pixels. Against the render's truth (where the crossings really are): a tilted mirror
 * and a tilted strip, whose images the global line and ellipse fits cannot follow, get
 * closer; a crossing whose ink is painted over keeps its global position; the arguments.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "catacal.h"
#include "detect_scenes.h"
#include "testutil.h"

#define DEG (3.14159265358979323846 / 180.0)
/* the case's workspace, as catacal_detect_refine() takes it */
#define WS rc.ws, rc.ws_bytes

struct refine_case {
	struct catacal_image img;
	struct catacal_truth t;
	struct catacal_pattern pat;
	struct catacal_detect_result *r;
	struct catacal_point pts[CATACAL_DETECT_MAX_POINTS];
	struct catacal_point glob[CATACAL_DETECT_MAX_POINTS];
	void *ws;
	size_t ws_bytes;
	int n;
};

/* The global intersection of each point's labels (what INTERSECT and MATCH give). */
static void global_points(const struct catacal_detect_result *r, const struct catacal_point *pts,
                          int n, struct catacal_point *out)
{
	int k, q;

	for (k = 0; k < n; k++) {
		const struct catacal_detect_line *l = NULL;
		const struct catacal_detect_ellipse *e = NULL;

		out[k] = pts[k];
		for (q = 0; q < r->nlines; q++)
			if (r->lines[q].index == pts[k].line)
				l = &r->lines[q];
		for (q = 0; q < r->ncircles; q++)
			if (r->circles[q].index == pts[k].circle)
				e = &r->circles[q];
		ck_assert(l && e);
		ck_assert_int_eq(catacal_detect_intersect_line_ellipse(l, e, r->centre, out[k].px),
		                 CATACAL_OK);
	}
}

static void case_open(struct refine_case *c, const struct dscene *s)
{
	int rc;

	memset(c, 0, sizeof *c);
	c->pat = s->pat;
	ck_assert_int_eq(dscene_make(s, &c->img, &c->t), CATACAL_OK);
	c->r = malloc(sizeof *c->r);
	ck_assert_ptr_nonnull(c->r);
	rc = catacal_detect_image(&c->img, &c->pat, NULL, c->r, c->pts, CATACAL_DETECT_MAX_POINTS);
	ck_assert_msg(rc == CATACAL_OK, "detection: %s", catacal_strerror(rc));
	c->n = c->r->npoints;
	global_points(c->r, c->pts, c->n, c->glob);
	c->ws_bytes = catacal_detect_workspace_bytes(c->img.width, c->img.height);
	c->ws = malloc(c->ws_bytes);
	ck_assert_ptr_nonnull(c->ws);
}

static void case_close(struct refine_case *c)
{
	catacal_truth_free(&c->t);
	catacal_image_free(&c->img);
	free(c->r);
	free(c->ws);
}

/* The truth point nearest (u, v) among those with a margin >= 1.5 px; NULL beyond 1 px. */
static const struct catacal_truth_point *truth_near(const struct catacal_truth *t,
                                                    const double *px)
{
	const struct catacal_truth_point *best = NULL;
	double bd = 1.0;
	int k;

	for (k = 0; k < t->npoints; k++) {
		double d = hypot(t->points[k].px[0] - px[0], t->points[k].px[1] - px[1]);

		if (t->points[k].margin >= 1.5 && d < bd) {
			bd = d;
			best = &t->points[k];
		}
	}
	return best;
}

/* RMS per coordinate of the points against the truth nearest their global position. */
static double rms_truth(const struct refine_case *c, const struct catacal_point *p, int *m)
{
	double s = 0.0;
	int k;

	*m = 0;
	for (k = 0; k < c->n; k++) {
		const struct catacal_truth_point *tp = truth_near(&c->t, c->glob[k].px);

		if (!tp)
			continue;
		s += (p[k].px[0] - tp->px[0]) * (p[k].px[0] - tp->px[0]) +
		     (p[k].px[1] - tp->px[1]) * (p[k].px[1] - tp->px[1]);
		(*m)++;
	}
	return *m ? sqrt(s / (2.0 * *m)) : 0.0;
}

/*
 * Renders whose crossings the global curves miss (a mirror tilted 1 deg, a strip tilted
 * 1 deg about both axes): the refined points are closer to the real crossings than the
 * global ones, keep their labels, move by less than a pixel, and calling again changes
 * nothing.
 */
START_TEST(t_refine_bent_images)
{
	static const char *const name[2] = {"mirror tilted 1 deg", "strip tilted 1 deg"};
	int c;

	for (c = 0; c < 2; c++) {
		struct dscene s;
		struct refine_case rc;
		struct catacal_point again[CATACAL_DETECT_MAX_POINTS];
		double cov[3 * CATACAL_DETECT_MAX_POINTS], before, after;
		int how[CATACAL_DETECT_MAX_POINTS], k, m0, m1, both = 0;

		dscene_default(&s);
		if (c == 0) {
			s.o.mirror_tilt = 1.0 * DEG;
			s.o.mirror_tilt_azimuth = 0.7;
		} else {
			s.o.pattern_tilt[0] = 1.0 * DEG;
			s.o.pattern_tilt[1] = -1.0 * DEG;
		}
		case_open(&rc, &s);
		memcpy(rc.pts, rc.glob, sizeof rc.pts[0] * (size_t)rc.n);
		ck_assert_int_eq(catacal_detect_refine(&rc.img, &rc.pat, NULL, WS, rc.r, rc.pts, rc.n, cov,
		                                       how),
		                 CATACAL_OK);
		before = rms_truth(&rc, rc.glob, &m0);
		after = rms_truth(&rc, rc.pts, &m1);
		for (k = 0; k < rc.n; k++) {
			ck_assert_int_eq(rc.pts[k].line, rc.glob[k].line);
			ck_assert_int_eq(rc.pts[k].circle, rc.glob[k].circle);
			ck_assert(hypot(rc.pts[k].px[0] - rc.glob[k].px[0],
			                rc.pts[k].px[1] - rc.glob[k].px[1]) < 1.0);
			ck_assert(cov[3 * k] > 0.0 && cov[3 * k + 2] > 0.0 &&
			          cov[3 * k] * cov[3 * k + 2] > cov[3 * k + 1] * cov[3 * k + 1]);
			ck_assert(how[k] >= 0 && how[k] <= 3);
			both += how[k] == 3;
		}
		printf("refine %s: %d points (%d against the truth), rms %.4f -> %.4f px per "
		       "coordinate, %d refined in both coordinates\n",
		       name[c], rc.n, m0, before, after, both);
		ck_assert_int_ge(m0, rc.n * 3 / 4);
		ck_assert_msg(after < before, "%s: rms %.4f -> %.4f px", name[c], before, after);
		ck_assert_int_ge(2 * both, rc.n);
		/* again, from the refined points: the same (each starts from the global curves) */
		memcpy(again, rc.pts, sizeof again[0] * (size_t)rc.n);
		ck_assert_int_eq(catacal_detect_refine(&rc.img, &rc.pat, NULL, WS, rc.r, again, rc.n, NULL,
		                                       NULL),
		                 CATACAL_OK);
		for (k = 0; k < rc.n; k++)
			ck_assert(again[k].px[0] == rc.pts[k].px[0] && again[k].px[1] == rc.pts[k].px[1]);
		case_close(&rc);
	}
}
END_TEST

/*
 * The ink around one crossing painted over with the paper's level (an occluder the size of
 * the crossing's window): that crossing keeps its global position exactly and is flagged
 * as not refined.
 */
START_TEST(t_refine_unseen_keeps_global)
{
	struct dscene s;
	struct refine_case rc;
	int how[CATACAL_DETECT_MAX_POINTS], k, x, y, cx, cy, half = 40;

	dscene_default(&s);
	s.o.mirror_tilt = 0.5 * DEG;
	case_open(&rc, &s);
	ck_assert_int_gt(rc.n, 20);
	k = rc.n / 2;
	cx = (int)rc.glob[k].px[0];
	cy = (int)rc.glob[k].px[1];
	for (y = cy - half; y <= cy + half; y++)
		for (x = cx - half; x <= cx + half; x++)
			if (x >= 0 && y >= 0 && x < rc.img.width && y < rc.img.height)
				rc.img.data[(size_t)y * (size_t)rc.img.stride + (size_t)x] =
				    (uint8_t)rc.r->bright_level;
	memcpy(rc.pts, rc.glob, sizeof rc.pts[0] * (size_t)rc.n);
	ck_assert_int_eq(catacal_detect_refine(&rc.img, &rc.pat, NULL, WS, rc.r, rc.pts, rc.n, NULL, how),
	                 CATACAL_OK);
	ck_assert_int_eq(how[k], 0);
	ck_assert(rc.pts[k].px[0] == rc.glob[k].px[0] && rc.pts[k].px[1] == rc.glob[k].px[1]);
	case_close(&rc);
}
END_TEST

START_TEST(t_refine_args)
{
	struct dscene s;
	struct refine_case rc;
	struct catacal_detect_result *bad = malloc(sizeof *bad);
	struct catacal_point one;

	ck_assert_ptr_nonnull(bad);
	dscene_default(&s);
	case_open(&rc, &s);
	ck_assert_int_eq(catacal_detect_refine(NULL, &rc.pat, NULL, WS, rc.r, rc.pts, rc.n, NULL, NULL),
	                 CATACAL_E_INVAL);
	ck_assert_int_eq(catacal_detect_refine(&rc.img, NULL, NULL, WS, rc.r, rc.pts, rc.n, NULL, NULL),
	                 CATACAL_E_INVAL);
	ck_assert_int_eq(catacal_detect_refine(&rc.img, &rc.pat, NULL, WS, NULL, rc.pts, rc.n, NULL, NULL),
	                 CATACAL_E_INVAL);
	ck_assert_int_eq(catacal_detect_refine(&rc.img, &rc.pat, NULL, WS, rc.r, NULL, 3, NULL, NULL),
	                 CATACAL_E_INVAL);
	ck_assert_int_eq(catacal_detect_refine(&rc.img, &rc.pat, NULL, WS, rc.r, rc.pts, -1, NULL, NULL),
	                 CATACAL_E_INVAL);
	ck_assert_int_eq(catacal_detect_refine(&rc.img, &rc.pat, NULL, WS, rc.r, rc.pts, 0, NULL, NULL),
	                 CATACAL_OK);
	ck_assert_int_eq(catacal_detect_refine(&rc.img, &rc.pat, NULL, rc.ws, 1000, rc.r, rc.pts,
	                                       rc.n, NULL, NULL),
	                 CATACAL_E_DETECT_WORKSPACE);
	/* a failed detection */
	*bad = *rc.r;
	bad->status = CATACAL_E_DETECT_MATCH;
	ck_assert_int_eq(catacal_detect_refine(&rc.img, &rc.pat, NULL, WS, bad, rc.pts, rc.n, NULL, NULL),
	                 CATACAL_E_INVAL);
	/* a label the detection does not have */
	one = rc.pts[0];
	one.line = rc.pat.vertical_lines + 5;
	ck_assert_int_eq(catacal_detect_refine(&rc.img, &rc.pat, NULL, WS, rc.r, &one, 1, NULL, NULL),
	                 CATACAL_E_RANGE);
	free(bad);
	case_close(&rc);
}
END_TEST

Suite *catacal_suite_refine(void);

Suite *catacal_suite_refine(void)
{
	Suite *s = suite_create("refine");
	TCase *tc = tcase_create("refine");

	tcase_set_timeout(tc, 120);
	tcase_add_test(tc, t_refine_args);
	tcase_add_test(tc, t_refine_bent_images);
	tcase_add_test(tc, t_refine_unseen_keeps_global);
	suite_add_tcase(s, tc);
	return s;
}
