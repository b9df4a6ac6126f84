# mk/checks.mk - static analysis, the build's own rules (dependencies, portability) and coverage.
# (included by the top-level Makefile, which sets BUILD, the flags and the source lists)

# --- static analysis of the portable core and the boards: zero findings -------
lint:
	$(ENSURE) lint
	$(Q)sh tools/lint.sh

# Frama-C's Eva on the harnesses of tests/prove/ (the whole tick with commands for any HAL answer
# in fixed point and float, the trajectory stage, the estimator's update in fixed and float, the
# link's decoders, frame level and HAL; each states its input ranges): no run-time error for any
# input in them, zero alarms, or it fails
prove:
	$(ENSURE) build prove
	$(Q)$(MAKE) --no-print-directory $(ROBOT_C)
	$(Q)sh tests/prove/prove.sh $(B)/prove $(ROBOT_C)

# Nothing installs outside the two dependency lists (tools/debian-packages.txt, requirements*.txt)
test-deps:
	$(Q)sh tests/deps_check.sh

# The layers of firmware/ (FW_LAYERS, lowest first): each folder includes only itself, the
# folders below it and hal/; nothing under firmware/ includes an OS header or sim_hal/; the core
# names no board (Betaflight's rule); a glob that matches nothing fails (tests/portable_check.sh).
check-portable:
	$(Q)sh tests/portable_check.sh $(FW_LAYERS)

# Line and branch coverage of firmware/, hal/ and sim_hal/ from the C suites (double), with
# gcovr; an instrumented build of its own in build/coverage/ (report: build/coverage/index.html).
COV := $(B)/coverage
coverage:
	$(ENSURE) coverage
	$(Q)rm -rf $(COV) && mkdir -p $(COV)
	$(Q)$(MAKE) --no-print-directory BUILD=$(COV) OPT="-O0 --coverage" LDLIBS="$(LDLIBS) --coverage" \
	  $(filter-out $(COV)/tests/test_campaign $(COV)/tests/test_gains,$(TEST_SRC:tests/%.c=$(COV)/tests/%))
	$(Q)for t in $(COV)/tests/test_*; do RRR_BUILD=$(COV) $$t > $(COV)/$$(basename $$t).log 2>&1 || \
	  { echo "coverage: $$t failed (see $(COV)/$$(basename $$t).log)"; exit 1; }; done
	$(Q)gcovr -r . --object-directory $(COV)/obj --filter 'firmware/' --filter 'hal/' --filter 'sim_hal/' \
	  --exclude 'firmware/boards/' --exclude 'firmware/platform/' --branches --exclude-unreachable-branches --exclude-throw-branches \
	  --html-details $(COV)/index.html --print-summary --txt $(COV)/coverage.txt > $(COV)/summary.txt
	$(Q)cat $(COV)/coverage.txt; tail -3 $(COV)/summary.txt

