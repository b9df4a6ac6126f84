#!/bin/sh
# make check-flash: the two flashing paths checked without a board. OpenOCD parses its
# interface and target scripts and stops before it looks for the adapter; dfu-util runs; the
# image converts to the binary DFU takes, of the ELF's flash size; the dry runs print the exact
# commands. Usage: flash_check.sh MAKE XB
set -eu
MAKE=$1; XB=$2
fail() { echo "check-flash: $*"; exit 1; }
out=$(openocd -f interface/stlink.cfg -f target/stm32f4x.cfg -c shutdown 2>&1) ||
    fail "OpenOCD does not accept its configuration: $out"
echo "$out" | grep -q "shutdown command invoked" || fail "OpenOCD did not stop where expected: $out"
dfu-util --version > /dev/null 2>&1 || fail "dfu-util does not run"
$MAKE --no-print-directory -s "$XB/rrr-board.bin"
bin=$(wc -c < "$XB/rrr-board.bin")
set -- $(arm-none-eabi-size "$XB/rrr-board.elf" | tail -1)
[ "$bin" -eq $(($1 + $2)) ] || fail "rrr-board.bin is $bin B, the image's flash is $(($1 + $2)) B"
dry=$($MAKE --no-print-directory -n flash 2>/dev/null)
echo "$dry" | grep -q "openocd -f interface/stlink.cfg -f target/stm32f4x.cfg -c \"program $XB/rrr-board.elf verify reset exit\"" ||
    fail "make -n flash does not print the OpenOCD command: $dry"
dry=$($MAKE --no-print-directory -n flash-dfu 2>/dev/null)
echo "$dry" | grep -q "dfu-util -d 0483:df11 -a 0 -s 0x08000000:leave -D $XB/rrr-board.bin" ||
    fail "make -n flash-dfu does not print the dfu-util command: $dry"
echo "check-flash: OpenOCD's configuration parses, dfu-util runs, rrr-board.bin is the image's $bin B, the dry runs print the commands"
