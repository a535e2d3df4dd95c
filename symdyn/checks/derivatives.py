"""Checks of the generated derivatives (dtau, dfd) against independent routes.

Names are Pinocchio's, with v = dq:

- dtau_dq and dtau_dv against central differences of the generated tau, and dtau_dv
  against the identity dtau_dv = 2 C(q, dq) + diag(Fv) (C from the closed-form
  Christoffel symbols, symmetric in their last two indices, so d(C dq)/d(dq) = 2C);
- dfd: its ddq against fd, M ddq_dtau = 1, M ddq_dq = -dtau_dq at ddq = fd(q, dq, tau),
  and every block against central differences of the generated fd;
- batched calls equal single calls (within 1e-13 relative: the C backend's blocked
  entry points evaluate sin and cos by polynomials).

Central differences use the step h = 1e-6 (max(1, |x|)); their error, about
h^2 |f'''| + eps |f| / h, is far below the tolerance of 1e-7 relative.
"""
from __future__ import annotations

import numpy as np
import sympy

from ..numeric.equations import numeric_equations
from ..model.mimic import coupling
from .common import (BATCH_TOLERANCE, Check, random_parameter_values, random_states,
                     relative_error)

STEP = 1e-6
DIFFERENCE_TOLERANCE = 1e-7
IDENTITY_TOLERANCE = 1e-10


def central_differences(function, arrays, index: int, step: float = STEP) -> np.ndarray:
    """d function(*arrays) / d arrays[index] by central differences, for one state or a batch
    (arrays (N, n)): returns (N, m, n) for a function returning (N, m)."""
    arrays = [np.atleast_2d(np.asarray(a, dtype=float)) for a in arrays]
    x = arrays[index]
    columns = []
    for j in range(x.shape[-1]):
        h = step * np.maximum(1.0, np.abs(x[:, j]))
        shifted = []
        for sign in (1.0, -1.0):
            moved = x.copy()
            moved[:, j] += sign * h
            shifted.append(function(*[moved if k == index else a for k, a in enumerate(arrays)]))
        columns.append((shifted[0] - shifted[1]) / (2.0 * h[:, None]))
    return np.stack(columns, axis=-1)


def viscous_coefficients(eom, parameters: dict) -> np.ndarray:
    """Fv of each coordinate as numbers (free parameters at ``parameters``, by name): the
    diagonal of G^T diag(Fv) G, i.e. a mimic joint's Fv times its multiplier squared added
    to its coordinate's (:mod:`symdyn.model.mimic`)."""
    values = {s: parameters[s.name] for s in eom.params}
    viscous = np.array([float(sympy.sympify(link.viscous).xreplace(values))
                        for link in eom.robot.links])
    coupled = coupling(eom.robot)
    if coupled is None:
        return viscous
    return (coupled.numeric_matrix ** 2).T @ viscous


def derivative_checks(eom, dynamics, count: int = 3, seed: int = 0) -> list[Check]:
    """The checks of the module docstring at ``count`` random states."""
    robot = eom.robot
    n = robot.dof
    parameters = random_parameter_values(robot, seed)
    vector = [parameters[name] for name in dynamics.param_names] or None
    q, dq, ddq = random_states(n, count, seed + 1)
    numeric = numeric_equations(eom, parameters)
    label = dynamics.backend

    def tau(a, b, c):
        return dynamics.tau(a, b, c, params=vector)

    def fd(a, b, c):
        return dynamics.fd(a, b, c, params=vector)

    dtau_dq, dtau_dv = dynamics.dtau(q, dq, ddq, params=vector)
    torque = dynamics.tau(q, dq, ddq, params=vector)
    parts = dynamics.parts("dfd", q, dq, torque, params=vector)
    mass = dynamics.M(q, params=vector)
    acceleration = fd(q, dq, torque)
    at_solution, _ = dynamics.dtau(q, dq, acceleration, params=vector)
    identity = np.broadcast_to(np.eye(n), mass.shape)
    coriolis = 2.0 * numeric.C(q, dq) + np.diag(viscous_coefficients(eom, parameters))
    checks = [
        Check(f"{label}: dtau_dq vs central differences",
              relative_error(dtau_dq, central_differences(tau, (q, dq, ddq), 0)),
              DIFFERENCE_TOLERANCE),
        Check(f"{label}: dtau_dv vs central differences",
              relative_error(dtau_dv, central_differences(tau, (q, dq, ddq), 1)),
              DIFFERENCE_TOLERANCE),
        Check(f"{label}: dtau_dv = 2 C + Fv", relative_error(dtau_dv, coriolis),
              IDENTITY_TOLERANCE),
        Check(f"{label}: dfd's ddq = fd", relative_error(parts["ddq"], acceleration),
              IDENTITY_TOLERANCE),
        Check(f"{label}: M ddq_dtau = 1", relative_error(mass @ parts["ddq_dtau"], identity),
              IDENTITY_TOLERANCE),
        Check(f"{label}: M ddq_dq = -dtau_dq at fd",
              relative_error(mass @ parts["ddq_dq"], -at_solution), IDENTITY_TOLERANCE),
        Check(f"{label}: ddq_dq vs central differences",
              relative_error(parts["ddq_dq"], central_differences(fd, (q, dq, torque), 0)),
              DIFFERENCE_TOLERANCE),
        Check(f"{label}: ddq_dv vs central differences",
              relative_error(parts["ddq_dv"], central_differences(fd, (q, dq, torque), 1)),
              DIFFERENCE_TOLERANCE),
        Check(f"{label}: ddq_dtau vs central differences",
              relative_error(parts["ddq_dtau"], central_differences(fd, (q, dq, torque), 2)),
              DIFFERENCE_TOLERANCE),
    ]
    single = [np.array([dynamics.dtau(a, b, c, params=vector)[k] for a, b, c in
                        zip(q, dq, ddq)]) for k in range(2)]
    single_fd = [np.array([dynamics.dfd(a, b, c, params=vector)[k] for a, b, c in
                           zip(q, dq, torque)]) for k in range(3)]
    batch_fd = dynamics.dfd(q, dq, torque, params=vector)
    difference = max(relative_error(dtau_dq, single[0]), relative_error(dtau_dv, single[1]),
                     *(relative_error(b, a) for a, b in zip(single_fd, batch_fd)))
    checks.append(Check(f"{label}: batched = single (dtau, dfd)", difference, BATCH_TOLERANCE))
    return checks
