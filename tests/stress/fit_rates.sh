#!/bin/sh
# The goodness-of-fit verdict of catacal-calib on renders (issue 11 item 1, issue 15):
# aligned renders (several seeds, resolutions, noise and blur levels) should be accepted;
# renders calibrated with a wrong pattern file (spacing or diameter off) or with non-square
# pixels (aspect != 1, calibrated as square) should be refused as a poor fit (exit 6).
# Prints one line per case (exit status, fit ratio) and the rates per group.
#   usage: tests/stress/fit_rates.sh [BUILD_DIR] [SEEDS]
set -u
B=${1:-build}/bin
SEEDS=${2:-8}
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
cat > "$T/base.pattern" <<P
catacal_pattern = 1
diameter_mm = 55
vertical_lines = 17
horizontal_lines = 6
spacing_mm = 10
line_width_mm = 1
top_z_mm = 0
margin_mm = 5
P
pattern() { # NAME DIAMETER SPACING
	sed -e "s/^diameter_mm = .*/diameter_mm = $2/" -e "s/^spacing_mm = .*/spacing_mm = $3/" \
		"$T/base.pattern" > "$T/$1.pattern"
}
pattern spacing+2 55 10.2
pattern spacing-2 55 9.8
pattern spacing+5 55 10.5
pattern diameter+2 56.1 10
pattern diameter-5 52.25 10

# one case: GROUP, then catacal-calib's arguments; prints "GROUP status ratio"
run() {
	g=$1; shift
	"$B/catacal-calib" -q --crossval 15,0 --no-jackknife -j "$T/r.json" "$@" \
		> /dev/null 2> "$T/err"
	st=$?
	ratio=$(python3 -c "import json; a=json.load(open('$T/r.json'))['acceptance']; print('%.3g' % a['fit_ratio'] if a['fit_tested'] else 'untested')" 2>/dev/null || echo -)
	echo "$g $st $ratio"
}

render() { # OUT SIZE SCALE NOISE BLUR SEED [ASPECT]
	w=${2%x*}; h=${2#*x}
	asp=${7:-1}
	# the paper's camera scaled to the size, the centre and Delta moved with the seed
	python3 - "$T/cam.params" "$w" "$h" "$3" "$6" "$asp" <<'PY'
import sys, random
out, w, h, sc, seed, asp = sys.argv[1], int(sys.argv[2]), int(sys.argv[3]), float(sys.argv[4]), int(sys.argv[5]), float(sys.argv[6])
r = random.Random(seed)
open(out, "w").write(
    "catacal_params = 1\nimage_width = %d\nimage_height = %d\nu0_px = %.4f\nv0_px = %.4f\n"
    "k = %.4f\nalpha_px = %.4f\ndx_mm = %.4f\ndy_mm = %.4f\ndz_mm = %.4f\npsi_rad = %.4f\n"
    "aspect = %.4f\n" % (w, h, w / 2 + r.uniform(-8, 8) * sc, h / 2 + r.uniform(-8, 8) * sc,
    r.uniform(3.5, 4.5), 195.72 * sc * r.uniform(0.97, 1.03), r.uniform(-1, 1), r.uniform(-1, 1),
    r.uniform(-5, -2), r.uniform(0, 6.28), asp))
PY
	"$B/catacal-render" -p "$T/cam.params" --noise "$4" --blur "$5" --seed "$6" -o "$1" \
		> /dev/null 2>&1
}

for s in $(seq 1 "$SEEDS"); do
	for cfg in "320x240 1 1 0.5" "640x480 2 2 0.7" "640x480 2 4 1.0" "1280x960 4 2 0.8"; do
		set -- $cfg
		if ! render "$T/img.pgm" "$1" "$2" "$3" "$4" "$s"; then
			echo "render-failed-$1 9 -"
			continue
		fi
		run "aligned-$1-n$3" "$T/img.pgm"
		for p in spacing+2 spacing-2 spacing+5 diameter+2 diameter-5; do
			run "wrong-$p" --pattern "$T/$p.pattern" "$T/img.pgm"
		done
		for a in 1.01 1.03; do
			render "$T/img.pgm" "$1" "$2" "$3" "$4" "$s" "$a" || continue
			run "aspect-$a" "$T/img.pgm"
		done
	done
done > "$T/all"
cat "$T/all"
echo "--- per group: cases, exit 0 (accepted), exit 6 (poor fit), other exits; median ratio"
sort "$T/all" | awk '{n[$1]++; if ($2==0) a[$1]++; else if ($2==6) p[$1]++; else o[$1]++; r[$1]=r[$1] " " $3}
	END {for (g in n) printf "%-22s %3d  accepted %3d  poor fit %3d  other %3d  ratios%s\n", g, n[g], a[g], p[g], o[g], r[g]}' | sort
