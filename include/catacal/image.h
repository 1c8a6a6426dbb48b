/**
 * @file catacal/image.h
 * @brief Image views (core) and PGM/PPM files (host; PNG and JPEG: catacal/imageio.h).
 *
 * Thread safety: reentrant; an image is shared between threads only for reading.
 *
 * A struct catacal_image is a view: width, height, stride and a pointer to pixels owned by
 * somebody else (a V4L2 buffer, a static array on a microcontroller, a malloc'd block).
 * Making a view never copies. Pixel (x, y) of an 8-bit gray view is
 * `data[y * stride + x]`; its centre has the coordinates (u, v) = (x, y) (DESIGN.md 2).
 */
#ifndef CATACAL_IMAGE_H
#define CATACAL_IMAGE_H

#include <stdint.h>

#include "common.h"

#ifdef __cplusplus
extern "C" {
#endif

/** Largest width or height any catacal image may have (readers reject larger ones). */
#define CATACAL_IMAGE_MAX_DIM 16384

/** Pixel formats. */
enum catacal_pixfmt {
	CATACAL_PIXFMT_GREY8 = 1,  /**< 1 byte per pixel */
	CATACAL_PIXFMT_GREY16 = 2, /**< 2 bytes per pixel, native-endian uint16_t */
	CATACAL_PIXFMT_RGB24 = 3,  /**< 3 bytes per pixel, R, G, B */
	CATACAL_PIXFMT_YUYV = 4,   /**< V4L2 YUYV 4:2:2: Y0 U Y1 V per 2 pixels; width even */
	CATACAL_PIXFMT_RGBX32 = 5  /**< 4 bytes per pixel, R, G, B, X (V4L2 RGBX32; RGBA alike:
	                                the remap carries the fourth byte as a channel) */
};

/** A view of pixels owned elsewhere. */
struct catacal_image {
	int width;                  /**< pixels, 1 .. CATACAL_IMAGE_MAX_DIM */
	int height;                 /**< pixels, 1 .. CATACAL_IMAGE_MAX_DIM */
	int stride;                 /**< bytes from one row start to the next, >= width * bpp */
	enum catacal_pixfmt format; /**< layout of each row */
	uint8_t *data;              /**< first byte of the top row */
};

/** Bytes per pixel of a format (YUYV: 2), or 0 for an unknown format. */
CATACAL_API int catacal_pixfmt_bytes(enum catacal_pixfmt format);

/** Short lower-case name ("grey8", "grey16", "rgb24", "yuyv"), or "unknown". */
CATACAL_API const char *catacal_pixfmt_name(enum catacal_pixfmt format);

/**
 * Make @p img a view of @p data. @p stride 0 means tightly packed.
 * @return CATACAL_OK, CATACAL_E_INVAL (NULL), CATACAL_E_IMAGE_FORMAT, CATACAL_E_IMAGE_SIZE
 *         or CATACAL_E_IMAGE (stride too small, odd YUYV width); @p img is untouched on
 *         failure.
 */
CATACAL_API int catacal_image_view(struct catacal_image *img, enum catacal_pixfmt format,
                                   int width, int height, int stride, void *data);

/** Validate a view (same codes as catacal_image_view()). */
CATACAL_API int catacal_image_check(const struct catacal_image *img);

/** Bytes spanned by a valid view: (height - 1) * stride + width * bpp. */
CATACAL_API size_t catacal_image_bytes(const struct catacal_image *img);

/**
 * Convert between views of the same size (core, no allocation). Supported: any of GREY8,
 * GREY16, RGB24, RGBX32, YUYV to GREY8 (RGB by the BT.601 luma weights 77/150/29 / 256, GREY16
 * scaled by @p maxval16 with rounding, YUYV from its Y samples); GREY8 to RGB24.
 * @param maxval16 full scale of GREY16 input (1..65535; ignored for other formats).
 * @return CATACAL_OK, CATACAL_E_IMAGE, CATACAL_E_IMAGE_SIZE (sizes differ) or
 *         CATACAL_E_UNSUPPORTED.
 */
CATACAL_API int catacal_image_convert(const struct catacal_image *src, unsigned maxval16,
                                      struct catacal_image *dst);

/* ---- host layer ---------------------------------------------------------------------- */

/**
 * Allocate a tightly packed image (host). Pixels are zeroed.
 * @return CATACAL_OK, CATACAL_E_IMAGE_FORMAT, CATACAL_E_IMAGE_SIZE or CATACAL_E_NOMEM.
 * The caller frees with catacal_image_free().
 */
CATACAL_API int catacal_image_alloc(struct catacal_image *img, enum catacal_pixfmt format,
                                    int width, int height);

/** Free an image made by catacal_image_alloc() or a reader; NULL and empty views are fine. */
CATACAL_API void catacal_image_free(struct catacal_image *img);

/** What a PNM reader should return. */
enum catacal_pnm_want {
	CATACAL_PNM_ANY = 0,   /**< P5/P2 8-bit: GREY8; P5/P2 16-bit: GREY16; P6: RGB24 */
	CATACAL_PNM_GREY8 = 1, /**< always GREY8 (16-bit scaled by maxval, colour to luma) */
	CATACAL_PNM_RGB24 = 2  /**< always RGB24 (gray replicated) */
};

/**
 * Decode a PGM (P5 binary, P2 plain; maxval 1..65535) or PPM (P6, maxval 1..255 or
 * 1..65535) held in memory. Samples with maxval other than 255 (or 65535 for GREY16
 * output) are rescaled to the output's full range with rounding. Header comments are
 * allowed. Rejects: a bad magic, garbage or missing header fields, width or height 0 or
 * above CATACAL_IMAGE_MAX_DIM, maxval 0 or above 65535, byte counts that overflow, data
 * shorter than announced, and plain samples that are not numbers or exceed maxval.
 * Trailing bytes after the raster are ignored (as netpbm does).
 * @param name shown in diagnostics (a file name), may be NULL.
 * @return CATACAL_OK or a negative code; on failure @p img is empty.
 */
CATACAL_API int catacal_pnm_decode(const void *buf, size_t len, enum catacal_pnm_want want,
                                   const char *name, struct catacal_image *img,
                                   struct catacal_diag *diag);

/**
 * Read a PGM/PPM file (see catacal_pnm_decode()). The file is streamed: the memory taken
 * is the image plus a 64 kB window and one row of staging, and a raster the file is too
 * short to hold is refused before the image is allocated. Any image file (PNG, JPEG too,
 * chosen by content, with a pixel limit): catacal_image_read() in catacal/imageio.h.
 * @return as catacal_pnm_decode(), plus CATACAL_E_NOENT (missing or forbidden) and
 *         CATACAL_E_IO (not a regular file, a read error).
 */
CATACAL_API int catacal_pnm_read(const char *path, enum catacal_pnm_want want,
                                 struct catacal_image *img, struct catacal_diag *diag);

/**
 * Write GREY8 (P5, maxval 255), GREY16 (P5, maxval 65535, big-endian as netpbm wants) or
 * RGB24 (P6) atomically: temp file in the same directory, fsync, rename. YUYV is refused
 * (CATACAL_E_UNSUPPORTED).
 */
CATACAL_API int catacal_pnm_write(const char *path, const struct catacal_image *img,
                                  struct catacal_diag *diag);

#ifdef __cplusplus
}
#endif

#endif /* CATACAL_IMAGE_H */
