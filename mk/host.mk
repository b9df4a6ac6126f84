# mk/host.mk - the host build: objects, libraries, programs, the LCM types, the test binaries.
# (included by the top-level Makefile, which sets BUILD, the flags and the source lists)

# One compile rule per (source folder, flags), from one template: $(call hcc,OBJ-DIR,SRC-DIR,FLAGS,LABEL);
# make picks the most specific pattern. The portable core compiles with its stricter warnings
# and sees only itself and hal/.
define hcc
$(1)/%.o: $(2)/%.c
	@mkdir -p $$(dir $$@)
	@$$(if $$(Q),echo "  $(4)$$<")
	$$(Q)$$(CC) $(3) -c $$< -o $$@
endef
$(eval $(call hcc,$(BUILD)/obj/firmware,firmware,$$(FW_CFLAGS) -Ifirmware -Ihal,CC(fw)  ))
$(eval $(call hcc,$(BUILD)/obj,.,$$(HOST_CFLAGS) $$(INC),CC      ))
$(eval $(call hcc,$(BUILD)/obj/lcmgen,$(GEN)/c,-std=c11 -O2 -g -Wall -Wextra -Werror -Wno-unused-parameter $$(if $$(filter 1,$$(SAN)),$$(SAN_FLAGS)) $$(LCM_CFLAGS) -I$(GEN)/c,CC(gen) ))
$(eval $(call hcc,$(BUILD)/obj/host,host,$$(HOST_CFLAGS) $$(LCM_CFLAGS) $$(INC) -Ihost -I$(GEN)/c,CC      ))
$(eval $(call hcc,$(BUILD)/obj/tests,tests,$$(HOST_CFLAGS) $$(CMOCKA_CFLAGS) $$(INC) -Itests,CC(t)   ))

# The plant is the simulator's inner loop (four evaluations a step): -O3 takes 22 % of its
# instructions (callgrind: 17,388 -> 13,582 a 1 ms RK4 step), the path unchanged bit for bit
# (no fast-math, no contraction in ISO C mode). Only with the default OPT: another (OPT=-O0 for
# a debugger, the coverage build's) applies to the plant too.
ifeq ($(OPT),-O2)
$(BUILD)/obj/sim_hal/plant.o: HOST_CFLAGS += -O3
endif
$(patsubst apps/%.c,$(BUILD)/obj/apps/%.o,$(wildcard apps/*.c)): $(GEN)/.stamp
$(BUILD)/obj/apps/%.o: HOST_CFLAGS += $(LCM_CFLAGS) -Ihost -I$(GEN)/c -Iapps


$(BUILD)/libfw.a: $(FW_OBJ) $(ROBOT_O)
	$(Q)mkdir -p $(dir $@) && rm -f $@ && ar rcs $@ $^

$(BUILD)/libsim.a: $(SIM_OBJ) $(PLANT_O)
	$(Q)mkdir -p $(dir $@) && rm -f $@ && ar rcs $@ $^

# --- the robot the build is for: robot-gen (the double build's) writes it as C ---
ifeq ($(BUILD),$(B))
$(ROBOT_GEN): $(B)/obj/apps/robot_gen.o $(B)/obj/sim/robot_file.o $(B)/obj/sim_hal/plant.o $(FW_OBJ)
	@$(if $(Q),echo "  LD      $@")
	$(Q)$(CC) $^ -o $@ $(LDLIBS)
else
# (OPT and LDLIBS pinned: a caller's command line, make coverage's "-O0 --coverage", would
# otherwise reach the double build's objects that the generator links, and stay there)
$(ROBOT_GEN): FORCE
	$(Q)$(MAKE) --no-print-directory REAL=double BUILD=$(B) SAN= OPT=-O2 LDLIBS='-lm $(YAML_LIBS)' $(ROBOT_GEN)
endif
$(ROBOT_C) $(PLANT_C) &: $(ROBOT) $(ROBOT_GEN) $(ROBOT_DIR)/robot.path
	@$(if $(Q),echo "  GEN     $(ROBOT) -> $(ROBOT_C) and $(PLANT_C)")
	$(Q)$(ROBOT_GEN) $(ROBOT) $(ROBOT_C) $(PLANT_C)
$(ROBOT_O): $(ROBOT_C)
	@mkdir -p $(dir $@)
	@$(if $(Q),echo "  CC(fw)  $<")
	$(Q)$(CC) $(FW_CFLAGS) -Ifirmware -Ihal -c $< -o $@
$(PLANT_O): $(PLANT_C)
	@mkdir -p $(dir $@)
	@$(if $(Q),echo "  CC      $<")
	$(Q)$(CC) $(HOST_CFLAGS) $(INC) -c $< -o $@
.PHONY: FORCE
FORCE:

$(BUILD)/rrr-kin: $(BUILD)/obj/apps/rrr_kin.o $(BUILD)/obj/sim/robot_file.o $(BUILD)/obj/sim_hal/plant.o $(BUILD)/libfw.a
	@$(if $(Q),echo "  LD      $@")
	$(Q)$(CC) $^ -o $@ $(LDLIBS)

SIM_APP_OBJ := $(patsubst %.c,$(BUILD)/obj/%.o,apps/rrr_sim.c apps/sim_args.c apps/sim_lcm.c apps/sim_replay.c apps/sim_csv.c \
  apps/sim_summary.c \
  host/cli.c host/lcm_log.c \
  apps/replay_hal.c)
$(BUILD)/rrr-sim: $(SIM_APP_OBJ) $(BUILD)/libhost.a $(BUILD)/liblcmtypes.a $(BUILD)/libsim.a $(BUILD)/libfw.a
	@$(if $(Q),echo "  LD      $@")
	$(Q)$(CC) $^ -o $@ $(LCM_LIBS) -lpthread $(LDLIBS)

$(BUILD)/rrr-bench: $(BUILD)/obj/apps/rrr_bench.o $(BUILD)/obj/apps/replay_hal.o $(BUILD)/libsim.a $(BUILD)/libfw.a
	@$(if $(Q),echo "  LD      $@")
	$(Q)$(CC) $^ -o $@ $(LDLIBS)

HIL_COMMON := $(patsubst %.c,$(BUILD)/obj/%.o,apps/sim_args.c host/serial_port.c host/cli.c)
$(BUILD)/rrr-hil-board: $(BUILD)/obj/apps/rrr_hil_board.o $(HIL_COMMON) $(BUILD)/libsim.a $(BUILD)/libfw.a
	@$(if $(Q),echo "  LD      $@")
	$(Q)$(CC) $^ -o $@ $(LDLIBS)

$(BUILD)/rrr-hil-plant: $(BUILD)/obj/apps/rrr_hil_plant.o $(BUILD)/obj/apps/bench_cmd.o $(HIL_COMMON) $(BUILD)/obj/apps/sim_csv.o \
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
	$(Q)rm -rf $(B)/wheel $(B)/wheel-src && mkdir -p $(B)/wheel-src && \
	  cp -r tools/pyproject.toml tools/README.md tools/rrr_tools $(B)/wheel-src/ && \
	  find $(B)/wheel-src -name __pycache__ -prune -exec rm -rf {} + && \
	  $(VPY) -m pip wheel -q --disable-pip-version-check --no-deps --no-build-isolation -w $(B)/wheel $(B)/wheel-src
	@ls $(B)/wheel/*.whl

$(GEN_C): $(GEN)/.stamp
	@true

# generated code is kept out of the project's strict warning set

$(BUILD)/liblcmtypes.a: $(GEN_OBJ)
	$(Q)mkdir -p $(dir $@) && rm -f $@ && ar rcs $@ $^

$(HOST_OBJ): $(GEN)/.stamp

$(BUILD)/libhost.a: $(HOST_OBJ)
	$(Q)mkdir -p $(dir $@) && rm -f $@ && ar rcs $@ $^

$(TYPES_JAR): $(GEN)/.stamp
	@mkdir -p $(GEN)/classes
	$(Q)javac -nowarn -cp /usr/share/java/lcm.jar -d $(GEN)/classes $$(find $(GEN)/java -name '*.java')
	$(Q)jar cf $@ -C $(GEN)/classes .


# the host LCM layer's own suite links LCM and libsodium
$(BUILD)/obj/tests/test_lcm_io.o $(BUILD)/obj/tests/test_contract.o: $(GEN)/.stamp
$(BUILD)/obj/tests/test_contract.o: HOST_CFLAGS += -I$(GEN)/c
$(BUILD)/obj/tests/test_lcm_io.o: HOST_CFLAGS += $(LCM_CFLAGS) -Ihost -I$(GEN)/c -D_DEFAULT_SOURCE
$(BUILD)/tests/test_lcm_io: $(BUILD)/obj/tests/test_lcm_io.o $(BUILD)/obj/tests/support.o $(BUILD)/libhost.a \
  $(BUILD)/liblcmtypes.a $(BUILD)/libfw.a
	@mkdir -p $(dir $@)
	@$(if $(Q),echo "  LD      $@")
	$(Q)$(CC) $^ -o $@ $(CMOCKA_LIBS) $(LCM_LIBS) -lpthread $(LDLIBS)

# the runtime's suites, one per file of firmware/runtime/, share a mock HAL (tests/runtime_mock.c)
RUNTIME_SUITES := runtime runtime_config runtime_command supervision
$(RUNTIME_SUITES:%=$(BUILD)/tests/test_%): $(BUILD)/obj/tests/runtime_mock.o
$(BUILD)/obj/tests/test_fixed.o: HOST_CFLAGS += -Itests/reference
$(BUILD)/tests/test_fixed: $(BUILD)/obj/tests/reference/fixed.o
$(BUILD)/tests/%: $(BUILD)/obj/tests/%.o $(BUILD)/obj/tests/support.o $(BUILD)/libsim.a $(BUILD)/libfw.a
	@mkdir -p $(dir $@)
	@$(if $(Q),echo "  LD      $@")
	$(Q)$(CC) $(filter-out %.a,$^) $(filter %.a,$^) -o $@ $(CMOCKA_LIBS) $(LDLIBS)


# --- the board's own code on simulated registers (sim_hal/regsim) ------------------------
# board_hal.c and main.c of the F405 board, built for the host with RRR_BOARD_SIM (regs.h then
# reaches the register model); a test or program runs main.c's board_main (main.c's main is the
# target's only).
REGSIM_CFLAGS = $(FW_CFLAGS) -DRRR_BOARD_SIM -Ifirmware -Ihal
$(eval $(call hcc,$(BUILD)/obj/regsim/board,$(PLATFORM_DIR),$$(REGSIM_CFLAGS) -DBOARD_DESC=$(BOARD_DESC),CC(rs)  ))
$(eval $(call hcc,$(BUILD)/obj/regsim/boards,firmware/boards,$$(REGSIM_CFLAGS),CC(rs)  ))
$(eval $(call hcc,$(BUILD)/obj/regsim,sim_hal/regsim,$$(HOST_CFLAGS) $$(INC),CC(rs)  ))
REGSIM_OBJ := $(BUILD)/obj/regsim/regsim.o $(BUILD)/obj/regsim/board/board_hal.o $(BUILD)/obj/regsim/board/main.o \
  $(BUILD)/obj/regsim/board/fault.o $(BUILD)/obj/regsim/board/board_init.o $(BUILD)/obj/regsim/board/board_flash.o \
  $(BOARDS:%=$(BUILD)/obj/regsim/boards/%/board.o)
$(BUILD)/tests/test_board_sim: $(BUILD)/obj/tests/test_board_sim.o $(BUILD)/obj/tests/support.o $(REGSIM_OBJ) \
  $(BUILD)/libsim.a $(BUILD)/libfw.a
	@mkdir -p $(dir $@)
	@$(if $(Q),echo "  LD      $@")
	$(Q)$(CC) $^ -o $@ $(CMOCKA_LIBS) $(LDLIBS)

$(BUILD)/obj/apps/rrr_board_sim.o $(BUILD)/obj/tests/test_board_sim.o: HOST_CFLAGS += -DRRR_BOARD_SIM
$(BUILD)/rrr-board-sim: $(BUILD)/obj/apps/rrr_board_sim.o $(BUILD)/obj/apps/sim_csv.o $(BUILD)/obj/host/cli.o \
  $(BUILD)/obj/apps/bench_cmd.o $(REGSIM_OBJ) $(BUILD)/libsim.a $(BUILD)/libfw.a
	@$(if $(Q),echo "  LD      $@")
	$(Q)$(CC) $^ -o $@ $(LDLIBS)
