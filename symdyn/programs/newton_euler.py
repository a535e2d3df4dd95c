"""Customised symbolic Newton–Euler: tau as a straight-line program (Khalil & Kleinfinger).

The recursion runs in *body frames*: body frame k is the joint frame of joint k moved by
that joint, ^0B_k Z_k(q_k), so joint k's axis is its z axis for either DH convention and
consecutive frames are related by a constant transform followed by one joint motion,

    ^{k-1}T_k = K_k Z_k(q_k),    K_k = P_{k-1} F_k  (constant; P_0 = I),

with F, Z, P as in :mod:`symdyn.symbolic.kinematics`.  Link k's inertial parameters are moved from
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
:class:`~symdyn.programs.program.Program`, so nothing is expanded, zero and unit DH entries
vanish as the program is built, and each joint's rotation is applied as Rz(q) (4
multiplications) then the constant rotation (a signed permutation for alpha = 0, +-pi/2).
It is cross-checked against the Euler–Lagrange model and the numeric RNEA (tau and h to
1e-12) by the backend checks.
"""
from __future__ import annotations

import sympy

from ..model.mimic import coupling
from .body_frames import NamedVectors, body_frames
from .program import Program


def newton_euler_program(robot, q, dq, ddq, with_gravity=True, with_friction=True,
                         program: Program | None = None, group: bool = True):
    """tau(q, dq, ddq) as a straight-line program.

    Parameters
    ----------
    robot : symdyn.model.Robot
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
        Mimic joints: G^T tau of the chain at q_full = G q + b, v_full = G dq,
        a_full = G ddq (:mod:`symdyn.model.mimic`).
    """
    program = program or Program(reserved=[*q, *dq, *ddq])
    coupled = coupling(robot)
    if coupled is not None:
        program, torques = newton_euler_program(
            coupled.full, coupled.positions(q), coupled.rates(dq), coupled.rates(ddq),
            with_gravity, with_friction, program, group)
        return program, list(coupled.reduce_vector(torques))
    vectors = NamedVectors(program)
    frames = body_frames(robot, q, group)
    forces, moments = _forward_pass(robot, vectors, frames, dq, ddq, with_gravity)
    torques = _backward_pass(robot, vectors, frames, forces, moments, dq, ddq,
                             with_friction)
    return program, torques


def _forward_pass(robot, vectors: NamedVectors, frames, dq, ddq, with_gravity: bool) -> tuple:
    """The forward recursion (base to tip): each body's velocity, acceleration and the
    resultant force F_k and moment N_k about its frame's origin (the equations of the
    module's docstring), named in ``vectors``' program in that order; returns
    ``(forces, moments)``, one 3-vector of each per link."""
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
    return forces, moments


def _backward_pass(robot, vectors: NamedVectors, frames, forces, moments, dq, ddq,
                   with_friction: bool) -> list:
    """The backward recursion (tip to base): the force f_k and moment n_k each joint
    transmits, and tau_k = n_k . z (revolute) or f_k . z (prismatic) plus the motor's
    reflected inertia and the friction; returns the n torques."""
    n = robot.dof
    zero = [sympy.Integer(0)] * 3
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
    return torques
