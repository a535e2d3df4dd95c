"""URDF import: example-robot-data's UR5 and Panda (fingers locked) and a hand-written
hostile URDF against Pinocchio's own parser (buildModelFromUrdf, buildReducedModel for the
same locks): M, g, tau, C dq and fk at 100 random states to 1e-12 relative, for the
derivation, the emitted C and numba code and the numeric RNEA; the reader's errors; the
CLI options, ``symdyn convert``, LaTeX and bench of a URDF robot."""
import math
import re
from functools import lru_cache
from pathlib import Path

import numpy as np
import pytest
import sympy
from click.testing import CliRunner

import symdyn
from helpers import derived
from symdyn.cli import main
from symdyn.errors import InertiaWarning, MimicWarning, RobotFileError
from symdyn.numeric import frame_pose, numeric_equations, rnea, tool_pose
from symdyn.numeric.rnea import mass_matrix_from_rnea
from symdyn.symbolic.kinematics import forward_kinematics

pinocchio = pytest.importorskip("pinocchio")

ROOT = Path(__file__).resolve().parent.parent
DATA = Path(__file__).parent / "data" / "urdf"
UR5, PANDA, HOSTILE = DATA / "ur5_robot.urdf", DATA / "panda.urdf", DATA / "hostile.urdf"
FINGERS = ("panda_finger_joint1", "panda_finger_joint2")
STATES = 100


def exact_angles_copy(path: Path, folder: Path) -> Path:
    """The URDF with its rpy angles within 1e-9 of k pi/2 written as the doubles nearest to
    k pi/2: the rule symdyn applies (docs/DESIGN.md), so that Pinocchio reads the same
    robot.  The UR5 file writes pi/2 as 1.57079632679 (4.9e-12 short)."""
    def snap(match):
        values = []
        for part in match.group(1).split():
            value = float(part)
            quarter = round(value / (math.pi / 2))
            values.append(repr(quarter * math.pi / 2)
                          if abs(value - quarter * math.pi / 2) <= 1e-9 else part)
        return f'rpy="{" ".join(values)}"'

    copy = folder / path.name
    copy.write_text(re.sub(r'rpy="([^"]*)"', snap, path.read_text()))
    return copy


def pinocchio_model(path: Path, locked=()):
    model = pinocchio.buildModelFromUrdf(str(path))
    if locked:
        ids = [model.getJointId(name) for name in locked]
        model = pinocchio.buildReducedModel(model, ids, pinocchio.neutral(model))
    return model


def configuration(model, q):
    """Pinocchio's q of our joint positions (a continuous joint is (cos, sin))."""
    parts = []
    for index, value in enumerate(q):
        parts += ([math.cos(value), math.sin(value)] if model.joints[index + 1].nq == 2
                  else [value])
    return np.array(parts)


def relative(ours, theirs) -> float:
    return float(np.abs(np.asarray(ours) - theirs).max() / max(1.0, np.abs(theirs).max()))


def pinocchio_reference(model, tip, q, dq, ddq) -> dict:
    data = model.createData()
    qp = configuration(model, q)
    mass = pinocchio.crba(model, data, qp)
    mass = np.triu(mass) + np.triu(mass, 1).T
    gravity = pinocchio.computeGeneralizedGravity(model, data, qp)
    friction = model.damping * dq + model.friction * np.sign(dq)
    torque = pinocchio.rnea(model, data, qp, dq, ddq) + friction
    bias = pinocchio.nonLinearEffects(model, data, qp, dq)
    pinocchio.framesForwardKinematics(model, data, qp)
    pose = data.oMf[model.getFrameId(tip)].homogeneous
    return {"M": mass, "g": gravity, "tau": torque, "Cdq": bias - gravity, "fk": pose}


def worst_errors(robot, model, tip, sources, seed=0) -> dict:
    """Largest relative error of each source's M, g, tau, C dq, fk against Pinocchio, at
    each of :data:`STATES` random states.  A source marked ``batched`` (its functions
    take every state at once, as (STATES, n) arrays, and return one entry per state) is
    called once: the derivation's, whose every call walks the expressions' graph."""
    rng = np.random.default_rng(seed)
    states = [rng.uniform(-math.pi, math.pi, (3, robot.dof)) for _ in range(STATES)]
    batches = {source: functions(*np.stack(states, axis=1))
               for source, functions in sources.items() if getattr(functions, "batched", False)}
    worst = {}
    for index, (q, dq, ddq) in enumerate(states):
        reference = pinocchio_reference(model, tip, q, dq, ddq)
        for source, functions in sources.items():
            values = ({quantity: value[index] for quantity, value in batches[source].items()}
                      if source in batches else functions(q, dq, ddq))
            for quantity, value in values.items():
                key = f"{source} {quantity}"
                worst[key] = max(worst.get(key, 0.0), relative(value, reference[quantity]))
    return worst


def derivation_functions(eom):
    """The derivation's M, g, tau, C dq (its expressions evaluated for every state of a
    batch in one walk, :mod:`symdyn.numeric.equations`) and fk (lambdified), batched."""
    equations = numeric_equations(eom)
    pose = sympy.lambdify([eom.q], forward_kinematics(eom.robot, eom.q), "numpy")

    def functions(q, dq, ddq):
        return {"M": equations.M(q), "g": equations.g(q), "tau": equations.tau(q, dq, ddq),
                "Cdq": np.einsum("kij,kj->ki", equations.C(q, dq), dq),
                "fk": np.array([pose(state) for state in q], dtype=float)}
    functions.batched = True
    return functions


def emitted_functions(dynamics):
    return lambda q, dq, ddq: {"M": dynamics.M(q), "g": dynamics.g(q),
                               "tau": dynamics.tau(q, dq, ddq),
                               "Cdq": dynamics.C(q, dq) @ dq, "fk": dynamics.fk(q)}


def rnea_functions(robot):
    zeros = np.zeros(robot.dof)
    return lambda q, dq, ddq: {
        "M": mass_matrix_from_rnea(robot, q), "g": rnea(robot, q, zeros, zeros, friction=False),
        "tau": rnea(robot, q, dq, ddq),
        "Cdq": rnea(robot, q, dq, zeros, friction=False) - rnea(robot, q, zeros, zeros,
                                                                 friction=False),
        "fk": tool_pose(robot, q)}


def assert_within(worst, tolerance):
    bad = {k: v for k, v in worst.items() if v > tolerance}
    assert not bad, f"beyond {tolerance:g}: {bad}"


# --- UR5 (bundled as ur5_urdf, tip tool0) ---------------------------------------------

def test_bundled_ur5_urdf_is_the_vendored_urdf():
    from_urdf = symdyn.load_robot(UR5, tip="tool0")
    bundled = derived("ur5_urdf").robot
    assert from_urdf.links == bundled.links and from_urdf.tool == bundled.tool
    assert from_urdf.frames == bundled.frames and from_urdf.gravity == bundled.gravity


def test_ur5_against_pinocchio(tmp_path):
    eom = derived("ur5_urdf")
    robot = eom.robot
    model = pinocchio_model(exact_angles_copy(UR5, tmp_path))
    sources = {"derivation": derivation_functions(eom), "rnea": rnea_functions(robot)}
    for backend in ("c", "numba"):
        dynamics = symdyn.runtime.load(ROOT / "generated" / "ur5_urdf", backend=backend)
        sources[backend] = emitted_functions(dynamics)
    assert_within(worst_errors(robot, model, "tool0", sources), 1e-12)


def test_ur5_against_pinocchio_on_the_file_as_written():
    """Pinocchio reads 1.57079632679 as given; symdyn makes it pi/2: the difference is the
    4.9e-12 rad of that rounding, no more."""
    robot = derived("ur5_urdf").robot
    worst = worst_errors(robot, pinocchio_model(UR5), "tool0", {"rnea": rnea_functions(robot)})
    assert_within(worst, 1e-9)
    assert max(worst.values()) > 1e-13            # the two robots do differ


def test_ur5_limits_frames_and_manifest():
    robot = derived("ur5_urdf").robot
    model = pinocchio_model(UR5)
    np.testing.assert_allclose([link.limits.lower for link in robot.links],
                               model.lowerPositionLimit)
    np.testing.assert_allclose([link.limits.upper for link in robot.links],
                               model.upperPositionLimit)
    np.testing.assert_allclose([link.limits.velocity for link in robot.links],
                               model.velocityLimit)
    np.testing.assert_allclose([link.limits.effort for link in robot.links], model.effortLimit)
    import json
    manifest = json.loads((ROOT / "generated" / "ur5_urdf" / "manifest.json").read_text())
    assert [j["name"] for j in manifest["joints"]] == list(robot.joint_names)
    assert manifest["joints"][1]["upper"] == pytest.approx(6.28318530718)
    assert manifest["joints"][1]["axis"] == [0.0, 1.0, 0.0]
    assert "tool0" in manifest["frames"] and manifest["fk_frame"] == "tool"


def test_ur5_named_frames_against_pinocchio(tmp_path):
    robot = derived("ur5_urdf").robot
    model = pinocchio_model(exact_angles_copy(UR5, tmp_path))
    data = model.createData()
    rng = np.random.default_rng(2)
    for _ in range(5):
        q = rng.uniform(-3, 3, 6)
        pinocchio.framesForwardKinematics(model, data, q)
        for name in ("ee_link", "tool0", "wrist_2_link", "base", "forearm_link"):
            expected = data.oMf[model.getFrameId(name)].homogeneous
            np.testing.assert_allclose(frame_pose(robot, q, name), expected, atol=1e-14)
            symbolic = symdyn.symbolic.kinematics.frame_pose(robot, q, name)
            np.testing.assert_allclose(np.array(symbolic.evalf(), dtype=float), expected,
                                       atol=1e-14)


def test_ur5_from_urdf_is_as_short_as_the_dh_ur5():
    """A URDF-loaded UR5 emits tau and M in at most 10 % more operations than the DH one."""
    from symdyn.codegen.emission import OptimisedModule
    urdf = OptimisedModule(derived("ur5_urdf")).operation_counts()
    dh = OptimisedModule(derived("ur5")).operation_counts()
    for name in ("tau", "M"):
        assert urdf[name]["total"] <= 1.10 * dh[name]["total"], (name, urdf[name], dh[name])


# --- Panda with its fingers locked ----------------------------------------------------

@lru_cache(maxsize=None)
def panda():
    robot = symdyn.load_robot(PANDA, tip="panda_hand")
    return robot, symdyn.derive(robot)


def test_panda_fingers_locked_against_pinocchio(tmp_path):
    robot, eom = panda()
    assert robot.dof == 7 and "panda_leftfinger" in robot.frame_names
    assert robot.links[-1].mass == sympy.Rational(747761, 500000)     # link7 + hand + fingers
    model = pinocchio_model(PANDA, FINGERS)
    symdyn.emit(eom, "c", tmp_path)
    # the C module only: a numba compile of this 7-joint module (about 25 CPU seconds)
    # adds no case, the numba printer of URDF robots being checked against Pinocchio on
    # ur5_urdf and the hostile URDF below, and this emission's expressions through its C
    sources = {"derivation": derivation_functions(eom), "rnea": rnea_functions(robot),
               "c": emitted_functions(symdyn.runtime.load(tmp_path / robot.name))}
    assert_within(worst_errors(robot, model, "panda_hand", sources), 1e-12)
    np.testing.assert_allclose([float(link.viscous) for link in robot.links], model.damping)


def test_panda_fingers_locked_open():
    """Locked at 4 cm (the mimic finger follows): the hand's mass distribution changes."""
    robot = symdyn.load_robot(PANDA, tip="panda_hand_tcp", locked={"panda_finger_joint1": 0.04})
    model = pinocchio.buildModelFromUrdf(str(PANDA))
    reference = pinocchio.neutral(model)
    reference[model.joints[model.getJointId("panda_finger_joint1")].idx_q] = 0.04
    reference[model.joints[model.getJointId("panda_finger_joint2")].idx_q] = 0.04
    model = pinocchio.buildReducedModel(model, [model.getJointId(n) for n in FINGERS],
                                        reference)
    assert_within(worst_errors(robot, model, "panda_hand_tcp", {"rnea": rnea_functions(robot)}),
                  1e-12)


# --- the hand-written hostile URDF ----------------------------------------------------

@lru_cache(maxsize=None)
def hostile():
    robot = symdyn.load_robot(HOSTILE, tip="tcp")
    return robot, symdyn.derive(robot)


def test_hostile_urdf_is_read_as_written():
    robot, _ = hostile()
    assert robot.name == "hostile_arm_1" and robot.dof == 4
    assert [link.joint for link in robot.links] == ["revolute", "prismatic", "revolute",
                                                    "revolute"]
    assert robot.joint_names == ("j1", "slide", "spin", "wrist")
    assert robot.links[2].limits.lower is None and robot.links[2].limits.velocity == 6
    assert robot.links[0].viscous == sympy.Rational(2, 5)
    assert robot.links[0].coulomb == sympy.Rational(3, 10)
    np.testing.assert_allclose([float(a) for a in robot.links[1].axis], np.ones(3) / 3 ** 0.5)
    assert robot.links[2].origin.rpy[0] == sympy.pi / 2


def test_hostile_urdf_against_pinocchio(tmp_path):
    robot, eom = hostile()
    model = pinocchio_model(HOSTILE, ("finger_joint",))
    symdyn.emit(eom, "all", tmp_path)
    sources = {"derivation": derivation_functions(eom), "rnea": rnea_functions(robot)}
    for backend in ("c", "numba"):
        sources[backend] = emitted_functions(symdyn.runtime.load(tmp_path / robot.name,
                                                                 backend=backend))
    assert_within(worst_errors(robot, model, "tcp", sources, seed=7), 1e-12)


def test_hostile_urdf_passes_every_check():
    from symdyn.checks.suite import verify
    robot, _ = hostile()
    checks = verify(robot, count=2, seed=1, tolerance=1e-9, backends=False)
    failed = [c.line() for c in checks if not c.passed]
    assert not failed, failed


def test_hostile_urdf_round_trips_through_convert(tmp_path):
    output = tmp_path / "hostile.yaml"
    result = CliRunner().invoke(main, ["convert", str(HOSTILE), "--tip", "tcp", "-o",
                                       str(output)])
    assert result.exit_code == 0, result.output
    assert symdyn.load_robot(output) == hostile()[0]


# --- the reader's errors --------------------------------------------------------------

def _urdf(tmp_path, body, name="arm.urdf", head='<robot name="arm">'):
    path = tmp_path / name
    path.write_text(f"<?xml version='1.0'?>\n{head}\n{body}\n</robot>\n")
    return path


_LINKS = '<link name="a"/><link name="b"/>'


def _joint(kind="revolute", extra=""):
    return (f'<joint name="j" type="{kind}"><parent link="a"/><child link="b"/>'
            f'<axis xyz="0 0 1"/>{extra}</joint>')


@pytest.mark.parametrize("body, options, words", [
    (_LINKS + _joint(), {"tip": "j"}, "is a joint, its child link is 'b'"),
    (_LINKS + _joint(), {"tip": "nowhere"}, "tip 'nowhere' is not a link"),
    (_LINKS + _joint("floating"), {"tip": "b"}, "floating"),
    (_LINKS + _joint("spherical"), {}, "unknown joint type"),
    (_LINKS + '<joint name="j" type="revolute"><parent link="a"/><child link="c"/></joint>', {},
     "child link 'c' is not a <link>"),
    (_LINKS + _joint(extra='<origin xyz="0 0" rpy="0 0 0"/>'), {}, "expected 3 numbers"),
    (_LINKS + _joint(extra='<origin xyz="0 0 x" rpy="0 0 0"/>'), {}, "expected a number"),
    (_LINKS + _joint().replace('<axis xyz="0 0 1"/>', '<axis xyz="0 0 0"/>'), {}, "axis is zero"),
    ('<link name="a"/><link name="b"><inertial><mass value="-1"/></inertial></link>' + _joint(),
     {}, "negative"),
    ('<link name="a"/><link name="b"><inertial><mass value="1"/><inertia ixx="1" iyy="1" '
     'izz="1" ixy="2" ixz="0" iyz="0"/></inertial></link>' + _joint(), {},
     "positive semidefinite"),
    (_LINKS + '<link name="c"/>' + _joint(), {}, "one root link"),
    (_LINKS + _joint(), {"locked": {"k": 0.1}}, "cannot lock joint 'k'"),
    ('<link name="a"/><link name="b"/><link name="c"/>' + _joint() +
     '<joint name="m" type="revolute"><parent link="b"/><child link="c"/><axis xyz="1 0 0"/>'
     '<mimic joint="x"/></joint>', {}, "mimics 'x', which is not a movable joint"),
    (_LINKS + _joint("fixed"), {}, "no movable joint"),
    ('<!DOCTYPE r [<!ENTITY e "x">]>' + _LINKS + _joint(), {}, "entity"),
    (_LINKS + _joint(extra='<origin xyz="${x} 0 0"/>'), {}, "xacro"),
])
def test_bad_urdf(tmp_path, body, options, words):
    path = _urdf(tmp_path, body)
    with pytest.raises(RobotFileError) as caught:
        symdyn.load_robot(path, **options)
    assert words in str(caught.value) and str(path) in str(caught.value)


def test_xacro_files_are_refused_with_what_to_do(tmp_path):
    head = '<robot name="arm" xmlns:xacro="http://www.ros.org/wiki/xacro">'
    path = _urdf(tmp_path, '<xacro:property name="l" value="1"/>' + _LINKS + _joint(),
                 head=head)
    with pytest.raises(RobotFileError, match="expand it first"):
        symdyn.load_robot(path)
    path = _urdf(tmp_path, _LINKS + _joint(), name="arm.urdf.xacro")
    with pytest.raises(RobotFileError, match="xacro"):
        symdyn.load_robot(path)
    path = _urdf(tmp_path, '<xacro:macro name="m"/>' + _LINKS + _joint(), name="bare.urdf")
    with pytest.raises(RobotFileError, match="xacro"):                   # unbound prefix
        symdyn.load_robot(path)


def test_branching_joints_are_a_tree_or_need_a_tip():
    """Without a tip, Panda's branching fingers make a tree (symdyn.io.urdf_tree), whose
    mimic finger is refused with what to do; the chain reader still names the branch."""
    with pytest.raises(RobotFileError, match="mimics 'panda_finger_joint1'.*--tip"):
        symdyn.load_robot(PANDA)
    with pytest.raises(RobotFileError, match="branch at panda_hand"):
        symdyn.io.urdf.robot_from_urdf(PANDA.read_text(), str(PANDA))


def test_massless_links_and_mimic_joints_off_the_chain(tmp_path):
    """Off the chain, k is locked at 0.2 and m, mimicking it (2 k + 0.1), at 0.5; the
    links without <inertial> are massless; the gripper-like body d is carried by b."""
    body = ('<link name="a"/><link name="b"><inertial><mass value="2"/><origin xyz="0 0 0.5"/>'
            '<inertia ixx="0.1" iyy="0.1" izz="0.01" ixy="0" ixz="0" iyz="0"/></inertial></link>'
            '<link name="c"/><link name="d"><inertial><mass value="1"/></inertial></link>'
            '<link name="e"/>' + _joint() +
            '<joint name="k" type="prismatic"><parent link="b"/><child link="c"/>'
            '<axis xyz="1 0 0"/></joint>'
            '<joint name="m" type="prismatic"><parent link="c"/><child link="d"/>'
            '<axis xyz="0 1 0"/><mimic joint="k" multiplier="2" offset="0.1"/></joint>'
            '<joint name="f" type="fixed"><parent link="a"/><child link="e"/></joint>')
    robot = symdyn.load_robot(_urdf(tmp_path, body), tip="b", locked={"k": 0.2})
    assert robot.dof == 1 and robot.links[0].mass == 3
    frames = {frame.name: frame for frame in robot.frames}
    assert frames["d"].link == 1 and frames["d"].origin.xyz == (sympy.Rational(1, 5),
                                                                sympy.Rational(1, 2), 0)
    assert frames["e"].link == 0
    assert robot.links[0].com == (sympy.Rational(1, 15), sympy.Rational(1, 6),
                                  sympy.Rational(1, 3))


def test_mimic_of_a_chain_joint_off_the_chain_is_held_with_a_warning(tmp_path):
    """Held at its offset (its value at j = 0), as Pinocchio's reduced model holds it; on
    the chain it would follow j (tests/test_mimic.py)."""
    body = ('<link name="a"/><link name="b"/><link name="c"/>' + _joint() +
            '<joint name="m" type="prismatic"><parent link="a"/><child link="c"/>'
            '<axis xyz="1 0 0"/><mimic joint="j" offset="0.25"/></joint>')
    with pytest.warns(MimicWarning, match="'m', off the chain, mimics 'j', a coordinate of "
                                          "the chain: held at 0.25"):
        robot = symdyn.load_robot(_urdf(tmp_path, body), tip="b")
    assert robot.dof == 1 and not robot.has_mimic
    held = next(frame for frame in robot.frames if frame.name == "c")
    assert held.link == 0 and held.origin.xyz == (sympy.Rational(1, 4), 0, 0)


def test_triangle_inequality_in_a_urdf_warns_naming_the_link(tmp_path):
    body = ('<link name="a"/><link name="b"><inertial><mass value="1"/>'
            '<inertia ixx="0" iyy="0.35" izz="0" ixy="0" ixz="0" iyz="0"/></inertial></link>'
            + _joint())
    path = _urdf(tmp_path, body)
    with pytest.warns(InertiaWarning, match="link 'b'.*0.35 kg m"):
        symdyn.load_robot(path)
    with pytest.raises(RobotFileError, match="link 'b'"):
        symdyn.load_robot(path, strict=True)


def test_package_meshes_are_never_read():
    robot, _ = hostile()                          # its meshes are package:// paths
    assert robot.dof == 4


# --- command line ---------------------------------------------------------------------

def test_cli_options_reach_the_urdf_reader():
    runner = CliRunner()
    result = runner.invoke(main, ["eval", str(HOSTILE), "--tip", "tcp", "--lock",
                                  "finger_joint=0.3", "--q", "0.1,0.05,0.2,0.3", "--json"])
    assert result.exit_code == 0, result.output
    import json
    values = json.loads(result.stdout)
    robot = symdyn.load_robot(HOSTILE, tip="tcp", locked={"finger_joint": 0.3})
    np.testing.assert_allclose(values["g"], rnea(robot, [0.1, 0.05, 0.2, 0.3], np.zeros(4),
                                                 np.zeros(4), friction=False), rtol=1e-12)
    result = runner.invoke(main, ["eval", str(HOSTILE), "--tip", "tcp", "--lock", "finger_joint",
                                  "--q", "0,0,0,0"])
    assert result.exit_code == 2 and "JOINT=VALUE" in result.stderr
    result = runner.invoke(main, ["eval", "puma560", "--tip", "tcp", "--q", "0,0,0,0,0,0"])
    assert result.exit_code == 2 and "URDF files only" in result.stderr


def test_convert_writes_a_robot_file_that_reads_back(tmp_path):
    output = tmp_path / "panda_arm.yaml"
    result = CliRunner().invoke(main, ["convert", str(PANDA), "--tip", "panda_hand", "--name",
                                       "panda_arm", "-o", str(output)])
    assert result.exit_code == 0, result.output
    text = output.read_text()
    assert "origin:" in text and "axis:" in text and "convention" not in text
    robot = symdyn.load_robot(output)
    assert robot.links == panda()[0].links and robot.name == "panda_arm"


def test_latex_of_a_urdf_robot(tmp_path):
    output = tmp_path / "hostile.tex"
    result = CliRunner().invoke(main, ["latex", str(HOSTILE), "--tip", "tcp", "-o", str(output),
                                       "--what", "g,fk", "--budget", "10"])
    assert result.exit_code == 0, result.output
    text = output.read_text()
    assert "axis $a_i$" in text and "Tool frame" in text and r"\pi / 2" in text


def test_bench_of_a_urdf_robot(tmp_path):
    """A small arm with joints about y and a tilted axis (the bench's Pinocchio models turn
    every axis onto z for the C++ timer)."""
    body = ('<link name="a"/><link name="b"><inertial><mass value="2"/><origin xyz="0 0 0.3"/>'
            '<inertia ixx="0.02" iyy="0.02" izz="0.01" ixy="0" ixz="0" iyz="0"/></inertial></link>'
            '<link name="c"><inertial><mass value="1"/><origin xyz="0.2 0 0"/>'
            '<inertia ixx="0.01" iyy="0.02" izz="0.02" ixy="0" ixz="0" iyz="0"/></inertial></link>'
            '<joint name="j" type="revolute"><parent link="a"/><child link="b"/>'
            '<axis xyz="0 1 0"/></joint>'
            '<joint name="k" type="revolute"><parent link="b"/><child link="c"/>'
            '<origin xyz="0 0 0.5"/><axis xyz="0.6 0 0.8"/></joint>')
    result = CliRunner().invoke(main, ["bench", str(_urdf(tmp_path, body)), "--quick",
                                       "--batch", "10", "--json"])
    assert result.exit_code == 0, result.output
    import json
    report = json.loads(result.stdout)
    assert report["robot"] == "arm" and report["operation_counts"]["tau"]["total"] > 0
