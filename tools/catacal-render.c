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

int main(int argc, char **argv)
{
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
	struct catacal_render_options ro;
	struct catacal_params params;
	struct catacal_pattern pat;
	struct catacal_image img;
	struct catacal_truth truth;
	struct catacal_diag diag;
	const char *out = NULL, *truth_path = NULL, *params_path = NULL, *pattern_path = NULL;
	int c, rc, size_set = 0, w = 0, h = 0, board = 0;
	double v[3], v4[4];
	struct catacal_render_board bd;
	/* overrides, applied after the params file is read */
	double u0 = NAN, v0 = NAN, k = NAN, alpha = NAN, dx = NAN, dy = NAN, dz = NAN, psi = NAN;
	double aspect = NAN;

	tool_init(argv[0]);
	catacal_render_options_default(&ro);
	while ((c = getopt_long(argc, argv, "p:S:o:t:hV", opts, NULL)) != -1) {
		switch (c) {
		case 'p': /* a pattern; a *.params file: the old meaning of -p */
			optarg = (char *)tool_input(optarg);
			if (tool_first_key_is(optarg, "catacal_params"))
				params_path = optarg;
			else
				pattern_path = optarg;
			break;
		case OPT_PARAMS: params_path = optarg; break;
		case OPT_PATTERN: pattern_path = optarg; break;
		case OPT_SIZE:
			tool_parse_size("--size", optarg, CATACAL_IMAGE_MAX_DIM, &w, &h);
			size_set = 1;
			break;
		case OPT_CENTRE:
			if (tool_parse_list("--centre", optarg, v, 2) != 2)
				tool_die("--centre: expected U0,V0");
			u0 = v[0];
			v0 = v[1];
			break;
		case OPT_K: k = tool_parse_double("--k", optarg); break;
		case OPT_ALPHA: alpha = tool_parse_double("--alpha", optarg); break;
		case OPT_DELTA:
			if (tool_parse_list("--delta", optarg, v, 3) != 3)
				tool_die("--delta: expected DX,DY,DZ");
			dx = v[0];
			dy = v[1];
			dz = v[2];
			break;
		case OPT_PSI: psi = tool_parse_double("--psi", optarg); break;
		case OPT_PSI_DEG: psi = tool_parse_double("--psi-deg", optarg) * M_PI / 180.0; break;
		case OPT_RIM: ro.rim_radius_px = tool_parse_double("--rim", optarg); break;
		case OPT_DISC: ro.disc_radius_px = tool_parse_double("--disc", optarg); break;
		case OPT_OCCLUDE:
			if (ro.occluders == CATACAL_RENDER_MAX_OCCLUDERS)
				tool_die("--occlude: at most %d sectors", CATACAL_RENDER_MAX_OCCLUDERS);
			if (tool_parse_list("--occlude", optarg, v, 2) != 2)
				tool_die("--occlude: expected AZIMUTH,WIDTH in degrees");
			ro.occluder_azimuth[ro.occluders] = v[0] * M_PI / 180.0;
			ro.occluder_width[ro.occluders] = v[1] * M_PI / 180.0;
			ro.occluders++;
			break;
		case 'S':
			ro.supersample = tool_parse_int("--supersample", optarg, 1, 16);
			break;
		case OPT_PAPER: ro.paper = tool_parse_double("--paper", optarg); break;
		case OPT_INK: ro.ink = tool_parse_double("--ink", optarg); break;
		case OPT_BACKGROUND: ro.background = tool_parse_double("--background", optarg); break;
		case OPT_CLUTTER: ro.clutter = 1; break;
		case OPT_GAIN: ro.gain = tool_parse_double("--gain", optarg); break;
		case OPT_OFFSET: ro.offset = tool_parse_double("--offset", optarg); break;
		case OPT_GRADIENT:
			if (tool_parse_list("--gradient", optarg, ro.gradient, 2) != 2)
				tool_die("--gradient: expected GU,GV");
			break;
		case OPT_VIGNETTING: ro.vignetting = tool_parse_double("--vignetting", optarg); break;
		case OPT_BLUR: ro.blur_sigma_px = tool_parse_double("--blur", optarg); break;
		case OPT_NOISE: ro.noise_sigma = tool_parse_double("--noise", optarg); break;
		case OPT_SALT: ro.salt_pepper = tool_parse_double("--salt", optarg); break;
		case OPT_SEED: {
			char *end;
			unsigned long long s = strtoull(optarg, &end, 0);

			if (end == optarg || *end || optarg[0] == '-')
				tool_die("--seed: '%s' is not a non-negative integer", optarg);
			ro.seed = (uint64_t)s;
			break;
		}
		case OPT_ASPECT: aspect = tool_parse_double("--aspect", optarg); break;
		case OPT_LENS: {
			int nl = tool_parse_list("--lens", optarg, v4, 4);

			if (nl != 2 && nl != 4)
				tool_die("--lens: expected K1,K2 or K1,K2,P1,P2");
			ro.lens_k1 = v4[0];
			ro.lens_k2 = v4[1];
			ro.lens_p1 = nl == 4 ? v4[2] : 0.0;
			ro.lens_p2 = nl == 4 ? v4[3] : 0.0;
			break;
		}
		case OPT_DEFOCUS: ro.defocus_rim_px = tool_parse_double("--defocus-rim", optarg); break;
		case OPT_MOTION:
			ro.motion_blur = tool_parse_double("--motion-blur", optarg) * M_PI / 180.0;
			break;
		case OPT_MIRROR_C: ro.mirror_c_mm = tool_parse_double("--mirror-c", optarg); break;
		case OPT_MIRROR_TILT:
			if (tool_parse_list("--mirror-tilt", optarg, v, 2) != 2)
				tool_die("--mirror-tilt: expected DEG,AZIMUTH_DEG");
			ro.mirror_tilt = v[0] * M_PI / 180.0;
			ro.mirror_tilt_azimuth = v[1] * M_PI / 180.0;
			break;
		case OPT_PINHOLE:
			if (tool_parse_list("--pinhole-offset", optarg, ro.pinhole_offset_mm, 3) != 3)
				tool_die("--pinhole-offset: expected X,Y,Z in mm");
			break;
		case OPT_PTILT:
			if (tool_parse_list("--pattern-tilt", optarg, v, 2) != 2)
				tool_die("--pattern-tilt: expected AX,AY in degrees");
			ro.pattern_tilt[0] = v[0] * M_PI / 180.0;
			ro.pattern_tilt[1] = v[1] * M_PI / 180.0;
			break;
		case OPT_HELIX: ro.helix_pitch_mm = tool_parse_double("--helix", optarg); break;
		case OPT_SEAM: {
			int ns = tool_parse_list("--seam", optarg, v, 2);

			if (ns != 1 && ns != 2)
				tool_die("--seam: expected MM or MM,AZIMUTH_DEG");
			ro.seam_mm = v[0];
			ro.seam_azimuth = ns == 2 ? v[1] * M_PI / 180.0 : 0.0;
			break;
		}
		case OPT_DIAM_ERR:
			ro.diameter_error_mm = tool_parse_double("--diameter-error", optarg);
			break;
		case OPT_WIDTH_VAR:
			ro.line_width_var = tool_parse_double("--line-width-var", optarg);
			break;
		case OPT_EXPOSURE: ro.exposure_ev = tool_parse_double("--exposure", optarg); break;
		case OPT_SHOT: {
			int ns = tool_parse_list("--shot-noise", optarg, v, 3);

			if (ns < 1)
				tool_die("--shot-noise: expected WELL[,GAIN[,READ]]");
			ro.full_well = v[0];
			ro.iso_gain = ns >= 2 ? v[1] : 0.0;
			ro.read_noise_e = ns >= 3 ? v[2] : 0.0;
			break;
		}
		case OPT_BAYER: ro.bayer = 1; break;
		case OPT_COLOUR: ro.colour = 1; break;
		case OPT_TINT:
			if (tool_parse_list("--tint", optarg, ro.tint, 3) != 3)
				tool_die("--tint: expected R,G,B");
			break;
		case OPT_LIGHT:
			if (tool_parse_list("--light", optarg, v, 2) != 2)
				tool_die("--light: expected RATIO,AZIMUTH_DEG");
			ro.light_ratio = v[0];
			ro.light_azimuth = v[1] * M_PI / 180.0;
			break;
		case OPT_HIGHLIGHT: ro.highlight = tool_parse_double("--highlight", optarg); break;
		case OPT_WINDOWS: ro.windows = tool_parse_int("--windows", optarg, 0, 8); break;
		case OPT_DARK: ro.dark_objects = tool_parse_int("--dark-objects", optarg, 0, 8); break;
		case OPT_BARS: ro.bars = tool_parse_int("--bars", optarg, 0, 4); break;
		case OPT_CABLES: ro.cables = tool_parse_int("--cables", optarg, 0, 4); break;
		case OPT_JPEG: {
			int nj = tool_parse_list("--jpeg", optarg, v, 2);

			if (nj != 1 && nj != 2)
				tool_die("--jpeg: expected QUALITY or QUALITY,CHROMA");
			if (!(v[0] >= 1 && v[0] <= 100 && v[0] == floor(v[0])))
				tool_die("--jpeg: quality %g must be an integer 1..100", v[0]);
			ro.jpeg_quality = (int)v[0];
			ro.jpeg_subsampling = nj == 2 ? (int)v[1] : 420;
			break;
		}
		case OPT_BOARD:
			if (!board) {
				catacal_render_board_default(&bd, 2, 2, 30.0);
				board = 1;
			}
			tool_parse_size("--board", optarg, CATACAL_CORNERS_MAX_SIDE, &bd.cols, &bd.rows);
			board = 2;
			break;
		case OPT_SQUARE:
		case OPT_BCENTRE:
		case OPT_BTILT:
		case OPT_BROLL:
			if (!board) {
				catacal_render_board_default(&bd, 2, 2, 30.0);
				board = 1;
			}
			if (c == OPT_SQUARE)
				bd.square_mm = tool_parse_double("--square", optarg);
			else if (c == OPT_BROLL)
				bd.roll = tool_parse_double("--board-roll", optarg) * M_PI / 180.0;
			else if (c == OPT_BCENTRE && tool_parse_list("--board-centre", optarg, bd.centre, 3) != 3)
				tool_die("--board-centre: expected X,Y,Z (mm)");
			else if (c == OPT_BTILT) {
				if (tool_parse_list("--board-tilt", optarg, v, 2) != 2)
					tool_die("--board-tilt: expected A,B (degrees)");
				bd.tilt[0] = v[0] * M_PI / 180.0;
				bd.tilt[1] = v[1] * M_PI / 180.0;
			}
			break;
		case 'o': out = optarg; break;
		case 't': truth_path = optarg; break;
		case 'h': usage(); return EXIT_SUCCESS;
		case 'V': tool_version();
		default: tool_die("a bad option (try --help)");
		}
	}
	if (optind != argc)
		tool_die("unexpected argument '%s' (try --help)", argv[optind]);
	if (!out && !truth_path)
		tool_die("no output: give -o OUT.pgm and/or --truth FILE");

	if (tool_is_std(out) && tool_is_std(truth_path))
		tool_die("only one output can be '-' (stdout)");
	catacal_params_init(&params);
	if (params_path && (rc = catacal_params_read(tool_input(params_path), &params, &diag)))
		tool_die("%s", diag.msg);
	catacal_pattern_default(&pat);
	if (pattern_path && (rc = catacal_pattern_read(tool_input(pattern_path), &pat, &diag)))
		tool_die("%s", diag.msg);
	if (!isnan(u0)) {
		params.model.u0 = u0;
		params.model.v0 = v0;
	}
	if (!isnan(k))
		params.model.k = k;
	if (!isnan(alpha))
		params.model.alpha = alpha;
	if (!isnan(dx)) {
		params.model.dx = dx;
		params.model.dy = dy;
		params.model.dz = dz;
	}
	if (!isnan(psi))
		params.model.psi = psi;
	if (!isnan(aspect))
		params.model.aspect = aspect;
	rc = catacal_model_check(&params.model);
	if (rc)
		tool_die("camera model: %s", catacal_strerror(rc));
	ro.width = size_set ? w : params.width;
	ro.height = size_set ? h : params.height;

	if (board == 1)
		tool_die("--square and the other board options need --board CxR");
	if (board) {
		struct catacal_corner_set set;
		struct catacal_corner_view view;

		memset(&set, 0, sizeof set);
		rc = catacal_render_board(&params.model, &bd, &ro, out ? &img : NULL,
		                          truth_path ? &view : NULL, &diag);
		if (rc)
			tool_die("%s", diag.msg);
		if (truth_path) {
			set.cols = bd.cols;
			set.rows = bd.rows;
			set.square_mm = bd.square_mm;
			set.width = ro.width;
			set.height = ro.height;
			set.nviews = 1;
			set.views = &view;
			snprintf(view.image, sizeof view.image, "%s", out ? out : "render");
			rc = catacal_corners_write(truth_path, &set, &diag);
			free(view.corners);
			if (rc)
				tool_die("%s", diag.msg);
		}
		if (out) {
			rc = catacal_pnm_write(out, &img, &diag);
			catacal_image_free(&img);
			if (rc)
				tool_die("%s", diag.msg);
		}
		return EXIT_SUCCESS;
	}
	if (truth_path) {
		rc = catacal_truth_make(&params.model, &pat, &ro, &truth, &diag);
		if (rc)
			tool_die("%s", diag.msg);
		rc = catacal_truth_write(tool_stage(NULL, truth_path), &truth, &diag);
		catacal_truth_free(&truth);
		if (rc)
			tool_die("%s", diag.msg);
	}
	if (out) {
		rc = catacal_render(&params.model, &pat, &ro, &img, &diag);
		if (rc)
			tool_die("%s", diag.msg);
		rc = catacal_pnm_write(tool_stage(NULL, out), &img, &diag);
		catacal_image_free(&img);
		if (rc)
			tool_die("%s", diag.msg);
	}
	if (tool_flush_stdout())
		return EXIT_FAILURE;
	return EXIT_SUCCESS;
}
