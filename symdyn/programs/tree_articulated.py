"""Forward dynamics of a tree by Featherstone's articulated-body algorithm (ABA) as a
straight-line program, in Pinocchio's conventions (*Rigid Body Dynamics Algorithms*,
section 7.3; Pinocchio's ``aba``).

Spatial vectors are (linear, angular) at a frame's origin in its axes, each link's in its
aligned frame (:mod:`symdyn.programs.tree_bodies`), where the joint moves about or along
z: S = e_6 (revolute) or e_3 (prismatic).  Three passes:

1. outward, the velocity v_i = X_i v_lambda(i) + S qd_i, the velocity product
   c_i = v_i x S qd_i (four non-zeros) and the bias force p_i = v_i x* I_i v_i;
2. inward, from the leaves: I^A_i (the rigid inertia I_i plus what the children pass),
   U = I^A S (a column of I^A: nothing computed), D = S^T U + armature (an entry),
   u = tau_i - friction - S^T p^A (an entry), I^a = I^A - U D^-1 U^T and
   p^a = p^A + I^a c + U D^-1 u, passed to the parent as X^T I^a X and X^T p^a;
3. outward, a'_i = X_i a_lambda(i) + c_i, qdd_i = D^-1 u - (U D^-1)^T a'_i,
   a_i = a'_i + S qdd_i, from the world's (-g, 0) (a fixed base) or the free flyer's
   a_0 = (I^A_0)^-1 (tau_0 - p^A_0), its qdd the spatial acceleration a_0 - (R^T (-g), 0)
   in the base frame (Pinocchio's), the 6x6 solve by the dense L^T D L of
   :mod:`symdyn.programs.tree_factorisation`.

The structure is the programs': every value is named (:class:`~.program.Program`), exact
zeros fold, the 6x6 articulated inertias are symmetric (only the upper triangle is
computed; the 3x3 blocks A (linear-linear), B (linear-angular), C (angular-angular)) and,
without armature, I^a's row and column of the joint are exact zeros (I^a S = 0).
X^T I^a X: first Rz(q) of the blocks (the symmetric A and C by the double angle,
:func:`~.composite_inertia.double_angle_rotation`), then the constant rotation K (a signed
permutation for joint axes along x, y, z: free), then the shift by the constant offset p,
B' = B - A [p]x, C' = C + [p]x B - B'^T [p]x.  There is no positive-definiteness check (a
zero D gives inf or NaN, as Pinocchio's ``aba`` would).
"""
from __future__ import annotations

import sympy

from ..model.spatial import skew
from .body_frames import NamedVectors
from .composite_inertia import double_angle_rotation
from .program import Program
from .tree_bodies import tree_bodies
from .tree_factorisation import ltdl_factor_over, ltdl_solve_factored

ZERO = sympy.Integer(0)
#: Velocity parents of a dense 6x6 block for :func:`ltdl_factor_over` (a chain).
DENSE_SIX = (-1, 0, 1, 2, 3, 4)


def _skew(p):
    """[p]x as nested lists (:func:`symdyn.model.spatial.skew`)."""
    return skew(p).tolist()


def rigid_inertia(mass, first_moment, inertia) -> list:
    """The spatial inertia [[m 1, -[MS]x], [[MS]x, J]] (6x6 nested lists) of a body with
    mass m, first moment MS = m c and inertia J about its frame's origin."""
    matrix = [[ZERO] * 6 for _ in range(6)]
    lever = _skew(first_moment)
    for a in range(3):
        matrix[a][a] = sympy.sympify(mass)
        for b in range(3):
            matrix[a][3 + b] = -lever[a][b]
            matrix[3 + b][a] = -lever[a][b]
            matrix[3 + a][3 + b] = inertia[a, b]
    return matrix


def _blocks(matrix):
    """A, B, C (3x3 nested lists) of a symmetric 6x6 [[A, B], [B^T, C]]."""
    return ([[matrix[a][b] for b in range(3)] for a in range(3)],
            [[matrix[a][3 + b] for b in range(3)] for a in range(3)],
            [[matrix[3 + a][3 + b] for b in range(3)] for a in range(3)])


def _rotate_general(vectors, joint, block):
    """Rz B Rz^T of a general 3x3 B: Rz on its columns, then on the rows."""
    columns = [vectors.rotate_z(joint, [block[a][b] for a in range(3)]) for b in range(3)]
    return [vectors.rotate_z(joint, [columns[b][a] for b in range(3)]) for a in range(3)]


def _congruent_symmetric(program, rotation, block):
    """K S K^T of a symmetric 3x3 S by a constant K (upper triangle, mirrored)."""
    result = [[None] * 3 for _ in range(3)]
    for a in range(3):
        for b in range(a, 3):
            value = sum((rotation[a, c] * block[c][d] * rotation[b, d]
                         for c in range(3) for d in range(3)), ZERO)
            result[a][b] = result[b][a] = program.name(value)
    return result


def _congruent_general(program, rotation, block):
    """K B K^T of a general 3x3 B by a constant K, in two named products."""
    first = [[program.name(sum((rotation[a, c] * block[c][b] for c in range(3)), ZERO))
              for b in range(3)] for a in range(3)]
    return [[program.name(sum((first[a][d] * rotation[b, d] for d in range(3)), ZERO))
             for b in range(3)] for a in range(3)]


def inertia_to_parent(vectors, bodies, k, matrix) -> list:
    """X^T I X of a symmetric 6x6 I of link k's aligned frame: the same inertia in its
    parent's aligned frame (module docstring), upper triangle computed."""
    program = vectors.program
    linear, coupling, angular = _blocks(matrix)
    joint = bodies.joint[k]
    if joint is not None:
        linear = double_angle_rotation(program, joint, linear)
        angular = double_angle_rotation(program, joint, angular)
        coupling = _rotate_general(vectors, joint, coupling)
    rotation = bodies.rotations[k]
    if rotation != sympy.eye(3):
        linear = _congruent_symmetric(program, rotation, linear)
        angular = _congruent_symmetric(program, rotation, angular)
        coupling = _congruent_general(program, rotation, coupling)
    skew = _skew(bodies.offsets[k])
    shifted = [[program.name(coupling[a][b] - sum((linear[a][c] * skew[c][b]
                                                   for c in range(3)), ZERO))
                for b in range(3)] for a in range(3)]
    result = [[None] * 6 for _ in range(6)]
    for a in range(3):
        for b in range(3):
            result[a][b] = linear[a][b]
            result[a][3 + b] = result[3 + b][a] = shifted[a][b]
        for b in range(a, 3):
            value = angular[a][b] + sum((skew[a][c] * coupling[c][b]
                                         - shifted[c][a] * skew[c][b] for c in range(3)),
                                        ZERO)
            result[3 + a][3 + b] = result[3 + b][3 + a] = program.name(value)
    return result


def force_to_parent(vectors, bodies, k, force) -> list:
    """X^T f of a spatial force (linear, angular) of link k's aligned frame: (E f,
    E n + p x E f) in the parent's."""
    linear = vectors.to_parent(bodies, k, force[:3])
    angular = vectors.add(vectors.to_parent(bodies, k, force[3:]),
                          vectors.cross(bodies.offsets[k], linear))
    return [*linear, *angular]


def motion_to_child(vectors, bodies, k, motion) -> list:
    """X m of a spatial motion (linear, angular) of the parent's aligned frame: (E^T (v +
    w x p), E^T w) in link k's."""
    moved = vectors.add(motion[:3], vectors.cross(motion[3:], bodies.offsets[k]))
    return [*vectors.to_child(bodies, k, moved), *vectors.to_child(bodies, k, motion[3:])]


def _bias_force(vectors, mass, first_moment, inertia, velocity) -> list:
    """v x* (I v) of a rigid body, (w x (m v + w x MS), (v x w) x MS + w x J w): the
    moment w x (MS x v + J w) + v x (w x MS) with the triple products expanded."""
    linear, angular = velocity[:3], velocity[3:]
    momentum = vectors.add([mass * x for x in linear], vectors.cross(angular, first_moment))
    return [*vectors.cross(angular, momentum),
            *vectors.add(vectors.cross(vectors.cross(linear, angular), first_moment),
                         vectors.cross(angular, vectors.matrix_vector(inertia, angular)))]


def _joint_index(link) -> int:
    """The entry of S's one 1 (the angular z of a revolute joint, the linear z of a
    prismatic one)."""
    return 5 if link.is_revolute else 2


def _velocity_product(index, velocity, rate) -> list:
    """c = v x S qd: (v x qd e_z, w x qd e_z) for a revolute joint, (w x qd e_z, 0) for a
    prismatic one."""
    linear, angular = velocity[:3], velocity[3:]
    first = linear if index == 5 else angular
    product = [rate * first[1], -rate * first[0], ZERO]
    return [*product, rate * angular[1], -rate * angular[0], ZERO] if index == 5 \
        else [*product, ZERO, ZERO, ZERO]


class _Joint:
    """What the inward pass leaves for the outward one: ``index`` (S's 1), ``inverse``
    D^-1, ``gains`` U D^-1, ``residual`` u, ``product`` c."""

    def __init__(self, index, inverse, gains, residual, product):
        self.index, self.inverse, self.gains = index, inverse, gains
        self.residual, self.product = residual, product


def _outward_velocities(vectors, robot, bodies, v):
    """Per link: the spatial velocity and c = v x S qd; the base's velocity (zero for a
    fixed base)."""
    base = list(v[:6]) if robot.floating else [ZERO] * 6
    velocities, products = [], []
    for k, link in enumerate(robot.links):
        parent = base if robot.parents[k] < 0 else velocities[robot.parents[k]]
        velocity = motion_to_child(vectors, bodies, k, parent)
        index, rate = _joint_index(link), v[bodies.v_index[k]]
        velocity[index] = vectors.program.name(velocity[index] + rate)
        velocities.append(velocity)
        products.append(vectors.name(_velocity_product(index, velocity, rate)))
    return base, velocities, products


def _add_into(program, target, matrix, force, target_force):
    """target += matrix (upper triangle, mirrored), target_force += force, in place."""
    for a in range(6):
        for b in range(a, 6):
            target[a][b] = target[b][a] = program.name(target[a][b] + matrix[a][b])
    for a in range(6):
        target_force[a] = program.name(target_force[a] + force[a])


def _articulate(vectors, link, matrix, force, torque, product) -> tuple:
    """One joint of the inward pass: its :class:`_Joint`, I^a and p^a (to pass on)."""
    program = vectors.program
    index = _joint_index(link)
    armature = link.reflected_motor_inertia
    column = [matrix[a][index] for a in range(6)]
    inverse = program.name(1 / (column[index] + armature))
    gains = [program.name(x * inverse) for x in column]
    rigid = armature == 0
    if rigid:
        gains[index] = sympy.Integer(1)
    residual = program.name(torque - force[index])
    reduced = [[None] * 6 for _ in range(6)]
    for a in range(6):
        for b in range(a, 6):
            value = ZERO if rigid and index in (a, b) else \
                program.name(matrix[a][b] - gains[a] * column[b])
            reduced[a][b] = reduced[b][a] = value
    passed = [program.name(torque) if rigid and a == index      # p + u, exactly
              else program.name(force[a] + gains[a] * residual
                                + sum((reduced[a][b] * product[b] for b in range(6)), ZERO))
              for a in range(6)]
    return _Joint(index, inverse, gains, residual, product), reduced, passed


def _friction(link, rate):
    return link.viscous * rate + link.coulomb * sympy.sign(rate)


def aba_program(robot, q, v, tau, program: Program | None = None):
    """qdd = fd(q, v, tau) (nv entries) of a tree by the articulated-body algorithm.

    Parameters
    ----------
    robot : symdyn.model.tree.TreeRobot
    q : sequence of nq symbols
    v, tau : sequences of nv symbols or numbers
        On a floating base v[0:6] is the base's (linear, angular) velocity in the base frame
        and tau[0:6] the wrench (force, moment) on it, in the base frame.
    program : Program, optional
        Extended in place (a fresh one by default).

    Returns
    -------
    program : Program
    accelerations : list of sympy.Expr
        nv entries, M(q)^-1 (tau - h(q, v)) with armature and friction as the robot has
        them; on a floating base the first six the base's spatial acceleration (linear,
        angular) in the base frame (Pinocchio's ``aba``), then one per joint.
    """
    program = program or Program(reserved=[*q, *v, *tau])
    vectors = NamedVectors(program)
    bodies = tree_bodies(robot, q)
    base_velocity, velocities, products = _outward_velocities(vectors, robot, bodies, v)
    matrices = [rigid_inertia(bodies.masses[k], bodies.first_moments[k], bodies.inertias[k])
                for k in range(robot.dof)]
    forces = [_bias_force(vectors, bodies.masses[k], bodies.first_moments[k],
                          bodies.inertias[k], velocities[k]) for k in range(robot.dof)]
    base_matrix = rigid_inertia(bodies.base_mass, bodies.base_first_moment,
                                bodies.base_inertia)
    base_force = _bias_force(vectors, bodies.base_mass, bodies.base_first_moment,
                             bodies.base_inertia, base_velocity)
    joints = [None] * robot.dof
    for k in reversed(range(robot.dof)):
        link, index = robot.links[k], bodies.v_index[k]
        torque = tau[index] - _friction(link, v[index])
        joints[k], reduced, passed = _articulate(vectors, link, matrices[k], forces[k],
                                                 torque, products[k])
        parent = robot.parents[k]
        if parent < 0 and not robot.floating:
            continue
        target = (base_matrix, base_force) if parent < 0 else (matrices[parent],
                                                                forces[parent])
        _add_into(program, target[0], inertia_to_parent(vectors, bodies, k, reduced),
                  force_to_parent(vectors, bodies, k, passed), target[1])
    accelerations = [ZERO] * robot.nv
    base = _base_acceleration(vectors, robot, bodies, base_matrix, base_force, tau,
                              accelerations)
    motions = []
    for k in range(robot.dof):
        parent = base if robot.parents[k] < 0 else motions[robot.parents[k]]
        joint = joints[k]
        moved = motion_to_child(vectors, bodies, k, parent)
        prime = vectors.program.vector([moved[a] + joint.product[a] for a in range(6)])
        acceleration = program.name(joint.inverse * joint.residual
                                    - sum((joint.gains[a] * prime[a] for a in range(6)),
                                          ZERO))
        accelerations[bodies.v_index[k]] = acceleration
        prime[joint.index] = program.name(prime[joint.index] + acceleration)
        motions.append(prime)
    return program, accelerations


def _base_acceleration(vectors, robot, bodies, matrix, force, tau, accelerations) -> list:
    """The base's spatial acceleration with gravity, a_0 (6), for the outward pass: the
    world's (-g, 0) for a fixed base; for a free flyer (I^A_0)^-1 (tau_0 - p^A_0), its qdd
    (a_0 - (R^T (-g), 0)) written into ``accelerations[0:6]``."""
    rising = [-x for x in robot.gravity]
    if not robot.floating:
        return [*rising, ZERO, ZERO, ZERO]
    program = vectors.program
    factor = ltdl_factor_over(DENSE_SIX, sympy.Matrix(matrix), program)
    total = ltdl_solve_factored(factor, [tau[a] - force[a] for a in range(6)], program)
    carried = vectors.matrix_vector(bodies.base_rotation.T, rising)
    accelerations[0:6] = [program.name(total[a] - carried[a]) for a in range(3)] \
        + list(total[3:])
    return total


__all__ = ["DENSE_SIX", "aba_program", "force_to_parent", "inertia_to_parent",
           "motion_to_child", "rigid_inertia"]
