"""Checks of generated modules against the symbolic model and the numeric RNEA.

For each backend: M, C, g, tau, h, fd, fk at random states against the SymPy expressions
(evaluated directly) and the numeric RNEA, and batched results against single calls; then
the derivatives dtau and dfd (:mod:`symdyn.checks.derivatives`).
"""
from __future__ import annotations

import numpy as np

from ..numeric.energy import potential_energy, tool_pose
from ..numeric.equations import numeric_equations
from ..numeric.rnea import rnea
from .common import (BATCH_TOLERANCE, Check, random_parameter_values, random_states,
                     relative_error)
from .derivatives import derivative_checks

TOLERANCE = 1e-12
FORWARD_DYNAMICS_TOLERANCE = 1e-10


def backend_checks(eom, dynamics, count: int = 5, seed: int = 0, tolerance=TOLERANCE,
                   fd_tolerance=FORWARD_DYNAMICS_TOLERANCE) -> list[Check]:
    """Compare ``dynamics`` (a loaded :class:`~symdyn.runtime.dynamics.Dynamics`) with
    ``eom`` and the RNEA at ``count`` random states."""
    robot = eom.robot
    parameters = random_parameter_values(robot, seed)
    vector = [parameters[name] for name in dynamics.param_names] or None
    q, dq, ddq = random_states(robot.dof, count, seed)
    numeric = numeric_equations(eom, parameters)
    label = dynamics.backend
    reference_tau = rnea(robot, q, dq, ddq, parameters)
    tau = dynamics.tau(q, dq, ddq, params=vector)
    h = dynamics.h(q, dq, params=vector)
    checks = [
        Check(f"{label}: M vs symbolic", relative_error(dynamics.M(q, params=vector),
                                                        numeric.M(q)), tolerance),
        Check(f"{label}: C vs symbolic", relative_error(dynamics.C(q, dq, params=vector),
                                                        numeric.C(q, dq)), tolerance),
        Check(f"{label}: g vs symbolic", relative_error(dynamics.g(q, params=vector),
                                                        numeric.g(q)), tolerance),
        Check(f"{label}: tau vs symbolic", relative_error(tau, numeric.tau(q, dq, ddq)),
              tolerance),
        Check(f"{label}: tau vs numeric RNEA", relative_error(tau, reference_tau), tolerance),
        Check(f"{label}: h vs numeric RNEA",
              relative_error(h, rnea(robot, q, dq, np.zeros_like(q), parameters)), tolerance),
        Check(f"{label}: fd(tau(ddq)) = ddq",
              relative_error(dynamics.fd(q, dq, reference_tau, params=vector), ddq),
              fd_tolerance),
        Check(f"{label}: fk vs numeric kinematics",
              relative_error(dynamics.fk(q, params=vector),
                             np.array([tool_pose(robot, x, parameters) for x in q])),
              tolerance),
        Check(f"{label}: friction vs symbolic",
              relative_error(dynamics.friction(dq, params=vector), numeric.friction(dq)),
              tolerance),
        Check(f"{label}: V vs numeric potential energy",
              relative_error(dynamics.V(q, params=vector),
                             np.array([potential_energy(robot, x, parameters) for x in q])),
              tolerance),
    ]
    checks.append(Check(f"{label}: batched = single (M, C, g, tau, h, fd; blocked code)",
                        batch_error(dynamics, q, dq, ddq, reference_tau, vector),
                        BATCH_TOLERANCE))
    return checks + derivative_checks(eom, dynamics, count=min(count, 3), seed=seed)


def batch_error(dynamics, q, dq, ddq, tau, params) -> float:
    """The largest difference, relative to each state's largest entry, between batched
    calls (the C backend's blocked entry points, whose sin and cos are polynomials) and
    single calls of M, C, g, tau, h and fd."""
    calls = {"M": (q,), "C": (q, dq), "g": (q,), "tau": (q, dq, ddq), "h": (q, dq),
             "fd": (q, dq, tau)}
    worst = 0.0
    for function, inputs in calls.items():
        method = getattr(dynamics, function)
        batch = method(*inputs, params=params)
        for index, row in enumerate(zip(*inputs)):
            worst = max(worst, relative_error(batch[index], method(*row, params=params)))
    return worst
