/*
 * The `*.params` text format (DESIGN.md 6): a calibration with its uncertainty.
 */
#include <math.h>
#include <stddef.h>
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

/* The keys, in the order of a written file: version, image size, the 8 parameters in
 * catacal_param order, aspect, sd, residuals, then the optional extensions. A group (the sd,
 * the residuals, the quasi-central model) is a run of keys: all of it or none. */
enum {
	K_VERSION, K_WIDTH, K_HEIGHT,
	K_PARAM0, K_PARAM_END = K_PARAM0 + CATACAL_NPARAMS - 1,
	K_ASPECT,
	K_SD0, K_SD_END = K_SD0 + CATACAL_NPARAMS - 1,
	K_RES_MEAN, K_RES_RMS, K_RES_MAX, K_RES_POINTS,
	/* optional extensions (catacal/model.h, catacal/solve.h), written only when used */
	K_TILT_X, K_TILT_Y, K_SD_ASPECT, K_SD_TILT_X, K_SD_TILT_Y,
	/* the camera lens given as input (catacal/model.h), written only when set */
	K_LENS0, K_LENS_END = K_LENS0 + 3,
	/* the quasi-central extension (catacal/quasi.h): all five or none */
	K_Q_C, K_Q_TILT_X, K_Q_TILT_Y, K_Q_PIN_X, K_Q_PIN_Y,
	/* and what chose it (optional, >= 0) */
	K_Q_SD_TILT_X, K_Q_SD_TILT_Y, K_Q_SD_PIN_X, K_Q_SD_PIN_Y, K_Q_F, K_Q_P, K_Q_SVP_RMS, K_Q_RMS,
	K_N
};

/* What a file says, before the cross-field checks: the parameters and the quasi-central
 * section, each field at its key's offset. */
struct params_text {
	struct catacal_params p;
	struct catacal_params_quasi x;
};

#define OFF(f) offsetof(struct params_text, f)
#define REQ CATACAL_KV_REQUIRED
/* a finite double, any / required / >= 0 (standard deviations, statistics) */
#define D(f) .type = CATACAL_KV_DOUBLE, .offset = OFF(f)
#define DR(f) D(f), .flags = REQ
#define NN(f) D(f), .lo = 0, .hi = HUGE_VAL

static const struct catacal_kv_key params_keys[K_N] = {
	[K_VERSION] = {.name = "catacal_params", .type = CATACAL_KV_VERSION},
	/* the image size as catacal_params_check() takes it */
	[K_WIDTH] = {.name = "image_width", .type = CATACAL_KV_INT, .offset = OFF(p.width),
	             .lo = 1, .hi = CATACAL_IMAGE_MAX_DIM, .flags = REQ},
	[K_HEIGHT] = {.name = "image_height", .type = CATACAL_KV_INT, .offset = OFF(p.height),
	              .lo = 1, .hi = CATACAL_IMAGE_MAX_DIM, .flags = REQ},
	[K_PARAM0 + CATACAL_P_U0] = {.name = "u0_px", DR(p.model.u0)},
	[K_PARAM0 + CATACAL_P_V0] = {.name = "v0_px", DR(p.model.v0)},
	[K_PARAM0 + CATACAL_P_K] = {.name = "k", DR(p.model.k)},
	[K_PARAM0 + CATACAL_P_ALPHA] = {.name = "alpha_px", DR(p.model.alpha)},
	[K_PARAM0 + CATACAL_P_DX] = {.name = "dx_mm", DR(p.model.dx)},
	[K_PARAM0 + CATACAL_P_DY] = {.name = "dy_mm", DR(p.model.dy)},
	[K_PARAM0 + CATACAL_P_DZ] = {.name = "dz_mm", DR(p.model.dz)},
	[K_PARAM0 + CATACAL_P_PSI] = {.name = "psi_rad", DR(p.model.psi)},
	[K_ASPECT] = {.name = "aspect", D(p.model.aspect)},
	[K_SD0 + CATACAL_P_U0] = {.name = "sd_u0_px", NN(p.sd[CATACAL_P_U0])},
	[K_SD0 + CATACAL_P_V0] = {.name = "sd_v0_px", NN(p.sd[CATACAL_P_V0])},
	[K_SD0 + CATACAL_P_K] = {.name = "sd_k", NN(p.sd[CATACAL_P_K])},
	[K_SD0 + CATACAL_P_ALPHA] = {.name = "sd_alpha_px", NN(p.sd[CATACAL_P_ALPHA])},
	[K_SD0 + CATACAL_P_DX] = {.name = "sd_dx_mm", NN(p.sd[CATACAL_P_DX])},
	[K_SD0 + CATACAL_P_DY] = {.name = "sd_dy_mm", NN(p.sd[CATACAL_P_DY])},
	[K_SD0 + CATACAL_P_DZ] = {.name = "sd_dz_mm", NN(p.sd[CATACAL_P_DZ])},
	[K_SD0 + CATACAL_P_PSI] = {.name = "sd_psi_rad", NN(p.sd[CATACAL_P_PSI])},
	[K_RES_MEAN] = {.name = "residual_mean_px", NN(p.residual_mean_px)},
	[K_RES_RMS] = {.name = "residual_rms_px", NN(p.residual_rms_px)},
	[K_RES_MAX] = {.name = "residual_max_px", NN(p.residual_max_px)},
	[K_RES_POINTS] = {.name = "residual_points", .type = CATACAL_KV_INT,
	                  .offset = OFF(p.residual_points), .lo = 0, .hi = 1000000000},
	[K_TILT_X] = {.name = "tilt_x_rad", D(p.model.tilt_x)},
	[K_TILT_Y] = {.name = "tilt_y_rad", D(p.model.tilt_y)},
	[K_SD_ASPECT] = {.name = "sd_aspect", NN(p.sd_aspect)},
	[K_SD_TILT_X] = {.name = "sd_tilt_x_rad", NN(p.sd_tilt[0])},
	[K_SD_TILT_Y] = {.name = "sd_tilt_y_rad", NN(p.sd_tilt[1])},
	[K_LENS0 + CATACAL_LENS_K1] = {.name = "lens_k1", D(p.model.lens[CATACAL_LENS_K1])},
	[K_LENS0 + CATACAL_LENS_K2] = {.name = "lens_k2", D(p.model.lens[CATACAL_LENS_K2])},
	[K_LENS0 + CATACAL_LENS_P1] = {.name = "lens_p1", D(p.model.lens[CATACAL_LENS_P1])},
	[K_LENS0 + CATACAL_LENS_P2] = {.name = "lens_p2", D(p.model.lens[CATACAL_LENS_P2])},
	[K_Q_C] = {.name = "quasi_mirror_c_mm", D(x.c_mm)},
	[K_Q_TILT_X] = {.name = "quasi_tilt_x_rad", D(x.tilt[0])},
	[K_Q_TILT_Y] = {.name = "quasi_tilt_y_rad", D(x.tilt[1])},
	[K_Q_PIN_X] = {.name = "quasi_pinhole_x_mm", D(x.pinhole[0])},
	[K_Q_PIN_Y] = {.name = "quasi_pinhole_y_mm", D(x.pinhole[1])},
	[K_Q_SD_TILT_X] = {.name = "sd_quasi_tilt_x_rad", NN(x.sd_tilt[0])},
	[K_Q_SD_TILT_Y] = {.name = "sd_quasi_tilt_y_rad", NN(x.sd_tilt[1])},
	[K_Q_SD_PIN_X] = {.name = "sd_quasi_pinhole_x_mm", NN(x.sd_pinhole[0])},
	[K_Q_SD_PIN_Y] = {.name = "sd_quasi_pinhole_y_mm", NN(x.sd_pinhole[1])},
	[K_Q_F] = {.name = "quasi_f_stat", NN(x.f_stat)},
	[K_Q_P] = {.name = "quasi_p_value", NN(x.p_value)},
	[K_Q_SVP_RMS] = {.name = "quasi_svp_rms_px", NN(x.svp_rms_px)},
	[K_Q_RMS] = {.name = "quasi_rms_px", NN(x.rms_px)},
};

#undef NN
#undef DR
#undef D
#undef REQ
#undef OFF

static const struct catacal_kv_table params_table = {
	.format = "params",
	.version = CATACAL_PARAMS_FILE_VERSION,
	.keys = params_keys,
	.nkeys = K_N,
	.lookup_first = 1,
};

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

/* Keys first .. last, a group: 1 all given, 0 none, -1 some (@p missing: the first absent). */
static int group_complete(const int *lines, int first, int last, int *missing)
{
	int k, any = 0, all = 1;

	for (k = first; k <= last; k++) {
		if (lines[k])
			any = 1;
		else if (all) {
			all = 0;
			*missing = k;
		}
	}
	return any ? (all ? 1 : -1) : 0;
}

/* Step 2: the groups are whole (sd, residuals, quasi-central model); their flags set. */
static int check_groups(struct params_text *t, const int *lines, const char *name,
                        struct catacal_diag *diag)
{
	static const struct {
		int first, last;
		const char *what;
	} groups[] = {
		{K_SD0, K_SD_END, "standard deviations are given"},
		{K_RES_MEAN, K_RES_POINTS, "residual statistics are given"},
		{K_Q_C, K_Q_PIN_Y, "the quasi-central model is given"},
	};
	int g, missing = 0, whole[3];

	for (g = 0; g < 3; g++) {
		whole[g] = group_complete(lines, groups[g].first, groups[g].last, &missing);
		if (whole[g] < 0)
			return catacal_diag_set(diag, CATACAL_E_KEY, "%s: %s but '%s' is missing", name,
			                        groups[g].what, params_keys[missing].name);
	}
	t->p.has_sd = whole[0] > 0;
	t->p.has_residuals = whole[1] > 0;
	if (whole[2] == 0)
		memset(&t->x, 0, sizeof t->x); /* what chose a model that is not there: ignored */
	t->x.has_quasi = whole[2] > 0;
	return CATACAL_OK;
}

/* The line of the key that catacal_model_check()'s code @p rc is about. */
static int model_line(const struct catacal_model *m, const int *lines, int rc)
{
	int k, line = rc == CATACAL_E_MODEL_K       ? lines[K_PARAM0 + CATACAL_P_K]
	               : rc == CATACAL_E_MODEL_ALPHA ? lines[K_PARAM0 + CATACAL_P_ALPHA]
	                                             : lines[K_ASPECT];

	if (rc == CATACAL_E_MODEL_LENS)
		for (k = 0; k < 4; k++)
			if (lines[K_LENS0 + k] && !(fabs(m->lens[k]) <= (k < 2 ? 10.0 : 1.0)))
				line = lines[K_LENS0 + k];
	return line;
}

/* Step 3: the model as catacal_model_check() and catacal_quasi_check() take it; @p quasi
 * 0 (the plain reader) refuses a quasi-central model that is not single-viewpoint. */
static int check_model(const struct params_text *t, const int *lines, const char *name,
                       int quasi, struct catacal_diag *diag)
{
	const struct catacal_model *m = &t->p.model;
	const struct catacal_params_quasi *x = &t->x;
	int rc;

	if (x->has_quasi && !quasi &&
	    (x->tilt[0] != 0.0 || x->tilt[1] != 0.0 || x->pinhole[0] != 0.0 || x->pinhole[1] != 0.0))
		return catacal_diag_set(diag, CATACAL_E_PARAMS_QUASI,
		                        "%s:%d: %s: read it with catacal_params_read_quasi() (the "
		                        "tools do), or export the single-viewpoint approximation "
		                        "(catacal-calib --opencv/--kalibr)",
		                        name, lines[K_Q_C], catacal_strerror(CATACAL_E_PARAMS_QUASI));
	if (!(fabs(m->tilt_x) < 0.5 * M_PI) || !(fabs(m->tilt_y) < 0.5 * M_PI))
		return catacal_diag_set(diag, CATACAL_E_MODEL_TILT, "%s:%d: %s", name,
		                        lines[fabs(m->tilt_x) < 0.5 * M_PI ? K_TILT_Y : K_TILT_X],
		                        catacal_strerror(CATACAL_E_MODEL_TILT));
	rc = catacal_model_check(m);
	if (rc)
		return catacal_diag_set(diag, rc, "%s:%d: %s", name, model_line(m, lines, rc),
		                        catacal_strerror(rc));
	if (x->has_quasi) {
		struct catacal_quasi q;

		catacal_params_quasi_model(&t->p, x, &q);
		rc = catacal_quasi_check(&q);
		if (rc)
			return catacal_diag_set(diag, rc, "%s:%d: %s (the quasi-central model)", name,
			                        lines[K_Q_C], catacal_strerror(rc));
	}
	return CATACAL_OK;
}

/* The parser of both readers: @p x NULL refuses a quasi-central file (the plain reader).
 * Step 1, the lines: the table's checks (version first, no unknown key, none twice, the
 * required ones, each value finite and in its range). */
static int parse(const char *text, const char *name, struct catacal_params *p,
                 struct catacal_params_quasi *x, struct catacal_diag *diag)
{
	struct params_text t;
	int lines[K_N];
	char *copy;
	int rc;

	catacal_diag_clear(diag);
	if (!text || !p)
		return catacal_diag_set(diag, CATACAL_E_INVAL, "params: no text");
	name = name ? name : "(params)";
	copy = strdup(text);
	if (!copy)
		return catacal_diag_set(diag, CATACAL_E_NOMEM, "%s: out of memory", name);
	memset(&t, 0, sizeof t);
	t.p.model.aspect = 1.0;
	rc = catacal_kv_read_table(copy, name, &params_table, &t, NULL, lines, NULL, diag);
	free(copy);
	if (rc == CATACAL_OK)
		rc = check_groups(&t, lines, name, diag);
	if (rc == CATACAL_OK)
		rc = check_model(&t, lines, name, x != NULL, diag);
	if (rc)
		return rc;
	*p = t.p;
	if (x)
		*x = t.x;
	return CATACAL_OK;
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
		catacal_diag_clear(diag);
		return catacal_diag_set(diag, CATACAL_E_INVAL, "params: no quasi-central output");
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
	int rc = catacal_text_read(path, 1 << 20, &text, diag);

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
		catacal_diag_clear(diag);
		return catacal_diag_set(diag, CATACAL_E_INVAL, "params: no quasi-central output");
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
		fprintf(f, "%s = %.17g\n", params_keys[K_PARAM0 + i].name, v[i]);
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
			fprintf(f, "%s = %.17g\n", params_keys[K_SD0 + i].name, p->sd[i]);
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

	for (k = 0; k < K_N; k++)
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

	catacal_diag_clear(diag);
	rc = catacal_params_check(p);
	if (rc)
		return catacal_diag_set(diag, rc, "%s: refusing to write invalid parameters: %s",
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
			return catacal_diag_set(diag, rc,
			                        "%s: refusing to write an invalid quasi-central model: %s",
			                        path ? path : "(null)", catacal_strerror(rc));
	}
	f = open_memstream(&buf, &len);
	if (!f)
		return catacal_diag_set(diag, CATACAL_E_NOMEM, "%s: out of memory", path);
	rc = catacal__params_format(f, p);
	if (rc == CATACAL_OK && x && x->has_quasi)
		rc = format_quasi(f, x);
	if (fclose(f) != 0 || !buf || rc) {
		free(buf);
		return catacal_diag_set(diag, CATACAL_E_NOMEM, "%s: out of memory", path);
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
