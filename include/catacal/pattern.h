/**
 * @file catacal/pattern.h
 * @brief The cylindrical calibration pattern (core) and its `*.pattern` file (host).
 *
 * A regular black grid printed on white paper and wrapped around the mirror's cylindrical
 * glass, its axis on the mirror axis (paper, section 4). In the pattern frame R_w
 * (DESIGN.md 2) the origin is on the cylinder axis at the height of the top horizontal
 * line, Z_w points up, vertical line j lies at azimuth j * 2 pi / vertical_lines and
 * horizontal line ("circle") i at Z_w = top_z_mm - i * spacing_mm, i = 0 at the top. The
 * intersection (j, i) is at (R cos a_j, R sin a_j, Z_i) with R = diameter_mm / 2.
 *
 * The default is the paper's pattern: 55 mm diameter, 17 vertical lines, 6 horizontal
 * lines every 10 mm, the top one at Z_w = 0. The paper does not give the line width; we
 * use 1.0 mm, which a laser printer draws cleanly and which images at 0.6 px (bottom
 * circle) to 2.6 px (top circle) wide at 320x240 with the paper's mirror, and twice that
 * at 640x480. The printed band extends margin_mm (default 5 mm, half a cell) beyond the
 * top and bottom lines so that every intersection has white cells around it.
 */
#ifndef CATACAL_PATTERN_H
#define CATACAL_PATTERN_H

#include "common.h"

#ifdef __cplusplus
extern "C" {
#endif

/** Limits checked by catacal_pattern_check(). */
#define CATACAL_PATTERN_MAX_VLINES 256
#define CATACAL_PATTERN_MAX_HLINES 64
/** Most intersections a pattern can have. */
#define CATACAL_PATTERN_MAX_POINTS (CATACAL_PATTERN_MAX_VLINES * CATACAL_PATTERN_MAX_HLINES)

/** A cylindrical grid. All lengths in mm. */
struct catacal_pattern {
	double diameter_mm;   /**< cylinder (glass) diameter, > 0; default 55 */
	int vertical_lines;   /**< number of vertical lines, 3 .. 256; default 17 */
	int horizontal_lines; /**< number of horizontal lines (circles), 1 .. 64; default 6 */
	double spacing_mm;    /**< distance between horizontal lines, > 0; default 10 */
	double line_width_mm; /**< printed line width, > 0 and below both cell sizes; default 1 */
	double top_z_mm;      /**< Z_w of the top horizontal line; default 0 (defines R_w) */
	double margin_mm;     /**< printed paper beyond the top and bottom lines, >= 0; default 5 */
};

/**
 * A correspondence: one pattern intersection and the pixel where it is seen. The
 * detector produces them (catacal/detect.h), the solvers consume them (catacal/solve.h).
 */
struct catacal_point {
	int line;     /**< vertical line index j, 0 .. vertical_lines - 1 */
	int circle;   /**< horizontal line index i, 0 (top) .. horizontal_lines - 1 */
	double pw[3]; /**< the intersection in R_w, mm (catacal_pattern_point()) */
	double px[2]; /**< where it is seen: (u, v), px (DESIGN.md 2 pixel convention) */
};

/** The paper's pattern (see the file comment). */
CATACAL_API void catacal_pattern_default(struct catacal_pattern *p);

/** @return CATACAL_OK, CATACAL_E_INVAL (NULL) or CATACAL_E_PATTERN. */
CATACAL_API int catacal_pattern_check(const struct catacal_pattern *p);

/** Number of intersections: vertical_lines * horizontal_lines. */
CATACAL_API int catacal_pattern_points(const struct catacal_pattern *p);

/** Azimuth of vertical line j in R_w, rad: j * 2 pi / vertical_lines. */
CATACAL_API double catacal_pattern_line_azimuth(const struct catacal_pattern *p, int line);

/** Z_w of horizontal line i, mm: top_z_mm - i * spacing_mm. */
CATACAL_API double catacal_pattern_circle_z(const struct catacal_pattern *p, int circle);

/**
 * R_w coordinates of the intersection of vertical line @p line and circle @p circle.
 * @return CATACAL_OK, or CATACAL_E_INVAL if an index is out of range.
 */
CATACAL_API int catacal_pattern_point(const struct catacal_pattern *p, int line, int circle,
                                      double pw[3]);

/* ---- host layer ---------------------------------------------------------------------- */

/** Current version of the `*.pattern` text format. */
#define CATACAL_PATTERN_FILE_VERSION 1

/**
 * Parse a `*.pattern` text:
 *
 *     catacal_pattern = 1        (format version, first key)
 *     diameter_mm = 55
 *     vertical_lines = 17
 *     horizontal_lines = 6
 *     spacing_mm = 10
 *     line_width_mm = 1
 *     top_z_mm = 0               (optional, default 0)
 *     margin_mm = 5              (optional, default 5)
 *
 * `#` starts a comment; blank lines are ignored. Unknown or duplicated keys, missing
 * required keys, malformed numbers and out-of-range values are errors, reported with the
 * name and line.
 */
CATACAL_API int catacal_pattern_parse(const char *text, const char *name,
                                      struct catacal_pattern *p, struct catacal_diag *diag);

/** Read and parse a `*.pattern` file. */
CATACAL_API int catacal_pattern_read(const char *path, struct catacal_pattern *p,
                                     struct catacal_diag *diag);

/** Write a `*.pattern` file atomically (values with 17 significant digits). */
CATACAL_API int catacal_pattern_write(const char *path, const struct catacal_pattern *p,
                                      struct catacal_diag *diag);

#ifdef __cplusplus
}
#endif

#endif /* CATACAL_PATTERN_H */
