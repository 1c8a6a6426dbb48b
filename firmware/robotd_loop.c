/*
 * catacal-robotd's loop: the LED says what the daemon does, the button (or a signal)
 * starts a job, a job runs on a worker thread so that the LED keeps blinking meanwhile.
 *
 * LED patterns (gpio.h):
 *   heartbeat       idle, a calibration is installed
 *   slow blink      idle, nothing installed yet (or the installed set is damaged)
 *   fast blink      busy: calibrating or reverting
 *   on              the job succeeded (for result_s seconds)
 *   n blinks, pause the job failed at stage n (enum robotd_stage; for result_s seconds)
 */
#include <errno.h>
#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "gpio_io.h"
#include "catacal/robotd.h"

/* ---- the real clock -------------------------------------------------------------------------- */

static void real_sleep_ms(void *ctx, int ms)
{
	struct timespec ts;

	(void)ctx;
	ts.tv_sec = ms / 1000;
	ts.tv_nsec = (long)(ms % 1000) * 1000000L;
	nanosleep(&ts, NULL); /* a signal ends it early: the loop looks at the flags then */
}

struct robotd_clock robotd_clock_real(void)
{
	struct robotd_clock c = {NULL, catacal__gpio_now_ms, real_sleep_ms};

	return c;
}

/* ---- the loop ------------------------------------------------------------------------------ */

static const char *const led_names[] = {"off",	      "on",	   "slow blink",
					"fast blink", "heartbeat", "blink code"};

struct state {
	struct robotd_loop *l;
	int mode, code; /* the LED pattern shown */
	int running;	/* a job runs */
	int showing;	/* a result pattern is shown since shown_at */
	uint32_t shown_at;
};

static int set_led(struct state *s, int mode, int code)
{
	struct catacal_diag diag;

	if (s->mode == mode && s->code == code)
		return 0; /* restarting a pattern would break its rhythm */
	s->mode = mode;
	s->code = code;
	if (!s->l->gpio)
		return 0;
	if (catacal_gpio_led(s->l->gpio, mode, code, &diag)) {
		robotd_log(s->l->log, ROBOTD_ERR, "LED (%s): %s", led_names[mode], diag.msg);
		return -1;
	}
	return 0;
}

static int idle_led(struct state *s)
{
	s->showing = 0;
	return set_led(s, s->l->installed ? CATACAL_LED_HEARTBEAT : CATACAL_LED_SLOW, 0);
}

/* A job has ended: show how, for result_s seconds. */
static int finished(struct state *s, uint32_t now)
{
	struct robotd_loop *l = s->l;
	const struct robotd_outcome *o = &l->last;

	s->running = 0;
	l->jobs_done++;
	if (o->stage == ROBOTD_STAGE_OK && o->gen[0])
		l->installed = 1;
	s->showing = 1;
	s->shown_at = now;
	if (o->stage == ROBOTD_STAGE_OK)
		return set_led(s, CATACAL_LED_ON, 0);
	if (o->stage == ROBOTD_STAGE_STOPPED)
		return set_led(s, CATACAL_LED_OFF, 0);
	return set_led(s, CATACAL_LED_CODE, o->stage);
}

/* Start a job: 0 started, 1 it could not start (shown as its failure), -1 the LED failed. */
static int start(struct state *s, int kind, const char *why, uint32_t now)
{
	struct robotd_loop *l = s->l;

	robotd_log(l->log, ROBOTD_INFO, "%s: %s", why,
		   kind == ROBOTD_JOB_CALIBRATE ? "calibrating" : "reverting");
	if (l->jobs.start(l->jobs.ctx, kind) != 0) {
		memset(&l->last, 0, sizeof l->last);
		l->last.kind = kind;
		l->last.stage =
		    kind == ROBOTD_JOB_CALIBRATE ? ROBOTD_STAGE_CAMERA : ROBOTD_STAGE_REVERT;
		l->last.rc = CATACAL_E_NOMEM;
		snprintf(l->last.msg, sizeof l->last.msg,
			 "the job could not start (no memory "
			 "or threads left?)");
		robotd_log(l->log, ROBOTD_ERR, "%s", l->last.msg);
		return finished(s, now) ? -1 : 1;
	}
	s->running = 1;
	return set_led(s, CATACAL_LED_FAST, 0);
}

static const char *event_name(int ev)
{
	return ev == CATACAL_BUTTON_CLICK ? "click" : "long press";
}

int robotd_loop_run(struct robotd_loop *l)
{
	struct state s;
	struct catacal_diag diag;
	int tick = l->tick_ms > 0 ? l->tick_ms : 100, stop_logged = 0, rc = 0;

	memset(&s, 0, sizeof s);
	s.l = l;
	s.mode = -1;
	memset(&l->last, 0, sizeof l->last);
	if (idle_led(&s))
		return -1;
	if (l->once) {
		rc = start(&s, l->once, l->once == ROBOTD_JOB_CALIBRATE ? "--once" : "--revert",
			   l->clock.now_ms(l->clock.ctx));
		if (rc) {
			set_led(&s, CATACAL_LED_OFF, 0);
			return rc;
		}
	}
	for (;;) {
		int ev = CATACAL_BUTTON_NONE;
		uint32_t now;

		if (l->gpio) {
			if (catacal_gpio_wait(l->gpio, tick, &ev, &diag)) {
				robotd_log(l->log, ROBOTD_ERR,
					   "%s: the GPIO lines are gone, stopping", diag.msg);
				rc = -1;
				if (!s.running)
					break;
				l->gpio = NULL; /* wait for the job without the lines */
			}
		} else {
			l->clock.sleep_ms(l->clock.ctx, tick);
		}
		now = l->clock.now_ms(l->clock.ctx);

		if (s.running) {
			if (ev != CATACAL_BUTTON_NONE)
				robotd_log(l->log, ROBOTD_INFO, "%s ignored: busy", event_name(ev));
			if (l->flags->calibrate || l->flags->revert) {
				robotd_log(l->log, ROBOTD_INFO, "%s ignored: busy",
					   l->flags->calibrate ? "SIGUSR1" : "SIGUSR2");
				l->flags->calibrate = l->flags->revert = 0;
			}
			if (l->flags->stop && !stop_logged) {
				robotd_log(l->log, ROBOTD_NOTICE,
					   "stopping once the current step has ended");
				stop_logged = 1;
			}
			if (!l->jobs.poll(l->jobs.ctx, &l->last))
				continue;
			if (finished(&s, now))
				rc = -1;
			if (l->once || l->flags->stop || rc)
				break;
			continue;
		}
		if (l->flags->stop)
			break;
		if (ev == CATACAL_BUTTON_CLICK || l->flags->calibrate) {
			const char *why = ev == CATACAL_BUTTON_CLICK ? "click" : "SIGUSR1";

			l->flags->calibrate = 0;
			if (start(&s, ROBOTD_JOB_CALIBRATE, why, now) < 0)
				return -1;
			continue;
		}
		if (ev == CATACAL_BUTTON_LONG || l->flags->revert) {
			const char *why = ev == CATACAL_BUTTON_LONG ? "long press" : "SIGUSR2";

			l->flags->revert = 0;
			if (start(&s, ROBOTD_JOB_REVERT, why, now) < 0)
				return -1;
			continue;
		}
		if (s.showing && now - s.shown_at >= (uint32_t)l->cfg->result_s * 1000u &&
		    idle_led(&s))
			return -1;
	}
	set_led(&s, CATACAL_LED_OFF, 0);
	if (rc)
		return rc;
	if (l->once)
		return l->last.stage == ROBOTD_STAGE_OK ? 0 : 1;
	return 0;
}

/* ---- the worker thread ----------------------------------------------------------------------- */

struct robotd_worker {
	const struct robotd_config *cfg;
	const struct robotd_job_options *opt;
	pthread_t thread;
	pthread_mutex_t mu;
	int kind;    /* the job; set before the thread starts */
	int started; /* a thread was created and not joined */
	int done;    /* under mu: the job has ended, out is valid */
	struct robotd_outcome out;
};

static void *worker_main(void *arg)
{
	struct robotd_worker *w = arg;
	struct robotd_outcome out;

	if (w->kind == ROBOTD_JOB_CALIBRATE)
		robotd_calibrate(w->cfg, w->opt, &out);
	else
		robotd_revert(w->cfg, w->opt, &out);
	pthread_mutex_lock(&w->mu);
	w->out = out;
	w->done = 1;
	pthread_mutex_unlock(&w->mu);
	return NULL;
}

static int worker_start(void *ctx, int kind)
{
	struct robotd_worker *w = ctx;
	sigset_t all, old;
	int rc;

	if (w->started)
		return -1;
	w->kind = kind;
	w->done = 0;
	/* the signals stay with the main thread, whose handlers set the flags */
	sigfillset(&all);
	pthread_sigmask(SIG_SETMASK, &all, &old);
	rc = pthread_create(&w->thread, NULL, worker_main, w);
	pthread_sigmask(SIG_SETMASK, &old, NULL);
	if (rc)
		return -1;
	w->started = 1;
	return 0;
}

static int worker_poll(void *ctx, struct robotd_outcome *out)
{
	struct robotd_worker *w = ctx;
	int done;

	if (!w->started)
		return 0;
	pthread_mutex_lock(&w->mu);
	done = w->done;
	if (done)
		*out = w->out;
	pthread_mutex_unlock(&w->mu);
	if (done) {
		pthread_join(w->thread, NULL);
		w->started = 0;
	}
	return done;
}

struct robotd_worker *robotd_worker_new(const struct robotd_config *c,
					const struct robotd_job_options *o)
{
	struct robotd_worker *w = calloc(1, sizeof *w);

	if (!w)
		return NULL;
	w->cfg = c;
	w->opt = o;
	if (pthread_mutex_init(&w->mu, NULL)) {
		free(w);
		return NULL;
	}
	return w;
}

void robotd_worker_free(struct robotd_worker *w)
{
	if (!w)
		return;
	if (w->started)
		pthread_join(w->thread, NULL);
	pthread_mutex_destroy(&w->mu);
	free(w);
}

struct robotd_jobs robotd_worker_jobs(struct robotd_worker *w)
{
	struct robotd_jobs j = {w, worker_start, worker_poll};

	return j;
}
