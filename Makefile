# catacal — build, test, benchmark, install.
#
#   make               static + shared library and the tools, in $(BUILD)/
#   make check         the Check suites (ends with Check's summary line)
#   make asan          the whole suite under AddressSanitizer + UBSan (in build-asan/)
#   make check-vm      the grabber against the kernel's vivid driver, in a qemu VM
#   make check-m7      the core's example program on a Cortex-M7 in QEMU, against the host
#   make check-gpiod2  the firmware layer and the gpio suite against libgpiod 2.x (Debian 13's)
#   make check-nogpiod libcatacal and the tools not about GPIO on a machine without libgpiod
#   make check-powercut  installs on an ext4 disk in a VM, qemu killed at random moments
#   make bench         the benchmarks (tables on stdout)
#   make check-realdata  catacal-planar vs cv2.omnidir and OCamCalib on ../shared/realdata
#   make sweep         the sweep of real cameras and targets (SWEEP_N=1000, SWEEP_M=100)
#   make abi-check     the shared library's ABI against tests/abi/ (abidiff); abi-baseline
#                      rewrites the baseline (after a SONAME bump)
#   make demo          the main job on the bundled sample, outputs in $(BUILD)/demo/
#   make deps          install the Debian packages to build, run the demo, install (apt-get)
#   make deps-test     also those of the whole test suite, benchmarks and CI (VM, OpenCV, ...)
#   make install       PREFIX=/usr/local DESTDIR= (headers, libraries, tools, catacal.pc, man
#                      pages, docs, the pattern file, the daemon's systemd unit and config)
#
# CC, CFLAGS, CPPFLAGS and LDFLAGS are respected; the warning set and -std=c99 are always on.

VERSION   := 0.4.0
SOVERSION := 2

CC      ?= cc
CFLAGS  ?= -O2 -g
PREFIX  ?= /usr/local
BUILD   ?= build
PYTHON  ?= /usr/bin/python3
PKG_CONFIG ?= pkg-config

INCDIR  ?= $(PREFIX)/include
LIBDIR  ?= $(PREFIX)/lib
BINDIR  ?= $(PREFIX)/bin
MANDIR  ?= $(PREFIX)/share/man
ASAN_BUILD ?= build-asan

WARN := -std=c99 -Wall -Wextra -Wpedantic -Wshadow -Wstrict-prototypes \
        -Wmissing-prototypes -Werror
BASE_CFLAGS := $(WARN) -fPIC -fvisibility=hidden -Iinclude -MMD -MP
# The core is what runs on a microcontroller: freestanding, libm only, never reads errno.
CORE_CFLAGS := -ffreestanding -fno-math-errno -DCATACAL_BUILDING
HOST_CFLAGS := -D_POSIX_C_SOURCE=200809L -DCATACAL_BUILDING
TOOL_CFLAGS := -D_DEFAULT_SOURCE -Itools

IMG_LIBS   := $(shell $(PKG_CONFIG) --libs libpng libjpeg 2>/dev/null || echo -lpng16 -lz -ljpeg)
LIB_LIBS   := -lnlopt -lv4l2 $(IMG_LIBS) -lm
# the remap pool (src/host/pool.c)
LIB_LIBS   += -pthread
# The firmware layer (firmware/*.c: GPIO through libgpiod, the daemon) is a private static
# library (not installed) for the tools about GPIO, catacal-gpio and catacal-robotd; it
# uses the library's calibration chain (catacal/chain.h) like catacal-calib. libgpiod
# API v1 (1.x, firmware/gpio_io_v1.c) or v2 (2.x, gpio_io_v2.c) as pkg-config's version
# says; without libgpiod (GPIO=no, the default when pkg-config finds none) libcatacal,
# catacal.pc and the other tools build alone.
GPIOD_VERSION := $(shell $(PKG_CONFIG) --modversion libgpiod 2>/dev/null)
GPIOD_API     := $(if $(filter 1.%,$(GPIOD_VERSION)),1,$(if $(filter 2.%,$(GPIOD_VERSION)),2))
GPIO ?= $(if $(GPIOD_API),yes,no)
ifeq ($(GPIO),yes)
ifeq ($(GPIOD_API),)
$(error GPIO=yes, but pkg-config finds no libgpiod 1.x or 2.x (libgpiod-dev))
endif
GPIOD_CFLAGS := $(shell $(PKG_CONFIG) --cflags libgpiod)
GPIOD_LIBS   := $(shell $(PKG_CONFIG) --libs libgpiod)
endif
FW_LIBS    := $(GPIOD_LIBS) -pthread
GPIO_TOOL_NAMES := catacal-gpio catacal-robotd
CHECK_CFLAGS := $(shell $(PKG_CONFIG) --cflags check 2>/dev/null)
CHECK_LIBS   := $(shell $(PKG_CONFIG) --libs check 2>/dev/null || echo -lcheck -lsubunit -lrt -lm -pthread)

# Debian packages. make deps: what building the library and the tools, the demo and
# make install need (libgpiod is optional: without it the two GPIO tools are not built).
# make deps-test adds what the whole test suite, the benchmarks and CI need: the Check
# framework, OpenCV (the exports and benchmarks are checked against it), the VM and its
# kernel sources (vivid, gpio-sim), the cross compilers and emulators, clang for fuzzing.
DEPS_PKGS := build-essential pkg-config libnlopt-dev libgpiod-dev libv4l-dev libpng-dev \
             libjpeg-dev help2man
TEST_DEPS_PKGS := check gpiod v4l-utils ghostscript python3 python3-numpy python3-opencv \
             python3-yaml libopencv-dev valgrind abigail-tools man-db clang-format \
             qemu-system-x86 linux-image-amd64 busybox-static cpio kmod \
             linux-source-6.1 linux-headers-amd64 xz-utils e2fsprogs debian-archive-keyring \
             gcc-arm-none-eabi libnewlib-arm-none-eabi qemu-system-arm \
             gcc-aarch64-linux-gnu libc6-dev-arm64-cross qemu-user
SUDO := $(shell [ "$$(id -u)" = 0 ] || echo sudo)

CORE_SRC  := $(sort $(wildcard src/core/*.c src/core/detect/*.c))
HOST_SRC  := $(sort $(wildcard src/host/*.c))
FW_COMMON := $(sort $(filter-out firmware/gpio_io_v%.c,$(wildcard firmware/*.c)))
FW_SRC    := $(if $(GPIOD_API),$(FW_COMMON) firmware/gpio_io_v$(GPIOD_API).c)
TOOLU_SRC := $(sort $(filter-out tools/catacal-%.c,$(wildcard tools/*.c)))
TOOL_SRC  := $(sort $(wildcard tools/catacal-*.c))
TEST_SRC  := $(sort $(wildcard tests/check_*.c))
ifneq ($(GPIO),yes)
FW_SRC    :=
TOOL_SRC  := $(filter-out $(GPIO_TOOL_NAMES:%=tools/%.c),$(TOOL_SRC))
# the suites of the firmware layer
TEST_SRC  := $(filter-out tests/check_gpio.c tests/check_robotd.c tests/check_install.c,$(TEST_SRC))
endif
TESTU_SRC := $(sort $(filter-out tests/check_%.c,$(wildcard tests/*.c)))
BENCH_SRC := $(sort $(wildcard tests/bench/bench_*.c))
BENCHXX_SRC := $(sort $(wildcard tests/bench/bench_*.cpp))

CORE_OBJ  := $(CORE_SRC:%.c=$(BUILD)/obj/%.o)
HOST_OBJ  := $(HOST_SRC:%.c=$(BUILD)/obj/%.o)
FW_OBJ    := $(FW_SRC:%.c=$(BUILD)/obj/%.o)
TOOLU_OBJ := $(TOOLU_SRC:%.c=$(BUILD)/obj/%.o)
TEST_OBJ  := $(TEST_SRC:%.c=$(BUILD)/obj/%.o) $(TESTU_SRC:%.c=$(BUILD)/obj/%.o)
TOOLS     := $(TOOL_SRC:tools/%.c=$(BUILD)/bin/%)
GPIO_TOOLS := $(filter $(GPIO_TOOL_NAMES:%=$(BUILD)/bin/%),$(TOOLS))
BENCHES   := $(BENCH_SRC:tests/bench/%.c=$(BUILD)/bench/%) \
             $(BENCHXX_SRC:tests/bench/%.cpp=$(BUILD)/bench/%)
SUITES    := $(TEST_SRC:tests/check_%.c=%)

STATIC   := $(BUILD)/libcatacal.a
SHARED   := $(BUILD)/libcatacal.so.$(VERSION)
TOOLLIB  := $(BUILD)/libcatacal-tools.a
FWLIB    := $(if $(FW_SRC),$(BUILD)/libcatacal-firmware.a)
CHECKBIN := $(BUILD)/tests/check_catacal

.PHONY: all lib tools check check-vm asan bench demo abi-check abi-baseline deps deps-test install uninstall clean data cross size \
        cross-aarch64 bench-ir firmware-m7 check-m7 man check-man kill9 fit-rates check-gpiod2 \
        check-nogpiod check-powercut check-realdata
.DELETE_ON_ERROR:
.SECONDARY:

all: lib tools

lib: $(STATIC) $(FWLIB) $(SHARED) $(BUILD)/libcatacal.so.$(SOVERSION) $(BUILD)/libcatacal.so \
     $(BUILD)/catacal.pc

tools: $(TOOLS)

$(BUILD)/obj/src/core/%.o: src/core/%.c
	@mkdir -p $(@D)
	$(CC) $(BASE_CFLAGS) $(CORE_CFLAGS) $(CPPFLAGS) $(CFLAGS) -c $< -o $@

$(BUILD)/obj/src/host/%.o: src/host/%.c
	@mkdir -p $(@D)
	$(CC) $(BASE_CFLAGS) $(HOST_CFLAGS) $(CPPFLAGS) $(CFLAGS) -c $< -o $@

$(BUILD)/obj/firmware/%.o: firmware/%.c
	@mkdir -p $(@D)
	$(CC) $(BASE_CFLAGS) $(HOST_CFLAGS) $(GPIOD_CFLAGS) $(CPPFLAGS) $(CFLAGS) \
	  -c $< -o $@

$(BUILD)/obj/tools/%.o: tools/%.c
	@mkdir -p $(@D)
	$(CC) $(BASE_CFLAGS) $(TOOL_CFLAGS) $(CPPFLAGS) $(CFLAGS) -c $< -o $@

$(BUILD)/obj/tests/%.o: tests/%.c
	@mkdir -p $(@D)
	$(CC) $(BASE_CFLAGS) $(TOOL_CFLAGS) -Itests -I$(BUILD)/gen $(CHECK_CFLAGS) \
	  -DCATACAL_TOP='"$(CURDIR)"' -DCATACAL_BUILD_DIR='"$(abspath $(BUILD))"' \
	  -DCATACAL_PYTHON='"$(PYTHON)"' -DCATACAL_TEST_CFLAGS='"$(CFLAGS) $(LDFLAGS)"' \
	  $(CPPFLAGS) $(CFLAGS) -c $< -o $@

$(STATIC): $(CORE_OBJ) $(HOST_OBJ)
	@mkdir -p $(@D)
	rm -f $@
	$(AR) rcs $@ $^

$(SHARED): $(CORE_OBJ) $(HOST_OBJ)
	$(CC) -shared -Wl,-soname,libcatacal.so.$(SOVERSION) -Wl,--no-undefined $(LDFLAGS) \
	  -o $@ $^ $(LIB_LIBS)

$(BUILD)/libcatacal.so.$(SOVERSION): $(SHARED)
	ln -sf $(notdir $<) $@

$(BUILD)/libcatacal.so: $(BUILD)/libcatacal.so.$(SOVERSION)
	ln -sf $(notdir $<) $@

# pkg-config file for a given prefix: $(call pc_text,PREFIX); INCDIR and LIBDIR as given,
# written relative to the prefix when they are below it (LIBDIR=/usr/lib/x86_64-linux-gnu)
pc_dir  = $(patsubst $(1)/%,$${prefix}/%,$(2))
pc_text = printf '%s\n' 'prefix=$(1)' 'includedir=$(call pc_dir,$(1),$(INCDIR))' \
  'libdir=$(call pc_dir,$(1),$(LIBDIR))' \
  '' 'Name: catacal' \
  'Description: one-image calibration and unwarping for hyperbolic catadioptric cameras' \
  'Version: $(VERSION)' 'Requires.private: nlopt libv4l2 libpng libjpeg' 'Cflags: -I$${includedir}' \
  'Libs: -L$${libdir} -lcatacal' 'Libs.private: -lm'

$(BUILD)/catacal.pc: Makefile
	@mkdir -p $(@D)
	$(call pc_text,$(PREFIX)) > $@

$(TOOLLIB): $(TOOLU_OBJ)
	@mkdir -p $(@D)
	rm -f $@
	$(AR) rcs $@ $^

$(BUILD)/libcatacal-firmware.a: $(FW_OBJ)
	@mkdir -p $(@D)
	rm -f $@
	$(AR) rcs $@ $^

# the tools about GPIO link the firmware layer and libgpiod; the others neither
$(GPIO_TOOLS): $(BUILD)/bin/%: $(BUILD)/obj/tools/%.o $(FWLIB) $(TOOLLIB) $(STATIC)
	@mkdir -p $(@D)
	$(CC) $(CFLAGS) $(LDFLAGS) -o $@ $< $(FWLIB) $(TOOLLIB) $(STATIC) $(LIB_LIBS) $(FW_LIBS)

$(BUILD)/bin/%: $(BUILD)/obj/tools/%.o $(TOOLLIB) $(STATIC)
	@mkdir -p $(@D)
	$(CC) $(CFLAGS) $(LDFLAGS) -o $@ $< $(TOOLLIB) $(STATIC) $(LIB_LIBS)

# ---- tests ------------------------------------------------------------------------------

# One Check runner for every suite: tests/check_<module>.c defines
# Suite *catacal_suite_<module>(void); the list is generated from the file names.
$(BUILD)/gen/suites.inc: $(TEST_SRC) Makefile
	@mkdir -p $(@D)
	printf 'SUITE(%s)\n' $(SUITES) > $@.tmp && mv $@.tmp $@

$(BUILD)/obj/tests/runner.o: $(BUILD)/gen/suites.inc

$(CHECKBIN): $(TEST_OBJ) $(TOOLLIB) $(FWLIB) $(STATIC)
	@mkdir -p $(@D)
	$(CC) $(CFLAGS) $(LDFLAGS) -o $@ $(TEST_OBJ) $(FWLIB) $(TOOLLIB) $(STATIC) $(LIB_LIBS) \
	  $(if $(FWLIB),$(FW_LIBS)) $(CHECK_LIBS)

check: all $(CHECKBIN)
	CK_TIMEOUT_MULTIPLIER=$${CK_TIMEOUT_MULTIPLIER:-1} $(CHECKBIN)
	@[ "$(NOGPIOD_CHECK)" = no ] || { echo tests/nogpiod.sh $(BUILD)/nogpiod; \
	  tests/nogpiod.sh $(BUILD)/nogpiod; }

# libcatacal and the tools not about GPIO on a machine without libgpiod (~35 s)
check-nogpiod:
	tests/nogpiod.sh $(BUILD)/nogpiod

SAN_FLAGS := -O1 -g -fsanitize=address,undefined -fno-omit-frame-pointer \
             -fno-sanitize-recover=all
asan:
	ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1 \
	CK_TIMEOUT_MULTIPLIER=4 $(MAKE) BUILD=$(ASAN_BUILD) CFLAGS="$(SAN_FLAGS)" \
	  LDFLAGS="-fsanitize=address,undefined" NOGPIOD_CHECK=no check

# ---- the firmware layer against libgpiod 2.x ------------------------------------------------
# Debian 13's libgpiod-dev and libgpiod3 (2.2), fetched once with apt-get into GPIOD2_DIR
# (tests/gpiod2-fetch.sh); the firmware layer, the two tools about GPIO and the Check
# runner are linked against it in $(BUILD)/gpiod2/. check-gpiod2 runs the gpio suite with
# them; check-vm runs both builds on a gpio-sim chip.

GPIOD2_DIR ?= build/trixie-gpiod
G2         := $(BUILD)/gpiod2
G2_PC      := $(GPIOD2_DIR)/pkgconfig/libgpiod.pc
G2_PKG      = PKG_CONFIG_PATH=$(GPIOD2_DIR)/pkgconfig $(PKG_CONFIG)
G2_FWLIB   := $(G2)/libcatacal-firmware.a
G2_FW_OBJ  := $(FW_COMMON:%.c=$(G2)/obj/%.o) $(G2)/obj/firmware/gpio_io_v2.o
G2_BINS    := $(GPIO_TOOL_NAMES:%=$(G2)/bin/%) $(G2)/check_catacal
g2_libs     = $$($(G2_PKG) --libs libgpiod) -Wl,-rpath,$$($(G2_PKG) --variable=libdir libgpiod) \
              -pthread

$(G2_PC):
	tests/gpiod2-fetch.sh $(GPIOD2_DIR)

$(G2)/obj/firmware/%.o: firmware/%.c $(G2_PC)
	@mkdir -p $(@D)
	$(CC) $(BASE_CFLAGS) $(HOST_CFLAGS) $$($(G2_PKG) --cflags libgpiod) \
	  $(CPPFLAGS) $(CFLAGS) -c $< -o $@

$(G2_FWLIB): $(G2_FW_OBJ)
	rm -f $@
	$(AR) rcs $@ $^

$(G2)/bin/%: $(BUILD)/obj/tools/%.o $(G2_FWLIB) $(TOOLLIB) $(STATIC)
	@mkdir -p $(@D)
	$(CC) $(CFLAGS) $(LDFLAGS) -o $@ $< $(G2_FWLIB) $(TOOLLIB) $(STATIC) $(LIB_LIBS) $(g2_libs)

$(G2)/check_catacal: $(TEST_OBJ) $(G2_FWLIB) $(TOOLLIB) $(STATIC)
	$(CC) $(CFLAGS) $(LDFLAGS) -o $@ $(TEST_OBJ) $(G2_FWLIB) $(TOOLLIB) $(STATIC) $(LIB_LIBS) \
	  $(g2_libs) $(CHECK_LIBS)

check-gpiod2: $(G2_BINS)
	@[ "$(GPIO)" = yes ] || { echo "check-gpiod2: the main build has no GPIO (GPIO=$(GPIO))"; exit 1; }
	@for b in $(G2_BINS); do readelf -d $$b | grep -q 'libgpiod\.so\.3' || \
	  { echo "check-gpiod2: $$b does not link libgpiod.so.3"; exit 1; }; done
	CATACAL_TEST_GPIOD_API=2 CATACAL_GPIO_TOOL=$(G2)/bin/catacal-gpio CK_RUN_SUITE=gpio \
	  CK_TIMEOUT_MULTIPLIER=$${CK_TIMEOUT_MULTIPLIER:-1} $(G2)/check_catacal

# ---- fuzzing (tests/fuzz/README.md) ---------------------------------------------------------
# tests/fuzz/fuzz_*.c hold one function per parser (tests/fuzz/fuzz.h). make check replays
# every corpus file through them (the "fuzz" suite, tests/check_fuzz.c, linked into the
# runner); make fuzz builds one libFuzzer binary per target with clang, ASan and UBSan
# (in $(FUZZ_BUILD)/fuzz/); make fuzz-run fuzzes each for FUZZ_SECONDS (tests/fuzz/run.sh).

FUZZ_TARGETS := pnm png jpeg pattern params points truth lut lut_crc config manifest detect
FUZZ_TARGETS += corners
FUZZ_SRC     := $(sort $(filter-out tests/fuzz/entry.c,$(wildcard tests/fuzz/*.c)))
FUZZ_OBJ     := $(FUZZ_SRC:%.c=$(BUILD)/obj/%.o)
# the runner's recipe expands TEST_OBJ when it runs, so the harnesses join it from here
TEST_OBJ     += $(FUZZ_OBJ)
$(CHECKBIN): $(FUZZ_OBJ)

FUZZ_CC      ?= clang
FUZZ_BUILD   ?= build-fuzz
FUZZ_SECONDS ?= 15
FUZZ_SAN     := -fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer
FUZZ_CFLAGS  := -O1 -g $(FUZZ_SAN) -fsanitize=fuzzer-no-link
# libFuzzer's runtime: Debian's clang ships it in libclang-rt-<version>-dev
TEST_DEPS_PKGS += clang libclang-rt-14-dev

.PHONY: fuzz fuzz-bins fuzz-run fuzz-clean
clean: fuzz-clean
fuzz-clean:
	rm -rf $(FUZZ_BUILD)

fuzz:
	$(MAKE) BUILD=$(FUZZ_BUILD) CC=$(FUZZ_CC) CFLAGS="$(FUZZ_CFLAGS)" LDFLAGS="$(FUZZ_SAN)" \
	  fuzz-bins

fuzz-bins: $(FUZZ_TARGETS:%=$(BUILD)/fuzz/fuzz-%)

$(BUILD)/fuzz/fuzz-%: tests/fuzz/entry.c $(FUZZ_OBJ) $(TOOLLIB) $(FWLIB) $(STATIC)
	@mkdir -p $(@D)
	$(CC) $(WARN) -Iinclude -Itests $(CPPFLAGS) $(CFLAGS) -DFUZZ_FN=fuzz_$(subst -,_,$*) \
	  -fsanitize=fuzzer $(LDFLAGS) -o $@ $< $(FUZZ_OBJ) $(FWLIB) $(TOOLLIB) $(STATIC) \
	  $(LIB_LIBS) $(FW_LIBS)

fuzz-run: fuzz
	tests/fuzz/run.sh $(FUZZ_BUILD) $(FUZZ_SECONDS) $(FUZZ_TARGETS)

# ---- stress: kill -9 and the goodness-of-fit verdict (tests/stress/) ---------------------
# kill -9 the writing tools at random moments, 100 times each: no torn output, no stray temp
# after the next run (tests/stress/kill9.sh); and the goodness-of-fit verdict on renders
kill9: tools
	sh tests/stress/kill9.sh $(BUILD) 100

fit-rates: tools
	sh tests/stress/fit_rates.sh $(BUILD) 8

# ---- the grabber against the kernel's own vivid driver, in a VM (tests/vm/run.sh) -------
# tests/vm/vm-<name>.c are helpers that run inside the guest (catacal-vm-<name>).

VM_SRC  := $(sort $(wildcard tests/vm/vm-*.c))
VM_BINS := $(VM_SRC:tests/vm/vm-%.c=$(BUILD)/vm/bin/catacal-vm-%)

$(BUILD)/vm/bin/catacal-vm-%: tests/vm/vm-%.c $(TOOLLIB) $(STATIC)
	@mkdir -p $(@D)
	$(CC) $(BASE_CFLAGS) $(TOOL_CFLAGS) $(CPPFLAGS) $(CFLAGS) $(LDFLAGS) -o $@ $< \
	  $(TOOLLIB) $(STATIC) $(LIB_LIBS)

# with the gpio cases on a gpio-sim chip, for both libgpiod builds (BUILD/ and BUILD/gpiod2/)
check-vm: all $(VM_BINS) $(if $(FWLIB),$(CHECKBIN) $(G2_BINS))
	tests/vm/run.sh $(BUILD)

# power cuts: qemu killed at random moments while catacal-robotd installs onto an ext4
# disk image, POWERCUT_CUTS times; every boot finds a complete set (tests/vm/powercut.sh)
POWERCUT_CUTS ?= 20
check-powercut: all $(VM_BINS)
	tests/vm/powercut.sh $(BUILD) $(POWERCUT_CUTS)

# ---- real images (third-party, outside the project; not part of make check) ------------
# catacal-planar beside cv2.omnidir and OCamCalib on the three OCamCalib sample sets,
# read in place from $(REALDATA) (skips with a message where it or OpenCV is absent)
REALDATA ?= ../shared/realdata
check-realdata: all
	@mkdir -p $(BUILD)/realdata
	$(PYTHON) tests/realdata/compare.py --realdata $(REALDATA) --build $(BUILD) \
	  --json $(BUILD)/realdata/compare.json

# ---- benchmarks ------------------------------------------------------------------------

$(BUILD)/bench/%: tests/bench/%.c $(TOOLLIB) $(STATIC)
	@mkdir -p $(@D)
	$(CC) $(BASE_CFLAGS) $(TOOL_CFLAGS) -Itests $(CPPFLAGS) $(CFLAGS) \
	  -DCATACAL_TOP='"$(CURDIR)"' $(LDFLAGS) -o $@ $< $(TOOLLIB) $(STATIC) $(LIB_LIBS)

# the real catadioptric images (third-party data, never copied into the project): read in
# place by bench_corners, skipped with a message when absent
REALDATA ?= ../shared/realdata
$(BUILD)/bench/bench_corners: CPPFLAGS += -DCATACAL_REALDATA='"$(abspath $(REALDATA))"'

# C++ benchmarks set catacal beside OpenCV (Debian's libopencv-dev)
CXX      ?= g++
CXXFLAGS ?= -O2 -g
OPENCV_CFLAGS = $(shell $(PKG_CONFIG) --cflags opencv4)
OPENCV_LIBS   = $(shell $(PKG_CONFIG) --libs opencv4)

$(BUILD)/bench/%: tests/bench/%.cpp $(TOOLLIB) $(STATIC)
	@mkdir -p $(@D)
	$(CXX) -std=c++17 -Wall -Wextra -Werror -Iinclude -Itests $(OPENCV_CFLAGS) $(CPPFLAGS) \
	  $(CXXFLAGS) $(LDFLAGS) -o $@ $< $(STATIC) $(LIB_LIBS) -Wl,--as-needed $(OPENCV_LIBS)

# the remap kernels and bench_remap's plain gathers are compared loop for loop: both sides
# get the same loop alignment, so neither gains from where its loop happens to start
REMAP_ALIGN := -falign-loops=32
$(BUILD)/obj/src/core/remap.o $(BUILD)/obj/src/core/remap_x86.o \
$(BUILD)/obj/src/core/remap_neon.o: CORE_CFLAGS += $(REMAP_ALIGN)
$(BUILD)/bench/bench_remap: CXXFLAGS += $(REMAP_ALIGN)

# instructions per output pixel of every remap kernel and its references (callgrind)
bench-ir: $(BUILD)/bench/bench_remap
	$(BUILD)/bench/bench_remap --ir

bench: all $(BENCHES)
	@for b in $(BENCHES); do echo "== $$b"; $$b || exit 1; echo; done

# the sweep of real cameras and targets at full size (make bench runs a small one):
# SWEEP_N scenes with every factor, SWEEP_M per factor alone
sweep: all $(BUILD)/bench/bench_sweep
	$(BUILD)/bench/bench_sweep $${SWEEP_N:-1000} $${SWEEP_M:-100}

# ---- formatting against .clang-format (tests/format.sh, clang-format 14) ---------------------
# make format-check fails where clang-format would change a line (FORMAT_FILES: the tracked C
# sources and headers by default); make format-count says how many; make format applies it.
.PHONY: format-check format-count format
FORMAT_FILES ?=
format-check:
	tests/format.sh check $(FORMAT_FILES)
format-count:
	tests/format.sh count $(FORMAT_FILES)
format:
	tests/format.sh apply $(FORMAT_FILES)

# ---- the ABI against the committed baseline (tests/abi/abi.sh, Debian's abigail-tools) -----

abi-check: $(BUILD)/libcatacal.so.$(VERSION)
	tests/abi/abi.sh check $<

abi-baseline: $(BUILD)/libcatacal.so.$(VERSION)
	tests/abi/abi.sh baseline $<

# ---- man pages: one per tool from its --help (help2man) plus docs/man/<tool>.h2m, and
# the hand-written catacal(7); make check-man formats each with man's warnings on ---------

MAN1 := $(TOOLS:$(BUILD)/bin/%=$(BUILD)/man/%.1)
MAN7 := docs/man/catacal.7

$(BUILD)/man/%.1: $(BUILD)/bin/% docs/man/%.h2m
	@mkdir -p $(@D)
	help2man --no-info --section=1 --source="catacal $(VERSION)" --manual="catacal" \
	  --include=docs/man/$*.h2m --output=$@.tmp $< && mv $@.tmp $@

man: $(MAN1)

check-man: man
	@for m in $(MAN1) $(MAN7); do \
	  w=$$(MANWIDTH=80 man --warnings=w -l $$m 2>&1 >/dev/null); \
	  [ -z "$$w" ] || { echo "check-man: $$m: $$w"; exit 1; }; \
	  n=$$(MANWIDTH=80 man -l $$m 2>/dev/null | wc -l); \
	  [ "$$n" -gt 20 ] || { echo "check-man: $$m formats to only $$n lines"; exit 1; }; \
	  echo "check-man: $$m: $$n lines, no warnings"; done

# ---- bundled samples (data/README.md) -------------------------------------------------

data: $(BUILD)/bin/catacal-render
	data/make-data.sh $(BUILD)/bin/catacal-render data

# ---- the main job on the bundled sample ------------------------------------------------

demo: all
	@mkdir -p $(BUILD)/demo
	$(BUILD)/bin/catacal-calib --pattern data/paper.pattern data/modern-640x480.pgm \
	  -o $(BUILD)/demo/modern.params -r $(BUILD)/demo/modern-report.txt \
	  -j $(BUILD)/demo/modern-report.json --overlay $(BUILD)/demo/modern-overlay.ppm \
	  --export-opencv $(BUILD)/demo/modern-opencv.yaml \
	  --export-kalibr $(BUILD)/demo/modern-kalibr.yaml
	@cat $(BUILD)/demo/modern-report.txt
	$(BUILD)/bin/catacal-lut $(BUILD)/demo/modern.params --view pano --height 360 \
	  --elev-min -58 --elev-max 16 -o $(BUILD)/demo/pano.lut
	$(BUILD)/bin/catacal-unwarp --params $(BUILD)/demo/modern.params $(BUILD)/demo/pano.lut \
	  data/modern-640x480.pgm -o $(BUILD)/demo/pano.pgm
	$(BUILD)/bin/catacal-lut $(BUILD)/demo/modern.params --view perspective --pitch -30 \
	  --fov 100 -o $(BUILD)/demo/perspective.lut
	$(BUILD)/bin/catacal-unwarp --params $(BUILD)/demo/modern.params \
	  $(BUILD)/demo/perspective.lut data/modern-640x480.pgm -o $(BUILD)/demo/perspective.pgm
	@echo "demo: outputs in $(BUILD)/demo/ (params, report, JSON, overlay, OpenCV and Kalibr YAML," \
	  "panorama and perspective tables and views)"

# ---- the core for a microcontroller (newlib's libm) ------------------------------------
# Default: Cortex-M7 with the double-precision FPU (the core computes in double; a
# Cortex-M4F builds too, CROSS_ARCH='-mcpu=cortex-m4 -mthumb -mfloat-abi=hard
# -mfpu=fpv4-sp-d16', but emulates double arithmetic in software).

CROSS      ?= arm-none-eabi-
CROSS_ARCH ?= -mcpu=cortex-m7 -mthumb -mfloat-abi=hard -mfpu=fpv5-d16
CROSS_DIR  := $(BUILD)/cortex-m
CROSS_OBJ  := $(CORE_SRC:src/core/%.c=$(CROSS_DIR)/%.o)

$(CROSS_DIR)/%.o: src/core/%.c
	@mkdir -p $(@D)
	$(CROSS)gcc $(WARN) -Os -ffunction-sections -fdata-sections $(CROSS_ARCH) \
	  $(CORE_CFLAGS) -Iinclude -c $< -o $@

$(CROSS_DIR)/libcatacal-core.a: $(CROSS_OBJ)
	rm -f $@
	$(CROSS)ar rcs $@ $^

cross: $(CROSS_DIR)/libcatacal-core.a

# ---- a freestanding example program for a Cortex-M7 (firmware/m7/): no OS, no malloc ------
# It detects the pattern in a compiled-in 320x240 frame, calibrates with the core's solvers,
# builds a panorama table and remaps the frame; the linker script limits RAM to 512 kB.
# check-m7 runs it in qemu-system-arm (mps2-an500, a Cortex-M7) and compares its results
# with the same program built for the host (firmware/README.md).

M7_DIR   := $(BUILD)/m7
M7_FRAME := data/paper-320x240.pgm
M7_SRC   := firmware/m7/main.c firmware/m7/startup.c
# $(call m7_qemu,ELF,OUTPUT): run ELF, its semihosting output into OUTPUT
m7_qemu = timeout 300 qemu-system-arm -M mps2-an500 -nographic -monitor none -serial none \
  -chardev file,id=sh,path=$(2) -semihosting-config enable=on,target=native,chardev=sh \
  -kernel $(1)

$(M7_DIR)/catacal-m7.elf: $(M7_SRC) firmware/m7/mps2-an500.ld $(CROSS_DIR)/libcatacal-core.a \
                          $(M7_FRAME)
	@mkdir -p $(@D)
	$(CROSS)gcc $(WARN) -Os -g -ffunction-sections -fdata-sections $(CROSS_ARCH) -Iinclude \
	  -DM7_FRAME='"$(M7_FRAME)"' --specs=nosys.specs -nostartfiles \
	  -T firmware/m7/mps2-an500.ld -Wl,--gc-sections -Wl,-Map=$(M7_DIR)/catacal-m7.map \
	  -o $@ $(M7_SRC) $(CROSS_DIR)/libcatacal-core.a -lm

$(M7_DIR)/catacal-m7-host: firmware/m7/main.c $(CORE_OBJ) $(M7_FRAME)
	@mkdir -p $(@D)
	$(CC) $(WARN) -Iinclude -DM7_HOST -DM7_FRAME='"$(M7_FRAME)"' $(CPPFLAGS) $(CFLAGS) \
	  $(LDFLAGS) -o $@ $< $(CORE_OBJ) -lm

firmware-m7: $(M7_DIR)/catacal-m7.elf $(M7_DIR)/catacal-m7-host
	@$(CROSS)size $(M7_DIR)/catacal-m7.elf

check-m7: firmware-m7
	$(M7_DIR)/catacal-m7-host > $(M7_DIR)/host.txt
	$(call m7_qemu,$(M7_DIR)/catacal-m7.elf,$(M7_DIR)/target.txt)
	@cat $(M7_DIR)/target.txt
	@grep -v 'LM iterations' $(M7_DIR)/host.txt > $(M7_DIR)/host.cmp
	@grep -v 'LM iterations\|^m7 target:' $(M7_DIR)/target.txt > $(M7_DIR)/target.cmp
	@cmp $(M7_DIR)/host.cmp $(M7_DIR)/target.cmp && \
	  echo "check-m7: the Cortex-M7 results equal the host's"

# the remap kernels for AArch64 under qemu-aarch64 (gcc-aarch64-linux-gnu, qemu-user): every
# variant against the C kernels, then each kernel's instructions per output pixel
cross-aarch64:
	@mkdir -p $(BUILD)/cross
	aarch64-linux-gnu-gcc -std=c99 -O2 -static -fno-math-errno $(WARN) -Iinclude \
	  src/core/remap.c src/core/remap_neon.c src/core/remap_x86.c src/core/lut.c \
	  src/core/model.c src/core/image.c src/core/rng.c src/core/error.c \
	  tests/cross/remap_variants.c -lm -o $(BUILD)/cross/remap_variants-aarch64
	qemu-aarch64 $(BUILD)/cross/remap_variants-aarch64 400
	tests/cross/count.sh $(BUILD)

# code size of the core objects, host and Cortex-M
size: lib cross
	@echo "core objects, $(shell $(CC) -dumpmachine) ($(CFLAGS)):"
	@size -t $(CORE_OBJ)
	@echo "core objects, $(CROSS_ARCH) (-Os):"
	@$(CROSS)size -t $(CROSS_OBJ)

# ---- dependencies, install -------------------------------------------------------------

# install the packages of $(1) that are missing (idempotent)
define apt_install
	@missing=$$(for p in $(1); do \
	  dpkg-query -W -f='$${Status}\n' $$p 2>/dev/null | grep -q 'ok installed' || echo $$p; \
	done); \
	if [ -n "$$missing" ]; then \
	  echo "make $@: installing" $$missing; \
	  $(SUDO) apt-get update -qq && \
	  DEBIAN_FRONTEND=noninteractive $(SUDO) apt-get install -y -qq --no-install-recommends \
	    $$missing >/dev/null || exit 1; \
	fi
endef

deps:
	$(call apt_install,$(DEPS_PKGS))

deps-test:
	$(call apt_install,$(DEPS_PKGS) $(TEST_DEPS_PKGS))

# the firmware layer and its headers (catacal/gpio.h, robotd.h, robotd_install.h) stay
# private: the tools about GPIO link them statically
INSTALL_HDRS := $(filter-out $(addprefix include/catacal/,gpio.h robotd.h robotd_install.h),\
                $(wildcard include/catacal/*.h))
# the daemon's unit and example configuration (with the installed paths; the configuration
# in SYSCONFDIR is installed only if none is there, and uninstalled only if unedited), the
# pattern file, the documentation
SYSCONFDIR ?= $(if $(filter /usr,$(PREFIX)),/etc,$(PREFIX)/etc)
DATADIR    ?= $(PREFIX)/share/catacal
DOCDIR     ?= $(PREFIX)/share/doc/catacal
# (systemd's own directory, lib/ whatever LIBDIR is)
UNITDIR    ?= $(PREFIX)/lib/systemd/system
INSTALL_DATA := data/paper.pattern
INSTALL_DOCS := README.md LICENSE docs/MANUAL.md docs/DESIGN.md docs/RESULTS.md

# made at every install (PREFIX and the other directories may differ from the last time)
.PHONY: install-paths
$(BUILD)/etc/robotd.conf: firmware/robotd.conf.example install-paths
	@mkdir -p $(@D)
	sed -e 's|^pattern = paper.pattern |pattern = $(DATADIR)/paper.pattern |' $< > $@.tmp && \
	  grep -q '^pattern = $(DATADIR)/paper.pattern ' $@.tmp && mv $@.tmp $@

$(BUILD)/etc/catacal-robotd.service: firmware/catacal-robotd.service install-paths
	@mkdir -p $(@D)
	sed -e 's|/usr/local/bin/|$(BINDIR)/|g; s|/etc/catacal/|$(SYSCONFDIR)/catacal/|g' $< > $@
install: all man $(if $(FWLIB),$(BUILD)/etc/robotd.conf $(BUILD)/etc/catacal-robotd.service)
	install -d $(DESTDIR)$(INCDIR)/catacal $(DESTDIR)$(LIBDIR)/pkgconfig $(DESTDIR)$(BINDIR)
	install -m 644 include/catacal.h $(DESTDIR)$(INCDIR)/
	install -m 644 $(INSTALL_HDRS) $(DESTDIR)$(INCDIR)/catacal/
	install -m 644 $(STATIC) $(DESTDIR)$(LIBDIR)/
	install -m 755 $(SHARED) $(DESTDIR)$(LIBDIR)/
	ln -sf libcatacal.so.$(VERSION) $(DESTDIR)$(LIBDIR)/libcatacal.so.$(SOVERSION)
	ln -sf libcatacal.so.$(SOVERSION) $(DESTDIR)$(LIBDIR)/libcatacal.so
	$(call pc_text,$(PREFIX)) > $(DESTDIR)$(LIBDIR)/pkgconfig/catacal.pc
	install -m 755 $(TOOLS) $(DESTDIR)$(BINDIR)/
	install -d $(DESTDIR)$(MANDIR)/man1 $(DESTDIR)$(MANDIR)/man7
	install -m 644 $(MAN1) $(DESTDIR)$(MANDIR)/man1/
	install -m 644 $(MAN7) $(DESTDIR)$(MANDIR)/man7/
	install -d $(DESTDIR)$(DATADIR) $(DESTDIR)$(DOCDIR)
	install -m 644 $(INSTALL_DATA) $(DESTDIR)$(DATADIR)/
	install -m 644 $(INSTALL_DOCS) $(DESTDIR)$(DOCDIR)/
	install -m 644 firmware/README.md $(DESTDIR)$(DOCDIR)/robotd.md
ifneq ($(FWLIB),)
	install -d $(DESTDIR)$(UNITDIR) $(DESTDIR)$(SYSCONFDIR)/catacal
	install -m 644 $(BUILD)/etc/catacal-robotd.service $(DESTDIR)$(UNITDIR)/
	install -m 644 $(BUILD)/etc/robotd.conf $(DESTDIR)$(DATADIR)/robotd.conf.example
	@if [ -e $(DESTDIR)$(SYSCONFDIR)/catacal/robotd.conf ]; then \
	  echo "install: $(DESTDIR)$(SYSCONFDIR)/catacal/robotd.conf exists: kept (the example" \
	    "is $(DATADIR)/robotd.conf.example)"; \
	else install -m 644 $(BUILD)/etc/robotd.conf $(DESTDIR)$(SYSCONFDIR)/catacal/; fi
endif

uninstall: $(if $(FWLIB),$(BUILD)/etc/robotd.conf)
	rm -f $(addprefix $(DESTDIR)$(INCDIR)/catacal/,$(notdir $(INSTALL_HDRS))) \
	  $(DESTDIR)$(INCDIR)/catacal.h
	rm -f $(addprefix $(DESTDIR)$(DATADIR)/,$(notdir $(INSTALL_DATA)) robotd.conf.example)
	rm -f $(addprefix $(DESTDIR)$(DOCDIR)/,$(notdir $(INSTALL_DOCS)) robotd.md)
	rm -f $(DESTDIR)$(UNITDIR)/catacal-robotd.service
	@# the configuration only as installed: an edited one is the user's
	@c=$(DESTDIR)$(SYSCONFDIR)/catacal/robotd.conf; if [ -e $$c ]; then \
	  if [ -f $(BUILD)/etc/robotd.conf ] && cmp -s $(BUILD)/etc/robotd.conf $$c; then \
	    echo rm -f $$c; rm -f $$c; else echo "uninstall: $$c was edited: kept"; fi; fi
	-rmdir $(DESTDIR)$(INCDIR)/catacal $(DESTDIR)$(DATADIR) $(DESTDIR)$(DOCDIR) \
	  $(DESTDIR)$(SYSCONFDIR)/catacal 2>/dev/null
	rm -f $(DESTDIR)$(LIBDIR)/libcatacal.* $(DESTDIR)$(LIBDIR)/pkgconfig/catacal.pc
	rm -f $(DESTDIR)$(LIBDIR)/libcatacal-firmware.a # installed by 0.1.0 before it went private
	rm -f $(addprefix $(DESTDIR)$(BINDIR)/,$(notdir $(TOOLS)) $(GPIO_TOOL_NAMES))
	rm -f $(addprefix $(DESTDIR)$(MANDIR)/man1/,$(notdir $(MAN1)) $(GPIO_TOOL_NAMES:%=%.1))
	rm -f $(DESTDIR)$(MANDIR)/man7/catacal.7

clean:
	rm -rf $(BUILD) $(ASAN_BUILD)

-include $(shell find $(BUILD)/obj $(G2)/obj -name '*.d' 2>/dev/null)
