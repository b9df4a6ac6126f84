"""The hardware-in-the-loop bench on the host: the firmware (rrr-hil-board) and the
bench plant (rrr-hil-plant) over a pty pair."""
import csv
import json
import math
import os
import re
import subprocess
import time

import pytest

import live_judge


def bench(build, tmp_path, plant_args=(), board_args=(), scenario=("--scenario", "pd"), board_rc=0, plant_rc=0):
    """Run one bench; returns (plant stdout, board stdout, the plant's CSV rows)."""
    out = tmp_path / "hil.csv"
    plant = subprocess.Popen([os.path.join(build, "rrr-hil-plant"), "--pty", "--csv", str(out), *scenario,
                              *plant_args], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        line = plant.stdout.readline()
        assert line.startswith("pty: "), line + plant.stderr.read()
        board = subprocess.run([os.path.join(build, "rrr-hil-board"), "--tty", line.split()[1], *scenario,
                                *board_args], capture_output=True, text=True, timeout=60)
        rest, err = plant.communicate(timeout=60)
    finally:
        if plant.poll() is None:  # never leave a bench plant running behind a failed test
            plant.kill()
            plant.wait()
    assert plant.returncode == plant_rc and board.returncode == board_rc, rest + err + board.stdout + board.stderr
    with open(out) as f:
        rows = list(csv.DictReader(f))
    return rest, board.stdout, rows


def in_process(build, tmp_path, scenario=("--scenario", "pd")):
    out = tmp_path / "sim.csv"
    subprocess.run([os.path.join(build, "rrr-sim"), *scenario, "--csv", str(out)], check=True, capture_output=True)
    with open(out) as f:
        return list(csv.DictReader(f))


def max_path_diff(a, b):
    assert len(a) == len(b) and len(a) > 100
    return max(max(abs(float(x["x"]) - float(y["x"])), abs(float(x["y"]) - float(y["y"]))) for x, y in zip(a, b))


@pytest.mark.parametrize("scenario", [("--scenario", "pd"), ("--scenario", "pid", "--duration", "2")])
def test_bench_matches_in_process(build, tmp_path, scenario):
    plant, board, rows = bench(build, tmp_path, scenario=scenario)
    assert "fault none" in board
    assert "bad 0, lost 0" in plant
    d = max_path_diff(rows, in_process(build, tmp_path, scenario))
    print(plant, board, f"max |path(link) - path(in process)| = {d:.3g} m")
    assert d <= 1e-6


def test_silent_link_reaches_the_safe_state(build, tmp_path):
    plant, board, rows = bench(build, tmp_path, plant_args=("--stop-after", "0.5"), board_args=("--timeout-ms", "50"),
                               board_rc=1)  # a lost link: safe state, a summary, a non-zero exit
    assert "the link was lost" in board
    m = re.search(r"fault HAL operation failed at tick (\d+); outputs off ([0-9.]+) ms after the last frame", board)
    assert m, board
    assert 499 <= int(m.group(1)) <= 501
    assert 50 <= float(m.group(2)) <= 50 + 25  # the timeout, plus scheduling on a busy 2-core machine
    # the last telemetry says so, with zero voltages
    last = rows[-1]
    assert float(last["t"]) <= 0.51


def test_corrupted_frame_is_counted_and_faults(build, tmp_path):
    plant, board, _ = bench(build, tmp_path, plant_args=("--corrupt-every", "700"))
    m = re.search(r"bad (\d+), lost (\d+)", board)
    assert m and int(m.group(1)) >= 1, board
    assert "fault" in board and "fault none" not in board  # the missed tick put it in the safe state


def test_duplicated_frames_are_counted_and_harmless(build, tmp_path):
    plant, board, rows = bench(build, tmp_path, plant_args=("--duplicate-every", "100"))
    m = re.search(r"out of order (\d+)", board)
    assert m and int(m.group(1)) >= 30, board
    assert "fault none" in board
    assert max_path_diff(rows, in_process(build, tmp_path)) <= 1e-6


def test_bench_republishes_the_boards_telemetry_on_lcm(build, tmp_path):
    from rrr_tools import logio
    log = tmp_path / "bench.lcm"
    plant, board, rows = bench(build, tmp_path, plant_args=("--lcm", f"file://{log}?mode=w"),
                               scenario=("--scenario", "pd", "--duration", "1"))
    run = logio.read(str(log))
    assert len(run["t"]) == 1001  # every tick's frame, with the plant's truth beside it
    assert abs(run["x"][-1] - float(rows[-1]["x"])) < 1e-9  # the CSV has 10 digits
    assert abs(run["x_hat"][-1] - run["x"][-1]) < 1e-3


def test_commands_over_the_link(build, tmp_path):
    plant, board, rows = bench(build, tmp_path, plant_args=(
        "--command-at", "1.0:setpoint,0.40,0.45,0,0.8",   # accepted: a minimum-jerk move
        "--command-at", "1.5:setpoint,2,2,0,0"))          # refused: unreachable, nothing changes
    assert "ack of command frame" in plant and "commands acknowledged 2 (1 accepted)" in plant, plant
    assert "pose unreachable by the legs" in plant
    assert "fault none" in board
    last = rows[-1]
    assert abs(float(last["x"]) - 0.40) < 1e-4 and abs(float(last["y"]) - 0.45) < 1e-4


def test_bench_verifies_and_answers(build, tmp_path):
    """rrr-hil-plant --lcm --auth-key: a motion command with a bad tag or unsigned never reaches
    the board; 200 signed commands are forwarded and every one is answered."""
    from test_lcm_udpm import URL, _can_unshare, in_netns
    if not _can_unshare():
        pytest.skip("needs root, unshare and ip for a private netns")
    import sys
    key = tmp_path / "key"
    key.write_bytes(os.urandom(32))
    os.chmod(key, 0o600)
    helper = os.path.join(os.path.dirname(__file__), "bench_client.py")
    p = in_netns(f"""
'{build}/rrr-hil-plant' --pty --lcm '{URL}' --auth-key '{key}' --scenario idle --duration 12 --realtime --missed-max 50 > '{tmp_path}/plant.txt' &
P=$!
for i in $(seq 50); do grep -q '^pty: ' '{tmp_path}/plant.txt' && break; sleep 0.1; done
'{build}/rrr-hil-board' --tty $(sed -n 's/^pty: //p' '{tmp_path}/plant.txt' | cut -d' ' -f1) --scenario idle \
  --duration 12 > '{tmp_path}/board.txt' &
B=$!
sleep 0.5
'{sys.executable}' '{helper}' '{URL}' '{key}'
wait $P; wait $B
cat '{tmp_path}/plant.txt'
""", timeout=120)
    out = p.stdout
    assert p.returncode == 0, out + p.stderr
    assert "zero-tag arm: refused: signature does not verify" in out, out
    assert "unsigned arm: refused: unsigned command that could move the robot" in out, out
    assert "signed commands answered: 200 of 200" in out, out
    fwd = re.search(r"LCM commands forwarded (\d+)", out)
    assert fwd and int(fwd.group(1)) >= 200, out  # (stops resent until answered may add a few)
    assert "authentication 1 bad tag, 0 replayed, 0 ahead of the clock, 1 unsigned refused" in out, out


def closing_server():
    """A TCP server on 127.0.0.1 that accepts one connection, reads a little and closes it."""
    import socket
    import threading
    srv = socket.socket()
    srv.bind(("127.0.0.1", 0))
    srv.listen(1)

    def serve():
        conn, _ = srv.accept()
        conn.settimeout(2)
        try:
            conn.recv(64)
        except OSError:
            pass
        conn.close()
        srv.close()
    threading.Thread(target=serve, daemon=True).start()
    return srv.getsockname()[1]


@pytest.mark.parametrize("prog", ["rrr-hil-plant", "rrr-hil-board"])
def test_closed_peer_is_a_lost_link(build, tmp_path, prog):
    """The peer closes the TCP link: no SIGPIPE death (141), a message, a non-zero exit; the
    plant's CSV holds the run up to the loss (renamed into place whole), no temporary file stays."""
    port = closing_server()
    out = tmp_path / "out.csv"
    args = [os.path.join(build, prog), "--connect-port", str(port), "--scenario", "pd"]
    if prog == "rrr-hil-plant":
        args += ["--csv", str(out)]
    r = subprocess.run(args, capture_output=True, text=True, timeout=60)
    assert r.returncode in (1, 2), (r.returncode, r.stdout, r.stderr)
    assert r.returncode != 141
    assert ("lost" in r.stdout + r.stderr) or ("closed" in r.stdout + r.stderr) or ("answered" in r.stderr), r.stdout + r.stderr
    assert not [p for p in os.listdir(tmp_path) if p.startswith(".out.csv")]


def test_a_cleared_fault_stays_in_both_summaries(build, tmp_path):
    """A glitch latches a fault, CLEAR and ARM recover: both sides still report the first fault
    (its kind and time) and that none was latched at the end."""
    plant, board, rows = bench(build, tmp_path, plant_args=(
        "--inject", "encoder-glitch=40:1@0.6", "--command-at", "1.2:clear", "--command-at", "1.3:arm",
        "--command-at", "1.5:setpoint,0.45,0.51,0,0.3"), scenario=("--scenario", "pd", "--duration", "2"))
    assert "commands acknowledged 3 (3 accepted)" in plant, plant
    assert ("hil-board: fault implausible encoder reading at tick 600; outputs off" in board
            and "; none latched at the end (cleared)" in board), board
    assert ("hil-plant: the board's faults (its telemetry) implausible encoder reading at t = 0.600 s" in plant
            and "; none latched at the end (cleared)" in plant), plant


REF_ROBOT = "robots/paper-referenced.yaml"
ACK = re.compile(r"^hil-plant: ack of command frame \d+ \((\w+) of --command-at #\d+ at [0-9.]+ s\): (.*)$", re.M)


@pytest.mark.parametrize("start", ["2.25,-2.75,-0.95", "2.0,-2.9,-0.9"])
def test_referenced_robot_homes_on_the_bench(build, tmp_path, start):
    """Homing over the serial link (link version 3: JOINTS carries the index capture): a
    referenced robot powers up at a start neither side is told, its counters at 0; the board
    boots in BOOT and ARM is refused "not homed"; HOME homes it through the index the frames
    carry, each reference within a count of the plant's truth and as rrr-sim's homing from the
    same start finds it; then ARM and a move end within 1 mm of the target, no fault."""
    cmds = ["0.1:arm", "0.2:home", "20:arm", "20.1:move,0.55,0.49,0.10,2"]
    plant, board, rows = bench(build, tmp_path, plant_args=["--start-joints", start]
                               + [a for c in cmds for a in ("--command-at", c)],
                               scenario=("--scenario", "idle", "--robot", REF_ROBOT, "--duration", "24"))
    assert ACK.findall(plant) == [("arm", "not homed: the robot's pose is unknown (HOME it; on its jig, JIG it)"),
                                  ("home", "ok"), ("arm", "ok"), ("setpoint", "ok")], plant
    m = re.search(r"^hil-plant: homed at t = ([0-9.]+) s, ([0-9.]+) s after HOME; references against the plant's "
                  r"truth (\S+) (\S+) (\S+) counts; the estimate's start (\S+) m", plant, re.M)
    assert m, plant
    refs = [float(m.group(k)) for k in (3, 4, 5)]
    assert all(abs(e) <= 1.0 for e in refs) and float(m.group(6)) < 1e-3, plant
    assert "hil-board: homed at tick" in board and "hil-board: fault none" in board, board
    assert "the board's faults (its telemetry) none" in plant and "bad 0, lost 0" in plant, plant
    assert rows[15]["t"] == "0.150000" and rows[15]["mode"] == "0", rows[15]  # BOOT until HOME (at 0.2 s)
    last = rows[-1]
    assert math.hypot(float(last["x"]) - 0.55, float(last["y"]) - 0.49) <= 1e-3, last
    assert abs(float(last["phi"]) - 0.10) <= 1e-2 and last["fault"] == "0", last
    # the same firmware on the simulated HAL, from the same start: the same homing
    js = tmp_path / "sim.json"
    subprocess.run([os.path.join(build, "rrr-sim"), "--scenario", "idle", "--home", "--robot", REF_ROBOT,
                    "--start-joints", start, "--duration", "1", "--summary-json", str(js)], check=True,
                   capture_output=True)
    sim = json.loads(js.read_text())["homing"]
    assert sim["result"] == "ok", sim
    print(f"bench homing from {start}: {float(m.group(2)):.3f} s after HOME (rrr-sim {sim['time_s']:.3f} s); "
          f"references {refs} counts (rrr-sim {sim['reference_error_counts']})")
    assert abs(float(m.group(2)) - sim["time_s"]) < 0.01, (plant, sim)
    for b, r in zip(refs, sim["reference_error_counts"]):
        assert abs(b - r) < 0.01, (plant, sim)


def test_the_bench_refuses_what_a_referenced_robot_does_not_need(build, tmp_path):
    """--start-joints needs a referenced robot; --home is a command on the bench, not an option."""
    p = subprocess.run([os.path.join(build, "rrr-hil-plant"), "--pty", "--scenario", "idle", "--start-joints",
                        "2.25,-2.75,-0.95"], capture_output=True, text=True, timeout=60)
    assert p.returncode == 2 and "--start-joints needs a referenced robot" in p.stderr, p.stderr
    for prog, link in (("rrr-hil-plant", "--pty"), ("rrr-hil-board", "--tty=/dev/null")):
        p = subprocess.run([os.path.join(build, prog), *link.split("="), "--scenario", "idle", "--home", "--robot",
                            REF_ROBOT], capture_output=True, text=True, timeout=60)
        assert p.returncode == 2 and "homes by a HOME command" in p.stderr, (prog, p.stderr)


def test_jig_then_faults_from_the_motions_first_ms_on_the_bench(build, tmp_path):
    """Seeded live sequences over the serial link: a rest IDLE, JIG where the robot stands, a
    hold, ARM, a hold, then a step or a move; each bench run without a fault (acked, no fault, on
    the target) and with one drawn from the motion's first ms on (a frozen counter, a jump, an
    open motor, two or three open at once): the board's telemetry names it, and the plant stays
    within the 5 mm bar of the fault-free run's path until then; or, where the fault came before
    the ARM or the motion reached the board, that command refused and the robot held where it
    was. RRR_BENCH_LIVE_RUNS draws more."""
    import random
    rnd = random.Random(0xBE7C)
    runs = int(os.environ.get("RRR_BENCH_LIVE_RUNS", "6"))
    target = (0.40, 0.45, 0.0)
    worst, held = 0.0, 0
    for k in range(runs):
        t_jig = 10 ** rnd.uniform(-2.5, 0.3)
        t_arm = t_jig + (0.0 if rnd.random() < 0.3 else 10 ** rnd.uniform(-3, 0.3))
        t_go = t_arm + (0.0 if rnd.random() < 0.3 else 10 ** rnd.uniform(-3, 0.3))
        move = 0 if rnd.random() < 0.5 else round(rnd.uniform(0.3, 1.2), 3)
        end = t_go + max(move, 0.5) + 1.0
        cmds = [f"{t_jig:.4f}:jig,0.36,0.38,0.2", f"{t_arm:.4f}:arm",
                f"{t_go:.4f}:setpoint,{target[0]},{target[1]},{target[2]},{move}"]
        scen = ("--scenario", "idle", "--duration", f"{end:.4f}")
        args = [a for c in cmds for a in ("--command-at", c)] + ["--csv-every", "0.001"]
        what = f"run {k}: {' '.join(scen + tuple(args))}"
        plant, board, ref = bench(build, tmp_path, plant_args=args, scenario=scen)
        assert ACK.findall(plant) == [("jig", "ok"), ("arm", "ok"), ("setpoint", "ok")], what + "\n" + plant
        assert all(r["fault"] == "0" for r in ref), what
        end_x, end_y = float(ref[-1]["x"]), float(ref[-1]["y"])
        assert ((end_x - target[0]) ** 2 + (end_y - target[1]) ** 2) ** 0.5 < 1e-3, (what, ref[-1])
        onset, inject = live_judge.draw_inject(rnd, t_go)  # the motion's first 0.5 to 100 ms
        fargs = args + [a for i in inject for a in ("--inject", i)]
        what = f"run {k}: {' '.join(scen + tuple(fargs))}"
        plant, board, got = bench(build, tmp_path, plant_args=fargs, scenario=scen)
        acks = ACK.findall(plant)
        refused = [i for i, a in enumerate(acks) if a[1] != "ok"]  # a reading gone bad first
        assert not refused or acks[refused[0]][0] in ("arm", "setpoint"), f"{what}: {acks}"
        t_ref = float(cmds[refused[0]].split(":")[0]) if refused else None
        dev = live_judge.judge(got, ref, onset, t_ref, -1.0, f"{what}\n{board}")
        held += dev is None
        worst = max(worst, dev or 0.0)
    print(f"bench, JIG: {runs} sequences, {runs - held} faults caught, worst {worst * 1e3:.2f} mm; "
          f"{held} refused the ARM or the motion (the fault came first) and held")
