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
#include <stdio.h>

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
 * end-of-image marker are ignored, and so is an EXIF orientation tag: the pixels come in
 * the sensor's order, the frame a calibration is about (a viewer's rotation would move
 * every pixel coordinate).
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

/**
 * Encode a GREY8 (8-bit gray), GREY16 (16-bit gray) or RGB24 (8-bit RGB) image as a
 * non-interlaced PNG in memory (zlib's default level, libpng's adaptive filters).
 * @param[out] out the PNG bytes, malloc'd; the caller frees them with free(). NULL on
 *                 failure.
 * @return CATACAL_OK, CATACAL_E_INVAL, CATACAL_E_IMAGE, CATACAL_E_IMAGE_FORMAT (YUYV),
 *         CATACAL_E_NOMEM or CATACAL_E_UNSUPPORTED (libpng refused), with @p diag filled.
 */
CATACAL_API int catacal_png_encode(const struct catacal_image *img, unsigned char **out,
                                   size_t *len, struct catacal_diag *diag);

/**
 * Decode a PNG held in memory: gray, gray + alpha, RGB, RGBA or palette, 1 to 16 bits,
 * interlaced or not. Alpha is dropped (the colour is taken as stored, not composited);
 * gamma, sRGB and ICC chunks are ignored. @p want CATACAL_WANT_ANY gives GREY8 for 1 .. 8
 * bit gray, GREY16 for 16-bit gray (the samples as stored) and RGB24 for colour and
 * palette images. 16-bit samples become 8-bit ones by v8 = (v16 * 255 + 32767) / 65535
 * (rounded, as the PGM reader does); colour becomes gray by catacal_image_convert().
 * Staging is one row, except for an interlaced PNG, which needs a copy of the whole image
 * as libpng delivers it. Before the image is allocated, the header's size is checked
 * against CATACAL_IMAGE_MAX_DIM and @p max_pixels, and against what the data can hold
 * (deflate packs at most 1032:1), so a small file claiming a huge image is refused.
 * @param max_pixels largest width x height accepted; 0 means CATACAL_IMAGE_MAX_PIXELS.
 * @param name shown in diagnostics, may be NULL.
 * @return CATACAL_OK, CATACAL_E_INVAL, CATACAL_E_TRUNCATED, CATACAL_E_CORRUPT (not a
 *         PNG, a bad CRC, damaged compressed data), CATACAL_E_IMAGE_SIZE,
 *         CATACAL_E_IMAGE_LIMIT, CATACAL_E_UNSUPPORTED or CATACAL_E_NOMEM; on failure
 *         @p img is empty and @p diag says why.
 */
CATACAL_API int catacal_png_decode(const void *buf, size_t len, enum catacal_image_want want,
                                   size_t max_pixels, const char *name,
                                   struct catacal_image *img, struct catacal_diag *diag);

/** Image file types. */
enum catacal_filetype {
	CATACAL_FILETYPE_UNKNOWN = 0,
	CATACAL_FILETYPE_PNM = 1,  /**< PGM or PPM (P2, P3, P5, P6) */
	CATACAL_FILETYPE_PNG = 2,
	CATACAL_FILETYPE_JPEG = 3
};

/** Short name ("pnm", "png", "jpeg") or "unknown". */
CATACAL_API const char *catacal_filetype_name(enum catacal_filetype type);

/**
 * The type of image data by its first bytes: the PNG signature, a JPEG start-of-image
 * marker followed by a marker, or 'P' and one of 2, 3, 5, 6. Fewer than 2 bytes (8 for
 * PNG) is CATACAL_FILETYPE_UNKNOWN.
 */
CATACAL_API enum catacal_filetype catacal_filetype_of_data(const void *buf, size_t len);

/**
 * The type an output file name asks for, by its extension, ignoring case: .png; .jpg,
 * .jpeg; .pgm, .ppm, .pnm. Anything else (no extension included) is
 * CATACAL_FILETYPE_UNKNOWN.
 */
CATACAL_API enum catacal_filetype catacal_filetype_of_name(const char *path);

/**
 * Decode image data held in memory, its type chosen by content
 * (catacal_filetype_of_data()), with catacal_pnm_decode(), catacal_png_decode() or
 * catacal_jpeg_decode(); see those for the outputs, @p want and the limits.
 * @return as those, or CATACAL_E_IMAGE_FILETYPE when the data are none of the three.
 */
CATACAL_API int catacal_image_decode(const void *buf, size_t len, enum catacal_image_want want,
                                     size_t max_pixels, const char *name,
                                     struct catacal_image *img, struct catacal_diag *diag);

/**
 * Read a PNG, JPEG or PGM/PPM file, its type chosen by content (the extension does not
 * matter). The file is streamed through the decoder: the memory taken is the image plus
 * about one row of staging (an interlaced PNG: plus one copy of the image).
 * @param max_pixels largest width x height accepted; 0 means CATACAL_IMAGE_MAX_PIXELS.
 *                   A larger image is refused with CATACAL_E_IMAGE_LIMIT before its
 *                   pixels are allocated.
 * @return CATACAL_OK, CATACAL_E_NOENT (missing or forbidden), CATACAL_E_IO (not a
 *         regular file, a read error), CATACAL_E_IMAGE_FILETYPE, or a decoder's code.
 */
CATACAL_API int catacal_image_read(const char *path, enum catacal_image_want want,
                                   size_t max_pixels, struct catacal_image *img,
                                   struct catacal_diag *diag);

/**
 * catacal_image_read() from an open stream, positioned at the image's first byte, which
 * may be a pipe (`catacal-grab -o - | catacal-calib -`): a seekable regular file is
 * streamed as catacal_image_read() does; anything else is read to its end first (at most
 * 6 bytes per pixel of @p max_pixels plus 1 MiB, else CATACAL_E_IMAGE_LIMIT) and decoded
 * from memory. The stream is not closed; on success it is left after the image's data
 * (a regular file) or at its end.
 * @param name shown in diagnostics ("stdin"), may be NULL.
 * @return as catacal_image_read().
 */
CATACAL_API int catacal_image_read_stream(FILE *f, const char *name,
                                          enum catacal_image_want want, size_t max_pixels,
                                          struct catacal_image *img,
                                          struct catacal_diag *diag);

/** JPEG quality catacal_image_write() and catacal_image_encode() use for @p quality 0. */
#define CATACAL_JPEG_QUALITY_DEFAULT 90

/**
 * Encode an image in memory as @p type: PNM (catacal_pnm_write()'s bytes: P5 for GREY8 and
 * GREY16, P6 for RGB24), PNG (catacal_png_encode()) or JPEG (catacal_jpeg_encode() with
 * 4:2:0 chroma; GREY8 or RGB24 only).
 * @param quality JPEG quality 1 .. 100, 0 for CATACAL_JPEG_QUALITY_DEFAULT; ignored for
 *                the lossless types.
 * @param[out] out malloc'd bytes, the caller frees them with free().
 * @return CATACAL_OK, CATACAL_E_IMAGE_FILETYPE (an unknown type), or an encoder's code.
 */
CATACAL_API int catacal_image_encode(const struct catacal_image *img,
                                     enum catacal_filetype type, int quality,
                                     unsigned char **out, size_t *len,
                                     struct catacal_diag *diag);

/**
 * Write an image atomically (catacal_file_write_atomic()) in the format the file name's
 * extension asks for (catacal_filetype_of_name()); see catacal_image_encode().
 * @return CATACAL_OK; CATACAL_E_IMAGE_FILETYPE for a name without a known extension
 *         (nothing is written); CATACAL_E_IMAGE_FORMAT for pixels the format cannot hold
 *         (GREY16 as JPEG, YUYV); an encoder's or the writer's code.
 */
CATACAL_API int catacal_image_write(const char *path, const struct catacal_image *img,
                                    int quality, struct catacal_diag *diag);

#ifdef __cplusplus
}
#endif

#endif /* CATACAL_IMAGEIO_H */
