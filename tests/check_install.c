/*
 * catacal-robotd's install directory (firmware/install.c): installs and reverts run step
 * by step, stopped after every step as a crash would stop them, and the directory checked
 * to hold a complete old or a complete new set at each point, before and after the
 * cleanup a restart runs; failing writers; damaged files and manifests; the lock.
 */
#include <dirent.h>
#include <errno.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include "catacal/robotd_install.h"
#include "catacal/file.h"
#include "testutil.h"

/* ---- sets of files ------------------------------------------------------------------------ */

static int write_text(const char *path, const void *obj, struct catacal_diag *diag)
{
	return catacal_file_write_atomic(path, obj, strlen(obj), diag);
}

static int write_fails(const char *path, const void *obj, struct catacal_diag *diag)
{
	(void)obj;
	snprintf(diag->msg, sizeof diag->msg, "%s: disk full (simulated)", path);
	return CATACAL_E_IO;
}

struct set {
	const char *tag; /* "A", "B", ... */
	int n;
	struct install_item items[4];
};

static const struct set set_a = {
    "A", 2, {{"camera.params", write_text, "A params\n"}, {"pano.lut", write_text, "A pano"}}};
static const struct set set_b = {"B",
				 3,
				 {{"camera.params", write_text, "B params\n"},
				  {"pano.lut", write_text, "B pano"},
				  {"front.lut", write_text, "B front"}}};
static const struct set set_c = {"C", 1, {{"camera.params", write_text, "C params\n"}}};

static const char *fresh_dir(const char *name)
{
	const char *d = tu_tmp(name);
	struct catacal_diag diag;

	ck_assert_int_eq(tu_run(NULL, "rm -rf '%s'", d), 0);
	ck_assert_msg(install_prepare(d, &diag) == CATACAL_OK, "%s", diag.msg);
	return d;
}

static void install(const char *dir, const struct set *s, struct install_gen *g)
{
	struct catacal_diag diag;
	int rc = install_commit(dir, s->items, s->n, -1, g, &diag);

	ck_assert_msg(rc == CATACAL_OK, "install %s: %s", s->tag, diag.msg);
}

/* Which set `current` holds, complete and verified: its tag, or fail the test. */
static const char *current_set(const char *dir, struct install_gen *g)
{
	static const struct set *const sets[] = {&set_a, &set_b, &set_c};
	struct catacal_diag diag;
	char path[512];
	int rc, i, j;

	rc = install_current(dir, g, &diag);
	ck_assert_msg(rc == CATACAL_OK, "current is not a sound set: %s", diag.msg);
	for (i = 0; i < 3; i++) {
		const struct set *s = sets[i];
		int same = g->nfiles == s->n;

		for (j = 0; same && j < s->n; j++) {
			char *text;

			snprintf(path, sizeof path, "%s/current/%s", dir, s->items[j].name);
			text = tu_read_file(path, NULL);
			same = text && strcmp(g->files[j].name, s->items[j].name) == 0 &&
			       strcmp(text, s->items[j].obj) == 0;
			free(text);
		}
		if (same)
			return s->tag;
	}
	ck_abort_msg("current (%s, %d files) is neither set: a mix", g->name, g->nfiles);
	return NULL;
}

/* Entries of @p dir other than current, .lock and the generations listed. */
static int stray_entries(const char *dir, const char *keep1, const char *keep2)
{
	struct dirent *e;
	DIR *d = opendir(dir);
	int n = 0;

	ck_assert_ptr_nonnull(d);
	while ((e = readdir(d)) != NULL) {
		const char *s = e->d_name;

		if (strcmp(s, ".") && strcmp(s, "..") && strcmp(s, "current") &&
		    strcmp(s, ".lock") && strcmp(s, keep1) && strcmp(s, keep2)) {
			printf("stray entry %s/%s\n", dir, s);
			n++;
		}
	}
	closedir(d);
	return n;
}

/* ---- tests --------------------------------------------------------------------------------- */

START_TEST(t_install_first)
{
	const char *dir = fresh_dir("first");
	struct install_gen g, h;
	struct catacal_diag diag;
	int rc;

	rc = install_current(dir, &g, &diag);
	ck_assert_int_eq(rc, CATACAL_E_NOENT);
	ck_assert_msg(strstr(diag.msg, "no calibration installed yet"), "%s", diag.msg);
	rc = install_revert(dir, -1, &g, &diag);
	ck_assert_int_eq(rc, CATACAL_E_NOENT);
	install(dir, &set_a, &g);
	ck_assert_str_eq(g.name, "gen-000001");
	ck_assert_str_eq(g.previous, "");
	ck_assert_str_eq(current_set(dir, &h), "A");
	ck_assert_int_eq(h.nfiles, 2);
	rc = install_revert(dir, -1, &g, &diag);
	ck_assert_int_eq(rc, CATACAL_E_NOENT);
	ck_assert_msg(strstr(diag.msg, "first calibration"), "%s", diag.msg);
	ck_assert_str_eq(current_set(dir, &h), "A");

	/* B replaces A, which stays as its previous; C replaces B, and A goes */
	install(dir, &set_b, &g);
	ck_assert_str_eq(g.name, "gen-000002");
	ck_assert_str_eq(g.previous, "gen-000001");
	ck_assert_str_eq(current_set(dir, &h), "B");
	ck_assert_int_eq(stray_entries(dir, "gen-000001", "gen-000002"), 0);
	install(dir, &set_c, &g);
	ck_assert_str_eq(g.previous, "gen-000002");
	ck_assert_int_eq(stray_entries(dir, "gen-000002", "gen-000003"), 0);

	/* revert, revert again: a toggle between the two */
	rc = install_revert(dir, -1, &g, &diag);
	ck_assert_msg(rc == CATACAL_OK, "%s", diag.msg);
	ck_assert_str_eq(current_set(dir, &h), "B");
	ck_assert_str_eq(h.previous, "gen-000003");
	rc = install_revert(dir, -1, &g, &diag);
	ck_assert_msg(rc == CATACAL_OK, "%s", diag.msg);
	ck_assert_str_eq(current_set(dir, &h), "C");
	ck_assert_str_eq(h.previous, "gen-000002");
}
END_TEST

/*
 * An install of B over A stopped after each of its steps: at every point current is the
 * complete A or the complete B (A until the rename, B from it on); the cleanup of the next
 * start leaves exactly current and its previous; a further install works.
 */
START_TEST(t_install_crash_steps)
{
	int steps = install_commit_steps(set_b.n), s;

	ck_assert_int_eq(steps, set_b.n + 5);
	for (s = 1; s < steps; s++) {
		const char *dir = fresh_dir("crash"), *tag;
		struct install_gen g, a, b, c;
		struct catacal_diag diag;
		int rc, removed;

		install(dir, &set_a, &a);
		rc = install_commit(dir, set_b.items, set_b.n, s, &b, &diag);
		ck_assert_msg(rc == INSTALL_STOPPED, "step %d: %d %s", s, rc, diag.msg);
		tag = current_set(dir, &g);
		ck_assert_msg(strcmp(tag, s < steps - 1 ? "A" : "B") == 0,
			      "stopped after step %d of "
			      "%d: current is %s",
			      s, steps, tag);

		/* the restart */
		rc = install_cleanup(dir, &removed, &diag);
		ck_assert_msg(rc == CATACAL_OK, "%s", diag.msg);
		ck_assert_str_eq(current_set(dir, &g), tag);
		if (strcmp(tag, "A") == 0) {
			ck_assert_int_eq(stray_entries(dir, a.name, a.name), 0);
			ck_assert_int_ge(removed, 1); /* the unfinished generation at least */
		} else {
			ck_assert_str_eq(g.previous, a.name);
			ck_assert_int_eq(stray_entries(dir, a.name, b.name), 0);
		}
		install(dir, &set_c, &c);
		ck_assert_str_eq(current_set(dir, &g), "C");
		ck_assert_str_eq(c.previous, strcmp(tag, "A") == 0 ? a.name : b.name);
		/* a new number: above every generation present (an unfinished one removed by
		 * the cleanup may be numbered again: nothing ever referred to it) */
		ck_assert_int_eq(c.number, strcmp(tag, "A") == 0 ? 2 : 3);
	}
}
END_TEST

/* A revert of B back to A stopped after each step: B until the rename, A from it on. */
START_TEST(t_revert_crash_steps)
{
	int s;

	for (s = 1; s <= INSTALL_REVERT_STEPS; s++) {
		const char *dir = fresh_dir("revert"), *tag;
		struct install_gen g, a, b;
		struct catacal_diag diag;
		int rc;

		install(dir, &set_a, &a);
		install(dir, &set_b, &b);
		rc = install_revert(dir, s < INSTALL_REVERT_STEPS ? s : -1, &g, &diag);
		ck_assert_msg(rc == (s < INSTALL_REVERT_STEPS ? INSTALL_STOPPED : CATACAL_OK),
			      "step %d: %d %s", s, rc, diag.msg);
		tag = current_set(dir, &g);
		ck_assert_str_eq(tag, s < INSTALL_REVERT_STEPS ? "B" : "A");
		rc = install_cleanup(dir, NULL, &diag);
		ck_assert_msg(rc == CATACAL_OK, "%s", diag.msg);
		ck_assert_str_eq(current_set(dir, &g), tag);
		ck_assert_int_eq(stray_entries(dir, a.name, b.name), 0);
		/* the other set is still there as the previous one: a revert swaps them */
		ck_assert_str_eq(g.previous, strcmp(tag, "A") == 0 ? b.name : a.name);
		rc = install_revert(dir, -1, &g, &diag);
		ck_assert_msg(rc == CATACAL_OK, "%s", diag.msg);
		ck_assert_str_eq(current_set(dir, &g), strcmp(tag, "A") == 0 ? "B" : "A");
	}
}
END_TEST

/* What a crash inside a writer or between two runs leaves is cleaned at the next start. */
START_TEST(t_install_leftovers)
{
	const char *dir = fresh_dir("leftovers");
	struct install_gen a, g;
	struct catacal_diag diag;
	char path[512];
	int removed, rc;

	install(dir, &set_a, &a);
	snprintf(path, sizeof path, "%s/gen-000007", dir);
	ck_assert_int_eq(mkdir(path, 0755), 0);
	snprintf(path, sizeof path, "%s/gen-000007/pano.lut.tmp.Ab12Cd", dir);
	tu_write_file(path, "half a table", 12);
	snprintf(path, sizeof path, "%s/failed-capture.pgm.tmp.XyZ123", dir);
	tu_write_file(path, "P5", 2);
	snprintf(path, sizeof path, "%s/.current.tmp", dir);
	ck_assert_int_eq(symlink("gen-000007", path), 0);
	snprintf(path, sizeof path, "%s/notes.txt", dir); /* not ours: left alone */
	tu_write_file(path, "robot 3", 7);
	rc = install_cleanup(dir, &removed, &diag);
	ck_assert_msg(rc == CATACAL_OK, "%s", diag.msg);
	ck_assert_int_eq(removed, 3);
	ck_assert_int_eq(stray_entries(dir, a.name, "notes.txt"), 0);
	ck_assert_str_eq(current_set(dir, &g), "A");
	install(dir, &set_b, &g);
	ck_assert_str_eq(g.name, "gen-000002");
	ck_assert_str_eq(current_set(dir, &g), "B");

	/* nothing installed: every generation is an unfinished one */
	dir = fresh_dir("leftovers2");
	snprintf(path, sizeof path, "%s/gen-000001", dir);
	ck_assert_int_eq(mkdir(path, 0755), 0);
	rc = install_cleanup(dir, &removed, &diag);
	ck_assert_msg(rc == CATACAL_OK && removed == 1, "%d %s", removed, diag.msg);
}
END_TEST

START_TEST(t_install_writer_fails)
{
	const char *dir = fresh_dir("fails");
	struct install_item items[3] = {{"camera.params", write_text, "D params\n"},
					{"pano.lut", write_fails, NULL},
					{"front.lut", write_text, "D front"}};
	struct install_gen a, g;
	struct catacal_diag diag;
	int rc;

	install(dir, &set_a, &a);
	rc = install_commit(dir, items, 3, -1, &g, &diag);
	ck_assert_int_eq(rc, CATACAL_E_IO);
	ck_assert_msg(strstr(diag.msg, "pano.lut: disk full"), "%s", diag.msg);
	ck_assert_str_eq(current_set(dir, &g), "A");
	ck_assert_int_eq(stray_entries(dir, a.name, a.name), 0); /* the new one is gone */

	/* bad names never reach the disk */
	items[1].write = write_text;
	items[1].obj = "x";
	items[1].name = "../escape";
	ck_assert_int_eq(install_commit(dir, items, 3, -1, &g, &diag), CATACAL_E_INVAL);
	items[1].name = "manifest";
	ck_assert_int_eq(install_commit(dir, items, 3, -1, &g, &diag), CATACAL_E_INVAL);
	items[1].name = ".hidden";
	ck_assert_int_eq(install_commit(dir, items, 3, -1, &g, &diag), CATACAL_E_INVAL);
	items[1].name = "camera.params";
	ck_assert_int_eq(install_commit(dir, items, 3, -1, &g, &diag), CATACAL_E_INVAL);
	ck_assert_msg(strstr(diag.msg, "given twice"), "%s", diag.msg);
	ck_assert_int_eq(stray_entries(dir, a.name, a.name), 0);
	ck_assert_str_eq(current_set(dir, &g), "A");
}
END_TEST

START_TEST(t_install_damaged)
{
	const char *dir = fresh_dir("damaged");
	struct install_gen a, b, g;
	struct catacal_diag diag;
	char path[512];
	int rc, removed;

	install(dir, &set_a, &a);
	install(dir, &set_b, &b);
	/* a flipped byte in the current set */
	snprintf(path, sizeof path, "%s/%s/front.lut", dir, b.name);
	tu_write_file(path, "B frONt", 7);
	rc = install_current(dir, &g, &diag);
	ck_assert_int_eq(rc, CATACAL_E_CORRUPT);
	ck_assert_msg(strstr(diag.msg, "front.lut") && strstr(diag.msg, "damaged"), "%s", diag.msg);
	/* a missing file, a longer one */
	tu_write_file(path, "B front and more", 16);
	rc = install_current(dir, &g, &diag);
	ck_assert_int_eq(rc, CATACAL_E_CORRUPT);
	ck_assert_msg(strstr(diag.msg, "16 bytes, the manifest says 7"), "%s", diag.msg);
	unlink(path);
	rc = install_current(dir, &g, &diag);
	ck_assert_int_eq(rc, CATACAL_E_CORRUPT);
	ck_assert_msg(strstr(diag.msg, "missing"), "%s", diag.msg);
	tu_write_file(path, "B front", 7);
	ck_assert_str_eq(current_set(dir, &g), "B");

	/* a damaged previous set is not reverted to */
	snprintf(path, sizeof path, "%s/%s/pano.lut", dir, a.name);
	tu_write_file(path, "A pan0", 6);
	rc = install_revert(dir, -1, &g, &diag);
	ck_assert_int_eq(rc, CATACAL_E_CORRUPT);
	ck_assert_msg(strstr(diag.msg, "pano.lut"), "%s", diag.msg);
	ck_assert_str_eq(current_set(dir, &g), "B");

	/* an unreadable current manifest: the cleanup removes nothing */
	snprintf(path, sizeof path, "%s/gen-000009", dir);
	ck_assert_int_eq(mkdir(path, 0755), 0);
	snprintf(path, sizeof path, "%s/%s/manifest", dir, b.name);
	tu_write_file(path, "catacal_install = 1\ngeneration = two\n", 37);
	rc = install_cleanup(dir, &removed, &diag);
	ck_assert_int_eq(rc, CATACAL_E_PARSE);
	ck_assert_int_eq(removed, 0);
	snprintf(path, sizeof path, "%s/gen-000009", dir);
	ck_assert_int_eq(access(path, F_OK), 0);
}
END_TEST

/* Bad manifests, each refused with its line. */
START_TEST(t_install_manifests)
{
	static const struct {
		const char *text;
		int code;
		const char *msg;
	} cases[] = {
	    {"", CATACAL_E_VERSION, "manifest: no 'catacal_install = 1' line"},
	    {"catacal_install = 1\ngeneration = 1\ncatacal_install = 1\n", CATACAL_E_VERSION,
	     "manifest:3: the first key must be 'catacal_install = 1'"},
	    /* generation, created and previous may repeat (the last counts), as they always could */
	    {"catacal_install = 1\ngeneration = 1\ngeneration = 1\ncreated = x\ncreated = y\n",
	     CATACAL_OK, ""},
	    {"generation = 1\n", CATACAL_E_VERSION, "manifest:1: the first key must be"},
	    {"# c\ncatacal_install = 2\n", CATACAL_E_VERSION,
	     "manifest:2: install manifest format version 2 is newer"},
	    {"catacal_install = 1\ngeneration = 2\ncreated = x\n", CATACAL_E_RANGE,
	     "manifest:2: generation 2 in directory gen-000001"},
	    {"catacal_install = 1\ncreated = x\n", CATACAL_E_KEY, "missing key 'generation'"},
	    {"catacal_install = 1\ngeneration = 1\n", CATACAL_E_KEY, "missing key 'created'"},
	    {"catacal_install = 1\ngeneration = 1\ncreated = x\nprevious = gen-000001\n",
	     CATACAL_E_RANGE, "manifest:4: previous = 'gen-000001': not another generation"},
	    {"catacal_install = 1\ngeneration = 1\ncreated = x\nprevious = ../etc\n",
	     CATACAL_E_RANGE, "manifest:4: previous"},
	    {"catacal_install = 1\ngeneration = 1\ncreated = x\nfile = a/b 1 2\n", CATACAL_E_PARSE,
	     "manifest:4: file = 'a/b 1 2': expected NAME SIZE HASH"},
	    {"catacal_install = 1\ngeneration = 1\ncreated = x\nfile = a 1\n", CATACAL_E_PARSE,
	     "manifest:4:"},
	    {"catacal_install = 1\ngeneration = 1\ncreated = x\nfile = a 1 2 3\n", CATACAL_E_PARSE,
	     "manifest:4:"},
	    {"catacal_install = 1\ngeneration = 1\ncreated = x\nfile = a 1 2\nfile = a 3 4\n",
	     CATACAL_E_KEY, "manifest:5: file a listed twice"},
	    {"catacal_install = 1\ngeneration = 1\ncreated = x\nsize = 3\n", CATACAL_E_KEY,
	     "manifest:4: unknown key 'size'"},
	    {"catacal_install = 1\ngeneration\n", CATACAL_E_PARSE,
	     "manifest:2: expected 'key = value'"},
	};
	const char *dir = fresh_dir("manifests");
	char path[512];
	int i;

	snprintf(path, sizeof path, "%s/gen-000001", dir);
	ck_assert_int_eq(mkdir(path, 0755), 0);
	snprintf(path, sizeof path, "%s/gen-000001/manifest", dir);
	for (i = 0; i < (int)(sizeof cases / sizeof cases[0]); i++) {
		struct install_gen g;
		struct catacal_diag diag;
		int rc;

		tu_write_file(path, cases[i].text, strlen(cases[i].text));
		rc = install_read_gen(dir, "gen-000001", 0, &g, &diag);
		ck_assert_msg(rc == cases[i].code && strstr(diag.msg, cases[i].msg),
			      "case %d: %d '%s', expected %d '%s'", i, rc, diag.msg, cases[i].code,
			      cases[i].msg);
	}
	{
		struct install_gen g;
		struct catacal_diag diag;

		ck_assert_int_eq(install_read_gen(dir, "../gen-000001", 0, &g, &diag),
				 CATACAL_E_RANGE);
		ck_assert_int_eq(install_read_gen(dir, "gen-000002", 0, &g, &diag),
				 CATACAL_E_NOENT);
	}
}
END_TEST

/* A second process waits for the lock, then is told who holds it. */
START_TEST(t_install_lock)
{
	const char *dir = fresh_dir("lock");
	struct catacal_diag diag;
	int pipefd[2], fd, status;
	char c;
	pid_t child;

	ck_assert_int_eq(pipe(pipefd), 0);
	child = fork();
	ck_assert_int_ge(child, 0);
	if (child == 0) {
		if (install_lock(dir, 0, &fd, &diag) != CATACAL_OK)
			_exit(2);
		if (write(pipefd[1], "L", 1) != 1)
			_exit(3);
		pause(); /* until killed */
		_exit(0);
	}
	ck_assert_int_eq(read(pipefd[0], &c, 1), 1);
	ck_assert_int_eq(install_lock(dir, 200, &fd, &diag), CATACAL_E_IO);
	{
		char want[64];

		snprintf(want, sizeof want, "locked by process %ld", (long)child);
		ck_assert_msg(strstr(diag.msg, want), "%s (want '%s')", diag.msg, want);
	}
	kill(child, SIGKILL);
	waitpid(child, &status, 0);
	/* its lock went with it */
	ck_assert_msg(install_lock(dir, 0, &fd, &diag) == CATACAL_OK, "%s", diag.msg);
	install_unlock(fd);
	close(pipefd[0]);
	close(pipefd[1]);
}
END_TEST

Suite *catacal_suite_install(void);

Suite *catacal_suite_install(void)
{
	Suite *s = suite_create("install");
	TCase *tc = tu_tcase("install", 60);

	tcase_add_test(tc, t_install_first);
	tcase_add_test(tc, t_install_crash_steps);
	tcase_add_test(tc, t_revert_crash_steps);
	tcase_add_test(tc, t_install_leftovers);
	tcase_add_test(tc, t_install_writer_fails);
	tcase_add_test(tc, t_install_damaged);
	tcase_add_test(tc, t_install_manifests);
	tcase_add_test(tc, t_install_lock);
	suite_add_tcase(s, tc);
	return s;
}
