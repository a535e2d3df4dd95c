"""A URDF is read as a URDF whatever the file is called: ``arm.URDF``, ``arm.xml`` (ROS's
``robot_description`` saved to a file), no suffix at all.  Before, such a file given with
``--tip`` was refused with "--tip ... apply to URDF files only", and without options it was
parsed as YAML ("expected a mapping with keys name, ...").  A folder given with ``--tip``
said the same wrong thing instead of "a folder, not a file".  (Found by
``benchmarks/fresh_install_flows.py``, which runs these as a new user would.)"""
import shutil
import warnings
from pathlib import Path

import pytest

import symdyn
from fuzzing import assert_refused, run_cli
from symdyn.errors import RobotFileError
from symdyn.io.load import is_urdf_file, is_xml

HOSTILE = Path(__file__).parent / "data" / "urdf" / "hostile.urdf"
NAMES = ("arm.URDF", "arm.Urdf", "arm.xml", "arm", "robot_description.txt")


def _load(path, **options):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")                # the file's own inertia warnings
        return symdyn.load_robot(path, **options)


@pytest.mark.parametrize("name", NAMES)
def test_a_urdf_by_any_name_is_the_same_robot(tmp_path, name):
    copy = tmp_path / name
    shutil.copy(HOSTILE, copy)
    expected = _load(HOSTILE, tip="tcp", locked={"spin": 0.25})
    robot = _load(copy, tip="tcp", locked={"spin": 0.25})
    assert robot.link_joint_names == expected.link_joint_names
    assert robot.links == expected.links
    assert robot.name == expected.name and robot.source == str(copy)
    assert is_urdf_file(copy)
    assert _load(copy).links == _load(HOSTILE).links             # no options: not YAML


def test_a_urdf_after_a_byte_order_mark_or_blank_lines(tmp_path):
    text = HOSTILE.read_text()
    assert text.startswith("<?xml")
    without_declaration = text.split("\n", 1)[1]
    for prefix, body in (("\ufeff", text), ("\n  \n", without_declaration)):
        copy = tmp_path / "arm"
        copy.write_text(prefix + body, encoding="utf-8")
        assert _load(copy, tip="tcp").links == _load(HOSTILE, tip="tcp").links


@pytest.mark.parametrize("name", ["arm.xml", "arm.URDF"])
def test_a_missing_tip_in_a_urdf_by_another_name_names_the_link(tmp_path, name):
    shutil.copy(HOSTILE, tmp_path / name)
    outcome = run_cli(["derive", name, "--tip", "no_such_link", "--what", "g"], tmp_path)
    assert_refused(outcome, codes=(2,), words=("no_such_link", name, "is not a link"))


def test_a_folder_with_tip_says_folder(tmp_path):
    (tmp_path / "robots").mkdir()
    outcome = run_cli(["emit", "robots", "--tip", "tool0", "-o", "out"], tmp_path)
    assert_refused(outcome, codes=(2,), words=("robots", "a folder, not a file"))


def test_a_missing_yaml_file_with_tip_says_missing(tmp_path):
    outcome = run_cli(["emit", "arm.yaml", "--tip", "tool0", "-o", "out"], tmp_path)
    assert_refused(outcome, codes=(2,), words=("arm.yaml", "no such robot file"))


@pytest.mark.parametrize("name", ["arm.URDF", "arm.YAML", "arm.Yml"])
def test_a_missing_file_with_a_suffix_in_capitals_says_missing(tmp_path, name):
    """A robot file's suffix counts in any case: a missing ``arm.URDF`` is a missing file,
    not an unknown bundled robot."""
    outcome = run_cli(["derive", name, "--what", "g"], tmp_path)
    assert_refused(outcome, codes=(2,), words=(name, "no such robot file"))


def test_options_on_a_yaml_robot_are_still_refused():
    with pytest.raises(RobotFileError, match="apply to URDF files only"):
        symdyn.load_robot("puma560", tip="link6")


def test_what_counts_as_a_urdf_file(tmp_path):
    yaml_file = tmp_path / "arm"
    yaml_file.write_text("# an arm\nname: arm\n")
    assert not is_urdf_file(yaml_file)
    assert not is_urdf_file(tmp_path / "missing")
    assert not is_urdf_file(tmp_path)                               # a folder
    assert is_urdf_file(tmp_path / "missing.URDF")                  # by its name
    assert not is_urdf_file("puma560")
    assert is_xml("\ufeff \r\n<robot name='x'/>") and not is_xml("name: <x>")
