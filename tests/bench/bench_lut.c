/*
 * Unwarp tables: geometry and memory (make bench; speed against OpenCV is bench_remap).
 *
 * 1. Every entry of each view's table against the exact double-precision mapping
 *    (catacal_lut_map()), in fractional steps.
 * 2. The bilinear remap against a double-precision reference remap (exact coordinates,
 *    real-valued bilinear interpolation, rounded), on frames of a rendered scene: sharp
 *    (4 x 4 supersampled, no optics) and camera-like (the same, Gaussian blur sigma 1 px).
 * 3. Build time of each view (one thread, medians).
 * 4. Peak RSS of catacal-unwarp on one frame, a directory of frames and a YUYV stream.
 */
#include <libgen.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include "bench.h"
#include "catacal.h"

#define DEG (M_PI / 180.0)

static void model_640(struct catacal_model *m)
{
	catacal_model_default(m);
	m->u0 = 319.68;
	m->v0 = 235.86;
	m->alpha = 391.44;
}

static int nviews(struct catacal_view *v, const char **names)
{
	v[0].kind = CATACAL_VIEW_PANO;
	catacal_view_pano_default(&v[0].u.pano);
	v[0].u.pano.height = 360;
	names[0] = "cylindrical panorama 1440x360";
	v[1].kind = CATACAL_VIEW_EQUIRECT;
	catacal_view_equirect_default(&v[1].u.equirect);
	names[1] = "equirectangular 1440x280";
	v[2].kind = CATACAL_VIEW_PERSPECTIVE;
	catacal_view_perspective_default(&v[2].u.perspective);
	v[2].u.perspective.yaw = 30 * DEG;
	v[2].u.perspective.pitch = -25 * DEG;
	names[2] = "perspective 640x480 (yaw 30, pitch -25, 90 deg)";
	v[3].kind = CATACAL_VIEW_GROUND;
	catacal_view_ground_default(&v[3].u.ground);
	names[3] = "ground 400x400 (300 mm, 5 mm/px)";
	return 4;
}

/* a scene around the camera: a poster on a wall, floor tiles, a textured band */
static double scene(const double d[3])
{
	double tw = d[0] > 0 ? 1000.0 / d[0] : INFINITY, tf = d[2] < 0 ? -300.0 / d[2] : INFINITY;
	double az = atan2(d[1], d[0]), el = atan2(d[2], hypot(d[0], d[1]));

	if (tf < tw) {
		double X = tf * d[0], Y = tf * d[1];

		return ((int)floor(X / 150) + (int)floor(Y / 150)) & 1 ? 200 : 70; /* tiles */
	}
	if (tw < INFINITY) {
		double p = -tw * d[1], q = tw * d[2];

		if (fabs(p) < 300 && fabs(q) < 200)
			return 128 + 100 * sin(p / 20) * cos(q / 30);
	}
	return 128 + 60 * sin(12 * az) + 40 * cos(20 * el); /* walls */
}

static void render(const struct catacal_model *m, double blur, struct catacal_image *img)
{
	int w = 640, h = 480, x, y, i, j, r = (int)ceil(3 * blur);
	double *a = malloc(sizeof(double) * w * h), *b = malloc(sizeof(double) * w * h), k[16];

	for (y = 0; y < h; y++)
		for (x = 0; x < w; x++) {
			double acc = 0;

			for (j = 0; j < 4; j++)
				for (i = 0; i < 4; i++) {
					double ray[3];

					if (catacal_model_backproject(m, x - 0.5 + (i + 0.5) / 4,
					                              y - 0.5 + (j + 0.5) / 4, ray) == 0)
						acc += scene(ray);
				}
			a[y * w + x] = acc / 16;
		}
	if (blur > 0) { /* separable Gaussian, clamped borders */
		double sum = 0;

		for (i = -r; i <= r; i++)
			sum += k[i + r] = exp(-0.5 * i * i / (blur * blur));
		for (i = 0; i <= 2 * r; i++)
			k[i] /= sum;
		for (y = 0; y < h; y++)
			for (x = 0; x < w; x++) {
				double acc = 0;

				for (i = -r; i <= r; i++)
					acc += k[i + r] * a[y * w + (x + i < 0 ? 0 : x + i >= w ? w - 1 : x + i)];
				b[y * w + x] = acc;
			}
		for (y = 0; y < h; y++)
			for (x = 0; x < w; x++) {
				double acc = 0;

				for (i = -r; i <= r; i++)
					acc += k[i + r] * b[(y + i < 0 ? 0 : y + i >= h ? h - 1 : y + i) * w + x];
				a[y * w + x] = acc;
			}
	}
	catacal_image_alloc(img, CATACAL_PIXFMT_GREY8, w, h);
	for (i = 0; i < w * h; i++)
		img->data[i] = (uint8_t)(a[i] < 0 ? 0 : a[i] > 255 ? 255 : a[i] + 0.5);
	free(a);
	free(b);
}

static double ref_bilinear(const struct catacal_image *im, double u, double v)
{
	int x0 = (int)floor(u), y0 = (int)floor(v);
	double fx = u - x0, fy = v - y0;
	const uint8_t *p = im->data + (size_t)y0 * im->stride + x0;

	return (1 - fy) * ((1 - fx) * p[0] + fx * p[1]) +
	       fy * ((1 - fx) * p[im->stride] + fx * p[im->stride + 1]);
}

static void geometry(void)
{
	struct catacal_model m;
	struct catacal_lut_source s;
	struct catacal_view v[4];
	const char *names[4];
	int n = nviews(v, names), k, b;

	model_640(&m);
	catacal_lut_source_default(&s, 640, 480);
	printf("Geometry: every table entry against the exact mapping (paper's mirror, 640x480 "
	       "frames, 6 fractional bits: 1 step = 1/64 px)\n\n");
	printf("| view | entries | valid | worst error, steps | validity differs from the exact "
	       "mapping |\n| --- | --- | --- | --- | --- |\n");
	for (k = 0; k < n; k++) {
		struct catacal_lut lut;
		long valid = 0, differ = 0;
		double worst = 0, sc;
		int x, y;

		catacal_lut_make(&m, &s, &v[k], &lut);
		sc = (double)(1 << lut.frac_bits);
		for (y = 0; y < lut.height; y++)
			for (x = 0; x < lut.width; x++) {
				uint32_t e = lut.entries[(size_t)y * lut.width + x];
				double px[2];
				int where;

				catacal_lut_map(&m, &s, &v[k], x, y, px, &where);
				if ((e != CATACAL_LUT_OUTSIDE) != (where == CATACAL_LUT_INSIDE)) {
					differ++;
					continue;
				}
				if (e == CATACAL_LUT_OUTSIDE)
					continue;
				valid++;
				worst = fmax(worst, fmax(fabs((e & 0xFFFF) - px[0] * sc),
				                         fabs((e >> 16) - px[1] * sc)));
			}
		printf("| %s | %d | %ld | %.6f | %ld |\n", names[k], lut.width * lut.height, valid,
		       worst, differ);
		catacal_lut_free(&lut);
	}

	printf("\nBilinear remap (GREY8, the panorama) against a double-precision reference: exact "
	       "coordinates, real-valued bilinear interpolation, rounded\n\n");
	printf("| frame | pixels | identical | differ by 1 | by 2 | by 3 or more | worst |\n"
	       "| --- | --- | --- | --- | --- | --- | --- |\n");
	for (b = 0; b < 2; b++) {
		struct catacal_image src, out;
		struct catacal_lut lut;
		long hist[4] = {0, 0, 0, 0}, npx = 0;
		int x, y, worst = 0;

		render(&m, b ? 1.0 : 0.0, &src);
		catacal_lut_make(&m, &s, &v[0], &lut);
		catacal_image_alloc(&out, CATACAL_PIXFMT_GREY8, lut.width, lut.height);
		catacal_remap(&lut, &src, &out, NULL);
		for (y = 0; y < lut.height; y++)
			for (x = 0; x < lut.width; x++) {
				double px[2];
				int where, d;

				catacal_lut_map(&m, &s, &v[0], x, y, px, &where);
				if (where != CATACAL_LUT_INSIDE)
					continue;
				d = abs((int)floor(ref_bilinear(&src, px[0], px[1]) + 0.5) -
				        out.data[(size_t)y * out.stride + x]);
				hist[d > 3 ? 3 : d]++;
				worst = d > worst ? d : worst;
				npx++;
			}
		printf("| %s | %ld | %.2f %% | %.2f %% | %.3f %% | %.4f %% | %d |\n",
		       b ? "camera-like (4x4 supersampled, blur sigma 1 px)"
		         : "sharp (4x4 supersampled, no blur)",
		       npx, 100.0 * hist[0] / npx, 100.0 * hist[1] / npx, 100.0 * hist[2] / npx,
		       100.0 * hist[3] / npx, worst);
		catacal_image_free(&src);
		catacal_image_free(&out);
		catacal_lut_free(&lut);
	}
	printf("\nWhy: the table moves each sample by up to 1/128 px along u and v (half a step); "
	       "where neighbouring pixels differ by at most g gray levels that changes the\n"
	       "interpolated value by at most g/64, and two values less than 1 apart round at most "
	       "1 apart: 1 gray level is guaranteed where g < 64 (g < 32 with 5 bits),\n"
	       "which blurred (camera) frames meet and sharp synthetic edges need not.\n\n");
}

static void builds(void)
{
	const int rounds = 31;
	struct catacal_model m;
	struct catacal_lut_source s;
	struct catacal_view v[4];
	const char *names[4];
	uint32_t *buf = malloc(1440 * 480 * 4);
	int n = nviews(v, names), k, r;

	model_640(&m);
	catacal_lut_source_default(&s, 640, 480);
	printf("Table build, one thread, %d rounds (ms)\n\n| view | median | fastest | ns per "
	       "pixel (median) |\n| --- | --- | --- | --- |\n",
	       rounds);
	for (k = 0; k < n; k++) {
		double t[31], best = 1e9, med;
		struct catacal_lut lut;

		for (r = 0; r < rounds; r++) {
			double t0 = bench_now();

			catacal_lut_build(&m, &s, &v[k], buf, 1440 * 480 * 4, &lut);
			t[r] = bench_now() - t0;
			best = fmin(best, t[r]);
		}
		med = bench_median(t, rounds);
		printf("| %s | %.2f | %.2f | %.1f |\n", names[k], 1e3 * med, 1e3 * best,
		       1e9 * med / (lut.width * lut.height));
	}
	printf("\n");
	free(buf);
}

/*
 * Run catacal-unwarp and return the peak RSS it reports (VmHWM of its own address space;
 * getrusage's ru_maxrss of a child would include this process's size at the fork).
 */
static long peak_rss(const char *args)
{
	char cmd[9000], line[1024];
	long kib = -1;
	FILE *p;

	snprintf(cmd, sizeof cmd, "%s 2>&1", args);
	p = popen(cmd, "r");
	while (p && fgets(line, sizeof line, p)) {
		char *q = strstr(line, "peak RSS ");

		if (q)
			kib = strtol(q + 9, NULL, 10);
	}
	if (!p || pclose(p) != 0)
		return -1;
	return kib;
}

static void memory(const char *self)
{
	char dir[] = "/tmp/catacal-bench-XXXXXX", bin[4200], lutbin[4200], path[4400], cmd[9000];
	char *copy = strdup(self);
	struct catacal_model m;
	struct catacal_params par;
	struct catacal_image img, yuyv;
	FILE *f;
	int i, x, y;
	long base, one, many, stream, stream_rgb, stream2;

	const char *here = dirname(copy);

	snprintf(bin, sizeof bin, "%.4000s/../bin/catacal-unwarp", here);
	snprintf(lutbin, sizeof lutbin, "%.4000s/../bin/catacal-lut", here);
	free(copy);
	if (!mkdtemp(dir) || access(bin, X_OK) != 0) {
		printf("Peak RSS: %s not found, skipped\n", bin);
		return;
	}
	model_640(&m);
	catacal_params_init(&par);
	par.model = m;
	par.width = 640;
	par.height = 480;
	snprintf(path, sizeof path, "%s/cam.params", dir);
	catacal_params_write(path, &par, NULL);
	snprintf(cmd, sizeof cmd, "'%s' -q '%s' --view pano --height 360 -o '%s/pano.lut'",
	         lutbin, path, dir);
	if (system(cmd) != 0) {
		printf("Peak RSS: catacal-lut failed, skipped\n");
		return;
	}
	render(&m, 1.0, &img);
	snprintf(path, sizeof path, "%s/frames", dir);
	mkdir(path, 0777);
	for (i = 0; i < 30; i++) {
		snprintf(path, sizeof path, "%s/frames/f%02d.pgm", dir, i);
		catacal_pnm_write(path, &img, NULL);
	}
	catacal_image_alloc(&yuyv, CATACAL_PIXFMT_YUYV, 640, 480);
	for (y = 0; y < 480; y++)
		for (x = 0; x < 640; x++) {
			yuyv.data[y * yuyv.stride + 2 * x] = img.data[y * img.stride + x];
			yuyv.data[y * yuyv.stride + 2 * x + 1] = 128;
		}
	snprintf(path, sizeof path, "%s/stream.yuyv", dir);
	f = fopen(path, "wb");
	for (i = 0; i < 300; i++)
		fwrite(yuyv.data, 1, 640 * 480 * 2, f);
	fclose(f);
	/* the floor: a 1-pixel table and a 2x2 frame */
	snprintf(cmd, sizeof cmd,
	         "'%s' -q '%s/cam.params' --view perspective --width 1 --height 1 --source 2x2 "
	         "-o '%s/tiny.lut' 2>/dev/null",
	         lutbin, dir, dir);
	{
		struct catacal_image tiny;

		catacal_image_alloc(&tiny, CATACAL_PIXFMT_GREY8, 2, 2);
		snprintf(path, sizeof path, "%s/tiny.pgm", dir);
		catacal_pnm_write(path, &tiny, NULL);
		catacal_image_free(&tiny);
	}
	base = -1;
	if (system(cmd) == 0) {
		snprintf(cmd, sizeof cmd, "'%s' '%s/tiny.lut' '%s/tiny.pgm' -o '%s/tiny-out.pgm'", bin,
		         dir, dir, dir);
		base = peak_rss(cmd);
	}
	snprintf(cmd, sizeof cmd, "'%s' '%s/pano.lut' '%s/frames/f00.pgm' -o '%s/out.pgm'", bin, dir,
	         dir, dir);
	one = peak_rss(cmd);
	snprintf(cmd, sizeof cmd, "'%s' '%s/pano.lut' '%s/frames' -o '%s/out'", bin, dir, dir, dir);
	many = peak_rss(cmd);
	snprintf(cmd, sizeof cmd, "'%s' --yuyv '%s/pano.lut' '%s/stream.yuyv' -o '%s/stream.out'",
	         bin, dir, dir, dir);
	stream = peak_rss(cmd);
	snprintf(cmd, sizeof cmd,
	         "'%s' --yuyv --rgb '%s/pano.lut' '%s/stream.yuyv' -o '%s/stream.out'", bin, dir,
	         dir, dir);
	stream_rgb = peak_rss(cmd);
	snprintf(cmd, sizeof cmd, "'%s' -j 2 --yuyv '%s/pano.lut' '%s/stream.yuyv' -o '%s/stream.out'",
	         bin, dir, dir, dir);
	stream2 = peak_rss(cmd);
	printf("Memory (1440x360 panorama from 640x480 frames)\n\n");
	printf("| what | bytes |\n| --- | --- |\n");
	printf("| table per output pixel | 4 |\n| table file (header 128 + entries + CRC 4) | %d |\n",
	       128 + 4 * 1440 * 360 + 4);
	printf("| GREY8 frame in / out | %d / %d |\n| YUYV frame in, RGB24 frame out | %d / %d |\n\n",
	       640 * 480, 1440 * 360, 640 * 480 * 2, 1440 * 360 * 3);
	printf("| catacal-unwarp run (VmHWM it reports) | peak RSS (KiB) |\n| --- | --- |\n");
	printf("| the process alone (a 1-pixel table, a 2x2 frame) | %ld |\n", base);
	printf("| one PGM frame | %ld |\n", one);
	printf("| a directory of 30 PGM frames | %ld |\n", many);
	printf("| a raw YUYV stream of 300 frames -> gray | %ld |\n", stream);
	printf("| a raw YUYV stream of 300 frames -> RGB24 | %ld |\n", stream_rgb);
	printf("| the same -> gray, 2 threads | %ld |\n\n", stream2);
	printf("Above the process itself: the table (2025 KiB) and one input and one output frame "
	       "(plus, for PGM/PPM files, the file's bytes while it is decoded and encoded),\n"
	       "whatever the number of frames.\n\n");
	snprintf(cmd, sizeof cmd, "rm -rf '%s'", dir);
	if (system(cmd) != 0)
		fprintf(stderr, "could not remove %s\n", dir);
	catacal_image_free(&img);
	catacal_image_free(&yuyv);
}

int main(int argc, char **argv)
{
	(void)argc;
	printf("catacal unwarp tables: geometry, build time, memory (one thread; the machine is "
	       "shared: build times are medians, compare them within a run)\n\n");
	geometry();
	builds();
	memory(argv[0]);
	return 0;
}
