"""Shared pieces of the tree tests (test_tree_numeric, test_tree_contacts): a Pinocchio
model as a :class:`symdyn.numeric.tree.TreeModel`, random states, example-robot-data's
URDFs."""
from __future__ import annotations

from functools import lru_cache
from pathlib import Path

import numpy as np
import pytest

from symdyn.numeric.tree import FREE_FLYER, PRISMATIC, REVOLUTE, TreeBody, TreeFrame, TreeModel

WORST = {}          # the largest relative error of each quantity (printed when run as a script)


def assert_close(actual, expected, what, tolerance=1e-12):
    """max |actual - expected| <= tolerance * max |expected| (absolute where all zero)."""
    actual, expected = np.asarray(actual, dtype=float), np.asarray(expected, dtype=float)
    assert actual.shape == expected.shape, (what, actual.shape, expected.shape)
    scale = max(float(np.max(np.abs(expected), initial=0.0)), 1e-300)
    error = float(np.max(np.abs(actual - expected), initial=0.0))
    WORST[what] = max(WORST.get(what, 0.0), error / scale if scale > 1e-12 else 0.0)
    assert error <= tolerance * scale or error <= 1e-15, \
        f"{what}: max error {error:.3e}, relative {error / scale:.3e}"


AXES = {"X": (1.0, 0.0, 0.0), "Y": (0.0, 1.0, 0.0), "Z": (0.0, 0.0, 1.0)}


def random_quaternion(rng):
    quaternion = rng.normal(size=4)
    return quaternion / np.linalg.norm(quaternion)


def from_pinocchio(model):
    """A Pinocchio model (free flyer, revolute and prismatic joints) as a TreeModel, with
    every frame on a moving joint; returns the model and the Pinocchio frame ids."""
    bodies = []
    for index in range(1, model.njoints):
        joint = model.joints[index]
        name = joint.shortname()
        if name == "JointModelFreeFlyer":
            kind, axis = FREE_FLYER, (0.0, 0.0, 1.0)
        elif name in ("JointModelRX", "JointModelRY", "JointModelRZ"):
            kind, axis = REVOLUTE, AXES[name[-1]]
        elif name in ("JointModelPX", "JointModelPY", "JointModelPZ"):
            kind, axis = PRISMATIC, AXES[name[-1]]
        elif name == "JointModelRevoluteUnaligned":
            kind, axis = REVOLUTE, joint.axis
        elif name == "JointModelPrismaticUnaligned":
            kind, axis = PRISMATIC, joint.axis
        else:
            raise AssertionError(f"joint type {name} not converted")
        placement, inertia = model.jointPlacements[index], model.inertias[index]
        bodies.append(TreeBody(model.names[index], model.parents[index] - 1, kind,
                               placement.rotation, placement.translation, axis,
                               inertia.mass, inertia.lever, inertia.inertia))
    frames, frame_ids = [], []
    for frame_id, frame in enumerate(model.frames):
        if frame.parentJoint == 0:
            continue
        frames.append(TreeFrame(frame.name, frame.parentJoint - 1,
                                frame.placement.rotation, frame.placement.translation))
        frame_ids.append(frame_id)
    return TreeModel(tuple(bodies), tuple(frames), gravity=model.gravity.linear), frame_ids


def random_state(rng, model):
    q = np.empty(model.nq)
    for body, start in zip(model.bodies, model.q_index):
        if body.joint == FREE_FLYER:
            q[start:start + 3] = rng.normal(size=3)
            q[start + 3:start + 7] = random_quaternion(rng)
        else:
            q[start] = rng.uniform(-np.pi, np.pi)
    return q, rng.normal(size=model.nv), rng.normal(size=model.nv), rng.normal(size=model.nv)


def robot_urdf(relative: str) -> Path:
    """An example-robot-data URDF by its path under ``robots/`` (skips without it)."""
    from pinocchio_trees import example_robot
    path = example_robot(relative)
    if path is None:
        pytest.skip(f"example-robot-data ({relative}) is not installed")
    return path


def solo12_path():
    return robot_urdf("solo_description/robots/solo12.urdf")


@lru_cache(maxsize=None)
def floating_robot(relative: str):
    """(pin model, TreeModel, frame ids) of an example-robot-data URDF on a free flyer."""
    pin = pytest.importorskip("pinocchio")
    pin_model = pin.buildModelFromUrdf(str(robot_urdf(relative)), pin.JointModelFreeFlyer())
    model, frame_ids = from_pinocchio(pin_model)
    return pin_model, model, tuple(frame_ids)


#: the contact sets and task frames of the one emitted Solo12 module of the tree tests
#: (test_tree_centroidal, test_tree_impulse_task_space, test_quadruped_contacts): the four
#: feet as points, a 6-D foot beside a point (the spatial drift's branch); a foot's
#: task-space inertia, 6-D and of its linear rows
FEET = "FL_FOOT,FR_FOOT,HL_FOOT,HR_FOOT"
MIXED = "FL_FOOT:6d,HR_FOOT"
TASK_FRAMES = ("FL_FOOT", "HR_FOOT:3d")
_EMITTED = {}


def solo12_contact_module(tmp_path_factory):
    """(robot, Pinocchio model, emitted folder): Solo12 on a free flyer (the ``TreeRobot``
    of Pinocchio's model, ``solo12``) with the contact sets :data:`FEET`, :data:`MIXED` and
    the task frames :data:`TASK_FRAMES`, emitted (C and numba) once per session for every
    test that simulates or checks it (skips without example-robot-data)."""
    if "solo12" not in _EMITTED:
        _EMITTED["solo12"] = _emit_solo12(tmp_path_factory)
    return _EMITTED["solo12"]


def _emit_solo12(tmp_path_factory):
    import symdyn
    from pinocchio_trees import example_robot, tree_from_pinocchio
    from symdyn.symbolic.tree import derive_tree
    pin = pytest.importorskip("pinocchio")
    path = example_robot("solo_description/robots/solo12.urdf")
    if path is None:
        pytest.skip("example-robot-data (Solo12) is not installed")
    model = pin.buildModelFromUrdf(str(path), pin.JointModelFreeFlyer())
    robot, _ = tree_from_pinocchio(model, "solo12")
    folder = tmp_path_factory.mktemp("solo12")
    symdyn.emit(derive_tree(robot, contacts=(FEET, MIXED), task_frames=TASK_FRAMES), "all",
                folder)
    return robot, model, folder / robot.name
