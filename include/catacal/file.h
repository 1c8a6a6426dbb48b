/**
 * @file catacal/file.h
 * @brief Whole-file reads and atomic writes (host).
 *
 * Every catacal writer goes through catacal_file_write_atomic(): the data go to a
 * temporary file in the target's directory, which is fsync'ed and renamed over the
 * target, and the directory is fsync'ed. A crash or a full disk leaves either the old
 * file or the new one, never a torn one.
 *
 * Where a write lands: a symbolic link is written through (the file it points to is
 * replaced, the link stays); a target that exists and is not a regular file (a directory,
 * a device such as /dev/null, a FIFO, a socket) is refused with CATACAL_E_IO.
 *
 * Temp files are named `.NAME.catacal.tmp.PID.XXXXXX` in the target's directory, NAME cut
 * so that the whole name fits in NAME_MAX (255 bytes): any target name a file system
 * takes can be written. A writer killed before its rename leaves such a file;
 * catacal_file_clean_stale() removes those whose PID no longer runs, and every output set
 * (catacal_file_set_add()) does so in its directories first.
 *
 * A run with several outputs commits them as a set: catacal_file_set_add() for each, the
 * data written to the staging files it returns, then catacal_file_set_commit() renames
 * them all, only after all were written and synced; a failure before or during the
 * renames leaves every old output as it was. A crash (kill -9, power) during the renames
 * themselves, a window of a few system calls, can leave some outputs new and others old,
 * each file whole.
 *
 * Thread safety: the functions take no locks and keep no global state; distinct sets may
 * be used from distinct threads.
 */
#ifndef CATACAL_FILE_H
#define CATACAL_FILE_H

#include "common.h"

#ifdef __cplusplus
extern "C" {
#endif

/**
 * Write @p len bytes to @p path atomically (temp file, fsync, rename, fsync directory).
 * @return CATACAL_OK, CATACAL_E_INVAL or CATACAL_E_IO (the temp file is removed and an
 *         existing @p path is left as it was).
 */
CATACAL_API int catacal_file_write_atomic(const char *path, const void *data, size_t len,
                                          struct catacal_diag *diag);

/**
 * Where a write to @p path lands: @p path itself if it is a regular file or does not
 * exist, the end of the chain if it is a symbolic link (up to 40 levels, dangling links
 * included).
 * @param[out] final malloc'd; the caller frees it.
 * @return CATACAL_OK, CATACAL_E_INVAL, CATACAL_E_NOMEM or CATACAL_E_IO (not a regular
 *         file, a link loop, or lstat failed; @p diag says which).
 */
CATACAL_API int catacal_file_resolve(const char *path, char **final, struct catacal_diag *diag);

/**
 * Remove the temp files of killed writers in directory @p dir: regular files named
 * `*.catacal.tmp.PID.XXXXXX` whose PID is not a running process (and not this one).
 * Temps of live writers are left alone.
 * @param[out] removed how many were removed, or NULL.
 * @return CATACAL_OK, CATACAL_E_INVAL or CATACAL_E_IO (the directory cannot be read).
 */
CATACAL_API int catacal_file_clean_stale(const char *dir, int *removed, struct catacal_diag *diag);

/** A set of outputs committed together (opaque; catacal_file_set_new()). */
struct catacal_file_set;

/** A new empty set, or NULL when out of memory. Free with catacal_file_set_free(). */
CATACAL_API struct catacal_file_set *catacal_file_set_new(void);

/**
 * Add output @p target to the set: resolve it (catacal_file_resolve()), remove stale temps
 * in its directory, and create an empty staging file next to where it lands.
 * @param[out] staging the staging file's path, owned by the set (valid until
 *             catacal_file_set_free()); write the output there, by any means (a writer
 *             of this library, or open()).
 * @return CATACAL_OK, CATACAL_E_INVAL (the same file given twice, or the set committed),
 *         CATACAL_E_NOMEM or CATACAL_E_IO (not a regular file, or the staging file cannot
 *         be created); nothing is added on failure.
 */
CATACAL_API int catacal_file_set_add(struct catacal_file_set *s, const char *target,
                                     const char **staging, struct catacal_diag *diag);

/**
 * Commit the set: sync every staging file, then rename each over its target and sync the
 * directories. On a failure the targets renamed so far get their old files back.
 * @return CATACAL_OK, CATACAL_E_INVAL (committed already) or CATACAL_E_IO.
 */
CATACAL_API int catacal_file_set_commit(struct catacal_file_set *s, struct catacal_diag *diag);

/** Free @p s (NULL is fine); staging files not committed are removed. */
CATACAL_API void catacal_file_set_free(struct catacal_file_set *s);

/**
 * Read a whole regular file into a malloc'd buffer with a NUL byte appended (not counted
 * in @p len). Files larger than @p max_len are refused with CATACAL_E_RANGE before
 * anything is read into memory.
 * @param[out] data  the caller frees it with free().
 * @return CATACAL_OK, CATACAL_E_INVAL, CATACAL_E_NOENT, CATACAL_E_IO, CATACAL_E_RANGE or
 *         CATACAL_E_NOMEM.
 */
CATACAL_API int catacal_file_read_all(const char *path, size_t max_len, char **data,
                                      size_t *len, struct catacal_diag *diag);

#ifdef __cplusplus
}
#endif

#endif /* CATACAL_FILE_H */
