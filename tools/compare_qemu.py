"""Compare the platform's path of the emulated MCU run (QEMU's semihosting output) with the
host build of the same numeric type (REAL=float for the M4F, REAL=fixed for the M3): the same
scenarios, the same plant step (1 ms), the same sensing.
Usage: compare_qemu.py QEMU_OUTPUT HOST_RRR_SIM [TOL_M].  Exit 0 when every scenario agrees to
TOL_M (default 1e-4 m; the path is printed in micrometres)."""
import csv
import os
import subprocess
import sys
import tempfile

TOL = 1e-4  # m
RUNS = {"pd": ["--scenario", "pd", "--duration", "3"], "pid": ["--scenario", "pid", "--duration", "1.5"]}


def main():
    qemu_out, sim = sys.argv[1], sys.argv[2]
    tol = float(sys.argv[3]) if len(sys.argv) > 3 else TOL
    path, instr, ok = {}, {}, False
    with open(qemu_out) as f:
        for line in f:
            w = line.split()
            if w and w[0] == "P":
                path.setdefault(w[1], {})[int(w[2])] = (int(w[3]) * 1e-6, int(w[4]) * 1e-6, int(w[5]) * 1e-6)
            elif w and w[0] == "I":
                instr[w[1]] = tuple(int(v) for v in w[2:5])
            elif w == ["OK"]:
                ok = True
    if not ok:
        print("qemu-test: the emulated run did not end with OK", file=sys.stderr)
        return 1
    bad = 0
    for name, args in RUNS.items():
        with tempfile.TemporaryDirectory() as d:
            out = os.path.join(d, "host.csv")
            subprocess.run([sim, *args, "--plant-step", "1e-3", "--csv", out, "--csv-every", "0.01"],
                           check=True, capture_output=True)
            with open(out) as f:
                rows = list(csv.DictReader(f))
        worst, n = 0.0, 0
        for r in rows:
            ms = int(round(float(r["t"]) * 1000))
            if ms in path.get(name, {}):
                x, y, _ = path[name][ms]
                worst = max(worst, abs(x - float(r["x"])), abs(y - float(r["y"])))
                n += 1
        lo, med, hi = instr.get(name, (0, 0, 0))
        verdict = "agree" if n > 0 and worst <= tol else "DIFFER"
        print(f"qemu-test {name}: {n} points, max |path(MCU) - path(host {os.path.basename(os.path.dirname(sim))})| "
              f"= {worst:.3g} m (bound {tol:g}) -> {verdict}; "
              f"instructions per tick min {lo} median {med} max {hi}")
        bad |= verdict != "agree"
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
