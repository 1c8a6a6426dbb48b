/*
 * Internal to the host layer: what the image readers (pnm.c, png.c, jpeg.c, imageio.c)
 * share. Nothing here is exported from the shared library.
 */
#ifndef CATACAL_IMAGEIO_INT_H
#define CATACAL_IMAGEIO_INT_H

#include <stddef.h>
#include <stdio.h>

#include "catacal/imageio.h"

/**
 * The one size rule of every reader, applied before anything is allocated: width and
 * height 1 .. CATACAL_IMAGE_MAX_DIM (else CATACAL_E_IMAGE_SIZE) and width x height at most
 * @p max_pixels, 0 meaning CATACAL_IMAGE_MAX_PIXELS (else CATACAL_E_IMAGE_LIMIT). On
 * failure the sentence, naming @p name and the size, is written to @p msg.
 */
int catacal__imageio_check_size(const char *name, unsigned long width, unsigned long height,
                               size_t max_pixels, char *msg, size_t msgsize);

/** Rescale a sample 0..@p maxval to 0..@p full, rounding half up (maxval >= 1). */
static inline unsigned catacal__imageio_scale(unsigned v, unsigned maxval, unsigned full)
{
	return (unsigned)(((unsigned long)v * full + maxval / 2u) / maxval);
}

/**
 * Open @p path for reading as the whole-file reader does (catacal_file_read_all()): a
 * missing or forbidden file is CATACAL_E_NOENT, anything but a regular file CATACAL_E_IO.
 * @param[out] size the file's size in bytes.
 */
int catacal__imageio_open(const char *path, FILE **f, unsigned long long *size,
                         struct catacal_diag *diag);

/**
 * Decode a PGM/PPM streamed from @p f (positioned at its first byte), with one row of
 * staging. @p size is the bytes from there to the end if @p size_known, which lets a
 * raster the file cannot hold be refused before the image is allocated.
 */
int catacal__pnm_read_stream(FILE *f, unsigned long long size, int size_known,
                            const char *name, enum catacal_image_want want, size_t max_pixels,
                            struct catacal_image *img, struct catacal_diag *diag);

/** catacal_pnm_decode() with a pixel limit (0: CATACAL_IMAGE_MAX_PIXELS). */
int catacal__pnm_decode_limit(const void *buf, size_t len, enum catacal_image_want want,
                             size_t max_pixels, const char *name, struct catacal_image *img,
                             struct catacal_diag *diag);

/** The same for a PNG (png.c) and a JPEG (jpeg.c; the size is not needed). */
int catacal__png_read_stream(FILE *f, unsigned long long size, int size_known, const char *name,
                            enum catacal_image_want want, size_t max_pixels,
                            struct catacal_image *img, struct catacal_diag *diag);
int catacal__jpeg_read_stream(FILE *f, const char *name, enum catacal_image_want want,
                             size_t max_pixels, struct catacal_image *img,
                             struct catacal_diag *diag);

/**
 * catacal_jpeg_decode() into the caller's GREY8 or RGB24 view @p dst, whose size the JPEG
 * must have (else CATACAL_E_IMAGE_SIZE): the grabber's MJPEG frames, without an
 * allocation per frame. On failure @p dst holds a partial frame.
 */
int catacal__jpeg_decode_into(const void *buf, size_t len, struct catacal_image *dst,
                             const char *name, struct catacal_diag *diag);

/** The bytes catacal_pnm_write() writes (malloc'd), for catacal_image_encode(). */
int catacal__pnm_encode(const char *name, const struct catacal_image *img, unsigned char **out,
                       size_t *len, struct catacal_diag *diag);

#endif /* CATACAL_IMAGEIO_INT_H */
