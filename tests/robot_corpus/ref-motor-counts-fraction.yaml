# The paper's 3RRR robot (robots/paper.yaml) with what homing needs: end stops, an index once per
# motor turn, and the wiring. robots/README.md, "Referencing", documents each key.
name: paper-3rrr
base: [[0.0, 0.0], [1.2, 0.0], [0.6, 1.0392304845413263]]   # O1, O2, O3 [m]
platform:
  radius: 0.11547005383792516        # circumradius b = a / sqrt(3) [m]
  joint_angles: [3.6651914291880923, -0.5235987755982988, 1.5707963267948966]   # alpha_i [rad]
  mass: 0.978                        # [kg]
  inertia: 0.007                     # about its centre [kg m^2]
link1: {length: 0.581, mass: 2.072, inertia: 0.13}   # the same for the three legs
link2: {length: 0.620, mass: 0.750, inertia: 0.03}
drive: {gear_ratio: 10, rotor_inertia: 0.01, torque_constant: 3.0, back_emf_constant: 0.1, resistance: 3.0}
friction: {viscous: 0.0}             # [N m s/rad] on the revolute joints
gravity: 0.0                         # [m/s^2] along -y of the robot plane (horizontal: 0)
encoder: {counts_per_rev: 100000, counts_per_motor_rev: 10000.5}   # 10000 x gear_ratio 10
supply: 48.0                         # [V]
referencing:
  # each joint's end stops [rad], outside the paper's workspace (its scenarios pass theta 1.6 to 2.8,
  # -3.05 to -2.5 and -1.25 to -0.1); the home corner (1.5, -3.15, 0.0) assembles in the working
  # mode at (0.718, 0.592, 0.474)
  stops: [[1.5, 2.9], [-3.15, -2.4], [-1.35, 0.0]]
  home: [min, min, max]              # the stop each joint homes against
  index_angle: [1.7513, -2.9301, -0.2827]   # the first index met from the home stop [rad], measured once
  speed: [0.2, 0.1, 0.12]
wiring: {motor_sign: [1, 1, 1], encoder_sign: [1, 1, 1]}
