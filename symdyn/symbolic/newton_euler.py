"""The recursive Newton–Euler algorithm run symbolically, in base-frame coordinates.

Forward (links 1..n, joint axis z_k and point O_k of joint frame ^0B_k, fixed in link k-1):
    a(O_k)      = a(O_{k-1}) + alpha_{k-1} x (O_k - O_{k-1}) + w_{k-1} x (w_{k-1} x (O_k - O_{k-1}))
    revolute:   w_k = w_{k-1} + z_k dq_k,   alpha_k = alpha_{k-1} + z_k ddq_k + w_{k-1} x z_k dq_k
    prismatic:  w_k = w_{k-1}, alpha_k = alpha_{k-1},
                a(O_k) += z_k ddq_k + 2 w_{k-1} x z_k dq_k            (as a point of link k)
    a_ck        = a(O_k) + alpha_k x (p_ck - O_k) + w_k x (w_k x (p_ck - O_k))
with the base accelerating at -g0 to account for gravity.
Backward (moments about O_k):
    F_k = m_k a_ck + F_{k+1}
    N_k = N_{k+1} + (O_{k+1} - O_k) x F_{k+1} + (p_ck - O_k) x m_k a_ck + I_k alpha_k + w_k x I_k w_k
    tau_k = z_k . N_k (revolute) or z_k . F_k (prismatic)
where I_k = R_k I_ck R_k^T.  M and g follow by zeroing inputs: column j of M is tau with
dq = 0, ddq = e_j and no gravity; g is tau with dq = ddq = 0.
"""
from __future__ import annotations

import sympy

from .conventions import christoffel_from_mass_matrix
from .kinematics import chain_kinematics, centre_of_mass_positions
from ..progress import progress


def newton_euler_torques(robot, chain, dq, ddq, with_gravity=True) -> sympy.Matrix:
    """Joint torques of the rigid links (no motor inertia, no friction), (n, 1)."""
    n = robot.dof
    zero = sympy.zeros(3, 1)
    gravity = sympy.Matrix(robot.gravity) if with_gravity else zero
    positions = centre_of_mass_positions(robot, chain)
    axes = [chain.joint_frames[k][:3, 2] for k in range(n)]
    points = [chain.joint_frames[k][:3, 3] for k in range(n)]
    omega, alpha = zero, zero
    reference_point = zero
    reference_acceleration = -gravity
    state = []
    for k in range(n):
        z, point = axes[k], points[k]
        offset = point - reference_point
        acceleration = (reference_acceleration + alpha.cross(offset)
                        + omega.cross(omega.cross(offset)))
        if robot.links[k].is_revolute:
            new_omega = omega + z * dq[k]
            new_alpha = alpha + z * ddq[k] + omega.cross(z) * dq[k]
        else:
            new_omega, new_alpha = omega, alpha
            acceleration = acceleration + z * ddq[k] + 2 * omega.cross(z) * dq[k]
        omega, alpha = new_omega, new_alpha
        reference_point, reference_acceleration = point, acceleration
        lever = positions[k] - point
        com_acceleration = acceleration + alpha.cross(lever) + omega.cross(omega.cross(lever))
        state.append((omega, alpha, com_acceleration, lever))
    torques = sympy.zeros(n, 1)
    force, moment = zero, zero
    for k in reversed(range(n)):
        link = robot.links[k]
        omega, alpha, com_acceleration, lever = state[k]
        rotation = chain.link_frames[k + 1][:3, :3]
        inertia = rotation * link.inertia_matrix * rotation.T
        inertial_force = link.mass * com_acceleration
        arm = points[k + 1] - points[k] if k + 1 < n else zero
        moment = (moment + arm.cross(force) + lever.cross(inertial_force) + inertia * alpha
                  + omega.cross(inertia * omega))
        force = force + inertial_force
        torques[k, 0] = axes[k].dot(moment if link.is_revolute else force)
    return torques


def derive_newton_euler(robot, q, dq, ddq, show_progress=False) -> dict:
    """tau by the symbolic RNEA; M, g by zeroing inputs; the Christoffel symbols of M (C is
    formed from them by :func:`~symdyn.symbolic.derivation.derive`)."""
    n = robot.dof
    chain = chain_kinematics(robot, q)
    zeros = [sympy.Integer(0)] * n
    mass_matrix = sympy.zeros(n, n)
    for j in progress(range(n), "M columns", show_progress):
        unit = [sympy.Integer(1) if i == j else sympy.Integer(0) for i in range(n)]
        mass_matrix[:, j] = newton_euler_torques(robot, chain, zeros, unit, with_gravity=False)
    for i, link in enumerate(robot.links):
        mass_matrix[i, i] += link.reflected_motor_inertia
    gravity = newton_euler_torques(robot, chain, zeros, zeros, with_gravity=True)
    rigid_torque = newton_euler_torques(robot, chain, dq, ddq, with_gravity=True)
    motor = sympy.Matrix([link.reflected_motor_inertia * a for link, a in zip(robot.links, ddq)])
    christoffel = christoffel_from_mass_matrix(mass_matrix, q)
    return {"M": mass_matrix, "christoffel": christoffel, "g": gravity,
            "rigid_torque": rigid_torque + motor}
