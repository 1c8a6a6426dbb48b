/*
 * Table files: catacal_lut_read() of the bytes as stored (target lut: most mutations
 * stop at the CRC) and of the bytes with their last four replaced by the right CRC-32
 * (target lut_crc: mutations reach the header, view and entry checks). A table the
 * reader accepts goes through every remap kernel this build and CPU have, in every
 * format pair and interpolation, which must give the same bytes as the C kernel.
 */
#include <stdlib.h>
#include <string.h>

#include "catacal/image.h"
#include "catacal/lut.h"
#include "fuzz.h"

/* Sources larger than this many pixels are read but not remapped (memory, time). */
#define REMAP_MAX_SOURCE_PIXELS (1u << 22)

struct source {
	int width, height;
	struct catacal_image grey, rgb, yuyv;
};

static void source_free(struct source *s)
{
	catacal_image_free(&s->grey);
	catacal_image_free(&s->rgb);
	catacal_image_free(&s->yuyv);
	s->width = s->height = 0;
}

/* Frames of the table's source size with every value different nearby (kept across runs). */
static const struct source *source_for(int width, int height)
{
	static struct source s;
	size_t i, n;

	if (s.width == width && s.height == height)
		return &s;
	source_free(&s);
	if (catacal_image_alloc(&s.grey, CATACAL_PIXFMT_GREY8, width, height) ||
	    catacal_image_alloc(&s.rgb, CATACAL_PIXFMT_RGB24, width, height) ||
	    ((width & 1) == 0 &&
	     catacal_image_alloc(&s.yuyv, CATACAL_PIXFMT_YUYV, width, height)))
		fuzz_fail("lut", "out of memory for a %dx%d source", width, height);
	n = (size_t)width * (size_t)height;
	for (i = 0; i < n; i++)
		s.grey.data[i] = (uint8_t)(i * 37u + i / (size_t)width * 11u);
	for (i = 0; i < 3 * n; i++)
		s.rgb.data[i] = (uint8_t)(i * 53u + i / (3u * (size_t)width) * 7u);
	if (s.yuyv.data)
		for (i = 0; i < 2 * n; i++)
			s.yuyv.data[i] = (uint8_t)(i * 29u + i / (2u * (size_t)width) * 5u);
	s.width = width;
	s.height = height;
	return &s;
}

/* Remap @p src with every kernel; all must match the C one. */
static void remap_all(const struct catacal_lut *lut, const struct catacal_image *src,
                      enum catacal_pixfmt out_fmt)
{
	static const enum catacal_simd variants[] = {CATACAL_SIMD_NONE, CATACAL_SIMD_AUTO,
	                                             CATACAL_SIMD_SSE2, CATACAL_SIMD_AVX2,
	                                             CATACAL_SIMD_NEON};
	struct catacal_image ref, out;
	struct catacal_remap_options o;
	enum catacal_simd best = catacal_simd_detect();
	int interp, k, rc, half = lut->height / 2;

	if (!src->data)
		return;
	if (catacal_image_alloc(&ref, out_fmt, lut->width, lut->height) ||
	    catacal_image_alloc(&out, out_fmt, lut->width, lut->height))
		fuzz_fail("lut", "out of memory for a %dx%d output", lut->width, lut->height);
	for (interp = 0; interp < 2; interp++) {
		catacal_remap_options_default(&o);
		o.interp = interp ? CATACAL_INTERP_BILINEAR : CATACAL_INTERP_NEAREST;
		o.fill[0] = 17;
		o.fill[1] = 34;
		o.fill[2] = 51;
		rc = catacal_remap(lut, src, &ref, &o);
		if (rc != CATACAL_OK)
			fuzz_fail("lut", "remap %s -> %s of an accepted table: %s",
			          catacal_pixfmt_name(src->format), catacal_pixfmt_name(out_fmt),
			          catacal_strerror(rc));
		for (k = 1; k < (int)(sizeof variants / sizeof variants[0]); k++) {
			if (!catacal_simd_compiled(variants[k]) ||
			    (variants[k] == CATACAL_SIMD_AVX2 && best != CATACAL_SIMD_AVX2))
				continue;
			o.simd = variants[k];
			memset(out.data, 0xa5, catacal_image_bytes(&out));
			/* in two slices, as the daemon's threads do */
			rc = catacal_remap_rows(lut, src, &out, 0, half, &o);
			if (rc == CATACAL_OK)
				rc = catacal_remap_rows(lut, src, &out, half, lut->height, &o);
			if (rc != CATACAL_OK)
				fuzz_fail("lut", "remap with %s: %s", catacal_simd_name(variants[k]),
				          catacal_strerror(rc));
			if (memcmp(out.data, ref.data, catacal_image_bytes(&ref)) != 0)
				fuzz_fail("lut", "%s %s -> %s differs from the C kernel (%s)",
				          catacal_simd_name(variants[k]),
				          catacal_pixfmt_name(src->format), catacal_pixfmt_name(out_fmt),
				          interp ? "bilinear" : "nearest");
		}
		o.simd = CATACAL_SIMD_NONE;
	}
	catacal_image_free(&ref);
	catacal_image_free(&out);
}

static int read_table(const uint8_t *data, size_t size)
{
	struct catacal_lut lut;
	struct catacal_diag diag;
	const struct source *s;
	size_t bad = 0, i, n;
	double px[2];
	int rc;

	rc = catacal_lut_read(fuzz_file("in.lut", data, size), NULL, &lut, &diag);
	fuzz_check_rc("lut read", rc, &diag);
	if (rc != CATACAL_OK) {
		if (lut.entries || lut.width || lut.height)
			fuzz_fail("lut", "a failed read left a table behind");
		return 0;
	}
	if (catacal_lut_check(&lut, &bad) != CATACAL_OK)
		fuzz_fail("lut", "accepted a table that fails catacal_lut_check() at entry %zu", bad);
	n = (size_t)lut.width * (size_t)lut.height;
	for (i = 0; i < n; i++)
		if (catacal_lut_decode(&lut, lut.entries[i], px) &&
		    !(px[0] >= 0 && px[1] >= 0 && px[0] <= lut.source.width - 1 &&
		      px[1] <= lut.source.height - 1))
			fuzz_fail("lut", "entry %zu decodes to (%g, %g), outside the %dx%d source", i,
			          px[0], px[1], lut.source.width, lut.source.height);
	if ((size_t)lut.source.width * (size_t)lut.source.height <= REMAP_MAX_SOURCE_PIXELS) {
		s = source_for(lut.source.width, lut.source.height);
		remap_all(&lut, &s->grey, CATACAL_PIXFMT_GREY8);
		remap_all(&lut, &s->rgb, CATACAL_PIXFMT_RGB24);
		remap_all(&lut, &s->yuyv, CATACAL_PIXFMT_GREY8);
		remap_all(&lut, &s->yuyv, CATACAL_PIXFMT_RGB24);
	}
	catacal_lut_free(&lut);
	return 0;
}

int fuzz_lut(const uint8_t *data, size_t size)
{
	return read_table(data, size);
}

int fuzz_lut_crc(const uint8_t *data, size_t size)
{
	uint8_t *copy;
	uint32_t crc;

	if (size < 4)
		return read_table(data, size);
	copy = malloc(size);
	if (!copy)
		fuzz_fail("lut_crc", "out of memory");
	memcpy(copy, data, size);
	crc = fuzz_crc32(copy, size - 4);
	copy[size - 4] = (uint8_t)crc;
	copy[size - 3] = (uint8_t)(crc >> 8);
	copy[size - 2] = (uint8_t)(crc >> 16);
	copy[size - 1] = (uint8_t)(crc >> 24);
	read_table(copy, size);
	free(copy);
	return 0;
}
