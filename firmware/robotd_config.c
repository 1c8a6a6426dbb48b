/*
 * catacal-robotd's configuration file: versioned `key = value` lines read with the host's
 * key-value reader (src/host/host.h), every error with its file and line. The keys are
 * listed in firmware/robotd.conf.example.
 */
#include <errno.h>
#include <limits.h>
#include <math.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>

#include "catacal/file.h"
#include "host.h"
#include "robotd.h"

enum ktype {
	K_VERSION, /* the format version */
	K_STR,	   /* a string into a char array of size hi */
	K_PATH,	   /* a path, resolved against the file's directory */
	K_DEVICE,  /* a V4L2 node or file:PATH */
	K_INT,	   /* an int in [lo, hi] */
	K_DOUBLE,  /* a double in [dlo, dhi] */
	K_BOOL,	   /* yes/no into an int */
	K_SIZE,	   /* WxH */
	K_FORMAT,  /* a grab format */
	K_CONTROL, /* NAME=VALUE, repeatable */
	K_PATTERN, /* the pattern file: read it */
	K_PSI,	   /* linear | triplets */
	K_NOTBOOL, /* yes/no into an int, inverted (paper_only -> refine) */
	K_CENTRE,  /* U,V */
	K_XVAL,	   /* N,M */
	K_BIAS,	   /* as-is | pull-up | pull-down | disable */
	K_ASPECT   /* a pixel aspect ratio or "rim" */
};

struct key {
	const char *name;
	enum ktype type;
	size_t off; /* offset in struct robotd_config */
	int lo, hi;
	double dlo, dhi;
	int required;
};

#define OFF(f) offsetof(struct robotd_config, f)

static const struct key keys[] = {
    {"catacal_robotd", K_VERSION, 0, 1, ROBOTD_CONFIG_VERSION, 0, 0, 1},
    /* camera */
    {"device", K_DEVICE, OFF(device), 0, 0, 0, 0, 1},
    {"size", K_SIZE, 0, 0, 0, 0, 0, 0},
    {"format", K_FORMAT, 0, 0, 0, 0, 0, 0},
    {"skip", K_INT, OFF(grab.skip), 0, 10000, 0, 0, 0},
    {"average", K_INT, OFF(average), 1, CATACAL_GRAB_MAX_AVERAGE, 0, 0, 0},
    {"timeout_s", K_DOUBLE, OFF(grab.timeout_s), 0, 0, 0.001, 3600, 0},
    {"buffers", K_INT, OFF(grab.buffers), 2, 32, 0, 0, 0},
    {"control", K_CONTROL, 0, 0, 0, 0, 0, 0},
    /* calibration */
    {"pattern", K_PATTERN, OFF(pattern_path), 0, 0, 0, 0, 1},
    {"aspect", K_ASPECT, OFF(chain.aspect), 0, 0, 0.5, 2, 0},
    {"centre", K_CENTRE, 0, 0, 0, 0, 0, 0},
    {"psi", K_PSI, 0, 0, 0, 0, 0, 0},
    {"paper_only", K_NOTBOOL, OFF(chain.refine), 0, 0, 0, 0, 0},
    {"huber_px", K_DOUBLE, OFF(chain.huber), 0, 0, 0, 100, 0},
    {"crossval", K_XVAL, 0, 0, 0, 0, 0, 0},
    {"jackknife", K_BOOL, OFF(chain.jackknife), 0, 0, 0, 0, 0},
    {"seed", K_INT, 0, 0, 2147483647, 0, 0, 0},
    /* acceptance */
    {"min_points", K_INT, OFF(min_points), 1, 100000, 0, 0, 0},
    {"max_rms_px", K_DOUBLE, OFF(max_rms_px), 0, 0, 1e-6, 100, 0},
    {"max_error_px", K_DOUBLE, OFF(max_error_px), 0, 0, 1e-6, 1000, 0},
    {"max_crossval_px", K_DOUBLE, OFF(max_crossval_px), 0, 0, 0, 1000, 0},
    /* button and LED */
    {"button_chip", K_STR, OFF(button_chip), 0, sizeof(((struct robotd_config *)0)->button_chip), 0,
     0, 0},
    {"button_line", K_INT, OFF(gpio.button_line), -1, 65535, 0, 0, 0},
    {"button_active_low", K_BOOL, OFF(gpio.button_active_low), 0, 0, 0, 0, 0},
    {"button_bias", K_BIAS, 0, 0, 0, 0, 0, 0},
    {"led_chip", K_STR, OFF(led_chip), 0, sizeof(((struct robotd_config *)0)->led_chip), 0, 0, 0},
    {"led_line", K_INT, OFF(gpio.led_line), -1, 65535, 0, 0, 0},
    {"led_active_low", K_BOOL, OFF(gpio.led_active_low), 0, 0, 0, 0, 0},
    {"debounce_ms", K_INT, OFF(gpio.button.debounce_ms), 1, 1000, 0, 0, 0},
    {"long_press_ms", K_INT, OFF(gpio.button.long_press_ms), 0, 60000, 0, 0, 0},
    {"poll_ms", K_INT, OFF(gpio.poll_ms), 1, 100, 0, 0, 0},
    {"result_s", K_INT, OFF(result_s), 1, 3600, 0, 0, 0},
    /* install */
    {"install_dir", K_PATH, OFF(install_dir), 0, 0, 0, 0, 1},
    {"save_capture", K_BOOL, OFF(save_capture), 0, 0, 0, 0, 0},
};

#define NKEYS ((int)(sizeof keys / sizeof keys[0]))

static int find_key(const char *name)
{
	int i;

	for (i = 0; i < NKEYS; i++)
		if (strcmp(keys[i].name, name) == 0)
			return i;
	return -1;
}

static void defaults(struct robotd_config *c)
{
	memset(c, 0, sizeof *c);
	catacal_grab_options_default(&c->grab);
	c->grab.skip = 10; /* the camera is opened for each calibration: let exposure settle */
	c->average = 8;
	catacal_pattern_default(&c->pattern);
	catacal_chain_options_default(&c->chain);
	c->min_points = 30;
	c->max_rms_px = 0.5;
	c->max_error_px = 3.0;
	c->max_crossval_px = 0.0;
	catacal_gpio_options_default(&c->gpio);
	c->gpio.button_chip = c->gpio.led_chip = NULL;
	c->gpio.consumer = NULL;
	strcpy(c->button_chip, "gpiochip0");
	strcpy(c->led_chip, "gpiochip0");
	c->result_s = 15;
	c->save_capture = 1;
}

void robotd_config_gpio(const struct robotd_config *c, struct catacal_gpio_options *o)
{
	*o = c->gpio;
	o->button_chip = c->button_chip;
	o->led_chip = c->led_chip;
	o->consumer = "catacal-robotd";
}

int robotd_config_has_gpio(const struct robotd_config *c)
{
	return c->gpio.button_line >= 0 || c->gpio.led_line >= 0;
}

/* ---- values ------------------------------------------------------------------------------- */

static int parse_bool(const struct catacal_kv *kv, int *out, struct catacal_diag *diag)
{
	static const char *const on[] = {"yes", "on", "true", "1"};
	static const char *const off[] = {"no", "off", "false", "0"};
	int i;

	for (i = 0; i < 4; i++) {
		if (strcasecmp(kv->value, on[i]) == 0) {
			*out = 1;
			return CATACAL_OK;
		}
		if (strcasecmp(kv->value, off[i]) == 0) {
			*out = 0;
			return CATACAL_OK;
		}
	}
	return catacal_diag_set(diag, CATACAL_E_PARSE, "%s:%d: %s = '%.40s': not yes or no",
				kv->name, kv->lineno, kv->key, kv->value);
}

static int copy_str(const struct catacal_kv *kv, char *dst, size_t size, struct catacal_diag *diag)
{
	size_t n = strlen(kv->value);

	if (n == 0)
		return catacal_diag_set(diag, CATACAL_E_PARSE, "%s:%d: %s: empty value", kv->name,
					kv->lineno, kv->key);
	if (n >= size)
		return catacal_diag_set(diag, CATACAL_E_RANGE,
					"%s:%d: %s: longer than %zu characters", kv->name,
					kv->lineno, kv->key, size - 1);
	memcpy(dst, kv->value, n + 1);
	return CATACAL_OK;
}

/* @p value, relative to @p base unless absolute, into @p dst. */
static int resolve(const struct catacal_kv *kv, const char *value, const char *base, char *dst,
		   struct catacal_diag *diag)
{
	int n;

	if (!*value)
		return catacal_diag_set(diag, CATACAL_E_PARSE, "%s:%d: %s: empty path", kv->name,
					kv->lineno, kv->key);
	if (value[0] == '/' || !base || !*base)
		n = snprintf(dst, ROBOTD_PATH_MAX, "%s", value);
	else
		n = snprintf(dst, ROBOTD_PATH_MAX, "%s/%s", base, value);
	if (n < 0 || n >= ROBOTD_PATH_MAX)
		return catacal_diag_set(diag, CATACAL_E_RANGE,
					"%s:%d: %s: the path is longer than %d characters",
					kv->name, kv->lineno, kv->key, ROBOTD_PATH_MAX - 1);
	return CATACAL_OK;
}

static int parse_pair(const struct catacal_kv *kv, char sep, double v[2], struct catacal_diag *diag)
{
	char *end;
	const char *s = kv->value;

	errno = 0;
	v[0] = strtod(s, &end);
	if (end == s || *end != sep)
		goto bad;
	s = end + 1;
	v[1] = strtod(s, &end);
	if (end == s || *end || errno == ERANGE || !isfinite(v[0]) || !isfinite(v[1]))
		goto bad;
	return CATACAL_OK;
bad:
	return catacal_diag_set(diag, CATACAL_E_PARSE, "%s:%d: %s = '%.40s': expected A%cB",
				kv->name, kv->lineno, kv->key, kv->value, sep);
}

/* One key of the table. */
static int set_key(struct robotd_config *c, const struct key *k, const struct catacal_kv *kv,
		   const char *base, struct catacal_diag *diag)
{
	char *field = (char *)c + k->off;
	double v[2], x;
	int rc, i;

	switch (k->type) {
	case K_VERSION:
		return catacal_kv_version(kv, "catacal-robotd configuration", ROBOTD_CONFIG_VERSION,
					  &i, diag);
	case K_STR: return copy_str(kv, field, (size_t)k->hi, diag);
	case K_PATH: return resolve(kv, kv->value, base, field, diag);
	case K_DEVICE:
		if (strncmp(kv->value, "file:", 5) == 0) {
			c->file_source = 1;
			return resolve(kv, kv->value + 5, base, c->device, diag);
		}
		c->file_source = 0;
		return copy_str(kv, c->device, sizeof c->device, diag);
	case K_INT:
		if (strcmp(k->name, "seed") == 0) {
			rc = catacal_kv_int(kv, k->lo, k->hi, &i, diag);
			c->chain.seed = (unsigned long)i;
			return rc;
		}
		return catacal_kv_int(kv, k->lo, k->hi, (int *)(void *)field, diag);
	case K_ASPECT:
		if (strcmp(kv->value, "rim") == 0) {
			c->chain.aspect_rim = 1;
			return CATACAL_OK;
		}
		c->chain.aspect_rim = 0;
		/* fall through - a number */
	case K_DOUBLE:
		rc = catacal_kv_double(kv, &x, diag);
		if (rc)
			return rc;
		if (x < k->dlo || x > k->dhi)
			return catacal_diag_set(diag, CATACAL_E_RANGE,
						"%s:%d: %s = %s: must be %g .. %g%s", kv->name,
						kv->lineno, kv->key, kv->value, k->dlo, k->dhi,
						k->type == K_ASPECT ? " (or rim)" : "");
		*(double *)(void *)field = x;
		return CATACAL_OK;
	case K_BOOL: return parse_bool(kv, (int *)(void *)field, diag);
	case K_NOTBOOL:
		rc = parse_bool(kv, &i, diag);
		if (rc)
			return rc; /* i is not set: leave the field as it was */
		*(int *)(void *)field = !i;
		return CATACAL_OK;
	case K_SIZE:
		if (parse_pair(kv, 'x', v, diag))
			return CATACAL_E_PARSE;
		if (v[0] != floor(v[0]) || v[1] != floor(v[1]) || v[0] < 2 || v[1] < 2 ||
		    v[0] > CATACAL_LUT_MAX_SRC_DIM || v[1] > CATACAL_LUT_MAX_SRC_DIM)
			return catacal_diag_set(
			    diag, CATACAL_E_RANGE,
			    "%s:%d: size = %s: sides must be whole pixels, 2 .. %d", kv->name,
			    kv->lineno, kv->value, CATACAL_LUT_MAX_SRC_DIM);
		c->grab.width = (int)v[0];
		c->grab.height = (int)v[1];
		return CATACAL_OK;
	case K_FORMAT:
		if (catacal_grab_format_parse(kv->value, &c->grab.format))
			return catacal_diag_set(
			    diag, CATACAL_E_PARSE,
			    "%s:%d: format = '%.40s': not auto, grey, yuyv, rgb or "
			    "mjpeg",
			    kv->name, kv->lineno, kv->value);
		return CATACAL_OK;
	case K_CONTROL: {
		const char *eq = strchr(kv->value, '=');
		size_t nlen = eq ? (size_t)(eq - kv->value) : 0;

		if (c->ncontrols == ROBOTD_MAX_CONTROLS)
			return catacal_diag_set(diag, CATACAL_E_RANGE,
						"%s:%d: more than %d controls", kv->name,
						kv->lineno, ROBOTD_MAX_CONTROLS);
		if (!eq || nlen == 0 || !eq[1])
			return catacal_diag_set(diag, CATACAL_E_PARSE,
						"%s:%d: control = '%.40s': expected NAME=VALUE "
						"(e.g. auto_exposure=off)",
						kv->name, kv->lineno, kv->value);
		if (nlen >= sizeof c->control_name[0] ||
		    strlen(eq + 1) >= sizeof c->control_value[0])
			return catacal_diag_set(diag, CATACAL_E_RANGE, "%s:%d: control: too long",
						kv->name, kv->lineno);
		memcpy(c->control_name[c->ncontrols], kv->value, nlen);
		c->control_name[c->ncontrols][nlen] = '\0';
		strcpy(c->control_value[c->ncontrols], eq + 1);
		c->ncontrols++;
		return CATACAL_OK;
	}
	case K_PATTERN: {
		struct catacal_diag d;

		rc = resolve(kv, kv->value, base, c->pattern_path, diag);
		if (rc)
			return rc;
		rc = catacal_pattern_read(c->pattern_path, &c->pattern, &d);
		if (rc)
			return catacal_diag_set(diag, rc, "%s:%d: pattern: %s", kv->name,
						kv->lineno, d.msg);
		return CATACAL_OK;
	}
	case K_PSI:
		if (strcmp(kv->value, "linear") == 0)
			c->chain.psi_method = CATACAL_CALIB_PSI_LINEAR;
		else if (strcmp(kv->value, "triplets") == 0)
			c->chain.psi_method = CATACAL_CALIB_PSI_TRIPLETS;
		else
			return catacal_diag_set(diag, CATACAL_E_PARSE,
						"%s:%d: psi = '%.40s': not linear or triplets",
						kv->name, kv->lineno, kv->value);
		return CATACAL_OK;
	case K_CENTRE:
		if (parse_pair(kv, ',', c->chain.centre, diag))
			return CATACAL_E_PARSE;
		c->chain.has_centre = 1;
		return CATACAL_OK;
	case K_XVAL:
		if (parse_pair(kv, ',', v, diag))
			return CATACAL_E_PARSE;
		if (v[0] != floor(v[0]) || v[1] != floor(v[1]) || v[0] < CATACAL_SOLVE_MIN_POINTS ||
		    v[0] > 100000 || v[1] < 0 || v[1] > 100000)
			return catacal_diag_set(
			    diag, CATACAL_E_RANGE,
			    "%s:%d: crossval = %s: expected N,M with N >= %d and 0 <= "
			    "M <= 100000 (M = 0: off)",
			    kv->name, kv->lineno, kv->value, CATACAL_SOLVE_MIN_POINTS);
		c->chain.xval_points = (int)v[0];
		c->chain.xval_reps = (int)v[1];
		return CATACAL_OK;
	case K_BIAS: {
		static const char *const names[] = {"as-is", "pull-up", "pull-down", "disable"};

		for (i = 0; i < 4; i++)
			if (strcmp(kv->value, names[i]) == 0) {
				c->gpio.button_bias = CATACAL_GPIO_BIAS_AS_IS + i;
				return CATACAL_OK;
			}
		return catacal_diag_set(
		    diag, CATACAL_E_PARSE,
		    "%s:%d: button_bias = '%.40s': not as-is, pull-up, pull-down "
		    "or disable",
		    kv->name, kv->lineno, kv->value);
	}
	}
	return CATACAL_E_INVAL;
}

/* ---- views ---------------------------------------------------------------------------------- */

static int valid_label(const char *s, size_t n)
{
	size_t i;

	if (n == 0 || n >= ROBOTD_LABEL_MAX)
		return 0;
	for (i = 0; i < n; i++)
		if (!((s[i] >= 'a' && s[i] <= 'z') || (s[i] >= '0' && s[i] <= '9') || s[i] == '_' ||
		      s[i] == '-'))
			return 0;
	return 1;
}

/* view.LABEL = KIND or view.LABEL.OPTION = VALUE; @p seen: per view, the option lines. */
static int set_view(struct robotd_config *c, const struct catacal_kv *kv,
		    int seen[ROBOTD_MAX_VIEWS][CATACAL_VIEW_OPT_COUNT], struct catacal_diag *diag)
{
	const char *label = kv->key + 5, *dot = strchr(label, '.');
	size_t n = dot ? (size_t)(dot - label) : strlen(label);
	struct robotd_view *v = NULL;
	struct catacal_diag vd;
	int i, id;

	if (!valid_label(label, n))
		return catacal_diag_set(
		    diag, CATACAL_E_KEY,
		    "%s:%d: '%.60s': a view label is 1 .. %d of a-z, 0-9, _ and - "
		    "(view.LABEL = KIND)",
		    kv->name, kv->lineno, kv->key, ROBOTD_LABEL_MAX - 1);
	for (i = 0; i < c->nviews; i++)
		if (strlen(c->views[i].label) == n && strncmp(c->views[i].label, label, n) == 0)
			v = &c->views[i];
	if (!dot) {
		if (v)
			return catacal_diag_set(
			    diag, CATACAL_E_KEY,
			    "%s:%d: view '%s' declared twice (first on line %d)", kv->name,
			    kv->lineno, v->label, v->line);
		if (c->nviews == ROBOTD_MAX_VIEWS)
			return catacal_diag_set(diag, CATACAL_E_RANGE, "%s:%d: more than %d views",
						kv->name, kv->lineno, ROBOTD_MAX_VIEWS);
		v = &c->views[c->nviews];
		memset(v, 0, sizeof *v);
		if (catacal_view_kind_parse(kv->value, &v->view))
			return catacal_diag_set(diag, CATACAL_E_PARSE,
						"%s:%d: %s = '%.40s': not a view (pano, equirect, "
						"perspective or ground)",
						kv->name, kv->lineno, kv->key, kv->value);
		memcpy(v->label, label, n);
		v->label[n] = '\0';
		v->line = kv->lineno;
		catacal_lut_source_default(&v->src, 2, 2); /* the size is the capture's */
		c->nviews++;
		return CATACAL_OK;
	}
	if (!v)
		return catacal_diag_set(diag, CATACAL_E_KEY,
					"%s:%d: %s: view '%.*s' is not declared: put 'view.%.*s = "
					"KIND' before its options",
					kv->name, kv->lineno, kv->key, (int)n, label, (int)n,
					label);
	id = catacal_view_option_find(dot + 1);
	if (id < 0)
		return catacal_diag_set(
		    diag, CATACAL_E_KEY,
		    "%s:%d: %s: '%.40s' is not a view option (catacal-lut --help "
		    "lists them)",
		    kv->name, kv->lineno, kv->key, dot + 1);
	i = (int)(v - c->views);
	if (seen[i][id])
		return catacal_diag_set(diag, CATACAL_E_KEY,
					"%s:%d: '%s' given twice (first on line %d)", kv->name,
					kv->lineno, kv->key, seen[i][id]);
	seen[i][id] = kv->lineno;
	if (catacal_view_option_set(&v->view, &v->src, id, kv->value, &vd))
		return catacal_diag_set(diag, CATACAL_E_RANGE, "%s:%d: %s = %.40s: %s", kv->name,
					kv->lineno, kv->key, kv->value, vd.msg);
	return CATACAL_OK;
}

/* ---- the file ---------------------------------------------------------------------------------
 */

/* The later of two lines given (0: not given), for messages about a pair of keys. */
static int later(int a, int b)
{
	return a > b ? a : b;
}

int robotd_config_parse(const char *text, const char *name, const char *base_dir,
			struct robotd_config *c, struct catacal_diag *diag)
{
	int seen_views[ROBOTD_MAX_VIEWS][CATACAL_VIEW_OPT_COUNT];
	struct catacal_kv kv;
	struct catacal_gpio_options go;
	struct catacal_diag d;
	int lines[NKEYS] = {0};
	char *copy;
	int rc, k, i, first = 1;

	catacal_diag_clear(diag);
	name = name ? name : "(config)";
	defaults(c);
	snprintf(c->path, sizeof c->path, "%s", name);
	memset(seen_views, 0, sizeof seen_views);
	copy = strdup(text ? text : "");
	if (!copy)
		return catacal_diag_set(diag, CATACAL_E_NOMEM, "%s: out of memory", name);
	catacal_kv_begin(&kv, copy, name);
	while ((rc = catacal_kv_next(&kv, diag)) == 1) {
		if (first && strcmp(kv.key, "catacal_robotd") != 0) {
			rc = catacal_diag_set(diag, CATACAL_E_VERSION,
					      "%s:%d: the first key must be 'catacal_robotd = %d'",
					      name, kv.lineno, ROBOTD_CONFIG_VERSION);
			goto out;
		}
		first = 0;
		if (strncmp(kv.key, "view.", 5) == 0) {
			rc = set_view(c, &kv, seen_views, diag);
			if (rc)
				goto out;
			continue;
		}
		k = find_key(kv.key);
		if (k < 0) {
			rc = catacal_diag_set(diag, CATACAL_E_KEY, "%s:%d: unknown key '%.40s'",
					      name, kv.lineno, kv.key);
			goto out;
		}
		if (lines[k] && keys[k].type != K_CONTROL) {
			rc = catacal_diag_set(diag, CATACAL_E_KEY,
					      "%s:%d: '%s' given twice (first on line %d)", name,
					      kv.lineno, kv.key, lines[k]);
			goto out;
		}
		lines[k] = kv.lineno;
		rc = set_key(c, &keys[k], &kv, base_dir, diag);
		if (rc)
			goto out;
	}
	if (rc < 0)
		goto out;
	rc = CATACAL_OK;
	if (first) {
		rc = catacal_diag_set(diag, CATACAL_E_VERSION, "%s: no 'catacal_robotd = %d' line",
				      name, ROBOTD_CONFIG_VERSION);
		goto out;
	}
	for (k = 0; k < NKEYS; k++)
		if (keys[k].required && !lines[k]) {
			rc = catacal_diag_set(diag, CATACAL_E_KEY, "%s: missing key '%s'", name,
					      keys[k].name);
			goto out;
		}

	/* what single lines cannot tell: pairs of keys, views as a whole */
	if (c->gpio.button.long_press_ms != 0 &&
	    c->gpio.button.long_press_ms <= c->gpio.button.debounce_ms) {
		rc = catacal_diag_set(
		    diag, CATACAL_E_RANGE,
		    "%s:%d: long_press_ms = %d must be above debounce_ms = %d (or 0: "
		    "no long presses)",
		    name, later(lines[find_key("long_press_ms")], lines[find_key("debounce_ms")]),
		    c->gpio.button.long_press_ms, c->gpio.button.debounce_ms);
		goto out;
	}
	robotd_config_gpio(c, &go);
	if (robotd_config_has_gpio(c) && catacal_gpio_options_check(&go, &d)) {
		rc = catacal_diag_set(
		    diag, CATACAL_E_RANGE, "%s:%d: %s", name,
		    later(lines[find_key("button_line")], lines[find_key("led_line")]), d.msg);
		goto out;
	}
	for (i = 0; i < c->nviews; i++) {
		struct robotd_view *v = &c->views[i];

		if (catacal_view_check(&v->view)) {
			rc = catacal_diag_set(
			    diag, CATACAL_E_RANGE,
			    "%s:%d: view '%s' (%s): an option is out of range (%s)", name, v->line,
			    v->label, catacal_view_kind_name(v->view.kind), catacal_view_option_ranges());
			goto out;
		}
		if (v->src.rim_radius_px < 0 || v->src.disc_radius_px < 0 ||
		    (v->src.rim_radius_px > 0 && v->src.rim_radius_px <= v->src.disc_radius_px)) {
			rc = catacal_diag_set(
			    diag, CATACAL_E_RANGE,
			    "%s:%d: view '%s': rim %g px, disc %g px: radii are >= 0 and "
			    "the rim beyond the disc",
			    name, v->line, v->label, v->src.rim_radius_px, v->src.disc_radius_px);
			goto out;
		}
	}
out:
	free(copy);
	return rc;
}

int robotd_config_read(const char *path, struct robotd_config *c, struct catacal_diag *diag)
{
	char base[ROBOTD_PATH_MAX], *slash;
	char *text;
	int rc;

	catacal_diag_clear(diag);
	rc = catacal_text_read(path, 1 << 20, &text, diag);
	if (rc)
		return rc;
	snprintf(base, sizeof base, "%s", path);
	slash = strrchr(base, '/');
	if (slash == base)
		base[1] = '\0';
	else if (slash)
		*slash = '\0';
	else
		strcpy(base, ".");
	rc = robotd_config_parse(text, path, base, c, diag);
	free(text);
	return rc;
}
