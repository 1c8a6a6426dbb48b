/*
 * Ground-truth files: a render's model, image size and pattern, and the exact pixel of
 * every intersection. The file embeds a `*.params` and a `*.pattern` text; the reader hands
 * each embedded format to its own parser with the other lines blanked out, so their
 * validation and their line numbers in messages are the ones of the whole file.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "catacal/file.h"
#include "catacal/render.h"
#include "host.h"

#define TRUTH_VERSION 2

int catacal_truth_write(const char *path, const struct catacal_truth *t,
                        struct catacal_diag *diag)
{
	char *buf = NULL;
	size_t len = 0;
	FILE *f;
	int rc, k;

	catacal_diag_clear(diag);
	if (!t || !t->points || t->npoints != catacal_pattern_points(&t->pattern))
		return catacal_diag_set(diag, CATACAL_E_INVAL, "%s: no truth to write",
		                        path ? path : "(null)");
	rc = catacal_params_check(&t->params);
	if (rc == CATACAL_OK)
		rc = catacal_pattern_check(&t->pattern);
	if (rc)
		return catacal_diag_set(diag, rc, "%s: refusing to write an invalid truth: %s", path,
		                        catacal_strerror(rc));
	f = open_memstream(&buf, &len);
	if (!f)
		return catacal_diag_set(diag, CATACAL_E_NOMEM, "%s: out of memory", path);
	fprintf(f, "# catacal ground truth: the scene of a render and its exact intersections\n");
	fprintf(f, "catacal_truth = %d\n", TRUTH_VERSION);
	rc = catacal__params_format(f, &t->params);
	if (rc == CATACAL_OK)
		rc = catacal__pattern_format(f, &t->pattern);
	{
		const struct catacal_render_options *o = &t->render;

		fprintf(f, "# the render's geometry (catacal/render.h); all 0: the closed form\n");
		fprintf(f, "render_lens = %.17g %.17g %.17g %.17g\n", o->lens_k1, o->lens_k2,
		        o->lens_p1, o->lens_p2);
		fprintf(f, "render_defocus_rim_px = %.17g\n", o->defocus_rim_px);
		fprintf(f, "render_motion_blur_rad = %.17g\n", o->motion_blur);
		fprintf(f, "render_mirror_c_mm = %.17g\n", o->mirror_c_mm);
		fprintf(f, "render_mirror_tilt_rad = %.17g %.17g\n", o->mirror_tilt,
		        o->mirror_tilt_azimuth);
		fprintf(f, "render_pinhole_offset_mm = %.17g %.17g %.17g\n", o->pinhole_offset_mm[0],
		        o->pinhole_offset_mm[1], o->pinhole_offset_mm[2]);
		fprintf(f, "render_pattern_tilt_rad = %.17g %.17g\n", o->pattern_tilt[0],
		        o->pattern_tilt[1]);
		fprintf(f, "render_helix_pitch_mm = %.17g\n", o->helix_pitch_mm);
		fprintf(f, "render_seam_mm = %.17g %.17g\n", o->seam_mm, o->seam_azimuth);
		fprintf(f, "render_diameter_error_mm = %.17g\n", o->diameter_error_mm);
		fprintf(f, "render_line_width_var = %.17g\n", o->line_width_var);
	}
	fprintf(f, "# %d of %d intersections visible\n", t->nvisible, t->npoints);
	fprintf(f, "# point = line circle X_w Y_w Z_w (mm, the label's) u v (px, where it is seen) "
	           "visible margin (px) Xr Yr Zr (mm, where it really is)\n");
	for (k = 0; k < t->npoints; k++) {
		const struct catacal_truth_point *q = &t->points[k];

		fprintf(f, "point = %d %d %.17g %.17g %.17g %.17g %.17g %d %.17g %.17g %.17g %.17g\n",
		        q->line, q->circle, q->pw[0], q->pw[1], q->pw[2], q->px[0], q->px[1],
		        q->visible, q->margin, q->pr[0], q->pr[1], q->pr[2]);
	}
	if (fclose(f) != 0 || !buf || rc) {
		free(buf);
		return catacal_diag_set(diag, CATACAL_E_NOMEM, "%s: out of memory", path);
	}
	rc = catacal_file_write_atomic(path, buf, len, diag);
	free(buf);
	return rc;
}

/* Blank (with spaces) every line of @p text for which keep(line's key) is false. */
static void keep_lines(char *text, int (*keep)(const char *key))
{
	char *line = text;

	while (*line) {
		char *nl = strchr(line, '\n'), *end = nl ? nl : line + strlen(line), *eq, *k, *ke;
		char key[64];
		size_t kl;

		eq = memchr(line, '=', (size_t)(end - line));
		if (eq && !memchr(line, '#', (size_t)(eq - line))) {
			for (k = line; k < eq && (*k == ' ' || *k == '\t'); k++)
				;
			for (ke = eq; ke > k && (ke[-1] == ' ' || ke[-1] == '\t'); ke--)
				;
			kl = (size_t)(ke - k) < sizeof key - 1 ? (size_t)(ke - k) : sizeof key - 1;
			memcpy(key, k, kl);
			key[kl] = '\0';
			if (!keep(key))
				memset(line, ' ', (size_t)(end - line));
		}
		line = nl ? nl + 1 : end;
	}
}

static int is_params_line(const char *key)
{
	return catacal__params_is_key(key);
}

static int is_pattern_line(const char *key)
{
	return catacal__pattern_is_key(key);
}

static int is_own_line(const char *key)
{
	return !catacal__params_is_key(key) && !catacal__pattern_is_key(key);
}

/* One `render_*` key of a format 2 file into @p o (checked with the options at the end). */
static int render_key(const struct catacal_kv *kv, struct catacal_render_options *o,
                      const char *path, struct catacal_diag *diag)
{
	static const struct {
		const char *key;
		size_t off;
		int n;
	} keys[] = {
#define K(k, f, n) {k, offsetof(struct catacal_render_options, f), n}
		K("render_lens", lens_k1, 4), /* k1 k2 p1 p2 are consecutive */
		K("render_defocus_rim_px", defocus_rim_px, 1),
		K("render_motion_blur_rad", motion_blur, 1),
		K("render_mirror_c_mm", mirror_c_mm, 1),
		K("render_mirror_tilt_rad", mirror_tilt, 2), /* tilt, azimuth */
		K("render_pinhole_offset_mm", pinhole_offset_mm, 3),
		K("render_pattern_tilt_rad", pattern_tilt, 2),
		K("render_helix_pitch_mm", helix_pitch_mm, 1),
		K("render_seam_mm", seam_mm, 2), /* gap, azimuth */
		K("render_diameter_error_mm", diameter_error_mm, 1),
		K("render_line_width_var", line_width_var, 1),
#undef K
	};
	size_t i;

	for (i = 0; i < sizeof keys / sizeof keys[0]; i++) {
		double v[4];
		const char *c;
		char *end;
		int k;

		if (strcmp(kv->key, keys[i].key) != 0)
			continue;
		for (k = 0, c = kv->value; k < keys[i].n; k++, c = end) {
			v[k] = strtod(c, &end);
			if (end == c || !isfinite(v[k]))
				break;
		}
		while (k == keys[i].n && (*c == ' ' || *c == '\t'))
			c++;
		if (k != keys[i].n || *c != '\0')
			return catacal_diag_set(diag, CATACAL_E_PARSE, "%s:%d: %s: expected %d number%s",
			                        path, kv->lineno, kv->key, keys[i].n,
			                        keys[i].n > 1 ? "s" : "");
		memcpy((char *)o + keys[i].off, v, sizeof v[0] * (size_t)keys[i].n);
		return CATACAL_OK;
	}
	return catacal_diag_set(diag, CATACAL_E_KEY, "%s:%d: unknown key '%.40s'", path,
	                        kv->lineno, kv->key);
}

/* The truth's own keys, read into one of these. */
struct truth_read {
	struct catacal_truth *t;
	char *seen; /* per point of the pattern: given */
	int version, n;
};

static int parse_version(const struct catacal_kv *kv, const struct catacal_kv_key *key,
                         void *target, void *user, struct catacal_diag *diag)
{
	(void)key;
	(void)user;
	return catacal_kv_version(kv, "truth", TRUTH_VERSION, &((struct truth_read *)target)->version,
	                          diag);
}

/* point = line circle X Y Z u v visible [margin Xr Yr Zr] (the bracket: version 2) */
static int parse_point(const struct catacal_kv *kv, const struct catacal_kv_key *key,
                       void *target, void *user, struct catacal_diag *diag)
{
	struct truth_read *r = target;
	struct catacal_pattern *pat = &r->t->pattern;
	struct catacal_truth_point q;
	double exp_pw[3];
	int used = 0;

	(void)key;
	(void)user;
	if (r->version == 1) {
		if (sscanf(kv->value, "%d %d %lf %lf %lf %lf %lf %d %n", &q.line, &q.circle, &q.pw[0],
		           &q.pw[1], &q.pw[2], &q.px[0], &q.px[1], &q.visible, &used) != 8)
			used = -1;
		q.margin = q.visible ? 2.0 : -1.0;
		memcpy(q.pr, q.pw, sizeof q.pr);
	} else if (sscanf(kv->value, "%d %d %lf %lf %lf %lf %lf %d %lf %lf %lf %lf %n", &q.line,
	                  &q.circle, &q.pw[0], &q.pw[1], &q.pw[2], &q.px[0], &q.px[1], &q.visible,
	                  &q.margin, &q.pr[0], &q.pr[1], &q.pr[2], &used) != 12) {
		used = -1;
	}
	if (used < 0 || kv->value[used] != '\0' || !isfinite(q.pw[0]) || !isfinite(q.pw[1]) ||
	    !isfinite(q.pw[2]) || !isfinite(q.px[0]) || !isfinite(q.px[1]) ||
	    (q.visible != 0 && q.visible != 1) || !isfinite(q.margin) || !isfinite(q.pr[0]) ||
	    !isfinite(q.pr[1]) || !isfinite(q.pr[2]))
		return catacal_diag_set(diag, CATACAL_E_PARSE,
		                        r->version == 1 ? "%s:%d: expected 'point = line circle X Y Z "
		                                          "u v visible(0/1)'"
		                                        : "%s:%d: expected 'point = line circle X Y Z "
		                                          "u v visible(0/1) margin Xr Yr Zr'",
		                        kv->name, kv->lineno);
	if (catacal_pattern_point(pat, q.line, q.circle, exp_pw) != CATACAL_OK)
		return catacal_diag_set(diag, CATACAL_E_RANGE,
		                        "%s:%d: point (%d, %d) is not on a %dx%d pattern", kv->name,
		                        kv->lineno, q.line, q.circle, pat->vertical_lines,
		                        pat->horizontal_lines);
	if (fabs(exp_pw[0] - q.pw[0]) > 1e-9 * (1 + fabs(exp_pw[0])) ||
	    fabs(exp_pw[1] - q.pw[1]) > 1e-9 * (1 + fabs(exp_pw[1])) ||
	    fabs(exp_pw[2] - q.pw[2]) > 1e-9 * (1 + fabs(exp_pw[2])))
		return catacal_diag_set(diag, CATACAL_E_RANGE,
		                        "%s:%d: point (%d, %d) is not where the pattern puts it",
		                        kv->name, kv->lineno, q.line, q.circle);
	if (r->seen[q.line * pat->horizontal_lines + q.circle]++)
		return catacal_diag_set(diag, CATACAL_E_KEY, "%s:%d: point (%d, %d) given twice",
		                        kv->name, kv->lineno, q.line, q.circle);
	r->t->points[q.line * pat->horizontal_lines + q.circle] = q;
	r->t->nvisible += q.visible;
	r->n++;
	return CATACAL_OK;
}

static const struct catacal_kv_table truth_table;

/* render_* keys (version 2; before the version line: "the first key must be"); anything
 * else is unknown */
static int other_key(const struct catacal_kv *kv, void *target, void *user,
                     struct catacal_diag *diag)
{
	struct truth_read *r = target;

	(void)user;
	if (r->version != 1 && strncmp(kv->key, "render_", 7) == 0)
		return r->version ? render_key(kv, &r->t->render, kv->name, diag)
		                  : catacal_kv_first_key(kv, &truth_table, diag);
	return catacal_diag_set(diag, CATACAL_E_KEY, "%s:%d: unknown key '%.40s'", kv->name,
	                        kv->lineno, kv->key);
}

static const struct catacal_kv_key truth_keys[] = {
	{.name = "catacal_truth", .type = CATACAL_KV_VERSION, .parse = parse_version},
	{.name = "point", .type = CATACAL_KV_CUSTOM, .parse = parse_point,
	 .flags = CATACAL_KV_REPEAT},
};

static const struct catacal_kv_table truth_table = {
	.format = "truth",
	.version = TRUTH_VERSION,
	.keys = truth_keys,
	.nkeys = (int)(sizeof truth_keys / sizeof truth_keys[0]),
	.other = other_key,
	.lookup_first = 1,
};

int catacal_truth_read(const char *path, struct catacal_truth *t, struct catacal_diag *diag)
{
	struct truth_read r;
	char *text = NULL, *copy = NULL;
	size_t len;
	int rc, lines[2];

	catacal_diag_clear(diag);
	if (!t)
		return catacal_diag_set(diag, CATACAL_E_INVAL, "truth: no output");
	memset(t, 0, sizeof *t);
	memset(&r, 0, sizeof r);
	r.t = t;
	catacal_render_options_default(&t->render);
	t->render.width = 0; /* set from the params below */
	rc = catacal_text_read(path, 64u << 20, &text, diag);
	if (rc)
		return rc;
	len = strlen(text);
	copy = malloc(len + 1);
	if (!copy) {
		rc = catacal_diag_set(diag, CATACAL_E_NOMEM, "%s: out of memory", path);
		goto fail;
	}
	/* the embedded formats first, each seeing only its own lines */
	memcpy(copy, text, len + 1);
	keep_lines(copy, is_params_line);
	rc = catacal_params_parse(copy, path, &t->params, diag);
	if (rc)
		goto fail;
	memcpy(copy, text, len + 1);
	keep_lines(copy, is_pattern_line);
	rc = catacal_pattern_parse(copy, path, &t->pattern, diag);
	if (rc)
		goto fail;
	t->npoints = catacal_pattern_points(&t->pattern);
	t->points = calloc((size_t)t->npoints, sizeof *t->points);
	r.seen = calloc((size_t)t->npoints, 1);
	if (!t->points || !r.seen) {
		rc = catacal_diag_set(diag, CATACAL_E_NOMEM, "%s: out of memory", path);
		goto fail;
	}
	/* then the truth's own keys */
	memcpy(copy, text, len + 1);
	keep_lines(copy, is_own_line);
	rc = catacal_kv_read_table(copy, path, &truth_table, &r, NULL, lines, NULL, diag);
	if (rc)
		goto fail;
	if (r.n != t->npoints) {
		rc = catacal_diag_set(diag, CATACAL_E_TRUNCATED, "%s: %d points, the pattern has %d",
		                      path, r.n, t->npoints);
		goto fail;
	}
	t->render.width = t->params.width;
	t->render.height = t->params.height;
	rc = catacal_render_options_check(&t->render, diag);
	if (rc) {
		char msg[CATACAL_DIAG_MAX];

		snprintf(msg, sizeof msg, "%s", diag ? diag->msg : "");
		rc = catacal_diag_set(diag, CATACAL_E_RANGE, "%s: %s", path, msg);
		goto fail;
	}
	free(r.seen);
	free(copy);
	free(text);
	return CATACAL_OK;
fail:
	free(r.seen);
	free(copy);
	free(text);
	catacal_truth_free(t);
	return rc;
}
