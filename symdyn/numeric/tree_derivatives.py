"""Analytic derivatives of the inverse and forward dynamics of kinematic trees, the numeric
reference in Pinocchio's conventions (``computeRNEADerivatives``,
``computeABADerivatives``), on top of :mod:`symdyn.numeric.tree`.

Tangent space
-------------
The derivative with respect to ``q`` is taken along the tangent space (nv columns) as
Pinocchio does: column ``k`` is ``d/de f(integrate(q, e e_k))`` at ``e = 0``.  For every
joint (revolute, prismatic, free flyer) that is a right perturbation of the joint's
placement in its parent, ``M(q + e e_k) = M(q) exp(e s_k)`` with ``s_k`` the k-th column
of the joint's motion subspace ``S`` (the free flyer's: the base twist in the base frame).

Route (exact, no differences)
-----------------------------
The tangent-linear recursive Newton-Euler algorithm: the RNEA's forward and backward
passes differentiated by the chain rule, all nv directions at once as 6 x nv matrices.
With ``X_i`` the motion transform from the parent to body ``i`` (it varies as
``dX_i = -(s x) X_i`` along its own joint's ``s``), ``m x`` and ``m x*`` the motion and
force cross products, and ``B(h)`` the matrix with ``B(h) m = m x* h``::

    dv_i = X_i dv_parent + [joint i] (X_i v_parent) x S_i            (q; + S_i for v)
    da_i = X_i da_parent + [joint i] (X_i a_parent) x S_i - (S_i qd_i) x dv_i
           (v: + [joint i] v_i x S_i)
    df_i = I_i da_i + (v_i x*) I_i dv_i + B(I_i v_i) dv_i
    dF_parent += X_i^T dF_i + [joint i] X_i^T B(F_i) S_i              (q only)
    dtau_i = S_i^T dF_i

``[joint i]`` marks the columns of joint ``i``'s own velocity entries; ``a_parent`` of a
root is ``(-gravity, 0)`` and ``F`` the forces accumulated towards the root.  The forward
dynamics' derivatives follow from ``tau(q, v, a(q, v, tau)) = tau``:
``da/dq = -M^-1 dtau/dq``, ``da/dv = -M^-1 dtau/dv`` at ``a = aba(q, v, tau)`` and
``da/dtau = M^-1``.
"""
from __future__ import annotations

import warnings
from typing import NamedTuple

import numpy as np

from ..errors import SymdynError
from ..model.spatial import numeric_inverse_motion_transform, numeric_skew
from ..model.topology import WORLD
from . import tree
from .tree import TreeModel


class RneaDerivatives(NamedTuple):
    """``dtau_dq``, ``dtau_dv``, ``dtau_da`` (each nv x nv; ``dtau_da = M``)."""

    dtau_dq: np.ndarray
    dtau_dv: np.ndarray
    dtau_da: np.ndarray


#: The earlier names of the acceleration's derivatives -> Pinocchio's.
DEPRECATED_ACCELERATION_NAMES = {"da_dq": "ddq_dq", "da_dv": "ddq_dv", "da_dtau": "ddq_dtau"}


def with_deprecated_acceleration_names(cls):
    """``cls`` (a NamedTuple with ``ddq_dq``, ``ddq_dv``, ``ddq_dtau``) with read-only
    properties of :data:`DEPRECATED_ACCELERATION_NAMES` that warn (kept for one release)."""
    def reader(old, new):
        def read(self):
            warnings.warn(f"{old} is deprecated: use {new} (Pinocchio's name)",
                          DeprecationWarning, stacklevel=2)
            return getattr(self, new)
        return property(read, doc=f"Deprecated name of ``{new}``.")
    for old, new in DEPRECATED_ACCELERATION_NAMES.items():
        setattr(cls, old, reader(old, new))
    return cls


@with_deprecated_acceleration_names
class AbaDerivatives(NamedTuple):
    """``ddq_dq``, ``ddq_dv``, ``ddq_dtau`` (each nv x nv; ``ddq_dtau = M^-1``), Pinocchio's
    names (``computeABADerivatives``); ``da_dq``, ``da_dv``, ``da_dtau`` are their
    deprecated earlier names."""

    ddq_dq: np.ndarray
    ddq_dv: np.ndarray
    ddq_dtau: np.ndarray


def _motion_cross(motion):
    """``m x`` as a 6x6 matrix: ``(w x n_lin + v x n_ang, w x n_ang)``."""
    linear, angular = numeric_skew(motion[:3]), numeric_skew(motion[3:])
    return np.block([[angular, linear], [np.zeros((3, 3)), angular]])


def _force_cross(motion):
    """``m x*`` as a 6x6 matrix: ``-(m x)^T``."""
    return -_motion_cross(motion).T


def _force_bilinear(force):
    """``B(h)`` with ``B(h) m = m x* h``: ``[[0, -[h_lin]x], [-[h_lin]x, -[h_ang]x]]``."""
    linear, angular = numeric_skew(force[:3]), numeric_skew(force[3:])
    return np.block([[np.zeros((3, 3)), -linear], [-linear, -angular]])


class MotionDerivatives(NamedTuple):
    """Per body (lists, LOCAL frames): the parent-to-body motion ``transforms`` (6, 6),
    ``velocities`` and ``accelerations`` (6,), and their derivatives along the tangent of
    ``q`` and along ``v`` (each 6 x nv), ``a`` held fixed."""

    transforms: list
    velocities: list
    accelerations: list
    velocity_dq: list
    acceleration_dq: list
    velocity_dv: list
    acceleration_dv: list


def motion_derivatives(model: TreeModel, q, v, a, with_gravity: bool = True) -> MotionDerivatives:
    """The bodies' velocities and accelerations (the RNEA's forward pass, from the base
    acceleration ``(-gravity, 0)`` if ``with_gravity``) and their tangent-linear
    derivatives (module docstring)."""
    v = np.asarray(v, dtype=float)
    transforms = [numeric_inverse_motion_transform(*placement) for placement in tree.joint_placements(model, q)]
    velocities, accelerations = tree.body_motions(model, q, v, a, with_gravity=with_gravity)
    nv = model.nv
    root_acceleration = np.concatenate([-model.gravity, np.zeros(3)]) if with_gravity \
        else np.zeros(6)
    dvel_q, dacc_q, dvel_v, dacc_v = [], [], [], []
    for index, body in enumerate(model.bodies):
        parent, transform = body.parent, transforms[index]
        columns = slice(model.v_index[index], model.v_index[index] + body.nv)
        subspace = body.motion_subspace
        if parent == WORLD:
            parent_velocity, parent_acceleration = np.zeros(6), root_acceleration
            dv_q, da_q, dv_v, da_v = (np.zeros((6, nv)) for _ in range(4))
        else:
            parent_velocity, parent_acceleration = velocities[parent], accelerations[parent]
            dv_q, da_q = transform @ dvel_q[parent], transform @ dacc_q[parent]
            dv_v, da_v = transform @ dvel_v[parent], transform @ dacc_v[parent]
        dv_q[:, columns] += _motion_cross(transform @ parent_velocity) @ subspace
        da_q[:, columns] += _motion_cross(transform @ parent_acceleration) @ subspace
        dv_v[:, columns] += subspace
        joint_cross = _motion_cross(subspace @ v[columns])
        da_q -= joint_cross @ dv_q
        da_v -= joint_cross @ dv_v
        da_v[:, columns] += _motion_cross(velocities[index]) @ subspace
        dvel_q.append(dv_q)
        dacc_q.append(da_q)
        dvel_v.append(dv_v)
        dacc_v.append(da_v)
    return MotionDerivatives(transforms, velocities, accelerations, dvel_q, dacc_q, dvel_v,
                             dacc_v)


def rnea_derivatives(model: TreeModel, q, v, a, external=None) -> RneaDerivatives:
    """The partial derivatives of ``tau = rnea(q, v, a)`` (module docstring), as
    ``pinocchio.computeRNEADerivatives(model, data, q, v, a)`` returns them.

    ``external``, optional: one wrench (6,) per body (force, moment about the body
    origin, in the body frame: Pinocchio's ``fext``), acting on the body and fixed in its
    frame: ``tau = rnea(q, v, a) - sum_i J_i^T f_i``, as
    ``computeRNEADerivatives(model, data, q, v, a, fext)``."""
    motions = motion_derivatives(model, q, v, a, with_gravity=True)
    nv, count = model.nv, len(model.bodies)
    if external is None:
        external = np.zeros((count, 6))
    external = np.asarray(external, dtype=float)
    if external.shape != (count, 6):
        raise SymdynError(f"tree model: external wrenches must have shape ({count}, 6), "
                          f"got {external.shape}")
    forces, dforce_q, dforce_v = [], [], []
    for index, body in enumerate(model.bodies):
        inertia, velocity = body.spatial_inertia, motions.velocities[index]
        momentum_part = _force_cross(velocity) @ inertia + _force_bilinear(inertia @ velocity)
        dforce_q.append(inertia @ motions.acceleration_dq[index]
                        + momentum_part @ motions.velocity_dq[index])
        dforce_v.append(inertia @ motions.acceleration_dv[index]
                        + momentum_part @ motions.velocity_dv[index])
        forces.append(inertia @ motions.accelerations[index]
                      + _force_cross(velocity) @ (inertia @ velocity) - external[index])
    dtau_dq, dtau_dv = np.zeros((nv, nv)), np.zeros((nv, nv))
    for index in range(count - 1, -1, -1):
        body = model.bodies[index]
        rows = slice(model.v_index[index], model.v_index[index] + body.nv)
        subspace = body.motion_subspace
        dtau_dq[rows] = subspace.T @ dforce_q[index]
        dtau_dv[rows] = subspace.T @ dforce_v[index]
        if body.parent != WORLD:
            transposed = motions.transforms[index].T
            dforce_q[body.parent] = dforce_q[body.parent] + transposed @ dforce_q[index]
            dforce_q[body.parent][:, rows] += transposed @ _force_bilinear(forces[index]) @ subspace
            dforce_v[body.parent] = dforce_v[body.parent] + transposed @ dforce_v[index]
            forces[body.parent] = forces[body.parent] + transposed @ forces[index]
    return RneaDerivatives(dtau_dq, dtau_dv, tree.crba(model, q))


def aba_derivatives(model: TreeModel, q, v, tau) -> AbaDerivatives:
    """The partial derivatives of ``a = aba(q, v, tau)`` (module docstring), as
    ``pinocchio.computeABADerivatives(model, data, q, v, tau)`` returns them."""
    acceleration = tree.aba(model, q, v, tau)
    derivatives = rnea_derivatives(model, q, v, acceleration)
    factor = np.linalg.cholesky(derivatives.dtau_da)
    inverse = np.linalg.solve(factor.T, np.linalg.solve(factor, np.eye(model.nv)))
    inverse = 0.5 * (inverse + inverse.T)
    return AbaDerivatives(-inverse @ derivatives.dtau_dq, -inverse @ derivatives.dtau_dv, inverse)
