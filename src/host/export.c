/*
 * Exporters to the unified (Mei) model: OpenCV FileStorage YAML and Kalibr camchain YAML
 * (DESIGN.md 3 for the equivalence and the sign convention).
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "catacal/export.h"
#include "catacal/file.h"
#include "catacal/quasi.h"
#include "host.h"

#define PI 3.14159265358979323846

int catacal_export_unified(const struct catacal_model *m, struct catacal_unified *u)
{
	double c, s;
	int rc = catacal_model_check(m);

	if (rc)
		return rc;
	if (!u)
		return CATACAL_E_INVAL;
	memset(u, 0, sizeof *u);
	catacal_model_to_unified(m, &u->xi, &u->gamma);
	u->k[0] = u->gamma;
	u->k[2] = m->u0;
	u->k[4] = m->aspect * u->gamma;
	u->k[5] = m->v0;
	u->k[8] = 1.0;
	/* R = diag(1, 1, -1) Rz(-psi) S with S = diag(1, -1, 1), the mirrored pattern frame */
	c = cos(m->psi);
	s = sin(m->psi);
	u->r[0] = c;
	u->r[1] = -s;
	u->r[3] = -s;
	u->r[4] = -c;
	u->r[8] = -1.0;
	u->rvec[0] = PI * cos(0.5 * m->psi);
	u->rvec[1] = -PI * sin(0.5 * m->psi);
	/* t = -R S Delta */
	u->tvec[0] = -(u->r[0] * m->dx - u->r[1] * m->dy);
	u->tvec[1] = -(u->r[3] * m->dx - u->r[4] * m->dy);
	u->tvec[2] = m->dz;
	return CATACAL_OK;
}

/*
 * The camera lens in Mei's normalised coordinates. catacal applies radtan to x = X / den
 * (u - u0 = alpha x_d); Mei's projection to x_m with u - u0 = gamma x_m,d and
 * gamma = alpha / (k - 1), so x_m = (k - 1) x and the distorted ones must agree the same
 * way: x_m,d = (k - 1) x_d. With c = k - 1 and r_m^2 = c^2 r^2, term by term:
 * K1 = k1 / c^2, K2 = k2 / c^4, P1 = p1 / c, P2 = p2 / c (exact; all 0 without a lens).
 */
static void mei_distortion(const struct catacal_model *m, double d[4])
{
	const double c = m->k - 1.0;

	d[0] = m->lens[CATACAL_LENS_K1] / (c * c);
	d[1] = m->lens[CATACAL_LENS_K2] / (c * c * c * c);
	d[2] = m->lens[CATACAL_LENS_P1] / c;
	d[3] = m->lens[CATACAL_LENS_P2] / c;
	/* no negative zeros in the files */
	d[0] += 0.0;
	d[1] += 0.0;
	d[2] += 0.0;
	d[3] += 0.0;
}

static void opencv_matrix(FILE *f, const char *name, const double *v, int rows, int cols)
{
	int i;

	fprintf(f, "%s: !!opencv-matrix\n   rows: %d\n   cols: %d\n   dt: d\n   data: [ ", name, rows,
	        cols);
	for (i = 0; i < rows * cols; i++)
		fprintf(f, "%s%.17g", i ? ", " : "", v[i] == 0.0 ? 0.0 : v[i]);
	fprintf(f, " ]\n");
}

/* Close the memory stream (which sets *buf and *len) and write it out atomically. */
static int finish(FILE *f, char **buf, size_t *len, const char *path, struct catacal_diag *diag)
{
	int rc;

	if (fclose(f) != 0 || !*buf) {
		free(*buf);
		return catacal_diag_set(diag, CATACAL_E_NOMEM, "%s: out of memory", path);
	}
	rc = catacal_file_write_atomic(path, *buf, *len, diag);
	free(*buf);
	return rc;
}

static int prepare(const char *path, const struct catacal_params *p, struct catacal_unified *u,
                   struct catacal_diag *diag)
{
	int rc;

	catacal_diag_clear(diag);
	if (!path)
		return catacal_diag_set(diag, CATACAL_E_INVAL, "export: no file name");
	rc = catacal_params_check(p);
	if (rc)
		return catacal_diag_set(diag, rc, "%s: refusing to export invalid parameters: %s", path,
		                        catacal_strerror(rc));
	return catacal_export_unified(&p->model, u);
}

/* The comment lines that say an export is a quasi-central model's approximation. */
static void approx_note(FILE *f, const struct catacal_params_quasi *x,
                        const struct catacal_quasi_approx *ap)
{
	if (!x)
		return;
	fprintf(f, "# APPROXIMATION: the calibration is quasi-central (mirror tilt %.4f deg, pinhole\n"
	           "# offset %.4f, %.4f mm), which this format cannot hold. This is its best\n"
	           "# single-viewpoint approximation for scene points at infinity: RMS %.4f px,\n"
	           "# max %.4f px, rays up to %.4f deg astray over the field (%d samples);\n"
	           "# its frame is the camera's rotated by (%.5f, %.5f) deg (tilt_x, tilt_y).\n",
	        sqrt(x->tilt[0] * x->tilt[0] + x->tilt[1] * x->tilt[1]) * 180.0 / PI,
	        x->pinhole[0], x->pinhole[1], ap->rms_px, ap->max_px, ap->max_deg, ap->samples,
	        ap->frame_tilt[0] * 180.0 / PI, ap->frame_tilt[1] * 180.0 / PI);
}

int catacal_export_svp_approx(const struct catacal_params *p, const struct catacal_params_quasi *x,
                              struct catacal_params *out, struct catacal_quasi_approx *ap)
{
	struct catacal_quasi q;
	int rc;

	if (!p || !out || !ap)
		return CATACAL_E_INVAL;
	memset(ap, 0, sizeof *ap);
	rc = catacal_params_check(p);
	if (rc)
		return rc;
	*out = *p;
	catacal_params_quasi_model(p, x, &q);
	if (!x || !x->has_quasi || catacal_quasi_is_aligned(&q))
		return CATACAL_OK;
	rc = catacal_quasi_svp_approx(&q, 0.0, 0.0, &out->model, ap);
	if (rc)
		return rc;
	/* the uncertainties were the extended model's part's, not the approximation's */
	out->has_sd = false;
	out->sd_aspect = out->sd_tilt[0] = out->sd_tilt[1] = 0.0;
	return catacal_params_check(out);
}

static int opencv_impl(const char *path, const struct catacal_params *p,
                       const struct catacal_params_quasi *x,
                       const struct catacal_quasi_approx *ap, struct catacal_diag *diag)
{
	struct catacal_unified u;
	double dist[4];
	char *buf = NULL;
	size_t len = 0;
	FILE *f;
	int rc = prepare(path, p, &u, diag);

	if (rc)
		return rc;
	f = open_memstream(&buf, &len);
	if (!f)
		return catacal_diag_set(diag, CATACAL_E_NOMEM, "%s: out of memory", path);
	fprintf(f, "%%YAML:1.0\n---\n");
	fprintf(f, "# catacal %s calibration for cv::omnidir (Mei's unified model, exact).\n"
	           "# fx, fy > 0. A catadioptric image is a mirror image: Mei's frame is\n"
	           "# (X, Y, -Z) of catacal's mirror frame, so the pattern pose rvec, tvec (mm)\n"
	           "# is that of the MIRRORED pattern, object points (X_w, -Y_w, Z_w), for\n"
	           "# cv::omnidir::projectPoints. Unwarping needs only K, D, xi.\n"
	           "# catacal: u0 %.17g v0 %.17g k %.17g alpha %.17g aspect %.17g\n",
	        CATACAL_VERSION_STRING, p->model.u0, p->model.v0, p->model.k, p->model.alpha,
	        p->model.aspect);
	approx_note(f, x, ap);
	fprintf(f, "image_width: %d\nimage_height: %d\n", p->width, p->height);
	opencv_matrix(f, "camera_matrix", u.k, 3, 3);
	mei_distortion(&p->model, dist);
	opencv_matrix(f, "distortion_coefficients", dist, 1, 4);
	opencv_matrix(f, "xi", &u.xi, 1, 1);
	opencv_matrix(f, "rvec", u.rvec, 3, 1);
	opencv_matrix(f, "tvec", u.tvec, 3, 1);
	return finish(f, &buf, &len, path, diag);
}

int catacal_export_opencv(const char *path, const struct catacal_params *p,
                          struct catacal_diag *diag)
{
	return opencv_impl(path, p, NULL, NULL, diag);
}

static int kalibr_impl(const char *path, const struct catacal_params *p, const char *rostopic,
                       const struct catacal_params_quasi *x,
                       const struct catacal_quasi_approx *ap, struct catacal_diag *diag)
{
	struct catacal_unified u;
	char *buf = NULL;
	size_t len = 0, i;
	double dist[4];
	FILE *f;
	int rc = prepare(path, p, &u, diag);

	if (rc)
		return rc;
	if (!rostopic)
		rostopic = "/cam0/image_raw";
	if (!*rostopic)
		return catacal_diag_set(diag, CATACAL_E_INVAL, "%s: empty rostopic", path);
	for (i = 0; rostopic[i]; i++) {
		char ch = rostopic[i];

		if (!((ch >= 'a' && ch <= 'z') || (ch >= 'A' && ch <= 'Z') || (ch >= '0' && ch <= '9') ||
		      ch == '/' || ch == '_' || ch == '-' || ch == '.'))
			return catacal_diag_set(diag, CATACAL_E_INVAL,
			                        "%s: rostopic '%.60s' may only hold letters, digits and "
			                        "/_-.",
			                        path, rostopic);
	}
	f = open_memstream(&buf, &len);
	if (!f)
		return catacal_diag_set(diag, CATACAL_E_NOMEM, "%s: out of memory", path);
	fprintf(f, "# catacal %s calibration as a Kalibr camchain (omni = Mei's unified model).\n"
	           "# fu, fv > 0: Mei's frame is (X, Y, -Z) of catacal's mirror frame (a\n"
	           "# catadioptric image is a mirror image; see catacal/export.h).\n",
	        CATACAL_VERSION_STRING);
	approx_note(f, x, ap);
	fprintf(f, "cam0:\n  camera_model: omni\n");
	fprintf(f, "  intrinsics: [%.17g, %.17g, %.17g, %.17g, %.17g]\n", u.xi, u.k[0], u.k[4],
	        u.k[2], u.k[5]);
	mei_distortion(&p->model, dist);
	if (dist[0] == 0.0 && dist[1] == 0.0 && dist[2] == 0.0 && dist[3] == 0.0)
		fprintf(f, "  distortion_model: radtan\n  distortion_coeffs: [0.0, 0.0, 0.0, 0.0]\n");
	else
		fprintf(f, "  distortion_model: radtan\n  distortion_coeffs: [%.17g, %.17g, %.17g, "
		           "%.17g]\n", dist[0], dist[1], dist[2], dist[3]);
	fprintf(f, "  resolution: [%d, %d]\n  rostopic: %s\n", p->width, p->height, rostopic);
	return finish(f, &buf, &len, path, diag);
}

int catacal_export_kalibr(const char *path, const struct catacal_params *p, const char *rostopic,
                          struct catacal_diag *diag)
{
	return kalibr_impl(path, p, rostopic, NULL, NULL, diag);
}

/* The approximation of a quasi-central @p x, or @p p itself (x_used NULL). */
static int approx_for_export(const char *path, const struct catacal_params *p,
                             const struct catacal_params_quasi *x, struct catacal_params *pa,
                             struct catacal_quasi_approx *ap,
                             const struct catacal_params_quasi **x_used,
                             struct catacal_diag *diag)
{
	int rc;

	catacal_diag_clear(diag);
	if (!path)
		return catacal_diag_set(diag, CATACAL_E_INVAL, "export: no file name");
	rc = catacal_export_svp_approx(p, x, pa, ap);
	if (rc)
		return catacal_diag_set(diag, rc,
		                        "%s: no single-viewpoint approximation of the calibration: %s",
		                        path, catacal_strerror(rc));
	*x_used = ap->samples > 0 ? x : NULL;
	return CATACAL_OK;
}

int catacal_export_opencv_quasi(const char *path, const struct catacal_params *p,
                                const struct catacal_params_quasi *x,
                                struct catacal_diag *diag)
{
	struct catacal_params pa;
	struct catacal_quasi_approx ap;
	const struct catacal_params_quasi *xu = NULL;
	int rc = approx_for_export(path, p, x, &pa, &ap, &xu, diag);

	return rc ? rc : opencv_impl(path, &pa, xu, &ap, diag);
}

int catacal_export_kalibr_quasi(const char *path, const struct catacal_params *p,
                                const struct catacal_params_quasi *x, const char *rostopic,
                                struct catacal_diag *diag)
{
	struct catacal_params pa;
	struct catacal_quasi_approx ap;
	const struct catacal_params_quasi *xu = NULL;
	int rc = approx_for_export(path, p, x, &pa, &ap, &xu, diag);

	return rc ? rc : kalibr_impl(path, &pa, rostopic, xu, &ap, diag);
}
