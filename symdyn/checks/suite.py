"""``verify``: every check of a model, by its kind — the derivations against each other,
the numeric RNEA and the identities of dynamics, then the generated C and numba modules
(emitted into a temporary folder) against the model; a tree's programs and modules against
its numeric reference, Pinocchio and the identities (:mod:`symdyn.checks.tree`)."""
from __future__ import annotations

import tempfile

from .. import registry
from ..codegen.emission import emit
from ..codegen.tree_functions import jacobian_frames, tree_functions
from ..runtime import BACKENDS, load
from ..symbolic.derivation import derive
from .backends import backend_checks
from .common import DEFAULT_TOLERANCE
from .derivations import verify_robot
from .quadrotor import quadrotor_checks
from .tree import (batch_checks, comparison_checks, numeric_robot, pinocchio_route,
                   random_tree_states, tree_route_checks)
from .tree_references import ModuleRoute, ProgramRoute, ReferenceRoute


def verify(model, count: int = 5, seed: int = 0, tolerance: float = DEFAULT_TOLERANCE,
           backends: bool = True, show_progress: bool = False) -> list:
    """All checks of ``model`` at ``count`` random states (see the kind's ``verify`` slot).

    Returns
    -------
    list of Check
    """
    return registry.slot(model, "verify", "verify")(model, count, seed, tolerance, backends,
                                                    show_progress)


def _generated(model, equations):
    """Emit ``equations`` into a temporary folder and yield each backend's module."""
    with tempfile.TemporaryDirectory(prefix="symdyn-verify-") as folder:
        emit(equations, "all", folder)
        for backend in BACKENDS:
            yield load(f"{folder}/{model.name}", backend=backend)


def verify_manipulator(robot, count=5, seed=0, tolerance=DEFAULT_TOLERANCE, backends=True,
                       show_progress=False) -> list:
    """The three derivations, the RNEA and the identities; then, with ``backends``, the
    generated code of the Euler–Lagrange model against it."""
    lagrange = derive(robot, "lagrange", show_progress=show_progress)
    checks = verify_robot(robot, count=count, seed=seed, tolerance=tolerance,
                          derivations={"lagrange": lagrange}, show_progress=show_progress)
    if backends:
        for dynamics in _generated(robot, lagrange):
            checks += backend_checks(lagrange, dynamics, count=count, seed=seed)
    return checks


def verify_quadrotor(quadrotor, count=5, seed=0, tolerance=DEFAULT_TOLERANCE,
                     backends=True, show_progress=False) -> list:
    """Hover, generated f against the model, A and B against differences, the mixer
    (the checks run on the generated code, so ``backends`` does not apply)."""
    model = derive(quadrotor)
    checks = []
    for dynamics in _generated(quadrotor, model):
        checks += quadrotor_checks(model, dynamics, count, seed)
    return checks


def verify_tree(robot, count=5, seed=0, tolerance=DEFAULT_TOLERANCE, backends=True,
                show_progress=False) -> list:
    """A kinematic tree's functions (the straight-line programs evaluated numerically, then,
    with ``backends``, the emitted C and numba modules) against the numeric reference and
    Pinocchio (when installed), and the identities (:mod:`symdyn.checks.tree`); free
    parameters get random values in [0.5, 2]."""
    equations = derive(robot, show_progress=show_progress)
    numeric, parameters = numeric_robot(robot, seed)
    reference = ReferenceRoute(numeric, jacobian_frames(equations))
    pinocchio = pinocchio_route(reference)
    states = random_tree_states(robot, count, seed)
    checks = []
    if pinocchio is not None:
        checks += comparison_checks(reference, pinocchio, ("M", "h", "g", "tau", "fd", "com"),
                                    states)
    programs = ProgramRoute(equations, tree_functions(equations), parameters)
    checks += tree_route_checks(programs, reference, states, tolerance, pinocchio)
    if backends:
        for dynamics in _generated(robot, equations):
            route = ModuleRoute(dynamics, parameters)
            checks += tree_route_checks(route, reference, states, tolerance, pinocchio)
            checks += batch_checks(route, states)
    return checks
