/*
 * The detector's MATCH stage on images that the renderer's defaults do not look like
 * (issue 10): the band's edge against dark surroundings, the mirror's rim cutting the band
 * at any radius, and the heading mark with line 0 hidden.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "catacal.h"
#include "detect_scenes.h"
#include "eval.h"
#include "testutil.h"

#ifndef M_PI
#define M_PI 3.14159265358979323846
#endif

/* Detect @p img with @p pat; the points against the truth in *st (when it succeeds). */
static int detect_eval(const struct catacal_image *img, const struct catacal_pattern *pat,
                       const struct catacal_truth *t, struct catacal_detect_result *r,
                       struct catacal_point *pts, struct eval_stats *st, char *buf, size_t len)
{
	int rc = catacal_detect_image(img, pat, NULL, r, pts, CATACAL_DETECT_MAX_POINTS);

	catacal_detect_describe(r, buf, len);
	memset(st, 0, sizeof *st);
	if (rc == CATACAL_OK)
		eval_points(t, pts, r->npoints, 1.0, st);
	return rc;
}

/* Image radius of circle i of a render's truth: the mean distance of its projected
 * points from (u0, v0). */
static double truth_circle_radius(const struct catacal_truth *t, int i)
{
	double s = 0.0;
	int j, n = 0, nh = t->pattern.horizontal_lines;

	for (j = 0; j < t->pattern.vertical_lines; j++) {
		const struct catacal_truth_point *q = &t->points[j * nh + i];

		if (q->margin < 0.0)
			continue;
		s += hypot(q->px[0] - t->params.model.u0, q->px[1] - t->params.model.v0);
		n++;
	}
	return n > 0 ? s / n : -1.0;
}

/* Image azimuth of line j of a render's truth (its visible points about (u0, v0)). */
static double truth_line_azimuth(const struct catacal_truth *t, int j)
{
	double sx = 0.0, sy = 0.0;
	int i, nh = t->pattern.horizontal_lines;

	for (i = 0; i < nh; i++) {
		const struct catacal_truth_point *q = &t->points[j * nh + i];

		if (q->margin < 0.0)
			continue;
		sx += q->px[0] - t->params.model.u0;
		sy += q->px[1] - t->params.model.v0;
	}
	return atan2(sy, sx);
}

/*
 * Beyond the band's edge the image is as dark as the ink (a black room, a dark tube above
 * the strip, the mount right at the edge). Such an image cannot tell the band's edge from
 * the mirror's rim cutting the band, so the top circle cannot be told: the detection must
 * fail cleanly (or label right), never label wrong. With the surroundings a little lighter
 * than the ink (a dim room, 40 % of the way to the paper) the lines' end is the band's edge:
 * detected, every label right. Over pattern offsets, turns and noise.
 */
START_TEST(t_match_dark_beyond)
{
	struct catacal_detect_result *r = malloc(sizeof *r);
	struct catacal_point *pts = calloc(CATACAL_DETECT_MAX_POINTS, sizeof *pts);
	int c, ncases = 8, refused = 0, detected = 0;

	for (c = 0; c < ncases; c++) {
		struct dscene s;
		struct catacal_image img;
		struct catacal_truth t;
		struct eval_stats st;
		char buf[400];
		int rc, dim = c >= ncases / 2;

		dscene_default(&s);
		s.m.psi = 0.3 + 1.1 * c;
		s.o.background = dim ? s.o.ink + 0.4 * (s.o.paper - s.o.ink) : s.o.mount;
		if (c % 4 == 1) {
			s.m.dx = 0.0;
			s.m.dy = 0.0;
		} else if (c % 4 == 2) {
			s.m.dx = -1.5;
			s.m.dy = 1.0;
		} else if (c % 4 == 3) {
			s.o.noise_sigma = 6.0;
			s.o.blur_sigma_px = 1.2;
		}
		ck_assert_int_eq(dscene_make(&s, &img, &t), CATACAL_OK);
		rc = detect_eval(&img, &s.pat, &t, r, pts, &st, buf, sizeof buf);
		printf("  %s beyond %d: %s; %d of %d visible, %d wrong\n", dim ? "dim" : "dark", c, buf,
		       st.matched, st.nvisible, st.wrong);
		if (rc == CATACAL_OK) {
			ck_assert_msg(st.wrong == 0, "case %d: %d wrong", c, st.wrong);
			detected++;
		} else {
			ck_assert_int_eq(rc, CATACAL_E_DETECT_BORDER);
			ck_assert_int_eq(r->npoints, 0);
			refused++;
		}
		if (dim) {
			ck_assert_msg(rc == CATACAL_OK, "case %d: %s", c, buf);
			ck_assert_int_ge(st.matched, st.nvisible / 2);
		}
		catacal_truth_free(&t);
		catacal_image_free(&img);
	}
	printf("dark or dim beyond the band: %d detected, %d refused, 0 wrong labels\n", detected,
	       refused);
	free(pts);
	free(r);
}
END_TEST

/*
 * The mirror's rim cuts the band anywhere from just outside circle 1 to beyond the band's
 * edge (the mount beyond it is as dark as the ink). Where the rim hides the top circle, the
 * largest circle seen is circle 1, and its gap to the rim may look like a top circle's
 * margin: no label may ever be wrong (fail, or label right); where the rim lies beyond the
 * top circle, the detection should succeed.
 */
START_TEST(t_match_rim_scan)
{
	struct catacal_detect_result *r = malloc(sizeof *r);
	struct catacal_point *pts = calloc(CATACAL_DETECT_MAX_POINTS, sizeof *pts);
	struct dscene s;
	struct catacal_image img;
	struct catacal_truth t;
	double r0, r1, edge;
	int k, nsteps = 24, failed_hidden = 0, hidden = 0, shown = 0, found_shown = 0, offc;

	for (offc = 0; offc < 2; offc++) {
		dscene_default(&s);
		if (offc) { /* the pattern on the mirror's axis: the rim and the circles concentric */
			s.m.dx = 0.0;
			s.m.dy = 0.0;
		}
		ck_assert_int_eq(dscene_make(&s, &img, &t), CATACAL_OK);
		r0 = truth_circle_radius(&t, 0);
		r1 = truth_circle_radius(&t, 1);
		edge = r0 + 0.9 * (r0 - r1); /* beyond the band's edge */
		catacal_truth_free(&t);
		catacal_image_free(&img);
		for (k = 0; k <= nsteps; k++) {
			struct eval_stats st;
			char buf[400];
			double rim = r1 + 4.0 + (edge - r1 - 4.0) * k / nsteps;
			int rc, top_hidden = rim < r0 + 3.0;

			s.o.rim_radius_px = rim;
			s.o.seed = (uint64_t)(10 + k);
			ck_assert_int_eq(dscene_make(&s, &img, &t), CATACAL_OK);
			rc = detect_eval(&img, &s.pat, &t, r, pts, &st, buf, sizeof buf);
			printf("  rim %6.1f px (circles %.1f, %.1f%s): rc %d, %d wrong, %d right\n", rim,
			       r1, r0, offc ? ", concentric" : "", rc, st.wrong, st.matched);
			if (rc == CATACAL_OK)
				ck_assert_msg(st.wrong == 0, "rim %.1f px: %d wrong labels (%s)", rim,
				              st.wrong, buf);
			else {
				ck_assert(r->detail && r->detail[0]);
				ck_assert_int_eq(r->npoints, 0);
			}
			if (top_hidden) {
				hidden++;
				failed_hidden += rc != CATACAL_OK;
			} else if (rim > r0 + 0.5 * (edge - r0)) {
				shown++;
				found_shown += rc == CATACAL_OK;
			}
			catacal_truth_free(&t);
			catacal_image_free(&img);
		}
	}
	printf("rim scan: top circle hidden %d times, refused %d; rim well beyond the top "
	       "circle %d times, detected %d\n",
	       hidden, failed_hidden, shown, found_shown);
	free(pts);
	free(r);
}
END_TEST

/*
 * A hand-wrapped strip whose ends leave a gap or overlap at the seam: one gap between
 * neighbouring lines is a cell plus the seam (here up to 0.45 of a cell), the others shrink
 * or grow a little. The seam's gap is off the lattice of whole spacings; the ring of lines
 * still closes, so the labels are told: detected, every label right.
 */
START_TEST(t_match_seam)
{
	static const double seam_mm[] = {3.0, -3.0, 4.5, -4.5, 3.5};
	struct catacal_detect_result *r = malloc(sizeof *r);
	struct catacal_point *pts = calloc(CATACAL_DETECT_MAX_POINTS, sizeof *pts);
	int c, ncases = (int)(sizeof seam_mm / sizeof seam_mm[0]);

	for (c = 0; c < ncases; c++) {
		struct dscene s;
		struct catacal_image img;
		struct catacal_truth t;
		struct eval_stats st;
		char buf[400];
		int rc;

		dscene_default(&s);
		s.o.seam_mm = seam_mm[c];
		s.o.seam_azimuth = 0.7 + 1.9 * c;
		if (c == ncases - 1)
			s.pat.heading_mark = CATACAL_HEADING_DOUBLE;
		ck_assert_int_eq(dscene_make(&s, &img, &t), CATACAL_OK);
		rc = detect_eval(&img, &s.pat, &t, r, pts, &st, buf, sizeof buf);
		printf("  seam %+.1f mm%s: %s; %d of %d visible, %d wrong\n", seam_mm[c],
		       s.pat.heading_mark ? " (heading mark)" : "", buf, st.matched, st.nvisible,
		       st.wrong);
		ck_assert_msg(rc == CATACAL_OK, "seam %.1f mm: %s", seam_mm[c], buf);
		ck_assert_msg(st.wrong == 0, "seam %.1f mm: %d wrong", seam_mm[c], st.wrong);
		if (s.pat.heading_mark)
			ck_assert_int_eq(st.shift, 0);
		ck_assert_int_ge(st.matched, st.nvisible / 2);
		catacal_truth_free(&t);
		catacal_image_free(&img);
	}
	free(pts);
	free(r);
}
END_TEST

/*
 * The heading mark with line 0 hidden by an occluder (a support rod on it): the mark, a
 * third of a spacing towards line 1, is still seen, and names line 0 though line 0 is not
 * found; every label right. Mirrored, the strip is reported mirrored. With the mark itself
 * hidden, the failure says the mark is not seen.
 */
START_TEST(t_match_heading_line0_hidden)
{
	static const double psi_deg[] = {0.0, 40.0, 133.0, 260.0};
	struct catacal_detect_result *r = malloc(sizeof *r);
	struct catacal_point *pts = calloc(CATACAL_DETECT_MAX_POINTS, sizeof *pts);
	int c, ncases = (int)(sizeof psi_deg / sizeof psi_deg[0]);

	for (c = 0; c < 2 * ncases; c++) {
		struct dscene s;
		struct catacal_image img;
		struct catacal_truth t;
		struct eval_stats st;
		char buf[400];
		double a0, a1, towards;
		int rc, k, hide_mark = c >= ncases;

		dscene_default(&s);
		s.pat.heading_mark = CATACAL_HEADING_DOUBLE;
		s.m.psi = psi_deg[c % ncases] * (M_PI / 180.0);
		ck_assert_int_eq(dscene_make(&s, &img, &t), CATACAL_OK);
		a0 = truth_line_azimuth(&t, 0);
		a1 = truth_line_azimuth(&t, 1);
		towards = remainder(a1 - a0, 2.0 * M_PI); /* line 0 to line 1, signed */
		catacal_truth_free(&t);
		catacal_image_free(&img);
		s.o.occluders = 1;
		if (!hide_mark) {
			/* over line 0, clear of the mark (a third of the way to line 1) */
			s.o.occluder_azimuth[0] = a0 - 0.1 * towards;
			s.o.occluder_width[0] = 0.4 * fabs(towards);
		} else {
			/* over the mark, clear of lines 0 and 1 */
			s.o.occluder_azimuth[0] = a0 + towards / 3.0;
			s.o.occluder_width[0] = 0.3 * fabs(towards);
		}
		ck_assert_int_eq(dscene_make(&s, &img, &t), CATACAL_OK);
		rc = detect_eval(&img, &s.pat, &t, r, pts, &st, buf, sizeof buf);
		printf("  heading, %s hidden, psi %.0f: %s; %d of %d visible, %d wrong, shift %d\n",
		       hide_mark ? "mark" : "line 0", psi_deg[c % ncases], buf, st.matched,
		       st.nvisible, st.wrong, st.shift);
		if (!hide_mark) {
			ck_assert_msg(rc == CATACAL_OK, "psi %.0f: %s", psi_deg[c % ncases], buf);
			ck_assert_msg(st.wrong == 0 && st.shift == 0, "%d wrong, shift %d", st.wrong,
			              st.shift);
			for (k = 0; k < r->nlines; k++)
				ck_assert_int_ne(r->lines[k].index, 0); /* line 0 was not found */
			for (k = 1; k < r->nlines; k++)
				ck_assert_int_gt(r->lines[k].index, r->lines[k - 1].index);
			for (k = 1; k < r->npoints; k++)
				ck_assert_int_ge(pts[k].line, pts[k - 1].line);
			/* mirrored */
			{
				int x, y;

				for (y = 0; y < img.height; y++) {
					uint8_t *row = img.data + (size_t)y * (size_t)img.stride;

					for (x = 0; x < img.width / 2; x++) {
						uint8_t v = row[x];

						row[x] = row[img.width - 1 - x];
						row[img.width - 1 - x] = v;
					}
				}
			}
			rc = catacal_detect_image(&img, &s.pat, NULL, r, pts, CATACAL_DETECT_MAX_POINTS);
			catacal_detect_describe(r, buf, sizeof buf);
			ck_assert_msg(rc == CATACAL_E_DETECT_MIRRORED, "mirrored: %s", buf);
			ck_assert_int_eq(r->npoints, 0);
		} else {
			ck_assert_msg(rc == CATACAL_E_DETECT_HEADING, "psi %.0f: %s", psi_deg[c % ncases],
			              buf);
			ck_assert_int_eq(r->npoints, 0);
			ck_assert(r->detail && strstr(r->detail, "heading mark"));
		}
		catacal_truth_free(&t);
		catacal_image_free(&img);
	}
	free(pts);
	free(r);
}
END_TEST

Suite *catacal_suite_match(void);
Suite *catacal_suite_match(void)
{
	Suite *s = suite_create("match");
	TCase *tc = tu_tcase("border", 300);

	tcase_add_test(tc, t_match_dark_beyond);
	tcase_add_test(tc, t_match_rim_scan);
	suite_add_tcase(s, tc);
	tc = tu_tcase("lines", 300);
	tcase_add_test(tc, t_match_seam);
	suite_add_tcase(s, tc);
	tc = tu_tcase("heading", 300);
	tcase_add_test(tc, t_match_heading_line0_hidden);
	suite_add_tcase(s, tc);
	return s;
}
