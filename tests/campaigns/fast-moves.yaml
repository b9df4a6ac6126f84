# Faults around the fastest moves the drive allows (issue 30): min-jerk PD moves of 0.1 to 0.4 s
# from the PD start (0.36, 0.38, 0.2) to a target drawn near the PD target (0.45, 0.51, 0; at
# 0.1 s the drive's limits refuse much further), and a fault from the move's first tick to 0.7 s:
# during the move, and after it while the joints settle and reverse under the move's last large
# voltages (a counter that froze 10 ms after a 0.1 s move once cost 21 mm). A frozen counter or an
# open motor on one joint, 1.2 s runs. A seeded share: rrr-campaign fast-moves.yaml --count 3.
name: fast-moves
base: {scenario: pd, duration: 1.2, sensors: encoder, seed: "{run_seed}"}
grid:
  move: [0.1, 0.15, 0.2, 0.3, 0.4]
random:
  count: 100
  seed: 20261225
  x: [0.42, 0.47]
  y: [0.46, 0.54]
  phi: [-0.05, 0.1]
  xd: "{x:.3f},{y:.3f},{phi:.3f}"
  joint: [1, 3]
  t: [0.0005, 0.7]
  kind: {choice: [encoder-stuck, motor-open]}
  inject: "{kind}:{joint}@{t:.4f}"
