/*
 * PGM / PPM: catacal_pnm_decode() of the bytes in memory for each output the callers ask
 * for; catacal_pnm_read() (streaming) of the same bytes as a file, catacal_image_decode()
 * and catacal_image_read() (by content, what the tools call) must agree with it.
 */
#include <string.h>

#include "catacal/image.h"
#include "catacal/imageio.h"
#include "fuzz.h"

static int same_image(const struct catacal_image *a, const struct catacal_image *b)
{
	return a->width == b->width && a->height == b->height && a->format == b->format &&
	       a->stride == b->stride &&
	       memcmp(a->data, b->data, catacal_image_bytes(a)) == 0;
}

int fuzz_pnm(const uint8_t *data, size_t size)
{
	static const enum catacal_pnm_want wants[] = {CATACAL_PNM_ANY, CATACAL_PNM_GREY8,
	                                              CATACAL_PNM_RGB24};
	struct catacal_image img[3], file;
	struct catacal_diag diag;
	const char *path;
	int rc[3], frc, k;

	for (k = 0; k < 3; k++) {
		rc[k] = catacal_pnm_decode(data, size, wants[k], "fuzz.pnm", &img[k], &diag);
		fuzz_check_rc("pnm decode", rc[k], &diag);
		if (rc[k] == CATACAL_OK && catacal_image_check(&img[k]) != CATACAL_OK)
			fuzz_fail("pnm", "decode returned an image that fails catacal_image_check()");
		if (rc[k] == CATACAL_OK &&
		    ((wants[k] == CATACAL_PNM_GREY8 && img[k].format != CATACAL_PIXFMT_GREY8) ||
		     (wants[k] == CATACAL_PNM_RGB24 && img[k].format != CATACAL_PIXFMT_RGB24)))
			fuzz_fail("pnm", "asked for format %d, got %d", (int)wants[k],
			          (int)img[k].format);
		if (rc[k] != rc[0])
			fuzz_fail("pnm", "the same bytes decode with code %d for one output, %d for "
			          "another", rc[0], rc[k]);
	}

	path = fuzz_file("in.pnm", data, size);
	frc = catacal_pnm_read(path, CATACAL_PNM_ANY, &file, &diag);
	fuzz_check_rc("pnm read", frc, &diag);
	if ((frc == CATACAL_OK) != (rc[0] == CATACAL_OK))
		fuzz_fail("pnm", "decode gives %d, reading the same bytes from a file gives %d",
		          rc[0], frc);
	if (frc == CATACAL_OK && !same_image(&file, &img[0]))
		fuzz_fail("pnm", "the file reader and the decoder give different images");
	catacal_image_free(&file);

	if (catacal_filetype_of_data(data, size) == CATACAL_FILETYPE_PNM) {
		frc = catacal_image_decode(data, size, CATACAL_WANT_ANY, 0, "fuzz.pnm", &file, &diag);
		fuzz_check_rc("image decode", frc, &diag);
		if (frc != rc[0] || (frc == CATACAL_OK && !same_image(&file, &img[0])))
			fuzz_fail("pnm", "catacal_image_decode() gives %d, the PNM decoder %d", frc,
			          rc[0]);
		catacal_image_free(&file);
		frc = catacal_image_read(path, CATACAL_WANT_ANY, 0, &file, &diag);
		fuzz_check_rc("image read", frc, &diag);
		if ((frc == CATACAL_OK) != (rc[0] == CATACAL_OK) ||
		    (frc == CATACAL_OK && !same_image(&file, &img[0])))
			fuzz_fail("pnm", "catacal_image_read() gives %d, the PNM decoder %d", frc,
			          rc[0]);
		catacal_image_free(&file);
	}

	for (k = 0; k < 3; k++)
		catacal_image_free(&img[k]);
	return 0;
}
