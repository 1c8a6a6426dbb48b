/*
 * PNG through libpng's progressive-row API.
 *
 * As with libjpeg, libpng's errors jump (png_longjmp) back to the function that set the
 * jump buffer; the work runs in a separate function and everything the error path frees
 * lives in a struct owned by the caller (C99 7.13.2.1).
 *
 * Reading transforms only what libpng must (palette to RGB, gray of 1, 2 or 4 bits to 8);
 * alpha is dropped, 16-bit samples are scaled to 8 bits here with rounding
 * (v * 255 + 32767) / 65535, the rule of the PGM reader, and colour goes to gray through
 * catacal_image_convert(). Sample values are taken as stored: gamma, sRGB and ICC chunks
 * are ignored (a calibration target is located by its edges, not by its radiometry).
 */
#include <setjmp.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <png.h>

#include "catacal/imageio.h"
#include "host.h"
#include "imageio_int.h"

/* zlib's deflate packs at most 1032 bytes into one (zlib's "technical details"): a file
 * of N bytes cannot hold more than about 1032 N bytes of pixel data. */
#define DEFLATE_MAX_RATIO 1032u

struct pdec {
	png_structp png;
	png_infop info;
	const uint8_t *p, *end; /* memory source */
	FILE *f;                /* file source (p, end unused) */
	unsigned long long size; /* bytes of the source, if size_known */
	int size_known;
	const char *name;
	size_t max_pixels;
	struct catacal_image *img;
	uint8_t *rows;    /* one PNG row, or every row of an interlaced image */
	uint8_t *rgb8;    /* 8-bit RGB (or gray) row for the conversions */
	int code;         /* CATACAL_E_* of the failure */
	int own_msg;      /* msg is a whole sentence already (size checks) */
	char msg[CATACAL_DIAG_MAX];
};

static void on_error(png_structp png, png_const_charp what)
{
	struct pdec *s = png_get_error_ptr(png);

	if (!s->code)
		s->code = CATACAL_E_CORRUPT;
	if (!s->msg[0])
		snprintf(s->msg, sizeof s->msg, "%s", what);
	png_longjmp(png, 1);
}

static void on_warning(png_structp png, png_const_charp what)
{
	(void)png; /* ancillary trouble (a bad iCCP, a CRC in a text chunk): pixels are fine */
	(void)what;
}

static void read_bytes(png_structp png, png_bytep out, size_t n)
{
	struct pdec *s = png_get_io_ptr(png);
	size_t got;

	if (s->f) {
		got = fread(out, 1, n, s->f);
		if (got < n) {
			s->code = ferror(s->f) ? CATACAL_E_IO : CATACAL_E_TRUNCATED;
			png_error(png, s->code == CATACAL_E_IO ? "read failed" : "the file ends early");
		}
		return;
	}
	if ((size_t)(s->end - s->p) < n) {
		s->code = CATACAL_E_TRUNCATED;
		png_error(png, "the data end early");
	}
	memcpy(out, s->p, n);
	s->p += n;
}

/* One decoded PNG row (channels c, 8 or 16 bits) to one row of the output. */
static void convert_row(struct pdec *s, const uint8_t *src, int c, int bd, uint8_t *dst)
{
	size_t x, w = (size_t)s->img->width;
	int gray = c <= 2, k;
	struct catacal_image a, b;

#define SAMPLE(i) (bd == 16 ? catacal__imageio_scale((unsigned)src[2 * (i)] << 8 | src[2 * (i) + 1], \
                                                    65535u, 255u)                                 \
                            : (unsigned)src[i])
	switch (s->img->format) {
	case CATACAL_PIXFMT_GREY16: /* 16-bit gray as stored */
		for (x = 0; x < w; x++)
			((uint16_t *)(void *)dst)[x] =
				(uint16_t)((unsigned)src[2 * x * (size_t)c] << 8 | src[2 * x * (size_t)c + 1]);
		break;
	case CATACAL_PIXFMT_GREY8:
		if (gray) {
			for (x = 0; x < w; x++)
				dst[x] = (uint8_t)SAMPLE(x * (size_t)c);
			break;
		}
		for (x = 0; x < w; x++)
			for (k = 0; k < 3; k++)
				s->rgb8[3 * x + (size_t)k] = (uint8_t)SAMPLE(x * (size_t)c + (size_t)k);
		catacal_image_view(&a, CATACAL_PIXFMT_RGB24, (int)w, 1, 0, s->rgb8);
		catacal_image_view(&b, CATACAL_PIXFMT_GREY8, (int)w, 1, 0, dst);
		catacal_image_convert(&a, 0, &b); /* the library's luma */
		break;
	default: /* RGB24 */
		for (x = 0; x < w; x++)
			for (k = 0; k < 3; k++)
				dst[3 * x + (size_t)k] =
					(uint8_t)SAMPLE(x * (size_t)c + (size_t)(gray ? 0 : k));
		break;
	}
#undef SAMPLE
}

static int decode_body(struct pdec *s, enum catacal_image_want want)
{
	png_uint_32 w, h, y;
	int bd, ct, il, passes, pass, c, rc;
	size_t rowbytes, file_bits;
	enum catacal_pixfmt fmt;

	png_read_info(s->png, s->info);
	png_get_IHDR(s->png, s->info, &w, &h, &bd, &ct, &il, NULL, NULL);
	if ((rc = catacal__imageio_check_size(s->name, (unsigned long)w, (unsigned long)h,
	                                     s->max_pixels, s->msg, sizeof s->msg))) {
		s->own_msg = 1;
		return rc;
	}
	/* a header claiming more pixels than the file can possibly hold is refused here,
	 * before the image is allocated */
	file_bits = (size_t)w * (size_t)png_get_channels(s->png, s->info) * (size_t)bd;
	if (s->size_known &&
	    (unsigned long long)h * ((file_bits + 7) / 8) >
	            s->size * DEFLATE_MAX_RATIO + 65536u) {
		snprintf(s->msg, sizeof s->msg,
		         "%s: PNG claims %lux%lu (%llu bytes of pixels), more than deflate can pack "
		         "into the file's %llu bytes: truncated or forged",
		         s->name, (unsigned long)w, (unsigned long)h,
		         (unsigned long long)h * ((file_bits + 7) / 8), s->size);
		s->own_msg = 1;
		return CATACAL_E_TRUNCATED;
	}
	if (ct == PNG_COLOR_TYPE_PALETTE)
		png_set_palette_to_rgb(s->png);
	if (ct == PNG_COLOR_TYPE_GRAY && bd < 8)
		png_set_expand_gray_1_2_4_to_8(s->png);
	passes = png_set_interlace_handling(s->png);
	png_read_update_info(s->png, s->info);
	c = png_get_channels(s->png, s->info);
	bd = png_get_bit_depth(s->png, s->info);
	rowbytes = png_get_rowbytes(s->png, s->info);
	if (c < 1 || c > 4 || (bd != 8 && bd != 16) ||
	    rowbytes != (size_t)w * (size_t)c * (size_t)bd / 8) {
		snprintf(s->msg, sizeof s->msg, "unexpected layout after libpng's transforms");
		return CATACAL_E_UNSUPPORTED;
	}
	if (c <= 2)
		fmt = want == CATACAL_WANT_RGB24  ? CATACAL_PIXFMT_RGB24
		      : want == CATACAL_WANT_ANY && bd == 16 ? CATACAL_PIXFMT_GREY16
		                                              : CATACAL_PIXFMT_GREY8;
	else
		fmt = want == CATACAL_WANT_GREY8 ? CATACAL_PIXFMT_GREY8 : CATACAL_PIXFMT_RGB24;
	if ((rc = catacal_image_alloc(s->img, fmt, (int)w, (int)h))) {
		snprintf(s->msg, sizeof s->msg, "cannot allocate %lux%lu: %s", (unsigned long)w,
		         (unsigned long)h, catacal_strerror(rc));
		return rc;
	}
	/* staging: one row, or the whole image when it is interlaced (Adam7 fills each row
	 * in seven passes) */
	s->rows = malloc(rowbytes * (passes > 1 ? (size_t)h : 1u));
	s->rgb8 = malloc((size_t)w * 3u);
	if (!s->rows || !s->rgb8) {
		snprintf(s->msg, sizeof s->msg, "out of memory");
		return CATACAL_E_NOMEM;
	}
	if (passes > 1) {
		for (pass = 0; pass < passes; pass++)
			for (y = 0; y < h; y++)
				png_read_row(s->png, s->rows + (size_t)y * rowbytes, NULL);
		for (y = 0; y < h; y++)
			convert_row(s, s->rows + (size_t)y * rowbytes, c, bd,
			            s->img->data + (size_t)y * (size_t)s->img->stride);
	} else {
		for (y = 0; y < h; y++) {
			png_read_row(s->png, s->rows, NULL);
			convert_row(s, s->rows, c, bd,
			            s->img->data + (size_t)y * (size_t)s->img->stride);
		}
	}
	png_read_end(s->png, NULL); /* the rest of the file up to IEND, CRCs checked */
	return CATACAL_OK;
}

static int decode_run(struct pdec *s, enum catacal_image_want want)
{
	if (setjmp(png_jmpbuf(s->png)))
		return s->code ? s->code : CATACAL_E_CORRUPT;
	return decode_body(s, want);
}

static int png_decode(struct pdec *s, enum catacal_image_want want, struct catacal_diag *diag)
{
	int rc;

	memset(s->img, 0, sizeof *s->img);
	if (want != CATACAL_WANT_ANY && want != CATACAL_WANT_GREY8 && want != CATACAL_WANT_RGB24)
		return catacal_diag_set(diag, CATACAL_E_INVAL, "%s: want %d is not a reader output",
		                        s->name, (int)want);
	s->png = png_create_read_struct(PNG_LIBPNG_VER_STRING, s, on_error, on_warning);
	if (!s->png || !(s->info = png_create_info_struct(s->png))) {
		png_destroy_read_struct(&s->png, NULL, NULL);
		return catacal_diag_set(diag, CATACAL_E_NOMEM, "%s: out of memory", s->name);
	}
	png_set_read_fn(s->png, s, read_bytes);
	/* the pixels are bounded by the size checks; bound the ancillary chunks too (a zTXt or
	 * iCCP that inflates to gigabytes, thousands of sPLT/text chunks) */
	png_set_chunk_malloc_max(s->png, (png_alloc_size_t)8 << 20);
	png_set_chunk_cache_max(s->png, 256);
	/* libpng 1.6.39 still allocates a zTXt/iTXt/iCCP chunk's announced length before it
	 * reads it (a 49-byte file announcing 782 MB took 766 MB and 27 s): no ancillary
	 * chunk changes the luminance read here (alpha is dropped, gamma and colour profiles
	 * are ignored), so all of them are skipped unread, in small pieces */
	png_set_keep_unknown_chunks(s->png, PNG_HANDLE_CHUNK_NEVER, NULL, -1);
	rc = decode_run(s, want);
	png_destroy_read_struct(&s->png, &s->info, NULL);
	free(s->rows);
	free(s->rgb8);
	if (rc) {
		catacal_image_free(s->img);
		if (s->own_msg)
			return catacal_diag_set(diag, rc, "%s", s->msg);
		return catacal_diag_set(diag, rc, "%s: PNG: %s", s->name,
		                        s->msg[0] ? s->msg : catacal_strerror(rc));
	}
	return CATACAL_OK;
}

int catacal_png_decode(const void *buf, size_t len, enum catacal_image_want want,
                       size_t max_pixels, const char *name, struct catacal_image *img,
                       struct catacal_diag *diag)
{
	struct pdec s;

	catacal_diag_clear(diag);
	if (!img)
		return catacal_diag_set(diag, CATACAL_E_INVAL, "png decode: NULL image");
	memset(img, 0, sizeof *img);
	memset(&s, 0, sizeof s);
	s.name = name ? name : "(image)";
	if (!buf)
		return catacal_diag_set(diag, CATACAL_E_INVAL, "%s: no data", s.name);
	s.p = buf;
	s.end = s.p + len;
	s.size = len;
	s.size_known = 1;
	s.max_pixels = max_pixels;
	s.img = img;
	return png_decode(&s, want, diag);
}

int catacal__png_read_stream(FILE *f, unsigned long long size, int size_known, const char *name,
                            enum catacal_image_want want, size_t max_pixels,
                            struct catacal_image *img, struct catacal_diag *diag)
{
	struct pdec s;

	memset(&s, 0, sizeof s);
	s.f = f;
	s.size = size;
	s.size_known = size_known;
	s.name = name;
	s.max_pixels = max_pixels;
	s.img = img;
	return png_decode(&s, want, diag);
}

/* ---- encoding ------------------------------------------------------------------------ */

struct penc {
	png_structp png;
	png_infop info;
	uint8_t *out;
	size_t len, cap;
	uint8_t *row; /* big-endian copy of a GREY16 row */
	int code;
	char msg[CATACAL_DIAG_MAX];
};

static void enc_error(png_structp png, png_const_charp what)
{
	struct penc *s = png_get_error_ptr(png);

	if (!s->code)
		s->code = CATACAL_E_UNSUPPORTED;
	if (!s->msg[0])
		snprintf(s->msg, sizeof s->msg, "%s", what);
	png_longjmp(png, 1);
}

static void write_bytes(png_structp png, png_bytep data, size_t n)
{
	struct penc *s = png_get_io_ptr(png);

	if (n > s->cap - s->len) {
		size_t cap = s->cap ? s->cap : 65536u;
		uint8_t *p;

		while (cap - s->len < n) {
			if (cap > SIZE_MAX / 2) {
				s->code = CATACAL_E_OVERFLOW;
				png_error(png, "the PNG is too large");
			}
			cap *= 2;
		}
		if (!(p = realloc(s->out, cap))) {
			s->code = CATACAL_E_NOMEM;
			png_error(png, "out of memory");
		}
		s->out = p;
		s->cap = cap;
	}
	memcpy(s->out + s->len, data, n);
	s->len += n;
}

static void flush_bytes(png_structp png)
{
	(void)png;
}

static void encode_body(struct penc *s, const struct catacal_image *img)
{
	int y, x;
	int gray16 = img->format == CATACAL_PIXFMT_GREY16;

	png_set_write_fn(s->png, s, write_bytes, flush_bytes);
	png_set_IHDR(s->png, s->info, (png_uint_32)img->width, (png_uint_32)img->height,
	             gray16 ? 16 : 8,
	             img->format == CATACAL_PIXFMT_RGB24 ? PNG_COLOR_TYPE_RGB : PNG_COLOR_TYPE_GRAY,
	             PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
	png_write_info(s->png, s->info);
	for (y = 0; y < img->height; y++) {
		const uint8_t *src = img->data + (size_t)y * (size_t)img->stride;

		if (gray16) {
			const uint16_t *s16 = (const uint16_t *)(const void *)src;

			for (x = 0; x < img->width; x++) {
				s->row[2 * x] = (uint8_t)(s16[x] >> 8);
				s->row[2 * x + 1] = (uint8_t)(s16[x] & 0xff);
			}
			png_write_row(s->png, s->row);
		} else {
			png_write_row(s->png, src);
		}
	}
	png_write_end(s->png, NULL);
}

static int encode_run(struct penc *s, const struct catacal_image *img)
{
	if (setjmp(png_jmpbuf(s->png)))
		return s->code ? s->code : CATACAL_E_UNSUPPORTED;
	encode_body(s, img);
	return CATACAL_OK;
}

int catacal_png_encode(const struct catacal_image *img, unsigned char **out, size_t *len,
                       struct catacal_diag *diag)
{
	struct penc s;
	int rc;

	catacal_diag_clear(diag);
	if (!out || !len)
		return catacal_diag_set(diag, CATACAL_E_INVAL, "png encode: NULL argument");
	*out = NULL;
	*len = 0;
	if ((rc = catacal_image_check(img)))
		return catacal_diag_set(diag, rc, "png encode: %s", catacal_strerror(rc));
	if (img->format != CATACAL_PIXFMT_GREY8 && img->format != CATACAL_PIXFMT_GREY16 &&
	    img->format != CATACAL_PIXFMT_RGB24)
		return catacal_diag_set(diag, CATACAL_E_IMAGE_FORMAT,
		                        "png encode: %s pixels: PNG takes grey8, grey16 or rgb24 "
		                        "(convert first)",
		                        catacal_pixfmt_name(img->format));
	memset(&s, 0, sizeof s);
	if (img->format == CATACAL_PIXFMT_GREY16 && !(s.row = malloc((size_t)img->width * 2u)))
		return catacal_diag_set(diag, CATACAL_E_NOMEM, "png encode: out of memory");
	s.png = png_create_write_struct(PNG_LIBPNG_VER_STRING, &s, enc_error, on_warning);
	if (!s.png || !(s.info = png_create_info_struct(s.png))) {
		png_destroy_write_struct(&s.png, NULL);
		free(s.row);
		return catacal_diag_set(diag, CATACAL_E_NOMEM, "png encode: out of memory");
	}
	rc = encode_run(&s, img);
	png_destroy_write_struct(&s.png, &s.info);
	free(s.row);
	if (rc) {
		free(s.out);
		return catacal_diag_set(diag, rc, "png encode: %dx%d %s: %s", img->width,
		                        img->height, catacal_pixfmt_name(img->format),
		                        s.msg[0] ? s.msg : catacal_strerror(rc));
	}
	*out = s.out;
	*len = s.len;
	return CATACAL_OK;
}
