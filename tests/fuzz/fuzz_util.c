/*
 * What the fuzz targets share: the input as text, a private directory for the readers
 * that take a file name, and the check of a reader's return.
 */
#include <dirent.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "fuzz.h"

static char dir_path[256];

void fuzz_fail(const char *target, const char *fmt, ...)
{
	va_list ap;

	fprintf(stderr, "fuzz %s: ", target);
	va_start(ap, fmt);
	vfprintf(stderr, fmt, ap);
	va_end(ap);
	fputc('\n', stderr);
	abort();
}

char *fuzz_text(const uint8_t *data, size_t size)
{
	char *t = malloc(size + 1);

	if (!t)
		fuzz_fail("text", "out of memory for %zu bytes", size);
	if (size)
		memcpy(t, data, size);
	t[size] = '\0';
	return t;
}

/* Remove @p path and, if it is a directory, what it holds (two levels are all we make). */
static void remove_tree(const char *path, int depth)
{
	DIR *d = depth < 3 ? opendir(path) : NULL;
	struct dirent *e;
	char sub[512];

	if (d) {
		while ((e = readdir(d)) != NULL) {
			if (strcmp(e->d_name, ".") == 0 || strcmp(e->d_name, "..") == 0)
				continue;
			snprintf(sub, sizeof sub, "%s/%s", path, e->d_name);
			remove_tree(sub, depth + 1);
		}
		closedir(d);
		rmdir(path);
	} else {
		unlink(path);
	}
}

static pid_t dir_owner;

static void remove_dir(void)
{
	if (dir_path[0] && getpid() == dir_owner)
		remove_tree(dir_path, 0);
}

const char *fuzz_dir(void)
{
	const char *base = getenv("TMPDIR");
	struct stat st;

	if (dir_path[0])
		return dir_path;
	if (!base || !*base)
		base = stat("/dev/shm", &st) == 0 && S_ISDIR(st.st_mode) &&
		               access("/dev/shm", W_OK) == 0
		           ? "/dev/shm"
		           : "/tmp";
	snprintf(dir_path, sizeof dir_path, "%s/catacal-fuzz.XXXXXX", base);
	if (!mkdtemp(dir_path))
		fuzz_fail("dir", "cannot make a directory %s", dir_path);
	dir_owner = getpid();
	atexit(remove_dir);
	return dir_path;
}

static void write_whole(const char *path, const void *data, size_t size)
{
	FILE *f = fopen(path, "wb");

	if (!f || (size && fwrite(data, 1, size, f) != size) || fclose(f) != 0)
		fuzz_fail("file", "cannot write %s", path);
}

const char *fuzz_path(const char *name)
{
	static char paths[4][512];
	static int next;
	char *p = paths[next++ & 3];

	snprintf(p, sizeof paths[0], "%s/%s", fuzz_dir(), name);
	return p;
}

static char *slurp(const char *path, size_t *len)
{
	FILE *f = fopen(path, "rb");
	char *buf = NULL;
	size_t cap = 0, n = 0, got;

	if (!f)
		return NULL;
	do {
		if (n == cap) {
			char *nb = realloc(buf, cap = cap ? 2 * cap : 4096);

			if (!nb) {
				free(buf);
				fclose(f);
				return NULL;
			}
			buf = nb;
		}
		got = fread(buf + n, 1, cap - n, f);
		n += got;
	} while (got > 0);
	fclose(f);
	*len = n;
	return buf;
}

int fuzz_same_file(const char *a, const char *b)
{
	size_t la = 0, lb = 0;
	char *da = slurp(a, &la), *db = slurp(b, &lb);
	int same = da && db && la == lb && memcmp(da, db, la) == 0;

	free(da);
	free(db);
	return same;
}

const char *fuzz_file(const char *name, const void *data, size_t size)
{
	static char path[512];

	snprintf(path, sizeof path, "%s/%s", fuzz_dir(), name);
	write_whole(path, data, size);
	return path;
}

const char *fuzz_file_in(const char *subdir, const char *name, const void *data, size_t size)
{
	static char path[512];

	snprintf(path, sizeof path, "%s/%s", fuzz_dir(), subdir);
	if (mkdir(path, 0700) != 0 && access(path, W_OK) != 0)
		fuzz_fail("file", "cannot make %s", path);
	snprintf(path, sizeof path, "%s/%s/%s", fuzz_dir(), subdir, name);
	write_whole(path, data, size);
	return path;
}

void fuzz_check_rc(const char *what, int rc, const struct catacal_diag *diag)
{
	if (rc > 0)
		fuzz_fail(what, "returned %d, a positive code", rc);
	if (rc < 0 && strcmp(catacal_strerror(rc), catacal_strerror(-999999)) == 0)
		fuzz_fail(what, "returned %d, which catacal_strerror() does not know", rc);
	if (rc < 0 && (!diag->msg[0] || !memchr(diag->msg, '\0', sizeof diag->msg)))
		fuzz_fail(what, "failed (%d, %s) without a message", rc, catacal_strerror(rc));
	if (rc == CATACAL_OK && diag->msg[0])
		fuzz_fail(what, "succeeded with a message: %.*s", CATACAL_DIAG_MAX, diag->msg);
}

uint32_t fuzz_crc32(const uint8_t *p, size_t n)
{
	uint32_t c = 0xffffffffu;
	size_t i;
	int b;

	for (i = 0; i < n; i++) {
		c ^= p[i];
		for (b = 0; b < 8; b++)
			c = (c >> 1) ^ (0xedb88320u & (0u - (c & 1u)));
	}
	return c ^ 0xffffffffu;
}
