/*
 * The remap kernels: the C kernels against a slow reference written from the formulas in
 * catacal/lut.h, every SIMD variant this machine runs against the C kernels (identical
 * bytes) over random tables, reads at the very end of the frame (a guard page after the
 * source), the outside marker and its fill, row ranges, refused inputs, and the NEON
 * kernels under qemu-aarch64 when the cross tools are installed.
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/mman.h>
#include <unistd.h>

#include "catacal.h"
#include "testutil.h"

/* a frame of random bytes with random row padding */
struct frame {
	struct catacal_image img;
	uint8_t *mem;
};

static void frame_make(struct frame *f, struct catacal_rng *r, enum catacal_pixfmt fmt, int w,
                       int h, int pad)
{
	int bpp = catacal_pixfmt_bytes(fmt), stride = w * bpp + pad;
	size_t n = (size_t)stride * (size_t)(h - 1) + (size_t)(w * bpp), i;

	f->mem = malloc(n); /* exactly the bytes of the view: ASan sees any overrun */
	ck_assert_ptr_nonnull(f->mem);
	for (i = 0; i < n; i++)
		f->mem[i] = (uint8_t)catacal_rng_below(r, 256);
	ck_assert_int_eq(catacal_image_view(&f->img, fmt, w, h, stride, f->mem), 0);
}

/* a table of random entries: valid ones anywhere (extremes included) and outside ones */
static void table_make(struct catacal_lut *lut, struct catacal_rng *r, int sw, int sh, int w,
                       int h)
{
	uint32_t umax, vmax;
	size_t i, n = (size_t)w * (size_t)h;

	memset(lut, 0, sizeof *lut);
	catacal_lut_source_default(&lut->source, sw, sh);
	lut->frac_bits = catacal_lut_frac_bits(sw, sh);
	lut->width = w;
	lut->height = h;
	lut->view.kind = CATACAL_VIEW_PERSPECTIVE;
	catacal_view_perspective_default(&lut->view.u.perspective);
	lut->view.u.perspective.width = w;
	lut->view.u.perspective.height = h;
	lut->entries = malloc(n * sizeof *lut->entries);
	ck_assert_ptr_nonnull(lut->entries);
	umax = (uint32_t)(sw - 1) << lut->frac_bits; /* valid: U < umax */
	vmax = (uint32_t)(sh - 1) << lut->frac_bits;
	for (i = 0; i < n; i++) {
		uint32_t c = catacal_rng_below(r, 20), U, V;

		if (c == 0) {
			lut->entries[i] = CATACAL_LUT_OUTSIDE;
			continue;
		}
		U = catacal_rng_below(r, umax);
		V = catacal_rng_below(r, vmax);
		if (c == 1)
			U = umax - 1; /* last column pair, largest fraction */
		if (c == 2)
			V = vmax - 1;
		if (c == 3)
			U = 0;
		if (c == 4)
			U = umax - 1, V = vmax - 1;
		lut->entries[i] = U | V << 16;
	}
	ck_assert_int_eq(catacal_lut_check(lut, NULL), 0);
}

/* ---- the slow reference -------------------------------------------------------------- */

/* sample (x, y) of channel c of a frame, as the output format sees it */
static int sample(const struct catacal_image *im, int x, int y, int c, int rgb_out)
{
	const uint8_t *row = im->data + (size_t)y * (size_t)im->stride;

	switch (im->format) {
	case CATACAL_PIXFMT_GREY8: return row[x];
	case CATACAL_PIXFMT_RGB24: return row[3 * x + c];
	case CATACAL_PIXFMT_RGBX32: return row[4 * x + c];
	case CATACAL_PIXFMT_YUYV:
		if (!rgb_out || c == 0)
			return row[2 * x];
		return row[4 * (x / 2) + (c == 1 ? 1 : 3)];
	default: ck_abort_msg("format"); return 0;
	}
}

static uint8_t sat(int v)
{
	return (uint8_t)(v < 0 ? 0 : v > 255 ? 255 : v);
}

/* BT.601 limited range, from its definition (floor of the 8-bit fixed-point form) */
static void ref_rgb(int y, int u, int v, uint8_t *out)
{
	double c = y - 16, d = u - 128, e = v - 128;

	out[0] = sat((int)floor((298 * c + 409 * e + 128) / 256.0));
	out[1] = sat((int)floor((298 * c - 100 * d - 208 * e + 128) / 256.0));
	out[2] = sat((int)floor((298 * c + 516 * d + 128) / 256.0));
}

/* channel c of the remap at a valid entry @p e (rgb: the YUYV source's chroma for c > 0) */
static uint8_t ref_channel(const struct catacal_lut *lut, const struct catacal_image *src,
                           enum catacal_interp interp, uint32_t e, int c, int rgb)
{
	const int s = 1 << lut->frac_bits;
	double px[2];

	if (!catacal_lut_decode(lut, e, px))
		ck_abort_msg("invalid entry 0x%08x", e);
	if (interp == CATACAL_INTERP_NEAREST) {
		/* round half up, as (U + S/2) >> F */
		int xn = (int)floor(px[0] + 0.5), yn = (int)floor(px[1] + 0.5);

		return (uint8_t)sample(src, xn, yn, c, rgb);
	} else {
		int x0 = (int)floor(px[0]), y0 = (int)floor(px[1]);
		long fx = lround((px[0] - x0) * s), fy = lround((px[1] - y0) * s);
		long top = sample(src, x0, y0, c, rgb) * (s - fx) + sample(src, x0 + 1, y0, c, rgb) * fx;
		long bot = sample(src, x0, y0 + 1, c, rgb) * (s - fx) +
		           sample(src, x0 + 1, y0 + 1, c, rgb) * fx;

		return (uint8_t)((top * (s - fy) + bot * fy + s * s / 2) / (s * s));
	}
}

/* BT.601 limited range from RGB, from its definition: 16 + floor((66 R + 129 G + 25 B +
 * 128) / 256) and 128 + floor((... + 128) / 256) for U, V */
static void ref_yuv(const uint8_t rgb[3], uint8_t yuv[3])
{
	double r = rgb[0], g = rgb[1], b = rgb[2];

	yuv[0] = (uint8_t)(16 + floor((66 * r + 129 * g + 25 * b + 128) / 256.0));
	yuv[1] = (uint8_t)(128 + floor((-38 * r - 74 * g + 112 * b + 128) / 256.0));
	yuv[2] = (uint8_t)(128 + floor((112 * r - 94 * g - 18 * b + 128) / 256.0));
}

/* YUYV output: Y per pixel, the pair's U, V at its first inside pixel */
static void reference_yuyv(const struct catacal_lut *lut, const struct catacal_image *src,
                           const struct catacal_remap_options *o, struct catacal_image *dst)
{
	uint8_t fy[3];
	int x, y, j;

	ref_yuv(o->fill, fy);
	for (y = 0; y < lut->height; y++)
		for (x = 0; x < lut->width; x += 2) {
			const uint32_t *e = lut->entries + (size_t)y * lut->width + x;
			uint8_t *out = dst->data + (size_t)y * dst->stride + 2 * x;
			uint32_t c = e[0] != CATACAL_LUT_OUTSIDE ? e[0] : e[1];

			for (j = 0; j < 2; j++)
				out[2 * j] = e[j] == CATACAL_LUT_OUTSIDE
				                     ? fy[0]
				                     : ref_channel(lut, src, o->interp, e[j], 0, 0);
			out[1] = c == CATACAL_LUT_OUTSIDE ? fy[1] : ref_channel(lut, src, o->interp, c, 1, 1);
			out[3] = c == CATACAL_LUT_OUTSIDE ? fy[2] : ref_channel(lut, src, o->interp, c, 2, 1);
		}
}

static void reference(const struct catacal_lut *lut, const struct catacal_image *src,
                      const struct catacal_remap_options *o, struct catacal_image *dst)
{
	const int rgb = dst->format == CATACAL_PIXFMT_RGB24, nch = catacal_pixfmt_bytes(dst->format);
	int x, y, c;

	if (dst->format == CATACAL_PIXFMT_YUYV) {
		reference_yuyv(lut, src, o, dst);
		return;
	}
	for (y = 0; y < lut->height; y++)
		for (x = 0; x < lut->width; x++) {
			uint32_t e = lut->entries[(size_t)y * lut->width + x];
			uint8_t *out = dst->data + (size_t)y * dst->stride + x * nch, v[4];

			if (e == CATACAL_LUT_OUTSIDE) {
				memcpy(out, o->fill, (size_t)(nch < 3 ? nch : 3));
				if (nch == 4)
					out[3] = 0; /* RGBX: the fill colour, 0 in the fourth byte */
				continue;
			}
			for (c = 0; c < nch; c++)
				v[c] = ref_channel(lut, src, o->interp, e, c, rgb);
			if (rgb && src->format == CATACAL_PIXFMT_YUYV)
				ref_rgb(v[0], v[1], v[2], out);
			else
				memcpy(out, v, (size_t)nch);
		}
}

/* the format pairs the remap supports */
static const struct {
	enum catacal_pixfmt in, out;
} pairs[] = {
	{CATACAL_PIXFMT_GREY8, CATACAL_PIXFMT_GREY8},
	{CATACAL_PIXFMT_RGB24, CATACAL_PIXFMT_RGB24},
	{CATACAL_PIXFMT_YUYV, CATACAL_PIXFMT_GREY8},
	{CATACAL_PIXFMT_YUYV, CATACAL_PIXFMT_RGB24},
	{CATACAL_PIXFMT_RGBX32, CATACAL_PIXFMT_RGBX32},
	{CATACAL_PIXFMT_YUYV, CATACAL_PIXFMT_YUYV},
};
#define NPAIRS ((int)(sizeof pairs / sizeof pairs[0]))

/* a random case: source, table, options */
static void random_case(struct catacal_rng *r, int pair, int big, struct frame *src,
                        struct catacal_lut *lut, struct frame *dst,
                        struct catacal_remap_options *o)
{
	int sw = 2 + (int)catacal_rng_below(r, big ? 4095 : 300);
	int sh = 2 + (int)catacal_rng_below(r, big ? 200 : 300);
	int w = 1 + (int)catacal_rng_below(r, 90), h = 1 + (int)catacal_rng_below(r, 12);

	if (big && catacal_rng_below(r, 2))
		sh = 2 + (int)catacal_rng_below(r, 4095), sw = 2 + (int)catacal_rng_below(r, 200);
	if (pairs[pair].in == CATACAL_PIXFMT_YUYV)
		sw += sw & 1;
	if (pairs[pair].out == CATACAL_PIXFMT_YUYV)
		w += w & 1;
	frame_make(src, r, pairs[pair].in, sw, sh, (int)catacal_rng_below(r, 18));
	table_make(lut, r, sw, sh, w, h);
	frame_make(dst, r, pairs[pair].out, w, h, (int)catacal_rng_below(r, 5));
	catacal_remap_options_default(o);
	o->interp = catacal_rng_below(r, 2) ? CATACAL_INTERP_BILINEAR : CATACAL_INTERP_NEAREST;
	o->fill[0] = (uint8_t)catacal_rng_below(r, 256);
	o->fill[1] = (uint8_t)catacal_rng_below(r, 256);
	o->fill[2] = (uint8_t)catacal_rng_below(r, 256);
}

static void case_free(struct frame *src, struct catacal_lut *lut, struct frame *dst)
{
	free(src->mem);
	free(dst->mem);
	free(lut->entries);
}

static int same_pixels(const struct catacal_image *a, const struct catacal_image *b)
{
	int y, row = a->width * catacal_pixfmt_bytes(a->format);

	for (y = 0; y < a->height; y++)
		if (memcmp(a->data + (size_t)y * a->stride, b->data + (size_t)y * b->stride,
		           (size_t)row) != 0)
			return 0;
	return 1;
}

START_TEST(t_c_matches_reference)
{
	struct catacal_rng r;
	int it, pair, count[NPAIRS][2] = {{0}};

	catacal_rng_seed(&r, 11);
	for (it = 0; it < 1200; it++) {
		struct frame src, dst, ref;
		struct catacal_lut lut;
		struct catacal_remap_options o;

		pair = it % NPAIRS;
		random_case(&r, pair, it % 7 == 6, &src, &lut, &dst, &o);
		o.simd = CATACAL_SIMD_NONE;
		frame_make(&ref, &r, pairs[pair].out, lut.width, lut.height, 0);
		ck_assert_int_eq(catacal_remap(&lut, &src.img, &dst.img, &o), 0);
		reference(&lut, &src.img, &o, &ref.img);
		ck_assert_msg(same_pixels(&dst.img, &ref.img),
		              "C kernel %s -> %s %s differs from the reference (case %d, F %d)",
		              catacal_pixfmt_name(pairs[pair].in), catacal_pixfmt_name(pairs[pair].out),
		              o.interp ? "bilinear" : "nearest", it, lut.frac_bits);
		count[pair][o.interp]++;
		free(ref.mem);
		case_free(&src, &lut, &dst);
	}
	for (pair = 0; pair < NPAIRS; pair++)
		ck_assert(count[pair][0] > 50 && count[pair][1] > 50);
}
END_TEST

/* the variants this machine can run */
static int variants(enum catacal_simd *v)
{
	enum catacal_simd best = catacal_simd_detect();
	int n = 0;

	v[n++] = CATACAL_SIMD_AUTO;
	if (catacal_simd_compiled(CATACAL_SIMD_SSE2))
		v[n++] = CATACAL_SIMD_SSE2;
	if (best == CATACAL_SIMD_AVX2)
		v[n++] = CATACAL_SIMD_AVX2;
	if (best == CATACAL_SIMD_NEON)
		v[n++] = CATACAL_SIMD_NEON;
	return n;
}

START_TEST(t_variants_identical)
{
	enum catacal_simd v[4];
	struct catacal_rng r;
	int nv = variants(v), it, j, pair;
	long pixels = 0;

	catacal_rng_seed(&r, 12);
	for (it = 0; it < 1500; it++) {
		struct frame src, dst, ref;
		struct catacal_lut lut;
		struct catacal_remap_options o;

		pair = it % NPAIRS;
		random_case(&r, pair, it % 5 == 4, &src, &lut, &dst, &o);
		frame_make(&ref, &r, pairs[pair].out, lut.width, lut.height, 0);
		o.simd = CATACAL_SIMD_NONE;
		ck_assert_int_eq(catacal_remap(&lut, &src.img, &ref.img, &o), 0);
		for (j = 0; j < nv; j++) {
			o.simd = v[j];
			ck_assert_int_eq(catacal_remap(&lut, &src.img, &dst.img, &o), 0);
			ck_assert_msg(same_pixels(&dst.img, &ref.img),
			              "%s differs from C: %s -> %s %s, source %dx%d stride %d, F %d",
			              catacal_simd_name(v[j]), catacal_pixfmt_name(pairs[pair].in),
			              catacal_pixfmt_name(pairs[pair].out),
			              o.interp ? "bilinear" : "nearest", src.img.width, src.img.height,
			              src.img.stride, lut.frac_bits);
			pixels += (long)lut.width * lut.height;
		}
		free(ref.mem);
		case_free(&src, &lut, &dst);
	}
	printf("variants: %d compared with C (", nv);
	for (j = 0; j < nv; j++)
		printf("%s%s", j ? ", " : "", catacal_simd_name(v[j]));
	printf("), %ld output pixels, all identical\n", pixels);
}
END_TEST

/*
 * Reads at the end of the frame: the source's last byte is the last byte before a
 * PROT_NONE page, and the table points at the last rows and columns. A kernel that reads
 * one byte too far dies of SIGSEGV (Check reports it).
 */
START_TEST(t_guard_page)
{
	const long page = sysconf(_SC_PAGESIZE);
	enum catacal_simd v[4];
	struct catacal_rng r;
	int nv = variants(v), pair, j, interp, w = 64, h = 64;

	catacal_rng_seed(&r, 13);
	for (pair = 0; pair < NPAIRS; pair++) {
		int bpp = catacal_pixfmt_bytes(pairs[pair].in);
		size_t bytes = (size_t)w * (size_t)h * (size_t)bpp, span, i;
		uint8_t *map, *data;
		struct catacal_image src;
		struct frame dst;
		struct catacal_lut lut;

		span = (bytes + (size_t)page - 1) / (size_t)page * (size_t)page;
		map = mmap(NULL, span + (size_t)page, PROT_READ | PROT_WRITE,
		           MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
		ck_assert(map != MAP_FAILED);
		ck_assert_int_eq(mprotect(map + span, (size_t)page, PROT_NONE), 0);
		data = map + span - bytes;
		for (i = 0; i < bytes; i++)
			data[i] = (uint8_t)catacal_rng_below(&r, 256);
		ck_assert_int_eq(catacal_image_view(&src, pairs[pair].in, w, h, 0, data), 0);
		table_make(&lut, &r, w, h, 40, 8);
		/* every entry in the last two rows' last columns, largest fractions */
		for (i = 0; i < 320; i++) {
			uint32_t umax = (uint32_t)(w - 1) << lut.frac_bits;
			uint32_t vmax = (uint32_t)(h - 1) << lut.frac_bits;

			lut.entries[i] = (umax - 1 - catacal_rng_below(&r, 3u << lut.frac_bits)) |
			                 (vmax - 1 - catacal_rng_below(&r, 2u << lut.frac_bits)) << 16;
		}
		frame_make(&dst, &r, pairs[pair].out, 40, 8, 0);
		for (interp = 0; interp < 2; interp++)
			for (j = 0; j < nv; j++) {
				struct catacal_remap_options o;

				catacal_remap_options_default(&o);
				o.interp = (enum catacal_interp)interp;
				o.simd = v[j];
				ck_assert_int_eq(catacal_remap(&lut, &src, &dst.img, &o), 0);
			}
		munmap(map, span + (size_t)page);
		free(lut.entries);
		free(dst.mem);
	}
}
END_TEST

START_TEST(t_outside_fill)
{
	enum catacal_simd v[4];
	struct catacal_rng r;
	int nv = variants(v), j, interp, pair;

	catacal_rng_seed(&r, 14);
	{ /* the reference's BT.601: black and white are Y 16 and 235, U = V = 128 */
		const uint8_t black[3] = {0, 0, 0}, white[3] = {255, 255, 255};
		uint8_t yuv[3];

		ref_yuv(black, yuv);
		ck_assert(yuv[0] == 16 && yuv[1] == 128 && yuv[2] == 128);
		ref_yuv(white, yuv);
		ck_assert(yuv[0] == 235 && yuv[1] == 128 && yuv[2] == 128);
	}
	for (pair = 0; pair < NPAIRS; pair++) {
		struct frame src, dst;
		struct catacal_lut lut;
		const int w = pairs[pair].out == CATACAL_PIXFMT_YUYV ? 38 : 37;
		int x, y, c, nch = catacal_pixfmt_bytes(pairs[pair].out);

		frame_make(&src, &r, pairs[pair].in, 16, 16, 3);
		table_make(&lut, &r, 16, 16, w, 3);
		for (x = 0; x < w * 3; x++)
			if (x % 3 != 1)
				lut.entries[x] = CATACAL_LUT_OUTSIDE;
		frame_make(&dst, &r, pairs[pair].out, w, 3, 0);
		for (interp = 0; interp < 2; interp++)
			for (j = 0; j < nv; j++) {
				struct catacal_remap_options o;

				catacal_remap_options_default(&o);
				o.interp = (enum catacal_interp)interp;
				o.simd = v[j];
				o.fill[0] = 201;
				o.fill[1] = 17;
				o.fill[2] = 99;
				ck_assert_int_eq(catacal_remap(&lut, &src.img, &dst.img, &o), 0);
				for (y = 0; y < 3; y++)
					for (x = 0; x < w; x++) {
						const uint32_t *e = lut.entries + y * w;
						const uint8_t *p = dst.img.data + y * dst.img.stride + x * nch;
						uint8_t yuv[3];

						if (e[x] != CATACAL_LUT_OUTSIDE)
							continue;
						if (pairs[pair].out == CATACAL_PIXFMT_YUYV) {
							ref_yuv(o.fill, yuv);
							ck_assert_uint_eq(p[0], yuv[0]);
							if (e[x ^ 1] == CATACAL_LUT_OUTSIDE) { /* the pair's chroma */
								ck_assert_uint_eq(p[x & 1 ? -1 : 1], yuv[1]);
								ck_assert_uint_eq(p[x & 1 ? 1 : 3], yuv[2]);
							}
							continue;
						}
						for (c = 0; c < nch; c++)
							ck_assert_uint_eq(p[c], c < 3 ? o.fill[c] : 0);
					}
			}
		case_free(&src, &lut, &dst);
	}
}
END_TEST

START_TEST(t_rows)
{
	enum catacal_simd v[4];
	struct catacal_rng r;
	int nv = variants(v), it;

	catacal_rng_seed(&r, 15);
	for (it = 0; it < 200; it++) {
		struct frame src, dst, whole;
		struct catacal_lut lut;
		struct catacal_remap_options o;
		int a, b, y, bpp;

		random_case(&r, it % NPAIRS, 0, &src, &lut, &dst, &o);
		o.simd = v[it % nv];
		frame_make(&whole, &r, dst.img.format, lut.width, lut.height, 0);
		ck_assert_int_eq(catacal_remap(&lut, &src.img, &whole.img, &o), 0);
		memset(dst.mem, 0x5A, catacal_image_bytes(&dst.img));
		a = (int)catacal_rng_below(&r, (uint32_t)lut.height + 1);
		b = a + (int)catacal_rng_below(&r, (uint32_t)(lut.height - a) + 1);
		ck_assert_int_eq(catacal_remap_rows(&lut, &src.img, &dst.img, a, b, &o), 0);
		bpp = catacal_pixfmt_bytes(dst.img.format);
		for (y = 0; y < lut.height; y++) {
			const uint8_t *p = dst.img.data + (size_t)y * dst.img.stride;
			const uint8_t *q = whole.img.data + (size_t)y * whole.img.stride;
			int x;

			if (y >= a && y < b) {
				if (memcmp(p, q, (size_t)(lut.width * bpp)) != 0)
					ck_abort_msg("row %d differs from the whole remap", y);
			} else {
				for (x = 0; x < lut.width * bpp; x++)
					if (p[x] != 0x5A)
						ck_abort_msg("row %d outside [%d, %d) was written", y, a, b);
			}
		}
		free(whole.mem);
		case_free(&src, &lut, &dst);
	}
}
END_TEST

START_TEST(t_refused)
{
	struct catacal_rng r;
	struct frame src, dst, rgbsrc, g16;
	struct catacal_lut lut;
	struct catacal_remap_options o;
	struct catacal_image bad;

	catacal_rng_seed(&r, 16);
	frame_make(&src, &r, CATACAL_PIXFMT_GREY8, 50, 40, 0);
	frame_make(&rgbsrc, &r, CATACAL_PIXFMT_RGB24, 50, 40, 0);
	frame_make(&g16, &r, CATACAL_PIXFMT_GREY16, 50, 40, 0);
	table_make(&lut, &r, 50, 40, 20, 10);
	frame_make(&dst, &r, CATACAL_PIXFMT_GREY8, 20, 10, 0);
	catacal_remap_options_default(&o);
	ck_assert_int_eq(catacal_remap(&lut, &src.img, &dst.img, &o), CATACAL_OK);
	ck_assert_int_eq(catacal_remap(&lut, &src.img, &dst.img, NULL), CATACAL_OK);
	ck_assert_int_eq(catacal_remap(NULL, &src.img, &dst.img, &o), CATACAL_E_INVAL);
	ck_assert_int_eq(catacal_remap(&lut, NULL, &dst.img, &o), CATACAL_E_INVAL);
	/* a source of another size, an output of another size */
	ck_assert_int_eq(catacal_image_view(&bad, CATACAL_PIXFMT_GREY8, 49, 40, 0, src.mem), 0);
	ck_assert_int_eq(catacal_remap(&lut, &bad, &dst.img, &o), CATACAL_E_LUT_MISMATCH);
	ck_assert_int_eq(catacal_image_view(&bad, CATACAL_PIXFMT_GREY8, 20, 9, 0, dst.mem), 0);
	ck_assert_int_eq(catacal_remap(&lut, &src.img, &bad, &o), CATACAL_E_LUT_MISMATCH);
	/* format pairs */
	ck_assert_int_eq(catacal_remap(&lut, &rgbsrc.img, &dst.img, &o), CATACAL_E_UNSUPPORTED);
	ck_assert_int_eq(catacal_remap(&lut, &g16.img, &dst.img, &o), CATACAL_E_UNSUPPORTED);
	/* options */
	o.interp = (enum catacal_interp)7;
	ck_assert_int_eq(catacal_remap(&lut, &src.img, &dst.img, &o), CATACAL_E_INVAL);
	catacal_remap_options_default(&o);
	o.simd = (enum catacal_simd)42;
	ck_assert_int_eq(catacal_remap(&lut, &src.img, &dst.img, &o), CATACAL_E_INVAL);
	o.simd = catacal_simd_compiled(CATACAL_SIMD_NEON) ? CATACAL_SIMD_SSE2 : CATACAL_SIMD_NEON;
	ck_assert_int_eq(catacal_remap(&lut, &src.img, &dst.img, &o), CATACAL_E_UNSUPPORTED);
	catacal_remap_options_default(&o);
	/* rows */
	ck_assert_int_eq(catacal_remap_rows(&lut, &src.img, &dst.img, -1, 3, &o), CATACAL_E_INVAL);
	ck_assert_int_eq(catacal_remap_rows(&lut, &src.img, &dst.img, 4, 3, &o), CATACAL_E_INVAL);
	ck_assert_int_eq(catacal_remap_rows(&lut, &src.img, &dst.img, 0, 11, &o), CATACAL_E_INVAL);
	ck_assert_int_eq(catacal_remap_rows(&lut, &src.img, &dst.img, 10, 10, &o), CATACAL_OK);
	/* a table whose F does not match its source */
	lut.frac_bits = 5;
	ck_assert_int_eq(catacal_remap(&lut, &src.img, &dst.img, &o), CATACAL_E_LUT_SIZE);
	ck_assert_int_eq(catacal_lut_check(&lut, NULL), CATACAL_E_LUT_SIZE);
	lut.frac_bits = 6;
	/* a bad entry is caught by the check the reader and the builders rely on */
	lut.entries[77] = (uint32_t)(49 << 6);
	{
		size_t bad_index;

		ck_assert_int_eq(catacal_lut_check(&lut, &bad_index), CATACAL_E_LUT_ENTRY);
		ck_assert_uint_eq(bad_index, 77);
	}
	free(g16.mem);
	free(rgbsrc.mem);
	case_free(&src, &lut, &dst);
}
END_TEST

/*
 * The pool: the same bytes as one catacal_remap() for 1 .. 5 threads over random cases
 * (tables with fewer rows than threads included), many frames through one pool, refused
 * inputs refused with catacal_remap()'s code, and open/close limits.
 */
START_TEST(t_pool)
{
	struct catacal_remap_pool *pool;
	struct catacal_rng r;
	int threads, it;
	long frames = 0;

	catacal_rng_seed(&r, 17);
	ck_assert_int_eq(catacal_remap_pool_open(&pool, 0), CATACAL_E_INVAL);
	ck_assert_ptr_null(pool);
	ck_assert_int_eq(catacal_remap_pool_open(&pool, CATACAL_REMAP_POOL_MAX_THREADS + 1),
	                 CATACAL_E_INVAL);
	ck_assert_int_eq(catacal_remap_pool_open(NULL, 2), CATACAL_E_INVAL);
	ck_assert_int_eq(catacal_remap_pool_threads(NULL), 0);
	catacal_remap_pool_close(NULL);
	for (threads = 1; threads <= 5; threads++) {
		ck_assert_int_eq(catacal_remap_pool_open(&pool, threads), CATACAL_OK);
		ck_assert_int_eq(catacal_remap_pool_threads(pool), threads);
		for (it = 0; it < 60; it++) {
			struct frame src, dst, ref;
			struct catacal_lut lut;
			struct catacal_remap_options o;
			int rep;

			random_case(&r, it % NPAIRS, it % 5 == 4, &src, &lut, &dst, &o);
			frame_make(&ref, &r, dst.img.format, lut.width, lut.height, 0);
			ck_assert_int_eq(catacal_remap(&lut, &src.img, &ref.img, &o), 0);
			for (rep = 0; rep < 3; rep++, frames++) {
				memset(dst.mem, 0x5A, catacal_image_bytes(&dst.img));
				ck_assert_int_eq(catacal_remap_pool_run(pool, &lut, &src.img, &dst.img,
				                                        rep == 2 ? NULL : &o),
				                 0);
				if (rep == 2) /* NULL options: bilinear, fill 0 */
					break;
				ck_assert_msg(same_pixels(&dst.img, &ref.img),
				              "%d threads differ from one remap: %s -> %s %s, %d rows",
				              threads, catacal_pixfmt_name(pairs[it % NPAIRS].in),
				              catacal_pixfmt_name(pairs[it % NPAIRS].out),
				              o.interp ? "bilinear" : "nearest", lut.height);
			}
			/* refused: a source of another size, before any worker runs */
			src.img.height--;
			ck_assert_int_eq(catacal_remap_pool_run(pool, &lut, &src.img, &dst.img, &o),
			                 CATACAL_E_LUT_MISMATCH);
			src.img.height++;
			o.interp = (enum catacal_interp)9;
			ck_assert_int_eq(catacal_remap_pool_run(pool, &lut, &src.img, &dst.img, &o),
			                 CATACAL_E_INVAL);
			free(ref.mem);
			case_free(&src, &lut, &dst);
		}
		ck_assert_int_eq(catacal_remap_pool_run(pool, NULL, NULL, NULL, NULL), CATACAL_E_INVAL);
		catacal_remap_pool_close(pool);
	}
	printf("pool: 1 to 5 threads, %ld frames, identical to one remap\n", frames);
}
END_TEST

/*
 * The NEON kernels, compiled for AArch64 and run under qemu-aarch64 (user mode): the
 * program tests/cross/remap_variants.c compares every variant it has with the C kernels
 * over random tables. Skipped when gcc-aarch64-linux-gnu or qemu-user is absent.
 */
START_TEST(t_neon_under_qemu)
{
	char *out;
	int rc;

	if (tu_run(NULL, "command -v aarch64-linux-gnu-gcc && command -v qemu-aarch64") != 0) {
		printf("t_neon_under_qemu: aarch64-linux-gnu-gcc or qemu-aarch64 not installed, "
		       "skipped\n");
		return;
	}
	rc = tu_run(&out,
	            "cd '%s' && mkdir -p '%s/cross' && aarch64-linux-gnu-gcc -std=c99 -O2 -static "
	            "-fno-math-errno -Wall -Wextra -Werror -Iinclude "
	            "src/core/remap.c src/core/remap_neon.c src/core/remap_x86.c src/core/lut.c "
	            "src/core/model.c src/core/image.c src/core/rng.c src/core/error.c "
	            "tests/cross/remap_variants.c -lm -o '%s/cross/remap_variants-aarch64' && "
	            "qemu-aarch64 '%s/cross/remap_variants-aarch64' 400",
	            TOP, BUILD_DIR, BUILD_DIR, BUILD_DIR);
	ck_assert_msg(rc == 0, "NEON check failed (%d):\n%s", rc, out);
	ck_assert_msg(strstr(out, "neon: identical") != NULL, "no NEON comparison ran:\n%s", out);
	printf("%s", out);
	free(out);
}
END_TEST

Suite *catacal_suite_remap(void);

Suite *catacal_suite_remap(void)
{
	Suite *s = suite_create("remap");
	TCase *tc = tu_tcase("kernels", 120);

	tcase_add_test(tc, t_c_matches_reference);
	tcase_add_test(tc, t_variants_identical);
	tcase_add_test(tc, t_guard_page);
	tcase_add_test(tc, t_outside_fill);
	tcase_add_test(tc, t_rows);
	tcase_add_test(tc, t_refused);
	tcase_add_test(tc, t_pool);
	suite_add_tcase(s, tc);
	tc = tu_tcase("neon", 300);
	tcase_add_test(tc, t_neon_under_qemu);
	suite_add_tcase(s, tc);
	return s;
}
