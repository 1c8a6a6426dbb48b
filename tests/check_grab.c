/*
 * The grabber without a device: format negotiation, the luma of each pixel format, frame
 * averaging (rounding, the 16-bit accumulator's limits, the noise it removes), MJPEG
 * decoding through the library's JPEG reader against OpenCV, catacal-grab's command line, and the
 * failures that need no camera (no such node, not a V4L2 node). The grabber against a
 * real driver is `make check-vm` (tests/vm/).
 */
#include <errno.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <linux/videodev2.h>

#include "../src/host/grab_mjpeg.h"
#include "catacal/grab.h"
#include "catacal/rng.h"
#include "grab_args.h"
#include "testutil.h"

/* ---- format negotiation ------------------------------------------------------------- */

#define F_GREY V4L2_PIX_FMT_GREY
#define F_YUYV V4L2_PIX_FMT_YUYV
#define F_RGB3 V4L2_PIX_FMT_RGB24
#define F_BGR3 V4L2_PIX_FMT_BGR24
#define F_MJPG V4L2_PIX_FMT_MJPEG
#define F_JPEG V4L2_PIX_FMT_JPEG
#define F_NV12 V4L2_PIX_FMT_NV12
#define F_UYVY V4L2_PIX_FMT_UYVY

START_TEST(t_choose_format)
{
	static const struct {
		enum catacal_grab_format want;
		uint32_t offered[4];
		int n;
		int rc;
		uint32_t chosen;
	} cases[] = {
		/* AUTO prefers GREY, YUYV, RGB24, MJPEG whatever the device's order */
		{CATACAL_GRAB_AUTO, {F_YUYV, F_GREY}, 2, CATACAL_OK, F_GREY},
		{CATACAL_GRAB_AUTO, {F_MJPG, F_YUYV}, 2, CATACAL_OK, F_YUYV},
		{CATACAL_GRAB_AUTO, {F_MJPG, F_BGR3, F_RGB3}, 3, CATACAL_OK, F_RGB3},
		{CATACAL_GRAB_AUTO, {F_NV12, F_MJPG}, 2, CATACAL_OK, F_MJPG},
		{CATACAL_GRAB_AUTO, {F_JPEG}, 1, CATACAL_OK, F_JPEG},
		{CATACAL_GRAB_AUTO, {F_NV12, F_UYVY, F_BGR3}, 3, CATACAL_E_GRAB_FORMAT, 0},
		{CATACAL_GRAB_AUTO, {0}, 0, CATACAL_E_GRAB_FORMAT, 0},
		/* an explicit request is taken only when offered */
		{CATACAL_GRAB_GREY, {F_YUYV, F_MJPG}, 2, CATACAL_E_GRAB_FORMAT, 0},
		{CATACAL_GRAB_YUYV, {F_GREY, F_YUYV}, 2, CATACAL_OK, F_YUYV},
		{CATACAL_GRAB_RGB24, {F_BGR3}, 1, CATACAL_E_GRAB_FORMAT, 0},
		{CATACAL_GRAB_RGB24, {F_BGR3, F_RGB3}, 2, CATACAL_OK, F_RGB3},
		{CATACAL_GRAB_MJPEG, {F_YUYV, F_JPEG}, 2, CATACAL_OK, F_JPEG},
		{CATACAL_GRAB_MJPEG, {F_MJPG, F_JPEG}, 2, CATACAL_OK, F_MJPG},
		{CATACAL_GRAB_MJPEG, {F_GREY, F_YUYV}, 2, CATACAL_E_GRAB_FORMAT, 0},
	};
	size_t i;

	for (i = 0; i < sizeof cases / sizeof cases[0]; i++) {
		uint32_t got = 0;
		int rc = catacal_grab_choose_format(cases[i].want, cases[i].offered, cases[i].n, &got);

		ck_assert_msg(rc == cases[i].rc, "case %zu: rc %d, expected %d", i, rc, cases[i].rc);
		if (rc == CATACAL_OK)
			ck_assert_msg(got == cases[i].chosen, "case %zu: chose %08x", i, (unsigned)got);
	}
	ck_assert_int_eq(catacal_grab_choose_format(CATACAL_GRAB_AUTO, NULL, 1, &(uint32_t){0}),
	                 CATACAL_E_INVAL);
	ck_assert_int_eq(catacal_grab_choose_format(CATACAL_GRAB_AUTO, cases[0].offered, -1,
	                                            &(uint32_t){0}),
	                 CATACAL_E_INVAL);
	ck_assert_int_eq(catacal_grab_choose_format((enum catacal_grab_format)9, cases[0].offered,
	                                            2, &(uint32_t){0}),
	                 CATACAL_E_INVAL);
	ck_assert_int_eq(catacal_grab_choose_format(CATACAL_GRAB_AUTO, cases[0].offered, 2, NULL),
	                 CATACAL_E_INVAL);
}
END_TEST

START_TEST(t_format_names)
{
	static const struct {
		const char *name;
		int rc;
		enum catacal_grab_format f;
	} cases[] = {
		{"grey", CATACAL_OK, CATACAL_GRAB_GREY},   {"GRAY", CATACAL_OK, CATACAL_GRAB_GREY},
		{"yuyv", CATACAL_OK, CATACAL_GRAB_YUYV},   {"rgb", CATACAL_OK, CATACAL_GRAB_RGB24},
		{"RGB24", CATACAL_OK, CATACAL_GRAB_RGB24}, {"mjpeg", CATACAL_OK, CATACAL_GRAB_MJPEG},
		{"jpeg", CATACAL_OK, CATACAL_GRAB_MJPEG},  {"auto", CATACAL_OK, CATACAL_GRAB_AUTO},
		{"nv12", CATACAL_E_INVAL, 0},              {"", CATACAL_E_INVAL, 0},
		{"grey ", CATACAL_E_INVAL, 0},
	};
	enum catacal_grab_format f;
	size_t i;

	for (i = 0; i < sizeof cases / sizeof cases[0]; i++) {
		f = (enum catacal_grab_format)77;
		ck_assert_int_eq(catacal_grab_format_parse(cases[i].name, &f), cases[i].rc);
		if (cases[i].rc == CATACAL_OK) {
			ck_assert_int_eq(f, cases[i].f);
			/* every name given back parses to the same format */
			ck_assert_int_eq(catacal_grab_format_parse(catacal_grab_format_name(f), &f),
			                 CATACAL_OK);
			ck_assert_int_eq(f, cases[i].f);
		}
	}
	ck_assert_ptr_null(catacal_grab_format_name((enum catacal_grab_format)5));
	ck_assert_int_eq(catacal_grab_format_parse(NULL, &f), CATACAL_E_INVAL);
}
END_TEST

START_TEST(t_options)
{
	struct catacal_grab_options o, d;
	struct catacal_diag diag;
	static const struct {
		int width, height, buffers, skip;
		double timeout;
		const char *word; /* in the message */
	} bad[] = {
		{640, 0, 4, 5, 2, "size"},     {-1, -1, 4, 5, 2, "size"},
		{16385, 480, 4, 5, 2, "size"}, {640, 480, 1, 5, 2, "buffers"},
		{640, 480, 33, 5, 2, "buffers"}, {640, 480, 4, -1, 2, "skip"},
		{640, 480, 4, 10001, 2, "skip"}, {640, 480, 4, 5, 0, "timeout"},
		{640, 480, 4, 5, 3601, "timeout"}, {640, 480, 4, 5, NAN, "timeout"},
	};
	size_t i;

	catacal_grab_options_default(&d);
	ck_assert_int_eq(d.width, 0);
	ck_assert_int_eq(d.height, 0);
	ck_assert_int_eq(d.format, CATACAL_GRAB_AUTO);
	ck_assert_int_eq(d.buffers, 4);
	ck_assert_int_eq(d.skip, 5);
	ck_assert(d.timeout_s == 2.0);
	ck_assert_int_eq(catacal_grab_options_check(&d, &diag), CATACAL_OK);
	for (i = 0; i < sizeof bad / sizeof bad[0]; i++) {
		o = d;
		o.width = bad[i].width;
		o.height = bad[i].height;
		o.buffers = bad[i].buffers;
		o.skip = bad[i].skip;
		o.timeout_s = bad[i].timeout;
		ck_assert_int_eq(catacal_grab_options_check(&o, &diag), CATACAL_E_INVAL);
		ck_assert_msg(strstr(diag.msg, bad[i].word), "case %zu: '%s'", i, diag.msg);
	}
	o = d;
	o.format = (enum catacal_grab_format)12;
	ck_assert_int_eq(catacal_grab_options_check(&o, NULL), CATACAL_E_INVAL);
	ck_assert_int_eq(catacal_grab_options_check(NULL, NULL), CATACAL_E_INVAL);
}
END_TEST

/* ---- luma of each format, averaging --------------------------------------------------- */

/* One GREY16 accumulator view over @p acc. */
static void acc_view(struct catacal_image *v, uint16_t *acc, int w, int h)
{
	ck_assert_int_eq(catacal_image_view(v, CATACAL_PIXFMT_GREY16, w, h, 0, acc), CATACAL_OK);
}

START_TEST(t_yuyv_to_grey)
{
	/* 256 x 2 YUYV with a padded stride: every Y value, chroma set to confuse */
	enum { W = 256, H = 2, STRIDE = 2 * W + 6 };
	uint8_t yuyv[STRIDE * H], grey[W * H];
	uint16_t acc[W * H];
	struct catacal_image src, dst, a;
	int x, y;

	memset(yuyv, 0xee, sizeof yuyv);
	for (y = 0; y < H; y++)
		for (x = 0; x < W; x++) {
			yuyv[y * STRIDE + 2 * x] = (uint8_t)(y ? 255 - x : x);
			yuyv[y * STRIDE + 2 * x + 1] = (uint8_t)(x * 37 + 11); /* U, V */
		}
	ck_assert_int_eq(catacal_image_view(&src, CATACAL_PIXFMT_YUYV, W, H, STRIDE, yuyv),
	                 CATACAL_OK);
	ck_assert_int_eq(catacal_image_view(&dst, CATACAL_PIXFMT_GREY8, W, H, 0, grey), CATACAL_OK);

	/* the grabber's grey path (catacal_image_convert) and its averaging path agree with the
	 * Y samples, exactly */
	ck_assert_int_eq(catacal_image_convert(&src, 0, &dst), CATACAL_OK);
	memset(acc, 0, sizeof acc);
	acc_view(&a, acc, W, H);
	ck_assert_int_eq(catacal_grab_accumulate(&a, &src), CATACAL_OK);
	for (y = 0; y < H; y++)
		for (x = 0; x < W; x++) {
			unsigned want = (unsigned)(y ? 255 - x : x);

			ck_assert_uint_eq(grey[y * W + x], want);
			ck_assert_uint_eq(acc[y * W + x], want);
		}
}
END_TEST

START_TEST(t_rgb_luma)
{
	/* the accumulator's RGB luma is catacal_image_convert's, for random pixels */
	enum { W = 64, H = 64 };
	uint8_t rgb[W * H * 3], grey[W * H];
	uint16_t acc[W * H];
	struct catacal_image src, dst, a;
	struct catacal_rng r;
	int i;

	catacal_rng_seed(&r, 5);
	for (i = 0; i < W * H * 3; i++)
		rgb[i] = (uint8_t)catacal_rng_below(&r, 256);
	rgb[0] = rgb[1] = rgb[2] = 255; /* white stays 255 */
	ck_assert_int_eq(catacal_image_view(&src, CATACAL_PIXFMT_RGB24, W, H, 0, rgb), CATACAL_OK);
	ck_assert_int_eq(catacal_image_view(&dst, CATACAL_PIXFMT_GREY8, W, H, 0, grey), CATACAL_OK);
	ck_assert_int_eq(catacal_image_convert(&src, 0, &dst), CATACAL_OK);
	memset(acc, 0, sizeof acc);
	acc_view(&a, acc, W, H);
	ck_assert_int_eq(catacal_grab_accumulate(&a, &src), CATACAL_OK);
	for (i = 0; i < W * H; i++)
		ck_assert_uint_eq(acc[i], grey[i]);
	ck_assert_uint_eq(acc[0], 255);
}
END_TEST

START_TEST(t_mean_rounding)
{
	/* exhaustive: for every count 1 .. 257 and every sum 0 .. 255 count the mean is the
	 * nearest integer, halves to even (rint in the default rounding mode; sum / count is
	 * exact at the halves and at least 1 / 514 away from them otherwise) */
	enum { W = 256, H = 256 };
	static uint16_t acc[W * H];
	static uint8_t out[W * H];
	struct catacal_image a, o;
	int count, s;
	long checked = 0;

	acc_view(&a, acc, W, H);
	ck_assert_int_eq(catacal_image_view(&o, CATACAL_PIXFMT_GREY8, W, H, 0, out), CATACAL_OK);
	for (count = 1; count <= CATACAL_GRAB_MAX_AVERAGE; count++) {
		int top = 255 * count;

		for (s = 0; s < W * H; s++)
			acc[s] = (uint16_t)(s <= top ? s : 0);
		ck_assert_int_eq(catacal_grab_mean(&a, count, &o), CATACAL_OK);
		for (s = 0; s <= top; s++) {
			int want = (int)rint((double)s / count);

			if (out[s] != want)
				ck_abort_msg("count %d, sum %d: mean %u, expected %d", count, s, out[s],
				             want);
			checked++;
		}
	}
	ck_assert_int_eq(checked, 255L * 257 * 258 / 2 + 257);
	/* halves go to the even neighbour, explicitly */
	memset(acc, 0, sizeof acc);
	acc[0] = 1;
	acc[1] = 3;
	acc[2] = 5;
	ck_assert_int_eq(catacal_grab_mean(&a, 2, &o), CATACAL_OK);
	ck_assert_uint_eq(out[0], 0); /* 0.5 */
	ck_assert_uint_eq(out[1], 2); /* 1.5 */
	ck_assert_uint_eq(out[2], 2); /* 2.5 */
}
END_TEST

START_TEST(t_accumulator_limits)
{
	/* 257 frames of 255 fill 16 bits exactly; the 258th is refused and changes nothing */
	enum { W = 8, H = 3, STRIDE = 11 };
	uint8_t frame[STRIDE * H], out[W * H];
	uint16_t acc[W * H], before[W * H];
	struct catacal_image f, a, o;
	int i;

	memset(frame, 255, sizeof frame);
	frame[5] = 0; /* one pixel that never overflows */
	ck_assert_int_eq(catacal_image_view(&f, CATACAL_PIXFMT_GREY8, W, H, STRIDE, frame),
	                 CATACAL_OK);
	ck_assert_int_eq(catacal_image_view(&o, CATACAL_PIXFMT_GREY8, W, H, 0, out), CATACAL_OK);
	memset(acc, 0, sizeof acc);
	acc_view(&a, acc, W, H);
	for (i = 0; i < CATACAL_GRAB_MAX_AVERAGE; i++)
		ck_assert_int_eq(catacal_grab_accumulate(&a, &f), CATACAL_OK);
	ck_assert_uint_eq(acc[0], 65535);
	ck_assert_uint_eq(acc[5], 0);
	memcpy(before, acc, sizeof acc);
	ck_assert_int_eq(catacal_grab_accumulate(&a, &f), CATACAL_E_OVERFLOW);
	ck_assert_mem_eq(acc, before, sizeof acc);
	ck_assert_int_eq(catacal_grab_mean(&a, CATACAL_GRAB_MAX_AVERAGE, &o), CATACAL_OK);
	ck_assert_uint_eq(out[0], 255);
	ck_assert_uint_eq(out[5], 0);

	/* counts outside 1 .. 257, and sums no count of frames can make */
	ck_assert_int_eq(catacal_grab_mean(&a, 0, &o), CATACAL_E_INVAL);
	ck_assert_int_eq(catacal_grab_mean(&a, CATACAL_GRAB_MAX_AVERAGE + 1, &o), CATACAL_E_INVAL);
	ck_assert_int_eq(catacal_grab_mean(&a, 256, &o), CATACAL_E_RANGE); /* 65535 > 256 x 255 */
	ck_assert_int_eq(catacal_grab_average(NULL, CATACAL_GRAB_MAX_AVERAGE + 1, &o, NULL),
	                 CATACAL_E_INVAL);
}
END_TEST

START_TEST(t_average_errors)
{
	uint8_t g[16], rgb[48];
	uint16_t acc[16];
	struct catacal_image f, a, o, bad;

	ck_assert_int_eq(catacal_image_view(&f, CATACAL_PIXFMT_GREY8, 4, 4, 0, g), CATACAL_OK);
	ck_assert_int_eq(catacal_image_view(&o, CATACAL_PIXFMT_GREY8, 4, 4, 0, g), CATACAL_OK);
	acc_view(&a, acc, 4, 4);
	ck_assert_int_eq(catacal_grab_accumulate(NULL, &f), CATACAL_E_INVAL);
	ck_assert_int_eq(catacal_grab_accumulate(&a, NULL), CATACAL_E_INVAL);
	/* the accumulator must be GREY16, the frame GREY8, YUYV or RGB24 */
	ck_assert_int_eq(catacal_grab_accumulate(&f, &f), CATACAL_E_IMAGE_FORMAT);
	ck_assert_int_eq(catacal_grab_accumulate(&a, &a), CATACAL_E_IMAGE_FORMAT);
	ck_assert_int_eq(catacal_grab_mean(&a, 1, &a), CATACAL_E_IMAGE_FORMAT);
	/* sizes must match */
	ck_assert_int_eq(catacal_image_view(&bad, CATACAL_PIXFMT_RGB24, 4, 3, 0, rgb), CATACAL_OK);
	ck_assert_int_eq(catacal_grab_accumulate(&a, &bad), CATACAL_E_IMAGE_SIZE);
	ck_assert_int_eq(catacal_image_view(&bad, CATACAL_PIXFMT_GREY8, 3, 4, 0, g), CATACAL_OK);
	ck_assert_int_eq(catacal_grab_mean(&a, 1, &bad), CATACAL_E_IMAGE_SIZE);
	/* a broken view */
	bad = f;
	bad.stride = 2;
	ck_assert_int_eq(catacal_grab_accumulate(&a, &bad), CATACAL_E_IMAGE);
	bad = f;
	bad.data = NULL;
	ck_assert_int_eq(catacal_grab_mean(&a, 1, &bad), CATACAL_E_INVAL);
}
END_TEST

START_TEST(t_average_cuts_noise)
{
	/* frames of a constant 100 plus Gaussian noise sigma 8, rounded: the standard
	 * deviation of the mean of M frames is sqrt(64 / M + 1/12) (the rounding of the mean
	 * adds 1/12 of a level squared), and the mean stays 100: rounding halves to even
	 * has no bias (halves up would add 1/8 of a level at M = 4) */
	enum { W = 320, H = 240 };
	static uint8_t frame[W * H], out[W * H];
	static uint16_t acc[W * H];
	static const int counts[] = {1, 4, 16, 64};
	struct catacal_image f, a, o;
	struct catacal_rng r;
	size_t c;
	int i, k;

	catacal_rng_seed(&r, 42);
	ck_assert_int_eq(catacal_image_view(&f, CATACAL_PIXFMT_GREY8, W, H, 0, frame), CATACAL_OK);
	ck_assert_int_eq(catacal_image_view(&o, CATACAL_PIXFMT_GREY8, W, H, 0, out), CATACAL_OK);
	acc_view(&a, acc, W, H);
	for (c = 0; c < sizeof counts / sizeof counts[0]; c++) {
		double sum = 0, sum2 = 0, mean, sd, want = sqrt(64.0 / counts[c] + 1.0 / 12);

		memset(acc, 0, sizeof acc);
		for (k = 0; k < counts[c]; k++) {
			for (i = 0; i < W * H; i++)
				frame[i] = (uint8_t)lround(100 + 8 * catacal_rng_normal(&r));
			ck_assert_int_eq(catacal_grab_accumulate(&a, &f), CATACAL_OK);
		}
		ck_assert_int_eq(catacal_grab_mean(&a, counts[c], &o), CATACAL_OK);
		for (i = 0; i < W * H; i++) {
			sum += out[i];
			sum2 += (double)out[i] * out[i];
		}
		mean = sum / (W * H);
		sd = sqrt(sum2 / (W * H) - mean * mean);
		printf("average of %2d frames (sigma 8): sd %.3f, expected %.3f, mean %.3f\n",
		       counts[c], sd, want, mean);
		/* 76800 pixels: the sd estimate is good to 0.3 %; 3 % allows for the
		 * non-Gaussian rounding at M = 64 */
		ck_assert_msg(fabs(sd / want - 1) < 0.03, "M = %d: sd %.3f, expected %.3f", counts[c],
		              sd, want);
		ck_assert_msg(fabs(mean - 100) < 0.03, "M = %d: mean %.3f", counts[c], mean);
	}
}
END_TEST

/* ---- MJPEG through the library's JPEG reader ---------------------------------------- */

START_TEST(t_mjpeg_decode)
{
	/* a colour JPEG written by OpenCV; the grabber's MJPEG path must give the luma that
	 * OpenCV's own grayscale decoding gives (both are libjpeg: exactly, in practice) */
	const char *jpg = tu_tmp("t.jpg"), *luma = tu_tmp("t.y");
	uint8_t *src, *want, *dst, *cut;
	size_t len, wlen, dsize, i;
	char why[128];
	char *out;
	int rc, worst = 0;

	rc = tu_run(&out,
	            "%s -c \"import cv2, numpy as np\n"
	            "y, x = np.mgrid[0:144, 0:176]\n"
	            "img = np.dstack([(x * 3) %% 256, (y * 2) %% 256, ((x + y) * 5) %% 256])\n"
	            "img = cv2.GaussianBlur(img.astype(np.uint8), (7, 7), 2)\n"
	            "cv2.imwrite('%s', img, [cv2.IMWRITE_JPEG_QUALITY, 90])\n"
	            "open('%s', 'wb').write(cv2.imread('%s', cv2.IMREAD_GRAYSCALE).tobytes())\"",
	            CATACAL_PYTHON, jpg, luma, jpg);
	if (rc != 0) {
		printf("t_mjpeg_decode: %s has no cv2 (%s), skipped\n", CATACAL_PYTHON, out);
		free(out);
		return;
	}
	free(out);
	src = (uint8_t *)tu_read_file(jpg, &len);
	want = (uint8_t *)tu_read_file(luma, &wlen);
	ck_assert_ptr_nonnull(src);
	ck_assert_ptr_nonnull(want);
	ck_assert_uint_eq(wlen, 176 * 144);

	dsize = catacal__grab_mjpeg_bytes(176, 144);
	dst = malloc(dsize);
	ck_assert_ptr_nonnull(dst);
	rc = catacal__grab_mjpeg_decode(176, 144, src, len, dst, dsize, why, sizeof why);
	ck_assert_msg(rc == 0, "decode failed: %s", why);
	for (i = 0; i < wlen; i++) {
		int d = abs((int)dst[i] - (int)want[i]);

		worst = d > worst ? d : worst;
	}
	printf("mjpeg: 176x144 luma against OpenCV's decoding: largest difference %d\n", worst);
	ck_assert_int_le(worst, 1);

	/* the same frame padded with zeros after its end-of-image marker still decodes */
	cut = calloc(1, len + 100);
	ck_assert_ptr_nonnull(cut);
	memcpy(cut, src, len);
	ck_assert_int_eq(catacal__grab_mjpeg_decode(176, 144, cut, len + 100, dst, dsize, why,
	                                           sizeof why),
	                 0);
	/* cut short: no end-of-image marker, refused (libjpeg alone would pad it with gray) */
	ck_assert_int_eq(catacal__grab_mjpeg_decode(176, 144, src, len / 2, dst, dsize, why,
	                                           sizeof why),
	                 -1);
	ck_assert_msg(strstr(why, "end-of-image"), "%s", why);
	/* not a JPEG */
	memset(cut, 0x55, 200);
	ck_assert_int_eq(catacal__grab_mjpeg_decode(176, 144, cut, 200, dst, dsize, why,
	                                           sizeof why),
	                 -1);
	ck_assert_msg(strstr(why, "start-of-image"), "%s", why);
	/* a JPEG start and end with garbage between: libjpeg's own error comes back */
	cut[0] = 0xff, cut[1] = 0xd8, cut[198] = 0xff, cut[199] = 0xd9;
	ck_assert_int_eq(catacal__grab_mjpeg_decode(176, 144, cut, 200, dst, dsize, why,
	                                           sizeof why),
	                 -1);
	ck_assert_msg(why[0], "no reason given");
	/* a destination too small */
	ck_assert_int_eq(catacal__grab_mjpeg_decode(176, 144, src, len, dst, dsize - 20, why,
	                                           sizeof why),
	                 -1);
	/* a frame of another size than the stream's */
	ck_assert_int_eq(catacal__grab_mjpeg_decode(160, 144, src, len, dst, dsize, why, sizeof why),
	                 -1);
	ck_assert_msg(strstr(why, "176x144"), "%s", why);
	/* an end-of-image marker, but a stretch of the entropy-coded data lost in between (a
	 * dropped USB packet): refused, not decoded with gray blocks */
	{
		size_t gap = len / 3, k;

		free(cut);
		cut = malloc(len);
		ck_assert_ptr_nonnull(cut);
		memcpy(cut, src, len / 2);
		memcpy(cut + len / 2, src + len / 2 + gap, len - len / 2 - gap);
		ck_assert_int_eq(catacal__grab_mjpeg_decode(176, 144, cut, len - gap, dst, dsize, why,
		                                           sizeof why),
		                 -1);
		ck_assert_msg(strstr(why, "JPEG"), "%s", why);
		/* most webcams leave out the Huffman tables (DHT) when they are the standard ones:
		 * the same frame without them decodes to the same luma */
		memcpy(cut, src, len);
		for (i = 2, k = 2; i + 4 <= len;) {
			size_t seg = (size_t)src[i + 2] << 8 | src[i + 3];

			if (src[i] != 0xff || src[i + 1] == 0xda)
				break; /* the scan: copy the rest as it is */
			if (src[i + 1] != 0xc4) {
				memcpy(cut + k, src + i, seg + 2);
				k += seg + 2;
			}
			i += seg + 2;
		}
		ck_assert_uint_lt(k, i); /* some table was there and is gone */
		memcpy(cut + k, src + i, len - i);
		ck_assert_int_eq(catacal__grab_mjpeg_decode(176, 144, cut, k + len - i, dst, dsize, why,
		                                           sizeof why),
		                 0);
		for (i = 0, worst = 0; i < wlen; i++) {
			int d = abs((int)dst[i] - (int)want[i]);

			worst = d > worst ? d : worst;
		}
		ck_assert_int_le(worst, 1);
	}
	free(cut);
	free(dst);
	free(src);
	free(want);
}
END_TEST

/* ---- catacal-grab's command line ---------------------------------------------------- */

/* Split a command line on spaces into argv (at most 64 words) and parse it. */
static enum grab_args_result parse(const char *line, struct grab_config *cfg, char *err)
{
	static char buf[512];
	char *argv[65], *save = NULL, *w;
	int argc = 0;

	snprintf(buf, sizeof buf, "catacal-grab %s", line);
	for (w = strtok_r(buf, " ", &save); w && argc < 64; w = strtok_r(NULL, " ", &save))
		argv[argc++] = w;
	argv[argc] = NULL;
	err[0] = '\0';
	return grab_parse_args(argc, argv, cfg, err, 200);
}

START_TEST(t_args)
{
	struct grab_config cfg;
	char err[200];

	/* defaults */
	ck_assert_int_eq(parse("-o out.pgm", &cfg, err), GRAB_ARGS_RUN);
	ck_assert_str_eq(cfg.device, "/dev/video0");
	ck_assert_str_eq(cfg.output, "out.pgm");
	ck_assert_int_eq(cfg.opt.width, 0);
	ck_assert_int_eq(cfg.opt.format, CATACAL_GRAB_AUTO);
	ck_assert_int_eq(cfg.opt.skip, 5);
	ck_assert_int_eq(cfg.opt.buffers, 4);
	ck_assert(cfg.opt.timeout_s == 2.0);
	ck_assert_int_eq(cfg.average, 1);
	ck_assert_int_eq(cfg.count, 1);
	ck_assert_int_eq(cfg.ncontrols, 0);
	ck_assert_int_eq(cfg.list, 0);

	/* everything, long and short */
	ck_assert_int_eq(parse("-d 2 --size 640x480 --format yuyv --skip 0 --average 4 "
	                       "--control auto_exposure=off -c exposure=100 --timeout 0.5 "
	                       "-b 8 -q --output x.pgm",
	                       &cfg, err),
	                 GRAB_ARGS_RUN);
	ck_assert_str_eq(cfg.device, "2");
	ck_assert_int_eq(cfg.opt.width, 640);
	ck_assert_int_eq(cfg.opt.height, 480);
	ck_assert_int_eq(cfg.opt.format, CATACAL_GRAB_YUYV);
	ck_assert_int_eq(cfg.opt.skip, 0);
	ck_assert_int_eq(cfg.average, 4);
	ck_assert_int_eq(cfg.ncontrols, 2);
	ck_assert_str_eq(cfg.control_name[0], "auto_exposure");
	ck_assert_str_eq(cfg.control_value[0], "off");
	ck_assert_str_eq(cfg.control_name[1], "exposure");
	ck_assert_str_eq(cfg.control_value[1], "100");
	ck_assert(cfg.opt.timeout_s == 0.5);
	ck_assert_int_eq(cfg.opt.buffers, 8);
	ck_assert_int_eq(cfg.quiet, 1);
	ck_assert_int_eq(catacal_grab_options_check(&cfg.opt, NULL), CATACAL_OK);

	ck_assert_int_eq(parse("--count 10 --output-dir seq -a 257", &cfg, err), GRAB_ARGS_RUN);
	ck_assert_int_eq(cfg.count, 10);
	ck_assert_str_eq(cfg.output_dir, "seq");
	ck_assert_int_eq(cfg.average, 257);
	ck_assert_int_eq(parse("-d /dev/video4 --list", &cfg, err), GRAB_ARGS_RUN);
	ck_assert_int_eq(cfg.list, 1);
	ck_assert_int_eq(parse("-o x --help", &cfg, err), GRAB_ARGS_HELP);
	ck_assert_int_eq(parse("-V", &cfg, err), GRAB_ARGS_VERSION);
	/* parsing twice starts over */
	ck_assert_int_eq(parse("-o a.pgm", &cfg, err), GRAB_ARGS_RUN);
	ck_assert_int_eq(cfg.average, 1);
}
END_TEST

START_TEST(t_args_errors)
{
	static const struct {
		const char *line;
		const char *message; /* a part of it */
	} cases[] = {
		{"", "no output"},
		{"-o a -O dir", "do not go together"},
		{"-n 3 -o a", "--count 3 needs --output-dir"},
		{"-s 640 -o a", "--size: '640' is not WIDTHxHEIGHT"},
		{"-s 0x480 -o a", "is not WIDTHxHEIGHT"},
		{"-s 640x480x2 -o a", "is not WIDTHxHEIGHT"},
		{"-s 20000x480 -o a", "is not WIDTHxHEIGHT"},
		{"-f nv12 -o a", "--format: 'nv12' is not one of"},
		{"-k -1 -o a", "--skip"},
		{"-a 0 -o a", "--average: '0'"},
		{"-a 258 -o a", "a 16-bit sum holds 257 frames"},
		{"-a 4x -o a", "--average"},
		{"-c gain -o a", "'gain' is not NAME=VALUE"},
		{"-c =3 -o a", "is not NAME=VALUE"},
		{"-c gain= -o a", "is not NAME=VALUE"},
		{"-n 0 -O d", "--count"},
		{"-t 0 -o a", "--timeout"},
		{"-t 1e9 -o a", "--timeout"},
		{"-t abc -o a", "--timeout"},
		{"-b 1 -o a", "--buffers"},
		{"-b 33 -o a", "--buffers"},
		{"-o", "needs a value"},
		{"--size", "needs a value"},
		{"-z -o a", "unknown option '-z'"},
		{"--frobnicate -o a", "unknown option '--frobnicate'"},
		{"-o a extra", "unexpected argument 'extra'"},
	};
	struct grab_config cfg;
	char err[200], line[400];
	size_t i;
	int k;

	for (i = 0; i < sizeof cases / sizeof cases[0]; i++) {
		ck_assert_msg(parse(cases[i].line, &cfg, err) == GRAB_ARGS_ERROR, "'%s' accepted",
		              cases[i].line);
		ck_assert_msg(strstr(err, cases[i].message), "'%s': message '%s'", cases[i].line,
		              err);
	}
	/* at most GRAB_MAX_CONTROLS controls */
	line[0] = '\0';
	for (k = 0; k <= GRAB_MAX_CONTROLS; k++)
		strcat(line, "-c a=1 ");
	strcat(line, "-o x");
	ck_assert_int_eq(parse(line, &cfg, err), GRAB_ARGS_ERROR);
	ck_assert_msg(strstr(err, "more than 16 controls"), "%s", err);
}
END_TEST

/* ---- failures without a camera ------------------------------------------------------ */

START_TEST(t_open_failures)
{
	struct {
		const char *device;
		int rc;
		const char *message;
	} cases[] = {
		{"/dev/no-such-video", CATACAL_E_GRAB_NO_DEVICE, "/dev/no-such-video: no such device"},
		{"/nonexistent/dir/video0", CATACAL_E_GRAB_NO_DEVICE, "no such device"},
		{"999", CATACAL_E_GRAB_NO_DEVICE, "/dev/video999: no such device"},
		{"/dev/null", CATACAL_E_GRAB_NOT_CAPTURE, "/dev/null is not a V4L2 video device"},
		{NULL, CATACAL_E_GRAB_NOT_CAPTURE, "is not a device node"}, /* a regular file */
		{NULL, CATACAL_E_GRAB_NOT_CAPTURE, "is not a device node"}, /* a directory */
	};
	struct catacal_diag diag;
	catacal_grab *g;
	size_t i;

	cases[4].device = tu_tmp("video0");
	tu_write_file(cases[4].device, "not a camera\n", 13);
	cases[5].device = tu_tmpdir();

	for (i = 0; i < sizeof cases / sizeof cases[0]; i++) {
		g = (catacal_grab *)&diag; /* must come back NULL */
		ck_assert_int_eq(catacal_grab_open(cases[i].device, &g, &diag), cases[i].rc);
		ck_assert_ptr_null(g);
		ck_assert_msg(strstr(diag.msg, cases[i].message), "%s: '%s'", cases[i].device,
		              diag.msg);
	}
	ck_assert_int_eq(catacal_grab_open(NULL, &g, &diag), CATACAL_E_INVAL);
	ck_assert_int_eq(catacal_grab_open("/dev/null", NULL, NULL), CATACAL_E_INVAL);
	/* NULL handles are refused (or ignored by the destructor), never dereferenced */
	catacal_grab_close(NULL);
	ck_assert_int_eq(catacal_grab_stop(NULL), CATACAL_E_INVAL);
	ck_assert_int_eq(catacal_grab_start(NULL, NULL), CATACAL_E_INVAL);
	ck_assert_int_eq(catacal_grab_frame(NULL, NULL, NULL), CATACAL_E_INVAL);
	ck_assert_int_eq(catacal_grab_configure(NULL, NULL, NULL), CATACAL_E_INVAL);
	ck_assert_int_eq(catacal_grab_get_info(NULL, NULL), CATACAL_E_INVAL);
}
END_TEST

START_TEST(t_tool_failures)
{
	/* the tool: a clear message and exit status 1, and no output file */
	const char *pgm = tu_tmp("never.pgm");
	char *out;
	int rc;

	rc = tu_run(&out, "'%s'/bin/catacal-grab -d /dev/no-such-video -o '%s'", BUILD_DIR, pgm);
	ck_assert_int_eq(rc, 1);
	ck_assert_msg(strstr(out, "catacal-grab: /dev/no-such-video: no such device"), "%s", out);
	free(out);
	rc = tu_run(&out, "'%s'/bin/catacal-grab -d /dev/null -o '%s'", BUILD_DIR, pgm);
	ck_assert_int_eq(rc, 1);
	ck_assert_msg(strstr(out, "not a V4L2 video device"), "%s", out);
	free(out);
	rc = tu_run(&out, "'%s'/bin/catacal-grab -d /dev/null --list", BUILD_DIR);
	ck_assert_int_eq(rc, 1);
	free(out);
	rc = tu_run(&out, "'%s'/bin/catacal-grab -s 12 -o '%s'", BUILD_DIR, pgm);
	ck_assert_int_eq(rc, 1);
	ck_assert_msg(strstr(out, "catacal-grab: --size: '12' is not WIDTHxHEIGHT"), "%s", out);
	free(out);
	ck_assert_ptr_null(tu_read_file(pgm, NULL));
	rc = tu_run(&out, "'%s'/bin/catacal-grab --help", BUILD_DIR);
	ck_assert_int_eq(rc, 0);
	ck_assert_msg(strstr(out, "  -a, --average M          frames averaged into each image"),
	              "%s", out);
	free(out);
}
END_TEST

Suite *catacal_suite_grab(void);

Suite *catacal_suite_grab(void)
{
	Suite *s = suite_create("grab");
	TCase *tc;

	tc = tu_tcase("formats", 5);
	tcase_add_test(tc, t_choose_format);
	tcase_add_test(tc, t_format_names);
	tcase_add_test(tc, t_options);
	suite_add_tcase(s, tc);

	tc = tu_tcase("averaging", 30);
	tcase_add_test(tc, t_yuyv_to_grey);
	tcase_add_test(tc, t_rgb_luma);
	tcase_add_test(tc, t_mean_rounding);
	tcase_add_test(tc, t_accumulator_limits);
	tcase_add_test(tc, t_average_errors);
	tcase_add_test(tc, t_average_cuts_noise);
	suite_add_tcase(s, tc);

	tc = tu_tcase("mjpeg", 30);
	tcase_add_test(tc, t_mjpeg_decode);
	suite_add_tcase(s, tc);

	tc = tu_tcase("args", 5);
	tcase_add_test(tc, t_args);
	tcase_add_test(tc, t_args_errors);
	suite_add_tcase(s, tc);

	tc = tu_tcase("devices", 20);
	tcase_add_test(tc, t_open_failures);
	tcase_add_test(tc, t_tool_failures);
	suite_add_tcase(s, tc);
	return s;
}
