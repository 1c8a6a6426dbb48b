/*
 * The install directory (see install.h): generations, their manifests, the `current`
 * symlink as the one commit point.
 */
#include <dirent.h>
#include <errno.h>
#include <fcntl.h>
#include <limits.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <time.h>
#include <unistd.h>

#include "catacal/file.h"
#include "catacal/text.h"
#include "catacal/robotd_install.h"

#define CURRENT	     "current"
#define CURRENT_TMP  ".current.tmp"
#define MANIFEST     "manifest"
#define LOCKFILE     ".lock"
#define GEN_PREFIX   "gen-"
#define MANIFEST_MAX (64 * 1024)

/* ---- names and paths ------------------------------------------------------------------ */

static int join(char *out, size_t size, const char *a, const char *b, struct catacal_diag *diag)
{
	int n = b ? snprintf(out, size, "%s/%s", a, b) : snprintf(out, size, "%s", a);

	if (n < 0 || (size_t)n >= size)
		return catacal_diag_set(diag, CATACAL_E_INVAL, "%s/%s: path too long", a,
					b ? b : "");
	return CATACAL_OK;
}

/* "gen-" and 1 .. 9 digits: its number, else -1. */
static long gen_number(const char *name)
{
	const char *p;
	long v = 0;

	if (strncmp(name, GEN_PREFIX, 4) != 0 || !name[4] || strlen(name + 4) > 9)
		return -1;
	for (p = name + 4; *p; p++) {
		if (*p < '0' || *p > '9')
			return -1;
		v = 10 * v + (*p - '0');
	}
	return v;
}

static int valid_file_name(const char *s)
{
	size_t i, n = strlen(s);

	if (n == 0 || n >= INSTALL_NAME_MAX || s[0] == '.' || strcmp(s, MANIFEST) == 0)
		return 0;
	for (i = 0; i < n; i++) {
		char c = s[i];

		if (!((c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
		      c == '.' || c == '_' || c == '-'))
			return 0;
	}
	return 1;
}

static int errno_diag(struct catacal_diag *diag, const char *what, const char *path)
{
	int err = errno;

	return catacal_diag_set(diag, CATACAL_E_IO, "%s %s: %s", what, path, strerror(err));
}

/* Make the directory entries of @p dir durable (best effort, as file.c does). */
static void fsync_dir(const char *dir)
{
	int fd = open(dir, O_RDONLY | O_DIRECTORY);

	if (fd >= 0) {
		fsync(fd);
		close(fd);
	}
}

int install_prepare(const char *dir, struct catacal_diag *diag)
{
	char path[PATH_MAX], *p;
	struct stat st;

	catacal_diag_clear(diag);
	if (join(path, sizeof path, dir, NULL, diag))
		return CATACAL_E_INVAL;
	for (p = path + 1;; p++) {
		if (*p == '/' || !*p) {
			char c = *p;

			*p = '\0';
			if (mkdir(path, 0755) != 0 && errno != EEXIST)
				return errno_diag(diag, "cannot create", path);
			*p = c;
			if (!c)
				break;
		}
	}
	if (stat(dir, &st) != 0 || !S_ISDIR(st.st_mode))
		return catacal_diag_set(diag, CATACAL_E_IO, "%s: not a directory", dir);
	return CATACAL_OK;
}

/* ---- the lock -------------------------------------------------------------------------- */

int install_lock(const char *dir, int wait_ms, int *fd, struct catacal_diag *diag)
{
	char path[PATH_MAX];
	struct flock fl;
	int waited = 0;

	catacal_diag_clear(diag);
	*fd = -1;
	if (join(path, sizeof path, dir, LOCKFILE, diag))
		return CATACAL_E_INVAL;
	*fd = open(path, O_RDWR | O_CREAT, 0644);
	if (*fd < 0)
		return errno_diag(diag, "cannot open", path);
	for (;;) {
		memset(&fl, 0, sizeof fl);
		fl.l_type = F_WRLCK;
		fl.l_whence = SEEK_SET;
		if (fcntl(*fd, F_SETLK, &fl) == 0)
			return CATACAL_OK;
		if (errno != EACCES && errno != EAGAIN && errno != EINTR) {
			int rc = errno_diag(diag, "cannot lock", path);

			close(*fd);
			*fd = -1;
			return rc;
		}
		if (waited >= wait_ms)
			break;
		{
			struct timespec ts = {0, 50 * 1000000L};

			nanosleep(&ts, NULL);
			waited += 50;
		}
	}
	memset(&fl, 0, sizeof fl);
	fl.l_type = F_WRLCK;
	fl.l_whence = SEEK_SET;
	fl.l_pid = 0;
	fcntl(*fd, F_GETLK, &fl);
	close(*fd);
	*fd = -1;
	return catacal_diag_set(diag, CATACAL_E_IO,
				"%s is locked by process %ld: another catacal-robotd is installing "
				"(wait for it, or stop it)",
				path, (long)fl.l_pid);
}

void install_unlock(int fd)
{
	if (fd >= 0)
		close(fd); /* closing releases the process's fcntl locks on the file */
}

/* ---- manifests ------------------------------------------------------------------------- */

/*
 * Size and 64-bit FNV-1a hash of a file, read in chunks. Not a CRC-32: a table file ends
 * with the CRC-32 of its bytes, and the CRC-32 of data followed by its own CRC is the same
 * constant for every file.
 */
static int file_hash(const char *path, unsigned long long *size, uint64_t *hash,
		     struct catacal_diag *diag)
{
	static const size_t chunk = 64 * 1024;
	unsigned char *buf;
	uint64_t h = 0xcbf29ce484222325ull;
	int fd, rc = CATACAL_OK;

	fd = open(path, O_RDONLY);
	if (fd < 0)
		return catacal_diag_set(diag, errno == ENOENT ? CATACAL_E_NOENT : CATACAL_E_IO,
					"cannot open %s: %s", path, strerror(errno));
	buf = malloc(chunk);
	if (!buf) {
		close(fd);
		return catacal_diag_set(diag, CATACAL_E_NOMEM, "%s: out of memory", path);
	}
	*size = 0;
	for (;;) {
		ssize_t n = read(fd, buf, chunk), i;

		if (n < 0 && errno == EINTR)
			continue;
		if (n < 0) {
			rc = errno_diag(diag, "cannot read", path);
			break;
		}
		if (n == 0)
			break;
		for (i = 0; i < n; i++)
			h = (h ^ buf[i]) * 0x100000001b3ull;
		*size += (unsigned long long)n;
	}
	free(buf);
	close(fd);
	*hash = h;
	return rc;
}

/* ---- the manifest's keys, read with the host's table-driven reader ---- */

/* What the key parsers need besides the generation. */
struct manifest_ctx {
	const char *name; /* the generation's directory name */
	int version_seen;
};

/* catacal_install = 1: the first line, and only there (a second one is "the first key must
 * be", CATACAL_E_VERSION, as if a manifest started anew) */
static int parse_version(const struct catacal_kv *kv, const struct catacal_kv_key *key,
			 void *target, void *user, struct catacal_diag *diag)
{
	struct manifest_ctx *x = user;
	int v;

	(void)target;
	if (x->version_seen)
		return catacal_diag_set(diag, CATACAL_E_VERSION,
					"%s:%d: the first key must be '%s = %d'", kv->name,
					kv->lineno, key->name, INSTALL_MANIFEST_VERSION);
	x->version_seen = 1;
	return catacal_kv_version(kv, "install manifest", INSTALL_MANIFEST_VERSION, &v, diag);
}

/* generation = N, the number of the directory's name */
static int parse_generation(const struct catacal_kv *kv, const struct catacal_kv_key *key,
			    void *target, void *user, struct catacal_diag *diag)
{
	const struct install_gen *g = target;
	const struct manifest_ctx *x = user;
	int v, rc = catacal_kv_int(kv, 0, 999999999, &v, diag);

	(void)key;
	if (rc)
		return rc;
	if (v != g->number)
		return catacal_diag_set(diag, CATACAL_E_RANGE, "%s:%d: generation %d in directory %s",
					kv->name, kv->lineno, v, x->name);
	return CATACAL_OK;
}

/* previous = gen-N, another generation */
static int parse_previous(const struct catacal_kv *kv, const struct catacal_kv_key *key,
			  void *target, void *user, struct catacal_diag *diag)
{
	struct install_gen *g = target;
	const struct manifest_ctx *x = user;

	(void)key;
	if (gen_number(kv->value) < 0 || strcmp(kv->value, x->name) == 0)
		return catacal_diag_set(diag, CATACAL_E_RANGE,
					"%s:%d: previous = '%.40s': not another generation",
					kv->name, kv->lineno, kv->value);
	snprintf(g->previous, sizeof g->previous, "%s", kv->value);
	return CATACAL_OK;
}

/* created = TIME (UTC, ISO 8601, as written; truncated to the field) */
static int parse_created(const struct catacal_kv *kv, const struct catacal_kv_key *key,
			 void *target, void *user, struct catacal_diag *diag)
{
	struct install_gen *g = target;

	(void)key;
	(void)user;
	(void)diag;
	snprintf(g->created, sizeof g->created, "%s", kv->value);
	return CATACAL_OK;
}

/* file = NAME SIZE HASH, each name once, at most INSTALL_MAX_FILES */
static int parse_file(const struct catacal_kv *kv, const struct catacal_kv_key *key,
		      void *target, void *user, struct catacal_diag *diag)
{
	struct install_gen *g = target;
	struct install_file *f = &g->files[g->nfiles];
	char fname[INSTALL_NAME_MAX + 1];
	unsigned long long size, hash;
	int used = 0, i;

	(void)key;
	(void)user;
	if (g->nfiles == INSTALL_MAX_FILES)
		return catacal_diag_set(diag, CATACAL_E_RANGE, "%s:%d: more than %d files",
					kv->name, kv->lineno, INSTALL_MAX_FILES);
	if (sscanf(kv->value, "%64s %llu %llx%n", fname, &size, &hash, &used) != 3 ||
	    kv->value[used] != '\0' || !valid_file_name(fname))
		return catacal_diag_set(diag, CATACAL_E_PARSE,
					"%s:%d: file = '%.60s': expected NAME SIZE HASH", kv->name,
					kv->lineno, kv->value);
	memcpy(f->name, fname, strlen(fname) + 1); /* valid: shorter than the field */
	f->size = size;
	f->hash = (uint64_t)hash;
	for (i = 0; i < g->nfiles; i++)
		if (strcmp(g->files[i].name, f->name) == 0)
			return catacal_diag_set(diag, CATACAL_E_KEY, "%s:%d: file %s listed twice",
						kv->name, kv->lineno, f->name);
	g->nfiles++;
	return CATACAL_OK;
}

/* generation, previous and created may repeat (the last one counts), as manifests always
 * could: a set installed by an older daemon must still read */
#define REQ CATACAL_KV_REQUIRED
#define REP CATACAL_KV_REPEAT

static const struct catacal_kv_key manifest_keys[] = {
	{.name = "catacal_install", .type = CATACAL_KV_VERSION, .parse = parse_version,
	 .flags = REP},
	{.name = "generation", .parse = parse_generation, .flags = REQ | REP},
	{.name = "previous", .parse = parse_previous, .flags = REP},
	{.name = "created", .parse = parse_created, .flags = REQ | REP},
	{.name = "file", .parse = parse_file, .flags = REP},
};

#undef REP
#undef REQ

static const struct catacal_kv_table manifest_table = {
	.format = "install manifest",
	.version = INSTALL_MANIFEST_VERSION,
	.keys = manifest_keys,
	.nkeys = (int)(sizeof manifest_keys / sizeof manifest_keys[0]),
};

static int parse_manifest(char *text, const char *path, const char *name, struct install_gen *g,
			  struct catacal_diag *diag)
{
	struct manifest_ctx x = {name, 0};
	int lines[sizeof manifest_keys / sizeof manifest_keys[0]];

	memset(g, 0, sizeof *g);
	snprintf(g->name, sizeof g->name, "%s", name);
	g->number = gen_number(name);
	return catacal_kv_read_table(text, path, &manifest_table, g, &x, lines, NULL, diag);
}

int install_read_gen(const char *dir, const char *name, int verify, struct install_gen *g,
		     struct catacal_diag *diag)
{
	char gdir[PATH_MAX], path[PATH_MAX];
	char *text;
	int rc, i;

	catacal_diag_clear(diag);
	memset(g, 0, sizeof *g);
	if (gen_number(name) < 0)
		return catacal_diag_set(diag, CATACAL_E_RANGE, "%s/%s: not a generation name", dir,
					name);
	if (join(gdir, sizeof gdir, dir, name, diag) ||
	    join(path, sizeof path, gdir, MANIFEST, diag))
		return CATACAL_E_INVAL;
	rc = catacal_text_read(path, MANIFEST_MAX, &text, diag);
	if (rc)
		return rc;
	rc = parse_manifest(text, path, name, g, diag);
	free(text);
	if (rc || !verify)
		return rc;
	for (i = 0; i < g->nfiles; i++) {
		unsigned long long size;
		uint64_t hash;

		if (join(path, sizeof path, gdir, g->files[i].name, diag))
			return CATACAL_E_INVAL;
		rc = file_hash(path, &size, &hash, diag);
		if (rc == CATACAL_E_NOENT)
			return catacal_diag_set(diag, CATACAL_E_CORRUPT,
						"%s: missing (listed in %s)", path, MANIFEST);
		if (rc)
			return rc;
		if (size != g->files[i].size)
			return catacal_diag_set(diag, CATACAL_E_CORRUPT,
						"%s: %llu bytes, the manifest says %llu", path,
						size, g->files[i].size);
		if (hash != g->files[i].hash)
			return catacal_diag_set(
			    diag, CATACAL_E_CORRUPT,
			    "%s: hash %016llx, the manifest says %016llx: the file is "
			    "damaged",
			    path, (unsigned long long)hash, (unsigned long long)g->files[i].hash);
	}
	return CATACAL_OK;
}

/* The generation `current` names: 1 found, 0 no `current`, or a negative code. */
static int read_current_name(const char *dir, char *name, size_t size, struct catacal_diag *diag)
{
	char path[PATH_MAX];
	ssize_t n;

	if (join(path, sizeof path, dir, CURRENT, diag))
		return CATACAL_E_INVAL;
	n = readlink(path, name, size - 1);
	if (n < 0) {
		if (errno == ENOENT)
			return 0;
		return errno_diag(diag, "cannot read the symlink", path);
	}
	name[n] = '\0';
	if (gen_number(name) < 0)
		return catacal_diag_set(diag, CATACAL_E_RANGE, "%s -> '%.60s': not a generation",
					path, name);
	return 1;
}

int install_current(const char *dir, struct install_gen *g, struct catacal_diag *diag)
{
	char name[INSTALL_NAME_MAX];
	int rc;

	catacal_diag_clear(diag);
	memset(g, 0, sizeof *g);
	rc = read_current_name(dir, name, sizeof name, diag);
	if (rc < 0)
		return rc;
	if (rc == 0)
		return catacal_diag_set(diag, CATACAL_E_NOENT, "%s: no calibration installed yet",
					dir);
	return install_read_gen(dir, name, 1, g, diag);
}

static int write_manifest(const char *dir, const struct install_gen *g, struct catacal_diag *diag)
{
	char gdir[PATH_MAX], path[PATH_MAX];
	char *text = NULL;
	size_t len = 0;
	FILE *f;
	int i, rc;

	if (join(gdir, sizeof gdir, dir, g->name, diag) ||
	    join(path, sizeof path, gdir, MANIFEST, diag))
		return CATACAL_E_INVAL;
	f = open_memstream(&text, &len);
	if (!f)
		return catacal_diag_set(diag, CATACAL_E_NOMEM, "%s: out of memory", path);
	fprintf(f, "catacal_install = %d\n", INSTALL_MANIFEST_VERSION);
	fprintf(f, "# written by catacal-robotd last, after every file below; a file that does "
		   "not match is damaged\n");
	fprintf(f, "generation = %ld\n", g->number);
	if (g->previous[0])
		fprintf(f, "previous = %s\n", g->previous);
	fprintf(f, "created = %s\n", g->created);
	for (i = 0; i < g->nfiles; i++)
		fprintf(f, "file = %s %llu %016llx\n", g->files[i].name, g->files[i].size,
			(unsigned long long)g->files[i].hash);
	if (fclose(f) != 0 || !text) {
		free(text);
		return catacal_diag_set(diag, CATACAL_E_NOMEM, "%s: out of memory", path);
	}
	rc = catacal_file_write_atomic(path, text, len, diag);
	free(text);
	return rc;
}

/* ---- the symlink ----------------------------------------------------------------------- */

static int make_tmp_link(const char *dir, const char *target, struct catacal_diag *diag)
{
	char tmp[PATH_MAX];

	if (join(tmp, sizeof tmp, dir, CURRENT_TMP, diag))
		return CATACAL_E_INVAL;
	if (unlink(tmp) != 0 && errno != ENOENT)
		return errno_diag(diag, "cannot remove", tmp);
	if (symlink(target, tmp) != 0)
		return errno_diag(diag, "cannot create the symlink", tmp);
	return CATACAL_OK;
}

/* The commit point: rename(2) replaces `current` atomically. */
static int swap_link(const char *dir, struct catacal_diag *diag)
{
	char tmp[PATH_MAX], cur[PATH_MAX];

	if (join(tmp, sizeof tmp, dir, CURRENT_TMP, diag) ||
	    join(cur, sizeof cur, dir, CURRENT, diag))
		return CATACAL_E_INVAL;
	if (rename(tmp, cur) != 0)
		return errno_diag(diag, "cannot rename the symlink over", cur);
	fsync_dir(dir);
	return CATACAL_OK;
}

/* ---- removing ------------------------------------------------------------------------ */

/* Remove a generation directory and its files (one level: generations hold files only). */
static int remove_gen(const char *dir, const char *name, struct catacal_diag *diag)
{
	char gdir[PATH_MAX], path[PATH_MAX];
	struct dirent *e;
	DIR *d;
	int rc = CATACAL_OK;

	if (join(gdir, sizeof gdir, dir, name, diag))
		return CATACAL_E_INVAL;
	d = opendir(gdir);
	if (!d)
		return errno == ENOENT ? CATACAL_OK : errno_diag(diag, "cannot open", gdir);
	while ((e = readdir(d)) != NULL) {
		if (strcmp(e->d_name, ".") == 0 || strcmp(e->d_name, "..") == 0)
			continue;
		if (join(path, sizeof path, gdir, e->d_name, diag)) {
			rc = CATACAL_E_INVAL;
			break;
		}
		if (unlink(path) != 0 && errno != ENOENT) {
			rc = errno_diag(diag, "cannot remove", path);
			break;
		}
	}
	closedir(d);
	if (rc == CATACAL_OK && rmdir(gdir) != 0 && errno != ENOENT)
		rc = errno_diag(diag, "cannot remove", gdir);
	return rc;
}

int install_cleanup(const char *dir, int *removed, struct catacal_diag *diag)
{
	char cur[INSTALL_NAME_MAX] = "", path[PATH_MAX];
	struct install_gen g;
	struct dirent *e;
	DIR *d;
	int rc, count = 0;

	catacal_diag_clear(diag);
	if (removed)
		*removed = 0;
	rc = read_current_name(dir, cur, sizeof cur, diag);
	if (rc < 0)
		return rc;
	memset(&g, 0, sizeof g);
	if (rc == 1) {
		/* never guess: if the manifest cannot be read, its previous set is unknown */
		rc = install_read_gen(dir, cur, 0, &g, diag);
		if (rc)
			return rc;
	}
	d = opendir(dir);
	if (!d)
		return errno_diag(diag, "cannot open", dir);
	rc = CATACAL_OK;
	while ((e = readdir(d)) != NULL) {
		const char *n = e->d_name;
		int tmp = strstr(n, ".tmp.") != NULL || strcmp(n, CURRENT_TMP) == 0;

		if (gen_number(n) >= 0) {
			if (strcmp(n, cur) == 0 || strcmp(n, g.previous) == 0)
				continue;
			rc = remove_gen(dir, n, diag);
		} else if (tmp) {
			if (join(path, sizeof path, dir, n, diag))
				rc = CATACAL_E_INVAL;
			else if (unlink(path) != 0 && errno != ENOENT)
				rc = errno_diag(diag, "cannot remove", path);
		} else {
			continue;
		}
		if (rc)
			break;
		count++;
	}
	closedir(d);
	if (count)
		fsync_dir(dir);
	if (removed)
		*removed = count;
	return rc;
}

/* ---- install and revert --------------------------------------------------------------- */

/* The next generation number: above every generation present, used or not. */
static int next_number(const char *dir, long *next, struct catacal_diag *diag)
{
	struct dirent *e;
	long max = 0;
	DIR *d = opendir(dir);

	if (!d)
		return errno_diag(diag, "cannot open", dir);
	while ((e = readdir(d)) != NULL) {
		long v = gen_number(e->d_name);

		if (v > max)
			max = v;
	}
	closedir(d);
	if (max >= 999999999L)
		return catacal_diag_set(diag, CATACAL_E_RANGE, "%s: generation numbers exhausted",
					dir);
	*next = max + 1;
	return CATACAL_OK;
}

int install_commit_steps(int n)
{
	return n + 5;
}

#define STEP()                                                                                     \
	do {                                                                                       \
		if (steps >= 0 && ++done >= steps) {                                               \
			rc = INSTALL_STOPPED;                                                      \
			goto stopped;                                                              \
		}                                                                                  \
	} while (0)

/* The items of a new set: a valid name and a writer each, no name twice. */
static int check_items(const struct install_item *items, int n, struct catacal_diag *diag)
{
	int i, j;

	for (i = 0; i < n; i++) {
		if (!items[i].name || !valid_file_name(items[i].name) || !items[i].write)
			return catacal_diag_set(diag, CATACAL_E_INVAL, "install: bad file name '%s'",
						items[i].name ? items[i].name : "(null)");
		for (j = 0; j < i; j++)
			if (strcmp(items[i].name, items[j].name) == 0)
				return catacal_diag_set(diag, CATACAL_E_INVAL,
							"install: file name '%s' given twice",
							items[i].name);
	}
	return CATACAL_OK;
}

/* The new generation's name, number, previous generation (the current one) and time. */
static int plan_gen(const char *dir, struct install_gen *g, struct catacal_diag *diag)
{
	char cur[INSTALL_NAME_MAX] = "";
	struct tm tm;
	time_t now;
	int rc;

	memset(g, 0, sizeof *g);
	rc = read_current_name(dir, cur, sizeof cur, diag);
	if (rc < 0)
		return rc;
	rc = next_number(dir, &g->number, diag);
	if (rc)
		return rc;
	snprintf(g->name, sizeof g->name, GEN_PREFIX "%06ld", g->number);
	snprintf(g->previous, sizeof g->previous, "%s", cur);
	now = time(NULL);
	gmtime_r(&now, &tm);
	strftime(g->created, sizeof g->created, "%Y-%m-%dT%H:%M:%SZ", &tm);
	return CATACAL_OK;
}

/* The manifest's entries of the @p n files in @p gdir, from the files as they are on disk. */
static int list_files(const char *gdir, const struct install_item *items, int n,
		      struct install_gen *g, struct catacal_diag *diag)
{
	char path[PATH_MAX];
	int i, rc;

	for (i = 0; i < n; i++) {
		snprintf(g->files[i].name, sizeof g->files[i].name, "%s", items[i].name);
		if (join(path, sizeof path, gdir, items[i].name, diag))
			return CATACAL_E_INVAL;
		rc = file_hash(path, &g->files[i].size, &g->files[i].hash, diag);
		if (rc)
			return rc;
	}
	g->nfiles = n;
	return CATACAL_OK;
}

int install_commit(const char *dir, const struct install_item *items, int n, int steps,
		   struct install_gen *out, struct catacal_diag *diag)
{
	char gdir[PATH_MAX], path[PATH_MAX];
	struct install_gen g;
	int rc, i, done = 0, made = 0;

	catacal_diag_clear(diag);
	if (!dir || (n > 0 && !items) || n < 0 || n > INSTALL_MAX_FILES)
		return catacal_diag_set(diag, CATACAL_E_INVAL,
					"install: bad arguments (%d files, at "
					"most %d)",
					n, INSTALL_MAX_FILES);
	rc = check_items(items, n, diag);
	if (rc == CATACAL_OK)
		rc = plan_gen(dir, &g, diag);
	if (rc)
		return rc;
	if (join(gdir, sizeof gdir, dir, g.name, diag))
		return CATACAL_E_INVAL;

	/* 1: the new generation, invisible until `current` names it */
	if (mkdir(gdir, 0755) != 0)
		return errno_diag(diag, "cannot create", gdir);
	made = 1;
	fsync_dir(dir);
	STEP();

	/* 2 .. n + 1: the files, each written atomically (temp file, fsync, rename) */
	for (i = 0; i < n; i++) {
		if (join(path, sizeof path, gdir, items[i].name, diag)) {
			rc = CATACAL_E_INVAL;
			goto fail;
		}
		rc = items[i].write(path, items[i].obj, diag);
		if (rc)
			goto fail;
		STEP();
	}

	/* n + 2: the manifest, from the files as they are on disk */
	rc = list_files(gdir, items, n, &g, diag);
	if (rc)
		goto fail;
	rc = write_manifest(dir, &g, diag);
	if (rc)
		goto fail;
	fsync_dir(gdir);
	STEP();

	/* n + 3, n + 4: the temporary symlink, renamed over `current`: the commit */
	rc = make_tmp_link(dir, g.name, diag);
	if (rc)
		goto fail;
	STEP();
	rc = swap_link(dir, diag);
	if (rc)
		goto fail;
	made = 0;
	STEP();

	/*
	 * n + 5: what nothing refers to any more. The set is installed whatever happens
	 * here; what a failure leaves is removed at the next start.
	 */
	{
		struct catacal_diag ignore;

		install_cleanup(dir, NULL, &ignore);
	}
	if (out)
		*out = g;
	return CATACAL_OK;

fail:
	if (made) {
		struct catacal_diag ignore;
		char tmp[PATH_MAX];

		remove_gen(dir, g.name, &ignore);
		if (join(tmp, sizeof tmp, dir, CURRENT_TMP, &ignore) == CATACAL_OK)
			unlink(tmp);
	}
	return rc;
stopped:
	if (out)
		*out = g;
	return rc;
}

int install_revert(const char *dir, int steps, struct install_gen *out, struct catacal_diag *diag)
{
	struct install_gen cur, prev;
	int rc, done = 0;

	catacal_diag_clear(diag);
	rc = install_current(dir, &cur, diag);
	if (rc == CATACAL_E_NOENT)
		return catacal_diag_set(diag, CATACAL_E_NOENT,
					"%s: nothing installed, nothing to "
					"revert",
					dir);
	if (rc)
		return rc;
	if (!cur.previous[0])
		return catacal_diag_set(diag, CATACAL_E_NOENT,
					"%s: %s is the first calibration installed: there is no "
					"previous one to revert to",
					dir, cur.name);
	rc = install_read_gen(dir, cur.previous, 1, &prev, diag);
	if (rc == CATACAL_E_NOENT)
		return catacal_diag_set(diag, CATACAL_E_NOENT,
					"%s: the previous calibration %s is gone", dir,
					cur.previous);
	if (rc)
		return rc;

	/* 1: the previous set now names the current one as its previous (atomic write) */
	snprintf(prev.previous, sizeof prev.previous, "%s", cur.name);
	rc = write_manifest(dir, &prev, diag);
	if (rc)
		return rc;
	STEP();
	/* 2, 3: the symlink, as for an install */
	rc = make_tmp_link(dir, prev.name, diag);
	if (rc)
		return rc;
	STEP();
	rc = swap_link(dir, diag);
	if (rc)
		return rc;
	if (out)
		*out = prev;
	return CATACAL_OK;
stopped:
	if (out)
		*out = prev;
	return rc;
}
