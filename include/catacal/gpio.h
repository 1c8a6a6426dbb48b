/**
 * @file catacal/gpio.h
 * @brief The robot's button and status LED: debouncing and LED patterns (core), and the
 *        GPIO lines through libgpiod 1.x (host).
 *
 * The onboard daemon (firmware/) has one push button (click: capture and calibrate; long
 * press: install the tables, or whatever the daemon binds) and one LED that tells the
 * user what it is doing without a screen (heartbeat: idle; fast blink: busy; n blinks and
 * a pause: error n).
 *
 * Core: a debouncer (struct catacal_button) fed with samples of the raw level and a
 * monotonic millisecond clock, and catacal_led_pattern(), the LED level of a pattern at a
 * given time. Both are pure state and arithmetic (no clock, no I/O), so they run on a
 * microcontroller too and are tested sample by sample. Times are uint32_t milliseconds
 * and only their differences are used, so the clock may wrap (every 49.7 days).
 *
 * Firmware layer: struct catacal_gpio, an opaque handle on the two lines (libgpiod API v1,
 * as in Debian 12's libgpiod 1.6). It is not in libcatacal (which does not depend on
 * libgpiod): link build/libcatacal-firmware.a and -lgpiod (DESIGN.md 1: firmware/). It requests the button for both-edge events and sleeps until
 * an edge, a debounce deadline, an LED change or the timeout; on chips without edge
 * interrupts it falls back to sampling every poll_ms. The handle drives the LED pattern
 * only while a catacal_gpio_wait() is in progress: a daemon that blocks elsewhere for a
 * long time sees its LED hold its last level.
 */
#ifndef CATACAL_GPIO_H
#define CATACAL_GPIO_H

#include <stdint.h>

#include "common.h"

#ifdef __cplusplus
extern "C" {
#endif

/* ---- core: the button ------------------------------------------------------------------ */

/** What a debounced button reports. */
enum catacal_button_event {
	CATACAL_BUTTON_NONE = 0,  /**< nothing (yet) */
	CATACAL_BUTTON_CLICK = 1, /**< pressed and released before long_press_ms */
	CATACAL_BUTTON_LONG = 2   /**< held for long_press_ms (reported once, while held;
	                               the release that follows reports nothing) */
};

/** Debouncing. */
struct catacal_button_options {
	int debounce_ms;   /**< a level counts once it has been stable this long, 1 .. 1000 ms;
	                        default 30 (mechanical buttons bounce for 1 - 20 ms) */
	int long_press_ms; /**< hold time of a long press, debounce_ms < it <= 60000 ms, or 0
	                        for no long presses (every press is a click); default 2000 */
};

/** Debouncer state; a caller-owned value (catacal_button_init()). */
struct catacal_button {
	struct catacal_button_options opt; /**< as given to catacal_button_init() */
	int raw;            /**< last sample, 1 = pressed */
	uint32_t raw_since; /**< when the raw level last changed, ms */
	int stable;         /**< debounced level, 1 = pressed */
	uint32_t down_at;   /**< when the current press became stable (its first stable ms) */
	int long_done;      /**< the current press reported LONG, or was held at init */
};

/** Fill @p o with the defaults listed in the struct. */
CATACAL_API void catacal_button_options_default(struct catacal_button_options *o);

/** @return CATACAL_OK, CATACAL_E_INVAL (NULL) or CATACAL_E_GPIO_OPTIONS. */
CATACAL_API int catacal_button_options_check(const struct catacal_button_options *o);

/**
 * Start debouncing from level @p pressed at time @p now_ms. A button already held at
 * init is taken as stable and reports nothing until it has been released and pressed
 * again (a button held through a reboot must not fire).
 * @return CATACAL_OK or the codes of catacal_button_options_check().
 */
CATACAL_API int catacal_button_init(struct catacal_button *b,
                                    const struct catacal_button_options *o, int pressed,
                                    uint32_t now_ms);

/**
 * Feed one sample (@p pressed: 1 pressed, 0 released) taken at @p now_ms (never earlier
 * than the previous sample). A level change becomes stable after debounce_ms without
 * another change; a press shorter than that is ignored.
 * @return an enum catacal_button_event.
 */
CATACAL_API int catacal_button_update(struct catacal_button *b, int pressed, uint32_t now_ms);

/**
 * Milliseconds from @p now_ms until the debouncer can report something without the
 * level changing (the end of a debounce interval, the long-press threshold), at least 1;
 * or -1 if only a level change can make it report. A sampler that sleeps until the next
 * edge or this deadline misses nothing.
 */
CATACAL_API int32_t catacal_button_next_ms(const struct catacal_button *b, uint32_t now_ms);

/* ---- core: LED patterns ---------------------------------------------------------------- */

/** LED patterns (periods in ms). */
enum catacal_led_mode {
	CATACAL_LED_OFF = 0,   /**< off */
	CATACAL_LED_ON,        /**< on */
	CATACAL_LED_SLOW,      /**< 500 on, 500 off: waiting for the user */
	CATACAL_LED_FAST,      /**< 100 on, 100 off: busy */
	CATACAL_LED_HEARTBEAT, /**< 100 on, 900 off: idle, alive */
	CATACAL_LED_CODE       /**< n x (200 on, 200 off), then 1000 off: error or status n */
};

/** Most blinks of a CATACAL_LED_CODE pattern. */
#define CATACAL_LED_MAX_CODE 9

/**
 * The LED level of pattern @p mode at @p t_ms after the pattern started.
 * @param code     number of blinks for CATACAL_LED_CODE, 1 .. CATACAL_LED_MAX_CODE
 *                 (ignored otherwise).
 * @param next_ms  optional: ms until the level next changes (>= 1), or -1 if it never
 *                 changes (OFF, ON).
 * @return 1 (on) or 0 (off); an unknown mode or code gives 0 and *next_ms = -1.
 */
CATACAL_API int catacal_led_pattern(int mode, int code, uint32_t t_ms, int32_t *next_ms);

/* ---- host: the GPIO lines -------------------------------------------------------------- */

/** Pull resistor of the button line (Linux 5.5 or later; as-is works everywhere). */
enum catacal_gpio_bias {
	CATACAL_GPIO_BIAS_AS_IS = 0, /**< leave the line's resistor as the board set it */
	CATACAL_GPIO_BIAS_PULL_UP,   /**< internal pull-up (button to ground, active low) */
	CATACAL_GPIO_BIAS_PULL_DOWN, /**< internal pull-down (button to 3.3 V, active high) */
	CATACAL_GPIO_BIAS_DISABLE    /**< no internal resistor (an external one is fitted) */
};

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
	int poll_ms;             /**< sampling period on chips without edge events, 1 .. 100 ms;
	                              default 10 */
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

#ifdef __cplusplus
}
#endif

#endif /* CATACAL_GPIO_H */
