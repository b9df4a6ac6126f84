"""Read a run: an LCM log (lcm-logger format) or an rrr-sim CSV, into NumPy columns
named as rrr-sim's CSV names them."""
import csv
import os
import sys

import numpy as np

# rrr-sim's CSV columns, in order (closed loop)
COLUMNS = (["t"] + [f"theta{i}" for i in (1, 2, 3)] + [f"beta{i}" for i in (1, 2, 3)]
           + ["x", "y", "phi"] + [f"u{i}" for i in (1, 2, 3)]
           + [f"beta{i}_hat" for i in (1, 2, 3)] + ["x_hat", "y_hat", "phi_hat"]
           + [f"theta{i}_d" for i in (1, 2, 3)] + ["x_d", "y_d", "phi_d", "mode", "fault", "compute_ns"])


class Run(dict):
    """Columns (NumPy arrays) by name, plus `source` and `info` (run_info args, if any)."""

    def __init__(self, cols, source, info=None, status=None):
        super().__init__(cols)
        self.source = source
        self.info = info
        self.status = status or []

    @property
    def closed_loop(self):
        return "x_hat" in self


def read_csv(path):
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    if not rows:
        raise ValueError(f"{path}: empty")
    head = rows[0]
    data = np.array([[float(v) for v in r] for r in rows[1:] if r], dtype=float)
    if data.size == 0:
        data = np.zeros((0, len(head)))
    return Run({name: data[:, k] for k, name in enumerate(head)}, path)


def read_lcm(path, progress=False):
    """Telemetry of an LCM log as columns. The plant's truth comes from the messages'
    y_true (simulation); outside simulation the measured joints stand in."""
    import lcm
    from . import types as T

    log = lcm.EventLog(path, "r")
    rows, info, status = [], None, []
    n = 0
    size = max(os.path.getsize(path), 1)
    try:
        for ev in log:
            n += 1
            if progress and n % 2000 == 0:
                sys.stderr.write(f"\rreading {path}: {100.0 * log.tell() / size:5.1f} %")
            if ev.channel == T.CH_TELEMETRY:
                rows.append(T.telemetry_t.decode(ev.data))
            elif ev.channel == T.CH_RUN_INFO and info is None:
                info = T.run_info_t.decode(ev.data)
            elif ev.channel == T.CH_STATUS:
                status.append(T.status_t.decode(ev.data))
    except OSError:
        pass  # the Python binding raises at the end of a log
    if progress:
        sys.stderr.write(f"\rreading {path}: {len(rows)} telemetry messages\n")
    cols = {}
    m = len(rows)

    def col(f):
        return np.fromiter((f(r) for r in rows), dtype=float, count=m)

    cols["t"] = col(lambda r: r.utime * 1e-6)
    for i in range(3):
        cols[f"theta{i+1}"] = col(lambda r, i=i: r.theta_true[i] if r.has_truth else r.theta[i])
        cols[f"theta{i+1}_meas"] = col(lambda r, i=i: r.theta[i])
        cols[f"beta{i+1}"] = col(lambda r, i=i: r.y_true[i] if r.has_truth else np.nan)
        cols[f"u{i+1}"] = col(lambda r, i=i: r.u[i])
        cols[f"beta{i+1}_hat"] = col(lambda r, i=i: r.yhat[i])
        cols[f"theta{i+1}_d"] = col(lambda r, i=i: r.theta_d[i])
    for k, name in enumerate(("x", "y", "phi")):
        cols[name] = col(lambda r, k=k: r.y_true[3 + k] if r.has_truth else np.nan)
        cols[f"{name}_hat"] = col(lambda r, k=k: r.yhat[3 + k])
        cols[f"{name}_d"] = col(lambda r, k=k: r.x_d[k])
    cols["mode"] = col(lambda r: r.mode)
    cols["fault"] = col(lambda r: r.fault)
    cols["compute_ns"] = col(lambda r: r.compute_ns)
    cols["seq"] = col(lambda r: r.seq)
    cols["residual"] = col(lambda r: max(abs(v) for v in r.phi_res))
    return Run(cols, path, info=info, status=status)


def read(path, progress=False):
    with open(path, "rb") as f:
        magic = f.read(4)
    if magic == b"\xed\xa1\xda\x01":  # the sync word that starts every lcm-logger event
        return read_lcm(path, progress)
    return read_csv(path)
