"""Numeric recursive Newton–Euler for general joint frames (any unit axis), numba-compiled.

Written in the joint frames J_i of :mod:`symdyn.numeric.joint_frames` (the frame right after
joint i's motion, in which joint i's unit axis a is fixed), with ^{J_{i-1}}T_{J_i} = K_i
X_i(q_i) = (R, p): R = R_K Rot(a, q), p = p_K (revolute) or R = R_K, p = p_K + R_K a q
(prismatic).  As Craig's recursion (ch. 6) with the axis a in place of z:

    revolute   w_i  = R^T w_{i-1} + a dq_i
               dw_i = R^T dw_{i-1} + (R^T w_{i-1}) x a dq_i + a ddq_i
    both       a_i  = R^T (a_{i-1} + dw_{i-1} x p + w_{i-1} x (w_{i-1} x p))
    prismatic  w_i = R^T w_{i-1}, dw_i = R^T dw_{i-1}, a_i += 2 w_i x a dq_i + a ddq_i
    F_i = m (a_i + dw_i x c + w_i x (w_i x c)),  N_i = I dw_i + w_i x I w_i
    f_i = R_{i+1} f_{i+1} + F_i,  n_i = N_i + R_{i+1} n_{i+1} + c x F_i + p_{i+1} x R_{i+1} f_{i+1}
    tau_i = a . n_i (revolute) or a . f_i (prismatic), + motor ddq + Fv dq + Fc sign(dq)

with c, I link i's centre of mass and inertia about it in J_i, and the base (J_0, the world
frame of gravity) accelerating at -g0.  It is checked against the DH recursion of
:mod:`symdyn.numeric.rnea` on DH robots and against Pinocchio on URDF robots.
"""
from __future__ import annotations

import numba
import numpy as np


@numba.njit(cache=True, inline="always")
def cross_into(u, v, out):
    out[0] = u[1] * v[2] - u[2] * v[1]
    out[1] = u[2] * v[0] - u[0] * v[2]
    out[2] = u[0] * v[1] - u[1] * v[0]


@numba.njit(cache=True, inline="always")
def rotate(rotation, v, out, transpose):
    """out = R v (or R^T v); out must not alias v."""
    for r in range(3):
        if transpose:
            out[r] = rotation[0, r] * v[0] + rotation[1, r] * v[1] + rotation[2, r] * v[2]
        else:
            out[r] = rotation[r, 0] * v[0] + rotation[r, 1] * v[1] + rotation[r, 2] * v[2]


@numba.njit(cache=True, inline="always")
def workspace(n, gravity):
    """The arrays of one recursion over n links: rotations (n + 1, 3, 3) and origins
    (n + 1, 3) of the link transforms, inertial forces and moments (n, 3), and w, dw (zero)
    and the acceleration of the base (-g0), each (3,)."""
    acceleration = np.empty(3)
    for r in range(3):
        acceleration[r] = -gravity[r]
    return (np.empty((n + 1, 3, 3)), np.zeros((n + 1, 3)), np.empty((n, 3)),
            np.empty((n, 3)), np.zeros(3), np.zeros(3), acceleration)


@numba.njit(cache=True, inline="always")
def backward_vectors():
    """The vectors of the backward (force) pass, each (3,): the force and moment that link
    i + 1 exerts on link i, in link i + 1's frame (zero beyond the last link), and scratch
    for the two rotated into link i's frame (``transmitted``, ``rotated``)."""
    return np.zeros(3), np.zeros(3), np.empty(3), np.empty(3)


@numba.njit(cache=True, inline="always")
def carried_motion(rotation, origin, omega, domega, acceleration, w, dw, t1, t2, t3):
    """The previous frame's motion carried into the next one, (R, p) the next frame in the
    previous: w = R^T w_prev, dw = R^T dw_prev (into ``w``, ``dw``) and, in place,
    a = R^T (a_prev + dw_prev x p + w_prev x (w_prev x p)); t1, t2, t3 are scratch (3,)."""
    cross_into(domega, origin, t1)
    cross_into(omega, origin, t2)
    cross_into(omega, t2, t3)
    for r in range(3):
        t1[r] = acceleration[r] + t1[r] + t3[r]
    rotate(rotation, t1, acceleration, True)
    rotate(rotation, omega, w, True)
    rotate(rotation, domega, dw, True)


@numba.njit(cache=True, inline="always")
def inertial_wrench(mass, com, inertia, omega, domega, acceleration, force, moment, t1, t2, t3):
    """A link's inertial force F = m (a + dw x c + w x (w x c)) and moment
    N = I dw + w x I w about its centre of mass (c, I in the link's frame, like w, dw and
    the frame origin's acceleration a), written into ``force`` and ``moment`` (3,); t1, t2,
    t3 are scratch (3,)."""
    cross_into(domega, com, t1)
    cross_into(omega, com, t2)
    cross_into(omega, t2, t3)
    for r in range(3):
        force[r] = mass * (acceleration[r] + t1[r] + t3[r])
    rotate(inertia, domega, t1, False)
    rotate(inertia, omega, t2, False)
    cross_into(omega, t2, t3)
    for r in range(3):
        moment[r] = t1[r] + t3[r]


@numba.njit(cache=True)
def _joint_transform(constant, axis, prismatic, q, rotation, origin):
    """R, p of ^{J_{i-1}}T_{J_i} = K X(q) into the given arrays."""
    if prismatic:
        for r in range(3):
            for c in range(3):
                rotation[r, c] = constant[r, c]
            origin[r] = constant[r, 3] + q * (constant[r, 0] * axis[0] + constant[r, 1] * axis[1]
                                              + constant[r, 2] * axis[2])
        return
    x, y, z = axis[0], axis[1], axis[2]
    s, v = np.sin(q), 1.0 - np.cos(q)
    turn = np.empty((3, 3))
    turn[0, 0] = 1.0 - v * (y * y + z * z)
    turn[1, 1] = 1.0 - v * (x * x + z * z)
    turn[2, 2] = 1.0 - v * (x * x + y * y)
    turn[0, 1] = v * x * y - s * z
    turn[1, 0] = v * x * y + s * z
    turn[0, 2] = v * x * z + s * y
    turn[2, 0] = v * x * z - s * y
    turn[1, 2] = v * y * z - s * x
    turn[2, 1] = v * y * z + s * x
    for r in range(3):
        for c in range(3):
            rotation[r, c] = (constant[r, 0] * turn[0, c] + constant[r, 1] * turn[1, c]
                              + constant[r, 2] * turn[2, c])
        origin[r] = constant[r, 3]


@numba.njit(cache=True)
def rnea_general_single(constant, axis, prismatic, mass, com, inertia, viscous, coulomb, motor,
                        gravity, q, dq, ddq, out):
    """tau of one state (see the module docstring); ``out`` (n,) is written."""
    n = q.shape[0]
    rotations, origins, forces, moments, omega, domega, acceleration = workspace(n, gravity)
    t1, t2, t3 = np.empty(3), np.empty(3), np.empty(3)
    w, dw = np.empty(3), np.empty(3)
    for i in range(n):
        _joint_transform(constant[i], axis[i], prismatic[i], q[i], rotations[i], origins[i])
        rotation, origin, a = rotations[i], origins[i], axis[i]
        carried_motion(rotation, origin, omega, domega, acceleration, w, dw, t1, t2, t3)
        if prismatic[i]:
            cross_into(w, a, t2)
            for r in range(3):
                acceleration[r] += 2.0 * t2[r] * dq[i] + a[r] * ddq[i]
        else:
            cross_into(w, a, t2)
            for r in range(3):
                dw[r] += t2[r] * dq[i] + a[r] * ddq[i]
                w[r] += a[r] * dq[i]
        for r in range(3):
            omega[r] = w[r]
            domega[r] = dw[r]
        inertial_wrench(mass[i], com[i], inertia[i], omega, domega, acceleration, forces[i],
                        moments[i], t1, t2, t3)
    force, moment, transmitted, rotated = backward_vectors()
    for i in range(n - 1, -1, -1):
        if i + 1 < n:
            rotate(rotations[i + 1], force, transmitted, False)
            rotate(rotations[i + 1], moment, rotated, False)
            cross_into(origins[i + 1], transmitted, t2)
        else:
            for r in range(3):
                transmitted[r] = 0.0
                rotated[r] = 0.0
                t2[r] = 0.0
        cross_into(com[i], forces[i], t1)
        for r in range(3):
            moment[r] = moments[i, r] + rotated[r] + t1[r] + t2[r]
            force[r] = transmitted[r] + forces[i, r]
        a = axis[i]
        if prismatic[i]:
            projected = force[0] * a[0] + force[1] * a[1] + force[2] * a[2]
        else:
            projected = moment[0] * a[0] + moment[1] * a[1] + moment[2] * a[2]
        out[i] = (projected + motor[i] * ddq[i] + viscous[i] * dq[i]
                  + coulomb[i] * np.sign(dq[i]))


@numba.njit(cache=True)
def rnea_general_batch(constant, axis, prismatic, mass, com, inertia, viscous, coulomb, motor,
                       gravity, q, dq, ddq, out):
    for k in range(q.shape[0]):
        rnea_general_single(constant, axis, prismatic, mass, com, inertia, viscous, coulomb,
                            motor, gravity, q[k], dq[k], ddq[k], out[k])
