#!/bin/sh
# Rebuild the seed corpora of tests/fuzz/corpus/ from the bundled data and the tools:
#   tests/fuzz/make-seeds.sh [BUILD]      (BUILD: where the tools are, default build)
# Seeds are small valid files (a few KB at most), named seed-*; inputs a fuzzer found
# (crash-*, leak-*, timeout-*, ...) are kept beside them and never touched here.
set -eu
cd "$(dirname "$0")/../.."
B=${1:-build}/bin
C=tests/fuzz/corpus
PY=${PYTHON:-/usr/bin/python3}
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
for t in pnm pattern params points truth lut lut_crc config manifest detect; do
	mkdir -p "$C/$t"
	rm -f "$C/$t"/seed-*
done

# ---- images: every PNM flavour, small; the detector's from the bundled samples -------
"$PY" - "$C" <<'PYEOF'
import sys, cv2, numpy as np
c = sys.argv[1]
def w(name, data):
    open(f"{c}/{name}", "wb").write(data)
paper = cv2.imread("data/paper-320x240.pgm", cv2.IMREAD_UNCHANGED)
small = cv2.resize(paper, (32, 24), interpolation=cv2.INTER_AREA)
w("pnm/seed-p5-32x24.pgm", b"P5\n32 24\n255\n" + small.tobytes())
tiny = cv2.resize(paper, (8, 6), interpolation=cv2.INTER_AREA)
w("pnm/seed-p2-8x6.pgm", b"P2\n# plain, maxval 15\n8 6\n15\n" +
  "\n".join(" ".join(str(int(v) * 15 // 255) for v in row) for row in tiny).encode() + b"\n")
rgb = np.dstack([small[:12, :16], small[12:, :16], small[:12, 16:]])
w("pnm/seed-p6-16x12.ppm", b"P6\n16 12\n255\n" + rgb.tobytes())
w("pnm/seed-p3-4x3.ppm", b"P3 4 3 255\n" +
  " ".join(str(int(v)) for v in rgb[:3, :4].reshape(-1)).encode() + b"\n")
g16 = (small[:12, :16].astype(np.uint32) * 257).astype(">u2")
w("pnm/seed-p5-16bit-16x12.pgm", b"P5 16 12 65535\n" + g16.tobytes())
g10 = (small[:6, :8].astype(np.uint32) * 1000 // 255).astype(">u2")
w("pnm/seed-p5-maxval1000-8x6.pgm", b"P5\n8 6\n#comment\n1000\n" + g10.tobytes() + b"trailing")
p16 = (rgb[:6, :8].astype(np.uint32) * 257).astype(">u2")
w("pnm/seed-p6-16bit-8x6.ppm", b"P6\n8 6\n65535\n" + p16.tobytes())
w("pnm/seed-p5-1x1.pgm", b"P5 1 1 1\n\x01")
for (name, img, size) in [("paper-160x120", paper, (160, 120)), ("paper-96x72", paper, (96, 72)),
                          ("paper-64x48", paper, (64, 48))]:
    im = cv2.resize(img, size, interpolation=cv2.INTER_AREA)
    w(f"detect/seed-{name}.pgm", b"P5\n%d %d\n255\n" % size + im.tobytes())
PYEOF

# ---- pattern and params ----------------------------------------------------------------
cp data/paper.pattern "$C/pattern/seed-paper.pattern"
printf 'catacal_pattern = 1\ndiameter_mm = 80\nvertical_lines = 3\nhorizontal_lines = 2\nspacing_mm = 12.5\nline_width_mm = 0.75\n' \
	> "$C/pattern/seed-required-only.pattern"
printf 'catacal_pattern = 1 # version\n\n  diameter_mm=1e2\nvertical_lines = 256\nhorizontal_lines = 64\nspacing_mm = 2\nline_width_mm = 0.5\ntop_z_mm = -20\nmargin_mm = 0\n' \
	> "$C/pattern/seed-limits.pattern"
cp data/paper.params "$C/params/seed-paper.params"
"$B"/catacal-detect -q --pattern data/paper.pattern data/modern-640x480.pgm -o "$T/modern.points" 2>/dev/null
"$B"/catacal-calib -q --points "$T/modern.points" -o "$T/modern.params"
cp "$T/modern.params" "$C/params/seed-modern-sd-residuals.params"

# ---- points: the first 12 of a detection, and an empty set ---------------------------
"$PY" - "$T/modern.points" "$C/points" <<'PYEOF'
import sys
lines = open(sys.argv[1]).read().splitlines()
pts = [l for l in lines if l.startswith("point")][:12]
head = [l for l in lines if not l.startswith("point") and not l.startswith("count")]
out = [l for l in head if not l.startswith("#")] + ["count = %d" % len(pts)] + pts
open(sys.argv[2] + "/seed-modern-12.points", "w").write("\n".join(out) + "\n")
open(sys.argv[2] + "/seed-empty.points", "w").write(
    "# no points\ncatacal_points = 1\nimage_width = 2\nimage_height = 2\ncount = 0\n")
PYEOF

# ---- truth: a render of a 3 x 2 pattern -----------------------------------------------
printf 'catacal_pattern = 1\ndiameter_mm = 55\nvertical_lines = 3\nhorizontal_lines = 2\nspacing_mm = 10\nline_width_mm = 1\n' \
	> "$T/small.pattern"
"$B"/catacal-render --pattern "$T/small.pattern" -S 1 -o "$T/small.pgm" -t "$C/truth/seed-3x2.truth"
"$B"/catacal-render -p data/paper.params --pattern "$T/small.pattern" --size 64x48 --centre 31,25 \
	--alpha 40 -S 1 -o "$T/small2.pgm" -t "$C/truth/seed-3x2-64x48.truth"

# ---- tables: each view kind, tiny ------------------------------------------------------
L="$B/catacal-lut data/paper.params -q"
$L --view pano --width 24 --height 6 -o "$C/lut/seed-pano-24x6.lut"
$L --view pano --width 16 --height 4 --flip --rim 110 --disc 20 -o "$C/lut/seed-pano-flip-rim.lut"
$L --view equirect --width 12 --height 6 -o "$C/lut/seed-equirect-12x6.lut"
$L --view perspective --width 8 --height 6 --pitch -30 --fov 100 -o "$C/lut/seed-perspective-8x6.lut"
$L --view ground --extent 2000 --mm-per-px 200 -o "$C/lut/seed-ground-10x10.lut"
cp "$C"/lut/seed-* "$C/lut_crc/"

# ---- the daemon's configuration and an install manifest -------------------------------
cp firmware/robotd.conf.example "$C/config/seed-example.conf"
printf 'catacal_robotd = 1\ndevice = 0\npattern = paper.pattern\ninstall_dir = /var/lib/catacal\n' \
	> "$C/config/seed-minimal.conf"
cat > "$C/config/seed-views-gpio.conf" <<'CONF'
catacal_robotd = 1
device = file:frame.pgm
size = 640x480
format = mjpeg
control = auto_exposure=off
control = exposure_time_absolute=200
pattern = ./paper.pattern
aspect = rim
centre = 320,240
psi = triplets
paper_only = yes
huber_px = 1.5
crossval = 10,20
jackknife = no
seed = 7
button_chip = 0
button_line = 4
button_bias = pull-down
led_chip = /dev/gpiochip0
led_line = 5
led_active_low = yes
debounce_ms = 50
long_press_ms = 0
install_dir = robot
save_capture = no
view.a = equirect
view.a.width = 64
view.a.flip = yes
view.b = ground
view.b.camera-height = 250
view.b.mm-per-px = 10
view.c = perspective
view.c.yaw = 90
view.c.roll = 5
view.c.rim = 200
view.c.disc = 20
CONF
# gen-000007/camera.params of fuzz_manifest(): "hello robot\n", 12 bytes, FNV-1a 6f229eb8d66c9f93
printf 'catacal_install = 1\n# a set\ngeneration = 7\nprevious = gen-000006\ncreated = 2026-12-18T12:00:00Z\nfile = camera.params 12 6f229eb8d66c9f93\n' \
	> "$C/manifest/seed-one-file"
printf 'catacal_install = 1\ngeneration = 7\ncreated = 2026-12-18T12:00:00Z\n' \
	> "$C/manifest/seed-no-files"
du -sh "$C"/*
