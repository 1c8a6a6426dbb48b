/*
 * The text formats: `*.pattern` and `*.params` through their parsers (memory), points and
 * truth files through their readers (a file: they have no memory entry point). What a
 * reader accepts must pass the checks its writer applies, and a round trip (write it,
 * read that back, write again) must give the same file.
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "catacal/detect.h"
#include "catacal/params.h"
#include "catacal/pattern.h"
#include "catacal/render.h"
#include "fuzz.h"

int fuzz_pattern(const uint8_t *data, size_t size)
{
	struct catacal_pattern p, back;
	struct catacal_diag diag;
	const char *out1 = fuzz_path("1.pattern"), *out2 = fuzz_path("2.pattern");
	char *text = fuzz_text(data, size);
	int rc;

	rc = catacal_pattern_parse(text, "fuzz.pattern", &p, &diag);
	free(text);
	fuzz_check_rc("pattern parse", rc, &diag);
	if (rc != CATACAL_OK)
		return 0;
	if (catacal_pattern_check(&p) != CATACAL_OK)
		fuzz_fail("pattern", "parsed a pattern that fails catacal_pattern_check()");
	if (catacal_pattern_write(out1, &p, &diag) != CATACAL_OK)
		fuzz_fail("pattern", "a parsed pattern cannot be written: %s", diag.msg);
	if (catacal_pattern_read(out1, &back, &diag) != CATACAL_OK)
		fuzz_fail("pattern", "a written pattern does not read back: %s", diag.msg);
	if (catacal_pattern_write(out2, &back, &diag) != CATACAL_OK || !fuzz_same_file(out1, out2))
		fuzz_fail("pattern", "the round trip changes the pattern file");
	return 0;
}

int fuzz_params(const uint8_t *data, size_t size)
{
	struct catacal_params p, back;
	struct catacal_diag diag;
	const char *out1 = fuzz_path("1.params"), *out2 = fuzz_path("2.params");
	char *text = fuzz_text(data, size);
	int rc;

	rc = catacal_params_parse(text, "fuzz.params", &p, &diag);
	free(text);
	fuzz_check_rc("params parse", rc, &diag);
	if (rc != CATACAL_OK)
		return 0;
	rc = catacal_params_check(&p);
	if (rc != CATACAL_OK)
		fuzz_fail("params", "parsed parameters that fail catacal_params_check(): %s",
		          catacal_strerror(rc));
	if (catacal_params_write(out1, &p, &diag) != CATACAL_OK)
		fuzz_fail("params", "parsed parameters cannot be written: %s", diag.msg);
	if (catacal_params_read(out1, &back, &diag) != CATACAL_OK)
		fuzz_fail("params", "written parameters do not read back: %s", diag.msg);
	if (catacal_params_write(out2, &back, &diag) != CATACAL_OK || !fuzz_same_file(out1, out2))
		fuzz_fail("params", "the round trip changes the params file");
	return 0;
}

int fuzz_points(const uint8_t *data, size_t size)
{
	struct catacal_point *pts = NULL, *back = NULL;
	struct catacal_diag diag;
	const char *out1 = fuzz_path("1.points"), *out2 = fuzz_path("2.points");
	int rc, w = 0, h = 0, n = -1, bw, bh, bn, k;

	rc = catacal_points_read(fuzz_file("in.points", data, size), &w, &h, &pts, &n, &diag);
	fuzz_check_rc("points read", rc, &diag);
	if (rc != CATACAL_OK) {
		if (pts || n != 0)
			fuzz_fail("points", "a failed read left %d points behind", n);
		return 0;
	}
	if (w < 1 || h < 1 || w > CATACAL_IMAGE_MAX_DIM || h > CATACAL_IMAGE_MAX_DIM || n < 0 ||
	    n > CATACAL_PATTERN_MAX_POINTS || (n > 0 && !pts))
		fuzz_fail("points", "accepted image %dx%d with %d points", w, h, n);
	for (k = 0; k < n; k++)
		if (!isfinite(pts[k].px[0]) || !isfinite(pts[k].px[1]) || !isfinite(pts[k].pw[0]) ||
		    !isfinite(pts[k].pw[1]) || !isfinite(pts[k].pw[2]) || pts[k].line < 0 ||
		    pts[k].circle < 0)
			fuzz_fail("points", "accepted point %d with a bad index or a non-finite value",
			          k);
		else if (!(pts[k].px[0] >= -0.5 && pts[k].px[0] <= w - 0.5 &&
		           pts[k].px[1] >= -0.5 && pts[k].px[1] <= h - 0.5))
			fuzz_fail("points", "accepted point %d at (%g, %g), outside the %dx%d image", k,
			          pts[k].px[0], pts[k].px[1], w, h);
	if (catacal_points_write(out1, w, h, pts, n, &diag) != CATACAL_OK)
		fuzz_fail("points", "points read cannot be written: %s", diag.msg);
	if (catacal_points_read(out1, &bw, &bh, &back, &bn, &diag) != CATACAL_OK)
		fuzz_fail("points", "written points do not read back: %s", diag.msg);
	if (catacal_points_write(out2, bw, bh, back, bn, &diag) != CATACAL_OK ||
	    !fuzz_same_file(out1, out2))
		fuzz_fail("points", "the round trip changes the points file");
	free(pts);
	free(back);
	return 0;
}

int fuzz_truth(const uint8_t *data, size_t size)
{
	struct catacal_truth t, back;
	struct catacal_diag diag;
	const char *out1 = fuzz_path("1.truth"), *out2 = fuzz_path("2.truth");
	int rc, k, visible = 0;

	rc = catacal_truth_read(fuzz_file("in.truth", data, size), &t, &diag);
	fuzz_check_rc("truth read", rc, &diag);
	if (rc != CATACAL_OK) {
		if (t.points || t.npoints != 0)
			fuzz_fail("truth", "a failed read left %d points behind", t.npoints);
		return 0;
	}
	if (catacal_params_check(&t.params) != CATACAL_OK ||
	    catacal_pattern_check(&t.pattern) != CATACAL_OK)
		fuzz_fail("truth", "accepted a model or a pattern that fails its check");
	if (t.npoints != catacal_pattern_points(&t.pattern) || !t.points)
		fuzz_fail("truth", "%d points for a pattern of %d", t.npoints,
		          catacal_pattern_points(&t.pattern));
	for (k = 0; k < t.npoints; k++)
		visible += t.points[k].visible;
	if (visible != t.nvisible)
		fuzz_fail("truth", "nvisible %d, but %d points are visible", t.nvisible, visible);
	if (catacal_truth_write(out1, &t, &diag) != CATACAL_OK)
		fuzz_fail("truth", "a truth read cannot be written: %s", diag.msg);
	if (catacal_truth_read(out1, &back, &diag) != CATACAL_OK)
		fuzz_fail("truth", "a written truth does not read back: %s", diag.msg);
	if (catacal_truth_write(out2, &back, &diag) != CATACAL_OK || !fuzz_same_file(out1, out2))
		fuzz_fail("truth", "the round trip changes the truth file");
	catacal_truth_free(&t);
	catacal_truth_free(&back);
	return 0;
}
