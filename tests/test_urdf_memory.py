"""The URDF reader's per-file memory (``io/urdf.py``, ``_Tree.memory``): a file read for
several tips works out each placement, origin and merged body once, and gives every tip
the robot a fresh read gives; two files that differ in one number never share a result."""
from __future__ import annotations

import warnings

import pytest

from symdyn.errors import RobotFileError
from symdyn.io import urdf

TEMPLATE = """<robot name="memo">
  <link name="root"/>
  <link name="upper"><inertial><mass value="2"/><origin xyz="0 0 0.1"/>
    <inertia ixx="0.02" iyy="0.02" izz="0.01" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <link name="hand"><inertial><mass value="0.5"/>
    <inertia ixx="0.001" iyy="0.001" izz="0.001" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <link name="camera"><inertial><mass value="{camera_mass}"/><origin xyz="0.01 0 0" rpy="0.3 0 0"/>
    <inertia ixx="{camera_ixx}" iyy="0.002" izz="0.002" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <link name="finger"><inertial><mass value="0.1"/>
    <inertia ixx="0.0001" iyy="0.0001" izz="0.0001" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <joint name="shoulder" type="revolute"><parent link="root"/><child link="upper"/>
    <axis xyz="0 0 1"/></joint>
  <joint name="wrist" type="revolute"><parent link="upper"/><child link="hand"/>
    <origin xyz="0 0 0.3" rpy="0 0.2 0"/><axis xyz="0 1 0"/></joint>
  <joint name="mount" type="fixed"><parent link="upper"/><child link="camera"/>
    <origin xyz="{camera_x} 0 0.2" rpy="0.1 0 0"/></joint>
  <joint name="grip" type="prismatic"><parent link="upper"/><child link="finger"/>
    <origin xyz="0 0.05 0.3"/><axis xyz="0 1 0"/></joint>
</robot>"""


def _text(camera_mass="0.3", camera_ixx="0.002", camera_x="0.05"):
    return TEMPLATE.format(camera_mass=camera_mass, camera_ixx=camera_ixx, camera_x=camera_x)


def _fresh(text, tip, **options):
    """The robot of a read whose file was never read before (no memory of it)."""
    urdf._read_document.cache_clear()
    return urdf.robot_from_urdf(text, tip=tip, **options)


@pytest.mark.parametrize("options", [{}, {"locked": {"grip": 0.02}}])
def test_every_tip_of_a_remembered_file_is_the_fresh_read(options):
    texts = [_text(), _text(camera_mass="0.4"), _text(camera_x="0.06")]
    expected = {(index, tip): _fresh(text, tip, **options)
                for index, text in enumerate(texts) for tip in ("hand", "finger")}
    urdf._read_document.cache_clear()
    for _ in range(2):                  # the second round reads every file from memory
        for index, text in enumerate(texts):
            for tip in ("finger", "hand"):
                robot = urdf.robot_from_urdf(text, tip=tip, **options)
                assert robot == expected[index, tip], (index, tip)
                assert robot.frames == expected[index, tip].frames
    assert expected[0, "hand"] != expected[1, "hand"] != expected[2, "hand"]
    assert urdf._read_document(texts[0], "<memory>")[1].memory    # remembered, per file


def test_a_bad_tensor_is_refused_naming_its_file_and_link_on_every_tip():
    text = _text(camera_ixx="-0.5")
    urdf._read_document.cache_clear()
    for tip in ("hand", "finger", "hand"):
        with warnings.catch_warnings(), pytest.raises(RobotFileError) as error:
            warnings.simplefilter("ignore")
            urdf.robot_from_urdf(text, label="arm.urdf", tip=tip)
        assert "arm.urdf" in str(error.value) and "link 'camera'" in str(error.value)
    good = urdf.robot_from_urdf(_text(), label="arm.urdf", tip="hand")   # same label
    assert good == _fresh(_text(), "hand")


def test_one_file_read_with_other_locked_values_is_the_fresh_read():
    """The memory's keys hold the locked values: a joint locked at 0.02, then at 0 (off the
    chain, by default), then at -0.0 places the finger three times."""
    text = _text()
    choices = [{"grip": 0.02}, {}, {"grip": -0.0}, {"grip": 0.02}]
    expected = [_fresh(text, "hand", locked=locked) for locked in choices]
    urdf._read_document.cache_clear()
    for locked, robot in zip(choices, expected):
        assert urdf.robot_from_urdf(text, tip="hand", locked=locked) == robot, locked
    assert expected[0] != expected[1]
