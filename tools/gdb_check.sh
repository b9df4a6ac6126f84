#!/bin/sh
# The debug path, checked: the QEMU image halted at reset with its GDB stub on 127.0.0.1,
# gdb-multiarch attached in batch mode (tools/gdb_check.gdb) stops in rrr_runtime_tick at tick
# 100 of the PD scenario and reads the tick counter and the mode, which must be 100 and
# RUNNING (2) with no fault. Usage: gdb_check.sh ELF PYTHON
set -eu
ELF=$1; PY=$2
PORT=$($PY -c 'import socket; s=socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1]); s.close()')
D=$(mktemp -d)
timeout 300 qemu-system-arm -M netduinoplus2 -nographic -semihosting-config enable=on,target=native \
    -icount shift=0 -monitor none -gdb tcp:127.0.0.1:$PORT -S -kernel "$ELF" > "$D/qemu.txt" 2>&1 &
QEMU=$!
trap 'kill $QEMU 2>/dev/null || true; rm -rf "$D"' EXIT
# the stub listens once QEMU is up: connect when it does (at most 10 s)
i=0
until $PY -c "import socket,sys; socket.create_connection(('127.0.0.1', $PORT), 0.2).close()" 2>/dev/null; do
    i=$((i + 1))
    [ $i -lt 100 ] || { echo "gdb-check: QEMU's GDB stub never listened on 127.0.0.1:$PORT"; cat "$D/qemu.txt"; exit 1; }
    sleep 0.1
done
timeout 120 gdb-multiarch -nx -batch -ex "target remote 127.0.0.1:$PORT" -x tools/gdb_check.gdb "$ELF" \
    > "$D/gdb.txt" 2>&1 || true
line=$(grep '^gdb: ' "$D/gdb.txt" || true)
if [ "$line" = "gdb: tick 100 mode 2 fault 0" ]; then
    echo "gdb-check: stopped in rrr_runtime_tick, read tick 100, mode RUNNING, no fault -> ok"
else
    echo "gdb-check: expected 'gdb: tick 100 mode 2 fault 0', got '${line:-nothing}'; gdb said:"
    cat "$D/gdb.txt"
    exit 1
fi
