/*
 * The quasi-central model (issue 11 item 3, catacal/quasi.h) on the renderer's traced
 * truth: a 640x480 camera of the paper's mirror (alpha 391.4 px, k 3.92, c 30 mm), the
 * default pattern, mirrors tilted 0.25 .. 1.5 deg about F (random azimuth), optionally
 * a lateral pinhole offset. The correspondences are the truth file's real crossings
 * (catacal_truth_make, traced) plus Gaussian noise of SIGMA px; the chain
 * (catacal_calib_solve, single viewpoint) then catacal_quasi_fit (tilt free; with
 * --pinhole also the lateral offset).
 *
 * Tables: the residual against the real (noise-free) crossings of the SVP and of the kept
 * fit, the F-test's decision, the tilt's error against the truth with its Cramer-Rao sd,
 * the centre's and k's, the ray angle against the traced truth over the field (rings from
 * 0.15 to 0.9 of the asymptote radius), and the time of the extended fit and of one
 * projection against the single-viewpoint one.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "bench.h"
#include "catacal.h"
/* the scenes shared with the tests (a benchmark is one file: their source included) */
#include "quasi_scenes.c"

#define DEG (M_PI / 180.0)

static double sigma = 0.02;

/* what the next scenes add (run_row's callers set them): a tilted strip (deg, towards a
   random azimuth) fitted by the pattern's tilts, and a camera lens given as input */
static double strip_deg;
static double lens_in[4];
static int fit_strip;

/* CPU time of this process: the machine may be shared (wall time is printed too) */
static double cpu_now(void)
{
	struct timespec ts;

	clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
	return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

struct scene {
	struct catacal_quasi truth;
	struct catacal_truth t;
	struct catacal_point *pts, *exact;
	int n;
};

static int scene_make(double tilt, double az, double pin, double paz, uint64_t seed,
                      struct scene *s)
{
	struct catacal_render_options o;
	struct catacal_pattern p;
	struct catacal_diag dg;

	catacal_pattern_default(&p);
	s->truth = qs_camera();
	qs_render_opts(&o, tilt, az, pin * cos(paz), pin * sin(paz));
	/* the strip's tilt towards the pinhole's (random) azimuth */
	o.pattern_tilt[0] = strip_deg * DEG * cos(paz);
	o.pattern_tilt[1] = strip_deg * DEG * sin(paz);
	memcpy(s->truth.m.lens, lens_in, sizeof lens_in);
	o.lens_k1 = lens_in[0];
	o.lens_k2 = lens_in[1];
	o.lens_p1 = lens_in[2];
	o.lens_p2 = lens_in[3];
	if (catacal_truth_make(&s->truth.m, &p, &o, &s->t, &dg) != CATACAL_OK) {
		fprintf(stderr, "truth: %s\n", dg.msg);
		return -1;
	}
	qs_quasi_of_render(&s->truth.m, &o, &s->truth);
	s->pts = malloc((size_t)s->t.npoints * sizeof *s->pts);
	s->exact = malloc((size_t)s->t.npoints * sizeof *s->exact);
	if (!s->pts || !s->exact)
		return -1;
	s->n = qs_truth_points(&s->t, sigma, seed, s->pts, s->exact);
	return 0;
}

static void scene_free(struct scene *s)
{
	free(s->pts);
	free(s->exact);
	catacal_truth_free(&s->t);
}

/* RMS against the real crossings */
static double rms_real(const struct scene *s, const struct catacal_quasi *q)
{
	double acc = 0.0, px[2];
	int i;

	for (i = 0; i < s->n; i++) {
		if (catacal_quasi_project(q, s->exact[i].pw, px) != CATACAL_OK)
			return NAN;
		acc += pow(px[0] - s->exact[i].px[0], 2) + pow(px[1] - s->exact[i].px[1], 2);
	}
	return sqrt(acc / (2.0 * s->n));
}

/* angle (deg) between the rays of q and of the truth over the field: mean and max */
static void ray_error(const struct scene *s, const struct catacal_quasi *q, double *mean,
                      double *max)
{
	const struct catacal_quasi *t = &s->truth;
	double ar = catacal_model_asymptote_radius(&t->m), acc = 0.0;
	int i, j, n = 0;

	*max = 0.0;
	for (i = 0; i < 20; i++)
		for (j = 0; j < 64; j++) {
			double r = ar * (0.15 + 0.75 * i / 19.0), th = 2.0 * M_PI * j / 64.0;
			double u = t->m.u0 + r * cos(th), v = t->m.v0 + r * sin(th);
			double o0[3], d0[3], o1[3], d1[3], c, a;

			if (catacal_quasi_backproject(t, u, v, o0, d0) != CATACAL_OK ||
			    catacal_quasi_backproject(q, u, v, o1, d1) != CATACAL_OK)
				continue;
			c = d0[0] * d1[0] + d0[1] * d1[1] + d0[2] * d1[2];
			a = atan2(sqrt(fmax(0.0, 1.0 - c * c)), c) / DEG;
			acc += a;
			*max = fmax(*max, a);
			n++;
		}
	*mean = n ? acc / n : NAN;
}

struct row {
	int n, kept, fails;
	double svp_rms, ext_rms, tilt_err, tilt_sd, tilt_z, u0_z, k_z, pin_err, pin_sd;
	double ray_svp, ray_svp_max, ray_ext, ray_ext_max, ms;
	double strip_err, strip_sd; /* fit_strip: | |strip tilt found| - strip_deg |, its sd */
};

static void run_row(double tilt_deg, double pin, int fit_pin, int trials, uint64_t seed,
                    struct row *r)
{
	struct catacal_rng rng;
	int k;

	memset(r, 0, sizeof *r);
	catacal_rng_seed(&rng, seed);
	for (k = 0; k < trials; k++) {
		struct scene s;
		struct catacal_calib_options co;
		struct catacal_quasi_fit_options fo;
		struct catacal_quasi_fit_report fr;
		struct catacal_quasi q;
		struct catacal_model m;
		struct catacal_diag dg;
		double az = catacal_rng_range(&rng, -M_PI, M_PI), paz = catacal_rng_range(&rng, -M_PI, M_PI);
		double t0, mean, max, e0, e1, z;

		if (scene_make(tilt_deg * DEG, az, pin, paz, seed * 1000 + (uint64_t)k, &s)) {
			r->fails++;
			continue;
		}
		catacal_calib_options_default(&co);
		catacal_model_default(&m);
		memcpy(m.lens, lens_in, sizeof lens_in); /* the lens given (a fixed input) */
		if (catacal_calib_solve(s.pts, s.n, &co, &m, NULL, &dg) != CATACAL_OK) {
			r->fails++;
			scene_free(&s);
			continue;
		}
		catacal_quasi_from_model(&q, &m, s.truth.c_mm);
		r->svp_rms += rms_real(&s, &q);
		ray_error(&s, &q, &mean, &max);
		r->ray_svp += mean;
		r->ray_svp_max = fmax(r->ray_svp_max, max);
		catacal_quasi_fit_options_default(&fo);
		fo.fit_pinhole = fit_pin;
		fo.fit_pattern_tilt = fit_strip;
		t0 = cpu_now();
		if (catacal_quasi_fit(s.pts, s.n, &fo, &q, &fr) != CATACAL_OK) {
			r->fails++;
			scene_free(&s);
			continue;
		}
		r->ms += 1e3 * (cpu_now() - t0);
		r->kept += fr.keep;
		r->ext_rms += rms_real(&s, &q);
		ray_error(&s, &q, &mean, &max);
		r->ray_ext += mean;
		r->ray_ext_max = fmax(r->ray_ext_max, max);
		if (fit_strip) {
			r->strip_err += fabs(hypot(q.m.tilt_x, q.m.tilt_y) / DEG - strip_deg);
			r->strip_sd += hypot(fr.sd[CATACAL_P_TILT_X], fr.sd[CATACAL_P_TILT_Y]) /
			               sqrt(2.0) / DEG;
		}
		/* the extended fit's errors (also when the test dropped it: the report's sd) */
		e0 = q.tilt[0] - s.truth.tilt[0];
		e1 = q.tilt[1] - s.truth.tilt[1];
		r->tilt_err += hypot(e0, e1) / DEG;
		r->tilt_sd += hypot(fr.sd[CATACAL_Q_TILT_X], fr.sd[CATACAL_Q_TILT_Y]) / sqrt(2.0) / DEG;
		if (fr.keep) {
			z = fmax(fabs(e0) / fr.sd[CATACAL_Q_TILT_X], fabs(e1) / fr.sd[CATACAL_Q_TILT_Y]);
			r->tilt_z = fmax(r->tilt_z, z);
			r->u0_z = fmax(r->u0_z, fmax(fabs(q.m.u0 - s.truth.m.u0) / fr.sd[CATACAL_P_U0],
			                             fabs(q.m.v0 - s.truth.m.v0) / fr.sd[CATACAL_P_V0]));
			r->k_z = fmax(r->k_z, fabs(q.m.k - s.truth.m.k) / fr.sd[CATACAL_P_K]);
			if (fit_pin) {
				r->pin_err += hypot(q.pinhole[0] - s.truth.pinhole[0],
				                    q.pinhole[1] - s.truth.pinhole[1]);
				r->pin_sd += hypot(fr.sd[CATACAL_Q_PIN_X], fr.sd[CATACAL_Q_PIN_Y]) / sqrt(2.0);
			}
		}
		r->n++;
		scene_free(&s);
	}
	if (r->n) {
		r->svp_rms /= r->n;
		r->ext_rms /= r->n;
		r->ray_svp /= r->n;
		r->ray_ext /= r->n;
		r->tilt_err /= r->n;
		r->tilt_sd /= r->n;
		r->ms /= r->n;
		r->strip_err /= r->n;
		r->strip_sd /= r->n;
		if (r->kept) {
			r->pin_err /= r->kept;
			r->pin_sd /= r->kept;
		}
	}
}

static void print_head(void)
{
	printf("| tilt deg | pin mm | fit | N | SVP rms px | kept rms px | kept %% | |tilt err| deg | "
	       "CR sd deg | max err/sd tilt | u0,v0 | k | ray SVP mean/max deg | "
	       "ray kept mean/max deg | fit ms CPU |\n");
	printf("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n");
}

static void print_row(double tilt, double pin, int fit_pin, const struct row *r)
{
	char what[96];

	snprintf(what, sizeof what, "%s%s", fit_pin ? "tilt+pin" : "tilt",
	         fit_strip ? "+strip" : "");
	if (strip_deg > 0.0)
		snprintf(what + strlen(what), sizeof what - strlen(what), " (strip %.2f deg)",
		         strip_deg);
	if (lens_in[0] != 0.0 || lens_in[1] != 0.0 || lens_in[2] != 0.0 || lens_in[3] != 0.0)
		snprintf(what + strlen(what), sizeof what - strlen(what),
		         " (lens %+.2f %+.2f %+.3f %+.3f given)", lens_in[0], lens_in[1], lens_in[2],
		         lens_in[3]);
	printf("| %.2f | %.2f | %s | %d | %.4f | %.4f | %.0f | %.4f | %.4f | %.2f | %.2f | %.2f | "
	       "%.4f / %.4f | %.4f / %.4f | %.1f |",
	       tilt, pin, what, r->n, r->svp_rms, r->ext_rms,
	       r->n ? 100.0 * r->kept / r->n : 0.0, r->tilt_err, r->tilt_sd, r->tilt_z, r->u0_z,
	       r->k_z, r->ray_svp, r->ray_svp_max, r->ray_ext, r->ray_ext_max, r->ms);
	if (fit_pin)
		printf(" pin err %.4f mm, CR sd %.4f mm |", r->pin_err, r->pin_sd);
	if (fit_strip)
		printf(" strip tilt err %.4f deg, CR sd %.4f deg |", r->strip_err, r->strip_sd);
	if (r->fails)
		printf(" (%d failed)", r->fails);
	printf("\n");
}

/* the time of one extended fit and of one projection */
static void timing(void)
{
	struct scene s;
	struct catacal_calib_options co;
	struct catacal_quasi_fit_options fo;
	struct catacal_quasi_fit_report fr;
	struct catacal_quasi q0, q;
	struct catacal_model m;
	struct catacal_diag dg;
	double t[15], w[15], px[2], t0, w0, svp, qua, acc = 0.0;
	int k, i, reps = 200;

	if (scene_make(1.0 * DEG, 0.7, 0.0, 0.0, 7, &s))
		return;
	catacal_calib_options_default(&co);
	catacal_model_default(&m);
	if (catacal_calib_solve(s.pts, s.n, &co, &m, NULL, &dg) != CATACAL_OK)
		return;
	catacal_quasi_from_model(&q0, &m, 30.0);
	catacal_quasi_fit_options_default(&fo);
	for (k = 0; k < 15; k++) {
		q = q0;
		t0 = cpu_now();
		w0 = bench_now();
		catacal_quasi_fit(s.pts, s.n, &fo, &q, &fr);
		t[k] = cpu_now() - t0;
		w[k] = bench_now() - w0;
	}
	printf("\nextended calibration (catacal_quasi_fit, tilt free, %d points, 640x480, from the "
	       "SVP solution; SVP refit + extended fit + F-test): median %.1f ms CPU (%.1f ms wall) "
	       "over 15 runs, %d LM iterations in all\n",
	       s.n, 1e3 * bench_median(t, 15), 1e3 * bench_median(w, 15), fr.iterations);
	q = q0;
	q.tilt[0] = 0.01;
	q.tilt[1] = -0.01;
	for (k = 0; k < 5; k++) {
		t0 = cpu_now();
		for (i = 0; i < reps * s.n; i++) {
			catacal_model_project(&q.m, s.pts[i % s.n].pw, px);
			acc += px[0];
		}
		t[k] = cpu_now() - t0;
	}
	svp = bench_median(t, 5) / (reps * s.n);
	for (k = 0; k < 5; k++) {
		t0 = cpu_now();
		for (i = 0; i < reps * s.n; i++) {
			catacal_quasi_project(&q, s.pts[i % s.n].pw, px);
			acc += px[0];
		}
		t[k] = cpu_now() - t0;
	}
	qua = bench_median(t, 5) / (reps * s.n);
	bench_sink = acc;
	printf("projection of a pattern point (CPU time): SVP %.1f ns, quasi-central (tilt 0.81 deg) %.1f ns, "
	       "ratio %.1f\n",
	       1e9 * svp, 1e9 * qua, qua / svp);
	/* the same through a camera lens given (radtan k1 -0.1, k2 0.03, p1 0.002, p2 -0.001) */
	q.m.lens[0] = -0.1;
	q.m.lens[1] = 0.03;
	q.m.lens[2] = 0.002;
	q.m.lens[3] = -0.001;
	for (k = 0; k < 5; k++) {
		t0 = cpu_now();
		for (i = 0; i < reps * s.n; i++) {
			catacal_model_project(&q.m, s.pts[i % s.n].pw, px);
			acc += px[0];
		}
		t[k] = cpu_now() - t0;
	}
	svp = bench_median(t, 5) / (reps * s.n);
	for (k = 0; k < 5; k++) {
		t0 = cpu_now();
		for (i = 0; i < reps * s.n; i++) {
			catacal_quasi_project(&q, s.pts[i % s.n].pw, px);
			acc += px[0];
		}
		t[k] = cpu_now() - t0;
	}
	qua = bench_median(t, 5) / (reps * s.n);
	bench_sink = acc;
	printf("the same with a camera lens given: SVP %.1f ns, quasi-central %.1f ns, ratio %.1f\n",
	       1e9 * svp, 1e9 * qua, qua / svp);
	scene_free(&s);
}

/* ---- the single-viewpoint approximation (the exports) -------------------------------- */

static void approx_table(void)
{
	static const double tilts[] = {0.25, 0.5, 1.0, 1.5, 0.0, 1.0};
	static const double pins[] = {0.0, 0.0, 0.0, 0.0, 0.5, 0.5};
	int i;

	printf("\nbest single-viewpoint approximation for points at infinity (the OpenCV / Kalibr "
	       "exports, catacal_quasi_svp_approx: u0, v0, k, alpha, the frame's rotation and the lens's k1, p1, p2), "
	       "against the extended model over 0.15 .. 0.9 of the asymptote radius\n\n");
	printf("| tilt deg | pin mm | RMS px | max px | max ray angle deg | frame tilt deg |\n"
	       "|---|---|---|---|---|---|\n");
	for (i = 0; i < 6; i++) {
		struct catacal_quasi q = qs_camera();
		struct catacal_quasi_approx ap;
		struct catacal_model m;

		q.tilt[0] = -tilts[i] * DEG * sin(0.7);
		q.tilt[1] = tilts[i] * DEG * cos(0.7);
		q.pinhole[0] = pins[i];
		if (catacal_quasi_svp_approx(&q, 0.0, 0.0, &m, &ap) != CATACAL_OK) {
			printf("| %.2f | %.2f | failed |\n", tilts[i], pins[i]);
			continue;
		}
		printf("| %.2f | %.2f | %.4f | %.4f | %.4f | %.4f |\n", tilts[i], pins[i], ap.rms_px,
		       ap.max_px, ap.max_deg, hypot(ap.frame_tilt[0], ap.frame_tilt[1]) / DEG);
	}
}

/* ---- tables from the extended model against the ray-traced truth --------------------- */

static void lut_table(void)
{
	static const double scenes[][3] = {{0.5, 0.0, 0.0}, {1.0, 0.0, 0.0}, {1.5, 0.0, 0.0},
	                                   {1.0, 0.5, 0.0}};
	struct catacal_pattern p;
	size_t s;
	int kind;

	catacal_pattern_default(&p);
	printf("\ntables from the extended model (catacal_quasi_lut_build; 640x480 source, disc "
	       "40 px) against the ray-traced truth (catacal_render_ray, Gauss-Newton on its rays; "
	       "every 3rd row and column), entries decoded (1/64 px steps); the single-viewpoint "
	       "table of the same camera for comparison; build times CPU\n\n");
	printf("| tilt deg | pin mm | view | size | valid sampled | ext mean / max px | "
	       "SVP table mean / max px | build ext ms | build SVP ms |\n"
	       "|---|---|---|---|---|---|---|---|---|\n");
	for (s = 0; s < sizeof scenes / sizeof scenes[0]; s++) {
		struct catacal_render_options o;
		struct catacal_quasi q = qs_camera();
		struct catacal_lut_source src;

		catacal_render_options_default(&o);
		o.width = 640;
		o.height = 480;
		o.mirror_c_mm = q.c_mm;
		o.mirror_tilt = scenes[s][0] * DEG;
		o.mirror_tilt_azimuth = 0.9;
		o.pinhole_offset_mm[0] = scenes[s][1];
		q.tilt[0] = -o.mirror_tilt * sin(0.9);
		q.tilt[1] = o.mirror_tilt * cos(0.9);
		q.pinhole[0] = scenes[s][1];
		catacal_lut_source_default(&src, 640, 480);
		src.disc_radius_px = 40.0;
		for (kind = 0; kind < 3; kind++) {
			struct catacal_view v;
			struct catacal_lut lut, svp;
			uint32_t *ent, *ent2;
			double sum = 0.0, mx = 0.0, ssum = 0.0, smx = 0.0, t0, te, ts;
			int w, h, x, y, n = 0, ns = 0;

			memset(&v, 0, sizeof v);
			if (kind == 0) {
				v.kind = CATACAL_VIEW_PANO;
				catacal_view_pano_default(&v.u.pano);
			} else if (kind == 1) {
				v.kind = CATACAL_VIEW_PERSPECTIVE;
				catacal_view_perspective_default(&v.u.perspective);
				v.u.perspective.pitch = -30.0 * DEG;
			} else {
				v.kind = CATACAL_VIEW_GROUND;
				catacal_view_ground_default(&v.u.ground);
				v.u.ground.camera_height_mm = 120.0;
				v.u.ground.extent_mm = 800.0;
				v.u.ground.mm_per_px = 2.0;
			}
			catacal_view_size(&v, &w, &h);
			ent = malloc((size_t)w * (size_t)h * 4);
			ent2 = malloc((size_t)w * (size_t)h * 4);
			if (!ent || !ent2)
				return;
			t0 = cpu_now();
			if (catacal_quasi_lut_build(&q, &src, &v, ent, (size_t)w * h * 4, &lut) != CATACAL_OK)
				return;
			te = cpu_now() - t0;
			t0 = cpu_now();
			catacal_lut_build(&q.m, &src, &v, ent2, (size_t)w * h * 4, &svp);
			ts = cpu_now() - t0;
			for (y = 0; y < h; y += 3)
				for (x = 0; x < w; x += 3) {
					double t[3], px[2], tp[2], nn, e;
					size_t i = (size_t)y * (size_t)w + (size_t)x;

					if (!catacal_lut_decode(&lut, ent[i], px))
						continue;
					catacal_view_ray(&v, x, y, t);
					if (kind < 2) {
						nn = sqrt(t[0] * t[0] + t[1] * t[1] + t[2] * t[2]);
						t[0] /= nn;
						t[1] /= nn;
						t[2] /= nn;
					}
					tp[0] = px[0];
					tp[1] = px[1];
					if (qs_render_pixel(&q, &p, &o, t, kind == 2, tp))
						continue;
					e = hypot(px[0] - tp[0], px[1] - tp[1]);
					sum += e;
					mx = fmax(mx, e);
					n++;
					if (catacal_lut_decode(&svp, ent2[i], px)) {
						e = hypot(px[0] - tp[0], px[1] - tp[1]);
						ssum += e;
						smx = fmax(smx, e);
						ns++;
					}
				}
			printf("| %.2f | %.2f | %s | %dx%d | %d | %.4f / %.4f | %.3f / %.3f | %.0f | %.1f |\n",
			       scenes[s][0], scenes[s][1], catacal_view_kind_name(v.kind), w, h, n,
			       n ? sum / n : NAN, mx, ns ? ssum / ns : NAN, smx, 1e3 * te, 1e3 * ts);
			free(ent);
			free(ent2);
		}
	}
}

/* ---- the whole chain on a 640x480 render with the extension ---------------------------- */

static void chain_timing(void)
{
	static const double tilts[2] = {0.0, 1.0};
	struct catacal_pattern p;
	int t, probe;

	catacal_pattern_default(&p);
	printf("\nthe chain on 640x480 renders (catacal_calibrate_image: detection, solver, the "
	       "extended fit with the detector's independent errors, acceptance; no "
	       "cross-validation or jackknife), CPU ms, median of 5:\n\n"
	       "| mirror tilt deg | lens probe | detect | solve (with the extended fit) | accept | "
	       "model | verdict |\n|---|---|---|---|---|---|---|\n");
	for (t = 0; t < 2; t++)
		for (probe = 0; probe < 2; probe++) {
			struct catacal_render_options o;
			struct catacal_chain_options co;
			struct catacal_quasi q = qs_camera();
			struct catacal_image img;
			struct catacal_diag dg;
			double ts[3][5];
			int k, rc = -1, kept = 0;

			catacal_render_options_default(&o);
			o.width = 640;
			o.height = 480;
			o.blur_sigma_px = 0.7;
			o.noise_sigma = 1.0;
			o.mirror_c_mm = 30.0;
			o.mirror_tilt = tilts[t] * DEG;
			o.mirror_tilt_azimuth = 0.7;
			if (catacal_render(&q.m, &p, &o, &img, &dg) != CATACAL_OK)
				return;
			catacal_chain_options_default(&co);
			co.xval_reps = 0;
			co.jackknife = 0;
			co.mirror_c_mm = 30.0;
			co.lens_probe = probe;
			for (k = 0; k < 5; k++) {
				struct catacal_chain *c = catacal_chain_new();
				double t0;

				if (!c)
					return;
				t0 = cpu_now();
				catacal_chain_detect(c, &img, &p, &co, &dg);
				ts[0][k] = cpu_now() - t0;
				t0 = cpu_now();
				catacal_chain_solve(c, &co, &dg);
				ts[1][k] = cpu_now() - t0;
				t0 = cpu_now();
				rc = catacal_chain_accept(c, &co, 640, 480, &p);
				ts[2][k] = cpu_now() - t0;
				kept = c->quasi_kept;
				catacal_chain_free(c);
			}
			printf("| %.1f | %s | %.1f | %.1f | %.1f | %s | %s |\n", tilts[t],
			       probe ? "on" : "off", 1e3 * bench_median(ts[0], 5),
			       1e3 * bench_median(ts[1], 5), 1e3 * bench_median(ts[2], 5),
			       kept ? "quasi-central" : "single-viewpoint",
			       rc == CATACAL_OK ? "accepted" : catacal_strerror(rc));
			catacal_image_free(&img);
		}
}

/* ---- detected crossings of a tilted mirror against the real ones ----------------------- */

static void detector_table(void)
{
	static const double tilts[5] = {0.0, 0.25, 0.5, 1.0, 1.5};
	struct catacal_pattern p;
	int t;

	catacal_pattern_default(&p);
	printf("\ndetected crossings of a tilted mirror (640x480 renders, blur 0.7 px, noise 1 gray "
	       "level, azimuth 0.7 rad) against the render's real crossings (nearest within 1 px), "
	       "and the chain with the extension (--mirror-tilt 30): the extended fit's residual "
	       "in units of the detector's predicted noise, the verdict\n\n"
	       "| mirror tilt deg | points | detected - real RMS px | max px | SVP fit ratio | "
	       "extended fit ratio | tilt found deg | verdict |\n|---|---|---|---|---|---|---|---|\n");
	for (t = 0; t < 5; t++) {
		struct catacal_render_options o;
		struct catacal_chain_options co;
		struct catacal_quasi q = qs_camera();
		struct catacal_image img;
		struct catacal_truth tr;
		struct catacal_diag dg;
		struct catacal_chain *c;
		double acc = 0.0, mx = 0.0;
		int i, k, n = 0, rc;

		catacal_render_options_default(&o);
		o.width = 640;
		o.height = 480;
		o.blur_sigma_px = 0.7;
		o.noise_sigma = 1.0;
		o.mirror_c_mm = 30.0;
		o.mirror_tilt = tilts[t] * DEG;
		o.mirror_tilt_azimuth = 0.7;
		if (catacal_render(&q.m, &p, &o, &img, &dg) != CATACAL_OK ||
		    catacal_truth_make(&q.m, &p, &o, &tr, &dg) != CATACAL_OK)
			return;
		catacal_chain_options_default(&co);
		co.xval_reps = 0;
		co.jackknife = 0;
		co.lens_probe = 0;
		co.mirror_c_mm = 30.0;
		rc = catacal_calibrate_image(&img, &p, &co, &c, &dg);
		if (!c || c->stage < CATACAL_CHAIN_ACCEPT) {
			printf("| %.2f | detection or solve failed: %s |\n", tilts[t], dg.msg);
			catacal_chain_free(c);
			catacal_truth_free(&tr);
			catacal_image_free(&img);
			continue;
		}
		for (i = 0; i < c->n; i++) {
			double best = 1.0;

			for (k = 0; k < tr.npoints; k++)
				if (tr.points[k].visible)
					best = fmin(best, hypot(c->pts[i].px[0] - tr.points[k].px[0],
					                        c->pts[i].px[1] - tr.points[k].px[1]));
			if (best < 1.0) {
				acc += best * best;
				mx = fmax(mx, best);
				n++;
			}
		}
		printf("| %.2f | %d | %.4f | %.4f | %.2f | %s%.2f | %.3f | %s |\n", tilts[t], n,
		       n ? sqrt(acc / n) : NAN, mx,
		       c->qrep.keep ? c->fit_svp.ratio : c->fit.ratio, c->qrep.keep ? "" : "(not selected) ",
		       c->qrep.keep ? c->fit.ratio : NAN,
		       hypot(c->quasi.tilt[0], c->quasi.tilt[1]) / DEG,
		       rc == CATACAL_OK ? (c->quasi_kept ? "accepted, quasi-central"
		                                         : "accepted, single-viewpoint")
		                        : "refused (poor fit)");
		catacal_chain_free(c);
		catacal_truth_free(&tr);
		catacal_image_free(&img);
	}
}

/* ---- instructions per projection (callgrind) ------------------------------------------ */

#define IR_CALLS 2000

/* what callgrind counts: IR_CALLS projections of the pattern's points */
static int one_projection(const char *which)
{
	struct catacal_quasi q = qs_camera();
	struct catacal_pattern p;
	double pw[3], px[2], acc = 0.0;
	int i;

	catacal_pattern_default(&p);
	q.tilt[0] = 0.01;
	q.tilt[1] = -0.01;
	for (i = 0; i < IR_CALLS; i++) {
		catacal_pattern_point(&p, i % p.vertical_lines, (i / p.vertical_lines) % 4 + 1, pw);
		if (!strcmp(which, "svp"))
			catacal_model_project(&q.m, pw, px);
		else if (!strcmp(which, "quasi"))
			catacal_quasi_project(&q, pw, px);
		else
			return 1;
		acc += px[0];
	}
	bench_sink = acc;
	return 0;
}

static double callgrind_ir(const char *self, const char *which, const char *fn)
{
	char out[] = "/tmp/catacal-cgq-XXXXXX", cmd[1024], line[512];
	int fd = mkstemp(out);
	double ir = -1.0;
	FILE *f;

	if (fd < 0)
		return -1.0;
	close(fd);
	snprintf(cmd, sizeof cmd,
	         "valgrind --tool=callgrind --callgrind-out-file=%s '--toggle-collect=%s' '%s' "
	         "--one %s >/dev/null 2>&1",
	         out, fn, self, which);
	if (system(cmd) == 0 && (f = fopen(out, "r"))) {
		while (fgets(line, sizeof line, f))
			if (!strncmp(line, "summary:", 8) || !strncmp(line, "totals:", 7))
				ir = atof(strchr(line, ':') + 1);
		fclose(f);
	}
	unlink(out);
	return ir;
}

static void instructions(const char *self)
{
	double svp, qua;

	if (getenv("CATACAL_BENCH_NO_CALLGRIND") || system("command -v valgrind >/dev/null 2>&1")) {
		printf("\ninstructions per projection: valgrind not run\n");
		return;
	}
	svp = callgrind_ir(self, "svp", "catacal_model_project");
	qua = callgrind_ir(self, "quasi", "catacal_quasi_project");
	printf("\ninstructions per projection of a pattern point (callgrind, %d calls): SVP %.0f, "
	       "quasi-central (tilt 0.81 deg) %.0f, ratio %.1f\n",
	       IR_CALLS, svp / IR_CALLS, qua / IR_CALLS, svp > 0 ? qua / svp : NAN);
}

int main(int argc, char **argv)
{
	static const double tilts[] = {0.25, 0.5, 1.0, 1.5};
	int trials = 10, i, quick = 0, rows_only = 0;
	struct row r;

	if (argc == 3 && !strcmp(argv[1], "--one"))
		return one_projection(argv[2]);
	for (i = 1; i < argc; i++) {
		if (!strcmp(argv[i], "--quick"))
			quick = 1;
		else if (!strcmp(argv[i], "--rows"))
			rows_only = 1; /* the fit table only */
		else if (!strcmp(argv[i], "--sigma") && i + 1 < argc)
			sigma = atof(argv[++i]);
		else if (!strcmp(argv[i], "--trials") && i + 1 < argc)
			trials = atoi(argv[++i]);
	}
	if (quick)
		trials = 3;
	printf("quasi-central fit on traced truth, noise %.3f px, %d trials per row\n\n", sigma,
	       trials);
	print_head();
	run_row(0.0, 0.0, 0, quick ? 10 : 5 * trials, 1, &r);
	print_row(0.0, 0.0, 0, &r);
	for (i = 0; i < 4; i++) {
		run_row(tilts[i], 0.0, 0, trials, 10 + (uint64_t)i, &r);
		print_row(tilts[i], 0.0, 0, &r);
	}
	run_row(0.0, 0.5, 0, trials, 30, &r);
	print_row(0.0, 0.5, 0, &r);
	run_row(0.0, 0.5, 1, trials, 30, &r);
	print_row(0.0, 0.5, 1, &r);
	run_row(1.0, 0.5, 1, trials, 31, &r);
	print_row(1.0, 0.5, 1, &r);
	/* a strip tilted up to 1 deg: alone (the SVP fit without the pattern's tilts, the
	   extended fit with them and the mirror tilt free), and with a tilted mirror */
	fit_strip = 1;
	for (i = 0; i < 2; i++) {
		strip_deg = i ? 1.0 : 0.5;
		run_row(0.0, 0.0, 0, trials, 40 + (uint64_t)i, &r);
		print_row(0.0, 0.0, 0, &r);
	}
	run_row(1.0, 0.0, 0, trials, 42, &r);
	print_row(1.0, 0.0, 0, &r);
	strip_deg = 0.0;
	fit_strip = 0;
	/* a camera lens calibrated beforehand, given, with a tilted mirror (issue 11 item 4) */
	{
		static const double lenses[][4] = {{-0.3, 0, 0, 0}, {-0.1, 0.03, 0.002, -0.001},
		                                   {0.1, 0.05, 0, 0}};

		for (i = 0; i < 3; i++) {
			memcpy(lens_in, lenses[i], sizeof lens_in);
			run_row(0.0, 0.0, 0, trials, 50 + (uint64_t)i, &r);
			print_row(0.0, 0.0, 0, &r);
			run_row(1.0, 0.0, 0, trials, 53 + (uint64_t)i, &r);
			print_row(1.0, 0.0, 0, &r);
		}
		run_row(1.0, 0.5, 1, trials, 56, &r);
		print_row(1.0, 0.5, 1, &r);
		memset(lens_in, 0, sizeof lens_in);
	}
	if (rows_only)
		return 0;
	timing();
	chain_timing();
	detector_table();
	instructions(argv[0]);
	approx_table();
	lut_table();
	return 0;
}
