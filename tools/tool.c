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
#include <unistd.h>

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

/* ---- JSON, also on failure (issue 13 item 4) ------------------------------------------- */

static const char *json_path; /* where this run's JSON goes ("-": stdout), or NULL */
static const char *json_key = "catacal";
static int json_version = 1;
static const char *json_stage = "";
static int json_code;

void tool_json_str(FILE *f, const char *s)
{
	fputc('"', f);
	for (; s && *s; s++) {
		unsigned char ch = (unsigned char)*s;

		if (ch == '"' || ch == '\\')
			fprintf(f, "\\%c", ch);
		else if (ch < 0x20)
			fprintf(f, "\\u%04x", ch);
		else
			fputc(ch, f);
	}
	fputc('"', f);
}

void tool_json_num(FILE *f, double v)
{
	if (isfinite(v))
		fprintf(f, "%.17g", v);
	else
		fprintf(f, "null");
}

void tool_json_head(FILE *f, int ok)
{
	fprintf(f, "{\n  \"%s\": %d,\n  \"tool\": ", json_key, json_version);
	tool_json_str(f, progname);
	fprintf(f, ",\n  \"version\": ");
	tool_json_str(f, CATACAL_VERSION_STRING);
	fprintf(f, ",\n  \"ok\": %s", ok ? "true" : "false");
}

void tool_json_target(const char *path, const char *key, int version)
{
	json_path = path;
	json_key = key;
	json_version = version;
}

void tool_json_prescan(int argc, char **argv, const char *key, int version)
{
	int i;

	for (i = 1; i < argc; i++) {
		const char *a = argv[i];
		const char *v = NULL;

		if (strcmp(a, "--") == 0)
			break;
		if ((strcmp(a, "-j") == 0 || strcmp(a, "--json") == 0) && i + 1 < argc)
			v = argv[i + 1];
		else if (strncmp(a, "--json=", 7) == 0)
			v = a + 7;
		else if (strncmp(a, "-j", 2) == 0 && a[2])
			v = a + 2;
		/* all digits: catacal-unwarp's old -j N (threads), not a file */
		if (v && *v && strspn(v, "0123456789") != strlen(v))
			tool_json_target(v, key, version);
	}
}

void tool_json_stage(const char *stage)
{
	json_stage = stage ? stage : "";
}

void tool_json_code(int code)
{
	json_code = code;
}

/* The failure's JSON where the run's JSON goes: the exit status, the CATACAL_E_* code
   (or null), the stage and the message; written once, atomically to a file. */
static void json_failure(int status, const char *msg)
{
	struct catacal_diag diag;
	const char *path = json_path;
	char *buf = NULL;
	size_t len = 0;
	FILE *f;

	if (!path)
		return;
	json_path = NULL; /* once, and not again from a failure below */
	f = open_memstream(&buf, &len);
	if (!f)
		return;
	tool_json_head(f, 0);
	fprintf(f, ",\n  \"error\": {\"exit_status\": %d, \"code\": ", status);
	if (json_code)
		fprintf(f, "%d, \"code_text\": ", json_code), tool_json_str(f, catacal_strerror(json_code));
	else
		fprintf(f, "null, \"code_text\": null");
	fprintf(f, ", \"stage\": ");
	tool_json_str(f, json_stage);
	fprintf(f, ", \"message\": ");
	tool_json_str(f, msg);
	fprintf(f, "}\n}\n");
	if (fclose(f) != 0) {
		free(buf);
		return;
	}
	if (tool_is_std(path)) {
		fwrite(buf, 1, len, stdout);
		fflush(stdout);
	} else if (catacal_file_write_atomic(path, buf, len, &diag)) {
		fprintf(stderr, "%s: %s\n", progname, diag.msg);
	}
	free(buf);
}

/* print "prog: message" and write the failure's JSON */
static void vfail(int status, const char *fmt, va_list ap, int err)
{
	char msg[2048];
	int n = vsnprintf(msg, sizeof msg, fmt, ap);

	if (err && n >= 0 && (size_t)n < sizeof msg)
		snprintf(msg + n, sizeof msg - (size_t)n, ": %s", strerror(err));
	fprintf(stderr, "%s: %s\n", progname, msg);
	json_failure(status, msg);
}

void tool_vfail(int status, const char *fmt, va_list ap)
{
	vfail(status, fmt, ap, 0);
	exit(status);
}

void tool_die(const char *fmt, ...)
{
	va_list ap;

	va_start(ap, fmt);
	vfail(EXIT_FAILURE, fmt, ap, 0);
	va_end(ap);
	exit(EXIT_FAILURE);
}

void tool_die_perror(const char *fmt, ...)
{
	int err = errno;
	va_list ap;

	va_start(ap, fmt);
	vfail(EXIT_FAILURE, fmt, ap, err);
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
	vfail(usage_status, fmt, ap, 0);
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
	/* stdout has no extension: PGM/PPM, which every reader of a pipe here takes */
	enum catacal_filetype type =
	    tool_is_std(target) ? CATACAL_FILETYPE_PNM : catacal_filetype_of_name(target);
	int rc = catacal_image_encode(img, type, 0, &buf, &len, diag);

	if (rc == CATACAL_OK)
		rc = catacal_file_write_atomic(staging, buf, len, diag);
	free(buf);
	return rc;
}

/* ---- "-" for stdin and stdout ---------------------------------------------------------- */

static char stdin_copy[4096];  /* tool_input()'s temp file, or "" */
static char stdout_stage[4096]; /* tool_stage()'s temp file for "-", or "" */
static const char *stdout_owner; /* what has stdout, or NULL */

static void remove_temps(void)
{
	if (stdin_copy[0])
		unlink(stdin_copy);
	if (stdout_stage[0])
		unlink(stdout_stage);
}

/* a temp file "catacal-WHAT.XXXXXX" in $TMPDIR (or /tmp), its name into @p path */
static int temp_file(const char *what, char *path, size_t size)
{
	static int registered;
	const char *dir = getenv("TMPDIR");
	int fd;

	if (!dir || !*dir)
		dir = "/tmp";
	if (snprintf(path, size, "%s/catacal-%s.XXXXXX", dir, what) >= (int)size) {
		path[0] = '\0';
		errno = ENAMETOOLONG;
		return -1;
	}
	fd = mkstemp(path);
	if (fd < 0) {
		path[0] = '\0';
		return -1;
	}
	if (!registered) {
		atexit(remove_temps);
		registered = 1;
	}
	return fd;
}

int tool_is_std(const char *path)
{
	return path && strcmp(path, "-") == 0;
}

const char *tool_input(const char *path)
{
	char buf[65536];
	size_t n;
	int fd;

	if (!tool_is_std(path))
		return path;
	if (stdin_copy[0]) {
		fprintf(stderr, "%s: only one input can be '-' (stdin)\n", progname);
		exit(2);
	}
	fd = temp_file("stdin", stdin_copy, sizeof stdin_copy);
	if (fd < 0) {
		fprintf(stderr, "%s: stdin: cannot make a temp file: %s\n", progname, strerror(errno));
		exit(3);
	}
	while ((n = fread(buf, 1, sizeof buf, stdin)) > 0) {
		size_t off = 0;

		while (off < n) {
			ssize_t w = write(fd, buf + off, n - off);

			if (w < 0 && errno == EINTR)
				continue;
			if (w < 0) {
				fprintf(stderr, "%s: stdin: cannot copy to %s: %s\n", progname, stdin_copy,
				        strerror(errno));
				close(fd);
				exit(3);
			}
			off += (size_t)w;
		}
	}
	if (ferror(stdin)) {
		fprintf(stderr, "%s: stdin: read failed\n", progname);
		close(fd);
		exit(3);
	}
	close(fd);
	return stdin_copy;
}

int tool_read_image(const char *path, enum catacal_image_want want, struct catacal_image *img,
                    struct catacal_diag *diag)
{
	if (!tool_is_std(path))
		return catacal_image_read(path, want, 0, img, diag);
	return catacal_image_read_stream(stdin, "stdin", want, 0, img,
	                                 diag);
}

void tool_claim_stdout(const char *what)
{
	if (stdout_owner) {
		fprintf(stderr, "%s: %s and %s both go to '-' (stdout): give one of them a file\n",
		        progname, stdout_owner, what);
		exit(2);
	}
	stdout_owner = what;
}

int tool_stdout_taken(void)
{
	return stdout_owner != NULL;
}

const char *tool_stage(struct catacal_file_set *set, const char *target)
{
	struct catacal_diag diag;
	const char *staging;
	int fd;

	if (tool_is_std(target)) {
		tool_claim_stdout("an output");
		fd = temp_file("stdout", stdout_stage, sizeof stdout_stage);
		if (fd < 0) {
			fprintf(stderr, "%s: stdout: cannot make a temp file: %s\n", progname,
			        strerror(errno));
			exit(7);
		}
		close(fd);
		return stdout_stage;
	}
	if (!set)
		return target; /* no set: the writer writes there itself (atomically) */
	if (catacal_file_set_add(set, target, &staging, &diag)) {
		fprintf(stderr, "%s: output stage: %s\n", progname, diag.msg);
		exit(7);
	}
	return staging;
}

int tool_flush_stdout(void)
{
	char buf[65536];
	size_t n;
	FILE *f;
	int ok = 1;

	if (!stdout_stage[0])
		return 0;
	f = fopen(stdout_stage, "rb");
	if (!f) {
		fprintf(stderr, "%s: stdout: cannot reopen %s: %s\n", progname, stdout_stage,
		        strerror(errno));
		return -1;
	}
	while (ok && (n = fread(buf, 1, sizeof buf, f)) > 0)
		ok = fwrite(buf, 1, n, stdout) == n;
	ok = ok && !ferror(f) && fflush(stdout) == 0;
	fclose(f);
	unlink(stdout_stage);
	stdout_stage[0] = '\0';
	if (!ok)
		fprintf(stderr, "%s: stdout: write failed: %s\n", progname, strerror(errno));
	return ok ? 0 : -1;
}

int tool_first_key_is(const char *path, const char *key)
{
	char line[512];
	size_t n = strlen(key);
	FILE *f = fopen(path, "r");
	int is = 0;

	if (!f)
		return 0;
	while (fgets(line, sizeof line, f)) {
		const char *p = line + strspn(line, " \t");

		if (*p == '#' || *p == '\n' || *p == '\r' || !*p)
			continue;
		is = strncmp(p, key, n) == 0 && (p[n] == ' ' || p[n] == '\t' || p[n] == '=');
		break;
	}
	fclose(f);
	return is;
}
