/**
 * @file catacal/common.h
 * @brief Version, export macro, error codes and diagnostics shared by every module.
 *
 * Thread safety: catacal_strerror(), catacal_version() and the diagnostics helpers keep no
 * state and may be called from any thread; a struct catacal_diag belongs to its caller.
 *
 * One error convention (STYLE.md 3): every action returns ::CATACAL_OK (0) or a negative
 * `CATACAL_E_*` code; catacal_strerror() turns a code into a constant English sentence.
 * There is no global error state and the core never touches errno. Host functions that read
 * files also fill an optional struct catacal_diag with the place and the reason
 * ("params.txt:12: k = 1.5: must be > 2").
 *
 * Codes are grouped by module in blocks of negative numbers so that a code tells where it
 * came from; values are part of the ABI and never reused.
 */
#ifndef CATACAL_COMMON_H
#define CATACAL_COMMON_H

#include <stddef.h>

#ifdef __cplusplus
extern "C" {
#endif

/** Library version (semantic versioning); the shared library's SONAME carries the major. */
#define CATACAL_VERSION_MAJOR 0
#define CATACAL_VERSION_MINOR 4
#define CATACAL_VERSION_PATCH 0
#define CATACAL_VERSION_STRING "0.4.0"

/**
 * The ABI of the shared library: its SONAME is libcatacal.so.CATACAL_ABI_VERSION. Bumped
 * with every incompatible change of a public function or struct (make abi-check); 1 since
 * 0.2.0, whose structs grew (the glass wall, the fitted extensions, the acceptance); 2 since
 * 0.3.0 (the pattern's heading mark, the internal symbols spelt catacal__).
 */
#define CATACAL_ABI_VERSION 2

/**
 * Marks a function as part of the public ABI. The library is built with
 * -fvisibility=hidden, so everything without this macro stays internal to it.
 */
#if defined(CATACAL_BUILDING) && defined(__GNUC__)
#define CATACAL_API __attribute__((visibility("default")))
#else
#define CATACAL_API
#endif

/**
 * The version of the library actually loaded, as "MAJOR.MINOR.PATCH" (a constant string).
 * Compare with CATACAL_VERSION_STRING, the version of the headers a program was compiled
 * against. Thread-safe (no state).
 */
CATACAL_API const char *catacal_version(void);

/** The loaded library's version as MAJOR * 10000 + MINOR * 100 + PATCH. Thread-safe. */
CATACAL_API int catacal_version_number(void);

/** Result codes. 0 is success, every failure is negative. */
enum catacal_error {
	CATACAL_OK = 0,

	/* generic: -1 .. -19 */
	CATACAL_E_INVAL = -1,       /**< an argument is NULL or out of its documented range */
	CATACAL_E_NOMEM = -2,       /**< an allocation failed (host only) */
	CATACAL_E_IO = -3,          /**< a read, write, fsync or rename failed (host only) */
	CATACAL_E_OVERFLOW = -4,    /**< size arithmetic would overflow */
	CATACAL_E_BUFFER = -5,      /**< a caller-provided buffer or workspace is too small */
	CATACAL_E_NONFINITE = -6,   /**< a NaN or infinite value where a finite one is needed */
	CATACAL_E_UNSUPPORTED = -7, /**< a valid request this build or format cannot serve */
	CATACAL_E_PARSE = -8,       /**< a text file line is not `key = value` or a value is not a number */
	CATACAL_E_VERSION = -9,     /**< a file's format version is missing or newer than this library */
	CATACAL_E_CORRUPT = -10,    /**< a checksum or magic number does not match */
	CATACAL_E_TRUNCATED = -11,  /**< a file or buffer ends before the data it announces */
	CATACAL_E_NOENT = -12,      /**< a file does not exist or cannot be opened */
	CATACAL_E_KEY = -13,        /**< a text file has an unknown, duplicated or missing key */
	CATACAL_E_RANGE = -14,      /**< a value read from a file is outside its valid range */
	CATACAL_E_MODEL_IMPLAUSIBLE = -15, /**< a model parameter is outside its physical range for
	                                        the image and pattern */

	/* model: -20 .. -39 */
	CATACAL_E_MODEL_K = -20,               /**< mirror parameter k is not > 2 */
	CATACAL_E_MODEL_ALPHA = -21,           /**< focal alpha is not > 0 */
	CATACAL_E_MODEL_NONFINITE = -22,       /**< a model parameter is NaN or infinite */
	CATACAL_E_MODEL_ASPECT = -23,          /**< pixel aspect ratio is not > 0 */
	CATACAL_E_POINT_NONFINITE = -24,       /**< a 3-D point has a NaN or infinite coordinate */
	CATACAL_E_POINT_AT_FOCUS = -25,        /**< a 3-D point coincides with the mirror focus */
	CATACAL_E_POINT_ABOVE_ASYMPTOTE = -26, /**< a 3-D point is not below the mirror asymptote */
	CATACAL_E_PIXEL_NONFINITE = -27,       /**< a pixel coordinate is NaN or infinite */
	CATACAL_E_PIXEL_BEYOND_ASYMPTOTE = -28, /**< a pixel lies at or beyond the asymptote radius */
	CATACAL_E_UNIFIED_XI = -29,            /**< unified-model xi is not in (0, 1) */
	CATACAL_E_UNIFIED_GAMMA = -30,         /**< unified-model gamma is not > 0 */
	CATACAL_E_MODEL_TILT = -31,            /**< a pattern tilt is not within +-pi/2 */
	CATACAL_E_MODEL_LENS = -32,            /**< a lens coefficient is not finite or out of range */
	CATACAL_E_LENS_FOLD = -33,             /**< the lens folds over there: it cannot be inverted */

	/* pattern: -40 .. -49 */
	CATACAL_E_PATTERN = -40, /**< a pattern value is out of range (see the pattern header) */
	CATACAL_E_PRINT = -41,      /**< print options are out of range (see catacal/print.h) */
	CATACAL_E_PRINT_PAGE = -42, /**< the printed pattern does not fit the sheet */
	CATACAL_E_WALL = -43,         /**< a glass wall value is out of range (catacal/pattern.h) */
	CATACAL_E_WALL_INSIDE = -44,  /**< F is not inside the glass tube, or a point not beyond
	                                   its inner face */
	CATACAL_E_WALL_NO_PATH = -45, /**< no refracted path through the glass wall was found */

	/* images: -50 .. -69 */
	CATACAL_E_IMAGE = -50,        /**< an image view has bad size, stride or data pointer */
	CATACAL_E_IMAGE_FORMAT = -51, /**< the pixel format is not the one the function needs */
	CATACAL_E_IMAGE_SIZE = -52,   /**< image dimensions exceed CATACAL_IMAGE_MAX_DIM or are 0 */
	CATACAL_E_PNM_HEADER = -53,   /**< a PGM/PPM header is malformed */
	CATACAL_E_PNM_MAXVAL = -54,   /**< a PGM/PPM maxval is 0 or above 65535 */
	CATACAL_E_PNM_PIXEL = -55,    /**< a plain (P2) sample is malformed or above maxval */
	CATACAL_E_IMAGE_LIMIT = -56,  /**< an image file has more pixels than the reader's limit */
	CATACAL_E_IMAGE_FILETYPE = -57, /**< not a PNG, JPEG or PGM/PPM (content or extension) */

	/* detection: -100 .. -139 (see catacal/detect.h) */
	CATACAL_E_DETECT = -100,             /**< detection failed (generic) */
	CATACAL_E_DETECT_WORKSPACE = -101,   /**< workspace too small for the image */
	CATACAL_E_DETECT_NO_DISC = -102,     /**< no central dark disc found */
	CATACAL_E_DETECT_FEW_LINES = -103,   /**< too few radial lines found */
	CATACAL_E_DETECT_LINE_COUNT = -104,  /**< number of lines differs from the pattern */
	CATACAL_E_DETECT_LINE_FIT = -105,    /**< a robust line fit failed */
	CATACAL_E_DETECT_CENTRE = -106,      /**< the lines do not meet in a centre */
	CATACAL_E_DETECT_FEW_CIRCLES = -107, /**< too few circles found */
	CATACAL_E_DETECT_ELLIPSE_FIT = -108, /**< an ellipse fit failed */
	CATACAL_E_DETECT_INTERSECT = -109,   /**< a line and an ellipse do not intersect */
	CATACAL_E_DETECT_MATCH = -110,       /**< features could not be matched to the pattern */
	CATACAL_E_DETECT_CONTRAST = -111,    /**< too little contrast to tell dark from white */
	CATACAL_E_DETECT_BORDER = -112,      /**< the pattern is cut by the image border */
	CATACAL_E_DETECT_RIM = -113,         /**< the mirror rim is not seen well enough */
	CATACAL_E_DETECT_CIRCLE_ORDER = -114, /**< circle spacing irregular: one missing or spurious */
	CATACAL_E_DETECT_PATTERN = -115,     /**< the image shows another pattern than the one given
	                                          (more circles, or another line spacing) */
	CATACAL_E_DETECT_MIRRORED = -116,    /**< the heading mark reads backwards: the strip is
	                                          printed mirrored or wrapped inside out */
	CATACAL_E_DETECT_HEADING = -117,     /**< the pattern has a heading mark, none is seen */

	/* solver: -140 .. -179 (see catacal/solve.h, catacal/calib.h) */
	CATACAL_E_SOLVE = -140,              /**< the solver failed (generic) */
	CATACAL_E_SOLVE_FEW_POINTS = -141,   /**< too few correspondences */
	CATACAL_E_SOLVE_FEW_LINES = -142,    /**< fewer than 3 distinct vertical lines */
	CATACAL_E_SOLVE_DEGENERATE = -143,   /**< the configuration is degenerate */
	CATACAL_E_SOLVE_SINGULAR = -144,     /**< a normal matrix is singular */
	CATACAL_E_SOLVE_NOT_CONVERGED = -145, /**< an iterative solver hit its limit */
	CATACAL_E_SOLVE_NLOPT = -146,        /**< NLopt reported a failure */
	CATACAL_E_SOLVE_INVISIBLE = -147,    /**< the solution leaves points invisible */
	CATACAL_E_SOLVE_FEW_CIRCLES = -148,  /**< fewer than 3 distinct heights (circles) */
	CATACAL_E_SOLVE_POOR_FIT = -149,     /**< the residuals are far above the measurement
	                                          noise: the model does not explain the data */
	CATACAL_E_QUASI = -160,              /**< quasi-central model out of range (catacal/quasi.h) */
	CATACAL_E_QUASI_MISS = -161,         /**< the pixel's pinhole ray misses the mirror */
	CATACAL_E_QUASI_NOCONVERGE = -162,   /**< no reflection point found for a 3-D point */
	CATACAL_E_QUASI_LENS = -163,         /**< a camera lens with the quasi-central model */
	CATACAL_E_PARAMS_QUASI = -164,       /**< a quasi-central calibration read as a
	                                          single-viewpoint one (catacal/params.h) */

	/* lookup tables: -180 .. -199 (see catacal/lut.h) */
	CATACAL_E_LUT = -180,         /**< a table is invalid (generic) */
	CATACAL_E_LUT_VIEW = -181,    /**< view parameters are out of range */
	CATACAL_E_LUT_SIZE = -182,    /**< source or destination size beyond the table limits */
	CATACAL_E_LUT_MISMATCH = -183, /**< table and frame (or parameters) do not match */
	CATACAL_E_LUT_ENTRY = -184,   /**< a table entry points outside its source frame */

	/* grabber: -200 .. -239 (see catacal/grab.h) */
	CATACAL_E_GRAB = -200,            /**< capture failed (generic) */
	CATACAL_E_GRAB_NO_DEVICE = -201,  /**< no such device node */
	CATACAL_E_GRAB_BUSY = -202,       /**< the device is in use */
	CATACAL_E_GRAB_NOT_CAPTURE = -203, /**< the node is not a streaming capture device */
	CATACAL_E_GRAB_FORMAT = -204,     /**< the pixel format is not offered */
	CATACAL_E_GRAB_SIZE = -205,       /**< the frame size is not offered */
	CATACAL_E_GRAB_TIMEOUT = -206,    /**< no frame within the timeout */
	CATACAL_E_GRAB_GONE = -207,       /**< the device vanished while streaming */
	CATACAL_E_GRAB_CONTROL = -208,    /**< a control is unknown or was refused */

	/* renderer: -240 .. -249 (see catacal/render.h) */
	CATACAL_E_RENDER = -240,       /**< render options are out of range */
	CATACAL_E_RENDER_SCENE = -241, /**< the scene is impossible (pattern not in the mirror) */

	/* button and LED: -250 .. -259 (see catacal/gpio.h) */
	CATACAL_E_GPIO = -250,         /**< a GPIO request, read or write failed (generic) */
	CATACAL_E_GPIO_NO_CHIP = -251, /**< no such GPIO chip, or no permission to open it */
	CATACAL_E_GPIO_LINE = -252,    /**< the chip has no line with that offset */
	CATACAL_E_GPIO_BUSY = -253,    /**< the line is used by another program */
	CATACAL_E_GPIO_OPTIONS = -254, /**< button, LED or GPIO options are out of range */

	/* planar-target calibration: -270 .. -279 (see catacal/planar.h) */
	CATACAL_E_PLANAR = -270,             /**< planar calibration options out of range */
	CATACAL_E_PLANAR_FEW_VIEWS = -271,   /**< too few views with enough corners */
	CATACAL_E_PLANAR_FEW_CORNERS = -272, /**< too few corners in a view */
	CATACAL_E_PLANAR_INIT = -273,        /**< the linear start found no centre or mirror */
	CATACAL_E_PLANAR_INVISIBLE = -274,   /**< a board corner cannot be projected */
	CATACAL_E_PLANAR_SINGULAR = -275,    /**< the views do not determine the parameters */
	/* one cylinder image and planar views in one fit: -276 .. -279 (catacal/planar.h) */
	CATACAL_E_JOINT = -276,           /**< joint fit options or inputs out of range */
	CATACAL_E_JOINT_CYLINDER = -277,  /**< the cylinder alone gives no start for the joint fit */
	CATACAL_E_JOINT_MISMATCH = -278,  /**< the cylinder image and the views are not of one camera */

	/* planar board corners: -280 .. -289 (see catacal/corners.h) */
	CATACAL_E_CORNERS_SET = -280,     /**< a corner set value is out of range (catacal/corners.h) */
	CATACAL_E_CORNERS_NONE = -281,    /**< no checkerboard found in the image */
	CATACAL_E_CORNERS_PARTIAL = -282, /**< only part of the checkerboard was found */
	CATACAL_E_CORNERS_SIZE = -283,    /**< the checkerboard found is larger than the one given */
	CATACAL_E_CORNERS_OPTIONS = -284  /**< corner finder options are out of range */
};

/**
 * A constant English sentence for a result code (never NULL; unknown codes give
 * "unknown error code"). Usable in the freestanding core.
 */
CATACAL_API const char *catacal_strerror(int code);

/** Size of the message buffer in struct catacal_diag. */
#define CATACAL_DIAG_MAX 320

/**
 * Where and why a host function failed, for people. Functions taking a
 * `struct catacal_diag *` accept NULL; on failure they write a NUL-terminated message
 * that names the file, the line or byte offset where known, and what is wrong. On
 * success the message is left empty.
 */
struct catacal_diag {
	char msg[CATACAL_DIAG_MAX];
};

#ifdef __cplusplus
}
#endif

#endif /* CATACAL_COMMON_H */
