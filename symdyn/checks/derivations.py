"""Cross-checks of derived equations of motion: methods against each other, against the
numeric RNEA, and the identities that hold for every robot.

Each check returns a :class:`Check` with the worst relative error over random states;
``symdyn verify`` prints them and exits 1 if any fails.
"""
from __future__ import annotations

import logging

import numpy as np
import sympy

from ..numeric.energy import kinetic_energy
from ..numeric.equations import numeric_equations
from ..numeric.evaluation import DagEvaluator
from ..numeric.rnea import mass_matrix_from_rnea, rnea
from ..symbolic.derivation import METHODS, derive
from ..symbolic.differentiation import Differentiator
from ..symbolic.jacobian import potential_energy
from ..symbolic.kinematics import chain_kinematics
from .common import (DEFAULT_TOLERANCE, Check, random_parameter_values, random_states,
                     relative_error, symbol_values)

log = logging.getLogger(__name__)


def _values(eom, parameters, q=None, dq=None):
    return symbol_values(eom.params, parameters, (eom.q, q), (eom.dq, dq))


def mass_matrix_derivative(eom) -> sympy.Matrix:
    """dM/dt = sum_k dM/dq_k dq_k (symbolic)."""
    n = eom.dof
    differentiators = [Differentiator(v) for v in eom.q]
    out = sympy.zeros(n, n)
    for i in range(n):
        for j in range(i, n):
            value = sympy.Add(*[d(eom.M[i, j]) * v for d, v in zip(differentiators, eom.dq)])
            out[i, j] = out[j, i] = value
    return out


def property_checks(eom, parameters, states, tolerance=DEFAULT_TOLERANCE) -> list[Check]:
    """Symmetric positive definite M, skew dM/dt - 2C, kinetic energy, g = dV/dq."""
    robot = eom.robot
    q, dq, _ = states
    numeric = numeric_equations(eom, parameters)
    M, C = numeric.M(q), numeric.C(q, dq)
    checks = [Check(f"{eom.method}: M symmetric", relative_error(M, np.swapaxes(M, -1, -2)),
                    tolerance)]
    smallest = min(float(np.linalg.eigvalsh(m).min() / np.abs(m).max()) for m in M)
    checks.append(Check(f"{eom.method}: M positive definite (-min eig/max)",
                        0.0 if smallest > 0 else -smallest + tolerance * 10, tolerance))
    derivative = mass_matrix_derivative(eom)
    evaluator = DagEvaluator(_values(eom, parameters, q, dq))
    n = eom.dof
    dM = np.empty(M.shape)
    for i in range(n):
        for j in range(n):
            dM[:, i, j] = evaluator(derivative[i, j])
    skew = dM - 2 * C
    scale = max(float(np.abs(dM).max()), float(np.abs(2 * C).max()), 1e-8)
    checks.append(Check(f"{eom.method}: dM/dt - 2C skew-symmetric",
                        float(np.abs(skew + np.swapaxes(skew, -1, -2)).max()) / scale,
                        tolerance))
    quadratic = 0.5 * np.einsum("ki,kij,kj->k", dq, M, dq)
    energy = np.array([kinetic_energy(robot, a, b, parameters) for a, b in zip(q, dq)])
    checks.append(Check(f"{eom.method}: 1/2 dq^T M dq = kinetic energy",
                        relative_error(quadratic, energy), tolerance))
    chain = chain_kinematics(robot, eom.q)
    potential = potential_energy(robot, chain)
    gradient = np.array([DagEvaluator(_values(eom, parameters, q))(Differentiator(v)(potential))
                         * np.ones(len(q)) for v in eom.q]).T
    checks.append(Check(f"{eom.method}: g = dV/dq", relative_error(numeric.g(q), gradient),
                        tolerance))
    return checks


def rnea_checks(eom, parameters, states, tolerance=DEFAULT_TOLERANCE) -> list[Check]:
    """tau, M, g and C dq of ``eom`` against the numeric RNEA."""
    robot = eom.robot
    q, dq, ddq = states
    numeric = numeric_equations(eom, parameters)
    zeros = np.zeros_like(q)
    reference_tau = rnea(robot, q, dq, ddq, parameters)
    reference_M = np.array([mass_matrix_from_rnea(robot, x, parameters) for x in q])
    reference_g = rnea(robot, q, zeros, zeros, parameters, friction=False)
    reference_Cdq = rnea(robot, q, dq, zeros, parameters, gravity=False, friction=False)
    C = numeric.C(q, dq)
    return [
        Check(f"{eom.method}: tau vs numeric RNEA",
              relative_error(numeric.tau(q, dq, ddq), reference_tau), tolerance),
        Check(f"{eom.method}: M vs numeric RNEA", relative_error(numeric.M(q), reference_M),
              tolerance),
        Check(f"{eom.method}: g vs numeric RNEA", relative_error(numeric.g(q), reference_g),
              tolerance),
        Check(f"{eom.method}: C dq vs numeric RNEA",
              relative_error(np.einsum("kij,kj->ki", C, dq), reference_Cdq), tolerance),
        Check(f"{eom.method}: tau = M ddq + C dq + g + friction",
              relative_error(np.einsum("kij,kj->ki", numeric.M(q), ddq)
                             + np.einsum("kij,kj->ki", C, dq) + numeric.g(q)
                             + numeric.friction(dq), reference_tau), tolerance),
    ]


def agreement_checks(reference, other, parameters, states,
                     tolerance=DEFAULT_TOLERANCE) -> list[Check]:
    """M, C, g, tau and the Christoffel symbols of two derivations, at the same states."""
    q, dq, ddq = states
    a = numeric_equations(reference, parameters)
    b = numeric_equations(other, parameters)
    label = f"{other.method} vs {reference.method}"
    return [
        Check(f"{label}: M", relative_error(b.M(q), a.M(q)), tolerance),
        Check(f"{label}: C", relative_error(b.C(q, dq), a.C(q, dq)), tolerance),
        Check(f"{label}: christoffel", relative_error(b.christoffel(q), a.christoffel(q)),
              tolerance),
        Check(f"{label}: g", relative_error(b.g(q), a.g(q)), tolerance),
        Check(f"{label}: tau", relative_error(b.tau(q, dq, ddq), a.tau(q, dq, ddq)), tolerance),
    ]


def verify_robot(robot, methods=METHODS, count: int = 5, seed: int = 0,
                 tolerance: float = DEFAULT_TOLERANCE, derivations: dict | None = None,
                 show_progress: bool = False) -> list[Check]:
    """All checks of the derivations of ``robot`` at ``count`` random states.

    Free parameters get random positive values (see :func:`random_parameter_values`).
    ``derivations`` may supply already derived equations by method name.
    """
    parameters = random_parameter_values(robot, seed)
    states = random_states(robot.dof, count, seed)
    derivations = dict(derivations or {})
    for method in methods:
        if method not in derivations:
            derivations[method] = derive(robot, method, show_progress=show_progress)
    checks = []
    first = derivations[methods[0]]
    for method in methods:
        eom = derivations[method]
        checks += rnea_checks(eom, parameters, states, tolerance)
        checks += property_checks(eom, parameters, states, tolerance)
        if method != methods[0]:
            checks += agreement_checks(first, eom, parameters, states, tolerance)
    return checks
