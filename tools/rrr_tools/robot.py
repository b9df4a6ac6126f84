"""Robot description files (robots/README.md) with PyYAML: load and check them with the same rules
as the C programs (apps/robot_file.c: every key required, no other allowed, the key path in every
refusal), and write them back. The per-leg groups (link1, link2, drive) are returned as lists of
three mappings, whatever form the file used."""
import copy
import math

import yaml

from .cli import UserError, atomic_output

TOP = ("name", "base", "platform", "link1", "link2", "drive", "friction", "gravity", "encoder", "supply")
PLATFORM = ("radius", "joint_angles", "mass", "inertia")
LINK = ("length", "mass", "inertia")
DRIVE = ("gear_ratio", "rotor_inertia", "torque_constant", "back_emf_constant", "resistance")
PER_LEG = {"link1": LINK, "link2": LINK, "drive": DRIVE}


def _fail(src, path, why):
    raise UserError(f"{src}: {path}: {why}")


def _keys(src, node, path, keys):
    if not isinstance(node, dict):
        _fail(src, path, "must be a mapping")
    for k in node:
        if k not in keys:
            _fail(src, path, f"unknown key '{k}'")
    for k in keys:
        if k not in node:
            _fail(src, path, f"missing key '{k}'")


def _number(src, v, path, sign=None):
    if isinstance(v, str):  # YAML 1.1 reads 1e-3 (no dot) as text; the C side's strtod takes it
        try:
            v = float(v.strip())
        except ValueError:
            _fail(src, path, f"must be a number, got '{v}'")
    if isinstance(v, bool) or not isinstance(v, (int, float)):
        _fail(src, path, f"must be a number, got '{v}'")
    v = float(v)
    if math.isnan(v):
        _fail(src, path, "must be a finite number, got NaN")
    if not math.isfinite(v):
        _fail(src, path, f"must be a finite number, got {v}")
    if sign == "positive" and not v > 0:
        _fail(src, path, f"must be positive, got {v:g}")
    if sign == "nonneg" and not v >= 0:
        _fail(src, path, f"must not be negative, got {v:g}")
    return v


def _numbers(src, v, path, n):
    if not isinstance(v, list):
        _fail(src, path, "must be a list")
    if len(v) != n:
        _fail(src, path, f"must be a list of {n}, got {len(v)}")
    return [_number(src, x, f"{path}[{i}]") for i, x in enumerate(v)]


def check(d, src="(robot)"):
    """A checked copy of a parsed description (per-leg groups as lists of three); UserError else."""
    _keys(src, d, "(top level)", TOP)
    out = {}
    if not isinstance(d["name"], str) or not 0 < len(d["name"]) < 64:
        _fail(src, "name", "must be a text of 1 to 63 characters")
    out["name"] = d["name"]
    if not isinstance(d["base"], list) or len(d["base"]) != 3:
        _fail(src, "base", "must be a list of three points [x, y]")
    out["base"] = [_numbers(src, p, f"base[{i}]", 2) for i, p in enumerate(d["base"])]
    p = d["platform"]
    _keys(src, p, "platform", PLATFORM)
    out["platform"] = {"radius": _number(src, p["radius"], "platform.radius", "positive"),
                       "joint_angles": _numbers(src, p["joint_angles"], "platform.joint_angles", 3),
                       "mass": _number(src, p["mass"], "platform.mass", "positive"),
                       "inertia": _number(src, p["inertia"], "platform.inertia", "positive")}
    for key, fields in PER_LEG.items():
        v = d[key]
        if isinstance(v, list):
            if len(v) != 3:
                _fail(src, key, f"a list must have one entry per leg (3), got {len(v)}")
            legs = [(f"{key}[{i}]", m) for i, m in enumerate(v)]
        else:
            legs = [(key, v)] * 3
        out[key] = []
        for path, m in legs:
            _keys(src, m, path, fields)
            out[key].append({f: _number(src, m[f], f"{path}.{f}", "positive") for f in fields})
    _keys(src, d["friction"], "friction", ("viscous",))
    out["friction"] = {"viscous": _number(src, d["friction"]["viscous"], "friction.viscous", "nonneg")}
    out["gravity"] = _number(src, d["gravity"], "gravity")
    _keys(src, d["encoder"], "encoder", ("counts_per_rev",))
    cpr = _number(src, d["encoder"]["counts_per_rev"], "encoder.counts_per_rev", "positive")
    if cpr != math.floor(cpr) or not 4 <= cpr <= 2**31 - 1:
        _fail(src, "encoder.counts_per_rev", "must be a whole number of counts in [4, 2^31)")
    out["encoder"] = {"counts_per_rev": int(cpr)}
    out["supply"] = _number(src, d["supply"], "supply", "positive")
    return out


def load(path):
    """Read and check a description file (the C programs also check that it assembles)."""
    try:
        with open(path, encoding="utf-8") as f:
            d = yaml.safe_load(f)
    except OSError as e:
        raise UserError(f"{path}: {e.strerror}") from None
    except yaml.YAMLError as e:
        raise UserError(f"{path}: not YAML: {str(e).splitlines()[0]}") from None
    return check(d, path)


def dump(robot, header=""):
    """A description as YAML text (per-leg groups as lists of three; floats keep every digit)."""
    return header + yaml.safe_dump(check(robot), sort_keys=False, default_flow_style=None, width=120)


def save(robot, path, header="", opt="-o"):
    """Write a description to path, renamed into place when complete."""
    text = dump(robot, header)
    with atomic_output(path, opt) as f:
        f.write(text)


def scaled(robot, factors):
    """A copy with per-leg and platform values multiplied: factors maps 'link1.mass',
    'platform.inertia', 'drive.torque_constant', ... to a factor, or to a list of three."""
    r = copy.deepcopy(check(robot))
    for key, f in factors.items():
        group, field = key.split(".")
        if group == "platform":
            if isinstance(f, (list, tuple)):
                raise ValueError(f"{key}: the platform takes one factor, not one per leg")
            r["platform"][field] *= f
            continue
        for i in range(3):
            r[group][i][field] *= f[i] if isinstance(f, (list, tuple)) else f
    return r
