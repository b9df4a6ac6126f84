"""A fault drawn in a motion's first milliseconds, and its run judged against the fault-free one
(tests/test_live.c's bar, on the rows of the board simulation's and the serial bench's CSV):
shared by test_board_sim.py and test_hil.py."""
BAR = 5e-3  # [m]


def draw_inject(rnd, t_go):
    """The onset (0.5 to 100 ms after t_go, as written) and the --inject specs: a frozen counter,
    a jump, an open motor, or two or three motors at once (a lost bridge supply)."""
    onset = round(t_go + 10 ** rnd.uniform(-3.3, -1), 4)
    kind, joint = rnd.randrange(4), rnd.randrange(1, 4)
    if kind == 3:  # the joint that keeps its motor (4: none does)
        keep = rnd.randrange(1, 5)
        return onset, [f"motor-open:{j}@{onset:.4f}" for j in (1, 2, 3) if j != keep]
    spec = ["encoder-stuck", f"encoder-glitch={rnd.choice([-1, 1]) * rnd.randrange(2, 3000)}", "motor-open"][kind]
    return onset, [f"{spec}:{joint}@{onset:.4f}"]


def _xy(row):
    return float(row["x"]), float(row["y"])


def judge(got, ref, onset, refused_at, t_ok, what):
    """The faulted run's rows against the fault-free run's: where a command was refused (at
    refused_at, the fault having come first), the robot held within the bar from then on, and
    None is returned; else the fault caught at or after the onset (the first fault after t_ok)
    and the platform within the bar of the fault-free path until then, that distance returned."""
    if refused_at is not None:
        at = [_xy(g) for g in got if float(g["t"]) >= refused_at - 1e-9]
        far = max(((x - at[0][0]) ** 2 + (y - at[0][1]) ** 2) ** 0.5 for x, y in at)
        assert far < BAR, f"{what}: a command refused at {refused_at} s, yet the robot went {far * 1e3:.2f} mm"
        return None
    tripped = [float(r["t"]) for r in got if float(r["t"]) > t_ok and r["fault"] != "0"]
    assert tripped, f"{what}: never caught"
    assert tripped[0] >= onset - 1e-9, f"{what}: a fault at {tripped[0]} s, before the onset"
    dev = max(((_xy(g)[0] - _xy(r)[0]) ** 2 + (_xy(g)[1] - _xy(r)[1]) ** 2) ** 0.5
              for g, r in zip(got, ref) if onset - 1e-9 <= float(g["t"]) <= tripped[0] + 1e-9)
    assert dev < BAR, f"{what}: {dev * 1e3:.2f} mm before it was caught at {tripped[0]} s"
    return dev
