"""Kinetic and potential energy computed numerically from forward kinematics.

Independent of every derivation: every joint is put in the numeric form ^{i-1}T_i =
C_i X_i(q_i) P_i (:mod:`symdyn.numeric.joint_frames`; X a rotation about, or translation
along, the unit axis a_i), frames are multiplied out numerically, and link velocities are
propagated in world coordinates, with z_j = R_j a_j the world axis of joint j and o_j a
point on it (the origin of joint frame J_j):

    omega_k = sum_{j <= k, revolute} z_j dq_j
    v_ck    = sum_{j <= k} (z_j x (p_ck - o_j) dq_j  or  z_j dq_j)
    T = sum_k 1/2 m_k |v_ck|^2 + 1/2 omega_k^T R_k I_k R_k^T omega_k + 1/2 J_m,k G_k^2 dq_k^2
    V = - sum_k m_k g0 . p_ck
"""
from __future__ import annotations

import numpy as np

from ..errors import SymdynError
from ..model.mimic import coupling
from .joint_frames import origin_matrix
from .rnea import numeric_robot


def _joint_poses(model, q):
    """World poses of the joint frames J_k (link k's data are given in J_k there)."""
    return model.frames.joint_poses(np.asarray(q, float))


def kinetic_energy(robot, q, dq, params=None) -> float:
    """T(q, dq) in J for one state (n,), motor rotors included (mimic joints: T of the
    full chain at q_full = G q + b, v_full = G dq)."""
    coupled = coupling(robot)
    if coupled is not None:
        return kinetic_energy(coupled.full, *coupled.numeric_states(q, dq), params=params)
    model = numeric_robot(robot, params)
    frames = model.frames
    q, dq = np.asarray(q, float), np.asarray(dq, float)
    poses = _joint_poses(model, q)
    energy = 0.5 * float(np.sum(model.motor * dq * dq))
    for k in range(len(q)):
        rotation = poses[k][:3, :3]
        com = rotation @ frames.com[k] + poses[k][:3, 3]
        omega = np.zeros(3)
        velocity = np.zeros(3)
        for j in range(k + 1):
            axis, origin = poses[j][:3, :3] @ frames.axis[j], poses[j][:3, 3]
            if frames.prismatic[j]:
                velocity += axis * dq[j]
            else:
                omega += axis * dq[j]
                velocity += np.cross(axis, com - origin) * dq[j]
        inertia = rotation @ frames.inertia[k] @ rotation.T
        energy += 0.5 * frames.mass[k] * velocity @ velocity + 0.5 * omega @ inertia @ omega
    return energy


def potential_energy(robot, q, params=None) -> float:
    """V(q) = - sum m_k g0 . p_ck in J for one state (n,)."""
    coupled = coupling(robot)
    if coupled is not None:
        return potential_energy(coupled.full, *coupled.numeric_states(q), params=params)
    model = numeric_robot(robot, params)
    frames = model.frames
    energy = 0.0
    for k, pose in enumerate(_joint_poses(model, q)):
        com = pose[:3, :3] @ frames.com[k] + pose[:3, 3]
        energy -= frames.mass[k] * model.gravity @ com
    return energy


def tool_pose(robot, q, params=None) -> np.ndarray:
    """The world pose of the tool frame (the last link frame times the tool transform) at
    q, (4, 4)."""
    coupled = coupling(robot)
    if coupled is not None:
        return tool_pose(coupled.full, *coupled.numeric_states(q), params=params)
    model = numeric_robot(robot, params)
    frames = model.frames
    return _joint_poses(model, q)[-1] @ frames.after[-1] @ frames.tool


def frame_pose(robot, q, name: str, params=None) -> np.ndarray:
    """The world pose of the named frame ``name`` (of ``robot.frames``, or ``"tool"``, the
    fk frame, unless a named frame is called so) at q, (4, 4)."""
    coupled = coupling(robot)
    if coupled is not None:
        return frame_pose(coupled.full, *coupled.numeric_states(q), name, params=params)
    model = numeric_robot(robot, params)
    for frame in robot.frames:
        if frame.name == name:
            if frame.link == 0:
                parent = origin_matrix(robot.base)
            else:
                parent = (_joint_poses(model, q)[frame.link - 1]
                          @ model.frames.after[frame.link - 1])
            return parent @ origin_matrix(frame.origin)
    if name == "tool":
        return tool_pose(robot, q, params)
    raise SymdynError(f"{robot.name} has no frame {name!r} (frames: "
                      f"{', '.join(robot.frame_names) or 'none'}, tool)")
