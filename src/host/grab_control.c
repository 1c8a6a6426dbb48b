/*
 * The V4L2 grabber: the formats, sizes and controls a device lists, and setting a
 * control by name. See grab_int.h for the files of the grabber.
 */
#include "grab_int.h"

int catacal_grab_enum_format(catacal_grab *g, int index, struct catacal_grab_fmtdesc *d)
{
	struct v4l2_fmtdesc f;

	if (!g || !d || index < 0)
		return CATACAL_E_INVAL;
	memset(&f, 0, sizeof f);
	f.index = (uint32_t)index;
	f.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
	if (catacal__grab_xioctl(g->fd, VIDIOC_ENUM_FMT, &f) != 0)
		return errno == ENODEV ? CATACAL_E_GRAB_GONE : CATACAL_E_RANGE;
	memset(d, 0, sizeof *d);
	d->fourcc = f.pixelformat;
	catacal__grab_fourcc_text(f.pixelformat, d->fourcc_text);
	catacal__grab_copy_str(d->description, sizeof d->description, f.description, sizeof f.description);
	d->compressed = (f.flags & V4L2_FMT_FLAG_COMPRESSED) != 0;
	d->usable = catacal__grab_kind_of(f.pixelformat);
	return CATACAL_OK;
}

int catacal_grab_enum_size(catacal_grab *g, uint32_t fourcc, int index,
                           struct catacal_grab_size *s)
{
	struct v4l2_frmsizeenum f;

	if (!g || !s || index < 0)
		return CATACAL_E_INVAL;
	memset(&f, 0, sizeof f);
	f.index = (uint32_t)index;
	f.pixel_format = fourcc;
	if (catacal__grab_xioctl(g->fd, VIDIOC_ENUM_FRAMESIZES, &f) != 0)
		return errno == ENODEV ? CATACAL_E_GRAB_GONE : CATACAL_E_RANGE;
	memset(s, 0, sizeof *s);
	if (f.type == V4L2_FRMSIZE_TYPE_DISCRETE) {
		s->width = (int)f.discrete.width;
		s->height = (int)f.discrete.height;
	} else {
		if (index > 0) /* stepwise and continuous have exactly one entry */
			return CATACAL_E_RANGE;
		s->stepwise = 1;
		s->width = (int)f.stepwise.min_width;
		s->height = (int)f.stepwise.min_height;
		s->max_width = (int)f.stepwise.max_width;
		s->max_height = (int)f.stepwise.max_height;
		s->step_width = (int)f.stepwise.step_width;
		s->step_height = (int)f.stepwise.step_height;
	}
	return CATACAL_OK;
}

/* Fill a public control from VIDIOC_QUERYCTRL and read its value. */
static void control_fill(struct catacal_grab *g, const struct v4l2_queryctrl *q,
                         struct catacal_grab_control *c)
{
	struct v4l2_control v;

	memset(c, 0, sizeof *c);
	c->id = q->id;
	catacal__grab_copy_str(c->name, sizeof c->name, q->name, sizeof q->name);
	catacal__grab_control_key(c->name, c->key, sizeof c->key);
	switch (q->type) {
	case V4L2_CTRL_TYPE_INTEGER: c->type = CATACAL_GRAB_CTRL_INT; break;
	case V4L2_CTRL_TYPE_BOOLEAN: c->type = CATACAL_GRAB_CTRL_BOOL; break;
	case V4L2_CTRL_TYPE_MENU: c->type = CATACAL_GRAB_CTRL_MENU; break;
	case V4L2_CTRL_TYPE_BUTTON: c->type = CATACAL_GRAB_CTRL_BUTTON; break;
	case V4L2_CTRL_TYPE_INTEGER_MENU: c->type = CATACAL_GRAB_CTRL_INTMENU; break;
	default: c->type = CATACAL_GRAB_CTRL_OTHER; break;
	}
	c->minimum = q->minimum;
	c->maximum = q->maximum;
	c->step = q->step;
	c->default_value = q->default_value;
	c->readonly = (q->flags & V4L2_CTRL_FLAG_READ_ONLY) != 0;
	c->inactive = (q->flags & V4L2_CTRL_FLAG_INACTIVE) != 0;
	if (c->type != CATACAL_GRAB_CTRL_OTHER && c->type != CATACAL_GRAB_CTRL_BUTTON &&
	    !(q->flags & V4L2_CTRL_FLAG_WRITE_ONLY)) {
		memset(&v, 0, sizeof v);
		v.id = q->id;
		if (catacal__grab_xioctl(g->fd, VIDIOC_G_CTRL, &v) == 0)
			c->value = v.value;
	}
}

/* Step through the controls (classes and disabled ones left out); calls @p fn on each
 * until it returns non-zero, which is returned; CATACAL_E_RANGE at the end. */
static int control_walk(struct catacal_grab *g,
                        int (*fn)(struct catacal_grab *, const struct v4l2_queryctrl *, void *),
                        void *ctx)
{
	struct v4l2_queryctrl q;
	uint32_t id = 0;
	int n, r;

	for (n = 0; n < MAX_CONTROLS; n++) {
		memset(&q, 0, sizeof q);
		q.id = id | V4L2_CTRL_FLAG_NEXT_CTRL;
		if (catacal__grab_xioctl(g->fd, VIDIOC_QUERYCTRL, &q) != 0)
			return errno == ENODEV ? CATACAL_E_GRAB_GONE : CATACAL_E_RANGE;
		if (q.id <= id) /* a driver that does not advance */
			return CATACAL_E_RANGE;
		id = q.id;
		if (q.type == V4L2_CTRL_TYPE_CTRL_CLASS || (q.flags & V4L2_CTRL_FLAG_DISABLED))
			continue;
		if ((r = fn(g, &q, ctx)) != 0)
			return r;
	}
	return CATACAL_E_RANGE;
}

struct by_index {
	int left;
	struct catacal_grab_control *c;
};

static int take_index(struct catacal_grab *g, const struct v4l2_queryctrl *q, void *ctx)
{
	struct by_index *b = ctx;

	if (b->left-- > 0)
		return 0;
	control_fill(g, q, b->c);
	return 1;
}

int catacal_grab_enum_control(catacal_grab *g, int index, struct catacal_grab_control *c)
{
	struct by_index b;
	int r;

	if (!g || !c || index < 0)
		return CATACAL_E_INVAL;
	b.left = index;
	b.c = c;
	r = control_walk(g, take_index, &b);
	return r == 1 ? CATACAL_OK : r;
}

int catacal_grab_control_menu(catacal_grab *g, uint32_t id, int64_t value, char *buf,
                              size_t size)
{
	struct v4l2_querymenu m;
	struct v4l2_queryctrl q;
	int w;

	if (!g || !buf || size == 0)
		return CATACAL_E_INVAL;
	if (value < 0 || value > UINT32_MAX)
		return CATACAL_E_RANGE;
	memset(&q, 0, sizeof q);
	q.id = id;
	if (catacal__grab_xioctl(g->fd, VIDIOC_QUERYCTRL, &q) != 0)
		return errno == ENODEV ? CATACAL_E_GRAB_GONE : CATACAL_E_RANGE;
	memset(&m, 0, sizeof m);
	m.id = id;
	m.index = (uint32_t)value;
	if (catacal__grab_xioctl(g->fd, VIDIOC_QUERYMENU, &m) != 0)
		return errno == ENODEV ? CATACAL_E_GRAB_GONE : CATACAL_E_RANGE;
	if (q.type == V4L2_CTRL_TYPE_INTEGER_MENU)
		w = snprintf(buf, size, "%lld", (long long)m.value);
	else
		w = snprintf(buf, size, "%.*s", (int)sizeof m.name, (const char *)m.name);
	return w < 0 || (size_t)w >= size ? CATACAL_E_BUFFER : CATACAL_OK;
}

struct by_name {
	const char *key; /* wanted, normalised */
	const char *name;
	struct catacal_grab_control *c;
};

static int take_name(struct catacal_grab *g, const struct v4l2_queryctrl *q, void *ctx)
{
	struct by_name *b = ctx;
	char name[sizeof q->name + 1], key[48];

	catacal__grab_copy_str(name, sizeof name, q->name, sizeof q->name);
	catacal__grab_control_key(name, key, sizeof key);
	if (strcmp(key, b->key) != 0 && strcasecmp(name, b->name) != 0)
		return 0;
	control_fill(g, q, b->c);
	return 1;
}

static int find_control(struct catacal_grab *g, const char *name, struct catacal_grab_control *c)
{
	/* other spellings of the controls a calibration sets, tried when the name is absent */
	static const char *const alias[][2] = {
		{"exposure", "exposure_time_absolute"},
		{"exposure", "exposure_absolute"},
		{"auto_exposure", "exposure_auto"},
		{"exposure_auto", "auto_exposure"},
		{"autogain", "gain_automatic"},
		{"auto_gain", "gain_automatic"},
	};
	struct by_name b;
	char key[48];
	size_t i;
	int r;

	catacal__grab_control_key(name, key, sizeof key);
	b.key = key;
	b.name = name;
	b.c = c;
	r = control_walk(g, take_name, &b);
	for (i = 0; r == CATACAL_E_RANGE && i < sizeof alias / sizeof alias[0]; i++)
		if (strcmp(key, alias[i][0]) == 0) {
			b.key = alias[i][1];
			b.name = alias[i][1];
			r = control_walk(g, take_name, &b);
		}
	return r == 1 ? CATACAL_OK : r;
}

int catacal_grab_find_control(catacal_grab *g, const char *name, struct catacal_grab_control *c,
                              struct catacal_diag *diag)
{
	int r;

	if (!g || !name || !c)
		return catacal_diag_set(diag, CATACAL_E_INVAL, "find control: NULL argument");
	r = find_control(g, name, c);
	if (r == CATACAL_E_GRAB_GONE)
		return catacal__grab_dev_error(g, diag, "VIDIOC_QUERYCTRL", ENODEV);
	if (r)
		return catacal_diag_set(diag, CATACAL_E_GRAB_CONTROL,
		                        "%s has no control '%s' (catacal_grab_enum_control() lists them)",
		                        g->path, name);
	return CATACAL_OK;
}

/* Menu item whose normalised name equals @p want or starts with it and '_'. */
static int menu_lookup(struct catacal_grab *g, const struct catacal_grab_control *c,
                       const char *want, int64_t *value)
{
	char key[48], item[64], wkey[48];
	int64_t v, found = -1;
	size_t len;
	int n = 0;

	catacal__grab_control_key(want, wkey, sizeof wkey);
	len = strlen(wkey);
	if (!len)
		return -1;
	for (v = c->minimum; v <= c->maximum && v - c->minimum < MAX_MENU_ITEMS; v++) {
		if (catacal_grab_control_menu(g, c->id, v, item, sizeof item) != CATACAL_OK)
			continue;
		catacal__grab_control_key(item, key, sizeof key);
		if (strcmp(key, wkey) == 0) {
			*value = v;
			return 0;
		}
		if (strncmp(key, wkey, len) == 0 && key[len] == '_') {
			found = v;
			n++;
		}
	}
	if (n != 1)
		return -1;
	*value = found;
	return 0;
}

/* "1: Manual Mode, 3: Aperture Priority Mode" for messages */
static void menu_items(struct catacal_grab *g, const struct catacal_grab_control *c, char *buf,
                       size_t size)
{
	char item[64];
	size_t n = 0;
	int64_t v;

	buf[0] = '\0';
	for (v = c->minimum; v <= c->maximum && v - c->minimum < MAX_MENU_ITEMS; v++) {
		int w;

		if (catacal_grab_control_menu(g, c->id, v, item, sizeof item) != CATACAL_OK)
			continue;
		w = snprintf(buf + n, size - n, "%s%lld: %s", n ? ", " : "", (long long)v, item);
		if (w < 0 || (size_t)w >= size - n)
			break;
		n += (size_t)w;
	}
}

static int parse_value(struct catacal_grab *g, const struct catacal_grab_control *c,
                       const char *s, int64_t *value)
{
	static const char *const yes[] = {"on", "true", "yes"}, *const no[] = {"off", "false", "no"};
	char *end;
	long long x;
	size_t i;

	errno = 0;
	x = strtoll(s, &end, strncasecmp(s, "0x", 2) == 0 ? 16 : 10);
	if (end != s && *end == '\0' && errno != ERANGE) {
		*value = x;
		return 0;
	}
	if (c->type == CATACAL_GRAB_CTRL_BOOL)
		for (i = 0; i < 3; i++)
			if (strcasecmp(s, yes[i]) == 0 || strcasecmp(s, no[i]) == 0) {
				*value = strcasecmp(s, yes[i]) == 0;
				return 0;
			}
	if (c->id == V4L2_CID_EXPOSURE_AUTO && strcasecmp(s, "off") == 0) {
		*value = V4L2_EXPOSURE_MANUAL;
		return 0;
	}
	if (c->type == CATACAL_GRAB_CTRL_MENU || c->type == CATACAL_GRAB_CTRL_INTMENU)
		return menu_lookup(g, c, s, value);
	if (c->type == CATACAL_GRAB_CTRL_BUTTON) {
		*value = 0; /* any value presses a button */
		return 0;
	}
	return -1;
}

int catacal_grab_set_control(catacal_grab *g, const char *name, const char *value,
                             int64_t *actual, struct catacal_diag *diag)
{
	struct catacal_grab_control c;
	struct v4l2_control v;
	char items[200], probe[8];
	int64_t x = 0;
	int rc;

	if (!g || !name || !value)
		return catacal_diag_set(diag, CATACAL_E_INVAL, "set control: NULL argument");
	if ((rc = catacal_grab_find_control(g, name, &c, diag)))
		return rc;
	if (c.type == CATACAL_GRAB_CTRL_OTHER)
		return catacal_diag_set(diag, CATACAL_E_GRAB_CONTROL,
		                        "%s: control %s (%s) has a type catacal cannot set", g->path,
		                        c.key, c.name);
	if (c.readonly)
		return catacal_diag_set(diag, CATACAL_E_GRAB_CONTROL, "%s: control %s is read-only",
		                        g->path, c.key);
	if (parse_value(g, &c, value, &x) != 0) {
		if (c.type == CATACAL_GRAB_CTRL_MENU || c.type == CATACAL_GRAB_CTRL_INTMENU) {
			menu_items(g, &c, items, sizeof items);
			return catacal_diag_set(diag, CATACAL_E_GRAB_CONTROL,
			                        "%s: %s = '%.40s': not one of the items (%s)", g->path,
			                        c.key, value, items);
		}
		return catacal_diag_set(diag, CATACAL_E_GRAB_CONTROL, "%s: %s = '%.40s': not %s",
		                        g->path, c.key, value,
		                        c.type == CATACAL_GRAB_CTRL_BOOL ? "0, 1, on or off"
		                                                         : "an integer");
	}
	if (c.type != CATACAL_GRAB_CTRL_BUTTON) {
		if (x < c.minimum || x > c.maximum || x < INT32_MIN || x > INT32_MAX)
			return catacal_diag_set(diag, CATACAL_E_GRAB_CONTROL,
			                        "%s: %s = %lld is out of range (%lld .. %lld)", g->path,
			                        c.key, (long long)x, (long long)c.minimum,
			                        (long long)c.maximum);
		if ((c.type == CATACAL_GRAB_CTRL_MENU || c.type == CATACAL_GRAB_CTRL_INTMENU) &&
		    catacal_grab_control_menu(g, c.id, x, probe, sizeof probe) == CATACAL_E_RANGE) {
			menu_items(g, &c, items, sizeof items);
			return catacal_diag_set(diag, CATACAL_E_GRAB_CONTROL,
			                        "%s: %s = %lld is not a menu item (%s)", g->path, c.key,
			                        (long long)x, items);
		}
	}
	memset(&v, 0, sizeof v);
	v.id = c.id;
	v.value = (int32_t)x;
	if (catacal__grab_xioctl(g->fd, VIDIOC_S_CTRL, &v) != 0) {
		int err = errno;

		if (err == ENODEV || err == EIO)
			return catacal__grab_dev_error(g, diag, "VIDIOC_S_CTRL", err);
		return catacal_diag_set(diag, CATACAL_E_GRAB_CONTROL, "%s: the driver refused %s = "
		                        "%lld: %s", g->path, c.key, (long long)x, strerror(err));
	}
	if (actual) {
		*actual = x;
		if (c.type != CATACAL_GRAB_CTRL_BUTTON) {
			memset(&v, 0, sizeof v);
			v.id = c.id;
			if (catacal__grab_xioctl(g->fd, VIDIOC_G_CTRL, &v) == 0)
				*actual = v.value;
		}
	}
	catacal_diag_clear(diag);
	return CATACAL_OK;
}

