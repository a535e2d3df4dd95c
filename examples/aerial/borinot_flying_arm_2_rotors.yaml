# Rotors of example-robot-data's borinot_flying_arm_2 (borinot_description/urdf/).
# PLACEHOLDER rotor data, not identified: example-robot-data 6.0's URDF has no rotor
# links (only the base, the arm links and the gripper), and no thrust or drag
# coefficients ship with it; the geometry and the coefficients below are plausible
# made-up values for a worked example. Replace them with your airframe's.
# Read with: symdyn emit <the URDF> --floating --rotors <this file>
# (symdyn.io.rotor_file; spin +1 = counter-clockwise about the axis; thrust
# k_f u^2 along the axis, drag moment -spin k_m u^2 about it; u in rad/s).
# Geometry: four rotors in an x configuration, 0.25 m from the base origin, 0.05 m
# above it, axes along base z, spins alternating.
thrust_coefficient: 1.1e-5
drag_coefficient: 1.9e-7
rotors:
  - {name: rotor1, link: borinot__base_link, xyz: ["0.125*sqrt(2)", "0.125*sqrt(2)", 0.05], axis: [0, 0, 1], spin: 1}
  - {name: rotor2, link: borinot__base_link, xyz: ["-0.125*sqrt(2)", "0.125*sqrt(2)", 0.05], axis: [0, 0, 1], spin: -1}
  - {name: rotor3, link: borinot__base_link, xyz: ["-0.125*sqrt(2)", "-0.125*sqrt(2)", 0.05], axis: [0, 0, 1], spin: 1}
  - {name: rotor4, link: borinot__base_link, xyz: ["0.125*sqrt(2)", "-0.125*sqrt(2)", 0.05], axis: [0, 0, 1], spin: -1}
