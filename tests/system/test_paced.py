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


# ---- the serial bench: the board's deadlines are the board's -------------------------------

def _bench(build, tmp_path, plant_args, board_args, stop_plant=(), stop_board=(), name="b"):
    """rrr-hil-plant --pty PLANT_ARGS --csv with rrr-hil-board --tty BOARD_ARGS; SIGSTOP'ed for
    each (at, length) [s of wall time after the board started] in stop_plant / stop_board.
    Returns (plant stdout, board stdout, the plant's CSV as a run)."""
    csv = tmp_path / f"{name}.csv"
    plant = subprocess.Popen([os.path.join(build, "rrr-hil-plant"), "--pty", "--csv", str(csv), *plant_args],
                             stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        line = plant.stdout.readline()
        assert line.startswith("pty: "), line + plant.stderr.read()
        board = subprocess.Popen([os.path.join(build, "rrr-hil-board"), "--tty", line.split()[1], *board_args],
                                 stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        t0 = time.monotonic()
        events = sorted([(a, n, plant) for a, n in stop_plant] + [(a, n, board) for a, n in stop_board],
                        key=lambda e: e[0])
        for at, length, proc in events:
            time.sleep(max(0.0, t0 + at - time.monotonic()))
            proc.send_signal(signal.SIGSTOP)
            time.sleep(length)
            proc.send_signal(signal.SIGCONT)
        bout, berr = board.communicate(timeout=120)
        pout, perr = plant.communicate(timeout=120)
    finally:
        for p in (plant, board) if "board" in locals() else (plant,):
            if p.poll() is None:  # never leave a bench process behind a failed test
                p.kill()
                p.wait()
    assert plant.returncode == 0 and board.returncode == 0, pout + perr + bout + berr
    return pout, bout, logio.read(str(csv))


def _final(plant_out):
    return [float(v) for v in plant_out.split("final pose ")[1].split()[:3]]


TARGET = (0.40, 0.45, 0.0)


@pytest.mark.parametrize("rest", [0.1, 0.5, 2.0])
def test_paced_bench_moves_after_rests(build, tmp_path, rest):
    """The issue's paced bench (rrr-hil-plant --realtime --missed-max 50 with rrr-hil-board):
    ARM, a rest, then a 1 s move, with the plant stopped 0.1 s and the board 0.1 s in the middle
    of the move (both within the link's 200 ms timeouts). It reaches the target without a fault,
    on the unpaced bench's path. Before, the paced plant moved on by the wall clock through the
    host's late wake-ups while the board's ticks did not, its watchdog cut the voltages in the
    first gap of two, and the board latched "joint does not move as its drive makes it"."""
    t_arm, t_cmd = 0.2, 0.2 + rest
    end = t_cmd + 1.5
    common = ["--scenario", "idle", "--duration", f"{end:g}", "--command-at", f"{t_arm:g}:arm",
              "--command-at", f"{t_cmd:g}:setpoint,{TARGET[0]},{TARGET[1]},{TARGET[2]},1"]
    board = ["--scenario", "idle", "--duration", f"{end:g}"]
    pout, bout, run = _bench(build, tmp_path, [*common, "--realtime", "--missed-max", "50"], board,
                             stop_plant=[(t_cmd + 0.3, 0.1)], stop_board=[(t_cmd + 0.7, 0.1)], name="paced")
    assert "hil-board: fault none" in bout, pout + bout
    assert "commands acknowledged 2 (2 accepted)" in pout, pout
    assert "host stalls" in pout, pout
    x = _final(pout)
    assert abs(x[0] - TARGET[0]) < 1e-4 and abs(x[1] - TARGET[1]) < 1e-4 and abs(x[2] - TARGET[2]) < 1e-3, x
    upout, ubout, urun = _bench(build, tmp_path, common, board, name="unpaced")
    assert "hil-board: fault none" in ubout
    assert len(run["t"]) == len(urun["t"]) == round(end * 100) + 1  # every row: no tick skipped
    for k in ("x", "y", "phi", "u1", "u2", "u3"):
        assert np.allclose(run[k], urun[k], rtol=0, atol=1e-9), k  # the same run, whatever the host did


@pytest.mark.parametrize("rest", [0.1, 0.5, 2.0])
def test_paced_bench_steps_after_rests(build, tmp_path, rest):
    """A step (move time 0) after a rest ARMED reaches the target without a fault. Fails until
    the stale-encoder rule judges the time driven with an unchanged reading (issue 30's first
    part, fixed on main): today the step's first tick drives more than 1 V before the counter
    can move, after more than 0.1 s unchanged, and faults "implausible encoder reading"."""
    t_arm, t_cmd = 0.2, 0.2 + rest
    end = t_cmd + 1.5
    pout, bout, run = _bench(build, tmp_path, [
        "--scenario", "idle", "--duration", f"{end:g}", "--realtime", "--command-at", f"{t_arm:g}:arm",
        "--command-at", f"{t_cmd:g}:setpoint,{TARGET[0]},{TARGET[1]},{TARGET[2]},0"],
        ["--scenario", "idle", "--duration", f"{end:g}"], stop_plant=[(t_cmd + 0.2, 0.1)])
    assert "hil-board: fault none" in bout, pout + bout
    x = _final(pout)
    assert abs(x[0] - TARGET[0]) < 1e-4 and abs(x[1] - TARGET[1]) < 1e-4 and abs(x[2] - TARGET[2]) < 1e-3, x


def test_a_gap_on_the_bench_is_the_boards_gap(build, tmp_path):
    """The robot's own late tick on the bench plant (--inject overrun=20) is a gap the board
    sees: the next frame's tick jumps by 20, the board bridges it (--missed-max 30) and the path
    is rrr-sim's with the same gap. Before, the plant moved 21 ticks while the frame said one."""
    args = ["--scenario", "pd", "--duration", "1", "--inject", "overrun=20:1@0.5", "--missed-max", "30"]
    pout, bout, run = _bench(build, tmp_path, args, ["--scenario", "pd", "--duration", "1", "--missed-max", "30"])
    assert "hil-board: fault none" in bout, pout + bout
    csv = tmp_path / "sim.csv"
    subprocess.run([os.path.join(build, "rrr-sim"), *args, "--csv", str(csv)], check=True, capture_output=True)
    ref = logio.read(str(csv))
    assert len(run["t"]) == len(ref["t"])
    for k in ("t", "x", "y", "phi"):
        assert np.allclose(run[k], ref[k], rtol=0, atol=1e-6), k
