/*
 * The detector on small images: the input is a PGM/PPM (decoded to GREY8; images over
 * DETECT_MAX_PIXELS are skipped to keep runs fast), the pattern the paper's. Whatever it
 * finds must be consistent: the status it returns, points inside the image, indices on
 * the pattern, every number finite.
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "catacal/detect.h"
#include "catacal/image.h"
#include "catacal/pattern.h"
#include "fuzz.h"

#define DETECT_MAX_PIXELS (160 * 120)

int fuzz_detect(const uint8_t *data, size_t size)
{
	static struct catacal_detect_result r;
	static struct catacal_point pts[CATACAL_PATTERN_MAX_POINTS];
	struct catacal_pattern pattern;
	struct catacal_image img;
	struct catacal_diag diag;
	size_t ws_bytes;
	void *ws;
	int rc, k;

	if (catacal_pnm_decode(data, size, CATACAL_PNM_GREY8, "fuzz.pgm", &img, &diag))
		return 0;
	if ((size_t)img.width * (size_t)img.height > DETECT_MAX_PIXELS) {
		catacal_image_free(&img);
		return 0;
	}
	catacal_pattern_default(&pattern);
	ws_bytes = catacal_detect_workspace_bytes(img.width, img.height);
	ws = ws_bytes ? malloc(ws_bytes) : NULL;
	if (ws_bytes && !ws)
		fuzz_fail("detect", "out of memory for %zu bytes of workspace", ws_bytes);
	rc = catacal_detect_run(&img, &pattern, NULL, ws, ws_bytes, &r, pts,
	                        catacal_pattern_points(&pattern));
	if (rc > 0 || rc != r.status)
		fuzz_fail("detect", "returned %d, result status %d", rc, r.status);
	if (ws_bytes == 0 && rc == CATACAL_OK)
		fuzz_fail("detect", "succeeded on a %dx%d image it has no workspace size for",
		          img.width, img.height);
	if (rc == CATACAL_OK && (r.npoints < 1 || r.npoints > catacal_pattern_points(&pattern)))
		fuzz_fail("detect", "succeeded with %d points", r.npoints);
	if (rc == CATACAL_OK && r.failed_stage != CATACAL_DETECT_STAGE_NONE)
		fuzz_fail("detect", "succeeded with failed_stage %d", r.failed_stage);
	if (rc != CATACAL_OK && !r.detail)
		fuzz_fail("detect", "failed (%s) with no detail", catacal_strerror(rc));
	for (k = 0; rc == CATACAL_OK && k < r.npoints; k++) {
		const struct catacal_point *q = &pts[k];

		if (q->line < 0 || q->line >= pattern.vertical_lines || q->circle < 0 ||
		    q->circle >= pattern.horizontal_lines)
			fuzz_fail("detect", "point %d has indices (%d, %d), not on the pattern", k,
			          q->line, q->circle);
		if (!isfinite(q->pw[0]) || !isfinite(q->pw[1]) || !isfinite(q->pw[2]) ||
		    !(q->px[0] >= -0.5 && q->px[0] <= img.width - 0.5 && q->px[1] >= -0.5 &&
		      q->px[1] <= img.height - 0.5))
			fuzz_fail("detect", "point %d at (%g, %g) is outside the %dx%d image", k,
			          q->px[0], q->px[1], img.width, img.height);
	}
	free(ws);
	catacal_image_free(&img);
	return 0;
}
