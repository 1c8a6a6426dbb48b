/*
 * Model selection for the optional parameters (issue 11 item 3): catacal-calib --fit auto
 * (src/host/chain.c: forward selection by the F-test of the nested least-squares fits,
 * F = ((SSE_0 - SSE_1) / q) / (SSE_1 / (2 n - p_1)) against F(q, 2 n - p_1), level
 * CATACAL_CHAIN_SELECT_LEVEL), on renders of the camera of data/modern-640x480.truth:
 *
 *  1. aligned renders (aspect 1, no tilt), several seeds, two sizes, three noise levels:
 *     how often the plain 8-parameter model is kept, and when it is not, how far the 8
 *     parameters move, in units of the plain fit's sd;
 *  2. renders with a pixel aspect 1.02 .. 1.05 or a strip tilted 0.5 .. 1 degree: how
 *     often the extension is picked.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "bench.h"
#include "catacal.h"
#include "catacal/chain.h"

static struct catacal_model base;
static struct catacal_pattern pat;

/* 0: plain kept, 1: extended, -1: failed; *move: max |p_sel - p_plain| / sd_plain (8) */
static int one(double scale, double noise, double aspect, double tilt_deg, unsigned seed,
               double *move, int *aspect_in, int *tilt_in)
{
	struct catacal_chain_options co;
	struct catacal_render_options ro;
	struct catacal_model m = base, plain;
	struct catacal_image img;
	struct catacal_diag diag;
	struct catacal_chain *ch;
	double sd[CATACAL_NPARAMS], p0[CATACAL_NPARAMS], p1[CATACAL_NPARAMS];
	int rc = -1, i;

	m.u0 = (base.u0 + 0.5) * scale - 0.5;
	m.v0 = (base.v0 + 0.5) * scale - 0.5;
	m.alpha *= scale;
	m.aspect = aspect;
	catacal_render_options_default(&ro);
	ro.width = (int)(640 * scale);
	ro.height = (int)(480 * scale);
	ro.blur_sigma_px = 0.7 * scale;
	ro.noise_sigma = noise;
	ro.seed = seed;
	ro.pattern_tilt[0] = tilt_deg * M_PI / 180.0 * cos(0.4 + seed);
	ro.pattern_tilt[1] = tilt_deg * M_PI / 180.0 * sin(0.4 + seed);
	catacal_chain_options_default(&co);
	co.xval_reps = 0;
	co.jackknife = 0;
	*move = 0.0;
	*aspect_in = *tilt_in = 0;
	if (catacal_render(&m, &pat, &ro, &img, &diag))
		return -1;
	if (!(ch = catacal_chain_new())) {
		catacal_image_free(&img);
		return -1;
	}
	if (catacal_chain_detect(ch, &img, &pat, &co, &diag))
		goto out;
	catacal_pattern_wall(&pat, &ch->wall);
	if (catacal_chain_solve(ch, &co, &diag))
		goto out;
	plain = ch->model;
	memcpy(sd, ch->cr.lm.sd, sizeof sd);
	co.fit_auto = 1;
	if (catacal_chain_solve(ch, &co, &diag))
		goto out;
	*aspect_in = ch->co.solve.fit_aspect;
	*tilt_in = ch->co.solve.fit_tilt;
	rc = *aspect_in || *tilt_in;
	catacal_model_get_params(&plain, p0);
	catacal_model_get_params(&ch->model, p1);
	for (i = 0; i < CATACAL_NPARAMS; i++)
		if (sd[i] > 0.0)
			*move = fmax(*move, fabs(p1[i] - p0[i]) / sd[i]);
out:
	catacal_chain_free(ch);
	catacal_image_free(&img);
	return rc;
}

int main(void)
{
	static const double scales[2] = {1.0, 1.5}, noises[3] = {0.5, 1.0, 3.0};
	static const double aspects[2] = {1.02, 1.05}, tilts[2] = {0.5, 1.0};
	struct catacal_truth t;
	char path[512];
	int s, nz, seed, a;

	snprintf(path, sizeof path, "%s/data/modern-640x480.truth", CATACAL_TOP);
	if (catacal_truth_read(path, &t, NULL)) {
		fprintf(stderr, "bench_select: cannot read %s\n", path);
		return 1;
	}
	base = t.params.model;
	catacal_truth_free(&t);
	snprintf(path, sizeof path, "%s/data/paper.pattern", CATACAL_TOP);
	if (catacal_pattern_read(path, &pat, NULL)) {
		fprintf(stderr, "bench_select: cannot read %s\n", path);
		return 1;
	}
	printf("bench_select: --fit auto (F-test of nested fits, level %g), renders of the camera "
	       "of data/modern-640x480.truth\n\n1. aligned renders (aspect 1, no tilt), 8 seeds "
	       "each:\n\n| size | noise | renders | plain kept | extended (aspect / tilts) | "
	       "largest move of the 8 when extended (sd) |\n| --- | --- | --- | --- | --- | --- |\n",
	       CATACAL_CHAIN_SELECT_LEVEL);
	for (s = 0; s < 2; s++)
		for (nz = 0; nz < 3; nz++) {
			int n = 0, kept = 0, ext = 0, na = 0, nt = 0;
			double worst = 0.0;

			for (seed = 0; seed < 8; seed++) {
				double mv;
				int ai, ti, r = one(scales[s], noises[nz], 1.0, 0.0, 300 + seed, &mv, &ai, &ti);

				if (r < 0)
					continue;
				n++;
				kept += r == 0;
				ext += r == 1;
				na += ai;
				nt += ti;
				if (r == 1)
					worst = fmax(worst, mv);
			}
			printf("| %dx%d | %.1f | %d | %d | %d (%d / %d) | %s%.3f |\n",
			       (int)(640 * scales[s]), (int)(480 * scales[s]), noises[nz], n, kept, ext,
			       na, nt, ext ? "" : "(none) ", worst);
			fflush(stdout);
		}
	printf("\n2. renders that need an extension (640x480, noise 1), 4 seeds each:\n\n| case | "
	       "renders | aspect picked | tilts picked |\n| --- | --- | --- | --- |\n");
	for (a = 0; a < 4; a++) {
		int n = 0, na = 0, nt = 0;

		for (seed = 0; seed < 4; seed++) {
			double mv;
			int ai, ti, r = one(1.0, 1.0, a < 2 ? aspects[a] : 1.0, a < 2 ? 0.0 : tilts[a - 2],
			                    500 + seed, &mv, &ai, &ti);

			if (r < 0)
				continue;
			n++;
			na += ai;
			nt += ti;
		}
		if (a < 2)
			printf("| aspect %.2f | %d | %d | %d |\n", aspects[a], n, na, nt);
		else
			printf("| strip tilt %.1f deg | %d | %d | %d |\n", tilts[a - 2], n, na, nt);
		fflush(stdout);
	}
	return 0;
}
