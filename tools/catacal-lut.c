/*
 * catacal-lut: build an unwarp table for one view of a calibrated camera and write it.
 */
#include <getopt.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "catacal.h"
#include "tool.h"

#define DEG (M_PI / 180.0)

static void usage(void)
{
	printf("Usage: %s PARAMS --view KIND [VIEW OPTIONS] -o VIEW.lut\n"
	       "Build a lookup table that unwarps frames of the calibrated camera PARAMS.\n"
	       "Views are in the mirror frame: azimuth 0 along +u of the source image,\n"
	       "counter-clockwise seen from above; angles in degrees.\n\n"
	       "  -v, --view KIND          pano (cylindrical), equirect, perspective or ground\n"
	       "  -o, --output FILE        the table to write (atomically)\n"
	       "      --source WxH         frame size (default: the calibration's image size)\n"
	       "      --rim PX             mirror rim radius in the frame; beyond is outside\n"
	       "      --disc PX            camera reflection radius; nearer is outside\n"
	       "  pano, equirect:\n"
	       "      --width N            default 1440\n"
	       "      --height N           default: square pixels at the horizon\n"
	       "      --azimuth-start DEG  azimuth of the left edge (default 180)\n"
	       "      --azimuth-range DEG  default 360\n"
	       "      --elev-min DEG       bottom edge (default -50)\n"
	       "      --elev-max DEG       top edge (default 20)\n"
	       "      --flip               mirror image (default: reads like the world)\n"
	       "  perspective:\n"
	       "      --width N, --height N  default 640 x 480\n"
	       "      --yaw DEG            azimuth of the optical axis (default 0)\n"
	       "      --pitch DEG          elevation of the optical axis (default 0)\n"
	       "      --roll DEG           about the optical axis, right side down (default 0)\n"
	       "      --fov DEG            horizontal field of view (default 90)\n"
	       "  ground (bird's-eye view of the floor, like a map):\n"
	       "      --camera-height MM   height of the mirror focus above the floor (default 300)\n"
	       "      --extent MM          side of the square shown (default 2000)\n"
	       "      --mm-per-px MM       default 5\n"
	       "      --heading DEG        azimuth of the map's up direction (default 0)\n\n"
	       "  -q, --quiet              no summary\n"
	       "  -h, --help               this help\n"
	       "  -V, --version            version\n",
	       tool_name());
}

enum {
	O_SOURCE = 256, O_RIM, O_DISC, O_WIDTH, O_HEIGHT, O_AZ_START, O_AZ_RANGE, O_ELEV_MIN,
	O_ELEV_MAX, O_FLIP, O_YAW, O_PITCH, O_ROLL, O_FOV, O_CAM_HEIGHT, O_EXTENT, O_MMPP,
	O_HEADING, O_LAST
};

/* which views an option applies to: bit (1 << kind) */
static int applies(int opt)
{
	const int pano = 1 << CATACAL_VIEW_PANO | 1 << CATACAL_VIEW_EQUIRECT;

	switch (opt) {
	case O_WIDTH:
	case O_HEIGHT: return pano | 1 << CATACAL_VIEW_PERSPECTIVE;
	case O_AZ_START:
	case O_AZ_RANGE:
	case O_ELEV_MIN:
	case O_ELEV_MAX:
	case O_FLIP: return pano;
	case O_YAW:
	case O_PITCH:
	case O_ROLL:
	case O_FOV: return 1 << CATACAL_VIEW_PERSPECTIVE;
	case O_CAM_HEIGHT:
	case O_EXTENT:
	case O_MMPP:
	case O_HEADING: return 1 << CATACAL_VIEW_GROUND;
	}
	return ~0;
}

int main(int argc, char **argv)
{
	static const struct option opts[] = {
		{"view", required_argument, NULL, 'v'},
		{"output", required_argument, NULL, 'o'},
		{"source", required_argument, NULL, O_SOURCE},
		{"rim", required_argument, NULL, O_RIM},
		{"disc", required_argument, NULL, O_DISC},
		{"width", required_argument, NULL, O_WIDTH},
		{"height", required_argument, NULL, O_HEIGHT},
		{"azimuth-start", required_argument, NULL, O_AZ_START},
		{"azimuth-range", required_argument, NULL, O_AZ_RANGE},
		{"elev-min", required_argument, NULL, O_ELEV_MIN},
		{"elev-max", required_argument, NULL, O_ELEV_MAX},
		{"flip", no_argument, NULL, O_FLIP},
		{"yaw", required_argument, NULL, O_YAW},
		{"pitch", required_argument, NULL, O_PITCH},
		{"roll", required_argument, NULL, O_ROLL},
		{"fov", required_argument, NULL, O_FOV},
		{"camera-height", required_argument, NULL, O_CAM_HEIGHT},
		{"extent", required_argument, NULL, O_EXTENT},
		{"mm-per-px", required_argument, NULL, O_MMPP},
		{"heading", required_argument, NULL, O_HEADING},
		{"quiet", no_argument, NULL, 'q'},
		{"help", no_argument, NULL, 'h'},
		{"version", no_argument, NULL, 'V'},
		{NULL, 0, NULL, 0},
	};
	const char *kind_name = NULL, *output = NULL, *given[O_LAST] = {NULL};
	struct catacal_params params;
	struct catacal_lut_source src;
	struct catacal_view view;
	struct catacal_lut lut;
	struct catacal_diag diag;
	struct timespec t0, t1;
	int c, rc, quiet = 0, sw = 0, sh = 0, i;
	size_t n, outside = 0;
	double v;

	tool_init(argv[0]);
	while ((c = getopt_long(argc, argv, "v:o:qhV", opts, NULL)) != -1) {
		switch (c) {
		case 'v': kind_name = optarg; break;
		case 'o': output = optarg; break;
		case 'q': quiet = 1; break;
		case 'h': usage(); return EXIT_SUCCESS;
		case 'V': tool_version();
		default:
			if (c >= O_SOURCE && c < O_LAST) {
				given[c] = optarg ? optarg : "";
				break;
			}
			fprintf(stderr, "Try '%s --help'.\n", tool_name());
			return EXIT_FAILURE;
		}
	}
	if (optind != argc - 1)
		tool_die("expected one PARAMS file (try --help)");
	if (!kind_name)
		tool_die("--view is required: pano, equirect, perspective or ground");
	if (!output)
		tool_die("-o VIEW.lut is required");
	rc = catacal_params_read(argv[optind], &params, &diag);
	if (rc)
		tool_die("%s", diag.msg);

	memset(&view, 0, sizeof view);
	if (strcmp(kind_name, "pano") == 0) {
		view.kind = CATACAL_VIEW_PANO;
		catacal_view_pano_default(&view.u.pano);
	} else if (strcmp(kind_name, "equirect") == 0) {
		view.kind = CATACAL_VIEW_EQUIRECT;
		catacal_view_equirect_default(&view.u.equirect);
	} else if (strcmp(kind_name, "perspective") == 0) {
		view.kind = CATACAL_VIEW_PERSPECTIVE;
		catacal_view_perspective_default(&view.u.perspective);
	} else if (strcmp(kind_name, "ground") == 0) {
		view.kind = CATACAL_VIEW_GROUND;
		catacal_view_ground_default(&view.u.ground);
	} else {
		tool_die("--view %s: not a view (pano, equirect, perspective or ground)", kind_name);
	}
	for (i = O_SOURCE; i < O_LAST; i++)
		if (given[i] && !(applies(i) & (1 << view.kind))) {
			const char *name = "?";
			int j;

			for (j = 0; opts[j].name; j++)
				if (opts[j].val == i)
					name = opts[j].name;
			tool_die("--%s does not apply to a %s view", name, kind_name);
		}

	sw = params.width;
	sh = params.height;
	if (given[O_SOURCE])
		tool_parse_size("--source", given[O_SOURCE], CATACAL_LUT_MAX_SRC_DIM, &sw, &sh);
	catacal_lut_source_default(&src, sw, sh);
	if (given[O_RIM])
		src.rim_radius_px = tool_parse_double("--rim", given[O_RIM]);
	if (given[O_DISC])
		src.disc_radius_px = tool_parse_double("--disc", given[O_DISC]);
	if (catacal_lut_source_check(&src))
		tool_die("source %dx%d, rim %g px, disc %g px: sides must be 2 .. %d and the rim "
		         "beyond the disc",
		         sw, sh, src.rim_radius_px, src.disc_radius_px, CATACAL_LUT_MAX_SRC_DIM);

	switch (view.kind) {
	case CATACAL_VIEW_PANO:
	case CATACAL_VIEW_EQUIRECT: {
		/* the two panorama structs have the same fields */
		struct catacal_view_pano *p = &view.u.pano;
		struct catacal_view_equirect *q = &view.u.equirect;
		int pano = view.kind == CATACAL_VIEW_PANO;

		if (given[O_WIDTH]) {
			i = tool_parse_int("--width", given[O_WIDTH], 1, CATACAL_LUT_MAX_DIM);
			*(pano ? &p->width : &q->width) = i;
		}
		if (given[O_HEIGHT]) {
			i = tool_parse_int("--height", given[O_HEIGHT], 0, CATACAL_LUT_MAX_DIM);
			*(pano ? &p->height : &q->height) = i;
		}
		if (given[O_AZ_START]) {
			v = tool_parse_double("--azimuth-start", given[O_AZ_START]) * DEG;
			*(pano ? &p->azimuth_start : &q->azimuth_start) = v;
		}
		if (given[O_AZ_RANGE]) {
			v = tool_parse_double("--azimuth-range", given[O_AZ_RANGE]) * DEG;
			*(pano ? &p->azimuth_range : &q->azimuth_range) = v;
		}
		if (given[O_ELEV_MIN]) {
			v = tool_parse_double("--elev-min", given[O_ELEV_MIN]) * DEG;
			*(pano ? &p->elev_min : &q->elev_min) = v;
		}
		if (given[O_ELEV_MAX]) {
			v = tool_parse_double("--elev-max", given[O_ELEV_MAX]) * DEG;
			*(pano ? &p->elev_max : &q->elev_max) = v;
		}
		if (given[O_FLIP])
			*(pano ? &p->flip : &q->flip) = 1;
		break;
	}
	case CATACAL_VIEW_PERSPECTIVE: {
		struct catacal_view_perspective *p = &view.u.perspective;

		if (given[O_WIDTH])
			p->width = tool_parse_int("--width", given[O_WIDTH], 1, CATACAL_LUT_MAX_DIM);
		if (given[O_HEIGHT])
			p->height = tool_parse_int("--height", given[O_HEIGHT], 1, CATACAL_LUT_MAX_DIM);
		if (given[O_YAW])
			p->yaw = tool_parse_double("--yaw", given[O_YAW]) * DEG;
		if (given[O_PITCH])
			p->pitch = tool_parse_double("--pitch", given[O_PITCH]) * DEG;
		if (given[O_ROLL])
			p->roll = tool_parse_double("--roll", given[O_ROLL]) * DEG;
		if (given[O_FOV])
			p->hfov = tool_parse_double("--fov", given[O_FOV]) * DEG;
		break;
	}
	case CATACAL_VIEW_GROUND: {
		struct catacal_view_ground *g = &view.u.ground;

		if (given[O_CAM_HEIGHT])
			g->camera_height_mm = tool_parse_double("--camera-height", given[O_CAM_HEIGHT]);
		if (given[O_EXTENT])
			g->extent_mm = tool_parse_double("--extent", given[O_EXTENT]);
		if (given[O_MMPP])
			g->mm_per_px = tool_parse_double("--mm-per-px", given[O_MMPP]);
		if (given[O_HEADING])
			g->heading = tool_parse_double("--heading", given[O_HEADING]) * DEG;
		break;
	}
	}
	if (catacal_view_check(&view))
		tool_die("%s view: an option is out of range (see --help; sizes 1 .. %d px, "
		         "pano elevations within +-89.9 deg, field of view 1 .. 170 deg)",
		         kind_name, CATACAL_LUT_MAX_DIM);

	clock_gettime(CLOCK_MONOTONIC, &t0);
	rc = catacal_lut_make(&params.model, &src, &view, &lut);
	clock_gettime(CLOCK_MONOTONIC, &t1);
	if (rc)
		tool_die("building the table: %s", catacal_strerror(rc));
	n = (size_t)lut.width * (size_t)lut.height;
	for (i = 0; (size_t)i < n; i++)
		outside += lut.entries[i] == CATACAL_LUT_OUTSIDE;
	rc = catacal_lut_write(output, &lut, &diag);
	if (rc)
		tool_die("%s", diag.msg);
	if (!quiet)
		printf("%s: %s %dx%d from %dx%d frames, %d fractional bits, %.1f %% outside, "
		       "%zu bytes, built in %.2f ms\n",
		       output, kind_name, lut.width, lut.height, sw, sh, lut.frac_bits,
		       100.0 * (double)outside / (double)n, 128 + 4 * n + 4,
		       1e3 * ((double)(t1.tv_sec - t0.tv_sec) + 1e-9 * (double)(t1.tv_nsec - t0.tv_nsec)));
	if (outside == n)
		tool_warn("every pixel of the view is outside the mirror or the frame");
	catacal_lut_free(&lut);
	return EXIT_SUCCESS;
}
