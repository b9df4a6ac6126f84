#!/bin/sh
# make lint: cppcheck and clang-tidy (configured in .clang-tidy) on firmware/ and hal/.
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
    --suppress=ctuArrayIndex --error-exitcode=1 -Ifirmware -Ihal -Ifirmware/boards/stm32f4 -DBOARD_DESC=board_stm32f405 \
    firmware/*.c firmware/boards/*/*.c firmware/emulation/*/*.c hal/*.h
run "clang-tidy (double)" clang-tidy --quiet firmware/*.c -- -std=c11 -Ifirmware -Ihal
run "clang-tidy (float)" clang-tidy --quiet firmware/*.c -- -std=c11 -Ifirmware -Ihal -DRRR_REAL_FLOAT
run "clang-tidy (boards and emulation, Cortex-M4F)" clang-tidy --quiet firmware/boards/*/*.c firmware/emulation/qemu*/*.c -- -std=c11 \
    --target=armv7em-none-eabi -mcpu=cortex-m4 -mfloat-abi=hard -mfpu=fpv4-sp-d16 -DRRR_REAL_FLOAT \
    -D_DEFAULT_SOURCE -isystem /usr/lib/arm-none-eabi/include -Ifirmware -Ihal -Isim_hal -Ifirmware/emulation/qemu \
    -Ifirmware/boards/stm32f4 -DBOARD_DESC=board_stm32f405
rm -f "$out"
exit $fail
