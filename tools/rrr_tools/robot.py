"""Robot description files (robots/README.md) with PyYAML: load and check them by the same rules as
the C programs (sim/robot_file.c; robots/README.md, "The file's rules"; both run on the one corpus
tests/robot_corpus/), with the same messages, and write them back. The per-leg groups (link1,
link2, drive) are returned as lists of three mappings, whatever form the file used.

The YAML is read as the C side reads it, node by node with no YAML 1.1 typing (every scalar is
text: `0_978`, `0x10`, `yes` are not numbers), through libyaml when PyYAML has it."""
import copy
import math
import os
import re
import stat

import yaml

from .cli import UserError, atomic_output

TOP = ("name", "base", "platform", "link1", "link2", "drive", "friction", "gravity", "encoder", "supply")
# Optional top-level sections (each also in sim/robot_file.c's optional[], robots/README.md and the
# corpus, with and without it); any other key is refused.
OPTIONAL = ("referencing", "wiring")
INDEX_MARGIN = 0.1  # sim/robot_file.c: the index's least distance from the home stop [motor turns]
PLATFORM = ("radius", "joint_angles", "mass", "inertia")
LINK = ("length", "mass", "inertia")
DRIVE = ("gear_ratio", "rotor_inertia", "torque_constant", "back_emf_constant", "resistance")
PER_LEG = {"link1": LINK, "link2": LINK, "drive": DRIVE}
# optional per-leg keys (sim/robot_file.c: drive_opt[]), kept only when given: the plant's gear play
PER_LEG_OPTIONAL = {"link1": (), "link2": (), "drive": ("backlash",)}
MAX_BYTES = 1 << 20  # sim/robot_file.h: ROBOT_FILE_MAX
MAX_DEPTH = 8

# [low, high] of each kind of value, as sim/robot_file.c's range_t (a value <= 0 where low > 0
# reads "must be positive", one < 0 where low is 0 "must not be negative")
COORD, ANGLE, FRICTION, GRAVITY = (-100, 100), (-6.3, 6.3), (0, 1e4), (-100, 100)
COULOMB, BACKLASH = (0, 1e4), (0, 0.1)  # friction.coulomb [N m], drive.backlash [rad at the joint]
LENGTH, MASS, INERTIA = (1e-4, 100), (1e-6, 1e4), (1e-12, 1e4)
RATIO, ROTOR, CONSTANT, OHM = (1e-2, 1e5), (1e-12, 100), (1e-6, 1e3), (1e-6, 1e6)
SUPPLY, ANY = (0.1, 1000), (-math.inf, math.inf)  # ANY: then checked as a whole number of counts
HOME_SPEED = (1e-3, 1)  # referencing.speed [rad/s]
RANGES = {"length": LENGTH, "mass": MASS, "inertia": INERTIA, "gear_ratio": RATIO, "rotor_inertia": ROTOR,
          "torque_constant": CONSTANT, "back_emf_constant": CONSTANT, "resistance": OHM, "backlash": BACKLASH}
DECIMAL = re.compile(r"[+-]?(?:[0-9]+(?:\.[0-9]*)?|\.[0-9]+)(?:[eE][+-]?[0-9]+)?\Z")
# YAML's printable characters (U+FEFF only as the first)
NOT_PRINTABLE = re.compile("[^\t\n\r\x20-\x7e\x85\xa0-\ud7ff\ue000-\ufefe\uff00-\ufffd\U00010000-\U0010ffff]")


class _Map(dict):
    """A mapping read from a file: its values by key, and its keys in order as written (a key twice,
    a key that is not a name: None), which the checks judge as the C side does."""

    def __init__(self, pairs):
        super().__init__((k, v) for k, v in pairs if k is not None)
        self.keys_written = [k for k, _ in pairs]


def _fail(src, path, why):
    raise UserError(f"{src}: {path}: {why}")


def _keys(src, node, path, keys, optional=()):
    if not isinstance(node, dict):
        _fail(src, path, "must be a mapping")
    written = node.keys_written if isinstance(node, _Map) else list(node)
    for i, k in enumerate(written):
        if k is None:
            _fail(src, path, "a key must be a name, not a list or a mapping")
        if k == "<<":
            _fail(src, path, "merge keys (<<) are not allowed: write each key out")
        if k in written[:i]:
            _fail(src, path, f"key '{k}' given twice")
        if k not in keys and k not in optional:
            _fail(src, path, f"unknown key '{k}'")
    for k in keys:
        if k not in node:
            _fail(src, path, f"missing key '{k}'")


def _g(v):
    """A bound as C's %g prints it."""
    return "%g" % v


def _number(src, v, path, rng):
    """A number: text in decimal notation (as read from a file), or an int or float (a description
    built in Python), within rng = (low, high)."""
    lo, hi = rng
    if isinstance(v, str):
        if not DECIMAL.match(v):
            if v in (".nan", ".NaN", ".NAN"):
                _fail(src, path, "must be a finite number, got NaN")
            if any(x in v for x in (".inf", ".Inf", ".INF")):
                _fail(src, path, f"must be a finite number, got {v}")
            _fail(src, path, f"must be a number in decimal notation, got '{v}'")
        text, x = v, float(v)  # correctly rounded, as strtod: beyond the range inf, below it subnormal or 0
    elif isinstance(v, (int, float)) and not isinstance(v, bool):
        text, x = repr(v), float(v)
        if math.isnan(x):
            _fail(src, path, "must be a finite number, got NaN")
    else:
        _fail(src, path, "must be a number")
    if lo > 0 and not x > 0:
        _fail(src, path, f"must be positive, got {text}")
    if lo == 0 and not x >= 0:
        _fail(src, path, f"must not be negative, got {text}")
    if not x >= lo:
        _fail(src, path, f"must be at least {_g(lo)}, got {text}")
    if not x <= hi:
        _fail(src, path, f"must be at most {_g(hi)}, got {text}")
    return x


def _numbers(src, v, path, n, rng):
    if not isinstance(v, list):
        _fail(src, path, "must be a list")
    if len(v) != n:
        _fail(src, path, f"must be a list of {n}, got {len(v)}")
    return [_number(src, x, f"{path}[{i}]", rng) for i, x in enumerate(v)]


def _name_ok(v):
    return isinstance(v, str) and 0 < len(v) <= 63 and all(0x20 <= ord(ch) <= 0x7e for ch in v)


def check(d, src="(robot)"):
    """A checked copy of a description (read from a file, or built in Python; per-leg groups as
    lists of three); UserError else. The C programs also check that it assembles."""
    if d is None:
        _fail(src, "(file)", "is empty")
    _keys(src, d, "(top level)", TOP, OPTIONAL)
    out = {}
    if not _name_ok(d["name"]):
        _fail(src, "name", "must be a text of 1 to 63 characters (printable ASCII)")
    out["name"] = d["name"]
    if not isinstance(d["base"], list) or len(d["base"]) != 3:
        _fail(src, "base", "must be a list of three points [x, y]")
    out["base"] = [_numbers(src, p, f"base[{i}]", 2, COORD) for i, p in enumerate(d["base"])]
    p = d["platform"]
    _keys(src, p, "platform", PLATFORM)
    out["platform"] = {"radius": _number(src, p["radius"], "platform.radius", LENGTH),
                       "joint_angles": _numbers(src, p["joint_angles"], "platform.joint_angles", 3, ANGLE),
                       "mass": _number(src, p["mass"], "platform.mass", MASS),
                       "inertia": _number(src, p["inertia"], "platform.inertia", INERTIA)}
    for key, fields in PER_LEG.items():
        v = d[key]
        if isinstance(v, list):
            if len(v) != 3:
                _fail(src, key, f"a list must have one entry per leg (3), got {len(v)}")
            legs = [(f"{key}[{i}]", m) for i, m in enumerate(v)]
        else:
            legs = [(key, v)]
        out[key] = []
        for path, m in legs:
            _keys(src, m, path, fields, PER_LEG_OPTIONAL[key])
            leg = {f: _number(src, m[f], f"{path}.{f}", RANGES[f]) for f in fields}
            leg.update({f: _number(src, m[f], f"{path}.{f}", RANGES[f]) for f in PER_LEG_OPTIONAL[key] if f in m})
            out[key].append(leg)
        if len(out[key]) == 1:
            out[key] = [dict(out[key][0]) for _ in range(3)]
    _keys(src, d["friction"], "friction", ("viscous",), ("coulomb",))
    out["friction"] = {"viscous": _number(src, d["friction"]["viscous"], "friction.viscous", FRICTION)}
    if "coulomb" in d["friction"]:  # optional: one torque for the three active joints, or a list of three
        v = d["friction"]["coulomb"]
        out["friction"]["coulomb"] = (_numbers(src, v, "friction.coulomb", 3, COULOMB) if isinstance(v, list)
                                      else [_number(src, v, "friction.coulomb", COULOMB)] * 3)
    out["gravity"] = _number(src, d["gravity"], "gravity", GRAVITY)
    _keys(src, d["encoder"], "encoder", ("counts_per_rev",), ("counts_per_motor_rev",))
    v = d["encoder"]["counts_per_rev"]
    cpr = _number(src, v, "encoder.counts_per_rev", ANY)
    if not (math.isfinite(cpr) and cpr == math.floor(cpr) and 4 <= cpr <= 2 ** 31 - 1):
        _fail(src, "encoder.counts_per_rev", f"must be a whole number of counts in [4, 2^31), got "
                                             f"{v if isinstance(v, str) else repr(v)}")
    out["encoder"] = {"counts_per_rev": int(cpr)}
    out["supply"] = _number(src, d["supply"], "supply", SUPPLY)
    _motor_counts(src, d["encoder"], out)
    if "wiring" in d:
        _wiring(src, d["wiring"], out)
    if "referencing" in d:
        _referencing(src, d["referencing"], out)
    return out


def _motor_counts(src, e, out):
    """encoder.counts_per_motor_rev (optional): whole counts per motor turn, the index's period;
    times each leg's gear ratio it is counts_per_rev (the encoder on the motor)."""
    if "counts_per_motor_rev" not in e:
        return
    v = e["counts_per_motor_rev"]
    path, cpr = "encoder.counts_per_motor_rev", out["encoder"]["counts_per_rev"]
    x = _number(src, v, path, ANY)
    text = v if isinstance(v, str) else repr(v)
    if not (math.isfinite(x) and x == math.floor(x) and 4 <= x <= cpr):
        _fail(src, path, f"must be a whole number of counts from 4 to counts_per_rev, got {text}")
    for i in range(3):
        r = out["drive"][i]["gear_ratio"]
        if abs(x * r - cpr) > 1e-9 * cpr:
            _fail(src, path, f"times drive[{i}].gear_ratio {_g(r)} must be counts_per_rev {cpr} (the encoder on "
                             f"the motor), got {text}")
    out["encoder"]["counts_per_motor_rev"] = int(x)


def _wiring(src, w, out):
    """wiring (optional): motor_sign and encoder_sign, three of 1 or -1 each."""
    _keys(src, w, "wiring", ("motor_sign", "encoder_sign"))
    out["wiring"] = {}
    for k in ("motor_sign", "encoder_sign"):
        v = _numbers(src, w[k], f"wiring.{k}", 3, ANY)
        for i, x in enumerate(v):
            if x not in (1, -1):
                _fail(src, f"wiring.{k}[{i}]", f"must be 1 or -1, got {_g(x)}")
        out["wiring"][k] = [int(x) for x in v]


def _referencing(src, r, out):
    """referencing (optional): stops [[min, max] x 3], home [min|max x 3], index_angle [3] [rad],
    speed [3] [rad/s], with encoder.counts_per_motor_rev; each index 0.1 to 0.9 of a motor turn
    from its home stop into the range. The C programs also check that the home corner assembles
    and that homing's path is clear of singularities from every start."""
    _keys(src, r, "referencing", ("stops", "home", "index_angle", "speed"))
    if "counts_per_motor_rev" not in out["encoder"]:
        _fail(src, "referencing", "needs encoder.counts_per_motor_rev (the index comes once per motor turn)")
    s = r["stops"]
    if not isinstance(s, list) or len(s) != 3:
        _fail(src, "referencing.stops", "must be a list of three [min, max]")
    stops = []
    for i, pair in enumerate(s):
        lo, hi = _numbers(src, pair, f"referencing.stops[{i}]", 2, ANGLE)
        if not hi - lo > 2 * math.pi / out["drive"][i]["gear_ratio"]:
            _fail(src, f"referencing.stops[{i}]", "max must be more than one motor turn (2 pi / gear_ratio) above min")
        stops.append([lo, hi])
    h = r["home"]
    if not isinstance(h, list) or len(h) != 3:
        _fail(src, "referencing.home", "must be a list of three of min or max")
    for i, v in enumerate(h):
        if v not in ("min", "max"):
            _fail(src, f"referencing.home[{i}]", f"must be min or max, got {v if isinstance(v, str) else '(not a word)'}")
    index = _numbers(src, r["index_angle"], "referencing.index_angle", 3, ANGLE)
    speed = _numbers(src, r["speed"], "referencing.speed", 3, HOME_SPEED)
    for i in range(3):
        turn = 2 * math.pi / out["drive"][i]["gear_ratio"]
        side = h[i]
        past = (stops[i][1] - index[i]) / turn if side == "max" else (index[i] - stops[i][0]) / turn
        if not INDEX_MARGIN <= past <= 1 - INDEX_MARGIN:
            stop = stops[i][1] if side == "max" else stops[i][0]
            _fail(src, f"referencing.index_angle[{i}]",
                  f"must lie {_g(INDEX_MARGIN)} to {_g(1 - INDEX_MARGIN)} of a motor turn ({'%.4g' % turn} rad) from "
                  f"the {side} stop {_g(stop)} into the range, got {_g(index[i])} ({'%.3g' % past} of a turn)")
    out["referencing"] = {"stops": stops, "home": list(h), "index_angle": index, "speed": speed}


def _read_bytes(path):
    """The file's bytes: a regular file of at most MAX_BYTES (a FIFO or a device is refused without
    reading it: /dev/zero would never end)."""
    try:
        fd = os.open(path, os.O_RDONLY | os.O_NONBLOCK | getattr(os, "O_CLOEXEC", 0))
    except OSError as e:
        raise UserError(f"{path}: {e.strerror}") from None
    try:
        st = os.fstat(fd)
        if stat.S_ISDIR(st.st_mode):
            raise UserError(f"{path}: is a directory (expected a robot description file)")
        if not stat.S_ISREG(st.st_mode):
            raise UserError(f"{path}: not a regular file (a FIFO, a device or a socket: refused)")
        if st.st_size > MAX_BYTES:
            raise UserError(f"{path}: {st.st_size} bytes: larger than the {MAX_BYTES} a robot file may be")
        chunks, n = [], 0
        while n <= MAX_BYTES:
            b = os.read(fd, MAX_BYTES + 1 - n)
            if not b:
                break
            chunks.append(b)
            n += len(b)
        if n > MAX_BYTES:
            raise UserError(f"{path}: larger than the {MAX_BYTES} bytes a robot file may be")
        return b"".join(chunks)
    except OSError as e:
        raise UserError(f"{path}: cannot read: {e.strerror}") from None
    finally:
        os.close(fd)


def _text(path, data):
    """The bytes as text: strict UTF-8 of YAML's printable characters (sim/robot_file.c: text_ok)."""
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError as e:
        raise UserError(f"{path}: byte {e.start}: not UTF-8 text") from None
    m = NOT_PRINTABLE.search(text[1:] if text.startswith("\ufeff") else text)
    if m:
        i = m.start() + (1 if text.startswith("\ufeff") else 0)
        raise UserError(f"{path}: byte {len(text[:i].encode('utf-8'))}: character U+{ord(text[i]):04X} is not "
                        "allowed (YAML takes printable text)")
    return text


_LOADER = getattr(yaml, "CBaseLoader", yaml.BaseLoader)  # libyaml, as the C side, when PyYAML has it


def _yaml_error(path, e):
    mark = getattr(e, "problem_mark", None) or getattr(e, "context_mark", None)
    where = f":{mark.line + 1}:{mark.column + 1}" if mark else ""
    return UserError(f"{path}{where}: not YAML: {getattr(e, 'problem', None) or e}")


def _events_ok(path, text):
    """One document, at most MAX_DEPTH deep, no anchor, alias or tag (sim/robot_file.c: events_ok),
    judged on the events before any tree is built."""
    depth = docs = 0
    try:
        for ev in yaml.parse(text, Loader=_LOADER):
            at = f"{path}:{ev.start_mark.line + 1}:{ev.start_mark.column + 1}"
            if isinstance(ev, yaml.DocumentStartEvent):
                docs += 1
                if docs > 1:
                    raise UserError(f"{at}: a second YAML document: a robot file holds one")
            elif isinstance(ev, yaml.AliasEvent):
                raise UserError(f"{at}: aliases (*{ev.anchor}) are not allowed: write the value out")
            elif isinstance(ev, (yaml.SequenceStartEvent, yaml.MappingStartEvent)):
                depth += 1
                if depth > MAX_DEPTH:
                    raise UserError(f"{at}: nested deeper than {MAX_DEPTH} levels")
            elif isinstance(ev, (yaml.SequenceEndEvent, yaml.MappingEndEvent)):
                depth -= 1
            if isinstance(ev, yaml.NodeEvent) and ev.anchor is not None:
                raise UserError(f"{at}: anchors (&{ev.anchor}) are not allowed")
            if isinstance(ev, (yaml.ScalarEvent, yaml.CollectionStartEvent)) and ev.tag is not None:
                raise UserError(f"{at}: tags ({ev.tag}) are not allowed: write the plain value")
    except yaml.YAMLError as e:
        raise _yaml_error(path, e) from None


def _plain(n):
    """A composed node as plain data: text, lists, and _Map for mappings (every key kept)."""
    if isinstance(n, yaml.ScalarNode):
        return n.value
    if isinstance(n, yaml.SequenceNode):
        return [_plain(x) for x in n.value]
    return _Map([(k.value if isinstance(k, yaml.ScalarNode) else None, _plain(v)) for k, v in n.value])


def load(path):
    """Read and check a description file (the C programs also check that it assembles)."""
    text = _text(path, _read_bytes(path))
    _events_ok(path, text)
    try:
        node = yaml.compose(text, Loader=_LOADER)
    except yaml.YAMLError as e:
        raise _yaml_error(path, e) from None
    return check(None if node is None else _plain(node), path)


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
