"""The same mechanism in MuJoCo: an MJCF model with the paper's masses, inertias,
rotor armature r^2 Jm, back-emf damping r^2 Km Ke / Ra and actuator gain r Km / Ra,
the three legs closed on the platform by `connect` equality constraints between each
leg's tip and the platform's joint (sites). Used by the benchmark: the same voltage
profile, speed and deviation from the C plant."""
import math
import time

import numpy as np

L, l1, l2 = 1.2, 0.581, 0.620
b = 0.2 / math.sqrt(3)
O = [(0.0, 0.0), (L, 0.0), (L / 2, L * math.sqrt(3) / 2)]
alpha = [7 * math.pi / 6, -math.pi / 6, math.pi / 2]
m1, J1, m2, J2, m3, J3 = 2.072, 0.13, 0.75, 0.03, 0.978, 0.007
r, Jm, Km, Ke, Ra = 10.0, 0.01, 3.0, 0.1, 3.0


def mjcf(step=1e-4):
    legs, eqs, acts = [], [], []
    for i in range(3):
        legs.append(f"""
    <body name="link1_{i}" pos="{O[i][0]} {O[i][1]} 0">
      <joint name="theta{i}" type="hinge" axis="0 0 1" armature="{r * r * Jm}" damping="{r * r * Km * Ke / Ra}"/>
      <inertial pos="{l1 / 2} 0 0" mass="{m1}" diaginertia="{J1} {J1} {J1}"/>
      <body name="link2_{i}" pos="{l1} 0 0">
        <joint name="beta{i}" type="hinge" axis="0 0 1"/>
        <inertial pos="{l2 / 2} 0 0" mass="{m2}" diaginertia="{J2} {J2} {J2}"/>
        <site name="tip{i}" pos="{l2} 0 0"/>
      </body>
    </body>""")
        eqs.append(f'    <connect site1="tip{i}" site2="joint{i}" solref="0.0005 1" solimp="0.9999 0.9999 0.001"/>')
        acts.append(f'    <motor joint="theta{i}" gear="{r * Km / Ra}" ctrlrange="-48 48"/>')
    sites = "\n".join(f'      <site name="joint{i}" pos="{b * math.cos(alpha[i])} {b * math.sin(alpha[i])} 0"/>'
                      for i in range(3))
    return f"""<mujoco model="3rrr">
  <option timestep="{step}" integrator="RK4" gravity="0 0 0"/>
  <worldbody>{''.join(legs)}
    <body name="platform">
      <joint name="x" type="slide" axis="1 0 0"/>
      <joint name="y" type="slide" axis="0 1 0"/>
      <joint name="phi" type="hinge" axis="0 0 1"/>
      <inertial pos="0 0 0" mass="{m3}" diaginertia="{J3} {J3} {J3}"/>
{sites}
    </body>
  </worldbody>
  <equality>
{chr(10).join(eqs)}
  </equality>
  <actuator>
{chr(10).join(acts)}
  </actuator>
</mujoco>"""


def ik(x):
    q = []
    for i in range(3):
        dx = x[0] + b * math.cos(x[2] + alpha[i]) - O[i][0]
        dy = x[1] + b * math.sin(x[2] + alpha[i]) - O[i][1]
        cb = (dx * dx + dy * dy - l1 * l1 - l2 * l2) / (2 * l1 * l2)
        be = -math.acos(cb)
        th = math.atan2(dy, dx) - math.atan2(l2 * math.sin(be), l1 + l2 * math.cos(be))
        q += [th, be]
    return q + list(x)


def run(profile, duration, x0=(0.36, 0.38, 0.2), step=1e-4, every=1.0):
    """profile: list of (t, u1, u2, u3) held until the next row. Returns (positions at
    t = 0, every, 2 every, ... as an array of (x, y), wall seconds)."""
    import mujoco
    model = mujoco.MjModel.from_xml_string(mjcf(step))
    data = mujoco.MjData(model)
    data.qpos[:] = ik(x0)
    mujoco.mj_forward(model, data)
    out, k, n = [], 0, int(round(duration / step))
    per = int(round(every / step))
    t0 = time.perf_counter()
    for s in range(n + 1):
        t = s * step
        while k + 1 < len(profile) and profile[k + 1][0] <= t + 1e-12:
            k += 1
        if s % per == 0:
            out.append((data.qpos[6], data.qpos[7]))
        if s == n:
            break
        data.ctrl[:] = profile[k][1:]
        mujoco.mj_step(model, data)
    return np.array(out), time.perf_counter() - t0
