"""Read a run: an LCM log (lcm-logger format) or an rrr-sim CSV, into NumPy columns
named as rrr-sim's CSV names them."""
import os
import sys

import numpy as np
from struct import error as struct_error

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


OPENLOOP_COLUMNS = COLUMNS[:13]
LINE_MAX = 4096  # bytes in a CSV line


def read_csv(path):
    """An rrr-sim CSV: the open-loop or closed-loop columns, every row whole and numeric."""
    from .cli import UserError
    try:
        with open(path, newline="", encoding="ascii", errors="strict") as f:
            text = f.read(64 << 20)
            if f.read(1):
                raise UserError(f"{path}: larger than 64 MiB")
    except UnicodeDecodeError as e:
        raise UserError(f"{path}: not an rrr-sim CSV (byte {e.start} is not text)") from None
    except OSError as e:
        raise UserError(f"{path}: {e.strerror or e}") from None
    if "\0" in text:
        raise UserError(f"{path}: not an rrr-sim CSV (a NUL byte)")
    lines = text.splitlines()
    if not lines:
        raise UserError(f"{path}: empty (expected rrr-sim's CSV header)")
    head = lines[0].split(",")
    if head[:len(OPENLOOP_COLUMNS)] != OPENLOOP_COLUMNS:
        missing = [c for c in OPENLOOP_COLUMNS if c not in head]
        raise UserError(f"{path}: not an rrr-sim CSV (missing columns: {', '.join(missing) or 'order differs'})")
    if len(head) > len(OPENLOOP_COLUMNS) and head != COLUMNS:
        missing = [c for c in COLUMNS if c not in head]
        raise UserError(f"{path}: not a closed-loop rrr-sim CSV (missing columns: "
                        f"{', '.join(missing) or 'order differs'})")
    data = []
    for n, line in enumerate(lines[1:], start=2):
        if not line:
            continue
        if len(line) > LINE_MAX:
            raise UserError(f"{path}:{n}: a line longer than {LINE_MAX} bytes")
        fields = line.split(",")
        if len(fields) != len(head):
            raise UserError(f"{path}:{n}: {len(fields)} fields, expected {len(head)}")
        try:
            row = [float(v) for v in fields]
        except ValueError:
            raise UserError(f"{path}:{n}: a field that is not a number") from None
        if not all(np.isfinite(row)):
            raise UserError(f"{path}:{n}: a field that is not finite")
        data.append(row)
    arr = np.array(data, dtype=float) if data else np.zeros((0, len(head)))
    return Run({name: arr[:, k] for k, name in enumerate(head)}, path)


def read_lcm(path, progress=False):
    """Telemetry of an LCM log as columns. The plant's truth comes from the messages'
    y_true (simulation); outside simulation the measured joints stand in."""
    import lcm
    from . import types as T
    from .cli import UserError, input_file

    input_file(path, "LCM log")
    size = os.path.getsize(path)
    try:
        log = lcm.EventLog(path, "r")
    except (OSError, IOError, ValueError) as e:
        raise UserError(f"{path}: cannot open the log: {e}") from None
    rows, info, status = [], None, []
    tty = progress and sys.stderr.isatty()
    cr, nl = ("\r", "") if tty else ("", "\n")
    n = 0
    good = 0  # where the last whole event ended: each must follow the last exactly
    decoders = {T.CH_TELEMETRY: T.telemetry_t, T.CH_RUN_INFO: T.run_info_t, T.CH_STATUS: T.status_t}
    try:
        for ev in log:
            at = log.tell()
            if at - good != 28 + len(ev.channel.encode()) + len(ev.data):
                break  # LCM's reader skipped bytes to the next sync word
            good = at
            n += 1
            if progress and n % 2000 == 0:
                # on a terminal one line rewritten in place; elsewhere (a pipe, a file) a line each
                sys.stderr.write(f"{cr}reading {path}: {100.0 * at / max(size, 1):5.1f} %{nl}")
            kind = decoders.get(ev.channel)
            if kind is None:
                continue
            try:
                msg = kind.decode(ev.data)
            except (ValueError, KeyError, IndexError, TypeError, struct_error) as e:
                raise UserError(f"{path}: event {n} on {ev.channel} does not decode ({e})") from None
            if ev.channel == T.CH_TELEMETRY:
                rows.append(msg)
            elif ev.channel == T.CH_RUN_INFO and info is None:
                info = msg
            elif ev.channel == T.CH_STATUS:
                status.append(msg)
    except OSError:
        pass  # the Python binding raises at the end of a log, and at a truncated event
    if good != size:
        raise UserError(f"{path}: truncated or corrupt at byte {good} of {size}, after {n} events")
    if progress:
        sys.stderr.write(f"{cr}reading {path}: {len(rows)} telemetry messages\n")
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
    from .cli import input_file
    input_file(path)
    with open(path, "rb") as f:
        magic = f.read(4)
    if magic == b"\xed\xa1\xda\x01":  # the sync word that starts every lcm-logger event
        return read_lcm(path, progress)
    return read_csv(path)
