"""``derive``: the single entry point to the derivations of every model kind."""
from __future__ import annotations

import logging
import time

import sympy

from .conventions import (assemble_torque, coriolis_from_christoffel, friction_vector,
                          joint_symbols)
from .equations import Deferred, EquationsOfMotion
from .scope import scoped
from .. import registry
from ..errors import SymdynError
from ..model.mimic import coupling
from .jacobian import derive_jacobian
from .lagrange import derive_lagrange
from .newton_euler import derive_newton_euler

log = logging.getLogger(__name__)

METHODS = ("lagrange", "jacobian", "newton-euler")


@scoped
def derive(robot, method: str = "lagrange", show_progress: bool = False):
    """Derive the closed-form equations of motion of ``robot``.

    Parameters
    ----------
    robot : Robot or Quadrotor
        Any model whose kind has a ``derive`` slot in :mod:`symdyn.registry`.
    method : {"lagrange", "jacobian", "newton-euler"}
        For a manipulator: ``lagrange``, the matrix Euler–Lagrange form (U_ij, J_i);
        ``jacobian``, D(q) from the COM Jacobians; ``newton-euler``, the symbolic recursive
        Newton–Euler.  A quadrotor is always derived by Newton–Euler on its body.
    show_progress : bool
        Show a progress bar on stderr for stages that take more than a second.

    Returns
    -------
    EquationsOfMotion
        (or the :class:`~symdyn.symbolic.quadrotor.QuadrotorModel` of a quadrotor).
    """
    return registry.slot(robot, "derive", "derive")(robot, method, show_progress)


def derive_manipulator(robot, method: str = "lagrange",
                       show_progress: bool = False) -> EquationsOfMotion:
    """The equations of motion of a manipulator by ``method`` (see :func:`derive`)."""
    if method not in METHODS:
        raise SymdynError(f"unknown method {method!r}; expected one of {', '.join(METHODS)}")
    coupled = coupling(robot)
    if coupled is not None:
        return _reduced(robot, coupled, derive_manipulator(coupled.full, method,
                                                           show_progress))
    start = time.perf_counter()
    q, dq, ddq = joint_symbols(robot.dof)
    if method == "lagrange":
        parts = derive_lagrange(robot, q, dq, show_progress)
    elif method == "jacobian":
        parts = derive_jacobian(robot, q, dq, show_progress)
    else:
        parts = derive_newton_euler(robot, q, dq, ddq, show_progress)
    friction = friction_vector(robot, dq)
    timings = {}
    closed = _ClosedForms(parts, friction, dq, ddq, timings)
    elapsed = time.perf_counter() - start
    timings["derive"] = elapsed
    log.info("derived %s by %s in %.2f s (M, C, g, tau when first read)", robot.name,
             method, elapsed)
    return EquationsOfMotion(
        robot=robot, method=method, q=q, dq=dq, ddq=ddq, params=robot.parameters,
        M=closed.mass_matrix, C=closed.coriolis, christoffel=parts["christoffel"],
        g=closed.gravity, friction=sympy.ImmutableMatrix(friction), tau=closed.torque,
        timings=timings)


class _ClosedForms:
    """M, C, g and tau of one derivation as :class:`~symdyn.symbolic.equations.Deferred`
    matrices, each formed when first read: M and g from a derivation's ``parts`` (a
    matrix, or a function of no arguments that forms it), C from the Christoffel symbols,
    tau from the derivation's ``rigid_torque`` (plus friction) where it has one, else
    M ddq + C dq + g + friction."""

    def __init__(self, parts, friction, dq, ddq, timings):
        def formed(part):
            return part if callable(part) else lambda: part

        self.mass_matrix = _deferred(formed(parts["M"]), timings)
        self.gravity = _deferred(formed(parts["g"]), timings)
        self.coriolis = _deferred(lambda: coriolis_from_christoffel(parts["christoffel"], dq),
                                  timings)
        if "rigid_torque" in parts:
            self.torque = _deferred(lambda: parts["rigid_torque"] + friction, timings)
        else:
            self.torque = _deferred(lambda: assemble_torque(
                self.mass_matrix.value(), self.coriolis.value(), self.gravity.value(),
                friction, dq, ddq), timings)


def _deferred(function, timings) -> Deferred:
    """``function()``'s matrix, immutable, formed when first read."""
    return Deferred(lambda: sympy.ImmutableMatrix(function()), timings)


def _reduced(robot, coupled, full) -> EquationsOfMotion:
    """The equations of motion of a robot with mimic joints from those of its chain with
    every joint independent (``full``, in q1..qN): at q_full = G q + b, v_full = G dq,
    a_full = G ddq, M = G^T M G, c^r_ijk = G_ai G_bj G_lk c_abl, C from those,
    g = G^T g, friction = G^T friction, tau = G^T tau (:mod:`symdyn.model.mimic`)."""
    start = time.perf_counter()
    q, dq, ddq = joint_symbols(robot.dof)
    # one simultaneous substitution: full symbols that share a name with reduced ones are
    # replaced at once, never twice
    values = dict(zip(full.q, coupled.positions(q)))
    values.update(zip(full.dq, coupled.rates(dq)))
    values.update(zip(full.ddq, coupled.rates(ddq)))

    def at(matrix):
        return sympy.Matrix(matrix).xreplace(values)

    christoffel = coupled.reduce_christoffel(
        [[[entry.xreplace(values) for entry in row] for row in plane]
         for plane in full.christoffel])
    timings = dict(full.timings, reduce=time.perf_counter() - start)

    return EquationsOfMotion(
        robot=robot, method=full.method, q=q, dq=dq, ddq=ddq, params=robot.parameters,
        M=_deferred(lambda: coupled.reduce_matrix(at(full.M)), timings),
        C=_deferred(lambda: coriolis_from_christoffel(christoffel, dq), timings),
        christoffel=christoffel, g=_deferred(lambda: coupled.reduce_vector(at(full.g)), timings),
        friction=sympy.ImmutableMatrix(coupled.reduce_vector(at(full.friction))),
        tau=_deferred(lambda: coupled.reduce_vector(at(full.tau)), timings),
        timings=timings)
