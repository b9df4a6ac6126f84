# rrr-runtime - top-level build. See README.md, or `make help` for the targets and options.
# Every Debian package a target needs is in tools/debian-packages.txt (tools/deps.sh reads it);
# every Python wheel in tools/requirements*.txt (tools/venv.sh, from the .wheelhouse).

REAL ?= double
SAN ?= 0
# Every output goes under B (build/): B/ (double), B/float, B/fixed, each under B/san with SAN=1;
# B/cross, B/cross-m3, B/fuzz, B/coverage, B/wheel, B/run, B/bench.
B := build
SAN_DIR := $(if $(filter 1,$(SAN)),/san,)
# a variant's build folder: $(call variant,double|float|fixed)
variant = $(B)$(SAN_DIR)$(if $(filter double,$(1)),,/$(1))
ifeq ($(filter $(REAL),double float fixed),$(REAL))
BUILD ?= $(call variant,$(REAL))
else
$(error REAL must be double, float or fixed, not '$(REAL)')
endif

ifeq ($(V),1)
Q :=
else
Q := @
endif

CC ?= cc
PYTHON ?= python3
VENV := .venv
VPY := $(VENV)/bin/python

REAL_DEF := $(if $(filter float,$(REAL)),-DRRR_REAL_FLOAT,)$(if $(filter fixed,$(REAL)),-DRRR_REAL_FIXED,)
OPT ?= -O2
BASE_CFLAGS := -std=c11 $(OPT) -g -Wall -Wextra -Werror -MMD -MP $(REAL_DEF) -D_DEFAULT_SOURCE
# The portable control core is held to stricter warnings.
FW_CFLAGS := $(BASE_CFLAGS) -Wconversion -Wshadow -Wdouble-promotion
HOST_CFLAGS := $(BASE_CFLAGS) -Wshadow
# In fixed point a double assigned to a real_t would truncate silently: host code converts
# with rr_from_double() / rr_to_double(), and the compiler checks it.
ifeq ($(REAL),fixed)
HOST_CFLAGS += -Wfloat-conversion
endif
INC := -I. -Ifirmware -Ihal -Isim_hal -Isim -Ihost -Iapps
# The board (make cross BOARD=..., the register simulation): a folder of firmware/boards with its
# description (board.c), linker script and board.mk; the F4 platform's code is firmware/platform/stm32f4.
BOARD ?= stm32f405
BOARD_DIR := firmware/boards/$(BOARD)
PLATFORM_DIR := firmware/platform/stm32f4
BOARDS := $(patsubst firmware/boards/%/board.mk,%,$(wildcard firmware/boards/*/board.mk))
$(if $(wildcard $(BOARD_DIR)/board.mk),,$(error BOARD=$(BOARD): no such board (one of: $(BOARDS))))
include $(BOARD_DIR)/board.mk
YAML_LIBS = $(shell pkg-config --libs yaml-0.1 2>/dev/null || echo -lyaml)
LDLIBS := -lm $(YAML_LIBS)
# SAN=1: AddressSanitizer and UndefinedBehaviorSanitizer on every host object, errors fatal
# (float-cast-overflow too, which -fsanitize=undefined leaves out in GCC: a float converted to
# an integer that cannot hold it)
ifeq ($(SAN),1)
SAN_FLAGS := -fsanitize=address,undefined,float-cast-overflow -fno-sanitize-recover=all -fno-omit-frame-pointer
BASE_CFLAGS += $(SAN_FLAGS)
FW_CFLAGS += $(SAN_FLAGS)
LDLIBS += $(SAN_FLAGS)
endif

# A user-facing target first checks its Debian packages (installs them online, names them
# offline) and, where it runs the Python tools, the .venv.
ENSURE = $(Q)sh tools/deps.sh ensure
VENV_OK = $(Q)PYTHON=$(PYTHON) VENV=$(VENV) sh tools/venv.sh check

# The portable core: firmware/'s layer folders, lowest first; each includes only itself, the
# folders before it and hal/ (make check-portable; firmware/README.md)
FW_LAYERS := num robot estimation control runtime io
FW_SRC := $(wildcard $(FW_LAYERS:%=firmware/%/*.c))
# the simulation: the plant and the simulated HAL (sim_hal/), and the closed-loop run of the
# runtime with its fault specs, the record of its faults and the robot file's reader (sim/),
# shared by the programs and tests
SIM_SRC := $(wildcard sim_hal/*.c) $(wildcard sim/*.c)
FW_OBJ := $(FW_SRC:%.c=$(BUILD)/obj/%.o)
SIM_OBJ := $(SIM_SRC:%.c=$(BUILD)/obj/%.o)
# The robot the build is for (robots/README.md): apps/robot_gen.c turns the file into C at build
# time, the firmware's const model (firmware/robot/model.h, rrr_model_built) and the plant the host
# programs simulate by default; the firmware never parses. The generator is always the double
# build's (every digit of the file). A change of ROBOT= alone rebuilds (build/gen/robot.path).
ROBOT ?= robots/paper.yaml
ROBOT_GEN := $(B)/robot-gen
ROBOT_DIR := $(BUILD)/gen
ROBOT_C := $(ROBOT_DIR)/robot_model.c
PLANT_C := $(ROBOT_DIR)/robot_plant.c
ROBOT_O := $(BUILD)/obj/gen/robot_model.o
PLANT_O := $(BUILD)/obj/gen/robot_plant.o
$(shell mkdir -p $(ROBOT_DIR) && [ "$$(cat $(ROBOT_DIR)/robot.path 2>/dev/null)" = "$(ROBOT)" ] || \
  printf '%s\n' "$(ROBOT)" > $(ROBOT_DIR)/robot.path)
# the host's LCM and real-time side (host/lcm_io.c, rt.c: libhost.a); host/ also holds the
# programs' edges, their serial ports and LCM log reading (cli.c, serial_port.c, lcm_log.c),
# linked by the programs that use them
HOST_SRC := host/lcm_io.c host/rt.c
HOST_OBJ := $(HOST_SRC:%.c=$(BUILD)/obj/%.o)
LCMTYPES := $(wildcard lcmtypes/*.lcm)
GEN := $(BUILD)/lcmgen
GEN_C := $(LCMTYPES:lcmtypes/%.lcm=$(GEN)/c/%.c)
GEN_OBJ := $(LCMTYPES:lcmtypes/%.lcm=$(BUILD)/obj/lcmgen/%.o)
TYPES_JAR := $(GEN)/rrr_types.jar
LCM_CFLAGS = $(shell pkg-config --cflags lcm 2>/dev/null)
LCM_LIBS = $(shell pkg-config --libs lcm libsodium 2>/dev/null || echo -llcm -lsodium)
TEST_SRC := $(wildcard tests/test_*.c)
TEST_BIN := $(TEST_SRC:tests/%.c=$(BUILD)/tests/%)
APPS := $(BUILD)/rrr-kin $(BUILD)/rrr-sim $(BUILD)/rrr-hil-board $(BUILD)/rrr-hil-plant $(BUILD)/rrr-bench
# the F405 board's HAL on the register simulation (the board builds with float or double, not fixed)
APPS += $(if $(filter fixed,$(REAL)),,$(BUILD)/rrr-board-sim)

CMOCKA_CFLAGS = $(shell pkg-config --cflags cmocka 2>/dev/null)
CMOCKA_LIBS = $(shell pkg-config --libs cmocka 2>/dev/null || echo -lcmocka)

# A target calls $(MAKE) again for two reasons only: after $(ENSURE), so that the packages it
# needs are installed before any of its prerequisites is built (a prerequisite would be built
# first), and to build another variant (REAL=, SAN=, FUZZ_TIME=, BUILD=), whose variables differ.
# Goals of one variant go in one call, built in the order given.
.SECONDARY:
.PHONY: robustness all apps help test test-san test-c test-fixed cross-m3 qemu-test-m3 qemu-run test-py run live spy types-jar cross \
  qemu-test check-portable bench lint test-memcheck fuzz deps deps-apt deps-venv clean wheel test-deps \
  lcmtypes-py check-lcmtypes coverage debug-qemu flash flash-dfu check-flash board-image prove test-targets check-docs
all:
	$(ENSURE) build
	$(Q)$(MAKE) --no-print-directory apps
apps: $(APPS)

help:
	@echo "make [target] [REAL=double|float|fixed] [SAN=1] [V=1]   (docs/user-guide.md: the targets)"
	@echo "Set-up:"
	@echo "  make deps       once, with network: every Debian package any target needs"
	@echo "                  (tools/debian-packages.txt), the wheelhouse and .venv; then all is offline"
	@echo "  make deps-apt   the Debian packages alone (tools/deps.sh)"
	@echo "  make deps-venv  the wheelhouse and .venv alone (tools/venv.sh)"
	@echo "Build and run:"
	@echo "  make            host build into build/ (REAL=float: build/float/, REAL=fixed: build/fixed/)"
	@echo "  make run        the paper's PD and PID scenarios: LCM file:// logs, CSVs, plots in build/run/"
	@echo "  make live       a scenario in real time on LCM's default udpm URL (LIVE_SCENARIO=pid,"
	@echo "                  LIVE_DURATION=60, 0: until Ctrl-C; LIVE_OPTS: more rrr-sim options)"
	@echo "  make spy        lcm-spy with the project's types (SPY_URL)"
	@echo "  make types-jar  the LCM types as a Java jar for lcm-spy (build/lcmgen/rrr_types.jar)"
	@echo "  make wheel      the rrr-tools wheel in build/wheel/ (for any machine with pip)"
	@echo "  make lcmtypes-py  regenerate the Python LCM types in tools/rrr_tools/rrr/ after a change of lcmtypes/"
	@echo "  make bench      tick cost, plant speed, image size: a table and build/bench/results.json"
	@echo "  make robustness both laws on plants off the model (masses, drive, lengths): a table"
	@echo "Cross and board:"
	@echo "  make cross      Cortex-M4F images: QEMU's and every board's (build/cross*/), sizes, stacks;"
	@echo "                  BOARD=$(BOARDS) selects the board elsewhere"
	@echo "  make board-image  one board's image (BOARD=), its size and worst-case stack"
	@echo "  make cross-m3   the Cortex-M3 fixed-point image for QEMU's mps2-an385 (build/cross-m3/)"
	@echo "  make qemu-run   the QEMU image run in QEMU (the PD step and a circle, about 3 s); it ends by itself"
	@echo "  make qemu-test  the images in QEMU against the host build, and the GDB path (part of make test)"
	@echo "  make qemu-test-m3  the M3 fixed-point image in QEMU against the host REAL=fixed build"
	@echo "  make debug-qemu the QEMU image halted at reset, gdb-multiarch attached (GDB_PORT, default 3333)"
	@echo "  make flash      the board image through an ST-LINK (OpenOCD: program, verify, reset; OPENOCD_CFG)"
	@echo "  make flash-dfu  the board image through the F405's USB DFU bootloader (dfu-util; BOOT0 high)"
	@echo "                  (make -n flash, make -n flash-dfu: the exact commands, nothing run)"
	@echo "  make check-flash  both flashing paths checked without a board (part of make test)"
	@echo "Tests (make test runs them all, about 25 min):"
	@echo "  make test       the whole suite (what .ci/run runs)"
	@echo "  make test-c     the C suites and the CLI checks of one build (REAL=double|float)"
	@echo "  make test-fixed the suites of the fixed-point build and its loop against double (REAL=fixed)"
	@echo "  make test-py    the pytest suites (tests/system, tools/tests)"
	@echo "  make test-san   the C suites under ASan and UBSan, in double, float and fixed"
	@echo "  make test-memcheck  rrr-sim under valgrind memcheck"
	@echo "  make test-deps  nothing installs outside the dependency lists"
	@echo "  make test-targets  every target listed here is built, run or dry-run by make test"
	@echo "  make check-portable  firmware/ and hal/ name no board, OS or host header"
	@echo "  make check-lcmtypes  the Python LCM types match lcmtypes/"
	@echo "  make check-docs every shell command in the docs run, dry-run or marked shown (tools/docs_check.py)"
	@echo "  make lint       cppcheck, clang-tidy, the names, each C file's opening line, the format (part of make test)"
	@echo "  make prove      Frama-C Eva on tests/prove/ (the whole tick with commands, any HAL answer, fixed and float; the link): no run-time error (part of make test)"
	@echo "  make fuzz       libFuzzer on the link and command decoders and the file readers (FUZZ_TIME s each)"
	@echo "  make coverage   line and branch coverage of firmware/, hal/, sim_hal/ from the C suites (gcovr)"
	@echo "  make clean      remove build/ (.venv and .wheelhouse stay)"
	@echo "Options: REAL (numeric type of the control path), SAN=1 (ASan+UBSan), V=1 (verbose),"
	@echo "  RRR_OFFLINE=1 (never fetch: a missing package is an error that names it)"

# --- dependencies: one list each (Debian: tools/debian-packages.txt; Python: tools/requirements*.txt)
deps: deps-apt deps-venv

deps-apt:
	$(ENSURE) build run test bench live spy lint fuzz cross cross-m3 qemu-test wheel coverage debug-qemu flash flash-dfu prove
	@echo "Debian packages: all present"

deps-venv:
	$(Q)PYTHON=$(PYTHON) VENV=$(VENV) sh tools/venv.sh fetch
	$(Q)PYTHON=$(PYTHON) VENV=$(VENV) sh tools/venv.sh install
	@echo "Python: $(VENV) installed from .wheelhouse"

# --- tests ------------------------------------------------------------------
# the whole C suite (double, float and fixed) and the CLI checks under the sanitizers
test-san:
	$(Q)$(MAKE) --no-print-directory SAN=1 test-c
	$(Q)$(MAKE) --no-print-directory SAN=1 REAL=float test-c
	$(Q)$(MAKE) --no-print-directory SAN=1 REAL=fixed test-fixed

ifeq ($(SAN),1)
test:
	$(ENSURE) test
	$(Q)$(MAKE) --no-print-directory test-san
else
test:
	$(ENSURE) test
	$(VENV_OK)
	$(Q)$(MAKE) --no-print-directory check-portable test-deps check-lcmtypes wheel test-c
	$(Q)$(MAKE) --no-print-directory REAL=float test-c
	$(Q)$(MAKE) --no-print-directory REAL=fixed test-fixed
	$(Q)$(MAKE) --no-print-directory test-py qemu-test check-flash test-san test-memcheck lint prove
	$(Q)$(MAKE) --no-print-directory fuzz FUZZ_TIME=5
	$(Q)$(MAKE) --no-print-directory test-targets check-docs
endif

# --- the target families, one fragment each ------------------------------------
include mk/host.mk mk/test.mk mk/run.mk mk/cross.mk mk/fuzz.mk mk/checks.mk

clean:
	rm -rf $(B)

# the compilers' dependency files (-MMD), at every depth the object trees have
-include $(foreach d,$(BUILD)/obj $(XB)/obj $(XB3)/obj,$(wildcard $(d)/*/*.d $(d)/*/*/*.d $(d)/*/*/*/*.d))
