"""Whole URDF trees read by symdyn against Pinocchio: example-robot-data's legged robots,
humanoids, a hand, a mobile manipulator and two aerial manipulators.

For each robot symdyn reads the file (``symdyn.load_robot(path, floating=...)``, a
:class:`~symdyn.model.tree.TreeRobot`), turns it into the numeric tree
(``symdyn.numeric.tree.tree_model_of``) and compares, at random states (random unit
quaternions, joints in [-pi, pi]), with ``pinocchio.buildModelFromUrdf(path,
pinocchio.JointModelFreeFlyer())`` (the fixed-base model for fixed trees, a composite
PX-PY-RZ root for a planar base): the joint order (names), nq and nv, rnea, crba, aba,
nonLinearEffects, gravity, the placement of every frame (by name: Pinocchio's BODY frames),
the LOCAL and LOCAL_WORLD_ALIGNED Jacobians and classical accelerations (drift) of every
frame, the centre of mass and its Jacobian, each to ``TOLERANCE`` relative to the largest
entry of Pinocchio's value.  Pinocchio reads a continuous joint with q = (cos, sin): the
states are converted.  No SymPy derivation: this checks the reading.

Run as a script for the report (bodies, frames, nq, nv and the worst relative error per
robot): ``python tests/tree_urdf_cases.py [--states 100] [--as-written]``.
"""
from __future__ import annotations

import argparse
import math
import sys
from dataclasses import dataclass
from pathlib import Path

from xml.etree import ElementTree

import numpy as np

TOLERANCE = 1e-12
#: (ours, Pinocchio's name) of the two reference frames of Jacobians and drifts
REFERENCES = (("local", "LOCAL"), ("local_world_aligned", "LOCAL_WORLD_ALIGNED"))


@dataclass(frozen=True)
class TreeCase:
    name: str
    path: str                  # below example-robot-data's robots/
    base: str                  # "floating", "fixed" or "planar"


CASES = (
    TreeCase("solo12", "solo_description/robots/solo12.urdf", "floating"),
    TreeCase("go2", "go2_description/urdf/go2.urdf", "floating"),
    TreeCase("anymal", "anymal_b_simple_description/robots/anymal.urdf", "floating"),
    TreeCase("talos_reduced", "talos_data/robots/talos_reduced.urdf", "floating"),
    TreeCase("g1", "g1_description/urdf/g1_29dof_rev_1_0.urdf", "floating"),
    TreeCase("allegro", "allegro_hand_description/urdf/allegro_left_hand.urdf", "fixed"),
    TreeCase("tiago", "tiago_description/robots/tiago.urdf", "fixed"),
    TreeCase("tiago_planar", "tiago_description/robots/tiago.urdf", "planar"),
    TreeCase("hextilt_flying_arm_5", "hextilt_description/urdf/hextilt_flying_arm_5.urdf",
             "floating"),
    TreeCase("borinot_flying_arm_2", "borinot_description/urdf/borinot_flying_arm_2.urdf",
             "floating"),
)


def relative_error(actual, expected) -> float:
    """max |actual - expected| / max |expected| (the absolute error where expected is 0)."""
    actual, expected = np.asarray(actual, dtype=float), np.asarray(expected, dtype=float)
    assert actual.shape == expected.shape, (actual.shape, expected.shape)
    scale = float(np.max(np.abs(expected), initial=0.0))
    error = float(np.max(np.abs(actual - expected), initial=0.0))
    return error / scale if scale > 0 else error


def snapped(text: str) -> str:
    """The URDF with symdyn's exactness rule (symdyn.model.exact, docs/DESIGN.md) applied
    as written numbers: each ``rpy`` angle within 1e-9 of k pi/2 written as the double
    nearest k pi/2, each axis component within 1e-9 of 0 or +-1 written as that integer
    (TIAGo's ``1.57079632679``, 5e-12 from pi/2; the Allegro hand's ``1.5707963259``,
    9e-10 from it).  Pinocchio reads the numbers as written, so its model of this copy is
    the model symdyn reads from the original."""
    root = ElementTree.fromstring(text)
    for element in root.iter("origin"):
        if element.get("rpy"):
            angles = []
            for angle in (float(part) for part in element.get("rpy").split()):
                quarter = round(angle / (math.pi / 2))
                exact = abs(angle - quarter * math.pi / 2) <= 1e-9
                angles.append(repr(quarter * math.pi / 2) if exact else repr(angle))
            element.set("rpy", " ".join(angles))
    for element in root.iter("axis"):
        if element.get("xyz"):
            parts = []
            for value in (float(part) for part in element.get("xyz").split()):
                near = [special for special in (0, 1, -1) if abs(value - special) <= 1e-9]
                parts.append(str(near[0]) if near else repr(value))
            element.set("xyz", " ".join(parts))
    return ElementTree.tostring(root, encoding="unicode")


def pinocchio_model(pin, path: Path, base: str, exact: bool = True):
    """Pinocchio's model of the file (of its :func:`snapped` copy where ``exact``)."""
    text = Path(path).read_text(encoding="utf-8")
    text = snapped(text) if exact else text
    if base == "floating":
        return pin.buildModelFromXML(text, pin.JointModelFreeFlyer())
    if base == "planar":
        composite = pin.JointModelComposite(pin.JointModelPX())
        composite.addJoint(pin.JointModelPY())
        composite.addJoint(pin.JointModelRZ())
        return pin.buildModelFromXML(text, composite)
    return pin.buildModelFromXML(text)


def pinocchio_configuration(pin_model, model, q) -> np.ndarray:
    """symdyn's q (one angle per revolute joint) as Pinocchio's: (cos, sin) for its
    unbounded (continuous) joints."""
    parts, start = [], 0
    for joint in list(pin_model.joints)[1:]:
        if joint.shortname().startswith("JointModelRUB"):
            parts.append([np.cos(q[start]), np.sin(q[start])])
            start += 1
        else:
            parts.append(q[start:start + joint.nq])
            start += joint.nq
    assert start == model.nq
    return np.concatenate(parts)


def random_state(rng, model):
    from symdyn.numeric.tree import FREE_FLYER
    q = rng.uniform(-np.pi, np.pi, size=model.nq)
    if model.bodies[0].joint == FREE_FLYER:
        quaternion = rng.normal(size=4)
        q[:3] = rng.normal(size=3)
        q[3:7] = quaternion / np.linalg.norm(quaternion)
    return q, rng.normal(size=model.nv), rng.normal(size=model.nv), rng.normal(size=model.nv)


def read(case: TreeCase, folder: Path):
    """symdyn's robot and numeric model of a case."""
    import symdyn
    from symdyn.numeric.tree import tree_model_of
    robot = symdyn.load_robot(folder / case.path, floating=case.base == "floating",
                              planar=case.base == "planar")
    return robot, tree_model_of(robot)


def compare(case: TreeCase, folder: Path, states: int, frame_states: int | None = None,
            seed: int = 22, exact: bool = True) -> dict:
    """The worst relative error of each quantity over ``states`` random states, and the
    sizes; asserts the structure (joint order, nq, nv, frame names) on the way.
    ``frame_states``: every frame's Jacobians and drifts at the first that many states
    (default all), the frames on leaf bodies at every state.  ``exact``: against
    Pinocchio's model of the :func:`snapped` copy of the file (else of the file as
    written)."""
    import pinocchio as pin
    from symdyn.numeric import tree
    robot, model = read(case, folder)
    frame_states = states if frame_states is None else frame_states
    pin_model = pinocchio_model(pin, folder / case.path, case.base, exact)
    data = pin_model.createData()
    names = list(pin_model.names)[1:]
    ours = [body.name for body in model.bodies]
    if case.base == "planar":
        assert ours[:3] == ["base_x", "base_y", "base_yaw"], ours[:3]
        ours = ["root_joint", *ours[3:]]
    assert ours == names, (ours, names)
    assert model.nv == pin_model.nv
    frame_ids = [pin_model.getFrameId(frame.name, pin.BODY) for frame in model.frames]
    assert all(i < len(pin_model.frames) for i in frame_ids), "a frame Pinocchio lacks"
    links = {f.name for f in pin_model.frames if f.type == pin.BODY}
    assert set(robot.frame_names) == links, set(robot.frame_names) ^ links
    worst: dict = {}

    def check(what, actual, expected):
        worst[what] = max(worst.get(what, 0.0), relative_error(actual, expected))

    leaves = set(model.topology.leaves)
    on_leaves = [index for index, frame in enumerate(model.frames) if frame.body in leaves]
    rng = np.random.default_rng(seed)
    for state in range(states):
        q, v, a, tau = random_state(rng, model)
        pin_q = pinocchio_configuration(pin_model, model, q)
        check("rnea", tree.rnea(model, q, v, a), pin.rnea(pin_model, data, pin_q, v, a))
        expected = pin.crba(pin_model, data, pin_q).copy()
        check("crba", tree.crba(model, q), np.triu(expected) + np.triu(expected, 1).T)
        check("h", tree.nonlinear_effects(model, q, v),
              pin.nonLinearEffects(pin_model, data, pin_q, v))
        check("g", tree.gravity(model, q), pin.computeGeneralizedGravity(pin_model, data, pin_q))
        check("aba", tree.aba(model, q, v, tau), pin.aba(pin_model, data, pin_q, v, tau))
        check("com", tree.center_of_mass(model, q), pin.centerOfMass(pin_model, data, pin_q))
        check("com jacobian", tree.center_of_mass_jacobian(model, q),
              pin.jacobianCenterOfMass(pin_model, data, pin_q))
        # the numeric reference walks the tree once per frame: every frame at the first
        # frame_states states, the frames on leaf bodies (feet, hands) at all
        frames = range(len(frame_ids)) if state < frame_states else on_leaves
        frame_ids_now = [frame_ids[index] for index in frames]
        pin.computeJointJacobians(pin_model, data, pin_q)
        pin.framesForwardKinematics(pin_model, data, pin_q)
        placements = tree.frame_placements(model, q)
        # every frame's value stacked: relative to the largest entry over all frames (one
        # frame's drift may be near 0 where another's is not)
        check("placement", [np.hstack([rotation, translation[:, None]])
                            for rotation, translation in (placements[index] for index in frames)],
              [data.oMf[frame_id].homogeneous[:3] for frame_id in frame_ids_now])
        for reference, theirs in REFERENCES:
            check(f"jacobian {reference}",
                  [tree.frame_jacobian(model, q, index, reference)
                   for index in frames],
                  [pin.getFrameJacobian(pin_model, data, frame_id, getattr(pin, theirs))
                   for frame_id in frame_ids_now])
        pin.forwardKinematics(pin_model, data, pin_q, v, np.zeros(pin_model.nv))
        pin.updateFramePlacements(pin_model, data)
        for reference, theirs in REFERENCES:
            check(f"drift {reference}",
                  [tree.frame_drift(model, q, v, index, reference)
                   for index in frames],
                  [pin.getFrameClassicalAcceleration(pin_model, data, frame_id,
                                                     getattr(pin, theirs)).vector
                   for frame_id in frame_ids_now])
    return {"bodies": len(model.bodies), "frames": len(model.frames), "nq": model.nq,
            "nv": model.nv, "worst": worst}


def main(argv=None) -> int:
    sys.path.insert(0, str(Path(__file__).parent))
    from urdf_chains import robots_folder
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--states", type=int, default=100)
    parser.add_argument("--as-written", action="store_true",
                        help="against Pinocchio's model of the files as written (not of "
                             "their snapped copies): differences up to the 1e-9 rule")
    options = parser.parse_args(argv)
    folder = robots_folder()
    if folder is None:
        print("example-robot-data is not installed")
        return 1
    failed = 0
    for case in CASES:
        result = compare(case, folder, options.states, exact=not options.as_written)
        name, error = max(result["worst"].items(), key=lambda item: item[1])
        status = "ok" if error <= TOLERANCE else "FAIL"
        failed += status != "ok"
        print(f"{case.name:22s} {case.base:8s} bodies {result['bodies']:3d} frames "
              f"{result['frames']:3d} nq {result['nq']:3d} nv {result['nv']:3d}  worst "
              f"{error:.2e} ({name})  {status}")
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
