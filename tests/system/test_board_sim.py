"""rrr-board-sim: the F405 board's own main and HAL on the register simulation, commanded over
its simulated USART2 as a bench PC commands a board (COMMAND frames through the receive
interrupt, applied at the tick boundary, answered with ACK frames).

Against rrr-sim: the board boots in BOOT at rest on its jig (0.36, 0.38, 0.2), which it is not
told, and `--scenario pd|pid` is `--command-at 0:scenario,pd|pid` with a JIG at the jig's pose
first, as the robot's host sends it: the JIG, the gains and the ARM arrive in the first ticks,
the motion in the second, so the board's tick k + 2 is rrr-sim's tick k with the same start
(`--x0 0.36,0.38,0.2 --est-init-error 0,...`, the board's PWM `--pwm-steps 4200`). Not to the
digit: the JIG references each reading to the jig's joint angle, where rrr-sim reads the
count's middle, so the board's readings differ from rrr-sim's by a constant below half a count
(3.1e-5 rad) a joint, and the hold probes come at other ticks. The paths then agree within
PATH_TOL (measured: the PD step 8e-5 m and 3.6e-4 rad over 5 s, the circle 4.3e-5 m and 2e-4
rad; the circle also reaches the board in binary32).

Seeded random faults: each draw (scenario, kind, joint, time) must trip on the same fault at the
same tick (two ticks on for the board; on the circle within two ticks more), or both run clean,
on the same path until the first of the two trips. Overruns are drawn
at 1 ms: a longer one trips the simulated HAL's watchdog (2 ticks, outputs off) but not the
board's IWDG (10.1 ms, a reset), two different watchdogs by design.

Live path (issue 30): commands reaching the running board after rests of several lengths."""
import csv
import json
import os
import random
import re
import subprocess

import pytest

import live_judge

KINDS = ["encoder-stuck", "encoder-glitch={n}", "motor-open", "overrun={ms}"]
SHIFT = 2  # ticks from power-on to the scenario's motion over the USART
PATH_TOL = (2e-4, 1e-3)
TRIP_TOL = 0.1  # [s] a fault's detection, board against rrr-sim (the same constant; 49 ms measured)  # [m, rad]: the board against rrr-sim, the JIG's reading constant (above)
JIG_AT = 0.05  # [s] the host's JIG at the jig's pose in the live runs (_live)
HOME = (0.36, 0.38, 0.2)
TARGET = (0.40, 0.45, 0.0)
PLANT_COLS = ["theta1", "theta2", "theta3", "beta1", "beta2", "beta3", "x", "y", "phi", "u1", "u2", "u3"]


def _board(build):
    b = os.path.join(build, "rrr-board-sim")
    if not os.access(b, os.X_OK):
        pytest.skip("rrr-board-sim is not built (the fixed-point build has no board)")
    return b


def _run(prog, args, out=None):
    extra = ["--csv", out, "--csv-every", "0.001"] if out else []
    p = subprocess.run([prog, *args, *extra], capture_output=True, text=True, timeout=120)
    assert p.returncode == 0, f"{prog} {' '.join(args)}: {p.stdout}{p.stderr}"
    return p.stdout


def _rows(path):
    with open(path) as f:
        return list(csv.DictReader(f))


def _fault(stdout, board):
    for line in stdout.splitlines():
        if board and line.startswith("mode, fault"):
            rest = line.split(",", 2)[2].strip()
            if " at t = " not in rest:
                return [rest, None]
            what, t = rest.rsplit(" at t = ", 1)
            return [what, float(t.split()[0])]
        if not board and line.startswith("fault "):
            rest = line[len("fault"):].strip()
            if rest == "none":
                return ["ok", None]
            what, t = rest.split(" at t = ", 1)
            return [what, float(t.split()[0])]
    raise AssertionError("no fault line in:\n" + stdout)


def _sim_args(scen):
    args = ["--scenario", scen, "--pwm-steps", "4200", "--est-init-error", "0,0,0,0,0,0"]
    return args + (["--x0", ",".join(map(str, HOME))] if scen == "pid" else [])


def _same_plant_path(board_rows, sim_rows, shift, until=None):
    """The board's rows from tick `shift` on are rrr-sim's from tick 0 (the times `shift` ms
    apart), the platform's pose within PATH_TOL (the JIG's reading constant: the docstring
    above); returns the largest differences (m, rad)."""
    n = min(len(sim_rows), len(board_rows) - shift, len(sim_rows) if until is None else until)
    assert n > 40
    worst = [0.0, 0.0]
    for k in range(n):
        b, s = board_rows[k + shift], sim_rows[k]
        assert abs(float(b["t"]) - float(s["t"]) - shift * 1e-3) < 1e-9
        d = ((float(b["x"]) - float(s["x"])) ** 2 + (float(b["y"]) - float(s["y"])) ** 2) ** 0.5
        e = abs(float(b["phi"]) - float(s["phi"]))
        assert d < PATH_TOL[0] and e < PATH_TOL[1], f"tick {k}: board {b}, rrr-sim {s}"
        worst = [max(worst[0], d), max(worst[1], e)]
    return worst


@pytest.mark.parametrize("scen", ["pd", "pid"])
def test_scenario_is_rrr_sims_path(build, tmp_path, scen):
    board = _board(build)
    out = _run(board, ["--scenario", scen, "--duration", "5.002"], str(tmp_path / "b.csv"))
    assert "mode, fault         RUNNING, ok" in out, out
    assert "4 frames sent, 4 acknowledged (4 accepted)" in out, out
    assert out.startswith("board-sim: ack of command frame 1 (jig of --command-at #1 at 0 s) at t = 0.002 s: ok"), out
    _run(os.path.join(build, "rrr-sim"), _sim_args(scen) + ["--duration", "5"], str(tmp_path / "s.csv"))
    worst = _same_plant_path(_rows(tmp_path / "b.csv"), _rows(tmp_path / "s.csv"), SHIFT)
    print(f"{scen}: the board's path within {worst[0]:.2g} m and {worst[1]:.2g} rad of rrr-sim's")


@pytest.mark.parametrize("seed", range(24))
def test_board_hal_trips_as_the_simulated_hal(build, tmp_path, seed):
    board = _board(build)
    rnd = random.Random(1000 + seed)
    scen = rnd.choice(["pd", "pid"])
    kind = rnd.choice(KINDS).format(n=rnd.choice([-40000, -7, 13, 900, 25000]), ms=1)
    joint, at = rnd.randint(1, 3), round(rnd.uniform(0.05, 0.9), 3)
    b = _run(board, ["--scenario", scen, "--duration", "1.002", "--inject", f"{kind}:{joint}@{at + SHIFT * 1e-3:.3f}"],
             str(tmp_path / "b.csv"))
    s = _run(os.path.join(build, "rrr-sim"), _sim_args(scen) + ["--duration", "1", "--inject", f"{kind}:{joint}@{at:.3f}"],
             str(tmp_path / "s.csv"))
    fb, fs = _fault(b, True), _fault(s, False)
    spec = f"{scen} {kind}:{joint}@{at}"
    assert fb[0] == fs[0], f"{spec}: board {fb}, simulated HAL {fs}"
    until = None
    if fs[1] is not None:  # within TRIP_TOL: the JIG's reading constant moves the detection
        d = fb[1] - SHIFT * 1e-3 - fs[1]
        print(f"{spec}: {fs[0]}, the board {1e3 * d:+.0f} ms from rrr-sim")
        assert abs(d) <= TRIP_TOL, f"{spec}: board {fb}, simulated HAL {fs}"
        until = int(round(min(fs[1], fb[1] - SHIFT * 1e-3) * 1000)) + 1  # then both coast, outputs off
    _same_plant_path(_rows(tmp_path / "b.csv"), _rows(tmp_path / "s.csv"), SHIFT, until)


# ---- the live path: commands at the running board after rests -------------------------------

ACK = re.compile(r"^board-sim: ack of command frame (\d+) \((\w+) of --command-at #(\d+) at ([0-9.e+-]+) s\) "
                 r"at t = ([0-9.]+) s: (.*)$")


def _live(build, tmp_path, duration, commands, name="live"):
    """rrr-board-sim --scenario idle with a JIG at the jig's pose at JIG_AT (the board boots in
    BOOT) and then these --command-at lines; returns (stdout, the acks of these lines as (type,
    line, answer, t), the CSV rows of every tick)."""
    args = ["--scenario", "idle", "--duration", f"{duration:g}", "--command-at", f"{JIG_AT:g}:jig,{','.join(map(str, HOME))}"]
    for c in commands:
        args += ["--command-at", c]
    out = _run(_board(build), args, str(tmp_path / f"{name}.csv"))
    acks = [(m.group(2), int(m.group(3)) - 1, m.group(6), float(m.group(5)))
            for m in map(ACK.match, out.splitlines()) if m]
    assert acks[0][:3] == ("jig", 0, "ok"), out
    assert "register model      no error" in out, out
    return out, acks[1:], _rows(tmp_path / f"{name}.csv")


def _at(rows, t):
    return rows[int(round(t * 1000))]


def _near(row, pose, pos=1e-4, ang=1e-3):
    x, y, phi = float(row["x"]), float(row["y"]), float(row["phi"])
    return abs(x - pose[0]) < pos and abs(y - pose[1]) < pos and abs(phi - pose[2]) < ang


@pytest.mark.parametrize("move", [0, 1])
@pytest.mark.parametrize("rest", [0, 0.1, 0.5, 2.0])
def test_step_or_move_after_a_rest(build, tmp_path, rest, move):
    """ARM at 0.3 s, then after a rest ARMED a step (move 0) or a 1 s move to TARGET: both acked
    in the tick they arrive, the board holds still while it rests (the hold probe's few counts),
    reaches the target and ends without a fault. Where the robot is still exactly at rest when the
    motion arrives (rests up to 0.1 s, before the hold probe moves it), the step's and the move's
    paths are rrr-sim's within PATH_TOL (the move starts from the board's estimate at ARM, not
    from the true pose)."""
    t_arm, t_cmd = 0.3, 0.3 + rest
    end = t_cmd + 1.5
    out, acks, rows = _live(build, tmp_path, end, [f"{t_arm:g}:arm",
                                                   f"{t_cmd:g}:setpoint,{TARGET[0]},{TARGET[1]},{TARGET[2]},{move}"])
    assert "mode, fault         RUNNING, ok" in out, out
    assert [a[:3] for a in acks] == [("arm", 1, "ok"), ("setpoint", 2, "ok")], out
    assert abs(acks[0][3] - t_arm - 0.002) < 1e-9 and abs(acks[1][3] - t_cmd - 0.002) < 1e-9, acks
    assert all(r["fault"] == "0" for r in rows)
    # IDLE, then ARMED (RUNNING at once when the motion arrives with the ARM)
    assert _at(rows, t_arm)["mode"] == "1" and _at(rows, t_arm + 0.001)["mode"] == ("2" if rest == 0 else "4")
    for k in range(int(round(t_arm * 1000)) + 1, int(round(t_cmd * 1000)) + 1):  # the rest: held
        assert rows[k]["mode"] == "4" and _near(rows[k], HOME, 2e-4, 2e-3), rows[k]
    assert _at(rows, t_cmd + 0.001)["mode"] == "2"
    assert _near(rows[-1], TARGET), rows[-1]
    if rest <= 0.1:
        sim = ["--scenario", "pd", "--xd", ",".join(map(str, TARGET)), "--pwm-steps", "4200",
               "--est-init-error", "0,0,0,0,0,0", "--duration", "1.4"] + (["--move", "1"] if move else [])
        _run(os.path.join(build, "rrr-sim"), sim, str(tmp_path / "s.csv"))
        ref, k0 = _rows(tmp_path / "s.csv"), int(round(t_cmd * 1000)) + 1
        _same_plant_path(rows, ref, k0)


@pytest.mark.parametrize("rest", [0.1, 0.5, 2.0])
def test_scenario_pid_after_a_rest(build, tmp_path, rest):
    """`scenario,pid` sent to a board resting IDLE (gains, ARM, the circle: three frames over two
    ticks), and to one resting ARMED (no ARM: the gains and the circle): the circle is followed
    without a fault, within 1 mm of the desired pose once the PID has pulled in (from 2 s after
    the command; it starts 0.06 m away, at the home pose)."""
    for armed in (0, 1):
        t_cmd = 0.3 + rest
        cmds = (["0.3:arm"] if armed else []) + [f"{t_cmd:g}:scenario,pid"]
        out, acks, rows = _live(build, tmp_path, t_cmd + 4, cmds, name=f"pid{armed}")
        want = [("arm", 1, "ok")] if armed else []
        want += [("gains", 1 + armed, "ok")] + ([] if armed else [("arm", 1, "ok")]) + [("circle", 1 + armed, "ok")]
        assert [a[:3] for a in acks] == want, out
        assert "mode, fault         RUNNING, ok" in out, out
        worst = max(((float(r["x"]) - float(r["x_d"])) ** 2 + (float(r["y"]) - float(r["y_d"])) ** 2) ** 0.5
                    for r in rows[int(round((t_cmd + 2) * 1000)):])
        assert worst < 1e-3, worst


def test_stop_estop_clear_sequences(build, tmp_path):
    """ESTOP in the middle of a move: the outputs off in the next tick and latched (ARM refused)
    until CLEAR; then ARM and a step reach the target. STOP: IDLE, the outputs off; after a rest
    IDLE, ARM and a step after 0.5 s ARMED reach the target again, no fault anywhere."""
    t = {"arm": 0.3, "move": 0.4, "estop": 0.8, "arm2": 0.9, "clear": 1.0, "arm3": 1.1, "step": 1.2,
         "stop": 2.5, "arm4": 3.0, "step2": 3.5}
    back = ",".join(map(str, HOME))
    cmds = [f"{t['arm']}:arm", f"{t['move']}:move,{TARGET[0]},{TARGET[1]},{TARGET[2]},1", f"{t['estop']}:estop",
            f"{t['arm2']}:arm", f"{t['clear']}:clear", f"{t['arm3']}:arm",
            f"{t['step']}:setpoint,{TARGET[0]},{TARGET[1]},{TARGET[2]}", f"{t['stop']}:stop", f"{t['arm4']}:arm",
            f"{t['step2']}:setpoint,{back}"]
    out, acks, rows = _live(build, tmp_path, 5.0, cmds)
    answers = [a[2] for a in acks]
    assert answers == ["ok", "ok", "ok", "not allowed in the current mode", "ok", "ok", "ok", "ok", "ok", "ok"], out
    k = int(round(t["estop"] * 1000)) + 1
    assert rows[k]["mode"] == "5" and all(rows[j][u] in ("0", "-0") for j in range(k, k + 100) for u in ("u1", "u2", "u3"))
    assert all(r["mode"] == "5" for r in rows[k:int(round(t["clear"] * 1000)) + 1])  # latched: ARM refused
    assert _at(rows, t["clear"] + 0.001)["mode"] == "1"
    assert _near(_at(rows, t["stop"]), TARGET), _at(rows, t["stop"])
    ks = int(round(t["stop"] * 1000)) + 1
    assert all(r["mode"] == "1" and r["u1"] in ("0", "-0") for r in rows[ks:int(round(t["arm4"] * 1000)) + 1])
    assert _near(rows[-1], HOME), rows[-1]
    assert all(r["fault"] == "0" for r in rows) and "mode, fault         RUNNING, ok" in out, out


def test_every_command_type_and_refusals(build, tmp_path):
    """Every command type the runtime and the board know reaches the board and is answered; a bad
    one is refused with its reason and changes nothing: a setpoint while IDLE, an unreachable
    pose, gains that violate their conditions, SAVE while ARMED; the board keeps holding and then
    follows a valid move and a circle, no fault."""
    cmds = ["0.1:setpoint,0.4,0.45,0", "0.15:heartbeat", "0.2:gains,pd,950,120", "0.25:save", "0.26:defaults",
            "0.3:arm", "0.35:setpoint,5,5,0", "0.36:gains,pd,1e9,0", "0.37:save", "0.4:setpoint,0.40,0.45,0,1",
            "1.6:circle,0.30,0.40,0.12,1.5707963", "3.0:disarm", "3.1:gains,pid,2850,100,250",
            "3.2:gains,pd,950/950/900,120"]
    out, acks, rows = _live(build, tmp_path, 3.3, cmds)
    assert [(a[0], a[2]) for a in acks] == [
        ("setpoint", "not allowed in the current mode"), ("heartbeat", "ok"), ("gains", "ok"), ("save", "ok"),
        ("defaults", "ok"), ("arm", "ok"), ("setpoint", "pose unreachable by the legs"),
        ("gains", "gains violate their conditions: the PD needs Kp, Kd > 0, each joint damped at least 0.70, "
                  "(Kd + D_s) / (2 sqrt(Kp r^2 Jm)), and its ringing within the estimate's reach"),
        ("save", "not allowed in the current mode"),
        ("setpoint", "ok"), ("circle", "ok"), ("disarm", "ok"), ("gains", "ok"), ("gains", "ok")], out
    assert "15 frames sent, 15 acknowledged (11 accepted)" in out, out  # and the JIG
    for k in range(301, 400):  # the refusals left it holding
        assert rows[k]["mode"] == "4" and _near(rows[k], HOME, 2e-4, 2e-3), rows[k]
    assert _near(_at(rows, 1.55), TARGET), _at(rows, 1.55)
    assert all(r["fault"] == "0" for r in rows)
    assert _at(rows, 3.0)["mode"] == "2" and rows[-1]["mode"] == "1", rows[-1]


def test_watchdog_reset_is_reported_and_the_board_goes_on(build, tmp_path):
    """An overrun of 12 ms while driving (the IWDG's period is 10.1 ms): the watchdog resets the
    board, which boots again as a real board does, reports the reset flags (IWDGRSTF) and refuses
    to drive until CLEAR. The summary and --summary-json name the reset (time, flags) and keep
    the fault it latched after the CLEAR; the commands after it are answered. A command sent
    while the board's code was held (the overrun) was in its RAM when it reset: never answered,
    and said so."""
    js = tmp_path / "s.json"
    # the robot on a jig no longer stands on it after the reset: CLEAR leaves it in BOOT, ARM is
    # "not homed" until JIG says where it is (here where the step left it)
    cmds = ["0.505:stop", "0.8:setpoint,0.36,0.38,0.2", "1.0:clear", "1.05:arm", "1.08:jig,0.45,0.51,0", "1.1:arm",
            "1.2:setpoint,0.36,0.38,0.2,0.5"]
    args = ["--scenario", "pd", "--inject", "overrun=12:1@0.5", "--duration", "2", "--summary-json", str(js)]
    out = _run(_board(build), args + [a for c in cmds for a in ("--command-at", c)], str(tmp_path / "r.csv"))
    acks = [(m.group(2), m.group(6)) for m in map(ACK.match, out.splitlines()) if m]
    assert acks[:4] == [("jig", "ok"), ("gains", "ok"), ("arm", "ok"), ("setpoint", "ok")], out  # the scenario
    assert acks[4:] == [("setpoint", "not allowed in the current mode"), ("clear", "ok"),
                        ("arm", "not homed: the robot's pose is unknown (HOME it; on its jig, JIG it)"), ("jig", "ok"),
                        ("arm", "ok"), ("setpoint", "ok")], out
    assert "board-sim: the watchdog reset the board at t = 0.5101 s" in out, out
    assert re.search(r"^watchdog reset      at 0\.5101 s; bridges off since 0\.5020 s; the board reported IWDGRSTF "
                     r"at boot; 1 command frames cut off$", out, re.M), out
    assert ("board-sim: command frame 5 (stop of --command-at #2 at 0.505 s) was not answered: the watchdog reset "
            "the board before it answered") in out, out
    assert re.search(r"^faults latched      1: first the board restarted other than at power-on .* at t = 0\.51\d s "
                     r"\(value 32\); none latched at the end \(cleared\)$", out, re.M), out
    s = json.loads(js.read_text())
    assert s["watchdog_resets"] == 1 and s["resets"][0]["flags_named"] == "IWDGRSTF", s
    assert abs(s["resets"][0]["t_s"] - 0.5101) < 1e-4 and s["resets"][0]["flags"] == 32, s
    assert s["fault"].startswith("the board restarted") and s["fault_value"] == 32 and s["faults_latched"] == 1, s
    assert s["fault_at_end"] == "ok" and s["mode_at_end"] == "running", s
    assert s["commands_sent"] == 11 and s["commands_answered"] == 10 and s["commands_unanswered"] == 1, s
    assert s["resets"][0]["commands_cut_off"] == 1 and s["resets"][0]["off_home_m"] > 0.1, s
    rows = _rows(tmp_path / "r.csv")  # by time: the ticks the overrun held back have no row
    between = [r for r in rows if 0.5115 < float(r["t"]) < 1.0995]
    assert len(between) > 580
    # the outputs off from the reset until the ARM after CLEAR; the board said FAULT meanwhile
    assert all(r[u] in ("0", "-0") for r in between for u in ("u1", "u2", "u3")), between[0]
    assert all(r["mode"] == "3" for r in between if float(r["t"]) < 1.0)
    assert [r for r in rows if abs(float(r["t"]) - 1.5) < 1e-6][0]["mode"] == "2"


@pytest.mark.parametrize("ms,clear_at", [(1, 0.5005), (5, 0.505)])
def test_a_fault_cleared_in_the_same_loop_is_recorded(build, tmp_path, ms, clear_at):
    """A fault the tick latches and a CLEAR that the board applies right after it, in the same
    turn of its loop (before the next idle point): the run's record still has it (before, such
    a fault vanished: "faults latched 0", `fault` ok). An outside test's case."""
    out = _run(_board(build), ["--scenario", "pd", "--duration", "1", "--inject", f"overrun={ms}:1@0.5",
                               "--command-at", f"{clear_at}:clear"])
    assert re.search(rf"^faults latched      1: first tick overrun \(deadline missed\) at t = 0\.50\d s \(value {ms}\); "
                     r"none latched at the end \(cleared\)$", out, re.M), out


REF_ROBOT = "robots/paper-referenced.yaml"


@pytest.mark.parametrize("start", ["2.25,-2.75,-0.95", "2.0,-2.9,-0.9"])
def test_referenced_board_homes_from_where_it_powered_up(build, tmp_path, start):
    """Issue 32 on the board: the image for a referenced robot (its referencing, as `make cross
    ROBOT=robots/paper-referenced.yaml` builds it) powers up at a start it is not told, its
    counters at 0, in BOOT. ARM is refused "not homed"; HOME over the USART homes it through the
    timers' index capture, each reference within a count of the plant's truth and as rrr-sim's
    homing from the same start finds it (the same firmware on the simulated HAL); then ARM and a
    move reach the target without a fault."""
    js, sim_js = tmp_path / "b.json", tmp_path / "s.json"
    cmds = ["0.1:arm", "0.2:home", "20:arm", "20.1:move,0.36,0.38,0.2,2"]
    out = _run(_board(build), ["--scenario", "idle", "--robot", REF_ROBOT, "--start-joints", start,
                               "--duration", "23", "--summary-json", str(js)]
               + [a for c in cmds for a in ("--command-at", c)], str(tmp_path / "r.csv"))
    acks = [(m.group(2), m.group(6)) for m in map(ACK.match, out.splitlines()) if m]
    assert acks == [("arm", "not homed: the robot's pose is unknown (HOME it; on its jig, JIG it)"),
                    ("home", "ok"), ("arm", "ok"), ("setpoint", "ok")], out
    s = json.loads(js.read_text())
    h = s["homing"]
    assert h["result"] == "ok" and h["joint"] is None and h["homings"] == 1, s
    assert all(abs(e) <= 1.0 for e in h["reference_error_counts"]), h
    assert h["pose_error_m"] < 1e-3, h
    assert s["faults_latched"] == 0 and s["fault_at_end"] == "ok" and s["mode_at_end"] == "running", s
    assert s["register_model_errors"] == 0, s
    rows = _rows(tmp_path / "r.csv")
    assert rows[50]["mode"] == "0", rows[50]  # BOOT until HOME
    assert _near(rows[-1], HOME, 1e-3, 1e-2), rows[-1]
    _run(os.path.join(build, "rrr-sim"), ["--scenario", "idle", "--home", "--robot", REF_ROBOT, "--start-joints",
                                          start, "--duration", "16", "--summary-json", str(sim_js)])
    sim = json.loads(sim_js.read_text())["homing"]
    assert sim["result"] == "ok", sim
    assert abs(h["time_s"] - sim["time_s"]) < 0.1, (h, sim)
    for b, r in zip(h["reference_error_counts"], sim["reference_error_counts"]):
        assert abs(b - r) < 0.01, (h, sim)


@pytest.mark.parametrize("where", ["boot", "idle", "driving"])
def test_a_counter_that_jumped_can_be_jigged_again(build, tmp_path, where):
    """A counter that jumps 50 counts and stays so (an outside test's case): in BOOT the
    readings after it are judged against it, so a JIG and ARM then work; held IDLE with a pose,
    the jump latches "implausible encoder reading" (the counts are in doubt); driving, it trips
    as before; either way CLEAR goes to BOOT and a JIG references the robot again. Before, every
    later reading was judged against the last good one: JIG and ARM were refused for ever."""
    at = {"boot": 0.1, "idle": 0.5, "driving": 1.0}[where]
    cmds = [] if where == "boot" else ["0.05:jig,0.36,0.38,0.2"]
    cmds += ["0.1:arm", "0.2:setpoint,0.45,0.51,0"] if where == "driving" else []
    cmds += ["1.5:clear", "1.6:jig,0.36,0.38,0.2" if where != "driving" else "1.6:jig,0.45,0.51,0", "1.7:arm",
             "1.8:setpoint,0.40,0.45,0"]
    out = _run(_board(build), ["--scenario", "idle", "--duration", "3", "--inject", f"encoder-glitch=50:1@{at}"]
               + [a for c in cmds for a in ("--command-at", c)])
    acks = [(m.group(2), m.group(6)) for m in map(ACK.match, out.splitlines()) if m]
    assert acks[-3:] == [("jig", "ok"), ("arm", "ok"), ("setpoint", "ok")], out
    assert "mode, fault         RUNNING, ok" in out, out
    if where != "boot":
        assert re.search(rf"^faults latched      1: first implausible encoder reading at t = {at:.3f} s", out, re.M), out


def test_homed_board_reset_homes_again(build, tmp_path):
    """A homed, referenced board that the watchdog resets (a stall while it holds after a move):
    it boots in BOOT with the reset latched, forgets that it was homed ("homed" is never kept),
    refuses ARM until CLEAR and then "not homed"; HOME homes it again from where it stood, each
    reference within a count of the truth, and ARM and a move reach the target."""
    js = tmp_path / "b.json"
    cmds = ["0.2:home", "18:arm", "18.1:move,0.36,0.38,0.2,1", "20.5:arm", "20.6:clear", "20.7:arm", "20.8:home",
            "40:arm", "40.1:move,0.40,0.45,0,1"]
    out = _run(_board(build), ["--scenario", "idle", "--robot", REF_ROBOT, "--start-joints", "2.25,-2.75,-0.95",
                               "--stall-at", "20", "--duration", "42", "--summary-json", str(js)]
               + [a for c in cmds for a in ("--command-at", c)], str(tmp_path / "r.csv"))
    acks = [(m.group(2), m.group(6)) for m in map(ACK.match, out.splitlines()) if m]
    assert acks == [("home", "ok"), ("arm", "ok"), ("setpoint", "ok"), ("arm", "not allowed in the current mode"),
                    ("clear", "ok"), ("arm", "not homed: the robot's pose is unknown (HOME it; on its jig, JIG it)"),
                    ("home", "ok"), ("arm", "ok"), ("setpoint", "ok")], out
    assert "the rebooted board is in BOOT (its counters restart at 0 where the robot stands): CLEAR, then HOME" in out
    s = json.loads(js.read_text())
    h = s["homing"]
    assert s["watchdog_resets"] == 1 and h["homings"] == 2 and h["result"] == "ok", s
    assert all(abs(e) <= 1.0 for e in h["reference_error_counts"]), h
    assert s["fault_at_end"] == "ok" and s["mode_at_end"] == "running", s
    rows = _rows(tmp_path / "r.csv")
    after = [r for r in rows if 20.02 < float(r["t"]) < 20.8]
    assert after and all(r["mode"] in ("0", "3") and r["u1"] in ("0", "-0") for r in after), after[0]
    assert _near(rows[-1], TARGET, 1e-3, 1e-2), rows[-1]


@pytest.mark.parametrize("joint", [1, 2, 3])
def test_referenced_board_refuses_a_dead_index(build, tmp_path, joint):
    """A dead index (index-dead from power-up) on each joint: HOME is refused "no index edge",
    naming the joint, and the board stays in FAULT with the outputs off."""
    js = tmp_path / "b.json"
    out = _run(_board(build), ["--scenario", "idle", "--robot", REF_ROBOT, "--start-joints", "2.25,-2.75,-0.95",
                               "--inject", f"index-dead:{joint}@0", "--command-at", "0.2:home", "--duration", "30",
                               "--summary-json", str(js)], str(tmp_path / "r.csv"))
    s = json.loads(js.read_text())
    assert s["homing"]["result"].startswith("no index edge"), s
    assert s["homing"]["joint"] == joint, s
    assert s["mode_at_end"] == "fault" and s["fault_value"] == joint, s
    assert re.search(rf"^homing              refused at t = [0-9.]+ s \([0-9.]+ s after HOME\): no index edge .*, "
                     rf"joint {joint}$", out, re.M), out
    rows = _rows(tmp_path / "r.csv")
    assert all(r[u] in ("0", "-0") for r in rows[-100:] for u in ("u1", "u2", "u3")), rows[-1]


def test_unreferenced_board_boots_unknown_and_needs_a_jig(build, tmp_path):
    """The default image (robots/paper.yaml, no referencing): the board boots in BOOT, though the
    robot stands on its jig (it takes no pose for granted); HOME is refused (a configuration
    without referencing), ARM and a motion "not homed" until a JIG says where it stands, then
    ARM and a step reach the target. --start-joints is refused (a referenced robot's)."""
    cmds = ["0.1:home", "0.2:arm", "0.25:setpoint,0.40,0.45,0", "0.3:jig,0.36,0.38,0.2", "0.35:arm",
            "0.4:setpoint,0.40,0.45,0"]
    out = _run(_board(build), ["--scenario", "idle", "--duration", "1.5"]
               + [a for c in cmds for a in ("--command-at", c)], str(tmp_path / "r.csv"))
    acks = [(m.group(2), m.group(6)) for m in map(ACK.match, out.splitlines()) if m]
    assert acks[0][0] == "home" and acks[0][1].endswith("needs no homing"), out
    assert acks[1] == ("arm", "not homed: the robot's pose is unknown (HOME it; on its jig, JIG it)"), out
    assert acks[2][0] == "setpoint" and acks[2][1] != "ok", out
    assert acks[3:] == [("jig", "ok"), ("arm", "ok"), ("setpoint", "ok")], out
    rows = _rows(tmp_path / "r.csv")
    assert all(r["mode"] == "0" and r[u] in ("0", "-0") for r in rows[:300] for u in ("u1", "u2", "u3")), rows[0]
    assert _near(rows[-1], TARGET), rows[-1]
    p = subprocess.run([_board(build), "--scenario", "idle", "--start-joints", "2.25,-2.75,-0.95"],
                       capture_output=True, text=True, timeout=60)
    assert p.returncode == 2 and "--start-joints needs a referenced robot" in p.stderr, p.stderr


def test_jig_after_a_reset_then_faults_from_the_motions_first_ms(build, tmp_path):
    """Seeded live sequences on the board's own main after a watchdog reset: CLEAR (BOOT), a rest,
    JIG where the robot stands, a hold IDLE, ARM, a hold, then a step or a move; each run without
    a fault (acked, no fault, on the target) and with one drawn from the motion's first ms on (a
    frozen counter, a jump, an open motor, two or three open at once): caught, and the platform
    within the 5 mm bar of the fault-free run's path until the outputs went off; or, where the
    fault came before the ARM or the motion reached the board (2 ms after it is sent), that
    command refused and the robot held where it was.
    RRR_BOARD_LIVE_RUNS draws more."""
    rnd = random.Random(0x51C)
    runs = int(os.environ.get("RRR_BOARD_LIVE_RUNS", "12"))
    worst, held = 0.0, 0
    for k in range(runs):
        t_stall = 0.1 + 0.3 * rnd.random()
        t_clear = t_stall + 0.05
        t_jig = t_clear + 10 ** rnd.uniform(-2.5, 0.3)
        t_arm = t_jig + (0.0 if rnd.random() < 0.3 else 10 ** rnd.uniform(-3, 0.3))
        t_go = t_arm + (0.0 if rnd.random() < 0.3 else 10 ** rnd.uniform(-3, 0.3))
        move = 0 if rnd.random() < 0.5 else round(rnd.uniform(0.3, 1.2), 3)
        end = t_go + max(move, 0.5) + 1.0
        cmds = [f"{t_clear:.4f}:clear", f"{t_jig:.4f}:jig,{HOME[0]},{HOME[1]},{HOME[2]}", f"{t_arm:.4f}:arm",
                f"{t_go:.4f}:setpoint,{TARGET[0]},{TARGET[1]},{TARGET[2]},{move}"]
        base = ["--scenario", "idle", "--duration", f"{end:.4f}", "--stall-at", f"{t_stall:.4f}"]
        base += [a for c in cmds for a in ("--command-at", c)]
        what = f"run {k}: {' '.join(base)}"
        out = _run(_board(build), base, str(tmp_path / "ref.csv"))
        acks = [(m.group(2), m.group(6)) for m in map(ACK.match, out.splitlines()) if m]
        assert acks == [("clear", "ok"), ("jig", "ok"), ("arm", "ok"), ("setpoint", "ok")], what + "\n" + out
        ref = _rows(tmp_path / "ref.csv")
        t_ok = t_clear + 0.003  # the reset's fault latched until the CLEAR
        assert all(r["fault"] == "0" for r in ref if float(r["t"]) > t_ok), what
        assert _near(ref[-1], TARGET, 1e-3, 1e-2), (what, ref[-1])
        onset, inject = live_judge.draw_inject(rnd, t_go)  # the motion's first 0.5 to 100 ms
        fargs = base + [a for i in inject for a in ("--inject", i)]
        what = f"run {k}: {' '.join(fargs)}"
        out = _run(_board(build), fargs, str(tmp_path / "f.csv"))
        fa = [(m.group(2), m.group(6), float(m.group(5))) for m in map(ACK.match, out.splitlines()) if m]
        refused = [a for a in fa if a[1] != "ok"]  # a reading gone bad before the ARM or the motion
        assert not refused or refused[0][0] in ("arm", "setpoint"), f"{what}: {refused}"
        dev = live_judge.judge(_rows(tmp_path / "f.csv"), ref, onset, refused[0][2] if refused else None, t_ok, what)
        held += dev is None
        worst = max(worst, dev or 0.0)
    print(f"board after a reset, JIG: {runs} sequences, {runs - held} faults caught, worst {worst * 1e3:.2f} mm; "
          f"{held} refused the ARM or the motion (the fault came first) and held")


def test_faults_at_a_fast_moves_end_live(build, tmp_path):
    """Seeded live sequences on the board's own main: ARM after a rest of 1 ms to 3 s, a hold of
    as long, then the fastest move the drive allows (0.1 to 0.15 s) to the PD target, and a frozen
    counter or an open motor on a drawn joint from the move's last 20 ms to 50 ms after its end,
    where the joints settle and reverse under the move's last large voltages and a still reading
    starts while the velocity is known worst: caught, and within the 5 mm bar of the fault-free
    run's path. Before the second still mean (firmware/estimation/drive_observer.h) 5 of 200 such
    runs cost 6.0 to 9.6 mm, all joint 2's counter frozen 32 to 44 ms after the move's end.
    RRR_BOARD_FAST_RUNS draws more."""
    rnd = random.Random(7)
    runs = int(os.environ.get("RRR_BOARD_FAST_RUNS", "30"))
    worst, worst_what = 0.0, ""
    for k in range(runs):
        t_arm = 0.01 + 10 ** rnd.uniform(-3, 0.5)
        t_go = t_arm + 10 ** rnd.uniform(-3, 0.5)
        move = round(rnd.uniform(0.1, 0.15), 3)
        end = t_go + move + 1.0
        cmds = [f"0.005:jig,{HOME[0]},{HOME[1]},{HOME[2]}", f"{t_arm:.4f}:arm",
                f"{t_go:.4f}:setpoint,{TARGET[0]},{TARGET[1]},{TARGET[2]},{move}"]
        base = ["--scenario", "idle", "--duration", f"{end:.4f}"]
        base += [a for c in cmds for a in ("--command-at", c)]
        out = _run(_board(build), base, str(tmp_path / "ref.csv"))
        acks = [(m.group(2), m.group(6)) for m in map(ACK.match, out.splitlines()) if m]
        assert acks == [("jig", "ok"), ("arm", "ok"), ("setpoint", "ok")], f"run {k}: {' '.join(base)}\n{out}"
        ref = _rows(tmp_path / "ref.csv")
        assert all(r["fault"] == "0" for r in ref), f"run {k}: {' '.join(base)}"
        onset = round(t_go + move + rnd.uniform(-0.02, 0.05), 4)
        inject = f"{rnd.choice(['encoder-stuck', 'motor-open'])}:{rnd.randrange(1, 4)}@{onset:.4f}"
        fargs = base + ["--inject", inject]
        what = f"run {k}: {' '.join(fargs)}"
        _run(_board(build), fargs, str(tmp_path / "f.csv"))
        dev = live_judge.judge(_rows(tmp_path / "f.csv"), ref, onset, None, 0.0, what)
        if dev > worst:
            worst, worst_what = dev, what
    print(f"board, a fast move's end: {runs} faults caught, worst {worst * 1e3:.2f} mm ({worst_what})")
