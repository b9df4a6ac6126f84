#!/bin/sh
# The cross-built firmware in QEMU talking to rrr-hil-plant over the emulated USART2
# (a QEMU chardev on a 127.0.0.1 socket). Compares the platform's path with the host
# build at REAL=float, in process. Usage: qemu_hil.sh ELF HIL_PLANT HOST_FLOAT_SIM PYTHON
set -eu
ELF=$1; PLANT=$2; SIM=$3; PY=$4
D=$(mktemp -d)
PORT=$($PY -c 'import socket; s=socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1]); s.close()')
timeout 300 qemu-system-arm -M netduinoplus2 -nographic -semihosting-config enable=on,target=native \
    -chardev socket,id=link,host=127.0.0.1,port=$PORT,server=on,wait=off,nodelay=on -monitor none \
    -serial null -serial chardev:link -kernel "$ELF" 2> "$D/qemu.txt" &
QEMU=$!
"$PLANT" --connect-port $PORT --scenario pd --truth-csv "$D/hil.csv" > "$D/plant.txt"
rc=0; wait $QEMU || rc=$?
cat "$D/qemu.txt" "$D/plant.txt"
"$SIM" --scenario pd --csv "$D/host.csv" > /dev/null
$PY - "$D/hil.csv" "$D/host.csv" <<'PYEOF'
import csv, sys
a = list(csv.DictReader(open(sys.argv[1]))); b = list(csv.DictReader(open(sys.argv[2])))
d = max(max(abs(float(x["x"]) - float(y["x"])), abs(float(x["y"]) - float(y["y"]))) for x, y in zip(a, b))
ok = len(a) == len(b) == 301 and d <= 1e-4
print(f"qemu-hil: {len(a)} rows, max |path(M4F over the link) - path(host float in process)| = {d:.3g} m -> "
      + ("agree" if ok else "DIFFER"))
sys.exit(0 if ok else 1)
PYEOF
rm -rf "$D"
[ $rc = 0 ] || { echo "qemu-hil: QEMU exit code $rc"; exit 1; }
