/*
 * The table-driven `key = value` reader (src/host/kv.c): each shared check with its exact
 * code and message, in the order the reader makes them, on a small table of every type.
 */
#include <math.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "../src/host/host.h"
#include "testutil.h"

static int user_token; /* what the caller passes as user */

struct target {
	int i, b, reps, other;
	double d, dr, nn;
	char s[8];
};

/* a custom key: counts its lines, refuses "bad" */
static int parse_rep(const struct catacal_kv *kv, const struct catacal_kv_key *key, void *target,
                     void *user, struct catacal_diag *diag)
{
	struct target *t = target;

	(void)key;
	ck_assert_ptr_eq(user, &user_token); /* the caller's pointer comes through */
	if (strcmp(kv->value, "bad") == 0)
		return catacal_diag_set(diag, CATACAL_E_PARSE, "%s:%d: rep: bad", kv->name,
		                        kv->lineno);
	t->reps++;
	return CATACAL_OK;
}

/* keys outside the table: the family x.* is taken, anything else is refused */
static int other(const struct catacal_kv *kv, void *target, void *user,
                 struct catacal_diag *diag)
{
	(void)user;
	if (strncmp(kv->key, "x.", 2) != 0)
		return catacal_diag_set(diag, CATACAL_E_KEY, "%s:%d: not x.*: '%s'", kv->name,
		                        kv->lineno, kv->key);
	((struct target *)target)->other++;
	return CATACAL_OK;
}

enum { K_VERSION, K_I, K_D, K_DR, K_B, K_S, K_REP, K_NN, K_N };

#define OFF(f) offsetof(struct target, f)
static const struct catacal_kv_key keys[K_N] = {
	[K_VERSION] = {.name = "catacal_test", .type = CATACAL_KV_VERSION},
	[K_I] = {.name = "i", .type = CATACAL_KV_INT, .offset = OFF(i), .lo = 1, .hi = 9,
	         .flags = CATACAL_KV_REQUIRED},
	[K_D] = {.name = "d", .type = CATACAL_KV_DOUBLE, .offset = OFF(d)},
	[K_DR] = {.name = "dr", .type = CATACAL_KV_DOUBLE, .offset = OFF(dr), .lo = 0.5, .hi = 2,
	          .hint = " (or rim)"},
	[K_B] = {.name = "b", .type = CATACAL_KV_BOOL, .offset = OFF(b)},
	[K_S] = {.name = "s", .type = CATACAL_KV_STRING, .offset = OFF(s), .size = 8},
	[K_REP] = {.name = "rep", .type = CATACAL_KV_CUSTOM, .parse = parse_rep,
	           .flags = CATACAL_KV_REPEAT},
	[K_NN] = {.name = "nn", .type = CATACAL_KV_DOUBLE, .offset = OFF(nn), .lo = 0,
	          .hi = HUGE_VAL},
};
#undef OFF

static const struct catacal_kv_table table = {
	.format = "test", .version = 2, .keys = keys, .nkeys = K_N};
static const struct catacal_kv_table table_other = {
	.format = "test", .version = 2, .keys = keys, .nkeys = K_N, .other = other};
static const struct catacal_kv_table table_lookup = {
	.format = "test", .version = 2, .keys = keys, .nkeys = K_N, .lookup_first = 1};
static const struct catacal_kv_table *const tables[] = {&table, &table_other, &table_lookup};

#define V "catacal_test = 2\n"

static const struct {
	const char *text, *msg; /* the whole message */
	int code, table;        /* tables[]: 0 plain, 1 with other(), 2 lookup_first */
} bad[] = {
	{"", "t: no 'catacal_test = 2' line", CATACAL_E_VERSION, 0},
	{"# a comment\n\n", "t: no 'catacal_test = 2' line", CATACAL_E_VERSION, 0},
	{"i = 3\n" V, "t:1: the first key must be 'catacal_test = 2'", CATACAL_E_VERSION, 0},
	{"colour = 3\n", "t:1: the first key must be 'catacal_test = 2'", CATACAL_E_VERSION, 0},
	{"x.a = 3\n", "t:1: the first key must be 'catacal_test = 2'", CATACAL_E_VERSION, 1},
	{"colour = 3\n", "t:1: unknown key 'colour'", CATACAL_E_KEY, 2},
	{"i = 3\n", "t:1: the first key must be 'catacal_test = 2'", CATACAL_E_VERSION, 2},
	{"catacal_test = 3\n", "t:1: test format version 3 is newer than this library's 2",
	 CATACAL_E_VERSION, 0},
	{"catacal_test = 0\n", "t:1: catacal_test = 0: must be 1 .. 1000000", CATACAL_E_RANGE, 0},
	{V V, "t:2: 'catacal_test' given twice (first on line 1)", CATACAL_E_KEY, 0},
	{V "i = 3\n\ni = 4\n", "t:4: 'i' given twice (first on line 2)", CATACAL_E_KEY, 0},
	{V "colour = red\n", "t:2: unknown key 'colour'", CATACAL_E_KEY, 0},
	{V "colour = red\n", "t:2: not x.*: 'colour'", CATACAL_E_KEY, 1},
	{V "d = 1\n", "t: missing key 'i'", CATACAL_E_KEY, 0},
	{V "i\n", "t:2: expected 'key = value', got 'i'", CATACAL_E_PARSE, 0},
	{V "i = 10\n", "t:2: i = 10: must be 1 .. 9", CATACAL_E_RANGE, 0},
	{V "i = 2.5\n", "t:2: i = '2.5': not an integer", CATACAL_E_PARSE, 0},
	{V "i = 1\nd = nan\n", "t:3: d = 'nan': not a finite number", CATACAL_E_PARSE, 0},
	{V "i = 1\nd = 1e999\n", "t:3: d = '1e999': not a finite number", CATACAL_E_PARSE, 0},
	{V "i = 1\ndr = 3\n", "t:3: dr = 3: must be 0.5 .. 2 (or rim)", CATACAL_E_RANGE, 0},
	{V "i = 1\nnn = -1e-300\n", "t:3: nn = -1e-300: must be >= 0", CATACAL_E_RANGE, 0},
	{V "i = 1\nb = maybe\n", "t:3: b = 'maybe': not yes or no", CATACAL_E_PARSE, 0},
	{V "i = 1\ns = 12345678\n", "t:3: s: longer than 7 characters", CATACAL_E_RANGE, 0},
	{V "i = 1\ns =\n", "t:3: s: empty value", CATACAL_E_PARSE, 0},
	{V "i = 1\nrep = 1\nrep = bad\n", "t:4: rep: bad", CATACAL_E_PARSE, 0},
	/* a value error comes before a later missing key: lines are checked as they come */
	{V "b = 2\n", "t:2: b = '2': not yes or no", CATACAL_E_PARSE, 0},
};

START_TEST(t_kv_refuses)
{
	struct target t;
	struct catacal_diag d;
	int lines[K_N], rc;
	char *text = strdup(bad[_i].text);

	memset(&t, 0, sizeof t);
	rc = catacal_kv_read_table(text, "t", tables[bad[_i].table], &t,
	                           &user_token, lines, NULL, &d);
	ck_assert_msg(rc == bad[_i].code, "case %d: code %d, not %d (%s)", _i, rc, bad[_i].code,
	              d.msg);
	ck_assert_msg(strcmp(d.msg, bad[_i].msg) == 0, "case %d: '%s', not '%s'", _i, d.msg,
	              bad[_i].msg);
	free(text);
}
END_TEST

START_TEST(t_kv_reads)
{
	static const char good[] = "# a test file\n" V "rep = 1\ni = 7 # seven\n\nx.one = 1\n"
	                           "b = Yes\nrep = 2\ns = abc\ndr = 0.5\nx.two = 2\nrep = 3\nnn = 1e300\n";
	struct target t;
	struct catacal_diag d;
	int lines[K_N], version = 0;
	char *text = strdup(good);

	memset(&t, 0, sizeof t);
	t.d = 42.0; /* absent: left as it was */
	ck_assert_int_eq(catacal_kv_read_table(text, "t", &table_other, &t, &user_token,
	                                       lines, &version, &d),
	                 CATACAL_OK);
	ck_assert_int_eq(version, 2);
	ck_assert_int_eq(t.i, 7);
	ck_assert_int_eq(t.b, 1);
	ck_assert_str_eq(t.s, "abc");
	ck_assert(t.dr == 0.5 && t.d == 42.0 && t.nn == 1e300);
	ck_assert_int_eq(t.reps, 3);
	ck_assert_int_eq(t.other, 2);
	/* the line of each key, the last for a repeated one, 0 for an absent one */
	ck_assert_int_eq(lines[K_VERSION], 2);
	ck_assert_int_eq(lines[K_I], 4);
	ck_assert_int_eq(lines[K_B], 7);
	ck_assert_int_eq(lines[K_REP], 12);
	ck_assert_int_eq(lines[K_D], 0);
	free(text);
}
END_TEST

Suite *catacal_suite_kv(void);
Suite *catacal_suite_kv(void)
{
	Suite *s = suite_create("kv");
	TCase *tc = tu_tcase("table", 10);

	tcase_add_loop_test(tc, t_kv_refuses, 0, (int)(sizeof bad / sizeof bad[0]));
	tcase_add_test(tc, t_kv_reads);
	suite_add_tcase(s, tc);
	return s;
}
