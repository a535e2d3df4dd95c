"""Kinematic trees (model kind ``tree``): the straight-line programs evaluated numerically
and the emitted C and numba functions, against the numeric reference
(``symdyn.numeric.tree``) and Pinocchio at random states with random unit quaternions, on
a branching fixed tree (tilted axes, a prismatic joint, armature and viscous friction), a
floating two-leg tree and example-robot-data's Solo12 (free flyer); plus the properties of
M (symmetric positive definite, exact zeros between branches)."""
from functools import lru_cache

import numpy as np
import pytest
import sympy
from helpers import loaded
from test_tree_numeric import WORST, assert_close, to_pinocchio
from tree_helpers import solo12, solo12_module, two_legs_contact_module

import symdyn
from symdyn.codegen.tree_functions import mass_matrix_nonzeros, tree_functions
from symdyn.errors import SymdynError
from symdyn.model.joints import Frame, Origin
from symdyn.model.robot import Link
from symdyn.model.tree import RigidBody, TreeRobot
from symdyn.numeric import tree
from symdyn.numeric.evaluation import ProgramEvaluator
from symdyn.numeric.tree import LOCAL, LOCAL_WORLD_ALIGNED
from symdyn.numeric.tree import tree_model_of
from symdyn.programs.program import live_assignments
from symdyn.symbolic.tree import derive_tree

pin = pytest.importorskip("pinocchio")

R = sympy.Rational
STATES = 100


def _link(joint, xyz, rpy, axis, mass, com, inertia, name, **options):
    return Link.general(joint, Origin(xyz, rpy), axis, mass, com, inertia, name=name,
                        **options)


def branching_fixed_tree() -> TreeRobot:
    """Two branches on the world and one on link 1: tilted unit axes, a prismatic joint,
    rotated joint origins, armature on two joints, viscous friction on one and Coulomb
    friction on another."""
    links = (
        _link("revolute", (R(1, 10), 0, R(1, 5)), (0, 0, R(1, 2)), (R(3, 5), 0, R(4, 5)), 2,
              (R(1, 10), R(1, 20), 0), (R(1, 10), R(1, 5), R(3, 20), R(1, 100), 0, R(-1, 100)),
              "hip", motor_inertia=R(1, 20)),
        _link("revolute", (0, R(3, 10), 0), (0, 0, 0), (0, 1, 0), 1, (0, R(1, 10), R(1, 30)),
              (R(1, 20), R(1, 20), R(1, 30), 0, R(1, 200), 0), "knee", viscous=R(3, 10)),
        _link("prismatic", (R(1, 5), 0, 0), (sympy.pi / 2, 0, 0), (R(2, 3), R(-1, 3), R(2, 3)),
              R(3, 2), (R(1, 50), 0, R(1, 10)), (R(1, 30), R(1, 25), R(1, 20), 0, 0, R(1, 300)),
              "slider", motor_inertia=R(1, 10), gear_ratio=2),
        _link("revolute", (0, -R(3, 10), 0), (0, R(1, 3), 0), (1, 0, 0), R(1, 2), (0, 0, R(1, 10)),
              (R(1, 60), R(1, 50), R(1, 40), 0, 0, 0), "wrist", coulomb=R(1, 5)),
        _link("revolute", (R(-1, 5), 0, R(1, 10)), (0, 0, 0), (0, 0, -1), 1, (R(1, 10), 0, 0),
              (R(1, 50), R(1, 40), R(1, 30), 0, 0, 0), "tail"),
    )
    frames = (Frame("knee_tip", 2, Origin((R(1, 10), 0, 0), (0, 0, sympy.pi / 2))),
              Frame("hand", 4, Origin((0, 0, R(1, 5)))), Frame("tail_tip", 5, Origin((R(1, 5), 0, 0))),
              Frame("hip_frame", 1))
    return TreeRobot("branching", links, (-1, 0, 0, 2, -1), frames=frames,
                     gravity=(R(1, 2), 0, R(-981, 100)))


def floating_two_legs() -> TreeRobot:
    """A floating base with two two-joint legs (one tilted hip axis), feet as frames."""
    def leg(side, sign):
        return (_link("revolute", (0, sign * R(1, 10), R(-1, 20)), (0, 0, 0),
                      (R(3, 5), 0, R(-4, 5)) if sign > 0 else (1, 0, 0), 1,
                      (0, 0, R(-1, 10)), (R(1, 50), R(1, 50), R(1, 100), 0, 0, 0), f"{side}_hip"),
                _link("revolute", (0, 0, R(-3, 10)), (0, 0, 0), (0, 1, 0), R(1, 2),
                      (0, 0, R(-3, 20)), (R(1, 80), R(1, 80), R(1, 200), 0, R(1, 500), 0),
                      f"{side}_knee"))
    links = leg("left", 1) + leg("right", -1)
    frames = (Frame("left_foot", 2, Origin((0, 0, R(-3, 10)))),
              Frame("right_foot", 4, Origin((0, 0, R(-3, 10)), (R(1, 5), 0, 0))),
              Frame("pelvis", 0, Origin((R(1, 20), 0, 0))))
    return TreeRobot("two_legs", links, (-1, 0, -1, 2), base="floating",
                     base_body=RigidBody(5, (R(1, 50), 0, R(1, 20)),
                                         (R(1, 10), R(1, 8), R(1, 6), R(1, 100), 0, 0)),
                     frames=frames)


@lru_cache(maxsize=None)
def case(name: str):
    """(robot, Pinocchio model, Pinocchio frame id of each of the robot's frames)."""
    if name == "solo12":
        return solo12()
    robot = branching_fixed_tree() if name == "branching" else floating_two_legs()
    pin_model, frame_ids = to_pinocchio(tree_model_of(robot, motor_inertia="leave out"))
    pin_model.armature = np.array([float(x) for x in _armature(robot)])
    return robot, pin_model, frame_ids


def _armature(robot):
    return [0] * (6 if robot.floating else 0) + [link.reflected_motor_inertia
                                                 for link in robot.links]


def _friction(robot, v):
    """Fv v + Fc sign(v) of each joint (zero for a floating base's six)."""
    base = [0.0] * (6 if robot.floating else 0)
    viscous = np.array(base + [float(link.viscous) for link in robot.links])
    coulomb = np.array(base + [float(link.coulomb) for link in robot.links])
    return viscous * v + coulomb * np.sign(v)


CASES = ("branching", "two_legs", "solo12")


@pytest.fixture(scope="session")
def tree_folder(tmp_path_factory):
    """The emitted modules (C and numba) of the cases, emitted once per session; Solo12's
    and the two-leg tree's are the ones shared by the tree test files
    (tree_helpers.solo12_module, tree_helpers.two_legs_contact_module: the same
    functions, and contact functions besides)."""
    folder = tmp_path_factory.mktemp("tree-modules")
    emitted = set()

    def module(name):
        if name == "solo12":
            return solo12_module()
        if name == "two_legs":
            return two_legs_contact_module()[2]
        if name not in emitted:
            symdyn.emit(equations(name), "all", folder)
            emitted.add(name)
        return folder / case(name)[0].name
    return module


@lru_cache(maxsize=None)
def equations(name):
    return symdyn.derive(case(name)[0])


def random_state(rng, robot):
    q = rng.uniform(-np.pi, np.pi, robot.nq)
    if robot.floating:
        q[:3] = rng.normal(size=3)
        quaternion = rng.normal(size=4)
        q[3:7] = quaternion / np.linalg.norm(quaternion)
    return q, rng.normal(size=robot.nv), rng.normal(size=robot.nv), rng.normal(size=robot.nv)


def reference(robot, pin_model, frame_ids, q, v, a, tau):
    """Every function's value from the numeric reference (armature and friction added as
    the robot has them), and Pinocchio's where it has the quantity."""
    model = tree_model_of(robot, motor_inertia="leave out")
    armature = np.array([float(x) for x in _armature(robot)])
    friction = _friction(robot, v)
    mass_matrix = tree.crba(model, q) + np.diag(armature)
    bias = tree.nonlinear_effects(model, q, v) + friction
    jacobian_frames = [robot.frame_names[i] for i in _jacobian_indices(robot)]
    ours = {
        "M": mass_matrix, "h": bias, "g": tree.gravity(model, q),
        "tau": tree.rnea(model, q, v, a) + armature * a + friction,
        "fd": np.linalg.solve(mass_matrix, tau - bias),
        "com": tree.center_of_mass(model, q), "com_jacobian": tree.center_of_mass_jacobian(model, q),
        "fk": {}, "jacobian_local": {}, "jacobian_world": {}, "drift_local": {},
        "drift_world": {}}
    numeric_frames = {frame.name: index for index, frame in enumerate(model.frames)}
    for name, (rotation, translation) in zip([f.name for f in model.frames],
                                             tree.frame_placements(model, q)):
        pose = np.eye(4)
        pose[:3, :3], pose[:3, 3] = rotation, translation
        ours["fk"][name] = pose
    for name in jacobian_frames:
        index = numeric_frames[name]
        ours["jacobian_local"][name] = tree.frame_jacobian(model, q, index, LOCAL)
        ours["jacobian_world"][name] = tree.frame_jacobian(model, q, index, LOCAL_WORLD_ALIGNED)
        ours["drift_local"][name] = tree.frame_drift(model, q, v, index, LOCAL)
        ours["drift_world"][name] = tree.frame_drift(model, q, v, index, LOCAL_WORLD_ALIGNED)
    data = pin_model.createData()
    pinocchio = {
        "tau": pin.rnea(pin_model, data, q, v, a) + friction,
        "M": _symmetric(pin.crba(pin_model, data, q)),
        "h": pin.nonLinearEffects(pin_model, data, q, v) + friction,
        "g": pin.computeGeneralizedGravity(pin_model, data, q),
        "fd": pin.aba(pin_model, data, q, v, tau - friction),
        "com": pin.centerOfMass(pin_model, data, q).copy(),
        "com_jacobian": pin.jacobianCenterOfMass(pin_model, data, q).copy(),
        "fk": {}, "jacobian_local": {}, "jacobian_world": {}}
    ids = dict(zip(robot.frame_names, frame_ids))
    pin.framesForwardKinematics(pin_model, data, q)
    for name, frame_id in ids.items():
        pinocchio["fk"][name] = data.oMf[frame_id].homogeneous.copy()
    for name in jacobian_frames:
        pinocchio["jacobian_local"][name] = pin.computeFrameJacobian(
            pin_model, data, q, ids[name], pin.LOCAL)
        pinocchio["jacobian_world"][name] = pin.computeFrameJacobian(
            pin_model, data, q, ids[name], pin.LOCAL_WORLD_ALIGNED)
    pin.forwardKinematics(pin_model, data, q, v, np.zeros(pin_model.nv))
    pin.updateFramePlacements(pin_model, data)
    pinocchio["drift_local"] = {name: pin.getFrameClassicalAcceleration(
        pin_model, data, ids[name], pin.LOCAL).vector.copy() for name in jacobian_frames}
    pinocchio["drift_world"] = {name: pin.getFrameClassicalAcceleration(
        pin_model, data, ids[name], pin.LOCAL_WORLD_ALIGNED).vector.copy()
        for name in jacobian_frames}
    return ours, pinocchio


def _symmetric(upper):
    upper = np.array(upper)
    return np.triu(upper) + np.triu(upper, 1).T


def _jacobian_indices(robot):
    from symdyn.codegen.tree_functions import jacobian_frames
    names = jacobian_frames(symdyn.derive(robot))
    return [robot.frame_names.index(name) for name in names]


def compare(values, expected, what):
    for function, value in values.items():
        if function not in expected:
            continue
        if isinstance(value, dict):
            assert set(value) == set(expected[function]), (function, sorted(value))
            for frame, array in value.items():
                assert_close(array, expected[function][frame], f"{what} {function} {frame}")
        else:
            assert_close(value, expected[function], f"{what} {function}")


def emitted_values(dynamics, q, v, a, tau):
    return {"M": dynamics.M(q), "h": dynamics.h(q, v), "g": dynamics.g(q),
            "tau": dynamics.tau(q, v, a), "fd": dynamics.fd(q, v, tau),
            "com": dynamics.com(q), "com_jacobian": dynamics.com_jacobian(q),
            "fk": dynamics.fk(q), "jacobian_local": dynamics.jacobian_local(q),
            "jacobian_world": dynamics.jacobian_world(q), "drift_local": dynamics.drift_local(q, v),
            "drift_world": dynamics.drift_world(q, v)}


def test_the_cases_match_pinocchio_in_size_and_order():
    robot, pin_model, frame_ids = case("solo12")
    assert (robot.nq, robot.nv, robot.dof) == (19, 18, 12) and robot.floating
    assert robot.joint_names == tuple(pin_model.names[2:])
    assert len(frame_ids) == len(robot.frames) == 17
    assert case("branching")[0].nv == case("branching")[1].nv == 5
    assert case("two_legs")[0].nq == case("two_legs")[1].nq == 11


@pytest.mark.parametrize("name", CASES)
def test_programs_evaluated_numerically(name):
    """Each function's program (before any optimisation), run by the numeric evaluator."""
    robot, pin_model, frame_ids = case(name)
    eom = equations(name)
    specs = {spec.name: spec for spec in tree_functions(eom)}
    assert all(spec.epilogue is None for spec in specs.values())     # fd is a program too
    inputs = {"q": eom.q, "v": eom.v, "a": eom.a, "tau": eom.tau}
    evaluators = {spec.name: ProgramEvaluator(
        live_assignments(list(spec.assignments), spec.expressions), spec.expressions,
        [s for i in spec.inputs for s in inputs[i]]) for spec in specs.values()}
    rng = np.random.default_rng(7)
    for _ in range(5):
        q, v, a, tau = random_state(rng, robot)
        given = {"q": q, "v": v, "a": a, "tau": tau}
        values = {}
        for function, evaluator in evaluators.items():
            spec = specs[function]
            flat = np.array(evaluator([x for i in spec.inputs for x in given[i]]), dtype=float)
            if spec.outputs:
                values[function] = {}
                offset = 0
                for part, shape in spec.outputs:
                    size = int(np.prod(shape))
                    values[function][part] = flat[offset:offset + size].reshape(shape)
                    offset += size
            else:
                values[function] = flat.reshape(spec.shape)
        ours, pinocchio = reference(robot, pin_model, frame_ids, q, v, a, tau)
        compare(values, ours, "program")
        compare(values, pinocchio, "program vs Pinocchio")


#: numba compiles these modules in about 20 s of CPU each, so only the floating two-leg
#: tree is checked through numba here (the same blocks print both backends);
#: ``python tests/test_tree_programs.py`` runs every case on both.
EMITTED = [(name, "c") for name in CASES] + [("two_legs", "numba")]


@pytest.mark.parametrize("name, backend", EMITTED)
def test_emitted_functions_against_the_reference_and_pinocchio(name, backend, tree_folder):
    robot, pin_model, frame_ids = case(name)
    dynamics = loaded(tree_folder(name), backend)
    assert (dynamics.nq, dynamics.nv) == (robot.nq, robot.nv)
    rng = np.random.default_rng(22)
    states = [random_state(rng, robot) for _ in range(STATES)]
    nonzero = np.zeros((robot.nv, robot.nv), dtype=bool)
    for i, j in mass_matrix_nonzeros(robot):
        nonzero[i, j] = nonzero[j, i] = True
    for q, v, a, tau in states:
        values = emitted_values(dynamics, q, v, a, tau)
        ours, pinocchio = reference(robot, pin_model, frame_ids, q, v, a, tau)
        compare(values, ours, f"{backend} vs reference")
        compare(values, pinocchio, f"{backend} vs Pinocchio")
        mass_matrix = values["M"]
        assert np.array_equal(mass_matrix, mass_matrix.T)
        assert np.min(np.linalg.eigvalsh(mass_matrix)) > 0
        assert np.all(mass_matrix[~nonzero] == 0.0)
    # a batch (blocked kernels: their sin and cos within a few ulp) gives what single
    # states give
    q, v, a, tau = (np.array(x) for x in zip(*states[:9]))
    assert_close(dynamics.tau(q, v, a), np.array([dynamics.tau(*s[:3]) for s in states[:9]]),
                 "batch tau")
    assert_close(dynamics.fd(q, v, tau), np.array([dynamics.fd(*s[:2], s[3])
                                                   for s in states[:9]]), "batch fd")
    for frame, array in dynamics.jacobian_world(q).items():
        assert array.shape == (9, 6, robot.nv)
        assert_close(array[3], dynamics.jacobian_world(q[3])[frame], "batch Jacobian")
    # compact kernels: M's two triangles and constant zeros written by the entry point, a
    # LOCAL Jacobian in the last (partial) block, and angles beyond the polynomials' range
    # (<math.h> in both forms)
    assert_close(dynamics.M(q), np.array([dynamics.M(s[0]) for s in states[:9]]), "batch M")
    for frame, array in dynamics.jacobian_local(q).items():
        assert_close(array[8], dynamics.jacobian_local(q[8])[frame], "batch LOCAL Jacobian")
    far = q.copy()
    for k, link in enumerate(robot.links):
        if link.is_revolute:           # 1e7 rad: the polynomials' reduction is inexact there
            far[:, robot.nq - robot.dof + k] += 1e7
    assert_close(dynamics.M(far), np.array([dynamics.M(x) for x in far]), "far M",
                 tolerance=1e-13)


@pytest.mark.parametrize("name", CASES)
def test_mass_matrix_zeros_are_structural_and_listed(name, tree_folder):
    import json
    robot = case(name)[0]
    eom = equations(name)
    mass = next(spec for spec in tree_functions(eom) if spec.name == "M")
    listed = {tuple(pair) for pair in mass_matrix_nonzeros(robot)}
    for index, entry in enumerate(mass.expressions):
        i, j = divmod(index, robot.nv)
        if (max(i, j), min(i, j)) not in listed:
            assert entry == 0, (i, j)
        elif name == "branching":           # generic numbers: every listed entry moves
            assert entry != 0, (i, j)            # (symmetric legs zero some more)
    manifest = json.loads((tree_folder(name) / "manifest.json").read_text())
    assert manifest["kind"] == "tree" and manifest["base"] == robot.base
    assert (manifest["nq"], manifest["nv"], manifest["dof"]) == (robot.nq, robot.nv, robot.nv)
    assert {tuple(p) for p in manifest["mass_matrix_nonzeros"]} == listed
    assert manifest["frames"] == list(robot.frame_names)
    assert manifest["functions"]["fd"]["sizes"] == [robot.nq, robot.nv, robot.nv]
    if name == "branching":
        assert manifest["jacobian_frames"] == ["knee_tip", "hand", "tail_tip"]
        assert not {(2, 1), (3, 1), (4, 0), (4, 3)} & listed


def test_jacobian_frames_chosen_at_emission():
    robot = case("two_legs")[0]
    eom = derive_tree(robot, jacobian_frames=("pelvis",))
    specs = {spec.name: spec for spec in tree_functions(eom)}
    assert [part for part, _ in specs["jacobian_world"].outputs] == ["pelvis"]
    assert [part for part, _ in specs["fk"].outputs] == list(robot.frame_names)
    with pytest.raises(SymdynError, match="no frame named 'ankle'"):
        tree_functions(derive_tree(robot, jacobian_frames=("ankle",)))


if __name__ == "__main__":                        # every case on both backends
    import tempfile
    from pathlib import Path
    with tempfile.TemporaryDirectory() as scratch:
        for name in CASES:
            symdyn.emit(equations(name), "all", scratch)
            for backend in ("c", "numba"):
                test_emitted_functions_against_the_reference_and_pinocchio(
                    name, backend, lambda name: Path(scratch) / case(name)[0].name)
                print(name, backend, "passed")
    worst = {}
    for what, error in WORST.items():               # per backend, reference and function
        key = " ".join(what.split()[:4])
        worst[key] = max(worst.get(key, 0.0), error)
    for what, error in sorted(worst.items()):
        print(f"{what}: worst relative error {error:.1e}")
