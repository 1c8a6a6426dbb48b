/**
 * @file catacal/export.h
 * @brief Calibrations for other software (host): OpenCV cv::omnidir and Kalibr "omni".
 *
 * Thread safety: reentrant (no global state); distinct exports may run in distinct threads.
 *
 * Both use the unified (Geyer / Mei) sphere model, which is exactly equivalent to
 * catacal's hyperbolic model (DESIGN.md 3): xi = sqrt(k (k - 2)) / (k - 1),
 * gamma = alpha / (k - 1), no distortion unless the model has a camera lens.
 *
 * The camera lens (catacal_model.lens, radtan on catacal's normalised coordinates x):
 * Mei's normalised coordinates are (k - 1) times catacal's (u - u0 = alpha x_d =
 * gamma x_m,d), so the same lens has, exactly, D = (k1 / (k - 1)^2, k2 / (k - 1)^4,
 * p1 / (k - 1), p2 / (k - 1)) in cv::omnidir and Kalibr's omni-radtan.
 *
 * Positive focal lengths. A catadioptric image is a mirror image of the scene: with
 * Mei's z axis from the mirror focus towards the camera (z_mei = -Z) and x, y along +u,
 * +v, Mei's frame is (X, Y, -Z) of catacal's mirror frame R_c, a reflection. Every
 * checkerboard calibration of a mirror camera (cv::omnidir::calibrate, OCamCalib,
 * Kalibr) absorbs that reflection into its board frames and reports fx, fy > 0; catacal
 * does the same with its one pattern: the exported pose is that of the **mirrored
 * pattern**, whose object points are S P_w = (X_w, -Y_w, Z_w) (vertical line j at azimuth
 * -j 2 pi / N_v). Then
 *
 *     K = [gamma, 0, u0; 0, aspect gamma, v0; 0, 0, 1],  D (0 without a lens),  xi
 *     P_mei = R (S P_w) + t,  R = diag(1, 1, -1) Rz(-psi) S,  t = -R S Delta
 *
 * and cv::omnidir::projectPoints(mirrored pattern points, rvec, tvec, K, xi, D) gives
 * catacal's projections (a Check test does it with Python's cv2 to 1e-6 px). R is a proper
 * rotation by pi about the horizontal axis at azimuth -psi / 2, Rodrigues vector
 * rvec = pi (cos(psi / 2), -sin(psi / 2), 0). Translations are in mm. For unwarping only
 * K, D and xi matter: the ray of pixel (u, v) in Mei's frame is (x, y, z) =
 * (X, Y, -Z) of catacal's ray, i.e. the same directions with "up" along -z_mei.
 */
#ifndef CATACAL_EXPORT_H
#define CATACAL_EXPORT_H

#include "model.h"
#include "params.h"

#ifdef __cplusplus
extern "C" {
#endif

/** The unified-model view of a calibration (see the file comment). */
struct catacal_unified {
	double xi;       /**< mirror parameter, (0, 1) */
	double gamma;    /**< generalised focal length alpha / (k - 1), px */
	double k[9];     /**< camera matrix, row-major: fx = gamma, fy = aspect gamma (> 0) */
	double r[9];     /**< rotation from the mirrored pattern frame (S P_w) to Mei's, row-major */
	double rvec[3];  /**< its Rodrigues vector, rad */
	double tvec[3];  /**< translation, mm */
};

/**
 * Compute the unified-model view of @p m.
 * @return CATACAL_OK or a model code.
 */
CATACAL_API int catacal_export_unified(const struct catacal_model *m, struct catacal_unified *u);

/**
 * Write an OpenCV FileStorage YAML (`%YAML:1.0`) for cv::omnidir, atomically:
 * image_width, image_height, camera_matrix (3x3), distortion_coefficients (1x4, the lens's D above; zeros without a lens),
 * xi (1x1, as cv::omnidir::calibrate() returns it), and the pattern pose rvec, tvec
 * (3x1, rad and mm), all as `!!opencv-matrix` of doubles with 17 significant digits.
 * @return CATACAL_OK, a params code, CATACAL_E_NOMEM or CATACAL_E_IO.
 */
CATACAL_API int catacal_export_opencv(const char *path, const struct catacal_params *p,
                                      struct catacal_diag *diag);

/**
 * Write a Kalibr camchain YAML with one camera `cam0`, atomically: camera_model: omni,
 * intrinsics [xi, fu, fv, pu, pv] (fu = gamma, fv = aspect gamma, both > 0),
 * distortion_model: radtan with the lens's D above (zeros without a lens), resolution [width, height], and
 * rostopic (@p rostopic, or "/cam0/image_raw" if NULL).
 * @return CATACAL_OK, CATACAL_E_INVAL (a rostopic with characters YAML would need to
 *         quote), a params code, CATACAL_E_NOMEM or CATACAL_E_IO.
 */
CATACAL_API int catacal_export_kalibr(const char *path, const struct catacal_params *p,
                                      const char *rostopic, struct catacal_diag *diag);

struct catacal_params_quasi;
struct catacal_quasi_approx;

/**
 * The calibration an export of @p p (with the quasi-central part @p x, or NULL) writes:
 * @p p itself for a single-viewpoint calibration (ap->samples = 0), else the best
 * single-viewpoint approximation (catacal_quasi_svp_approx(): intrinsics, the frame's
 * rotation in the pattern pose) with its errors in @p ap; its sd are dropped (has_sd 0).
 * @return CATACAL_OK, CATACAL_E_INVAL, a params code or a catacal_quasi_svp_approx() code.
 */
CATACAL_API int catacal_export_svp_approx(const struct catacal_params *p,
                                          const struct catacal_params_quasi *x,
                                          struct catacal_params *out,
                                          struct catacal_quasi_approx *ap);

/**
 * catacal_export_opencv() of a calibration that may be quasi-central: the formats cannot
 * hold the extended model, so a quasi-central @p x writes catacal_export_svp_approx() and
 * comment lines that say so with its residual (RMS, max px, max ray angle over the field)
 * and the frame's rotation. @p x NULL or single-viewpoint: catacal_export_opencv()'s bytes.
 */
CATACAL_API int catacal_export_opencv_quasi(const char *path, const struct catacal_params *p,
                                            const struct catacal_params_quasi *x,
                                            struct catacal_diag *diag);

/** The same for catacal_export_kalibr(). */
CATACAL_API int catacal_export_kalibr_quasi(const char *path, const struct catacal_params *p,
                                            const struct catacal_params_quasi *x,
                                            const char *rostopic, struct catacal_diag *diag);

#ifdef __cplusplus
}
#endif

#endif /* CATACAL_EXPORT_H */
