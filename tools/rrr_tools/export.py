"""rrr-export LOG -o OUT: an LCM log to CSV with rrr-sim's column names (OUT ending
in .npz: a NumPy archive with every column)."""
import sys

import numpy as np

from . import cli, logio


def _main(argv):
    p = cli.Parser(prog="rrr-export", description=__doc__.splitlines()[0])
    p.add_argument("log", help="LCM log (lcm-logger format)")
    p.add_argument("-o", "--out", required=True, help="OUT.csv or OUT.npz (written whole, or not at all)")
    a = p.parse_args(argv)
    cli.check_output(a.out, "-o")
    run = logio.read_lcm(a.log, progress=True)
    if len(run["t"]) == 0:
        raise cli.UserError(f"{a.log}: no telemetry in the log (nothing to export)")
    if a.out.endswith(".npz"):
        with cli.atomic_output(a.out, "-o", "wb") as f:
            np.savez(f, **run)
    else:
        cols = logio.COLUMNS
        data = np.column_stack([run[c] for c in cols])
        ints = {"mode", "fault", "compute_ns"}
        with cli.atomic_output(a.out, "-o") as f:
            f.write(",".join(cols) + "\n")
            for row in data:
                f.write(",".join(str(int(v)) if c in ints else f"{v:.10g}" for c, v in zip(cols, row)) + "\n")
    print(f"{a.out}: {len(run['t'])} rows")
    return 0


def main(argv=None):
    return cli.run("rrr-export", _main, argv)


if __name__ == "__main__":
    sys.exit(main())
