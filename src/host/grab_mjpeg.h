/*
 * Internal to the host layer (and its tests): the grabber's MJPEG decoding. Nothing here
 * is exported from the shared library.
 */
#ifndef CATACAL_GRAB_MJPEG_H
#define CATACAL_GRAB_MJPEG_H

#include <stddef.h>
#include <stdint.h>

struct v4lconvert_data;

/** Bytes catacal_grab_mjpeg_decode() needs in @p dst for a width x height frame. */
size_t catacal_grab_mjpeg_bytes(int width, int height);

/**
 * Decode one MJPEG frame into YUV 4:2:0 in @p dst (catacal_grab_mjpeg_bytes() long); its
 * first width x height bytes are the frame's luma, rows packed.
 * A frame is refused before decoding when it does not start with a JPEG start-of-image
 * marker or has no end-of-image marker (a frame cut short, which libjpeg would otherwise
 * pad with gray and call a success).
 * @return 0, or -1 with the reason in @p why.
 */
int catacal_grab_mjpeg_decode(struct v4lconvert_data *conv, int width, int height,
                              const uint8_t *src, size_t len, uint8_t *dst, size_t dstsize,
                              char *why, size_t whysize);

#endif /* CATACAL_GRAB_MJPEG_H */
