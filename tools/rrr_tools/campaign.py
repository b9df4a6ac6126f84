"""rrr-campaign: run a campaign of rrr-sim runs (a base run, a grid, seeded random draws) on a
local process pool or a Dask distributed cluster, into one table (Parquet and CSV, a row per run:
its parameters, its summary, its exit status), with plots and the worst runs. Resumable: the runs
are journalled as they finish (OUT/runs.jsonl) and a rerun skips what is done. The spec's schema
is in tools/README.md ("Campaigns")."""
import concurrent.futures
import contextlib
import functools
import hashlib
import importlib
import json
import os
import shlex
import shutil
import socket
import subprocess
import sys
import tempfile
import time

from . import campaign_spec, cli

JOURNAL = "runs.jsonl"
META = "campaign.json"
# columns that depend on the machine and the moment, not on the run: left out when two tables
# of the same spec are compared (tests/system/test_campaign.py)
TIMING = ("worst_tick_compute_s", "wall_seconds", "run_wall_s", "worker")


def sha256_file(path):
    h = hashlib.sha256()
    with open(path, "rb") as f:
        for block in iter(lambda: f.read(1 << 20), b""):
            h.update(block)
    return h.hexdigest()


def resolve_sim(sim):
    """The rrr-sim to run: a path, or a name on PATH. Its absolute path, or UserError."""
    path = sim if os.sep in sim else shutil.which(sim)
    if not path or not os.path.isfile(path) or not os.access(path, os.X_OK):
        raise cli.UserError(f"--sim {sim}: not an executable (build it: make; or name it with --sim)")
    return os.path.abspath(path)


def options_table(sim):
    p = subprocess.run([sim, "--list-options"], capture_output=True, text=True, timeout=60, check=False)
    if p.returncode != 0:
        raise cli.UserError(f"--sim {sim}: --list-options failed ({(p.stderr or p.stdout).strip()[:200]}): "
                            "an older rrr-sim? rebuild it: make")
    return campaign_spec.parse_options_table(p.stdout)


@functools.lru_cache(maxsize=8)
def _sim_identity(sim, mtime_ns, size):
    return sha256_file(sim)


def _worker_name():
    try:
        from distributed import get_worker  # on a Dask worker: its address
        return get_worker().address
    except (ImportError, ValueError):
        return f"{socket.gethostname()}:{os.getpid()}"


def execute_one(args, sim, sim_sha256=None, timeout=600.0):
    """One run where this is called (a thread of the local pool, or a Dask worker): rrr-sim with
    args and --summary-json. A dict: status ('ok' or 'error'), exit_code, error, summary, the
    worker and the wall time. Never raises: every failure is a row with its reason."""
    out = {"status": "error", "exit_code": None, "error": "", "summary": None, "worker": _worker_name(),
           "run_wall_s": None, "sim_sha256": None}
    try:
        if os.sep not in sim:
            sim = shutil.which(sim) or sim
        st = os.stat(sim)
        out["sim_sha256"] = _sim_identity(sim, st.st_mtime_ns, st.st_size)
    except OSError as e:
        out["error"] = f"{sim}: {e.strerror} (the worker has no rrr-sim at this path)"
        return out
    if sim_sha256 and out["sim_sha256"] != sim_sha256:
        out["error"] = (f"{sim} on {out['worker']} is another build (sha256 {out['sim_sha256'][:12]}, the "
                        f"campaign's is {sim_sha256[:12]}): give every worker the same rrr-sim")
        return out
    with tempfile.TemporaryDirectory(prefix="rrr-run-") as tmp:
        js = os.path.join(tmp, "summary.json")
        t0 = time.monotonic()
        try:
            p = subprocess.run([sim, *args, "--summary-json", js], capture_output=True, text=True,
                               timeout=timeout, check=False, stdin=subprocess.DEVNULL)
        except subprocess.TimeoutExpired:
            out["error"] = f"timed out after {timeout:g} s"
            return out
        except OSError as e:
            out["error"] = f"{sim}: {e.strerror}"
            return out
        out["run_wall_s"] = time.monotonic() - t0
        out["exit_code"] = p.returncode
        msg = (p.stderr or "").strip().splitlines()
        try:
            with open(js, encoding="utf-8") as f:
                out["summary"] = json.load(f)
        except (OSError, ValueError):
            pass
        if p.returncode == 0 and out["summary"] is not None:
            out["status"] = "ok"
        else:
            out["error"] = msg[-1] if msg else (f"exit {p.returncode}, no summary" if p.returncode >= 0
                                                else f"killed by signal {-p.returncode}")
    return out


# ---- the journal: a line per finished run, appended as it finishes ----

def read_journal(folder):
    """{run_id: row} of the runs done (the last line of a run wins); a torn last line is dropped."""
    done, path = {}, os.path.join(folder, JOURNAL)
    if not os.path.exists(path):
        return done
    with open(path, encoding="utf-8") as f:
        lines = f.read().split("\n")
    for i, line in enumerate(lines):
        if not line.strip():
            continue
        try:
            row = json.loads(line)
            done[row["run_id"]] = row
        except (ValueError, KeyError, TypeError):
            if i < len(lines) - 2:  # not the last line: the journal was changed by hand
                raise cli.UserError(f"{path}: line {i + 1} is not a run record (remove the folder or use --restart)")
    return done


def _mend_journal(folder):
    """Cut a torn last line (a crash mid-write), so the next record starts a line of its own."""
    path = os.path.join(folder, JOURNAL)
    if not os.path.exists(path):
        return
    with open(path, "rb+") as f:
        data = f.read()
        if data and not data.endswith(b"\n"):
            f.truncate(data.rfind(b"\n") + 1)


def check_campaign_folder(folder):
    """-o names a new folder, an empty one, or a campaign's (it holds campaign.json): anything else
    is the user's and is refused, so that no report.md or results.csv of theirs is overwritten."""
    if os.path.lexists(folder) and not os.path.isdir(folder):
        raise cli.UserError(f"-o {folder}: exists and is not a folder")
    if not os.path.isdir(folder) or os.path.lexists(os.path.join(folder, META)):
        return
    try:
        entries = sorted(os.listdir(folder))
    except OSError as e:
        raise cli.UserError(f"-o {folder}: {e.strerror}") from None
    if entries:
        shown = ", ".join(entries[:3]) + (", ..." if len(entries) > 3 else "")
        raise cli.UserError(f"-o {folder}: a folder that is not empty and holds no campaign ({META} is missing; it "
                            f"holds {shown}): refused, so as not to overwrite its files; name a new or empty folder")


def _check_meta(folder, spec, sim_sha256, restart):
    path = os.path.join(folder, META)
    meta = {"name": spec.name, "sim_sha256": sim_sha256}
    if os.path.exists(path) and not restart:
        try:
            with open(path, encoding="utf-8") as f:
                old = json.load(f)
        except (OSError, ValueError):
            raise cli.UserError(f"{path}: unreadable (use --restart to start the folder afresh)") from None
        if old.get("name") != spec.name:
            raise cli.UserError(f"-o {folder}: holds the campaign '{old.get('name')}', not '{spec.name}' "
                                "(another folder, or --restart)")
        if old.get("sim_sha256") != sim_sha256:
            raise cli.UserError(f"-o {folder}: its runs were made by another rrr-sim build (sha256 "
                                f"{str(old.get('sim_sha256'))[:12]}, now {sim_sha256[:12]}): their figures would "
                                "mix; another folder, or --restart")
    if restart:
        with contextlib.suppress(FileNotFoundError):
            os.unlink(os.path.join(folder, JOURNAL))
    with cli.atomic_output(path, "-o") as f:
        json.dump(meta, f, indent=1)


# ---- progress ----

class Progress:
    """tqdm on a terminal; otherwise a line at every tenth, with the rate and the time left."""

    def __init__(self, total, quiet):
        self.total, self.n, self.t0, self.next = total, 0, time.monotonic(), 0.1
        self.bar = None
        self.quiet = quiet or total == 0
        if not self.quiet and sys.stderr.isatty():
            from tqdm import tqdm
            self.bar = tqdm(total=total, unit="run", file=sys.stderr, smoothing=0.05)

    def step(self):
        self.n += 1
        if self.bar is not None:
            self.bar.update(1)
        elif not self.quiet and (self.n >= self.next * self.total or self.n == self.total):
            self.next = (int(10 * self.n / self.total) + 1) / 10
            dt = time.monotonic() - self.t0
            rate = self.n / dt if dt > 0 else 0.0
            left = (self.total - self.n) / rate if rate > 0 else 0.0
            print(f"rrr-campaign: {self.n}/{self.total} runs, {rate:.1f} runs/s, {left:.0f} s left",
                  file=sys.stderr, flush=True)

    def close(self):
        if self.bar is not None:
            self.bar.close()


# ---- execution ----

def _record(journal, run, res):
    row = {"run_id": run.run_id, "index": run.index, **res}
    journal.write(json.dumps(row, sort_keys=True) + "\n")
    journal.flush()
    return row


def _local(todo, sim, sha, jobs, timeout, on_done):
    pool = concurrent.futures.ThreadPoolExecutor(max_workers=jobs)
    try:
        futs = {pool.submit(execute_one, r.args, sim, sha, timeout): r for r in todo}
        for f in concurrent.futures.as_completed(futs):
            on_done(futs[f], f.result())
    finally:
        pool.shutdown(wait=True, cancel_futures=True)


def _dask(todo, sim, sha, address, timeout, on_done):
    try:
        from distributed import Client, as_completed
    except ImportError:
        raise cli.UserError("--scheduler needs Dask's distributed package, a dependency of rrr-tools: reinstall the package") from None
    try:
        client = Client(address, timeout="20s")
    except (OSError, TimeoutError) as e:
        raise cli.UserError(f"--scheduler {address}: cannot connect ({e})") from None
    try:  # a cluster without workers would leave every run waiting
        client.wait_for_workers(1, timeout=60)
    except (TimeoutError, OSError) as e:
        client.close()
        raise cli.UserError(f"--scheduler {address}: no worker joined within 60 s ({type(e).__name__}); "
                            "start some: dask worker ADDRESS") from None
    # by the module's name, not __main__'s (python -m rrr_tools.campaign): workers import it
    remote = importlib.import_module("rrr_tools.campaign").execute_one
    try:
        futs = {}
        for r in todo:
            f = client.submit(remote, r.args, sim, sha, timeout, key=f"rrr-run-{r.run_id}", pure=False)
            futs[f.key] = (f, r)
        for f in as_completed([f for f, _ in futs.values()]):
            r = futs[f.key][1]
            try:
                res = f.result()
            except Exception as e:  # a worker lost: the run is kept as failed, with the reason
                res = {"status": "error", "exit_code": None, "error": f"dask: {type(e).__name__}: {e}",
                       "summary": None, "worker": None, "run_wall_s": None, "sim_sha256": None}
            on_done(r, res)
    finally:
        client.close()


def run_campaign(spec, folder, sim, scheduler=None, jobs=None, retry_failed=False, restart=False, timeout=600.0,
                 quiet=False, worker_sim=None, runs=None):
    """Run what the folder does not hold yet (of runs, spec.runs() when not given); return
    (runs, {run_id: row})."""
    sha = sha256_file(sim)
    check_campaign_folder(folder)
    cli.check_output_dir(folder)
    _check_meta(folder, spec, sha, restart)
    runs = runs if runs is not None else spec.runs()
    done = read_journal(folder)
    _mend_journal(folder)
    todo = [r for r in runs if r.run_id not in done or (retry_failed and done[r.run_id]["status"] != "ok")]
    if not quiet:
        print(f"rrr-campaign: {spec.name}: {len(runs)} runs, {len(runs) - len(todo)} done before, {len(todo)} to run "
              f"({'Dask at ' + scheduler if scheduler else f'{jobs or os.cpu_count()} local processes'})",
              file=sys.stderr)
    prog = Progress(len(todo), quiet)
    with open(os.path.join(folder, JOURNAL), "a", encoding="utf-8") as journal:
        def on_done(run, res):
            done[run.run_id] = _record(journal, run, res)
            prog.step()
        try:
            if scheduler:
                _dask(todo, worker_sim or sim, sha, scheduler, timeout, on_done)
            else:
                _local(todo, sim, sha, jobs or os.cpu_count() or 1, timeout, on_done)
        finally:
            prog.close()
    return runs, done


def precheck(spec, runs, sim):
    """rrr-sim --dry-run on the first run and on one run per grid value, before anything runs: a
    value rrr-sim refuses is a refusal of the spec, with its key path."""
    cases, seen = [("base", runs[0])], {runs[0].run_id}
    for k, vals in spec.grid.items():
        for i in range(len(vals)):
            r = next(x for x in runs if _grid_value(spec, x, k) == i)
            if r.run_id not in seen:
                seen.add(r.run_id)
                cases.append((f"grid.{k}[{i}]", r))

    def check(case):
        where, r = case
        try:
            p = subprocess.run([sim, *r.args, "--dry-run"], capture_output=True, text=True, timeout=120, check=False,
                               stdin=subprocess.DEVNULL)
        except (OSError, subprocess.TimeoutExpired) as e:
            raise cli.UserError(f"{spec.src}: {where}: rrr-sim cannot be run with this command line "
                                f"({getattr(e, 'strerror', None) or e})") from None
        return where, r, p

    with concurrent.futures.ThreadPoolExecutor(max_workers=os.cpu_count() or 1) as pool:
        for where, r, p in pool.map(check, cases):
            if p.returncode != 0:
                why = (p.stderr or p.stdout).strip().splitlines()
                raise cli.UserError(f"{spec.src}: {where}: rrr-sim refuses the run ({why[-1] if why else p.returncode}); "
                                    f"its command: {shlex.join([sim, *r.args])}")


def _grid_value(spec, run, key):
    """Which of grid[key]'s values a run has (its index in the list)."""
    keys = list(spec.grid)
    per = max(1, spec.count)
    i = run.index // per
    for k in reversed(keys):
        n = len(spec.grid[k])
        if k == key:
            return i % n
        i //= n
    return None


def table_rows(spec, runs, done, sim):
    """The table: a row per run of the spec, in its order, with its options, variables and summary."""
    rows = []
    opt_names = list(dict.fromkeys(k for r in runs for k in r.options))
    var_names = list(spec.variables)
    for r in runs:
        d = done.get(r.run_id)
        row = {"index": r.index, "run_id": r.run_id}
        for k in opt_names:
            v = r.options.get(k)
            row[f"opt_{k}"] = ";".join(v) if isinstance(v, list) else v
        for k, h in r.files.items():  # the contents the run read, part of its run_id
            row[f"sha256_{k}"] = h
        for k in var_names:
            row[f"var_{k}"] = r.variables.get(k)
        row["status"] = d["status"] if d else "not run"
        row["exit_code"] = d.get("exit_code") if d else None
        row["error"] = (d.get("error") or None) if d else None
        for k, v in ((d or {}).get("summary") or {}).items():
            row[k] = v
        row["run_wall_s"] = d.get("run_wall_s") if d else None
        row["worker"] = d.get("worker") if d else None
        row["sim_sha256"] = d.get("sim_sha256") if d else None
        row["command"] = shlex.join([sim, *r.args])
        rows.append(row)
    cols = list(dict.fromkeys(k for row in rows for k in row))
    return [{c: row.get(c) for c in cols} for row in rows], cols


def _column_type(values):
    import pyarrow as pa
    vals = [v for v in values if v is not None]
    if not vals:  # nothing in it (no run failed, no run settled): a column of nulls
        return pa.null()
    if all(isinstance(v, bool) for v in vals):
        return pa.bool_()
    if vals and all(isinstance(v, int) and not isinstance(v, bool) for v in vals):
        return pa.int64()
    if vals and all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in vals):
        return pa.float64()
    return pa.string()


def write_table(rows, cols, folder):
    """OUT/results.parquet (pyarrow, each column's type from its values) and OUT/results.csv."""
    import csv

    import pyarrow as pa
    import pyarrow.parquet as pq
    fields, arrays = [], []
    for c in cols:
        values = [row[c] for row in rows]
        t = _column_type(values)
        if t == pa.null():
            values = [None] * len(values)
        elif t == pa.string():
            values = [None if v is None else (v if isinstance(v, str) else json.dumps(v)) for v in values]
        elif t == pa.float64():
            values = [None if v is None else float(v) for v in values]
        fields.append(pa.field(c, t))
        arrays.append(pa.array(values, type=t))
    table = pa.Table.from_arrays(arrays, schema=pa.schema(fields))
    with cli.atomic_output(os.path.join(folder, "results.parquet"), "-o", mode="wb") as f:
        pq.write_table(table, f)
    with cli.atomic_output(os.path.join(folder, "results.csv"), "-o") as f:
        w = csv.writer(f, lineterminator="\n")
        w.writerow(cols)
        for row in rows:
            w.writerow(["" if row[c] is None else row[c] for c in cols])
    return table


def _main(argv=None):
    ap = cli.Parser(prog="rrr-campaign", description=__doc__.split("\n\n")[0].replace("\n", " "))
    ap.add_argument("spec", help="the campaign (YAML; tools/README.md, \"Campaigns\")")
    ap.add_argument("-o", "--output", required=True, help="the folder of the results (created; a rerun resumes)")
    ap.add_argument("--sim", default=None,
                    help="the rrr-sim to run (default: build/rrr-sim if present, else rrr-sim on PATH)")
    ap.add_argument("--scheduler", metavar="ADDRESS",
                    help="run on the Dask cluster whose scheduler is at ADDRESS (tcp://host:port) instead of "
                         "the local pool")
    ap.add_argument("--worker-sim", metavar="PATH",
                    help="with --scheduler: the rrr-sim path on the workers (default: the same as --sim); "
                         "it must be the same build")
    ap.add_argument("-j", "--jobs", type=cli.whole(1, 4096, "a number of processes"),
                    help="local pool: runs at a time (default: the CPU count)")
    ap.add_argument("--timeout", type=cli.number(1, 86400, "seconds"), default=600.0,
                    help="a run taking longer is stopped and kept as failed (default 600 s)")
    ap.add_argument("--count", type=cli.whole(1, campaign_spec.MAX_RUNS, "a number of draws"),
                    help="a seeded share: only the first N of the spec's random draws, at every grid point (the "
                         "same runs as the whole campaign's first N: a later run of the whole spec into the same "
                         "folder resumes them)")
    ap.add_argument("--retry-failed", action="store_true", help="run again the runs that failed before")
    ap.add_argument("--restart", action="store_true", help="discard the runs the folder holds and start afresh")
    ap.add_argument("--metric", default=None,
                    help="the summary figure the plots and the worst list use (default: extra_deviation_m when "
                         "faults are injected, else rms_pos_err_m)")
    ap.add_argument("--worst", type=cli.whole(0, 1000, "a number of runs"), default=10,
                    help="how many of the worst runs the report lists (default 10)")
    ap.add_argument("--no-plots", action="store_true", help="write the table and the report, no figures")
    ap.add_argument("-q", "--quiet", action="store_true", help="no progress")
    a = ap.parse_args(argv)
    cli.input_file(a.spec, "campaign spec")
    check_campaign_folder(a.output)
    sim = resolve_sim(a.sim or ("build/rrr-sim" if os.path.exists("build/rrr-sim") else "rrr-sim"))
    spec = campaign_spec.load(a.spec, options_table(sim))
    if a.count is not None:
        if not spec.count:
            raise cli.UserError(f"--count {a.count}: {a.spec} has no random draws to take a share of")
        if a.count > spec.count:
            raise cli.UserError(f"--count {a.count}: {a.spec} draws {spec.count} (random.count)")
        spec.count = a.count  # draw j depends only on the seed and j: the share is the campaign's first runs
    runs = spec.runs()
    precheck(spec, runs, sim)
    runs, done = run_campaign(spec, a.output, sim, scheduler=a.scheduler, jobs=a.jobs, retry_failed=a.retry_failed,
                              restart=a.restart, timeout=a.timeout, quiet=a.quiet, worker_sim=a.worker_sim, runs=runs)
    rows, cols = table_rows(spec, runs, done, sim)
    write_table(rows, cols, a.output)
    from . import campaign_report
    text = campaign_report.report(spec, rows, a.output, metric=a.metric, worst=a.worst, plots=not a.no_plots)
    if not a.quiet:
        print(text, end="")
    failed = sum(1 for r in rows if r["status"] != "ok")
    return 1 if failed else 0


def main(argv=None):
    return cli.run("rrr-campaign", _main, argv)


if __name__ == "__main__":
    sys.exit(main())
