"""General joint frames (a fixed origin, then a motion about a unit axis): DH rows are a
special case, the alignment turns any axis onto z exactly, base and tool transforms, and
YAML's origin/axis form; the numeric references (RNEA, energies, Pinocchio model) follow
the general form on their own."""
import math

import numpy as np
import pytest
import sympy
import yaml

import symdyn
from helpers import derived, random
from symdyn.codegen.emission import OptimisedModule
from symdyn.errors import RobotFileError
from symdyn.io.manipulator_file import robot_from_document
from symdyn.io.robot_writer import robot_to_yaml
from symdyn.model import Link, Origin
from symdyn.model.general_form import general_form
from symdyn.model.joints import alignment, unit_axis
from symdyn.model.spatial import rotation_rpy, rpy_from_rotation
from symdyn.numeric import (kinetic_energy, numeric_equations, potential_energy, rnea,
                            tool_pose)
from symdyn.numeric.rnea import mass_matrix_from_rnea
from symdyn.symbolic.kinematics import forward_kinematics

RANDOM = [(11, 3, "standard"), (12, 3, "modified"), (15, 2, "standard")]


def states(dof, count=4, seed=0):
    rng = np.random.default_rng(seed)
    return [rng.uniform(-2, 2, (3, dof)) for _ in range(count)]


@pytest.mark.parametrize("axis", [(0, 0, 1), (0, 0, -1), (1, 0, 0), (-1, 0, 0), (0, 1, 0),
                                  (0, -1, 0), (0.3, -0.5, 0.8), (1, 1, 1), (0.1, 0.2, -0.9),
                                  (0, 0.6, -0.8)])
def test_alignment_turns_z_onto_the_axis(axis):
    unit = unit_axis(axis)
    rotation = alignment(unit)
    assert sympy.simplify(rotation * sympy.Matrix([0, 0, 1]) - sympy.Matrix(unit)).norm() \
        .evalf() < 1e-15
    numeric = np.array(rotation.evalf(), dtype=float)
    np.testing.assert_allclose(numeric @ numeric.T, np.eye(3), atol=1e-15)
    assert abs(np.linalg.det(numeric) - 1) < 1e-15
    if sum(v != 0 for v in unit) == 1:                    # basis axes: a signed permutation
        assert all(e in (0, 1, -1) for e in rotation)


def test_exact_unit_axes():
    assert unit_axis((0, 0.6, 0.8)) == (0, sympy.Rational(3, 5), sympy.Rational(4, 5))
    assert unit_axis((0, 2, 0)) == (0, 1, 0)
    assert unit_axis((1e-12, 1, 0)) == (0, 1, 0)
    with pytest.raises(ValueError, match="zero"):
        unit_axis((0, 0, 0))


@pytest.mark.parametrize("rpy", [(0.3, -0.2, 0.7), (0, math.pi / 2, 0), (0.4, -math.pi / 2, 1.1),
                                 (math.pi, 0, math.pi / 2), (-1.2, 0.9, 2.8)])
def test_rpy_round_trip(rpy):
    rotation = rotation_rpy(Origin((0, 0, 0), rpy).rpy)
    back = rotation_rpy(rpy_from_rotation(rotation))
    np.testing.assert_allclose(np.array(back.evalf(), dtype=float),
                               np.array(rotation.evalf(), dtype=float), atol=1e-15)


def test_quarter_turn_origins_are_signed_permutations():
    origin = Origin((0, 0.1, 0), (1.5707963267948966, 0, -3.141592653589793))
    assert origin.rpy == (sympy.pi / 2, 0, sympy.pi)          # -pi is written pi (one turn)
    assert all(e in (0, 1, -1) for e in origin.rotation)


@pytest.mark.parametrize("spec", RANDOM)
def test_dh_robots_in_general_form_have_the_same_dynamics(spec):
    dh = random(*spec)
    general = general_form(dh)
    assert all(link.is_general for link in general.links)
    equations = numeric_equations(symdyn.derive(general))
    for q, dq, ddq in states(dh.dof):
        reference = rnea(dh, q, dq, ddq)
        np.testing.assert_allclose(equations.tau(q, dq, ddq), reference, rtol=1e-12, atol=1e-11)
        np.testing.assert_allclose(rnea(general, q, dq, ddq), reference, rtol=1e-12, atol=1e-12)
        np.testing.assert_allclose(rnea(dh, q, dq, ddq, general=True), reference, rtol=1e-12,
                                   atol=1e-12)
        np.testing.assert_allclose(tool_pose(general, q), tool_pose(dh, q), atol=1e-14)
        assert kinetic_energy(general, q, dq) == pytest.approx(kinetic_energy(dh, q, dq),
                                                                rel=1e-13)
        assert potential_energy(general, q) == pytest.approx(potential_energy(dh, q), rel=1e-12,
                                                             abs=1e-12)


def test_the_general_form_of_the_ur5_is_as_short_as_its_dh_table():
    """theta = 0 throughout: the general form gives the same body frames, so the same code."""
    dh = OptimisedModule(derived("ur5")).operation_counts()
    general = OptimisedModule(symdyn.derive(general_form(derived("ur5").robot))) \
        .operation_counts()
    for name in ("tau", "M", "C", "g", "h"):
        assert general[name]["total"] == dh[name]["total"], name


def test_general_form_round_trips_through_yaml():
    robot = general_form(derived("panda").robot)
    assert robot_from_document(yaml.safe_load(robot_to_yaml(robot))) == robot


def test_numeric_rnea_of_general_frames_against_its_energy():
    """d/dt (T + V) = dq . (tau - friction) along a general-frame robot's motion: checks the
    general RNEA against the energies, neither from the symbolic side."""
    robot = general_form(random(13, 4, "standard"))
    rng = np.random.default_rng(3)
    q, dq, ddq = rng.uniform(-1, 1, (3, 4))
    step = 1e-6
    energy = [kinetic_energy(robot, q + s * dq + s * s / 2 * ddq, dq + s * ddq)
              + potential_energy(robot, q + s * dq + s * s / 2 * ddq) for s in (-step, step)]
    power = (energy[1] - energy[0]) / (2 * step)
    rigid = rnea(robot, q, dq, ddq, friction=False)
    assert power == pytest.approx(float(dq @ rigid), rel=1e-6)


def _tilted(base=None, gravity=(0, 0, -9.81)):
    links = (
        Link.general("revolute", Origin((0, 0, 0.3), (0.2, 0.1, 0)), (0.3, -0.5, 0.8), 2.0,
                     (0.1, 0, 0.05), (0.02, 0.03, 0.025, 0.001, 0, 0.002)),
        Link.general("prismatic", Origin((0.2, 0, 0), (0, 0.4, 0)), (1, 1, 0), 1.0,
                     (0, 0.02, 0), (0.01, 0.01, 0.01, 0, 0, 0)),
        Link.general("revolute", Origin((0, 0.1, 0.1), (math.pi / 2, 0, 0)), (0, -1, 0), 0.5,
                     (0.03, 0, 0), (0.003, 0.004, 0.002, 0, 0, 0)),
    )
    return symdyn.Robot("tilted", "general", gravity, links, base=base)


def test_a_base_transform_turns_gravity():
    """A robot mounted with base rotation R in a world with gravity g0 moves like the robot
    without a base in gravity R^T g0; fk is the base times the unmounted fk."""
    base = Origin((0.5, -0.2, 1.0), (math.pi, 0.3, -0.4))
    mounted = _tilted(base)
    rotation = np.array(base.rotation.evalf(), dtype=float)
    turned = rotation.T @ np.array([0, 0, -9.81])
    unmounted = _tilted(gravity=tuple(turned))
    equations = numeric_equations(symdyn.derive(mounted))
    matrix = np.array(base.matrix.evalf(), dtype=float)
    for q, dq, ddq in states(3):
        reference = rnea(unmounted, q, dq, ddq)
        np.testing.assert_allclose(rnea(mounted, q, dq, ddq), reference, rtol=1e-12, atol=1e-12)
        np.testing.assert_allclose(equations.tau(q, dq, ddq), reference, rtol=1e-12, atol=1e-11)
        np.testing.assert_allclose(tool_pose(mounted, q), matrix @ tool_pose(unmounted, q),
                                   atol=1e-14)


def test_a_tool_transform_moves_fk_only():
    tool = Origin((0, 0, 0.1), (0, 0.5, 0))
    robot = symdyn.Robot("tilted", "general", (0, 0, -9.81), _tilted().links, tool=tool)
    q = [0.3, 0.1, -0.7]
    expected = tool_pose(_tilted(), q) @ np.array(tool.matrix.evalf(), dtype=float)
    np.testing.assert_allclose(tool_pose(robot, q), expected, atol=1e-15)
    symbolic = forward_kinematics(robot, [sympy.Float(v) for v in q])
    np.testing.assert_allclose(np.array(symbolic.evalf(), dtype=float), expected, atol=1e-14)
    np.testing.assert_allclose(rnea(robot, q, q, q), rnea(_tilted(), q, q, q), rtol=1e-15)


def test_pinocchio_models_of_general_frames():
    pinocchio = pytest.importorskip("pinocchio")
    from symdyn.numeric.pinocchio_model import pinocchio_model

    robot = _tilted(Origin((0.1, 0, 0.2), (0.2, -0.1, 0.3)))
    for z_axes in (False, True):
        model = pinocchio_model(robot, z_axes=z_axes)
        data = model.createData()
        for q, dq, ddq in states(3):
            np.testing.assert_allclose(pinocchio.rnea(model, data, q, dq, ddq),
                                       rnea(robot, q, dq, ddq, friction=False), rtol=1e-12,
                                       atol=1e-12)
            np.testing.assert_allclose(pinocchio.crba(model, data, q)[np.triu_indices(3)],
                                       mass_matrix_from_rnea(robot, q)[np.triu_indices(3)],
                                       rtol=1e-12, atol=1e-14)
            pinocchio.framesForwardKinematics(model, data, q)
            np.testing.assert_allclose(data.oMf[model.getFrameId("tool")].homogeneous,
                                       tool_pose(robot, q), atol=1e-14)


GENERAL_FILE = """\
name: wall_arm
gravity: [0, 0, -9.81]
base: {xyz: [0, 0, 1.2], rpy: [1.5707963267948966, 0, 0]}
tool: {xyz: [0, 0, 0.05]}
frames:
  - {name: camera, link: 2, xyz: [0.05, 0, 0], rpy: [0, pi/2, 0]}
links:
  - joint: revolute
    origin: {xyz: [0, 0, 0.1]}
    axis: [0, 0, 1]
    mass: 2
    com: [0, 0, 0.1]
    inertia: {xx: 0.01, yy: 0.01, zz: 0.005}
    limits: {lower: -3, upper: 3, velocity: 2, effort: 50}
  - joint: continuous
    name: elbow
    origin: {xyz: [0, 0, 0.3], rpy: [0, 1.57079632679, 0]}
    axis: [0, 1, 0]
    mass: m2
    com: [0.2, 0, 0]
    inertia: {xx: 0.001, yy: 0.02, zz: 0.02}
"""


def test_yaml_general_frames_base_tool_and_frames(tmp_path):
    path = tmp_path / "wall_arm.yaml"
    path.write_text(GENERAL_FILE)
    robot = symdyn.load_robot(path)
    assert robot.convention == "general" and robot.base.rpy == (sympy.pi / 2, 0, 0)
    assert robot.links[1].origin.rpy == (0, sympy.pi / 2, 0) and robot.links[1].joint == \
        "revolute"
    assert robot.links[1].limits.is_empty and robot.links[0].limits.upper == 3
    assert robot.joint_names == ("joint1", "elbow") and robot.parameter_names == ("m2",)
    assert robot.frame_names == ("camera",)
    assert robot_from_document(yaml.safe_load(robot_to_yaml(robot))) == robot
    numeric = robot.substitute({"m2": 1.5})
    equations = numeric_equations(symdyn.derive(numeric))
    for q, dq, ddq in states(2):
        np.testing.assert_allclose(equations.tau(q, dq, ddq), rnea(numeric, q, dq, ddq),
                                   rtol=1e-12, atol=1e-12)


@pytest.mark.parametrize("change, key, words", [
    (lambda d: d["links"][0].update(a=0.1), "a", "no DH parameters"),
    (lambda d: d["links"][0].update(axis=[0, 0, 0]), "axis", "zero"),
    (lambda d: d["links"][0].update(axis=["k", 0, 1]), "axis", "numeric"),
    (lambda d: d["links"][0].update(origin={"xyz": [0, 0]}), "origin.xyz", "list of 3"),
    (lambda d: d["links"][0].update(origin={"rot": [0, 0, 0]}), "origin.rot", "unknown key"),
    (lambda d: d["links"][1].update(limits={"lower": -1}), "limits", "continuous"),
    (lambda d: d["links"][0].update(limits={"lower": 2, "upper": 1}), "limits", "above"),
    (lambda d: d["frames"][0].update(link=5), "frames[0].link", "link number"),
    (lambda d: d.update(convention="standard") or d["links"].append(
        {"joint": "revolute", "mass": 1}), "a", "missing"),
    (lambda d: d["links"].append({"joint": "revolute", "a": 0, "alpha": 0, "d": 0, "mass": 1}),
     "convention", "missing"),
])
def test_bad_general_files(tmp_path, change, key, words):
    document = yaml.safe_load(GENERAL_FILE)
    change(document)
    path = tmp_path / "bad.yaml"
    path.write_text(yaml.safe_dump(document))
    with pytest.raises(RobotFileError) as caught:
        symdyn.load_robot(path)
    assert caught.value.key == key and words in str(caught.value), str(caught.value)


def test_dh_rows_and_general_frames_mix():
    """A modified-DH table whose last row is a general joint frame: each row is its own
    ^{i-1}T_i, so the robot equals its general form."""
    panda = derived("panda").robot
    last = general_form(panda).links[-1]
    mixed = symdyn.Robot("mixed", "modified", panda.gravity, panda.links[:-1] + (last,))
    equations = numeric_equations(symdyn.derive(mixed))
    for q, dq, ddq in states(7, count=2):
        np.testing.assert_allclose(equations.tau(q, dq, ddq), rnea(panda, q, dq, ddq),
                                   rtol=1e-12, atol=1e-11)
