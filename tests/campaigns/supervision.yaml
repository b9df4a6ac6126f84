# The supervision's fault campaign at the system level, as rrr-campaign runs it in make test
# (tests/system/test_campaign.py asserts the 5 mm bar of docs/safety.md on every
# run): both laws, each against the same 120 draws of a single fault (kind, joint, onset, size)
# and a seed of the sensing noise per draw.
name: supervision
base: {duration: 2, sensors: encoder, seed: "{run_seed}"}
grid: {scenario: [pd, pid]}
random:
  count: 120
  seed: 20261217
  joint: [1, 3]
  t: [0.05, 1.45]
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
