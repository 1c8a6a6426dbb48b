/*
 * Helpers for the Check suites: where things are, temporary directories, running tools,
 * and test cases with timeouts suited to the work they do.
 */
#ifndef CATACAL_TESTUTIL_H
#define CATACAL_TESTUTIL_H

#include <check.h>
#include <stddef.h>

/** A macro's value as a string literal. */
#define TU_STR_(x) #x
#define TU_STR(x) TU_STR_(x)

/** Source tree root and build directory (absolute, compiled in). */
#define TOP CATACAL_TOP
#define BUILD_DIR CATACAL_BUILD_DIR

/** A test case whose timeout is @p seconds times CK_TIMEOUT_MULTIPLIER. */
TCase *tu_tcase(const char *name, double seconds);

/** A fresh empty directory under $TMPDIR (or /tmp) for this test; removed at exit. */
const char *tu_tmpdir(void);

/** Most tu_tmp() paths one test (one process) may ask for. */
#define TU_TMP_BUDGET 4096

/**
 * Path of @p name inside tu_tmpdir(): a new buffer at every call, so paths never alias;
 * kept until the process exits. Aborts beyond TU_TMP_BUDGET calls.
 */
const char *tu_tmp(const char *name);

/** Write @p len bytes to @p path (plain fopen/fwrite; for making test inputs). */
void tu_write_file(const char *path, const void *data, size_t len);

/** Read a whole file into a malloc'd NUL-terminated buffer; NULL if unreadable. */
char *tu_read_file(const char *path, size_t *len);

/**
 * Run a shell command; stdout and stderr are captured into a malloc'd string (*out, if
 * not NULL). Returns the exit status (or -1 if it did not exit normally).
 */
int tu_run(char **out, const char *fmt, ...)
#if defined(__GNUC__)
	__attribute__((format(printf, 2, 3)))
#endif
	;

/** Relative difference |a - b| / max(|a|, |b|, floor). */
double tu_reldiff(double a, double b, double floor);

#endif /* CATACAL_TESTUTIL_H */
