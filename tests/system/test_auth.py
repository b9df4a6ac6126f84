"""Authenticated commands over udpm, inside a private network namespace: a bad tag, a
replayed or old counter, a counter ahead of the clock and an unsigned motion command are
refused and counted; a signed one works, also after one from the future; anyone may stop the
robot, however the stop is signed (wrong key, replayed); a key file others can read is refused."""
import os
import subprocess
import sys

import pytest

from test_lcm_udpm import URL, _can_unshare, in_netns

pytestmark = pytest.mark.skipif(not _can_unshare(), reason="needs root, unshare and ip for a private netns")

HELPER = os.path.join(os.path.dirname(__file__), "auth_client.py")


def test_signed_commands(build, tmp_path):
    key, wrong = tmp_path / "key", tmp_path / "wrong"
    key.write_bytes(os.urandom(32))
    wrong.write_bytes(os.urandom(32))
    os.chmod(key, 0o600)
    os.chmod(wrong, 0o600)
    sim = os.path.join(build, "rrr-sim")
    p = in_netns(f"""
'{sim}' --scenario idle --duration 5 --realtime --missed-max 50 --lcm '{URL}' --auth-key '{key}' > '{tmp_path}/sim.txt' &
SIM=$!
sleep 0.8
'{sys.executable}' '{HELPER}' '{URL}' '{key}' '{wrong}'
wait $SIM
cat '{tmp_path}/sim.txt'
""")
    out = p.stdout
    assert p.returncode == 0, out + p.stderr
    assert "unsigned arm: refused: unsigned command that could move the robot" in out
    assert "wrong-key arm: refused: signature does not verify" in out
    assert "signed arm: accepted" in out
    assert "replayed arm: refused: replayed or old counter" in out
    assert "old-counter setpoint: refused: replayed or old counter" in out
    assert "signed setpoint: accepted" in out
    assert "future-counter setpoint: refused: counter ahead of the clock" in out
    assert "signed setpoint after it: accepted" in out  # one message from the future locks nobody out
    assert "unsigned stop: accepted" in out
    assert "signed stop: accepted" in out
    assert "replayed stop: accepted" in out  # counted as replayed, but obeyed
    assert "wrong-key estop: accepted" in out  # counted as a bad tag, but obeyed
    assert "authentication      2 bad tag, 3 replayed, 1 ahead of the clock, 1 unsigned refused" in out


def test_key_file_readable_by_others_is_refused(build, tmp_path):
    key = tmp_path / "key"
    key.write_bytes(os.urandom(32))
    os.chmod(key, 0o644)
    p = subprocess.run([os.path.join(build, "rrr-sim"), "--scenario", "idle", "--duration", "0.1",
                        "--lcm", "memq://", "--auth-key", str(key)], capture_output=True, text=True)
    assert p.returncode == 2 and "readable by others" in p.stderr
    short = tmp_path / "short"
    short.write_bytes(b"x" * 8)
    os.chmod(short, 0o600)
    p = subprocess.run([os.path.join(build, "rrr-sim"), "--scenario", "idle", "--duration", "0.1",
                        "--lcm", "memq://", "--auth-key", str(short)], capture_output=True, text=True)
    assert p.returncode == 2 and "32 to" in p.stderr


FLOOD = os.path.join(os.path.dirname(__file__), "flood_client.py")


def test_stop_during_flood(build, tmp_path):
    """Two processes flood RRR_COMMAND and RRR_COMMAND_SIGNED (junk and valid commands, about
    10x what the receiver can take) while the circle runs; an emergency stop still gets through:
    obeyed and answered. The latency is printed (it depends on the machine: here the flooders
    take both cores)."""
    sim = os.path.join(build, "rrr-sim")
    py = f"'{sys.executable}' '{FLOOD}' '{URL}'"
    p = in_netns(f"""
'{sim}' --scenario idle --duration 5 --realtime --missed-max 50 --lcm '{URL}' > '{tmp_path}/sim.txt' &
SIM=$!
sleep 0.8
{py} stop > '{tmp_path}/stop.txt' &
C=$!
sleep 0.6
{py} flood-junk &
{py} flood-valid &
wait $C || true
wait $SIM
cat '{tmp_path}/stop.txt' '{tmp_path}/sim.txt'
""", timeout=90)
    out = p.stdout
    assert p.returncode == 0, out + p.stderr
    assert "scenario pid: accepted" in out, out
    line = [l for l in out.splitlines() if l.startswith("estop:")]
    assert line and "accepted after" in line[0], out
    ms = float(line[0].split()[-2])
    print(f"\nestop during a flood: answered after {ms:.1f} ms")
    assert ms < 1000, line[0]
    assert "command intake" in out  # the flood was counted: dropped, unanswered
