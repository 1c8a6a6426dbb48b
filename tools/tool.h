/*
 * Shared by the catacal command-line tools (not part of the library): error exits in the
 * style of libgpiod's tools ("prog: what failed: why") and strict number parsing.
 */
#ifndef CATACAL_TOOL_H
#define CATACAL_TOOL_H

#include <stdarg.h>
#include <stdio.h>

#include "catacal/imageio.h"

#if defined(__GNUC__)
#define TOOL_PRINTF(a, b) __attribute__((format(printf, a, b)))
#define TOOL_NORETURN __attribute__((noreturn))
#else
#define TOOL_PRINTF(a, b)
#define TOOL_NORETURN
#endif

/** Set the program name used in messages (call first in main). */
void tool_init(const char *argv0);

/** The exit status of a bad option value in the tool_parse_*() helpers (default 1; the
 * tools of tool_status.h set TOOL_EXIT_USAGE). */
void tool_set_usage_status(int status);

/** The program name given to tool_init(). */
const char *tool_name(void);

/** Print "prog: message" to stderr and exit with status 1. */
TOOL_NORETURN void tool_die(const char *fmt, ...) TOOL_PRINTF(1, 2);

/** Print "prog: message: strerror(errno)" and exit with status 1. */
TOOL_NORETURN void tool_die_perror(const char *fmt, ...) TOOL_PRINTF(1, 2);

/** Print "prog: message" to stderr (a warning; goes on). */
void tool_warn(const char *fmt, ...) TOOL_PRINTF(1, 2);

/** Print "--version" text ("prog (catacal) 0.4.0") and exit 0. */
TOOL_NORETURN void tool_version(void);

/** Seconds on the monotonic clock, for the tools' timings (catacal_detect_host_clock()). */
double tool_now_s(void);

/** Parse a whole string as a finite double or die naming @p opt. */
double tool_parse_double(const char *opt, const char *s);

/** Parse a whole string as an int in [lo, hi] or die naming @p opt. */
int tool_parse_int(const char *opt, const char *s, int lo, int hi);

/** Parse "WxH" (both 1..max) or die. */
void tool_parse_size(const char *opt, const char *s, int max, int *w, int *h);

/** Parse a comma-separated list of up to @p max doubles; returns how many were read. */
int tool_parse_list(const char *opt, const char *s, double *out, int max);

struct catacal_image;
struct catacal_diag;

/**
 * Write @p img to @p staging (a catacal_file_set staging file, or any path) in the image
 * format that the name @p target asks for (.png, .jpg/.jpeg, .pgm/.ppm/.pnm): the staging
 * name has no meaningful extension. An unknown extension is refused before anything is
 * written (CATACAL_E_IMAGE_FILETYPE).
 */
int tool_write_image(const char *target, const char *staging, const struct catacal_image *img,
                     struct catacal_diag *diag);

/* ---- "-" for stdin and stdout (issue 13 item 3) ---------------------------------------- */

struct catacal_file_set;

/** 1 if the first key of the `key = value` file @p path is @p key ("catacal_params"). */
int tool_first_key_is(const char *path, const char *key);

/** 1 if @p path is "-": stdin for an input, stdout for an output. */
int tool_is_std(const char *path);

/**
 * A reader's file name for input @p path: @p path itself, or for "-" a private copy of
 * stdin (a temp file, removed at exit) for the readers that take a file name. Read at
 * most once per run; dies (status 3, an input) if stdin cannot be read.
 */
const char *tool_input(const char *path);

/** Read an image (PNG, JPEG, PGM/PPM by its content) from @p path, "-" for stdin. */
int tool_read_image(const char *path, enum catacal_image_want want, struct catacal_image *img,
                    struct catacal_diag *diag);

/**
 * Where to write output @p target: a staging file of @p set (committed with the set; with
 * @p set NULL, @p target itself), or
 * for "-" a temp file that tool_flush_stdout() copies to stdout once the set is committed.
 * Dies with status 7 (an output) on failure; at most one "-" output per run (status 2).
 */
const char *tool_stage(struct catacal_file_set *set, const char *target);

/** Copy the "-" output staged by tool_stage() to stdout, then remove it. @return 0, or
 *  -1 with the reason printed (the caller exits with status 7). */
int tool_flush_stdout(void);

/** 1 once an output of this run goes to stdout ("-" staged, or claimed by the caller with
 *  tool_claim_stdout()): the tools then print no text report there. */
int tool_stdout_taken(void);

/** Claim stdout for @p what (a JSON or text report to "-"); dies (status 2) if an other
 *  output already has it. */
void tool_claim_stdout(const char *what);

/* ---- JSON (issue 13 item 4): every tool's document starts {"catacal_TOOL": VERSION,
 * "tool": ..., "version": ..., "ok": true|false, ...}; a failure's has "error":
 * {"exit_status", "code", "code_text", "stage", "message"} ------------------------------- */

/** A JSON string (escaped) or number (null when not finite). */
void tool_json_str(FILE *f, const char *s);
void tool_json_num(FILE *f, double v);

/** The document's first members, through "ok" (no trailing comma). */
void tool_json_head(FILE *f, int ok);

/**
 * Where this run's JSON goes (@p path, "-": stdout) and its schema key and version
 * ("catacal_detect", 1): from then on a failure (tool_die(), tool_fail(), a bad option
 * value) writes the failure's document there before exiting.
 */
void tool_json_target(const char *path, const char *key, int version);

/** tool_json_target() from -j FILE / --json FILE found in @p argv before the options are
 *  parsed, so that a bad option also answers in JSON (status 2, stage "usage"). */
void tool_json_prescan(int argc, char **argv, const char *key, int version);

/** The stage ("input", "detect", ...) and CATACAL_E_* code a failure's JSON names. */
void tool_json_stage(const char *stage);
void tool_json_code(int code);

/** tool_fail()'s body: message, failure JSON, exit(@p status). */
TOOL_NORETURN void tool_vfail(int status, const char *fmt, va_list ap);

#endif /* CATACAL_TOOL_H */
