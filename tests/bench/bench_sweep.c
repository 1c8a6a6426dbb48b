/*
 * The sweep of real cameras and targets (issue 10's "Must show", issue 11 item 5): seeded
 * renders that draw every factor of catacal/render.h at random over wide ranges, each
 * detected with the host chain of catacal-calib (src/host/chain.c) and calibrated, and
 * measured against the render's truth. Prints one table row for the sweep with every
 * factor drawn and one row per factor alone (that factor drawn, the others off), then the
 * failures with their reasons. Asserts nothing.
 *
 *   bench_sweep [N [M]]    N scenes with every factor (default 12), M per factor alone
 *                          (default N / 12, at least 1); `make sweep` runs 1000 and 100
 *   bench_sweep --scene I [FACTOR] OUT   write scene I (of the all-factor sweep, or of
 *                          FACTOR's) as OUT.pgm / OUT.ppm and OUT.truth
 *   bench_sweep --part K P N M   the scenes of index K mod P only, one raw line each (to
 *                          run a sweep as P processes)
 *   bench_sweep --tables RAW...  the tables of those raw lines
 *   bench_sweep --seeds I [FACTOR] K   scene I under K noise draws: the calibration
 *                          errors' mean and spread against the predicted sd
 *   bench_sweep --lens-grid M   M lens scenes per radial k1 of a grid (and with
 *                          tangential terms): acceptance and real ray errors
 *   bench_sweep --heading ... / --heading-mirrored ...  any of the above with a heading
 *                          mark on the pattern: labels must then agree with no shift
 *                          (a wrong heading counts every point wrong); mirrored: every
 *                          image flipped left-right, each should fail with -116
 *
 * Per scene: detection success (the chain's return code), wrong labels (detected points
 * whose label, after the labelling shift the majority agrees on, names neither their
 * nearest projected truth crossing nor one within 1 px of them: a crossing the truth
 * calls invisible, e.g. at a bar's edge, is still where the image shows it), recall (correctly labelled points among the truth's points
 * with a margin >= 1.5 px), the RMS against where the crossings really are (truth format
 * 2: after the lens, the aspect, the mirror, the strip), the calibration's errors against
 * the truth in units of its Cramér-Rao sd at the measured detection noise (the solver's
 * covariance rescaled from its residual sigma to the RMS per coordinate against the
 * truth), and the angle between the calibrated rays and the truth: catacal_ray_error()
 * against the truth's single-viewpoint model, and against the real rays of the render
 * (catacal_render_ray(): lens, traced mirror), from the camera's disc to the rim.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "bench.h"
#include "catacal/chain.h"
#include "catacal.h"
#include "catacal/imageio.h"
#include "catacal/render.h"
#include "catacal/validate.h"
#include "sweep.h"

#ifndef M_PI
#define M_PI 3.14159265358979323846
#endif

#define SEED 20261218u
#define DEG (M_PI / 180.0)

/* The factors, each drawn over a range wider than real rigs (within "the pattern shows"). */
enum factor {
	F_NOISE,      /* Gaussian noise 0..8 and blur 0..1.5 px */
	F_LENS,       /* k1 -0.3..0.1, k2 -0.05..0.05, p1, p2 +-0.002 */
	F_ASPECT,     /* 0.95..1.05 */
	F_DEFOCUS,    /* blur growing to 0.5..3 px at the rim */
	F_MOTION,     /* rotational motion blur 0.05..0.5 deg */
	F_TILT,       /* mirror tilt 0..1.5 deg, any azimuth */
	F_PINHOLE,    /* lateral <= 0.5 mm, axial -0.5..0.5 mm */
	F_PTILT,      /* strip tilt -1..1 deg about X and Y */
	F_HELIX,      /* -3..3 mm per turn */
	F_SEAM,       /* gap or overlap -3..3 mm */
	F_WIDTH,      /* line width variation 0.1..0.6 */
	F_DIAMETER,   /* -0.5..0.5 mm off the file's */
	F_SHOT,       /* full well 2000..40000 e-, gain 1..8, read 0..20 e- */
	F_EXPOSURE,   /* -2..1.5 stops */
	F_BAYER,      /* RGGB + demosaic, tints 0.6..1.6 */
	F_LIGHT,      /* one-sided light: ratio 2..30 across the rim (log-uniform), any side */
	F_VIGNET,     /* vignetting 0.2..0.7 and a linear gradient 0..0.6 per rim radius */
	F_HIGHLIGHT,  /* 50..400 gray levels */
	F_WINDOWS,    /* 1..4 windows and 1..4 dark objects */
	F_BARS,       /* 0..2 bars and 1..2 cables */
	F_OCCLUDERS,  /* 1..2 wedges 3..15 deg */
	F_CLUTTER,    /* cluttered background */
	F_JPEG,       /* quality 50..95, colour 4:2:0 or 4:2:2 */
	F_SIZE,       /* 320x240 .. 2592x1944 */
	F_WALL,       /* the print on the outside of a glass wall 1..3 mm, n 1.45..1.55 (the
	                 pattern file says so: the chain models the refraction) */
	F_COUNT
};

static const char *const factor_name[F_COUNT] = {
	"noise+blur", "lens", "aspect", "defocus", "motion", "mirror-tilt", "pinhole",
	"pattern-tilt", "helix", "seam", "line-width", "diameter", "shot-noise", "exposure",
	"bayer+tint", "one-sided", "vignet+grad", "highlight", "windows", "bars+cables",
	"occluders", "clutter", "jpeg", "size", "glass-wall",
};

static const int sizes[][2] = {{320, 240}, {640, 480}, {1280, 960}, {1920, 1440}, {2592, 1944}};

struct scene {
	struct catacal_pattern pat; /* the pattern file's, with the wall of F_WALL */
	struct catacal_model m;
	struct catacal_render_options o;
	unsigned factors; /* bit per enum factor */
	int jpeg_colour;
};

/* --seeds: added to each scene's render seed (the same scene, another noise draw) */
static uint64_t noise_seed;

/* --lens-grid: the lens of every scene replaced by this one (when set) */
static int lens_set;
static double lens_given[4];

/* Scene @p index: every factor of @p mask drawn with probability @p p (1: always). */
static void make_scene(const struct catacal_pattern *pat, uint64_t seed, int index,
                       unsigned mask, double p, struct scene *sc)
{
	struct sweep_ranges sr;
	struct catacal_rng rng, rwall;
	struct catacal_render_options *o = &sc->o;
	int w = 640, h = 480, f, k;
	unsigned wall = 1u << F_WALL;

	/* the wall has its own generator, and the masks in the seeds leave it out: the other
	 * factors draw the scenes they drew before it was added */
	catacal_rng_seed(&rng, seed * 7777777u + (uint64_t)index * 31u + (mask & ~wall));
	catacal_rng_seed(&rwall, seed * 7777777u + (uint64_t)index * 31u + 0x5a11u);
	sc->factors = 0;
	for (f = 0; f < F_COUNT; f++)
		if (f != F_WALL && (mask >> f & 1u) && catacal_rng_uniform(&rng) < p)
			sc->factors |= 1u << f;
	if ((mask & wall) && catacal_rng_uniform(&rwall) < p)
		sc->factors |= wall;
	sc->pat = *pat;
	if (sc->factors & wall) {
		sc->pat.wall_mm = catacal_rng_range(&rwall, 1.0, 3.0);
		sc->pat.wall_index = catacal_rng_range(&rwall, 1.45, 1.55);
		sc->pat.print_face = CATACAL_PRINT_OUTER;
	}
	mask &= ~wall;
	if (sc->factors & 1u << F_SIZE) {
		k = (int)catacal_rng_below(&rng, 5);
		w = sizes[k][0];
		h = sizes[k][1];
	}
	sweep_ranges_default(&sr);
	sr.width = w;
	sr.height = h;
	sr.centre_max_px *= h / 480.0;
	/* the camera and the pattern pose: issue 4's ranges (tools/sweep.c) */
	sweep_scene(&sr, pat, seed ^ ((uint64_t)mask << 32), index, &sc->m, o, NULL);
	/* the base imaging: mild noise and blur, nothing else */
	o->noise_sigma = 1.0;
	o->blur_sigma_px = 0.5;
	o->gradient[0] = o->gradient[1] = 0.0;
	o->vignetting = 0.0;
	o->occluders = 0;
	o->clutter = 0;
	o->supersample = w <= 640 ? 2 : 1; /* the samples are box-filtered: S = 1 antialiases too */
	sc->jpeg_colour = 0;
#define ON(x) (sc->factors & 1u << (x))
#define U(lo, hi) catacal_rng_range(&rng, lo, hi)
	if (ON(F_NOISE)) {
		o->noise_sigma = U(0.0, 8.0);
		o->blur_sigma_px = U(0.0, 1.5);
	}
	if (ON(F_LENS)) {
		o->lens_k1 = U(-0.3, 0.1);
		o->lens_k2 = U(-0.05, 0.05);
		o->lens_p1 = U(-0.002, 0.002);
		o->lens_p2 = U(-0.002, 0.002);
	}
	if (ON(F_ASPECT))
		sc->m.aspect = U(0.95, 1.05);
	if (ON(F_DEFOCUS))
		o->defocus_rim_px = U(0.5, 3.0);
	if (ON(F_MOTION))
		o->motion_blur = U(0.05, 0.5) * DEG;
	if (ON(F_TILT)) {
		o->mirror_tilt = U(0.0, 1.5) * DEG;
		o->mirror_tilt_azimuth = U(-M_PI, M_PI);
	}
	if (ON(F_PINHOLE)) {
		double a = U(-M_PI, M_PI), r = U(0.0, 0.5);

		o->pinhole_offset_mm[0] = r * cos(a);
		o->pinhole_offset_mm[1] = r * sin(a);
		o->pinhole_offset_mm[2] = U(-0.5, 0.5);
	}
	if (ON(F_PTILT)) {
		o->pattern_tilt[0] = U(-1.0, 1.0) * DEG;
		o->pattern_tilt[1] = U(-1.0, 1.0) * DEG;
	}
	if (ON(F_HELIX))
		o->helix_pitch_mm = U(-3.0, 3.0);
	if (ON(F_SEAM)) {
		o->seam_mm = U(-3.0, 3.0);
		o->seam_azimuth = U(-M_PI, M_PI);
	}
	if (ON(F_WIDTH))
		o->line_width_var = U(0.1, 0.6);
	if (ON(F_DIAMETER))
		o->diameter_error_mm = U(-0.5, 0.5);
	if (ON(F_SHOT)) {
		o->full_well = U(2000.0, 40000.0);
		o->iso_gain = U(1.0, 8.0);
		o->read_noise_e = U(0.0, 20.0);
	}
	if (ON(F_EXPOSURE))
		o->exposure_ev = U(-2.0, 1.5);
	if (ON(F_BAYER)) {
		o->bayer = 1;
		o->tint[0] = U(0.6, 1.6);
		o->tint[1] = 1.0;
		o->tint[2] = U(0.6, 1.6);
	}
	if (ON(F_LIGHT)) {
		o->light_ratio = exp(U(log(2.0), log(30.0)));
		o->light_azimuth = U(-M_PI, M_PI);
	}
	if (ON(F_VIGNET)) {
		double a = U(-M_PI, M_PI), g = U(0.0, 0.6);

		o->vignetting = U(0.2, 0.7);
		o->gradient[0] = g * cos(a);
		o->gradient[1] = g * sin(a);
	}
	if (ON(F_HIGHLIGHT))
		o->highlight = U(50.0, 400.0);
	if (ON(F_WINDOWS)) {
		o->windows = 1 + (int)catacal_rng_below(&rng, 4);
		o->dark_objects = 1 + (int)catacal_rng_below(&rng, 4);
	}
	if (ON(F_BARS)) {
		o->bars = (int)catacal_rng_below(&rng, 3);
		o->cables = 1 + (int)catacal_rng_below(&rng, 2);
	}
	if (ON(F_OCCLUDERS)) {
		o->occluders = 1 + (int)catacal_rng_below(&rng, 2);
		for (k = 0; k < o->occluders; k++) {
			o->occluder_azimuth[k] = U(-M_PI, M_PI);
			o->occluder_width[k] = U(3.0, 15.0) * DEG;
		}
	}
	if (ON(F_CLUTTER))
		o->clutter = 1;
	if (ON(F_JPEG)) {
		o->jpeg_quality = 50 + (int)catacal_rng_below(&rng, 46);
		o->jpeg_subsampling = catacal_rng_uniform(&rng) < 0.5 ? 420 : 422;
		o->colour = 1;
		sc->jpeg_colour = 1;
	}
#undef U
#undef ON
	o->seed += noise_seed;
	if (lens_set) {
		o->lens_k1 = lens_given[0];
		o->lens_k2 = lens_given[1];
		o->lens_p1 = lens_given[2];
		o->lens_p2 = lens_given[3];
	}
}

/* What one scene gave. */
struct outcome {
	int drawn;        /* scenes drawn (redraws of scenes whose pattern does not show) */
	int rc;           /* detection, then calibration code */
	int stage;        /* 0 render, 1 detection, 2 calibration, 3 done */
	char msg[CATACAL_DIAG_MAX];
	int visible;      /* truth points with margin >= 1.5 px */
	int found, right, wrong;
	double sse;       /* squared errors of the right points, px^2 */
	double zmax;      /* largest |error| / sd over u0, v0, k, alpha, dz, psi */
	double z[6];
	double err[6];    /* calibration - truth of u0, v0, k, alpha, dz, psi */
	double sd_iid[6]; /* the solver's sd rescaled to the measured noise (independent) */
	double sd_det[6]; /* the chain's sd at the detector's correlated noise (cov_det) */
	double zdet;      /* largest |error| / sd_det */
	double ray_mean, ray_max;   /* catacal_ray_error against the truth's model, deg */
	double real_mean, real_max; /* against the render's real rays, deg */
	double sigma;     /* measured detection noise per coordinate, px */
	double seconds;
	int accepted;     /* catacal_chain_accept(), the tools' acceptance: 1 accepted, 0 refused
	                     (msg says why), -1 not reached */
	int index;        /* the scene's index in its sweep (--scene I reproduces it) */
	/* the scene's factors the per-value tables need (raw lines after the acceptance) */
	double k1;        /* the camera lens's radial k1 (0: no lens) */
	double aspect;    /* the pixel aspect */
	double seam_mm;   /* the seam's gap (> 0) or overlap */
	int lens_msg;     /* refused with the strong-lens message */
	int seam_kept;    /* the chain modelled a seam */
	int within_det;   /* of the 6 parameters, those within 2 sd_det of the truth (-1: none) */
	double zdet_fit;  /* zdet with sd_det widened by the fit test's ratio when above 1 (the
	                     residual's errors beyond the predicted noise) */
};

/* --heading: the pattern has a heading mark, so the labels must agree with no shift;
 * --heading-mirrored: and every image is flipped left-right (a mirrored strip) */
static int heading_mode;

/* Flip an image left-right in place (GREY8 or RGB24). */
static void flip_image(struct catacal_image *img)
{
	int bpp = img->format == CATACAL_PIXFMT_RGB24 ? 3 : 1, x, y, c;

	for (y = 0; y < img->height; y++) {
		uint8_t *row = img->data + (size_t)y * (size_t)img->stride;

		for (x = 0; x < img->width / 2; x++)
			for (c = 0; c < bpp; c++) {
				uint8_t t = row[bpp * x + c];

				row[bpp * x + c] = row[bpp * (img->width - 1 - x) + c];
				row[bpp * (img->width - 1 - x) + c] = t;
			}
	}
}

/*
 * A truth crossing with a projection (truth_make() gives those without one margin -1 and
 * pixel (0, 0)); its margin may be negative (under a bar, in an occluder's edge): the
 * crossing is still where the image shows it.
 */
static int projected(const struct catacal_truth_point *tp)
{
	return !(tp->margin == -1.0 && tp->px[0] == 0.0 && tp->px[1] == 0.0);
}

/* The labelling shift s (detected line j = true line j + s) the most points agree on. */
static int label_shift(const struct catacal_truth *t, const struct catacal_point *pts, int n,
                       int *nearest)
{
	int votes[CATACAL_PATTERN_MAX_VLINES] = {0}, k, q, best = 0, nv = t->pattern.vertical_lines;

	for (k = 0; k < n; k++) {
		double bd = INFINITY;

		nearest[k] = -1;
		for (q = 0; q < t->npoints; q++) {
			const struct catacal_truth_point *tp = &t->points[q];
			double d;

			if (!projected(tp))
				continue;
			d = hypot(tp->px[0] - pts[k].px[0], tp->px[1] - pts[k].px[1]);
			if (d < bd) {
				bd = d;
				nearest[k] = q;
			}
		}
		if (nearest[k] >= 0)
			votes[((t->points[nearest[k]].line - pts[k].line) % nv + nv) % nv]++;
	}
	for (k = 1; k < nv && !heading_mode; k++)
		if (votes[k] > votes[best])
			best = k;
	return best;
}

/* A point within this many px of its labelled truth crossing is correctly labelled. */
#define SCORE_PX 1.0

/* The truth crossing point @p q's label names after the shift @p s, or NULL. */
static const struct catacal_truth_point *labelled(const struct catacal_truth *t,
                                                  const struct catacal_point *q, int s)
{
	int nv = t->pattern.vertical_lines, nh = t->pattern.horizontal_lines;
	int j = ((q->line + s) % nv + nv) % nv;

	if (q->circle < 0 || q->circle >= nh || j * nh + q->circle >= t->npoints)
		return NULL;
	return &t->points[j * nh + q->circle];
}

/* The angle between the calibrated rays and the render's real rays, deg. */
static void real_ray_error(const struct catacal_model *tm, const struct catacal_pattern *pat,
                           const struct catacal_render_options *o, const struct catacal_model *cal,
                           double *mean, double *max)
{
	double r0 = o->disc_radius_px > 0 ? o->disc_radius_px : 0.104 * tm->alpha;
	double r1 = 0.98 * catacal_model_asymptote_radius(tm), sum = 0.0, mx = 0.0;
	double cp = cos(tm->psi), sp = sin(tm->psi);
	int i, j, n = 0;

	for (i = 0; i < 20; i++)
		for (j = 0; j < 72; j++) {
			double r = r0 + (r1 - r0) * (i + 0.5) / 20, a = 2 * M_PI * j / 72;
			double u = tm->u0 + r * cos(a), v = tm->v0 + tm->aspect * r * sin(a);
			double org[3], dw[3], dc[3], rc[3], c, ang;

			if (u < 0 || v < 0 || u > o->width - 1 || v > o->height - 1)
				continue;
			if (catacal_render_ray(tm, pat, o, u, v, org, dw, NULL) != CATACAL_OK ||
			    catacal_model_backproject(cal, u, v, rc) != CATACAL_OK)
				continue;
			dc[0] = cp * dw[0] + sp * dw[1];
			dc[1] = -sp * dw[0] + cp * dw[1];
			dc[2] = dw[2];
			c = dc[0] * rc[0] + dc[1] * rc[1] + dc[2] * rc[2];
			ang = atan2(sqrt(fmax(0.0, 1.0 - c * c)), c) / DEG;
			sum += ang;
			mx = fmax(mx, ang);
			n++;
		}
	*mean = n ? sum / n : NAN;
	*max = n ? mx : NAN;
}

/* --scene: the circles found, and the visible crossings not found (with their margin). */
static void scene_report(const struct catacal_truth *t, const struct catacal_detect_result *r,
                         const struct catacal_point *pts, int n, int shift, int nv)
{
	int q, k;

	fprintf(stderr, "disc (%.2f, %.2f) r %.2f blur %.2f; centre (%.2f, %.2f); %d circles "
	        "(%d rejected):\n", r->centre_init[0], r->centre_init[1], r->disc_radius, r->blur_px,
	        r->centre[0], r->centre[1], r->ncircles, r->circles_rejected);
	for (k = 0; k < r->ncircles; k++)
		fprintf(stderr, "  circle %d: index %d radius %.2f samples %d inliers %d coverage %.2f "
		        "rms %.3f\n", k, r->circles[k].index, sqrt(r->circles[k].a * r->circles[k].b),
		        r->circles[k].samples, r->circles[k].inliers, r->circles[k].coverage,
		        r->circles[k].rms_px);
	for (q = 0; pts && q < t->npoints; q++) {
		const struct catacal_truth_point *tp = &t->points[q];

		if (tp->margin < 1.5)
			continue;
		for (k = 0; k < n; k++)
			if (pts[k].circle == tp->circle && (pts[k].line + shift) % nv == tp->line)
				break;
		if (k == n)
			fprintf(stderr, "  missed: line %d circle %d at (%.2f, %.2f), margin %.2f\n",
			        tp->line, tp->circle, tp->px[0], tp->px[1], tp->margin);
	}
}

static int run_scene(const struct catacal_pattern *pat0, uint64_t seed, int index, unsigned mask,
                     double p, struct outcome *oc, const char *write_to)
{
	struct scene sc;
	const struct catacal_pattern *pat = &sc.pat;
	struct catacal_truth t;
	struct catacal_image img, grey;
	struct catacal_diag d;
	struct catacal_chain *ch;
	struct catacal_chain_options co;
	double t0 = bench_now();
	int *nearest = NULL, k, s, rc, tries;

	memset(oc, 0, sizeof *oc);
	oc->accepted = -1;
	oc->index = index;
	oc->aspect = 1.0;
	memset(&img, 0, sizeof img);
	memset(&grey, 0, sizeof grey);
	for (tries = 0; tries < 50; tries++) {
		make_scene(pat0, seed + (uint64_t)tries * 1000003u, index, mask, p, &sc);
		oc->drawn++;
		rc = catacal_truth_make(&sc.m, pat, &sc.o, &t, &d);
		if (rc == CATACAL_OK && 2 * t.nvisible >= t.npoints)
			break;
		if (rc == CATACAL_OK)
			catacal_truth_free(&t);
	}
	if (rc != CATACAL_OK || 2 * t.nvisible < t.npoints) {
		if (rc == CATACAL_OK)
			catacal_truth_free(&t);
		oc->stage = 0;
		oc->rc = rc ? rc : CATACAL_E_RENDER_SCENE;
		snprintf(oc->msg, sizeof oc->msg, "render: no in-spec scene in 50 draws");
		return -1;
	}
	oc->k1 = sc.o.lens_k1;
	oc->aspect = sc.m.aspect;
	oc->seam_mm = sc.o.seam_mm;
	rc = catacal_render(&sc.m, pat, &sc.o, &img, &d);
	if (rc) {
		oc->stage = 0;
		oc->rc = rc;
		snprintf(oc->msg, sizeof oc->msg, "%s", d.msg);
		catacal_truth_free(&t);
		return -1;
	}
	if (write_to) {
		char path[1024];

		snprintf(path, sizeof path, "%s.%s", write_to, img.format == CATACAL_PIXFMT_RGB24 ? "ppm" : "pgm");
		if (catacal_pnm_write(path, &img, &d))
			fprintf(stderr, "%s\n", d.msg);
		snprintf(path, sizeof path, "%s.truth", write_to);
		if (catacal_truth_write(path, &t, &d))
			fprintf(stderr, "%s\n", d.msg);
	}
	if (heading_mode == 2)
		flip_image(&img);
	if (img.format == CATACAL_PIXFMT_RGB24) {
		if (catacal_image_alloc(&grey, CATACAL_PIXFMT_GREY8, img.width, img.height) ||
		    catacal_image_convert(&img, 255, &grey)) {
			fprintf(stderr, "bench_sweep: cannot convert to gray\n");
			exit(1);
		}
		catacal_image_free(&img);
		img = grey;
	}
	for (k = 0; k < t.npoints; k++)
		oc->visible += t.points[k].margin >= 1.5;
	catacal_chain_options_default(&co);
	co.xval_reps = 0;
	co.jackknife = 0;
	if (!(ch = catacal_chain_new())) {
		fprintf(stderr, "bench_sweep: out of memory\n");
		exit(1);
	}
	rc = catacal_chain_detect(ch, &img, pat, &co, &d);
	if (rc && write_to)
		scene_report(&t, ch->det, NULL, 0, 0, pat->vertical_lines);
	if (rc) {
		oc->stage = 1;
		oc->rc = rc;
		snprintf(oc->msg, sizeof oc->msg, "%s", d.msg);
		goto done;
	}
	oc->found = ch->n;
	nearest = malloc(sizeof *nearest * (size_t)(ch->n > 0 ? ch->n : 1));
	if (!nearest) {
		fprintf(stderr, "bench_sweep: out of memory\n");
		exit(1);
	}
	s = label_shift(&t, ch->pts, ch->n, nearest);
	for (k = 0; k < ch->n; k++) {
		const struct catacal_truth_point *tp = nearest[k] >= 0 ? &t.points[nearest[k]] : NULL;
		const struct catacal_truth_point *lab = labelled(&t, &ch->pts[k], s);

		/* right: the labelled crossing is the nearest one, or within 1 px (SCORE_PX) */
		if ((tp && tp == lab) ||
		    (lab && projected(lab) && hypot(lab->px[0] - ch->pts[k].px[0],
		                                    lab->px[1] - ch->pts[k].px[1]) <= SCORE_PX)) {
			tp = lab;
			double du = tp->px[0] - ch->pts[k].px[0], dv = tp->px[1] - ch->pts[k].px[1];

			oc->right += tp->margin >= 1.5;
			oc->sse += du * du + dv * dv;
		} else {
			oc->wrong++;
		}
	}
	oc->sigma = ch->n - oc->wrong > 0 ? sqrt(oc->sse / (2.0 * (ch->n - oc->wrong))) : NAN;
	if (write_to)
		scene_report(&t, ch->det, ch->pts, ch->n, s, pat->vertical_lines);
	rc = catacal_chain_solve(ch, &co, &d);
	if (rc) {
		oc->stage = 2;
		oc->rc = rc;
		snprintf(oc->msg, sizeof oc->msg, "%s", d.msg);
		goto done;
	}
	oc->stage = 3;
	{
		const struct catacal_model *m = &ch->model, *tm = &sc.m;
		const double *sd = ch->cr.lm.sd;
		double scale = ch->cr.lm.sigma_px > 0 ? oc->sigma / ch->cr.lm.sigma_px : 1.0;
		double step = 2 * M_PI / pat->vertical_lines;
		double err[6] = {m->u0 - tm->u0, m->v0 - tm->v0, m->k - tm->k, m->alpha - tm->alpha,
		                 m->dz - tm->dz, remainder(m->psi - tm->psi, step)};
		const int idx[6] = {CATACAL_P_U0, CATACAL_P_V0, CATACAL_P_K, CATACAL_P_ALPHA,
		                    CATACAL_P_DZ, CATACAL_P_PSI};
		struct catacal_ray_error re;

		oc->zmax = oc->zdet = 0.0;
		oc->within_det = ch->has_cov_det ? 0 : -1;
		for (k = 0; k < 6; k++) {
			oc->err[k] = err[k];
			oc->sd_iid[k] = ch->cr.refined ? sd[idx[k]] * scale : NAN;
			oc->sd_det[k] = ch->has_cov_det ? ch->sd_det[idx[k]] : NAN;
			oc->zdet = fmax(oc->zdet, ch->has_cov_det && oc->sd_det[k] > 0
			                              ? fabs(err[k]) / oc->sd_det[k] : NAN);
			oc->within_det += ch->has_cov_det && fabs(err[k]) <= 2.0 * oc->sd_det[k];
			oc->z[k] = ch->cr.refined && sd[idx[k]] > 0 ? fabs(err[k]) / (sd[idx[k]] * scale)
			                                            : NAN;
			oc->zmax = fmax(oc->zmax, oc->z[k]);
		}
		if (catacal_ray_error(tm, m, 0.104 * tm->alpha, 0.0, 20, 72, &re) == CATACAL_OK) {
			oc->ray_mean = re.mean_deg;
			oc->ray_max = re.max_deg;
		} else {
			oc->ray_mean = oc->ray_max = NAN;
		}
		real_ray_error(tm, pat, &sc.o, m, &oc->real_mean, &oc->real_max);
	}
	/* the acceptance catacal-calib and the daemon apply (plausible, and the fit test) */
	rc = catacal_chain_accept(ch, &co, img.width, img.height, pat);
	oc->accepted = rc == CATACAL_OK;
	oc->zdet_fit = ch->fit.tested && ch->fit.ratio > 1.0 ? oc->zdet / ch->fit.ratio : oc->zdet;
	oc->lens_msg = rc && ch->lens_suspected;
	oc->seam_kept = ch->seam_kept;
	if (rc)
		snprintf(oc->msg, sizeof oc->msg, "%.60s (%d): %.240s", catacal_strerror(rc), rc,
		         ch->verdict_msg);
done:
	free(nearest);
	catacal_chain_free(ch);
	catacal_image_free(&img);
	catacal_truth_free(&t);
	oc->seconds = bench_now() - t0;
	return 0;
}

/* One table row over @p n outcomes. */
static void row(const char *name, const struct outcome *oc, int n)
{
	int ok = 0, cal = 0, wrong = 0, wrong_scenes = 0, vis = 0, right = 0, within2 = 0, k;
	int acc = 0, wrong_cal = 0, wrong_caught = 0, within2d = 0, seams = 0;
	double sse = 0.0, ray_sum = 0.0, ray_max = 0.0, real_sum = 0.0, real_max = 0.0, secs = 0.0;
	double acc_real = 0.0, acc_real_max = 0.0;
	double *z = malloc(sizeof *z * (size_t)(n > 0 ? n : 1));
	double *zd = malloc(sizeof *zd * (size_t)(n > 0 ? n : 1));
	int nz = 0, nzd = 0, nright_pts = 0, par_in = 0, par_n = 0, nzf = 0, within2f = 0;

	for (k = 0; k < n; k++) {
		const struct outcome *o = &oc[k];

		secs += o->seconds;
		if (o->stage < 2)
			continue;
		ok++;
		wrong += o->wrong;
		wrong_scenes += o->wrong > 0;
		vis += o->visible;
		right += o->right;
		sse += o->sse;
		nright_pts += o->found - o->wrong;
		if (o->stage < 3)
			continue;
		cal++;
		acc += o->accepted == 1;
		wrong_cal += o->wrong > 0;
		wrong_caught += o->wrong > 0 && o->accepted == 0;
		within2 += o->zmax <= 2.0;
		z[nz++] = o->zmax;
		if (!isnan(o->zdet_fit)) {
			nzf++;
			within2f += o->zdet_fit <= 2.0;
		}
		if (!isnan(o->zdet)) {
			within2d += o->zdet <= 2.0;
			zd[nzd++] = o->zdet;
		}
		seams += o->seam_kept;
		if (o->within_det >= 0) {
			par_in += o->within_det;
			par_n += 6;
		}
		if (o->accepted == 1) {
			acc_real += o->real_mean;
			acc_real_max = fmax(acc_real_max, o->real_max);
		}
		ray_sum += o->ray_mean;
		ray_max = fmax(ray_max, o->ray_max);
		real_sum += o->real_mean;
		real_max = fmax(real_max, o->real_max);
	}
	printf("%-13s %5d %6.1f%% %6d %4d %6.1f%% %8.4f %6.1f%% %6.1f%% %6.1f%% %7.2f %6.1f%% %7.2f %7.3f "
	       "%7.3f %7.3f %7.3f %6.1f%% %7.3f %7.3f %3d/%-3d %4d %6.2f\n",
	       name, n, n ? 100.0 * ok / n : 0.0, wrong, wrong_scenes, vis ? 100.0 * right / vis : 0.0,
	       nright_pts ? sqrt(sse / nright_pts) : 0.0, nzd ? 100.0 * within2d / nzd : 0.0,
	       par_n ? 100.0 * par_in / par_n : 0.0, nzf ? 100.0 * within2f / nzf : 0.0,
	       nzd ? bench_median(zd, nzd) : 0.0, cal ? 100.0 * within2 / cal : 0.0,
	       nz ? bench_median(z, nz) : 0.0, cal ? ray_sum / cal : 0.0, ray_max,
	       cal ? real_sum / cal : 0.0, real_max, cal ? 100.0 * acc / cal : 0.0,
	       acc ? acc_real / acc : 0.0, acc_real_max, wrong_caught, wrong_cal, seams,
	       n ? secs / n : 0.0);
	free(z);
	free(zd);
}

/*
 * The lens alone by k1 bin (issue 11 item 4: a mild lens is absorbed, the rays within
 * 0.07 deg; a strong one must be refused with a clear message): the calibrated scenes, the
 * accepted ones and their real ray error (against the render's rays through the lens),
 * and the refused ones with the strong-lens message.
 */
static void lens_table(const struct outcome *oc, int n)
{
	static const double edge[] = {-0.3, -0.2, -0.1, -0.05, 0.0, 0.05, 0.1};
	const int nb = (int)(sizeof edge / sizeof edge[0]) - 1;
	int b, k;

	printf("\nlens alone by k1: calibrated; accepted, their real ray error (mean of means, "
	       "max, deg); refused, of which with the strong-lens message; the real ray error of "
	       "the refused (mean, max)\n");
	printf("%-16s %4s %4s %8s %8s %8s %5s %5s %8s %8s\n", "k1", "cal", "acc", "acc ray",
	       "acc max", "", "ref", "lens", "ref ray", "ref max");
	for (b = 0; b < nb; b++) {
		int cal = 0, acc = 0, ref = 0, lens = 0;
		double as = 0.0, am = 0.0, rs = 0.0, rm = 0.0;

		for (k = 0; k < n; k++) {
			const struct outcome *o = &oc[k];

			if (o->stage < 3 || !(o->k1 >= edge[b] && (o->k1 < edge[b + 1] ||
			                                           (b == nb - 1 && o->k1 <= edge[b + 1]))))
				continue;
			cal++;
			if (o->accepted == 1) {
				acc++;
				as += o->real_mean;
				am = fmax(am, o->real_max);
			} else {
				ref++;
				lens += o->lens_msg;
				rs += o->real_mean;
				rm = fmax(rm, o->real_max);
			}
		}
		printf("[%5.2f, %5.2f%c   %4d %4d %8.3f %8.3f %8s %5d %5d %8.3f %8.3f\n", edge[b],
		       edge[b + 1], b == nb - 1 ? ']' : ')', cal, acc, acc ? as / acc : 0.0, am, "",
		       ref, lens, ref ? rs / ref : 0.0, rm);
	}
}

static void legend(void)
{
	printf("columns: detect = detection success; wrong = wrongly labelled points (scenes: a "
	       "point is right when its labelled truth crossing is its nearest or within 1 px); "
	       "recall of the crossings with margin >= 1.5 px; rms against the real crossings; "
	       "cal<=2sd = calibrations with every error of u0, v0, k, alpha, dz, psi within 2 sd "
	       "of the chain's covariance at the detector's correlated noise (cov_det), par<=2sd = "
	       "the share of those 6 errors within 2 sd (95.4 %% if the sd is honest), fit<=2sd = "
	       "cal<=2sd with the sd widened by the fit test's ratio when it is above 1, med z = "
	       "median of the largest |error| / sd; iid = the same with the solver's "
	       "independent-noise covariance rescaled to the RMS against the truth; ray = "
	       "catacal_ray_error against the truth's model, real = against the render's real rays "
	       "(mean of means, max), deg; accept = calibrations the tools' acceptance "
	       "(catacal_chain_accept: plausible, fit test) passes, acc real = the real ray error of "
	       "those (mean, max); caught = calibrated scenes with wrong labels it refused / all "
	       "calibrated scenes with wrong labels; seam = calibrations that modelled a seam\n\n");
}

static void header(void)
{
	printf("%-13s %5s %7s %6s %4s %7s %8s %7s %7s %7s %7s %7s %7s %7s %7s %7s %7s %7s %7s %7s "
	       "%7s %4s %6s\n", "factor", "N", "detect", "wrong", "(sc)", "recall", "rms px", "cal<=2sd",
	       "par<=2sd", "fit<=2sd", "med z", "iid<=2sd", "iid z", "ray deg", "ray max", "real", "real max", "accept",
	       "acc real", "acc max", "caught", "seam", "s/scene");
}

static void failures(const char *name, const struct outcome *oc, int n)
{
	static const char *const stage[] = {"render", "detection", "calibration"};
	int k;

	for (k = 0; k < n; k++)
		if (oc[k].stage < 3)
			printf("  %-13s scene %4d: %s failed (%d): %s\n", name, oc[k].index,
			       stage[oc[k].stage], oc[k].rc, oc[k].msg);
		else if (oc[k].accepted == 0)
			printf("  %-13s scene %4d: acceptance refused (%d wrong labels): %s\n", name,
			       oc[k].index, oc[k].wrong, oc[k].msg);
}

/* One outcome as a line of text (--part), and back (--tables). */
static void raw_write(int group, int index, const struct outcome *o)
{
	char msg[CATACAL_DIAG_MAX];
	size_t i;

	snprintf(msg, sizeof msg, "%s", o->msg);
	for (i = 0; msg[i]; i++)
		if (msg[i] == '\n' || msg[i] == '\t')
			msg[i] = ' ';
	printf("R %d %d %d %d %d %d %d %d %d %.17g %.17g %.17g %.17g %.17g %.17g %.17g %.17g %d "
	       "%.17g %.17g %.17g %d %.17g %d %d %.17g\t%s\n",
	       group, index, o->drawn, o->stage, o->rc, o->visible, o->found, o->right, o->wrong,
	       o->sse, o->zmax, o->ray_mean, o->ray_max, o->real_mean, o->real_max, o->sigma,
	       o->seconds, o->accepted, o->k1, o->aspect, o->seam_mm, o->lens_msg, o->zdet,
	       o->seam_kept, o->within_det, o->zdet_fit, msg);
}

static int raw_read(const char *line, int *group, int *index, struct outcome *o)
{
	const char *tab = strchr(line, '\t');
	size_t len;

	memset(o, 0, sizeof *o);
	o->accepted = -1; /* raw lines written before the acceptance column: not reached */
	o->k1 = NAN;      /* ... before the factors' columns: unknown */
	o->aspect = NAN;
	o->seam_mm = NAN;
	o->zdet = NAN;
	o->within_det = -1;
	o->zdet_fit = NAN;
	if (!tab || sscanf(line, "R %d %d %d %d %d %d %d %d %d %lf %lf %lf %lf %lf %lf %lf %lf %d "
	                   "%lf %lf %lf %d %lf %d %d %lf",
	                   group, index, &o->drawn, &o->stage, &o->rc, &o->visible, &o->found,
	                   &o->right, &o->wrong, &o->sse, &o->zmax, &o->ray_mean, &o->ray_max,
	                   &o->real_mean, &o->real_max, &o->sigma, &o->seconds, &o->accepted,
	                   &o->k1, &o->aspect, &o->seam_mm, &o->lens_msg, &o->zdet,
	                   &o->seam_kept, &o->within_det, &o->zdet_fit) < 17)
		return -1;
	len = strcspn(tab + 1, "\n");
	if (len >= sizeof o->msg)
		len = sizeof o->msg - 1;
	memcpy(o->msg, tab + 1, len);
	o->msg[len] = '\0';
	return 0;
}

/* A scene of a --part run: its sweep (-1: every factor), index, and place in the order. */
struct task {
	int group, index;
	double key;
};

static int task_cmp(const void *a, const void *b)
{
	double x = ((const struct task *)a)->key, y = ((const struct task *)b)->key;

	return (x > y) - (x < y);
}

/* Scenes done, on stderr (a long sweep says how far it is). */
static void progress(int done, int total, double t0)
{
	if (done % 10 == 0 || done == total)
		fprintf(stderr, "\rbench_sweep: %d / %d scenes, %.0f s", done, total, bench_now() - t0);
}

int main(int argc, char **argv)
{
	struct catacal_pattern pat;
	struct outcome *all, *one[F_COUNT];
	double t0;
	int n = 12, m = -1, k, f;
	unsigned every = (1u << F_COUNT) - 1u;

	catacal_pattern_default(&pat);
	if (argc >= 2 && (strcmp(argv[1], "--heading") == 0 ||
	                  strcmp(argv[1], "--heading-mirrored") == 0)) {
		heading_mode = strcmp(argv[1], "--heading") == 0 ? 1 : 2;
		pat.heading_mark = CATACAL_HEADING_DOUBLE;
		argc--;
		argv++;
	}
	if (argc >= 2 && strcmp(argv[1], "--scene") == 0) {
		struct outcome oc;
		unsigned mask = every, seed = SEED;
		double p = 0.5;

		if (argc != 4 && argc != 5) {
			fprintf(stderr, "usage: bench_sweep --scene I [FACTOR] OUT\n");
			return 2;
		}
		if (argc == 5) {
			for (f = 0; f < F_COUNT && strcmp(argv[3], factor_name[f]); f++)
				;
			if (f == F_COUNT) {
				fprintf(stderr, "bench_sweep: no factor '%s'\n", argv[3]);
				return 2;
			}
			mask = 1u << f;
			p = 1.0;
			seed = SEED + 1u + (unsigned)f; /* as in the per-factor tables */
		}
		run_scene(&pat, seed, atoi(argv[2]), mask, p, &oc, argv[argc - 1]);
		printf("stage %d rc %d %s: found %d right %d wrong %d visible %d sigma %.4f zmax %.2f "
		       "ray %.4f/%.4f real %.4f/%.4f deg accepted %d\n",
		       oc.stage, oc.rc, oc.msg, oc.found, oc.right, oc.wrong, oc.visible, oc.sigma,
		       oc.zmax, oc.ray_mean, oc.ray_max, oc.real_mean, oc.real_max, oc.accepted);
		return 0;
	}
	if (argc == 3 && strcmp(argv[1], "--lens-grid") == 0) {
		/* the lens sweep's scenes with a radial lens k1 of a grid (k2 = p1 = p2 = 0), and
		   with p1 = p2 = 0.002 too: acceptance and the real ray error per k1 */
		static const double grid[] = {-0.3, -0.2, -0.1, -0.05, -0.02, 0.02, 0.05, 0.1};
		int reps = atoi(argv[2]), g, tang;

		if (reps < 1 || reps > 10000) {
			fprintf(stderr, "usage: bench_sweep --lens-grid M\n");
			return 2;
		}
		printf("lens grid: %d lens-sweep scenes per k1 (k2 = 0), radial only and with p1 = p2 = "
		       "0.002; calibrated, accepted, refused with the strong-lens message; real ray "
		       "error (mean of means, max, deg) of the accepted and of all calibrated\n", reps);
		printf("%6s %5s %4s %4s %5s %8s %8s %8s %8s\n", "k1", "p", "cal", "acc", "lens",
		       "acc ray", "acc max", "all ray", "all max");
		for (tang = 0; tang < 2; tang++)
			for (g = 0; g < (int)(sizeof grid / sizeof grid[0]); g++) {
				int cal = 0, acc = 0, lens = 0;
				double as = 0.0, am = 0.0, ls = 0.0, lm = 0.0;

				lens_set = 1;
				lens_given[0] = grid[g];
				lens_given[1] = 0.0;
				lens_given[2] = lens_given[3] = tang ? 0.002 : 0.0;
				for (k = 0; k < reps; k++) {
					struct outcome oc;

					run_scene(&pat, SEED + 1u + (unsigned)F_LENS, k, 1u << F_LENS, 1.0, &oc,
					          NULL);
					if (oc.stage < 3)
						continue;
					cal++;
					lens += oc.lens_msg;
					ls += oc.real_mean;
					lm = fmax(lm, oc.real_max);
					if (oc.accepted == 1) {
						acc++;
						as += oc.real_mean;
						am = fmax(am, oc.real_max);
					}
				}
				printf("%6.2f %5.3f %4d %4d %5d %8.3f %8.3f %8.3f %8.3f\n", grid[g],
				       lens_given[2], cal, acc, lens, acc ? as / acc : 0.0, am,
				       cal ? ls / cal : 0.0, lm);
				fflush(stdout);
			}
		return 0;
	}
	if (argc >= 4 && strcmp(argv[1], "--seeds") == 0) {
		/* the same scene under K noise draws: the calibration errors' spread against the
		   predicted sd (is the Cramer-Rao sd honest?) */
		static const char *const pname[6] = {"u0", "v0", "k", "alpha", "dz", "psi"};
		int reps = atoi(argv[argc - 1]), f0 = -1, nok = 0, j, within = 0;
		double sum[6] = {0}, sum2[6] = {0}, siid[6] = {0}, sdet[6] = {0}, rms = 0.0;

		if (argc == 5) {
			for (f0 = 0; f0 < F_COUNT && strcmp(argv[3], factor_name[f0]); f0++)
				;
			if (f0 == F_COUNT) {
				fprintf(stderr, "bench_sweep: no factor '%s'\n", argv[3]);
				return 2;
			}
		}
		if (reps < 2 || reps > 100000) {
			fprintf(stderr, "usage: bench_sweep --seeds I [FACTOR] K\n");
			return 2;
		}
		for (k = 0; k < reps; k++) {
			struct outcome oc;

			noise_seed = (uint64_t)k * 104729u;
			if (f0 < 0)
				run_scene(&pat, SEED, atoi(argv[2]), every, 0.5, &oc, NULL);
			else
				run_scene(&pat, SEED + 1u + (unsigned)f0, atoi(argv[2]), 1u << f0, 1.0, &oc,
				          NULL);
			if (oc.stage < 3)
				continue;
			nok++;
			rms += oc.sigma * oc.sigma;
			within += oc.zmax <= 2.0;
			for (j = 0; j < 6; j++) {
				sum[j] += oc.err[j];
				sum2[j] += oc.err[j] * oc.err[j];
				siid[j] += oc.sd_iid[j] * oc.sd_iid[j];
				sdet[j] += oc.sd_det[j] * oc.sd_det[j];
			}
		}
		printf("%d of %d noise draws calibrated; measured noise %.4f px per coordinate; "
		       "every |error| <= 2 sd: %d\n", nok, reps, nok ? sqrt(rms / nok) : 0.0, within);
		printf("pred: the solver's independent-noise sd at the measured noise; det: the "
		       "chain's sd at the detector's correlated noise (cov_det); RMS over the draws\n");
		printf("%-6s %12s %12s %12s %8s %8s %12s %8s %8s\n", "param", "mean err", "sd of err",
		       "pred sd", "sd/pred", "mean/pred", "det sd", "sd/det", "mean/det");
		for (j = 0; nok > 1 && j < 6; j++) {
			double mean = sum[j] / nok;
			double sde = sqrt(fmax(0.0, (sum2[j] - nok * mean * mean) / (nok - 1)));
			double pi = sqrt(siid[j] / nok), pd = sqrt(sdet[j] / nok);

			printf("%-6s %12.4g %12.4g %12.4g %8.2f %8.2f %12.4g %8.2f %8.2f\n", pname[j],
			       mean, sde, pi, sde / pi, mean / pi, pd, sde / pd, mean / pd);
		}
		return 0;
	}
	if (argc == 6 && strcmp(argv[1], "--part") == 0) {
		/* part K of P: the scenes whose index is K mod P, as raw lines */
		int part = atoi(argv[2]), parts = atoi(argv[3]);

		n = atoi(argv[4]);
		m = atoi(argv[5]);
		if (parts < 1 || part < 0 || part >= parts || n < 0 || m < 0) {
			fprintf(stderr, "usage: bench_sweep --part K P N M\n");
			return 2;
		}
		/*
		 * Every sweep's scenes interleaved in proportion (a run stopped early still has
		 * a fair share of each table), then every P-th from K.
		 */
		struct task *tasks = calloc((size_t)(n + F_COUNT * m) + 1, sizeof *tasks);
		int nt = 0, i;

		for (k = 0; k < n; k++) {
			tasks[nt].group = -1;
			tasks[nt].index = k;
			tasks[nt++].key = (k + 0.5) / n;
		}
		for (f = 0; f < F_COUNT; f++)
			for (k = 0; k < m; k++) {
				tasks[nt].group = f;
				tasks[nt].index = k;
				tasks[nt++].key = (k + 0.5) / m + 1e-6 * f;
			}
		qsort(tasks, (size_t)nt, sizeof *tasks, task_cmp);
		t0 = bench_now();
		for (i = part; i < nt; i += parts) {
			struct outcome oc;
			int g = tasks[i].group;

			if (g < 0)
				run_scene(&pat, SEED, tasks[i].index, every, 0.5, &oc, NULL);
			else
				run_scene(&pat, SEED + 1u + (unsigned)g, tasks[i].index, 1u << g, 1.0, &oc,
				          NULL);
			raw_write(g, tasks[i].index, &oc);
			fflush(stdout);
			progress(i + 1, nt, t0);
		}
		fprintf(stderr, "\n");
		free(tasks);
		return 0;
	}
	if (argc >= 3 && strcmp(argv[1], "--tables") == 0) {
		/* the tables of the raw lines of --part runs */
		int na = 0, nf[F_COUNT] = {0}, cap = 1 << 20, i;
		char line[CATACAL_DIAG_MAX + 512];

		all = calloc((size_t)cap / 16, sizeof *all);
		for (f = 0; f < F_COUNT; f++)
			one[f] = calloc((size_t)cap / 16, sizeof *one[f]);
		for (i = 2; i < argc; i++) {
			FILE *in = fopen(argv[i], "r");

			if (!in) {
				fprintf(stderr, "bench_sweep: cannot read %s\n", argv[i]);
				return 1;
			}
			while (fgets(line, sizeof line, in)) {
				struct outcome oc;
				int g, idx;

				if (raw_read(line, &g, &idx, &oc))
					continue;
				oc.index = idx;
				if (g < 0 && na < cap / 16)
					all[na++] = oc;
				else if (g < F_COUNT && nf[g] < cap / 16)
					one[g][nf[g]++] = oc;
			}
			fclose(in);
		}
		printf("Sweep of real cameras and targets (seed %u), from %d raw files: %d scenes "
		       "drawing every factor (each with probability 1/2), and per factor alone\n\n",
		       SEED, argc - 2, na);
		legend();
		header();
		row("every factor", all, na);
		for (f = 0; f < F_COUNT; f++)
			row(factor_name[f], one[f], nf[f]);
		lens_table(one[F_LENS], nf[F_LENS]);
		printf("\nFailures, with their reasons (scene numbers: --scene I [FACTOR] reproduces "
		       "one):\n");
		failures("every factor", all, na);
		for (f = 0; f < F_COUNT; f++)
			failures(factor_name[f], one[f], nf[f]);
		return 0;
	}
	if (argc >= 2)
		n = atoi(argv[1]);
	if (argc >= 3)
		m = atoi(argv[2]);
	if (m < 0)
		m = n / 12 > 1 ? n / 12 : 1;
	if (n < 0 || n > 1000000 || m > 1000000) {
		fprintf(stderr, "usage: bench_sweep [N [M]]\n");
		return 2;
	}
	all = calloc((size_t)(n > 0 ? n : 1), sizeof *all);
	for (f = 0; f < F_COUNT; f++)
		one[f] = calloc((size_t)(m > 0 ? m : 1), sizeof *one[f]);
	printf("Sweep of real cameras and targets (seed %u): %d scenes drawing every factor (each "
	       "with probability 1/2), %d per factor alone; base: the camera of issue 4's sweep, "
	       "noise 1, blur 0.5 px, 640x480\n",
	       SEED, n, m);
	legend();
	fflush(stdout);
	t0 = bench_now();
	for (k = 0; k < n; k++) {
		run_scene(&pat, SEED, k, every, 0.5, &all[k], NULL);
		progress(k + 1, n + F_COUNT * m, t0);
	}
	for (f = 0; f < F_COUNT; f++)
		for (k = 0; k < m; k++) {
			run_scene(&pat, SEED + 1u + (unsigned)f, k, 1u << f, 1.0, &one[f][k], NULL);
			progress(n + f * m + k + 1, n + F_COUNT * m, t0);
		}
	fprintf(stderr, "\n");
	header();
	row("every factor", all, n);
	for (f = 0; f < F_COUNT; f++)
		row(factor_name[f], one[f], m);
	lens_table(one[F_LENS], m);
	printf("\nFailures, with their reasons:\n");
	failures("every factor", all, n);
	for (f = 0; f < F_COUNT; f++)
		failures(factor_name[f], one[f], m);
	free(all);
	for (f = 0; f < F_COUNT; f++)
		free(one[f]);
	return 0;
}
