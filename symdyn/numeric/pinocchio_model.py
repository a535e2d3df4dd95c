"""Build a Pinocchio model from a symdyn robot (for cross-checks and benchmarks).

Pinocchio (PyPI ``pin``) is an optional dependency.  With every joint in the numeric form
^{i-1}T_i = C_i X_i(q_i) P_i of :mod:`symdyn.numeric.joint_frames`, joint i of the Pinocchio
model is placed at K_i = P_{i-1} C_i relative to joint i-1 (P_0 the base transform) and
moves about (or along) its unit axis a_i (``JointModelRX/RY/RZ``, ``PX/PY/PZ`` along the
positive basis axes, the ``Unaligned`` joints otherwise); link i's body, whose inertial
data are given after P_i, is placed with them already moved into the joint frame.  Rotor
inertias go to ``model.armature``; friction is not modelled.  A frame ``tool`` is added at
P_n times the tool transform.

With ``z_axes=True`` every joint moves about (along) the z axis of its Pinocchio frame
instead: joint i is placed at K_i B_i with B_i a rotation taking z onto a_i, its body's data
are turned by B_i^T and the next joint's placement starts with B_i^T (the model the C++
bench timer reads, which knows RZ and PZ joints only).
"""
from __future__ import annotations

import numpy as np

from ..model.spatial import numeric_z_alignment
from ..model.mimic import refuse_mimic
from .rnea import numeric_robot

_BASIS = {(1.0, 0.0, 0.0): "X", (0.0, 1.0, 0.0): "Y", (0.0, 0.0, 1.0): "Z"}


def _joint_model(pinocchio, axis, prismatic: bool):
    letter = _BASIS.get(tuple(float(a) for a in axis))
    if letter is not None:
        return getattr(pinocchio, f"JointModel{'P' if prismatic else 'R'}{letter}")()
    if prismatic:
        return pinocchio.JointModelPrismaticUnaligned(np.array(axis, dtype=float))
    return pinocchio.JointModelRevoluteUnaligned(np.array(axis, dtype=float))


def pinocchio_model(robot, params=None, z_axes: bool = False):
    """A ``pinocchio.Model`` of ``robot`` (numeric parameters only); ``z_axes``: every joint
    about its frame's z axis (see the module docstring)."""
    import pinocchio

    refuse_mimic(robot, "the Pinocchio model")
    numeric = numeric_robot(robot, params)
    frames = numeric.frames
    model = pinocchio.Model()
    parent = 0
    turn = np.eye(3)                         # B_{i-1}^T of the previous joint (z_axes)
    for i in range(robot.dof):
        rotation, offset = frames.constant[i][:3, :3], frames.constant[i][:3, 3]
        axis, com, inertia = frames.axis[i], frames.com[i], frames.inertia[i]
        if z_axes:
            align = numeric_z_alignment(axis)
            rotation, offset = turn @ rotation @ align, turn @ offset
            com, inertia = align.T @ com, align.T @ inertia @ align
            axis, turn = np.array([0.0, 0.0, 1.0]), align.T
        placement = pinocchio.SE3(rotation.copy(), offset.copy())
        joint = _joint_model(pinocchio, axis, bool(frames.prismatic[i]))
        joint_id = model.addJoint(parent, joint, placement, robot.joint_names[i])
        body = pinocchio.Inertia(float(frames.mass[i]), com.copy(), inertia.copy())
        model.appendBodyToJoint(joint_id, body, pinocchio.SE3.Identity())
        parent = joint_id
    tool = frames.after[-1] @ frames.tool
    if z_axes:
        tool = np.vstack([np.hstack([turn @ tool[:3, :3], (turn @ tool[:3, 3])[:, None]]),
                          [[0, 0, 0, 1.0]]])
    model.addFrame(pinocchio.Frame("tool", parent, 0, pinocchio.SE3(tool[:3, :3].copy(),
                                                                   tool[:3, 3].copy()),
                                   pinocchio.FrameType.OP_FRAME))
    model.gravity.linear = numeric.gravity
    model.armature = numeric.motor.copy()
    return model
