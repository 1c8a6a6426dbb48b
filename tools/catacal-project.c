/*
 * catacal-project: project every intersection of a pattern through a calibration and
 * print the pixels (the forward model, for checking a setup by eye or by script).
 */
#include <getopt.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>

#include "catacal.h"
#include "tool.h"

static void usage(void)
{
	printf("Usage: %s [OPTIONS] PARAMS\n"
	       "Project the intersections of a cylindrical pattern through a calibration.\n\n"
	       "  -p, --pattern FILE   pattern file (default: the paper's 55 mm, 17 x 6 grid)\n"
	       "  -r, --radii          also print each circle's image radius with dx = dy = 0\n"
	       "  -h, --help           this help\n"
	       "  -V, --version        version\n\n"
	       "Output: one line per intersection: line circle X_w Y_w Z_w (mm) u v (px) status\n"
	       "PARAMS or FILE may be '-' (stdin).\n",
	       tool_name());
}

int main(int argc, char **argv)
{
	static const struct option opts[] = {
		{"pattern", required_argument, NULL, 'p'},
		{"radii", no_argument, NULL, 'r'},
		{"help", no_argument, NULL, 'h'},
		{"version", no_argument, NULL, 'V'},
		{NULL, 0, NULL, 0},
	};
	struct catacal_params params;
	struct catacal_pattern pat;
	struct catacal_diag diag;
	const char *pattern_path = NULL;
	int c, i, j, rc, radii = 0, visible = 0;

	tool_init(argv[0]);
	while ((c = getopt_long(argc, argv, "p:rhV", opts, NULL)) != -1) {
		switch (c) {
		case 'p': pattern_path = optarg; break;
		case 'r': radii = 1; break;
		case 'h': usage(); return EXIT_SUCCESS;
		case 'V': tool_version();
		default: tool_die("a bad option (try --help)");
		}
	}
	if (optind != argc - 1)
		tool_die("expected one PARAMS file (try --help)");
	if (tool_is_std(argv[optind]) && tool_is_std(pattern_path))
		tool_die("only one input can be '-' (stdin)");
	rc = catacal_params_read(tool_input(argv[optind]), &params, &diag);
	if (rc)
		tool_die("%s", diag.msg);
	catacal_pattern_default(&pat);
	if (pattern_path && (rc = catacal_pattern_read(tool_input(pattern_path), &pat, &diag)))
		tool_die("%s", diag.msg);

	printf("# %s: u0 %.4f v0 %.4f k %.4f alpha %.4f dx %.4f dy %.4f dz %.4f psi %.4f deg\n",
	       argv[optind], params.model.u0, params.model.v0, params.model.k, params.model.alpha,
	       params.model.dx, params.model.dy, params.model.dz, params.model.psi * 180.0 / M_PI);
	printf("# line circle     X_w      Y_w      Z_w          u          v  status\n");
	for (j = 0; j < pat.vertical_lines; j++)
		for (i = 0; i < pat.horizontal_lines; i++) {
			double pw[3], px[2];
			int in;

			catacal_pattern_point(&pat, j, i, pw);
			rc = catacal_model_project(&params.model, pw, px);
			in = rc == CATACAL_OK && px[0] > -0.5 && px[1] > -0.5 &&
			     px[0] < params.width - 0.5 && px[1] < params.height - 0.5;
			visible += in;
			printf("%6d %6d %8.3f %8.3f %8.3f %10.4f %10.4f  %s\n", j, i, pw[0], pw[1], pw[2],
			       px[0], px[1],
			       rc ? catacal_strerror(rc) : in ? "in image" : "outside the image");
		}
	printf("# %d of %d intersections inside the %dx%d image\n", visible,
	       catacal_pattern_points(&pat), params.width, params.height);
	if (radii) {
		struct catacal_model m = params.model;

		m.dx = m.dy = 0.0;
		printf("# circle  Z_w (mm)  image radius with dx = dy = 0 (px)\n");
		for (i = 0; i < pat.horizontal_lines; i++) {
			double pw[3], px[2];

			catacal_pattern_point(&pat, 0, i, pw);
			rc = catacal_model_project(&m, pw, px);
			if (rc)
				printf("%8d %9.2f  %s\n", i, pw[2], catacal_strerror(rc));
			else
				printf("%8d %9.2f  %.4f\n", i, pw[2],
				       hypot(px[0] - m.u0, (px[1] - m.v0) / m.aspect));
		}
	}
	return EXIT_SUCCESS;
}
