#!/bin/sh
# Build gpio-sim.ko (and irq_sim.ko, which it needs) out of tree for the kernel the
# check-vm guest boots: Debian's kernels leave CONFIG_GPIO_SIM and CONFIG_IRQ_SIM unset.
#
#   tests/vm/gpio-modules.sh KVER OUT_DIR
#
# Needs linux-source-6.1 and linux-headers-KVER of the same Debian version as
# linux-image-KVER (make deps installs them). The modules are cached in OUT_DIR, keyed by
# that version: a second run with the same kernel and source does nothing (~45 s else,
# most of it decompressing the source tarball).
#
# irq_sim is a built-in-only option upstream; kernel/irq/irq_sim.c builds as a module
# with two changes: 6.1 does not export irq_to_desc(), so its work handler calls
# generic_handle_domain_irq() (as upstream does since 6.2), and it gets a MODULE_LICENSE.
# drivers/gpio/gpio-sim.c builds unchanged, with gpiolib.h (an internal header) of the
# same release.
set -eu
kver=${1:?usage: gpio-modules.sh KVER OUT_DIR}
out=${2:?usage: gpio-modules.sh KVER OUT_DIR}
mkdir -p "$out" && out=$(cd "$out" && pwd)
kdir=/lib/modules/$kver/build
die() { echo "gpio-modules: $*" >&2; exit 1; }

img_v=$(dpkg-query -W -f='${Version}' "linux-image-$kver" 2>/dev/null) ||
	die "linux-image-$kver is not installed"
series=$(echo "$kver" | sed -E 's/^([0-9]+\.[0-9]+).*/\1/')
src_pkg=linux-source-$series
src_v=$(dpkg-query -W -f='${Version}' "$src_pkg" 2>/dev/null) ||
	die "$src_pkg is not installed (apt-get install $src_pkg linux-headers-$kver)"
[ "$src_v" = "$img_v" ] ||
	die "$src_pkg $src_v differs from linux-image-$kver $img_v: install the same version"
[ -d "$kdir" ] || die "$kdir is missing (apt-get install linux-headers-$kver)"
tarball=/usr/src/$src_pkg.tar.xz
[ -r "$tarball" ] || die "$tarball is missing"

key="$kver $img_v"
if [ -f "$out/gpio-sim.ko" ] && [ -f "$out/irq_sim.ko" ] && [ "$(cat "$out/key" 2>/dev/null)" = "$key" ]; then
	echo "gpio-modules: cached in $out ($key)"
	exit 0
fi
rm -rf "$out"
mkdir -p "$out"
tar -xJf "$tarball" -C "$out" --strip-components=3 \
	"$src_pkg/drivers/gpio/gpio-sim.c" "$src_pkg/drivers/gpio/gpiolib.h" \
	"$src_pkg/kernel/irq/irq_sim.c"
sed -i -e 's/^\t\tirqnum = irq_find_mapping(work_ctx->domain, offset);$//' \
	-e 's/^\t\thandle_simple_irq(irq_to_desc(irqnum));$/\t\tgeneric_handle_domain_irq(work_ctx->domain, offset);/' \
	-e 's/^\tint irqnum;$//' "$out/irq_sim.c"
grep -q generic_handle_domain_irq "$out/irq_sim.c" || die "irq_sim.c: the patch did not apply"
printf '\nMODULE_LICENSE("GPL");\nMODULE_DESCRIPTION("kernel/irq/irq_sim.c built as a module");\n' \
	>> "$out/irq_sim.c"
echo 'obj-m := irq_sim.o gpio-sim.o' > "$out/Kbuild"
make -s -C "$kdir" M="$out" -j"$(nproc)" modules 2>&1 | grep -v 'Skipping BTF generation' || :
for m in irq_sim gpio-sim; do
	[ -f "$out/$m.ko" ] || die "the build of $m.ko failed"
	strip --strip-debug "$out/$m.ko"
done
echo "$key" > "$out/key"
echo "gpio-modules: built $(cd "$out" && echo *.ko) for $key"
