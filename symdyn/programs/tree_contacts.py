"""Contact-constrained forward dynamics of a tree for a contact set fixed when emitting, as
one straight-line program: the exact KKT solve of Pinocchio's ``constraintDynamics`` with
its default ``ProximalSettings`` (mu = 0, one iteration), contacts in the LOCAL frame
(Pinocchio's default ``reference_frame``), no Baumgarte terms.

With J (m x nv) the stacked contact rows (the linear rows of the frame's LOCAL Jacobian
for a point contact ``'3d'``, all six for ``'6d'``) and gamma (m) their drifts (a point:
the classical acceleration of the origin at a = 0; a 6-D contact: the spatial one, the
classical linear part less w x v), the accelerations a and the forces lambda (the ground
on the robot, in the contact rows; :mod:`symdyn.numeric.contacts`) solve

    M a = tau - h + J^T lambda,        J a + gamma = 0,

by the Schur complement, every step straight-line:

    a0 = M^-1 (tau - h),   Y = M^-1 J^T          (the tree-sparse L^T D L of M, m + 1 solves
                                                   sharing one factorisation)
    G = J Y (the Delassus matrix, m x m),  G = L L^T (Cholesky, unrolled),
    lambda = G^-1 (-gamma - J a0),         a = a0 + Y lambda.

Like ``fd`` there is no check: redundant contacts (a singular G) give inf or NaN.

The same pieces (M's factorisation, Y, G and its Cholesky factor) give the impulse
dynamics of the set (:func:`impulse_dynamics_program`: Pinocchio's ``impulseDynamics``,
restitution 0, mu = 0) and the task-space inertia of one frame
(:func:`task_space_inertia_program`: Lambda = G^-1 and J_bar = Y Lambda).  Pinocchio's
proximal loop is not emitted: its stopping test is data-dependent; with mu = 0 the exact
solve here is its answer, and its limit for mu > 0 (docs/PINOCCHIO_CONTACTS.md).
"""
from __future__ import annotations

import sympy

from .body_frames import NamedVectors
from .program import Program
from .tree_bodies import tree_bodies
from .tree_dynamics import crba_program, rnea_program
from .tree_factorisation import ltdl_solve_program
from .tree_kinematics import WorldPlacements, drift_program, jacobians_program

ZERO = sympy.Integer(0)
POINT, SIX_D = "3d", "6d"


def _dot(left, right):
    return sum((x * y for x, y in zip(left, right) if x != 0 and y != 0), ZERO)


def _contact_rows(robot, q, v, contacts, program, world):
    """(J rows, gamma) stacked over the contacts, each row nv entries."""
    vectors = NamedVectors(program)
    names = [frame for frame, _ in contacts]
    nv = robot.nv
    _, jacobians = jacobians_program(robot, q, names, True, program, world)
    _, drifts = drift_program(robot, q, v, names, True, program, world)
    rows, gamma = [], []
    for (_, kind), jacobian, drift in zip(contacts, jacobians, drifts):
        frame_rows = [jacobian[r * nv:(r + 1) * nv] for r in range(6)]
        if kind == POINT:
            rows += frame_rows[:3]
            gamma += drift[:3]
            continue
        velocity = [program.name(_dot(row, v)) for row in frame_rows]
        turning = vectors.cross(velocity[3:], velocity[:3])
        rows += frame_rows
        gamma += [program.name(d - t) for d, t in zip(drift[:3], turning)] + list(drift[3:])
    return rows, gamma


def _cholesky_solve(program, matrix, rhs):
    """x = G^-1 rhs, G = L L^T (symmetric positive definite, lower triangle read)."""
    return _cholesky_substitute(program, *_cholesky_factor(program, matrix), rhs)


def _cholesky_factor(program, matrix):
    """(L, 1 / diag L) of G = L L^T, G symmetric positive definite (lower triangle read)."""
    size = len(matrix)
    lower = [[ZERO] * size for _ in range(size)]
    inverses = [ZERO] * size
    for j in range(size):
        pivot = matrix[j][j] - sum((lower[j][k] ** 2 for k in range(j)), ZERO)
        lower[j][j] = program.name(sympy.sqrt(program.name(pivot)))
        inverses[j] = program.name(1 / lower[j][j])
        for i in range(j + 1, size):
            value = matrix[i][j] - sum((lower[i][k] * lower[j][k] for k in range(j)), ZERO)
            lower[i][j] = program.name(value * inverses[j])
    return lower, inverses


def _cholesky_substitute(program, lower, inverses, rhs):
    """x = (L L^T)^-1 rhs by forward and back substitution."""
    size = len(rhs)
    forward = []
    for i in range(size):
        value = rhs[i] - sum((lower[i][k] * forward[k] for k in range(i)), ZERO)
        forward.append(program.name(value * inverses[i]))
    solution = [ZERO] * size
    for i in reversed(range(size)):
        value = forward[i] - sum((lower[k][i] * solution[k] for k in range(i + 1, size)), ZERO)
        solution[i] = program.name(value * inverses[i])
    return solution


def _delassus(robot, mass_matrix, rows, program):
    """(Y = M^-1 J^T as m columns of nv, the lower triangle of G = J Y): m solves sharing
    the tree-sparse L^T D L factorisation of M."""
    solved = [ltdl_solve_program(robot, mass_matrix, row, program) for row in rows]
    delassus = [[program.name(_dot(rows[r], solved[s])) if s <= r else None
                 for s in range(len(rows))] for r in range(len(rows))]
    return solved, delassus


def contact_dynamics_program(robot, q, v, tau, contacts, program: Program):
    """(a, lambda) of the contact set as a straight-line program.

    Parameters
    ----------
    robot : symdyn.model.tree.TreeRobot
    q, v, tau : sequences of symbols (nq, nv, nv)
    contacts : sequence of (frame name, ``'3d'`` or ``'6d'``)
    program : Program
        Extended in place.

    Returns
    -------
    acceleration : list of nv sympy.Expr
    forces : list of m sympy.Expr
        3 (force) or 6 (force, moment about the frame's origin) per contact, in the
        contact frame's axes, in the order of ``contacts``.
    """
    _, mass_matrix = crba_program(robot, q, program)
    _, bias = rnea_program(robot, q, v, [ZERO] * robot.nv, program=program)
    world = WorldPlacements(program, robot, tree_bodies(robot, q))
    rows, gamma = _contact_rows(robot, q, v, contacts, program, world)
    free = ltdl_solve_program(robot, mass_matrix, [t - b for t, b in zip(tau, bias)],
                              program)
    solved, delassus = _delassus(robot, mass_matrix, rows, program)
    rhs = [program.name(-g - _dot(row, free)) for g, row in zip(gamma, rows)]
    forces = _cholesky_solve(program, delassus, rhs)
    acceleration = [program.name(free[i] + sum((column[i] * force for column, force
                                                in zip(solved, forces)), ZERO))
                    for i in range(robot.nv)]
    return acceleration, forces




def _jacobian_rows(robot, q, contacts, program):
    """(M, the stacked LOCAL rows J (each nv entries)) of (frame, kind) pairs: the linear
    rows of a point's frame Jacobian, all six of a 6-D one."""
    _, mass_matrix = crba_program(robot, q, program)
    world = WorldPlacements(program, robot, tree_bodies(robot, q))
    nv = robot.nv
    _, jacobians = jacobians_program(robot, q, [frame for frame, _ in contacts], True,
                                     program, world)
    rows = []
    for (_, kind), jacobian in zip(contacts, jacobians):
        rows += [jacobian[r * nv:(r + 1) * nv] for r in range(3 if kind == POINT else 6)]
    return mass_matrix, rows


def impulse_dynamics_program(robot, q, v, contacts, program: Program):
    """(v+, impulses) of an impact that brings the contacts to rest (restitution 0),
    Pinocchio's ``impulseDynamics`` with LOCAL contacts and mu = 0:

        M (v+ - v) = J^T Lambda,   J v+ = 0,
        Lambda = -G^-1 J v,        v+ = v + Y Lambda    (Y = M^-1 J^T, G = J Y),

    that is [M J^T; J 0] [v+; -Lambda] = [M v; 0].  ``v`` is the velocity just before
    the impact (nv symbols); Lambda (N s, and N m s for a 6-D contact's moment about its
    origin) in the contact frame's axes, stacked in the order of ``contacts``."""
    mass_matrix, rows = _jacobian_rows(robot, q, contacts, program)
    solved, delassus = _delassus(robot, mass_matrix, rows, program)
    impulses = _cholesky_solve(program, delassus,
                               [program.name(-_dot(row, v)) for row in rows])
    velocity = [program.name(v[i] + sum((column[i] * impulse for column, impulse
                                         in zip(solved, impulses)), ZERO))
                for i in range(robot.nv)]
    return velocity, impulses


def task_space_inertia_program(robot, q, frame, kind, program: Program):
    """(Lambda, J_bar) of one frame: its LOCAL Jacobian J (6 x nv, or its 3 linear rows
    for ``kind='3d'``), the task-space (operational-space) inertia
    Lambda = (J M^-1 J^T)^-1 (m x m, row-major) and the dynamically consistent
    generalised inverse J_bar = M^-1 J^T Lambda (nv x m, row-major), Khatib's.  M^-1 J^T
    by m solves of the tree-sparse L^T D L of M; Lambda by m Cholesky solves of G with the
    unit vectors (no explicit inverse of M).  A frame whose Jacobian has dependent rows
    (fewer than m joints support it) gives inf or NaN, unchecked."""
    mass_matrix, rows = _jacobian_rows(robot, q, [(frame, kind)], program)
    solved, delassus = _delassus(robot, mass_matrix, rows, program)
    lower, inverses = _cholesky_factor(program, delassus)
    size = len(rows)
    columns = [_cholesky_substitute(program, lower, inverses,
                                    [sympy.Integer(int(r == k)) for r in range(size)])
               for k in range(size)]
    inertia = [columns[max(r, k)][min(r, k)] for r in range(size) for k in range(size)]
    inverse = [program.name(_dot([column[i] for column in solved],
                                 [inertia[r * size + k] for r in range(size)]))
               for i in range(robot.nv) for k in range(size)]
    return inertia, inverse


__all__ = ["POINT", "SIX_D", "contact_dynamics_program", "impulse_dynamics_program",
           "task_space_inertia_program"]
