/*
 * PNG and JPEG (include/catacal/imageio.h): each decoder on the bytes in memory for each
 * output the callers ask for, the reader that picks the decoder by content on the same
 * bytes, and the streaming file reader on them as a file; all must agree. A decoded PNG
 * survives a lossless round trip (encode, decode: the same pixels); a decoded JPEG can be
 * encoded again and decodes to an image of its size and format. PNG inputs run twice: as
 * stored, and with their chunk CRCs made right (most mutations stop at a CRC otherwise).
 */
#include <stdlib.h>
#include <string.h>

#include "catacal/image.h"
#include "catacal/imageio.h"
#include "fuzz.h"

/* Larger images are refused by the decoders (CATACAL_E_IMAGE_LIMIT): memory and time. */
#define FUZZ_MAX_PIXELS ((size_t)1 << 20)

typedef int (*decode_fn)(const void *buf, size_t len, enum catacal_image_want want,
                         size_t max_pixels, const char *name, struct catacal_image *img,
                         struct catacal_diag *diag);

static int same_image(const struct catacal_image *a, const struct catacal_image *b)
{
	return a->width == b->width && a->height == b->height && a->format == b->format &&
	       a->stride == b->stride &&
	       memcmp(a->data, b->data, catacal_image_bytes(a)) == 0;
}

/* Decode @p data every way; @p any receives the CATACAL_WANT_ANY image (or is empty). */
static int decode_all(const char *target, decode_fn decode, enum catacal_filetype type,
                      const uint8_t *data, size_t size, struct catacal_image *any)
{
	static const enum catacal_image_want wants[] = {CATACAL_WANT_ANY, CATACAL_WANT_GREY8,
	                                                CATACAL_WANT_RGB24};
	struct catacal_image img, other;
	struct catacal_diag diag;
	int rc[3], orc, k;

	for (k = 0; k < 3; k++) {
		rc[k] = decode(data, size, wants[k], FUZZ_MAX_PIXELS, "fuzz", &img, &diag);
		fuzz_check_rc(target, rc[k], &diag);
		if (rc[k] == CATACAL_OK && catacal_image_check(&img) != CATACAL_OK)
			fuzz_fail(target, "decoded an image that fails catacal_image_check()");
		if (rc[k] == CATACAL_OK && (size_t)img.width * (size_t)img.height > FUZZ_MAX_PIXELS)
			fuzz_fail(target, "decoded %dx%d, over the pixel limit", img.width,
			          img.height);
		if (rc[k] == CATACAL_OK &&
		    ((wants[k] == CATACAL_WANT_GREY8 && img.format != CATACAL_PIXFMT_GREY8) ||
		     (wants[k] == CATACAL_WANT_RGB24 && img.format != CATACAL_PIXFMT_RGB24)))
			fuzz_fail(target, "asked for format %d, got %d", (int)wants[k],
			          (int)img.format);
		if ((rc[k] == CATACAL_OK) != (rc[0] == CATACAL_OK))
			fuzz_fail(target, "the same bytes decode with code %d for one output, %d for "
			          "another", rc[0], rc[k]);
		if (k == 0)
			*any = img;
		else
			catacal_image_free(&img);
	}
	if (catacal_filetype_of_data(data, size) != type)
		return rc[0];
	/* chosen by content: the same decoder */
	orc = catacal_image_decode(data, size, CATACAL_WANT_ANY, FUZZ_MAX_PIXELS, "fuzz", &other,
	                           &diag);
	fuzz_check_rc(target, orc, &diag);
	if (orc != rc[0] || (orc == CATACAL_OK && !same_image(&other, any)))
		fuzz_fail(target, "catacal_image_decode() gives %d, the decoder %d", orc, rc[0]);
	catacal_image_free(&other);
	/* streamed from a file */
	orc = catacal_image_read(fuzz_file("in.img", data, size), CATACAL_WANT_ANY,
	                         FUZZ_MAX_PIXELS, &other, &diag);
	fuzz_check_rc(target, orc, &diag);
	if ((orc == CATACAL_OK) != (rc[0] == CATACAL_OK) ||
	    (orc == CATACAL_OK && !same_image(&other, any)))
		fuzz_fail(target, "catacal_image_read() of the bytes gives %d, the decoder %d", orc,
		          rc[0]);
	catacal_image_free(&other);
	return rc[0];
}

static void png_once(const uint8_t *data, size_t size)
{
	struct catacal_image img, back;
	struct catacal_diag diag;
	unsigned char *bytes = NULL;
	size_t len = 0;

	if (decode_all("png", catacal_png_decode, CATACAL_FILETYPE_PNG, data, size, &img))
		return;
	if (catacal_png_encode(&img, &bytes, &len, &diag) != CATACAL_OK)
		fuzz_fail("png", "a decoded image cannot be encoded: %s", diag.msg);
	if (catacal_png_decode(bytes, len, CATACAL_WANT_ANY, 0, "again", &back, &diag) !=
	        CATACAL_OK ||
	    !same_image(&img, &back))
		fuzz_fail("png", "the lossless round trip changes the image");
	free(bytes);
	catacal_image_free(&back);
	catacal_image_free(&img);
}

static uint32_t get_be32(const uint8_t *p)
{
	return (uint32_t)p[0] << 24 | (uint32_t)p[1] << 16 | (uint32_t)p[2] << 8 | p[3];
}

/*
 * The bytes as stored, then (if it differs) with the CRC of every whole chunk after the
 * signature made right, so that mutations reach the chunk and pixel checks behind it.
 */
int fuzz_png(const uint8_t *data, size_t size)
{
	uint8_t *fixed;
	size_t at = 8;
	int changed = 0;

	png_once(data, size);
	if (size < 8 + 12)
		return 0;
	fixed = malloc(size);
	if (!fixed)
		fuzz_fail("png", "out of memory");
	memcpy(fixed, data, size);
	while (at + 12 <= size) {
		uint32_t n = get_be32(fixed + at), crc;

		if (n > size - at - 12)
			break;
		crc = fuzz_crc32(fixed + at + 4, 4 + (size_t)n);
		if (get_be32(fixed + at + 8 + n) != crc) {
			fixed[at + 8 + n] = (uint8_t)(crc >> 24);
			fixed[at + 9 + n] = (uint8_t)(crc >> 16);
			fixed[at + 10 + n] = (uint8_t)(crc >> 8);
			fixed[at + 11 + n] = (uint8_t)crc;
			changed = 1;
		}
		at += 12 + (size_t)n;
	}
	if (changed)
		png_once(fixed, size);
	free(fixed);
	return 0;
}

int fuzz_jpeg(const uint8_t *data, size_t size)
{
	struct catacal_image img, back;
	struct catacal_diag diag;
	unsigned char *bytes = NULL;
	size_t len = 0;

	if (decode_all("jpeg", catacal_jpeg_decode, CATACAL_FILETYPE_JPEG, data, size, &img))
		return 0;
	if (catacal_jpeg_encode(&img, 90, CATACAL_JPEG_422, &bytes, &len, &diag) != CATACAL_OK)
		fuzz_fail("jpeg", "a decoded image cannot be encoded: %s", diag.msg);
	if (catacal_jpeg_decode(bytes, len, CATACAL_WANT_ANY, 0, "again", &back, &diag) !=
	        CATACAL_OK ||
	    back.width != img.width || back.height != img.height || back.format != img.format)
		fuzz_fail("jpeg", "a re-encoded image does not decode to its size and format");
	free(bytes);
	catacal_image_free(&back);
	catacal_image_free(&img);
	return 0;
}
