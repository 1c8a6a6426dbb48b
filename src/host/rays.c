/*
 * The angle between the rays of two models over the mirror's field (host).
 *
 * What a user of a calibration gets is rays, not residuals: a model can reproduce every
 * detected point to a few hundredths of a pixel and still send each ray degrees astray
 * (a glass wall, a wrong pattern diameter). This measures it directly: pixels sampled on
 * a polar grid around the reference model's centre, each back-projected through both
 * models in the mirror frame R_c, and the angle between the two directions.
 *
 * R_c is fixed to the camera (+X along +u, +Y along +v, +Z towards the mirror), so the
 * comparison needs neither the pattern's pose nor its labelling (psi is defined modulo
 * 2 pi / N_v): it is the error of the directions an unwarp table would use.
 */
#include <math.h>
#include <stddef.h>

#include "catacal/validate.h"

/* angle between two unit vectors, accurate near 0 (atan2 of |a x b| and a . b) */
static double angle_between(const double a[3], const double b[3])
{
	double c[3] = {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2],
	               a[0] * b[1] - a[1] * b[0]};
	double s = sqrt(c[0] * c[0] + c[1] * c[1] + c[2] * c[2]);
	double d = a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
	return atan2(s, d);
}

int catacal_ray_error(const struct catacal_model *ref, const struct catacal_model *m,
                      double r_min_px, double r_max_px, int rings, int spokes,
                      struct catacal_ray_error *out)
{
	double sum = 0.0;
	int i, j, rc;

	if (out == NULL)
		return CATACAL_E_INVAL;
	out->samples = 0;
	out->failed = 0;
	out->mean_deg = 0.0;
	out->max_deg = 0.0;
	out->worst_u = out->worst_v = 0.0;
	if (ref == NULL || m == NULL || rings < 1 || rings > 10000 || spokes < 1 ||
	    spokes > 10000)
		return CATACAL_E_INVAL;
	if ((rc = catacal_model_check(ref)) != CATACAL_OK ||
	    (rc = catacal_model_check(m)) != CATACAL_OK)
		return rc;
	if (!(r_max_px > 0.0))
		r_max_px = 0.98 * catacal_model_asymptote_radius(ref);
	if (!isfinite(r_min_px) || !isfinite(r_max_px) || r_min_px < 0.0 || r_min_px > r_max_px)
		return CATACAL_E_INVAL;

	for (i = 0; i < rings; i++) {
		/* ring radii at the centres of equal-width annuli */
		double r = r_min_px + (r_max_px - r_min_px) * (i + 0.5) / rings;
		for (j = 0; j < spokes; j++) {
			double a = 2.0 * 3.14159265358979323846 * (j + 0.5) / spokes;
			/* the reference's centre and its aspect: r is a radius along u */
			double u = ref->u0 + r * cos(a), v = ref->v0 + ref->aspect * r * sin(a);
			double ra[3], rb[3], e;
			if (catacal_model_backproject(ref, u, v, ra) != CATACAL_OK ||
			    catacal_model_backproject(m, u, v, rb) != CATACAL_OK) {
				out->failed++;
				continue;
			}
			e = angle_between(ra, rb) * (180.0 / 3.14159265358979323846);
			sum += e;
			if (e > out->max_deg || out->samples == 0) {
				out->max_deg = e;
				out->worst_u = u;
				out->worst_v = v;
			}
			out->samples++;
		}
	}
	if (out->samples > 0)
		out->mean_deg = sum / out->samples;
	return CATACAL_OK;
}
