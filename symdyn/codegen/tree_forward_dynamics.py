"""A tree's emitted ``fd(q, v, tau)``: M^-1 (tau - h) by the tree-sparse L^T D L of M
(after the CRBA of M and the RNEA of h; :mod:`symdyn.programs.tree_factorisation`), or
by the articulated-body algorithm (:mod:`symdyn.programs.tree_articulated`), whichever
straight-line program is cheaper: fewer operations, the ABA's weighted by 0.9.

``equations.fd_method`` picks it: ``"ltdl"``, ``"aba"`` or ``"auto"`` (the default):
both programs are built and their live assignments counted (multiplications, additions
and divisions, :meth:`~symdyn.programs.optimisation.Block.operation_counts`; the sines
and cosines of the joint angles are left out, both compute each once); the ABA is
emitted where :data:`ABA_WEIGHT` times its count is below the L^T D L's, else the L^T D L.
The counts depend on the robot alone, so the choice is deterministic; the ``fd``
FunctionSpec carries it (``fd_method``, in words ``fd_factorisation``) and the counts
(``fd_operation_counts``) as its ``manifest_fields``, which the manifest is written from:
the manifest says what was emitted, and nothing is remembered between calls.

The L^T D L's cost grows with the sum of the squared depths (a floating base adds six to
every depth), the ABA's linearly with the bodies: TALOS (32 joints) has 10 771 operations
by the ABA against 13 423, G1 (29) 11 474 against 14 295, ANYmal (12) 4 241 against
3 964, Solo12 (12) 3 711 against 3 551.  Timed side by side
(``benchmarks/tree_fd_methods.py``, generated C called from C, least of 3-5 rounds on a
shared machine), the ABA's code ran faster per operation on every robot: single state
0.79 against 0.82 us on Solo12, 0.88 against 0.94 us on ANYmal, 2.31 against 3.54 us on
TALOS (per operation 0.81 - 0.90 of the L^T D L's time; blocked 0.90 - 0.96), hence the
weight.  A small fixed-base tree keeps the L^T D L (5 joints: 617 against 1 027).
"""
from __future__ import annotations

from fractions import Fraction

from ..errors import SymdynError
from ..programs.optimisation import Block
from ..programs.program import Program, live_assignments
from ..programs.tree_articulated import aba_program
from ..programs.tree_factorisation import ltdl_solve_program
from .functions import FunctionSpec

#: The values of ``equations.fd_method``.
FD_METHODS = ("auto", "ltdl", "aba")
#: What the manifest's ``fd_factorisation`` says of each method.
DESCRIPTIONS = {"ltdl": "tree-sparse LTDL of M (straight-line, no check)",
                "aba": "articulated-body algorithm (straight-line, no check)"}
#: The ABA's count is weighted by this against the L^T D L's (module docstring).
ABA_WEIGHT = Fraction(9, 10)


def requested_method(equations) -> str:
    """``equations.fd_method`` (``"auto"`` where the equations have none); one
    SymdynError for another value."""
    method = getattr(equations, "fd_method", "auto")
    if method not in FD_METHODS:
        raise SymdynError(f"{equations.robot.name}: fd_method {method!r}: expected one of "
                          + ", ".join(FD_METHODS))
    return method


def arithmetic(assignments, outputs) -> int:
    """Multiplications, additions and divisions of the live ``assignments`` of
    ``outputs``."""
    counts = Block(tuple(live_assignments(list(assignments), outputs)),
                   tuple(outputs)).operation_counts()
    return counts["multiplications"] + counts["additions"] + counts["divisions"]


def weighted(method: str, count: int) -> Fraction:
    """What the choice compares: ``count`` times :data:`ABA_WEIGHT` for the ABA."""
    return count * ABA_WEIGHT if method == "aba" else Fraction(count)


def forward_dynamics_spec(equations, reserved, mass, bias) -> FunctionSpec:
    """The ``fd`` function: ``mass`` = (CRBA program, M), ``bias`` = (RNEA program, h) as
    the ``M`` and ``h`` functions have them."""
    robot, nv = equations.robot, equations.robot.nv
    (mass_program, mass_matrix), (bias_program, bias_forces) = mass, bias
    method = requested_method(equations)
    programs, counts = {}, {}
    if method in ("auto", "ltdl"):
        solve = Program("wf", reserved)
        acceleration = ltdl_solve_program(
            robot, mass_matrix, [t - b for t, b in zip(equations.tau, bias_forces)], solve)
        steps = mass_program.assignments + bias_program.assignments + solve.assignments
        programs["ltdl"] = (tuple(steps), tuple(acceleration))
    if method in ("auto", "aba"):
        articulated, acceleration = aba_program(robot, equations.q, equations.v,
                                                equations.tau, Program("wa", reserved))
        programs["aba"] = (tuple(articulated.assignments), tuple(acceleration))
    for name, (steps, outputs) in programs.items():
        counts[name] = arithmetic(steps, outputs)
    chosen = min(programs, key=lambda name: (weighted(name, counts[name]), name != "ltdl"))
    steps, outputs = programs[chosen]
    how = ("by the tree-sparse L^T D L factor of M" if chosen == "ltdl"
           else "by the articulated-body algorithm")
    return FunctionSpec("fd", ("q", "v", "tau"), (nv,), outputs,
                        f"forward dynamics a = M^-1 (tau - h) {how}, (nv,)",
                        assignments=steps,
                        manifest_fields=tuple(fd_manifest(chosen, counts).items()))


def fd_manifest(method: str, counts: dict) -> dict:
    """What the manifest says of ``fd`` emitted by ``method``: ``fd_method``,
    ``fd_factorisation`` (in words) and ``fd_operation_counts`` (``counts``: the
    operations of each program built)."""
    return {"fd_method": method, "fd_factorisation": DESCRIPTIONS[method],
            "fd_operation_counts": dict(counts)}


__all__ = ["ABA_WEIGHT", "DESCRIPTIONS", "FD_METHODS", "arithmetic", "fd_manifest",
           "forward_dynamics_spec", "requested_method", "weighted"]
