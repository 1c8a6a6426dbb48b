/*
 * The firmware layer (like robotd.h: libcatacal-firmware.a, not installed): the install
 * directory of catacal-robotd, where a robot finds its calibration and its unwarp tables.
 *
 *     INSTALL_DIR/
 *       current -> gen-000007     the set in use: a symlink, replaced by rename(2)
 *       gen-000006/               the set before it (gen-000007's manifest names it)
 *       gen-000007/
 *         camera.params           the calibration
 *         pano.lut, front.lut     one table per view of the configuration
 *         points.txt              the detected correspondences (catacal-calib --points)
 *         capture.pgm             the image it was calibrated from (optional)
 *         manifest                written last: every file with its size and hash,
 *                                 the generation number and the previous generation
 *       failed-capture.pgm        the image of the last failed attempt (optional)
 *       .lock                     held (fcntl) while a set is installed or reverted
 *
 * The one commit point of an install is the rename of a temporary symlink over
 * `current`. Everything before it writes into a new generation directory that nothing
 * refers to yet; everything after it only removes generations nothing refers to any more.
 * A generation's files never change once its manifest is written. So a robot that loses
 * power at any moment boots with `current` naming a complete set, old or new, never a
 * mix; leftovers of an interrupted install are removed by install_cleanup() at the next
 * start. A revert rewrites the previous generation's manifest (one atomic file write:
 * its `previous` becomes the current generation) and then renames the symlink: again one
 * commit point, and a second revert undoes the first.
 *
 * Readers of the set should resolve `current` once (open the directory, then openat()
 * the files, or readlink it) so that two files they read come from one generation; table
 * files also carry the hash of the calibration they were built from (catacal_lut_read()
 * with the model checks it).
 */
#ifndef CATACAL_FIRMWARE_INSTALL_H
#define CATACAL_FIRMWARE_INSTALL_H

#include <stdint.h>

#include "common.h"

/** Version of the manifest format. */
#define INSTALL_MANIFEST_VERSION 1
/** Most files in one generation. */
#define INSTALL_MAX_FILES 24
/** Longest file or generation name, with its NUL. */
#define INSTALL_NAME_MAX 64

/** install_commit() and install_revert() stopped after the steps they were allowed. */
#define INSTALL_STOPPED 1

/** A file of a generation, as its manifest records it. */
struct install_file {
	char name[INSTALL_NAME_MAX]; /* file name inside the generation */
	unsigned long long size;     /* bytes */
	uint64_t hash;		     /* 64-bit FNV-1a of its bytes */
};

/** A generation, from its manifest. */
struct install_gen {
	char name[INSTALL_NAME_MAX];	 /* "gen-000007" */
	long number;			 /* 7 */
	char previous[INSTALL_NAME_MAX]; /* the generation it replaced, "" for none */
	char created[40];		 /* UTC time it was installed, ISO 8601 */
	int nfiles;
	struct install_file files[INSTALL_MAX_FILES];
};

/** One file of a new set: @p write puts @p obj into @p path (atomically). */
struct install_item {
	const char *name; /* file name, [A-Za-z0-9._-], not "manifest", not starting with '.' */
	int (*write)(const char *path, const void *obj, struct catacal_diag *diag);
	const void *obj;
};

/** Create @p dir (and its parents) if it does not exist. */
int install_prepare(const char *dir, struct catacal_diag *diag);

/**
 * Take the install lock (INSTALL_DIR/.lock, an fcntl write lock), waiting up to
 * @p wait_ms for another process to release it.
 * @param[out] fd the lock, for install_unlock().
 * @return CATACAL_OK or CATACAL_E_IO (the message names the process holding it).
 */
int install_lock(const char *dir, int wait_ms, int *fd, struct catacal_diag *diag);
void install_unlock(int fd);

/**
 * Read generation @p name's manifest and, if @p verify, check every file it lists
 * (present, its size, its hash).
 * @return CATACAL_OK, CATACAL_E_NOENT (no such generation or no manifest),
 *         CATACAL_E_PARSE / _KEY / _VERSION / _RANGE (a bad manifest) or CATACAL_E_CORRUPT
 *         (a file is missing, has another size or another hash), with @p diag naming it.
 */
int install_read_gen(const char *dir, const char *name, int verify, struct install_gen *g,
		     struct catacal_diag *diag);

/**
 * The generation `current` names, verified.
 * @return CATACAL_OK, CATACAL_E_NOENT (nothing installed: no `current`), or the codes of
 *         install_read_gen() (a damaged set).
 */
int install_current(const char *dir, struct install_gen *g, struct catacal_diag *diag);

/**
 * Install a new set: a new generation with @p items and its manifest, then `current`
 * switched to it, then the generations older than its previous one removed.
 * @param steps -1 for all; otherwise stop after that many steps (1: the directory,
 *        1 + i: item i, n + 2: the manifest, n + 3: the temporary symlink, n + 4: the
 *        rename, n + 5: the cleanup) and return INSTALL_STOPPED: what a crash leaves.
 * @param[out] out the new generation (may be NULL).
 * @return CATACAL_OK, INSTALL_STOPPED, CATACAL_E_INVAL (a bad item name), CATACAL_E_IO or
 *         a writer's code; on failure the new generation is removed and `current` is
 *         untouched.
 */
int install_commit(const char *dir, const struct install_item *items, int n, int steps,
		   struct install_gen *out, struct catacal_diag *diag);

/** Steps of a complete install_commit() of @p n items. */
int install_commit_steps(int n);

/**
 * Switch `current` back to its previous generation (verified first), whose manifest then
 * names the generation it replaces: a second revert undoes the first.
 * @param steps -1, or stop after 1 (the manifest), 2 (the temporary symlink) or 3 steps.
 * @param[out] out the generation now current (may be NULL).
 * @return CATACAL_OK, INSTALL_STOPPED, CATACAL_E_NOENT (nothing installed, or no previous
 *         set), a damaged set's code, or CATACAL_E_IO.
 */
int install_revert(const char *dir, int steps, struct install_gen *out, struct catacal_diag *diag);

/** Steps of a complete install_revert(). */
#define INSTALL_REVERT_STEPS 3

/**
 * Remove what an interrupted install or revert left: generations that are neither
 * current nor its previous (all of them when nothing is installed), temporary symlinks
 * and files. Removes nothing when `current` exists but its manifest cannot be read.
 * @param[out] removed entries removed (may be NULL).
 * @return CATACAL_OK, or CATACAL_E_IO / the manifest's code (nothing removed then).
 */
int install_cleanup(const char *dir, int *removed, struct catacal_diag *diag);

#endif /* CATACAL_FIRMWARE_INSTALL_H */
