"""rrr-identify: the robot's dynamic parameters from a run (an LCM log of `rrr-sim --scenario excite`,
or of the board on the bench), by least squares on the reduced dynamics with the drive's voltage
as the input. Writes a description file in which the fitted values replace the nominal ones and
the geometry is kept.

The dynamics are linear in the parameters. Per leg i, with the geometry known, the 2x2 mass block
over (theta_i, beta_i) (DYNAMICS.md) and its velocity terms depend on the leg's inertial values
only through three combinations, the base parameters:
    P1_i = J1 + m1 l1^2 / 4 + r^2 Jm + m2 l1^2      (all that turns with theta_i alone)
    P2_i = J2 + m2 l2^2 / 4                          (link 2 about its elbow)
    m2_i                                             (through h0 = m2 l1 l2, the cos/sin beta coupling)
and the platform's m3 and J3. m1, J1 and Jm cannot be told apart: they only ever appear summed
in P1 (with gravity they would not, through m1's moment; this robot is horizontal). Nor can the
platform's mass be told from the links 2: the end B_i of each rides on the platform, and adding
the same share to every leg (P1, P2 and m2 in the proportions l1^2 : l2^2 / 2 ... , the regressor's
null vector) while taking three times it from m3 leaves every motion unchanged: m3 keeps its
nominal value (a platform is easily weighed) and the legs' values are relative to it. The drive
gives D_s,i = r^2 Km Ke / Ra (the damping) and B_s,i = r Km / Ra (volts to torque). Scaling every
parameter and every B_s by one factor leaves the motion unchanged, so one scale is fixed: B_s of
leg 1 keeps its nominal value (the controller's voltages depend on the ratios only). That leaves
15 unknowns: P1, P2, m2 per leg, J3, D_s per leg, B_s of legs 2 and 3.

Per sample, three equations (eq. 4 written through the constraints, R = [I; -Phi_y^-1 Phi_theta]):
    R^T (M_s qddot + c_s) + D_s,i thetadot_i = B_s,i u_i,
with theta, thetadot, thetaddot from the encoder readings by a Savitzky-Golay filter (a symmetric
kernel: zero phase), the passive joints and the pose from the constraints (Newton from the logged
estimate), their rates from the constraints' derivatives, and the voltages smoothed alike.
In the file, P1 goes to the rotor inertia (J1 and m1 kept), P2 to J2, B_s to the torque constant
and D_s to the back-emf constant (gear ratio and resistance kept)."""
import math
import os
import sys

import numpy as np

from . import cli, logio, robot

MODE_RUNNING = 2
# The filter: a polynomial of degree 9 over +-0.12 s. Measured on an excite run of the paper's
# robot (model = plant, 100,000 counts per turn): quantisation noise in the accelerations biases
# least squares towards zero (the noise is in the regressor), a low degree over a long window
# biases the accelerations of the fast harmonics; degree 9 over +-0.12 s leaves 1.4 % on B_s and
# 7 % on the worst base parameter, degree 3 over +-0.02 s 23 % and 60 %.
ORDER = 9
NAMES = ([f"P1[{i}]" for i in range(3)] + [f"P2[{i}]" for i in range(3)] + [f"m2[{i}]" for i in range(3)]
         + ["J3"] + [f"D_s[{i}]" for i in range(3)] + ["B_s[1]", "B_s[2]"])


def savgol(n_half, order, h):
    """Savitzky-Golay kernels (value, first and second derivative) for 2 n_half + 1 samples."""
    k = np.arange(-n_half, n_half + 1) * h
    A = np.vander(k, order + 1, increasing=True)
    P = np.linalg.pinv(A)  # rows: the polynomial's coefficients from the samples
    return P[0], P[1], 2 * P[2]


def smooth(x, kern):
    """x (N, m) filtered along its first axis with a centred kernel: 'valid' part, N - len + 1 rows."""
    return np.stack([np.convolve(x[:, j], kern[::-1], mode="valid") for j in range(x.shape[1])], axis=1)


class Geometry:
    def __init__(self, r):
        self.O = np.array(r["base"], dtype=float)
        self.l1 = np.array([leg["length"] for leg in r["link1"]])
        self.l2 = np.array([leg["length"] for leg in r["link2"]])
        self.b = r["platform"]["radius"]
        self.alpha = np.array(r["platform"]["joint_angles"])

    def phi(self, th, y):
        """Constraint residuals (N, 6) for joint angles th (N, 3) and y = [beta, x, y, phi] (N, 6)."""
        beta, X = y[:, :3], y[:, 3:]
        psi = th + beta
        A = X[:, 2:3] + self.alpha
        ox = self.O[:, 0] + self.l1 * np.cos(th) + self.l2 * np.cos(psi) - X[:, 0:1] - self.b * np.cos(A)
        oy = self.O[:, 1] + self.l1 * np.sin(th) + self.l2 * np.sin(psi) - X[:, 1:2] - self.b * np.sin(A)
        return np.stack([ox, oy], axis=2).reshape(-1, 6)

    def jacobians(self, th, y):
        """Phi_theta (N, 6, 3), Phi_y (N, 6, 6)."""
        n = th.shape[0]
        beta, X = y[:, :3], y[:, 3:]
        psi = th + beta
        A = X[:, 2:3] + self.alpha
        Pt = np.zeros((n, 6, 3))
        Py = np.zeros((n, 6, 6))
        for i in range(3):
            Pt[:, 2 * i, i] = -self.l1[i] * np.sin(th[:, i]) - self.l2[i] * np.sin(psi[:, i])
            Pt[:, 2 * i + 1, i] = self.l1[i] * np.cos(th[:, i]) + self.l2[i] * np.cos(psi[:, i])
            Py[:, 2 * i, i] = -self.l2[i] * np.sin(psi[:, i])
            Py[:, 2 * i + 1, i] = self.l2[i] * np.cos(psi[:, i])
            Py[:, 2 * i, 3] = -1.0
            Py[:, 2 * i + 1, 4] = -1.0
            Py[:, 2 * i, 5] = self.b * np.sin(A[:, i])
            Py[:, 2 * i + 1, 5] = -self.b * np.cos(A[:, i])
        return Pt, Py

    def gamma(self, th, y, thd, yd):
        """The constraints' velocity-product terms: Phi_theta thdd + Phi_y ydd + gamma = 0."""
        psi = th + y[:, :3]
        psid = thd + yd[:, :3]
        A = y[:, 5:6] + self.alpha
        w2 = yd[:, 5:6] ** 2
        gx = -self.l1 * np.cos(th) * thd ** 2 - self.l2 * np.cos(psi) * psid ** 2 + self.b * np.cos(A) * w2
        gy = -self.l1 * np.sin(th) * thd ** 2 - self.l2 * np.sin(psi) * psid ** 2 + self.b * np.sin(A) * w2
        return np.stack([gx, gy], axis=2).reshape(-1, 6)

    def solve_y(self, th, y0, iters=6):
        y = y0.copy()
        for _ in range(iters):
            _, Py = self.jacobians(th, y)
            y -= np.linalg.solve(Py, self.phi(th, y)[..., None])[..., 0]
        return y


def regressor(g, th, thd, thdd, y, yd, ydd, u, B1, m3):
    """Y (3N, 15) and b (3N): the reduced dynamics, linear in the 15 unknowns (module doc); B_s[0]
    and m3 known, their terms on the right-hand side."""
    n = th.shape[0]
    Pt, Py = g.jacobians(th, y)
    Rdep = -np.linalg.solve(Py, Pt)  # (N, 6, 3): the dependent rows of R
    beta, bd, bdd = y[:, :3], yd[:, :3], ydd[:, :3]
    cb, sb = np.cos(beta), np.sin(beta)
    cols = []
    # w (9-vector per sample) for each parameter, then R^T w = w_theta + Rdep^T w_y
    def proj(w):
        return w[:, :3] + np.einsum("nki,nk->ni", Rdep, w[:, 3:])
    for i in range(3):  # P1_i
        w = np.zeros((n, 9))
        w[:, i] = thdd[:, i]
        cols.append(proj(w))
    for i in range(3):  # P2_i
        w = np.zeros((n, 9))
        w[:, i] = w[:, 3 + i] = thdd[:, i] + bdd[:, i]
        cols.append(proj(w))
    for i in range(3):  # m2_i, through h0 = m2 l1 l2
        w = np.zeros((n, 9))
        ll = g.l1[i] * g.l2[i]
        w[:, i] = ll * (cb[:, i] * thdd[:, i] + cb[:, i] / 2 * bdd[:, i]
                        - sb[:, i] * (thd[:, i] * bd[:, i] + bd[:, i] ** 2 / 2))
        w[:, 3 + i] = ll * (cb[:, i] / 2 * thdd[:, i] + sb[:, i] * thd[:, i] ** 2 / 2)
        cols.append(proj(w))
    w = np.zeros((n, 9))  # m3, known
    w[:, 6], w[:, 7] = ydd[:, 3], ydd[:, 4]
    known = m3 * proj(w)
    w = np.zeros((n, 9))  # J3
    w[:, 8] = ydd[:, 5]
    cols.append(proj(w))
    for i in range(3):  # D_s,i
        c = np.zeros((n, 3))
        c[:, i] = thd[:, i]
        cols.append(c)
    for i in (1, 2):  # B_s,i to the left-hand side
        c = np.zeros((n, 3))
        c[:, i] = -u[:, i]
        cols.append(c)
    Y = np.stack(cols, axis=2).reshape(3 * n, len(cols))
    rhs = -known
    rhs[:, 0] += B1 * u[:, 0]
    return Y, rhs.reshape(-1)


def prepare(run, g, window):
    """The samples of the run while RUNNING, filtered: th, thd, thdd, y, yd, ydd, u."""
    if "theta1_meas" not in run:
        raise cli.UserError(f"{run.source}: an LCM log of telemetry is needed (the encoder readings)")
    keep = run["mode"] == MODE_RUNNING
    if keep.sum() < 4 * window + 10:
        raise cli.UserError(f"{run.source}: {int(keep.sum())} samples while running: too few to identify "
                            f"(an excite run of 20 s gives 20,000)")
    idx = np.flatnonzero(keep)
    if np.any(np.diff(idx) != 1):  # one contiguous stretch: the longest
        cuts = np.flatnonzero(np.diff(idx) != 1)
        bounds = np.concatenate([[0], cuts + 1, [len(idx)]])
        k = np.argmax(np.diff(bounds))
        idx = idx[bounds[k]:bounds[k + 1]]
    t = run["t"][idx]
    h = float(np.median(np.diff(t)))
    if not h > 0:
        raise cli.UserError(f"{run.source}: the samples' times do not increase")
    th = np.stack([run[f"theta{i}_meas"][idx] for i in (1, 2, 3)], axis=1)
    u = np.stack([run[f"u{i}"][idx] for i in (1, 2, 3)], axis=1)
    yhat = np.stack([run[c][idx] for c in ("beta1_hat", "beta2_hat", "beta3_hat", "x_hat", "y_hat", "phi_hat")], axis=1)
    k0, k1, k2 = savgol(window, ORDER, h)
    th_s, thd, thdd = smooth(th, k0), smooth(th, k1), smooth(th, k2)
    # u_k is held over [t_k, t_k+1): at t_k the mean of the two holds either side
    u_mid = np.vstack([u[:1], (u[:-1] + u[1:]) / 2])
    u_s = smooth(u_mid, k0)
    ys = yhat[window:len(yhat) - window]
    y = g.solve_y(th_s, ys)
    Pt, Py = g.jacobians(th_s, y)
    yd = -np.linalg.solve(Py, np.einsum("nkj,nj->nk", Pt, thd)[..., None])[..., 0]
    gam = g.gamma(th_s, y, thd, yd)
    ydd = -np.linalg.solve(Py, (np.einsum("nkj,nj->nk", Pt, thdd) + gam)[..., None])[..., 0]
    return th_s, thd, thdd, y, yd, ydd, u_s, h


def fit(Y, b):
    """Least squares with the columns scaled: the estimate, its standard deviations, cond(Y)."""
    scale = np.linalg.norm(Y, axis=0)
    if np.any(scale == 0):
        bad = [NAMES[k] for k in np.flatnonzero(scale == 0)]
        raise cli.UserError(f"the run does not excite {', '.join(bad)}")
    Ys = Y / scale
    p_s, *_ = np.linalg.lstsq(Ys, b, rcond=None)
    p = p_s / scale
    r = b - Y @ p
    dof = max(Y.shape[0] - Y.shape[1], 1)
    s2 = float(r @ r) / dof
    cov_s = s2 * np.linalg.inv(Ys.T @ Ys)
    sd = np.sqrt(np.diag(cov_s)) / scale
    return p, sd, float(np.linalg.cond(Ys)), math.sqrt(s2)


# The deviations. Least squares' own standard deviation (stat.) counts only the residual's
# spread, as if each equation's error were independent and the regressor exact. Neither holds:
# the velocities and accelerations come from a filter of the encoder readings, whose bias (the
# Savitzky-Golay fit lags and flattens the fast harmonics) and quantisation noise (noise in the
# regressor biases least squares towards zero, errors-in-variables) enter every equation alike.
# Measured on the paper's robot with the model exact: P2[2] 7.3 % off with a stat. deviation 38
# times smaller; with exact readings (--sensors ideal) still 5.6 % off, so the filter's bias is
# most of it. Both biases change with the filter's width while the parameters do not, so the
# tool refits at 5/6 and 7/6 of the width and takes the larger change of each parameter as its
# filter term (filter); std dev combines the two. On that run every parameter is then within
# 2.5 std devs of the truth (tests/system/test_identify.py), P2[2] within 0.7.
SPREAD = (5 / 6, 7 / 6)
DEVIATIONS_NOTE = ("std dev: the least-squares deviation (stat., independent errors and an exact regressor "
                   "assumed) combined with the filter term (the larger change of the parameter when the filter "
                   "is 1/6 narrower or wider), which stands for the bias of the filtered rates and the encoders' "
                   "quantisation noise in them (errors-in-variables); see docs/user-guide.md, Identification")


def filter_spread(p, others):
    """The filter term of each parameter: the largest change from p among the refits."""
    return np.max(np.abs(np.array(others) - p), axis=0)


def fitted_robot(nominal, p):
    """The nominal description with the fitted values in (module doc)."""
    r = robot.check(nominal)
    P1, P2, m2 = p[0:3], p[3:6], p[6:9]
    J3, D = p[9], p[10:13]
    B = [None, p[13], p[14]]
    for i in range(3):
        l1, l2 = r["link1"][i]["length"], r["link2"][i]["length"]
        dr = r["drive"][i]
        if not m2[i] > 0:
            raise cli.UserError(f"fitted m2[{i}] = {m2[i]:.4g} kg is not positive: the run does not tell it")
        r["link2"][i]["mass"] = float(m2[i])
        J2 = P2[i] - m2[i] * l2 ** 2 / 4
        if not J2 > 0:
            raise cli.UserError(f"fitted J2[{i}] = {J2:.4g} kg m^2 is not positive: the run does not tell it")
        r["link2"][i]["inertia"] = float(J2)
        m1, J1 = r["link1"][i]["mass"], r["link1"][i]["inertia"]
        Jm = (P1[i] - J1 - m1 * l1 ** 2 / 4 - m2[i] * l1 ** 2) / dr["gear_ratio"] ** 2
        if not Jm > 0:
            raise cli.UserError(f"fitted P1[{i}] = {P1[i]:.4g} kg m^2 leaves no rotor inertia: the nominal link 1 "
                                f"is heavier than the run shows")
        dr["rotor_inertia"] = float(Jm)
        if B[i] is not None:
            if not B[i] > 0:
                raise cli.UserError(f"fitted B_s[{i}] = {B[i]:.4g} N m/V is not positive")
            dr["torque_constant"] = float(B[i] * dr["resistance"] / dr["gear_ratio"])
        Bs = dr["gear_ratio"] * dr["torque_constant"] / dr["resistance"]
        if not D[i] > 0:
            raise cli.UserError(f"fitted D_s[{i}] = {D[i]:.4g} N m s/rad is not positive")
        dr["back_emf_constant"] = float(D[i] / (dr["gear_ratio"] * Bs))
    if not J3 > 0:
        raise cli.UserError(f"fitted platform inertia {J3:.4g} kg m^2 is not positive")
    r["platform"]["inertia"] = float(J3)
    r["name"] = (r["name"] + "-fitted")[:63]
    return r


def nominal_params(r):
    """The 16 unknowns of a description (for the comparison column)."""
    out = []
    for i in range(3):
        l1, l2 = r["link1"][i]["length"], r["link2"][i]["length"]
        m1, J1 = r["link1"][i]["mass"], r["link1"][i]["inertia"]
        m2, J2 = r["link2"][i]["mass"], r["link2"][i]["inertia"]
        d = r["drive"][i]
        out.append(J1 + m1 * l1 ** 2 / 4 + d["gear_ratio"] ** 2 * d["rotor_inertia"] + m2 * l1 ** 2)
    out += [r["link2"][i]["inertia"] + r["link2"][i]["mass"] * r["link2"][i]["length"] ** 2 / 4 for i in range(3)]
    out += [r["link2"][i]["mass"] for i in range(3)]
    out += [r["platform"]["inertia"]]
    bs = [d["gear_ratio"] * d["torque_constant"] / d["resistance"] for d in r["drive"]]
    out += [d["gear_ratio"] * b * d["back_emf_constant"] for d, b in zip(r["drive"], bs)]
    out += [bs[1], bs[2]]
    return np.array(out), bs[0], r["platform"]["mass"]


def _main(argv=None):
    ap = cli.Parser(prog="rrr-identify", description=__doc__.splitlines()[0])
    ap.add_argument("log", help="an LCM log of the run's telemetry (rrr-sim --scenario excite --lcm file://LOG)")
    ap.add_argument("--robot", required=True, help="the nominal description file (its geometry is kept)")
    ap.add_argument("-o", "--output", required=True, help="the fitted description file to write")
    ap.add_argument("--window", type=cli.number(0.005, 0.5, "a filter half-width [s]"), default=0.12,
                    help="the Savitzky-Golay filter's half-width [s] (default 0.12, degree 9)")
    a = ap.parse_args(argv)
    cli.input_file(a.log, "LCM log")
    cli.check_output(a.output)
    nominal = robot.load(a.robot)
    run = logio.read(a.log)
    if not run.closed_loop:
        raise cli.UserError(f"{a.log}: not a closed-loop run")
    t = run["t"]
    h = float(np.median(np.diff(t))) if len(t) > 1 else 0.0
    if not h > 0:
        raise cli.UserError(f"{a.log}: the samples' times do not increase")
    g = Geometry(nominal)
    p0, B1, m3 = nominal_params(nominal)

    def fit_window(w):
        win = max(ORDER, int(round(w / h)))
        th, thd, thdd, y, yd, ydd, u, _ = prepare(run, g, win)
        Y, b = regressor(g, th, thd, thdd, y, yd, ydd, u, B1, m3)
        return th.shape[0], fit(Y, b)

    n, (p, sd, cond, rms) = fit_window(a.window)
    bias = filter_spread(p, [fit_window(a.window * f)[1][0] for f in SPREAD])
    total = np.hypot(sd, bias)
    print(f"rrr-identify: {n} samples ({3 * n} equations), 15 base parameters, "
          f"B_s[0] fixed at {B1:.6g} N m/V and the platform's mass at {m3:.6g} kg; regressor condition "
          f"number {cond:.3g} (columns scaled); residual RMS {rms:.3g} N m")
    print(f"{'parameter':10s} {'fitted':>12s} {'std dev':>10s} {'(stat.':>9s} {'filter)':>9s} {'nominal':>12s}")
    for name, v, t, s, f, v0 in zip(NAMES, p, total, sd, bias, p0):
        print(f"{name:10s} {v:12.6g} {t:10.2g} {s:9.2g} {f:9.2g} {v0:12.6g}")
    print(DEVIATIONS_NOTE)
    fitted = fitted_robot(nominal, p)
    robot.save(fitted, a.output, header=f"# rrr-identify from {os.path.basename(a.log)} with {a.robot}: "
                                        f"cond {cond:.3g}, residual RMS {rms:.3g} N m\n")
    print(f"wrote {a.output}")
    return 0


def main(argv=None):
    return cli.run("rrr-identify", _main, argv)


if __name__ == "__main__":
    sys.exit(main())
