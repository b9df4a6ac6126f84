"""rrr-robustness: the laws on plants that differ from the controller's model.

For a nominal robot file, writes plant files whose masses and inertias, drive constants and
link lengths are off by stated amounts, runs `rrr-sim --plant-robot` on each (PD and
computed-torque PID, encoder sensing; the controller keeps the nominal model) and prints a
Markdown table: tracking RMS, peak voltage, and the fault if any tripped. Exit 1 when a plant
within the stated tolerance (the rows marked "within") faulted: the supervision must not trip
on a robot that is as well known as docs/safety.md ("Model mismatch") says a robot is."""
import os
import sys
import tempfile

from . import campaign, campaign_spec, cli, robot

INERTIAS = ("link1.mass", "link1.inertia", "link2.mass", "link2.inertia", "platform.mass", "platform.inertia",
            "drive.rotor_inertia")
DRIVE = ("drive.torque_constant", "drive.back_emf_constant")


def cases():
    """(label, factors, length offsets [m] per leg for link1 and link2, within the tolerance?)."""
    out = [("the model itself", {}, None, True)]
    for f, within in ((0.9, True), (1.1, True), (0.7, False), (1.3, False)):
        out.append((f"masses and inertias x{f:g}", {k: f for k in INERTIAS}, None, within))
    for f in (0.9, 1.1):
        out.append((f"torque and back-emf constants x{f:g}", {k: f for k in DRIVE}, None, True))
    out.append(("resistance x1.1; the legs' masses and inertias x(1, 0.9, 1.1)", {"drive.resistance": 1.1,
                **{k: [1.0, 0.9, 1.1] for k in INERTIAS if not k.startswith("platform")}}, None, True))
    mm = 1e-3
    out.append(("link lengths +-1 mm per leg (+-+, -+-)", {}, ([mm, -mm, mm], [-mm, mm, -mm]), True))
    out.append(("link lengths +-1 mm per leg (-+-, +-+)", {}, ([-mm, mm, -mm], [mm, -mm, mm]), True))
    return out


def plant_file(nominal, factors, lengths, folder, k):
    r = robot.scaled(nominal, factors)
    if lengths:
        for i in range(3):
            r["link1"][i]["length"] += lengths[0][i]
            r["link2"][i]["length"] += lengths[1][i]
    r["name"] = f"{nominal['name']}-plant-{k}"
    path = os.path.join(folder, f"plant{k}.yaml")
    robot.save(r, path, header="# written by rrr-robustness\n")
    return path


def cell(s):
    if "error" in s:
        return f"refused: {s['error'][0]}", "", ""
    rms = f"{1e3 * s['rms_pos_err_m']:.3f}"
    fault = "none" if s["fault"] == "ok" else f"{s['fault']} at {s['fault_time_s']:.3f} s"
    return rms, f"{s['peak_u_v']:.1f}", fault


def _main(argv=None):
    ap = cli.Parser(prog="rrr-robustness", description=__doc__.splitlines()[0])
    ap.add_argument("--sim", default="build/rrr-sim", help="the rrr-sim program (default build/rrr-sim)")
    ap.add_argument("--robot", default="robots/paper.yaml", help="the controller's model (default robots/paper.yaml)")
    ap.add_argument("--duration", type=cli.number(0.5, 60, "a duration [s]"), default=4.0,
                    help="seconds per run (default 4)")
    ap.add_argument("-o", "--output", help="also write the table to this Markdown file")
    a = ap.parse_args(argv)
    cli.input_file(a.robot, "robot description")
    if a.output:
        cli.check_output(a.output)
    nominal = robot.load(a.robot)
    sim = campaign.resolve_sim(a.sim)
    rows, bad = [], []
    with tempfile.TemporaryDirectory(prefix="rrr-robust-") as folder:
        plants = [plant_file(nominal, factors, lengths, folder, k)
                  for k, (label, factors, lengths, within) in enumerate(cases())]
        # a campaign (rrr-campaign's engine): every plant under both laws, on the local pool
        spec = campaign_spec.Spec({"name": "robustness",
                                   "base": {"duration": a.duration, "sensors": "encoder",
                                            "robot": os.path.abspath(a.robot)},
                                   "grid": {"plant-robot": plants, "scenario": ["pd", "pid"]}},
                                  campaign.options_table(sim), src="rrr-robustness")
        runs, done = campaign.run_campaign(spec, os.path.join(folder, "campaign"), sim, quiet=True)
        res = {(r.options["plant-robot"], r.options["scenario"]): done[r.run_id] for r in runs}
        for k, (label, factors, lengths, within) in enumerate(cases()):
            line = [label, "within" if within else "beyond"]
            for law in ("pd", "pid"):
                d = res[(plants[k], law)]
                s = d["summary"] if d["status"] == "ok" else {"error": [d["error"] or "failed"]}
                line += cell(s)
                if within and ("error" in s or s["fault"] != "ok"):
                    bad.append(f"{label}, {law}: {cell(s)[-1] or cell(s)[0]}")
            rows.append(line)
    head = ("| plant against the model | tolerance | PD RMS [mm] | PD peak [V] | PD fault | PID RMS [mm] | "
            "PID peak [V] | PID fault |\n|---|---|---|---|---|---|---|---|\n")
    table = head + "".join("| " + " | ".join(r) + " |\n" for r in rows)
    note = (f"\n{a.duration:g} s per run, encoder sensing, the controller's model {a.robot}; RMS of |x - x_d| "
            "over the scenario's metrics window (PD from 0 s, PID from 1 s).\n")
    print(table + note, end="")
    if a.output:
        with cli.atomic_output(a.output) as f:
            f.write(table + note)
    for b in bad:
        print(f"rrr-robustness: a plant within the tolerance faulted: {b}", file=sys.stderr)
    return 1 if bad else 0


def main(argv=None):
    return cli.run("rrr-robustness", _main, argv)


if __name__ == "__main__":
    sys.exit(main())
