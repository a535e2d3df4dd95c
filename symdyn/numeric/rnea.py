"""Numeric recursive Newton–Euler in link-frame coordinates: the reference implementation.

It is written independently of the symbolic derivations (link-local frames, as in Luh,
Walker & Paul for the standard convention and Craig ch. 6 for the modified one) so that it
can check them, and it is what the generated code is benchmarked against.

Standard DH, quantities of link i in frame i, R_i = rotation of ^{i-1}A_i,
p*_i = R_i^T (origin of frame i in frame i-1), z = [0, 0, 1]:
    w_i  = R_i^T (w_{i-1} + z dq_i)                                         (revolute)
    dw_i = R_i^T (dw_{i-1} + z ddq_i + w_{i-1} x z dq_i)
    a_i  = R_i^T a_{i-1} + dw_i x p*_i + w_i x (w_i x p*_i)
    (prismatic: w_i = R_i^T w_{i-1}, dw_i = R_i^T dw_{i-1},
     a_i = R_i^T (a_{i-1} + z ddq_i) + dw_i x p*_i + 2 w_i x R_i^T z dq_i + w_i x (w_i x p*_i))
    n_i  = R_{i+1} n_{i+1} + p*_i x R_{i+1} f_{i+1} + (p*_i + r_i) x F_i + N_i,
    tau_i = n_i . R_i^T z   (or f_i . R_i^T z for a prismatic joint)
Modified DH (Craig 6.45-6.53) with p_i the origin of frame i in frame i-1.
Gravity enters as a base acceleration -g0.  Motor inertia and friction are added:
tau_i += motor_inertia_i gear_ratio_i^2 ddq_i + Fv_i dq_i + Fc_i sign(dq_i).
A robot with general joint frames (any axis) or a base transform is run by the recursion of
:mod:`symdyn.numeric.rnea_general` instead, in joint frames (:mod:`symdyn.numeric.joint_frames`).
"""
from __future__ import annotations

from dataclasses import dataclass, replace
from functools import lru_cache

import numba
import numpy as np

from ..errors import InputShapeError
from ..model.mimic import coupling
from .joint_frames import JointFrames, joint_frames, numeric_value
from .rnea_general import (backward_vectors, carried_motion, cross_into, inertial_wrench,
                           rnea_general_batch, rnea_general_single, rotate, workspace)


@dataclass(frozen=True)
class NumericRobot:
    """Numeric arrays of a robot with no free parameters (shapes for n joints)."""

    modified: bool
    prismatic: np.ndarray      # (n,) bool
    a: np.ndarray              # (n,)
    alpha: np.ndarray          # (n,)
    d: np.ndarray              # (n,)
    theta: np.ndarray          # (n,)
    mass: np.ndarray           # (n,)
    com: np.ndarray            # (n, 3)
    inertia: np.ndarray        # (n, 3, 3) about the COM, frame axes
    viscous: np.ndarray        # (n,)
    coulomb: np.ndarray        # (n,)
    motor: np.ndarray          # (n,) reflected rotor inertia
    gravity: np.ndarray        # (3,)
    frames: JointFrames        # every joint in the general form (symdyn.numeric.joint_frames)
    general: bool              # general joint frames or a base transform: the general recursion


_BY_IDENTITY: dict = {}


def numeric_robot(robot, params=None) -> NumericRobot:
    """Evaluate a robot's parameters to arrays; ``params`` maps free symbols/names to values."""
    if params is None:
        cached = _BY_IDENTITY.get(id(robot))
        if cached is not None and cached[0] is robot:
            return cached[1]
        model = _numeric_robot(robot)
        if len(_BY_IDENTITY) > 64:
            _BY_IDENTITY.clear()
        _BY_IDENTITY[id(robot)] = (robot, model)
        return model
    if params is not None:
        if not isinstance(params, dict):
            params = dict(zip(robot.parameter_names, np.asarray(params, dtype=float).tolist()))
        robot = robot.substitute(params)
    return _numeric_robot(robot)


@lru_cache(maxsize=64)
def _numeric_robot(robot) -> NumericRobot:
    links = robot.links
    return NumericRobot(
        modified=robot.convention == "modified",
        prismatic=np.array([not link.is_revolute for link in links]),
        a=np.array([numeric_value(link.a, "a") for link in links]),
        alpha=np.array([numeric_value(link.alpha, "alpha") for link in links]),
        d=np.array([numeric_value(link.d, "d") for link in links]),
        theta=np.array([numeric_value(link.theta, "theta") for link in links]),
        mass=np.array([numeric_value(link.mass, "mass") for link in links]),
        com=np.array([[numeric_value(c, "com") for c in link.com] for link in links]),
        inertia=np.array([np.array(link.inertia_matrix.tolist(), dtype=float) for link in links]),
        viscous=np.array([numeric_value(link.viscous, "viscous") for link in links]),
        coulomb=np.array([numeric_value(link.coulomb, "coulomb") for link in links]),
        motor=np.array([numeric_value(link.reflected_motor_inertia, "motor") for link in links]),
        gravity=np.array([numeric_value(g, "gravity") for g in robot.gravity]),
        frames=joint_frames(robot),
        general=robot.base is not None or any(link.is_general for link in links),
    )


@numba.njit(cache=True)
def _local_transform(modified, prismatic, a, alpha, d, theta, q, rotation, origin):
    """Rotation R (3x3) and origin p (3,) of ^{i-1}A_i, written into the given arrays."""
    angle = theta + (0.0 if prismatic else q)
    offset = d + (q if prismatic else 0.0)
    ct, st = np.cos(angle), np.sin(angle)
    ca, sa = np.cos(alpha), np.sin(alpha)
    if modified:
        rotation[0, 0], rotation[0, 1], rotation[0, 2] = ct, -st, 0.0
        rotation[1, 0], rotation[1, 1], rotation[1, 2] = st * ca, ct * ca, -sa
        rotation[2, 0], rotation[2, 1], rotation[2, 2] = st * sa, ct * sa, ca
        origin[0], origin[1], origin[2] = a, -sa * offset, ca * offset
    else:
        rotation[0, 0], rotation[0, 1], rotation[0, 2] = ct, -st * ca, st * sa
        rotation[1, 0], rotation[1, 1], rotation[1, 2] = st, ct * ca, -ct * sa
        rotation[2, 0], rotation[2, 1], rotation[2, 2] = 0.0, sa, ca
        origin[0], origin[1], origin[2] = a * ct, a * st, offset


@numba.njit(cache=True, inline="always")
def _modified_motion(rotation, origin, prismatic, dq, ddq, omega, domega, acceleration, w, dw,
                     t1, t2, t3):
    """Modified DH (Craig 6.45-6.53): w, dw, a of frame i from frame i-1's, in place."""
    # a_i = R^T (a + dw x p + w x (w x p))
    carried_motion(rotation, origin, omega, domega, acceleration, w, dw, t1, t2, t3)
    if prismatic:
        acceleration[0] += 2.0 * w[1] * dq
        acceleration[1] -= 2.0 * w[0] * dq
        acceleration[2] += ddq
    else:
        dw[0] += w[1] * dq
        dw[1] -= w[0] * dq
        dw[2] += ddq
        w[2] += dq
    for r in range(3):
        omega[r] = w[r]
        domega[r] = dw[r]


@numba.njit(cache=True, inline="always")
def _standard_motion(rotation, origin, prismatic, dq, ddq, omega, domega, acceleration, w, dw,
                     pstar, t1, t2, t3):
    """Standard DH (Luh, Walker & Paul): w, dw, a of frame i from frame i-1's, in place;
    p* = R^T p into ``pstar``."""
    rotate(rotation, origin, pstar, True)
    if prismatic:
        rotate(rotation, omega, w, True)
        rotate(rotation, domega, dw, True)
        for r in range(3):
            omega[r] = w[r]
            domega[r] = dw[r]
        acceleration[2] += ddq
        rotate(rotation, acceleration, t1, True)
        # 2 w x R^T (z dq)
        for r in range(3):
            t3[r] = rotation[2, r] * dq
        cross_into(omega, t3, t2)
        for r in range(3):
            t1[r] += 2.0 * t2[r]
    else:
        # dw = R^T (dw + z ddq + w x z dq);  w = R^T (w + z dq)
        t1[0] = domega[0] + omega[1] * dq
        t1[1] = domega[1] - omega[0] * dq
        t1[2] = domega[2] + ddq
        rotate(rotation, t1, domega, True)
        omega[2] += dq
        rotate(rotation, omega, w, True)
        for r in range(3):
            omega[r] = w[r]
        rotate(rotation, acceleration, t1, True)
    cross_into(domega, pstar, t2)
    for r in range(3):
        t1[r] += t2[r]
    cross_into(omega, pstar, t2)
    cross_into(omega, t2, t3)
    for r in range(3):
        acceleration[r] = t1[r] + t3[r]


@numba.njit(cache=True)
def _rnea_single(modified, prismatic, a, alpha, d, theta, mass, com, inertia, viscous,
                 coulomb, motor, gravity, q, dq, ddq, out):
    n = q.shape[0]
    rotations, origins, forces, moments, omega, domega, acceleration = workspace(n, gravity)
    t1 = np.empty(3)
    t2 = np.empty(3)
    t3 = np.empty(3)
    w = np.empty(3)
    dw = np.empty(3)
    pstar = np.empty(3)
    for i in range(n):
        _local_transform(modified, prismatic[i], a[i], alpha[i], d[i], theta[i], q[i],
                         rotations[i], origins[i])
        rotation = rotations[i]
        origin = origins[i]
        if modified:
            _modified_motion(rotation, origin, prismatic[i], dq[i], ddq[i], omega, domega,
                             acceleration, w, dw, t1, t2, t3)
        else:
            _standard_motion(rotation, origin, prismatic[i], dq[i], ddq[i], omega, domega,
                             acceleration, w, dw, pstar, t1, t2, t3)
        # the link's inertial force and moment (frame i)
        inertial_wrench(mass[i], com[i], inertia[i], omega, domega, acceleration, forces[i],
                        moments[i], t1, t2, t3)
    force, moment, transmitted, rotated = backward_vectors()
    for r in range(3):          # no link beyond the last: the identity (a loop of scalar
        for c in range(3):      # stores; numba compiles an array assigned whole in ~6 CPU s)
            rotations[n, r, c] = 1.0 if r == c else 0.0
    for i in range(n - 1, -1, -1):
        rotation_next = rotations[i + 1]
        rotate(rotation_next, force, transmitted, False)
        rotate(rotation_next, moment, rotated, False)
        if modified:
            cross_into(com[i], forces[i], t1)
            if i + 1 < n:
                cross_into(origins[i + 1], transmitted, t2)
            else:
                t2[0] = 0.0
                t2[1] = 0.0
                t2[2] = 0.0
            for r in range(3):
                moment[r] = moments[i, r] + rotated[r] + t1[r] + t2[r]
            axis0, axis1, axis2 = 0.0, 0.0, 1.0
        else:
            rotate(rotations[i], origins[i], pstar, True)
            cross_into(pstar, transmitted, t1)
            for r in range(3):
                t3[r] = pstar[r] + com[i, r]
            cross_into(t3, forces[i], t2)
            for r in range(3):
                moment[r] = rotated[r] + t1[r] + t2[r] + moments[i, r]
            axis0, axis1, axis2 = rotations[i, 2, 0], rotations[i, 2, 1], rotations[i, 2, 2]
        for r in range(3):
            force[r] = transmitted[r] + forces[i, r]
        if prismatic[i]:
            projected = force[0] * axis0 + force[1] * axis1 + force[2] * axis2
        else:
            projected = moment[0] * axis0 + moment[1] * axis1 + moment[2] * axis2
        out[i] = (projected + motor[i] * ddq[i] + viscous[i] * dq[i]
                  + coulomb[i] * np.sign(dq[i]))


@numba.njit(cache=True)
def _rnea_batch(modified, prismatic, a, alpha, d, theta, mass, com, inertia, viscous, coulomb,
                motor, gravity, q, dq, ddq, out):
    for k in range(q.shape[0]):
        _rnea_single(modified, prismatic, a, alpha, d, theta, mass, com, inertia, viscous,
                     coulomb, motor, gravity, q[k], dq[k], ddq[k], out[k])


def _general_arguments(model: NumericRobot):
    frames = model.frames
    return (frames.constant, frames.axis, frames.prismatic, frames.mass, frames.com,
            frames.inertia, model.viscous, model.coulomb, model.motor, model.gravity)


def _arguments(model: NumericRobot):
    return (model.modified, model.prismatic, model.a, model.alpha, model.d, model.theta,
            model.mass, model.com, model.inertia, model.viscous, model.coulomb, model.motor,
            model.gravity)


def _states(n, *arrays):
    converted = [np.ascontiguousarray(np.asarray(x, dtype=np.float64)) for x in arrays]
    shape = converted[0].shape
    for x in converted:
        if x.shape != shape or x.ndim not in (1, 2) or x.shape[-1] != n:
            raise InputShapeError(f"expected arrays of shape ({n},) or (N, {n}), got "
                                  f"{[y.shape for y in converted]}")
    return converted


def rnea(robot, q, dq, ddq, params=None, gravity=True, friction=True, general=False):
    """Joint torques tau(q, dq, ddq) by the numeric recursive Newton–Euler (numba-compiled).

    Parameters
    ----------
    robot : Robot
    q, dq, ddq : array_like, shape (n,) or (N, n)
        Joint positions (rad or m), velocities, accelerations.
    params : dict or array_like, optional
        Values of the robot's free parameters (by name or in ``robot.parameter_names`` order).
    gravity, friction : bool
        Include gravity / joint friction.
    general : bool
        Use the general-joint recursion (:mod:`symdyn.numeric.rnea_general`) even for a DH
        table (it is used anyway for general joint frames or a base transform).

    Returns
    -------
    numpy.ndarray
        tau, shape (n,) or (N, n) (N m or N).  For a robot with mimic joints
        (:mod:`symdyn.model.mimic`) n counts the coordinates and tau = G^T tau_full at
        q_full = G q + b, v_full = G dq, a_full = G ddq.
    """
    coupled = coupling(robot)
    if coupled is not None:
        q, dq, ddq = _states(robot.dof, q, dq, ddq)
        full = rnea(coupled.full, *coupled.numeric_states(q, dq, ddq), params=params,
                    gravity=gravity, friction=friction, general=general)
        return np.ascontiguousarray(full @ coupled.numeric_matrix)
    model = numeric_robot(robot, params)
    if not gravity:
        model = _replace_gravity(model)
    if not friction:
        model = _without_friction(model)
    q, dq, ddq = _states(robot.dof, q, dq, ddq)
    out = np.empty_like(q)
    if model.general or general:
        single, batch, arguments = (rnea_general_single, rnea_general_batch,
                                    _general_arguments(model))
    else:
        single, batch, arguments = _rnea_single, _rnea_batch, _arguments(model)
    if q.ndim == 1:
        single(*arguments, q, dq, ddq, out)
    else:
        batch(*arguments, q, dq, ddq, out)
    return out


def _replace_gravity(model):
    return replace(model, gravity=np.zeros(3))


def _without_friction(model):
    return replace(model, viscous=np.zeros_like(model.viscous),
                   coulomb=np.zeros_like(model.coulomb))


def rnea_numpy(robot, q, dq, ddq, params=None):
    """The same algorithm run as plain Python/numpy (no numba), for one state (n,)."""
    coupled = coupling(robot)
    if coupled is not None:
        q, dq, ddq = _states(robot.dof, q, dq, ddq)
        full = rnea_numpy(coupled.full, *coupled.numeric_states(q, dq, ddq), params=params)
        return full @ coupled.numeric_matrix
    model = numeric_robot(robot, params)
    q, dq, ddq = _states(robot.dof, q, dq, ddq)
    out = np.empty_like(q)
    if model.general:
        rnea_general_single.py_func(*_general_arguments(model), q, dq, ddq, out)
    else:
        _rnea_single.py_func(*_arguments(model), q, dq, ddq, out)
    return out


def mass_matrix_from_rnea(robot, q, params=None):
    """M(q) column by column: tau(q, 0, e_j) without gravity and friction, (n, n)."""
    n = robot.dof
    zeros = np.zeros(n)
    columns = [rnea(robot, q, zeros, np.eye(n)[j], params, gravity=False, friction=False)
               for j in range(n)]
    return np.array(columns).T
