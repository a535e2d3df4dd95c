# SCARA (RRP) arm, standard DH as in Spong, Hutchinson & Vidyasagar, "Robot Modeling and
# Control" (2006), example 3.3.5 / table 3.3 (theta1, theta2 revolute, d3 prismatic).
# Source: geometry from the Adept Cobra s600 data sheet (inner link 325 mm, outer link 275 mm, base height
# 387 mm).  The inertial values are illustrative (solid aluminium-like links sized to that
# geometry, chosen for this file), not manufacturer data; the quill's product of inertia is
# there on purpose, to exercise the off-diagonal terms.
name: scara
convention: standard
gravity: [0, 0, -9.81]
links:
  - joint: revolute
    a: 0.325
    alpha: 0
    d: 0.387
    mass: 4.2
    com: [-0.16, 0, -0.02]
    inertia: {xx: 0.012, yy: 0.045, zz: 0.048, xy: 0, xz: 0.002, yz: 0}
    friction: {viscous: 0.6, coulomb: 0.9}
    motor: {inertia: 1.1e-4, gear_ratio: 80}
  - joint: revolute
    a: 0.275
    alpha: pi
    d: 0
    mass: 2.6
    com: [-0.13, 0, 0.01]
    inertia: {xx: 0.006, yy: 0.021, zz: 0.023, xy: 0.0004, xz: 0, yz: 0}
    friction: {viscous: 0.3, coulomb: 0.5}
    motor: {inertia: 6.5e-5, gear_ratio: 50}
  - joint: prismatic
    a: 0
    alpha: 0
    d: 0.05                        # offset of the quill added to q3
    theta: 0
    mass: 1.1
    com: [0, 0, -0.08]
    inertia: {xx: 0.0031, yy: 0.0030, zz: 0.0004, xy: 0.0001, xz: 0, yz: 0}
    friction: {viscous: 8.0, coulomb: 4.0}
