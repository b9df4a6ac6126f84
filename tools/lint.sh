#!/bin/sh
# make lint: cppcheck and clang-tidy (configured in .clang-tidy) on firmware/ and hal/.
# firmware/*/*.c is the portable core (its layer folders); the platform's and the boards' sources
# sit a level deeper (make check-portable holds both).
# Any finding fails. The boards are analysed for their own target (Cortex-M4F, newlib headers).
set -u
fail=0
out=$(mktemp)
run() { # what, command...
    what=$1; shift
    if "$@" > "$out" 2>&1; then echo "lint: $what: no findings"; else
        grep -v 'warnings generated' "$out"; echo "lint: $what: FINDINGS"; fail=1; fi
}
# ctuArrayIndex: cppcheck 2.10's whole-program pass takes the size of a 6-element array
# parameter (real_t y[RRR_NY]) from an unrelated 3-element declaration; checked by hand and by
# the sanitizers (make test SAN=1), so that one check is off.
run "cppcheck" cppcheck --enable=warning,style,performance,portability --std=c11 --inline-suppr -q \
    --suppress=ctuArrayIndex --error-exitcode=1 -Ifirmware -Ihal -DBOARD_DESC=board_stm32f405 \
    firmware/*/*.c firmware/platform/*/*.c firmware/boards/*/*.c sim_hal/regsim/*.c sim_hal/mcu/*.c sim_hal/mcu/*/*.c hal/*.h
run "clang-tidy (double)" clang-tidy --quiet firmware/*/*.c -- -std=c11 -Ifirmware -Ihal
run "clang-tidy (float)" clang-tidy --quiet firmware/*/*.c -- -std=c11 -Ifirmware -Ihal -DRRR_REAL_FLOAT
run "clang-tidy (platform, boards and QEMU images, Cortex-M4F)" clang-tidy --quiet firmware/platform/*/*.c \
    firmware/boards/*/*.c sim_hal/mcu/*.c -- -std=c11 \
    --target=armv7em-none-eabi -mcpu=cortex-m4 -mfloat-abi=hard -mfpu=fpv4-sp-d16 -DRRR_REAL_FLOAT \
    -D_DEFAULT_SOURCE -isystem /usr/lib/arm-none-eabi/include -Ifirmware -Ihal -Isim_hal -DBOARD_DESC=board_stm32f405
# RR(x) is Q12.19 in the fixed build: a literal beyond +-4096 does not fit (converting it is
# undefined; GCC saturates it silently). make prove found RR(1e6) in the overrun's fault value.
# A line marked "not fixed point" is another build's.
range_check() {
    awk '!/not fixed point/ {
             line = $0
             while (match(line, /RR\([-+]?[0-9][0-9.eE+-]*\)/)) {
                 v = substr(line, RSTART + 3, RLENGTH - 4) + 0
                 if (v >= 4096 || v <= -4096) {
                     print FILENAME ":" FNR ": " substr(line, RSTART, RLENGTH) " is beyond Q12.19"; bad = 1
                 }
                 line = substr(line, RSTART + RLENGTH)
             }
         }
         END { exit bad }' firmware/*/*.c firmware/*/*.h
}
run "RR() literals within Q12.19's range" range_check
rm -f "$out"
exit $fail
