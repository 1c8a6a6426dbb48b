/*
 * The options of an unwarp view as text, shared by catacal-lut and catacal-robotd
 * (catacal/lut.h, host section).
 */
#include <errno.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>

#include "catacal/lut.h"
#include "host.h"

#ifndef M_PI
#define M_PI 3.14159265358979323846
#endif

#define DEG (M_PI / 180.0)

#define PANO   (1 << CATACAL_VIEW_PANO | 1 << CATACAL_VIEW_EQUIRECT)
#define PERSP  (1 << CATACAL_VIEW_PERSPECTIVE)
#define GROUND (1 << CATACAL_VIEW_GROUND)
#define ANY    (PANO | PERSP | GROUND)

/* One option. */
struct view_opt {
	const char *name; /* "elev-min": --elev-min, view.LABEL.elev-min */
	int flag;	  /* 1: a switch (--flip without a value; yes/no in a file) */
	int kinds;	  /* the views it applies to: bit (1 << enum catacal_view_kind) */
};

static const struct view_opt view_opts[CATACAL_VIEW_OPT_COUNT] = {
    [CATACAL_VIEW_OPT_RIM] = {"rim", 0, ANY},
    [CATACAL_VIEW_OPT_DISC] = {"disc", 0, ANY},
    [CATACAL_VIEW_OPT_WIDTH] = {"width", 0, PANO | PERSP},
    [CATACAL_VIEW_OPT_HEIGHT] = {"height", 0, PANO | PERSP},
    [CATACAL_VIEW_OPT_AZ_START] = {"azimuth-start", 0, PANO},
    [CATACAL_VIEW_OPT_AZ_RANGE] = {"azimuth-range", 0, PANO},
    [CATACAL_VIEW_OPT_ELEV_MIN] = {"elev-min", 0, PANO},
    [CATACAL_VIEW_OPT_ELEV_MAX] = {"elev-max", 0, PANO},
    [CATACAL_VIEW_OPT_FLIP] = {"flip", 1, PANO},
    [CATACAL_VIEW_OPT_YAW] = {"yaw", 0, PERSP},
    [CATACAL_VIEW_OPT_PITCH] = {"pitch", 0, PERSP},
    [CATACAL_VIEW_OPT_ROLL] = {"roll", 0, PERSP},
    [CATACAL_VIEW_OPT_FOV] = {"fov", 0, PERSP},
    [CATACAL_VIEW_OPT_CAM_HEIGHT] = {"camera-height", 0, GROUND},
    [CATACAL_VIEW_OPT_EXTENT] = {"extent", 0, GROUND},
    [CATACAL_VIEW_OPT_MMPP] = {"mm-per-px", 0, GROUND},
    [CATACAL_VIEW_OPT_HEADING] = {"heading", 0, GROUND},
};

#define STR_(x) #x
#define STR(x)	STR_(x)

const char *catacal_view_option_ranges(void)
{
	return "sizes 1 .. " STR(CATACAL_LUT_MAX_DIM) " px, pano elevations within +-89.9 deg, "
						      "field of view 1 .. 170 deg";
}

int catacal_view_option_find(const char *name)
{
	int i;

	for (i = 0; name && i < CATACAL_VIEW_OPT_COUNT; i++)
		if (strcmp(view_opts[i].name, name) == 0)
			return i;
	return CATACAL_E_KEY;
}

const char *catacal_view_option_name(int id, int *is_switch, unsigned *kinds)
{
	if (id < 0 || id >= CATACAL_VIEW_OPT_COUNT)
		return NULL;
	if (is_switch)
		*is_switch = view_opts[id].flag;
	if (kinds)
		*kinds = (unsigned)view_opts[id].kinds;
	return view_opts[id].name;
}

int catacal_view_kind_parse(const char *name, struct catacal_view *v)
{
	if (!name || !v)
		return CATACAL_E_INVAL;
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
		return CATACAL_E_INVAL;
	}
	return CATACAL_OK;
}

static int parse_double(const char *s, double *out, struct catacal_diag *diag)
{
	char *end;
	double x;

	errno = 0;
	x = strtod(s, &end);
	if (end == s || *end || errno == ERANGE || !isfinite(x))
		return catacal_diag_set(diag, CATACAL_E_PARSE, "'%s' is not a finite number", s);
	*out = x;
	return 0;
}

static int parse_int(const char *s, int lo, int hi, int *out, struct catacal_diag *diag)
{
	char *end;
	long x;

	errno = 0;
	x = strtol(s, &end, 10);
	if (end == s || *end || errno == ERANGE)
		return catacal_diag_set(diag, CATACAL_E_PARSE, "'%s' is not an integer", s);
	if (x < lo || x > hi)
		return catacal_diag_set(diag, CATACAL_E_RANGE, "%ld is out of range (%d .. %d)", x, lo, hi);
	*out = (int)x;
	return 0;
}

static int parse_switch(const char *s, int *out, struct catacal_diag *diag)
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
	return catacal_diag_set(diag, CATACAL_E_PARSE, "'%s' is not yes or no", s);
}

int catacal_view_option_set(struct catacal_view *v, struct catacal_lut_source *src, int id,
			    const char *value, struct catacal_diag *diag)
{
	/* the two panorama structs have the same fields */
	int pano = v->kind == CATACAL_VIEW_PANO;
	struct catacal_view_pano *p = &v->u.pano;
	struct catacal_view_equirect *q = &v->u.equirect;
	struct catacal_view_perspective *c = &v->u.perspective;
	struct catacal_view_ground *g = &v->u.ground;
	double x = 0.0;
	int i = 0, rc = CATACAL_OK;

	if (!v || !src)
		return catacal_diag_set(diag, CATACAL_E_INVAL, "no view");
	if (id < 0 || id >= CATACAL_VIEW_OPT_COUNT)
		return catacal_diag_set(diag, CATACAL_E_KEY, "no such view option");
	if (!(view_opts[id].kinds & (1 << v->kind)))
		return catacal_diag_set(diag, CATACAL_E_KEY, "does not apply to a %s view",
			    catacal_view_kind_name(v->kind));
	if (view_opts[id].flag) {
		if (value && (rc = parse_switch(value, &i, diag)))
			return rc;
		if (!value)
			i = 1;
	} else if (!value) {
		return catacal_diag_set(diag, CATACAL_E_PARSE, "needs a value");
	} else if (id == CATACAL_VIEW_OPT_WIDTH) {
		if ((rc = parse_int(value, 1, CATACAL_LUT_MAX_DIM, &i, diag)))
			return rc;
	} else if (id == CATACAL_VIEW_OPT_HEIGHT) {
		/* 0 asks the panoramas for square pixels */
		if ((rc = parse_int(value, v->kind == CATACAL_VIEW_PERSPECTIVE ? 1 : 0,
			      CATACAL_LUT_MAX_DIM, &i, diag)))
			return rc;
	} else if ((rc = parse_double(value, &x, diag))) {
		return rc;
	}

	switch (id) {
	case CATACAL_VIEW_OPT_RIM: src->rim_radius_px = x; break;
	case CATACAL_VIEW_OPT_DISC: src->disc_radius_px = x; break;
	case CATACAL_VIEW_OPT_WIDTH:
		if (v->kind == CATACAL_VIEW_PERSPECTIVE)
			c->width = i;
		else
			*(pano ? &p->width : &q->width) = i;
		break;
	case CATACAL_VIEW_OPT_HEIGHT:
		if (v->kind == CATACAL_VIEW_PERSPECTIVE)
			c->height = i;
		else
			*(pano ? &p->height : &q->height) = i;
		break;
	case CATACAL_VIEW_OPT_AZ_START: *(pano ? &p->azimuth_start : &q->azimuth_start) = x * DEG; break;
	case CATACAL_VIEW_OPT_AZ_RANGE: *(pano ? &p->azimuth_range : &q->azimuth_range) = x * DEG; break;
	case CATACAL_VIEW_OPT_ELEV_MIN: *(pano ? &p->elev_min : &q->elev_min) = x * DEG; break;
	case CATACAL_VIEW_OPT_ELEV_MAX: *(pano ? &p->elev_max : &q->elev_max) = x * DEG; break;
	case CATACAL_VIEW_OPT_FLIP: *(pano ? &p->flip : &q->flip) = i; break;
	case CATACAL_VIEW_OPT_YAW: c->yaw = x * DEG; break;
	case CATACAL_VIEW_OPT_PITCH: c->pitch = x * DEG; break;
	case CATACAL_VIEW_OPT_ROLL: c->roll = x * DEG; break;
	case CATACAL_VIEW_OPT_FOV: c->hfov = x * DEG; break;
	case CATACAL_VIEW_OPT_CAM_HEIGHT: g->camera_height_mm = x; break;
	case CATACAL_VIEW_OPT_EXTENT: g->extent_mm = x; break;
	case CATACAL_VIEW_OPT_MMPP: g->mm_per_px = x; break;
	case CATACAL_VIEW_OPT_HEADING: g->heading = x * DEG; break;
	}
	return CATACAL_OK;
}
