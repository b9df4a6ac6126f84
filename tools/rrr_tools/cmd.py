"""rrr-cmd: send one command to a running rrr-sim (or bench) over LCM and print its
acknowledgement.

  rrr-cmd arm | disarm | stop | estop | clear | heartbeat | home
  rrr-cmd setpoint X Y PHI [--time T]
  rrr-cmd jig X Y PHI               (a robot without referencing stands at this pose now)
  rrr-cmd gains pd KP KD            (each a number or three comma-separated numbers)
  rrr-cmd gains pid KP KI KD        (the order of rrr-sim --help; or by rrr-sim's names, in any
  rrr-cmd gains pid --kp V --ki V --kd V       order: gains pd --kp V --kd V)
  rrr-cmd circle CX CY R W [PHI]
  rrr-cmd scenario pd|pid

With --key FILE (the runtime's HMAC key, mode 0600) the command goes signed on
RRR_COMMAND_SIGNED: tag = HMAC-SHA256(key, "rrr-cmd-v1" || counter || payload), counter in
microseconds since the epoch, increasing.

Exit status: 0 accepted, 1 refused, 2 bad arguments, 3 no answer in time."""
import argparse
import hashlib
import hmac
import math
import os
import stat
import select
import sys
import time

from . import cli
from . import types as T

TYPES = T.COMMANDS


def _num(s, what="a number"):
    """A finite number (float() alone takes 'nan' and 'inf')."""
    try:
        v = float(s)
    except ValueError:
        v = math.nan
    if not math.isfinite(v):
        raise ValueError(f"'{s}': expected {what}, a finite number")
    return v


def _triple(s):
    v = [_num(x, "a gain") for x in s.split(",")]
    if len(v) == 1:
        v = v * 3
    if len(v) != 3:
        raise ValueError(f"'{s}': expected one or three numbers")
    return v


def build(args):
    """The command message for parsed arguments (ValueError on bad ones)."""
    m = T.command_t()
    m.utime = int(time.time() * 1e6)
    m.seq = args.seq if args.seq is not None else int(time.time() * 1000) % 2**31
    m.type = TYPES[args.command]
    m.pose = [0.0, 0.0, 0.0]
    m.kp = [0.0] * 3
    m.kd = [0.0] * 3
    m.ki = [0.0] * 3
    m.circle = [0.0] * 4
    m.scenario = ""
    v = args.values
    if args.command != "gains" and any(getattr(args, k, None) is not None for k in ("kp", "ki", "kd")):
        raise ValueError("--kp, --ki and --kd apply to the gains command")
    need = {"arm": 0, "disarm": 0, "stop": 0, "clear": 0, "setpoint": 3, "scenario": 1, "estop": 0, "heartbeat": 0,
            "home": 0, "jig": 3}
    if args.command in need and len(v) != need[args.command]:
        raise ValueError(f"{args.command} takes {need[args.command]} value(s), got {len(v)}")
    if args.command == "setpoint":
        m.pose = [_num(x, "a pose coordinate") for x in v]
        m.move_time = args.time
    elif args.command == "jig":
        m.pose = [_num(x, "a pose coordinate") for x in v]
    elif args.command == "gains":
        if not v or v[0] not in ("pd", "pid"):
            raise ValueError("gains takes 'pd KP KD' or 'pid KP KI KD' (or --kp, --ki, --kd)")
        named = {k: getattr(args, k, None) for k in ("kp", "ki", "kd")}
        if any(x is not None for x in named.values()):
            want = ("kp", "kd") if v[0] == "pd" else ("kp", "ki", "kd")
            if len(v) != 1:
                raise ValueError("give the gains either in order (gains pid KP KI KD) or by name (--kp, --ki, "
                                 "--kd), not both")
            missing = [f"--{k}" for k in want if named[k] is None]
            extra = [f"--{k}" for k in named if named[k] is not None and k not in want]
            if missing or extra:
                raise ValueError(f"gains {v[0]} takes {', '.join('--' + k for k in want)}"
                                 + (f"; missing {', '.join(missing)}" if missing else "")
                                 + (f"; {', '.join(extra)} is not a gain of {v[0]}" if extra else ""))
            v = [v[0]] + [named[k] for k in want]
        if v[0] == "pd":
            if len(v) != 3:
                raise ValueError("gains pd takes KP KD")
            m.law = T.LAWS["pd"]
            m.kp, m.kd = _triple(v[1]), _triple(v[2])
        else:
            if len(v) != 4:
                raise ValueError("gains pid takes KP KI KD")
            m.law = T.LAWS["pid"]
            m.kp, m.ki, m.kd = _triple(v[1]), _triple(v[2]), _triple(v[3])
    elif args.command == "circle":
        if len(v) not in (4, 5):
            raise ValueError("circle takes CX CY R W [PHI]")
        f = [_num(x, "a circle parameter") for x in v]
        m.circle = f[:4]
        m.pose = [0.0, 0.0, f[4] if len(f) == 5 else 0.0]
    elif args.command == "scenario":
        m.scenario = v[0]
    return m


def load_key(path):
    """The key, from a file only its owner may read."""
    mode = os.stat(path).st_mode
    if mode & (stat.S_IRWXG | stat.S_IRWXO):
        raise ValueError(f"{path}: the key file is readable by others (mode {mode & 0o777:03o}): chmod 600 it")
    key = open(path, "rb").read()
    if not 32 <= len(key) <= 256:
        raise ValueError(f"{path}: a key must be 32 to 256 bytes")
    return key


_last_counter = [0]


def sign(m, key, counter=None):
    """The signed message carrying command m."""
    payload = m.encode()
    if counter is None:
        counter = max(int(time.time() * 1e6), _last_counter[0] + 1)
    _last_counter[0] = counter
    s = T.signed_command_t()
    s.counter = counter
    s.len = len(payload)
    s.payload = payload
    s.tag = hmac.new(key, b"rrr-cmd-v1" + counter.to_bytes(8, "big") + payload, hashlib.sha256).digest()
    return s


STOPS = (T.command_t.STOP, T.command_t.DISARM, T.command_t.ESTOP)
RESEND_S = 0.02


def send(lc, m, timeout, key=None):
    """Publish m (signed when key is given) and wait for its acknowledgement; the ack or None.
    A stop (stop, disarm, estop) is sent again every 20 ms until it is acknowledged: on a
    lossy or flooded link one copy may be lost, and obeying a stop twice is harmless."""
    got = []

    def on_ack(channel, data):
        a = T.command_ack_t.decode(data)
        if a.seq == m.seq:
            got.append(a)

    def publish():
        if key is None:
            lc.publish(T.CH_COMMAND, m.encode())
        else:
            lc.publish(T.CH_COMMAND_SIGNED, sign(m, key).encode())

    sub = lc.subscribe(T.CH_ACK, on_ack)
    try:
        publish()
        now = time.monotonic()
        end = now + timeout
        again = now + RESEND_S if m.type in STOPS else float("inf")
        while not got and time.monotonic() < end:
            r, _, _ = select.select([lc.fileno()], [], [], max(0.0, min(end, again) - time.monotonic()))
            if r:
                lc.handle()
            elif time.monotonic() >= again:
                publish()
                again = time.monotonic() + RESEND_S
    finally:
        lc.unsubscribe(sub)
    return got[0] if got else None


def main(argv=None):
    p = cli.Parser(prog="rrr-cmd", description=__doc__.splitlines()[0],
                                formatter_class=argparse.RawDescriptionHelpFormatter, epilog=__doc__)
    p.add_argument("--lcm", default=None, help="LCM URL (default: LCM's default, honouring LCM_DEFAULT_URL)")
    p.add_argument("--timeout", type=cli.number(0.001, 3600, "a time [s]"), default=2.0,
                   help="seconds to wait for the answer (default 2)")
    p.add_argument("--seq", type=cli.whole(0, 2**31 - 1, "a sequence number"), default=None,
                   help="sequence number, 0 to 2^31-1 (default: from the clock)")
    p.add_argument("--time", type=cli.number(0, 600, "a move time [s]"), default=0.0,
                   help="setpoint: move time [s] (0: a step)")
    p.add_argument("--key", default=None, help="sign with the HMAC key in this file (mode 0600)")
    for k, what in (("kp", "proportional"), ("ki", "integral (pid)"), ("kd", "derivative")):
        p.add_argument(f"--{k}", metavar="V[,V,V]", default=None,
                       help=f"gains: the {what} gain by name, as rrr-sim's --{k} (instead of the values in order)")
    p.add_argument("command", choices=sorted(TYPES))
    p.add_argument("values", nargs="*")
    a = p.parse_args(argv)
    try:
        m = build(a)
        key = load_key(a.key) if a.key else None
    except (ValueError, OSError) as e:
        print(f"rrr-cmd: {e}", file=sys.stderr)
        return 2
    import lcm
    try:
        lc = lcm.LCM(a.lcm) if a.lcm else lcm.LCM()
    except RuntimeError:
        print(f"rrr-cmd: --lcm {a.lcm or '(default)'}: LCM cannot open this URL", file=sys.stderr)
        return 2
    ack = send(lc, m, a.timeout, key)
    if ack is None:
        print(f"rrr-cmd: no answer to {a.command} (seq {m.seq}) within {a.timeout} s", file=sys.stderr)
        return 3
    if ack.accepted:
        print(f"{a.command}: accepted (seq {ack.seq})")
        return 0
    print(f"{a.command}: refused: {ack.reason} (seq {ack.seq}, error {ack.error})")
    return 1


if __name__ == "__main__":
    sys.exit(main())
