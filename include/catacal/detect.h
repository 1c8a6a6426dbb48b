/**
 * @file catacal/detect.h
 * @brief Automatic detection of the cylindrical pattern (core, freestanding): the paper's
 *        section 4, as DESIGN.md 4 states it.
 *
 * Thread safety: reentrant: all state lives in the caller's workspace and result, so
 * distinct detections (distinct workspaces) may run in distinct threads at once.
 *
 * One call, catacal_detect_run(), turns a GREY8 image of the pattern into correspondences
 * (struct catacal_point: pattern intersection (j, i), its R_w point and its pixel) with no
 * user intervention. It runs these stages in order, each a public function that can be
 * called alone on a struct catacal_detect_result filled by the stages before it, each
 * timed (through an optional clock callback: the core has no clock) and counted:
 *
 *  1. CLASSIFY  fuzzy classification: dark = 1, white paper = 0 (levels from the histogram),
 *               and the sensor noise.
 *  2. DISC      initial centre: the centre of the central dark disc (the camera's own
 *               reflection) and its radius.
 *  3. ANGULAR   fuzzy angular accumulator around that centre (2 pi-periodic, triangular
 *               membership), median-filter trend removal, modes -> radial line candidates.
 *  4. LINES     per candidate an angular sector zone, the darkest pixels across it, and a
 *               robust (Hinich-Talwar) line fit, not forced through the centre.
 *  5. CENTRE    the least-squares intersection of the fitted lines (u0, v0).
 *  6. RADIAL    fuzzy radial accumulator around that centre, normalised by a second,
 *               membership-only accumulator; trend removal, modes -> circle candidates.
 *  7. ELLIPSES  per candidate a radial band with the line crossings removed, the darkest
 *               pixels across it, and a robust ellipse fit (algebraic start, geometric
 *               refinement).
 *  8. INTERSECT every line x every ellipse, each kept only where both are seen around it.
 *  9. MATCH     labels: the largest circle is circle 0 (Z_w = top_z_mm); lines are numbered
 *               in increasing image azimuth atan2(v - v0, u - u0) (DESIGN.md 2). The grid is
 *               symmetric, so line 0 is the first line found at or after azimuth 0: psi is
 *               defined modulo 2 pi / vertical_lines (compare labellings up to a constant
 *               shift of the line index). Then the band-centre correction of the circles
 *               (correct_band) and the final points. A pattern with a heading mark
 *               (catacal_pattern.heading_mark) ties the labels instead: the doubled line
 *               is line 0 (line_shift), a mark on the wrong side of its line fails with
 *               CATACAL_E_DETECT_MIRRORED, no mark seen with CATACAL_E_DETECT_HEADING.
 *               Last, each point is measured again on its own pixels
 *               (catacal_detect_refine()): exact beyond the ideal camera.
 *
 * Not every circle is visible: the inner ones can lie inside the central disc (the paper's
 * setup shows 5 of its 6). The result says which circles were found and matched
 * (catacal_detect_ellipse::index); missing inner circles are not a failure, a missing top
 * circle is (it could not be told from the next one). Vertical lines hidden by an occluder
 * (a support rod) are skipped, their neighbours keep their labels (the gaps are multiples
 * of the line spacing). Only intersections inside the image (by border_px) are reported.
 *
 * Memory: nothing allocates. The caller provides a workspace of
 * catacal_detect_workspace_bytes(width, height) bytes (any alignment) and an array for the
 * points; accumulator sizes are compile-time limits (below, with their cost).
 *
 * Pixels follow DESIGN.md 2: the centre of the top-left pixel is (0, 0), u right, v down.
 *
 * Failures: each has its own code (CATACAL_E_DETECT_*, common.h); the result says which
 * stage failed (failed_stage), why (a constant English phrase, detail) and the numbers
 * involved (found, expected). catacal_detect_describe() (host) prints them as a sentence.
 */
#ifndef CATACAL_DETECT_H
#define CATACAL_DETECT_H

#include <stddef.h>
#include <stdint.h>

#include "common.h"
#include "image.h"
#include "pattern.h"

#ifdef __cplusplus
extern "C" {
#endif

/* ---- compile-time limits and their cost ---------------------------------------------- */

/** Most radial lines a detection handles (result: ~150 bytes each). */
#define CATACAL_DETECT_MAX_LINES 64
/** Most circles a detection handles (result: ~200 bytes each). */
#define CATACAL_DETECT_MAX_CIRCLES CATACAL_PATTERN_MAX_HLINES
/** Most intersections: every line with every circle. */
#define CATACAL_DETECT_MAX_POINTS (CATACAL_DETECT_MAX_LINES * CATACAL_DETECT_MAX_CIRCLES)
/** Largest angular accumulator, cells over 2 pi (workspace: 16 bytes per cell). */
#define CATACAL_DETECT_MAX_ANGULAR_CELLS 4096
/** Largest radial accumulator, cells (workspace: 24 bytes per cell). */
#define CATACAL_DETECT_MAX_RADIAL_CELLS 4096
/** Most cells of the coarse grid the disc search works on (workspace: 2 bytes per cell). */
#define CATACAL_DETECT_MAX_GRID_CELLS (320 * 240)

/** The stages, in the order catacal_detect_run() runs them. */
enum catacal_detect_stage {
	CATACAL_DETECT_STAGE_CLASSIFY = 0,
	CATACAL_DETECT_STAGE_DISC = 1,
	CATACAL_DETECT_STAGE_ANGULAR = 2,
	CATACAL_DETECT_STAGE_LINES = 3,
	CATACAL_DETECT_STAGE_CENTRE = 4,
	CATACAL_DETECT_STAGE_RADIAL = 5,
	CATACAL_DETECT_STAGE_ELLIPSES = 6,
	CATACAL_DETECT_STAGE_INTERSECT = 7,
	CATACAL_DETECT_STAGE_MATCH = 8,
	CATACAL_DETECT_NSTAGES = 9,
	CATACAL_DETECT_STAGE_NONE = -1 /**< failed_stage when nothing failed */
};

/** Short lower-case name of a stage ("classify", ..., "match"; "none", "unknown"). */
CATACAL_API const char *catacal_detect_stage_name(int stage);

struct catacal_detect_result;
struct catacal_detect_debug;

/**
 * How to detect. Fill with catacal_detect_params_default(), change what you need, check
 * with catacal_detect_params_check(). Each field: meaning, unit, default, when to change.
 */
struct catacal_detect_params {
	/** Cells of the angular accumulator over 2 pi, 64 .. CATACAL_DETECT_MAX_ANGULAR_CELLS.
	 *  Default 1024 (0.35 deg). More cells only help beyond ~1000 px images. */
	int angular_cells;
	/** Width of a radial accumulator cell in ln(r) (cells are equally spaced in log radius,
	 *  so that one median window suits every circle), 0.0005 .. 0.05. Default 0.004 (0.4 %
	 *  of the radius). */
	double radial_step;
	/** Median window of the angular trend, as a fraction of the line spacing
	 *  2 pi / vertical_lines, 0.1 .. 0.9. Default 0.5 (the paper: "narrower than the gap
	 *  between two maxima"). */
	double angular_trend;
	/** Window of the radial trend, in ln(r), 0.05 .. 1. Default 0.3. The trend is the
	 *  running 20 % quantile, not the median: a circle's ring about the axis is widened by
	 *  the offset of its ellipse (up to +-6 % of its radius for |Delta_xy| = 2 mm), so rings
	 *  fill up to ~60 % of the gaps between them (>= 20 % in radius), and the floor between
	 *  them is what the trend must follow. */
	double radial_trend;
	/** A mode must reach this fraction of the typical strength of the strongest modes,
	 *  0.01 .. 1. Default 0.25. Lower it for patterns partly outside the image. */
	double mode_min_height;
	/** The disc is searched within this distance of the image centre, as a fraction of
	 *  half the smaller image dimension, 0.05 .. 1.5. Default 0.6. */
	double centre_search;
	/** Smallest radius of the central disc, px, >= 2. Default 6. */
	double disc_min_radius_px;
	/** Hinich-Talwar cutoff: fit residuals beyond this many robust standard deviations
	 *  (1.4826 MAD) are dropped and the fit repeated, 1.5 .. 10. Default 3. */
	double talwar_cutoff;
	/** Half width of a line's sector zone, as a fraction of half the line spacing (zones
	 *  of neighbouring lines never overlap), 0.1 .. 1. Default 0.8. */
	double sector;
	/** Smallest darkness of a line or circle across its zone to keep a sample, as a
	 *  fraction of (bright - dark) levels, 0.01 .. 1. Default 0.12. */
	double min_contrast;
	/** Fewest radial lines to go on, 3 .. CATACAL_DETECT_MAX_LINES. Default 3 (the
	 *  least the centre and the solver need). */
	int min_lines;
	/** Fewest circles to go on, 1 .. CATACAL_DETECT_MAX_CIRCLES; also the fewest circles
	 *  the reported points must lie on (MATCH fails otherwise). Default 3 (the least the
	 *  solver needs: a detection that succeeds can be calibrated). */
	int min_circles;
	/** Intersections closer than this to the image border are not reported, px, >= 0.
	 *  Default 2. */
	double border_px;
	/** Correct each circle for the band-centre bias (1, default) or not (0). A printed
	 *  line between heights Z - w/2 and Z + w/2 images between r(Z - w/2) and r(Z + w/2),
	 *  whose middle is r(Z) + r''(Z) w^2 / 8: up to 0.13 px outward on the top circle of a
	 *  large image. MATCH fits the radial model r(Z) of the camera to the circles found
	 *  (3 or more; 2: an exponential) and removes that term. */
	int correct_band;
	/** Pixel aspect ratio alpha_v / alpha_u (the model's `aspect`), 0.5 .. 2. Default 1.
	 *  With non-square pixels the circles image as ellipses stretched along v by this
	 *  factor; the ellipse fits expect that shape. catacal_detect_rim_aspect() measures it. */
	double aspect;
	/** Optional clock for the stage timings: returns seconds from any origin (host:
	 *  CLOCK_MONOTONIC). NULL (default): timings are 0. */
	double (*clock)(void *user);
	/** Passed to clock. */
	void *clock_user;
	/** Optional callback after each stage (and after each line and ellipse fit) with the
	 *  intermediate data: accumulators, fit samples. For pictures and debugging; the
	 *  library writes no files. NULL by default. The data is valid during the call only. */
	void (*debug)(void *user, const struct catacal_detect_debug *info);
	/** Passed to debug. */
	void *debug_user;
};

/** Fill @p p with the defaults listed in the struct. */
CATACAL_API void catacal_detect_params_default(struct catacal_detect_params *p);

/** @return CATACAL_OK, CATACAL_E_INVAL (NULL, or a field out of its range). */
CATACAL_API int catacal_detect_params_check(const struct catacal_detect_params *p);

/** A radial line: the image of a vertical line of the pattern. */
struct catacal_detect_line {
	double theta_hough; /**< angle of the accumulator mode seen from the initial centre, rad,
	                         [0, 2 pi) */
	double strength;    /**< height of the mode above the trend (accumulator units) */
	double point[2];    /**< a point of the fitted line (u, v), px */
	double dir[2];      /**< its unit direction, pointing away from the centre */
	double azimuth;     /**< atan2(dir[1], dir[0]), rad, [0, 2 pi) */
	double r_min;       /**< distance from the refined centre of the innermost inlier, px */
	double r_max;       /**< distance of the outermost inlier, px */
	double rms_px;      /**< RMS distance of the inliers to the fitted line, px */
	int samples;        /**< samples taken across the zone (one per px along the line) */
	int inliers;        /**< samples kept by the robust fit */
	int clipped;        /**< 1 if the line runs into the image border (its end not seen) */
	int index;          /**< vertical line j after matching, -1 before or if unmatched */
};

/**
 * An ellipse: the image of a horizontal line (circle) of the pattern. Points x on it
 * satisfy (x - c)^T M (x - c) = 1 with c = centre and M = [[m[0], m[1]], [m[1], m[2]]]
 * symmetric positive definite.
 */
struct catacal_detect_ellipse {
	double radius_hough; /**< radius of the accumulator mode about the refined centre, px */
	double strength;     /**< height of the mode above the trend (mean darkness, 0 .. 1) */
	double centre[2];    /**< (u, v), px */
	double m[3];         /**< M: m11, m12, m22, px^-2 */
	double a;            /**< semi-major axis, px */
	double b;            /**< semi-minor axis, px */
	double angle;        /**< direction of the major axis from +u towards +v, rad, [0, pi) */
	double rms_px;       /**< RMS geometric distance of the inliers, px */
	double coverage;     /**< fraction of the circumference covered by inliers, 0 .. 1 */
	double band_bias_px; /**< band-centre bias removed from the radius by MATCH, px (0 if
	                          not corrected) */
	int samples;         /**< samples taken across the band */
	int inliers;         /**< samples kept by the robust fit */
	int index;           /**< circle i after matching (0 = top, Z_w = top_z_mm), -1 before
	                          or if unmatched */
};

/**
 * Everything a detection found, stage by stage, and how it went. A caller-owned value
 * (about 14 KB: keep it off small stacks); catacal_detect_run() initialises it.
 */
struct catacal_detect_result {
	int status;           /**< CATACAL_OK or the failure code (also returned) */
	int failed_stage;     /**< enum catacal_detect_stage that failed, or
	                           CATACAL_DETECT_STAGE_NONE */
	const char *detail;   /**< why, a constant English phrase ("" when nothing failed) */
	int found;            /**< the count that failed (lines, circles, ...), or -1 */
	int expected;         /**< what was needed or what the pattern has, or -1 */

	double seconds[CATACAL_DETECT_NSTAGES]; /**< time per stage, s (0 without a clock) */
	int count[CATACAL_DETECT_NSTAGES];      /**< what each stage produced: pixels classified,
	                                             disc edge rays kept, angular modes, lines
	                                             fitted, lines in the centre, radial modes,
	                                             ellipses fitted, intersections, points */
	int width;            /**< image width, px */
	int height;           /**< image height, px */

	/* CLASSIFY */
	double dark_level;    /**< gray level of membership 1 (dark), 0 .. 255 */
	double bright_level;  /**< gray level of membership 0 (white paper) */
	double noise_sigma;   /**< estimated sensor noise, gray levels */

	/* DISC */
	double centre_init[2]; /**< centre of the central dark disc (u, v), px */
	double disc_radius;    /**< its radius, px */
	double blur_px;        /**< blur of the disc's edge: (75 % - 25 % rise) / 1.349, the
	                            standard deviation of a Gaussian blur (optics, pixel and
	                            defocus together), px; sets the margins kept around ridges */

	/* ANGULAR, LINES */
	int lines_expected;    /**< vertical_lines of the pattern */
	int nlines;            /**< entries of lines[] */
	struct catacal_detect_line lines[CATACAL_DETECT_MAX_LINES]; /**< by increasing azimuth
	                                                                after LINES */
	int lines_rejected;    /**< angular modes dropped by the line stage (no line there) */
	double band_outer_px;  /**< radius where the lines end (outer edge of the printed band),
	                            from the lines whose end is inside the image; 0 if none */

	/* CENTRE */
	double centre[2];      /**< least-squares intersection of the lines (u0, v0), px */
	double centre_rms_px;  /**< RMS distance of the lines to it, px */

	/* RADIAL, ELLIPSES */
	int circles_expected;  /**< horizontal_lines of the pattern */
	int ncircles;          /**< entries of circles[] */
	struct catacal_detect_ellipse circles[CATACAL_DETECT_MAX_CIRCLES]; /**< by decreasing
	                                                                       size */
	int circles_rejected;  /**< radial modes dropped by the ellipse stage */

	/* INTERSECT, MATCH */
	int points_unsupported; /**< intersections not reported because the line or the circle
	                             is not seen on both sides of them (occluders, the disc, the
	                             image border) */
	int line_shift;        /**< 0 without a heading mark (line 0 is the first line at or
	                            after azimuth 0); with one (catacal_pattern.heading_mark),
	                            how many lines the labels were turned back so that the
	                            marked line is line 0 */
	int circles_matched;   /**< circles that got an index: they are 0 .. circles_matched - 1
	                            (0 = the top circle; the inner ones may be hidden) */
	int npoints;           /**< points written to the caller's array */
};

/** What the debug callback receives. Pointers are valid during the call only. */
struct catacal_detect_debug {
	int stage;                                  /**< enum catacal_detect_stage just done */
	const struct catacal_detect_result *result; /**< the result so far */
	const struct catacal_image *image;          /**< the input */
	/* ANGULAR and RADIAL: the accumulator (cell k covers the coordinate
	 * origin + k * step; angular: rad, radial: ln(r / 1 px)) */
	int cells;              /**< number of cells, 0 if none */
	double origin;          /**< coordinate of cell 0 */
	double step;            /**< cell width */
	const double *value;    /**< accumulated (radial: normalised) value */
	const float *trend;     /**< median-filter trend */
	const float *residual;  /**< value - trend */
	/* LINES and ELLIPSES: one call per fitted line or ellipse */
	int item;               /**< index into result->lines or ->circles, -1 if none */
	int nsamples;           /**< samples of that fit */
	const float *sample_uv; /**< 2 * nsamples: (u, v) of each sample, px */
	const uint8_t *inlier;  /**< nsamples flags: 1 if kept by the robust fit */
};

/* ---- the pipeline ---------------------------------------------------------------------- */

/**
 * Workspace bytes a detection on a @p width x @p height image needs (any alignment is
 * fine: the detector aligns inside). 0 if the size is out of range (8 .. 16384 per side).
 * What it holds: the accumulators at their compile-time sizes (16 and 24 bytes per
 * angular and radial cell: 160 KB), a coarse grid for the disc search (2 bytes per cell,
 * at most CATACAL_DETECT_MAX_GRID_CELLS: 150 KB), and 21 bytes per fit sample for
 * 2 (w + h) + 2 diag + 64 samples (and a float scratch of at least 8192). Measured: 417 KB
 * at 640x480, 482 KB at 1280x960, 384 KB at 320x240.
 */
CATACAL_API size_t catacal_detect_workspace_bytes(int width, int height);

/**
 * Detect the pattern and write its intersections.
 * @param img GREY8 view (catacal_image_convert() turns other formats into GREY8).
 * @param pattern the printed pattern: its numbers of lines and circles, diameter, line
 *        width and spacing guide the detector.
 * @param params NULL for the defaults.
 * @param ws, ws_bytes workspace of at least catacal_detect_workspace_bytes() bytes.
 * @param result filled in full, on success and on failure.
 * @param points, max_points where to write the points; catacal_pattern_points(pattern)
 *        entries are always enough. Points come line-major (by j, then i).
 * @return CATACAL_OK or a negative code (also in result->status): CATACAL_E_INVAL,
 *         CATACAL_E_IMAGE*, CATACAL_E_PATTERN, CATACAL_E_UNSUPPORTED (more lines or circles
 *         than the compile-time limits), CATACAL_E_DETECT_WORKSPACE, CATACAL_E_BUFFER
 *         (points array too small), or a CATACAL_E_DETECT_* code of the stage that failed.
 */
CATACAL_API int catacal_detect_run(const struct catacal_image *img,
                                   const struct catacal_pattern *pattern,
                                   const struct catacal_detect_params *params, void *ws,
                                   size_t ws_bytes, struct catacal_detect_result *result,
                                   struct catacal_point *points, int max_points);

/**
 * Reset @p r before running stages by hand: everything zero, indices -1, status OK,
 * failed_stage NONE, expected counts from @p pattern, image size from @p img.
 */
CATACAL_API void catacal_detect_result_init(struct catacal_detect_result *r,
                                            const struct catacal_image *img,
                                            const struct catacal_pattern *pattern);

/* ---- the stages, callable one by one (each reads what the previous ones wrote) ------- */

/**
 * Each stage takes the same arguments as catacal_detect_run() (minus the points, for the
 * stages before INTERSECT), reads what earlier stages left in @p r and writes its own
 * part. On failure it sets r->status, r->failed_stage, r->detail, r->found, r->expected
 * and returns the code. The workspace must be the same between stages (the angular and
 * radial accumulators, the membership table live there); CLASSIFY must run first.
 */
CATACAL_API int catacal_detect_classify(const struct catacal_image *img,
                                        const struct catacal_pattern *pattern,
                                        const struct catacal_detect_params *params, void *ws,
                                        size_t ws_bytes, struct catacal_detect_result *r);
CATACAL_API int catacal_detect_disc(const struct catacal_image *img,
                                    const struct catacal_pattern *pattern,
                                    const struct catacal_detect_params *params, void *ws,
                                    size_t ws_bytes, struct catacal_detect_result *r);
CATACAL_API int catacal_detect_angular(const struct catacal_image *img,
                                       const struct catacal_pattern *pattern,
                                       const struct catacal_detect_params *params, void *ws,
                                       size_t ws_bytes, struct catacal_detect_result *r);
CATACAL_API int catacal_detect_lines(const struct catacal_image *img,
                                     const struct catacal_pattern *pattern,
                                     const struct catacal_detect_params *params, void *ws,
                                     size_t ws_bytes, struct catacal_detect_result *r);
CATACAL_API int catacal_detect_centre(const struct catacal_image *img,
                                      const struct catacal_pattern *pattern,
                                      const struct catacal_detect_params *params, void *ws,
                                      size_t ws_bytes, struct catacal_detect_result *r);
CATACAL_API int catacal_detect_radial(const struct catacal_image *img,
                                      const struct catacal_pattern *pattern,
                                      const struct catacal_detect_params *params, void *ws,
                                      size_t ws_bytes, struct catacal_detect_result *r);
CATACAL_API int catacal_detect_ellipses(const struct catacal_image *img,
                                        const struct catacal_pattern *pattern,
                                        const struct catacal_detect_params *params, void *ws,
                                        size_t ws_bytes, struct catacal_detect_result *r);
/** Intersections of every line with every ellipse into @p points (detection order; line
 *  and circle hold positions in r->lines / r->circles until MATCH relabels them). Each is
 *  checked locally: the circle's ridge must be found next to it on both sides of the line,
 *  and the line's ridge on both sides of the circle, within 1 px of the fitted curves;
 *  the others are counted in points_unsupported and not written. */
CATACAL_API int catacal_detect_intersect(const struct catacal_image *img,
                                         const struct catacal_pattern *pattern,
                                         const struct catacal_detect_params *params, void *ws,
                                         size_t ws_bytes, struct catacal_detect_result *r,
                                         struct catacal_point *points, int max_points);
/** Labels lines and circles, keeps the points inside the image, fills pw, sorts, reads
 *  the heading mark, and refines each point on its own pixels (catacal_detect_refine()). */
CATACAL_API int catacal_detect_match(const struct catacal_image *img,
                                     const struct catacal_pattern *pattern,
                                     const struct catacal_detect_params *params, void *ws,
                                     size_t ws_bytes, struct catacal_detect_result *r,
                                     struct catacal_point *points, int max_points);

/** catacal_detect_refine()'s @p how: the crossing's offset across its line was measured on
 *  its own pixels. */
#define CATACAL_DETECT_REFINED_LINE 1
/** catacal_detect_refine()'s @p how: the offset across its circle was. */
#define CATACAL_DETECT_REFINED_CIRCLE 2

/**
 * Each crossing of a finished detection measured again on its own pixels: the last step
 * of MATCH (the points of catacal_detect_run() and catacal_detect_match() are refined;
 * call this for their covariances). The global fits' intersection (line x band-corrected
 * ellipse) is exact only for the ideal camera; here both ink strokes are sampled on either
 * side of the crossing, half-way to the neighbouring crossings at most (no two points
 * share a sample), each fitted robustly by a straight or (where significant) quadratic
 * offset from its global curve, and the two local curves intersected. A stroke seen on
 * one side only (the disc's side) extrapolates its offset; one too little seen there
 * (occluders, the border: fewer than 3 good samples on both sides) keeps its global
 * curve. Each offset is then shrunk towards the global curve by empirical Bayes over the
 * crossings of its stroke (the mean square offset less the mean fit variance: 0 when the
 * global curve explains them). Each point's covariance comes from the residuals of its
 * own fits (the AR(1) factor of consecutive samples, or the image's factor from the step
 * between the two sides of its crossings) and that shrinkage; a stroke kept global has the
 * global fit's variance (as catacal_validate_detect_noise() without rho). Always starts
 * from the global intersection of the point's labels, so calling it again gives the same
 * points.
 * @param ws, ws_bytes a detection workspace (catacal_detect_workspace_bytes()).
 * @param r a successful detection (status CATACAL_OK) on @p img; its lines and circles
 *        carry the labels of @p points.
 * @param params the detection's parameters (NULL: the defaults).
 * @param points, n matched points (labels j, i of @p r); their px are rewritten.
 * @param cov NULL, or 3 n values out: var_u, cov_uv, var_v of each point, px^2.
 * @param how NULL, or n flags out: CATACAL_DETECT_REFINED_LINE | _CIRCLE (0: the global
 *        crossing kept).
 * @return CATACAL_OK, CATACAL_E_INVAL (NULL, n < 0, a failed detection or one of another
 *         image size), CATACAL_E_IMAGE*, CATACAL_E_PATTERN, CATACAL_E_DETECT_WORKSPACE,
 *         CATACAL_E_RANGE (a point's line or circle is not in @p r),
 *         CATACAL_E_DETECT_INTERSECT (they do not cross).
 */
CATACAL_API int catacal_detect_refine(const struct catacal_image *img,
                                      const struct catacal_pattern *pattern,
                                      const struct catacal_detect_params *params, void *ws,
                                      size_t ws_bytes, const struct catacal_detect_result *r,
                                      struct catacal_point *points, int n, double *cov,
                                      int *how);

/* ---- building blocks (used by the stages; public so they can be tested alone) --------- */

/**
 * A 1-D fuzzy accumulator over caller memory: a vote at coordinate x is shared between the
 * two nearest cells by triangular membership (cell k's membership is 1 at its centre
 * origin + k * step and falls linearly to 0 at its neighbours' centres). Periodic
 * accumulators wrap: cell `cells` is cell 0 (angles). Because triangular memberships
 * reproduce linear functions, the membership-weighted mean of the cells of a mode is the
 * mean of the votes that made it, to rounding.
 */
struct catacal_detect_acc {
	int cells;     /**< number of cells, >= 3 */
	int periodic;  /**< 1: 2 pi-periodic (cell `cells` == cell 0) */
	double origin; /**< coordinate of the centre of cell 0 */
	double step;   /**< cell width, > 0 */
	double *vote;  /**< cells values: sum of membership x weight */
	double *norm;  /**< cells values: sum of membership alone (the normaliser), or NULL */
};

/** Set up @p a over @p vote (and @p norm, may be NULL) and zero them. */
CATACAL_API int catacal_detect_acc_init(struct catacal_detect_acc *a, int cells, int periodic,
                                        double origin, double step, double *vote,
                                        double *norm);

/** Add a vote of @p weight at coordinate @p x (outside a non-periodic range: ignored). */
CATACAL_API void catacal_detect_acc_vote(struct catacal_detect_acc *a, double x,
                                         double weight);

/**
 * Running quantile of @p value over @p window cells (odd, >= 3; periodic or with the window
 * truncated at the ends): the trend. @p quantile 0.5 is the running median (the paper's
 * filter); lower quantiles follow the floor between peaks that fill much of the window.
 * @p residual = value - trend (either output may be NULL). @p scratch holds window floats.
 */
CATACAL_API int catacal_detect_acc_trend(const double *value, int cells, int periodic,
                                         int window, double quantile, float *trend,
                                         float *residual, float *scratch);

/** One mode of a trend-removed accumulator. */
struct catacal_detect_mode {
	double position; /**< membership-weighted mean over the mode's cells, in cells */
	double height;   /**< largest residual, accumulator units */
	double mass;     /**< sum of the residual over the mode */
	double width;    /**< width at half height, cells */
	int lo;          /**< first cell of the mode (may be > hi when it wraps) */
	int hi;          /**< last cell of the mode */
};

/**
 * Modes of @p residual: local maxima above @p min_height, at least @p min_separation cells
 * apart (the higher wins), each extending while the residual stays > 0 (at most
 * min_separation / 2 cells each side). Written by decreasing height.
 * @return number of modes written (<= max_modes).
 */
CATACAL_API int catacal_detect_acc_modes(const float *residual, int cells, int periodic,
                                         double min_height, int min_separation,
                                         struct catacal_detect_mode *modes, int max_modes);

/** A fitted line: unit normal n and offset d with n . x = d for x on the line. */
struct catacal_detect_linefit {
	double n[2];   /**< unit normal */
	double d;      /**< offset, px */
	double rms;    /**< RMS distance of the inliers, px */
	int inliers;   /**< points kept */
};

/**
 * Robust line fit (Hinich-Talwar): orthogonal least squares, then repeatedly drop the
 * points farther than @p cutoff robust standard deviations (1.4826 x the median absolute
 * distance, floored at 0.01 px) and refit, until the kept set stops changing.
 * @param xy 2 * n coordinates.
 * @param init starting line, or NULL for a deterministic least-median-of-squares start
 *        over pairs of points (handles up to ~45 % outliers).
 * @param scratch n floats.
 * @param keep n flags out (1 = inlier).
 * @return CATACAL_OK, CATACAL_E_INVAL, or CATACAL_E_DETECT_LINE_FIT (fewer than 2 points,
 *         or the points are all in one place).
 */
CATACAL_API int catacal_detect_fit_line(const float *xy, int n,
                                        const struct catacal_detect_linefit *init,
                                        double cutoff, float *scratch,
                                        struct catacal_detect_linefit *out, uint8_t *keep);

/**
 * Robust ellipse fit: algebraic (conic with trace 1, in normalised coordinates) on all
 * points, then Levenberg-Marquardt on the centre and M minimising the geometric distances
 * (exact for circles, first order in the eccentricity otherwise), with Hinich-Talwar
 * rejection at @p cutoff robust standard deviations.
 * @param roundness if > 0, a prior on the shape: the relative anisotropy of M
 *        ((M11 - M22) / mean and 2 M12 / mean, about 2 (a/b - 1)) is taken as Gaussian with
 *        this standard deviation, weighed against the data at their robust scale. It only
 *        matters where the points leave the shape free (a short arc). 0: none.
 * @param init starting ellipse (centre, m), or NULL for the algebraic start.
 * @param scratch n floats.
 * @param keep n flags out (1 = inlier).
 * On success out's centre, m, a, b, angle, rms_px and inliers are set (the other fields
 * are left as they were).
 * @return CATACAL_OK, CATACAL_E_INVAL, or CATACAL_E_DETECT_ELLIPSE_FIT (fewer than 6
 *         points, no ellipse through them, or the iterations diverged).
 */
CATACAL_API int catacal_detect_fit_ellipse(const float *xy, int n,
                                           const struct catacal_detect_ellipse *init,
                                           double cutoff, double roundness, float *scratch,
                                           struct catacal_detect_ellipse *out, uint8_t *keep);

/**
 * Where the half-line from @p from along the line's dir meets the ellipse: the
 * intersection with (x - from) . dir > 0 (from = the centre, inside the ellipse).
 * @return CATACAL_OK or CATACAL_E_DETECT_INTERSECT (no such intersection).
 */
CATACAL_API int catacal_detect_intersect_line_ellipse(const struct catacal_detect_line *l,
                                                      const struct catacal_detect_ellipse *e,
                                                      const double from[2], double px[2]);

/* ---- pixel aspect ratio from the mirror rim (paper 2.2; issue 5) ----------------------- */

/**
 * Estimate the pixel aspect ratio from the image of the mirror rim (the edge between the
 * mirror's image and the dark mount around it): rays from @p centre find the outermost
 * strong bright-to-dark edge, an ellipse is fitted robustly to the edge points, and the
 * ratio of its vertical to its horizontal diameter is alpha_v / alpha_u (the model's
 * `aspect`; alpha_u / alpha_v is its inverse).
 * @param centre image of the mirror axis (result->centre of a detection).
 * @param r_min search only beyond this radius, px (e.g. result->band_outer_px).
 * @param rim out: the fitted rim ellipse (may be NULL).
 * @return CATACAL_OK, CATACAL_E_INVAL, CATACAL_E_IMAGE*, CATACAL_E_DETECT_WORKSPACE or
 *         CATACAL_E_DETECT_RIM (the rim is not seen well enough: fewer than a quarter of
 *         the rays found it, or fewer than 4 rays within 25 deg of either axis).
 */
CATACAL_API int catacal_detect_rim_aspect(const struct catacal_image *img,
                                          const double centre[2], double r_min, void *ws,
                                          size_t ws_bytes, struct catacal_detect_ellipse *rim,
                                          double *aspect);

/* ---- host layer ---------------------------------------------------------------------- */

/**
 * Run a detection with a workspace from malloc (host). @p params NULL: defaults with the
 * host clock. Other arguments and returns as catacal_detect_run(), plus CATACAL_E_NOMEM.
 */
CATACAL_API int catacal_detect_image(const struct catacal_image *img,
                                     const struct catacal_pattern *pattern,
                                     const struct catacal_detect_params *params,
                                     struct catacal_detect_result *result,
                                     struct catacal_point *points, int max_points);

/** Seconds on the host's monotonic clock (a ready clock callback; @p user is ignored). */
CATACAL_API double catacal_detect_host_clock(void *user);

/**
 * One sentence about a result (host): "detected 85 points: 17 of 17 lines, circles 0..4
 * of 6" or "stage lines: too few radial lines found (2 found, 3 needed): ...".
 * @return @p buf.
 */
CATACAL_API const char *catacal_detect_describe(const struct catacal_detect_result *r,
                                                char *buf, size_t size);

/** Current version of the points text format. */
#define CATACAL_POINTS_FILE_VERSION 1

/**
 * Write correspondences atomically as text (host): `catacal_points = 1`, `image_width`,
 * `image_height`, `count`, then one `point = j i X_w Y_w Z_w u v` line per point
 * (17 significant digits).
 */
CATACAL_API int catacal_points_write(const char *path, int width, int height,
                                     const struct catacal_point *points, int n,
                                     struct catacal_diag *diag);

/**
 * Read a points file (host): validated like the other text formats; a point outside the
 * declared image (pixel centres -0.5 .. width - 0.5, -0.5 .. height - 0.5) is
 * CATACAL_E_RANGE. @p points is malloc'd (free() it); @p n receives the count; width,
 * height may be NULL.
 */
CATACAL_API int catacal_points_read(const char *path, int *width, int *height,
                                    struct catacal_point **points, int *n,
                                    struct catacal_diag *diag);

/** What the overlay drawer draws, and how. */
struct catacal_overlay_options {
	int draw_lines;        /**< fitted radial lines, from r_min to r_max; default 1 */
	int draw_ellipses;     /**< fitted ellipses; default 1 */
	int draw_centre;       /**< initial (small) and refined (large) centre crosses; default 1 */
	int draw_labels;       /**< "j,i" next to each point (a 3x5 pixel font); default 1 */
	double magnify;        /**< residual vectors are drawn this many times longer; default 20 */
};

/** Fill @p o with the defaults. */
CATACAL_API void catacal_overlay_options_default(struct catacal_overlay_options *o);

/**
 * Draw a detection over its image (host): @p out becomes an RGB24 copy of the GREY8 @p img
 * (allocated; free with catacal_image_free()) with the centre, lines, ellipses, points
 * (crosses), their labels and, if @p residuals is not NULL, each point's residual vector
 * (2 * n values, px, e.g. reprojected - detected) magnified. @p r, @p points may come from
 * a failed detection: whatever was found is drawn.
 * @return CATACAL_OK, CATACAL_E_INVAL, CATACAL_E_IMAGE_FORMAT or CATACAL_E_NOMEM.
 */
CATACAL_API int catacal_overlay_draw(const struct catacal_image *img,
                                     const struct catacal_detect_result *r,
                                     const struct catacal_point *points, int n,
                                     const double *residuals,
                                     const struct catacal_overlay_options *o,
                                     struct catacal_image *out);

#ifdef __cplusplus
}
#endif

#endif /* CATACAL_DETECT_H */
