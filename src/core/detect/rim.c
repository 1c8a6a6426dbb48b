/*
 * The pixel aspect ratio from the image of the mirror rim (the paper's 2.2; issue 5). Not a
 * stage of the pipeline: catacal-calib --aspect rim calls it after a detection.
 */
#include <string.h>

#include "internal.h"
#include "../linalg.h"

#define RIM_RAYS 180
#define RIM_AXIS (25.0 * CC_PI / 180.0)

/*
 * The paper's 2.2: with non-square pixels the mirror's circular rim images as an ellipse
 * whose vertical to horizontal diameter ratio is alpha_v / alpha_u. Along each ray, from
 * the image border inwards, the mount beyond the rim is uniformly dark: the rim is where
 * the ray first climbs out of that dark run by a clear step; its sub-pixel position is
 * the half-way crossing between the levels on both sides.
 */
int catacal_detect_rim_aspect(const struct catacal_image *img, const double centre[2],
                              double r_min, void *ws, size_t ws_bytes,
                              struct catacal_detect_ellipse *rim, double *aspect)
{
	struct ws w;
	struct catacal_detect_ellipse e;
	float prof[PROF_MAX * 8];
	int rc, k, n = 0, axes[2] = {0, 0};

	if (!img || !centre || !aspect || !cc_isfinite(centre[0]) || !cc_isfinite(centre[1]) ||
	    !(r_min >= 0.0))
		return CATACAL_E_INVAL;
	rc = catacal_image_check(img);
	if (rc)
		return rc;
	if (img->format != CATACAL_PIXFMT_GREY8)
		return CATACAL_E_IMAGE_FORMAT;
	rc = catacal__detect_ws_get(img, ws, ws_bytes, &w);
	if (rc)
		return rc;
	for (k = 0; k < RIM_RAYS; k++) {
		double a = TWO_PI * k / RIM_RAYS, ux = cos(a), uy = sin(a), len, mount, inner, mid, t;
		int np, i, j;

		/* the ray from r_min to 1 px inside the border */
		len = 1e30;
		if (ux > 1e-12)
			len = (img->width - 2 - centre[0]) / ux;
		else if (ux < -1e-12)
			len = (1.0 - centre[0]) / ux;
		if (uy > 1e-12 && (img->height - 2 - centre[1]) / uy < len)
			len = (img->height - 2 - centre[1]) / uy;
		else if (uy < -1e-12 && (1.0 - centre[1]) / uy < len)
			len = (1.0 - centre[1]) / uy;
		np = (int)(len - r_min);
		if (np < 24)
			continue;
		if (np > PROF_MAX * 8)
			np = PROF_MAX * 8;
		if (!catacal__detect_profile(img, centre[0], centre[1], ux, uy, len - (np - 1), 1.0, np,
		                             prof))
			continue;
		/* the dark run at the border end: the mount (its level: the outermost samples) */
		mount = 0.0;
		for (i = np - 4; i < np; i++)
			mount += prof[i];
		mount *= 0.25;
		for (j = np - 1; j > 0 && prof[j] < mount + 20.0; j--)
			;
		if (j < 8 || np - 1 - j < 4)
			continue; /* no dark run, or the rim is right at the border */
		inner = 0.0;
		for (i = j - 7; i <= j - 3; i++)
			inner += prof[i];
		inner /= 5.0;
		if (!(inner - mount > 40.0))
			continue; /* no clear step: an occluder or a dark scene inside the rim */
		mid = 0.5 * (inner + mount);
		for (i = j - 3; i < np - 1 && prof[i + 1] >= mid; i++)
			;
		if (i >= np - 1 || !(prof[i] > prof[i + 1]))
			continue;
		t = (len - (np - 1)) + i + (prof[i] - mid) / (prof[i] - prof[i + 1]);
		if (n >= w.scap)
			break;
		w.sxy[2 * n] = (float)(centre[0] + t * ux);
		w.sxy[2 * n + 1] = (float)(centre[1] + t * uy);
		/* near the axes (within 25 deg): what the diameters along u and v rest on */
		if (cc_fabs(angle_diff(a, 0.0)) < RIM_AXIS || cc_fabs(angle_diff(a, CC_PI)) < RIM_AXIS)
			axes[0]++;
		if (cc_fabs(angle_diff(a, 0.5 * CC_PI)) < RIM_AXIS ||
		    cc_fabs(angle_diff(a, 1.5 * CC_PI)) < RIM_AXIS)
			axes[1]++;
		n++;
	}
	if (n < RIM_RAYS / 4 || axes[0] < 4 || axes[1] < 4)
		return CATACAL_E_DETECT_RIM;
	memset(&e, 0, sizeof e);
	if (catacal_detect_fit_ellipse(w.sxy, n, NULL, 3.0, 0.0, w.scratch, &e, w.skeep) ||
	    e.inliers < RIM_RAYS / 4)
		return CATACAL_E_DETECT_RIM;
	e.samples = n;
	e.index = -1;
	/* half-height / half-width of (x - c)^T M (x - c) = 1 is sqrt(M11 / M22) */
	*aspect = cc_sqrt(e.m[0] / e.m[2]);
	if (rim)
		*rim = e;
	return CATACAL_OK;
}
