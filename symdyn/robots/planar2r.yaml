# Planar two-link revolute arm with every parameter symbolic: the textbook golden case.
# Source: M. W. Spong, S. Hutchinson, M. Vidyasagar, "Robot Modeling and Control", Wiley 2006,
# section 7.4.1 ("Two-Link Revolute Planar Arm"), figure 7.8: link lengths l1, l2, distances
# lc1, lc2 from each joint to the link's centre of mass, masses m1, m2, moments of inertia
# I1, I2 about the COM (axis out of the page), gravity g along -y of the base frame.
name: planar2r
convention: standard
gravity: [0, -g, 0]
links:
  - joint: revolute
    a: l1
    alpha: 0
    d: 0
    mass: m1
    com: [lc1 - l1, 0, 0]          # frame 1 sits at the end of link 1
    inertia: {xx: 0, yy: I1, zz: I1, xy: 0, xz: 0, yz: 0}   # slender link along x
  - joint: revolute
    a: l2
    alpha: 0
    d: 0
    mass: m2
    com: [lc2 - l2, 0, 0]
    inertia: {xx: 0, yy: I2, zz: I2, xy: 0, xz: 0, yz: 0}
