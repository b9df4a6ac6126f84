"""rrr-plot INPUT [-o OUTDIR]: the paper's figures from an LCM log or an rrr-sim CSV.

Writes joints.png (actuated joints vs desired), passive.png (passive joints and their
estimates), platform.png (platform pose, estimate, desired), path.png (the path in the
plane with the base and the desired path), est_error.png (estimation errors) and
voltages.png."""
import math
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from . import cli, logio  # noqa: E402

L = 1.2
BASE = np.array([[0.0, 0.0], [L, 0.0], [L / 2, L * math.sqrt(3) / 2]])
FIGSIZE = (8, 6)
DPI = 100


def _save(fig, outdir, name, written):
    path = os.path.join(outdir, name)
    fig.tight_layout()
    fig.savefig(path, dpi=DPI)
    plt.close(fig)
    written.append(path)


def plot_run(run, outdir, title=None):
    os.makedirs(outdir, exist_ok=True)
    t = run["t"]
    label = title or os.path.basename(run.source)
    written = []
    closed = run.closed_loop

    def three(names, units, extra, title, file):
        """Three stacked panels: each name against time, with its companions (suffix, style, label)."""
        fig, axs = plt.subplots(3, 1, figsize=FIGSIZE, sharex=True)
        for ax, name, unit in zip(axs, names, units):
            ax.plot(t, run[name], label=name)
            if closed:
                for suffix, style, what in extra:
                    ax.plot(t, run[f"{name}{suffix}"], style, label=f"{name} {what}")
            ax.set_ylabel(f"{name} [{unit}]")
            ax.grid(True)
            ax.legend(loc="best")
        axs[-1].set_xlabel("t [s]")
        fig.suptitle(f"{title} - {label}")
        _save(fig, outdir, file, written)

    three(["theta1", "theta2", "theta3"], ["rad"] * 3, [("_d", "--", "desired")],
          "Actuated joints vs desired", "joints.png")
    three(["beta1", "beta2", "beta3"], ["rad"] * 3, [("_hat", "--", "estimated")],
          "Passive joints and their estimates", "passive.png")
    three(["x", "y", "phi"], ["m", "m", "rad"], [("_hat", "--", "estimated"), ("_d", ":", "desired")],
          "Platform pose", "platform.png")

    fig, ax = plt.subplots(figsize=FIGSIZE)
    tri = np.vstack([BASE, BASE[:1]])
    ax.plot(tri[:, 0], tri[:, 1], "k-", lw=1, label="base O1 O2 O3")
    ax.plot(BASE[:, 0], BASE[:, 1], "ko")
    if closed:
        ax.plot(run["x_d"], run["y_d"], "--", color="tab:orange", label="desired")
        if len(t):
            ax.plot(run["x_d"][-1], run["y_d"][-1], "x", ms=10, color="tab:orange", label="final target")
        ax.plot(run["x_hat"], run["y_hat"], ":", color="tab:green", label="estimated")
    ax.plot(run["x"], run["y"], color="tab:blue", label="platform centre")
    if len(t):
        ax.plot(run["x"][0], run["y"][0], "s", color="tab:blue", label="start")
        ax.plot(run["x"][-1], run["y"][-1], "*", ms=12, color="tab:red", label="end")
    ax.set_aspect("equal")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.grid(True)
    ax.legend(loc="upper right")
    ax.set_title(f"Path of the platform in the plane - {label}")
    _save(fig, outdir, "path.png", written)

    if closed:
        fig, ax = plt.subplots(figsize=FIGSIZE)
        for name in ("beta1", "beta2", "beta3", "x", "y", "phi"):
            err = np.abs(run[f"{name}_hat"] - run[name])
            ax.semilogy(t, np.maximum(err, 1e-16), label=f"|{name} estimated - {name}|")
        ax.set_xlabel("t [s]")
        ax.set_ylabel("estimation error [rad or m]")
        ax.grid(True, which="both")
        ax.legend(loc="best")
        ax.set_title(f"Estimation errors - {label}")
        _save(fig, outdir, "est_error.png", written)

    fig, ax = plt.subplots(figsize=FIGSIZE)
    for i in range(3):
        ax.plot(t, run[f"u{i+1}"], label=f"u{i+1}")
    ax.set_xlabel("t [s]")
    ax.set_ylabel("motor voltage [V]")
    ax.grid(True)
    ax.legend(loc="best")
    ax.set_title(f"Motor voltages - {label}")
    _save(fig, outdir, "voltages.png", written)
    return written


def _main(argv):
    p = cli.Parser(prog="rrr-plot", description=__doc__.splitlines()[0])
    p.add_argument("input", help="LCM log (lcm-logger format) or rrr-sim CSV")
    p.add_argument("-o", "--outdir", default=".", help="the folder the PNG files go into (default: here)")
    p.add_argument("--title", help="a label for the figure titles (default: the input's name)")
    a = p.parse_args(argv)
    run = logio.read(a.input, progress=True)
    if len(run["t"]) == 0:
        raise cli.UserError(f"{a.input}: no telemetry to plot")
    cli.check_output_dir(a.outdir, "-o")
    try:
        written = plot_run(run, a.outdir, a.title)
    except OSError as e:
        raise cli.UserError(f"-o {a.outdir}: {e.strerror or e}") from None
    for path in written:
        print(path)
    return 0


def main(argv=None):
    return cli.run("rrr-plot", _main, argv)


if __name__ == "__main__":
    sys.exit(main())
