"""rrr-export LOG -o OUT: an LCM log to CSV with rrr-sim's column names (OUT ending
in .npz: a NumPy archive with every column)."""
import argparse
import sys

import numpy as np

from . import logio


def main(argv=None):
    p = argparse.ArgumentParser(prog="rrr-export", description=__doc__.splitlines()[0])
    p.add_argument("log", help="LCM log (lcm-logger format)")
    p.add_argument("-o", "--out", required=True, help="OUT.csv or OUT.npz")
    a = p.parse_args(argv)
    try:
        run = logio.read_lcm(a.log, progress=True)
    except OSError as e:
        print(f"rrr-export: {e}", file=sys.stderr)
        return 2
    if a.out.endswith(".npz"):
        np.savez(a.out, **run)
    else:
        cols = logio.COLUMNS
        data = np.column_stack([run[c] for c in cols]) if len(run["t"]) else np.zeros((0, len(cols)))
        ints = {"mode", "fault", "compute_ns"}
        with open(a.out, "w") as f:
            f.write(",".join(cols) + "\n")
            for row in data:
                f.write(",".join(str(int(v)) if c in ints else f"{v:.10g}" for c, v in zip(cols, row)) + "\n")
    print(f"{a.out}: {len(run['t'])} rows")
    return 0


if __name__ == "__main__":
    sys.exit(main())
