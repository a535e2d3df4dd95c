"""Whole kinematic trees read from URDF and YAML (symdyn.io.urdf_tree, symdyn.io.tree_file)
into TreeRobot, and their numeric models (symdyn.numeric.tree.tree_model_of) against
Pinocchio; numeric only, no derivation.

The robots of tests/tree_urdf_cases.py (Solo12, Go2, ANYmal, TALOS, G1, the Allegro hand,
TIAGo fixed and planar, two aerial manipulators) at 10 random states each (all frames'
Jacobians and drifts at 2 of them, the leaf bodies' frames at all); ``python
tests/tree_urdf_cases.py`` runs 100 states per robot.  Then what a URDF gives (chain or
tree), locked joints on trees against Pinocchio's reduced model, YAML tree files (a 2-leg
planar walker, tests/data/walker2.yaml) with values worked out by hand and round trips, and
bad inputs, each one error naming the file, the link and the key.
"""
from pathlib import Path

import numpy as np
import pytest
import yaml
from click.testing import CliRunner

import symdyn
import tree_urdf_cases
import urdf_chains
from symdyn.cli import main
from symdyn.errors import RobotFileError, SymdynError
from symdyn.io.robot_writer import tree_to_yaml
from symdyn.io.tree_file import tree_from_document
from symdyn.model.robot import Robot
from symdyn.model.tree import TreeRobot
from symdyn.numeric import tree
from symdyn.numeric.tree import tree_model_of

pin = pytest.importorskip("pinocchio")

FOLDER = urdf_chains.robots_folder()
DATA = Path(__file__).parent / "data"
WALKER = DATA / "walker2.yaml"
needs_robots = pytest.mark.skipif(FOLDER is None, reason="example-robot-data not installed")
pytestmark = pytest.mark.filterwarnings("ignore::symdyn.errors.InertiaWarning")

#: movable joints of each case (the issue's counts: TALOS reduced 32, G1 29, Allegro 16,
#: TIAGo 48), and whether it floats
JOINTS = {"solo12": 12, "go2": 12, "anymal": 12, "talos_reduced": 32, "g1": 29,
          "allegro": 16, "tiago": 48, "tiago_planar": 51, "hextilt_flying_arm_5": 5,
          "borinot_flying_arm_2": 2}


@needs_robots
@pytest.mark.parametrize("case", tree_urdf_cases.CASES, ids=lambda case: case.name)
def test_urdf_trees_against_pinocchio(case):
    result = tree_urdf_cases.compare(case, FOLDER, states=10, frame_states=2)
    floating = case.base == "floating"
    assert result["nv"] == JOINTS[case.name] + (6 if floating else 0)
    assert result["nq"] == result["nv"] + (1 if floating else 0)
    failed = {what: error for what, error in result["worst"].items()
              if not error <= tree_urdf_cases.TOLERANCE}
    assert not failed, failed


@needs_robots
def test_the_file_as_written_differs_only_by_the_exactness_rule():
    """The Allegro hand writes rpy 1.5707963259 (9e-10 from pi/2), which symdyn makes
    exactly pi/2: against the file as written Pinocchio differs by that, no more."""
    case = next(c for c in tree_urdf_cases.CASES if c.name == "allegro")
    worst = max(tree_urdf_cases.compare(case, FOLDER, states=2, frame_states=1,
                                        exact=False)["worst"].values())
    assert 1e-12 < worst < 5e-9


@needs_robots
def test_a_chain_on_a_floating_base_against_pinocchio():
    path = FOLDER / "ur_description/urdf/ur5_robot.urdf"
    case = tree_urdf_cases.TreeCase("ur5_floating", str(path.relative_to(FOLDER)), "floating")
    result = tree_urdf_cases.compare(case, FOLDER, states=3)
    assert (result["nq"], result["nv"]) == (13, 12)
    assert max(result["worst"].values()) <= tree_urdf_cases.TOLERANCE


# -- what a URDF gives -------------------------------------------------------------------
@needs_robots
def test_chains_stay_manipulators_and_trees_become_trees():
    ur5 = FOLDER / "ur_description/urdf/ur5_robot.urdf"
    tiago = FOLDER / "tiago_description/robots/tiago.urdf"
    assert isinstance(symdyn.load_robot(ur5), Robot)                    # a chain: as today
    robot = symdyn.load_robot(ur5, floating=True)
    assert isinstance(robot, TreeRobot) and robot.is_chain and robot.floating
    assert isinstance(symdyn.load_robot(tiago, tip="arm_tool_link"), Robot)   # --tip cuts
    robot = symdyn.load_robot(tiago)
    assert isinstance(robot, TreeRobot) and robot.kind == "tree" and not robot.floating
    assert robot.base_name == "base_footprint" and not robot.is_chain
    cut = symdyn.load_robot(tiago, tip="arm_tool_link", planar=True)
    assert isinstance(cut, TreeRobot) and cut.is_chain and cut.dof == 3 + 7 + 1
    assert cut.joint_names[:3] == ("base_x", "base_y", "base_yaw")


def test_a_gripper_mimic_joint_follows_its_locked_joint():
    panda = DATA / "urdf/panda.urdf"
    robot = symdyn.load_robot(panda, locked={"panda_finger_joint1": 0.02})
    assert isinstance(robot, Robot) and robot.dof == 7                  # the fingers locked
    with pytest.raises(RobotFileError, match="mimics 'panda_finger_joint1'.*--tip"):
        symdyn.load_robot(panda)


@needs_robots
def test_locked_joints_of_a_tree_against_pinocchios_reduced_model():
    """Solo12 with its front-left leg locked (a whole subtree folded into the base) and
    one joint of the hind-right leg: Pinocchio's buildReducedModel at the same values."""
    path = FOLDER / "solo_description/robots/solo12.urdf"
    locked = {"FL_HAA": 0.3, "FL_HFE": -0.7, "FL_KFE": 1.2, "HR_KFE": -0.5}
    robot = symdyn.load_robot(path, floating=True, locked=locked)
    model = tree_model_of(robot)
    assert robot.dof == 8 and "FL_FOOT" in robot.frame_names
    assert robot.frames[robot.frame_names.index("FL_FOOT")].link == 0    # on the base body
    full = pin.buildModelFromUrdf(str(path), pin.JointModelFreeFlyer())
    reference = pin.neutral(full)
    for joint_name, value in locked.items():
        reference[full.idx_qs[full.getJointId(joint_name)]] = value
    reduced = pin.buildReducedModel(full, [full.getJointId(n) for n in locked], reference)
    data = reduced.createData()
    assert list(reduced.names)[1:] == [body.name for body in model.bodies]
    rng = np.random.default_rng(4)
    for _ in range(5):
        q, v, a, _ = tree_urdf_cases.random_state(rng, model)
        for ours, theirs in ((tree.rnea(model, q, v, a), pin.rnea(reduced, data, q, v, a)),
                             (tree.crba(model, q), pin.crba(reduced, data, q))):
            theirs = np.triu(theirs) + np.triu(theirs, 1).T if theirs.ndim == 2 else theirs
            assert tree_urdf_cases.relative_error(ours, theirs) <= 1e-12
        pin.framesForwardKinematics(reduced, data, q)
        for (rotation, translation), frame in zip(tree.frame_placements(model, q),
                                                  model.frames):
            expected = data.oMf[reduced.getFrameId(frame.name, pin.BODY)]
            assert tree_urdf_cases.relative_error(
                np.hstack([rotation, translation[:, None]]), expected.homogeneous[:3]) <= 1e-12


_LINK = '<link name="{0}"><inertial><mass value="1"/><inertia ixx="0.1" iyy="0.1" izz="0.1"/>' \
        '</inertial></link>'


def _joint(name, parent, child, kind="revolute", extra=""):
    return (f'<joint name="{name}" type="{kind}"><parent link="{parent}"/><child link="{child}"/>'
            f'<axis xyz="0 0 1"/>{extra}</joint>')


def _fork(tmp_path, extra_joint="", kind="revolute"):
    """A base with two one-joint branches a, b (a tree), and c on a (through
    ``extra_joint``), in a file of its own."""
    links = ("base", "a", "b", "c") if extra_joint else ("base", "a", "b")
    body = ("".join(_LINK.format(n) for n in links)
            + _joint("ja", "base", "a", kind) + _joint("jb", "base", "b") + extra_joint)
    path = tmp_path / f"fork{len(list(tmp_path.iterdir()))}.urdf"
    path.write_text(f'<robot name="fork">{body}</robot>')
    return path


def test_urdf_tree_errors(tmp_path):
    mimic = _joint("jc", "a", "c", extra='<mimic joint="ja" multiplier="2"/>')
    cases = [
        (_fork(tmp_path, mimic), {}, "joint 'jc' mimics 'ja'"),
        (_fork(tmp_path, _joint("jc", "a", "c", "floating")), {"floating": True},
         "joint 'jc' is floating"),
        (_fork(tmp_path, _joint("jc", "a", "c", "planar")), {}, "joint 'jc' is planar"),
        (_fork(tmp_path), {"floating": True, "planar": True}, "floating or planar, not both"),
        (_fork(tmp_path), {"locked": {"nope": 1}}, "cannot lock joint 'nope'"),
    ]
    for path, options, words in cases:
        with pytest.raises(RobotFileError) as caught:
            symdyn.load_robot(path, **options)
        assert words in str(caught.value) and str(path) in str(caught.value), caught.value
    robot = symdyn.load_robot(_fork(tmp_path, mimic), locked={"ja": 0.25})
    assert isinstance(robot, Robot) and robot.dof == 1                   # jb alone: a chain
    robot = symdyn.load_robot(_fork(tmp_path, mimic), locked={"ja": 0.25}, floating=True)
    assert robot.joint_names == ("jb",) and robot.frame_names == ("base", "a", "c", "b")


def test_commands_refuse_a_tree_with_one_line():
    result = CliRunner().invoke(main, ["derive", str(WALKER)])
    assert result.exit_code != 0 and "not available for a tree" in result.output
    assert len(result.output.strip().splitlines()) == 1
    result = CliRunner().invoke(main, ["convert", str(WALKER)])
    assert result.exit_code == 0 and "kind: tree" in result.output


# -- YAML tree files -------------------------------------------------------------------
def test_the_walker_file_by_hand():
    robot = symdyn.load_robot(WALKER)
    assert isinstance(robot, TreeRobot) and robot.parents == (-1, 0, 1, 2, 3, 2, 5)
    assert robot.joint_names == ("torso_x", "torso_z", "torso_pitch", "left_hip",
                                 "left_knee", "right_hip", "right_knee")
    assert robot.link_names[2] == "torso" and robot.nq == robot.nv == 7
    model = tree_model_of(robot)
    q = np.zeros(7)
    mass_matrix = tree.crba(model, q)
    # x and z move all 14 kg; pitch about y moves a point at height z by (z w, 0, 0), so
    # M[x, pitch] = sum m z_com = 10 (0.2) + 2 (1.5 (-0.2) + 0.5 (-0.6)) = 0.8
    assert mass_matrix[0, 0] == pytest.approx(14, rel=1e-14)
    assert mass_matrix[1, 1] == pytest.approx(14, rel=1e-14)
    assert mass_matrix[0, 2] == pytest.approx(0.8, rel=1e-14)
    assert mass_matrix[0, 1] == 0 and mass_matrix[3, 5] == 0              # the legs apart
    assert tree.gravity(model, q) == pytest.approx([0, 14 * 9.81, 0, 0, 0, 0, 0], abs=1e-12)
    feet = dict(zip([f.name for f in model.frames], tree.frame_placements(model, q)))
    assert feet["left_foot"][1] == pytest.approx([0, 0.1, -0.8], abs=1e-15)
    assert feet["right_foot"][1] == pytest.approx([0, -0.1, -0.8], abs=1e-15)


FLOATING_WALKER = """
name: floating_walker
base: floating
base_body: {name: torso, mass: 10, com: [0, 0, 0.2], inertia: {xx: 0.3, yy: 0.3, zz: 0.1}}
frames:
  - {name: foot, link: knee, xyz: [0, 0, -0.4]}
links:
  - {name: hip, parent: base, joint: revolute, origin: {xyz: [0, 0.1, 0]}, axis: [0, 1, 0],
     mass: 1.5, com: [0, 0, -0.2], inertia: {xx: 0.02, yy: 0.02, zz: 0.002}}
  - {name: knee, parent: hip, joint: revolute, origin: {xyz: [0, 0, -0.4]}, axis: [0, 1, 0],
     mass: 0.5, com: [0, 0, -0.2], inertia: {xx: 0.01, yy: 0.01, zz: 0.001}}
  - {name: other_hip, joint: revolute, origin: {xyz: [0, -0.1, 0]}, axis: [0, 1, 0],
     mass: 1.5, com: [0, 0, -0.2], inertia: {xx: 0.02, yy: 0.02, zz: 0.002}}
"""


def test_a_floating_tree_file():
    robot = tree_from_document(yaml.safe_load(FLOATING_WALKER), "walker.yaml")
    assert robot.floating and robot.parents == (-1, 0, -1) and (robot.nq, robot.nv) == (10, 9)
    model = tree_model_of(robot)
    q = model.neutral()
    mass_matrix = tree.crba(model, q)
    assert mass_matrix[:3, :3] == pytest.approx(13.5 * np.eye(3), rel=1e-14)
    assert tree.gravity(model, q)[:3] == pytest.approx([0, 0, 13.5 * 9.81], rel=1e-14)
    assert tree.center_of_mass(model, q) == pytest.approx(
        [0, 0.5 * 0.1 / 13.5, (10 * 0.2 - 1.5 * 0.2 * 2 - 0.5 * 0.6) / 13.5], abs=1e-15)


@pytest.mark.parametrize("text", [WALKER.read_text(), FLOATING_WALKER])
def test_tree_files_round_trip(text):
    robot = tree_from_document(yaml.safe_load(text), "tree.yaml")
    again = tree_from_document(yaml.safe_load(tree_to_yaml(robot)), "again.yaml")
    assert again == robot and again.hash() == robot.hash()


@needs_robots
def test_urdf_trees_round_trip_through_yaml(tmp_path):
    path = FOLDER / "talos_data/robots/talos_reduced.urdf"
    robot = symdyn.load_robot(path, floating=True)
    written = tmp_path / "talos.yaml"
    written.write_text(tree_to_yaml(robot))
    assert symdyn.load_robot(written) == robot


def test_a_chain_written_with_parents_is_a_manipulator():
    document = yaml.safe_load(WALKER.read_text())
    document["links"] = document["links"][:5]                   # x, z, pitch, left leg
    document["frames"] = document["frames"][:2]
    robot = tree_from_document(document, "chain.yaml")
    assert robot.is_chain
    from symdyn.io.tree_file import robot_or_tree_from_document
    manipulator = robot_or_tree_from_document(document, "chain.yaml")
    assert isinstance(manipulator, Robot) and manipulator.links == robot.links


def _bad(tmp_path, change) -> Path:
    document = yaml.safe_load(WALKER.read_text())
    change(document)
    path = tmp_path / "bad_walker.yaml"
    path.write_text(yaml.safe_dump(document))
    return path


def _set(link, key, value):
    def change(document):
        document["links"][link - 1][key] = value
    return change


@pytest.mark.parametrize("change, link, key, words", [
    (_set(2, "parent", "torso_q"), 2, "parent", "no link named 'torso_q'"),
    (_set(3, "parent", "torso_pitch"), 3, "parent", "is its own parent"),
    (_set(1, "parent", "torso_z"), 1, "parent", "cycle (torso_x -> torso_z -> torso_x)"),
    (_set(4, "parent", "right_hip"), 4, "parent", "listed after this link"),
    (_set(4, "parent", 3), 4, "parent", "expected the name of a link"),
    (_set(5, "name", "left_hip"), 5, "name", "'left_hip' is taken"),
    (lambda d: d.update(base="floating"), None, "base_body", "floating base needs"),
    (lambda d: d.update(base={"xyz": [0, 0, 1]}), None, "base", "a tree's base is"),
    (lambda d: d.update(base="floating", base_body={"com": [0, 0, 0]}), None,
     "base_body.mass", "the floating base's mass"),
    (lambda d: d.update(base="floating", base_body={"mass": -1}), None, "base_body.mass",
     "positive mass"),
    (lambda d: d.update(base_body={"mass": 1}), None, "base_body", "only a name"),
    (lambda d: d["frames"].append({"name": "x", "link": "nowhere"}), None, "frames[3].link",
     "expected a link name"),
    (_set(3, "alpha", 0), 3, "alpha", "no DH parameters"),
])
def test_bad_tree_files(tmp_path, change, link, key, words):
    path = _bad(tmp_path, change)
    with pytest.raises(RobotFileError) as caught:
        symdyn.load_robot(path)
    error = caught.value
    assert words in str(error), str(error)
    assert error.path == str(path) and error.link == link and error.key == key, str(error)


def test_tree_model_of_refuses_what_it_cannot_carry():
    document = yaml.safe_load(WALKER.read_text())
    document["links"][3]["motor"] = {"inertia": 0.001, "gear_ratio": 10}
    with pytest.raises(SymdynError, match="left_hip.*armature"):
        tree_model_of(tree_from_document(document, "motor.yaml"))
    document = yaml.safe_load(WALKER.read_text())
    document["links"][2]["mass"] = "m_torso"
    with pytest.raises(SymdynError, match="free parameters.*m_torso"):
        tree_model_of(tree_from_document(document, "symbolic.yaml"))
