/*
 * The `*.params` text format (DESIGN.md 6): a calibration with its uncertainty.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "catacal/file.h"
#include "catacal/image.h"
#include "catacal/params.h"
#include "catacal/quasi.h"
#include "host.h"

#ifndef M_PI
#define M_PI 3.14159265358979323846
#endif

enum group { G_REQUIRED, G_OPTIONAL, G_SD, G_RESIDUAL, G_SD_EXT, G_QUASI, G_QUASI_NN };

struct key {
	const char *name;
	enum group group;
	int is_int;
};

/* Order: version, image size, the 8 parameters in catacal_param order, aspect, sd, residuals. */
static const struct key params_keys[] = {
	{"catacal_params", G_REQUIRED, 1},
	{"image_width", G_REQUIRED, 1},
	{"image_height", G_REQUIRED, 1},
	{"u0_px", G_REQUIRED, 0},
	{"v0_px", G_REQUIRED, 0},
	{"k", G_REQUIRED, 0},
	{"alpha_px", G_REQUIRED, 0},
	{"dx_mm", G_REQUIRED, 0},
	{"dy_mm", G_REQUIRED, 0},
	{"dz_mm", G_REQUIRED, 0},
	{"psi_rad", G_REQUIRED, 0},
	{"aspect", G_OPTIONAL, 0},
	{"sd_u0_px", G_SD, 0},
	{"sd_v0_px", G_SD, 0},
	{"sd_k", G_SD, 0},
	{"sd_alpha_px", G_SD, 0},
	{"sd_dx_mm", G_SD, 0},
	{"sd_dy_mm", G_SD, 0},
	{"sd_dz_mm", G_SD, 0},
	{"sd_psi_rad", G_SD, 0},
	{"residual_mean_px", G_RESIDUAL, 0},
	{"residual_rms_px", G_RESIDUAL, 0},
	{"residual_max_px", G_RESIDUAL, 0},
	{"residual_points", G_RESIDUAL, 1},
	/* optional extensions (catacal/model.h, catacal/solve.h), written only when used */
	{"tilt_x_rad", G_OPTIONAL, 0},
	{"tilt_y_rad", G_OPTIONAL, 0},
	{"sd_aspect", G_SD_EXT, 0},
	{"sd_tilt_x_rad", G_SD_EXT, 0},
	{"sd_tilt_y_rad", G_SD_EXT, 0},
	/* the camera lens given as input (catacal/model.h), written only when set */
	{"lens_k1", G_OPTIONAL, 0},
	{"lens_k2", G_OPTIONAL, 0},
	{"lens_p1", G_OPTIONAL, 0},
	{"lens_p2", G_OPTIONAL, 0},
	/* the quasi-central extension (catacal/quasi.h): all five or none */
	{"quasi_mirror_c_mm", G_QUASI, 0},
	{"quasi_tilt_x_rad", G_QUASI, 0},
	{"quasi_tilt_y_rad", G_QUASI, 0},
	{"quasi_pinhole_x_mm", G_QUASI, 0},
	{"quasi_pinhole_y_mm", G_QUASI, 0},
	/* and what chose it (optional, >= 0) */
	{"sd_quasi_tilt_x_rad", G_QUASI_NN, 0},
	{"sd_quasi_tilt_y_rad", G_QUASI_NN, 0},
	{"sd_quasi_pinhole_x_mm", G_QUASI_NN, 0},
	{"sd_quasi_pinhole_y_mm", G_QUASI_NN, 0},
	{"quasi_f_stat", G_QUASI_NN, 0},
	{"quasi_p_value", G_QUASI_NN, 0},
	{"quasi_svp_rms_px", G_QUASI_NN, 0},
	{"quasi_rms_px", G_QUASI_NN, 0},
};

#define NKEYS ((int)(sizeof params_keys / sizeof params_keys[0]))
#define KEY_PARAM0 3
#define KEY_ASPECT 11
#define KEY_SD0 12
#define KEY_RES0 20
#define KEY_TILT0 24
#define KEY_SDX0 26
#define KEY_LENS0 29
#define KEY_Q0 33
#define KEY_QX0 38

void catacal_params_init(struct catacal_params *p)
{
	memset(p, 0, sizeof *p);
	catacal_model_default(&p->model);
	p->width = 320;
	p->height = 240;
}

int catacal_params_check(const struct catacal_params *p)
{
	int rc, i;

	if (!p)
		return CATACAL_E_INVAL;
	rc = catacal_model_check(&p->model);
	if (rc)
		return rc;
	if (p->width < 1 || p->width > CATACAL_IMAGE_MAX_DIM || p->height < 1 ||
	    p->height > CATACAL_IMAGE_MAX_DIM)
		return CATACAL_E_RANGE;
	if (p->has_sd)
		for (i = 0; i < CATACAL_NPARAMS; i++)
			if (!isfinite(p->sd[i]) || p->sd[i] < 0.0)
				return CATACAL_E_RANGE;
	if (!isfinite(p->sd_aspect) || p->sd_aspect < 0.0 || !isfinite(p->sd_tilt[0]) ||
	    p->sd_tilt[0] < 0.0 || !isfinite(p->sd_tilt[1]) || p->sd_tilt[1] < 0.0)
		return CATACAL_E_RANGE;
	if (!isfinite(p->model.tilt_x) || !isfinite(p->model.tilt_y) ||
	    !(fabs(p->model.tilt_x) < 0.5 * M_PI) || !(fabs(p->model.tilt_y) < 0.5 * M_PI))
		return CATACAL_E_MODEL_TILT;
	if (p->has_residuals &&
	    (!isfinite(p->residual_mean_px) || p->residual_mean_px < 0.0 ||
	     !isfinite(p->residual_rms_px) || p->residual_rms_px < 0.0 ||
	     !isfinite(p->residual_max_px) || p->residual_max_px < 0.0 || p->residual_points < 0))
		return CATACAL_E_RANGE;
	return CATACAL_OK;
}

static int group_complete(const int *seen, enum group g, int *missing)
{
	int i, any = 0, all = 1;

	for (i = 0; i < NKEYS; i++)
		if (params_keys[i].group == g) {
			if (seen[i])
				any = 1;
			else if (all) {
				all = 0;
				*missing = i;
			}
		}
	return any ? (all ? 1 : -1) : 0;
}

/* The parser of both readers: @p x NULL refuses a quasi-central file (the plain reader). */
static int parse(const char *text, const char *name, struct catacal_params *p,
                 struct catacal_params_quasi *x, struct catacal_diag *diag)
{
	struct catacal_params_quasi qx;
	struct catacal_kv kv;
	struct catacal_params out;
	double values[NKEYS];
	int seen[NKEYS] = {0}, lines[NKEYS] = {0};
	char *copy;
	int rc, k, missing = 0, sd, res, qk;

	catacal__diag_clear(diag);
	if (!text || !p)
		return catacal__diag_set(diag, CATACAL_E_INVAL, "params: no text");
	name = name ? name : "(params)";
	copy = strdup(text);
	if (!copy)
		return catacal__diag_set(diag, CATACAL_E_NOMEM, "%s: out of memory", name);
	catacal__kv_begin(&kv, copy, name);
	while ((rc = catacal__kv_next(&kv, diag)) == 1) {
		for (k = 0; k < NKEYS; k++)
			if (strcmp(kv.key, params_keys[k].name) == 0)
				break;
		if (k == NKEYS) {
			rc = catacal__diag_set(diag, CATACAL_E_KEY, "%s:%d: unknown key '%.40s'", name,
			                      kv.lineno, kv.key);
			goto out;
		}
		if (seen[k]) {
			rc = catacal__diag_set(diag, CATACAL_E_KEY,
			                      "%s:%d: '%s' given twice (first on line %d)", name,
			                      kv.lineno, kv.key, lines[k]);
			goto out;
		}
		if (k != 0 && !seen[0]) {
			rc = catacal__diag_set(diag, CATACAL_E_VERSION,
			                      "%s:%d: the first key must be 'catacal_params = %d'", name,
			                      kv.lineno, CATACAL_PARAMS_FILE_VERSION);
			goto out;
		}
		seen[k] = 1;
		lines[k] = kv.lineno;
		if (k == 0) {
			int v;

			rc = catacal__kv_version(&kv, "params", CATACAL_PARAMS_FILE_VERSION, &v, diag);
			values[k] = v;
		} else if (params_keys[k].is_int) {
			/* image size 1 .. max dimension, residual_points 0 .. */
			int v, lo = k <= 2 ? 1 : 0;
			int hi = k <= 2 ? CATACAL_IMAGE_MAX_DIM : 1000000000;

			rc = catacal__kv_int(&kv, lo, hi, &v, diag);
			values[k] = v;
		} else {
			rc = catacal__kv_double(&kv, &values[k], diag);
			if (rc == CATACAL_OK && (params_keys[k].group == G_SD ||
			                         params_keys[k].group == G_SD_EXT ||
			                         params_keys[k].group == G_QUASI_NN ||
			                         params_keys[k].group == G_RESIDUAL) &&
			    values[k] < 0.0)
				rc = catacal__diag_set(diag, CATACAL_E_RANGE, "%s:%d: %s = %s: must be >= 0",
				                      name, kv.lineno, kv.key, kv.value);
		}
		if (rc)
			goto out;
	}
	if (rc < 0)
		goto out;
	if (!seen[0]) {
		rc = catacal__diag_set(diag, CATACAL_E_VERSION, "%s: no 'catacal_params = %d' line",
		                      name, CATACAL_PARAMS_FILE_VERSION);
		goto out;
	}
	for (k = 0; k < NKEYS; k++)
		if (params_keys[k].group == G_REQUIRED && !seen[k]) {
			rc = catacal__diag_set(diag, CATACAL_E_KEY, "%s: missing key '%s'", name,
			                      params_keys[k].name);
			goto out;
		}
	sd = group_complete(seen, G_SD, &missing);
	if (sd < 0) {
		rc = catacal__diag_set(diag, CATACAL_E_KEY,
		                      "%s: standard deviations are given but '%s' is missing", name,
		                      params_keys[missing].name);
		goto out;
	}
	res = group_complete(seen, G_RESIDUAL, &missing);
	if (res < 0) {
		rc = catacal__diag_set(diag, CATACAL_E_KEY,
		                      "%s: residual statistics are given but '%s' is missing", name,
		                      params_keys[missing].name);
		goto out;
	}

	qk = group_complete(seen, G_QUASI, &missing);
	if (qk < 0) {
		rc = catacal__diag_set(diag, CATACAL_E_KEY,
		                      "%s: the quasi-central model is given but '%s' is missing", name,
		                      params_keys[missing].name);
		goto out;
	}
	memset(&qx, 0, sizeof qx);
	if (qk > 0) {
		qx.has_quasi = 1;
		qx.c_mm = values[KEY_Q0];
		qx.tilt[0] = values[KEY_Q0 + 1];
		qx.tilt[1] = values[KEY_Q0 + 2];
		qx.pinhole[0] = values[KEY_Q0 + 3];
		qx.pinhole[1] = values[KEY_Q0 + 4];
		for (k = 0; k < 2; k++) {
			qx.sd_tilt[k] = seen[KEY_QX0 + k] ? values[KEY_QX0 + k] : 0.0;
			qx.sd_pinhole[k] = seen[KEY_QX0 + 2 + k] ? values[KEY_QX0 + 2 + k] : 0.0;
		}
		qx.f_stat = seen[KEY_QX0 + 4] ? values[KEY_QX0 + 4] : 0.0;
		qx.p_value = seen[KEY_QX0 + 5] ? values[KEY_QX0 + 5] : 0.0;
		qx.svp_rms_px = seen[KEY_QX0 + 6] ? values[KEY_QX0 + 6] : 0.0;
		qx.rms_px = seen[KEY_QX0 + 7] ? values[KEY_QX0 + 7] : 0.0;
		if (!x && (qx.tilt[0] != 0.0 || qx.tilt[1] != 0.0 || qx.pinhole[0] != 0.0 ||
		           qx.pinhole[1] != 0.0)) {
			rc = catacal__diag_set(diag, CATACAL_E_PARAMS_QUASI,
			                      "%s:%d: %s: read it with catacal_params_read_quasi() (the "
			                      "tools do), or export the single-viewpoint approximation "
			                      "(catacal-calib --opencv/--kalibr)",
			                      name, lines[KEY_Q0], catacal_strerror(CATACAL_E_PARAMS_QUASI));
			goto out;
		}
	}
	memset(&out, 0, sizeof out);
	out.width = (int)values[1];
	out.height = (int)values[2];
	catacal_model_set_params(&out.model, values + KEY_PARAM0);
	out.model.aspect = seen[KEY_ASPECT] ? values[KEY_ASPECT] : 1.0;
	out.model.tilt_x = seen[KEY_TILT0] ? values[KEY_TILT0] : 0.0;
	out.model.tilt_y = seen[KEY_TILT0 + 1] ? values[KEY_TILT0 + 1] : 0.0;
	for (k = 0; k < 4; k++)
		out.model.lens[k] = seen[KEY_LENS0 + k] ? values[KEY_LENS0 + k] : 0.0;
	out.sd_aspect = seen[KEY_SDX0] ? values[KEY_SDX0] : 0.0;
	out.sd_tilt[0] = seen[KEY_SDX0 + 1] ? values[KEY_SDX0 + 1] : 0.0;
	out.sd_tilt[1] = seen[KEY_SDX0 + 2] ? values[KEY_SDX0 + 2] : 0.0;
	if (!(fabs(out.model.tilt_x) < 0.5 * M_PI) || !(fabs(out.model.tilt_y) < 0.5 * M_PI)) {
		rc = catacal__diag_set(diag, CATACAL_E_MODEL_TILT, "%s:%d: %s", name,
		                      lines[fabs(out.model.tilt_x) < 0.5 * M_PI ? KEY_TILT0 + 1
		                                                               : KEY_TILT0],
		                      catacal_strerror(CATACAL_E_MODEL_TILT));
		goto out;
	}
	out.has_sd = sd > 0;
	if (out.has_sd)
		memcpy(out.sd, values + KEY_SD0, sizeof out.sd);
	out.has_residuals = res > 0;
	if (out.has_residuals) {
		out.residual_mean_px = values[KEY_RES0];
		out.residual_rms_px = values[KEY_RES0 + 1];
		out.residual_max_px = values[KEY_RES0 + 2];
		out.residual_points = (int)values[KEY_RES0 + 3];
	}
	rc = catacal_model_check(&out.model);
	if (rc) {
		int line = rc == CATACAL_E_MODEL_K       ? lines[KEY_PARAM0 + CATACAL_P_K]
		           : rc == CATACAL_E_MODEL_ALPHA ? lines[KEY_PARAM0 + CATACAL_P_ALPHA]
		                                         : lines[KEY_ASPECT];

		if (rc == CATACAL_E_MODEL_LENS)
			for (k = 0; k < 4; k++)
				if (seen[KEY_LENS0 + k] &&
				    !(fabs(values[KEY_LENS0 + k]) <= (k < 2 ? 10.0 : 1.0)))
					line = lines[KEY_LENS0 + k];

		rc = catacal__diag_set(diag, rc, "%s:%d: %s", name, line, catacal_strerror(rc));
		goto out;
	}
	if (qx.has_quasi) {
		struct catacal_quasi q;

		catacal_params_quasi_model(&out, &qx, &q);
		rc = catacal_quasi_check(&q);
		if (rc) {
			rc = catacal__diag_set(diag, rc, "%s:%d: %s (the quasi-central model)", name,
			                      lines[KEY_Q0], catacal_strerror(rc));
			goto out;
		}
	}
	*p = out;
	if (x)
		*x = qx;
	rc = CATACAL_OK;
out:
	free(copy);
	return rc;
}

int catacal_params_parse(const char *text, const char *name, struct catacal_params *p,
                         struct catacal_diag *diag)
{
	return parse(text, name, p, NULL, diag);
}

int catacal_params_parse_quasi(const char *text, const char *name, struct catacal_params *p,
                               struct catacal_params_quasi *x, struct catacal_diag *diag)
{
	if (!x) {
		catacal__diag_clear(diag);
		return catacal__diag_set(diag, CATACAL_E_INVAL, "params: no quasi-central output");
	}
	return parse(text, name, p, x, diag);
}

void catacal_params_quasi_model(const struct catacal_params *p,
                                const struct catacal_params_quasi *x, struct catacal_quasi *q)
{
	catacal_quasi_from_model(q, &p->model, x && x->has_quasi ? x->c_mm : 1.0);
	if (x && x->has_quasi) {
		q->tilt[0] = x->tilt[0];
		q->tilt[1] = x->tilt[1];
		q->pinhole[0] = x->pinhole[0];
		q->pinhole[1] = x->pinhole[1];
	}
}

static int read_impl(const char *path, struct catacal_params *p, struct catacal_params_quasi *x,
                     struct catacal_diag *diag)
{
	char *text;
	int rc = catacal__text_read(path, 1 << 20, &text, diag);

	if (rc)
		return rc;
	rc = parse(text, path, p, x, diag);
	free(text);
	return rc;
}

int catacal_params_read(const char *path, struct catacal_params *p, struct catacal_diag *diag)
{
	return read_impl(path, p, NULL, diag);
}

int catacal_params_read_quasi(const char *path, struct catacal_params *p,
                              struct catacal_params_quasi *x, struct catacal_diag *diag)
{
	if (!x) {
		catacal__diag_clear(diag);
		return catacal__diag_set(diag, CATACAL_E_INVAL, "params: no quasi-central output");
	}
	return read_impl(path, p, x, diag);
}

int catacal__params_format(FILE *f, const struct catacal_params *p)
{
	double v[CATACAL_NPARAMS], xi = 0.0, gamma = 0.0;
	int i;

	catacal_model_get_params(&p->model, v);
	catacal_model_to_unified(&p->model, &xi, &gamma);
	fprintf(f, "# catacal calibration (pixels, mm, radians; DESIGN.md 2 conventions)\n");
	fprintf(f, "catacal_params = %d\n", CATACAL_PARAMS_FILE_VERSION);
	fprintf(f, "image_width = %d\nimage_height = %d\n", p->width, p->height);
	for (i = 0; i < CATACAL_NPARAMS; i++)
		fprintf(f, "%s = %.17g\n", params_keys[KEY_PARAM0 + i].name, v[i]);
	fprintf(f, "# psi = %.6f degrees; unified model xi = %.12g, gamma = %.12g px\n",
	        p->model.psi * 180.0 / 3.14159265358979323846, xi, gamma);
	fprintf(f, "aspect = %.17g\n", p->model.aspect);
	if (p->model.tilt_x != 0.0 || p->model.tilt_y != 0.0)
		fprintf(f, "# the pattern's tilt (its axis relative to the mirror's)\n"
		           "tilt_x_rad = %.17g\ntilt_y_rad = %.17g\n",
		        p->model.tilt_x, p->model.tilt_y);
	if (catacal_model_has_lens(&p->model))
		fprintf(f, "# the camera lens, given (OpenCV radtan on the normalised pinhole "
		           "coordinates)\nlens_k1 = %.17g\nlens_k2 = %.17g\nlens_p1 = %.17g\n"
		           "lens_p2 = %.17g\n",
		        p->model.lens[0], p->model.lens[1], p->model.lens[2], p->model.lens[3]);
	if (p->has_sd) {
		fprintf(f, "# one standard deviation of each parameter\n");
		for (i = 0; i < CATACAL_NPARAMS; i++)
			fprintf(f, "%s = %.17g\n", params_keys[KEY_SD0 + i].name, p->sd[i]);
	}
	if (p->sd_aspect > 0.0)
		fprintf(f, "sd_aspect = %.17g\n", p->sd_aspect);
	if (p->sd_tilt[0] > 0.0 || p->sd_tilt[1] > 0.0)
		fprintf(f, "sd_tilt_x_rad = %.17g\nsd_tilt_y_rad = %.17g\n", p->sd_tilt[0],
		        p->sd_tilt[1]);
	if (p->has_residuals) {
		fprintf(f, "# reprojection errors over the calibration points\n");
		fprintf(f, "residual_mean_px = %.17g\n", p->residual_mean_px);
		fprintf(f, "residual_rms_px = %.17g\n", p->residual_rms_px);
		fprintf(f, "residual_max_px = %.17g\n", p->residual_max_px);
		fprintf(f, "residual_points = %d\n", p->residual_points);
	}
	return ferror(f) ? CATACAL_E_IO : CATACAL_OK;
}

/* The quasi-central section of a *.params file (after catacal__params_format()'s). */
static int format_quasi(FILE *f, const struct catacal_params_quasi *x)
{
	fprintf(f, "# the quasi-central model (catacal/quasi.h): the mirror's tilt about its focus "
	           "(%.4f deg) and the lateral pinhole offset; the keys above are its "
	           "single-viewpoint part, not a single-viewpoint calibration\n",
	        sqrt(x->tilt[0] * x->tilt[0] + x->tilt[1] * x->tilt[1]) * 180.0 / M_PI);
	fprintf(f, "quasi_mirror_c_mm = %.17g\nquasi_tilt_x_rad = %.17g\nquasi_tilt_y_rad = %.17g\n"
	           "quasi_pinhole_x_mm = %.17g\nquasi_pinhole_y_mm = %.17g\n",
	        x->c_mm, x->tilt[0], x->tilt[1], x->pinhole[0], x->pinhole[1]);
	if (x->sd_tilt[0] > 0.0 || x->sd_tilt[1] > 0.0)
		fprintf(f, "sd_quasi_tilt_x_rad = %.17g\nsd_quasi_tilt_y_rad = %.17g\n", x->sd_tilt[0],
		        x->sd_tilt[1]);
	if (x->sd_pinhole[0] > 0.0 || x->sd_pinhole[1] > 0.0)
		fprintf(f, "sd_quasi_pinhole_x_mm = %.17g\nsd_quasi_pinhole_y_mm = %.17g\n",
		        x->sd_pinhole[0], x->sd_pinhole[1]);
	if (x->f_stat > 0.0 || x->p_value > 0.0)
		fprintf(f, "# why: the F-test of the extension against the single-viewpoint fit\n"
		           "quasi_f_stat = %.17g\nquasi_p_value = %.17g\n",
		        x->f_stat, x->p_value);
	if (x->svp_rms_px > 0.0 || x->rms_px > 0.0)
		fprintf(f, "# residual RMS per coordinate: single-viewpoint fit, extended fit\n"
		           "quasi_svp_rms_px = %.17g\nquasi_rms_px = %.17g\n",
		        x->svp_rms_px, x->rms_px);
	return ferror(f) ? CATACAL_E_IO : CATACAL_OK;
}

int catacal__params_is_key(const char *key)
{
	int k;

	for (k = 0; k < NKEYS; k++)
		if (strcmp(key, params_keys[k].name) == 0)
			return 1;
	return 0;
}

static int write_impl(const char *path, const struct catacal_params *p,
                      const struct catacal_params_quasi *x, struct catacal_diag *diag)
{
	char *buf = NULL;
	size_t len = 0;
	FILE *f;
	int rc, i;

	catacal__diag_clear(diag);
	rc = catacal_params_check(p);
	if (rc)
		return catacal__diag_set(diag, rc, "%s: refusing to write invalid parameters: %s",
		                        path ? path : "(null)", catacal_strerror(rc));
	if (x && x->has_quasi) {
		struct catacal_quasi q;
		const double nn[8] = {x->sd_tilt[0], x->sd_tilt[1], x->sd_pinhole[0], x->sd_pinhole[1],
		                      x->f_stat, x->p_value, x->svp_rms_px, x->rms_px};

		catacal_params_quasi_model(p, x, &q);
		rc = catacal_quasi_check(&q);
		for (i = 0; i < 8 && rc == CATACAL_OK; i++)
			if (!isfinite(nn[i]) || nn[i] < 0.0)
				rc = CATACAL_E_RANGE;
		if (rc)
			return catacal__diag_set(diag, rc,
			                        "%s: refusing to write an invalid quasi-central model: %s",
			                        path ? path : "(null)", catacal_strerror(rc));
	}
	f = open_memstream(&buf, &len);
	if (!f)
		return catacal__diag_set(diag, CATACAL_E_NOMEM, "%s: out of memory", path);
	rc = catacal__params_format(f, p);
	if (rc == CATACAL_OK && x && x->has_quasi)
		rc = format_quasi(f, x);
	if (fclose(f) != 0 || !buf || rc) {
		free(buf);
		return catacal__diag_set(diag, CATACAL_E_NOMEM, "%s: out of memory", path);
	}
	rc = catacal_file_write_atomic(path, buf, len, diag);
	free(buf);
	return rc;
}

int catacal_params_write(const char *path, const struct catacal_params *p,
                         struct catacal_diag *diag)
{
	return write_impl(path, p, NULL, diag);
}

int catacal_params_write_quasi(const char *path, const struct catacal_params *p,
                               const struct catacal_params_quasi *x, struct catacal_diag *diag)
{
	return write_impl(path, p, x, diag);
}
