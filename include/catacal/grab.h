/**
 * @file catacal/grab.h
 * @brief Frames from a V4L2 camera (host, Linux); frame averaging (core) in catacal/average.h.
 *
 * Thread safety: see below: a grabber handle is used by one thread at a time; averaging is
 * reentrant.
 *
 * A grabber is an opaque handle on one video capture node. Its life has the phases of the
 * kernel's capture.c, one call each:
 *
 *     catacal_grab_open()       open the node, check it is a streaming capture device
 *     catacal_grab_configure()  choose the pixel format and size, map the buffers
 *     catacal_grab_start()      queue the buffers, start streaming, drop the first frames
 *     catacal_grab_frame() ...  take frames (views into the mapped buffers: no copy)
 *     catacal_grab_stop()       stop streaming (catacal_grab_start() may follow again)
 *     catacal_grab_close()      unmap, free, close (from any phase; NULL is fine)
 *
 * Pixel formats: GREY, YUYV and RGB24 are used as the device delivers them; MJPEG (the
 * cheap USB camera's format) is decoded into its luma by the library's JPEG reader
 * (catacal_jpeg_decode()'s rules: a frame cut short or corrupt is dropped, not padded). The
 * calibration wants gray: catacal_grab_grey() gives every frame as GREY8 (a view of the
 * buffer itself for GREY and MJPEG, the Y samples of YUYV, BT.601 luma of RGB24), and
 * catacal_grab_average() averages M frames of a static scene in a 16-bit accumulator,
 * which divides the sensor noise by sqrt(M).
 *
 * Waiting never hangs: every frame has a deadline (options.timeout_s) that also covers
 * frames the driver flags as corrupt; poll() is retried only on EINTR. A device that
 * vanishes while streaming (ENODEV, EIO) gives CATACAL_E_GRAB_GONE. The driver's
 * bytesused and sizeimage are never trusted: sizes come from the negotiated format and the
 * mapped lengths, checked against each other.
 *
 * Every failure returns a CATACAL_E_GRAB_* code (or a generic one) and, when a
 * struct catacal_diag is given, a sentence naming the device and what to try.
 * A handle is not thread-safe; use one per thread.
 */
#ifndef CATACAL_GRAB_H
#define CATACAL_GRAB_H

#include <stdint.h>

#include "average.h"
#include "common.h"
#include "image.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Frame averaging (catacal_grab_accumulate(), catacal_grab_mean(), the core) is in
   catacal/average.h, included here. */

/* ---- the grabber (host) --------------------------------------------------------------- */

/** An open capture device (opaque; catacal_grab_open() / catacal_grab_close()). */
typedef struct catacal_grab catacal_grab;

/** Pixel formats a grabber can take from a device. */
enum catacal_grab_format {
	CATACAL_GRAB_AUTO = 0,  /**< the first offered of GREY, YUYV, RGB24, MJPEG */
	CATACAL_GRAB_GREY = 1,  /**< V4L2_PIX_FMT_GREY, 8-bit luma */
	CATACAL_GRAB_YUYV = 2,  /**< V4L2_PIX_FMT_YUYV, 4:2:2 packed */
	CATACAL_GRAB_RGB24 = 3, /**< V4L2_PIX_FMT_RGB24, R G B */
	CATACAL_GRAB_MJPEG = 4  /**< V4L2_PIX_FMT_MJPEG (or JPEG), decoded to its luma (Y) */
};

/** Name used by tools and messages ("auto", "grey", "yuyv", "rgb", "mjpeg"), or NULL. */
CATACAL_API const char *catacal_grab_format_name(enum catacal_grab_format f);

/**
 * Parse a format name: "grey" (or "gray", "grey8"), "yuyv", "rgb" (or "rgb24"), "mjpeg"
 * (or "jpeg"), "auto"; case-insensitive.
 * @return CATACAL_OK or CATACAL_E_INVAL.
 */
CATACAL_API int catacal_grab_format_parse(const char *name, enum catacal_grab_format *f);

/**
 * The format a grabber would take from a device offering @p fourccs (V4L2 pixel formats
 * in the device's order). An explicit request is taken only when offered (MJPEG accepts
 * MJPG or JPEG); AUTO takes GREY, YUYV, RGB24, MJPEG in that order of preference.
 * @param[out] fourcc the chosen V4L2 pixel format.
 * @return CATACAL_OK, CATACAL_E_INVAL (NULL, n < 0, unknown request) or
 *         CATACAL_E_GRAB_FORMAT (not offered).
 */
CATACAL_API int catacal_grab_choose_format(enum catacal_grab_format want,
                                           const uint32_t *fourccs, int n, uint32_t *fourcc);

/** How to capture. */
struct catacal_grab_options {
	int width;  /**< frame width, px; 0 keeps the device's current size (default 0) */
	int height; /**< frame height, px; 0 with width 0 (default 0) */
	enum catacal_grab_format format; /**< pixel format to ask for; default CATACAL_GRAB_AUTO */
	int buffers;      /**< mapped buffers, 2 .. 32; default 4. More buffers ride out a
	                       slow reader; each costs one frame of memory. */
	int skip;         /**< frames dropped after streaming starts, 0 .. 10000; default 5.
	                       Lets auto exposure and gain settle; 0 once they are manual. */
	double timeout_s; /**< longest wait for one frame, s, (0, 3600]; default 2 */
};

/** The ranges of catacal_grab_options that catacal_grab_options_check() enforces (also
 *  the daemon's configuration's: one place for both). */
#define CATACAL_GRAB_MIN_BUFFERS 2
#define CATACAL_GRAB_MAX_BUFFERS 32
#define CATACAL_GRAB_MAX_SKIP 10000
#define CATACAL_GRAB_MAX_TIMEOUT_S 3600.0

/** Fill @p o with the defaults listed in the struct. */
CATACAL_API void catacal_grab_options_default(struct catacal_grab_options *o);

/**
 * Validate options against the limits listed in the struct.
 * @return CATACAL_OK or CATACAL_E_INVAL (with the option named in @p diag).
 */
CATACAL_API int catacal_grab_options_check(const struct catacal_grab_options *o,
                                           struct catacal_diag *diag);

/**
 * Open a video capture node and check its capabilities (VIDIOC_QUERYCAP): video capture
 * (single-planar) and streaming I/O.
 * @param device a path ("/dev/video0") or an index ("0" means /dev/video0).
 * @param[out] g the new handle, NULL on failure; free with catacal_grab_close().
 * @return CATACAL_OK; CATACAL_E_GRAB_NO_DEVICE (no such node), CATACAL_E_GRAB_BUSY,
 *         CATACAL_E_GRAB_NOT_CAPTURE (not a character device, not V4L2, an output node,
 *         no streaming), CATACAL_E_GRAB (permission denied, another failure),
 *         CATACAL_E_INVAL or CATACAL_E_NOMEM.
 */
CATACAL_API int catacal_grab_open(const char *device, catacal_grab **g,
                                  struct catacal_diag *diag);

/** Stop, unmap, free and close. NULL is fine. */
CATACAL_API void catacal_grab_close(catacal_grab *g);

/** What the device is and what was negotiated. */
struct catacal_grab_info {
	char device[64];   /**< path opened */
	char driver[16];   /**< driver name (VIDIOC_QUERYCAP) */
	char card[32];     /**< device name */
	char bus[32];      /**< bus info */
	uint32_t fourcc;   /**< negotiated V4L2 pixel format; 0 before catacal_grab_configure() */
	char fourcc_text[5]; /**< the same as 4 characters */
	int width;         /**< frame width, px (0 before configure) */
	int height;        /**< frame height, px */
	int bytesperline;  /**< row stride of the device's buffers, bytes (0 for MJPEG) */
	int buffers;       /**< buffers mapped */
	unsigned long frames;    /**< frames taken since catacal_grab_open() */
	unsigned long corrupted; /**< frames dropped as flagged corrupt or short */
};

/** Copy the device's description and the negotiated format into @p info. */
CATACAL_API int catacal_grab_get_info(const catacal_grab *g, struct catacal_grab_info *info);

/** A pixel format the device offers (VIDIOC_ENUM_FMT). */
struct catacal_grab_fmtdesc {
	uint32_t fourcc;          /**< V4L2 pixel format */
	char fourcc_text[5];      /**< the same as 4 characters */
	char description[32];     /**< the driver's description */
	int compressed;           /**< 1 for compressed formats */
	enum catacal_grab_format usable; /**< what catacal can take it as; AUTO (0) if not */
};

/**
 * The @p index-th capture format of the device (0-based).
 * @return CATACAL_OK, CATACAL_E_RANGE past the last one, or CATACAL_E_GRAB_GONE.
 */
CATACAL_API int catacal_grab_enum_format(catacal_grab *g, int index,
                                         struct catacal_grab_fmtdesc *d);

/** One entry of a device's frame sizes for a format (VIDIOC_ENUM_FRAMESIZES). */
struct catacal_grab_size {
	int stepwise;   /**< 0: one discrete size (width x height); 1: any size from
	                     width x height to max_width x max_height in steps */
	int width;      /**< px (the minimum when stepwise) */
	int height;     /**< px */
	int max_width;  /**< px, stepwise only */
	int max_height; /**< px */
	int step_width; /**< px, stepwise only (1 for continuous) */
	int step_height;
};

/**
 * The @p index-th frame size the device offers for @p fourcc.
 * @return CATACAL_OK, CATACAL_E_RANGE past the last one (or when the driver does not
 *         enumerate sizes), or CATACAL_E_GRAB_GONE.
 */
CATACAL_API int catacal_grab_enum_size(catacal_grab *g, uint32_t fourcc, int index,
                                       struct catacal_grab_size *s);

/** Control types a grabber can set. */
enum catacal_grab_ctrl_type {
	CATACAL_GRAB_CTRL_INT = 1,     /**< integer in [min, max] by step */
	CATACAL_GRAB_CTRL_BOOL = 2,    /**< 0 or 1 */
	CATACAL_GRAB_CTRL_MENU = 3,    /**< an index with a name (catacal_grab_control_menu()) */
	CATACAL_GRAB_CTRL_BUTTON = 4,  /**< an action; setting it (any value) triggers it */
	CATACAL_GRAB_CTRL_INTMENU = 5, /**< an index standing for an integer */
	CATACAL_GRAB_CTRL_OTHER = 6    /**< 64-bit, string, array: listed, not settable here */
};

/** A device control (VIDIOC_QUERYCTRL) and its current value. */
struct catacal_grab_control {
	uint32_t id;          /**< V4L2 control id */
	char name[32];        /**< the driver's name ("Exposure Time, Absolute") */
	char key[40];         /**< the name as v4l2-ctl spells it ("exposure_time_absolute"):
	                           lower case, runs of other characters turned into '_' */
	enum catacal_grab_ctrl_type type; /**< see the enum */
	int64_t minimum;      /**< smallest value */
	int64_t maximum;      /**< largest value */
	int64_t step;         /**< value granularity */
	int64_t default_value; /**< the driver's default */
	int64_t value;        /**< current value (0 when it cannot be read) */
	int readonly;         /**< 1 if read-only */
	int inactive;         /**< 1 if inactive now (e.g. exposure while auto exposure is on) */
};

/**
 * The @p index-th control of the device (0-based; control classes are skipped, disabled
 * controls too).
 * @return CATACAL_OK, CATACAL_E_RANGE past the last one, or CATACAL_E_GRAB_GONE.
 */
CATACAL_API int catacal_grab_enum_control(catacal_grab *g, int index,
                                          struct catacal_grab_control *c);

/**
 * Name of item @p value of menu control @p id (an integer menu's number as text).
 * @return CATACAL_OK, CATACAL_E_RANGE if there is no such item, CATACAL_E_BUFFER.
 */
CATACAL_API int catacal_grab_control_menu(catacal_grab *g, uint32_t id, int64_t value,
                                          char *buf, size_t size);

/**
 * Find a control by name (the rules of catacal_grab_set_control()) and read its value.
 * @return CATACAL_OK, CATACAL_E_GRAB_CONTROL (no such control, with the message naming
 *         it), CATACAL_E_INVAL or CATACAL_E_GRAB_GONE.
 */
CATACAL_API int catacal_grab_find_control(catacal_grab *g, const char *name,
                                          struct catacal_grab_control *c,
                                          struct catacal_diag *diag);

/**
 * Set a control by name and read it back.
 * @param name the driver's name or the v4l2-ctl key, case-insensitive; "exposure" also
 *        finds "exposure_time_absolute" or "exposure_absolute".
 * @param value an integer; for booleans also on/off/true/false/yes/no; for menus also an
 *        item's name (or the start of it: "manual"); for auto exposure "off" means
 *        manual exposure.
 * @param[out] actual the value the driver kept (may be NULL; drivers may round).
 * @return CATACAL_OK; CATACAL_E_GRAB_CONTROL (unknown name, read-only, value not
 *         understood or out of range, refused by the driver; @p diag says which and lists
 *         the valid range or items) or CATACAL_E_GRAB_GONE.
 */
CATACAL_API int catacal_grab_set_control(catacal_grab *g, const char *name, const char *value,
                                         int64_t *actual, struct catacal_diag *diag);

/**
 * Choose the format and size and map the buffers (VIDIOC_S_FMT, VIDIOC_REQBUFS,
 * VIDIOC_QUERYBUF, mmap). Stops and unmaps first if the handle was configured already.
 * @return CATACAL_OK; CATACAL_E_INVAL (bad options), CATACAL_E_GRAB_FORMAT (format not
 *         offered: the message lists what is), CATACAL_E_GRAB_SIZE (the driver gave
 *         another size: the message lists the offered sizes), CATACAL_E_GRAB_BUSY
 *         (another program is capturing), CATACAL_E_GRAB (a buffer the driver maps is
 *         smaller than the format needs, too few buffers), CATACAL_E_NOMEM or
 *         CATACAL_E_GRAB_GONE.
 */
CATACAL_API int catacal_grab_configure(catacal_grab *g, const struct catacal_grab_options *o,
                                       struct catacal_diag *diag);

/**
 * Queue every buffer, start streaming and drop options.skip frames.
 * @return CATACAL_OK, CATACAL_E_INVAL (not configured), CATACAL_E_GRAB_BUSY, or any code of
 *         catacal_grab_frame() (while skipping).
 */
CATACAL_API int catacal_grab_start(catacal_grab *g, struct catacal_diag *diag);

/**
 * Take the next frame as the device delivers it: a GREY8, YUYV or RGB24 view of the
 * mapped buffer (no copy), or GREY8 luma decoded from MJPEG. The view stays valid until
 * the next catacal_grab_frame(), catacal_grab_grey(), catacal_grab_average(),
 * catacal_grab_stop() or catacal_grab_close() (the buffer is queued again then).
 * Frames flagged corrupt (V4L2_BUF_FLAG_ERROR), shorter than the format or undecodable
 * are dropped and counted, within the same deadline.
 * @return CATACAL_OK, CATACAL_E_INVAL (not streaming), CATACAL_E_GRAB_TIMEOUT (no good
 *         frame within options.timeout_s: "no frame in 2 s — is the camera streaming?"),
 *         CATACAL_E_GRAB_GONE (ENODEV, EIO or a poll error: the device vanished or failed)
 *         or CATACAL_E_GRAB.
 */
CATACAL_API int catacal_grab_frame(catacal_grab *g, struct catacal_image *frame,
                                   struct catacal_diag *diag);

/**
 * Like catacal_grab_frame(), but always GREY8: the buffer itself for GREY and MJPEG,
 * otherwise a copy of the luma into memory the handle owns (same lifetime rule).
 */
CATACAL_API int catacal_grab_grey(catacal_grab *g, struct catacal_image *grey,
                                  struct catacal_diag *diag);

/**
 * Take @p count consecutive frames and write their mean luma into @p out (a GREY8 view
 * of the frame size, owned by the caller), rounded as catacal_grab_mean() does (nearest,
 * halves to even).
 * @param count 1 .. CATACAL_GRAB_MAX_AVERAGE.
 * @return CATACAL_OK, CATACAL_E_INVAL (count out of range, not streaming), the image
 *         codes for a bad @p out, CATACAL_E_NOMEM, or any code of catacal_grab_frame().
 */
CATACAL_API int catacal_grab_average(catacal_grab *g, int count, struct catacal_image *out,
                                     struct catacal_diag *diag);

/** Stop streaming (VIDIOC_STREAMOFF); the buffers stay mapped. Harmless when stopped. */
CATACAL_API int catacal_grab_stop(catacal_grab *g);

#ifdef __cplusplus
}
#endif

#endif /* CATACAL_GRAB_H */
