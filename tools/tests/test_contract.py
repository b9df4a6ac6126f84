"""The Python side of the shared contract: the channel names, modes, command types and error
codes the tools use are the firmware's (tests/test_contract.c checks the LCM constants against
the C headers; this checks the tools against both)."""
import os
import re

from rrr_tools import types as T

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))


def header(path):
    with open(os.path.join(ROOT, path)) as f:
        return f.read()


def test_channels():
    c = dict(re.findall(r'#define RRR_CH_(\w+) "(\w+)"', header("host/lcm_io.h")))
    py = {k[len("CH_"):]: v for k, v in vars(T).items() if k.startswith("CH_")}
    assert c and py == c


def test_modes():
    c = {int(v): k.lower() for k, v in re.findall(r"RRR_MODE_(\w+) = (\d+)", header("firmware/runtime/safety.h"))}
    assert c and T.MODES == c


def test_commands():
    c = {k.lower(): int(v) for k, v in re.findall(r"RRR_CMD_(\w+) = (\d+)", header("firmware/runtime/command.h"))}
    assert c and {k: v for k, v in T.COMMANDS.items() if k != "scenario"} == c  # scenario: rrr-sim's own


def test_errors():
    names = re.findall(r"^\s+RRR_(OK|E_\w+)", header("firmware/num/rrr_error.h"), re.M)
    c = {i: ("ok" if n == "OK" else n[len("E_"):].lower()) for i, n in enumerate(n for n in names if n != "E__COUNT")}
    assert c and T.ERRORS == c


def test_laws():
    assert re.search(r'\{"pd", ', header("firmware/control/laws.c")) and re.search(r'\{"pid", ', header("firmware/control/laws.c"))
    assert set(T.LAWS) == {"pd", "pid"}
