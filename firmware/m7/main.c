/*
 * catacal's core on a microcontroller: a freestanding example for a Cortex-M7 with no OS
 * and no malloc. From a 320x240 frame compiled into flash (data/paper-320x240.pgm, the
 * paper's setup rendered), it
 *
 *   1. detects the pattern (catacal_detect_run(), workspace in a static buffer),
 *   2. calibrates with the core's solvers alone: the detector's centre, psi and Delta_xy
 *      by the linear solver, (dz, k) from a prior (the compiled-in nominal calibration,
 *      where the host runs Nelder-Mead), alpha in closed form, then the joint
 *      Levenberg-Marquardt refinement,
 *   3. builds a 360 x 64 panorama table from that calibration into a static buffer that
 *      reuses the detector's workspace,
 *   4. remaps the frame with it,
 *
 * and stores a checksum of each result in m7_result (for a debugger) and, with
 * semihosting (QEMU, or a board under a debugger), prints them and exits. The same file
 * built for the host (-DM7_HOST, linked with the host's core objects) prints the same
 * lines: `make check-m7` compares the two.
 *
 * RAM: the detector's workspace (catacal_detect_workspace_bytes(320, 240)), its result
 * and points, the stack; the table and the output image reuse the workspace. Flash: the
 * code, libm and the frame (76.8 kB).
 */
#include <stddef.h>
#include <stdint.h>
#include <string.h>

#include "catacal/detect.h"
#include "catacal/lut.h"
#include "catacal/model.h"
#include "catacal/pattern.h"
#include "catacal/solve.h"

#ifndef M7_FRAME
#error "M7_FRAME: the path of the 320x240 PGM to compile in"
#endif

/* ---- the frame, from the PGM file as it is (the assembler includes its bytes) ------------ */

extern const unsigned char m7_frame_pgm[];
extern const unsigned char m7_frame_pgm_end[];

__asm__(".section .rodata\n"
	".balign 4\n"
	".global m7_frame_pgm\n"
	"m7_frame_pgm:\n"
	".incbin \"" M7_FRAME "\"\n"
	".global m7_frame_pgm_end\n"
	"m7_frame_pgm_end:\n"
	".previous\n");

/* A binary PGM (P5, maxval 255) header: the raster's offset, or 0. */
static size_t pgm_header(const unsigned char *p, size_t n, int *w, int *h)
{
	size_t i = 2;
	int field, v[3];

	if (n < 3 || p[0] != 'P' || p[1] != '5')
		return 0;
	for (field = 0; field < 3; field++) {
		while (i < n && (p[i] == ' ' || p[i] == '\n' || p[i] == '\r' || p[i] == '\t'))
			i++;
		if (i >= n || p[i] < '0' || p[i] > '9')
			return 0;
		v[field] = 0;
		while (i < n && p[i] >= '0' && p[i] <= '9' && v[field] < 100000)
			v[field] = 10 * v[field] + (p[i++] - '0');
	}
	if (i >= n || v[2] != 255)
		return 0;
	*w = v[0];
	*h = v[1];
	return i + 1; /* one whitespace byte, then the raster */
}

/* ---- static memory ------------------------------------------------------------------------ */

#define W	   320
#define H	   240
#define PANO_W	   360
#define PANO_H	   64
#define MAX_POINTS 102 /* the paper's pattern: 17 x 6 */
/* catacal_detect_workspace_bytes(320, 240) is 376272 today; checked at run time */
#define DETECT_WS (384 * 1024)

/* 8-byte aligned; the table and the output image reuse the detector's workspace */
static union {
	double align;
	unsigned char detect_ws[DETECT_WS];
	struct {
		uint32_t entries[PANO_W * PANO_H];
		uint8_t pixels[PANO_W * PANO_H];
	} unwarp;
} ram;

static struct catacal_detect_result det;
static struct catacal_point points[MAX_POINTS];

/** What the example found: read it with a debugger, or see it printed. */
struct m7_result {
	int status;	      /* 0, or the stage that failed (1 detect, 2 solve, 3 lut, 4 remap) */
	int code;	      /* its CATACAL_E_* code */
	int npoints;	      /* points detected */
	uint32_t points_hash; /* FNV-1a of the points (pixels to 1/1024 px) */
	int32_t model_u[8];   /* the calibration, parameters x 1e6 (u0, v0 px; k; alpha px;
				 dx, dy, dz mm; psi rad) */
	int32_t rms_upx;      /* its RMS reprojection error, 1e-6 px */
	int iterations;	      /* of the joint refinement */
	uint32_t lut_hash;    /* FNV-1a of the table's entries */
	int lut_outside;      /* entries outside the mirror */
	uint32_t pano_hash;   /* FNV-1a of the unwarped image */
	size_t workspace;     /* detector workspace bytes used */
};

struct m7_result m7_result;

static uint32_t fnv(uint32_t h, const void *data, size_t n)
{
	const unsigned char *p = data;

	while (n--)
		h = (h ^ *p++) * 16777619u;
	return h;
}

#define FNV0 2166136261u

/* x rounded to the nearest integer (halves away from 0), as int32 */
static int32_t iround(double x)
{
	return (int32_t)(x < 0 ? x - 0.5 : x + 0.5);
}

static int run(struct m7_result *r)
{
	struct catacal_image img, out;
	struct catacal_pattern pat;
	struct catacal_model m;
	struct catacal_solve_options so;
	struct catacal_solve_report rep;
	struct catacal_lut_source src;
	struct catacal_view_pano view;
	struct catacal_remap_options ro;
	struct catacal_lut lut;
	size_t off, n = (size_t)(m7_frame_pgm_end - m7_frame_pgm), k;
	double p[CATACAL_NPARAMS], alpha;
	int w = 0, h = 0, rc, i;

	memset(r, 0, sizeof *r);
	off = pgm_header(m7_frame_pgm, n, &w, &h);
	if (!off || w != W || h != H || n - off < (size_t)W * H)
		return r->status = 1, r->code = CATACAL_E_IMAGE, 1;
	img.width = W;
	img.height = H;
	img.stride = W;
	img.format = CATACAL_PIXFMT_GREY8;
	img.data = (uint8_t *)(uintptr_t)(m7_frame_pgm + off); /* read only */

	/* 1. detection */
	catacal_pattern_default(&pat); /* the paper's: what data/paper.pattern holds */
	r->workspace = catacal_detect_workspace_bytes(W, H);
	if (r->workspace > sizeof ram.detect_ws)
		return r->status = 1, r->code = CATACAL_E_DETECT_WORKSPACE, 1;
	rc = catacal_detect_run(&img, &pat, NULL, ram.detect_ws, sizeof ram.detect_ws, &det, points,
				MAX_POINTS);
	if (rc)
		return r->status = 1, r->code = rc, 1;
	r->npoints = det.npoints;
	r->points_hash = FNV0;
	for (i = 0; i < det.npoints; i++) {
		int32_t q[4] = {points[i].line, points[i].circle, iround(points[i].px[0] * 1024),
				iround(points[i].px[1] * 1024)};

		r->points_hash = fnv(r->points_hash, q, sizeof q);
	}

	/* 2. calibration: the core's stages, (dz, k) from the prior */
	catacal_model_default(&m);
	m.k = 3.92; /* data/paper.params */
	m.dz = -3.71;
	m.u0 = det.centre[0];
	m.v0 = det.centre[1];
	rc = catacal_solve_psi_delta(points, det.npoints, &m, NULL);
	if (rc == CATACAL_OK)
		rc = catacal_solve_alpha(points, det.npoints, &m, &alpha, NULL);
	if (rc == CATACAL_OK) {
		m.alpha = alpha;
		catacal_solve_options_default(&so);
		rc = catacal_solve_refine(points, det.npoints, &m, &so, &rep);
	}
	if (rc)
		return r->status = 2, r->code = rc, 1;
	catacal_model_get_params(&m, p);
	for (i = 0; i < CATACAL_NPARAMS; i++)
		r->model_u[i] = iround(p[i] * 1e6);
	r->rms_upx = iround(rep.rms_px * 1e6);
	r->iterations = rep.iterations;

	/* 3. the panorama table, into the workspace's memory (the detection is done) */
	catacal_lut_source_default(&src, W, H);
	catacal_view_pano_default(&view);
	view.width = PANO_W;
	view.height = PANO_H;
	rc = catacal_lut_build_pano(&m, &src, &view, ram.unwarp.entries, sizeof ram.unwarp.entries,
				    &lut);
	if (rc)
		return r->status = 3, r->code = rc, 1;
	r->lut_hash = fnv(FNV0, lut.entries, sizeof ram.unwarp.entries);
	for (k = 0; k < (size_t)PANO_W * PANO_H; k++)
		r->lut_outside += lut.entries[k] == CATACAL_LUT_OUTSIDE;

	/* 4. remap */
	out.width = PANO_W;
	out.height = PANO_H;
	out.stride = PANO_W;
	out.format = CATACAL_PIXFMT_GREY8;
	out.data = ram.unwarp.pixels;
	catacal_remap_options_default(&ro);
	rc = catacal_remap(&lut, &img, &out, &ro);
	if (rc)
		return r->status = 4, r->code = rc, 1;
	r->pano_hash = fnv(FNV0, ram.unwarp.pixels, sizeof ram.unwarp.pixels);
	return 0;
}

/* ---- the report: the same text on the host and on the target ------------------------------ */

static char *put_str(char *p, const char *s)
{
	while (*s)
		*p++ = *s++;
	return p;
}

static char *put_int(char *p, long v)
{
	char t[24];
	int n = 0;
	unsigned long u = v < 0 ? 0ul - (unsigned long)v : (unsigned long)v;

	if (v < 0)
		*p++ = '-';
	do
		t[n++] = (char)('0' + u % 10);
	while (u /= 10);
	while (n)
		*p++ = t[--n];
	return p;
}

static char *put_hex(char *p, uint32_t v)
{
	int i;

	p = put_str(p, "0x");
	for (i = 28; i >= 0; i -= 4)
		*p++ = "0123456789abcdef"[(v >> i) & 15];
	return p;
}

/* The report into @p buf (at least 1024 bytes). */
static void format(char *buf, const struct m7_result *r)
{
	static const char *const names[] = {"u0", "v0", "k", "alpha", "dx", "dy", "dz", "psi"};
	char *p = buf;
	int i;

	p = put_str(p, "m7: status ");
	p = put_int(p, r->status);
	p = put_str(p, " code ");
	p = put_int(p, r->code);
	p = put_str(p, "\nm7: detection workspace ");
	p = put_int(p, (long)r->workspace);
	p = put_str(p, " bytes, points ");
	p = put_int(p, r->npoints);
	p = put_str(p, " hash ");
	p = put_hex(p, r->points_hash);
	p = put_str(p, "\nm7: calibration (x 1e6)");
	for (i = 0; i < CATACAL_NPARAMS; i++) {
		*p++ = ' ';
		p = put_str(p, names[i]);
		*p++ = ' ';
		p = put_int(p, r->model_u[i]);
	}
	p = put_str(p, "\nm7: reprojection RMS ");
	p = put_int(p, r->rms_upx);
	p = put_str(p, " micro-px\nm7: LM iterations ");
	p = put_int(p, r->iterations);
	p = put_str(p, "\nm7: table 360x64 hash ");
	p = put_hex(p, r->lut_hash);
	p = put_str(p, ", ");
	p = put_int(p, r->lut_outside);
	p = put_str(p, " outside\nm7: panorama hash ");
	p = put_hex(p, r->pano_hash);
	p = put_str(p, "\n");
	*p = '\0';
}

#ifdef M7_HOST
#include <stdio.h>

int main(void)
{
	char buf[1024];
	int rc = run(&m7_result);

	format(buf, &m7_result);
	fputs(buf, stdout);
	return rc;
}
#else
/* firmware/m7/startup.c */
void m7_write(const char *s);
void m7_exit(int status);
unsigned long m7_stack_used(void);

int main(void);

int main(void)
{
	char buf[1024];
	int rc = run(&m7_result);

	format(buf, &m7_result);
	m7_write(buf);
	{
		char *p = put_str(buf, "m7 target: stack used ");

		p = put_int(p, (long)m7_stack_used());
		put_str(p, " bytes\n")[0] = '\0';
		m7_write(buf);
	}
	m7_exit(rc);
	return rc;
}
#endif
