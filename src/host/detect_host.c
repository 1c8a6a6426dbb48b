/*
 * Host side of the detector: a run with a malloc'd workspace and the host clock, a
 * sentence about a result, and the correspondences text file (`catacal_points = 1`).
 */
#include <math.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "catacal/detect.h"
#include "catacal/file.h"
#include "host.h"

#define POINTS_MAX_FILE (64u << 20)

/* The host's one monotonic clock (host.h); the detector's and the tools' too. */
double catacal__now_s(void)
{
	struct timespec ts;

	clock_gettime(CLOCK_MONOTONIC, &ts);
	return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

double catacal_detect_host_clock(void *user)
{
	(void)user;
	return catacal__now_s();
}

int catacal_detect_image(const struct catacal_image *img, const struct catacal_pattern *pattern,
                         const struct catacal_detect_params *params,
                         struct catacal_detect_result *result, struct catacal_point *points,
                         int max_points)
{
	struct catacal_detect_params p;
	size_t bytes;
	void *ws;
	int rc;

	if (!img || !result)
		return CATACAL_E_INVAL;
	if (params) {
		p = *params;
	} else {
		catacal_detect_params_default(&p);
		p.clock = catacal_detect_host_clock;
	}
	bytes = catacal_detect_workspace_bytes(img->width, img->height);
	if (bytes == 0) {
		catacal_detect_result_init(result, img, pattern);
		result->status = CATACAL_E_IMAGE_SIZE;
		result->failed_stage = CATACAL_DETECT_STAGE_CLASSIFY;
		result->detail = "image too small or too large for the detector";
		return CATACAL_E_IMAGE_SIZE;
	}
	ws = malloc(bytes);
	if (!ws) {
		catacal_detect_result_init(result, img, pattern);
		result->status = CATACAL_E_NOMEM;
		result->failed_stage = CATACAL_DETECT_STAGE_CLASSIFY;
		result->detail = "no memory for the workspace";
		return CATACAL_E_NOMEM;
	}
	rc = catacal_detect_run(img, pattern, &p, ws, bytes, result, points, max_points);
	free(ws);
	return rc;
}

const char *catacal_detect_describe(const struct catacal_detect_result *r, char *buf,
                                    size_t size)
{
	if (!buf || size == 0)
		return buf;
	if (!r) {
		snprintf(buf, size, "no result");
		return buf;
	}
	if (r->status == CATACAL_OK) {
		snprintf(buf, size,
		         "detected %d points: %d of %d lines, circles 0..%d of %d (%d hidden or "
		         "unmatched), centre (%.3f, %.3f) px",
		         r->npoints, r->nlines, r->lines_expected, r->circles_matched - 1,
		         r->circles_expected, r->circles_expected - r->circles_matched, r->centre[0],
		         r->centre[1]);
		return buf;
	}
	if (r->found >= 0 || r->expected >= 0)
		snprintf(buf, size, "stage %s: %s: %s (found %d, expected %d)",
		         catacal_detect_stage_name(r->failed_stage), catacal_strerror(r->status),
		         r->detail ? r->detail : "", r->found, r->expected);
	else
		snprintf(buf, size, "stage %s: %s: %s", catacal_detect_stage_name(r->failed_stage),
		         catacal_strerror(r->status), r->detail ? r->detail : "");
	return buf;
}

/* ---- points files ------------------------------------------------------------------- */

int catacal_points_write(const char *path, int width, int height,
                         const struct catacal_point *points, int n, struct catacal_diag *diag)
{
	char *buf = NULL;
	size_t len = 0;
	FILE *f;
	int k, rc;

	catacal_diag_clear(diag);
	if (!path || n < 0 || (n > 0 && !points) || width < 1 || height < 1 ||
	    width > CATACAL_IMAGE_MAX_DIM || height > CATACAL_IMAGE_MAX_DIM)
		return catacal_diag_set(diag, CATACAL_E_INVAL, "%s: nothing valid to write",
		                        path ? path : "(null)");
	for (k = 0; k < n; k++)
		if (!isfinite(points[k].px[0]) || !isfinite(points[k].px[1]) ||
		    !isfinite(points[k].pw[0]) || !isfinite(points[k].pw[1]) ||
		    !isfinite(points[k].pw[2]))
			return catacal_diag_set(diag, CATACAL_E_NONFINITE,
			                        "%s: point %d is not finite; nothing written", path, k);
	f = open_memstream(&buf, &len);
	if (!f)
		return catacal_diag_set(diag, CATACAL_E_NOMEM, "%s: out of memory", path);
	fprintf(f, "# catacal correspondences: pattern intersections and their pixels\n");
	fprintf(f, "catacal_points = %d\n", CATACAL_POINTS_FILE_VERSION);
	fprintf(f, "image_width = %d\nimage_height = %d\ncount = %d\n", width, height, n);
	fprintf(f, "# point = line circle X_w Y_w Z_w (mm) u v (px)\n");
	for (k = 0; k < n; k++)
		fprintf(f, "point = %d %d %.17g %.17g %.17g %.17g %.17g\n", points[k].line,
		        points[k].circle, points[k].pw[0], points[k].pw[1], points[k].pw[2],
		        points[k].px[0], points[k].px[1]);
	if (fclose(f) != 0 || !buf) {
		free(buf);
		return catacal_diag_set(diag, CATACAL_E_NOMEM, "%s: out of memory", path);
	}
	rc = catacal_file_write_atomic(path, buf, len, diag);
	free(buf);
	return rc;
}

/* What a points file says, filled key by key. */
struct points_text {
	int width, height, count, got;
	struct catacal_point *pts; /* count of them (at least one), after the count line */
};

/* count = N: 0 .. CATACAL_PATTERN_MAX_POINTS, the points' array */
static int parse_count(const struct catacal_kv *kv, const struct catacal_kv_key *key,
                       void *target, void *user, struct catacal_diag *diag)
{
	struct points_text *t = target;
	int rc = catacal_kv_int(kv, 0, CATACAL_PATTERN_MAX_POINTS, &t->count, diag);

	(void)key;
	(void)user;
	if (rc)
		return rc;
	t->pts = calloc((size_t)(t->count > 0 ? t->count : 1), sizeof *t->pts);
	if (!t->pts)
		return catacal_diag_set(diag, CATACAL_E_NOMEM, "%s: out of memory", kv->name);
	return CATACAL_OK;
}

/* point = line circle X_w Y_w Z_w u v, after the count line, at most count of them */
static int parse_point(const struct catacal_kv *kv, const struct catacal_kv_key *key,
                       void *target, void *user, struct catacal_diag *diag)
{
	struct points_text *t = target;
	struct catacal_point q;
	int used = 0;

	(void)key;
	(void)user;
	if (!t->pts)
		return catacal_diag_set(diag, CATACAL_E_KEY, "%s:%d: 'count' must come before the points",
		                        kv->name, kv->lineno);
	if (t->got >= t->count)
		return catacal_diag_set(diag, CATACAL_E_RANGE, "%s:%d: more points than count = %d",
		                        kv->name, kv->lineno, t->count);
	if (sscanf(kv->value, "%d %d %lf %lf %lf %lf %lf %n", &q.line, &q.circle, &q.pw[0], &q.pw[1],
	           &q.pw[2], &q.px[0], &q.px[1], &used) != 7 ||
	    kv->value[used] != '\0' || !isfinite(q.pw[0]) || !isfinite(q.pw[1]) ||
	    !isfinite(q.pw[2]) || !isfinite(q.px[0]) || !isfinite(q.px[1]) || q.line < 0 ||
	    q.line >= CATACAL_PATTERN_MAX_VLINES || q.circle < 0 ||
	    q.circle >= CATACAL_PATTERN_MAX_HLINES)
		return catacal_diag_set(diag, CATACAL_E_PARSE,
		                        "%s:%d: expected 'point = line circle X Y Z u v' with finite "
		                        "numbers and indices in range",
		                        kv->name, kv->lineno);
	t->pts[t->got++] = q;
	return CATACAL_OK;
}

enum { P_VERSION, P_WIDTH, P_HEIGHT, P_COUNT, P_POINT, P_N };

#define OFF(f) offsetof(struct points_text, f)

static const struct catacal_kv_key points_keys[P_N] = {
	[P_VERSION] = {.name = "catacal_points", .type = CATACAL_KV_VERSION},
	[P_WIDTH] = {.name = "image_width", .type = CATACAL_KV_INT, .offset = OFF(width), .lo = 1,
	             .hi = CATACAL_IMAGE_MAX_DIM, .flags = CATACAL_KV_REQUIRED},
	[P_HEIGHT] = {.name = "image_height", .type = CATACAL_KV_INT, .offset = OFF(height),
	              .lo = 1, .hi = CATACAL_IMAGE_MAX_DIM, .flags = CATACAL_KV_REQUIRED},
	[P_COUNT] = {.name = "count", .parse = parse_count, .flags = CATACAL_KV_REQUIRED},
	[P_POINT] = {.name = "point", .parse = parse_point, .flags = CATACAL_KV_REPEAT},
};

#undef OFF

static const struct catacal_kv_table points_table = {
	.format = "points",
	.version = CATACAL_POINTS_FILE_VERSION,
	.keys = points_keys,
	.nkeys = P_N,
};

/* What single lines cannot tell: all the points are there, each a pixel of the image the
 * file declares (centres -0.5 .. w - 0.5). */
static int check_points(const struct points_text *t, const char *path, struct catacal_diag *diag)
{
	int k;

	if (t->got != t->count)
		return catacal_diag_set(diag, CATACAL_E_TRUNCATED, "%s: %d points, count says %d",
		                        path, t->got, t->count);
	for (k = 0; k < t->got; k++) {
		const struct catacal_point *q = &t->pts[k];

		if (!(q->px[0] >= -0.5 && q->px[0] <= t->width - 0.5 && q->px[1] >= -0.5 &&
		      q->px[1] <= t->height - 0.5))
			return catacal_diag_set(diag, CATACAL_E_RANGE,
			                        "%s: point %d (line %d, circle %d) at (%.6g, %.6g) px is "
			                        "outside the declared %dx%d image",
			                        path, k + 1, q->line, q->circle, q->px[0], q->px[1],
			                        t->width, t->height);
	}
	return CATACAL_OK;
}

int catacal_points_read(const char *path, int *width, int *height,
                        struct catacal_point **points, int *n, struct catacal_diag *diag)
{
	struct points_text t;
	int lines[P_N];
	char *text = NULL;
	int rc;

	catacal_diag_clear(diag);
	if (!points || !n)
		return catacal_diag_set(diag, CATACAL_E_INVAL, "points: no output");
	*points = NULL;
	*n = 0;
	rc = catacal_text_read(path, POINTS_MAX_FILE, &text, diag);
	if (rc)
		return rc;
	memset(&t, 0, sizeof t);
	rc = catacal_kv_read_table(text, path, &points_table, &t, NULL, lines, NULL, diag);
	free(text);
	if (rc == CATACAL_OK)
		rc = check_points(&t, path, diag);
	if (rc) {
		free(t.pts);
		return rc;
	}
	if (width)
		*width = t.width;
	if (height)
		*height = t.height;
	*points = t.pts;
	*n = t.got;
	return CATACAL_OK;
}
