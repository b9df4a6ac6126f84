# 12 PD runs, a small campaign to try rrr-campaign in seconds (tools/README.md, "Campaigns"):
# a 2 x 2 grid of gains, each against the same 3 faults (a frozen counter or an open motor on a
# random joint at a random time), 1 s each. pd-gains.yaml is the same design at 10,000 runs.
#   rrr-campaign tools/campaigns/pd-small.yaml -o build/campaigns/pd-small --sim build/rrr-sim
name: pd-small
base: {scenario: pd, duration: 1, sensors: encoder, seed: "{run_seed}"}
grid:
  kp: [500, 950]
  kd: [60, 120]
random:
  count: 3
  seed: 2026
  joint: [1, 3]
  t: [0.05, 0.8]
  kind: {choice: [encoder-stuck, motor-open]}
  inject: "{kind}:{joint}@{t:.4f}"
