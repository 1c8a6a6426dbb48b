/*
 * Image files by content (reading) and by extension (writing): one entry point in front of
 * the PNM, PNG and JPEG codecs, and the size rule they share.
 */
#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "catacal/file.h"
#include "catacal/imageio.h"
#include "host.h"
#include "imageio_int.h"

int catacal__imageio_check_size(const char *name, unsigned long width, unsigned long height,
                               size_t max_pixels, char *msg, size_t msgsize)
{
	size_t limit = max_pixels ? max_pixels : CATACAL_IMAGE_MAX_PIXELS;

	if (width < 1 || height < 1 || width > CATACAL_IMAGE_MAX_DIM ||
	    height > CATACAL_IMAGE_MAX_DIM) {
		snprintf(msg, msgsize, "%s: size %lux%lu: width and height must be 1 .. %d", name,
		         width, height, CATACAL_IMAGE_MAX_DIM);
		return CATACAL_E_IMAGE_SIZE;
	}
	/* both <= 16384: the product fits in 32 bits */
	if ((size_t)width * (size_t)height > limit) {
		snprintf(msg, msgsize, "%s: size %lux%lu: %zu pixels, more than the limit of %zu",
		         name, width, height, (size_t)width * (size_t)height, limit);
		return CATACAL_E_IMAGE_LIMIT;
	}
	return CATACAL_OK;
}

int catacal__imageio_open(const char *path, FILE **f, unsigned long long *size,
                         struct catacal_diag *diag)
{
	struct stat st;
	int err;

	*f = NULL;
	*size = 0;
	if (!path || !*path)
		return catacal_diag_set(diag, CATACAL_E_INVAL, "read: no file name");
	*f = fopen(path, "rb");
	if (!*f) {
		err = errno;
		return catacal_diag_set(diag, err == ENOENT || err == EACCES ? CATACAL_E_NOENT
		                                                             : CATACAL_E_IO,
		                        "%s: cannot open: %s", path, strerror(err));
	}
	if (fstat(fileno(*f), &st) != 0 || !S_ISREG(st.st_mode)) {
		fclose(*f);
		*f = NULL;
		return catacal_diag_set(diag, CATACAL_E_IO, "%s: not a regular file", path);
	}
	*size = (unsigned long long)st.st_size;
	return CATACAL_OK;
}

/* ---- by content, by name ------------------------------------------------------------- */

const char *catacal_filetype_name(enum catacal_filetype type)
{
	switch (type) {
	case CATACAL_FILETYPE_PNM: return "pnm";
	case CATACAL_FILETYPE_PNG: return "png";
	case CATACAL_FILETYPE_JPEG: return "jpeg";
	default: return "unknown";
	}
}

enum catacal_filetype catacal_filetype_of_data(const void *buf, size_t len)
{
	static const unsigned char png_sig[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
	const unsigned char *b = buf;

	if (!b || len < 2)
		return CATACAL_FILETYPE_UNKNOWN;
	if (len >= 8 && memcmp(b, png_sig, 8) == 0)
		return CATACAL_FILETYPE_PNG;
	if (len >= 3 && b[0] == 0xff && b[1] == 0xd8 && b[2] == 0xff)
		return CATACAL_FILETYPE_JPEG;
	if (b[0] == 'P' && (b[1] == '2' || b[1] == '3' || b[1] == '5' || b[1] == '6'))
		return CATACAL_FILETYPE_PNM;
	return CATACAL_FILETYPE_UNKNOWN;
}

enum catacal_filetype catacal_filetype_of_name(const char *path)
{
	static const struct {
		const char *ext;
		enum catacal_filetype type;
	} ext[] = {
		{".png", CATACAL_FILETYPE_PNG}, {".jpg", CATACAL_FILETYPE_JPEG},
		{".jpeg", CATACAL_FILETYPE_JPEG}, {".pgm", CATACAL_FILETYPE_PNM},
		{".ppm", CATACAL_FILETYPE_PNM}, {".pnm", CATACAL_FILETYPE_PNM},
	};
	const char *dot, *slash;
	size_t i, k;

	if (!path)
		return CATACAL_FILETYPE_UNKNOWN;
	dot = strrchr(path, '.');
	slash = strrchr(path, '/');
	if (!dot || (slash && slash > dot))
		return CATACAL_FILETYPE_UNKNOWN;
	for (i = 0; i < sizeof ext / sizeof ext[0]; i++) {
		const char *e = ext[i].ext;

		for (k = 0; e[k] && dot[k] && (dot[k] | 0x20) == e[k]; k++)
			;
		if (!e[k] && !dot[k])
			return ext[i].type;
	}
	return CATACAL_FILETYPE_UNKNOWN;
}

/* ---- reading ------------------------------------------------------------------------- */

static int unknown_type(const char *name, const unsigned char *b, size_t len,
                        struct catacal_diag *diag)
{
	if (len < 2)
		return catacal_diag_set(diag, CATACAL_E_TRUNCATED,
		                        "%s: %zu bytes: not an image file", name, len);
	return catacal_diag_set(diag, CATACAL_E_IMAGE_FILETYPE,
	                        "%s: not a PNG, JPEG, PGM or PPM file (first bytes %02x %02x)",
	                        name, b[0], b[1]);
}

int catacal_image_decode(const void *buf, size_t len, enum catacal_image_want want,
                         size_t max_pixels, const char *name, struct catacal_image *img,
                         struct catacal_diag *diag)
{
	catacal_diag_clear(diag);
	if (!img)
		return catacal_diag_set(diag, CATACAL_E_INVAL, "image decode: NULL image");
	memset(img, 0, sizeof *img);
	name = name ? name : "(image)";
	if (!buf)
		return catacal_diag_set(diag, CATACAL_E_INVAL, "%s: no data", name);
	switch (catacal_filetype_of_data(buf, len)) {
	case CATACAL_FILETYPE_PNG:
		return catacal_png_decode(buf, len, want, max_pixels, name, img, diag);
	case CATACAL_FILETYPE_JPEG:
		return catacal_jpeg_decode(buf, len, want, max_pixels, name, img, diag);
	case CATACAL_FILETYPE_PNM:
		return catacal__pnm_decode_limit(buf, len, want, max_pixels, name, img, diag);
	default:
		return unknown_type(name, buf, len, diag);
	}
}

/* Decode the stream @p f whose regular-file size is @p size (size_known) by its first bytes. */
static int read_seekable(FILE *f, unsigned long long size, const char *name,
                         enum catacal_image_want want, size_t max_pixels,
                         struct catacal_image *img, struct catacal_diag *diag)
{
	unsigned char head[8];
	long start = ftell(f);
	size_t got;

	got = fread(head, 1, sizeof head, f);
	if (start < 0 || ferror(f) || fseek(f, start, SEEK_SET) != 0)
		return catacal_diag_set(diag, CATACAL_E_IO, "%s: read failed", name);
	if (size >= (unsigned long long)start)
		size -= (unsigned long long)start;
	switch (catacal_filetype_of_data(head, got)) {
	case CATACAL_FILETYPE_PNG:
		return catacal__png_read_stream(f, size, 1, name, want, max_pixels, img, diag);
	case CATACAL_FILETYPE_JPEG:
		return catacal__jpeg_read_stream(f, name, want, max_pixels, img, diag);
	case CATACAL_FILETYPE_PNM:
		return catacal__pnm_read_stream(f, size, 1, name, want, max_pixels, img, diag);
	default:
		return unknown_type(name, head, got, diag);
	}
}

static int valid_want(enum catacal_image_want want)
{
	return want == CATACAL_WANT_ANY || want == CATACAL_WANT_GREY8 || want == CATACAL_WANT_RGB24;
}

int catacal_image_read(const char *path, enum catacal_image_want want, size_t max_pixels,
                       struct catacal_image *img, struct catacal_diag *diag)
{
	unsigned long long size;
	FILE *f;
	int rc;

	catacal_diag_clear(diag);
	if (!img)
		return catacal_diag_set(diag, CATACAL_E_INVAL, "image read: NULL image");
	memset(img, 0, sizeof *img);
	if (!valid_want(want))
		return catacal_diag_set(diag, CATACAL_E_INVAL, "%s: want %d is not a reader output",
		                        path ? path : "(null)", (int)want);
	if ((rc = catacal__imageio_open(path, &f, &size, diag)))
		return rc;
	rc = read_seekable(f, size, path, want, max_pixels, img, diag);
	fclose(f);
	return rc;
}

int catacal_image_read_stream(FILE *f, const char *name, enum catacal_image_want want,
                              size_t max_pixels, struct catacal_image *img,
                              struct catacal_diag *diag)
{
	size_t limit = max_pixels ? max_pixels : CATACAL_IMAGE_MAX_PIXELS, cap, len = 0;
	unsigned char *buf = NULL;
	struct stat st;
	int rc;

	catacal_diag_clear(diag);
	if (!img)
		return catacal_diag_set(diag, CATACAL_E_INVAL, "image read: NULL image");
	memset(img, 0, sizeof *img);
	name = name ? name : "(stream)";
	if (!f || !valid_want(want))
		return catacal_diag_set(diag, CATACAL_E_INVAL, "%s: no stream, or want %d is not a "
		                        "reader output", name, (int)want);
	if (fstat(fileno(f), &st) == 0 && S_ISREG(st.st_mode) && ftell(f) >= 0)
		return read_seekable(f, (unsigned long long)st.st_size, name, want, max_pixels, img,
		                     diag);
	/* a pipe: the whole image into memory, bounded by what the pixel limit allows */
	cap = limit > (SIZE_MAX - (1u << 20)) / 6 ? SIZE_MAX : limit * 6 + (1u << 20);
	for (;;) {
		size_t room = len < 65536 ? 65536 : len, n; /* doubling */
		unsigned char *p;

		if (room > cap - len)
			room = cap - len;
		if (room == 0) {
			free(buf);
			return catacal_diag_set(diag, CATACAL_E_IMAGE_LIMIT,
			                        "%s: more than %zu bytes, more than an image of the %zu "
			                        "pixel limit takes",
			                        name, cap, limit);
		}
		if (!(p = realloc(buf, len + room))) {
			free(buf);
			return catacal_diag_set(diag, CATACAL_E_NOMEM, "%s: out of memory", name);
		}
		buf = p;
		n = fread(buf + len, 1, room, f);
		len += n;
		if (n < room) {
			if (ferror(f)) {
				free(buf);
				return catacal_diag_set(diag, CATACAL_E_IO, "%s: read failed", name);
			}
			break;
		}
	}
	rc = catacal_image_decode(buf ? (const void *)buf : (const void *)"", len, want,
	                          max_pixels, name, img, diag);
	free(buf);
	return rc;
}

/* ---- writing ------------------------------------------------------------------------- */

int catacal_image_encode(const struct catacal_image *img, enum catacal_filetype type,
                         int quality, unsigned char **out, size_t *len,
                         struct catacal_diag *diag)
{
	catacal_diag_clear(diag);
	if (!out || !len)
		return catacal_diag_set(diag, CATACAL_E_INVAL, "image encode: NULL argument");
	*out = NULL;
	*len = 0;
	switch (type) {
	case CATACAL_FILETYPE_PNM: return catacal__pnm_encode(NULL, img, out, len, diag);
	case CATACAL_FILETYPE_PNG: return catacal_png_encode(img, out, len, diag);
	case CATACAL_FILETYPE_JPEG:
		return catacal_jpeg_encode(img, quality ? quality : CATACAL_JPEG_QUALITY_DEFAULT,
		                           CATACAL_JPEG_420, out, len, diag);
	default:
		return catacal_diag_set(diag, CATACAL_E_IMAGE_FILETYPE,
		                        "image encode: file type %d is not pnm, png or jpeg",
		                        (int)type);
	}
}

int catacal_image_write(const char *path, const struct catacal_image *img, int quality,
                        struct catacal_diag *diag)
{
	enum catacal_filetype type;
	unsigned char *buf;
	size_t len;
	int rc;

	catacal_diag_clear(diag);
	if (!path || !*path)
		return catacal_diag_set(diag, CATACAL_E_INVAL, "write: no file name");
	type = catacal_filetype_of_name(path);
	if (type == CATACAL_FILETYPE_UNKNOWN)
		return catacal_diag_set(diag, CATACAL_E_IMAGE_FILETYPE,
		                        "%s: unknown image file extension: name the output .png, "
		                        ".jpg, .jpeg, .pgm, .ppm or .pnm",
		                        path);
	rc = catacal_image_encode(img, type, quality, &buf, &len, diag);
	if (rc) {
		/* the encoders name no file: put the name in front */
		struct catacal_diag tmp;

		if (diag) {
			tmp = *diag;
			catacal_diag_set(diag, rc, "%s: %s", path, tmp.msg);
		}
		return rc;
	}
	rc = catacal_file_write_atomic(path, buf, len, diag);
	free(buf);
	return rc;
}
