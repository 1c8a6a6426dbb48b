/*
 * The V4L2 grabber: format names, the choice of a format among what the device offers,
 * and the options (pure: no device). See grab_int.h for the files of the grabber.
 */
#include "grab_int.h"


const char *catacal_grab_format_name(enum catacal_grab_format f)
{
	switch (f) {
	case CATACAL_GRAB_AUTO: return "auto";
	case CATACAL_GRAB_GREY: return "grey";
	case CATACAL_GRAB_YUYV: return "yuyv";
	case CATACAL_GRAB_RGB24: return "rgb";
	case CATACAL_GRAB_MJPEG: return "mjpeg";
	}
	return NULL;
}

int catacal_grab_format_parse(const char *name, enum catacal_grab_format *f)
{
	static const struct {
		const char *name;
		enum catacal_grab_format f;
	} names[] = {
		{"auto", CATACAL_GRAB_AUTO},   {"grey", CATACAL_GRAB_GREY},
		{"gray", CATACAL_GRAB_GREY},   {"grey8", CATACAL_GRAB_GREY},
		{"yuyv", CATACAL_GRAB_YUYV},   {"rgb", CATACAL_GRAB_RGB24},
		{"rgb24", CATACAL_GRAB_RGB24}, {"mjpeg", CATACAL_GRAB_MJPEG},
		{"jpeg", CATACAL_GRAB_MJPEG},  {"mjpg", CATACAL_GRAB_MJPEG},
	};
	size_t i;

	if (!name || !f)
		return CATACAL_E_INVAL;
	for (i = 0; i < sizeof names / sizeof names[0]; i++)
		if (strcasecmp(name, names[i].name) == 0) {
			*f = names[i].f;
			return CATACAL_OK;
		}
	return CATACAL_E_INVAL;
}

int catacal_grab_choose_format(enum catacal_grab_format want, const uint32_t *fourccs, int n,
                               uint32_t *fourcc)
{
	static const enum catacal_grab_format preference[] = {
		CATACAL_GRAB_GREY, CATACAL_GRAB_YUYV, CATACAL_GRAB_RGB24, CATACAL_GRAB_MJPEG,
	};
	size_t p;
	int i;

	if ((!fourccs && n > 0) || n < 0 || !fourcc || !catacal_grab_format_name(want))
		return CATACAL_E_INVAL;
	for (p = 0; p < sizeof preference / sizeof preference[0]; p++) {
		if (want != CATACAL_GRAB_AUTO && want != preference[p])
			continue;
		for (i = 0; i < n; i++)
			if (catacal__grab_kind_of(fourccs[i]) == preference[p]) {
				*fourcc = fourccs[i];
				return CATACAL_OK;
			}
	}
	return CATACAL_E_GRAB_FORMAT;
}

void catacal_grab_options_default(struct catacal_grab_options *o)
{
	if (!o)
		return;
	memset(o, 0, sizeof *o);
	o->width = 0;
	o->height = 0;
	o->format = CATACAL_GRAB_AUTO;
	o->buffers = 4;
	o->skip = 5;
	o->timeout_s = 2.0;
}

int catacal_grab_options_check(const struct catacal_grab_options *o, struct catacal_diag *diag)
{
	if (!o)
		return catacal__diag_set(diag, CATACAL_E_INVAL, "grab options: NULL");
	if (o->width < 0 || o->height < 0 || o->width > CATACAL_IMAGE_MAX_DIM ||
	    o->height > CATACAL_IMAGE_MAX_DIM || (o->width == 0) != (o->height == 0))
		return catacal__diag_set(diag, CATACAL_E_INVAL,
		                        "grab options: size %dx%d: both sides 1 .. %d, or both 0 "
		                        "(the device's current size)",
		                        o->width, o->height, CATACAL_IMAGE_MAX_DIM);
	if (!catacal_grab_format_name(o->format))
		return catacal__diag_set(diag, CATACAL_E_INVAL, "grab options: unknown format %d",
		                        (int)o->format);
	if (o->buffers < CATACAL_GRAB_MIN_BUFFERS || o->buffers > CATACAL_GRAB_MAX_BUFFERS)
		return catacal__diag_set(diag, CATACAL_E_INVAL, "grab options: buffers = %d: must be "
		                        "%d .. %d", o->buffers, CATACAL_GRAB_MIN_BUFFERS,
		                        CATACAL_GRAB_MAX_BUFFERS);
	if (o->skip < 0 || o->skip > CATACAL_GRAB_MAX_SKIP)
		return catacal__diag_set(diag, CATACAL_E_INVAL,
		                        "grab options: skip = %d: must be 0 .. %d", o->skip,
		                        CATACAL_GRAB_MAX_SKIP);
	if (!(o->timeout_s > 0.0 && o->timeout_s <= CATACAL_GRAB_MAX_TIMEOUT_S))
		return catacal__diag_set(diag, CATACAL_E_INVAL,
		                        "grab options: timeout = %g s: must be in (0, %g]",
		                        o->timeout_s, CATACAL_GRAB_MAX_TIMEOUT_S);
	return CATACAL_OK;
}

