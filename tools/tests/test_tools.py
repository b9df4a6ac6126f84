"""The Python tools: reading logs, plots, export, replay, command building."""
import os
import subprocess
import sys

import numpy as np
import pytest

from rrr_fixtures import BUILD, run_sim
from rrr_tools import cmd, export, logio, plot
from rrr_tools import types as T


def test_log_and_csv_agree(pd_log):
    log, csv = pd_log
    a, b = logio.read(log), logio.read(csv)
    assert a.info is not None and "--scenario pd" in a.info.args
    assert len(a["t"]) == len(b["t"]) == 501
    assert np.array_equal(a["seq"], np.arange(501))
    for name in ("t", "theta1", "beta2", "x", "phi", "x_hat", "phi_hat", "theta3_d", "u1", "mode", "fault"):
        assert np.allclose(a[name], b[name], rtol=0, atol=1e-8), name
    assert a["x_hat"][-1] == pytest.approx(a["x"][-1], abs=1e-3)


def test_plot_writes_the_figures(pd_log, tmp_path):
    import matplotlib.image as mpimg
    written = plot.plot_run(logio.read(pd_log[0]), str(tmp_path))
    names = sorted(os.path.basename(p) for p in written)
    assert names == ["est_error.png", "joints.png", "passive.png", "path.png", "platform.png", "voltages.png"]
    for p in written:
        img = mpimg.imread(p)
        assert img.shape[:2] == (600, 800), p   # 8 x 6 in at 100 dpi
        assert img[..., :3].std() > 0.05, f"{p} looks blank"


def test_plot_titles_name_the_run(pd_log, tmp_path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    titles = []
    real_save = plot._save

    def keep(fig, outdir, name, written):
        titles.append((name, fig._suptitle.get_text() if fig._suptitle else fig.axes[0].get_title()))
        real_save(fig, outdir, name, written)

    plot._save = keep
    try:
        plot.plot_run(logio.read(pd_log[0]), str(tmp_path), title="the pd run")
    finally:
        plot._save = real_save
    assert len(titles) == 6
    for name, title in titles:
        assert title.endswith("- the pd run"), (name, title)


def test_plot_cli_from_csv_and_errors(pd_log, tmp_path):
    assert plot.main([pd_log[1], "-o", str(tmp_path)]) == 0
    assert (tmp_path / "path.png").exists()
    assert plot.main([str(tmp_path / "missing.lcm"), "-o", str(tmp_path)]) == 2


def test_export_csv_and_npz(pd_log, tmp_path):
    out = tmp_path / "pd.csv"
    assert export.main([pd_log[0], "-o", str(out)]) == 0
    rows = out.read_text().splitlines()
    assert rows[0].split(",") == logio.COLUMNS
    assert len(rows) == 502
    again = logio.read_csv(str(out))
    ref = logio.read_csv(pd_log[1])
    assert np.allclose(again["x_hat"], ref["x_hat"], atol=1e-8)
    npz = tmp_path / "pd.npz"
    assert export.main([pd_log[0], "-o", str(npz)]) == 0
    z = np.load(npz)
    assert "residual" in z and len(z["t"]) == 501


def _rewrite(src, dst, change):
    import lcm
    inp, out = lcm.EventLog(src, "r"), lcm.EventLog(dst, "w", overwrite=True)
    try:
        for ev in inp:
            data = change(ev.channel, ev.data)
            if data is not None:
                out.write_event(ev.timestamp, ev.channel, data)
    except OSError:
        pass
    out.close()


def test_replay_identical_then_detects_a_change(build, pd_log, tmp_path):
    p = run_sim(build, "--replay", pd_log[0])
    assert "outputs identical" in p.stdout
    bad = str(tmp_path / "tampered.lcm")

    def nudge(channel, data):
        if channel == T.CH_TELEMETRY:
            m = T.telemetry_t.decode(data)
            if m.seq == 250:
                th = list(m.theta)
                th[1] += 1e-4  # one reading differs: the replay must see it
                m.theta = th
                return m.encode()
        return data

    _rewrite(pd_log[0], bad, nudge)
    p = run_sim(build, "--replay", bad, check=False)
    assert p.returncode == 1, p.stdout + p.stderr
    assert "first at tick 250" in p.stdout


def test_replay_refuses_a_lossy_log(build, pd_log, tmp_path):
    bad = str(tmp_path / "lossy.lcm")

    def drop(channel, data):
        if channel == T.CH_TELEMETRY and T.telemetry_t.decode(data).seq == 100:
            return None
        return data

    _rewrite(pd_log[0], bad, drop)
    p = run_sim(build, "--replay", bad, check=False)
    assert p.returncode == 2 and "lossy" in p.stderr


def test_cmd_builds_messages():
    import argparse
    ns = argparse.Namespace(command="setpoint", values=["0.4", "0.45", "0"], seq=7, time=1.5)
    m = cmd.build(ns)
    assert (m.type, m.seq, list(m.pose), m.move_time) == (5, 7, [0.4, 0.45, 0.0], 1.5)
    ns = argparse.Namespace(command="gains", values=["pid", "2850", "100", "250,250,240"], seq=1, time=0)
    m = cmd.build(ns)
    assert m.law == 1 and list(m.ki) == [100.0] * 3 and list(m.kd) == [250, 250, 240]
    T.command_t.decode(m.encode())  # a valid message
    # by rrr-sim's names, in any order: the same message as the values in rrr-sim's order Kp Ki Kd
    ns = argparse.Namespace(command="gains", values=["pid"], seq=1, time=0, kd="250,250,240", kp="2850", ki="100")
    m2 = cmd.build(ns)
    assert (m2.law, list(m2.kp), list(m2.ki), list(m2.kd)) == (m.law, list(m.kp), list(m.ki), list(m.kd))
    ns = argparse.Namespace(command="gains", values=["pd"], seq=1, time=0, kp="950", kd="120", ki=None)
    m3 = cmd.build(ns)
    assert m3.law == 0 and list(m3.kp) == [950.0] * 3 and list(m3.kd) == [120.0] * 3


def test_the_gains_go_in_one_order():
    """rrr-sim's help and rrr-cmd's take the PID gains in one order, Kp Ki Kd (they differed)."""
    import re
    import subprocess
    sim = os.path.join(BUILD, "rrr-sim")
    text = subprocess.run([sim, "--help"], capture_output=True, text=True, timeout=30).stdout
    line = next(l for l in text.splitlines() if "--kp" in l)
    assert re.search(r"--kp .*--ki .*--kd", line), line
    assert "Kp 2850, Ki 100, Kd 250" in text, text
    assert "pid KP KI KD" in cmd.__doc__ and "--kp V --ki V --kd V" in cmd.__doc__


@pytest.mark.parametrize("argv", [["setpoint", "1", "2"], ["gains", "pid", "1", "2"], ["gains", "pq", "1", "2"],
                                  ["circle", "1"], ["scenario"], ["setpoint", "a", "b", "c"],
                                  ["gains", "pid", "--kp", "1", "--kd", "2"], ["gains", "pd", "--kp", "1", "--ki", "1",
                                                                               "--kd", "2"],
                                  ["gains", "pid", "1", "2", "3", "--kp", "1"], ["arm", "--kp", "1"]])
def test_cmd_bad_arguments(argv):
    assert cmd.main(argv) == 2
