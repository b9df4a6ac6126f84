#!/usr/bin/env python3
"""The fixed-point build against double in the paper's closed-loop scenarios (issue 8).

Runs rrr-sim from a double build and from a REAL=fixed build on the same scenario (same
plant, same seed, same encoder noise), and compares the platform's path (the plant's x, y:
the robot's truth, not the estimate) tick by tick:
  PD (step to the target):   max |path difference| <= 0.1 mm
  PID (the circle):          RMS |path difference| <= 0.2 mm
and in both runs of the fixed build the estimator must converge (the RMS of |yhat - y| over
the last second <= 1e-4). Prints the figures; exit status 1 when a bound is exceeded.

usage: compare_fixed.py DOUBLE_BUILD FIXED_BUILD [OUTDIR]
"""
import csv
import math
import os
import subprocess
import sys

BOUNDS = {"pd": ("max", 0.1e-3), "pid": ("rms", 0.2e-3)}


def run(build, scenario, out):
    csv_path = os.path.join(out, f"{os.path.basename(build.rstrip('/'))}-{scenario}.csv")
    p = subprocess.run([os.path.join(build, "rrr-sim"), "--scenario", scenario, "--csv", csv_path,
                        "--csv-every", "0.001"], capture_output=True, text=True, check=False)
    if p.returncode != 0:
        sys.exit(f"compare_fixed: {build}/rrr-sim --scenario {scenario} failed:\n{p.stdout}{p.stderr}")
    with open(csv_path, newline="") as f:
        rows = list(csv.DictReader(f))
    return rows, p.stdout


def main():
    if len(sys.argv) < 3:
        sys.exit(__doc__)
    dbl, fix = sys.argv[1], sys.argv[2]
    out = sys.argv[3] if len(sys.argv) > 3 else fix
    os.makedirs(out, exist_ok=True)
    ok = True
    for scenario, (kind, bound) in BOUNDS.items():
        a, _ = run(dbl, scenario, out)
        b, text = run(fix, scenario, out)
        if len(a) != len(b) or not a:
            sys.exit(f"compare_fixed: {scenario}: {len(a)} rows in double, {len(b)} in fixed")
        d = [math.hypot(float(p["x"]) - float(q["x"]), float(p["y"]) - float(q["y"])) for p, q in zip(a, b)]
        dphi = max(abs(float(p["phi"]) - float(q["phi"])) for p, q in zip(a, b))
        du = max(abs(float(p[f"u{i}"]) - float(q[f"u{i}"])) for p, q in zip(a, b) for i in (1, 2, 3))
        dmax, drms = max(d), math.sqrt(sum(v * v for v in d) / len(d))
        # the estimator at rest: the RMS over the last second of max_k |yhat_k - y_k| (one sample
        # alone is the encoders' quantisation at wherever the joints came to rest: up to 1.6e-4
        # in every build, double included)
        t_end = float(b[-1]["t"])
        tail = [max(abs(float(q[f"{k}_hat"]) - float(q[k])) for k in ("beta1", "beta2", "beta3", "x", "y", "phi"))
                for q in b if float(q["t"]) >= t_end - 1.0]
        est = math.sqrt(sum(v * v for v in tail) / len(tail))
        faults = {q["fault"] for q in b} - {"0"}
        measured = dmax if kind == "max" else drms
        good = measured <= bound and est <= 1e-4 and not faults
        ok &= good
        print(f"{scenario:3s} fixed vs double: path max {dmax * 1e3:.4f} mm, RMS {drms * 1e3:.4f} mm "
              f"(bound: {kind} {bound * 1e3:.1f} mm), phi max {dphi:.2e} rad, voltage max {du:.3f} V; "
              f"fixed estimator |yhat - y| over the last second, RMS {est:.2e}; {'ok' if good else 'FAILED'}")
        if faults:
            print(f"    faults in the fixed run: {sorted(faults)}\n{text}")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
