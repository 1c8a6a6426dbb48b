/*
 * catacal-robotd's configuration file: versioned `key = value` lines read with the host's
 * table-driven reader (catacal_kv_read_table(), src/host/host.h), every error with its file
 * and line. The keys are listed in firmware/robotd.conf.example.
 */
#include <errno.h>
#include <limits.h>
#include <math.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "catacal/file.h"
#include "catacal/text.h"
#include "catacal/robotd.h"

/* The largest configuration file read. */
#define CONFIG_MAX_BYTES (1u << 20)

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

/* What the key parsers need besides the configuration. */
struct parse_ctx {
	const char *base; /* the file's folder: relative paths are resolved against it */
	int (*seen_views)[CATACAL_VIEW_OPT_COUNT]; /* per view, the line of each option */
};

/* a path, resolved against the file's folder, into the char array at the key's offset */
static int parse_path(const struct catacal_kv *kv, const struct catacal_kv_key *key,
		      void *target, void *user, struct catacal_diag *diag)
{
	const struct parse_ctx *x = user;

	return resolve(kv, kv->value, x->base, (char *)target + key->offset, diag);
}

/* a V4L2 node or file:PATH */
static int parse_device(const struct catacal_kv *kv, const struct catacal_kv_key *key,
		        void *target, void *user, struct catacal_diag *diag)
{
	struct robotd_config *c = target;
	const struct parse_ctx *x = user;

	(void)key;
	if (strncmp(kv->value, "file:", 5) == 0) {
		c->file_source = 1;
		return resolve(kv, kv->value + 5, x->base, c->device, diag);
	}
	c->file_source = 0;
	return catacal_kv_string(kv, c->device, sizeof c->device, diag);
}

/* 0 .. 2147483647 into the chain's unsigned long */
static int parse_seed(const struct catacal_kv *kv, const struct catacal_kv_key *key,
		      void *target, void *user, struct catacal_diag *diag)
{
	struct robotd_config *c = target;
	int i, rc = catacal_kv_int(kv, (int)key->lo, (int)key->hi, &i, diag);

	(void)user;
	if (rc == CATACAL_OK)
		c->chain.seed = (unsigned long)i;
	return rc;
}

/* a pixel aspect ratio in the key's range, or "rim" (measure it) */
static int parse_aspect(const struct catacal_kv *kv, const struct catacal_kv_key *key,
		        void *target, void *user, struct catacal_diag *diag)
{
	struct robotd_config *c = target;

	(void)user;
	if (strcmp(kv->value, "rim") == 0) {
		c->chain.aspect_rim = 1;
		return CATACAL_OK;
	}
	c->chain.aspect_rim = 0;
	return catacal_kv_double_in(kv, key, &c->chain.aspect, diag);
}

/* yes/no into an int, inverted (paper_only -> refine) */
static int parse_not_bool(const struct catacal_kv *kv, const struct catacal_kv_key *key,
		          void *target, void *user, struct catacal_diag *diag)
{
	int i, rc = catacal_kv_bool(kv, &i, diag);

	(void)user;
	if (rc)
		return rc; /* i is not set: leave the field as it was */
	*(int *)(void *)((char *)target + key->offset) = !i;
	return CATACAL_OK;
}

/* WxH */
static int parse_size(const struct catacal_kv *kv, const struct catacal_kv_key *key,
		      void *target, void *user, struct catacal_diag *diag)
{
	struct robotd_config *c = target;
	double v[2];

	(void)key;
	(void)user;
	if (parse_pair(kv, 'x', v, diag))
		return CATACAL_E_PARSE;
	if (v[0] != floor(v[0]) || v[1] != floor(v[1]) || v[0] < 2 || v[1] < 2 ||
	    v[0] > CATACAL_LUT_MAX_SRC_DIM || v[1] > CATACAL_LUT_MAX_SRC_DIM)
		return catacal_diag_set(diag, CATACAL_E_RANGE,
					"%s:%d: size = %s: sides must be whole pixels, 2 .. %d",
					kv->name, kv->lineno, kv->value, CATACAL_LUT_MAX_SRC_DIM);
	c->grab.width = (int)v[0];
	c->grab.height = (int)v[1];
	return CATACAL_OK;
}

/* a grab format */
static int parse_format(const struct catacal_kv *kv, const struct catacal_kv_key *key,
		        void *target, void *user, struct catacal_diag *diag)
{
	struct robotd_config *c = target;

	(void)key;
	(void)user;
	if (catacal_grab_format_parse(kv->value, &c->grab.format))
		return catacal_diag_set(diag, CATACAL_E_PARSE,
					"%s:%d: format = '%.40s': not auto, grey, yuyv, rgb or mjpeg",
					kv->name, kv->lineno, kv->value);
	return CATACAL_OK;
}

/* NAME=VALUE, repeatable */
static int parse_control(const struct catacal_kv *kv, const struct catacal_kv_key *key,
		         void *target, void *user, struct catacal_diag *diag)
{
	struct robotd_config *c = target;
	const char *eq = strchr(kv->value, '=');
	size_t nlen = eq ? (size_t)(eq - kv->value) : 0;

	(void)key;
	(void)user;
	if (c->ncontrols == ROBOTD_MAX_CONTROLS)
		return catacal_diag_set(diag, CATACAL_E_RANGE, "%s:%d: more than %d controls",
					kv->name, kv->lineno, ROBOTD_MAX_CONTROLS);
	if (!eq || nlen == 0 || !eq[1])
		return catacal_diag_set(diag, CATACAL_E_PARSE,
					"%s:%d: control = '%.40s': expected NAME=VALUE "
					"(e.g. auto_exposure=off)",
					kv->name, kv->lineno, kv->value);
	if (nlen >= sizeof c->control_name[0] || strlen(eq + 1) >= sizeof c->control_value[0])
		return catacal_diag_set(diag, CATACAL_E_RANGE, "%s:%d: control: too long",
					kv->name, kv->lineno);
	memcpy(c->control_name[c->ncontrols], kv->value, nlen);
	c->control_name[c->ncontrols][nlen] = '\0';
	strcpy(c->control_value[c->ncontrols], eq + 1);
	c->ncontrols++;
	return CATACAL_OK;
}

/* the pattern file: resolve it and read it */
static int parse_pattern(const struct catacal_kv *kv, const struct catacal_kv_key *key,
		         void *target, void *user, struct catacal_diag *diag)
{
	struct robotd_config *c = target;
	const struct parse_ctx *x = user;
	struct catacal_diag d;
	int rc;

	(void)key;
	rc = resolve(kv, kv->value, x->base, c->pattern_path, diag);
	if (rc)
		return rc;
	rc = catacal_pattern_read(c->pattern_path, &c->pattern, &d);
	if (rc)
		return catacal_diag_set(diag, rc, "%s:%d: pattern: %s", kv->name, kv->lineno,
					d.msg);
	return CATACAL_OK;
}

/* linear | triplets */
static int parse_psi(const struct catacal_kv *kv, const struct catacal_kv_key *key,
		     void *target, void *user, struct catacal_diag *diag)
{
	struct robotd_config *c = target;

	(void)key;
	(void)user;
	if (strcmp(kv->value, "linear") == 0)
		c->chain.psi_method = CATACAL_CALIB_PSI_LINEAR;
	else if (strcmp(kv->value, "triplets") == 0)
		c->chain.psi_method = CATACAL_CALIB_PSI_TRIPLETS;
	else
		return catacal_diag_set(diag, CATACAL_E_PARSE,
					"%s:%d: psi = '%.40s': not linear or triplets", kv->name,
					kv->lineno, kv->value);
	return CATACAL_OK;
}

/* U,V */
static int parse_centre(const struct catacal_kv *kv, const struct catacal_kv_key *key,
		        void *target, void *user, struct catacal_diag *diag)
{
	struct robotd_config *c = target;

	(void)key;
	(void)user;
	if (parse_pair(kv, ',', c->chain.centre, diag))
		return CATACAL_E_PARSE;
	c->chain.has_centre = 1;
	return CATACAL_OK;
}

/* N,M */
static int parse_xval(const struct catacal_kv *kv, const struct catacal_kv_key *key,
		      void *target, void *user, struct catacal_diag *diag)
{
	struct robotd_config *c = target;
	double v[2];

	(void)key;
	(void)user;
	if (parse_pair(kv, ',', v, diag))
		return CATACAL_E_PARSE;
	if (v[0] != floor(v[0]) || v[1] != floor(v[1]) || v[0] < CATACAL_SOLVE_MIN_POINTS ||
	    v[0] > 100000 || v[1] < 0 || v[1] > 100000)
		return catacal_diag_set(diag, CATACAL_E_RANGE,
					"%s:%d: crossval = %s: expected N,M with N >= %d and 0 <= "
					"M <= 100000 (M = 0: off)",
					kv->name, kv->lineno, kv->value, CATACAL_SOLVE_MIN_POINTS);
	c->chain.xval_points = (int)v[0];
	c->chain.xval_reps = (int)v[1];
	return CATACAL_OK;
}

/* as-is | pull-up | pull-down | disable */
static int parse_bias(const struct catacal_kv *kv, const struct catacal_kv_key *key,
		      void *target, void *user, struct catacal_diag *diag)
{
	static const char *const names[] = {"as-is", "pull-up", "pull-down", "disable"};
	struct robotd_config *c = target;
	int i;

	(void)key;
	(void)user;
	for (i = 0; i < 4; i++)
		if (strcmp(kv->value, names[i]) == 0) {
			c->gpio.button_bias = CATACAL_GPIO_BIAS_AS_IS + i;
			return CATACAL_OK;
		}
	return catacal_diag_set(diag, CATACAL_E_PARSE,
				"%s:%d: button_bias = '%.40s': not as-is, pull-up, pull-down or "
				"disable",
				kv->name, kv->lineno, kv->value);
}

/* ---- the keys ----------------------------------------------------------------------------- */

#define OFF(f) offsetof(struct robotd_config, f)
#define SIZE(f) sizeof(((struct robotd_config *)0)->f)
#define REQ CATACAL_KV_REQUIRED

static const struct catacal_kv_key keys[] = {
	{.name = "catacal_robotd", .type = CATACAL_KV_VERSION},
	/* camera */
	{.name = "device", .parse = parse_device, .flags = REQ},
	{.name = "size", .parse = parse_size},
	{.name = "format", .parse = parse_format},
	{.name = "skip", .type = CATACAL_KV_INT, .offset = OFF(grab.skip),
	 .hi = CATACAL_GRAB_MAX_SKIP},
	{.name = "average", .type = CATACAL_KV_INT, .offset = OFF(average), .lo = 1,
	 .hi = CATACAL_GRAB_MAX_AVERAGE},
	/* the library takes (0, max]: the daemon refuses below a millisecond */
	{.name = "timeout_s", .type = CATACAL_KV_DOUBLE, .offset = OFF(grab.timeout_s),
	 .lo = 0.001, .hi = CATACAL_GRAB_MAX_TIMEOUT_S},
	{.name = "buffers", .type = CATACAL_KV_INT, .offset = OFF(grab.buffers),
	 .lo = CATACAL_GRAB_MIN_BUFFERS, .hi = CATACAL_GRAB_MAX_BUFFERS},
	{.name = "control", .parse = parse_control, .flags = CATACAL_KV_REPEAT},
	/* calibration */
	{.name = "pattern", .parse = parse_pattern, .flags = REQ},
	{.name = "aspect", .parse = parse_aspect, .lo = 0.5, .hi = 2, .hint = " (or rim)"},
	{.name = "centre", .parse = parse_centre},
	{.name = "psi", .parse = parse_psi},
	{.name = "paper_only", .parse = parse_not_bool, .offset = OFF(chain.refine)},
	{.name = "huber_px", .type = CATACAL_KV_DOUBLE, .offset = OFF(chain.huber), .hi = 100},
	{.name = "crossval", .parse = parse_xval},
	{.name = "jackknife", .type = CATACAL_KV_BOOL, .offset = OFF(chain.jackknife)},
	{.name = "mirror_c_mm", .type = CATACAL_KV_DOUBLE, .offset = OFF(chain.mirror_c_mm),
	 .hi = 1e5},
	{.name = "pinhole_offset", .type = CATACAL_KV_BOOL, .offset = OFF(chain.pinhole_offset)},
	{.name = "seed", .parse = parse_seed, .hi = 2147483647},
	/* acceptance */
	{.name = "min_points", .type = CATACAL_KV_INT, .offset = OFF(min_points), .lo = 1,
	 .hi = 100000},
	{.name = "max_rms_px", .type = CATACAL_KV_DOUBLE, .offset = OFF(max_rms_px), .lo = 1e-6,
	 .hi = 100},
	{.name = "max_error_px", .type = CATACAL_KV_DOUBLE, .offset = OFF(max_error_px),
	 .lo = 1e-6, .hi = 1000},
	{.name = "max_crossval_px", .type = CATACAL_KV_DOUBLE, .offset = OFF(max_crossval_px),
	 .hi = 1000},
	/* button and LED */
	{.name = "button_chip", .type = CATACAL_KV_STRING, .offset = OFF(button_chip),
	 .size = SIZE(button_chip)},
	{.name = "button_line", .type = CATACAL_KV_INT, .offset = OFF(gpio.button_line), .lo = -1,
	 .hi = 65535},
	{.name = "button_active_low", .type = CATACAL_KV_BOOL, .offset = OFF(gpio.button_active_low)},
	{.name = "button_bias", .parse = parse_bias},
	{.name = "led_chip", .type = CATACAL_KV_STRING, .offset = OFF(led_chip),
	 .size = SIZE(led_chip)},
	{.name = "led_line", .type = CATACAL_KV_INT, .offset = OFF(gpio.led_line), .lo = -1,
	 .hi = 65535},
	{.name = "led_active_low", .type = CATACAL_KV_BOOL, .offset = OFF(gpio.led_active_low)},
	{.name = "debounce_ms", .type = CATACAL_KV_INT, .offset = OFF(gpio.button.debounce_ms),
	 .lo = 1, .hi = CATACAL_BUTTON_MAX_DEBOUNCE_MS},
	{.name = "long_press_ms", .type = CATACAL_KV_INT,
	 .offset = OFF(gpio.button.long_press_ms), .hi = CATACAL_BUTTON_MAX_LONG_PRESS_MS},
	{.name = "poll_ms", .type = CATACAL_KV_INT, .offset = OFF(gpio.poll_ms), .lo = 1,
	 .hi = CATACAL_GPIO_MAX_POLL_MS},
	{.name = "result_s", .type = CATACAL_KV_INT, .offset = OFF(result_s), .lo = 1, .hi = 3600},
	/* install */
	{.name = "install_dir", .parse = parse_path, .offset = OFF(install_dir), .flags = REQ},
	{.name = "save_capture", .type = CATACAL_KV_BOOL, .offset = OFF(save_capture)},
};

#undef REQ
#undef SIZE
#undef OFF

#define NKEYS ((int)(sizeof keys / sizeof keys[0]))

/* The line of key @p name (0: not given), for messages about pairs of keys. */
static int line_of(const int *lines, const char *name)
{
	int i;

	for (i = 0; i < NKEYS; i++)
		if (strcmp(keys[i].name, name) == 0)
			return lines[i];
	return 0;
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

/* keys outside the table: view.LABEL and view.LABEL.OPTION */
static int other_key(const struct catacal_kv *kv, void *target, void *user,
		     struct catacal_diag *diag)
{
	if (strncmp(kv->key, "view.", 5) == 0)
		return set_view(target, kv, ((struct parse_ctx *)user)->seen_views, diag);
	return catacal_diag_set(diag, CATACAL_E_KEY, "%s:%d: unknown key '%.40s'", kv->name,
				kv->lineno, kv->key);
}

static const struct catacal_kv_table table = {
	.format = "catacal-robotd configuration",
	.version = ROBOTD_CONFIG_VERSION,
	.keys = keys,
	.nkeys = NKEYS,
	.other = other_key,
};

int robotd_config_parse(const char *text, const char *name, const char *base_dir,
			struct robotd_config *c, struct catacal_diag *diag)
{
	int seen_views[ROBOTD_MAX_VIEWS][CATACAL_VIEW_OPT_COUNT];
	struct parse_ctx x = {base_dir, seen_views};
	struct catacal_gpio_options go;
	struct catacal_diag d;
	int lines[NKEYS];
	char *copy;
	int rc, i;

	catacal_diag_clear(diag);
	name = name ? name : "(config)";
	defaults(c);
	snprintf(c->path, sizeof c->path, "%s", name);
	memset(seen_views, 0, sizeof seen_views);
	copy = strdup(text ? text : "");
	if (!copy)
		return catacal_diag_set(diag, CATACAL_E_NOMEM, "%s: out of memory", name);
	rc = catacal_kv_read_table(copy, name, &table, c, &x, lines, NULL, diag);
	if (rc)
		goto out;

	/* what single lines cannot tell: pairs of keys, views as a whole */
	if (c->gpio.button.long_press_ms != 0 &&
	    c->gpio.button.long_press_ms <= c->gpio.button.debounce_ms) {
		rc = catacal_diag_set(
		    diag, CATACAL_E_RANGE,
		    "%s:%d: long_press_ms = %d must be above debounce_ms = %d (or 0: "
		    "no long presses)",
		    name, later(line_of(lines, "long_press_ms"), line_of(lines, "debounce_ms")),
		    c->gpio.button.long_press_ms, c->gpio.button.debounce_ms);
		goto out;
	}
	robotd_config_gpio(c, &go);
	if (robotd_config_has_gpio(c) && catacal_gpio_options_check(&go, &d)) {
		rc = catacal_diag_set(
		    diag, CATACAL_E_RANGE, "%s:%d: %s", name,
		    later(line_of(lines, "button_line"), line_of(lines, "led_line")), d.msg);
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

/* All of stdin (at most @p max_len bytes, no NUL byte) as a NUL-terminated text. */
static int read_stdin(size_t max_len, char **text, struct catacal_diag *diag)
{
	size_t len = 0, cap = 4096, n;
	char *buf = malloc(cap), *more;

	*text = NULL;
	if (!buf)
		return catacal_diag_set(diag, CATACAL_E_NOMEM, "stdin: out of memory");
	while ((n = fread(buf + len, 1, cap - 1 - len, stdin)) > 0) {
		len += n;
		if (len > max_len) {
			free(buf);
			return catacal_diag_set(diag, CATACAL_E_RANGE, "stdin: larger than %zu bytes",
						max_len);
		}
		if (len == cap - 1) {
			more = realloc(buf, 2 * cap);
			if (!more) {
				free(buf);
				return catacal_diag_set(diag, CATACAL_E_NOMEM, "stdin: out of memory");
			}
			buf = more;
			cap *= 2;
		}
	}
	if (ferror(stdin)) {
		free(buf);
		return catacal_diag_set(diag, CATACAL_E_IO, "stdin: read failed");
	}
	buf[len] = '\0';
	if (strlen(buf) != len) {
		n = strlen(buf);
		free(buf);
		return catacal_diag_set(diag, CATACAL_E_PARSE, "stdin: contains a NUL byte at byte %zu",
					n);
	}
	*text = buf;
	return CATACAL_OK;
}

int robotd_config_read(const char *path, struct robotd_config *c, struct catacal_diag *diag)
{
	char base[ROBOTD_PATH_MAX], *slash;
	char *text;
	int rc, std = strcmp(path, "-") == 0;

	catacal_diag_clear(diag);
	rc = std ? read_stdin(CONFIG_MAX_BYTES, &text, diag)
		 : catacal_text_read(path, CONFIG_MAX_BYTES, &text, diag);
	if (rc)
		return rc;
	/* relative paths: against the file's folder; for stdin, the current directory (as an
	 * absolute path, so that the paths stay right if the daemon changes directory) */
	if (std) {
		if (!getcwd(base, sizeof base))
			strcpy(base, ".");
	} else {
		snprintf(base, sizeof base, "%s", path);
		slash = strrchr(base, '/');
		if (slash == base)
			base[1] = '\0';
		else if (slash)
			*slash = '\0';
		else
			strcpy(base, ".");
	}
	rc = robotd_config_parse(text, std ? "stdin" : path, base, c, diag);
	free(text);
	return rc;
}
