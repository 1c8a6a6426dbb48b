/*
 * Host side of the detector: a run with a malloc'd workspace and the host clock, a
 * sentence about a result, and the correspondences text file (`catacal_points = 1`).
 */
#include <math.h>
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

	catacal__diag_clear(diag);
	if (!path || n < 0 || (n > 0 && !points) || width < 1 || height < 1 ||
	    width > CATACAL_IMAGE_MAX_DIM || height > CATACAL_IMAGE_MAX_DIM)
		return catacal__diag_set(diag, CATACAL_E_INVAL, "%s: nothing valid to write",
		                        path ? path : "(null)");
	for (k = 0; k < n; k++)
		if (!isfinite(points[k].px[0]) || !isfinite(points[k].px[1]) ||
		    !isfinite(points[k].pw[0]) || !isfinite(points[k].pw[1]) ||
		    !isfinite(points[k].pw[2]))
			return catacal__diag_set(diag, CATACAL_E_NONFINITE,
			                        "%s: point %d is not finite; nothing written", path, k);
	f = open_memstream(&buf, &len);
	if (!f)
		return catacal__diag_set(diag, CATACAL_E_NOMEM, "%s: out of memory", path);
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
		return catacal__diag_set(diag, CATACAL_E_NOMEM, "%s: out of memory", path);
	}
	rc = catacal_file_write_atomic(path, buf, len, diag);
	free(buf);
	return rc;
}

int catacal_points_read(const char *path, int *width, int *height,
                        struct catacal_point **points, int *n, struct catacal_diag *diag)
{
	struct catacal_kv kv;
	struct catacal_point *pts = NULL;
	char *text = NULL;
	int rc, version = 0, w = 0, h = 0, count = -1, got = 0, k;

	catacal__diag_clear(diag);
	if (!points || !n)
		return catacal__diag_set(diag, CATACAL_E_INVAL, "points: no output");
	*points = NULL;
	*n = 0;
	rc = catacal__text_read(path, POINTS_MAX_FILE, &text, diag);
	if (rc)
		return rc;
	catacal__kv_begin(&kv, text, path);
	while ((rc = catacal__kv_next(&kv, diag)) == 1) {
		if (!version && strcmp(kv.key, "catacal_points") != 0) {
			rc = catacal__diag_set(diag, CATACAL_E_VERSION,
			                      "%s:%d: the first key must be 'catacal_points = %d'", path,
			                      kv.lineno, CATACAL_POINTS_FILE_VERSION);
			goto fail;
		}
		if (strcmp(kv.key, "catacal_points") == 0) {
			if (version) {
				rc = catacal__diag_set(diag, CATACAL_E_KEY, "%s:%d: version given twice", path,
				                      kv.lineno);
				goto fail;
			}
			rc = catacal__kv_version(&kv, "points", CATACAL_POINTS_FILE_VERSION, &version,
			                        diag);
			if (rc)
				goto fail;
		} else if (strcmp(kv.key, "image_width") == 0 || strcmp(kv.key, "image_height") == 0) {
			int *dst = kv.key[6] == 'w' ? &w : &h;

			if (*dst) {
				rc = catacal__diag_set(diag, CATACAL_E_KEY, "%s:%d: '%s' given twice", path,
				                      kv.lineno, kv.key);
				goto fail;
			}
			rc = catacal__kv_int(&kv, 1, CATACAL_IMAGE_MAX_DIM, dst, diag);
			if (rc)
				goto fail;
		} else if (strcmp(kv.key, "count") == 0) {
			if (count >= 0) {
				rc = catacal__diag_set(diag, CATACAL_E_KEY, "%s:%d: 'count' given twice", path,
				                      kv.lineno);
				goto fail;
			}
			rc = catacal__kv_int(&kv, 0, CATACAL_PATTERN_MAX_POINTS, &count, diag);
			if (rc)
				goto fail;
			pts = calloc((size_t)(count > 0 ? count : 1), sizeof *pts);
			if (!pts) {
				rc = catacal__diag_set(diag, CATACAL_E_NOMEM, "%s: out of memory", path);
				goto fail;
			}
		} else if (strcmp(kv.key, "point") == 0) {
			struct catacal_point q;
			int used = 0;

			if (count < 0) {
				rc = catacal__diag_set(diag, CATACAL_E_KEY,
				                      "%s:%d: 'count' must come before the points", path,
				                      kv.lineno);
				goto fail;
			}
			if (got >= count) {
				rc = catacal__diag_set(diag, CATACAL_E_RANGE,
				                      "%s:%d: more points than count = %d", path, kv.lineno,
				                      count);
				goto fail;
			}
			if (sscanf(kv.value, "%d %d %lf %lf %lf %lf %lf %n", &q.line, &q.circle,
			           &q.pw[0], &q.pw[1], &q.pw[2], &q.px[0], &q.px[1], &used) != 7 ||
			    kv.value[used] != '\0' || !isfinite(q.pw[0]) || !isfinite(q.pw[1]) ||
			    !isfinite(q.pw[2]) || !isfinite(q.px[0]) || !isfinite(q.px[1]) ||
			    q.line < 0 || q.line >= CATACAL_PATTERN_MAX_VLINES || q.circle < 0 ||
			    q.circle >= CATACAL_PATTERN_MAX_HLINES) {
				rc = catacal__diag_set(diag, CATACAL_E_PARSE,
				                      "%s:%d: expected 'point = line circle X Y Z u v' with "
				                      "finite numbers and indices in range",
				                      path, kv.lineno);
				goto fail;
			}
			pts[got++] = q;
		} else {
			rc = catacal__diag_set(diag, CATACAL_E_KEY, "%s:%d: unknown key '%.40s'", path,
			                      kv.lineno, kv.key);
			goto fail;
		}
	}
	if (rc < 0)
		goto fail;
	if (!version) {
		rc = catacal__diag_set(diag, CATACAL_E_VERSION, "%s: no 'catacal_points = %d' line",
		                      path, CATACAL_POINTS_FILE_VERSION);
		goto fail;
	}
	if (!w || !h || count < 0) {
		rc = catacal__diag_set(diag, CATACAL_E_KEY,
		                      "%s: missing 'image_width', 'image_height' or 'count'", path);
		goto fail;
	}
	if (got != count) {
		rc = catacal__diag_set(diag, CATACAL_E_TRUNCATED, "%s: %d points, count says %d", path,
		                      got, count);
		goto fail;
	}
	/* every point is a pixel of the image the file declares (centres -0.5 .. w - 0.5) */
	for (k = 0; k < got; k++)
		if (!(pts[k].px[0] >= -0.5 && pts[k].px[0] <= w - 0.5 && pts[k].px[1] >= -0.5 &&
		      pts[k].px[1] <= h - 0.5)) {
			rc = catacal__diag_set(diag, CATACAL_E_RANGE,
			                      "%s: point %d (line %d, circle %d) at (%.6g, %.6g) px is "
			                      "outside the declared %dx%d image",
			                      path, k + 1, pts[k].line, pts[k].circle, pts[k].px[0],
			                      pts[k].px[1], w, h);
			goto fail;
		}
	free(text);
	if (width)
		*width = w;
	if (height)
		*height = h;
	*points = pts;
	*n = got;
	return CATACAL_OK;
fail:
	free(text);
	free(pts);
	return rc;
}
