# Rotors of example-robot-data's hextilt_flying_arm_5 (hextilt_description/urdf/).
# PLACEHOLDER rotor data, not identified: example-robot-data 6.0's URDF has no rotor
# links (only the base, the arm links and the gripper), and no thrust or drag
# coefficients ship with it; the geometry and the coefficients below are plausible
# made-up values for a worked example. Replace them with your airframe's.
# Read with: symdyn emit <the URDF> --floating --rotors <this file>
# (symdyn.io.rotor_file; spin +1 = counter-clockwise about the axis; thrust
# k_f u^2 along the axis, drag moment -spin k_m u^2 about it; u in rad/s).
# Geometry: six rotors at 60 degree spacing, 0.24 m from the base origin, 0.03 m
# above it, each axis tilted 20 degrees about its arm (alternating sign, hence
# 'hextilt'), spins alternating.  Exact expressions, so that the symmetric sums
# cancel exactly (s = sin(pi/9), c = cos(pi/9): a 20 degree tilt).
thrust_coefficient: 5.84e-6
drag_coefficient: 3.504e-7
rotors:
  - {name: rotor1, link: hextilt__base_link, xyz: ["0.24", "0", 0.03], axis: ["0", "-sin(pi/9)", "cos(pi/9)"], spin: 1}
  - {name: rotor2, link: hextilt__base_link, xyz: ["0.12", "0.12*sqrt(3)", 0.03], axis: ["-sqrt(3)/2*sin(pi/9)", "sin(pi/9)/2", "cos(pi/9)"], spin: -1}
  - {name: rotor3, link: hextilt__base_link, xyz: ["-0.12", "0.12*sqrt(3)", 0.03], axis: ["sqrt(3)/2*sin(pi/9)", "sin(pi/9)/2", "cos(pi/9)"], spin: 1}
  - {name: rotor4, link: hextilt__base_link, xyz: ["-0.24", "0", 0.03], axis: ["0", "-sin(pi/9)", "cos(pi/9)"], spin: -1}
  - {name: rotor5, link: hextilt__base_link, xyz: ["-0.12", "-0.12*sqrt(3)", 0.03], axis: ["-sqrt(3)/2*sin(pi/9)", "sin(pi/9)/2", "cos(pi/9)"], spin: 1}
  - {name: rotor6, link: hextilt__base_link, xyz: ["0.12", "-0.12*sqrt(3)", 0.03], axis: ["sqrt(3)/2*sin(pi/9)", "sin(pi/9)/2", "cos(pi/9)"], spin: -1}
