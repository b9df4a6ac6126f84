#!/bin/sh
# make test-targets (part of make test): every target `make help` names is built, run or dry-run
# by make test. Each has a line below: "test" (in make test's own recipe), "via T WORD" (target T
# of make test runs it: T's recipe names WORD), "run" (run here, for real), or "dry WORD" (too
# heavy, interactive, networked or destructive to run here: `make -n` must succeed and print
# WORD). A target make help lists that has no line here fails, so a new target cannot be missed.
# Usage: targets_check.sh MAKE
set -u
MAKE=${1:-make}
fail=0; pass=0
bad() { fail=$((fail + 1)); echo "test-targets: $*"; }
recipe() { # the lines of target $1's recipe in the Makefile and mk/*.mk (to the next rule or blank line)
    awk -v t="$1" '$0 ~ "^"t":" {on=1; next} on && /^[^\t]/ {on=0} on' Makefile mk/*.mk
}
how() {
    case $1 in
    test) echo self ;;
    wheel|qemu-test|lint|prove|fuzz) echo test ;;
    test-c|test-fixed|test-py|test-san|test-memcheck|test-deps|test-targets) echo test ;;
    check-portable|check-lcmtypes|check-flash|check-docs) echo test ;;
    cross) echo "via qemu-test cross" ;;
    board-image) echo "via cross board-image" ;;
    cross-m3) echo "via qemu-test-m3 cross-m3" ;;
    qemu-test-m3) echo "via qemu-test qemu-test-m3" ;;
    types-jar) echo run ;;
    deps-apt) echo "dry tools/deps.sh ensure" ;;
    deps-venv) echo "dry tools/venv.sh fetch" ;;
    lcmtypes-py) echo "dry lcm-gen -p" ;;            # rewrites tools/rrr_tools/rrr (check-lcmtypes compares it)
    flash|flash-dfu) echo "via check-flash flash_check.sh" ;;
    run|coverage|qemu-run) echo run ;;
    deps) echo "dry tools/venv.sh" ;;
    bench) echo "dry tools/bench/bench.py" ;;
    robustness) echo "dry rrr_tools.robustness" ;;
    live) echo "dry --realtime --lcm default" ;;     # udpm multicast: a user's network, never here
    spy) echo "dry lcm.spy.Spy" ;;                   # a window
    debug-qemu) echo "dry -gdb tcp:127.0.0.1" ;;     # interactive
    clean) echo "dry rm -rf build" ;;                # would remove the build under test
    *) echo none ;;
    esac
}
targets=$($MAKE --no-print-directory help | grep -o 'make [a-z][a-z0-9-]*' | sed 's/^make //' | sort -u)
[ -n "$targets" ] || { echo "test-targets: make help names no target"; exit 1; }
test_recipe=$(recipe test)
for t in $targets; do
    set -- $(how "$t")
    case $1 in
    self) pass=$((pass + 1)) ;;
    test) echo "$test_recipe" | grep -qw -- "$t" && pass=$((pass + 1)) || bad "$t: not in make test's recipe" ;;
    via)
        if ! echo "$test_recipe" | grep -qw -- "$2" && ! recipe qemu-test | grep -qw -- "$2"; then
            bad "$t: $2, which runs it, is not in make test"
        elif ! recipe "$2" | grep -q -- "$3"; then
            bad "$t: $2's recipe does not name $3"
        else pass=$((pass + 1)); fi ;;
    run)
        echo "test-targets: make $t"
        if $MAKE --no-print-directory "$t" > "${TMPDIR:-/tmp}/rrr-target-$t.log" 2>&1; then pass=$((pass + 1)); else
            bad "make $t failed: $(tail -5 "${TMPDIR:-/tmp}/rrr-target-$t.log")"; fi ;;
    dry)
        shift; word=$*
        out=$($MAKE --no-print-directory -n "$t" 2>&1)
        if [ $? != 0 ]; then bad "make -n $t failed: $(echo "$out" | tail -3)"
        elif ! echo "$out" | grep -q -- "$word"; then bad "make -n $t does not print '$word'"
        else pass=$((pass + 1)); fi ;;
    *) bad "make help lists '$t', which make test neither builds, runs nor dry-runs (add it to tests/targets_check.sh)" ;;
    esac
done
echo "test-targets: $pass of $(echo "$targets" | wc -w) targets of make help checked, $fail failed"
[ $fail = 0 ]
