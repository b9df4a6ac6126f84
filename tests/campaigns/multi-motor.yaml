# Several faults at once (issue 30): two or three motors open at the same moment (what a lost
# bridge supply looks like), and two frozen counters (a harness pulled), at onsets from the first
# tick of the motion (0.5 ms) to near the end, both laws. Each grid line is one set of --inject
# flags sharing the drawn onset; every set meets the same draws.
name: multi-motor
base: {duration: 2, sensors: encoder, seed: "{run_seed}"}
grid:
  scenario: [pd, pid]
  inject:
    - ["motor-open:1@{t:.4f}", "motor-open:2@{t:.4f}"]
    - ["motor-open:1@{t:.4f}", "motor-open:3@{t:.4f}"]
    - ["motor-open:2@{t:.4f}", "motor-open:3@{t:.4f}"]
    - ["motor-open:1@{t:.4f}", "motor-open:2@{t:.4f}", "motor-open:3@{t:.4f}"]
    - ["encoder-stuck:1@{t:.4f}", "encoder-stuck:2@{t:.4f}"]
    - ["encoder-stuck:2@{t:.4f}", "encoder-stuck:3@{t:.4f}"]
random:
  count: 60
  seed: 20261225
  t: {log-uniform: [0.0005, 1.45]}  # onsets crowd the motion's first milliseconds
