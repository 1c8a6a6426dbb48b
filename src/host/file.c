/*
 * Whole-file reads and atomic writes. The write sequence is the one that survives a crash
 * on POSIX file systems: write a temp file next to the target, fsync it, rename it over
 * the target, fsync the directory.
 */
#include <errno.h>
#include <fcntl.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "catacal/file.h"
#include "host.h"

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

static void fsync_dir_of(const char *path)
{
	char *dir = strdup(path), *slash;
	int fd;

	if (!dir)
		return;
	slash = strrchr(dir, '/');
	if (slash == dir)
		slash[1] = '\0';
	else if (slash)
		*slash = '\0';
	else
		strcpy(dir, ".");
	fd = open(dir, O_RDONLY | O_DIRECTORY);
	if (fd >= 0) {
		fsync(fd); /* best effort: some file systems refuse fsync on directories */
		close(fd);
	}
	free(dir);
}

int catacal_file_write_atomic(const char *path, const void *data, size_t len,
                              struct catacal_diag *diag)
{
	size_t plen;
	char *tmp;
	int fd, err;
	mode_t mask;

	catacal_diag_clear(diag);
	if (!path || !*path || (!data && len > 0))
		return catacal_diag_set(diag, CATACAL_E_INVAL, "write: no file name or no data");
	plen = strlen(path);
	tmp = malloc(plen + 16);
	if (!tmp)
		return catacal_diag_set(diag, CATACAL_E_NOMEM, "%s: out of memory", path);
	memcpy(tmp, path, plen);
	memcpy(tmp + plen, ".tmp.XXXXXX", 12);
	fd = mkstemp(tmp);
	if (fd < 0) {
		err = errno;
		free(tmp);
		return catacal_diag_set(diag, CATACAL_E_IO, "%s: cannot create a temporary file: %s",
		                        path, strerror(err));
	}
	/* mkstemp makes 0600 files; give the usual 0666 & ~umask */
	mask = umask(0);
	umask(mask);
	fchmod(fd, 0666 & ~mask);
	if (write_full(fd, data, len) != 0 || fsync(fd) != 0) {
		err = errno;
		close(fd);
		unlink(tmp);
		free(tmp);
		return catacal_diag_set(diag, CATACAL_E_IO, "%s: write failed: %s", path,
		                        strerror(err));
	}
	if (close(fd) != 0) {
		err = errno;
		unlink(tmp);
		free(tmp);
		return catacal_diag_set(diag, CATACAL_E_IO, "%s: close failed: %s", path,
		                        strerror(err));
	}
	if (rename(tmp, path) != 0) {
		err = errno;
		unlink(tmp);
		free(tmp);
		return catacal_diag_set(diag, CATACAL_E_IO, "%s: rename failed: %s", path,
		                        strerror(err));
	}
	free(tmp);
	fsync_dir_of(path);
	return CATACAL_OK;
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
