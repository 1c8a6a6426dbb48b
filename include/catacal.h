/**
 * @file catacal.h
 * @brief Umbrella header: everything catacal offers.
 *
 * catacal calibrates hyperbolic catadioptric cameras from one image of a cylindrical
 * grid and builds lookup tables that unwarp their frames. The freestanding core (no
 * allocation, no stdio) is declared in model.h, pattern.h, image.h, rng.h, solve.h and in the
 * core parts of the other headers; functions marked "(host)" need the host layer
 * (libc, NLopt, V4L2). Conventions: DESIGN.md 2, restated in catacal/model.h.
 */
#ifndef CATACAL_H
#define CATACAL_H

#include "catacal/button.h"
#include "catacal/calib.h"
#include "catacal/chain.h"
#include "catacal/common.h"
#include "catacal/corners.h"
#include "catacal/detect.h"
#include "catacal/export.h"
#include "catacal/file.h"
#include "catacal/average.h"
#include "catacal/grab.h"
#include "catacal/image.h"
#include "catacal/imageio.h"
#include "catacal/lut.h"
#include "catacal/model.h"
#include "catacal/params.h"
#include "catacal/pattern.h"
#include "catacal/planar.h"
#include "catacal/print.h"
#include "catacal/quasi.h"
#include "catacal/render.h"
#include "catacal/rng.h"
#include "catacal/solve.h"
#include "catacal/text.h"
#include "catacal/validate.h"

#endif /* CATACAL_H */
