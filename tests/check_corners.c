/*
 * Planar board corners: the `*.corners` file (round trips, a table of malformed files,
 * the writer's refusals).
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "catacal/corners.h"
#include "catacal/image.h"
#include "catacal/render.h"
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


/*
 * A synthetic board for the finder: a checkerboard of (cols + 1) x (rows + 1) squares of
 * `sq` px with a white margin, through a homography (rotation, shear, perspective) and a
 * strong radial distortion about the image centre, 4 x 4 samples per pixel. Pixel p sees
 * board point H^-1 (c + (p - c)(1 + kr |p - c|^2)); a corner's pixel inverts that.
 */
struct synth {
	int cols, rows, w, h;
	double hinv[9], hm[9], kr, sq;
};

static void synth_board(const struct synth *s, double u, double v, double *bx, double *by)
{
	double dx = u - 0.5 * s->w, dy = v - 0.5 * s->h, f = 1.0 + s->kr * (dx * dx + dy * dy);
	double qx = 0.5 * s->w + dx * f, qy = 0.5 * s->h + dy * f;
	double z = s->hinv[6] * qx + s->hinv[7] * qy + s->hinv[8];

	*bx = (s->hinv[0] * qx + s->hinv[1] * qy + s->hinv[2]) / z;
	*by = (s->hinv[3] * qx + s->hinv[4] * qy + s->hinv[5]) / z;
}

static void synth_corner(const struct synth *s, int i, int j, double *u, double *v)
{
	double bx = (i + 1) * s->sq, by = (j + 1) * s->sq; /* the first corner after a square */
	double z = s->hm[6] * bx + s->hm[7] * by + s->hm[8];
	double qx = (s->hm[0] * bx + s->hm[1] * by + s->hm[2]) / z - 0.5 * s->w;
	double qy = (s->hm[3] * bx + s->hm[4] * by + s->hm[5]) / z - 0.5 * s->h;
	double q = hypot(qx, qy), r = q;
	int it;

	for (it = 0; it < 50; it++) /* r (1 + kr r^2) = q */
		r -= (r * (1.0 + s->kr * r * r) - q) / (1.0 + 3.0 * s->kr * r * r);
	*u = 0.5 * s->w + (q > 0 ? qx * r / q : 0.0);
	*v = 0.5 * s->h + (q > 0 ? qy * r / q : 0.0);
}

static void inv3(const double a[9], double b[9])
{
	double d = a[0] * (a[4] * a[8] - a[5] * a[7]) - a[1] * (a[3] * a[8] - a[5] * a[6]) +
	           a[2] * (a[3] * a[7] - a[4] * a[6]);

	b[0] = (a[4] * a[8] - a[5] * a[7]) / d;
	b[1] = (a[2] * a[7] - a[1] * a[8]) / d;
	b[2] = (a[1] * a[5] - a[2] * a[4]) / d;
	b[3] = (a[5] * a[6] - a[3] * a[8]) / d;
	b[4] = (a[0] * a[8] - a[2] * a[6]) / d;
	b[5] = (a[2] * a[3] - a[0] * a[5]) / d;
	b[6] = (a[3] * a[7] - a[4] * a[6]) / d;
	b[7] = (a[1] * a[6] - a[0] * a[7]) / d;
	b[8] = (a[0] * a[4] - a[1] * a[3]) / d;
}

/* Draw the board: rotation `rot`, perspective `persp`, offset (ox, oy), radial kr. */
static void synth_make(struct synth *s, struct catacal_image *img, int cols, int rows, double sq,
                       double rot, double persp, double ox, double oy, double kr)
{
	double c = cos(rot), sn = sin(rot);
	int x, y, a, b;

	s->cols = cols;
	s->rows = rows;
	s->w = 640;
	s->h = 480;
	s->sq = sq;
	s->kr = kr;
	s->hm[0] = c;
	s->hm[1] = -sn + 0.15;
	s->hm[2] = ox;
	s->hm[3] = sn;
	s->hm[4] = c;
	s->hm[5] = oy;
	s->hm[6] = persp;
	s->hm[7] = 0.3 * persp;
	s->hm[8] = 1.0;
	inv3(s->hm, s->hinv);
	ck_assert_int_eq(catacal_image_alloc(img, CATACAL_PIXFMT_GREY8, s->w, s->h), CATACAL_OK);
	for (y = 0; y < s->h; y++)
		for (x = 0; x < s->w; x++) {
			double acc = 0;

			for (b = 0; b < 4; b++)
				for (a = 0; a < 4; a++) {
					double bx, by;
					int ci, cj;

					synth_board(s, x - 0.375 + 0.25 * a, y - 0.375 + 0.25 * b, &bx, &by);
					ci = (int)floor(bx / sq);
					cj = (int)floor(by / sq);
					if (bx < -0.6 * sq || by < -0.6 * sq || bx > (cols + 1.6) * sq ||
					    by > (rows + 1.6) * sq)
						acc += 60; /* the background */
					else if (ci < 0 || cj < 0 || ci > cols || cj > rows)
						acc += 215; /* the white margin */
					else
						acc += ((ci + cj) & 1) ? 215 : 35;
				}
			img->data[(size_t)y * img->stride + x] = (uint8_t)(acc / 16 + 0.5);
		}
}

START_TEST(t_corners_find_synthetic)
{
	static const struct {
		double sq, rot, persp, ox, oy, kr;
	} cases[] = {
		{30, 0.3, 0.0, 200, 120, 0.0},       /* plain, rotated */
		{26, 2.2, 4e-4, 260, 100, 1.5e-6},   /* perspective and barrel */
		{14, -0.9, -6e-4, 250, 180, 2.5e-6}, /* small squares, strong bend */
	};
	size_t c;

	for (c = 0; c < sizeof cases / sizeof cases[0]; c++) {
		struct catacal_corner_options o;
		struct catacal_corner_view view;
		struct catacal_corner_info info;
		struct catacal_image img;
		struct catacal_diag d;
		struct synth s;
		double worst = 0, sum = 0;
		int k, rc, flipi = -1, flipj = -1, tr = -1;

		synth_make(&s, &img, 6, 7, cases[c].sq, cases[c].rot, cases[c].persp, cases[c].ox,
		           cases[c].oy, cases[c].kr);
		catacal_corner_options_default(&o, 6, 7);
		rc = catacal_corners_find(&img, &o, &view, &info, &d);
		ck_assert_msg(rc == CATACAL_OK, "case %zu: %s", c, d.msg);
		ck_assert_int_eq(view.n, 42);
		for (k = 0; k < view.n; k++) {
			const struct catacal_corner *q = &view.corners[k];
			double best = 1e30, u, v;
			int i, j, bi = 0, bj = 0;

			/* the true corner it sits on */
			for (j = 0; j < 7; j++)
				for (i = 0; i < 6; i++) {
					synth_corner(&s, i, j, &u, &v);
					if (hypot(u - q->u, v - q->v) < best) {
						best = hypot(u - q->u, v - q->v);
						bi = i;
						bj = j;
					}
				}
			worst = best > worst ? best : worst;
			sum += best * best;
			/* the labels are one symmetry of the board for every corner */
			if (flipi < 0) {
				flipi = q->i != bi;
				flipj = q->j != bj;
				tr = 0;
			}
			ck_assert_msg(q->i == (flipi ? 5 - bi : bi) && q->j == (flipj ? 6 - bj : bj),
			              "case %zu: corner (%d, %d) sits on true (%d, %d)", c, q->i, q->j,
			              bi, bj);
			ck_assert_msg(q->sigma > 0.0 && q->sigma < 1.0, "case %zu: sigma %g", c, q->sigma);
		}
		(void)tr;
		ck_assert_msg(worst < 0.15, "case %zu: worst corner %.3f px off (rms %.3f)", c, worst,
		              sqrt(sum / view.n));
		free(view.corners);
		/* the wrong board: smaller (the grid is larger), larger (only part is found) */
		catacal_corner_options_default(&o, 5, 7);
		ck_assert_int_eq(catacal_corners_find(&img, &o, &view, &info, &d), CATACAL_E_CORNERS_SIZE);
		ck_assert_msg(strstr(d.msg, "more than the 5x7 board"), "%s", d.msg);
		ck_assert_int_eq(view.n, 0);
		catacal_corner_options_default(&o, 7, 8);
		ck_assert_int_eq(catacal_corners_find(&img, &o, &view, &info, &d),
		                 CATACAL_E_CORNERS_PARTIAL);
		ck_assert_msg(strstr(d.msg, "only part of the board"), "%s", d.msg);
		catacal_image_free(&img);
	}
}
END_TEST

START_TEST(t_corners_find_refused)
{
	struct catacal_corner_options o;
	struct catacal_corner_view view;
	struct catacal_image img;
	struct catacal_diag d;
	int x, y;

	ck_assert_int_eq(catacal_image_alloc(&img, CATACAL_PIXFMT_GREY8, 200, 100), CATACAL_OK);
	for (y = 0; y < 100; y++) /* a smooth ramp and one step: no saddle anywhere */
		for (x = 0; x < 200; x++)
			img.data[y * img.stride + x] = (uint8_t)(x < 120 ? x : 250);
	catacal_corner_options_default(&o, 6, 7);
	ck_assert_int_eq(catacal_corners_find(&img, &o, &view, NULL, &d), CATACAL_E_CORNERS_NONE);
	ck_assert_msg(strstr(d.msg, "no checkerboard"), "%s", d.msg);
	ck_assert_int_eq(view.n, 0);
	ck_assert_ptr_null(view.corners);
	o.cols = 1;
	ck_assert_int_eq(catacal_corners_find(&img, &o, &view, NULL, &d), CATACAL_E_CORNERS_OPTIONS);
	catacal_corner_options_default(&o, 6, 7);
	o.blur_px = NAN;
	ck_assert_int_eq(catacal_corners_find(&img, &o, &view, NULL, &d), CATACAL_E_CORNERS_OPTIONS);
	catacal_corner_options_default(&o, 6, 7);
	o.min_contrast = 0;
	ck_assert_int_eq(catacal_corners_find(&img, &o, &view, NULL, &d), CATACAL_E_CORNERS_OPTIONS);
	ck_assert_int_eq(catacal_corners_find(NULL, &o, &view, NULL, &d), CATACAL_E_INVAL);
	img.width = 0;
	catacal_corner_options_default(&o, 6, 7);
	ck_assert_int_ne(catacal_corners_find(&img, &o, &view, NULL, &d), CATACAL_OK);
	img.width = 200;
	catacal_image_free(&img);
}
END_TEST

START_TEST(t_corners_tool)
{
	struct catacal_corner_set set;
	struct catacal_image img;
	struct catacal_diag d;
	struct synth s;
	const char *a = tu_tmp("a.pgm"), *b = tu_tmp("b.pgm"), *out = tu_tmp("t.corners");
	char *text;
	int rc;

	synth_make(&s, &img, 6, 7, 26, 2.2, 4e-4, 260, 100, 1.5e-6);
	ck_assert_int_eq(catacal_pnm_write(a, &img, &d), CATACAL_OK);
	memset(img.data, 128, (size_t)img.stride * (size_t)img.height); /* no board */
	ck_assert_int_eq(catacal_pnm_write(b, &img, &d), CATACAL_OK);
	catacal_image_free(&img);
	rc = tu_run(&text, "'%s'/bin/catacal-corners --board 6x7 --square 30 '%s' '%s' -o '%s'",
	            BUILD_DIR, a, b, out);
	ck_assert_msg(rc == 0 && strstr(text, "a.pgm: 42 corners") &&
	                      strstr(text, "b.pgm: not found: corners: no checkerboard") &&
	                      strstr(text, "found in 1 of 2 images"),
	              "exit %d: %s", rc, text);
	free(text);
	ck_assert_msg(catacal_corners_read(out, &set, &d) == CATACAL_OK, "%s", d.msg);
	ck_assert_int_eq(set.nviews, 2);
	ck_assert_int_eq(set.views[0].n, 42);
	ck_assert_int_eq(set.views[1].n, 0);
	ck_assert_int_eq(set.width, 640);
	ck_assert_double_eq(set.square_mm, 30.0);
	catacal_corners_free(&set);
	/* nothing found anywhere: 4, the file still written */
	rc = tu_run(&text, "'%s'/bin/catacal-corners --board 6x7 --square 30 '%s' -o '%s'",
	            BUILD_DIR, b, out);
	ck_assert_msg(rc == 4, "exit %d: %s", rc, text);
	free(text);
	/* JSON: one document on stdout, no text; not found: ok false, status 4, each image */
	rc = tu_run(&text, "{ '%s'/bin/catacal-corners --board 6x7 --square 30 -j - '%s' '%s' "
	            "2>/dev/null; }", BUILD_DIR, a, b);
	ck_assert_msg(rc == 0 && text[0] == '{' && strstr(text, "\"catacal_corners\": 1,") &&
	                      strstr(text, "\"ok\": true") && strstr(text, "\"found\": 1,") &&
	                      strstr(text, "\"found\": false, \"code\": -281") &&
	                      strcmp(text + strlen(text) - 2, "}\n") == 0,
	              "exit %d: %s", rc, text);
	free(text);
	rc = tu_run(&text, "{ '%s'/bin/catacal-corners --board 6x7 --square 30 -j - '%s' "
	            "2>/dev/null; }", BUILD_DIR, b);
	ck_assert_msg(rc == 4 && strstr(text, "\"ok\": false") && strstr(text, "\"exit_status\": 4"),
	              "exit %d: %s", rc, text);
	free(text);
	rc = tu_run(&text, "{ '%s'/bin/catacal-corners --board 6x7 --square 30 -j - '%s' "
	            "2>/dev/null; }", BUILD_DIR, tu_tmp("absent.png"));
	ck_assert_msg(rc == 3 && strstr(text, "\"ok\": false") && strstr(text, "\"exit_status\": 3") &&
	                      strstr(text, "\"stage\": \"input\""),
	              "exit %d: %s", rc, text);
	free(text);
	/* usage and input errors */
	rc = tu_run(&text, "'%s'/bin/catacal-corners --square 30 '%s'", BUILD_DIR, a);
	ck_assert_msg(rc == 2 && strstr(text, "--board and --square are required"), "%d %s", rc, text);
	free(text);
	rc = tu_run(&text, "'%s'/bin/catacal-corners --board 1x7 --square 30 '%s'", BUILD_DIR, a);
	ck_assert_msg(rc == 2 && strstr(text, "2 .. 64"), "%d %s", rc, text);
	free(text);
	rc = tu_run(&text, "'%s'/bin/catacal-corners --board 6x7 --square -3 '%s'", BUILD_DIR, a);
	ck_assert_msg(rc == 2 && strstr(text, "must be > 0"), "%d %s", rc, text);
	free(text);
	rc = tu_run(&text, "'%s'/bin/catacal-corners --board 6x7 --square 30 '%s'", BUILD_DIR,
	            tu_tmp("absent.png"));
	ck_assert_msg(rc == 3, "%d %s", rc, text);
	free(text);
	rc = tu_run(&text, "'%s'/bin/catacal-corners --board 6x7 --square 30 --blur 50 '%s'",
	            BUILD_DIR, a);
	ck_assert_msg(rc == 2 && strstr(text, "--blur"), "%d %s", rc, text);
	free(text);
}
END_TEST

/* A board rendered in the mirror (catacal_render_board()): its truth is the model's
 * projection of each corner, and the finder finds it near the truth. */
START_TEST(t_corners_render_board)
{
	struct catacal_render_options ro;
	struct catacal_render_board b;
	struct catacal_corner_view truth, view;
	struct catacal_corner_options o;
	struct catacal_image img;
	struct catacal_model m;
	struct catacal_diag d;
	double worst = 0, z2 = 0.0;
	int k, rc;

	catacal_model_default(&m);
	m.u0 = 320.3;
	m.v0 = 241.1;
	m.alpha = 391.44;
	m.dx = m.dy = m.dz = 0.0;
	catacal_render_options_default(&ro);
	ro.supersample = 3;
	catacal_render_board_default(&b, 6, 7, 30.0);
	b.centre[2] = -120;
	b.roll = 0.35;
	b.tilt[0] = 0.3;
	rc = catacal_render_board(&m, &b, &ro, &img, &truth, &d);
	ck_assert_msg(rc == CATACAL_OK, "%s", d.msg);
	ck_assert_int_eq(truth.n, 42);
	for (k = 0; k < truth.n; k++) {
		double pw[3], px[2];

		ck_assert_int_eq(catacal_render_board_point(&m, &b, truth.corners[k].i * 30.0,
		                                            truth.corners[k].j * 30.0, pw),
		                 CATACAL_OK);
		ck_assert_int_eq(catacal_model_project(&m, pw, px), CATACAL_OK);
		ck_assert(fabs(px[0] - truth.corners[k].u) < 1e-9 && fabs(px[1] - truth.corners[k].v) < 1e-9);
	}
	catacal_corner_options_default(&o, 6, 7);
	rc = catacal_corners_find(&img, &o, &view, NULL, &d);
	ck_assert_msg(rc == CATACAL_OK, "%s", d.msg);
	ck_assert_int_eq(view.n, 42);
	for (k = 0; k < view.n; k++) {
		double best = 1e30, s = view.corners[k].sigma;
		int t;

		for (t = 0; t < truth.n; t++) {
			double e = hypot(view.corners[k].u - truth.corners[t].u,
			                 view.corners[k].v - truth.corners[t].v);

			best = e < best ? e : best;
		}
		worst = best > worst ? best : worst;
		ck_assert(s > 0.0);
		z2 += best * best / (2.0 * s * s);
	}
	ck_assert_msg(worst < 0.3, "worst corner %.3f px from the truth", worst);
	/* the sigma is a standard deviation in the mean over many poses (calibrated on other
	 * renders, docs/RESULTS.md: 0.8 - 1.1); one board's 42 corners scatter about that
	 * (this pose: 0.44), so only a sigma off by more than about 2x fails here */
	z2 /= view.n;
	fprintf(stderr, "render board: mean (error / sigma)^2 per coordinate %.3f\n", z2);
	ck_assert_msg(z2 > 0.2 && z2 < 2.5, "mean (error / sigma)^2 %.3f", z2);
	free(view.corners);
	free(truth.corners);
	catacal_image_free(&img);
	/* the truth alone; refusals */
	ck_assert_int_eq(catacal_render_board(&m, &b, &ro, NULL, &truth, &d), CATACAL_OK);
	ck_assert_int_eq(truth.n, 42);
	free(truth.corners);
	b.cols = 1;
	ck_assert_int_eq(catacal_render_board(&m, &b, &ro, &img, &truth, &d), CATACAL_E_RENDER);
	ck_assert_msg(strstr(d.msg, "board out of range"), "%s", d.msg);
	b.cols = 6;
	b.tilt[1] = 2.0;
	ck_assert_int_eq(catacal_render_board(&m, &b, &ro, &img, &truth, &d), CATACAL_E_RENDER);
	b.tilt[1] = 0.0;
	b.centre[0] = b.centre[1] = b.centre[2] = 0.0; /* at F */
	ck_assert_int_eq(catacal_render_board(&m, &b, &ro, &img, &truth, &d), CATACAL_E_RENDER_SCENE);
	b.centre[0] = 100.0;
	b.centre[2] = 3000.0; /* far above the mirror: no corner is seen */
	ck_assert_int_eq(catacal_render_board(&m, &b, &ro, NULL, &truth, &d), CATACAL_E_RENDER_SCENE);
	ck_assert_int_eq(truth.n, 0);
	ck_assert_ptr_null(truth.corners);
	ck_assert_int_eq(catacal_render_board(&m, &b, &ro, NULL, NULL, &d), CATACAL_E_INVAL);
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
	tc = tu_tcase("find", 60);
	tcase_add_test(tc, t_corners_find_synthetic);
	tcase_add_test(tc, t_corners_find_refused);
	tcase_add_test(tc, t_corners_tool);
	tcase_add_test(tc, t_corners_render_board);
	suite_add_tcase(s, tc);
	return s;
}
