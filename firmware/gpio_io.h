/*
 * Internal to the firmware layer (libcatacal-firmware.a, private): the operations
 * catacal_gpio_wait() needs from the lines and the clock. catacal_gpio_open() fills them
 * with libgpiod (gpio_lines_open(): gpio_io_v1.c for libgpiod 1.x, gpio_io_v2.c for 2.x,
 * the Makefile builds one) and CLOCK_MONOTONIC; tests/check_gpio.c fills them with a
 * simulated button and clock to test the wait loop sample by sample (the real lines are
 * tested on gpio-sim in make check-vm; see firmware/README.md).
 */
#ifndef CATACAL_GPIO_IO_H
#define CATACAL_GPIO_IO_H

#include <stdint.h>

#include "catacal/gpio.h"

/* A button edge as the kernel reports it: when, and the logical level it went to. */
struct catacal_gpio_edge {
	uint32_t t_ms; /* now_ms()'s clock */
	int pressed;   /* 1: a press edge (to the active level), 0: a release */
};

struct catacal_gpio_io {
	void *ctx;
	/** Logical button level: 1 pressed, 0 released, or -errno. */
	int (*read_button)(void *ctx);
	/** Set the LED (1 lit): 0 or -errno. */
	int (*write_led)(void *ctx, int on);
	/**
	 * Sleep until a button edge or @p timeout_ms (>= 1) and consume the queued edges:
	 * their number (0: timeout) or -errno. The first @p max go to @p edges, oldest
	 * first, so that the loop replays a press and its release that both came before it
	 * was scheduled again (a short press on a busy machine). NULL if the button has no
	 * edge events: the loop samples every poll_ms and sleeps with sleep_ms.
	 */
	int (*wait_edge)(void *ctx, int timeout_ms, struct catacal_gpio_edge *edges, int max);
	/** Sleep @p ms (>= 1). */
	void (*sleep_ms)(void *ctx, int ms);
	/** Monotonic clock, ms (may wrap). */
	uint32_t (*now_ms)(void *ctx);
};

/** The firmware's one clock: CLOCK_MONOTONIC in ms (wraps after 49 days); @p ctx unused.
 *  The default now_ms of a catacal_gpio, and catacal-robotd's loop clock. */
uint32_t catacal__gpio_now_ms(void *ctx);

/**
 * catacal_gpio_open() without libgpiod: the lines are @p io (has_button / has_led say
 * which exist; options' chips and offsets are not used, only the button options, poll_ms
 * and the line presence). The handle does not own io->ctx.
 */
int catacal_gpio_open_io(const struct catacal_gpio_options *o, const struct catacal_gpio_io *io,
                         int has_button, int has_led, struct catacal_gpio **g,
                         struct catacal_diag *diag);

/*
 * The lines through libgpiod (gpio_io_v1.c or gpio_io_v2.c). Requests the lines @p o
 * names (options already checked): the LED as an output, off; the button for both-edge
 * events, or as a plain input on a chip without edge interrupts. Fills io->ctx,
 * read_button (button only), write_led (LED only) and wait_edge (NULL when the button is
 * sampled); sleep_ms and now_ms are the caller's. Errors as catacal_gpio_open(); on
 * failure nothing stays requested and io->ctx is untouched.
 */
int gpio_lines_open(const struct catacal_gpio_options *o, struct catacal_gpio_io *io,
                    struct catacal_diag *diag);

/* Release the lines and free what gpio_lines_open() put in io->ctx (NULL is fine). */
void gpio_lines_close(void *ctx);

/* The libgpiod API built in (*api: 1 or 2) and the library's version string at run time. */
const char *gpio_lines_version(int *api);

#endif /* CATACAL_GPIO_IO_H */
