#!/bin/sh
# Command-line behaviour of build/rrr-kin (and build/rrr-sim once it exists).
# Prints "N passed, N failed" at the end; exits non-zero on any failure.
B=${BUILD:-build}
pass=0; fail=0
ok() { pass=$((pass + 1)); }
bad() { fail=$((fail + 1)); echo "FAIL: $*"; }
expect_rc() { # expected_rc description command...
    want=$1; what=$2; shift 2
    out=$("$@" 2>/tmp/rrr-cli-err.$$); rc=$?
    if [ "$rc" = "$want" ]; then ok; else bad "$what: exit $rc, wanted $want ($(cat /tmp/rrr-cli-err.$$))"; fi
}

# ik prints six numbers and fk inverts it
out=$($B/rrr-kin ik 0.36 0.38 0.2); rc=$?
[ $rc = 0 ] && [ $(echo "$out" | wc -w) = 6 ] && ok || bad "ik x0: '$out' rc=$rc"
set -- $out
fk=$($B/rrr-kin fk $1 $2 $3); rc=$?
# double: exact to ~1e-10 m; float (REAL=float): to the type's resolution
tol=1e-20; [ "${REAL:-double}" = float ] && tol=1e-8
echo "$fk" | awk -v tol=$tol '{ e = 0; if ((($4-0.36)^2 + ($5-0.38)^2 + ($6-0.2)^2) > tol) e = 1; exit e }' && [ $rc = 0 ] && ok || bad "fk(ik(x0)) = '$fk'"
fk2=$($B/rrr-kin fk $1 $2 $3 0.35 0.4 0.1)
echo "$fk2" | awk -v tol=$tol '{ e = 0; if ((($4-0.36)^2 + ($5-0.38)^2 + ($6-0.2)^2) > tol) e = 1; exit e }' && ok || bad "fk with a guess: '$fk2'"

expect_rc 2 "unreachable ik" $B/rrr-kin ik 2 2 0
expect_rc 2 "non-number" $B/rrr-kin ik 0.3 abc 0
expect_rc 2 "nan" $B/rrr-kin ik nan 0.4 0
expect_rc 2 "too few args" $B/rrr-kin ik 0.3 0.4
expect_rc 2 "no command" $B/rrr-kin
expect_rc 2 "unknown command" $B/rrr-kin frob 1 2 3
expect_rc 2 "fk trailing junk" $B/rrr-kin fk 1 2 3x
expect_rc 2 "fk impossible joints" $B/rrr-kin fk -1.5 0.5 2.5
$B/rrr-kin ik 2 2 0 2>&1 | grep -q unreachable && ok || bad "unreachable message"

# ---- rrr-sim ----
T=$(mktemp -d)
printf 't,u1,u2,u3\n0,1,-1,0.5\n0.2,0,0,0\n' > $T/v.csv
expect_rc 0 "openloop" $B/rrr-sim --scenario openloop --voltages $T/v.csv --duration 0.5 --csv $T/o.csv
head -1 $T/o.csv | grep -q '^t,theta1,theta2,theta3,beta1,beta2,beta3,x,y,phi,u1,u2,u3' && ok || bad "openloop header: $(head -1 $T/o.csv)"
rows=$(($(wc -l < $T/o.csv) - 1)); [ $rows = 51 ] && ok || bad "openloop rows: $rows, wanted 51 (0..0.5 s every 0.01 s)"
awk -F, 'NR==2 { exit !($1 == 0 && $11 == 1 && $12 == -1) }' $T/o.csv && ok || bad "first row: $(sed -n 2p $T/o.csv)"
awk -F, 'NR==22 { exit !($1 + 0 == 0.2 && $11 == 0) }' $T/o.csv && ok || bad "row at 0.2 s holds the next voltages: $(sed -n 22p $T/o.csv)"
awk -F, 'NR==2 { exit !(($8 - 0.36)^2 < 1e-20 && ($10 - 0.2)^2 < 1e-20) }' $T/o.csv && ok || bad "starts at x0"
# the voltages are applied for the whole run (the sink's watchdog must not cut an open-loop run)
awk -F, 'NR==21 { exit !($11 == 1 && $12 == -1) }' $T/o.csv && ok || bad "voltages still applied at 0.19 s: $(sed -n 21p $T/o.csv)"
awk -F, 'NR==2 { x0 = $8 } NR==21 { exit !(($8 - x0)^2 > 1e-8) }' $T/o.csv && ok || bad "the platform moved under the applied voltages"
expect_rc 0 "openloop --x0" $B/rrr-sim --scenario openloop --voltages $T/v.csv --duration 0.1 --x0 0.3,0.4,0 --csv $T/o2.csv
awk -F, 'NR==2 { exit !(($8 - 0.3)^2 < 1e-20) }' $T/o2.csv && ok || bad "--x0 honoured"
printf 't,u1,u2,u3\n0,1,1,1\n0.1,2,x,2\n' > $T/bad1.csv
printf 'time,a,b,c\n0,1,1,1\n' > $T/bad2.csv
printf 't,u1,u2,u3\n0,1,1,1\n0.2,1,1,1\n0.1,1,1,1\n' > $T/bad3.csv
printf 't,u1,u2,u3\n0,nan,1,1\n' > $T/bad4.csv
for f in bad1 bad2 bad3 bad4; do
  rm -f $T/out.csv
  expect_rc 2 "malformed $f" $B/rrr-sim --scenario openloop --voltages $T/$f.csv --csv $T/out.csv
  [ ! -e $T/out.csv ] && ok || bad "$f: output written despite the error"
done
$B/rrr-sim --scenario openloop --voltages $T/bad1.csv 2>&1 | grep -q "bad1.csv:3" && ok || bad "message names file and line"
$B/rrr-sim --scenario openloop --voltages $T/bad3.csv 2>&1 | grep -q "bad3.csv:4.*increase" && ok || bad "t not increasing named"
expect_rc 2 "missing voltage file" $B/rrr-sim --scenario openloop --voltages $T/none.csv
expect_rc 2 "openloop without voltages" $B/rrr-sim --scenario openloop
expect_rc 2 "unknown scenario" $B/rrr-sim --scenario fly
expect_rc 2 "no scenario" $B/rrr-sim
expect_rc 2 "unknown option" $B/rrr-sim --scenario pd --frobnicate 1
expect_rc 2 "bad duration" $B/rrr-sim --scenario pd --duration -1
expect_rc 2 "bad x0" $B/rrr-sim --scenario pd --x0 0.3,0.4
expect_rc 2 "unreachable x0" $B/rrr-sim --scenario pd --x0 3,3,0
expect_rc 2 "unreachable target" $B/rrr-sim --scenario pd --xd 2,2,0
expect_rc 2 "bad gains" $B/rrr-sim --scenario pd --kp -5
expect_rc 2 "gains violating (17)" $B/rrr-sim --scenario pid --ki 1e7
expect_rc 2 "gains beyond the sampled loop" $B/rrr-sim --scenario pd --kp 1e12
expect_rc 2 "PID Kd beyond 1/h at 500 Hz" $B/rrr-sim --scenario pid --tick-hz 500 --kd 600
$B/rrr-sim --scenario pid --tick-hz 500 --kd 600 2>&1 | grep -q "too high for the tick rate" && ok || bad "sampled-loop message"
expect_rc 2 "circle faster than the drive" $B/rrr-sim --scenario pid --circle 0.30,0.40,0.12,1e6
expect_rc 2 "circle needing too much voltage" $B/rrr-sim --scenario pid --circle 0.36,0.38,0.05,100
$B/rrr-sim --scenario pid --circle 0.36,0.38,0.05,100 2>&1 | grep -q "more than the drive gives.*first at t = " && ok ||
    bad "drive message names the first failing point"
expect_rc 2 "a step to another solution of the joints" $B/rrr-sim --scenario pd --xd 0.36,0.38,3.0
expect_rc 2 "a step beyond the tracking limit, refused" $B/rrr-sim --scenario pd --xd 0.70,0.60,0
expect_rc 2 "PD gains damped below the bound" $B/rrr-sim --scenario pd --kp 4256 --kd 17.9 --dry-run
$B/rrr-sim --scenario pd --kp 4256 --kd 17.9 --dry-run 2>&1 | grep -q "damped 0.214, below 0.70" && ok || bad "damping message"
$B/rrr-sim --scenario pd --xd 0.70,0.60,0 --dry-run 2>&1 | grep -q "beyond the tracking limit (1 rad)" && ok || bad "tracking-limit message"
$B/rrr-sim --scenario pd --xd 0.36,0.38,3.0 2>&1 | grep -q "another solution of the joint angles" && ok || bad "branch message"
expect_rc 2 "tick rate too low" $B/rrr-sim --scenario pd --tick-hz 100
expect_rc 2 "tick rate too high" $B/rrr-sim --scenario pd --tick-hz 50000
expect_rc 2 "bad estimator" $B/rrr-sim --scenario pd --estimator magic
expect_rc 2 "bad K" $B/rrr-sim --scenario pd --K 0
expect_rc 2 "bad fault kind" $B/rrr-sim --scenario pd --inject frob:1@0
expect_rc 2 "bad fault joint" $B/rrr-sim --scenario pd --inject motor-open:5@0
$B/rrr-sim --scenario pd --inject motor-open:5@0 2>&1 | grep -q "joint must be 1, 2 or 3" && ok || bad "bad joint message"
# --help names each fault value's unit (encoder-noise's SIGMA: its standard deviation in counts)
h=$($B/rrr-sim --help | tr -s ' \n' ' ')
echo "$h" | grep -q "encoder-glitch=N (the counter jumps N counts, once)" &&
    echo "$h" | grep -q "encoder-noise=SIGMA (gaussian noise on every reading, its standard deviation SIGMA encoder counts" &&
    echo "$h" | grep -q "overrun=MS (one tick MS milliseconds late)" && ok || bad "rrr-sim --help: the faults' units"
# closed loop CSV: the extra columns, and the summary
expect_rc 0 "pd" $B/rrr-sim --scenario pd --duration 0.5 --csv $T/pd.csv
head -1 $T/pd.csv | grep -q ',beta1_hat,beta2_hat,beta3_hat,x_hat,y_hat,phi_hat,theta1_d,theta2_d,theta3_d,x_d,y_d,phi_d,mode,fault' && ok || bad "pd header"
$B/rrr-sim --scenario pid --duration 1 | grep -q "^settling time" && ok || bad "summary printed"
$B/rrr-sim --scenario pd --duration 1 --inject encoder-glitch=5000:1@0.5 | grep -q "^fault.*implausible encoder" && ok || bad "injected fault reported"
$B/rrr-sim --scenario pd --duration 0.5 --move 0.4 --sensors ideal | grep -q "^fault               none" && ok || bad "minimum-jerk move"
# the summary as JSON: the figures; with a fault, the extra deviation from the fault-free twin
# --dry-run: the set-up's refusals without the run (exit 2 as the run would), nothing written
out=$($B/rrr-sim --scenario pd --dry-run --csv $T/dry.csv); rc=$?
[ $rc = 0 ] && [ -z "$out" ] && [ ! -e $T/dry.csv ] && ok || bad "--dry-run of a good run: rc $rc, '$out'"
expect_rc 2 "--dry-run: gains the sampled loop refuses" $B/rrr-sim --scenario pd --kp 1e8 --dry-run
grep -q 'runtime configuration refused' /tmp/rrr-cli-err.$$ && ok || bad "--dry-run's reason: $(cat /tmp/rrr-cli-err.$$)"
expect_rc 2 "--dry-run: unreachable start" $B/rrr-sim --scenario pd --x0 9,9,0 --dry-run
# --list-options: the option table, a line per option (rrr-campaign reads it)
lo=$($B/rrr-sim --list-options); rc=$?
[ $rc = 0 ] && echo "$lo" | grep -qx -- '--inject	value	repeatable' && echo "$lo" | grep -qx -- '--realtime	flag	once' &&
    [ $(echo "$lo" | grep -c -- '^--') = $(echo "$lo" | wc -l) ] && ok || bad "--list-options: rc $rc, '$lo'"
$B/rrr-sim --scenario pd --duration 1 --summary-json $T/sum.json > /dev/null &&
    python3 -c "import json,sys; d = json.load(open(sys.argv[1])); sys.exit(0 if d['fault'] == 'ok' and d['settle_time_s'] > 0 and d['extra_deviation_m'] is None else 1)" $T/sum.json &&
    ok || bad "--summary-json of a clean run"
$B/rrr-sim --scenario pd --duration 1 --inject encoder-stuck:2@0.5 --summary-json $T/sumf.json > /dev/null &&
    python3 -c "import json,sys; d = json.load(open(sys.argv[1])); sys.exit(0 if d['fault_code'] == 24 and 0 < d['extra_deviation_m'] < 5e-3 and d['final_pos_err_m'] is None else 1)" $T/sumf.json &&
    ok || bad "--summary-json of a faulted run: $(cat $T/sumf.json)"
# the stale rule counts the net drive: the PID after homing at 1,000 counts a turn and 500 Hz
# chatters +-10 V tick to tick about a pose within a count, which counted as driven once faulted
# "implausible encoder reading" at 16.31 s (a seeded coarse-encoder campaign, seventh session)
$B/rrr-sim --robot robots/paper-referenced.yaml --home --start-joints 2.038892624,-2.804139728,-0.704209538 \
    --scenario pid --counts 1000 --seed 405456174 --tick-hz 500 --coulomb 0.21 --summary-json $T/sumc.json > /dev/null &&
    python3 -c "import json,sys; d = json.load(open(sys.argv[1])); sys.exit(0 if d['fault'] == 'ok' else 1)" $T/sumc.json &&
    ok || bad "a chattering coarse PID is no stale counter: $(cat $T/sumc.json)"
# the PWM's quantisation in every build: Q12.19 holds neither 4200 steps nor duty x supply, so
# the fixed build once faulted "NaN or infinity" at t = 0 (sim_hal_pwm)
for s in pd pid; do
    out=$($B/rrr-sim --scenario $s --duration 2 --pwm-steps 4200); rc=$?
    [ $rc = 0 ] && echo "$out" | grep -q '^fault  *none' && ok || bad "--pwm-steps 4200, $s: rc $rc, $(echo "$out" | grep '^fault')"
done
# the board's own main and HAL on the register simulation, commanded over its USART: the
# scenario's frames (a JIG at the jig's pose, since the board boots in BOOT, then the gains, ARM
# and the step) take two ticks at 2 Mbaud, then rrr-sim's PD path (from rest at the board's
# jig, an exact estimate, the board's PWM). Not to the digit: the JIG references each reading to
# the jig's angle, where rrr-sim reads its count's middle, so the readings differ by a constant
# below half a count (3.1e-5 rad) a joint; the voltages then stay within 0.1 V over the step's
# first 0.3 s (0.046 V measured) and the platform within 5e-5 m over the whole second (25 um
# measured; tests/system/test_board_sim.py has the rest)
if [ -x $B/rrr-board-sim ]; then
    $B/rrr-board-sim --scenario pd --duration 1.002 --csv $T/board_pd.csv --csv-every 0.001 > /dev/null &&
        $B/rrr-sim --scenario pd --duration 1 --pwm-steps 4200 --est-init-error 0,0,0,0,0,0 --csv $T/sim_pd.csv --csv-every 0.001 > /dev/null &&
        [ "$(tail -n +4 $T/board_pd.csv | wc -l)" = "$(tail -n +2 $T/sim_pd.csv | wc -l)" ] &&
        tail -n +4 $T/board_pd.csv | cut -d, -f8,9,11-13 > $T/bxy && tail -n +2 $T/sim_pd.csv | cut -d, -f8,9,11-13 > $T/sxy &&
        paste -d, $T/bxy $T/sxy | awk -F, '{d = sqrt(($1 - $6) ^ 2 + ($2 - $7) ^ 2); if (d > m) m = d
            for (k = 3; k <= 5; k++) { e = $k - $(k + 5); if (e < 0) e = -e; if (NR <= 300 && e > u) u = e } }
            END {exit !(NR > 900 && m <= 5e-5 && u <= 0.1)}' &&
        ok || bad "rrr-board-sim --scenario pd: not rrr-sim's voltages (0.1 V, first 0.3 s) and path (5e-5 m) with --pwm-steps 4200, two ticks on"
    # injected faults: the board's HAL trips as the simulated HAL does, two ticks on, within
    # 10 ms (the readings' constant above moves the detection by 3 to 4 ms)
    for f in encoder-stuck:2@0.5 motor-open:1@0.4 overrun=5:1@0.5; do
        fb=$(echo $f | awk -F@ '{printf "%s@%.3f", $1, $2 + 0.002}')
        tb=$($B/rrr-board-sim --scenario pd --duration 1 --inject $fb | sed -n 's/^mode, fault  *FAULT, \(.*\) at t = \([0-9.]*\) s$/\1 \2/p')
        ts=$($B/rrr-sim --scenario pd --duration 1 --pwm-steps 4200 --est-init-error 0,0,0,0,0,0 --inject $f | sed -n 's/^fault  *\(.*\) at t = \([0-9.]*\) s .*/\1 \2/p' |
             awk '{t = $NF; $NF = ""; printf "%s%.3f", $0, t + 0.002}')
        [ -n "$tb" ] && [ "${tb% *}" = "${ts% *}" ] && awk -v a="${tb##* }" -v b="${ts##* }" 'BEGIN {d = a - b; exit !(d <= 0.01 && d >= -0.01)}' &&
            ok || bad "rrr-board-sim --inject $fb: '$tb', rrr-sim two ticks on: '$ts'"
    done
    # the summary's mode by the name safety.h gives it, not its number
    for m in "BOOT:--scenario idle --duration 0.2" "IDLE:--scenario idle --duration 0.2 --command-at 0.05:jig,0.36,0.38,0.2" \
             "ARMED:--scenario idle --duration 0.2 --command-at 0.05:jig,0.36,0.38,0.2 --command-at 0.1:arm" \
             "RUNNING:--scenario pd --duration 0.2" "ESTOP:--scenario pd --duration 0.2 --command-at 0.1:estop" \
             "FAULT:--scenario pd --duration 0.2 --inject motor-open:1@0.01"; do
        line=$($B/rrr-board-sim ${m#*:} | grep '^mode, fault')
        echo "$line" | grep -q "^mode, fault         ${m%%:*}, " && ok || bad "rrr-board-sim ${m#*:}: '$line', wanted mode ${m%%:*}"
    done
    expect_rc 2 "board-sim: a fault it cannot model" $B/rrr-board-sim --scenario pd --inject encoder-noise=3:1@0.1
    $B/rrr-board-sim --scenario pd --duration 1.002 --board nucleo_f446re --csv $T/board_nucleo.csv --csv-every 0.001 > /dev/null &&
        [ "$(cut -d, -f1-27 $T/board_nucleo.csv | md5sum)" = "$(cut -d, -f1-27 $T/board_pd.csv | md5sum)" ] &&
        ok || bad "rrr-board-sim --board nucleo_f446re: not the same path"
    expect_rc 2 "board-sim without a scenario" $B/rrr-board-sim
    $B/rrr-board-sim --scenario pd --duration 0.5 --stall-at 0.2 | grep -q "^watchdog reset      at 0.2" &&
        ok || bad "rrr-board-sim: a stalled loop reset by the watchdog"
    # a hang or a fault exception in the run's last 10 ms has no reset to show: the summary says so
    out=$($B/rrr-board-sim --scenario pd --duration 0.5 --stall-at 0.495)
    echo "$out" | grep -q "^loop hung           at 0.495 s (--stall-at): the run ended before the watchdog's reset$" &&
        ! echo "$out" | grep -q "^watchdog reset" && ok || bad "rrr-board-sim: a hang the run ended before its reset: $out"
    out=$($B/rrr-board-sim --scenario pd --duration 0.5 --fault-at 0.495)
    echo "$out" | grep -q "^fault exception     at 0.495 s (--fault-at): the handler turned the bridges off; the run ended before the watchdog's reset$" &&
        ok || bad "rrr-board-sim: an exception the run ended before its reset: $out"
    out=$($B/rrr-board-sim --scenario pd --duration 0.5 --fault-at 0.2)
    echo "$out" | grep -q "^watchdog reset      at 0.2" && ! echo "$out" | grep -q "^fault exception" &&
        ok || bad "rrr-board-sim: an exception and its reset: $out"
    # a command line of every kind; each ack reported with its line, a refusal with its reason
    out=$($B/rrr-board-sim --scenario idle --duration 1.5 --command-at 0.1:setpoint,0.4,0.45,0 --command-at 0.15:arm \
          --command-at 0.18:jig,0.36,0.38,0.2 --command-at 0.2:arm --command-at 0.3:setpoint,0.40,0.45,0,1); rc=$?
    [ $rc = 0 ] && echo "$out" | grep -q '^board-sim: ack of command frame 1 (setpoint of --command-at #1 at 0.1 s) at t = 0.102 s: not homed' &&
        echo "$out" | grep -q '^board-sim: ack of command frame 2 (arm of --command-at #2 at 0.15 s) at t = 0.152 s: not homed' &&
        echo "$out" | grep -q '^mode, fault         RUNNING, ok$' && echo "$out" | grep -q '5 frames sent, 5 acknowledged (3 accepted)' &&
        ok || bad "rrr-board-sim --command-at: rc $rc, $out"
fi
# paced: the wake-up latency is reported; as root, SCHED_FIFO on CPU 0 with locked memory (the
# options at work, not the deadline: a shared VM may still miss one, see rrr_fixtures.py)
$B/rrr-sim --scenario pd --duration 0.2 --realtime | grep -q "^wake-up latency     mean" && ok || bad "wake-up latency"
if [ "$(id -u)" = 0 ]; then
    $B/rrr-sim --scenario pd --duration 0.2 --realtime --rt-priority 10 --cpu 0 --missed-max 5 | grep -q "^fault               none" &&
        ok || bad "real-time options as root"
fi
rm -rf $T

# homing (docs/homing.md): from the PD start and from given joints, then the scenario from the park
# pose; the summary's homing says homed, every reference within a count of the truth
if [ -x $B/rrr-sim ]; then
    for start in "" "--start-joints 1.95,-2.85,-0.45"; do
        j=/tmp/rrr-cli-home.$$.json
        $B/rrr-sim --scenario pd --move 2 --home --robot robots/paper-referenced.yaml $start --summary-json $j \
            > /dev/null 2>/tmp/rrr-cli-err.$$ && python3 - "$j" <<'PY' && ok || bad "rrr-sim --home $start: $(cat /tmp/rrr-cli-err.$$)"
import json, sys
d = json.load(open(sys.argv[1]))
h = d["homing"]
assert h["result"] == "ok" and h["start"] == "ok", h
assert max(abs(e) for e in h["reference_error_counts"]) <= 1, h
assert d["fault"] == "ok" and d["final_pos_err_m"] < 1e-4, (d["fault"], d["final_pos_err_m"])
PY
        rm -f $j
    done
    # a coarse encoder, a whole number of counts a motor turn (200): homed, and the move without a fault
    $B/rrr-sim --scenario pd --move 1 --home --robot robots/paper-referenced.yaml --counts 2000 \
        --start-joints 1.924158171,-2.634171475,-0.5146243255 | grep -q "^fault  *none" && ok || bad "rrr-sim --home --counts 2000"
fi

# the robot file's wiring (robots/README.md): a robot wired reversed (the motor of joint 2, the
# encoder of joint 3) whose controller is told so by its file homes and moves exactly as the
# normal one; told a reversal the plant (--plant-robot) does not have, homing refuses, naming the
# joint; a log of a run wired reversed replays as it ran; the board's image in the register
# simulation takes the file's wiring too. In float a
# reading turned round rounds once more: the homing line the same, the move's end within its
# tolerance, not to the digit (tests/test_homing.c measures it)
if [ -x $B/rrr-sim ]; then
    W=$(mktemp -d)
    same='^(homing|final error|fault|final pose|mode, fault) '
    [ "${REAL:-double}" = double ] || same='^(homing|fault|mode, fault) '
    sed 's/^wiring:.*/wiring: {motor_sign: [1, -1, 1], encoder_sign: [1, 1, -1]}/' robots/paper-referenced.yaml > $W/rev.yaml
    grep -q 'motor_sign: \[1, -1, 1\]' $W/rev.yaml && ok || bad "the reversed robot file: no wiring line to change"
    for f in robots/paper-referenced.yaml $W/rev.yaml; do
        $B/rrr-sim --scenario pd --move 2 --home --robot $f | grep -E "$same" > $W/$(basename $f).txt \
            || bad "rrr-sim --home --robot $f"
    done
    cmp -s $W/paper-referenced.yaml.txt $W/rev.yaml.txt && grep -q '^homing  *homed at' $W/rev.yaml.txt \
        && grep -q '^fault  *none' $W/rev.yaml.txt && ok \
        || bad "rrr-sim --home, wired reversed and told: $(cat $W/rev.yaml.txt), not as the normal robot: $(cat $W/paper-referenced.yaml.txt)"
    $B/rrr-sim --scenario pd --move 2 --home --robot $W/rev.yaml --plant-robot robots/paper-referenced.yaml \
        | grep -q '^homing  *failed: joint 2: joint moves against its drive' && ok \
        || bad "rrr-sim --home told a reversal the plant does not have: not refused on joint 2"
    # a run's log replays as it ran: its frames hold the readings in the joints' sense already
    { cat robots/paper.yaml; echo 'wiring: {motor_sign: [-1, 1, 1], encoder_sign: [1, -1, 1]}'; } > $W/jig.yaml
    $B/rrr-sim --scenario pd --duration 0.5 --robot $W/jig.yaml --lcm "file://$W/rev.lcm?mode=w" > /dev/null \
        && $B/rrr-sim --replay $W/rev.lcm | grep -q 'outputs identical' && ok \
        || bad "rrr-sim --replay of a run wired reversed: not identical"
    if [ -x $B/rrr-board-sim ]; then
        for f in robots/paper-referenced.yaml $W/rev.yaml; do
            $B/rrr-board-sim --scenario idle --robot $f --start-joints 2.25,-2.75,-0.95 --command-at 0.2:home \
                --command-at 20:arm --command-at 20.1:move,0.36,0.38,0.2,2 --duration 23 2>/dev/null \
                | grep -E "$same" > $W/board-$(basename $f).txt || bad "rrr-board-sim --robot $f"
        done
        cmp -s $W/board-paper-referenced.yaml.txt $W/board-rev.yaml.txt && grep -q '^homing  *homed at' $W/board-rev.yaml.txt \
            && ok || bad "rrr-board-sim, wired reversed and told: $(cat $W/board-rev.yaml.txt)"
    fi
    rm -rf $W
fi

rm -f /tmp/rrr-cli-err.$$
echo "cli: $pass passed, $fail failed"
[ $fail = 0 ]
