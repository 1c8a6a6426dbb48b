#!/bin/sh
# The layer graph, one way only: core <- host <- firmware <- tools (DESIGN.md 1).
#
#   tests/layers.sh [-r ROOT] [-b BUILD] [-a ALLOW]
#
# Includes (ROOT, default the source tree): every `#include "..."` of src/core, src/host,
# firmware, tools and include/ is resolved as the compiler would (the file's own folder,
# then include/, src/host, tools, firmware) and must name
#   - a public header (include/) of the same layer or one below, or
#   - a file of the same layer, or
#   - from the host, a core file (core and host are one library, libcatacal).
# A layer that reaches into the internals of another (firmware including src/host/host.h,
# a tool including ../firmware/robotd.h) or into a layer above is a violation. The core
# includes only the freestanding C headers (and the compilers' SIMD intrinsics); only the
# firmware includes <gpiod.h>.
#
# Links (BUILD, when given: the objects in BUILD/obj and BUILD/libcatacal.so): no object
# needs a symbol that only an object of a layer above defines, and the firmware and the
# tools need from the library only what libcatacal.so exports.
#
# ALLOW (default tests/layers.allow) lists the known violations that are being removed,
# one per line: `include FILE TARGET` or `symbol OBJECT SYMBOL` (shell patterns), a
# comment after '#'. Every use of the list is printed; an entry nothing matches any more is
# printed as stale, to be deleted. Exit status: 0 without unlisted violations, 1 with, 2 on
# a usage error.
set -u

root=$(cd "$(dirname "$0")/.." && pwd)
build=
allow=
while getopts r:b:a: opt; do
	case $opt in
	r) root=$OPTARG ;;
	b) build=$OPTARG ;;
	a) allow=$OPTARG ;;
	*) echo "usage: $0 [-r ROOT] [-b BUILD] [-a ALLOW]" >&2; exit 2 ;;
	esac
done
[ -n "$allow" ] || allow=$root/tests/layers.allow
[ -d "$root/src/core" ] || { echo "layers: $root has no src/core" >&2; exit 2; }
tmp=$(mktemp -d "${TMPDIR:-/tmp}/layers.XXXXXX") || exit 2
trap 'rm -rf "$tmp"' EXIT HUP INT TERM

# The public headers of the core: those the freestanding core may include; every other
# public header belongs to the host, gpio.h to the firmware.
CORE_HEADERS="common.h image.h model.h pattern.h rng.h solve.h detect.h lut.h quasi.h button.h planar.h average.h"
FIRMWARE_HEADERS="gpio.h robotd.h robotd_install.h"
# The C headers a freestanding core may include (C99 4p6), and the compilers' intrinsics.
CORE_SYSTEM="float.h iso646.h limits.h stdarg.h stdbool.h stddef.h stdint.h math.h string.h
arm_neon.h immintrin.h cpuid.h"

viol=$tmp/violations
: > "$viol"

# ---- includes ------------------------------------------------------------------------------
(cd "$root" && find src/core src/host firmware tools include -type f 2>/dev/null) |
	LC_ALL=C sort > "$tmp/tree"
grep '\.[ch]$' "$tmp/tree" > "$tmp/sources"
# FILE<TAB>q NAME or FILE<TAB>s NAME, one line per include
(cd "$root" && xargs awk '
	/^[ \t]*#[ \t]*include[ \t]*"/ { split($0, a, "\""); print FILENAME "\tq " a[2]; next }
	/^[ \t]*#[ \t]*include[ \t]*</ { sub(/^[^<]*</, ""); sub(/>.*/, ""); print FILENAME "\ts " $0 }
' < "$tmp/sources") > "$tmp/includes"
awk -F'\t' -v tree="$tmp/tree" -v sources="$tmp/sources" -v core_h="$CORE_HEADERS" \
    -v fw_h="$FIRMWARE_HEADERS" -v core_sys="$(echo $CORE_SYSTEM)" '
	function rank(l) { return l == "core" ? 0 : l == "host" ? 1 : l == "firmware" ? 2 : 3 }
	# layer and visibility (pub, int) of a repo-relative path
	function classify(p,   h) {
		if (p == "include/catacal.h") return "host pub"
		if (p ~ /^include\/catacal\//) {
			h = p; sub(/^include\/catacal\//, "", h)
			if (index(" " core_h " ", " " h " ")) return "core pub"
			if (index(" " fw_h " ", " " h " ")) return "firmware pub"
			return "host pub"
		}
		if (p ~ /^src\/core\//) return "core int"
		if (p ~ /^src\/host\//) return "host int"
		if (p ~ /^firmware\//) return "firmware int"
		if (p ~ /^tools\//) return "tools int"
		return "none none"
	}
	# a/b/../c -> a/c
	function norm(p,   n, i, s, k, out) {
		n = split(p, s, "/"); k = 0
		for (i = 1; i <= n; i++) {
			if (s[i] == "." || s[i] == "") continue
			if (s[i] == ".." && k > 0 && t[k] != "..") { k--; continue }
			t[++k] = s[i]
		}
		out = t[1]; for (i = 2; i <= k; i++) out = out "/" t[i]
		return out
	}
	BEGIN {
		while ((getline f < tree) > 0) intree[f] = 1
		while ((getline f < sources) > 0) nfiles++
		nsys = split(core_sys, a, " "); for (i = 1; i <= nsys; i++) coresys[a[i]] = 1
		ndirs = split("include src/host tools firmware", dirs, " ")
	}
	{
		f = $1; kind = substr($2, 1, 1); name = substr($2, 3); ninc++
		split(classify(f), c, " "); from = c[1]
		if (from == "none") next
		if (kind == "s") {
			if (from == "core" && !(name in coresys))
				print "include", f, "<" name ">", "the core is freestanding: <" name "> is not one of its headers"
			if (name == "gpiod.h" && from != "firmware")
				print "include", f, "<" name ">", "only the firmware uses libgpiod"
			next
		}
		d = f; sub(/\/[^\/]*$/, "", d)
		target = ""
		if (norm(d "/" name) in intree) target = norm(d "/" name)
		for (i = 1; target == "" && i <= ndirs; i++)
			if (norm(dirs[i] "/" name) in intree) target = norm(dirs[i] "/" name)
		if (target == "") { print "include", f, "\"" name "\"", "not found in the tree"; next }
		split(classify(target), c, " "); to = c[1]; vis = c[2]
		if (to == "none")
			print "include", f, target, "outside the layers"
		else if (rank(to) > rank(from))
			print "include", f, target, from " includes from " to ", a layer above"
		else if (vis == "int" && to != from && !(from == "host" && to == "core"))
			print "include", f, target, from " reaches into the internals of " to " (public headers only)"
	}
	END { print nfiles, ninc > "/dev/stderr" }
' "$tmp/includes" >> "$viol" 2> "$tmp/counts"
read -r nfiles ninc < "$tmp/counts"

# ---- links -----------------------------------------------------------------------------------
nobj=0
if [ -n "$build" ]; then
	# defined global symbols of each layer's objects: SYMBOL LAYER OBJECT
	: > "$tmp/defs"
	: > "$tmp/undef"
	for layer in core host firmware tools; do
		case $layer in
		core) d=src/core ;; host) d=src/host ;; *) d=$layer ;;
		esac
		objs=$( [ -d "$build/obj/$d" ] && find "$build/obj/$d" -name '*.o' | LC_ALL=C sort)
		[ -n "$objs" ] || continue
		nobj=$((nobj + $(echo "$objs" | wc -l)))
		# nm -A: OBJECT:[ADDR] TYPE SYMBOL
		nm -A --defined-only -g $objs 2>/dev/null |
			awk -v l=$layer -v b="$build/obj/" '{ o = $1; sub(/:.*/, "", o); sub(b, "", o)
				print $NF, l, o }' >> "$tmp/defs"
		nm -A -u $objs 2>/dev/null |
			awk -v l=$layer -v b="$build/obj/" '{ o = $1; sub(/:.*/, "", o); sub(b, "", o)
				print $NF, l, o }' >> "$tmp/undef"
	done
	if [ -f "$build/libcatacal.so" ]; then
		nm -D --defined-only "$build/libcatacal.so" | awk 'NF == 3 { print $3 }' \
			> "$tmp/exports"
	else
		: > "$tmp/exports"
	fi
	touch "$tmp/undef"
	# each undefined symbol: the lowest layer that defines it
	awk -v xf="$tmp/exports" '
		function rank(l) { return l == "core" ? 0 : l == "host" ? 1 : l == "firmware" ? 2 : 3 }
		BEGIN { while ((getline s < xf) > 0) exported[s] = 1 }
		FNR == NR { if (!($1 in low) || rank($2) < rank(low[$1])) { low[$1] = $2; where[$1] = $3 }; next }
		{
			sym = $1; l = $2; o = $3
			if (!(sym in low)) next          # libc, libm, libgpiod, ...
			if (rank(low[sym]) > rank(l))
				print "symbol", o, sym, l, "needs it from", low[sym], "(" where[sym] ")", "a layer above"
			else if (rank(l) >= 2 && rank(low[sym]) <= 1 && !(sym in exported))
				print "symbol", o, sym, l, "needs it from the library, which does not export it (" where[sym] ")"
		}' "$tmp/defs" "$tmp/undef" >> "$viol"
fi

# ---- the allow-list ----------------------------------------------------------------------------
# allow entries: KIND FILE-PATTERN TARGET-PATTERN [# why]
sed 's/#.*//' "$allow" 2>/dev/null | awk 'NF >= 3 { print NR, $1, $2, $3 }' > "$tmp/allow"
: > "$tmp/used"
bad=0
nallowed=0
while read -r kind file target why; do
	listed=
	while read -r n akind afile atarget; do
		[ "$akind" = "$kind" ] || continue
		# shellcheck disable=SC2254
		case $file in $afile) ;; *) continue ;; esac
		# shellcheck disable=SC2254
		case $target in $atarget) listed=$n; break ;; esac
	done < "$tmp/allow"
	if [ -n "$listed" ]; then
		echo "$listed" >> "$tmp/used"
		nallowed=$((nallowed + 1))
		echo "layers: allowed ($(basename "$allow"):$listed): $kind $file $target: $why"
	else
		bad=$((bad + 1))
		echo "layers: VIOLATION: $kind $file $target: $why"
	fi
done < "$viol"
while read -r n akind afile atarget; do
	grep -qx "$n" "$tmp/used" ||
		echo "layers: stale allow-list entry $n (nothing matches it any more, delete it): $akind $afile $atarget"
done < "$tmp/allow"
echo "layers: $nfiles files, $ninc includes, $nobj objects; $bad violations, $nallowed allowed by the list"
[ "$bad" -eq 0 ]
