/*
 * The `*.pattern` text format (DESIGN.md 6).
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "catacal/file.h"
#include "catacal/pattern.h"
#include "host.h"

enum {
	K_VERSION, K_DIAMETER, K_VLINES, K_HLINES, K_SPACING, K_WIDTH, K_TOP, K_MARGIN,
	K_WALL, K_WALL_INDEX, K_FACE, K_HEADING, K_N
};

static const char *const pattern_keys[K_N] = {
	"catacal_pattern", "diameter_mm",   "vertical_lines", "horizontal_lines",
	"spacing_mm",      "line_width_mm", "top_z_mm",       "margin_mm",
	"wall_mm",         "wall_index",    "print_face",     "heading_mark",
};

int catacal_pattern_parse(const char *text, const char *name, struct catacal_pattern *p,
                          struct catacal_diag *diag)
{
	struct catacal_kv kv;
	struct catacal_pattern out;
	int seen[K_N] = {0}, lines[K_N] = {0};
	char *copy;
	int rc, i, k, version = 0;

	catacal_diag_clear(diag);
	if (!text || !p)
		return catacal_diag_set(diag, CATACAL_E_INVAL, "pattern: no text");
	name = name ? name : "(pattern)";
	copy = strdup(text);
	if (!copy)
		return catacal_diag_set(diag, CATACAL_E_NOMEM, "%s: out of memory", name);
	catacal_pattern_default(&out);
	catacal_kv_begin(&kv, copy, name);
	while ((rc = catacal_kv_next(&kv, diag)) == 1) {
		for (k = 0; k < K_N; k++)
			if (strcmp(kv.key, pattern_keys[k]) == 0)
				break;
		if (k == K_N) {
			rc = catacal_diag_set(diag, CATACAL_E_KEY, "%s:%d: unknown key '%.40s'", name,
			                      kv.lineno, kv.key);
			goto out;
		}
		if (seen[k]) {
			rc = catacal_diag_set(diag, CATACAL_E_KEY,
			                      "%s:%d: '%s' given twice (first on line %d)", name,
			                      kv.lineno, kv.key, lines[k]);
			goto out;
		}
		if (k != K_VERSION && !seen[K_VERSION]) {
			rc = catacal_diag_set(diag, CATACAL_E_VERSION,
			                      "%s:%d: the first key must be 'catacal_pattern = %d'", name,
			                      kv.lineno, CATACAL_PATTERN_FILE_VERSION);
			goto out;
		}
		seen[k] = 1;
		lines[k] = kv.lineno;
		switch (k) {
		case K_VERSION:
			rc = catacal_kv_version(&kv, "pattern", CATACAL_PATTERN_FILE_VERSION, &version,
			                        diag);
			break;
		case K_DIAMETER: rc = catacal_kv_double(&kv, &out.diameter_mm, diag); break;
		case K_VLINES:
			rc = catacal_kv_int(&kv, 3, CATACAL_PATTERN_MAX_VLINES, &out.vertical_lines, diag);
			break;
		case K_HLINES:
			rc = catacal_kv_int(&kv, 1, CATACAL_PATTERN_MAX_HLINES, &out.horizontal_lines,
			                    diag);
			break;
		case K_SPACING: rc = catacal_kv_double(&kv, &out.spacing_mm, diag); break;
		case K_WIDTH: rc = catacal_kv_double(&kv, &out.line_width_mm, diag); break;
		case K_TOP: rc = catacal_kv_double(&kv, &out.top_z_mm, diag); break;
		case K_MARGIN: rc = catacal_kv_double(&kv, &out.margin_mm, diag); break;
		case K_WALL: rc = catacal_kv_double(&kv, &out.wall_mm, diag); break;
		case K_WALL_INDEX: rc = catacal_kv_double(&kv, &out.wall_index, diag); break;
		case K_FACE:
			rc = CATACAL_OK;
			if (strcmp(kv.value, "outer") == 0)
				out.print_face = CATACAL_PRINT_OUTER;
			else if (strcmp(kv.value, "inner") == 0)
				out.print_face = CATACAL_PRINT_INNER;
			else
				rc = catacal_diag_set(diag, CATACAL_E_RANGE,
				                      "%s:%d: print_face = '%.40s': expected 'outer' (the "
				                      "print on the tube's outer face, seen through the "
				                      "glass) or 'inner'",
				                      name, kv.lineno, kv.value);
			break;
		case K_HEADING:
			rc = CATACAL_OK;
			if (strcmp(kv.value, "none") == 0)
				out.heading_mark = CATACAL_HEADING_NONE;
			else if (strcmp(kv.value, "double") == 0)
				out.heading_mark = CATACAL_HEADING_DOUBLE;
			else
				rc = catacal_diag_set(diag, CATACAL_E_RANGE,
				                      "%s:%d: heading_mark = '%.40s': expected 'none' or "
				                      "'double' (line 0 doubled by a thinner line a third "
				                      "of a spacing towards line 1)",
				                      name, kv.lineno, kv.value);
			break;
		}
		if (rc)
			goto out;
	}
	if (rc < 0)
		goto out;
	if (!seen[K_VERSION]) {
		rc = catacal_diag_set(diag, CATACAL_E_VERSION, "%s: no 'catacal_pattern = %d' line",
		                      name, CATACAL_PATTERN_FILE_VERSION);
		goto out;
	}
	for (i = K_DIAMETER; i <= K_WIDTH; i++)
		if (!seen[i]) {
			rc = catacal_diag_set(diag, CATACAL_E_KEY, "%s: missing key '%s'", name,
			                      pattern_keys[i]);
			goto out;
		}
	if ((seen[K_WALL] || seen[K_WALL_INDEX]) && out.diameter_mm > 0.0 &&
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

int catacal_pattern_format(FILE *f, const struct catacal_pattern *p)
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

int catacal_pattern_is_key(const char *key)
{
	int k;

	for (k = 0; k < K_N; k++)
		if (strcmp(key, pattern_keys[k]) == 0)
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
	rc = catacal_pattern_format(f, p);
	if (fclose(f) != 0 || !buf || rc) {
		free(buf);
		return catacal_diag_set(diag, CATACAL_E_NOMEM, "%s: out of memory", path);
	}
	rc = catacal_file_write_atomic(path, buf, len, diag);
	free(buf);
	return rc;
}
