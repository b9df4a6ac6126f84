"""rrr-campaign's report from the table: counts, the chosen figure's spread, the worst runs with
the exact command that reproduces each, a heat map over the grid's first two numeric keys (the
worst value of each cell over the other keys and the draws) and the distribution over the draws."""
import math
import os

from . import cli

FAULT_FREE = "ok"  # the summary's fault field when nothing tripped
MISSED = "missed (never detected)"  # the fault column when a fault was injected and nothing tripped


def _num(v):
    try:
        x = float(v)
    except (TypeError, ValueError):
        return None
    return x if math.isfinite(x) else None


def default_metric(spec):
    injected = "inject" in spec.base or "inject" in spec.grid or "inject" in spec.templates
    return "extra_deviation_m" if injected else "rms_pos_err_m"


def fault_text(r):
    """The fault column: the fault that tripped; for an injected fault that nothing detected, that
    it was missed (the summary's "ok" would read as a success)."""
    f = r.get("fault")
    if f == FAULT_FREE and (_num(r.get("faults_injected")) or 0) > 0:
        return MISSED
    return _fmt(f)


def _fmt(v):
    if v is None:
        return "-"
    if isinstance(v, float):
        return f"{v:.4g}"
    return str(v)


def heatmap(spec, rows, metric, path):
    """The grid's first two keys with numeric values: the worst metric per cell. False if none."""
    keys = [k for k in spec.grid if all(_num(v) is not None for v in spec.grid[k])]
    if len(keys) < 2:
        return False
    kx, ky = keys[0], keys[1]
    xs, ys = spec.grid[kx], spec.grid[ky]
    import numpy as np
    cell = np.full((len(ys), len(xs)), np.nan)
    for r in rows:
        v = _num(r.get(metric)) if r["status"] == "ok" else None
        if v is None:
            continue
        i, j = ys.index(r[f"opt_{ky}"]), xs.index(r[f"opt_{kx}"])
        cell[i, j] = v if np.isnan(cell[i, j]) else max(cell[i, j], v)
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(figsize=(1.2 * len(xs) + 3, 0.8 * len(ys) + 2.2))
    im = ax.imshow(cell, origin="lower", aspect="auto", cmap="viridis")
    ax.set_xticks(range(len(xs)), xs)
    ax.set_yticks(range(len(ys)), ys)
    ax.set_xlabel(f"--{kx}")
    ax.set_ylabel(f"--{ky}")
    for i in range(len(ys)):
        for j in range(len(xs)):
            ax.text(j, i, "failed" if np.isnan(cell[i, j]) else f"{cell[i, j]:.3g}", ha="center", va="center",
                    color="w", fontsize=8)
    others = [k for k in spec.grid if k not in (kx, ky)] + (["the draws"] if spec.count else [])
    ax.set_title(f"{spec.name}: {metric}" + (f" (worst over {', '.join(others)})" if others else ""), fontsize=9)
    fig.colorbar(im, ax=ax)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return True


def distribution(spec, rows, metric, path):
    """Histograms over the runs: the metric, and with faults injected the detection latency."""
    vals = [_num(r.get(metric)) for r in rows if r["status"] == "ok"]
    vals = [v for v in vals if v is not None]
    if spec.count < 2 or not vals:
        return False
    lat = [r["fault_time_s"] - r["fault_onset_s"] for r in rows
           if r["status"] == "ok" and _num(r.get("fault_time_s")) is not None and _num(r.get("fault_onset_s")) is not None]
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    n = 2 if lat else 1
    fig, axs = plt.subplots(1, n, figsize=(5 * n, 3.6), squeeze=False)
    axs[0][0].hist(vals, bins=min(50, max(5, len(vals) // 5)))
    axs[0][0].set_xlabel(metric)
    axs[0][0].set_ylabel("runs")
    axs[0][0].set_title(f"{spec.name}: {len(vals)} runs", fontsize=9)
    if lat:
        axs[0][1].hist([1e3 * x for x in lat], bins=min(50, max(5, len(lat) // 5)), color="tab:orange")
        axs[0][1].set_xlabel("detection latency [ms] (fault time - onset)")
        axs[0][1].set_title(f"{len(lat)} of {len(vals)} runs tripped", fontsize=9)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return True


def report(spec, rows, folder, metric=None, worst=10, plots=True):
    """Write OUT/report.md (and the figures) and return its text."""
    metric = metric or default_metric(spec)
    ok = [r for r in rows if r["status"] == "ok"]
    if ok and not any(metric in r for r in ok):
        raise cli.UserError(f"--metric {metric}: not a summary figure (the table's columns: "
                            f"{', '.join(k for k in ok[0] if not k.startswith(('opt_', 'var_')))}); the runs are "
                            f"kept in {folder}: run again with another --metric for the report")
    failed = [r for r in rows if r["status"] != "ok"]
    tripped = [r for r in ok if r.get("fault") not in (None, FAULT_FREE)]
    vals = sorted((v, r["index"]) for r in ok if (v := _num(r.get(metric))) is not None)
    missed = [r for r in ok if fault_text(r) == MISSED]
    lines = [f"# Campaign {spec.name}", "",
             f"{len(rows)} runs: {len(ok)} ran ({len(tripped)} of them tripped a fault"
             + (f", {len(missed)} with an injected fault never detected" if missed else "")
             + f"), {len(failed)} failed.", ""]
    if vals:
        q = [v for v, _ in vals]
        med = q[len(q) // 2]
        lines += [f"{metric}: median {med:.4g}, p99 {q[min(len(q) - 1, int(0.99 * len(q)))]:.4g}, "
                  f"worst {q[-1]:.4g} (over {len(q)} runs).", ""]
    figs = []
    if plots:
        if heatmap(spec, rows, metric, os.path.join(folder, "heatmap.png")):
            figs.append("heatmap.png")
        if distribution(spec, rows, metric, os.path.join(folder, "distribution.png")):
            figs.append("distribution.png")
    lines += [f"![{f}]({f})" for f in figs] + ([""] if figs else [])
    by_index = {r["index"]: r for r in rows}
    if worst and vals:
        lines += [f"## The {min(worst, len(vals))} worst runs by {metric}", "",
                  f"| run | {metric} | fault | command |", "|---|---|---|---|"]
        for v, i in reversed(vals[-worst:]):
            r = by_index[i]
            lines.append(f"| {i} | {v:.4g} | {fault_text(r)} | `{r['command']}` |")
        lines.append("")
    if failed:
        lines += ["## Failed runs", "", "| run | error | command |", "|---|---|---|"]
        for r in failed[:max(worst, 1)]:
            lines.append(f"| {r['index']} | {_fmt(r['error']).replace('|', '/')} | `{r['command']}` |")
        if len(failed) > max(worst, 1):
            lines.append(f"| ... | {len(failed) - max(worst, 1)} more in results.csv | |")
        lines.append("")
    text = "\n".join(lines)
    with cli.atomic_output(os.path.join(folder, "report.md"), "-o") as f:
        f.write(text)
    return text
