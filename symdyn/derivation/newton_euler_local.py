"""The recursive Newton–Euler in link-frame coordinates, run symbolically: the cheap route
to tau (and h = tau at ddq = 0) for emitted code.

The recursion is the one of :mod:`symdyn.numeric_rnea` (Luh, Walker & Paul for the
standard convention, Craig for the modified one), with every quantity a SymPy expression
in the frame of its own link, so that the rotations stay 3x3 products of one joint's sin
and cos and common subexpressions collect well.  It is cross-checked against the
Euler–Lagrange model by the backend tests (tau to 1e-12).
"""
from __future__ import annotations

import sympy

from ..kinematics import chain_kinematics
from ..robot import MODIFIED


def _cross(u, v):
    return sympy.Matrix([u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2],
                         u[0] * v[1] - u[1] * v[0]])


def local_newton_euler_torque(robot, q, dq, ddq, with_gravity=True, with_friction=True):
    """tau (n, 1) by the link-frame RNEA, motor inertia and (optionally) friction included."""
    n = robot.dof
    chain = chain_kinematics(robot, q)
    modified = robot.convention == MODIFIED
    z = sympy.Matrix([0, 0, 1])
    zero = sympy.zeros(3, 1)
    omega, domega = zero, zero
    acceleration = -sympy.Matrix(robot.gravity) if with_gravity else zero
    rotations, origins, forces, moments = [], [], [], []
    for i, link in enumerate(robot.links):
        local = chain.local[i]
        rotation, origin = local[:3, :3], local[:3, 3]
        rt = rotation.T
        rotations.append(rotation)
        origins.append(origin)
        if modified:
            acceleration = rt * (acceleration + _cross(domega, origin)
                                 + _cross(omega, _cross(omega, origin)))
            omega_local, domega_local = rt * omega, rt * domega
            if link.is_revolute:
                domega_local = domega_local + _cross(omega_local, z * dq[i]) + z * ddq[i]
                omega_local = omega_local + z * dq[i]
            else:
                acceleration = acceleration + 2 * _cross(omega_local, z * dq[i]) + z * ddq[i]
            omega, domega = omega_local, domega_local
        else:
            pstar = rt * origin
            if link.is_revolute:
                domega = rt * (domega + z * ddq[i] + _cross(omega, z * dq[i]))
                omega = rt * (omega + z * dq[i])
                acceleration = (rt * acceleration + _cross(domega, pstar)
                                + _cross(omega, _cross(omega, pstar)))
            else:
                omega, domega = rt * omega, rt * domega
                acceleration = (rt * (acceleration + z * ddq[i]) + _cross(domega, pstar)
                                + 2 * _cross(omega, rt * (z * dq[i]))
                                + _cross(omega, _cross(omega, pstar)))
        com = sympy.Matrix(link.com)
        com_acceleration = (acceleration + _cross(domega, com)
                            + _cross(omega, _cross(omega, com)))
        inertia = link.inertia_matrix
        forces.append(link.mass * com_acceleration)
        moments.append(inertia * domega + _cross(omega, inertia * omega))
    torque = sympy.zeros(n, 1)
    force, moment = zero, zero
    for i in reversed(range(n)):
        link = robot.links[i]
        rotation_next = rotations[i + 1] if i + 1 < n else sympy.eye(3)
        transmitted = rotation_next * force
        com = sympy.Matrix(link.com)
        if modified:
            origin_next = origins[i + 1] if i + 1 < n else zero
            moment = (moments[i] + rotation_next * moment + _cross(com, forces[i])
                      + _cross(origin_next, transmitted))
            axis = z
        else:
            pstar = rotations[i].T * origins[i]
            moment = (rotation_next * moment + _cross(pstar, transmitted)
                      + _cross(pstar + com, forces[i]) + moments[i])
            axis = rotations[i].T * z
        force = transmitted + forces[i]
        generalised = force if not link.is_revolute else moment
        value = (generalised.T * axis)[0, 0] + link.reflected_motor_inertia * ddq[i]
        if with_friction:
            value += link.viscous * dq[i] + link.coulomb * sympy.sign(dq[i])
        torque[i, 0] = value
    return torque
