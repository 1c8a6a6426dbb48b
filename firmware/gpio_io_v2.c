/*
 * The button and LED lines through libgpiod 2.x (API v2: Debian 13's libgpiod 2.2,
 * Ubuntu 24.04, current Raspberry Pi OS). gpio_io_v1.c is the same for libgpiod 1.x; the
 * Makefile builds the one that `pkg-config --modversion libgpiod` calls for. The wait loop
 * is in gpio.c.
 *
 * API v2 opens chips by path only; chip_open() keeps v1's gpiod_chip_open_lookup()
 * names (a path, "gpiochipN", a number N, or the chip's label), so that configurations
 * work with either build.
 */
#include <dirent.h>
#include <errno.h>
#include <gpiod.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "catacal/text.h"
#include "gpio_io.h"

#ifdef GPIOD_BIT
#error "gpio_io_v2.c needs libgpiod 2.x (API v2); libgpiod 1.x builds gpio_io_v1.c"
#endif

struct lines {
	struct gpiod_chip *button_chip, *led_chip;
	struct gpiod_line_request *button, *led;
	unsigned int button_offset, led_offset;
	struct gpiod_edge_event_buffer *events;
};

static int v2_read_button(void *ctx)
{
	struct lines *l = ctx;
	enum gpiod_line_value v = gpiod_line_request_get_value(l->button, l->button_offset);

	if (v == GPIOD_LINE_VALUE_ERROR)
		return errno ? -errno : -EIO;
	return v == GPIOD_LINE_VALUE_ACTIVE;
}

static int v2_write_led(void *ctx, int on)
{
	struct lines *l = ctx;

	if (gpiod_line_request_set_value(l->led, l->led_offset,
	                                 on ? GPIOD_LINE_VALUE_ACTIVE : GPIOD_LINE_VALUE_INACTIVE))
		return errno ? -errno : -EIO;
	return 0;
}

static int v2_wait_edge(void *ctx, int timeout_ms, struct catacal_gpio_edge *edges, int max)
{
	struct lines *l = ctx;
	int rc = gpiod_line_request_wait_edge_events(l->button, (int64_t)timeout_ms * 1000000), i;

	if (rc < 0)
		return errno == EINTR ? 0 : -errno;
	if (rc == 0)
		return 0;
	/* consume what is queued (at least one event: the read does not block); the events
	 * are stamped with CLOCK_MONOTONIC (the request's default event clock), their type
	 * is in logical levels (active low applied) */
	rc = gpiod_line_request_read_edge_events(l->button, l->events, 16);
	if (rc < 0)
		return -errno;
	for (i = 0; i < rc && i < max; i++) {
		struct gpiod_edge_event *e = gpiod_edge_event_buffer_get_event(l->events, (unsigned long)i);

		edges[i].t_ms = (uint32_t)(gpiod_edge_event_get_timestamp_ns(e) / 1000000u);
		edges[i].pressed =
		        gpiod_edge_event_get_event_type(e) == GPIOD_EDGE_EVENT_RISING_EDGE;
	}
	return rc;
}

/* A chip by path, "gpiochipN", number or label (as v1's gpiod_chip_open_lookup()). */
static struct gpiod_chip *chip_open(const char *name)
{
	char path[300];
	struct gpiod_chip *chip;
	struct dirent *e;
	DIR *dir;
	size_t n = strspn(name, "0123456789");

	if (strchr(name, '/'))
		return gpiod_chip_open(name);
	if (n > 0 && name[n] == '\0')
		snprintf(path, sizeof path, "/dev/gpiochip%s", name);
	else
		snprintf(path, sizeof path, "/dev/%s", name);
	if (strncmp(name, "gpiochip", 8) == 0 || (n > 0 && name[n] == '\0'))
		return gpiod_chip_open(path);
	/* a label: ask every chip */
	dir = opendir("/dev");
	if (!dir)
		return NULL;
	while ((e = readdir(dir)) != NULL) {
		struct gpiod_chip_info *info;
		int same;

		if (strncmp(e->d_name, "gpiochip", 8) != 0)
			continue;
		snprintf(path, sizeof path, "/dev/%s", e->d_name);
		chip = gpiod_chip_open(path);
		if (!chip)
			continue;
		info = gpiod_chip_get_info(chip);
		same = info && strcmp(gpiod_chip_info_get_label(info), name) == 0;
		gpiod_chip_info_free(info);
		if (same) {
			closedir(dir);
			return chip;
		}
		gpiod_chip_close(chip);
	}
	closedir(dir);
	errno = ENOENT;
	return NULL;
}

/* Open @p chip_name and check that it has line @p offset. */
static int open_chip(const char *what, const char *chip_name, int offset,
                     struct gpiod_chip **chip, struct catacal_diag *diag)
{
	struct gpiod_chip_info *info;
	unsigned int n;
	int err;

	errno = 0;
	*chip = chip_open(chip_name);
	if (!*chip) {
		err = errno ? errno : ENOENT;
		return catacal_diag_set(diag, CATACAL_E_GPIO_NO_CHIP,
		                        "gpio: %s chip '%s': cannot open: %s%s", what, chip_name,
		                        strerror(err),
		                        err == EACCES || err == EPERM
		                                ? " (the user needs access to /dev/gpiochip*)"
		                        : err == ENOTTY || err == ENODEV || err == EINVAL
		                                ? " (not a GPIO character device)"
		                                : " (gpiodetect lists the chips)");
	}
	info = gpiod_chip_get_info(*chip);
	if (!info)
		return catacal_diag_set(diag, CATACAL_E_GPIO, "gpio: %s chip '%s': %s", what,
		                        chip_name, strerror(errno));
	n = (unsigned int)gpiod_chip_info_get_num_lines(info);
	if ((unsigned int)offset >= n) {
		catacal_diag_set(diag, CATACAL_E_GPIO_LINE,
		                 "gpio: %s line %d: %s ('%s') has lines 0 .. %u", what, offset,
		                 gpiod_chip_info_get_name(info), gpiod_chip_info_get_label(info),
		                 n - 1);
		gpiod_chip_info_free(info);
		return CATACAL_E_GPIO_LINE;
	}
	gpiod_chip_info_free(info);
	return CATACAL_OK;
}

/* The error of a refused request, naming the program that holds a busy line. */
static int request_error(const char *what, struct gpiod_chip *chip, unsigned int offset,
                         const char *chip_name, int err, const char *hint,
                         struct catacal_diag *diag)
{
	if (err == EBUSY) {
		struct gpiod_line_info *info = gpiod_chip_get_line_info(chip, offset);
		const char *user = info ? gpiod_line_info_get_consumer(info) : NULL;
		int rc = catacal_diag_set(diag, CATACAL_E_GPIO_BUSY,
		                          "gpio: %s line %u of %s is already used by '%s'", what,
		                          offset, chip_name, user ? user : "another program");

		gpiod_line_info_free(info);
		return rc;
	}
	return catacal_diag_set(diag, CATACAL_E_GPIO, "gpio: %s line %u of %s: request refused: %s%s",
	                        what, offset, chip_name, strerror(err), hint);
}

/* Request one line with @p s; NULL and errno set on failure. */
static struct gpiod_line_request *request_one(struct gpiod_chip *chip, unsigned int offset,
                                              struct gpiod_line_settings *s,
                                              const char *consumer)
{
	struct gpiod_line_config *lc = gpiod_line_config_new();
	struct gpiod_request_config *rc = gpiod_request_config_new();
	struct gpiod_line_request *req = NULL;
	int err = ENOMEM;

	if (lc && rc && gpiod_line_config_add_line_settings(lc, &offset, 1, s) == 0) {
		gpiod_request_config_set_consumer(rc, consumer);
		req = gpiod_chip_request_lines(chip, rc, lc);
		err = req ? 0 : errno;
	} else if (errno) {
		err = errno;
	}
	gpiod_request_config_free(rc);
	gpiod_line_config_free(lc);
	errno = err;
	return req;
}

static int request_button(struct lines *l, const struct catacal_gpio_options *o, int *events,
                          struct catacal_diag *diag)
{
	static const enum gpiod_line_bias bias[] = {
		[CATACAL_GPIO_BIAS_AS_IS] = GPIOD_LINE_BIAS_AS_IS,
		[CATACAL_GPIO_BIAS_PULL_UP] = GPIOD_LINE_BIAS_PULL_UP,
		[CATACAL_GPIO_BIAS_PULL_DOWN] = GPIOD_LINE_BIAS_PULL_DOWN,
		[CATACAL_GPIO_BIAS_DISABLE] = GPIOD_LINE_BIAS_DISABLED,
	};
	struct gpiod_line_settings *s;
	int rc, err;

	rc = open_chip("button", o->button_chip, o->button_line, &l->button_chip, diag);
	if (rc)
		return rc;
	l->button_offset = (unsigned int)o->button_line;
	s = gpiod_line_settings_new();
	l->events = gpiod_edge_event_buffer_new(16);
	if (!s || !l->events) {
		gpiod_line_settings_free(s);
		return catacal_diag_set(diag, CATACAL_E_NOMEM, "gpio: out of memory");
	}
	gpiod_line_settings_set_direction(s, GPIOD_LINE_DIRECTION_INPUT);
	gpiod_line_settings_set_active_low(s, o->button_active_low != 0);
	gpiod_line_settings_set_bias(s, bias[o->button_bias]);
	gpiod_line_settings_set_edge_detection(s, GPIOD_LINE_EDGE_BOTH);
	l->button = request_one(l->button_chip, l->button_offset, s, o->consumer);
	err = errno;
	if (!l->button && err != EBUSY) {
		/* a chip without edge interrupts (an I2C expander, USB GPIO): sample it instead */
		gpiod_line_settings_set_edge_detection(s, GPIOD_LINE_EDGE_NONE);
		l->button = request_one(l->button_chip, l->button_offset, s, o->consumer);
		err = errno;
		*events = 0;
	} else {
		*events = 1;
	}
	gpiod_line_settings_free(s);
	if (l->button)
		return CATACAL_OK;
	return request_error("button", l->button_chip, l->button_offset, o->button_chip, err,
	                     err != EBUSY && o->button_bias != CATACAL_GPIO_BIAS_AS_IS
	                             ? " (bias needs Linux 5.5 and a chip that has it: try as-is "
	                               "and a resistor)"
	                             : "",
	                     diag);
}

static int request_led(struct lines *l, const struct catacal_gpio_options *o,
                       struct catacal_diag *diag)
{
	struct gpiod_line_settings *s;
	int rc, err;

	rc = open_chip("LED", o->led_chip, o->led_line, &l->led_chip, diag);
	if (rc)
		return rc;
	l->led_offset = (unsigned int)o->led_line;
	s = gpiod_line_settings_new();
	if (!s)
		return catacal_diag_set(diag, CATACAL_E_NOMEM, "gpio: out of memory");
	gpiod_line_settings_set_direction(s, GPIOD_LINE_DIRECTION_OUTPUT);
	gpiod_line_settings_set_active_low(s, o->led_active_low != 0);
	gpiod_line_settings_set_output_value(s, GPIOD_LINE_VALUE_INACTIVE);
	l->led = request_one(l->led_chip, l->led_offset, s, o->consumer);
	err = errno;
	gpiod_line_settings_free(s);
	if (!l->led)
		return request_error("LED", l->led_chip, l->led_offset, o->led_chip, err, "", diag);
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
		io->read_button = v2_read_button;
		io->wait_edge = events ? v2_wait_edge : NULL;
	}
	if (o->led_line >= 0) {
		rc = request_led(l, o, diag);
		if (rc)
			goto fail;
		io->write_led = v2_write_led;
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
	if (l->button)
		gpiod_line_request_release(l->button);
	if (l->led)
		gpiod_line_request_release(l->led);
	gpiod_edge_event_buffer_free(l->events);
	if (l->button_chip)
		gpiod_chip_close(l->button_chip);
	if (l->led_chip)
		gpiod_chip_close(l->led_chip);
	free(l);
}

const char *gpio_lines_version(int *api)
{
	*api = 2;
	return gpiod_api_version();
}
