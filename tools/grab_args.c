/*
 * catacal-grab's command line (see grab_args.h).
 */
#include <errno.h>
#include <getopt.h>
#include <math.h>
#include <stdarg.h>
#include <stdlib.h>
#include <string.h>

#include "grab_args.h"

static enum grab_args_result fail(char *err, size_t size, const char *fmt, ...)
	__attribute__((format(printf, 3, 4)));

static enum grab_args_result fail(char *err, size_t size, const char *fmt, ...)
{
	va_list ap;

	if (err && size) {
		va_start(ap, fmt);
		vsnprintf(err, size, fmt, ap);
		va_end(ap);
	}
	return GRAB_ARGS_ERROR;
}

static int parse_int(const char *s, int lo, int hi, int *out)
{
	char *end;
	long x;

	errno = 0;
	x = strtol(s, &end, 10);
	if (end == s || *end || errno == ERANGE || x < lo || x > hi)
		return -1;
	*out = (int)x;
	return 0;
}

static int parse_size(const char *s, int *w, int *h)
{
	char *end;
	long a, b;

	errno = 0;
	a = strtol(s, &end, 10);
	if (end == s || (*end != 'x' && *end != 'X'))
		return -1;
	s = end + 1;
	b = strtol(s, &end, 10);
	if (end == s || *end || errno == ERANGE || a < 1 || b < 1 || a > CATACAL_IMAGE_MAX_DIM ||
	    b > CATACAL_IMAGE_MAX_DIM)
		return -1;
	*w = (int)a;
	*h = (int)b;
	return 0;
}

void grab_usage(FILE *f, const char *prog)
{
	fprintf(f,
	        "Usage: %s [OPTIONS] -o OUT.pgm\n"
	        "       %s [OPTIONS] --count N --output-dir DIR\n"
	        "       %s [-d DEV] --list\n"
	        "Capture gray frames from a V4L2 camera, averaging a static scene to cut noise.\n\n"
	        "  -d, --device DEV         video node or its index (default: /dev/video0)\n"
	        "  -s, --size WxH           frame size (default: the device's current size)\n"
	        "  -f, --format FMT         grey, yuyv, rgb or mjpeg (default: the first of these\n"
	        "                           the device offers)\n"
	        "  -k, --skip N             frames dropped after streaming starts, to let auto\n"
	        "                           exposure settle (default: 5)\n"
	        "  -a, --average M          frames averaged into each image, 1 .. %d (default: 1)\n"
	        "  -c, --control NAME=VAL   set a camera control first, e.g. auto_exposure=off,\n"
	        "                           exposure=100, gain=0 (repeatable, applied in order)\n"
	        "  -n, --count N            images to save (default: 1; above 1 needs -O)\n"
	        "  -O, --output-dir DIR     save frame-0000.pgm, frame-0001.pgm, ... in DIR\n"
	        "  -o, --output FILE        the image to write, as its extension says: .pgm,\n"
	        "                           .png or .jpg (written atomically); '-': a PGM on\n"
	        "                           stdout (catacal-grab -o - | catacal-calib -)\n"
	        "  -t, --timeout S          longest wait for one frame, seconds (default: 2)\n"
	        "  -b, --buffers N          memory-mapped buffers, 2 .. 32 (default: 4)\n"
	        "  -l, --list               print the device's formats, sizes and controls\n"
	        "  -q, --quiet              no summary line on stderr\n"
	        "  -j, --json FILE          the summary as JSON (catacal_grab 1), also on failure\n"
	        "  -h, --help               this help\n"
	        "  -V, --version            version\n\n"
	        "Exit status: 0 on success, 1 on any failure (with a message on stderr).\n",
	        prog, prog, prog, CATACAL_GRAB_MAX_AVERAGE);
}

enum grab_args_result grab_parse_args(int argc, char **argv, struct grab_config *cfg,
                                      char *err, size_t errsize)
{
	static const struct option opts[] = {
		{"device", required_argument, NULL, 'd'},
		{"size", required_argument, NULL, 's'},
		{"format", required_argument, NULL, 'f'},
		{"skip", required_argument, NULL, 'k'},
		{"average", required_argument, NULL, 'a'},
		{"control", required_argument, NULL, 'c'},
		{"count", required_argument, NULL, 'n'},
		{"output-dir", required_argument, NULL, 'O'},
		{"output", required_argument, NULL, 'o'},
		{"timeout", required_argument, NULL, 't'},
		{"buffers", required_argument, NULL, 'b'},
		{"list", no_argument, NULL, 'l'},
		{"quiet", no_argument, NULL, 'q'},
		{"json", required_argument, NULL, 'j'},
		{"help", no_argument, NULL, 'h'},
		{"version", no_argument, NULL, 'V'},
		{NULL, 0, NULL, 0},
	};
	char *end;
	int c;

	memset(cfg, 0, sizeof *cfg);
	cfg->device = "/dev/video0";
	catacal_grab_options_default(&cfg->opt);
	cfg->average = 1;
	cfg->count = 1;

	optind = 0; /* glibc: start over, also after an earlier parse */
	opterr = 0;
	while ((c = getopt_long(argc, argv, ":d:s:f:k:a:c:n:O:o:t:b:lqj:hV", opts, NULL)) != -1) {
		switch (c) {
		case 'd': cfg->device = optarg; break;
		case 's':
			if (parse_size(optarg, &cfg->opt.width, &cfg->opt.height))
				return fail(err, errsize, "--size: '%s' is not WIDTHxHEIGHT (each 1 .. %d)",
				            optarg, CATACAL_IMAGE_MAX_DIM);
			break;
		case 'f':
			if (catacal_grab_format_parse(optarg, &cfg->opt.format))
				return fail(err, errsize,
				            "--format: '%s' is not one of grey, yuyv, rgb, mjpeg", optarg);
			break;
		case 'k':
			if (parse_int(optarg, 0, 10000, &cfg->opt.skip))
				return fail(err, errsize, "--skip: '%s' is not an integer 0 .. 10000",
				            optarg);
			break;
		case 'a':
			if (parse_int(optarg, 1, CATACAL_GRAB_MAX_AVERAGE, &cfg->average))
				return fail(err, errsize, "--average: '%s' is not an integer 1 .. %d "
				            "(a 16-bit sum holds %d frames)", optarg,
				            CATACAL_GRAB_MAX_AVERAGE, CATACAL_GRAB_MAX_AVERAGE);
			break;
		case 'c': {
			char *buf, *eq;

			if (cfg->ncontrols == GRAB_MAX_CONTROLS)
				return fail(err, errsize, "--control: more than %d controls",
				            GRAB_MAX_CONTROLS);
			buf = cfg->control_buf[cfg->ncontrols];
			if (strlen(optarg) >= sizeof cfg->control_buf[0])
				return fail(err, errsize, "--control: '%.40s...' is too long", optarg);
			strcpy(buf, optarg);
			eq = strchr(buf, '=');
			if (!eq || eq == buf || !eq[1])
				return fail(err, errsize, "--control: '%s' is not NAME=VALUE", optarg);
			*eq = '\0';
			cfg->control_name[cfg->ncontrols] = buf;
			cfg->control_value[cfg->ncontrols] = eq + 1;
			cfg->ncontrols++;
			break;
		}
		case 'n':
			if (parse_int(optarg, 1, 1000000, &cfg->count))
				return fail(err, errsize, "--count: '%s' is not an integer 1 .. 1000000",
				            optarg);
			break;
		case 'O': cfg->output_dir = optarg; break;
		case 'o': cfg->output = optarg; break;
		case 't':
			errno = 0;
			cfg->opt.timeout_s = strtod(optarg, &end);
			if (end == optarg || *end || errno == ERANGE ||
			    !(cfg->opt.timeout_s > 0.0 && cfg->opt.timeout_s <= 3600.0))
				return fail(err, errsize, "--timeout: '%s' is not a number of seconds in "
				            "(0, 3600]", optarg);
			break;
		case 'b':
			if (parse_int(optarg, 2, 32, &cfg->opt.buffers))
				return fail(err, errsize, "--buffers: '%s' is not an integer 2 .. 32",
				            optarg);
			break;
		case 'l': cfg->list = 1; break;
		case 'q': cfg->quiet = 1; break;
		case 'j': cfg->json = optarg; break;
		case 'h': return GRAB_ARGS_HELP;
		case 'V': return GRAB_ARGS_VERSION;
		case ':':
			return fail(err, errsize, "option '%s' needs a value", argv[optind - 1]);
		default:
			if (optopt)
				return fail(err, errsize, "unknown option '-%c' (try --help)", optopt);
			return fail(err, errsize, "unknown option '%s' (try --help)", argv[optind - 1]);
		}
	}
	if (optind < argc)
		return fail(err, errsize, "unexpected argument '%s' (the output goes with -o)",
		            argv[optind]);
	if (cfg->list)
		return GRAB_ARGS_RUN;
	if (!cfg->output && !cfg->output_dir)
		return fail(err, errsize, "no output: give -o OUT.pgm or --output-dir DIR");
	if (cfg->output && cfg->output_dir)
		return fail(err, errsize, "-o and --output-dir do not go together");
	if (cfg->count > 1 && !cfg->output_dir && strcmp(cfg->output, "-") != 0)
		return fail(err, errsize, "--count %d needs --output-dir DIR (or -o - for a stream "
		            "of PGMs)", cfg->count);
	return GRAB_ARGS_RUN;
}
