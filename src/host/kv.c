/*
 * The table-driven `key = value` reader (host.h): the checks every versioned text format
 * shares, done once. A format is a table of keys with designated initialisers; what is
 * left to its reader is the cross-field checks (pairs of keys, a struct's _check()).
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>

#include "host.h"

int catacal_kv_bool(const struct catacal_kv *kv, int *out, struct catacal_diag *diag)
{
	static const char *const on[] = {"yes", "on", "true", "1"};
	static const char *const off[] = {"no", "off", "false", "0"};
	int i;

	for (i = 0; i < 4; i++) {
		if (strcasecmp(kv->value, on[i]) == 0) {
			*out = 1;
			return CATACAL_OK;
		}
		if (strcasecmp(kv->value, off[i]) == 0) {
			*out = 0;
			return CATACAL_OK;
		}
	}
	return catacal_diag_set(diag, CATACAL_E_PARSE, "%s:%d: %s = '%.40s': not yes or no",
	                        kv->name, kv->lineno, kv->key, kv->value);
}

int catacal_kv_string(const struct catacal_kv *kv, char *dst, size_t size,
                      struct catacal_diag *diag)
{
	size_t n = strlen(kv->value);

	if (n == 0)
		return catacal_diag_set(diag, CATACAL_E_PARSE, "%s:%d: %s: empty value", kv->name,
		                        kv->lineno, kv->key);
	if (n >= size)
		return catacal_diag_set(diag, CATACAL_E_RANGE, "%s:%d: %s: longer than %zu characters",
		                        kv->name, kv->lineno, kv->key, size - 1);
	memcpy(dst, kv->value, n + 1);
	return CATACAL_OK;
}

int catacal_kv_double_in(const struct catacal_kv *kv, const struct catacal_kv_key *key,
                         double *out, struct catacal_diag *diag)
{
	double x;
	int rc = catacal_kv_double(kv, &x, diag);

	if (rc)
		return rc;
	if (key->lo < key->hi && (x < key->lo || x > key->hi)) {
		if (isinf(key->hi))
			return catacal_diag_set(diag, CATACAL_E_RANGE, "%s:%d: %s = %s: must be >= %g%s",
			                        kv->name, kv->lineno, kv->key, kv->value, key->lo,
			                        key->hint ? key->hint : "");
		return catacal_diag_set(diag, CATACAL_E_RANGE, "%s:%d: %s = %s: must be %g .. %g%s",
		                        kv->name, kv->lineno, kv->key, kv->value, key->lo, key->hi,
		                        key->hint ? key->hint : "");
	}
	*out = x;
	return CATACAL_OK;
}

/* One line's value into its field. */
static int set_value(const struct catacal_kv_table *t, const struct catacal_kv_key *key,
                     const struct catacal_kv *kv, void *target, void *user, int *version,
                     struct catacal_diag *diag)
{
	char *field = (char *)target + key->offset;
	double lo = key->lo, hi = key->hi;

	if (key->parse)
		return key->parse(kv, key, target, user, diag);
	switch (key->type) {
	case CATACAL_KV_VERSION: return catacal_kv_version(kv, t->format, t->version, version, diag);
	case CATACAL_KV_INT:
		if (!(lo < hi)) {
			lo = -2147483647.0 - 1.0;
			hi = 2147483647.0;
		}
		return catacal_kv_int(kv, (int)lo, (int)hi, (int *)(void *)field, diag);
	case CATACAL_KV_DOUBLE: return catacal_kv_double_in(kv, key, (double *)(void *)field, diag);
	case CATACAL_KV_BOOL: return catacal_kv_bool(kv, (int *)(void *)field, diag);
	case CATACAL_KV_STRING: return catacal_kv_string(kv, field, key->size, diag);
	case CATACAL_KV_CUSTOM: break;
	}
	return catacal_diag_set(diag, CATACAL_E_INVAL, "%s:%d: %s: the reader's table has no parser",
	                        kv->name, kv->lineno, kv->key);
}

int catacal_kv_first_key(const struct catacal_kv *kv, const struct catacal_kv_table *t,
                         struct catacal_diag *diag)
{
	return catacal_diag_set(diag, CATACAL_E_VERSION, "%s:%d: the first key must be '%s = %d'",
	                        kv->name, kv->lineno, t->keys[0].name, t->version);
}

static int find(const struct catacal_kv_table *t, const char *name)
{
	int k;

	for (k = 0; k < t->nkeys; k++)
		if (strcmp(t->keys[k].name, name) == 0)
			return k;
	return -1;
}

int catacal_kv_read_table(char *text, const char *name, const struct catacal_kv_table *t,
                          void *target, void *user, int *lines, int *version,
                          struct catacal_diag *diag)
{
	struct catacal_kv kv;
	const struct catacal_kv_key *vkey = &t->keys[0];
	int rc, k, v = 0;

	for (k = 0; k < t->nkeys; k++)
		lines[k] = 0;
	catacal_kv_begin(&kv, text, name);
	while ((rc = catacal_kv_next(&kv, diag)) == 1) {
		k = find(t, kv.key);
		if (!lines[0] && k != 0 && !(t->lookup_first && k < 0))
			return catacal_kv_first_key(&kv, t, diag);
		if (k < 0) {
			if (!t->other)
				return catacal_diag_set(diag, CATACAL_E_KEY, "%s:%d: unknown key '%.40s'",
				                        kv.name, kv.lineno, kv.key);
			rc = t->other(&kv, target, user, diag);
			if (rc)
				return rc;
			continue;
		}
		if (lines[k] && !(t->keys[k].flags & CATACAL_KV_REPEAT))
			return catacal_diag_set(diag, CATACAL_E_KEY,
			                        "%s:%d: '%s' given twice (first on line %d)", kv.name,
			                        kv.lineno, kv.key, lines[k]);
		lines[k] = kv.lineno;
		rc = set_value(t, &t->keys[k], &kv, target, user, &v, diag);
		if (rc)
			return rc;
	}
	if (rc < 0)
		return rc;
	if (!lines[0])
		return catacal_diag_set(diag, CATACAL_E_VERSION, "%s: no '%s = %d' line", kv.name,
		                        vkey->name, t->version);
	for (k = 1; k < t->nkeys; k++)
		if ((t->keys[k].flags & CATACAL_KV_REQUIRED) && !lines[k])
			return catacal_diag_set(diag, CATACAL_E_KEY, "%s: missing key '%s'", kv.name,
			                        t->keys[k].name);
	if (version)
		*version = v;
	return CATACAL_OK;
}
