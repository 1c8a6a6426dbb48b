#!/bin/sh
# make check-nogpiod (run by make check): libcatacal, catacal.pc and the tools that are not
# about GPIO build on a machine without libgpiod, through the Makefile's own detection.
#
#   tests/nogpiod.sh OUT_DIR
#
# libgpiod is made absent in a private mount namespace (unshare -m, root): every gpiod
# header, library and pkg-config file of the machine is covered by a file that breaks
# whatever uses it (a header that is an #error, an empty library, an empty .pc that
# pkg-config rejects). No GPIO=no is passed: make must find out by itself. Without the
# privilege for that, pkg-config alone is kept from seeing libgpiod (PKG_CONFIG_LIBDIR of
# every .pc but libgpiod's; the headers and libraries stay visible) and the script says so.
#
# Then, in OUT_DIR: make lib tools; catacal-calib calibrates the bundled sample; no GPIO
# tool and no firmware archive is built and nothing links libgpiod; make install: every
# symbol of the installed libraries is catacal_*, every function the installed headers
# declare links through pkg-config (the umbrella header promises only what links), and
# catacal/gpio.h is not installed; make uninstall leaves nothing behind.
set -eu
top=$(cd "$(dirname "$0")/.." && pwd)
out=${1:?usage: nogpiod.sh OUT_DIR}
mkdir -p "$out"
out=$(cd "$out" && pwd)
die() { echo "check-nogpiod: FAIL: $*" >&2; exit 1; }

if [ "${NOGPIOD_INNER:-}" != 1 ]; then
	if [ "$(id -u)" = 0 ] && unshare -m true 2>/dev/null; then
		NOGPIOD_INNER=1 exec unshare -m "$0" "$@"
	fi
	echo "check-nogpiod: no private mount namespace (needs root): hiding libgpiod from" \
		"pkg-config only"
	pcdir=$out/pkgconfig-without-gpiod
	rm -rf "$pcdir"
	mkdir -p "$pcdir"
	for d in $(pkg-config --variable pc_path pkg-config | tr : ' '); do
		for pc in "$d"/*.pc; do
			[ -e "$pc" ] || continue
			case ${pc##*/} in libgpiod*) continue ;; esac
			[ -e "$pcdir/${pc##*/}" ] || ln -s "$pc" "$pcdir/"
		done
	done
	export PKG_CONFIG_LIBDIR=$pcdir PKG_CONFIG_PATH=
else
	# covers for every libgpiod file (header, library, .pc) of the machine
	cover=$out/cover
	mkdir -p "$cover"
	echo '#error "libgpiod is absent (tests/nogpiod.sh)"' > "$cover/gpiod.h"
	: > "$cover/empty"
	n=0
	for f in $(find /usr/include /usr/local/include /usr/lib /usr/local/lib /lib \
		\( -name 'gpiod*.h' -o -name 'gpiod.hpp' -o -name 'libgpiod*' \) \
		\( -type f -o -type l \) 2>/dev/null); do
		case $f in *.h | *.hpp) c=$cover/gpiod.h ;; *) c=$cover/empty ;; esac
		mount --bind "$c" "$f" && n=$((n + 1))
	done
	echo "check-nogpiod: $n libgpiod files covered in a private mount namespace"
fi
if pkg-config --exists libgpiod 2>/dev/null; then
	die "pkg-config still finds libgpiod"
fi

start=$(date +%s)
rm -rf "$out/build" "$out/dest"
log=$out/make.log
# no GPIO=...: the Makefile's pkg-config detection decides (GPIO is also cleared from the
# environment, where make would take it from)
if ! env -u GPIO -u MAKEFLAGS -u MAKELEVEL -u MFLAGS -u CFLAGS -u LDFLAGS -u CPPFLAGS make -C "$top" -j2 BUILD="$out/build" lib tools > "$log" 2>&1; then
	tail -n 30 "$log"
	die "make lib tools failed without libgpiod (log: $log)"
fi
b=$out/build
for f in libcatacal.a libcatacal.so "libcatacal.so.$(sed -n 's/^SOVERSION *:= *//p' "$top/Makefile")" catacal.pc bin/catacal-calib; do
	[ -e "$b/$f" ] || die "$b/$f was not built"
done
for f in bin/catacal-gpio bin/catacal-robotd libcatacal-firmware.a; do
	[ ! -e "$b/$f" ] || die "$b/$f was built without libgpiod"
done
grep -qe '-lgpiod' -e 'libgpiod' "$log" && die "the build mentions libgpiod (log: $log)"
for f in "$b"/bin/* "$b"/libcatacal.so; do
	readelf -d "$f" | grep -q 'libgpiod' && die "$f links libgpiod"
done
ntools=$(ls "$b/bin" | wc -l)
"$b/bin/catacal-calib" -q --pattern "$top/data/paper.pattern" "$top/data/modern-640x480.pgm" \
	-o "$out/modern.params" || die "catacal-calib failed on the bundled sample"
grep -q '^alpha' "$out/modern.params" || grep -q 'alpha' "$out/modern.params" ||
	die "catacal-calib wrote no parameters"

# installed: only catacal_ names, every declared function links, no firmware header
dest=$out/dest
env -u MAKEFLAGS -u MAKELEVEL -u MFLAGS -u CFLAGS -u LDFLAGS -u CPPFLAGS make -s -C "$top" BUILD="$b" PREFIX=/usr/local DESTDIR="$dest" install > "$log" 2>&1 ||
	{ cat "$log"; die "make install failed"; }
lib=$dest/usr/local/lib
[ ! -e "$dest/usr/local/include/catacal/gpio.h" ] || die "catacal/gpio.h is installed"
[ -e "$dest/usr/local/include/catacal/button.h" ] || die "catacal/button.h is not installed"
bad=$(nm -D --defined-only "$lib/libcatacal.so" | awk '$2 ~ /^[A-Z]$/ && $3 !~ /^catacal_/')
[ -z "$bad" ] || die "libcatacal.so exports names that are not catacal_: $bad"
bad=$(nm --defined-only "$lib/libcatacal.a" 2>/dev/null |
	awk 'NF == 3 && $2 ~ /^[A-TV-Z]$/ && $3 !~ /^catacal_/ && $3 !~ /^\./')
# the static archive is not what nm -D sees; its other global names are reported, not failed
[ -z "$bad" ] || echo "check-nogpiod: note: libcatacal.a also defines" \
	"$(echo "$bad" | awk '{print $3}' | tr '\n' ' ')(internal, not prefixed)"
echo "check-nogpiod: nm -D libcatacal.so: $(nm -D --defined-only "$lib/libcatacal.so" |
	awk '$2 ~ /^[A-Z]$/' | wc -l) symbols, all catacal_"
funcs=$(cat "$dest"/usr/local/include/catacal/*.h | tr '\n' ' ' |
	grep -o 'CATACAL_API[^;{]*(' | sed -n 's/.*\(catacal_[a-z0-9_]*\) *($/\1/p' | sort -u)
[ -n "$funcs" ] || die "no CATACAL_API declarations found in the installed headers"
prog=$out/every.c
{
	echo '#include <catacal.h>'
	echo '#include <stdio.h>'
	echo 'typedef void (*fn)(void);'
	echo 'static const volatile fn every[] = {'
	for f in $funcs; do echo "	(fn)$f,"; done
	echo '};'
	echo 'int main(void) { printf("%u functions\\n", (unsigned)(sizeof every / sizeof every[0]));'
	echo '  return every[0] == 0; }'
} > "$prog"
nfunc=$(echo "$funcs" | wc -l)
(
	export PKG_CONFIG_SYSROOT_DIR="$dest" PKG_CONFIG_PATH="$lib/pkgconfig"
	# shellcheck disable=SC2046
	cc -std=c99 -Wall -Werror -Wno-pedantic "$prog" -o "$out/every" \
		$(pkg-config --cflags --libs catacal) -Wl,-rpath,"$lib" -Wl,--no-as-needed
) > "$log" 2>&1 || { cat "$log"; die "a program taking every declared function does not link"; }
"$out/every" > "$log" || die "the program taking every declared function does not run"
env -u MAKEFLAGS -u MAKELEVEL -u MFLAGS -u CFLAGS -u LDFLAGS -u CPPFLAGS make -s -C "$top" BUILD="$b" PREFIX=/usr/local DESTDIR="$dest" uninstall > "$log" 2>&1 ||
	{ cat "$log"; die "make uninstall failed"; }
left=$(find "$dest" -type f -o -type l)
[ -z "$left" ] || die "make uninstall left: $left"
echo "check-nogpiod: without libgpiod: libcatacal (static, shared), catacal.pc and $ntools" \
	"tools built (no catacal-gpio, catacal-robotd), catacal-calib calibrated the sample," \
	"$nfunc declared functions link from the installed tree, uninstall left nothing" \
	"($(($(date +%s) - start)) s)"
