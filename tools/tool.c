/*
 * Helpers shared by the catacal tools.
 */
#include <errno.h>
#include <limits.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "catacal/common.h"
#include "catacal/detect.h"
#include "catacal/file.h"
#include "catacal/imageio.h"
#include "tool.h"

static const char *progname = "catacal";

void tool_init(const char *argv0)
{
	const char *slash = argv0 ? strrchr(argv0, '/') : NULL;

	if (argv0)
		progname = slash ? slash + 1 : argv0;
}

const char *tool_name(void)
{
	return progname;
}

static void vmsg(const char *fmt, va_list ap, int err)
{
	fprintf(stderr, "%s: ", progname);
	vfprintf(stderr, fmt, ap);
	if (err)
		fprintf(stderr, ": %s", strerror(err));
	fputc('\n', stderr);
}

void tool_die(const char *fmt, ...)
{
	va_list ap;

	va_start(ap, fmt);
	vmsg(fmt, ap, 0);
	va_end(ap);
	exit(EXIT_FAILURE);
}

void tool_die_perror(const char *fmt, ...)
{
	int err = errno;
	va_list ap;

	va_start(ap, fmt);
	vmsg(fmt, ap, err);
	va_end(ap);
	exit(EXIT_FAILURE);
}

void tool_warn(const char *fmt, ...)
{
	va_list ap;

	va_start(ap, fmt);
	vmsg(fmt, ap, 0);
	va_end(ap);
}

void tool_version(void)
{
	printf("%s (catacal) %s\n", progname, CATACAL_VERSION_STRING);
	exit(EXIT_SUCCESS);
}

static int usage_status = EXIT_FAILURE;

void tool_set_usage_status(int status)
{
	usage_status = status;
}

/* A bad option value: exit status usage_status (tool_status.h). */
static TOOL_NORETURN void usage_die(const char *fmt, ...) TOOL_PRINTF(1, 2);

static void usage_die(const char *fmt, ...)
{
	va_list ap;

	va_start(ap, fmt);
	vmsg(fmt, ap, 0);
	va_end(ap);
	exit(usage_status);
}

double tool_now_s(void)
{
	return catacal_detect_host_clock(NULL);
}

double tool_parse_double(const char *opt, const char *s)
{
	char *end;
	double x;

	errno = 0;
	x = strtod(s, &end);
	if (end == s || *end || errno == ERANGE || !isfinite(x))
		usage_die("%s: '%s' is not a finite number", opt, s);
	return x;
}

int tool_parse_int(const char *opt, const char *s, int lo, int hi)
{
	char *end;
	long x;

	errno = 0;
	x = strtol(s, &end, 10);
	if (end == s || *end || errno == ERANGE)
		usage_die("%s: '%s' is not an integer", opt, s);
	if (x < lo || x > hi)
		usage_die("%s: %ld is out of range (%d .. %d)", opt, x, lo, hi);
	return (int)x;
}

void tool_parse_size(const char *opt, const char *s, int max, int *w, int *h)
{
	char *end;
	long a, b;

	errno = 0;
	a = strtol(s, &end, 10);
	if (end == s || (*end != 'x' && *end != 'X'))
		usage_die("%s: '%s' is not WIDTHxHEIGHT", opt, s);
	s = end + 1;
	b = strtol(s, &end, 10);
	if (end == s || *end || errno == ERANGE)
		usage_die("%s: '%s' is not WIDTHxHEIGHT", opt, s);
	if (a < 1 || b < 1 || a > max || b > max)
		usage_die("%s: %ldx%ld: each side must be 1 .. %d", opt, a, b, max);
	*w = (int)a;
	*h = (int)b;
}

int tool_parse_list(const char *opt, const char *s, double *out, int max)
{
	char *copy = strdup(s), *tok, *save = NULL;
	int n = 0;

	if (!copy)
		tool_die("out of memory");
	for (tok = strtok_r(copy, ",", &save); tok; tok = strtok_r(NULL, ",", &save)) {
		if (n == max)
			usage_die("%s: more than %d values", opt, max);
		out[n++] = tool_parse_double(opt, tok);
	}
	free(copy);
	return n;
}

int tool_write_image(const char *target, const char *staging, const struct catacal_image *img,
                     struct catacal_diag *diag)
{
	unsigned char *buf = NULL;
	size_t len = 0;
	int rc = catacal_image_encode(img, catacal_filetype_of_name(target), 0, &buf, &len, diag);

	if (rc == CATACAL_OK)
		rc = catacal_file_write_atomic(staging, buf, len, diag);
	free(buf);
	return rc;
}
