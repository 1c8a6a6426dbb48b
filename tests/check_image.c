/*
 * Image views, pixel conversions and PGM/PPM files: round trips and a table of malformed
 * files, each rejected with its own code and a message.
 */
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "catacal/file.h"
#include "catacal/image.h"
#include "testutil.h"

START_TEST(t_view)
{
	uint8_t buf[64];
	struct catacal_image img;

	ck_assert_int_eq(catacal_image_view(&img, CATACAL_PIXFMT_GREY8, 8, 8, 0, buf), CATACAL_OK);
	ck_assert_int_eq(img.stride, 8);
	ck_assert_uint_eq(catacal_image_bytes(&img), 64);
	ck_assert_int_eq(catacal_image_view(&img, CATACAL_PIXFMT_RGB24, 4, 2, 16, buf), CATACAL_OK);
	ck_assert_uint_eq(catacal_image_bytes(&img), 16 + 12);
	ck_assert_int_eq(catacal_image_view(&img, CATACAL_PIXFMT_GREY8, 8, 8, 7, buf),
	                 CATACAL_E_IMAGE);
	ck_assert_int_eq(catacal_image_view(&img, CATACAL_PIXFMT_YUYV, 3, 2, 0, buf),
	                 CATACAL_E_IMAGE);
	ck_assert_int_eq(catacal_image_view(&img, CATACAL_PIXFMT_GREY8, 0, 8, 0, buf),
	                 CATACAL_E_IMAGE_SIZE);
	ck_assert_int_eq(catacal_image_view(&img, CATACAL_PIXFMT_GREY8, CATACAL_IMAGE_MAX_DIM + 1,
	                                    1, 0, buf),
	                 CATACAL_E_IMAGE_SIZE);
	ck_assert_int_eq(catacal_image_view(&img, (enum catacal_pixfmt)99, 8, 8, 0, buf),
	                 CATACAL_E_IMAGE_FORMAT);
	ck_assert_int_eq(catacal_image_view(&img, CATACAL_PIXFMT_GREY8, 8, 8, 0, NULL),
	                 CATACAL_E_INVAL);
	ck_assert_int_eq(catacal_image_check(NULL), CATACAL_E_INVAL);
	ck_assert_str_eq(catacal_pixfmt_name(CATACAL_PIXFMT_YUYV), "yuyv");
}
END_TEST

START_TEST(t_convert)
{
	uint8_t rgb[2 * 3] = {255, 255, 255, 255, 0, 0}, yuyv[4] = {10, 128, 200, 128}, g[2];
	uint16_t g16[2] = {4095, 2048};
	struct catacal_image src, dst;

	ck_assert_int_eq(catacal_image_view(&dst, CATACAL_PIXFMT_GREY8, 2, 1, 0, g), CATACAL_OK);
	ck_assert_int_eq(catacal_image_view(&src, CATACAL_PIXFMT_RGB24, 2, 1, 0, rgb), CATACAL_OK);
	ck_assert_int_eq(catacal_image_convert(&src, 0, &dst), CATACAL_OK);
	ck_assert_uint_eq(g[0], 255);
	ck_assert_uint_eq(g[1], (77 * 255 + 128) >> 8);
	ck_assert_int_eq(catacal_image_view(&src, CATACAL_PIXFMT_YUYV, 2, 1, 0, yuyv), CATACAL_OK);
	ck_assert_int_eq(catacal_image_convert(&src, 0, &dst), CATACAL_OK);
	ck_assert_uint_eq(g[0], 10);
	ck_assert_uint_eq(g[1], 200);
	ck_assert_int_eq(catacal_image_view(&src, CATACAL_PIXFMT_GREY16, 2, 1, 0, g16), CATACAL_OK);
	ck_assert_int_eq(catacal_image_convert(&src, 4095, &dst), CATACAL_OK);
	ck_assert_uint_eq(g[0], 255);
	ck_assert_uint_eq(g[1], 128);
	ck_assert_int_eq(catacal_image_convert(&src, 0, &dst), CATACAL_E_INVAL);
	ck_assert_int_eq(catacal_image_view(&dst, CATACAL_PIXFMT_YUYV, 2, 1, 0, yuyv), CATACAL_OK);
	ck_assert_int_eq(catacal_image_convert(&src, 4095, &dst), CATACAL_E_UNSUPPORTED);
	ck_assert_int_eq(catacal_image_view(&dst, CATACAL_PIXFMT_GREY8, 1, 1, 0, g), CATACAL_OK);
	ck_assert_int_eq(catacal_image_convert(&src, 4095, &dst), CATACAL_E_IMAGE_SIZE);
}
END_TEST

static void fill_pattern(struct catacal_image *img)
{
	int x, y, b = catacal_pixfmt_bytes(img->format);

	for (y = 0; y < img->height; y++)
		for (x = 0; x < img->width * b; x++)
			img->data[y * img->stride + x] = (uint8_t)(x * 7 + y * 13);
}

START_TEST(t_round_trip)
{
	static const enum catacal_pixfmt fmts[] = {CATACAL_PIXFMT_GREY8, CATACAL_PIXFMT_GREY16,
	                                           CATACAL_PIXFMT_RGB24};
	size_t i;

	for (i = 0; i < 3; i++) {
		struct catacal_image a, b;
		struct catacal_diag d;
		const char *path = tu_tmp("rt.pnm");

		ck_assert_int_eq(catacal_image_alloc(&a, fmts[i], 37, 23), CATACAL_OK);
		fill_pattern(&a);
		ck_assert_int_eq(catacal_pnm_write(path, &a, &d), CATACAL_OK);
		ck_assert_int_eq(catacal_pnm_read(path, CATACAL_PNM_ANY, &b, &d), CATACAL_OK);
		ck_assert_int_eq(b.format, fmts[i]);
		ck_assert_int_eq(b.width, 37);
		ck_assert_int_eq(b.height, 23);
		ck_assert_mem_eq(a.data, b.data, catacal_image_bytes(&a));
		catacal_image_free(&a);
		catacal_image_free(&b);
	}
}
END_TEST

START_TEST(t_decode_variants)
{
	static const char p2[] = "P2\n# plain\n3 2\n# comment between\n15\n0 15 7\n 1\t2\n3\n";
	static const char p5_16[] = "P5 2 1 1023\n\x03\xff\x00\x01";
	static const char p6[] = "P6\n1 1\n255\n\xff\x00\x00";
	static const char p5_low[] = "P5\n2 1\n3\n\x00\x03";
	struct catacal_image img;
	struct catacal_diag d;

	ck_assert_int_eq(catacal_pnm_decode(p2, sizeof p2 - 1, CATACAL_PNM_ANY, "p2", &img, &d),
	                 CATACAL_OK);
	ck_assert_int_eq(img.format, CATACAL_PIXFMT_GREY8);
	ck_assert_uint_eq(img.data[1], 255);
	ck_assert_uint_eq(img.data[2], (7 * 255 + 7) / 15);
	ck_assert_uint_eq(img.data[5], (3 * 255 + 7) / 15);
	catacal_image_free(&img);

	ck_assert_int_eq(catacal_pnm_decode(p5_16, sizeof p5_16 - 1, CATACAL_PNM_ANY, "p5", &img,
	                                    &d),
	                 CATACAL_OK);
	ck_assert_int_eq(img.format, CATACAL_PIXFMT_GREY16);
	ck_assert_uint_eq(((uint16_t *)(void *)img.data)[0], 65535);
	ck_assert_uint_eq(((uint16_t *)(void *)img.data)[1], (65535 + 511) / 1023);
	catacal_image_free(&img);
	ck_assert_int_eq(catacal_pnm_decode(p5_16, sizeof p5_16 - 1, CATACAL_PNM_GREY8, "p5", &img,
	                                    &d),
	                 CATACAL_OK);
	ck_assert_int_eq(img.format, CATACAL_PIXFMT_GREY8);
	ck_assert_uint_eq(img.data[0], 255);
	ck_assert_uint_eq(img.data[1], 0);
	catacal_image_free(&img);

	ck_assert_int_eq(catacal_pnm_decode(p6, sizeof p6 - 1, CATACAL_PNM_GREY8, "p6", &img, &d),
	                 CATACAL_OK);
	ck_assert_uint_eq(img.data[0], (77 * 255 + 128) >> 8);
	catacal_image_free(&img);
	ck_assert_int_eq(catacal_pnm_decode(p5_low, sizeof p5_low - 1, CATACAL_PNM_RGB24, "x", &img,
	                                    &d),
	                 CATACAL_OK);
	ck_assert_int_eq(img.format, CATACAL_PIXFMT_RGB24);
	ck_assert_uint_eq(img.data[3], 255);
	ck_assert_uint_eq(img.data[5], 255);
	catacal_image_free(&img);
}
END_TEST

/* Malformed files: each is rejected with the expected code and a message naming it. */
static const struct {
	const char *what;
	const char *data;
	size_t len; /* 0: strlen */
	int code;
} bad_pnm[] = {
	{"empty", "", 0, CATACAL_E_TRUNCATED},
	{"one byte", "P", 0, CATACAL_E_TRUNCATED},
	{"wrong magic", "P4\n1 1\n\x00", 0, CATACAL_E_PNM_HEADER},
	{"not pnm", "GIF89a", 0, CATACAL_E_PNM_HEADER},
	{"garbage after magic", "P5x 1 1 255\n\x00", 0, CATACAL_E_PNM_HEADER},
	{"no width", "P5\n", 0, CATACAL_E_TRUNCATED},
	{"letters in width", "P5\nab 1 255\n\x00", 0, CATACAL_E_PNM_HEADER},
	{"negative width", "P5\n-1 1 255\n\x00", 0, CATACAL_E_PNM_HEADER},
	{"garbage after width", "P5\n2z 1 255\n\x00\x00", 0, CATACAL_E_PNM_HEADER},
	{"zero width", "P5\n0 1 255\n", 0, CATACAL_E_IMAGE_SIZE},
	{"zero height", "P5\n1 0 255\n", 0, CATACAL_E_IMAGE_SIZE},
	{"width beyond limit", "P5\n16385 1 255\n", 0, CATACAL_E_IMAGE_SIZE},
	{"width overflowing", "P5\n99999999999999999999 1 255\n", 0, CATACAL_E_PNM_HEADER},
	{"huge both", "P5\n16384 16384 65535\n\x00\x00", 0, CATACAL_E_TRUNCATED},
	{"maxval 0", "P5\n1 1 0\n\x00", 0, CATACAL_E_PNM_MAXVAL},
	{"maxval 65536", "P5\n1 1 65536\n\x00\x00", 0, CATACAL_E_PNM_MAXVAL},
	{"no maxval", "P5\n1 1", 0, CATACAL_E_TRUNCATED},
	{"nothing after header", "P5\n1 1 255", 0, CATACAL_E_TRUNCATED},
	{"truncated raster", "P5\n4 4 255\n\x01\x02\x03", 0, CATACAL_E_TRUNCATED},
	{"truncated 16-bit", "P5\n2 1 1000\n\x00\x01\x00", 0, CATACAL_E_TRUNCATED},
	{"truncated ppm", "P6\n2 1 255\n\x00\x01\x02\x03\x04", 0, CATACAL_E_TRUNCATED},
	{"16-bit above maxval", "P5\n1 1 1000\n\x03\xe9", 0, CATACAL_E_PNM_PIXEL},
	{"binary above maxval", "P5\n1 1 15\n\x10", 0, CATACAL_E_PNM_PIXEL},
	{"plain sample letters", "P2\n2 1 255\n12 ab\n", 0, CATACAL_E_PNM_PIXEL},
	{"plain sample above maxval", "P2\n2 1 15\n1 16\n", 0, CATACAL_E_PNM_PIXEL},
	{"plain too few samples", "P2\n3 1 255\n1 2\n", 0, CATACAL_E_TRUNCATED},
	{"plain negative", "P2\n1 1 255\n-1\n", 0, CATACAL_E_PNM_PIXEL},
};

START_TEST(t_malformed)
{
	size_t i;

	for (i = 0; i < sizeof bad_pnm / sizeof bad_pnm[0]; i++) {
		struct catacal_image img;
		struct catacal_diag d;
		size_t len = bad_pnm[i].len ? bad_pnm[i].len : strlen(bad_pnm[i].data);
		int rc;

		/* decode a heap copy of exactly len bytes so ASan sees any overread */
		char *copy = malloc(len ? len : 1);

		memcpy(copy, bad_pnm[i].data, len);
		rc = catacal_pnm_decode(copy, len, CATACAL_PNM_ANY, "bad.pgm", &img, &d);
		free(copy);
		ck_assert_msg(rc == bad_pnm[i].code, "%s: got %d (%s), expected %d", bad_pnm[i].what,
		              rc, d.msg, bad_pnm[i].code);
		ck_assert_msg(strstr(d.msg, "bad.pgm") != NULL, "%s: message '%s' names no file",
		              bad_pnm[i].what, d.msg);
		ck_assert_ptr_null(img.data);
	}
}
END_TEST

START_TEST(t_files)
{
	struct catacal_image img;
	struct catacal_diag d;
	const char *dir = tu_tmpdir();
	char path[4200], *list;
	uint8_t px[4] = {1, 2, 3, 4};
	int rc;

	ck_assert_int_eq(catacal_pnm_read(tu_tmp("missing.pgm"), CATACAL_PNM_ANY, &img, &d),
	                 CATACAL_E_NOENT);
	ck_assert(strstr(d.msg, "missing.pgm") != NULL);
	ck_assert_int_eq(catacal_pnm_read(dir, CATACAL_PNM_ANY, &img, &d), CATACAL_E_IO);

	/* a failed write leaves the existing file alone and no temp file behind */
	snprintf(path, sizeof path, "%s/keep.pgm", dir);
	tu_write_file(path, "old", 3);
	ck_assert_int_eq(catacal_image_view(&img, CATACAL_PIXFMT_YUYV, 2, 1, 0, px), CATACAL_OK);
	ck_assert_int_eq(catacal_pnm_write(path, &img, &d), CATACAL_E_UNSUPPORTED);
	ck_assert_int_eq(catacal_image_view(&img, CATACAL_PIXFMT_GREY8, 2, 2, 0, px), CATACAL_OK);
	ck_assert_int_eq(catacal_pnm_write(tu_tmp("no/such/dir/x.pgm"), &img, &d), CATACAL_E_IO);
	ck_assert(strstr(d.msg, "x.pgm") != NULL);
	list = tu_read_file(path, NULL);
	ck_assert_str_eq(list, "old");
	free(list);
	ck_assert_int_eq(catacal_pnm_write(path, &img, &d), CATACAL_OK);
	rc = tu_run(&list, "ls -a '%s'", dir);
	ck_assert_int_eq(rc, 0);
	ck_assert_msg(strstr(list, ".tmp.") == NULL, "temp file left: %s", list);
	free(list);
	ck_assert_int_eq(access(path, R_OK), 0);
}
END_TEST

Suite *catacal_suite_image(void);
Suite *catacal_suite_image(void)
{
	Suite *s = suite_create("image");
	TCase *tc = tu_tcase("views", 10);

	tcase_add_test(tc, t_view);
	tcase_add_test(tc, t_convert);
	suite_add_tcase(s, tc);
	tc = tu_tcase("pnm", 20);
	tcase_add_test(tc, t_round_trip);
	tcase_add_test(tc, t_decode_variants);
	tcase_add_test(tc, t_malformed);
	tcase_add_test(tc, t_files);
	suite_add_tcase(s, tc);
	return s;
}
