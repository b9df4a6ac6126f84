"""The fixtures every pytest suite shares (tests/system/: the C programs as a user runs them;
tools/tests/: the Python package): loaded as a plugin by make test-py (-p rrr_fixtures)."""
import os
import subprocess

import pytest

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
BUILD = os.environ.get("RRR_BUILD", os.path.join(ROOT, "build"))



# Paced runs here share 2 cores with the test's own Python processes. A paced simulation is not
# hurt by that (the host's lateness stops simulated time: test_paced.py); the LCM tests still
# pass `--missed-max 50`, harmless, from when it was.


@pytest.fixture(scope="session")
def build():
    sim = os.path.join(BUILD, "rrr-sim")
    assert os.access(sim, os.X_OK), f"{sim} is missing: run make first"
    return BUILD


def run_sim(build, *args, check=True):
    p = subprocess.run([os.path.join(build, "rrr-sim"), *args], capture_output=True, text=True, timeout=120)
    if check and p.returncode != 0:
        raise AssertionError(f"rrr-sim {' '.join(args)} exited {p.returncode}: {p.stderr}")
    return p


@pytest.fixture(scope="session")
def pd_log(build, tmp_path_factory):
    """A 0.5 s PD run recorded both as an LCM log (file:// provider) and as CSV."""
    d = tmp_path_factory.mktemp("pd")
    log, csv = str(d / "pd.lcm"), str(d / "pd.csv")
    run_sim(build, "--scenario", "pd", "--duration", "0.5", "--csv", csv, "--csv-every", "0.001",
            "--lcm", f"file://{log}?mode=w")
    return log, csv
