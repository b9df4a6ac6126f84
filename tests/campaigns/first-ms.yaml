# Fault onsets from the first tick of a motion (issue 30): the PD step and the PID circle start at
# t = 0, and a fault in their first 100 ms, from 0.5 ms on (the first tick reads at 0, a fault at
# 0.5 ms is in the second reading), meets the supervision with the least history. Single faults of
# every kind, drawn as supervision.yaml draws them, both laws, 1 s runs (the fault is caught or
# costs its deviation well within that). A seeded share: rrr-campaign first-ms.yaml --count 20.
name: first-ms
base: {duration: 1, sensors: encoder, seed: "{run_seed}"}
grid: {scenario: [pd, pid]}
random:
  count: 400
  seed: 20261224
  joint: [1, 3]
  t: [0.0005, 0.1]
  size: {log-uniform: [1, 10000]}    # encoder-glitch's N: a jump of N encoder counts
  sign: {choice: ["", "-"]}
  sigma: {log-uniform: [1, 3000]}    # encoder-noise's SIGMA: the standard deviation in counts (1 count: 62.8 urad)
  ms: [1.1, 21.1]                    # overrun's MS: milliseconds late
  fault:
    choice:
      - "encoder-stuck:{joint}@{t:.4f}"
      - "encoder-glitch={sign}{size:.0f}:{joint}@{t:.4f}"
      - "encoder-noise={sigma:.1f}:{joint}@{t:.4f}"
      - "motor-open:{joint}@{t:.4f}"
      - "sink-fail:{joint}@{t:.4f}"
      - "overrun={ms:.2f}:1@{t:.4f}"
  inject: "{fault}"
