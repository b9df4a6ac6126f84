"""make bench: what a tick costs, how fast the plant runs, and against what.
Measured side by side in one run; never asserted. Writes build/bench/results.json and
prints a table. Usage: bench.py BUILD_DIR"""
import glob
import json
import os
import platform
import re
import shutil
import subprocess
import sys
import tempfile
import time


B = sys.argv[1] if len(sys.argv) > 1 else "build"
ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
OUT = os.path.join(B, "bench")
os.makedirs(OUT, exist_ok=True)
res = {"machine": f"{platform.node()} {platform.machine()} {os.cpu_count()} cores, {platform.platform()}",
       "date": time.strftime("%Y-%m-%d %H:%M UTC", time.gmtime())}


def run(cmd, **kw):
    return subprocess.run(cmd, capture_output=True, text=True, check=True, **kw)


def step(name):
    print(f"-- {name}", file=sys.stderr, flush=True)


def callgrind_total(path):
    """The instructions a callgrind output file counted (its last totals: or summary: line)."""
    with open(path) as fh:
        return [int(l.split()[1]) for l in fh if l.startswith("totals:") or l.startswith("summary:")][-1]


# 1. host nanoseconds per tick, double, float and fixed
step("host ns per tick (rrr-bench, 200,000 ticks per law)")
for real, d in (("double", B), ("float", os.path.join(B, "float")), ("fixed", os.path.join(B, "fixed"))):
    j = json.loads(run([os.path.join(d, "rrr-bench"), "--ticks", "200000", "--json"]).stdout)
    res[f"host_{real}_pd_ns"] = j["pd_ns"]
    res[f"host_{real}_pid_ns"] = j["pid_ns"]

# 2. host instructions per tick under callgrind (repeatable)
if shutil.which("valgrind"):
    step("host instructions per tick (callgrind)")
    for law in ("pd", "pid"):
        with tempfile.TemporaryDirectory() as tmp:
            f = os.path.join(tmp, "cg.out")
            n = 20000
            p = run(["valgrind", "--tool=callgrind", f"--callgrind-out-file={f}", "--toggle-collect=rrr_runtime_tick",
                     os.path.join(B, "rrr-bench"), "--ticks", str(n), "--law", law, "--json"])
            rec = json.loads(p.stdout)[f"{law}_recorded"]  # the recording run's ticks are collected too
            res[f"host_callgrind_{law}_instr"] = callgrind_total(f) / (n + rec)

# 3. Cortex-M4F (float) and Cortex-M3 (fixed point) instructions per tick under QEMU -icount shift=0
def qemu_instructions(machine, elf, key, timeout):
    """Run an emulated image; its "I" lines give the instructions per tick (min, median, max)
    of the whole tick and of estimator + trajectory + law."""
    p = subprocess.run(["qemu-system-arm", "-M", machine, "-nographic", "-semihosting-config",
                        "enable=on,target=native", "-icount", "shift=0", "-kernel", elf],
                       capture_output=True, text=True, timeout=timeout)
    for line in p.stderr.splitlines():
        w = line.split()
        if w and w[0] == "I":
            res[f"{key}_{w[1]}_instr"] = [int(v) for v in w[2:5]]
            res[f"{key}_{w[1]}_stages_instr"] = [int(v) for v in w[6:9]]
        if w and w[0] == "C":  # homing's path check, a call a tick (sim_hal/mcu/main.c)
            res[f"{key}_home_check_instr"] = [int(v) for v in w[2:5]]
            res[f"{key}_home_check_ticks"] = int(w[6])
            res[f"{key}_home_check_worst"] = {"sweep": int(w[8]), "follow": int(w[10])}


elf = os.path.join(B, "cross", "rrr-qemu.elf")
if os.path.exists(elf) and shutil.which("qemu-system-arm"):
    step("Cortex-M4F instructions per tick (QEMU netduinoplus2, -icount shift=0)")
    qemu_instructions("netduinoplus2", elf, "m4f", 600)
    m3 = os.path.join(B, "cross-m3", "rrr-qemu-m3.elf")
    if os.path.exists(m3):
        step("Cortex-M3 fixed-point instructions per tick (QEMU mps2-an385, -icount shift=0)")
        qemu_instructions("mps2-an385", m3, "m3_fixed", 900)
    size = run(["arm-none-eabi-size", os.path.join(B, "cross", "rrr-board.elf")]).stdout.splitlines()[1].split()
    text, data, bss = int(size[0]), int(size[1]), int(size[2])
    res["board_flash_bytes"], res["board_ram_bytes"] = text + data, data + bss
    # the board image's worst-case stack from GCC's call graph (make cross writes the .ci files)
    ci = sorted(glob.glob(os.path.join(B, "cross", "obj", "firmware", "**", "*.ci"), recursive=True))
    # the board's image: the core, the platform and the F405's description (not the bench-link
    # image's main.c in boards/netduinoplus2, nor another board's)
    ci = [c for c in ci if "/boards/" not in c or "/boards/stm32f405/" in c]
    if ci:
        p = subprocess.run([sys.executable, os.path.join(ROOT, "tools", "stack_usage.py"), "--json",
                            "--isr", "SysTick_Handler", "--isr", "USART2_IRQHandler",
                            "--indirect", "firmware/platform/stm32f4/board_hal.c:op_",
                            "--indirect", "firmware/control/laws.c:pid?_"] + ci, capture_output=True, text=True)
        if p.returncode == 0:
            st = json.loads(p.stdout)
            res["board_stack_bytes"], res["board_stack_path"] = st["worst_case_bytes"], st["main_path"]

# 4. the same tick in NumPy
step("the NumPy tick")
import numpy_tick  # noqa: E402  (beside this script)
res["numpy_pid_us"] = numpy_tick.time_tick(2000) * 1e6
res["c_over_numpy"] = res["numpy_pid_us"] * 1e3 / res["host_double_pid_ns"][0]

# 5. the floor: operations one tick truly needs (hand count of the structured algorithm)
res["floor"] = {
    "pd": {"flops": 350, "sincos": 7, "sqrt": 3, "atan2": 0},
    "pid_circle": {"flops": 900, "sincos": 9, "sqrt": 6, "atan2": 6},
    "note": "estimator: 7 distinct angles (theta_i, psi_i, phi); one 3x3 factorisation shared by every solve; "
            "flops counted by hand from firmware/robot/kinematics.c, dynamics.c, estimator.c",
}
for law, key in (("pd", "pd"), ("pid", "pid_circle")):
    fl = res["floor"][key]
    # a floor in M4F instructions: 1 per flop, 40 per sincos pair, 15 per sqrt, 40 per atan2
    fl["m4f_instr"] = fl["flops"] + 40 * fl["sincos"] + 15 * fl["sqrt"] + 40 * fl["atan2"]
    if f"m4f_{law}_instr" in res:
        fl["m4f_over_floor"] = res[f"m4f_{law}_instr"][1] / fl["m4f_instr"]

# 6. the plant: speed and accuracy against a tight run, beside MuJoCo on the same profile
step("the plant (open loop, 10 s) and MuJoCo")
PROFILE = [(0.1 * k, 3 * (k % 7 - 3) / 3, -2 * ((k * 3) % 5 - 2) / 2, 1.5 * ((k * 5) % 3 - 1)) for k in range(100)]
with tempfile.TemporaryDirectory() as tmp:
    v = os.path.join(tmp, "v.csv")
    with open(v, "w") as f:
        f.write("t,u1,u2,u3\n" + "".join(f"{t},{a},{b_},{c}\n" for t, a, b_, c in PROFILE))

    def plant(step_s, tag):
        out = os.path.join(tmp, f"{tag}.csv")
        p = run([os.path.join(B, "rrr-sim"), "--scenario", "openloop", "--voltages", v, "--duration", "10",
                 "--plant-step", str(step_s), "--csv", out, "--csv-every", "1"])
        speed = float(re.search(r"speed\s+([0-9.]+)", p.stdout).group(1))
        rows = [l.split(",") for l in open(out).read().splitlines()[1:]]
        return speed, [(float(r[7]), float(r[8])) for r in rows]

    def dev(a, b_):
        return max(max(abs(p[0] - q[0]), abs(p[1] - q[1])) for p, q in zip(a, b_))

    # the plant's instructions per 1 ms RK4 step under callgrind (repeatable, unlike its speed)
    if shutil.which("valgrind"):
        cg = os.path.join(tmp, "cg.out")
        run(["valgrind", "--tool=callgrind", f"--callgrind-out-file={cg}", "--toggle-collect=plant_step",
             os.path.join(B, "rrr-sim"), "--scenario", "openloop", "--voltages", v, "--duration", "2",
             "--plant-step", "1e-3"])
        res["plant_1ms_callgrind_instr_per_step"] = callgrind_total(cg) / 2000

    tight = plant(1e-5, "tight")[1]
    res["plant_moved_m"] = dev(tight, [tight[0]] * len(tight))
    for s_, tag in ((1e-4, "default"), (1e-3, "1ms")):
        speed, xy = plant(s_, tag)
        res[f"plant_{tag}_sim_s_per_wall_s"] = speed
        res[f"plant_{tag}_err_m"] = dev(xy, tight)
    try:
        import mujoco_compare
        for s_, tag in ((1e-4, "1e-4"), (1e-3, "1e-3")):
            pos, wall = mujoco_compare.run(PROFILE, 10.0, step=s_, every=1.0)
            res[f"mujoco_{tag}_sim_s_per_wall_s"] = 10.0 / wall
            res[f"mujoco_{tag}_dev_m"] = dev([tuple(p) for p in pos], tight)
        res["speed_ratio_vs_mujoco"] = res["plant_1ms_sim_s_per_wall_s"] / res["mujoco_1e-4_sim_s_per_wall_s"]
    except ImportError as e:
        res["mujoco"] = f"not available: {e}"

# 6b. a whole closed-loop run as a user starts it: rrr-sim --scenario pd, its default plant step
p = run([os.path.join(B, "rrr-sim"), "--scenario", "pd", "--duration", "10"])
res["rrr_sim_pd_sim_s_per_wall_s"] = float(re.search(r"speed\s+([0-9.]+)", p.stdout).group(1))

# 6c. the paced loop's wake-up latency after each tick deadline, with and without the real-time
# options (SCHED_FIFO 80 on CPU 1, memory locked; root or CAP_SYS_NICE)
step("paced loop: wake-up latency")
WAKE = re.compile(r"wake-up latency\s+mean ([0-9.]+) us, p99 ([0-9.]+) us, max ([0-9.]+) us")
for tag, extra in (("default", []), ("rt", ["--rt-priority", "80", "--cpu", str(min(1, (os.cpu_count() or 1) - 1))])):
    p = subprocess.run([os.path.join(B, "rrr-sim"), "--scenario", "pd", "--duration", "5", "--realtime"] + extra,
                       capture_output=True, text=True)
    m = WAKE.search(p.stdout)
    if p.returncode == 0 and m:
        res[f"wake_{tag}_us"] = [float(v) for v in m.groups()]
    else:
        res[f"wake_{tag}_us"] = f"not measured: {p.stderr.strip()[:200]}"

# 7. telemetry: publish cost on memq:// and the peak RSS of rrr-sim
step("telemetry publish cost, memory")
p = run(["/usr/bin/time", "-f", "RSS %M", os.path.join(B, "rrr-sim"), "--scenario", "pid", "--lcm", "memq://"])
m = re.search(r"publish cost\s+([0-9.]+) us per message \(max ([0-9.]+) us\)", p.stdout)
res["publish_us_mean"], res["publish_us_max"] = float(m.group(1)), float(m.group(2))
res["rrr_sim_peak_rss_kib"] = int(re.search(r"RSS (\d+)", p.stderr).group(1))

# 8. the highest telemetry rate with no drops end to end (udpm inside a private netns)
if os.geteuid() == 0 and shutil.which("unshare") and shutil.which("lcm-logger"):
    step("telemetry rates over udpm in a private network namespace")
    rates = {}
    for hz in (1000, 5000, 10000, 20000):
        with tempfile.TemporaryDirectory() as tmp:
            log = os.path.join(tmp, "r.lcm")
            stepp = "5e-5" if hz > 10000 else "1e-4"
            url = "udpm://239.255.76.67:7667?ttl=0"
            script = (f"set -e; ip link set lo up; ip route add 224.0.0.0/4 dev lo; "
                      f"lcm-logger -f --lcm-url='{url}' {log} >/dev/null 2>&1 & L=$!; sleep 0.7; "
                      f"{os.path.join(B, 'rrr-sim')} --scenario pd --duration 1 --tick-hz {hz} --plant-step {stepp} "
                      f"--realtime --lcm '{url}' >/dev/null; sleep 0.7; kill -INT $L; wait $L || true")
            subprocess.run(["unshare", "-n", "sh", "-c", script], check=True, capture_output=True)
            from rrr_tools import logio
            got = len(logio.read_lcm(log)["t"])
            rates[str(hz)] = [got, hz + 1]
    res["udpm_logged_of_sent"] = rates
    ok = [int(h) for h, (g, s) in rates.items() if g == s]
    res["udpm_highest_rate_no_drops_hz"] = max(ok) if ok else 0

with open(os.path.join(OUT, "results.json"), "w") as f:
    json.dump(res, f, indent=2)


def fmt3(v):
    return " / ".join(f"{x:,.0f}" for x in v)


rows = [
    ("host double, ns per tick (median / p99 / max)", fmt3(res["host_double_pd_ns"]), fmt3(res["host_double_pid_ns"])),
    ("host float, ns per tick (median / p99 / max)", fmt3(res["host_float_pd_ns"]), fmt3(res["host_float_pid_ns"])),
    ("host fixed Q12.19, ns per tick (median / p99 / max)", fmt3(res["host_fixed_pd_ns"]),
     fmt3(res["host_fixed_pid_ns"])),
]
if "host_callgrind_pd_instr" in res:
    rows.append(("host instructions per tick (callgrind)", f"{res['host_callgrind_pd_instr']:,.0f}",
                 f"{res['host_callgrind_pid_instr']:,.0f}"))
if "m4f_pd_instr" in res:
    rows.append(("Cortex-M4F instructions per tick (min / median / max)", fmt3(res["m4f_pd_instr"]),
                 fmt3(res["m4f_pid_instr"])))
    rows.append(("  of which estimator + trajectory + law", fmt3(res["m4f_pd_stages_instr"]),
                 fmt3(res["m4f_pid_stages_instr"])))
    rows.append(("  over the floor (median / floor estimate)",
                 f"{res['floor']['pd'].get('m4f_over_floor', 0):.1f}x of {res['floor']['pd']['m4f_instr']}",
                 f"{res['floor']['pid_circle'].get('m4f_over_floor', 0):.1f}x of {res['floor']['pid_circle']['m4f_instr']}"))
if "m3_fixed_pd_instr" in res:
    rows.append(("Cortex-M3 fixed point, instructions per tick", fmt3(res["m3_fixed_pd_instr"]),
                 fmt3(res["m3_fixed_pid_instr"])))
    rows.append(("  of which estimator + trajectory + law", fmt3(res["m3_fixed_pd_stages_instr"]),
                 fmt3(res["m3_fixed_pid_stages_instr"])))
    if "m4f_pd_instr" in res:
        rows.append(("  M3 fixed over M4F float (medians)",
                     f"{res['m3_fixed_pd_instr'][1] / res['m4f_pd_instr'][1]:.1f}x",
                     f"{res['m3_fixed_pid_instr'][1] / res['m4f_pid_instr'][1]:.1f}x"))
for key, name in (("m4f", "Cortex-M4F"), ("m3_fixed", "Cortex-M3 fixed point")):
    if f"{key}_home_check_instr" in res:
        wc = res[f"{key}_home_check_worst"]
        rows.append((f"{name}, homing's path check per tick", "",
                     f"{fmt3(res[f'{key}_home_check_instr'])} over {res[f'{key}_home_check_ticks']} ticks "
                     f"(worst sweep {wc['sweep']:,}, follow {wc['follow']:,})"))
rows.append(("NumPy tick (PID + estimator + circle), us", "", f"{res['numpy_pid_us']:.1f} (C is {res['c_over_numpy']:.0f}x faster)"))
w = max(len(r[0]) for r in rows)
print(f"\nrrr-runtime benchmark - {res['machine']} - {res['date']}\n")
print(f"{'':{w}}  {'PD + estimator':>24}  {'computed-torque PID + estimator + circle':>40}")
for r in rows:
    print(f"{r[0]:{w}}  {r[1]:>24}  {r[2]:>40}")
print()
print(f"plant, 1e-4 s RK4:              {res['plant_default_sim_s_per_wall_s']:.1f} simulated s per wall s, "
      f"|x - x_tight| {res['plant_default_err_m']:.2g} m after 10 s")
print(f"plant, 1e-3 s RK4 (the default): {res['plant_1ms_sim_s_per_wall_s']:.1f} simulated s per wall s, "
      f"|x - x_tight| {res['plant_1ms_err_m']:.2g} m after 10 s (tight: 1e-5 s)")
for tag, what in (("default", "default scheduler"), ("rt", "--rt-priority 80 --cpu 1")):
    w = res.get(f"wake_{tag}_us")
    print(f"paced loop wake-up, {what}: " + (f"mean {w[0]:.1f} us, p99 {w[1]:.0f} us, max {w[2]:.0f} us"
                                             if isinstance(w, list) else str(w)))
print(f"telemetry: lcm_publish {res['publish_us_mean']:.2f} us per message (max {res['publish_us_max']:.1f} us) on memq://")
if "udpm_logged_of_sent" in res:
    print("telemetry over udpm, logged of sent: " + ", ".join(f"{h} Hz {g}/{s}" for h, (g, s) in
          res["udpm_logged_of_sent"].items()) + f"; highest with no drops {res['udpm_highest_rate_no_drops_hz']} Hz")
if "board_flash_bytes" in res:
    print(f"memory: board image flash {res['board_flash_bytes']:,} B, RAM {res['board_ram_bytes']:,} B; "
          f"rrr-sim peak RSS {res['rrr_sim_peak_rss_kib']:,} KiB")
print(f"(the open-loop profile moves the platform {res['plant_moved_m']:.3f} m)")
if "plant_1ms_callgrind_instr_per_step" in res:
    print(f"plant, instructions per 1 ms RK4 step (callgrind): {res['plant_1ms_callgrind_instr_per_step']:,.0f}")
if "mujoco_1e-4_sim_s_per_wall_s" in res:
    for tag in ("1e-4", "1e-3"):
        print(f"MuJoCo RK4 {tag} s:          {res[f'mujoco_{tag}_sim_s_per_wall_s']:.1f} simulated s per wall s, "
              f"|x_mujoco - x_tight| {res[f'mujoco_{tag}_dev_m']:.2g} m")
    print(f"plant at 1 ms RK4 over MuJoCo at 1e-4 s RK4: {res['speed_ratio_vs_mujoco']:.0f}x the speed")
else:
    print(f"MuJoCo: {res.get('mujoco')}")

# The performance issue's table: where it stood when filed, at the start of the session that
# worked on it (with the supervision grown since: the drive residual, the working-mode check),
# now, and the target.
BASE = {  # (when the issue was filed, at the start of the session that last worked on it)
    "m4f_pid": ("3,852", "6,463"), "m4f_pid_stages": ("3,077", "3,447"), "m4f_pd": ("2,088", "5,547"),
    "m3_pid": ("24,680", "33,240"), "m3_pd": ("9,120", "28,400"), "host_pid": ("6,299", "8,835"),
    "plant": ("76x-130x", "14x / 150x"), "sim_pd": ("25-45", "208-250"), "board": ("27,196 / 14,372", "32,428 / 15,120"),
}
trows = []


def trow(label, key, now, target, ok):
    trows.append((label, BASE[key][0], BASE[key][1], now, target, "met" if ok else "not met"))


if "m4f_pid_instr" in res:
    trow("M4F, PID + estimator + circle, whole tick", "m4f_pid", f"{res['m4f_pid_instr'][1]:,}", "<= 2,000",
         res["m4f_pid_instr"][1] <= 2000)
    trow("  of which estimator + trajectory + law", "m4f_pid_stages", f"{res['m4f_pid_stages_instr'][1]:,}",
         "<= 1,400", res["m4f_pid_stages_instr"][1] <= 1400)
    trow("M4F, PD + estimator, whole tick", "m4f_pd", f"{res['m4f_pd_instr'][1]:,}", "<= 1,500",
         res["m4f_pd_instr"][1] <= 1500)
if "m3_fixed_pid_instr" in res:
    trow("M3 fixed point, PID + circle, whole tick", "m3_pid", f"{res['m3_fixed_pid_instr'][1]:,}", "<= 8,000",
         res["m3_fixed_pid_instr"][1] <= 8000)
    trow("M3 fixed point, PD, whole tick", "m3_pd", f"{res['m3_fixed_pd_instr'][1]:,}", "<= 4,000",
         res["m3_fixed_pd_instr"][1] <= 4000)
if "host_callgrind_pid_instr" in res:
    trow("host, PID tick, callgrind instructions", "host_pid", f"{res['host_callgrind_pid_instr']:,.0f}", "<= 3,000",
         res["host_callgrind_pid_instr"] <= 3000)
if "mujoco_1e-3_sim_s_per_wall_s" in res:
    r3 = res["plant_1ms_sim_s_per_wall_s"] / res["mujoco_1e-3_sim_s_per_wall_s"]
    r4 = res["plant_1ms_sim_s_per_wall_s"] / res["mujoco_1e-4_sim_s_per_wall_s"]
    res["plant_over_mujoco_1e-3"], res["plant_over_mujoco_1e-4"] = r3, r4
    trow("plant RK4 1 ms over MuJoCo RK4 1e-3 / 1e-4", "plant", f"{r3:.0f}x / {r4:.0f}x", ">= 25x / >= 250x",
         r3 >= 25 and r4 >= 250)
trow("rrr-sim --scenario pd, simulated s per wall s", "sim_pd", f"{res['rrr_sim_pd_sim_s_per_wall_s']:.0f}", ">= 150",
     res["rrr_sim_pd_sim_s_per_wall_s"] >= 150)
if "board_flash_bytes" in res:
    st = res.get("board_stack_bytes")
    trow("board image: flash / RAM [B]; worst-case stack", "board",
         f"{res['board_flash_bytes']:,} / {res['board_ram_bytes']:,}; {st:,} B" if st else
         f"{res['board_flash_bytes']:,} / {res['board_ram_bytes']:,}", "<= 786,432 / <= 16,384; stated",
         res["board_flash_bytes"] <= 786432 and res["board_ram_bytes"] <= 16384 and st is not None)
hdr = ("", "issue filed", "session start", "now", "target", "")
cw = [max(len(str(r[i])) for r in trows + [hdr]) for i in range(6)]
print("\nthe performance targets (medians):")
for r in [hdr] + trows:
    print("  " + r[0].ljust(cw[0]) + "".join("  " + str(r[i]).rjust(cw[i]) for i in range(1, 6)))
if "m4f_pid_instr" in res:
    print(f"  the M4F tick over the floor: PD {res['floor']['pd']['m4f_over_floor']:.1f}x, "
          f"PID {res['floor']['pid_circle']['m4f_over_floor']:.1f}x (the floor counts no supervision)")
res["targets"] = [dict(zip(("what", "issue_filed", "session_start", "now", "target", "status"), r)) for r in trows]
with open(os.path.join(OUT, "results.json"), "w") as f:
    json.dump(res, f, indent=2)
print(f"\nresults: {os.path.join(OUT, 'results.json')}")
