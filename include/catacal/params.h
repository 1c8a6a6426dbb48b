/**
 * @file catacal/params.h
 * @brief The calibration result file `*.params` (host).
 *
 * Thread safety: reentrant (no global state).
 *
 * A versioned `key = value` text, one value per line, `#` comments:
 *
 *     catacal_params = 1          (format version, must come first)
 *     image_width = 640
 *     image_height = 480
 *     u0_px = 319.68
 *     v0_px = 235.86
 *     k = 3.92
 *     alpha_px = 391.44
 *     dx_mm = 0.6
 *     dy_mm = -0.4
 *     dz_mm = -3.7
 *     psi_rad = 0.3
 *     aspect = 1                  (optional, default 1)
 *     sd_u0_px = 0.002 ...        (optional: all eight sd_* keys or none)
 *     residual_mean_px = ...      (optional: all four residual_* keys or none)
 *     residual_rms_px = ...
 *     residual_max_px = ...
 *     residual_points = 85
 *     tilt_x_rad = ...            (optional, default 0: the pattern's tilts, catacal/model.h)
 *     tilt_y_rad = ...
 *     sd_aspect = ...             (optional: written when the aspect was fitted)
 *     sd_tilt_x_rad = ...         (optional: written when the tilts were fitted)
 *     sd_tilt_y_rad = ...
 *
 * A quasi-central calibration (catacal/quasi.h, a tilted mirror or an offset pinhole that
 * the model-selection test kept) adds, all five or none:
 *
 *     quasi_mirror_c_mm = 30      (the focal distance c the fit used, mm)
 *     quasi_tilt_x_rad = ...      (the mirror's tilt about F, catacal_quasi.tilt)
 *     quasi_tilt_y_rad = ...
 *     quasi_pinhole_x_mm = ...    (the lateral pinhole offset, catacal_quasi.pinhole)
 *     quasi_pinhole_y_mm = ...
 *
 * and, optional (>= 0), sd_quasi_tilt_x_rad, sd_quasi_tilt_y_rad, sd_quasi_pinhole_x_mm,
 * sd_quasi_pinhole_y_mm, quasi_f_stat, quasi_p_value (the F-test that chose the model),
 * quasi_svp_rms_px, quasi_rms_px (the residuals of the two fits). The keys u0_px .. psi_rad
 * are then the extended model's single-viewpoint part (catacal_quasi.m), not a
 * single-viewpoint calibration: catacal_params_read() refuses such a file
 * (CATACAL_E_PARAMS_QUASI) rather than let a single-viewpoint user take them for one;
 * catacal_params_read_quasi() reads both kinds. Files without the keys (every file written
 * before) read as before.
 *
 * The writer adds comments with psi in degrees and with xi and gamma; readers ignore
 * comments. Numbers are written with 17 significant digits so a round trip is exact.
 */
#ifndef CATACAL_PARAMS_H
#define CATACAL_PARAMS_H

#include <stdbool.h>

#include "model.h"

#ifdef __cplusplus
extern "C" {
#endif

/** Current version of the `*.params` format. */
#define CATACAL_PARAMS_FILE_VERSION 1

/** A calibration: the model, the image it applies to, and optionally its uncertainty. */
struct catacal_params {
	struct catacal_model model; /**< the camera */
	int width;                  /**< image width the model was calibrated on, px */
	int height;                 /**< image height, px */
	bool has_sd;                /**< sd[] is valid */
	double sd[CATACAL_NPARAMS]; /**< standard deviations, enum catacal_param order */
	bool has_residuals;         /**< the residual_* fields are valid */
	double residual_mean_px;    /**< mean reprojection error, px */
	double residual_rms_px;     /**< RMS reprojection error, px */
	double residual_max_px;     /**< largest reprojection error, px */
	int residual_points;        /**< number of points the residuals are over */
	double sd_aspect;           /**< sd of model.aspect when the fit estimated it
	                                 (catacal_solve_options.fit_aspect), else 0 */
	double sd_tilt[2];          /**< sd of model.tilt_x, tilt_y (rad) when fitted, else 0 */
};

/** The quasi-central part of a calibration file (see the file comment), zero if none. */
struct catacal_params_quasi {
	int has_quasi;        /**< 1: the file holds a quasi-central model */
	double c_mm;          /**< focal distance c, mm (catacal_quasi.c_mm) */
	double tilt[2];       /**< mirror tilt, rad (catacal_quasi.tilt) */
	double pinhole[2];    /**< lateral pinhole offset, mm (catacal_quasi.pinhole) */
	double sd_tilt[2];    /**< their Cramér-Rao sd, 0 if not known */
	double sd_pinhole[2];
	double f_stat;        /**< the F statistic of the extension (0: not known) */
	double p_value;       /**< its p-value */
	double svp_rms_px;    /**< residual RMS per coordinate of the single-viewpoint fit, px */
	double rms_px;        /**< and of the extended fit, px */
};

/** Zero everything; model = catacal_model_default(); size 320x240 (the paper's). */
CATACAL_API void catacal_params_init(struct catacal_params *p);

/**
 * Validate: model check, 1 <= width, height <= CATACAL_IMAGE_MAX_DIM, finite
 * non-negative sd and residuals when present.
 * @return CATACAL_OK, a model code or CATACAL_E_RANGE.
 */
CATACAL_API int catacal_params_check(const struct catacal_params *p);

/** Parse the text of a `*.params` file; @p name is used in diagnostics. */
CATACAL_API int catacal_params_parse(const char *text, const char *name,
                                     struct catacal_params *p, struct catacal_diag *diag);

/** Read and parse a `*.params` file. */
CATACAL_API int catacal_params_read(const char *path, struct catacal_params *p,
                                    struct catacal_diag *diag);

/** Write a `*.params` file atomically (refuses parameters that do not pass the check). */
CATACAL_API int catacal_params_write(const char *path, const struct catacal_params *p,
                                     struct catacal_diag *diag);

struct catacal_quasi;

/**
 * catacal_params_parse() that also reads the quasi-central keys into @p x (zeroed, with
 * has_quasi 0, for a single-viewpoint file).
 * @return catacal_params_parse()'s codes (never CATACAL_E_PARAMS_QUASI), CATACAL_E_INVAL
 *         (NULL @p x), CATACAL_E_KEY (some of the five quasi keys missing), or a code of
 *         catacal_quasi_check() for the model they give.
 */
CATACAL_API int catacal_params_parse_quasi(const char *text, const char *name,
                                           struct catacal_params *p,
                                           struct catacal_params_quasi *x,
                                           struct catacal_diag *diag);

/** Read and parse a `*.params` file of either kind (catacal_params_parse_quasi()). */
CATACAL_API int catacal_params_read_quasi(const char *path, struct catacal_params *p,
                                          struct catacal_params_quasi *x,
                                          struct catacal_diag *diag);

/**
 * catacal_params_write() plus, when @p x has_quasi, the quasi-central section (refused
 * with a catacal_quasi_check() code or CATACAL_E_RANGE when the model or a figure is
 * invalid). @p x NULL or without has_quasi writes catacal_params_write()'s bytes.
 */
CATACAL_API int catacal_params_write_quasi(const char *path, const struct catacal_params *p,
                                           const struct catacal_params_quasi *x,
                                           struct catacal_diag *diag);

/**
 * The camera of a calibration file: @p p's model with @p x's extension (or none: @p x
 * NULL or without has_quasi, c = 1 mm, aligned). Pure, no check.
 */
CATACAL_API void catacal_params_quasi_model(const struct catacal_params *p,
                                            const struct catacal_params_quasi *x,
                                            struct catacal_quasi *q);

#ifdef __cplusplus
}
#endif

#endif /* CATACAL_PARAMS_H */
