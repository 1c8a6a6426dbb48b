#!/bin/sh
# make check-powercut: power cuts during catacal-robotd installs, in the check-vm guest.
#
#   tests/vm/powercut.sh BUILD_DIR [CUTS]
#
# The install directory is on a virtual disk (an ext4 image, virtio). Each boot checks what
# the last one left (tests/vm/powercut-guest.sh: catacal-robotd --status verifies the
# current set and its previous one, file by file against the manifest), then installs
# one calibration after the other; the host kills qemu (SIGKILL: nothing the guest had not
# written to the disk survives) at a random moment 0 .. POWERCUT_MAX_MS (default 3000) ms
# after the installs start. CUTS (default 20) cuts, then a last boot that only checks.
# Every boot must find a complete set, and that set must be the one the last finished
# install made or the one that was being installed when the power went (never an older
# one, never a mix). POWERCUT_SEED (default: the time) seeds the moments; it is printed.
#
# What this does not cover: the disk's own write cache (qemu's writes reach the host's
# page cache, which the kill does not lose) — a real disk that acknowledges a flush
# without having written is beyond any file system's ordering.
set -eu
top=$(cd "$(dirname "$0")/../.." && pwd)
build=$(cd "${1:?usage: powercut.sh BUILD_DIR [CUTS]}" && pwd)
cuts=${2:-20}
vm=$build/vm-powercut
seed=${POWERCUT_SEED:-$(date +%s)}
max_ms=${POWERCUT_MAX_MS:-3000}
die() { echo "check-powercut: FAIL: $*" >&2; exit 1; }
command -v mkfs.ext4 > /dev/null || die "mkfs.ext4 not found (e2fsprogs; make deps)"

start=$(date +%s)
VM_DIR=$vm VM_PREPARE_ONLY=1 "$top/tests/vm/run.sh" "$build" "$top/tests/vm/powercut-guest.sh"
kimg=$(ls /boot/vmlinuz-*-amd64 | sort -V | tail -n 1)
[ -z "${KVER:-}" ] || kimg=/boot/vmlinuz-$KVER
img=$vm/disk.ext4
rm -f "$img"
truncate -s 64M "$img"
mkfs.ext4 -q -F "$img"

accel="-accel tcg,thread=multi -cpu max"
[ "${VM_ACCEL:-tcg}" = kvm ] && accel="-accel kvm -cpu host"
# boot N [APPEND]: start the guest in the background; $qpid, results in $vm/boot-N.txt
boot() {
	rm -f "$vm/boot-$1.txt"
	: > "$vm/boot-$1.txt"
	# shellcheck disable=SC2086
	qemu-system-x86_64 $accel -smp 2 -m 1024 -display none -monitor none -no-reboot \
		-kernel "$kimg" -initrd "$vm/initramfs.cpio" \
		-drive file="$img",format=raw,if=virtio,cache=writeback \
		-serial "file:$vm/console-$1.log" -serial "file:$vm/boot-$1.txt" \
		-append "console=ttyS0 quiet panic=-1 ${2:-}" < /dev/null &
	qpid=$!
}
# wait_for N TEXT SECONDS: until boot N's results have TEXT (0), or qemu ended / timeout (1)
wait_for() {
	i=0
	while ! tr -d '\r' < "$vm/boot-$1.txt" | grep -q "$2"; do
		kill -0 "$qpid" 2> /dev/null || return 1
		[ $i -ge $(($3 * 10)) ] && return 1
		sleep 0.1
		i=$((i + 1))
	done
}
# the delay of cut N, ms
delay_ms() { awk -v s="$seed" -v n="$1" -v m="$max_ms" 'BEGIN { srand(s + 7919 * n); printf "%d", rand() * m }'; }

echo "check-powercut: $cuts cuts, seed $seed, at 0 .. $max_ms ms after the installs start"
last=none # the set the last finished install made
inflight= # the one being installed when the power went (one more)
total_installs=0
n=0
while [ $n -le "$cuts" ]; do
	if [ $n = "$cuts" ]; then boot $n powercut_last; else boot $n; fi
	if ! wait_for $n '^CHECK ' 180; then
		kill -9 "$qpid" 2> /dev/null || :
		tr -d '\r' < "$vm/boot-$n.txt"
		die "boot $n: no check within 180 s"
	fi
	check=$(tr -d '\r' < "$vm/boot-$n.txt" | sed -n 's/^CHECK //p' | head -n 1)
	case $check in
	BAD*)
		kill -9 "$qpid" 2> /dev/null || :
		tr -d '\r' < "$vm/boot-$n.txt"
		die "boot $n: $check"
		;;
	none) found=none ;;
	current*) found=$(echo "$check" | cut -d' ' -f2) ;;
	*) die "boot $n: unexpected '$check'" ;;
	esac
	if [ "$found" != "$last" ] && [ "$found" != "$inflight" ]; then
		kill -9 "$qpid" 2> /dev/null || :
		die "boot $n found $found; the last finished install made $last${inflight:+, $inflight was being installed}"
	fi
	what="found $check"
	[ "$found" = "$inflight" ] && [ "$found" != "$last" ] && what="$what (the install the cut interrupted had committed)"
	last=$found
	if [ $n = "$cuts" ]; then
		wait "$qpid" || :
		echo "check-powercut: last boot: $what"
		break
	fi
	if ! wait_for $n '^READY' 60; then
		kill -9 "$qpid" 2> /dev/null || :
		die "boot $n: the installs did not start"
	fi
	d=$(delay_ms $n)
	sleep "$(awk -v d="$d" 'BEGIN { printf "%.3f", d / 1000 }')"
	kill -9 "$qpid"
	wait "$qpid" 2> /dev/null || :
	res=$(tr -d '\r' < "$vm/boot-$n.txt")
	if echo "$res" | grep -q '^CHECK BAD'; then
		echo "$res"
		die "boot $n: an install failed"
	fi
	k=$(echo "$res" | grep -c '^INSTALLED ' || :)
	total_installs=$((total_installs + k))
	g=$(echo "$res" | sed -n 's/^INSTALLED //p' | tail -n 1)
	[ -n "$g" ] && last=$g
	# the next generation's number (gen-NNNNNN): what was in flight at the cut
	cur_num=$(echo "$last" | sed -n 's/^gen-0*\([0-9][0-9]*\)$/\1/p')
	inflight=$(printf 'gen-%06d' $((${cur_num:-0} + 1)))
	echo "check-powercut: boot $n: $what; $k installs, cut $d ms after they started"
	n=$((n + 1))
done
echo "check-powercut: $cuts power cuts during $total_installs installs; every boot found a complete set, the last finished or the interrupted one ($(($(date +%s) - start)) s)"
