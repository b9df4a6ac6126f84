"""End to end over LCM's default udpm provider, inside a private network namespace
that the test itself creates (never in the machine's own namespace)."""
import os
import re
import shutil
import subprocess
import sys

import numpy as np
import pytest

from rrr_tools import logio

URL = "udpm://239.255.76.67:7667?ttl=0"
NETNS_SETUP = "ip link set lo up && ip route add 224.0.0.0/4 dev lo"


def _can_unshare():
    if os.geteuid() != 0 or not shutil.which("unshare") or not shutil.which("ip"):
        return False
    return subprocess.run(["unshare", "-n", "sh", "-c", NETNS_SETUP], capture_output=True).returncode == 0


pytestmark = pytest.mark.skipif(not _can_unshare(), reason="needs root, unshare and ip for a private netns")


def in_netns(script, timeout=60):
    """Run a shell script inside a fresh network namespace with multicast on lo."""
    full = f"set -e\n{NETNS_SETUP}\n{script}"
    return subprocess.run(["unshare", "-n", "sh", "-c", full], capture_output=True, text=True, timeout=timeout)


def test_telemetry_over_udpm_every_tick(build, tmp_path):
    log = tmp_path / "udpm.lcm"
    sim = os.path.join(build, "rrr-sim")
    p = in_netns(f"""
lcm-logger -f --lcm-url='{URL}' '{log}' >/dev/null 2>&1 &
LOGGER=$!
sleep 0.7
'{sys.executable}' -m rrr_tools.monitor --text --lcm '{URL}' --duration 1.6 --period 0.5 > '{tmp_path}/mon.txt' &
MON=$!
MPLBACKEND=Agg '{sys.executable}' -m rrr_tools.monitor --lcm '{URL}' --duration 1.6 --period 0.4 \
  > '{tmp_path}/monwin.txt' 2>&1 &
WIN=$!
LCM_DEFAULT_URL='{URL}' '{sim}' --scenario pd --duration 2 --lcm default --realtime --missed-max 50
wait $MON
wait $WIN || echo "window monitor failed: $?"
sleep 0.7
kill -INT $LOGGER; wait $LOGGER || true
""")
    assert p.returncode == 0, p.stdout + p.stderr
    assert " 0 dropped" in p.stdout
    assert "window monitor failed" not in p.stdout, (tmp_path / "monwin.txt").read_text()
    mon = (tmp_path / "mon.txt").read_text().splitlines()
    assert len(mon) >= 3 and any("mode running" in l and "gaps 0" in l for l in mon), mon
    run = logio.read(str(log))
    # one message per tick run; boundaries a busy machine made the paced run miss are skipped
    skipped = int(p.stdout.split("ticks skipped")[1].split()[0]) if "ticks skipped" in p.stdout else 0
    # at most half: this test is about LCM (every tick run is published, logged, in order), not
    # about pacing (test_tools.py's stall test is). A noisy VM next to three starting Python
    # processes skips tens of boundaries, and a fresh-clone CI run measured 280 of 2001 (with
    # publish costs of 190 us a message, 400 times the usual)
    assert skipped <= 1000, p.stdout
    assert len(run["t"]) == 2001 - skipped
    assert np.array_equal(run["seq"], np.arange(2001 - skipped)), "a sequence gap"
    assert run["x"][-1] == pytest.approx(0.45, abs=2e-3)
    from rrr_tools import plot
    import matplotlib.image as mpimg
    for f in plot.plot_run(run, str(tmp_path / "plots")):
        img = mpimg.imread(f)
        assert img.shape[:2] == (600, 800) and img[..., :3].std() > 0.05


def test_command_round_trip(build, tmp_path):
    sim = os.path.join(build, "rrr-sim")
    cmdline = f"'{sys.executable}' -m rrr_tools.cmd --lcm '{URL}'"
    raw = f"'{sys.executable}' '{os.path.join(os.path.dirname(__file__), 'publish_raw.py')}' '{URL}'"
    p = in_netns(f"""
'{sim}' --scenario idle --duration 9 --realtime --missed-max 50 --lcm '{URL}' > '{tmp_path}/sim.txt' &
SIM=$!
sleep 0.8
{cmdline} setpoint 0.40 0.45 0 --time 1 || true    # refused: not armed
{cmdline} arm
{cmdline} setpoint 0.40 0.45 0 --time 1
{cmdline} setpoint 2 2 0 || true                   # unreachable
{cmdline} setpoint nan 0.45 0 || true              # not a number: refused by rrr-cmd itself
{cmdline} gains pid 2850 1e7 250 || true           # violates (17)
{cmdline} gains pd -1 120 || true                  # Kp <= 0
{cmdline} gains pd 4256 17.9 || true               # damped 0.214, below 0.70
{raw} unknown || true
{raw} truncated || true
{cmdline} save || true                             # for a board: a simulation has no flash
{cmdline} defaults || true
wait $SIM
cat '{tmp_path}/sim.txt'
""")
    out = p.stdout
    assert p.returncode == 0, out + p.stderr
    lines = [l for l in out.splitlines() if ": accepted" in l or ": refused" in l or l.startswith("raw")]
    assert "setpoint: refused: not allowed in mode idle" in out
    assert "arm: accepted" in out
    assert out.count("setpoint: accepted") == 1
    assert "setpoint: refused: pose unreachable by the legs" in out
    assert "'nan': expected a pose coordinate, a finite number" in p.stderr  # never sent
    assert "gains: refused: gains violate their conditions: the PID needs" in out
    assert "gains: refused: gains violate their conditions: PD joint 1 is damped 0.214, below 0.70" in out
    assert "Kd from 81.4 to 272 at Kp 4256" in out
    assert out.count("gains: refused") == 3
    assert "raw unknown: refused: unknown command type 42" in out
    assert "raw truncated: refused: malformed command message" in out
    assert "save: refused: SAVE is for a board: it keeps the configuration in the board's flash" in out
    assert "defaults: refused: DEFAULTS is for a board" in out
    # the accepted setpoint moved the platform there, and no refused one changed it
    final = [l for l in out.splitlines() if l.startswith("final error")][0]
    assert float(final.split()[2]) < 0.1, final  # mm
    assert "2 accepted, 9 refused" in out, lines  # the NaN setpoint never left rrr-cmd


# GAINS refusals: a board's ACK frame carries only the code, and the host that sent the gains
# names the condition (gains_words_command); the words must be rrr-sim's LCM answer's.
REFUSED_GAINS = [("pd", "4256", "17.9"), ("pd", "3000", "10"), ("pd", "950", "0"), ("pid", "2850", "1e7", "250"),
                 ("pid", "100", "200", "1"), ("pd", "20000", "400")]


def test_board_and_bench_refusals_name_the_condition_as_rrr_sim(build, tmp_path):
    sim = os.path.join(build, "rrr-sim")
    cmdline = f"'{sys.executable}' -m rrr_tools.cmd --lcm '{URL}'"
    sends = "\n".join(f"{cmdline} gains {' '.join(g)} || true" for g in REFUSED_GAINS)
    p = in_netns(f"""
'{sim}' --scenario idle --duration 4 --realtime --missed-max 50 --lcm '{URL}' > /dev/null &
SIM=$!
sleep 0.8
{sends}
wait $SIM
""")
    assert p.returncode == 0, p.stdout + p.stderr
    sim_words = [re.sub(r" \(seq \d+, error \d+\)$", "", l.split("gains: refused: ", 1)[1])  # rrr-cmd's tail
                 for l in p.stdout.splitlines() if "gains: refused: " in l]
    assert len(sim_words) == len(REFUSED_GAINS), p.stdout
    assert all(w.startswith("gains violate their conditions: ") for w in sim_words[:5]), sim_words
    assert sim_words[5].startswith("gains unstable at this tick: PD joint 1 with the velocity it is given"), sim_words
    at = [f"{0.1 + 0.05 * k:g}:gains,{','.join(g)}" for k, g in enumerate(REFUSED_GAINS)]
    args = [a for c in at for a in ("--command-at", c)]
    b = subprocess.run([os.path.join(build, "rrr-board-sim"), "--scenario", "idle", "--duration", "0.5", *args],
                       capture_output=True, text=True, timeout=60)
    assert b.returncode == 0, b.stdout + b.stderr
    board_words = [l.split(" s: ", 1)[1] for l in b.stdout.splitlines() if l.startswith("board-sim: ack of")]
    assert board_words == sim_words, (board_words, sim_words)
    plant = subprocess.Popen([os.path.join(build, "rrr-hil-plant"), "--pty", "--scenario", "idle", "--duration", "0.5",
                              *args], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        line = plant.stdout.readline()
        assert line.startswith("pty: "), line + plant.stderr.read()
        hb = subprocess.run([os.path.join(build, "rrr-hil-board"), "--tty", line.split()[1], "--scenario", "idle",
                             "--duration", "0.5"], capture_output=True, text=True, timeout=60)
        rest, err = plant.communicate(timeout=60)
    finally:
        if plant.poll() is None:
            plant.kill()
            plant.wait()
    assert plant.returncode == 0 and hb.returncode == 0, rest + err + hb.stdout + hb.stderr
    bench_words = [l.split(" s): ", 1)[1] for l in rest.splitlines() if l.startswith("hil-plant: ack of")]
    assert bench_words == sim_words, (bench_words, sim_words)
    # and the bench's answer on LCM (RRR_COMMAND_ACK) to the same gains forwarded to its board
    p = in_netns(f"""
'{build}/rrr-hil-plant' --pty --lcm '{URL}' --scenario idle --duration 5 --realtime --missed-max 50 > '{tmp_path}/plant.txt' &
P=$!
for i in $(seq 50); do grep -q '^pty: ' '{tmp_path}/plant.txt' && break; sleep 0.1; done
'{build}/rrr-hil-board' --tty $(sed -n 's/^pty: //p' '{tmp_path}/plant.txt' | cut -d' ' -f1) --scenario idle \
  --duration 5 > /dev/null &
B=$!
sleep 0.8
{sends}
wait $P; wait $B
""", timeout=120)
    assert p.returncode == 0, p.stdout + p.stderr
    lcm_words = [re.sub(r" \(seq \d+, error \d+\)$", "", l.split("gains: refused: ", 1)[1])
                 for l in p.stdout.splitlines() if "gains: refused: " in l]
    assert lcm_words == sim_words, (lcm_words, sim_words)


def test_a_cleared_fault_stays_in_the_summary(build, tmp_path):
    """A fault that CLEAR removed is still the run's first fault in rrr-sim's summary and
    --summary-json; each latch is counted, the last one named, and the state at the end said."""
    sim = os.path.join(build, "rrr-sim")
    js = tmp_path / "s.json"
    cmdline = f"'{sys.executable}' -m rrr_tools.cmd --lcm '{URL}'"
    p = in_netns(f"""
'{sim}' --scenario pd --duration 5 --realtime --missed-max 50 --inject overrun=100:1@0.5 --inject overrun=100:1@4 \\
  --lcm '{URL}' --summary-json '{js}' > '{tmp_path}/sim.txt' &
SIM=$!
sleep 1.6
{cmdline} clear
{cmdline} arm
wait $SIM
cat '{tmp_path}/sim.txt'
""")
    assert p.returncode == 0, p.stdout + p.stderr
    line = [l for l in p.stdout.splitlines() if l.startswith("fault ")][0]
    assert line.startswith("fault               tick overrun (deadline missed) at t = 0.500 s (value 100); "
                           "2 latched in the run, the last: tick overrun (deadline missed) at t = 4.000 s"), line
    import json
    s = json.loads(js.read_text())
    assert (s["fault"], s["fault_time_s"], s["fault_value"]) == ("tick overrun (deadline missed)", 0.5, 100), s
    assert s["faults_latched"] == 2 and s["last_fault_time_s"] == 4.0 and s["last_fault_value"] == 100, s
    assert s["last_fault"] == s["fault_at_end"] == "tick overrun (deadline missed)", s


def test_a_homed_robot_live_over_lcm(build, tmp_path):
    """The referenced robot powered up where it is, over LCM in a paced run: refused until homed,
    then a step and a move after rests, STOP, a rest in IDLE, ARM and a circle, ESTOP mid-circle
    (refused ARM until CLEAR, homed all along), HOME again from IDLE, and a step after it. Every
    answer as it should be, no fault, the platform on the last target."""
    import json
    sim = os.path.join(build, "rrr-sim")
    js = tmp_path / "s.json"
    cmdline = f"'{sys.executable}' -m rrr_tools.cmd --lcm '{URL}'"
    p = in_netns(f"""
'{sim}' --scenario idle --duration 0 --realtime --missed-max 50 --robot robots/paper-referenced.yaml --home \\
  --start-joints 2.25,-2.75,-0.95 --lcm '{URL}' --summary-json '{js}' > '{tmp_path}/sim.txt' &
SIM=$!
sleep 0.8
{cmdline} setpoint 0.55 0.49 0.10 || true      # refused: homing
{cmdline} home || true                        # refused: homing already
homed() {{ for i in $(seq 120); do {cmdline} arm > /dev/null 2>&1 && echo "homed, armed" && return 0; sleep 0.25; done; return 1; }}
homed
{cmdline} setpoint 0.55 0.49 0.10
sleep 1.2
{cmdline} setpoint 0.57 0.51 0.12 --time 0.8
sleep 1.5
{cmdline} stop
sleep 2
{cmdline} arm
{cmdline} circle 0.54 0.51 0.03 3.0 0.12
sleep 1
{cmdline} estop
{cmdline} arm || true                         # refused: estop
{cmdline} clear
{cmdline} arm
{cmdline} disarm
{cmdline} home                                # from IDLE: the pose forgotten, homed again
{cmdline} arm || true                         # refused: homing
homed
{cmdline} setpoint 0.55 0.49 0.10 --time 1
sleep 2
kill -INT $SIM
wait $SIM || true
cat '{tmp_path}/sim.txt'
""", timeout=150)
    out = p.stdout
    assert p.returncode == 0, out + p.stderr
    assert "setpoint: refused: not allowed in mode homing" in out, out
    assert "home: refused: not allowed in mode homing" in out, out
    assert out.count("homed, armed") == 2, out
    assert "arm: refused: not allowed in mode estop" in out, out
    assert out.count("setpoint: accepted") == 3 and "circle: accepted" in out, out
    assert "clear: accepted" in out and "home: accepted" in out and "stop: accepted" in out, out
    s = json.loads(js.read_text())
    assert s["fault"] == "ok" and s["faults_latched"] == 0, s
    assert s["homing"]["result"] == "ok" and max(abs(e) for e in s["homing"]["reference_error_counts"]) < 1, s
    assert s["final_pos_err_m"] < 1e-3, s  # on the last setpoint, after homing again


def test_a_robot_with_no_estimate_is_jigged_live_over_lcm(build, tmp_path):
    """rrr-sim --boot: the paper's robot powered up where it is with no estimate, as a board after
    a reset, over LCM in a paced run. ARM and a step are refused (not homed) and HOME is for a
    robot with referencing; after a rest JIG to where it stands, a rest, ARM, a step right after
    it, a second JIG refused while armed, STOP, a rest IDLE, JIG again (IDLE: referenced anew),
    ARM and a move back. Every answer as it should be, no fault, the platform on the target."""
    import json
    sim = os.path.join(build, "rrr-sim")
    js = tmp_path / "s.json"
    cmdline = f"'{sys.executable}' -m rrr_tools.cmd --lcm '{URL}'"
    p = in_netns(f"""
'{sim}' --scenario idle --duration 0 --realtime --missed-max 50 --boot --x0 0.36,0.38,0.2 \
  --lcm '{URL}' --summary-json '{js}' > '{tmp_path}/sim.txt' &
SIM=$!
sleep 0.8
{cmdline} arm || true                         # refused: not homed
{cmdline} setpoint 0.45 0.51 0 || true        # refused: not homed
{cmdline} home || true                        # refused: no referencing
sleep 0.5
{cmdline} jig 0.36 0.38 0.2
sleep 0.3
{cmdline} arm
{cmdline} setpoint 0.45 0.51 0
{cmdline} jig 0.45 0.51 0 || true             # refused: armed
sleep 1.5
{cmdline} stop
sleep 1
{cmdline} jig 0.45 0.51 0
{cmdline} arm
{cmdline} setpoint 0.40 0.45 0.1 --time 1
sleep 2
kill -INT $SIM
wait $SIM || true
cat '{tmp_path}/sim.txt'
""", timeout=90)
    out = p.stdout
    assert p.returncode == 0, out + p.stderr
    assert "arm: refused: not homed" in out and "setpoint: refused: not homed" in out, out
    assert "home: refused" in out and "jig: refused: not allowed in mode" in out, out
    assert out.count("jig: accepted") == 2 and out.count("arm: accepted") == 2, out
    assert out.count("setpoint: accepted") == 2 and "stop: accepted" in out, out
    s = json.loads(js.read_text())
    assert s["fault"] == "ok" and s["faults_latched"] == 0, s
    assert s["final_pos_err_m"] < 1e-3, s  # on the move's target


def test_a_live_run_outlives_its_homing_stopped_or_refused(build, tmp_path):
    """rrr-sim --home --duration 0 (live): a STOP during its own homing, or homing refused (an
    open motor), leaves the run going in BOOT or FAULT, where CLEAR and HOME reach it."""
    import json
    sim = os.path.join(build, "rrr-sim")
    cmdline = f"'{sys.executable}' -m rrr_tools.cmd --lcm '{URL}'"
    for case, inject in (("stop", ""), ("refused", "--inject motor-open:1@0.001")):
        js = tmp_path / f"{case}.json"
        # the STOP comes 0.5 s into the second homing; the refusal takes about 0.4 s of the
        # robot's time, which a busy host paces slower: wait (at most 10 s) for it
        wait = "sleep 0.5" if case == "stop" else (
            f"for i in $(seq 100); do {cmdline} arm 2>&1 | grep -q 'mode fault' && break; sleep 0.1; done")
        p = in_netns(f"""
'{sim}' --scenario idle --duration 0 --realtime --missed-max 50 --robot robots/paper-referenced.yaml --home {inject} \\
  --lcm '{URL}' --summary-json '{js}' > '{tmp_path}/sim.txt' &
SIM=$!
sleep 1.5
{cmdline} stop
sleep 0.3
{cmdline} arm || true                        # refused: not homed (or in FAULT)
{cmdline} clear || true                      # FAULT -> BOOT
{cmdline} home
{wait}
{cmdline} stop
kill -INT $SIM
wait $SIM || true
""", timeout=60)
        out = p.stdout
        assert p.returncode == 0, out + p.stderr
        assert ("arm: refused: not homed" if case == "stop" else "arm: refused: not allowed in mode fault") in out, out
        assert "home: accepted" in out and out.count("stop: accepted") == 2, (case, out)
        s = json.loads(js.read_text())
        # the last homing's record: stopped by the STOP; refused again (the motor is still open)
        want = "stopped while homing" if case == "stop" else "joint does not move when driven: motor or encoder not connected"
        assert s["homing"]["result"] == want, (case, s["homing"])
        if case == "refused":
            assert s["fault"] == "joint does not move when driven: motor or encoder not connected", s
            assert "clear: accepted" in out, out
