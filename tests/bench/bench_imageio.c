/*
 * Image readers: time and peak memory of reading one file.
 *
 * Each read runs in a child process (fork), so the peak resident set the kernel reports
 * for that child (wait4's ru_maxrss) is the reader's own peak plus the small base of this
 * program, which is measured the same way with a child that reads nothing and printed.
 * The time is the median of the reads in the children.
 *
 *   bench_imageio          5 Mpx (2592x1944): PGM 8 and 16-bit (catacal_pnm_read), the
 *                          same picture as PNG, gray JPEG and colour JPEG
 *                          (catacal_image_read)
 *   bench_imageio --big    also a 16384x16384 PGM (268 MB; needs ~2 GB free)
 */
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/resource.h>
#include <sys/types.h>
#include <sys/wait.h>
#include <unistd.h>

#include "bench/bench.h"
#include "catacal/image.h"
#include "catacal/imageio.h"

/* Write a w x h PGM (maxval 255 or 65535) of a smooth pattern, streaming. */
static int make_pgm(const char *path, int w, int h, int maxval)
{
	FILE *f = fopen(path, "wb");
	unsigned char *row;
	int x, y, bps = maxval > 255 ? 2 : 1;

	if (!f)
		return -1;
	row = malloc((size_t)w * (size_t)bps);
	if (!row) {
		fclose(f);
		return -1;
	}
	fprintf(f, "P5\n%d %d\n%d\n", w, h, maxval);
	for (y = 0; y < h; y++) {
		for (x = 0; x < w; x++) {
			unsigned v = (unsigned)((x * 7 + y * 3) & 0xff);

			if (bps == 1) {
				row[x] = (unsigned char)v;
			} else {
				row[2 * x] = (unsigned char)v;
				row[2 * x + 1] = (unsigned char)(x & 0xff);
			}
		}
		fwrite(row, (size_t)bps, (size_t)w, f);
	}
	free(row);
	return fclose(f) == 0 ? 0 : -1;
}

/* Read @p path (or nothing) in a child; its peak RSS in kB and its read time in s. */
static int child_read(const char *path, enum catacal_pnm_want want, int generic,
                      long *maxrss_kb, double *seconds)
{
	int fds[2], status;
	pid_t pid;
	struct rusage ru;

	if (pipe(fds) != 0)
		return -1;
	pid = fork();
	if (pid < 0)
		return -1;
	if (pid == 0) {
		struct catacal_image img;
		double t0 = bench_now(), dt;
		int rc = 0;

		close(fds[0]);
		if (path) {
			rc = generic ? catacal_image_read(path, (enum catacal_image_want)want, 0, &img,
			                                  NULL)
			             : catacal_pnm_read(path, want, &img, NULL);
			if (rc == 0) {
				bench_sink = img.data[img.height / 2 * img.stride];
				catacal_image_free(&img);
			}
		}
		dt = bench_now() - t0;
		if (write(fds[1], &dt, sizeof dt) != (ssize_t)sizeof dt)
			_exit(3);
		_exit(rc ? 2 : 0);
	}
	close(fds[1]);
	if (read(fds[0], seconds, sizeof *seconds) != (ssize_t)sizeof *seconds)
		*seconds = -1.0;
	close(fds[0]);
	if (wait4(pid, &status, 0, &ru) != pid || !WIFEXITED(status) || WEXITSTATUS(status))
		return -1;
	*maxrss_kb = ru.ru_maxrss;
	return 0;
}

static void bench_file(const char *label, const char *path, enum catacal_pnm_want want,
                       int generic, double image_mb, int runs, long base_kb)
{
	double t[9];
	long peak = 0, rss;
	int i;

	for (i = 0; i < runs; i++) {
		if (child_read(path, want, generic, &rss, &t[i]) != 0) {
			printf("%-34s  read failed\n", label);
			return;
		}
		peak = rss > peak ? rss : peak;
	}
	printf("%-34s %9.1f ms %9.1f MB %8.1f MB %7.2fx\n", label, 1e3 * bench_median(t, runs),
	       image_mb, (peak - base_kb) / 1024.0, (peak - base_kb) / 1024.0 / image_mb);
}

/* The 5 Mpx picture as PNG, gray JPEG and colour JPEG (q90), read as GREY8. */
static void encoded_files(const char *dir, long base_kb)
{
	static const struct {
		const char *label, *name;
		enum catacal_filetype type;
		int colour;
	} f[] = {
		{"2592x1944 PNG gray -> GREY8", "g.png", CATACAL_FILETYPE_PNG, 0},
		{"2592x1944 PNG RGB -> GREY8", "c.png", CATACAL_FILETYPE_PNG, 1},
		{"2592x1944 JPEG gray q90 -> GREY8", "g.jpg", CATACAL_FILETYPE_JPEG, 0},
		{"2592x1944 JPEG 4:2:0 q90 -> GREY8", "c.jpg", CATACAL_FILETYPE_JPEG, 1},
		{"2592x1944 JPEG 4:2:0 q90 -> RGB24", "c.jpg", CATACAL_FILETYPE_JPEG, 1},
	};
	struct catacal_image g, c;
	char path[160];
	size_t i;
	int x, y;

	if (catacal_image_alloc(&g, CATACAL_PIXFMT_GREY8, 2592, 1944) ||
	    catacal_image_alloc(&c, CATACAL_PIXFMT_RGB24, 2592, 1944))
		return;
	for (y = 0; y < 1944; y++)
		for (x = 0; x < 2592; x++) {
			uint8_t v = (uint8_t)(128 + 100 * ((x / 37 + y / 29) % 2) - 50 + (x * 3 + y) % 7);

			g.data[(size_t)y * 2592 + (size_t)x] = v;
			c.data[3 * ((size_t)y * 2592 + (size_t)x)] = v;
			c.data[3 * ((size_t)y * 2592 + (size_t)x) + 1] = (uint8_t)(v / 2 + 40);
			c.data[3 * ((size_t)y * 2592 + (size_t)x) + 2] = (uint8_t)(255 - v);
		}
	/* every file first: the children must not inherit the pictures (their RSS would) */
	for (i = 0; i < sizeof f / sizeof f[0]; i++) {
		unsigned char *buf;
		size_t len;
		FILE *fp;

		snprintf(path, sizeof path, "%s/%s", dir, f[i].name);
		if (catacal_image_encode(f[i].colour ? &c : &g, f[i].type, 90, &buf, &len, NULL))
			continue;
		fp = fopen(path, "wb");
		if (fp) {
			fwrite(buf, 1, len, fp);
			fclose(fp);
		}
		free(buf);
	}
	catacal_image_free(&g);
	catacal_image_free(&c);
	for (i = 0; i < sizeof f / sizeof f[0]; i++) {
		int rgb = strstr(f[i].label, "RGB24") != NULL;

		snprintf(path, sizeof path, "%s/%s", dir, f[i].name);
		bench_file(f[i].label, path, rgb ? CATACAL_PNM_RGB24 : CATACAL_PNM_GREY8, 1,
		           2592.0 * 1944 * (rgb ? 3 : 1) / 1048576.0, 5, base_kb);
	}
	for (i = 0; i < sizeof f / sizeof f[0]; i++) {
		snprintf(path, sizeof path, "%s/%s", dir, f[i].name);
		unlink(path);
	}
}

int main(int argc, char **argv)
{
	char dir[] = "/tmp/catacal-bench-imageio-XXXXXX", path[128];
	int big = argc > 1 && strcmp(argv[1], "--big") == 0;
	long base_kb;
	double dummy;

	if (!mkdtemp(dir)) {
		perror("mkdtemp");
		return 1;
	}
	if (child_read(NULL, CATACAL_PNM_ANY, 0, &base_kb, &dummy) != 0)
		return 1;
	printf("image readers: median of the reads, peak RSS above this program's base of "
	       "%.1f MB (ru_maxrss of a forked child)\n\n",
	       base_kb / 1024.0);
	printf("%-34s %12s %12s %11s %8s\n", "file -> output", "read time", "image", "peak",
	       "ratio");

	snprintf(path, sizeof path, "%s/5mpx.pgm", dir);
	if (make_pgm(path, 2592, 1944, 255) == 0)
		bench_file("2592x1944 PGM 8-bit -> GREY8", path, CATACAL_PNM_GREY8, 0,
		           2592.0 * 1944 / 1048576.0, 9, base_kb);
	unlink(path);
	snprintf(path, sizeof path, "%s/5mpx16.pgm", dir);
	if (make_pgm(path, 2592, 1944, 65535) == 0) {
		bench_file("2592x1944 PGM 16-bit -> GREY8", path, CATACAL_PNM_GREY8, 0,
		           2592.0 * 1944 / 1048576.0, 5, base_kb);
		bench_file("2592x1944 PGM 16-bit -> GREY16", path, CATACAL_PNM_ANY, 0,
		           2592.0 * 1944 * 2 / 1048576.0, 5, base_kb);
	}
	unlink(path);
	encoded_files(dir, base_kb);
	if (big) {
		snprintf(path, sizeof path, "%s/big.pgm", dir);
		if (make_pgm(path, 16384, 16384, 255) == 0)
			bench_file("16384x16384 PGM 8-bit -> GREY8", path, CATACAL_PNM_GREY8, 0,
			           16384.0 * 16384 / 1048576.0, 1, base_kb);
		unlink(path);
	}
	rmdir(dir);
	return 0;
}
