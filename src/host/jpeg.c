/*
 * JPEG in memory through libjpeg(-turbo)'s classic API.
 *
 * libjpeg reports a fatal error by calling error_exit(), which must not return: each
 * codec's work runs in one function that sets a jump buffer, and the state that must
 * survive the jump (the codec struct, the buffers to free, the code and message) lives in
 * a struct owned by the caller of that function, so it is not an automatic variable of
 * the function that called setjmp() (C99 7.13.2.1).
 *
 * libjpeg also "warns" and goes on where the data are damaged: a stream cut short is padded
 * with gray (JWRN_JPEG_EOF), a corrupt entropy-coded segment is resynchronised. A
 * calibration image repaired that way would bias the detection, so those warnings end
 * the decode like errors; only warnings about metadata are let through.
 */
#include <limits.h>
#include <setjmp.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <jerror.h>
#include <jpeglib.h>

#include "catacal/imageio.h"
#include "host.h"
#include "imageio_int.h"

/* A progressive JPEG can hold thousands of tiny scans that take minutes to decode; real
 * encoders write about ten. libjpeg-turbo's own fuzzers stop at 500. */
#define JPEG_MAX_SCANS 500

struct jerr {
	struct jpeg_error_mgr pub;
	jmp_buf jump;
	int code;                     /* CATACAL_E_* of the failure */
	char msg[JMSG_LENGTH_MAX];    /* libjpeg's sentence */
};

static void on_error(j_common_ptr cinfo)
{
	struct jerr *e = (struct jerr *)(void *)cinfo->err;

	(*cinfo->err->format_message)(cinfo, e->msg);
	switch (cinfo->err->msg_code) {
	case JERR_OUT_OF_MEMORY:
	case JERR_NO_BACKING_STORE:
	case JERR_TFILE_CREATE:
		e->code = CATACAL_E_NOMEM;
		break;
	case JERR_INPUT_EMPTY:
	case JERR_INPUT_EOF:
		e->code = CATACAL_E_TRUNCATED;
		break;
	case JERR_IMAGE_TOO_BIG: /* beyond libjpeg's 65500 */
	case JERR_EMPTY_IMAGE:   /* a zero dimension */
		e->code = CATACAL_E_IMAGE_SIZE;
		break;
	case JERR_BAD_PRECISION: /* 12-bit JPEG in an 8-bit libjpeg */
	case JERR_NOT_COMPILED:
	case JERR_NOTIMPL:
	case JERR_CONVERSION_NOTIMPL:
		e->code = CATACAL_E_UNSUPPORTED;
		break;
	default:
		e->code = CATACAL_E_CORRUPT;
		break;
	}
	longjmp(e->jump, 1);
}

/* Warnings (level -1) about damaged data are fatal; trace messages (level >= 0) are not. */
static void on_message(j_common_ptr cinfo, int level)
{
	struct jerr *e = (struct jerr *)(void *)cinfo->err;
	int code = cinfo->err->msg_code;

	if (level >= 0)
		return;
	if (code == JWRN_ADOBE_XFORM || code == JWRN_JFIF_MAJOR || code == JWRN_BOGUS_ICC)
		return; /* metadata only: the pixels are fine */
	(*cinfo->err->format_message)(cinfo, e->msg);
	e->code = code == JWRN_JPEG_EOF ? CATACAL_E_TRUNCATED : CATACAL_E_CORRUPT;
	longjmp(e->jump, 1);
}

static void on_output(j_common_ptr cinfo)
{
	(void)cinfo; /* libjpeg writes nothing to stderr */
}

static void jerr_init(struct jerr *e)
{
	jpeg_std_error(&e->pub);
	e->pub.error_exit = on_error;
	e->pub.emit_message = on_message;
	e->pub.output_message = on_output;
	e->code = CATACAL_OK;
	e->msg[0] = '\0';
}

/* ---- encoding ------------------------------------------------------------------------ */

struct enc {
	struct jpeg_compress_struct c;
	struct jerr err;
	int created;
	unsigned char *out; /* jpeg_mem_dest's buffer (malloc'd by libjpeg) */
	unsigned long outlen;
};

static void encode_body(struct enc *s, const struct catacal_image *img, int quality,
                        enum catacal_jpeg_chroma chroma)
{
	int y;

	jpeg_create_compress(&s->c);
	s->created = 1;
	jpeg_mem_dest(&s->c, &s->out, &s->outlen);
	s->c.image_width = (JDIMENSION)img->width;
	s->c.image_height = (JDIMENSION)img->height;
	if (img->format == CATACAL_PIXFMT_GREY8) {
		s->c.input_components = 1;
		s->c.in_color_space = JCS_GRAYSCALE;
	} else {
		s->c.input_components = 3;
		s->c.in_color_space = JCS_RGB;
	}
	jpeg_set_defaults(&s->c); /* YCbCr, 2x2 luma sampling (4:2:0), Huffman tables */
	jpeg_set_quality(&s->c, quality, TRUE);
	s->c.optimize_coding = FALSE; /* standard tables: the bytes a camera would send */
	s->c.dct_method = JDCT_ISLOW;
	if (img->format == CATACAL_PIXFMT_RGB24) {
		s->c.comp_info[0].h_samp_factor = chroma == CATACAL_JPEG_444 ? 1 : 2;
		s->c.comp_info[0].v_samp_factor = chroma == CATACAL_JPEG_420 ? 2 : 1;
		s->c.comp_info[1].h_samp_factor = s->c.comp_info[1].v_samp_factor = 1;
		s->c.comp_info[2].h_samp_factor = s->c.comp_info[2].v_samp_factor = 1;
	}
	jpeg_start_compress(&s->c, TRUE);
	for (y = 0; y < img->height; y++) {
		/* libjpeg takes non-const rows but only reads them */
		JSAMPROW row = (JSAMPROW)(uintptr_t)(img->data + (size_t)y * (size_t)img->stride);

		jpeg_write_scanlines(&s->c, &row, 1);
	}
	jpeg_finish_compress(&s->c);
}

static int encode_run(struct enc *s, const struct catacal_image *img, int quality,
                      enum catacal_jpeg_chroma chroma)
{
	s->c.err = &s->err.pub;
	if (setjmp(s->err.jump))
		return s->err.code;
	encode_body(s, img, quality, chroma);
	return CATACAL_OK;
}

int catacal_jpeg_encode(const struct catacal_image *img, int quality,
                        enum catacal_jpeg_chroma chroma, unsigned char **out, size_t *len,
                        struct catacal_diag *diag)
{
	struct enc s;
	int rc;

	catacal_diag_clear(diag);
	if (!out || !len)
		return catacal_diag_set(diag, CATACAL_E_INVAL, "jpeg encode: NULL argument");
	*out = NULL;
	*len = 0;
	if ((rc = catacal_image_check(img)))
		return catacal_diag_set(diag, rc, "jpeg encode: %s", catacal_strerror(rc));
	if (img->format != CATACAL_PIXFMT_GREY8 && img->format != CATACAL_PIXFMT_RGB24)
		return catacal_diag_set(diag, CATACAL_E_IMAGE_FORMAT,
		                        "jpeg encode: %s pixels: JPEG takes grey8 or rgb24 "
		                        "(convert first)",
		                        catacal_pixfmt_name(img->format));
	if (quality < 1 || quality > 100)
		return catacal_diag_set(diag, CATACAL_E_INVAL,
		                        "jpeg encode: quality %d: must be 1 .. 100", quality);
	if (chroma != CATACAL_JPEG_420 && chroma != CATACAL_JPEG_422 && chroma != CATACAL_JPEG_444)
		return catacal_diag_set(diag, CATACAL_E_INVAL,
		                        "jpeg encode: chroma %d: must be 4:2:0, 4:2:2 or 4:4:4",
		                        (int)chroma);
	memset(&s, 0, sizeof s);
	jerr_init(&s.err);
	rc = encode_run(&s, img, quality, chroma);
	if (s.created)
		jpeg_destroy_compress(&s.c);
	if (rc) {
		free(s.out);
		return catacal_diag_set(diag, rc, "jpeg encode: %dx%d %s: %s", img->width,
		                        img->height, catacal_pixfmt_name(img->format),
		                        s.err.msg[0] ? s.err.msg : catacal_strerror(rc));
	}
	*out = s.out;
	*len = (size_t)s.outlen;
	return CATACAL_OK;
}

/* ---- decoding ------------------------------------------------------------------------ */

struct dec {
	struct jpeg_decompress_struct d;
	struct jerr err;
	struct jpeg_progress_mgr progress;
	int created;
	FILE *f; /* the source when streaming from a file, else the buffer */
	const char *name;
	size_t max_pixels;
	struct catacal_image *img; /* the output, freed on failure (unless `into`) */
	int into;                  /* img is the caller's view: decode into it */
	uint8_t *row;              /* RGB staging row (RGB-coded JPEG read as gray) */
	int limit_code;            /* set when the size checks refuse the image */
	char limit_msg[CATACAL_DIAG_MAX];
};

static void on_progress(j_common_ptr cinfo)
{
	j_decompress_ptr d = (j_decompress_ptr)cinfo;

	if (cinfo->is_decompressor && d->input_scan_number > JPEG_MAX_SCANS) {
		struct jerr *e = (struct jerr *)(void *)cinfo->err;

		snprintf(e->msg, sizeof e->msg, "more than %d progressive scans", JPEG_MAX_SCANS);
		e->code = CATACAL_E_UNSUPPORTED;
		longjmp(e->jump, 1);
	}
}

static int decode_body(struct dec *s, const void *buf, size_t len, enum catacal_image_want want)
{
	enum catacal_pixfmt fmt;
	int rc, gray_via_rgb = 0;
	JDIMENSION y;

	jpeg_create_decompress(&s->d);
	s->created = 1;
	s->progress.progress_monitor = on_progress;
	s->d.progress = &s->progress;
	if (s->f)
		jpeg_stdio_src(&s->d, s->f);
	else
		jpeg_mem_src(&s->d, buf, (unsigned long)len);
	jpeg_read_header(&s->d, TRUE);

	rc = catacal__imageio_check_size(s->name, (unsigned long)s->d.image_width,
	                                (unsigned long)s->d.image_height, s->max_pixels,
	                                s->limit_msg, sizeof s->limit_msg);
	if (rc) {
		s->limit_code = rc;
		return rc;
	}
	/* libjpeg's working memory (the coefficients of a progressive JPEG: 2 bytes per
	 * sample) stays within a small multiple of the image */
	{
		size_t bound = (size_t)s->d.image_width * s->d.image_height * 8u + (32u << 20);

		s->d.mem->max_memory_to_use = bound > (size_t)LONG_MAX ? LONG_MAX : (long)bound;
	}

	switch (s->d.jpeg_color_space) {
	case JCS_GRAYSCALE:
		fmt = want == CATACAL_WANT_RGB24 ? CATACAL_PIXFMT_RGB24 : CATACAL_PIXFMT_GREY8;
		break;
	case JCS_YCbCr:
		fmt = want == CATACAL_WANT_GREY8 ? CATACAL_PIXFMT_GREY8 : CATACAL_PIXFMT_RGB24;
		break;
	case JCS_RGB:
		fmt = want == CATACAL_WANT_GREY8 ? CATACAL_PIXFMT_GREY8 : CATACAL_PIXFMT_RGB24;
		gray_via_rgb = fmt == CATACAL_PIXFMT_GREY8;
		break;
	default:
		snprintf(s->err.msg, sizeof s->err.msg,
		         "colour space %d (CMYK or YCCK) is not supported",
		         (int)s->d.jpeg_color_space);
		return CATACAL_E_UNSUPPORTED;
	}
	s->d.out_color_space =
		fmt == CATACAL_PIXFMT_GREY8 && !gray_via_rgb ? JCS_GRAYSCALE : JCS_RGB;
	s->d.dct_method = JDCT_ISLOW;
	jpeg_start_decompress(&s->d);
	if (s->d.output_width != s->d.image_width || s->d.output_height != s->d.image_height) {
		snprintf(s->err.msg, sizeof s->err.msg, "output size differs from the frame's");
		return CATACAL_E_CORRUPT;
	}
	if (s->into) {
		if ((int)s->d.output_width != s->img->width ||
		    (int)s->d.output_height != s->img->height) {
			snprintf(s->err.msg, sizeof s->err.msg, "the frame is %ux%u, not %dx%d",
			         (unsigned)s->d.output_width, (unsigned)s->d.output_height,
			         s->img->width, s->img->height);
			return CATACAL_E_IMAGE_SIZE;
		}
	} else if ((rc = catacal_image_alloc(s->img, fmt, (int)s->d.output_width,
	                                     (int)s->d.output_height))) {
		snprintf(s->err.msg, sizeof s->err.msg, "cannot allocate the image: %s",
		         catacal_strerror(rc));
		return rc;
	}
	if (gray_via_rgb && !(s->row = malloc((size_t)s->d.output_width * 3u))) {
		snprintf(s->err.msg, sizeof s->err.msg, "out of memory");
		return CATACAL_E_NOMEM;
	}
	while ((y = s->d.output_scanline) < s->d.output_height) {
		uint8_t *dst = s->img->data + (size_t)y * (size_t)s->img->stride;
		JSAMPROW row = gray_via_rgb ? s->row : dst;

		jpeg_read_scanlines(&s->d, &row, 1);
		if (gray_via_rgb) {
			struct catacal_image a, b;

			catacal_image_view(&a, CATACAL_PIXFMT_RGB24, s->img->width, 1, 0, s->row);
			catacal_image_view(&b, CATACAL_PIXFMT_GREY8, s->img->width, 1, 0, dst);
			catacal_image_convert(&a, 0, &b);
		}
	}
	jpeg_finish_decompress(&s->d);
	return CATACAL_OK;
}

/* The jump target of libjpeg's errors: the work is in decode_body(). */
static int decode_run(struct dec *s, const void *buf, size_t len, enum catacal_image_want want)
{
	s->d.err = &s->err.pub;
	if (setjmp(s->err.jump))
		return s->err.code;
	return decode_body(s, buf, len, want);
}

static int jpeg_decode(struct dec *s, const void *buf, size_t len, enum catacal_image_want want,
                       struct catacal_diag *diag)
{
	int rc;

	if (want != CATACAL_WANT_ANY && want != CATACAL_WANT_GREY8 && want != CATACAL_WANT_RGB24)
		return catacal_diag_set(diag, CATACAL_E_INVAL, "%s: want %d is not a reader output",
		                        s->name, (int)want);
	jerr_init(&s->err);
	rc = decode_run(s, buf, len, want);
	if (s->created)
		jpeg_destroy_decompress(&s->d);
	free(s->row);
	if (rc) {
		if (!s->into)
			catacal_image_free(s->img);
		if (s->limit_code)
			return catacal_diag_set(diag, rc, "%s", s->limit_msg);
		return catacal_diag_set(diag, rc, "%s: JPEG: %s", s->name,
		                        s->err.msg[0] ? s->err.msg : catacal_strerror(rc));
	}
	return CATACAL_OK;
}

int catacal_jpeg_decode(const void *buf, size_t len, enum catacal_image_want want,
                        size_t max_pixels, const char *name, struct catacal_image *img,
                        struct catacal_diag *diag)
{
	struct dec s;

	catacal_diag_clear(diag);
	if (!img)
		return catacal_diag_set(diag, CATACAL_E_INVAL, "jpeg decode: NULL image");
	memset(img, 0, sizeof *img);
	name = name ? name : "(image)";
	if (!buf)
		return catacal_diag_set(diag, CATACAL_E_INVAL, "%s: no data", name);
	if (len < 2 || ((const uint8_t *)buf)[0] != 0xff || ((const uint8_t *)buf)[1] != 0xd8)
		return catacal_diag_set(diag, len < 2 ? CATACAL_E_TRUNCATED : CATACAL_E_CORRUPT,
		                        "%s: not a JPEG (no start-of-image marker)", name);
	memset(&s, 0, sizeof s);
	s.name = name;
	s.max_pixels = max_pixels;
	s.img = img;
	return jpeg_decode(&s, buf, len, want, diag);
}

int catacal__jpeg_read_stream(FILE *f, const char *name, enum catacal_image_want want,
                             size_t max_pixels, struct catacal_image *img,
                             struct catacal_diag *diag)
{
	struct dec s;

	memset(img, 0, sizeof *img);
	memset(&s, 0, sizeof s);
	s.f = f;
	s.name = name;
	s.max_pixels = max_pixels;
	s.img = img;
	return jpeg_decode(&s, NULL, 0, want, diag);
}

int catacal__jpeg_decode_into(const void *buf, size_t len, struct catacal_image *dst,
                             const char *name, struct catacal_diag *diag)
{
	struct dec s;
	int rc;

	catacal_diag_clear(diag);
	name = name ? name : "(frame)";
	if ((rc = catacal_image_check(dst)))
		return catacal_diag_set(diag, rc, "%s: %s", name, catacal_strerror(rc));
	if (dst->format != CATACAL_PIXFMT_GREY8 && dst->format != CATACAL_PIXFMT_RGB24)
		return catacal_diag_set(diag, CATACAL_E_IMAGE_FORMAT,
		                        "%s: JPEG decodes to grey8 or rgb24, not %s", name,
		                        catacal_pixfmt_name(dst->format));
	if (!buf || len < 2 || ((const uint8_t *)buf)[0] != 0xff ||
	    ((const uint8_t *)buf)[1] != 0xd8)
		return catacal_diag_set(diag, CATACAL_E_CORRUPT,
		                        "%s: not a JPEG (no start-of-image marker)", name);
	memset(&s, 0, sizeof s);
	s.name = name;
	s.img = dst;
	s.into = 1;
	return jpeg_decode(&s, buf, len,
	                   dst->format == CATACAL_PIXFMT_GREY8 ? CATACAL_WANT_GREY8
	                                                      : CATACAL_WANT_RGB24,
	                   diag);
}
