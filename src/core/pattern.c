/*
 * The cylindrical grid of the paper's section 4.1, in the pattern frame R_w.
 */
#include <string.h>

#include "catacal/pattern.h"

#include "cmath.h"

void catacal_pattern_default(struct catacal_pattern *p)
{
	/* padding too (if any): patterns are compared bytewise (truth files) */
	memset(p, 0, sizeof *p);
	p->diameter_mm = 55.0;
	p->vertical_lines = 17;
	p->horizontal_lines = 6;
	p->spacing_mm = 10.0;
	p->line_width_mm = 1.0;
	p->top_z_mm = 0.0;
	p->margin_mm = 5.0;
	p->wall_mm = 0.0;
	p->wall_index = 1.5;
	p->print_face = CATACAL_PRINT_OUTER;
	p->heading_mark = CATACAL_HEADING_NONE;
}

int catacal_pattern_check(const struct catacal_pattern *p)
{
	double cell;

	if (!p)
		return CATACAL_E_INVAL;
	if (!cc_isfinite(p->diameter_mm) || !cc_isfinite(p->spacing_mm) ||
	    !cc_isfinite(p->line_width_mm) || !cc_isfinite(p->top_z_mm) ||
	    !cc_isfinite(p->margin_mm) || !cc_isfinite(p->wall_mm) || !cc_isfinite(p->wall_index))
		return CATACAL_E_PATTERN;
	if (!(p->wall_mm >= 0.0) || !(p->wall_mm < 0.5 * p->diameter_mm) ||
	    !(p->wall_index >= 1.0) || !(p->wall_index <= 4.0) ||
	    (p->print_face != CATACAL_PRINT_OUTER && p->print_face != CATACAL_PRINT_INNER))
		return CATACAL_E_PATTERN;
	if (!(p->diameter_mm > 0.0) || !(p->spacing_mm > 0.0) || !(p->line_width_mm > 0.0) ||
	    !(p->margin_mm >= 0.0))
		return CATACAL_E_PATTERN;
	if (p->vertical_lines < 3 || p->vertical_lines > CATACAL_PATTERN_MAX_VLINES ||
	    p->horizontal_lines < 1 || p->horizontal_lines > CATACAL_PATTERN_MAX_HLINES)
		return CATACAL_E_PATTERN;
	cell = 2.0 * CC_PI * catacal_pattern_radius(p) / p->vertical_lines;
	if (!(p->line_width_mm < cell) ||
	    (p->horizontal_lines > 1 && !(p->line_width_mm < p->spacing_mm)))
		return CATACAL_E_PATTERN;
	if (p->heading_mark != CATACAL_HEADING_NONE && p->heading_mark != CATACAL_HEADING_DOUBLE)
		return CATACAL_E_PATTERN;
	/* the mark's line stands clear of line 0 by at least a line width of paper */
	if (p->heading_mark == CATACAL_HEADING_DOUBLE &&
	    !(CATACAL_HEADING_OFFSET * cell - 0.5 * (1.0 + CATACAL_HEADING_WIDTH) * p->line_width_mm >=
	      p->line_width_mm))
		return CATACAL_E_PATTERN;
	return CATACAL_OK;
}

int catacal_pattern_points(const struct catacal_pattern *p)
{
	return p->vertical_lines * p->horizontal_lines;
}

double catacal_pattern_line_azimuth(const struct catacal_pattern *p, int line)
{
	return 2.0 * CC_PI * (double)line / (double)p->vertical_lines;
}

double catacal_pattern_circle_z(const struct catacal_pattern *p, int circle)
{
	return p->top_z_mm - (double)circle * p->spacing_mm;
}

int catacal_pattern_point(const struct catacal_pattern *p, int line, int circle, double pw[3])
{
	double a, r;

	if (line < 0 || line >= p->vertical_lines || circle < 0 || circle >= p->horizontal_lines) {
		pw[0] = pw[1] = pw[2] = 0.0;
		return CATACAL_E_INVAL;
	}
	a = catacal_pattern_line_azimuth(p, line);
	r = catacal_pattern_radius(p);
	pw[0] = r * cos(a);
	pw[1] = r * sin(a);
	pw[2] = catacal_pattern_circle_z(p, circle);
	return CATACAL_OK;
}

double catacal_pattern_radius(const struct catacal_pattern *p)
{
	double r = 0.5 * p->diameter_mm;

	return p->print_face == CATACAL_PRINT_INNER ? r - p->wall_mm : r;
}

void catacal_pattern_wall(const struct catacal_pattern *p, struct catacal_wall *w)
{
	w->radius_mm = catacal_pattern_radius(p);
	w->thickness_mm = p->print_face == CATACAL_PRINT_OUTER ? p->wall_mm : 0.0;
	w->index = p->wall_index;
}
