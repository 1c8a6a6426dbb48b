/*
 * The band-centre correction of the circles, which MATCH applies (DESIGN.md 4, "Detection
 * as built"): the radial model of the camera fitted to the circles found.
 */
#include <string.h>

#include "internal.h"
#include "../linalg.h"

/*
 * The band-centre bias. A horizontal line printed between Z - h and Z + h images as a
 * ring between r(Z - h) and r(Z + h); the detector measures its middle, which differs from
 * r(Z) by (r(Z + h) + r(Z - h)) / 2 - r(Z) ~ r'' h^2 / 2 (0.13 px on the top circle of a
 * k = 2.5 mirror filling 95 % of a 480 px image). With Delta_xy = 0 the camera's model
 * gives (DESIGN.md 3) r(Z) = A R / (s sqrt(R^2 + (Z - dz)^2) - (k - 1)(Z - dz)),
 * s = sqrt(k (k - 2)); A, k and dz are fitted to the circles found (Levenberg-Marquardt,
 * numerical derivatives) and the term computed from the fit. Exact projections show the
 * bias recovered to ~1 % from 3 circles. With 2 circles ln r is taken linear in Z.
 */
static double band_model(const double q[3], double R, double z)
{
	double k = q[1], s = cc_sqrt(k * (k - 2.0)), zc = z - q[2];

	return exp(q[0]) * R / (s * cc_sqrt(R * R + zc * zc) - (k - 1.0) * zc);
}

static double band_cost(const double q[3], double R, const double *z, const double *rho, int n)
{
	double ss = 0.0;
	int i;

	if (!(q[1] > 2.02) || !(q[1] < 100.0))
		return -1.0;
	for (i = 0; i < n; i++) {
		double m = band_model(q, R, z[i]) - rho[i];

		if (!cc_isfinite(m))
			return -1.0;
		ss += m * m;
	}
	return ss;
}

static int band_fit(double R, const double *z, const double *rho, int n, double q[3])
{
	double lambda = 1e-3, cost;
	int it, i, j;

	q[1] = 4.0;
	q[2] = z[0] - 3.0;
	q[0] = 0.0;
	q[0] = cc_isfinite(band_model(q, R, z[0])) ? fast_ln(rho[0] / band_model(q, R, z[0])) : 0.0;
	cost = band_cost(q, R, z, rho, n);
	if (cost < 0.0)
		return -1;
	for (it = 0; it < 200; it++) {
		double ata[9] = {0}, atb[3] = {0}, a2[9], st[3], t[3], nc = -1.0;
		int tries;

		for (i = 0; i < n; i++) {
			double row[3], f0 = band_model(q, R, z[i]);

			for (j = 0; j < 3; j++) {
				double qq[3] = {q[0], q[1], q[2]}, d = j == 0 ? 1e-6 : 1e-5;

				qq[j] += d;
				row[j] = (band_model(qq, R, z[i]) - f0) / d;
			}
			catacal__la_accumulate(ata, atb, row, rho[i] - f0, 1.0, 3);
		}
		for (tries = 0; tries < 20; tries++) {
			for (j = 0; j < 9; j++)
				a2[j] = ata[j];
			for (j = 0; j < 3; j++) {
				a2[4 * j] += lambda * (ata[4 * j] > 1e-30 ? ata[4 * j] : 1e-30);
				st[j] = atb[j];
			}
			if (catacal__la_cholesky(a2, 3) == 0) {
				catacal__la_cholesky_solve(a2, 3, st);
				for (j = 0; j < 3; j++)
					t[j] = q[j] + st[j];
				nc = band_cost(t, R, z, rho, n);
				if (nc >= 0.0 && nc <= cost)
					break;
			}
			lambda *= 10.0;
		}
		if (tries == 20)
			break;
		for (j = 0; j < 3; j++)
			q[j] = t[j];
		lambda = lambda * 0.3 > 1e-12 ? lambda * 0.3 : 1e-12;
		if (cost - nc <= 1e-14 * cost + 1e-20)
			break;
		cost = nc;
	}
	return cc_isfinite(q[0]) && q[1] > 2.02 ? 0 : -1;
}

int catacal__detect_band_bias(const struct catacal_pattern *pat, const double *z,
                              const double *rho, int n, double *bias)
{
	double R = 0.5 * pat->diameter_mm, h = 0.5 * pat->line_width_mm, q[3],
	       corr[CATACAL_DETECT_MAX_CIRCLES];
	int i, pass;

	for (i = 0; i < n; i++)
		bias[i] = 0.0;
	if (n == 2) { /* ln r linear in z: r'' = r (ln r')^2 */
		double g = (fast_ln(rho[0]) - fast_ln(rho[1])) / (z[0] - z[1]);

		for (i = 0; i < 2; i++)
			bias[i] = rho[i] * g * g * h * h / 2.0;
		return 0;
	}
	if (n < 2)
		return -1;
	/* fit to the measured radii, then once more to the corrected ones */
	for (i = 0; i < n; i++)
		corr[i] = rho[i];
	for (pass = 0; pass < 2; pass++) {
		double ss = 0.0;

		if (band_fit(R, z, corr, n, q))
			return -1;
		for (i = 0; i < n; i++) {
			double m = band_model(q, R, z[i]);

			ss += (m - corr[i]) * (m - corr[i]);
			bias[i] = 0.5 * (band_model(q, R, z[i] + h) + band_model(q, R, z[i] - h)) - m;
			corr[i] = rho[i] - bias[i];
		}
		/* the model must describe the circles (their radii are good to ~0.05 px) */
		if (cc_sqrt(ss / n) > 0.5) {
			for (i = 0; i < n; i++)
				bias[i] = 0.0;
			return -1;
		}
	}
	for (i = 0; i < n; i++)
		if (!cc_isfinite(bias[i]) || cc_fabs(bias[i]) > 0.02 * rho[i]) {
			for (i = 0; i < n; i++)
				bias[i] = 0.0;
			return -1;
		}
	return 0;
}
