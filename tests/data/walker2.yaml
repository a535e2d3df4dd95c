# A 2-leg planar walker: a torso moving in the world's x-z plane (x, z, pitch: two
# prismatic and one revolute joint at the root, the first two massless) with two legs of a
# thigh and a shank each (hip and knee about y).  A kinematic tree written with `parent:`.
# Numbers are round values of a small (14 kg) walker, not a real robot's.
name: walker2
gravity: [0, 0, -9.81]
frames:
  - {name: torso, link: torso_pitch}
  - {name: left_foot, link: left_knee, xyz: [0, 0, -0.4]}
  - {name: right_foot, link: right_knee, xyz: [0, 0, -0.4]}
links:
  - {name: torso_x, body: slider_x, joint: prismatic, axis: [1, 0, 0], mass: 0}
  - {name: torso_z, body: slider_z, parent: torso_x, joint: prismatic, axis: [0, 0, 1], mass: 0}
  - name: torso_pitch
    body: torso
    parent: torso_z
    joint: revolute
    axis: [0, 1, 0]
    mass: 10
    com: [0, 0, 0.2]
    inertia: {xx: 0.3, yy: 0.3, zz: 0.1}
  - name: left_hip
    body: left_thigh
    parent: torso_pitch
    joint: revolute
    origin: {xyz: [0, 0.1, 0]}
    axis: [0, 1, 0]
    limits: {lower: -1.5, upper: 1.5}
    mass: 1.5
    com: [0, 0, -0.2]
    inertia: {xx: 0.02, yy: 0.02, zz: 0.002}
  - name: left_knee
    body: left_shank
    parent: left_hip
    joint: revolute
    origin: {xyz: [0, 0, -0.4]}
    axis: [0, 1, 0]
    limits: {lower: 0, upper: 2.5}
    mass: 0.5
    com: [0, 0, -0.2]
    inertia: {xx: 0.01, yy: 0.01, zz: 0.001}
  - name: right_hip
    body: right_thigh
    parent: torso_pitch
    joint: revolute
    origin: {xyz: [0, -0.1, 0]}
    axis: [0, 1, 0]
    limits: {lower: -1.5, upper: 1.5}
    mass: 1.5
    com: [0, 0, -0.2]
    inertia: {xx: 0.02, yy: 0.02, zz: 0.002}
  - name: right_knee
    body: right_shank
    parent: right_hip
    joint: revolute
    origin: {xyz: [0, 0, -0.4]}
    axis: [0, 1, 0]
    limits: {lower: 0, upper: 2.5}
    mass: 0.5
    com: [0, 0, -0.2]
    inertia: {xx: 0.01, yy: 0.01, zz: 0.001}
