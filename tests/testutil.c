#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>
#include <math.h>

#include "testutil.h"

TCase *tu_tcase(const char *name, double seconds)
{
	TCase *tc = tcase_create(name);

	tcase_set_timeout(tc, seconds); /* Check multiplies by CK_TIMEOUT_MULTIPLIER */
	return tc;
}

static char tmpdir[4096];

static void rm_tmpdir(void)
{
	char cmd[4200];

	if (tmpdir[0]) {
		snprintf(cmd, sizeof cmd, "rm -rf '%s'", tmpdir);
		if (system(cmd) != 0)
			fprintf(stderr, "could not remove %s\n", tmpdir);
		tmpdir[0] = '\0';
	}
}

const char *tu_tmpdir(void)
{
	if (!tmpdir[0]) {
		const char *base = getenv("TMPDIR");

		snprintf(tmpdir, sizeof tmpdir, "%s/catacal-test-XXXXXX", base && *base ? base : "/tmp");
		if (!mkdtemp(tmpdir)) {
			perror("mkdtemp");
			abort();
		}
		atexit(rm_tmpdir);
	}
	return tmpdir;
}

const char *tu_tmp(const char *name)
{
	/* every call gets its own buffer, so two paths never alias; a test that asks for more
	   than the budget (per process: each Check test runs in its own fork) stops loudly */
	static char *paths[TU_TMP_BUDGET];
	static int used;
	size_t n;

	if (used == TU_TMP_BUDGET) {
		fprintf(stderr, "tu_tmp: more than %d paths in one test\n", TU_TMP_BUDGET);
		abort();
	}
	n = strlen(tu_tmpdir()) + 1 + strlen(name) + 1;
	paths[used] = malloc(n);
	if (!paths[used]) {
		perror("tu_tmp");
		abort();
	}
	snprintf(paths[used], n, "%s/%s", tu_tmpdir(), name);
	return paths[used++];
}

void tu_write_file(const char *path, const void *data, size_t len)
{
	FILE *f = fopen(path, "wb");

	if (!f || fwrite(data, 1, len, f) != len || fclose(f) != 0) {
		perror(path);
		abort();
	}
}

char *tu_read_file(const char *path, size_t *len)
{
	FILE *f = fopen(path, "rb");
	char *buf = NULL;
	size_t n = 0, cap = 0;

	if (!f)
		return NULL;
	for (;;) {
		if (n + 4096 + 1 > cap) {
			cap = (n + 4096 + 1) * 2;
			buf = realloc(buf, cap);
			if (!buf)
				abort();
		}
		size_t got = fread(buf + n, 1, 4096, f);

		n += got;
		if (got < 4096)
			break;
	}
	fclose(f);
	buf[n] = '\0';
	if (len)
		*len = n;
	return buf;
}

int tu_run(char **out, const char *fmt, ...)
{
	char cmd[8192];
	va_list ap;
	FILE *p;
	char *buf = NULL;
	size_t n = 0, cap = 0;
	int st;

	va_start(ap, fmt);
	vsnprintf(cmd, sizeof cmd - 8, fmt, ap);
	va_end(ap);
	strcat(cmd, " 2>&1");
	p = popen(cmd, "r");
	if (!p)
		return -1;
	for (;;) {
		if (n + 4096 + 1 > cap) {
			cap = (n + 4096 + 1) * 2;
			buf = realloc(buf, cap);
			if (!buf)
				abort();
		}
		size_t got = fread(buf + n, 1, 4096, p);

		n += got;
		if (got == 0)
			break;
	}
	buf[n] = '\0';
	st = pclose(p);
	if (out)
		*out = buf;
	else
		free(buf);
	return WIFEXITED(st) ? WEXITSTATUS(st) : -1;
}

double tu_reldiff(double a, double b, double floor)
{
	double m = fabs(a) > fabs(b) ? fabs(a) : fabs(b);

	if (m < floor)
		m = floor;
	return fabs(a - b) / m;
}
