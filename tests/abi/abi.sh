#!/bin/sh
# The ABI check: libcatacal's public ABI (functions, and the types reachable from
# include/catacal/*.h) against the committed baseline, with Debian's abigail-tools.
#
#   tests/abi/abi.sh check    LIB   compare LIB with tests/abi/libcatacal.so.<major>.abi
#   tests/abi/abi.sh baseline LIB   (re)write that baseline from LIB
#
# Policy: an incompatible change (a removed function, a struct that changed size or
# layout, a changed signature) fails unless the SONAME's major was bumped, and a new major
# needs its own baseline; compatible additions pass with a note to refresh the baseline.
# tests/abi/suppressions.abignore names the structs that may grow at their end (library-
# allocated, or carrying their size) and says why for each.
set -eu
top=$(cd "$(dirname "$0")/../.." && pwd)
mode=${1:-}
lib=${2:-}
[ -n "$mode" ] && [ -f "$lib" ] || { echo "usage: $0 check|baseline LIB" >&2; exit 2; }
command -v abidiff >/dev/null 2>&1 || { echo "abi: abidiff is missing (apt-get install abigail-tools)" >&2; exit 2; }

soname=$(readelf -d "$lib" | sed -n 's/.*(SONAME).*\[\(.*\)\]/\1/p')
[ -n "$soname" ] || { echo "abi: $lib has no SONAME" >&2; exit 1; }
base="$top/tests/abi/$soname.abi"
dump() {
	abidw --headers-dir "$top/include/catacal" --header-file "$top/include/catacal.h" \
	  --no-corpus-path --no-show-locs --drop-private-types "$1"
}

case "$mode" in
baseline)
	dump "$lib" > "$base.tmp"
	mv "$base.tmp" "$base"
	echo "abi: wrote $base ($(grep -c '<elf-symbol ' "$base") symbols)"
	;;
check)
	if [ ! -f "$base" ]; then
		echo "abi: no baseline for $soname: a new SONAME needs one (make abi-baseline, commit $base)" >&2
		exit 1
	fi
	cur="${TMPDIR:-/tmp}/catacal-abi.$$"
	dump "$lib" > "$cur.abi"
	set +e
	abidiff --suppressions "$top/tests/abi/suppressions.abignore" "$base" "$cur.abi" > "$cur.txt" 2>&1
	rc=$?
	set -e
	cat "$cur.txt"
	# "Functions changes summary: R Removed, C Changed (F filtered out), A Added functions"
	bad=$(sed -n 's/^\(Functions\|Variables\) changes summary: \([0-9]*\) Removed, \([0-9]*\) Changed.*/\2 \3/p' "$cur.txt" |
	      awk '{ n += $1 + $2 } END { print n + 0 }')
	rm -f "$cur.abi" "$cur.txt"
	if [ $((rc & 3)) -ne 0 ]; then
		echo "abi: abidiff failed (status $rc)" >&2
		exit 1
	elif [ $((rc & 8)) -ne 0 ] || [ "$bad" -gt 0 ]; then
		echo "abi: INCOMPATIBLE change against $base without a SONAME bump" >&2
		echo "     ($bad removed or changed functions/variables, abidiff status $rc): bump" >&2
		echo "     SOVERSION in the Makefile and write a new baseline, or keep the ABI" >&2
		exit 1
	elif [ $((rc & 4)) -ne 0 ]; then
		echo "abi: compatible additions against $base: refresh it with make abi-baseline"
	else
		echo "abi: $soname matches $base"
	fi
	;;
*)
	echo "usage: $0 check|baseline LIB" >&2
	exit 2
	;;
esac
