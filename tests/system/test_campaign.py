"""rrr-campaign (issue 21): specs refused with their key path before anything runs; a campaign on
the local pool into one table (Parquet and CSV) that resumes and keeps a failed run with its
error; the same spec on a local Dask cluster (a scheduler and two workers on 127.0.0.1) giving the
same table; and the supervision's fault campaign at the system level, against the 5 mm bar."""
import json
import os
import signal
import socket
import subprocess
import sys
import time

import pyarrow.parquet as pq
import pytest

from rrr_fixtures import ROOT

sys.path.insert(0, os.path.join(ROOT, "tools"))
from rrr_tools.campaign import TIMING  # noqa: E402

BAR = 5e-3  # [m], the bar of docs/safety.md (the README's safety section until issue 31)
SMALL = """name: small
base: {scenario: pd, duration: 0.5, sensors: encoder, seed: "{run_seed}"}
grid: {kp: [600, 950], kd: [%s]}
random: {count: 3, seed: 5, joint: [1, 3], t: [0.1, 0.4], inject: "encoder-stuck:{joint}@{t:.3f}"}
"""


def campaign(*args, cwd=None):
    env = dict(os.environ, MPLBACKEND="Agg")
    return subprocess.run([sys.executable, "-m", "rrr_tools.campaign", *args], capture_output=True, text=True,
                          timeout=600, cwd=cwd or ROOT, env=env, stdin=subprocess.DEVNULL)


def journal_lines(out):
    with open(os.path.join(out, "runs.jsonl")) as f:
        return [json.loads(line) for line in f if line.strip()]


BAD = [
    ("name: a b\nbase: {scenario: pd}\n", "name: required"),
    ("name: x\nbase: {scenario: pd, kpp: 3}\n", "base.kpp: unknown rrr-sim option --kpp"),
    ("name: x\nbase: {scenario: pd}\ngrid: {kp: 500}\n", "grid.kp: must be a non-empty list"),
    ("name: x\nbase: {scenario: pd}\ngrid: {kp: [500, 500]}\n", "grid.kp: a value is listed twice"),
    ("name: x\nbase: {scenario: pd}\nrandom: {count: 3}\n", "random.seed: required"),
    ("name: x\nbase: {scenario: pd, summary-json: s.json}\n", "base.summary-json: --summary-json cannot be set"),
    ("name: x\nbase: {scenario: pd, lcm: 'udpm://'}\n", "base.lcm: --lcm cannot be set"),
    ("name: x\nbase: {scenario: pd}\nrandom: {count: 2, seed: 1, inject: 'encoder-stuck:{joint}@0.5'}\n",
     "random.inject: placeholder {joint}: no variable 'joint'"),
    ("name: x\nbase: {scenario: pd}\nrandom: {count: 2, seed: 1, t: [2, 1]}\n", "random.t: low 2 is above high 1"),
    ("name: x\nbase: {scenario: pd}\nrandom: {count: 2, seed: 1, t: {normal: [0, 1]}}\n", "random.t: a draw is one of"),
    ("name: x\nbase: {duration: 1}\n", "base.scenario: required"),
    ("name: x\nbase: {scenario: pd, csv: run.csv}\n", "base.csv: each run needs its own file"),
    ("name: x\nbase: {scenario: pd}\ngrid: {kp: [500]}\nrandom: {count: 1, seed: 1, kp: [1, 2]}\n",
     "random.kp: --kp is also set in grid"),
    ("name: x\nbase: {scenario: pd}\ngrid: {kp: [500, -5]}\n", "grid.kp[1]: rrr-sim refuses the run"),
    ("name: x\nbase: {scenario: pd, x0: [9, 9, 0]}\n", "base: rrr-sim refuses the run (rrr-sim: --x0: the start"),
    ("name: x\nbase: {scenario: pd, kp: 1e8}\n", "base: rrr-sim refuses the run (rrr-sim: runtime configuration"),
    ("name: x\nbase: {scenario: pd\n", "not valid YAML at line"),
    ("name: x\nbase: {scenario: pd}\nwhat: 1\n", "(top): unknown key 'what'"),
    # expansions beyond the exec limit (they were a traceback: OSError, Argument list too long)
    ("name: x\nbase: {scenario: pd, duration: 0.1}\nrandom: {count: 2, seed: 1, t: [0.01, 0.05], "
     "inject: 'motor-open:1@{t:0300000.3f}'}\n", "random.inject: placeholder format '0300000.3f': a width"),
    ("name: x\nbase: {scenario: pd, duration: 0.1}\nrandom: {count: 2, seed: 1, p: {choice: ['" + "y" * 100 + "']}, "
     "inject: 'motor-open:1@0.01" + "{p}" * 50 + "'}\n", "random.inject: run 0: --inject expands to 5017 bytes"),
    ("name: x\nbase: {scenario: pd, duration: 0.1}\nrandom: {count: 2, seed: 1, t: [0.01, 0.05], "
     "inject: 'motor-open:1@{t:09999999999999999999.3f}'}\n", "random.inject: placeholder format"),
]


@pytest.mark.parametrize("text,want", BAD, ids=[w.split(":")[0] for _, w in BAD])
def test_a_bad_spec_is_refused_with_its_key_path(build, tmp_path, text, want):
    spec = tmp_path / "spec.yaml"
    spec.write_text(text)
    out = tmp_path / "out"
    p = campaign(str(spec), "-o", str(out), "--sim", os.path.join(build, "rrr-sim"))
    assert p.returncode == 2, p.stdout + p.stderr
    assert want in p.stderr, p.stderr
    assert "Traceback" not in p.stderr
    assert not out.exists(), "a refused spec writes nothing"


@pytest.fixture()
def flaky_sim(build, tmp_path):
    """rrr-sim behind a script that fails every run with --kd 61 until a mark file exists."""
    mark = tmp_path / "mended"
    w = tmp_path / "sim.sh"
    w.write_text(f"""#!/bin/sh
case " $* " in
  *" --dry-run "*|*" --list-options "*) ;;
  *" --kd 61 "*) [ -e {mark} ] || {{ echo "rrr-sim: a flaky machine" >&2; exit 3; }} ;;
esac
exec {os.path.join(build, 'rrr-sim')} "$@"
""")
    w.chmod(0o755)
    return str(w), mark


def test_a_campaign_on_the_pool_resumes_and_keeps_failures(tmp_path, flaky_sim):
    sim, mark = flaky_sim
    spec = tmp_path / "small.yaml"
    spec.write_text(SMALL % "60, 61")
    out = str(tmp_path / "out")
    p = campaign(str(spec), "-o", out, "--sim", sim, "-j", "2")
    assert p.returncode == 1, p.stderr  # some runs failed: kept, and said
    rows = pq.read_table(os.path.join(out, "results.parquet")).to_pylist()
    assert len(rows) == 12 and [r["index"] for r in rows] == list(range(12))
    failed = [r for r in rows if r["status"] != "ok"]
    assert len(failed) == 6 and all(r["opt_kd"] == "61" for r in failed)
    assert all(r["error"] == "rrr-sim: a flaky machine" and r["exit_code"] == 3 for r in failed)
    ok = [r for r in rows if r["status"] == "ok"]
    assert all(r["extra_deviation_m"] is not None and r["fault_onset_s"] == float(r["opt_inject"].split("@")[1])
               for r in ok)
    # the grid's points meet the same draws: the same joint, onset and sensing seed
    assert len({(r["var_joint"], r["var_t"], r["opt_seed"]) for r in rows}) == 3
    with open(os.path.join(out, "results.csv")) as f:
        assert len(f.read().strip().split("\n")) == 13
    report = open(os.path.join(out, "report.md")).read()
    assert "## Failed runs" in report and "a flaky machine" in report
    assert "worst runs by extra_deviation_m" in report and f"`{sim} --scenario pd" in report
    assert os.path.exists(os.path.join(out, "heatmap.png")) and os.path.exists(os.path.join(out, "distribution.png"))
    # a rerun runs nothing: what is done, failed or not, stays done
    n = len(journal_lines(out))
    p = campaign(str(spec), "-o", out, "--sim", sim, "-q")
    assert p.returncode == 1 and len(journal_lines(out)) == n
    # a torn last line (a crash mid-write) is dropped and its run done again
    with open(os.path.join(out, "runs.jsonl"), "a") as f:
        f.write('{"run_id": "abc", "sta')
    mark.write_text("")
    p = campaign(str(spec), "-o", out, "--sim", sim, "-q", "--retry-failed")
    assert p.returncode == 0, p.stderr
    assert len(journal_lines(out)) == n + 6
    rows2 = pq.read_table(os.path.join(out, "results.parquet")).to_pylist()
    assert all(r["status"] == "ok" for r in rows2)
    keep = [k for k in rows[0] if k not in TIMING]
    assert [[r[k] for k in keep] for r in rows2 if r["opt_kd"] == "60"] == [[r[k] for k in keep] for r in ok]
    # a folder of another rrr-sim build is refused rather than mixed
    p = campaign(str(spec), "-o", out, "--sim", os.path.join(os.path.dirname(sim), "..", "nope"))
    assert p.returncode == 2
    other = tmp_path / "other.sh"
    other.write_text(open(sim).read() + "\n# another build\n")
    other.chmod(0o755)
    p = campaign(str(spec), "-o", out, "--sim", str(other))
    assert p.returncode == 2 and "another rrr-sim build" in p.stderr


def _free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


@pytest.fixture()
def dask_cluster(tmp_path):
    """A Dask scheduler and two single-thread workers, as tools/README.md starts them on several
    machines, here all on 127.0.0.1 with no dashboard."""
    dask = os.path.join(os.path.dirname(sys.executable), "dask")
    if not os.access(dask, os.X_OK):
        pytest.fail(f"{dask} is missing: the venv lacks distributed (make deps)")
    port = _free_port()
    addr = f"tcp://127.0.0.1:{port}"
    procs = [subprocess.Popen([dask, "scheduler", "--host", "127.0.0.1", "--port", str(port), "--no-dashboard"],
                              stdout=subprocess.DEVNULL, stderr=open(tmp_path / "scheduler.log", "w"),
                              start_new_session=True)]
    try:
        for i in range(2):
            procs.append(subprocess.Popen([dask, "worker", addr, "--host", "127.0.0.1", "--nthreads", "1",
                                           "--no-dashboard", "--name", f"w{i}"],
                                          stdout=subprocess.DEVNULL, stderr=open(tmp_path / f"worker{i}.log", "w"),
                                          start_new_session=True))
        deadline = time.monotonic() + 60
        while time.monotonic() < deadline:
            log = open(tmp_path / "scheduler.log").read()
            if log.count("Register worker") >= 2:
                break
            time.sleep(0.3)
        else:
            pytest.fail("the Dask workers did not register: " + log[-2000:])
        yield addr
    finally:
        for p in procs:
            os.killpg(p.pid, signal.SIGTERM)
        for p in procs:
            try:
                p.wait(timeout=20)
            except subprocess.TimeoutExpired:
                os.killpg(p.pid, signal.SIGKILL)
                p.wait()


def test_the_same_spec_on_dask_gives_the_same_table(build, tmp_path, dask_cluster):
    spec = tmp_path / "small.yaml"
    spec.write_text(SMALL % "60, 120")
    sim = os.path.join(build, "rrr-sim")
    p = campaign(str(spec), "-o", str(tmp_path / "pool"), "--sim", sim, "-q")
    assert p.returncode == 0, p.stderr
    p = campaign(str(spec), "-o", str(tmp_path / "dask"), "--sim", sim, "-q", "--scheduler", dask_cluster)
    assert p.returncode == 0, p.stderr
    a = pq.read_table(tmp_path / "pool" / "results.parquet")
    b = pq.read_table(tmp_path / "dask" / "results.parquet")
    assert a.schema == b.schema
    a, b = a.to_pylist(), b.to_pylist()
    keep = [k for k in a[0] if k not in TIMING]
    assert [[r[k] for k in keep] for r in a] == [[r[k] for k in keep] for r in b]
    assert len({r["worker"] for r in b}) == 2, "both workers ran some"
    assert all(r["worker"].startswith("tcp://127.0.0.1:") for r in b)


def test_the_supervision_campaign_holds_the_bar(build, tmp_path):
    out = str(tmp_path / "sup")
    p = campaign(os.path.join(ROOT, "tests", "campaigns", "supervision.yaml"), "-o", out,
                 "--sim", os.path.join(build, "rrr-sim"), "-q")
    assert p.returncode == 0, p.stderr
    rows = pq.read_table(os.path.join(out, "results.parquet")).to_pylist()
    assert len(rows) == 240 and all(r["status"] == "ok" for r in rows)
    worst = max(rows, key=lambda r: r["extra_deviation_m"])
    assert worst["extra_deviation_m"] <= BAR, f"{worst['extra_deviation_m']:.4g} m: {worst['command']}"
    for kind in ("sink-fail", "overrun"):  # these the supervision sees at once, whatever their size
        runs = [r for r in rows if r["opt_inject"].startswith(kind)]
        assert runs and all(r["fault"] != "ok" and r["fault_time_s"] - r["fault_onset_s"] < 2e-3 for r in runs), kind


@pytest.fixture()
def edges(tmp_path):
    good = tmp_path / "good.yaml"
    good.write_text("name: g\nbase: {scenario: pd, duration: 0.2}\n")
    (tmp_path / "binary.yaml").write_bytes(b"\xff\xfe\x00name")
    (tmp_path / "adir").mkdir()
    os.mkfifo(tmp_path / "fifo")
    (tmp_path / "afile").write_text("x")
    (tmp_path / "notexec").write_text("#!/bin/sh\n")
    return tmp_path


@pytest.mark.parametrize("args,words", [
    (["missing.yaml", "-o", "out"], ["missing.yaml", "No such file"]),
    (["adir", "-o", "out"], ["is a directory"]),
    (["fifo", "-o", "out"], ["not a regular file"]),
    (["binary.yaml", "-o", "out"], ["not UTF-8"]),
    (["good.yaml", "-o", "afile"], ["exists and is not a folder"]),
    (["good.yaml", "-o", "out", "--sim", "notexec"], ["not an executable"]),
    (["good.yaml", "-o", "out", "--jobs", "0"], ["--jobs"]),
    (["good.yaml", "-o", "out", "--timeout", "nan"], ["--timeout"]),
    (["good.yaml", "-o", "out", "--metric", "nope"], ["--metric nope: not a summary figure"]),
    (["good.yaml"], ["-o"]),
])
def test_bad_arguments_are_refused_in_one_line(build, edges, args, words):
    sim = ["--sim", os.path.join(build, "rrr-sim")] if "--sim" not in args else []
    p = campaign(*args, *sim, cwd=str(edges))
    assert p.returncode == 2, (p.returncode, p.stdout, p.stderr)
    assert "Traceback" not in p.stderr, p.stderr
    if "--metric" not in args:  # refused before anything runs (a bad --metric only once the figures exist)
        assert len(p.stderr.strip().splitlines()) <= 2 and not (edges / "out").exists(), p.stderr
    for w in words:
        assert w in p.stderr, (w, p.stderr)


# ---- issue 30: data, files and figures ----

def test_a_folder_that_is_not_a_campaign_is_refused(build, tmp_path):
    """-o into the user's own folder must not overwrite their report.md and results.csv."""
    spec = tmp_path / "s.yaml"
    spec.write_text("name: s\nbase: {scenario: pd, duration: 0.1}\n")
    mine = tmp_path / "mine"
    mine.mkdir()
    (mine / "report.md").write_text("my report\n")
    (mine / "results.csv").write_text("my,data\n")
    p = campaign(str(spec), "-o", str(mine), "--sim", os.path.join(build, "rrr-sim"), "-q")
    assert p.returncode == 2, p.stdout + p.stderr
    assert "not empty and holds no campaign" in p.stderr and "Traceback" not in p.stderr, p.stderr
    assert (mine / "report.md").read_text() == "my report\n" and (mine / "results.csv").read_text() == "my,data\n"
    assert sorted(os.listdir(mine)) == ["report.md", "results.csv"]
    p = campaign(str(spec), "-o", str(mine), "--sim", os.path.join(build, "rrr-sim"), "-q", "--restart")
    assert p.returncode == 2 and (mine / "report.md").read_text() == "my report\n"
    empty = tmp_path / "empty"  # an empty folder, and a campaign's own folder, are taken
    empty.mkdir()
    p = campaign(str(spec), "-o", str(empty), "--sim", os.path.join(build, "rrr-sim"), "-q")
    assert p.returncode == 0, p.stderr
    p = campaign(str(spec), "-o", str(empty), "--sim", os.path.join(build, "rrr-sim"), "-q")
    assert p.returncode == 0, p.stderr


def test_a_changed_robot_file_runs_again(build, tmp_path):
    """The run's identity holds the contents of the files it reads: a resumed campaign whose robot
    file changed runs again and gives the new figures, not the old ones."""
    robot = tmp_path / "r.yaml"
    paper = open(os.path.join(ROOT, "robots", "paper.yaml")).read()
    robot.write_text(paper)
    spec = tmp_path / "s.yaml"
    spec.write_text("name: s\nbase: {scenario: pd, duration: 0.3, robot: r.yaml}\ngrid: {kp: [600, 950]}\n")
    out = str(tmp_path / "out")
    sim = os.path.join(build, "rrr-sim")
    p = campaign(str(spec), "-o", out, "--sim", sim, "-q")
    assert p.returncode == 0, p.stderr
    before = pq.read_table(os.path.join(out, "results.parquet")).to_pylist()
    assert len(journal_lines(out)) == 2 and len({r["sha256_robot"] for r in before}) == 1
    robot.write_text(paper.replace("mass: 0.978", "mass: 1.5"))
    p = campaign(str(spec), "-o", out, "--sim", sim, "-q")
    assert p.returncode == 0, p.stderr
    after = pq.read_table(os.path.join(out, "results.parquet")).to_pylist()
    assert len(journal_lines(out)) == 4, "both runs ran again"
    for a, b in zip(before, after):
        assert a["run_id"] != b["run_id"] and a["sha256_robot"] != b["sha256_robot"]
        assert a["rms_pos_err_m"] != b["rms_pos_err_m"], "the new figures, not the old ones"
    robot.write_text(paper)  # back to the first contents: the first runs are found in the journal
    p = campaign(str(spec), "-o", out, "--sim", sim, "-q")
    assert p.returncode == 0 and len(journal_lines(out)) == 4, p.stderr


def test_a_robot_fifo_in_a_spec_is_refused(build, tmp_path):
    os.mkfifo(tmp_path / "r.yaml")
    spec = tmp_path / "s.yaml"
    spec.write_text("name: s\nbase: {scenario: pd, duration: 0.3, robot: r.yaml}\n")
    p = campaign(str(spec), "-o", str(tmp_path / "out"), "--sim", os.path.join(build, "rrr-sim"), "-q")
    assert p.returncode == 2 and "base.robot" in p.stderr and "not a regular file" in p.stderr, p.stderr
    assert not (tmp_path / "out").exists()


def test_a_fault_after_the_run_end_is_refused(build, tmp_path):
    sim = os.path.join(build, "rrr-sim")
    spec = tmp_path / "s.yaml"
    spec.write_text("name: s\nbase: {scenario: pd, duration: 0.5}\n"
                    "random: {count: 20, seed: 1, t: [0.1, 0.9], inject: 'motor-open:1@{t:.3f}'}\n")
    p = campaign(str(spec), "-o", str(tmp_path / "out"), "--sim", sim, "-q")
    assert p.returncode == 2, p.stderr
    assert "random.inject: run " in p.stderr and "at or after the run's end (--duration 0.5 s)" in p.stderr, p.stderr
    assert not (tmp_path / "out").exists()
    # rrr-sim itself, for an explicit or a default duration
    for args in (["--duration", "0.5", "--inject", "motor-open:1@0.5"], ["--inject", "motor-open:1@3.5"]):
        q = subprocess.run([sim, "--scenario", "pd", *args, "--dry-run"], capture_output=True, text=True, timeout=60)
        assert q.returncode == 2 and "at or after the run's end" in q.stderr, (args, q.stderr)


def test_the_report_says_a_fault_was_missed(build, tmp_path):
    spec = tmp_path / "s.yaml"  # a noise of one count: never detected
    spec.write_text("name: s\nbase: {scenario: pd, duration: 0.3, inject: 'encoder-noise=1:1@0.1'}\n")
    out = tmp_path / "out"
    p = campaign(str(spec), "-o", str(out), "--sim", os.path.join(build, "rrr-sim"), "-q")
    assert p.returncode == 0, p.stderr
    row = pq.read_table(out / "results.parquet").to_pylist()[0]
    assert row["fault"] == "ok" and row["faults_injected"] == 1
    report = (out / "report.md").read_text()
    assert "| missed (never detected) |" in report and "| ok |" not in report, report
    assert "1 with an injected fault never detected" in report, report


SHARE = """name: share
base: {scenario: pd, duration: 0.3, sensors: encoder, seed: "{run_seed}"}
grid: {kp: [600, 950]}
random: {count: 5, seed: 11, t: [0.0005, 0.2], inject: ["motor-open:1@{t:.4f}", "motor-open:2@{t:.4f}"]}
"""


def test_a_seeded_share_is_the_campaigns_first_runs(build, tmp_path):
    """--count N runs the first N draws at every grid point: the whole campaign's first runs (the
    same run_ids), so that the whole spec into the same folder resumes them. A list of inject
    templates is several --inject flags in one run (two motors open at once)."""
    spec = tmp_path / "share.yaml"
    spec.write_text(SHARE)
    out = str(tmp_path / "out")
    sim = os.path.join(build, "rrr-sim")
    p = campaign(str(spec), "-o", out, "--sim", sim, "-q", "--no-plots", "--count", "2")
    assert p.returncode == 0, p.stderr
    share = pq.read_table(os.path.join(out, "results.parquet")).to_pylist()
    assert len(share) == 4 and all(r["status"] == "ok" and r["faults_injected"] == 2 for r in share), share
    assert all(r["opt_inject"].count("motor-open:") == 2 and r["command"].count("--inject") == 2 for r in share)
    assert all(r["fault"] != "ok" for r in share)
    p = campaign(str(spec), "-o", out, "--sim", sim, "-q", "--no-plots")
    assert p.returncode == 0, p.stderr
    whole = pq.read_table(os.path.join(out, "results.parquet")).to_pylist()
    assert len(whole) == 10 and len(journal_lines(out)) == 10  # the share's 4 were not run again
    first = [r for r in whole if r["index"] % 5 < 2]
    assert [r["run_id"] for r in first] == [r["run_id"] for r in share]
    for args, words in ((["--count", "6"], "--count 6: "), (["--count", "0"], "--count")):
        p = campaign(str(spec), "-o", str(tmp_path / "other"), "--sim", sim, "-q", *args)
        assert p.returncode == 2 and words in p.stderr and "Traceback" not in p.stderr, p.stderr
    plain = tmp_path / "plain.yaml"
    plain.write_text("name: plain\nbase: {scenario: pd, duration: 0.2}\n")
    p = campaign(str(plain), "-o", str(tmp_path / "other"), "--sim", sim, "-q", "--count", "1")
    assert p.returncode == 2 and "has no random draws" in p.stderr, p.stderr


def _spec_runs(build, name):
    from rrr_tools import campaign_spec
    table = campaign_spec.parse_options_table(
        subprocess.run([os.path.join(build, "rrr-sim"), "--list-options"], capture_output=True, text=True).stdout)
    return campaign_spec.load(os.path.join(ROOT, "tests", "campaigns", name), table).runs()


def _onsets(run):
    inj = run.options["inject"]
    return [float(x.rpartition("@")[2]) for x in (inj if isinstance(inj, list) else [inj])]


def test_the_issue_30_campaigns_draw_what_they_say(build):
    """tests/campaigns/: onsets from the motion's first tick (0.5 ms on), two and three faults at
    once, holds of 40 and 120 s (issue 30), as the specs expand (nothing run)."""
    first = _spec_runs(build, "first-ms.yaml")
    on = [t for r in first for t in _onsets(r)]
    assert len(first) == 800 and min(on) >= 0.0005 and max(on) <= 0.1 and min(on) < 0.002
    multi = _spec_runs(build, "multi-motor.yaml")
    assert {len(_onsets(r)) for r in multi} == {2, 3} and all(len(set(_onsets(r))) == 1 for r in multi)
    assert sum(1 for r in multi if len(_onsets(r)) == 3) == 120 and min(_onsets(multi[0])) >= 0.0005
    holds = _spec_runs(build, "long-holds.yaml")
    assert {float(r.options["duration"]) for r in holds} == {40.0, 120.0}
    assert all(1.0 <= _onsets(r)[0] <= 39.0 for r in holds)
    fast = _spec_runs(build, "fast-moves.yaml")
    moves = {float(r.options["move"]) for r in fast}
    on = [_onsets(r)[0] for r in fast]
    # onsets over the moves and 0.3 s after the longest one (the first 100 ms: first-ms.yaml)
    assert len(fast) == 500 and min(moves) == 0.1 and max(moves) == 0.4 and 0.0005 <= min(on) < 0.03 and 0.65 < max(on) <= 0.7


# Onsets in a motion's first 50 ms: before the staggered torque anchors the whole first-ms and
# multi-motor campaigns measured 5 of 800 and 26 of 720 runs above the bar there (worst 10.4 and
# 11.0 mm); with them none (worst 3.29 and 4.50 mm), so the bar holds there too.
EARLY, EARLY_WORST = 0.05, BAR


@pytest.mark.parametrize("name", ["first-ms.yaml", "multi-motor.yaml", "long-holds.yaml", "fast-moves.yaml"])
def test_a_share_of_each_issue_30_campaign_holds_the_bar(build, tmp_path, name):
    """A seeded share (the first 3 draws at every grid point) of each campaign runs, and every run
    stays within the 5 mm bar (onsets from 50 ms on) or the measured envelope (earlier)."""
    out = str(tmp_path / "c")
    p = campaign(os.path.join(ROOT, "tests", "campaigns", name), "-o", out, "--sim", os.path.join(build, "rrr-sim"),
                 "-q", "--no-plots", "--count", "3", "-j", "2")
    assert p.returncode == 0, p.stderr
    rows = pq.read_table(os.path.join(out, "results.parquet")).to_pylist()
    assert rows and all(r["status"] == "ok" for r in rows)
    for r in rows:
        bound = BAR if r["fault_onset_s"] >= EARLY else EARLY_WORST
        assert r["extra_deviation_m"] <= bound, f"{r['extra_deviation_m']:.4g} m: {r['command']}"
