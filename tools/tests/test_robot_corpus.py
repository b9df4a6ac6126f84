"""The robot file corpus (tests/robot_corpus/expected.txt): the Python loader (rrr_tools/robot.py)
accepts and refuses each file as the C reader does (tests/test_robot_file.c runs the same list),
with the same message after the file's path."""
import os
import re

import pytest

from rrr_tools import robot

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
CORPUS = os.path.join(ROOT, "tests", "robot_corpus")


def cases():
    out = []
    with open(os.path.join(CORPUS, "expected.txt"), encoding="utf-8") as f:
        for line in f:
            if line.strip() and not line.startswith("#"):
                name, kind, *rest = line.rstrip("\n").split("\t")
                out.append((name, kind, rest))
    return out


def value(d, key):
    """A value the corpus names; friction.coulomb and drive.backlash alone: every joint's, if equal."""
    m = re.fullmatch(r"friction\.coulomb\[(\d)\]|drive\[(\d)\]\.backlash", key)
    if m:
        return (d["friction"].get("coulomb", [0.0] * 3)[int(m[1])] if m[1] is not None
                else d["drive"][int(m[2])].get("backlash", 0.0))
    if key in ("friction.coulomb", "drive.backlash"):
        vals = {value(d, f"friction.coulomb[{i}]" if key == "friction.coulomb" else f"drive[{i}].backlash")
                for i in range(3)}
        return vals.pop() if len(vals) == 1 else None
    if key == "encoder.counts_per_rev":
        return d["encoder"]["counts_per_rev"]
    if key == "platform.mass":
        return d["platform"]["mass"]
    return d[key]


@pytest.mark.parametrize("name,kind,rest", cases(), ids=[c[0] for c in cases()])
def test_corpus(name, kind, rest):
    path = os.path.join(CORPUS, name)
    if kind == "refuse":
        with pytest.raises(robot.UserError) as e:
            robot.load(path)
        msg = str(e.value)
        assert msg.startswith(path), msg
        tail = msg[len(path):]
        tail = tail[2:] if tail.startswith(": ") else tail[1:]
        assert tail.startswith(rest[0]), (tail, rest[0])
        return
    d = robot.load(path)  # accept, or refuse-c (the C side alone checks the assembly)
    for kv in rest if kind == "accept" else []:
        k, v = kv.split("=", 1)
        got = value(d, k)
        assert (got == v) if k == "name" else (float(got) == float(v)), (k, got, v)


def test_corpus_is_complete():
    listed = {c[0] for c in cases()}
    files = {f for f in os.listdir(CORPUS) if f.endswith(".yaml")}
    assert listed == files, (listed ^ files)


def test_special_files_are_refused_without_reading(tmp_path):
    """A device or a FIFO would never end (the loader spun on /dev/zero): regular files only, of at
    most 1 MiB, as the C reader (test_robot_file.c: test_special_files)."""
    fifo = tmp_path / "fifo"
    os.mkfifo(fifo)
    big = tmp_path / "big.yaml"
    big.write_bytes(b"#" * (robot.MAX_BYTES + 1))
    for path, words in (("/dev/zero", "not a regular file"), (str(fifo), "not a regular file"),
                        (str(tmp_path), "is a directory"), (str(big), "larger than the 1048576"),
                        (str(tmp_path / "none.yaml"), "No such file")):
        with pytest.raises(robot.UserError) as e:
            robot.load(path)
        assert str(e.value).startswith(path) and words in str(e.value), str(e.value)


def test_identify_refuses_such_files_in_one_line(tmp_path):
    """rrr-identify on a deeply nested or a UTF-16 robot file: one line, exit 2, no traceback."""
    import subprocess
    import sys
    paper = open(os.path.join(ROOT, "robots", "paper.yaml"), encoding="utf-8").read()
    (tmp_path / "deep.yaml").write_text("[" * 100000 + "\n")
    (tmp_path / "deep-map.yaml").write_text("".join(" " * i + "a:\n" for i in range(1000)))
    (tmp_path / "u16.yaml").write_bytes(paper.encode("utf-16"))
    os.mkfifo(tmp_path / "fifo")
    log = tmp_path / "x.lcm"
    log.write_bytes(b"not a log")
    for name, words in (("deep.yaml", "deep.yaml:1:"), ("deep-map.yaml", "nested deeper than 8 levels"),
                        ("u16.yaml", "byte 0: not UTF-8 text"), ("fifo", "not a regular file")):
        p = subprocess.run([sys.executable, "-m", "rrr_tools.identify", str(log), "--robot", str(tmp_path / name),
                            "-o", str(tmp_path / "out.yaml")], capture_output=True, text=True, timeout=60,
                           cwd=os.path.join(ROOT, "tools"))
        assert p.returncode == 2 and "Traceback" not in p.stderr, (name, p.stderr[-600:])
        assert len(p.stderr.strip().splitlines()) == 1 and words in p.stderr, (name, p.stderr)
        assert not (tmp_path / "out.yaml").exists()
