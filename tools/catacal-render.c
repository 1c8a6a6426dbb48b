/*
 * catacal-render: the image a catadioptric camera would see of the pattern, with its
 * ground truth (include/catacal/render.h).
 */
#include <getopt.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "catacal.h"
#include "tool.h"

static void usage(void)
{
	printf("Usage: %s [OPTIONS] -o OUT.pgm\n"
	       "Render the image a hyperbolic catadioptric camera sees of the cylindrical\n"
	       "pattern, and optionally its ground truth.\n"
	       "\n"
	       "Scene (default: the paper's Table 4 camera, 320x240, and its pattern):\n"
	       "      --params FILE        camera and image size from a *.params file\n"
	       "  -p, --pattern FILE       pattern (*.pattern; default: the paper's); -p with a\n"
	       "                           *.params file (the old spelling, told by content)\n"
	       "                           is --params\n"
	       "      --size WxH           image size (default: from the params)\n"
	       "      --centre U0,V0       image of the mirror axis, px\n"
	       "      --k K                mirror parameter (> 2)\n"
	       "      --alpha PX           focal length, px\n"
	       "      --delta DX,DY,DZ     mirror focus in the pattern frame, mm\n"
	       "      --psi RAD            rotation about the axis, radians\n"
	       "      --psi-deg DEG        the same in degrees\n"
	       "      --rim PX             mirror rim radius (default: 0.98 x asymptote radius)\n"
	       "      --disc PX            camera reflection radius (default: 0.104 alpha)\n"
	       "      --occlude AZ,W       occluded sector at image azimuth AZ, width W, degrees\n"
	       "                           (up to 4 times)\n"
	       "Imaging:\n"
	       "  -S, --supersample N      samples per pixel side, 1..16 (default 4)\n"
	       "      --paper L            paper gray level (default 225)\n"
	       "      --ink L              line gray level (default 30)\n"
	       "      --background L       beyond the band (default 120)\n"
	       "      --clutter            random clutter instead of a uniform background\n"
	       "      --gain G             illumination gain (default 1)\n"
	       "      --offset O           added after the gain (default 0)\n"
	       "      --gradient GU,GV     relative gain change per rim radius (default 0,0)\n"
	       "      --vignetting V       relative gain loss at the rim, 0..1 (default 0)\n"
	       "      --blur SIGMA         Gaussian blur, px (default 0)\n"
	       "      --noise SIGMA        Gaussian noise, gray levels (default 0)\n"
	       "      --salt F             salt-and-pepper fraction (default 0)\n"
	       "      --seed N             random seed (default 1)\n",
	       tool_name());
	printf("Real cameras (each off by default; DEG in degrees, MM in mm):\n"
	       "      --aspect A           pixel aspect alpha_v / alpha_u (default: the params')\n"
	       "      --lens K1,K2[,P1,P2] lens distortion, OpenCV radtan on the normalised\n"
	       "                           pinhole coordinates ((u-u0)/alpha, (v-v0)/(aspect alpha))\n"
	       "      --defocus-rim PX     blur sigma added at the rim: --blur + PX (r/rim)^2\n"
	       "      --motion-blur DEG    rotational motion blur about (u0, v0), total angle\n"
	       "      --mirror-c MM        distance between the mirror's foci (default 30)\n"
	       "      --mirror-tilt DEG,AZ mirror tilted DEG about its focus towards azimuth AZ\n"
	       "      --pinhole-offset X,Y,Z  camera pinhole off its ideal place, mm (lateral X, Y;\n"
	       "                           axial Z); with a tilt, real rays are traced\n"
	       "Real targets:\n"
	       "      --pattern-tilt AX,AY strip axis rotated about X_w then Y_w, degrees\n"
	       "      --helix MM           helical wrap: the lines rise MM per turn\n"
	       "      --seam MM[,AZ]       gap (> 0) or overlap (< 0) where the strip's ends meet,\n"
	       "                           at azimuth AZ degrees (default 0)\n"
	       "      --diameter-error MM  the glass is the pattern file's diameter + MM\n"
	       "      --line-width-var F   relative line width variation along the print, 0..0.9\n"
	       "Real sensors and scenes:\n"
	       "      --exposure EV        exposure change in stops, clipped at 0 and 255\n"
	       "      --shot-noise WELL[,GAIN[,READ]]  shot noise: WELL electrons at 255 and\n"
	       "                           gain 1, sensor gain GAIN, read noise READ electrons\n"
	       "      --bayer              RGGB Bayer mosaic, bilinear demosaic\n"
	       "      --colour             write RGB (PPM) instead of the luminance (PGM)\n"
	       "      --tint R,G,B         white balance gains (colour / Bayer)\n"
	       "      --light RATIO,AZ     one-sided light from image azimuth AZ degrees: RATIO\n"
	       "                           between the bright and the dark side of the rim\n"
	       "      --highlight L        specular highlight on the mirror, peak L gray levels\n"
	       "      --windows N          bright windows seen beyond the band (0..8)\n"
	       "      --dark-objects N     dark objects seen beyond the band (0..8)\n"
	       "      --bars N             support bars across the image (0..4)\n"
	       "      --cables N           cables across the image (0..4)\n"
	       "      --jpeg Q[,CHROMA]    JPEG round trip at quality Q (1..100), chroma 420\n"
	       "                           (default), 422 or 444 (colour images)\n"
	       "A planar checkerboard instead of the cylinder (its truth: a corner file):\n"
	       "      --board CxR          a board of C x R inner corners seen in the mirror\n"
	       "      --square MM          its square size (default 30)\n"
	       "      --board-centre X,Y,Z its centre in the pattern frame, mm (default 300,0,-100)\n"
	       "      --board-tilt A,B     tilts about its i and j axes after facing F, degrees\n"
	       "      --board-roll DEG     rotation about its normal, degrees\n"
	       "Output:\n"
	       "  -o, --output FILE        the image (PGM)\n"
	       "  -t, --truth FILE         the ground truth (model, pattern, every intersection)\n"
	       "  -h, --help               this help\n"
	       "  -V, --version            version\n");
}

enum {
	OPT_PATTERN = 256, OPT_PARAMS, OPT_SIZE, OPT_CENTRE, OPT_K, OPT_ALPHA, OPT_DELTA, OPT_PSI, OPT_PSI_DEG,
	OPT_RIM, OPT_DISC, OPT_OCCLUDE, OPT_PAPER, OPT_INK, OPT_BACKGROUND, OPT_CLUTTER, OPT_GAIN,
	OPT_OFFSET, OPT_GRADIENT, OPT_VIGNETTING, OPT_BLUR, OPT_NOISE, OPT_SALT, OPT_SEED,
	OPT_ASPECT, OPT_LENS, OPT_DEFOCUS, OPT_MOTION, OPT_MIRROR_C, OPT_MIRROR_TILT, OPT_PINHOLE,
	OPT_PTILT, OPT_HELIX, OPT_SEAM, OPT_DIAM_ERR, OPT_WIDTH_VAR, OPT_EXPOSURE, OPT_SHOT,
	OPT_BAYER, OPT_COLOUR, OPT_TINT, OPT_HIGHLIGHT, OPT_WINDOWS, OPT_DARK, OPT_BARS, OPT_CABLES,
	OPT_JPEG, OPT_LIGHT, OPT_BOARD, OPT_SQUARE, OPT_BCENTRE, OPT_BTILT, OPT_BROLL
};

static const struct option opts[] = {
	{"params", required_argument, NULL, OPT_PARAMS},
	{"pattern", required_argument, NULL, OPT_PATTERN},
	{"size", required_argument, NULL, OPT_SIZE},
	{"centre", required_argument, NULL, OPT_CENTRE},
	{"center", required_argument, NULL, OPT_CENTRE},
	{"k", required_argument, NULL, OPT_K},
	{"alpha", required_argument, NULL, OPT_ALPHA},
	{"delta", required_argument, NULL, OPT_DELTA},
	{"psi", required_argument, NULL, OPT_PSI},
	{"psi-deg", required_argument, NULL, OPT_PSI_DEG},
	{"rim", required_argument, NULL, OPT_RIM},
	{"disc", required_argument, NULL, OPT_DISC},
	{"occlude", required_argument, NULL, OPT_OCCLUDE},
	{"supersample", required_argument, NULL, 'S'},
	{"paper", required_argument, NULL, OPT_PAPER},
	{"ink", required_argument, NULL, OPT_INK},
	{"background", required_argument, NULL, OPT_BACKGROUND},
	{"clutter", no_argument, NULL, OPT_CLUTTER},
	{"gain", required_argument, NULL, OPT_GAIN},
	{"offset", required_argument, NULL, OPT_OFFSET},
	{"gradient", required_argument, NULL, OPT_GRADIENT},
	{"vignetting", required_argument, NULL, OPT_VIGNETTING},
	{"blur", required_argument, NULL, OPT_BLUR},
	{"noise", required_argument, NULL, OPT_NOISE},
	{"salt", required_argument, NULL, OPT_SALT},
	{"seed", required_argument, NULL, OPT_SEED},
	{"aspect", required_argument, NULL, OPT_ASPECT},
	{"lens", required_argument, NULL, OPT_LENS},
	{"defocus-rim", required_argument, NULL, OPT_DEFOCUS},
	{"motion-blur", required_argument, NULL, OPT_MOTION},
	{"mirror-c", required_argument, NULL, OPT_MIRROR_C},
	{"mirror-tilt", required_argument, NULL, OPT_MIRROR_TILT},
	{"pinhole-offset", required_argument, NULL, OPT_PINHOLE},
	{"pattern-tilt", required_argument, NULL, OPT_PTILT},
	{"helix", required_argument, NULL, OPT_HELIX},
	{"seam", required_argument, NULL, OPT_SEAM},
	{"diameter-error", required_argument, NULL, OPT_DIAM_ERR},
	{"line-width-var", required_argument, NULL, OPT_WIDTH_VAR},
	{"exposure", required_argument, NULL, OPT_EXPOSURE},
	{"shot-noise", required_argument, NULL, OPT_SHOT},
	{"bayer", no_argument, NULL, OPT_BAYER},
	{"colour", no_argument, NULL, OPT_COLOUR},
	{"color", no_argument, NULL, OPT_COLOUR},
	{"tint", required_argument, NULL, OPT_TINT},
	{"highlight", required_argument, NULL, OPT_HIGHLIGHT},
	{"windows", required_argument, NULL, OPT_WINDOWS},
	{"dark-objects", required_argument, NULL, OPT_DARK},
	{"bars", required_argument, NULL, OPT_BARS},
	{"cables", required_argument, NULL, OPT_CABLES},
	{"jpeg", required_argument, NULL, OPT_JPEG},
	{"light", required_argument, NULL, OPT_LIGHT},
	{"board", required_argument, NULL, OPT_BOARD},
	{"square", required_argument, NULL, OPT_SQUARE},
	{"board-centre", required_argument, NULL, OPT_BCENTRE},
	{"board-tilt", required_argument, NULL, OPT_BTILT},
	{"board-roll", required_argument, NULL, OPT_BROLL},
	{"output", required_argument, NULL, 'o'},
	{"truth", required_argument, NULL, 't'},
	{"help", no_argument, NULL, 'h'},
	{"version", no_argument, NULL, 'V'},
	{NULL, 0, NULL, 0},
};

/* What the command line asks for. */
struct config {
	struct catacal_render_options ro;
	struct catacal_render_board bd;
	int board; /* 0 no board option, 1 a board option without --board, 2 --board given */
	const char *out, *truth_path, *params_path, *pattern_path;
	int size_set, w, h;
	/* overrides, applied after the params file is read (NAN: not given) */
	double u0, v0, k, alpha, dx, dy, dz, psi, aspect;
};

/* The scene's options (the camera, the mirror's rim and disc, the occluders); 0 if @p c is
 * not one of them. */
static int parse_scene(int c, const char *arg, struct config *g)
{
	struct catacal_render_options *ro = &g->ro;
	double v[3];

	switch (c) {
	case OPT_SIZE:
		tool_parse_size("--size", arg, CATACAL_IMAGE_MAX_DIM, &g->w, &g->h);
		g->size_set = 1;
		break;
	case OPT_CENTRE:
		if (tool_parse_list("--centre", arg, v, 2) != 2)
			tool_die("--centre: expected U0,V0");
		g->u0 = v[0];
		g->v0 = v[1];
		break;
	case OPT_K: g->k = tool_parse_double("--k", arg); break;
	case OPT_ALPHA: g->alpha = tool_parse_double("--alpha", arg); break;
	case OPT_DELTA:
		if (tool_parse_list("--delta", arg, v, 3) != 3)
			tool_die("--delta: expected DX,DY,DZ");
		g->dx = v[0];
		g->dy = v[1];
		g->dz = v[2];
		break;
	case OPT_PSI: g->psi = tool_parse_double("--psi", arg); break;
	case OPT_PSI_DEG: g->psi = tool_parse_double("--psi-deg", arg) * M_PI / 180.0; break;
	case OPT_RIM: ro->rim_radius_px = tool_parse_double("--rim", arg); break;
	case OPT_DISC: ro->disc_radius_px = tool_parse_double("--disc", arg); break;
	case OPT_OCCLUDE:
		if (ro->occluders == CATACAL_RENDER_MAX_OCCLUDERS)
			tool_die("--occlude: at most %d sectors", CATACAL_RENDER_MAX_OCCLUDERS);
		if (tool_parse_list("--occlude", arg, v, 2) != 2)
			tool_die("--occlude: expected AZIMUTH,WIDTH in degrees");
		ro->occluder_azimuth[ro->occluders] = v[0] * M_PI / 180.0;
		ro->occluder_width[ro->occluders] = v[1] * M_PI / 180.0;
		ro->occluders++;
		break;
	default: return 0;
	}
	return 1;
}

/* The imaging options (gray levels, illumination, blur, noise, seed); 0 if not one. */
static int parse_imaging(int c, const char *arg, struct catacal_render_options *ro)
{
	switch (c) {
	case 'S': ro->supersample = tool_parse_int("--supersample", arg, 1, 16); break;
	case OPT_PAPER: ro->paper = tool_parse_double("--paper", arg); break;
	case OPT_INK: ro->ink = tool_parse_double("--ink", arg); break;
	case OPT_BACKGROUND: ro->background = tool_parse_double("--background", arg); break;
	case OPT_CLUTTER: ro->clutter = 1; break;
	case OPT_GAIN: ro->gain = tool_parse_double("--gain", arg); break;
	case OPT_OFFSET: ro->offset = tool_parse_double("--offset", arg); break;
	case OPT_GRADIENT:
		if (tool_parse_list("--gradient", arg, ro->gradient, 2) != 2)
			tool_die("--gradient: expected GU,GV");
		break;
	case OPT_VIGNETTING: ro->vignetting = tool_parse_double("--vignetting", arg); break;
	case OPT_BLUR: ro->blur_sigma_px = tool_parse_double("--blur", arg); break;
	case OPT_NOISE: ro->noise_sigma = tool_parse_double("--noise", arg); break;
	case OPT_SALT: ro->salt_pepper = tool_parse_double("--salt", arg); break;
	case OPT_SEED: {
		char *end;
		unsigned long long s = strtoull(arg, &end, 0);

		if (end == arg || *end || arg[0] == '-')
			tool_die("--seed: '%s' is not a non-negative integer", arg);
		ro->seed = (uint64_t)s;
		break;
	}
	default: return 0;
	}
	return 1;
}

/* The real cameras' and real targets' options; 0 if not one. */
static int parse_real(int c, const char *arg, struct config *g)
{
	struct catacal_render_options *ro = &g->ro;
	double v[4];
	int n;

	switch (c) {
	case OPT_ASPECT: g->aspect = tool_parse_double("--aspect", arg); break;
	case OPT_LENS:
		n = tool_parse_list("--lens", arg, v, 4);
		if (n != 2 && n != 4)
			tool_die("--lens: expected K1,K2 or K1,K2,P1,P2");
		ro->lens_k1 = v[0];
		ro->lens_k2 = v[1];
		ro->lens_p1 = n == 4 ? v[2] : 0.0;
		ro->lens_p2 = n == 4 ? v[3] : 0.0;
		break;
	case OPT_DEFOCUS: ro->defocus_rim_px = tool_parse_double("--defocus-rim", arg); break;
	case OPT_MOTION:
		ro->motion_blur = tool_parse_double("--motion-blur", arg) * M_PI / 180.0;
		break;
	case OPT_MIRROR_C: ro->mirror_c_mm = tool_parse_double("--mirror-c", arg); break;
	case OPT_MIRROR_TILT:
		if (tool_parse_list("--mirror-tilt", arg, v, 2) != 2)
			tool_die("--mirror-tilt: expected DEG,AZIMUTH_DEG");
		ro->mirror_tilt = v[0] * M_PI / 180.0;
		ro->mirror_tilt_azimuth = v[1] * M_PI / 180.0;
		break;
	case OPT_PINHOLE:
		if (tool_parse_list("--pinhole-offset", arg, ro->pinhole_offset_mm, 3) != 3)
			tool_die("--pinhole-offset: expected X,Y,Z in mm");
		break;
	case OPT_PTILT:
		if (tool_parse_list("--pattern-tilt", arg, v, 2) != 2)
			tool_die("--pattern-tilt: expected AX,AY in degrees");
		ro->pattern_tilt[0] = v[0] * M_PI / 180.0;
		ro->pattern_tilt[1] = v[1] * M_PI / 180.0;
		break;
	case OPT_HELIX: ro->helix_pitch_mm = tool_parse_double("--helix", arg); break;
	case OPT_SEAM:
		n = tool_parse_list("--seam", arg, v, 2);
		if (n != 1 && n != 2)
			tool_die("--seam: expected MM or MM,AZIMUTH_DEG");
		ro->seam_mm = v[0];
		ro->seam_azimuth = n == 2 ? v[1] * M_PI / 180.0 : 0.0;
		break;
	case OPT_DIAM_ERR:
		ro->diameter_error_mm = tool_parse_double("--diameter-error", arg);
		break;
	case OPT_WIDTH_VAR: ro->line_width_var = tool_parse_double("--line-width-var", arg); break;
	default: return 0;
	}
	return 1;
}

/* The real sensors' and scenes' options; 0 if not one. */
static int parse_sensor(int c, const char *arg, struct catacal_render_options *ro)
{
	double v[3];
	int n;

	switch (c) {
	case OPT_EXPOSURE: ro->exposure_ev = tool_parse_double("--exposure", arg); break;
	case OPT_SHOT:
		n = tool_parse_list("--shot-noise", arg, v, 3);
		if (n < 1)
			tool_die("--shot-noise: expected WELL[,GAIN[,READ]]");
		ro->full_well = v[0];
		ro->iso_gain = n >= 2 ? v[1] : 0.0;
		ro->read_noise_e = n >= 3 ? v[2] : 0.0;
		break;
	case OPT_BAYER: ro->bayer = 1; break;
	case OPT_COLOUR: ro->colour = 1; break;
	case OPT_TINT:
		if (tool_parse_list("--tint", arg, ro->tint, 3) != 3)
			tool_die("--tint: expected R,G,B");
		break;
	case OPT_LIGHT:
		if (tool_parse_list("--light", arg, v, 2) != 2)
			tool_die("--light: expected RATIO,AZIMUTH_DEG");
		ro->light_ratio = v[0];
		ro->light_azimuth = v[1] * M_PI / 180.0;
		break;
	case OPT_HIGHLIGHT: ro->highlight = tool_parse_double("--highlight", arg); break;
	case OPT_WINDOWS: ro->windows = tool_parse_int("--windows", arg, 0, 8); break;
	case OPT_DARK: ro->dark_objects = tool_parse_int("--dark-objects", arg, 0, 8); break;
	case OPT_BARS: ro->bars = tool_parse_int("--bars", arg, 0, 4); break;
	case OPT_CABLES: ro->cables = tool_parse_int("--cables", arg, 0, 4); break;
	case OPT_JPEG:
		n = tool_parse_list("--jpeg", arg, v, 2);
		if (n != 1 && n != 2)
			tool_die("--jpeg: expected QUALITY or QUALITY,CHROMA");
		if (!(v[0] >= 1 && v[0] <= 100 && v[0] == floor(v[0])))
			tool_die("--jpeg: quality %g must be an integer 1..100", v[0]);
		ro->jpeg_quality = (int)v[0];
		ro->jpeg_subsampling = n == 2 ? (int)v[1] : 420;
		break;
	default: return 0;
	}
	return 1;
}

/* The planar checkerboard's options; 0 if not one. */
static int parse_board(int c, const char *arg, struct config *g)
{
	struct catacal_render_board *bd = &g->bd;
	double v[2];

	if (c != OPT_BOARD && c != OPT_SQUARE && c != OPT_BCENTRE && c != OPT_BTILT &&
	    c != OPT_BROLL)
		return 0;
	if (!g->board) {
		catacal_render_board_default(bd, 2, 2, 30.0);
		g->board = 1;
	}
	switch (c) {
	case OPT_BOARD:
		tool_parse_size("--board", arg, CATACAL_CORNERS_MAX_SIDE, &bd->cols, &bd->rows);
		g->board = 2;
		break;
	case OPT_SQUARE: bd->square_mm = tool_parse_double("--square", arg); break;
	case OPT_BROLL: bd->roll = tool_parse_double("--board-roll", arg) * M_PI / 180.0; break;
	case OPT_BCENTRE:
		if (tool_parse_list("--board-centre", arg, bd->centre, 3) != 3)
			tool_die("--board-centre: expected X,Y,Z (mm)");
		break;
	case OPT_BTILT:
		if (tool_parse_list("--board-tilt", arg, v, 2) != 2)
			tool_die("--board-tilt: expected A,B (degrees)");
		bd->tilt[0] = v[0] * M_PI / 180.0;
		bd->tilt[1] = v[1] * M_PI / 180.0;
		break;
	}
	return 1;
}

/* The command line into @p g, its defaults first; dies on a bad one. */
static void parse_args(int argc, char **argv, struct config *g)
{
	int c;

	memset(g, 0, sizeof *g);
	catacal_render_options_default(&g->ro);
	g->u0 = g->v0 = g->k = g->alpha = g->dx = g->dy = g->dz = g->psi = g->aspect = NAN;
	while ((c = getopt_long(argc, argv, "p:S:o:t:hV", opts, NULL)) != -1) {
		if (parse_scene(c, optarg, g) || parse_imaging(c, optarg, &g->ro) ||
		    parse_real(c, optarg, g) || parse_sensor(c, optarg, &g->ro) ||
		    parse_board(c, optarg, g))
			continue;
		switch (c) {
		case 'p': /* a pattern; a *.params file: the old meaning of -p */
			optarg = (char *)tool_input(optarg);
			if (tool_first_key_is(optarg, "catacal_params"))
				g->params_path = optarg;
			else
				g->pattern_path = optarg;
			break;
		case OPT_PARAMS: g->params_path = optarg; break;
		case OPT_PATTERN: g->pattern_path = optarg; break;
		case 'o': g->out = optarg; break;
		case 't': g->truth_path = optarg; break;
		case 'h': usage(); exit(EXIT_SUCCESS);
		case 'V': tool_version();
		default: tool_die("a bad option (try --help)");
		}
	}
	if (optind != argc)
		tool_die("unexpected argument '%s' (try --help)", argv[optind]);
	if (!g->out && !g->truth_path)
		tool_die("no output: give -o OUT.pgm and/or --truth FILE");
	if (tool_is_std(g->out) && tool_is_std(g->truth_path))
		tool_die("only one output can be '-' (stdout)");
}

/* The camera (the params file, then the overrides, checked), the pattern and the size. */
static void load_scene(struct config *g, struct catacal_params *params,
                       struct catacal_pattern *pat)
{
	struct catacal_model *m = &params->model;
	struct catacal_diag diag;
	int rc;

	catacal_params_init(params);
	if (g->params_path && catacal_params_read(tool_input(g->params_path), params, &diag))
		tool_die("%s", diag.msg);
	catacal_pattern_default(pat);
	if (g->pattern_path && catacal_pattern_read(tool_input(g->pattern_path), pat, &diag))
		tool_die("%s", diag.msg);
	if (!isnan(g->u0)) {
		m->u0 = g->u0;
		m->v0 = g->v0;
	}
	if (!isnan(g->k))
		m->k = g->k;
	if (!isnan(g->alpha))
		m->alpha = g->alpha;
	if (!isnan(g->dx)) {
		m->dx = g->dx;
		m->dy = g->dy;
		m->dz = g->dz;
	}
	if (!isnan(g->psi))
		m->psi = g->psi;
	if (!isnan(g->aspect))
		m->aspect = g->aspect;
	rc = catacal_model_check(m);
	if (rc)
		tool_die("camera model: %s", catacal_strerror(rc));
	g->ro.width = g->size_set ? g->w : params->width;
	g->ro.height = g->size_set ? g->h : params->height;
}

/* The checkerboard: its image and its truth, a corner file of one view. */
static void render_board(const struct config *g, const struct catacal_model *m)
{
	struct catacal_corner_set set;
	struct catacal_corner_view view;
	struct catacal_image img;
	struct catacal_diag diag;
	int rc;

	if (g->board == 1)
		tool_die("--square and the other board options need --board CxR");
	memset(&set, 0, sizeof set);
	rc = catacal_render_board(m, &g->bd, &g->ro, g->out ? &img : NULL,
	                          g->truth_path ? &view : NULL, &diag);
	if (rc)
		tool_die("%s", diag.msg);
	if (g->truth_path) {
		set.cols = g->bd.cols;
		set.rows = g->bd.rows;
		set.square_mm = g->bd.square_mm;
		set.width = g->ro.width;
		set.height = g->ro.height;
		set.nviews = 1;
		set.views = &view;
		snprintf(view.image, sizeof view.image, "%s", g->out ? g->out : "render");
		rc = catacal_corners_write(g->truth_path, &set, &diag);
		free(view.corners);
		if (rc)
			tool_die("%s", diag.msg);
	}
	if (g->out) {
		rc = catacal_pnm_write(g->out, &img, &diag);
		catacal_image_free(&img);
		if (rc)
			tool_die("%s", diag.msg);
	}
}

/* The cylinder: its truth, then its image. */
static void render_cylinder(const struct config *g, const struct catacal_model *m,
                            const struct catacal_pattern *pat)
{
	struct catacal_truth truth;
	struct catacal_image img;
	struct catacal_diag diag;
	int rc;

	if (g->truth_path) {
		rc = catacal_truth_make(m, pat, &g->ro, &truth, &diag);
		if (rc)
			tool_die("%s", diag.msg);
		rc = catacal_truth_write(tool_stage(NULL, g->truth_path), &truth, &diag);
		catacal_truth_free(&truth);
		if (rc)
			tool_die("%s", diag.msg);
	}
	if (g->out) {
		rc = catacal_render(m, pat, &g->ro, &img, &diag);
		if (rc)
			tool_die("%s", diag.msg);
		rc = catacal_pnm_write(tool_stage(NULL, g->out), &img, &diag);
		catacal_image_free(&img);
		if (rc)
			tool_die("%s", diag.msg);
	}
}

int main(int argc, char **argv)
{
	struct config g;
	struct catacal_params params;
	struct catacal_pattern pat;

	tool_init(argv[0]);
	parse_args(argc, argv, &g);
	load_scene(&g, &params, &pat);
	if (g.board) {
		render_board(&g, &params.model);
		return EXIT_SUCCESS;
	}
	render_cylinder(&g, &params.model, &pat);
	return tool_flush_stdout() ? EXIT_FAILURE : EXIT_SUCCESS;
}
