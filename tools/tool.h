/*
 * Shared by the catacal command-line tools (not part of the library): error exits in the
 * style of libgpiod's tools ("prog: what failed: why") and strict number parsing.
 */
#ifndef CATACAL_TOOL_H
#define CATACAL_TOOL_H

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

/** Print "--version" text ("prog (catacal) 0.2.0") and exit 0. */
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

#endif /* CATACAL_TOOL_H */
