# rrr-runtime - top-level build. See README.md, or `make help` for the targets and options.
# Every Debian package a target needs is in tools/debian-packages.txt (tools/deps.sh reads it);
# every Python wheel in tools/requirements*.txt (tools/venv.sh, from the .wheelhouse).

REAL ?= double
SAN ?= 0
SAN_DIR := $(if $(filter 1,$(SAN)),/san,)
ifeq ($(REAL),double)
BUILD ?= build$(SAN_DIR)
else ifeq ($(REAL),float)
BUILD ?= build$(SAN_DIR)/float
else ifeq ($(REAL),fixed)
BUILD ?= build$(SAN_DIR)/fixed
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
INC := -I. -Ifirmware -Ihal -Isim_hal -Iapps
LDLIBS := -lm
# SAN=1: AddressSanitizer and UndefinedBehaviorSanitizer on every host object, errors fatal
ifeq ($(SAN),1)
SAN_FLAGS := -fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer
BASE_CFLAGS += $(SAN_FLAGS)
LDLIBS += $(SAN_FLAGS)
endif

# A user-facing target first checks its Debian packages (installs them online, names them
# offline) and, where it runs the Python tools, the .venv.
ENSURE = $(Q)sh tools/deps.sh ensure
VENV_OK = $(Q)PYTHON=$(PYTHON) VENV=$(VENV) sh tools/venv.sh check

FW_SRC := $(wildcard firmware/*.c)
# the simulation: the plant and the simulated HAL (sim_hal/), and the closed-loop run of the
# runtime with its fault specs (apps/scenario.c, fault_spec.c), shared by the programs and tests
SIM_SRC := $(wildcard sim_hal/*.c) apps/scenario.c apps/fault_spec.c
FW_OBJ := $(FW_SRC:%.c=$(BUILD)/obj/%.o)
SIM_OBJ := $(SIM_SRC:%.c=$(BUILD)/obj/%.o)
HOST_SRC := $(wildcard host/*.c)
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

CMOCKA_CFLAGS = $(shell pkg-config --cflags cmocka 2>/dev/null)
CMOCKA_LIBS = $(shell pkg-config --libs cmocka 2>/dev/null || echo -lcmocka)

.SECONDARY:
.PHONY: all apps help test test-san test-c test-fixed cross-m3 qemu-test-m3 test-py run live spy types-jar cross \
  qemu-test check-portable bench lint test-memcheck fuzz deps deps-apt deps-venv clean wheel test-deps \
  lcmtypes-py check-lcmtypes coverage
all:
	$(ENSURE) build
	$(Q)$(MAKE) --no-print-directory apps
apps: $(APPS)

help:
	@echo "make [target] [REAL=double|float|fixed] [V=1]"
	@echo "  make deps       once, with network: every Debian package any target needs"
	@echo "                  (tools/debian-packages.txt), the wheelhouse and .venv; then all is offline"
	@echo "  make            host build into build/ (REAL=float: build/float/, REAL=fixed: build/fixed/)"
	@echo "  make run        the paper's PD and PID scenarios: LCM file:// logs, CSVs, plots in build/run/"
	@echo "  make test       the whole suite (what .ci/run runs)"
	@echo "  make bench      tick cost, plant speed, image size: a table and build/bench/results.json"
	@echo "  make live       a scenario in real time on LCM's default udpm URL (LIVE_SCENARIO, LIVE_DURATION)"
	@echo "  make spy        lcm-spy with the project's types (SPY_URL)"
	@echo "  make wheel      the rrr-tools wheel in build/wheel/ (for any machine with pip)"
	@echo "  make cross      Cortex-M4F images (build/cross/), sizes;  make cross-m3: Cortex-M3 fixed point"
	@echo "  make qemu-test  the images in QEMU against the host build (part of make test)"
	@echo "  make lint       cppcheck and clang-tidy on firmware/ and the boards (part of make test)"
	@echo "  make fuzz       libFuzzer on the link and command decoders and the file readers (FUZZ_TIME s each)"
	@echo "  make coverage   line and branch coverage of firmware/, hal/, sim_hal/ from the C suites (gcovr)"
	@echo "  make clean      remove build/ (.venv and .wheelhouse stay)"
	@echo "Options: REAL (numeric type of the control path), SAN=1 (ASan+UBSan), V=1 (verbose),"
	@echo "  RRR_OFFLINE=1 (never fetch: a missing package is an error that names it)"

$(BUILD)/obj/firmware/%.o: firmware/%.c
	@mkdir -p $(dir $@)
	@$(if $(Q),echo "  CC(fw)  $<")
	$(Q)$(CC) $(FW_CFLAGS) -Ifirmware -Ihal -c $< -o $@

$(patsubst apps/%.c,$(BUILD)/obj/apps/%.o,$(wildcard apps/*.c)): $(GEN)/.stamp
$(BUILD)/obj/apps/%.o: HOST_CFLAGS += $(LCM_CFLAGS) -Ihost -I$(GEN)/c -Iapps

$(BUILD)/obj/%.o: %.c
	@mkdir -p $(dir $@)
	@$(if $(Q),echo "  CC      $<")
	$(Q)$(CC) $(HOST_CFLAGS) $(INC) -c $< -o $@

$(BUILD)/libfw.a: $(FW_OBJ)
	$(Q)mkdir -p $(dir $@) && rm -f $@ && ar rcs $@ $^

$(BUILD)/libsim.a: $(SIM_OBJ)
	$(Q)mkdir -p $(dir $@) && rm -f $@ && ar rcs $@ $^

$(BUILD)/rrr-kin: $(BUILD)/obj/apps/rrr_kin.o $(BUILD)/libfw.a
	@$(if $(Q),echo "  LD      $@")
	$(Q)$(CC) $^ -o $@ $(LDLIBS)

SIM_APP_OBJ := $(patsubst %.c,$(BUILD)/obj/%.o,apps/rrr_sim.c apps/sim_args.c apps/sim_lcm.c apps/sim_replay.c apps/sim_csv.c \
  apps/cli.c apps/lcm_log.c \
  apps/replay_hal.c)
$(BUILD)/rrr-sim: $(SIM_APP_OBJ) $(BUILD)/libhost.a $(BUILD)/liblcmtypes.a $(BUILD)/libsim.a $(BUILD)/libfw.a
	@$(if $(Q),echo "  LD      $@")
	$(Q)$(CC) $^ -o $@ $(LCM_LIBS) -lpthread $(LDLIBS)

$(BUILD)/rrr-bench: $(BUILD)/obj/apps/rrr_bench.o $(BUILD)/obj/apps/replay_hal.o $(BUILD)/libsim.a $(BUILD)/libfw.a
	@$(if $(Q),echo "  LD      $@")
	$(Q)$(CC) $^ -o $@ $(LDLIBS)

HIL_COMMON := $(patsubst %.c,$(BUILD)/obj/%.o,apps/sim_args.c apps/serial_port.c apps/cli.c)
$(BUILD)/rrr-hil-board: $(BUILD)/obj/apps/rrr_hil_board.o $(HIL_COMMON) $(BUILD)/libsim.a $(BUILD)/libfw.a
	@$(if $(Q),echo "  LD      $@")
	$(Q)$(CC) $^ -o $@ $(LDLIBS)

$(BUILD)/rrr-hil-plant: $(BUILD)/obj/apps/rrr_hil_plant.o $(HIL_COMMON) $(BUILD)/obj/apps/sim_csv.o \
  $(BUILD)/obj/apps/sim_lcm.o $(BUILD)/libhost.a \
  $(BUILD)/liblcmtypes.a $(BUILD)/libsim.a $(BUILD)/libfw.a
	@$(if $(Q),echo "  LD      $@")
	$(Q)$(CC) $^ -o $@ $(LCM_LIBS) -lpthread $(LDLIBS)

# --- LCM message contract: C, Python and Java from lcmtypes/ at build time ---
$(GEN)/.stamp: $(LCMTYPES)
	@mkdir -p $(GEN)/c $(GEN)/java
	@$(if $(Q),echo "  LCMGEN  $(LCMTYPES)")
	$(Q)lcm-gen -c --c-cpath $(GEN)/c --c-hpath $(GEN)/c $(LCMTYPES)
	$(Q)lcm-gen -j --jpath $(GEN)/java $(LCMTYPES)
	@touch $@

# The Python types are kept in the package (so it installs without lcm-gen): regenerate them
# after a change of lcmtypes/; make test fails while they differ.
lcmtypes-py:
	$(Q)rm -rf tools/rrr_tools/rrr && lcm-gen -p --ppath tools/rrr_tools $(LCMTYPES)
check-lcmtypes:
	$(Q)d=$$(mktemp -d) && lcm-gen -p --ppath $$d $(LCMTYPES) >/dev/null && \
	  if diff -r $$d/rrr tools/rrr_tools/rrr -x __pycache__ > $$d/diff; then echo "lcmtypes: tools/rrr_tools/rrr matches lcmtypes/"; rm -rf $$d; \
	  else cat $$d/diff; echo "lcmtypes: tools/rrr_tools/rrr differs from lcmtypes/: run make lcmtypes-py"; rm -rf $$d; exit 1; fi

# The tools' wheel, built offline (setuptools from the wheelhouse) from a copy of the package,
# so nothing is left in tools/ and no stale file slips in. For any machine with pip.
wheel:
	$(ENSURE) wheel
	$(VENV_OK)
	$(Q)rm -rf build/wheel build/wheel-src && mkdir -p build/wheel-src && \
	  cp -r tools/pyproject.toml tools/README.md tools/rrr_tools build/wheel-src/ && \
	  find build/wheel-src -name __pycache__ -prune -exec rm -rf {} + && \
	  $(VPY) -m pip wheel -q --disable-pip-version-check --no-deps --no-build-isolation -w build/wheel build/wheel-src
	@ls build/wheel/*.whl

$(GEN_C): $(GEN)/.stamp
	@true

# generated code is kept out of the project's strict warning set
$(BUILD)/obj/lcmgen/%.o: $(GEN)/c/%.c
	@mkdir -p $(dir $@)
	$(Q)$(CC) -std=c11 -O2 -g -Wall -Wextra -Werror -Wno-unused-parameter $(if $(filter 1,$(SAN)),$(SAN_FLAGS)) $(LCM_CFLAGS) -I$(GEN)/c -c $< -o $@

$(BUILD)/liblcmtypes.a: $(GEN_OBJ)
	$(Q)mkdir -p $(dir $@) && rm -f $@ && ar rcs $@ $^

$(BUILD)/obj/host/%.o: host/%.c $(GEN)/.stamp
	@mkdir -p $(dir $@)
	@$(if $(Q),echo "  CC      $<")
	$(Q)$(CC) $(HOST_CFLAGS) $(LCM_CFLAGS) $(INC) -Ihost -I$(GEN)/c -c $< -o $@

$(BUILD)/libhost.a: $(HOST_OBJ)
	$(Q)mkdir -p $(dir $@) && rm -f $@ && ar rcs $@ $^

$(TYPES_JAR): $(GEN)/.stamp
	@mkdir -p $(GEN)/classes
	$(Q)javac -nowarn -cp /usr/share/java/lcm.jar -d $(GEN)/classes $$(find $(GEN)/java -name '*.java')
	$(Q)jar cf $@ -C $(GEN)/classes .

$(BUILD)/obj/tests/%.o: tests/%.c
	@mkdir -p $(dir $@)
	@$(if $(Q),echo "  CC(t)   $<")
	$(Q)$(CC) $(HOST_CFLAGS) $(CMOCKA_CFLAGS) $(INC) -Itests -c $< -o $@

# the host LCM layer's own suite links LCM and libsodium
$(BUILD)/obj/tests/test_lcm_io.o $(BUILD)/obj/tests/test_contract.o: $(GEN)/.stamp
$(BUILD)/obj/tests/test_contract.o: HOST_CFLAGS += -I$(GEN)/c
$(BUILD)/obj/tests/test_lcm_io.o: HOST_CFLAGS += $(LCM_CFLAGS) -Ihost -I$(GEN)/c -D_DEFAULT_SOURCE
$(BUILD)/tests/test_lcm_io: $(BUILD)/obj/tests/test_lcm_io.o $(BUILD)/obj/tests/support.o $(BUILD)/libhost.a \
  $(BUILD)/liblcmtypes.a $(BUILD)/libfw.a
	@mkdir -p $(dir $@)
	@$(if $(Q),echo "  LD      $@")
	$(Q)$(CC) $^ -o $@ $(CMOCKA_LIBS) $(LCM_LIBS) -lpthread $(LDLIBS)

$(BUILD)/obj/tests/test_fixed.o: HOST_CFLAGS += -Itests/reference
$(BUILD)/tests/test_fixed: $(BUILD)/obj/tests/reference/fixed.o
$(BUILD)/tests/%: $(BUILD)/obj/tests/%.o $(BUILD)/obj/tests/support.o $(BUILD)/libsim.a $(BUILD)/libfw.a
	@mkdir -p $(dir $@)
	@$(if $(Q),echo "  LD      $@")
	$(Q)$(CC) $^ -o $@ $(CMOCKA_LIBS) $(LDLIBS)

# --- dependencies: one list each (Debian: tools/debian-packages.txt; Python: tools/requirements*.txt)
deps: deps-apt deps-venv

deps-apt:
	$(ENSURE) build run test bench live spy lint fuzz cross cross-m3 qemu-test wheel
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
	$(Q)$(MAKE) --no-print-directory check-portable
	$(Q)$(MAKE) --no-print-directory test-deps
	$(Q)$(MAKE) --no-print-directory check-lcmtypes
	$(Q)$(MAKE) --no-print-directory wheel
	$(Q)$(MAKE) --no-print-directory test-c
	$(Q)$(MAKE) --no-print-directory REAL=float test-c
	$(Q)$(MAKE) --no-print-directory REAL=fixed test-fixed
	$(Q)$(MAKE) --no-print-directory test-py
	$(Q)$(MAKE) --no-print-directory qemu-test
	$(Q)$(MAKE) --no-print-directory test-san
	$(Q)$(MAKE) --no-print-directory test-memcheck
	$(Q)$(MAKE) --no-print-directory lint
	$(Q)$(MAKE) --no-print-directory fuzz FUZZ_TIME=5
endif

# --- static analysis of the portable core and the boards: zero findings -------
lint:
	$(ENSURE) lint
	$(Q)sh tools/lint.sh

# --- fuzzing (libFuzzer, clang) of the frame parsers and the command decoders ---
# make fuzz runs each target FUZZ_TIME seconds (default 60) from the seed corpus in
# tests/fuzz/corpus/; make test runs a short pass (5 s each).
FUZZ_TIME ?= 60
FZ := build/fuzz
FUZZ_FLAGS := -std=c11 -g -O1 -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=all -D_DEFAULT_SOURCE \
  -Ifirmware -Ihal -Isim_hal -Iapps -Ihost -I$(GEN)/c
$(FZ)/fuzz_link: tests/fuzz/fuzz_link.c $(FW_SRC)
	@mkdir -p $(dir $@)
	@$(if $(Q),echo "  CLANG   $@")
	$(Q)clang $(FUZZ_FLAGS) $^ -o $@ -lm
$(FZ)/fuzz_command: tests/fuzz/fuzz_command.c $(FW_SRC) $(SIM_SRC) apps/sim_lcm.c host/lcm_io.c $(GEN_C) $(GEN)/.stamp
	@mkdir -p $(dir $@)
	@$(if $(Q),echo "  CLANG   $@")
	$(Q)clang $(FUZZ_FLAGS) -Wno-unused-parameter $(LCM_CFLAGS) $(filter %.c,$^) -o $@ $(LCM_LIBS) -lpthread -lm
$(FZ)/fuzz_files: tests/fuzz/fuzz_files.c $(FW_SRC) $(SIM_SRC) apps/cli.c apps/lcm_log.c apps/sim_args.c
	@mkdir -p $(dir $@)
	@$(if $(Q),echo "  CLANG   $@")
	$(Q)clang $(FUZZ_FLAGS) $(LCM_CFLAGS) $(filter %.c,$^) -o $@ $(LCM_LIBS) -lpthread -lm
fuzz:
	$(ENSURE) fuzz
	$(Q)$(MAKE) --no-print-directory $(FZ)/fuzz_link $(FZ)/fuzz_command $(FZ)/fuzz_files
	$(Q)for t in link command files; do \
	  set -- tests/fuzz/regressions/$$t/*[!.]*; \
	  if [ -e "$$1" ]; then $(FZ)/fuzz_$$t "$$@" > $(FZ)/$$t-regressions.log 2>&1 || \
	    { echo "fuzz_$$t: a regression input fails again (see $(FZ)/$$t-regressions.log)"; exit 1; }; \
	    echo "fuzz_$$t: $$# regression input(s) pass"; fi; \
	  rm -rf $(FZ)/corpus-$$t && mkdir -p $(FZ)/corpus-$$t && cp tests/fuzz/corpus/$$t/* $(FZ)/corpus-$$t/; \
	  $(FZ)/fuzz_$$t -max_total_time=$(FUZZ_TIME) -print_final_stats=1 -artifact_prefix=$(FZ)/$$t- $(FZ)/corpus-$$t > $(FZ)/$$t.log 2>&1; rc=$$?; \
	  grep -E 'stat::number_of_executed_units|ERROR|SUMMARY|Test unit written' $(FZ)/$$t.log | sed "s/^/fuzz_$$t: /"; \
	  [ $$rc = 0 ] || { echo "fuzz_$$t: FAILED (see $(FZ)/$$t.log)"; exit 1; }; \
	done

# rrr-sim under valgrind memcheck: a closed loop with LCM, and an open-loop run with a CSV
test-memcheck: $(APPS)
	$(Q)printf 't,u1,u2,u3\n0,1,-1,0.5\n' > $(BUILD)/memcheck-v.csv
	$(Q)valgrind --error-exitcode=9 --leak-check=full -q $(BUILD)/rrr-sim --scenario pid --duration 0.3 --lcm memq:// > /dev/null
	$(Q)valgrind --error-exitcode=9 --leak-check=full -q $(BUILD)/rrr-sim --scenario openloop \
	  --voltages $(BUILD)/memcheck-v.csv --duration 0.1 --csv $(BUILD)/memcheck.csv > /dev/null
	@echo "memcheck: rrr-sim clean (no errors, no leaks)"

test-c: $(TEST_BIN) $(APPS)
	@fail=0; for t in $(TEST_BIN); do \
	  echo "=== $$t"; RRR_BUILD=$(BUILD) $$t || fail=1; \
	done; \
	echo "=== tests/cli.sh"; BUILD=$(BUILD) REAL=$(REAL) sh tests/cli.sh || fail=1; \
	echo "=== tests/cli_bad.sh"; BUILD=$(BUILD) sh tests/cli_bad.sh || fail=1; \
	exit $$fail

# REAL=fixed: the suites that run in the fixed-point build (tolerances in steps of Q12.19), and
# its closed loop against double (tools/compare_fixed.py). Call as: make REAL=fixed test-fixed
FIXED_SUITES := real fixed runtime closed_loop plant lcm_io link campaign drive_observer
test-fixed: $(FIXED_SUITES:%=$(BUILD)/tests/test_%) $(BUILD)/rrr-sim
	$(Q)$(MAKE) --no-print-directory REAL=double SAN=0 build/rrr-sim
	@fail=0; for t in $(FIXED_SUITES); do \
	  echo "=== $(BUILD)/tests/test_$$t"; RRR_BUILD=$(BUILD) $(BUILD)/tests/test_$$t || fail=1; \
	done; exit $$fail
	$(Q)python3 tools/compare_fixed.py build $(BUILD)

test-py: $(APPS)
	$(Q)if ls tools/tests/test_*.py >/dev/null 2>&1; then RRR_BUILD=$(abspath $(BUILD)) $(VPY) -m pytest -q tools/tests; fi

# --- benchmarks: measured side by side, never asserted ------------------------
bench:
	$(ENSURE) bench
	$(VENV_OK)
	$(Q)$(MAKE) --no-print-directory apps
	$(Q)$(MAKE) --no-print-directory REAL=float build/float/rrr-bench
	$(Q)$(MAKE) --no-print-directory REAL=fixed build/fixed/rrr-bench
	$(Q)$(MAKE) --no-print-directory cross cross-m3
	$(Q)$(VPY) tools/bench/bench.py $(BUILD)

# --- the paper's scenarios ---------------------------------------------------
run:
	$(ENSURE) run
	$(VENV_OK)
	$(Q)$(MAKE) --no-print-directory apps
	$(Q)sh tools/run_scenarios.sh $(BUILD) $(VPY)

# --- live monitoring (a user's machine: LCM's default udpm URL) ---------------
# Here, with no network of its own, run it only inside a private network namespace:
#   unshare -n sh -c 'ip link set lo up; ip route add 224.0.0.0/4 dev lo; make live'
LIVE_SCENARIO ?= pid
LIVE_DURATION ?= 60
live:
	$(ENSURE) live
	$(VENV_OK)
	$(Q)$(MAKE) --no-print-directory apps
	@echo "rrr-sim --scenario $(LIVE_SCENARIO) paced in real time on LCM's default URL; watch with"
	@echo "  .venv/bin/rrr-monitor --text    or    make spy"
	$(Q)$(BUILD)/rrr-sim --scenario $(LIVE_SCENARIO) --duration $(LIVE_DURATION) --realtime --lcm default

types-jar: $(TYPES_JAR)

# lcm-spy with the project's types on its class path, so every channel decodes by name.
# (Debian's /usr/bin/lcm-spy script passes -Xincgc, which Java 17 refuses.)
SPY_URL ?= $(or $(LCM_DEFAULT_URL),udpm://239.255.76.67:7667?ttl=0)
spy:
	$(ENSURE) spy
	$(Q)$(MAKE) --no-print-directory $(TYPES_JAR)
	CLASSPATH=$(abspath $(TYPES_JAR)) java -cp /usr/share/java/lcm.jar:/usr/share/java/jchart2d.jar:$(abspath $(TYPES_JAR)) \
	  lcm.spy.Spy --lcm-url='$(SPY_URL)'

# --- on the board: Cortex-M4F cross build and the loop in QEMU ----------------
ARM := arm-none-eabi-
XB := build/cross
ARM_ARCH := -mcpu=cortex-m4 -mthumb -mfpu=fpv4-sp-d16 -mfloat-abi=hard
ARM_OPT := -O3 -g -ffunction-sections -fdata-sections -fno-math-errno -ffp-contract=fast
ARM_FW_CFLAGS := $(ARM_ARCH) $(ARM_OPT) -std=c11 -DRRR_REAL_FLOAT -Wall -Wextra -Werror -Wconversion -Wshadow \
  -Wdouble-promotion -MMD -MP -Ifirmware -Ihal
ARM_SIM_CFLAGS := $(ARM_ARCH) $(ARM_OPT) -std=c11 -D_DEFAULT_SOURCE -DRRR_REAL_FLOAT -Wall -Wextra -Werror -MMD -MP \
  -Ifirmware -Ihal -Isim_hal -Ifirmware/emulation/qemu
ARM_LD := $(ARM_ARCH) -T firmware/boards/stm32f405/stm32f405.ld -nostartfiles --specs=nano.specs -Wl,--gc-sections
BOARD_DIR := firmware/boards/stm32f405
XFW_OBJ := $(FW_SRC:%.c=$(XB)/obj/%.o)
XBOARD_OBJ := $(patsubst %.c,$(XB)/obj/%.o,$(wildcard $(BOARD_DIR)/*.c))
XQEMU_OBJ := $(patsubst %.c,$(XB)/obj/%.o,$(BOARD_DIR)/startup.c $(wildcard firmware/emulation/qemu/*.c) sim_hal/plant.c)
XQEMU_HIL_OBJ := $(patsubst %.c,$(XB)/obj/%.o,$(BOARD_DIR)/startup.c firmware/emulation/qemu_hil/main.c)
QEMU := qemu-system-arm -M netduinoplus2 -nographic -semihosting-config enable=on,target=native -icount shift=0

$(XB)/obj/firmware/emulation/qemu_hil/%.o: firmware/emulation/qemu_hil/%.c
	@mkdir -p $(dir $@)
	@$(if $(Q),echo "  CC(m4)  $<")
	$(Q)$(ARM)gcc $(ARM_FW_CFLAGS) -c $< -o $@
$(XB)/obj/firmware/emulation/qemu/%.o: firmware/emulation/qemu/%.c
	@mkdir -p $(dir $@)
	@$(if $(Q),echo "  CC(m4)  $<")
	$(Q)$(ARM)gcc $(ARM_SIM_CFLAGS) -c $< -o $@
$(XB)/obj/sim_hal/%.o: sim_hal/%.c
	@mkdir -p $(dir $@)
	@$(if $(Q),echo "  CC(m4)  $<")
	$(Q)$(ARM)gcc $(ARM_SIM_CFLAGS) -c $< -o $@
$(XB)/obj/firmware/%.o: firmware/%.c
	@mkdir -p $(dir $@)
	@$(if $(Q),echo "  CC(m4)  $<")
	$(Q)$(ARM)gcc $(ARM_FW_CFLAGS) -c $< -o $@

$(XB)/rrr-board.elf: $(XBOARD_OBJ) $(XFW_OBJ)
	$(Q)$(ARM)gcc $(ARM_LD) -Wl,-Map=$@.map $^ -o $@ -lm
$(XB)/rrr-qemu.elf: $(XQEMU_OBJ) $(XFW_OBJ)
	$(Q)$(ARM)gcc $(ARM_LD) -Wl,-Map=$@.map $^ -o $@ -lm
$(XB)/rrr-qemu-hil.elf: $(XQEMU_HIL_OBJ) $(XFW_OBJ)
	$(Q)$(ARM)gcc $(ARM_LD) -Wl,-Map=$@.map $^ -o $@ -lm

cross:
	$(ENSURE) cross
	$(Q)$(MAKE) --no-print-directory $(XB)/rrr-board.elf $(XB)/rrr-qemu.elf $(XB)/rrr-qemu-hil.elf
	@echo "size of the images (flash = text + data, RAM = data + bss):"
	@$(ARM)size $(XB)/rrr-board.elf $(XB)/rrr-qemu.elf $(XB)/rrr-qemu-hil.elf

# The PD scenario and a shorter circle on the emulated MCU, compared with the host at REAL=float.
qemu-test:
	$(ENSURE) qemu-test
	$(VENV_OK)
	$(Q)$(MAKE) --no-print-directory cross
	$(Q)$(MAKE) --no-print-directory REAL=float build/float/rrr-sim
	$(Q)timeout 600 $(QEMU) -kernel $(XB)/rrr-qemu.elf 2> $(XB)/qemu-run.txt; rc=$$?; echo "qemu exit code $$rc"; [ $$rc = 0 ]
	$(Q)$(VPY) tools/compare_qemu.py $(XB)/qemu-run.txt build/float/rrr-sim
	$(Q)$(MAKE) --no-print-directory build/rrr-hil-plant
	$(Q)sh tools/qemu_hil.sh $(XB)/rrr-qemu-hil.elf build/rrr-hil-plant build/float/rrr-sim $(VPY)
	$(Q)$(MAKE) --no-print-directory qemu-test-m3

# --- Cortex-M3 (no FPU) in fixed point: the loop in QEMU's mps2-an385 ------------
XB3 := build/cross-m3
M3_ARCH := -mcpu=cortex-m3 -mthumb -mfloat-abi=soft
M3_FW_CFLAGS := $(M3_ARCH) $(ARM_OPT) -std=c11 -DRRR_REAL_FIXED -Wall -Wextra -Werror -Wconversion -Wshadow \
  -Wdouble-promotion -MMD -MP -Ifirmware -Ihal
M3_SIM_CFLAGS := $(M3_ARCH) $(ARM_OPT) -std=c11 -D_DEFAULT_SOURCE -DRRR_REAL_FIXED -Wall -Wextra -Werror -MMD -MP \
  -Ifirmware -Ihal -Isim_hal -Ifirmware/emulation/qemu
M3_LD := $(M3_ARCH) -T firmware/emulation/mps2_an385/mps2_an385.ld -nostartfiles --specs=nano.specs -Wl,--gc-sections
X3FW_OBJ := $(FW_SRC:%.c=$(XB3)/obj/%.o)
X3QEMU_OBJ := $(patsubst %.c,$(XB3)/obj/%.o,$(wildcard firmware/emulation/mps2_an385/*.c) firmware/emulation/qemu/main.c \
  firmware/emulation/qemu/mcu_plant_hal.c sim_hal/plant.c)
QEMU_M3 := qemu-system-arm -M mps2-an385 -nographic -semihosting-config enable=on,target=native -icount shift=0

$(XB3)/obj/firmware/emulation/%.o: firmware/emulation/%.c
	@mkdir -p $(dir $@)
	@$(if $(Q),echo "  CC(m3)  $<")
	$(Q)$(ARM)gcc $(M3_SIM_CFLAGS) -c $< -o $@
$(XB3)/obj/sim_hal/%.o: sim_hal/%.c
	@mkdir -p $(dir $@)
	@$(if $(Q),echo "  CC(m3)  $<")
	$(Q)$(ARM)gcc $(M3_SIM_CFLAGS) -c $< -o $@
$(XB3)/obj/firmware/%.o: firmware/%.c
	@mkdir -p $(dir $@)
	@$(if $(Q),echo "  CC(m3)  $<")
	$(Q)$(ARM)gcc $(M3_FW_CFLAGS) -c $< -o $@
$(XB3)/rrr-qemu-m3.elf: $(X3QEMU_OBJ) $(X3FW_OBJ)
	$(Q)$(ARM)gcc $(M3_LD) -Wl,-Map=$@.map $^ -o $@ -lm

cross-m3:
	$(ENSURE) cross-m3
	$(Q)$(MAKE) --no-print-directory $(XB3)/rrr-qemu-m3.elf
	@$(ARM)size $(XB3)/rrr-qemu-m3.elf

# The same two scenarios on an emulated Cortex-M3 in fixed point, compared with the host's
# REAL=fixed build (the same integer arithmetic: the paths agree to the plant's rounding).
qemu-test-m3:
	$(ENSURE) qemu-test
	$(VENV_OK)
	$(Q)$(MAKE) --no-print-directory cross-m3
	$(Q)$(MAKE) --no-print-directory REAL=fixed build/fixed/rrr-sim
	$(Q)timeout 900 $(QEMU_M3) -kernel $(XB3)/rrr-qemu-m3.elf 2> $(XB3)/qemu-run.txt; rc=$$?; echo "qemu (m3) exit code $$rc"; [ $$rc = 0 ]
	$(Q)$(VPY) tools/compare_qemu.py $(XB3)/qemu-run.txt build/fixed/rrr-sim 1e-6

# Nothing installs outside the two dependency lists (tools/debian-packages.txt, requirements*.txt)
test-deps:
	$(Q)sh tests/deps_check.sh

# The portable code never names a board (Betaflight's rule), nor includes OS or host headers.
check-portable:
	@bad=$$(grep -nE 'stm32|STM32|netduino|#include *[<"][^>"]*(sim_hal|boards)/|#include *[<"](stdio|stdlib|malloc|pthread|unistd|time|lcm/lcm)\.h' \
	  firmware/*.c firmware/*.h hal/*.h || true); \
	if [ -n "$$bad" ]; then echo "check-portable: the portable core names a board or an OS header:"; echo "$$bad"; exit 1; fi; \
	for f in hal/*.h; do for i in $$(sed -n 's/^#include *"\([^"]*\)".*/\1/p' $$f); do \
	  [ -e hal/$$i ] || { echo "check-portable: $$f includes $$i: hal/ includes nothing but itself"; exit 1; }; done; done; \
	for f in firmware/*.c firmware/*.h; do for i in $$(sed -n 's/^#include *"\([^"]*\)".*/\1/p' $$f); do \
	  [ -e firmware/$$i ] || [ -e hal/$$i ] || { echo "check-portable: $$f includes $$i: the core includes only itself and hal/"; exit 1; }; done; done; \
	for f in firmware/boards/*/*.c firmware/boards/*/*.h; do [ -e "$$f" ] || continue; \
	  if grep -qE '#include *"([^"]*/)?(plant|sim_hal|scenario|mcu_plant_hal)\.h"' $$f; then \
	    echo "check-portable: $$f, a real board, includes the plant (emulation targets live in firmware/emulation/)"; exit 1; fi; done; \
	echo "check-portable: firmware/ and hal/ are board- and OS-free; hal/ includes only itself; boards never include the plant"

# Line and branch coverage of firmware/, hal/ and sim_hal/ from the C suites (double), with
# gcovr; an instrumented build of its own in build/coverage/ (report: build/coverage/index.html).
COV := build/coverage
coverage:
	$(ENSURE) coverage
	$(Q)rm -rf $(COV) && mkdir -p $(COV)
	$(Q)$(MAKE) --no-print-directory BUILD=$(COV) OPT="-O0 --coverage" LDLIBS="-lm --coverage" \
	  $(patsubst build/%,$(COV)/%,$(filter-out build/tests/test_campaign build/tests/test_gains,$(TEST_SRC:tests/%.c=build/tests/%)))
	$(Q)for t in $(COV)/tests/test_*; do RRR_BUILD=$(COV) $$t > $(COV)/$$(basename $$t).log 2>&1 || \
	  { echo "coverage: $$t failed (see $(COV)/$$(basename $$t).log)"; exit 1; }; done
	$(Q)gcovr -r . --object-directory $(COV)/obj --filter 'firmware/' --filter 'hal/' --filter 'sim_hal/' \
	  --exclude 'firmware/boards/' --branches --exclude-unreachable-branches --exclude-throw-branches \
	  --html-details $(COV)/index.html --print-summary --txt $(COV)/coverage.txt > $(COV)/summary.txt
	$(Q)cat $(COV)/coverage.txt; tail -3 $(COV)/summary.txt

clean:
	rm -rf build

-include $(shell find $(BUILD)/obj -name '*.d' 2>/dev/null)
-include $(shell find $(XB)/obj -name '*.d' 2>/dev/null)
-include $(shell find $(XB3)/obj -name '*.d' 2>/dev/null)
