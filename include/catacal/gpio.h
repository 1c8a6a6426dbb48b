/**
 * @file catacal/gpio.h
 * @brief The robot's button and status LED on GPIO lines, through libgpiod (firmware
 *        layer; the debouncer and LED patterns it drives are in catacal/button.h).
 *
 * Thread safety: a GPIO handle is used by one thread at a time; distinct handles are
 * independent.
 *
 * struct catacal_gpio is an opaque handle on the two lines. It is not in libcatacal
 * (which does not depend on libgpiod) and is not installed: it is built into the firmware
 * layer's private archive (build/libcatacal-firmware.a) that catacal-robotd and
 * catacal-gpio link, against libgpiod 1.x (API v1, Debian 12's 1.6) or 2.x (API v2,
 * Debian 13's 2.2), whichever pkg-config finds (DESIGN.md 1: firmware/). It requests the
 * button for both-edge events and sleeps until an edge, a debounce deadline, an LED change
 * or the timeout; on chips without edge interrupts it falls back to sampling every
 * poll_ms. The handle drives the LED pattern only while a catacal_gpio_wait() is in
 * progress: a daemon that blocks elsewhere for a long time sees its LED hold its last
 * level.
 */
#ifndef CATACAL_GPIO_H
#define CATACAL_GPIO_H

#include <stdint.h>

#include "button.h"
#include "common.h"

#ifdef __cplusplus
extern "C" {
#endif

/* ---- firmware: the GPIO lines ---------------------------------------------------------- */

/** Pull resistor of the button line (Linux 5.5 or later; as-is works everywhere). */
enum catacal_gpio_bias {
	CATACAL_GPIO_BIAS_AS_IS = 0, /**< leave the line's resistor as the board set it */
	CATACAL_GPIO_BIAS_PULL_UP,   /**< internal pull-up (button to ground, active low) */
	CATACAL_GPIO_BIAS_PULL_DOWN, /**< internal pull-down (button to 3.3 V, active high) */
	CATACAL_GPIO_BIAS_DISABLE    /**< no internal resistor (an external one is fitted) */
};

/** The longest sampling period catacal_gpio_options_check() takes, ms. */
#define CATACAL_GPIO_MAX_POLL_MS 100

/**
 * Which lines, and how. Chips are named as gpiod_chip_open_lookup() takes them: a name
 * ("gpiochip0"), a number ("0"), a path ("/dev/gpiochip0") or the chip's label (gpioinfo
 * shows them). Line offsets are per chip (on a Raspberry Pi, gpiochip0 line N is GPIO N).
 */
struct catacal_gpio_options {
	const char *button_chip; /**< chip of the button; default "gpiochip0" */
	int button_line;         /**< button line offset, or -1 for no button; default -1 */
	int button_active_low;   /**< 1: pressed reads low (button to ground); default 1 */
	int button_bias;         /**< enum catacal_gpio_bias; default PULL_UP (matches
	                              button_active_low = 1) */
	const char *led_chip;    /**< chip of the LED; default "gpiochip0" */
	int led_line;            /**< LED line offset, or -1 for no LED; default -1 */
	int led_active_low;      /**< 1: lit when the line is low (LED to 3.3 V); default 0 */
	int poll_ms;             /**< sampling period on chips without edge events, 1 ..
	                              CATACAL_GPIO_MAX_POLL_MS (100) ms; default 10 */
	struct catacal_button_options button; /**< debouncing and long press (defaults) */
	const char *consumer;    /**< name the kernel shows as the lines' user; default
	                              "catacal" */
};

/** An open pair of lines (opaque). */
struct catacal_gpio;

/** Fill @p o with the defaults listed in the struct. */
CATACAL_API void catacal_gpio_options_default(struct catacal_gpio_options *o);

/**
 * Validate options: at least one line, offsets >= -1, chips named for the lines used,
 * button and LED not the same line, ranges as listed.
 * @return CATACAL_OK, CATACAL_E_INVAL (NULL) or CATACAL_E_GPIO_OPTIONS (message names the
 *         field).
 */
CATACAL_API int catacal_gpio_options_check(const struct catacal_gpio_options *o,
                                           struct catacal_diag *diag);

/**
 * Open the chips and request the lines: the LED as an output, off; the button for
 * both-edge events, or as a plain input if the chip has no edge interrupts.
 * @param[out] g the handle; release it with catacal_gpio_close().
 * @return CATACAL_OK, CATACAL_E_INVAL, CATACAL_E_GPIO_OPTIONS, CATACAL_E_GPIO_NO_CHIP (no
 *         such chip, or no permission), CATACAL_E_GPIO_LINE (no such offset on the chip),
 *         CATACAL_E_GPIO_BUSY (a line is used by another program; the message names it),
 *         CATACAL_E_GPIO (the kernel refused the request, e.g. a bias it does not support)
 *         or CATACAL_E_NOMEM. On failure *g is NULL and nothing stays requested.
 */
CATACAL_API int catacal_gpio_open(const struct catacal_gpio_options *o, struct catacal_gpio **g,
                                  struct catacal_diag *diag);

/** Turn the LED off, release the lines and free @p g (NULL is fine). */
CATACAL_API void catacal_gpio_close(struct catacal_gpio *g);

/** 1 if the button is watched through edge events, 0 if it is sampled every poll_ms. */
CATACAL_API int catacal_gpio_has_events(const struct catacal_gpio *g);

/**
 * Start LED pattern @p mode (enum catacal_led_mode; @p code for CATACAL_LED_CODE) now and
 * set the LED to its first level. Without an LED line this only records the pattern.
 * @return CATACAL_OK, CATACAL_E_INVAL (bad mode or code) or CATACAL_E_GPIO (write failed).
 */
CATACAL_API int catacal_gpio_led(struct catacal_gpio *g, int mode, int code,
                                 struct catacal_diag *diag);

/**
 * The button's level now, not debounced (1 pressed). For wiring checks.
 * @return CATACAL_OK, CATACAL_E_INVAL (no button line) or CATACAL_E_GPIO.
 */
CATACAL_API int catacal_gpio_button(struct catacal_gpio *g, int *pressed,
                                    struct catacal_diag *diag);

/**
 * Wait up to @p timeout_ms (-1: forever, 0: just look) for a button event, driving the
 * LED pattern meanwhile.
 * @param[out] event an enum catacal_button_event; CATACAL_BUTTON_NONE on timeout.
 * @return CATACAL_OK, CATACAL_E_INVAL or CATACAL_E_GPIO (a line read or write failed: the
 *         chip went away).
 */
CATACAL_API int catacal_gpio_wait(struct catacal_gpio *g, int timeout_ms, int *event,
                                  struct catacal_diag *diag);

/**
 * Which libgpiod the firmware layer uses.
 * @param[out] api optional: the libgpiod API built in, 1 (libgpiod 1.x) or 2 (2.x).
 * @return the library's version string at run time (e.g. "1.6.3"; never NULL).
 */
CATACAL_API const char *catacal_gpio_library(int *api);

#ifdef __cplusplus
}
#endif

#endif /* CATACAL_GPIO_H */
