"""The bodies of a kinematic tree for the straight-line programs: each link's placement in
its parent as a constant rotation and offset followed by one rotation about z, and each
body's inertial data in that frame.

Aligned frames
--------------
Link k's joint turns about (slides along) the unit axis a_k of its body frame (the URDF
child frame, Pinocchio's joint frame).  With the constant rotation A_k, A_k e_z = a_k
(:func:`symdyn.model.joints.alignment`: a signed permutation for the basis axes), the
rotation about a_k is A_k Rz(q) A_k^T (Rodrigues' formula, exact entries), so the programs
work in the **aligned frame** B_k = body frame k turned by A_k (x_body = A_k x_aligned),
where every joint moves about or along z:

    ^{parent}T_k = (K_k, p_k) Rz(q_k)           K_k = A_p^T R_J A_k, p_k = A_p^T p_J
    ^{parent}T_k = (K_k, p_k + K_k e_z q_k)      (prismatic)

with (R_J, p_J) the joint's origin and A_p the parent's alignment (the identity for the
base body).  Rz(q) costs 4 multiplications per vector, and an axis along x, y or z keeps
K_k a signed permutation, so zeros fold as the programs are built.  Only scalars, world
quantities and the frames' own axes leave the programs, so the aligned frames are never
seen outside.  The base body (a free flyer) is placed by its quaternion x y z w (assumed
unit): R = 1 + 2 w [u]x + 2 [u]x^2, u = (x, y, z).

Inertial data of each body in its aligned frame: mass m, first moment MS = m A^T c and the
inertia about the origin J = A^T (I_c + m ([c]x^T [c]x)) A, as exact numbers or parameter
expressions.  The same attribute names as :class:`symdyn.programs.body_frames.BodyFrames`
(``rotations``, ``offsets``, ``joint``, ``masses``, ``first_moments``, ``inertias``), so
that the vector helpers of :class:`~symdyn.programs.body_frames.NamedVectors` and the
composite inertias of :mod:`symdyn.programs.composite` apply to a tree unchanged.
"""
from __future__ import annotations

from functools import lru_cache

import sympy

from ..model.inertia import parallel_axis
from ..model.joints import alignment
from ..model.spatial import quaternion_rotation
from .body_frames import exact_zero


def tree_bodies(robot, q) -> "TreeBodies":
    """The (cached) :class:`TreeBodies` of ``robot`` at configuration symbols ``q``."""
    return _cached_bodies(robot, tuple(q))


@lru_cache(maxsize=16)
def _cached_bodies(robot, q):
    return TreeBodies(robot, q)


def _matrix(matrix) -> sympy.Matrix:
    return sympy.Matrix(matrix).applyfunc(exact_zero)


class TreeBodies:
    """Placements and inertial data of a tree's bodies in their aligned frames.

    Attributes
    ----------
    rotations, offsets : list
        Per link k: K_k (3x3 sympy.Matrix) and the offset (3 entries; a prismatic joint's
        includes K_k e_z q_k), so ``x_parent = K_k Rz(q_k) x + offset`` in aligned frames.
    joint : list
        Per link: ``(cos q_k, sin q_k)``, or None for a prismatic joint.
    alignments : list of sympy.Matrix
        A_k per link (x_body = A_k x_aligned).
    masses, first_moments, inertias : list
        Per link, in its aligned frame: m (kg), MS (3, kg m), J about the origin (3x3).
    base_mass, base_first_moment, base_inertia
        The base body's (floating base; zero for a fixed one), in the base frame.
    base_rotation : sympy.Matrix or None
        R(quaternion) of a floating base, in terms of q[3:7].
    base_position : list or None
        q[0:3] for a floating base.
    frame_rotations, frame_offsets : list
        Per named frame, its placement in its body's aligned frame.
    q_index, v_index : list of int
        The configuration and velocity index of each link's joint.
    """

    def __init__(self, robot, q):
        floating = robot.floating
        first = 7 if floating else 0
        self.q_index = [first + k for k in range(robot.dof)]
        self.v_index = [(6 if floating else 0) + k for k in range(robot.dof)]
        self.alignments = [alignment(link.axis) for link in robot.links]
        self.rotations, self.offsets, self.joint = [], [], []
        for k, link in enumerate(robot.links):
            parent = self._alignment(robot.parents[k])
            rotation = _matrix(parent.T * link.origin.rotation * self.alignments[k])
            offset = list(_matrix(parent.T * sympy.Matrix(link.origin.xyz)))
            angle = q[self.q_index[k]]
            if link.is_revolute:
                self.joint.append((sympy.cos(angle), sympy.sin(angle)))
            else:
                self.joint.append(None)
                offset = [o + rotation[i, 2] * angle for i, o in enumerate(offset)]
            self.rotations.append(rotation)
            self.offsets.append(offset)
        self.masses, self.first_moments, self.inertias = [], [], []
        for k, link in enumerate(robot.links):
            mass, moment, inertia = _inertial(link.mass, link.com, link.inertia_matrix,
                                              self.alignments[k])
            self.masses.append(mass)
            self.first_moments.append(moment)
            self.inertias.append(inertia)
        identity = sympy.eye(3)
        if floating:
            body = robot.base_body
            self.base_mass, self.base_first_moment, self.base_inertia = _inertial(
                body.mass, body.com, body.inertia_matrix, identity)
            self.base_rotation = quaternion_rotation(*q[3:7])
            self.base_position = list(q[:3])
        else:
            zero = sympy.Integer(0)
            self.base_mass, self.base_first_moment = zero, [zero] * 3
            self.base_inertia = sympy.zeros(3, 3)
            self.base_rotation = self.base_position = None
        self.frame_rotations, self.frame_offsets = [], []
        for frame in robot.frames:
            turn = self._alignment(frame.link - 1)
            self.frame_rotations.append(_matrix(turn.T * frame.origin.rotation))
            self.frame_offsets.append(list(_matrix(turn.T * sympy.Matrix(frame.origin.xyz))))

    def _alignment(self, link: int) -> sympy.Matrix:
        """A of link ``link`` (0-based), the identity for the base body (-1)."""
        return sympy.eye(3) if link < 0 else self.alignments[link]


def _inertial(mass, com, inertia, turn):
    """(m, MS, J) of a body in a frame turned by ``turn`` from its own:
    MS = m A^T c, J = A^T (I_c + m (c^T c 1 - c c^T)) A."""
    com = sympy.Matrix(com)
    about_origin = parallel_axis(inertia, mass, com)
    return (sympy.sympify(mass), list(_matrix(turn.T * com * mass)),
            _matrix(turn.T * about_origin * turn))


__all__ = ["TreeBodies", "quaternion_rotation", "tree_bodies"]
