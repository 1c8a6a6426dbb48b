/*
 * Diagnostics and the `key = value` reader shared by the text formats.
 */
#include <ctype.h>
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "catacal/file.h"
#include "host.h"

int catacal_diag_set(struct catacal_diag *diag, int code, const char *fmt, ...)
{
	va_list ap;

	if (diag) {
		va_start(ap, fmt);
		vsnprintf(diag->msg, sizeof diag->msg, fmt, ap);
		va_end(ap);
	}
	return code;
}

void catacal_diag_clear(struct catacal_diag *diag)
{
	if (diag)
		diag->msg[0] = '\0';
}

void catacal_kv_begin(struct catacal_kv *kv, char *text, const char *name)
{
	kv->name = name ? name : "(text)";
	kv->cursor = text;
	kv->lineno = 0;
	kv->key = NULL;
	kv->value = NULL;
}

static char *trim(char *s)
{
	char *e;

	while (*s && isspace((unsigned char)*s))
		s++;
	e = s + strlen(s);
	while (e > s && isspace((unsigned char)e[-1]))
		*--e = '\0';
	return s;
}

int catacal_kv_next(struct catacal_kv *kv, struct catacal_diag *diag)
{
	while (kv->cursor && *kv->cursor) {
		char *line = kv->cursor, *nl = strchr(line, '\n'), *hash, *eq;

		if (nl) {
			*nl = '\0';
			kv->cursor = nl + 1;
		} else {
			kv->cursor = line + strlen(line);
		}
		kv->lineno++;
		hash = strchr(line, '#');
		if (hash)
			*hash = '\0';
		line = trim(line);
		if (!*line)
			continue;
		eq = strchr(line, '=');
		if (!eq)
			return catacal_diag_set(diag, CATACAL_E_PARSE,
			                        "%s:%d: expected 'key = value', got '%.60s'", kv->name,
			                        kv->lineno, line);
		*eq = '\0';
		kv->key = trim(line);
		kv->value = trim(eq + 1);
		if (!*kv->key)
			return catacal_diag_set(diag, CATACAL_E_PARSE, "%s:%d: empty key before '='",
			                        kv->name, kv->lineno);
		return 1;
	}
	return 0;
}

int catacal_kv_double(const struct catacal_kv *kv, double *out, struct catacal_diag *diag)
{
	char *end;
	double x;

	x = strtod(kv->value, &end);
	if (end == kv->value || *end != '\0')
		return catacal_diag_set(diag, CATACAL_E_PARSE, "%s:%d: %s = '%.40s': not a number",
		                        kv->name, kv->lineno, kv->key, kv->value);
	/* ERANGE with a finite result is an underflow: strtod() gives the nearest double (0
	 * or subnormal), which is what "%.17g" writes and reads back; only overflow is refused */
	if (!isfinite(x))
		return catacal_diag_set(diag, CATACAL_E_PARSE,
		                        "%s:%d: %s = '%.40s': not a finite number", kv->name,
		                        kv->lineno, kv->key, kv->value);
	*out = x;
	return CATACAL_OK;
}

int catacal_kv_int(const struct catacal_kv *kv, int lo, int hi, int *out,
                   struct catacal_diag *diag)
{
	char *end;
	long x;

	errno = 0;
	x = strtol(kv->value, &end, 10);
	if (end == kv->value || *end != '\0')
		return catacal_diag_set(diag, CATACAL_E_PARSE, "%s:%d: %s = '%.40s': not an integer",
		                        kv->name, kv->lineno, kv->key, kv->value);
	if (errno == ERANGE || x < lo || x > hi)
		return catacal_diag_set(diag, CATACAL_E_RANGE, "%s:%d: %s = %.40s: must be %d .. %d",
		                        kv->name, kv->lineno, kv->key, kv->value, lo, hi);
	*out = (int)x;
	return CATACAL_OK;
}

int catacal_kv_version(const struct catacal_kv *kv, const char *format, int supported,
                       int *version, struct catacal_diag *diag)
{
	int rc = catacal_kv_int(kv, 1, 1000000, version, diag);

	if (rc == CATACAL_OK && *version > supported)
		rc = catacal_diag_set(diag, CATACAL_E_VERSION,
		                      "%s:%d: %s format version %d is newer than this library's %d",
		                      kv->name, kv->lineno, format, *version, supported);
	return rc;
}

int catacal_text_read(const char *path, size_t max_len, char **text, struct catacal_diag *diag)
{
	size_t len;
	int rc = catacal_file_read_all(path, max_len, text, &len, diag);

	if (rc)
		return rc;
	if (strlen(*text) != len) {
		size_t at = strlen(*text);

		free(*text);
		*text = NULL;
		return catacal_diag_set(diag, CATACAL_E_PARSE, "%s: contains a NUL byte at byte %zu",
		                        path, at);
	}
	return CATACAL_OK;
}
