#!/bin/sh
# The guest side of make check-powercut (tests/vm/powercut.sh), run by /init as its cases
# file. The install directory is on a virtio disk with ext4 (/dev/vda), which keeps what
# the previous boots wrote, up to the moment qemu was killed. Reports, one line each, on
# the results port:
#   CHECK none | CHECK current GEN previous PREV|none | CHECK BAD what
#       what the last power cut left: catacal-robotd --status verifies every file of the
#       current set against its manifest (sizes and hashes), and its previous set's
#   READY          installs start now (the host kills qemu at a random moment from here)
#   INSTALLED GEN  an install finished (catacal-robotd --once exited 0)
# With "powercut_last" on the kernel command line it checks and powers off.
export PATH=/bin
fail() { echo "CHECK BAD $*"; exit 1; }

modprobe virtio_pci && modprobe virtio_blk && modprobe ext4 || fail "modprobe failed"
i=0
while [ ! -b /dev/vda ] && [ $i -lt 50 ]; do sleep 0.1; i=$((i + 1)); done
mkdir -p /mnt
mount -t ext4 /dev/vda /mnt || fail "mount /dev/vda failed"
dir=/mnt/robotd
printf '%s\n' "catacal_robotd = 1" "device = file:/catacal/clean.pgm" \
	"pattern = /catacal/paper.pattern" "install_dir = $dir" "crossval = 15,0" \
	"jackknife = no" "view.pano = pano" "view.pano.height = 180" \
	"view.pano.elev-min = -58" "view.pano.elev-max = 16" > /tmp/pc.conf

if [ ! -e "$dir/current" ]; then
	echo "CHECK none"
else
	catacal-robotd -c /tmp/pc.conf --status > /tmp/status.out 2>&1
	rc=$?
	sed 's/^/    | /' /tmp/status.out
	cur=$(sed -n 's|^current: .*/\(gen-[0-9]*\), installed .*, verified$|\1|p' /tmp/status.out)
	prev=$(sed -n 's|^previous: \(gen-[0-9]*\), installed .*, verified$|\1|p' /tmp/status.out)
	grep -q '^previous: none$' /tmp/status.out && prev=none
	[ $rc = 0 ] && [ -n "$cur" ] || fail "the current set does not verify: $(head -n 1 /tmp/status.out)"
	[ -n "$prev" ] || fail "$cur's previous set does not verify: $(grep '^previous' /tmp/status.out)"
	echo "CHECK current $cur previous $prev"
fi
grep -q powercut_last /proc/cmdline && { umount /mnt; exit 0; }

echo READY
n=0
while [ $n -lt 1000 ]; do
	catacal-robotd -c /tmp/pc.conf --once --no-gpio 2> /tmp/once.log ||
		{ sed 's/^/    | /' /tmp/once.log; fail "an install failed"; }
	g=$(sed -n 's|.*installed .*/\(gen-[0-9]*\) (.*|\1|p' /tmp/once.log | tail -n 1)
	echo "INSTALLED $g"
	n=$((n + 1))
done
