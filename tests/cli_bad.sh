#!/bin/sh
# Bad input on every door of the C programs, table-driven: each case asserts the exit status,
# that stderr names the problem (a regular expression), and that no output file was left
# behind (nor a temporary file beside it). Then a full disk (a 64 KiB tmpfs in a private
# mount namespace) for CSV and LCM file output. Prints "N passed, N failed"; exits non-zero
# on any failure.
B=${BUILD:-build}
S=$B/rrr-sim
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
pass=0; fail=0
bad() { fail=$((fail + 1)); echo "FAIL: $*"; }

# refuse RC REGEX OUT command...: exit RC, stderr matches REGEX, OUT (if not -) not written
refuse() {
    want=$1; re=$2; out=$3; shift 3
    [ "$out" = - ] || rm -f "$out"
    timeout 60 "$@" > "$T/stdout" 2> "$T/stderr"; rc=$?
    ok=1
    [ "$rc" = "$want" ] || { ok=0; bad "$*: exit $rc, wanted $want ($(head -c 300 "$T/stderr"))"; }
    if [ $ok = 1 ] && ! grep -qE -- "$re" "$T/stderr"; then
        ok=0; bad "$*: stderr does not say /$re/: $(head -c 300 "$T/stderr")"
    fi
    if [ $ok = 1 ] && [ "$(wc -l < "$T/stderr")" -gt 3 ]; then
        ok=0; bad "$*: more than three lines on stderr"
    fi
    if [ $ok = 1 ] && [ "$out" != - ]; then
        d=$(dirname "$out"); n=$(basename "$out")
        if [ -e "$out" ] || ls -a "$d" 2>/dev/null | grep -q "^\.$n\."; then ok=0; bad "$*: $out (or a temporary) left behind"; fi
    fi
    [ $ok = 1 ] && pass=$((pass + 1))
}

O=$T/out.csv
printf 't,u1,u2,u3\n0,1,-1,0.5\n0.2,0,0,0\n' > $T/v.csv
P="--scenario pd --duration 0.05 --csv $O"

# ---- robot description files (robots/README.md): the key path and the reason ----
R=robots/paper.yaml
robot() { # NAME SED: a copy of the paper's file changed by SED
    sed "$2" $R > "$T/$1.yaml"
}
robot mass 's/mass: 0.978/mass: -1/';                    refuse 2 "platform\.mass: must be positive" $O $S $P --robot $T/mass.yaml
robot nokey 's/^gravity.*$//';                           refuse 2 "missing key 'gravity'" $O $S $P --robot $T/nokey.yaml
robot extra 's/^supply: 48.0/supply: 48.0\ncolour: red/'; refuse 2 "unknown key 'colour'" $O $S $P --robot $T/extra.yaml
robot nan 's/length: 0.581/length: .nan/';               refuse 2 "link1\.length: .*NaN" $O $S $P --robot $T/nan.yaml
robot two 's/^link1: .*$/link1: [{length: 0.581, mass: 2.072, inertia: 0.13}, {length: 0.581, mass: 2.072, inertia: 0.13}]/'
refuse 2 "link1: .*per leg \(3\), got 2" $O $S $P --robot $T/two.yaml
robot leg 's/^link2: .*$/link2: [{length: 0.62, mass: 0.75, inertia: 0.03}, {length: 0.62, mass: 0.75, inertia: 0.03}, {length: 0.62, mass: 0, inertia: 0.03}]/'
refuse 2 "link2\[2\]\.mass: must be positive" $O $S $P --robot $T/leg.yaml
robot far 's/^base: .*$/base: [[0.0, 0.0], [4.2, 0.0], [0.6, 1.0392304845413263]]/'
refuse 2 "no pose .* assembles in the working mode" $O $S $P --robot $T/far.yaml
robot word 's/resistance: 3.0/resistance: abc/';         refuse 2 "drive\.resistance: must be a number" $O $S $P --plant-robot $T/word.yaml
robot cpr 's/counts_per_rev: 100000/counts_per_rev: 1000.5/'; refuse 2 "encoder\.counts_per_rev: must be a whole" $O $S $P --robot $T/cpr.yaml
robot yaml 's/^name: .*$/name: [a/';                      refuse 2 "not YAML" $O $S $P --robot $T/yaml.yaml
refuse 2 "No such file" $O $S $P --robot $T/none.yaml
refuse 2 "link1\.length: .*NaN" - $B/rrr-kin --robot $T/nan.yaml ik 0.4 0.35 0
# regular files only, of at most 1 MiB (a device or a FIFO spun at 100 % CPU for ever), in every
# program that reads one; the rules are the corpus's (tests/robot_corpus/, test_robot_file)
mkfifo $T/rfifo; mkdir -p $T/rdir
head -c 1048577 /dev/zero | tr '\0' '#' > $T/big.yaml
for f in /dev/zero $T/rfifo; do
    refuse 2 "--robot $f: not a regular file" $O $S $P --robot $f
    refuse 2 "--plant-robot $f: not a regular file" $O $S $P --plant-robot $f
    refuse 2 "$f: not a regular file" - $B/rrr-kin --robot $f ik 0.4 0.35 0
    refuse 2 "$f: not a regular file" - $B/rrr-hil-plant --pty --scenario pd --robot $f
    [ -x $B/rrr-board-sim ] && refuse 2 "$f: not a regular file" $O $B/rrr-board-sim --scenario pd --robot $f --csv $O
done
refuse 2 "--robot $T/rdir: is a directory" $O $S $P --robot $T/rdir
refuse 2 "big.yaml: 1048577 bytes: larger than the 1048576" $O $S $P --robot $T/big.yaml

# ---- rrr-sim: numbers, whole and in range ----
refuse 2 "duration.*1e\+06" $O $S $P --duration 1e16
refuse 2 "duration" $O $S $P --duration 1e300
refuse 2 "duration 0 \(until stopped\) needs a paced run" $O $S $P --duration 0
refuse 2 "duration 0 .*closed loop" $O $S --scenario openloop --voltages $T/v.csv --duration 0 --realtime --csv $O
refuse 2 "duration" $O $S $P --duration 1e-9
refuse 2 "duration" $O $S $P --duration -1
refuse 2 "duration" $O $S $P --duration nan
refuse 2 "duration" $O $S $P --duration inf
refuse 2 "duration" $O $S $P --duration 0x10
refuse 2 "duration" $O $S $P --duration ' 1'
refuse 2 "duration" $O $S $P --duration '1 '
refuse 2 "duration" $O $S $P --duration ''
refuse 2 "duration" $O $S $P --duration 1s
refuse 2 "more ticks than a run can count" $O $S $P --duration 900000 --tick-hz 20000
refuse 2 "xd.*3 numbers" $O $S $P --xd 0.45,,0.51,0
refuse 2 "xd" $O $S $P --xd 0.45,0.51,
refuse 2 "xd" $O $S $P --xd ,0.45,0.51
refuse 2 "xd" $O $S $P --xd 0.45,0.51
refuse 2 "xd" $O $S $P --xd 0.45,0.51,0,1
refuse 2 "xd" $O $S $P --xd 0.45,0.51,nan
refuse 2 "xd" $O $S $P --xd 100,0.51,0
refuse 2 "x0" $O $S $P --x0 0.36,0.38
refuse 2 "x0.*unreachable" $O $S $P --x0 3,3,0
# homing (docs/homing.md): what --home and --start-joints need
RR=robots/paper-referenced.yaml
refuse 2 "start-joints needs --home or --boot" $O $S $P --robot $RR --start-joints 2.15,-2.71,-0.92
refuse 2 "boot applies to --scenario idle" $O $S $P --boot
refuse 2 "boot and --home: give one" $O $S --scenario idle --boot --home --robot $RR
refuse 2 "boot needs --sensors encoder" $O $S --scenario idle --boot --sensors ideal
refuse 2 "home needs a robot file with referencing" $O $S $P --home
refuse 2 "home needs a robot file with referencing" $O $S $P --home --robot robots/paper.yaml
refuse 2 "home applies to a closed loop" $O $S --scenario openloop --voltages $T/v.csv --home --robot $RR --csv $O
refuse 2 "home needs encoders with an index" $O $S $P --home --robot $RR --sensors ideal
refuse 2 "home needs encoders with an index" $O $S $P --home --robot $RR --plant-robot robots/paper.yaml
refuse 2 "start-joints: joint 1 at 1 rad is outside its stops" $O $S $P --home --robot $RR --start-joints 1,1,1
refuse 2 "start-joints 2.8,-3.1,-0.05: the joints do not assemble" $O $S $P --home --robot $RR --start-joints 2.8,-3.1,-0.05
refuse 2 "start-joints" $O $S $P --home --robot $RR --start-joints 1,1
refuse 2 "start-joints" $O $S $P --home --robot $RR --start-joints 2,nan,1
refuse 2 "x0 and --start-joints both set the plant's start" $O $S $P --home --robot $RR --x0 0.5,0.5,0 --start-joints 2.15,-2.71,-0.92
# --counts on a plant with an index (robots/README.md, encoder.counts_per_motor_rev): the encoder is
# on the motor, so a joint turn is a whole number of counts a motor turn, 4 or more, times the gear
refuse 2 "counts 8192: the plant's encoder is on the motor.*gear_ratio 10; got 819\.2 a motor turn" $O $S $P --home --robot $RR --counts 8192
refuse 2 "counts 30: .*4 or more.*got 3 a motor turn" $O $S $P --robot $RR --counts 30
refuse 2 "counts 4096: the plant's encoder is on the motor" $O $S $P --robot robots/paper.yaml --plant-robot $RR --counts 4096
# a motion only checked from where homing parked the robot: the run's files are written, exit 2
refuse 2 "refused from where homing parked the robot: motion leaves the joints' range" - $S --scenario pd --move 1 --xd 0.9,0.6,0.2 --home --robot $RR --duration 0.1
refuse 2 "seed.*whole number" $O $S $P --seed -1
refuse 2 "seed" $O $S $P --seed 1.5
refuse 2 "seed" $O $S $P --seed 18446744073709551616
refuse 2 "seed" $O $S $P --seed 1e3
refuse 2 "seed" $O $S $P --seed +1
refuse 2 "tick-hz" $O $S $P --tick-hz 499
refuse 2 "tick-hz" $O $S $P --tick-hz 20001
refuse 2 "tick-hz" $O $S $P --tick-hz 1e3x
refuse 2 "counts" $O $S $P --counts 3
refuse 2 "counts" $O $S $P --counts 1e5
refuse 2 "counts" $O $S $P --counts 2000000000
refuse 2 "supply" $O $S $P --supply 0
refuse 2 "supply" $O $S $P --supply 1e9
refuse 2 "plant-step" $O $S $P --plant-step 1
refuse 2 "plant-step" $O $S $P --plant-step 0
refuse 2 "csv-every" $O $S $P --csv-every 0
refuse 2 "kp.*one number or 3" $O $S $P --kp 1,2
refuse 2 "kp" $O $S $P --kp 1,,3
refuse 2 "kp" $O $S $P --kp -5
refuse 2 "gains too high" $O $S $P --kp 1e9
refuse 2 "kd" $O $S $P --kd abc
refuse 2 "K" $O $S $P --K 1,2,3
refuse 2 "estimator K\[1\] = 2000 /s at 1000 Hz is K h = 2.*K below 2000" $O $S $P --K 2000
refuse 2 "estimator K\[6\].*K below 4000" $O $S $P --tick-hz 2000 --K 100,100,100,100,100,1e4
refuse 2 "PD joint 1 with the velocity it is given \(the sensing.s tracking loop, 200 rad/s\) is unstable at this tick with a gain margin of 2 \(at twice Kp and Kd\): Kd 300, stable from 89 to 262 at Kp 5000" $O $S $P --kp 5000 --kd 300
refuse 2 "PD joint 1 with the velocity it is given \(the sensing.s tracking loop, 200 rad/s\) is unstable at this tick with a gain margin of 2 \(at twice Kp and Kd\) for every Kd at Kp 20000: lower Kp" $O $S $P --kp 20000 --kd 400
refuse 2 "est-init-error" $O $S $P --est-init-error 1,2,3,4,5
refuse 2 "est-init-error" $O $S $P --est-init-error 0,0,0,0,0,5
refuse 2 "move" $O $S $P --move 0
refuse 2 "move" $O $S $P --move 5000
refuse 2 "move applies to --scenario pd" $O $S --scenario pid --duration 0.05 --csv $O --move 1
refuse 2 "circle" $O $S --scenario pid --csv $O --circle 0.3,0.4,0.12
refuse 2 "refused" $O $S --scenario pid --csv $O --circle 0.30,0.40,0.12,1e6
refuse 2 "missed-max" $O $S $P --missed-max 1001
refuse 2 "missed-max" $O $S $P --missed-max -1
refuse 2 "lcm-every" $O $S $P --lcm-every 0
refuse 2 "lcm-queue.*power of two" $O $S $P --lcm-queue 1000
refuse 2 "heartbeat" $O $S $P --heartbeat -1
refuse 2 "heartbeat" $O $S $P --heartbeat 1e5
refuse 2 "estimator" $O $S $P --estimator rk4
refuse 2 "sensors" $O $S $P --sensors perfect
refuse 2 "scenario" $O $S --scenario nope --csv $O
refuse 2 "scenario is required" $O $S --csv $O
refuse 2 "unknown option" $O $S $P --frob 1
refuse 2 "unexpected argument" $O $S $P stray
refuse 2 "needs a value" $O $S $P --duration
refuse 2 "replay takes only the log" $O $S $P --replay x.log
refuse 2 "auth-key needs --lcm" $O $S $P --auth-key $T/nokey
refuse 2 "another solution" $O $S $P --xd 0.36,0.38,3.0
# ---- fault injection: what the simulated HAL can represent ----
refuse 2 "SIGMA" $O $S $P --inject encoder-noise=1e300:1@0.01
refuse 2 "SIGMA" $O $S $P --inject encoder-noise=0:1@0.01
refuse 2 "MS" $O $S $P --inject overrun=3e9:1@0.01
refuse 2 "joint must be" $O $S $P --inject encoder-stuck:4@0.01
refuse 2 "joint must be" $O $S $P --inject encoder-stuck:12@0.01
refuse 2 "TIME" $O $S $P --inject encoder-stuck:1@nan
refuse 2 "TIME" $O $S $P --inject encoder-stuck:1@-1
refuse 2 "TIME" $O $S $P --inject encoder-stuck:1@1e9
refuse 2 "unknown kind" $O $S $P --inject frobnicate:1@0.1
refuse 2 "needs a value" $O $S $P --inject encoder-glitch:1@0.1
refuse 2 "takes no" $O $S $P --inject motor-open=3:1@0.1
refuse 2 "whole number of counts" $O $S $P --inject encoder-glitch=0.5:1@0.1
refuse 2 "^rrr-sim: --inject index-dead: the plant has no index" $O $S $P --inject index-dead:1@0.01
refuse 2 "^rrr-sim: --backlash '0.5': expected plays \[rad\]: one number or 3" $O $S $P --backlash 0.5
refuse 2 "^rrr-sim: --coulomb '1,2': expected torques \[N m\]" $O $S $P --coulomb 1,2
refuse 2 "^rrr-sim: --coulomb '-1'" $O $S $P --coulomb -1
# a time the run never reaches, in every program that takes one: at or after the run's end (the
# given duration, or the scenario's default), refused, not silently without effect
refuse 2 "^rrr-sim: --inject \(the first one\): its onset 0.05 s is at or after the run's end \(--duration 0.05 s\): it would never be injected$" $O $S $P --inject motor-open:1@0.05
refuse 2 "inject \(the second one\): its onset 3 s is at or after the run's end \(--duration 3 s\)" $O $S --scenario pd --csv $O --inject motor-open:1@1 --inject motor-open:2@3
# ---- output paths ----
mkdir -p $T/adir; : > $T/afile; ln -s $T/target.csv $T/link.csv; mkfifo $T/fifo
refuse 2 "symbolic link" - $S --scenario pd --duration 0.05 --csv $T/link.csv
[ ! -e $T/target.csv ] && pass=$((pass + 1)) || bad "the symlink's target was written"
refuse 2 "not a regular file" - $S --scenario pd --duration 0.05 --csv $T/fifo
[ -p $T/fifo ] && pass=$((pass + 1)) || bad "the FIFO was replaced"
refuse 2 "is a directory" - $S --scenario pd --duration 0.05 --csv $T/adir
refuse 2 "No such file" $T/none/x.csv $S --scenario pd --duration 0.05 --csv $T/none/x.csv
refuse 2 "not a folder" - $S --scenario pd --duration 0.05 --csv $T/afile/x.csv
refuse 2 "empty path" - $S --scenario pd --duration 0.05 --csv ''
refuse 2 "symbolic link" - $S --scenario pd --duration 0.05 --lcm "file://$T/link.csv?mode=w"
refuse 2 "is a directory" - $S --scenario pd --duration 0.05 --lcm "file://$T/adir?mode=w"
# ---- the voltage profile ----
printf 't,u1,u2,u3\n0,1,,1,1\n' > $T/b1.csv
printf 't,u1,u2,u3\n\0000,1,1,1\n' > $T/b2.csv
{ printf 't,u1,u2,u3\n'; head -c 200000 /dev/zero; } > $T/b3.csv
{ printf 't,u1,u2,u3\n0,'; head -c 1000 /dev/zero | tr '\0' '1'; printf ',1,1\n'; } > $T/b4.csv
printf 't,u1,u2,u3\n0,1,1,\n' > $T/b5.csv
printf 't,u1,u2,u3\n0,1,1,1e5\n' > $T/b6.csv
printf 't,u1,u2,u3\n-1,1,1,1\n' > $T/b7.csv
printf 't,u1,u2,u3\n' > $T/b8.csv
: > $T/b9.csv
printf 't,u1,u2,u3\n0, 1,1,1\n' > $T/b10.csv
V="--scenario openloop --duration 0.05 --csv $O --voltages"
refuse 2 "b1.csv:2: expected four" $O $S $V $T/b1.csv
refuse 2 "b2.csv:2: a NUL byte" $O $S $V $T/b2.csv
refuse 2 "b3.csv:2: a NUL byte" $O $S $V $T/b3.csv
refuse 2 "b4.csv:2: a line longer" $O $S $V $T/b4.csv
refuse 2 "b5.csv:2: expected four" $O $S $V $T/b5.csv
refuse 2 "b6.csv:2: .*1000 V" $O $S $V $T/b6.csv
refuse 2 "b7.csv:2: .*t in" $O $S $V $T/b7.csv
refuse 2 "no voltage rows" $O $S $V $T/b8.csv
refuse 2 "empty file" $O $S $V $T/b9.csv
refuse 2 "b10.csv:2: expected four" $O $S $V $T/b10.csv
refuse 2 "is a directory" $O $S $V $T/adir
refuse 2 "No such file" $O $S $V $T/none.csv
refuse 2 "needs --voltages" $O $S --scenario openloop --csv $O
refuse 2 "applies to --scenario openloop" $O $S --scenario pd --csv $O --voltages $T/v.csv
# ---- the replay's log ----
$S --scenario pd --duration 0.2 --lcm "file://$T/r.log?mode=w" > /dev/null || bad "a log for the replay"
sz=$(wc -c < $T/r.log)
head -c $((sz - 50)) $T/r.log > $T/cut.log
head -c $((sz / 3)) $T/r.log > $T/third.log
{ head -c 1000 $T/r.log; head -c 64 /dev/urandom; tail -c $((sz - 1000)) $T/r.log; } > $T/junk.log
head -c 3000 /dev/urandom > $T/random.log
: > $T/empty.log
refuse 2 "truncated or corrupt at byte" - $S --replay $T/cut.log
refuse 2 "truncated or corrupt at byte" - $S --replay $T/third.log
refuse 2 "truncated or corrupt at byte [0-9]+ of [0-9]+, after [0-9]+ events" - $S --replay $T/junk.log
refuse 2 "truncated or corrupt at byte 0" - $S --replay $T/random.log
refuse 2 "no RRR_RUN_INFO" - $S --replay $T/empty.log
refuse 2 "not a regular file" - $S --replay /dev/zero
refuse 2 "No such file" - $S --replay $T/none.log
refuse 2 "is a directory|not a regular" - $S --replay $T/adir
out=$($S --replay $T/r.log) && echo "$out" | grep -q identical && pass=$((pass + 1)) || bad "the whole log replays: $out"
# ---- rrr-kin ----
refuse 2 "" - $B/rrr-kin ik 0.3 0.4
refuse 2 "" - $B/rrr-kin ik 0.3 0.4 nan
refuse 2 "" - $B/rrr-kin fk 1 2 3x
# ---- the bench programs ----
refuse 2 "summary-json" - $S $P --summary-json $T/no/such/dir/s.json

# ---- the real-time options ----
refuse 2 "apply to a paced run" $O $S $P --rt-priority 10
refuse 2 "apply to a paced run" $O $S $P --cpu 0
refuse 2 "rt-priority.*1 to 99" $O $S $P --realtime --rt-priority 0
refuse 2 "rt-priority.*1 to 99" $O $S $P --realtime --rt-priority 100
refuse 2 "cpu" $O $S $P --realtime --cpu -1
refuse 1 "cpu 1023: this machine has CPUs" $O $S $P --realtime --cpu 1023
if [ "$(id -u)" = 0 ] && command -v setpriv > /dev/null; then
    chmod o+rx "$T"
    refuse 1 "not permitted|mlockall" $O setpriv --reuid=65534 --regid=65534 --clear-groups $S $P --realtime --rt-priority 10
fi

# ---- rrr-board-sim (not in the fixed-point build) ----
if [ -x $B/rrr-board-sim ]; then
    BS=$B/rrr-board-sim
    refuse 2 "scenario pd\|pid\|idle is required" $O $BS --csv $O
    refuse 2 "expected pd, pid or idle" $O $BS --scenario nope --csv $O
    refuse 2 "command-at 'nan:arm': expected T:CMD" $O $BS --scenario idle --command-at nan:arm --csv $O
    refuse 2 "unknown command 'frob'" $O $BS --scenario idle --command-at 1:frob --csv $O
    refuse 2 "circle takes CX,CY,R,W\[,PHI\]" $O $BS --scenario idle --command-at 1:circle,1,2 --csv $O
    refuse 2 "setpoint takes X,Y,PHI" $O $BS --scenario pd --command-at 1:setpoint,0.4,0.4 --csv $O
    refuse 2 "scenario 'nope': expected pd or pid" $O $BS --scenario idle --command-at 1:scenario,nope --csv $O
    refuse 2 "duration" $O $BS --scenario pd --duration 0 --csv $O
    refuse 2 "duration" $O $BS --scenario pd --duration abc --csv $O
    refuse 2 "csv-every" $O $BS --scenario pd --csv-every -1 --csv $O
    refuse 2 "stall-at" $O $BS --scenario pd --stall-at -2 --csv $O
    refuse 2 "^rrr-board-sim: --stall-at 3: at or after the run's end \(--duration 3 s\): the loop would never hang$" $O $BS --scenario pd --stall-at 3 --csv $O
    refuse 2 "^rrr-board-sim: --stall-at 1.5: at or after the run's end \(--duration 1 s\)" $O $BS --scenario pd --duration 1 --stall-at 1.5 --csv $O
    refuse 2 "^rrr-board-sim: --fault-at 10: at or after the run's end \(--duration 10 s\): the fault exception would never be raised$" $O $BS --scenario idle --fault-at 10 --csv $O
    refuse 2 "^rrr-board-sim: --inject \(the first one\): its onset 5 s is at or after the run's end \(--duration 5 s\): it would never be injected$" $O $BS --scenario pid --inject motor-open:1@5 --csv $O
    refuse 2 "^rrr-board-sim: --command-at '0.5:stop': at or after the run's end \(--duration 0.5 s\): it would never be sent$" $O $BS --scenario pd --duration 0.5 --command-at 0.1:arm --command-at 0.5:stop --csv $O
    refuse 2 "inject.*expected KIND:JOINT@TIME" $O $BS --scenario pd --inject nonsense --csv $O
    refuse 2 "not modelled on the board" $O $BS --scenario pd --inject sink-fail:1@0.1 --csv $O
    refuse 2 "^rrr-board-sim: --inject index-dead: the robot has no index \(--robot with referencing\)$" $O $BS --scenario pd --inject index-dead:1@0.1 --csv $O
    refuse 2 "unknown option" $O $BS --scenario pd --frob --csv $O
    refuse 2 "expected stm32f405 or nucleo_f446re" $O $BS --scenario pd --board nope --csv $O
    refuse 2 "unexpected argument" $O $BS --scenario pd extra --csv $O
    refuse 2 "csv" - $BS --scenario pd --duration 0.01 --csv $T/no/such/dir/out.csv
    refuse 2 "summary-json" $O $BS --scenario pd --duration 0.01 --csv $O --summary-json $T/no/such/dir/s.json
fi

H=$B/rrr-hil-board; L=$B/rrr-hil-plant
refuse 2 "connect-port.*65535" - $H --connect-port 99999 --scenario pd
refuse 2 "connect-port" - $H --connect-port 0 --scenario pd
refuse 2 "connect-port" - $H --connect-port 80x --scenario pd
refuse 2 "timeout-ms" - $H --connect-port 5000 --timeout-ms inf --scenario pd
refuse 2 "timeout-ms" - $H --connect-port 5000 --timeout-ms 5e11 --scenario pd
refuse 2 "timeout-ms" - $H --connect-port 5000 --timeout-ms 0 --scenario pd
refuse 2 "needs a value" - $H --scenario pd --tty
refuse 2 "usage" - $H --scenario pd
refuse 2 "^rrr-hil-board: --duration" - $H --tty /dev/null --scenario pd --duration 1e16
refuse 2 "closed loop|scenario" - $H --tty /dev/null --scenario openloop --voltages $T/v.csv
refuse 2 "connect-port" - $L --connect-port 99999 --scenario pd
refuse 2 "command-at" - $L --pty --scenario pd --command-at nan:arm
refuse 2 "command-at" - $L --pty --scenario pd --command-at 1:frob
refuse 2 "command-at" - $L --pty --scenario pd --command-at 1:setpoint,0.4,0.4
refuse 2 "command-at" - $L --pty --scenario pd --command-at 1:setpoint,0.4,,0.4,0
refuse 2 "command-at" - $L --pty --scenario pd --command-at 1:arm,3
refuse 2 "command-at '1:frob': unknown command 'frob' \(expected one of arm, .*scenario\)" - $L --pty --scenario pd --command-at 1:frob
refuse 2 "command-at '1:move,0.4,0.45,0,0': move's MOVE must be > 0" - $L --pty --scenario pd --command-at 1:move,0.4,0.45,0,0
refuse 2 "command-at '1:setpoint,0.4,0.45,0,700': setpoint's MOVE" - $L --pty --scenario pd --command-at 1:setpoint,0.4,0.45,0,700
refuse 2 "command-at '1:circle,1,2': circle takes CX,CY,R,W\[,PHI\]" - $L --pty --scenario pd --command-at 1:circle,1,2
refuse 2 "command-at '1:gains,pid,1,2': gains takes pd,KP,KD or pid,KP,KI,KD" - $L --pty --scenario pd --command-at 1:gains,pid,1,2
refuse 2 "command-at '1:gains,pd,1/2,3': gain '1/2'" - $L --pty --scenario pd --command-at 1:gains,pd,1/2,3
refuse 2 "command-at '1:gains,pd,nan,3': gain 'nan'" - $L --pty --scenario pd --command-at 1:gains,pd,nan,3
refuse 2 "command-at '1:scenario,foo': scenario 'foo': expected pd or pid" - $L --pty --scenario pd --command-at 1:scenario,foo
refuse 2 "command-at '1:stop,': .*no empty field" - $L --pty --scenario pd --command-at 1:stop,
refuse 2 "command-at '1:heartbeat,1': heartbeat takes no values" - $L --pty --scenario pd --command-at 1:arm --command-at 1:heartbeat,1
refuse 2 "answer-timeout-ms" - $L --pty --scenario pd --answer-timeout-ms -1
refuse 2 "stop-after" - $L --pty --scenario pd --stop-after nan
refuse 2 "corrupt-every" - $L --pty --scenario pd --corrupt-every -3
refuse 2 "usage" - $L --scenario pd
refuse 2 "duration 0 \(until stopped\) needs a paced run" - $L --pty --scenario idle --duration 0
refuse 2 "symbolic link" - $L --pty --scenario pd --csv $T/link.csv
refuse 2 "auth-key needs --lcm" - $L --pty --scenario pd --auth-key $T/nokey
refuse 2 "^rrr-hil-plant: --stop-after 3: at or after the run's end \(--duration 3 s\): the bench would never go silent$" - $L --pty --scenario pd --stop-after 3
refuse 2 "^rrr-hil-plant: --command-at '2:stop': at or after the run's end \(--duration 2 s\): it would never be sent$" - $L --pty --scenario pd --duration 2 --command-at 1:arm --command-at 2:stop
refuse 2 "^rrr-hil-plant: --inject \(the first one\): its onset 5 s is at or after the run's end \(--duration 5 s\)" - $L --pty --scenario pid --inject motor-open:1@5
# a referenced robot on the bench: it powers up where it is (--start-joints) and homes by a command
R=robots/paper-referenced.yaml
refuse 2 "^rrr-hil-plant: --start-joints needs a referenced robot" - $L --pty --scenario idle --start-joints 2.25,-2.75,-0.95
refuse 2 "^rrr-hil-plant: --start-joints: joint 1 at 1 rad is outside its stops" - $L --pty --scenario idle --robot $R --start-joints 1,-2.75,-0.95
refuse 2 "^rrr-hil-plant: --start-joints" - $L --pty --scenario idle --robot $R --start-joints 2.25,nan,-0.95
refuse 2 "^rrr-hil-plant: --x0 and --start-joints both" - $L --pty --scenario idle --robot $R --x0 0.5,0.5,0 --start-joints 2.25,-2.75,-0.95
refuse 2 "^rrr-hil-plant: --home: on the bench .* homes by a HOME command" - $L --pty --scenario idle --home --robot $R
refuse 2 "^rrr-hil-board: --home: on the bench .* homes by a HOME command" - $H --tty /dev/null --scenario idle --home --robot $R
refuse 2 "^rrr-hil-board: --robot robots/paper-referenced.yaml: a referenced robot boots in BOOT.*--scenario idle" - $H --tty /dev/null --scenario pd --robot $R

# ---- a full disk: a write error is an error, and nothing half-written stays ----
if unshare -m true 2>/dev/null; then
    mkdir -p $T/full
    unshare -m sh -c "mount -t tmpfs -o size=64k tmpfs $T/full &&
      $S --scenario pd --duration 3 --csv-every 0.001 --csv $T/full/o.csv > /dev/null 2> $T/full-csv.err; echo \$? > $T/full-csv.rc;
      ls -a $T/full > $T/full-csv.ls;
      $S --scenario pd --duration 3 --lcm file://$T/full/r.log?mode=w > /dev/null 2> $T/full-lcm.err; echo \$? > $T/full-lcm.rc;
      ls -a $T/full > $T/full-lcm.ls"
    [ "$(cat $T/full-csv.rc)" = 1 ] && grep -q "write failed after [0-9]* bytes" $T/full-csv.err &&
      [ "$(grep -vc '^\.\.\?$' $T/full-csv.ls)" = 0 ] && pass=$((pass + 1)) ||
      bad "full disk, CSV: exit $(cat $T/full-csv.rc), $(cat $T/full-csv.err), left: $(cat $T/full-csv.ls | tr '\n' ' ')"
    [ "$(cat $T/full-lcm.rc)" = 1 ] && grep -q "truncated or corrupt\|holds" $T/full-lcm.err &&
      grep -q "nothing written" $T/full-lcm.err && [ "$(grep -vc '^\.\.\?$' $T/full-lcm.ls)" = 0 ] && pass=$((pass + 1)) ||
      bad "full disk, LCM: exit $(cat $T/full-lcm.rc), $(cat $T/full-lcm.err), left: $(cat $T/full-lcm.ls | tr '\n' ' ')"
else
    echo "cli_bad: the full-disk cases need unshare -m (root): skipped"
fi
echo "cli_bad: $pass passed, $fail failed"
[ $fail = 0 ]
