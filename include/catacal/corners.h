/**
 * @file catacal/corners.h
 * @brief Planar checkerboard corners: the `*.corners` file (host) and the corner finder.
 *
 * Thread safety: reentrant; a struct catacal_corner_set belongs to its caller.
 *
 * A planar calibration target is a checkerboard of `cols` x `rows` inner corners (the
 * points where four squares meet), squares `square_mm` wide. Corner (i, j), 0 <= i < cols,
 * 0 <= j < rows, lies at (i * square_mm, j * square_mm, 0) in the board's own frame (mm).
 * Which corner is (0, 0) is the finder's (or the other tool's) choice: a checkerboard
 * with an even number of squares along a side is symmetric, so a calibrator must not rely
 * on the labelling beyond its being a consistent grid within each view.
 *
 * The corner file holds the corners of many views (images) of one board seen by one
 * camera, so that corners from another tool (OpenCV, OCamCalib, Kalibr) can be used and
 * ours can be inspected (DESIGN.md 6):
 *
 *     # comment
 *     catacal_corners = 1
 *     board_cols = 6          # inner corners along i, 2 .. CATACAL_CORNERS_MAX_SIDE
 *     board_rows = 7          # inner corners along j
 *     square_mm = 30          # finite, > 0
 *     image_width = 1024      # every view's image size, 1 .. CATACAL_IMAGE_MAX_DIM
 *     image_height = 768
 *     views = 2               # how many `view =` blocks follow
 *     view = VMRImage0.jpg    # the image's name, as given (no '#', no newline)
 *     corners = 42            # how many `corner =` lines follow, 0 .. cols * rows
 *     corner = 0 0 412.25 300.5          # i j u v (px, DESIGN.md 2)
 *     corner = 1 0 420.5 310.75 0.08     # i j u v sigma: optional standard deviation (px)
 *     ...
 *     view = VMRImage1.jpg
 *     corners = 0             # a view where no board was found
 *
 * The keys before the first `view` may come in any order, each once; `catacal_corners`
 * must be first. Within a view, every (i, j) appears at most once and every (u, v) lies
 * inside the declared image (pixel centres -0.5 .. width - 0.5). `sigma` is the estimated
 * standard deviation of u and of v (isotropic, px), written by finders that estimate it;
 * absent (0 in memory) means unknown. Readers refuse anything else with a message naming
 * the line.
 */
#ifndef CATACAL_CORNERS_H
#define CATACAL_CORNERS_H

#include "common.h"

#ifdef __cplusplus
extern "C" {
#endif

/** Version written into (and the newest accepted from) `*.corners` files. */
#define CATACAL_CORNERS_FILE_VERSION 1
/** Most inner corners along one side of a board. */
#define CATACAL_CORNERS_MAX_SIDE 64
/** Most views in one corner file. */
#define CATACAL_CORNERS_MAX_VIEWS 10000
/** Size of a view's image name buffer (names are at most this minus 1 bytes). */
#define CATACAL_CORNERS_NAME_MAX 256

/** One detected (or given) board corner. */
struct catacal_corner {
	int i;        /**< board column, 0 .. cols - 1 */
	int j;        /**< board row, 0 .. rows - 1 */
	double u;     /**< image position, px (DESIGN.md 2) */
	double v;     /**< image position, px */
	double sigma; /**< estimated standard deviation of u and v, px; 0 = unknown */
};

/** The corners found in one image. */
struct catacal_corner_view {
	char image[CATACAL_CORNERS_NAME_MAX]; /**< the image's name (NUL-terminated) */
	int n;                                /**< corners, 0 .. cols * rows */
	struct catacal_corner *corners;       /**< n corners, malloc'd (NULL when n = 0) */
};

/** A board and its corners in every view of one camera. */
struct catacal_corner_set {
	int cols;         /**< inner corners along i, 2 .. CATACAL_CORNERS_MAX_SIDE */
	int rows;         /**< inner corners along j, 2 .. CATACAL_CORNERS_MAX_SIDE */
	double square_mm; /**< square size, mm, finite and > 0 */
	int width;        /**< image width of every view, px */
	int height;       /**< image height of every view, px */
	int nviews;       /**< views, 0 .. CATACAL_CORNERS_MAX_VIEWS */
	struct catacal_corner_view *views; /**< nviews views, malloc'd (NULL when 0) */
};

/**
 * Validate a corner set as the file format demands (the header above): board and image
 * sizes in range, every name non-empty, shorter than CATACAL_CORNERS_NAME_MAX, without
 * '#', control characters or leading/trailing blanks, every corner index in the board,
 * no index twice in a view, every position finite and inside the image, sigma finite and
 * >= 0 (host).
 * @return CATACAL_OK, CATACAL_E_INVAL (NULL) or CATACAL_E_CORNERS_SET, with @p diag
 *         naming the view and corner.
 */
CATACAL_API int catacal_corners_check(const struct catacal_corner_set *s,
                                      struct catacal_diag *diag);

/**
 * Parse the text of a `*.corners` file (host). @p name is used in messages (NULL:
 * "(corners)"). On success @p s owns malloc'd arrays: free them with catacal_corners_free().
 * On failure @p s is left empty (nothing to free).
 * @return CATACAL_OK, CATACAL_E_INVAL, CATACAL_E_NOMEM, CATACAL_E_PARSE, CATACAL_E_KEY,
 *         CATACAL_E_VERSION, CATACAL_E_RANGE or CATACAL_E_TRUNCATED (fewer views or
 *         corners than announced), with @p diag naming the line.
 */
CATACAL_API int catacal_corners_parse(const char *text, const char *name,
                                      struct catacal_corner_set *s, struct catacal_diag *diag);

/**
 * Read a `*.corners` file of at most 64 MiB (host); as catacal_corners_parse(), plus
 * CATACAL_E_NOENT and CATACAL_E_IO.
 */
CATACAL_API int catacal_corners_read(const char *path, struct catacal_corner_set *s,
                                     struct catacal_diag *diag);

/**
 * Write @p s to @p path atomically (catacal_file_write_atomic(); host). Positions and
 * sizes are written with 17 significant digits, so a read gives back the same set;
 * sigma only for corners whose sigma is > 0.
 * @return CATACAL_OK, CATACAL_E_INVAL, CATACAL_E_CORNERS_SET (catacal_corners_check()
 *         refused the set; nothing written), CATACAL_E_NOMEM or CATACAL_E_IO.
 */
CATACAL_API int catacal_corners_write(const char *path, const struct catacal_corner_set *s,
                                      struct catacal_diag *diag);

/**
 * Free the arrays of a set filled by catacal_corners_parse(), catacal_corners_read() or
 * built with malloc() the same way, and zero it (host). NULL is fine.
 */
CATACAL_API void catacal_corners_free(struct catacal_corner_set *s);

/* ---- the corner finder (host) ---------------------------------------------------------- */

struct catacal_image;

/**
 * What catacal_corners_find() looks for and how hard. catacal_corner_options_default()
 * gives values measured on the three OCamCalib sets and on renders (docs/RESULTS.md);
 * none depends on the image size.
 */
struct catacal_corner_options {
	int cols;             /**< the board's inner corners along i, 2 .. CATACAL_CORNERS_MAX_SIDE */
	int rows;             /**< ... along j (the board may appear either way round) */
	double blur_px;       /**< Gaussian blur before the saddle response, px, 0.3 .. 10
	                           (default 1) */
	double min_contrast;  /**< least difference between the bright and the dark squares
	                           around a corner and across an edge, grey levels (0, 255]
	                           (default 20) */
	double min_response;  /**< least saddle response -det(Hessian) of a candidate, grey
	                           levels per px^2 squared, >= 0 (default 0.5) */
	int max_candidates;   /**< strongest candidates examined, 1 .. 1000000 (default 6000) */
	int allow_partial;    /**< 1: accept a grid with the board's extent but holes (the
	                           corners found are labelled); 0 (default): all corners */
};

/** What the finder saw (for messages and benchmarks). */
struct catacal_corner_info {
	int candidates;   /**< local maxima of the saddle response examined */
	int saddles;      /**< candidates that read as X-junctions */
	int seeds;        /**< grids grown */
	int grid_cols;    /**< extent of the largest grid along its first axis, corners */
	int grid_rows;    /**< ... along its second axis */
	int grid_corners; /**< corners in the largest grid */
	int unrefined;    /**< corners whose sub-pixel refinement failed (saddle fit kept) */
};

/** Defaults for a board of @p cols x @p rows inner corners (host). NULL is ignored. */
CATACAL_API void catacal_corner_options_default(struct catacal_corner_options *o, int cols,
                                                int rows);

/**
 * Find the checkerboard of @p o in @p img (GREY8, GREY16, RGB24 or YUYV; host).
 * Saddle points are read as X-junctions and joined into a grid through their nearest
 * neighbours only, so curved, shrunken and rotated boards (a board in a convex mirror)
 * are found; each corner is refined to the saddle of the image blurred at 0.08 x the local
 * square size, whose fit residual gives its sigma (scaled by 1.35, calibrated on renders
 * with truth: docs/RESULTS.md). The labelling: i along the board's @p cols, and of
 * the board's symmetric labellings the one whose corner (0, 0) is nearest the top-left of
 * the image.
 * @param[out] view  n and corners (malloc'd; free() them, or catacal_corners_free() of a
 *                   set holding the view); image is left untouched. Empty on failure.
 * @param[out] info  what the finder saw, or NULL; filled on failure too.
 * @return CATACAL_OK, CATACAL_E_INVAL, CATACAL_E_NOMEM, an image code
 *         (catacal_image_check()), CATACAL_E_CORNERS_OPTIONS, CATACAL_E_CORNERS_NONE
 *         (no grid of saddle points), CATACAL_E_CORNERS_PARTIAL (a grid smaller than the
 *         board, or with holes) or CATACAL_E_CORNERS_SIZE (a grid larger than the board:
 *         the board size given is wrong), with @p diag saying what was found.
 */
CATACAL_API int catacal_corners_find(const struct catacal_image *img,
                                     const struct catacal_corner_options *o,
                                     struct catacal_corner_view *view,
                                     struct catacal_corner_info *info,
                                     struct catacal_diag *diag);

#ifdef __cplusplus
}
#endif

#endif /* CATACAL_CORNERS_H */
