"""Paced runs on a busy host (issue 30): a simulated robot cannot be hurt by the host. A stall of
the process stops simulated time (the plant waits for the controller), is measured and reported,
and leaves the run the robot's run: the same path as the unpaced run of the same configuration.
Nothing here asserts timing beyond what the stalls the tests make themselves imply."""
import json
import os
import signal
import subprocess
import time

import numpy as np
import pytest

from rrr_tools import logio


def _stalled_run(build, tmp_path, args, stalls, name="rt"):
    """rrr-sim ARGS --realtime with a CSV of every tick, SIGSTOP'ed for each (at, length) in
    stalls (seconds of wall time from the start); returns (stdout, the CSV as a run, wall time)."""
    csv = tmp_path / f"{name}.csv"
    js = tmp_path / f"{name}.json"
    p = subprocess.Popen([os.path.join(build, "rrr-sim"), *args, "--realtime", "--csv", str(csv),
                          "--csv-every", "0.001", "--summary-json", str(js)], stdout=subprocess.PIPE, text=True)
    t0 = time.monotonic()
    for at, length in stalls:
        time.sleep(max(0.0, t0 + at - time.monotonic()))
        p.send_signal(signal.SIGSTOP)
        time.sleep(length)
        p.send_signal(signal.SIGCONT)
    out, _ = p.communicate(timeout=60)
    wall = time.monotonic() - t0
    assert p.returncode == 0, out
    return out, logio.read(str(csv)), json.loads(js.read_text()), wall


def _unpaced(build, tmp_path, args):
    csv = tmp_path / "unpaced.csv"
    p = subprocess.run([os.path.join(build, "rrr-sim"), *args, "--csv", str(csv), "--csv-every", "0.001"],
                       capture_output=True, text=True, timeout=60)
    assert p.returncode == 0, p.stdout + p.stderr
    return logio.read(str(csv))


@pytest.mark.parametrize("args", [("--scenario", "pd", "--duration", "1.5"),
                                  ("--scenario", "pid", "--duration", "1.5"),
                                  ("--scenario", "idle", "--duration", "1.5")])
def test_a_host_stall_stops_simulated_time(build, tmp_path, args):
    """Two SIGSTOPs (0.3 s mid-step, 0.1 s later) of a paced run: no fault, no tick skipped, the
    stalls reported (text and JSON histogram), and the plant's path the unpaced run's, tick for
    tick. Before, the PD step faulted "tick overrun" at the first stall and the plant moved on
    through it with the voltages held."""
    out, run, js, wall = _stalled_run(build, tmp_path, args, [(0.3, 0.3), (0.9, 0.1)])
    assert "fault               none" in out, out
    assert "ticks skipped" not in out, out
    assert js["fault"] == "ok" and js["ticks_skipped"] == 0 and js["paced"] is True
    # both stalls measured: at least the two, the longest about 0.3 s (a busy host adds its own)
    assert js["host_stalls"] >= 2, out
    assert 0.25 <= js["host_stall_max_s"], out
    assert js["host_stall_total_s"] >= 0.35, out
    assert "host stalls" in out and "lateness" in out
    edges, hist = js["late_hist_edges_us"], js["late_hist"]
    assert len(hist) == len(edges) + 1 and sum(hist) == 1500  # one wake-up per boundary
    assert sum(h for e, h in zip([0] + edges, hist) if e >= 2e5) >= 1  # the 0.3 s one, >= 200 ms
    # the run stays the robot's: every tick there, the path the unpaced one's
    assert len(run["t"]) == 1501 and np.allclose(np.diff(run["t"]), 1e-3, atol=1e-9)
    ref = _unpaced(build, tmp_path, args)
    for k in ("x", "y", "phi", "theta1", "theta2", "theta3", "u1", "u2", "u3", "x_hat", "mode", "fault"):
        assert np.allclose(run[k], ref[k], rtol=0, atol=1e-12), k
    assert wall >= 1.5 + 0.35  # the stalls were not simulated: the run took them on top


def test_an_injected_overrun_is_still_the_robots(build, tmp_path):
    """The robot's own late tick (--inject overrun) is what the skip machinery is for: paced or
    not, it skips its boundaries and, driving, is an overrun fault."""
    args = ("--scenario", "pd", "--duration", "0.5", "--inject", "overrun=20:1@0.2")
    out, run, js, _ = _stalled_run(build, tmp_path, args, [])
    assert "fault               tick overrun (deadline missed) at t = 0.2" in out, out
    assert js["ticks_skipped"] == 20, out
