/*
 * catacal-unwarp: apply an unwarp table to a frame, a directory of frames, or a raw YUYV
 * stream. Frames are processed one at a time in reused buffers: memory is the table plus
 * one input and one output frame, whatever the number of frames.
 */
#include <dirent.h>
#include <errno.h>
#include <fcntl.h>
#include <getopt.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>
#include <sys/stat.h>
#include <unistd.h>

#include "catacal.h"
#include "tool.h"
#include "tool_status.h"

#define MAX_THREADS 16

static void usage(void)
{
	printf("Usage: %s [OPTIONS] VIEW.lut IN -o OUT\n"
	       "Unwarp frames with a table made by catacal-lut.\n\n"
	       "IN is a PNG, JPEG or PGM/PPM file, told by its content (OUT: written as its\n"
	       "extension says, .png, .jpg/.jpeg (quality 90), .pgm/.ppm/.pnm; another one is\n"
	       "refused), a directory of them (OUT: a directory, created if needed, same file\n"
	       "names), or with --yuyv a raw stream of YUYV 4:2:2 frames of the table's source\n"
	       "size (OUT: a raw stream of gray or RGB frames). '-' reads the stream from stdin\n"
	       "or writes it to stdout; so do IN '-' and -o - for one frame (OUT: a PGM/PPM).\n"
	       "Files are written atomically.\n\n"
	       "  -o, --output OUT     where to write\n"
	       "  -n, --nearest        nearest neighbour (default: bilinear)\n"
	       "      --gray           gray output from colour frames (BT.601 luma first)\n"
	       "      --yuyv           IN is a raw YUYV stream\n"
	       "      --rgb            with --yuyv: RGB24 output (default: gray, from Y)\n"
	       "      --fill V|R,G,B   colour of pixels outside the mirror (default 0)\n"
	       "      --params FILE    refuse a table not built from this calibration (either\n"
	       "                       model: single-viewpoint or quasi-central)\n"
	       "      --simd NAME      auto, c, sse2, avx2 or neon (default: the best this CPU\n"
	       "                       runs)\n"
	       "      --threads N      split each frame's rows across N threads (default 1;\n"
	       "                       -j N, a number, is the old spelling, kept)\n"
	       "  -j, --json FILE      the summary as JSON (catacal_unwarp 1), also on failure\n"
	       "  -q, --quiet          no summary\n"
	       "  -h, --help           this help\n"
	       "  -V, --version        version\n\n"
	       "A run's outputs are committed together when every frame is done: a failure or a\n"
	       "kill leaves the old outputs (temps of killed runs are removed by the next run).\n"
	       "OUT may not be IN, a file of IN's directory, or IN's directory.\n"
	       TOOL_EXIT_HELP,
	       tool_name());
}

/* Every output of the run, committed at the end (removed if the run fails). */
static struct catacal_file_set *outputs;

static void drop_outputs(void)
{
	catacal_file_set_free(outputs);
	outputs = NULL;
}

/* The staging file for output @p target. */
static const char *stage(const char *target)
{
	struct catacal_diag diag;
	const char *staging;

	if (catacal_file_set_add(outputs, target, &staging, &diag))
		tool_fail(TOOL_EXIT_IO, "%s", diag.msg);
	return staging;
}

/* D2: refuse to write @p out over input @p in (same device and inode, any name). */
static void not_the_input(const char *in, const char *out)
{
	struct stat si, so;

	if (strcmp(out, "-") != 0 && stat(in, &si) == 0 && stat(out, &so) == 0 &&
	    si.st_dev == so.st_dev && si.st_ino == so.st_ino)
		tool_fail(TOOL_EXIT_USAGE, "%s is the input %s: refusing to overwrite an input frame",
		          out, in);
}

struct ctx {
	struct catacal_lut lut;
	struct catacal_remap_options o;
	int threads;
	struct catacal_remap_pool *pool; /* the --threads workers, started once */
	double seconds; /* remap time, all frames */
	long frames;
};

static void remap(struct ctx *c, const struct catacal_image *src, struct catacal_image *dst,
                  const char *what)
{
	double t0 = tool_now_s();
	int rc;

	if (src->width != c->lut.source.width || src->height != c->lut.source.height)
		tool_fail(TOOL_EXIT_INPUT, "%s: a %dx%d frame, but the table maps %dx%d frames", what,
		          src->width, src->height, c->lut.source.width, c->lut.source.height);
	rc = catacal_remap_pool_run(c->pool, &c->lut, src, dst, &c->o);
	if (rc)
		tool_die("%s: %s", what, catacal_strerror(rc));
	c->seconds += tool_now_s() - t0;
	c->frames++;
}

/* one image file to another: PNG, JPEG or PGM/PPM in (by content), out (by extension) */
static void unwarp_file(struct ctx *c, const char *in, const char *out, int gray,
                        struct catacal_image *dst_gray, struct catacal_image *dst_rgb)
{
	struct catacal_image src;
	struct catacal_diag diag;
	int rc;
	struct catacal_image *dst;

	in = tool_input(in); /* '-': stdin, copied (a 16-bit frame is read twice) */
	rc = catacal_image_read(in, gray ? CATACAL_WANT_GREY8 : CATACAL_WANT_ANY, 0, &src, &diag);

	if (rc)
		tool_fail(TOOL_EXIT_INPUT, "%s", diag.msg);
	if (src.format == CATACAL_PIXFMT_GREY16) { /* 16-bit gray: unwarp its 8-bit scaling */
		catacal_image_free(&src);
		rc = catacal_image_read(in, CATACAL_WANT_GREY8, 0, &src, &diag);
		if (rc)
			tool_fail(TOOL_EXIT_INPUT, "%s", diag.msg);
	}
	dst = src.format == CATACAL_PIXFMT_RGB24 ? dst_rgb : dst_gray;
	if (!dst->data && catacal_image_alloc(dst, src.format, c->lut.width, c->lut.height))
		tool_die("out of memory");
	remap(c, &src, dst, in);
	catacal_image_free(&src);
	not_the_input(in, out);
	if (!tool_is_std(out) && catacal_filetype_of_name(out) == CATACAL_FILETYPE_UNKNOWN)
		tool_fail(TOOL_EXIT_USAGE, "%s: unknown image file extension: name the output .png, "
		          ".jpg, .jpeg, .pgm, .ppm or .pnm", out);
	/* '-': a PGM/PPM on stdout once the run is committed */
	rc = tool_write_image(out, tool_is_std(out) ? tool_stage(NULL, out) : stage(out), dst,
	                      &diag);
	if (rc)
		tool_fail(TOOL_EXIT_IO, "%s: %s", out, diag.msg);
}

static int is_frame_name(const char *name)
{
	size_t n = strlen(name);

	return n > 4 && name[0] != '.' && catacal_filetype_of_name(name) != CATACAL_FILETYPE_UNKNOWN;
}

static int cmp_names(const void *a, const void *b)
{
	return strcmp(*(char *const *)a, *(char *const *)b);
}

static void unwarp_dir(struct ctx *c, const char *in, const char *out, int gray)
{
	struct catacal_image dg = {0}, dr = {0};
	char **names = NULL, *pin, *pout;
	size_t n = 0, cap = 0, i;
	struct dirent *de;
	DIR *d = opendir(in);

	if (!d)
		tool_fail(TOOL_EXIT_INPUT, "%s: %s", in, strerror(errno));
	while ((de = readdir(d))) {
		if (!is_frame_name(de->d_name))
			continue;
		if (n == cap) {
			cap = cap ? 2 * cap : 64;
			names = realloc(names, cap * sizeof *names);
			if (!names)
				tool_die("out of memory");
		}
		names[n] = strdup(de->d_name);
		if (!names[n++])
			tool_die("out of memory");
	}
	closedir(d);
	if (n == 0)
		tool_fail(TOOL_EXIT_INPUT, "%s: no .png, .jpg, .jpeg, .pgm, .ppm or .pnm frames in this directory",
		          in);
	qsort(names, n, sizeof *names, cmp_names);
	if (mkdir(out, 0777) != 0 && errno != EEXIST)
		tool_fail(TOOL_EXIT_IO, "%s: cannot create the output directory: %s", out,
		          strerror(errno));
	{
		struct stat si, so;

		/* D2: the same directory under any name would overwrite the input frames */
		if (stat(in, &si) == 0 && stat(out, &so) == 0 && si.st_dev == so.st_dev &&
		    si.st_ino == so.st_ino)
			tool_fail(TOOL_EXIT_USAGE,
			          "%s is the input directory %s: refusing to overwrite the input frames",
			          out, in);
	}
	for (i = 0; i < n; i++) {
		size_t ln = strlen(in) + strlen(names[i]) + 2, lo = strlen(out) + strlen(names[i]) + 2;

		pin = malloc(ln);
		pout = malloc(lo);
		if (!pin || !pout)
			tool_die("out of memory");
		snprintf(pin, ln, "%s/%s", in, names[i]);
		snprintf(pout, lo, "%s/%s", out, names[i]);
		unwarp_file(c, pin, pout, gray, &dg, &dr);
		free(pin);
		free(pout);
		free(names[i]);
	}
	free(names);
	catacal_image_free(&dg);
	catacal_image_free(&dr);
}

static int read_full(FILE *f, uint8_t *buf, size_t len)
{
	size_t got = fread(buf, 1, len, f);

	if (got == len)
		return 1;
	if (got == 0 && feof(f))
		return 0;
	if (ferror(f))
		tool_fail(TOOL_EXIT_INPUT, "reading the stream: %s", strerror(errno));
	tool_fail(TOOL_EXIT_INPUT,
	          "the stream ends inside a frame: not a whole number of %zu-byte frames; no "
	          "output written",
	          len);
}

/* a raw YUYV stream to a raw gray or RGB stream; a file output is committed at the end */
static void unwarp_stream(struct ctx *c, const char *in, const char *out, int rgb)
{
	struct catacal_image src, dst;
	size_t ibytes, obytes;
	FILE *fi, *fo;
	struct stat st;

	if (catacal_image_alloc(&src, CATACAL_PIXFMT_YUYV, c->lut.source.width,
	                        c->lut.source.height))
		tool_fail(TOOL_EXIT_INPUT, "the table's source width %d is odd: no YUYV frame has it",
		          c->lut.source.width);
	if (catacal_image_alloc(&dst, rgb ? CATACAL_PIXFMT_RGB24 : CATACAL_PIXFMT_GREY8,
	                        c->lut.width, c->lut.height))
		tool_die("out of memory");
	ibytes = catacal_image_bytes(&src);
	obytes = catacal_image_bytes(&dst);
	fi = strcmp(in, "-") == 0 ? stdin : fopen(in, "rb");
	if (!fi)
		tool_fail(TOOL_EXIT_INPUT, "%s: %s", in, strerror(errno));
	if (fi != stdin && fstat(fileno(fi), &st) == 0 && S_ISREG(st.st_mode) &&
	    (size_t)st.st_size % ibytes != 0)
		tool_fail(TOOL_EXIT_INPUT,
		          "%s: %lld bytes, not a whole number of %dx%d YUYV frames (%zu bytes each)",
		          in, (long long)st.st_size, src.width, src.height, ibytes);
	if (strcmp(out, "-") == 0) {
		fo = stdout;
	} else {
		if (strcmp(in, "-") != 0)
			not_the_input(in, out);
		fo = fopen(stage(out), "wb");
		if (!fo)
			tool_fail(TOOL_EXIT_IO, "%s: %s", out, strerror(errno));
	}
	while (read_full(fi, src.data, ibytes)) {
		remap(c, &src, &dst, in);
		if (fwrite(dst.data, 1, obytes, fo) != obytes)
			tool_fail(TOOL_EXIT_IO, "%s: write failed: %s", out, strerror(errno));
	}
	if (fi != stdin)
		fclose(fi);
	if (fo != stdout) {
		if (fflush(fo) != 0 || fsync(fileno(fo)) != 0 || fclose(fo) != 0)
			tool_fail(TOOL_EXIT_IO, "%s: write failed: %s", out, strerror(errno));
	} else if (fflush(fo) != 0) {
		tool_fail(TOOL_EXIT_IO, "writing to stdout: %s", strerror(errno));
	}
	catacal_image_free(&src);
	catacal_image_free(&dst);
}

/* this process's peak resident memory in KiB (Linux: VmHWM), or -1 */
static long peak_rss_kib(void)
{
	FILE *f = fopen("/proc/self/status", "r");
	char line[256];
	long kib = -1;

	while (f && fgets(line, sizeof line, f))
		if (strncmp(line, "VmHWM:", 6) == 0)
			kib = strtol(line + 6, NULL, 10);
	if (f)
		fclose(f);
	return kib;
}

static enum catacal_simd parse_simd(const char *s)
{
	static const enum catacal_simd all[] = {CATACAL_SIMD_AUTO, CATACAL_SIMD_NONE,
	                                        CATACAL_SIMD_SSE2, CATACAL_SIMD_AVX2,
	                                        CATACAL_SIMD_NEON};
	size_t i;

	for (i = 0; i < sizeof all / sizeof all[0]; i++)
		if (strcmp(s, catacal_simd_name(all[i])) == 0) {
			if (!catacal_simd_compiled(all[i]))
				tool_fail(TOOL_EXIT_USAGE, "--simd %s: not in this build", s);
			if (all[i] == CATACAL_SIMD_AVX2 && catacal_simd_detect() != CATACAL_SIMD_AVX2)
				tool_fail(TOOL_EXIT_USAGE, "--simd avx2: this CPU has no AVX2");
			return all[i];
		}
	tool_fail(TOOL_EXIT_USAGE, "--simd %s: expected auto, c, sse2, avx2 or neon", s);
}

/* The run as JSON (catacal_unwarp 1), to @p path ("-": stdout), atomically. */
static void write_json(const char *path, const char *lut, const char *in, const char *out,
                       const struct ctx *c)
{
	struct catacal_diag diag;
	char *buf = NULL;
	size_t len = 0;
	FILE *f = open_memstream(&buf, &len);

	tool_json_target(NULL, "catacal_unwarp", 1);
	if (!f)
		tool_die("out of memory");
	tool_json_head(f, 1);
	fprintf(f, ",\n  \"table\": ");
	tool_json_str(f, lut);
	fprintf(f, ",\n  \"input\": ");
	tool_json_str(f, in);
	fprintf(f, ",\n  \"output\": ");
	tool_json_str(f, out);
	fprintf(f, ",\n  \"width\": %d,\n  \"height\": %d,\n  \"frames\": %ld,\n"
	           "  \"interpolation\": \"%s\",\n  \"simd\": \"%s\",\n  \"threads\": %d,\n"
	           "  \"seconds_per_frame\": ",
	        c->lut.width, c->lut.height, c->frames, c->o.interp ? "bilinear" : "nearest",
	        catacal_simd_name(c->o.simd), c->threads);
	tool_json_num(f, c->frames ? c->seconds / (double)c->frames : 0.0);
	fprintf(f, ",\n  \"peak_rss_kib\": %ld\n}\n", peak_rss_kib());
	if (fclose(f) != 0)
		tool_die("out of memory");
	if (tool_is_std(path) ? fwrite(buf, 1, len, stdout) != len || fflush(stdout) != 0
	                      : catacal_file_write_atomic(path, buf, len, &diag) != CATACAL_OK)
		tool_fail(TOOL_EXIT_IO, "--json %s: %s", path, tool_is_std(path) ? "write failed" : diag.msg);
	free(buf);
}

int main(int argc, char **argv)
{
	enum { O_GRAY = 256, O_YUYV, O_RGB, O_FILL, O_PARAMS, O_SIMD, O_THREADS, O_JSON };
	static const struct option opts[] = {
		{"output", required_argument, NULL, 'o'},
		{"nearest", no_argument, NULL, 'n'},
		{"gray", no_argument, NULL, O_GRAY},
		{"yuyv", no_argument, NULL, O_YUYV},
		{"rgb", no_argument, NULL, O_RGB},
		{"fill", required_argument, NULL, O_FILL},
		{"params", required_argument, NULL, O_PARAMS},
		{"simd", required_argument, NULL, O_SIMD},
		{"threads", required_argument, NULL, O_THREADS},
		{"json", required_argument, NULL, O_JSON},
		{"quiet", no_argument, NULL, 'q'},
		{"help", no_argument, NULL, 'h'},
		{"version", no_argument, NULL, 'V'},
		{NULL, 0, NULL, 0},
	};
	const char *output = NULL, *params_path = NULL, *simd = NULL, *json = NULL;
	struct catacal_params params;
	struct catacal_params_quasi qx; /* a quasi-central calibration (catacal/quasi.h) */
	struct catacal_quasi quasi;
	struct catacal_diag diag;
	struct ctx c;
	struct stat st;
	double fill[3];
	int opt, rc, gray = 0, yuyv = 0, rgb = 0, quiet = 0, nfill = 0, i;

	tool_init(argv[0]);
	tool_set_usage_status(TOOL_EXIT_USAGE);
	tool_json_prescan(argc, argv, "catacal_unwarp", 1);
	tool_json_stage("usage");
	memset(&c, 0, sizeof c);
	catacal_remap_options_default(&c.o);
	c.threads = 1;
	while ((opt = getopt_long(argc, argv, "o:nj:qhV", opts, NULL)) != -1) {
		switch (opt) {
		case 'o': output = optarg; break;
		case 'n': c.o.interp = CATACAL_INTERP_NEAREST; break;
		case O_GRAY: gray = 1; break;
		case O_YUYV: yuyv = 1; break;
		case O_RGB: rgb = 1; break;
		case O_FILL: nfill = tool_parse_list("--fill", optarg, fill, 3); break;
		case O_PARAMS: params_path = optarg; break;
		case O_SIMD: simd = optarg; break;
		case 'j': /* -j N (digits): the old spelling of --threads; else the JSON file */
			if (optarg[0] && strspn(optarg, "0123456789") == strlen(optarg))
				c.threads = tool_parse_int("--threads", optarg, 1, MAX_THREADS);
			else
				json = optarg;
			break;
		case O_THREADS: c.threads = tool_parse_int("--threads", optarg, 1, MAX_THREADS); break;
		case O_JSON: json = optarg; break;
		case 'q': quiet = 1; break;
		case 'h': usage(); return EXIT_SUCCESS;
		case 'V': tool_version();
		default: tool_fail(TOOL_EXIT_USAGE, "a bad option (try --help)");
		}
	}
	if (optind != argc - 2)
		tool_fail(TOOL_EXIT_USAGE, "expected VIEW.lut and IN (try --help)");
	if (!output)
		tool_fail(TOOL_EXIT_USAGE, "-o OUT is required");
	if (rgb && !yuyv)
		tool_fail(TOOL_EXIT_USAGE, "--rgb applies to --yuyv streams (PPM frames give RGB output already)");
	if (gray && (yuyv || rgb))
		tool_fail(TOOL_EXIT_USAGE, "--gray applies to PGM/PPM frames (a YUYV stream gives gray by default)");
	if (nfill != 1 && nfill != 3 && nfill != 0)
		tool_fail(TOOL_EXIT_USAGE, "--fill: one gray level or R,G,B");
	for (i = 0; i < nfill; i++) {
		if (fill[i] < 0 || fill[i] > 255)
			tool_fail(TOOL_EXIT_USAGE, "--fill: levels are 0 .. 255");
		c.o.fill[i] = (uint8_t)(fill[i] + 0.5);
	}
	if (nfill == 1)
		c.o.fill[1] = c.o.fill[2] = c.o.fill[0];
	c.o.simd = simd ? parse_simd(simd) : catacal_simd_detect();

	if (tool_is_std(output) && tool_is_std(json))
		tool_fail(TOOL_EXIT_USAGE, "only one output can be '-' (stdout)");
	if (tool_is_std(json)) {
		tool_claim_stdout("--json");
		quiet = 1; /* the summary never mixed into the JSON */
	}
	tool_json_stage("input");
	if (params_path) {
		/* either kind: a table of the quasi-central model carries its hash */
		rc = catacal_params_read_quasi(tool_input(params_path), &params, &qx, &diag);
		if (rc)
			tool_json_code(rc), tool_fail(TOOL_EXIT_INPUT, "%s", diag.msg);
		catacal_params_quasi_model(&params, &qx, &quasi);
	}
	if (params_path && qx.has_quasi)
		rc = catacal_lut_read_quasi(tool_input(argv[optind]), &quasi, &c.lut, NULL, &diag);
	else
		rc = catacal_lut_read(tool_input(argv[optind]), params_path ? &params.model : NULL,
		                      &c.lut, &diag);
	if (rc)
		tool_json_code(rc), tool_fail(TOOL_EXIT_INPUT, "%s", diag.msg);
	tool_json_stage("unwarp");
	if (catacal_remap_pool_open(&c.pool, c.threads) != CATACAL_OK)
		tool_die("cannot start %d threads", c.threads);
	outputs = catacal_file_set_new();
	if (!outputs)
		tool_die("out of memory");
	atexit(drop_outputs); /* a failed run leaves no staged file */

	if (yuyv)
		unwarp_stream(&c, argv[optind + 1], output, rgb);
	else if (!tool_is_std(argv[optind + 1]) && stat(argv[optind + 1], &st) == 0 &&
	         S_ISDIR(st.st_mode))
		unwarp_dir(&c, argv[optind + 1], output, gray);
	else {
		struct catacal_image dg = {0}, dr = {0};

		unwarp_file(&c, argv[optind + 1], output, gray, &dg, &dr);
		catacal_image_free(&dg);
		catacal_image_free(&dr);
	}
	tool_json_stage("output");
	if (catacal_file_set_commit(outputs, &diag))
		tool_fail(TOOL_EXIT_IO, "%s (no output changed)", diag.msg);
	drop_outputs();
	if (tool_flush_stdout())
		exit(TOOL_EXIT_IO);
	if (json)
		write_json(json, argv[optind], argv[optind + 1], output, &c);
	if (!quiet)
		fprintf(strcmp(output, "-") == 0 ? stderr : stdout,
		        "%s: %ld frame%s, %s %s, %d thread%s, %.3f ms per frame (remap only), "
		        "peak RSS %ld KiB\n",
		        output, c.frames, c.frames == 1 ? "" : "s",
		        c.o.interp ? "bilinear" : "nearest", catacal_simd_name(c.o.simd), c.threads,
		        c.threads == 1 ? "" : "s", c.frames ? 1e3 * c.seconds / (double)c.frames : 0.0,
		        peak_rss_kib());
	catacal_remap_pool_close(c.pool);
	catacal_lut_free(&c.lut);
	return EXIT_SUCCESS;
}
