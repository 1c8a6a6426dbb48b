/*
 * The detector's workspace: every array a detection needs, laid out over one caller
 * buffer of catacal_detect_workspace_bytes() (nothing allocates), aligned to 16 bytes.
 */
#include "internal.h"

static int grid_factor(int width, int height)
{
	int f = 1;

	while ((size_t)((width + f - 1) / f) * (size_t)((height + f - 1) / f) >
	       CATACAL_DETECT_MAX_GRID_CELLS)
		f++;
	return f;
}

static int sample_capacity(int width, int height)
{
	double diag = cc_sqrt((double)width * width + (double)height * height);

	/* a circle's arcs inside the image are shorter than its perimeter 2 (w + h); one sample
	 * per px of arc, plus one per px along a line (< the diagonal) */
	return 2 * (width + height) + (int)(2.0 * diag) + 64;
}

static size_t align16(size_t x)
{
	return (x + 15u) & ~(size_t)15u;
}

/* Byte offsets of every array; returns the total. */
static size_t ws_layout(int width, int height, uint8_t *base, struct ws *w)
{
	int gf = grid_factor(width, height), gw = (width + gf - 1) / gf, gh = (height + gf - 1) / gf;
	int scap = sample_capacity(width, height), smax = scap;
	size_t off = 0;

	if (smax < 2 * CATACAL_DETECT_MAX_RADIAL_CELLS)
		smax = 2 * CATACAL_DETECT_MAX_RADIAL_CELLS;
	if (smax < 2 * CATACAL_DETECT_MAX_ANGULAR_CELLS)
		smax = 2 * CATACAL_DETECT_MAX_ANGULAR_CELLS;
#define PLACE(field, type, count)                                                          \
	do {                                                                               \
		off = align16(off);                                                        \
		if (w)                                                                     \
			w->field = (type *)(void *)(base + off);                           \
		off += sizeof(type) * (size_t)(count);                                     \
	} while (0)
	PLACE(ang_vote, double, CATACAL_DETECT_MAX_ANGULAR_CELLS);
	PLACE(rad_vote, double, CATACAL_DETECT_MAX_RADIAL_CELLS);
	PLACE(rad_norm, double, CATACAL_DETECT_MAX_RADIAL_CELLS);
	PLACE(ang_trend, float, CATACAL_DETECT_MAX_ANGULAR_CELLS);
	PLACE(ang_resid, float, CATACAL_DETECT_MAX_ANGULAR_CELLS);
	PLACE(rad_trend, float, CATACAL_DETECT_MAX_RADIAL_CELLS);
	PLACE(rad_resid, float, CATACAL_DETECT_MAX_RADIAL_CELLS);
	PLACE(scratch, float, smax);
	PLACE(sxy, float, 2 * scap);
	PLACE(saux, float, scap);
	PLACE(swid, float, scap);
	PLACE(grid, uint16_t, (size_t)gw * (size_t)gh);
	PLACE(skeep, uint8_t, scap);
	PLACE(lut, uint8_t, 256);
#undef PLACE
	if (w) {
		w->gw = gw;
		w->gh = gh;
		w->gf = gf;
		w->scap = scap;
	}
	return align16(off) + 16; /* + 16: room to align the base */
}

size_t catacal_detect_workspace_bytes(int width, int height)
{
	if (width < 8 || height < 8 || width > CATACAL_IMAGE_MAX_DIM ||
	    height > CATACAL_IMAGE_MAX_DIM)
		return 0;
	return ws_layout(width, height, NULL, NULL);
}

int catacal__detect_ws_get(const struct catacal_image *img, void *ws, size_t bytes,
                           struct ws *w)
{
	uint8_t *base;
	size_t need = catacal_detect_workspace_bytes(img->width, img->height);

	if (!ws || need == 0 || bytes < need)
		return CATACAL_E_DETECT_WORKSPACE;
	base = (uint8_t *)ws;
	base += (16u - ((uintptr_t)base & 15u)) & 15u;
	ws_layout(img->width, img->height, base, w);
	return CATACAL_OK;
}
