/*
 * View options shared by catacal-lut and catacal-robotd (see view_opts.h).
 */
#include <errno.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>

#include "view_opts.h"

#define DEG (M_PI / 180.0)

#define PANO   (1 << CATACAL_VIEW_PANO | 1 << CATACAL_VIEW_EQUIRECT)
#define PERSP  (1 << CATACAL_VIEW_PERSPECTIVE)
#define GROUND (1 << CATACAL_VIEW_GROUND)
#define ANY    (PANO | PERSP | GROUND)

const struct view_opt view_opts[VIEW_OPT_COUNT] = {
    [VIEW_OPT_RIM] = {"rim", 0, ANY},
    [VIEW_OPT_DISC] = {"disc", 0, ANY},
    [VIEW_OPT_WIDTH] = {"width", 0, PANO | PERSP},
    [VIEW_OPT_HEIGHT] = {"height", 0, PANO | PERSP},
    [VIEW_OPT_AZ_START] = {"azimuth-start", 0, PANO},
    [VIEW_OPT_AZ_RANGE] = {"azimuth-range", 0, PANO},
    [VIEW_OPT_ELEV_MIN] = {"elev-min", 0, PANO},
    [VIEW_OPT_ELEV_MAX] = {"elev-max", 0, PANO},
    [VIEW_OPT_FLIP] = {"flip", 1, PANO},
    [VIEW_OPT_YAW] = {"yaw", 0, PERSP},
    [VIEW_OPT_PITCH] = {"pitch", 0, PERSP},
    [VIEW_OPT_ROLL] = {"roll", 0, PERSP},
    [VIEW_OPT_FOV] = {"fov", 0, PERSP},
    [VIEW_OPT_CAM_HEIGHT] = {"camera-height", 0, GROUND},
    [VIEW_OPT_EXTENT] = {"extent", 0, GROUND},
    [VIEW_OPT_MMPP] = {"mm-per-px", 0, GROUND},
    [VIEW_OPT_HEADING] = {"heading", 0, GROUND},
};

#define STR_(x) #x
#define STR(x)	STR_(x)

const char *view_opts_ranges(void)
{
	return "sizes 1 .. " STR(CATACAL_LUT_MAX_DIM) " px, pano elevations within +-89.9 deg, "
						      "field of view 1 .. 170 deg";
}

int view_opt_find(const char *name)
{
	int i;

	for (i = 0; i < VIEW_OPT_COUNT; i++)
		if (strcmp(view_opts[i].name, name) == 0)
			return i;
	return -1;
}

int view_kind_parse(const char *name, struct catacal_view *v)
{
	memset(v, 0, sizeof *v);
	if (strcmp(name, "pano") == 0) {
		v->kind = CATACAL_VIEW_PANO;
		catacal_view_pano_default(&v->u.pano);
	} else if (strcmp(name, "equirect") == 0) {
		v->kind = CATACAL_VIEW_EQUIRECT;
		catacal_view_equirect_default(&v->u.equirect);
	} else if (strcmp(name, "perspective") == 0) {
		v->kind = CATACAL_VIEW_PERSPECTIVE;
		catacal_view_perspective_default(&v->u.perspective);
	} else if (strcmp(name, "ground") == 0) {
		v->kind = CATACAL_VIEW_GROUND;
		catacal_view_ground_default(&v->u.ground);
	} else {
		return -1;
	}
	return 0;
}

static int fail(char *err, size_t size, const char *fmt, ...) __attribute__((format(printf, 3, 4)));

static int fail(char *err, size_t size, const char *fmt, ...)
{
	va_list ap;

	if (err && size) {
		va_start(ap, fmt);
		vsnprintf(err, size, fmt, ap);
		va_end(ap);
	}
	return -1;
}

static int parse_double(const char *s, double *out, char *err, size_t size)
{
	char *end;
	double x;

	errno = 0;
	x = strtod(s, &end);
	if (end == s || *end || errno == ERANGE || !isfinite(x))
		return fail(err, size, "'%s' is not a finite number", s);
	*out = x;
	return 0;
}

static int parse_int(const char *s, int lo, int hi, int *out, char *err, size_t size)
{
	char *end;
	long x;

	errno = 0;
	x = strtol(s, &end, 10);
	if (end == s || *end || errno == ERANGE)
		return fail(err, size, "'%s' is not an integer", s);
	if (x < lo || x > hi)
		return fail(err, size, "%ld is out of range (%d .. %d)", x, lo, hi);
	*out = (int)x;
	return 0;
}

static int parse_switch(const char *s, int *out, char *err, size_t size)
{
	static const char *const on[] = {"yes", "on", "true", "1"};
	static const char *const off[] = {"no", "off", "false", "0"};
	int i;

	for (i = 0; i < 4; i++) {
		if (strcasecmp(s, on[i]) == 0) {
			*out = 1;
			return 0;
		}
		if (strcasecmp(s, off[i]) == 0) {
			*out = 0;
			return 0;
		}
	}
	return fail(err, size, "'%s' is not yes or no", s);
}

int view_opt_apply(int id, const char *value, struct catacal_view *v,
		   struct catacal_lut_source *src, char *err, size_t errsize)
{
	/* the two panorama structs have the same fields */
	int pano = v->kind == CATACAL_VIEW_PANO;
	struct catacal_view_pano *p = &v->u.pano;
	struct catacal_view_equirect *q = &v->u.equirect;
	struct catacal_view_perspective *c = &v->u.perspective;
	struct catacal_view_ground *g = &v->u.ground;
	double x = 0.0;
	int i = 0;

	if (id < 0 || id >= VIEW_OPT_COUNT)
		return fail(err, errsize, "no such view option");
	if (!(view_opts[id].kinds & (1 << v->kind)))
		return fail(err, errsize, "does not apply to a %s view",
			    catacal_view_kind_name(v->kind));
	if (view_opts[id].flag) {
		if (value && parse_switch(value, &i, err, errsize))
			return -1;
		if (!value)
			i = 1;
	} else if (!value) {
		return fail(err, errsize, "needs a value");
	} else if (id == VIEW_OPT_WIDTH) {
		if (parse_int(value, 1, CATACAL_LUT_MAX_DIM, &i, err, errsize))
			return -1;
	} else if (id == VIEW_OPT_HEIGHT) {
		/* 0 asks the panoramas for square pixels */
		if (parse_int(value, v->kind == CATACAL_VIEW_PERSPECTIVE ? 1 : 0,
			      CATACAL_LUT_MAX_DIM, &i, err, errsize))
			return -1;
	} else if (parse_double(value, &x, err, errsize)) {
		return -1;
	}

	switch (id) {
	case VIEW_OPT_RIM: src->rim_radius_px = x; break;
	case VIEW_OPT_DISC: src->disc_radius_px = x; break;
	case VIEW_OPT_WIDTH:
		if (v->kind == CATACAL_VIEW_PERSPECTIVE)
			c->width = i;
		else
			*(pano ? &p->width : &q->width) = i;
		break;
	case VIEW_OPT_HEIGHT:
		if (v->kind == CATACAL_VIEW_PERSPECTIVE)
			c->height = i;
		else
			*(pano ? &p->height : &q->height) = i;
		break;
	case VIEW_OPT_AZ_START: *(pano ? &p->azimuth_start : &q->azimuth_start) = x * DEG; break;
	case VIEW_OPT_AZ_RANGE: *(pano ? &p->azimuth_range : &q->azimuth_range) = x * DEG; break;
	case VIEW_OPT_ELEV_MIN: *(pano ? &p->elev_min : &q->elev_min) = x * DEG; break;
	case VIEW_OPT_ELEV_MAX: *(pano ? &p->elev_max : &q->elev_max) = x * DEG; break;
	case VIEW_OPT_FLIP: *(pano ? &p->flip : &q->flip) = i; break;
	case VIEW_OPT_YAW: c->yaw = x * DEG; break;
	case VIEW_OPT_PITCH: c->pitch = x * DEG; break;
	case VIEW_OPT_ROLL: c->roll = x * DEG; break;
	case VIEW_OPT_FOV: c->hfov = x * DEG; break;
	case VIEW_OPT_CAM_HEIGHT: g->camera_height_mm = x; break;
	case VIEW_OPT_EXTENT: g->extent_mm = x; break;
	case VIEW_OPT_MMPP: g->mm_per_px = x; break;
	case VIEW_OPT_HEADING: g->heading = x * DEG; break;
	}
	return 0;
}
