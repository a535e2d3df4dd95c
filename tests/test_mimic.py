"""Mimic joints on a chain (issue 26; symdyn.model.mimic): a small arm whose fingertip joint
mimics its finger joint (q_tip = -12.5 q_finger + 0.1), read from tests/data/urdf, against
Pinocchio's own mimic model (``buildModelFromUrdf(path, mimic=True)``: q, v of the
coordinates only) -- the numeric RNEA and M, fk, the symbolic derivation, and one emitted C
module; the identity C_r = G^T C G against Pinocchio's model with independent joints; the
reader's rules; the one-line refusals of what does not support mimic joints yet.  And the
rotations of issue 26 item 2: URDF origins at a gimbal lock against Pinocchio placements."""
from __future__ import annotations

import math
from dataclasses import replace
from functools import lru_cache
from pathlib import Path

import numpy as np
import pytest
import sympy

import symdyn
from symdyn.errors import MimicWarning, RobotFileError, SymdynError
from symdyn.io.robot_writer import robot_to_yaml
from symdyn.model.mimic import Mimic, coupling
from symdyn.numeric import frame_pose, kinetic_energy, rnea
from symdyn.numeric.rnea import mass_matrix_from_rnea
from symdyn.programs.base_parameters import base_parameters
from symdyn.symbolic.conventions import christoffel_from_mass_matrix

pinocchio = pytest.importorskip("pinocchio")

GRIPPER = Path(__file__).parent / "data" / "urdf" / "mimic_gripper.urdf"
TOLERANCE = 1e-12


def _states(count, seed=0):
    return np.random.default_rng(seed).uniform(-1, 1, (count, 3, 3))


@lru_cache(maxsize=None)
def gripper():
    return symdyn.load_robot(GRIPPER)


@lru_cache(maxsize=None)
def pinocchio_models():
    """Pinocchio's mimic model (3 coordinates) and its model with every joint
    independent (4)."""
    return (pinocchio.buildModelFromUrdf(str(GRIPPER), mimic=True),
            pinocchio.buildModelFromUrdf(str(GRIPPER)))


def pinocchio_mass(model, q):
    mass = pinocchio.crba(model, model.createData(), q)
    return np.triu(mass) + np.triu(mass, 1).T


def assert_close(ours, theirs, what):
    scale = max(1.0, float(np.abs(theirs).max()))
    assert float(np.abs(np.asarray(ours) - theirs).max()) <= TOLERANCE * scale, what


def test_the_reader_makes_the_fingertip_a_mimic_of_the_finger():
    robot = gripper()
    assert robot.dof == 3 and robot.joint_names == ("shoulder", "elbow", "finger_joint")
    assert robot.link_joint_names[-1] == "fingertip_joint"
    assert robot.links[3].mimic == Mimic(2, sympy.Rational(-25, 2), sympy.Rational(1, 10),
                                         "finger_joint")
    mapping = coupling(robot)
    assert mapping.matrix == sympy.Matrix([[1, 0, 0], [0, 1, 0], [0, 0, 1],
                                           [0, 0, sympy.Rational(-25, 2)]])
    assert list(mapping.offset) == [0, 0, 0, sympy.Rational(1, 10)]
    assert mapping.full.dof == 4 and coupling(mapping.full) is None


def test_numeric_rnea_and_mass_matrix_agree_with_pinocchios_mimic_model():
    model, independent = pinocchio_models()
    data = model.createData()
    robot = gripper()
    mapping = coupling(robot)
    g, b = mapping.numeric_matrix, mapping.numeric_offset
    for q, v, a in _states(20):
        mass = pinocchio_mass(model, q)
        assert_close(mass_matrix_from_rnea(robot, q), mass, "M")
        assert_close(rnea(robot, q, v, a, friction=False), pinocchio.rnea(model, data, q, v, a),
                     "tau")
        # the same as the projection of the model with independent joints
        assert_close(mass, g.T @ pinocchio_mass(independent, g @ q + b) @ g, "G^T M G")
        assert kinetic_energy(robot, q, v) == pytest.approx(0.5 * v @ mass @ v, rel=1e-12)
        pinocchio.framesForwardKinematics(model, data, q)
        assert_close(frame_pose(robot, q, "fingertip"),
                     data.oMf[model.getFrameId("fingertip")].homogeneous, "fk")
    batch = _states(4, seed=1)
    np.testing.assert_allclose(rnea(robot, *batch.transpose(1, 0, 2)),
                               [rnea(robot, *state) for state in batch], rtol=0, atol=1e-14)


@lru_cache(maxsize=None)
def derived():
    return symdyn.derive(gripper(), "lagrange")


def test_the_derivation_is_the_reduced_system():
    """M, g, tau of the derivation against Pinocchio's mimic model; C = G^T C G of the
    independent model, and the Christoffel symbols those of the reduced M itself (the
    identity holds for a constant G)."""
    model, independent = pinocchio_models()
    eom = derived()
    mapping = coupling(eom.robot)
    g, b = mapping.numeric_matrix, mapping.numeric_offset
    values = {}
    for q, v, a in _states(3, seed=2):
        values.update(zip(eom.q, q))
        values.update(zip(eom.dq, v))
        values.update(zip(eom.ddq, a))

        def at(matrix):
            return np.array(sympy.Matrix(matrix).xreplace(values).evalf(30).tolist(),
                            dtype=float)
        assert_close(at(eom.M), pinocchio_mass(model, q), "M")
        assert_close(at(eom.g).ravel(), pinocchio.computeGeneralizedGravity(
            model, model.createData(), q), "g")
        assert_close(at(eom.tau).ravel(), rnea(eom.robot, q, v, a), "tau")
        coriolis = pinocchio.computeCoriolisMatrix(independent, independent.createData(),
                                                   g @ q + b, g @ v)
        assert_close(at(eom.C), g.T @ coriolis @ g, "C")
    direct = christoffel_from_mass_matrix(sympy.Matrix(eom.M), eom.q)
    point = dict(zip(eom.q, (0.3, -0.4, 0.02)))
    for i in range(3):
        for j in range(3):
            for k in range(3):
                difference = (direct[i][j][k] - eom.christoffel[i][j][k]).xreplace(point)
                assert abs(float(difference)) < 1e-13


def test_an_emitted_c_module_of_the_gripper_agrees_with_pinocchio(tmp_path):
    model, independent = pinocchio_models()
    data = model.createData()
    symdyn.codegen.emit(derived(), "c", tmp_path)
    module = symdyn.runtime.load(tmp_path / "mimic_gripper", backend="c")
    manifest = (tmp_path / "mimic_gripper" / "manifest.json").read_text()
    assert '"mimics"' in manifest and '"fingertip_joint"' in manifest
    mapping = coupling(gripper())
    g, b = mapping.numeric_matrix, mapping.numeric_offset
    damping = np.array([0.1, 0, 0])                        # the shoulder's <dynamics damping>
    for q, v, a in _states(10, seed=3):
        assert_close(module.M(q), pinocchio_mass(model, q), "M")
        assert_close(module.g(q), pinocchio.computeGeneralizedGravity(model, data, q), "g")
        assert_close(module.tau(q, v, a), pinocchio.rnea(model, data, q, v, a) + damping * v,
                     "tau")
        assert_close(module.C(q, v), g.T @ pinocchio.computeCoriolisMatrix(
            independent, independent.createData(), g @ q + b, g @ v) @ g, "C")
        torque = module.tau(q, v, a)
        np.testing.assert_allclose(module.fd(q, v, torque), a, rtol=0, atol=1e-9)
        pinocchio.framesForwardKinematics(model, data, q)
        assert_close(module.fk(q), data.oMf[model.getFrameId("fingertip")].homogeneous, "fk")
        dtau_dq, dtau_dv = module.dtau(q, v, a)
        step = 1e-6
        central = np.array([(rnea(gripper(), q + step * e, v, a) - rnea(gripper(), q - step * e,
                                                                        v, a)) / (2 * step)
                            for e in np.eye(3)]).T
        np.testing.assert_allclose(dtau_dq, central, rtol=0, atol=1e-7)


# --- the reader's rules -----------------------------------------------------------------

def _variant(tmp_path, old, new, name="variant.urdf"):
    text = GRIPPER.read_text()
    assert old in text
    path = tmp_path / name
    path.write_text(text.replace(old, new))
    return path


SECOND_FINGER = """  <link name="other_finger"><inertial><mass value="0.1"/>
    <inertia ixx="0.0001" iyy="0.0001" izz="0.0001" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <joint name="other_finger_joint" type="prismatic">
    <parent link="palm"/><child link="other_finger"/><origin xyz="0 -0.02 0.08"/>
    <axis xyz="0 -1 0"/><limit lower="0" upper="0.04" effort="5" velocity="0.1"/>
    <mimic joint="finger_joint" multiplier="1" offset="0.001"/>
  </joint>
</robot>"""


def test_a_mimic_of_a_chain_coordinate_off_the_chain_is_held_with_one_warning(tmp_path):
    path = _variant(tmp_path, "</robot>", SECOND_FINGER)
    with pytest.warns(MimicWarning, match="'other_finger_joint', off the chain, mimics "
                                          "'finger_joint'.*held at 0.001") as caught:
        robot = symdyn.load_robot(path, tip="fingertip")
    assert len(caught) == 1 and robot.dof == 3


def test_a_mimic_on_the_chain_of_a_joint_off_it_is_refused_in_one_line(tmp_path):
    path = _variant(tmp_path, "</robot>", SECOND_FINGER)
    with pytest.raises(RobotFileError) as error:
        symdyn.load_robot(path, tip="other_finger")
    message = str(error.value)
    assert "\n" not in message and "'other_finger_joint' on the chain mimics 'finger_joint', "\
        "which is off the chain" in message and "--lock finger_joint=VALUE" in message
    robot = symdyn.load_robot(path, tip="other_finger", locked={"finger_joint": 0.01})
    assert robot.dof == 2 and not robot.has_mimic             # held where the relation says
    finger = next(frame for frame in robot.frames if frame.name == "other_finger")
    assert float(finger.origin.xyz[1]) == pytest.approx(-0.02 - 0.011, abs=1e-15)


def test_a_mimic_of_a_mimic_and_a_mimic_of_nothing_are_refused(tmp_path):
    path = _variant(tmp_path, '<mimic joint="finger_joint"', '<mimic joint="nothing"')
    with pytest.raises(RobotFileError, match="mimics 'nothing', which is not a movable joint"):
        symdyn.load_robot(path)
    robot = gripper()
    links = list(robot.links)
    links[2] = replace(links[2], mimic=Mimic(0))
    with pytest.raises(ValueError, match="'fingertip_joint' mimics 'finger_joint', itself a "
                                         "mimic joint"):
        replace(robot, links=tuple(links))
    with pytest.raises(ValueError, match="not another link"):
        replace(robot, links=robot.links[:3] + (replace(robot.links[3], mimic=Mimic(3)),))


def test_a_locked_driver_locks_its_mimic_on_the_chain():
    robot = symdyn.load_robot(GRIPPER, locked={"finger_joint": 0.02})
    assert robot.dof == 2 and len(robot.links) == 2 and not robot.has_mimic


@pytest.mark.parametrize("call, words", [
    (lambda: symdyn.latex.render_latex(derived()), "the LaTeX export"),
    (lambda: robot_to_yaml(gripper()), "writing a robot file"),
    (lambda: base_parameters(gripper()), "base parameters"),
])
def test_what_does_not_support_mimic_joints_refuses_in_one_line(call, words):
    with pytest.raises(SymdynError) as error:
        call()
    message = str(error.value)
    assert "\n" not in message and words in message
    assert "does not support mimic joints yet ('fingertip_joint' mimics 'finger_joint')" \
        in message


# --- issue 26 item 2: origins at a gimbal lock against Pinocchio placements -----------------

LOCKED_PITCHES = [math.pi / 2 + 1e-5, math.pi / 2 - 1e-5, -math.pi / 2 + 1e-5,
                  -math.pi / 2 - 1e-5, 1.5708, -1.5708, math.pi / 2, -math.pi / 2]


LIMIT = '<limit lower="-3" upper="3" effort="1" velocity="1"/>'


def _gimbal_urdf(tmp_path, pitch):
    text = f"""<robot name="gimbal">
  <link name="base"/><link name="a"><inertial><origin xyz="0.1 0.02 0.03" rpy="0.2 {pitch!r} 0.4"/>
    <mass value="1"/><inertia ixx="0.01" iyy="0.02" izz="0.015" ixy="0.001" ixz="0" iyz="0"/></inertial></link>
  <link name="b"><inertial><origin xyz="0.05 0 0.1"/><mass value="0.5"/>
    <inertia ixx="0.003" iyy="0.002" izz="0.001" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <link name="tool"/><link name="flange"/>
  <joint name="j1" type="revolute"><parent link="base"/><child link="a"/>
    <origin xyz="0 0 0.2" rpy="-1.5708 {pitch!r} 0.3"/><axis xyz="0 0 1"/>{LIMIT}</joint>
  <joint name="fixed1" type="fixed"><parent link="a"/><child link="flange"/>
    <origin xyz="0.1 0 0.3" rpy="0.7 {-pitch!r} -1.1"/></joint>
  <joint name="j2" type="revolute"><parent link="flange"/><child link="b"/>
    <origin xyz="0 0.05 0.1" rpy="{pitch!r} 0.2 0"/><axis xyz="0 1 0"/>{LIMIT}</joint>
  <joint name="fixed2" type="fixed"><parent link="b"/><child link="tool"/>
    <origin xyz="0 0 0.1" rpy="1.2 {pitch!r} {pitch!r}"/></joint>
</robot>"""
    path = tmp_path / "gimbal.urdf"
    path.write_text(text)
    return path


@pytest.mark.parametrize("pitch", LOCKED_PITCHES)
def test_origins_at_a_gimbal_lock_agree_with_pinocchio_placements(tmp_path, pitch):
    """Pitch at +-pi/2 and 1e-5 either side, fixed joints merged into the next origin: the
    symbolic kinematics (Origin.rotation through model/spatial.rotation_rpy), the numeric
    frame poses and M, tau against Pinocchio to 1e-12."""
    path = _gimbal_urdf(tmp_path, pitch)
    robot = symdyn.load_robot(path, tip="tool")
    model = pinocchio.buildModelFromUrdf(str(path))
    data = model.createData()
    q_symbols = sympy.symbols("x1:3", real=True)
    pose = symdyn.symbolic.kinematics.forward_kinematics(robot, q_symbols)
    for q, v, a in np.random.default_rng(4).uniform(-1, 1, (5, 3, 2)):
        pinocchio.framesForwardKinematics(model, data, q)
        theirs = data.oMf[model.getFrameId("tool")].homogeneous
        ours = np.array(pose.xreplace(dict(zip(q_symbols, q))).evalf(30).tolist(), dtype=float)
        assert_close(ours, theirs, "symbolic fk")
        assert_close(frame_pose(robot, q, "tool"), theirs, "numeric fk")
        assert_close(rnea(robot, q, v, a, friction=False), pinocchio.rnea(model, data, q, v, a),
                     "tau")


@pytest.mark.parametrize("pitch", LOCKED_PITCHES)
def test_a_rotation_read_back_from_a_matrix_moves_by_round_off_only(pitch):
    """Origin.from_matrix (DH rows in general form) through spatial.rpy_from_rotation."""
    from symdyn.model.joints import Origin
    from symdyn.model.spatial import numeric_rpy_rotation
    rotation = numeric_rpy_rotation(0.3, pitch, -1.2) @ numeric_rpy_rotation(-0.4, 0.1, 0.2)
    matrix = np.eye(4)
    matrix[:3, :3] = rotation
    origin = Origin.from_matrix(sympy.Matrix(matrix))
    back = np.array(origin.rotation.evalf(30).tolist(), dtype=float)
    assert np.abs(back - rotation).max() < 1e-13
