/*
 * catacal-gpio: check the robot's button and LED wiring. Shows an LED pattern and prints
 * every debounced click and long press, as the onboard daemon will see them.
 */
#include <getopt.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "catacal.h"
#include "catacal/gpio.h"
#include "tool.h"

struct config {
	struct catacal_gpio_options gpio;
	int mode, code;
	double seconds; /* < 0: until interrupted */
};

static volatile sig_atomic_t stop;

static void on_signal(int sig)
{
	(void)sig;
	stop = 1;
}

static void usage(void)
{
	printf("Usage: %s [OPTIONS]\n"
	       "Watch the button and drive the LED through libgpiod, to check the wiring.\n"
	       "Prints one line per debounced click or long press.\n\n"
	       "  -c, --chip CHIP         chip of both lines: gpiochip0, 0, /dev/gpiochip0 or a\n"
	       "                          label (default: gpiochip0)\n"
	       "  -b, --button N          button line offset (default: none)\n"
	       "  -l, --led N             LED line offset (default: none)\n"
	       "      --button-chip CHIP  the button's chip, if not --chip\n"
	       "      --led-chip CHIP     the LED's chip, if not --chip\n"
	       "      --active-high       the button reads high when pressed (default: low)\n"
	       "      --bias NAME         pull-up, pull-down, disable or as-is (default: pull-up)\n"
	       "      --led-active-low    the LED is lit by a low line (default: high)\n"
	       "  -m, --mode NAME         LED pattern: off, on, slow, fast, heartbeat or codeN,\n"
	       "                          N = 1 .. 9 blinks (default: heartbeat)\n"
	       "      --debounce MS       debounce time (default: 30)\n"
	       "      --long-press MS     long-press hold time, 0 for none (default: 2000)\n"
	       "  -t, --seconds S         stop after S seconds (default: until Ctrl-C)\n"
	       "  -h, --help              this help\n"
	       "  -V, --version           version\n",
	       tool_name());
}

enum { OPT_BCHIP = 256, OPT_LCHIP, OPT_HIGH, OPT_BIAS, OPT_LED_LOW, OPT_DEBOUNCE, OPT_LONG };

static void parse_mode(const char *s, struct config *cfg)
{
	static const struct {
		const char *name;
		int mode;
	} modes[] = {
		{"off", CATACAL_LED_OFF},   {"on", CATACAL_LED_ON},
		{"slow", CATACAL_LED_SLOW}, {"fast", CATACAL_LED_FAST},
		{"heartbeat", CATACAL_LED_HEARTBEAT},
	};
	size_t i;

	for (i = 0; i < sizeof modes / sizeof modes[0]; i++)
		if (strcmp(s, modes[i].name) == 0) {
			cfg->mode = modes[i].mode;
			return;
		}
	if (strncmp(s, "code", 4) == 0) {
		cfg->mode = CATACAL_LED_CODE;
		cfg->code = tool_parse_int("--mode", s + 4, 1, CATACAL_LED_MAX_CODE);
		return;
	}
	tool_die("--mode: '%s' is not off, on, slow, fast, heartbeat or codeN", s);
}

static int parse_bias(const char *s)
{
	if (strcmp(s, "as-is") == 0)
		return CATACAL_GPIO_BIAS_AS_IS;
	if (strcmp(s, "pull-up") == 0)
		return CATACAL_GPIO_BIAS_PULL_UP;
	if (strcmp(s, "pull-down") == 0)
		return CATACAL_GPIO_BIAS_PULL_DOWN;
	if (strcmp(s, "disable") == 0)
		return CATACAL_GPIO_BIAS_DISABLE;
	tool_die("--bias: '%s' is not pull-up, pull-down, disable or as-is", s);
}

static void parse_config(int argc, char **argv, struct config *cfg)
{
	static const struct option opts[] = {
		{"chip", required_argument, NULL, 'c'},
		{"button", required_argument, NULL, 'b'},
		{"led", required_argument, NULL, 'l'},
		{"button-chip", required_argument, NULL, OPT_BCHIP},
		{"led-chip", required_argument, NULL, OPT_LCHIP},
		{"active-high", no_argument, NULL, OPT_HIGH},
		{"bias", required_argument, NULL, OPT_BIAS},
		{"led-active-low", no_argument, NULL, OPT_LED_LOW},
		{"mode", required_argument, NULL, 'm'},
		{"debounce", required_argument, NULL, OPT_DEBOUNCE},
		{"long-press", required_argument, NULL, OPT_LONG},
		{"seconds", required_argument, NULL, 't'},
		{"help", no_argument, NULL, 'h'},
		{"version", no_argument, NULL, 'V'},
		{NULL, 0, NULL, 0},
	};
	const char *chip = NULL, *bchip = NULL, *lchip = NULL;
	int c;

	memset(cfg, 0, sizeof *cfg);
	catacal_gpio_options_default(&cfg->gpio);
	cfg->gpio.consumer = "catacal-gpio";
	cfg->mode = CATACAL_LED_HEARTBEAT;
	cfg->seconds = -1;
	while ((c = getopt_long(argc, argv, "c:b:l:m:t:hV", opts, NULL)) != -1) {
		switch (c) {
		case 'c': chip = optarg; break;
		case 'b': cfg->gpio.button_line = tool_parse_int("--button", optarg, 0, 65535); break;
		case 'l': cfg->gpio.led_line = tool_parse_int("--led", optarg, 0, 65535); break;
		case OPT_BCHIP: bchip = optarg; break;
		case OPT_LCHIP: lchip = optarg; break;
		case OPT_HIGH: cfg->gpio.button_active_low = 0; break;
		case OPT_BIAS: cfg->gpio.button_bias = parse_bias(optarg); break;
		case OPT_LED_LOW: cfg->gpio.led_active_low = 1; break;
		case 'm': parse_mode(optarg, cfg); break;
		case OPT_DEBOUNCE:
			cfg->gpio.button.debounce_ms = tool_parse_int("--debounce", optarg, 1, 1000);
			break;
		case OPT_LONG:
			cfg->gpio.button.long_press_ms = tool_parse_int("--long-press", optarg, 0, 60000);
			break;
		case 't': cfg->seconds = tool_parse_double("--seconds", optarg); break;
		case 'h': usage(); exit(EXIT_SUCCESS);
		case 'V': tool_version();
		default: fprintf(stderr, "Try '%s --help'.\n", tool_name()); exit(EXIT_FAILURE);
		}
	}
	if (optind != argc)
		tool_die("unexpected argument '%s' (try --help)", argv[optind]);
	if (chip)
		cfg->gpio.button_chip = cfg->gpio.led_chip = chip;
	if (bchip)
		cfg->gpio.button_chip = bchip;
	if (lchip)
		cfg->gpio.led_chip = lchip;
	if (cfg->gpio.button_line < 0 && cfg->gpio.led_line < 0)
		tool_die("give --button, --led or both (try --help)");
}

int main(int argc, char **argv)
{
	struct sigaction sa;
	struct catacal_gpio *g;
	struct catacal_diag diag;
	struct config cfg;
	double t0;
	const char *lib;
	int rc, ev, api;

	tool_init(argv[0]);
	parse_config(argc, argv, &cfg);
	rc = catacal_gpio_open(&cfg.gpio, &g, &diag);
	if (rc)
		tool_die("%s", diag.msg);
	memset(&sa, 0, sizeof sa);
	sa.sa_handler = on_signal;
	sigaction(SIGINT, &sa, NULL);
	sigaction(SIGTERM, &sa, NULL);
	if ((rc = catacal_gpio_led(g, cfg.mode, cfg.code, &diag)))
		tool_die("%s", diag.msg);
	lib = catacal_gpio_library(&api);
	printf("libgpiod %s (API v%d)\n", lib, api);
	if (cfg.gpio.button_line >= 0)
		printf("button: line %d of %s, %s\n", cfg.gpio.button_line, cfg.gpio.button_chip,
		       catacal_gpio_has_events(g) ? "edge events" : "sampled (no edge events)");
	fflush(stdout);
	t0 = tool_now_s();
	while (!stop && (cfg.seconds < 0 || tool_now_s() - t0 < cfg.seconds)) {
		/* short waits, so that a signal or the time limit ends the loop promptly */
		rc = catacal_gpio_wait(g, 200, &ev, &diag);
		if (rc) {
			catacal_gpio_close(g);
			tool_die("%s", diag.msg);
		}
		if (ev != CATACAL_BUTTON_NONE) {
			printf("%9.3f s  %s\n", tool_now_s() - t0,
			       ev == CATACAL_BUTTON_CLICK ? "click" : "long press");
			fflush(stdout);
		}
	}
	catacal_gpio_close(g);
	return EXIT_SUCCESS;
}
