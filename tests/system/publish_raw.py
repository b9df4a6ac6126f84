"""Publish a malformed command for the round-trip test and print its answer:
'unknown' (a valid message with type 42) or 'truncated' (half of a valid message)."""
import select
import sys
import time

import lcm

from rrr_tools import types as T


def main():
    url, what = sys.argv[1], sys.argv[2]
    m = T.command_t()
    m.seq = 4242
    m.type = 42
    m.pose, m.kp, m.kd, m.ki, m.circle = [0.0] * 3, [0.0] * 3, [0.0] * 3, [0.0] * 3, [0.0] * 4
    m.scenario = ""
    data = m.encode()
    if what == "truncated":
        data = data[: len(data) // 2]
    lc = lcm.LCM(url)
    got = []
    lc.subscribe(T.CH_ACK, lambda ch, d: got.append(T.command_ack_t.decode(d)))
    lc.publish(T.CH_COMMAND, data)
    end = time.monotonic() + 2
    while not got and time.monotonic() < end:
        if select.select([lc.fileno()], [], [], 0.1)[0]:
            lc.handle()
    if not got:
        print(f"raw {what}: no answer")
        return 3
    a = got[0]
    print(f"raw {what}: {'accepted' if a.accepted else 'refused: ' + a.reason}")
    return 0 if a.accepted else 1


if __name__ == "__main__":
    sys.exit(main())
