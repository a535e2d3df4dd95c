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
then the joint rates); dtau/da is M, not formed here.  (A free flyer's emitted ``dtau``
takes its base's columns in closed form instead and runs the chain rule in forward
(tangent) mode, below.)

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
where M^-1 times a column costs nv per non-zero.  A leg joint's column lives on the base and
its own leg, and so does w = D^-1 L^-T b: the other legs' entries of x = X w take the
base's six entries of their rows of X (:func:`~.tree_factorisation.inverse_factor_rows`,
formed once for M^-1 too) instead of L's recurrence over all their ancestors.  The emitted function runs value
numbering over M's, h's and this program (:func:`symdyn.programs.program.value_numbered`):
the RNEA at the solution repeats the kinematics of h's.

Free flyer
----------
A free flyer's configuration and linear velocity enter the RNEA only through its base's
classical acceleration a_lin + w x v_lin + c, c = R^T (-g) (the base frame's acceleration by
-g; :func:`~symdyn.programs.tree_dynamics.base_motion`): the dynamics are the same in every
base placement but for gravity's direction.  Turning the base by e (R exp(e)) turns c into
exp(-[e]x) c = c + [c]x e, so that, with dtau/da_lin = M[:, 0:3] (one more variable of the
reverse mode, where the quaternion's four and v_lin's three are no longer differentiated),

    dtau_dq[:, 0:3] = 0,   dtau_dq[:, 3:6] = M[:, 0:3] [c]x,   dtau_dv[:, 0:3] = M[:, 0:3] [w]x,

and -M^-1 M[:, 0:3] picks the linear rows of the identity: ddq_dq[:, 3:6] = -[c]x and
ddq_dv[:, 0:3] = -[w]x in rows 0:3, zero in the other rows, and ddq_dq[:, 0:3] = 0, with no
solve (nine of the 2 nv columns).  The remaining variables (the joints' q, w, the joints' v,
a_lin) are differentiated in forward mode: each joint's q and v move its subtree's
kinematics and its ancestors' wrenches only, where reverse mode carries every torque's
adjoint through the base's kinematics.  Solo12's operations (emitted C, counted by
``symdyn emit --stats``): dtau 12 465 -> 10 801 (reverse mode with the closed columns:
11 881), dfd 27 693 -> 22 108 (24 301 in reverse mode), 21 676 with the solves' last step
through X's rows (below).

Emitted C: ``dfd`` is marked ``early_stores`` (:mod:`symdyn.codegen.store_placement`): its
temporaries in the order the outputs demand them (the forward mode makes all 27
directions' tangents of one step together and the solves come last; demand order computes
each value right before its first consumer) and each output stored right after its value,
the pointers ``restrict``, instead of 990 values live until the stores at the end.  The
arithmetic is unchanged (bit-identical results at 50 states, single and batch).  Solo12,
gcc 12 -O2, side by side on a loaded machine (``benchmarks/tree_dfd_speed.py``, best of 15
alternating processes, two runs): dfd 5.61 -> 5.30 us with the stores moved, 5.06 us with
the demand order too; 5.56 -> 4.99 us (blocked 1.83 -> 1.68 us per state) in the second.
``dtau`` gained nothing measurable (2.57 -> 2.57 us with the stores moved, 2.54 -> 2.69 us
with the demand order: noise or worse) and is left as it was.  Operation counts are the
same (dfd 21 676): the three base angular-velocity columns are most of what is left
(forward mode about 1 400 operations each and a dense solve of about 400, against about
350 and 260 for a leg joint's column).

Friction: ``tau`` and ``h`` of a tree include the URDF's viscous damping and Coulomb
friction (``tau_k += d_k v_k + f_k sign(v_k)``), so dtau_dv has d_k on its diagonal and
sign(v_k) has derivative zero (the one-sided value away from v_k = 0, as a manipulator's
dtau); the derivatives are those of the emitted ``tau`` and ``fd``.  Pinocchio's RNEA has no
friction: the two agree where the model has none.
"""
from __future__ import annotations

import sympy

from ..model.spatial import skew
from .derivatives import jacobian_program
from .body_frames import NamedVectors
from .program import Program
from .tree_bodies import tree_bodies
from .tree_dynamics import rnea_program
from .tree_factorisation import (inverse_factor_rows, ltdl_factor_program,
                                 ltdl_solve_factored)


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
    if robot.floating:
        return free_flyer_torque_derivatives(robot, q, v, a, (steps.assignments, torques),
                                             Program(prefix, taken))
    return tree_torque_derivatives(robot, q, v, (steps.assignments, torques),
                                   Program(prefix, taken))


def base_gravity(robot, q, program: Program) -> list:
    """c = R^T (-g) (3): the world's acceleration by -g in a free flyer's base frame, as the
    RNEA's base motion names it (:func:`~symdyn.programs.tree_dynamics.base_motion`)."""
    gravity = [-x for x in robot.gravity]
    if all(x == 0 for x in gravity):
        return [sympy.Integer(0)] * 3
    return NamedVectors(program).matrix_vector(tree_bodies(robot, q).base_rotation.T,
                                               gravity)


def _named_product(program, left, right) -> sympy.Matrix:
    """``left`` times ``right``, each non-zero entry named."""
    product = left * right
    return product.applyfunc(lambda entry: program.name(entry) if entry != 0 else entry)


def free_flyer_torque_derivatives(robot, q, v, a, torque, program: Program):
    """dtau_dq (tangent space) and dtau_dv of a tree on a free flyer, its base's columns in
    closed form (the module docstring's *free flyer*); the arguments and results of
    :func:`tree_torque_derivatives`, with ``a`` the acceleration symbols."""
    assignments, torques = torque
    nv, dof = robot.nv, robot.dof
    variables = [*q[7:], *v[3:], *a[0:3]]
    program, jacobian = jacobian_program(assignments, torques, variables, program,
                                         mode="forward")
    linear = jacobian[:, dof + nv - 3:]                   # dtau/da_lin = M[:, 0:3]
    dtau_dq, dtau_dv = sympy.zeros(nv, nv), sympy.zeros(nv, nv)
    dtau_dq[:, 3:6] = _named_product(program, linear, skew(base_gravity(robot, q, program)))
    dtau_dq[:, 6:] = jacobian[:, :dof]
    dtau_dv[:, 0:3] = _named_product(program, linear, skew(v[3:6]))
    dtau_dv[:, 3:] = jacobian[:, dof:dof + nv - 3]
    return program, dtau_dq, dtau_dv


def tree_forward_dynamics_derivatives_program(robot, a, tau, mass_matrix, bias, dtau,
                                              reserved, prefix: str = "wdf", base=None):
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
    base : (q, v), optional
        The input symbols of a free flyer: its columns of ``ddq_dq`` and ``ddq_dv`` in
        closed form (the module docstring's *free flyer*) instead of solves.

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
    closed = free_flyer_columns(robot, *base, program) if base and robot.floating else None
    rows = inverse_factor_rows(factor, program)
    columns = []
    for index, matrix in enumerate((dtau_dq, dtau_dv)):
        matrix = matrix.xreplace(at_solution)
        known = closed[index] if closed else sympy.zeros(nv, 0)
        solved = [ltdl_solve_factored(factor, list(matrix[:, j]), program, rows)
                  for j in range(known.shape[1], nv)]
        columns.append(known.row_join(sympy.Matrix(nv, len(solved),
                                                   lambda i, j: -solved[j][i])))
    program.assignments[first:first] = moved
    return program, acceleration, *columns, ltdl_inverse(factor, program, rows)


def free_flyer_columns(robot, q, v, program: Program) -> tuple:
    """The free flyer's columns of ddq_dq (its six, (nv, 6)) and ddq_dv (the linear
    velocity's three, (nv, 3)): -[c]x and -[w]x in the rows of the base's linear
    acceleration, zero elsewhere (the module docstring's *free flyer*)."""
    nv = robot.nv
    by_rotation, by_velocity = sympy.zeros(nv, 6), sympy.zeros(nv, 3)
    by_rotation[0:3, 3:6] = -skew(base_gravity(robot, q, program))
    by_velocity[0:3, 0:3] = -skew(v[3:6])
    return by_rotation, by_velocity


def ltdl_inverse(factor, program: Program, rows=None) -> sympy.Matrix:
    """M^-1 = X D^-1 X^T from the factor M = L^T D L, X = L^-1, named in ``program``.

    X is unit lower triangular with L's tree sparsity (X_ij non-zero only for j an
    ancestor of i: row i of L X = I is X_i = e_i - sum over the ancestors k of i of
    L_ik X_k; ``rows``: those of :func:`~.tree_factorisation.inverse_factor_rows`, made
    here when not given), so (M^-1)_ik = sum over the common ancestors j of i and k (each
    included) of X_ij X_kj / D_jj; the lower triangle is formed and mirrored (each entry
    computed once, where nv solves with unit columns compute both halves).
    """
    inverses = factor.inverses
    n = len(factor.parents)
    rows = inverse_factor_rows(factor, program) if rows is None else rows
    scaled = [{j: program.name(value * inverses[j]) for j, value in row.items()}
              for row in rows]
    inverse = sympy.zeros(n, n)
    for i in range(n):
        for k in range(i + 1):
            terms = [rows[i][j] * scaled[k][j] for j in scaled[k] if j in rows[i]]
            if terms:
                inverse[i, k] = inverse[k, i] = program.name(sympy.Add(*terms))
    return inverse

__all__ = ["base_gravity", "free_flyer_columns", "free_flyer_torque_derivatives",
           "ltdl_inverse", "skew", "tangent_map", "tree_forward_dynamics_derivatives_program",
           "tree_torque_derivatives", "tree_torque_derivatives_program"]
