"""The control tick written the way a lab writes it first: NumPy, dense matrices,
np.linalg.solve on the 6x6 Phi_y, R and M_theta formed explicitly. A reference for
the benchmark (C over NumPy), with the same estimator (23) and computed-torque
PID (8)-(9) along the paper's circle."""
import math
import time

import numpy as np

L, l1, l2 = 1.2, 0.581, 0.620
b = 0.2 / math.sqrt(3)
O = np.array([[0, 0], [L, 0], [L / 2, L * math.sqrt(3) / 2]])
alpha = np.array([7 * math.pi / 6, -math.pi / 6, math.pi / 2])
m1, J1, m2, J2, m3, J3 = 2.072, 0.13, 0.75, 0.03, 0.978, 0.007
r, Jm, Km, Ke, Ra = 10.0, 0.01, 3.0, 0.1, 3.0
Bs, Ds = r * Km / Ra, r * r * Km * Ke / Ra
K = 100.0
Kp, Ki, Kd = 2850.0, 100.0, 250.0


def phi(th, y):
    beta, x = y[:3], y[3:]
    out = np.empty(6)
    for i in range(3):
        out[2 * i] = O[i, 0] + l1 * np.cos(th[i]) + l2 * np.cos(th[i] + beta[i]) - x[0] - b * np.cos(x[2] + alpha[i])
        out[2 * i + 1] = O[i, 1] + l1 * np.sin(th[i]) + l2 * np.sin(th[i] + beta[i]) - x[1] - b * np.sin(x[2] + alpha[i])
    return out


def jacobians(th, y):
    beta, x = y[:3], y[3:]
    Pt, Py = np.zeros((6, 3)), np.zeros((6, 6))
    for i in range(3):
        ps, pa = th[i] + beta[i], x[2] + alpha[i]
        Pt[2 * i, i] = -l1 * np.sin(th[i]) - l2 * np.sin(ps)
        Pt[2 * i + 1, i] = l1 * np.cos(th[i]) + l2 * np.cos(ps)
        Py[2 * i, i], Py[2 * i + 1, i] = -l2 * np.sin(ps), l2 * np.cos(ps)
        Py[2 * i, 3], Py[2 * i + 1, 4] = -1, -1
        Py[2 * i, 5], Py[2 * i + 1, 5] = b * np.sin(pa), -b * np.cos(pa)
    return Pt, Py


def mass(y):
    M = np.zeros((9, 9))
    k2 = m2 * l2 ** 2 / 4 + J2
    for i in range(3):
        h = m2 * l1 * l2 * np.cos(y[i])
        M[i, i] = J1 + m1 * l1 ** 2 / 4 + r * r * Jm + m2 * l1 ** 2 + k2 + h
        M[i, 3 + i] = M[3 + i, i] = k2 + h / 2
        M[3 + i, 3 + i] = k2
    M[6, 6] = M[7, 7] = m3
    M[8, 8] = J3
    return M


def coriolis(y, thd, yd):
    c = np.zeros(9)
    for i in range(3):
        h = m2 * l1 * l2 * np.sin(y[i])
        c[i] = -h * (thd[i] * yd[i] + yd[i] ** 2 / 2)
        c[3 + i] = h * thd[i] ** 2 / 2
    return c


def gamma(th, y, thd, yd):
    g = np.zeros(6)
    for i in range(3):
        ps, pa = th[i] + y[i], y[5] + alpha[i]
        psd = thd[i] + yd[i]
        g[2 * i] = -l1 * np.cos(th[i]) * thd[i] ** 2 - l2 * np.cos(ps) * psd ** 2 + b * np.cos(pa) * yd[5] ** 2
        g[2 * i + 1] = -l1 * np.sin(th[i]) * thd[i] ** 2 - l2 * np.sin(ps) * psd ** 2 + b * np.sin(pa) * yd[5] ** 2
    return g


def ik(x):
    th, be = np.empty(3), np.empty(3)
    for i in range(3):
        d = x[:2] + b * np.array([np.cos(x[2] + alpha[i]), np.sin(x[2] + alpha[i])]) - O[i]
        cb = (d @ d - l1 ** 2 - l2 ** 2) / (2 * l1 * l2)
        be[i] = -np.arccos(cb)
        th[i] = np.arctan2(d[1], d[0]) - np.arctan2(l2 * np.sin(be[i]), l1 + l2 * np.cos(be[i]))
    return th, be


def ik_derivatives(x, xd, xdd):
    th, be = ik(x)
    y = np.concatenate([be, x])
    Pt, Py = jacobians(th, y)
    # thetadot from the velocity constraint: Phi_theta thd + Phi_y yd = 0 with yd[3:] = xd
    A = np.hstack([Pt, Py[:, :3]])
    sol = np.linalg.solve(A, -Py[:, 3:] @ xd)
    thd, bed = sol[:3], sol[3:]
    g = gamma(th, y, thd, np.concatenate([bed, xd]))
    sol2 = np.linalg.solve(A, -Py[:, 3:] @ xdd - g)
    return th, thd, sol2[:3]


class Tick:
    def __init__(self, yhat0, h=1e-3):
        self.y, self.h, self.integral = np.array(yhat0, float), h, np.zeros(3)

    def __call__(self, t, th, thd):
        # estimator (23)
        Pt, Py = jacobians(th, self.y)
        yd = -np.linalg.solve(Py, Pt @ thd + K * phi(th, self.y))
        # trajectory: the circle and its inverse kinematics
        w = math.pi / 2
        x = np.array([0.30 + 0.12 * math.cos(w * t), 0.40 + 0.12 * math.sin(w * t), 0.0])
        xd = np.array([-0.12 * w * math.sin(w * t), 0.12 * w * math.cos(w * t), 0.0])
        xdd = np.array([-0.12 * w * w * math.cos(w * t), -0.12 * w * w * math.sin(w * t), 0.0])
        thd_, thdd_, = None, None
        th_d, thd_d, thdd_d = ik_derivatives(x, xd, xdd)
        # computed torque (8)-(9), R and M_theta formed densely
        e, ed = th - th_d, thd - thd_d
        v = thdd_d - Kd * ed - Kp * e - Ki * self.integral
        R = np.vstack([np.eye(3), -np.linalg.solve(Py, Pt)])
        Ms = mass(self.y)
        Mth = R.T @ Ms @ R
        Rdot_thd = np.concatenate([np.zeros(3), -np.linalg.solve(Py, gamma(th, self.y, thd, yd))])
        Cth = R.T @ (Ms @ Rdot_thd + coriolis(self.y, thd, yd))
        u = (Mth @ v + Cth + Ds * thd) / Bs
        self.integral += self.h * e
        self.y = self.y + self.h * yd
        return u


def time_tick(n=2000):
    """Median seconds per tick over n ticks along the circle."""
    x0 = np.array([0.42, 0.40, 0.0])
    th0, be0 = ik(x0)
    tick = Tick(np.concatenate([be0, x0]))
    th, thd = th0.copy(), np.zeros(3)
    ts = []
    for k in range(n):
        t0 = time.perf_counter()
        tick(k * 1e-3, th, thd)
        ts.append(time.perf_counter() - t0)
    ts.sort()
    return ts[len(ts) // 2]
