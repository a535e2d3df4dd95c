# Bitcraze Crazyflie 2.0 nano quadrotor, x configuration.
# Source: J. Förster, "System Identification of the Crazyflie 2.0 Nano Quadrocopter",
# bachelor thesis, ETH Zürich, 2015: mass 0.027 kg and the inertia tensor below
# (J_xx .. J_yz, kg m^2); thrust and drag coefficients kF = 3.16e-10 N/rpm^2 and
# kM = 7.94e-12 N m/rpm^2 from the same identification (as used with these values in the
# cf2x model of gym-pybullet-drones), converted here to rad/s by (60 / (2 pi))^2.
# Arm length 0.046 m, centre to motor (Bitcraze's published dimensions).  Rotors spin in alternating directions.
kind: quadrotor
name: crazyflie_x
mass: 0.027
inertia: {xx: 16.571710e-6, yy: 16.655602e-6, zz: 29.261652e-6, xy: 0.830806e-6, xz: 0.718277e-6, yz: 1.800197e-6}
arm_length: 0.046
thrust_coefficient: 3.16e-10 * (60 / (2*pi))**2
drag_coefficient: 7.94e-12 * (60 / (2*pi))**2
configuration: x
rotor_directions: [1, -1, 1, -1]
gravity: 9.81
