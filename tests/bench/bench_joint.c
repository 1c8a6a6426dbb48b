/*
 * One cylinder image and planar views of the SAME camera, rendered with truth (issue 17
 * items 3 and the must-show "rays of a planar and of a cylinder calibration within 0.05
 * deg of each other and of the truth"): catacal_render() of the cylinder and
 * catacal_render_board() of the boards, the cylinder detected by the chain's detector, the
 * boards' corners by catacal_corners_find(). Three fits of each trial:
 *
 *   cylinder  catacal_calib_solve() on the detected points (no lens: it cannot have one)
 *   planar    catacal_planar_calibrate() on the found corners (aspect, k1, k2 fitted)
 *   joint     catacal_planar_joint_run() on both
 *
 * Per fit: the parameters' errors against the truth beside the fit's own sd, and the rays:
 * the angle between the fit's and the truth's back-projected rays (both in R_c, nothing
 * aligned) over every 8th pixel of the field (50 px from the centre to the rim, inside the
 * image), mean and worst. Scenes: the camera without a lens, and with a radial lens k1 =
 * LENS_K1 that one cylinder image cannot separate from the mirror.
 *
 * Then (c) the corners: the finder's error against the render's truth beside the sigma it
 * reports (item 3: how far the sigma is from a standard deviation), and (d) the planar
 * rays against the number of views: the same poses with the truth's corners plus Gaussian
 * noise (the noise-limited figure) and with the corners found in the renders.
 *
 *   bench_joint [TRIALS [VIEWS]]     default 4 trials of 12 views
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "bench.h"
#include "catacal.h"

#define COLS 6
#define ROWS 7
#define SQ 30.0
#define LENS_K1 (-0.03)
#define MAXV 64

struct view_data {
	struct catacal_render_board bd;
	int n;                                  /* corners found (0: not found) */
	struct catacal_corner found[COLS * ROWS];
	struct catacal_corner truth[COLS * ROWS]; /* the truth of the same (i, j) */
	int nt;                                 /* truth corners (all of the board) */
	struct catacal_corner tall[COLS * ROWS];
};

static void truth_model(struct catacal_model *m, int lens)
{
	catacal_model_default(m);
	m->u0 = 320.3;
	m->v0 = 241.1;
	m->alpha = 2.0 * 195.72;
	m->aspect = 1.0;
	memset(m->lens, 0, sizeof m->lens);
	if (lens)
		m->lens[CATACAL_LENS_K1] = LENS_K1;
}

static double angle_deg(const double a[3], const double b[3])
{
	double c[3] = {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2],
	               a[0] * b[1] - a[1] * b[0]};

	return atan2(sqrt(c[0] * c[0] + c[1] * c[1] + c[2] * c[2]),
	             a[0] * b[0] + a[1] * b[1] + a[2] * b[2]) * 180.0 / M_PI;
}

/* rays of a and b over the field (every 8th pixel, 50 px .. rim from the truth's centre,
 * and within rmin .. rmax: the annulus the data cover, or 0 .. 1e9) */
static void rays(const struct catacal_model *a, const struct catacal_model *b,
                 const struct catacal_model *t, double rmin, double rmax, double *mean,
                 double *worst)
{
	double rim = 0.98 * catacal_model_asymptote_radius(t), s = 0.0;
	int u, v, k = 0;

	*worst = 0.0;
	for (v = 4; v < 480; v += 8)
		for (u = 4; u < 640; u += 8) {
			double r = hypot(u - t->u0, v - t->v0), ra[3], rb[3], e;

			if (r < 50.0 || r > rim || r < rmin || r > rmax)
				continue;
			if (catacal_model_backproject(a, u, v, ra) || catacal_model_backproject(b, u, v, rb))
				continue;
			e = angle_deg(ra, rb);
			s += e;
			k++;
			*worst = e > *worst ? e : *worst;
		}
	*mean = k ? s / k : NAN;
}

/* a board pose whose every corner is seen; its truth into w */
static int place(const struct catacal_model *m, struct catacal_rng *rng, struct view_data *w)
{
	struct catacal_render_options ro;
	int tries, k;

	catacal_render_options_default(&ro);
	for (tries = 0; tries < 500; tries++) {
		struct catacal_corner_view tv;
		double az = catacal_rng_range(rng, 0, 2 * M_PI);
		double dist = catacal_rng_range(rng, 220, 420), z = catacal_rng_range(rng, -260, -60);

		catacal_render_board_default(&w->bd, COLS, ROWS, SQ);
		w->bd.centre[0] = dist * cos(az);
		w->bd.centre[1] = dist * sin(az);
		w->bd.centre[2] = z;
		w->bd.roll = catacal_rng_range(rng, -M_PI, M_PI);
		w->bd.tilt[0] = catacal_rng_range(rng, -0.6, 0.6);
		w->bd.tilt[1] = catacal_rng_range(rng, -0.6, 0.6);
		if (catacal_render_board(m, &w->bd, &ro, NULL, &tv, NULL) != CATACAL_OK)
			continue;
		if (tv.n == COLS * ROWS) {
			w->nt = tv.n;
			for (k = 0; k < tv.n; k++)
				w->tall[k] = tv.corners[k];
			free(tv.corners);
			return 0;
		}
		free(tv.corners);
	}
	return -1;
}

/* render the board, find its corners, pair them with the truth (nearest, < 2 px) */
static void find(const struct catacal_model *m, struct view_data *w, double noise,
                 uint64_t seed)
{
	struct catacal_render_options ro;
	struct catacal_corner_options o;
	struct catacal_corner_view view;
	struct catacal_image img;
	int k, j;

	w->n = 0;
	catacal_render_options_default(&ro);
	ro.supersample = 3;
	ro.noise_sigma = noise;
	ro.seed = seed;
	if (catacal_render_board(m, &w->bd, &ro, &img, NULL, NULL) != CATACAL_OK)
		return;
	catacal_corner_options_default(&o, COLS, ROWS);
	if (catacal_corners_find(&img, &o, &view, NULL, NULL) == CATACAL_OK) {
		for (k = 0; k < view.n; k++) {
			double best = 2.0;
			int bj = -1;

			for (j = 0; j < w->nt; j++) {
				double d = hypot(view.corners[k].u - w->tall[j].u, view.corners[k].v - w->tall[j].v);

				if (d < best) {
					best = d;
					bj = j;
				}
			}
			if (bj < 0)
				continue;
			w->found[w->n] = view.corners[k];
			w->truth[w->n] = w->tall[bj];
			w->n++;
		}
		free(view.corners);
	}
	catacal_image_free(&img);
}

/* observations: the found corners (noise < 0), or the truth's plus Gaussian noise */
static int make_obs(const struct view_data *w, int nv, double noise, struct catacal_rng *rng,
                    struct catacal_planar_obs *obs, struct catacal_planar_view *views)
{
	int v, k, n = 0;

	for (v = 0; v < nv; v++) {
		const struct catacal_corner *c = noise < 0.0 ? w[v].found : w[v].tall;
		int cnt = noise < 0.0 ? w[v].n : w[v].nt;

		memset(&views[v], 0, sizeof views[v]);
		views[v].enabled = 1;
		for (k = 0; k < cnt; k++) {
			obs[n].view = v;
			obs[n].x = c[k].i * SQ;
			obs[n].y = c[k].j * SQ;
			obs[n].u = c[k].u + (noise > 0.0 ? noise * catacal_rng_normal(rng) : 0.0);
			obs[n].v = c[k].v + (noise > 0.0 ? noise * catacal_rng_normal(rng) : 0.0);
			n++;
		}
	}
	return n;
}

/* the cylinder rendered with the truth's lens as the renderer's, detected */
static int cylinder(const struct catacal_model *t, double noise, uint64_t seed,
                    struct catacal_point **pts)
{
	struct catacal_render_options ro;
	struct catacal_chain_options co;
	struct catacal_pattern pat;
	struct catacal_model m = *t;
	struct catacal_image img;
	struct catacal_chain *ch;
	int n = -1;

	catacal_pattern_default(&pat);
	catacal_render_options_default(&ro);
	ro.noise_sigma = noise;
	ro.blur_sigma_px = 0.7;
	ro.seed = seed;
	ro.lens_k1 = t->lens[CATACAL_LENS_K1];
	memset(m.lens, 0, sizeof m.lens);
	if (catacal_render(&m, &pat, &ro, &img, NULL) != CATACAL_OK)
		return -1;
	ch = catacal_chain_new();
	catacal_chain_options_default(&co);
	if (ch && catacal_chain_detect(ch, &img, &pat, &co, NULL) == CATACAL_OK) {
		*pts = malloc((size_t)ch->n * sizeof **pts);
		if (*pts) {
			memcpy(*pts, ch->pts, (size_t)ch->n * sizeof **pts);
			n = ch->n;
		}
	}
	catacal_chain_free(ch);
	catacal_image_free(&img);
	return n;
}

struct fit_stats {
	double err[6], sd[6]; /* u0, v0, k, alpha, k1 (pinhole), aspect: summed squares */
	double ray_mean, ray_worst;   /* the whole field */
	double cov_mean, cov_worst;   /* the annulus the data cover */
	int ok;
};

/* the annulus of the data: radii from the truth's centre of every point seen */
static void data_radii(const struct catacal_model *t, const struct catacal_planar_obs *obs,
                       int n, const struct catacal_point *pts, int np, double r[2])
{
	int i;

	r[0] = 1e9;
	r[1] = 0.0;
	for (i = 0; i < n + np; i++) {
		double u = i < n ? obs[i].u : pts[i - n].px[0], v = i < n ? obs[i].v : pts[i - n].px[1];
		double d = hypot(u - t->u0, v - t->v0);

		r[0] = d < r[0] ? d : r[0];
		r[1] = d > r[1] ? d : r[1];
	}
}

static void add(struct fit_stats *s, const struct catacal_model *e, const struct catacal_model *t,
                const double sd[6], const double rr[2])
{
	double d[6] = {e->u0 - t->u0, e->v0 - t->v0, e->k - t->k, e->alpha - t->alpha,
	               e->lens[0] - t->lens[0], e->aspect - t->aspect};
	double mn, wo;
	int i;

	for (i = 0; i < 6; i++) {
		s->err[i] += d[i] * d[i];
		s->sd[i] += sd[i] * sd[i];
	}
	rays(e, t, t, 0.0, 1e9, &mn, &wo);
	s->ray_mean += mn;
	s->ray_worst = wo > s->ray_worst ? wo : s->ray_worst;
	rays(e, t, t, rr[0], rr[1], &mn, &wo);
	s->cov_mean += mn;
	s->cov_worst = wo > s->cov_worst ? wo : s->cov_worst;
	s->ok++;
}

/* one scene; @p synth > 0: the boards' corners are the truth's plus Gaussian noise of that
 * many px instead of those found in the renders (the cylinder is rendered and detected) */
static void scene(int lens, double synth, int trials, int nv)
{
	static const char *const names[4] = {"cylinder", "planar", "joint", "planar k1"};
	struct fit_stats st[4];
	struct catacal_model t;
	struct catacal_rng rng;
	double pc_mean = 0.0, pc_worst = 0.0, pc_cmean = 0.0, pc_cworst = 0.0, zsum = 0.0, esum = 0.0, ssum = 0.0;
	int tr, f, pc_n = 0, ncorner = 0, found_views = 0, zin = 0;

	memset(st, 0, sizeof st);
	truth_model(&t, lens);
	catacal_rng_seed(&rng, 4200 + (uint64_t)lens);
	printf("(%s%s) %d trials, %d views of a %dx%d board (%.0f mm) and one cylinder image; truth "
	       "u0 %.1f v0 %.1f k %.2f alpha %.2f, lens k1 %.3f; board corners: ",
	       lens ? "b" : "a", synth > 0.0 ? "'" : "", trials, nv, COLS, ROWS, SQ, t.u0, t.v0, t.k,
	       t.alpha, t.lens[0]);
	if (synth > 0.0)
		printf("the truth's + %.3f px Gaussian noise\n", synth);
	else
		printf("found in the renders (noise 2 gray levels)\n");
	for (tr = 0; tr < trials; tr++) {
		static struct view_data w[MAXV];
		static struct catacal_planar_obs obs[MAXV * COLS * ROWS];
		struct catacal_planar_view views[MAXV];
		struct catacal_planar_joint_options jo;
		struct catacal_planar_joint_report jr;
		struct catacal_planar_joint_alone al;
		struct catacal_calib_options co;
		struct catacal_calib_report cr;
		struct catacal_point *pts = NULL;
		struct catacal_model mc, mj;
		double rr[2];
		int v, n, np, k;

		for (v = 0; v < nv; v++) {
			if (place(&t, &rng, &w[v])) {
				printf("no pose for view %d\n", v);
				return;
			}
			if (synth > 0.0)
				continue;
			find(&t, &w[v], 2.0, 1000 * (uint64_t)tr + (uint64_t)v);
			found_views += w[v].n > 0;
			for (k = 0; k < w[v].n; k++) { /* (c): error against the reported sigma */
				double eu = w[v].found[k].u - w[v].truth[k].u;
				double ev = w[v].found[k].v - w[v].truth[k].v;
				double sg = w[v].found[k].sigma;

				esum += eu * eu + ev * ev;
				ssum += 2.0 * sg * sg;
				ncorner++;
				if (sg > 0.0) {
					zsum += (eu * eu + ev * ev) / (sg * sg);
					zin++;
				}
			}
		}
		np = cylinder(&t, 2.0, 77 + (uint64_t)tr, &pts);
		n = make_obs(w, nv, synth > 0.0 ? synth : -1.0, &rng, obs, views);
		if (np < 10 || n < 8) {
			printf("trial %d: cylinder %d points, %d corners: skipped\n", tr, np, n);
			free(pts);
			continue;
		}
		data_radii(&t, obs, n, pts, np, rr);
		/* the cylinder alone, aspect 1 held (the truth's), no lens */
		catacal_calib_options_default(&co);
		memset(&mc, 0, sizeof mc);
		mc.aspect = 1.0;
		if (catacal_calib_solve(pts, np, &co, &mc, &cr, NULL) == CATACAL_OK && cr.refined) {
			double sd[6] = {cr.lm.sd[CATACAL_P_U0], cr.lm.sd[CATACAL_P_V0], cr.lm.sd[CATACAL_P_K],
			                cr.lm.sd[CATACAL_P_ALPHA], 0.0, 0.0};

			add(&st[0], &mc, &t, sd, rr);
		}
		catacal_planar_joint_options_default(&jo);
		if (catacal_planar_joint_run(obs, n, views, nv, pts, np, &jo, &mj, &jr, &al, NULL) ==
		    CATACAL_OK) {
			double km1 = mj.k - 1.0;
			double sdj[6] = {jr.sd[CATACAL_PLANAR_U0], jr.sd[CATACAL_PLANAR_V0], jr.sd_k,
			                 jr.sd_alpha, jr.sd[CATACAL_PLANAR_K1] * km1 * km1,
			                 jr.sd[CATACAL_PLANAR_ASPECT]};

			add(&st[2], &mj, &t, sdj, rr);
			if (al.planar_rc == CATACAL_OK) {
				const struct catacal_planar_report *p = &al.planar_report;
				double kp = al.planar.k - 1.0;
				double sdp[6] = {p->sd[CATACAL_PLANAR_U0], p->sd[CATACAL_PLANAR_V0], p->sd_k,
				                 p->sd_alpha, p->sd[CATACAL_PLANAR_K1] * kp * kp,
				                 p->sd[CATACAL_PLANAR_ASPECT]};
				double mn, wo;

				add(&st[1], &al.planar, &t, sdp, rr);
				if (st[0].ok) {
					rays(&al.planar, &mc, &t, 0.0, 1e9, &mn, &wo);
					pc_mean += mn;
					pc_worst = wo > pc_worst ? wo : pc_worst;
					rays(&al.planar, &mc, &t, rr[0], rr[1], &mn, &wo);
					pc_cmean += mn;
					pc_cworst = wo > pc_cworst ? wo : pc_cworst;
					pc_n++;
				}
			}
			if (tr == 0)
				printf("    trial 0: %d cylinder points, %d of %d views found, %d corners; joint "
				       "sigma board %.3f px, cylinder %.4f px, %d views rejected; data radii "
				       "%.0f .. %.0f px\n",
				       np, jr.views_used + jr.views_rejected, nv, n, jr.sigma_board_px,
				       jr.sigma_cyl_px, jr.views_rejected, rr[0], rr[1]);
		}
		{ /* the views alone with k1 only (k2 held at 0) */
			struct catacal_planar_options po;
			struct catacal_planar_report pr;
			struct catacal_model mp;

			catacal_planar_options_default(&po);
			po.fit_radial = CATACAL_PLANAR_RADIAL_K1;
			memset(&mp, 0, sizeof mp);
			for (v = 0; v < nv; v++)
				views[v].enabled = 1;
			if (catacal_planar_run(obs, n, views, nv, &po, &mp, &pr, NULL) == CATACAL_OK) {
				double kp = mp.k - 1.0;
				double sdp[6] = {pr.sd[CATACAL_PLANAR_U0], pr.sd[CATACAL_PLANAR_V0], pr.sd_k,
				                 pr.sd_alpha, pr.sd[CATACAL_PLANAR_K1] * kp * kp,
				                 pr.sd[CATACAL_PLANAR_ASPECT]};

				add(&st[3], &mp, &t, sdp, rr);
			}
		}
		free(pts);
	}
	printf("%-9s %5s | %-17s %-17s %-17s %-19s %-19s | %-21s | %-21s\n", "fit", "runs",
	       "u0 err / sd px", "v0 err / sd px", "k err / sd", "alpha err / sd px", "k1 err / sd",
	       "rays: data's annulus", "whole field (deg)");
	for (f = 0; f < 4; f++) {
		const struct fit_stats *s = &st[f];
		double r[6];
		int i;

		if (!s->ok) {
			printf("%-9s %5d | (failed)\n", names[f], 0);
			continue;
		}
		for (i = 0; i < 6; i++)
			r[i] = sqrt(s->err[i] / s->ok);
		printf("%-9s %5d | %7.3f / %-7.3f %7.3f / %-7.3f %7.4f / %-7.4f %8.3f / %-8.3f %8.5f / "
		       "%-8.5f | %8.4f / %-8.4f | %8.4f / %-8.4f\n",
		       names[f], s->ok, r[0], sqrt(s->sd[0] / s->ok), r[1], sqrt(s->sd[1] / s->ok), r[2],
		       sqrt(s->sd[2] / s->ok), r[3], sqrt(s->sd[3] / s->ok), r[4],
		       sqrt(s->sd[4] / s->ok), s->cov_mean / s->ok, s->cov_worst, s->ray_mean / s->ok,
		       s->ray_worst);
	}
	if (pc_n)
		printf("planar vs cylinder rays: data's annulus mean %.4f deg, worst %.4f deg; whole "
		       "field mean %.4f, worst %.4f (%d trials)\n",
		       pc_cmean / pc_n, pc_cworst, pc_mean / pc_n, pc_worst, pc_n);
	printf("(errors: RMS over the runs; sd: the fit's own, RMS over the runs; cylinder: aspect "
	       "held at 1, lens none)\n");
	if (synth > 0.0) {
		printf("\n");
		return;
	}
	printf("corners: %d found in %d views; error RMS %.4f px per coordinate against a reported "
	       "sigma RMS %.4f px: ratio %.2f; mean (error / sigma)^2 per coordinate %.1f\n\n",
	       ncorner, found_views, ncorner ? sqrt(esum / (2.0 * ncorner)) : NAN,
	       ncorner ? sqrt(ssum / (2.0 * ncorner)) : NAN,
	       ssum > 0.0 ? sqrt(esum / ssum) : NAN, zin ? zsum / (2.0 * zin) : NAN);
}

/* (c) the corners' reported sigma against their error, by condition */
static void corner_sigma(int poses)
{
	static const double noises[] = {0.0, 2.0, 5.0, 8.0};
	struct catacal_model t;
	struct catacal_rng rng;
	int z;

	truth_model(&t, 0);
	printf("(c) corner sigma against the error (render truth), %d poses per noise level, "
	       "per coordinate\n", poses);
	printf("%-10s %7s %12s %12s %8s %14s %12s %14s\n", "noise", "corners", "error RMS",
	       "sigma RMS", "ratio", "mean (e/s)^2", "|e| > 3 s", "radial mean");
	catacal_rng_seed(&rng, 6200); /* SIGMA_SCALE of corners.c came from seed 6100 */
	for (z = 0; z < (int)(sizeof noises / sizeof noises[0]); z++) {
		double es = 0.0, ss = 0.0, zz = 0.0, er = 0.0;
		int p, k, nc = 0, out3 = 0;

		for (p = 0; p < poses; p++) {
			static struct view_data w;

			if (place(&t, &rng, &w))
				continue;
			find(&t, &w, noises[z], 7000 + (uint64_t)p);
			for (k = 0; k < w.n; k++) {
				double e[2] = {w.found[k].u - w.truth[k].u, w.found[k].v - w.truth[k].v};
				double sg = w.found[k].sigma;
				int c;

				if (!(sg > 0.0))
					continue;
				{ /* the error along the radius from the centre: a bias the poses cannot take */
					double du = w.truth[k].u - t.u0, dv = w.truth[k].v - t.v0;

					er += (e[0] * du + e[1] * dv) / hypot(du, dv);
				}
				for (c = 0; c < 2; c++) {
					es += e[c] * e[c];
					ss += sg * sg;
					zz += e[c] * e[c] / (sg * sg);
					out3 += fabs(e[c]) > 3.0 * sg;
					nc++;
				}
			}
		}
		printf("%-10.1f %7d %12.4f %12.4f %8.2f %14.2f %11.2f%% %+14.4f\n", noises[z], nc / 2,
		       nc ? sqrt(es / nc) : NAN, nc ? sqrt(ss / nc) : NAN, ss > 0 ? sqrt(es / ss) : NAN,
		       nc ? zz / nc : NAN, nc ? 100.0 * out3 / nc : NAN, nc ? er / (nc / 2) : NAN);
	}
	printf("(a standard deviation would give ratio 1, mean (e/s)^2 1 and 0.27 %% beyond 3 s; "
	       "radial mean: px, + outwards)\n\n");
}

/* (d) planar rays against the number of views: truth + Gaussian noise, and the found corners */
static void views_sweep(int trials)
{
	static const int counts[] = {6, 12, 24, 48};
	static const double noises[] = {0.05, 0.1, -1.0, 0.05};
	struct catacal_model t;
	struct catacal_rng rng;
	int c, z;

	truth_model(&t, 0);
	printf("(d) planar alone (aspect, k1, k2 fitted) on the lens-free camera: rays vs truth over "
	       "the boards' annulus, mean / worst deg, %d trials each\n", trials);
	printf("%-8s", "views");
	for (z = 0; z < 4; z++)
		if (z == 3)
			printf(" | k1 only, truth + %.2f px", noises[z]);
		else if (noises[z] > 0.0)
			printf(" | truth + %.2f px noise   ", noises[z]);
		else
			printf(" | corners found (noise 2) ");
	printf("\n");
	catacal_rng_seed(&rng, 5100);
	for (c = 0; c < (int)(sizeof counts / sizeof counts[0]); c++) {
		int nv = counts[c];

		printf("%-8d", nv);
		for (z = 0; z < 4; z++) {
			double sm = 0.0, sw = 0.0;
			int tr, ok = 0;

			if (noises[z] < 0.0 && nv > 24) {
				printf(" | %-24s", "(not run: render time)");
				continue;
			}
			for (tr = 0; tr < trials; tr++) {
				static struct view_data w[MAXV];
				static struct catacal_planar_obs obs[MAXV * COLS * ROWS];
				struct catacal_planar_view views[MAXV];
				struct catacal_planar_options po;
				struct catacal_model m;
				double mn, wo;
				int v, n;

				for (v = 0; v < nv; v++) {
					if (place(&t, &rng, &w[v]))
						break;
					if (noises[z] < 0.0)
						find(&t, &w[v], 2.0, 9000 + 100 * (uint64_t)tr + (uint64_t)v);
				}
				if (v < nv)
					continue;
				n = make_obs(w, nv, noises[z], &rng, obs, views);
				catacal_planar_options_default(&po);
				if (z == 3)
					po.fit_radial = CATACAL_PLANAR_RADIAL_K1;
				memset(&m, 0, sizeof m);
				if (catacal_planar_run(obs, n, views, nv, &po, &m, NULL, NULL) != CATACAL_OK)
					continue;
				{
					double rr[2];

					data_radii(&t, obs, n, NULL, 0, rr);
					rays(&m, &t, &t, rr[0], rr[1], &mn, &wo);
				}
				sm += mn;
				sw += wo;
				ok++;
			}
			if (ok)
				printf(" | %8.4f / %-8.4f (%2d) ", sm / ok, sw / ok, ok);
			else
				printf(" | %-24s", "(all failed)");
		}
		printf("\n");
	}
	printf("(worst: mean over the trials of each trial's worst pixel)\n");
}

int main(int argc, char **argv)
{
	int trials = argc > 1 ? atoi(argv[1]) : 4;
	int nv = argc > 2 ? atoi(argv[2]) : 12;

	if (trials < 1 || nv < 3 || nv > MAXV) {
		fprintf(stderr, "usage: bench_joint [TRIALS [VIEWS 3 .. %d]]\n", MAXV);
		return 2;
	}
	printf("== one cylinder image and planar views of one camera, rendered (640x480, noise 2 "
	       "gray levels)\n\n");
	scene(0, -1.0, trials, nv);
	scene(1, -1.0, trials, nv);
	scene(0, 0.064, trials, nv);
	scene(1, 0.064, trials, nv);
	corner_sigma(12 * trials);
	views_sweep(trials);
	return 0;
}
