/*
 * PGM / PPM reading and writing (netpbm formats P2, P3, P5, P6).
 *
 * One decoder reads from memory or streams from a file: it checks every header field and
 * every size (against the data's length where known) before it allocates the image, then
 * reads the raster row by row with one row of staging, so reading a file takes the image
 * plus a few rows, not a copy of the file.
 */
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "catacal/file.h"
#include "catacal/image.h"
#include "catacal/imageio.h"
#include "host.h"
#include "imageio_int.h"

int catacal_image_alloc(struct catacal_image *img, enum catacal_pixfmt format, int width,
                        int height)
{
	int bpp = catacal_pixfmt_bytes(format);
	size_t bytes;
	void *data;

	if (!img)
		return CATACAL_E_INVAL;
	memset(img, 0, sizeof *img);
	if (bpp == 0)
		return CATACAL_E_IMAGE_FORMAT;
	if (width < 1 || height < 1 || width > CATACAL_IMAGE_MAX_DIM ||
	    height > CATACAL_IMAGE_MAX_DIM)
		return CATACAL_E_IMAGE_SIZE;
	if (format == CATACAL_PIXFMT_YUYV && (width & 1))
		return CATACAL_E_IMAGE;
	if ((size_t)width > SIZE_MAX / (size_t)bpp / (size_t)height)
		return CATACAL_E_OVERFLOW;
	bytes = (size_t)width * (size_t)bpp * (size_t)height;
	data = calloc(1, bytes);
	if (!data)
		return CATACAL_E_NOMEM;
	return catacal_image_view(img, format, width, height, width * bpp, data);
}

void catacal_image_free(struct catacal_image *img)
{
	if (!img)
		return;
	free(img->data);
	memset(img, 0, sizeof *img);
}

/* ---- decoding ------------------------------------------------------------------------ */

/*
 * The bytes of a PNM, from memory or streamed from a file through a small window: the
 * header is parsed byte by byte from the window, raster rows are read straight into the
 * image (8-bit samples in the output's layout) or into one row of staging.
 */
#define PNM_WINDOW 65536

struct pnm_src {
	const uint8_t *p, *end;  /* unread part of the window */
	FILE *f;                 /* NULL: the window is all there is */
	uint8_t *buf;            /* the window's storage when streaming */
	unsigned long long done; /* bytes before `end` (offset of end from the start) */
	unsigned long long size; /* total bytes when known (memory, regular file), else 0 */
	int size_known;
	int ioerr;
	const char *name;
	struct catacal_diag *diag;
};

static unsigned long long src_pos(const struct pnm_src *s)
{
	return s->done - (unsigned long long)(s->end - s->p);
}

/* 1 if at least one unread byte is in the window (refilled from the file if need be). */
static int src_more(struct pnm_src *s)
{
	size_t n;

	if (s->p < s->end)
		return 1;
	if (!s->f)
		return 0;
	n = fread(s->buf, 1, PNM_WINDOW, s->f);
	if (n == 0) {
		s->ioerr = ferror(s->f) != 0;
		return 0;
	}
	s->p = s->buf;
	s->end = s->buf + n;
	s->done += n;
	return 1;
}

/* Copy up to @p n bytes to @p dst (the window first, then straight from the file). */
static size_t src_read(struct pnm_src *s, uint8_t *dst, size_t n)
{
	size_t got = (size_t)(s->end - s->p);

	if (got > n)
		got = n;
	memcpy(dst, s->p, got);
	s->p += got;
	if (got < n && s->f) {
		size_t k = fread(dst + got, 1, n - got, s->f);

		s->done += k;
		got += k;
		if (got < n)
			s->ioerr = ferror(s->f) != 0;
	}
	return got;
}

static int src_eof_error(struct pnm_src *s, const char *what)
{
	if (s->ioerr)
		return catacal_diag_set(s->diag, CATACAL_E_IO, "%s: read failed before the %s",
		                        s->name, what);
	return catacal_diag_set(s->diag, CATACAL_E_TRUNCATED, "%s: file ends before the %s",
	                        s->name, what);
}

static int is_space(int c)
{
	return c == ' ' || c == '\t' || c == '\n' || c == '\r' || c == '\v' || c == '\f';
}

/* Skip whitespace and '#' comments (which run to the end of the line). */
static void skip_space(struct pnm_src *s)
{
	int comment = 0;

	while (src_more(s)) {
		uint8_t c = *s->p;

		if (comment) {
			if (c == '\n' || c == '\r')
				comment = 0;
			else
				s->p++;
		} else if (is_space(c)) {
			s->p++;
		} else if (c == '#') {
			comment = 1;
			s->p++;
		} else {
			break;
		}
	}
}

/*
 * Read one unsigned decimal field no larger than @p max. Anything else (a sign, letters,
 * an empty field, a number too large) is CATACAL_E_PNM_HEADER naming the field; the end of
 * the data is CATACAL_E_TRUNCATED.
 */
static int read_uint(struct pnm_src *s, const char *what, unsigned long max,
                     unsigned long *out)
{
	unsigned long x = 0;
	int digits = 0;

	skip_space(s);
	while (src_more(s) && *s->p >= '0' && *s->p <= '9') {
		x = x * 10 + (unsigned long)(*s->p - '0');
		if (x > max)
			return catacal_diag_set(s->diag, CATACAL_E_PNM_HEADER,
			                        "%s: %s is larger than %lu", s->name, what, max);
		s->p++;
		digits++;
	}
	if (!digits) {
		if (!src_more(s))
			return src_eof_error(s, what);
		return catacal_diag_set(s->diag, CATACAL_E_PNM_HEADER,
		                        "%s: %s: expected a decimal number at byte %llu", s->name,
		                        what, src_pos(s));
	}
	if (src_more(s) && !is_space(*s->p) && *s->p != '#')
		return catacal_diag_set(s->diag, CATACAL_E_PNM_HEADER,
		                        "%s: %s: garbage after the number", s->name, what);
	if (s->ioerr)
		return src_eof_error(s, what);
	*out = x;
	return CATACAL_OK;
}

struct pnm_header {
	unsigned long w, h, maxval;
	int channels, plain, bps;
};

static int read_header(struct pnm_src *s, struct pnm_header *h)
{
	uint8_t magic[2];
	size_t got = src_read(s, magic, 2);
	int rc;

	if (got < 2) {
		if (s->ioerr)
			return src_eof_error(s, "magic");
		return catacal_diag_set(s->diag, CATACAL_E_TRUNCATED,
		                        "%s: %zu bytes: not a PGM/PPM", s->name, got);
	}
	if (magic[0] != 'P' || (magic[1] != '2' && magic[1] != '3' && magic[1] != '5' &&
	                        magic[1] != '6'))
		return catacal_diag_set(s->diag, CATACAL_E_PNM_HEADER,
		                        "%s: not a PGM (P2/P5) or PPM (P3/P6) file (magic '%c%c')",
		                        s->name, magic[0] >= 32 && magic[0] < 127 ? magic[0] : '?',
		                        magic[1] >= 32 && magic[1] < 127 ? magic[1] : '?');
	h->channels = (magic[1] == '3' || magic[1] == '6') ? 3 : 1;
	h->plain = (magic[1] == '2' || magic[1] == '3');
	if (src_more(s) && !is_space(*s->p) && *s->p != '#')
		return catacal_diag_set(s->diag, CATACAL_E_PNM_HEADER,
		                        "%s: garbage after the magic", s->name);
	if ((rc = read_uint(s, "width", 1000000000ul, &h->w)))
		return rc;
	if ((rc = read_uint(s, "height", 1000000000ul, &h->h)))
		return rc;
	/* the size rule is applied by the caller; a size beyond it is refused before maxval */
	return CATACAL_OK;
}

/* Scaled and converted samples of one row into the output row (see pnm_decode()). */
static void convert_row(const struct pnm_header *h, const uint16_t *samp, uint8_t *rgb8,
                        struct catacal_image *img, uint8_t *dst)
{
	unsigned maxval = (unsigned)h->maxval;
	size_t i, w = h->w;
	struct catacal_image a, b;

	switch (img->format) {
	case CATACAL_PIXFMT_GREY16:
		for (i = 0; i < w; i++)
			((uint16_t *)(void *)dst)[i] =
				(uint16_t)catacal__imageio_scale(samp[i], maxval, 65535u);
		break;
	case CATACAL_PIXFMT_GREY8:
		if (h->channels == 1) {
			/* the library's GREY16 -> GREY8 scaling by maxval, rounded */
			catacal_image_view(&a, CATACAL_PIXFMT_GREY16, (int)w, 1, 0, (void *)samp);
		} else {
			for (i = 0; i < 3 * w; i++)
				rgb8[i] = (uint8_t)catacal__imageio_scale(samp[i], maxval, 255u);
			catacal_image_view(&a, CATACAL_PIXFMT_RGB24, (int)w, 1, 0, rgb8);
		}
		catacal_image_view(&b, CATACAL_PIXFMT_GREY8, (int)w, 1, 0, dst);
		catacal_image_convert(&a, maxval, &b); /* the library's luma for colour */
		break;
	default: /* RGB24 */
		for (i = 0; i < w * 3; i++)
			dst[i] = (uint8_t)catacal__imageio_scale(samp[h->channels == 3 ? i : i / 3],
			                                        maxval, 255u);
		break;
	}
}

/*
 * The raster, row by row. Staging is one row: the raw bytes (binary), the samples as
 * 16-bit numbers, and an RGB row for colour read as gray. Rows whose bytes are already
 * the output's pixels (8-bit, maxval 255, same channels) are read into the image.
 */
static int read_raster(struct pnm_src *s, const struct pnm_header *h, struct catacal_image *img)
{
	size_t w = h->w, ns = w * (size_t)h->channels, rowbytes = ns * (size_t)h->bps, i;
	int direct = !h->plain && h->bps == 1 && h->maxval == 255 &&
	             (img->format == CATACAL_PIXFMT_RGB24) == (h->channels == 3);
	uint8_t *raw = NULL, *rgb8 = NULL;
	uint16_t *samp = NULL;
	unsigned long y;
	int rc = CATACAL_OK;

	if (!direct) {
		raw = h->plain ? NULL : malloc(rowbytes);
		samp = malloc(ns * sizeof *samp);
		rgb8 = malloc(w * 3);
		if ((!h->plain && !raw) || !samp || !rgb8) {
			rc = catacal_diag_set(s->diag, CATACAL_E_NOMEM, "%s: out of memory", s->name);
			goto out;
		}
	}
	for (y = 0; y < h->h; y++) {
		uint8_t *dst = img->data + (size_t)y * (size_t)img->stride;

		if (direct || !h->plain) {
			size_t got = src_read(s, direct ? dst : raw, rowbytes);

			if (got < rowbytes) {
				rc = s->ioerr ? catacal_diag_set(s->diag, CATACAL_E_IO,
				                                 "%s: read failed in row %lu", s->name, y)
				              : catacal_diag_set(s->diag, CATACAL_E_TRUNCATED,
				                                 "%s: file ends in row %lu of %lu", s->name,
				                                 y, h->h);
				goto out;
			}
			if (direct)
				continue;
		}
		for (i = 0; i < ns; i++) {
			unsigned long v;

			if (h->plain) {
				rc = read_uint(s, "sample", 65535ul, &v);
				if (rc) {
					rc = catacal_diag_set(
						s->diag,
						rc == CATACAL_E_TRUNCATED || rc == CATACAL_E_IO ? rc
						                                                : CATACAL_E_PNM_PIXEL,
						"%s: sample %zu of %zu (pixel %zu, %lu) is missing or malformed",
						s->name, (size_t)y * ns + i + 1, ns * (size_t)h->h,
						i / (size_t)h->channels, y);
					goto out;
				}
			} else if (h->bps == 1) {
				v = raw[i];
			} else {
				v = (unsigned long)raw[2 * i] << 8 | raw[2 * i + 1];
			}
			if (v > h->maxval) {
				rc = catacal_diag_set(s->diag, CATACAL_E_PNM_PIXEL,
				                      "%s: sample %lu at pixel (%zu, %lu) exceeds maxval %lu",
				                      s->name, v, i / (size_t)h->channels, y, h->maxval);
				goto out;
			}
			samp[i] = (uint16_t)v;
		}
		convert_row(h, samp, rgb8, img, dst);
	}
out:
	free(raw);
	free(samp);
	free(rgb8);
	return rc;
}

static int pnm_decode(struct pnm_src *s, enum catacal_image_want want, size_t max_pixels,
                      struct catacal_image *img)
{
	struct pnm_header h;
	enum catacal_pixfmt out_fmt;
	size_t nsamp, raster;
	unsigned long long left;
	char msg[CATACAL_DIAG_MAX];
	int rc;

	if ((rc = read_header(s, &h)))
		return rc;
	if ((rc = catacal__imageio_check_size(s->name, h.w, h.h, max_pixels, msg, sizeof msg)))
		return catacal_diag_set(s->diag, rc, "%s", msg);
	if ((rc = read_uint(s, "maxval", 1000000000ul, &h.maxval)))
		return rc;
	if (h.maxval < 1 || h.maxval > 65535)
		return catacal_diag_set(s->diag, CATACAL_E_PNM_MAXVAL,
		                        "%s: maxval %lu: must be 1 .. 65535", s->name, h.maxval);
	/* exactly one whitespace byte separates the header from a binary raster; a plain
	 * raster's separator is skipped with the whitespace before its first sample */
	if (!src_more(s))
		return s->ioerr ? src_eof_error(s, "raster")
		                : catacal_diag_set(s->diag, CATACAL_E_TRUNCATED,
		                                   "%s: file ends after the header", s->name);
	if (!h.plain)
		s->p++;
	h.bps = h.maxval > 255 ? 2 : 1;

	/* w, h <= 16384: the products below fit in 64 bits; check them for 32-bit size_t */
	if ((size_t)h.w > SIZE_MAX / (size_t)h.h / (size_t)(h.channels * 2) / 2u)
		return catacal_diag_set(s->diag, CATACAL_E_OVERFLOW, "%s: %lux%lu is too large here",
		                        s->name, h.w, h.h);
	nsamp = (size_t)h.w * (size_t)h.h * (size_t)h.channels;
	raster = nsamp * (size_t)h.bps;
	/* refuse a raster the data cannot hold before allocating the image */
	if (s->size_known) {
		left = s->size - src_pos(s);
		if (!h.plain && left < raster)
			return catacal_diag_set(s->diag, CATACAL_E_TRUNCATED,
			                        "%s: %lux%lu maxval %lu needs %zu bytes of pixels, the "
			                        "file has %llu",
			                        s->name, h.w, h.h, h.maxval, raster, left);
		if (h.plain && left < nsamp) /* each sample takes at least one byte */
			return catacal_diag_set(s->diag, CATACAL_E_TRUNCATED,
			                        "%s: %lux%lu needs %zu samples, the file has only %llu "
			                        "bytes left",
			                        s->name, h.w, h.h, nsamp, left);
	}

	switch (want) {
	case CATACAL_WANT_GREY8: out_fmt = CATACAL_PIXFMT_GREY8; break;
	case CATACAL_WANT_RGB24: out_fmt = CATACAL_PIXFMT_RGB24; break;
	case CATACAL_WANT_ANY:
	default:
		out_fmt = h.channels == 3 ? CATACAL_PIXFMT_RGB24
		          : h.bps == 2    ? CATACAL_PIXFMT_GREY16
		                          : CATACAL_PIXFMT_GREY8;
		break;
	}
	rc = catacal_image_alloc(img, out_fmt, (int)h.w, (int)h.h);
	if (rc)
		return catacal_diag_set(s->diag, rc, "%s: cannot allocate %lux%lu: %s", s->name, h.w,
		                        h.h, catacal_strerror(rc));
	if ((rc = read_raster(s, &h, img)))
		catacal_image_free(img);
	return rc;
}

int catacal_pnm_decode(const void *buf, size_t len, enum catacal_pnm_want want,
                       const char *name, struct catacal_image *img, struct catacal_diag *diag)
{
	return catacal__pnm_decode_limit(buf, len, (enum catacal_image_want)want, 0, name, img,
	                                diag);
}

int catacal__pnm_decode_limit(const void *buf, size_t len, enum catacal_image_want want,
                             size_t max_pixels, const char *name, struct catacal_image *img,
                             struct catacal_diag *diag)
{
	struct pnm_src s;

	catacal_diag_clear(diag);
	if (!img)
		return CATACAL_E_INVAL;
	memset(img, 0, sizeof *img);
	name = name ? name : "(image)";
	if (!buf)
		return catacal_diag_set(diag, CATACAL_E_INVAL, "pnm: no data");
	memset(&s, 0, sizeof s);
	s.p = buf;
	s.end = s.p + len;
	s.done = s.size = len;
	s.size_known = 1;
	s.name = name;
	s.diag = diag;
	return pnm_decode(&s, want, max_pixels, img);
}

int catacal__pnm_read_stream(FILE *f, unsigned long long size, int size_known,
                            const char *name, enum catacal_image_want want, size_t max_pixels,
                            struct catacal_image *img, struct catacal_diag *diag)
{
	struct pnm_src s;
	int rc;

	memset(img, 0, sizeof *img);
	memset(&s, 0, sizeof s);
	s.buf = malloc(PNM_WINDOW);
	if (!s.buf)
		return catacal_diag_set(diag, CATACAL_E_NOMEM, "%s: out of memory", name);
	s.p = s.end = s.buf;
	s.f = f;
	s.size = size;
	s.size_known = size_known;
	s.name = name;
	s.diag = diag;
	rc = pnm_decode(&s, want, max_pixels, img);
	free(s.buf);
	return rc;
}

int catacal_pnm_read(const char *path, enum catacal_pnm_want want, struct catacal_image *img,
                     struct catacal_diag *diag)
{
	unsigned long long size;
	FILE *f;
	int rc;

	catacal_diag_clear(diag);
	if (!img)
		return catacal_diag_set(diag, CATACAL_E_INVAL, "pnm read: NULL image");
	memset(img, 0, sizeof *img);
	if ((rc = catacal__imageio_open(path, &f, &size, diag)))
		return rc;
	rc = catacal__pnm_read_stream(f, size, 1, path, (enum catacal_image_want)want, 0, img,
	                             diag);
	fclose(f);
	return rc;
}

int catacal__pnm_encode(const char *name, const struct catacal_image *img, unsigned char **out,
                       size_t *len, struct catacal_diag *diag)
{
	char header[64];
	int hlen, x, y, bpp, rc;
	size_t row, total;
	uint8_t *buf, *q;

	catacal_diag_clear(diag);
	*out = NULL;
	*len = 0;
	name = name ? name : "(image)";
	rc = catacal_image_check(img);
	if (rc)
		return catacal_diag_set(diag, rc, "%s: cannot write: %s", name, catacal_strerror(rc));
	switch (img->format) {
	case CATACAL_PIXFMT_GREY8:
		hlen = snprintf(header, sizeof header, "P5\n%d %d\n255\n", img->width, img->height);
		break;
	case CATACAL_PIXFMT_GREY16:
		hlen = snprintf(header, sizeof header, "P5\n%d %d\n65535\n", img->width,
		                img->height);
		break;
	case CATACAL_PIXFMT_RGB24:
		hlen = snprintf(header, sizeof header, "P6\n%d %d\n255\n", img->width, img->height);
		break;
	default:
		return catacal_diag_set(diag, CATACAL_E_UNSUPPORTED,
		                        "%s: cannot write %s pixels as PGM/PPM (convert first)", name,
		                        catacal_pixfmt_name(img->format));
	}
	bpp = catacal_pixfmt_bytes(img->format);
	row = (size_t)img->width * (size_t)bpp;
	total = (size_t)hlen + row * (size_t)img->height;
	buf = malloc(total);
	if (!buf)
		return catacal_diag_set(diag, CATACAL_E_NOMEM, "%s: out of memory", name);
	memcpy(buf, header, (size_t)hlen);
	q = buf + hlen;
	for (y = 0; y < img->height; y++) {
		const uint8_t *s = img->data + (size_t)y * (size_t)img->stride;

		if (img->format == CATACAL_PIXFMT_GREY16) {
			const uint16_t *s16 = (const uint16_t *)(const void *)s;

			for (x = 0; x < img->width; x++) {
				*q++ = (uint8_t)(s16[x] >> 8);
				*q++ = (uint8_t)(s16[x] & 0xff);
			}
		} else {
			memcpy(q, s, row);
			q += row;
		}
	}
	*out = buf;
	*len = total;
	return CATACAL_OK;
}

int catacal_pnm_write(const char *path, const struct catacal_image *img,
                      struct catacal_diag *diag)
{
	unsigned char *buf;
	size_t len;
	int rc;

	rc = catacal__pnm_encode(path ? path : "(null)", img, &buf, &len, diag);
	if (rc)
		return rc;
	rc = catacal_file_write_atomic(path, buf, len, diag);
	free(buf);
	return rc;
}
