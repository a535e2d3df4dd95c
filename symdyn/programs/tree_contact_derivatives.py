"""The derivatives of a contact set's constrained dynamics (:mod:`symdyn.programs.tree_contacts`)
with respect to q (tangent space), v and tau, as one straight-line program: Pinocchio's
``computeConstraintDynamicsDerivatives`` after ``constraintDynamics`` with LOCAL contacts,
mu = 0, no Baumgarte terms (:mod:`symdyn.numeric.contact_derivatives` is the numeric
reference).

Route (Carpentier and Mansard 2018, Pinocchio's)
------------------------------------------------
The accelerations a and contact forces lambda (m) zero the residuals

    F1(q, v, a, lambda) = rnea(q, v, a) - J(q)^T lambda         (= tau),
    F2(q, v, a)         = J(q) a + gamma(q, v)                  (= 0),

``J`` the stacked LOCAL contact rows, ``J a + gamma`` the contact rows' acceleration (a
point's classical acceleration, a 6-D frame's spatial one): with lambda fixed in the contact
frames, F1 is the RNEA with the contact forces as external forces on the frames.  By the
implicit-function theorem, for x = q (tangent), v, tau,

    [ M  -J^T ] [ da/dx      ]   [ dtau/dx - dF1/dx ]
    [ J   0   ] [ dlambda/dx ] = [ -dF2/dx          ],

which the Schur complement of the contact dynamics solves with its own pieces (the
tree-sparse L^T D L of M, Y = M^-1 J^T, the Cholesky factor of G = J Y), column by column:

    dlambda = G^-1 (r2 - Y^T r1),     da = M^-1 (r1 + J^T dlambda),

with r1 = -dF1/dx_j (e_j for tau) and r2 = -dF2/dx_j (0 for tau).  dF1 and dF2 are the
reverse-mode derivatives of their program (:func:`symdyn.programs.derivatives.jacobian_program`)
at fixed a and lambda, taken in the tangent space of the configuration as ``dtau``'s
(:func:`symdyn.programs.tree_derivatives.tree_torque_derivatives`); a and lambda are then
replaced by the contact dynamics' solution (as ``dfd`` does with fd's).  Friction is in
``rnea`` as in the emitted ``contact_dynamics`` (Pinocchio's has none).
"""
from __future__ import annotations

from typing import NamedTuple

import sympy

from .program import Program
from .tree_bodies import tree_bodies
from .tree_contacts import (_cholesky_factor, _cholesky_substitute, _contact_rows, _delassus,
                            _dot, _jacobian_rows, contact_dynamics_program)
from .tree_derivatives import tree_torque_derivatives
from .tree_dynamics import rnea_program
from .tree_factorisation import ltdl_factor_program, ltdl_solve_factored
from .tree_kinematics import WorldPlacements

ZERO = sympy.Integer(0)


class ContactDerivatives(NamedTuple):
    """The program's results, Pinocchio's names: ``acceleration`` (nv) and ``forces`` (m)
    of the contact dynamics, ``ddq_dq``, ``ddq_dv``, ``ddq_dtau`` (nv, nv) and
    ``dlambda_dq``, ``dlambda_dv``, ``dlambda_dtau`` (m, nv), sympy.Matrix each."""

    acceleration: list
    forces: list
    ddq_dq: sympy.Matrix
    ddq_dv: sympy.Matrix
    ddq_dtau: sympy.Matrix
    dlambda_dq: sympy.Matrix
    dlambda_dv: sympy.Matrix
    dlambda_dtau: sympy.Matrix


def _residual_derivatives(robot, q, v, a, forces, contacts, reserved, prefix):
    """(program, dF_dq, dF_dv): the residuals (F1, F2) of the module docstring at the
    symbols ``a`` and ``forces`` (held fixed), differentiated by q (tangent) and v."""
    steps = Program(prefix + "r", reserved)
    _, torques = rnea_program(robot, q, v, a, program=steps)
    world = WorldPlacements(steps, robot, tree_bodies(robot, q))
    rows, gamma = _contact_rows(robot, q, v, contacts, steps, world)
    nv = robot.nv
    first = [torques[i] - sum((row[i] * force for row, force in zip(rows, forces)
                               if row[i] != 0), ZERO) for i in range(nv)]
    second = [_dot(row, a) + drift for row, drift in zip(rows, gamma)]
    taken = [*reserved, *(symbol for symbol, _ in steps.assignments)]
    return tree_torque_derivatives(robot, q, v, (steps.assignments, first + second),
                                   Program(prefix, taken))


def contact_dynamics_derivatives_program(robot, q, v, tau, a, contacts, reserved,
                                         prefix: str = "wqd"):
    """The contact dynamics of ``contacts`` and its derivatives (module docstring).

    Parameters
    ----------
    robot : symdyn.model.tree.TreeRobot
    q, v, tau : sequences of symbols (nq, nv, nv)
    a : sequence of nv symbols
        Stand-ins for the accelerations in the residuals' program (replaced by the
        solution); not inputs of the result.
    contacts : sequence of (frame name, ``'3d'`` or ``'6d'``)
    reserved : sequence of sympy.Symbol
        The names taken (inputs, parameters).
    prefix : str
        Stem of the program's names (``prefix``, ``prefix + 'r'`` ... are used).

    Returns
    -------
    assignments : list of (sympy.Symbol, sympy.Expr)
        In order: the contact dynamics, the residuals' derivatives at its solution, the
        solves.
    derivatives : ContactDerivatives
    """
    nv = robot.nv
    solution = Program(prefix + "s", reserved)
    acceleration, forces = contact_dynamics_program(robot, q, v, tau, contacts, solution)
    # the Schur pieces again, in the same program: the same assignments, named once
    mass_matrix, rows = _jacobian_rows(robot, q, contacts, solution)
    columns, delassus = _delassus(robot, mass_matrix, rows, solution)
    factor = ltdl_factor_program(robot, mass_matrix, solution)
    lower, inverses = _cholesky_factor(solution, delassus)
    size = len(rows)
    stand_ins = [sympy.Symbol(f"{prefix}l{k}", real=True) for k in range(size)]
    taken = [*reserved, *stand_ins, *(symbol for symbol, _ in solution.assignments)]
    steps, residual_dq, residual_dv = _residual_derivatives(robot, q, v, a, stand_ins,
                                                            contacts, taken, prefix + "g")
    at_solution = {**dict(zip(a, acceleration)), **dict(zip(stand_ins, forces))}
    moved = [(symbol, value.xreplace(at_solution)) for symbol, value in steps.assignments]
    taken += [symbol for symbol, _ in moved]
    solves = Program(prefix + "k", taken)

    def solve(first, second):
        """(da, dlambda) of the KKT system with right-hand side (first, second)."""
        first = solves.vector(first)
        right = [s - _dot([column[i] for i in range(nv)], first)
                 for s, column in zip(second, columns)]
        change = _cholesky_substitute(solves, lower, inverses, solves.vector(right))
        torque = [first[i] + _dot([row[i] for row in rows], change) for i in range(nv)]
        return ltdl_solve_factored(factor, torque, solves), change

    blocks = []
    for matrix in (residual_dq, residual_dv):
        matrix = matrix.xreplace(at_solution)
        blocks.append([solve([-matrix[i, j] for i in range(nv)],
                             [-matrix[nv + r, j] for r in range(size)]) for j in range(nv)])
    blocks.append([solve([sympy.Integer(int(i == j)) for i in range(nv)], [ZERO] * size)
                   for j in range(nv)])
    matrices = []
    for part, rows_count in ((0, nv), (1, size)):
        for block in blocks:
            matrices.append(sympy.Matrix(rows_count, nv, lambda i, j: block[j][part][i]))
    assignments = solution.assignments + moved + solves.assignments
    return assignments, ContactDerivatives(acceleration, forces, *matrices)


__all__ = ["ContactDerivatives", "contact_dynamics_derivatives_program"]
