/*
 * Image files as people have them: JPEG (libjpeg-turbo) and PNG (libpng) in memory, round
 * trips (PNG exact, JPEG with a measured error), every PNG colour type and depth, damaged
 * or oversized streams refused with their own code, files chosen by content when read and
 * by extension when written, the streaming PNM reader's memory.
 */
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include <png.h>

#include "catacal.h"
#include "eval.h"
#include "testutil.h"

/* How far detected points move between a PGM and its JPEG at quality 75, px (see
 * t_detect_png_jpeg). */
#define JPEG75_MOVE_RMS 0.03
#define JPEG75_MOVE_MAX 0.08

/* A smooth test card: gradients and a soft disc, the kind of content JPEG keeps well. */
static void fill_smooth(struct catacal_image *img)
{
	int x, y, c, b = catacal_pixfmt_bytes(img->format);

	for (y = 0; y < img->height; y++)
		for (x = 0; x < img->width; x++) {
			double r = hypot(x - img->width / 2.0, y - img->height / 2.0);
			double disc = 80.0 / (1.0 + exp((r - img->height / 4.0) / 3.0));

			for (c = 0; c < b; c++) {
				double v = 40.0 + 120.0 * x / img->width + 50.0 * c * y / img->height + disc;

				img->data[(size_t)y * (size_t)img->stride + (size_t)(x * b + c)] =
					(uint8_t)(v > 255.0 ? 255.0 : v);
			}
		}
}

/* Largest and RMS difference of two same-format images. */
static void image_diff(const struct catacal_image *a, const struct catacal_image *b, int *max,
                       double *rms)
{
	int x, y, n = a->width * catacal_pixfmt_bytes(a->format);
	double s = 0.0;

	*max = 0;
	for (y = 0; y < a->height; y++)
		for (x = 0; x < n; x++) {
			int d = abs((int)a->data[(size_t)y * (size_t)a->stride + (size_t)x] -
			            (int)b->data[(size_t)y * (size_t)b->stride + (size_t)x]);

			*max = d > *max ? d : *max;
			s += (double)d * d;
		}
	*rms = sqrt(s / ((double)n * a->height));
}

/* Offset of the baseline SOF0 marker's segment in a JPEG, or 0. */
static size_t find_sof0(const unsigned char *j, size_t len)
{
	size_t i;

	for (i = 2; i + 9 < len; i++)
		if (j[i] == 0xff && j[i + 1] == 0xc0)
			return i;
	return 0;
}

START_TEST(t_jpeg_round_trip)
{
	/* Error bound: at quality 90 this card came back with 0.40 levels RMS (gray) and 0.81 ..
	 * 0.83 (colour, every subsampling: chroma halving costs little on smooth colour), at
	 * most 3 levels anywhere; the bounds leave a factor of about 1.5. */
	static const struct {
		enum catacal_pixfmt fmt;
		enum catacal_jpeg_chroma chroma;
		int hv; /* the luma component's sampling factors in SOF0, as 0xHV */
		double rms_max;
	} cases[] = {
		{CATACAL_PIXFMT_GREY8, CATACAL_JPEG_420, 0x11, 0.6},
		{CATACAL_PIXFMT_RGB24, CATACAL_JPEG_420, 0x22, 1.25},
		{CATACAL_PIXFMT_RGB24, CATACAL_JPEG_422, 0x21, 1.25},
		{CATACAL_PIXFMT_RGB24, CATACAL_JPEG_444, 0x11, 1.25},
	};
	size_t i;

	for (i = 0; i < sizeof cases / sizeof cases[0]; i++) {
		struct catacal_image a, b;
		struct catacal_diag d;
		unsigned char *j = NULL, *j2 = NULL;
		size_t len, len2, sof;
		double rms;
		int max;

		ck_assert_int_eq(catacal_image_alloc(&a, cases[i].fmt, 161, 97), CATACAL_OK);
		fill_smooth(&a);
		ck_assert_int_eq(catacal_jpeg_encode(&a, 90, cases[i].chroma, &j, &len, &d),
		                 CATACAL_OK);
		ck_assert_ptr_nonnull(j);
		ck_assert_uint_gt(len, 200);
		/* deterministic */
		ck_assert_int_eq(catacal_jpeg_encode(&a, 90, cases[i].chroma, &j2, &len2, &d),
		                 CATACAL_OK);
		ck_assert_uint_eq(len, len2);
		ck_assert_mem_eq(j, j2, len);
		/* the frame header: size, components, the sampling asked for */
		sof = find_sof0(j, len);
		ck_assert_uint_gt(sof, 0);
		ck_assert_int_eq(j[sof + 5] << 8 | j[sof + 6], 97);
		ck_assert_int_eq(j[sof + 7] << 8 | j[sof + 8], 161);
		ck_assert_int_eq(j[sof + 9], cases[i].fmt == CATACAL_PIXFMT_GREY8 ? 1 : 3);
		ck_assert_int_eq(j[sof + 11], cases[i].hv);

		ck_assert_int_eq(catacal_jpeg_decode(j, len, CATACAL_WANT_ANY, 0, "rt", &b, &d),
		                 CATACAL_OK);
		ck_assert_int_eq(b.format, cases[i].fmt);
		ck_assert_int_eq(b.width, 161);
		ck_assert_int_eq(b.height, 97);
		image_diff(&a, &b, &max, &rms);
		printf("jpeg q90 %s chroma %d: %zu bytes, RMS %.2f, largest %d levels\n",
		       catacal_pixfmt_name(cases[i].fmt), (int)cases[i].chroma, len, rms, max);
		ck_assert_double_le(rms, cases[i].rms_max);
		ck_assert_int_le(max, 5);
		catacal_image_free(&b);
		free(j);
		free(j2);
		catacal_image_free(&a);
	}
}
END_TEST

START_TEST(t_jpeg_quality)
{
	/* lower quality: fewer bytes and a larger error, monotonically on this card */
	static const int q[] = {50, 75, 95};
	struct catacal_image a, b;
	struct catacal_diag d;
	double prev_rms = 1e9;
	size_t prev_len = 0, i;

	ck_assert_int_eq(catacal_image_alloc(&a, CATACAL_PIXFMT_GREY8, 128, 96), CATACAL_OK);
	fill_smooth(&a);
	for (i = 0; i < 3; i++) {
		unsigned char *j;
		size_t len;
		double rms;
		int max;

		ck_assert_int_eq(catacal_jpeg_encode(&a, q[i], CATACAL_JPEG_420, &j, &len, &d),
		                 CATACAL_OK);
		ck_assert_int_eq(catacal_jpeg_decode(j, len, CATACAL_WANT_GREY8, 0, NULL, &b, &d),
		                 CATACAL_OK);
		image_diff(&a, &b, &max, &rms);
		printf("jpeg gray q%d: %zu bytes, RMS %.2f\n", q[i], len, rms);
		ck_assert_uint_gt(len, prev_len);
		ck_assert_double_lt(rms, prev_rms);
		prev_len = len;
		prev_rms = rms;
		catacal_image_free(&b);
		free(j);
	}
	catacal_image_free(&a);
}
END_TEST

START_TEST(t_jpeg_want)
{
	/* a colour JPEG read as gray is its Y channel: close to the library's luma of its
	 * colour decoding (chroma upsampling and rounding apart); a gray one read as RGB24
	 * repeats each sample three times */
	struct catacal_image a, rgb, grey, luma, g3;
	struct catacal_diag d;
	unsigned char *j;
	size_t len;
	double rms;
	int max, x, y;

	ck_assert_int_eq(catacal_image_alloc(&a, CATACAL_PIXFMT_RGB24, 96, 64), CATACAL_OK);
	fill_smooth(&a);
	ck_assert_int_eq(catacal_jpeg_encode(&a, 85, CATACAL_JPEG_444, &j, &len, &d), CATACAL_OK);
	ck_assert_int_eq(catacal_jpeg_decode(j, len, CATACAL_WANT_RGB24, 0, NULL, &rgb, &d), 0);
	ck_assert_int_eq(catacal_jpeg_decode(j, len, CATACAL_WANT_GREY8, 0, NULL, &grey, &d), 0);
	ck_assert_int_eq(grey.format, CATACAL_PIXFMT_GREY8);
	ck_assert_int_eq(catacal_image_alloc(&luma, CATACAL_PIXFMT_GREY8, 96, 64), CATACAL_OK);
	ck_assert_int_eq(catacal_image_convert(&rgb, 0, &luma), CATACAL_OK);
	image_diff(&grey, &luma, &max, &rms);
	printf("jpeg Y channel against the luma of the RGB decoding: RMS %.2f, largest %d\n", rms,
	       max);
	ck_assert_int_le(max, 1);
	free(j);

	ck_assert_int_eq(catacal_jpeg_encode(&grey, 85, CATACAL_JPEG_420, &j, &len, &d), 0);
	ck_assert_int_eq(catacal_jpeg_decode(j, len, CATACAL_WANT_RGB24, 0, NULL, &g3, &d), 0);
	ck_assert_int_eq(g3.format, CATACAL_PIXFMT_RGB24);
	for (y = 0; y < g3.height; y++)
		for (x = 0; x < g3.width; x++) {
			const uint8_t *p = g3.data + (size_t)y * (size_t)g3.stride + (size_t)(3 * x);

			ck_assert(p[0] == p[1] && p[1] == p[2]);
		}
	free(j);
	catacal_image_free(&g3);
	catacal_image_free(&luma);
	catacal_image_free(&grey);
	catacal_image_free(&rgb);
	catacal_image_free(&a);
}
END_TEST

START_TEST(t_jpeg_encode_refuses)
{
	struct catacal_image a, v;
	struct catacal_diag d;
	unsigned char *j = (unsigned char *)&d;
	size_t len = 5;
	uint16_t px[4] = {0};

	ck_assert_int_eq(catacal_image_alloc(&a, CATACAL_PIXFMT_GREY8, 8, 8), CATACAL_OK);
	ck_assert_int_eq(catacal_jpeg_encode(&a, 0, CATACAL_JPEG_420, &j, &len, &d),
	                 CATACAL_E_INVAL);
	ck_assert_ptr_null(j);
	ck_assert_uint_eq(len, 0);
	ck_assert(strstr(d.msg, "quality 0") != NULL);
	ck_assert_int_eq(catacal_jpeg_encode(&a, 101, CATACAL_JPEG_420, &j, &len, &d),
	                 CATACAL_E_INVAL);
	ck_assert_int_eq(catacal_jpeg_encode(&a, 80, (enum catacal_jpeg_chroma)7, &j, &len, &d),
	                 CATACAL_E_INVAL);
	ck_assert_int_eq(catacal_jpeg_encode(NULL, 80, CATACAL_JPEG_420, &j, &len, &d),
	                 CATACAL_E_INVAL);
	ck_assert_int_eq(catacal_jpeg_encode(&a, 80, CATACAL_JPEG_420, NULL, &len, &d),
	                 CATACAL_E_INVAL);
	ck_assert_int_eq(catacal_image_view(&v, CATACAL_PIXFMT_GREY16, 2, 2, 0, px), CATACAL_OK);
	ck_assert_int_eq(catacal_jpeg_encode(&v, 80, CATACAL_JPEG_420, &j, &len, &d),
	                 CATACAL_E_IMAGE_FORMAT);
	ck_assert(strstr(d.msg, "grey16") != NULL);
	catacal_image_free(&a);
}
END_TEST

/* A 64x48 gray JPEG and a colour one, for the damage tests. */
static unsigned char *sample_jpeg(enum catacal_pixfmt fmt, size_t *len)
{
	struct catacal_image a;
	unsigned char *j;

	ck_assert_int_eq(catacal_image_alloc(&a, fmt, 64, 48), CATACAL_OK);
	fill_smooth(&a);
	ck_assert_int_eq(catacal_jpeg_encode(&a, 75, CATACAL_JPEG_420, &j, len, NULL), 0);
	catacal_image_free(&a);
	return j;
}

START_TEST(t_jpeg_damaged)
{
	int f;

	for (f = 0; f < 2; f++) {
		enum catacal_pixfmt fmt = f ? CATACAL_PIXFMT_RGB24 : CATACAL_PIXFMT_GREY8;
		struct catacal_image img;
		struct catacal_diag d;
		unsigned char *j, *c;
		size_t len, sof, cut, i;
		int rc;

		j = sample_jpeg(fmt, &len);
		c = malloc(len + 64);
		ck_assert_ptr_nonnull(c);

		/* cut short anywhere: TRUNCATED (libjpeg alone pads it with gray) */
		for (cut = 0; cut < len - 2; cut += 1 + cut / 8) {
			memcpy(c, j, cut);
			rc = catacal_jpeg_decode(c, cut, CATACAL_WANT_ANY, 0, "cut.jpg", &img, &d);
			ck_assert_msg(rc == CATACAL_E_TRUNCATED, "cut at %zu of %zu: %d %s", cut, len, rc,
			              d.msg);
			ck_assert_ptr_null(img.data);
			ck_assert(strstr(d.msg, "cut.jpg") != NULL);
		}
		/* trailing bytes after the end-of-image marker are ignored */
		memcpy(c, j, len);
		memset(c + len, 0, 64);
		ck_assert_int_eq(catacal_jpeg_decode(c, len + 64, CATACAL_WANT_ANY, 0, NULL, &img, &d),
		                 CATACAL_OK);
		catacal_image_free(&img);
		/* not a JPEG */
		ck_assert_int_eq(catacal_jpeg_decode("P5\n1 1\n255\n", 11, CATACAL_WANT_ANY, 0, "x",
		                                     &img, &d),
		                 CATACAL_E_CORRUPT);
		ck_assert(strstr(d.msg, "start-of-image") != NULL);
		/* garbage in the entropy-coded data: the last third overwritten */
		memcpy(c, j, len);
		for (i = len - len / 3; i < len - 2; i++)
			c[i] = (unsigned char)(i * 97 + 13);
		rc = catacal_jpeg_decode(c, len, CATACAL_WANT_ANY, 0, "bad.jpg", &img, &d);
		ck_assert_msg(rc == CATACAL_E_CORRUPT || rc == CATACAL_E_TRUNCATED, "%d %s", rc,
		              d.msg);
		printf("jpeg garbage: %s\n", d.msg);
		ck_assert_ptr_null(img.data);
		/* a frame header with a zero height, or beyond CATACAL_IMAGE_MAX_DIM */
		sof = find_sof0(j, len);
		ck_assert_uint_gt(sof, 0);
		memcpy(c, j, len);
		c[sof + 5] = 0, c[sof + 6] = 0;
		rc = catacal_jpeg_decode(c, len, CATACAL_WANT_ANY, 0, "h0.jpg", &img, &d);
		ck_assert_msg(rc == CATACAL_E_IMAGE_SIZE, "%d %s", rc, d.msg);
		memcpy(c, j, len);
		c[sof + 7] = 0x40, c[sof + 8] = 0x01; /* width 16385 */
		ck_assert_int_eq(catacal_jpeg_decode(c, len, CATACAL_WANT_ANY, 0, "w.jpg", &img, &d),
		                 CATACAL_E_IMAGE_SIZE);
		ck_assert(strstr(d.msg, "16385x48") != NULL);
		c[sof + 7] = 0xff, c[sof + 8] = 0xff; /* width 65535: beyond libjpeg's own limit */
		ck_assert_int_eq(catacal_jpeg_decode(c, len, CATACAL_WANT_ANY, 0, "w.jpg", &img, &d),
		                 CATACAL_E_IMAGE_SIZE);
		/* the caller's pixel limit */
		ck_assert_int_eq(catacal_jpeg_decode(j, len, CATACAL_WANT_ANY, 64 * 48 - 1, "l.jpg",
		                                     &img, &d),
		                 CATACAL_E_IMAGE_LIMIT);
		ck_assert(strstr(d.msg, "3072 pixels") != NULL);
		ck_assert_ptr_null(img.data);
		ck_assert_int_eq(catacal_jpeg_decode(j, len, CATACAL_WANT_ANY, 64 * 48, "l.jpg", &img,
		                                     &d),
		                 CATACAL_OK);
		catacal_image_free(&img);
		ck_assert_int_eq(catacal_jpeg_decode(j, len, (enum catacal_image_want)9, 0, NULL, &img,
		                                     &d),
		                 CATACAL_E_INVAL);
		free(c);
		free(j);
	}
}
END_TEST

/* ---- the streaming PNM reader ------------------------------------------------------- */

/* Peak resident memory (VmHWM) in kB after resetting it to the current RSS; -1 if the
 * kernel does not let this process reset it. */
static long hwm_reset(void)
{
	FILE *f = fopen("/proc/self/clear_refs", "w");

	if (!f)
		return -1;
	if (fputs("5", f) < 0) {
		fclose(f);
		return -1;
	}
	return fclose(f) == 0 ? 0 : -1;
}

static long hwm_kb(void)
{
	char line[256];
	long kb = -1;
	FILE *f = fopen("/proc/self/status", "r");

	if (!f)
		return -1;
	while (fgets(line, sizeof line, f))
		if (sscanf(line, "VmHWM: %ld kB", &kb) == 1)
			break;
	fclose(f);
	return kb;
}

static long rss_kb(void)
{
	char line[256];
	long kb = -1;
	FILE *f = fopen("/proc/self/status", "r");

	if (!f)
		return -1;
	while (fgets(line, sizeof line, f))
		if (sscanf(line, "VmRSS: %ld kB", &kb) == 1)
			break;
	fclose(f);
	return kb;
}

/* Write a w x h P5 (maxval 255) or P6 file of a pattern, row by row. */
static void write_pnm(const char *path, int w, int h, int channels)
{
	FILE *f = fopen(path, "wb");
	unsigned char *row = malloc((size_t)w * (size_t)channels);
	int x, y;

	ck_assert_ptr_nonnull(f);
	ck_assert_ptr_nonnull(row);
	fprintf(f, "P%d\n%d %d\n255\n", channels == 3 ? 6 : 5, w, h);
	for (y = 0; y < h; y++) {
		for (x = 0; x < w * channels; x++)
			row[x] = (unsigned char)(x * 7 + y * 13);
		ck_assert_uint_eq(fwrite(row, (size_t)channels, (size_t)w, f), (size_t)w);
	}
	free(row);
	ck_assert_int_eq(fclose(f), 0);
}

START_TEST(t_pnm_peak_memory)
{
	/* The reader's peak memory above the image it returns: a 16 MB PGM and a 12 MB PPM
	 * read as gray. The reader before the streaming one held the whole file plus a 4-byte
	 * temporary per sample (about 6x the image for the PGM, 16x for the PPM read as gray);
	 * the streaming one holds a 64 kB window and a few rows. Bound: the image + 50 % (room
	 * for a sanitizer's shadow memory) + 1 MB. */
	static const struct {
		int w, h, channels;
	} cases[] = {{4096, 4096, 1}, {2048, 2048, 3}};
	size_t i;

	for (i = 0; i < sizeof cases / sizeof cases[0]; i++) {
		const char *path = tu_tmp("big.pnm");
		struct catacal_image img;
		struct catacal_diag d;
		long before, peak;
		double image_kb = cases[i].w * (double)cases[i].h / 1024.0;

		write_pnm(path, cases[i].w, cases[i].h, cases[i].channels);
		if (hwm_reset() != 0) {
			printf("t_pnm_peak_memory: /proc/self/clear_refs not writable, skipped\n");
			return;
		}
		before = rss_kb();
		ck_assert_int_eq(catacal_pnm_read(path, CATACAL_PNM_GREY8, &img, &d), CATACAL_OK);
		peak = hwm_kb();
		ck_assert_int_gt(before, 0);
		ck_assert_int_gt(peak, 0);
		printf("pnm read %dx%d %s -> grey8: peak %.1f MB above the start for a %.1f MB "
		       "image (%.2fx)\n",
		       cases[i].w, cases[i].h, cases[i].channels == 3 ? "PPM" : "PGM",
		       (peak - before) / 1024.0, image_kb / 1024.0, (peak - before) / image_kb);
		ck_assert_double_le((double)(peak - before), 1.5 * image_kb + 1024.0);
		ck_assert_int_eq(img.data[5 * img.stride + 3],
		                 cases[i].channels == 1
		                         ? (uint8_t)(3 * 7 + 5 * 13)
		                         : (uint8_t)((77u * (uint8_t)(9 * 7 + 65) +
		                                      150u * (uint8_t)(10 * 7 + 65) +
		                                      29u * (uint8_t)(11 * 7 + 65) + 128u) >> 8));
		catacal_image_free(&img);
		unlink(path);
	}
}
END_TEST

START_TEST(t_pnm_stream_windows)
{
	/* files larger than the reader's 64 kB window, so header fields, plain samples and
	 * binary rows straddle its refills: a plain PGM with comments, a 16-bit PGM with an
	 * odd header length, a plain PPM; each compared with what was written */
	const char *path = tu_tmp("win.pnm");
	struct catacal_image img;
	struct catacal_diag d;
	int w = 301, h = 157, x, y, k;

	for (k = 0; k < 3; k++) {
		FILE *f = fopen(path, "wb");

		ck_assert_ptr_nonnull(f);
		if (k == 0)
			fprintf(f, "P2\n# a comment\n%d %d\n# another\n1000\n", w, h);
		else if (k == 1)
			fprintf(f, "P5 %d %d 65535\n", w, h);
		else
			fprintf(f, "P3\n%d %d\n255\n", w, h);
		for (y = 0; y < h; y++)
			for (x = 0; x < w; x++) {
				unsigned v = (unsigned)(x * 31 + y * 17);

				if (k == 0)
					fprintf(f, "%u%s", v % 1001, x % 17 == 16 ? "\n# c\n" : " ");
				else if (k == 1)
					fprintf(f, "%c%c", (int)((v * 37) >> 8 & 0xff), (int)(v * 37 & 0xff));
				else
					fprintf(f, "%u %u %u\n", v % 256, (v / 3) % 256, (v / 7) % 256);
			}
		ck_assert_int_eq(fclose(f), 0);
		ck_assert_int_eq(catacal_pnm_read(path, CATACAL_PNM_ANY, &img, &d), CATACAL_OK);
		ck_assert_int_eq(img.width, w);
		ck_assert_int_eq(img.height, h);
		for (y = 0; y < h; y++)
			for (x = 0; x < w; x++) {
				unsigned v = (unsigned)(x * 31 + y * 17);
				const uint8_t *p = img.data + (size_t)y * (size_t)img.stride;

				if (k == 0) {
					ck_assert_int_eq(img.format, CATACAL_PIXFMT_GREY16);
					ck_assert_uint_eq(((const uint16_t *)(const void *)p)[x],
					                  ((v % 1001) * 65535u + 500u) / 1000u);
				} else if (k == 1) {
					ck_assert_uint_eq(((const uint16_t *)(const void *)p)[x],
					                  (v * 37) & 0xffff);
				} else {
					ck_assert_int_eq(img.format, CATACAL_PIXFMT_RGB24);
					ck_assert_uint_eq(p[3 * x], v % 256);
					ck_assert_uint_eq(p[3 * x + 1], (v / 3) % 256);
					ck_assert_uint_eq(p[3 * x + 2], (v / 7) % 256);
				}
			}
		catacal_image_free(&img);
	}
	/* the same file cut anywhere in its raster: TRUNCATED, nothing returned */
	ck_assert_int_eq(truncate(path, 70000), 0);
	ck_assert_int_eq(catacal_pnm_read(path, CATACAL_PNM_ANY, &img, &d), CATACAL_E_TRUNCATED);
	ck_assert_ptr_null(img.data);
	ck_assert(strstr(d.msg, "win.pnm") != NULL);
}
END_TEST

/* ---- PNG -------------------------------------------------------------------------- */

/* A sample of channel c at (x, y) for a bit depth: every value of the range appears. */
static unsigned test_sample(int x, int y, int c, int bd)
{
	unsigned max = bd == 16 ? 65535u : (1u << bd) - 1u;

	return (unsigned)(x * 2654435761u + y * 40503u + (unsigned)c * 977u) % (max + 1u);
}

struct membuf {
	unsigned char *p;
	size_t len, cap;
};

static void mem_write(png_structp png, png_bytep data, size_t n)
{
	struct membuf *m = png_get_io_ptr(png);

	if (m->len + n > m->cap) {
		m->cap = 2 * (m->len + n);
		m->p = realloc(m->p, m->cap);
		ck_assert_ptr_nonnull(m->p);
	}
	memcpy(m->p + m->len, data, n);
	m->len += n;
}

static void mem_flush(png_structp png)
{
	(void)png;
}

/*
 * A PNG of any colour type, depth and interlacing written by libpng itself (errors abort
 * the test), with test_sample() values; a palette image gets a palette of 2^bd colours
 * (entry k = (3k, 5k, 7k) mod 256) and a tRNS chunk, pixel index test_sample(x, y, 0).
 */
static unsigned char *make_png(int ct, int bd, int interlace, int w, int h, size_t *len)
{
	png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, NULL, NULL, NULL);
	png_infop info = png_create_info_struct(png);
	struct membuf m = {NULL, 0, 0};
	int ch = ct == PNG_COLOR_TYPE_GRAY || ct == PNG_COLOR_TYPE_PALETTE ? 1
	         : ct == PNG_COLOR_TYPE_GRAY_ALPHA                         ? 2
	         : ct == PNG_COLOR_TYPE_RGB                                ? 3
	                                                                   : 4;
	size_t rowbytes = ((size_t)w * (size_t)ch * (size_t)bd + 7) / 8;
	unsigned char *rows = calloc((size_t)h, rowbytes);
	png_bytep *rp = malloc((size_t)h * sizeof *rp);
	int x, y, c;

	ck_assert_ptr_nonnull(png);
	ck_assert_ptr_nonnull(info);
	ck_assert_ptr_nonnull(rows);
	ck_assert_ptr_nonnull(rp);
	png_set_write_fn(png, &m, mem_write, mem_flush);
	png_set_IHDR(png, info, (png_uint_32)w, (png_uint_32)h, bd, ct,
	             interlace ? PNG_INTERLACE_ADAM7 : PNG_INTERLACE_NONE,
	             PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
	if (ct == PNG_COLOR_TYPE_PALETTE) {
		png_color pal[256];
		png_byte trns[256];
		int k;

		for (k = 0; k < (1 << bd); k++) {
			pal[k].red = (png_byte)(3 * k);
			pal[k].green = (png_byte)(5 * k);
			pal[k].blue = (png_byte)(7 * k);
			trns[k] = (png_byte)(255 - k);
		}
		png_set_PLTE(png, info, pal, 1 << bd);
		png_set_tRNS(png, info, trns, 1 << bd, NULL);
	}
	for (y = 0; y < h; y++) {
		unsigned char *r = rows + (size_t)y * rowbytes;

		rp[y] = r;
		for (x = 0; x < w; x++)
			for (c = 0; c < ch; c++) {
				unsigned v = test_sample(x, y, c, bd);
				size_t bit = ((size_t)x * (size_t)ch + (size_t)c) * (size_t)bd;

				if (bd == 16) {
					r[bit / 8] = (unsigned char)(v >> 8);
					r[bit / 8 + 1] = (unsigned char)(v & 0xff);
				} else {
					r[bit / 8] |= (unsigned char)(v << (8 - bd - (int)(bit % 8)));
				}
			}
	}
	png_write_info(png, info);
	png_write_image(png, rp);
	png_write_end(png, NULL);
	png_destroy_write_struct(&png, &info);
	free(rows);
	free(rp);
	*len = m.len;
	return m.p;
}

static unsigned to8(unsigned v, int bd)
{
	return bd == 16 ? (v * 255u + 32767u) / 65535u : v * 255u / ((1u << bd) - 1u);
}

START_TEST(t_png_variants)
{
	/* every colour type and depth, interlaced or not, read three ways; each pixel checked
	 * against the rule in imageio.h (alpha dropped, 16 -> 8 bits rounded, the library's
	 * luma, a palette's colours) */
	static const struct {
		int ct, bd;
	} v[] = {
		{PNG_COLOR_TYPE_GRAY, 1},       {PNG_COLOR_TYPE_GRAY, 2},
		{PNG_COLOR_TYPE_GRAY, 4},       {PNG_COLOR_TYPE_GRAY, 8},
		{PNG_COLOR_TYPE_GRAY, 16},      {PNG_COLOR_TYPE_GRAY_ALPHA, 8},
		{PNG_COLOR_TYPE_GRAY_ALPHA, 16}, {PNG_COLOR_TYPE_RGB, 8},
		{PNG_COLOR_TYPE_RGB, 16},       {PNG_COLOR_TYPE_RGB_ALPHA, 8},
		{PNG_COLOR_TYPE_RGB_ALPHA, 16}, {PNG_COLOR_TYPE_PALETTE, 4},
		{PNG_COLOR_TYPE_PALETTE, 8},
	};
	static const enum catacal_image_want wants[] = {CATACAL_WANT_ANY, CATACAL_WANT_GREY8,
	                                                CATACAL_WANT_RGB24};
	const int w = 37, h = 23;
	size_t i, k;
	int il;

	for (i = 0; i < sizeof v / sizeof v[0]; i++)
		for (il = 0; il < 2; il++) {
			size_t len;
			unsigned char *png = make_png(v[i].ct, v[i].bd, il, w, h, &len);
			int colour = v[i].ct == PNG_COLOR_TYPE_RGB || v[i].ct == PNG_COLOR_TYPE_RGB_ALPHA ||
			             v[i].ct == PNG_COLOR_TYPE_PALETTE;

			for (k = 0; k < 3; k++) {
				struct catacal_image img;
				struct catacal_diag d;
				enum catacal_pixfmt want_fmt;
				int x, y;

				ck_assert_msg(catacal_png_decode(png, len, wants[k], 0, "v.png", &img, &d) ==
				                      CATACAL_OK,
				              "type %d depth %d interlace %d: %s", v[i].ct, v[i].bd, il, d.msg);
				want_fmt = wants[k] == CATACAL_WANT_GREY8   ? CATACAL_PIXFMT_GREY8
				           : wants[k] == CATACAL_WANT_RGB24 ? CATACAL_PIXFMT_RGB24
				           : colour                         ? CATACAL_PIXFMT_RGB24
				           : v[i].bd == 16                  ? CATACAL_PIXFMT_GREY16
				                                            : CATACAL_PIXFMT_GREY8;
				ck_assert_int_eq(img.format, want_fmt);
				ck_assert_int_eq(img.width, w);
				ck_assert_int_eq(img.height, h);
				for (y = 0; y < h; y++)
					for (x = 0; x < w; x++) {
						const uint8_t *p = img.data + (size_t)y * (size_t)img.stride;
						unsigned rgb[3], g;
						int c;

						for (c = 0; c < 3; c++) {
							if (v[i].ct == PNG_COLOR_TYPE_PALETTE)
								rgb[c] = (unsigned)((3 + 2 * c) *
								                    (int)test_sample(x, y, 0, v[i].bd)) & 0xff;
							else
								rgb[c] = to8(test_sample(x, y, colour ? c : 0, v[i].bd),
								             v[i].bd);
						}
						g = colour ? (77u * rgb[0] + 150u * rgb[1] + 29u * rgb[2] + 128u) >> 8
						           : rgb[0];
						if (want_fmt == CATACAL_PIXFMT_GREY16)
							ck_assert_uint_eq(((const uint16_t *)(const void *)p)[x],
							                  test_sample(x, y, 0, 16));
						else if (want_fmt == CATACAL_PIXFMT_GREY8)
							ck_assert_msg(p[x] == g, "type %d depth %d: (%d, %d) %u, want %u",
							              v[i].ct, v[i].bd, x, y, p[x], g);
						else
							for (c = 0; c < 3; c++)
								ck_assert_uint_eq(p[3 * x + c], rgb[c]);
					}
				catacal_image_free(&img);
			}
			free(png);
		}
}
END_TEST

START_TEST(t_png_round_trip)
{
	/* PNG is lossless: 8-bit gray, 16-bit gray and RGB come back bit for bit */
	static const enum catacal_pixfmt fmts[] = {CATACAL_PIXFMT_GREY8, CATACAL_PIXFMT_GREY16,
	                                           CATACAL_PIXFMT_RGB24};
	size_t i;

	for (i = 0; i < 3; i++) {
		struct catacal_image a, b;
		struct catacal_diag d;
		unsigned char *png;
		size_t len, n, y;

		ck_assert_int_eq(catacal_image_alloc(&a, fmts[i], 53, 31), CATACAL_OK);
		n = (size_t)a.height * (size_t)a.stride;
		for (y = 0; y < n; y++)
			a.data[y] = (uint8_t)(y * 131 + (y >> 7));
		ck_assert_int_eq(catacal_png_encode(&a, &png, &len, &d), CATACAL_OK);
		ck_assert_int_eq(catacal_filetype_of_data(png, len), CATACAL_FILETYPE_PNG);
		ck_assert_int_eq(catacal_png_decode(png, len, CATACAL_WANT_ANY, 0, NULL, &b, &d),
		                 CATACAL_OK);
		ck_assert_int_eq(b.format, fmts[i]);
		ck_assert_int_eq(b.width, 53);
		ck_assert_int_eq(b.height, 31);
		ck_assert_mem_eq(a.data, b.data, n);
		catacal_image_free(&b);
		free(png);
		catacal_image_free(&a);
	}
}
END_TEST

static uint32_t crc32_of(const unsigned char *p, size_t n)
{
	uint32_t c = 0xffffffffu;
	size_t i;
	int k;

	for (i = 0; i < n; i++) {
		c ^= p[i];
		for (k = 0; k < 8; k++)
			c = c & 1 ? 0xedb88320u ^ (c >> 1) : c >> 1;
	}
	return c ^ 0xffffffffu;
}

/* Set the IHDR's width and height (bytes 16..23) and fix its CRC (bytes 29..32). */
static void patch_ihdr(unsigned char *png, uint32_t w, uint32_t h)
{
	uint32_t crc;
	int k;

	for (k = 0; k < 4; k++) {
		png[16 + k] = (unsigned char)(w >> (24 - 8 * k));
		png[20 + k] = (unsigned char)(h >> (24 - 8 * k));
	}
	crc = crc32_of(png + 12, 17);
	for (k = 0; k < 4; k++)
		png[29 + k] = (unsigned char)(crc >> (24 - 8 * k));
}

START_TEST(t_png_damaged)
{
	size_t len, cut, i;
	unsigned char *png = make_png(PNG_COLOR_TYPE_RGB, 8, 0, 64, 48, &len), *c;
	struct catacal_image img;
	struct catacal_diag d;
	int rc;

	c = malloc(len);
	ck_assert_ptr_nonnull(c);
	/* cut anywhere: TRUNCATED, no image, the name in the message */
	for (cut = 0; cut < len; cut += 1 + cut / 16) {
		memcpy(c, png, cut);
		rc = catacal_png_decode(c, cut, CATACAL_WANT_ANY, 0, "cut.png", &img, &d);
		ck_assert_msg(rc == CATACAL_E_TRUNCATED, "cut at %zu of %zu: %d %s", cut, len, rc,
		              d.msg);
		ck_assert_ptr_null(img.data);
		ck_assert(strstr(d.msg, "cut.png") != NULL);
	}
	/* a byte flipped in each chunk's data: the CRC catches it */
	for (i = 8; i + 12 <= len;) {
		size_t n = (size_t)png[i] << 24 | (size_t)png[i + 1] << 16 | (size_t)png[i + 2] << 8 |
		           png[i + 3];

		if (n > 0) {
			memcpy(c, png, len);
			c[i + 8 + n / 2] ^= 0x10;
			rc = catacal_png_decode(c, len, CATACAL_WANT_ANY, 0, "crc.png", &img, &d);
			ck_assert_msg(rc == CATACAL_E_CORRUPT, "chunk %.4s: %d %s", png + i + 4, rc, d.msg);
			ck_assert_ptr_null(img.data);
		}
		i += 12 + n;
	}
	/* not a PNG */
	memcpy(c, png, len);
	c[1] = 'X';
	ck_assert_int_eq(catacal_png_decode(c, len, CATACAL_WANT_ANY, 0, "x", &img, &d),
	                 CATACAL_E_CORRUPT);
	/* a header claiming 16000 x 16000 (256 Mpx, within every limit) in a 200-byte file:
	 * refused before the image is allocated, by what deflate can hold */
	memcpy(c, png, len);
	patch_ihdr(c, 16000, 16000);
	rc = catacal_png_decode(c, len, CATACAL_WANT_ANY, 0, "huge.png", &img, &d);
	ck_assert_msg(rc == CATACAL_E_TRUNCATED && strstr(d.msg, "more than deflate can pack"),
	              "%d %s", rc, d.msg);
	ck_assert_ptr_null(img.data);
	/* beyond CATACAL_IMAGE_MAX_DIM, and beyond the caller's limit */
	patch_ihdr(c, 16385, 2);
	ck_assert_int_eq(catacal_png_decode(c, len, CATACAL_WANT_ANY, 0, "w.png", &img, &d),
	                 CATACAL_E_IMAGE_SIZE);
	ck_assert(strstr(d.msg, "16385x2") != NULL);
	ck_assert_int_eq(catacal_png_decode(png, len, CATACAL_WANT_ANY, 1000, "l.png", &img, &d),
	                 CATACAL_E_IMAGE_LIMIT);
	ck_assert(strstr(d.msg, "3072 pixels") != NULL && strstr(d.msg, "1000") != NULL);
	ck_assert_ptr_null(img.data);
	/* encoder refusals */
	{
		uint8_t px[4];
		unsigned char *out = c;
		size_t olen = 3;

		ck_assert_int_eq(catacal_image_view(&img, CATACAL_PIXFMT_YUYV, 2, 1, 0, px), 0);
		ck_assert_int_eq(catacal_png_encode(&img, &out, &olen, &d), CATACAL_E_IMAGE_FORMAT);
		ck_assert_ptr_null(out);
		ck_assert_uint_eq(olen, 0);
		ck_assert_int_eq(catacal_png_encode(NULL, &out, &olen, &d), CATACAL_E_INVAL);
	}
	free(c);
	free(png);
}
END_TEST

/* ---- by content, by name ----------------------------------------------------------- */

START_TEST(t_read_by_content)
{
	/* the same picture as PNG, JPEG and PGM, each in a file named with the wrong extension:
	 * the reader goes by the bytes */
	struct catacal_image a, b;
	struct catacal_diag d;
	unsigned char *buf;
	size_t len;
	static const enum catacal_filetype types[] = {CATACAL_FILETYPE_PNG, CATACAL_FILETYPE_JPEG,
	                                              CATACAL_FILETYPE_PNM};
	size_t i;

	ck_assert_int_eq(catacal_image_alloc(&a, CATACAL_PIXFMT_GREY8, 80, 60), CATACAL_OK);
	fill_smooth(&a);
	for (i = 0; i < 3; i++) {
		const char *path = tu_tmp(i == 0 ? "png.jpg" : i == 1 ? "jpeg.pgm" : "pgm.png");
		double rms;
		int max;

		ck_assert_int_eq(catacal_image_encode(&a, types[i], 95, &buf, &len, &d), CATACAL_OK);
		ck_assert_int_eq(catacal_filetype_of_data(buf, len), types[i]);
		tu_write_file(path, buf, len);
		ck_assert_int_eq(catacal_image_read(path, CATACAL_WANT_ANY, 0, &b, &d), CATACAL_OK);
		ck_assert_int_eq(b.format, CATACAL_PIXFMT_GREY8);
		image_diff(&a, &b, &max, &rms);
		ck_assert_int_le(max, types[i] == CATACAL_FILETYPE_JPEG ? 3 : 0);
		catacal_image_free(&b);
		/* the same through memory */
		ck_assert_int_eq(catacal_image_decode(buf, len, CATACAL_WANT_RGB24, 0, NULL, &b, &d),
		                 CATACAL_OK);
		ck_assert_int_eq(b.format, CATACAL_PIXFMT_RGB24);
		catacal_image_free(&b);
		/* the pixel limit through the file reader */
		ck_assert_int_eq(catacal_image_read(path, CATACAL_WANT_ANY, 80 * 60 - 1, &b, &d),
		                 CATACAL_E_IMAGE_LIMIT);
		ck_assert_ptr_null(b.data);
		/* cut short in the file */
		tu_write_file(path, buf, len - len / 3);
		ck_assert_int_eq(catacal_image_read(path, CATACAL_WANT_ANY, 0, &b, &d),
		                 CATACAL_E_TRUNCATED);
		ck_assert(strstr(d.msg, path) != NULL);
		free(buf);
	}
	/* neither of the three */
	tu_write_file(tu_tmp("gif.png"), "GIF89a\x01\x00\x01\x00", 10);
	ck_assert_int_eq(catacal_image_read(tu_tmp("gif.png"), CATACAL_WANT_ANY, 0, &b, &d),
	                 CATACAL_E_IMAGE_FILETYPE);
	ck_assert(strstr(d.msg, "not a PNG, JPEG, PGM or PPM") != NULL);
	ck_assert_int_eq(catacal_image_decode("BM", 2, CATACAL_WANT_ANY, 0, "b", &b, &d),
	                 CATACAL_E_IMAGE_FILETYPE);
	tu_write_file(tu_tmp("empty"), "", 0);
	ck_assert_int_eq(catacal_image_read(tu_tmp("empty"), CATACAL_WANT_ANY, 0, &b, &d),
	                 CATACAL_E_TRUNCATED);
	ck_assert_int_eq(catacal_image_read(tu_tmp("missing.png"), CATACAL_WANT_ANY, 0, &b, &d),
	                 CATACAL_E_NOENT);
	ck_assert_int_eq(catacal_image_read(tu_tmpdir(), CATACAL_WANT_ANY, 0, &b, &d),
	                 CATACAL_E_IO);
	ck_assert_int_eq(catacal_image_read(tu_tmp("empty"), (enum catacal_image_want)5, 0, &b, &d),
	                 CATACAL_E_INVAL);
	catacal_image_free(&a);
}
END_TEST

START_TEST(t_read_stream)
{
	/* from a pipe (read whole, then decoded) and from an open file not at its start (a
	 * header before the image, streamed): the same pixels as from the file */
	static const enum catacal_filetype types[] = {CATACAL_FILETYPE_PNG, CATACAL_FILETYPE_JPEG,
	                                              CATACAL_FILETYPE_PNM};
	struct catacal_image a, b, c;
	struct catacal_diag d;
	size_t i;

	ck_assert_int_eq(catacal_image_alloc(&a, CATACAL_PIXFMT_RGB24, 120, 90), CATACAL_OK);
	fill_smooth(&a);
	for (i = 0; i < 3; i++) {
		char cmd[4300];
		unsigned char *buf;
		size_t len;
		FILE *f;

		ck_assert_int_eq(catacal_image_encode(&a, types[i], 80, &buf, &len, &d), CATACAL_OK);
		tu_write_file(tu_tmp("s.img"), buf, len);
		ck_assert_int_eq(catacal_image_read(tu_tmp("s.img"), CATACAL_WANT_ANY, 0, &b, &d), 0);
		snprintf(cmd, sizeof cmd, "cat '%s'", tu_tmp("s.img"));
		f = popen(cmd, "r");
		ck_assert_ptr_nonnull(f);
		ck_assert_int_eq(catacal_image_read_stream(f, "stdin", CATACAL_WANT_ANY, 0, &c, &d),
		                 CATACAL_OK);
		pclose(f);
		ck_assert_int_eq(c.format, b.format);
		ck_assert_mem_eq(b.data, c.data, catacal_image_bytes(&b));
		catacal_image_free(&c);
		/* the pixel limit, on a pipe */
		f = popen(cmd, "r");
		ck_assert_int_eq(catacal_image_read_stream(f, "stdin", CATACAL_WANT_ANY, 100, &c, &d),
		                 CATACAL_E_IMAGE_LIMIT);
		pclose(f);
		ck_assert_ptr_null(c.data);
		/* a file with 5 other bytes first, positioned after them */
		f = fopen(tu_tmp("s2.img"), "wb");
		ck_assert_ptr_nonnull(f);
		fwrite("12345", 1, 5, f);
		fwrite(buf, 1, len, f);
		fclose(f);
		f = fopen(tu_tmp("s2.img"), "rb");
		ck_assert_ptr_nonnull(f);
		ck_assert_int_eq(fseek(f, 5, SEEK_SET), 0);
		ck_assert_int_eq(catacal_image_read_stream(f, NULL, CATACAL_WANT_ANY, 0, &c, &d),
		                 CATACAL_OK);
		fclose(f);
		ck_assert_mem_eq(b.data, c.data, catacal_image_bytes(&b));
		catacal_image_free(&c);
		catacal_image_free(&b);
		free(buf);
	}
	/* an empty pipe, a pipe of something else */
	{
		FILE *f = popen("printf ''", "r");

		ck_assert_int_eq(catacal_image_read_stream(f, "stdin", CATACAL_WANT_ANY, 0, &c, &d),
		                 CATACAL_E_TRUNCATED);
		pclose(f);
		f = popen("printf 'GIF89a'", "r");
		ck_assert_int_eq(catacal_image_read_stream(f, "stdin", CATACAL_WANT_ANY, 0, &c, &d),
		                 CATACAL_E_IMAGE_FILETYPE);
		ck_assert(strstr(d.msg, "stdin") != NULL);
		pclose(f);
	}
	catacal_image_free(&a);
}
END_TEST

START_TEST(t_write_by_name)
{
	static const struct {
		const char *name;
		enum catacal_filetype type;
	} names[] = {
		{"a.png", CATACAL_FILETYPE_PNG},   {"b.PNG", CATACAL_FILETYPE_PNG},
		{"c.jpg", CATACAL_FILETYPE_JPEG},  {"d.JPEG", CATACAL_FILETYPE_JPEG},
		{"e.pgm", CATACAL_FILETYPE_PNM},   {"f.ppm", CATACAL_FILETYPE_PNM},
		{"g.pnm", CATACAL_FILETYPE_PNM},   {"h.tif", CATACAL_FILETYPE_UNKNOWN},
		{"noext", CATACAL_FILETYPE_UNKNOWN}, {"dir.png/x", CATACAL_FILETYPE_UNKNOWN},
		{"i.png.bak", CATACAL_FILETYPE_UNKNOWN}, {".png", CATACAL_FILETYPE_PNG},
	};
	struct catacal_image a, b;
	struct catacal_diag d;
	size_t i;

	ck_assert_int_eq(catacal_image_alloc(&a, CATACAL_PIXFMT_RGB24, 40, 30), CATACAL_OK);
	fill_smooth(&a);
	for (i = 0; i < sizeof names / sizeof names[0]; i++) {
		const char *path = tu_tmp(names[i].name);
		char *bytes;
		size_t len;
		int rc;

		ck_assert_int_eq(catacal_filetype_of_name(names[i].name), names[i].type);
		if (strchr(names[i].name, '/'))
			continue;
		rc = catacal_image_write(path, &a, 0, &d);
		if (names[i].type == CATACAL_FILETYPE_UNKNOWN) {
			ck_assert_int_eq(rc, CATACAL_E_IMAGE_FILETYPE);
			ck_assert(strstr(d.msg, names[i].name) && strstr(d.msg, ".png"));
			ck_assert_int_ne(access(path, F_OK), 0); /* nothing written */
			continue;
		}
		ck_assert_msg(rc == CATACAL_OK, "%s: %s", names[i].name, d.msg);
		bytes = tu_read_file(path, &len);
		ck_assert_ptr_nonnull(bytes);
		ck_assert_int_eq(catacal_filetype_of_data(bytes, len), names[i].type);
		free(bytes);
		ck_assert_int_eq(catacal_image_read(path, CATACAL_WANT_ANY, 0, &b, &d), CATACAL_OK);
		ck_assert_int_eq(b.format, CATACAL_PIXFMT_RGB24);
		catacal_image_free(&b);
	}
	/* pixels the format cannot hold: a 16-bit image as JPEG; the old file stays */
	tu_write_file(tu_tmp("keep.jpg"), "old", 3);
	catacal_image_free(&a);
	ck_assert_int_eq(catacal_image_alloc(&a, CATACAL_PIXFMT_GREY16, 4, 4), CATACAL_OK);
	ck_assert_int_eq(catacal_image_write(tu_tmp("keep.jpg"), &a, 80, &d),
	                 CATACAL_E_IMAGE_FORMAT);
	ck_assert(strstr(d.msg, "keep.jpg") != NULL);
	{
		char *old = tu_read_file(tu_tmp("keep.jpg"), NULL);

		ck_assert_str_eq(old, "old");
		free(old);
	}
	ck_assert_int_eq(catacal_image_write(tu_tmp("g16.png"), &a, 0, &d), CATACAL_OK);
	ck_assert_int_eq(catacal_image_write(tu_tmp("q.jpg"), &a, 101, &d), CATACAL_E_IMAGE_FORMAT);
	catacal_image_free(&a);
	ck_assert_int_eq(catacal_image_alloc(&a, CATACAL_PIXFMT_GREY8, 4, 4), CATACAL_OK);
	ck_assert_int_eq(catacal_image_write(tu_tmp("q.jpg"), &a, 101, &d), CATACAL_E_INVAL);
	ck_assert_int_eq(catacal_image_write(NULL, &a, 0, &d), CATACAL_E_INVAL);
	ck_assert_str_eq(catacal_filetype_name(CATACAL_FILETYPE_JPEG), "jpeg");
	catacal_image_free(&a);
}
END_TEST

/* ---- detection through the readers ------------------------------------------------- */

/* Detect in @p img; the points (malloc'd) and their number, or -1 with the reason. */
static int detect(const struct catacal_image *img, const struct catacal_pattern *pat,
                  struct catacal_point **pts)
{
	struct catacal_detect_result *r = malloc(sizeof *r);
	int rc, n;

	*pts = calloc(CATACAL_DETECT_MAX_POINTS, sizeof **pts);
	ck_assert_ptr_nonnull(r);
	ck_assert_ptr_nonnull(*pts);
	rc = catacal_detect_image(img, pat, NULL, r, *pts, CATACAL_DETECT_MAX_POINTS);
	n = rc == CATACAL_OK ? r->npoints : -1;
	free(r);
	return n;
}

/* Deviation of the points of @p b from those of @p a with the same labels. */
static void point_diff(const struct catacal_point *a, int na, const struct catacal_point *b,
                       int nb, int *common, double *rms, double *max)
{
	int i, k;
	double s = 0.0;

	*common = 0;
	*max = 0.0;
	for (i = 0; i < na; i++)
		for (k = 0; k < nb; k++)
			if (a[i].line == b[k].line && a[i].circle == b[k].circle) {
				double e = hypot(a[i].px[0] - b[k].px[0], a[i].px[1] - b[k].px[1]);

				s += e * e;
				*max = e > *max ? e : *max;
				(*common)++;
			}
	*rms = *common ? sqrt(s / *common) : 0.0;
}

START_TEST(t_detect_png_jpeg)
{
	/* The bundled samples as PNG (lossless: the very same points) and as JPEG at quality
	 * 75, gray and tinted colour 4:2:0, read back through catacal_image_read() as GREY8 as
	 * the tools do. Measured: the JPEG points move from the PGM's by 0.008 .. 0.020 px RMS,
	 * 0.051 px at most, and sit 0.011 .. 0.024 px RMS from the truth (PGM: 0.007 ..
	 * 0.022); at most one point is lost or gained. Bounds: the 0.08 px RMS against
	 * the truth at q75, and the moves below. */
	static const char *names[] = {"paper-320x240", "modern-640x480", "hard-640x480"};
	struct catacal_pattern pat;
	size_t c;

	ck_assert_int_eq(catacal_pattern_read(TOP "/data/paper.pattern", &pat, NULL), CATACAL_OK);
	for (c = 0; c < sizeof names / sizeof names[0]; c++) {
		char path[512];
		struct catacal_image pgm, rgb, img;
		struct catacal_truth t;
		struct catacal_point *p0, *p1;
		struct eval_stats e0, e1;
		struct catacal_diag d;
		int n0, n1, k, common;
		double rms, max;

		snprintf(path, sizeof path, "%s/data/%s.pgm", TOP, names[c]);
		ck_assert_int_eq(catacal_image_read(path, CATACAL_WANT_GREY8, 0, &pgm, &d), 0);
		snprintf(path, sizeof path, "%s/data/%s.truth", TOP, names[c]);
		ck_assert_int_eq(catacal_truth_read(path, &t, NULL), CATACAL_OK);
		n0 = detect(&pgm, &pat, &p0);
		ck_assert_int_gt(n0, 0);
		eval_points(&t, p0, n0, 1.0, &e0);
		ck_assert_int_eq(catacal_image_alloc(&rgb, CATACAL_PIXFMT_RGB24, pgm.width, pgm.height),
		                 0);
		for (k = 0; k < pgm.width * pgm.height; k++) { /* a warm tint: chroma carries it */
			unsigned g = pgm.data[k];

			rgb.data[3 * k] = (uint8_t)g;
			rgb.data[3 * k + 1] = (uint8_t)(20u + g * 200u / 255u);
			rgb.data[3 * k + 2] = (uint8_t)(40u + g * 150u / 255u);
		}
		for (k = 0; k < 3; k++) {
			const char *out = tu_tmp(k == 0 ? "s.png" : k == 1 ? "s.jpg" : "s-rgb.jpg");

			ck_assert_int_eq(catacal_image_write(out, k == 2 ? &rgb : &pgm, 75, &d),
			                 CATACAL_OK);
			ck_assert_int_eq(catacal_image_read(out, CATACAL_WANT_GREY8, 0, &img, &d), 0);
			n1 = detect(&img, &pat, &p1);
			ck_assert_msg(n1 > 0, "%s as %s: detection failed", names[c], out);
			eval_points(&t, p1, n1, 1.0, &e1);
			point_diff(p0, n0, p1, n1, &common, &rms, &max);
			printf("detect %s %-9s: %d points (PGM %d), %d in common, moved %.4f px RMS, "
			       "%.4f max; against the truth %.4f px RMS (PGM %.4f), %d wrong\n",
			       names[c], k == 0 ? "PNG" : k == 1 ? "JPEG q75" : "JPEG q75c", n1, n0,
			       common, rms, max, e1.rms, e0.rms, e1.wrong);
			ck_assert_int_eq(e1.wrong, 0);
			if (k == 0) {
				ck_assert_int_eq(n1, n0);
				ck_assert_int_eq(common, n0);
				ck_assert_double_eq(max, 0.0);
			} else {
				ck_assert_int_ge(common, n0 - n0 / 20);
				ck_assert_double_le(rms, JPEG75_MOVE_RMS);
				ck_assert_double_le(max, JPEG75_MOVE_MAX);
				ck_assert_double_le(e1.rms, 0.08);
			}
			free(p1);
			catacal_image_free(&img);
		}
		free(p0);
		catacal_image_free(&rgb);
		catacal_truth_free(&t);
		catacal_image_free(&pgm);
	}
}
END_TEST

/* ---- against OpenCV ---------------------------------------------------------------- */

/* Largest difference between @p n bytes of @p img's rows and a packed buffer. */
static int max_diff_packed(const struct catacal_image *img, const uint8_t *p, size_t rowbytes)
{
	int x, y, worst = 0;

	for (y = 0; y < img->height; y++)
		for (x = 0; x < (int)rowbytes; x++) {
			int d = abs((int)img->data[(size_t)y * (size_t)img->stride + (size_t)x] -
			            (int)p[(size_t)y * rowbytes + (size_t)x]);

			worst = d > worst ? d : worst;
		}
	return worst;
}

START_TEST(t_opencv_interop)
{
	/* an independent reader and writer: files OpenCV writes (progressive and baseline
	 * colour JPEG, 16-bit gray PNG, RGBA PNG) read here, and files written here read by
	 * OpenCV, pixel by pixel (OpenCV's arrays come as raw dumps, BGR turned to RGB); both
	 * sit on libjpeg-turbo and libpng, so the bound is 1 level (measured: 0) */
	struct catacal_image a, b;
	struct catacal_diag d;
	char *out, *raw;
	size_t len, i;
	int rc, worst;

	ck_assert_int_eq(catacal_image_alloc(&a, CATACAL_PIXFMT_RGB24, 96, 64), CATACAL_OK);
	fill_smooth(&a);
	ck_assert_int_eq(catacal_image_write(tu_tmp("ours.png"), &a, 0, &d), CATACAL_OK);
	ck_assert_int_eq(catacal_image_write(tu_tmp("ours.jpg"), &a, 90, &d), CATACAL_OK);
	rc = tu_run(&out,
	            "cd '%s' && %s -c \"import cv2, numpy as np\n"
	            "y, x = np.mgrid[0:64, 0:96]\n"
	            "c = np.dstack([(x * 3) %% 256, (y * 4) %% 256, ((x + y) * 2) %% 256])\n"
	            "c = cv2.GaussianBlur(c.astype(np.uint8), (5, 5), 1.5)\n"
	            "cv2.imwrite('prog.jpg', c, [cv2.IMWRITE_JPEG_PROGRESSIVE, 1, "
	            "cv2.IMWRITE_JPEG_QUALITY, 80])\n"
	            "cv2.imwrite('base.jpg', c, [cv2.IMWRITE_JPEG_QUALITY, 70])\n"
	            "cv2.imwrite('g16.png', ((x * 677 + y * 1031) %% 65536).astype(np.uint16))\n"
	            "cv2.imwrite('rgba.png', np.dstack([c, (x %% 256).astype(np.uint8)]))\n"
	            "def dump(name, a): open(name, 'wb').write(np.ascontiguousarray(a).tobytes())\n"
	            "for f in ('prog.jpg', 'base.jpg', 'ours.jpg'):\n"
	            "    dump(f + '.rgb', cv2.imread(f, cv2.IMREAD_COLOR)[:, :, ::-1])\n"
	            "    dump(f + '.y', cv2.imread(f, cv2.IMREAD_GRAYSCALE))\n"
	            "dump('g16.png.raw', cv2.imread('g16.png', cv2.IMREAD_UNCHANGED).astype('=u2'))\n"
	            "dump('rgba.png.rgb', cv2.imread('rgba.png', cv2.IMREAD_UNCHANGED)[:, :, 2::-1])\n"
	            "dump('ours.png.rgb', cv2.imread('ours.png', cv2.IMREAD_UNCHANGED)[:, :, ::-1])\"",
	            tu_tmpdir(), CATACAL_PYTHON);
	if (rc != 0) {
		printf("t_opencv_interop: %s has no cv2 (%s), skipped\n", CATACAL_PYTHON, out);
		free(out);
		catacal_image_free(&a);
		return;
	}
	free(out);
	/* JPEGs: the colour decoding and the gray one (the Y channel) against OpenCV's */
	for (i = 0; i < 3; i++) {
		static const char *names[] = {"prog.jpg", "base.jpg", "ours.jpg"};
		char f[64];

		ck_assert_int_eq(catacal_image_read(tu_tmp(names[i]), CATACAL_WANT_RGB24, 0, &b, &d),
		                 CATACAL_OK);
		snprintf(f, sizeof f, "%s.rgb", names[i]);
		raw = tu_read_file(tu_tmp(f), &len);
		ck_assert_ptr_nonnull(raw);
		ck_assert_uint_eq(len, (size_t)b.width * (size_t)b.height * 3u);
		worst = max_diff_packed(&b, (const uint8_t *)raw, (size_t)b.width * 3u);
		printf("opencv: %s as RGB24: largest difference %d\n", names[i], worst);
		ck_assert_int_le(worst, 1);
		free(raw);
		catacal_image_free(&b);
		ck_assert_int_eq(catacal_image_read(tu_tmp(names[i]), CATACAL_WANT_GREY8, 0, &b, &d),
		                 CATACAL_OK);
		snprintf(f, sizeof f, "%s.y", names[i]);
		raw = tu_read_file(tu_tmp(f), &len);
		ck_assert_ptr_nonnull(raw);
		worst = max_diff_packed(&b, (const uint8_t *)raw, (size_t)b.width);
		printf("opencv: %s as GREY8: largest difference %d\n", names[i], worst);
		ck_assert_int_le(worst, 1);
		free(raw);
		catacal_image_free(&b);
	}
	/* PNGs: exact */
	ck_assert_int_eq(catacal_image_read(tu_tmp("g16.png"), CATACAL_WANT_ANY, 0, &b, &d), 0);
	ck_assert_int_eq(b.format, CATACAL_PIXFMT_GREY16);
	raw = tu_read_file(tu_tmp("g16.png.raw"), &len);
	ck_assert_ptr_nonnull(raw);
	ck_assert_uint_eq(len, catacal_image_bytes(&b));
	ck_assert_mem_eq(b.data, raw, len);
	free(raw);
	catacal_image_free(&b);
	ck_assert_int_eq(catacal_image_read(tu_tmp("rgba.png"), CATACAL_WANT_ANY, 0, &b, &d), 0);
	raw = tu_read_file(tu_tmp("rgba.png.rgb"), &len);
	ck_assert_ptr_nonnull(raw);
	ck_assert_int_eq(max_diff_packed(&b, (const uint8_t *)raw, (size_t)b.width * 3u), 0);
	free(raw);
	catacal_image_free(&b);
	raw = tu_read_file(tu_tmp("ours.png.rgb"), &len);
	ck_assert_ptr_nonnull(raw);
	ck_assert_int_eq(max_diff_packed(&a, (const uint8_t *)raw, (size_t)a.width * 3u), 0);
	free(raw);
	catacal_image_free(&a);
}
END_TEST

/* ---- the tools --------------------------------------------------------------------- */

static enum catacal_filetype file_type(const char *path)
{
	size_t len;
	char *b = tu_read_file(path, &len);
	enum catacal_filetype t = b ? catacal_filetype_of_data(b, len) : CATACAL_FILETYPE_UNKNOWN;

	free(b);
	return t;
}

START_TEST(t_tools_formats)
{
	/* catacal-calib reads a PNG and writes its overlay as the extension says;
	 * catacal-unwarp reads a JPEG and writes PNG, JPEG or PGM by the extension, and refuses
	 * an unknown extension without writing anything (it used to write PGM bytes into
	 * x.png) */
	struct catacal_image img;
	struct catacal_diag d;
	char *out;
	int rc;

	ck_assert_int_eq(catacal_image_read(TOP "/data/paper-320x240.pgm", CATACAL_WANT_GREY8, 0,
	                                    &img, &d),
	                 CATACAL_OK);
	ck_assert_int_eq(catacal_image_write(tu_tmp("cam.png"), &img, 0, &d), CATACAL_OK);
	ck_assert_int_eq(catacal_image_write(tu_tmp("cam.jpg"), &img, 75, &d), CATACAL_OK);
	catacal_image_free(&img);
	rc = tu_run(&out,
	            "'%s/bin/catacal-calib' -q --pattern '%s/data/paper.pattern' '%s' -o '%s' "
	            "--overlay '%s' && '%s/bin/catacal-lut' '%s' --view pano --height 60 -o '%s'",
	            BUILD_DIR, TOP, tu_tmp("cam.png"), tu_tmp("cam.params"), tu_tmp("ov.png"),
	            BUILD_DIR, tu_tmp("cam.params"), tu_tmp("pano.lut"));
	ck_assert_msg(rc == 0, "%s", out);
	free(out);
	ck_assert_int_eq(file_type(tu_tmp("ov.png")), CATACAL_FILETYPE_PNG);
	rc = tu_run(&out, "'%s/bin/catacal-calib' -q --pattern '%s/data/paper.pattern' '%s' -o '%s' "
	                  "--overlay '%s'",
	            BUILD_DIR, TOP, tu_tmp("cam.jpg"), tu_tmp("cam2.params"), tu_tmp("ov.jpg"));
	ck_assert_msg(rc == 0, "%s", out);
	free(out);
	ck_assert_int_eq(file_type(tu_tmp("ov.jpg")), CATACAL_FILETYPE_JPEG);

	/* (tu_tmp() keeps 8 names at a time: the shell expands the directory instead) */
	rc = tu_run(&out, "cd '%s' && B='%s/bin' && $B/catacal-unwarp pano.lut cam.jpg -o p.png && "
	                  "$B/catacal-unwarp pano.lut cam.jpg -o p.jpeg && "
	                  "$B/catacal-unwarp pano.lut cam.jpg -o p.pgm",
	            tu_tmpdir(), BUILD_DIR);
	ck_assert_msg(rc == 0, "%s", out);
	free(out);
	ck_assert_int_eq(file_type(tu_tmp("p.png")), CATACAL_FILETYPE_PNG);
	ck_assert_int_eq(file_type(tu_tmp("p.jpeg")), CATACAL_FILETYPE_JPEG);
	ck_assert_int_eq(file_type(tu_tmp("p.pgm")), CATACAL_FILETYPE_PNM);
	rc = tu_run(&out, "'%s/bin/catacal-unwarp' '%s' '%s' -o '%s'", BUILD_DIR,
	            tu_tmp("pano.lut"), tu_tmp("cam.jpg"), tu_tmp("p.tif"));
	ck_assert_int_ne(rc, 0);
	ck_assert_msg(strstr(out, "p.tif") && strstr(out, "unknown image file extension"), "%s",
	              out);
	free(out);
	ck_assert_int_ne(access(tu_tmp("p.tif"), F_OK), 0);
}
END_TEST

Suite *catacal_suite_imageio(void);
Suite *catacal_suite_imageio(void)
{
	Suite *s = suite_create("imageio");
	TCase *tc = tu_tcase("jpeg", 20);

	tcase_add_test(tc, t_jpeg_round_trip);
	tcase_add_test(tc, t_jpeg_quality);
	tcase_add_test(tc, t_jpeg_want);
	tcase_add_test(tc, t_jpeg_encode_refuses);
	tcase_add_test(tc, t_jpeg_damaged);
	suite_add_tcase(s, tc);
	tc = tu_tcase("png", 30);
	tcase_add_test(tc, t_png_variants);
	tcase_add_test(tc, t_png_round_trip);
	tcase_add_test(tc, t_png_damaged);
	suite_add_tcase(s, tc);
	tc = tu_tcase("files", 30);
	tcase_add_test(tc, t_read_by_content);
	tcase_add_test(tc, t_write_by_name);
	tcase_add_test(tc, t_read_stream);
	suite_add_tcase(s, tc);
	tc = tu_tcase("detect", 60);
	tcase_add_test(tc, t_detect_png_jpeg);
	suite_add_tcase(s, tc);
	tc = tu_tcase("opencv", 60);
	tcase_add_test(tc, t_opencv_interop);
	suite_add_tcase(s, tc);
	tc = tu_tcase("tools", 60);
	tcase_add_test(tc, t_tools_formats);
	suite_add_tcase(s, tc);
	tc = tu_tcase("pnm", 30);
	tcase_add_test(tc, t_pnm_peak_memory);
	tcase_add_test(tc, t_pnm_stream_windows);
	suite_add_tcase(s, tc);
	return s;
}
