"""The tools as a user on a laptop gets them: the wheel `make wheel` writes, installed into a
fresh virtualenv outside the tree with nothing else (offline, from the wheelhouse `make deps`
keeps), at both ends of the dependency ranges pyproject.toml declares. The installed programs
read a log the C side wrote (LCM 1.3.1 from Debian) and command a running rrr-sim over udpm in a
private network namespace (the C side decodes what PyPI's lcm encoded, and the other way)."""
import glob
import os
import subprocess
import sys

import numpy as np
import pytest

from rrr_fixtures import ROOT
from rrr_tools import logio
from test_lcm_udpm import URL, _can_unshare, in_netns

WHEELHOUSE = os.environ.get("RRR_WHEELHOUSE", os.path.join(ROOT, ".wheelhouse"))
SETS = {"newest": os.path.join(ROOT, "tools", "requirements.txt"),
        "oldest": os.path.join(ROOT, "tools", "requirements-oldest.txt")}


def _pins(path):
    pins = {}
    for line in open(path):
        line = line.split("#")[0].strip()
        if "==" in line:
            name, ver = line.split("==")
            pins[name.strip()] = ver.strip()
    return pins


@pytest.fixture(scope="module", params=sorted(SETS))
def venv(request, tmp_path_factory):
    wheels = glob.glob(os.path.join(ROOT, "build", "wheel", "rrr_tools-*.whl"))
    assert len(wheels) == 1, f"expected one wheel in build/wheel (make wheel), found {wheels}"
    assert os.path.isdir(WHEELHOUSE), f"{WHEELHOUSE} is missing: make deps"
    d = tmp_path_factory.mktemp(f"venv-{request.param}")
    assert not str(d).startswith(ROOT)
    subprocess.run([sys.executable, "-m", "venv", str(d / "v")], check=True, timeout=120)
    bin_ = d / "v" / "bin"
    p = subprocess.run([str(bin_ / "python"), "-m", "pip", "install", "-q", "--disable-pip-version-check",
                        "--no-index", "--find-links", WHEELHOUSE, "-c", SETS[request.param], wheels[0]],
                       capture_output=True, text=True, timeout=300, cwd=str(d))
    assert p.returncode == 0, p.stdout + p.stderr
    return request.param, bin_, d


def _env():
    env = {k: v for k, v in os.environ.items() if not k.startswith(("PYTHON", "VIRTUAL_ENV", "RRR_"))}
    env["MPLBACKEND"] = "Agg"
    return env


def test_the_wheel_alone_carries_the_tools(venv):
    name, bin_, d = venv
    # what was installed is exactly the tested set, and the package comes from the venv, not the tree
    p = subprocess.run([str(bin_ / "python"), "-c",
                        "import importlib.metadata as m, rrr_tools.types as T; print(T.__file__); "
                        "print(*[m.version(k) for k in ('numpy', 'matplotlib', 'lcm', 'PyYAML', 'pyarrow', 'dask', "
                        "'distributed', 'tqdm')])"],
                       capture_output=True, text=True, cwd=str(d), env=_env(), timeout=60)
    assert p.returncode == 0, p.stderr
    where, versions = p.stdout.split("\n")[:2]
    assert where.startswith(str(d / "v")), where
    pins = _pins(SETS[name])
    assert versions.split() == [pins[k] for k in ("numpy", "matplotlib", "lcm", "PyYAML", "pyarrow", "dask",
                                                  "distributed", "tqdm")]
    for prog in ("rrr-plot", "rrr-export", "rrr-monitor", "rrr-cmd", "rrr-identify", "rrr-robustness",
                 "rrr-campaign"):
        h = subprocess.run([str(bin_ / prog), "--help"], capture_output=True, text=True, cwd=str(d), env=_env())
        assert h.returncode == 0 and "usage" in h.stdout, (prog, h.stderr)
    # bench-only modules are not part of the user package
    assert not glob.glob(str(d / "v" / "lib" / "python*" / "site-packages" / "rrr_tools" / "*mujoco*"))


def test_a_log_written_by_the_c_side(venv, pd_log, tmp_path):
    _, bin_, d = venv
    log, csv = pd_log
    p = subprocess.run([str(bin_ / "rrr-plot"), log, "-o", str(tmp_path / "plots")],
                       capture_output=True, text=True, cwd=str(d), env=_env(), timeout=120)
    assert p.returncode == 0, p.stderr
    assert sorted(os.listdir(tmp_path / "plots")) == ["est_error.png", "joints.png", "passive.png", "path.png",
                                                      "platform.png", "voltages.png"]
    out = tmp_path / "export.csv"
    p = subprocess.run([str(bin_ / "rrr-export"), log, "-o", str(out)],
                       capture_output=True, text=True, cwd=str(d), env=_env(), timeout=120)
    assert p.returncode == 0, p.stderr
    a, b = logio.read(str(out)), logio.read(csv)
    assert len(a["t"]) == len(b["t"]) == 501
    for col in ("t", "theta1", "beta3", "x", "phi_hat", "u2", "mode"):
        assert np.allclose(a[col], b[col], rtol=0, atol=1e-8), col


def test_a_campaign_from_the_wheel(venv, build, tmp_path):
    """rrr-campaign with each end's pyarrow, Dask and tqdm: the local pool, and a Dask cluster
    in the process (distributed.LocalCluster, inproc://: no sockets), the same table both ways."""
    _, bin_, d = venv
    spec = tmp_path / "c.yaml"
    spec.write_text("name: wheel\nbase: {scenario: pd, duration: 0.3}\ngrid: {kp: [600, 950]}\n"
                    "random: {count: 2, seed: 3, t: [0.05, 0.2], inject: 'encoder-stuck:1@{t:.3f}'}\n")
    sim = os.path.join(build, "rrr-sim")
    p = subprocess.run([str(bin_ / "rrr-campaign"), str(spec), "-o", str(tmp_path / "a"), "--sim", sim, "-q"],
                       capture_output=True, text=True, cwd=str(d), env=_env(), timeout=300)
    assert p.returncode == 0, p.stderr
    script = f"""
import sys
from distributed import LocalCluster
from rrr_tools import campaign
import pyarrow.parquet as pq
with LocalCluster(n_workers=1, threads_per_worker=2, dashboard_address=None,
                  processes=False) as c:
    rc = campaign.main(["{spec}", "-o", "{tmp_path / 'b'}", "--sim", "{sim}", "-q", "--no-plots",
                        "--scheduler", c.scheduler_address])
a = pq.read_table("{tmp_path / 'a' / 'results.parquet'}").to_pylist()
b = pq.read_table("{tmp_path / 'b' / 'results.parquet'}").to_pylist()
keep = [k for k in a[0] if k not in campaign.TIMING]
print(rc, len(a), [[r[k] for k in keep] for r in a] == [[r[k] for k in keep] for r in b])
"""
    p = subprocess.run([str(bin_ / "python"), "-c", script], capture_output=True, text=True, cwd=str(d), env=_env(),
                       timeout=300)
    assert p.returncode == 0, p.stderr[-3000:]
    assert p.stdout.split() == ["0", "4", "True"], p.stdout + p.stderr[-3000:]


@pytest.mark.skipif(not _can_unshare(), reason="needs root, unshare and ip for a private netns")
def test_commands_from_the_wheel_reach_the_c_side(venv, build, tmp_path):
    _, bin_, d = venv
    sim = os.path.join(build, "rrr-sim")
    cmd = f"'{bin_}/rrr-cmd' --lcm '{URL}'"
    p = in_netns(f"""
export MPLBACKEND=Agg
'{sim}' --scenario idle --duration 5 --realtime --missed-max 50 --lcm '{URL}' > '{tmp_path}/sim.txt' &
SIM=$!
sleep 0.8
'{bin_}/rrr-monitor' --text --lcm '{URL}' --duration 2.5 --period 0.5 > '{tmp_path}/mon.txt' &
MON=$!
{cmd} arm
{cmd} setpoint 0.40 0.45 0 --time 1
{cmd} setpoint 2 2 0 || true
wait $MON
wait $SIM
cat '{tmp_path}/sim.txt'
""")
    out = p.stdout
    assert p.returncode == 0, out + p.stderr
    assert "arm: accepted" in out and "setpoint: accepted" in out, out
    assert "setpoint: refused: pose unreachable by the legs" in out, out
    assert "2 accepted, 1 refused" in out, out
    final = [line for line in out.splitlines() if line.startswith("final error")][0]
    assert float(final.split()[2]) < 0.1, out  # mm: the platform went where Python asked
    mon = (tmp_path / "mon.txt").read_text().splitlines()
    assert any("mode running" in line or "mode armed" in line for line in mon), mon
