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

#ifdef __cplusplus
}
#endif

#endif /* CATACAL_PARAMS_H */
