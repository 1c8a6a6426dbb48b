/*
 * Planar board corners: the `*.corners` file (round trips, a table of malformed files,
 * the writer's refusals).
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "catacal/corners.h"
#include "catacal/rng.h"
#include "testutil.h"

/* A random valid set: @p nviews views of a cols x rows board, some views empty, some
 * corners with a sigma. */
static void random_set(struct catacal_corner_set *s, struct catacal_rng *r, int nviews)
{
	int v, k;

	memset(s, 0, sizeof *s);
	s->cols = 2 + (int)catacal_rng_below(r, 12);
	s->rows = 2 + (int)catacal_rng_below(r, 12);
	s->square_mm = catacal_rng_range(r, 1e-3, 200);
	s->width = 1 + (int)catacal_rng_below(r, 4000);
	s->height = 1 + (int)catacal_rng_below(r, 4000);
	s->nviews = nviews;
	s->views = nviews ? calloc((size_t)nviews, sizeof *s->views) : NULL;
	ck_assert(nviews == 0 || s->views);
	for (v = 0; v < nviews; v++) {
		struct catacal_corner_view *w = &s->views[v];
		int m = v % 4 == 3 ? 0 : 1 + (int)catacal_rng_below(r, (uint32_t)(s->cols * s->rows));

		snprintf(w->image, sizeof w->image, "dir with blanks/img=%d.jpg", v);
		w->n = m;
		w->corners = m ? calloc((size_t)m, sizeof *w->corners) : NULL;
		for (k = 0; k < m; k++) {
			/* distinct indices: a prefix of the board in an order shuffled by k */
			int idx = (k * 7) % (s->cols * s->rows);

			w->corners[k].i = idx % s->cols;
			w->corners[k].j = idx / s->cols;
			w->corners[k].u = catacal_rng_range(r, -0.5, s->width - 0.5);
			w->corners[k].v = catacal_rng_range(r, -0.5, s->height - 0.5);
			w->corners[k].sigma = k % 3 ? 0.0 : catacal_rng_uniform(r);
		}
		/* k * 7 mod n repeats when 7 divides n: keep only the distinct prefix */
		if ((s->cols * s->rows) % 7 == 0 && m > (s->cols * s->rows) / 7)
			w->n = (s->cols * s->rows) / 7;
	}
}

static void assert_same(const struct catacal_corner_set *a, const struct catacal_corner_set *b)
{
	int v, k;

	ck_assert_int_eq(a->cols, b->cols);
	ck_assert_int_eq(a->rows, b->rows);
	ck_assert(a->square_mm == b->square_mm);
	ck_assert_int_eq(a->width, b->width);
	ck_assert_int_eq(a->height, b->height);
	ck_assert_int_eq(a->nviews, b->nviews);
	for (v = 0; v < a->nviews; v++) {
		ck_assert_str_eq(a->views[v].image, b->views[v].image);
		ck_assert_int_eq(a->views[v].n, b->views[v].n);
		for (k = 0; k < a->views[v].n; k++) {
			const struct catacal_corner *p = &a->views[v].corners[k], *q = &b->views[v].corners[k];

			ck_assert_int_eq(p->i, q->i);
			ck_assert_int_eq(p->j, q->j);
			ck_assert(p->u == q->u && p->v == q->v && p->sigma == q->sigma);
		}
	}
}

START_TEST(t_corners_round_trip)
{
	struct catacal_corner_set s, t;
	struct catacal_diag d;
	struct catacal_rng r;
	const char *path = tu_tmp("rt.corners");
	int n;

	catacal_rng_seed(&r, 17);
	for (n = 0; n < 60; n++) {
		random_set(&s, &r, n % 9);
		ck_assert_msg(catacal_corners_check(&s, &d) == CATACAL_OK, "%s", d.msg);
		ck_assert_msg(catacal_corners_write(path, &s, &d) == CATACAL_OK, "%s", d.msg);
		ck_assert_msg(catacal_corners_read(path, &t, &d) == CATACAL_OK, "%s", d.msg);
		ck_assert_str_eq(d.msg, "");
		assert_same(&s, &t); /* exact: 17 significant digits */
		catacal_corners_free(&t);
		ck_assert(t.views == NULL && t.nviews == 0);
		catacal_corners_free(&s);
	}
	catacal_corners_free(NULL);
}
END_TEST

START_TEST(t_corners_parse)
{
	static const char text[] = "# a hand-written file\n"
	                           "catacal_corners = 1\n"
	                           "image_width = 640   # keys in any order\n"
	                           "image_height = 480\n"
	                           "board_rows = 3\n"
	                           "board_cols = 2\n"
	                           "square_mm = 30\n"
	                           "views = 2\n"
	                           "view =   a b.jpg  \n"
	                           "corners = 2\n"
	                           "corner = 1 2 -0.5 479.5 0.25\n"
	                           "corner = 0 0 10 20\n"
	                           "\n"
	                           "view = c.png\n"
	                           "corners = 0\n";
	struct catacal_corner_set s;
	struct catacal_diag d;

	ck_assert_msg(catacal_corners_parse(text, "h.corners", &s, &d) == CATACAL_OK, "%s", d.msg);
	ck_assert_int_eq(s.cols, 2);
	ck_assert_int_eq(s.rows, 3);
	ck_assert_double_eq(s.square_mm, 30.0);
	ck_assert_int_eq(s.nviews, 2);
	ck_assert_str_eq(s.views[0].image, "a b.jpg");
	ck_assert_int_eq(s.views[0].n, 2);
	ck_assert_int_eq(s.views[0].corners[0].i, 1);
	ck_assert_int_eq(s.views[0].corners[0].j, 2);
	ck_assert_double_eq(s.views[0].corners[0].u, -0.5);
	ck_assert_double_eq(s.views[0].corners[0].v, 479.5);
	ck_assert_double_eq(s.views[0].corners[0].sigma, 0.25);
	ck_assert_double_eq(s.views[0].corners[1].sigma, 0.0);
	ck_assert_str_eq(s.views[1].image, "c.png");
	ck_assert_int_eq(s.views[1].n, 0);
	ck_assert_ptr_null(s.views[1].corners);
	catacal_corners_free(&s);
	ck_assert_int_eq(catacal_corners_read(tu_tmp("absent.corners"), &s, &d), CATACAL_E_NOENT);
	ck_assert_int_eq(catacal_corners_parse(NULL, "x", &s, &d), CATACAL_E_INVAL);
}
END_TEST

#define HDR "catacal_corners = 1\nboard_cols = 3\nboard_rows = 2\nsquare_mm = 30\n" \
            "image_width = 100\nimage_height = 50\n"

static const struct {
	const char *what, *text;
	int code;
	const char *needle;
} bad[] = {
	{"empty", "", CATACAL_E_VERSION, "no 'catacal_corners"},
	{"no version first", "board_cols = 3\n", CATACAL_E_VERSION, ":1: the first key"},
	{"newer version", "catacal_corners = 2\n", CATACAL_E_VERSION, "newer"},
	{"version twice", "catacal_corners = 1\ncatacal_corners = 1\n", CATACAL_E_KEY, ":2:"},
	{"no equals", HDR "views 0\n", CATACAL_E_PARSE, ":7: expected 'key = value'"},
	{"unknown key", HDR "views = 0\nboard = 3\n", CATACAL_E_KEY, ":8: unknown key 'board'"},
	{"key twice", HDR "board_cols = 4\n", CATACAL_E_KEY, ":7: 'board_cols' given twice"},
	{"cols 1", "catacal_corners = 1\nboard_cols = 1\n", CATACAL_E_RANGE, ":2: board_cols"},
	{"rows 65", "catacal_corners = 1\nboard_rows = 65\n", CATACAL_E_RANGE, "2 .. 64"},
	{"square 0", "catacal_corners = 1\nsquare_mm = 0\n", CATACAL_E_RANGE, "must be > 0"},
	{"square nan", "catacal_corners = 1\nsquare_mm = nan\n", CATACAL_E_PARSE, "finite"},
	{"width 0", "catacal_corners = 1\nimage_width = 0\n", CATACAL_E_RANGE, "image_width"},
	{"views -1", HDR "views = -1\n", CATACAL_E_RANGE, "views"},
	{"missing key", "catacal_corners = 1\nviews = 0\n", CATACAL_E_KEY, "missing key"},
	{"view before views", HDR "view = a\n", CATACAL_E_KEY, "'views' must come before"},
	{"header after view", HDR "views = 1\nview = a\ncorners = 0\nsquare_mm = 3\n",
	 CATACAL_E_KEY, ":10: 'square_mm' given twice"},
	{"views twice late", HDR "views = 1\nview = a\ncorners = 0\nviews = 2\n", CATACAL_E_KEY,
	 "given twice"},
	{"too many views", HDR "views = 1\nview = a\ncorners = 0\nview = b\ncorners = 0\n",
	 CATACAL_E_RANGE, ":10: more views than views = 1"},
	{"too few views", HDR "views = 2\nview = a\ncorners = 0\n", CATACAL_E_TRUNCATED,
	 "1 views, 'views' says 2"},
	{"empty name", HDR "views = 1\nview =\ncorners = 0\n", CATACAL_E_PARSE, "is empty"},
	{"name is a comment", HDR "views = 1\nview = #x\ncorners = 0\n", CATACAL_E_PARSE,
	 "is empty"},
	{"name with a tab", HDR "views = 1\nview = a\tb\ncorners = 0\n", CATACAL_E_PARSE,
	 "control character"},
	{"view without corners line", HDR "views = 2\nview = a\nview = b\ncorners = 0\n",
	 CATACAL_E_KEY, ":9: view 'a' has no 'corners ='"},
	{"last view without corners line", HDR "views = 1\nview = a\n", CATACAL_E_TRUNCATED,
	 "no 'corners ='"},
	{"corners twice", HDR "views = 1\nview = a\ncorners = 0\ncorners = 0\n", CATACAL_E_KEY,
	 ":10: 'corners' must follow"},
	{"corners too many", HDR "views = 1\nview = a\ncorners = 7\n", CATACAL_E_RANGE,
	 "0 .. 6"},
	{"corner before corners", HDR "views = 1\nview = a\ncorner = 0 0 1 1\n", CATACAL_E_KEY,
	 ":9: 'corner' before"},
	{"corner without view", HDR "views = 1\ncorner = 0 0 1 1\n", CATACAL_E_KEY,
	 ":8: 'corner' before"},
	{"more corners than announced",
	 HDR "views = 1\nview = a\ncorners = 1\ncorner = 0 0 1 1\ncorner = 1 0 1 1\n",
	 CATACAL_E_RANGE, ":11: view 'a' has more corners than corners = 1"},
	{"fewer corners than announced",
	 HDR "views = 2\nview = a\ncorners = 2\ncorner = 0 0 1 1\nview = b\ncorners = 0\n",
	 CATACAL_E_TRUNCATED, ":11: view 'a' has 1 corners, 'corners' says 2"},
	{"fewer corners at the end", HDR "views = 1\nview = a\ncorners = 2\ncorner = 0 0 1 1\n",
	 CATACAL_E_TRUNCATED, "has 1 corners"},
	{"corner 3 numbers", HDR "views = 1\nview = a\ncorners = 1\ncorner = 0 0 1\n",
	 CATACAL_E_PARSE, ":10: expected 'corner = i j u v [sigma]'"},
	{"corner 6 numbers", HDR "views = 1\nview = a\ncorners = 1\ncorner = 0 0 1 1 1 1\n",
	 CATACAL_E_PARSE, "expected 'corner"},
	{"corner float index", HDR "views = 1\nview = a\ncorners = 1\ncorner = 0.5 0 1 1\n",
	 CATACAL_E_PARSE, "expected 'corner"},
	{"corner huge index",
	 HDR "views = 1\nview = a\ncorners = 1\ncorner = 99999999999 0 1 1\n", CATACAL_E_PARSE,
	 "expected 'corner"},
	{"corner nan", HDR "views = 1\nview = a\ncorners = 1\ncorner = 0 0 nan 1\n",
	 CATACAL_E_PARSE, "finite"},
	{"corner junk", HDR "views = 1\nview = a\ncorners = 1\ncorner = 0 0 1 1x\n",
	 CATACAL_E_PARSE, "expected 'corner"},
	{"corner index outside", HDR "views = 1\nview = a\ncorners = 1\ncorner = 3 0 1 1\n",
	 CATACAL_E_RANGE, ":10: corner (3, 0) is outside the 3x2 board"},
	{"corner negative index", HDR "views = 1\nview = a\ncorners = 1\ncorner = 0 -1 1 1\n",
	 CATACAL_E_RANGE, "outside the 3x2 board"},
	{"corner twice", HDR "views = 1\nview = a\ncorners = 2\ncorner = 1 1 1 1\ncorner = 1 1 2 2\n",
	 CATACAL_E_RANGE, ":11: corner (1, 1) given twice in view 'a'"},
	{"corner outside the image", HDR "views = 1\nview = a\ncorners = 1\ncorner = 0 0 99.6 1\n",
	 CATACAL_E_RANGE, "outside the declared 100x50 image"},
	{"corner above the image", HDR "views = 1\nview = a\ncorners = 1\ncorner = 0 0 1 -0.6\n",
	 CATACAL_E_RANGE, "outside the declared"},
	{"negative sigma", HDR "views = 1\nview = a\ncorners = 1\ncorner = 0 0 1 1 -1\n",
	 CATACAL_E_RANGE, "sigma"},
};

START_TEST(t_corners_malformed)
{
	size_t i;

	for (i = 0; i < sizeof bad / sizeof bad[0]; i++) {
		struct catacal_corner_set s;
		struct catacal_diag d;
		int rc = catacal_corners_parse(bad[i].text, "t.corners", &s, &d);

		ck_assert_msg(rc == bad[i].code, "%s: got %d (%s)", bad[i].what, rc, d.msg);
		ck_assert_msg(strstr(d.msg, "t.corners") && strstr(d.msg, bad[i].needle),
		              "%s: message '%s' lacks '%s'", bad[i].what, d.msg, bad[i].needle);
		ck_assert_msg(s.views == NULL && s.nviews == 0, "%s: output not left empty",
		              bad[i].what);
	}
}
END_TEST

START_TEST(t_corners_refused)
{
	struct catacal_corner c[2] = {{0, 0, 1.0, 1.0, 0.0}, {1, 0, 2.0, 2.0, 0.0}};
	struct catacal_corner_view w;
	struct catacal_corner_set s = {3, 2, 30.0, 100, 50, 1, &w};
	struct catacal_diag d;
	const char *path = tu_tmp("refused.corners");
	char *old;

	memset(&w, 0, sizeof w);
	strcpy(w.image, "a.jpg");
	w.n = 2;
	w.corners = c;
	ck_assert_int_eq(catacal_corners_write(path, &s, &d), CATACAL_OK);
	old = tu_read_file(path, NULL);
	ck_assert_ptr_nonnull(old);
#define REFUSED(change, undo, needle)                                                     \
	do {                                                                                   \
		char *now;                                                                         \
		change;                                                                            \
		ck_assert_int_eq(catacal_corners_check(&s, &d), CATACAL_E_CORNERS_SET);            \
		ck_assert_int_eq(catacal_corners_write(path, &s, &d), CATACAL_E_CORNERS_SET);      \
		ck_assert_msg(strstr(d.msg, "nothing written") && strstr(d.msg, needle),           \
		              "'%s' lacks '%s'", d.msg, needle);                                   \
		now = tu_read_file(path, NULL);                                                    \
		ck_assert_str_eq(now, old);                                                        \
		free(now);                                                                         \
		undo;                                                                              \
	} while (0)
	REFUSED(s.cols = 1, s.cols = 3, "board 1x2");
	REFUSED(s.rows = 65, s.rows = 2, "board 3x65");
	REFUSED(s.square_mm = NAN, s.square_mm = 30, "square_mm");
	REFUSED(s.square_mm = -1, s.square_mm = 30, "square_mm");
	REFUSED(s.width = 0, s.width = 100, "image 0x50");
	REFUSED(s.nviews = -1, s.nviews = 1, "-1 views");
	REFUSED(w.image[0] = '\0', w.image[0] = 'a', "is empty");
	REFUSED(w.image[1] = '#', w.image[1] = '.', "'#'");
	REFUSED(w.image[1] = '\n', w.image[1] = '.', "control");
	REFUSED(w.image[0] = ' ', w.image[0] = 'a', "blank");
	REFUSED(memset(w.image, 'x', sizeof w.image), strcpy(w.image, "a.jpg"), "too long");
	REFUSED(w.n = 7, w.n = 2, "7 corners");
	REFUSED(c[1].i = 3, c[1].i = 1, "(3, 0) outside");
	REFUSED(c[1].i = 0, c[1].i = 1, "(0, 0) given twice");
	REFUSED(c[1].u = 99.6, c[1].u = 2, "outside the 100x50");
	REFUSED(c[1].v = INFINITY, c[1].v = 2, "not finite");
	REFUSED(c[1].sigma = -0.1, c[1].sigma = 0, "sigma");
#undef REFUSED
	ck_assert_int_eq(catacal_corners_check(&s, &d), CATACAL_OK);
	ck_assert_int_eq(catacal_corners_check(NULL, &d), CATACAL_E_INVAL);
	ck_assert_int_eq(catacal_corners_write(NULL, &s, &d), CATACAL_E_INVAL);
	free(old);
}
END_TEST

Suite *catacal_suite_corners(void);
Suite *catacal_suite_corners(void)
{
	Suite *s = suite_create("corners");
	TCase *tc = tu_tcase("file", 30);

	tcase_add_test(tc, t_corners_round_trip);
	tcase_add_test(tc, t_corners_parse);
	tcase_add_test(tc, t_corners_malformed);
	tcase_add_test(tc, t_corners_refused);
	suite_add_tcase(s, tc);
	return s;
}
