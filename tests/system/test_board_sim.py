"""The board's own HAL on the register simulation against the simulated HAL, on seeded random
faults: each draw (scenario, kind, joint, time) runs rrr-board-sim and rrr-sim --pwm-steps 4200;
the two must trip on the same fault at the same tick, or both run clean, and their paths must
be the same to the CSV's last digit. Overruns are drawn at 1 ms: a longer one trips the
simulated HAL's watchdog (2 ticks, outputs off) but not the board's IWDG (10.1 ms, a reset),
two different watchdogs by design."""
import csv
import os
import random
import subprocess

import pytest

KINDS = ["encoder-stuck", "encoder-glitch={n}", "motor-open", "overrun={ms}"]


def _run(prog, args, out):
    p = subprocess.run([prog, *args, "--csv", out, "--csv-every", "0.001"], capture_output=True, text=True,
                       timeout=120)
    assert p.returncode == 0, f"{prog} {' '.join(args)}: {p.stderr}"
    return p.stdout


def _fault(stdout, board):
    for line in stdout.splitlines():
        if board and line.startswith("mode, fault"):
            rest = line.split(",", 2)[2].strip()
            if " at t = " not in rest:
                return [rest, None]
            what, t = rest.rsplit(" at t = ", 1)
            return [what, t.split()[0]]
        if not board and line.startswith("fault "):
            rest = line[len("fault"):].strip()
            if rest == "none":
                return ["ok", None]
            what, t = rest.split(" at t = ", 1)
            return [what, t.split()[0]]
    raise AssertionError("no fault line in:\n" + stdout)


def _path(path):
    with open(path) as f:
        return [(r["t"], r["x"], r["y"], r["phi"]) for r in csv.DictReader(f)]


@pytest.mark.parametrize("seed", range(24))
def test_board_hal_trips_as_the_simulated_hal(build, tmp_path, seed):
    board = os.path.join(build, "rrr-board-sim")
    if not os.access(board, os.X_OK):
        pytest.skip("rrr-board-sim is not built (the fixed-point build has no board)")
    rnd = random.Random(1000 + seed)
    scen = rnd.choice(["pd", "pid"])
    kind = rnd.choice(KINDS).format(n=rnd.choice([-40000, -7, 13, 900, 25000]), ms=1)
    spec = f"{kind}:{rnd.randint(1, 3)}@{rnd.uniform(0.05, 0.9):.4f}"
    args = ["--scenario", scen, "--duration", "1", "--inject", spec]
    b = _run(board, args, str(tmp_path / "b.csv"))
    s = _run(os.path.join(build, "rrr-sim"), args + ["--pwm-steps", "4200"], str(tmp_path / "s.csv"))
    fb, fs = _fault(b, True), _fault(s, False)
    assert fb[0] == fs[0] and fb[1] == fs[1], f"{scen} {spec}: board {fb}, simulated HAL {fs}"
    pb, ps = _path(str(tmp_path / "b.csv")), _path(str(tmp_path / "s.csv"))
    assert pb == ps, f"{scen} {spec}: the paths differ"
