/*
 * The glass wall between the mirror and the print (issue 10 item 2), measured:
 *
 *  1. how far a 1, 2, 3 mm wall (n = 1.5) moves the crossings, 640x480, the bundled
 *     pattern (data/paper.pattern) and camera (data/modern-640x480.truth);
 *  2. calibration WITHOUT and WITH the refraction model, on exact correspondences (the
 *     truth through the wall) and on rendered images through the detector: bias of k,
 *     alpha, dz, the angle between calibrated and true rays over the field from the dark
 *     disc to the rim (catacal_ray_error), and the RMS distance between where the fitted
 *     model puts the crossings and where they really are;
 *  3. why the thickness must be an input: its correlation with the other parameters,
 *     from the analytic Jacobian (8 columns) and a central-difference thickness column;
 *  4. the pattern's diameter: alpha and k per mm of diameter error, and what 0.5 mm
 *     costs in ray angle.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "bench.h"
#include "catacal.h"

#define NP CATACAL_NPARAMS

static struct catacal_model truth_model;
static struct catacal_pattern base_pattern;

struct fit {
	int ok;
	double dk, dalpha, ddz; /* k %, alpha %, dz mm */
	double ray_mean, ray_max; /* deg */
	double rms_real;          /* px: fitted crossings against the real ones */
	int points;
};

/* Exact correspondences: every pattern point the truth sees through @p w within the rim. */
static int exact_points(const struct catacal_pattern *p, const struct catacal_wall *w,
                        struct catacal_point *pts)
{
	const double rim = 0.98 * catacal_model_asymptote_radius(&truth_model);
	const double disc = 0.104 * truth_model.alpha;
	int j, i, n = 0;

	for (j = 0; j < p->vertical_lines; j++)
		for (i = 0; i < p->horizontal_lines; i++) {
			struct catacal_point *q = &pts[n];
			double r;

			q->line = j;
			q->circle = i;
			catacal_pattern_point(p, j, i, q->pw);
			if (catacal_pattern_project(&truth_model, w, q->pw, q->px))
				continue;
			r = hypot(q->px[0] - truth_model.u0, q->px[1] - truth_model.v0);
			if (r < disc + 2 || r > rim - 2 || q->px[0] < 2 || q->px[0] > 637 ||
			    q->px[1] < 2 || q->px[1] > 477)
				continue;
			n++;
		}
	return n;
}

/*
 * Calibrate @p pts with the wall @p assumed (NULL: none) and pattern @p p_assumed (its
 * points replace pw), score against the truth and the real crossings @p real (n_real).
 */
static void calibrate(const struct catacal_point *pts_in, int n,
                      const struct catacal_pattern *p_assumed,
                      const struct catacal_wall *assumed, const double *centre,
                      const struct catacal_point *real, int n_real, int offset,
                      struct fit *out)
{
	struct catacal_point *pts = malloc((size_t)n * sizeof *pts);
	struct catacal_calib_options o;
	struct catacal_calib_report rep;
	struct catacal_ray_error re;
	struct catacal_model e;
	double s2 = 0.0;
	int i, cnt = 0;

	memset(out, 0, sizeof *out);
	if (!pts)
		return;
	memcpy(pts, pts_in, (size_t)n * sizeof *pts);
	for (i = 0; i < n; i++)
		catacal_pattern_point(p_assumed, pts[i].line, pts[i].circle, pts[i].pw);
	catacal_calib_options_default(&o);
	if (assumed)
		o.solve.wall = *assumed;
	catacal_model_default(&e);
	if (centre) {
		o.centre = CATACAL_CALIB_CENTRE_GIVEN;
		e.u0 = centre[0];
		e.v0 = centre[1];
	}
	if (catacal_calib_solve(pts, n, &o, &e, &rep, NULL)) {
		free(pts);
		return;
	}
	out->dk = 100.0 * (e.k / truth_model.k - 1.0);
	out->dalpha = 100.0 * (e.alpha / truth_model.alpha - 1.0);
	out->ddz = e.dz - truth_model.dz;
	if (catacal_ray_error(&truth_model, &e, 0.104 * truth_model.alpha, 0.0, 40, 180, &re) ==
	    CATACAL_OK) {
		out->ray_mean = re.mean_deg;
		out->ray_max = re.max_deg;
	}
	for (i = 0; i < n_real; i++) {
		double pw[3], px[2];

		/* the detector's line 0 is arbitrary: truth line j is its line j - offset */
		catacal_pattern_point(p_assumed,
		                      ((real[i].line - offset) % p_assumed->vertical_lines +
		                       p_assumed->vertical_lines) % p_assumed->vertical_lines,
		                      real[i].circle, pw);
		if (catacal_pattern_project(&e, assumed, pw, px))
			continue;
		s2 += (px[0] - real[i].px[0]) * (px[0] - real[i].px[0]) +
		      (px[1] - real[i].px[1]) * (px[1] - real[i].px[1]);
		cnt++;
	}
	out->rms_real = cnt ? sqrt(s2 / cnt) : NAN;
	out->points = n;
	out->ok = 1;
	free(pts);
}

static void print_fit(const char *what, double t, const char *model, const struct fit *f)
{
	if (!f->ok) {
		printf("| %s | %.0f | %s | failed | | | | | |\n", what, t, model);
		return;
	}
	printf("| %s | %.0f | %s | %d | %+.3f | %+.3f | %+.4f | %.4f / %.4f | %.4f |\n", what, t,
	       model, f->points, f->dk, f->dalpha, f->ddz, f->ray_mean, f->ray_max, f->rms_real);
}

static void shifts(void)
{
	static struct catacal_point plain[CATACAL_PATTERN_MAX_POINTS];
	int t;

	printf("1. how far the wall moves the crossings (640x480, n = 1.5, the truth camera):\n\n");
	printf("| wall (mm) | points | max shift (px) | mean shift (px) | mean radial (px) |\n");
	printf("| --- | --- | --- | --- | --- |\n");
	for (t = 1; t <= 3; t++) {
		struct catacal_pattern p = base_pattern;
		struct catacal_wall w;
		double mx = 0.0, sum = 0.0, rad = 0.0;
		int n, i;

		p.wall_mm = t;
		catacal_pattern_wall(&p, &w);
		n = exact_points(&p, NULL, plain);
		for (i = 0; i < n; i++) {
			double px[2], d, r0, r1;

			catacal_pattern_project(&truth_model, &w, plain[i].pw, px);
			d = hypot(px[0] - plain[i].px[0], px[1] - plain[i].px[1]);
			r0 = hypot(plain[i].px[0] - truth_model.u0, plain[i].px[1] - truth_model.v0);
			r1 = hypot(px[0] - truth_model.u0, px[1] - truth_model.v0);
			mx = fmax(mx, d);
			sum += d;
			rad += r1 - r0;
		}
		printf("| %d | %d | %.3f | %.3f | %+.3f |\n", t, n, mx, sum / n, rad / n);
	}
	printf("\n");
}

static void exact_table(void)
{
	static struct catacal_point pts[CATACAL_PATTERN_MAX_POINTS];
	int t;

	printf("2a. exact correspondences (the truth through the wall), chain with the wall "
	       "unmodelled / modelled;\n    errors = estimate - truth; rays: mean / max angle "
	       "(deg) from the dark disc to the rim;\n    RMS: fitted crossings against the real "
	       "ones (px):\n\n");
	printf("| data | wall (mm) | model | points | k (%%) | alpha (%%) | dz (mm) | rays (deg) "
	       "| RMS (px) |\n| --- | --- | --- | --- | --- | --- | --- | --- | --- |\n");
	for (t = 0; t <= 3; t++) {
		struct catacal_pattern p = base_pattern;
		struct catacal_wall w;
		struct fit f;
		int n;

		p.wall_mm = t;
		catacal_pattern_wall(&p, &w);
		n = exact_points(&p, &w, pts);
		calibrate(pts, n, &p, NULL, NULL, pts, n, 0, &f);
		print_fit("exact", t, "without", &f);
		if (t > 0) {
			calibrate(pts, n, &p, &w, NULL, pts, n, 0, &f);
			print_fit("exact", t, "with", &f);
		}
	}
	printf("\n");
}

static void render_table(void)
{
	static struct catacal_point pts[CATACAL_PATTERN_MAX_POINTS], real[CATACAL_PATTERN_MAX_POINTS];
	struct catacal_detect_result *det = malloc(sizeof *det);
	int t;

	if (!det)
		return;
	printf("2b. rendered 640x480 images (blur 0.7 px, noise 1 gray level, seeded) through "
	       "the detector;\n    RMS against the truth file's real crossings:\n\n");
	printf("| data | wall (mm) | model | points | k (%%) | alpha (%%) | dz (mm) | rays (deg) "
	       "| RMS (px) |\n| --- | --- | --- | --- | --- | --- | --- | --- | --- |\n");
	for (t = 0; t <= 3; t++) {
		struct catacal_pattern p = base_pattern;
		struct catacal_render_options ro;
		struct catacal_truth tr;
		struct catacal_image img;
		struct catacal_wall w;
		struct catacal_diag diag;
		struct fit f;
		int i, n = 0, nd;

		p.wall_mm = t;
		catacal_pattern_wall(&p, &w);
		catacal_render_options_default(&ro);
		ro.width = 640;
		ro.height = 480;
		ro.blur_sigma_px = 0.7;
		ro.noise_sigma = 1.0;
		ro.seed = 77 + t;
		if (catacal_render(&truth_model, &p, &ro, &img, &diag)) {
			printf("| render | %d | - | render failed: %s |\n", t, diag.msg);
			continue;
		}
		if (catacal_truth_make(&truth_model, &p, &ro, &tr, &diag)) {
			catacal_image_free(&img);
			continue;
		}
		for (i = 0; i < tr.npoints; i++)
			if (tr.points[i].visible) {
				real[n].line = tr.points[i].line;
				real[n].circle = tr.points[i].circle;
				memcpy(real[n].pw, tr.points[i].pw, sizeof real[n].pw);
				memcpy(real[n].px, tr.points[i].px, sizeof real[n].px);
				n++;
			}
		if (catacal_detect_image(&img, &p, NULL, det, pts, CATACAL_PATTERN_MAX_POINTS)) {
			printf("| render | %d | - | detection failed |\n", t);
		} else {
			double s2 = 0.0;
			int m = 0, k, votes[CATACAL_PATTERN_MAX_VLINES] = {0}, off = 0;

			nd = det->npoints;
			/* the labelling offset: each detected point votes with its nearest crossing */
			for (i = 0; i < nd; i++) {
				int best = -1;
				double bd = 3.0;

				for (k = 0; k < n; k++) {
					double d = hypot(pts[i].px[0] - real[k].px[0], pts[i].px[1] - real[k].px[1]);

					if (d < bd) {
						bd = d;
						best = k;
					}
				}
				if (best >= 0) {
					votes[((real[best].line - pts[i].line) % p.vertical_lines +
					       p.vertical_lines) % p.vertical_lines]++;
					s2 += bd * bd;
					m++;
				}
			}
			for (k = 1; k < p.vertical_lines; k++)
				if (votes[k] > votes[off])
					off = k;
			calibrate(pts, nd, &p, NULL, det->centre, real, n, off, &f);
			print_fit("render", t, "without", &f);
			if (t > 0) {
				calibrate(pts, nd, &p, &w, det->centre, real, n, off, &f);
				print_fit("render", t, "with", &f);
			}
			printf("| (detection RMS against truth: %.4f px, %d points) | | | | | | | | |\n",
			       m ? sqrt(s2 / m) : NAN, m);
		}
		catacal_truth_free(&tr);
		catacal_image_free(&img);
	}
	free(det);
	printf("\n");
}

/* d(u, v)/d thickness by central differences (step 1e-4 mm). */
static void thickness_column(const struct catacal_wall *w, const double pw[3], double col[2])
{
	const double h = 1e-4;
	struct catacal_wall a = *w, b = *w;
	double pa[2], pb[2];

	a.thickness_mm += h;
	b.thickness_mm -= h;
	catacal_pattern_project(&truth_model, &a, pw, pa);
	catacal_pattern_project(&truth_model, &b, pw, pb);
	col[0] = (pa[0] - pb[0]) / (2 * h);
	col[1] = (pa[1] - pb[1]) / (2 * h);
}

static int invert_spd(double *a, int n)
{
	/* Gauss-Jordan on a small SPD matrix, scaled to unit diagonal first */
	double d[16], inv[16 * 16];
	int i, j, k;

	for (i = 0; i < n; i++) {
		if (!(a[i * n + i] > 0))
			return -1;
		d[i] = 1.0 / sqrt(a[i * n + i]);
	}
	for (i = 0; i < n; i++)
		for (j = 0; j < n; j++) {
			a[i * n + j] *= d[i] * d[j];
			inv[i * n + j] = i == j;
		}
	for (k = 0; k < n; k++) {
		double piv = a[k * n + k];

		if (!(fabs(piv) > 1e-300))
			return -1;
		for (j = 0; j < n; j++) {
			a[k * n + j] /= piv;
			inv[k * n + j] /= piv;
		}
		for (i = 0; i < n; i++)
			if (i != k) {
				double f = a[i * n + k];

				for (j = 0; j < n; j++) {
					a[i * n + j] -= f * a[k * n + j];
					inv[i * n + j] -= f * inv[k * n + j];
				}
			}
	}
	for (i = 0; i < n; i++)
		for (j = 0; j < n; j++)
			a[i * n + j] = inv[i * n + j] * d[i] * d[j];
	return 0;
}

static void correlation(void)
{
	static struct catacal_point pts[CATACAL_PATTERN_MAX_POINTS];
	static const char *const names[NP + 1] = {"u0", "v0", "k", "alpha", "dx", "dy", "dz",
	                                          "psi", "wall"};
	int t;

	printf("3. the wall thickness left free (9 parameters: the analytic 8 columns and a "
	       "central-difference\n   thickness column), Cramer-Rao at 0.1 px, exact "
	       "correspondences of the truth camera:\n\n");
	printf("| wall (mm) | sd(wall) (mm) | corr(wall, alpha) | corr(wall, dz) | corr(wall, k) "
	       "| multiple R(wall; other 8) |\n| --- | --- | --- | --- | --- | --- |\n");
	for (t = 1; t <= 3; t++) {
		struct catacal_pattern p = base_pattern;
		struct catacal_wall w;
		double a[(NP + 1) * (NP + 1)], jtt = 0.0;
		int n, i, j, k;

		p.wall_mm = t;
		catacal_pattern_wall(&p, &w);
		n = exact_points(&p, &w, pts);
		memset(a, 0, sizeof a);
		for (i = 0; i < n; i++) {
			double jp[2 * CATACAL_NPARAMS_EXT], col[2], row[NP + 1];

			catacal_pattern_project_jacobian(&truth_model, &w, pts[i].pw, NULL, jp, NULL);
			thickness_column(&w, pts[i].pw, col);
			for (k = 0; k < 2; k++) {
				for (j = 0; j < NP; j++)
					row[j] = jp[k * CATACAL_NPARAMS_EXT + j];
				row[NP] = col[k];
				for (j = 0; j <= NP; j++) {
					int l;

					for (l = 0; l <= NP; l++)
						a[j * (NP + 1) + l] += row[j] * row[l];
				}
			}
		}
		jtt = a[NP * (NP + 1) + NP];
		if (invert_spd(a, NP + 1)) {
			printf("| %d | singular |\n", t);
			continue;
		}
		{
			const int W = NP;
			double sw = sqrt(a[W * (NP + 1) + W]);
			double c_al = a[W * (NP + 1) + CATACAL_P_ALPHA] /
			              (sw * sqrt(a[CATACAL_P_ALPHA * (NP + 1) + CATACAL_P_ALPHA]));
			double c_dz = a[W * (NP + 1) + CATACAL_P_DZ] /
			              (sw * sqrt(a[CATACAL_P_DZ * (NP + 1) + CATACAL_P_DZ]));
			double c_k = a[W * (NP + 1) + CATACAL_P_K] /
			             (sw * sqrt(a[CATACAL_P_K * (NP + 1) + CATACAL_P_K]));
			/* 1 - R^2 = 1 / (C_ww J_ww) */
			double r2 = 1.0 - 1.0 / (a[W * (NP + 1) + W] * jtt);

			printf("| %d | %.3f | %+.4f | %+.4f | %+.4f | %.5f |\n", t, 0.1 * sw, c_al, c_dz,
			       c_k, sqrt(r2 > 0 ? r2 : 0));
		}
	}
	(void)names;
	printf("\n");
}

static void diameter(void)
{
	static struct catacal_point pts[CATACAL_PATTERN_MAX_POINTS];
	static const double errs[4] = {-0.5, 0.25, 0.5, 1.0};
	struct catacal_pattern p = base_pattern;
	int n, i;

	printf("4. the pattern's diameter given wrong (exact correspondences of the true 55 mm "
	       "pattern, no wall):\n\n");
	printf("| diameter error (mm) | k (%%) | alpha (%%) | dz (mm) | rays (deg) | RMS (px) |\n"
	       "| --- | --- | --- | --- | --- | --- |\n");
	n = exact_points(&p, NULL, pts);
	for (i = 0; i < 4; i++) {
		struct catacal_pattern q = base_pattern;
		struct fit f;

		q.diameter_mm += errs[i];
		calibrate(pts, n, &q, NULL, NULL, pts, n, 0, &f);
		if (!f.ok) {
			printf("| %+.2f | failed |\n", errs[i]);
			continue;
		}
		printf("| %+.2f | %+.3f | %+.3f | %+.4f | %.4f / %.4f | %.4f |\n", errs[i], f.dk,
		       f.dalpha, f.ddz, f.ray_mean, f.ray_max, f.rms_real);
		if (errs[i] == 0.25)
			printf("| (per mm, from +0.25) | %+.2f | %+.2f | %+.3f | | |\n", 4 * f.dk,
			       4 * f.dalpha, 4 * f.ddz);
	}
	printf("\n");
}

/* CPU time of this thread: less disturbed than wall time on a shared machine. */
static double cpu_now(void)
{
	struct timespec ts;

	clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
	return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

/* The cost of the refraction: projections and the whole chain, with and without a wall. */
static void timing(void)
{
	static struct catacal_point pts[CATACAL_PATTERN_MAX_POINTS];
	struct catacal_pattern p = base_pattern;
	struct catacal_wall w, none;
	double t_proj[2], t_chain[2], sink = 0.0;
	int n, k;

	p.wall_mm = 2.0;
	catacal_pattern_wall(&p, &w);
	catacal_wall_none(&none);
	n = exact_points(&p, &w, pts);
	for (k = 0; k < 2; k++) {
		const struct catacal_wall *wp = k ? &w : &none;
		double rep[5], t0;
		int r, it, i;

		for (r = 0; r < 5; r++) {
			t0 = cpu_now();
			for (it = 0; it < 200; it++)
				for (i = 0; i < n; i++) {
					double px[2], jp[2 * CATACAL_NPARAMS_EXT];

					catacal_pattern_project_jacobian(&truth_model, wp, pts[i].pw, px, jp, NULL);
					sink += px[0];
				}
			rep[r] = (cpu_now() - t0) / (200.0 * n);
		}
		t_proj[k] = bench_median(rep, 5);
		for (r = 0; r < 5; r++) {
			struct catacal_calib_options o;
			struct catacal_model e;

			catacal_calib_options_default(&o);
			o.solve.wall = *wp;
			catacal_model_default(&e);
			t0 = cpu_now();
			catacal_calib_solve(pts, n, &o, &e, NULL, NULL);
			rep[r] = cpu_now() - t0;
		}
		t_chain[k] = bench_median(rep, 5);
	}
	printf("5. cost (thread CPU time, median of 5 runs, %d points): projection + Jacobian %.3f us "
	       "without a wall, %.3f us with one (x %.1f);\n   the whole chain (centre, psi, "
	       "Nelder-Mead, LM) %.2f ms without, %.2f ms with (x %.1f)%s\n\n",
	       n, 1e6 * t_proj[0], 1e6 * t_proj[1], t_proj[1] / t_proj[0], 1e3 * t_chain[0],
	       1e3 * t_chain[1], t_chain[1] / t_chain[0], sink == 12345.0 ? " " : "");
}

int main(void)
{
	struct catacal_truth t;
	char path[512];

	snprintf(path, sizeof path, "%s/data/modern-640x480.truth", CATACAL_TOP);
	if (catacal_truth_read(path, &t, NULL)) {
		fprintf(stderr, "bench_glass: cannot read %s\n", path);
		return 1;
	}
	truth_model = t.params.model;
	catacal_truth_free(&t);
	snprintf(path, sizeof path, "%s/data/paper.pattern", CATACAL_TOP);
	if (catacal_pattern_read(path, &base_pattern, NULL)) {
		fprintf(stderr, "bench_glass: cannot read %s\n", path);
		return 1;
	}
	printf("bench_glass: the glass wall (n = 1.5) between mirror and print; camera of "
	       "data/modern-640x480.truth\n(k %.2f, alpha %.2f px, dz %.2f mm), pattern "
	       "data/paper.pattern (%.0f mm).\n\n",
	       truth_model.k, truth_model.alpha, truth_model.dz, base_pattern.diameter_mm);
	shifts();
	exact_table();
	correlation();
	diameter();
	render_table();
	timing();
	return 0;
}
