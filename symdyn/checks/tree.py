"""``verify`` of a kinematic tree (model kind ``tree``): every function against the
numeric reference and Pinocchio, and the identities of rigid-body dynamics.

Routes checked (:mod:`symdyn.checks.tree_references`): the straight-line programs
evaluated numerically, and, with ``backends``, the emitted C and numba modules.  Each is
compared, function by function (``M, h, g, tau, fd, fk, jacobian_local/world,
drift_local/world, com, com_jacobian``), with the numeric reference
(:mod:`symdyn.numeric.tree`) and, when ``pinocchio`` is importable, Pinocchio on the same
numbers, at ``count`` random states (joints uniform in [-pi, pi], a floating base at a
random position with a uniform random unit quaternion, v, a, tau standard normal).  Each
check reports the worst relative error over the states (max |x - x_ref| / max |x_ref|).

Identities, with ``integrate`` the configuration space's (:mod:`symdyn.runtime.configuration`:
the exponential map of the free flyer) and d/de f(integrate(q, e w)) at e = 0 by central
differences (step 1e-6):

* M symmetric, positive definite;
* 1/2 v^T M v = T(q, v), the reference's kinetic energy (with armature);
* tau = M a + h, fd(q, v, tau(q, v, a)) = a, h(q, 0) = g(q); fd's error relative to |a|
  is divided by max(1, (|tau| + |h|) / (|M| |a|)) (max norms): fd solves for
  tau - h, whose rounding is eps (|tau| + |h|), so where h dwarfs M a (the Allegro hand's
  URDF damping: |h| 26 against |M a| 6e-4) no solver recovers a to 1e-10 relative;
* g = -m J_com^T g0 (V = -m g0 . com, g0 the world's gravity), and g = dV/dq along the
  tangent directions e_k (differences of V(integrate(q, e e_k)));
* J_com = d com / dq and the frame Jacobians (world-aligned) = d fk / dq along e_k:
  linear rows from the origin's motion, angular rows from (dR/de) R^T;
* the energy identity of Mdot - 2C being skew, in the form that needs no C:
  v^T Mdot v = 2 v^T (h - g - friction), Mdot = d/de M(integrate(q, e v)) — equivalently
  the power balance d/dt (1/2 v^T M v) = v^T (tau - g - friction) along any motion;
* for a module, batched calls equal single ones (the C backend's blocked kernels).
"""
from __future__ import annotations

import logging

import numpy as np

from ..model.spatial import numeric_vee
from ..runtime import configuration
from .common import BATCH_TOLERANCE, Check, random_parameter_values, relative_error
from .tree_references import (FRAME_FUNCTIONS, PinocchioRoute, ReferenceRoute, friction)

log = logging.getLogger(__name__)

#: generated code against an independent route (as a manipulator's)
COMPARISON_TOLERANCE = 1e-12
#: fd against the acceleration it should give back (M's condition number enters)
FORWARD_DYNAMICS_TOLERANCE = 1e-10
#: the comparisons whose tolerance is not COMPARISON_TOLERANCE
TOLERANCES = {"fd": FORWARD_DYNAMICS_TOLERANCE}
#: central differences (step 1e-6: truncation 1e-12, rounding 1e-10 relative)
STEP = 1e-6
DIFFERENCE_TOLERANCE = 1e-6

#: inputs of each function of the contract
INPUTS = {"M": "q", "h": "qv", "g": "q", "tau": "qva", "fd": "qvt", "fk": "q",
          "jacobian_local": "q", "jacobian_world": "q", "drift_local": "qv",
          "drift_world": "qv", "com": "q", "com_jacobian": "q"}


def random_tree_states(robot, count: int, seed: int = 0) -> list:
    """``count`` states ``(q, v, a, tau)``: joints uniform in [-pi, pi], a floating base
    at a position in [-1, 1]^3 with a uniform random unit quaternion; v, a, tau standard
    normal (nv,)."""
    rng = np.random.default_rng(seed)
    limit = np.full(robot.dof, np.pi)
    states = []
    for _ in range(count):
        q = configuration.random_configuration(-limit, limit, robot.floating, rng)
        v, a, tau = rng.standard_normal((3, robot.nv))
        states.append((q, v, a, tau))
    return states


def _inputs(function, state):
    q, v, a, tau = state
    return tuple({"q": q, "v": v, "a": a, "t": tau}[key] for key in INPUTS[function])


def _error(value, reference) -> float:
    if isinstance(reference, dict):
        if set(value) != set(reference):
            return float("inf")
        return max((relative_error(value[k], reference[k]) for k in reference), default=0.0)
    if np.shape(value) != np.shape(reference):
        return float("inf")
    return relative_error(value, reference)


def comparison_checks(route, other, functions, states) -> list[Check]:
    """Each of ``functions`` of ``route`` against ``other`` at ``states``."""
    checks = []
    for function in functions:
        worst = 0.0
        for state in states:
            inputs = _inputs(function, state)
            worst = max(worst, _error(route(function, *inputs), other(function, *inputs)))
        tolerance = TOLERANCES.get(function, COMPARISON_TOLERANCE)
        checks.append(Check(f"{route.name}: {function} vs {other.name}", worst, tolerance))
    return checks


def _along(function, q, direction, floating):
    """d/de function(integrate(q, e direction)) at e = 0 (central differences)."""
    plus = function(configuration.integrate(q, direction, STEP, floating))
    minus = function(configuration.integrate(q, direction, -STEP, floating))
    if isinstance(plus, dict):
        return {k: (plus[k] - minus[k]) / (2 * STEP) for k in plus}
    return (np.asarray(plus) - np.asarray(minus)) / (2 * STEP)


def identity_checks(route, reference: ReferenceRoute, states, tolerance) -> list[Check]:
    """The identities of the module docstring for ``route`` (``reference`` gives the
    kinetic energy, the total mass and the world's gravity)."""
    robot = reference.robot
    floating, nv = robot.floating, robot.nv
    worst = dict.fromkeys(("symmetric", "definite", "energy", "tau", "fd", "h0", "g_com",
                           "g_dV", "com_jacobian", "jacobian", "skew"), 0.0)
    mass, gravity = reference.total_mass, reference.gravity
    for q, v, a, tau in states:
        M = np.asarray(route("M", q))
        worst["symmetric"] = max(worst["symmetric"], relative_error(M, M.T))
        smallest = float(np.linalg.eigvalsh((M + M.T) / 2).min() / np.abs(M).max())
        worst["definite"] = max(worst["definite"], 0.0 if smallest > 0 else 1.0 - smallest)
        worst["energy"] = max(worst["energy"], relative_error(0.5 * v @ M @ v,
                                                              reference.kinetic_energy(q, v)))
        h, g = np.asarray(route("h", q, v)), np.asarray(route("g", q))
        torque = np.asarray(route("tau", q, v, a))
        worst["tau"] = max(worst["tau"], relative_error(torque, M @ a + h))
        cancellation = max(1.0, (np.abs(torque).max() + np.abs(h).max())
                           / max(np.abs(M).max() * np.abs(a).max(), 1e-300))
        worst["fd"] = max(worst["fd"],
                          relative_error(route("fd", q, v, torque), a) / cancellation)
        worst["h0"] = max(worst["h0"], relative_error(route("h", q, np.zeros(nv)), g))
        jacobian = np.asarray(route("com_jacobian", q))
        worst["g_com"] = max(worst["g_com"], relative_error(-mass * jacobian.T @ gravity, g))
        basis = np.eye(nv)
        gradient = np.array([_along(lambda x: -mass * gravity @ route("com", x), q, e, floating)
                             for e in basis])
        worst["g_dV"] = max(worst["g_dV"], relative_error(gradient, g))
        moved = np.array([_along(lambda x: route("com", x), q, e, floating) for e in basis]).T
        worst["com_jacobian"] = max(worst["com_jacobian"], relative_error(moved, jacobian))
        frames = route("jacobian_world", q) if reference.frames else {}
        if frames:
            poses = route("fk", q)
            motions = [_along(lambda x: route("fk", x), q, e, floating) for e in basis]
        for name, frame_jacobian in frames.items():
            rotation = poses[name][:3, :3]
            columns = [np.concatenate([motion[name][:3, 3],
                                       numeric_vee(motion[name][:3, :3] @ rotation.T)])
                       for motion in motions]
            worst["jacobian"] = max(worst["jacobian"],
                                    relative_error(np.array(columns).T, frame_jacobian))
        derivative = _along(lambda x: np.asarray(route("M", x)), q, v, floating)
        coriolis = h - g - friction(robot, v)
        worst["skew"] = max(worst["skew"], relative_error(v @ derivative @ v, 2 * v @ coriolis))
    label = route.name
    return [
        Check(f"{label}: M symmetric", worst["symmetric"], tolerance),
        Check(f"{label}: M positive definite", worst["definite"], tolerance),
        Check(f"{label}: 1/2 v^T M v = kinetic energy", worst["energy"], tolerance),
        Check(f"{label}: tau = M a + h", worst["tau"], tolerance),
        Check(f"{label}: fd(tau(a)) = a", worst["fd"], FORWARD_DYNAMICS_TOLERANCE),
        Check(f"{label}: h(q, 0) = g(q)", worst["h0"], tolerance),
        Check(f"{label}: g = -m J_com^T g0", worst["g_com"], tolerance),
        Check(f"{label}: g = dV/dq (differences)", worst["g_dV"], DIFFERENCE_TOLERANCE),
        Check(f"{label}: J_com = d com/dq (differences)", worst["com_jacobian"],
              DIFFERENCE_TOLERANCE),
        Check(f"{label}: J_world = d fk/dq (differences)", worst["jacobian"],
              DIFFERENCE_TOLERANCE),
        Check(f"{label}: v^T Mdot v = 2 v^T (h - g - friction)", worst["skew"],
              DIFFERENCE_TOLERANCE),
    ]


def batch_checks(route, states) -> list[Check]:
    """Batched calls of a module (blocked kernels) against single calls."""
    dynamics, params = route.dynamics, route.params
    stacked = [np.array(column) for column in zip(*states)]
    worst = 0.0
    for function in INPUTS:
        batch = getattr(dynamics, function)(*_inputs(function, stacked), params=params)
        for index, state in enumerate(states):
            single = route(function, *_inputs(function, state))
            if isinstance(single, dict):
                error = max((relative_error(batch[k][index], single[k]) for k in single),
                            default=0.0)
            else:
                error = relative_error(batch[index], single)
            worst = max(worst, error)
    return [Check(f"{route.name}: batched = single (every function; blocked code)", worst,
                  BATCH_TOLERANCE)]


def tree_route_checks(route, reference, states, tolerance, pinocchio=None) -> list[Check]:
    """Every check of one route: against the reference (and Pinocchio), the identities."""
    functions = [f for f in INPUTS if f != "fk" or reference.robot.frames]
    if not reference.frames:
        functions = [f for f in functions if f not in FRAME_FUNCTIONS[1:]]
    checks = comparison_checks(route, reference, functions, states)
    if pinocchio is not None:
        checks += comparison_checks(route, pinocchio, functions, states)
    return checks + identity_checks(route, reference, states, tolerance)


def pinocchio_route(reference):
    """Pinocchio's route on the reference's model, or None when it is not installed."""
    try:
        import pinocchio
    except ImportError:
        log.info("pinocchio is not installed: the tree is checked without it")
        return None
    return PinocchioRoute(pinocchio, reference)


def numeric_robot(robot, seed: int = 0):
    """``(robot with its free parameters replaced by values, the values by name)``
    (values in [0.5, 2], :func:`~symdyn.checks.common.random_parameter_values`)."""
    parameters = random_parameter_values(robot, seed)
    return (robot.substitute(parameters) if parameters else robot), parameters


__all__ = ["COMPARISON_TOLERANCE", "batch_checks", "comparison_checks", "identity_checks",
           "numeric_robot", "pinocchio_route", "random_tree_states", "tree_route_checks"]
