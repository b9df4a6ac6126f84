"""The client side of test_stop_during_flood: starts the PID circle, floods RRR_COMMAND (and
RRR_COMMAND_SIGNED) with junk and valid commands from other processes, then sends one
emergency stop and prints how long its acknowledgement took (wall clock).
Usage: flood_client.py URL ROLE  (ROLE: flood-junk | flood-valid | stop)"""
import sys
import time

import lcm

from rrr_tools import cmd
from rrr_tools import types as T
from auth_client import command, publish_and_wait


def flood(url, valid, seconds):
    lc = lcm.LCM(url)
    junk = bytes(range(40))
    m = command("setpoint", ["0.40", "0.45", "0"])
    m.seq = 7
    ok = m.encode()
    end, n = time.monotonic() + seconds, 0
    while time.monotonic() < end:
        for _ in range(100):
            lc.publish(T.CH_COMMAND, ok if valid else junk)
            lc.publish(T.CH_COMMAND_SIGNED, junk)
        n += 200
    print(f"flood ({'valid' if valid else 'junk'}): {n} messages in {seconds} s", flush=True)


def stop(url):
    lc = lcm.LCM(url)
    m = command("scenario", ["pid"])
    publish_and_wait(lc, T.CH_COMMAND, m.encode(), m.seq, "scenario pid")
    time.sleep(1.0)  # the floods start meanwhile
    m = command("estop")
    m.seq = 99999
    t0 = time.monotonic()
    a = cmd.send(lc, m, 3.0)  # as rrr-cmd sends a stop: again every 20 ms until it is answered
    if a is None:
        print("estop: no answer", flush=True)
        return 3
    print(f"estop: {'accepted' if a.accepted else 'refused: ' + a.reason} after "
          f"{1e3 * (time.monotonic() - t0):.1f} ms", flush=True)
    return 0


if __name__ == "__main__":
    url, role = sys.argv[1], sys.argv[2]
    sys.exit(stop(url) if role == "stop" else flood(url, role == "flood-valid", 2.0))
