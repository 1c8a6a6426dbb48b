/*
 * Internal to the host layer: diagnostics and the `key = value` text reader shared by
 * every text format. Nothing here is exported from the shared library.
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
int catacal_diag_set(struct catacal_diag *diag, int code, const char *fmt, ...)
	CATACAL_PRINTF(3, 4);

/** Clear @p diag (if not NULL). */
void catacal_diag_clear(struct catacal_diag *diag);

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
void catacal_kv_begin(struct catacal_kv *kv, char *text, const char *name);

/**
 * Advance to the next non-blank, non-comment line.
 * @return 1 with key and value set, 0 at the end, or CATACAL_E_PARSE (no '=' or an empty
 *         key) with @p diag filled.
 */
int catacal_kv_next(struct catacal_kv *kv, struct catacal_diag *diag);

/**
 * Parse the current value as a format version: an integer 1 .. 1000000 not newer than
 * @p supported. CATACAL_E_PARSE, CATACAL_E_RANGE or CATACAL_E_VERSION ("... format version
 * N is newer than this library's M", naming @p format) with a message otherwise.
 */
int catacal_kv_version(const struct catacal_kv *kv, const char *format, int supported,
                       int *version, struct catacal_diag *diag);

/**
 * Read a whole text file of at most @p max_len bytes for a parser: like
 * catacal_file_read_all(), and a NUL byte inside is CATACAL_E_PARSE. Free with free().
 */
int catacal_text_read(const char *path, size_t max_len, char **text,
                      struct catacal_diag *diag);

/** Parse the current value as a finite double; CATACAL_E_PARSE with a message otherwise. */
int catacal_kv_double(const struct catacal_kv *kv, double *out, struct catacal_diag *diag);

/** Parse the current value as an int in [lo, hi]; CATACAL_E_PARSE / _E_RANGE otherwise. */
int catacal_kv_int(const struct catacal_kv *kv, int lo, int hi, int *out,
                   struct catacal_diag *diag);

/* Text formats embedded in other files (the truth file holds a params and a pattern). */
struct catacal_params;
struct catacal_pattern;

/** Write the `*.params` text of a checked @p p to @p f. */
int catacal_params_format(FILE *f, const struct catacal_params *p);

/** Write the `*.pattern` text of a checked @p p to @p f. */
int catacal_pattern_format(FILE *f, const struct catacal_pattern *p);

/** 1 if @p key belongs to the `*.params` (resp. `*.pattern`) format, version key included. */
int catacal_params_is_key(const char *key);
int catacal_pattern_is_key(const char *key);

#endif /* CATACAL_HOST_H */
