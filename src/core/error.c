/*
 * Messages for result codes. A switch over string literals keeps the core free of data
 * tables (and of any writable global).
 */
#include "catacal/common.h"

const char *catacal_strerror(int code)
{
	switch (code) {
	case CATACAL_OK: return "success";
	case CATACAL_E_INVAL: return "invalid argument";
	case CATACAL_E_NOMEM: return "out of memory";
	case CATACAL_E_IO: return "input/output error";
	case CATACAL_E_OVERFLOW: return "size arithmetic overflows";
	case CATACAL_E_BUFFER: return "buffer or workspace too small";
	case CATACAL_E_NONFINITE: return "value is NaN or infinite";
	case CATACAL_E_UNSUPPORTED: return "not supported";
	case CATACAL_E_PARSE: return "syntax error";
	case CATACAL_E_VERSION: return "missing or unsupported format version";
	case CATACAL_E_CORRUPT: return "data corrupted (checksum or magic mismatch)";
	case CATACAL_E_TRUNCATED: return "data truncated";
	case CATACAL_E_NOENT: return "file not found or not readable";
	case CATACAL_E_KEY: return "unknown, duplicated or missing key";
	case CATACAL_E_RANGE: return "value out of range";
	case CATACAL_E_MODEL_IMPLAUSIBLE: return "model parameter outside its physical range";
	case CATACAL_E_MODEL_K: return "mirror parameter k must be > 2";
	case CATACAL_E_MODEL_ALPHA: return "focal length alpha must be > 0";
	case CATACAL_E_MODEL_NONFINITE: return "model parameter is NaN or infinite";
	case CATACAL_E_MODEL_ASPECT: return "pixel aspect ratio must be > 0";
	case CATACAL_E_POINT_NONFINITE: return "3-D point is NaN or infinite";
	case CATACAL_E_POINT_AT_FOCUS: return "3-D point is at the mirror focus";
	case CATACAL_E_POINT_ABOVE_ASYMPTOTE: return "3-D point is not below the mirror asymptote";
	case CATACAL_E_PIXEL_NONFINITE: return "pixel coordinate is NaN or infinite";
	case CATACAL_E_PIXEL_BEYOND_ASYMPTOTE: return "pixel is at or beyond the asymptote radius";
	case CATACAL_E_UNIFIED_XI: return "unified-model xi must be in (0, 1)";
	case CATACAL_E_UNIFIED_GAMMA: return "unified-model gamma must be > 0";
	case CATACAL_E_MODEL_TILT: return "pattern tilt must be within +-90 degrees";
	case CATACAL_E_MODEL_LENS:
		return "lens coefficients must be finite, |k1|, |k2| <= 10 and |p1|, |p2| <= 1";
	case CATACAL_E_LENS_FOLD:
		return "the camera lens folds over at this pixel or point: it cannot be inverted there";
	case CATACAL_E_PATTERN: return "pattern value out of range";
	case CATACAL_E_PRINT: return "print options out of range";
	case CATACAL_E_PRINT_PAGE: return "printed pattern does not fit the sheet";
	case CATACAL_E_WALL: return "glass wall value out of range";
	case CATACAL_E_WALL_INSIDE: return "mirror focus not inside the glass tube's inner wall";
	case CATACAL_E_WALL_NO_PATH: return "no refracted path through the glass wall";
	case CATACAL_E_IMAGE: return "invalid image view";
	case CATACAL_E_IMAGE_FORMAT: return "wrong pixel format";
	case CATACAL_E_IMAGE_SIZE: return "image size is zero or beyond the limit";
	case CATACAL_E_PNM_HEADER: return "malformed PGM/PPM header";
	case CATACAL_E_PNM_MAXVAL: return "PGM/PPM maxval must be 1..65535";
	case CATACAL_E_PNM_PIXEL: return "malformed PGM/PPM sample";
	case CATACAL_E_IMAGE_LIMIT: return "image has more pixels than the reader's limit";
	case CATACAL_E_IMAGE_FILETYPE: return "not a PNG, JPEG or PGM/PPM image file";
	case CATACAL_E_DETECT: return "pattern detection failed";
	case CATACAL_E_DETECT_WORKSPACE: return "detection workspace too small";
	case CATACAL_E_DETECT_NO_DISC: return "no central dark disc found";
	case CATACAL_E_DETECT_FEW_LINES: return "too few radial lines found";
	case CATACAL_E_DETECT_LINE_COUNT: return "number of radial lines differs from the pattern";
	case CATACAL_E_DETECT_LINE_FIT: return "robust line fit failed";
	case CATACAL_E_DETECT_CENTRE: return "radial lines do not meet in a centre";
	case CATACAL_E_DETECT_FEW_CIRCLES: return "too few circles found";
	case CATACAL_E_DETECT_ELLIPSE_FIT: return "ellipse fit failed";
	case CATACAL_E_DETECT_INTERSECT: return "a line and an ellipse do not intersect";
	case CATACAL_E_DETECT_MATCH: return "features could not be matched to the pattern";
	case CATACAL_E_DETECT_CONTRAST: return "too little contrast to tell dark lines from white paper";
	case CATACAL_E_DETECT_BORDER: return "the pattern is cut by the image border";
	case CATACAL_E_DETECT_RIM: return "the mirror rim is not seen well enough";
	case CATACAL_E_DETECT_CIRCLE_ORDER: return "circle spacing irregular: one missing or spurious";
	case CATACAL_E_DETECT_PATTERN: return "the image shows another pattern than the one given";
	case CATACAL_E_DETECT_MIRRORED: return "the heading mark reads backwards (a mirrored strip)";
	case CATACAL_E_DETECT_HEADING: return "the pattern's heading mark is not seen";
	case CATACAL_E_SOLVE: return "calibration solver failed";
	case CATACAL_E_SOLVE_FEW_POINTS: return "too few correspondences";
	case CATACAL_E_SOLVE_FEW_LINES: return "fewer than 3 distinct vertical lines";
	case CATACAL_E_SOLVE_DEGENERATE: return "degenerate configuration";
	case CATACAL_E_SOLVE_SINGULAR: return "singular normal matrix";
	case CATACAL_E_SOLVE_NOT_CONVERGED: return "iterative solver did not converge";
	case CATACAL_E_SOLVE_NLOPT: return "NLopt failed";
	case CATACAL_E_SOLVE_INVISIBLE: return "solution leaves points invisible";
	case CATACAL_E_SOLVE_FEW_CIRCLES: return "fewer than 3 distinct heights (circles)";
	case CATACAL_E_SOLVE_POOR_FIT: return "the model does not explain the data (poor fit)";
	case CATACAL_E_QUASI: return "quasi-central model parameters out of range";
	case CATACAL_E_QUASI_MISS: return "the pixel's ray misses the tilted mirror";
	case CATACAL_E_QUASI_NOCONVERGE: return "no reflection point on the mirror found for the point";
	case CATACAL_E_QUASI_LENS: return "the quasi-central model does not take a camera lens (yet)";
	case CATACAL_E_PARAMS_QUASI: return "the file holds a quasi-central calibration (tilted mirror or offset pinhole), which a single-viewpoint reader cannot use";
	case CATACAL_E_LUT: return "invalid lookup table";
	case CATACAL_E_LUT_VIEW: return "view parameters out of range";
	case CATACAL_E_LUT_SIZE: return "size beyond the lookup-table limits";
	case CATACAL_E_LUT_MISMATCH: return "lookup table does not match the frame or parameters";
	case CATACAL_E_LUT_ENTRY: return "lookup-table entry outside its source frame";
	case CATACAL_E_GRAB: return "capture failed";
	case CATACAL_E_GRAB_NO_DEVICE: return "no such video device";
	case CATACAL_E_GRAB_BUSY: return "video device busy";
	case CATACAL_E_GRAB_NOT_CAPTURE: return "not a streaming video capture device";
	case CATACAL_E_GRAB_FORMAT: return "pixel format not offered by the device";
	case CATACAL_E_GRAB_SIZE: return "frame size not offered by the device";
	case CATACAL_E_GRAB_TIMEOUT: return "no frame within the timeout";
	case CATACAL_E_GRAB_GONE: return "video device vanished while streaming";
	case CATACAL_E_GRAB_CONTROL: return "unknown or refused camera control";
	case CATACAL_E_RENDER: return "render options out of range";
	case CATACAL_E_RENDER_SCENE: return "impossible scene: the pattern is not seen in the mirror";
	case CATACAL_E_GPIO: return "GPIO request, read or write failed";
	case CATACAL_E_GPIO_NO_CHIP: return "no such GPIO chip, or no permission to open it";
	case CATACAL_E_GPIO_LINE: return "no such line on the GPIO chip";
	case CATACAL_E_GPIO_BUSY: return "GPIO line used by another program";
	case CATACAL_E_GPIO_OPTIONS: return "button, LED or GPIO options out of range";
	case CATACAL_E_PLANAR: return "planar calibration options out of range";
	case CATACAL_E_PLANAR_FEW_VIEWS: return "too few board views with enough corners";
	case CATACAL_E_PLANAR_FEW_CORNERS: return "too few board corners in a view";
	case CATACAL_E_PLANAR_INIT:
		return "the planar linear start found no consistent centre or mirror";
	case CATACAL_E_PLANAR_INVISIBLE: return "a board corner cannot be projected by the model";
	case CATACAL_E_PLANAR_SINGULAR:
		return "the board views do not determine the parameters (singular normal matrix)";
	case CATACAL_E_JOINT: return "joint cylinder and planar fit: options or inputs out of range";
	case CATACAL_E_JOINT_CYLINDER:
		return "the cylinder points alone give no start for the joint fit";
	case CATACAL_E_JOINT_MISMATCH:
		return "the cylinder image and the board views are not of one camera (image sizes)";
	case CATACAL_E_CORNERS_SET: return "corner set out of range (board, image size, index or position)";
	case CATACAL_E_CORNERS_NONE: return "no checkerboard found in the image";
	case CATACAL_E_CORNERS_PARTIAL: return "only part of the checkerboard found";
	case CATACAL_E_CORNERS_SIZE: return "the checkerboard found is larger than the board given";
	case CATACAL_E_CORNERS_OPTIONS: return "corner finder options out of range";
	default: return "unknown error code";
	}
}
