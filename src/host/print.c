/*
 * The printable pattern: one drawing (strip, lines, glue tab, corner marks, scale bar,
 * caption) laid out once in page millimetres, then written by three small back ends:
 * SVG (mm user units), PostScript and PDF (points). The PDF is assembled by hand —
 * objects, an uncompressed content stream and the cross-reference table — so it needs no
 * library. See catacal/print.h for the geometry; the reasons are here.
 */
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "catacal/file.h"
#include "catacal/print.h"
#include "host.h"

#define PT_PER_MM (72.0 / 25.4)
#define PRINT_PI 3.14159265358979323846

/*
 * Drawing constants, mm. Corner marks stay CROP_GAP clear of the cut so that a slightly
 * wide cut does not leave ink on the strip; THIN is the width of every mark that is not
 * part of the pattern (0.2 mm: a laser printer's finest reliable line is about 0.1 mm).
 */
#define CROP_GAP 2.0
#define CROP_LEN 5.0
#define CROP (CROP_GAP + CROP_LEN)
#define THIN 0.2
#define BAR_H 1.0
#define TICK_LEN 2.0
#define LABEL_SIZE 3.0
#define TITLE_SIZE 3.5
#define TEXT_SIZE 2.8
#define LINE_PITCH 4.4
/*
 * Caption widths are estimated, not measured (no font metrics here): 0.56 em per
 * character is above Helvetica's average advance for mixed text (about 0.5 em), so the
 * estimate errs towards a larger sheet. It only matters for choosing the sheet.
 */
#define EM_AVG 0.56
#define NCAPTION 8
#define CAPTION_MAX 160

/* ---- a growing byte buffer -------------------------------------------------------------- */

struct sbuf {
	char *p;
	size_t len, cap;
	int failed; /* an allocation failed or a size overflowed: the content is incomplete */
};

static void sb_reserve(struct sbuf *b, size_t extra)
{
	size_t need, cap;
	char *p;

	if (b->failed)
		return;
	if (extra > (size_t)-1 - b->len - 1) {
		b->failed = 1;
		return;
	}
	need = b->len + extra + 1;
	if (need <= b->cap)
		return;
	cap = b->cap ? b->cap : 4096;
	while (cap < need)
		cap = cap > (size_t)-1 / 2 ? need : cap * 2;
	p = realloc(b->p, cap);
	if (!p) {
		b->failed = 1;
		return;
	}
	b->p = p;
	b->cap = cap;
}

static void sb_put(struct sbuf *b, const char *s, size_t n)
{
	sb_reserve(b, n);
	if (b->failed)
		return;
	memcpy(b->p + b->len, s, n);
	b->len += n;
	b->p[b->len] = '\0';
}

static void sb_printf(struct sbuf *b, const char *fmt, ...) CATACAL_PRINTF(2, 3);

static void sb_printf(struct sbuf *b, const char *fmt, ...)
{
	char small[512];
	va_list ap;
	int n;

	va_start(ap, fmt);
	n = vsnprintf(small, sizeof small, fmt, ap);
	va_end(ap);
	if (n < 0) {
		b->failed = 1;
		return;
	}
	if ((size_t)n < sizeof small) {
		sb_put(b, small, (size_t)n);
		return;
	}
	sb_reserve(b, (size_t)n);
	if (b->failed)
		return;
	va_start(ap, fmt);
	vsnprintf(b->p + b->len, (size_t)n + 1, fmt, ap);
	va_end(ap);
	b->len += (size_t)n;
}

/*
 * A number with @p decimals decimals, trailing zeros removed ("12.5", "0", "-3.25"). Fixed
 * decimals make the rounding error a known bound in the output unit.
 */
static const char *num(char *buf, size_t size, double x, int decimals)
{
	char *e;

	snprintf(buf, size, "%.*f", decimals, x);
	e = strchr(buf, '.');
	if (e) {
		e += strlen(e) - 1;
		while (*e == '0')
			*e-- = '\0';
		if (*e == '.')
			*e = '\0';
	}
	if (strcmp(buf, "-0") == 0)
		strcpy(buf, "0");
	return buf;
}

/* ---- options and layout -------------------------------------------------------------- */

void catacal_print_options_default(struct catacal_print_options *o)
{
	o->page = CATACAL_PRINT_PAGE_A4;
	o->orientation = CATACAL_PRINT_AUTO;
	o->tab_mm = 10.0;
	o->page_margin_mm = 10.0;
}

int catacal_print_options_check(const struct catacal_print_options *o, struct catacal_diag *diag)
{
	catacal_diag_clear(diag);
	if (!o)
		return catacal_diag_set(diag, CATACAL_E_INVAL, "print: no options");
	if (o->page < CATACAL_PRINT_PAGE_A4 || o->page > CATACAL_PRINT_PAGE_FIT)
		return catacal_diag_set(diag, CATACAL_E_PRINT, "print: page = %d: not a sheet size",
		                        o->page);
	if (o->orientation < CATACAL_PRINT_AUTO || o->orientation > CATACAL_PRINT_LANDSCAPE)
		return catacal_diag_set(diag, CATACAL_E_PRINT,
		                        "print: orientation = %d: must be auto, portrait or landscape",
		                        o->orientation);
	if (!(o->tab_mm >= 3.0 && o->tab_mm <= 50.0))
		return catacal_diag_set(diag, CATACAL_E_PRINT, "print: tab_mm = %g: must be 3 .. 50",
		                        o->tab_mm);
	if (!(o->page_margin_mm >= 0.0 && o->page_margin_mm <= 50.0))
		return catacal_diag_set(diag, CATACAL_E_PRINT,
		                        "print: page_margin_mm = %g: must be 0 .. 50",
		                        o->page_margin_mm);
	return CATACAL_OK;
}

static const struct {
	const char *name;
	double w, h; /* portrait, mm */
} sheets[] = {
	[CATACAL_PRINT_PAGE_A4] = {"A4", 210.0, 297.0},
	[CATACAL_PRINT_PAGE_LETTER] = {"US Letter", 215.9, 279.4},
	[CATACAL_PRINT_PAGE_A3] = {"A3", 297.0, 420.0},
};

/* The caption, one line per entry; line 0 is the instruction (bold). */
static void caption(const struct catacal_pattern *p, double cell, double tab,
                    char lines[NCAPTION][CAPTION_MAX])
{
	snprintf(lines[0], CAPTION_MAX,
	         "Print at 100 %%, check the scale bar: it must measure %g mm (never \"fit to page\").",
	         CATACAL_PRINT_SCALE_MM);
	snprintf(lines[1], CAPTION_MAX,
	         "catacal cylinder pattern for a %.6g mm glass: strip %.3f mm (pi x %.6g mm) + %.6g "
	         "mm glue tab.",
	         p->diameter_mm, PRINT_PI * p->diameter_mm, p->diameter_mm, tab);
	snprintf(lines[2], CAPTION_MAX,
	         "%d vertical lines every %.4f mm, %d horizontal lines every %.6g mm, lines %.6g mm "
	         "wide.",
	         p->vertical_lines, cell, p->horizontal_lines, p->spacing_mm, p->line_width_mm);
	if (p->heading_mark == CATACAL_HEADING_DOUBLE)
		snprintf(lines[3], CAPTION_MAX,
		         "Heading mark: the first line, doubled on its left, is line 0 (point it at the "
		         "robot's front); top line Z_w = %.6g mm.",
		         p->top_z_mm);
	else
		snprintf(lines[3], CAPTION_MAX,
		         "Line j is (j + 1/2) x %.4f mm right of the left edge; top line Z_w = %.6g mm, "
		         "margin %.6g mm.",
		         cell, p->top_z_mm, p->margin_mm);
	snprintf(lines[4], CAPTION_MAX,
	         "Cut along the corner marks. Wrap PRINTED SIDE IN, ink against the glass, top line up;");
	snprintf(lines[5], CAPTION_MAX,
	         "glue the left end onto the tab, its edge on the seam line, lines continuing across.");
	/* the mirror looks from inside the tube: through the paper the lines blur and move */
	snprintf(lines[6], CAPTION_MAX,
	         "(The mirror looks from inside the tube: through the paper the lines blur and fade.)");
	if (p->wall_mm > 0.0)
		snprintf(lines[7], CAPTION_MAX,
		         "Measure the bare glass: outer diameter %.6g mm, wall %.6g mm, index %.3g (over "
		         "the paper adds 2 x its thickness).",
		         p->diameter_mm, p->wall_mm, p->wall_index);
	else
		snprintf(lines[7], CAPTION_MAX,
		         "Measure the bare glass (outer diameter, wall): both go in the .pattern file "
		         "(over the paper adds 2 x its thickness).");
}

static double text_width(const char *s, double size)
{
	return (double)strlen(s) * EM_AVG * size;
}

/* Vertical positions inside the drawing, from its top edge (mm). */
static double bar_top(double band_h)
{
	return CROP + band_h + CROP + 4.0;
}

static double caption_baseline(double band_h, int line)
{
	return bar_top(band_h) + BAR_H + TICK_LEN + 3.0 + TITLE_SIZE + 1.0 + line * LINE_PITCH;
}

int catacal_print_layout(const struct catacal_pattern *p, const struct catacal_print_options *o,
                         struct catacal_print_layout *l, struct catacal_diag *diag)
{
	char cap[NCAPTION][CAPTION_MAX];
	double dw, dh, m, w;
	int rc, i;

	catacal_diag_clear(diag);
	if (!p || !o || !l)
		return catacal_diag_set(diag, CATACAL_E_INVAL, "print: no pattern or no options");
	rc = catacal_pattern_check(p);
	if (rc)
		return catacal_diag_set(diag, rc,
		                        "print: invalid pattern: lengths must be finite and > 0 "
		                        "(margin >= 0), 3 .. %d vertical and 1 .. %d horizontal lines, "
		                        "line width below the cell sizes",
		                        CATACAL_PATTERN_MAX_VLINES, CATACAL_PATTERN_MAX_HLINES);
	rc = catacal_print_options_check(o, diag);
	if (rc)
		return rc;
	memset(l, 0, sizeof *l);
	l->strip_w_mm = PRINT_PI * p->diameter_mm;
	l->cell_mm = l->strip_w_mm / p->vertical_lines;
	l->band_h_mm = (p->horizontal_lines - 1) * p->spacing_mm + 2.0 * p->margin_mm;
	l->tab_mm = o->tab_mm;
	m = o->page_margin_mm;

	/* the drawing's extent: corner marks around strip + tab, scale bar and label, caption */
	caption(p, l->cell_mm, o->tab_mm, cap);
	dw = CROP + l->strip_w_mm + o->tab_mm + CROP;
	w = CROP + CATACAL_PRINT_SCALE_MM + 3.0 + text_width("50 mm", LABEL_SIZE);
	dw = w > dw ? w : dw;
	for (i = 0; i < NCAPTION; i++) {
		w = CROP + text_width(cap[i], i == 0 ? TITLE_SIZE : TEXT_SIZE);
		dw = w > dw ? w : dw;
	}
	dh = caption_baseline(l->band_h_mm, NCAPTION - 1) + 1.5;
	l->drawing_w_mm = dw;
	l->drawing_h_mm = dh;
	if (!isfinite(dw) || !isfinite(dh))
		return catacal_diag_set(diag, CATACAL_E_PRINT_PAGE, "print: the drawing is too large");

	if (o->page == CATACAL_PRINT_PAGE_FIT) {
		l->page_w_mm = dw + 2.0 * m;
		l->page_h_mm = dh + 2.0 * m;
		if (l->page_w_mm > CATACAL_PRINT_MAX_PAGE_MM || l->page_h_mm > CATACAL_PRINT_MAX_PAGE_MM)
			return catacal_diag_set(diag, CATACAL_E_PRINT_PAGE,
			                        "print: a fitted sheet would be %.1f x %.1f mm, more "
			                        "than the %.0f mm a PDF page can be",
			                        l->page_w_mm, l->page_h_mm, CATACAL_PRINT_MAX_PAGE_MM);
	} else {
		double sw = sheets[o->page].w, sh = sheets[o->page].h;
		int portrait = dw <= sw - 2.0 * m && dh <= sh - 2.0 * m;
		int landscape = dw <= sh - 2.0 * m && dh <= sw - 2.0 * m;

		if (o->orientation == CATACAL_PRINT_PORTRAIT)
			landscape = 0;
		else if (o->orientation == CATACAL_PRINT_LANDSCAPE)
			portrait = 0;
		if (!portrait && !landscape)
			return catacal_diag_set(
				diag, CATACAL_E_PRINT_PAGE,
				"print: the drawing is %.1f x %.1f mm (strip %.1f mm + %.1f mm tab); %s "
				"%s has %.1f x %.1f mm inside %g mm margins: use a larger sheet or a "
				"fitted page",
				dw, dh, l->strip_w_mm, o->tab_mm, sheets[o->page].name,
				o->orientation == CATACAL_PRINT_PORTRAIT    ? "portrait"
				: o->orientation == CATACAL_PRINT_LANDSCAPE ? "landscape"
				                                            : "in either orientation",
				(o->orientation == CATACAL_PRINT_LANDSCAPE ? sh : sw) - 2.0 * m,
				(o->orientation == CATACAL_PRINT_LANDSCAPE ? sw : sh) - 2.0 * m, m);
		l->landscape = !portrait;
		l->page_w_mm = portrait ? sw : sh;
		l->page_h_mm = portrait ? sh : sw;
	}
	/* the drawing is centred on the sheet */
	l->strip_x_mm = 0.5 * (l->page_w_mm - dw) + CROP;
	l->strip_y_mm = 0.5 * (l->page_h_mm - dh) + CROP;
	l->scale_x_mm = l->strip_x_mm;
	l->scale_y_mm = l->strip_y_mm - CROP + bar_top(l->band_h_mm);
	return CATACAL_OK;
}

/* ---- the three back ends ------------------------------------------------------------- */

struct painter {
	int format;
	double page_h_mm;
	struct sbuf *out; /* SVG and PS: the file; PDF: the page's content stream */
};

/* A filled rectangle, page mm, (x, y) its top-left corner. */
static void paint_rect(struct painter *pt, const char *cls, double x, double y, double w,
                       double h)
{
	char a[4][40];

	if (pt->format == CATACAL_PRINT_SVG) {
		sb_printf(pt->out, "<rect class=\"%s\" x=\"%s\" y=\"%s\" width=\"%s\" height=\"%s\"/>\n",
		          cls, num(a[0], 40, x, 7), num(a[1], 40, y, 7), num(a[2], 40, w, 7),
		          num(a[3], 40, h, 7));
		return;
	}
	/* points, origin at the bottom-left corner: the rectangle's bottom edge is y + h */
	num(a[0], 40, x * PT_PER_MM, 6);
	num(a[1], 40, (pt->page_h_mm - y - h) * PT_PER_MM, 6);
	num(a[2], 40, w * PT_PER_MM, 6);
	num(a[3], 40, h * PT_PER_MM, 6);
	if (pt->format == CATACAL_PRINT_PS)
		sb_printf(pt->out, "%s %s %s %s rectfill %% %s\n", a[0], a[1], a[2], a[3], cls);
	else
		sb_printf(pt->out, "%s %s %s %s re f\n", a[0], a[1], a[2], a[3]);
}

/*
 * An axis-parallel line of width @p w with butt ends from (x0, y0) to (x1, y1), page mm.
 * SVG keeps it a <line> (its centre coordinate is then written as such); PostScript and
 * PDF get the equivalent filled rectangle.
 */
static void paint_line(struct painter *pt, const char *cls, double x0, double y0, double x1,
                       double y1, double w)
{
	char a[5][40];

	if (pt->format == CATACAL_PRINT_SVG) {
		sb_printf(pt->out,
		          "<line class=\"%s\" x1=\"%s\" y1=\"%s\" x2=\"%s\" y2=\"%s\" "
		          "stroke=\"#000\" stroke-width=\"%s\"/>\n",
		          cls, num(a[0], 40, x0, 7), num(a[1], 40, y0, 7), num(a[2], 40, x1, 7),
		          num(a[3], 40, y1, 7), num(a[4], 40, w, 7));
		return;
	}
	if (x0 == x1)
		paint_rect(pt, cls, x0 - 0.5 * w, y0 < y1 ? y0 : y1, w, fabs(y1 - y0));
	else
		paint_rect(pt, cls, x0 < x1 ? x0 : x1, y0 - 0.5 * w, fabs(x1 - x0), w);
}

/* Text escaped for a PostScript / PDF string literal or for XML. */
static void put_escaped(struct sbuf *b, int format, const char *s)
{
	for (; *s; s++) {
		if (format == CATACAL_PRINT_SVG) {
			if (*s == '&')
				sb_put(b, "&amp;", 5);
			else if (*s == '<')
				sb_put(b, "&lt;", 4);
			else if (*s == '>')
				sb_put(b, "&gt;", 4);
			else
				sb_put(b, s, 1);
		} else {
			if (*s == '(' || *s == ')' || *s == '\\')
				sb_put(b, "\\", 1);
			sb_put(b, s, 1);
		}
	}
}

/* Text with its baseline starting at (x, y), page mm, Helvetica (bold) of @p size mm. */
static void paint_text(struct painter *pt, const char *cls, double x, double y, double size,
                       int bold, const char *s)
{
	char a[3][40];

	if (pt->format == CATACAL_PRINT_SVG) {
		sb_printf(pt->out,
		          "<text class=\"%s\" x=\"%s\" y=\"%s\" font-size=\"%s\" "
		          "font-family=\"Helvetica, Arial, sans-serif\"%s>",
		          cls,
		          num(a[0], 40, x, 7), num(a[1], 40, y, 7), num(a[2], 40, size, 7),
		          bold ? " font-weight=\"bold\"" : "");
		put_escaped(pt->out, pt->format, s);
		sb_printf(pt->out, "</text>\n");
		return;
	}
	num(a[0], 40, x * PT_PER_MM, 6);
	num(a[1], 40, (pt->page_h_mm - y) * PT_PER_MM, 6);
	num(a[2], 40, size * PT_PER_MM, 6);
	if (pt->format == CATACAL_PRINT_PS)
		sb_printf(pt->out, "/Helvetica%s findfont %s scalefont setfont %s %s moveto (",
		          bold ? "-Bold" : "", a[2], a[0], a[1]);
	else
		sb_printf(pt->out, "BT /F%d %s Tf %s %s Td (", bold ? 2 : 1, a[2], a[0], a[1]);
	put_escaped(pt->out, pt->format, s);
	sb_printf(pt->out, pt->format == CATACAL_PRINT_PS ? ") show\n" : ") Tj ET\n");
}

/* Everything on the sheet, in page mm (see catacal/print.h). */
static void paint(struct painter *pt, const struct catacal_pattern *p,
                  const struct catacal_print_layout *l)
{
	char cap[NCAPTION][CAPTION_MAX];
	double x0 = l->strip_x_mm, y0 = l->strip_y_mm, seam = x0 + l->strip_w_mm;
	double right = seam + l->tab_mm, y1 = y0 + l->band_h_mm, lw = p->line_width_mm;
	double bx = l->scale_x_mm, by = l->scale_y_mm;
	int i, j;

	/* the pattern: (j + 1/2) cells from the left edge, so the seam is mid-cell */
	for (j = 0; j < p->vertical_lines; j++) {
		double x = x0 + (j + 0.5) * l->strip_w_mm / p->vertical_lines;

		paint_line(pt, "vline", x, y0, x, y1, lw);
	}
	if (p->heading_mark == CATACAL_HEADING_DOUBLE) {
		/* the heading mark beside line 0, on its LEFT: wrapped printed side in, the
		 * mirror reads the page from inside the tube, where the page's left is the
		 * direction of increasing azimuth (towards line 1 of R_w) */
		double x = x0 + (0.5 - CATACAL_HEADING_OFFSET) * l->cell_mm;

		paint_line(pt, "heading", x, y0, x, y1, CATACAL_HEADING_WIDTH * lw);
	}
	for (i = 0; i < p->horizontal_lines; i++) {
		double y = y0 + p->margin_mm + i * p->spacing_mm;

		paint_line(pt, "hline", x0, y, seam, y, lw);
	}

	/*
	 * The glue tab: the seam line lies entirely on the tab (from the seam rightwards), so
	 * nothing of it shows on the strip's last cell once the strip's left end covers it.
	 */
	paint_rect(pt, "seam", seam, y0, THIN, l->band_h_mm);
	for (i = 0; i < p->horizontal_lines; i++) {
		double y = y0 + p->margin_mm + i * p->spacing_mm;

		paint_line(pt, "tab-mark", seam, y, right, y, THIN);
	}

	/* corner marks on the cut lines (left edge, tab's right edge, top, bottom) */
	paint_line(pt, "crop", x0, y0 - CROP, x0, y0 - CROP_GAP, THIN);
	paint_line(pt, "crop", x0, y1 + CROP_GAP, x0, y1 + CROP, THIN);
	paint_line(pt, "crop", right, y0 - CROP, right, y0 - CROP_GAP, THIN);
	paint_line(pt, "crop", right, y1 + CROP_GAP, right, y1 + CROP, THIN);
	paint_line(pt, "crop", x0 - CROP, y0, x0 - CROP_GAP, y0, THIN);
	paint_line(pt, "crop", x0 - CROP, y1, x0 - CROP_GAP, y1, THIN);
	paint_line(pt, "crop", right + CROP_GAP, y0, right + CROP, y0, THIN);
	paint_line(pt, "crop", right + CROP_GAP, y1, right + CROP, y1, THIN);

	/* scale bar: exactly CATACAL_PRINT_SCALE_MM long; ticks below it, end ticks inside */
	paint_rect(pt, "scalebar", bx, by, CATACAL_PRINT_SCALE_MM, BAR_H);
	for (i = 0; i <= 5; i++) {
		double x = bx + i * CATACAL_PRINT_SCALE_MM / 5;

		x += i == 0 ? 0.5 * THIN : i == 5 ? -0.5 * THIN : 0.0;
		paint_line(pt, "tick", x, by + BAR_H, x, by + BAR_H + TICK_LEN, THIN);
	}
	paint_text(pt, "label", bx + CATACAL_PRINT_SCALE_MM + 3.0,
	           by + 0.5 * BAR_H + 0.35 * LABEL_SIZE, LABEL_SIZE, 0, "50 mm");

	caption(p, l->cell_mm, l->tab_mm, cap);
	for (i = 0; i < NCAPTION; i++)
		paint_text(pt, "caption", x0, l->strip_y_mm - CROP + caption_baseline(l->band_h_mm, i),
		           i == 0 ? TITLE_SIZE : TEXT_SIZE, i == 0, cap[i]);
}

static void write_svg(struct sbuf *out, const struct catacal_pattern *p,
                      const struct catacal_print_layout *l)
{
	struct painter pt = {CATACAL_PRINT_SVG, l->page_h_mm, out};
	char w[40], h[40];

	num(w, sizeof w, l->page_w_mm, 7);
	num(h, sizeof h, l->page_h_mm, 7);
	sb_printf(out,
	          "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
	          "<!-- catacal %s: one user unit is 1 mm. Print at 100 %%, check the scale bar. -->\n"
	          "<svg xmlns=\"http://www.w3.org/2000/svg\" version=\"1.1\" width=\"%smm\" "
	          "height=\"%smm\" viewBox=\"0 0 %s %s\">\n"
	          "<title>catacal calibration pattern: %.6g mm glass, %d x %d lines</title>\n"
	          "<rect class=\"paper\" x=\"0\" y=\"0\" width=\"%s\" height=\"%s\" "
	          "fill=\"#fff\"/>\n",
	          CATACAL_VERSION_STRING, w, h, w, h, p->diameter_mm, p->vertical_lines,
	          p->horizontal_lines, w, h);
	paint(&pt, p, l);
	sb_printf(out, "</svg>\n");
}

static void write_ps(struct sbuf *out, const struct catacal_pattern *p,
                     const struct catacal_print_layout *l)
{
	struct painter pt = {CATACAL_PRINT_PS, l->page_h_mm, out};
	char w[40], h[40];

	num(w, sizeof w, l->page_w_mm * PT_PER_MM, 6);
	num(h, sizeof h, l->page_h_mm * PT_PER_MM, 6);
	sb_printf(out,
	          "%%!PS-Adobe-3.0\n"
	          "%%%%Title: catacal calibration pattern (%.6g mm glass, %d x %d lines)\n"
	          "%%%%Creator: catacal %s\n"
	          "%%%%BoundingBox: 0 0 %.0f %.0f\n"
	          "%%%%HiResBoundingBox: 0 0 %s %s\n"
	          "%%%%DocumentMedia: catacal %s %s 0 () ()\n"
	          "%%%%DocumentNeededResources: font Helvetica Helvetica-Bold\n"
	          "%%%%LanguageLevel: 2\n"
	          "%%%%Pages: 1\n"
	          "%%%%EndComments\n"
	          "%% Units are points (72 per inch, 72 / 25.4 per mm). Print at 100 %%, check the\n"
	          "%% scale bar: it must measure 50 mm.\n"
	          "%%%%BeginSetup\n"
	          "<< /PageSize [%s %s] >> setpagedevice\n"
	          "%%%%EndSetup\n"
	          "%%%%Page: 1 1\n"
	          "0 setgray\n",
	          p->diameter_mm, p->vertical_lines, p->horizontal_lines, CATACAL_VERSION_STRING,
	          ceil(l->page_w_mm * PT_PER_MM), ceil(l->page_h_mm * PT_PER_MM), w, h, w, h, w, h);
	paint(&pt, p, l);
	sb_printf(out, "showpage\n%%%%Trailer\n%%%%EOF\n");
}

/*
 * PDF 1.4 by hand: catalog, page tree, one page, its content stream (uncompressed), the
 * two standard fonts it names (never embedded: every PDF reader has them), an info
 * dictionary, then the cross-reference table, whose entries are exactly 20 bytes each.
 */
static void write_pdf(struct sbuf *out, const struct catacal_pattern *p,
                      const struct catacal_print_layout *l)
{
	enum { NOBJ = 8 }; /* objects 1 .. 7 and the free entry 0 */
	struct sbuf content = {0};
	struct painter pt = {CATACAL_PRINT_PDF, l->page_h_mm, &content};
	size_t offset[NOBJ], xref;
	char w[40], h[40];
	int i;

	paint(&pt, p, l);
	if (content.failed) {
		out->failed = 1;
		free(content.p);
		return;
	}
	num(w, sizeof w, l->page_w_mm * PT_PER_MM, 6);
	num(h, sizeof h, l->page_h_mm * PT_PER_MM, 6);
	/* the binary comment tells transfer programs the file is not plain text */
	sb_printf(out, "%%PDF-1.4\n%%\xe2\xe3\xcf\xd3\n");
	offset[1] = out->len;
	sb_printf(out, "1 0 obj\n<< /Type /Catalog /Pages 2 0 R >>\nendobj\n");
	offset[2] = out->len;
	sb_printf(out, "2 0 obj\n<< /Type /Pages /Kids [3 0 R] /Count 1 >>\nendobj\n");
	offset[3] = out->len;
	sb_printf(out,
	          "3 0 obj\n<< /Type /Page /Parent 2 0 R /MediaBox [0 0 %s %s]\n"
	          "   /Resources << /Font << /F1 5 0 R /F2 6 0 R >> >> /Contents 4 0 R >>\n"
	          "endobj\n",
	          w, h);
	offset[4] = out->len;
	sb_printf(out, "4 0 obj\n<< /Length %zu >>\nstream\n", content.len);
	sb_put(out, content.p ? content.p : "", content.len);
	sb_printf(out, "endstream\nendobj\n");
	offset[5] = out->len;
	sb_printf(out, "5 0 obj\n<< /Type /Font /Subtype /Type1 /BaseFont /Helvetica "
	               "/Encoding /WinAnsiEncoding >>\nendobj\n");
	offset[6] = out->len;
	sb_printf(out, "6 0 obj\n<< /Type /Font /Subtype /Type1 /BaseFont /Helvetica-Bold "
	               "/Encoding /WinAnsiEncoding >>\nendobj\n");
	free(content.p);
	offset[7] = out->len;
	sb_printf(out,
	          "7 0 obj\n<< /Title (catacal calibration pattern: %.6g mm glass, %d x %d lines) "
	          "/Producer (catacal %s) >>\nendobj\n",
	          p->diameter_mm, p->vertical_lines, p->horizontal_lines, CATACAL_VERSION_STRING);
	xref = out->len;
	sb_printf(out, "xref\n0 %d\n0000000000 65535 f \n", NOBJ);
	for (i = 1; i < NOBJ; i++)
		sb_printf(out, "%010zu 00000 n \n", offset[i]);
	sb_printf(out, "trailer\n<< /Size %d /Root 1 0 R /Info 7 0 R >>\nstartxref\n%zu\n%%%%EOF\n",
	          NOBJ, xref);
}

int catacal_print_make(const struct catacal_pattern *p, const struct catacal_print_options *o,
                       int format, char **data, size_t *len, struct catacal_print_layout *layout,
                       struct catacal_diag *diag)
{
	struct catacal_print_layout l;
	struct sbuf out = {0};
	int rc;

	if (data)
		*data = NULL;
	if (len)
		*len = 0;
	catacal_diag_clear(diag);
	if (!data || !len)
		return catacal_diag_set(diag, CATACAL_E_INVAL, "print: no output buffer");
	if (format < CATACAL_PRINT_SVG || format > CATACAL_PRINT_PDF)
		return catacal_diag_set(diag, CATACAL_E_PRINT, "print: format = %d: not SVG, PS or PDF",
		                        format);
	rc = catacal_print_layout(p, o, &l, diag);
	if (rc)
		return rc;
	if (format == CATACAL_PRINT_SVG)
		write_svg(&out, p, &l);
	else if (format == CATACAL_PRINT_PS)
		write_ps(&out, p, &l);
	else
		write_pdf(&out, p, &l);
	if (out.failed || !out.p) {
		free(out.p);
		return catacal_diag_set(diag, CATACAL_E_NOMEM, "print: out of memory");
	}
	*data = out.p;
	*len = out.len;
	if (layout)
		*layout = l;
	return CATACAL_OK;
}

int catacal_print_write(const char *path, const struct catacal_pattern *p,
                        const struct catacal_print_options *o, int format,
                        struct catacal_diag *diag)
{
	char *data;
	size_t len;
	int rc;

	if (!path || !*path)
		return catacal_diag_set(diag, CATACAL_E_INVAL, "print: no file name");
	rc = catacal_print_make(p, o, format, &data, &len, NULL, diag);
	if (rc) {
		if (diag) {
			char msg[CATACAL_DIAG_MAX];

			snprintf(msg, sizeof msg, "%s", diag->msg);
			catacal_diag_set(diag, rc, "%.80s: %s", path, msg);
		}
		return rc;
	}
	rc = catacal_file_write_atomic(path, data, len, diag);
	free(data);
	return rc;
}
