/*
 * The button debouncer and the LED patterns: pure state and arithmetic on uint32_t
 * millisecond times. Only differences of times are used (modulo 2^32), so a wrapping
 * clock is fine as long as two samples are less than 24.8 days apart.
 */
#include "catacal/button.h"

/* Elapsed ms from @p since to @p now on a wrapping clock. */
static uint32_t elapsed(uint32_t now, uint32_t since)
{
	return now - since;
}

void catacal_button_options_default(struct catacal_button_options *o)
{
	o->debounce_ms = 30;
	o->long_press_ms = 2000;
}

int catacal_button_options_check(const struct catacal_button_options *o)
{
	if (!o)
		return CATACAL_E_INVAL;
	if (o->debounce_ms < 1 || o->debounce_ms > CATACAL_BUTTON_MAX_DEBOUNCE_MS)
		return CATACAL_E_GPIO_OPTIONS;
	if (o->long_press_ms != 0 && (o->long_press_ms <= o->debounce_ms ||
	                              o->long_press_ms > CATACAL_BUTTON_MAX_LONG_PRESS_MS))
		return CATACAL_E_GPIO_OPTIONS;
	return CATACAL_OK;
}

int catacal_button_init(struct catacal_button *b, const struct catacal_button_options *o,
                        int pressed, uint32_t now_ms)
{
	int rc;

	if (!b)
		return CATACAL_E_INVAL;
	rc = catacal_button_options_check(o);
	if (rc)
		return rc;
	b->opt = *o;
	b->raw = b->stable = pressed != 0;
	b->raw_since = b->down_at = now_ms;
	b->long_done = b->stable; /* held at init: neither a click nor a long press */
	return CATACAL_OK;
}

/*
 * A change of the raw level restarts the debounce interval; the stable level follows the
 * raw one once it has held for debounce_ms. A press is timed from the moment it became
 * stable, so a bouncing contact does not shorten the long-press hold.
 */
int catacal_button_update(struct catacal_button *b, int pressed, uint32_t now_ms)
{
	pressed = pressed != 0;
	if (pressed != b->raw) {
		b->raw = pressed;
		b->raw_since = now_ms;
	}
	if (b->raw != b->stable && elapsed(now_ms, b->raw_since) >= (uint32_t)b->opt.debounce_ms) {
		b->stable = b->raw;
		if (b->stable) {
			b->down_at = b->raw_since + (uint32_t)b->opt.debounce_ms;
			b->long_done = 0;
		} else if (!b->long_done) {
			b->long_done = 1;
			return CATACAL_BUTTON_CLICK;
		}
	}
	/* a release still being debounced holds the long press back: it may be the end */
	if (b->stable && b->raw && !b->long_done && b->opt.long_press_ms > 0 &&
	    elapsed(now_ms, b->down_at) >= (uint32_t)b->opt.long_press_ms) {
		b->long_done = 1;
		return CATACAL_BUTTON_LONG;
	}
	return CATACAL_BUTTON_NONE;
}

int32_t catacal_button_next_ms(const struct catacal_button *b, uint32_t now_ms)
{
	uint32_t e, wait;

	if (b->raw != b->stable) {
		/* the raw level is new: it becomes stable (and may report) at the interval's end */
		e = elapsed(now_ms, b->raw_since);
		wait = e >= (uint32_t)b->opt.debounce_ms ? 1 : (uint32_t)b->opt.debounce_ms - e;
		return (int32_t)wait;
	}
	if (b->stable && !b->long_done && b->opt.long_press_ms > 0) {
		e = elapsed(now_ms, b->down_at);
		wait = e >= (uint32_t)b->opt.long_press_ms ? 1 : (uint32_t)b->opt.long_press_ms - e;
		return (int32_t)wait;
	}
	return -1;
}

/*
 * Patterns as lists of (level, duration) phases repeated forever. A switch rather than a
 * table keeps the core free of data; the longest cycle is CODE 9: 9 x 400 + 1000 ms.
 */
int catacal_led_pattern(int mode, int code, uint32_t t_ms, int32_t *next_ms)
{
	uint32_t on, off, period, t, n, pause = 0;
	int32_t next = -1;
	int level = 0;

	switch (mode) {
	case CATACAL_LED_OFF: level = 0; goto steady;
	case CATACAL_LED_ON: level = 1; goto steady;
	case CATACAL_LED_SLOW: on = 500, off = 500, n = 1; break;
	case CATACAL_LED_FAST: on = 100, off = 100, n = 1; break;
	case CATACAL_LED_HEARTBEAT: on = 100, off = 900, n = 1; break;
	case CATACAL_LED_CODE:
		if (code < 1 || code > CATACAL_LED_MAX_CODE)
			goto steady;
		on = 200, off = 200, n = (uint32_t)code, pause = 1000;
		break;
	default: goto steady;
	}
	/* n blinks of (on, off), then the pause */
	period = n * (on + off) + pause;
	t = t_ms % period;
	if (t >= n * (on + off)) {
		level = 0;
		next = (int32_t)(period - t);
	} else {
		uint32_t p = t % (on + off);

		level = p < on;
		next = (int32_t)(level ? on - p : on + off - p);
		/* the last blink's off phase runs straight into the pause */
		if (!level && t / (on + off) == n - 1)
			next += (int32_t)pause;
	}
steady:
	if (next_ms)
		*next_ms = next;
	return level;
}
