#!/bin/sh
# libgpiod 2.x for make check-gpiod2 and check-vm: Debian 13's (trixie) libgpiod-dev and
# libgpiod3, downloaded with apt-get from a private sources list (the machine's own apt
# configuration and package state are not touched) and extracted into DIR.
#
#   tests/gpiod2-fetch.sh DIR
#
# Leaves DIR/root (the packages' files) and DIR/pkgconfig/libgpiod.pc (prefix rewritten
# to DIR/root/usr). Does nothing when DIR already holds them (delete DIR to refresh). The
# library needs glibc 2.33, so it runs on Debian 12 (2.36) without a trixie chroot.
# Environment: GPIOD2_MIRROR (default: the Debian archive of the machine's own apt sources),
# GPIOD2_SUITE (trixie).
set -eu
dir=${1:?usage: gpiod2-fetch.sh DIR}
suite=${GPIOD2_SUITE:-trixie}
die() { echo "gpiod2-fetch: $*" >&2; exit 1; }
# the URIs of the machine's apt sources (deb822 *.sources, then one-line *.list)
machine_uris() {
	for f in /etc/apt/sources.list.d/*.sources; do
		[ -r "$f" ] && sed -n 's/^URIs:[[:space:]]*\([^[:space:]]*\).*/\1/p' "$f"
	done
	for f in /etc/apt/sources.list /etc/apt/sources.list.d/*.list; do
		[ -r "$f" ] && sed -n 's/^deb[[:space:]][[:space:]]*\(\[[^]]*\][[:space:]]*\)\{0,1\}\([^[:space:]]*\).*/\2/p' "$f"
	done
}
mirror=${GPIOD2_MIRROR:-$(machine_uris | grep -v -e '-security' -e '-updates' | head -n 1)}
[ -n "$mirror" ] || die "no Debian archive in the machine's apt sources: set GPIOD2_MIRROR"

if [ -f "$dir/pkgconfig/libgpiod.pc" ] && [ -d "$dir/root/usr/include" ]; then
	echo "gpiod2-fetch: libgpiod $(sed -n 's/^Version: //p' "$dir/pkgconfig/libgpiod.pc") in $dir"
	exit 0
fi
mkdir -p "$dir"
dir=$(cd "$dir" && pwd)
apt=$dir/apt
rm -rf "$apt" "$dir/root" "$dir/pkgconfig"
mkdir -p "$apt/lists/partial" "$apt/archives/partial" "$dir/root" "$dir/pkgconfig"
keyring=/usr/share/keyrings/debian-archive-keyring.gpg
[ -r "$keyring" ] || die "$keyring is missing (apt-get install debian-archive-keyring)"
echo "deb [signed-by=$keyring] $mirror $suite main" > "$apt/sources.list"
arch=$(dpkg --print-architecture)
set -- -o Dir::Etc::sourcelist="$apt/sources.list" -o Dir::Etc::sourceparts=- \
	-o Dir::State::lists="$apt/lists" -o Dir::State::status=/dev/null \
	-o Dir::Cache="$apt" -o Dir::Cache::archives="$apt/archives" \
	-o APT::Architecture="$arch" -o APT::Sandbox::User=root -o Debug::NoLocking=1
apt-get -qq "$@" update || die "apt-get update from $mirror $suite failed"
(cd "$apt/archives" && apt-get -qq "$@" download libgpiod-dev libgpiod3) ||
	die "apt-get download libgpiod-dev libgpiod3 ($suite) failed"
for deb in "$apt"/archives/libgpiod*.deb; do
	dpkg-deb -x "$deb" "$dir/root"
done
pc=$(find "$dir/root" -name libgpiod.pc | head -n 1)
[ -n "$pc" ] || die "no libgpiod.pc in the packages"
sed "s|^prefix=.*|prefix=$dir/root/usr|" "$pc" > "$dir/pkgconfig/libgpiod.pc"
rm -rf "$apt/lists" # 10 MB of package lists, not needed again
v=$(sed -n 's/^Version: //p' "$dir/pkgconfig/libgpiod.pc")
case $v in 2.*) ;; *) die "$suite's libgpiod is $v, not 2.x" ;; esac
echo "gpiod2-fetch: libgpiod $v ($(cd "$apt/archives" && echo libgpiod*.deb)) in $dir"
