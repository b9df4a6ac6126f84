"""Campaign specifications (rrr-campaign): load and check a spec with PyYAML, then expand it into
runs, each an rrr-sim command line. The schema is in tools/README.md ("Campaigns"); every refusal
names the key path. Expansion is deterministic: the random draws come from Python's `random.Random`
seeded by the spec's seed and the draw's number (a string seed: the same stream on every Python 3
and machine), so the same spec gives the same runs wherever it is expanded."""
import hashlib
import itertools
import math
import os
import random
import re
import string

import yaml

from .cli import UserError
from .cli import input_file as cli_input_file

TOP = ("name", "base", "grid", "random")
# what a campaign may not set: rrr-campaign owns the summary, and a campaign run is a batch run
# (not paced, no LCM, no replay)
FORBIDDEN = {"summary-json": "rrr-campaign writes each run's summary itself",
             "replay": "a campaign runs scenarios, not replays",
             "realtime": "campaign runs are not paced", "rt-priority": "campaign runs are not paced",
             "cpu": "campaign runs are not paced", "missed-max": "campaign runs are not paced",
             "lcm": "campaign runs publish nothing", "lcm-every": "campaign runs publish nothing",
             "lcm-queue": "campaign runs publish nothing", "auth-key": "campaign runs take no commands",
             "heartbeat": "campaign runs take no commands", "help": "not a run option",
             "dry-run": "not a run option", "list-options": "not a run option"}
FILE_OPTIONS = ("robot", "plant-robot", "voltages")  # paths, relative to the spec's folder
PER_RUN = ("index", "run_seed")  # placeholders every string may use besides the drawn variables
MAX_RUNS = 1_000_000
# a run's command line must fit what exec takes (Linux: 128 KiB an argument, ARG_MAX in all): an
# option's value after expansion, the whole command line, and any width in a placeholder
MAX_VALUE = 4096
MAX_COMMAND = 65536
NAME = re.compile(r"^[A-Za-z0-9][A-Za-z0-9_.-]{0,63}$")
VAR = re.compile(r"^[A-Za-z_][A-Za-z0-9_]{0,31}$")


class Run:
    """One run: its number, its stable id, the option values (name -> str or list of str) and
    the drawn variables, and the rrr-sim arguments (without the summary's)."""

    def __init__(self, index, options, variables, files=None):
        self.index = index
        self.options = options
        self.variables = variables
        self.files = dict(files or {})  # option -> sha256 of the contents of the file it names
        self.args = []
        for name, v in options.items():
            for one in (v if isinstance(v, list) else [v]):
                self.args += [f"--{name}", one]
        # the identity: the arguments and the contents of every file the run reads, so that a
        # resumed campaign whose robot file changed runs again instead of returning old figures
        ident = "\0".join(self.args)
        if self.files:
            ident += "\0\0files" + "".join(f"\0{k}\0{h}" for k, h in sorted(self.files.items()))
        self.run_id = hashlib.sha256(ident.encode()).hexdigest()[:16]


def _fail(src, path, why):
    raise UserError(f"{src}: {path}: {why}")


def parse_options_table(text):
    """rrr-sim --list-options: {name: (takes a value, repeatable)}."""
    table = {}
    for line in text.splitlines():
        parts = line.split("\t")
        if len(parts) != 3 or not parts[0].startswith("--"):
            raise UserError(f"rrr-sim --list-options: unexpected line '{line}' (an older rrr-sim? rebuild: make)")
        table[parts[0][2:]] = (parts[1] == "value", parts[2] == "repeatable")
    if "scenario" not in table:
        raise UserError("rrr-sim --list-options printed no --scenario (not rrr-sim?)")
    return table


def _num(v):
    """A YAML number (or number-looking text: YAML 1.1 reads 1e-3 as text) as int or float; None if not one."""
    if isinstance(v, bool):
        return None
    if isinstance(v, str):
        try:
            v = int(v) if re.fullmatch(r"[+-]?\d+", v.strip()) else float(v)
        except ValueError:
            return None
    if isinstance(v, (int, float)) and math.isfinite(v):
        return v
    return None


def _scalar_text(src, path, v):
    """A value as rrr-sim reads it: numbers in their shortest exact form, a list comma-joined."""
    if isinstance(v, bool) or v is None:
        _fail(src, path, f"must be a number, a string or a list of numbers, got {v!r}")
    if isinstance(v, int):
        return str(v)
    if isinstance(v, float):
        if not math.isfinite(v):
            _fail(src, path, f"must be finite, got {v}")
        return repr(v)
    if isinstance(v, str):
        if not v.strip():
            _fail(src, path, "is empty")
        return v
    if isinstance(v, list):
        if not v:
            _fail(src, path, "is an empty list")
        parts = []
        for i, x in enumerate(v):
            if isinstance(x, (list, dict)):
                _fail(src, f"{path}[{i}]", "must be a number or a string")
            parts.append(_scalar_text(src, f"{path}[{i}]", x))
        return ",".join(parts)
    _fail(src, path, f"must be a number, a string or a list of numbers, got a {type(v).__name__}")


def _value(src, path, name, v, table):
    """An option's value: str, or for a repeatable option a list of str."""
    if table[name][1] and isinstance(v, list) and all(isinstance(x, str) for x in v):
        if not v:
            _fail(src, path, "is an empty list")
        return [_scalar_text(src, f"{path}[{i}]", x) for i, x in enumerate(v)]
    return _scalar_text(src, path, v)


def _option(src, path, name, table):
    if not isinstance(name, str):
        _fail(src, path, f"an option name must be text, got {name!r}")
    if name.startswith("-"):
        _fail(src, f"{path}", "option names go without the dashes")
    if name in FORBIDDEN:
        _fail(src, path, f"--{name} cannot be set by a campaign ({FORBIDDEN[name]})")
    if name not in table:
        _fail(src, path, f"unknown rrr-sim option --{name} (rrr-sim --help lists them)")
    if not table[name][0]:
        _fail(src, path, f"--{name} takes no value")
    return name


def _fields(text):
    try:
        return [f for _, f, _, _ in string.Formatter().parse(text) if f is not None]
    except ValueError as e:
        raise ValueError(f"malformed placeholder ({e}; write {{{{ and }}}} for braces)") from None


def _check_placeholders(src, path, v, known):
    for i, text in enumerate(v if isinstance(v, list) else [v]):
        p = f"{path}[{i}]" if isinstance(v, list) else path
        try:
            fields = _fields(text)
        except ValueError as e:
            _fail(src, p, str(e))
        try:
            specs = [sp for _, f, sp, _ in string.Formatter().parse(text) if f is not None and sp]
        except ValueError:
            specs = []
        for sp in specs:
            if any(int(w) > MAX_VALUE for w in re.findall(r"\d+", sp)):
                _fail(src, p, f"placeholder format '{sp}': a width or precision above {MAX_VALUE} (the run's command "
                              "line must fit the exec limit)")
        for f in fields:
            base = re.split(r"[.\[!:]", f, maxsplit=1)[0]
            if base not in known:
                _fail(src, p, f"placeholder {{{f}}}: no variable '{base}' (drawn: "
                              f"{', '.join(sorted(known)) or 'none'}; always: index, run_seed)")


class Draw:
    """A random variable: uniform real, integer (inclusive), log-uniform or a choice."""

    KINDS = ("uniform", "integer", "log-uniform", "choice")

    def __init__(self, src, path, v):
        self.path = path
        if isinstance(v, list):
            if len(v) != 2 or _num(v[0]) is None or _num(v[1]) is None:
                _fail(src, path, "a range is a list of two numbers [low, high]; a choice is {choice: [...]}")
            lo, hi = _num(v[0]), _num(v[1])
            self.kind = "integer" if isinstance(lo, int) and isinstance(hi, int) else "uniform"
            self.args = (lo, hi)
        elif isinstance(v, dict):
            if len(v) != 1 or next(iter(v)) not in self.KINDS:
                _fail(src, path, f"a draw is one of {{{', '.join(self.KINDS)}: ...}}, got keys {list(v)}")
            self.kind, a = next(iter(v.items()))
            if self.kind == "choice":
                if not isinstance(a, list) or not a:
                    _fail(src, f"{path}.choice", "must be a non-empty list")
                self.args = tuple(a)
                return
            if not isinstance(a, list) or len(a) != 2 or _num(a[0]) is None or _num(a[1]) is None:
                _fail(src, f"{path}.{self.kind}", "must be a list of two numbers [low, high]")
            lo, hi = _num(a[0]), _num(a[1])
            if self.kind == "integer" and not (isinstance(lo, int) and isinstance(hi, int)):
                _fail(src, f"{path}.integer", "the bounds must be whole numbers")
            if self.kind == "log-uniform" and not lo > 0:
                _fail(src, f"{path}.log-uniform", "the low bound must be positive")
            self.args = (lo, hi)
        else:
            _fail(src, path, "a variable is a range [low, high] or a draw {uniform|integer|log-uniform|choice: ...}")
        if not self.args[0] <= self.args[1]:
            _fail(src, path, f"low {self.args[0]} is above high {self.args[1]}")

    def sample(self, rng):
        lo_hi = self.args
        if self.kind == "choice":
            return self.args[rng.randrange(len(self.args))]
        if self.kind == "integer":
            return rng.randint(lo_hi[0], lo_hi[1])
        if self.kind == "log-uniform":
            return math.exp(rng.uniform(math.log(lo_hi[0]), math.log(lo_hi[1])))
        return rng.uniform(lo_hi[0], lo_hi[1])


class Spec:
    """A checked campaign: name, base options, grid (option -> values), random draws."""

    def __init__(self, data, table, src="spec", folder="."):
        self.src, self.table, self.folder = src, table, folder
        self._hashes = {}
        if not isinstance(data, dict):
            _fail(src, "(top)", "a campaign is a mapping with name, base, grid and/or random")
        for k in data:
            if k not in TOP:
                _fail(src, "(top)", f"unknown key '{k}' (expected {', '.join(TOP)})")
        name = data.get("name")
        if not isinstance(name, str) or not NAME.match(name):
            _fail(src, "name", "required: letters, digits, '_', '.', '-', at most 64, e.g. pd-gains")
        self.name = name
        self.base = self._base(data.get("base", {}))
        self.grid = self._grid(data.get("grid", {}))
        self.count, self.seed, self.variables, self.templates = self._random(data.get("random"))
        known = set(self.variables) | set(PER_RUN)
        for k, v in self.base.items():
            _check_placeholders(src, f"base.{k}", v, known)
        for k, vals in self.grid.items():
            for i, v in enumerate(vals):
                _check_placeholders(src, f"grid.{k}[{i}]", v, known)
        for k, v in self.templates.items():
            if not isinstance(v, Draw):
                _check_placeholders(src, f"random.{k}", v, known)
        seen = {}
        for section, keys in (("base", self.base), ("grid", self.grid), ("random", self.templates)):
            for k in keys:
                if k in seen:
                    _fail(src, f"{section}.{k}", f"--{k} is also set in {seen[k]} (set each option in one place)")
                seen[k] = section
        if "scenario" not in seen:
            _fail(src, "base.scenario", "required (pd, pid, openloop, idle or excite), in base or grid")
        for k in ("csv",):
            if k in seen and not self._per_run(k):
                _fail(src, f"{seen[k]}.{k}", "each run needs its own file: use {index} in the name")
        n = self.points() * max(1, self.count)
        if n > MAX_RUNS:
            _fail(src, "grid", f"{n} runs: more than the {MAX_RUNS} a campaign may hold (split it)")

    def _per_run(self, k):
        vals = [self.base.get(k)] if k in self.base else self.grid.get(k) or [self.templates.get(k)]
        return all(isinstance(v, str) and "{index}" in v for v in vals)

    def _base(self, base):
        if not isinstance(base, dict):
            _fail(self.src, "base", "must be a mapping of rrr-sim options to values")
        return {_option(self.src, f"base.{k}", k, self.table): self._file(k, _value(self.src, f"base.{k}", k, v,
                                                                                 self.table))
                for k, v in base.items()}

    def _grid(self, grid):
        if not isinstance(grid, dict):
            _fail(self.src, "grid", "must be a mapping of rrr-sim options to lists of values")
        out = {}
        for k, vals in grid.items():
            _option(self.src, f"grid.{k}", k, self.table)
            if not isinstance(vals, list) or not vals:
                _fail(self.src, f"grid.{k}", "must be a non-empty list of values (one per grid line)")
            out[k] = [self._file(k, _value(self.src, f"grid.{k}[{i}]", k, v, self.table)) for i, v in enumerate(vals)]
            if len(set(map(str, out[k]))) != len(out[k]):
                _fail(self.src, f"grid.{k}", "a value is listed twice")
        return out

    def _random(self, r):
        if r is None:
            return 0, 0, {}, {}
        if not isinstance(r, dict):
            _fail(self.src, "random", "must be a mapping with count, seed and the draws")
        for k in ("count", "seed"):
            v = r.get(k)
            if isinstance(v, bool) or not isinstance(v, int):
                _fail(self.src, f"random.{k}", "required, a whole number")
        if not 1 <= r["count"] <= MAX_RUNS:
            _fail(self.src, "random.count", f"must be from 1 to {MAX_RUNS}")
        if not 0 <= r["seed"] < 2 ** 63:
            _fail(self.src, "random.seed", "must be from 0 to 2^63 - 1")
        variables, templates = {}, {}
        for k, v in r.items():
            if k in ("count", "seed"):
                continue
            path = f"random.{k}"
            if isinstance(k, str) and k in self.table:
                _option(self.src, path, k, self.table)
                if isinstance(v, str) or (isinstance(v, list) and v and all(isinstance(x, str) for x in v)):
                    templates[k] = self._file(k, _value(self.src, path, k, v, self.table))
                else:
                    templates[k] = Draw(self.src, path, v)
            elif isinstance(k, str) and VAR.match(k) and k not in PER_RUN:
                d = Draw(self.src, path, v)
                if d.kind == "choice":  # a choice of text is filled in with the variables drawn before it
                    for i, x in enumerate(d.args):
                        if isinstance(x, str):
                            _check_placeholders(self.src, f"{path}.choice[{i}]", x, set(variables) | {"run_seed"})
                variables[k] = d
            elif isinstance(k, str) and k in FORBIDDEN:
                _option(self.src, path, k, self.table)
            else:
                _fail(self.src, path, "neither an rrr-sim option nor a variable name (letters, digits, _; "
                                      "not index or run_seed)")
        return r["count"], r["seed"], variables, templates

    def _file(self, k, v):
        if k in FILE_OPTIONS and isinstance(v, str) and "{" not in v and not os.path.isabs(v):
            return os.path.normpath(os.path.join(self.folder, v))
        return v

    def points(self):
        n = 1
        for vals in self.grid.values():
            n *= len(vals)
        return n

    def runs(self):
        """Every run, in a fixed order: the grid's points (the first key slowest), and for each
        the same random draws 0..count-1 (so every grid point meets the same faults)."""
        keys = list(self.grid)
        draws = [self._draw(j) for j in range(self.count)] if self.count else [({}, {}, 0)]
        out = []
        for point in itertools.product(*(self.grid[k] for k in keys)):
            for variables, drawn, run_seed in draws:
                index = len(out)
                ctx = dict(variables, index=index, run_seed=run_seed)
                opts = {}
                for k, v in itertools.chain(self.base.items(), zip(keys, point), drawn.items()):
                    opts[k] = self._format(k, v, ctx)
                self._check_onsets(index, opts)
                run = Run(index, opts, variables, self._file_hashes(opts))
                self._check_size(run)
                out.append(run)
        return out

    def _file_hashes(self, opts):
        """{option: sha256 of the file's contents} for the run's file options (cached by path, and
        by the file's size and time, so that 10,000 runs read a robot file once)."""
        out = {}
        for k in FILE_OPTIONS:
            if k not in opts:
                continue
            path = opts[k]
            try:
                st = os.stat(path)
                key = (path, st.st_size, st.st_mtime_ns)
                if key not in self._hashes:
                    cli_input_file(path, f"--{k}")  # a FIFO or a device: refused, never read
                    h = hashlib.sha256()
                    with open(path, "rb") as f:
                        for block in iter(lambda: f.read(1 << 20), b""):
                            h.update(block)
                    self._hashes[key] = h.hexdigest()
                out[k] = self._hashes[key]
            except OSError as e:
                _fail(self.src, f"{self._where(k)}.{k}", f"{path}: {e.strerror}")
            except UserError as e:
                _fail(self.src, f"{self._where(k)}.{k}", str(e))
        return out

    def _check_size(self, run):
        """Every value and the whole command line within what exec takes, refused with the key."""
        for k, v in run.options.items():
            for one in (v if isinstance(v, list) else [v]):
                if len(one.encode()) > MAX_VALUE:
                    _fail(self.src, f"{self._where(k)}.{k}", f"run {run.index}: --{k} expands to {len(one.encode())} "
                                                             f"bytes, more than the {MAX_VALUE} an option may have "
                                                             "(the command line must fit the exec limit)")
        n = sum(len(a.encode()) + 1 for a in run.args)
        if n > MAX_COMMAND:
            _fail(self.src, "(runs)", f"run {run.index}: its command line is {n} bytes, more than {MAX_COMMAND} "
                                      "(the exec limit): fewer or shorter options")

    def _where(self, k):
        return "base" if k in self.base else "grid" if k in self.grid else "random"

    def _check_onsets(self, index, opts):
        """A fault whose onset is at or after the run's end would be counted as injected and caught
        at 0 mm: refused here when the run's duration is given (rrr-sim refuses it too, for the
        scenario's default duration)."""
        dur = _num(opts.get("duration"))
        inj = opts.get("inject")
        if dur is None or dur <= 0 or inj is None:
            return
        for text in (inj if isinstance(inj, list) else [inj]):
            onset = _num(text.rpartition("@")[2]) if "@" in text else None
            if onset is not None and onset >= dur:
                _fail(self.src, f"{self._where('inject')}.inject",
                      f"run {index}: --inject {text}: the onset {onset:g} s is at or after the run's end "
                      f"(--duration {dur:g} s), so the fault would never be injected; draw onsets within the run")

    def _draw(self, j):
        rng = random.Random(f"rrr-campaign/{self.seed}/{j}")
        run_seed = rng.randrange(1, 2 ** 31)
        variables = {}
        for k, d in self.variables.items():
            v = d.sample(rng)
            if isinstance(v, str) and "{" in v:
                v = v.format(**variables, run_seed=run_seed)
            variables[k] = v
        drawn = {}
        for k, t in self.templates.items():
            drawn[k] = _scalar_text(self.src, f"random.{k}", t.sample(rng)) if isinstance(t, Draw) else t
        return variables, drawn, run_seed

    def _format(self, k, v, ctx):
        def one(text):
            try:
                return self._file(k, text.format(**ctx)) if "{" in text else text
            except (KeyError, IndexError, ValueError, AttributeError) as e:
                raise UserError(f"{self.src}: --{k} '{text}': cannot be filled in ({e})") from None
        return [one(x) for x in v] if isinstance(v, list) else one(v)


def load(path, table):
    """Read and check a spec file: a Spec, or UserError naming the key path."""
    try:
        with open(path, encoding="utf-8") as f:
            data = yaml.safe_load(f)
    except OSError as e:
        raise UserError(f"{path}: {e.strerror}") from None
    except UnicodeDecodeError:
        raise UserError(f"{path}: not UTF-8 text") from None
    except yaml.YAMLError as e:
        mark = getattr(e, "problem_mark", None)
        where = f" at line {mark.line + 1}, column {mark.column + 1}" if mark else ""
        raise UserError(f"{path}: not valid YAML{where}: {getattr(e, 'problem', None) or e}") from None
    return Spec(data, table, src=path, folder=os.path.dirname(os.path.abspath(path)))
