#!/bin/sh
# The check-vm cases, run by /init inside the guest (busybox sh) from /catacal, where
# tests/vm/run.sh put the inputs. One line per case: "PASS name (t s)", "FAIL name: why"
# followed by the case's log, or "PENDING name: why" for a case whose tools are not built
# yet. Exit status: the number of failed cases.
#
# The devices (vivid, two instances):
#   /dev/video0  HDMI capture of vivid.0, looped from its HDMI output /dev/video1
#                (no crop, compose or scaler, so a looped frame is copied byte for byte)
#   /dev/video2  a webcam-like capture (vivid.1) with discrete frame sizes
export PATH=/bin
failed=0
dev_loop=/dev/video0
dev_out=/dev/video1
dev_cam=/dev/video2
small="-s 320x180 --skip 0" # for the webcam node where the picture does not matter
out_pid=

now() { read -r t _ < /proc/uptime; echo "$t"; }
since() { awk -v a="$1" -v b="$(now)" 'BEGIN { printf "%.2f", b - a }'; }

# run_case NAME FUNCTION: run FUNCTION with its output in /tmp/NAME.log; it returns 0 for
# success, 1 for failure (the reason in $why) or 2 for pending (the reason in $why).
run_case() {
	why=
	t0=$(now)
	"$2" > "/tmp/$1.log" 2>&1
	rc=$?
	stop_output
	case $rc in
	0) echo "PASS $1 ($(since "$t0") s)${why:+: $why}" ;;
	2) echo "PENDING $1: $why" ;;
	*)
		echo "FAIL $1: ${why:-exit status $rc}"
		sed 's/^/    | /' "/tmp/$1.log"
		failed=$((failed + 1))
		;;
	esac
}

# expect_fail MESSAGE CMD...: CMD must exit with status 1 (not 124: the timeout), well
# within 20 s, and print MESSAGE (a fixed string) on stderr
expect_fail() {
	msg=$1
	shift
	t1=$(now)
	timeout 20 "$@" > /tmp/expect.out 2>&1
	rc=$?
	cat /tmp/expect.out
	echo "exit status $rc after $(since "$t1") s"
	if [ "$rc" = 124 ] || [ "$rc" = 143 ]; then
		why="hung: killed after 20 s"
		return 1
	fi
	if [ "$rc" != 1 ]; then
		why="exit status $rc, expected 1"
		return 1
	fi
	if ! grep -qF -- "$msg" /tmp/expect.out; then
		why="the message lacks '$msg'"
		return 1
	fi
	return 0
}

# start_output FORMAT IMAGE...: loop the images out of the HDMI output; waits until the
# driver has taken the first buffer back (frames really flow), at most 10 s
start_output() {
	fmt=$1
	shift
	rm -f /tmp/out.ready
	catacal-vm-output -d "$dev_out" -f "$fmt" -t 60 -r /tmp/out.ready "$@" &
	out_pid=$!
	i=0
	while [ ! -e /tmp/out.ready ] && [ $i -lt 100 ]; do
		kill -0 "$out_pid" 2>/dev/null || break
		sleep 0.1
		i=$((i + 1))
	done
	[ -e /tmp/out.ready ] || { why="the output did not start streaming"; return 1; }
}

stop_output() {
	if [ -n "$out_pid" ]; then
		kill "$out_pid" 2>/dev/null
		wait "$out_pid" 2>/dev/null
		out_pid=
	fi
}

# wait_file FILE: until FILE exists, at most 10 s
wait_file() {
	i=0
	while [ ! -e "$1" ] && [ $i -lt 100 ]; do
		sleep 0.1
		i=$((i + 1))
	done
	[ -e "$1" ]
}

# ---- setup -------------------------------------------------------------------------------

c_vivid() {
	modprobe vivid n_devs=2 node_types=0x101,0x1 num_inputs=1,1 input_types=0x3,0x0 \
		num_outputs=1,0 output_types=0x1,0x0 ccs_cap_mode=0,-1 ccs_out_mode=0,-1 \
		vid_cap_nr=0,2 vid_out_nr=1,-1 || { why="modprobe vivid failed"; return 1; }
	for d in $dev_loop $dev_out $dev_cam; do
		[ -c $d ] || { why="$d is missing"; return 1; }
	done
	# 640x480 on both HDMI sides (the default DV timings are 1280x720); no on-screen text,
	# so that the test pattern is the same in every frame
	v4l2-ctl -d $dev_loop --set-dv-bt-timings index=0 &&
		v4l2-ctl -d $dev_out --set-dv-bt-timings index=0 &&
		v4l2-ctl -d $dev_loop -c osd_text_mode=2 &&
		v4l2-ctl -d $dev_cam -c osd_text_mode=2 || { why="v4l2-ctl setup failed"; return 1; }
	lsmod
}

# ---- capture -----------------------------------------------------------------------------

c_list() {
	catacal-grab -d 0 --list > /tmp/list.txt || { why="--list failed"; return 1; }
	cat /tmp/list.txt
	for s in "GREY" "YUYV" "loop_video" "percentage_of_dropped_buffers" "640x480"; do
		grep -q "$s" /tmp/list.txt || { why="--list does not show $s"; return 1; }
	done
	catacal-grab -d $dev_cam --list | grep -q "640x480" || { why="no sizes for $dev_cam"; return 1; }
}

# controls by v4l2-ctl key, by alias, booleans by word, menus by item name; a value set
# on an inactive control is reported
c_controls() {
	catacal-grab -d $dev_cam $small --control gain=40 -o /tmp/x.pgm > /tmp/ctl.out 2>&1 ||
		{ cat /tmp/ctl.out; why="setting gain failed"; return 1; }
	cat /tmp/ctl.out
	grep -q "warning: gain is inactive" /tmp/ctl.out || { why="no warning for the inactive gain"; return 1; }
	catacal-grab -d $dev_cam $small --control autogain=off --control gain=50 \
		--control test_pattern=gray --control "Horizontal Movement=move left slow" \
		-o /tmp/x.pgm || { why="setting the controls failed"; return 1; }
	catacal-grab -d $dev_cam --list > /tmp/ctl.list
	grep -E "^  (gain|gain_automatic|test_pattern|horizontal_movement) " /tmp/ctl.list
	grep -qE "^  gain_automatic +bool +default 1, value 0" /tmp/ctl.list &&
		grep -qE "^  gain +int .* value 50" /tmp/ctl.list &&
		grep -qE "^  test_pattern +menu +default 0, value 20" /tmp/ctl.list &&
		grep -qE "^  horizontal_movement +menu +default 3, value 2" /tmp/ctl.list ||
		{ why="the values read back differ"; return 1; }
	v4l2-ctl -d $dev_cam -c gain_automatic=1,test_pattern=0,horizontal_movement=3
}

# grab_vs_v4l2ctl DEV FORMAT FOURCC: catacal-grab's frame equals v4l2-ctl's, byte for byte
grab_vs_v4l2ctl() {
	catacal-grab -d "$1" -s 640x480 -f "$2" -o "/tmp/$2.pgm" || { why="catacal-grab failed"; return 1; }
	v4l2-ctl -d "$1" --set-fmt-video=width=640,height=480,pixelformat="$3" --stream-mmap \
		--stream-skip=5 --stream-count=1 --stream-to="/tmp/$2.raw" ||
		{ why="v4l2-ctl failed"; return 1; }
	catacal-vm-check same-raw "/tmp/$2.raw" "$2" 640 480 "/tmp/$2.pgm" ||
		{ why="differs from v4l2-ctl's frame"; return 1; }
}

c_grey() { grab_vs_v4l2ctl $dev_loop grey GREY; }
c_yuyv() { grab_vs_v4l2ctl $dev_loop yuyv YUYV; }
c_rgb() { grab_vs_v4l2ctl $dev_cam rgb RGB3; }

# ---- loopback: what goes out of the HDMI output comes back through the capture -----------

loop_on() { v4l2-ctl -d $dev_loop -c loop_video=1; }

# loopback FORMAT IMAGE: grab IMAGE back three times, each byte-identical
loopback() {
	loop_on && start_output "$1" "$2" || return 1
	for i in 1 2 3; do
		catacal-grab -d $dev_loop -s 640x480 -f "$1" --skip 3 -o /tmp/loop.pgm ||
			{ why="catacal-grab failed"; return 1; }
		catacal-vm-check same /tmp/loop.pgm "$2" || { why="grab $i differs from $2"; return 1; }
	done
}

c_loop_render() { loopback grey scene-1.pgm; }
c_loop_noise() { loopback grey noise.pgm; }
c_loop_yuyv() { loopback yuyv scene-1.pgm; }

# the mean of 4 identical frames is the frame: the accumulator and rounding, end to end
c_loop_average() {
	loop_on && start_output grey noise.pgm || return 1
	catacal-grab -d $dev_loop -s 640x480 -f grey --skip 3 --average 4 -o /tmp/avg.pgm ||
		{ why="catacal-grab failed"; return 1; }
	catacal-vm-check same /tmp/avg.pgm noise.pgm || { why="the average differs"; return 1; }
}

# averaging on real frames: the 4 noisy renders (sigma 2, four seeds) cycle on the output;
# the mean of 4 grabbed frames must be, byte for byte, the rounded mean of 4 of them (which
# ones depends on how the capture and output threads of vivid interleave: under TCG a
# frame is sometimes taken twice). The RMS against the noise-free render shows the gain.
c_average_noise() {
	loop_on && start_output grey scene-1.pgm scene-2.pgm scene-3.pgm scene-4.pgm || return 1
	catacal-grab -d $dev_loop -s 640x480 -f grey --skip 3 -o /tmp/one.pgm &&
		catacal-grab -d $dev_loop -s 640x480 -f grey --skip 3 --average 4 -o /tmp/four.pgm ||
		{ why="catacal-grab failed"; return 1; }
	catacal-vm-check mean-of 4 /tmp/four.pgm scene-1.pgm scene-2.pgm scene-3.pgm scene-4.pgm \
		> /tmp/mean.out
	rc=$?
	cat /tmp/mean.out
	[ $rc = 0 ] || { why="the average is not the mean of 4 looped frames"; return 1; }
	taken=$(sed -n 's/.*exactly the mean of //p' /tmp/mean.out | sed 's/scene-\([0-9]\)\.pgm/#\1/g')
	one=$(catacal-vm-check rms /tmp/one.pgm clean.pgm)
	four=$(catacal-vm-check rms /tmp/four.pgm clean.pgm)
	ratio=$(awk -v a="$one" -v b="$four" 'BEGIN { printf "%.3f", b / a }')
	echo "RMS against the noise-free render: 1 frame $one, mean of 4 $four (ratio $ratio)"
	why="mean of $taken; RMS $one -> $four (ideal ratio $(sed -n 's/.*= //p' /tmp/mean.out))"
}

# the whole chain: looped noisy renders -> catacal-grab --average 4 -> catacal-calib ->
# parameters within the calibration issue's tolerances of the truth
c_chain() {
	if [ ! -x /bin/catacal-calib ]; then
		why="catacal-calib is not built yet (issue 5)"
		return 2
	fi
	loop_on && start_output grey scene-1.pgm scene-2.pgm scene-3.pgm scene-4.pgm || return 1
	catacal-grab -d $dev_loop -s 640x480 -f grey --skip 3 --average 4 -o /tmp/chain.pgm ||
		{ why="catacal-grab failed"; return 1; }
	stop_output
	catacal-vm-check mean-of 4 /tmp/chain.pgm scene-1.pgm scene-2.pgm scene-3.pgm scene-4.pgm \
		> /tmp/mean.out
	rc=$?
	cat /tmp/mean.out
	[ $rc = 0 ] || { why="the average is not the mean of 4 looped frames"; return 1; }
	taken=$(sed -n 's/.*exactly the mean of //p' /tmp/mean.out | sed 's/scene-\([0-9]\)\.pgm/#\1/g')
	catacal-calib /tmp/chain.pgm --pattern paper.pattern -o /tmp/chain.params ||
		{ why="catacal-calib failed"; return 1; }
	cat /tmp/chain.params
	catacal-vm-check params scene.truth /tmp/chain.params > /tmp/errors.out
	rc=$?
	cat /tmp/errors.out
	[ $rc = 0 ] || { why="the calibration is outside the tolerances"; return 1; }
	why="mean of $taken; $(sed -n 's/^errors against the truth: //p' /tmp/errors.out);"
	why="$why reprojection $(sed -n 's/^reprojection: \(RMS [0-9.]* px\).*/\1/p' /tmp/errors.out)"
}

# ---- failures: each a clear message and exit status 1, never a hang ----------------------

c_no_device() { expect_fail "no such device" catacal-grab -d /dev/video9 -o /tmp/x.pgm; }
c_not_v4l2() { expect_fail "is not a V4L2 video device" catacal-grab -d /dev/null -o /tmp/x.pgm; }
c_output_node() {
	expect_fail "is a video output device, not a capture device" \
		catacal-grab -d $dev_out -o /tmp/x.pgm
}
c_bad_format() {
	expect_fail "does not offer the mjpeg format" catacal-grab -d $dev_cam -f mjpeg -o /tmp/x.pgm
}
c_bad_size() {
	expect_fail "1000x1000 GREY is not offered" \
		catacal-grab -d $dev_cam -s 1000x1000 -f grey -o /tmp/x.pgm || return 1
	grep -qF "640x480" /tmp/expect.out || { why="the offered sizes are not listed"; return 1; }
	expect_fail "follows its DV timings" catacal-grab -d $dev_loop -s 1280x720 -o /tmp/x.pgm
}
c_bad_control() {
	expect_fail "has no control 'no_such_control'" \
		catacal-grab -d $dev_cam --control no_such_control=1 -o /tmp/x.pgm || return 1
	expect_fail "is out of range (0 .. 100)" \
		catacal-grab -d $dev_cam --control percentage_of_dropped_buffers=101 -o /tmp/x.pgm
}

c_busy() {
	v4l2-ctl -d $dev_cam --stream-mmap --stream-count=100000 --stream-to=/dev/null &
	other=$!
	sleep 1
	expect_fail "is busy" catacal-grab -d $dev_cam $small -o /tmp/x.pgm
	rc=$?
	kill $other
	wait $other
	return $rc
}

# a camera that streams but delivers nothing: vivid drops every buffer
c_timeout() {
	expect_fail "no frame in 1 s — is the camera streaming?" \
		catacal-grab -d $dev_cam $small --control percentage_of_dropped_buffers=100 --timeout 1 \
		-o /tmp/x.pgm
	rc=$?
	v4l2-ctl -d $dev_cam -c percentage_of_dropped_buffers=0
	return $rc
}

# the loop is on but nothing streams out: vivid then sends noise, not the image, and the
# loopback comparison sees it (the byte-identity test can fail)
c_output_not_streaming() {
	loop_on || return 1
	catacal-grab -d $dev_loop -s 640x480 -f grey -o /tmp/nostream.pgm ||
		{ why="catacal-grab failed"; return 1; }
	if catacal-vm-check same /tmp/nostream.pgm scene-1.pgm; then
		why="identical to the image although the output does not stream"
		return 1
	fi
}

# a frame flagged V4L2_BUF_FLAG_ERROR is dropped and counted, the next one taken
c_corrupt_frame() {
	catacal-grab -d $dev_cam $small --control inject_v4l2_buf_flag_error=1 -o /tmp/x.pgm \
		> /tmp/corrupt.out 2>&1
	rc=$?
	cat /tmp/corrupt.out
	[ $rc = 0 ] || { why="catacal-grab failed"; return 1; }
	grep -q "1 corrupt dropped" /tmp/corrupt.out || { why="the corrupt frame was not counted"; return 1; }
}

c_streamon_error() {
	expect_fail "VIDIOC_STREAMON failed" \
		catacal-grab -d $dev_cam $small --control inject_vidioc_streamon_error=1 -o /tmp/x.pgm
}

# streaming_then CMD...: start a long catacal-grab on the webcam node, run CMD once its
# first image is written, and expect the grab to fail with $msg
streaming_then() {
	rm -rf /tmp/seq
	timeout 30 catacal-grab -d "$node" $size --skip 0 --count 100000 --output-dir /tmp/seq -q \
		> /tmp/bg.out 2>&1 &
	bg=$!
	wait_file /tmp/seq/frame-0000.pgm || { why="the capture did not start"; kill $bg; return 1; }
	"$@"
	wait $bg
	rc=$?
	cat /tmp/bg.out
	echo "catacal-grab: exit status $rc after $(ls /tmp/seq | wc -l) images"
	[ "$rc" = 1 ] || { why="exit status $rc, expected 1"; return 1; }
	grep -qF -- "$msg" /tmp/bg.out || { why="the message lacks '$msg'"; return 1; }
}

c_fatal_error() {
	node=$dev_cam size="-s 320x180" msg="failed while streaming" \
		streaming_then v4l2-ctl -d $dev_cam -c inject_fatal_streaming_error=1
}

c_disconnect() {
	node=$dev_cam size="-s 320x180" msg="the device vanished" \
		streaming_then v4l2-ctl -d $dev_cam -c disconnect=1
}

# vivid removed while streaming: the module cannot be unloaded while a node is open
# (rmmod says so), so the driver is unbound from its device, which removes the nodes;
# once the grabber has let go, the module unloads
unbind() {
	rmmod vivid && { echo "rmmod succeeded while streaming"; return; }
	echo vivid.0 > /sys/bus/platform/drivers/vivid/unbind
}
c_vivid_removed() {
	node=$dev_loop size= msg="the device vanished" streaming_then unbind || return 1
	[ ! -e $dev_loop ] || { why="$dev_loop still exists"; return 1; }
	rmmod vivid || { why="rmmod vivid failed after the grabber exited"; return 1; }
}

# ---- the run -----------------------------------------------------------------------------

cd /catacal || exit 1
run_case vivid c_vivid
[ $failed = 0 ] || exit $failed
run_case list c_list
run_case grey-640x480 c_grey
run_case yuyv-640x480 c_yuyv
run_case rgb-640x480 c_rgb
run_case controls c_controls
run_case loopback-render-grey c_loop_render
run_case loopback-noise-grey c_loop_noise
run_case loopback-render-yuyv c_loop_yuyv
run_case loopback-average c_loop_average
run_case average-noise c_average_noise
run_case chain c_chain
run_case fail-no-device c_no_device
run_case fail-not-v4l2 c_not_v4l2
run_case fail-output-node c_output_node
run_case fail-format c_bad_format
run_case fail-size c_bad_size
run_case fail-control c_bad_control
run_case fail-busy c_busy
run_case fail-timeout c_timeout
run_case output-not-streaming c_output_not_streaming
run_case corrupt-frame c_corrupt_frame
run_case fail-streamon c_streamon_error
run_case fail-fatal-error c_fatal_error
run_case fail-disconnect c_disconnect
run_case fail-vivid-removed c_vivid_removed
dmesg | grep -c "Call Trace" | sed 's/^/guest: kernel stack dumps (not failures): /'
exit $failed
