/*
 * Image files by content (reading) and by extension (writing): one entry point in front of
 * the PNM, PNG and JPEG codecs, and the size rule they share.
 */
#include <errno.h>
#include <stdio.h>
#include <string.h>
#include <sys/stat.h>

#include "catacal/imageio.h"
#include "host.h"
#include "imageio_int.h"

int catacal_imageio_check_size(const char *name, unsigned long width, unsigned long height,
                               size_t max_pixels, char *msg, size_t msgsize)
{
	size_t limit = max_pixels ? max_pixels : CATACAL_IMAGE_MAX_PIXELS;

	if (width < 1 || height < 1 || width > CATACAL_IMAGE_MAX_DIM ||
	    height > CATACAL_IMAGE_MAX_DIM) {
		snprintf(msg, msgsize, "%s: size %lux%lu: width and height must be 1 .. %d", name,
		         width, height, CATACAL_IMAGE_MAX_DIM);
		return CATACAL_E_IMAGE_SIZE;
	}
	/* both <= 16384: the product fits in 32 bits */
	if ((size_t)width * (size_t)height > limit) {
		snprintf(msg, msgsize, "%s: size %lux%lu: %zu pixels, more than the limit of %zu",
		         name, width, height, (size_t)width * (size_t)height, limit);
		return CATACAL_E_IMAGE_LIMIT;
	}
	return CATACAL_OK;
}

int catacal_imageio_open(const char *path, FILE **f, unsigned long long *size,
                         struct catacal_diag *diag)
{
	struct stat st;
	int err;

	*f = NULL;
	*size = 0;
	if (!path || !*path)
		return catacal_diag_set(diag, CATACAL_E_INVAL, "read: no file name");
	*f = fopen(path, "rb");
	if (!*f) {
		err = errno;
		return catacal_diag_set(diag, err == ENOENT || err == EACCES ? CATACAL_E_NOENT
		                                                             : CATACAL_E_IO,
		                        "%s: cannot open: %s", path, strerror(err));
	}
	if (fstat(fileno(*f), &st) != 0 || !S_ISREG(st.st_mode)) {
		fclose(*f);
		*f = NULL;
		return catacal_diag_set(diag, CATACAL_E_IO, "%s: not a regular file", path);
	}
	*size = (unsigned long long)st.st_size;
	return CATACAL_OK;
}
