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

# The portable code never names a board (Betaflight's rule), nor includes OS or host headers.
check-portable:
	@bad=$$(grep -nE 'stm32|STM32|netduino|#include *[<"][^>"]*(sim_hal|boards)/|#include *[<"](stdio|stdlib|malloc|pthread|unistd|time|lcm/lcm)\.h' \
	  firmware/*/*.c firmware/*/*.h hal/*.h || true); \
	if [ -n "$$bad" ]; then echo "check-portable: the portable core names a board or an OS header:"; echo "$$bad"; exit 1; fi; \
	for f in hal/*.h; do for i in $$(sed -n 's/^#include *"\([^"]*\)".*/\1/p' $$f); do \
	  [ -e hal/$$i ] || { echo "check-portable: $$f includes $$i: hal/ includes nothing but itself"; exit 1; }; done; done; \
	for f in firmware/*/*.c firmware/*/*.h; do for i in $$(sed -n 's/^#include *"\([^"]*\)".*/\1/p' $$f); do \
	  [ -e firmware/$$i ] || [ -e hal/$$i ] || { echo "check-portable: $$f includes $$i: the core includes only itself and hal/"; exit 1; }; done; done; \
	for f in firmware/boards/*/*.c firmware/boards/*/*.h firmware/platform/*/*.c firmware/platform/*/*.h; do [ -e "$$f" ] || continue; \
	  if grep -qE '#include *"([^"]*/)?(plant|sim_hal|scenario|mcu_plant_hal)\.h"' $$f; then \
	    echo "check-portable: $$f, a real board, includes the plant (the plant's images live in sim_hal/mcu/)"; exit 1; fi; done; \
	echo "check-portable: firmware/ and hal/ are board- and OS-free; hal/ includes only itself; boards never include the plant"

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

