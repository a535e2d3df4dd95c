"""Shared pieces of the tree tests (test_tree_numeric, test_tree_contacts): a Pinocchio
model as a :class:`symdyn.numeric.tree.TreeModel`, random states, example-robot-data's
URDFs."""
from __future__ import annotations

import os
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


def floating_states(robot, count: int, seed: int):
    """``count`` random (q, v) of a floating tree: q's joints uniform in [-pi, pi], the base
    position normal, its quaternion uniform on the sphere; v normal."""
    rng = np.random.default_rng(seed)
    for _ in range(count):
        q = rng.uniform(-np.pi, np.pi, robot.nq)
        q[:3] = rng.normal(size=3)
        q[3:7] = random_quaternion(rng)
        yield q, rng.normal(size=robot.nv)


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


# -- emitted modules shared by the test files ---------------------------------------------
#: The contact sets and task frames of the one shared Solo12 module of the tree tests
#: (test_tree_programs, test_tree_centroidal, test_tree_impulse_task_space,
#: test_quadruped_contacts): the four feet as point contacts, a 6-D contact on a foot beside
#: a point contact (the spatial drift's branch); a foot's task-space inertia, 6-D and of its
#: linear rows.
FEET = "FL_FOOT,FR_FOOT,HL_FOOT,HR_FOOT"
MIXED = "FL_FOOT:6d,HR_FOOT"
SOLO12_CONTACTS = (FEET, MIXED)
TASK_FRAMES = ("FL_FOOT", "HR_FOOT:3d")
_TESTS = Path(__file__).resolve().parent


@lru_cache(maxsize=None)
def solo12():
    """(TreeRobot, Pinocchio model, Pinocchio frame id of each of the robot's frames) of
    example-robot-data's Solo12 on a free flyer (:func:`pinocchio_trees.tree_from_pinocchio`);
    skips without Pinocchio or example-robot-data."""
    pin = pytest.importorskip("pinocchio")
    from pinocchio_trees import tree_from_pinocchio
    model = pin.buildModelFromUrdf(str(solo12_path()), pin.JointModelFreeFlyer())
    robot, frame_ids = tree_from_pinocchio(model, "solo12")
    return robot, model, tuple(frame_ids)


@lru_cache(maxsize=None)
def solo12_module(contacts: tuple = SOLO12_CONTACTS, task_frames: tuple = TASK_FRAMES) -> Path:
    """The folder of Solo12's emitted module (C and numba: every tree function, the
    ``contact_dynamics`` and ``impulse_dynamics`` of each set of ``contacts`` and the
    ``task_space_inertia`` of each of ``task_frames``), emitted once for the whole run
    (:func:`shared_module`).  The functions without contacts are the same text as in a
    module emitted without them, so one module serves every test file."""
    from symdyn.symbolic.tree import derive_tree
    robot = solo12()[0]
    return shared_module(robot.name,
                         lambda: derive_tree(robot, contacts=contacts, task_frames=task_frames),
                         (repr(robot), repr(contacts), repr(task_frames)))


def solo12_contact_module(tmp_path_factory=None):
    """(robot, Pinocchio model, emitted folder) of the shared Solo12 module
    (:func:`solo12_module`); skips without Pinocchio or example-robot-data."""
    robot, model, _ = solo12()
    return robot, model, solo12_module()


#: The contact set and task frame of the small shared floating module
#: (:func:`two_legs_contact_module`): a 6-D contact on a foot beside a point contact, as
#: :data:`MIXED` on Solo12, and a foot's linear task-space inertia.
TWO_LEGS_MIXED = "left_foot:6d,right_foot"
TWO_LEGS_TASK_FRAME = "right_foot:3d"


@lru_cache(maxsize=None)
def two_legs_contact_module():
    """(robot, Pinocchio model, emitted folder) of test_tree_programs' floating two-legged
    tree (ten velocities) emitted with the contact set :data:`TWO_LEGS_MIXED` and the task
    frame :data:`TWO_LEGS_TASK_FRAME`, once for the run (:func:`shared_module`).

    The numba checks of the contact, impulse and centroidal functions use it: the same
    programs and template as Solo12's module, whose C functions the same tests check, at a
    fraction of the compile (each numba function of Solo12's module takes a minute of CPU
    to compile)."""
    pytest.importorskip("pinocchio")
    from symdyn.symbolic.tree import derive_tree
    from test_tree_programs import case
    robot, model, _ = case("two_legs")
    contacts, task_frames = (TWO_LEGS_MIXED,), (TWO_LEGS_TASK_FRAME,)
    folder = shared_module(robot.name,
                           lambda: derive_tree(robot, contacts=contacts,
                                               task_frames=task_frames),
                           (repr(robot), repr(contacts), repr(task_frames)))
    return robot, model, folder


def code_digest() -> str:
    """sha256 of what an emitted module depends on: every file of the ``symdyn`` package
    (code and templates), the test helpers that build robots, and the versions of SymPy,
    NumPy and Pinocchio."""
    import importlib.metadata
    import hashlib
    import symdyn
    digest = hashlib.sha256()
    package = Path(symdyn.__file__).resolve().parent
    files = sorted(path for path in package.rglob("*")
                   if path.is_file() and "__pycache__" not in path.parts)
    for path in [*files, _TESTS / "pinocchio_trees.py", _TESTS / "tree_helpers.py"]:
        label = path.relative_to(package.parent if package in path.parents else _TESTS)
        digest.update(str(label).encode() + b"\0" + path.read_bytes() + b"\0")
    for distribution in ("sympy", "numpy", "pin"):
        try:
            digest.update(importlib.metadata.version(distribution).encode() + b"\0")
        except importlib.metadata.PackageNotFoundError:
            digest.update(b"-\0")
    return digest.hexdigest()


_CODE_DIGEST = []


def shared_module(name: str, equations, inputs: tuple) -> Path:
    """The folder ``<cache>/test-modules/<key>/<name>`` of a module emitted (C and numba)
    from ``equations()``, made once for every worker of a run and, with the persistent
    test cache, for later runs of the same code (:func:`shared_folder`)."""
    import symdyn
    return shared_folder(name, lambda folder: symdyn.emit(equations(), "all", folder),
                         inputs) / name


def shared_folder(name: str, build, inputs: tuple) -> Path:
    """The folder ``<cache>/test-modules/<key>`` that ``build(folder)`` fills (emitted
    modules), made once for every worker of a run and, with the persistent test cache, for
    later runs of the same code.

    The key is the sha256 of :func:`code_digest`, ``name`` and ``inputs`` (strings that fix
    the robots: their ``repr``, the emission's options).  The first process to need the
    folder builds it in a temporary folder beside its entry and renames it into place
    whole, under a lock, so that another worker waits for it instead of emitting it again
    and never sees half of it.  The compile cache (``$SYMDYN_CACHE_DIR``) is keyed by each
    unit's text, so the workers also compile each C module once; numba's on-disk cache is
    keyed by the module file's path, so one folder for every worker also lets a worker
    load the numba functions another one compiled.
    """
    import fcntl
    import hashlib
    import shutil
    import tempfile

    from symdyn.runtime.compiler import cache_root
    if not _CODE_DIGEST:
        _CODE_DIGEST.append(code_digest())
    key = hashlib.sha256("\0".join((_CODE_DIGEST[0], name, *inputs)).encode()).hexdigest()
    root = cache_root() / "test-modules"
    entry = root / key[:32]
    if entry.is_dir():
        return entry
    root.mkdir(parents=True, exist_ok=True)
    with open(root / f".{key[:32]}.lock", "a") as lock:
        fcntl.flock(lock, fcntl.LOCK_EX)            # released when the file is closed
        if not entry.is_dir():
            temporary = Path(tempfile.mkdtemp(dir=root, prefix=f".{key[:32]}-build-"))
            try:
                build(temporary)
                os.rename(temporary, entry)
            finally:
                shutil.rmtree(temporary, ignore_errors=True)
    return entry
