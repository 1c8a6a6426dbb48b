/*
 * The fuzz targets (tests/fuzz/README.md): one function per parser, taking the bytes of
 * one input. `make fuzz` links each with libFuzzer (clang; entry.c, built with
 * -DFUZZ_FN=fuzz_NAME, is the LLVMFuzzerTestOneInput() of the binary fuzz-NAME);
 * `make check` links them all into the Check runner, whose "fuzz" suite replays every
 * file of tests/fuzz/corpus/NAME/ (tests/check_fuzz.c).
 *
 * A target returns 0 for every input (libFuzzer's convention). It aborts, with a message
 * on stderr, when a reader breaks its own contract: a failure without a message, an
 * unknown error code, or a success whose result does not pass its own check. Crashes,
 * leaks and undefined behaviour are for the sanitizers to find.
 */
#ifndef CATACAL_FUZZ_H
#define CATACAL_FUZZ_H

#include <stddef.h>
#include <stdint.h>

#include "catacal/common.h"

/** One target: its name (the corpus directory and the binary fuzz-NAME) and function. */
struct fuzz_target {
	const char *name;
	int (*run)(const uint8_t *data, size_t size);
};

int fuzz_pnm(const uint8_t *data, size_t size);
int fuzz_png(const uint8_t *data, size_t size);
int fuzz_jpeg(const uint8_t *data, size_t size);
int fuzz_pattern(const uint8_t *data, size_t size);
int fuzz_params(const uint8_t *data, size_t size);
int fuzz_points(const uint8_t *data, size_t size);
int fuzz_truth(const uint8_t *data, size_t size);
int fuzz_lut(const uint8_t *data, size_t size);
int fuzz_lut_crc(const uint8_t *data, size_t size);
int fuzz_config(const uint8_t *data, size_t size);
int fuzz_manifest(const uint8_t *data, size_t size);
int fuzz_detect(const uint8_t *data, size_t size);
int fuzz_corners(const uint8_t *data, size_t size);

/** A malloc'd NUL-terminated copy of the input (never NULL: aborts if out of memory). */
char *fuzz_text(const uint8_t *data, size_t size);

/**
 * The directory this process's file-based targets write into: made once (under $TMPDIR,
 * else /dev/shm, else /tmp), removed with what it holds at exit.
 */
const char *fuzz_dir(void);

/** fuzz_dir()/@p name (a static buffer, one per call up to 4). */
const char *fuzz_path(const char *name);

/**
 * 1 if the files @p a and @p b have the same bytes (both readable), else 0: for the
 * round trips (write what was read, read it back, write again).
 */
int fuzz_same_file(const char *a, const char *b);

/** Write the input to fuzz_dir()/@p name (overwritten each time); returns the path. */
const char *fuzz_file(const char *name, const void *data, size_t size);

/** Like fuzz_file() for a path relative to fuzz_dir(), creating its one subdirectory. */
const char *fuzz_file_in(const char *subdir, const char *name, const void *data, size_t size);

/**
 * The common contract of a reader's return: @p rc is CATACAL_OK or a known negative
 * code, and a failure comes with a message in @p diag. Aborts (naming @p what) otherwise.
 */
void fuzz_check_rc(const char *what, int rc, const struct catacal_diag *diag);

/** CRC-32 (IEEE 802.3, reflected, as zlib and PNG), bit by bit: inputs are small. */
uint32_t fuzz_crc32(const uint8_t *p, size_t n);

/** Abort with "fuzz TARGET: MESSAGE" on stderr: a broken contract. */
void fuzz_fail(const char *target, const char *fmt, ...)
#if defined(__GNUC__)
	__attribute__((format(printf, 2, 3), noreturn))
#endif
	;

#endif /* CATACAL_FUZZ_H */
