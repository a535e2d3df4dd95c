"""The derivatives of a tree's inverse and forward dynamics as straight-line programs, in
Pinocchio's conventions (``computeRNEADerivatives``, ``computeABADerivatives``).

dtau
----
The RNEA program of :mod:`symdyn.programs.tree_dynamics` is differentiated by the chain
rule over its assignments (:func:`symdyn.programs.derivatives.jacobian_program`, reverse
mode, as a manipulator's ``dtau``), with respect to every entry of q (nq) and v (nv),
``a`` held fixed.  The derivative with respect to the configuration is then taken in the
**tangent space** as Pinocchio does: column k of ``dtau_dq`` is d/de tau(integrate(q,
e e_k), v, a) at e = 0 (:func:`symdyn.runtime.configuration.integrate`), that is

    dtau_dq = (dtau/dq) T(q),    T = dq/de  (nq, nv),

with T the identity for one-dof joints and, for a free flyer (q = (p, x y z w), tangent
(dv, dw) in the base frame, integrate = M exp(e)), dp/d(dv) = R and
d(x y z w)/d(dw) = 1/2 [[w 1 + [u]x], [-u^T]], u = (x, y, z): the quaternion moves along
its sphere, on which the program's rotation formula is exact, so the derivative is the
one of the rotation itself.  ``dtau_dv`` is dtau/dv (the base twist in the base frame,
then the joint rates); dtau/da is M, not formed here.

dfd
---
a = fd(q, v, tau) by the tree-sparse L^T D L solve (:mod:`symdyn.programs.tree_factorisation`),
then the dtau program at that a (its entries symbols of the solve, held fixed in the
differentiation), then, from tau(q, v, fd(q, v, tau)) = tau,

    ddq_dq = -M^-1 dtau_dq,   ddq_dv = -M^-1 dtau_dv,   ddq_dtau = M^-1,

each column of the first two one more solve with the same factor (the program names the
factor once; repeated factorisation steps are the same assignments), and M^-1 from the
factor's inverse X = L^-1, which has L's tree sparsity (:func:`ltdl_inverse`: its lower
triangle once, mirrored; about half the operations of nv solves with unit columns).  The
solves cost fewer operations than a dense product -M^-1 dtau: a solve with L and L^T
touches L's non-zeros (99 on Solo12, nv = 18) and skips the zero rows of dtau's columns,
where M^-1 times a column costs nv per non-zero.  The emitted function runs value
numbering over M's, h's and this program (:func:`symdyn.programs.program.value_numbered`):
the RNEA at the solution repeats the kinematics of h's.

Friction: ``tau`` and ``h`` of a tree include the URDF's viscous damping and Coulomb
friction (``tau_k += d_k v_k + f_k sign(v_k)``), so dtau_dv has d_k on its diagonal and
sign(v_k) has derivative zero (the one-sided value away from v_k = 0, as a manipulator's
dtau); the derivatives are those of the emitted ``tau`` and ``fd``.  Pinocchio's RNEA has no
friction: the two agree where the model has none.
"""
from __future__ import annotations

import sympy

from .derivatives import jacobian_program
from .program import Program
from .tree_bodies import tree_bodies
from .tree_dynamics import rnea_program
from .tree_factorisation import ltdl_factor_program, ltdl_solve_factored


def tangent_map(robot, q) -> sympy.Matrix:
    """T = dq/de (nq, nv) at e = 0 of q(e) = integrate(q, e), in terms of ``q``: the
    identity for the joints; a free flyer's position turns with R, its quaternion moves by
    1/2 (x y z w) (x) (dw, 0)."""
    matrix = sympy.zeros(robot.nq, robot.nv)
    start_q, start_v = (7, 6) if robot.floating else (0, 0)
    for k in range(robot.dof):
        matrix[start_q + k, start_v + k] = sympy.Integer(1)
    if robot.floating:
        rotation = tree_bodies(robot, q).base_rotation
        x, y, z, w = q[3:7]
        half = sympy.Rational(1, 2)
        matrix[0:3, 0:3] = rotation
        matrix[3:7, 3:6] = half * sympy.Matrix([[w, -z, y], [z, w, -x], [-y, x, w],
                                                [-x, -y, -z]])
    return matrix


def _tangent_columns(program, jacobian, tangent) -> sympy.Matrix:
    """``jacobian`` (rows, nq) times ``tangent`` (nq, nv), every product named, zeros
    skipped."""
    rows, (inner, columns) = jacobian.shape[0], tangent.shape
    result = sympy.zeros(rows, columns)
    for column in range(columns):
        factors = [(k, tangent[k, column]) for k in range(inner) if tangent[k, column] != 0]
        for row in range(rows):
            terms = [jacobian[row, k] * value for k, value in factors if jacobian[row, k] != 0]
            if terms:
                result[row, column] = program.name(sympy.Add(*terms))
    return result


def tree_torque_derivatives(robot, q, v, torque, program: Program):
    """dtau_dq (tangent space) and dtau_dv of a tree's RNEA program (module docstring).

    Parameters
    ----------
    robot : symdyn.model.tree.TreeRobot
    q, v : sequences of nq and nv symbols
    torque : (assignments, torques)
        The RNEA program (:func:`~symdyn.programs.tree_dynamics.rnea_program`) and its nv
        torques; symbols of ``a`` (or values it was given) are held fixed.
    program : Program
        Receives the program's assignments and the derivatives; its names must not collide
        with the RNEA program's.

    Returns
    -------
    program : Program
    dtau_dq, dtau_dv : sympy.Matrix
        (nv, nv) each: dtau_i / de_j along integrate(q, e), and dtau_i / dv_j (N/rad,
        N m/rad, ... as Pinocchio's).
    """
    assignments, torques = torque
    nq = robot.nq
    program, jacobian = jacobian_program(assignments, torques, [*q, *v], program)
    dtau_dq = _tangent_columns(program, jacobian[:, :nq], tangent_map(robot, q))
    return program, dtau_dq, jacobian[:, nq:]


def tree_torque_derivatives_program(robot, q, v, a, reserved, prefix: str = "wdt"):
    """The program of ``dtau(q, v, a)``: a fresh RNEA program, then
    :func:`tree_torque_derivatives`.

    Returns
    -------
    program : Program
    dtau_dq, dtau_dv : sympy.Matrix (nv, nv)
    """
    steps, torques = rnea_program(robot, q, v, a, program=Program(prefix + "r", reserved))
    taken = [*reserved, *(symbol for symbol, _ in steps.assignments)]
    return tree_torque_derivatives(robot, q, v, (steps.assignments, torques),
                                   Program(prefix, taken))


def tree_forward_dynamics_derivatives_program(robot, a, tau, mass_matrix, bias, dtau,
                                              reserved, prefix: str = "wdf"):
    """The program of ``dfd(q, v, tau)`` after M's and h's programs (module docstring).

    Parameters
    ----------
    robot : symdyn.model.tree.TreeRobot
    a, tau : sequences of nv symbols
        The acceleration symbols of ``dtau`` and the input torques.
    mass_matrix : sympy.Matrix
        M (nv, nv) in terms of its program's symbols (which must come first in the
        emitted function).
    bias : sequence of nv sympy.Expr
        h = C v + g + friction, in terms of its program's symbols.
    dtau : (assignments, dtau_dq, dtau_dv)
        The program of :func:`tree_torque_derivatives_program` and its two matrices, in
        terms of ``a``: used with ``a`` replaced by fd's solution.
    reserved : sequence of sympy.Symbol
        The names taken (inputs, parameters, M's, h's and dtau's programs).

    Returns
    -------
    program : Program
        The solve for a, dtau's program at it and the solves with M's factor.
    acceleration : list of nv sympy.Expr
        a = fd(q, v, tau).
    ddq_dq, ddq_dv, ddq_dtau : sympy.Matrix (nv, nv)
    """
    nv = robot.nv
    program = Program(prefix, reserved)
    factor = ltdl_factor_program(robot, mass_matrix, program)
    acceleration = program.vector(ltdl_solve_factored(
        factor, [t - b for t, b in zip(tau, bias)], program))
    at_solution = dict(zip(a, acceleration))
    assignments, dtau_dq, dtau_dv = dtau
    first = len(program.assignments)
    # dtau's assignments with a replaced by the solution; named again after them
    moved = [(symbol, value.xreplace(at_solution)) for symbol, value in assignments]
    columns = []
    for matrix in (dtau_dq, dtau_dv):
        matrix = matrix.xreplace(at_solution)
        solved = [ltdl_solve_factored(factor, list(matrix[:, j]), program) for j in range(nv)]
        columns.append(sympy.Matrix(nv, nv, lambda i, j: -solved[j][i]))
    program.assignments[first:first] = moved
    return program, acceleration, *columns, ltdl_inverse(factor, program)


def ltdl_inverse(factor, program: Program) -> sympy.Matrix:
    """M^-1 = X D^-1 X^T from the factor M = L^T D L, X = L^-1, named in ``program``.

    X is unit lower triangular with L's tree sparsity (X_ij non-zero only for j an
    ancestor of i: row i of L X = I is X_i = e_i - sum over the ancestors k of i of
    L_ik X_k), so (M^-1)_ik = sum over the common ancestors j of i and k (each included)
    of X_ij X_kj / D_jj; the lower triangle is formed and mirrored (each entry computed
    once, where nv solves with unit columns compute both halves).
    """
    parents, inverses = factor.parents, factor.inverses
    n = len(parents)
    paths = []                                     # i, then its ancestors to the root
    for i in range(n):
        path, j = [], i
        while j >= 0:
            path.append(j)
            j = parents[j]
        paths.append(path)
    rows = []
    for i in range(n):
        row = {i: sympy.Integer(1)}
        for k in paths[i][1:]:
            entry = factor.get(i, k)
            if entry == 0:
                continue
            for j, value in rows[k].items():
                row[j] = row.get(j, sympy.Integer(0)) - entry * value
        rows.append({j: program.name(value) for j, value in row.items() if value != 0})
    scaled = [{j: program.name(value * inverses[j]) for j, value in row.items()}
              for row in rows]
    inverse = sympy.zeros(n, n)
    for i in range(n):
        for k in range(i + 1):
            terms = [rows[i][j] * scaled[k][j] for j in scaled[k] if j in rows[i]]
            if terms:
                inverse[i, k] = inverse[k, i] = program.name(sympy.Add(*terms))
    return inverse

__all__ = ["ltdl_inverse", "tangent_map", "tree_forward_dynamics_derivatives_program",
           "tree_torque_derivatives", "tree_torque_derivatives_program"]
