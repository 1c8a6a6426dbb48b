/*
 * The `*.corners` file (catacal/corners.h) through its parser: what it accepts passes the
 * check its writer applies, and a round trip (write it, read that back, write again) gives
 * the same file.
 */
#include <stdlib.h>

#include "catacal/corners.h"
#include "fuzz.h"

int fuzz_corners(const uint8_t *data, size_t size)
{
	struct catacal_corner_set s, back;
	struct catacal_diag diag;
	const char *out1 = fuzz_path("1.corners"), *out2 = fuzz_path("2.corners");
	char *text = fuzz_text(data, size);
	int rc;

	rc = catacal_corners_parse(text, "fuzz.corners", &s, &diag);
	free(text);
	fuzz_check_rc("corners parse", rc, &diag);
	if (rc != CATACAL_OK) {
		if (s.views || s.nviews)
			fuzz_fail("corners", "a failed parse left views in its output");
		return 0;
	}
	rc = catacal_corners_check(&s, &diag);
	if (rc != CATACAL_OK)
		fuzz_fail("corners", "parsed corners that fail catacal_corners_check(): %s", diag.msg);
	if (catacal_corners_write(out1, &s, &diag) != CATACAL_OK)
		fuzz_fail("corners", "parsed corners cannot be written: %s", diag.msg);
	if (catacal_corners_read(out1, &back, &diag) != CATACAL_OK)
		fuzz_fail("corners", "written corners do not read back: %s", diag.msg);
	if (catacal_corners_write(out2, &back, &diag) != CATACAL_OK || !fuzz_same_file(out1, out2))
		fuzz_fail("corners", "the round trip changes the corner file");
	catacal_corners_free(&s);
	catacal_corners_free(&back);
	return 0;
}
