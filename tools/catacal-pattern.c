/*
 * catacal-pattern: write the printable calibration pattern (SVG, PostScript, PDF) at exact
 * physical scale, ready to print at 100 %, cut out and wrap around the mirror's glass.
 */
#include <getopt.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "catacal.h"
#include "tool.h"

/* Everything the command line says, defaults first (libgpiod tools' parse_config()). */
struct config {
	const char *pattern_path; /* NULL: the paper's pattern */
	const char *out[3];       /* per enum catacal_print_format; "-" is stdout */
	const char *save_pattern; /* write the pattern used, for the calibrator */
	struct catacal_print_options print;
	/* pattern overrides: the fields of `set` whose bit is in `given` replace the file's */
	struct catacal_pattern set;
	unsigned given;
	int quiet;
};

static void usage(void)
{
	printf("Usage: %s [OPTIONS] [PATTERN]\n"
	       "Write the printable cylindrical calibration pattern at exact physical scale.\n"
	       "PATTERN (or -p FILE; '-': stdin) is a *.pattern file (default: the paper's 55 mm, 17 x 6 grid, the same\n"
	       "as data/paper.pattern). Print at 100 %%, check the scale bar: it must measure\n"
	       "50 mm.\n\n"
	       "Outputs (at least one; '-' writes to stdout):\n"
	       "  -o, --output FILE         by its extension: .svg, .ps, .pdf or .pattern (as the\n"
	       "                            four below; -o auto|portrait|landscape is the old\n"
	       "                            spelling of --orientation)\n"
	       "      --svg FILE            SVG, units mm\n"
	       "      --ps FILE             PostScript, units pt\n"
	       "      --pdf FILE            PDF, units pt\n"
	       "      --save-pattern FILE   also write the *.pattern used (give it to the\n"
	       "                            calibrator)\n\n"
	       "Sheet:\n"
	       "  -P, --page NAME           a4, letter, a3 or fit (the drawing's own size)\n"
	       "                            (default: a4)\n"
	       "      --orientation NAME    auto, portrait or landscape (default: auto:\n"
	       "                            portrait if it fits, else landscape)\n"
	       "      --tab MM              glue tab width, 3 .. 50 (default: 10)\n"
	       "      --page-margin MM      blank border of the sheet, 0 .. 50 (default: 10)\n\n"
	       "Pattern overrides (default: as in PATTERN):\n"
	       "  -d, --diameter MM         glass diameter\n"
	       "      --vertical N          number of vertical lines\n"
	       "      --horizontal N        number of horizontal lines\n"
	       "      --spacing MM          distance between horizontal lines\n"
	       "      --line-width MM       printed line width\n"
	       "      --margin MM           paper above the top and below the bottom line\n"
	       "      --top-z MM            Z_w of the top line\n"
	       "      --heading-mark        double line 0 with a thinner line (the detector then\n"
	       "                            ties line 0, psi and the panorama to it, and tells\n"
	       "                            a mirrored strip; saved as heading_mark = double)\n\n"
	       "  -q, --quiet               no summary on stderr\n"
	       "  -h, --help                this help\n"
	       "  -V, --version             version\n",
	       tool_name());
}

/* bits of config.given */
enum {
	G_DIAMETER = 1,
	G_VLINES = 2,
	G_HLINES = 4,
	G_SPACING = 8,
	G_WIDTH = 16,
	G_MARGIN = 32,
	G_TOP = 64,
	G_HEADING = 128
};

enum {
	OPT_SVG = 256,
	OPT_ORIENTATION,
	OPT_PS,
	OPT_PDF,
	OPT_SAVE,
	OPT_TAB,
	OPT_PAGE_MARGIN,
	OPT_VERTICAL,
	OPT_HORIZONTAL,
	OPT_SPACING,
	OPT_WIDTH,
	OPT_MARGIN,
	OPT_TOP,
	OPT_HEADING,
};

static int parse_page(const char *s)
{
	if (strcmp(s, "a4") == 0 || strcmp(s, "A4") == 0)
		return CATACAL_PRINT_PAGE_A4;
	if (strcmp(s, "letter") == 0)
		return CATACAL_PRINT_PAGE_LETTER;
	if (strcmp(s, "a3") == 0 || strcmp(s, "A3") == 0)
		return CATACAL_PRINT_PAGE_A3;
	if (strcmp(s, "fit") == 0)
		return CATACAL_PRINT_PAGE_FIT;
	tool_die("--page: '%s' is not a4, letter, a3 or fit", s);
}

/* -o FILE: the output its extension names */
static void set_output(struct config *cfg, const char *path)
{
	const char *dot = strrchr(path, '.');

	if (dot && strcmp(dot, ".svg") == 0)
		cfg->out[CATACAL_PRINT_SVG] = path;
	else if (dot && strcmp(dot, ".ps") == 0)
		cfg->out[CATACAL_PRINT_PS] = path;
	else if (dot && strcmp(dot, ".pdf") == 0)
		cfg->out[CATACAL_PRINT_PDF] = path;
	else if (dot && strcmp(dot, ".pattern") == 0)
		cfg->save_pattern = path;
	else
		tool_die("-o %s: name the output .svg, .ps, .pdf or .pattern (or give --svg, --ps, "
		         "--pdf, --save-pattern; the orientation is --orientation)", path);
}

static int parse_orientation(const char *s)
{
	if (strcmp(s, "auto") == 0)
		return CATACAL_PRINT_AUTO;
	if (strcmp(s, "portrait") == 0)
		return CATACAL_PRINT_PORTRAIT;
	if (strcmp(s, "landscape") == 0)
		return CATACAL_PRINT_LANDSCAPE;
	tool_die("--orientation: '%s' is not auto, portrait or landscape", s);
}

static const struct option opts[] = {
	{"svg", required_argument, NULL, OPT_SVG},
	{"ps", required_argument, NULL, OPT_PS},
	{"pdf", required_argument, NULL, OPT_PDF},
	{"save-pattern", required_argument, NULL, OPT_SAVE},
	{"page", required_argument, NULL, 'P'},
	{"orientation", required_argument, NULL, OPT_ORIENTATION},
	{"output", required_argument, NULL, 'o'},
	{"pattern", required_argument, NULL, 'p'},
	{"tab", required_argument, NULL, OPT_TAB},
	{"page-margin", required_argument, NULL, OPT_PAGE_MARGIN},
	{"diameter", required_argument, NULL, 'd'},
	{"vertical", required_argument, NULL, OPT_VERTICAL},
	{"horizontal", required_argument, NULL, OPT_HORIZONTAL},
	{"spacing", required_argument, NULL, OPT_SPACING},
	{"line-width", required_argument, NULL, OPT_WIDTH},
	{"margin", required_argument, NULL, OPT_MARGIN},
	{"top-z", required_argument, NULL, OPT_TOP},
	{"heading-mark", no_argument, NULL, OPT_HEADING},
	{"quiet", no_argument, NULL, 'q'},
	{"help", no_argument, NULL, 'h'},
	{"version", no_argument, NULL, 'V'},
	{NULL, 0, NULL, 0},
};

/* The pattern's options (overrides of the pattern file's values); 0 if @p c is not one. */
static int parse_pattern_option(int c, const char *arg, struct config *cfg)
{
	switch (c) {
	case 'd':
		cfg->set.diameter_mm = tool_parse_double("--diameter", arg);
		cfg->given |= G_DIAMETER;
		break;
	case OPT_VERTICAL:
		cfg->set.vertical_lines =
			tool_parse_int("--vertical", arg, 3, CATACAL_PATTERN_MAX_VLINES);
		cfg->given |= G_VLINES;
		break;
	case OPT_HORIZONTAL:
		cfg->set.horizontal_lines =
			tool_parse_int("--horizontal", arg, 1, CATACAL_PATTERN_MAX_HLINES);
		cfg->given |= G_HLINES;
		break;
	case OPT_SPACING:
		cfg->set.spacing_mm = tool_parse_double("--spacing", arg);
		cfg->given |= G_SPACING;
		break;
	case OPT_WIDTH:
		cfg->set.line_width_mm = tool_parse_double("--line-width", arg);
		cfg->given |= G_WIDTH;
		break;
	case OPT_MARGIN:
		cfg->set.margin_mm = tool_parse_double("--margin", arg);
		cfg->given |= G_MARGIN;
		break;
	case OPT_TOP:
		cfg->set.top_z_mm = tool_parse_double("--top-z", arg);
		cfg->given |= G_TOP;
		break;
	case OPT_HEADING: cfg->given |= G_HEADING; break;
	default: return 0;
	}
	return 1;
}

static void parse_config(int argc, char **argv, struct config *cfg)
{
	int c;

	memset(cfg, 0, sizeof *cfg);
	catacal_print_options_default(&cfg->print);
	while ((c = getopt_long(argc, argv, "P:o:p:d:qhV", opts, NULL)) != -1) {
		if (parse_pattern_option(c, optarg, cfg))
			continue;
		switch (c) {
		case OPT_SVG: cfg->out[CATACAL_PRINT_SVG] = optarg; break;
		case OPT_PS: cfg->out[CATACAL_PRINT_PS] = optarg; break;
		case OPT_PDF: cfg->out[CATACAL_PRINT_PDF] = optarg; break;
		case OPT_SAVE: cfg->save_pattern = optarg; break;
		case 'P': cfg->print.page = parse_page(optarg); break;
		case 'o': /* -o FILE by its extension; -o auto|portrait|landscape: the old spelling
		             of --orientation */
			if (!strcmp(optarg, "auto") || !strcmp(optarg, "portrait") ||
			    !strcmp(optarg, "landscape"))
				cfg->print.orientation = parse_orientation(optarg);
			else
				set_output(cfg, optarg);
			break;
		case OPT_ORIENTATION: cfg->print.orientation = parse_orientation(optarg); break;
		case 'p': cfg->pattern_path = optarg; break;
		case OPT_TAB: cfg->print.tab_mm = tool_parse_double("--tab", optarg); break;
		case OPT_PAGE_MARGIN:
			cfg->print.page_margin_mm = tool_parse_double("--page-margin", optarg);
			break;
		case 'q': cfg->quiet = 1; break;
		case 'h': usage(); exit(EXIT_SUCCESS);
		case 'V': tool_version();
		default: tool_die("a bad option (try --help)");
		}
	}
	if (optind < argc - 1 || (optind == argc - 1 && cfg->pattern_path))
		tool_die("expected at most one PATTERN file (try --help)");
	if (optind == argc - 1)
		cfg->pattern_path = argv[optind];
	if (!cfg->out[0] && !cfg->out[1] && !cfg->out[2] && !cfg->save_pattern)
		tool_die("nothing to write: give --svg, --ps or --pdf (try --help)");
	for (c = 0; c < 3; c++) {
		int i;

		for (i = 0; i < c; i++)
			if (cfg->out[i] && cfg->out[c] && strcmp(cfg->out[i], cfg->out[c]) == 0)
				tool_die("%s: given for two formats", cfg->out[c]);
	}
}

/* The pattern file (or the default) with the command line's overrides. */
static void load_pattern(const struct config *cfg, struct catacal_pattern *pat)
{
	struct catacal_diag diag;

	catacal_pattern_default(pat);
	if (cfg->pattern_path && catacal_pattern_read(tool_input(cfg->pattern_path), pat, &diag))
		tool_die("%s", diag.msg);
	if (cfg->given & G_DIAMETER)
		pat->diameter_mm = cfg->set.diameter_mm;
	if (cfg->given & G_VLINES)
		pat->vertical_lines = cfg->set.vertical_lines;
	if (cfg->given & G_HLINES)
		pat->horizontal_lines = cfg->set.horizontal_lines;
	if (cfg->given & G_SPACING)
		pat->spacing_mm = cfg->set.spacing_mm;
	if (cfg->given & G_WIDTH)
		pat->line_width_mm = cfg->set.line_width_mm;
	if (cfg->given & G_MARGIN)
		pat->margin_mm = cfg->set.margin_mm;
	if (cfg->given & G_TOP)
		pat->top_z_mm = cfg->set.top_z_mm;
	if (cfg->given & G_HEADING)
		pat->heading_mark = CATACAL_HEADING_DOUBLE;
}

/* Die unless the directory that will hold @p path exists and is writable. */
static void check_writable(const char *path)
{
	const char *slash = strrchr(path, '/');
	char dir[4096];

	if (!slash)
		snprintf(dir, sizeof dir, ".");
	else if (slash == path)
		snprintf(dir, sizeof dir, "/");
	else
		snprintf(dir, sizeof dir, "%.*s", (int)(slash - path), path);
	if (access(dir, W_OK | X_OK) != 0)
		tool_die_perror("%s: cannot write into '%s'", path, dir);
}

static const char *const format_name[] = {"SVG", "PostScript", "PDF"};

int main(int argc, char **argv)
{
	struct catacal_print_layout lay;
	struct catacal_pattern pat;
	struct catacal_diag diag;
	struct config cfg;
	char *data[3] = {NULL, NULL, NULL};
	size_t len[3] = {0, 0, 0};
	int rc, f;

	tool_init(argv[0]);
	parse_config(argc, argv, &cfg);

	load_pattern(&cfg, &pat);

	/* build every output before writing any, so a bad option writes nothing at all */
	rc = catacal_print_layout(&pat, &cfg.print, &lay, &diag);
	if (rc == CATACAL_E_PRINT_PAGE)
		tool_die("%s (try --page a3, or --page fit for a custom sheet)", diag.msg);
	if (rc)
		tool_die("%s", diag.msg);
	for (f = 0; f < 3; f++)
		if (cfg.out[f] && (rc = catacal_print_make(&pat, &cfg.print, f, &data[f], &len[f],
		                                           NULL, &diag)))
			tool_die("%s", diag.msg);
	/*
	 * Each file is written atomically, but three files cannot be: check every target's
	 * directory first so that the usual mistake (a wrong directory) writes none of them.
	 */
	for (f = 0; f < 3; f++)
		if (cfg.out[f] && strcmp(cfg.out[f], "-") != 0)
			check_writable(cfg.out[f]);
	if (cfg.save_pattern)
		check_writable(cfg.save_pattern);
	for (f = 0; f < 3; f++) {
		if (!cfg.out[f])
			continue;
		if (strcmp(cfg.out[f], "-") == 0) {
			if (fwrite(data[f], 1, len[f], stdout) != len[f] || fflush(stdout) != 0)
				tool_die_perror("writing the %s to stdout", format_name[f]);
		} else if ((rc = catacal_file_write_atomic(cfg.out[f], data[f], len[f], &diag))) {
			tool_die("%s", diag.msg);
		}
		free(data[f]);
		if (!cfg.quiet)
			fprintf(stderr, "%s: wrote %s (%s)\n", tool_name(),
			        strcmp(cfg.out[f], "-") == 0 ? "stdout" : cfg.out[f], format_name[f]);
	}
	if (cfg.save_pattern && (rc = catacal_pattern_write(cfg.save_pattern, &pat, &diag)))
		tool_die("%s", diag.msg);
	if (!cfg.quiet)
		fprintf(stderr,
		        "%s: %.1f x %.1f mm sheet%s; strip %.3f x %.3f mm + %.1f mm tab, %d x %d "
		        "lines; print at 100 %%, check the 50 mm scale bar\n",
		        tool_name(), lay.page_w_mm, lay.page_h_mm,
		        cfg.print.page == CATACAL_PRINT_PAGE_FIT ? " (fitted)"
		        : lay.landscape                          ? " (landscape)"
		                                                 : " (portrait)",
		        lay.strip_w_mm, lay.band_h_mm, lay.tab_mm, pat.vertical_lines,
		        pat.horizontal_lines);
	return EXIT_SUCCESS;
}
