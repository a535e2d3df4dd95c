"""Pinocchio 4.1's contact, impulse, centroidal and task-space calls as the tests use them
(docs/PINOCCHIO_CONTACTS.md): LOCAL ``RigidConstraintModel`` s on named frames, with
Baumgarte gains and anchors where given.  ``items`` are (frame name, ``'3d'`` or ``'6d'``)
pairs (:func:`symdyn.runtime.tree_dynamics.contact_set` of a set's text)."""
from __future__ import annotations

import numpy as np
import pinocchio as pin

from symdyn.runtime.tree_dynamics import contact_set


def items_of(contacts) -> tuple:
    """(frame, kind) pairs of a set's text, or the pairs themselves."""
    return contact_set(contacts) if isinstance(contacts, str) else tuple(contacts)


def constraint_models(model, contacts, gains=(0.0, 0.0), anchors=None) -> list:
    """LOCAL ``RigidConstraintModel`` s on the frames (``pin.BODY`` frames by name), joint 2
    the world at ``anchors[k]`` (a world position, 3) or at the identity, with
    ``m_baumgarte_parameters`` Kp, Kd = ``gains``."""
    constraints = []
    for index, (name, kind) in enumerate(items_of(contacts)):
        frame = model.frames[model.getFrameId(name, pin.BODY)]
        anchor = pin.SE3.Identity() if anchors is None else \
            pin.SE3(np.eye(3), np.asarray(anchors[index], dtype=float))
        kind = pin.ContactType.CONTACT_6D if kind == "6d" else pin.ContactType.CONTACT_3D
        constraint = pin.RigidConstraintModel(kind, model, frame.parentJoint, frame.placement,
                                              0, anchor, pin.LOCAL)
        constraint.m_baumgarte_parameters.Kp = float(gains[0])
        constraint.m_baumgarte_parameters.Kd = float(gains[1])
        constraints.append(constraint)
    return constraints


def _initialised(model, constraints):
    datas = [constraint.createData() for constraint in constraints]
    data = model.createData()
    pin.initConstraintDynamics(model, data, constraints, datas)
    return data, datas


def constraint_dynamics(model, contacts, q, v, tau, gains=(0.0, 0.0), anchors=None):
    """(a, lambda) of ``constraintDynamics`` with the default ``ProximalSettings()``
    (mu = 0, one exact KKT solve)."""
    constraints = constraint_models(model, contacts, gains, anchors)
    data, datas = _initialised(model, constraints)
    acceleration = pin.constraintDynamics(model, data, q, v, tau, constraints, datas,
                                          pin.ProximalSettings())
    return acceleration.copy(), data.lambda_c.copy()


def impulse_dynamics(model, contacts, q, v):
    """(v+, ``data.impulse_c``) of ``impulseDynamics`` with r_coeff = 0 and mu = 0."""
    constraints = constraint_models(model, contacts)
    data, datas = _initialised(model, constraints)
    velocity = pin.impulseDynamics(model, data, q, v, constraints, datas, 0.0,
                                   pin.ProximalSettings(1e-12, 1e-12, 0.0, 1))
    return velocity.copy(), data.impulse_c.copy()


def delassus_inverse(model, frame, kind, q) -> np.ndarray:
    """inv(``computeDelassusMatrix``) of one LOCAL contact on the frame: its task-space
    inertia Lambda."""
    constraints = constraint_models(model, [(frame, kind)])
    datas = [constraint.createData() for constraint in constraints]
    delassus = pin.computeDelassusMatrix(model, model.createData(), q, constraints, datas,
                                         0.0)
    return np.linalg.inv(delassus)


def mass_matrix(model, q) -> np.ndarray:
    """``crba``, its upper triangle mirrored."""
    upper = pin.crba(model, model.createData(), q)
    return np.triu(upper) + np.triu(upper, 1).T


def local_rows(model, frame, kind, q) -> np.ndarray:
    """The frame's LOCAL Jacobian (``computeFrameJacobian``), its linear rows for '3d'."""
    jacobian = pin.computeFrameJacobian(model, model.createData(), q,
                                        model.getFrameId(frame, pin.BODY), pin.LOCAL)
    return jacobian[:3] if kind == "3d" else jacobian


def centroidal_values(model, q, v) -> tuple:
    """(A_G, A'_G v, I_G): ``computeCentroidalMap``, ``computeCentroidalMapTimeVariation``
    times v, ``data.Ig`` after ``ccrba``."""
    data = model.createData()
    momentum_map = pin.computeCentroidalMap(model, data, q).copy()
    rate = pin.computeCentroidalMapTimeVariation(model, data, q, v).copy() @ v
    pin.ccrba(model, data, q, v)
    return momentum_map, rate, data.Ig.matrix().copy()
