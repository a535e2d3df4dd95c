"""The generalised force of a tree's rotors (aerial manipulators) as a straight-line
program: tau_rotors(q, u) = sum_i J_i(q)^T w_i(u), with w_i the wrench of rotor i
(:mod:`symdyn.model.rotor`) and J_i the Jacobian of its body at the rotor's position, in
Pinocchio's conventions (a floating base's first six entries: the base wrench (f, n) in
the base frame).

u are the rotor speeds omega_i (rad/s), as the quadrotor kind's ``f(x, u)``: rotor i pushes
its body with f_i = k_f omega_i^2 a_i at p_i and turns it with n_i = -spin_i k_m omega_i^2
a_i.  The product J^T w is evaluated by the backward pass of the RNEA
(:func:`symdyn.programs.tree_dynamics.rnea_program`): each rotor's wrench about its body's
origin, in the body's aligned frame (:mod:`symdyn.programs.tree_bodies`), (f, n + p x f);
from the leaves in, each link's wrench is carried to its parent,
f_parent += K Rz(q) f, n_parent += K Rz(q) n + offset x (K Rz(q) f), and link k's entry is
the z component of its moment (revolute) or force (prismatic).  The wrenches are fixed in
their bodies, so the result does not depend on the base's pose (no quaternion in it) and
costs O(number of bodies), not O(bodies x depth).
"""
from __future__ import annotations

import sympy

from .body_frames import NamedVectors
from .program import Program
from .tree_bodies import tree_bodies

ZERO = sympy.Integer(0)


def rotor_wrench(rotor, squared, turn) -> tuple:
    """(force, moment about the body's origin) of ``rotor`` at the squared speed
    ``squared`` (rad^2/s^2), in the body frame turned by ``turn`` (x_body = turn x), with
    the axis and position turned as A^T a, A^T p."""
    axis = list(turn.T * sympy.Matrix(rotor.axis))
    position = list(turn.T * sympy.Matrix(rotor.position))
    force = [rotor.thrust_coefficient * squared * x for x in axis]
    drag = [-rotor.spin * rotor.drag_coefficient * squared * x for x in axis]
    lever = [position[1] * force[2] - position[2] * force[1],
             position[2] * force[0] - position[0] * force[2],
             position[0] * force[1] - position[1] * force[0]]
    return force, [d + m for d, m in zip(drag, lever)]


def rotor_forces_program(robot, q, u, program: Program | None = None):
    """tau_rotors(q, u) (nv entries) of ``robot``'s rotors as a straight-line program.

    Parameters
    ----------
    robot : symdyn.model.tree.TreeRobot
        With ``rotors``.
    q : sequence of nq symbols
    u : sequence of len(robot.rotors) symbols
        The rotor speeds (rad/s).
    program : Program, optional
        Extended in place (a fresh one by default).

    Returns
    -------
    program : Program
    forces : list of sympy.Expr
        nv entries (N, N m): a floating base's wrench (f, n) in the base frame, then one
        per joint.
    """
    program = program or Program(reserved=[*q, *u])
    vectors = NamedVectors(program)
    bodies = tree_bodies(robot, q)
    forces = [[ZERO] * 3 for _ in range(robot.dof + 1)]      # index 0: the base body
    moments = [[ZERO] * 3 for _ in range(robot.dof + 1)]
    for rotor, speed in zip(robot.rotors, u):
        turn = sympy.eye(3) if rotor.body == 0 else bodies.alignments[rotor.body - 1]
        force, moment = rotor_wrench(rotor, program.name(speed * speed), turn)
        forces[rotor.body] = vectors.add(forces[rotor.body], force)
        moments[rotor.body] = vectors.add(moments[rotor.body], moment)
    result = [ZERO] * robot.nv
    for k in reversed(range(robot.dof)):
        body = k + 1
        axis_value = (moments if robot.links[k].is_revolute else forces)[body][2]
        result[bodies.v_index[k]] = axis_value
        if not any(x != 0 for x in (*forces[body], *moments[body])):
            continue
        parent = robot.parents[k] + 1
        transmitted = vectors.to_parent(bodies, k, forces[body])
        carried = vectors.add(vectors.to_parent(bodies, k, moments[body]),
                              vectors.cross(bodies.offsets[k], transmitted))
        forces[parent] = vectors.add(forces[parent], transmitted)
        moments[parent] = vectors.add(moments[parent], carried)
    if robot.floating:
        result[0:6] = [*forces[0], *moments[0]]
    return program, result


__all__ = ["rotor_forces_program", "rotor_wrench"]
