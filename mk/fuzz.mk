# mk/fuzz.mk - libFuzzer targets (clang) and `make fuzz`.
# (included by the top-level Makefile, which sets BUILD, the flags and the source lists)

# --- fuzzing (libFuzzer, clang) of the frame parsers and the command decoders ---
# make fuzz runs each target FUZZ_TIME seconds (default 60) from the seed corpus in
# tests/fuzz/corpus/; make test runs a short pass (5 s each).
FUZZ_TIME ?= 60
FZ := $(B)/fuzz
FUZZ_FLAGS := -std=c11 -g -O1 -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=all -D_DEFAULT_SOURCE \
  -Ifirmware -Ihal -Isim_hal -Isim -Iapps -Ihost -I$(GEN)/c
$(FZ)/fuzz_link: tests/fuzz/fuzz_link.c tests/link_payloads.h $(FW_SRC)
	@mkdir -p $(dir $@)
	@$(if $(Q),echo "  CLANG   $@")
	$(Q)clang $(FUZZ_FLAGS) $(filter %.c,$^) -o $@ -lm
$(FZ)/fuzz_command: tests/fuzz/fuzz_command.c $(FW_SRC) $(SIM_SRC) $(ROBOT_C) $(PLANT_C) apps/sim_lcm.c host/lcm_io.c host/rt.c \
  $(GEN_C) $(GEN)/.stamp
	@mkdir -p $(dir $@)
	@$(if $(Q),echo "  CLANG   $@")
	$(Q)clang $(FUZZ_FLAGS) -Wno-unused-parameter $(LCM_CFLAGS) $(filter %.c,$^) -o $@ $(LCM_LIBS) $(YAML_LIBS) -lpthread -lm
$(FZ)/fuzz_files: tests/fuzz/fuzz_files.c $(FW_SRC) $(SIM_SRC) $(ROBOT_C) $(PLANT_C) host/cli.c host/lcm_log.c apps/sim_args.c
	@mkdir -p $(dir $@)
	@$(if $(Q),echo "  CLANG   $@")
	$(Q)clang $(FUZZ_FLAGS) $(LCM_CFLAGS) $(filter %.c,$^) -o $@ $(LCM_LIBS) $(YAML_LIBS) -lpthread -lm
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

