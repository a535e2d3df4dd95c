# Universal Robots UR5 (CB-series), standard DH.
# Source: DH table, link masses and centres of mass from Universal Robots, "DH parameters for
# calculations of kinematics and dynamics" (support article, UR5 column).
# UR publishes no inertia tensors.  Each link is modelled here as a solid cylinder of radius
# 0.06 m (the approximation of ROS-Industrial's ur_description, "cylinder_inertial"), with
# its axis along the link (x for the two long links, z otherwise) and its length from the DH
# table; the formulas are written out below: I_axis = m r^2 / 2, I_perp = m (3 r^2 + L^2) / 12.
name: ur5
convention: standard
gravity: [0, 0, -9.81]
links:
  - joint: revolute
    a: 0
    alpha: pi/2
    d: 0.089159
    mass: 3.7
    com: [0, -0.02561, 0.00193]
    inertia: {xx: 3.7*(3*0.06**2 + 0.15**2)/12, yy: 3.7*(3*0.06**2 + 0.15**2)/12, zz: 3.7*0.06**2/2}
  - joint: revolute
    a: -0.425
    alpha: 0
    d: 0
    mass: 8.393
    com: [0.2125, 0, 0.11336]
    inertia: {xx: 8.393*0.06**2/2, yy: 8.393*(3*0.06**2 + 0.425**2)/12, zz: 8.393*(3*0.06**2 + 0.425**2)/12}
  - joint: revolute
    a: -0.39225
    alpha: 0
    d: 0
    mass: 2.275
    com: [0.15, 0, 0.0265]
    inertia: {xx: 2.275*0.06**2/2, yy: 2.275*(3*0.06**2 + 0.39225**2)/12, zz: 2.275*(3*0.06**2 + 0.39225**2)/12}
  - joint: revolute
    a: 0
    alpha: pi/2
    d: 0.10915
    mass: 1.219
    com: [0, -0.0018, 0.01634]
    inertia: {xx: 1.219*(3*0.06**2 + 0.12**2)/12, yy: 1.219*(3*0.06**2 + 0.12**2)/12, zz: 1.219*0.06**2/2}
  - joint: revolute
    a: 0
    alpha: -pi/2
    d: 0.09465
    mass: 1.219
    com: [0, 0.0018, 0.01634]
    inertia: {xx: 1.219*(3*0.06**2 + 0.12**2)/12, yy: 1.219*(3*0.06**2 + 0.12**2)/12, zz: 1.219*0.06**2/2}
  - joint: revolute
    a: 0
    alpha: 0
    d: 0.0823
    mass: 0.1879
    com: [0, 0, -0.001159]
    inertia: {xx: 0.1879*(3*0.06**2 + 0.0823**2)/12, yy: 0.1879*(3*0.06**2 + 0.0823**2)/12, zz: 0.1879*0.06**2/2}
