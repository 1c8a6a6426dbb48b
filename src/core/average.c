/*
 * Frame averaging for the grabber: a 16-bit accumulator of luma samples and its rounded
 * mean. Kept in the core so that a microcontroller reading a camera can average too.
 *
 * Why 16 bits: a calibration image is 640 x 480 or so; a 32-bit accumulator would double
 * the memory for no use, since averaging more than a few dozen frames of a real camera
 * stops helping (fixed-pattern noise and slow drift do not average out). 257 frames of
 * 255 fill 16 bits exactly.
 */
#include <string.h>

#include "catacal/average.h"

/* BT.601 luma, the weights of catacal_image_convert(): (77 R + 150 G + 29 B + 128) / 256 */
static unsigned luma(const uint8_t *p)
{
	return (77u * p[0] + 150u * p[1] + 29u * p[2] + 128u) >> 8;
}

static int pixfmt_bytes(enum catacal_pixfmt f)
{
	switch (f) {
	case CATACAL_PIXFMT_GREY8: return 1;
	case CATACAL_PIXFMT_GREY16: return 2;
	case CATACAL_PIXFMT_RGB24: return 3;
	case CATACAL_PIXFMT_YUYV: return 2;
	case CATACAL_PIXFMT_RGBX32: return 4;
	}
	return 0;
}

static unsigned sample(const uint8_t *row, enum catacal_pixfmt f, int x)
{
	switch (f) {
	case CATACAL_PIXFMT_YUYV: return row[2 * x]; /* Y0 U Y1 V: Y of pixel x at 2x */
	case CATACAL_PIXFMT_RGB24: return luma(row + 3 * x);
	case CATACAL_PIXFMT_RGBX32: return luma(row + 4 * x);
	default: return row[x];
	}
}

/*
 * The checks of catacal_image_check(), repeated here so that this object needs nothing
 * but memcpy (the build test holds every core object to libm and mem*).
 */
static int view_check(const struct catacal_image *img)
{
	int bpp;

	if (!img->data)
		return CATACAL_E_INVAL;
	bpp = pixfmt_bytes(img->format);
	if (bpp == 0)
		return CATACAL_E_IMAGE_FORMAT;
	if (img->width < 1 || img->height < 1 || img->width > CATACAL_IMAGE_MAX_DIM ||
	    img->height > CATACAL_IMAGE_MAX_DIM)
		return CATACAL_E_IMAGE_SIZE;
	if (img->stride < img->width * bpp ||
	    (img->format == CATACAL_PIXFMT_YUYV && (img->width & 1)))
		return CATACAL_E_IMAGE;
	return CATACAL_OK;
}

static int same_size(const struct catacal_image *a, const struct catacal_image *b)
{
	return a->width == b->width && a->height == b->height;
}

int catacal_grab_accumulate(struct catacal_image *acc, const struct catacal_image *frame)
{
	int rc, x, y;

	if (!acc || !frame)
		return CATACAL_E_INVAL;
	if ((rc = view_check(acc)) || (rc = view_check(frame)))
		return rc;
	if (acc->format != CATACAL_PIXFMT_GREY16 ||
	    (frame->format != CATACAL_PIXFMT_GREY8 && frame->format != CATACAL_PIXFMT_YUYV &&
	     frame->format != CATACAL_PIXFMT_RGB24))
		return CATACAL_E_IMAGE_FORMAT;
	if (!same_size(acc, frame))
		return CATACAL_E_IMAGE_SIZE;

	/* first pass: would any sum pass 65535? (then nothing is changed) */
	for (y = 0; y < frame->height; y++) {
		const uint8_t *src = frame->data + (size_t)y * frame->stride;
		const uint8_t *dst = acc->data + (size_t)y * acc->stride;

		for (x = 0; x < frame->width; x++) {
			uint16_t a;

			memcpy(&a, dst + 2 * (size_t)x, 2);
			if (a > 65535u - sample(src, frame->format, x))
				return CATACAL_E_OVERFLOW;
		}
	}
	for (y = 0; y < frame->height; y++) {
		const uint8_t *src = frame->data + (size_t)y * frame->stride;
		uint8_t *dst = acc->data + (size_t)y * acc->stride;

		for (x = 0; x < frame->width; x++) {
			uint16_t a;

			memcpy(&a, dst + 2 * (size_t)x, 2);
			a = (uint16_t)(a + sample(src, frame->format, x));
			memcpy(dst + 2 * (size_t)x, &a, 2);
		}
	}
	return CATACAL_OK;
}

int catacal_grab_mean(const struct catacal_image *acc, int count, struct catacal_image *out)
{
	unsigned limit = 255u * (unsigned)count;
	int rc, x, y;

	if (!acc || !out || count < 1 || count > CATACAL_GRAB_MAX_AVERAGE)
		return CATACAL_E_INVAL;
	if ((rc = view_check(acc)) || (rc = view_check(out)))
		return rc;
	if (acc->format != CATACAL_PIXFMT_GREY16 || out->format != CATACAL_PIXFMT_GREY8)
		return CATACAL_E_IMAGE_FORMAT;
	if (!same_size(acc, out))
		return CATACAL_E_IMAGE_SIZE;
	for (y = 0; y < acc->height; y++) {
		const uint8_t *src = acc->data + (size_t)y * acc->stride;

		for (x = 0; x < acc->width; x++) {
			uint16_t a;

			memcpy(&a, src + 2 * (size_t)x, 2);
			if (a > limit)
				return CATACAL_E_RANGE;
		}
	}
	for (y = 0; y < acc->height; y++) {
		const uint8_t *src = acc->data + (size_t)y * acc->stride;
		uint8_t *dst = out->data + (size_t)y * out->stride;

		for (x = 0; x < acc->width; x++) {
			uint16_t a;

			unsigned q, r;

			memcpy(&a, src + 2 * (size_t)x, 2);
			q = a / (unsigned)count;
			r = a % (unsigned)count;
			/* nearest, halves to even: no bias (halves up would add 1 / (2 count) of a
			 * level on average when count is even) */
			if (2 * r > (unsigned)count || (2 * r == (unsigned)count && (q & 1)))
				q++;
			dst[x] = (uint8_t)q;
		}
	}
	return CATACAL_OK;
}
