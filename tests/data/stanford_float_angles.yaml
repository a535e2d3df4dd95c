# A Stanford-arm-like robot (geometry of the Stanford arm in standard DH: two revolute joints,
# a prismatic one, a spherical wrist) with its angles written as floats, as a converter writes
# them; the inertial values are illustrative, not published data.  Used by tests/test_latex.py.
name: stanford
convention: standard
gravity: [0, 0, -9.81]
links:
  - {joint: revolute, a: 0, alpha: -1.5707963267948966, d: 0.412, mass: 9.29, com: [0, 0.0175, -0.1105], inertia: {xx: 0.276, yy: 0.255, zz: 0.071, xy: 0, xz: 0, yz: 0}}
  - {joint: revolute, a: 0, alpha: 1.5707963267948966, d: 0.154, mass: 5.01, com: [0, -1.054, 0], inertia: {xx: 0.108, yy: 0.018, zz: 0.100, xy: 0, xz: 0, yz: 0}}
  - {joint: prismatic, a: 0.0203, alpha: 0, d: 0, theta: -1.5707963267948966, mass: 4.25, com: [0, 0, -6.447], inertia: {xx: 2.51, yy: 2.51, zz: 0.006, xy: 0, xz: 0, yz: 0}}
  - {joint: revolute, a: 0, alpha: -1.5707963267948966, d: 0, mass: 1.08, com: [0, 0.092, -0.054], inertia: {xx: 0.002, yy: 0.001, zz: 0.001, xy: 0, xz: 0, yz: 0}}
  - {joint: revolute, a: 0, alpha: 1.5707963267948966, d: 0, mass: 0.630, com: [0, 0, 0.566], inertia: {xx: 0.003, yy: 0.003, zz: 0.0004, xy: 0, xz: 0, yz: 0}}
  - {joint: revolute, a: 0, alpha: 0, d: 0.263, mass: 0.51, com: [0, 0, 1.554], inertia: {xx: 0.013, yy: 0.013, zz: 0.0003, xy: 0, xz: 0, yz: 0}}
