# The "SymPyBotics workload" of issue 6: the Puma 560's geometry as numbers (standard DH,
# from symdyn/robots/puma560.yaml: Armstrong, Khatib & Burdick 1986 via Corke's toolbox) and
# every dynamic parameter of every link as a symbol, 13 per link, in SymPyBotics' linear
# parametrisation: the inertia tensor about the link frame's origin (XX .. YZ), the first
# moment m c (MX, MY, MZ), the mass M, viscous and Coulomb friction (FV, FC) and the rotor
# inertia IA.  symdyn's file takes the COM and the inertia about the COM, so they are
# written in terms of those symbols (c = MX/M, I_c = I_o - M (c^T c 1 - c c^T)); the
# parallel-axis theorem then gives back exactly XX .. YZ and MX .. MZ, and every torque is
# linear in the 78 parameters.
name: puma560_symbolic_inertia
convention: standard
gravity: [0, 0, -9.81]
links:
  - joint: revolute
    a: 0
    alpha: pi/2
    d: 0
    mass: M1
    com: [MX1/M1, MY1/M1, MZ1/M1]
    inertia:
      xx: XX1 - (MY1**2 + MZ1**2)/M1
      yy: YY1 - (MX1**2 + MZ1**2)/M1
      zz: ZZ1 - (MX1**2 + MY1**2)/M1
      xy: XY1 + MX1*MY1/M1
      xz: XZ1 + MX1*MZ1/M1
      yz: YZ1 + MY1*MZ1/M1
    friction: {viscous: FV1, coulomb: FC1}
    motor: {inertia: IA1, gear_ratio: -62.6111}
  - joint: revolute
    a: 0.4318
    alpha: 0
    d: 0
    mass: M2
    com: [MX2/M2, MY2/M2, MZ2/M2]
    inertia:
      xx: XX2 - (MY2**2 + MZ2**2)/M2
      yy: YY2 - (MX2**2 + MZ2**2)/M2
      zz: ZZ2 - (MX2**2 + MY2**2)/M2
      xy: XY2 + MX2*MY2/M2
      xz: XZ2 + MX2*MZ2/M2
      yz: YZ2 + MY2*MZ2/M2
    friction: {viscous: FV2, coulomb: FC2}
    motor: {inertia: IA2, gear_ratio: 107.815}
  - joint: revolute
    a: 0.0203
    alpha: -pi/2
    d: 0.15005
    mass: M3
    com: [MX3/M3, MY3/M3, MZ3/M3]
    inertia:
      xx: XX3 - (MY3**2 + MZ3**2)/M3
      yy: YY3 - (MX3**2 + MZ3**2)/M3
      zz: ZZ3 - (MX3**2 + MY3**2)/M3
      xy: XY3 + MX3*MY3/M3
      xz: XZ3 + MX3*MZ3/M3
      yz: YZ3 + MY3*MZ3/M3
    friction: {viscous: FV3, coulomb: FC3}
    motor: {inertia: IA3, gear_ratio: -53.7063}
  - joint: revolute
    a: 0
    alpha: pi/2
    d: 0.4318
    mass: M4
    com: [MX4/M4, MY4/M4, MZ4/M4]
    inertia:
      xx: XX4 - (MY4**2 + MZ4**2)/M4
      yy: YY4 - (MX4**2 + MZ4**2)/M4
      zz: ZZ4 - (MX4**2 + MY4**2)/M4
      xy: XY4 + MX4*MY4/M4
      xz: XZ4 + MX4*MZ4/M4
      yz: YZ4 + MY4*MZ4/M4
    friction: {viscous: FV4, coulomb: FC4}
    motor: {inertia: IA4, gear_ratio: 76.0364}
  - joint: revolute
    a: 0
    alpha: -pi/2
    d: 0
    mass: M5
    com: [MX5/M5, MY5/M5, MZ5/M5]
    inertia:
      xx: XX5 - (MY5**2 + MZ5**2)/M5
      yy: YY5 - (MX5**2 + MZ5**2)/M5
      zz: ZZ5 - (MX5**2 + MY5**2)/M5
      xy: XY5 + MX5*MY5/M5
      xz: XZ5 + MX5*MZ5/M5
      yz: YZ5 + MY5*MZ5/M5
    friction: {viscous: FV5, coulomb: FC5}
    motor: {inertia: IA5, gear_ratio: 71.923}
  - joint: revolute
    a: 0
    alpha: 0
    d: 0
    mass: M6
    com: [MX6/M6, MY6/M6, MZ6/M6]
    inertia:
      xx: XX6 - (MY6**2 + MZ6**2)/M6
      yy: YY6 - (MX6**2 + MZ6**2)/M6
      zz: ZZ6 - (MX6**2 + MY6**2)/M6
      xy: XY6 + MX6*MY6/M6
      xz: XZ6 + MX6*MZ6/M6
      yz: YZ6 + MY6*MZ6/M6
    friction: {viscous: FV6, coulomb: FC6}
    motor: {inertia: IA6, gear_ratio: 76.686}
