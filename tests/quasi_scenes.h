/*
 * Scenes of the quasi-central model (catacal/quasi.h) shared by its tests and benchmarks
 * (tests/check_quasi.c, tests/check_quasi2.c, tests/bench/bench_quasi.c): the camera, the
 * renderer's options of a tilted mirror and their mapping onto the model, the truth's
 * crossings as points, and the renderer's traced rays inverted (the pixel that sees a
 * point or a direction) to check tables against the ray-traced truth.
 *
 * The benchmarks are single files: they #include "quasi_scenes.c".
 */
#ifndef CATACAL_TEST_QUASI_SCENES_H
#define CATACAL_TEST_QUASI_SCENES_H

#include <stdint.h>

#include "catacal.h"

/** A 640x480 camera of the paper's mirror, the foci c = 30 mm apart, aligned. */
struct catacal_quasi qs_camera(void);

/** Set the mirror tilt @p tilt (rad) towards image azimuth @p az (rad) as the renderer. */
void qs_set_tilt(struct catacal_quasi *q, double tilt, double az);

/** Renderer options of qs_camera()'s image: 640x480, c = 30 mm, the tilt, the pinhole. */
void qs_render_opts(struct catacal_render_options *o, double tilt, double az, double px,
                    double py);

/** The quasi-central model of a render of camera @p m with options @p o. */
void qs_quasi_of_render(const struct catacal_model *m, const struct catacal_render_options *o,
                        struct catacal_quasi *q);

/**
 * The visible crossings of truth @p t as points, Gaussian noise of @p sigma px added
 * (seeded by @p seed); @p exact (or NULL) receives them without the noise.
 * @return the number of points (pts and exact hold t->npoints).
 */
int qs_truth_points(const struct catacal_truth *t, double sigma, uint64_t seed,
                    struct catacal_point *pts, struct catacal_point *exact);

/**
 * The pixel whose ray, traced by the renderer through the scene of @p truth (pattern @p p,
 * options @p o), sees the point @p t of R_c (@p is_point) or the direction @p t (unit):
 * Gauss-Newton on the traced rays from @p px. @return 0, or -1 (no convergence, a miss).
 */
int qs_render_pixel(const struct catacal_quasi *truth, const struct catacal_pattern *p,
                    const struct catacal_render_options *o, const double t[3], int is_point,
                    double px[2]);

/**
 * A table against the ray-traced truth: every @p step -th entry of @p lut (in x and y)
 * that is inside the mirror, decoded, against qs_render_pixel() of its view ray (the
 * ground view's floor point, the other views' direction).
 * @param[out] worst the largest distance, px; @param[out] valid the entries compared.
 * @return 0, or -1 when an entry's traced pixel is not found.
 */
int qs_lut_vs_truth(const struct catacal_lut *lut, const struct catacal_quasi *truth,
                    const struct catacal_pattern *p, const struct catacal_render_options *o,
                    int step, double *worst, int *valid);

#endif /* CATACAL_TEST_QUASI_SCENES_H */
