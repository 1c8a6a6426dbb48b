/*
 * Image files as people have them: JPEG (libjpeg-turbo) in memory, round trips with a
 * measured error, the chroma subsampling written into the frame header, and damaged or
 * oversized streams refused with their own code.
 */
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "catacal/image.h"
#include "catacal/imageio.h"
#include "testutil.h"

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
		ck_assert_msg(rc == CATACAL_E_CORRUPT || rc == CATACAL_E_IMAGE_SIZE, "%d %s", rc,
		              d.msg);
		printf("jpeg height 0: %s\n", d.msg);
		memcpy(c, j, len);
		c[sof + 7] = 0x40, c[sof + 8] = 0x01; /* width 16385 */
		ck_assert_int_eq(catacal_jpeg_decode(c, len, CATACAL_WANT_ANY, 0, "w.jpg", &img, &d),
		                 CATACAL_E_IMAGE_SIZE);
		ck_assert(strstr(d.msg, "16385x48") != NULL);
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
	tc = tu_tcase("pnm", 30);
	tcase_add_test(tc, t_pnm_peak_memory);
	tcase_add_test(tc, t_pnm_stream_windows);
	suite_add_tcase(s, tc);
	return s;
}
