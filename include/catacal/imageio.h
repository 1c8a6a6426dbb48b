/**
 * @file catacal/imageio.h
 * @brief Image files as people have them: JPEG, PNG, PGM/PPM (host).
 *
 * Every decoder here works on bytes held in memory, checks the size an image announces
 * against CATACAL_IMAGE_MAX_DIM and against the caller's pixel limit before it allocates
 * anything, and refuses truncated or corrupt data (it never pads a damaged image and calls
 * it a success). Decoded images are tightly packed and owned by the caller, who frees them
 * with catacal_image_free().
 *
 * Colour to gray is always the one luma of the library, catacal_image_convert() (BT.601
 * weights 77/150/29 / 256), with one exception stated at catacal_jpeg_decode(): a YCbCr
 * JPEG read as gray gives its own Y channel, the luma its encoder computed with the same
 * BT.601 weights.
 *
 * Thread safety: every function here may be called from several threads at once on
 * different images; none keeps state between calls.
 */
#ifndef CATACAL_IMAGEIO_H
#define CATACAL_IMAGEIO_H

#include <stddef.h>

#include "common.h"
#include "image.h"

#ifdef __cplusplus
extern "C" {
#endif

/**
 * Default pixel limit of the readers (max_pixels = 0): CATACAL_IMAGE_MAX_DIM squared,
 * 268 Mpx, which is 256 MiB as GREY8 and 768 MiB as RGB24.
 */
#define CATACAL_IMAGE_MAX_PIXELS ((size_t)CATACAL_IMAGE_MAX_DIM * CATACAL_IMAGE_MAX_DIM)

/** What an image reader returns (the values equal those of enum catacal_pnm_want). */
enum catacal_image_want {
	CATACAL_WANT_ANY = 0,   /**< GREY8, GREY16 (16-bit gray PNG/PGM) or RGB24 as stored */
	CATACAL_WANT_GREY8 = 1, /**< always GREY8: colour to luma, 16 bits scaled with rounding */
	CATACAL_WANT_RGB24 = 2  /**< always RGB24: gray replicated, 16 bits scaled */
};

/** Chroma subsampling of a colour JPEG. */
enum catacal_jpeg_chroma {
	CATACAL_JPEG_420 = 0, /**< chroma halved both ways (libjpeg's default, most cameras) */
	CATACAL_JPEG_422 = 1, /**< chroma halved horizontally (most MJPEG webcams) */
	CATACAL_JPEG_444 = 2  /**< full-resolution chroma */
};

/**
 * Encode a GREY8 (one-component JPEG) or RGB24 (YCbCr JPEG, @p chroma subsampling) image
 * into a baseline JFIF JPEG in memory, with libjpeg-turbo's standard quantisation tables
 * scaled to @p quality. Deterministic: the same image and settings give the same bytes.
 * @param quality 1 (worst) .. 100 (best), as in libjpeg / cjpeg -quality.
 * @param chroma  ignored for GREY8.
 * @param[out] out the JPEG bytes, malloc'd; the caller frees them with free(). NULL on
 *                 failure.
 * @param[out] len their number.
 * @return CATACAL_OK, CATACAL_E_INVAL (NULL, quality or chroma out of range),
 *         CATACAL_E_IMAGE (a bad view), CATACAL_E_IMAGE_FORMAT (not GREY8 or RGB24),
 *         CATACAL_E_NOMEM or CATACAL_E_UNSUPPORTED (libjpeg refused), with @p diag filled.
 */
CATACAL_API int catacal_jpeg_encode(const struct catacal_image *img, int quality,
                                    enum catacal_jpeg_chroma chroma, unsigned char **out,
                                    size_t *len, struct catacal_diag *diag);

/**
 * Decode a JPEG (baseline or progressive; gray, YCbCr or RGB; any subsampling) held in
 * memory. @p want CATACAL_WANT_ANY gives GREY8 for a one-component JPEG and RGB24
 * otherwise. GREY8 from a YCbCr JPEG is its decoded Y channel; from an RGB-coded JPEG it
 * is catacal_image_convert()'s luma of the decoded colour. CMYK/YCCK JPEGs are refused.
 * The size in the frame header is checked against CATACAL_IMAGE_MAX_DIM and @p max_pixels
 * before any pixel memory is allocated, and libjpeg's own working memory is bounded by the
 * same limit. Data that libjpeg would decode with a warning (a stream cut short, which it
 * pads with gray; a corrupt entropy-coded segment) is refused. Trailing bytes after the
 * end-of-image marker are ignored.
 * @param max_pixels largest width x height accepted; 0 means CATACAL_IMAGE_MAX_PIXELS.
 * @param name shown in diagnostics (a file name), may be NULL.
 * @return CATACAL_OK, CATACAL_E_INVAL, CATACAL_E_TRUNCATED (the data end early),
 *         CATACAL_E_CORRUPT (not a JPEG, or damaged), CATACAL_E_IMAGE_SIZE (0 or beyond
 *         CATACAL_IMAGE_MAX_DIM), CATACAL_E_IMAGE_LIMIT (more than @p max_pixels),
 *         CATACAL_E_UNSUPPORTED (CMYK, YCCK, or a JPEG feature libjpeg lacks) or
 *         CATACAL_E_NOMEM; on failure @p img is empty and @p diag says why.
 */
CATACAL_API int catacal_jpeg_decode(const void *buf, size_t len, enum catacal_image_want want,
                                    size_t max_pixels, const char *name,
                                    struct catacal_image *img, struct catacal_diag *diag);

#ifdef __cplusplus
}
#endif

#endif /* CATACAL_IMAGEIO_H */
