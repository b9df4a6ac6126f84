"""rrr-monitor: watch a running loop over LCM: mode, faults, errors, worst tick time.

--text prints a line a period to the terminal; without it a plotting window scrolls
the platform's position error, the constraint residual and the voltages."""
import collections
import math
import select
import sys
import time

from . import cli
from . import types as T


class State:
    def __init__(self, window):
        self.tel = None
        self.status = None
        self.n = 0
        self.gaps = 0
        self.last_seq = None
        self.hist = collections.deque(maxlen=window)

    def on_telemetry(self, channel, data):
        try:
            m = T.telemetry_t.decode(data)
        except Exception:  # a corrupt or foreign message on the channel: counted, not fatal
            self.bad = getattr(self, "bad", 0) + 1
            return
        if self.last_seq is not None and m.seq != self.last_seq + 1:
            self.gaps += 1
        self.last_seq = m.seq
        self.tel = m
        self.n += 1
        # x_d is a target only while driving (RUNNING or ARMED); otherwise there is no error to show
        driving = m.mode in (T.telemetry_t.MODE_RUNNING, T.telemetry_t.MODE_ARMED)
        x = m.y_true if m.has_truth else m.yhat
        err = math.hypot(x[3] - m.x_d[0], x[4] - m.x_d[1]) if driving else float("nan")
        self.hist.append((m.utime * 1e-6, err, max(abs(v) for v in m.phi_res), list(m.u)))

    def on_status(self, channel, data):
        try:
            self.status = T.status_t.decode(data)
        except Exception:
            self.bad = getattr(self, "bad", 0) + 1

    def line(self):
        m, s = self.tel, self.status
        if m is None:
            return "waiting for RRR_TELEMETRY ..."
        err = self.hist[-1][1] if self.hist else float("nan")
        txt = (f"t {m.utime * 1e-6:8.3f} s  mode {T.MODES.get(m.mode, m.mode):7s} "
               f"fault {m.fault:2d}  |x - x_d| {1e3 * err:8.3f} mm  "
               f"residual {self.hist[-1][2]:.2e} m  u [{m.u[0]:6.2f} {m.u[1]:6.2f} {m.u[2]:6.2f}] V  "
               f"frames {self.n} gaps {self.gaps}")
        if s is not None:
            txt += (f"  worst tick {s.worst_tick_ns / 1e3:.1f} us  dropped {s.telemetry_dropped}"
                    f"  overruns {s.overruns}" + (f"  FAULT: {s.fault_text}" if s.fault else ""))
        return txt


def pump(lc, seconds):
    end = time.monotonic() + seconds
    while True:
        left = end - time.monotonic()
        if left <= 0:
            return
        r, _, _ = select.select([lc.fileno()], [], [], left)
        if r:
            lc.handle()


def main(argv=None):
    p = cli.Parser(prog="rrr-monitor", description=__doc__.splitlines()[0])
    p.add_argument("--lcm", default=None, help="LCM URL (default: LCM's default)")
    p.add_argument("--text", action="store_true", help="print lines to the terminal instead of a window")
    p.add_argument("--period", type=cli.number(0.01, 3600, "a period [s]"), default=0.5,
                   help="seconds between updates (default 0.5)")
    p.add_argument("--duration", type=cli.number(0, 1e7, "a duration [s]"), default=None,
                   help="stop after this many seconds")
    p.add_argument("--window", type=cli.whole(10, 10**7, "a tick count"), default=5000,
                   help="ticks the plot keeps (default 5000)")
    a = p.parse_args(argv)
    import lcm
    try:
        lc = lcm.LCM(a.lcm) if a.lcm else lcm.LCM()
    except RuntimeError:
        print(f"rrr-monitor: --lcm {a.lcm or '(default)'}: LCM cannot open this URL", file=sys.stderr)
        return 2
    st = State(a.window)
    lc.subscribe(T.CH_TELEMETRY, st.on_telemetry)
    lc.subscribe(T.CH_STATUS, st.on_status)
    t0 = time.monotonic()
    if a.text:
        while a.duration is None or time.monotonic() - t0 < a.duration:
            pump(lc, a.period)
            print(st.line(), flush=True)
        return 0
    import matplotlib
    import matplotlib.pyplot as plt
    backend = matplotlib.get_backend().lower()
    if backend in ("agg", "pdf", "ps", "svg", "cairo", "template") or backend.startswith("module://matplotlib_inline"):
        print(f"rrr-monitor: no window to draw in (matplotlib's backend is {matplotlib.get_backend()}: no display?); "
              "nothing will be shown. Use --text for lines on the terminal.", file=sys.stderr, flush=True)
    fig, axs = plt.subplots(3, 1, figsize=(9, 7), sharex=True)
    plt.ion()
    while a.duration is None or time.monotonic() - t0 < a.duration:
        pump(lc, a.period)
        if not st.hist:
            continue
        t = [h[0] for h in st.hist]
        for ax in axs:
            ax.cla()
            ax.grid(True)
        axs[0].plot(t, [1e3 * h[1] for h in st.hist])
        axs[0].set_ylabel("|x - x_d| [mm]")
        axs[1].semilogy(t, [max(h[2], 1e-16) for h in st.hist])
        axs[1].set_ylabel("residual [m]")
        for i in range(3):
            axs[2].plot(t, [h[3][i] for h in st.hist], label=f"u{i+1}")
        axs[2].set_ylabel("u [V]")
        axs[2].set_xlabel("t [s]")
        axs[2].legend(loc="upper left")
        fig.suptitle(st.line()[:120], fontsize=8)
        plt.pause(0.001)
    return 0


if __name__ == "__main__":
    sys.exit(main())
