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

solved with the contact dynamics' own pieces (the tree-sparse L^T D L of M, Y = M^-1 J^T,
the Cholesky factor of G = J Y) through the blocks of the KKT matrix's inverse
(:class:`symdyn.programs.tree_contact_kkt.KktInverse`): with r1 = -dF1/dx_j, r2 = -dF2/dx_j,

    da = K r1 + Z^T r2,   dlambda = -Z r1 + G^-1 r2,
    K = M^-1 - Y G^-1 Y^T (symmetric),   Z = G^-1 Y^T,

so ``ddq_dtau = K`` (its lower triangle, mirrored) and ``dlambda_dtau = -Z`` directly,
and each column of the q and v blocks by these products where the column is sparse (a
leg joint's: its leg's rows and the base's) or by the factored solve dlambda =
G^-1 (r2 - Y^T r1), da = M^-1 (r1 + J^T dlambda) where it is dense, whichever multiplies
less, after moving the column's rows of a subtree (a leg) into the solution by that
subtree's block of M's factor where that multiplies less (:meth:`KktInverse.shifted_solve
<symdyn.programs.tree_contact_kkt.KktInverse.shifted_solve>`).  With point contacts only, a floating base's linear-velocity columns are closed
forms (:func:`_linear_velocity_column`: v_lin enters only through the base origin's
classical acceleration, so da/dv_lin is the cross product with w and dlambda/dv_lin = 0),
and with any contacts its orientation columns (:func:`_orientation_column`: the base's
orientation enters only through the gravity it feels).

The residuals' program: F1 is the RNEA with the contact forces as external wrenches on
their bodies (:func:`~symdyn.programs.tree_dynamics.rnea_program`'s ``external``: its
backward pass carries J^T lambda), F2 the contact frames' accelerations by the drift's
forward pass at a (:func:`~symdyn.programs.tree_kinematics.drift_program`'s ``a``; a 6-D
frame's linear part less w x v of its LOCAL Jacobian's J v), so no Jacobian entry is
differentiated for point contacts.  dF1 and dF2 are the derivatives of that program
(:func:`symdyn.programs.derivatives.jacobian_program`) at fixed a and lambda, taken in the
tangent space of the configuration as ``dtau``'s: on a free flyer in forward (tangent)
mode over the joints' q, the base's angular velocity and the joints' v only
(:func:`_free_flyer_residual_derivatives`; the base's other columns are closed forms
below), as :func:`~symdyn.programs.tree_derivatives.free_flyer_torque_derivatives` does,
else in reverse mode (:func:`symdyn.programs.tree_derivatives.tree_torque_derivatives`);
a and lambda are then
replaced by the contact dynamics' solution (as ``dfd`` does with fd's).  Friction is in
``rnea`` as in the emitted ``contact_dynamics`` (Pinocchio's has none).

Operations of Solo12's four feet (nv = 18, m = 12; the emitted function, after common
subexpressions): 82 147 with column-by-column factored solves and the Jacobian rows
differentiated, 66 809 with the explicit blocks and value numbering across the programs,
62 529 with the linear-velocity closed forms, 59 920 with the external-wrench residuals,
58 192 with the base-orientation closed forms, 54 412 with the residuals in forward mode,
52 212 with a leg joint's columns solved after its leg's block
(:meth:`~symdyn.programs.tree_contact_kkt.KktInverse.shifted_solve`;
benchmarks/contact_derivative_speed.py prints them; README: the times).
"""
from __future__ import annotations

from typing import NamedTuple

import sympy

from .body_frames import NamedVectors
from .derivatives import jacobian_program
from .program import Program
from .tree_bodies import tree_bodies
from .tree_contact_kkt import KktInverse
from .tree_contacts import (POINT, _cholesky_factor, _delassus, _dot, _jacobian_rows,
                            contact_dynamics_program)
from .tree_derivatives import base_gravity, ltdl_inverse, skew, tree_torque_derivatives
from .tree_dynamics import rnea_program
from .tree_factorisation import ltdl_factor_program
from .tree_kinematics import drift_program, jacobians_program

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


def _contact_wrenches(robot, bodies, contacts, forces, vectors) -> dict:
    """{body: (force, moment)} of the contact forces ``forces`` (3 per point, 6 per 6-D
    contact, in the contact frames' axes) on their bodies, in the bodies' aligned frames,
    the moment about the body's origin."""
    wrenches, start = {}, 0
    for frame, kind in contacts:
        index = robot.frame_names.index(frame)
        body = robot.frames[index].link
        turn, offset = bodies.frame_rotations[index], bodies.frame_offsets[index]
        size = 3 if kind == POINT else 6
        part, start = forces[start:start + size], start + size
        force = vectors.matrix_vector(turn, part[:3])
        moment = vectors.cross(offset, force)
        if kind != POINT:
            moment = vectors.add(moment, vectors.matrix_vector(turn, part[3:]))
        if body in wrenches:
            force, moment = (vectors.add(force, wrenches[body][0]),
                             vectors.add(moment, wrenches[body][1]))
        wrenches[body] = (force, moment)
    return wrenches


def _contact_accelerations(robot, q, v, a, contacts, program) -> list:
    """J a + gamma stacked over the contacts: each frame's classical acceleration at
    ``a`` in its axes (the drift's forward pass at a), a 6-D frame's linear part less
    w x v (its spatial acceleration; v, w = J v of its LOCAL Jacobian)."""
    vectors = NamedVectors(program)
    names = [frame for frame, _ in contacts]
    _, accelerations = drift_program(robot, q, v, names, True, program, a=a)
    six = [frame for frame, kind in contacts if kind != POINT]
    _, jacobians = jacobians_program(robot, q, six, True, program) if six else (None, [])
    jacobians = dict(zip(six, jacobians))
    nv, rows = robot.nv, []
    for (frame, kind), acceleration in zip(contacts, accelerations):
        if kind == POINT:
            rows += acceleration[:3]
            continue
        velocity = [program.name(_dot(jacobians[frame][r * nv:(r + 1) * nv], v))
                    for r in range(6)]
        turning = vectors.cross(velocity[3:], velocity[:3])
        rows += [program.name(x - t) for x, t in zip(acceleration[:3], turning)]
        rows += acceleration[3:]
    return rows


def _residual_derivatives(robot, q, v, a, forces, contacts, reserved, prefix):
    """(program, dF_dq, dF_dv): the residuals (F1, F2) of the module docstring at the
    symbols ``a`` and ``forces`` (held fixed), differentiated by q (tangent) and v: F1 the
    RNEA with the contact forces as external wrenches on their bodies (its backward pass
    gives J^T lambda), F2 the contact frames' accelerations at a."""
    steps = Program(prefix + "r", reserved)
    wrenches = _contact_wrenches(robot, tree_bodies(robot, q), contacts, forces,
                                 NamedVectors(steps))
    _, first = rnea_program(robot, q, v, a, program=steps, external=wrenches)
    second = _contact_accelerations(robot, q, v, a, contacts, steps)
    taken = [*reserved, *(symbol for symbol, _ in steps.assignments)]
    residuals = (steps.assignments, first + second)
    if robot.floating and len(_forward_variables(q, v, contacts)) <= len(first + second):
        return _free_flyer_residual_derivatives(robot, q, v, residuals, contacts,
                                                Program(prefix, taken))
    return tree_torque_derivatives(robot, q, v, residuals, Program(prefix, taken))


def _forward_variables(q, v, contacts) -> list:
    """The variables of :func:`_free_flyer_residual_derivatives`: the joints' q, the
    base's linear velocity unless every contact is a point, its angular velocity and the
    joints' v.  Forward mode is taken where they are no more than the residuals (nv + m;
    reverse mode carries one adjoint per residual): Solo12's four feet, 27 against 30,
    58 192 -> 54 412 operations; TALOS's two 6-D soles, 70 against 50: 240 295 operations
    of the program (before common subexpressions) in reverse mode, 260 918 in forward."""
    linear = not all(kind == POINT for _, kind in contacts)
    return [*q[7:], *(v[0:3] if linear else ()), *v[3:]]


def _free_flyer_residual_derivatives(robot, q, v, residuals, contacts, program) -> tuple:
    """(program, dF_dq, dF_dv) of a tree on a free flyer, in forward (tangent) mode over
    the joints' q, the base's angular velocity, the joints' v and, unless every contact is
    a point, the base's linear velocity; the base's other columns are left zero: the
    solves take them in closed form (:func:`_orientation_column`,
    :func:`_linear_velocity_column`) and the base's position enters no residual (the
    RNEA and the contact rows are LOCAL; gravity is turned, not moved).  A joint's q and v
    move only its subtree's kinematics, its ancestors' wrenches and its subtree's
    contacts, which forward mode follows, where reverse mode carries every residual's
    adjoint through the base's kinematics (the same choice as
    :func:`~symdyn.programs.tree_derivatives.free_flyer_torque_derivatives`)."""
    assignments, outputs = residuals
    nv, dof = robot.nv, robot.dof
    variables = _forward_variables(q, v, contacts)
    velocities = variables[dof:]
    program, jacobian = jacobian_program(assignments, outputs, variables, program,
                                         mode="forward")
    rows = len(outputs)
    dF_dq, dF_dv = sympy.zeros(rows, nv), sympy.zeros(rows, nv)
    dF_dq[:, 6:] = jacobian[:, :dof]
    dF_dv[:, nv - len(velocities):] = jacobian[:, dof:]
    return program, dF_dq, dF_dv


def _linear_velocity_column(v, j, nv, size) -> tuple:
    """(ddq_dv[:, j], dlambda_dv[:, j]) of a floating base's linear velocity v_j (j < 3),
    in closed form: the programs see v_lin only in the base origin's classical
    acceleration a_lin + w x v_lin (:func:`~symdyn.programs.tree_dynamics.base_motion`; the
    links' classical accelerations, the contact points' and the forces follow from it), so
    the residuals' column is -[M; J] (w x e_j), whose KKT solve is the unit step of the
    base's acceleration: da = e_j x w in the first three rows, zeros below, dlambda = 0."""
    turned = list(-skew(v[3:6])[:, j])                    # e_j x w = -(w x e_j)
    return turned + [ZERO] * (nv - 3), [ZERO] * size


def _orientation_column(inverse, rows, gravity, j, program) -> tuple:
    """(ddq_dq[:, j], dlambda_dq[:, j]) of a floating base's orientation (tangent j, 3 to
    5), in closed form: the programs see the base's orientation only in the gravity it
    feels, g_b = R^T g, in the base origin's classical acceleration a_lin + w x v - g_b
    (the contact rows are LOCAL and pose-free), and turning the base by e_k (k = j - 3)
    moves g_b by g_b x e_k; so the residuals' column is [M[:, 0:3] c; 0], c = g_b x e_k,
    whose KKT solve is [c; 0] less that of [0; J[:, 0:3] c].  ``gravity`` is
    :func:`~symdyn.programs.tree_derivatives.base_gravity`'s R^T (-g) = -g_b:

        da = (c, 0, ...) - Z^T s,   dlambda = -G^-1 s,   s = J[:, 0:3] c."""
    turned = list(-skew(gravity)[:, j - 3])               # g_b x e_k = -(-g_b) x e_k
    moved = program.vector([_dot(row[:3], turned) for row in rows])
    nv = len(rows[0])
    x = [program.name((turned[i] if i < 3 else ZERO)
                      - _dot([row[i] for row in inverse.coupling], moved)) for i in range(nv)]
    y = [program.name(-_dot(row, moved)) for row in inverse.delassus_inverse]
    return x, y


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
    factor = ltdl_factor_program(robot, mass_matrix, solution)
    columns, delassus = _delassus(robot, mass_matrix, rows, solution, factor)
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
    inverse = KktInverse(factor, ltdl_inverse(factor, solves), rows, columns,
                         (lower, inverses), solves)
    points_only = robot.floating and all(kind == POINT for _, kind in contacts)
    if robot.floating:
        gravity = base_gravity(robot, q, solves)

    def column(by_velocity, matrix, j):
        if robot.floating and not by_velocity and 3 <= j < 6:
            return _orientation_column(inverse, rows, gravity, j, solves)
        if by_velocity and points_only and j < 3:
            return _linear_velocity_column(v, j, nv, size)
        return inverse.shifted_solve([-matrix[i, j] for i in range(nv)],
                                     [-matrix[nv + r, j] for r in range(size)], mass_matrix,
                                     6 if robot.floating else 0)

    blocks = []
    for by_velocity, matrix in enumerate((residual_dq, residual_dv)):
        matrix = matrix.xreplace(at_solution)
        blocks.append([column(by_velocity, matrix, j) for j in range(nv)])
    matrices = []
    for part in range(2):
        for block in blocks:
            rows_count = nv if part == 0 else size
            matrices.append(sympy.Matrix(rows_count, nv, lambda i, j: block[j][part][i]))
    matrices.insert(2, inverse.projected)
    matrices.append(-sympy.Matrix(inverse.coupling))
    assignments = solution.assignments + moved + solves.assignments
    return assignments, ContactDerivatives(acceleration, forces, *matrices)


__all__ = ["ContactDerivatives", "contact_dynamics_derivatives_program"]
