/*
 * Internal to the host layer: what the image readers (pnm.c, png.c, jpeg.c, imageio.c)
 * share. Nothing here is exported from the shared library.
 */
#ifndef CATACAL_IMAGEIO_INT_H
#define CATACAL_IMAGEIO_INT_H

#include <stddef.h>

/**
 * The one size rule of every reader, applied before anything is allocated: width and
 * height 1 .. CATACAL_IMAGE_MAX_DIM (else CATACAL_E_IMAGE_SIZE) and width x height at most
 * @p max_pixels, 0 meaning CATACAL_IMAGE_MAX_PIXELS (else CATACAL_E_IMAGE_LIMIT). On
 * failure the sentence, naming @p name and the size, is written to @p msg.
 */
int catacal_imageio_check_size(const char *name, unsigned long width, unsigned long height,
                               size_t max_pixels, char *msg, size_t msgsize);

/** Rescale a sample 0..@p maxval to 0..@p full, rounding half up (maxval >= 1). */
static inline unsigned catacal_imageio_scale(unsigned v, unsigned maxval, unsigned full)
{
	return (unsigned)(((unsigned long)v * full + maxval / 2u) / maxval);
}

#endif /* CATACAL_IMAGEIO_INT_H */
