/*
 * The checkerboard corner finder (catacal/corners.h), measured:
 *
 *  (a) on the real catadioptric sets of ../shared/realdata (README.md there; never copied
 *      into the project): views where the whole board is found, corners, and the distance
 *      of each corner to the one OCamCalib used (CalibData_ALL2.json, "OCamCalib +
 *      sub-pixel corners", Xp_abs = row and Yp_abs = column, 1-based; placeholder slices
 *      of zeros skipped), and whether our labelling is one symmetry of the reference grid;
 *  (b) on renders of a planar board seen in the mirror (catacal_render_board()) over a
 *      seeded sweep of poses, each under several imaging conditions: success (the whole
 *      board, labels a symmetry of the truth's), RMS and max error against the truth, and
 *      the finder's sigma beside the real error.
 *
 *   bench_corners [POSES] [REALDATA_DIR] [-v]  (defaults: 24 poses, the Makefile's REALDATA;
 *                                               -v: every failure and corner off by > 0.5 px)
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "bench.h"
#include "catacal.h"

#ifndef CATACAL_REALDATA
#define CATACAL_REALDATA "../shared/realdata"
#endif
#ifndef M_PI
#define M_PI 3.14159265358979323846
#endif

#define MAX_REF_VIEWS 32
#define MAX_REF_POINTS (CATACAL_CORNERS_MAX_SIDE * CATACAL_CORNERS_MAX_SIDE)

/* ---- the OCamCalib reference corners (a targeted reader of the extracted JSON) ---------- */

struct ref_set {
	int nviews;
	int n[MAX_REF_VIEWS];
	double *row[MAX_REF_VIEWS], *col[MAX_REF_VIEWS]; /* 1-based */
};

/* Parse `[[a, b, ...], [...], []]` at p into views; returns the end or NULL. */
static const char *parse_lists(const char *p, int *nviews, int *n, double **vals)
{
	int v = 0;

	while (*p && *p != '[')
		p++;
	if (*p++ != '[')
		return NULL;
	for (;;) {
		while (*p == ' ' || *p == '\n' || *p == ',' || *p == '\r' || *p == '\t')
			p++;
		if (*p == ']')
			break;
		if (*p != '[' || v >= MAX_REF_VIEWS)
			return NULL;
		p++;
		vals[v] = malloc(MAX_REF_POINTS * sizeof **vals);
		n[v] = 0;
		if (!vals[v])
			return NULL;
		for (;;) {
			char *end;
			double x;

			while (*p == ' ' || *p == '\n' || *p == ',' || *p == '\r' || *p == '\t')
				p++;
			if (*p == ']') {
				p++;
				break;
			}
			x = strtod(p, &end);
			if (end == p || n[v] >= MAX_REF_POINTS)
				return NULL;
			vals[v][n[v]++] = x;
			p = end;
		}
		v++;
	}
	*nviews = v;
	return p + 1;
}

static int ref_load(const char *json, const char *name, struct ref_set *r)
{
	char key[96];
	const char *p;
	int nv2 = 0, n2[MAX_REF_VIEWS], k;

	memset(r, 0, sizeof *r);
	snprintf(key, sizeof key, "\"calib_name\": \"%s", name);
	p = strstr(json, key);
	if (!p || !(p = strstr(p, "\"corners_Xp_abs_rows_1based\"")))
		return -1;
	p = parse_lists(p + 28, &r->nviews, r->n, r->row);
	if (!p || !(p = strstr(p, "\"corners_Yp_abs_cols_1based\"")))
		return -1;
	if (!parse_lists(p + 28, &nv2, n2, r->col) || nv2 != r->nviews)
		return -1;
	for (k = 0; k < r->nviews; k++)
		if (n2[k] != r->n[k])
			return -1;
	return 0;
}

static void ref_free(struct ref_set *r)
{
	int k;

	for (k = 0; k < r->nviews; k++) {
		free(r->row[k]);
		free(r->col[k]);
	}
}

static char *read_text(const char *path)
{
	FILE *f = fopen(path, "rb");
	char *buf;
	long len;

	if (!f)
		return NULL;
	fseek(f, 0, SEEK_END);
	len = ftell(f);
	fseek(f, 0, SEEK_SET);
	buf = len > 0 ? malloc((size_t)len + 1) : NULL;
	if (buf && fread(buf, 1, (size_t)len, f) != (size_t)len) {
		free(buf);
		buf = NULL;
	}
	if (buf)
		buf[len] = '\0';
	fclose(f);
	return buf;
}

/*
 * Is the labelling of `got` one of the board's symmetries applied to `want` (both label
 * the same physical corners, matched by position within `tol` px)? The board is cols x
 * rows; a symmetry maps (i, j) to (i or cols-1-i, j or rows-1-j), possibly transposed for
 * a square board. Returns 1 if one symmetry fits every matched corner.
 */
static int labels_agree(const struct catacal_corner *got, int ngot, const int *wi, const int *wj,
                        const double *wu, const double *wv, int nwant, int cols, int rows,
                        double tol)
{
	int s;

	for (s = 0; s < (cols == rows ? 8 : 4); s++) {
		int k, ok = 1, matched = 0;

		for (k = 0; k < ngot && ok; k++) {
			int m, best = -1;
			double bd = tol;

			for (m = 0; m < nwant; m++) {
				double d = hypot(got[k].u - wu[m], got[k].v - wv[m]);

				if (d < bd) {
					bd = d;
					best = m;
				}
			}
			if (best < 0)
				continue;
			{
				int i = wi[best], j = wj[best], t;

				if (s >= 4) {
					t = i;
					i = j;
					j = t;
				}
				if (s & 1)
					i = cols - 1 - i;
				if (s & 2)
					j = rows - 1 - j;
				ok = got[k].i == i && got[k].j == j;
				matched++;
			}
		}
		if (ok && matched > 0)
			return 1;
	}
	return 0;
}

static int by_double(const void *a, const void *b)
{
	double x = *(const double *)a, y = *(const double *)b;

	return (x > y) - (x < y);
}

static double percentile(double *v, int n, double q)
{
	if (n <= 0)
		return NAN;
	qsort(v, (size_t)n, sizeof *v, by_double);
	return v[(int)floor(q * (n - 1) + 0.5)];
}

/* ---- (a) the real sets ------------------------------------------------------------------- */

struct real_set {
	const char *dir, *prefix, *ref_name;
	int first, count, cols, rows;
};

static void real_sets(const char *root)
{
	static const struct real_set sets[] = {
		{"ocamcalib_vmr", "VMRImage", "VMRImage", 0, 10, 6, 7},
		{"ocamcalib_kaidan", "KaidanOmni", "KaidanOmni", 1, 17, 7, 11},
		{"ocamcalib_miniomni", "MiniOmni", "MiniOmni", 1, 15, 7, 11},
	};
	char path[4096];
	char *json;
	size_t s;

	snprintf(path, sizeof path, "%s/ocamcalib_reference/CalibData_ALL2.json", root);
	json = read_text(path);
	if (!json) {
		printf("real sets: skipped (%s not found; set REALDATA=DIR, see "
		       "../shared/realdata/README.md)\n\n",
		       path);
		return;
	}
	printf("(a) the real sets of %s against OCamCalib's corners (CalibData_ALL2.json)\n", root);
	printf("%-12s %6s %9s %8s %9s %8s %8s %8s %7s %6s %8s\n", "set", "views", "detected",
	       "corners", "ref views", "compared", "median", "p95", "max", ">1px", "labels");
	for (s = 0; s < sizeof sets / sizeof sets[0]; s++) {
		const struct real_set *rs = &sets[s];
		struct ref_set ref;
		double *dist = malloc(sizeof *dist * MAX_REF_VIEWS * MAX_REF_POINTS);
		int v, nd = 0, detected = 0, corners = 0, nref = 0, compared = 0, over1 = 0, agree = 0;
		double t0 = bench_now(), med, p95, mx;
		char why[64] = "";

		if (!dist || ref_load(json, rs->ref_name, &ref)) {
			printf("%-12s reference corners not readable\n", rs->prefix);
			free(dist);
			continue;
		}
		for (v = 0; v < rs->count; v++) {
			struct catacal_corner_options o;
			struct catacal_corner_view view;
			struct catacal_image img;
			struct catacal_diag d;
			int rc, k, valid = 0;

			snprintf(path, sizeof path, "%s/%s/%s%d.jpg", root, rs->dir, rs->prefix,
			         rs->first + v);
			if (catacal_image_read(path, CATACAL_WANT_GREY8, 0, &img, &d)) {
				printf("%-12s %s\n", rs->prefix, d.msg);
				break;
			}
			catacal_corner_options_default(&o, rs->cols, rs->rows);
			rc = catacal_corners_find(&img, &o, &view, NULL, &d);
			catacal_image_free(&img);
			if (rc == CATACAL_OK) {
				detected++;
				corners += view.n;
			} else if (!why[0]) {
				snprintf(why, sizeof why, "%s", catacal_strerror(rc));
			}
			if (v < ref.nviews)
				for (k = 0; k < ref.n[v]; k++)
					valid += ref.row[v][k] > 0.0 && ref.col[v][k] > 0.0;
			if (v < ref.nviews && valid == ref.n[v] && valid == rs->cols * rs->rows) {
				nref++;
				if (rc == CATACAL_OK) {
					int wi[MAX_REF_POINTS], wj[MAX_REF_POINTS];
					double wu[MAX_REF_POINTS], wv[MAX_REF_POINTS];

					compared++;
					for (k = 0; k < valid; k++) {
						int m;
						double best = 1e30;

						/* OCamCalib's order: along the board's first side fastest */
						wu[k] = ref.col[v][k] - 1.0;
						wv[k] = ref.row[v][k] - 1.0;
						for (m = 0; m < view.n; m++) {
							double dd = hypot(view.corners[m].u - wu[k], view.corners[m].v - wv[k]);

							best = dd < best ? dd : best;
						}
						dist[nd++] = best;
						over1 += best > 1.0;
					}
					/* the reference grid's own order: one side's index fastest (which
					 * side is OCamCalib's choice: both are tried) */
					{
						int okA, okB;

						for (k = 0; k < valid; k++) {
							wi[k] = k / rs->rows;
							wj[k] = k % rs->rows;
						}
						okA = labels_agree(view.corners, view.n, wi, wj, wu, wv, valid,
						                   rs->cols, rs->rows, 2.0);
						for (k = 0; k < valid; k++) {
							wi[k] = k % rs->cols;
							wj[k] = k / rs->cols;
						}
						okB = labels_agree(view.corners, view.n, wi, wj, wu, wv, valid,
						                   rs->cols, rs->rows, 2.0);
						agree += okA || okB;
					}
				}
			}
			free(view.corners);
		}
		mx = nd ? percentile(dist, nd, 1.0) : NAN;
		p95 = percentile(dist, nd, 0.95);
		med = percentile(dist, nd, 0.5);
		printf("%-12s %6d %9d %8d %9d %8d %8.3f %8.3f %7.3f %6d %5d/%d\n", rs->prefix, rs->count,
		       detected, corners, nref, compared, med, p95, mx, over1, agree, compared);
		if (why[0])
			printf("%-12s   first failure: %s; %.2f s for the set\n", "", why, bench_now() - t0);
		else
			printf("%-12s   %.2f s for the set\n", "", bench_now() - t0);
		ref_free(&ref);
		free(dist);
	}
	printf("(distances in px to the nearest of OCamCalib's corners of the same view; views\n"
	       " compared: both found the whole board; labels: views whose labels are one symmetry\n"
	       " of the reference grid)\n\n");
	free(json);
}

/* ---- (b) renders --------------------------------------------------------------------------- */

struct condition {
	const char *name;
	double noise, blur;
	int jpeg;
};

static void renders(int poses, int verbose)
{
	static const struct condition conds[] = {
		{"clean", 0.0, 0.0, 0}, {"noise 3", 3.0, 0.0, 0}, {"noise 8", 8.0, 0.0, 0},
		{"blur 1", 0.0, 1.0, 0}, {"blur 2", 0.0, 2.0, 0}, {"jpeg 75", 0.0, 0.0, 75},
		{"jpeg 40", 0.0, 0.0, 40}, {"all", 4.0, 1.2, 60},
	};
	enum { NC = sizeof conds / sizeof conds[0] };
	static const int boards[2][2] = {{6, 7}, {7, 11}};
	struct catacal_model m;
	struct catacal_rng rng;
	int c, b;

	catacal_model_default(&m);
	m.u0 = 320.3;
	m.v0 = 241.1;
	m.alpha = 2.0 * 195.72;
	m.dx = m.dy = 0.0;
	m.dz = 0.0;
	printf("(b) renders of a planar board in the mirror (640x480, k %.2f, alpha %.1f px, 3x3 "
	       "samples per pixel), %d seeded poses per board\n",
	       m.k, m.alpha, poses);
	printf("%-8s %-9s %6s %8s %8s %8s %8s %9s %9s\n", "board", "condition", "poses", "found",
	       "labels", "rms px", "p95 px", "max px", "sigma med");
	for (b = 0; b < 2; b++) {
		int cols = boards[b][0], rows = boards[b][1];
		int found[NC] = {0}, lab[NC] = {0}, np = 0, tries = 0;
		double *err[NC], *sig[NC];
		int ne[NC] = {0};

		for (c = 0; c < NC; c++) {
			err[c] = malloc(sizeof **err * (size_t)(poses * cols * rows));
			sig[c] = malloc(sizeof **sig * (size_t)(poses * cols * rows));
			if (!err[c] || !sig[c]) {
				printf("out of memory\n");
				return;
			}
		}
		catacal_rng_seed(&rng, 1700 + (uint64_t)b);
		while (np < poses && tries < 50 * poses) {
			struct catacal_render_board bd;
			struct catacal_render_options ro;
			struct catacal_corner_view truth;
			double az = catacal_rng_range(&rng, 0, 2 * M_PI);
			double dist = catacal_rng_range(&rng, 220, 420), z = catacal_rng_range(&rng, -260, -60);
			int *ti, *tj, k;
			double *tu, *tv;

			tries++;
			catacal_render_board_default(&bd, cols, rows, 30.0);
			bd.centre[0] = dist * cos(az);
			bd.centre[1] = dist * sin(az);
			bd.centre[2] = z;
			bd.roll = catacal_rng_range(&rng, -M_PI, M_PI);
			bd.tilt[0] = catacal_rng_range(&rng, -0.6, 0.6);
			bd.tilt[1] = catacal_rng_range(&rng, -0.6, 0.6);
			catacal_render_options_default(&ro);
			ro.supersample = 3;
			ro.seed = 100 + (uint64_t)np;
			if (catacal_render_board(&m, &bd, &ro, NULL, &truth, NULL) != CATACAL_OK)
				continue;
			if (truth.n != cols * rows) { /* the whole board in the mirror, or another pose */
				free(truth.corners);
				continue;
			}
			ti = malloc(sizeof *ti * (size_t)truth.n);
			tj = malloc(sizeof *tj * (size_t)truth.n);
			tu = malloc(sizeof *tu * (size_t)truth.n);
			tv = malloc(sizeof *tv * (size_t)truth.n);
			for (k = 0; ti && tj && tu && tv && k < truth.n; k++) {
				ti[k] = truth.corners[k].i;
				tj[k] = truth.corners[k].j;
				tu[k] = truth.corners[k].u;
				tv[k] = truth.corners[k].v;
			}
			for (c = 0; ti && tj && tu && tv && c < NC; c++) {
				struct catacal_corner_options o;
				struct catacal_corner_view view;
				struct catacal_image img;
				struct catacal_diag d;
				int rc;

				ro.noise_sigma = conds[c].noise;
				ro.blur_sigma_px = conds[c].blur;
				ro.jpeg_quality = conds[c].jpeg;
				if (catacal_render_board(&m, &bd, &ro, &img, NULL, NULL) != CATACAL_OK)
					continue;
				catacal_corner_options_default(&o, cols, rows);
				rc = catacal_corners_find(&img, &o, &view, NULL, &d);
				if (rc != CATACAL_OK && verbose)
					printf("#   %dx%d pose %d (centre %.0f %.0f %.0f, roll %.2f, tilts %.2f %.2f) %s: "
					       "%s\n",
					       cols, rows, np, bd.centre[0], bd.centre[1], bd.centre[2], bd.roll,
					       bd.tilt[0], bd.tilt[1], conds[c].name, d.msg);
				if (rc == CATACAL_OK) {
					found[c]++;
					lab[c] += labels_agree(view.corners, view.n, ti, tj, tu, tv, truth.n, cols,
					                       rows, 2.0);
					for (k = 0; k < view.n; k++) {
						int mm;
						double best = 1e30;

						for (mm = 0; mm < truth.n; mm++) {
							double dd = hypot(view.corners[k].u - tu[mm], view.corners[k].v - tv[mm]);

							best = dd < best ? dd : best;
						}
						sig[c][ne[c]] = view.corners[k].sigma;
						err[c][ne[c]++] = best;
						if (verbose && best > 0.5)
							printf("#   %dx%d pose %d %s: corner (%d, %d) at (%.2f, %.2f) is %.2f px "
							       "from the truth\n",
							       cols, rows, np, conds[c].name, view.corners[k].i,
							       view.corners[k].j, view.corners[k].u, view.corners[k].v, best);
					}
					free(view.corners);
				}
				catacal_image_free(&img);
			}
			free(ti);
			free(tj);
			free(tu);
			free(tv);
			free(truth.corners);
			np++;
		}
		for (c = 0; c < NC; c++) {
			double ss = 0;
			int k;

			for (k = 0; k < ne[c]; k++)
				ss += err[c][k] * err[c][k];
			printf("%2dx%-5d %-9s %6d %4d/%-3d %4d/%-3d %8.4f %8.4f %9.4f %9.4f\n", cols, rows,
			       conds[c].name, np, found[c], np, lab[c], found[c],
			       ne[c] ? sqrt(ss / ne[c]) : NAN, percentile(err[c], ne[c], 0.95),
			       ne[c] ? percentile(err[c], ne[c], 1.0) : NAN, percentile(sig[c], ne[c], 0.5));
			free(err[c]);
			free(sig[c]);
		}
		if (np < poses)
			printf("(only %d poses with the whole board in the mirror in %d tries)\n", np, tries);
	}
	printf("(poses: centre at azimuth 0..360 deg, 220..420 mm from the axis, 60..260 mm below\n"
	       " F, facing F, roll +-180 deg, tilts +-34 deg; a pose counts when the whole board is\n"
	       " in the image and the mirror; errors against the model's projection of each corner)\n");
}

int main(int argc, char **argv)
{
	int poses = argc > 1 ? atoi(argv[1]) : 24;
	const char *root = argc > 2 ? argv[2] : CATACAL_REALDATA;
	int verbose = argc > 3 && strcmp(argv[3], "-v") == 0;

	if (poses < 1 || poses > 100000) {
		fprintf(stderr, "usage: bench_corners [POSES] [REALDATA_DIR]\n");
		return 2;
	}
	real_sets(root);
	renders(poses, verbose);
	return 0;
}
