/*
 * The joint fit's optional parameters (issue 11 items 2 and 4), measured on the camera of
 * data/modern-640x480.truth (640x480) and the bundled pattern:
 *
 *  1. the pixel aspect as a 9th parameter (catacal_solve_options.fit_aspect), estimated
 *     from the pattern itself: synthetic correspondences (catacal_model_project) with
 *     aspects 1.00 .. 1.05 and Gaussian noise 0.02 .. 0.1 px (the detector's level),
 *     Monte Carlo over seeded trials: bias, spread, reported sd and Cramer-Rao sd of the
 *     aspect, share within 2 reported sd, the residual; its largest correlation; and the
 *     same data fitted with the aspect held at 1;
 *  2. the same on renders (the renderer draws aspect != 1) through the detector;
 *  3. the pattern's two tilts (fit_tilt): a strip tilted by up to 1 degree, the bias of k
 *     and alpha with the tilts held at 0 and fitted, with Cramer-Rao sd and Monte Carlo.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "bench.h"
#include "catacal.h"

#define NE CATACAL_NPARAMS_EXT
#define TRIALS 200
#define DEG (M_PI / 180.0)

static struct catacal_model base;
static struct catacal_pattern pat;

static int exact_points(const struct catacal_model *m, struct catacal_point *pts)
{
	const double rim = 0.98 * catacal_model_asymptote_radius(m), disc = 0.104 * m->alpha;
	int j, i, n = 0;

	for (j = 0; j < pat.vertical_lines; j++)
		for (i = 0; i < pat.horizontal_lines; i++) {
			struct catacal_point *q = &pts[n];
			double du, dv, r;

			q->line = j;
			q->circle = i;
			catacal_pattern_point(&pat, j, i, q->pw);
			if (catacal_model_project(m, q->pw, q->px))
				continue;
			du = q->px[0] - m->u0;
			dv = (q->px[1] - m->v0) / m->aspect;
			r = hypot(du, dv);
			if (r < disc + 2 || r > rim - 2 || q->px[0] < 2 || q->px[0] > 637 ||
			    q->px[1] < 2 || q->px[1] > 477)
				continue;
			n++;
		}
	return n;
}

/* RMS distance between where @p e puts the points and where @p exact has them. */
static double rms_real(const struct catacal_model *e, const struct catacal_point *exact, int n)
{
	double s2 = 0.0, px[2];
	int i;

	for (i = 0; i < n; i++) {
		catacal_model_project(e, exact[i].pw, px);
		s2 += pow(px[0] - exact[i].px[0], 2) + pow(px[1] - exact[i].px[1], 2);
	}
	return sqrt(s2 / n);
}

static int chain(const struct catacal_point *pts, int n, int fit_aspect, int fit_tilt,
                 const double *centre, struct catacal_model *e, struct catacal_calib_report *rep)
{
	struct catacal_calib_options o;

	catacal_calib_options_default(&o);
	o.solve.fit_aspect = fit_aspect;
	o.solve.fit_tilt = fit_tilt;
	catacal_model_default(e);
	if (centre) {
		o.centre = CATACAL_CALIB_CENTRE_GIVEN;
		e->u0 = centre[0];
		e->v0 = centre[1];
	}
	return catacal_calib_solve(pts, n, &o, e, rep, NULL);
}

static void aspect_synthetic(void)
{
	static const double aspects[4] = {1.0, 1.01, 1.03, 1.05}, sigmas[3] = {0.02, 0.05, 0.1};
	static struct catacal_point exact[CATACAL_PATTERN_MAX_POINTS], pts[CATACAL_PATTERN_MAX_POINTS];
	int a, s;

	printf("1. the pixel aspect fitted from the pattern (9 parameters), %d seeded trials per "
	       "row,\n   synthetic correspondences with Gaussian noise; start: square pixels:\n\n",
	       TRIALS);
	printf("| aspect | noise (px) | points | bias | MC sd | reported sd | CRB sd | within 2 sd "
	       "| max corr(aspect, .) | fit RMS (px) | RMS vs real (px) | held at 1 (trial 1): RMS "
	       "(px), k (%%) |\n"
	       "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |\n");
	for (a = 0; a < 4; a++)
		for (s = 0; s < 3; s++) {
			struct catacal_model m = base;
			struct catacal_solve_options so;
			struct catacal_rng r;
			double crb[NE], cov[NE * NE], sum = 0, sum2 = 0, rsd = 0, frms = 0, rreal = 0;
			double maxcorr = 0.0, held_rms = 0.0, held_k = 0.0;
			int n, t, ok = 0, within = 0, i, j;

			m.aspect = aspects[a];
			n = exact_points(&m, exact);
			catacal_solve_options_default(&so);
			so.fit_aspect = 1;
			catacal_solve_covariance_ext(exact, n, &m, &so, sigmas[s], cov, crb);
			catacal_rng_seed(&r, 1000 * a + s + 1);
			for (t = 0; t < TRIALS; t++) {
				struct catacal_model e;
				struct catacal_calib_report rep;
				double d;

				for (i = 0; i < n; i++) {
					pts[i] = exact[i];
					pts[i].px[0] += sigmas[s] * catacal_rng_normal(&r);
					pts[i].px[1] += sigmas[s] * catacal_rng_normal(&r);
				}
				if (chain(pts, n, 1, 0, NULL, &e, &rep))
					continue;
				d = e.aspect - m.aspect;
				sum += d;
				sum2 += d * d;
				rsd += rep.lm.sd_ext[CATACAL_P_ASPECT];
				within += fabs(d) <= 2.0 * rep.lm.sd_ext[CATACAL_P_ASPECT];
				frms += rep.lm.rms_px;
				rreal += rms_real(&e, exact, n);
				for (j = 0; j < CATACAL_NPARAMS; j++) {
					double c = rep.lm.cov_ext[CATACAL_P_ASPECT * NE + j] /
					           (rep.lm.sd_ext[CATACAL_P_ASPECT] * rep.lm.sd_ext[j]);

					if (fabs(c) > fabs(maxcorr))
						maxcorr = c;
				}
				if (t == 0 && chain(pts, n, 0, 0, NULL, &e, &rep) == CATACAL_OK) {
					held_rms = rep.lm.rms_px;
					held_k = 100.0 * (e.k / m.k - 1.0);
				}
				ok++;
			}
			if (!ok) {
				printf("| %.2f | %.2f | %d | failed |\n", aspects[a], sigmas[s], n);
				continue;
			}
			{
				double mean = sum / ok, sd = sqrt(fmax(sum2 / ok - mean * mean, 0.0));

				printf("| %.2f | %.2f | %d | %+.2e | %.2e | %.2e | %.2e | %.1f %% | %+.3f | "
				       "%.4f | %.4f | %.3f, %+.3f |\n",
				       aspects[a], sigmas[s], n, mean, sd, rsd / ok, crb[CATACAL_P_ASPECT],
				       100.0 * within / ok, maxcorr, frms / ok, rreal / ok, held_rms, held_k);
			}
		}
	printf("\n");
}

/* What freeing the aspect (and the tilts) costs the other parameters: their CRB sd. */
static void crb_cost(void)
{
	static const char *const names[8] = {"u0", "v0", "k", "alpha", "dx", "dy", "dz", "psi"};
	static struct catacal_point exact[CATACAL_PATTERN_MAX_POINTS];
	struct catacal_solve_options so;
	double s8[NE], s9[NE], s11[NE], cov[NE * NE];
	int n = exact_points(&base, exact), i;

	catacal_solve_options_default(&so);
	catacal_solve_covariance_ext(exact, n, &base, &so, 0.1, cov, s8);
	so.fit_aspect = 1;
	catacal_solve_covariance_ext(exact, n, &base, &so, 0.1, cov, s9);
	so.fit_tilt = 1;
	catacal_solve_covariance_ext(exact, n, &base, &so, 0.1, cov, s11);
	printf("   Cramer-Rao sd at 0.1 px of the 8 parameters: 8 fitted / + aspect / + aspect "
	       "and tilts (ratio to 8):\n\n| parameter | 8 | 9 | 11 |\n| --- | --- | --- | --- |\n");
	for (i = 0; i < 8; i++)
		printf("| %s | %.4g | %.4g (%.3f) | %.4g (%.3f) |\n", names[i], s8[i], s9[i],
		       s9[i] / s8[i], s11[i], s11[i] / s8[i]);
	printf("| aspect | - | %.3g | %.3g |\n| tilt_x (deg) | - | - | %.4f |\n\n",
	       s9[CATACAL_P_ASPECT], s11[CATACAL_P_ASPECT], s11[CATACAL_P_TILT_X] / DEG);
}

static void aspect_renders(void)
{
	static const double aspects[4] = {1.0, 1.02, 1.03, 1.05};
	static struct catacal_point pts[CATACAL_PATTERN_MAX_POINTS], exact[CATACAL_PATTERN_MAX_POINTS];
	struct catacal_detect_result *det = malloc(sizeof *det);
	int a;

	if (!det)
		return;
	printf("2. renders 640x480 with a pixel aspect (blur 0.7 px, noise 1 gray level), "
	       "detected with the\n   aspect unknown (detector default 1), then the chain with "
	       "the aspect fitted:\n\n");
	printf("| aspect | points | aspect error | reported sd | k (%%) | alpha (%%) | fit RMS "
	       "(px) | rays (deg, mean / max) | held at 1: RMS (px), rays (deg) |\n"
	       "| --- | --- | --- | --- | --- | --- | --- | --- | --- |\n");
	for (a = 0; a < 4; a++) {
		struct catacal_model m = base, e;
		struct catacal_render_options ro;
		struct catacal_calib_report rep;
		struct catacal_ray_error re, rh;
		struct catacal_image img;
		double held = NAN;

		m.aspect = aspects[a];
		catacal_render_options_default(&ro);
		ro.blur_sigma_px = 0.7;
		ro.noise_sigma = 1.0;
		ro.seed = 500 + a;
		(void)exact_points(&m, exact);
		if (catacal_render(&m, &pat, &ro, &img, NULL))
			continue;
		if (catacal_detect_image(&img, &pat, NULL, det, pts, CATACAL_PATTERN_MAX_POINTS)) {
			printf("| %.2f | detection failed | | | | | | | |\n", aspects[a]);
			catacal_image_free(&img);
			continue;
		}
		memset(&rh, 0, sizeof rh);
		if (chain(pts, det->npoints, 0, 0, det->centre, &e, &rep) == CATACAL_OK) {
			held = rep.lm.rms_px;
			catacal_ray_error(&m, &e, 0.104 * m.alpha, 0.0, 40, 180, &rh);
		}
		if (chain(pts, det->npoints, 1, 0, det->centre, &e, &rep)) {
			printf("| %.2f | %d | chain failed | | | | | | |\n", aspects[a], det->npoints);
		} else {

			catacal_ray_error(&m, &e, 0.104 * m.alpha, 0.0, 40, 180, &re);
			printf("| %.2f | %d | %+.2e | %.2e | %+.3f | %+.3f | %.4f | %.4f / %.4f | %.3f, "
			       "%.3f / %.3f |\n",
			       aspects[a], det->npoints, e.aspect - m.aspect,
			       rep.lm.sd_ext[CATACAL_P_ASPECT], 100 * (e.k / m.k - 1),
			       100 * (e.alpha / m.alpha - 1), rep.lm.rms_px, re.mean_deg, re.max_deg,
			       held, rh.mean_deg, rh.max_deg);
			{
				struct catacal_detect_params dp;
				struct catacal_model e2;
				struct catacal_calib_report rep2;

				/* second pass: detect again with the fitted aspect (ellipses, not circles) */
				catacal_detect_params_default(&dp);
				dp.aspect = e.aspect;
				if (catacal_detect_image(&img, &pat, &dp, det, pts, CATACAL_PATTERN_MAX_POINTS) ==
				        CATACAL_OK &&
				    chain(pts, det->npoints, 1, 0, det->centre, &e2, &rep2) == CATACAL_OK)
					printf("| %.2f (2nd pass) | %d | %+.2e | %.2e | %+.3f | %+.3f | %.4f | | |\n",
					       aspects[a], det->npoints, e2.aspect - m.aspect,
					       rep2.lm.sd_ext[CATACAL_P_ASPECT], 100 * (e2.k / m.k - 1),
					       100 * (e2.alpha / m.alpha - 1), rep2.lm.rms_px);
			}
		}
		catacal_image_free(&img);
	}
	free(det);
	printf("\n");
}

static void tilts(void)
{
	static const double mags[4] = {0.25, 0.5, 1.0, 1.0}, azs[4] = {30.0, 120.0, 200.0, 300.0};
	static struct catacal_point exact[CATACAL_PATTERN_MAX_POINTS], pts[CATACAL_PATTERN_MAX_POINTS];
	const double sigma = 0.1;
	int c;

	printf("3. a strip tilted by up to 1 degree (tilt about the axis at azimuth az), exact "
	       "correspondences\n   and %d trials at %.2f px noise; k, alpha errors (%%), tilt "
	       "errors (deg):\n\n",
	       TRIALS, sigma);
	printf("| tilt (deg) | az (deg) | held at 0 (exact): k, alpha, RMS (px) | fitted (exact): "
	       "k, alpha, tilt_x, tilt_y | fitted, MC mean k / sd / CRB | MC mean alpha / sd / "
	       "CRB | MC tilt_x err / sd / CRB (deg) | CRB k, alpha without tilts |\n"
	       "| --- | --- | --- | --- | --- | --- | --- | --- |\n");
	for (c = 0; c < 4; c++) {
		struct catacal_model m = base, e;
		struct catacal_calib_report rep;
		struct catacal_solve_options so;
		struct catacal_rng r;
		double crb[NE], cov[NE * NE], crb8[NE], hk, ha, hr;
		double sk = 0, sk2 = 0, sa = 0, sa2 = 0, st = 0, st2 = 0;
		int n, t, i, ok = 0;

		m.tilt_x = mags[c] * DEG * cos(azs[c] * DEG);
		m.tilt_y = mags[c] * DEG * sin(azs[c] * DEG);
		n = exact_points(&m, exact);
		if (chain(exact, n, 0, 0, NULL, &e, &rep))
			continue;
		hk = 100 * (e.k / m.k - 1);
		ha = 100 * (e.alpha / m.alpha - 1);
		hr = rep.lm.rms_px;
		if (chain(exact, n, 0, 1, NULL, &e, &rep))
			continue;
		printf("| %.2f | %.0f | %+.3f, %+.3f, %.4f | %+.1e, %+.1e, %+.1e, %+.1e |", mags[c],
		       azs[c], hk, ha, hr, 100 * (e.k / m.k - 1), 100 * (e.alpha / m.alpha - 1),
		       (e.tilt_x - m.tilt_x) / DEG, (e.tilt_y - m.tilt_y) / DEG);
		catacal_solve_options_default(&so);
		so.fit_tilt = 1;
		catacal_solve_covariance_ext(exact, n, &m, &so, sigma, cov, crb);
		so.fit_tilt = 0;
		catacal_solve_covariance_ext(exact, n, &m, &so, sigma, cov, crb8);
		catacal_rng_seed(&r, 77 + c);
		for (t = 0; t < TRIALS; t++) {
			double dk, da, dt;

			for (i = 0; i < n; i++) {
				pts[i] = exact[i];
				pts[i].px[0] += sigma * catacal_rng_normal(&r);
				pts[i].px[1] += sigma * catacal_rng_normal(&r);
			}
			if (chain(pts, n, 0, 1, NULL, &e, &rep))
				continue;
			dk = e.k - m.k;
			da = e.alpha - m.alpha;
			dt = (e.tilt_x - m.tilt_x) / DEG;
			sk += dk;
			sk2 += dk * dk;
			sa += da;
			sa2 += da * da;
			st += dt;
			st2 += dt * dt;
			ok++;
		}
		if (ok) {
			double mk = sk / ok, ma = sa / ok, mt = st / ok;

			printf(" %+.4f / %.4f / %.4f | %+.3f / %.3f / %.3f | %+.4f / %.4f / %.4f | %.4f, "
			       "%.3f |\n",
			       mk, sqrt(fmax(sk2 / ok - mk * mk, 0)), crb[CATACAL_P_K], ma,
			       sqrt(fmax(sa2 / ok - ma * ma, 0)), crb[CATACAL_P_ALPHA], mt,
			       sqrt(fmax(st2 / ok - mt * mt, 0)), crb[CATACAL_P_TILT_X] / DEG,
			       crb8[CATACAL_P_K], crb8[CATACAL_P_ALPHA]);
		} else {
			printf(" failed | | | |\n");
		}
	}
	printf("\n(k in units of k, alpha in px for the Monte Carlo columns.)\n\n");
}

static void tilt_renders(void)
{
	static struct catacal_point pts[CATACAL_PATTERN_MAX_POINTS];
	struct catacal_detect_result *det = malloc(sizeof *det);
	static const double mags[3] = {0.0, 0.5, 1.0};
	int c;

	if (!det)
		return;
	printf("4. renders 640x480 of a tilted strip (az 30 deg; blur 0.7 px, noise 1 gray "
	       "level) through the detector:\n\n");
	printf("| tilt (deg) | points | detection RMS vs truth (px) | held: k (%%), alpha (%%), RMS "
	       "(px), rays (deg) | fitted: k (%%), alpha (%%), tilt err (deg), RMS (px), rays (deg) "
	       "|\n| --- | --- | --- | --- | --- |\n");
	for (c = 0; c < 3; c++) {
		struct catacal_model m = base, e;
		struct catacal_render_options ro;
		struct catacal_calib_report rep;
		struct catacal_ray_error re;
		struct catacal_image img;

		m.tilt_x = mags[c] * DEG * cos(30 * DEG);
		m.tilt_y = mags[c] * DEG * sin(30 * DEG);
		catacal_render_options_default(&ro);
		ro.blur_sigma_px = 0.7;
		ro.noise_sigma = 1.0;
		ro.seed = 900 + c;
		if (catacal_render(&m, &pat, &ro, &img, NULL))
			continue;
		if (catacal_detect_image(&img, &pat, NULL, det, pts, CATACAL_PATTERN_MAX_POINTS)) {
			printf("| %.2f | detection failed | | | |\n", mags[c]);
			catacal_image_free(&img);
			continue;
		}
		{
			/* detection error: each detected point against the nearest true crossing */
			struct catacal_truth tr;
			double s2 = 0.0;
			int i, k, cnt = 0;

			if (catacal_truth_make(&m, &pat, &ro, &tr, NULL) == CATACAL_OK) {
				for (i = 0; i < det->npoints; i++) {
					double bd = 3.0;

					for (k = 0; k < tr.npoints; k++)
						if (tr.points[k].visible)
							bd = fmin(bd, hypot(pts[i].px[0] - tr.points[k].px[0],
							                    pts[i].px[1] - tr.points[k].px[1]));
					if (bd < 3.0) {
						s2 += bd * bd;
						cnt++;
					}
				}
				catacal_truth_free(&tr);
			}
			printf("| %.2f | %d | %.4f |", mags[c], det->npoints, cnt ? sqrt(s2 / cnt) : NAN);
		}
		if (chain(pts, det->npoints, 0, 0, det->centre, &e, &rep) == CATACAL_OK) {
			catacal_ray_error(&m, &e, 0.104 * m.alpha, 0.0, 40, 180, &re);
			printf(" %+.3f, %+.3f, %.4f, %.4f / %.4f |", 100 * (e.k / m.k - 1),
			       100 * (e.alpha / m.alpha - 1), rep.lm.rms_px, re.mean_deg, re.max_deg);
		} else {
			printf(" failed |");
		}
		if (chain(pts, det->npoints, 0, 1, det->centre, &e, &rep) == CATACAL_OK) {
			/* the detector's line 0 is arbitrary: compare the tilt's magnitude */
			catacal_ray_error(&m, &e, 0.104 * m.alpha, 0.0, 40, 180, &re);
			printf(" %+.3f, %+.3f, %+.4f, %.4f, %.4f / %.4f |\n", 100 * (e.k / m.k - 1),
			       100 * (e.alpha / m.alpha - 1),
			       (hypot(e.tilt_x, e.tilt_y) - hypot(m.tilt_x, m.tilt_y)) / DEG,
			       rep.lm.rms_px, re.mean_deg, re.max_deg);
		} else {
			printf(" failed |\n");
		}
		catacal_image_free(&img);
	}
	free(det);
	printf("\n");
}

/*
 * The renderer's own tilted strip (catacal_render_options.pattern_tilt, implemented
 * independently of the model's tilts): its truth (nominal points, real pixels) fitted
 * without and with the tilts, and its image through the detector.
 */
static void render_tilt_option(void)
{
	static const double mags[3] = {0.25, 0.5, 1.0};
	static struct catacal_point pts[CATACAL_PATTERN_MAX_POINTS];
	struct catacal_detect_result *det = malloc(sizeof *det);
	int c;

	if (!det)
		return;
	printf("5. the renderer's strip tilt option (about X_w then Y_w, az 30 deg), 640x480: "
	       "exact truth points\n   and the image (blur 0.7 px, noise 1) through the "
	       "detector; rays: mean / max deg:\n\n");
	printf("| tilt (deg) | truth, held: k (%%), alpha (%%), RMS, rays | truth, fitted: k (%%), "
	       "alpha (%%), |tilt| (deg), RMS, rays | image, fitted: k (%%), alpha (%%), RMS, rays "
	       "|\n| --- | --- | --- | --- |\n");
	for (c = 0; c < 3; c++) {
		struct catacal_model m = base, e;
		struct catacal_render_options ro;
		struct catacal_calib_report rep;
		struct catacal_ray_error re;
		struct catacal_truth tr;
		struct catacal_image img;
		int i, n = 0, fit;

		catacal_render_options_default(&ro);
		ro.blur_sigma_px = 0.7;
		ro.noise_sigma = 1.0;
		ro.seed = 950 + c;
		ro.pattern_tilt[0] = mags[c] * DEG * cos(30 * DEG);
		ro.pattern_tilt[1] = mags[c] * DEG * sin(30 * DEG);
		if (catacal_truth_make(&m, &pat, &ro, &tr, NULL))
			continue;
		for (i = 0; i < tr.npoints; i++)
			if (tr.points[i].visible) {
				pts[n].line = tr.points[i].line;
				pts[n].circle = tr.points[i].circle;
				memcpy(pts[n].pw, tr.points[i].pw, sizeof pts[n].pw);
				memcpy(pts[n].px, tr.points[i].px, sizeof pts[n].px);
				n++;
			}
		catacal_truth_free(&tr);
		printf("| %.2f |", mags[c]);
		for (fit = 0; fit < 2; fit++) {
			if (chain(pts, n, 0, fit, NULL, &e, &rep)) {
				printf(" failed |");
				continue;
			}
			catacal_ray_error(&m, &e, 0.104 * m.alpha, 0.0, 40, 180, &re);
			if (fit)
				printf(" %+.4f, %+.4f, %.4f, %.2g px, %.4f / %.4f |", 100 * (e.k / m.k - 1),
				       100 * (e.alpha / m.alpha - 1), hypot(e.tilt_x, e.tilt_y) / DEG,
				       rep.lm.rms_px, re.mean_deg, re.max_deg);
			else
				printf(" %+.3f, %+.3f, %.4f px, %.4f / %.4f |", 100 * (e.k / m.k - 1),
				       100 * (e.alpha / m.alpha - 1), rep.lm.rms_px, re.mean_deg,
				       re.max_deg);
		}
		if (catacal_render(&m, &pat, &ro, &img, NULL) == CATACAL_OK) {
			if (catacal_detect_image(&img, &pat, NULL, det, pts, CATACAL_PATTERN_MAX_POINTS) ==
			        CATACAL_OK &&
			    chain(pts, det->npoints, 0, 1, det->centre, &e, &rep) == CATACAL_OK) {
				catacal_ray_error(&m, &e, 0.104 * m.alpha, 0.0, 40, 180, &re);
				printf(" %+.3f, %+.3f, %.4f px, %.4f / %.4f |\n", 100 * (e.k / m.k - 1),
				       100 * (e.alpha / m.alpha - 1), rep.lm.rms_px, re.mean_deg, re.max_deg);
			} else {
				printf(" failed |\n");
			}
			catacal_image_free(&img);
		} else {
			printf(" render failed |\n");
		}
	}
	free(det);
	printf("\n");
}

int main(void)
{
	struct catacal_truth t;
	char path[512];

	snprintf(path, sizeof path, "%s/data/modern-640x480.truth", CATACAL_TOP);
	if (catacal_truth_read(path, &t, NULL)) {
		fprintf(stderr, "bench_extfit: cannot read %s\n", path);
		return 1;
	}
	base = t.params.model;
	catacal_truth_free(&t);
	snprintf(path, sizeof path, "%s/data/paper.pattern", CATACAL_TOP);
	if (catacal_pattern_read(path, &pat, NULL)) {
		fprintf(stderr, "bench_extfit: cannot read %s\n", path);
		return 1;
	}
	printf("bench_extfit: aspect and pattern tilts in the joint fit; camera of "
	       "data/modern-640x480.truth, pattern data/paper.pattern\n\n");
	aspect_synthetic();
	crb_cost();
	aspect_renders();
	tilts();
	tilt_renders();
	render_tilt_option();
	return 0;
}
