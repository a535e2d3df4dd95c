"""Centroidal quantities and task-space inertia on kinematic trees, the numeric reference in
Pinocchio's conventions (``computeCentroidalMap``, ``computeCentroidalMapTimeVariation``,
``ccrba``, ``centerOfMass(q, v)``; the operational-space inertia of a frame), on top of
:mod:`symdyn.numeric.tree`.

Conventions
-----------
* The centroidal momentum ``h_G = (linear momentum (kg m/s), angular momentum about the
  centre of mass G (kg m^2/s))``, both in world axes: ``h_G = A_G(q) v``.  Each body's
  momentum ``I_i v_i`` (its LOCAL frame) is carried to G by the force transform
  ``X*_G,i``: linear ``R_i l``, angular ``R_i n + (p_i - c) x R_i l``.
* Its rate ``dh_G/dt = A_G a + A'_G v`` is the total wrench on the bodies about G:
  ``sum_i X*_G,i (I_i a_i + v_i x* I_i v_i)``; the drift ``A'_G v`` is that sum at
  ``a = 0`` without gravity (the CoM's own motion drops out: ``c' x m c' = 0``).
* The centroidal inertia ``I_G = sum_i X*_G,i I_i X_i,G`` (6 x 6, world axes about G),
  ``[[m 1, 0], [0, I_c]]``, Pinocchio's ``data.Ig`` after ``ccrba``.
* Task-space inertia of a frame with Jacobian ``J`` (its 3 linear rows for a point, or all
  6; LOCAL or world-aligned): ``Lambda = (J M^-1 J^T)^-1`` and the dynamically consistent
  generalised inverse ``J_bar = M^-1 J^T Lambda`` (nv x m), with ``J J_bar = 1``
  (Khatib's operational-space formulation).
"""
from __future__ import annotations

import numpy as np

from ..errors import SymdynError
from ..model.spatial import numeric_motion_transform, numeric_skew
from ..model.topology import WORLD
from . import tree
from .tree import LOCAL, TreeModel

LINEAR = "3d"
SPATIAL = "6d"


def _to_centroid(model, q):
    """For each body, the 6x6 force transform ``X*_G,i`` from its frame to G (world
    axes), and the centre of mass."""
    world = tree.body_placements(model, q)
    com = tree.center_of_mass(model, q)
    transforms = []
    for rotation, translation in world:
        shifted = numeric_skew(translation - com) @ rotation
        transforms.append(np.block([[rotation, np.zeros((3, 3))], [shifted, rotation]]))
    return transforms, com


def _centroidal_sum(model, q, per_body):
    transforms, _ = _to_centroid(model, q)
    return sum(transform @ value for transform, value in zip(transforms, per_body))


def centroidal_momentum(model: TreeModel, q, v) -> np.ndarray:
    """``h_G`` (6,): linear momentum and angular momentum about the CoM, world axes
    (Pinocchio's ``computeCentroidalMomentum(model, data, q, v)``)."""
    velocities, _ = tree.body_motions(model, q, v)
    return _centroidal_sum(model, q, [body.spatial_inertia @ velocity
                                      for body, velocity in zip(model.bodies, velocities)])


def centroidal_map(model: TreeModel, q) -> np.ndarray:
    """The centroidal momentum matrix ``A_G(q)`` (6, nv), ``h_G = A_G v`` (Pinocchio's
    ``computeCentroidalMap``), from the composite inertias in world coordinates: the
    column of joint ``j``'s motion ``s_j`` (world, about the origin) is
    ``X*_G,world I^c_j s_j`` with ``I^c_j`` the world inertia of the subtree of ``j``."""
    world = tree.body_placements(model, q)
    com = tree.center_of_mass(model, q)
    to_world = [numeric_motion_transform(*placement) for placement in world]
    composite = [np.linalg.inv(x).T @ body.spatial_inertia @ np.linalg.inv(x)
                 for x, body in zip(to_world, model.bodies)]
    for index in range(len(model.bodies) - 1, -1, -1):
        parent = model.bodies[index].parent
        if parent != WORLD:
            composite[parent] = composite[parent] + composite[index]
    to_centroid = np.block([[np.eye(3), np.zeros((3, 3))], [-numeric_skew(com), np.eye(3)]])
    result = np.zeros((6, model.nv))
    for index, body in enumerate(model.bodies):
        start = model.v_index[index]
        motion = to_world[index] @ body.motion_subspace
        result[:, start:start + body.nv] = to_centroid @ composite[index] @ motion
    return result


def centroidal_drift(model: TreeModel, q, v) -> np.ndarray:
    """``A'_G(q, v) v`` (6,), the rate of the centroidal momentum at zero acceleration
    without gravity (Pinocchio's ``computeCentroidalMapTimeVariation(model, data, q, v)
    @ v``)."""
    velocities, accelerations = tree.body_motions(model, q, v)
    wrenches = []
    for body, velocity, acceleration in zip(model.bodies, velocities, accelerations):
        inertia = body.spatial_inertia
        momentum = inertia @ velocity
        angular, linear = velocity[3:], velocity[:3]
        bias = np.concatenate([np.cross(angular, momentum[:3]),
                               np.cross(angular, momentum[3:]) + np.cross(linear, momentum[:3])])
        wrenches.append(inertia @ acceleration + bias)
    return _centroidal_sum(model, q, wrenches)


def centroidal_inertia(model: TreeModel, q) -> np.ndarray:
    """``I_G`` (6, 6), the composite inertia of the whole tree about the CoM in world axes
    (Pinocchio's ``data.Ig.matrix()`` after ``ccrba``)."""
    transforms, _ = _to_centroid(model, q)
    result = np.zeros((6, 6))
    for transform, body in zip(transforms, model.bodies):
        # X*_G,i = X_i,G^T: the motion transform from G to body i is its transpose
        result += transform @ body.spatial_inertia @ transform.T
    return 0.5 * (result + result.T)


def center_of_mass_velocity(model: TreeModel, q, v) -> np.ndarray:
    """The CoM's velocity (3,) in the world (m/s), ``sum_i m_i c_i' / m`` from the bodies'
    velocities (Pinocchio's ``data.vcom[0]`` after ``centerOfMass(model, data, q, v)``)."""
    world = tree.body_placements(model, q)
    velocities, _ = tree.body_motions(model, q, v)
    total = sum(body.mass for body in model.bodies)
    if total <= 0:
        raise SymdynError("tree model: the centre of mass needs a positive total mass")
    weighted = sum(body.mass * (rotation @ (velocity[:3] + np.cross(velocity[3:], body.com)))
                   for body, (rotation, _), velocity in zip(model.bodies, world, velocities))
    return weighted / total


def _task_jacobian(model, q, frame, reference, rows):
    if rows not in (LINEAR, SPATIAL):
        raise SymdynError(f"task-space inertia: rows {rows!r} are not one of "
                          f"{LINEAR}, {SPATIAL}")
    jacobian = tree.frame_jacobian(model, q, frame, reference)
    return jacobian[:3] if rows == LINEAR else jacobian


def _inverse_mass_times(model, q, matrix):
    factor = np.linalg.cholesky(tree.crba(model, q))
    return np.linalg.solve(factor.T, np.linalg.solve(factor, matrix))


def task_space_inertia(model: TreeModel, q, frame, reference: str = LOCAL,
                       rows: str = SPATIAL) -> np.ndarray:
    """``Lambda = (J M^-1 J^T)^-1`` (6 x 6, or 3 x 3 for ``rows='3d'``) of a frame, its
    Jacobian in ``reference`` axes; the inverse of Pinocchio's ``computeDelassusMatrix``
    for one contact on the frame."""
    jacobian = _task_jacobian(model, q, frame, reference, rows)
    delassus = jacobian @ _inverse_mass_times(model, q, jacobian.T)
    inverse = np.linalg.inv(0.5 * (delassus + delassus.T))
    return 0.5 * (inverse + inverse.T)


def dynamically_consistent_inverse(model: TreeModel, q, frame, reference: str = LOCAL,
                                   rows: str = SPATIAL) -> np.ndarray:
    """``J_bar = M^-1 J^T Lambda`` (nv x 6, or nv x 3): the generalised inverse of the
    frame's Jacobian that is consistent with the dynamics (``J J_bar = 1``; the null-space
    projector ``1 - J_bar J`` leaves the task's acceleration alone)."""
    jacobian = _task_jacobian(model, q, frame, reference, rows)
    solved = _inverse_mass_times(model, q, jacobian.T)
    return solved @ task_space_inertia(model, q, frame, reference, rows)
