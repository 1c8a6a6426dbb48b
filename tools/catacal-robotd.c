/*
 * catacal-robotd: the onboard daemon. A click of the robot's button captures the pattern,
 * calibrates and installs the calibration with its unwarp tables; a long press goes back
 * to the previous set; an LED says what it does. The logic is in firmware/robotd*.c, its
 * API in catacal/robotd.h.
 */
#include <getopt.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "catacal/robotd.h"
#include "tool.h"

static struct robotd_flags flags;

static void on_signal(int sig)
{
	if (sig == SIGUSR1)
		flags.calibrate = 1;
	else if (sig == SIGUSR2)
		flags.revert = 1;
	else
		flags.stop = 1;
}

static void usage(void)
{
	printf("Usage: %s [-c CONFIG] [--once | --revert | --status] [--no-gpio] [--dry-run]\n"
	       "The robot's calibration daemon: a click of the button captures the pattern,\n"
	       "calibrates and installs the calibration and its unwarp tables; a long press\n"
	       "goes back to the previous calibration; the LED shows what it does.\n\n"
	       "  -c, --config FILE  configuration (default %s; '-': stdin, relative paths\n"
	       "                     in it then from the current directory)\n"
	       "      --once         calibrate once now, without the button, and exit\n"
	       "                     (exit status 0: installed, 1: failed)\n"
	       "      --revert       go back to the previous calibration now, and exit\n"
	       "      --status       print what is installed (verified) and exit\n"
	       "  -j, --json FILE    with --status: the status as JSON (catacal_robotd 1; '-':\n"
	       "                     stdout, instead of the text), also on failure\n"
	       "      --check-config parse the configuration, print a summary and exit\n"
	       "      --no-gpio      no button and LED: SIGUSR1 calibrates, SIGUSR2 reverts\n"
	       "      --dry-run      do everything but write the install directory\n"
	       "  -h, --help         this help\n"
	       "  -V, --version      version\n\n"
	       "Signals: SIGTERM, SIGINT finish or abort the current step, turn the LED off and\n"
	       "exit 0; SIGUSR1 calibrates and SIGUSR2 reverts, as the button does.\n"
	       "Log: stderr, one timestamped line per event (with journald priorities under\n"
	       "systemd). See firmware/README.md.\n",
	       tool_name(), ROBOTD_DEFAULT_CONFIG);
}

static void print_summary(const struct robotd_config *c)
{
	int i;

	printf("config %s\n", c->path);
	printf("camera: %s%s", c->file_source ? "file:" : "", c->device);
	if (c->grab.width)
		printf(", %dx%d", c->grab.width, c->grab.height);
	printf(", format %s, skip %d, average %d, %d control%s\n",
	       catacal_grab_format_name(c->grab.format), c->grab.skip, c->average, c->ncontrols,
	       c->ncontrols == 1 ? "" : "s");
	printf("pattern: %s (%d vertical lines, %d circles, %g mm)\n", c->pattern_path,
	       c->pattern.vertical_lines, c->pattern.horizontal_lines, c->pattern.diameter_mm);
	printf("acceptance: min_points %d, max_rms_px %g, max_error_px %g, max_crossval_px %g\n",
	       c->min_points, c->max_rms_px, c->max_error_px, c->max_crossval_px);
	if (robotd_config_has_gpio(c))
		printf("gpio: button %s:%d, LED %s:%d, long press %d ms\n", c->button_chip,
		       c->gpio.button_line, c->led_chip, c->gpio.led_line,
		       c->gpio.button.long_press_ms);
	else
		printf("gpio: none configured\n");
	printf("install: %s\n", c->install_dir);
	for (i = 0; i < c->nviews; i++) {
		int w, h;

		catacal_view_size(&c->views[i].view, &w, &h);
		printf("view %s: %s %dx%d -> %s.lut\n", c->views[i].label,
		       catacal_view_kind_name(c->views[i].view.kind), w, h, c->views[i].label);
	}
}

static int print_status(const struct robotd_config *c)
{
	struct install_gen g, p;
	struct catacal_diag diag;
	int rc, i;

	rc = install_current(c->install_dir, &g, &diag);
	if (rc) {
		printf("%s\n", diag.msg);
		return rc == CATACAL_E_NOENT ? EXIT_SUCCESS : EXIT_FAILURE;
	}
	printf("current: %s/%s, installed %s, verified\n", c->install_dir, g.name, g.created);
	for (i = 0; i < g.nfiles; i++)
		printf("  %-24s %10llu bytes  hash %016llx\n", g.files[i].name, g.files[i].size,
		       (unsigned long long)g.files[i].hash);
	if (!g.previous[0]) {
		printf("previous: none\n");
		return EXIT_SUCCESS;
	}
	rc = install_read_gen(c->install_dir, g.previous, 1, &p, &diag);
	if (rc)
		printf("previous: %s: %s\n", g.previous, diag.msg);
	else
		printf("previous: %s, installed %s, verified\n", p.name, p.created);
	return EXIT_SUCCESS;
}

/* --status as JSON (catacal_robotd 1) to @p path ("-": stdout), atomically. */
static int json_gen(FILE *f, const struct install_gen *g)
{
	int i;

	fprintf(f, "{\"name\": ");
	tool_json_str(f, g->name);
	fprintf(f, ", \"created\": ");
	tool_json_str(f, g->created);
	fprintf(f, ", \"verified\": true, \"files\": [");
	for (i = 0; i < g->nfiles; i++) {
		fprintf(f, "%s{\"name\": ", i ? ", " : "");
		tool_json_str(f, g->files[i].name);
		fprintf(f, ", \"bytes\": %llu, \"hash\": \"%016llx\"}", g->files[i].size,
			(unsigned long long)g->files[i].hash);
	}
	return fprintf(f, "]}");
}

static int json_status(const struct robotd_config *c, const char *path)
{
	struct install_gen g, p;
	struct catacal_diag diag;
	char *buf = NULL;
	size_t len = 0;
	FILE *f;
	int rc;

	rc = install_current(c->install_dir, &g, &diag);
	if (rc && rc != CATACAL_E_NOENT)
		tool_json_code(rc), tool_die("%s", diag.msg);
	f = open_memstream(&buf, &len);
	if (!f)
		tool_die("out of memory");
	tool_json_head(f, 1);
	fprintf(f, ",\n  \"config\": ");
	tool_json_str(f, c->path);
	fprintf(f, ",\n  \"install_dir\": ");
	tool_json_str(f, c->install_dir);
	fprintf(f, ",\n  \"current\": ");
	if (rc) {
		fprintf(f, "null,\n  \"note\": ");
		tool_json_str(f, diag.msg);
		fprintf(f, ",\n  \"previous\": null");
	} else {
		json_gen(f, &g);
		fprintf(f, ",\n  \"previous\": ");
		if (!g.previous[0]) {
			fprintf(f, "null");
		} else if (install_read_gen(c->install_dir, g.previous, 1, &p, &diag)) {
			fprintf(f, "{\"name\": ");
			tool_json_str(f, g.previous);
			fprintf(f, ", \"verified\": false, \"error\": ");
			tool_json_str(f, diag.msg);
			fprintf(f, "}");
		} else {
			json_gen(f, &p);
		}
	}
	fprintf(f, "\n}\n");
	if (fclose(f) != 0)
		tool_die("out of memory");
	tool_json_target(NULL, "catacal_robotd", 1);
	if (tool_is_std(path) ? fwrite(buf, 1, len, stdout) != len || fflush(stdout) != 0
			      : catacal_file_write_atomic(path, buf, len, &diag) != CATACAL_OK)
		tool_die("--json %s: %s", path, tool_is_std(path) ? "write failed" : diag.msg);
	free(buf);
	return EXIT_SUCCESS;
}

enum { O_ONCE = 256, O_REVERT, O_STATUS, O_CHECK, O_NOGPIO, O_DRY };
static const struct option opts[] = {
    {"config", required_argument, NULL, 'c'},	  {"once", no_argument, NULL, O_ONCE},
    {"revert", no_argument, NULL, O_REVERT},	  {"status", no_argument, NULL, O_STATUS},
    {"check-config", no_argument, NULL, O_CHECK}, {"no-gpio", no_argument, NULL, O_NOGPIO},
    {"dry-run", no_argument, NULL, O_DRY},	  {"help", no_argument, NULL, 'h'},
    {"version", no_argument, NULL, 'V'},	  {"json", required_argument, NULL, 'j'},
    {NULL, 0, NULL, 0},
};

/* What the command line asks for. */
struct args {
	const char *config, *json;
	int once; /* 0, ROBOTD_JOB_CALIBRATE or ROBOTD_JOB_REVERT */
	int status, check, no_gpio, dry;
};

static void parse_args(int argc, char **argv, struct args *a)
{
	int ch;

	memset(a, 0, sizeof *a);
	a->config = ROBOTD_DEFAULT_CONFIG;
	while ((ch = getopt_long(argc, argv, "c:j:hV", opts, NULL)) != -1) {
		switch (ch) {
		case 'c': a->config = optarg; break;
		case 'j': a->json = optarg; break;
		case O_ONCE: a->once = ROBOTD_JOB_CALIBRATE; break;
		case O_REVERT: a->once = ROBOTD_JOB_REVERT; break;
		case O_STATUS: a->status = 1; break;
		case O_CHECK: a->check = 1; break;
		case O_NOGPIO: a->no_gpio = 1; break;
		case O_DRY: a->dry = 1; break;
		case 'h': usage(); exit(EXIT_SUCCESS);
		case 'V': tool_version();
		default: tool_die("a bad option (try --help)");
		}
	}
	if (optind < argc)
		tool_die("unexpected argument '%s' (try --help)", argv[optind]);
	if ((a->once != 0) + a->status + a->check > 1)
		tool_die("--once, --revert, --status and --check-config do not go together");
	if (a->json && !a->status)
		tool_die("-j/--json goes with --status");
}

/* SIGTERM, SIGINT stop; SIGUSR1 calibrates, SIGUSR2 reverts (on_signal()). */
static void catch_signals(void)
{
	struct sigaction sa;

	memset(&sa, 0, sizeof sa);
	sa.sa_handler = on_signal; /* no SA_RESTART: a signal ends the loop's nap */
	sigemptyset(&sa.sa_mask);
	sigaction(SIGTERM, &sa, NULL);
	sigaction(SIGINT, &sa, NULL);
	sigaction(SIGUSR1, &sa, NULL);
	sigaction(SIGUSR2, &sa, NULL);
}

/* The button and the LED into @p loop (NULL: none); -1 if the daemon cannot go on. */
static int open_gpio(const struct robotd_config *cfg, const struct args *a,
                     struct robotd_log *log, struct robotd_loop *loop)
{
	struct catacal_gpio_options go;
	struct catacal_diag diag;

	loop->gpio = NULL;
	if (a->no_gpio || !robotd_config_has_gpio(cfg)) {
		if (!a->once)
			robotd_log(log, ROBOTD_INFO,
				   "no GPIO: SIGUSR1 calibrates, SIGUSR2 reverts (kill "
				   "-USR1 %ld)",
				   (long)getpid());
		return 0;
	}
	robotd_config_gpio(cfg, &go);
	if (catacal_gpio_open(&go, &loop->gpio, &diag)) {
		if (!a->once) {
			robotd_log(log, ROBOTD_ERR, "%s (or run with --no-gpio)", diag.msg);
			return -1;
		}
		/* e.g. the running service holds the lines: the job does not need them */
		robotd_log(log, ROBOTD_WARNING, "%s: going on without the LED", diag.msg);
		loop->gpio = NULL;
		return 0;
	}
	robotd_log(log, ROBOTD_INFO, "gpio: button %s:%d (%s), LED %s:%d; libgpiod %s",
		   cfg->button_chip, cfg->gpio.button_line,
		   catacal_gpio_has_events(loop->gpio) ? "edge events" : "sampled", cfg->led_chip,
		   cfg->gpio.led_line, catacal_gpio_library(NULL));
	return 0;
}

/* The daemon (or the one job of --once / --revert): startup, then the loop until a
 * signal stops it. */
static int run(const struct robotd_config *cfg, const struct args *a, struct robotd_log *log)
{
	struct robotd_job_options jo;
	struct robotd_loop loop;
	struct robotd_worker *worker;
	int rc, installed;

	catch_signals();
	memset(&jo, 0, sizeof jo);
	jo.log = log;
	jo.dry_run = a->dry;
	jo.flags = &flags;
	robotd_log(log, ROBOTD_NOTICE, "%s %s: config %s, camera %s%s, install %s, %d view%s%s",
		   tool_name(), CATACAL_VERSION_STRING, cfg->path, cfg->file_source ? "file:" : "",
		   cfg->device, cfg->install_dir, cfg->nviews, cfg->nviews == 1 ? "" : "s",
		   a->dry ? " (dry run)" : "");
	installed = robotd_startup(cfg, &jo);
	if (installed < 0)
		return EXIT_FAILURE;

	memset(&loop, 0, sizeof loop);
	loop.cfg = cfg;
	loop.log = log;
	loop.clock = robotd_clock_real();
	loop.flags = &flags;
	loop.installed = installed;
	loop.once = a->once;
	loop.tick_ms = 100;
	if (open_gpio(cfg, a, log, &loop))
		return EXIT_FAILURE;
	worker = robotd_worker_new(cfg, &jo);
	if (!worker) {
		catacal_gpio_close(loop.gpio);
		tool_die("out of memory");
	}
	loop.jobs = robotd_worker_jobs(worker);
	rc = robotd_loop_run(&loop);
	robotd_worker_free(worker);
	catacal_gpio_close(loop.gpio); /* the LED off, the lines released */
	if (!a->once)
		robotd_log(log, ROBOTD_NOTICE, "%s", rc < 0 ? "stopped: GPIO failure" : "stopped");
	return rc == 0 ? EXIT_SUCCESS : EXIT_FAILURE;
}

int main(int argc, char **argv)
{
	static struct robotd_config cfg; /* a few kB: off the stack */
	struct robotd_log log = {stderr, 0};
	struct catacal_diag diag;
	struct args a;
	int rc;

	tool_init(argv[0]);
	tool_json_prescan(argc, argv, "catacal_robotd", 1);
	tool_json_stage("usage");
	parse_args(argc, argv, &a);
	log.journal = getenv("JOURNAL_STREAM") != NULL;

	tool_json_stage("config");
	if ((rc = robotd_config_read(a.config, &cfg, &diag)))
		tool_json_code(rc), tool_die("%s", diag.msg);
	if (a.check) {
		print_summary(&cfg);
		return EXIT_SUCCESS;
	}
	tool_json_stage("status");
	if (a.status)
		return a.json ? json_status(&cfg, a.json) : print_status(&cfg);
	if (!a.once && !a.no_gpio && !robotd_config_has_gpio(&cfg))
		tool_die("%s: no button_line or led_line: wire them and name them, or run with "
			 "--no-gpio (then SIGUSR1 calibrates)",
			 cfg.path);
	return run(&cfg, &a, &log);
}
