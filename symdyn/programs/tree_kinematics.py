"""Kinematics of a kinematic tree as straight-line programs: world placements of the named
frames, their Jacobians (LOCAL and LOCAL_WORLD_ALIGNED), their drift (classical
acceleration at a = 0) and the centre of mass with its Jacobian, in Pinocchio's
conventions (rows (linear, angular); the base twist in the base frame).

World placements of the aligned frames (:mod:`symdyn.programs.tree_bodies`) go from the
root out: ^0R_k = ^0R_parent K_k Rz(q_k), ^0p_k = ^0p_parent + ^0R_parent offset_k, a
floating base starting from R(quaternion) and q[0:3].  A frame's Jacobian in world axes at
its origin o has, per joint j supporting its body, with s_j = ^0R_j e_z the world axis,
(s_j x (o - o_j), s_j) (revolute) or (s_j, 0) (prismatic); a floating base contributes
(R_b, 0) for its linear velocity and (R_b[:, i] x (o - p_b), R_b) for its angular one;
columns of other joints are exact zeros.  LOCAL rotates both halves by the frame's R^T.
The drift is the forward pass of :func:`symdyn.programs.tree_dynamics.forward_motion` at
a = 0 without gravity, carried to the frame's origin: a_k + U_k p, dw_k.  The centre of
mass is sum m_k (^0p_k + ^0R_k c_k) / m; its Jacobian's column for joint j uses the
subtree's mass m_j and world first moment h_j: s_j x (h_j - m_j o_j) / m (revolute) or
m_j s_j / m (prismatic).
"""
from __future__ import annotations

import sympy

from ..errors import SymdynError
from .body_frames import NamedVectors
from .program import Program
from .tree_bodies import tree_bodies
from .tree_dynamics import forward_motion

ZERO = sympy.Integer(0)


def _column(rotation, index):
    return [rotation[a][index] for a in range(3)]


def _rows(matrix):
    return [[matrix[a, b] for b in range(3)] for a in range(3)]


def _product(program, left, right):
    """left right of two 3x3 nested lists (right may be a sympy.Matrix), entries named."""
    right = _rows(right) if isinstance(right, sympy.MatrixBase) else right
    return [[program.name(sum((left[a][c] * right[c][b] for c in range(3)), ZERO))
             for b in range(3)] for a in range(3)]


def _apply(vectors, rotation, vector):
    return vectors.name([sum((rotation[a][c] * vector[c] for c in range(3)), ZERO)
                         for a in range(3)])


def _apply_transposed(vectors, rotation, vector):
    return vectors.name([sum((rotation[c][a] * vector[c] for c in range(3)), ZERO)
                         for a in range(3)])


class WorldPlacements:
    """The world placement (R nested 3x3, p 3) of the base body and of each link's
    aligned frame, and of each named frame, named in ``program``; with
    ``base_at_origin``, the placements relative to a floating base (as if it stood at the
    world's origin: what a quantity that does not depend on the base's pose, such as a
    LOCAL Jacobian, needs, without the quaternion's products)."""

    def __init__(self, program: Program, robot, bodies, base_at_origin: bool = False):
        vectors = NamedVectors(program)
        one, identity = sympy.Integer(1), None
        identity = [[one if a == b else ZERO for b in range(3)] for a in range(3)]
        if robot.floating and not base_at_origin:
            self.base = ([program.vector(list(bodies.base_rotation[a, :])) for a in range(3)],
                         list(bodies.base_position))
        else:
            self.base = (identity, [ZERO] * 3)
        self.links = []
        for k, link in enumerate(robot.links):
            parent = self.base if robot.parents[k] < 0 else self.links[robot.parents[k]]
            rotation, position = parent
            turned = _product(program, rotation, bodies.rotations[k])
            if bodies.joint[k] is not None:
                c, s = bodies.joint[k]
                turned = [[program.name(c * row[0] + s * row[1]),
                           program.name(c * row[1] - s * row[0]), row[2]] for row in turned]
            moved = _apply(vectors, rotation, bodies.offsets[k])
            self.links.append((turned, vectors.add(position, moved)))
        self.frames = []
        for index, frame in enumerate(robot.frames):
            rotation, position = self.body(frame.link)
            self.frames.append((_product(program, rotation, bodies.frame_rotations[index]),
                                vectors.add(position, _apply(vectors, rotation,
                                                             bodies.frame_offsets[index]))))

    def body(self, index: int):
        """Placement of body ``index`` (0 the base body, k link k, as ``Frame.link``)."""
        return self.base if index == 0 else self.links[index - 1]


def _program(program, q, v=()):
    return program or Program(reserved=[*q, *v])


def frame_indices(robot, frames) -> list:
    """Indices in ``robot.frames`` of the frames named (all by default)."""
    names = robot.frame_names
    if frames is None:
        return list(range(len(names)))
    indices = []
    for name in frames:
        if name not in names:
            raise SymdynError(f"{robot.name}: no frame named {name!r}; its frames: "
                              + ", ".join(names))
        indices.append(names.index(name))
    return indices


def leaf_frames(robot) -> tuple:
    """The names of the frames on leaf bodies (feet, hands, tools): the default
    Jacobian frames; all frames when no frame is on a leaf."""
    leaves = {k + 1 for k in range(robot.dof) if not robot.topology.children(k)}
    names = tuple(frame.name for frame in robot.frames if frame.link in leaves)
    return names or robot.frame_names


def _world(program, robot, q, world):
    return world if world is not None else WorldPlacements(program, robot,
                                                           tree_bodies(robot, q))


def placements_program(robot, q, frames=None, program: Program | None = None,
                       world: WorldPlacements | None = None):
    """fk: the world placement (4x4 row-major entries) of each frame of ``frames``.

    Returns
    -------
    program : Program
    poses : list of list
        16 entries per frame, in the order of ``frames``.
    """
    program = _program(program, q)
    world = _world(program, robot, q, world)
    poses = []
    for index in frame_indices(robot, frames):
        rotation, position = world.frames[index]
        poses.append([*rotation[0], position[0], *rotation[1], position[1],
                      *rotation[2], position[2], ZERO, ZERO, ZERO, sympy.Integer(1)])
    return program, poses


def _support(robot, link: int) -> list:
    """The links (0-based) from the root to the link ``link`` (1-based; 0: none)."""
    chain = []
    current = link - 1
    while current >= 0:
        chain.append(current)
        current = robot.parents[current]
    return chain[::-1]


def world_jacobian_columns(vectors, robot, bodies, world, body: int, origin) -> dict:
    """{velocity index: (linear, angular)} of the joints moving body ``body`` (1-based,
    0 the base), in world axes at the world point ``origin``."""
    columns = {}
    if robot.floating:
        rotation, position = world.base
        lever = vectors.add(origin, [-x for x in position])
        for i in range(3):
            axis = _column(rotation, i)
            columns[i] = (axis, [ZERO] * 3)
            columns[3 + i] = (vectors.cross(axis, lever), axis)
    for k in _support(robot, body):
        rotation, position = world.links[k]
        axis = _column(rotation, 2)
        if robot.links[k].is_revolute:
            lever = vectors.add(origin, [-x for x in position])
            columns[bodies.v_index[k]] = (vectors.cross(axis, lever), axis)
        else:
            columns[bodies.v_index[k]] = (axis, [ZERO] * 3)
    return columns


def jacobians_program(robot, q, frames=None, local: bool = False,
                      program: Program | None = None, world: WorldPlacements | None = None):
    """Frame Jacobians (6 x nv each, row-major, rows (linear, angular)) in world-aligned
    axes at each frame's origin, or (``local``) in the frame's own axes.

    Returns
    -------
    program : Program
    jacobians : list of list
        6 nv entries per frame, in the order of ``frames``.
    """
    program = _program(program, q)
    vectors = NamedVectors(program)
    bodies = tree_bodies(robot, q)
    if local and robot.floating:      # J in the frame's axes does not depend on the base pose
        world = WorldPlacements(program, robot, bodies, base_at_origin=True)
    else:
        world = _world(program, robot, q, world)
    result = []
    for index in frame_indices(robot, frames):
        rotation, origin = world.frames[index]
        columns = world_jacobian_columns(vectors, robot, bodies, world,
                                         robot.frames[index].link, origin)
        matrix = [[ZERO] * robot.nv for _ in range(6)]
        for column, (linear, angular) in columns.items():
            if local:
                linear = _apply_transposed(vectors, rotation, linear)
                angular = _apply_transposed(vectors, rotation, angular)
            for a in range(3):
                matrix[a][column] = linear[a]
                matrix[3 + a][column] = angular[a]
        result.append([entry for row in matrix for entry in row])
    return program, result


def drift_program(robot, q, v, frames=None, local: bool = False,
                  program: Program | None = None, world: WorldPlacements | None = None,
                  a=None):
    """The classical acceleration (6 entries: linear, angular) of each frame at a = 0
    (or at the accelerations ``a``, nv entries, where given) without gravity, in the
    frame's axes (``local``) or world-aligned axes.

    Returns
    -------
    program : Program
    drifts : list of list
        6 entries per frame, in the order of ``frames``.
    """
    program = _program(program, q, v)
    vectors = NamedVectors(program)
    bodies = tree_bodies(robot, q)
    a = [ZERO] * robot.nv if a is None else a
    base, links = forward_motion(vectors, robot, bodies, v, a, with_gravity=False)
    world = None if local else _world(program, robot, q, world)
    result = []
    for index in frame_indices(robot, frames):
        body = robot.frames[index].link
        motion = base if body == 0 else links[body - 1]
        offset = bodies.frame_offsets[index]
        linear = motion.acceleration
        if motion.khalil is not None:
            linear = vectors.add(linear, vectors.matrix_vector(sympy.Matrix(motion.khalil),
                                                               offset))
        angular = motion.domega
        if local:
            turn = _rows(bodies.frame_rotations[index])
            linear = _apply_transposed(vectors, turn, linear)
            angular = _apply_transposed(vectors, turn, angular)
        else:
            rotation = world.body(body)[0]
            linear = _apply(vectors, rotation, linear)
            angular = _apply(vectors, rotation, angular)
        result.append([*linear, *angular])
    return program, result


def _total_mass(robot, bodies):
    total = sum(bodies.masses, bodies.base_mass)
    if total == 0:
        raise SymdynError(f"{robot.name}: the centre of mass needs a positive total mass")
    return total


def _world_moments(vectors, robot, bodies, world):
    """The world first moment m (^0p + ^0R c) of the base and of each link."""
    def moment(placement, mass, first_moment):
        rotation, position = placement
        return vectors.add(_apply(vectors, rotation, first_moment),
                           [mass * x for x in position])

    base = (moment(world.base, bodies.base_mass, bodies.base_first_moment)
            if robot.floating else [ZERO] * 3)
    return base, [moment(world.links[k], bodies.masses[k], bodies.first_moments[k])
                  for k in range(robot.dof)]


def _mass_distribution(robot, q, program, world):
    """(program, vectors, world, base and link world first moments, total mass, bodies)
    for the centre of mass and its Jacobian."""
    program = _program(program, q)
    vectors = NamedVectors(program)
    bodies = tree_bodies(robot, q)
    world = _world(program, robot, q, world)
    base, links = _world_moments(vectors, robot, bodies, world)
    return program, vectors, world, base, links, _total_mass(robot, bodies), bodies


def com_program(robot, q, program: Program | None = None,
                world: WorldPlacements | None = None):
    """The centre of mass (3 entries, world, m) as a program."""
    program, vectors, _, base, links, total, _ = _mass_distribution(robot, q, program, world)
    moment = vectors.add(base, *links)
    return program, [x / total for x in moment]


def com_jacobian_program(robot, q, program: Program | None = None,
                         world: WorldPlacements | None = None):
    """The Jacobian of the centre of mass (3 x nv, row-major, world axes) as a program."""
    program, vectors, world, base, links, total, bodies = _mass_distribution(
        robot, q, program, world)
    moments = [list(x) for x in links]
    masses = list(bodies.masses)
    for k in reversed(range(robot.dof)):                  # subtree sums
        parent = robot.parents[k]
        if parent >= 0:
            moments[parent] = vectors.add(moments[parent], moments[k])
            masses[parent] = program.name(masses[parent] + masses[k])
    matrix = [[ZERO] * robot.nv for _ in range(3)]
    if robot.floating:
        rotation, position = world.base
        lever = vectors.add(base, *(moments[k] for k in range(robot.dof)
                                    if robot.parents[k] < 0),
                            [-total * x for x in position])
        for i in range(3):
            axis = _column(rotation, i)
            turned = vectors.cross(axis, lever)
            for a in range(3):
                matrix[a][i] = axis[a]
                matrix[a][3 + i] = turned[a] / total
    for k, link in enumerate(robot.links):
        rotation, position = world.links[k]
        axis = _column(rotation, 2)
        if link.is_revolute:
            lever = vectors.add(moments[k], [-masses[k] * x for x in position])
            column = vectors.cross(axis, lever)
        else:
            column = [masses[k] * x for x in axis]
        for a in range(3):
            matrix[a][bodies.v_index[k]] = column[a] / total
    return program, [entry for row in matrix for entry in row]


__all__ = ["WorldPlacements", "com_jacobian_program", "com_program", "drift_program",
           "frame_indices", "jacobians_program", "leaf_frames", "placements_program",
           "world_jacobian_columns"]
