"""The client side of test_bench_verifies_and_answers: an ARM with an all-zero tag, then 200
signed commands, each waited for. Prints one line per case and the count of answers."""
import sys
import time

import lcm

from rrr_tools import cmd
from rrr_tools import types as T
from auth_client import command, publish_and_wait


def main():
    url, key_path = sys.argv[1:3]
    key = cmd.load_key(key_path)
    lc = lcm.LCM(url)
    m = command("arm")
    s = cmd.sign(m, key)
    s.tag = bytes(32)  # all zeros
    publish_and_wait(lc, T.CH_COMMAND_SIGNED, s.encode(), m.seq, "zero-tag arm")
    m = command("arm")
    publish_and_wait(lc, T.CH_COMMAND, m.encode(), m.seq, "unsigned arm")
    answered = 0
    for k in range(200):
        m = command("disarm" if k % 2 else "arm")
        a = cmd.send(lc, m, 1.0, key=key)
        answered += a is not None
        if answered < k - 2:  # the bench is not answering: stop waiting
            break
    print(f"signed commands answered: {answered} of 200", flush=True)
    time.sleep(0.2)


if __name__ == "__main__":
    main()
