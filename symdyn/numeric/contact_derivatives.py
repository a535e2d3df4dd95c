"""Analytic derivatives of the contact dynamics of :mod:`symdyn.numeric.contacts` (the exact
KKT solution, ``mu = 0``) with respect to ``q`` (tangent space), ``v`` and ``tau``, as
Pinocchio's ``computeConstraintDynamicsDerivatives`` after ``constraintDynamics`` with
``ProximalSettings(..., mu=0, ...)``.

Route
-----
The solution ``(a, lambda)`` zeroes two residuals::

    F1(q, v, tau, a, lambda) = rnea(q, v, a) - J(q)^T lambda - tau
    F2(q, v, a)              = c(q, v, a)    (the contact rows' acceleration + Baumgarte)

with ``c = J a + gamma + e``: a point's classical acceleration (``a + w x v``), a 6-D
frame's spatial acceleration, each plus ``Kp e_p + Kd e_v``, in the frame (LOCAL) or
rotated into world axes.  Differentiating (implicit functions)::

    [ M  -J^T ] [ da      ]   [ -dF1/dq dq - dF1/dv dv + dtau ]
    [ J   0   ] [ dlambda ] = [ -dF2/dq dq - dF2/dv dv        ]

``dF1/dq`` is the tangent-linear RNEA with the contact forces as external wrenches fixed in
the body frames (:func:`symdyn.numeric.tree_derivatives.rnea_derivatives`), plus, for
world-aligned contacts whose forces turn with the frame in body coordinates,
``-J_local^T [[f]x J_w]``; ``dF2`` comes from the bodies' tangent-linear velocities and
accelerations without gravity (:func:`~symdyn.numeric.tree_derivatives.motion_derivatives`)
carried to the frame: ``d(w x v) = w x dv - v x dw``, and a world-aligned 3-vector
``R x`` varies as ``R (dx - [x]x J_w)`` along the frame's own rotation ``J_w`` (the LOCAL
angular Jacobian).  A 6-D contact's position gain (``log6``'s Jacobian) is not supported.
"""
from __future__ import annotations

from typing import NamedTuple

import numpy as np

from ..errors import SymdynError
from ..model.spatial import numeric_inverse_motion_transform, numeric_skew
from . import contacts as contact_dynamics_module
from . import tree, tree_derivatives
from .tree_derivatives import with_deprecated_acceleration_names
from .contacts import POINT, ProximalSettings
from .tree import LOCAL, LOCAL_WORLD_ALIGNED, TreeModel


@with_deprecated_acceleration_names
class ContactDerivatives(NamedTuple):
    """``ddq_dq``, ``ddq_dv``, ``ddq_dtau`` (nv x nv) and ``dlambda_dq``, ``dlambda_dv``,
    ``dlambda_dtau`` (m x nv), Pinocchio's names
    (``computeConstraintDynamicsDerivatives``); ``da_dq``, ``da_dv``, ``da_dtau`` are the
    first three's deprecated earlier names."""

    ddq_dq: np.ndarray
    ddq_dv: np.ndarray
    ddq_dtau: np.ndarray
    dlambda_dq: np.ndarray
    dlambda_dv: np.ndarray
    dlambda_dtau: np.ndarray


def _frame_transform(frame):
    """The motion transform from the body to the frame fixed on it (6, 6)."""
    return numeric_inverse_motion_transform(frame.rotation, frame.translation)


def _rotated_derivative(rotation, value, derivative, angular_jacobian):
    """``d(R x)`` for the halves of a 6-vector ``x`` given in the frame, along the tangent
    of ``q``: ``R (dx - [x]x J_w)``."""
    result = np.empty_like(derivative)
    for half in (slice(0, 3), slice(3, 6)):
        result[half] = rotation @ (derivative[half] - numeric_skew(value[half]) @ angular_jacobian)
    return result


def _contact_rows(model, q, contact, frame_motion, local_jacobian):
    """The contact's residual ``c`` (local, 6) and its derivatives (6 x nv each)."""
    velocity, acceleration, velocity_dq, acceleration_dq, velocity_dv, acceleration_dv = \
        frame_motion
    if contact.kind == POINT:
        linear, angular = velocity[:3], velocity[3:]
        value = np.concatenate([acceleration[:3] + np.cross(angular, linear), np.zeros(3)])
        d_q = np.vstack([acceleration_dq[:3] + numeric_skew(angular) @ velocity_dq[:3]
                         - numeric_skew(linear) @ velocity_dq[3:], np.zeros((3, model.nv))])
        d_v = np.vstack([acceleration_dv[:3] + numeric_skew(angular) @ velocity_dv[:3]
                         - numeric_skew(linear) @ velocity_dv[3:], np.zeros((3, model.nv))])
    else:
        value, d_q, d_v = acceleration.copy(), acceleration_dq.copy(), acceleration_dv.copy()
    if contact.position_gain or contact.velocity_gain:
        mask = np.array([1.0] * 3 + [0.0 if contact.kind == POINT else 1.0] * 3)
        value += contact.velocity_gain * mask * velocity
        d_q += contact.velocity_gain * mask[:, None] * velocity_dq
        d_v += contact.velocity_gain * mask[:, None] * velocity_dv
    if contact.position_gain:
        if contact.kind != POINT:
            raise SymdynError(f"contact derivatives: the position gain of the 6-D contact on "
                              f"{contact.frame!r} is not yet supported")
        rotation, origin = tree.frame_placements(model, q)[model.frame_index(contact.frame)]
        error = rotation.T @ (origin - contact.anchor[1])
        value[:3] += contact.position_gain * error
        d_q[:3] += contact.position_gain * (local_jacobian[:3]
                                            + numeric_skew(error) @ local_jacobian[3:])
    return value, d_q, d_v


def contact_dynamics_derivatives(model: TreeModel, q, v, tau, contacts) -> ContactDerivatives:
    """The derivatives of :func:`symdyn.numeric.contacts.contact_dynamics` (``mu = 0``)
    with respect to ``q`` (tangent), ``v`` and ``tau`` (module docstring)."""
    contacts = contact_dynamics_module.contacts_of(model, contacts)
    solution = contact_dynamics_module.contact_dynamics(model, q, v, tau, contacts,
                                                        ProximalSettings())
    acceleration, forces = solution.acceleration, solution.forces
    nv, count = model.nv, len(model.bodies)
    placements = tree.frame_placements(model, q)
    motions = tree_derivatives.motion_derivatives(model, q, v, acceleration, with_gravity=False)
    external = np.zeros((count, 6))
    force_dq = np.zeros((nv, nv))
    residual_dq, residual_dv = [], []
    start = 0
    for contact in contacts:
        index = model.frame_index(contact.frame)
        frame = model.frames[index]
        rotation = placements[index][0]
        transform = _frame_transform(frame)
        local_jacobian = tree.frame_jacobian(model, q, index, LOCAL)
        wrench = np.zeros(6)
        wrench[:contact.size] = forces[start:start + contact.size]
        start += contact.size
        if contact.reference == LOCAL_WORLD_ALIGNED:               # world axes -> frame
            wrench = np.concatenate([rotation.T @ wrench[:3], rotation.T @ wrench[3:]])
            turning = np.vstack([numeric_skew(wrench[:3]) @ local_jacobian[3:],
                                 numeric_skew(wrench[3:]) @ local_jacobian[3:]])
            force_dq -= local_jacobian.T @ turning
        external[frame.body] += transform.T @ wrench
        body = frame.body
        frame_motion = (transform @ motions.velocities[body], transform @ motions.accelerations[body],
                        transform @ motions.velocity_dq[body],
                        transform @ motions.acceleration_dq[body],
                        transform @ motions.velocity_dv[body],
                        transform @ motions.acceleration_dv[body])
        value, d_q, d_v = _contact_rows(model, q, contact, frame_motion, local_jacobian)
        if contact.reference == LOCAL_WORLD_ALIGNED:
            d_q = _rotated_derivative(rotation, value, d_q, local_jacobian[3:])
            d_v = np.vstack([rotation @ d_v[:3], rotation @ d_v[3:]])
        rows = slice(0, contact.size)
        residual_dq.append(d_q[rows])
        residual_dv.append(d_v[rows])
    inverse_dynamics = tree_derivatives.rnea_derivatives(model, q, v, acceleration, external)
    jacobian = contact_dynamics_module.contact_jacobian(model, q, contacts)
    size = len(jacobian)
    kkt = np.block([[inverse_dynamics.dtau_da, -jacobian.T], [jacobian, np.zeros((size, size))]])
    right = np.hstack([
        -np.vstack([inverse_dynamics.dtau_dq + force_dq, np.vstack(residual_dq)]),
        -np.vstack([inverse_dynamics.dtau_dv, np.vstack(residual_dv)]),
        np.vstack([np.eye(nv), np.zeros((size, nv))])])
    solved = np.linalg.solve(kkt, right)
    parts = [solved[:, k * nv:(k + 1) * nv] for k in range(3)]
    return ContactDerivatives(parts[0][:nv], parts[1][:nv], parts[2][:nv],
                              parts[0][nv:], parts[1][nv:], parts[2][nv:])
