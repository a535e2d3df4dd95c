"""Contact-constrained forward dynamics of a tree for a contact set fixed when emitting, as
one straight-line program: the exact KKT solve of Pinocchio's ``constraintDynamics`` with
its default ``ProximalSettings`` (mu = 0, one iteration), contacts in the LOCAL frame
(Pinocchio's default ``reference_frame``), with optional Baumgarte gains.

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

Baumgarte gains (Kp, Kd) (:func:`baumgarte_program`, Pinocchio's
``m_baumgarte_parameters`` for LOCAL contacts) add ``e = Kp e_p + Kd e_v`` to gamma:
``e_p = R^T (p - p_anchor)`` of a point contact (its frame at p with axes R, the anchor
p_anchor an input, world coordinates), ``e_v = J v`` the contact rows' velocity (a point's
LOCAL linear velocity, a 6-D frame's LOCAL twist).  A 6-D contact's position error
``log6(M_anchor^-1 M)`` is refused (:func:`check_baumgarte`).

The same pieces (M's factorisation, Y, G and its Cholesky factor) give the impulse
dynamics of the set (:func:`impulse_dynamics_program`: Pinocchio's ``impulseDynamics``,
restitution 0, mu = 0) and the task-space inertia of one frame
(:func:`task_space_inertia_program`: Lambda = G^-1 and J_bar = Y Lambda).  Pinocchio's
proximal loop is not emitted: its stopping test is data-dependent; with mu = 0 the exact
solve here is its answer, and its limit for mu > 0 (docs/PINOCCHIO_CONTACTS.md).
"""
from __future__ import annotations

import sympy

from ..errors import SymdynError
from .body_frames import NamedVectors
from .program import Program
from .tree_bodies import tree_bodies
from .tree_contact_kkt import back_substitute, forward_substitute
from .tree_dynamics import crba_program, rnea_program
from .tree_factorisation import ltdl_factor_program, ltdl_solve_factored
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
    return back_substitute(program, lower, inverses,
                           forward_substitute(program, lower, inverses, rhs))


def _delassus(robot, mass_matrix, rows, program, factor=None):
    """(Y = M^-1 J^T as m columns of nv, the lower triangle of G = J Y): m solves with one
    tree-sparse L^T D L factorisation of M (``factor``, that of ``mass_matrix`` in
    ``program`` where given, else made here).

    The factor is built once: building it again per solve would name nothing new (every
    value is already named in ``program``) but repeat all its SymPy arithmetic, 20 of the
    27 s that Solo12's six contact, impulse and task-space programs spent here."""
    if factor is None:
        factor = ltdl_factor_program(robot, mass_matrix, program)
    solved = [ltdl_solve_factored(factor, row, program) for row in rows]
    delassus = [[program.name(_dot(rows[r], solved[s])) if s <= r else None
                 for s in range(len(rows))] for r in range(len(rows))]
    return solved, delassus


def check_baumgarte(contacts, gains, where: str) -> None:
    """One SymdynError (``where``: the robot and set) where Kp > 0 meets a 6-D contact.

    Its position error ``log6(M_anchor^-1 M)`` (Pinocchio's) has the rotation's
    ``theta / sin(theta)`` (and ``1 / theta^2`` terms) with a removable singularity at
    theta = 0, the very state the gain drives the contact to: a straight-line program
    cannot branch to the series there, and the closed form is 0/0 (NaN) at theta = 0 and
    loses all digits near it."""
    if gains[0] <= 0:
        return
    six = [frame for frame, kind in contacts if kind == SIX_D]
    if six:
        raise SymdynError(
            f"{where}: Baumgarte Kp > 0 on the 6-D contact {six[0]!r} is not emitted: its "
            "position error log6(M_anchor^-1 M) is singular (0/0) at zero angle, where "
            "straight-line code cannot switch to the series; give Kp = 0 (Kd alone needs "
            "no anchor), or hold the frame as a point contact, or use "
            "symdyn.numeric.contacts with Contact(position_gain=...)")


def baumgarte_program(robot, v, contacts, rows, gains, anchor, program, world):
    """The stacked Baumgarte terms e = Kp e_p + Kd e_v (m) of the contacts.

    Parameters
    ----------
    robot : symdyn.model.tree.TreeRobot
    v : sequence of nv symbols
    contacts : sequence of (frame name, kind)
    rows : list of m rows of nv entries
        The stacked LOCAL contact rows J (:func:`_contact_rows`).
    gains : (float, float)
        Kp (1/s^2) and Kd (1/s), >= 0; Kp > 0 for point contacts only
        (:func:`check_baumgarte`).
    anchor : sequence of symbols
        3 world coordinates (m) per contact, in the order of ``contacts`` (read where
        Kp > 0).
    program : Program
    world : WorldPlacements

    Returns
    -------
    list of m sympy.Expr
        A point's ``Kp R^T (p - p_anchor) + Kd v_linear`` (its frame's axes), a 6-D
        contact's ``Kd (v, w)`` (LOCAL twist), Pinocchio's LOCAL ``m_baumgarte_parameters``.
    """
    position_gain, velocity_gain = (sympy.Float(float(gain)) for gain in gains)
    terms, start = [], 0
    for index, (frame, kind) in enumerate(contacts):
        size = 3 if kind == POINT else 6
        velocity = [_dot(row, v) for row in rows[start:start + size]]
        part = [velocity_gain * value for value in velocity] if gains[1] else [ZERO] * size
        if gains[0]:
            rotation, origin = world.frames[robot.frame_names.index(frame)]
            offset = [origin[a] - anchor[3 * index + a] for a in range(3)]
            for a in range(3):
                part[a] += position_gain * sum((rotation[c][a] * offset[c]
                                                for c in range(3)), ZERO)
        terms += [program.name(term) for term in part]
        start += size
    return terms


def contact_dynamics_program(robot, q, v, tau, contacts, program: Program,
                             gains=(0.0, 0.0), anchor=()):
    """(a, lambda) of the contact set as a straight-line program.

    Parameters
    ----------
    robot : symdyn.model.tree.TreeRobot
    q, v, tau : sequences of symbols (nq, nv, nv)
    contacts : sequence of (frame name, ``'3d'`` or ``'6d'``)
    program : Program
        Extended in place.
    gains : (float, float)
        Baumgarte Kp, Kd (:func:`baumgarte_program`); (0, 0): none.
    anchor : sequence of symbols
        3 per contact where Kp > 0 (world coordinates the points are driven to).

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
    if any(gains):
        check_baumgarte(contacts, gains, robot.name)
        gamma = [program.name(g + e) for g, e in zip(gamma, baumgarte_program(
            robot, v, contacts, rows, gains, anchor, program, world))]
    factor = ltdl_factor_program(robot, mass_matrix, program)
    free = ltdl_solve_factored(factor, [t - b for t, b in zip(tau, bias)], program)
    solved, delassus = _delassus(robot, mass_matrix, rows, program, factor)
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


__all__ = ["POINT", "SIX_D", "baumgarte_program", "check_baumgarte", "contact_dynamics_program",
           "impulse_dynamics_program", "task_space_inertia_program"]
