/*
 * The printable pattern: layout and sheet choice, the SVG's geometry read back from the
 * file (every line at its coordinate to 1e-6 mm), the PostScript and the PDF rasterised
 * by Ghostscript at 600 dpi and measured (line centroids and the scale bar's length in
 * pixels), the PDF's cross-reference table, bad inputs, and the catacal-pattern tool.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "catacal/file.h"
#include "catacal/image.h"
#include "catacal/pattern.h"
#include "catacal/print.h"
#include "testutil.h"

#define PI 3.14159265358979323846
#define PT_PER_MM (72.0 / 25.4)
#define DPI 600.0
#define PX_PER_MM (DPI / 25.4)

/* Patterns used throughout: the paper's, and a few that exercise other sizes and pages. */
struct print_case {
	const char *what;
	double diameter, spacing, width, margin;
	int vlines, hlines, page, orientation;
	double tab;
	/* expected sheet: 0 = not checked (FIT) */
	double page_w, page_h;
};

static const struct print_case cases[] = {
	{"paper, A4", 55, 10, 1, 5, 17, 6, CATACAL_PRINT_PAGE_A4, CATACAL_PRINT_AUTO, 10, 297, 210},
	{"paper, 3 mm tab, A4 portrait", 55, 10, 1, 5, 17, 6, CATACAL_PRINT_PAGE_A4,
	 CATACAL_PRINT_AUTO, 3, 210, 297},
	{"61.3 mm, 24 x 7, letter", 61.3, 4, 0.3, 0, 24, 7, CATACAL_PRINT_PAGE_LETTER,
	 CATACAL_PRINT_AUTO, 10, 279.4, 215.9},
	{"20 mm, 3 x 1, A4 landscape", 20, 10, 2, 4, 3, 1, CATACAL_PRINT_PAGE_A4,
	 CATACAL_PRINT_LANDSCAPE, 5, 297, 210},
	{"100 mm, 36 x 9, A3", 100, 7.5, 0.8, 4, 36, 9, CATACAL_PRINT_PAGE_A3, CATACAL_PRINT_AUTO, 10,
	 420, 297},
	{"140 mm, 64 x 20, fit", 140, 12.5, 1.5, 6, 64, 20, CATACAL_PRINT_PAGE_FIT,
	 CATACAL_PRINT_AUTO, 12, 0, 0},
};

#define NCASES ((int)(sizeof cases / sizeof cases[0]))

static void case_setup(const struct print_case *c, struct catacal_pattern *p,
                       struct catacal_print_options *o)
{
	catacal_pattern_default(p);
	p->diameter_mm = c->diameter;
	p->spacing_mm = c->spacing;
	p->line_width_mm = c->width;
	p->margin_mm = c->margin;
	p->vertical_lines = c->vlines;
	p->horizontal_lines = c->hlines;
	catacal_print_options_default(o);
	o->page = c->page;
	o->orientation = c->orientation;
	o->tab_mm = c->tab;
}

/* ---- options and layout -------------------------------------------------------------- */

START_TEST(t_options)
{
	static const struct {
		const char *field;
		int page, orientation;
		double tab, margin;
	} bad[] = {
		{"page", -1, 0, 10, 10},         {"page", 4, 0, 10, 10},
		{"orientation", 0, 3, 10, 10},   {"orientation", 0, -1, 10, 10},
		{"tab_mm", 0, 0, 2.9, 10},       {"tab_mm", 0, 0, 51, 10},
		{"tab_mm", 0, 0, NAN, 10},       {"page_margin_mm", 0, 0, 10, -0.1},
		{"page_margin_mm", 0, 0, 10, 51}, {"page_margin_mm", 0, 0, 10, INFINITY},
	};
	struct catacal_print_options o;
	struct catacal_diag d;
	size_t i;

	catacal_print_options_default(&o);
	ck_assert_int_eq(o.page, CATACAL_PRINT_PAGE_A4);
	ck_assert_int_eq(o.orientation, CATACAL_PRINT_AUTO);
	ck_assert_double_eq(o.tab_mm, 10.0);
	ck_assert_double_eq(o.page_margin_mm, 10.0);
	ck_assert_int_eq(catacal_print_options_check(&o, &d), CATACAL_OK);
	ck_assert_int_eq(catacal_print_options_check(NULL, &d), CATACAL_E_INVAL);
	for (i = 0; i < sizeof bad / sizeof bad[0]; i++) {
		o.page = bad[i].page;
		o.orientation = bad[i].orientation;
		o.tab_mm = bad[i].tab;
		o.page_margin_mm = bad[i].margin;
		ck_assert_int_eq(catacal_print_options_check(&o, &d), CATACAL_E_PRINT);
		ck_assert_msg(strstr(d.msg, bad[i].field), "case %zu: '%s' lacks '%s'", i, d.msg,
		              bad[i].field);
	}
}
END_TEST

START_TEST(t_layout)
{
	struct catacal_print_layout l;
	struct catacal_print_options o;
	struct catacal_pattern p;
	struct catacal_diag d;
	int k;

	/* every case fits its sheet, the expected one, with the drawing inside the margins */
	for (k = 0; k < NCASES; k++) {
		const struct print_case *c = &cases[k];

		case_setup(c, &p, &o);
		ck_assert_msg(catacal_print_layout(&p, &o, &l, &d) == CATACAL_OK, "%s: %s", c->what,
		              d.msg);
		if (c->page_w > 0) {
			ck_assert_msg(fabs(l.page_w_mm - c->page_w) < 1e-9 &&
			                      fabs(l.page_h_mm - c->page_h) < 1e-9,
			              "%s: sheet %.1f x %.1f", c->what, l.page_w_mm, l.page_h_mm);
			ck_assert_int_eq(l.landscape, c->page_w > c->page_h);
		} else {
			ck_assert_double_eq_tol(l.page_w_mm, l.drawing_w_mm + 2 * o.page_margin_mm, 1e-9);
			ck_assert_double_eq_tol(l.page_h_mm, l.drawing_h_mm + 2 * o.page_margin_mm, 1e-9);
		}
		ck_assert_double_eq_tol(l.strip_w_mm, PI * c->diameter, 1e-12);
		ck_assert_double_eq_tol(l.cell_mm, PI * c->diameter / c->vlines, 1e-12);
		ck_assert_double_eq_tol(l.band_h_mm, (c->hlines - 1) * c->spacing + 2 * c->margin,
		                        1e-12);
		/* strip + tab, the scale bar and its label are inside the printable area */
		ck_assert(l.strip_x_mm >= o.page_margin_mm);
		ck_assert(l.strip_y_mm >= o.page_margin_mm);
		ck_assert(l.strip_x_mm + l.strip_w_mm + l.tab_mm <= l.page_w_mm - o.page_margin_mm);
		ck_assert(l.scale_y_mm > l.strip_y_mm + l.band_h_mm);
		ck_assert(l.scale_y_mm + 1.0 <= l.page_h_mm - o.page_margin_mm);
		ck_assert(l.drawing_w_mm <= l.page_w_mm - 2 * o.page_margin_mm + 1e-9);
		ck_assert(l.drawing_h_mm <= l.page_h_mm - 2 * o.page_margin_mm + 1e-9);
	}

	/* what does not fit is refused, saying what size it needed */
	catacal_pattern_default(&p);
	catacal_print_options_default(&o);
	o.orientation = CATACAL_PRINT_PORTRAIT; /* 172.8 + 10 mm + marks > 190 mm */
	ck_assert_int_eq(catacal_print_layout(&p, &o, &l, &d), CATACAL_E_PRINT_PAGE);
	ck_assert_msg(strstr(d.msg, "A4 portrait") && strstr(d.msg, "172.8"), "%s", d.msg);
	p.diameter_mm = 100; /* 314 mm: not on A4 at all, on A3 landscape */
	o.orientation = CATACAL_PRINT_AUTO;
	ck_assert_int_eq(catacal_print_layout(&p, &o, &l, &d), CATACAL_E_PRINT_PAGE);
	ck_assert_msg(strstr(d.msg, "either orientation") && strstr(d.msg, "314.2"), "%s", d.msg);
	o.page = CATACAL_PRINT_PAGE_LETTER;
	ck_assert_int_eq(catacal_print_layout(&p, &o, &l, &d), CATACAL_E_PRINT_PAGE);
	ck_assert(strstr(d.msg, "US Letter") != NULL);
	o.page = CATACAL_PRINT_PAGE_A3;
	ck_assert_int_eq(catacal_print_layout(&p, &o, &l, &d), CATACAL_OK);
	ck_assert_int_eq(l.landscape, 1);
	p.diameter_mm = 1700; /* 5341 mm: beyond what a PDF page can be */
	o.page = CATACAL_PRINT_PAGE_FIT;
	ck_assert_int_eq(catacal_print_layout(&p, &o, &l, &d), CATACAL_E_PRINT_PAGE);
	ck_assert_msg(strstr(d.msg, "5080"), "%s", d.msg);
	p.diameter_mm = 1605; /* pi d + 10 mm tab + 14 mm of marks + 20 mm margins > 5080 mm */
	ck_assert_int_eq(catacal_print_layout(&p, &o, &l, &d), CATACAL_E_PRINT_PAGE);
	p.diameter_mm = 1600;
	ck_assert_int_eq(catacal_print_layout(&p, &o, &l, &d), CATACAL_OK);
	ck_assert(l.page_w_mm <= CATACAL_PRINT_MAX_PAGE_MM);

	/* invalid patterns and arguments */
	catacal_pattern_default(&p);
	catacal_print_options_default(&o);
	p.vertical_lines = 2;
	ck_assert_int_eq(catacal_print_layout(&p, &o, &l, &d), CATACAL_E_PATTERN);
	ck_assert(strstr(d.msg, "invalid pattern") != NULL);
	p.vertical_lines = 17;
	p.line_width_mm = 10.2; /* wider than a 10.16 mm cell */
	ck_assert_int_eq(catacal_print_layout(&p, &o, &l, &d), CATACAL_E_PATTERN);
	ck_assert_int_eq(catacal_print_layout(NULL, &o, &l, &d), CATACAL_E_INVAL);
	ck_assert_int_eq(catacal_print_layout(&p, NULL, &l, &d), CATACAL_E_INVAL);
	ck_assert_int_eq(catacal_print_layout(&p, &o, NULL, &d), CATACAL_E_INVAL);
}
END_TEST

/* ---- the SVG, read back ---------------------------------------------------------------- */

/* The value of attribute @p name in the element starting at @p el (up to its '>'). */
static int attr(const char *el, const char *name, double *out)
{
	const char *end = strchr(el, '>'), *a;
	char key[64], *e;

	snprintf(key, sizeof key, " %s=\"", name);
	a = strstr(el, key);
	if (!a || !end || a > end)
		return 0;
	a += strlen(key);
	*out = strtod(a, &e);
	return e != a && *e == '"';
}

/* Next element of class @p cls after @p from, or NULL. */
static const char *next_of(const char *from, const char *cls)
{
	char key[64];

	snprintf(key, sizeof key, "class=\"%s\"", cls);
	return strstr(from, key);
}

static int count_of(const char *svg, const char *cls)
{
	const char *p = svg;
	int n = 0;

	while ((p = next_of(p, cls))) {
		n++;
		p++;
	}
	return n;
}

START_TEST(t_svg_geometry)
{
	const struct print_case *c = &cases[_i];
	struct catacal_print_layout l;
	struct catacal_print_options o;
	struct catacal_pattern p;
	struct catacal_diag d;
	double v, w, h, x1, y1, x2, y2, sw, worst = 0, first_x = 0, last_x = 0;
	const char *e, *root;
	char *svg;
	size_t len;
	int i, j, rc;

	case_setup(c, &p, &o);
	rc = catacal_print_make(&p, &o, CATACAL_PRINT_SVG, &svg, &len, &l, &d);
	ck_assert_msg(rc == CATACAL_OK, "%s: %s", c->what, d.msg);
	ck_assert_uint_eq(strlen(svg), len);

	/* the sheet in mm: width="Wmm" height="Hmm" viewBox="0 0 W H" */
	root = strstr(svg, "<svg ");
	ck_assert_ptr_nonnull(root);
	ck_assert(sscanf(strstr(root, " width=\""), " width=\"%lfmm\"", &w) == 1);
	ck_assert(sscanf(strstr(root, " height=\""), " height=\"%lfmm\"", &h) == 1);
	ck_assert_double_eq_tol(w, l.page_w_mm, 1e-6);
	ck_assert_double_eq_tol(h, l.page_h_mm, 1e-6);
	if (c->page_w > 0) {
		ck_assert_double_eq_tol(w, c->page_w, 1e-6);
		ck_assert_double_eq_tol(h, c->page_h, 1e-6);
	}
	ck_assert(sscanf(strstr(root, " viewBox=\""), " viewBox=\"0 0 %lf %lf\"", &x1, &y1) == 2);
	ck_assert_double_eq_tol(x1, w, 1e-9); /* one user unit = 1 mm */
	ck_assert_double_eq_tol(y1, h, 1e-9);

	/* vertical lines: (j + 1/2) pi d / N from the left edge, across the band */
	ck_assert_int_eq(count_of(svg, "vline"), p.vertical_lines);
	for (j = 0, e = svg; j < p.vertical_lines; j++) {
		double want = l.strip_x_mm + (j + 0.5) * PI * p.diameter_mm / p.vertical_lines;

		e = next_of(e, "vline");
		ck_assert(attr(e, "x1", &x1) && attr(e, "x2", &x2) && attr(e, "y1", &y1) &&
		          attr(e, "y2", &y2) && attr(e, "stroke-width", &sw));
		ck_assert_msg(fabs(x1 - want) < 1e-6 && fabs(x2 - want) < 1e-6,
		              "%s: line %d at %.9f, want %.9f", c->what, j, x1, want);
		worst = fmax(worst, fabs(x1 - want));
		ck_assert_double_eq_tol(y1, l.strip_y_mm, 1e-6);
		ck_assert_double_eq_tol(y2, l.strip_y_mm + l.band_h_mm, 1e-6);
		ck_assert_double_eq_tol(sw, p.line_width_mm, 1e-9);
		if (j == 0)
			first_x = x1;
		last_x = x1;
		e++;
	}
	/* across the seam (the strip's right edge meets its left edge) the spacing is a cell */
	ck_assert_double_eq_tol(first_x + PI * p.diameter_mm - last_x,
	                        PI * p.diameter_mm / p.vertical_lines, 2e-6);

	/* horizontal lines: margin + i spacing below the top edge, all along the strip */
	ck_assert_int_eq(count_of(svg, "hline"), p.horizontal_lines);
	for (i = 0, e = svg; i < p.horizontal_lines; i++) {
		double want = l.strip_y_mm + p.margin_mm + i * p.spacing_mm;

		e = next_of(e, "hline");
		ck_assert(attr(e, "x1", &x1) && attr(e, "x2", &x2) && attr(e, "y1", &y1) &&
		          attr(e, "y2", &y2) && attr(e, "stroke-width", &sw));
		ck_assert_msg(fabs(y1 - want) < 1e-6 && fabs(y2 - want) < 1e-6,
		              "%s: circle %d at %.9f, want %.9f", c->what, i, y1, want);
		worst = fmax(worst, fabs(y1 - want));
		ck_assert_double_eq_tol(x1, l.strip_x_mm, 1e-6);
		ck_assert_double_eq_tol(x2 - x1, PI * p.diameter_mm, 1e-6);
		ck_assert_double_eq_tol(sw, p.line_width_mm, 1e-9);
		e++;
	}
	ck_assert_int_eq(count_of(svg, "tab-mark"), p.horizontal_lines);
	ck_assert_int_eq(count_of(svg, "seam"), 1);
	ck_assert(attr(next_of(svg, "seam"), "x", &v));
	ck_assert_double_eq_tol(v, l.strip_x_mm + PI * p.diameter_mm, 1e-6);
	ck_assert_int_eq(count_of(svg, "crop"), 8);

	/* the scale bar: 50 mm */
	ck_assert_int_eq(count_of(svg, "scalebar"), 1);
	e = next_of(svg, "scalebar");
	ck_assert(attr(e, "x", &x1) && attr(e, "width", &w) && attr(e, "height", &h));
	ck_assert_double_eq_tol(w, 50.0, 1e-9);
	ck_assert_double_eq_tol(x1, l.scale_x_mm, 1e-6);
	ck_assert_int_eq(count_of(svg, "tick"), 6);

	/* every line and rectangle lies inside the printable area */
	for (e = strstr(svg, "<line "); e; e = strstr(e + 1, "<line ")) {
		ck_assert(attr(e, "x1", &x1) && attr(e, "x2", &x2) && attr(e, "y1", &y1) &&
		          attr(e, "y2", &y2));
		ck_assert(fmin(x1, x2) >= o.page_margin_mm &&
		          fmax(x1, x2) <= l.page_w_mm - o.page_margin_mm);
		ck_assert(fmin(y1, y2) >= o.page_margin_mm &&
		          fmax(y1, y2) <= l.page_h_mm - o.page_margin_mm);
	}
	ck_assert(strstr(svg, "Print at 100 %, check the scale bar") != NULL);
	printf("svg %-30s %.1f x %.1f mm, worst line position error %.2g mm\n", c->what,
	       l.page_w_mm, l.page_h_mm, worst);
	free(svg);
}
END_TEST

/* The SVG is well-formed XML (Python's parser, which rejects any syntax error). */
START_TEST(t_svg_xml)
{
	struct catacal_print_options o;
	struct catacal_pattern p;
	struct catacal_diag d;
	const char *path = tu_tmp("wf.svg");
	char *out;
	int rc;

	catacal_pattern_default(&p);
	catacal_print_options_default(&o);
	ck_assert_int_eq(catacal_print_write(path, &p, &o, CATACAL_PRINT_SVG, &d), CATACAL_OK);
	rc = tu_run(&out,
	            "%s -c \"import sys, xml.etree.ElementTree as E; "
	            "r = E.parse(sys.argv[1]).getroot(); print(r.tag, len(list(r)))\" '%s'",
	            CATACAL_PYTHON, path);
	ck_assert_msg(rc == 0 && strstr(out, "{http://www.w3.org/2000/svg}svg"), "%s", out);
	free(out);
}
END_TEST

/* ---- PostScript and PDF, rasterised by Ghostscript ----------------------------------- */

/*
 * A horizontal slab of a 600 dpi PGM raster of the sheet: rows [row0, row0 + rows) of a
 * width x height raster. Only the slab that holds the strip and the scale bar is read (an
 * A3 sheet is 70 MB at 600 dpi).
 */
struct raster {
	int width, height, row0, rows;
	unsigned char *data;
	double page_h_mm;
};

/*
 * Darkness (0 white .. 1 black) of pixel (c, row), row counted in the whole raster. The
 * profiles check their ranges once (in_slab()): a Check assertion per pixel would cost a
 * write to Check's pipe each.
 */
static double dark(const struct raster *r, int c, int row)
{
	return 1.0 - r->data[(size_t)(row - r->row0) * r->width + c] / 255.0;
}

/*
 * Raster <-> page. Ghostscript puts the PostScript origin at the raster's bottom-left
 * corner and makes the raster round(page * dpi) pixels, so columns count from the page's
 * left edge and rows from its bottom edge: the centre of row r is (height - r - 0.5) px
 * above the bottom, i.e. page_h - (height - r - 0.5) / px_per_mm from the top. (Counting
 * rows from the top instead puts every horizontal line 0.37 px off on A4, whose 210 mm
 * are 4960.63 px.)
 */
static double col_x(const struct raster *r, double c)
{
	(void)r;
	return (c + 0.5) / PX_PER_MM;
}

static double row_y(const struct raster *r, double row)
{
	return r->page_h_mm - (r->height - row - 0.5) / PX_PER_MM;
}

static int x_col(const struct raster *r, double x)
{
	(void)r;
	return (int)floor(x * PX_PER_MM);
}

static int y_row(const struct raster *r, double y)
{
	return (int)floor(r->height - (r->page_h_mm - y) * PX_PER_MM);
}

/* Read rows covering page y in [y0, y1] mm of a binary PGM written by Ghostscript. */
static void read_slab(const char *pgm, double page_h_mm, double y0, double y1, struct raster *r)
{
	FILE *f = fopen(pgm, "rb");
	char line[256];
	int maxval, r1;
	long data_at;

	ck_assert_msg(f != NULL, "%s: not written", pgm);
	ck_assert(fgets(line, sizeof line, f) && strcmp(line, "P5\n") == 0);
	do
		ck_assert(fgets(line, sizeof line, f) != NULL);
	while (line[0] == '#');
	ck_assert(sscanf(line, "%d %d", &r->width, &r->height) == 2);
	ck_assert(fgets(line, sizeof line, f) && sscanf(line, "%d", &maxval) == 1 && maxval == 255);
	data_at = ftell(f);
	r->page_h_mm = page_h_mm;
	r->row0 = y_row(r, y0);
	r1 = y_row(r, y1) + 1;
	ck_assert(r->row0 >= 0 && r1 <= r->height && r1 > r->row0);
	r->rows = r1 - r->row0;
	r->data = malloc((size_t)r->rows * r->width);
	ck_assert_ptr_nonnull(r->data);
	ck_assert(fseek(f, data_at + (long)r->row0 * r->width, SEEK_SET) == 0);
	ck_assert(fread(r->data, (size_t)r->width, (size_t)r->rows, f) == (size_t)r->rows);
	/* the file is exactly the raster: no short or long data */
	ck_assert(fseek(f, 0, SEEK_END) == 0);
	ck_assert(ftell(f) == data_at + (long)r->width * r->height);
	fclose(f);
}

static void in_slab(const struct raster *r, int c0, int c1, int r0, int r1)
{
	ck_assert_msg(c0 >= 0 && c1 <= r->width && c1 > c0 && r0 >= r->row0 &&
	                      r1 <= r->row0 + r->rows && r1 > r0,
	              "columns %d .. %d, rows %d .. %d outside the slab", c0, c1, r0, r1);
}

/* Column profile: mean darkness of rows [r0, r1) in each column of [c0, c1). */
static void col_profile(const struct raster *r, int c0, int c1, int r0, int r1, double *out)
{
	int c, row;

	in_slab(r, c0, c1, r0, r1);
	for (c = c0; c < c1; c++) {
		double s = 0;

		for (row = r0; row < r1; row++)
			s += dark(r, c, row);
		out[c - c0] = s / (r1 - r0);
	}
}

static void row_profile(const struct raster *r, int c0, int c1, int r0, int r1, double *out)
{
	int c, row;

	in_slab(r, c0, c1, r0, r1);
	for (row = r0; row < r1; row++) {
		double s = 0;

		for (c = c0; c < c1; c++)
			s += dark(r, c, row);
		out[row - r0] = s / (c1 - c0);
	}
}

/* Dark runs (profile above 1/2) in a profile. */
static int runs(const double *prof, int n)
{
	int i, k = 0, in = 0;

	for (i = 0; i < n; i++) {
		if (prof[i] > 0.5 && !in)
			k++;
		in = prof[i] > 0.5;
	}
	return k;
}

/* Centroid (in profile indices, pixel centres at i + 0.5) and mass of prof[lo, hi). */
static double centroid(const double *prof, int lo, int hi, double *mass)
{
	double s = 0, sx = 0;
	int i;

	for (i = lo; i < hi; i++) {
		s += prof[i];
		sx += prof[i] * i;
	}
	*mass = s;
	return s > 0 ? sx / s : -1;
}

struct measure {
	double v_dev, h_dev;   /* worst |centroid - expected|, px */
	double v_mean, h_mean; /* mean signed deviation, px */
	double grow_min, grow_max; /* measured width - line width, px: least and most */
	double bar_mm;         /* scale bar length measured, mm */
};

static void measure(const struct raster *r, const struct catacal_pattern *p,
                    const struct catacal_print_layout *l, struct measure *m)
{
	double lw = p->line_width_mm, cell = l->cell_mm, mass, *prof;
	int c0, c1, r0, r1, i, j, n;

	memset(m, 0, sizeof *m);
	m->grow_min = HUGE_VAL;
	m->grow_max = -HUGE_VAL;
	prof = malloc(sizeof *prof * (size_t)(r->width > r->height ? r->width : r->height));
	ck_assert_ptr_nonnull(prof);

	/* vertical lines: columns across the strip, rows inside the first cell row */
	r0 = y_row(r, l->strip_y_mm + p->margin_mm + lw / 2 + 0.3);
	r1 = y_row(r, p->horizontal_lines > 1 ? l->strip_y_mm + p->margin_mm + p->spacing_mm -
	                                                lw / 2 - 0.3
	                                      : l->strip_y_mm + l->band_h_mm - 0.3);
	c0 = x_col(r, l->strip_x_mm);
	c1 = x_col(r, l->strip_x_mm + l->strip_w_mm - 0.05); /* the seam mark starts there */
	ck_assert_int_gt(r1 - r0, 5);
	col_profile(r, c0, c1, r0, r1, prof);
	n = runs(prof, c1 - c0);
	ck_assert_msg(n == p->vertical_lines, "%d dark columns runs, want %d", n,
	              p->vertical_lines);
	for (j = 0; j < p->vertical_lines; j++) {
		double want = l->strip_x_mm + (j + 0.5) * cell, got;
		int lo = x_col(r, want - 0.45 * cell) - c0, hi = x_col(r, want + 0.45 * cell) - c0;

		lo = lo < 0 ? 0 : lo;
		hi = hi > c1 - c0 ? c1 - c0 : hi;
		got = col_x(r, c0 + centroid(prof, lo, hi, &mass));
		m->v_dev = fmax(m->v_dev, fabs(got - want) * PX_PER_MM);
		m->v_mean += (got - want) * PX_PER_MM / p->vertical_lines;
		m->grow_min = fmin(m->grow_min, mass - lw * PX_PER_MM);
		m->grow_max = fmax(m->grow_max, mass - lw * PX_PER_MM);
	}

	/*
	 * horizontal lines: rows across the band and a line width beyond it (with no margin
	 * the outer lines are centred on the band's edges), columns inside the first cell
	 */
	c0 = x_col(r, l->strip_x_mm + 0.5 * cell + lw / 2 + 0.3);
	c1 = x_col(r, l->strip_x_mm + 1.5 * cell - lw / 2 - 0.3);
	r0 = y_row(r, l->strip_y_mm - lw);
	r1 = y_row(r, l->strip_y_mm + l->band_h_mm + lw);
	row_profile(r, c0, c1, r0, r1, prof);
	n = runs(prof, r1 - r0);
	ck_assert_msg(n == p->horizontal_lines, "%d dark row runs, want %d", n,
	              p->horizontal_lines);
	for (i = 0; i < p->horizontal_lines; i++) {
		double want = l->strip_y_mm + p->margin_mm + i * p->spacing_mm, got;
		int lo = y_row(r, want - 0.45 * p->spacing_mm) - r0;
		int hi = y_row(r, want + 0.45 * p->spacing_mm) - r0;

		lo = lo < 0 ? 0 : lo;
		hi = hi > r1 - r0 ? r1 - r0 : hi;
		got = row_y(r, r0 + centroid(prof, lo, hi, &mass));
		m->h_dev = fmax(m->h_dev, fabs(got - want) * PX_PER_MM);
		m->h_mean += (got - want) * PX_PER_MM / p->horizontal_lines;
		m->grow_min = fmin(m->grow_min, mass - lw * PX_PER_MM);
		m->grow_max = fmax(m->grow_max, mass - lw * PX_PER_MM);
	}

	/* the scale bar: total darkness along its middle rows is its length in pixels */
	r0 = y_row(r, l->scale_y_mm + 0.25);
	r1 = y_row(r, l->scale_y_mm + 0.75);
	c0 = x_col(r, l->scale_x_mm - 2.0);
	c1 = x_col(r, l->scale_x_mm + CATACAL_PRINT_SCALE_MM + 2.0); /* the label is at +3 mm */
	col_profile(r, c0, c1, r0, r1, prof);
	ck_assert_int_eq(runs(prof, c1 - c0), 1);
	centroid(prof, 0, c1 - c0, &mass);
	m->bar_mm = mass / PX_PER_MM;
	free(prof);
}

/*
 * Rasterise @p path (PS or PDF) at 600 dpi and read the slab holding the strip and the
 * scale bar; Ghostscript must say nothing (no errors, no repaired PDF).
 */
static void rasterise(const char *path, int alpha_bits, const struct catacal_print_layout *l,
                      struct raster *r)
{
	const char *pgm = tu_tmp("raster.pgm");
	char *out;
	int rc;

	unlink(pgm);
	rc = tu_run(&out,
	            "gs -q -dSAFER -dBATCH -dNOPAUSE -sDEVICE=pgmraw -r%.0f "
	            "-dGraphicsAlphaBits=%d -dTextAlphaBits=%d -sOutputFile='%s' '%s'",
	            DPI, alpha_bits, alpha_bits, pgm, path);
	ck_assert_msg(rc == 0, "gs failed on %s (is ghostscript installed? make deps):\n%s", path,
	              out);
	ck_assert_msg(out[0] == '\0', "gs complained about %s:\n%s", path, out);
	free(out);
	read_slab(pgm, l->page_h_mm, l->strip_y_mm - 3.0, l->scale_y_mm + 3.0, r);
	unlink(pgm);
}

/*
 * Tolerances, from how Ghostscript fills. PostScript paints every pixel (with
 * anti-aliasing: every one of the 4 x 4 subsamples of a pixel) that a shape touches, so
 * each edge of a filled rectangle moves outwards by 0 .. 1 px (0 .. 1/4 px). Hence a
 * line's centroid, the mean of its two edges, is within 1/2 px (1/8 px; 0.15 px allowed),
 * and a width or a length grows by 0 .. 2 px (0 .. 1/2 px); 0.05 px more is allowed for
 * the gray levels' rounding.
 */
static const struct {
	int alpha_bits;
	double centroid_px, grow_lo_px, grow_hi_px;
} raster_tol[] = {{4, 0.15, -0.05, 0.55}, {1, 0.5, -0.05, 2.05}};

static void raster_test(int format, int k)
{
	const struct print_case *c = &cases[k];
	struct catacal_print_layout l;
	struct catacal_print_options o;
	struct catacal_pattern p;
	struct catacal_diag d;
	const char *path = tu_tmp(format == CATACAL_PRINT_PS ? "r.ps" : "r.pdf");
	size_t t;
	char *data;
	size_t len;

	case_setup(c, &p, &o);
	ck_assert_int_eq(catacal_print_make(&p, &o, format, &data, &len, &l, &d), CATACAL_OK);
	tu_write_file(path, data, len);
	free(data);
	for (t = 0; t < sizeof raster_tol / sizeof raster_tol[0]; t++) {
		struct raster r;
		struct measure m;
		double bar_px;

		rasterise(path, raster_tol[t].alpha_bits, &l, &r);
		/* the raster is the sheet: within a pixel of its size at 600 dpi */
		ck_assert(fabs(r.width - l.page_w_mm * PX_PER_MM) < 1.0);
		ck_assert(fabs(r.height - l.page_h_mm * PX_PER_MM) < 1.0);
		measure(&r, &p, &l, &m);
		bar_px = (m.bar_mm - CATACAL_PRINT_SCALE_MM) * PX_PER_MM;
		printf("%s %-28s alpha %d: line centroids worst %.3f px vertical, %.3f px "
		       "horizontal (%.4f mm), mean %+.3f / %+.3f px; widths %+.2f .. %+.2f px; "
		       "scale bar %.4f mm (%+.2f px)\n",
		       format == CATACAL_PRINT_PS ? "ps " : "pdf", c->what, raster_tol[t].alpha_bits,
		       m.v_dev, m.h_dev, fmax(m.v_dev, m.h_dev) / PX_PER_MM, m.v_mean, m.h_mean,
		       m.grow_min, m.grow_max, m.bar_mm, bar_px);
		ck_assert_msg(m.v_dev < raster_tol[t].centroid_px && m.h_dev < raster_tol[t].centroid_px,
		              "%s alpha %d: line centroids off by %.3f / %.3f px", c->what,
		              raster_tol[t].alpha_bits, m.v_dev, m.h_dev);
		ck_assert_msg(m.grow_min >= raster_tol[t].grow_lo_px &&
		                      m.grow_max <= raster_tol[t].grow_hi_px,
		              "%s alpha %d: line widths off by %.3f .. %.3f px", c->what,
		              raster_tol[t].alpha_bits, m.grow_min, m.grow_max);
		ck_assert_msg(bar_px >= raster_tol[t].grow_lo_px && bar_px <= raster_tol[t].grow_hi_px,
		              "%s alpha %d: scale bar %.4f mm", c->what, raster_tol[t].alpha_bits,
		              m.bar_mm);
		free(r.data);
	}
}

/* The raster cases: the paper's pattern and two others (a fitted sheet is large). */
static const int raster_cases[] = {0, 2, 4};

START_TEST(t_ps_raster)
{
	raster_test(CATACAL_PRINT_PS, raster_cases[_i]);
}
END_TEST

START_TEST(t_pdf_raster)
{
	raster_test(CATACAL_PRINT_PDF, raster_cases[_i]);
}
END_TEST

/* ---- the PDF's structure ------------------------------------------------------------- */

START_TEST(t_pdf_xref)
{
	struct catacal_print_options o;
	struct catacal_pattern p;
	struct catacal_diag d;
	char *pdf, *x, *s;
	size_t len, xref, off;
	unsigned long length;
	int i, n, first, gen;

	catacal_pattern_default(&p);
	catacal_print_options_default(&o);
	ck_assert_int_eq(catacal_print_make(&p, &o, CATACAL_PRINT_PDF, &pdf, &len, NULL, &d),
	                 CATACAL_OK);
	ck_assert(strncmp(pdf, "%PDF-1.4\n", 9) == 0);
	ck_assert(len > 20 && strcmp(pdf + len - 6, "%%EOF\n") == 0);
	x = strstr(pdf, "startxref\n");
	ck_assert_ptr_nonnull(x);
	ck_assert(sscanf(x, "startxref\n%zu", &xref) == 1 && xref < len);
	ck_assert(strncmp(pdf + xref, "xref\n", 5) == 0);
	ck_assert(sscanf(pdf + xref, "xref\n%d %d\n", &first, &n) == 2);
	ck_assert_int_eq(first, 0);
	ck_assert_int_eq(n, 8);
	s = strchr(pdf + xref + 5, '\n') + 1;
	ck_assert(strncmp(s, "0000000000 65535 f \n", 20) == 0);
	for (i = 1; i < n; i++) {
		char want[32], kind;

		/* each entry is exactly 20 bytes: 10-digit offset, 5-digit generation, n, EOL */
		ck_assert(sscanf(s + 20 * i, "%10zu %5d %c", &off, &gen, &kind) == 3);
		ck_assert(s[20 * i + 18] == ' ' && s[20 * i + 19] == '\n');
		ck_assert(kind == 'n' && gen == 0 && off < xref);
		snprintf(want, sizeof want, "%d 0 obj\n", i);
		ck_assert_msg(strncmp(pdf + off, want, strlen(want)) == 0, "object %d not at %zu", i,
		              off);
	}
	ck_assert(strncmp(s + 20 * n, "trailer\n<< /Size 8 /Root 1 0 R ", 31) == 0);
	/* the content stream's /Length is its length */
	x = strstr(pdf, "4 0 obj\n<< /Length ");
	ck_assert_ptr_nonnull(x);
	ck_assert(sscanf(x, "4 0 obj\n<< /Length %lu", &length) == 1);
	x = strstr(x, "stream\n") + 7;
	ck_assert(strncmp(x + length, "endstream\n", 10) == 0);
	free(pdf);
}
END_TEST

/* ---- determinism, bad inputs ----------------------------------------------------------- */

START_TEST(t_deterministic)
{
	struct catacal_print_options o;
	struct catacal_pattern p;
	struct catacal_diag d;
	int f;

	catacal_pattern_default(&p);
	catacal_print_options_default(&o);
	for (f = CATACAL_PRINT_SVG; f <= CATACAL_PRINT_PDF; f++) {
		char *a, *b;
		size_t la, lb;

		ck_assert_int_eq(catacal_print_make(&p, &o, f, &a, &la, NULL, &d), CATACAL_OK);
		ck_assert_int_eq(catacal_print_make(&p, &o, f, &b, &lb, NULL, &d), CATACAL_OK);
		ck_assert_uint_eq(la, lb);
		ck_assert_mem_eq(a, b, la);
		free(a);
		free(b);
	}
}
END_TEST

/* No file and no temporary file named @p base* in the test directory. */
static int leftovers(const char *base)
{
	char *out;
	int rc, n;

	rc = tu_run(&out, "ls -a '%s' | grep -c '^%s' || true", tu_tmpdir(), base);
	ck_assert_int_eq(rc, 0);
	n = atoi(out);
	free(out);
	return n;
}

START_TEST(t_bad_inputs)
{
	struct catacal_print_options o;
	struct catacal_pattern p;
	struct catacal_diag d;
	const char *path = tu_tmp("keep.pdf"), *fresh = tu_tmp("fresh.svg");
	char *before, *after, *data;
	size_t lb, la, len;

	catacal_pattern_default(&p);
	catacal_print_options_default(&o);

	/* an invalid pattern writes nothing */
	p.vertical_lines = 2;
	ck_assert_int_eq(catacal_print_write(fresh, &p, &o, CATACAL_PRINT_SVG, &d),
	                 CATACAL_E_PATTERN);
	ck_assert_msg(strstr(d.msg, "fresh.svg") && strstr(d.msg, "invalid pattern"), "%s", d.msg);
	ck_assert_int_eq(leftovers("fresh.svg"), 0);

	/* ... and leaves an existing file as it was */
	p.vertical_lines = 17;
	ck_assert_int_eq(catacal_print_write(path, &p, &o, CATACAL_PRINT_PDF, &d), CATACAL_OK);
	before = tu_read_file(path, &lb);
	p.spacing_mm = NAN;
	ck_assert_int_eq(catacal_print_write(path, &p, &o, CATACAL_PRINT_PDF, &d),
	                 CATACAL_E_PATTERN);
	p.spacing_mm = 10;
	p.diameter_mm = 100; /* does not fit A4 */
	ck_assert_int_eq(catacal_print_write(path, &p, &o, CATACAL_PRINT_PDF, &d),
	                 CATACAL_E_PRINT_PAGE);
	ck_assert_msg(strstr(d.msg, "keep.pdf") && strstr(d.msg, "A4"), "%s", d.msg);
	p.diameter_mm = 55;
	o.tab_mm = 0;
	ck_assert_int_eq(catacal_print_write(path, &p, &o, CATACAL_PRINT_PDF, &d), CATACAL_E_PRINT);
	o.tab_mm = 10;
	ck_assert_int_eq(catacal_print_write(path, &p, &o, 3, &d), CATACAL_E_PRINT);
	after = tu_read_file(path, &la);
	ck_assert_uint_eq(la, lb);
	ck_assert_mem_eq(after, before, la);
	free(before);
	free(after);
	ck_assert_int_eq(leftovers("keep.pdf"), 1); /* itself, no temporary */

	/* an unwritable place */
	ck_assert_int_eq(catacal_print_write("/nonexistent-catacal-dir/p.svg", &p, &o,
	                                     CATACAL_PRINT_SVG, &d),
	                 CATACAL_E_IO);
	ck_assert_msg(strstr(d.msg, "/nonexistent-catacal-dir/p.svg"), "%s", d.msg);
	ck_assert_int_eq(access("/nonexistent-catacal-dir", F_OK), -1);
	ck_assert_int_eq(catacal_print_write(tu_tmpdir(), &p, &o, CATACAL_PRINT_SVG, &d),
	                 CATACAL_E_IO); /* a directory */

	/* NULLs */
	ck_assert_int_eq(catacal_print_write(NULL, &p, &o, CATACAL_PRINT_SVG, &d), CATACAL_E_INVAL);
	ck_assert_int_eq(catacal_print_write("", &p, &o, CATACAL_PRINT_SVG, &d), CATACAL_E_INVAL);
	ck_assert_int_eq(catacal_print_make(&p, &o, CATACAL_PRINT_SVG, NULL, &len, NULL, &d),
	                 CATACAL_E_INVAL);
	ck_assert_int_eq(catacal_print_make(NULL, &o, CATACAL_PRINT_SVG, &data, &len, NULL, &d),
	                 CATACAL_E_INVAL);
	ck_assert_ptr_null(data);
	ck_assert_int_eq(catacal_print_make(&p, NULL, CATACAL_PRINT_SVG, &data, &len, NULL, NULL),
	                 CATACAL_E_INVAL);
}
END_TEST

/* ---- the tool ------------------------------------------------------------------------ */

#define TOOL BUILD_DIR "/bin/catacal-pattern"

/* The file @p name in the test directory equals what the library makes for (p, o, f). */
static void same_as_library(const char *name, const struct catacal_pattern *p,
                            const struct catacal_print_options *o, int f)
{
	struct catacal_diag d;
	char *want, *got;
	size_t lw, lg;

	ck_assert_int_eq(catacal_print_make(p, o, f, &want, &lw, NULL, &d), CATACAL_OK);
	got = tu_read_file(tu_tmp(name), &lg);
	ck_assert_msg(got != NULL, "%s was not written", name);
	ck_assert_uint_eq(lg, lw);
	ck_assert_mem_eq(got, want, lw);
	free(want);
	free(got);
}

START_TEST(t_tool)
{
	struct catacal_print_options o;
	struct catacal_pattern p, q;
	struct catacal_diag d;
	const char *dir = tu_tmpdir();
	char *out;
	int rc;

	catacal_pattern_default(&p);
	catacal_print_options_default(&o);

	/* default: the paper's pattern on A4, the same bytes as the library */
	rc = tu_run(&out, "cd '%s' && '%s' --svg a.svg --ps a.ps --pdf a.pdf", dir, TOOL);
	ck_assert_msg(rc == 0, "%s", out);
	ck_assert_msg(strstr(out, "297.0 x 210.0 mm sheet (landscape)") &&
	                      strstr(out, "strip 172.788 x 60.000 mm"),
	              "%s", out);
	free(out);
	same_as_library("a.svg", &p, &o, CATACAL_PRINT_SVG);
	same_as_library("a.ps", &p, &o, CATACAL_PRINT_PS);
	same_as_library("a.pdf", &p, &o, CATACAL_PRINT_PDF);
	/* data/paper.pattern is the same pattern */
	rc = tu_run(&out, "cd '%s' && '%s' -q '%s/data/paper.pattern' --svg b.svg && cmp a.svg b.svg",
	            dir, TOOL, TOP);
	ck_assert_msg(rc == 0, "%s", out);
	free(out);

	/* overrides, page options, saving the pattern used, stdout */
	rc = tu_run(&out,
	            "cd '%s' && '%s' -q --diameter 61.3 --vertical 24 --horizontal 7 --spacing 8 "
	            "--line-width 0.5 --margin 3 --top-z -2 --page letter --orientation landscape "
	            "--tab 6 --page-margin 8 --pdf c.pdf --save-pattern c.pattern",
	            dir, TOOL);
	ck_assert_msg(rc == 0 && out[0] == '\0', "%s", out);
	free(out);
	ck_assert_int_eq(catacal_pattern_read(tu_tmp("c.pattern"), &q, &d), CATACAL_OK);
	ck_assert_double_eq(q.diameter_mm, 61.3);
	ck_assert_int_eq(q.vertical_lines, 24);
	ck_assert_int_eq(q.horizontal_lines, 7);
	ck_assert_double_eq(q.spacing_mm, 8);
	ck_assert_double_eq(q.line_width_mm, 0.5);
	ck_assert_double_eq(q.margin_mm, 3);
	ck_assert_double_eq(q.top_z_mm, -2);
	o.page = CATACAL_PRINT_PAGE_LETTER;
	o.orientation = CATACAL_PRINT_LANDSCAPE;
	o.tab_mm = 6;
	o.page_margin_mm = 8;
	same_as_library("c.pdf", &q, &o, CATACAL_PRINT_PDF);
	rc = tu_run(&out, "'%s' -q --page fit --svg - | head -c 5", TOOL);
	ck_assert_msg(rc == 0 && strcmp(out, "<?xml") == 0, "%s", out);
	free(out);

	/* --help lists the options with their defaults */
	rc = tu_run(&out, "'%s' --help", TOOL);
	ck_assert_int_eq(rc, 0);
	ck_assert(strstr(out, "--page NAME") && strstr(out, "(default: a4)") &&
	          strstr(out, "--tab MM") && strstr(out, "(default: 10)") &&
	          strstr(out, "Print at 100 %, check the scale bar"));
	free(out);
}
END_TEST

/* Each bad command fails with a message naming the problem and writes no file. */
START_TEST(t_tool_errors)
{
	static const struct {
		const char *args, *needle;
	} bad[] = {
		{"", "nothing to write"},
		{"--page a5 --svg x.svg", "'a5' is not a4, letter, a3 or fit"},
		{"--orientation sideways --svg x.svg", "sideways"},
		{"--diameter 100 --pdf x.pdf", "A4 in either orientation"},
		{"--diameter 100 --page a3 --orientation portrait --pdf x.pdf", "A3 portrait"},
		{"--vertical 2 --svg x.svg", "--vertical: 2 is out of range"},
		{"--line-width 20 --svg x.svg", "invalid pattern"},
		{"--diameter abc --svg x.svg", "--diameter: 'abc' is not a finite number"},
		{"--tab 1 --svg x.svg", "tab_mm = 1"},
		{"no-such.pattern --svg x.svg", "no-such.pattern"},
		{"one.pattern two.pattern --svg x.svg", "at most one PATTERN"},
		{"--svg x.svg --pdf x.svg", "x.svg: given for two formats"},
		{"--svg x.svg --pdf /nonexistent-catacal-dir/x.pdf", "/nonexistent-catacal-dir/x.pdf"},
	};
	size_t i;

	for (i = 0; i < sizeof bad / sizeof bad[0]; i++) {
		char *out;
		int rc = tu_run(&out, "cd '%s' && '%s' %s", tu_tmpdir(), TOOL, bad[i].args);

		ck_assert_msg(rc != 0, "'%s' succeeded", bad[i].args);
		ck_assert_msg(strstr(out, bad[i].needle) && strstr(out, "catacal-pattern: "),
		              "'%s': message '%s' lacks '%s'", bad[i].args, out, bad[i].needle);
		free(out);
		ck_assert_msg(leftovers("x.") == 0, "'%s' left a file", bad[i].args);
	}
}
END_TEST

Suite *catacal_suite_print(void);
Suite *catacal_suite_print(void)
{
	Suite *s = suite_create("print");
	TCase *tc = tu_tcase("layout", 10);

	tcase_add_test(tc, t_options);
	tcase_add_test(tc, t_layout);
	tcase_add_loop_test(tc, t_svg_geometry, 0, NCASES);
	tcase_add_test(tc, t_pdf_xref);
	tcase_add_test(tc, t_deterministic);
	tcase_add_test(tc, t_bad_inputs);
	suite_add_tcase(s, tc);
	tc = tu_tcase("raster", 120);
	tcase_add_test(tc, t_svg_xml);
	tcase_add_loop_test(tc, t_ps_raster, 0, (int)(sizeof raster_cases / sizeof raster_cases[0]));
	tcase_add_loop_test(tc, t_pdf_raster, 0, (int)(sizeof raster_cases / sizeof raster_cases[0]));
	suite_add_tcase(s, tc);
	tc = tu_tcase("tool", 30);
	tcase_add_test(tc, t_tool);
	tcase_add_test(tc, t_tool_errors);
	suite_add_tcase(s, tc);
	return s;
}
