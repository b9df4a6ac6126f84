"""The client side of test_auth: sends each case and prints its answer."""
import argparse
import sys
import time

import lcm

from rrr_tools import cmd
from rrr_tools import types as T


def command(kind, values=(), seq=[100]):
    seq[0] += 1
    ns = argparse.Namespace(command=kind, values=list(values), seq=seq[0], time=0.5)
    return cmd.build(ns)


def publish_and_wait(lc, channel, data, seq, label):
    got = []
    sub = lc.subscribe(T.CH_ACK, lambda ch, d: got.append(T.command_ack_t.decode(d)))
    lc.publish(channel, data)
    end = time.monotonic() + 2
    while not any(a.seq == seq for a in got) and time.monotonic() < end:
        lc.handle_timeout(100)
    lc.unsubscribe(sub)
    a = [a for a in got if a.seq == seq]
    print(f"{label}: " + (("accepted" if a[0].accepted else "refused: " + a[0].reason) if a else "no answer"),
          flush=True)


def main():
    url, key_path, wrong_path = sys.argv[1:4]
    key, wrong = cmd.load_key(key_path), cmd.load_key(wrong_path)
    lc = lcm.LCM(url)
    m = command("arm")
    publish_and_wait(lc, T.CH_COMMAND, m.encode(), m.seq, "unsigned arm")
    m = command("arm")
    publish_and_wait(lc, T.CH_COMMAND_SIGNED, cmd.sign(m, wrong).encode(), m.seq, "wrong-key arm")
    m = command("arm")
    signed = cmd.sign(m, key).encode()
    publish_and_wait(lc, T.CH_COMMAND_SIGNED, signed, m.seq, "signed arm")
    publish_and_wait(lc, T.CH_COMMAND_SIGNED, signed, m.seq, "replayed arm")
    m = command("setpoint", ["0.40", "0.45", "0"])
    old = cmd.sign(m, key, counter=int((time.time() - 3600) * 1e6)).encode()  # an hour old
    publish_and_wait(lc, T.CH_COMMAND_SIGNED, old, m.seq, "old-counter setpoint")
    m = command("setpoint", ["0.40", "0.45", "0"])
    publish_and_wait(lc, T.CH_COMMAND_SIGNED, cmd.sign(m, key).encode(), m.seq, "signed setpoint")
    m = command("setpoint", ["0.41", "0.45", "0"])
    future = cmd.sign(m, key, counter=int((time.time() + 3600) * 1e6)).encode()  # an hour ahead
    publish_and_wait(lc, T.CH_COMMAND_SIGNED, future, m.seq, "future-counter setpoint")
    cmd._last_counter[0] = 0  # the sender's clock is right: its next counter is now, not the future
    m = command("setpoint", ["0.40", "0.46", "0"])
    publish_and_wait(lc, T.CH_COMMAND_SIGNED, cmd.sign(m, key).encode(), m.seq, "signed setpoint after it")
    time.sleep(1.0)
    m = command("stop")
    publish_and_wait(lc, T.CH_COMMAND, m.encode(), m.seq, "unsigned stop")
    m = command("arm")
    publish_and_wait(lc, T.CH_COMMAND_SIGNED, cmd.sign(m, key).encode(), m.seq, "signed arm again")
    m = command("stop")
    stop = cmd.sign(m, key).encode()
    publish_and_wait(lc, T.CH_COMMAND_SIGNED, stop, m.seq, "signed stop")
    m = command("arm")
    publish_and_wait(lc, T.CH_COMMAND_SIGNED, cmd.sign(m, key).encode(), m.seq, "signed arm once more")
    publish_and_wait(lc, T.CH_COMMAND_SIGNED, stop, m.seq - 1, "replayed stop")
    m = command("estop")
    publish_and_wait(lc, T.CH_COMMAND_SIGNED, cmd.sign(m, wrong).encode(), m.seq, "wrong-key estop")


if __name__ == "__main__":
    main()
