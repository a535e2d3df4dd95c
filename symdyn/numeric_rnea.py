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
"""
from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import numba
import numpy as np
import sympy

from .errors import InputShapeError, SymdynError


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


def _float(value, what):
    value = sympy.sympify(value)
    if value.free_symbols:
        raise SymdynError(f"{what} has free parameters {sorted(map(str, value.free_symbols))}; "
                          "pass params= to give them values")
    return float(value)


def numeric_robot(robot, params=None) -> NumericRobot:
    """Evaluate a robot's parameters to arrays; ``params`` maps free symbols/names to values."""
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
        a=np.array([_float(link.a, "a") for link in links]),
        alpha=np.array([_float(link.alpha, "alpha") for link in links]),
        d=np.array([_float(link.d, "d") for link in links]),
        theta=np.array([_float(link.theta, "theta") for link in links]),
        mass=np.array([_float(link.mass, "mass") for link in links]),
        com=np.array([[_float(c, "com") for c in link.com] for link in links]),
        inertia=np.array([np.array(link.inertia_matrix.tolist(), dtype=float) for link in links]),
        viscous=np.array([_float(link.viscous, "viscous") for link in links]),
        coulomb=np.array([_float(link.coulomb, "coulomb") for link in links]),
        motor=np.array([_float(link.reflected_motor_inertia, "motor") for link in links]),
        gravity=np.array([_float(g, "gravity") for g in robot.gravity]),
    )


@numba.njit(cache=True)
def _cross(u, v):
    return np.array([u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2],
                     u[0] * v[1] - u[1] * v[0]])


@numba.njit(cache=True)
def _local_transform(modified, prismatic, a, alpha, d, theta, q):
    """Rotation R (3x3) and origin p (3,) of ^{i-1}A_i."""
    angle = theta + (0.0 if prismatic else q)
    offset = d + (q if prismatic else 0.0)
    ct, st = np.cos(angle), np.sin(angle)
    ca, sa = np.cos(alpha), np.sin(alpha)
    rotation = np.empty((3, 3))
    origin = np.empty(3)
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
    return rotation, origin


@numba.njit(cache=True)
def _rnea_single(modified, prismatic, a, alpha, d, theta, mass, com, inertia, viscous,
                 coulomb, motor, gravity, q, dq, ddq, out):
    n = q.shape[0]
    z = np.array([0.0, 0.0, 1.0])
    rotations = np.empty((n + 1, 3, 3))
    origins = np.zeros((n + 1, 3))
    forces = np.empty((n, 3))
    moments = np.empty((n, 3))
    omega = np.zeros(3)
    domega = np.zeros(3)
    acceleration = -gravity.copy()
    for i in range(n):
        rotation, origin = _local_transform(modified, prismatic[i], a[i], alpha[i], d[i],
                                            theta[i], q[i])
        rotations[i] = rotation
        origins[i] = origin
        rt = rotation.T.copy()
        if modified:
            acceleration = rt @ (acceleration + _cross(domega, origin)
                                 + _cross(omega, _cross(omega, origin)))
            omega_local = rt @ omega
            domega_local = rt @ domega
            if prismatic[i]:
                acceleration = (acceleration + 2.0 * _cross(omega_local, z * dq[i])
                                + z * ddq[i])
            else:
                domega_local = domega_local + _cross(omega_local, z * dq[i]) + z * ddq[i]
                omega_local = omega_local + z * dq[i]
            omega, domega = omega_local, domega_local
        else:
            pstar = rt @ origin
            if prismatic[i]:
                omega = rt @ omega
                domega = rt @ domega
                acceleration = (rt @ (acceleration + z * ddq[i]) + _cross(domega, pstar)
                                + 2.0 * _cross(omega, rt @ (z * dq[i]))
                                + _cross(omega, _cross(omega, pstar)))
            else:
                domega = rt @ (domega + z * ddq[i] + _cross(omega, z * dq[i]))
                omega = rt @ (omega + z * dq[i])
                acceleration = (rt @ acceleration + _cross(domega, pstar)
                                + _cross(omega, _cross(omega, pstar)))
        com_acceleration = (acceleration + _cross(domega, com[i])
                            + _cross(omega, _cross(omega, com[i])))
        forces[i] = mass[i] * com_acceleration
        moments[i] = inertia[i] @ domega + _cross(omega, inertia[i] @ omega)
    force = np.zeros(3)
    moment = np.zeros(3)
    rotations[n] = np.eye(3)
    for i in range(n - 1, -1, -1):
        rotation_next = rotations[i + 1]
        transmitted = rotation_next @ force
        if modified:
            origin_next = origins[i + 1] if i + 1 < n else np.zeros(3)
            moment = (moments[i] + rotation_next @ moment + _cross(com[i], forces[i])
                      + _cross(origin_next, transmitted))
            force = transmitted + forces[i]
            axis = z
        else:
            pstar = rotations[i].T @ origins[i]
            moment = (rotation_next @ moment + _cross(pstar, transmitted)
                      + _cross(pstar + com[i], forces[i]) + moments[i])
            force = transmitted + forces[i]
            axis = rotations[i].T @ z
        generalised = force if prismatic[i] else moment
        out[i] = (generalised[0] * axis[0] + generalised[1] * axis[1]
                  + generalised[2] * axis[2] + motor[i] * ddq[i] + viscous[i] * dq[i]
                  + coulomb[i] * np.sign(dq[i]))


@numba.njit(cache=True)
def _rnea_batch(modified, prismatic, a, alpha, d, theta, mass, com, inertia, viscous, coulomb,
                motor, gravity, q, dq, ddq, out):
    for k in range(q.shape[0]):
        _rnea_single(modified, prismatic, a, alpha, d, theta, mass, com, inertia, viscous,
                     coulomb, motor, gravity, q[k], dq[k], ddq[k], out[k])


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


def rnea(robot, q, dq, ddq, params=None, gravity=True, friction=True):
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

    Returns
    -------
    numpy.ndarray
        tau, shape (n,) or (N, n) (N m or N).
    """
    model = numeric_robot(robot, params)
    if not gravity:
        model = _replace_gravity(model)
    if not friction:
        model = _without_friction(model)
    q, dq, ddq = _states(robot.dof, q, dq, ddq)
    out = np.empty_like(q)
    if q.ndim == 1:
        _rnea_single(*_arguments(model), q, dq, ddq, out)
    else:
        _rnea_batch(*_arguments(model), q, dq, ddq, out)
    return out


def _replace_gravity(model):
    from dataclasses import replace
    return replace(model, gravity=np.zeros(3))


def _without_friction(model):
    from dataclasses import replace
    return replace(model, viscous=np.zeros_like(model.viscous),
                   coulomb=np.zeros_like(model.coulomb))


def rnea_numpy(robot, q, dq, ddq, params=None):
    """The same algorithm run as plain Python/numpy (no numba), for one state (n,)."""
    model = numeric_robot(robot, params)
    q, dq, ddq = _states(robot.dof, q, dq, ddq)
    out = np.empty_like(q)
    _rnea_single.py_func(*_arguments(model), q, dq, ddq, out)
    return out


def mass_matrix_from_rnea(robot, q, params=None):
    """M(q) column by column: tau(q, 0, e_j) without gravity and friction, (n, n)."""
    n = robot.dof
    zeros = np.zeros(n)
    columns = [rnea(robot, q, zeros, np.eye(n)[j], params, gravity=False, friction=False)
               for j in range(n)]
    return np.array(columns).T
