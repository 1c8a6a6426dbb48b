/**
 * @file catacal/file.h
 * @brief Whole-file reads and atomic writes (host).
 *
 * Every catacal writer goes through catacal_file_write_atomic(): the data go to a
 * temporary file in the target's directory, which is fsync'ed and renamed over the
 * target, and the directory is fsync'ed. A crash or a full disk leaves either the old
 * file or the new one, never a torn one.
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
