# 10,000 PD runs (tools/README.md, "Campaigns"): a 10 x 10 grid of gains, each against the same
# 100 faults (a frozen counter or an open motor, on a random joint at a random time, with its own
# sensing seed), 3 s each. The heat map shows the worst extra deviation per gain pair: where in
# the gains the supervision holds the 5 mm bar.
#   rrr-campaign tools/campaigns/pd-gains.yaml -o build/campaigns/pd-gains
name: pd-gains
base: {scenario: pd, duration: 3, sensors: encoder, seed: "{run_seed}"}
grid:
  kp: [300, 500, 700, 950, 1200, 1500, 1800, 2200, 2600, 3000]
  kd: [70, 85, 100, 120, 140, 160, 180, 200, 225, 250]   # from the damping bound's 66.7 at kp 3000
random:
  count: 100
  seed: 2026
  joint: [1, 3]
  t: [0.05, 2.45]
  kind: {choice: [encoder-stuck, motor-open]}
  inject: "{kind}:{joint}@{t:.4f}"
