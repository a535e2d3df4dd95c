# Universal Robots UR5 (CB-series) from its URDF: general joint frames (origin, then the
# motion about the joint axis), not a DH table.
# Source: ros-industrial/universal_robot, kinetic-devel, ur_description/urdf/ur5_robot.urdf
# (the xacro output, as shipped in example-robot-data 6.0.0 and vendored in
# tests/data/urdf/); licence: BSD (ur_description).  Masses and centres of mass are UR's
# published values; the inertia tensors are ur_description's cylinder approximations.
# Made by `symdyn convert tests/data/urdf/ur5_robot.urdf --tip tool0 --name ur5_urdf`
# (a test checks that this file and the URDF give the same robot): the chain base_link ->
# tool0, fixed joints merged, the tool frame tool0, every URDF link kept as a named frame.
# The URDF's angles 1.57079632679 are within 1e-9 of pi/2 and made exact (docs/DESIGN.md).
# Joint damping and friction are 0 in the URDF.
name: ur5_urdf
gravity: [0, 0, -9.81]
tool: {xyz: [0, 0.0823, 0], rpy: [-pi/2, 0, 0]}
frames:
  - {name: base, link: 0, xyz: [0, 0, 0], rpy: [0, 0, pi]}
  - {name: base_link, link: 0, xyz: [0, 0, 0], rpy: [0, 0, 0]}
  - {name: world, link: 0, xyz: [0, 0, 0], rpy: [0, 0, 0]}
  - {name: shoulder_link, link: 1, xyz: [0, 0, 0], rpy: [0, 0, 0]}
  - {name: upper_arm_link, link: 2, xyz: [0, 0, 0], rpy: [0, 0, 0]}
  - {name: forearm_link, link: 3, xyz: [0, 0, 0], rpy: [0, 0, 0]}
  - {name: wrist_1_link, link: 4, xyz: [0, 0, 0], rpy: [0, 0, 0]}
  - {name: wrist_2_link, link: 5, xyz: [0, 0, 0], rpy: [0, 0, 0]}
  - {name: ee_link, link: 6, xyz: [0, 0.0823, 0], rpy: [0, 0, pi/2]}
  - {name: tool0, link: 6, xyz: [0, 0.0823, 0], rpy: [-pi/2, 0, 0]}
  - {name: wrist_3_link, link: 6, xyz: [0, 0, 0], rpy: [0, 0, 0]}
links:
  - name: shoulder_pan_joint
    joint: revolute
    origin: {xyz: [0, 0, 0.089159], rpy: [0, 0, 0]}
    axis: [0, 0, 1]
    mass: 3.7
    com: [0, 0, 0]
    inertia: {xx: 0.010267495893, yy: 0.010267495893, zz: 0.00666, xy: 0, xz: 0, yz: 0}
    limits: {lower: -6.28318530718, upper: 6.28318530718, velocity: 3.15, effort: 150.0}
  - name: shoulder_lift_joint
    joint: revolute
    origin: {xyz: [0, 0.13585, 0], rpy: [0, pi/2, 0]}
    axis: [0, 1, 0]
    mass: 8.393
    com: [0, 0, 0.28]
    inertia: {xx: 0.22689067591, yy: 0.22689067591, zz: 0.0151074, xy: 0, xz: 0, yz: 0}
    limits: {lower: -6.28318530718, upper: 6.28318530718, velocity: 3.15, effort: 150.0}
  - name: elbow_joint
    joint: revolute
    origin: {xyz: [0, -0.1197, 0.425], rpy: [0, 0, 0]}
    axis: [0, 1, 0]
    mass: 2.275
    com: [0, 0, 0.25]
    inertia: {xx: 0.049443313556, yy: 0.049443313556, zz: 0.004095, xy: 0, xz: 0, yz: 0}
    limits: {lower: -3.14159265359, upper: 3.14159265359, velocity: 3.15, effort: 150.0}
  - name: wrist_1_joint
    joint: revolute
    origin: {xyz: [0, 0, 0.39225], rpy: [0, pi/2, 0]}
    axis: [0, 1, 0]
    mass: 1.219
    com: [0, 0, 0]
    inertia: {xx: 0.111172755531, yy: 0.111172755531, zz: 0.21942, xy: 0, xz: 0, yz: 0}
    limits: {lower: -6.28318530718, upper: 6.28318530718, velocity: 3.2, effort: 28.0}
  - name: wrist_2_joint
    joint: revolute
    origin: {xyz: [0, 0.093, 0], rpy: [0, 0, 0]}
    axis: [0, 0, 1]
    mass: 1.219
    com: [0, 0, 0]
    inertia: {xx: 0.111172755531, yy: 0.111172755531, zz: 0.21942, xy: 0, xz: 0, yz: 0}
    limits: {lower: -6.28318530718, upper: 6.28318530718, velocity: 3.2, effort: 28.0}
  - name: wrist_3_joint
    joint: revolute
    origin: {xyz: [0, 0, 0.09465], rpy: [0, 0, 0]}
    axis: [0, 1, 0]
    mass: 0.1879
    com: [0, 0, 0]
    inertia: {xx: 0.0171364731454, yy: 0.0171364731454, zz: 0.033822, xy: 0, xz: 0, yz: 0}
    limits: {lower: -6.28318530718, upper: 6.28318530718, velocity: 3.2, effort: 28.0}
