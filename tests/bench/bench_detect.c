/*
 * Detection benchmark (make bench): accuracy and robustness on the bundled samples and on
 * a seeded sweep of renders, speed per 640x480 frame (median wall clock, one thread, and
 * the callgrind instruction count), and the workspace sizes. Prints tables; asserts
 * nothing.
 *
 *   bench_detect                 everything (sweep of CATACAL_SWEEP_N scenes, default 200)
 *   bench_detect --once IMAGE    one detection of IMAGE (what callgrind measures)
 *   bench_detect --scene SEED I OUT   write scene I of the sweep seeded SEED (the sweep
 *                                uses 20240501, the accuracy set 20240502) as OUT.pgm and
 *                                OUT.truth, to look at one case with catacal-detect
 *
 * CATACAL_BENCH_VERBOSE=1 prints every failed or mislabelled scene of the sweep.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "bench.h"
#include "catacal.h"
#include "eval.h"
#include "sweep.h"

#define SEED 20240501u

struct outcome {
	int rc, stage;
	struct eval_stats s;
	double noise, blur, fill, k, seconds;
	int occluders, clutter;
};

static struct catacal_pattern pattern;
static struct catacal_detect_params params; /* the defaults, with the host clock */

static int run_detect(const struct catacal_image *img, struct catacal_detect_result *res,
                      struct catacal_point *pts, double *seconds)
{
	double t0 = bench_now();
	int rc = catacal_detect_image(img, &pattern, &params, res, pts,
	                              catacal_pattern_points(&pattern));

	*seconds = bench_now() - t0;
	return rc;
}

static int once(const char *path)
{
	struct catacal_detect_params p;
	struct catacal_detect_result *res = malloc(sizeof *res);
	struct catacal_point *pts = calloc(CATACAL_PATTERN_MAX_POINTS, sizeof *pts);
	struct catacal_image img;
	struct catacal_diag diag;
	size_t bytes;
	void *ws;
	int rc;

	if (!res || !pts || catacal_pnm_read(path, CATACAL_PNM_GREY8, &img, &diag)) {
		fprintf(stderr, "bench_detect: cannot read %s\n", path);
		return 1;
	}
	catacal_detect_params_default(&p);
	bytes = catacal_detect_workspace_bytes(img.width, img.height);
	ws = malloc(bytes);
	rc = catacal_detect_run(&img, &pattern, &p, ws, bytes, res, pts,
	                        catacal_pattern_points(&pattern));
	printf("rc %d, %d points\n", rc, res->npoints);
	free(ws);
	free(res);
	free(pts);
	catacal_image_free(&img);
	return rc != 0;
}

static void table_data(void)
{
	static const char *const names[] = {"paper-320x240", "modern-640x480", "hard-640x480"};
	struct catacal_detect_result *res = malloc(sizeof *res);
	struct catacal_point *pts = calloc(CATACAL_PATTERN_MAX_POINTS, sizeof *pts);
	size_t k;

	printf("Bundled samples (data/): detected points against the exact truth\n\n");
	printf("| image | result | points | visible | wrong labels | circles | RMS px | max px | "
	       "centre error px |\n");
	printf("| --- | --- | --- | --- | --- | --- | --- | --- | --- |\n");
	for (k = 0; k < sizeof names / sizeof names[0]; k++) {
		char path[512], tpath[512];
		struct catacal_image img;
		struct catacal_truth t;
		struct catacal_diag diag;
		struct eval_stats s;
		double sec;
		int rc;

		snprintf(path, sizeof path, "%s/data/%s.pgm", CATACAL_TOP, names[k]);
		snprintf(tpath, sizeof tpath, "%s/data/%s.truth", CATACAL_TOP, names[k]);
		if (catacal_pnm_read(path, CATACAL_PNM_GREY8, &img, &diag) ||
		    catacal_truth_read(tpath, &t, &diag)) {
			printf("| %s | cannot read: %s | | | | | | | |\n", names[k], diag.msg);
			continue;
		}
		rc = run_detect(&img, res, pts, &sec);
		eval_points(&t, pts, rc ? 0 : res->npoints, 1.0, &s);
		printf("| %s | %s | %d | %d | %d | 0..%d | %.4f | %.4f | %.4f |\n", names[k],
		       rc ? catacal_strerror(rc) : "ok", s.npoints, s.nvisible, s.wrong,
		       res->circles_matched - 1, s.rms, s.max,
		       hypot(res->centre[0] - t.params.model.u0, res->centre[1] - t.params.model.v0));
		catacal_truth_free(&t);
		catacal_image_free(&img);
	}
	printf("\n");
	free(res);
	free(pts);
}

/* Render scene i of a sweep, detect, compare. */
static void sweep_one(const struct sweep_ranges *sr, uint64_t seed, int i,
                      struct catacal_detect_result *res, struct catacal_point *pts,
                      struct outcome *o)
{
	struct catacal_model m;
	struct catacal_render_options ro;
	struct catacal_image img;
	struct catacal_truth t;
	struct catacal_diag diag;
	int rc;

	memset(o, 0, sizeof *o);
	sweep_scene(sr, &pattern, seed, i, &m, &ro, &o->fill);
	o->noise = ro.noise_sigma;
	o->blur = ro.blur_sigma_px;
	o->k = m.k;
	o->occluders = ro.occluders;
	o->clutter = ro.clutter;
	rc = catacal_render(&m, &pattern, &ro, &img, &diag);
	if (rc == CATACAL_OK)
		rc = catacal_truth_make(&m, &pattern, &ro, &t, &diag);
	if (rc) {
		o->rc = 1; /* a scene the renderer refused: counted apart */
		o->stage = -2;
		fprintf(stderr, "sweep %d: render failed: %s\n", i, diag.msg);
		return;
	}
	o->rc = run_detect(&img, res, pts, &o->seconds);
	o->stage = res->failed_stage;
	eval_points(&t, pts, o->rc ? 0 : res->npoints, 1.0, &o->s);
	if (getenv("CATACAL_BENCH_VERBOSE") && (o->rc || o->s.wrong || o->s.max > 0.15)) {
		char buf[512];

		printf("  scene %d: %s; k %.2f fill %.2f noise %.1f blur %.2f occl %d clutter %d "
		       "centre (%.1f, %.1f) delta (%.2f, %.2f, %.2f); %d wrong, worst %.3f px\n",
		       i, catacal_detect_describe(res, buf, sizeof buf), m.k, o->fill, o->noise,
		       o->blur, ro.occluders, ro.clutter, m.u0, m.v0, m.dx, m.dy, m.dz, o->s.wrong,
		       o->s.max);
	}
	catacal_truth_free(&t);
	catacal_image_free(&img);
}

static int cmp_double(const void *a, const void *b)
{
	double x = *(const double *)a, y = *(const double *)b;

	return (x > y) - (x < y);
}

static double pct(double *v, int n, double q)
{
	if (n == 0)
		return NAN;
	qsort(v, (size_t)n, sizeof *v, cmp_double);
	return v[(int)floor(q * (n - 1) + 0.5)];
}

static void table_sweep(int n)
{
	struct sweep_ranges sr;
	struct catacal_detect_result *res = malloc(sizeof *res);
	struct catacal_point *pts = calloc(CATACAL_PATTERN_MAX_POINTS, sizeof *pts);
	struct outcome *o = calloc((size_t)n, sizeof *o);
	int i, ok = 0, wrong_scenes = 0, wrong_pts = 0, det = 0, vis = 0, fails[CATACAL_DETECT_NSTAGES + 2] = {0};
	double ss = 0.0;
	int npts = 0;
	static const double bins[] = {0.0, 2.0, 4.0, 6.0, 8.0001};

	sweep_ranges_default(&sr);
	for (i = 0; i < n; i++) {
		sweep_one(&sr, SEED, i, res, pts, &o[i]);
		if (o[i].rc == 0) {
			ok++;
			wrong_scenes += o[i].s.wrong > 0;
			wrong_pts += o[i].s.wrong;
			det += o[i].s.npoints;
			vis += o[i].s.nvisible;
			ss += o[i].s.rms * o[i].s.rms * o[i].s.matched;
			npts += o[i].s.matched;
		} else {
			fails[o[i].stage >= 0 ? o[i].stage : CATACAL_DETECT_NSTAGES +
			                                         (o[i].stage == -2)]++;
		}
	}
	printf("Sweep: %d seeded renders, %dx%d, k %.1f..%.1f, pattern filling %.0f..%.0f %% of the "
	       "height, centre within %.0f px of the image centre, |Delta_xy| <= %.0f mm, dz "
	       "%.0f..%.0f mm, any psi, noise %.0f..%.0f, blur %.1f..%.1f px, gradients +-%.1f, "
	       "vignetting 0..%.1f, 0..%d occluders of %.0f..%.0f deg, clutter in %.0f %% (seed %u)\n\n",
	       n, sr.width, sr.height, sr.k_lo, sr.k_hi, 100 * sr.fill_lo, 100 * sr.fill_hi,
	       sr.centre_max_px, sr.delta_xy_max_mm, sr.dz_lo, sr.dz_hi, sr.noise_lo, sr.noise_hi,
	       sr.blur_lo, sr.blur_hi, sr.gradient_max, sr.vignetting_max, sr.occluders_max,
	       sr.occluder_deg_lo, sr.occluder_deg_hi, 100 * sr.clutter_fraction, SEED);
	printf("| renders | success | scenes with a wrong label | wrong points | points detected / "
	       "visible | pooled RMS px |\n| --- | --- | --- | --- | --- | --- |\n");
	printf("| %d | %d (%.1f %%) | %d | %d | %d / %d (%.1f %%) | %.4f |\n\n", n, ok,
	       100.0 * ok / n, wrong_scenes, wrong_pts, det, vis, vis ? 100.0 * det / vis : 0.0,
	       npts ? sqrt(ss / npts) : 0.0);
	printf("Failures by stage:");
	for (i = 0; i < CATACAL_DETECT_NSTAGES; i++)
		if (fails[i])
			printf(" %s %d,", catacal_detect_stage_name(i), fails[i]);
	if (fails[CATACAL_DETECT_NSTAGES + 1])
		printf(" render refused %d,", fails[CATACAL_DETECT_NSTAGES + 1]);
	printf(" (%d in all)\n\n", n - ok);

	printf("Per-image RMS error of the intersections by noise level (successful renders):\n\n");
	printf("| noise sigma | renders | success | median RMS px | 90 %% RMS px | worst RMS px | "
	       "worst point px |\n| --- | --- | --- | --- | --- | --- | --- |\n");
	for (i = 0; i < 4; i++) {
		double *v = malloc(sizeof(double) * (size_t)n), worst = 0.0;
		int m = 0, tot = 0, j;

		for (j = 0; j < n; j++) {
			if (!(o[j].noise >= bins[i] && o[j].noise < bins[i + 1]))
				continue;
			tot++;
			if (o[j].rc)
				continue;
			v[m++] = o[j].s.rms;
			if (o[j].s.max > worst)
				worst = o[j].s.max;
		}
		printf("| %.0f..%.0f | %d | %d | %.4f | %.4f | %.4f | %.4f |\n", bins[i],
		       floor(bins[i + 1]), tot, m, pct(v, m, 0.5), pct(v, m, 0.9), pct(v, m, 1.0),
		       worst);
		free(v);
	}
	printf("\n");
	free(o);
	free(res);
	free(pts);
}

/* The accuracy target: 640x480, noise 2, blur 0.7, the rest of the sweep random; with
 * and without the band-centre correction. */
static void table_accuracy(int n)
{
	struct sweep_ranges sr;
	struct catacal_detect_result *res = malloc(sizeof *res);
	struct catacal_point *pts = calloc(CATACAL_PATTERN_MAX_POINTS, sizeof *pts);
	double *v = malloc(sizeof(double) * (size_t)n);
	int pass;

	sweep_ranges_default(&sr);
	sr.noise_lo = sr.noise_hi = 2.0;
	sr.blur_lo = sr.blur_hi = 0.7;
	printf("Accuracy at 640x480, noise sigma 2, blur 0.7 px (%d renders, the other conditions "
	       "as in the sweep, seed %u):\n\n",
	       n, SEED + 1);
	printf("| band-centre correction | success | points | wrong | pooled RMS px | median image "
	       "RMS px | 90 %% | worst image RMS px | worst point px | mean error (u, v) px |\n| "
	       "--- | --- | --- | --- | --- | --- | --- | --- | --- | --- |\n");
	for (pass = 1; pass >= 0; pass--) {
		double ss = 0.0, worst = 0.0, sx = 0, sy = 0;
		int i, ok = 0, npts = 0, wrong = 0;

		params.correct_band = pass;
		for (i = 0; i < n; i++) {
			struct outcome o;

			sweep_one(&sr, SEED + 1, i, res, pts, &o);
			if (o.rc)
				continue;
			v[ok++] = o.s.rms;
			ss += o.s.rms * o.s.rms * o.s.matched;
			sx += o.s.mean_dx * o.s.matched;
			sy += o.s.mean_dy * o.s.matched;
			npts += o.s.matched;
			wrong += o.s.wrong;
			if (o.s.max > worst)
				worst = o.s.max;
		}
		printf("| %s | %d / %d | %d | %d | %.4f | %.4f | %.4f | %.4f | %.4f | (%+.4f, %+.4f) |\n",
		       pass ? "on (default)" : "off", ok, n, npts, wrong, npts ? sqrt(ss / npts) : 0.0,
		       pct(v, ok, 0.5), pct(v, ok, 0.9), pct(v, ok, 1.0), worst, npts ? sx / npts : 0.0,
		       npts ? sy / npts : 0.0);
	}
	params.correct_band = 1;
	printf("\n");
	free(v);
	free(res);
	free(pts);
}

static void table_speed(const char *self)
{
	struct catacal_detect_result *res = malloc(sizeof *res);
	struct catacal_point *pts = calloc(CATACAL_PATTERN_MAX_POINTS, sizeof *pts);
	double st[CATACAL_DETECT_NSTAGES][31], tot[31], sec;
	char path[512], cmd[1400];
	struct catacal_image img;
	struct catacal_diag diag;
	int i, k, reps = 31;
	FILE *f;

	snprintf(path, sizeof path, "%s/data/modern-640x480.pgm", CATACAL_TOP);
	if (catacal_pnm_read(path, CATACAL_PNM_GREY8, &img, &diag)) {
		printf("speed: cannot read %s\n", path);
		return;
	}
	for (i = 0; i < reps; i++) {
		run_detect(&img, res, pts, &sec);
		tot[i] = sec;
		for (k = 0; k < CATACAL_DETECT_NSTAGES; k++)
			st[k][i] = res->seconds[k];
	}
	printf("Speed on data/modern-640x480.pgm (one thread, median of %d runs; the machine is "
	       "shared, compare ratios):\n\n| stage | ms | count |\n| --- | --- | --- |\n",
	       reps);
	for (k = 0; k < CATACAL_DETECT_NSTAGES; k++)
		printf("| %s | %.3f | %d |\n", catacal_detect_stage_name(k),
		       1e3 * bench_median(st[k], reps), res->count[k]);
	printf("| **total** (wall clock) | **%.2f** | %d points |\n\n", 1e3 * bench_median(tot, reps),
	       res->npoints);
	catacal_image_free(&img);

	/* the instruction count: one detection under callgrind, collecting inside the run */
	snprintf(cmd, sizeof cmd,
	         "valgrind --tool=callgrind --toggle-collect=catacal_detect_run "
	         "--callgrind-out-file=/tmp/bench_detect.callgrind.%d '%s' --once '%s' >/dev/null "
	         "2>&1 && grep -E '^(summary|totals):' /tmp/bench_detect.callgrind.%d | head -1",
	         (int)getpid(), self, path, (int)getpid());
	f = popen(cmd, "r");
	if (f) {
		char line[256];

		if (fgets(line, sizeof line, f)) {
			double ins = atof(strchr(line, ':') + 1);

			printf("callgrind: catacal_detect_run on data/modern-640x480.pgm executes %.1f "
			       "million instructions\n\n",
			       ins / 1e6);
		} else {
			printf("callgrind: not available (valgrind missing?)\n\n");
		}
		pclose(f);
	}
	snprintf(cmd, sizeof cmd, "rm -f /tmp/bench_detect.callgrind.%d", (int)getpid());
	if (system(cmd) != 0)
		printf("(could not remove the callgrind file)\n");
	free(res);
	free(pts);
}

static void table_memory(void)
{
	static const int sizes[][2] = {{320, 240}, {640, 480}, {1280, 960}};
	size_t k;

	printf("Memory: caller-provided workspace, and the result struct (fixed size)\n\n");
	printf("| image | workspace bytes |\n| --- | --- |\n");
	for (k = 0; k < sizeof sizes / sizeof sizes[0]; k++)
		printf("| %dx%d | %zu |\n", sizes[k][0], sizes[k][1],
		       catacal_detect_workspace_bytes(sizes[k][0], sizes[k][1]));
	printf("| struct catacal_detect_result | %zu |\n\n", sizeof(struct catacal_detect_result));
}

/* a 1280x960 render of the modern scene, to show the time scales with the pixels */
static void table_large(void)
{
	struct catacal_detect_result *res = malloc(sizeof *res);
	struct catacal_point *pts = calloc(CATACAL_PATTERN_MAX_POINTS, sizeof *pts);
	struct catacal_model m;
	struct catacal_render_options ro;
	struct catacal_image img;
	struct catacal_truth t;
	struct catacal_diag diag;
	struct eval_stats s;
	double tt[11], sec;
	int i, rc = 0;

	catacal_model_default(&m);
	m.u0 = 639.36;
	m.v0 = 471.72;
	m.alpha = 782.88;
	m.dx = 0.6;
	m.dy = -0.4;
	m.dz = -3.7;
	m.psi = 0.3;
	catacal_render_options_default(&ro);
	ro.width = 1280;
	ro.height = 960;
	ro.noise_sigma = 2.0;
	ro.blur_sigma_px = 1.4;
	ro.seed = 5;
	if (catacal_render(&m, &pattern, &ro, &img, &diag) ||
	    catacal_truth_make(&m, &pattern, &ro, &t, &diag)) {
		printf("1280x960: render failed: %s\n", diag.msg);
		return;
	}
	for (i = 0; i < 11; i++) {
		rc = run_detect(&img, res, pts, &sec);
		tt[i] = sec;
	}
	eval_points(&t, pts, rc ? 0 : res->npoints, 2.0, &s);
	printf("1280x960 (the modern scene at twice the resolution, noise 2, blur 1.4 px): %s, %d "
	       "points (%d visible), %d wrong, RMS %.4f px, median %.2f ms\n\n",
	       rc ? catacal_strerror(rc) : "ok", s.npoints, s.nvisible, s.wrong, s.rms,
	       1e3 * bench_median(tt, 11));
	catacal_truth_free(&t);
	catacal_image_free(&img);
	free(res);
	free(pts);
}

static int scene(uint64_t seed, int i, const char *prefix, int accuracy)
{
	struct sweep_ranges sr;
	struct catacal_model m;
	struct catacal_render_options ro;
	struct catacal_image img;
	struct catacal_truth t;
	struct catacal_diag diag;
	char path[600];

	sweep_ranges_default(&sr);
	if (accuracy) {
		sr.noise_lo = sr.noise_hi = 2.0;
		sr.blur_lo = sr.blur_hi = 0.7;
	}
	sweep_scene(&sr, &pattern, seed, i, &m, &ro, NULL);
	if (catacal_render(&m, &pattern, &ro, &img, &diag) ||
	    catacal_truth_make(&m, &pattern, &ro, &t, &diag)) {
		fprintf(stderr, "render failed: %s\n", diag.msg);
		return 1;
	}
	snprintf(path, sizeof path, "%s.pgm", prefix);
	if (catacal_pnm_write(path, &img, &diag))
		return 1;
	snprintf(path, sizeof path, "%s.truth", prefix);
	if (catacal_truth_write(path, &t, &diag))
		return 1;
	catacal_truth_free(&t);
	catacal_image_free(&img);
	return 0;
}

int main(int argc, char **argv)
{
	const char *env = getenv("CATACAL_SWEEP_N");
	int n = env ? atoi(env) : 200;

	catacal_pattern_default(&pattern);
	catacal_detect_params_default(&params);
	params.clock = catacal_detect_host_clock;
	if (argc == 3 && strcmp(argv[1], "--once") == 0)
		return once(argv[2]);
	if (argc == 5 && strcmp(argv[1], "--scene") == 0)
		return scene(strtoull(argv[2], NULL, 10), atoi(argv[3]), argv[4],
		             strtoull(argv[2], NULL, 10) == SEED + 1);
	if (n < 1)
		n = 200;
	table_data();
	table_sweep(n);
	table_accuracy(n / 4 > 20 ? n / 4 : 20);
	table_speed(argv[0]);
	table_memory();
	table_large();
	return 0;
}
