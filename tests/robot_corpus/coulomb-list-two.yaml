# The paper's 3RRR robot (Section 4.1): L = 1.2 m between base joints, a = 0.2 m platform side.
# The default everywhere; robots/README.md documents each key.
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
friction: {viscous: 0.0, coulomb: [0.5, 0.3]}             # [N m s/rad] on the revolute joints
gravity: 0.0                         # [m/s^2] along -y of the robot plane (horizontal: 0)
encoder: {counts_per_rev: 100000}
supply: 48.0                         # [V]
