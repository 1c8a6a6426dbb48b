/*
 * The text formats: `*.pattern` and `*.params` — defaults, round trips, and tables of
 * malformed files, each rejected with its own code and a message naming the line.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include "catacal/file.h"
#include "catacal/params.h"
#include "catacal/pattern.h"
#include "catacal/rng.h"
#include "testutil.h"

START_TEST(t_pattern_default)
{
	struct catacal_pattern p, f;
	struct catacal_diag d;
	double pw[3];

	catacal_pattern_default(&p);
	ck_assert_int_eq(catacal_pattern_check(&p), CATACAL_OK);
	ck_assert_int_eq(catacal_pattern_points(&p), 102);
	ck_assert_int_eq(catacal_pattern_point(&p, 0, 0, pw), CATACAL_OK);
	ck_assert_double_eq(pw[0], 27.5);
	ck_assert_double_eq(pw[2], 0.0);
	ck_assert_int_eq(catacal_pattern_point(&p, 4, 4, pw), CATACAL_OK);
	ck_assert_double_eq_tol(pw[0], 27.5 * cos(4 * 2 * M_PI / 17), 1e-12);
	ck_assert_double_eq_tol(pw[1], 27.5 * sin(4 * 2 * M_PI / 17), 1e-12);
	ck_assert_double_eq(pw[2], -40.0);
	ck_assert_int_eq(catacal_pattern_point(&p, 17, 0, pw), CATACAL_E_INVAL);
	ck_assert_int_eq(catacal_pattern_point(&p, 0, -1, pw), CATACAL_E_INVAL);
	/* the bundled data/paper.pattern is the default */
	ck_assert_int_eq(catacal_pattern_read(TOP "/data/paper.pattern", &f, &d), CATACAL_OK);
	ck_assert_mem_eq(&f, &p, sizeof p);
}
END_TEST

START_TEST(t_pattern_check)
{
	struct catacal_pattern p;

	catacal_pattern_default(&p);
	p.vertical_lines = 2;
	ck_assert_int_eq(catacal_pattern_check(&p), CATACAL_E_PATTERN);
	catacal_pattern_default(&p);
	p.diameter_mm = 0;
	ck_assert_int_eq(catacal_pattern_check(&p), CATACAL_E_PATTERN);
	catacal_pattern_default(&p);
	p.line_width_mm = 10.0; /* as wide as a cell */
	ck_assert_int_eq(catacal_pattern_check(&p), CATACAL_E_PATTERN);
	catacal_pattern_default(&p);
	p.spacing_mm = NAN;
	ck_assert_int_eq(catacal_pattern_check(&p), CATACAL_E_PATTERN);
	catacal_pattern_default(&p);
	p.margin_mm = -1;
	ck_assert_int_eq(catacal_pattern_check(&p), CATACAL_E_PATTERN);
	ck_assert_int_eq(catacal_pattern_check(NULL), CATACAL_E_INVAL);
}
END_TEST

START_TEST(t_pattern_round_trip)
{
	struct catacal_pattern p, q;
	struct catacal_diag d;
	const char *path = tu_tmp("rt.pattern");

	catacal_pattern_default(&p);
	p.diameter_mm = 61.3;
	p.vertical_lines = 24;
	p.horizontal_lines = 7;
	p.spacing_mm = 1.0 / 3.0;
	p.line_width_mm = 0.1;
	p.top_z_mm = -0.1;
	p.margin_mm = 0;
	ck_assert_int_eq(catacal_pattern_write(path, &p, &d), CATACAL_OK);
	ck_assert_int_eq(catacal_pattern_read(path, &q, &d), CATACAL_OK);
	ck_assert_mem_eq(&p, &q, sizeof p);
	p.vertical_lines = 1;
	ck_assert_int_eq(catacal_pattern_write(path, &p, &d), CATACAL_E_PATTERN);
	ck_assert_int_eq(catacal_pattern_read(path, &q, &d), CATACAL_OK); /* old file intact */
	ck_assert_int_eq(q.vertical_lines, 24);
}
END_TEST

#define PAT_HEAD "catacal_pattern = 1\n"
#define PAT_BODY "diameter_mm = 55\nvertical_lines = 17\nhorizontal_lines = 6\n" \
                 "spacing_mm = 10\nline_width_mm = 1\n"

static const struct {
	const char *what, *text, *needle;
	int code;
} bad_patterns[] = {
	{"no version", PAT_BODY, ":1:", CATACAL_E_VERSION},
	{"empty", "", "no 'catacal_pattern", CATACAL_E_VERSION},
	{"newer version", "catacal_pattern = 2\n" PAT_BODY, ":1:", CATACAL_E_VERSION},
	{"missing key", PAT_HEAD "diameter_mm = 55\n", "vertical_lines", CATACAL_E_KEY},
	{"unknown key", PAT_HEAD PAT_BODY "colour = red\n", ":7:", CATACAL_E_KEY},
	{"duplicate", PAT_HEAD PAT_BODY "spacing_mm = 9\n", ":7:", CATACAL_E_KEY},
	{"no equals", PAT_HEAD "diameter_mm 55\n", ":2:", CATACAL_E_PARSE},
	{"empty key", PAT_HEAD " = 55\n", ":2:", CATACAL_E_PARSE},
	{"not a number", PAT_HEAD "diameter_mm = 5five\n", ":2:", CATACAL_E_PARSE},
	{"nan", PAT_HEAD "diameter_mm = nan\n", ":2:", CATACAL_E_PARSE},
	{"huge", PAT_HEAD "diameter_mm = 1e999\n", ":2:", CATACAL_E_PARSE},
	{"too few lines", PAT_HEAD "vertical_lines = 2\n", ":2:", CATACAL_E_RANGE},
	{"fractional count", PAT_HEAD "vertical_lines = 17.5\n", ":2:", CATACAL_E_PARSE},
	{"negative diameter",
	 PAT_HEAD "diameter_mm = -55\nvertical_lines = 17\nhorizontal_lines = 6\n"
	          "spacing_mm = 10\nline_width_mm = 1\n",
	 "invalid pattern", CATACAL_E_PATTERN},
};

START_TEST(t_pattern_malformed)
{
	size_t i;

	for (i = 0; i < sizeof bad_patterns / sizeof bad_patterns[0]; i++) {
		struct catacal_pattern p;
		struct catacal_diag d;
		int rc = catacal_pattern_parse(bad_patterns[i].text, "t.pattern", &p, &d);

		ck_assert_msg(rc == bad_patterns[i].code, "%s: got %d (%s)", bad_patterns[i].what, rc,
		              d.msg);
		ck_assert_msg(strstr(d.msg, "t.pattern") && strstr(d.msg, bad_patterns[i].needle),
		              "%s: message '%s' lacks '%s'", bad_patterns[i].what, d.msg,
		              bad_patterns[i].needle);
	}
}
END_TEST

START_TEST(t_params_round_trip)
{
	struct catacal_params p, q;
	struct catacal_diag d;
	struct catacal_rng r;
	const char *path = tu_tmp("rt.params");
	int n, i;

	catacal_rng_seed(&r, 99);
	for (n = 0; n < 200; n++) {
		catacal_params_init(&p);
		p.model.u0 = catacal_rng_range(&r, 0, 2000);
		p.model.v0 = catacal_rng_range(&r, 0, 2000);
		p.model.k = catacal_rng_range(&r, 2.0001, 20);
		p.model.alpha = catacal_rng_range(&r, 1, 3000);
		p.model.dx = catacal_rng_normal(&r);
		p.model.dy = catacal_rng_normal(&r);
		p.model.dz = catacal_rng_normal(&r) * 10;
		p.model.psi = catacal_rng_range(&r, -7, 7);
		p.model.aspect = n % 2 ? 1.0 : catacal_rng_range(&r, 0.5, 2);
		p.width = 1 + (int)catacal_rng_below(&r, 4096);
		p.height = 1 + (int)catacal_rng_below(&r, 4096);
		p.has_sd = n % 3 != 0;
		if (p.has_sd)
			for (i = 0; i < 8; i++)
				p.sd[i] = catacal_rng_uniform(&r) * 1e-3;
		p.has_residuals = n % 4 != 0;
		if (p.has_residuals) {
			p.residual_mean_px = catacal_rng_uniform(&r);
			p.residual_rms_px = catacal_rng_uniform(&r);
			p.residual_max_px = catacal_rng_uniform(&r) * 3;
			p.residual_points = (int)catacal_rng_below(&r, 1000);
		}
		ck_assert_int_eq(catacal_params_write(path, &p, &d), CATACAL_OK);
		ck_assert_int_eq(catacal_params_read(path, &q, &d), CATACAL_OK);
		ck_assert_mem_eq(&p, &q, sizeof p); /* exact: 17 significant digits */
	}
	/* invalid parameters are not written, the old file stays */
	p.model.k = 1.0;
	ck_assert_int_eq(catacal_params_write(path, &p, &d), CATACAL_E_MODEL_K);
	ck_assert_int_eq(catacal_params_read(path, &q, &d), CATACAL_OK);
	/* the bundled paper calibration */
	ck_assert_int_eq(catacal_params_read(TOP "/data/paper.params", &q, &d), CATACAL_OK);
	ck_assert_double_eq(q.model.alpha, 195.72);
	ck_assert_double_eq_tol(q.model.psi * 180 / M_PI, 18.05, 1e-12);
	ck_assert(!q.has_sd && !q.has_residuals);
}
END_TEST

#define PRM_HEAD "catacal_params = 1\n"
#define PRM_BODY "image_width = 640\nimage_height = 480\nu0_px = 320\nv0_px = 240\nk = 4\n" \
                 "alpha_px = 390\ndx_mm = 0\ndy_mm = 0\ndz_mm = -3\npsi_rad = 0\n"

static const struct {
	const char *what, *text, *needle;
	int code;
} bad_params[] = {
	{"no version", PRM_BODY, ":1:", CATACAL_E_VERSION},
	{"newer version", "catacal_params = 7\n" PRM_BODY, ":1:", CATACAL_E_VERSION},
	{"zero version", "catacal_params = 0\n" PRM_BODY, ":1:", CATACAL_E_RANGE},
	{"missing alpha", PRM_HEAD "image_width = 640\nimage_height = 480\nu0_px = 1\nv0_px = 1\n"
	                  "k = 4\ndx_mm = 0\ndy_mm = 0\ndz_mm = 0\npsi_rad = 0\n",
	 "alpha_px", CATACAL_E_KEY},
	{"k too small", PRM_HEAD "k = 2\nimage_width = 640\nimage_height = 480\nu0_px = 1\n"
	                "v0_px = 1\nalpha_px = 1\ndx_mm = 0\ndy_mm = 0\ndz_mm = 0\npsi_rad = 0\n",
	 ":2:", CATACAL_E_MODEL_K},
	{"alpha negative", PRM_HEAD "image_width = 640\nimage_height = 480\nu0_px = 1\n"
	                   "v0_px = 1\nk = 3\nalpha_px = -1\ndx_mm = 0\ndy_mm = 0\ndz_mm = 0\n"
	                   "psi_rad = 0\n",
	 ":7:", CATACAL_E_MODEL_ALPHA},
	{"zero width", PRM_HEAD "image_width = 0\n", ":2:", CATACAL_E_RANGE},
	{"huge height", PRM_HEAD "image_height = 99999\n", ":2:", CATACAL_E_RANGE},
	{"partial sd", PRM_HEAD PRM_BODY "sd_u0_px = 0.1\n", "sd_v0_px", CATACAL_E_KEY},
	{"negative sd", PRM_HEAD PRM_BODY "sd_k = -0.1\n", ":12:", CATACAL_E_RANGE},
	{"partial residuals", PRM_HEAD PRM_BODY "residual_rms_px = 0.1\n", "residual_mean_px",
	 CATACAL_E_KEY},
	{"typo", PRM_HEAD PRM_BODY "alpah_px = 3\n", ":12:", CATACAL_E_KEY},
	{"twice", PRM_HEAD PRM_BODY "k = 3\n", "line 6", CATACAL_E_KEY},
	{"garbage number", PRM_HEAD "u0_px = 3.2.1\n", ":2:", CATACAL_E_PARSE},
	{"infinite", PRM_HEAD "u0_px = inf\n", ":2:", CATACAL_E_PARSE},
	{"no value", PRM_HEAD "u0_px =\n", ":2:", CATACAL_E_PARSE},
	{"binary junk", PRM_HEAD "\x01\x02\x03\n", ":2:", CATACAL_E_PARSE},
	{"zero aspect", PRM_HEAD PRM_BODY "aspect = 0\n", ":12:", CATACAL_E_MODEL_ASPECT},
};

START_TEST(t_params_malformed)
{
	size_t i;

	for (i = 0; i < sizeof bad_params / sizeof bad_params[0]; i++) {
		struct catacal_params p;
		struct catacal_diag d;
		int rc = catacal_params_parse(bad_params[i].text, "cam.params", &p, &d);

		ck_assert_msg(rc == bad_params[i].code, "%s: got %d (%s)", bad_params[i].what, rc,
		              d.msg);
		ck_assert_msg(strstr(d.msg, "cam.params") && strstr(d.msg, bad_params[i].needle),
		              "%s: message '%s' lacks '%s'", bad_params[i].what, d.msg,
		              bad_params[i].needle);
	}
}
END_TEST

START_TEST(t_read_limits)
{
	struct catacal_params p;
	struct catacal_diag d;
	char *buf;
	size_t len;
	const char *path = tu_tmp("nul.params");

	tu_write_file(path, "catacal_params = 1\n\0k = 3\n", 26);
	ck_assert_int_eq(catacal_params_read(path, &p, &d), CATACAL_E_PARSE);
	ck_assert(strstr(d.msg, "NUL") != NULL);
	ck_assert_int_eq(catacal_file_read_all(path, 10, &buf, &len, &d), CATACAL_E_RANGE);
	ck_assert_int_eq(catacal_file_read_all(path, 100, &buf, &len, &d), CATACAL_OK);
	ck_assert_uint_eq(len, 26);
	free(buf);
	ck_assert_int_eq(catacal_params_read(tu_tmp("none.params"), &p, &d), CATACAL_E_NOENT);
}
END_TEST


/* ---- atomic writes and sets of outputs (issue 15: D3, D6, D7, D9) ---------------------- */

/* Files in tu_tmpdir() whose name contains @p needle. */
static int count_names(const char *dir, const char *needle)
{
	char *out;
	int n = 0, rc = tu_run(&out, "ls -a '%s'", dir);
	char *line, *save = NULL;

	ck_assert_int_eq(rc, 0);
	for (line = strtok_r(out, "\n", &save); line; line = strtok_r(NULL, "\n", &save))
		n += strstr(line, needle) != NULL;
	free(out);
	return n;
}

/* D7: a symlink is written through, the link stays a link. */
START_TEST(t_atomic_symlink)
{
	struct catacal_diag d;
	struct stat st;
	char *text;
	const char *real = tu_tmp("real.txt"), *link_path = tu_tmp("link.txt");

	tu_write_file(real, "old\n", 4);
	ck_assert_int_eq(symlink("real.txt", link_path), 0);
	ck_assert_int_eq(catacal_file_write_atomic(link_path, "new\n", 4, &d), CATACAL_OK);
	ck_assert_int_eq(lstat(link_path, &st), 0);
	ck_assert_msg(S_ISLNK(st.st_mode), "the symlink was replaced by a file");
	text = tu_read_file(real, NULL);
	ck_assert_str_eq(text, "new\n");
	free(text);
	/* a dangling link: the file it names is created */
	ck_assert_int_eq(symlink("made.txt", tu_tmp("dangling.txt")), 0);
	ck_assert_int_eq(catacal_file_write_atomic(tu_tmp("dangling.txt"), "x", 1, &d), CATACAL_OK);
	ck_assert_int_eq(lstat(tu_tmp("dangling.txt"), &st), 0);
	ck_assert(S_ISLNK(st.st_mode));
	ck_assert_int_eq(lstat(tu_tmp("made.txt"), &st), 0);
	ck_assert(S_ISREG(st.st_mode));
	/* a loop is an error, not a hang */
	ck_assert_int_eq(symlink("loop2", tu_tmp("loop1")), 0);
	ck_assert_int_eq(symlink("loop1", tu_tmp("loop2")), 0);
	ck_assert_int_eq(catacal_file_write_atomic(tu_tmp("loop1"), "x", 1, &d), CATACAL_E_IO);
	ck_assert_ptr_nonnull(strstr(d.msg, "symbolic links"));
}
END_TEST

/* D7: a FIFO or a directory is refused and left as it was (as /dev/null would be). */
START_TEST(t_atomic_nonregular)
{
	struct catacal_diag d;
	struct stat st;
	const char *fifo = tu_tmp("fifo"), *dir = tu_tmp("adir");

	ck_assert_int_eq(mkfifo(fifo, 0600), 0);
	ck_assert_int_eq(catacal_file_write_atomic(fifo, "x", 1, &d), CATACAL_E_IO);
	ck_assert_ptr_nonnull(strstr(d.msg, "not a regular file"));
	ck_assert_int_eq(lstat(fifo, &st), 0);
	ck_assert_msg(S_ISFIFO(st.st_mode), "the FIFO was replaced");
	ck_assert_int_eq(mkdir(dir, 0700), 0);
	ck_assert_int_eq(catacal_file_write_atomic(dir, "x", 1, &d), CATACAL_E_IO);
	ck_assert_int_eq(lstat(dir, &st), 0);
	ck_assert(S_ISDIR(st.st_mode));
	/* through a link to a FIFO, too */
	ck_assert_int_eq(symlink("fifo", tu_tmp("to-fifo")), 0);
	ck_assert_int_eq(catacal_file_write_atomic(tu_tmp("to-fifo"), "x", 1, &d), CATACAL_E_IO);
	ck_assert_int_eq(count_names(tu_tmpdir(), ".tmp"), 0);
}
END_TEST

/* D9: a name of NAME_MAX (255) bytes can be written: the temp name is cut to fit. */
START_TEST(t_atomic_long_name)
{
	struct catacal_diag d;
	char name[256], *text;
	const char *path;

	memset(name, 'n', 255);
	name[255] = '\0';
	memcpy(name + 248, ".params", 7);
	path = tu_tmp(name);
	ck_assert_msg(catacal_file_write_atomic(path, "long\n", 5, &d) == CATACAL_OK, "%s", d.msg);
	text = tu_read_file(path, NULL);
	ck_assert_ptr_nonnull(text);
	ck_assert_str_eq(text, "long\n");
	free(text);
	ck_assert_int_eq(count_names(tu_tmpdir(), "catacal.tmp"), 0);
}
END_TEST

/* D6: temps of a dead writer are removed, a live writer's are kept. */
START_TEST(t_stale_temps)
{
	struct catacal_diag d;
	char dead[64], live[64];
	pid_t pid = fork();
	int removed = -1, status;

	ck_assert_int_ge(pid, 0);
	if (pid == 0)
		_exit(0);
	ck_assert_int_eq(waitpid(pid, &status, 0), pid); /* pid is now a process that is gone */
	snprintf(dead, sizeof dead, ".out.params.catacal.tmp.%ld.AbC123", (long)pid);
	snprintf(live, sizeof live, ".out.params.catacal.tmp.%ld.XyZ789", (long)getppid());
	tu_write_file(tu_tmp(dead), "torn", 4);
	tu_write_file(tu_tmp(live), "busy", 4);
	tu_write_file(tu_tmp("out.params.catacal.tmp.notapid"), "mine", 4);
	ck_assert_int_eq(catacal_file_clean_stale(tu_tmpdir(), &removed, &d), CATACAL_OK);
	ck_assert_int_eq(removed, 1);
	ck_assert_int_eq(access(tu_tmp(dead), F_OK), -1);
	ck_assert_int_eq(access(tu_tmp(live), F_OK), 0);
	ck_assert_int_eq(access(tu_tmp("out.params.catacal.tmp.notapid"), F_OK), 0);
	ck_assert_int_eq(catacal_file_clean_stale(tu_tmp("no-such-dir"), NULL, &d), CATACAL_E_IO);
}
END_TEST

static void write_staged(const char *path, const char *text)
{
	struct catacal_diag d;

	ck_assert_int_eq(catacal_file_write_atomic(path, text, strlen(text), &d), CATACAL_OK);
}

static void assert_text(const char *path, const char *want)
{
	char *text = tu_read_file(path, NULL);

	ck_assert_ptr_nonnull(text);
	ck_assert_str_eq(text, want);
	free(text);
}

/* D3: a set's outputs change together, after all are written, or not at all. */
START_TEST(t_file_set)
{
	struct catacal_file_set *s;
	struct catacal_diag d;
	const char *sa, *sb, *sc;
	const char *a = tu_tmp("a.out"), *b = tu_tmp("b.out");

	tu_write_file(a, "old a", 5);
	tu_write_file(b, "old b", 5);
	s = catacal_file_set_new();
	ck_assert_ptr_nonnull(s);
	ck_assert_int_eq(catacal_file_set_add(s, a, &sa, &d), CATACAL_OK);
	ck_assert_int_eq(catacal_file_set_add(s, b, &sb, &d), CATACAL_OK);
	ck_assert_int_eq(catacal_file_set_add(s, a, &sc, &d), CATACAL_E_INVAL); /* twice */
	write_staged(sa, "new a");
	write_staged(sb, "new b");
	assert_text(a, "old a"); /* nothing changes before the commit */
	assert_text(b, "old b");
	ck_assert_int_eq(catacal_file_set_commit(s, &d), CATACAL_OK);
	assert_text(a, "new a");
	assert_text(b, "new b");
	catacal_file_set_free(s);
	ck_assert_int_eq(count_names(tu_tmpdir(), "catacal.tmp"), 0);

	/* a set abandoned (the run failed): old files, no temps */
	s = catacal_file_set_new();
	ck_assert_int_eq(catacal_file_set_add(s, a, &sa, &d), CATACAL_OK);
	write_staged(sa, "newer a");
	catacal_file_set_free(s);
	assert_text(a, "new a");
	ck_assert_int_eq(count_names(tu_tmpdir(), "catacal.tmp"), 0);

	/* the commit fails on the second target (it became a directory): the first keeps its
	 * old contents */
	s = catacal_file_set_new();
	ck_assert_int_eq(catacal_file_set_add(s, a, &sa, &d), CATACAL_OK);
	ck_assert_int_eq(catacal_file_set_add(s, tu_tmp("c.out"), &sc, &d), CATACAL_OK);
	write_staged(sa, "newest a");
	write_staged(sc, "new c");
	ck_assert_int_eq(mkdir(tu_tmp("c.out"), 0700), 0);
	ck_assert_int_eq(catacal_file_set_commit(s, &d), CATACAL_E_IO);
	assert_text(a, "new a");
	catacal_file_set_free(s);
	ck_assert_int_eq(count_names(tu_tmpdir(), "catacal.tmp"), 0);
	/* a non-regular target is refused when it is added, before anything is written */
	s = catacal_file_set_new();
	ck_assert_int_eq(catacal_file_set_add(s, tu_tmp("c.out"), &sc, &d), CATACAL_E_IO);
	catacal_file_set_free(s);
}
END_TEST

/* ---- the tools' outputs: catacal-lut and catacal-unwarp (D2, D5, D6) ------------------- */

#define CAM_TEXT                                                                            \
	"catacal_params = 1\nimage_width = 640\nimage_height = 480\nu0_px = 319.68\n"        \
	"v0_px = 235.86\nk = 3.92\nalpha_px = 391.44\ndx_mm = 0.6\ndy_mm = -0.4\ndz_mm = -3.7\n" \
	"psi_rad = 0.3\naspect = 1\n"

/* D5: catacal-lut refuses finite absurd models and keeps the old table. */
START_TEST(t_lut_absurd)
{
	static const char *const absurd[] = {"u0_px = 1e300", "alpha_px = 1e-300", "k = 1e308"};
	char text[512], *out, *lut;
	size_t i;
	int rc;

	tu_write_file(tu_tmp("old.lut"), "old", 3);
	for (i = 0; i < sizeof absurd / sizeof absurd[0]; i++) {
		const char *key = absurd[i];
		char *p, *eq;

		snprintf(text, sizeof text, "%s", CAM_TEXT);
		eq = strchr(key, '=');
		p = strstr(text, "\n") + 1;
		while (strncmp(p, key, (size_t)(eq - key)) != 0)
			p = strchr(p, '\n') + 1;
		/* replace that line */
		{
			char rest[512], *nl = strchr(p, '\n');

			snprintf(rest, sizeof rest, "%s", nl);
			snprintf(p, sizeof text - (size_t)(p - text), "%s%s", key, rest);
		}
		tu_write_file(tu_tmp("absurd.params"), text, strlen(text));
		rc = tu_run(&out, "%s/bin/catacal-lut %s --view pano -o %s", BUILD_DIR,
		            tu_tmp("absurd.params"), tu_tmp("old.lut"));
		ck_assert_msg(rc == 3, "%s: exit %d: %s", key, rc, out);
		ck_assert_msg(strstr(out, "physically implausible") != NULL, "%s", out);
		free(out);
		lut = tu_read_file(tu_tmp("old.lut"), NULL);
		ck_assert_str_eq(lut, "old");
		free(lut);
	}
	tu_write_file(tu_tmp("cam.params"), CAM_TEXT, strlen(CAM_TEXT));
	rc = tu_run(&out, "%s/bin/catacal-lut -q %s --view pano --width 360 -o %s", BUILD_DIR,
	            tu_tmp("cam.params"), tu_tmp("old.lut"));
	ck_assert_msg(rc == 0, "%s", out);
	free(out);
	ck_assert_int_eq(count_names(tu_tmpdir(), "catacal.tmp"), 0);
}
END_TEST

/* D2: catacal-unwarp never writes over its input frames, under any name. */
START_TEST(t_unwarp_not_input)
{
	char *out, *before, *after;
	size_t n0, n1;
	int rc;

	tu_write_file(tu_tmp("cam.params"), CAM_TEXT, strlen(CAM_TEXT));
	rc = tu_run(&out,
	            "%s/bin/catacal-lut -q %s --view pano --width 360 -o %s && mkdir %s && "
	            "cp %s/data/modern-640x480.pgm %s/f.pgm && ln -s f.pgm %s/alias.pgm",
	            BUILD_DIR, tu_tmp("cam.params"), tu_tmp("p.lut"), tu_tmp("in"), TOP, tu_tmp("in"),
	            tu_tmp("in"));
	ck_assert_msg(rc == 0, "%s", out);
	free(out);
	before = tu_read_file(tu_tmp("in/f.pgm"), &n0);
	/* the same file, through a symlink, and the same directory under another name */
	rc = tu_run(&out, "%s/bin/catacal-unwarp -q %s %s -o %s", BUILD_DIR, tu_tmp("p.lut"),
	            tu_tmp("in/f.pgm"), tu_tmp("in/f.pgm"));
	ck_assert_msg(rc == 2 && strstr(out, "refusing to overwrite"), "exit %d: %s", rc, out);
	free(out);
	rc = tu_run(&out, "%s/bin/catacal-unwarp -q %s %s -o %s", BUILD_DIR, tu_tmp("p.lut"),
	            tu_tmp("in/f.pgm"), tu_tmp("in/alias.pgm"));
	ck_assert_msg(rc == 2, "exit %d: %s", rc, out);
	free(out);
	rc = tu_run(&out, "%s/bin/catacal-unwarp -q %s %s -o %s/../in", BUILD_DIR, tu_tmp("p.lut"),
	            tu_tmp("in"), tu_tmp("in"));
	ck_assert_msg(rc == 2 && strstr(out, "input directory"), "exit %d: %s", rc, out);
	free(out);
	after = tu_read_file(tu_tmp("in/f.pgm"), &n1);
	ck_assert_uint_eq(n0, n1);
	ck_assert(memcmp(before, after, n0) == 0);
	free(before);
	free(after);
	/* another directory is fine */
	rc = tu_run(&out, "%s/bin/catacal-unwarp -q %s %s -o %s", BUILD_DIR, tu_tmp("p.lut"),
	            tu_tmp("in"), tu_tmp("out"));
	ck_assert_msg(rc == 0, "exit %d: %s", rc, out);
	free(out);
	ck_assert_int_eq(access(tu_tmp("out/f.pgm"), F_OK), 0);
}
END_TEST

/* D6: a YUYV stream ending inside a frame (through a pipe) leaves no temp and no output. */
START_TEST(t_unwarp_stream_cut)
{
	char *out;
	int rc;

	tu_write_file(tu_tmp("cam.params"), CAM_TEXT, strlen(CAM_TEXT));
	rc = tu_run(&out, "%s/bin/catacal-lut -q %s --view pano --width 360 -o %s", BUILD_DIR,
	            tu_tmp("cam.params"), tu_tmp("p.lut"));
	ck_assert_msg(rc == 0, "%s", out);
	free(out);
	tu_write_file(tu_tmp("old.grey"), "old", 3);
	/* one and a half 640x480 YUYV frames */
	rc = tu_run(&out, "head -c 921600 /dev/zero | %s/bin/catacal-unwarp --yuyv %s - -o %s",
	            BUILD_DIR, tu_tmp("p.lut"), tu_tmp("old.grey"));
	ck_assert_msg(rc == 3 && strstr(out, "ends inside a frame"), "exit %d: %s", rc, out);
	free(out);
	out = tu_read_file(tu_tmp("old.grey"), NULL);
	ck_assert_str_eq(out, "old");
	free(out);
	ck_assert_int_eq(count_names(tu_tmpdir(), ".tmp"), 0);
}
END_TEST

Suite *catacal_suite_files(void);
Suite *catacal_suite_files(void)
{
	Suite *s = suite_create("files");
	TCase *tc = tu_tcase("pattern", 10);

	tcase_add_test(tc, t_pattern_default);
	tcase_add_test(tc, t_pattern_check);
	tcase_add_test(tc, t_pattern_round_trip);
	tcase_add_test(tc, t_pattern_malformed);
	suite_add_tcase(s, tc);
	tc = tu_tcase("params", 30);
	tcase_add_test(tc, t_params_round_trip);
	tcase_add_test(tc, t_params_malformed);
	tcase_add_test(tc, t_read_limits);
	suite_add_tcase(s, tc);
	tc = tu_tcase("atomic", 30);
	tcase_add_test(tc, t_atomic_symlink);
	tcase_add_test(tc, t_atomic_nonregular);
	tcase_add_test(tc, t_atomic_long_name);
	tcase_add_test(tc, t_stale_temps);
	tcase_add_test(tc, t_file_set);
	suite_add_tcase(s, tc);
	tc = tu_tcase("tools", 60);
	tcase_add_test(tc, t_lut_absurd);
	tcase_add_test(tc, t_unwarp_not_input);
	tcase_add_test(tc, t_unwarp_stream_cut);
	suite_add_tcase(s, tc);
	return s;
}
