"""Body frames of a chain for the straight-line programs, with its inertial parameters
moved into them (and regrouped), and 3-vector arithmetic that names every result.

Body frame k moves with joint k about (or along) its z axis; ^{k-1}T_k is a constant
rotation and offset followed by the joint's own motion.  Link k's inertial parameters are
moved from its DH frame into body frame k once, as numbers or parameter expressions: first
moment MS_k = m_k c_k and inertia about the frame origin J_k = I_k + m_k (c_k^T c_k 1 -
c_k c_k^T), optionally regrouped (Khalil & Gautier's base parameters for revolute joints).
Shared by every program of a model (tau, h, M, g, C, regressor).
"""
from __future__ import annotations

from functools import lru_cache

import sympy

from ..model.inertia import pseudo_inertia
from ..symbolic.kinematics import chain_kinematics
from .program import Program


def _joint_rotation(link, angle):
    """(cos, sin) of the joint's own rotation about z, or None for a prismatic joint."""
    if not link.is_revolute:
        return None
    argument = link.theta + angle
    return sympy.cos(argument), sympy.sin(argument)


def body_frames(robot, q, group: bool = True) -> "BodyFrames":
    """The (cached) :class:`BodyFrames` of ``robot`` at joint symbols ``q``: every program of
    one model (tau, h, M, g, regressor) shares one set."""
    return _cached_frames(robot, tuple(q), group)


@lru_cache(maxsize=32)
def _cached_frames(robot, q, group):
    return BodyFrames(robot, q, group)


class BodyFrames:
    """The constant rotation and offset of each ^{k-1}T_k (body frames), plus the inertial
    parameters of each link in its body frame."""

    def __init__(self, robot, q, group=True):
        chain = chain_kinematics(robot, q)
        self.rotations, self.offsets, self.joint = [], [], []
        previous_after = sympy.eye(4)
        for k, link in enumerate(robot.links):
            constant = previous_after * chain.fixed_before[k]
            rotation = constant[:3, :3]
            if link.is_revolute:
                offset = constant[:3, 3] + rotation[:, 2] * link.d
                self.joint.append(_joint_rotation(link, q[k]))
            else:
                offset = constant[:3, 3] + rotation[:, 2] * (link.d + q[k])
                rotation = rotation * chain.motion[k][:3, :3]        # Rz(theta), constant
                self.joint.append(None)
            self.rotations.append(rotation)
            self.offsets.append(list(offset))
            previous_after = chain.fixed_after[k]
        pseudo = []
        for k, link in enumerate(robot.links):
            # J_k in its DH frame, moved by P_k: P J P^T is linear in the pseudo-inertia,
            # so parameters that tau is linear in stay linear (no sin^2 + cos^2 needed)
            after = chain.fixed_after[k]
            pseudo.append((after * pseudo_inertia(link) * after.T).applyfunc(sympy.expand))
        if group:
            _group_parameters(robot, self, pseudo)
        self.masses, self.first_moments, self.inertias = [], [], []
        for matrix in pseudo:
            matrix = matrix.applyfunc(exact_zero)
            second = matrix[:3, :3]
            self.inertias.append(_inertia_of(second))
            self.first_moments.append(list(matrix[:3, 3]))
            self.masses.append(matrix[3, 3])


def _inertia_of(second):
    """J = tr(Sigma) 1 - Sigma, each diagonal entry as the sum of the other two moments
    (so a moment that cancels in exact arithmetic cancels in doubles too)."""
    inertia = -second
    inertia[0, 0] = second[1, 1] + second[2, 2]
    inertia[1, 1] = second[0, 0] + second[2, 2]
    inertia[2, 2] = second[0, 0] + second[1, 1]
    return inertia.applyfunc(exact_zero)


def exact_zero(value):
    """``value`` expanded, and exactly ``Integer(0)`` where that is zero."""
    value = sympy.expand(value)
    return sympy.Integer(0) if value == 0 else value


def _group_parameters(robot, frames, pseudo) -> None:
    """Regroup inertial parameters in place (Khalil & Gautier's base parameters for
    revolute joints), from the last link to the first.

    Of a link k behind a revolute joint, the part of its mass distribution that is
    symmetric about the joint axis and has no moment of inertia about it -- inertia
    diag(YY_k, YY_k, 0) about the origin, first moment (0, 0, MZ_k) and mass m_k -- moves
    with link k-1 in the same way whatever q_k is, so it is moved there exactly (its
    pseudo-inertia transformed by the constant part of ^{k-1}T_k); for k = 1 it never
    moves at all and is dropped.  tau is unchanged (to rounding), link k keeps
    XX_k - YY_k, ZZ_k, the products and MX_k, MY_k.
    """
    for k in reversed(range(robot.dof)):
        if not robot.links[k].is_revolute:
            continue
        matrix = pseudo[k]
        moved = sympy.zeros(4, 4)
        yy = matrix[0, 0] + matrix[2, 2]                 # YY = Sigma_xx + Sigma_zz
        moved[2, 2] = yy                                  # Sigma of diag(YY, YY, 0)
        moved[2, 3] = moved[3, 2] = matrix[2, 3]
        moved[3, 3] = matrix[3, 3]
        remaining = matrix - moved
        remaining[2, 2] = -remaining[0, 0]              # YY = 0 exactly, not to rounding
        pseudo[k] = remaining
        if k == 0:
            continue
        transform = sympy.eye(4)
        transform[:3, :3] = frames.rotations[k]
        transform[:3, 3] = frames.offsets[k]
        pseudo[k - 1] = pseudo[k - 1] + transform * moved * transform.T


class NamedVectors:
    """3-vector arithmetic whose every result entry is named in ``program``."""

    def __init__(self, program: Program):
        self.program = program

    def name(self, entries):
        return self.program.vector(entries)

    def add(self, *vectors):
        return self.name([sum((v[i] for v in vectors), sympy.Integer(0)) for i in range(3)])

    def cross(self, u, v):
        return self.name([u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2],
                          u[0] * v[1] - u[1] * v[0]])

    def matrix_vector(self, matrix, v):
        return self.name([sum((matrix[i, j] * v[j] for j in range(3)), sympy.Integer(0))
                          for i in range(3)])

    def rotate_z(self, joint, v, inverse=False):
        if joint is None:
            return list(v)
        c, s = joint
        if inverse:
            s = -s
        return self.name([c * v[0] - s * v[1], s * v[0] + c * v[1], v[2]])

    def to_child(self, frames, k, v):
        """^{k-1}R_k^T v (from frame k-1 to body frame k)."""
        return self.rotate_z(frames.joint[k], self.matrix_vector(frames.rotations[k].T, v),
                             inverse=True)

    def to_parent(self, frames, k, v):
        """^{k-1}R_k v (from body frame k to frame k-1)."""
        return self.matrix_vector(frames.rotations[k], self.rotate_z(frames.joint[k], v))

    def khalil_matrix(self, omega, domega):
        """U = [domega x] + [omega x]^2 as a nested list (entries named)."""
        w0, w1, w2 = omega
        n = self.program.name
        p01, p02, p12 = n(w0 * w1), n(w0 * w2), n(w1 * w2)
        s0, s1, s2 = n(w0 * w0), n(w1 * w1), n(w2 * w2)
        d0, d1, d2 = domega
        return [[n(-s1 - s2), n(p01 - d2), n(p02 + d1)],
                [n(p01 + d2), n(-s0 - s2), n(p12 - d0)],
                [n(p02 - d1), n(p12 + d0), n(-s0 - s1)]]
