/*
 * catacal-vm-gpio: the button presser and the LED watcher of the check-vm GPIO cases, on a
 * gpio-sim chip (test code for the VM only). Times are CLOCK_REALTIME milliseconds, the
 * clock of catacal-robotd's log stamps.
 *
 *   catacal-vm-gpio now                     print the time (ms)
 *   catacal-vm-gpio press PULL MS...        press the button (active low: "pull-down" into
 *                                           the sim's sim_gpioN/pull file PULL) and release
 *                                           it, alternately, for each MS; ends released.
 *                                           "press PULL 2 2 2 2 200 2 2" is a bouncing press.
 *                                           Prints how long each level lasted; exit 3 if
 *                                           the guest ran the presser so late that the
 *                                           press is not the one asked for: a bounce
 *                                           (< 30 ms) held 25 ms, or a level asked < 500
 *                                           ms held 500 (the long presses tested are
 *                                           600 ms and more)
 *   catacal-vm-gpio watch VALUE OUT         sample the sim's sim_gpioN/value file VALUE
 *                                           every 1 ms and write "t level t_prev" to OUT
 *                                           at start and at every change, until SIGTERM:
 *                                           the change happened in (t_prev, t], t_prev the
 *                                           sample before (more than 1 ms before when the
 *                                           sampler was not scheduled in time)
 *   catacal-vm-gpio logtime LOG TEXT [N]    the time of the Nth (default 1st) line of LOG
 *                                           (catacal-robotd's) that contains TEXT; exit 1
 *                                           if there is none
 *   catacal-vm-gpio pattern OUT FROM TO MODE [CODE [TOL_MS [OUTLIERS]]]
 *                                           exit 0 iff the LED in OUT showed pattern MODE
 *                                           (off, on, slow, fast, heartbeat, code) between
 *                                           FROM and TO: a constant level for off and on,
 *                                           else at least 3 whole intervals (for a code:
 *                                           two cycles' worth, so that the window holds a
 *                                           whole one between two pauses) whose levels
 *                                           follow catacal_led_pattern()'s cycle, whose
 *                                           lengths' errors (beyond the sampler's own
 *                                           uncertainty) have a median <= TOL_MS / 2, are
 *                                           <= TOL_MS (default 50) but for at most
 *                                           OUTLIERS percent of them (default 25), and
 *                                           none > 250 ms (every pattern differs from the
 *                                           others by more: 3 blinks are not 4); prints
 *                                           the largest, median and mean error
 */
#include <errno.h>
#include <fcntl.h>
#include <signal.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#include "catacal/button.h"

static long long now_ms(void)
{
	struct timespec ts;

	clock_gettime(CLOCK_REALTIME, &ts);
	return (long long)ts.tv_sec * 1000 + ts.tv_nsec / 1000000;
}

static void sleep_ms(int ms)
{
	struct timespec ts = {ms / 1000, (long)(ms % 1000) * 1000000L};

	while (nanosleep(&ts, &ts) != 0 && errno == EINTR)
		;
}

static int die(const char *fmt, const char *arg)
{
	fprintf(stderr, "catacal-vm-gpio: ");
	fprintf(stderr, fmt, arg);
	fprintf(stderr, "\n");
	return 2;
}

static int cmd_press(const char *pull, int n, char **ms)
{
	int fd = open(pull, O_WRONLY), i, late = 0;
	long long t[64];

	if (fd < 0)
		return die("%s: cannot open", pull);
	if (n > 63)
		return die("%s: too many levels", pull);
	for (i = 0; i <= n; i++) {
		/* pressed on even steps; the last step (i == n) releases */
		const char *v = (i & 1) || i == n ? "pull-up" : "pull-down";

		if (pwrite(fd, v, strlen(v), 0) < 0) {
			close(fd);
			return die("%s: write failed", pull);
		}
		t[i] = now_ms();
		if (i < n)
			sleep_ms(atoi(ms[i]));
	}
	close(fd);
	printf("press: levels lasted");
	for (i = 0; i < n; i++) {
		printf(" %lld", t[i + 1] - t[i]);
		late |= (atoi(ms[i]) < 30 && t[i + 1] - t[i] >= 25) ||
		        (atoi(ms[i]) < 500 && t[i + 1] - t[i] >= 500);
	}
	printf(" ms%s\n", late ? " (late)" : "");
	return late ? 3 : 0;
}

static volatile sig_atomic_t stop;

static void on_term(int sig)
{
	(void)sig;
	stop = 1;
}

static int cmd_watch(const char *value, const char *out)
{
	int fd = open(value, O_RDONLY), last = -1;
	long long samples = 0, t0 = now_ms(), prev = t0, late = 0;
	FILE *f = fopen(out, "w");
	struct sigaction sa;

	if (fd < 0 || !f)
		return die("%s: cannot open", fd < 0 ? value : out);
	memset(&sa, 0, sizeof sa);
	sa.sa_handler = on_term;
	sigaction(SIGTERM, &sa, NULL);
	sigaction(SIGINT, &sa, NULL);
	while (!stop) {
		char buf[8];
		ssize_t r = pread(fd, buf, sizeof buf, 0);
		long long t;
		int level;

		if (r <= 0) { /* the chip went away (live = 0): wait for it to come back */
			close(fd);
			while (!stop && (fd = open(value, O_RDONLY)) < 0)
				sleep_ms(5);
			if (fd >= 0)
				continue;
			break;
		}
		samples++;
		level = buf[0] == '1';
		t = now_ms();
		if (t - prev > 5)
			late++;
		if (level != last) {
			fprintf(f, "%lld %d %lld\n", t, level, prev);
			fflush(f);
			last = level;
		}
		prev = t;
		sleep_ms(1);
	}
	fprintf(f, "# %lld samples in %lld ms, %lld more than 5 ms after the one before\n",
	        samples, now_ms() - t0, late);
	fclose(f);
	if (fd >= 0)
		close(fd);
	return 0;
}

static int cmd_logtime(const char *log, const char *text, int nth)
{
	char line[1200];
	FILE *f = fopen(log, "r");

	if (!f)
		return die("%s: cannot open", log);
	while (fgets(line, sizeof line, f)) {
		struct tm tm;
		int ms;

		if (!strstr(line, text) || --nth > 0)
			continue;
		memset(&tm, 0, sizeof tm);
		if (sscanf(line, "%d-%d-%d %d:%d:%d.%d", &tm.tm_year, &tm.tm_mon, &tm.tm_mday,
		           &tm.tm_hour, &tm.tm_min, &tm.tm_sec, &ms) != 7)
			continue;
		tm.tm_year -= 1900;
		tm.tm_mon -= 1;
		tm.tm_isdst = -1;
		printf("%lld\n", (long long)mktime(&tm) * 1000 + ms); /* the log is local time */
		fclose(f);
		return 0;
	}
	fclose(f);
	return 1;
}

struct seg {
	int level, ms;
};

static int cmd_pattern(int argc, char **argv)
{
	static const char *const names[] = {"off", "on", "slow", "fast", "heartbeat", "code"};
	long long from = atoll(argv[3]), to = atoll(argv[4]), t[4096], unc[4096];
	int lv[4096], n = 0, mode = -1, code = argc > 6 ? atoi(argv[6]) : 0;
	int tol = argc > 7 ? atoi(argv[7]) : 50, outl = argc > 8 ? atoi(argv[8]) : 25;
	int level_at_from = -1, i, k, best_k = -1, best_out = 0;
	double best_max = 1e30, best_sum = 0, best_med = 0;
	struct seg exp[32];
	int nexp = 0, nfull;
	uint32_t tt = 0, period;
	FILE *f = fopen(argv[2], "r");
	char line[64];

	for (i = 0; i < 6; i++)
		if (strcmp(argv[5], names[i]) == 0)
			mode = i;
	if (mode < 0)
		return die("no LED mode '%s'", argv[5]);
	if (!f)
		return die("%s: cannot open", argv[2]);
	while (fgets(line, sizeof line, f) && n < 4096) {
		long long ti, tp;
		int l;

		if (sscanf(line, "%lld %d %lld", &ti, &l, &tp) != 3)
			continue;
		if (ti <= from)
			level_at_from = l;
		else if (ti < to) {
			t[n] = ti;
			unc[n] = ti - tp;
			lv[n++] = l;
		}
	}
	fclose(f);
	if (mode == CATACAL_LED_OFF || mode == CATACAL_LED_ON) {
		int want = mode == CATACAL_LED_ON;

		printf("%s from %lld to %lld (%lld ms): level %d at the start, %d changes\n",
		       names[mode], from, to, to - from, level_at_from, n);
		return level_at_from == want && n == 0 ? 0 : 1;
	}
	/* one period of the expected pattern (periods as catacal/button.h lists them), as
	 * the segments catacal_led_pattern() gives */
	period = mode == CATACAL_LED_FAST ? 200 : mode == CATACAL_LED_CODE ? 400 * code + 1000 : 1000;
	while (tt < period && nexp < 32) {
		int32_t next;
		int l = catacal_led_pattern(mode, code, tt, &next);

		if (next < 0)
			return die("mode %s has no period", argv[5]);
		exp[nexp].level = l;
		exp[nexp++].ms = (int)next;
		tt += (uint32_t)next;
	}
	nfull = n - 1; /* intervals between changes inside the window */
	if (nfull < 3 || (mode == CATACAL_LED_CODE && nfull < 2 * nexp)) {
		printf("%s: only %d whole intervals between %lld and %lld (%d needed)\n",
		       names[mode], nfull, from, to, mode == CATACAL_LED_CODE ? 2 * nexp : 3);
		return 1;
	}
	/* the alignment with the expected cycle that fits best (fewest outliers, then the
	 * smallest largest error); an interval's error is what remains beyond the uncertainty
	 * of its two ends */
	for (k = 0; k < nexp; k++) {
		double mx = 0, sum = 0, sorted[4096];
		int out = 0, j;

		for (i = 0; i < nfull; i++) {
			const struct seg *e = &exp[(k + i) % nexp];
			double d = (double)(t[i + 1] - t[i]), u = (double)(unc[i] + unc[i + 1]);

			if (lv[i] != e->level) {
				mx = 1e30;
				break;
			}
			d = d > e->ms ? d - e->ms : e->ms - d;
			d = d > u ? d - u : 0;
			sum += d;
			out += d > tol;
			if (d > mx)
				mx = d;
			/* insertion into the sorted errors, for the median */
			for (j = i; j > 0 && sorted[j - 1] > d; j--)
				sorted[j] = sorted[j - 1];
			sorted[j] = d;
		}
		if (mx < 1e30 && (best_k < 0 || out < best_out || (out == best_out && mx < best_max))) {
			best_max = mx;
			best_sum = sum;
			best_out = out;
			best_med = sorted[nfull / 2];
			best_k = k;
		}
	}
	printf("%s%s%s: %d whole intervals from %lld to %lld, ", names[mode],
	       mode == CATACAL_LED_CODE ? " " : "", mode == CATACAL_LED_CODE ? argv[6] : "", nfull,
	       from, to);
	if (best_k < 0) {
		printf("the levels do not follow the pattern\n");
		return 1;
	}
	printf("largest error %.0f ms, median %.0f ms (%d allowed), mean %.1f ms, %d beyond %d "
	       "ms (%d %% allowed); measured (level:ms):",
	       best_max, best_med, tol / 2, best_sum / nfull, best_out, tol, outl);
	for (i = 0; i < nfull && i < 16; i++)
		printf(" %d:%lld", lv[i], t[i + 1] - t[i]);
	printf("%s\n", nfull > 16 ? " ..." : "");
	return best_out * 100 <= outl * nfull && best_med <= tol / 2 && best_max <= 250 ? 0 : 1;
}

int main(int argc, char **argv)
{
	if (argc == 2 && strcmp(argv[1], "now") == 0) {
		printf("%lld\n", now_ms());
		return 0;
	}
	if (argc >= 3 && strcmp(argv[1], "press") == 0)
		return cmd_press(argv[2], argc - 3, argv + 3);
	if (argc == 4 && strcmp(argv[1], "watch") == 0)
		return cmd_watch(argv[2], argv[3]);
	if ((argc == 4 || argc == 5) && strcmp(argv[1], "logtime") == 0)
		return cmd_logtime(argv[2], argv[3], argc == 5 ? atoi(argv[4]) : 1);
	if (argc >= 6 && argc <= 9 && strcmp(argv[1], "pattern") == 0)
		return cmd_pattern(argc, argv);
	fprintf(stderr, "usage: see tests/vm/vm-gpio.c\n");
	return 2;
}
