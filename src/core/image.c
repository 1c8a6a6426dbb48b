/*
 * Image views and the few pixel conversions the pipeline needs (no allocation).
 */
#include "catacal/image.h"

int catacal_pixfmt_bytes(enum catacal_pixfmt format)
{
	switch (format) {
	case CATACAL_PIXFMT_GREY8: return 1;
	case CATACAL_PIXFMT_GREY16: return 2;
	case CATACAL_PIXFMT_RGB24: return 3;
	case CATACAL_PIXFMT_YUYV: return 2;
	case CATACAL_PIXFMT_RGBX32: return 4;
	}
	return 0;
}

const char *catacal_pixfmt_name(enum catacal_pixfmt format)
{
	switch (format) {
	case CATACAL_PIXFMT_GREY8: return "grey8";
	case CATACAL_PIXFMT_GREY16: return "grey16";
	case CATACAL_PIXFMT_RGB24: return "rgb24";
	case CATACAL_PIXFMT_YUYV: return "yuyv";
	case CATACAL_PIXFMT_RGBX32: return "rgbx32";
	}
	return "unknown";
}

static int view_check(enum catacal_pixfmt format, int width, int height, int stride,
                      const void *data)
{
	int bpp = catacal_pixfmt_bytes(format);

	if (!data)
		return CATACAL_E_INVAL;
	if (bpp == 0)
		return CATACAL_E_IMAGE_FORMAT;
	if (width < 1 || height < 1 || width > CATACAL_IMAGE_MAX_DIM ||
	    height > CATACAL_IMAGE_MAX_DIM)
		return CATACAL_E_IMAGE_SIZE;
	/* width * bpp <= 16384 * 3: no overflow in int */
	if (stride < width * bpp)
		return CATACAL_E_IMAGE;
	if (format == CATACAL_PIXFMT_YUYV && (width & 1))
		return CATACAL_E_IMAGE;
	return CATACAL_OK;
}

int catacal_image_view(struct catacal_image *img, enum catacal_pixfmt format, int width,
                       int height, int stride, void *data)
{
	int rc;

	if (!img)
		return CATACAL_E_INVAL;
	if (stride == 0 && width > 0 && width <= CATACAL_IMAGE_MAX_DIM)
		stride = width * catacal_pixfmt_bytes(format);
	rc = view_check(format, width, height, stride, data);
	if (rc)
		return rc;
	img->width = width;
	img->height = height;
	img->stride = stride;
	img->format = format;
	img->data = data;
	return CATACAL_OK;
}

int catacal_image_check(const struct catacal_image *img)
{
	if (!img)
		return CATACAL_E_INVAL;
	return view_check(img->format, img->width, img->height, img->stride, img->data);
}

size_t catacal_image_bytes(const struct catacal_image *img)
{
	return (size_t)(img->height - 1) * (size_t)img->stride +
	       (size_t)img->width * (size_t)catacal_pixfmt_bytes(img->format);
}

int catacal_image_convert(const struct catacal_image *src, unsigned maxval16,
                          struct catacal_image *dst)
{
	int x, y, rc;

	rc = catacal_image_check(src);
	if (rc)
		return rc;
	rc = catacal_image_check(dst);
	if (rc)
		return rc;
	if (src->width != dst->width || src->height != dst->height)
		return CATACAL_E_IMAGE_SIZE;

	if (dst->format == CATACAL_PIXFMT_GREY8) {
		if (src->format == CATACAL_PIXFMT_GREY16 && (maxval16 < 1 || maxval16 > 65535))
			return CATACAL_E_INVAL;
		for (y = 0; y < src->height; y++) {
			const uint8_t *s = src->data + (size_t)y * (size_t)src->stride;
			uint8_t *d = dst->data + (size_t)y * (size_t)dst->stride;

			switch (src->format) {
			case CATACAL_PIXFMT_GREY8:
				for (x = 0; x < src->width; x++)
					d[x] = s[x];
				break;
			case CATACAL_PIXFMT_GREY16: {
				const uint16_t *s16 = (const uint16_t *)(const void *)s;

				for (x = 0; x < src->width; x++) {
					uint32_t val = s16[x] > maxval16 ? maxval16 : s16[x];

					d[x] = (uint8_t)((val * 255u + maxval16 / 2u) / maxval16);
				}
				break;
			}
			case CATACAL_PIXFMT_RGB24:
				for (x = 0; x < src->width; x++)
					d[x] = (uint8_t)((77u * s[3 * x] + 150u * s[3 * x + 1] +
					                  29u * s[3 * x + 2] + 128u) >> 8);
				break;
			case CATACAL_PIXFMT_YUYV:
				for (x = 0; x < src->width; x++)
					d[x] = s[2 * x];
				break;
			case CATACAL_PIXFMT_RGBX32:
				for (x = 0; x < src->width; x++)
					d[x] = (uint8_t)((77u * s[4 * x] + 150u * s[4 * x + 1] +
					                  29u * s[4 * x + 2] + 128u) >> 8);
				break;
			}
		}
		return CATACAL_OK;
	}
	if (dst->format == CATACAL_PIXFMT_RGB24 && src->format == CATACAL_PIXFMT_GREY8) {
		for (y = 0; y < src->height; y++) {
			const uint8_t *s = src->data + (size_t)y * (size_t)src->stride;
			uint8_t *d = dst->data + (size_t)y * (size_t)dst->stride;

			for (x = 0; x < src->width; x++)
				d[3 * x] = d[3 * x + 1] = d[3 * x + 2] = s[x];
		}
		return CATACAL_OK;
	}
	return CATACAL_E_UNSUPPORTED;
}
