/*
 * The button and the LED through libgpiod 1.x (API v1, Debian 12's libgpiod 1.6), and the
 * wait loop that debounces the button and drives the LED pattern.
 *
 * The phases of a handle's life are separate functions, as in the kernel's capture.c:
 * open_line() finds a chip and a line, request_button() / request_led() take the lines,
 * catacal_gpio_wait() runs the loop, catacal_gpio_close() gives everything back. The loop
 * talks to the lines only through struct catacal_gpio_io, so tests can run it against a
 * simulated button and clock.
 */
#include <errno.h>
#include <gpiod.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "catacal/gpio.h"
#include "gpio_io.h"
#include "host.h"

#ifndef GPIOD_BIT
#error "catacal needs libgpiod 1.x (API v1, as in Debian 12's libgpiod-dev 1.6)"
#endif

struct catacal_gpio {
	struct catacal_gpio_io io;
	int has_button, has_led;
	int events;  /* the button is watched through edge events */
	int poll_ms; /* sampling period without events */
	struct catacal_button button;
	int led_mode, led_code;
	uint32_t led_start; /* when the pattern started, ms */
	int led_level;      /* what the LED shows now; -1 before the first write */
	/* libgpiod (NULL for handles made by catacal_gpio_open_io()) */
	struct gpiod_chip *button_chip, *led_chip;
	struct gpiod_line *button_line, *led_line;
};

/* ---- options ----------------------------------------------------------------------------- */

void catacal_gpio_options_default(struct catacal_gpio_options *o)
{
	memset(o, 0, sizeof *o);
	o->button_chip = "gpiochip0";
	o->button_line = -1;
	o->button_active_low = 1;
	o->button_bias = CATACAL_GPIO_BIAS_PULL_UP;
	o->led_chip = "gpiochip0";
	o->led_line = -1;
	o->led_active_low = 0;
	o->poll_ms = 10;
	catacal_button_options_default(&o->button);
	o->consumer = "catacal";
}

int catacal_gpio_options_check(const struct catacal_gpio_options *o, struct catacal_diag *diag)
{
	catacal_diag_clear(diag);
	if (!o)
		return catacal_diag_set(diag, CATACAL_E_INVAL, "gpio: no options");
	if (o->button_line < -1 || o->led_line < -1)
		return catacal_diag_set(diag, CATACAL_E_GPIO_OPTIONS,
		                        "gpio: button_line = %d, led_line = %d: offsets are >= 0 "
		                        "(-1: not used)",
		                        o->button_line, o->led_line);
	if (o->button_line < 0 && o->led_line < 0)
		return catacal_diag_set(diag, CATACAL_E_GPIO_OPTIONS,
		                        "gpio: neither button_line nor led_line is given");
	if (o->button_line >= 0 && (!o->button_chip || !*o->button_chip))
		return catacal_diag_set(diag, CATACAL_E_GPIO_OPTIONS, "gpio: no button_chip");
	if (o->led_line >= 0 && (!o->led_chip || !*o->led_chip))
		return catacal_diag_set(diag, CATACAL_E_GPIO_OPTIONS, "gpio: no led_chip");
	if (o->button_line >= 0 && o->button_line == o->led_line &&
	    strcmp(o->button_chip, o->led_chip) == 0)
		return catacal_diag_set(diag, CATACAL_E_GPIO_OPTIONS,
		                        "gpio: button and LED are both line %d of %s", o->led_line,
		                        o->led_chip);
	if (o->button_bias < CATACAL_GPIO_BIAS_AS_IS || o->button_bias > CATACAL_GPIO_BIAS_DISABLE)
		return catacal_diag_set(diag, CATACAL_E_GPIO_OPTIONS,
		                        "gpio: button_bias = %d: not as-is, pull-up, pull-down or "
		                        "disable",
		                        o->button_bias);
	if (o->poll_ms < 1 || o->poll_ms > 100)
		return catacal_diag_set(diag, CATACAL_E_GPIO_OPTIONS,
		                        "gpio: poll_ms = %d: must be 1 .. 100", o->poll_ms);
	if (catacal_button_options_check(&o->button))
		return catacal_diag_set(diag, CATACAL_E_GPIO_OPTIONS,
		                        "gpio: debounce_ms = %d, long_press_ms = %d: debounce must be "
		                        "1 .. 1000 ms, long press 0 (none) or above the debounce, up "
		                        "to 60000 ms",
		                        o->button.debounce_ms, o->button.long_press_ms);
	return CATACAL_OK;
}

/* ---- the wait loop (any struct catacal_gpio_io) ------------------------------------------ */

static int io_error(struct catacal_diag *diag, const char *what, int neg_errno)
{
	return catacal_diag_set(diag, CATACAL_E_GPIO, "gpio: %s failed: %s", what,
	                        strerror(-neg_errno));
}

/* Show the pattern's level at @p now; *next = ms to its next change, -1 if none. */
static int led_refresh(struct catacal_gpio *g, uint32_t now, int32_t *next,
                       struct catacal_diag *diag)
{
	int level = catacal_led_pattern(g->led_mode, g->led_code, now - g->led_start, next);
	int rc;

	if (!g->has_led) {
		*next = -1;
		return CATACAL_OK;
	}
	if (level != g->led_level) {
		rc = g->io.write_led(g->io.ctx, level);
		if (rc < 0)
			return io_error(diag, "setting the LED", rc);
		g->led_level = level;
	}
	return CATACAL_OK;
}

static int32_t min_wait(int32_t a, int32_t b)
{
	if (a < 0)
		return b;
	if (b < 0)
		return a;
	return a < b ? a : b;
}

/*
 * Sample, debounce, show the LED; then sleep until the first moment anything can change:
 * a button edge (with events), the debouncer's next deadline, the LED's next change, the
 * timeout, or (without events) the next sample. Nothing is polled faster than needed.
 */
int catacal_gpio_wait(struct catacal_gpio *g, int timeout_ms, int *event,
                      struct catacal_diag *diag)
{
	uint32_t start, now;
	int rc;

	catacal_diag_clear(diag);
	if (event)
		*event = CATACAL_BUTTON_NONE;
	if (!g || !event || timeout_ms < -1)
		return catacal_diag_set(diag, CATACAL_E_INVAL, "gpio: wait: bad arguments");
	start = g->io.now_ms(g->io.ctx);
	for (;;) {
		int32_t step = -1, led_next;

		now = g->io.now_ms(g->io.ctx);
		if (g->has_button) {
			int level = g->io.read_button(g->io.ctx);

			if (level < 0)
				return io_error(diag, "reading the button", level);
			*event = catacal_button_update(&g->button, level, now);
		}
		rc = led_refresh(g, now, &led_next, diag);
		if (rc)
			return rc;
		if (*event != CATACAL_BUTTON_NONE)
			return CATACAL_OK;
		if (timeout_ms >= 0) {
			uint32_t spent = now - start;

			if (spent >= (uint32_t)timeout_ms)
				return CATACAL_OK;
			step = (int32_t)((uint32_t)timeout_ms - spent);
		}
		step = min_wait(step, led_next);
		if (g->has_button) {
			step = min_wait(step, catacal_button_next_ms(&g->button, now));
			if (!g->events)
				step = min_wait(step, g->poll_ms);
		}
		if (step < 0)
			step = 1000000; /* forever, in long naps: only an edge can end it */
		if (step < 1)
			step = 1;
		if (g->has_button && g->events) {
			rc = g->io.wait_edge(g->io.ctx, (int)step);
			if (rc < 0)
				return io_error(diag, "waiting for the button", rc);
		} else {
			g->io.sleep_ms(g->io.ctx, (int)step);
		}
	}
}

int catacal_gpio_led(struct catacal_gpio *g, int mode, int code, struct catacal_diag *diag)
{
	int32_t next;

	catacal_diag_clear(diag);
	if (!g || mode < CATACAL_LED_OFF || mode > CATACAL_LED_CODE ||
	    (mode == CATACAL_LED_CODE && (code < 1 || code > CATACAL_LED_MAX_CODE)))
		return catacal_diag_set(diag, CATACAL_E_INVAL,
		                        "gpio: LED mode %d code %d: no such pattern (codes 1 .. %d)",
		                        mode, code, CATACAL_LED_MAX_CODE);
	g->led_mode = mode;
	g->led_code = code;
	g->led_start = g->io.now_ms(g->io.ctx);
	return led_refresh(g, g->led_start, &next, diag);
}

int catacal_gpio_button(struct catacal_gpio *g, int *pressed, struct catacal_diag *diag)
{
	int level;

	catacal_diag_clear(diag);
	if (!g || !pressed || !g->has_button)
		return catacal_diag_set(diag, CATACAL_E_INVAL, "gpio: no button line");
	level = g->io.read_button(g->io.ctx);
	if (level < 0)
		return io_error(diag, "reading the button", level);
	*pressed = level;
	return CATACAL_OK;
}

int catacal_gpio_has_events(const struct catacal_gpio *g)
{
	return g && g->has_button && g->events;
}

/* Shared by both constructors once the io is in place: first sample, LED off. */
static int gpio_start(struct catacal_gpio *g, const struct catacal_gpio_options *o,
                      struct catacal_diag *diag)
{
	uint32_t now = g->io.now_ms(g->io.ctx);
	int level = 0, rc;

	g->poll_ms = o->poll_ms;
	g->led_level = -1;
	if (g->has_button) {
		level = g->io.read_button(g->io.ctx);
		if (level < 0)
			return io_error(diag, "reading the button", level);
	}
	rc = catacal_button_init(&g->button, &o->button, level, now);
	if (rc)
		return catacal_diag_set(diag, rc, "gpio: bad button options");
	return catacal_gpio_led(g, CATACAL_LED_OFF, 0, diag);
}

int catacal_gpio_open_io(const struct catacal_gpio_options *o, const struct catacal_gpio_io *io,
                         int has_button, int has_led, struct catacal_gpio **g,
                         struct catacal_diag *diag)
{
	struct catacal_gpio *h;
	int rc;

	catacal_diag_clear(diag);
	if (!g)
		return catacal_diag_set(diag, CATACAL_E_INVAL, "gpio: no handle");
	*g = NULL;
	if (!o || !io || !io->now_ms || (!has_button && !has_led) ||
	    (has_button && !io->read_button) || (has_led && !io->write_led) || !io->sleep_ms)
		return catacal_diag_set(diag, CATACAL_E_INVAL, "gpio: incomplete line operations");
	rc = catacal_button_options_check(&o->button);
	if (rc == CATACAL_OK && (o->poll_ms < 1 || o->poll_ms > 100))
		rc = CATACAL_E_GPIO_OPTIONS;
	if (rc)
		return catacal_diag_set(diag, rc, "gpio: bad button options or poll_ms");
	h = calloc(1, sizeof *h);
	if (!h)
		return catacal_diag_set(diag, CATACAL_E_NOMEM, "gpio: out of memory");
	h->io = *io;
	h->has_button = has_button != 0;
	h->has_led = has_led != 0;
	h->events = io->wait_edge != NULL;
	rc = gpio_start(h, o, diag);
	if (rc) {
		free(h);
		return rc;
	}
	*g = h;
	return CATACAL_OK;
}

/* ---- libgpiod ------------------------------------------------------------------------------ */

static int real_read_button(void *ctx)
{
	struct catacal_gpio *g = ctx;
	int v = gpiod_line_get_value(g->button_line);

	return v < 0 ? -errno : v;
}

static int real_write_led(void *ctx, int on)
{
	struct catacal_gpio *g = ctx;

	return gpiod_line_set_value(g->led_line, on) < 0 ? -errno : 0;
}

static int real_wait_edge(void *ctx, int timeout_ms)
{
	struct catacal_gpio *g = ctx;
	struct gpiod_line_event ev[16];
	struct timespec ts;
	int rc;

	ts.tv_sec = timeout_ms / 1000;
	ts.tv_nsec = (long)(timeout_ms % 1000) * 1000000L;
	rc = gpiod_line_event_wait(g->button_line, &ts);
	if (rc < 0)
		return errno == EINTR ? 0 : -errno;
	if (rc == 0)
		return 0;
	/* consume what is queued (at least one event: the read does not block) */
	if (gpiod_line_event_read_multiple(g->button_line, ev, 16) < 0)
		return -errno;
	return 1;
}

static void real_sleep_ms(void *ctx, int ms)
{
	struct timespec ts;

	(void)ctx;
	ts.tv_sec = ms / 1000;
	ts.tv_nsec = (long)(ms % 1000) * 1000000L;
	nanosleep(&ts, NULL); /* a signal ends the nap early: the loop just looks again */
}

static uint32_t real_now_ms(void *ctx)
{
	struct timespec ts;

	(void)ctx;
	clock_gettime(CLOCK_MONOTONIC, &ts);
	return (uint32_t)((uint64_t)ts.tv_sec * 1000u + (uint64_t)ts.tv_nsec / 1000000u);
}

/* Open @p chip_name and find line @p offset on it. */
static int open_line(const char *what, const char *chip_name, int offset,
                     struct gpiod_chip **chip, struct gpiod_line **line,
                     struct catacal_diag *diag)
{
	unsigned int n;
	int err;

	errno = 0;
	*chip = gpiod_chip_open_lookup(chip_name);
	if (!*chip) {
		err = errno ? errno : ENOENT;
		return catacal_diag_set(diag, CATACAL_E_GPIO_NO_CHIP,
		                        "gpio: %s chip '%s': cannot open: %s%s", what, chip_name,
		                        strerror(err),
		                        err == EACCES || err == EPERM
		                                ? " (the user needs access to /dev/gpiochip*)"
		                        : err == ENOTTY || err == ENODEV
		                                ? " (not a GPIO character device)"
		                                : " (gpiodetect lists the chips)");
	}
	n = gpiod_chip_num_lines(*chip);
	if ((unsigned int)offset >= n)
		return catacal_diag_set(diag, CATACAL_E_GPIO_LINE,
		                        "gpio: %s line %d: %s ('%s') has lines 0 .. %u", what, offset,
		                        gpiod_chip_name(*chip), gpiod_chip_label(*chip), n - 1);
	*line = gpiod_chip_get_line(*chip, (unsigned int)offset);
	if (!*line)
		return catacal_diag_set(diag, CATACAL_E_GPIO, "gpio: %s line %d of %s: %s", what,
		                        offset, chip_name, strerror(errno));
	return CATACAL_OK;
}

/* The error of a refused request, naming the program that holds a busy line. */
static int request_error(const char *what, struct gpiod_line *line, const char *chip, int err,
                         const char *hint, struct catacal_diag *diag)
{
	if (err == EBUSY) {
		const char *user = NULL;

		if (gpiod_line_update(line) == 0)
			user = gpiod_line_consumer(line);
		return catacal_diag_set(diag, CATACAL_E_GPIO_BUSY,
		                        "gpio: %s line %u of %s is already used by '%s'", what,
		                        gpiod_line_offset(line), chip, user ? user : "another program");
	}
	return catacal_diag_set(diag, CATACAL_E_GPIO, "gpio: %s line %u of %s: request refused: %s%s",
	                        what, gpiod_line_offset(line), chip, strerror(err), hint);
}

static int request_button(struct catacal_gpio *g, const struct catacal_gpio_options *o,
                          struct catacal_diag *diag)
{
	static const int bias_flag[] = {
		[CATACAL_GPIO_BIAS_AS_IS] = 0,
		[CATACAL_GPIO_BIAS_PULL_UP] = GPIOD_LINE_REQUEST_FLAG_BIAS_PULL_UP,
		[CATACAL_GPIO_BIAS_PULL_DOWN] = GPIOD_LINE_REQUEST_FLAG_BIAS_PULL_DOWN,
		[CATACAL_GPIO_BIAS_DISABLE] = GPIOD_LINE_REQUEST_FLAG_BIAS_DISABLE,
	};
	int flags = (o->button_active_low ? GPIOD_LINE_REQUEST_FLAG_ACTIVE_LOW : 0) |
	            bias_flag[o->button_bias];
	int rc, err;

	rc = open_line("button", o->button_chip, o->button_line, &g->button_chip, &g->button_line,
	               diag);
	if (rc)
		return rc;
	if (gpiod_line_request_both_edges_events_flags(g->button_line, o->consumer, flags) == 0) {
		g->events = 1;
		return CATACAL_OK;
	}
	err = errno;
	if (err == EBUSY)
		return request_error("button", g->button_line, o->button_chip, err, "", diag);
	/* a chip without edge interrupts (an I2C expander, USB GPIO): sample it instead */
	if (gpiod_line_request_input_flags(g->button_line, o->consumer, flags) == 0) {
		g->events = 0;
		return CATACAL_OK;
	}
	return request_error("button", g->button_line, o->button_chip, errno,
	                     o->button_bias != CATACAL_GPIO_BIAS_AS_IS
	                             ? " (bias needs Linux 5.5 and a chip that has it: try as-is "
	                               "and a resistor)"
	                             : "",
	                     diag);
}

static int request_led(struct catacal_gpio *g, const struct catacal_gpio_options *o,
                       struct catacal_diag *diag)
{
	int flags = o->led_active_low ? GPIOD_LINE_REQUEST_FLAG_ACTIVE_LOW : 0;
	int rc;

	rc = open_line("LED", o->led_chip, o->led_line, &g->led_chip, &g->led_line, diag);
	if (rc)
		return rc;
	if (gpiod_line_request_output_flags(g->led_line, o->consumer, flags, 0) != 0)
		return request_error("LED", g->led_line, o->led_chip, errno, "", diag);
	return CATACAL_OK;
}

int catacal_gpio_open(const struct catacal_gpio_options *o, struct catacal_gpio **g,
                      struct catacal_diag *diag)
{
	struct catacal_gpio *h;
	int rc;

	catacal_diag_clear(diag);
	if (!g)
		return catacal_diag_set(diag, CATACAL_E_INVAL, "gpio: no handle");
	*g = NULL;
	rc = catacal_gpio_options_check(o, diag);
	if (rc)
		return rc;
	h = calloc(1, sizeof *h);
	if (!h)
		return catacal_diag_set(diag, CATACAL_E_NOMEM, "gpio: out of memory");
	h->io.ctx = h;
	h->io.read_button = real_read_button;
	h->io.write_led = real_write_led;
	h->io.sleep_ms = real_sleep_ms;
	h->io.now_ms = real_now_ms;
	h->led_level = -1;
	if (o->button_line >= 0) {
		rc = request_button(h, o, diag);
		if (rc)
			goto fail;
		h->has_button = 1;
		h->io.wait_edge = h->events ? real_wait_edge : NULL;
	}
	if (o->led_line >= 0) {
		rc = request_led(h, o, diag);
		if (rc)
			goto fail;
		h->has_led = 1;
	}
	rc = gpio_start(h, o, diag);
	if (rc)
		goto fail;
	*g = h;
	return CATACAL_OK;
fail:
	catacal_gpio_close(h);
	return rc;
}

void catacal_gpio_close(struct catacal_gpio *g)
{
	if (!g)
		return;
	if (g->has_led && g->led_level != 0)
		g->io.write_led(g->io.ctx, 0); /* best effort: the line may be gone */
	/* closing a chip releases its requested lines */
	if (g->button_chip)
		gpiod_chip_close(g->button_chip);
	if (g->led_chip)
		gpiod_chip_close(g->led_chip);
	free(g);
}
