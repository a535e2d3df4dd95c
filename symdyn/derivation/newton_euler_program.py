"""Customised symbolic Newton–Euler: tau as a straight-line program (Khalil & Kleinfinger).

The recursion runs in *body frames*: body frame k is the joint frame of joint k moved by
that joint, ^0B_k Z_k(q_k), so joint k's axis is its z axis for either DH convention and
consecutive frames are related by a constant transform followed by one joint motion,

    ^{k-1}T_k = K_k Z_k(q_k),    K_k = P_{k-1} F_k  (constant; P_0 = I),

with F, Z, P as in :mod:`symdyn.kinematics`.  Link k's inertial parameters are moved from
its DH frame (^0B_k Z_k P_k) into body frame k once, as numbers or parameter expressions:
first moment MS_k = m_k c_k and inertia about the frame origin J_k = I_k + m_k (c_k^T c_k
1 - c_k c_k^T).  Then, with U = [domega x] + [omega x]^2 (Khalil's matrix),

    forward   omega_k  = R^T omega_{k-1} + z dq_k                                  (R)
              domega_k = R^T domega_{k-1} + (R^T omega_{k-1}) x z dq_k + z ddq_k   (R)
              a_k      = R^T (a_{k-1} + U_{k-1} p_k) [+ 2 omega_k x z dq_k + z ddq_k  (P)]
              F_k = m_k a_k + U_k MS_k,   N_k = J_k domega_k + omega_k x J_k omega_k
                                                + MS_k x a_k
    backward  f_k = F_k + R_{k+1} f_{k+1}
              n_k = N_k + R_{k+1} n_{k+1} + p_{k+1} x R_{k+1} f_{k+1}
              tau_k = n_k . z (R) or f_k . z (P),  + I_a ddq_k + Fv dq_k + Fc sign(dq_k)

where a_0 = -g0, R = ^{k-1}R_k and p = ^{k-1}p_k.  Every vector entry is named in a
:class:`~symdyn.codegen.program.Program`, so nothing is expanded, zero and unit DH entries
vanish as the program is built, and each joint's rotation is applied as Rz(q) (4
multiplications) then the constant rotation (a signed permutation for alpha = 0, +-pi/2).
It is cross-checked against the Euler–Lagrange model and the numeric RNEA (tau and h to
1e-12) by the backend checks.
"""
from __future__ import annotations

from functools import lru_cache

import sympy

from ..codegen.program import Program
from ..inertia import pseudo_inertia
from ..kinematics import chain_kinematics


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
            matrix = matrix.applyfunc(_exact_zero)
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
    return inertia.applyfunc(_exact_zero)


def _exact_zero(value):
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


def newton_euler_program(robot, q, dq, ddq, with_gravity=True, with_friction=True,
                         program: Program | None = None, group: bool = True):
    """tau(q, dq, ddq) as a straight-line program.

    Parameters
    ----------
    robot : symdyn.robot.Robot
    q, dq, ddq : sequences of length n
        Symbols (or numbers; pass zeros for ddq to get h = C dq + g + friction).
    with_gravity, with_friction : bool
    program : Program, optional
        Extended in place (a fresh one by default).
    group : bool
        Regroup the inertial parameters first (fewer operations, same torques).

    Returns
    -------
    program : Program
        Its assignments name the intermediate values.
    torques : list of sympy.Expr
        tau_k, N m (revolute) or N (prismatic), in terms of the program's symbols.
    """
    n = robot.dof
    program = program or Program(reserved=[*q, *dq, *ddq])
    vectors = NamedVectors(program)
    frames = body_frames(robot, q, group)
    zero = [sympy.Integer(0)] * 3
    omega, domega = zero, zero
    acceleration = [-x for x in robot.gravity] if with_gravity else zero
    khalil = None
    forces, moments = [], []
    for k, link in enumerate(robot.links):
        offset = frames.offsets[k]
        if khalil is not None:
            moved = vectors.add(acceleration, vectors.matrix_vector(sympy.Matrix(khalil),
                                                                    offset))
        else:
            moved = acceleration
        acceleration = vectors.to_child(frames, k, moved)
        carried = vectors.to_child(frames, k, omega)
        domega = vectors.to_child(frames, k, domega)
        if link.is_revolute:
            omega = vectors.add(carried, [0, 0, dq[k]])
            domega = vectors.add(domega, [carried[1] * dq[k], -carried[0] * dq[k], ddq[k]])
        else:
            omega = carried
            acceleration = vectors.add(acceleration,
                                       [2 * omega[1] * dq[k], -2 * omega[0] * dq[k], ddq[k]])
        khalil = vectors.khalil_matrix(omega, domega)
        first_moment = frames.first_moments[k]
        inertia = frames.inertias[k]
        forces.append(vectors.add([frames.masses[k] * x for x in acceleration],
                                  vectors.matrix_vector(sympy.Matrix(khalil), first_moment)))
        spin = vectors.matrix_vector(inertia, omega)
        moments.append(vectors.add(vectors.matrix_vector(inertia, domega),
                                   vectors.cross(omega, spin),
                                   vectors.cross(first_moment, acceleration)))
    torques = [None] * n
    force, moment = zero, zero
    for k in reversed(range(n)):
        link = robot.links[k]
        if k + 1 < n:
            transmitted = vectors.to_parent(frames, k + 1, force)
            carried = vectors.to_parent(frames, k + 1, moment)
            lever = vectors.cross(frames.offsets[k + 1], transmitted)
            force = vectors.add(forces[k], transmitted)
            moment = vectors.add(moments[k], carried, lever)
        else:
            force, moment = forces[k], moments[k]
        value = (moment if link.is_revolute else force)[2]
        value = value + link.reflected_motor_inertia * ddq[k]
        if with_friction:
            value = value + link.viscous * dq[k] + link.coulomb * sympy.sign(dq[k])
        torques[k] = value
    return program, torques
