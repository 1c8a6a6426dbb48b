/*
 * The button and the LED: the wait loop that debounces the button and drives the LED
 * pattern, and the handle's life.
 *
 * The phases of a handle's life are separate functions, as in the kernel's capture.c:
 * gpio_lines_open() (gpio_io_v1.c or gpio_io_v2.c, per libgpiod API) finds the chips and
 * takes the lines, catacal_gpio_wait() runs the loop, catacal_gpio_close() gives
 * everything back. The loop talks to the lines only through struct catacal_gpio_io, so
 * tests can run it against a simulated button and clock.
 */
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "catacal/gpio.h"
#include "catacal/text.h"
#include "gpio_io.h"

struct catacal_gpio {
	struct catacal_gpio_io io;
	int has_button, has_led;
	int events;  /* the button is watched through edge events */
	int poll_ms; /* sampling period without events */
	struct catacal_button button;
	uint32_t fed_at; /* the debouncer's last sample, ms */
	int led_mode, led_code;
	uint32_t led_start; /* when the pattern started, ms */
	int led_level;      /* what the LED shows now; -1 before the first write */
	int owns_lines; /* io.ctx is gpio_lines_open()'s (not for catacal_gpio_open_io()) */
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
	if (o->poll_ms < 1 || o->poll_ms > CATACAL_GPIO_MAX_POLL_MS)
		return catacal_diag_set(diag, CATACAL_E_GPIO_OPTIONS,
		                        "gpio: poll_ms = %d: must be 1 .. %d", o->poll_ms,
		                        CATACAL_GPIO_MAX_POLL_MS);
	if (catacal_button_options_check(&o->button))
		return catacal_diag_set(diag, CATACAL_E_GPIO_OPTIONS,
		                        "gpio: debounce_ms = %d, long_press_ms = %d: debounce must be "
		                        "1 .. %d ms, long press 0 (none) or above the debounce, up "
		                        "to %d ms",
		                        o->button.debounce_ms, o->button.long_press_ms,
		                        CATACAL_BUTTON_MAX_DEBOUNCE_MS, CATACAL_BUTTON_MAX_LONG_PRESS_MS);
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

/* Feed the debouncer, remembering when. */
static int feed(struct catacal_gpio *g, int level, uint32_t t)
{
	g->fed_at = t;
	return catacal_button_update(&g->button, level, t);
}

/*
 * Replay @p n edges at their kernel times: the level held until each edge (which lets the
 * debouncer settle it), then the edge's level (the kernel reads it when it handles the
 * interrupt: fast bounces can give two edges of the same level, which the loop's sample
 * at "now" then puts right). Times outside [last sample, now] (a kernel older than 5.7
 * stamps events with CLOCK_REALTIME) are clamped to that range. @return the first event
 * (later ones in the same batch are dropped: two clicks within one wake-up).
 */
static int replay_edges(struct catacal_gpio *g, const struct catacal_gpio_edge *edges, int n)
{
	uint32_t now = g->io.now_ms(g->io.ctx);
	int i, ev, first = CATACAL_BUTTON_NONE;

	for (i = 0; i < n; i++) {
		uint32_t t = edges[i].t_ms;

		if (t - g->fed_at > now - g->fed_at) /* before the last sample, or after now */
			t = (int32_t)(t - g->fed_at) < 0 ? g->fed_at : now;
		ev = feed(g, g->button.raw, t);
		if (first == CATACAL_BUTTON_NONE)
			first = ev;
		ev = feed(g, edges[i].pressed, t);
		if (first == CATACAL_BUTTON_NONE)
			first = ev;
	}
	return first;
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
			if (*event == CATACAL_BUTTON_NONE)
				*event = feed(g, level, now);
			else
				feed(g, level, now);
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
			struct catacal_gpio_edge edges[16];

			rc = g->io.wait_edge(g->io.ctx, (int)step, edges, 16);
			if (rc < 0)
				return io_error(diag, "waiting for the button", rc);
			*event = replay_edges(g, edges, rc < 16 ? rc : 16);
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
	g->fed_at = now;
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
	if (rc == CATACAL_OK && (o->poll_ms < 1 || o->poll_ms > CATACAL_GPIO_MAX_POLL_MS))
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

/* ---- the real lines and clock ------------------------------------------------------------ */

static void real_sleep_ms(void *ctx, int ms)
{
	struct timespec ts;

	(void)ctx;
	ts.tv_sec = ms / 1000;
	ts.tv_nsec = (long)(ms % 1000) * 1000000L;
	nanosleep(&ts, NULL); /* a signal ends the nap early: the loop just looks again */
}

uint32_t catacal__gpio_now_ms(void *ctx)
{
	struct timespec ts;

	(void)ctx;
	clock_gettime(CLOCK_MONOTONIC, &ts);
	return (uint32_t)((uint64_t)ts.tv_sec * 1000u + (uint64_t)ts.tv_nsec / 1000000u);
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
	h->io.sleep_ms = real_sleep_ms;
	h->io.now_ms = catacal__gpio_now_ms;
	h->led_level = -1;
	rc = gpio_lines_open(o, &h->io, diag);
	if (rc) {
		free(h);
		return rc;
	}
	h->owns_lines = 1;
	h->has_button = o->button_line >= 0;
	h->has_led = o->led_line >= 0;
	h->events = h->has_button && h->io.wait_edge != NULL;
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
	if (g->owns_lines)
		gpio_lines_close(g->io.ctx);
	free(g);
}

const char *catacal_gpio_library(int *api)
{
	int a;
	const char *v = gpio_lines_version(&a);

	if (api)
		*api = a;
	return v;
}
