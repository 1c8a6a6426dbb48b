/*
 * Whole-file reads, atomic writes and sets of outputs committed together. The write
 * sequence is the one that survives a crash on POSIX file systems: write a temp file next
 * to the target, fsync it, rename it over the target, fsync the directory.
 *
 * Temp names are `.NAME.catacal.tmp.PID.XXXXXX` (NAME cut so that the whole name fits in
 * NAME_MAX): recognisable, hidden from directory scans of frames, and tied to the process
 * that made them, so that a later run can tell a killed writer's leftovers (their PID is
 * gone) from a live writer's temps and remove the first kind only.
 */
#include <dirent.h>
#include <errno.h>
#include <fcntl.h>
#include <limits.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/types.h>
#include <unistd.h>

#include "catacal/file.h"
#include "host.h"

#ifndef NAME_MAX
#define NAME_MAX 255
#endif

#define TMP_TAG ".catacal.tmp."
#define LINK_MAX_DEPTH 40

static int write_full(int fd, const void *data, size_t len)
{
	const char *p = data;

	while (len > 0) {
		ssize_t n = write(fd, p, len);

		if (n < 0) {
			if (errno == EINTR)
				continue;
			return -1;
		}
		p += n;
		len -= (size_t)n;
	}
	return 0;
}

/* The directory part of @p path ("." if none), malloc'd. */
static char *dir_of(const char *path)
{
	const char *slash = strrchr(path, '/');
	size_t n;
	char *dir;

	if (!slash)
		return strdup(".");
	n = slash == path ? 1 : (size_t)(slash - path);
	dir = malloc(n + 1);
	if (dir) {
		memcpy(dir, path, n);
		dir[n] = '\0';
	}
	return dir;
}

static void fsync_dir_of(const char *path)
{
	char *dir = dir_of(path);
	int fd;

	if (!dir)
		return;
	fd = open(dir, O_RDONLY | O_DIRECTORY);
	if (fd >= 0) {
		fsync(fd); /* best effort: some file systems refuse fsync on directories */
		close(fd);
	}
	free(dir);
}

int catacal_file_resolve(const char *path, char **final, struct catacal_diag *diag)
{
	char *cur, *next;
	int depth;

	catacal_diag_clear(diag);
	if (!path || !*path || !final)
		return catacal_diag_set(diag, CATACAL_E_INVAL, "write: no file name");
	*final = NULL;
	cur = strdup(path);
	if (!cur)
		return catacal_diag_set(diag, CATACAL_E_NOMEM, "%s: out of memory", path);
	for (depth = 0;; depth++) {
		struct stat st;
		char buf[PATH_MAX];
		ssize_t n;

		if (lstat(cur, &st) != 0) {
			int err = errno;

			if (err == ENOENT)
				break; /* a new file */
			free(cur);
			return catacal_diag_set(diag, CATACAL_E_IO, "%s: cannot look at it: %s", path,
			                        strerror(err));
		}
		if (S_ISREG(st.st_mode))
			break;
		if (!S_ISLNK(st.st_mode)) {
			free(cur);
			return catacal_diag_set(diag, CATACAL_E_IO,
			                        "%s: not a regular file (a directory, device, FIFO or "
			                        "socket): refusing to replace it",
			                        path);
		}
		if (depth == LINK_MAX_DEPTH) {
			free(cur);
			return catacal_diag_set(diag, CATACAL_E_IO, "%s: too many levels of symbolic links",
			                        path);
		}
		n = readlink(cur, buf, sizeof buf - 1);
		if (n < 0) {
			int err = errno;

			free(cur);
			return catacal_diag_set(diag, CATACAL_E_IO, "%s: cannot read the link: %s", path,
			                        strerror(err));
		}
		buf[n] = '\0';
		if (buf[0] == '/' || !strchr(cur, '/')) {
			next = strdup(buf);
		} else {
			/* relative to the link's directory */
			char *dir = dir_of(cur);
			size_t len = dir ? strlen(dir) + (size_t)n + 2 : 0;

			next = dir ? malloc(len) : NULL;
			if (next)
				snprintf(next, len, "%s/%s", dir, buf);
			free(dir);
		}
		free(cur);
		if (!next)
			return catacal_diag_set(diag, CATACAL_E_NOMEM, "%s: out of memory", path);
		cur = next;
	}
	*final = cur;
	return CATACAL_OK;
}

/*
 * Create a temp file next to @p final: `.NAME.catacal.tmp.PID.XXXXXX`, mode 0666 & ~umask.
 * On success *tmp is malloc'd and *fd open for writing.
 */
static int temp_create(const char *final, char **tmp, int *fd, struct catacal_diag *diag)
{
	const char *slash = strrchr(final, '/'), *base = slash ? slash + 1 : final;
	size_t dlen = (size_t)(base - final), blen = strlen(base), room, total;
	char tail[48];
	mode_t mask;
	int err;

	snprintf(tail, sizeof tail, "%s%ld.XXXXXX", TMP_TAG, (long)getpid());
	room = NAME_MAX - 1 - strlen(tail); /* the leading '.' and the tail */
	if (blen > room)
		blen = room;
	total = dlen + 1 + blen + strlen(tail) + 1;
	*tmp = malloc(total);
	if (!*tmp)
		return catacal_diag_set(diag, CATACAL_E_NOMEM, "%s: out of memory", final);
	memcpy(*tmp, final, dlen);
	(*tmp)[dlen] = '.';
	memcpy(*tmp + dlen + 1, base, blen);
	memcpy(*tmp + dlen + 1 + blen, tail, strlen(tail) + 1);
	*fd = mkstemp(*tmp);
	if (*fd < 0) {
		err = errno;
		free(*tmp);
		*tmp = NULL;
		return catacal_diag_set(diag, CATACAL_E_IO, "%s: cannot create a temporary file: %s",
		                        final, strerror(err));
	}
	/* mkstemp makes 0600 files; give the usual 0666 & ~umask */
	mask = umask(0);
	umask(mask);
	fchmod(*fd, 0666 & ~mask);
	return CATACAL_OK;
}

int catacal_file_write_atomic(const char *path, const void *data, size_t len,
                              struct catacal_diag *diag)
{
	char *final = NULL, *tmp = NULL;
	int fd, err, rc;

	catacal_diag_clear(diag);
	if (!path || !*path || (!data && len > 0))
		return catacal_diag_set(diag, CATACAL_E_INVAL, "write: no file name or no data");
	rc = catacal_file_resolve(path, &final, diag);
	if (rc)
		return rc;
	rc = temp_create(final, &tmp, &fd, diag);
	if (rc) {
		free(final);
		return rc;
	}
	if (write_full(fd, data, len) != 0 || fsync(fd) != 0) {
		err = errno;
		close(fd);
		rc = catacal_diag_set(diag, CATACAL_E_IO, "%s: write failed: %s", path,
		                      strerror(err));
		goto fail;
	}
	if (close(fd) != 0) {
		err = errno;
		rc = catacal_diag_set(diag, CATACAL_E_IO, "%s: close failed: %s", path,
		                      strerror(err));
		goto fail;
	}
	if (rename(tmp, final) != 0) {
		err = errno;
		rc = catacal_diag_set(diag, CATACAL_E_IO, "%s: rename failed: %s", path,
		                      strerror(err));
		goto fail;
	}
	fsync_dir_of(final);
	free(tmp);
	free(final);
	return CATACAL_OK;
fail:
	unlink(tmp);
	free(tmp);
	free(final);
	return rc;
}

/* The PID in a temp name made by temp_create(), or 0 if @p name is not one. */
static long temp_pid(const char *name)
{
	const char *p = NULL, *q = name, *end;
	long pid = 0;

	while ((q = strstr(q, TMP_TAG)) != NULL)
		p = q++;
	if (!p || p == name)
		return 0;
	p += strlen(TMP_TAG);
	for (end = p; *end >= '0' && *end <= '9'; end++)
		if (end - p < 10)
			pid = pid * 10 + (*end - '0');
	if (end == p || end - p > 10 || *end != '.' || strlen(end + 1) != 6)
		return 0;
	return pid;
}

int catacal_file_clean_stale(const char *dir, int *removed, struct catacal_diag *diag)
{
	struct dirent *de;
	DIR *d;
	int count = 0;

	catacal_diag_clear(diag);
	if (removed)
		*removed = 0;
	if (!dir || !*dir)
		return catacal_diag_set(diag, CATACAL_E_INVAL, "clean: no directory");
	d = opendir(dir);
	if (!d) {
		int err = errno;

		return catacal_diag_set(diag, CATACAL_E_IO, "%s: cannot read the directory: %s", dir,
		                        strerror(err));
	}
	while ((de = readdir(d)) != NULL) {
		long pid = temp_pid(de->d_name);
		struct stat st;
		size_t len;
		char *p;

		if (pid <= 0 || pid == (long)getpid())
			continue;
		if (kill((pid_t)pid, 0) == 0 || errno != ESRCH)
			continue; /* its writer may still be running */
		len = strlen(dir) + strlen(de->d_name) + 2;
		p = malloc(len);
		if (!p)
			break;
		snprintf(p, len, "%s/%s", dir, de->d_name);
		if (lstat(p, &st) == 0 && S_ISREG(st.st_mode) && unlink(p) == 0)
			count++;
		free(p);
	}
	closedir(d);
	if (removed)
		*removed = count;
	return CATACAL_OK;
}

/* ---- sets of outputs ----------------------------------------------------------------- */

struct set_entry {
	char *target; /* as given */
	char *final;  /* where it lands (symlinks followed) */
	char *tmp;    /* the staging file */
	char *backup; /* a hard link to the old file during the commit, or NULL */
	int had_old;  /* the target existed when the commit began */
};

struct catacal_file_set {
	struct set_entry *e;
	int n, cap;
	int committed;
	char *cleaned; /* the directory cleaned of stale temps last (one scan per directory) */
};

struct catacal_file_set *catacal_file_set_new(void)
{
	return calloc(1, sizeof(struct catacal_file_set));
}

int catacal_file_set_add(struct catacal_file_set *s, const char *target, const char **staging,
                         struct catacal_diag *diag)
{
	struct set_entry *e;
	char *final = NULL, *dir;
	int rc, fd, i;

	catacal_diag_clear(diag);
	if (!s || !target || !*target || !staging)
		return catacal_diag_set(diag, CATACAL_E_INVAL, "output set: no file name");
	*staging = NULL;
	if (s->committed)
		return catacal_diag_set(diag, CATACAL_E_INVAL, "output set: already committed");
	rc = catacal_file_resolve(target, &final, diag);
	if (rc)
		return rc;
	for (i = 0; i < s->n; i++)
		if (strcmp(s->e[i].final, final) == 0) {
			free(final);
			return catacal_diag_set(diag, CATACAL_E_INVAL,
			                        "%s: given as two outputs of the same run", target);
		}
	/* the leftovers of killed runs in that directory go first */
	dir = dir_of(final);
	if (dir && (!s->cleaned || strcmp(s->cleaned, dir) != 0)) {
		catacal_file_clean_stale(dir, NULL, NULL);
		free(s->cleaned);
		s->cleaned = dir;
	} else {
		free(dir);
	}
	if (s->n == s->cap) {
		int cap = s->cap ? 2 * s->cap : 8;
		struct set_entry *ne = realloc(s->e, (size_t)cap * sizeof *ne);

		if (!ne) {
			free(final);
			return catacal_diag_set(diag, CATACAL_E_NOMEM, "%s: out of memory", target);
		}
		s->e = ne;
		s->cap = cap;
	}
	e = &s->e[s->n];
	memset(e, 0, sizeof *e);
	e->final = final;
	e->target = strdup(target);
	if (!e->target) {
		free(final);
		return catacal_diag_set(diag, CATACAL_E_NOMEM, "%s: out of memory", target);
	}
	rc = temp_create(final, &e->tmp, &fd, diag);
	if (rc) {
		free(e->target);
		free(final);
		return rc;
	}
	close(fd);
	s->n++;
	*staging = e->tmp;
	return CATACAL_OK;
}

/* Put the old files back after a failed commit (entries 0 .. upto - 1 were renamed). */
static void set_roll_back(struct catacal_file_set *s, int upto)
{
	int i;

	for (i = 0; i < upto; i++) {
		struct set_entry *e = &s->e[i];

		if (e->backup)
			rename(e->backup, e->final);
		else if (!e->had_old)
			unlink(e->final);
		/* else: no hard link could be made (a file system without them): the new file
		 * stays, as it would after catacal_file_write_atomic() */
	}
}

int catacal_file_set_commit(struct catacal_file_set *s, struct catacal_diag *diag)
{
	int i, rc = CATACAL_OK;

	catacal_diag_clear(diag);
	if (!s || s->committed)
		return catacal_diag_set(diag, CATACAL_E_INVAL, "output set: nothing to commit");
	/* every staged file is on disk before any target changes */
	for (i = 0; i < s->n; i++) {
		int fd = open(s->e[i].tmp, O_RDONLY);

		if (fd < 0 || fsync(fd) != 0) {
			int err = errno;

			if (fd >= 0)
				close(fd);
			return catacal_diag_set(diag, CATACAL_E_IO, "%s: cannot sync the new file: %s",
			                        s->e[i].target, strerror(err));
		}
		close(fd);
	}
	/* the old files stay reachable through hard links until every rename succeeded */
	for (i = 0; i < s->n; i++) {
		struct set_entry *e = &s->e[i];
		struct stat st;
		int fd;

		if (lstat(e->final, &st) != 0)
			continue;
		e->had_old = 1;
		if (!S_ISREG(st.st_mode)) {
			rc = catacal_diag_set(diag, CATACAL_E_IO,
			                      "%s: no longer a regular file: refusing to replace it",
			                      e->target);
			goto fail_backups;
		}
		rc = temp_create(e->final, &e->backup, &fd, diag);
		if (rc)
			goto fail_backups;
		close(fd);
		unlink(e->backup);
		if (link(e->final, e->backup) != 0) {
			int err = errno;

			free(e->backup);
			e->backup = NULL;
			/* vfat and some network file systems have no hard links: commit without
			 * the way back for this file rather than not at all */
			if (err == EPERM || err == EXDEV || err == ENOTSUP || err == EOPNOTSUPP ||
			    err == EMLINK)
				continue;
			rc = catacal_diag_set(diag, CATACAL_E_IO, "%s: cannot keep the old file: %s",
			                      e->target, strerror(err));
			goto fail_backups;
		}
	}
	for (i = 0; i < s->n; i++) {
		if (rename(s->e[i].tmp, s->e[i].final) != 0) {
			int err = errno;

			rc = catacal_diag_set(diag, CATACAL_E_IO, "%s: rename failed: %s",
			                      s->e[i].target, strerror(err));
			set_roll_back(s, i);
			goto fail_backups;
		}
		free(s->e[i].tmp);
		s->e[i].tmp = NULL;
	}
	for (i = 0; i < s->n; i++) {
		if (s->e[i].backup)
			unlink(s->e[i].backup);
		fsync_dir_of(s->e[i].final);
	}
	s->committed = 1;
	return CATACAL_OK;
fail_backups:
	for (i = 0; i < s->n; i++)
		if (s->e[i].backup) {
			unlink(s->e[i].backup);
			free(s->e[i].backup);
			s->e[i].backup = NULL;
		}
	return rc;
}

void catacal_file_set_free(struct catacal_file_set *s)
{
	int i;

	if (!s)
		return;
	for (i = 0; i < s->n; i++) {
		if (s->e[i].tmp)
			unlink(s->e[i].tmp);
		free(s->e[i].tmp);
		free(s->e[i].backup);
		free(s->e[i].final);
		free(s->e[i].target);
	}
	free(s->e);
	free(s->cleaned);
	free(s);
}

int catacal_file_read_all(const char *path, size_t max_len, char **data, size_t *len,
                          struct catacal_diag *diag)
{
	struct stat st;
	char *buf;
	size_t got = 0;
	int fd, err;

	catacal_diag_clear(diag);
	if (!path || !data || !len)
		return catacal_diag_set(diag, CATACAL_E_INVAL, "read: no file name");
	*data = NULL;
	*len = 0;
	fd = open(path, O_RDONLY);
	if (fd < 0) {
		err = errno;
		return catacal_diag_set(diag, err == ENOENT || err == EACCES ? CATACAL_E_NOENT
		                                                             : CATACAL_E_IO,
		                        "%s: cannot open: %s", path, strerror(err));
	}
	if (fstat(fd, &st) != 0 || !S_ISREG(st.st_mode)) {
		close(fd);
		return catacal_diag_set(diag, CATACAL_E_IO, "%s: not a regular file", path);
	}
	if ((unsigned long long)st.st_size > (unsigned long long)max_len) {
		close(fd);
		return catacal_diag_set(diag, CATACAL_E_RANGE,
		                        "%s: %lld bytes, more than the %zu this reader accepts", path,
		                        (long long)st.st_size, max_len);
	}
	buf = malloc((size_t)st.st_size + 1);
	if (!buf) {
		close(fd);
		return catacal_diag_set(diag, CATACAL_E_NOMEM, "%s: out of memory", path);
	}
	while (got < (size_t)st.st_size) {
		ssize_t n = read(fd, buf + got, (size_t)st.st_size - got);

		if (n < 0 && errno == EINTR)
			continue;
		if (n < 0) {
			err = errno;
			free(buf);
			close(fd);
			return catacal_diag_set(diag, CATACAL_E_IO, "%s: read failed: %s", path,
			                        strerror(err));
		}
		if (n == 0)
			break; /* the file shrank while we read it: take what is there */
		got += (size_t)n;
	}
	close(fd);
	buf[got] = '\0';
	*data = buf;
	*len = got;
	return CATACAL_OK;
}
