/**
 * @file catacal/text.h
 * @brief Diagnostics and the versioned `key = value` text reader (host).
 *
 * Every catacal text format (`*.params`, `*.pattern`, `*.truth`, points, the daemon's
 * configuration and its install manifests) is read with these calls, so each refuses bad
 * input with the same checks and the same `FILE:LINE: what` messages. A program with a
 * text format of its own (the firmware's daemon is one) gets the same from the library:
 *
 *     struct catacal_kv_key keys[] = {
 *         [0] = {.name = "my_format", .type = CATACAL_KV_VERSION},
 *         [1] = {.name = "rate_hz", .type = CATACAL_KV_DOUBLE,
 *                .offset = offsetof(struct my, rate), .lo = 1, .hi = 1000,
 *                .flags = CATACAL_KV_REQUIRED},
 *     };
 *     struct catacal_kv_table t = {.format = "my", .version = 1, .keys = keys, .nkeys = 2};
 *     rc = catacal_kv_read_table(text, path, &t, &my, NULL, lines, NULL, &diag);
 *
 * Syntax: one `key = value` a line; blank lines and `#` comments (a whole line, or after
 * the value) are skipped; keys and values are trimmed.
 *
 * Thread safety: no global state; a catacal_kv cursor belongs to one thread.
 */
#ifndef CATACAL_TEXT_H
#define CATACAL_TEXT_H

#include <stddef.h>

#include "common.h"

#ifdef __cplusplus
extern "C" {
#endif

#if defined(__GNUC__)
#define CATACAL_PRINTF(a, b) __attribute__((format(printf, a, b)))
#else
#define CATACAL_PRINTF(a, b)
#endif

/* ---- diagnostics --------------------------------------------------------------------------- */

/**
 * Write a message (printf's @p fmt, cut to CATACAL_DIAG_MAX - 1 bytes) into @p diag.
 * @param diag may be NULL (nothing is written)
 * @return @p code, so that `return catacal_diag_set(diag, CATACAL_E_RANGE, ...);` reads
 *         as one statement
 */
CATACAL_API int catacal_diag_set(struct catacal_diag *diag, int code, const char *fmt, ...)
	CATACAL_PRINTF(3, 4);

/** Clear @p diag (if not NULL): an empty message. */
CATACAL_API void catacal_diag_clear(struct catacal_diag *diag);

/**
 * Read a whole text file of at most @p max_len bytes for a parser: like
 * catacal_file_read_all(), NUL-terminated, and a NUL byte inside is CATACAL_E_PARSE.
 * @param path  a regular file ("-" is a file named "-": the callers that take stdin
 *              read it themselves)
 * @param text  set to the malloc'ed text on success (free() it)
 * @return CATACAL_OK, or CATACAL_E_INVAL, CATACAL_E_NOENT, CATACAL_E_IO, CATACAL_E_RANGE
 *         (larger than @p max_len), CATACAL_E_NOMEM or CATACAL_E_PARSE (a NUL byte), with a
 *         message naming @p path
 */
CATACAL_API int catacal_text_read(const char *path, size_t max_len, char **text,
                                  struct catacal_diag *diag);

/* ---- one line at a time ------------------------------------------------------------------- */

/** The cursor on a text and its current `key = value` line. */
struct catacal_kv {
	const char *name; /**< file name for messages */
	char *cursor;     /**< next unread character of the (modifiable) text */
	int lineno;       /**< line of the key returned last, 1-based */
	char *key;        /**< NUL-terminated, trimmed */
	char *value;      /**< NUL-terminated, trimmed, comment removed */
};

/** Start reading @p text (modified in place: the keys and values are cut out of it);
 *  @p name (may be NULL: "(text)") names it in messages. */
CATACAL_API void catacal_kv_begin(struct catacal_kv *kv, char *text, const char *name);

/**
 * Advance to the next non-blank, non-comment line.
 * @return 1 with key and value set, 0 at the end, or CATACAL_E_PARSE (no '=' or an empty
 *         key) with @p diag filled.
 */
CATACAL_API int catacal_kv_next(struct catacal_kv *kv, struct catacal_diag *diag);

/**
 * Parse the current value as a format version: an integer 1 .. 1000000 not newer than
 * @p supported. CATACAL_E_PARSE, CATACAL_E_RANGE or CATACAL_E_VERSION ("... format version
 * N is newer than this library's M", naming @p format) with a message otherwise.
 */
CATACAL_API int catacal_kv_version(const struct catacal_kv *kv, const char *format,
                                   int supported, int *version, struct catacal_diag *diag);

/** Parse the current value as a finite double (an underflow reads as the nearest double);
 *  CATACAL_E_PARSE with a message otherwise. */
CATACAL_API int catacal_kv_double(const struct catacal_kv *kv, double *out,
                                  struct catacal_diag *diag);

/** Parse the current value as an int in [lo, hi]; CATACAL_E_PARSE / _E_RANGE otherwise. */
CATACAL_API int catacal_kv_int(const struct catacal_kv *kv, int lo, int hi, int *out,
                               struct catacal_diag *diag);

/** yes/no, on/off, true/false, 1/0 (any case) into 1/0; CATACAL_E_PARSE otherwise. */
CATACAL_API int catacal_kv_bool(const struct catacal_kv *kv, int *out, struct catacal_diag *diag);

/** A non-empty value of fewer than @p size characters into @p dst; CATACAL_E_PARSE (empty)
 *  or CATACAL_E_RANGE (too long) otherwise. */
CATACAL_API int catacal_kv_string(const struct catacal_kv *kv, char *dst, size_t size,
                                  struct catacal_diag *diag);

/* ---- a whole format from a table ---------------------------------------------------------- */

/** What a key of a table holds (the field at its offset in the target struct). */
enum catacal_kv_type {
	CATACAL_KV_CUSTOM,  /**< parse() does it (the default: a key with only .parse) */
	CATACAL_KV_VERSION, /**< the format version, the table's first key; no field */
	CATACAL_KV_INT,     /**< an int, in [lo, hi] when lo < hi */
	CATACAL_KV_DOUBLE,  /**< a finite double, in [lo, hi] when lo < hi */
	CATACAL_KV_BOOL,    /**< yes/no, on/off, true/false or 1/0 (any case) into an int */
	CATACAL_KV_STRING   /**< a non-empty string into a char array of size bytes */
};

/** The key must be given (default: it may be missing). */
#define CATACAL_KV_REQUIRED 1u
/** The key may be given more than once (default: once); its parser sees every line. */
#define CATACAL_KV_REPEAT 2u

struct catacal_kv_key;

/** A key's own parser: set what @p kv says in @p target (@p user: the reader's caller's);
 *  CATACAL_OK, or a CATACAL_E_* with @p diag filled ("NAME:LINE: ..."). */
typedef int (*catacal_kv_parse_fn)(const struct catacal_kv *kv, const struct catacal_kv_key *key,
                                   void *target, void *user, struct catacal_diag *diag);

/** One key of a format, written with designated initialisers:
 *  {.name = "skip", .type = CATACAL_KV_INT, .offset = offsetof(struct c, skip), .hi = 10000}. */
struct catacal_kv_key {
	const char *name;
	enum catacal_kv_type type;
	size_t offset;             /**< of the field in the target struct */
	double lo, hi;             /**< INT, DOUBLE: the inclusive range, checked when lo < hi;
	                                DOUBLE: hi = HUGE_VAL for "must be >= lo" */
	size_t size;               /**< STRING: the size of the char array */
	unsigned flags;            /**< CATACAL_KV_REQUIRED, CATACAL_KV_REPEAT */
	const char *hint;          /**< DOUBLE: after a range error's "must be lo .. hi" */
	catacal_kv_parse_fn parse; /**< CUSTOM (or any type: used instead of the type's) */
};

/** A versioned `key = value` format. */
struct catacal_kv_table {
	const char *format;                /**< for messages: "pattern format version 3 is newer" */
	int version;                       /**< the newest version this reader reads */
	const struct catacal_kv_key *keys; /**< keys[0]: the version key (CATACAL_KV_VERSION) */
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
 * see lookup_first), no unknown key (CATACAL_E_KEY, unless t->other takes it), none given
 * twice unless CATACAL_KV_REPEAT (CATACAL_E_KEY "'K' given twice (first on line L)"), each
 * value as its type and range say (CATACAL_E_PARSE, CATACAL_E_RANGE, CATACAL_E_VERSION);
 * at the end, a version line (CATACAL_E_VERSION "no 'K = N' line") and every
 * CATACAL_KV_REQUIRED key (CATACAL_E_KEY "missing key 'K'", the first in table order).
 * Fields of keys that are absent are left as they were: set the defaults first.
 * @param user    passed to the keys' parse() and to t->other()
 * @param lines   t->nkeys ints: the line of each key (the last, for repeated ones), 0 if
 *                absent (for the caller's cross-field messages)
 * @param version the file's version (may be NULL)
 */
CATACAL_API int catacal_kv_read_table(char *text, const char *name,
                                      const struct catacal_kv_table *t, void *target,
                                      void *user, int *lines, int *version,
                                      struct catacal_diag *diag);

/** CATACAL_E_VERSION "NAME:LINE: the first key must be 'K = N'" (for other() callbacks). */
CATACAL_API int catacal_kv_first_key(const struct catacal_kv *kv,
                                     const struct catacal_kv_table *t,
                                     struct catacal_diag *diag);

/** A finite double, in [key->lo, key->hi] when lo < hi (CATACAL_E_RANGE "must be lo .. hi"
 *  or "must be >= lo" when hi is HUGE_VAL, and key->hint); for custom parsers that take a
 *  number or a word. */
CATACAL_API int catacal_kv_double_in(const struct catacal_kv *kv,
                                     const struct catacal_kv_key *key, double *out,
                                     struct catacal_diag *diag);

#ifdef __cplusplus
}
#endif

#endif /* CATACAL_TEXT_H */
