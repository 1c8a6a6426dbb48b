/*
 * A table file in one call: check the source and the view, build, write atomically
 * (catacal/lut.h: catacal_lut_make_file()); a table of the quasi-central model in malloc'd
 * memory (catacal/quasi.h: catacal_lut_make_quasi()).
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "catacal/lut.h"
#include "catacal/quasi.h"
#include "host.h"

int catacal_lut_make_file(const char *path, const struct catacal_model *m,
			  const struct catacal_lut_source *src, const struct catacal_view *view,
			  struct catacal_lut *out, struct catacal_diag *diag)
{
	struct catacal_lut lut;
	int rc;

	memset(&lut, 0, sizeof lut);
	if (out)
		memset(out, 0, sizeof *out);
	if (!path || !m || !src || !view)
		return catacal_diag_set(diag, CATACAL_E_INVAL, "table: no %s",
					!path ? "file name" : !m ? "model" : !src ? "source" : "view");
	if ((rc = catacal_model_check(m)))
		return catacal_diag_set(diag, rc, "%s: the model: %s", path, catacal_strerror(rc));
	if ((rc = catacal_lut_source_check(src)))
		return catacal_diag_set(diag, rc,
					"%s: source %dx%d, rim %g px, disc %g px: sides must be 2 .. %d "
					"and the rim beyond the disc",
					path, src->width, src->height, src->rim_radius_px,
					src->disc_radius_px, CATACAL_LUT_MAX_SRC_DIM);
	if ((rc = catacal_view_check(view)))
		return catacal_diag_set(diag, rc, "%s: %s view: an option is out of range (%s)", path,
					catacal_view_kind_name(view->kind),
					catacal_view_option_ranges());
	rc = catacal_lut_make(m, src, view, &lut);
	if (rc)
		return catacal_diag_set(diag, rc, "%s: building the table: %s", path,
					catacal_strerror(rc));
	rc = catacal_lut_write(path, &lut, diag);
	if (rc || !out)
		catacal_lut_free(&lut);
	else
		*out = lut;
	return rc;
}

int catacal_lut_make_quasi(const struct catacal_quasi *q, const struct catacal_lut_source *src,
                           const struct catacal_view *view, struct catacal_lut *lut)
{
	uint32_t *entries;
	size_t n;
	int w, h, rc;

	if (!lut)
		return CATACAL_E_INVAL;
	memset(lut, 0, sizeof *lut);
	if (!q || !src || !view)
		return CATACAL_E_INVAL;
	if ((rc = catacal_quasi_check(q)))
		return rc;
	if (catacal_quasi_is_aligned(q))
		return catacal_lut_make(&q->m, src, view, lut);
	if ((rc = catacal_view_size(view, &w, &h)))
		return rc;
	n = (size_t)w * (size_t)h;
	entries = malloc(n * sizeof *entries);
	if (!entries)
		return CATACAL_E_NOMEM;
	rc = catacal_quasi_lut_build(q, src, view, entries, n * sizeof *entries, lut);
	if (rc) {
		free(entries);
		memset(lut, 0, sizeof *lut);
	}
	return rc;
}
