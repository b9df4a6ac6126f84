# make qemu-test's debug-path check: gdb-multiarch -batch -x tools/gdb_check.gdb build/cross/rrr-qemu.elf
# (QEMU started with its GDB stub on 127.0.0.1 and halted; tools/gdb_check.sh does both.)
# Stops in the tick at tick 100 of the first scenario and prints the tick counter and the mode.
set pagination off
set confirm off
break rrr_runtime_tick if rt->tick == 100
continue
printf "gdb: tick %u mode %d fault %d\n", rt->tick, (int)rt->safety.mode, (int)rt->safety.fault
delete
kill
