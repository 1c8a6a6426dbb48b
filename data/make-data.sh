#!/bin/sh
# Regenerates the bundled sample images and their ground truth (make data).
# Usage: data/make-data.sh RENDER_TOOL OUTPUT_DIR
# Every command and seed is here; data/README.md describes the scenes.
set -eu
render=$1
out=$2

# (a) the paper's setup: 320x240, Table 4 camera, mild noise
"$render" --params "$out/paper.params" --pattern "$out/paper.pattern" \
	--noise 1 --blur 0.5 --seed 1 \
	-o "$out/paper-320x240.pgm" --truth "$out/paper-320x240.truth"

# (b) a modern 640x480 camera with the paper's mirror (k = 3.92)
"$render" --pattern "$out/paper.pattern" --size 640x480 \
	--centre 319.68,235.86 --k 3.92 --alpha 391.44 --delta 0.6,-0.4,-3.7 --psi 0.3 \
	--noise 2 --blur 0.7 --seed 2 \
	-o "$out/modern-640x480.pgm" --truth "$out/modern-640x480.truth"

# (c) a hard case: mirror 60 px off the image centre, strong vignetting and gradient,
#     clutter, noise 6, blur 1.2, a mast hiding vertical line 9
"$render" --pattern "$out/paper.pattern" --size 640x480 \
	--centre 368,276 --k 3.92 --alpha 391.44 --delta -1.2,0.9,-4.5 --psi 2.1 \
	--vignetting 0.5 --gradient 0.3,-0.2 --clutter --occlude 72.7,10 \
	--noise 6 --blur 1.2 --seed 3 \
	-o "$out/hard-640x480.pgm" --truth "$out/hard-640x480.truth"
