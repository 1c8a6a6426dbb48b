#!/bin/sh
# kill -9 catacal-calib, catacal-lut and catacal-unwarp at random moments until each was
# killed N times (a run that ends before its kill does not count; issue 15): after each kill, the outputs must be whole (the old set or the new one, each
# file complete and valid) and, after the next run of the same tool, no temp file may be
# left in the output directories.
#   usage: tests/stress/kill9.sh [BUILD_DIR] [N] [TOOLS]  (make kill9; TOOLS: a subset of
#          "calib lut unwarp", the default)
set -u
B=$(cd "${1:-build}" && pwd)/bin
N=${2:-100}
TOOLS=${3:-calib lut unwarp}
TOP=$(cd "$(dirname "$0")/../.." && pwd)
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
cd "$T" || exit 1
mkdir out frames uout

# a random delay in microseconds below $1
rnd() { od -An -N4 -tu4 /dev/urandom | awk -v m="$1" '{print $1 % m}'; }
usleep() { sleep "$(awk -v u="$1" 'BEGIN {printf "%.6f", u / 1e6}')"; }

temps() { ls -a "$@" 2>/dev/null | grep -c 'catacal\.tmp\.' ; }

cp "$TOP/data/modern-640x480.pgm" frames/a.pgm
cp "$TOP/data/modern-640x480.pgm" frames/b.pgm
cp "$TOP/data/modern-640x480.pgm" frames/c.pgm

calib() { "$B/catacal-calib" -q --crossval 15,10 --no-jackknife "$TOP/data/modern-640x480.pgm" \
	-o out/cam.params -j out/cam.json -r out/cam.txt --overlay out/cam.ppm \
	--export-opencv out/cam.yml; }
lut() { "$B/catacal-lut" -q out/cam.params --view pano --width 1440 -o out/pano.lut; }
unwarp() { "$B/catacal-unwarp" -q out/pano.lut frames -o uout; }

# check the outputs: each file whole (parsed by its reader or a complete PPM/PGM/JSON)
check_calib() {
	"$B/catacal-lut" -q out/cam.params --view pano --width 64 -o "$T/probe.lut" > /dev/null 2>&1 || return 1
	python3 -c "import json; json.load(open('out/cam.json'))" 2> /dev/null || return 1
	grep -q 'timings (ms)' out/cam.txt || return 1
	grep -q '^%YAML' out/cam.yml || return 1
	python3 - out/cam.ppm <<'PY' || return 1
import sys
d = open(sys.argv[1], 'rb').read()
parts = d.split(b'\n', 3)
w, h = map(int, parts[1].split()); assert parts[0] == b'P6' and len(parts[3]) == w * h * 3
PY
	# the set: params and JSON from the same run
	python3 - out/cam.json out/cam.params <<'PY' || return 2
import json, sys
j = json.load(open(sys.argv[1]))
p = dict(l.split(' = ', 1) for l in open(sys.argv[2]).read().splitlines() if ' = ' in l and not l.startswith('#'))
assert abs(float(p['u0_px']) - j['model']['u0']) < 1e-9
PY
}
check_lut() { "$B/catacal-unwarp" -q out/pano.lut "$TOP/data/modern-640x480.pgm" -o "$T/probe.pgm" > /dev/null 2>&1; }
check_unwarp() {
	for f in uout/*.pgm; do
		[ -e "$f" ] || continue
		python3 - "$f" <<'PY' || return 1
import sys
d = open(sys.argv[1], 'rb').read()
parts = d.split(b'\n', 3)
w, h = map(int, parts[1].split()); assert parts[0] == b'P5' and len(parts[3]) == w * h
PY
	done
}

# a first complete run of each, so that there are old outputs to protect
calib || { echo "calib failed"; exit 1; }
lut || { echo "lut failed"; exit 1; }
unwarp || { echo "unwarp failed"; exit 1; }

# how long a run takes, to spread the kills over it (microseconds)
dur() { s=$(date +%s%N); "$@" > /dev/null 2>&1; e=$(date +%s%N); echo $(( (e - s) / 1000 + 1 )); }

for tool in $TOOLS; do
	D=$(dur $tool)
	D0=$D
	killed=0 finished=0 torn=0 mixed=0 stray_after_kill=0 stray=0
	i=0
	while [ $killed -lt "$N" ] && [ $i -lt $((3 * N)) ]; do
		$tool > /dev/null 2>&1 &
		pid=$!
		usleep "$(rnd "$D")"
		if kill -9 "$pid" 2> /dev/null; then
			killed=$((killed + 1))
			D=$((D * 9 / 8 + 1)) # and back up: the kills stay spread over the run
		else
			# it ended first: the machine is faster than when D was measured
			finished=$((finished + 1))
			D=$((D * 3 / 4 + 1))
		fi
		wait "$pid" 2> /dev/null
		stray_after_kill=$((stray_after_kill + $(temps out uout)))
		check_$tool; r=$?
		[ $r -eq 1 ] && torn=$((torn + 1))
		[ $r -eq 2 ] && mixed=$((mixed + 1))
		# the next run cleans up after the killed one
		$tool > /dev/null 2>&1 || echo "$tool: a run after a kill failed"
		stray=$((stray + $(temps out uout)))
		i=$((i + 1))
	done
	echo "$tool: $i runs, run time ${D0} us (kill window 0 .. $D us at the end), killed $killed, finished before the kill $finished;" \
		"torn outputs $torn, mixed sets $mixed; temps left by the kills $stray_after_kill," \
		"temps after the next run $stray"
done
