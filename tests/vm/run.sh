#!/bin/sh
# make check-vm: run the grabber's tests against the kernel's own vivid driver, in a VM.
#
#   tests/vm/run.sh BUILD_DIR [CASES]
#
# Builds a small initramfs (busybox-static, the catacal tools and test helpers with their
# shared libraries, v4l2-ctl, the vivid module and its dependencies from the installed
# Debian kernel, gpio-sim and irq_sim built for that kernel by tests/vm/gpio-modules.sh
# and cached in BUILD_DIR/vm-gpio-modules, the GPIO tools and the Check runner of both
# libgpiod builds: BUILD_DIR/ (libgpiod 1.x) and BUILD_DIR/gpiod2/ (2.x) as /bin and
# /gpiod2/bin), boots that kernel in qemu-system-x86_64 and runs CASES (default
# tests/vm/cases.sh) inside. The guest writes one "PASS name", "FAIL name: why" or
# "PENDING name: why" line per case, and "exit N", to a second serial port; the kernel
# console goes to BUILD_DIR/vm/console.log. Exit status: 0 when the guest ran every case
# and none failed, 1 otherwise (including a VM that did not finish within VM_TIMEOUT).
#
# Environment: KVER (kernel version; default the newest /boot/vmlinuz-*-amd64),
# VM_TIMEOUT (seconds, default 300), VM_ACCEL (auto, kvm or tcg; default auto), VM_ONLY
# (names of the cases to run, default all), VM_DIR (default BUILD_DIR/vm), VM_PREPARE_ONLY=1
# (build VM_DIR/initramfs.cpio and stop: tests/vm/powercut.sh boots it itself).
#
# Acceleration: on this project's build machines /dev/kvm is either missing or a nested
# software backend on which `-cpu host` aborts (MSR 0x10a) and other CPU models crawl.
# auto tries KVM (-cpu host) only when /dev/kvm is usable and falls back to TCG
# (multi-threaded, -cpu max) when the guest did not run to its end on it.
set -eu

top=$(cd "$(dirname "$0")/../.." && pwd)
build=$(cd "${1:?usage: run.sh BUILD_DIR [CASES]}" && pwd)
cases=${2:-$top/tests/vm/cases.sh}
vm=${VM_DIR:-$build/vm}
root=$vm/root
timeout_s=${VM_TIMEOUT:-300}

die() { echo "check-vm: $*" >&2; exit 1; }

# ---- the kernel ------------------------------------------------------------------------
if [ -z "${KVER:-}" ]; then
	kimg=$(ls /boot/vmlinuz-*-amd64 2>/dev/null | sort -V | tail -n 1)
	[ -n "$kimg" ] || die "no /boot/vmlinuz-*-amd64: install linux-image-amd64 (make deps)"
	KVER=${kimg#/boot/vmlinuz-}
fi
kimg=/boot/vmlinuz-$KVER
kmod=/lib/modules/$KVER
[ -r "$kimg" ] || die "$kimg is missing or unreadable"
[ -d "$kmod" ] || die "$kmod is missing (the modules of kernel $KVER)"
for t in qemu-system-x86_64 busybox cpio depmod modprobe v4l2-ctl ldd; do
	command -v $t >/dev/null || die "$t not found (make deps installs it)"
done

# ---- the root file system --------------------------------------------------------------
rm -rf "$root"
mkdir -p "$root/bin" "$root/dev" "$root/proc" "$root/sys" "$root/tmp" "$root/lib64" \
	"$root/catacal"

# busybox and its applets; never an applet named busybox (a link onto itself makes the
# kernel fail to exec /init with error -40, ELOOP)
cp "$(command -v busybox)" "$root/bin/busybox"
for a in $(busybox --list); do
	[ "$a" = busybox ] || ln -sf busybox "$root/bin/$a"
done

# programs and the shared libraries they need (ldd's resolved paths, and the loader)
copy_lib() {
	[ -e "$root$1" ] && return 0
	mkdir -p "$root$(dirname "$1")"
	cp -L "$1" "$root$1"
}
# add_prog PROGRAM [NAME [DIR]]: as /DIR/NAME (default /bin/its name)
add_prog() {
	cp "$1" "$root/${3:-bin}/${2:-$(basename "$1")}"
	for lib in $(ldd "$1" | sed -n 's/.*=> \(\/[^ ]*\).*/\1/p; s/^[[:space:]]*\(\/[^ ]*\) (.*/\1/p'); do
		copy_lib "$lib"
	done
}
add_prog "$(command -v v4l2-ctl)"
for p in "$build"/bin/catacal-* "$build"/vm/bin/*; do
	[ -x "$p" ] && add_prog "$p"
done
# the Check runner (its gpio suite runs on the gpio-sim chip) and the libgpiod 2.x build
[ -x "$build/tests/check_catacal" ] && add_prog "$build/tests/check_catacal" catacal-check
if [ -d "$build/gpiod2/bin" ]; then
	mkdir -p "$root/gpiod2/bin"
	for p in "$build"/gpiod2/bin/catacal-*; do
		[ -x "$p" ] && add_prog "$p" "" gpiod2/bin
	done
	[ -x "$build/gpiod2/check_catacal" ] &&
		add_prog "$build/gpiod2/check_catacal" catacal-check gpiod2/bin
fi

# vivid and the modules it needs, with a modules.dep for busybox's modprobe
for m in $(modprobe -S "$KVER" --show-depends vivid | sed -n 's/^insmod \([^ ]*\).*/\1/p'); do
	mkdir -p "$root$(dirname "$m")"
	cp "$m" "$root$m"
done
# gpio-sim (a GPIO chip made through configfs) and irq_sim, built for this kernel; configfs;
# a virtio disk with ext4 (make check-powercut)
"$top/tests/vm/gpio-modules.sh" "$KVER" "$build/vm-gpio-modules"
for dep in configfs virtio_pci virtio_blk ext4; do
	for m in $(modprobe -S "$KVER" --show-depends $dep | sed -n 's/^insmod \([^ ]*\).*/\1/p'); do
		mkdir -p "$root$(dirname "$m")"
		cp "$m" "$root$m"
	done
done
mkdir -p "$root$kmod/extra"
cp "$build/vm-gpio-modules/gpio-sim.ko" "$build/vm-gpio-modules/irq_sim.ko" "$root$kmod/extra/"
for f in modules.order modules.builtin modules.builtin.modinfo; do
	[ -e "$kmod/$f" ] && cp "$kmod/$f" "$root$kmod/"
done
depmod -b "$root" "$KVER"

# the cases' inputs, made on the host (faster than in the guest): a frame of random bytes,
# and renders of data/README.md's scene (b) with their truth, noise-free and with four
# seeds of sigma-2 noise
data=$root/catacal
"$build/vm/bin/catacal-vm-check" noise 640 480 7 "$data/noise.pgm"
cp "$top/data/paper.pattern" "$data/"
scene="--pattern $top/data/paper.pattern --size 640x480 --centre 319.68,235.86 --k 3.92
	--alpha 391.44 --delta 0.6,-0.4,-3.7 --psi 0.3 --blur 0.7"
# shellcheck disable=SC2086
"$build/bin/catacal-render" $scene -o "$data/clean.pgm" --truth "$data/scene.truth"
for s in 1 2 3 4; do
	# shellcheck disable=SC2086
	"$build/bin/catacal-render" $scene --noise 2 --seed "1$s" -o "$data/scene-$s.pgm"
done

cp "$top/tests/vm/init" "$root/init"
cp "$cases" "$root/catacal/cases.sh"
# VM_ONLY="case names": run only those (for working on a few cases)
echo "${VM_ONLY:-}" | tr ' ' '\n' | sed '/^$/d' > "$root/catacal/only"
chmod 755 "$root/init" "$root/catacal/cases.sh"

(cd "$root" && find . | cpio -o -H newc --quiet) > "$vm/initramfs.cpio"
if [ "${VM_PREPARE_ONLY:-}" = 1 ]; then
	echo "check-vm: $vm/initramfs.cpio ($(du -k "$vm/initramfs.cpio" | cut -f1) kB), kernel $kimg"
	exit 0
fi

# ---- boot ------------------------------------------------------------------------------
# boot ACCEL...: run the VM once; sets status (qemu's exit status, 124 on timeout) and wall
boot() {
	rm -f "$vm/results.txt" "$vm/console.log"
	echo "check-vm: booting $kimg ($(du -k "$vm/initramfs.cpio" | cut -f1) kB initramfs, $*)"
	start=$(date +%s.%N)
	status=0
	timeout "$timeout_s" qemu-system-x86_64 "$@" -smp 2 -m 1024 -display none -monitor none \
		-no-reboot -kernel "$kimg" -initrd "$vm/initramfs.cpio" \
		-serial "file:$vm/console.log" -serial "file:$vm/results.txt" \
		-append "console=ttyS0 quiet panic=-1" </dev/null || status=$?
	end=$(date +%s.%N)
	wall=$(awk -v a="$start" -v b="$end" 'BEGIN { print b - a }')
}
tcg="-accel tcg,thread=multi -cpu max"
case ${VM_ACCEL:-auto} in
tcg)
	# shellcheck disable=SC2086
	boot $tcg ;;
kvm)
	boot -accel kvm -cpu host ;;
*)
	# KVM when /dev/kvm is usable and a guest really runs on it (a nested software KVM
	# may abort on -cpu host); TCG otherwise
	if [ -r /dev/kvm ] && [ -w /dev/kvm ]; then
		boot -accel kvm -cpu host
		if ! grep -q '^exit ' "$vm/results.txt" 2>/dev/null; then
			echo "check-vm: KVM did not run the guest (qemu status $status); using TCG"
			# shellcheck disable=SC2086
			boot $tcg
		fi
	else
		# shellcheck disable=SC2086
		boot $tcg
	fi ;;
esac

: > "$vm/results.clean"
[ -e "$vm/results.txt" ] && tr -d '\r' < "$vm/results.txt" > "$vm/results.clean"
cat "$vm/results.clean"
[ "$status" = 124 ] && echo "check-vm: the VM did not finish within $timeout_s s"
[ "$status" != 0 ] && [ "$status" != 124 ] && echo "check-vm: qemu failed (exit status $status)"
guest=$(sed -n 's/^exit \([0-9]*\)$/\1/p' "$vm/results.clean" | tail -n 1)
npass=$(grep -c '^PASS ' "$vm/results.clean" || :)
nfail=$(grep -c '^FAIL ' "$vm/results.clean" || :)
npend=$(grep -c '^PENDING ' "$vm/results.clean" || :)
printf "check-vm: %d passed, %d failed, %d pending; VM wall time %.1f s\n" \
	"$npass" "$nfail" "$npend" "$wall"
if [ -z "$guest" ]; then
	echo "check-vm: the guest did not report an exit status; last console lines:"
	[ -e "$vm/console.log" ] && tail -n 30 "$vm/console.log" | tr -d '\r'
	exit 1
fi
[ "$guest" = 0 ] && [ "$nfail" = 0 ] && [ "$npass" -gt 0 ]
