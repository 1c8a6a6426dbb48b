/*
 * catacal-robotd (firmware/robotd*.c, tools/catacal-robotd.c): the configuration file
 * (the example, every key, a table of bad files with their lines), the loop driven by a
 * simulated button, LED and clock (gpio_io.h) with simulated jobs, the jobs themselves on
 * a rendered image (file source: there is no camera here) with each stage's failure, and
 * the daemon end to end: --once, --revert, --status, --dry-run, signals, systemd's check
 * of the unit file. The install directory has its own suite (check_install.c).
 */
#include <errno.h>
#include <math.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include "../firmware/gpio_io.h"
#include "catacal/robotd.h"
#include "testutil.h"

#define PATTERN TOP "/data/paper.pattern"
#define ROBOTD	BUILD_DIR "/bin/catacal-robotd"

/* ---- configuration ----------------------------------------------------------------------- */

static int parse(const char *text, struct robotd_config *c, struct catacal_diag *d)
{
	return robotd_config_parse(text, "robotd.conf", TOP "/data", c, d);
}

/*
 * D11 (issue 15): "paper_only = junk" read an uninitialised variable and stored !junk into
 * the option. The option must keep its value (the default: refine) when the value is
 * refused. With -O2 the old read takes whatever a register holds, often 1 by chance; so the
 * configuration reader is also compiled on its own with -ftrivial-auto-var-init=pattern
 * (GCC 12: uninitialised locals filled with 0xFE bytes), where the old code always stored
 * 0, and run on the same text (skipped if the compiler lacks the option).
 */
START_TEST(t_config_bad_bool)
{
	static struct robotd_config c;
	struct catacal_diag d;
	static const char text[] = "catacal_robotd = 1\npattern = paper.pattern\n"
				   "install_dir = /tmp\npaper_only = junk\n";
	static const char prog[] =
	    "#include <stdio.h>\n#include \"catacal.h\"\n#include \"catacal/robotd.h\"\n"
	    "static struct robotd_config c;\n"
	    "int main(void)\n{\n\tstruct catacal_diag d;\n"
	    "\tint rc = robotd_config_parse(\"catacal_robotd = 1\\npattern = paper.pattern\\n"
	    "install_dir = /tmp\\npaper_only = junk\\n\", \"t\", \"" TOP "/data\", &c, &d);\n"
	    "\tprintf(\"rc %d refine %d\\n\", rc, c.chain.refine);\n"
	    "\treturn rc == CATACAL_E_PARSE && c.chain.refine == 1 ? 0 : 1;\n}\n";
	char *out;
	int rc;

	rc = parse(text, &c, &d);
	ck_assert_int_eq(rc, CATACAL_E_PARSE);
	ck_assert_ptr_nonnull(strstr(d.msg, "paper_only = 'junk': not yes or no"));
	ck_assert_msg(c.chain.refine == 1, "paper_only = junk set refine to %d", c.chain.refine);
	if (tu_run(NULL, "echo | cc -ftrivial-auto-var-init=pattern -x c -c - -o /dev/null") != 0) {
		printf("t_config_bad_bool: no -ftrivial-auto-var-init: that part skipped\n");
		return;
	}
	tu_write_file(tu_tmp("d11.c"), prog, sizeof prog - 1);
	rc = tu_run(&out,
		    "cd '%s' && cc -std=c99 -O2 %s -ftrivial-auto-var-init=pattern "
		    "-D_POSIX_C_SOURCE=200809L -Iinclude "
		    "'%s' firmware/robotd_config.c -o '%s' '%s/libcatacal-firmware.a' "
		    "'%s/libcatacal-tools.a' '%s/libcatacal.a' -lnlopt -lv4l2 -lv4lconvert "
		    "$(pkg-config --libs libpng libjpeg 2>/dev/null) -lgpiod -lm -pthread && '%s'",
		    TOP, CATACAL_TEST_CFLAGS, tu_tmp("d11.c"), tu_tmp("d11"), BUILD_DIR, BUILD_DIR,
		    BUILD_DIR, tu_tmp("d11"));
	ck_assert_msg(rc == 0, "the reader built with pattern-initialised locals (%d):\n%s", rc,
		      out);
	free(out);
}
END_TEST

START_TEST(t_config_example)
{
	static struct robotd_config c;
	struct catacal_diag d;
	char *text, *path;
	int rc;

	/* as installed: next to a copy of the pattern it names */
	ck_assert_int_eq(tu_run(NULL, "cp '%s/firmware/robotd.conf.example' '%s' && cp '%s' '%s'",
				TOP, tu_tmp("robotd.conf"), PATTERN, tu_tmp("paper.pattern")),
			 0);
	path = strdup(tu_tmp("robotd.conf"));
	rc = robotd_config_read(path, &c, &d);
	ck_assert_msg(rc == CATACAL_OK, "%s", d.msg);
	ck_assert_str_eq(c.device, "/dev/video0");
	ck_assert_int_eq(c.file_source, 0);
	ck_assert_int_eq(c.grab.width, 0);
	ck_assert_int_eq(c.grab.skip, 10);
	ck_assert_int_eq(c.average, 8);
	ck_assert_int_eq(c.ncontrols, 0);
	ck_assert_str_eq(c.pattern_path, tu_tmp("paper.pattern"));
	ck_assert_int_eq(c.pattern.vertical_lines, 17);
	ck_assert_int_eq(c.gpio.button_line, 17);
	ck_assert_int_eq(c.gpio.led_line, 27);
	ck_assert_int_eq(c.gpio.button_bias, CATACAL_GPIO_BIAS_PULL_UP);
	ck_assert_int_eq(c.gpio.button.long_press_ms, 2000);
	ck_assert_str_eq(c.install_dir, "/var/lib/catacal");
	ck_assert_int_eq(c.nviews, 2);
	ck_assert_str_eq(c.views[0].label, "pano");
	ck_assert_int_eq(c.views[0].view.kind, CATACAL_VIEW_PANO);
	ck_assert_int_eq(c.views[0].view.u.pano.height, 360);
	ck_assert(fabs(c.views[0].view.u.pano.elev_min + 58 * M_PI / 180) < 1e-12);
	ck_assert_str_eq(c.views[1].label, "front");
	ck_assert(fabs(c.views[1].view.u.perspective.hfov - 100 * M_PI / 180) < 1e-12);
	ck_assert(robotd_config_has_gpio(&c));
	/* the example's stated defaults are the defaults: without them, the same values */
	text = tu_read_file(path, NULL);
	ck_assert_ptr_nonnull(text);
	{
		static struct robotd_config m;
		const char *minimal = "catacal_robotd = 1\ndevice = /dev/video0\npattern = "
				      "paper.pattern\ninstall_dir = /var/lib/catacal\n";

		rc = robotd_config_parse(minimal, "min", tu_tmpdir(), &m, &d);
		ck_assert_msg(rc == CATACAL_OK, "%s", d.msg);
		ck_assert_int_eq(m.grab.skip, c.grab.skip);
		ck_assert_int_eq(m.grab.format, c.grab.format);
		ck_assert(m.grab.timeout_s == c.grab.timeout_s);
		ck_assert_int_eq(m.grab.buffers, c.grab.buffers);
		ck_assert_int_eq(m.average, c.average);
		ck_assert(m.chain.aspect == c.chain.aspect && m.chain.refine == c.chain.refine);
		ck_assert(m.chain.huber == c.chain.huber && m.chain.jackknife == c.chain.jackknife);
		ck_assert_int_eq(m.chain.xval_points, c.chain.xval_points);
		ck_assert_int_eq(m.chain.xval_reps, c.chain.xval_reps);
		ck_assert_int_eq(m.min_points, c.min_points);
		ck_assert(m.max_rms_px == c.max_rms_px && m.max_error_px == c.max_error_px);
		ck_assert(m.max_crossval_px == c.max_crossval_px);
		ck_assert_int_eq(m.gpio.button_active_low, c.gpio.button_active_low);
		ck_assert_int_eq(m.gpio.led_active_low, c.gpio.led_active_low);
		ck_assert_int_eq(m.gpio.button.debounce_ms, c.gpio.button.debounce_ms);
		ck_assert_int_eq(m.gpio.poll_ms, c.gpio.poll_ms);
		ck_assert_int_eq(m.result_s, c.result_s);
		ck_assert_int_eq(m.save_capture, c.save_capture);
		ck_assert_int_eq(m.gpio.button_line, -1); /* the example's lines are examples */
		ck_assert(!robotd_config_has_gpio(&m));
		/* and catacal-calib's defaults */
		{
			struct catacal_chain_options co;

			catacal_chain_options_default(&co);
			ck_assert(memcmp(&co, &m.chain, sizeof co) == 0);
		}
	}
	free(text);
	free(path);
}
END_TEST

/* Every key with a value other than its default. */
START_TEST(t_config_keys)
{
	static const char text[] = "# a robot\n"
				   "catacal_robotd = 1\n"
				   "device = file:modern-640x480.pgm   # relative to the file\n"
				   "size = 640x480\n"
				   "format = yuyv\n"
				   "skip = 3\n"
				   "average = 4\n"
				   "timeout_s = 1.5\n"
				   "buffers = 6\n"
				   "control = auto_exposure=off\n"
				   "control = exposure_time_absolute=200\n"
				   "pattern = paper.pattern\n"
				   "aspect = 1.02\n"
				   "centre = 320.5,240.25\n"
				   "psi = triplets\n"
				   "paper_only = yes\n"
				   "huber_px = 1.5\n"
				   "crossval = 20,50\n"
				   "jackknife = no\n"
				   "seed = 7\n"
				   "min_points = 60\n"
				   "max_rms_px = 0.25\n"
				   "max_error_px = 1.5\n"
				   "max_crossval_px = 0.4\n"
				   "button_chip = pinctrl-bcm2711\n"
				   "button_line = 5\n"
				   "button_active_low = no\n"
				   "button_bias = pull-down\n"
				   "led_chip = 1\n"
				   "led_line = 6\n"
				   "led_active_low = yes\n"
				   "debounce_ms = 20\n"
				   "long_press_ms = 3000\n"
				   "poll_ms = 5\n"
				   "result_s = 30\n"
				   "install_dir = /tmp/cat\n"
				   "save_capture = off\n"
				   "view.wide = equirect\n"
				   "view.wide.width = 720\n"
				   "view.wide.azimuth-start = 90\n"
				   "view.wide.azimuth-range = 180\n"
				   "view.wide.flip = yes\n"
				   "view.wide.rim = 230\n"
				   "view.wide.disc = 30\n"
				   "view.floor = ground\n"
				   "view.floor.camera-height = 450\n"
				   "view.floor.extent = 3000\n"
				   "view.floor.mm-per-px = 10\n"
				   "view.floor.heading = 45\n";
	static struct robotd_config c;
	struct catacal_gpio_options go;
	struct catacal_diag d;
	int rc;

	rc = parse(text, &c, &d);
	ck_assert_msg(rc == CATACAL_OK, "%s", d.msg);
	ck_assert_int_eq(c.file_source, 1);
	ck_assert_str_eq(c.device, TOP "/data/modern-640x480.pgm");
	ck_assert_int_eq(c.grab.width, 640);
	ck_assert_int_eq(c.grab.height, 480);
	ck_assert_int_eq(c.grab.format, CATACAL_GRAB_YUYV);
	ck_assert_int_eq(c.grab.skip, 3);
	ck_assert_int_eq(c.average, 4);
	ck_assert(c.grab.timeout_s == 1.5);
	ck_assert_int_eq(c.grab.buffers, 6);
	ck_assert_int_eq(c.ncontrols, 2);
	ck_assert_str_eq(c.control_name[1], "exposure_time_absolute");
	ck_assert_str_eq(c.control_value[1], "200");
	ck_assert_str_eq(c.pattern_path, PATTERN);
	ck_assert(c.chain.aspect == 1.02 && !c.chain.aspect_rim);
	ck_assert(c.chain.has_centre && c.chain.centre[0] == 320.5 && c.chain.centre[1] == 240.25);
	ck_assert_int_eq(c.chain.psi_method, CATACAL_CALIB_PSI_TRIPLETS);
	ck_assert_int_eq(c.chain.refine, 0);
	ck_assert(c.chain.huber == 1.5);
	ck_assert_int_eq(c.chain.xval_points, 20);
	ck_assert_int_eq(c.chain.xval_reps, 50);
	ck_assert_int_eq(c.chain.jackknife, 0);
	ck_assert_uint_eq(c.chain.seed, 7);
	ck_assert_int_eq(c.min_points, 60);
	ck_assert(c.max_rms_px == 0.25 && c.max_error_px == 1.5 && c.max_crossval_px == 0.4);
	robotd_config_gpio(&c, &go);
	ck_assert_str_eq(go.button_chip, "pinctrl-bcm2711");
	ck_assert_str_eq(go.led_chip, "1");
	ck_assert_int_eq(go.button_line, 5);
	ck_assert_int_eq(go.led_line, 6);
	ck_assert_int_eq(go.button_active_low, 0);
	ck_assert_int_eq(go.button_bias, CATACAL_GPIO_BIAS_PULL_DOWN);
	ck_assert_int_eq(go.led_active_low, 1);
	ck_assert_int_eq(go.button.debounce_ms, 20);
	ck_assert_int_eq(go.button.long_press_ms, 3000);
	ck_assert_int_eq(go.poll_ms, 5);
	ck_assert_int_eq(catacal_gpio_options_check(&go, &d), CATACAL_OK);
	ck_assert_int_eq(c.result_s, 30);
	ck_assert_str_eq(c.install_dir, "/tmp/cat");
	ck_assert_int_eq(c.save_capture, 0);
	ck_assert_int_eq(c.nviews, 2);
	ck_assert_int_eq(c.views[0].view.kind, CATACAL_VIEW_EQUIRECT);
	ck_assert_int_eq(c.views[0].view.u.equirect.width, 720);
	ck_assert(fabs(c.views[0].view.u.equirect.azimuth_start - M_PI / 2) < 1e-12);
	ck_assert(fabs(c.views[0].view.u.equirect.azimuth_range - M_PI) < 1e-12);
	ck_assert_int_eq(c.views[0].view.u.equirect.flip, 1);
	ck_assert(c.views[0].src.rim_radius_px == 230 && c.views[0].src.disc_radius_px == 30);
	ck_assert_int_eq(c.views[0].line, 38);
	ck_assert_int_eq(c.views[1].view.kind, CATACAL_VIEW_GROUND);
	ck_assert(c.views[1].view.u.ground.camera_height_mm == 450);
	ck_assert(c.views[1].view.u.ground.extent_mm == 3000);
	ck_assert(c.views[1].view.u.ground.mm_per_px == 10);
	ck_assert(fabs(c.views[1].view.u.ground.heading - M_PI / 4) < 1e-12);
}
END_TEST

/* Bad files: each refused with the file, its line and what is wrong. */
START_TEST(t_config_bad)
{
#define HEAD                                                                                       \
	"catacal_robotd = 1\ndevice = /dev/video0\npattern = paper.pattern\n"                      \
	"install_dir = /tmp/x\n"
	static const struct {
		const char *text;
		int line; /* 0: no line (the file as a whole) */
		const char *msg;
	} cases[] = {
	    {"", 0, "no 'catacal_robotd = 1' line"},
	    {"# only comments\n\n", 0, "no 'catacal_robotd = 1' line"},
	    {"# c\ndevice = /dev/video0\n", 2, "the first key must be 'catacal_robotd = 1'"},
	    {"catacal_robotd = 2\n", 1, "catacal-robotd configuration format version 2 is newer"},
	    {"catacal_robotd = one\n", 1, "not an integer"},
	    {HEAD "skip 5\n", 5, "expected 'key = value'"},
	    {HEAD "= 5\n", 5, "empty key"},
	    {HEAD "speed = 5\n", 5, "unknown key 'speed'"},
	    {HEAD "\n\ndevice = /dev/video1\n", 7, "'device' given twice (first on line 2)"},
	    {HEAD "skip = -1\n", 5, "skip = -1: must be 0 .. 10000"},
	    {HEAD "skip = ten\n", 5, "skip = 'ten': not an integer"},
	    {HEAD "average = 300\n", 5, "average = 300: must be 1 .. 257"},
	    {HEAD "timeout_s = 0\n", 5, "timeout_s = 0: must be 0.001 .. 3600"},
	    {HEAD "timeout_s = nan\n", 5, "not a finite number"},
	    {HEAD "size = 640x\n", 5, "size = '640x': expected AxB"},
	    {HEAD "size = 1x480\n", 5, "sides must be whole pixels, 2 .. 4096"},
	    {HEAD "size = 640.5x480\n", 5, "sides must be whole pixels"},
	    {HEAD "format = bayer\n", 5, "format = 'bayer': not auto, grey, yuyv, rgb or mjpeg"},
	    {HEAD "control = auto_exposure\n", 5, "expected NAME=VALUE"},
	    {HEAD "control = =1\n", 5, "expected NAME=VALUE"},
	    {HEAD "control = a=1\ncontrol = a=1\ncontrol = a=1\ncontrol = a=1\ncontrol = a=1\n"
		  "control = a=1\ncontrol = a=1\ncontrol = a=1\ncontrol = a=1\ncontrol = a=1\n"
		  "control = a=1\ncontrol = a=1\ncontrol = a=1\ncontrol = a=1\ncontrol = a=1\n"
		  "control = a=1\ncontrol = a=1\n",
	     21, "more than 16 controls"},
	    {"catacal_robotd = 1\npattern = nowhere.pattern\n", 2, "pattern: "},
	    {"catacal_robotd = 1\npattern = paper.params\n", 2, "pattern: "},
	    {HEAD "aspect = 20\n", 5, "aspect = 20: must be 0.5 .. 2 (or rim)"},
	    {HEAD "centre = 320\n", 5, "centre = '320': expected A,B"},
	    {HEAD "psi = cubic\n", 5, "psi = 'cubic': not linear or triplets"},
	    {HEAD "paper_only = maybe\n", 5, "paper_only = 'maybe': not yes or no"},
	    {HEAD "crossval = 2,100\n", 5, "expected N,M with N >= "},
	    {HEAD "crossval = 15\n", 5, "expected A,B"},
	    {HEAD "min_points = 0\n", 5, "min_points = 0: must be 1 .. 100000"},
	    {HEAD "max_rms_px = 0\n", 5, "max_rms_px = 0: must be"},
	    {HEAD "max_error_px = -1\n", 5, "max_error_px = -1: must be"},
	    {HEAD "button_bias = up\n", 5, "not as-is, pull-up, pull-down or disable"},
	    {HEAD "button_line = -2\n", 5, "button_line = -2: must be -1 .. 65535"},
	    {HEAD "button_chip = \n", 5, "button_chip: empty value"},
	    {HEAD "led_chip = 0123456789012345678901234567890123456789012345678\n", 5,
	     "led_chip: longer than 47 characters"},
	    {HEAD "long_press_ms = 20\ndebounce_ms = 50\n", 6,
	     "long_press_ms = 20 must be above debounce_ms = 50"},
	    {HEAD "debounce_ms = 0\n", 5, "debounce_ms = 0: must be 1 .. 1000"},
	    {HEAD "button_line = 17\nled_line = 17\n", 6, "button and LED are both line 17"},
	    {HEAD "result_s = 0\n", 5, "result_s = 0: must be 1 .. 3600"},
	    {HEAD "save_capture = 2\n", 5, "not yes or no"},
	    {HEAD "view.Pano = pano\n", 5, "a view label is 1 .. 31 of a-z, 0-9, _ and -"},
	    {HEAD "view. = pano\n", 5, "a view label is"},
	    {HEAD "view.pano = fisheye\n", 5, "view.pano = 'fisheye': not a view"},
	    {HEAD "view.pano.height = 100\n", 5, "view 'pano' is not declared"},
	    {HEAD "view.pano = pano\nview.pano.zoom = 2\n", 6, "'zoom' is not a view option"},
	    {HEAD "view.pano = pano\nview.pano.fov = 90\n", 6, "does not apply to a pano view"},
	    {HEAD "view.pano = pano\nview.pano.width = 0\n", 6, "0 is out of range (1 .. 8192)"},
	    {HEAD "view.pano = pano\nview.pano.flip = often\n", 6, "'often' is not yes or no"},
	    {HEAD "view.pano = pano\nview.pano.elev-min = x\n", 6, "'x' is not a finite number"},
	    {HEAD "view.pano = pano\n\nview.pano = equirect\n", 7,
	     "view 'pano' declared twice (first on line 5)"},
	    {HEAD "view.pano = pano\nview.pano.height = 1\nview.pano.height = 2\n", 7,
	     "'view.pano.height' given twice (first on line 6)"},
	    {HEAD "view.front = perspective\nview.front.fov = 200\n", 5,
	     "view 'front' (perspective): an option is out of range"},
	    {HEAD "view.pano = pano\nview.pano.elev-min = 30\n", 5,
	     "view 'pano' (pano): an option is out of range"},
	    {HEAD "view.pano = pano\nview.pano.rim = 10\nview.pano.disc = 20\n", 5,
	     "rim 10 px, disc 20 px"},
	    {HEAD "view.a = pano\nview.b = pano\nview.c = pano\nview.d = pano\nview.e = pano\n"
		  "view.f = pano\nview.g = pano\nview.h = pano\nview.i = pano\n",
	     13, "more than 8 views"},
	    {"catacal_robotd = 1\npattern = paper.pattern\ninstall_dir = /tmp/x\n", 0,
	     "missing key 'device'"},
	    {"catacal_robotd = 1\ndevice = 0\ninstall_dir = /tmp/x\n", 0, "missing key 'pattern'"},
	    {"catacal_robotd = 1\ndevice = 0\npattern = paper.pattern\n", 0,
	     "missing key 'install_dir'"},
	    {HEAD "device = file:\n", 5, "'device' given twice"},
	    {"catacal_robotd = 1\ndevice = file:\n", 2, "device: empty path"},
	};
	int i;

	for (i = 0; i < (int)(sizeof cases / sizeof cases[0]); i++) {
		static struct robotd_config c;
		struct catacal_diag d;
		char where[32];
		int rc = parse(cases[i].text, &c, &d);

		if (cases[i].line)
			snprintf(where, sizeof where, "robotd.conf:%d: ", cases[i].line);
		else
			snprintf(where, sizeof where, "robotd.conf: ");
		ck_assert_msg(rc < 0 && strncmp(d.msg, where, strlen(where)) == 0 &&
				  strstr(d.msg, cases[i].msg),
			      "case %d: rc %d, '%s'; expected '%s...%s'", i, rc, d.msg, where,
			      cases[i].msg);
	}
	{
		/* a path beyond the limit */
		static struct robotd_config c;
		struct catacal_diag d;
		char text[600];

		snprintf(text, sizeof text, "catacal_robotd = 1\ninstall_dir = /%0300d\n", 0);
		ck_assert_int_eq(parse(text, &c, &d), CATACAL_E_RANGE);
		ck_assert_msg(strstr(d.msg, "robotd.conf:2: install_dir: the path is longer"), "%s",
			      d.msg);
	}
	{
		/* the file reader says which file is missing */
		static struct robotd_config c;
		struct catacal_diag d;

		ck_assert_int_eq(robotd_config_read(tu_tmp("none.conf"), &c, &d), CATACAL_E_NOENT);
		ck_assert_msg(strstr(d.msg, "none.conf"), "%s", d.msg);
	}
#undef HEAD
}
END_TEST

/* ---- the loop on a simulated button, LED and clock ------------------------------------------ */

struct press {
	uint32_t down, up; /* ms */
};

struct sim {
	uint32_t now;
	const struct press *presses;
	int npresses;
	struct robotd_flags *flags;
	uint32_t stop_at, calibrate_at, revert_at; /* set those flags then (0: never) */
	int nled;
	uint32_t led_t[4096];
	int led_v[4096];
	/* jobs */
	int njobs;
	int kind[8];
	uint32_t started[8];
	uint32_t done_at[8]; /* when the loop saw job i end */
	uint32_t duration_ms;
	int stage[8];	 /* the outcome of job i */
	int start_fails; /* jobs cannot start */
	int polls_after_done;
};

static void sim_events(struct sim *s)
{
	if (s->stop_at && s->now >= s->stop_at)
		s->flags->stop = 1;
	if (s->calibrate_at && s->now >= s->calibrate_at) {
		s->flags->calibrate = 1;
		s->calibrate_at = 0;
	}
	if (s->revert_at && s->now >= s->revert_at) {
		s->flags->revert = 1;
		s->revert_at = 0;
	}
}

static int sim_level(const struct sim *s, uint32_t t)
{
	int i;

	for (i = 0; i < s->npresses; i++)
		if (t >= s->presses[i].down && t < s->presses[i].up)
			return 1;
	return 0;
}

static int sim_read(void *ctx)
{
	struct sim *s = ctx;

	return sim_level(s, s->now);
}

static int sim_write(void *ctx, int on)
{
	struct sim *s = ctx;

	ck_assert_int_lt(s->nled, 4096);
	s->led_t[s->nled] = s->now;
	s->led_v[s->nled++] = on;
	return 0;
}

/* The next press edge after now, or 0. */
static uint32_t sim_next_edge(const struct sim *s)
{
	uint32_t best = 0;
	int i;

	for (i = 0; i < s->npresses; i++) {
		uint32_t e[2] = {s->presses[i].down, s->presses[i].up};
		int k;

		for (k = 0; k < 2; k++)
			if (e[k] > s->now && (!best || e[k] < best))
				best = e[k];
	}
	return best;
}

static int sim_wait_edge(void *ctx, int timeout_ms, struct catacal_gpio_edge *edges, int max)
{
	struct sim *s = ctx;
	uint32_t e = sim_next_edge(s);

	if (e && e - s->now <= (uint32_t)timeout_ms) {
		s->now = e;
		if (max > 0) {
			edges[0].t_ms = e;
			edges[0].pressed = sim_level(s, e);
		}
		sim_events(s);
		return 1;
	}
	s->now += (uint32_t)timeout_ms;
	sim_events(s);
	return 0;
}

static void sim_sleep(void *ctx, int ms)
{
	struct sim *s = ctx;

	s->now += (uint32_t)ms;
	sim_events(s);
}

static uint32_t sim_now(void *ctx)
{
	return ((struct sim *)ctx)->now;
}

static int job_start(void *ctx, int kind)
{
	struct sim *s = ctx;

	ck_assert_int_lt(s->njobs, 8);
	if (s->start_fails)
		return -1;
	s->kind[s->njobs] = kind;
	s->started[s->njobs++] = s->now;
	return 0;
}

static int job_poll(void *ctx, struct robotd_outcome *out)
{
	struct sim *s = ctx;
	int j = s->njobs - 1;

	ck_assert_int_ge(j, 0);
	if (s->now - s->started[j] < s->duration_ms)
		return 0;
	s->done_at[j] = s->now;
	memset(out, 0, sizeof *out);
	out->kind = s->kind[j];
	out->stage = s->stage[j];
	if (out->stage == ROBOTD_STAGE_OK)
		snprintf(out->gen, sizeof out->gen, "gen-%06d", j + 1);
	return 1;
}

/* The LED's level at @p t, from the writes the simulation recorded. */
static int led_at(const struct sim *s, uint32_t t)
{
	int i, v = 0;

	for (i = 0; i < s->nled && s->led_t[i] <= t; i++)
		v = s->led_v[i];
	return v;
}

/* Check the LED shows pattern @p mode (@p code) from @p from to @p to, ms by ms. */
static void expect_pattern(const struct sim *s, uint32_t from, uint32_t to, uint32_t start,
			   int mode, int code)
{
	uint32_t t;

	for (t = from; t < to; t++) {
		int want = catacal_led_pattern(mode, code, t - start, NULL);

		ck_assert_msg(led_at(s, t) == want,
			      "LED at %u ms: %d, the pattern %d (code %d) "
			      "started at %u says %d",
			      t, led_at(s, t), mode, code, start, want);
	}
}

static struct robotd_config loop_cfg;
static struct robotd_log quiet_log; /* f = NULL: no output */

static void sim_loop(struct sim *s, struct robotd_flags *f, struct robotd_loop *l, int gpio,
		     struct catacal_gpio **g)
{
	struct catacal_gpio_options o;
	struct catacal_gpio_io io = {s, sim_read, sim_write, sim_wait_edge, sim_sleep, sim_now};
	struct catacal_diag d;

	memset(f, 0, sizeof *f);
	s->flags = f;
	memset(&loop_cfg, 0, sizeof loop_cfg);
	loop_cfg.result_s = 3;
	memset(l, 0, sizeof *l);
	l->cfg = &loop_cfg;
	l->log = &quiet_log;
	l->jobs.ctx = s;
	l->jobs.start = job_start;
	l->jobs.poll = job_poll;
	l->clock.ctx = s;
	l->clock.now_ms = sim_now;
	l->clock.sleep_ms = sim_sleep;
	l->flags = f;
	l->tick_ms = 100;
	*g = NULL;
	if (gpio) {
		catacal_gpio_options_default(&o);
		ck_assert_msg(catacal_gpio_open_io(&o, &io, 1, 1, g, &d) == CATACAL_OK, "%s",
			      d.msg);
		l->gpio = *g;
	}
}

START_TEST(t_loop_button)
{
	/* a click, a click while busy, a long press; then SIGTERM */
	static const struct press presses[] = {{1000, 1100}, {2000, 2080}, {8000, 10500}};
	static struct sim s;
	struct robotd_flags f;
	struct robotd_loop l;
	struct catacal_gpio *g;
	uint32_t cal_start, cal_end, rev_start, rev_end;

	memset(&s, 0, sizeof s);
	s.presses = presses;
	s.npresses = 3;
	s.duration_ms = 2000;
	s.stage[0] = ROBOTD_STAGE_OK;
	s.stage[1] = ROBOTD_STAGE_REVERT; /* the revert fails: error code 7 */
	s.stop_at = 16000;
	sim_loop(&s, &f, &l, 1, &g);
	l.installed = 1;
	ck_assert_int_eq(robotd_loop_run(&l), 0);

	/* the jobs: a calibration at the click's release + debounce, a revert at the long
	 * press (held 2000 ms after its 30 ms debounce); the click while busy did nothing */
	ck_assert_int_eq(s.njobs, 2);
	ck_assert_int_eq(s.kind[0], ROBOTD_JOB_CALIBRATE);
	ck_assert_int_eq(s.kind[1], ROBOTD_JOB_REVERT);
	cal_start = s.started[0];
	rev_start = s.started[1];
	ck_assert_uint_eq(cal_start, 1100 + 30);
	ck_assert_uint_eq(rev_start, 8000 + 30 + 2000);
	/* a job's end is seen at the next look, within one tick */
	cal_end = s.done_at[0];
	rev_end = s.done_at[1];
	ck_assert_uint_ge(cal_end, cal_start + 2000);
	ck_assert_uint_lt(cal_end, cal_start + 2000 + 100);
	ck_assert_uint_ge(rev_end, rev_start + 2000);
	ck_assert_uint_lt(rev_end, rev_start + 2000 + 100);
	ck_assert_int_eq(l.jobs_done, 2);
	ck_assert_int_eq(l.last.stage, ROBOTD_STAGE_REVERT);

	/* the LED, millisecond by millisecond: heartbeat, busy, success for result_s, heartbeat,
	 * busy, error 7 for result_s, heartbeat; off at the end */
	expect_pattern(&s, 0, cal_start, 0, CATACAL_LED_HEARTBEAT, 0);
	expect_pattern(&s, cal_start, cal_end, cal_start, CATACAL_LED_FAST, 0);
	expect_pattern(&s, cal_end, cal_end + 3000, cal_end, CATACAL_LED_ON, 0);
	expect_pattern(&s, cal_end + 3000, rev_start, cal_end + 3000, CATACAL_LED_HEARTBEAT, 0);
	expect_pattern(&s, rev_start, rev_end, rev_start, CATACAL_LED_FAST, 0);
	expect_pattern(&s, rev_end, rev_end + 3000, rev_end, CATACAL_LED_CODE, 7);
	expect_pattern(&s, rev_end + 3000, 16000, rev_end + 3000, CATACAL_LED_HEARTBEAT, 0);
	ck_assert_int_eq(led_at(&s, 0xFFFFFFFFu), 0);
	catacal_gpio_close(g);
}
END_TEST

/* Without GPIO: signals start the jobs; a stop while a job runs waits for it. */
START_TEST(t_loop_signals)
{
	static struct sim s;
	struct robotd_flags f;
	struct robotd_loop l;
	struct catacal_gpio *g;

	memset(&s, 0, sizeof s);
	s.duration_ms = 1500;
	s.stage[0] = ROBOTD_STAGE_DETECT;
	s.stage[1] = ROBOTD_STAGE_OK;
	s.calibrate_at = 500;
	s.revert_at = 1000; /* while busy: ignored */
	s.stop_at = 0;
	sim_loop(&s, &f, &l, 0, &g);
	l.installed = 0;
	/* first run: a calibration that fails, then nothing until... */
	s.stop_at = 5000;
	ck_assert_int_eq(robotd_loop_run(&l), 0);
	ck_assert_int_eq(s.njobs, 1);
	ck_assert_int_eq(s.kind[0], ROBOTD_JOB_CALIBRATE);
	ck_assert_uint_eq(s.started[0], 500);
	ck_assert_int_eq(l.installed, 0);
	ck_assert_int_eq(f.revert, 0); /* consumed, not kept for later */

	/* a stop that comes while a job runs: the loop returns once it has ended */
	memset(&s, 0, sizeof s);
	s.duration_ms = 1500;
	s.stage[0] = ROBOTD_STAGE_OK;
	s.calibrate_at = 200;
	s.stop_at = 700;
	sim_loop(&s, &f, &l, 0, &g);
	ck_assert_int_eq(robotd_loop_run(&l), 0);
	ck_assert_int_eq(s.njobs, 1);
	ck_assert_uint_ge(s.done_at[0], s.started[0] + 1500);
	ck_assert_uint_lt(s.done_at[0], s.started[0] + 1500 + 100);
	ck_assert_uint_eq(s.now, s.done_at[0]); /* and returned right then */
	ck_assert_int_eq(l.jobs_done, 1);
	ck_assert_int_eq(l.installed, 1);
}
END_TEST

/* --once and --revert: one job, the exit status from its outcome, the LED off after. */
START_TEST(t_loop_once)
{
	static struct sim s;
	struct robotd_flags f;
	struct robotd_loop l;
	struct catacal_gpio *g;
	int stage;

	for (stage = ROBOTD_STAGE_OK; stage <= ROBOTD_STAGE_ACCEPT; stage += ROBOTD_STAGE_ACCEPT) {
		memset(&s, 0, sizeof s);
		s.duration_ms = 700;
		s.stage[0] = stage;
		sim_loop(&s, &f, &l, 1, &g);
		l.installed = 0;
		l.once = ROBOTD_JOB_CALIBRATE;
		ck_assert_int_eq(robotd_loop_run(&l), stage == ROBOTD_STAGE_OK ? 0 : 1);
		ck_assert_int_eq(s.njobs, 1);
		ck_assert_uint_eq(s.started[0], 0);
		expect_pattern(&s, 0, 700, 0, CATACAL_LED_FAST, 0);
		ck_assert_int_eq(led_at(&s, 0xFFFFFFFFu), 0);
		catacal_gpio_close(g);
	}
	/* a job that cannot start: --once fails at once; the daemon shows it and goes on */
	memset(&s, 0, sizeof s);
	s.start_fails = 1;
	sim_loop(&s, &f, &l, 1, &g);
	l.once = ROBOTD_JOB_REVERT;
	ck_assert_int_eq(robotd_loop_run(&l), 1);
	ck_assert_int_eq(l.last.stage, ROBOTD_STAGE_REVERT);
	ck_assert_int_eq(led_at(&s, 0xFFFFFFFFu), 0);
	catacal_gpio_close(g);
	memset(&s, 0, sizeof s);
	s.start_fails = 1;
	s.calibrate_at = 1000;
	s.stop_at = 5000;
	sim_loop(&s, &f, &l, 1, &g);
	l.installed = 1;
	ck_assert_int_eq(robotd_loop_run(&l), 0);
	ck_assert_int_eq(l.jobs_done, 1);
	expect_pattern(&s, 0, 1000, 0, CATACAL_LED_HEARTBEAT, 0);
	expect_pattern(&s, 1000, 4000, 1000, CATACAL_LED_CODE, ROBOTD_STAGE_CAMERA);
	expect_pattern(&s, 4000, 5000, 4000, CATACAL_LED_HEARTBEAT, 0);
	catacal_gpio_close(g);

	/* idle without a calibration: the slow blink */
	memset(&s, 0, sizeof s);
	s.stop_at = 3000;
	sim_loop(&s, &f, &l, 1, &g);
	l.installed = 0;
	ck_assert_int_eq(robotd_loop_run(&l), 0);
	expect_pattern(&s, 0, 3000, 0, CATACAL_LED_SLOW, 0);
	catacal_gpio_close(g);
}
END_TEST

/* ---- the jobs on a rendered image -------------------------------------------------------------
 */

/* A configuration for the rendered test scene (file source) installing into @p dir. */
static void job_config(struct robotd_config *c, const char *device, const char *dir,
		       const char *extra)
{
	char text[2048];
	struct catacal_diag d;

	snprintf(text, sizeof text,
		 "catacal_robotd = 1\ndevice = file:%s\npattern = %s\ninstall_dir = %s\n"
		 "view.pano = pano\nview.pano.height = 360\nview.pano.elev-min = -58\n"
		 "view.pano.elev-max = 16\nview.front = perspective\nview.front.pitch = -30\n"
		 "view.front.fov = 100\n%s",
		 device, PATTERN, dir, extra ? extra : "");
	ck_assert_msg(robotd_config_parse(text, "job.conf", tu_tmpdir(), c, &d) == CATACAL_OK, "%s",
		      d.msg);
}

/* The test scene: a render of another camera than the bundled samples, with its truth. */
static void render_scene(void)
{
	static int done;

	if (done)
		return;
	ck_assert_int_eq(tu_run(NULL,
				"'%s/bin/catacal-render' --pattern '%s' --size 640x480 --centre "
				"331.2,228.4 --k 4.4 --alpha 420 --delta -0.5,0.8,-4.2 --psi 1.1 "
				"--blur 0.7 --noise 2 --seed 7 -o '%s' --truth '%s'",
				BUILD_DIR, PATTERN, tu_tmp("scene.pgm"), tu_tmp("scene.truth")),
			 0);
	/* and an image with no pattern in it: flat gray */
	{
		static unsigned char flat[15 + 320 * 240];

		memcpy(flat, "P5\n320 240\n255\n", 15);
		memset(flat + 15, 128, sizeof flat - 15);
		tu_write_file(tu_tmp("flat.pgm"), flat, sizeof flat);
	}
	done = 1;
}

/* The calibration issue's tolerances (those of tests/vm's params check), for a render. */
static void expect_truth(const char *params_path)
{
	struct catacal_truth t;
	struct catacal_params p;
	struct catacal_diag d;
	double xa, ga, xb, gb;

	ck_assert_msg(catacal_truth_read(tu_tmp("scene.truth"), &t, &d) == CATACAL_OK, "%s", d.msg);
	ck_assert_msg(catacal_params_read(params_path, &p, &d) == CATACAL_OK, "%s", d.msg);
	catacal_model_to_unified(&p.model, &xa, &ga);
	catacal_model_to_unified(&t.params.model, &xb, &gb);
	printf("robotd: errors against the truth: u0 %.4f px, v0 %.4f px, k %.3f %%, alpha "
	       "%.3f %%, gamma %.4f %%, RMS %.4f px\n",
	       fabs(p.model.u0 - t.params.model.u0), fabs(p.model.v0 - t.params.model.v0),
	       100 * fabs(p.model.k / t.params.model.k - 1),
	       100 * fabs(p.model.alpha / t.params.model.alpha - 1), 100 * fabs(ga / gb - 1),
	       p.residual_rms_px);
	ck_assert(fabs(p.model.u0 - t.params.model.u0) <= 0.05);
	ck_assert(fabs(p.model.v0 - t.params.model.v0) <= 0.05);
	ck_assert(fabs(ga / gb - 1) <= 0.001);
	ck_assert(fabs(p.model.k / t.params.model.k - 1) <= 0.01);
	ck_assert(fabs(p.model.alpha / t.params.model.alpha - 1) <= 0.01);
	ck_assert(p.has_residuals && p.residual_rms_px <= 0.05);
	ck_assert_int_eq(p.width, 640);
	ck_assert_int_eq(p.height, 480);
	catacal_truth_free(&t);
}

START_TEST(t_job_calibrate)
{
	static struct robotd_config c;
	struct robotd_job_options o = {&quiet_log, 0, NULL};
	struct robotd_outcome out;
	struct install_gen g;
	struct catacal_params p;
	struct catacal_lut lut;
	struct catacal_diag d;
	char path[512], *a, *b;
	char *dir = strdup(tu_tmp("job")); /* tu_tmp()'s buffers are reused */

	render_scene();
	job_config(&c, tu_tmp("scene.pgm"), dir, NULL);
	ck_assert_int_eq(robotd_calibrate(&c, &o, &out), ROBOTD_STAGE_OK);
	ck_assert_str_eq(out.gen, "gen-000001");
	ck_assert_int_ge(out.points, 60);
	ck_assert_msg(install_current(dir, &g, &d) == CATACAL_OK, "%s", d.msg);
	ck_assert_int_eq(g.nfiles, 5); /* params, 2 tables, points, capture */
	snprintf(path, sizeof path, "%s/current/camera.params", dir);
	expect_truth(path);

	/* the same calibration as catacal-calib's, byte for byte */
	ck_assert_int_eq(tu_run(NULL, "'%s/bin/catacal-calib' -q -p '%s' '%s' -o '%s'", BUILD_DIR,
				PATTERN, tu_tmp("scene.pgm"), tu_tmp("calib.params")),
			 0);
	a = tu_read_file(path, NULL);
	b = tu_read_file(tu_tmp("calib.params"), NULL);
	ck_assert(a && b && strcmp(a, b) == 0);
	free(a);
	free(b);

	/* the tables belong to that calibration and have the configured sizes */
	ck_assert(catacal_params_read(path, &p, &d) == CATACAL_OK);
	snprintf(path, sizeof path, "%s/current/pano.lut", dir);
	ck_assert_msg(catacal_lut_read(path, &p.model, &lut, &d) == CATACAL_OK, "%s", d.msg);
	ck_assert_int_eq(lut.width, 1440);
	ck_assert_int_eq(lut.height, 360);
	ck_assert_int_eq(lut.source.width, 640);
	catacal_lut_free(&lut);
	snprintf(path, sizeof path, "%s/current/front.lut", dir);
	ck_assert_msg(catacal_lut_read(path, &p.model, &lut, &d) == CATACAL_OK, "%s", d.msg);
	ck_assert_int_eq(lut.view.kind, CATACAL_VIEW_PERSPECTIVE);
	catacal_lut_free(&lut);

	/* a dry run installs nothing */
	o.dry_run = 1;
	ck_assert_int_eq(robotd_calibrate(&c, &o, &out), ROBOTD_STAGE_OK);
	ck_assert_str_eq(out.gen, "");
	ck_assert(strstr(out.msg, "dry run: would install 5 files"));
	ck_assert(install_current(dir, &g, &d) == CATACAL_OK && strcmp(g.name, "gen-000001") == 0);
	ck_assert_int_eq(robotd_revert(&c, &o, &out), ROBOTD_STAGE_REVERT); /* no previous */
	o.dry_run = 0;

	/* a second one, and the revert */
	ck_assert_int_eq(robotd_calibrate(&c, &o, &out), ROBOTD_STAGE_OK);
	ck_assert_str_eq(out.gen, "gen-000002");
	ck_assert_int_eq(robotd_revert(&c, &o, &out), ROBOTD_STAGE_OK);
	ck_assert_str_eq(out.gen, "gen-000001");
	ck_assert(install_current(dir, &g, &d) == CATACAL_OK &&
		  strcmp(g.previous, "gen-000002") == 0);

	/* aspect = rim on non-square pixels (1.04) with the rim drawn: measured, and the same
	 * calibration as catacal-calib --aspect rim */
	{
		static const char asp[] =
		    "catacal_params = 1\nimage_width = 640\nimage_height = 480\n"
		    "u0_px = 321.3\nv0_px = 238.1\nk = 3.92\nalpha_px = 391.44\n"
		    "dx_mm = 0.6\ndy_mm = -0.4\ndz_mm = -3.7\npsi_rad = 0.3\n"
		    "aspect = 1.04\n";

		tu_write_file(tu_tmp("asp.params"), asp, strlen(asp));
		ck_assert_int_eq(
		    tu_run(NULL,
			   "'%s/bin/catacal-render' -p '%s' --noise 2 --blur 0.7 --rim 220 "
			   "-o '%s' && '%s/bin/catacal-calib' -q -p '%s' --aspect rim '%s' "
			   "-o '%s'",
			   BUILD_DIR, tu_tmp("asp.params"), tu_tmp("asp.pgm"), BUILD_DIR, PATTERN,
			   tu_tmp("asp.pgm"), tu_tmp("asp-calib.params")),
		    0);
		job_config(&c, tu_tmp("asp.pgm"), dir, "aspect = rim\n");
		ck_assert_int_eq(robotd_calibrate(&c, &o, &out), ROBOTD_STAGE_OK);
		snprintf(path, sizeof path, "%s/current/camera.params", dir);
		ck_assert(catacal_params_read(path, &p, &d) == CATACAL_OK);
		ck_assert_msg(fabs(p.model.aspect - 1.04) < 1e-3, "aspect %.5f", p.model.aspect);
		a = tu_read_file(path, NULL);
		b = tu_read_file(tu_tmp("asp-calib.params"), NULL);
		ck_assert(a && b && strcmp(a, b) == 0);
		free(a);
		free(b);
	}
	free(dir);
}
END_TEST

/* Each stage's failure: its stage, a message, the installed set untouched. */
START_TEST(t_job_failures)
{
	static struct robotd_config c;
	struct robotd_flags flags;
	struct robotd_job_options o = {&quiet_log, 0, NULL};
	struct robotd_outcome out;
	struct install_gen g;
	struct catacal_diag d;
	char path[512];
	char *dir = strdup(tu_tmp("fail")), *notadir = strdup(tu_tmp("notadir"));
	struct stat st;

	render_scene();
	job_config(&c, tu_tmp("scene.pgm"), dir, NULL);
	ck_assert_int_eq(robotd_calibrate(&c, &o, &out), ROBOTD_STAGE_OK);
	snprintf(path, sizeof path, "%s/failed-capture.pgm", dir);

	job_config(&c, tu_tmp("missing.pgm"), dir, NULL);
	ck_assert_int_eq(robotd_calibrate(&c, &o, &out), ROBOTD_STAGE_CAMERA);
	ck_assert_msg(strstr(out.msg, "missing.pgm"), "%s", out.msg);
	ck_assert(strstr(out.hint, "cable"));
	ck_assert_int_ne(stat(path, &st), 0); /* no image: nothing kept */

	job_config(&c, tu_tmp("scene.pgm"), dir, "size = 320x240\n");
	ck_assert_int_eq(robotd_calibrate(&c, &o, &out), ROBOTD_STAGE_CAMERA);
	ck_assert_msg(strstr(out.msg, "is 640x480, but the configuration says size = 320x240"),
		      "%s", out.msg);

	job_config(&c, tu_tmp("flat.pgm"), dir, NULL);
	ck_assert_int_eq(robotd_calibrate(&c, &o, &out), ROBOTD_STAGE_DETECT);
	ck_assert(out.rc <= CATACAL_E_DETECT && out.rc > CATACAL_E_DETECT - 40);
	ck_assert(strstr(out.hint, "evenly lit"));
	ck_assert_int_eq(stat(path, &st), 0); /* the failed image is kept */
	unlink(path);

	job_config(&c, tu_tmp("scene.pgm"), dir, "max_rms_px = 0.001\n");
	ck_assert_int_eq(robotd_calibrate(&c, &o, &out), ROBOTD_STAGE_ACCEPT);
	ck_assert_msg(strstr(out.msg, "is above max_rms_px = 0.001"), "%s", out.msg);
	ck_assert_int_eq(stat(path, &st), 0);
	job_config(&c, tu_tmp("scene.pgm"), dir, "min_points = 100\n");
	ck_assert_int_eq(robotd_calibrate(&c, &o, &out), ROBOTD_STAGE_ACCEPT);
	ck_assert_msg(strstr(out.msg, "fewer than min_points = 100"), "%s", out.msg);
	job_config(&c, tu_tmp("scene.pgm"), dir, "max_error_px = 0.001\n");
	ck_assert_int_eq(robotd_calibrate(&c, &o, &out), ROBOTD_STAGE_ACCEPT);
	ck_assert_msg(strstr(out.msg, "is above max_error_px"), "%s", out.msg);
	job_config(&c, tu_tmp("scene.pgm"), dir, "max_crossval_px = 0.001\n");
	ck_assert_int_eq(robotd_calibrate(&c, &o, &out), ROBOTD_STAGE_ACCEPT);
	ck_assert_msg(strstr(out.msg, "is above max_crossval_px"), "%s", out.msg);
	job_config(&c, tu_tmp("scene.pgm"), dir, "max_crossval_px = 1\ncrossval = 15,0\n");
	ck_assert_int_eq(robotd_calibrate(&c, &o, &out), ROBOTD_STAGE_ACCEPT);
	ck_assert_msg(strstr(out.msg, "there is no cross-validation"), "%s", out.msg);

	/* the printed pattern is not the configured one (spacing 10.5 mm, not 10): the same
	 * acceptance rule as catacal-calib refuses it as a poor fit, with its own LED code */
	{
		static const char wrong[] = "catacal_pattern = 1\ndiameter_mm = 55\n"
					    "vertical_lines = 17\nhorizontal_lines = 6\n"
					    "spacing_mm = 10.5\nline_width_mm = 1\ntop_z_mm = 0\n"
					    "margin_mm = 5\n";
		int32_t next;

		tu_write_file(tu_tmp("wrong.pattern"), wrong, sizeof wrong - 1);
		ck_assert_int_eq(
		    tu_run(NULL,
			   "'%s/bin/catacal-render' --pattern '%s' --size 640x480 --centre "
			   "331.2,228.4 --k 4.4 --alpha 420 --delta -0.5,0.8,-4.2 --psi 1.1 "
			   "--blur 0.7 --noise 2 --seed 7 -o '%s'",
			   BUILD_DIR, tu_tmp("wrong.pattern"), tu_tmp("wrong.pgm")),
		    0);
		job_config(&c, tu_tmp("wrong.pgm"), dir, NULL);
		ck_assert_int_eq(robotd_calibrate(&c, &o, &out), ROBOTD_STAGE_POOR_FIT);
		ck_assert_int_eq(out.rc, CATACAL_E_SOLVE_POOR_FIT);
		ck_assert_msg(strstr(out.msg, "times the measurement noise"), "%s", out.msg);
		ck_assert(strstr(out.hint, "straighten the mirror"));
		ck_assert_str_eq(robotd_stage_name(ROBOTD_STAGE_POOR_FIT), "poor fit");
		ck_assert(ROBOTD_STAGE_POOR_FIT <= CATACAL_LED_MAX_CODE);
		ck_assert_int_eq(catacal_led_pattern(CATACAL_LED_CODE, ROBOTD_STAGE_POOR_FIT, 0, &next),
				 1);
		ck_assert_int_ge(next, 0);
		ck_assert_int_eq(stat(path, &st), 0); /* the failed image is kept */
	}

	/* a stop request: nothing installed */
	memset(&flags, 0, sizeof flags);
	flags.stop = 1;
	o.flags = &flags;
	job_config(&c, tu_tmp("scene.pgm"), dir, NULL);
	ck_assert_int_eq(robotd_calibrate(&c, &o, &out), ROBOTD_STAGE_STOPPED);
	o.flags = NULL;

	/* the install directory cannot be written: a file where it should be */
	tu_write_file(notadir, "x", 1);
	job_config(&c, tu_tmp("scene.pgm"), notadir, "save_capture = no\n");
	ck_assert_int_eq(robotd_calibrate(&c, &o, &out), ROBOTD_STAGE_INSTALL);
	ck_assert_msg(strstr(out.msg, "notadir"), "%s", out.msg);

	/* through all that, the first set stayed */
	ck_assert(install_current(dir, &g, &d) == CATACAL_OK);
	ck_assert_str_eq(g.name, "gen-000001");
	ck_assert_int_eq(g.nfiles, 5);

	/* aspect = rim on a render whose mirror rim is not drawn: the detection stage fails
	 * at the aspect step (catacal-calib --aspect rim says the same) */
	job_config(&c, tu_tmp("scene.pgm"), dir, "aspect = rim\n");
	ck_assert(c.chain.aspect_rim);
	ck_assert_int_eq(robotd_calibrate(&c, &o, &out), ROBOTD_STAGE_DETECT);
	ck_assert_msg(strstr(out.msg, "aspect = rim: the mirror rim is not seen well enough"), "%s",
		      out.msg);
	ck_assert(strstr(out.hint, "aspect = A"));
	ck_assert(install_current(dir, &g, &d) == CATACAL_OK && strcmp(g.name, "gen-000001") == 0);
	free(dir);
	free(notadir);
}
END_TEST

/* ---- the daemon ----------------------------------------------------------------------------- */

static void write_config(const char *name, const char *device, const char *dir)
{
	char text[2048];

	snprintf(text, sizeof text,
		 "catacal_robotd = 1\ndevice = file:%s\npattern = %s\ninstall_dir = %s\n"
		 "view.pano = pano\nview.pano.height = 360\n",
		 device, PATTERN, dir);
	tu_write_file(tu_tmp(name), text, strlen(text));
}

START_TEST(t_tool_once)
{
	char *out = NULL;
	int rc;

	render_scene();
	write_config("once.conf", tu_tmp("scene.pgm"), tu_tmp("once"));
	rc = tu_run(&out, "'%s' -c '%s' --once --no-gpio", ROBOTD, tu_tmp("once.conf"));
	ck_assert_msg(rc == 0, "%s", out);
	ck_assert_msg(strstr(out, "no calibration installed yet") &&
			  strstr(out, "calibration succeeded") && strstr(out, "gen-000001"),
		      "%s", out);
	/* timestamps: "YYYY-MM-DD HH:MM:SS.mmm level: " */
	{
		int y, mo, da, h, mi, se, ms;
		char level[16];

		ck_assert_int_eq(sscanf(out, "%d-%d-%d %d:%d:%d.%d %15[a-z]:", &y, &mo, &da, &h,
					&mi, &se, &ms, level),
				 8);
	}
	free(out);
	{
		char path[512];

		snprintf(path, sizeof path, "%s/current/camera.params", tu_tmp("once"));
		expect_truth(path);
	}
	/* under systemd the lines carry journald priorities */
	rc = tu_run(&out, "JOURNAL_STREAM=8:1 '%s' -c '%s' --once --dry-run", ROBOTD,
		    tu_tmp("once.conf"));
	ck_assert_msg(rc == 0 && strncmp(out, "<5>", 3) == 0 && strstr(out, "\n<6>"), "%s", out);
	free(out);

	/* a failure: exit status 1, the stage, what to try; nothing installed */
	write_config("flat.conf", tu_tmp("flat.pgm"), tu_tmp("once"));
	rc = tu_run(&out, "'%s' -c '%s' --once --no-gpio", ROBOTD, tu_tmp("flat.conf"));
	ck_assert_msg(rc == 1 && strstr(out, "error: calibration failed at the detection stage") &&
			  strstr(out, "Try: ") && strstr(out, "failed-capture.pgm"),
		      "%d %s", rc, out);
	free(out);
	rc = tu_run(&out, "'%s' -c '%s' --status", ROBOTD, tu_tmp("once.conf"));
	ck_assert_msg(rc == 0 && strstr(out, "current: ") && strstr(out, "gen-000001, installed") &&
			  strstr(out, "verified") && strstr(out, "pano.lut") &&
			  strstr(out, "previous: none"),
		      "%s", out);
	free(out);

	/* a second set; revert; revert again */
	rc = tu_run(&out, "'%s' -c '%s' --once", ROBOTD, tu_tmp("once.conf"));
	ck_assert_msg(rc == 0 && strstr(out, "gen-000002"), "%s", out);
	free(out);
	rc = tu_run(&out, "'%s' -c '%s' --revert", ROBOTD, tu_tmp("once.conf"));
	ck_assert_msg(rc == 0 && strstr(out, "reverted to gen-000001"), "%s", out);
	free(out);
	rc = tu_run(&out, "'%s' -c '%s' --status", ROBOTD, tu_tmp("once.conf"));
	ck_assert_msg(rc == 0 && strstr(out, "gen-000001, installed") &&
			  strstr(out, "previous: gen-000002"),
		      "%s", out);
	free(out);

	/* refusals */
	rc = tu_run(&out, "'%s' -c '%s'", ROBOTD, tu_tmp("once.conf"));
	ck_assert_msg(rc == 1 && strstr(out, "no button_line or led_line"), "%s", out);
	free(out);
	/* GPIO lines that cannot be had: the daemon refuses to run, --once goes on without */
	{
		char *conf = tu_read_file(tu_tmp("once.conf"), NULL), text[2048];

		ck_assert_ptr_nonnull(conf);
		snprintf(text, sizeof text, "%sbutton_chip = %s\nbutton_line = 17\nled_chip = %s\n"
			 "led_line = 27\n", conf, tu_tmp("nochip"), tu_tmp("nochip"));
		free(conf);
		tu_write_file(tu_tmp("gpio.conf"), text, strlen(text));
	}
	rc = tu_run(&out, "'%s' -c '%s'", ROBOTD, tu_tmp("gpio.conf"));
	ck_assert_msg(rc == 1 && strstr(out, "nochip") && strstr(out, "cannot open") &&
			  strstr(out, "or run with --no-gpio"),
		      "%s", out);
	free(out);
	rc = tu_run(&out, "'%s' -c '%s' --once", ROBOTD, tu_tmp("gpio.conf"));
	ck_assert_msg(rc == 0 && strstr(out, "going on without the LED") &&
			  strstr(out, "calibration succeeded"),
		      "%s", out);
	free(out);
	tu_write_file(tu_tmp("bad.conf"), "catacal_robotd = 1\nskip = many\n", 31);
	rc = tu_run(&out, "'%s' -c '%s' --once", ROBOTD, tu_tmp("bad.conf"));
	ck_assert_msg(rc == 1 && strstr(out, "bad.conf:2: skip = 'many': not an integer"), "%s",
		      out);
	free(out);
	rc = tu_run(&out, "'%s' -c '%s' --once --status", ROBOTD, tu_tmp("once.conf"));
	ck_assert_msg(rc == 1 && strstr(out, "do not go together"), "%s", out);
	free(out);
	rc = tu_run(&out, "'%s' -c '%s' --check-config", ROBOTD, tu_tmp("once.conf"));
	ck_assert_msg(rc == 0 && strstr(out, "view pano: pano 1440x360 -> pano.lut"), "%s", out);
	free(out);
}
END_TEST

/* -c -: the configuration from stdin, its relative paths from the current directory; the
 * same summary as from the file but for its name, and its errors named "stdin". */
START_TEST(t_tool_stdin_config)
{
	static const char conf[] = "catacal_robotd = 1\npattern = paper.pattern\n"
				   "install_dir = inst\ndevice = /dev/video9\nview.pano = pano\n";
	char *a, *b;
	int rc;

	ck_assert_int_eq(tu_run(NULL, "mkdir -p '%s' && cp '%s' '%s'", tu_tmp("stdin"), PATTERN,
				tu_tmp("stdin/paper.pattern")),
			 0);
	tu_write_file(tu_tmp("stdin/robotd.conf"), conf, sizeof conf - 1);
	rc = tu_run(&a, "cd '%s' && '%s' -c - --check-config < robotd.conf", tu_tmp("stdin"),
		    ROBOTD);
	ck_assert_msg(rc == 0 && strncmp(a, "config stdin\n", 13) == 0, "%d: %s", rc, a);
	rc = tu_run(&b, "cd / && '%s' -c '%s' --check-config", ROBOTD, tu_tmp("stdin/robotd.conf"));
	ck_assert_msg(rc == 0 && strchr(a, '\n') && strchr(b, '\n'), "%d: %s", rc, b);
	ck_assert_str_eq(strchr(a, '\n'), strchr(b, '\n'));
	free(a);
	free(b);
	/* from elsewhere, the relative pattern is not found: read from the current directory */
	rc = tu_run(&a, "cd / && '%s' -c - --check-config < '%s'", ROBOTD,
		    tu_tmp("stdin/robotd.conf"));
	ck_assert_msg(rc == 1 && strstr(a, "/paper.pattern"), "%d: %s", rc, a);
	free(a);
	rc = tu_run(&a, "printf 'catacal_robotd = 1\\nskip = many\\n' | '%s' -c - --check-config",
		    ROBOTD);
	ck_assert_msg(rc == 1 && strstr(a, "stdin:2: skip = 'many': not an integer"), "%d: %s", rc,
		      a);
	free(a);
}
END_TEST

/* Read the log until it holds @p what (at most 20 s). */
static int wait_log(const char *path, const char *what, int nth)
{
	int i;

	for (i = 0; i < 1200; i++) { /* 60 s: a loaded machine */
		char *text = tu_read_file(path, NULL), *p = text;
		int found = 0;

		while (p && (p = strstr(p, what)) != NULL) {
			found++;
			p++;
		}
		free(text);
		if (found >= nth)
			return 1;
		usleep(50000);
	}
	return 0;
}

/* How many times @p what is in the log. */
static int log_count(const char *path, const char *what)
{
	char *text = tu_read_file(path, NULL), *p = text;
	int found = 0;

	while (p && (p = strstr(p, what)) != NULL) {
		found++;
		p++;
	}
	free(text);
	return found;
}

/*
 * Send @p sig until the log holds @p what @p nth times: the daemon ignores a signal that
 * comes while it is still busy with the job it just logged as finished.
 */
static int signal_until(pid_t pid, int sig, const char *log, const char *what, int nth)
{
	int tries, i;

	for (tries = 0; tries < 5; tries++) {
		int ignored = log_count(log, "ignored: busy");

		kill(pid, sig);
		for (i = 0; i < 1200; i++) { /* 60 s: a loaded machine */
			if (log_count(log, what) >= nth)
				return 1;
			if (log_count(log, "ignored: busy") != ignored)
				break; /* send it again */
			usleep(50000);
		}
	}
	return 0;
}

/* The daemon without GPIO: SIGUSR1 calibrates, SIGUSR2 reverts, SIGTERM stops it (0). */
START_TEST(t_tool_signals)
{
	const char *log = tu_tmp("daemon.log");
	char *text;
	pid_t pid;
	int status;

	render_scene();
	write_config("daemon.conf", tu_tmp("scene.pgm"), tu_tmp("daemon"));
	pid = fork();
	ck_assert_int_ge(pid, 0);
	if (pid == 0) {
		FILE *f = freopen(log, "w", stderr);

		if (!f)
			_exit(127);
		execl(ROBOTD, ROBOTD, "-c", tu_tmp("daemon.conf"), "--no-gpio", (char *)NULL);
		_exit(127);
	}
	ck_assert_msg(wait_log(log, "SIGUSR1 calibrates", 1), "the daemon did not start");
	ck_assert_msg(signal_until(pid, SIGUSR1, log, "calibration succeeded", 1),
		      "no calibration");
	/* the first set: nothing to revert to */
	ck_assert_msg(signal_until(pid, SIGUSR2, log, "revert failed", 1), "no revert");
	ck_assert_msg(signal_until(pid, SIGUSR1, log, "calibration succeeded", 2),
		      "no second calibration");
	ck_assert_msg(signal_until(pid, SIGUSR2, log, "reverted to gen-000001", 1), "no revert");
	kill(pid, SIGTERM);
	ck_assert_int_eq(waitpid(pid, &status, 0), pid);
	text = tu_read_file(log, NULL);
	ck_assert_msg(WIFEXITED(status) && WEXITSTATUS(status) == 0, "status %d\n%s", status, text);
	ck_assert_msg(strstr(text, "notice: stopped"), "%s", text);
	ck_assert_msg(strstr(text, "first calibration installed: there is no previous one"), "%s",
		      text);
	free(text);
}
END_TEST

/* systemd accepts the example unit (where systemd-analyze exists). */
START_TEST(t_unit_file)
{
	char *out = NULL;
	int rc;

	if (tu_run(NULL, "command -v systemd-analyze >/dev/null") != 0) {
		printf("t_unit_file: systemd-analyze not installed, skipped\n");
		return;
	}
	rc =
	    tu_run(&out,
		   "sed 's|/usr/local/bin/catacal-robotd|%s|' '%s/firmware/catacal-robotd.service'"
		   " > '%s' && systemd-analyze verify '%s'",
		   ROBOTD, TOP, tu_tmp("catacal-robotd.service"), tu_tmp("catacal-robotd.service"));
	ck_assert_msg(rc == 0 && (!out || !*out), "systemd-analyze verify: %d\n%s", rc, out);
	free(out);
}
END_TEST

Suite *catacal_suite_robotd(void);

Suite *catacal_suite_robotd(void)
{
	Suite *s = suite_create("robotd");
	TCase *tc = tu_tcase("config", 30);

	tcase_add_test(tc, t_config_example);
	tcase_add_test(tc, t_config_keys);
	tcase_add_test(tc, t_config_bad);
	tcase_add_test(tc, t_tool_stdin_config);
	suite_add_tcase(s, tc);
	tc = tu_tcase("config_bool", 60);
	tcase_add_test(tc, t_config_bad_bool);
	suite_add_tcase(s, tc);
	tc = tu_tcase("loop", 30);
	tcase_add_test(tc, t_loop_button);
	tcase_add_test(tc, t_loop_signals);
	tcase_add_test(tc, t_loop_once);
	suite_add_tcase(s, tc);
	tc = tu_tcase("jobs", 120);
	tcase_add_test(tc, t_job_calibrate);
	tcase_add_test(tc, t_job_failures);
	tcase_add_test(tc, t_tool_once);
	tcase_add_test(tc, t_unit_file);
	suite_add_tcase(s, tc);
	/* four calibrations by a separate daemon process: a hang guard for a loaded machine */
	tc = tu_tcase("signals", 300);
	tcase_add_test(tc, t_tool_signals);
	suite_add_tcase(s, tc);
	return s;
}
