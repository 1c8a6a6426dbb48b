/*
 * The detector's pipeline (the paper's section 4, DESIGN.md 4): parameters, the result,
 * the context every stage runs on (validated once, in ctx_open), the table of stages and
 * catacal_detect_run. The stages themselves live in disc.c, lines.c, circles.c and
 * match.c; the public catacal_detect_<stage>() functions here are adapters that open a
 * context and run one stage.
 */
#include <string.h>

#include "internal.h"

/* ---- parameters, result ------------------------------------------------------------- */

void catacal_detect_params_default(struct catacal_detect_params *p)
{
	p->angular_cells = 1024;
	p->radial_step = 0.004;
	p->angular_trend = 0.5;
	p->radial_trend = 0.3;
	p->mode_min_height = 0.25;
	p->centre_search = 0.6;
	p->disc_min_radius_px = 6.0;
	p->talwar_cutoff = 3.0;
	p->sector = 0.8;
	p->min_contrast = 0.12;
	p->min_lines = 3;
	p->min_circles = 3;
	p->border_px = 2.0;
	p->aspect = 1.0;
	p->correct_band = 1;
	p->clock = NULL;
	p->clock_user = NULL;
	p->debug = NULL;
	p->debug_user = NULL;
}

static int in(double v, double lo, double hi)
{
	return cc_isfinite(v) && v >= lo && v <= hi;
}

int catacal_detect_params_check(const struct catacal_detect_params *p)
{
	if (!p)
		return CATACAL_E_INVAL;
	if (p->angular_cells < 64 || p->angular_cells > CATACAL_DETECT_MAX_ANGULAR_CELLS ||
	    !in(p->radial_step, 0.0005, 0.05) || !in(p->angular_trend, 0.1, 0.9) ||
	    !in(p->radial_trend, 0.05, 1.0) || !in(p->mode_min_height, 0.01, 1.0) ||
	    !in(p->centre_search, 0.05, 1.5) || !in(p->disc_min_radius_px, 2.0, 1e6) ||
	    !in(p->talwar_cutoff, 1.5, 10.0) || !in(p->sector, 0.1, 1.0) ||
	    !in(p->min_contrast, 0.01, 1.0) || p->min_lines < 3 ||
	    p->min_lines > CATACAL_DETECT_MAX_LINES || p->min_circles < 1 ||
	    p->min_circles > CATACAL_DETECT_MAX_CIRCLES || !in(p->border_px, 0.0, 1e6) ||
	    !in(p->aspect, 0.5, 2.0) || (p->correct_band != 0 && p->correct_band != 1))
		return CATACAL_E_INVAL;
	return CATACAL_OK;
}

const char *catacal_detect_stage_name(int stage)
{
	switch (stage) {
	case CATACAL_DETECT_STAGE_CLASSIFY: return "classify";
	case CATACAL_DETECT_STAGE_DISC: return "disc";
	case CATACAL_DETECT_STAGE_ANGULAR: return "angular";
	case CATACAL_DETECT_STAGE_LINES: return "lines";
	case CATACAL_DETECT_STAGE_CENTRE: return "centre";
	case CATACAL_DETECT_STAGE_RADIAL: return "radial";
	case CATACAL_DETECT_STAGE_ELLIPSES: return "ellipses";
	case CATACAL_DETECT_STAGE_INTERSECT: return "intersect";
	case CATACAL_DETECT_STAGE_MATCH: return "match";
	case CATACAL_DETECT_STAGE_NONE: return "none";
	default: return "unknown";
	}
}

void catacal_detect_result_init(struct catacal_detect_result *r, const struct catacal_image *img,
                                const struct catacal_pattern *pattern)
{
	int k;

	if (!r)
		return;
	memset(r, 0, sizeof *r);
	r->status = CATACAL_OK;
	r->failed_stage = CATACAL_DETECT_STAGE_NONE;
	r->detail = "";
	r->found = -1;
	r->expected = -1;
	if (img) {
		r->width = img->width;
		r->height = img->height;
	}
	if (pattern) {
		r->lines_expected = pattern->vertical_lines;
		r->circles_expected = pattern->horizontal_lines;
	}
	for (k = 0; k < CATACAL_DETECT_MAX_LINES; k++)
		r->lines[k].index = -1;
	for (k = 0; k < CATACAL_DETECT_MAX_CIRCLES; k++)
		r->circles[k].index = -1;
}

/*
 * Check the arguments once and lay the workspace out: every stage may then trust c. A
 * failure is recorded as a failure of @p stage.
 */
static int ctx_open(struct detect_ctx *c, const struct catacal_image *img,
                    const struct catacal_pattern *pat, const struct catacal_detect_params *p,
                    void *ws, size_t bytes, struct catacal_detect_result *r,
                    struct catacal_point *points, int max_points, int stage)
{
	int rc;

	if (!img || !pat || !p || !r)
		return CATACAL_E_INVAL;
	rc = catacal_image_check(img);
	if (rc)
		return fail(r, stage, rc, "invalid image view", -1, -1);
	if (img->format != CATACAL_PIXFMT_GREY8)
		return fail(r, stage, CATACAL_E_IMAGE_FORMAT, "the detector needs a GREY8 image", -1,
		            -1);
	rc = catacal_pattern_check(pat);
	if (rc)
		return fail(r, stage, rc, "invalid pattern", -1, -1);
	rc = catacal_detect_params_check(p);
	if (rc)
		return fail(r, stage, rc, "invalid detection parameters", -1, -1);
	rc = catacal__detect_ws_get(img, ws, bytes, &c->w);
	if (rc)
		return fail(r, stage, rc, "workspace smaller than catacal_detect_workspace_bytes()",
		            (int)(bytes > 0x7fffffff ? 0x7fffffff : bytes),
		            (int)catacal_detect_workspace_bytes(img->width, img->height));
	r->width = img->width;
	r->height = img->height;
	c->img = img;
	c->pat = pat;
	c->p = p;
	c->r = r;
	c->points = points;
	c->max_points = max_points;
	return CATACAL_OK;
}

void catacal__detect_debug_acc(const struct detect_ctx *c, int stage, int cells, double origin,
                               double step, const double *value, const float *trend,
                               const float *resid)
{
	struct catacal_detect_debug d = {0};

	if (!c->p->debug)
		return;
	d.stage = stage;
	d.result = c->r;
	d.image = c->img;
	d.cells = cells;
	d.origin = origin;
	d.step = step;
	d.value = value;
	d.trend = trend;
	d.residual = resid;
	d.item = -1;
	c->p->debug(c->p->debug_user, &d);
}

void catacal__detect_debug_fit(const struct detect_ctx *c, int stage, int item, int n,
                               const float *xy, const uint8_t *keep)
{
	struct catacal_detect_debug d = {0};

	if (!c->p->debug)
		return;
	d.stage = stage;
	d.result = c->r;
	d.image = c->img;
	d.cells = 0;
	d.item = item;
	d.nsamples = n;
	d.sample_uv = xy;
	d.inlier = keep;
	c->p->debug(c->p->debug_user, &d);
}

/* ---- the pipeline ------------------------------------------------------------------- */

struct stage {
	int (*run)(struct detect_ctx *c);
	int reports_itself; /* the stage calls the debug hook with its accumulator or fits */
};

/* MATCH, then the heading mark (heading.c) on the labelled lines and points, then every
 * point refined on its own pixels (refine.c). */
static int match_and_heading(struct detect_ctx *c)
{
	int rc = catacal__detect_match(c);

	if (!rc)
		rc = catacal__detect_heading(c);
	if (!rc) {
		/* the fit samples are free after the fits: they keep the refinement's fits */
		rc = catacal__detect_refine_points(c->img, c->pat, c->p, c->r, c->points,
		                                   c->r->npoints, NULL, NULL, c->w.sxy,
		                                   2 * (size_t)c->w.scap * sizeof *c->w.sxy);
		if (rc < 0)
			return fail(c->r, CATACAL_DETECT_STAGE_MATCH, rc,
			            "a matched point's line and circle do not cross", -1, -1);
		rc = CATACAL_OK;
	}
	return rc;
}

/*
 * Run stage s of the pipeline. The table is in block scope: at file scope a table of
 * function pointers compiled -fPIC lands in .data.rel.ro, which the freestanding check
 * (no writable data in the core) counts as data.
 */
static int stage_run(struct detect_ctx *c, int s, int *reports_itself)
{
	const struct stage pipeline[CATACAL_DETECT_NSTAGES] = {
		[CATACAL_DETECT_STAGE_CLASSIFY] = {catacal__detect_classify, 0},
		[CATACAL_DETECT_STAGE_DISC] = {catacal__detect_disc, 0},
		[CATACAL_DETECT_STAGE_ANGULAR] = {catacal__detect_angular, 1},
		[CATACAL_DETECT_STAGE_LINES] = {catacal__detect_lines, 1},
		[CATACAL_DETECT_STAGE_CENTRE] = {catacal__detect_centre, 0},
		[CATACAL_DETECT_STAGE_RADIAL] = {catacal__detect_radial, 1},
		[CATACAL_DETECT_STAGE_ELLIPSES] = {catacal__detect_ellipses, 1},
		[CATACAL_DETECT_STAGE_INTERSECT] = {catacal__detect_intersect, 0},
		[CATACAL_DETECT_STAGE_MATCH] = {match_and_heading, 0},
	};

	*reports_itself = pipeline[s].reports_itself;
	return pipeline[s].run(c);
}

/* One stage alone, on a result filled by the stages before it. */
static int run_one(int stage, const struct catacal_image *img, const struct catacal_pattern *pat,
                   const struct catacal_detect_params *p, void *ws, size_t bytes,
                   struct catacal_detect_result *r, struct catacal_point *points,
                   int max_points)
{
	struct detect_ctx c;
	int rc = ctx_open(&c, img, pat, p, ws, bytes, r, points, max_points, stage), reports;

	return rc ? rc : stage_run(&c, stage, &reports);
}

int catacal_detect_classify(const struct catacal_image *img, const struct catacal_pattern *pat,
                            const struct catacal_detect_params *p, void *ws, size_t bytes,
                            struct catacal_detect_result *r)
{
	return run_one(CATACAL_DETECT_STAGE_CLASSIFY, img, pat, p, ws, bytes, r, NULL, 0);
}

int catacal_detect_disc(const struct catacal_image *img, const struct catacal_pattern *pat,
                        const struct catacal_detect_params *p, void *ws, size_t bytes,
                        struct catacal_detect_result *r)
{
	return run_one(CATACAL_DETECT_STAGE_DISC, img, pat, p, ws, bytes, r, NULL, 0);
}

int catacal_detect_angular(const struct catacal_image *img, const struct catacal_pattern *pat,
                           const struct catacal_detect_params *p, void *ws, size_t bytes,
                           struct catacal_detect_result *r)
{
	return run_one(CATACAL_DETECT_STAGE_ANGULAR, img, pat, p, ws, bytes, r, NULL, 0);
}

int catacal_detect_lines(const struct catacal_image *img, const struct catacal_pattern *pat,
                         const struct catacal_detect_params *p, void *ws, size_t bytes,
                         struct catacal_detect_result *r)
{
	return run_one(CATACAL_DETECT_STAGE_LINES, img, pat, p, ws, bytes, r, NULL, 0);
}

int catacal_detect_centre(const struct catacal_image *img, const struct catacal_pattern *pat,
                          const struct catacal_detect_params *p, void *ws, size_t bytes,
                          struct catacal_detect_result *r)
{
	return run_one(CATACAL_DETECT_STAGE_CENTRE, img, pat, p, ws, bytes, r, NULL, 0);
}

int catacal_detect_radial(const struct catacal_image *img, const struct catacal_pattern *pat,
                          const struct catacal_detect_params *p, void *ws, size_t bytes,
                          struct catacal_detect_result *r)
{
	return run_one(CATACAL_DETECT_STAGE_RADIAL, img, pat, p, ws, bytes, r, NULL, 0);
}

int catacal_detect_ellipses(const struct catacal_image *img, const struct catacal_pattern *pat,
                            const struct catacal_detect_params *p, void *ws, size_t bytes,
                            struct catacal_detect_result *r)
{
	return run_one(CATACAL_DETECT_STAGE_ELLIPSES, img, pat, p, ws, bytes, r, NULL, 0);
}

int catacal_detect_intersect(const struct catacal_image *img, const struct catacal_pattern *pat,
                             const struct catacal_detect_params *p, void *ws, size_t bytes,
                             struct catacal_detect_result *r, struct catacal_point *points,
                             int max_points)
{
	return run_one(CATACAL_DETECT_STAGE_INTERSECT, img, pat, p, ws, bytes, r, points,
	               max_points);
}

int catacal_detect_match(const struct catacal_image *img, const struct catacal_pattern *pat,
                         const struct catacal_detect_params *p, void *ws, size_t bytes,
                         struct catacal_detect_result *r, struct catacal_point *points,
                         int max_points)
{
	return run_one(CATACAL_DETECT_STAGE_MATCH, img, pat, p, ws, bytes, r, points, max_points);
}

static double lap(const struct catacal_detect_params *p, double *t)
{
	double t1 = p->clock ? p->clock(p->clock_user) : 0.0, dt = t1 - *t;

	*t = t1;
	return dt;
}

int catacal_detect_run(const struct catacal_image *img, const struct catacal_pattern *pattern,
                       const struct catacal_detect_params *params, void *ws, size_t ws_bytes,
                       struct catacal_detect_result *result, struct catacal_point *points,
                       int max_points)
{
	struct catacal_detect_params defaults;
	const struct catacal_detect_params *p = params;
	struct detect_ctx c;
	int rc, s, reports;
	double t;

	if (!result)
		return CATACAL_E_INVAL;
	catacal_detect_result_init(result, img, pattern);
	if (!img || !pattern) {
		result->status = CATACAL_E_INVAL;
		result->failed_stage = CATACAL_DETECT_STAGE_CLASSIFY;
		result->detail = "NULL image or pattern";
		return CATACAL_E_INVAL;
	}
	if (!p) {
		catacal_detect_params_default(&defaults);
		p = &defaults;
	}
	t = p->clock ? p->clock(p->clock_user) : 0.0;
	rc = ctx_open(&c, img, pattern, p, ws, ws_bytes, result, points, max_points,
	              CATACAL_DETECT_STAGE_CLASSIFY);
	for (s = 0; s < CATACAL_DETECT_NSTAGES && rc == CATACAL_OK; s++) {
		rc = stage_run(&c, s, &reports);
		result->seconds[s] = lap(p, &t);
		if (rc == CATACAL_OK && !reports)
			catacal__detect_debug_acc(&c, s, 0, 0.0, 0.0, NULL, NULL, NULL);
	}
	/* ctx_open and every stage record their failure (status, stage, detail) */
	if (rc != CATACAL_OK)
		result->npoints = 0;
	return rc;
}
