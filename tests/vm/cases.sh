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
	# VM_ONLY=NAMES (tests/vm/run.sh) runs only those cases
	if [ -s /catacal/only ] && ! grep -qx "$1" /catacal/only; then
		return 0
	fi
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

# a pipe: catacal-grab -o - | catacal-calib - (issue 13 item 3); the frame that went through
# the pipe (tee'd) calibrates to the same parameters from a file, within the truth's tolerances
c_pipe() {
	loop_on && start_output grey scene-1.pgm scene-2.pgm scene-3.pgm scene-4.pgm || return 1
	catacal-grab -q -d $dev_loop -s 640x480 -f grey --skip 3 --average 4 -o - |
		tee /tmp/pipe.pgm | catacal-calib -q --pattern paper.pattern -o /tmp/pipe.params - ||
		{ why="catacal-grab -o - | catacal-calib - failed"; stop_output; return 1; }
	stop_output
	catacal-calib -q --pattern paper.pattern -o /tmp/file.params /tmp/pipe.pgm ||
		{ why="catacal-calib of the tee'd frame failed"; return 1; }
	cmp /tmp/pipe.params /tmp/file.params ||
		{ why="the pipe and the file give different parameters"; return 1; }
	catacal-vm-check params scene.truth /tmp/pipe.params > /tmp/pipe-errors.out ||
		{ cat /tmp/pipe-errors.out; why="the piped calibration is outside the tolerances"; return 1; }
	why="$(sed -n 's/^errors against the truth: //p' /tmp/pipe-errors.out)"
}

# the onboard daemon: catacal-robotd --once --no-gpio grabs from the looped capture (the 4
# noisy renders cycling, skip 3, average 4), calibrates and installs the parameters and a
# panorama table; the set is verified (--status), the capture it kept is the exact mean of
# 4 looped frames, the parameters are within the chain case's tolerances of the truth and
# the table unwarps the capture
c_robotd() {
	if [ ! -x /bin/catacal-robotd ]; then
		why="catacal-robotd is not built"
		return 2
	fi
	loop_on && start_output grey scene-1.pgm scene-2.pgm scene-3.pgm scene-4.pgm || return 1
	cat > /tmp/robotd.conf <<EOF
catacal_robotd = 1
device = $dev_loop
size = 640x480
format = grey
skip = 3
average = 4
pattern = /catacal/paper.pattern
install_dir = /tmp/robotd
view.pano = pano
view.pano.height = 360
view.pano.elev-min = -58
view.pano.elev-max = 16
EOF
	catacal-robotd -c /tmp/robotd.conf --once --no-gpio ||
		{ why="catacal-robotd --once failed"; return 1; }
	stop_output
	catacal-robotd -c /tmp/robotd.conf --status || { why="catacal-robotd --status failed"; return 1; }
	set -- /tmp/robotd/current
	catacal-vm-check mean-of 4 "$1/capture.pgm" scene-1.pgm scene-2.pgm scene-3.pgm scene-4.pgm \
		> /tmp/mean.out
	rc=$?
	cat /tmp/mean.out
	[ $rc = 0 ] || { why="the capture is not the mean of 4 looped frames"; return 1; }
	taken=$(sed -n 's/.*exactly the mean of //p' /tmp/mean.out | sed 's/scene-\([0-9]\)\.pgm/#\1/g')
	catacal-vm-check params scene.truth "$1/camera.params" > /tmp/errors.out
	rc=$?
	cat /tmp/errors.out
	[ $rc = 0 ] || { why="the installed calibration is outside the tolerances"; return 1; }
	catacal-unwarp --params "$1/camera.params" "$1/pano.lut" "$1/capture.pgm" -o /tmp/pano.pgm ||
		{ why="the installed table does not unwarp the capture"; return 1; }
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

# ---- GPIO: a gpio-sim chip, line 0 "button" and line 1 "led" --------------------------------
# gpio-sim.ko and irq_sim.ko are built for this kernel by tests/vm/gpio-modules.sh. The
# button is "pressed" through the sim's pull attribute (active low, as the default
# configuration: pull-down is pressed), the LED is read from its value attribute, sampled
# every 1 ms by catacal-vm-gpio. The cases run with both libgpiod builds: /bin (1.x, the
# machine's) and /gpiod2/bin (2.x, Debian 13's).

sim_cfg=/sys/kernel/config/gpio-sim/catacal
sim_label=catacal-sim
sim_dir=
gpio_builds="1:/bin 2:/gpiod2/bin"

# the chip's sysfs directory (a new one each time the chip comes back)
sim_find() {
	sim_chip=$(cat $sim_cfg/bank0/chip_name 2>/dev/null) &&
		sim_dir=/sys/devices/platform/$(cat $sim_cfg/dev_name)/$sim_chip &&
		[ -e "$sim_dir/sim_gpio0/pull" ]
}

c_gpio_sim() {
	modprobe gpio-sim || { why="modprobe gpio-sim failed"; return 1; }
	grep -q configfs /proc/mounts || mount -t configfs none /sys/kernel/config
	mkdir $sim_cfg $sim_cfg/bank0 $sim_cfg/bank0/line0 $sim_cfg/bank0/line1 &&
		echo 4 > $sim_cfg/bank0/num_lines && echo $sim_label > $sim_cfg/bank0/label &&
		echo button > $sim_cfg/bank0/line0/name && echo led > $sim_cfg/bank0/line1/name &&
		echo 1 > $sim_cfg/live || { why="making the chip through configfs failed"; return 1; }
	sim_find || { why="no sysfs directory for the chip"; return 1; }
	[ -c /dev/$sim_chip ] || { why="/dev/$sim_chip is missing"; return 1; }
	lsmod | grep -E 'gpio_sim|irq_sim|configfs'
	why="$sim_chip '$sim_label' ($sim_dir)"
}

now_ms() { catacal-vm-gpio now; }

# wait_log LOG TEXT [N [SECONDS]]: print the time of the Nth line of LOG with TEXT, once
# it is there (at most SECONDS, default 20)
wait_log() {
	i=0
	while ! catacal-vm-gpio logtime "$1" "$2" "${3:-1}" 2>/dev/null; do
		[ $i -ge $((${4:-20} * 10)) ] && return 1
		sleep 0.1
		i=$((i + 1))
	done
}

# led_is FROM TO MODE [CODE [TOL_MS]]: the LED showed MODE between FROM and TO (ms):
# catacal-vm-gpio pattern's test (median error <= TOL_MS / 2, at most a quarter of the
# intervals beyond TOL_MS, default 50, none beyond 250 ms: the guest is emulated, on a
# shared machine, and now and then runs a program tens of ms late); the measured
# intervals go to the case's log, the largest error to $led_errors
led_is() {
	catacal-vm-gpio pattern /tmp/led.txt "$1" "$2" "$3" "${4:-0}" ${5:-50} > /tmp/led.out
	rc=$?
	cat /tmp/led.out
	e=$(sed -n 's/.*largest error \([0-9]*\) ms.*/\1/p' /tmp/led.out)
	[ -n "$e" ] && led_errors="$led_errors $3${4:-}:$e"
	[ $rc = 0 ] || { why="the LED did not show '$3${4:-}' from $1 to $2: $(cat /tmp/led.out)"; return 1; }
}

# led_blinks FROM TO MS: the LED changed at least once per MS between FROM and TO
led_blinks() {
	n=$(awk -v a="$1" -v b="$2" '$1 > a && $1 < b { n++ } END { print n + 0 }' /tmp/led.txt)
	need=$((($2 - $1) / $3))
	echo "LED: $n changes from $1 to $2, at least $need expected"
	[ "$n" -ge "$need" ] || { why="the LED did not blink while busy ($n changes in $(($2 - $1)) ms)"; return 1; }
}

watch_led() {
	rm -f /tmp/led.txt
	# above the programs it watches: what it measures is theirs, not its own lateness
	catacal-vm-gpio watch "$sim_dir/sim_gpio1/value" /tmp/led.txt &
	watch_pid=$!
	renice -n -10 -p $watch_pid > /dev/null
	sleep 0.2
}
stop_watch() { kill "$watch_pid" 2>/dev/null; wait "$watch_pid" 2>/dev/null; }
press() { catacal-vm-gpio press "$sim_dir/sim_gpio0/pull" "$@"; }

# the gpio suite's "sim" case (tests/check_gpio.c) with this build: levels both ways and
# both polarities, clicks, bouncing clicks and long presses through edge events, a busy
# line, the chip removed under the lines and back
gpio_suite() {
	CATACAL_TEST_GPIO_SIM=$sim_dir:$sim_label CATACAL_TEST_GPIO_SIM_LIVE=$sim_cfg/live \
		CK_RUN_SUITE=gpio CK_RUN_CASE=sim "$1/catacal-check" > /tmp/suite.out 2>&1
	rc=$?
	cat /tmp/suite.out
	sim_find || { why="the chip did not come back"; return 1; }
	[ $rc = 0 ] || { why="the gpio suite failed on gpio-sim"; return 1; }
	why="$(sed -n 's/^100%: //p' /tmp/suite.out)"
	[ -n "$why" ] || { why="no Check summary"; return 1; }
}

# catacal-gpio: LED patterns as the chip sees them (code 3 and fast with libgpiod 1, code 3
# with 2: the patterns are the same code above the line write; the daemon's cases time
# slow and heartbeat), then a click, a bouncing click and a long press read back as
# exactly those events
gpio_tool() {
	d=$1 api=$2 modes="code3 fast"
	[ "$api" = 1 ] || modes=code3
	led_errors=
	watch_led
	for m in $modes; do
		# long enough for 4 whole intervals, two cycles of the code
		case $m in fast) w=1 ;; slow) w=2.2 ;; heartbeat) w=2.4 ;; *) w=4.8 ;; esac
		"$d/catacal-gpio" --chip $sim_label --button 0 --led 1 --mode $m -t 9 \
			> /tmp/tool.out 2>&1 &
		tool=$!
		sleep 0.3
		ta=$(now_ms)
		sleep $w
		tb=$(now_ms)
		kill -INT $tool
		wait $tool || { cat /tmp/tool.out; why="catacal-gpio --mode $m failed"; stop_watch; return 1; }
		cat /tmp/tool.out
		case $m in
		code*) led_is "$ta" "$tb" code "${m#code}" ;;
		*) led_is "$ta" "$tb" $m ;;
		esac || { stop_watch; return 1; }
	done
	t2=$(now_ms)
	sleep 0.2
	led_is "$t2" "$(now_ms)" off || { why="the LED stayed lit after catacal-gpio exited"; stop_watch; return 1; }
	stop_watch
	grep -q "^libgpiod $api\.[0-9.]* (API v$api)" /tmp/tool.out ||
		{ why="catacal-gpio does not run libgpiod $api"; return 1; }
	# a run where the guest ran the presser late (a bounce long enough to count) is done
	# again, up to 5 times
	for attempt in 1 2 3 4 5; do
		"$d/catacal-gpio" --chip $sim_label --button 0 --led 1 --long-press 800 -t 9 \
			> /tmp/tool.out 2>&1 &
		tool=$!
		sleep 0.5
		late=0
		press 150 || late=1
		sleep 0.3
		press 2 2 2 2 200 2 2 || late=1
		sleep 0.3
		press 1200 || late=1
		sleep 0.3
		kill -INT $tool
		wait $tool
		cat /tmp/tool.out
		[ $late = 0 ] && break
	done
	[ $late = 0 ] || { why="the presser was late 5 times"; return 1; }
	ev=$(sed -n 's/^ *[0-9.]* s  //p' /tmp/tool.out | tr '\n' ,)
	[ "$ev" = "click,click,long press," ] || { why="events '$ev', expected click, click, long press"; return 1; }
	why="libgpiod $api: largest LED interval error (ms):$led_errors"
}

# robotd_conf INSTALL_DIR DEVICE RESULT_S [AVERAGE]: without the cross-validation and
# the jackknife (the robotd case checks the calibration; these check the button and LED)
robotd_conf() {
	printf '%s\n' "catacal_robotd = 1" "device = $2" "size = 640x480" "format = grey" \
		"skip = 3" "average = ${4:-4}" "pattern = /catacal/paper.pattern" \
		"install_dir = $1" "button_chip = $sim_label" "button_line = 0" \
		"led_chip = $sim_label" "led_line = 1" "long_press_ms = 1000" "result_s = $3" \
		"crossval = 15,0" "jackknife = no" \
		"view.pano = pano" "view.pano.height = 180" "view.pano.elev-min = -58" \
		"view.pano.elev-max = 16" > /tmp/rgpio.conf
}

# start_robotd BUILD_DIR: the daemon in the background (log /tmp/rgpio.log), once it holds
# the lines; $t_up is when it took them
start_robotd() {
	"$1/catacal-robotd" -c /tmp/rgpio.conf 2>> /tmp/rgpio.log &
	robotd=$!
	nstarts=$((nstarts + 1))
	t_up=$(wait_log /tmp/rgpio.log "gpio: button" $nstarts) || {
		why="the daemon did not take the lines"
		cat /tmp/rgpio.log
		return 1
	}
}

# stop_robotd: SIGTERM, exit status 0 expected
stop_robotd() {
	kill -TERM "$robotd"
	wait "$robotd" || { why="the daemon exited with status $? on SIGTERM"; return 1; }
}

fail_robotd() {
	kill "$robotd" 2>/dev/null
	wait "$robotd" 2>/dev/null
	stop_watch
	cat /tmp/rgpio.log
	return 1
}

# catacal-robotd end to end on the button and the LED: idle with nothing installed (slow
# blink); a click captures from vivid, calibrates and installs (fast blink, then on for
# result_s, then the heartbeat); a double press (the second click is ignored: busy); a
# long press reverts (on); SIGTERM turns the LED off. (Bouncing presses: the suite's and
# catacal-gpio's cases.)
robotd_gpio() {
	d=$1 api=$2 inst=/tmp/rgpio-$2 idle=slow
	led_errors=
	nstarts=0
	rm -rf "$inst" /tmp/rgpio.log
	# with libgpiod 2, from the sets libgpiod 1's case left (gen-000001 current): the
	# heartbeat, one click (gen-000003), and the long press reverts to gen-000001
	if [ "$api" != 1 ] && [ -d /tmp/rgpio-1 ]; then
		cp -a /tmp/rgpio-1 "$inst"
		idle=heartbeat
	fi
	robotd_conf "$inst" $dev_loop 1
	loop_on && start_output grey scene-1.pgm scene-2.pgm scene-3.pgm scene-4.pgm || return 1
	watch_led
	start_robotd "$d" || fail_robotd || return 1
	grep -q "libgpiod $api\." /tmp/rgpio.log || { why="the daemon does not run libgpiod $api"; fail_robotd; return 1; }
	sleep 2.3
	led_is $((t_up + 100)) "$(now_ms)" $idle || fail_robotd || return 1
	press 150
	t_job=$(wait_log /tmp/rgpio.log "click: calibrating") &&
		t_ok=$(wait_log /tmp/rgpio.log "calibration succeeded" 1 30) ||
		{ why="a click did not calibrate"; fail_robotd; return 1; }
	stop_output # the frames' emulation off while the LED is timed
	sleep 4
	# while the guest calibrates, both emulated CPUs are busy and the LED loop is now and
	# then not run for hundreds of ms on this shared machine: the fast blink is checked
	# to go on (at least one change per 250 ms), and its timing is measured, not judged
	led_is $((t_job + 50)) "$t_ok" fast "" 100
	led_blinks $((t_job + 50)) "$t_ok" 250 &&
		led_is $((t_ok + 300)) $((t_ok + 900)) on &&
		led_is $((t_ok + 1300)) "$(now_ms)" heartbeat || fail_robotd || return 1
	back=gen-000001 nclicks=1
	if [ $idle = slow ]; then
		# double press: the second click comes while the first one's job runs
		start_output grey scene-1.pgm scene-2.pgm scene-3.pgm scene-4.pgm || fail_robotd || return 1
		press 100 200 100
		wait_log /tmp/rgpio.log "calibration succeeded" 2 30 > /dev/null &&
			grep -q "click ignored: busy" /tmp/rgpio.log ||
			{ why="the double press was not a calibration and an ignored click"; fail_robotd; return 1; }
		stop_output
		nclicks=2
		sleep 1.2
	fi
	# a long press goes back to the previous calibration
	press 1500
	t_rev=$(wait_log /tmp/rgpio.log "reverted to $back") ||
		{ why="a long press did not revert to $back"; fail_robotd; return 1; }
	sleep 0.9
	led_is $((t_rev + 300)) $((t_rev + 900)) on || fail_robotd || return 1
	stop_robotd || fail_robotd || return 1
	t_end=$(now_ms)
	sleep 0.3
	led_is "$t_end" "$(now_ms)" off || { stop_watch; return 1; }
	stop_watch
	cat /tmp/rgpio.log
	n=$(grep -c "click: calibrating" /tmp/rgpio.log)
	[ "$n" = $nclicks ] || { why="$n clicks started a calibration, expected $nclicks"; return 1; }
	grep -q "long press: reverting" /tmp/rgpio.log || { why="no long press in the log"; return 1; }
	catacal-robotd -c /tmp/rgpio.conf --status > /tmp/status.out || { why="--status failed"; return 1; }
	cat /tmp/status.out
	grep -q "^current: $inst/$back" /tmp/status.out || { why="$back is not current"; return 1; }
	why="libgpiod $api: $nclicks calibration(s), a revert; largest LED interval error (ms):$led_errors"
}

# faults: the LED line held by another program; the chip removed under the running daemon
# and brought back: the daemon stops with status 1 (systemd's Restart=on-failure restarts
# it, see firmware/catacal-robotd.service), the restarted daemon finds the new chip by its
# label and takes a long press from it (a revert, which fails: nothing installed)
gpio_faults() {
	d=$1 api=$2
	nstarts=0
	rm -rf /tmp/rgpio.log /tmp/rgpio-f
	robotd_conf /tmp/rgpio-f $dev_loop 2
	"$d/catacal-gpio" --chip $sim_label --led 1 --mode on -t 30 > /tmp/holder.out 2>&1 &
	holder=$!
	sleep 0.5
	expect_fail "LED line 1 of $sim_label is already used by 'catacal-gpio'" \
		"$d/catacal-robotd" -c /tmp/rgpio.conf
	rc=$?
	[ "$(cat "$sim_dir/sim_gpio1/value")" = 1 ] || { why="the holder's LED was changed"; rc=1; }
	kill $holder
	wait $holder
	[ $rc = 0 ] || return 1
	start_robotd "$d" || fail_robotd || return 1
	echo 0 > $sim_cfg/live
	t_gone=$(now_ms)
	i=0
	while kill -0 "$robotd" 2>/dev/null && [ $i -lt 100 ]; do
		sleep 0.05
		i=$((i + 1))
	done
	t_exit=$(now_ms)
	wait "$robotd"
	rc=$?
	cat /tmp/rgpio.log
	[ $rc = 1 ] || { why="the daemon exited with status $rc when the chip went away, expected 1"; return 1; }
	grep -q "the GPIO lines are gone, stopping" /tmp/rgpio.log ||
		{ why="the log does not say the lines are gone"; return 1; }
	echo 1 > $sim_cfg/live
	sim_find || { why="the chip did not come back"; return 1; }
	start_robotd "$d" || fail_robotd || return 1
	press 1200
	wait_log /tmp/rgpio.log "long press: reverting" > /dev/null ||
		{ why="the restarted daemon did not see a long press"; fail_robotd; return 1; }
	stop_robotd || fail_robotd || return 1
	why="libgpiod $api: the busy line refused; the chip's removal ended the daemon within $((t_exit - t_gone)) ms; restarted, it read the new chip"
}

# the camera unbound mid-capture: the job fails at the camera stage, the LED shows code 1
# for result_s, then the slow blink, the daemon keeps running (and stops cleanly on
# SIGTERM); the camera's vivid instance is bound again at the end
# the camera's vivid instance bound again, for the cases that follow
rebind_cam() {
	[ -n "${cam:-}" ] || return 0
	echo "$cam" > /sys/bus/platform/drivers/vivid/bind && wait_file $dev_cam &&
		v4l2-ctl -d $dev_cam -c osd_text_mode=2 || { why="${why:+$why; }$cam did not come back"; return 1; }
	cam=
}

c_robotd_camera_gone() {
	rm -rf /tmp/rgpio.log /tmp/rgpio-cam
	nstarts=0
	led_errors=
	robotd_conf /tmp/rgpio-cam $dev_cam 5 200
	watch_led
	start_robotd /bin || fail_robotd || return 1
	press 150
	wait_log /tmp/rgpio.log "click: calibrating" > /dev/null || { why="no calibration"; fail_robotd; return 1; }
	sleep 0.5
	cam=$(basename "$(readlink -f /sys/class/video4linux/${dev_cam#/dev/}/device)")
	echo "unbinding $cam"
	echo "$cam" > /sys/bus/platform/drivers/vivid/unbind
	t_fail=$(wait_log /tmp/rgpio.log "calibration failed at the camera stage" 1 30) ||
		{ why="the capture did not fail"; fail_robotd; rebind_cam; return 1; }
	sleep 7.4
	kill -0 "$robotd" || { why="the daemon is gone"; rebind_cam; return 1; }
	led_is $((t_fail + 400)) $((t_fail + 4900)) code 1 &&
		led_is $((t_fail + 5300)) "$(now_ms)" slow || { fail_robotd; rebind_cam; return 1; }
	stop_robotd || { fail_robotd; rebind_cam; return 1; }
	stop_watch
	cat /tmp/rgpio.log
	rebind_cam || return 1
	why="$(sed -n 's/.*calibration failed at the camera stage after \([0-9.]* s\).*/failed after \1/p' /tmp/rgpio.log);"
	why="$why largest LED interval error (ms):$led_errors"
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
run_case pipe c_pipe
run_case robotd c_robotd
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
run_case gpio-sim c_gpio_sim
if [ -n "$sim_dir" ]; then
	for b in $gpio_builds; do
		api=${b%%:*} dir=${b#*:}
		if [ ! -x "$dir/catacal-gpio" ]; then
			echo "PENDING gpio-v$api: no libgpiod $api build in $dir"
			continue
		fi
		eval "c_suite_v$api() { gpio_suite $dir; }; c_tool_v$api() { gpio_tool $dir $api; }"
		eval "c_robotd_v$api() { robotd_gpio $dir $api; }; c_faults_v$api() { gpio_faults $dir $api; }"
		run_case gpio-suite-v$api c_suite_v$api
		run_case gpio-tool-v$api c_tool_v$api
		run_case robotd-gpio-v$api c_robotd_v$api
		run_case gpio-faults-v$api c_faults_v$api
	done
	run_case robotd-camera-gone c_robotd_camera_gone
fi
run_case fail-vivid-removed c_vivid_removed
dmesg | grep -c "Call Trace" | sed 's/^/guest: kernel stack dumps (not failures): /'
# the first one's warning line, for the log
dmesg | grep -B 30 -m 1 "Call Trace" | grep -m 1 -E 'WARNING|BUG|error|warn' | sed 's/^/guest: first: /'
exit $failed
