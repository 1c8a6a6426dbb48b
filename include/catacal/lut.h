/**
 * @file catacal/lut.h
 * @brief Unwarp views, compact fixed-point lookup tables and the remap kernels (core);
 *        table files (host).
 *
 * Thread safety: table builds and remaps are reentrant and a built table may be read by
 * many threads at once; a remap pool is driven by one thread at a time (see
 * catacal_remap_pool_open()).
 *
 * What a robot runs on every frame: a table built once for a view (a panorama, a virtual
 * perspective camera, a bird's-eye view of the floor) gives, for every output pixel, the
 * source pixel it shows; a remap kernel applies it to each frame.
 *
 * **Frame of the views.** Every view is defined in the mirror frame R_c (DESIGN.md 2:
 * origin at the focus F, +Z up from the camera towards the mirror, +X along +u, +Y along
 * +v, right-handed). R_c is fixed to the camera, hence to the robot; psi and Delta are the
 * pose of the calibration pattern and play no part in a view. A table depends on the
 * intrinsics only (u0, v0, k, alpha, aspect).
 *
 * **Azimuth and handedness.** Azimuth is atan2(Y, X) in R_c: 0 along +X (towards the right
 * of the source image), increasing counter-clockwise seen from above. A viewer standing at
 * F, head up, facing azimuth phi has on his right the azimuth phi - pi/2 (R_c is
 * right-handed: facing +X with +Z up, the right hand points to -Y). So a panorama that
 * reads like the world (text not mirrored) has its azimuth *decreasing* from left to
 * right; that is the default, and `flip` gives the mirror image.
 *
 * **Table entries.** One uint32_t per output pixel, row-major:
 *
 *     bits  0..15  U = round(u * 2^F)      u: source column, pixel centres at integers
 *     bits 16..31  V = round(v * 2^F)      v: source row
 *
 * F, the number of fractional bits, is catacal_lut_frac_bits() of the source size: the
 * largest that keeps U, V in 16 bits, capped at 6 (the bilinear weights must fit a signed
 * byte): 6 for sources up to 1024 px on their longer side, 5 up to 2048, 4 up to 4096.
 * Five fractional bits for a 4096 x 4096 source is impossible in 32 bits (2 x (12 + 5) =
 * 34), so the 2049..4096 range gets 4 bits. An entry is *valid* when 0 <= U <=
 * (width - 1) 2^F - 1 and 0 <= V <= (height - 1) 2^F - 1: its whole 2 x 2 bilinear
 * footprint lies inside the source, so a kernel never reads outside the frame. Any other
 * position (the ray misses the mirror, passes beyond the rim or inside the camera's own
 * reflection, or lands outside the source image) is stored as #CATACAL_LUT_OUTSIDE. Four
 * bytes per output pixel; OpenCV's CV_16SC2 + CV_16UC1 maps take six.
 *
 * Memory of a table: 4 x width x height bytes, caller-provided in the core (size it with
 * catacal_view_size()); the host reader allocates it.
 */
#ifndef CATACAL_LUT_H
#define CATACAL_LUT_H

#include <stddef.h>
#include <stdint.h>

#include "common.h"
#include "image.h"
#include "model.h"

#ifdef __cplusplus
extern "C" {
#endif

/** Largest width or height of a view (a table of the largest size takes 256 MiB). */
#define CATACAL_LUT_MAX_DIM 8192

/** Largest width or height of a source frame a table can address. */
#define CATACAL_LUT_MAX_SRC_DIM 4096

/** The entry of an output pixel that shows nothing (the fill colour). */
#define CATACAL_LUT_OUTSIDE 0xFFFFFFFFu

/** Kinds of view. Values are stored in table files: never change them. */
enum catacal_view_kind {
	CATACAL_VIEW_PANO = 1,        /**< cylindrical panorama: rows linear in tan(elevation) */
	CATACAL_VIEW_EQUIRECT = 2,    /**< equirectangular panorama: rows linear in elevation */
	CATACAL_VIEW_PERSPECTIVE = 3, /**< virtual pinhole camera */
	CATACAL_VIEW_GROUND = 4       /**< bird's-eye view of the floor */
};

/**
 * Cylindrical panorama: the image a viewer at F would see on a vertical cylinder around
 * him. Column x (centre) looks at azimuth
 * `azimuth_start - (x + 0.5) * azimuth_range / width` (flip: the columns in reverse
 * order); row y (centre) at the elevation e with
 * `tan e = tan(elev_max) - (y + 0.5) (tan(elev_max) - tan(elev_min)) / height`, so the top
 * edge is elev_max and straight lines that are vertical in the world stay vertical.
 */
struct catacal_view_pano {
	int width;            /**< px, 1 .. CATACAL_LUT_MAX_DIM; default 1440 (0.25 deg/px) */
	int height;           /**< px, 1 .. CATACAL_LUT_MAX_DIM, or 0: square pixels at the
	                           horizon (width (tan max - tan min) / range); default 0 */
	double azimuth_start; /**< azimuth of the left edge, rad; default pi (the centre
	                           column looks along +X) */
	double azimuth_range; /**< rad, (0, 2 pi]; default 2 pi */
	double elev_min;      /**< elevation of the bottom edge, rad, > -pi/2 + 1e-3; default
	                           -50 deg (the paper's mirror sees down to about -55) */
	double elev_max;      /**< elevation of the top edge, rad, > elev_min, < pi/2 - 1e-3;
	                           default +20 deg */
	int flip;             /**< 0: reads like the world; 1: the mirror image (azimuth
	                           increasing to the right); default 0 */
};

/**
 * Equirectangular panorama: same columns as the cylindrical one; row y (centre) at the
 * elevation `elev_max - (y + 0.5) (elev_max - elev_min) / height`.
 */
struct catacal_view_equirect {
	int width;            /**< px, 1 .. CATACAL_LUT_MAX_DIM; default 1440 */
	int height;           /**< px, or 0: square pixels (width (max - min) / range);
	                           default 0 */
	double azimuth_start; /**< azimuth of the left edge, rad; default pi */
	double azimuth_range; /**< rad, (0, 2 pi]; default 2 pi */
	double elev_min;      /**< bottom edge, rad, >= -pi/2; default -50 deg */
	double elev_max;      /**< top edge, rad, > elev_min, <= pi/2; default +20 deg */
	int flip;             /**< 0: reads like the world; 1: mirror image; default 0 */
};

/**
 * Virtual pinhole camera at F. Its optical axis has azimuth `yaw` and elevation `pitch`;
 * its right axis is horizontal before the roll, (sin yaw, -cos yaw, 0); `roll` turns the
 * camera about its optical axis by the right-hand rule (positive: the right side of the
 * camera goes down, so the scene turns counter-clockwise in the view). Focal length
 * f = (width / 2) / tan(hfov / 2) px, principal point at the image centre
 * ((width - 1) / 2, (height - 1) / 2), square pixels, x right, y down.
 */
struct catacal_view_perspective {
	int width;   /**< px, 1 .. CATACAL_LUT_MAX_DIM; default 640 */
	int height;  /**< px, 1 .. CATACAL_LUT_MAX_DIM; default 480 */
	double yaw;  /**< azimuth of the optical axis in R_c, rad, finite; default 0 (+X) */
	double pitch; /**< elevation of the optical axis, rad, [-pi/2, pi/2]; default 0 */
	double roll; /**< rotation about the optical axis, rad, finite; default 0 */
	double hfov; /**< horizontal field of view, rad, [1 deg, 170 deg]; default 90 deg */
};

/**
 * Bird's-eye view of a horizontal floor at `camera_height_mm` below F, seen from above
 * like a map: the square of side `extent_mm` centred under F, `mm_per_px` per pixel, the
 * map's up direction at azimuth `heading` (its right at heading - pi/2). Lengths on the
 * floor are preserved: two floor points d mm apart are d / mm_per_px px apart.
 * Size: n x n pixels with n = round(extent_mm / mm_per_px).
 */
struct catacal_view_ground {
	double camera_height_mm; /**< height of F above the floor, mm, > 0; default 300 */
	double extent_mm;        /**< side of the square shown, mm, > 0; default 2000 */
	double mm_per_px;        /**< mm, > 0; default 5 (400 x 400 px) */
	double heading;          /**< azimuth of the map's up direction, rad; default 0 (+X) */
};

/** A view of any kind (a tagged union; the member named by kind is the valid one). */
struct catacal_view {
	enum catacal_view_kind kind;
	union {
		struct catacal_view_pano pano;
		struct catacal_view_equirect equirect;
		struct catacal_view_perspective perspective;
		struct catacal_view_ground ground;
	} u;
};

/** Fill a view with the defaults listed in its struct. */
CATACAL_API void catacal_view_pano_default(struct catacal_view_pano *v);
CATACAL_API void catacal_view_equirect_default(struct catacal_view_equirect *v);
CATACAL_API void catacal_view_perspective_default(struct catacal_view_perspective *v);
CATACAL_API void catacal_view_ground_default(struct catacal_view_ground *v);

/**
 * Validate a view against the ranges listed in its struct (and the size it resolves to).
 * @return CATACAL_OK, CATACAL_E_INVAL (NULL) or CATACAL_E_LUT_VIEW.
 */
CATACAL_API int catacal_view_pano_check(const struct catacal_view_pano *v);
CATACAL_API int catacal_view_equirect_check(const struct catacal_view_equirect *v);
CATACAL_API int catacal_view_perspective_check(const struct catacal_view_perspective *v);
CATACAL_API int catacal_view_ground_check(const struct catacal_view_ground *v);

/** Validate any view (dispatches on kind; an unknown kind is CATACAL_E_LUT_VIEW). */
CATACAL_API int catacal_view_check(const struct catacal_view *v);

/** Short name of a kind ("pano", "equirect", "perspective", "ground"), or "unknown". */
CATACAL_API const char *catacal_view_kind_name(enum catacal_view_kind kind);

/**
 * Output size of a view, automatic heights resolved.
 * @return CATACAL_OK or a catacal_view_check() code (sizes set to 0).
 */
CATACAL_API int catacal_view_size(const struct catacal_view *v, int *width, int *height);

/**
 * The exact geometry of a view: the direction in R_c seen at output position (x, y)
 * (pixel centres at integers; any real position is accepted). For the ground view it is
 * the floor point itself, (X, Y, -camera_height_mm) in mm; for the others a unit vector.
 * @return CATACAL_OK or a catacal_view_check() code (ray zeroed).
 */
CATACAL_API int catacal_view_ray(const struct catacal_view *v, double x, double y,
                                 double ray[3]);

/** Where the source region of a table ends, besides the image borders. */
struct catacal_lut_source {
	int width;             /**< source frame width, px, 2 .. CATACAL_LUT_MAX_SRC_DIM */
	int height;            /**< source frame height, px, 2 .. CATACAL_LUT_MAX_SRC_DIM */
	double rim_radius_px;  /**< image radius of the mirror rim about (u0, v0) (v scaled by
	                            1 / aspect); farther pixels are outside; <= 0: no rim, the
	                            asymptote bounds the mirror; default 0 */
	double disc_radius_px; /**< radius of the camera's own reflection; nearer pixels are
	                            outside; 0: none; default 0 */
};

/** width x height, no rim, no disc. */
CATACAL_API void catacal_lut_source_default(struct catacal_lut_source *s, int width,
                                            int height);

/** @return CATACAL_OK, CATACAL_E_INVAL (NULL), CATACAL_E_LUT_SIZE or CATACAL_E_LUT_VIEW. */
CATACAL_API int catacal_lut_source_check(const struct catacal_lut_source *s);

/**
 * Fractional bits F of the entries for a source of this size (see the file comment): 6,
 * 5 or 4, or 0 if the size is outside 2 .. CATACAL_LUT_MAX_SRC_DIM.
 */
CATACAL_API int catacal_lut_frac_bits(int src_width, int src_height);

/**
 * A table: what it maps and its entries. A transparent, caller-owned value; the builders
 * fill every field, the host reader allocates `entries`.
 */
struct catacal_lut {
	int width;                        /**< output width, px */
	int height;                       /**< output height, px */
	int frac_bits;                    /**< F, catacal_lut_frac_bits(source size) */
	struct catacal_lut_source source; /**< the frames it applies to */
	struct catacal_view view;         /**< what it shows (automatic heights resolved) */
	uint64_t model_hash;              /**< catacal_lut_model_hash() of its model */
	uint32_t *entries;                /**< width * height entries, row-major */
};

/**
 * 64-bit FNV-1a hash of the intrinsics a table depends on (u0, v0, k, alpha, aspect, as
 * IEEE-754 bit patterns; then the lens's k1, k2, p1, p2 when the model has a lens, so
 * lens-free hashes are unchanged). Tables record it; the reader compares it with a model
 * on demand.
 */
CATACAL_API uint64_t catacal_lut_model_hash(const struct catacal_model *m);

/** Why an output position shows nothing (catacal_lut_map()). */
enum catacal_lut_where {
	CATACAL_LUT_INSIDE = 0, /**< valid: the bilinear footprint is inside the source */
	CATACAL_LUT_MISS = 1,   /**< the ray has no mirror point (at or above the asymptote) */
	CATACAL_LUT_RIM = 2,    /**< beyond the rim radius */
	CATACAL_LUT_DISC = 3,   /**< inside the camera's reflection */
	CATACAL_LUT_BORDER = 4  /**< outside the source image (or its last row / column) */
};

/**
 * The exact double-precision mapping a table approximates: the source pixel seen at
 * output position (x, y) of @p view (catacal_view_ray() then catacal_model_project_mirror())
 * and whether a table entry there is valid. Used by the builders' tests and benchmarks;
 * the builders compute the same numbers faster.
 * @param[out] px    source (u, v), or (0, 0) when the ray misses the mirror.
 * @param[out] where one of enum catacal_lut_where (may be NULL).
 * @return CATACAL_OK, a model code, or a catacal_view_check() / catacal_lut_source_check()
 *         code.
 */
CATACAL_API int catacal_lut_map(const struct catacal_model *m,
                                const struct catacal_lut_source *src,
                                const struct catacal_view *view, double x, double y,
                                double px[2], int *where);

/**
 * Build a table for a view (core, no allocation).
 * @param entries       caller-provided, at least 4 x width x height bytes (catacal_view_size()).
 * @param entries_bytes size of @p entries in bytes.
 * @param[out] lut      every field set; lut->entries = @p entries.
 * @return CATACAL_OK, CATACAL_E_INVAL, a model code, CATACAL_E_LUT_VIEW, CATACAL_E_LUT_SIZE
 *         or CATACAL_E_BUFFER (@p entries too small). Cost: one projection per pixel for the
 *         perspective and ground views; the panoramas are separable (one radius per row,
 *         one sine and cosine per column, then two multiply-adds per pixel).
 */
CATACAL_API int catacal_lut_build(const struct catacal_model *m,
                                  const struct catacal_lut_source *src,
                                  const struct catacal_view *view, uint32_t *entries,
                                  size_t entries_bytes, struct catacal_lut *lut);

/** The builder of each view: catacal_lut_build() with the view wrapped. */
CATACAL_API int catacal_lut_build_pano(const struct catacal_model *m,
                                       const struct catacal_lut_source *src,
                                       const struct catacal_view_pano *view,
                                       uint32_t *entries, size_t entries_bytes,
                                       struct catacal_lut *lut);
CATACAL_API int catacal_lut_build_equirect(const struct catacal_model *m,
                                           const struct catacal_lut_source *src,
                                           const struct catacal_view_equirect *view,
                                           uint32_t *entries, size_t entries_bytes,
                                           struct catacal_lut *lut);
CATACAL_API int catacal_lut_build_perspective(const struct catacal_model *m,
                                              const struct catacal_lut_source *src,
                                              const struct catacal_view_perspective *view,
                                              uint32_t *entries, size_t entries_bytes,
                                              struct catacal_lut *lut);
CATACAL_API int catacal_lut_build_ground(const struct catacal_model *m,
                                         const struct catacal_lut_source *src,
                                         const struct catacal_view_ground *view,
                                         uint32_t *entries, size_t entries_bytes,
                                         struct catacal_lut *lut);

/**
 * Decode one entry of @p lut into source coordinates (u, v) = (U, V) / 2^F.
 * @return 1 for a valid entry, 0 for CATACAL_LUT_OUTSIDE or an invalid one (px zeroed).
 */
CATACAL_API int catacal_lut_decode(const struct catacal_lut *lut, uint32_t entry, double px[2]);

/**
 * Validate a table: sizes, F, view, and every entry (valid or CATACAL_LUT_OUTSIDE). The
 * remap kernels rely on it and do not test entries one by one; the builders and the host
 * reader guarantee it.
 * @param[out] bad_index index of the first bad entry (may be NULL).
 * @return CATACAL_OK, CATACAL_E_INVAL, CATACAL_E_LUT_SIZE, CATACAL_E_LUT_VIEW or
 *         CATACAL_E_LUT_ENTRY.
 */
CATACAL_API int catacal_lut_check(const struct catacal_lut *lut, size_t *bad_index);

/* ---- remap --------------------------------------------------------------------------- */

/** Interpolation. */
enum catacal_interp {
	CATACAL_INTERP_NEAREST = 0,  /**< the source pixel nearest to (u, v) */
	CATACAL_INTERP_BILINEAR = 1  /**< 2 x 2 weighted by the F-bit fractions, rounded */
};

/**
 * Kernel variants. All give identical bytes; they differ in speed only.
 */
enum catacal_simd {
	CATACAL_SIMD_AUTO = 0, /**< the best variant this build and this CPU run (AVX2 where
	                            the CPU and OS have it, else SSE2 on x86-64; NEON on
	                            AArch64; else C), asked of the CPU on every call that
	                            passes it (CPUID: about 1.4 us in a virtual machine);
	                            catacal_remap_options_default() asks once instead */
	CATACAL_SIMD_NONE = 1, /**< portable C (the reference) */
	CATACAL_SIMD_SSE2 = 2, /**< x86 SSE2 */
	CATACAL_SIMD_AVX2 = 3, /**< x86 AVX2; only where the CPU has it: see
	                            catacal_simd_detect() */
	CATACAL_SIMD_NEON = 4  /**< ARM AdvSIMD (AArch64) */
};

/** "auto", "c", "sse2", "avx2", "neon", or "unknown". */
CATACAL_API const char *catacal_simd_name(enum catacal_simd s);

/** 1 if this build contains the variant (AUTO and NONE always), else 0. */
CATACAL_API int catacal_simd_compiled(enum catacal_simd s);

/** How to remap. */
struct catacal_remap_options {
	enum catacal_interp interp; /**< default CATACAL_INTERP_BILINEAR */
	enum catacal_simd simd;     /**< kernel variant; default: the best this CPU runs,
	                                 resolved once by catacal_remap_options_default()
	                                 (what CATACAL_SIMD_AUTO means, without asking the
	                                 CPU per call); a variant not compiled in is
	                                 CATACAL_E_UNSUPPORTED; a variant set by hand: the
	                                 caller vouches that the CPU runs it */
	uint8_t fill[3];            /**< colour of outside pixels: gray output uses fill[0],
	                                 RGB output all three (RGBX: and 0), YUYV output
	                                 the three in BT.601 (see catacal_remap());
	                                 default 0, 0, 0 */
};

/**
 * Fill @p o with the defaults listed in the struct (asks the CPU which kernel variant it
 * runs: build the options once, not per frame). Thread-safe: no state is kept.
 */
CATACAL_API void catacal_remap_options_default(struct catacal_remap_options *o);

/** @return CATACAL_OK, CATACAL_E_INVAL or CATACAL_E_UNSUPPORTED (variant not compiled in). */
CATACAL_API int catacal_remap_options_check(const struct catacal_remap_options *o);

/**
 * Apply a table to a frame (core, no allocation). Supported formats, source -> output:
 * GREY8 -> GREY8, RGB24 -> RGB24, RGBX32 -> RGBX32 (the fourth byte interpolated like a
 * channel; an outside pixel is fill[0..2] and 0), YUYV -> GREY8 (its Y samples, no
 * conversion), YUYV -> RGB24 (each pixel takes the U, V of its pair; Y, U and V are
 * interpolated, then converted with BT.601 limited-range integer coefficients) and YUYV ->
 * YUYV (each pixel's Y as YUYV -> GREY8; an output pair's U, V interpolated as YUYV ->
 * RGB24 does at its first pixel, or at its second where the first is outside; outside
 * samples take the fill colour converted to BT.601 limited range,
 * Y = (66 R + 129 G + 25 B + 4224) >> 8, U = (112 B - 38 R - 74 G + 32896) >> 8,
 * V = (112 R - 94 G - 18 B + 32896) >> 8).
 *
 * Bilinear, for each channel with fractions fx, fy (0 .. 2^F - 1) and S = 2^F:
 * `((p00 (S - fx) + p01 fx) (S - fy) + (p10 (S - fx) + p11 fx) fy + S^2 / 2) >> 2F`,
 * exactly, in every variant. Nearest: the pixel at ((U + S/2) >> F, (V + S/2) >> F).
 *
 * @param lut a table passing catacal_lut_check().
 * @param src frame of lut->source.width x height (any stride).
 * @param dst lut->width x lut->height in the output format (any stride, must not overlap
 *            src).
 * @param o   options, or NULL for the defaults (which then ask the CPU on every call, a
 *            few microseconds in a virtual machine: a frame loop passes options built once
 *            with catacal_remap_options_default()).
 * @return CATACAL_OK, CATACAL_E_INVAL, CATACAL_E_IMAGE, CATACAL_E_LUT_MISMATCH (a size
 *         differs from the table's), CATACAL_E_UNSUPPORTED (format pair or variant).
 */
CATACAL_API int catacal_remap(const struct catacal_lut *lut, const struct catacal_image *src,
                              struct catacal_image *dst,
                              const struct catacal_remap_options *o);

/**
 * catacal_remap() for output rows [row_begin, row_end) only, the others untouched: for
 * splitting one frame across threads or DMA slices.
 * @return as catacal_remap(), or CATACAL_E_INVAL for a range outside 0 .. lut->height.
 */
CATACAL_API int catacal_remap_rows(const struct catacal_lut *lut,
                                   const struct catacal_image *src, struct catacal_image *dst,
                                   int row_begin, int row_end,
                                   const struct catacal_remap_options *o);

/* ---- host layer ---------------------------------------------------------------------- */

/**
 * The fastest variant this CPU runs (host: asks the CPU once per call): AVX2 where
 * available, else what CATACAL_SIMD_AUTO means.
 */
CATACAL_API enum catacal_simd catacal_simd_detect(void);

/** Most threads a remap pool runs (catacal_remap_pool_open()). */
#define CATACAL_REMAP_POOL_MAX_THREADS 64

/** A set of persistent worker threads that remap the rows of a frame in slices (host). */
struct catacal_remap_pool;

/**
 * Start a remap pool of @p threads threads: the caller's thread plus threads - 1 workers
 * that wait, asleep, for frames. Threads are created here only, never per frame.
 * @param[out] pool the pool, or NULL on failure; close it with catacal_remap_pool_close().
 * @param threads   1 .. CATACAL_REMAP_POOL_MAX_THREADS; 1 (no worker) is a plain remap;
 *                  more than the CPU's cores only adds wake-ups.
 * @return CATACAL_OK, CATACAL_E_INVAL (NULL, threads out of range) or CATACAL_E_NOMEM
 *         (memory, or the system refused a thread).
 */
CATACAL_API int catacal_remap_pool_open(struct catacal_remap_pool **pool, int threads);

/** Stop and join the workers, free the pool. NULL is accepted. */
CATACAL_API void catacal_remap_pool_close(struct catacal_remap_pool *pool);

/** Threads of a pool (including the caller's), 0 for NULL. */
CATACAL_API int catacal_remap_pool_threads(const struct catacal_remap_pool *pool);

/**
 * catacal_remap() split over the pool: the output rows are cut into catacal_remap_pool_threads()
 * slices of equal height, the caller's thread remaps the first and waits for the others.
 * The bytes are those of catacal_remap() whatever the number of threads. One thread at a
 * time drives a pool. Options as catacal_remap() (NULL: the defaults; CATACAL_SIMD_AUTO is
 * resolved once, when the pool was opened).
 * @return as catacal_remap(); refused inputs are refused before any worker wakes.
 */
CATACAL_API int catacal_remap_pool_run(struct catacal_remap_pool *pool,
                                       const struct catacal_lut *lut,
                                       const struct catacal_image *src,
                                       struct catacal_image *dst,
                                       const struct catacal_remap_options *o);

/** Current version of the table file format. */
#define CATACAL_LUT_FILE_VERSION 1

/**
 * Build a table with its entries malloc'd (host).
 * @return as catacal_lut_build(), or CATACAL_E_NOMEM. Free with catacal_lut_free().
 */
CATACAL_API int catacal_lut_make(const struct catacal_model *m,
                                 const struct catacal_lut_source *src,
                                 const struct catacal_view *view, struct catacal_lut *lut);

/** Free the entries of a table made by catacal_lut_make() or catacal_lut_read(). */
CATACAL_API void catacal_lut_free(struct catacal_lut *lut);

/**
 * Write a table file atomically (temp file, fsync, rename). Layout, little-endian:
 *
 *     offset size
 *       0     8   magic "CATACLUT"
 *       8     4   format version (1)
 *      12     4   header size in bytes (128)
 *      16     4   source width, px         20  4  source height, px
 *      24     4   output width, px         28  4  output height, px
 *      32     4   fractional bits F        36  4  view kind (enum catacal_view_kind)
 *      40     8   catacal_lut_model_hash() of the model
 *      48     8   rim radius, px (IEEE-754 double)
 *      56     8   disc radius, px (double)
 *      64    64   8 view parameters (doubles), by kind, unused ones 0:
 *                 pano, equirect: azimuth_start, azimuth_range, elev_min, elev_max, flip
 *                 perspective:    yaw, pitch, roll, hfov
 *                 ground:         camera_height_mm, extent_mm, mm_per_px, heading
 *     128   4 n   the entries, row-major (n = width x height)
 *     ...     4   CRC-32 (IEEE 802.3, as zlib) of every byte before it
 *
 * @return CATACAL_OK, CATACAL_E_INVAL, a catacal_lut_check() code, CATACAL_E_NOMEM or
 *         CATACAL_E_IO.
 */
CATACAL_API int catacal_lut_write(const char *path, const struct catacal_lut *lut,
                                  struct catacal_diag *diag);

/**
 * Read and validate a table file (host): magic, version, header size, sizes and F before
 * anything is allocated, the file length against them, the CRC, the view parameters
 * against their checks and the stored size, every entry (catacal_lut_check()), and, if
 * @p expect is not NULL, the model hash against @p expect.
 * @param expect the calibration the table must come from, or NULL to skip that check.
 * @return CATACAL_OK, CATACAL_E_NOENT, CATACAL_E_IO, CATACAL_E_CORRUPT (magic, CRC, header
 *         size, trailing bytes), CATACAL_E_VERSION, CATACAL_E_TRUNCATED, CATACAL_E_LUT_SIZE,
 *         CATACAL_E_LUT_VIEW, CATACAL_E_LUT_ENTRY, CATACAL_E_LUT_MISMATCH or
 *         CATACAL_E_NOMEM, with @p diag naming the file and what is wrong; on failure
 *         @p lut is empty. Free with catacal_lut_free().
 */
CATACAL_API int catacal_lut_read(const char *path, const struct catacal_model *expect,
                                 struct catacal_lut *lut, struct catacal_diag *diag);

/**
 * Build the table of @p view for calibration @p m and frames @p src, and write it to
 * @p path atomically, in one call (host): catacal_model_check(),
 * catacal_lut_source_check() and catacal_view_check() first, with messages that say what
 * is out of range, then catacal_lut_make() and catacal_lut_write().
 * @param[out] out  the table built (free with catacal_lut_free()), or NULL: freed here.
 *                  Empty on failure.
 * @return CATACAL_OK; CATACAL_E_INVAL; a model code; CATACAL_E_LUT_SIZE or CATACAL_E_INVAL
 *         for the source; CATACAL_E_LUT_VIEW; CATACAL_E_NOMEM; catacal_lut_write()'s
 *         codes (CATACAL_E_IO), with @p diag naming @p path and what failed. On failure
 *         the file at @p path is as it was.
 */
CATACAL_API int catacal_lut_make_file(const char *path, const struct catacal_model *m,
                                      const struct catacal_lut_source *src,
                                      const struct catacal_view *view,
                                      struct catacal_lut *out, struct catacal_diag *diag);

/* ---- the view options as text (host): catacal-lut's --NAME VALUE, catacal-robotd's
 * view.LABEL.NAME = VALUE. Angles in degrees, lengths in mm, sizes in pixels (the view
 * structs above hold radians). ------------------------------------------------------------ */

/** The view options' ids, in the order catacal_view_option_name() lists them. Ids are
 *  stable; later versions may append options (CATACAL_VIEW_OPT_COUNT grows). */
enum catacal_view_opt {
	CATACAL_VIEW_OPT_RIM = 0,    /**< source: mirror rim radius, px */
	CATACAL_VIEW_OPT_DISC,       /**< source: camera reflection radius, px */
	CATACAL_VIEW_OPT_WIDTH,      /**< pano, equirect, perspective, px */
	CATACAL_VIEW_OPT_HEIGHT,     /**< pano, equirect (0: square pixels), perspective, px */
	CATACAL_VIEW_OPT_AZ_START,   /**< pano, equirect: azimuth of the left edge, deg */
	CATACAL_VIEW_OPT_AZ_RANGE,   /**< pano, equirect, deg */
	CATACAL_VIEW_OPT_ELEV_MIN,   /**< pano, equirect: bottom edge, deg */
	CATACAL_VIEW_OPT_ELEV_MAX,   /**< pano, equirect: top edge, deg */
	CATACAL_VIEW_OPT_FLIP,       /**< pano, equirect: mirror image (a switch) */
	CATACAL_VIEW_OPT_YAW,        /**< perspective, deg */
	CATACAL_VIEW_OPT_PITCH,      /**< perspective, deg */
	CATACAL_VIEW_OPT_ROLL,       /**< perspective, deg */
	CATACAL_VIEW_OPT_FOV,        /**< perspective: horizontal field of view, deg */
	CATACAL_VIEW_OPT_CAM_HEIGHT, /**< ground: height of the focus above the floor, mm */
	CATACAL_VIEW_OPT_EXTENT,     /**< ground: side of the square shown, mm */
	CATACAL_VIEW_OPT_MMPP,       /**< ground: mm per pixel */
	CATACAL_VIEW_OPT_HEADING,    /**< ground: azimuth of the map's up direction, deg */
	CATACAL_VIEW_OPT_COUNT
};

/**
 * Start a view of kind @p name ("pano", "equirect", "perspective", "ground") with that
 * kind's defaults (host).
 * @return CATACAL_OK, or CATACAL_E_INVAL for an unknown name.
 */
CATACAL_API int catacal_view_kind_parse(const char *name, struct catacal_view *v);

/** The id of the view option called @p name ("elev-min"), or CATACAL_E_KEY (host). */
CATACAL_API int catacal_view_option_find(const char *name);

/**
 * The name of view option @p id (host), or NULL beyond the last; @p is_switch (or NULL)
 * gets 1 for a switch (given without a value on a command line), @p kinds (or NULL) the
 * views it applies to, bit (1 << enum catacal_view_kind).
 */
CATACAL_API const char *catacal_view_option_name(int id, int *is_switch, unsigned *kinds);

/**
 * Set option @p id of view @p v (whose kind is set) or of its source @p src from the text
 * @p value (host); NULL for a switch given without a value: on. Switches take yes/no,
 * on/off, true/false, 1/0. The message in @p diag (or NULL) does not name the option, for
 * the caller to prefix with where it came from ("does not apply to a ground view",
 * "'abc' is not a finite number").
 * @return CATACAL_OK; CATACAL_E_KEY (no such option, or not for this kind of view),
 *         CATACAL_E_PARSE (not a number, a switch without yes/no, no value),
 *         CATACAL_E_RANGE (a size outside 1 .. CATACAL_LUT_MAX_DIM) or CATACAL_E_INVAL.
 */
CATACAL_API int catacal_view_option_set(struct catacal_view *v, struct catacal_lut_source *src,
                                        int id, const char *value, struct catacal_diag *diag);

/** What catacal_view_check() wants, for messages: "sizes 1 .. 8192 px, ..." (host). */
CATACAL_API const char *catacal_view_option_ranges(void);

#ifdef __cplusplus
}
#endif

#endif /* CATACAL_LUT_H */
