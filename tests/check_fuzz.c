/*
 * The fuzz corpora as regression tests: every file of tests/fuzz/corpus/TARGET/ (the
 * seeds, and every input a fuzzer once broke something with) goes through the target's
 * function (tests/fuzz/fuzz.h), built here with the project's compiler, each in a child
 * process so that a crash, a sanitizer report or a broken contract fails the test and
 * names the file. In the sanitizer build (make asan) each child also checks for leaks.
 */
#include <dirent.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#if defined(__SANITIZE_ADDRESS__)
#include <sanitizer/lsan_interface.h>
#define LEAKS_FOUND() (__lsan_do_recoverable_leak_check() != 0)
#else
#define LEAKS_FOUND() 0
#endif

#include "fuzz/fuzz.h"
#include "testutil.h"

static const struct fuzz_target targets[] = {
	{"pnm", fuzz_pnm},           {"pattern", fuzz_pattern},   {"params", fuzz_params},
	{"points", fuzz_points},     {"truth", fuzz_truth},       {"lut", fuzz_lut},
	{"lut_crc", fuzz_lut_crc},   {"config", fuzz_config},     {"manifest", fuzz_manifest},
	{"detect", fuzz_detect},      {"png", fuzz_png},           {"jpeg", fuzz_jpeg},
	{"corners", fuzz_corners},
};
#define NTARGETS ((int)(sizeof targets / sizeof targets[0]))

/* Longest run of one input (libFuzzer's -timeout in tests/fuzz/run.sh is 10 s). */
#define REPLAY_SECONDS 30

static int by_name(const void *a, const void *b)
{
	return strcmp(*(char *const *)a, *(char *const *)b);
}

/*
 * Run @p run on every file of @p dir in a child each. Returns the number of files run;
 * *failed receives how many crashed or exited non-zero, @p first_bad the first of them
 * (with how it ended).
 */
static int replay(int (*run)(const uint8_t *, size_t), const char *dir, int *failed,
                  char *first_bad, size_t bad_size)
{
	DIR *d = opendir(dir);
	struct dirent *e;
	char **names = NULL, path[1024];
	int n = 0, cap = 0, i;

	*failed = 0;
	first_bad[0] = '\0';
	ck_assert_msg(d != NULL, "no corpus directory %s", dir);
	while ((e = readdir(d)) != NULL) {
		if (e->d_name[0] == '.' || strcmp(e->d_name, "README") == 0)
			continue;
		if (n == cap) {
			names = realloc(names, (size_t)(cap = cap ? 2 * cap : 64) * sizeof *names);
			ck_assert(names != NULL);
		}
		names[n] = strdup(e->d_name);
		ck_assert(names[n] != NULL);
		n++;
	}
	closedir(d);
	if (n)
		qsort(names, (size_t)n, sizeof *names, by_name);
	fuzz_dir(); /* made here, so that the children share it and it is removed once */
	for (i = 0; i < n; i++) {
		int status = 0;
		pid_t pid;

		snprintf(path, sizeof path, "%s/%s", dir, names[i]);
		fflush(NULL);
		pid = fork();
		ck_assert(pid >= 0);
		if (pid == 0) {
			size_t len = 0;
			char *data = tu_read_file(path, &len);

			alarm(REPLAY_SECONDS); /* a hang ends as SIGALRM, naming the file */

			if (!data)
				_exit(3);
			run((const uint8_t *)data, len);
			free(data);
			fflush(NULL);
			/* _exit: the parent's exit handlers (temporary directories) are not ours */
			_exit(LEAKS_FOUND() ? 4 : 0);
		}
		ck_assert(waitpid(pid, &status, 0) == pid);
		if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) {
			if (!*failed)
				snprintf(first_bad, bad_size, "%s (%s %d)", path,
				         WIFSIGNALED(status) ? "signal" : "exit status",
				         WIFSIGNALED(status) ? WTERMSIG(status) : WEXITSTATUS(status));
			(*failed)++;
		}
		free(names[i]);
	}
	free(names);
	return n;
}

START_TEST(t_corpus)
{
	const struct fuzz_target *t = &targets[_i];
	char dir[512], bad[1200];
	int n, failed;

	snprintf(dir, sizeof dir, "%s/tests/fuzz/corpus/%s", TOP, t->name);
	n = replay(t->run, dir, &failed, bad, sizeof bad);
	ck_assert_msg(n > 0, "the corpus of fuzz target %s is empty", t->name);
	ck_assert_msg(failed == 0, "fuzz target %s: %d of %d corpus files fail, first %s", t->name,
	              failed, n, bad);
}
END_TEST

/* The replay itself: a target that crashes on some input must fail, naming that input. */
static int crash_on_boom(const uint8_t *data, size_t size)
{
	if (size >= 4 && memcmp(data, "boom", 4) == 0)
		abort();
	return 0;
}

START_TEST(t_replay_catches_crash)
{
	const char *dir = tu_tmp("corpus");
	char path[512], bad[1200];
	int n, failed;

	ck_assert_int_eq(mkdir(dir, 0700), 0);
	snprintf(path, sizeof path, "%s/a-fine", dir);
	tu_write_file(path, "fine", 4);
	snprintf(path, sizeof path, "%s/b-crash", dir);
	tu_write_file(path, "boom!", 5);
	n = replay(crash_on_boom, dir, &failed, bad, sizeof bad);
	ck_assert_int_eq(n, 2);
	ck_assert_int_eq(failed, 1);
	ck_assert_msg(strstr(bad, "b-crash (signal 6)") != NULL, "reported: %s", bad);
}
END_TEST

Suite *catacal_suite_fuzz(void);
Suite *catacal_suite_fuzz(void)
{
	Suite *s = suite_create("fuzz");
	TCase *tc = tu_tcase("corpus", 120);

	tcase_add_loop_test(tc, t_corpus, 0, NTARGETS);
	tcase_add_test(tc, t_replay_catches_crash);
	suite_add_tcase(s, tc);
	return s;
}
