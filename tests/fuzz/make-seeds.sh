#!/bin/sh
# Rebuild the seed corpora of tests/fuzz/corpus/ from the bundled data and the tools:
#   tests/fuzz/make-seeds.sh [BUILD]      (BUILD: where the tools are, default build)
# Seeds are small valid files (a few KB at most), named seed-*; inputs a fuzzer found
# (crash-*, leak-*, timeout-*, ...) are kept beside them and never touched here.
set -eu
cd "$(dirname "$0")/../.."
B=${1:-build}/bin
PY=${PYTHON:-/usr/bin/python3}
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
TARGETS="pnm png jpeg pattern params points truth lut lut_crc config manifest detect"
TARGETS="$TARGETS corners"
C=$T/corpus # made there, replacing the seeds of tests/fuzz/corpus/ only when all are made
for t in $TARGETS; do
	mkdir -p "$C/$t"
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

# ---- PNG (written here, every colour type and depth) and JPEG (OpenCV's libjpeg) ----------
"$PY" - "$C" <<'PYEOF'
import sys, struct, zlib, cv2, numpy as np
c = sys.argv[1]
paper = cv2.imread("data/paper-320x240.pgm", cv2.IMREAD_UNCHANGED)
g = cv2.resize(paper, (16, 12), interpolation=cv2.INTER_AREA)
def chunk(t, d):
    return struct.pack(">I", len(d)) + t + d + struct.pack(">I", zlib.crc32(t + d) & 0xffffffff)
def png(name, w, h, depth, ctype, rows, interlace=0, extra=b""):
    raw = b"".join(b"\x00" + r for r in rows)  # filter 0 on every row
    data = (b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", w, h, depth, ctype, 0, 0, interlace))
            + extra + chunk(b"IDAT", zlib.compress(raw, 9)) + chunk(b"IEND", b""))
    open(f"{c}/png/{name}", "wb").write(data)
def pack(vals, depth):  # one row of samples below 8 bits, MSB first
    bits = "".join(format(int(v), "0%db" % depth) for v in vals)
    bits += "0" * (-len(bits) % 8)
    return bytes(int(bits[i:i + 8], 2) for i in range(0, len(bits), 8))
png("seed-gray8-16x12.png", 16, 12, 8, 0, [r.tobytes() for r in g])
png("seed-gray16-8x6.png", 8, 6, 16, 0, [(r.astype(np.uint32) * 257).astype(">u2").tobytes() for r in g[:6, :8]])
png("seed-gray1-16x4.png", 16, 4, 1, 0, [pack(r > 128, 1) for r in g[:4]])
png("seed-gray4-8x4.png", 8, 4, 4, 0, [pack(r // 17, 4) for r in g[:4, :8]])
rgb = np.dstack([g, g[::-1], 255 - g])
png("seed-rgb8-16x12.png", 16, 12, 8, 2, [r.tobytes() for r in rgb])
png("seed-rgb16-4x3.png", 4, 3, 16, 2, [(r.astype(np.uint32) * 257).astype(">u2").tobytes() for r in rgb[:3, :4]])
png("seed-gray-alpha-8x6.png", 8, 6, 8, 4, [np.stack([r, 255 - r], axis=-1).tobytes() for r in g[:6, :8]])
png("seed-rgba-8x6.png", 8, 6, 8, 6, [np.concatenate([rgb[y, :8], g[y, :8, None]], axis=1).tobytes() for y in range(6)])
pal = bytes(v for i in range(4) for v in (60 * i, 255 - 60 * i, 30 * i))
png("seed-palette2-8x4.png", 8, 4, 2, 3, [pack(r // 64, 2) for r in g[:4, :8]],
    extra=chunk(b"PLTE", pal) + chunk(b"tRNS", b"\x80"))
# Adam7 with 8-bit gray: pass rows built from the 8x8 image, filter 0
img8 = cv2.resize(paper, (8, 8), interpolation=cv2.INTER_AREA)
passes = [(0, 0, 8, 8), (4, 0, 8, 8), (0, 4, 4, 8), (2, 0, 4, 4), (0, 2, 2, 4), (1, 0, 2, 2), (0, 1, 1, 2)]
raw = b""
for (x0, y0, dx, dy) in passes:
    for y in range(y0, 8, dy):
        raw += b"\x00" + bytes(img8[y, x0::dx])
data = (b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", 8, 8, 8, 0, 0, 0, 1))
        + chunk(b"IDAT", zlib.compress(raw, 9)) + chunk(b"IEND", b""))
open(f"{c}/png/seed-gray8-adam7-8x8.png", "wb").write(data)
j = lambda name, im, *p: open(f"{c}/jpeg/{name}", "wb").write(cv2.imencode(".jpg", im, list(p))[1].tobytes())
j("seed-gray-32x24.jpg", cv2.resize(paper, (32, 24), interpolation=cv2.INTER_AREA), cv2.IMWRITE_JPEG_QUALITY, 75)
col = cv2.cvtColor(cv2.resize(paper, (16, 16), interpolation=cv2.INTER_AREA), cv2.COLOR_GRAY2BGR)
col[:, :8, 2] = 255
j("seed-color420-16x16.jpg", col, cv2.IMWRITE_JPEG_QUALITY, 60)
j("seed-color-progressive-16x16.jpg", col, cv2.IMWRITE_JPEG_QUALITY, 80, cv2.IMWRITE_JPEG_PROGRESSIVE, 1)
j("seed-color-restart-16x16.jpg", col, cv2.IMWRITE_JPEG_QUALITY, 50, cv2.IMWRITE_JPEG_RST_INTERVAL, 1)
j("seed-gray-optimized-8x8.jpg", img8, cv2.IMWRITE_JPEG_QUALITY, 95, cv2.IMWRITE_JPEG_OPTIMIZE, 1)
PYEOF

# ---- pattern and params ----------------------------------------------------------------
cp data/paper.pattern "$C/pattern/seed-paper.pattern"
printf 'catacal_pattern = 1\ndiameter_mm = 80\nvertical_lines = 3\nhorizontal_lines = 2\nspacing_mm = 12.5\nline_width_mm = 0.75\n' \
	> "$C/pattern/seed-required-only.pattern"
printf 'catacal_pattern = 1 # version\n\n  diameter_mm=1e2\nvertical_lines = 256\nhorizontal_lines = 64\nspacing_mm = 2\nline_width_mm = 0.5\ntop_z_mm = -20\nmargin_mm = 0\n' \
	> "$C/pattern/seed-limits.pattern"
# with a glass wall
printf 'catacal_pattern = 1\ndiameter_mm = 60\nvertical_lines = 8\nhorizontal_lines = 3\nspacing_mm = 10\nline_width_mm = 1\nwall_mm = 3.5\nwall_index = 1.52\n' \
	> "$C/pattern/seed-wall.pattern"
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
printf 'wall_mm = 2\nwall_index = 1.5\n' | cat "$T/small.pattern" - > "$T/wall.pattern"
"$B"/catacal-render --pattern "$T/wall.pattern" -S 1 -o "$T/wall.pgm" \
	-t "$C/truth/seed-3x2-wall.truth"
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
# ---- planar board corners -------------------------------------------------------------
printf 'catacal_corners = 1\nboard_cols = 3\nboard_rows = 2\nsquare_mm = 30\nimage_width = 100\nimage_height = 50\nviews = 2\nview = a b.jpg\ncorners = 3\ncorner = 0 0 1.5 2.25\ncorner = 2 1 99.5 -0.5 0.125\ncorner = 1 0 50 25 # comment\nview = empty.png\ncorners = 0\n' \
	> "$C/corners/seed-two-views.corners"
printf 'catacal_corners = 1\nviews = 0\nimage_height = 1\nimage_width = 1\nsquare_mm = 1e-3\nboard_rows = 64\nboard_cols = 64\n' \
	> "$C/corners/seed-no-views.corners"
for t in $TARGETS; do
	mkdir -p "tests/fuzz/corpus/$t"
	rm -f "tests/fuzz/corpus/$t"/seed-*
	cp "$C/$t"/seed-* "tests/fuzz/corpus/$t/"
done
du -sh tests/fuzz/corpus/*
