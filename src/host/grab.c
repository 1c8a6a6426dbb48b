/*
 * The V4L2 grabber. The structure follows the kernel's capture.c example
 * (Documentation/userspace-api/media/v4l/capture.c): every ioctl argument is zeroed
 * before use, ioctls and poll() are retried on EINTR and on nothing else, and the life of
 * the device is split into one function per phase:
 *
 *     dev_open -> dev_init -> dev_start -> dev_read ... -> dev_stop -> dev_uninit -> dev_close
 *
 * The public functions after the phases check the handle's state and call
 * these. Where capture.c exits on an error, these return a code with a sentence in the
 * caller's struct catacal_diag.
 *
 * What the driver reports is checked before use: bytesperline against width x bytes per
 * pixel, each buffer's mapped length against the bytes the format needs, the index of a
 * dequeued buffer against the number mapped, and bytesused only to reject short frames
 * (and, for MJPEG, clamped to the mapped length). sizeimage is never used.
 *
 * MJPEG frames are decoded by the library's JPEG reader (src/host/jpeg.c, libjpeg-turbo)
 * into their luma, the JPEG's Y channel, and refused as it refuses damaged files; nothing
 * else converts pixels here, so the uncompressed formats reach
 * the caller exactly as the driver wrote them.
 */

#include "grab_int.h"

/* ---- helpers ------------------------------------------------------------------------ */

int catacal__grab_xioctl(int fd, unsigned long request, void *arg)
{
	int r;

	do
		r = ioctl(fd, request, arg);
	while (r == -1 && errno == EINTR);
	return r;
}

void catacal__grab_fourcc_text(uint32_t f, char out[5])
{
	int i;

	for (i = 0; i < 4; i++) {
		char c = (char)((f >> (8 * i)) & 0xff);

		out[i] = (c >= 32 && c < 127) ? c : '?';
	}
	out[4] = '\0';
}

void catacal__grab_copy_str(char *dst, size_t size, const void *src, size_t srclen)
{
	size_t n = strnlen((const char *)src, srclen);

	if (n >= size)
		n = size - 1;
	memcpy(dst, src, n);
	dst[n] = '\0';
}

/* An error of the device itself: vanished (ENODEV) or failed (EIO), else generic. */
int catacal__grab_dev_error(const struct catacal_grab *g, struct catacal_diag *diag, const char *what,
                     int err)
{
	if (err == ENODEV || err == ENXIO)
		return catacal_diag_set(diag, CATACAL_E_GRAB_GONE,
		                        "%s: the device vanished (%s: %s) — was the camera unplugged?",
		                        g->path, what, strerror(err));
	if (err == EIO)
		return catacal_diag_set(diag, CATACAL_E_GRAB_GONE,
		                        "%s: the device failed while streaming (%s: %s) — check the "
		                        "cable and the kernel log (dmesg)",
		                        g->path, what, strerror(err));
	if (err == EBUSY)
		return catacal_diag_set(diag, CATACAL_E_GRAB_BUSY,
		                        "%s is busy (%s: %s): another program is capturing from it",
		                        g->path, what, strerror(err));
	return catacal_diag_set(diag, CATACAL_E_GRAB, "%s: %s failed: %s", g->path, what,
	                        strerror(err));
}

enum catacal_grab_format catacal__grab_kind_of(uint32_t fourcc)
{
	switch (fourcc) {
	case V4L2_PIX_FMT_GREY: return CATACAL_GRAB_GREY;
	case V4L2_PIX_FMT_YUYV: return CATACAL_GRAB_YUYV;
	case V4L2_PIX_FMT_RGB24: return CATACAL_GRAB_RGB24;
	case V4L2_PIX_FMT_MJPEG:
	case V4L2_PIX_FMT_JPEG: return CATACAL_GRAB_MJPEG;
	}
	return CATACAL_GRAB_AUTO;
}

int catacal__grab_kind_bytes(enum catacal_grab_format k)
{
	switch (k) {
	case CATACAL_GRAB_GREY: return 1;
	case CATACAL_GRAB_YUYV: return 2;
	case CATACAL_GRAB_RGB24: return 3;
	default: return 0; /* compressed */
	}
}

/* The control key v4l2-ctl uses: lower case alphanumerics, each run of anything else
 * between two of them turned into one '_'. */
void catacal__grab_control_key(const char *name, char *key, size_t size)
{
	size_t n = 0;
	int gap = 0;

	for (; *name && n + 2 < size; name++) {
		unsigned char c = (unsigned char)*name;

		if ((c >= '0' && c <= '9') || (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z')) {
			if (gap && n)
				key[n++] = '_';
			gap = 0;
			key[n++] = (char)(c >= 'A' && c <= 'Z' ? c - 'A' + 'a' : c);
		} else {
			gap = 1;
		}
	}
	key[n] = '\0';
}

/* ---- phase 1: open ------------------------------------------------------------------ */

static int dev_open(struct catacal_grab *g, const char *device, struct catacal_diag *diag)
{
	struct stat st;
	uint32_t caps;
	size_t i, len = strlen(device);
	int err;

	/* an index: "0" is /dev/video0 */
	for (i = 0; i < len && device[i] >= '0' && device[i] <= '9'; i++)
		;
	if (len > 0 && len <= 3 && i == len)
		snprintf(g->path, sizeof g->path, "/dev/video%s", device);
	else if (len >= sizeof g->path)
		return catacal_diag_set(diag, CATACAL_E_INVAL, "device path too long: %.60s...",
		                        device);
	else
		memcpy(g->path, device, len + 1);

	if (stat(g->path, &st) != 0) {
		err = errno;
		if (err == ENOENT || err == ENOTDIR)
			return catacal_diag_set(diag, CATACAL_E_GRAB_NO_DEVICE,
			                        "%s: no such device — is the camera plugged in? "
			                        "(ls /dev/video* lists the video nodes)",
			                        g->path);
		return catacal_diag_set(diag, CATACAL_E_GRAB, "%s: %s", g->path, strerror(err));
	}
	if (!S_ISCHR(st.st_mode))
		return catacal_diag_set(diag, CATACAL_E_GRAB_NOT_CAPTURE,
		                        "%s is not a device node, so not a camera", g->path);
	g->fd = open(g->path, O_RDWR | O_NONBLOCK | O_CLOEXEC);
	if (g->fd < 0) {
		err = errno;
		switch (err) {
		case ENOENT:
			return catacal_diag_set(diag, CATACAL_E_GRAB_NO_DEVICE,
			                        "%s: no such device (it vanished while opening)",
			                        g->path);
		case ENODEV:
		case ENXIO:
			return catacal_diag_set(diag, CATACAL_E_GRAB_NO_DEVICE,
			                        "%s: the node exists but no device is behind it (%s)",
			                        g->path, strerror(err));
		case EBUSY:
			return catacal_diag_set(diag, CATACAL_E_GRAB_BUSY,
			                        "%s is busy: another program has it open", g->path);
		case EACCES:
		case EPERM:
			return catacal_diag_set(diag, CATACAL_E_GRAB,
			                        "%s: permission denied — add the user to group 'video' "
			                        "or run as root",
			                        g->path);
		default:
			return catacal_diag_set(diag, CATACAL_E_GRAB, "%s: cannot open: %s", g->path,
			                        strerror(err));
		}
	}

	memset(&g->cap, 0, sizeof g->cap);
	if (catacal__grab_xioctl(g->fd, VIDIOC_QUERYCAP, &g->cap) != 0) {
		err = errno;
		if (err == ENODEV)
			return catacal__grab_dev_error(g, diag, "VIDIOC_QUERYCAP", err);
		return catacal_diag_set(diag, CATACAL_E_GRAB_NOT_CAPTURE,
		                        "%s is not a V4L2 video device (VIDIOC_QUERYCAP: %s)", g->path,
		                        strerror(err));
	}
	caps = (g->cap.capabilities & V4L2_CAP_DEVICE_CAPS) ? g->cap.device_caps
	                                                     : g->cap.capabilities;
	if (!(caps & V4L2_CAP_VIDEO_CAPTURE)) {
		char card[sizeof g->cap.card + 1];

		catacal__grab_copy_str(card, sizeof card, g->cap.card, sizeof g->cap.card);
		if (caps & V4L2_CAP_VIDEO_CAPTURE_MPLANE)
			return catacal_diag_set(diag, CATACAL_E_GRAB_NOT_CAPTURE,
			                        "%s (%s) offers only multi-planar capture, which catacal "
			                        "does not support",
			                        g->path, card);
		if (caps & (V4L2_CAP_VIDEO_OUTPUT | V4L2_CAP_VIDEO_OUTPUT_MPLANE))
			return catacal_diag_set(diag, CATACAL_E_GRAB_NOT_CAPTURE,
			                        "%s (%s) is a video output device, not a capture device "
			                        "— try another /dev/video* node",
			                        g->path, card);
		if (caps & V4L2_CAP_META_CAPTURE)
			return catacal_diag_set(diag, CATACAL_E_GRAB_NOT_CAPTURE,
			                        "%s (%s) is a metadata node, not the video node — try "
			                        "the node next to it",
			                        g->path, card);
		return catacal_diag_set(diag, CATACAL_E_GRAB_NOT_CAPTURE,
		                        "%s (%s) is not a video capture device (capabilities 0x%08x)",
		                        g->path, card, (unsigned)caps);
	}
	if (!(caps & V4L2_CAP_STREAMING))
		return catacal_diag_set(diag, CATACAL_E_GRAB_NOT_CAPTURE,
		                        "%s cannot stream (no V4L2_CAP_STREAMING); read() capture is "
		                        "not supported",
		                        g->path);
	return CATACAL_OK;
}

/* ---- phase 2: init (format, size, buffers) ------------------------------------------ */

/* "a, b, c" list of the formats offered, for messages */
static void list_formats(struct catacal_grab *g, char *buf, size_t size)
{
	struct catacal_grab_fmtdesc d;
	size_t n = 0;
	int i;

	buf[0] = '\0';
	for (i = 0; i < MAX_FORMATS && catacal_grab_enum_format(g, i, &d) == CATACAL_OK; i++) {
		int w = snprintf(buf + n, size - n, "%s%s", i ? ", " : "", d.fourcc_text);

		if (w < 0 || (size_t)w >= size - n)
			break;
		n += (size_t)w;
	}
	if (!buf[0])
		snprintf(buf, size, "none");
}

/* "320x180, 640x360" or "16x16 .. 4096x2160" for messages */
static void list_sizes(struct catacal_grab *g, uint32_t fourcc, char *buf, size_t size)
{
	struct catacal_grab_size s;
	size_t n = 0;
	int i, w;

	buf[0] = '\0';
	for (i = 0; i < 64 && catacal_grab_enum_size(g, fourcc, i, &s) == CATACAL_OK; i++) {
		if (s.stepwise)
			w = snprintf(buf + n, size - n, "%s%dx%d .. %dx%d", i ? ", " : "", s.width,
			             s.height, s.max_width, s.max_height);
		else
			w = snprintf(buf + n, size - n, "%s%dx%d", i ? ", " : "", s.width, s.height);
		if (w < 0 || (size_t)w >= size - n)
			break;
		n += (size_t)w;
	}
}

/* Step 1. The pixel format: what the device offers, then the preferred one. */
static int dev_init_format(struct catacal_grab *g, const struct catacal_grab_options *o,
                           uint32_t *fourcc, struct catacal_diag *diag)
{
	uint32_t offered[MAX_FORMATS];
	struct catacal_grab_fmtdesc d;
	char list[160];
	int n = 0, rc;

	while (n < MAX_FORMATS && (rc = catacal_grab_enum_format(g, n, &d)) == CATACAL_OK)
		offered[n++] = d.fourcc;
	if (rc == CATACAL_E_GRAB_GONE)
		return catacal__grab_dev_error(g, diag, "VIDIOC_ENUM_FMT", ENODEV);
	rc = catacal_grab_choose_format(o->format, offered, n, fourcc);
	if (rc) {
		list_formats(g, list, sizeof list);
		if (o->format == CATACAL_GRAB_AUTO)
			return catacal_diag_set(diag, CATACAL_E_GRAB_FORMAT,
			                        "%s offers none of GREY, YUYV, RGB3 (RGB24), MJPG; it "
			                        "offers: %s",
			                        g->path, list);
		return catacal_diag_set(diag, CATACAL_E_GRAB_FORMAT,
		                        "%s does not offer the %s format; it offers: %s (catacal "
		                        "takes grey, yuyv, rgb or mjpeg)",
		                        g->path, catacal_grab_format_name(o->format), list);
	}
	g->kind = catacal__grab_kind_of(*fourcc);
	return CATACAL_OK;
}

/* Step 2. The size: the requested one, or the device's current one. */
static int dev_init_size(struct catacal_grab *g, const struct catacal_grab_options *o,
                         uint32_t fourcc, int *width, int *height, struct catacal_diag *diag)
{
	memset(&g->fmt, 0, sizeof g->fmt);
	g->fmt.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
	if (catacal__grab_xioctl(g->fd, VIDIOC_G_FMT, &g->fmt) != 0)
		return catacal__grab_dev_error(g, diag, "VIDIOC_G_FMT", errno);
	*width = o->width ? o->width : (int)g->fmt.fmt.pix.width;
	*height = o->height ? o->height : (int)g->fmt.fmt.pix.height;

	memset(&g->fmt, 0, sizeof g->fmt);
	g->fmt.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
	g->fmt.fmt.pix.width = (uint32_t)*width;
	g->fmt.fmt.pix.height = (uint32_t)*height;
	g->fmt.fmt.pix.pixelformat = fourcc;
	g->fmt.fmt.pix.field = V4L2_FIELD_NONE;
	if (catacal__grab_xioctl(g->fd, VIDIOC_S_FMT, &g->fmt) != 0) {
		int err = errno;

		if (err == EINVAL)
			return catacal_diag_set(diag, CATACAL_E_GRAB_FORMAT,
			                        "%s refused the format %dx%d %s (VIDIOC_S_FMT: %s)",
			                        g->path, *width, *height,
			                        catacal_grab_format_name(g->kind), strerror(err));
		return catacal__grab_dev_error(g, diag, "VIDIOC_S_FMT", err);
	}
	return CATACAL_OK;
}

/* Step 3. Check what the driver made of it: the format and size asked for, usable. */
static int dev_check_size(struct catacal_grab *g, uint32_t fourcc, int width, int height,
                          struct catacal_diag *diag)
{
	char list[160], want[5], got[5];

	catacal__grab_fourcc_text(fourcc, want);
	catacal__grab_fourcc_text(g->fmt.fmt.pix.pixelformat, got);
	if (g->fmt.fmt.pix.pixelformat != fourcc)
		return catacal_diag_set(diag, CATACAL_E_GRAB_FORMAT,
		                        "%s: asked for %s, the driver set %s", g->path, want, got);
	if ((int)g->fmt.fmt.pix.width != width || (int)g->fmt.fmt.pix.height != height) {
		struct v4l2_dv_timings t;
		int dv;

		memset(&t, 0, sizeof t);
		dv = catacal__grab_xioctl(g->fd, VIDIOC_G_DV_TIMINGS, &t) == 0;
		list_sizes(g, fourcc, list, sizeof list);
		return catacal_diag_set(diag, CATACAL_E_GRAB_SIZE,
		                        "%s: %dx%d %s is not offered (the driver set %ux%u)%s%s%s",
		                        g->path, width, height, want, g->fmt.fmt.pix.width,
		                        g->fmt.fmt.pix.height, list[0] ? "; sizes: " : "", list,
		                        dv ? "; the size of this input follows its DV timings "
		                             "(v4l2-ctl --set-dv-bt-timings)"
		                           : "");
	}
	if (width < 1 || height < 1 || width > CATACAL_IMAGE_MAX_DIM ||
	    height > CATACAL_IMAGE_MAX_DIM || (g->kind == CATACAL_GRAB_YUYV && (width & 1)))
		return catacal_diag_set(diag, CATACAL_E_GRAB_SIZE, "%s: frame size %dx%d %s is not "
		                        "usable", g->path, width, height, want);
	g->width = width;
	g->height = height;
	return CATACAL_OK;
}

/* Step 3, continued: the line pitch the driver reports, and the bytes a frame needs. */
static int dev_check_pitch(struct catacal_grab *g, struct catacal_diag *diag)
{
	int bpp = catacal__grab_kind_bytes(g->kind);
	char want[5];

	if (bpp) {
		uint32_t bpl = g->fmt.fmt.pix.bytesperline;

		if (bpl == 0) /* allowed for some drivers: packed rows */
			bpl = (uint32_t)(g->width * bpp);
		if (bpl < (uint32_t)(g->width * bpp) || bpl > (uint32_t)(g->width * bpp) + 65536u) {
			catacal__grab_fourcc_text(g->fmt.fmt.pix.pixelformat, want);
			return catacal_diag_set(diag, CATACAL_E_GRAB,
			                        "%s: the driver reports %u bytes per line for %d pixels "
			                        "of %s",
			                        g->path, (unsigned)bpl, g->width, want);
		}
		g->bpl = (int)bpl;
		g->need = (size_t)(g->height - 1) * bpl + (size_t)g->width * (size_t)bpp;
	} else {
		g->bpl = 0;
		g->need = 1; /* a compressed frame has at least one byte */
	}
	return CATACAL_OK;
}

/* Step 4. The buffers: requested, checked against the frame size, mapped. */
static int dev_init_buffers(struct catacal_grab *g, const struct catacal_grab_options *o,
                            struct catacal_diag *diag)
{
	struct v4l2_requestbuffers req;
	char want[5];
	unsigned i;

	memset(&req, 0, sizeof req);
	req.count = (uint32_t)o->buffers;
	req.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
	req.memory = V4L2_MEMORY_MMAP;
	if (catacal__grab_xioctl(g->fd, VIDIOC_REQBUFS, &req) != 0) {
		int err = errno;

		if (err == EINVAL)
			return catacal_diag_set(diag, CATACAL_E_GRAB_NOT_CAPTURE,
			                        "%s does not support memory-mapped streaming", g->path);
		return catacal__grab_dev_error(g, diag, "VIDIOC_REQBUFS", err);
	}
	g->configured = 1; /* from here dev_uninit has something to release */
	if (req.count < 2 || req.count > MAX_BUFFERS)
		return catacal_diag_set(diag, CATACAL_E_GRAB, "%s: the driver gave %u buffers "
		                        "(2 .. %d needed)", g->path, (unsigned)req.count, MAX_BUFFERS);
	catacal__grab_fourcc_text(g->fmt.fmt.pix.pixelformat, want);
	for (i = 0; i < req.count; i++) {
		struct v4l2_buffer buf;
		void *p;

		memset(&buf, 0, sizeof buf);
		buf.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
		buf.memory = V4L2_MEMORY_MMAP;
		buf.index = i;
		if (catacal__grab_xioctl(g->fd, VIDIOC_QUERYBUF, &buf) != 0)
			return catacal__grab_dev_error(g, diag, "VIDIOC_QUERYBUF", errno);
		if (buf.length < g->need)
			return catacal_diag_set(diag, CATACAL_E_GRAB,
			                        "%s: buffer %u is %u bytes, a %dx%d %s frame needs %zu",
			                        g->path, i, (unsigned)buf.length, g->width, g->height,
			                        want, g->need);
		p = mmap(NULL, buf.length, PROT_READ | PROT_WRITE, MAP_SHARED, g->fd, buf.m.offset);
		if (p == MAP_FAILED)
			return catacal_diag_set(diag, CATACAL_E_GRAB, "%s: mmap of buffer %u failed: %s",
			                        g->path, i, strerror(errno));
		g->bufs[i].start = p;
		g->bufs[i].length = buf.length;
		g->nbufs = i + 1;
	}
	return CATACAL_OK;
}

/* Step 5. Room for the MJPEG frames' decoded luma. */
static int dev_init_mjpeg(struct catacal_grab *g, struct catacal_diag *diag)
{
	if (g->kind != CATACAL_GRAB_MJPEG)
		return CATACAL_OK;
	g->decoded_size = catacal__grab_mjpeg_bytes(g->width, g->height);
	g->decoded = malloc(g->decoded_size);
	if (!g->decoded)
		return catacal_diag_set(diag, CATACAL_E_NOMEM, "%s: out of memory", g->path);
	return CATACAL_OK;
}

/* Configure the device (capture.c's init_device and init_mmap), in the steps above. */
static int dev_init(struct catacal_grab *g, const struct catacal_grab_options *o,
                    struct catacal_diag *diag)
{
	uint32_t fourcc = 0;
	int rc, width = 0, height = 0;

	if ((rc = dev_init_format(g, o, &fourcc, diag)) ||
	    (rc = dev_init_size(g, o, fourcc, &width, &height, diag)) ||
	    (rc = dev_check_size(g, fourcc, width, height, diag)) ||
	    (rc = dev_check_pitch(g, diag)) ||
	    (rc = dev_init_buffers(g, o, diag)) ||
	    (rc = dev_init_mjpeg(g, diag)))
		return rc;
	g->opt = *o;
	g->held = -1;
	return CATACAL_OK;
}

/* ---- phase 3: start ----------------------------------------------------------------- */

static int queue(struct catacal_grab *g, unsigned index, struct catacal_diag *diag)
{
	struct v4l2_buffer buf;

	memset(&buf, 0, sizeof buf);
	buf.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
	buf.memory = V4L2_MEMORY_MMAP;
	buf.index = index;
	if (catacal__grab_xioctl(g->fd, VIDIOC_QBUF, &buf) != 0)
		return catacal__grab_dev_error(g, diag, "VIDIOC_QBUF", errno);
	return CATACAL_OK;
}

static int dev_read(struct catacal_grab *g, struct catacal_diag *diag);

static int dev_start(struct catacal_grab *g, struct catacal_diag *diag)
{
	enum v4l2_buf_type type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
	unsigned i;
	int rc, k;

	for (i = 0; i < g->nbufs; i++)
		if ((rc = queue(g, i, diag)))
			return rc;
	if (catacal__grab_xioctl(g->fd, VIDIOC_STREAMON, &type) != 0)
		return catacal__grab_dev_error(g, diag, "VIDIOC_STREAMON", errno);
	g->streaming = 1;
	g->held = -1;
	for (k = 0; k < g->opt.skip; k++)
		if ((rc = dev_read(g, diag)))
			return rc;
	return CATACAL_OK;
}

/* ---- phase 4: read ------------------------------------------------------------------ */

/* Give the lent buffer back to the driver. */
static int release(struct catacal_grab *g, struct catacal_diag *diag)
{
	int rc = CATACAL_OK;

	if (g->held >= 0) {
		rc = queue(g, (unsigned)g->held, diag);
		g->held = -1;
	}
	return rc;
}

size_t catacal__grab_mjpeg_bytes(int width, int height)
{
	return (size_t)width * (size_t)height;
}

int catacal__grab_mjpeg_decode(int width, int height, const uint8_t *src, size_t len,
                              uint8_t *dst, size_t dstsize, char *why, size_t whysize)
{
	struct catacal_image view;
	struct catacal_diag diag;
	size_t end;

	if (len < 4 || dstsize < catacal__grab_mjpeg_bytes(width, height) ||
	    catacal_image_view(&view, CATACAL_PIXFMT_GREY8, width, height, 0, dst) != CATACAL_OK) {
		snprintf(why, whysize, "frame of %zu bytes", len);
		return -1;
	}
	if (src[0] != 0xff || src[1] != 0xd8) {
		snprintf(why, whysize, "no JPEG start-of-image marker");
		return -1;
	}
	for (end = len; end >= 4 && !(src[end - 2] == 0xff && src[end - 1] == 0xd9); end--)
		; /* cameras may pad a frame after its end-of-image marker */
	if (end < 4) {
		snprintf(why, whysize, "no JPEG end-of-image marker (a frame cut short)");
		return -1;
	}
	if (catacal__jpeg_decode_into(src, end, &view, "frame", &diag) != CATACAL_OK) {
		snprintf(why, whysize, "%s", diag.msg);
		return -1;
	}
	return 0;
}

/* Decode an MJPEG frame's luma into g->decoded, trusting bytesused only up to the buffer. */
static int decode(struct catacal_grab *g, const struct v4l2_buffer *buf)
{
	size_t used = buf->bytesused;

	if (used == 0 || used > g->bufs[buf->index].length) {
		snprintf(g->why, sizeof g->why, "bytesused %zu of a %zu-byte buffer", used,
		         g->bufs[buf->index].length);
		return -1;
	}
	return catacal__grab_mjpeg_decode(g->width, g->height, g->bufs[buf->index].start, used,
	                                 g->decoded, g->decoded_size, g->why, sizeof g->why);
}

/*
 * Wait for the next good frame and keep its buffer (g->held) until the next call. Frames
 * flagged corrupt, short or undecodable are given back and counted; all of it within one
 * deadline, so a device sending only bad frames ends in a timeout, not a hang.
 */
static int dev_read(struct catacal_grab *g, struct catacal_diag *diag)
{
	double deadline = catacal__now_s() + g->opt.timeout_s;
	unsigned long bad = 0;
	int rc;

	if ((rc = release(g, diag)))
		return rc;
	for (;;) {
		struct pollfd pfd;
		struct v4l2_buffer buf;
		double left = deadline - catacal__now_s();
		int r, bad_frame = 0;

		if (left <= 0.0)
			r = 0;
		else {
			memset(&pfd, 0, sizeof pfd);
			pfd.fd = g->fd;
			pfd.events = POLLIN;
			r = poll(&pfd, 1, (int)(left * 1000.0) + 1);
			if (r < 0 && errno == EINTR)
				continue;
			if (r < 0)
				return catacal_diag_set(diag, CATACAL_E_GRAB, "%s: poll failed: %s",
				                        g->path, strerror(errno));
		}
		if (r == 0) {
			struct v4l2_capability cap;

			/* a device that vanished may just go quiet: ask it */
			memset(&cap, 0, sizeof cap);
			if (catacal__grab_xioctl(g->fd, VIDIOC_QUERYCAP, &cap) != 0 && errno == ENODEV)
				return catacal__grab_dev_error(g, diag, "VIDIOC_QUERYCAP", ENODEV);
			if (bad)
				return catacal_diag_set(diag, CATACAL_E_GRAB_TIMEOUT,
				                        "%s: no good frame in %g s — %lu frames were "
				                        "dropped (last: %s)",
				                        g->path, g->opt.timeout_s, bad, g->why);
			return catacal_diag_set(diag, CATACAL_E_GRAB_TIMEOUT,
			                        "%s: no frame in %g s — is the camera streaming?",
			                        g->path, g->opt.timeout_s);
		}

		memset(&buf, 0, sizeof buf);
		buf.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
		buf.memory = V4L2_MEMORY_MMAP;
		if (catacal__grab_xioctl(g->fd, VIDIOC_DQBUF, &buf) != 0) {
			int err = errno;

			if (err == EAGAIN) {
				if (pfd.revents & (POLLERR | POLLHUP | POLLNVAL))
					return catacal_diag_set(diag, CATACAL_E_GRAB_GONE,
					                        "%s: the device stopped streaming (poll "
					                        "reports an error) — was it unplugged?",
					                        g->path);
				continue; /* woken without a frame */
			}
			return catacal__grab_dev_error(g, diag, "VIDIOC_DQBUF", err);
		}
		if (buf.index >= g->nbufs)
			return catacal_diag_set(diag, CATACAL_E_GRAB, "%s: the driver returned buffer "
			                        "%u of %u", g->path, (unsigned)buf.index, g->nbufs);
		if (buf.flags & V4L2_BUF_FLAG_ERROR) {
			bad_frame = 1;
			snprintf(g->why, sizeof g->why, "flagged corrupt by the driver");
		} else if (g->kind == CATACAL_GRAB_MJPEG) {
			bad_frame = decode(g, &buf) != 0;
		} else if (buf.bytesused != 0 && buf.bytesused < g->need) {
			bad_frame = 1;
			snprintf(g->why, sizeof g->why, "%u bytes, the format needs %zu",
			         (unsigned)buf.bytesused, g->need);
		}
		if (bad_frame) {
			bad++;
			g->corrupted++;
			if ((rc = queue(g, buf.index, diag)))
				return rc;
			continue;
		}
		g->held = (int)buf.index;
		g->frames++;
		return CATACAL_OK;
	}
}

/* ---- phases 5 - 7: stop, uninit, close ---------------------------------------------- */

static void dev_stop(struct catacal_grab *g)
{
	enum v4l2_buf_type type = V4L2_BUF_TYPE_VIDEO_CAPTURE;

	if (!g->streaming)
		return;
	(void)catacal__grab_xioctl(g->fd, VIDIOC_STREAMOFF, &type); /* fails only if the device is gone */
	g->streaming = 0;
	g->held = -1; /* STREAMOFF takes every buffer back */
}

static void dev_uninit(struct catacal_grab *g)
{
	struct v4l2_requestbuffers req;
	unsigned i;

	for (i = 0; i < g->nbufs; i++)
		munmap(g->bufs[i].start, g->bufs[i].length);
	g->nbufs = 0;
	if (g->configured) {
		memset(&req, 0, sizeof req);
		req.count = 0;
		req.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
		req.memory = V4L2_MEMORY_MMAP;
		(void)catacal__grab_xioctl(g->fd, VIDIOC_REQBUFS, &req); /* frees the driver's buffers */
	}
	free(g->decoded);
	free(g->grey);
	free(g->acc);
	g->decoded = g->grey = NULL;
	g->acc = NULL;
	g->configured = 0;
}

static void dev_close(struct catacal_grab *g)
{
	if (g->fd >= 0)
		close(g->fd);
	g->fd = -1;
}

/* ---- the public functions ----------------------------------------------------------- */

int catacal_grab_open(const char *device, catacal_grab **out, struct catacal_diag *diag)
{
	struct catacal_grab *g;
	int rc;

	catacal_diag_clear(diag);
	if (out)
		*out = NULL;
	if (!device || !out)
		return catacal_diag_set(diag, CATACAL_E_INVAL, "grab open: NULL argument");
	g = calloc(1, sizeof *g);
	if (!g)
		return catacal_diag_set(diag, CATACAL_E_NOMEM, "out of memory");
	g->fd = -1;
	g->held = -1;
	rc = dev_open(g, device, diag);
	if (rc) {
		dev_close(g);
		free(g);
		return rc;
	}
	*out = g;
	return CATACAL_OK;
}

void catacal_grab_close(catacal_grab *g)
{
	if (!g)
		return;
	dev_stop(g);
	dev_uninit(g);
	dev_close(g);
	free(g);
}

int catacal_grab_get_info(const catacal_grab *g, struct catacal_grab_info *info)
{
	if (!g || !info)
		return CATACAL_E_INVAL;
	memset(info, 0, sizeof *info);
	catacal__grab_copy_str(info->device, sizeof info->device, g->path, sizeof g->path);
	catacal__grab_copy_str(info->driver, sizeof info->driver, g->cap.driver, sizeof g->cap.driver);
	catacal__grab_copy_str(info->card, sizeof info->card, g->cap.card, sizeof g->cap.card);
	catacal__grab_copy_str(info->bus, sizeof info->bus, g->cap.bus_info, sizeof g->cap.bus_info);
	if (g->configured) {
		info->fourcc = g->fmt.fmt.pix.pixelformat;
		info->width = g->width;
		info->height = g->height;
		info->bytesperline = g->bpl;
		info->buffers = (int)g->nbufs;
	}
	catacal__grab_fourcc_text(info->fourcc, info->fourcc_text);
	info->frames = g->frames;
	info->corrupted = g->corrupted;
	return CATACAL_OK;
}

int catacal_grab_configure(catacal_grab *g, const struct catacal_grab_options *o,
                           struct catacal_diag *diag)
{
	int rc;

	catacal_diag_clear(diag);
	if (!g)
		return catacal_diag_set(diag, CATACAL_E_INVAL, "grab configure: NULL handle");
	if ((rc = catacal_grab_options_check(o, diag)))
		return rc;
	dev_stop(g);
	dev_uninit(g);
	rc = dev_init(g, o, diag);
	if (rc)
		dev_uninit(g);
	return rc;
}

int catacal_grab_start(catacal_grab *g, struct catacal_diag *diag)
{
	catacal_diag_clear(diag);
	if (!g || !g->configured)
		return catacal_diag_set(diag, CATACAL_E_INVAL,
		                        "grab start: the device is not configured");
	if (g->streaming)
		return CATACAL_OK;
	return dev_start(g, diag);
}

int catacal_grab_stop(catacal_grab *g)
{
	if (!g)
		return CATACAL_E_INVAL;
	dev_stop(g);
	return CATACAL_OK;
}

int catacal_grab_frame(catacal_grab *g, struct catacal_image *frame, struct catacal_diag *diag)
{
	static const enum catacal_pixfmt pixfmt[] = {
		[CATACAL_GRAB_GREY] = CATACAL_PIXFMT_GREY8,
		[CATACAL_GRAB_YUYV] = CATACAL_PIXFMT_YUYV,
		[CATACAL_GRAB_RGB24] = CATACAL_PIXFMT_RGB24,
		[CATACAL_GRAB_MJPEG] = CATACAL_PIXFMT_GREY8,
	};
	int rc;

	catacal_diag_clear(diag);
	if (!g || !frame)
		return catacal_diag_set(diag, CATACAL_E_INVAL, "grab frame: NULL argument");
	if (!g->streaming)
		return catacal_diag_set(diag, CATACAL_E_INVAL, "%s: not streaming "
		                        "(catacal_grab_start() first)", g->path);
	if ((rc = dev_read(g, diag)))
		return rc;
	if (g->kind == CATACAL_GRAB_MJPEG)
		return catacal_image_view(frame, CATACAL_PIXFMT_GREY8, g->width, g->height, g->width,
		                          g->decoded);
	return catacal_image_view(frame, pixfmt[g->kind], g->width, g->height, g->bpl,
	                          g->bufs[g->held].start);
}

int catacal_grab_grey(catacal_grab *g, struct catacal_image *grey, struct catacal_diag *diag)
{
	struct catacal_image frame;
	int rc;

	if (!grey)
		return catacal_diag_set(diag, CATACAL_E_INVAL, "grab grey: NULL argument");
	if ((rc = catacal_grab_frame(g, &frame, diag)))
		return rc;
	if (frame.format == CATACAL_PIXFMT_GREY8) {
		*grey = frame;
		return CATACAL_OK;
	}
	if (!g->grey && !(g->grey = malloc((size_t)g->width * (size_t)g->height)))
		return catacal_diag_set(diag, CATACAL_E_NOMEM, "%s: out of memory", g->path);
	if ((rc = catacal_image_view(grey, CATACAL_PIXFMT_GREY8, g->width, g->height, 0, g->grey)))
		return rc;
	return catacal_image_convert(&frame, 0, grey);
}

int catacal_grab_average(catacal_grab *g, int count, struct catacal_image *out,
                         struct catacal_diag *diag)
{
	struct catacal_image acc, frame;
	size_t n;
	int rc, i;

	catacal_diag_clear(diag);
	if (!g || !out)
		return catacal_diag_set(diag, CATACAL_E_INVAL, "grab average: NULL argument");
	if (count < 1 || count > CATACAL_GRAB_MAX_AVERAGE)
		return catacal_diag_set(diag, CATACAL_E_INVAL,
		                        "grab average: %d frames: must be 1 .. %d", count,
		                        CATACAL_GRAB_MAX_AVERAGE);
	if (!g->streaming)
		return catacal_diag_set(diag, CATACAL_E_INVAL, "%s: not streaming", g->path);
	if ((rc = catacal_image_check(out)))
		return catacal_diag_set(diag, rc, "grab average: %s", catacal_strerror(rc));
	if (out->format != CATACAL_PIXFMT_GREY8 || out->width != g->width ||
	    out->height != g->height)
		return catacal_diag_set(diag, out->format != CATACAL_PIXFMT_GREY8
		                                  ? CATACAL_E_IMAGE_FORMAT
		                                  : CATACAL_E_IMAGE_SIZE,
		                        "grab average: the output must be GREY8 %dx%d", g->width,
		                        g->height);
	n = (size_t)g->width * (size_t)g->height;
	if (!g->acc && !(g->acc = malloc(n * sizeof *g->acc)))
		return catacal_diag_set(diag, CATACAL_E_NOMEM, "%s: out of memory", g->path);
	memset(g->acc, 0, n * sizeof *g->acc);
	if ((rc = catacal_image_view(&acc, CATACAL_PIXFMT_GREY16, g->width, g->height, 0, g->acc)))
		return rc;
	for (i = 0; i < count; i++) {
		if ((rc = catacal_grab_frame(g, &frame, diag)))
			return rc;
		if ((rc = catacal_grab_accumulate(&acc, &frame)))
			return catacal_diag_set(diag, rc, "grab average: %s", catacal_strerror(rc));
	}
	if ((rc = catacal_grab_mean(&acc, count, out)))
		return catacal_diag_set(diag, rc, "grab average: %s", catacal_strerror(rc));
	return CATACAL_OK;
}
