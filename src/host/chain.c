/*
 * The calibration chain of catacal-calib and the daemon (see catacal/chain.h): detect,
 * solve, validate, accept, each timed, each failure recorded in the chain.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "catacal/chain.h"
#include "../core/linalg.h"
#include "catacal/rng.h"
#include "host.h"

#ifndef M_PI
#define M_PI 3.14159265358979323846
#endif

/* the options of version 0.2 (the first with a size): a caller may not pass fewer */
#define OPTIONS_V1_SIZE (offsetof(struct catacal_chain_options, lens) + 4 * sizeof(double))

void catacal_chain_options_default(struct catacal_chain_options *o)
{
	memset(o, 0, sizeof *o);
	o->size = sizeof *o;
	o->aspect = 1.0;
	o->psi_method = CATACAL_CALIB_PSI_LINEAR;
	o->refine = 1;
	o->xval_points = 15;
	o->xval_reps = 100;
	o->jackknife = 1;
	o->seed = 1;
	o->lens_probe = 1;
	o->fit_auto = 1;
	o->seam = 1;
}

/*
 * The caller's options @p in (NULL: the defaults) as this library's struct: the fields a
 * caller built against an older header does not know keep their defaults.
 */
static int options_get(const struct catacal_chain_options *in, struct catacal_chain_options *o,
		       struct catacal_diag *diag)
{
	catacal_chain_options_default(o);
	if (!in)
		return CATACAL_OK;
	if (in->size < OPTIONS_V1_SIZE)
		return catacal__diag_set(diag, CATACAL_E_INVAL,
					"chain options: size %zu is not that of struct "
					"catacal_chain_options (call catacal_chain_options_default())",
					in->size);
	if (in->size > sizeof *o)
		return catacal__diag_set(diag, CATACAL_E_VERSION,
					"chain options: size %zu is that of a newer catacal than this "
					"library (%zu)",
					in->size, sizeof *o);
	memcpy(o, in, in->size);
	o->size = sizeof *o;
	if (!(o->sigma > 0.0) && o->noise > 0.0)
		o->sigma = o->noise; /* given points with added noise: that is their noise */
	if (!(o->mirror_c_mm >= 0.0 && o->mirror_c_mm <= 1e5))
		return catacal__diag_set(diag, CATACAL_E_INVAL,
					"chain options: mirror_c_mm %g: the focal distance must be 0 .. "
					"1e5 mm", o->mirror_c_mm);
	if (!(o->aspect >= 0.5 && o->aspect <= 2.0) || !(o->noise >= 0.0 && o->noise <= 100.0) ||
	    !(o->sigma >= 0.0) || !(o->huber >= 0.0) || o->xval_reps < 0 || o->xval_points < 0 ||
	    (o->has_centre && !(isfinite(o->centre[0]) && isfinite(o->centre[1]))))
		return catacal__diag_set(diag, CATACAL_E_INVAL,
					"chain options: aspect %g (0.5 .. 2), noise %g px (0 .. 100), "
					"sigma %g px, huber %g px, crossval %d,%d or the centre out of "
					"range",
					o->aspect, o->noise, o->sigma, o->huber, o->xval_points,
					o->xval_reps);
	return CATACAL_OK;
}

const char *catacal_chain_stage_name(int stage)
{
	static const char *const names[CATACAL_CHAIN_NSTAGES] = {
	    "detect", "aspect", "redetect", "points", "solve", "validate", "accept", "done"};

	return stage >= 0 && stage < CATACAL_CHAIN_NSTAGES ? names[stage] : "?";
}

static double now_s(void)
{
	return catacal_detect_host_clock(NULL);
}

/* Record where the chain is and how it went; @return rc. */
static int at(struct catacal_chain *c, int stage, int rc, const struct catacal_diag *d,
	      struct catacal_diag *out)
{
	c->stage = stage;
	c->rc = rc;
	snprintf(c->msg, sizeof c->msg, "%s", rc && d ? d->msg : "");
	if (rc && out && d && out != d)
		*out = *d;
	return rc;
}

struct catacal_chain *catacal_chain_new(void)
{
	struct catacal_chain *c = calloc(1, sizeof *c);

	if (!c)
		return NULL;
	c->det = calloc(1, sizeof *c->det);
	if (!c->det) {
		free(c);
		return NULL;
	}
	return c;
}

void catacal_chain_free(struct catacal_chain *c)
{
	if (!c)
		return;
	free(c->det);
	free(c->pts);
	free(c->point_cov);
	free(c->point_how);
	free(c->errors);
	free(c);
}

/*
 * The fits' samples as the detector's debug callback shows them, kept (their inliers, in
 * sampling order) until the detection ends: the callback's item is the fit's place at the
 * time (for an ellipse, its place in the radial list, before it is stored in the result),
 * and lines are moved along themselves and circles reordered after, so each final line
 * and ellipse is matched to the samples that lie on it. From them: the lag-1 correlation
 * of the residuals of consecutive inliers (samples one pixel apart share pixels and blur)
 * and the moments of their positions (the fit's least-squares errors).
 */
struct fit_samples {
	int stage; /* CATACAL_DETECT_STAGE_LINES or _ELLIPSES */
	int n;
	double *uv;
};

struct rho_collect {
	struct fit_samples *items;
	int count, cap, oom;
};

static double lag1(const double *r, int n)
{
	double num = 0.0, den = 0.0;
	int i;

	for (i = 0; i < n; i++) {
		den += r[i] * r[i];
		if (i + 1 < n)
			num += r[i] * r[i + 1];
	}
	return den > 0.0 ? num / den : 0.0;
}

/* The radial modes of an ellipse fit at angle @p a: 1, cos a, sin a, cos 2a, sin 2a. */
static void harmonics(double a, double h[5])
{
	h[0] = 1.0;
	h[1] = cos(a);
	h[2] = sin(a);
	h[3] = cos(2.0 * a);
	h[4] = sin(2.0 * a);
}

static void collect_rho(void *user, const struct catacal_detect_debug *d)
{
	struct rho_collect *rc = user;
	struct fit_samples *it;
	int i, n = 0;

	if (d->item < 0 || !d->sample_uv || !d->inlier || rc->oom ||
	    (d->stage != CATACAL_DETECT_STAGE_LINES && d->stage != CATACAL_DETECT_STAGE_ELLIPSES))
		return;
	if (rc->count == rc->cap) {
		int cap = rc->cap ? 2 * rc->cap : 64;
		struct fit_samples *t = realloc(rc->items, (size_t)cap * sizeof *t);

		if (!t) {
			rc->oom = 1;
			return;
		}
		rc->items = t;
		rc->cap = cap;
	}
	it = &rc->items[rc->count];
	it->stage = d->stage;
	it->uv = malloc((size_t)(d->nsamples > 0 ? d->nsamples : 1) * 2 * sizeof *it->uv);
	if (!it->uv) {
		rc->oom = 1;
		return;
	}
	for (i = 0; i < d->nsamples; i++)
		if (d->inlier[i]) {
			it->uv[2 * n] = d->sample_uv[2 * i];
			it->uv[2 * n + 1] = d->sample_uv[2 * i + 1];
			n++;
		}
	it->n = n;
	rc->count++;
}

static void collect_free(struct rho_collect *rc)
{
	int i;

	for (i = 0; i < rc->count; i++)
		free(rc->items[i].uv);
	free(rc->items);
}

/* The distance of sample (u, v) from line @p l, and from ellipse @p e (radially). */
static double line_res(const struct catacal_detect_line *l, double u, double v)
{
	return -(u - l->point[0]) * l->dir[1] + (v - l->point[1]) * l->dir[0];
}

static double ellipse_res(const struct catacal_detect_ellipse *e, double u, double v)
{
	double x = u - e->centre[0], y = v - e->centre[1];
	double q = e->m[0] * x * x + 2.0 * e->m[1] * x * y + e->m[2] * y * y;

	return q > 0.0 ? hypot(x, y) * (1.0 - 1.0 / sqrt(q)) : INFINITY;
}

/* The collected item of @p stage whose samples lie best on line @p l or ellipse @p e. */
static const struct fit_samples *samples_of(const struct rho_collect *rc, int stage,
					     const struct catacal_detect_line *l,
					     const struct catacal_detect_ellipse *e)
{
	const struct fit_samples *best = NULL;
	double bm = INFINITY;
	int k, i;

	for (k = 0; k < rc->count; k++) {
		const struct fit_samples *it = &rc->items[k];
		double ss = 0.0, s1 = 0.0;

		if (it->stage != stage || it->n < 6)
			continue;
		for (i = 0; i < it->n; i++) {
			double r = l ? line_res(l, it->uv[2 * i], it->uv[2 * i + 1])
				     : ellipse_res(e, it->uv[2 * i], it->uv[2 * i + 1]);

			ss += r * r;
			s1 += r;
		}
		/* about their mean: the matching stage moves an ellipse by its band bias */
		ss = (ss - s1 * s1 / it->n) / it->n;
		if (ss < bm && fabs(s1 / it->n) < 3.0) {
			bm = ss;
			best = it;
		}
	}
	/* the samples must be this fit's: their spread about it near the fit's own RMS */
	if (best && !(sqrt(bm) <= 2.0 * (l ? l->rms_px : e->rms_px) + 1e-3))
		best = NULL;
	return best;
}

/* c->line_rho, line_moment, circle_rho, circle_gram from what collect_rho() saw. */
static void match_rho(struct catacal_chain *c, const struct rho_collect *rc)
{
	double *res = NULL;
	int i, j, a, b, most = 1;

	for (i = 0; i < rc->count; i++)
		most = rc->items[i].n > most ? rc->items[i].n : most;
	if (!rc->oom)
		res = malloc((size_t)most * sizeof *res);
	for (i = 0; i < c->det->nlines && i < CATACAL_DETECT_MAX_LINES; i++) {
		const struct catacal_detect_line *l = &c->det->lines[i];
		const struct fit_samples *it = res ? samples_of(rc, CATACAL_DETECT_STAGE_LINES, l,
								NULL)
						   : NULL;
		double st = 0.0, stt = 0.0;

		c->line_rho[i] = 0.0;
		memset(c->line_moment[i], 0, sizeof c->line_moment[i]);
		if (!it)
			continue;
		for (j = 0; j < it->n; j++) {
			double u = it->uv[2 * j], v = it->uv[2 * j + 1];
			double t = (u - l->point[0]) * l->dir[0] + (v - l->point[1]) * l->dir[1];

			res[j] = line_res(l, u, v);
			st += t;
			stt += t * t;
		}
		c->line_rho[i] = lag1(res, it->n);
		c->line_moment[i][0] = it->n;
		c->line_moment[i][1] = st / it->n;
		c->line_moment[i][2] = stt - st * st / it->n;
	}
	for (i = 0; i < c->det->ncircles && i < CATACAL_DETECT_MAX_CIRCLES; i++) {
		const struct catacal_detect_ellipse *e = &c->det->circles[i];
		const struct fit_samples *it = res ? samples_of(rc, CATACAL_DETECT_STAGE_ELLIPSES,
								NULL, e)
						   : NULL;
		double *g = c->circle_gram[i];

		c->circle_rho[i] = 0.0;
		memset(g, 0, sizeof c->circle_gram[i]);
		if (!it)
			continue;
		double mean = 0.0;

		for (j = 0; j < it->n; j++) {
			double u = it->uv[2 * j], v = it->uv[2 * j + 1], h[5];

			res[j] = ellipse_res(e, u, v);
			mean += res[j] / it->n;
			harmonics(atan2(v - e->centre[1], u - e->centre[0]), h);
			for (a = 0; a < 5; a++)
				for (b = 0; b < 5; b++)
					g[5 * a + b] += h[a] * h[b];
		}
		for (j = 0; j < it->n; j++)
			res[j] -= mean;
		c->circle_rho[i] = lag1(res, it->n);
	}
	free(res);
}

/* Each detected point's own covariance, from the refinement of the detection's points
 * (catacal_detect_refine(): the same positions, with their noise). Without it (out of
 * memory, a failed refinement) the fit test uses the global fits' noise. */
static void point_noise(struct catacal_chain *c, const struct catacal_image *img,
			const struct catacal_pattern *pat, const struct catacal_detect_params *dp)
{
	struct catacal_point *q = malloc((size_t)(c->n > 0 ? c->n : 1) * sizeof *q);
	size_t bytes = catacal_detect_workspace_bytes(img->width, img->height);
	void *ws = bytes ? malloc(bytes) : NULL;

	c->point_cov = malloc((size_t)(c->n > 0 ? c->n : 1) * 3 * sizeof *c->point_cov);
	c->point_how = malloc((size_t)(c->n > 0 ? c->n : 1) * sizeof *c->point_how);
	if (q && c->point_cov && c->point_how)
		memcpy(q, c->pts, (size_t)c->n * sizeof *q);
	if (!q || !ws || !c->point_cov || !c->point_how ||
	    catacal_detect_refine(img, pat, dp, ws, bytes, c->det, q, c->n, c->point_cov,
				  c->point_how)) {
		free(c->point_cov);
		free(c->point_how);
		c->point_cov = NULL;
		c->point_how = NULL;
	}
	free(ws);
	free(q);
}

/* One detection with the pixel aspect @p aspect. */
static int detect(struct catacal_chain *c, const struct catacal_image *img,
		  const struct catacal_pattern *pat, double aspect, struct catacal_diag *diag)
{
	struct catacal_detect_params dp;
	struct rho_collect *col;
	int max = catacal_pattern_points(pat), rc;

	free(c->pts);
	free(c->point_cov);
	free(c->point_how);
	c->point_cov = NULL;
	c->point_how = NULL;
	c->n = 0;
	c->pts = calloc((size_t)(max > 0 ? max : 1), sizeof *c->pts);
	if (!c->pts)
		return catacal__diag_set(diag, CATACAL_E_NOMEM, "detection: out of memory");
	col = calloc(1, sizeof *col);
	if (!col)
		return catacal__diag_set(diag, CATACAL_E_NOMEM, "detection: out of memory");
	catacal_detect_params_default(&dp);
	dp.clock = catacal_detect_host_clock;
	dp.aspect = aspect;
	dp.debug = collect_rho;
	dp.debug_user = col;
	rc = catacal_detect_image(img, pat, &dp, c->det, c->pts, max);
	match_rho(c, col);
	collect_free(col);
	free(col);
	if (rc) {
		char why[CATACAL_DIAG_MAX - 80];

		return catacal__diag_set(diag, rc, "%s",
					catacal_detect_describe(c->det, why, sizeof why));
	}
	c->n = c->det->npoints;
	dp.debug = NULL;
	point_noise(c, img, pat, &dp);
	return CATACAL_OK;
}

/*
 * The pixel aspect ratio from the mirror rim (paper 2.2), around the centre of a first
 * detection and beyond the printed band.
 */
static int rim_aspect(const struct catacal_image *img, const struct catacal_detect_result *res,
		      double *aspect, struct catacal_diag *diag)
{
	size_t bytes = catacal_detect_workspace_bytes(img->width, img->height);
	void *ws = malloc(bytes ? bytes : 1);
	int rc;

	if (!ws)
		return catacal__diag_set(diag, CATACAL_E_NOMEM, "aspect: out of memory");
	rc = catacal_detect_rim_aspect(img, res->centre, res->band_outer_px, ws, bytes, NULL,
				       aspect);
	free(ws);
	if (rc)
		catacal__diag_set(diag, rc,
				 "the mirror rim is not seen well enough to measure the pixel "
				 "aspect (%s)",
				 catacal_strerror(rc));
	return rc;
}

/* The points plus o->noise (Gaussian, px per coordinate, seeded by o->seed). */
static void add_noise(struct catacal_chain *c, const struct catacal_chain_options *o)
{
	struct catacal_rng rng;
	int i;

	if (!(o->noise > 0.0))
		return;
	catacal_rng_seed(&rng, o->seed);
	for (i = 0; i < c->n; i++) {
		c->pts[i].px[0] += o->noise * catacal_rng_normal(&rng);
		c->pts[i].px[1] += o->noise * catacal_rng_normal(&rng);
	}
}

/*
 * The detector also gives the centre (its least-squares intersection of the fitted
 * lines), which starts the chain.
 */
int catacal_chain_detect(struct catacal_chain *c, const struct catacal_image *img,
			 const struct catacal_pattern *pat, const struct catacal_chain_options *in,
			 struct catacal_diag *diag)
{
	struct catacal_chain_options o;
	struct catacal_diag d;
	double t0 = now_s(), t;
	int rc;

	if (!c)
		return catacal__diag_set(diag, CATACAL_E_INVAL, "chain: no chain");
	c->detect_step = CATACAL_CHAIN_DETECT;
	if ((rc = options_get(in, &o, &d)))
		return at(c, CATACAL_CHAIN_DETECT, rc, &d, diag);
	if (!img || !pat) {
		catacal__diag_set(&d, CATACAL_E_INVAL, "detection: no %s", img ? "pattern" : "image");
		return at(c, CATACAL_CHAIN_DETECT, CATACAL_E_INVAL, &d, diag);
	}
	c->detected = 1;
	c->vertical_lines = pat->vertical_lines;
	catacal_pattern_wall(pat, &c->wall);
	c->aspect = o.aspect;
	rc = detect(c, img, pat, c->aspect, &d);
	c->seconds[CATACAL_CHAIN_DETECT] = now_s() - t0;
	if (rc || !o.aspect_rim)
		goto out;
	t = now_s();
	c->detect_step = CATACAL_CHAIN_ASPECT;
	rc = rim_aspect(img, c->det, &c->aspect, &d);
	c->seconds[CATACAL_CHAIN_ASPECT] = now_s() - t;
	/* detect again: the ellipse fits expect circles stretched by the aspect */
	if (!rc && fabs(c->aspect - 1.0) > 1e-4) {
		t = now_s();
		c->detect_step = CATACAL_CHAIN_REDETECT;
		rc = detect(c, img, pat, c->aspect, &d);
		c->seconds[CATACAL_CHAIN_REDETECT] = now_s() - t;
	}
out:
	if (!rc)
		add_noise(c, &o);
	return at(c, c->detect_step, rc, &d, diag);
}

int catacal_chain_set_points(struct catacal_chain *c, const struct catacal_point *pts, int n,
			     const struct catacal_pattern *pat,
			     const struct catacal_chain_options *in, struct catacal_diag *diag)
{
	struct catacal_chain_options o;
	struct catacal_diag d;
	double t0 = now_s();
	int rc;

	if (!c)
		return catacal__diag_set(diag, CATACAL_E_INVAL, "chain: no chain");
	if ((rc = options_get(in, &o, &d)))
		return at(c, CATACAL_CHAIN_POINTS, rc, &d, diag);
	if (n < 0 || (n > 0 && !pts)) {
		catacal__diag_set(&d, CATACAL_E_INVAL, "points: %d points at %p", n, (void *)pts);
		return at(c, CATACAL_CHAIN_POINTS, CATACAL_E_INVAL, &d, diag);
	}
	free(c->pts);
	free(c->point_cov);
	free(c->point_how);
	c->point_cov = NULL;
	c->point_how = NULL;
	c->n = 0;
	c->pts = malloc((size_t)(n > 0 ? n : 1) * sizeof *c->pts);
	if (!c->pts) {
		catacal__diag_set(&d, CATACAL_E_NOMEM, "points: out of memory");
		return at(c, CATACAL_CHAIN_POINTS, CATACAL_E_NOMEM, &d, diag);
	}
	if (n > 0)
		memcpy(c->pts, pts, (size_t)n * sizeof *c->pts);
	c->n = n;
	c->detected = 0;
	c->aspect = o.aspect;
	c->vertical_lines = pat ? pat->vertical_lines : 0;
	if (pat) {
		catacal_pattern_wall(pat, &c->wall);
	} else {
		struct catacal_pattern none;

		catacal_pattern_default(&none); /* no wall */
		catacal_pattern_wall(&none, &c->wall);
	}
	add_noise(c, &o);
	c->seconds[CATACAL_CHAIN_POINTS] = now_s() - t0;
	return at(c, CATACAL_CHAIN_POINTS, CATACAL_OK, &d, diag);
}

/*
 * The points as model @p m images them: through a glass wall each point's wall crossing
 * (catacal_wall_refract(), from m's focus), else the points themselves. *q is c->pts
 * without a wall, else a copy the caller frees with free_seen().
 */
static int seen_points(const struct catacal_chain *c, const struct catacal_model *m,
		       struct catacal_point **q)
{
	const double f[3] = {m->dx, m->dy, m->dz};
	int i, rc;

	*q = c->pts;
	if (!(c->wall.thickness_mm > 0.0))
		return CATACAL_OK;
	*q = malloc((size_t)(c->n > 0 ? c->n : 1) * sizeof **q);
	if (!*q)
		return CATACAL_E_NOMEM;
	for (i = 0; i < c->n; i++) {
		(*q)[i] = c->pts[i];
		rc = catacal_wall_refract(&c->wall, f, c->pts[i].pw, (*q)[i].pw, NULL, NULL);
		if (rc) {
			free(*q);
			*q = NULL;
			return rc;
		}
	}
	return CATACAL_OK;
}

static void free_seen(const struct catacal_chain *c, struct catacal_point *q)
{
	if (q != c->pts)
		free(q);
}

/* Residuals of the calibration: what the model images (seen_points()) against the points. */
static int wall_residuals(struct catacal_chain *c)
{
	struct catacal_point *q;
	int rc = seen_points(c, &c->model, &q);

	if (rc)
		return rc;
	rc = catacal_validate_residuals(&c->model, q, c->n, c->errors, &c->res);
	free_seen(c, q);
	return rc;
}

/*
 * The regularised incomplete beta function I_x(a, b) by its continued fraction
 * (evaluated with the modified Lentz method), on the side where it converges fast.
 */
static double inc_beta(double x, double a, double b)
{
	double front, c, d, f, num;
	int m, i;

	if (x <= 0.0)
		return 0.0;
	if (x >= 1.0)
		return 1.0;
	if (x > (a + 1.0) / (a + b + 2.0))
		return 1.0 - inc_beta(1.0 - x, b, a);
	front = exp(lgamma(a + b) - lgamma(a) - lgamma(b) + a * log(x) + b * log1p(-x)) / a;
	f = 1.0;
	c = 1.0;
	d = 0.0;
	for (i = 0; i <= 400; i++) {
		m = i / 2;
		if (i == 0)
			num = 1.0;
		else if (i % 2 == 0)
			num = m * (b - m) * x / ((a + 2.0 * m - 1.0) * (a + 2.0 * m));
		else
			num = -((a + m) * (a + b + m) * x) / ((a + 2.0 * m) * (a + 2.0 * m + 1.0));
		d = 1.0 + num * d;
		if (fabs(d) < 1e-300)
			d = 1e-300;
		d = 1.0 / d;
		c = 1.0 + num / c;
		if (fabs(c) < 1e-300)
			c = 1e-300;
		f *= c * d;
		if (fabs(1.0 - c * d) < 1e-15)
			break;
	}
	return front * (f - 1.0);
}

double catacal_chain_f_sf(double f, int d1, int d2)
{
	if (!(f > 0.0))
		return 1.0;
	return inc_beta(d2 / (d2 + d1 * f), 0.5 * d2, 0.5 * d1);
}

static int solve_once(struct catacal_chain *c, const struct catacal_chain_options *o,
		      struct catacal_diag *diag);

/*
 * --fit auto: forward selection by the F-test. Each group not yet in is fitted on top of
 * the current model; the most significant one joins if its p-value is below the level.
 */
static int noise_sources(const struct catacal_chain *c, const struct catacal_chain_options *o,
			 double u0, double v0, double *vt, double *vr);

static int solve_auto(struct catacal_chain *c, const struct catacal_chain_options *o,
		      struct catacal_diag *diag)
{
	struct catacal_chain_options t = *o;
	struct catacal_model best_m;
	struct catacal_calib_report best_r;
	struct catacal_calib_options best_co;
	double sse_cur;
	int rc, g, nfit_cur, in[2] = {0, 0}, sources;

	memset(c->sel_tried, 0, sizeof c->sel_tried);
	/* a group the caller asked for is in from the start; the others are tested */
	in[0] = o->fit_aspect != 0;
	in[1] = o->fit_tilt != 0;
	t.fit_aspect = in[0];
	t.fit_tilt = in[1];
	rc = solve_once(c, &t, diag);
	if (rc || !c->cr.refined)
		return rc;
	sse_cur = c->cr.lm.rms_px * c->cr.lm.rms_px * c->n;
	nfit_cur = c->cr.lm.nfit;
	/* the errors of the points of one line or circle are one error of the detector's fit:
	   the test counts the independent ones (as the goodness-of-fit test does) */
	sources = noise_sources(c, o, c->model.u0, c->model.v0, NULL, NULL);
	best_m = c->model;
	best_r = c->cr;
	best_co = c->co;
	for (;;) {
		int pick = -1;
		double pbest = 2.0;
		struct catacal_model pm = best_m;
		struct catacal_calib_report pr = best_r;
		struct catacal_calib_options pco = best_co;

		for (g = 0; g < 2; g++) {
			double sse, f;
			int q = g == 0 ? 1 : 2, d2, nu;

			if (in[g])
				continue;
			t.fit_aspect = in[0] || g == 0;
			t.fit_tilt = in[1] || g == 1;
			if (solve_once(c, &t, diag) != CATACAL_OK || !c->cr.refined)
				continue;
			sse = c->cr.lm.rms_px * c->cr.lm.rms_px * c->n;
			d2 = 2 * c->n - c->cr.lm.nfit;
			q = c->cr.lm.nfit - nfit_cur;
			if (d2 < 1 || q < 1)
				continue;
			f = sse > 0.0 ? ((sse_cur - sse) / q) / (sse / d2) : 0.0;
			/* nu independent errors instead of 2 n: F nu / (2 n - p) follows F(q, nu)
			   (the Satterthwaite scaling of catacal_validate_fit_test()) */
			nu = sources > 0 && sources < 2 * c->n ? sources - c->cr.lm.nfit : d2;
			if (nu < 1)
				nu = 1;
			f *= (double)nu / d2;
			c->sel_tried[g] = 1;
			c->sel_f[g] = f;
			c->sel_df[g][0] = q;
			c->sel_df[g][1] = nu;
			c->sel_p[g] = catacal_chain_f_sf(f, q, nu);
			if (c->sel_p[g] < pbest) {
				pbest = c->sel_p[g];
				pick = g;
				pm = c->model;
				pr = c->cr;
				pco = c->co;
			}
		}
		if (pick < 0 || !(pbest < CATACAL_CHAIN_SELECT_LEVEL))
			break;
		in[pick] = 1;
		best_m = pm;
		best_r = pr;
		best_co = pco;
		sse_cur = pr.lm.rms_px * pr.lm.rms_px * c->n;
		nfit_cur = pr.lm.nfit;
	}
	c->model = best_m;
	c->cr = best_r;
	c->co = best_co;
	return CATACAL_OK;
}

/*
 * The refined points' own noise (c->point_cov) as radial and tangential variances about
 * (u0, v0), and the independent errors among them (as for the global fits).
 */
static int refined_noise(const struct catacal_chain *c, double u0, double v0, double *vt,
			 double *vr)
{
	unsigned char line_kept[CATACAL_PATTERN_MAX_VLINES] = {0},
		      circle_kept[CATACAL_PATTERN_MAX_HLINES] = {0};
	int k, sources = 0;

	for (k = 0; k < c->n; k++) {
		const double *cv = c->point_cov + 3 * k;
		double du = c->pts[k].px[0] - u0, dv = c->pts[k].px[1] - v0, d = hypot(du, dv),
		       cu = d > 0.0 ? du / d : 1.0, sv = d > 0.0 ? dv / d : 0.0;
		int j = c->pts[k].line, i = c->pts[k].circle;

		vr[k] = cu * cu * cv[0] + 2.0 * cu * sv * cv[1] + sv * sv * cv[2];
		vt[k] = sv * sv * cv[0] - 2.0 * cu * sv * cv[1] + cu * cu * cv[2];
		if (!(vr[k] > 0.0) || !(vt[k] > 0.0) || !isfinite(vr[k]) || !isfinite(vt[k]))
			return -1;
		/* the independent errors as for the global fits, 2 per line and 5 per circle: a
		 * refined point is shrunk towards its global curves (its error partly theirs),
		 * and counted one per coordinate the F-tests of fit_auto took in tilts an ideal
		 * render does not have (paper-320x240: p = 0.0045) */
		if (j >= 0 && j < CATACAL_PATTERN_MAX_VLINES && !line_kept[j]++)
			sources += 2;
		if (i >= 0 && i < CATACAL_PATTERN_MAX_HLINES && !circle_kept[i]++)
			sources += 5;
	}
	return sources;
}

/*
 * The independent errors among c's 2 n coordinates: 2 per line and 5 per circle of the
 * detection (catacal_validate_detect_noise()), 0 (all 2 n) for given points or with
 * added noise. Optionally the predicted variances (vt, vr: n each, or NULL).
 */
static int noise_sources(const struct catacal_chain *c, const struct catacal_chain_options *o,
			 double u0, double v0, double *vt, double *vr)
{
	double *t = vt, *r = vr;
	int sources = 0, i;

	if (!c->detected)
		return 0;
	if (!t)
		t = calloc((size_t)(c->n > 0 ? c->n : 1), sizeof *t);
	if (!r)
		r = calloc((size_t)(c->n > 0 ? c->n : 1), sizeof *r);
	if (t && r && c->point_cov)
		sources = refined_noise(c, u0, v0, t, r);
	else if (t && r &&
	    catacal_validate_detect_noise(c->det, c->pts, c->n, u0, v0, c->line_rho,
					  c->circle_rho, t, r, &sources) != CATACAL_OK)
		sources = -1;
	if (t && r && sources >= 0)
		for (i = 0; i < c->n; i++) {
			t[i] += o->noise * o->noise;
			r[i] += o->noise * o->noise;
		}
	if (o->noise > 0.0 && sources > 0)
		sources = 0; /* the added noise is independent for every coordinate */
	if (t != vt)
		free(t);
	if (r != vr)
		free(r);
	return sources;
}

/*
 * The quasi-central extension from the single-viewpoint solution (catacal/quasi.h), its
 * F-test counting the detector's independent errors. Its failure leaves the model alone.
 */
static void quasi_fit(struct catacal_chain *c, const struct catacal_chain_options *o)
{
	struct catacal_quasi_fit_options qo;
	int sources = noise_sources(c, o, c->model.u0, c->model.v0, NULL, NULL);

	catacal_quasi_fit_options_default(&qo);
	qo.fit_pinhole = o->pinhole_offset;
	qo.fit_aspect = c->co.solve.fit_aspect;
	qo.fit_pattern_tilt = c->co.solve.fit_tilt;
	c->quasi_tried = 1;
	catacal_quasi_from_model(&c->quasi, &c->model, o->mirror_c_mm);
	c->quasi_rc = catacal_quasi_fit_sources(c->pts, c->n, &qo, sources > 0 ? sources : 0,
						&c->quasi, &c->qrep);
	/* the pattern's tilts the selection added (not asked for) stand in for the mirror's
	   tilt: with the extension kept, they stay only if the nested F-test still needs them
	   (both free are nearly degenerate, issue 11) */
	if (c->quasi_rc == CATACAL_OK && c->qrep.keep && qo.fit_pattern_tilt && !o->fit_tilt) {
		struct catacal_quasi q1;
		struct catacal_quasi_fit_report r1;
		int n2 = 2 * c->n, p2 = c->qrep.nfree, nu = (sources > 0 && sources < n2 ? sources
		                                                                      : n2) - p2;
		double s1, s2, f;

		catacal_quasi_from_model(&q1, &c->model, o->mirror_c_mm);
		q1.m.tilt_x = q1.m.tilt_y = 0.0;
		qo.fit_pattern_tilt = 0;
		if (nu > 0 && n2 > p2 &&
		    catacal_quasi_fit_sources(c->pts, c->n, &qo, sources > 0 ? sources : 0, &q1,
					      &r1) == CATACAL_OK && r1.keep) {
			s1 = r1.rms_px * r1.rms_px * n2;
			s2 = c->qrep.rms_px * c->qrep.rms_px * n2;
			f = s2 > 0.0 ? 0.5 * (s1 - s2) / (s2 / (n2 - p2)) * nu / (n2 - p2) : 1e300;
			if (catacal_chain_f_sf(f, 2, nu) >= CATACAL_CHAIN_SELECT_LEVEL) {
				c->quasi = q1;
				c->qrep = r1;
			}
		}
	}
}

/* The variance of a mean of AR(1) samples against independent ones, rho in 0 .. 0.9. */
static double ar1_factor(double rho)
{
	rho = rho > 0.0 ? (rho < 0.9 ? rho : 0.9) : 0.0;
	return (1.0 + rho) / (1.0 - rho);
}

/* Invert the n x n SPD @p a in place after scaling it to unit diagonal; -1 if singular. */
static int spd_inverse_scaled(double *a, int n)
{
	double d[CATACAL_NPARAMS_EXT];
	int i, j;

	for (i = 0; i < n; i++) {
		if (!(a[i * n + i] > 0.0))
			return -1;
		d[i] = 1.0 / sqrt(a[i * n + i]);
	}
	for (i = 0; i < n; i++)
		for (j = 0; j < n; j++)
			a[i * n + j] *= d[i] * d[j];
	if (catacal__la_spd_inverse(a, n))
		return -1;
	for (i = 0; i < n; i++)
		for (j = 0; j < n; j++)
			a[i * n + j] *= d[i] * d[j];
	return 0;
}

/* The fitted line and ellipse of point @p p: indices into det->lines, det->circles. */
static int fits_of(const struct catacal_detect_result *det, const struct catacal_point *p,
		   int *li, int *ci)
{
	int i;

	*li = *ci = -1;
	for (i = 0; i < det->nlines && i < CATACAL_DETECT_MAX_LINES; i++)
		if (det->lines[i].index == p->line)
			*li = i;
	for (i = 0; i < det->ncircles && i < CATACAL_DETECT_MAX_CIRCLES; i++)
		if (det->circles[i].index == p->circle)
			*ci = i;
	return *li >= 0 && *ci >= 0 ? 0 : -1;
}

/*
 * c->cov_det: the sandwich (J^T J)^-1 J^T S J (J^T J)^-1 of the joint fit (unweighted
 * least squares, as the solver's), S the points' covariance as the detection makes it.
 * A point is the crossing of a fitted line (its normal offset a + b (t - t_mean) along
 * the line: 2 errors) and a fitted ellipse (its radial displacement at angle phi about the
 * centre, h(phi) . c, h the five radial modes: 5 errors); each fit's errors are the least
 * squares' at its own unbiased residual variance, times the AR(1) factor of its residuals'
 * lag-1 correlation; the point moves so that it stays on both perturbed curves. With
 * W_f = sum over f's points of J_i^T D_i (D_i: d(point) / d(f's errors)), the covariance
 * is sum_f A^-1 W_f C_f W_f^T A^-1. A crossing the detector measured again on its own
 * pixels (c->point_how, catacal_detect_refine()) has, for that curve, its own error
 * instead (its variance along the curve's normal from c->point_cov), independent of the
 * other points: A^-1 (sum_i J_i^T d_i s_i d_i^T J_i) A^-1 more. Nothing when the points
 * were not detected.
 */
static void det_covariance(struct catacal_chain *c)
{
	enum { NE = CATACAL_NPARAMS_EXT };
	const struct catacal_detect_result *det = c->det;
	int idx[NE], nf = 0, i, j, k, a, b, f;
	double A[NE * NE], B[NE * NE], *W = NULL, cov[NE * NE];
	int nl = det->nlines < CATACAL_DETECT_MAX_LINES ? det->nlines : CATACAL_DETECT_MAX_LINES;
	int ncir = det->ncircles < CATACAL_DETECT_MAX_CIRCLES ? det->ncircles
							      : CATACAL_DETECT_MAX_CIRCLES;

	c->has_cov_det = 0;
	memset(c->cov_det, 0, sizeof c->cov_det);
	memset(c->sd_det, 0, sizeof c->sd_det);
	if (!c->detected || !c->cr.refined || c->n < 1)
		return;
	for (i = 0; i < CATACAL_NPARAMS; i++)
		idx[nf++] = i;
	if (c->co.solve.fit_aspect)
		idx[nf++] = CATACAL_P_ASPECT;
	if (c->co.solve.fit_tilt) {
		idx[nf++] = CATACAL_P_TILT_X;
		idx[nf++] = CATACAL_P_TILT_Y;
	}
	/* W: per line nf x 2, then per circle nf x 5 */
	W = calloc((size_t)(nl * 2 + ncir * 5) * (size_t)nf, sizeof *W);
	if (!W)
		return;
	memset(A, 0, sizeof A);
	memset(B, 0, sizeof B);
	for (i = 0; i < c->n; i++) {
		const struct catacal_point *p = &c->pts[i];
		const struct catacal_detect_line *l;
		const struct catacal_detect_ellipse *e;
		double px[2], jp[2 * NE], jr[2][NE], nl_[2], ne[2], ur[2], x, y, r, g, det2;
		double binv[2][2], h[5], t, s_line = 0.0, s_circ = 0.0, vl[NE], vn[NE];
		int li, ci, how;

		if (fits_of(det, p, &li, &ci) ||
		    catacal_pattern_project_jacobian(&c->model, &c->wall, p->pw, px, jp, NULL))
			goto out;
		l = &det->lines[li];
		e = &det->circles[ci];
		for (k = 0; k < nf; k++) {
			jr[0][k] = jp[idx[k]];
			jr[1][k] = jp[NE + idx[k]];
		}
		for (a = 0; a < nf; a++)
			for (b = 0; b < nf; b++)
				A[a * nf + b] += jr[0][a] * jr[0][b] + jr[1][a] * jr[1][b];
		/* the two curves' normals at the point, and its radial direction */
		nl_[0] = -l->dir[1];
		nl_[1] = l->dir[0];
		x = p->px[0] - e->centre[0];
		y = p->px[1] - e->centre[1];
		r = hypot(x, y);
		ne[0] = e->m[0] * x + e->m[1] * y;
		ne[1] = e->m[1] * x + e->m[2] * y;
		g = hypot(ne[0], ne[1]);
		if (!(r > 0.0) || !(g > 0.0))
			goto out;
		ne[0] /= g;
		ne[1] /= g;
		ur[0] = x / r;
		ur[1] = y / r;
		det2 = nl_[0] * ne[1] - nl_[1] * ne[0];
		if (!(fabs(det2) > 1e-6))
			goto out;
		/* d(point) = B^-1 (line offset, ellipse normal displacement), B rows nl_, ne */
		binv[0][0] = ne[1] / det2;
		binv[0][1] = -nl_[1] / det2;
		binv[1][0] = -ne[0] / det2;
		binv[1][1] = nl_[0] / det2;
		t = (p->px[0] - l->point[0]) * l->dir[0] + (p->px[1] - l->point[1]) * l->dir[1] -
		    c->line_moment[li][1];
		harmonics(atan2(y, x), h);
		g = ne[0] * ur[0] + ne[1] * ur[1]; /* a radial move's normal part */
		/* a crossing measured on its own pixels (catacal_detect_refine()): that curve's
		   offset is the point's own error, of its own variance along the curve's normal */
		how = c->point_cov && c->point_how ? c->point_how[i] : 0;
		if (how) {
			const double *cv = c->point_cov + 3 * i;

			s_line = nl_[0] * nl_[0] * cv[0] + 2.0 * nl_[0] * nl_[1] * cv[1] +
				 nl_[1] * nl_[1] * cv[2];
			s_circ = ne[0] * ne[0] * cv[0] + 2.0 * ne[0] * ne[1] * cv[1] +
				 ne[1] * ne[1] * cv[2];
		}
		for (k = 0; k < nf; k++) {
			/* J_i^T column of each curve's unit displacement */
			double jl = jr[0][k] * binv[0][0] + jr[1][k] * binv[1][0];
			double jn = jr[0][k] * binv[0][1] + jr[1][k] * binv[1][1], je = jn * g;
			double *wl = W + (size_t)li * 2 * nf, *we = W + ((size_t)nl * 2 + ci * 5) * nf;

			vl[k] = jl;
			vn[k] = jn;
			if (!(how & CATACAL_DETECT_REFINED_LINE)) {
				wl[k] += jl;
				wl[nf + k] += jl * t;
			}
			if (!(how & CATACAL_DETECT_REFINED_CIRCLE))
				for (f = 0; f < 5; f++)
					we[f * nf + k] += je * h[f];
		}
		for (k = 0; k < nf; k++)
			for (j = 0; j < nf; j++) {
				if (how & CATACAL_DETECT_REFINED_LINE)
					B[k * nf + j] += vl[k] * vl[j] * s_line;
				if (how & CATACAL_DETECT_REFINED_CIRCLE)
					B[k * nf + j] += vn[k] * vn[j] * s_circ;
			}
	}
	if (spd_inverse_scaled(A, nf))
		goto out;
	memset(cov, 0, sizeof cov);
	/* the refined points' own errors: A^-1 B A^-1 */
	for (k = 0; k < nf; k++)
		for (j = 0; j < nf; j++) {
			double acc = 0.0;
			int u;

			for (a = 0; a < nf; a++)
				for (u = 0; u < nf; u++)
					acc += A[k * nf + a] * B[a * nf + u] * A[u * nf + j];
			cov[k * nf + j] = acc;
		}
	for (f = 0; f < nl + ncir; f++) {
		int line = f < nl, m = line ? 2 : 5, ix = line ? f : f - nl;
		double *w = line ? W + (size_t)ix * 2 * nf : W + ((size_t)nl * 2 + ix * 5) * nf;
		double C[25], V[5 * NE], s2, nin;

		if (line) {
			const struct catacal_detect_line *l = &det->lines[ix];
			double *mo = c->line_moment[ix];

			if (!(mo[0] > 2.0))
				continue;
			nin = mo[0];
			s2 = l->rms_px * l->rms_px * nin / (nin - 2.0) * ar1_factor(c->line_rho[ix]);
			if (!(mo[2] > 0.0))
				continue;
			memset(C, 0, sizeof C);
			C[0] = s2 / nin;
			C[3] = s2 / mo[2];
		} else {
			const struct catacal_detect_ellipse *e = &det->circles[ix];

			memcpy(C, c->circle_gram[ix], sizeof C);
			nin = C[0];
			if (!(nin > 5.0))
				continue;
			if (spd_inverse_scaled(C, 5))
				continue; /* too little of the circle: its modes are not separated */
			s2 = e->rms_px * e->rms_px * nin / (nin - 5.0) * ar1_factor(c->circle_rho[ix]);
			for (k = 0; k < 25; k++)
				C[k] *= s2;
		}
		/* V = A^-1 W_f (nf x m, stored column f: V[col * nf + row]) */
		for (a = 0; a < m; a++)
			for (k = 0; k < nf; k++) {
				double acc = 0.0;

				for (j = 0; j < nf; j++)
					acc += A[k * nf + j] * w[a * nf + j];
				V[a * nf + k] = acc;
			}
		for (k = 0; k < nf; k++)
			for (j = 0; j < nf; j++) {
				double acc = 0.0;

				for (a = 0; a < m; a++)
					for (b = 0; b < m; b++)
						acc += V[a * nf + k] * C[a * m + b] * V[b * nf + j];
				cov[k * nf + j] += acc;
			}
	}
	for (k = 0; k < nf; k++)
		for (j = 0; j < nf; j++)
			c->cov_det[idx[k] * NE + idx[j]] = cov[k * nf + j];
	for (k = 0; k < NE; k++)
		c->sd_det[k] = sqrt(c->cov_det[k * NE + k] > 0.0 ? c->cov_det[k * NE + k] : 0.0);
	c->has_cov_det = 1;
out:
	free(W);
}

/*
 * The strip's seam (see chain.h, c->seam_*): points @p q as @p p with the azimuth of each
 * pattern point moved by (m - (N - 1) / 2) dp, m = (line - js) mod N.
 */
static void seam_points(const struct catacal_point *p, int n, int nv, int js, double dp,
			struct catacal_point *q)
{
	int i;

	for (i = 0; i < n; i++) {
		int m = ((p[i].line - js) % nv + nv) % nv;
		double a = (m - 0.5 * (nv - 1)) * dp, ca = cos(a), sa = sin(a);

		q[i] = p[i];
		q[i].pw[0] = ca * p[i].pw[0] - sa * p[i].pw[1];
		q[i].pw[1] = sa * p[i].pw[0] + ca * p[i].pw[1];
	}
}

/*
 * The linearised seam at c's model: for each place js of the seam, the Gauss-Newton
 * step dp of the joint fit with the seam's column added, and the cost it removes. The
 * best place into *js, its step into *dp, the column's Schur complement into *schur.
 * @return 0, or -1 (no projection, singular).
 */
static int seam_step(const struct catacal_chain *c, const struct catacal_point *pts, int fixed_js,
		     int *js, double *dp, double *schur)
{
	enum { NE = CATACAL_NPARAMS_EXT };
	int idx[NE], nf = 0, i, k, j, a, nv = c->vertical_lines, best = -1, ok = -1;
	double A[NE * NE], gp[NE], *col = NULL, *jac = NULL, *res = NULL, bestred = -1.0;

	for (i = 0; i < CATACAL_NPARAMS; i++)
		idx[nf++] = i;
	if (c->co.solve.fit_aspect)
		idx[nf++] = CATACAL_P_ASPECT;
	if (c->co.solve.fit_tilt) {
		idx[nf++] = CATACAL_P_TILT_X;
		idx[nf++] = CATACAL_P_TILT_Y;
	}
	col = malloc((size_t)c->n * 2 * sizeof *col);
	jac = malloc((size_t)c->n * 2 * NE * sizeof *jac);
	res = malloc((size_t)c->n * 2 * sizeof *res);
	if (!col || !jac || !res)
		goto out;
	memset(A, 0, sizeof A);
	memset(gp, 0, sizeof gp);
	for (i = 0; i < c->n; i++) {
		double px[2], jp[2 * NE], jx[6], t[3] = {-pts[i].pw[1], pts[i].pw[0], 0.0};

		if (catacal_pattern_project_jacobian(&c->model, &c->wall, pts[i].pw, px, jp, jx))
			goto out;
		for (k = 0; k < 2; k++) {
			double *row = jac + (2 * (size_t)i + k) * NE;

			for (a = 0; a < nf; a++)
				row[a] = jp[k * NE + idx[a]];
			/* d(pixel) / d(azimuth of the pattern point) */
			col[2 * i + k] = jx[3 * k] * t[0] + jx[3 * k + 1] * t[1] + jx[3 * k + 2] * t[2];
			res[2 * i + k] = pts[i].px[k] - px[k];
			for (a = 0; a < nf; a++) {
				gp[a] += row[a] * res[2 * i + k];
				for (j = 0; j < nf; j++)
					A[a * nf + j] += row[a] * row[j];
			}
		}
	}
	if (spd_inverse_scaled(A, nf))
		goto out;
	for (k = 0; k < nv; k++) {
		double b[NE] = {0.0}, d = 0.0, g = 0.0, bab = 0.0, bag = 0.0, sc, red;

		if (fixed_js >= 0 && k != fixed_js)
			continue;
		for (i = 0; i < 2 * c->n; i++) {
			int m = ((pts[i / 2].line - k) % nv + nv) % nv;
			double cv = col[i] * (m - 0.5 * (nv - 1));

			for (a = 0; a < nf; a++)
				b[a] += jac[(size_t)i * NE + a] * cv;
			d += cv * cv;
			g += cv * res[i];
		}
		for (a = 0; a < nf; a++)
			for (j = 0; j < nf; j++) {
				bab += b[a] * A[a * nf + j] * b[j];
				bag += b[a] * A[a * nf + j] * gp[j];
			}
		sc = d - bab;
		if (!(sc > 1e-12 * d))
			continue;
		red = (g - bag) * (g - bag) / sc;
		if (red > bestred) {
			bestred = red;
			best = k;
			*dp = (g - bag) / sc;
			*schur = sc;
		}
	}
	if (best >= 0) {
		*js = best;
		ok = 0;
	}
out:
	free(col);
	free(jac);
	free(res);
	return ok;
}

/*
 * Options seam: fit the seam (its place by the linearised fit, then dp by Gauss-Newton
 * steps, each a full fit of the model with the seam's points) and keep it when the
 * F-test of the nested fits rejects "no seam" at CATACAL_CHAIN_SELECT_LEVEL, the p-value
 * multiplied by N for the place chosen among N. Kept: c->pts carry the seam's azimuths
 * and the model is the fit with them; else c is as it was.
 */
static int solve_seam(struct catacal_chain *c, const struct catacal_chain_options *o,
		      struct catacal_diag *diag)
{
	struct catacal_point *nominal = NULL;
	struct catacal_chain_options t = *o; /* the groups the selection chose */
	struct catacal_model m0 = c->model;
	struct catacal_calib_report r0 = c->cr;
	struct catacal_calib_options co0 = c->co;
	double sse0, sse1, dp = 0.0, step = 0.0, schur = 0.0, radius = 0.0, f, sig2;
	int js = -1, it, nv = c->vertical_lines, d2, nu, sources, i, rc = CATACAL_OK;

	c->seam_tried = c->seam_kept = 0;
	if (!o->seam || nv < 4 || !c->cr.refined || c->n < 1)
		return CATACAL_OK;
	t.fit_aspect = c->co.solve.fit_aspect;
	t.fit_tilt = c->co.solve.fit_tilt;
	nominal = malloc((size_t)c->n * sizeof *nominal);
	if (!nominal)
		return CATACAL_OK;
	memcpy(nominal, c->pts, (size_t)c->n * sizeof *nominal);
	sse0 = c->cr.lm.rms_px * c->cr.lm.rms_px * c->n;
	if (seam_step(c, nominal, -1, &js, &step, &schur))
		goto restore;
	for (it = 0; it < 4; it++) {
		dp += step;
		if (!(fabs(dp) < 0.5 * 2.0 * M_PI / nv))
			goto restore; /* more than half a line spacing: not a seam */
		seam_points(nominal, c->n, nv, js, dp, c->pts);
		if (solve_once(c, &t, diag) != CATACAL_OK || !c->cr.refined)
			goto restore;
		if (seam_step(c, c->pts, js, &js, &step, &schur))
			goto restore;
		/* the step is now about the seam's points: continue from dp */
		if (fabs(step) < 1e-6 * fabs(dp) + 1e-12)
			break;
	}
	c->seam_tried = 1;
	sse1 = c->cr.lm.rms_px * c->cr.lm.rms_px * c->n;
	d2 = 2 * c->n - c->cr.lm.nfit - 1;
	sources = noise_sources(c, o, c->model.u0, c->model.v0, NULL, NULL);
	nu = sources > 0 && sources < 2 * c->n ? sources - c->cr.lm.nfit - 1 : d2;
	if (d2 < 1 || nu < 1 || !(sse1 > 0.0))
		goto restore;
	f = (sse0 - sse1) / (sse1 / d2) * ((double)nu / d2);
	for (i = 0; i < c->n; i++)
		radius += hypot(nominal[i].pw[0], nominal[i].pw[1]) / c->n;
	sig2 = sse1 / d2;
	c->seam_line = js;
	c->seam_mm = -nv * radius * dp;
	c->seam_sd_mm = nv * radius * sqrt(sig2 / schur);
	c->seam_f = f;
	c->seam_p = fmin(1.0, nv * catacal_chain_f_sf(f, 1, nu));
	if (c->seam_p < CATACAL_CHAIN_SELECT_LEVEL) {
		c->seam_kept = 1;
		goto done;
	}
restore:
	memcpy(c->pts, nominal, (size_t)c->n * sizeof *nominal);
	c->model = m0;
	c->cr = r0;
	c->co = co0;
done:
	free(nominal);
	return rc;
}

static int solve(struct catacal_chain *c, const struct catacal_chain_options *o,
		 struct catacal_diag *diag)
{
	int rc;

	c->seam_tried = c->seam_kept = 0;
	c->quasi_tried = 0;
	rc = o->fit_auto ? solve_auto(c, o, diag) : solve_once(c, o, diag);
	if (!rc && o->mirror_c_mm > 0.0)
		quasi_fit(c, o);
	/* the seam's test assumes the single-viewpoint model: not when the data called for
	   the mirror's tilt (a tilted mirror's misfit would pass for a seam) */
	if (!rc && !(c->quasi_tried && c->quasi_rc == CATACAL_OK && c->qrep.keep))
		rc = solve_seam(c, o, diag);
	/* the selection and the extension again on the seam's points (an uneven pitch
	   biases them) */
	if (!rc && c->seam_kept) {
		if (o->fit_auto)
			rc = solve_auto(c, o, diag);
		if (!rc && o->mirror_c_mm > 0.0)
			quasi_fit(c, o);
	}
	if (rc)
		return rc;
	free(c->errors);
	c->errors = calloc((size_t)(c->n > 0 ? c->n : 1), sizeof *c->errors);
	if (!c->errors)
		return catacal__diag_set(diag, CATACAL_E_NOMEM, "validation: out of memory");
	rc = wall_residuals(c);
	if (rc)
		catacal__diag_set(diag, rc, "validation: residuals: %s", catacal_strerror(rc));
	if (!rc)
		det_covariance(c);
	return rc;
}

int catacal_chain_solve(struct catacal_chain *c, const struct catacal_chain_options *in,
			struct catacal_diag *diag)
{
	struct catacal_chain_options o;
	struct catacal_diag d;
	double t0 = now_s();
	int rc;

	if (!c)
		return catacal__diag_set(diag, CATACAL_E_INVAL, "chain: no chain");
	rc = options_get(in, &o, &d);
	if (!rc && !c->pts)
		rc = catacal__diag_set(&d, CATACAL_E_INVAL, "solve: no points (detect or set them)");
	if (!rc)
		rc = solve(c, &o, &d);
	c->seconds[CATACAL_CHAIN_SOLVE] = now_s() - t0;
	return at(c, CATACAL_CHAIN_SOLVE, rc, &d, diag);
}

static int solve_once(struct catacal_chain *c, const struct catacal_chain_options *o,
		      struct catacal_diag *diag)
{
	catacal_calib_options_default(&c->co);
	c->co.psi_method = o->psi_method;
	c->co.refine = o->refine;
	c->co.solve.huber_px = o->huber;
	c->co.solve.wall = c->wall; /* the points are seen through the pattern's glass wall */
	c->co.solve.fit_aspect = o->fit_aspect;
	c->co.solve.fit_tilt = o->fit_tilt;
	catacal_model_default(&c->model);
	c->model.aspect = c->detected ? c->aspect : o->aspect;
	if (o->has_lens)
		memcpy(c->model.lens, o->lens, sizeof c->model.lens);
	c->co.centre = CATACAL_CALIB_CENTRE_POINTS;
	if (o->has_centre) {
		c->co.centre = CATACAL_CALIB_CENTRE_GIVEN;
		c->model.u0 = o->centre[0];
		c->model.v0 = o->centre[1];
	} else if (c->detected) {
		/* the detector's intersection of the fitted lines uses every line pixel */
		c->co.centre = CATACAL_CALIB_CENTRE_GIVEN;
		c->model.u0 = c->det->centre[0];
		c->model.v0 = c->det->centre[1];
	}
	c->start = c->model;
	return catacal_calib_solve(c->pts, c->n, &c->co, &c->model, &c->cr, diag);
}

static void validate(struct catacal_chain *c, const struct catacal_chain_options *o)
{
	struct catacal_diag diag;

	c->has_xval = c->has_jk = 0;
	c->xval_note[0] = c->jk_note[0] = '\0';
	if (o->xval_reps > 0) {
		struct catacal_crossval_options xo;

		catacal_crossval_options_default(&xo);
		xo.fit_points = o->xval_points;
		xo.repetitions = o->xval_reps;
		xo.seed = o->seed;
		if (xo.fit_points >= c->n)
			snprintf(
			    c->xval_note, sizeof c->xval_note,
			    "cross-validation skipped: %d points, cannot fit %d and test the rest",
			    c->n, xo.fit_points);
		else if (catacal_validate_crossval(c->pts, c->n, &c->co, &c->start, &xo, &c->xv,
						   &diag))
			snprintf(c->xval_note, sizeof c->xval_note, "cross-validation skipped: %s",
				 diag.msg);
		else
			c->has_xval = 1;
	}
	if (o->jackknife) {
		if (catacal_validate_jackknife(c->pts, c->n, &c->co, &c->start, &c->jk, &diag))
			snprintf(c->jk_note, sizeof c->jk_note, "jackknife skipped: %s", diag.msg);
		else
			c->has_jk = 1;
	}
}

void catacal_chain_validate(struct catacal_chain *c, const struct catacal_chain_options *in)
{
	struct catacal_chain_options o;
	struct catacal_diag d;
	double t0 = now_s();

	if (!c)
		return;
	if (options_get(in, &o, &d)) {
		c->has_xval = c->has_jk = 0;
		snprintf(c->xval_note, sizeof c->xval_note, "cross-validation skipped: %s", d.msg);
		snprintf(c->jk_note, sizeof c->jk_note, "jackknife skipped: %s", d.msg);
	} else {
		validate(c, &o);
	}
	c->seconds[CATACAL_CHAIN_VALIDATE] = now_s() - t0;
	at(c, CATACAL_CHAIN_VALIDATE, CATACAL_OK, NULL, NULL);
}

void catacal_chain_params(const struct catacal_chain *c, int width, int height,
			struct catacal_params *p)
{
	catacal_params_init(p);
	p->model = c->model;
	p->width = width;
	p->height = height;
	p->has_sd = c->cr.refined;
	/* detected points: the sd at the detector's correlated noise (cov_det), else the
	   solver's independent-noise sd at its own residual */
	{
		const double *sd = c->has_cov_det ? c->sd_det : c->cr.lm.sd_ext;

		if (p->has_sd)
			memcpy(p->sd, sd, sizeof p->sd);
		if (p->has_sd && c->co.solve.fit_aspect)
			p->sd_aspect = sd[CATACAL_P_ASPECT];
		if (p->has_sd && c->co.solve.fit_tilt) {
			p->sd_tilt[0] = sd[CATACAL_P_TILT_X];
			p->sd_tilt[1] = sd[CATACAL_P_TILT_Y];
		}
	}
	p->has_residuals = 1;
	p->residual_mean_px = c->res.mean_px;
	p->residual_rms_px = c->res.rms_px;
	p->residual_max_px = c->res.max_px;
	p->residual_points = c->res.points;
}

void catacal_chain_params_quasi(const struct catacal_chain *c, int width, int height,
				struct catacal_params *p, struct catacal_params_quasi *x)
{
	catacal_chain_params(c, width, height, p);
	memset(x, 0, sizeof *x);
	if (!c->quasi_kept)
		return;
	p->model = c->quasi.m;
	x->has_quasi = 1;
	x->c_mm = c->quasi.c_mm;
	memcpy(x->tilt, c->quasi.tilt, sizeof x->tilt);
	memcpy(x->pinhole, c->quasi.pinhole, sizeof x->pinhole);
	x->sd_tilt[0] = c->qrep.sd[CATACAL_Q_TILT_X];
	x->sd_tilt[1] = c->qrep.sd[CATACAL_Q_TILT_Y];
	x->sd_pinhole[0] = c->qrep.sd[CATACAL_Q_PIN_X];
	x->sd_pinhole[1] = c->qrep.sd[CATACAL_Q_PIN_Y];
	x->f_stat = c->qrep.f_stat > 0.0 ? c->qrep.f_stat : 0.0;
	x->p_value = c->qrep.p_value > 0.0 ? c->qrep.p_value : 0.0;
	x->svp_rms_px = c->qrep.rms_start_px;
	x->rms_px = c->qrep.rms_px;
	/* the sd of the 8 are the extended fit's; the residuals the single-viewpoint fit's */
	if (p->has_sd)
		memcpy(p->sd, c->qrep.sd, sizeof p->sd);
	p->has_residuals = 0;
}

/*
 * The fit test of @p m on c's points, the measurement noise predicted as catacal_chain_accept()
 * does. @return 1 if tested (into @p ft), 0 if no noise is known.
 */
static int fit_test_of(const struct catacal_chain *c, const struct catacal_chain_options *o,
		       const struct catacal_model *m, int nfit, struct catacal_fit_test *ft)
{
	struct catacal_point *q;
	double *vt, *vr;
	int i, sources = 0, ok = 0;

	if (seen_points(c, m, &q))
		return 0;
	if (!c->detected) {
		ok = o->sigma > 0.0 && catacal_validate_fit_test(m, q, c->n, NULL, NULL, o->sigma, 0,
								 nfit, ft) == CATACAL_OK;
		free_seen(c, q);
		return ok;
	}
	vt = calloc((size_t)(c->n > 0 ? c->n : 1), sizeof *vt);
	vr = calloc((size_t)(c->n > 0 ? c->n : 1), sizeof *vr);
	/* the detected points' noise: each refined point's own (noise_sources()) */
	if (vt && vr && (sources = noise_sources(c, o, m->u0, m->v0, vt, vr)) >= 0) {
		(void)i;
		ok = catacal_validate_fit_test(m, q, c->n, vt, vr, 0.0, sources, nfit, ft) ==
		     CATACAL_OK;
	}
	free_seen(c, q);
	free(vt);
	free(vr);
	return ok;
}

/*
 * A refused calibration: would a strong radial camera lens explain the data? The chain
 * again from the same start with k1 given on a grid spanning ordinary lenses (OpenCV
 * reports k1 of -0.5 .. 0.3 for them); the best plausible k1 that passes the fit test
 * (the same level and ratio as the plain model's) is kept. No threshold of its own.
 */
static int lens_probe(struct catacal_chain *c, const struct catacal_chain_options *o, int width,
		      int height, const struct catacal_pattern *pat)
{
	struct catacal_calib_report rep;
	struct catacal_fit_test ft;
	struct catacal_diag diag;
	struct catacal_model m;
	int step;

	c->lens_suspected = 0;
	for (step = -12; step <= 8; step++) {
		double k1 = 0.05 * step;

		if (step == 0)
			continue;
		m = c->start;
		m.lens[0] = k1;
		if (catacal_calib_solve(c->pts, c->n, &c->co, &m, &rep, &diag) != CATACAL_OK ||
		    catacal_validate_plausible(&m, width, height, pat, &diag) != CATACAL_OK ||
		    !fit_test_of(c, o, &m, rep.refined ? rep.lm.nfit : 0, &ft) || ft.poor)
			continue;
		if (!c->lens_suspected || ft.ratio < c->lens_ratio) {
			c->lens_suspected = 1;
			c->lens_k1 = k1;
			c->lens_ratio = ft.ratio;
		}
	}
	return c->lens_suspected;
}

static int lens_refusal(struct catacal_chain *c)
{
	c->verdict = CATACAL_CHAIN_POOR_FIT;
	snprintf(c->verdict_msg, sizeof c->verdict_msg,
		 "the camera lens distorts strongly: calibrate it first (e.g. OpenCV "
		 "calibrateCamera) and give its k1, k2, p1, p2 as a fixed input of the "
		 "calibration (the camera lens). Without a lens the model does not explain the "
		 "data; with a radial lens k1 = %.2f given (a guess: one image cannot measure it) "
		 "the fit passes, %.3g times the measurement noise",
		 c->lens_k1, c->lens_ratio);
	return CATACAL_E_SOLVE_POOR_FIT;
}


static int accept_plain(struct catacal_chain *c, const struct catacal_chain_options *o,
				    int width, int height, const struct catacal_pattern *pat)
{
	struct catacal_diag diag;
	struct catacal_point *q; /* what the model images: through the glass wall */
	double *vt = NULL, *vr = NULL;
	int rc, i, sources = 0, nfit = c->cr.refined && c->cr.lm.nfit > 0 ? c->cr.lm.nfit : 0;

	c->verdict = CATACAL_CHAIN_ACCEPTED;
	c->verdict_msg[0] = c->fit_note[0] = '\0';
	memset(&c->fit, 0, sizeof c->fit);
	if ((rc = seen_points(c, &c->model, &q)))
		return rc;
	rc = catacal_validate_plausible(&c->model, width, height, pat, &diag);
	if (!rc)
		rc = catacal_validate_labels(&c->model, q, c->n, NULL, NULL, &diag);
	if (rc) {
		free_seen(c, q);
		c->verdict = CATACAL_CHAIN_IMPLAUSIBLE;
		snprintf(c->verdict_msg, sizeof c->verdict_msg,
			 "%s: the points do not determine a real camera (check that they come "
			 "from this image and this pattern)",
			 diag.msg);
		return rc;
	}
	if (c->detected) {
		vt = calloc((size_t)(c->n > 0 ? c->n : 1), sizeof *vt);
		vr = calloc((size_t)(c->n > 0 ? c->n : 1), sizeof *vr);
		if (!vt || !vr) {
			snprintf(c->fit_note, sizeof c->fit_note, "fit not tested: out of memory");
			goto out;
		}
		/* each refined point's own noise, else the global fits' (noise_sources()) */
		sources = noise_sources(c, o, c->model.u0, c->model.v0, vt, vr);
		if (sources < 0) {
			snprintf(c->fit_note, sizeof c->fit_note,
				 "fit not tested: the detection gives no noise for every point");
			goto out;
		}
		(void)i;
		rc = catacal_validate_fit_test(&c->model, q, c->n, vt, vr, 0.0, sources, nfit,
					       &c->fit);
	} else if (o->sigma > 0.0) {
		rc = catacal_validate_fit_test(&c->model, q, c->n, NULL, NULL, o->sigma, 0, nfit,
					       &c->fit);
	} else {
		snprintf(c->fit_note, sizeof c->fit_note,
			 "fit not tested: the measurement noise of the given points is unknown "
			 "(give it, px per coordinate)");
		goto out;
	}
	if (rc) {
		memset(&c->fit, 0, sizeof c->fit);
		snprintf(c->fit_note, sizeof c->fit_note, "fit not tested: %s", catacal_strerror(rc));
		goto out;
	}
	if (c->fit.poor) {
		c->verdict = CATACAL_CHAIN_POOR_FIT;
		snprintf(c->verdict_msg, sizeof c->verdict_msg,
			 "poor fit: the reprojection error is %.3g times the measurement noise "
			 "(%.3g px against %.3g px per coordinate; chi-square test p = %.2g, below "
			 "%g, and more than %g times): the model does not explain the data. The mirror is probably tilted or "
			 "off-axis relative to the camera, the pixels are not square (estimate the "
			 "pixel aspect in the fit, or measure it on the mirror rim), the camera lens "
			 "distorts (calibrate it first and give it as a fixed input), or the pattern is not what its file says (check its diameter, spacing "
			 "and line counts)",
			 c->fit.ratio, c->fit.rms_px, c->fit.noise_px, c->fit.p_value, c->fit.level,
			 c->fit.min_ratio);
		free(vt);
		free(vr);
		free_seen(c, q);
		return CATACAL_E_SOLVE_POOR_FIT;
	}
out:
	free(vt);
	free(vr);
	free_seen(c, q);
	return CATACAL_OK;
}

/*
 * The acceptance: plausible, then the fit test; a refusal probed for a strong lens. This
 * is the one function that decides (catacal_chain_accept() only times and records it).
 */
/*
 * The extended model selected by its F-test: plausible (its single-viewpoint part) and
 * its own goodness-of-fit test against the same noise as the plain model's.
 */
static int accept_quasi(struct catacal_chain *c, const struct catacal_chain_options *o,
			int width, int height, const struct catacal_pattern *pat)
{
	const struct catacal_quasi *q = &c->quasi;
	struct catacal_fit_test ft;
	struct catacal_diag diag;
	double *vt = NULL, *vr = NULL, tilt = hypot(q->tilt[0], q->tilt[1]) * 180.0 / M_PI;
	int rc, sources = 0;

	c->fit_svp = c->fit;
	rc = catacal_validate_plausible(&q->m, width, height, pat, &diag);
	if (rc) {
		c->verdict = CATACAL_CHAIN_IMPLAUSIBLE;
		snprintf(c->verdict_msg, sizeof c->verdict_msg,
			 "the quasi-central model (mirror tilt %.3f deg) is implausible: %s", tilt,
			 diag.msg);
		return rc;
	}
	memset(&ft, 0, sizeof ft);
	if (c->detected) {
		vt = calloc((size_t)(c->n > 0 ? c->n : 1), sizeof *vt);
		vr = calloc((size_t)(c->n > 0 ? c->n : 1), sizeof *vr);
		if (!vt || !vr)
			rc = CATACAL_E_NOMEM;
		else if ((sources = noise_sources(c, o, q->m.u0, q->m.v0, vt, vr)) < 0)
			rc = CATACAL_E_RANGE;
		else
			rc = catacal_validate_fit_test_quasi(q, c->pts, c->n, vt, vr, 0.0, sources,
							     c->qrep.nfree, &ft);
	} else if (o->sigma > 0.0) {
		rc = catacal_validate_fit_test_quasi(q, c->pts, c->n, NULL, NULL, o->sigma, 0,
						     c->qrep.nfree, &ft);
	} else {
		rc = -1; /* not testable: as the plain model, accepted untested */
	}
	free(vt);
	free(vr);
	if (rc > 0 || rc < -1 || (rc == 0 && ft.poor)) {
		c->verdict = CATACAL_CHAIN_POOR_FIT;
		if (rc == 0) {
			c->fit = ft;
			snprintf(c->verdict_msg, sizeof c->verdict_msg,
				 "poor fit even with the mirror's tilt (%.3f deg) in the model: the "
				 "reprojection error is %.3g times the measurement noise (%.3g px "
				 "against %.3g px; the single-viewpoint model %.3g times): the mirror "
				 "or the camera is misaligned in a way the quasi-central model does not "
				 "describe, or the pattern is not what its file says",
				 tilt, ft.ratio, ft.rms_px, ft.noise_px, c->fit_svp.ratio);
		} else {
			snprintf(c->verdict_msg, sizeof c->verdict_msg,
				 "the quasi-central model could not be tested: %s",
				 catacal_strerror(rc));
		}
		return CATACAL_E_SOLVE_POOR_FIT;
	}
	if (rc == 0)
		c->fit = ft;
	c->quasi_kept = 1;
	c->verdict = CATACAL_CHAIN_ACCEPTED;
	c->verdict_msg[0] = '\0';
	snprintf(c->model_note, sizeof c->model_note,
		 "quasi-central: the mirror is tilted %.3f deg (sd %.3f) about its focus%s; the "
		 "F-test selected it over the single-viewpoint model (F = %.4g, p = %.2g, level "
		 "%g), whose residual is %.3g px%s, against %.3g px with the tilt",
		 tilt,
		 hypot(c->qrep.sd[CATACAL_Q_TILT_X], c->qrep.sd[CATACAL_Q_TILT_Y]) / sqrt(2.0) *
		     180.0 / M_PI,
		 o->pinhole_offset ? ", with the lateral pinhole offset" : "", c->qrep.f_stat,
		 c->qrep.p_value, CATACAL_CHAIN_SELECT_LEVEL, c->qrep.rms_start_px,
		 c->fit_svp.tested ? " (refused alone)" : "", c->qrep.rms_px);
	return CATACAL_OK;
}

/* An accepted calibration: would a camera lens explain the data better? A warning. */
static void lens_warning(struct catacal_chain *c, const struct catacal_chain_options *o)
{
	int sources = noise_sources(c, o, c->model.u0, c->model.v0, NULL, NULL);

	if (catacal_validate_lens_probe(c->pts, c->n, &c->model, &c->co.solve,
					sources > 0 ? sources : 0, &c->lens) != CATACAL_OK)
		return;
	c->lens_probed = 1;
	if (c->lens.suspected)
		snprintf(c->lens_note, sizeof c->lens_note,
			 "the data show a camera lens the model absorbs into k and alpha: a radial "
			 "%s of about %.2f fits better (F = %.3g, p = %.2g, below %g), and the rays "
			 "of the two explanations differ by up to %.2f deg over the field. One image "
			 "cannot measure the lens: calibrate it first (e.g. OpenCV calibrateCamera) "
			 "and give its k1, k2, p1, p2 as a fixed input of the calibration",
			 c->lens.coef == CATACAL_LENS_K2 ? "k2" : "k1", c->lens.value, c->lens.f_stat,
			 c->lens.p_value, c->lens.level,
			 c->lens.ray_max_deg);
}

static int accept(struct catacal_chain *c, const struct catacal_chain_options *o, int width,
		  int height, const struct catacal_pattern *pat)
{
	int rc = accept_plain(c, o, width, height, pat);

	c->lens_suspected = 0;
	c->quasi_kept = 0;
	c->lens_probed = 0;
	c->model_note[0] = c->lens_note[0] = '\0';
	memset(&c->fit_svp, 0, sizeof c->fit_svp);
	if (c->quasi_tried && c->quasi_rc == CATACAL_OK && c->qrep.keep)
		return accept_quasi(c, o, width, height, pat);
	if (rc != CATACAL_OK && !catacal_model_has_lens(&c->model) &&
	    (c->detected || o->sigma > 0.0) && lens_probe(c, o, width, height, pat))
		return lens_refusal(c);
	if (rc == CATACAL_OK && o->lens_probe && !catacal_model_has_lens(&c->model) &&
	    (c->detected || o->sigma > 0.0))
		lens_warning(c, o);
	if (rc == CATACAL_OK)
		snprintf(c->model_note, sizeof c->model_note, "single-viewpoint%s",
			 c->quasi_tried ? c->quasi_rc == CATACAL_OK
					      ? ": the F-test did not call for the mirror's tilt"
					      : ": the quasi-central fit failed"
					: "");
	return rc;
}

int catacal_chain_accept(struct catacal_chain *c, const struct catacal_chain_options *in,
			 int width, int height, const struct catacal_pattern *pat)
{
	struct catacal_chain_options o;
	struct catacal_diag d;
	double t0 = now_s();
	int rc;

	if (!c)
		return CATACAL_E_INVAL;
	rc = options_get(in, &o, &d);
	if (!rc && !c->pts)
		rc = catacal__diag_set(&d, CATACAL_E_INVAL, "accept: nothing calibrated");
	if (rc) {
		c->verdict = CATACAL_CHAIN_IMPLAUSIBLE;
		snprintf(c->verdict_msg, sizeof c->verdict_msg, "%s", d.msg);
	} else {
		rc = accept(c, &o, width, height, pat);
		snprintf(d.msg, sizeof d.msg, "%.*s", (int)sizeof d.msg - 1, c->verdict_msg);
	}
	c->accept_rc = rc;
	c->seconds[CATACAL_CHAIN_ACCEPT] = now_s() - t0;
	return at(c, rc ? CATACAL_CHAIN_ACCEPT : CATACAL_CHAIN_DONE, rc, &d, NULL);
}

/* The whole chain after the points: solve, validate, accept. */
static int run(struct catacal_chain *c, int width, int height, const struct catacal_pattern *pat,
	       const struct catacal_chain_options *o, struct catacal_diag *diag)
{
	int rc = catacal_chain_solve(c, o, diag);

	if (rc)
		return rc;
	catacal_chain_validate(c, o);
	rc = catacal_chain_accept(c, o, width, height, pat);
	if (rc)
		catacal__diag_set(diag, rc, "%s", c->verdict_msg);
	return rc;
}

int catacal_calibrate_image(const struct catacal_image *img, const struct catacal_pattern *pat,
			    const struct catacal_chain_options *o, struct catacal_chain **out,
			    struct catacal_diag *diag)
{
	struct catacal_chain *c;
	int rc;

	if (!out)
		return catacal__diag_set(diag, CATACAL_E_INVAL, "calibrate: no place for the result");
	*out = c = catacal_chain_new();
	if (!c)
		return catacal__diag_set(diag, CATACAL_E_NOMEM, "calibrate: out of memory");
	rc = catacal_chain_detect(c, img, pat, o, diag);
	if (rc)
		return rc;
	return run(c, img->width, img->height, pat, o, diag);
}

int catacal_calibrate_points(const struct catacal_point *pts, int n, int width, int height,
			     const struct catacal_pattern *pat,
			     const struct catacal_chain_options *o, struct catacal_chain **out,
			     struct catacal_diag *diag)
{
	struct catacal_chain *c;
	int rc;

	if (!out)
		return catacal__diag_set(diag, CATACAL_E_INVAL, "calibrate: no place for the result");
	*out = c = catacal_chain_new();
	if (!c)
		return catacal__diag_set(diag, CATACAL_E_NOMEM, "calibrate: out of memory");
	rc = catacal_chain_set_points(c, pts, n, pat, o, diag);
	if (rc)
		return rc;
	return run(c, width, height, pat, o, diag);
}
