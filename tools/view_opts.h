/*
 * The options of an unwarp view, in one table: catacal-lut's command line spells them
 * --NAME VALUE, catacal-robotd's configuration view.LABEL.NAME = VALUE. Angles are in
 * degrees, lengths in mm, sizes in pixels (lut.h's structs hold radians). Nothing here
 * exits: errors come back as text for the caller to prefix with where they came from.
 */
#ifndef CATACAL_VIEW_OPTS_H
#define CATACAL_VIEW_OPTS_H

#include <stddef.h>

#include "catacal/lut.h"

/** The options, in the order of view_opts[]. */
enum view_opt_id {
	VIEW_OPT_RIM = 0,    /* source: mirror rim radius, px */
	VIEW_OPT_DISC,	     /* source: camera reflection radius, px */
	VIEW_OPT_WIDTH,	     /* pano, equirect, perspective */
	VIEW_OPT_HEIGHT,     /* pano, equirect (0: square pixels), perspective */
	VIEW_OPT_AZ_START,   /* pano, equirect: azimuth of the left edge, deg */
	VIEW_OPT_AZ_RANGE,   /* pano, equirect, deg */
	VIEW_OPT_ELEV_MIN,   /* pano, equirect: bottom edge, deg */
	VIEW_OPT_ELEV_MAX,   /* pano, equirect: top edge, deg */
	VIEW_OPT_FLIP,	     /* pano, equirect: mirror image (a flag) */
	VIEW_OPT_YAW,	     /* perspective, deg */
	VIEW_OPT_PITCH,	     /* perspective, deg */
	VIEW_OPT_ROLL,	     /* perspective, deg */
	VIEW_OPT_FOV,	     /* perspective: horizontal field of view, deg */
	VIEW_OPT_CAM_HEIGHT, /* ground: height of the focus above the floor, mm */
	VIEW_OPT_EXTENT,     /* ground: side of the square shown, mm */
	VIEW_OPT_MMPP,	     /* ground: mm per pixel */
	VIEW_OPT_HEADING,    /* ground: azimuth of the map's up direction, deg */
	VIEW_OPT_COUNT
};

/** One option. */
struct view_opt {
	const char *name; /* "elev-min": --elev-min, view.LABEL.elev-min */
	int flag;	  /* 1: a switch (--flip without a value; yes/no in a file) */
	int kinds;	  /* the views it applies to: bit (1 << enum catacal_view_kind) */
};

/** The options, indexed by enum view_opt_id. */
extern const struct view_opt view_opts[VIEW_OPT_COUNT];

/** The id of the option called @p name, or -1. */
int view_opt_find(const char *name);

/**
 * Start a view of kind @p name ("pano", "equirect", "perspective", "ground") with that
 * kind's defaults.
 * @return 0, or -1 for an unknown name.
 */
int view_kind_parse(const char *name, struct catacal_view *v);

/**
 * Set option @p id of view @p v (whose kind is set) or of its source @p src from the text
 * @p value (NULL for a switch given without a value: on). Switches take yes/no, on/off,
 * true/false, 1/0.
 * @return 0, or -1 with the reason in @p err ("does not apply to a ground view",
 *         "'abc' is not a number"), without the option's name.
 */
int view_opt_apply(int id, const char *value, struct catacal_view *v,
		   struct catacal_lut_source *src, char *err, size_t errsize);

/** What catacal_view_check() wants, for messages: "sizes 1 .. 8192 px, ...". */
const char *view_opts_ranges(void);

#endif /* CATACAL_VIEW_OPTS_H */
