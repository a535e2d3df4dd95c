"""Checks of a quadrotor model and its generated code (used by ``symdyn verify``)."""
from __future__ import annotations

import numpy as np
import sympy

from ..numeric.evaluation import DagEvaluator
from ..symbolic.differentiation import Differentiator
from .common import Check, random_parameter_values, relative_error, symbol_values
from .derivatives import central_differences


def _values(model, parameters, x=None, u=None):
    return symbol_values(model.params, parameters, (model.x, x), (model.u, u))


def quadrotor_checks(model, dynamics, count: int = 5, seed: int = 0) -> list[Check]:
    """Hover equilibrium (symbolic), generated f vs the SymPy model at random states,
    A and B vs central differences of f (at hover, and df at random states and inputs),
    and mixer / rotor_speeds as inverses."""
    rng = np.random.default_rng(seed)
    parameters = random_parameter_values(model.robot, seed)
    vector = [parameters[p] for p in dynamics.param_names] or None
    hover_point = {**{s: 0 for s in model.x}, **dict(zip(model.u, model.hover_speeds))}
    residual = [sympy.simplify(e.xreplace(hover_point)) for e in model.f]
    label = dynamics.backend
    checks = [Check("f(x*, u*) = 0 symbolically",
                    0.0 if all(r == 0 for r in residual) else 1.0, 0.0)]
    x = rng.uniform(-1, 1, (count, 12))
    x[:, 4] *= 1.2                                    # pitch away from +-90 degrees
    hover = dynamics.hover(params=vector)
    u = hover * rng.uniform(0.5, 1.5, (count, 4))
    evaluator = DagEvaluator(_values(model, parameters, x, u))
    symbolic = np.array([evaluator(e) * np.ones(count) for e in model.f]).T
    checks.append(Check(f"{label}: f vs symbolic", relative_error(dynamics.f(x, u,
                                                                             params=vector),
                                                                  symbolic), 1e-12))
    step = 1e-6
    zero = np.zeros(12)
    A = np.empty((12, 12))
    for j in range(12):
        e = np.zeros(12)
        e[j] = step
        A[:, j] = (dynamics.f(zero + e, hover, params=vector)
                   - dynamics.f(zero - e, hover, params=vector)) / (2 * step)
    B = np.empty((12, 4))
    for j in range(4):
        e = np.zeros(4)
        e[j] = step * hover[j]
        B[:, j] = (dynamics.f(zero, hover + e, params=vector)
                   - dynamics.f(zero, hover - e, params=vector)) / (2 * e[j])
    checks.append(Check(f"{label}: A_hover vs central differences",
                        relative_error(dynamics.A_hover(params=vector), A), 1e-6))
    checks.append(Check(f"{label}: B_hover vs central differences",
                        relative_error(dynamics.B_hover(params=vector), B), 1e-6))
    A_any, B_any = dynamics.linearize(x, u, params=vector)

    def f(state, speeds):
        return dynamics.f(state, speeds, params=vector)

    jacobian = [[Differentiator(v)(e) for v in (*model.x, *model.u)] for e in model.f]
    exact = np.array([[evaluator(e) * np.ones(count) for e in row] for row in jacobian])
    exact = np.moveaxis(exact, -1, 0)
    checks.append(Check(f"{label}: df vs the symbolic Jacobian of f",
                        max(relative_error(A_any, exact[:, :, :12]),
                            relative_error(B_any, exact[:, :, 12:])), 1e-12))
    checks.append(Check(f"{label}: df/dx vs central differences",
                        relative_error(A_any, central_differences(f, (x, u), 0)), 1e-7))
    checks.append(Check(f"{label}: df/du vs central differences",
                        relative_error(B_any, central_differences(f, (x, u), 1)), 1e-7))
    at_hover = dynamics.linearize(zero, hover, params=vector)
    checks.append(Check(f"{label}: df at hover = (A_hover, B_hover)",
                        max(relative_error(at_hover[0], dynamics.A_hover(params=vector)),
                            relative_error(at_hover[1], dynamics.B_hover(params=vector))),
                        1e-12))
    speeds, clamped = dynamics.rotor_speeds(dynamics.mixer(u, params=vector), params=vector)
    checks.append(Check(f"{label}: rotor_speeds(mixer(u)) = u", relative_error(speeds, u)
                        + float(clamped), 1e-12))
    return checks
