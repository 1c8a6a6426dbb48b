/*
 * Internal to the host layer (and its tests): the grabber's MJPEG decoding. Nothing here
 * is exported from the shared library.
 */
#ifndef CATACAL_GRAB_MJPEG_H
#define CATACAL_GRAB_MJPEG_H

#include <stddef.h>
#include <stdint.h>

/** Bytes catacal__grab_mjpeg_decode() needs in @p dst for a width x height frame. */
size_t catacal__grab_mjpeg_bytes(int width, int height);

/**
 * Decode one MJPEG frame's luma (its Y channel) into @p dst, width x height bytes, rows
 * packed, with the library's JPEG reader (catacal_jpeg_decode()'s rules: a stream cut short
 * or corrupt is refused, not padded). The frame must have the stream's size. A frame that
 * does not start with a start-of-image marker or has no end-of-image marker is refused
 * before decoding; bytes after the end-of-image marker (camera padding) are ignored.
 * @return 0, or -1 with the reason in @p why.
 */
int catacal__grab_mjpeg_decode(int width, int height, const uint8_t *src, size_t len,
                              uint8_t *dst, size_t dstsize, char *why, size_t whysize);

#endif /* CATACAL_GRAB_MJPEG_H */
