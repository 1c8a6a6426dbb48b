/*
 * The exit statuses of the catacal tools (issue 13 item 5), defined once. Each tool's
 * --help lists the ones it uses (TOOL_EXIT_HELP), and the README's "Exit statuses and
 * acceptance" section repeats them.
 */
#ifndef CATACAL_TOOL_STATUS_H
#define CATACAL_TOOL_STATUS_H

#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>

#include "tool.h"

enum tool_exit {
	TOOL_EXIT_OK = 0,        /* done */
	TOOL_EXIT_FAILURE = 1,   /* anything else: out of memory, a thread, an internal error */
	TOOL_EXIT_USAGE = 2,     /* a bad option or argument */
	TOOL_EXIT_INPUT = 3,     /* an input cannot be read or is invalid */
	TOOL_EXIT_NOT_FOUND = 4, /* the pattern is not found in the image */
	TOOL_EXIT_CALIB = 5,     /* the calibration failed: the solver, or a physically
	                            implausible result */
	TOOL_EXIT_POOR_FIT = 6,  /* the model does not explain the data (goodness of fit) */
	TOOL_EXIT_IO = 7         /* an output cannot be written; the old outputs are kept */
};

/** The table for --help. */
#define TOOL_EXIT_HELP                                                                      \
	"Exit status: 0 done; 1 other failure (out of memory, internal); 2 bad option or\n"    \
	"argument; 3 unreadable or invalid input; 4 pattern not found in the image;\n"         \
	"5 calibration failed (solver, or a physically implausible result); 6 poor fit (the\n" \
	"model does not explain the data); 7 an output cannot be written (old outputs kept).\n"

/** Print "prog: message" to stderr and exit with @p status (enum tool_exit). */
static inline TOOL_NORETURN void tool_fail(int status, const char *fmt, ...) TOOL_PRINTF(2, 3);

static inline void tool_fail(int status, const char *fmt, ...)
{
	va_list ap;

	va_start(ap, fmt);
	tool_vfail(status, fmt, ap); /* the message, the failure's JSON if asked, exit */
}

#endif /* CATACAL_TOOL_STATUS_H */
