"""Every Python tool refuses bad input with one line and exit 2, never a traceback, and leaves
no output behind; a truncated or corrupt log is named with its offset."""
import os
import shutil
import subprocess
import sys

import pytest

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))


def tool(name, *args, timeout=60):
    """Run a console script of the package (python -m keeps it independent of PATH)."""
    mod = {"rrr-plot": "plot", "rrr-export": "export", "rrr-cmd": "cmd", "rrr-monitor": "monitor"}[name]
    return subprocess.run([sys.executable, "-m", f"rrr_tools.{mod}", *args], capture_output=True, text=True,
                          timeout=timeout, cwd=os.path.join(ROOT, "tools"))


def refused(p, *words):
    assert p.returncode == 2, (p.returncode, p.stdout, p.stderr)
    assert "Traceback" not in p.stderr, p.stderr
    err = p.stderr.strip().splitlines()
    assert err and len(err) <= 3, p.stderr
    for w in words:
        assert w in p.stderr, (w, p.stderr)


@pytest.fixture()
def files(tmp_path, pd_log):
    log, csv = pd_log
    d = tmp_path
    data = open(log, "rb").read()
    (d / "cut.lcm").write_bytes(data[:-40])
    (d / "half.lcm").write_bytes(data[:len(data) // 2])
    (d / "junk.lcm").write_bytes(data[:500] + os.urandom(40) + data[500:])
    (d / "random.lcm").write_bytes(os.urandom(2000))
    (d / "empty.lcm").write_bytes(b"")
    lines = open(csv).read().splitlines()
    (d / "missing.csv").write_text("\n".join(",".join(line.split(",")[:5]) for line in lines) + "\n")
    (d / "short_row.csv").write_text(lines[0] + "\n" + lines[1] + "\n" + ",".join(lines[2].split(",")[:-1]) + "\n")
    (d / "word.csv").write_text(lines[0] + "\n" + lines[1].replace(lines[1].split(",")[3], "abc", 1) + "\n")
    (d / "nan.csv").write_text(lines[0] + "\n" + lines[1].replace(lines[1].split(",")[3], "nan", 1) + "\n")
    (d / "nul.csv").write_bytes(lines[0].encode() + b"\n\0\0\0\n")
    (d / "binary.csv").write_bytes(b"\xff\xfe" * 100)
    (d / "afile").write_text("x")
    (d / "adir").mkdir()
    (d / "link.csv").symlink_to(d / "target.csv")
    os.mkfifo(d / "fifo")
    return d, log, csv


@pytest.mark.parametrize("name,words", [
    ("cut.lcm", ["truncated or corrupt at byte"]),
    ("half.lcm", ["truncated or corrupt at byte"]),
    ("junk.lcm", ["truncated or corrupt at byte"]),
    ("random.lcm", ["truncated or corrupt at byte 0"]),
    ("empty.lcm", ["no telemetry"]),
])
def test_export_bad_logs(files, name, words):
    d, _, _ = files
    out = d / "out.csv"
    refused(tool("rrr-export", str(d / name), "-o", str(out)), *words)
    assert not out.exists()


@pytest.mark.parametrize("target,words", [
    (".", ["is a directory"]),
    ("afile/x.csv", ["not a folder"]),
    ("/nonexistent/x.csv", ["does not exist"]),
    ("link.csv", ["symbolic link"]),
    ("fifo", ["not a regular file"]),
    ("", ["empty path"]),
])
def test_export_bad_outputs(files, target, words):
    d, log, _ = files
    out = target if target.startswith("/") or target in (".", "") else str(d / target)
    refused(tool("rrr-export", log, "-o", out), *words)
    assert not (d / "target.csv").exists()
    assert not [p for p in os.listdir(d) if p.startswith(".")]


def test_export_writes_whole(files):
    d, log, _ = files
    out = d / "ok.csv"
    p = tool("rrr-export", log, "-o", str(out))
    assert p.returncode == 0, p.stderr
    assert out.exists() and len(out.read_text().splitlines()) > 100
    assert not [p for p in os.listdir(d) if p.startswith(".ok.csv")]


@pytest.mark.parametrize("name,words", [
    ("missing.csv", ["missing columns", "beta2"]),
    ("short_row.csv", [":3:", "fields"]),
    ("word.csv", [":2:", "not a number"]),
    ("nan.csv", [":2:", "not finite"]),
    ("nul.csv", ["NUL"]),
    ("binary.csv", ["not text"]),
    ("empty.lcm", ["empty"]),
    ("cut.lcm", ["truncated or corrupt"]),
    ("adir", ["is a directory"]),
    ("fifo", ["not a regular file"]),
    ("none.csv", ["No such file"]),
])
def test_plot_bad_inputs(files, name, words):
    d, _, _ = files
    refused(tool("rrr-plot", str(d / name), "-o", str(d / "plots")), *words)


def test_plot_output_not_a_folder(files):
    d, _, csv = files
    refused(tool("rrr-plot", csv, "-o", str(d / "afile")), "not a folder")


def test_plot_device(files):
    refused(tool("rrr-plot", "/dev/zero"), "not a regular file")


@pytest.mark.parametrize("args,words", [
    (["--lcm", "bogus://x", "arm"], ["cannot open"]),
    (["--seq", "99999999999", "arm"], ["--seq"]),
    (["--seq", "-1", "arm"], ["--seq"]),
    (["--timeout", "nan", "arm"], ["--timeout"]),
    (["--timeout", "0", "arm"], ["--timeout"]),
    (["--time", "inf", "setpoint", "0.4", "0.4", "0"], ["--time"]),
    (["setpoint", "nan", "0.4", "0"], ["finite"]),
    (["setpoint", "0.4", "0.4"], ["3 value"]),
    (["gains", "pd", "1,2", "3"], ["one or three"]),
    (["gains", "pd", "inf", "3"], ["finite"]),
    (["gains", "frob"], ["pd KP KD"]),
    (["circle", "0.3", "0.4", "0.1"], ["CX CY R W"]),
    (["launch"], ["invalid choice"]),
    (["--key", "/nonexistent/key", "arm"], ["No such file"]),
])
def test_cmd_bad_arguments(args, words):
    refused(tool("rrr-cmd", "--lcm", "memq://", *args) if "--lcm" not in args else tool("rrr-cmd", *args), *words)


@pytest.mark.parametrize("args,words", [
    (["--lcm", "bogus://x", "--text"], ["cannot open"]),
    (["--period", "0", "--text"], ["--period"]),
    (["--window", "1e3", "--text"], ["--window"]),
    (["--duration", "-1", "--text"], ["--duration"]),
])
def test_monitor_bad_arguments(args, words):
    refused(tool("rrr-monitor", *args), *words)


def test_monitor_survives_a_corrupt_message(build, tmp_path):
    """A corrupt message on the telemetry channel is counted, not a traceback."""
    script = (
        "import lcm, sys, threading, time\n"
        "from rrr_tools import monitor\n"
        "lc = lcm.LCM('memq://')\n"
        "st = monitor.State(10)\n"
        "st.on_telemetry('RRR_TELEMETRY', b'garbage')\n"
        "st.on_status('RRR_STATUS', b'\\x00' * 3)\n"
        "print(st.bad)\n")
    p = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, cwd=os.path.join(ROOT, "tools"))
    assert p.returncode == 0 and p.stdout.strip() == "2", p.stdout + p.stderr
