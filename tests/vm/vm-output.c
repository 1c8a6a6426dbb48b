/*
 * catacal-vm-output: feed PGM images to a V4L2 *output* device (vivid's HDMI output, looped
 * to its HDMI capture) so that check-vm can grab them back. Test code for the VM only.
 *
 *   catacal-vm-output [-d /dev/video1] [-f grey|yuyv] [-t SECONDS] [-r READY] IMAGE.pgm...
 *
 * Sets the output format to the images' size, maps 8 buffers, fills them in turn with
 * the images (cycling), starts streaming and keeps refilling each buffer the driver
 * returns until SECONDS have passed (default 30) or SIGTERM/SIGINT arrives. YUYV carries
 * the gray levels as Y with neutral chroma (U = V = 128). Writes READY (a file) once the
 * driver has taken back its first buffer, i.e. once frames really flow.
 */
#include <errno.h>
#include <fcntl.h>
#include <getopt.h>
#include <poll.h>
#include <signal.h>
#include <stdarg.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/ioctl.h>
#include <sys/mman.h>
#include <time.h>
#include <unistd.h>

#include <linux/videodev2.h>

#include "catacal.h"

#define NBUF 8 /* 133 ms of slack at 60 Hz before the output runs dry */
#define MAX_IMAGES 16

static volatile sig_atomic_t stop;

static void on_signal(int sig)
{
	(void)sig;
	stop = 1;
}

static void die(const char *fmt, ...) __attribute__((format(printf, 1, 2), noreturn));

static void die(const char *fmt, ...)
{
	va_list ap;

	fprintf(stderr, "catacal-vm-output: ");
	va_start(ap, fmt);
	vfprintf(stderr, fmt, ap);
	va_end(ap);
	fputc('\n', stderr);
	exit(EXIT_FAILURE);
}

static int xioctl(int fd, unsigned long req, void *arg)
{
	int r;

	do
		r = ioctl(fd, req, arg);
	while (r == -1 && errno == EINTR);
	return r;
}

static double now_s(void)
{
	struct timespec ts;

	clock_gettime(CLOCK_MONOTONIC, &ts);
	return (double)ts.tv_sec + ts.tv_nsec * 1e-9;
}

static void fill(uint8_t *dst, uint32_t bpl, const struct catacal_image *img, int yuyv)
{
	int x, y;

	for (y = 0; y < img->height; y++) {
		const uint8_t *src = img->data + (size_t)y * img->stride;
		uint8_t *row = dst + (size_t)y * bpl;

		if (!yuyv) {
			memcpy(row, src, (size_t)img->width);
			continue;
		}
		for (x = 0; x < img->width; x++) {
			row[2 * x] = src[x];
			row[2 * x + 1] = 128;
		}
	}
}

int main(int argc, char **argv)
{
	struct catacal_image img[MAX_IMAGES];
	struct catacal_diag diag;
	struct v4l2_format fmt;
	struct v4l2_requestbuffers req;
	enum v4l2_buf_type type = V4L2_BUF_TYPE_VIDEO_OUTPUT;
	const char *dev = "/dev/video1", *ready = NULL;
	void *map[NBUF];
	size_t len[NBUF];
	double seconds = 30, end;
	unsigned long shown = 0;
	int c, fd, i, n, yuyv = 0, next = 0, announced = 0;

	while ((c = getopt(argc, argv, "d:f:t:r:")) != -1) {
		switch (c) {
		case 'd': dev = optarg; break;
		case 'f': yuyv = strcmp(optarg, "yuyv") == 0; break;
		case 't': seconds = atof(optarg); break;
		case 'r': ready = optarg; break;
		default: die("usage: catacal-vm-output [-d DEV] [-f grey|yuyv] [-t S] [-r READY] PGM...");
		}
	}
	n = argc - optind;
	if (n < 1 || n > MAX_IMAGES)
		die("give 1 .. %d images", MAX_IMAGES);
	for (i = 0; i < n; i++) {
		if (catacal_pnm_read(argv[optind + i], CATACAL_PNM_GREY8, &img[i], &diag))
			die("%s", diag.msg);
		if (img[i].width != img[0].width || img[i].height != img[0].height)
			die("%s: the images differ in size", argv[optind + i]);
	}
	signal(SIGTERM, on_signal);
	signal(SIGINT, on_signal);

	fd = open(dev, O_RDWR | O_NONBLOCK);
	if (fd < 0)
		die("%s: %s", dev, strerror(errno));
	memset(&fmt, 0, sizeof fmt);
	fmt.type = V4L2_BUF_TYPE_VIDEO_OUTPUT;
	fmt.fmt.pix.width = (uint32_t)img[0].width;
	fmt.fmt.pix.height = (uint32_t)img[0].height;
	fmt.fmt.pix.pixelformat = yuyv ? V4L2_PIX_FMT_YUYV : V4L2_PIX_FMT_GREY;
	fmt.fmt.pix.field = V4L2_FIELD_NONE;
	if (xioctl(fd, VIDIOC_S_FMT, &fmt) != 0)
		die("%s: VIDIOC_S_FMT: %s", dev, strerror(errno));
	if ((int)fmt.fmt.pix.width != img[0].width || (int)fmt.fmt.pix.height != img[0].height ||
	    fmt.fmt.pix.pixelformat != (yuyv ? V4L2_PIX_FMT_YUYV : V4L2_PIX_FMT_GREY))
		die("%s: the driver set %ux%u (set the DV timings first)", dev, fmt.fmt.pix.width,
		    fmt.fmt.pix.height);
	if (fmt.fmt.pix.bytesperline < (uint32_t)img[0].width * (yuyv ? 2u : 1u))
		die("%s: bytesperline %u too small", dev, fmt.fmt.pix.bytesperline);

	memset(&req, 0, sizeof req);
	req.count = NBUF;
	req.type = V4L2_BUF_TYPE_VIDEO_OUTPUT;
	req.memory = V4L2_MEMORY_MMAP;
	if (xioctl(fd, VIDIOC_REQBUFS, &req) != 0 || req.count < 2 || req.count > NBUF)
		die("%s: VIDIOC_REQBUFS: %s (%u buffers)", dev, strerror(errno), req.count);
	for (i = 0; i < (int)req.count; i++) {
		struct v4l2_buffer b;

		memset(&b, 0, sizeof b);
		b.type = V4L2_BUF_TYPE_VIDEO_OUTPUT;
		b.memory = V4L2_MEMORY_MMAP;
		b.index = (uint32_t)i;
		if (xioctl(fd, VIDIOC_QUERYBUF, &b) != 0)
			die("%s: VIDIOC_QUERYBUF: %s", dev, strerror(errno));
		if (b.length < fmt.fmt.pix.bytesperline * fmt.fmt.pix.height)
			die("%s: buffer %d too small", dev, i);
		len[i] = b.length;
		map[i] = mmap(NULL, b.length, PROT_READ | PROT_WRITE, MAP_SHARED, fd, b.m.offset);
		if (map[i] == MAP_FAILED)
			die("%s: mmap: %s", dev, strerror(errno));
		fill(map[i], fmt.fmt.pix.bytesperline, &img[next], yuyv);
		next = (next + 1) % n;
		b.bytesused = fmt.fmt.pix.bytesperline * fmt.fmt.pix.height;
		b.field = V4L2_FIELD_NONE;
		if (xioctl(fd, VIDIOC_QBUF, &b) != 0)
			die("%s: VIDIOC_QBUF: %s", dev, strerror(errno));
	}
	if (xioctl(fd, VIDIOC_STREAMON, &type) != 0)
		die("%s: VIDIOC_STREAMON: %s", dev, strerror(errno));

	end = now_s() + seconds;
	while (!stop && now_s() < end) {
		struct pollfd p = {fd, POLLOUT, 0};
		struct v4l2_buffer b;
		int r = poll(&p, 1, 200);

		if (r < 0 && errno == EINTR)
			continue;
		if (r < 0)
			die("%s: poll: %s", dev, strerror(errno));
		if (r == 0)
			continue;
		memset(&b, 0, sizeof b);
		b.type = V4L2_BUF_TYPE_VIDEO_OUTPUT;
		b.memory = V4L2_MEMORY_MMAP;
		if (xioctl(fd, VIDIOC_DQBUF, &b) != 0) {
			if (errno == EAGAIN)
				continue;
			die("%s: VIDIOC_DQBUF: %s", dev, strerror(errno));
		}
		if (b.index >= req.count)
			die("%s: buffer index %u", dev, b.index);
		if (!announced && ready) {
			FILE *f = fopen(ready, "w");

			if (f)
				fclose(f);
			announced = 1;
		}
		shown++;
		fill(map[b.index], fmt.fmt.pix.bytesperline, &img[next], yuyv);
		next = (next + 1) % n;
		b.bytesused = fmt.fmt.pix.bytesperline * fmt.fmt.pix.height;
		b.field = V4L2_FIELD_NONE;
		if (xioctl(fd, VIDIOC_QBUF, &b) != 0)
			die("%s: VIDIOC_QBUF: %s", dev, strerror(errno));
	}
	xioctl(fd, VIDIOC_STREAMOFF, &type);
	for (i = 0; i < (int)req.count; i++)
		munmap(map[i], len[i]);
	close(fd);
	for (i = 0; i < n; i++)
		catacal_image_free(&img[i]);
	fprintf(stderr, "catacal-vm-output: %lu frames shown\n", shown);
	return EXIT_SUCCESS;
}
