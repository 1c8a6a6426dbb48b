/*
 * The cylindrical grid of the paper's section 4.1, in the pattern frame R_w.
 */
#include "catacal/pattern.h"

#include "cmath.h"

void catacal_pattern_default(struct catacal_pattern *p)
{
	p->diameter_mm = 55.0;
	p->vertical_lines = 17;
	p->horizontal_lines = 6;
	p->spacing_mm = 10.0;
	p->line_width_mm = 1.0;
	p->top_z_mm = 0.0;
	p->margin_mm = 5.0;
}

int catacal_pattern_check(const struct catacal_pattern *p)
{
	double cell;

	if (!p)
		return CATACAL_E_INVAL;
	if (!cc_isfinite(p->diameter_mm) || !cc_isfinite(p->spacing_mm) ||
	    !cc_isfinite(p->line_width_mm) || !cc_isfinite(p->top_z_mm) ||
	    !cc_isfinite(p->margin_mm))
		return CATACAL_E_PATTERN;
	if (!(p->diameter_mm > 0.0) || !(p->spacing_mm > 0.0) || !(p->line_width_mm > 0.0) ||
	    !(p->margin_mm >= 0.0))
		return CATACAL_E_PATTERN;
	if (p->vertical_lines < 3 || p->vertical_lines > CATACAL_PATTERN_MAX_VLINES ||
	    p->horizontal_lines < 1 || p->horizontal_lines > CATACAL_PATTERN_MAX_HLINES)
		return CATACAL_E_PATTERN;
	cell = CC_PI * p->diameter_mm / p->vertical_lines;
	if (!(p->line_width_mm < cell) ||
	    (p->horizontal_lines > 1 && !(p->line_width_mm < p->spacing_mm)))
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
	r = 0.5 * p->diameter_mm;
	pw[0] = r * cos(a);
	pw[1] = r * sin(a);
	pw[2] = catacal_pattern_circle_z(p, circle);
	return CATACAL_OK;
}
