/*
 * Table files (layout in catacal/lut.h), tables in malloc'd memory, and the CPU check
 * behind catacal_simd_detect().
 *
 * The reader trusts nothing: it checks magic, version and header size first (so a file
 * from a newer catacal says so rather than "bad CRC"), then the sizes against their
 * limits and the file's length against them before allocating anything, then the CRC,
 * then the meaning of every field, then every entry, because the remap kernels index the
 * frame with the entries without testing them.
 */
#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "catacal/file.h"
#include "catacal/lut.h"
#include "catacal/quasi.h"
#include "host.h"

#define HEADER_BYTES 128
#define NPARAMS 8
static const char magic[8] = {'C', 'A', 'T', 'A', 'C', 'L', 'U', 'T'};

enum catacal_simd catacal_simd_detect(void)
{
#if (defined(__x86_64__) || defined(__i386__)) && defined(__GNUC__)
	__builtin_cpu_init();
	if (__builtin_cpu_supports("avx2") && catacal_simd_compiled(CATACAL_SIMD_AVX2))
		return CATACAL_SIMD_AVX2;
	if (catacal_simd_compiled(CATACAL_SIMD_SSE2))
		return CATACAL_SIMD_SSE2;
#endif
	if (catacal_simd_compiled(CATACAL_SIMD_NEON))
		return CATACAL_SIMD_NEON;
	return CATACAL_SIMD_NONE;
}

int catacal_lut_make(const struct catacal_model *m, const struct catacal_lut_source *src,
                     const struct catacal_view *view, struct catacal_lut *lut)
{
	uint32_t *entries;
	size_t n;
	int w, h, rc;

	if (!lut)
		return CATACAL_E_INVAL;
	memset(lut, 0, sizeof *lut);
	rc = catacal_view_size(view, &w, &h);
	if (rc)
		return rc;
	n = (size_t)w * (size_t)h;
	entries = malloc(n * sizeof *entries);
	if (!entries)
		return CATACAL_E_NOMEM;
	rc = catacal_lut_build(m, src, view, entries, n * sizeof *entries, lut);
	if (rc) {
		free(entries);
		memset(lut, 0, sizeof *lut);
	}
	return rc;
}

void catacal_lut_free(struct catacal_lut *lut)
{
	if (!lut)
		return;
	free(lut->entries);
	lut->entries = NULL;
}

/* ---- CRC-32 (IEEE 802.3, reflected, as zlib) ------------------------------------------ */

struct crc {
	uint32_t table[256];
	uint32_t value;
};

static void crc_init(struct crc *c)
{
	uint32_t i, j, r;

	for (i = 0; i < 256; i++) {
		r = i;
		for (j = 0; j < 8; j++)
			r = r & 1 ? 0xEDB88320u ^ (r >> 1) : r >> 1;
		c->table[i] = r;
	}
	c->value = 0xFFFFFFFFu;
}

static void crc_add(struct crc *c, const void *data, size_t len)
{
	const uint8_t *p = data;
	uint32_t v = c->value;

	while (len--)
		v = c->table[(v ^ *p++) & 0xFFu] ^ (v >> 8);
	c->value = v;
}

static uint32_t crc_final(const struct crc *c)
{
	return c->value ^ 0xFFFFFFFFu;
}

/* ---- little-endian fields ------------------------------------------------------------ */

static void put32(uint8_t *p, uint32_t v)
{
	p[0] = (uint8_t)v;
	p[1] = (uint8_t)(v >> 8);
	p[2] = (uint8_t)(v >> 16);
	p[3] = (uint8_t)(v >> 24);
}

static void put64(uint8_t *p, uint64_t v)
{
	put32(p, (uint32_t)v);
	put32(p + 4, (uint32_t)(v >> 32));
}

static void putd(uint8_t *p, double d)
{
	uint64_t v;

	memcpy(&v, &d, sizeof v);
	put64(p, v);
}

static uint32_t get32(const uint8_t *p)
{
	return (uint32_t)p[0] | (uint32_t)p[1] << 8 | (uint32_t)p[2] << 16 | (uint32_t)p[3] << 24;
}

static uint64_t get64(const uint8_t *p)
{
	return (uint64_t)get32(p) | (uint64_t)get32(p + 4) << 32;
}

static double getd(const uint8_t *p)
{
	uint64_t v = get64(p);
	double d;

	memcpy(&d, &v, sizeof d);
	return d;
}

/* view <-> the 8 parameter slots of the header */
static void view_to_params(const struct catacal_view *v, double p[NPARAMS])
{
	memset(p, 0, NPARAMS * sizeof *p);
	switch (v->kind) {
	case CATACAL_VIEW_PANO:
		p[0] = v->u.pano.azimuth_start;
		p[1] = v->u.pano.azimuth_range;
		p[2] = v->u.pano.elev_min;
		p[3] = v->u.pano.elev_max;
		p[4] = v->u.pano.flip;
		break;
	case CATACAL_VIEW_EQUIRECT:
		p[0] = v->u.equirect.azimuth_start;
		p[1] = v->u.equirect.azimuth_range;
		p[2] = v->u.equirect.elev_min;
		p[3] = v->u.equirect.elev_max;
		p[4] = v->u.equirect.flip;
		break;
	case CATACAL_VIEW_PERSPECTIVE:
		p[0] = v->u.perspective.yaw;
		p[1] = v->u.perspective.pitch;
		p[2] = v->u.perspective.roll;
		p[3] = v->u.perspective.hfov;
		break;
	case CATACAL_VIEW_GROUND:
		p[0] = v->u.ground.camera_height_mm;
		p[1] = v->u.ground.extent_mm;
		p[2] = v->u.ground.mm_per_px;
		p[3] = v->u.ground.heading;
		break;
	}
}

/* @return the number of slots the kind uses, or 0 for an unknown kind / a bad flip */
static int params_to_view(uint32_t kind, const double p[NPARAMS], int w, int h,
                          struct catacal_view *v)
{
	memset(v, 0, sizeof *v);
	v->kind = (enum catacal_view_kind)kind;
	switch (kind) {
	case CATACAL_VIEW_PANO:
		v->u.pano.width = w;
		v->u.pano.height = h;
		v->u.pano.azimuth_start = p[0];
		v->u.pano.azimuth_range = p[1];
		v->u.pano.elev_min = p[2];
		v->u.pano.elev_max = p[3];
		if (p[4] != 0.0 && p[4] != 1.0)
			return 0;
		v->u.pano.flip = p[4] != 0.0;
		return 5;
	case CATACAL_VIEW_EQUIRECT:
		v->u.equirect.width = w;
		v->u.equirect.height = h;
		v->u.equirect.azimuth_start = p[0];
		v->u.equirect.azimuth_range = p[1];
		v->u.equirect.elev_min = p[2];
		v->u.equirect.elev_max = p[3];
		if (p[4] != 0.0 && p[4] != 1.0)
			return 0;
		v->u.equirect.flip = p[4] != 0.0;
		return 5;
	case CATACAL_VIEW_PERSPECTIVE:
		v->u.perspective.width = w;
		v->u.perspective.height = h;
		v->u.perspective.yaw = p[0];
		v->u.perspective.pitch = p[1];
		v->u.perspective.roll = p[2];
		v->u.perspective.hfov = p[3];
		return 4;
	case CATACAL_VIEW_GROUND:
		v->u.ground.camera_height_mm = p[0];
		v->u.ground.extent_mm = p[1];
		v->u.ground.mm_per_px = p[2];
		v->u.ground.heading = p[3];
		return 4;
	}
	return 0;
}

/* the version of a table file made by the quasi-central model (its last slot is 1) */
#define VERSION_QUASI 2

/* @p quasi: the table was built from a quasi-central model (version 2, slot 7 = 1) */
static int write_impl(const char *path, const struct catacal_lut *lut, int quasi,
                      struct catacal_diag *diag)
{
	double p[NPARAMS];
	struct crc crc;
	uint8_t *buf, *q;
	size_t n, len, i, bad;
	int rc;

	catacal_diag_clear(diag);
	if (!path || !lut)
		return catacal_diag_set(diag, CATACAL_E_INVAL, "lut write: no file name or table");
	rc = catacal_lut_check(lut, &bad);
	if (rc)
		return catacal_diag_set(diag, rc, "%s: refusing to write an invalid table: %s",
		                        path, catacal_strerror(rc));
	n = (size_t)lut->width * (size_t)lut->height;
	len = HEADER_BYTES + 4 * n + 4;
	buf = calloc(1, len);
	if (!buf)
		return catacal_diag_set(diag, CATACAL_E_NOMEM, "%s: out of memory", path);
	memcpy(buf, magic, sizeof magic);
	put32(buf + 8, quasi ? VERSION_QUASI : CATACAL_LUT_FILE_VERSION);
	put32(buf + 12, HEADER_BYTES);
	put32(buf + 16, (uint32_t)lut->source.width);
	put32(buf + 20, (uint32_t)lut->source.height);
	put32(buf + 24, (uint32_t)lut->width);
	put32(buf + 28, (uint32_t)lut->height);
	put32(buf + 32, (uint32_t)lut->frac_bits);
	put32(buf + 36, (uint32_t)lut->view.kind);
	put64(buf + 40, lut->model_hash);
	putd(buf + 48, lut->source.rim_radius_px);
	putd(buf + 56, lut->source.disc_radius_px);
	view_to_params(&lut->view, p);
	if (quasi)
		p[NPARAMS - 1] = 1.0; /* no view uses the last slot */
	for (i = 0; i < NPARAMS; i++)
		putd(buf + 64 + 8 * i, p[i]);
	q = buf + HEADER_BYTES;
	for (i = 0; i < n; i++, q += 4)
		put32(q, lut->entries[i]);
	crc_init(&crc);
	crc_add(&crc, buf, len - 4);
	put32(q, crc_final(&crc));
	rc = catacal_file_write_atomic(path, buf, len, diag);
	free(buf);
	return rc;
}

int catacal_lut_write(const char *path, const struct catacal_lut *lut,
                      struct catacal_diag *diag)
{
	return write_impl(path, lut, 0, diag);
}

int catacal_lut_write_quasi(const char *path, const struct catacal_lut *lut,
                            const struct catacal_quasi *q, struct catacal_diag *diag)
{
	catacal_diag_clear(diag);
	if (!q || catacal_quasi_check(q) != CATACAL_OK)
		return catacal_diag_set(diag, CATACAL_E_INVAL, "%s: no valid quasi-central model",
		                        path ? path : "lut write");
	if (lut && lut->model_hash != catacal_quasi_lut_hash(q))
		return catacal_diag_set(diag, CATACAL_E_LUT_MISMATCH,
		                        "%s: the table was not built from this model", path ? path : "");
	return write_impl(path, lut, !catacal_quasi_is_aligned(q), diag);
}

static int read_fail(FILE *f, struct catacal_lut *lut, struct catacal_diag *diag, int code,
                     const char *path, const char *what)
{
	if (f)
		fclose(f);
	free(lut->entries);
	memset(lut, 0, sizeof *lut);
	return catacal_diag_set(diag, code, "%s: %s", path, what);
}

/* @p has_hx: compare the hash with @p hx; @p kind: the model kind found (may be NULL) */
static int read_impl(const char *path, int has_hx, uint64_t hx, struct catacal_lut *lut,
                     int *kind_out, struct catacal_diag *diag)
{
	uint8_t hdr[HEADER_BYTES], tail[4], chunk[65536];
	char why[CATACAL_DIAG_MAX - 64];
	double p[NPARAMS];
	struct crc crc;
	struct stat st;
	uint32_t version, hsize, sw, sh, w, h, fb, kind, stored;
	unsigned long long want;
	size_t n, done, bad;
	FILE *f;
	int rc, used, i, vw, vh, quasi;

	if (kind_out)
		*kind_out = CATACAL_LUT_MODEL_SVP;
	catacal_diag_clear(diag);
	if (!path || !lut)
		return catacal_diag_set(diag, CATACAL_E_INVAL, "lut read: no file name or table");
	memset(lut, 0, sizeof *lut);
	f = fopen(path, "rb");
	if (!f) {
		int err = errno;

		return catacal_diag_set(diag, err == ENOENT || err == EACCES ? CATACAL_E_NOENT
		                                                             : CATACAL_E_IO,
		                        "%s: cannot open: %s", path, strerror(err));
	}
	if (fstat(fileno(f), &st) != 0 || !S_ISREG(st.st_mode))
		return read_fail(f, lut, diag, CATACAL_E_IO, path, "not a regular file");
	if (fread(hdr, 1, sizeof hdr, f) != sizeof hdr) {
		snprintf(why, sizeof why, "%lld bytes, shorter than the %d-byte table header",
		         (long long)st.st_size, HEADER_BYTES);
		return read_fail(f, lut, diag, CATACAL_E_TRUNCATED, path, why);
	}
	if (memcmp(hdr, magic, sizeof magic) != 0)
		return read_fail(f, lut, diag, CATACAL_E_CORRUPT, path,
		                 "not a catacal lookup table (bad magic, expected \"CATACLUT\")");
	version = get32(hdr + 8);
	if (version != CATACAL_LUT_FILE_VERSION && version != VERSION_QUASI) {
		snprintf(why, sizeof why, "table format version %u; this catacal reads versions %d "
		         "and %d", (unsigned)version, CATACAL_LUT_FILE_VERSION, VERSION_QUASI);
		return read_fail(f, lut, diag, CATACAL_E_VERSION, path, why);
	}
	hsize = get32(hdr + 12);
	if (hsize != HEADER_BYTES) {
		snprintf(why, sizeof why, "header size %u at byte 12, expected %d", (unsigned)hsize,
		         HEADER_BYTES);
		return read_fail(f, lut, diag, CATACAL_E_CORRUPT, path, why);
	}
	sw = get32(hdr + 16);
	sh = get32(hdr + 20);
	w = get32(hdr + 24);
	h = get32(hdr + 28);
	fb = get32(hdr + 32);
	kind = get32(hdr + 36);
	if (sw < 2 || sh < 2 || sw > CATACAL_LUT_MAX_SRC_DIM || sh > CATACAL_LUT_MAX_SRC_DIM) {
		snprintf(why, sizeof why, "source size %ux%u outside 2..%d", (unsigned)sw,
		         (unsigned)sh, CATACAL_LUT_MAX_SRC_DIM);
		return read_fail(f, lut, diag, CATACAL_E_LUT_SIZE, path, why);
	}
	if (w < 1 || h < 1 || w > CATACAL_LUT_MAX_DIM || h > CATACAL_LUT_MAX_DIM) {
		snprintf(why, sizeof why, "output size %ux%u outside 1..%d", (unsigned)w,
		         (unsigned)h, CATACAL_LUT_MAX_DIM);
		return read_fail(f, lut, diag, CATACAL_E_LUT_SIZE, path, why);
	}
	if ((int)fb != catacal_lut_frac_bits((int)sw, (int)sh)) {
		snprintf(why, sizeof why, "%u fractional bits, but a %ux%u source has %d",
		         (unsigned)fb, (unsigned)sw, (unsigned)sh,
		         catacal_lut_frac_bits((int)sw, (int)sh));
		return read_fail(f, lut, diag, CATACAL_E_LUT, path, why);
	}
	n = (size_t)w * (size_t)h;
	want = (unsigned long long)HEADER_BYTES + 4ull * n + 4ull;
	if ((unsigned long long)st.st_size < want) {
		snprintf(why, sizeof why, "truncated: %lld bytes, a %ux%u table needs %llu",
		         (long long)st.st_size, (unsigned)w, (unsigned)h, want);
		return read_fail(f, lut, diag, CATACAL_E_TRUNCATED, path, why);
	}
	if ((unsigned long long)st.st_size > want) {
		snprintf(why, sizeof why, "%llu trailing bytes after the %ux%u table",
		         (unsigned long long)st.st_size - want, (unsigned)w, (unsigned)h);
		return read_fail(f, lut, diag, CATACAL_E_CORRUPT, path, why);
	}

	lut->entries = malloc(n * sizeof *lut->entries);
	if (!lut->entries)
		return read_fail(f, lut, diag, CATACAL_E_NOMEM, path, "out of memory");
	crc_init(&crc);
	crc_add(&crc, hdr, sizeof hdr);
	for (done = 0; done < n;) {
		size_t want_n = n - done < sizeof chunk / 4 ? n - done : sizeof chunk / 4, j;

		if (fread(chunk, 4, want_n, f) != want_n)
			return read_fail(f, lut, diag, CATACAL_E_TRUNCATED, path,
			                 "the file shrank while it was read");
		crc_add(&crc, chunk, 4 * want_n);
		for (j = 0; j < want_n; j++)
			lut->entries[done + j] = get32(chunk + 4 * j);
		done += want_n;
	}
	if (fread(tail, 1, 4, f) != 4)
		return read_fail(f, lut, diag, CATACAL_E_TRUNCATED, path,
		                 "the file shrank while it was read");
	fclose(f);
	f = NULL;
	stored = get32(tail);
	if (stored != crc_final(&crc)) {
		snprintf(why, sizeof why, "CRC mismatch (stored 0x%08x, computed 0x%08x): corrupted",
		         (unsigned)stored, (unsigned)crc_final(&crc));
		return read_fail(f, lut, diag, CATACAL_E_CORRUPT, path, why);
	}

	/* the checksum is right: now what the fields mean */
	for (i = 0; i < NPARAMS; i++)
		p[i] = getd(hdr + 64 + 8 * i);
	/* version 2: the last slot says the table comes from the quasi-central model */
	quasi = version == VERSION_QUASI;
	if (quasi && p[NPARAMS - 1] != 1.0)
		return read_fail(f, lut, diag, CATACAL_E_VERSION, path,
		                 "table format version 2 (quasi-central) without its model mark "
		                 "(byte 120 = 1.0)");
	if (quasi)
		p[NPARAMS - 1] = 0.0;
	used = params_to_view(kind, p, (int)w, (int)h, &lut->view);
	if (used == 0) {
		snprintf(why, sizeof why, "unknown view kind %u or bad flip flag", (unsigned)kind);
		return read_fail(f, lut, diag, CATACAL_E_LUT_VIEW, path, why);
	}
	for (i = used; i < NPARAMS; i++)
		if (p[i] != 0.0)
			return read_fail(f, lut, diag, CATACAL_E_LUT_VIEW, path,
			                 "unused view parameter slots are not zero");
	rc = catacal_view_size(&lut->view, &vw, &vh);
	if (rc) {
		snprintf(why, sizeof why, "%s view parameters out of range",
		         catacal_view_kind_name(lut->view.kind));
		return read_fail(f, lut, diag, rc, path, why);
	}
	if ((uint32_t)vw != w || (uint32_t)vh != h) {
		snprintf(why, sizeof why, "stored size %ux%u, but the view parameters give %dx%d",
		         (unsigned)w, (unsigned)h, vw, vh);
		return read_fail(f, lut, diag, CATACAL_E_LUT_VIEW, path, why);
	}
	lut->width = (int)w;
	lut->height = (int)h;
	lut->frac_bits = (int)fb;
	lut->source.width = (int)sw;
	lut->source.height = (int)sh;
	lut->source.rim_radius_px = getd(hdr + 48);
	lut->source.disc_radius_px = getd(hdr + 56);
	lut->model_hash = get64(hdr + 40);
	rc = catacal_lut_check(lut, &bad);
	if (rc == CATACAL_E_LUT_ENTRY) {
		snprintf(why, sizeof why,
		         "entry %zu (output pixel %zu, %zu) = 0x%08x points outside the %ux%u source",
		         bad, bad % w, bad / w, (unsigned)lut->entries[bad], (unsigned)sw,
		         (unsigned)sh);
		return read_fail(f, lut, diag, rc, path, why);
	}
	if (rc) {
		snprintf(why, sizeof why, "invalid table: %s (rim %g px, disc %g px)",
		         catacal_strerror(rc), lut->source.rim_radius_px, lut->source.disc_radius_px);
		return read_fail(f, lut, diag, rc, path, why);
	}
	if (has_hx && hx != lut->model_hash) {
		snprintf(why, sizeof why,
		         "built from another calibration%s (model hash %016llx, expected %016llx)",
		         quasi ? " (a quasi-central one)" : "", (unsigned long long)lut->model_hash,
		         (unsigned long long)hx);
		return read_fail(f, lut, diag, CATACAL_E_LUT_MISMATCH, path, why);
	}
	if (kind_out)
		*kind_out = quasi ? CATACAL_LUT_MODEL_QUASI : CATACAL_LUT_MODEL_SVP;
	return CATACAL_OK;
}

int catacal_lut_read(const char *path, const struct catacal_model *expect,
                     struct catacal_lut *lut, struct catacal_diag *diag)
{
	if (expect && catacal_model_check(expect) != CATACAL_OK) {
		if (lut)
			memset(lut, 0, sizeof *lut);
		catacal_diag_clear(diag);
		return catacal_diag_set(diag, CATACAL_E_LUT_MISMATCH,
		                        "%s: the expected calibration is invalid", path ? path : "");
	}
	return read_impl(path, expect != NULL, expect ? catacal_lut_model_hash(expect) : 0, lut,
	                 NULL, diag);
}

int catacal_lut_read_quasi(const char *path, const struct catacal_quasi *expect,
                           struct catacal_lut *lut, int *model_kind, struct catacal_diag *diag)
{
	if (expect && catacal_quasi_check(expect) != CATACAL_OK) {
		if (lut)
			memset(lut, 0, sizeof *lut);
		catacal_diag_clear(diag);
		return catacal_diag_set(diag, CATACAL_E_LUT_MISMATCH,
		                        "%s: the expected calibration is invalid", path ? path : "");
	}
	return read_impl(path, expect != NULL, expect ? catacal_quasi_lut_hash(expect) : 0, lut,
	                 model_kind, diag);
}

int catacal_lut_make_file_quasi(const char *path, const struct catacal_quasi *q,
                                const struct catacal_lut_source *src,
                                const struct catacal_view *view, struct catacal_lut *out,
                                struct catacal_diag *diag)
{
	struct catacal_lut lut;
	uint32_t *ent;
	int rc, w, h;

	memset(&lut, 0, sizeof lut);
	if (out)
		memset(out, 0, sizeof *out);
	catacal_diag_clear(diag);
	if (!path || !q || !src || !view)
		return catacal_diag_set(diag, CATACAL_E_INVAL, "table: no %s",
		                        !path ? "file name" : !q ? "model" : !src ? "source" : "view");
	if ((rc = catacal_quasi_check(q)))
		return catacal_diag_set(diag, rc, "%s: the model: %s", path, catacal_strerror(rc));
	if (catacal_quasi_is_aligned(q))
		return catacal_lut_make_file(path, &q->m, src, view, out, diag);
	if ((rc = catacal_lut_source_check(src)))
		return catacal_diag_set(diag, rc,
		                        "%s: source %dx%d, rim %g px, disc %g px: sides must be 2 .. %d "
		                        "and the rim beyond the disc",
		                        path, src->width, src->height, src->rim_radius_px,
		                        src->disc_radius_px, CATACAL_LUT_MAX_SRC_DIM);
	if ((rc = catacal_view_size(view, &w, &h)))
		return catacal_diag_set(diag, rc, "%s: %s view: an option is out of range (%s)", path,
		                        catacal_view_kind_name(view->kind),
		                        catacal_view_option_ranges());
	ent = malloc((size_t)w * (size_t)h * sizeof *ent);
	if (!ent)
		return catacal_diag_set(diag, CATACAL_E_NOMEM, "%s: out of memory", path);
	rc = catacal_quasi_lut_build(q, src, view, ent, (size_t)w * (size_t)h * sizeof *ent, &lut);
	if (rc) {
		free(ent);
		return catacal_diag_set(diag, rc, "%s: building the table: %s", path,
		                        catacal_strerror(rc));
	}
	rc = catacal_lut_write_quasi(path, &lut, q, diag);
	if (rc || !out)
		catacal_lut_free(&lut);
	else
		*out = lut;
	return rc;
}
