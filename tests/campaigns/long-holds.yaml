# Long holds (issue 30): the PD holds its target for 40 s and 120 s, and a fault starts anywhere
# in the hold, from 1 s (the step settled) to 39 s; a frozen counter at rest is the case that once
# went uncaught and drifted 280 mm (--xd 0.30,0.45,0.1 --inject encoder-stuck:2@6.205, 300 s), so
# that target is one of the two held. Single faults of the kinds a resting robot can meet.
name: long-holds
base: {scenario: pd, sensors: encoder, seed: "{run_seed}"}
grid:
  duration: [40, 120]
  xd: [[0.45, 0.51, 0], [0.30, 0.45, 0.1]]
random:
  count: 50
  seed: 20261226
  joint: [1, 3]
  t: [1.0, 39.0]
  size: {log-uniform: [1, 10000]}
  sign: {choice: ["", "-"]}
  fault:
    choice:
      - "encoder-stuck:{joint}@{t:.4f}"
      - "encoder-glitch={sign}{size:.0f}:{joint}@{t:.4f}"
      - "motor-open:{joint}@{t:.4f}"
      - "sink-fail:{joint}@{t:.4f}"
  inject: "{fault}"
