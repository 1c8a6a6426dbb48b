/**
 * @file catacal/pattern.h
 * @brief The cylindrical calibration pattern (core) and its `*.pattern` file (host).
 *
 * Thread safety: reentrant (no global state).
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
 *
 * The glass wall. The strip is usually wrapped on the OUTSIDE of a glass tube (the mirror's
 * protective cylinder): a ray reflected by the mirror leaves F, meets the tube's inner wall,
 * refracts into the glass, crosses the wall and reaches the print on the outer face. That
 * moves where the crossings appear by up to several pixels and, unmodelled, biases k,
 * alpha and dz while leaving a tiny residual (a 2 mm wall: alpha -14 %). Give the wall as
 * an input (wall_mm, wall_index, print_face): left free, the thickness is 99.8 %
 * correlated with alpha and dz. With wall_mm > 0 and print_face CATACAL_PRINT_OUTER,
 * diameter_mm is the tube's OUTER diameter (where the print is) and the inner wall is at
 * radius diameter_mm / 2 - wall_mm; with CATACAL_PRINT_INNER the print is on the inner
 * face (radius diameter_mm / 2 - wall_mm) and nothing refracts. wall_mm = 0 (the default)
 * is a print in air at diameter_mm / 2, as before.
 *
 * The heading mark (optional, heading_mark = CATACAL_HEADING_DOUBLE). A grid of identical
 * lines reads the same turned by one line spacing, so which line is line 0 (and psi, and
 * the panorama's first column) is otherwise arbitrary, and a strip printed mirrored reads
 * the same as one printed right. The mark doubles line 0: a second vertical line, half as
 * wide (CATACAL_HEADING_WIDTH of line_width_mm), its centre a third of the line spacing
 * (CATACAL_HEADING_OFFSET) from line 0 towards line 1, over the whole band. The detector
 * then labels the doubled line 0, and reports a mark on the other side of its line
 * (a mirrored print) as CATACAL_E_DETECT_MIRRORED and a mark it cannot find as
 * CATACAL_E_DETECT_HEADING. The field lives in what was the struct's tail padding (its
 * size and the other members' offsets are unchanged on LP64 and ILP32 ARM); a pattern made
 * by catacal_pattern_default() has no mark.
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
	double wall_mm;       /**< glass wall between the mirror and the print, mm, >= 0 and
	                           below the radius; default 0 (no glass: a print in air) */
	double wall_index;    /**< refractive index of the wall, 1 .. 4; default 1.5 */
	int print_face;       /**< enum catacal_print_face; default CATACAL_PRINT_OUTER */
	int heading_mark;     /**< enum catacal_heading_mark; default CATACAL_HEADING_NONE */
};

/** The heading mark (catacal_pattern.heading_mark; see the file comment). */
enum catacal_heading_mark {
	CATACAL_HEADING_NONE = 0,  /**< no mark: line 0 is the first line at or after azimuth 0 */
	CATACAL_HEADING_DOUBLE = 1 /**< line 0 doubled by a thinner line towards line 1 */
};

/** Where the heading mark's line is, from line 0 towards line 1, in line spacings. */
#define CATACAL_HEADING_OFFSET (1.0 / 3.0)
/** Width of the heading mark's line, relative to line_width_mm. */
#define CATACAL_HEADING_WIDTH 0.5

/** Which face of the glass tube carries the print (catacal_pattern.print_face). */
enum catacal_print_face {
	CATACAL_PRINT_OUTER = 0, /**< on the outer face, diameter_mm: seen through the wall */
	CATACAL_PRINT_INNER = 1  /**< on the inner face, diameter_mm - 2 wall_mm: no refraction */
};

/**
 * The glass wall as the projection needs it (catacal_pattern_wall()): the print lies on
 * the cylinder of radius radius_mm about the Z_w axis, and a glass wall of thickness
 * thickness_mm and index index lies inside it (from radius_mm - thickness_mm to
 * radius_mm). thickness_mm = 0: no refraction (index is then ignored).
 */
struct catacal_wall {
	double radius_mm;    /**< radius of the print (the wall's outer face), mm, > 0 */
	double thickness_mm; /**< wall thickness, mm, 0 <= thickness < radius */
	double index;        /**< refractive index of the glass, 1 .. 4 (1.5 for most glass) */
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

/* after the pattern types: model.h holds a pattern in its limits (circular otherwise) */
#include "model.h"

/** The paper's pattern (see the file comment). */
CATACAL_API void catacal_pattern_default(struct catacal_pattern *p);

/** @return CATACAL_OK, CATACAL_E_INVAL (NULL) or CATACAL_E_PATTERN (also: a heading mark
 *  that is not CATACAL_HEADING_NONE or _DOUBLE, or whose white gap to line 0 would be
 *  narrower than a line width). */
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

/** Radius of the printed lines, mm: diameter_mm / 2, less wall_mm for CATACAL_PRINT_INNER. */
CATACAL_API double catacal_pattern_radius(const struct catacal_pattern *p);

/**
 * The wall the projection of @p p's points must refract through: radius = the print's
 * radius, thickness = wall_mm for CATACAL_PRINT_OUTER and 0 otherwise, index = wall_index.
 */
CATACAL_API void catacal_pattern_wall(const struct catacal_pattern *p, struct catacal_wall *w);

/** No wall: radius 1 mm, thickness 0, index 1.5 (projections are then the plain model's). */
CATACAL_API void catacal_wall_none(struct catacal_wall *w);

/**
 * @return CATACAL_OK, CATACAL_E_INVAL (NULL) or CATACAL_E_WALL (a value non-finite or out
 *         of its range: radius > 0, 0 <= thickness < radius, 1 <= index <= 4). A thickness
 *         of 0 is "no wall" whatever the other (finite) values, so a zeroed struct is valid.
 */
CATACAL_API int catacal_wall_check(const struct catacal_wall *w);

/**
 * Where the refracted path from F to a point P of the print crosses the wall's inner face
 * (R_w coordinates, mm). Exact, in full 3-D: Q = (r cos phi, r sin phi, z) on the inner
 * cylinder r = radius - thickness is the stationary point (a minimum) of the optical path
 *
 *     L(phi, z) = |Q - F| + index |P - Q|
 *
 * (Fermat's principle, i.e. Snell's law at Q with the cylinder's normal; the print touches
 * the outer face, so nothing refracts there). Solved by a damped Newton method on the 2 x 2
 * Hessian of L (backtracking on L; steep rays, beyond about -60 degrees, need the damping)
 * from the straight segment F P's crossing of the inner cylinder; it stops when the
 * gradient of L is below 1e-13 (mm/mm). A mirror pixel then images Q: the model projects Q
 * instead of P (catacal_pattern_project()).
 *
 * Jacobians by the implicit function theorem on grad L = 0:
 * d(phi, z)/d(theta) = -H^-1 d(grad L)/d(theta) for theta = F, P.
 *
 * @param f      F in R_w (the model's Delta), mm; must be strictly inside the inner face.
 * @param p      the print point, mm; must be strictly outside the inner face.
 * @param[out] q the crossing of the inner face, mm (P itself when thickness is 0).
 * @param[out] dq_df, dq_dp  row-major 3 x 3 dQ/dF and dQ/dP, or NULL (0 and the identity
 *             when thickness is 0).
 * @return CATACAL_OK, CATACAL_E_WALL, CATACAL_E_POINT_NONFINITE, CATACAL_E_WALL_INSIDE (F
 *         is not inside the inner face, or P not outside it) or CATACAL_E_WALL_NO_PATH
 *         (the Newton iteration did not converge); outputs are zeroed on failure.
 */
CATACAL_API int catacal_wall_refract(const struct catacal_wall *w, const double f[3],
                                     const double p[3], double q[3], double dq_df[9],
                                     double dq_dp[9]);

/**
 * Forward trace: the ray from F along @p d (any length, R_w) meets the inner face, refracts
 * by Snell's law (1 -> index) and goes on in the glass to the outer face, where the print
 * is. Without a wall it is the ray's crossing of the print's cylinder.
 * @param[out] p where the ray reaches the print, mm.
 * @return CATACAL_OK, CATACAL_E_WALL, CATACAL_E_POINT_NONFINITE, CATACAL_E_WALL_INSIDE (F
 *         not inside the inner face) or CATACAL_E_WALL_NO_PATH (a vertical ray: it never
 *         reaches the wall); @p p is zeroed on failure.
 */
CATACAL_API int catacal_wall_trace(const struct catacal_wall *w, const double f[3],
                                   const double d[3], double p[3]);

/**
 * Project a point of the print through the wall: catacal_model_project() of the wall
 * crossing catacal_wall_refract(w, Delta, pw). @p w NULL or of thickness 0: exactly
 * catacal_model_project().
 * @return the codes of both.
 */
CATACAL_API int catacal_pattern_project(const struct catacal_model *m,
                                        const struct catacal_wall *w, const double pw[3],
                                        double px[2]);

/**
 * catacal_pattern_project() with its analytic Jacobians (the model's, chained with the
 * wall's dQ/dDelta and dQ/dP).
 * @param[out] jp d(u, v)/d(parameters), row-major 2 x CATACAL_NPARAMS_EXT in enum
 *                catacal_param order (aspect, tilt_x, tilt_y included), or NULL.
 * @param[out] jx d(u, v)/d(pw), row-major 2 x 3, or NULL.
 */
CATACAL_API int catacal_pattern_project_jacobian(const struct catacal_model *m,
                                                 const struct catacal_wall *w,
                                                 const double pw[3], double px[2],
                                                 double jp[2 * CATACAL_NPARAMS_EXT],
                                                 double jx[2 * 3]);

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
 *     wall_mm = 2                (optional, default 0: the glass between mirror and print)
 *     wall_index = 1.5           (optional, default 1.5)
 *     print_face = outer         (optional, default outer; or inner)
 *     heading_mark = double      (optional, default none: line 0 doubled, see above)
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
