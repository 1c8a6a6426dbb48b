/*
 * The `*.corners` text format (catacal/corners.h, DESIGN.md 6): planar board corners of
 * many views, in and out.
 */
#include <errno.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "catacal/corners.h"
#include "catacal/file.h"
#include "catacal/image.h"
#include "host.h"

#define CORNERS_MAX_FILE ((size_t)64 << 20)

enum { H_COLS, H_ROWS, H_SQUARE, H_WIDTH, H_HEIGHT, H_VIEWS, H_N };

static const char *const header_keys[H_N] = {
	"board_cols", "board_rows", "square_mm", "image_width", "image_height", "views",
};

/* A name the format can carry: non-empty, fits, no '#', no control byte, no blank at
 * either end (the reader trims values and cuts comments). */
static const char *name_problem(const char *name)
{
	size_t len = strnlen(name, CATACAL_CORNERS_NAME_MAX), k;

	if (len == 0)
		return "is empty";
	if (len >= CATACAL_CORNERS_NAME_MAX)
		return "is too long (255 bytes at most)";
	for (k = 0; k < len; k++) {
		unsigned char c = (unsigned char)name[k];

		if (c == '#')
			return "contains '#' (a comment in the file)";
		if (c < 0x20 || c == 0x7f)
			return "contains a control character";
	}
	if (name[0] == ' ' || name[len - 1] == ' ')
		return "begins or ends with a blank";
	return NULL;
}

int catacal_corners_check(const struct catacal_corner_set *s, struct catacal_diag *diag)
{
	unsigned char seen[CATACAL_CORNERS_MAX_SIDE * CATACAL_CORNERS_MAX_SIDE];
	int v, k;

	catacal_diag_clear(diag);
	if (!s)
		return catacal_diag_set(diag, CATACAL_E_INVAL, "corners: no set");
	if (s->cols < 2 || s->cols > CATACAL_CORNERS_MAX_SIDE || s->rows < 2 ||
	    s->rows > CATACAL_CORNERS_MAX_SIDE)
		return catacal_diag_set(diag, CATACAL_E_CORNERS_SET,
		                        "corners: board %dx%d: each side must have 2 .. %d inner "
		                        "corners",
		                        s->cols, s->rows, CATACAL_CORNERS_MAX_SIDE);
	if (!(s->square_mm > 0.0) || !isfinite(s->square_mm))
		return catacal_diag_set(diag, CATACAL_E_CORNERS_SET,
		                        "corners: square_mm = %g: must be finite and > 0",
		                        s->square_mm);
	if (s->width < 1 || s->width > CATACAL_IMAGE_MAX_DIM || s->height < 1 ||
	    s->height > CATACAL_IMAGE_MAX_DIM)
		return catacal_diag_set(diag, CATACAL_E_CORNERS_SET,
		                        "corners: image %dx%d: sides must be 1 .. %d", s->width,
		                        s->height, CATACAL_IMAGE_MAX_DIM);
	if (s->nviews < 0 || s->nviews > CATACAL_CORNERS_MAX_VIEWS || (s->nviews > 0 && !s->views))
		return catacal_diag_set(diag, CATACAL_E_CORNERS_SET,
		                        "corners: %d views: must be 0 .. %d with an array",
		                        s->nviews, CATACAL_CORNERS_MAX_VIEWS);
	for (v = 0; v < s->nviews; v++) {
		const struct catacal_corner_view *w = &s->views[v];
		const char *why = name_problem(w->image);

		if (why)
			return catacal_diag_set(diag, CATACAL_E_CORNERS_SET,
			                        "corners: view %d: the image name %s", v + 1, why);
		if (w->n < 0 || w->n > s->cols * s->rows || (w->n > 0 && !w->corners))
			return catacal_diag_set(diag, CATACAL_E_CORNERS_SET,
			                        "corners: view %d (%s): %d corners: must be 0 .. %d "
			                        "with an array",
			                        v + 1, w->image, w->n, s->cols * s->rows);
		memset(seen, 0, sizeof seen);
		for (k = 0; k < w->n; k++) {
			const struct catacal_corner *c = &w->corners[k];

			if (c->i < 0 || c->i >= s->cols || c->j < 0 || c->j >= s->rows)
				return catacal_diag_set(diag, CATACAL_E_CORNERS_SET,
				                        "corners: view %d (%s), corner %d: index (%d, %d) "
				                        "outside the %dx%d board",
				                        v + 1, w->image, k + 1, c->i, c->j, s->cols,
				                        s->rows);
			if (seen[c->j * s->cols + c->i]++)
				return catacal_diag_set(diag, CATACAL_E_CORNERS_SET,
				                        "corners: view %d (%s), corner %d: index (%d, %d) "
				                        "given twice",
				                        v + 1, w->image, k + 1, c->i, c->j);
			if (!(c->u >= -0.5 && c->u <= s->width - 0.5 && c->v >= -0.5 &&
			      c->v <= s->height - 0.5))
				return catacal_diag_set(diag, CATACAL_E_CORNERS_SET,
				                        "corners: view %d (%s), corner (%d, %d) at (%.6g, "
				                        "%.6g) px: not finite or outside the %dx%d image",
				                        v + 1, w->image, c->i, c->j, c->u, c->v, s->width,
				                        s->height);
			if (!(c->sigma >= 0.0) || !isfinite(c->sigma))
				return catacal_diag_set(diag, CATACAL_E_CORNERS_SET,
				                        "corners: view %d (%s), corner (%d, %d): sigma = "
				                        "%g: must be finite and >= 0",
				                        v + 1, w->image, c->i, c->j, c->sigma);
		}
	}
	return CATACAL_OK;
}

void catacal_corners_free(struct catacal_corner_set *s)
{
	int v;

	if (!s)
		return;
	for (v = 0; s->views && v < s->nviews; v++)
		free(s->views[v].corners);
	free(s->views);
	memset(s, 0, sizeof *s);
}

/* Split @p text at blanks into at most @p max tokens (modified in place); the count, or
 * max + 1 when there are more. */
static int split(char *text, char **tok, int max)
{
	int n = 0;

	for (;;) {
		while (*text == ' ' || *text == '\t' || *text == '\r')
			text++;
		if (!*text)
			return n;
		if (n == max)
			return max + 1;
		tok[n++] = text;
		while (*text && *text != ' ' && *text != '\t' && *text != '\r')
			text++;
		if (*text)
			*text++ = '\0';
	}
}

static int token_int(const char *t, int *out)
{
	char *end;
	long x;

	errno = 0;
	x = strtol(t, &end, 10);
	if (end == t || *end || errno == ERANGE || x < INT32_MIN || x > INT32_MAX)
		return 0;
	*out = (int)x;
	return 1;
}

static int token_double(const char *t, double *out)
{
	char *end;
	double x = strtod(t, &end);

	if (end == t || *end || !isfinite(x))
		return 0;
	*out = x;
	return 1;
}

/* One `corner = i j u v [sigma]` line into view @p w, checked against the header. */
static int parse_corner(struct catacal_kv *kv, const struct catacal_corner_set *s,
                        struct catacal_corner_view *w, unsigned char *seen,
                        struct catacal_diag *diag)
{
	struct catacal_corner c;
	char *tok[5];
	int n = split(kv->value, tok, 5);

	c.sigma = 0.0;
	if ((n != 4 && n != 5) || !token_int(tok[0], &c.i) || !token_int(tok[1], &c.j) ||
	    !token_double(tok[2], &c.u) || !token_double(tok[3], &c.v) ||
	    (n == 5 && !token_double(tok[4], &c.sigma)))
		return catacal_diag_set(diag, CATACAL_E_PARSE,
		                        "%s:%d: expected 'corner = i j u v [sigma]': two integers "
		                        "and two or three finite numbers",
		                        kv->name, kv->lineno);
	if (c.i < 0 || c.i >= s->cols || c.j < 0 || c.j >= s->rows)
		return catacal_diag_set(diag, CATACAL_E_RANGE,
		                        "%s:%d: corner (%d, %d) is outside the %dx%d board "
		                        "(i 0 .. %d, j 0 .. %d)",
		                        kv->name, kv->lineno, c.i, c.j, s->cols, s->rows,
		                        s->cols - 1, s->rows - 1);
	if (seen[c.j * s->cols + c.i]++)
		return catacal_diag_set(diag, CATACAL_E_RANGE,
		                        "%s:%d: corner (%d, %d) given twice in view '%s'", kv->name,
		                        kv->lineno, c.i, c.j, w->image);
	if (!(c.u >= -0.5 && c.u <= s->width - 0.5 && c.v >= -0.5 && c.v <= s->height - 0.5))
		return catacal_diag_set(diag, CATACAL_E_RANGE,
		                        "%s:%d: corner (%d, %d) at (%.6g, %.6g) px is outside the "
		                        "declared %dx%d image",
		                        kv->name, kv->lineno, c.i, c.j, c.u, c.v, s->width,
		                        s->height);
	if (n == 5 && !(c.sigma >= 0.0))
		return catacal_diag_set(diag, CATACAL_E_RANGE,
		                        "%s:%d: corner (%d, %d): sigma = %g px must be >= 0",
		                        kv->name, kv->lineno, c.i, c.j, c.sigma);
	w->corners[w->n++] = c;
	return CATACAL_OK;
}

int catacal_corners_parse(const char *text, const char *name, struct catacal_corner_set *s,
                          struct catacal_diag *diag)
{
	unsigned char seen[CATACAL_CORNERS_MAX_SIDE * CATACAL_CORNERS_MAX_SIDE];
	struct catacal_corner_set out;
	struct catacal_kv kv;
	struct catacal_corner_view *w = NULL; /* the view being read */
	int have[H_N] = {0}, lines[H_N] = {0};
	int vals[H_N] = {0};
	int rc, k, version = 0, declared = -1; /* corners announced for w, -1 before its line */
	char *copy;

	catacal_diag_clear(diag);
	if (!text || !s)
		return catacal_diag_set(diag, CATACAL_E_INVAL, "corners: no text or no output");
	memset(s, 0, sizeof *s);
	memset(&out, 0, sizeof out);
	name = name ? name : "(corners)";
	copy = strdup(text);
	if (!copy)
		return catacal_diag_set(diag, CATACAL_E_NOMEM, "%s: out of memory", name);
	catacal_kv_begin(&kv, copy, name);
	while ((rc = catacal_kv_next(&kv, diag)) == 1) {
		if (!version && strcmp(kv.key, "catacal_corners") != 0) {
			rc = catacal_diag_set(diag, CATACAL_E_VERSION,
			                      "%s:%d: the first key must be 'catacal_corners = %d'", name,
			                      kv.lineno, CATACAL_CORNERS_FILE_VERSION);
			goto fail;
		}
		if (strcmp(kv.key, "catacal_corners") == 0) {
			if (version) {
				rc = catacal_diag_set(diag, CATACAL_E_KEY, "%s:%d: version given twice",
				                      name, kv.lineno);
				goto fail;
			}
			rc = catacal_kv_version(&kv, "corners", CATACAL_CORNERS_FILE_VERSION, &version,
			                        diag);
			if (rc)
				goto fail;
			continue;
		}
		for (k = 0; k < H_N; k++)
			if (strcmp(kv.key, header_keys[k]) == 0)
				break;
		if (k < H_N) {
			if (have[k]) {
				rc = catacal_diag_set(diag, CATACAL_E_KEY,
				                      "%s:%d: '%s' given twice (first on line %d)", name,
				                      kv.lineno, kv.key, lines[k]);
				goto fail;
			}
			if (w) {
				rc = catacal_diag_set(diag, CATACAL_E_KEY,
				                      "%s:%d: '%s' after the first view: the board and "
				                      "image keys come first",
				                      name, kv.lineno, kv.key);
				goto fail;
			}
			have[k] = 1;
			lines[k] = kv.lineno;
			if (k == H_SQUARE) {
				rc = catacal_kv_double(&kv, &out.square_mm, diag);
				if (!rc && !(out.square_mm > 0.0))
					rc = catacal_diag_set(diag, CATACAL_E_RANGE,
					                      "%s:%d: square_mm = %.40s: must be > 0", name,
					                      kv.lineno, kv.value);
			} else if (k == H_COLS || k == H_ROWS) {
				rc = catacal_kv_int(&kv, 2, CATACAL_CORNERS_MAX_SIDE, &vals[k], diag);
			} else if (k == H_VIEWS) {
				rc = catacal_kv_int(&kv, 0, CATACAL_CORNERS_MAX_VIEWS, &vals[k], diag);
			} else {
				rc = catacal_kv_int(&kv, 1, CATACAL_IMAGE_MAX_DIM, &vals[k], diag);
			}
			if (rc)
				goto fail;
			continue;
		}
		if (strcmp(kv.key, "view") == 0) {
			const char *why;

			for (k = 0; k < H_N; k++)
				if (!have[k]) {
					rc = catacal_diag_set(diag, CATACAL_E_KEY,
					                      "%s:%d: '%s' must come before the first view",
					                      name, kv.lineno, header_keys[k]);
					goto fail;
				}
			if (!out.views) {
				out.cols = vals[H_COLS];
				out.rows = vals[H_ROWS];
				out.width = vals[H_WIDTH];
				out.height = vals[H_HEIGHT];
				out.views = calloc((size_t)(vals[H_VIEWS] > 0 ? vals[H_VIEWS] : 1),
				                   sizeof *out.views);
				if (!out.views) {
					rc = catacal_diag_set(diag, CATACAL_E_NOMEM, "%s: out of memory", name);
					goto fail;
				}
			}
			if (w && declared < 0) {
				rc = catacal_diag_set(diag, CATACAL_E_KEY,
				                      "%s:%d: view '%s' has no 'corners =' line", name,
				                      kv.lineno, w->image);
				goto fail;
			}
			if (w && w->n < declared) {
				rc = catacal_diag_set(diag, CATACAL_E_TRUNCATED,
				                      "%s:%d: view '%s' has %d corners, 'corners' says %d",
				                      name, kv.lineno, w->image, w->n, declared);
				goto fail;
			}
			if (out.nviews >= vals[H_VIEWS]) {
				rc = catacal_diag_set(diag, CATACAL_E_RANGE,
				                      "%s:%d: more views than views = %d", name, kv.lineno,
				                      vals[H_VIEWS]);
				goto fail;
			}
			why = name_problem(kv.value);
			if (why) {
				rc = catacal_diag_set(diag, CATACAL_E_PARSE,
				                      "%s:%d: the view's image name %s", name, kv.lineno, why);
				goto fail;
			}
			w = &out.views[out.nviews++];
			strcpy(w->image, kv.value);
			declared = -1;
			continue;
		}
		if (strcmp(kv.key, "corners") == 0) {
			if (!w || declared >= 0) {
				rc = catacal_diag_set(diag, CATACAL_E_KEY,
				                      "%s:%d: 'corners' must follow a 'view =' line, once",
				                      name, kv.lineno);
				goto fail;
			}
			rc = catacal_kv_int(&kv, 0, out.cols * out.rows, &declared, diag);
			if (rc)
				goto fail;
			if (declared > 0) {
				w->corners = calloc((size_t)declared, sizeof *w->corners);
				if (!w->corners) {
					rc = catacal_diag_set(diag, CATACAL_E_NOMEM, "%s: out of memory", name);
					goto fail;
				}
			}
			memset(seen, 0, sizeof seen);
			continue;
		}
		if (strcmp(kv.key, "corner") == 0) {
			if (!w || declared < 0) {
				rc = catacal_diag_set(diag, CATACAL_E_KEY,
				                      "%s:%d: 'corner' before a view's 'corners =' line",
				                      name, kv.lineno);
				goto fail;
			}
			if (w->n >= declared) {
				rc = catacal_diag_set(diag, CATACAL_E_RANGE,
				                      "%s:%d: view '%s' has more corners than corners = %d",
				                      name, kv.lineno, w->image, declared);
				goto fail;
			}
			rc = parse_corner(&kv, &out, w, seen, diag);
			if (rc)
				goto fail;
			continue;
		}
		rc = catacal_diag_set(diag, CATACAL_E_KEY, "%s:%d: unknown key '%.40s'", name,
		                      kv.lineno, kv.key);
		goto fail;
	}
	if (rc < 0)
		goto fail;
	if (!version) {
		rc = catacal_diag_set(diag, CATACAL_E_VERSION, "%s: no 'catacal_corners = %d' line",
		                      name, CATACAL_CORNERS_FILE_VERSION);
		goto fail;
	}
	for (k = 0; k < H_N; k++)
		if (!have[k]) {
			rc = catacal_diag_set(diag, CATACAL_E_KEY, "%s: missing key '%s'", name,
			                      header_keys[k]);
			goto fail;
		}
	if (w && declared < 0) {
		rc = catacal_diag_set(diag, CATACAL_E_TRUNCATED,
		                      "%s: view '%s' has no 'corners =' line", name, w->image);
		goto fail;
	}
	if (w && w->n < declared) {
		rc = catacal_diag_set(diag, CATACAL_E_TRUNCATED,
		                      "%s: view '%s' has %d corners, 'corners' says %d", name,
		                      w->image, w->n, declared);
		goto fail;
	}
	if (out.nviews != vals[H_VIEWS]) {
		rc = catacal_diag_set(diag, CATACAL_E_TRUNCATED, "%s: %d views, 'views' says %d",
		                      name, out.nviews, vals[H_VIEWS]);
		goto fail;
	}
	out.cols = vals[H_COLS];
	out.rows = vals[H_ROWS];
	out.width = vals[H_WIDTH];
	out.height = vals[H_HEIGHT];
	if (out.nviews == 0) {
		free(out.views);
		out.views = NULL;
	}
	free(copy);
	*s = out;
	return CATACAL_OK;
fail:
	free(copy);
	catacal_corners_free(&out);
	return rc;
}

int catacal_corners_read(const char *path, struct catacal_corner_set *s,
                         struct catacal_diag *diag)
{
	char *text;
	int rc;

	catacal_diag_clear(diag);
	if (!s)
		return catacal_diag_set(diag, CATACAL_E_INVAL, "corners: no output");
	memset(s, 0, sizeof *s);
	rc = catacal_text_read(path, CORNERS_MAX_FILE, &text, diag);
	if (rc)
		return rc;
	rc = catacal_corners_parse(text, path, s, diag);
	free(text);
	return rc;
}

int catacal_corners_write(const char *path, const struct catacal_corner_set *s,
                          struct catacal_diag *diag)
{
	char *buf = NULL;
	size_t len = 0;
	FILE *f;
	int rc, v, k;

	catacal_diag_clear(diag);
	if (!path)
		return catacal_diag_set(diag, CATACAL_E_INVAL, "corners: no path");
	rc = catacal_corners_check(s, diag);
	if (rc) {
		char why[CATACAL_DIAG_MAX];

		snprintf(why, sizeof why, "%s", diag ? diag->msg : "");
		return catacal_diag_set(diag, rc, "%s: nothing written: %.240s", path, why);
	}
	f = open_memstream(&buf, &len);
	if (!f)
		return catacal_diag_set(diag, CATACAL_E_NOMEM, "%s: out of memory", path);
	fprintf(f, "# catacal planar board corners (catacal/corners.h): board corner (i, j) is at\n"
	           "# (i, j) * square_mm on the board; u v in px, origin at the top-left pixel's "
	           "centre\n");
	fprintf(f, "catacal_corners = %d\n", CATACAL_CORNERS_FILE_VERSION);
	fprintf(f, "board_cols = %d\nboard_rows = %d\nsquare_mm = %.17g\n", s->cols, s->rows,
	        s->square_mm);
	fprintf(f, "image_width = %d\nimage_height = %d\nviews = %d\n", s->width, s->height,
	        s->nviews);
	for (v = 0; v < s->nviews; v++) {
		const struct catacal_corner_view *w = &s->views[v];

		fprintf(f, "view = %s\ncorners = %d\n", w->image, w->n);
		for (k = 0; k < w->n; k++) {
			const struct catacal_corner *c = &w->corners[k];

			if (c->sigma > 0.0)
				fprintf(f, "corner = %d %d %.17g %.17g %.17g\n", c->i, c->j, c->u, c->v,
				        c->sigma);
			else
				fprintf(f, "corner = %d %d %.17g %.17g\n", c->i, c->j, c->u, c->v);
		}
	}
	if (fclose(f) != 0 || !buf) {
		free(buf);
		return catacal_diag_set(diag, CATACAL_E_NOMEM, "%s: out of memory", path);
	}
	rc = catacal_file_write_atomic(path, buf, len, diag);
	free(buf);
	return rc;
}
