/*
 * PGM / PPM reading and writing (netpbm formats P2, P3, P5, P6).
 *
 * The decoder works on a buffer held in memory and checks every header field and every
 * size before it allocates or reads pixels; the file reader is a thin wrapper.
 */
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "catacal/file.h"
#include "catacal/image.h"
#include "host.h"

/* The largest PNM file the reader accepts: 16384 x 16384 RGB at 16 bits, plus header. */
#define PNM_MAX_FILE ((size_t)16384 * 16384 * 6 + 4096)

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

struct pnm_reader {
	const uint8_t *begin, *p, *end;
	const char *name;
	struct catacal_diag *diag;
};

static int is_space(int c)
{
	return c == ' ' || c == '\t' || c == '\n' || c == '\r' || c == '\v' || c == '\f';
}

/* Skip whitespace and '#' comments (which run to the end of the line). */
static void skip_space(struct pnm_reader *r)
{
	while (r->p < r->end) {
		if (is_space(*r->p)) {
			r->p++;
		} else if (*r->p == '#') {
			while (r->p < r->end && *r->p != '\n' && *r->p != '\r')
				r->p++;
		} else {
			break;
		}
	}
}

/*
 * Read one unsigned decimal header field no larger than @p max. Anything else (a sign,
 * letters, an empty field, a number too large) is a header error naming the field.
 */
static int read_uint(struct pnm_reader *r, const char *what, unsigned long max,
                     unsigned long *out)
{
	unsigned long x = 0;
	const uint8_t *start;

	skip_space(r);
	start = r->p;
	while (r->p < r->end && *r->p >= '0' && *r->p <= '9') {
		x = x * 10 + (unsigned long)(*r->p - '0');
		if (x > max)
			return catacal_diag_set(r->diag, CATACAL_E_PNM_HEADER,
			                        "%s: %s is larger than %lu", r->name, what, max);
		r->p++;
	}
	if (r->p == start) {
		if (r->p >= r->end)
			return catacal_diag_set(r->diag, CATACAL_E_TRUNCATED,
			                        "%s: file ends before the %s", r->name, what);
		return catacal_diag_set(r->diag, CATACAL_E_PNM_HEADER,
		                        "%s: %s: expected a decimal number at byte %ld", r->name,
		                        what, (long)(r->p - r->begin));
	}
	if (r->p < r->end && !is_space(*r->p) && *r->p != '#')
		return catacal_diag_set(r->diag, CATACAL_E_PNM_HEADER,
		                        "%s: %s: garbage after the number", r->name, what);
	*out = x;
	return CATACAL_OK;
}

static unsigned scale_sample(unsigned v, unsigned maxval, unsigned full)
{
	return (unsigned)(((uint32_t)v * full + maxval / 2u) / maxval);
}

int catacal_pnm_decode(const void *buf, size_t len, enum catacal_pnm_want want,
                       const char *name, struct catacal_image *img, struct catacal_diag *diag)
{
	struct pnm_reader r;
	unsigned long w, h, maxval;
	int channels, plain, rc, bps;
	enum catacal_pixfmt out_fmt;
	size_t npix, nsamp, raster, i;
	unsigned *tmp = NULL;

	catacal_diag_clear(diag);
	if (!img)
		return CATACAL_E_INVAL;
	memset(img, 0, sizeof *img);
	if (!buf)
		return catacal_diag_set(diag, CATACAL_E_INVAL, "pnm: no data");
	r.begin = r.p = buf;
	r.end = r.p + len;
	r.name = name ? name : "(image)";
	r.diag = diag;

	if (len < 2)
		return catacal_diag_set(diag, CATACAL_E_TRUNCATED, "%s: %zu bytes: not a PGM/PPM",
		                        r.name, len);
	if (r.p[0] != 'P' || (r.p[1] != '2' && r.p[1] != '3' && r.p[1] != '5' && r.p[1] != '6'))
		return catacal_diag_set(diag, CATACAL_E_PNM_HEADER,
		                        "%s: not a PGM (P2/P5) or PPM (P3/P6) file (magic '%c%c')",
		                        r.name, r.p[0] >= 32 && r.p[0] < 127 ? r.p[0] : '?',
		                        r.p[1] >= 32 && r.p[1] < 127 ? r.p[1] : '?');
	channels = (r.p[1] == '3' || r.p[1] == '6') ? 3 : 1;
	plain = (r.p[1] == '2' || r.p[1] == '3');
	r.p += 2;
	if (r.p < r.end && !is_space(*r.p) && *r.p != '#')
		return catacal_diag_set(diag, CATACAL_E_PNM_HEADER, "%s: garbage after the magic",
		                        r.name);

	rc = read_uint(&r, "width", 1000000000ul, &w);
	if (rc)
		return rc;
	rc = read_uint(&r, "height", 1000000000ul, &h);
	if (rc)
		return rc;
	if (w < 1 || h < 1 || w > CATACAL_IMAGE_MAX_DIM || h > CATACAL_IMAGE_MAX_DIM)
		return catacal_diag_set(diag, CATACAL_E_IMAGE_SIZE,
		                        "%s: size %lux%lu: width and height must be 1 .. %d", r.name,
		                        w, h, CATACAL_IMAGE_MAX_DIM);
	rc = read_uint(&r, "maxval", 1000000000ul, &maxval);
	if (rc)
		return rc;
	if (maxval < 1 || maxval > 65535)
		return catacal_diag_set(diag, CATACAL_E_PNM_MAXVAL,
		                        "%s: maxval %lu: must be 1 .. 65535", r.name, maxval);
	/* exactly one whitespace byte separates the header from a binary raster */
	if (r.p >= r.end)
		return catacal_diag_set(diag, CATACAL_E_TRUNCATED, "%s: file ends after the header",
		                        r.name);
	r.p++;

	bps = maxval > 255 ? 2 : 1;
	/* w, h <= 16384: the products below fit in 64 bits; check them for 32-bit size_t */
	if ((size_t)w > SIZE_MAX / (size_t)h / (size_t)(channels * bps) / sizeof(unsigned))
		return catacal_diag_set(diag, CATACAL_E_OVERFLOW, "%s: %lux%lu is too large here",
		                        r.name, w, h);
	npix = (size_t)w * (size_t)h;
	nsamp = npix * (size_t)channels;
	raster = nsamp * (size_t)bps;
	if (!plain && (size_t)(r.end - r.p) < raster)
		return catacal_diag_set(diag, CATACAL_E_TRUNCATED,
		                        "%s: %lux%lu maxval %lu needs %zu bytes of pixels, the file "
		                        "has %zu",
		                        r.name, w, h, maxval, raster, (size_t)(r.end - r.p));
	if (plain && (size_t)(r.end - r.p) < nsamp) /* each sample takes at least one byte */
		return catacal_diag_set(diag, CATACAL_E_TRUNCATED,
		                        "%s: %lux%lu needs %zu samples, the file has only %zu bytes "
		                        "left",
		                        r.name, w, h, nsamp, (size_t)(r.end - r.p));
	if (plain)
		r.p--; /* the separator may be any whitespace; let the number reader skip it */

	tmp = malloc(nsamp * sizeof *tmp);
	if (!tmp)
		return catacal_diag_set(diag, CATACAL_E_NOMEM, "%s: out of memory", r.name);
	for (i = 0; i < nsamp; i++) {
		unsigned long v;

		if (plain) {
			rc = read_uint(&r, "sample", 65535ul, &v);
			if (rc) {
				free(tmp);
				return catacal_diag_set(diag, rc == CATACAL_E_TRUNCATED ? rc
				                                                        : CATACAL_E_PNM_PIXEL,
				                        "%s: sample %zu of %zu (pixel %zu, %zu) is missing "
				                        "or malformed",
				                        r.name, i + 1, nsamp, (i / channels) % w,
				                        (i / channels) / w);
			}
		} else if (bps == 1) {
			v = r.p[i];
		} else {
			v = (unsigned long)r.p[2 * i] << 8 | r.p[2 * i + 1];
		}
		if (v > maxval) {
			free(tmp);
			return catacal_diag_set(diag, CATACAL_E_PNM_PIXEL,
			                        "%s: sample %lu at pixel (%zu, %zu) exceeds maxval %lu",
			                        r.name, v, (i / channels) % w, (i / channels) / w, maxval);
		}
		tmp[i] = (unsigned)v;
	}

	switch (want) {
	case CATACAL_PNM_GREY8: out_fmt = CATACAL_PIXFMT_GREY8; break;
	case CATACAL_PNM_RGB24: out_fmt = CATACAL_PIXFMT_RGB24; break;
	case CATACAL_PNM_ANY:
	default:
		out_fmt = channels == 3 ? CATACAL_PIXFMT_RGB24
		          : bps == 2    ? CATACAL_PIXFMT_GREY16
		                        : CATACAL_PIXFMT_GREY8;
		break;
	}
	rc = catacal_image_alloc(img, out_fmt, (int)w, (int)h);
	if (rc) {
		free(tmp);
		return catacal_diag_set(diag, rc, "%s: cannot allocate %lux%lu: %s", r.name, w, h,
		                        catacal_strerror(rc));
	}
	for (i = 0; i < npix; i++) {
		const unsigned *s = tmp + i * (size_t)channels;

		if (out_fmt == CATACAL_PIXFMT_GREY16) {
			((uint16_t *)(void *)img->data)[i] =
				(uint16_t)scale_sample(s[0], (unsigned)maxval, 65535u);
		} else if (out_fmt == CATACAL_PIXFMT_GREY8) {
			unsigned g;

			if (channels == 3)
				g = (77u * scale_sample(s[0], (unsigned)maxval, 255u) +
				     150u * scale_sample(s[1], (unsigned)maxval, 255u) +
				     29u * scale_sample(s[2], (unsigned)maxval, 255u) + 128u) >>
				    8;
			else
				g = scale_sample(s[0], (unsigned)maxval, 255u);
			img->data[i] = (uint8_t)g;
		} else {
			int c;

			for (c = 0; c < 3; c++)
				img->data[3 * i + (size_t)c] = (uint8_t)scale_sample(
					s[channels == 3 ? c : 0], (unsigned)maxval, 255u);
		}
	}
	free(tmp);
	return CATACAL_OK;
}

int catacal_pnm_read(const char *path, enum catacal_pnm_want want, struct catacal_image *img,
                     struct catacal_diag *diag)
{
	char *buf;
	size_t len;
	int rc;

	if (img)
		memset(img, 0, sizeof *img);
	rc = catacal_file_read_all(path, PNM_MAX_FILE, &buf, &len, diag);
	if (rc)
		return rc;
	rc = catacal_pnm_decode(buf, len, want, path, img, diag);
	free(buf);
	return rc;
}

int catacal_pnm_write(const char *path, const struct catacal_image *img,
                      struct catacal_diag *diag)
{
	char header[64];
	int hlen, x, y, bpp, rc;
	size_t row, total;
	uint8_t *out, *q;

	catacal_diag_clear(diag);
	rc = catacal_image_check(img);
	if (rc)
		return catacal_diag_set(diag, rc, "%s: cannot write: %s", path ? path : "(null)",
		                        catacal_strerror(rc));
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
		                        "%s: cannot write %s pixels as PGM/PPM (convert first)", path,
		                        catacal_pixfmt_name(img->format));
	}
	bpp = catacal_pixfmt_bytes(img->format);
	row = (size_t)img->width * (size_t)bpp;
	total = (size_t)hlen + row * (size_t)img->height;
	out = malloc(total);
	if (!out)
		return catacal_diag_set(diag, CATACAL_E_NOMEM, "%s: out of memory", path);
	memcpy(out, header, (size_t)hlen);
	q = out + hlen;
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
	rc = catacal_file_write_atomic(path, out, total, diag);
	free(out);
	return rc;
}
