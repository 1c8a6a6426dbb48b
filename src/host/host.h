/*
 * Internal to the host layer: diagnostics, the host's clock and the `key = value` text
 * reader shared by every text format (the line reader and, in kv.c, the table-driven
 * reader). Nothing here is exported from the shared library.
 */
#ifndef CATACAL_HOST_H
#define CATACAL_HOST_H

#include <stdarg.h>
#include <stddef.h>
#include <stdio.h>

#include "catacal/common.h"

#if defined(__GNUC__)
#define CATACAL_PRINTF(a, b) __attribute__((format(printf, a, b)))
#else
#define CATACAL_PRINTF(a, b)
#endif

/** Write a message into @p diag (if not NULL) and return @p code. */
int catacal__diag_set(struct catacal_diag *diag, int code, const char *fmt, ...)
	CATACAL_PRINTF(3, 4);

/** Clear @p diag (if not NULL). */
void catacal__diag_clear(struct catacal_diag *diag);

/** Seconds on the monotonic clock (CLOCK_MONOTONIC): the host's one clock, for timings
 *  and deadlines. catacal_detect_host_clock() is its public face. */
double catacal__now_s(void);

/** One `key = value` line of a text file. */
struct catacal_kv {
	const char *name; /* file name for messages */
	char *cursor;     /* next unread character of the (modifiable) text */
	int lineno;       /* line of the key returned last, 1-based */
	char *key;        /* NUL-terminated, trimmed */
	char *value;      /* NUL-terminated, trimmed, comment removed */
};

/** Start reading @p text (modified in place). */
void catacal__kv_begin(struct catacal_kv *kv, char *text, const char *name);

/**
 * Advance to the next non-blank, non-comment line.
 * @return 1 with key and value set, 0 at the end, or CATACAL_E_PARSE (no '=' or an empty
 *         key) with @p diag filled.
 */
int catacal__kv_next(struct catacal_kv *kv, struct catacal_diag *diag);

/**
 * Parse the current value as a format version: an integer 1 .. 1000000 not newer than
 * @p supported. CATACAL_E_PARSE, CATACAL_E_RANGE or CATACAL_E_VERSION ("... format version
 * N is newer than this library's M", naming @p format) with a message otherwise.
 */
int catacal__kv_version(const struct catacal_kv *kv, const char *format, int supported,
                       int *version, struct catacal_diag *diag);

/**
 * Read a whole text file of at most @p max_len bytes for a parser: like
 * catacal_file_read_all(), and a NUL byte inside is CATACAL_E_PARSE. Free with free().
 */
int catacal__text_read(const char *path, size_t max_len, char **text,
                      struct catacal_diag *diag);

/** Parse the current value as a finite double; CATACAL_E_PARSE with a message otherwise. */
int catacal__kv_double(const struct catacal_kv *kv, double *out, struct catacal_diag *diag);

/** Parse the current value as an int in [lo, hi]; CATACAL_E_PARSE / _E_RANGE otherwise. */
int catacal__kv_int(const struct catacal_kv *kv, int lo, int hi, int *out,
                   struct catacal_diag *diag);

/* ---- the table-driven reader (kv.c) ------------------------------------------------------ */

/** What a key of a table holds (the field at its offset in the target struct). */
enum catacal__kv_type {
	CATACAL__KV_CUSTOM,  /* parse() does it (the default: a key with only .parse) */
	CATACAL__KV_VERSION, /* the format version, the table's first key; no field */
	CATACAL__KV_INT,     /* an int, in [lo, hi] when lo < hi */
	CATACAL__KV_DOUBLE,  /* a finite double, in [lo, hi] when lo < hi */
	CATACAL__KV_BOOL,    /* yes/no, on/off, true/false or 1/0 (any case) into an int */
	CATACAL__KV_STRING   /* a non-empty string into a char array of size bytes */
};

/** The key may be missing (default) or must be given; it may be given once (default). */
#define CATACAL__KV_REQUIRED 1u
#define CATACAL__KV_REPEAT 2u

struct catacal__kv_key;

/** A key's own parser: set what @p kv says in @p target (@p user: the reader's caller's). */
typedef int (*catacal__kv_parse_fn)(const struct catacal_kv *kv, const struct catacal__kv_key *key,
                                   void *target, void *user, struct catacal_diag *diag);

/** One key of a format, written with designated initialisers:
 *  {.name = "skip", .type = CATACAL__KV_INT, .offset = OFF(grab.skip), .hi = 10000}. */
struct catacal__kv_key {
	const char *name;
	enum catacal__kv_type type;
	size_t offset;             /* of the field in the target struct */
	double lo, hi;             /* INT, DOUBLE: the inclusive range, checked when lo < hi; DOUBLE:
	                              hi = HUGE_VAL for "must be >= lo" */
	size_t size;               /* STRING: the size of the char array */
	unsigned flags;            /* CATACAL__KV_REQUIRED, CATACAL__KV_REPEAT */
	const char *hint;          /* DOUBLE: after a range error's "must be lo .. hi" */
	catacal__kv_parse_fn parse; /* CUSTOM (or any type: used instead of the type's) */
};

/** A versioned `key = value` format. */
struct catacal__kv_table {
	const char *format;                /* for messages: "pattern format version 3 is newer" */
	int version;                       /* the newest version this library reads */
	const struct catacal__kv_key *keys; /* keys[0]: the version key (CATACAL__KV_VERSION) */
	int nkeys;
	/** Keys not in the table (e.g. a family "view.LABEL.OPTION"); NULL: an unknown key. */
	int (*other)(const struct catacal_kv *kv, void *target, void *user,
	             struct catacal_diag *diag);
	/** 1: a key not in the table goes to other() (or is unknown) even before the version
	 *  line, the order of the params, pattern and truth formats; 0: every key before the
	 *  version line is "the first key must be" (CATACAL_E_VERSION). */
	int lookup_first;
};

/**
 * Read @p text (modified in place; @p name for messages) into @p target with table @p t.
 * The checks every format shares, in this order, each with its file:line message:
 * the first key is the version key (CATACAL_E_VERSION "the first key must be 'K = N'";
 * see lookup_first), no unknown key (CATACAL_E_KEY, unless t->other takes it), none given twice unless
 * CATACAL__KV_REPEAT (CATACAL_E_KEY "'K' given twice (first on line L)"), each value as its
 * type and range say (CATACAL_E_PARSE, CATACAL_E_RANGE, CATACAL_E_VERSION); at the end, a
 * version line (CATACAL_E_VERSION "no 'K = N' line") and every CATACAL__KV_REQUIRED key
 * (CATACAL_E_KEY "missing key 'K'", the first in table order).
 * @param lines   t->nkeys ints: the line of each key (the last, for repeated ones), 0 if
 *                absent (for the caller's cross-field messages)
 * @param version the file's version (may be NULL)
 */
int catacal__kv_read_table(char *text, const char *name, const struct catacal__kv_table *t,
                          void *target, void *user, int *lines, int *version,
                          struct catacal_diag *diag);

/** CATACAL_E_VERSION "NAME:LINE: the first key must be 'K = N'" (for other() callbacks). */
int catacal__kv_first_key(const struct catacal_kv *kv, const struct catacal__kv_table *t,
                         struct catacal_diag *diag);

/** yes/no, on/off, true/false, 1/0 (any case); CATACAL_E_PARSE otherwise. */
int catacal__kv_bool(const struct catacal_kv *kv, int *out, struct catacal_diag *diag);

/** A non-empty value of fewer than @p size characters into @p dst; CATACAL_E_PARSE (empty)
 *  or CATACAL_E_RANGE (too long) otherwise. */
int catacal__kv_string(const struct catacal_kv *kv, char *dst, size_t size,
                      struct catacal_diag *diag);

/** A finite double, in [key->lo, key->hi] when lo < hi (CATACAL_E_RANGE "must be lo .. hi",
 *  "must be >= lo" when hi is HUGE_VAL,
 *  and key->hint); for custom parsers that take a number or a word. */
int catacal__kv_double_in(const struct catacal_kv *kv, const struct catacal__kv_key *key,
                         double *out, struct catacal_diag *diag);

/* Text formats embedded in other files (the truth file holds a params and a pattern). */
struct catacal_params;
struct catacal_pattern;

/** Write the `*.params` text of a checked @p p to @p f. */
int catacal__params_format(FILE *f, const struct catacal_params *p);

/** Write the `*.pattern` text of a checked @p p to @p f. */
int catacal__pattern_format(FILE *f, const struct catacal_pattern *p);

/** 1 if @p key belongs to the `*.params` (resp. `*.pattern`) format, version key included. */
int catacal__params_is_key(const char *key);
int catacal__pattern_is_key(const char *key);

#endif /* CATACAL_HOST_H */
