/*
 * The table builders' shared internals (core): the fixed-point encoding of a source pixel,
 * its classification, and the record a built table carries. One home for the
 * single-viewpoint builders (lut.c) and the quasi-central one (quasi.c).
 */
#ifndef CATACAL_CORE_LUT_INT_H
#define CATACAL_CORE_LUT_INT_H

#include <stddef.h>
#include <stdint.h>

#include "catacal/lut.h"

/*
 * Everything the builders need about the source, in fixed-point units: positions are
 * scaled by S = 2^F and offset by 0.5 so that truncation rounds.
 */
struct enc {
	double s;          /* S */
	double umax, vmax; /* (width - 1) S, (height - 1) S: a rounded U must stay below */
	double u0s, v0s;   /* u0 S + 0.5, v0 S + 0.5 */
	double rim2, disc2; /* squared radii in px^2; rim2 < 0: no rim */
};

static inline void enc_init(struct enc *e, const struct catacal_model *m,
                            const struct catacal_lut_source *src, int frac_bits)
{
	e->s = (double)(1 << frac_bits);
	e->umax = (double)(src->width - 1) * e->s;
	e->vmax = (double)(src->height - 1) * e->s;
	e->u0s = m->u0 * e->s + 0.5;
	e->v0s = m->v0 * e->s + 0.5;
	e->rim2 = src->rim_radius_px > 0.0 ? src->rim_radius_px * src->rim_radius_px : -1.0;
	e->disc2 = src->disc_radius_px * src->disc_radius_px;
}

/* a, b: u S + 0.5, v S + 0.5. NaN compares false and lands outside. */
static inline uint32_t encode(const struct enc *e, double a, double b)
{
	if (a >= 0.0 && a < e->umax && b >= 0.0 && b < e->vmax)
		return (uint32_t)a | ((uint32_t)b << 16);
	return CATACAL_LUT_OUTSIDE;
}

/* classification of a radius (normalised image radius squared) */
static inline int radius_where(const struct enc *e, double r2)
{
	if (e->rim2 >= 0.0 && r2 > e->rim2)
		return CATACAL_LUT_RIM;
	if (r2 < e->disc2)
		return CATACAL_LUT_DISC;
	return CATACAL_LUT_INSIDE;
}

/*
 * The record of a table built for @p view from frames @p src: its size, fractional bits,
 * source, view (an automatic pano or equirect height recorded as the one it has), the
 * model's hash and the entries.
 */
static inline void lut_record(struct catacal_lut *lut, const struct catacal_lut_source *src,
                              const struct catacal_view *view, int w, int h, int frac_bits,
                              uint64_t model_hash, uint32_t *entries)
{
	lut->width = w;
	lut->height = h;
	lut->frac_bits = frac_bits;
	lut->source = *src;
	lut->view = *view;
	/* the table records the size it has, not "automatic" */
	if (view->kind == CATACAL_VIEW_PANO)
		lut->view.u.pano.height = h;
	if (view->kind == CATACAL_VIEW_EQUIRECT)
		lut->view.u.equirect.height = h;
	lut->model_hash = model_hash;
	lut->entries = entries;
}

#endif /* CATACAL_CORE_LUT_INT_H */
