/*
 * catacal-grab: capture gray frames from a V4L2 camera into PGM files, averaging M frames
 * of the static calibration scene into each one.
 */
#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "catacal.h"
#include "catacal/grab.h"
#include "grab_args.h"
#include "tool.h"

static const char *type_name(enum catacal_grab_ctrl_type t)
{
	switch (t) {
	case CATACAL_GRAB_CTRL_INT: return "int";
	case CATACAL_GRAB_CTRL_BOOL: return "bool";
	case CATACAL_GRAB_CTRL_MENU: return "menu";
	case CATACAL_GRAB_CTRL_BUTTON: return "button";
	case CATACAL_GRAB_CTRL_INTMENU: return "intmenu";
	default: return "other";
	}
}

/* --list: what the device is, its formats with their sizes, its controls. */
static void list_device(catacal_grab *g)
{
	struct catacal_grab_fmtdesc d;
	struct catacal_grab_control c;
	struct catacal_grab_info info;
	int i, j;

	catacal_grab_get_info(g, &info);
	printf("%s: %s (driver %s, %s)\n", info.device, info.card, info.driver, info.bus);
	printf("formats:\n");
	for (i = 0; catacal_grab_enum_format(g, i, &d) == CATACAL_OK; i++) {
		struct catacal_grab_size s;

		printf("  %s  %-28s %s\n", d.fourcc_text, d.description,
		       d.usable ? catacal_grab_format_name(d.usable) : "(not usable by catacal)");
		for (j = 0; catacal_grab_enum_size(g, d.fourcc, j, &s) == CATACAL_OK; j++) {
			if (s.stepwise)
				printf("        %dx%d .. %dx%d, steps %dx%d\n", s.width, s.height,
				       s.max_width, s.max_height, s.step_width, s.step_height);
			else
				printf("        %dx%d\n", s.width, s.height);
		}
	}
	printf("controls:\n");
	for (i = 0; catacal_grab_enum_control(g, i, &c) == CATACAL_OK; i++) {
		printf("  %-32s %-7s", c.key, type_name(c.type));
		if (c.type == CATACAL_GRAB_CTRL_INT)
			printf(" %lld .. %lld step %lld, default %lld, value %lld", (long long)c.minimum,
			       (long long)c.maximum, (long long)c.step, (long long)c.default_value,
			       (long long)c.value);
		else if (c.type != CATACAL_GRAB_CTRL_BUTTON && c.type != CATACAL_GRAB_CTRL_OTHER)
			printf(" default %lld, value %lld", (long long)c.default_value,
			       (long long)c.value);
		printf("%s%s\n", c.readonly ? " (read-only)" : "", c.inactive ? " (inactive)" : "");
		if (c.type == CATACAL_GRAB_CTRL_MENU || c.type == CATACAL_GRAB_CTRL_INTMENU) {
			int64_t v;
			char item[64];

			for (v = c.minimum; v <= c.maximum && v - c.minimum < 256; v++)
				if (catacal_grab_control_menu(g, c.id, v, item, sizeof item) == CATACAL_OK)
					printf("  %32s %lld: %s\n", "", (long long)v, item);
		}
	}
}

static void set_controls(catacal_grab *g, const struct grab_config *cfg, int quiet)
{
	struct catacal_diag diag;
	int i;

	for (i = 0; i < cfg->ncontrols; i++) {
		int64_t actual;

		if (catacal_grab_set_control(g, cfg->control_name[i], cfg->control_value[i], &actual,
		                             &diag))
			tool_die("%s (%s --list shows the device's controls)", diag.msg, tool_name());
		if (!quiet)
			fprintf(stderr, "%s: %s = %lld\n", tool_name(), cfg->control_name[i],
			        (long long)actual);
	}
	/* a value set on an inactive control does nothing: say so once all are set */
	for (i = 0; i < cfg->ncontrols; i++) {
		struct catacal_grab_control c;

		if (catacal_grab_find_control(g, cfg->control_name[i], &c, NULL) == CATACAL_OK &&
		    c.inactive)
			tool_warn("warning: %s is inactive, its value has no effect (is an automatic "
			          "mode on? e.g. auto_exposure=off)",
			          c.key);
	}
}

/* The run as JSON (catacal_grab 1), to cfg->json ("-": stdout), atomically. */
static void write_json(const struct grab_config *cfg, const struct catacal_grab_info *info)
{
	struct catacal_diag diag;
	char *buf = NULL;
	size_t len = 0;
	FILE *f = open_memstream(&buf, &len);

	tool_json_target(NULL, "catacal_grab", 1);
	if (!f)
		tool_die("out of memory");
	tool_json_head(f, 1);
	fprintf(f, ",\n  \"device\": ");
	tool_json_str(f, info->device);
	fprintf(f, ",\n  \"card\": ");
	tool_json_str(f, info->card);
	fprintf(f, ",\n  \"driver\": ");
	tool_json_str(f, info->driver);
	fprintf(f, ",\n  \"width\": %d,\n  \"height\": %d,\n  \"fourcc\": ", info->width,
	        info->height);
	tool_json_str(f, info->fourcc_text);
	fprintf(f, ",\n  \"images\": %d,\n  \"average\": %d,\n  \"skip\": %d,\n"
	           "  \"frames\": %lu,\n  \"corrupt_dropped\": %lu,\n  \"output\": ",
	        cfg->count, cfg->average, cfg->opt.skip, info->frames, info->corrupted);
	tool_json_str(f, cfg->output_dir ? cfg->output_dir : cfg->output);
	fprintf(f, "\n}\n");
	if (fclose(f) != 0)
		tool_die("out of memory");
	if (tool_is_std(cfg->json) ? fwrite(buf, 1, len, stdout) != len || fflush(stdout) != 0
	                           : catacal_file_write_atomic(cfg->json, buf, len, &diag) != 0)
		tool_die("--json %s: %s", cfg->json, tool_is_std(cfg->json) ? "write failed" : diag.msg);
	free(buf);
}

int main(int argc, char **argv)
{
	struct grab_config cfg;
	struct catacal_grab_info info;
	struct catacal_image img;
	struct catacal_diag diag;
	catacal_grab *g;
	char err[256], path[4096];
	int i, rc;

	tool_init(argv[0]);
	tool_json_prescan(argc, argv, "catacal_grab", 1);
	tool_json_stage("usage");
	switch (grab_parse_args(argc, argv, &cfg, err, sizeof err)) {
	case GRAB_ARGS_HELP: grab_usage(stdout, tool_name()); return EXIT_SUCCESS;
	case GRAB_ARGS_VERSION: tool_version();
	case GRAB_ARGS_ERROR: tool_die("%s", err);
	case GRAB_ARGS_RUN: break;
	}
	if (tool_is_std(cfg.json) && tool_is_std(cfg.output))
		tool_die("only one output can be '-' (stdout)");
	if (tool_is_std(cfg.json))
		tool_claim_stdout("--json");
	tool_json_stage("camera");

	if ((rc = catacal_grab_open(cfg.device, &g, &diag)))
		tool_json_code(rc), tool_die("%s", diag.msg);
	if (cfg.list) {
		list_device(g);
		catacal_grab_close(g);
		return EXIT_SUCCESS;
	}
	set_controls(g, &cfg, cfg.quiet);
	if ((rc = catacal_grab_configure(g, &cfg.opt, &diag)) ||
	    (rc = catacal_grab_start(g, &diag)))
		tool_json_code(rc), tool_die("%s", diag.msg);
	catacal_grab_get_info(g, &info);
	if (catacal_image_alloc(&img, CATACAL_PIXFMT_GREY8, info.width, info.height))
		tool_die("out of memory");
	if (cfg.output_dir && mkdir(cfg.output_dir, 0777) != 0 && errno != EEXIST)
		tool_die_perror("cannot create %s", cfg.output_dir);

	for (i = 0; i < cfg.count; i++) {
		const char *out = cfg.output;

		if (cfg.output_dir) {
			snprintf(path, sizeof path, "%s/frame-%04d.pgm", cfg.output_dir, i);
			out = path;
		}
		if ((rc = catacal_grab_average(g, cfg.average, &img, &diag)))
			tool_json_code(rc), tool_die("%s", diag.msg);
		if (tool_is_std(out)) { /* a PGM per image on stdout: a pipe into catacal-calib - */
			unsigned char *buf = NULL;
			size_t len = 0;

			if ((rc = catacal_image_encode(&img, CATACAL_FILETYPE_PNM, 0, &buf, &len, &diag)))
				tool_die("%s", diag.msg);
			if (fwrite(buf, 1, len, stdout) != len || fflush(stdout) != 0)
				tool_die_perror("stdout: write failed");
			free(buf);
		} else if ((rc = catacal_image_write(out, &img, 0, &diag))) { /* format by extension */
			tool_die("%s", diag.msg);
		}
	}
	catacal_grab_get_info(g, &info);
	if (!cfg.quiet)
		fprintf(stderr, "%s: %s (%s): %dx%d %s, %d image%s of %d frame%s each -> %s "
		        "(%lu frames taken, %d skipped, %lu corrupt dropped)\n",
		        tool_name(), info.device, info.card, info.width, info.height, info.fourcc_text,
		        cfg.count, cfg.count == 1 ? "" : "s", cfg.average, cfg.average == 1 ? "" : "s",
		        cfg.output_dir ? cfg.output_dir : cfg.output, info.frames, cfg.opt.skip,
		        info.corrupted);
	if (cfg.json)
		write_json(&cfg, &info);
	catacal_image_free(&img);
	catacal_grab_close(g);
	return EXIT_SUCCESS;
}
