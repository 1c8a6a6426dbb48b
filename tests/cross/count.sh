#!/bin/sh
# Instructions per output pixel of the remap kernels on AArch64, counted under
# qemu-aarch64 without perf or a TCG plugin: one instruction per translation block
# (-singlestep), every block execution logged (-d nochain,exec), the log limited to the
# text of remap.o and remap_neon.o (-dfilter, addresses from the link map) and counted.
# What is counted is what callgrind counts on x86 in bench_remap: everything inside
# catacal_remap_rows() and the kernels it calls.
#
#   tests/cross/count.sh BUILD_DIR      (make cross-aarch64)
set -eu
B=${1:-build}/cross-aarch64
CC=aarch64-linux-gnu-gcc
mkdir -p "$B"
CFL="-std=c99 -O2 -fno-math-errno -falign-loops=32 -Wall -Wextra -Werror -Iinclude"
for f in remap remap_neon remap_x86 lut model image rng error; do
	$CC $CFL -c src/core/$f.c -o "$B/$f.o"
done
$CC $CFL -c tests/cross/remap_count.c -o "$B/remap_count.o"
$CC -static -Wl,-Map="$B/remap_count.map" -o "$B/remap_count" "$B"/remap_count.o \
	"$B"/remap.o "$B"/remap_neon.o "$B"/remap_x86.o "$B"/lut.o "$B"/model.o "$B"/image.o \
	"$B"/rng.o "$B"/error.o -lm
# the .text input sections of the two objects: " .text  0xADDR  0xSIZE  .../remap.o"
lo=0 hi=0
for sec in $(awk '$1 == ".text" && ($4 ~ /\/remap\.o$/ || $4 ~ /\/remap_neon\.o$/) {
	print $2 ":" $3 }' "$B/remap_count.map"); do
	a=$((${sec%%:*})) e=$((${sec%%:*} + ${sec##*:}))
	if [ "$lo" = 0 ] || [ "$a" -lt "$lo" ]; then lo=$a; fi
	if [ "$e" -gt "$hi" ]; then hi=$e; fi
done
range=""
[ "$hi" = 0 ] || range=$(printf '0x%x..0x%x' "$lo" $((hi - 1)))
[ -n "$range" ] || { echo "count.sh: no .text of remap.o in the link map" >&2; exit 1; }
count() { # variant pair interp runs
	qemu-aarch64 -singlestep -d nochain,exec -dfilter "$range" -D /dev/stderr \
		"$B/remap_count" "$@" 2>&1 >/dev/null | grep -c '^Trace' || true
}
echo "| source -> output, kernel | C instructions / px | NEON instructions / px | ratio |"
echo "| --- | --- | --- | --- |"
for k in "grey8 nearest" "grey8 bilinear" "rgb24 nearest" "rgb24 bilinear" \
	"rgbx32 nearest" "rgbx32 bilinear" "yuyv-grey8 nearest" "yuyv-grey8 bilinear" \
	"yuyv-rgb24 nearest" "yuyv-rgb24 bilinear" "yuyv-yuyv nearest" "yuyv-yuyv bilinear"; do
	set -- $k
	px=$(qemu-aarch64 "$B/remap_count" c "$1" "$2" 0)
	c=$(count c "$1" "$2" 2)
	n=$(count neon "$1" "$2" 2)
	awk -v k="$k" -v c="$c" -v n="$n" -v px="$px" 'BEGIN {
		printf "| %s | %.2f | %.2f | %.2fx |\n", k, c / 2 / px, n / 2 / px, c / n }'
done
echo
echo "(2 remaps of a 360x90 panorama of a 640x480 frame, qemu-aarch64 $(qemu-aarch64 --version | head -1 | awk '{print $3}'), $CC -O2 -falign-loops=32 for both; a ratio of 1.00x: NEON has no kernel of its own there, the C one runs)"
