/**
 * @file catacal/print.h
 * @brief The printable pattern (host): a struct catacal_pattern drawn at exact physical
 *        scale as SVG, PostScript or PDF, ready to cut out and wrap around the glass.
 *
 * Thread safety: reentrant (no global state).
 *
 * What is on the sheet (all lengths in mm; page coordinates have their origin at the
 * sheet's top-left corner, x to the right, y down):
 *
 * - **The strip**, pi * diameter_mm wide and band_h_mm = (horizontal_lines - 1) *
 *   spacing_mm + 2 * margin_mm high, its top-left corner at (strip_x_mm, strip_y_mm) of
 *   struct catacal_print_layout. Corner marks outside it show where to cut.
 * - **Vertical line j** (0 .. vertical_lines - 1), line_width_mm wide, across the whole
 *   band, centred at x = strip_x_mm + (j + 1/2) * cell_mm with cell_mm = pi * diameter_mm /
 *   vertical_lines. The strip starts and ends half a cell from a line, so the seam falls in
 *   the middle of a white cell and no line is cut; wrapped around the glass, line
 *   vertical_lines - 1 and line 0 are exactly one cell apart across the seam. Left to right
 *   is increasing azimuth (line j at azimuth j * 2 pi / vertical_lines in R_w) when the
 *   strip is wrapped printed side out, top up.
 * - **Horizontal line i** (0 = top, Z_w = top_z_mm - i * spacing_mm), line_width_mm wide,
 *   across the strip, centred at y = strip_y_mm + margin_mm + i * spacing_mm.
 * - **The glue tab**, tab_mm wide, right of the strip (x from strip_x_mm + strip_w_mm):
 *   a thin seam line at its left edge (where the strip's left edge goes when glued) and
 *   the horizontal lines continued as thin alignment marks. It ends up under the strip.
 * - **A 50 mm scale bar** (1 mm thick, ticks every 10 mm) below the strip, from
 *   (scale_x_mm, scale_y_mm) to (scale_x_mm + 50, scale_y_mm + 1), and a caption with the
 *   pattern's parameters and the instruction "Print at 100 %, check the scale bar".
 *
 * Units of the output files: SVG in mm (width and height in mm, viewBox in mm, so one user
 * unit is 1 mm); PostScript and PDF in points, 72 / 25.4 per mm, origin at the sheet's
 * bottom-left corner (y_pt = (page_h_mm - y_mm) * 72 / 25.4). Coordinates are written
 * with 7 decimals in SVG (rounding below 1e-7 mm) and 6 in PostScript and PDF (below
 * 2e-7 mm). Lines are filled rectangles in PostScript and PDF (no stroke adjustment can
 * move them) and `<line>` elements with butt caps in SVG.
 *
 * Sheet: A4, US Letter or A3, portrait when the drawing (strip, tab, corner marks, scale
 * bar, caption) fits inside the sheet less page_margin_mm on every side, else landscape;
 * if it fits neither, CATACAL_E_PRINT_PAGE (use a larger sheet or FIT). FIT makes a custom
 * sheet of exactly the drawing plus the margins (for a plotter or a print shop), up to
 * CATACAL_PRINT_MAX_PAGE_MM, the PDF viewers' limit of 200 inches. The drawing is centred
 * on the sheet. The paper's 55 mm pattern (172.8 mm strip + 10 mm tab) takes A4
 * landscape; patterns too large for A3 need FIT (the strip is never split across sheets:
 * a second seam would be a second place where the spacing depends on scissors and glue).
 * Landscape sheets are written as landscape pages (PostScript /PageSize, PDF /MediaBox),
 * which print dialogs rotate onto the paper, still at 100 %. The output is deterministic:
 * the same inputs give the same bytes (no dates in the files).
 *
 * Only the cut at the strip's left edge and the gluing decide the width of the one cell
 * across the seam; every other spacing is as exact as the printer.
 */
#ifndef CATACAL_PRINT_H
#define CATACAL_PRINT_H

#include "common.h"
#include "pattern.h"

#ifdef __cplusplus
extern "C" {
#endif

/** Largest sheet side, mm (14400 pt: the PDF implementation limit of 200 inches). */
#define CATACAL_PRINT_MAX_PAGE_MM 5080.0

/** Length of the scale bar, mm. */
#define CATACAL_PRINT_SCALE_MM 50.0

/** Sheet sizes. */
enum catacal_print_page {
	CATACAL_PRINT_PAGE_A4 = 0, /**< 210 x 297 mm */
	CATACAL_PRINT_PAGE_LETTER, /**< US Letter, 8.5 x 11 in = 215.9 x 279.4 mm */
	CATACAL_PRINT_PAGE_A3,     /**< 297 x 420 mm */
	CATACAL_PRINT_PAGE_FIT     /**< the drawing's own size plus the page margins */
};

/** Sheet orientation (ignored with CATACAL_PRINT_PAGE_FIT). */
enum catacal_print_orientation {
	CATACAL_PRINT_AUTO = 0,   /**< portrait if the drawing fits, else landscape */
	CATACAL_PRINT_PORTRAIT,   /**< portrait only */
	CATACAL_PRINT_LANDSCAPE   /**< landscape only */
};

/** Output formats. */
enum catacal_print_format {
	CATACAL_PRINT_SVG = 0, /**< SVG 1.1, mm units */
	CATACAL_PRINT_PS,      /**< PostScript level 2 (DSC 3.0), one page */
	CATACAL_PRINT_PDF      /**< PDF 1.4, one page, uncompressed vector content */
};

/** How to lay the pattern out on paper. */
struct catacal_print_options {
	int page;              /**< enum catacal_print_page; default CATACAL_PRINT_PAGE_A4 */
	int orientation;       /**< enum catacal_print_orientation; default CATACAL_PRINT_AUTO */
	double tab_mm;         /**< glue tab width beyond the seam, 3 .. 50 mm; default 10 */
	double page_margin_mm; /**< blank border on every side of the sheet, which most printers
	                            cannot print on, 0 .. 50 mm; default 10 */
};

/** Where everything is on the sheet (mm, origin at the top-left corner, y down). */
struct catacal_print_layout {
	double page_w_mm;   /**< sheet width as written (landscape: the long side) */
	double page_h_mm;   /**< sheet height as written */
	int landscape;      /**< 1 if a standard sheet is used in landscape */
	double strip_x_mm;  /**< the strip's left edge (the cut, half a cell before line 0) */
	double strip_y_mm;  /**< the strip's top edge (margin_mm above horizontal line 0) */
	double strip_w_mm;  /**< pi * diameter_mm */
	double band_h_mm;   /**< (horizontal_lines - 1) * spacing_mm + 2 * margin_mm */
	double cell_mm;     /**< vertical line spacing, pi * diameter_mm / vertical_lines */
	double tab_mm;      /**< glue tab width (from the options) */
	double scale_x_mm;  /**< left end of the scale bar */
	double scale_y_mm;  /**< top edge of the scale bar (1 mm thick) */
	double drawing_w_mm; /**< width of everything drawn (before the page margins) */
	double drawing_h_mm; /**< height of everything drawn */
};

/** Fill @p o with the defaults listed in the struct. */
CATACAL_API void catacal_print_options_default(struct catacal_print_options *o);

/**
 * Validate options against the ranges listed in the struct.
 * @return CATACAL_OK, CATACAL_E_INVAL (NULL) or CATACAL_E_PRINT (message names the field).
 */
CATACAL_API int catacal_print_options_check(const struct catacal_print_options *o,
                                            struct catacal_diag *diag);

/**
 * Lay the pattern out: choose the sheet and place the drawing (see the file comment).
 * @return CATACAL_OK, CATACAL_E_INVAL, CATACAL_E_PATTERN, CATACAL_E_PRINT or
 *         CATACAL_E_PRINT_PAGE (the drawing does not fit the sheet in the orientations
 *         allowed, or a FIT sheet would exceed CATACAL_PRINT_MAX_PAGE_MM; the message
 *         gives the size needed).
 */
CATACAL_API int catacal_print_layout(const struct catacal_pattern *p,
                                     const struct catacal_print_options *o,
                                     struct catacal_print_layout *l, struct catacal_diag *diag);

/**
 * Draw the pattern into memory in @p format (enum catacal_print_format).
 * @param[out] data the file's bytes, NUL-terminated (not counted in @p len); the caller
 *                  frees it with free(). NULL on failure.
 * @param[out] layout optional: where everything was placed.
 * @return the codes of catacal_print_layout(), or CATACAL_E_NOMEM.
 */
CATACAL_API int catacal_print_make(const struct catacal_pattern *p,
                                   const struct catacal_print_options *o, int format,
                                   char **data, size_t *len, struct catacal_print_layout *layout,
                                   struct catacal_diag *diag);

/**
 * Draw the pattern and write it to @p path atomically (catacal_file_write_atomic()): on
 * any failure an existing @p path is left as it was and no partial file remains.
 * @return the codes of catacal_print_make(), or CATACAL_E_IO.
 */
CATACAL_API int catacal_print_write(const char *path, const struct catacal_pattern *p,
                                    const struct catacal_print_options *o, int format,
                                    struct catacal_diag *diag);

#ifdef __cplusplus
}
#endif

#endif /* CATACAL_PRINT_H */
