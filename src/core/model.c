/*
 * The hyperbolic catadioptric model (DESIGN.md 3).
 *
 * The paper's eq. (4) has an unspecified sign and a removable 0/0 at r_c = 0, and its
 * eq. (6) returns cot(elevation) where tan is meant. Both are replaced by the forms of
 * DESIGN.md 3, which were verified by ray tracing: the projection divides by
 * s rho - (k - 1) Z, which is positive wherever the point is below the asymptote, and the
 * back-projection never divides by r.
 */
#include "catacal/model.h"

#include "catacal/image.h"
#include "catacal/pattern.h"

#include "cmath.h"

void catacal_model_default(struct catacal_model *m)
{
	m->u0 = 159.84;
	m->v0 = 117.93;
	m->k = 3.92;
	m->alpha = 195.72;
	m->dx = -0.16;
	m->dy = 0.08;
	m->dz = -3.71;
	m->psi = 18.05 * CC_PI / 180.0;
	m->aspect = 1.0;
	m->tilt_x = 0.0;
	m->tilt_y = 0.0;
	m->lens[0] = m->lens[1] = m->lens[2] = m->lens[3] = 0.0;
}

int catacal_model_check(const struct catacal_model *m)
{
	if (!m)
		return CATACAL_E_INVAL;
	if (!cc_isfinite(m->u0) || !cc_isfinite(m->v0) || !cc_isfinite(m->k) ||
	    !cc_isfinite(m->alpha) || !cc_isfinite(m->dx) || !cc_isfinite(m->dy) ||
	    !cc_isfinite(m->dz) || !cc_isfinite(m->psi) || !cc_isfinite(m->aspect))
		return CATACAL_E_MODEL_NONFINITE;
	if (!(m->k > 2.0))
		return CATACAL_E_MODEL_K;
	if (!(m->alpha > 0.0))
		return CATACAL_E_MODEL_ALPHA;
	if (!(m->aspect > 0.0))
		return CATACAL_E_MODEL_ASPECT;
	if (!(cc_fabs(m->lens[0]) <= 10.0) || !(cc_fabs(m->lens[1]) <= 10.0) ||
	    !(cc_fabs(m->lens[2]) <= 1.0) || !(cc_fabs(m->lens[3]) <= 1.0))
		return CATACAL_E_MODEL_LENS;
	return CATACAL_OK;
}

int catacal_model_has_lens(const struct catacal_model *m)
{
	return m->lens[0] != 0.0 || m->lens[1] != 0.0 || m->lens[2] != 0.0 || m->lens[3] != 0.0;
}

void catacal_model_lens_distort(const struct catacal_model *m, double x, double y,
                                double xd[2], double jac[4])
{
	const double k1 = m->lens[CATACAL_LENS_K1], k2 = m->lens[CATACAL_LENS_K2];
	const double p1 = m->lens[CATACAL_LENS_P1], p2 = m->lens[CATACAL_LENS_P2];
	const double r2 = x * x + y * y, rad = 1.0 + r2 * (k1 + r2 * k2);
	const double g = 2.0 * k1 + 4.0 * k2 * r2; /* d rad / d(r^2), times 2 */

	xd[0] = x * rad + 2.0 * p1 * x * y + p2 * (r2 + 2.0 * x * x);
	xd[1] = y * rad + p1 * (r2 + 2.0 * y * y) + 2.0 * p2 * x * y;
	if (jac) {
		jac[0] = rad + g * x * x + 2.0 * p1 * y + 6.0 * p2 * x;
		jac[1] = g * x * y + 2.0 * p1 * x + 2.0 * p2 * y;
		jac[2] = jac[1];
		jac[3] = rad + g * y * y + 6.0 * p1 * y + 2.0 * p2 * x;
	}
}

/* the lens's Jacobian must stay positive: where it is not the image folds over */
#define LENS_MIN_DET 1e-6

int catacal_model_lens_undistort(const struct catacal_model *m, double xd_x, double xd_y,
                                 double x[2])
{
	const double r2 = xd_x * xd_x + xd_y * xd_y;
	const double g = 1.0 + r2 * (m->lens[CATACAL_LENS_K1] + r2 * m->lens[CATACAL_LENS_K2]);
	double a = g > 0.2 ? xd_x / g : xd_x, b = g > 0.2 ? xd_y / g : xd_y, d[2], j[4], det;
	int it;

	x[0] = x[1] = 0.0;
	if (!cc_isfinite(xd_x) || !cc_isfinite(xd_y))
		return CATACAL_E_PIXEL_NONFINITE;
	for (it = 0; it < 50; it++) {
		double da, db;

		catacal_model_lens_distort(m, a, b, d, j);
		det = j[0] * j[3] - j[1] * j[2];
		if (!(det > LENS_MIN_DET))
			return CATACAL_E_LENS_FOLD;
		d[0] -= xd_x;
		d[1] -= xd_y;
		da = (j[3] * d[0] - j[1] * d[1]) / det;
		db = (j[0] * d[1] - j[2] * d[0]) / det;
		a -= da;
		b -= db;
		if (cc_fabs(da) + cc_fabs(db) < 1e-14 * (1.0 + cc_fabs(a) + cc_fabs(b))) {
			catacal_model_lens_distort(m, a, b, d, j);
			if (!(j[0] * j[3] - j[1] * j[2] > LENS_MIN_DET))
				return CATACAL_E_LENS_FOLD;
			x[0] = a;
			x[1] = b;
			return CATACAL_OK;
		}
	}
	return CATACAL_E_LENS_FOLD;
}

/*
 * Physical ranges (catacal/model.h). The reasons:
 * - the centre is where the mirror's axis meets the image: the camera looks along that
 *   axis at the mirror and sees its own reflection there, so it is in the image;
 * - alpha is the camera's focal length in pixels, R / tan(fov / 2) for a diagonal field of
 *   view fov and half diagonal R: rectilinear lenses span about 1 deg (long telephoto) to
 *   150 deg (beyond, a lens is a fisheye, which the pinhole model does not describe);
 * - k: the horizon images at alpha / sqrt(k (k - 2)) px; a k that puts it within one pixel
 *   of the centre describes a mirror whose whole lower hemisphere images inside a pixel,
 *   which nothing can calibrate or use;
 * - the pattern is wrapped on the mirror's glass, so the mirror's axis and its focus are
 *   inside the cylinder: |Delta_xy| < diameter / 2; dz stays in the box the solver searches
 *   (4 pattern sizes around the pattern's heights); and the pattern, where the model puts
 *   it, is seen: at least one crossing projects inside the image.
 */
#define TAN_75_DEG 3.7320508075688772
#define TAN_0_5_DEG 0.0087268677907587893

int catacal_model_limits(int width, int height, const struct catacal_pattern *pattern,
                         struct catacal_model_limits *l)
{
	double half_diag, size, bottom;

	if (!l || width < 1 || height < 1 || width > CATACAL_IMAGE_MAX_DIM ||
	    height > CATACAL_IMAGE_MAX_DIM)
		return CATACAL_E_INVAL;
	/* the fields used here (catacal_pattern_check() itself lives in pattern.c, which builds
	 * of the core that only project, such as the remap cross check, leave out) */
	if (pattern && !(cc_isfinite(pattern->diameter_mm) && pattern->diameter_mm > 0.0 &&
	                 cc_isfinite(pattern->spacing_mm) && pattern->spacing_mm > 0.0 &&
	                 cc_isfinite(pattern->top_z_mm) && pattern->vertical_lines >= 1 &&
	                 pattern->vertical_lines <= 4096 && pattern->horizontal_lines >= 1 &&
	                 pattern->horizontal_lines <= 4096))
		return CATACAL_E_PATTERN;
	half_diag = 0.5 * cc_sqrt((double)width * width + (double)height * height);
	l->width = width;
	l->height = height;
	l->u_min = -0.5;
	l->u_max = width - 0.5;
	l->v_min = -0.5;
	l->v_max = height - 0.5;
	l->alpha_min = half_diag / TAN_75_DEG;
	l->alpha_max = half_diag / TAN_0_5_DEG;
	l->aspect_min = 0.5;
	l->aspect_max = 2.0;
	l->horizon_min_px = 1.0;
	l->has_pattern = pattern != NULL;
	if (pattern) {
		bottom = pattern->top_z_mm - (pattern->horizontal_lines - 1) * pattern->spacing_mm;
		size = (pattern->top_z_mm - bottom) + 0.5 * pattern->diameter_mm;
		l->delta_xy_max_mm = 0.5 * pattern->diameter_mm;
		l->dz_min_mm = bottom - 4.0 * size;
		l->dz_max_mm = pattern->top_z_mm + 4.0 * size;
		l->diameter_mm = pattern->diameter_mm;
		l->top_z_mm = pattern->top_z_mm;
		l->spacing_mm = pattern->spacing_mm;
		l->vertical_lines = pattern->vertical_lines;
		l->horizontal_lines = pattern->horizontal_lines;
	} else {
		l->delta_xy_max_mm = l->dz_min_mm = l->dz_max_mm = 0.0;
		l->diameter_mm = l->top_z_mm = l->spacing_mm = 0.0;
		l->vertical_lines = l->horizontal_lines = 0;
	}
	return CATACAL_OK;
}

static int outside(double x, double lo, double hi)
{
	return !(x >= lo && x <= hi);
}

int catacal_model_plausible(const struct catacal_model *m, const struct catacal_model_limits *l,
                            int *which)
{
	int rc = catacal_model_check(m), w = CATACAL_LIMIT_NONE, i, j;

	if (which)
		*which = CATACAL_LIMIT_NONE;
	if (rc)
		return rc;
	if (!l)
		return CATACAL_E_INVAL;
	if (outside(m->u0, l->u_min, l->u_max))
		w = CATACAL_LIMIT_CENTRE_U;
	else if (outside(m->v0, l->v_min, l->v_max))
		w = CATACAL_LIMIT_CENTRE_V;
	else if (outside(m->aspect, l->aspect_min, l->aspect_max))
		w = CATACAL_LIMIT_ASPECT;
	else if (outside(m->alpha, l->alpha_min, l->alpha_max) ||
	         outside(m->aspect * m->alpha, l->alpha_min, l->alpha_max))
		w = CATACAL_LIMIT_ALPHA;
	else if (!(catacal_model_horizon_radius(m) >= l->horizon_min_px))
		w = CATACAL_LIMIT_HORIZON;
	else if (l->has_pattern && !(m->dx * m->dx + m->dy * m->dy <
	                             l->delta_xy_max_mm * l->delta_xy_max_mm))
		w = CATACAL_LIMIT_DELTA_XY;
	else if (l->has_pattern && outside(m->dz, l->dz_min_mm, l->dz_max_mm))
		w = CATACAL_LIMIT_DZ;
	else if (l->has_pattern) {
		int seen = 0;

		for (i = 0; i < l->horizontal_lines && !seen; i++)
			for (j = 0; j < l->vertical_lines && !seen; j++) {
				double az = 2.0 * CC_PI * j / l->vertical_lines, pw[3], px[2];

				/* crossing (j, i), as catacal_pattern_point() places it */
				pw[0] = 0.5 * l->diameter_mm * cos(az);
				pw[1] = 0.5 * l->diameter_mm * sin(az);
				pw[2] = l->top_z_mm - i * l->spacing_mm;
				if (catacal_model_project(m, pw, px) == CATACAL_OK)
					seen = !outside(px[0], l->u_min, l->u_max) &&
					       !outside(px[1], l->v_min, l->v_max);
			}
		if (!seen)
			w = CATACAL_LIMIT_PATTERN;
	}
	if (which)
		*which = w;
	return w == CATACAL_LIMIT_NONE ? CATACAL_OK : CATACAL_E_MODEL_IMPLAUSIBLE;
}

const char *catacal_model_limit_name(int which)
{
	switch (which) {
	case CATACAL_LIMIT_NONE: return "nothing";
	case CATACAL_LIMIT_CENTRE_U: return "the centre u0 (not inside the image)";
	case CATACAL_LIMIT_CENTRE_V: return "the centre v0 (not inside the image)";
	case CATACAL_LIMIT_ALPHA:
		return "the focal length alpha (not that of a lens with a 1 to 150 degree field of "
		       "view on this image)";
	case CATACAL_LIMIT_ASPECT: return "the pixel aspect (not 0.5 .. 2)";
	case CATACAL_LIMIT_HORIZON:
		return "the mirror parameter k (the horizon would image within 1 px of the centre)";
	case CATACAL_LIMIT_DELTA_XY:
		return "the focus position dx, dy (outside the cylinder the pattern is wrapped on)";
	case CATACAL_LIMIT_DZ: return "the focus height dz (far above or below the pattern)";
	case CATACAL_LIMIT_PATTERN: return "the whole model (the pattern would image outside the image)";
	default: return "an unknown limit";
	}
}

void catacal_model_get_params(const struct catacal_model *m, double p[CATACAL_NPARAMS])
{
	p[CATACAL_P_U0] = m->u0;
	p[CATACAL_P_V0] = m->v0;
	p[CATACAL_P_K] = m->k;
	p[CATACAL_P_ALPHA] = m->alpha;
	p[CATACAL_P_DX] = m->dx;
	p[CATACAL_P_DY] = m->dy;
	p[CATACAL_P_DZ] = m->dz;
	p[CATACAL_P_PSI] = m->psi;
}

void catacal_model_set_params(struct catacal_model *m, const double p[CATACAL_NPARAMS])
{
	m->u0 = p[CATACAL_P_U0];
	m->v0 = p[CATACAL_P_V0];
	m->k = p[CATACAL_P_K];
	m->alpha = p[CATACAL_P_ALPHA];
	m->dx = p[CATACAL_P_DX];
	m->dy = p[CATACAL_P_DY];
	m->dz = p[CATACAL_P_DZ];
	m->psi = p[CATACAL_P_PSI];
}

void catacal_model_get_params_ext(const struct catacal_model *m,
                                  double p[CATACAL_NPARAMS_EXT])
{
	catacal_model_get_params(m, p);
	p[CATACAL_P_ASPECT] = m->aspect;
	p[CATACAL_P_TILT_X] = m->tilt_x;
	p[CATACAL_P_TILT_Y] = m->tilt_y;
}

void catacal_model_set_params_ext(struct catacal_model *m, const double p[CATACAL_NPARAMS_EXT])
{
	catacal_model_set_params(m, p);
	m->aspect = p[CATACAL_P_ASPECT];
	m->tilt_x = p[CATACAL_P_TILT_X];
	m->tilt_y = p[CATACAL_P_TILT_Y];
}

static int tilted(const struct catacal_model *m)
{
	return m->tilt_x != 0.0 || m->tilt_y != 0.0;
}

/* v <- Ry(-tilt_y) Rx(-tilt_x) v (R_w-aligned to R_c), in place */
static void tilt_to_mirror(const struct catacal_model *m, double v[3])
{
	const double cx = cos(m->tilt_x), sx = sin(m->tilt_x);
	const double cy = cos(m->tilt_y), sy = sin(m->tilt_y);
	const double y = cx * v[1] + sx * v[2], z = -sx * v[1] + cx * v[2], x = v[0];

	v[0] = cy * x - sy * z;
	v[1] = y;
	v[2] = sy * x + cy * z;
}

/* v <- Rx(tilt_x) Ry(tilt_y) v (R_c to R_w-aligned), in place */
static void tilt_to_world(const struct catacal_model *m, double v[3])
{
	const double cx = cos(m->tilt_x), sx = sin(m->tilt_x);
	const double cy = cos(m->tilt_y), sy = sin(m->tilt_y);
	const double x = cy * v[0] + sy * v[2], z = -sy * v[0] + cy * v[2], y = v[1];

	v[0] = x;
	v[1] = cx * y - sx * z;
	v[2] = sx * y + cx * z;
}

void catacal_model_world_to_mirror(const struct catacal_model *m, const double pw[3],
                                   double pc[3])
{
	const double c = cos(m->psi), s = sin(m->psi);
	const double x = pw[0] - m->dx, y = pw[1] - m->dy, z = pw[2] - m->dz;

	pc[0] = c * x + s * y;
	pc[1] = -s * x + c * y;
	pc[2] = z;
	if (tilted(m))
		tilt_to_mirror(m, pc);
}

void catacal_model_mirror_to_world(const struct catacal_model *m, const double pc[3],
                                   double pw[3])
{
	const double c = cos(m->psi), s = sin(m->psi);
	double v[3];

	v[0] = pc[0];
	v[1] = pc[1];
	v[2] = pc[2];
	if (tilted(m))
		tilt_to_world(m, v);
	pw[0] = c * v[0] - s * v[1] + m->dx;
	pw[1] = s * v[0] + c * v[1] + m->dy;
	pw[2] = v[2] + m->dz;
}

void catacal_model_dir_to_world(const struct catacal_model *m, const double dc[3],
                                double dw[3])
{
	const double c = cos(m->psi), s = sin(m->psi);
	double v[3];

	v[0] = dc[0];
	v[1] = dc[1];
	v[2] = dc[2];
	if (tilted(m))
		tilt_to_world(m, v);
	dw[0] = c * v[0] - s * v[1];
	dw[1] = s * v[0] + c * v[1];
	dw[2] = v[2];
}

/* The tilts are not checked by catacal_model_check(): every world projection checks them. */
static int tilt_check(const struct catacal_model *m)
{
	const double lim = 0.5 * CC_PI;

	if (!cc_isfinite(m->tilt_x) || !cc_isfinite(m->tilt_y))
		return CATACAL_E_MODEL_NONFINITE;
	if (!(cc_fabs(m->tilt_x) < lim) || !(cc_fabs(m->tilt_y) < lim))
		return CATACAL_E_MODEL_TILT;
	return CATACAL_OK;
}

/*
 * Checks shared by every projection: the point is finite, not at F, and strictly below
 * the asymptote. The test is done on the point scaled to unit max-norm, which leaves the
 * direction (all that matters) unchanged and keeps rho from overflowing.
 */
static int point_check(const struct catacal_model *m, const double pc[3])
{
	double ax, ay, az, big, x, y, z, rho;

	if (!cc_isfinite(pc[0]) || !cc_isfinite(pc[1]) || !cc_isfinite(pc[2]))
		return CATACAL_E_POINT_NONFINITE;
	ax = cc_fabs(pc[0]);
	ay = cc_fabs(pc[1]);
	az = cc_fabs(pc[2]);
	big = ax > ay ? ax : ay;
	big = big > az ? big : az;
	if (big == 0.0)
		return CATACAL_E_POINT_AT_FOCUS;
	x = pc[0] / big;
	y = pc[1] / big;
	z = pc[2] / big;
	rho = cc_sqrt(x * x + y * y + z * z);
	/* Z / rho < sqrt((k - 2) / k), squared on the side where Z > 0 */
	if (z > 0.0 && z * z * m->k >= rho * rho * (m->k - 2.0))
		return CATACAL_E_POINT_ABOVE_ASYMPTOTE;
	return CATACAL_OK;
}

int catacal_model_project_mirror(const struct catacal_model *m, const double pc[3],
                                 double px[2])
{
	double ax, ay, az, big, x, y, z, rho, den;
	int rc;

	px[0] = px[1] = 0.0;
	rc = catacal_model_check(m);
	if (rc)
		return rc;
	if (!pc)
		return CATACAL_E_INVAL;
	rc = point_check(m, pc);
	if (rc)
		return rc;
	ax = cc_fabs(pc[0]);
	ay = cc_fabs(pc[1]);
	az = cc_fabs(pc[2]);
	big = ax > ay ? ax : ay;
	big = big > az ? big : az;
	x = pc[0] / big;
	y = pc[1] / big;
	z = pc[2] / big;
	rho = cc_sqrt(x * x + y * y + z * z);
	den = cc_sqrt(m->k * (m->k - 2.0)) * rho - (m->k - 1.0) * z;
	if (catacal_model_has_lens(m)) {
		double d[2], j[4];

		catacal_model_lens_distort(m, x / den, y / den, d, j);
		if (!(j[0] * j[3] - j[1] * j[2] > LENS_MIN_DET))
			return CATACAL_E_LENS_FOLD;
		px[0] = m->u0 + m->alpha * d[0];
		px[1] = m->v0 + m->aspect * m->alpha * d[1];
		return CATACAL_OK;
	}
	px[0] = m->u0 + m->alpha * x / den;
	px[1] = m->v0 + m->aspect * m->alpha * y / den;
	return CATACAL_OK;
}

int catacal_model_project(const struct catacal_model *m, const double pw[3], double px[2])
{
	double pc[3];
	int rc;

	px[0] = px[1] = 0.0;
	rc = catacal_model_check(m);
	if (rc)
		return rc;
	rc = tilt_check(m);
	if (rc)
		return rc;
	if (!pw)
		return CATACAL_E_INVAL;
	if (!cc_isfinite(pw[0]) || !cc_isfinite(pw[1]) || !cc_isfinite(pw[2]))
		return CATACAL_E_POINT_NONFINITE;
	catacal_model_world_to_mirror(m, pw, pc);
	return catacal_model_project_mirror(m, pc, px);
}

int catacal_model_project_jacobian_ext(const struct catacal_model *m, const double pw[3],
                                       double px[2], double jp[2 * CATACAL_NPARAMS_EXT],
                                       double jx[2 * 3])
{
	enum { NE = CATACAL_NPARAMS_EXT };
	double pc[3], w[3], vv[3], uv[2], jq[2][3], jw[2][3], g[3];
	double c, s, sk, rho, den, a, dden_dk, xn[2], xd[2], jd[4] = {1.0, 0.0, 0.0, 1.0};
	int i, rc, tilt, lens;

	if (jp)
		for (i = 0; i < 2 * NE; i++)
			jp[i] = 0.0;
	if (jx)
		for (i = 0; i < 6; i++)
			jx[i] = 0.0;
	if (px)
		px[0] = px[1] = 0.0;
	rc = catacal_model_project(m, pw, uv);
	if (rc)
		return rc;
	if (px) {
		px[0] = uv[0];
		px[1] = uv[1];
	}
	if (!jp && !jx)
		return CATACAL_OK;

	c = cos(m->psi);
	s = sin(m->psi);
	/* W = Rz(-psi) (P_w - Delta); P_c = T W with T = Ry(-tilt_y) Rx(-tilt_x) */
	w[0] = c * (pw[0] - m->dx) + s * (pw[1] - m->dy);
	w[1] = -s * (pw[0] - m->dx) + c * (pw[1] - m->dy);
	w[2] = pw[2] - m->dz;
	tilt = tilted(m);
	pc[0] = w[0];
	pc[1] = w[1];
	pc[2] = w[2];
	if (tilt)
		tilt_to_mirror(m, pc);
	sk = cc_sqrt(m->k * (m->k - 2.0));
	rho = cc_sqrt(pc[0] * pc[0] + pc[1] * pc[1] + pc[2] * pc[2]);
	den = sk * rho - (m->k - 1.0) * pc[2];
	a = m->alpha / den;

	/* g = grad(den) / den */
	g[0] = sk * pc[0] / rho / den;
	g[1] = sk * pc[1] / rho / den;
	g[2] = (sk * pc[2] / rho - (m->k - 1.0)) / den;
	/* d(u, v)/d(P_c) */
	for (i = 0; i < 3; i++) {
		jq[0][i] = -a * pc[0] * g[i];
		jq[1][i] = -m->aspect * a * pc[1] * g[i];
	}
	jq[0][0] += a;
	jq[1][1] += m->aspect * a;
	/* the lens: (u - u0, (v - v0) / aspect) = alpha D(x, y), x = X / den, y = Y / den, so
	 * d(u, v)/d(P_c) = diag(1, aspect) J_D diag(1, 1 / aspect) jq */
	lens = catacal_model_has_lens(m);
	xn[0] = pc[0] / den;
	xn[1] = pc[1] / den;
	xd[0] = xn[0];
	xd[1] = xn[1];
	if (lens) {
		catacal_model_lens_distort(m, xn[0], xn[1], xd, jd);
		for (i = 0; i < 3; i++) {
			const double q0 = jq[0][i], q1 = jq[1][i] / m->aspect;

			jq[0][i] = jd[0] * q0 + jd[1] * q1;
			jq[1][i] = m->aspect * (jd[2] * q0 + jd[3] * q1);
		}
	}
	/* d(u, v)/dW = jq T: rows of jq times T, i.e. T^T applied to each row */
	for (i = 0; i < 2; i++) {
		jw[i][0] = jq[i][0];
		jw[i][1] = jq[i][1];
		jw[i][2] = jq[i][2];
		if (tilt) {
			const double cx = cos(m->tilt_x), sx = sin(m->tilt_x);
			const double cy = cos(m->tilt_y), sy = sin(m->tilt_y);
			/* T^T = Rx(tilt_x) Ry(tilt_y) */
			const double x = cy * jq[i][0] + sy * jq[i][2], z = -sy * jq[i][0] + cy * jq[i][2];
			const double y = jq[i][1];

			jw[i][0] = x;
			jw[i][1] = cx * y - sx * z;
			jw[i][2] = sx * y + cx * z;
		}
	}

	if (jx) {
		/* d W / d P_w = Rz(-psi) */
		for (i = 0; i < 2; i++) {
			jx[3 * i + 0] = jw[i][0] * c - jw[i][1] * s;
			jx[3 * i + 1] = jw[i][0] * s + jw[i][1] * c;
			jx[3 * i + 2] = jw[i][2];
		}
	}
	if (jp) {
		double *ju = jp, *jv = jp + NE;

		dden_dk = rho * (m->k - 1.0) / sk - pc[2];
		ju[CATACAL_P_U0] = 1.0;
		jv[CATACAL_P_V0] = 1.0;
		/* d(x, y)/dk = -(x, y) dden_dk / den, then through the lens */
		ju[CATACAL_P_K] = -m->alpha * (jd[0] * xn[0] + jd[1] * xn[1]) * dden_dk / den;
		jv[CATACAL_P_K] =
			-m->aspect * m->alpha * (jd[2] * xn[0] + jd[3] * xn[1]) * dden_dk / den;
		ju[CATACAL_P_ALPHA] = xd[0];
		jv[CATACAL_P_ALPHA] = m->aspect * xd[1];
		/* v - v0 = aspect alpha y_d */
		jv[CATACAL_P_ASPECT] = m->alpha * xd[1];
		/* d P_c / d tilt_x = Ry(-tilt_y) (0, V_z, -V_y) with V = Rx(-tilt_x) W;
		 * d P_c / d tilt_y = (-P_cz, 0, P_cx) */
		{
			const double cx = tilt ? cos(m->tilt_x) : 1.0, sx = tilt ? sin(m->tilt_x) : 0.0;
			const double cy = tilt ? cos(m->tilt_y) : 1.0, sy = tilt ? sin(m->tilt_y) : 0.0;
			const double vy = cx * w[1] + sx * w[2], vz = -sx * w[1] + cx * w[2];

			vv[0] = sy * vy;
			vv[1] = vz;
			vv[2] = -cy * vy;
		}
		for (i = 0; i < 2; i++) {
			double *row = jp + i * NE;

			/* d W / d Delta = -Rz(-psi) */
			row[CATACAL_P_DX] = -(jw[i][0] * c - jw[i][1] * s);
			row[CATACAL_P_DY] = -(jw[i][0] * s + jw[i][1] * c);
			row[CATACAL_P_DZ] = -jw[i][2];
			/* d W / d psi = (W_y, -W_x, 0) */
			row[CATACAL_P_PSI] = jw[i][0] * w[1] - jw[i][1] * w[0];
			row[CATACAL_P_TILT_X] = jq[i][0] * vv[0] + jq[i][1] * vv[1] + jq[i][2] * vv[2];
			row[CATACAL_P_TILT_Y] = -jq[i][0] * pc[2] + jq[i][2] * pc[0];
		}
	}
	return CATACAL_OK;
}

int catacal_model_project_jacobian(const struct catacal_model *m, const double pw[3],
                                   double px[2], double jp[2 * CATACAL_NPARAMS],
                                   double jx[2 * 3])
{
	double je[2 * CATACAL_NPARAMS_EXT];
	int i, rc;

	rc = catacal_model_project_jacobian_ext(m, pw, px, jp ? je : NULL, jx);
	if (jp)
		for (i = 0; i < CATACAL_NPARAMS; i++) {
			jp[i] = je[i];
			jp[CATACAL_NPARAMS + i] = je[CATACAL_NPARAMS_EXT + i];
		}
	return rc;
}

int catacal_model_backproject(const struct catacal_model *m, double u, double v, double ray[3])
{
	double mu, mv, r2, sk2, lim2, z, n;
	int rc;

	ray[0] = ray[1] = ray[2] = 0.0;
	rc = catacal_model_check(m);
	if (rc)
		return rc;
	if (!cc_isfinite(u) || !cc_isfinite(v))
		return CATACAL_E_PIXEL_NONFINITE;
	mu = u - m->u0;
	mv = (v - m->v0) / m->aspect;
	if (catacal_model_has_lens(m)) {
		/* to the undistorted normalised coordinates, then back to pixels along u */
		double xn[2];

		rc = catacal_model_lens_undistort(m, mu / m->alpha, mv / m->alpha, xn);
		if (rc)
			return rc;
		mu = m->alpha * xn[0];
		mv = m->alpha * xn[1];
	}
	r2 = mu * mu + mv * mv;
	lim2 = m->alpha * m->alpha * 2.0 / (m->k - 2.0);
	if (!(r2 < lim2))
		return CATACAL_E_PIXEL_BEYOND_ASYMPTOTE;
	/*
	 * z = sqrt(k(k-2)(alpha^2 + r^2)) - (k-1) alpha, rewritten without the cancellation
	 * near the horizon using k(k-2) - (k-1)^2 = -1.
	 */
	sk2 = m->k * (m->k - 2.0);
	z = (sk2 * r2 - m->alpha * m->alpha) /
	    (cc_sqrt(sk2 * (m->alpha * m->alpha + r2)) + (m->k - 1.0) * m->alpha);
	n = cc_sqrt(r2 + z * z);
	ray[0] = mu / n;
	ray[1] = mv / n;
	ray[2] = z / n;
	return CATACAL_OK;
}

int catacal_model_backproject_world(const struct catacal_model *m, double u, double v,
                                    double ray[3])
{
	double rc_ray[3];
	int rc = catacal_model_backproject(m, u, v, rc_ray);

	if (rc) {
		ray[0] = ray[1] = ray[2] = 0.0;
		return rc;
	}
	catacal_model_dir_to_world(m, rc_ray, ray);
	return CATACAL_OK;
}

double catacal_model_horizon_radius(const struct catacal_model *m)
{
	return m->alpha / cc_sqrt(m->k * (m->k - 2.0));
}

double catacal_model_asymptote_radius(const struct catacal_model *m)
{
	return m->alpha * cc_sqrt(2.0 / (m->k - 2.0));
}

int catacal_model_elevation_radius(const struct catacal_model *m, double elev, double *radius)
{
	double se = sin(elev), ce = cos(elev);
	int rc;

	*radius = 0.0;
	rc = catacal_model_check(m);
	if (rc)
		return rc;
	if (!cc_isfinite(elev))
		return CATACAL_E_POINT_NONFINITE;
	if (ce < 0.0)
		return CATACAL_E_INVAL;
	if (se > 0.0 && se * se * m->k >= m->k - 2.0)
		return CATACAL_E_POINT_ABOVE_ASYMPTOTE;
	*radius = m->alpha * ce / (cc_sqrt(m->k * (m->k - 2.0)) - (m->k - 1.0) * se);
	return CATACAL_OK;
}

int catacal_model_to_unified(const struct catacal_model *m, double *xi, double *gamma)
{
	int rc = catacal_model_check(m);

	if (rc)
		return rc;
	*xi = cc_sqrt(m->k * (m->k - 2.0)) / (m->k - 1.0);
	*gamma = m->alpha / (m->k - 1.0);
	return CATACAL_OK;
}

int catacal_model_from_unified(double xi, double gamma, double *k, double *alpha)
{
	double q;

	if (!cc_isfinite(xi) || !(xi > 0.0) || !(xi < 1.0))
		return CATACAL_E_UNIFIED_XI;
	if (!cc_isfinite(gamma) || !(gamma > 0.0))
		return CATACAL_E_UNIFIED_GAMMA;
	q = cc_sqrt((1.0 - xi) * (1.0 + xi));
	*k = 1.0 + 1.0 / q;
	*alpha = gamma / q;
	return CATACAL_OK;
}
