# mk/test.mk - the test runs that make test strings together.
# (included by the top-level Makefile, which sets BUILD, the flags and the source lists)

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
FIXED_SUITES := real fixed model sense estimator runtime runtime_config runtime_command supervision safety closed_loop plant lcm_io link campaign live drive_observer hal_link config_store homing
test-fixed: $(FIXED_SUITES:%=$(BUILD)/tests/test_%) $(BUILD)/rrr-sim
	$(Q)$(MAKE) --no-print-directory REAL=double SAN=0 $(B)/rrr-sim
	@fail=0; for t in $(FIXED_SUITES); do \
	  echo "=== $(BUILD)/tests/test_$$t"; RRR_BUILD=$(BUILD) $(BUILD)/tests/test_$$t || fail=1; \
	done; exit $$fail
	$(Q)python3 tools/compare_fixed.py $(B) $(BUILD)

test-py: $(APPS)
	$(Q)RRR_BUILD=$(abspath $(BUILD)) PYTHONPATH=tests/system $(VPY) -m pytest -q -p rrr_fixtures tests/system tools/tests


# every target make help lists is built, run or dry-run by make test (tests/targets_check.sh:
# make run and make coverage for real, the heavy, networked, interactive or destructive ones as
# make -n, the others where make test runs them)
test-targets:
	$(Q)sh tests/targets_check.sh "$(MAKE)"

# every shell command in the docs (README.md, docs/, tools/README.md, robots/README.md) is run,
# dry-run (make -n) or marked shown only; an unmarked block fails (tools/docs_check.py)
check-docs: $(APPS)
	$(VENV_OK)
	$(Q)python3 tools/docs_check.py
