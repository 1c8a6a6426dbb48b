/*
 * The V4L2 grabber's internals, shared by its files (catacal/grab.h is the API):
 *
 *     grab.c          the device's phases (open, init, start, read, stop, uninit, close)
 *                     and the public calls that walk them
 *     grab_format.c   format names, the format choice and the options (pure)
 *     grab_control.c  formats, sizes and controls as the device lists them; setting one
 *
 * Not installed; every symbol is catacal__grab_*.
 */
#ifndef CATACAL_GRAB_INT_H
#define CATACAL_GRAB_INT_H

#include <errno.h>
#include <fcntl.h>
#include <limits.h>
#include <poll.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>
#include <sys/ioctl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#include <linux/videodev2.h>

#include "catacal/grab.h"
#include "grab_mjpeg.h"
#include "host.h"
#include "imageio_int.h"

#define MAX_FORMATS 64      /* formats looked at when choosing one */
#define MAX_BUFFERS CATACAL_GRAB_MAX_BUFFERS /* catacal_grab_options.buffers upper limit */
#define MAX_CONTROLS 1024   /* controls looked at by index (VIDIOC_QUERYCTRL NEXT_CTRL) */
#define MAX_MENU_ITEMS 256  /* menu items looked at when matching a name */

struct grab_buffer {
	void *start;   /* mmap'ed address */
	size_t length; /* mmap'ed length (VIDIOC_QUERYBUF) */
};

struct catacal_grab {
	int fd;
	char path[64];
	struct v4l2_capability cap;

	/* after dev_init */
	int configured;
	struct catacal_grab_options opt;
	struct v4l2_format fmt; /* as the driver returned it */
	enum catacal_grab_format kind;
	int width, height, bpl;  /* checked copies of fmt.fmt.pix */
	size_t need;             /* bytes of one frame: (height - 1) * bpl + width * bpp */
	struct grab_buffer bufs[MAX_BUFFERS];
	unsigned nbufs;

	/* MJPEG */
	uint8_t *decoded; /* the decoded frame's luma, width x height, rows packed */
	size_t decoded_size;
	char why[128];    /* why the last frame was dropped */

	/* after dev_start */
	int streaming;
	int held; /* index of the buffer lent to the caller, -1 if none */

	uint8_t *grey;  /* luma copies for catacal_grab_grey() (YUYV, RGB24) */
	uint16_t *acc;  /* accumulator for catacal_grab_average() */

	unsigned long frames, corrupted;
};

/* helpers (grab.c) */
int catacal__grab_xioctl(int fd, unsigned long request, void *arg);
void catacal__grab_fourcc_text(uint32_t f, char out[5]);
void catacal__grab_copy_str(char *dst, size_t size, const void *src, size_t srclen);
int catacal__grab_dev_error(const struct catacal_grab *g, struct catacal_diag *diag,
                            const char *what, int code);
enum catacal_grab_format catacal__grab_kind_of(uint32_t fourcc);
int catacal__grab_kind_bytes(enum catacal_grab_format k);
void catacal__grab_control_key(const char *name, char *key, size_t size);

#endif /* CATACAL_GRAB_INT_H */
