/*
 * The button and LED lines through libgpiod 1.x (API v1: Debian 12's libgpiod 1.6).
 * gpio_io_v2.c is the same for libgpiod 2.x; the Makefile builds the one that
 * `pkg-config --modversion libgpiod` calls for. The wait loop is in gpio.c.
 */
#include <errno.h>
#include <gpiod.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "catacal/text.h"
#include "gpio_io.h"

#ifndef GPIOD_BIT
#error "gpio_io_v1.c needs libgpiod 1.x (API v1); libgpiod 2.x builds gpio_io_v2.c"
#endif

struct lines {
	struct gpiod_chip *button_chip, *led_chip;
	struct gpiod_line *button_line, *led_line;
};

static int v1_read_button(void *ctx)
{
	struct lines *l = ctx;
	int v = gpiod_line_get_value(l->button_line);

	return v < 0 ? -errno : v;
}

static int v1_write_led(void *ctx, int on)
{
	struct lines *l = ctx;

	return gpiod_line_set_value(l->led_line, on) < 0 ? -errno : 0;
}

static int v1_wait_edge(void *ctx, int timeout_ms, struct catacal_gpio_edge *edges, int max)
{
	struct lines *l = ctx;
	struct gpiod_line_event ev[16];
	struct timespec ts;
	int rc, i;

	ts.tv_sec = timeout_ms / 1000;
	ts.tv_nsec = (long)(timeout_ms % 1000) * 1000000L;
	rc = gpiod_line_event_wait(l->button_line, &ts);
	if (rc < 0)
		return errno == EINTR ? 0 : -errno;
	if (rc == 0)
		return 0;
	/* consume what is queued (at least one event: the read does not block); the kernel
	 * stamps line events with CLOCK_MONOTONIC since Linux 5.7, and gives their type in
	 * logical levels (active low applied) */
	rc = gpiod_line_event_read_multiple(l->button_line, ev, 16);
	if (rc < 0)
		return -errno;
	for (i = 0; i < rc && i < max; i++) {
		edges[i].t_ms = (uint32_t)((uint64_t)ev[i].ts.tv_sec * 1000u +
		                           (uint64_t)ev[i].ts.tv_nsec / 1000000u);
		edges[i].pressed = ev[i].event_type == GPIOD_LINE_EVENT_RISING_EDGE;
	}
	return rc;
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

static int request_button(struct lines *l, const struct catacal_gpio_options *o, int *events,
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

	rc = open_line("button", o->button_chip, o->button_line, &l->button_chip, &l->button_line,
	               diag);
	if (rc)
		return rc;
	if (gpiod_line_request_both_edges_events_flags(l->button_line, o->consumer, flags) == 0) {
		*events = 1;
		return CATACAL_OK;
	}
	err = errno;
	if (err == EBUSY)
		return request_error("button", l->button_line, o->button_chip, err, "", diag);
	/* a chip without edge interrupts (an I2C expander, USB GPIO): sample it instead */
	if (gpiod_line_request_input_flags(l->button_line, o->consumer, flags) == 0) {
		*events = 0;
		return CATACAL_OK;
	}
	return request_error("button", l->button_line, o->button_chip, errno,
	                     o->button_bias != CATACAL_GPIO_BIAS_AS_IS
	                             ? " (bias needs Linux 5.5 and a chip that has it: try as-is "
	                               "and a resistor)"
	                             : "",
	                     diag);
}

static int request_led(struct lines *l, const struct catacal_gpio_options *o,
                       struct catacal_diag *diag)
{
	int flags = o->led_active_low ? GPIOD_LINE_REQUEST_FLAG_ACTIVE_LOW : 0;
	int rc;

	rc = open_line("LED", o->led_chip, o->led_line, &l->led_chip, &l->led_line, diag);
	if (rc)
		return rc;
	if (gpiod_line_request_output_flags(l->led_line, o->consumer, flags, 0) != 0)
		return request_error("LED", l->led_line, o->led_chip, errno, "", diag);
	return CATACAL_OK;
}

int gpio_lines_open(const struct catacal_gpio_options *o, struct catacal_gpio_io *io,
                    struct catacal_diag *diag)
{
	struct lines *l = calloc(1, sizeof *l);
	int rc, events = 0;

	if (!l)
		return catacal_diag_set(diag, CATACAL_E_NOMEM, "gpio: out of memory");
	if (o->button_line >= 0) {
		rc = request_button(l, o, &events, diag);
		if (rc)
			goto fail;
		io->read_button = v1_read_button;
		io->wait_edge = events ? v1_wait_edge : NULL;
	}
	if (o->led_line >= 0) {
		rc = request_led(l, o, diag);
		if (rc)
			goto fail;
		io->write_led = v1_write_led;
	}
	io->ctx = l;
	return CATACAL_OK;
fail:
	gpio_lines_close(l);
	return rc;
}

void gpio_lines_close(void *ctx)
{
	struct lines *l = ctx;

	if (!l)
		return;
	/* closing a chip releases its requested lines */
	if (l->button_chip)
		gpiod_chip_close(l->button_chip);
	if (l->led_chip)
		gpiod_chip_close(l->led_chip);
	free(l);
}

const char *gpio_lines_version(int *api)
{
	*api = 1;
	return gpiod_version_string();
}
