/**
 * @file catacal/button.h
 * @brief The robot's button and status LED, the core part: a debouncer and LED patterns.
 *
 * Thread safety: reentrant; a debouncer or LED pattern object belongs to one thread (no
 * global state).
 *
 * The onboard daemon (firmware/) has one push button (click: capture and calibrate; long
 * press: install the tables, or whatever the daemon binds) and one LED that tells the
 * user what it is doing without a screen (heartbeat: idle; fast blink: busy; n blinks and
 * a pause: error n).
 *
 * A debouncer (struct catacal_button) fed with samples of the raw level and a monotonic
 * millisecond clock, and catacal_led_pattern(), the LED level of a pattern at a given
 * time. Both are pure state and arithmetic (no clock, no I/O), so they run on a
 * microcontroller too and are tested sample by sample. Times are uint32_t milliseconds
 * and only their differences are used, so the clock may wrap (every 49.7 days). They are
 * in libcatacal; the GPIO lines themselves (catacal/gpio.h) are in the firmware layer.
 */
#ifndef CATACAL_BUTTON_H
#define CATACAL_BUTTON_H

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

/** The limits catacal_button_options_check() enforces (also the daemon's configuration's). */
#define CATACAL_BUTTON_MAX_DEBOUNCE_MS 1000
#define CATACAL_BUTTON_MAX_LONG_PRESS_MS 60000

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

#ifdef __cplusplus
}
#endif

#endif /* CATACAL_BUTTON_H */
