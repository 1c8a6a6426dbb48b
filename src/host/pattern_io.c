/*
 * The `*.pattern` text format (DESIGN.md 6).
 */
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "catacal/file.h"
#include "catacal/pattern.h"
#include "host.h"

/* print_face = outer | inner */
static int parse_face(const struct catacal_kv *kv, const struct catacal_kv_key *key, void *target,
                      void *user, struct catacal_diag *diag)
{
	struct catacal_pattern *p = target;

	(void)key;
	(void)user;
	if (strcmp(kv->value, "outer") == 0)
		p->print_face = CATACAL_PRINT_OUTER;
	else if (strcmp(kv->value, "inner") == 0)
		p->print_face = CATACAL_PRINT_INNER;
	else
		return catacal_diag_set(diag, CATACAL_E_RANGE,
		                        "%s:%d: print_face = '%.40s': expected 'outer' (the print on "
		                        "the tube's outer face, seen through the glass) or 'inner'",
		                        kv->name, kv->lineno, kv->value);
	return CATACAL_OK;
}

/* heading_mark = none | double */
static int parse_heading(const struct catacal_kv *kv, const struct catacal_kv_key *key,
                         void *target, void *user, struct catacal_diag *diag)
{
	struct catacal_pattern *p = target;

	(void)key;
	(void)user;
	if (strcmp(kv->value, "none") == 0)
		p->heading_mark = CATACAL_HEADING_NONE;
	else if (strcmp(kv->value, "double") == 0)
		p->heading_mark = CATACAL_HEADING_DOUBLE;
	else
		return catacal_diag_set(diag, CATACAL_E_RANGE,
		                        "%s:%d: heading_mark = '%.40s': expected 'none' or 'double' "
		                        "(line 0 doubled by a thinner line a third of a spacing "
		                        "towards line 1)",
		                        kv->name, kv->lineno, kv->value);
	return CATACAL_OK;
}

/* The keys, in the order of a written file; a new key is one enum name and one entry. */
enum {
	K_VERSION, K_DIAMETER, K_VLINES, K_HLINES, K_SPACING, K_WIDTH, K_TOP, K_MARGIN,
	K_WALL, K_WALL_INDEX, K_FACE, K_HEADING, K_N
};

#define OFF(f) offsetof(struct catacal_pattern, f)
#define REQ CATACAL_KV_REQUIRED

static const struct catacal_kv_key pattern_keys[K_N] = {
	[K_VERSION] = {.name = "catacal_pattern", .type = CATACAL_KV_VERSION},
	[K_DIAMETER] = {.name = "diameter_mm", .type = CATACAL_KV_DOUBLE, .offset = OFF(diameter_mm),
	                .flags = REQ},
	[K_VLINES] = {.name = "vertical_lines", .type = CATACAL_KV_INT,
	              .offset = OFF(vertical_lines), .lo = 3, .hi = CATACAL_PATTERN_MAX_VLINES,
	              .flags = REQ},
	[K_HLINES] = {.name = "horizontal_lines", .type = CATACAL_KV_INT,
	              .offset = OFF(horizontal_lines), .lo = 1, .hi = CATACAL_PATTERN_MAX_HLINES,
	              .flags = REQ},
	[K_SPACING] = {.name = "spacing_mm", .type = CATACAL_KV_DOUBLE, .offset = OFF(spacing_mm),
	               .flags = REQ},
	[K_WIDTH] = {.name = "line_width_mm", .type = CATACAL_KV_DOUBLE,
	             .offset = OFF(line_width_mm), .flags = REQ},
	[K_TOP] = {.name = "top_z_mm", .type = CATACAL_KV_DOUBLE, .offset = OFF(top_z_mm)},
	[K_MARGIN] = {.name = "margin_mm", .type = CATACAL_KV_DOUBLE, .offset = OFF(margin_mm)},
	[K_WALL] = {.name = "wall_mm", .type = CATACAL_KV_DOUBLE, .offset = OFF(wall_mm)},
	[K_WALL_INDEX] = {.name = "wall_index", .type = CATACAL_KV_DOUBLE, .offset = OFF(wall_index)},
	[K_FACE] = {.name = "print_face", .type = CATACAL_KV_CUSTOM, .parse = parse_face},
	[K_HEADING] = {.name = "heading_mark", .type = CATACAL_KV_CUSTOM, .parse = parse_heading},
};

#undef REQ
#undef OFF

static const struct catacal_kv_table pattern_table = {
	.format = "pattern",
	.version = CATACAL_PATTERN_FILE_VERSION,
	.keys = pattern_keys,
	.nkeys = K_N,
	.lookup_first = 1,
};

int catacal_pattern_parse(const char *text, const char *name, struct catacal_pattern *p,
                          struct catacal_diag *diag)
{
	struct catacal_pattern out;
	int lines[K_N];
	char *copy;
	int rc;

	catacal_diag_clear(diag);
	if (!text || !p)
		return catacal_diag_set(diag, CATACAL_E_INVAL, "pattern: no text");
	name = name ? name : "(pattern)";
	copy = strdup(text);
	if (!copy)
		return catacal_diag_set(diag, CATACAL_E_NOMEM, "%s: out of memory", name);
	catacal_pattern_default(&out);
	rc = catacal_kv_read_table(copy, name, &pattern_table, &out, NULL, lines, NULL, diag);
	if (rc)
		goto out;
	/* what single lines cannot tell */
	if ((lines[K_WALL] || lines[K_WALL_INDEX]) && out.diameter_mm > 0.0 &&
	    (!(out.wall_mm >= 0.0) || !(out.wall_mm < 0.5 * out.diameter_mm) ||
	     !(out.wall_index >= 1.0) || !(out.wall_index <= 4.0))) {
		rc = catacal_diag_set(diag, CATACAL_E_PATTERN,
		                      "%s:%d: the glass wall needs 0 <= wall_mm (%g) < the radius "
		                      "(%g mm) and 1 <= wall_index (%g) <= 4",
		                      name, lines[K_WALL] ? lines[K_WALL] : lines[K_WALL_INDEX],
		                      out.wall_mm, 0.5 * out.diameter_mm, out.wall_index);
		goto out;
	}
	if (out.heading_mark != CATACAL_HEADING_NONE && out.diameter_mm > 0.0 &&
	    out.vertical_lines >= 3 && out.line_width_mm > 0.0 && catacal_pattern_check(&out)) {
		struct catacal_pattern plain = out;

		plain.heading_mark = CATACAL_HEADING_NONE;
		if (catacal_pattern_check(&plain) == CATACAL_OK) {
			rc = catacal_diag_set(diag, CATACAL_E_PATTERN,
			                      "%s:%d: heading_mark = double needs a line spacing of at "
			                      "least %g line widths (the mark's line a third of a spacing "
			                      "from line 0, a line width of paper between them)",
			                      name, lines[K_HEADING],
			                      (1.0 + 0.5 * (1.0 + CATACAL_HEADING_WIDTH)) /
			                          CATACAL_HEADING_OFFSET);
			goto out;
		}
	}
	rc = catacal_pattern_check(&out);
	if (rc) {
		rc = catacal_diag_set(diag, rc,
		                      "%s: invalid pattern: lengths must be finite and > 0 (margin "
		                      ">= 0), 3 .. %d vertical and 1 .. %d horizontal lines, line "
		                      "width below the cell sizes",
		                      name, CATACAL_PATTERN_MAX_VLINES, CATACAL_PATTERN_MAX_HLINES);
		goto out;
	}
	*p = out;
	rc = CATACAL_OK;
out:
	free(copy);
	return rc;
}

int catacal_pattern_read(const char *path, struct catacal_pattern *p, struct catacal_diag *diag)
{
	char *text;
	int rc = catacal_text_read(path, 1 << 20, &text, diag);

	if (rc)
		return rc;
	rc = catacal_pattern_parse(text, path, p, diag);
	free(text);
	return rc;
}

int catacal__pattern_format(FILE *f, const struct catacal_pattern *p)
{
	if (fprintf(f,
	            "# catacal cylindrical calibration pattern (lengths in mm)\n"
	            "catacal_pattern = %d\n"
	            "diameter_mm = %.17g\n"
	            "vertical_lines = %d\n"
	            "horizontal_lines = %d\n"
	            "spacing_mm = %.17g\n"
	            "line_width_mm = %.17g\n"
	            "top_z_mm = %.17g\n"
	            "margin_mm = %.17g\n",
	            CATACAL_PATTERN_FILE_VERSION, p->diameter_mm, p->vertical_lines,
	            p->horizontal_lines, p->spacing_mm, p->line_width_mm, p->top_z_mm,
	            p->margin_mm) < 0)
		return CATACAL_E_IO;
	/* the wall keys only when a wall is given: files without one stay as they were */
	if ((p->wall_mm != 0.0 || p->print_face != CATACAL_PRINT_OUTER) &&
	    fprintf(f, "wall_mm = %.17g\nwall_index = %.17g\nprint_face = %s\n", p->wall_mm,
	            p->wall_index, p->print_face == CATACAL_PRINT_INNER ? "inner" : "outer") < 0)
		return CATACAL_E_IO;
	if (p->heading_mark == CATACAL_HEADING_DOUBLE && fprintf(f, "heading_mark = double\n") < 0)
		return CATACAL_E_IO;
	return CATACAL_OK;
}

int catacal__pattern_is_key(const char *key)
{
	int k;

	for (k = 0; k < K_N; k++)
		if (strcmp(key, pattern_keys[k].name) == 0)
			return 1;
	return 0;
}

int catacal_pattern_write(const char *path, const struct catacal_pattern *p,
                          struct catacal_diag *diag)
{
	char *buf = NULL;
	size_t len = 0;
	FILE *f;
	int rc;

	catacal_diag_clear(diag);
	rc = catacal_pattern_check(p);
	if (rc)
		return catacal_diag_set(diag, rc, "%s: refusing to write an invalid pattern",
		                        path ? path : "(null)");
	f = open_memstream(&buf, &len);
	if (!f)
		return catacal_diag_set(diag, CATACAL_E_NOMEM, "%s: out of memory", path);
	rc = catacal__pattern_format(f, p);
	if (fclose(f) != 0 || !buf || rc) {
		free(buf);
		return catacal_diag_set(diag, CATACAL_E_NOMEM, "%s: out of memory", path);
	}
	rc = catacal_file_write_atomic(path, buf, len, diag);
	free(buf);
	return rc;
}
