"""Your robot, not the paper's (issue 19), end to end: a plant whose masses, inertias and drive
differ from the nominal description, an excite run with encoder sensing (the controller on the
nominal model), rrr-identify, and then computed-torque PID with moderate gains on that plant:
with the fitted file it tracks as well as with the true one, and clearly better than with the
nominal. And the description files' refusals from the Python side, and rrr-robustness."""
import os
import subprocess
import sys

import pytest

from rrr_fixtures import ROOT, run_sim

sys.path.insert(0, os.path.join(ROOT, "tools"))
from rrr_tools import robot  # noqa: E402

PAPER = os.path.join(ROOT, "robots", "paper.yaml")
# the plant: every leg a little different, the platform heavier, the drives off by a few per cent
# (each term of the model within the drive observer's 25 %: the excite run must not trip)
TRUE = {"link1.mass": 1.15, "link1.inertia": 0.9, "link2.mass": [1.2, 1.1, 0.9], "link2.inertia": 0.85,
        "platform.mass": 1.2, "platform.inertia": 0.8, "drive.rotor_inertia": [1.15, 0.9, 1.1],
        "drive.torque_constant": [1.0, 1.06, 0.95], "drive.back_emf_constant": [0.95, 1.05, 1.0]}
PID = ["--scenario", "pid", "--kp", "150", "--kd", "25", "--ki", "5"]


def tool(*args):
    return subprocess.run([sys.executable, "-m", *args], capture_output=True, text=True, timeout=300,
                          cwd=os.path.join(ROOT, "tools"))


def rms_mm(p):
    line = next(l for l in p.stdout.splitlines() if l.startswith("RMS position error"))
    return float(line.split()[3])


@pytest.fixture(scope="module")
def fitted(build, tmp_path_factory):
    d = tmp_path_factory.mktemp("identify")
    true = str(d / "true.yaml")
    r = robot.scaled(robot.load(PAPER), TRUE)
    r["name"] = "the-plant"
    robot.save(r, true)
    log = str(d / "excite.lcm")
    p = run_sim(build, "--scenario", "excite", "--robot", PAPER, "--plant-robot", true, "--lcm", f"file://{log}?mode=w")
    assert "fault               none" in p.stdout, p.stdout
    out = str(d / "fitted.yaml")
    q = tool("rrr_tools.identify", log, "--robot", PAPER, "-o", out)
    assert q.returncode == 0, q.stdout + q.stderr
    assert "condition number" in q.stdout and "std dev" in q.stdout
    print(q.stdout)
    return true, out


def test_the_deviations_cover_the_error(build, tmp_path):
    """On the default plant (the model exact, encoder sensing) the least squares' own deviation is
    far smaller than the error (P2[2]: 7 % off, 38 of them: the filter's bias and the quantisation
    noise in the regressor, which it leaves out); the printed std dev, with its filter term, covers
    every parameter's error within 2.5 of it."""
    log = str(tmp_path / "excite.lcm")
    run_sim(build, "--scenario", "excite", "--lcm", f"file://{log}?mode=w")
    q = tool("rrr_tools.identify", log, "--robot", PAPER, "-o", str(tmp_path / "f.yaml"))
    assert q.returncode == 0, q.stdout + q.stderr
    assert "(stat.   filter)" in q.stdout and "errors-in-variables" in q.stdout, q.stdout
    rows = {}
    for line in q.stdout.splitlines():
        f = line.split()
        if len(f) == 6 and f[0][0] in "PmJDB" and f[0] != "parameter":
            rows[f[0]] = [float(x) for x in f[1:]]
    assert len(rows) == 15, q.stdout
    for name, (fitted, sd, stat, filt, nominal) in rows.items():
        err = abs(fitted - nominal)
        assert err <= 2.5 * sd, (name, fitted, sd, nominal)
        assert sd >= stat and sd >= filt
    fitted, sd, stat, _, nominal = rows["P2[2]"]
    assert abs(fitted - nominal) > 10 * stat, "the least squares' deviation alone does not cover it"


def test_fitted_file_keeps_the_geometry(fitted):
    _, out = fitted
    f, n = robot.load(out), robot.load(PAPER)
    assert f["base"] == n["base"] and f["platform"]["radius"] == n["platform"]["radius"]
    assert [leg["length"] for leg in f["link1"]] == [leg["length"] for leg in n["link1"]]
    assert f["platform"]["mass"] == n["platform"]["mass"]  # the one the run cannot tell (module doc)


@pytest.mark.parametrize("sensors,circle,better", [("ideal", "0.30,0.40,0.08,4", 0.5),
                                                   ("encoder", "0.30,0.40,0.12,1.5707963", 0.95)])
def test_fitted_tracks_like_the_truth(build, fitted, sensors, circle, better):
    true, out = fitted
    runs = {}
    for name, model in (("true", true), ("fitted", out), ("nominal", PAPER)):
        p = run_sim(build, *PID, "--sensors", sensors, "--circle", circle, "--robot", model, "--plant-robot", true)
        assert "fault               none" in p.stdout, (name, p.stdout)
        runs[name] = rms_mm(p)
    print(sensors, circle, runs)
    assert abs(runs["fitted"] / runs["true"] - 1) < 0.10, runs
    assert runs["fitted"] < better * runs["nominal"], runs


def test_identify_refuses_bad_input(build, tmp_path):
    bad = tmp_path / "bad.yaml"
    bad.write_text(open(PAPER).read().replace("mass: 0.978", "mass: -1"))
    p = tool("rrr_tools.identify", str(tmp_path / "none.lcm"), "--robot", PAPER, "-o", str(tmp_path / "f.yaml"))
    assert p.returncode == 2 and "none.lcm" in p.stderr and "Traceback" not in p.stderr
    log = tmp_path / "pd.lcm"
    run_sim(build, "--scenario", "pd", "--duration", "0.05", "--lcm", f"file://{log}?mode=w")
    p = tool("rrr_tools.identify", str(log), "--robot", str(bad), "-o", str(tmp_path / "f.yaml"))
    assert p.returncode == 2 and "platform.mass: must be positive" in p.stderr, p.stderr
    p = tool("rrr_tools.identify", str(log), "--robot", PAPER, "-o", str(tmp_path / "f.yaml"))
    assert p.returncode == 2 and "too few to identify" in p.stderr, p.stderr
    assert not (tmp_path / "f.yaml").exists()


@pytest.mark.parametrize("change,message", [
    (("mass: 0.978", "mass: .nan"), "platform.mass: must be a finite number, got NaN"),
    (("gravity: 0.0", "gravitas: 0.0"), "unknown key 'gravitas'"),
    (("supply: 48.0", ""), "missing key 'supply'"),
    (("link1: {length: 0.581, mass: 2.072, inertia: 0.13}", "link1: [{length: 0.581, mass: 2.072, inertia: 0.13}]"),
     "link1: a list must have one entry per leg (3), got 1"),
    (("counts_per_rev: 100000", "counts_per_rev: 1e5"), None),  # YAML 1.1 text, a number all the same
])
def test_python_loader_rules(tmp_path, change, message):
    f = tmp_path / "r.yaml"
    f.write_text(open(PAPER).read().replace(*change))
    if message is None:
        assert robot.load(str(f))["encoder"]["counts_per_rev"] == 100000
        return
    with pytest.raises(robot.UserError) as e:
        robot.load(str(f))
    assert message in str(e.value)


def test_robustness_table(build, tmp_path):
    out = tmp_path / "table.md"
    p = tool("rrr_tools.robustness", "--sim", os.path.join(build, "rrr-sim"), "--robot", PAPER, "--duration", "2",
             "-o", str(out))
    assert p.returncode == 0, p.stdout + p.stderr  # no plant within the tolerance tripped
    text = out.read_text()
    assert text.count("| within |") >= 7 and text.count("| beyond |") == 2
    assert "masses and inertias x1.1" in text
