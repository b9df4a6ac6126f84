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


# ---- a live session runs until it is stopped; a signal ends every program cleanly ----------

def _wait_for(path, text, timeout=20):
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        if path.exists() and text in path.read_text():
            return
        time.sleep(0.05)
    raise AssertionError(f"{path}: no '{text}' within {timeout} s")


@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGTERM])
def test_a_signal_ends_rrr_sim_with_its_files(build, tmp_path, sig):
    """rrr-sim --scenario idle --duration 0 --realtime runs until stopped; SIGINT or SIGTERM ends
    it at a tick boundary with its summary and every file complete: the CSV, the summary JSON
    and the file:// LCM log (read back whole: one telemetry message per tick). Before, --duration
    0 was refused and a signal killed the process, leaving only temporary files."""
    csv, js, log = tmp_path / "live.csv", tmp_path / "live.json", tmp_path / "live.lcm"
    p = subprocess.Popen([os.path.join(build, "rrr-sim"), "--scenario", "idle", "--duration", "0", "--realtime",
                          "--csv", str(csv), "--csv-every", "0.001", "--summary-json", str(js),
                          "--lcm", f"file://{log}?mode=w"], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    time.sleep(1.2)
    assert p.poll() is None, "ended by itself"
    p.send_signal(sig)
    out, err = p.communicate(timeout=30)
    assert p.returncode == 0, out + err
    name = "SIGINT" if sig == signal.SIGINT else "SIGTERM"
    assert f"stopped             by {name} at t = " in out, out
    assert "scenario            idle (until stopped at 1000 Hz" in out and "fault               none" in out
    s = json.loads(js.read_text())
    assert s["stopped_by"] == name and s["duration_s"] == 0 and s["end_s"] >= 0.5
    run = logio.read(str(csv))
    ticks = round(s["end_s"] * 1000)
    assert len(run["t"]) == ticks + 1 and abs(run["t"][-1] - s["end_s"]) < 1e-9
    lrun = logio.read(str(log))
    assert len(lrun["t"]) == ticks + 1
    assert not [f for f in os.listdir(tmp_path) if f.startswith(".")]  # no temporary file left


def test_duration_0_needs_a_paced_run_and_idle_lasts_10_s(build, tmp_path):
    p = subprocess.run([os.path.join(build, "rrr-sim"), "--scenario", "idle", "--duration", "0"],
                       capture_output=True, text=True, timeout=30)
    assert p.returncode == 2 and "--duration 0 (until stopped) needs a paced run (--realtime)" in p.stderr
    p = subprocess.run([os.path.join(build, "rrr-sim"), "--scenario", "openloop", "--duration", "0", "--realtime"],
                       capture_output=True, text=True, timeout=30)
    assert p.returncode == 2 and "applies to a closed loop" in p.stderr, p.stderr
    h = subprocess.run([os.path.join(build, "rrr-sim"), "--help"], capture_output=True, text=True).stdout
    assert "idle 10" in h and "0: until stopped" in h
    p = subprocess.run([os.path.join(build, "rrr-sim"), "--scenario", "idle"], capture_output=True, text=True,
                       timeout=60)
    assert p.returncode == 0 and "scenario            idle (10 s at 1000 Hz" in p.stdout


def test_a_signal_ends_a_live_bench(build, tmp_path):
    """The live bench (plant --scenario idle --duration 0 --realtime, board --scenario idle
    --duration 0) waits for commands until stopped: a command after 1 s of rest is obeyed, and
    SIGINT to both (a terminal's Ctrl-C) ends both with exit 0, summaries, the plant's CSV whole."""
    csv, pt, bt = tmp_path / "bench.csv", tmp_path / "plant.txt", tmp_path / "board.txt"
    with open(pt, "w") as po, open(bt, "w") as bo:
        plant = subprocess.Popen([os.path.join(build, "rrr-hil-plant"), "--pty", "--scenario", "idle", "--duration",
                                  "0", "--realtime", "--csv", str(csv), "--command-at", "0.5:arm",
                                  "--command-at", "1.5:setpoint,0.40,0.45,0,1"], stdout=po, stderr=subprocess.STDOUT)
        try:
            _wait_for(pt, "pty: ")
            tty = pt.read_text().split("pty: ")[1].split()[0]
            board = subprocess.Popen([os.path.join(build, "rrr-hil-board"), "--tty", tty, "--scenario", "idle",
                                      "--duration", "0"], stdout=bo, stderr=subprocess.STDOUT)
            time.sleep(3.5)  # the move (from 1.5 s of the bench's run, 1 s long) is over by then
            assert plant.poll() is None and board.poll() is None, pt.read_text() + bt.read_text()
            plant.send_signal(signal.SIGINT)
            board.send_signal(signal.SIGINT)
            assert plant.wait(timeout=30) == 0 and board.wait(timeout=30) == 0, pt.read_text() + bt.read_text()
        finally:
            for p in (plant, board) if "board" in locals() else (plant,):
                if p.poll() is None:
                    p.kill()
                    p.wait()
    pout, bout = pt.read_text(), bt.read_text()
    assert "hil-plant: stopped by SIGINT at tick" in pout, pout
    assert "hil-board: stopped by SIGINT at tick" in bout and "hil-board: fault none" in bout, bout
    assert "commands acknowledged 2 (2 accepted)" in pout, pout
    x = _final(pout)
    assert abs(x[0] - TARGET[0]) < 1e-4 and abs(x[1] - TARGET[1]) < 1e-4, x
    run = logio.read(str(csv))
    assert len(run["t"]) > 300 and np.allclose(np.diff(run["t"]), 0.01, atol=1e-9)


def test_a_signal_ends_rrr_board_sim_with_its_csv(build, tmp_path):
    if not os.access(os.path.join(build, "rrr-board-sim"), os.X_OK):
        pytest.skip("no rrr-board-sim in this build")
    csv = tmp_path / "board.csv"
    p = subprocess.Popen([os.path.join(build, "rrr-board-sim"), "--scenario", "pid", "--duration", "3600", "--csv",
                          str(csv)], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    time.sleep(1.0)
    p.send_signal(signal.SIGTERM)
    out, err = p.communicate(timeout=30)
    assert p.returncode == 0, out + err
    assert "stopped             by SIGTERM at t = " in out, out
    end = float(out.split("stopped             by SIGTERM at t = ")[1].split()[0])
    run = logio.read(str(csv))
    assert 0 < end < 3600 and abs(run["t"][-1] - end) < 0.011


def test_make_live_runs_its_whole_duration(build, tmp_path):
    """make live (here inside a private network namespace: it publishes on LCM's default udpm
    URL) takes LIVE_OPTS and runs its whole duration without a fault on a busy 2-core host,
    where before every paced run faulted "tick overrun" within 50 ms."""
    from test_lcm_udpm import _can_unshare, in_netns
    from rrr_fixtures import ROOT
    if not _can_unshare():
        pytest.skip("needs root, unshare and ip for a private netns")
    if os.path.realpath(build) != os.path.realpath(os.path.join(ROOT, "build")):
        pytest.skip("make live runs the default build")
    js = tmp_path / "live.json"
    env = "env -u MAKEFLAGS -u MAKELEVEL -u MFLAGS"
    p = in_netns(f"cd '{ROOT}' && {env} make --no-print-directory live LIVE_SCENARIO=pd LIVE_DURATION=2 "
                 f"LIVE_OPTS='--summary-json {js}'", timeout=120)
    assert p.returncode == 0, p.stdout + p.stderr
    s = json.loads(js.read_text())
    assert s["fault"] == "ok" and s["ticks_skipped"] == 0 and s["duration_s"] == 2 and s["end_s"] == 2, s
    assert "fault               none" in p.stdout


def _readme_blocks(after):
    """The first two ```sh shown blocks after the paragraph of docs/bring-up.md (the README's
    bench section until issue 31) that starts with `after`, as lists of commands (comments
    stripped)."""
    from rrr_fixtures import ROOT
    text = open(os.path.join(ROOT, "docs", "bring-up.md")).read()
    text = text[text.index(after):]
    blocks, rest = [], text
    while len(blocks) < 2:
        a = rest.index("```sh shown\n") + len("```sh shown\n")
        b = rest.index("```", a)
        blocks.append([ln.split("#")[0].strip() for ln in rest[a:b].splitlines() if ln.split("#")[0].strip()])
        rest = rest[b + 3:]
    return blocks


def test_the_readmes_bench_commands_work_as_written(build, tmp_path):
    """The README's two bench commands, as written (build/ the build, /dev/pts/N the pty the
    plant prints), run the PD scenario over the link to the end: before, the README wrote
    `rrr-hil-plant --pty`, which exits "--scenario is required"."""
    (plant_cmd, board_cmd), _ = _readme_blocks("The hardware-in-the-loop bench, in two terminals")
    assert plant_cmd.startswith("build/rrr-hil-plant --pty") and board_cmd.startswith("build/rrr-hil-board")

    def real(cmd):
        return cmd.replace("build/", build.rstrip("/") + "/", 1).split()
    plant = subprocess.Popen(real(plant_cmd), cwd=tmp_path, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        line = plant.stdout.readline()
        assert line.startswith("pty: "), line + plant.stderr.read()
        board = subprocess.run([a.replace("/dev/pts/N", line.split()[1]) for a in real(board_cmd)], cwd=tmp_path,
                               capture_output=True, text=True, timeout=60)
        out, err = plant.communicate(timeout=60)
    finally:
        if plant.poll() is None:
            plant.kill()
            plant.wait()
    assert plant.returncode == 0 and board.returncode == 0, out + err + board.stdout + board.stderr
    assert "hil-board: fault none" in board.stdout
    assert len(logio.read(str(tmp_path / "hil.csv"))["t"]) == 301


def test_the_readmes_live_bench_works_as_written(build, tmp_path):
    """The README's live bench (LCM's default udpm URL: in a private network namespace), as
    written: it waits for commands, rrr-cmd's arm and 1 s setpoint reach the target, Ctrl-C
    (SIGINT) ends both sides with exit 0."""
    from test_lcm_udpm import URL, _can_unshare, in_netns
    from rrr_fixtures import ROOT
    if not _can_unshare():
        pytest.skip("needs root, unshare and ip for a private netns")
    _, (plant_cmd, board_cmd, cmds) = _readme_blocks("The hardware-in-the-loop bench, in two terminals")
    b = build.rstrip("/") + "/"
    plant_cmd, board_cmd = plant_cmd.replace("build/", b, 1), board_cmd.replace("build/", b, 1)
    cmds = cmds.replace(".venv/", os.path.join(ROOT, ".venv") + "/")
    d = tmp_path
    p = in_netns(f"""
export LCM_DEFAULT_URL='{URL}'
{plant_cmd} > '{d}/plant.txt' 2>&1 &
P=$!
for i in $(seq 50); do grep -q '^pty: ' '{d}/plant.txt' && break; sleep 0.1; done
PTY=$(sed -n 's/^pty: //p' '{d}/plant.txt')
{board_cmd.replace("/dev/pts/N", "$PTY")} > '{d}/board.txt' 2>&1 &
B=$!
sleep 1
{cmds}
sleep 2
kill -INT $P $B
wait $P; echo "plant exit $?"
wait $B; echo "board exit $?"
""", timeout=120)
    pout, bout = (d / "plant.txt").read_text(), (d / "board.txt").read_text()
    assert p.returncode == 0, p.stdout + p.stderr + pout + bout
    assert "arm: accepted" in p.stdout and "setpoint: accepted" in p.stdout, p.stdout + p.stderr
    assert "plant exit 0" in p.stdout and "board exit 0" in p.stdout, p.stdout + pout + bout
    assert "hil-board: fault none" in bout and "stopped by SIGINT" in bout, bout
    x = _final(pout)
    assert abs(x[0] - TARGET[0]) < 1e-4 and abs(x[1] - TARGET[1]) < 1e-4, pout


# ---- the bench's --command-at: every command type, as many as needed -----------------------

def _acks(plant_out):
    """[(command, --command-at's number, result)] from the plant's ack lines, in order."""
    import re
    return [(m.group(1), int(m.group(2)), m.group(3)) for m in
            re.finditer(r"ack of command frame \d+ \((\w+) of --command-at #(\d+) at [0-9.e+-]+ s\): (.*)", plant_out)]


def test_bench_command_at_takes_every_command_type(build, tmp_path):
    """--command-at in rrr-cmd's words, every type the runtime knows, more than 8 of them and
    more at one time than the board takes in a tick (4: the rest go the next tick, none is
    dropped); each is answered by the board, in order, with its result. Before, --command-at
    took setpoint, arm, disarm, stop and clear only, at most 8."""
    seq = ["0.2:arm", "0.3:gains,pd,950,120", "0.5:move,0.40,0.45,0,1", "2.0:stop", "2.1:estop", "2.2:arm",
           "2.3:clear", "2.4:heartbeat", "2.5:save", "2.5:defaults", "2.6:arm", "2.6:gains,pid,2850,100,250/250/240",
           "2.7:setpoint,0.38,0.43,0,1", "2.7:circle,1,1,0.1,1", "4:disarm"] + ["4.1:heartbeat"] * 10
    args = ["--scenario", "idle", "--duration", "4.5"]
    pout, bout, _ = _bench(build, tmp_path, [*args, *[a for c in seq for a in ("--command-at", c)]], args)
    want = [("arm", "ok"), ("gains", "ok"), ("setpoint", "ok"), ("stop", "ok"), ("estop", "ok"),
            ("arm", "not allowed in the current mode"), ("clear", "ok"), ("heartbeat", "ok"),
            ("save", "argument out of range"), ("defaults", "argument out of range"),  # a board's flash: not here
            ("arm", "ok"), ("gains", "ok"), ("setpoint", "ok"), ("circle", "pose unreachable by the legs"),
            ("disarm", "ok")] + [("heartbeat", "ok")] * 10
    got = _acks(pout)
    assert [(c, r) for c, _, r in got] == want, pout
    assert [n for _, n, _ in got] == list(range(1, len(seq) + 1))
    assert f"commands acknowledged {len(seq)} ({len(seq) - 4} accepted)" in pout, pout
    assert "hil-board: fault none" in bout, bout
    x = _final(pout)  # the PID's 1 s move to (0.38, 0.43), then disarmed at rest
    assert abs(x[0] - 0.38) < 1e-3 and abs(x[1] - 0.43) < 1e-3, x


def test_bench_scenario_command(build, tmp_path):
    """--command-at T:scenario,pd: the paper's PD step with its gains, armed first (the board is
    idle), as rrr-sim's scenario command: the target without a fault."""
    args = ["--scenario", "idle", "--duration", "2"]
    pout, bout, _ = _bench(build, tmp_path, [*args, "--command-at", "0:scenario,pd"], args)
    assert [(c, r) for c, _, r in _acks(pout)] == [("gains", "ok"), ("arm", "ok"), ("setpoint", "ok")], pout
    assert "hil-board: fault none" in bout, bout
    x = _final(pout)
    assert abs(x[0] - 0.45) < 1e-4 and abs(x[1] - 0.51) < 1e-4 and abs(x[2]) < 1e-3, x


def test_bench_scenario_after_a_rest(build, tmp_path):
    """The PID scenario commanded after 0.5 s at rest, idle at its start pose, arms and runs the
    circle without a fault. Fails until the stale-encoder rule is fixed on main (issue 30's first
    part: the first tick drives more than 1 V after more than 0.1 s of an unchanged reading)."""
    args = ["--scenario", "idle", "--duration", "2", "--x0", "0.40,0.38,0.02"]
    pout, bout, _ = _bench(build, tmp_path, [*args, "--command-at", "0.5:scenario,pid"], args)
    assert [(c, r) for c, _, r in _acks(pout)] == [("gains", "ok"), ("arm", "ok"), ("circle", "ok")], pout
    assert "hil-board: fault none" in bout, bout


def test_bench_forwards_every_lcm_command(build, tmp_path):
    """Over LCM (udpm, private namespace) the bench forwards what rrr-cmd sends: arm, gains, a
    1 s setpoint, stop, and the scenario command (its gains, arm and motion, answered once), as
    rrr-sim takes them: the PID's circle from idle after the stop, then the PD's step from the
    running circle, to its target. Before, `rrr-cmd scenario pd` on the bench was "unknown
    command type 8"."""
    from test_lcm_udpm import URL, _can_unshare, in_netns
    from rrr_fixtures import ROOT
    if not _can_unshare():
        pytest.skip("needs root, unshare and ip for a private netns")
    d, cmd = tmp_path, os.path.join(ROOT, ".venv", "bin", "rrr-cmd") + f" --lcm '{URL}'"
    p = in_netns(f"""
'{build}/rrr-hil-plant' --pty --scenario idle --duration 0 --realtime --lcm '{URL}' > '{d}/plant.txt' 2>&1 &
P=$!
for i in $(seq 50); do grep -q '^pty: ' '{d}/plant.txt' && break; sleep 0.1; done
'{build}/rrr-hil-board' --tty $(sed -n 's/^pty: //p' '{d}/plant.txt') --scenario idle --duration 0 > '{d}/board.txt' 2>&1 &
B=$!
sleep 0.5
{cmd} arm; {cmd} gains pd 950 120; {cmd} setpoint 0.40 0.45 0 --time 1; sleep 1.5; {cmd} stop
{cmd} scenario pid; sleep 0.5
{cmd} scenario pd; sleep 1.5
kill -INT $P $B; wait $P; wait $B
""", timeout=120)
    pout, bout = (d / "plant.txt").read_text(), (d / "board.txt").read_text()
    out = p.stdout
    assert p.returncode == 0, out + p.stderr + pout + bout
    for c in ("arm", "gains", "setpoint", "stop", "scenario"):
        assert f"{c}: accepted" in out, out + pout
    assert out.count("scenario: accepted") == 2, out
    assert "commands acknowledged 9 (9 accepted); LCM commands forwarded 9" in pout, pout  # 4, 3 and 2 frames
    assert "LCM commands forwarded" in pout
    assert "hil-board: fault none" in bout, bout
    x = _final(pout)
    assert abs(x[0] - 0.45) < 1e-4 and abs(x[1] - 0.51) < 1e-4, pout
