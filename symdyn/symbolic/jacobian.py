"""The Jacobian form of the Lagrangian (Spong, Hutchinson & Vidyasagar, sec. 7.2).

    D(q) = sum_k [ m_k A_k^T A_k + B_k^T R_k I_k R_k^T B_k ]

with A_k, B_k the linear and angular COM Jacobians, R_k = ^0R_k and I_k the inertia about
the COM in frame-k axes.  C comes from the Christoffel symbols of D (by differentiation),
and g = dV/dq with V = - sum_k m_k g0^T p_ck.
"""
from __future__ import annotations

import sympy

from .conventions import christoffel_from_mass_matrix
from .differentiation import Differentiator
from .kinematics import chain_kinematics, centre_of_mass_jacobians, centre_of_mass_positions
from .products import matrix_product
from ..progress import progress


def potential_energy(robot, chain) -> sympy.Expr:
    """V(q) = - sum_k m_k g0 . p_ck (J)."""
    gravity = sympy.Matrix(robot.gravity)
    positions = centre_of_mass_positions(robot, chain)
    return -sum((link.mass * matrix_product(gravity.T, p)[0, 0]
                 for link, p in zip(robot.links, positions)), sympy.Integer(0))


def derive_jacobian(robot, q, dq, show_progress=False) -> dict:
    """M, the Christoffel symbols and g by the Jacobian form (C is formed from the symbols
    by :func:`~symdyn.symbolic.derivation.derive`); see the module docstring."""
    n = robot.dof
    chain = chain_kinematics(robot, q)
    jacobians = centre_of_mass_jacobians(robot, chain)
    mass_matrix = sympy.zeros(n, n)
    for k in progress(range(n), "D(q)", show_progress):
        link = robot.links[k]
        linear, angular = jacobians[k]
        rotation = chain.link_frames[k + 1][:3, :3]
        world_inertia = rotation * link.inertia_matrix * rotation.T
        mass_matrix += link.mass * (linear.T * linear) + angular.T * world_inertia * angular
    for i, link in enumerate(robot.links):
        mass_matrix[i, i] += link.reflected_motor_inertia
    christoffel = christoffel_from_mass_matrix(mass_matrix, q)
    potential = potential_energy(robot, chain)
    gravity = sympy.Matrix([Differentiator(qi)(potential) for qi in q])
    return {"M": mass_matrix, "christoffel": christoffel, "g": gravity}
