/**
 * @file catacal/average.h
 * @brief Frame averaging in a 16-bit accumulator (core: no allocation, no I/O).
 *
 * Thread safety: reentrant; the caller owns the accumulator. catacal/grab.h includes this
 * header: the grabber averages frames with these two calls (catacal_grab_average()).
 */
#ifndef CATACAL_AVERAGE_H
#define CATACAL_AVERAGE_H

#include "common.h"
#include "image.h"

#ifdef __cplusplus
extern "C" {
#endif

/**
 * Most frames one 16-bit accumulator can sum: 257 x 255 = 65535. Averaging M frames
 * divides independent noise by sqrt(M); beyond about 16 the gain is small on a real
 * camera (fixed-pattern noise does not average out).
 */
#define CATACAL_GRAB_MAX_AVERAGE 257

/**
 * Add the luma of @p frame to the GREY16 accumulator @p acc of the same size: GREY8 as
 * is, the Y samples of YUYV, RGB24 by the BT.601 weights of catacal_image_convert().
 * Start from a zeroed accumulator; after n calls each sample holds the sum of n values.
 * @return CATACAL_OK; CATACAL_E_INVAL (NULL), CATACAL_E_IMAGE (a bad view),
 *         CATACAL_E_IMAGE_FORMAT (acc not GREY16, frame not GREY8/YUYV/RGB24),
 *         CATACAL_E_IMAGE_SIZE (sizes differ) or CATACAL_E_OVERFLOW (a sum would pass
 *         65535: more than CATACAL_GRAB_MAX_AVERAGE frames; @p acc is then left as it
 *         was before the call).
 */
CATACAL_API int catacal_grab_accumulate(struct catacal_image *acc,
                                        const struct catacal_image *frame);

/**
 * Turn an accumulator of @p count frames into their mean, rounded to the nearest gray
 * level with halves to even (an exact half, possible when count is even, goes to the even
 * level): unbiased, where rounding halves up would brighten the image by 1 / (2 count)
 * of a level on average.
 * @param count 1 .. CATACAL_GRAB_MAX_AVERAGE.
 * @param out GREY8 view of the accumulator's size.
 * @return CATACAL_OK, CATACAL_E_INVAL (NULL, count out of range), CATACAL_E_IMAGE,
 *         CATACAL_E_IMAGE_FORMAT, CATACAL_E_IMAGE_SIZE or CATACAL_E_RANGE (a sum above
 *         count x 255: the accumulator did not come from @p count frames).
 */
CATACAL_API int catacal_grab_mean(const struct catacal_image *acc, int count,
                                  struct catacal_image *out);

#ifdef __cplusplus
}
#endif

#endif /* CATACAL_AVERAGE_H */
