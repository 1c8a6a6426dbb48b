/*
 * The button and the LED: the debouncer sample by sample (scripted presses, random
 * bouncing presses, sampling only at its own deadlines), the LED patterns exhaustively,
 * the wait loop against a simulated button and clock (no GPIO chip exists on the test
 * machines: see firmware/README.md), options, and libgpiod's refusals. With
 * CATACAL_TEST_GPIO=chip:out:in (an output line wired to an input line) a loopback test
 * runs on real hardware. With CATACAL_TEST_GPIO_SIM=dir:chip (make check-vm: a gpio-sim
 * chip with line 0 the button, line 1 the LED; dir its sysfs directory, where
 * sim_gpioN/pull sets an input and sim_gpioN/value shows an output) the lines are tested
 * on a kernel GPIO chip; CATACAL_TEST_GPIO_SIM_LIVE=the bank's configfs live file adds the
 * chip's removal. CATACAL_TEST_GPIOD_API=1 or 2 checks which libgpiod API is built in.
 */
#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include "../firmware/gpio_io.h"
#include "catacal/gpio.h"
#include "catacal/rng.h"
#include "testutil.h"

/* ---- the debouncer, sample by sample --------------------------------------------------- */

/* The button level from time t on (a step function). */
struct step {
	uint32_t t;
	int level;
};

static int level_at(const struct step *s, int n, uint32_t t, uint32_t t0)
{
	int i, level = 0;

	for (i = 0; i < n; i++)
		if (t - t0 >= s[i].t - t0) /* wrapping comparison from the script's start */
			level = s[i].level;
	return level;
}

struct seen {
	int n;
	uint32_t t[64];
	int ev[64];
};

/* Feed a sample every @p dt ms from t0 to t0 + len; record events. */
static void run_script(const struct step *s, int n, uint32_t t0, uint32_t len, uint32_t dt,
                       const struct catacal_button_options *o, struct seen *seen)
{
	struct catacal_button b;
	uint32_t t;

	memset(seen, 0, sizeof *seen);
	ck_assert_int_eq(catacal_button_init(&b, o, level_at(s, n, t0, t0), t0), CATACAL_OK);
	for (t = 0; t <= len; t += dt) {
		int ev = catacal_button_update(&b, level_at(s, n, t0 + t, t0), t0 + t);

		if (ev != CATACAL_BUTTON_NONE) {
			ck_assert_int_lt(seen->n, 64);
			seen->t[seen->n] = t;
			seen->ev[seen->n++] = ev;
		}
	}
}

#define C CATACAL_BUTTON_CLICK
#define L CATACAL_BUTTON_LONG

static const struct {
	const char *what;
	struct step s[12];
	int n, long_ms;
	int nev, ev[3];
	uint32_t at[3]; /* ms after the script's start */
} scripts[] = {
	{"clean click", {{100, 1}, {400, 0}}, 2, 2000, 1, {C}, {430}},
	{"bouncing click",
	 {{100, 1}, {103, 0}, {106, 1}, {110, 0}, {112, 1}, {500, 0}, {502, 1}, {505, 0}},
	 8, 2000, 1, {C}, {535}},
	{"29 ms glitch", {{100, 1}, {129, 0}}, 2, 2000, 0, {0}, {0}},
	{"31 ms press", {{100, 1}, {131, 0}}, 2, 2000, 1, {C}, {161}},
	{"long press", {{100, 1}, {3000, 0}}, 2, 2000, 1, {L}, {2130}},
	{"no long presses", {{100, 1}, {3000, 0}}, 2, 0, 1, {C}, {3030}},
	{"held at init", {{0, 1}, {500, 0}, {1000, 1}, {1200, 0}}, 4, 2000, 1, {C}, {1230}},
	{"released as the hold ends", {{100, 1}, {2125, 0}}, 2, 2000, 1, {C}, {2155}},
	{"release bounce at the hold's end", {{100, 1}, {2125, 0}, {2140, 1}, {2600, 0}}, 4, 2000,
	 1, {L}, {2140}},
	{"two clicks", {{100, 1}, {200, 0}, {300, 1}, {400, 0}}, 4, 2000, 2, {C, C}, {230, 430}},
	{"long then click", {{100, 1}, {2500, 0}, {2600, 1}, {2700, 0}}, 4, 2000, 2, {L, C},
	 {2130, 2730}},
};

START_TEST(t_button_scripts)
{
	static const uint32_t starts[] = {0, 123456, 0xffffff00u}; /* the last one wraps */
	struct catacal_button_options o;
	size_t k, s;
	int i;

	catacal_button_options_default(&o);
	for (k = 0; k < sizeof scripts / sizeof scripts[0]; k++)
		for (s = 0; s < sizeof starts / sizeof starts[0]; s++) {
			struct step sh[12];
			struct seen seen;

			for (i = 0; i < scripts[k].n; i++) {
				sh[i].t = starts[s] + scripts[k].s[i].t;
				sh[i].level = scripts[k].s[i].level;
			}
			o.long_press_ms = scripts[k].long_ms;
			run_script(sh, scripts[k].n, starts[s], 6000, 1, &o, &seen);
			ck_assert_msg(seen.n == scripts[k].nev, "%s (start %u): %d events, want %d",
			              scripts[k].what, starts[s], seen.n, scripts[k].nev);
			for (i = 0; i < seen.n; i++)
				ck_assert_msg(seen.ev[i] == scripts[k].ev[i] && seen.t[i] == scripts[k].at[i],
				              "%s: event %d is %d at %u, want %d at %u", scripts[k].what, i,
				              seen.ev[i], seen.t[i], scripts[k].ev[i], scripts[k].at[i]);
		}
}
END_TEST

/* A random signal: presses of random length, every edge bouncing a few times. */
struct signal {
	int n;
	struct step s[4096];
	int ntruth;
	int truth[512];
};

static void make_signal(struct signal *sig, uint64_t seed, int presses, int debounce, int hold)
{
	struct catacal_rng r;
	uint32_t t = 50;
	int p, b;

	catacal_rng_seed(&r, seed);
	sig->n = sig->ntruth = 0;
	for (p = 0; p < presses; p++) {
		uint32_t dur;
		int bounces;

		/* press: up to 4 bounces 1 .. 4 ms apart, then held */
		bounces = (int)catacal_rng_below(&r, 5);
		for (b = 0; b < bounces; b++) {
			sig->s[sig->n++] = (struct step){t, 1};
			t += 1 + catacal_rng_below(&r, 4);
			sig->s[sig->n++] = (struct step){t, 0};
			t += 1 + catacal_rng_below(&r, 4);
		}
		sig->s[sig->n++] = (struct step){t, 1};
		/*
		 * held (from its last bounce) 40 ms clear of the long-press threshold: release
		 * bounces (at most 4 x 8 ms) must not decide between a click and a long press
		 */
		do
			dur = 2 * (uint32_t)debounce + catacal_rng_below(&r, 2 * (uint32_t)hold);
		while (dur + 40 > (uint32_t)(debounce + hold) && dur < (uint32_t)(debounce + hold) + 40);
		sig->truth[sig->ntruth++] = dur > (uint32_t)(debounce + hold) ? L : C;
		t += dur;
		bounces = (int)catacal_rng_below(&r, 5);
		for (b = 0; b < bounces; b++) {
			sig->s[sig->n++] = (struct step){t, 0};
			t += 1 + catacal_rng_below(&r, 4);
			sig->s[sig->n++] = (struct step){t, 1};
			t += 1 + catacal_rng_below(&r, 4);
		}
		sig->s[sig->n++] = (struct step){t, 0};
		t += 2 * (uint32_t)debounce + catacal_rng_below(&r, 1000);
	}
	sig->s[sig->n++] = (struct step){t + 1000, 0}; /* the end */
}

/* Level of a sorted step signal at t, advancing a cursor (t never decreases). */
static int signal_at(const struct signal *sig, int *cur, uint32_t t)
{
	while (*cur + 1 < sig->n && sig->s[*cur + 1].t <= t)
		(*cur)++;
	return sig->s[*cur].t <= t ? sig->s[*cur].level : 0;
}

static void random_run(const struct signal *sig, uint32_t dt, const struct catacal_button_options *o,
                       struct seen *seen, int *events)
{
	struct catacal_button b;
	uint32_t t, end = sig->s[sig->n - 1].t;
	int cur = 0, n = 0;

	ck_assert_int_eq(catacal_button_init(&b, o, 0, 0), CATACAL_OK);
	for (t = 0; t <= end; t += dt) {
		int ev = catacal_button_update(&b, signal_at(sig, &cur, t), t);

		if (ev) {
			if (seen && seen->n < 64) {
				seen->t[seen->n] = t;
				seen->ev[seen->n++] = ev;
			}
			events[n++] = ev;
		}
	}
	events[n] = -1;
}

START_TEST(t_button_random)
{
	static struct signal sig;
	static int ev1[600], ev7[600];
	struct catacal_button_options o;
	int i, seed;

	catacal_button_options_default(&o);
	for (seed = 1; seed <= 5; seed++) {
		make_signal(&sig, (uint64_t)seed, 150, o.debounce_ms, o.long_press_ms);
		/* sampled every ms and every 7 ms, the events are the presses as they were */
		random_run(&sig, 1, &o, NULL, ev1);
		random_run(&sig, 7, &o, NULL, ev7);
		for (i = 0; i < sig.ntruth; i++) {
			ck_assert_msg(ev1[i] == sig.truth[i], "seed %d press %d: got %d, want %d", seed,
			              i, ev1[i], sig.truth[i]);
			ck_assert_msg(ev7[i] == sig.truth[i], "seed %d press %d (7 ms): got %d, want %d",
			              seed, i, ev7[i], sig.truth[i]);
		}
		ck_assert_int_eq(ev1[sig.ntruth], -1);
		ck_assert_int_eq(ev7[sig.ntruth], -1);
	}
}
END_TEST

/*
 * catacal_button_next_ms() misses nothing: sampling only at edges and at its deadlines
 * gives exactly the events, at exactly the times, of sampling every millisecond.
 */
START_TEST(t_button_next_ms)
{
	static struct signal sig;
	static int ev[600];
	struct catacal_button_options o;
	struct catacal_button b;
	struct seen every, sparse;
	uint32_t t, end;
	int cur = 0, e = 0, samples = 0;

	catacal_button_options_default(&o);
	make_signal(&sig, 42, 30, o.debounce_ms, o.long_press_ms);
	memset(&every, 0, sizeof every);
	random_run(&sig, 1, &o, &every, ev);
	memset(&sparse, 0, sizeof sparse);
	ck_assert_int_eq(catacal_button_init(&b, &o, 0, 0), CATACAL_OK);
	end = sig.s[sig.n - 1].t;
	for (t = 0; t <= end;) {
		int32_t n;
		uint32_t next;
		int level = signal_at(&sig, &cur, t), r = catacal_button_update(&b, level, t);

		samples++;
		if (r) {
			ck_assert_int_lt(sparse.n, 64);
			sparse.t[sparse.n] = t;
			sparse.ev[sparse.n++] = r;
		}
		n = catacal_button_next_ms(&b, t);
		ck_assert(n == -1 || n >= 1);
		/* next edge after t */
		while (e < sig.n && sig.s[e].t <= t)
			e++;
		next = e < sig.n ? sig.s[e].t : end + 1;
		if (n > 0 && t + (uint32_t)n < next)
			next = t + (uint32_t)n;
		t = next;
	}
	ck_assert_int_eq(sparse.n, every.n);
	ck_assert_int_gt(every.n, 20);
	ck_assert_mem_eq(sparse.t, every.t, sizeof every.t[0] * (size_t)every.n);
	ck_assert_mem_eq(sparse.ev, every.ev, sizeof every.ev[0] * (size_t)every.n);
	ck_assert_int_lt(samples, (int)end / 20); /* and it sampled rarely */
}
END_TEST

START_TEST(t_button_options)
{
	struct catacal_button_options o;
	struct catacal_button b;

	catacal_button_options_default(&o);
	ck_assert_int_eq(o.debounce_ms, 30);
	ck_assert_int_eq(o.long_press_ms, 2000);
	ck_assert_int_eq(catacal_button_options_check(&o), CATACAL_OK);
	ck_assert_int_eq(catacal_button_options_check(NULL), CATACAL_E_INVAL);
	o.debounce_ms = 0;
	ck_assert_int_eq(catacal_button_options_check(&o), CATACAL_E_GPIO_OPTIONS);
	ck_assert_int_eq(catacal_button_init(&b, &o, 0, 0), CATACAL_E_GPIO_OPTIONS);
	o.debounce_ms = 1001;
	ck_assert_int_eq(catacal_button_options_check(&o), CATACAL_E_GPIO_OPTIONS);
	o.debounce_ms = 30;
	o.long_press_ms = 30;
	ck_assert_int_eq(catacal_button_options_check(&o), CATACAL_E_GPIO_OPTIONS);
	o.long_press_ms = 60001;
	ck_assert_int_eq(catacal_button_options_check(&o), CATACAL_E_GPIO_OPTIONS);
	o.long_press_ms = 0;
	ck_assert_int_eq(catacal_button_options_check(&o), CATACAL_OK);
	ck_assert_int_eq(catacal_button_init(NULL, &o, 0, 0), CATACAL_E_INVAL);
}
END_TEST

/* ---- LED patterns ---------------------------------------------------------------------- */

START_TEST(t_led_patterns)
{
	static const struct {
		int mode, code;
		uint32_t period;
		uint32_t on_from[10], on_to[10]; /* lit intervals in one period */
		int non;
	} pats[] = {
		{CATACAL_LED_SLOW, 0, 1000, {0}, {500}, 1},
		{CATACAL_LED_FAST, 0, 200, {0}, {100}, 1},
		{CATACAL_LED_HEARTBEAT, 0, 1000, {0}, {100}, 1},
		{CATACAL_LED_CODE, 1, 1400, {0}, {200}, 1},
		{CATACAL_LED_CODE, 3, 2200, {0, 400, 800}, {200, 600, 1000}, 3},
		{CATACAL_LED_CODE, 9, 4600,
		 {0, 400, 800, 1200, 1600, 2000, 2400, 2800, 3200},
		 {200, 600, 1000, 1400, 1800, 2200, 2600, 3000, 3400}, 9},
	};
	size_t k;
	int32_t next;
	uint32_t t;
	int i;

	for (k = 0; k < sizeof pats / sizeof pats[0]; k++) {
		for (t = 0; t < 3 * pats[k].period; t++) {
			uint32_t p = t % pats[k].period;
			int want = 0, level, later;

			for (i = 0; i < pats[k].non; i++)
				want |= p >= pats[k].on_from[i] && p < pats[k].on_to[i];
			level = catacal_led_pattern(pats[k].mode, pats[k].code, t, &next);
			ck_assert_msg(level == want, "mode %d code %d t %u: %d, want %d", pats[k].mode,
			              pats[k].code, t, level, want);
			/* the level holds until next, and changes there */
			ck_assert(next >= 1 && (uint32_t)next <= pats[k].period);
			later = catacal_led_pattern(pats[k].mode, pats[k].code, t + (uint32_t)next - 1,
			                            NULL);
			ck_assert_int_eq(later, level);
			later = catacal_led_pattern(pats[k].mode, pats[k].code, t + (uint32_t)next, NULL);
			ck_assert_int_ne(later, level);
		}
	}
	ck_assert_int_eq(catacal_led_pattern(CATACAL_LED_ON, 0, 12345, &next), 1);
	ck_assert_int_eq(next, -1);
	ck_assert_int_eq(catacal_led_pattern(CATACAL_LED_OFF, 0, 12345, &next), 0);
	ck_assert_int_eq(next, -1);
	ck_assert_int_eq(catacal_led_pattern(CATACAL_LED_CODE, 0, 0, &next), 0);
	ck_assert_int_eq(next, -1);
	ck_assert_int_eq(catacal_led_pattern(CATACAL_LED_CODE, 10, 0, &next), 0);
	ck_assert_int_eq(catacal_led_pattern(99, 0, 0, &next), 0);
	ck_assert_int_eq(next, -1);
}
END_TEST

/* ---- the wait loop, on a simulated button and clock --------------------------------------- */

struct sim {
	uint32_t now;
	const struct step *script;
	int n;
	int reads, naps;
	uint32_t fail_at; /* reads fail from this time on (0: never) */
	uint32_t latency; /* with events: the waiter runs this late after an edge */
	int nled;
	uint32_t led_t[256];
	int led_v[256];
};

static int sim_level(const struct sim *s)
{
	return s->script ? level_at(s->script, s->n, s->now, 0) : 0;
}

static int sim_read(void *ctx)
{
	struct sim *s = ctx;

	s->reads++;
	if (s->fail_at && s->now >= s->fail_at)
		return -EIO;
	return sim_level(s);
}

static int sim_write(void *ctx, int on)
{
	struct sim *s = ctx;

	ck_assert_int_lt(s->nled, 256);
	s->led_t[s->nled] = s->now;
	s->led_v[s->nled++] = on;
	return 0;
}

/* The next time after now at which the level changes, or 0 if never. */
static uint32_t sim_next_edge(const struct sim *s)
{
	int i, cur = sim_level(s);

	for (i = 0; s->script && i < s->n; i++)
		if (s->script[i].t > s->now && s->script[i].level != cur)
			return s->script[i].t;
	return 0;
}

/* Wake at the next edge (plus the latency), with every edge up to then queued. */
static int sim_wait_edge(void *ctx, int timeout_ms, struct catacal_gpio_edge *edges, int max)
{
	struct sim *s = ctx;
	uint32_t e = sim_next_edge(s), wake;
	int n = 0;

	ck_assert_int_ge(timeout_ms, 1);
	s->naps++;
	if (!e || e - s->now > (uint32_t)timeout_ms) {
		s->now += (uint32_t)timeout_ms;
		return 0;
	}
	wake = e + s->latency;
	while (e && e <= wake) {
		s->now = e;
		if (n < max) {
			edges[n].t_ms = e;
			edges[n].pressed = sim_level(s);
		}
		n++;
		e = sim_next_edge(s);
	}
	s->now = wake;
	return n;
}

static void sim_sleep(void *ctx, int ms)
{
	struct sim *s = ctx;

	ck_assert_int_ge(ms, 1);
	s->naps++;
	s->now += (uint32_t)ms;
}

static uint32_t sim_now(void *ctx)
{
	return ((struct sim *)ctx)->now;
}

static struct catacal_gpio *sim_open(struct sim *s, int events, int has_button, int has_led)
{
	struct catacal_gpio_options o;
	struct catacal_gpio_io io = {s, sim_read, sim_write, sim_wait_edge, sim_sleep, sim_now};
	struct catacal_gpio *g;
	struct catacal_diag d;

	if (!events)
		io.wait_edge = NULL;
	catacal_gpio_options_default(&o);
	ck_assert_msg(catacal_gpio_open_io(&o, &io, has_button, has_led, &g, &d) == CATACAL_OK, "%s",
	              d.msg);
	ck_assert_int_eq(catacal_gpio_has_events(g), events && has_button);
	return g;
}

static const struct step bouncy_click[] = {{100, 1}, {103, 0}, {106, 1}, {110, 0},
                                           {112, 1}, {500, 0}, {502, 1}, {505, 0}};
static const struct step long_hold[] = {{100, 1}, {3000, 0}};

START_TEST(t_wait_button)
{
	int events = _i; /* 1: edge events, 0: sampling every 10 ms */
	struct catacal_diag d;
	struct catacal_gpio *g;
	struct sim s;
	int ev;

	/* a bouncing click: reported when the release settles (505 + 30 ms) */
	memset(&s, 0, sizeof s);
	s.script = bouncy_click;
	s.n = 8;
	g = sim_open(&s, events, 1, 1);
	ck_assert_int_eq(catacal_gpio_wait(g, -1, &ev, &d), CATACAL_OK);
	ck_assert_int_eq(ev, CATACAL_BUTTON_CLICK);
	if (events) {
		ck_assert_uint_eq(s.now, 535);
		ck_assert_int_le(s.reads, 16); /* woken by edges and deadlines only */
	} else {
		/* sampling may miss the release's bounces (settled at 500 .. 505 + 30) */
		ck_assert(s.now >= 530 && s.now < 545);
	}
	printf("wait (%s): click at %u ms (settled at 535), %d reads, %d naps\n",
	       events ? "events" : "polling", s.now, s.reads, s.naps);
	/* nothing more: the timeout is exact */
	s.now = 1000;
	ck_assert_int_eq(catacal_gpio_wait(g, 250, &ev, &d), CATACAL_OK);
	ck_assert_int_eq(ev, CATACAL_BUTTON_NONE);
	ck_assert_uint_eq(s.now, 1250);
	/* wait(0) looks once */
	ck_assert_int_eq(catacal_gpio_wait(g, 0, &ev, &d), CATACAL_OK);
	ck_assert_uint_eq(s.now, 1250);
	catacal_gpio_close(g);

	/* a long press: reported while held, 100 + 30 + 2000 ms; its release reports nothing */
	memset(&s, 0, sizeof s);
	s.script = long_hold;
	s.n = 2;
	g = sim_open(&s, events, 1, 0);
	ck_assert_int_eq(catacal_gpio_wait(g, 5000, &ev, &d), CATACAL_OK);
	ck_assert_int_eq(ev, CATACAL_BUTTON_LONG);
	if (events)
		ck_assert_uint_eq(s.now, 2130);
	else
		ck_assert(s.now >= 2130 && s.now < 2140);
	ck_assert_int_eq(catacal_gpio_wait(g, 2000, &ev, &d), CATACAL_OK);
	ck_assert_int_eq(ev, CATACAL_BUTTON_NONE);
	catacal_gpio_close(g);

	/* the button fails (the chip went away): an error, not a hang */
	memset(&s, 0, sizeof s);
	s.fail_at = 50;
	g = sim_open(&s, events, 1, 0);
	ck_assert_int_eq(catacal_gpio_wait(g, -1, &ev, &d), CATACAL_E_GPIO);
	ck_assert_msg(strstr(d.msg, "reading the button") && strstr(d.msg, strerror(EIO)), "%s",
	              d.msg);
	ck_assert_int_eq(catacal_gpio_button(g, &ev, &d), CATACAL_E_GPIO);
	catacal_gpio_close(g);
}
END_TEST

/*
 * A loaded machine: the waiter runs 200 ms after an edge. A 60 ms press and its release
 * are then both queued when it looks; replayed at their times, they are still one click,
 * and bounces within a wake-up are still one click.
 */
START_TEST(t_wait_late)
{
	static const struct step short_press[] = {{100, 1}, {160, 0}};
	struct catacal_diag d;
	struct catacal_gpio *g;
	struct sim s;
	int ev;

	memset(&s, 0, sizeof s);
	s.script = short_press;
	s.n = 2;
	s.latency = 200;
	g = sim_open(&s, 1, 1, 0);
	ck_assert_int_eq(catacal_gpio_wait(g, 1000, &ev, &d), CATACAL_OK);
	ck_assert_int_eq(ev, CATACAL_BUTTON_CLICK);
	ck_assert_uint_eq(s.now, 300); /* reported at the late wake-up */
	ck_assert_int_eq(catacal_gpio_wait(g, 1000, &ev, &d), CATACAL_OK);
	ck_assert_int_eq(ev, CATACAL_BUTTON_NONE);
	catacal_gpio_close(g);

	memset(&s, 0, sizeof s);
	s.script = bouncy_click;
	s.n = 8;
	s.latency = 200;
	g = sim_open(&s, 1, 1, 0);
	ck_assert_int_eq(catacal_gpio_wait(g, 2000, &ev, &d), CATACAL_OK);
	ck_assert_int_eq(ev, CATACAL_BUTTON_CLICK);
	ck_assert_int_eq(catacal_gpio_wait(g, 1000, &ev, &d), CATACAL_OK);
	ck_assert_int_eq(ev, CATACAL_BUTTON_NONE);
	catacal_gpio_close(g);

	/* a 20 ms glitch is still nothing */
	memset(&s, 0, sizeof s);
	s.script = (const struct step[]){{100, 1}, {120, 0}};
	s.n = 2;
	s.latency = 200;
	g = sim_open(&s, 1, 1, 0);
	ck_assert_int_eq(catacal_gpio_wait(g, 1000, &ev, &d), CATACAL_OK);
	ck_assert_int_eq(ev, CATACAL_BUTTON_NONE);
	catacal_gpio_close(g);
}
END_TEST

START_TEST(t_wait_led)
{
	int events = _i;
	struct catacal_diag d;
	struct catacal_gpio *g;
	struct sim s;
	int ev, i;

	/* SLOW while waiting: the LED changes exactly every 500 ms, and only then */
	memset(&s, 0, sizeof s);
	g = sim_open(&s, events, 1, 1);
	ck_assert_int_eq(s.nled, 1); /* off at open */
	ck_assert_int_eq(s.led_v[0], 0);
	s.nled = 0;
	ck_assert_int_eq(catacal_gpio_led(g, CATACAL_LED_SLOW, 0, &d), CATACAL_OK);
	ck_assert_int_eq(catacal_gpio_wait(g, 2600, &ev, &d), CATACAL_OK);
	ck_assert_int_eq(ev, CATACAL_BUTTON_NONE);
	ck_assert_int_eq(s.nled, 6);
	for (i = 0; i < 6; i++) {
		ck_assert_uint_eq(s.led_t[i], 500u * (uint32_t)i);
		ck_assert_int_eq(s.led_v[i], !(i & 1));
	}
	if (events)
		ck_assert_int_le(s.naps, 7); /* woke for the LED only */
	ck_assert_int_eq(catacal_gpio_led(g, CATACAL_LED_ON, 0, &d), CATACAL_OK);
	ck_assert_int_eq(s.led_v[s.nled - 1], 1);
	/* closing turns the LED off */
	catacal_gpio_close(g);
	ck_assert_int_eq(s.led_v[s.nled - 1], 0);

	/* an LED and no button: the loop just sleeps between changes */
	memset(&s, 0, sizeof s);
	g = sim_open(&s, events, 0, 1);
	s.nled = 0;
	ck_assert_int_eq(catacal_gpio_led(g, CATACAL_LED_CODE, 2, &d), CATACAL_OK);
	ck_assert_int_eq(catacal_gpio_wait(g, 1800, &ev, &d), CATACAL_OK);
	/* on 0, off 200, on 400, off 600, the pause, on again at 1800 (the next period) */
	ck_assert_int_eq(s.nled, 5);
	ck_assert_uint_eq(s.led_t[3], 600);
	ck_assert_uint_eq(s.led_t[4], 1800);
	ck_assert_uint_eq(s.now, 1800);
	ck_assert_int_eq(s.naps, 4);
	ck_assert_int_eq(catacal_gpio_button(g, &ev, &d), CATACAL_E_INVAL); /* no button */
	ck_assert_int_eq(catacal_gpio_led(g, CATACAL_LED_CODE, 0, &d), CATACAL_E_INVAL);
	ck_assert_int_eq(catacal_gpio_led(g, 99, 0, &d), CATACAL_E_INVAL);
	ck_assert_int_eq(catacal_gpio_wait(g, -2, &ev, &d), CATACAL_E_INVAL);
	ck_assert_int_eq(catacal_gpio_wait(NULL, 0, &ev, &d), CATACAL_E_INVAL);
	catacal_gpio_close(g);
	catacal_gpio_close(NULL);
}
END_TEST

/* ---- options and libgpiod's refusals --------------------------------------------------- */

START_TEST(t_gpio_options)
{
	static const struct {
		const char *field;
		int button, led, bias, poll, debounce;
		const char *bchip;
	} bad[] = {
		{"neither", -1, -1, 1, 10, 30, "gpiochip0"},
		{"button_line = -2", -2, 4, 1, 10, 30, "gpiochip0"},
		{"both line 4", 4, 4, 1, 10, 30, "gpiochip0"},
		{"button_bias = 9", 3, 4, 9, 10, 30, "gpiochip0"},
		{"poll_ms = 0", 3, 4, 1, 0, 30, "gpiochip0"},
		{"poll_ms = 101", 3, 4, 1, 101, 30, "gpiochip0"},
		{"debounce_ms = 0", 3, 4, 1, 10, 0, "gpiochip0"},
		{"no button_chip", 3, 4, 1, 10, 30, ""},
	};
	struct catacal_gpio_options o;
	struct catacal_gpio *g = NULL;
	struct catacal_diag d;
	size_t i;

	catacal_gpio_options_default(&o);
	ck_assert_str_eq(o.button_chip, "gpiochip0");
	ck_assert_int_eq(o.button_active_low, 1);
	ck_assert_int_eq(o.button_bias, CATACAL_GPIO_BIAS_PULL_UP);
	ck_assert_int_eq(o.poll_ms, 10);
	ck_assert_int_eq(catacal_gpio_options_check(&o, &d), CATACAL_E_GPIO_OPTIONS); /* no line */
	o.button_line = 17;
	ck_assert_int_eq(catacal_gpio_options_check(&o, &d), CATACAL_OK);
	o.led_chip = "gpiochip1";
	o.led_line = 17; /* same offset, other chip: fine */
	ck_assert_int_eq(catacal_gpio_options_check(&o, &d), CATACAL_OK);
	ck_assert_int_eq(catacal_gpio_options_check(NULL, &d), CATACAL_E_INVAL);
	for (i = 0; i < sizeof bad / sizeof bad[0]; i++) {
		catacal_gpio_options_default(&o);
		o.button_line = bad[i].button;
		o.led_line = bad[i].led;
		o.button_bias = bad[i].bias;
		o.poll_ms = bad[i].poll;
		o.button.debounce_ms = bad[i].debounce;
		o.button_chip = bad[i].bchip;
		ck_assert_int_eq(catacal_gpio_options_check(&o, &d), CATACAL_E_GPIO_OPTIONS);
		ck_assert_msg(strstr(d.msg, bad[i].field), "'%s' lacks '%s'", d.msg, bad[i].field);
		g = (struct catacal_gpio *)&d; /* not NULL: open must clear it */
		ck_assert_int_eq(catacal_gpio_open(&o, &g, &d), CATACAL_E_GPIO_OPTIONS);
		ck_assert_ptr_null(g);
	}
}
END_TEST

/* Real libgpiod: missing chips and lines are refused with the code and a message. */
START_TEST(t_gpio_refusals)
{
	struct catacal_gpio_options o;
	struct catacal_gpio *g;
	struct catacal_diag d;
	int rc;

	catacal_gpio_options_default(&o);
	o.button_chip = "catacal-no-such-chip";
	o.button_line = 3;
	rc = catacal_gpio_open(&o, &g, &d);
	ck_assert_int_eq(rc, CATACAL_E_GPIO_NO_CHIP);
	ck_assert_ptr_null(g);
	ck_assert_msg(strstr(d.msg, "button chip 'catacal-no-such-chip'"), "%s", d.msg);
	o.button_chip = "/dev/null"; /* exists, is no GPIO chip */
	ck_assert_int_eq(catacal_gpio_open(&o, &g, &d), CATACAL_E_GPIO_NO_CHIP);
	ck_assert_msg(strstr(d.msg, "not a GPIO character device"), "%s", d.msg);
	o.button_line = -1;
	o.led_line = 0;
	o.led_chip = "catacal-no-such-chip";
	ck_assert_int_eq(catacal_gpio_open(&o, &g, &d), CATACAL_E_GPIO_NO_CHIP);
	ck_assert(strstr(d.msg, "LED chip") != NULL);
	if (access("/dev/gpiochip0", F_OK) == 0) {
		/* a machine with a chip: a line far beyond its end is refused before any request */
		o.led_chip = "gpiochip0";
		o.led_line = 65535;
		ck_assert_int_eq(catacal_gpio_open(&o, &g, &d), CATACAL_E_GPIO_LINE);
		ck_assert_msg(strstr(d.msg, "LED line 65535"), "%s", d.msg);
	}
	ck_assert_int_eq(catacal_gpio_open(&o, NULL, &d), CATACAL_E_INVAL);
	ck_assert_int_eq(catacal_gpio_open(NULL, &g, &d), CATACAL_E_INVAL);
}
END_TEST

/* The catacal-gpio to test: CATACAL_GPIO_TOOL (make check-gpiod2's), or this build's. */
static const char *gpio_tool(void)
{
	static char path[512];
	const char *env = getenv("CATACAL_GPIO_TOOL");

	if (env && *env)
		return env;
	snprintf(path, sizeof path, "%s/bin/catacal-gpio", BUILD_DIR);
	return path;
}

/* The libgpiod API built in is the one asked for, and the library at run time is of it. */
START_TEST(t_gpio_library)
{
	const char *want = getenv("CATACAL_TEST_GPIOD_API");
	int api = 0;
	const char *v = catacal_gpio_library(&api);

	ck_assert_ptr_nonnull(v);
	printf("gpio: built for libgpiod API v%d, runs with libgpiod %s\n", api, v);
	ck_assert_msg(api == 1 || api == 2, "API %d", api);
	ck_assert_msg(v[0] == '0' + api && v[1] == '.', "API v%d but library version '%s'", api, v);
	ck_assert_ptr_eq(catacal_gpio_library(NULL), v);
	if (want && *want)
		ck_assert_msg(api == atoi(want), "CATACAL_TEST_GPIOD_API=%s, built for API v%d", want,
		              api);
}
END_TEST

/* The bring-up tool fails cleanly where there is no chip, and checks its options. */
START_TEST(t_gpio_tool)
{
	static const struct {
		const char *args, *needle;
	} bad[] = {
		{"", "give --button, --led or both"},
		{"--button 3 --chip catacal-no-such-chip", "button chip 'catacal-no-such-chip'"},
		{"--led 3 --led-chip /dev/null", "not a GPIO character device"},
		{"--led 3 --mode code0", "--mode: 0 is out of range"},
		{"--led 3 --mode disco", "'disco' is not off, on"},
		{"--button 3 --bias sideways", "'sideways' is not pull-up"},
		{"--button 3 --debounce 0", "--debounce: 0 is out of range"},
		{"--button 3 --led 3", "both line 3 of gpiochip0"},
	};
	size_t i;

	for (i = 0; i < sizeof bad / sizeof bad[0]; i++) {
		char *out;
		int rc = tu_run(&out, "'%s' %s", gpio_tool(), bad[i].args);

		ck_assert_msg(rc == 1 && strstr(out, bad[i].needle) && strstr(out, "catacal-gpio: "),
		              "'%s': %d '%s' lacks '%s'", bad[i].args, rc, out, bad[i].needle);
		free(out);
	}
}
END_TEST

/*
 * Hardware loopback (CATACAL_TEST_GPIO=chip:out:in, the output wired to the input): the
 * LED line drives the button line. Not run without it.
 */
START_TEST(t_gpio_loopback)
{
	const char *spec = getenv("CATACAL_TEST_GPIO");
	char chip[128];
	int out, in, level, ev, clicks = 0, i;
	struct catacal_gpio_options o;
	struct catacal_gpio *g;
	struct catacal_diag d;

	ck_assert_ptr_nonnull(spec);
	ck_assert_msg(sscanf(spec, "%127[^:]:%d:%d", chip, &out, &in) == 3,
	              "CATACAL_TEST_GPIO='%s' is not chip:out:in", spec);
	catacal_gpio_options_default(&o);
	o.button_chip = o.led_chip = chip;
	o.button_line = in;
	o.led_line = out;
	o.button_active_low = 0;
	o.button_bias = CATACAL_GPIO_BIAS_AS_IS;
	o.consumer = "catacal-test";
	ck_assert_msg(catacal_gpio_open(&o, &g, &d) == CATACAL_OK, "%s", d.msg);
	printf("gpio loopback on %s %d -> %d: %s\n", chip, out, in,
	       catacal_gpio_has_events(g) ? "edge events" : "sampling");
	for (i = 0; i < 4; i++) {
		ck_assert_int_eq(catacal_gpio_led(g, i & 1 ? CATACAL_LED_ON : CATACAL_LED_OFF, 0, &d),
		                 CATACAL_OK);
		usleep(2000);
		ck_assert_int_eq(catacal_gpio_button(g, &level, &d), CATACAL_OK);
		ck_assert_msg(level == (i & 1), "LED %d, button reads %d: is %d wired to %d?", i & 1,
		              level, out, in);
	}
	/* 200 ms blinks on the wire are clicks for the debouncer */
	ck_assert_int_eq(catacal_gpio_led(g, CATACAL_LED_CODE, 3, &d), CATACAL_OK);
	for (i = 0; i < 10 && clicks < 3; i++) {
		ck_assert_int_eq(catacal_gpio_wait(g, 1000, &ev, &d), CATACAL_OK);
		clicks += ev == CATACAL_BUTTON_CLICK;
	}
	ck_assert_int_eq(clicks, 3);
	catacal_gpio_close(g);
}
END_TEST

/* ---- a kernel GPIO chip: gpio-sim (make check-vm) ------------------------------------------ */

static char ks_dir[256], ks_chip[128];

static void ks_env(void)
{
	const char *spec = getenv("CATACAL_TEST_GPIO_SIM");

	ck_assert_ptr_nonnull(spec);
	ck_assert_msg(sscanf(spec, "%255[^:]:%127s", ks_dir, ks_chip) == 2,
	              "CATACAL_TEST_GPIO_SIM='%s' is not dir:chip", spec);
}

/* Write @p text to sysfs or configfs file dir/@p name (dir "" for an absolute name). */
static void ks_write(const char *dir, const char *name, const char *text)
{
	char path[512];
	FILE *f;

	snprintf(path, sizeof path, "%s%s%s", dir, *dir ? "/" : "", name);
	f = fopen(path, "w");
	ck_assert_msg(f != NULL, "%s: %s", path, strerror(errno));
	ck_assert_msg(fputs(text, f) >= 0 && fclose(f) == 0, "writing '%s' to %s failed", text,
	              path);
}

/* Line @p line's value as the chip sees it (sim_gpioN/value: 0 or 1). */
static int ks_value(int line)
{
	char path[512], buf[8] = "";
	FILE *f;

	snprintf(path, sizeof path, "%s/sim_gpio%d/value", ks_dir, line);
	f = fopen(path, "r");
	ck_assert_msg(f != NULL, "%s: %s", path, strerror(errno));
	ck_assert(fgets(buf, sizeof buf, f) != NULL);
	fclose(f);
	return atoi(buf);
}

/* The button line's input level from outside: pressed (1) is low (active low). */
static void ks_press(int pressed)
{
	ks_write(ks_dir, "sim_gpio0/pull", pressed ? "pull-down" : "pull-up");
}

static void ks_options(struct catacal_gpio_options *o)
{
	catacal_gpio_options_default(o);
	o->button_chip = o->led_chip = ks_chip;
	o->button_line = 0;
	o->led_line = 1;
	o->consumer = "catacal-check";
}

static void ms_sleep(int ms)
{
	struct timespec ts = {ms / 1000, (long)(ms % 1000) * 1000000L};

	nanosleep(&ts, NULL);
}

/* Levels both ways: the button read through libgpiod, the LED seen by the chip. */
START_TEST(t_sim_levels)
{
	struct catacal_gpio_options o;
	struct catacal_gpio *g;
	struct catacal_diag d;
	int pressed, i;

	ks_env();
	ks_options(&o);
	ck_assert_msg(catacal_gpio_open(&o, &g, &d) == CATACAL_OK, "%s", d.msg);
	ck_assert_int_eq(catacal_gpio_has_events(g), 1); /* gpio-sim has edge interrupts */
	ck_assert_int_eq(ks_value(1), 0);               /* the LED starts off */
	for (i = 0; i < 4; i++) {
		ks_press(i & 1);
		ck_assert_int_eq(catacal_gpio_button(g, &pressed, &d), CATACAL_OK);
		ck_assert_msg(pressed == (i & 1), "pull %s: pressed = %d", i & 1 ? "down" : "up",
		              pressed);
		ck_assert_int_eq(catacal_gpio_led(g, i & 1 ? CATACAL_LED_ON : CATACAL_LED_OFF, 0, &d),
		                 CATACAL_OK);
		ck_assert_int_eq(ks_value(1), i & 1);
	}
	catacal_gpio_led(g, CATACAL_LED_ON, 0, &d);
	catacal_gpio_close(g); /* turns the LED off before it lets go */
	ck_assert_int_eq(ks_value(1), 0);
	/* the other polarities: LED lit by a low line, button pressed when high */
	o.led_active_low = 1;
	o.button_active_low = 0;
	o.button_bias = CATACAL_GPIO_BIAS_PULL_DOWN;
	ck_assert_msg(catacal_gpio_open(&o, &g, &d) == CATACAL_OK, "%s", d.msg);
	ck_assert_int_eq(ks_value(1), 1); /* off = high */
	ck_assert_int_eq(catacal_gpio_led(g, CATACAL_LED_ON, 0, &d), CATACAL_OK);
	ck_assert_int_eq(ks_value(1), 0);
	ks_write(ks_dir, "sim_gpio0/pull", "pull-up");
	ck_assert_int_eq(catacal_gpio_button(g, &pressed, &d), CATACAL_OK);
	ck_assert_int_eq(pressed, 1);
	catacal_gpio_close(g);
	ks_press(0);
}
END_TEST

static long long mono_ms(void)
{
	struct timespec ts;

	clock_gettime(CLOCK_MONOTONIC, &ts);
	return (long long)ts.tv_sec * 1000 + ts.tv_nsec / 1000000;
}

/*
 * Edges: a child process presses the button through the sim's pull attribute with the
 * timings of @p script (ms of each level, starting pressed) and reports, through @p fd,
 * how long each level really lasted; the parent waits for events.
 */
static pid_t ks_script(const int *script, int n, int fd)
{
	pid_t pid = fork();
	long long t[17];
	int i;

	ck_assert_int_ge(pid, 0);
	if (pid)
		return pid;
	ms_sleep(100);
	for (i = 0; i < n; i++) {
		ks_press(!(i & 1));
		t[i] = mono_ms();
		ms_sleep(script[i]);
	}
	ks_press(0);
	t[n] = mono_ms();
	for (i = 0; i < n; i++) {
		int d = (int)(t[i + 1] - t[i]);

		if (write(fd, &d, sizeof d) != (ssize_t)sizeof d)
			_exit(1);
	}
	_exit(0);
}

static const struct {
	const char *what;
	int script[16], n;
	int ev; /* the one event expected */
} ks_presses[] = {
	{"click", {150}, 1, CATACAL_BUTTON_CLICK},
	/* 2 ms bounces at both ends of a 200 ms press: one click */
	{"bouncing click", {2, 2, 2, 2, 200, 2, 2}, 7, CATACAL_BUTTON_CLICK},
	{"long press", {900}, 1, CATACAL_BUTTON_LONG},
};

START_TEST(t_sim_edges)
{
	struct catacal_gpio_options o;
	struct catacal_gpio *g;
	struct catacal_diag d;
	int ev, n, status, fds[2], attempt, i, late;
	pid_t pid;

	ks_env();
	ks_press(0);
	ks_options(&o);
	o.button.long_press_ms = 600;
	ck_assert_msg(catacal_gpio_open(&o, &g, &d) == CATACAL_OK, "%s", d.msg);
	/*
	 * The emulated guest sometimes runs the presser tens of ms late: a 2 ms bounce that
	 * lasted 30 ms is a press of its own. Such a run is not a test of the lines: it is
	 * done again (up to 5 times), the levels' real lengths printed.
	 */
	for (attempt = 0;; attempt++) {
		ck_assert_int_eq(pipe(fds), 0);
		pid = ks_script(ks_presses[_i].script, ks_presses[_i].n, fds[1]);
		close(fds[1]);
		n = 0;
		for (;;) {
			/* up to 3 s for the event; then 1.2 s of quiet: the script has ended */
			ck_assert_msg(catacal_gpio_wait(g, n ? 1200 : 3000, &ev, &d) == CATACAL_OK,
			              "%s", d.msg);
			if (ev == CATACAL_BUTTON_NONE)
				break;
			if (ev == ks_presses[_i].ev)
				n++;
			else
				n += 100; /* a wrong kind of event */
		}
		ck_assert_int_eq(waitpid(pid, &status, 0), pid);
		ck_assert(WIFEXITED(status) && WEXITSTATUS(status) == 0);
		printf("gpio-sim %s, attempt %d: levels lasted", ks_presses[_i].what, attempt + 1);
		for (i = 0, late = 0; i < ks_presses[_i].n; i++) {
			int dur;

			ck_assert(read(fds[0], &dur, sizeof dur) == (ssize_t)sizeof dur);
			printf(" %d", dur);
			/* late enough to change what the debouncer sees: a bounce (< 30 ms) that
			 * held 25 ms, a click that became a hold (long_press_ms 600) */
			late |= (ks_presses[_i].script[i] < 30 && dur >= 25) ||
			        (ks_presses[_i].script[i] < 500 && dur >= 500);
		}
		close(fds[0]);
		printf(" ms: %d event%s%s\n", n, n == 1 ? "" : "s", late ? " (the presser was late)" : "");
		fflush(stdout);
		if (!late || attempt == 4)
			break;
	}
	ck_assert_msg(!late, "%s: the presser was late 5 times", ks_presses[_i].what);
	ck_assert_msg(n == 1, "%s: %d events (100 per wrong kind)", ks_presses[_i].what, n);
	catacal_gpio_close(g);
}
END_TEST

/* A line another program holds is refused with E_GPIO_BUSY, naming that program. */
START_TEST(t_sim_busy)
{
	struct catacal_gpio_options o, other;
	struct catacal_gpio *g, *h;
	struct catacal_diag d;

	ks_env();
	ks_options(&o);
	other = o;
	other.consumer = "the-other-one";
	other.button_line = -1; /* holds the LED only */
	ck_assert_msg(catacal_gpio_open(&other, &h, &d) == CATACAL_OK, "%s", d.msg);
	ck_assert_int_eq(catacal_gpio_open(&o, &g, &d), CATACAL_E_GPIO_BUSY);
	ck_assert_ptr_null(g);
	ck_assert_msg(strstr(d.msg, "LED line 1") && strstr(d.msg, "'the-other-one'"), "%s", d.msg);
	/* the refused request released the button it had taken: it can be taken again */
	o.led_line = -1;
	ck_assert_msg(catacal_gpio_open(&o, &g, &d) == CATACAL_OK, "%s", d.msg);
	catacal_gpio_close(g);
	/* and a line beyond the chip's end */
	o.button_line = 4096;
	ck_assert_int_eq(catacal_gpio_open(&o, &g, &d), CATACAL_E_GPIO_LINE);
	ck_assert_msg(strstr(d.msg, "has lines 0 .. "), "%s", d.msg);
	catacal_gpio_close(h);
}
END_TEST

/* The chip removed (live = 0) while the lines are held: the wait fails, cleanly; back. */
START_TEST(t_sim_removed)
{
	const char *live = getenv("CATACAL_TEST_GPIO_SIM_LIVE");
	struct catacal_gpio_options o;
	struct catacal_gpio *g;
	struct catacal_diag d;
	int ev, rc, i;

	ks_env();
	ck_assert_ptr_nonnull(live);
	ks_options(&o);
	ck_assert_msg(catacal_gpio_open(&o, &g, &d) == CATACAL_OK, "%s", d.msg);
	ck_assert_int_eq(catacal_gpio_led(g, CATACAL_LED_FAST, 0, &d), CATACAL_OK);
	ks_write("", live, "0");
	for (i = 0, rc = CATACAL_OK; i < 10 && rc == CATACAL_OK; i++)
		rc = catacal_gpio_wait(g, 300, &ev, &d);
	ck_assert_msg(rc == CATACAL_E_GPIO, "wait on a removed chip: %d '%s'", rc, d.msg);
	printf("gpio-sim removed: %s\n", d.msg);
	catacal_gpio_close(g);
	ck_assert_int_eq(catacal_gpio_open(&o, &g, &d), CATACAL_E_GPIO_NO_CHIP);
	ks_write("", live, "1");
	/* a new device, possibly another gpiochipN: the label finds it */
	ck_assert_msg(catacal_gpio_open(&o, &g, &d) == CATACAL_OK, "%s", d.msg);
	catacal_gpio_close(g);
}
END_TEST

Suite *catacal_suite_gpio(void);
Suite *catacal_suite_gpio(void)
{
	Suite *s = suite_create("gpio");
	TCase *tc = tu_tcase("button", 30);

	tcase_add_test(tc, t_button_scripts);
	tcase_add_test(tc, t_button_random);
	tcase_add_test(tc, t_button_next_ms);
	tcase_add_test(tc, t_button_options);
	tcase_add_test(tc, t_led_patterns);
	suite_add_tcase(s, tc);
	tc = tu_tcase("wait", 10);
	tcase_add_loop_test(tc, t_wait_button, 0, 2);
	tcase_add_loop_test(tc, t_wait_led, 0, 2);
	tcase_add_test(tc, t_wait_late);
	suite_add_tcase(s, tc);
	tc = tu_tcase("lines", 10);
	tcase_add_test(tc, t_gpio_options);
	tcase_add_test(tc, t_gpio_refusals);
	tcase_add_test(tc, t_gpio_tool);
	tcase_add_test(tc, t_gpio_library);
	suite_add_tcase(s, tc);
	if (getenv("CATACAL_TEST_GPIO_SIM")) {
		tc = tu_tcase("sim", 30);
		tcase_add_test(tc, t_sim_levels);
		tcase_add_loop_test(tc, t_sim_edges, 0, sizeof ks_presses / sizeof ks_presses[0]);
		tcase_add_test(tc, t_sim_busy);
		if (getenv("CATACAL_TEST_GPIO_SIM_LIVE"))
			tcase_add_test(tc, t_sim_removed);
		suite_add_tcase(s, tc);
	}
	if (getenv("CATACAL_TEST_GPIO")) {
		tc = tu_tcase("hardware", 30);
		tcase_add_test(tc, t_gpio_loopback);
		suite_add_tcase(s, tc);
	}
	return s;
}
