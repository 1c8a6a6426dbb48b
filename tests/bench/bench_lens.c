/*
 * The camera lens (issue 11 item 4): renders of the camera of data/modern-640x480.truth
 * (640x480, blur 0.7 px, noise 1 gray level) through a lens with OpenCV radtan distortion
 * (catacal_render_options.lens_*), detected and calibrated by catacal-calib's chain
 * (src/host/chain.c: detection, solver, acceptance) WITHOUT the lens as input.
 *
 * The truth rays come from the renderer itself (catacal_render_ray: the pixel undistorted
 * by the lens, then the mirror), turned into R_c with the truth's pose, and compared with
 * the calibration's back-projected rays over three parts of the field, radii along u from
 * the truth's centre: the camera's disc (0.104 alpha) to the horizon (the rays that see
 * the floor), the horizon to the rim (0.98 x asymptote; what sees the pattern and above),
 * and the whole field. Also: the reprojection RMS, k and alpha against the truth, and the
 * acceptance's goodness-of-fit verdict (ratio to the detection noise, accepted or not).
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "bench.h"
#include "catacal.h"
#include "catacal/chain.h"

static struct catacal_model base;
static struct catacal_pattern pat;

struct field {
	double mean, max;
	int n, failed;
};

/* angle between two unit vectors, degrees */
static double angle_deg(const double a[3], const double b[3])
{
	double c[3] = {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2],
	               a[0] * b[1] - a[1] * b[0]};
	return atan2(sqrt(c[0] * c[0] + c[1] * c[1] + c[2] * c[2]),
	             a[0] * b[0] + a[1] * b[1] + a[2] * b[2]) * 180.0 / M_PI;
}

/*
 * The calibration @p e against the render's real rays, pixels on rings r0 .. r1 (px along
 * u, around the truth's centre). The truth ray in R_w is rotated into R_c by the truth's
 * pose (no translation: a direction), where e's back-projection lives.
 */
static void field_error(const struct catacal_model *t, const struct catacal_render_options *ro,
                        const struct catacal_model *e, double r0, double r1, struct field *f)
{
	struct catacal_model rot = *t;
	int i, j;

	rot.dx = rot.dy = rot.dz = 0.0;
	memset(f, 0, sizeof *f);
	for (i = 0; i < 30; i++) {
		double r = r0 + (r1 - r0) * (i + 0.5) / 30;
		for (j = 0; j < 120; j++) {
			double a = 2.0 * M_PI * (j + 0.5) / 120;
			double u = t->u0 + r * cos(a), v = t->v0 + t->aspect * r * sin(a);
			double o[3], dw[3], dc[3], de[3], x;

			if (catacal_render_ray(t, &pat, ro, u, v, o, dw, NULL) ||
			    catacal_model_backproject(e, u, v, de)) {
				f->failed++;
				continue;
			}
			catacal_model_world_to_mirror(&rot, dw, dc);
			x = angle_deg(dc, de);
			f->mean += x;
			if (x > f->max)
				f->max = x;
			f->n++;
		}
	}
	if (f->n)
		f->mean /= f->n;
}

/* the refusal's lens probe: "lens (k1 ~ K1, ratio R)" */
static const char *lens_note(const struct catacal_chain *ch)
{
	static char buf[80];

	snprintf(buf, sizeof buf, "refused: strong lens (probe k1 %.2f, ratio %.2f)", ch->lens_k1,
	         ch->lens_ratio);
	return buf;
}

/* the lens probe of an accepted calibration, with the detector's independent errors */
static int probe_of(const struct catacal_chain *ch, struct catacal_lens_probe *lp)
{
	double *vt = calloc((size_t)ch->n, sizeof *vt), *vr = calloc((size_t)ch->n, sizeof *vr);
	int sources = 0, rc = -1;

	if (vt && vr &&
	    catacal_validate_detect_noise(ch->det, ch->pts, ch->n, ch->model.u0, ch->model.v0,
	                                  ch->line_rho, ch->circle_rho, vt, vr, &sources) == 0)
		rc = catacal_validate_lens_probe(ch->pts, ch->n, &ch->model, &ch->co.solve, sources,
		                                 lp);
	free(vt);
	free(vr);
	return rc;
}

struct lens_case {
	double k1, k2, p1, p2;
	double mirror_tilt_deg; /* a misaligned mirror instead (no lens): the probe's false alarm */
	double strip_tilt_deg;  /* a tilted strip instead */
};

static void run(const struct lens_case *lc, int ncase, int given)
{
	struct catacal_chain_options co;
	int c;

	catacal_chain_options_default(&co);
	co.xval_reps = 0;
	co.jackknife = 0;
	printf("| k1 | k2 | p1, p2 | points | RMS px | k (%%) | alpha (%%) | fit ratio | verdict "
	       "| rays disc-horizon mean / max deg | horizon-rim | whole field | lens probe (accepted "
	       "only): coefficient, p, rays at stake max deg |\n"
	       "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |\n");
	for (c = 0; c < ncase; c++) {
		struct catacal_render_options ro;
		struct catacal_image img;
		struct catacal_diag diag;
		struct catacal_chain *ch;
		struct field fl, fu, fa;
		double hor, rim, disc;
		int rc;

		catacal_render_options_default(&ro);
		ro.blur_sigma_px = 0.7;
		ro.noise_sigma = 1.0;
		ro.seed = 1100 + c;
		ro.lens_k1 = lc[c].k1;
		ro.lens_k2 = lc[c].k2;
		ro.lens_p1 = lc[c].p1;
		ro.lens_p2 = lc[c].p2;
		ro.mirror_tilt = lc[c].mirror_tilt_deg * M_PI / 180.0;
		ro.mirror_tilt_azimuth = 0.7;
		ro.pattern_tilt[0] = lc[c].strip_tilt_deg * M_PI / 180.0 * cos(0.5);
		ro.pattern_tilt[1] = lc[c].strip_tilt_deg * M_PI / 180.0 * sin(0.5);
		if (lc[c].mirror_tilt_deg > 0.0 || lc[c].strip_tilt_deg > 0.0)
			printf("| no lens: %s tilt %.2f deg | | |",
			       lc[c].mirror_tilt_deg > 0.0 ? "mirror" : "strip",
			       lc[c].mirror_tilt_deg + lc[c].strip_tilt_deg);
		else
			printf("| %+.2f | %+.2f | %+.3f, %+.3f |", lc[c].k1, lc[c].k2, lc[c].p1,
			       lc[c].p2);
		if (catacal_render(&base, &pat, &ro, &img, &diag)) {
			printf(" render failed: %s |\n", diag.msg);
			continue;
		}
		if (!(ch = catacal_chain_new())) {
			catacal_image_free(&img);
			return;
		}
		if (given) {
			co.lens[0] = lc[c].k1;
			co.lens[1] = lc[c].k2;
			co.lens[2] = lc[c].p1;
			co.lens[3] = lc[c].p2;
			co.has_lens = 1;
		}
		if ((rc = catacal_chain_detect(ch, &img, &pat, &co, &diag))) {
			printf(" detection failed: %s |\n", diag.msg);
			goto next;
		}
		catacal_pattern_wall(&pat, &ch->wall);
		if ((rc = catacal_chain_solve(ch, &co, &diag))) {
			printf(" %d | solve failed: %s |\n", ch->n, diag.msg);
			goto next;
		}
		rc = catacal_chain_accept(ch, &co, img.width, img.height, &pat);
		disc = 0.104 * base.alpha;
		hor = catacal_model_horizon_radius(&base);
		rim = 0.98 * catacal_model_asymptote_radius(&base);
		field_error(&base, &ro, &ch->model, disc, hor, &fl);
		field_error(&base, &ro, &ch->model, hor, rim, &fu);
		field_error(&base, &ro, &ch->model, disc, rim, &fa);
		printf(" %d | %.4f | %+.2f | %+.2f | %.2f | %s | %.4f / %.4f | %.4f / %.4f | %.4f / "
		       "%.4f |",
		       ch->n, ch->res.rms_px, 100 * (ch->model.k / base.k - 1),
		       100 * (ch->model.alpha / base.alpha - 1), ch->fit.tested ? ch->fit.ratio : NAN,
		       rc == CATACAL_OK ? "accepted"
		       : ch->lens_suspected ? lens_note(ch)
		       : ch->verdict == CATACAL_CHAIN_POOR_FIT ? "poor fit" : "implausible",
		       fl.mean, fl.max, fu.mean, fu.max, fa.mean, fa.max);
		{
			struct catacal_lens_probe lp;

			if (rc == CATACAL_OK && !given && probe_of(ch, &lp) == 0)
				printf(" %s %+.3f, p %.2g%s, %.3f |\n",
				       lp.coef == CATACAL_LENS_K2 ? "k2" : "k1", lp.value, lp.p_value,
				       lp.suspected ? " (WARNED)" : "", lp.ray_max_deg);
			else
				printf(" |\n");
		}
		if (fl.failed + fu.failed)
			printf("|  |  |  | (%d pixels of the field not back-projected) |\n",
			       fl.failed + fu.failed);
	next:
		catacal_chain_free(ch);
		catacal_image_free(&img);
	}
	printf("\n");
}

/* the probe on aligned renders without a lens: how often it would warn (false alarms) */
static void false_alarms(int trials)
{
	struct catacal_chain_options co;
	int t, warned = 0, done = 0;
	double worst = 0.0;

	catacal_chain_options_default(&co);
	co.xval_reps = 0;
	co.jackknife = 0;
	for (t = 0; t < trials; t++) {
		struct catacal_render_options ro;
		struct catacal_image img;
		struct catacal_diag diag;
		struct catacal_chain *ch;
		struct catacal_lens_probe lp;

		catacal_render_options_default(&ro);
		ro.blur_sigma_px = 0.5 + 0.05 * (t % 8);
		ro.noise_sigma = 0.5 + 0.25 * (t % 5);
		ro.seed = 5000 + t;
		if (catacal_render(&base, &pat, &ro, &img, &diag))
			continue;
		if (!(ch = catacal_chain_new())) {
			catacal_image_free(&img);
			return;
		}
		if (catacal_chain_detect(ch, &img, &pat, &co, &diag) == 0 &&
		    (catacal_pattern_wall(&pat, &ch->wall), catacal_chain_solve(ch, &co, &diag) == 0) &&
		    catacal_chain_accept(ch, &co, img.width, img.height, &pat) == 0 &&
		    probe_of(ch, &lp) == 0) {
			done++;
			warned += lp.suspected;
			worst = fmax(worst, lp.ray_max_deg);
		}
		catacal_chain_free(ch);
		catacal_image_free(&img);
	}
	printf("3. the lens probe on %d accepted aligned renders without a lens (blur 0.5 .. 0.85 "
	       "px, noise 0.5 .. 1.5 gray levels): warned on %d (%.1f %%; level %g), largest ray "
	       "difference between the two explanations %.3f deg\n\n",
	       done, warned, done ? 100.0 * warned / done : 0.0, CATACAL_LENS_PROBE_LEVEL, worst);
}

int main(void)
{
	static const struct lens_case cases[] = {
		{-0.30, 0, 0, 0, 0, 0},  {-0.20, 0, 0, 0, 0, 0},   {-0.10, 0, 0, 0, 0, 0},
		{-0.05, 0, 0, 0, 0, 0},  {-0.03, 0, 0, 0, 0, 0},   {0.00, 0, 0, 0, 0, 0},
		{0.03, 0, 0, 0, 0, 0},   {0.05, 0, 0, 0, 0, 0},    {0.10, 0, 0, 0, 0, 0},
		{0.00, 0.05, 0, 0, 0, 0}, {-0.10, 0.03, 0, 0, 0, 0}, {-0.25, 0.08, 0, 0, 0, 0},
		{-0.05, 0, 0.002, -0.001, 0, 0},
		/* no lens, a misaligned mirror or strip: what the refusal's lens probe says */
		{0, 0, 0, 0, 0.5, 0},    {0, 0, 0, 0, 1.5, 0},     {0, 0, 0, 0, 0, 1.0},
	};
	struct catacal_truth t;
	char path[512];

	snprintf(path, sizeof path, "%s/data/modern-640x480.truth", CATACAL_TOP);
	if (catacal_truth_read(path, &t, NULL)) {
		fprintf(stderr, "bench_lens: cannot read %s\n", path);
		return 1;
	}
	base = t.params.model;
	catacal_truth_free(&t);
	snprintf(path, sizeof path, "%s/data/paper.pattern", CATACAL_TOP);
	if (catacal_pattern_read(path, &pat, NULL)) {
		fprintf(stderr, "bench_lens: cannot read %s\n", path);
		return 1;
	}
	printf("bench_lens: renders 640x480 (camera of data/modern-640x480.truth, blur 0.7 px, "
	       "noise 1) through an OpenCV radtan lens,\ndetected and calibrated by catacal-calib's "
	       "chain; rays against the renderer's real rays (horizon at %.1f px, rim %.1f px)\n\n",
	       catacal_model_horizon_radius(&base), 0.98 * catacal_model_asymptote_radius(&base));
	printf("1. the lens NOT given (the model has no lens):\n\n");
	run(cases, (int)(sizeof cases / sizeof cases[0]), 0);
	printf("2. the lens given (catacal-calib --lens k1,k2,p1,p2; the model projects through "
	       "it):\n\n");
	run(cases, (int)(sizeof cases / sizeof cases[0]) - 3, 1);
	false_alarms(getenv("CATACAL_BENCH_QUICK") ? 10 : 40);
	return 0;
}
