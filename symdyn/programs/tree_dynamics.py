"""Inverse dynamics (RNEA) and the joint-space inertia matrix (CRBA) of a kinematic tree
as straight-line programs, in Pinocchio's conventions.

RNEA
----
The customised Newton–Euler recursion of :mod:`symdyn.programs.newton_euler` (Khalil &
Kleinfinger: classical accelerations of the frame origins and U = [dw x] + [w x]^2) run
over the tree in the aligned frames of :mod:`symdyn.programs.tree_bodies`: each link takes
its parent's motion, and in the backward pass each link's wrench is added to its parent's.
A floating base starts from its own motion, v = (v_b, w_b) and a = (a_b, dw_b) in the base
frame (a the spatial acceleration, as Pinocchio's): the classical acceleration of its
origin is a_b + w_b x v_b - R^T g; a fixed base starts every root link from w = dw = 0 and
-g.  tau_k = n_k . z (revolute) or f_k . z (prismatic), plus armature a_k, viscous v_k and
Coulomb sign(v_k) terms where the link has them; on a floating base the first six entries
are the base wrench (f, n) about the base origin in the base frame, Pinocchio's
``rnea(...)[:6]``.  h is the RNEA at a = 0, g at v = a = 0 without friction.

CRBA
----
Composite pseudo-inertias (:mod:`symdyn.programs.composite`) gathered from the leaves to
the root, each moved into its parent's aligned frame; column j starts from F = I^C_j S_j
(a moment w and force u) and is carried to each ancestor i in turn, M_ij = w_z or u_z, so
only the entries (i, j) with i an ancestor of j (or j of i) are computed and every other
entry is an exact zero.  On a floating base the column's wrench reaching the base is
M[0:6, j], and M[0:6, 0:6] is the spatial inertia of the whole tree about the base origin,
[[m 1, -[h]x], [[h]x, J]].  Armature (reflected motor inertia) is added on the diagonal.
"""
from __future__ import annotations

import sympy

from .body_frames import NamedVectors
from .composite_inertia import (Composite, add_composites, composite_to_parent,
                                inertia_of_second_moments, second_moments_of)
from .program import Program
from .tree_bodies import tree_bodies

ZERO = sympy.Integer(0)


class Motion:
    """Motion of one aligned frame: angular velocity ``omega``, its rate ``domega``,
    classical acceleration of the origin ``acceleration`` (each 3 entries) and Khalil's
    U = [domega x] + [omega x]^2 (nested lists, or None where it is zero)."""

    def __init__(self, omega, domega, acceleration, khalil):
        self.omega, self.domega = omega, domega
        self.acceleration, self.khalil = acceleration, khalil


def _is_zero(vector) -> bool:
    return all(entry == 0 for entry in vector)


def _khalil(vectors, omega, domega):
    if _is_zero(omega) and _is_zero(domega):
        return None
    return vectors.khalil_matrix(omega, domega)


def base_motion(vectors, robot, bodies, v, a, with_gravity=True) -> Motion:
    """The motion of the base body: a floating base's from (v, a) in the base frame, a
    fixed base's the world's (at rest, accelerating by -g when ``with_gravity``)."""
    gravity = [-x for x in robot.gravity] if with_gravity else [ZERO] * 3
    if not robot.floating:
        return Motion([ZERO] * 3, [ZERO] * 3, list(gravity), None)
    omega, linear = list(v[3:6]), list(v[0:3])
    domega = list(a[3:6])
    carried = vectors.matrix_vector(bodies.base_rotation.T, gravity) \
        if not _is_zero(gravity) else [ZERO] * 3
    acceleration = vectors.add(list(a[0:3]), vectors.cross(omega, linear), carried)
    return Motion(omega, domega, acceleration, _khalil(vectors, omega, domega))


def forward_motion(vectors, robot, bodies, v, a, with_gravity=True):
    """The motion of the base and of every link's aligned frame (forward pass).

    Returns
    -------
    base : Motion
    links : list of Motion
    """
    base = base_motion(vectors, robot, bodies, v, a, with_gravity)
    links = []
    for k, link in enumerate(robot.links):
        parent = base if robot.parents[k] < 0 else links[robot.parents[k]]
        rate, rate_rate = v[bodies.v_index[k]], a[bodies.v_index[k]]
        moved = parent.acceleration
        if parent.khalil is not None:
            moved = vectors.add(moved, vectors.matrix_vector(sympy.Matrix(parent.khalil),
                                                             bodies.offsets[k]))
        acceleration = vectors.to_child(bodies, k, moved)
        carried = vectors.to_child(bodies, k, parent.omega)
        domega = vectors.to_child(bodies, k, parent.domega)
        if link.is_revolute:
            omega = vectors.add(carried, [0, 0, rate])
            domega = vectors.add(domega, [carried[1] * rate, -carried[0] * rate, rate_rate])
        else:
            omega = carried
            acceleration = vectors.add(acceleration, [2 * omega[1] * rate,
                                                      -2 * omega[0] * rate, rate_rate])
        links.append(Motion(omega, domega, acceleration, _khalil(vectors, omega, domega)))
    return base, links


def _wrench(vectors, motion, mass, first_moment, inertia):
    """(F, N) = (m a + U MS, J dw + w x J w + MS x a) of one body."""
    force = [mass * x for x in motion.acceleration]
    if motion.khalil is not None:
        force = vectors.add(force, vectors.matrix_vector(sympy.Matrix(motion.khalil),
                                                         first_moment))
    else:
        force = vectors.name(force)
    spin = vectors.matrix_vector(inertia, motion.omega)
    moment = vectors.add(vectors.matrix_vector(inertia, motion.domega),
                         vectors.cross(motion.omega, spin),
                         vectors.cross(first_moment, motion.acceleration))
    return force, moment


def _reserved(q, v, a):
    return [*q, *v, *a]


def rnea_program(robot, q, v, a, with_gravity=True, with_friction=True,
                 program: Program | None = None, external=None):
    """tau(q, v, a) (nv entries) of a tree as a straight-line program.

    Parameters
    ----------
    robot : symdyn.model.tree.TreeRobot
    q : sequence of nq symbols
    v, a : sequences of nv symbols or numbers
        Zeros for ``a`` give h; zeros for both (and ``with_friction=False``) give g.
    with_gravity, with_friction : bool
    program : Program, optional
        Extended in place (a fresh one by default).
    external : dict, optional
        {body: (force, moment)}: wrenches applied to the robot (body 0 the base body, k
        link k), in the body's aligned frame, the moment about its origin; they are
        taken off the bodies' wrenches before the backward pass, so the result is
        tau - sum_b J_b^T w_b (a fixed base's body 0 is the world: ignored).

    Returns
    -------
    program : Program
    torques : list of sympy.Expr
        nv entries: on a floating base the base wrench (f, n) in the base frame (N, N m),
        then one per joint (N m or N).
    """
    program = program or Program(reserved=_reserved(q, v, a))
    vectors = NamedVectors(program)
    bodies = tree_bodies(robot, q)
    base, links = forward_motion(vectors, robot, bodies, v, a, with_gravity)
    wrenches = [_wrench(vectors, motion, bodies.masses[k], bodies.first_moments[k],
                        bodies.inertias[k]) for k, motion in enumerate(links)]
    forces = [list(f) for f, _ in wrenches]
    moments = [list(n) for _, n in wrenches]
    base_force, base_moment = (_wrench(vectors, base, bodies.base_mass,
                                       bodies.base_first_moment, bodies.base_inertia)
                               if robot.floating else (None, None))
    for body, (force, moment) in (external or {}).items():
        if body > 0:
            forces[body - 1] = vectors.add(forces[body - 1], [-x for x in force])
            moments[body - 1] = vectors.add(moments[body - 1], [-x for x in moment])
        elif robot.floating:
            base_force = vectors.add(base_force, [-x for x in force])
            base_moment = vectors.add(base_moment, [-x for x in moment])
    torques = [ZERO] * robot.nv
    for k in reversed(range(robot.dof)):
        link = robot.links[k]
        index = bodies.v_index[k]
        value = (moments[k] if link.is_revolute else forces[k])[2]
        value = value + link.reflected_motor_inertia * a[index]
        if with_friction:
            value = value + link.viscous * v[index] + link.coulomb * sympy.sign(v[index])
        torques[index] = value
        parent = robot.parents[k]
        if parent < 0 and not robot.floating:
            continue
        transmitted = vectors.to_parent(bodies, k, forces[k])
        carried = vectors.add(vectors.to_parent(bodies, k, moments[k]),
                              vectors.cross(bodies.offsets[k], transmitted))
        if parent < 0:
            base_force = vectors.add(base_force, transmitted)
            base_moment = vectors.add(base_moment, carried)
        else:
            forces[parent] = vectors.add(forces[parent], transmitted)
            moments[parent] = vectors.add(moments[parent], carried)
    if robot.floating:
        torques[0:6] = [*base_force, *base_moment]
    return program, torques


def _composites(robot, bodies, vectors):
    """Composite pseudo-inertias of every link's subtree (its aligned frame), and of the
    whole tree in the base frame (a floating base; None for a fixed one)."""
    composites = [Composite(second_moments_of(bodies.inertias[k]),
                            list(bodies.first_moments[k]), bodies.masses[k])
                  for k in range(robot.dof)]
    base = (Composite(second_moments_of(bodies.base_inertia), list(bodies.base_first_moment),
                      bodies.base_mass) if robot.floating else None)
    for k in reversed(range(robot.dof)):
        parent = robot.parents[k]
        if parent < 0 and base is None:
            continue
        moved = composite_to_parent(vectors, bodies, k, composites[k], double_angle=True)
        if parent < 0:
            base = add_composites(vectors, base, moved)
        else:
            composites[parent] = add_composites(vectors, composites[parent], moved)
    return composites, base


def crba_program(robot, q, program: Program | None = None):
    """M(q) (nv, nv) of a tree as a straight-line program.

    Returns
    -------
    program : Program
    matrix : sympy.Matrix
        Symmetric (nv, nv), armature included; entries of bodies on different branches
        exact zeros.
    """
    program = program or Program(reserved=list(q))
    vectors = NamedVectors(program)
    bodies = tree_bodies(robot, q)
    composites, base = _composites(robot, bodies, vectors)
    matrix = sympy.zeros(robot.nv, robot.nv)
    for j, link in enumerate(robot.links):
        sigma, h, mass = composites[j].sigma, composites[j].moment, composites[j].mass
        if link.is_revolute:
            moment = [-sigma[0][2], -sigma[1][2], sigma[0][0] + sigma[1][1]]
            force = [-h[1], h[0], ZERO]
        else:
            moment = [h[1], -h[0], ZERO]
            force = [ZERO, ZERO, mass]
        moment, force = vectors.name(moment), vectors.name(force)
        column = bodies.v_index[j]
        matrix[column, column] = (moment if link.is_revolute else force)[2] \
            + link.reflected_motor_inertia
        current = j
        while robot.parents[current] >= 0 or robot.floating:
            parent = robot.parents[current]
            transmitted = vectors.to_parent(bodies, current, force)
            moment = vectors.add(vectors.to_parent(bodies, current, moment),
                                 vectors.cross(bodies.offsets[current], transmitted))
            force = transmitted
            if parent < 0:
                for row, value in enumerate([*force, *moment]):
                    matrix[row, column] = matrix[column, row] = value
                break
            row = bodies.v_index[parent]
            value = (moment if robot.links[parent].is_revolute else force)[2]
            matrix[row, column] = matrix[column, row] = value
            current = parent
    if robot.floating:
        _base_block(matrix, base, program)
    return program, matrix


def _base_block(matrix, base, program) -> None:
    """M[0:6, 0:6] = [[m 1, -[h]x], [[h]x, J]] of the whole tree about the base origin."""
    mass, h = base.mass, base.moment
    inertia = inertia_of_second_moments(base.sigma)
    skew = [[ZERO, -h[2], h[1]], [h[2], ZERO, -h[0]], [-h[1], h[0], ZERO]]
    for i in range(3):
        matrix[i, i] = mass
        for j in range(3):
            matrix[3 + i, j] = skew[i][j]
            matrix[j, 3 + i] = skew[i][j]          # -[h]x = [h]x^T
            matrix[3 + i, 3 + j] = program.name(inertia[i][j])


__all__ = ["Motion", "base_motion", "crba_program", "forward_motion", "rnea_program"]
