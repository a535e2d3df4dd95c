"""Pinocchio models as symbolic trees (``TreeRobot``) for the tests: every number of the
``pin.Model`` (joint placements, axes, inertias, armature, frames, gravity) read as the
exact rational of its shortest decimal form, as ``symdyn.model.exact`` makes a robot
file's numbers, so that generated code is compared with Pinocchio at the same values."""
from __future__ import annotations

from pathlib import Path

import numpy as np

from symdyn.model.joints import Frame, Origin
from symdyn.model.robot import Link
from symdyn.model.tree import FIXED, FLOATING, RigidBody, TreeRobot

AXES = {"X": (1.0, 0.0, 0.0), "Y": (0.0, 1.0, 0.0), "Z": (0.0, 0.0, 1.0)}


def _origin(placement) -> Origin:
    return Origin.from_matrix(np.asarray(placement.homogeneous, dtype=float).tolist())


def _joint(joint):
    """(type, axis) of a 1-dof Pinocchio joint."""
    name = joint.shortname()
    if name in ("JointModelRX", "JointModelRY", "JointModelRZ"):
        return "revolute", AXES[name[-1]]
    if name in ("JointModelPX", "JointModelPY", "JointModelPZ"):
        return "prismatic", AXES[name[-1]]
    if name == "JointModelRevoluteUnaligned":
        return "revolute", tuple(float(x) for x in joint.axis)
    if name == "JointModelPrismaticUnaligned":
        return "prismatic", tuple(float(x) for x in joint.axis)
    raise AssertionError(f"joint type {name} is not converted")


def _inertia(inertia):
    matrix = np.asarray(inertia.inertia, dtype=float)
    return (float(inertia.mass), tuple(float(x) for x in inertia.lever),
            (matrix[0, 0], matrix[1, 1], matrix[2, 2], matrix[0, 1], matrix[0, 2],
             matrix[1, 2]))


def tree_from_pinocchio(model, name: str, frame_types=None) -> tuple:
    """The ``TreeRobot`` of a Pinocchio model whose joints are a free flyer at the root
    (floating base) or all one-dof, and the Pinocchio ids of its frames.

    ``frame_types``: the ``pin.FrameType`` values of the frames kept (default: bodies);
    frames on the world of a fixed tree are left out.
    """
    import pinocchio as pin
    types = frame_types or (pin.FrameType.BODY,)
    floating = model.njoints > 1 and model.joints[1].shortname() == "JointModelFreeFlyer"
    first = 2 if floating else 1
    links = []
    parents = []
    for index in range(first, model.njoints):
        joint, axis = _joint(model.joints[index])
        mass, com, inertia = _inertia(model.inertias[index])
        v_index = model.joints[index].idx_v
        links.append(Link.general(joint, _origin(model.jointPlacements[index]), axis, mass,
                                  com, inertia, name=model.names[index],
                                  motor_inertia=float(model.armature[v_index])))
        parents.append(int(model.parents[index]) - first)
    base_body = RigidBody(*_inertia(model.inertias[1])) if floating else RigidBody()
    frames, frame_ids = [], []
    for frame_id, frame in enumerate(model.frames):
        if frame.type not in types or (frame.parentJoint == 0):
            continue
        link = int(frame.parentJoint) - first + 1
        frames.append(Frame(frame.name, link, _origin(frame.placement)))
        frame_ids.append(frame_id)
    robot = TreeRobot(name, tuple(links), tuple(parents), base=FLOATING if floating else FIXED,
                      base_body=base_body, gravity=tuple(float(g) for g in model.gravity.linear),
                      frames=tuple(frames), base_name=model.names[1] if floating else "world",
                      link_names=tuple(f"{model.names[i]}_body" for i in range(first,
                                                                                model.njoints)))
    return robot, frame_ids


def example_robot(relative: str) -> Path | None:
    """A URDF of example-robot-data (``solo_description/robots/solo12.urdf``), or None."""
    import site
    for root in site.getsitepackages() + [site.getusersitepackages()]:
        path = Path(root) / "cmeel.prefix/share/example-robot-data/robots" / relative
        if path.is_file():
            return path
    return None
