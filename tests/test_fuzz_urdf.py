"""URDF files as careless or hostile users bring them (docs/DESIGN.md, "What symdyn
promises on bad input"): each is read or refused with a RobotFileError naming the file,
and from the CLI with exit 2 and one line, within the time bound."""
from __future__ import annotations

import math
import random
from pathlib import Path

import pytest

import symdyn
from fuzzing import assert_refused, run_cli, time_bound
from symdyn.errors import RobotFileError

DATA = Path(__file__).resolve().parent / "data" / "urdf"
UR5 = (DATA / "ur5_robot.urdf").read_text()

LINK = ('<link name="{name}"><inertial><origin xyz="0 0 0" rpy="0 0 0"/><mass value="{mass}"/>'
        '<inertia ixx="0.1" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.1"/></inertial></link>')
JOINT = ('<joint name="j1" type="revolute"><parent link="base"/><child link="arm"/>'
         '<origin xyz="{xyz}" rpy="0 0 0"/><axis xyz="{axis}"/>'
         '<limit lower="-1" upper="1" effort="1" velocity="1"/></joint>')


def robot(mass="1.0", xyz="0 0 0.1", axis="0 0 1", extra=""):
    return (f'<robot name="arm">{LINK.format(name="base", mass="1.0")}'
            f'{LINK.format(name="arm", mass=mass)}{JOINT.format(xyz=xyz, axis=axis)}'
            f'{extra}</robot>')


CASES = {
    "not XML": "this is not xml <<<",
    "empty": "",
    "no robot element": "<html></html>",
    "entity bomb": ('<?xml version="1.0"?><!DOCTYPE r [<!ENTITY a "aaaaaaaaaa">'
                    '<!ENTITY b "&a;&a;&a;&a;&a;&a;&a;&a;&a;&a;">'
                    '<!ENTITY c "&b;&b;&b;&b;&b;&b;&b;&b;&b;&b;">]><robot name="x">&c;</robot>'),
    "external entity": ('<?xml version="1.0"?><!DOCTYPE r [<!ENTITY e SYSTEM '
                        '"file:///etc/passwd">]><robot name="x">&e;</robot>'),
    "nan mass": robot(mass="nan"),
    "inf mass": robot(mass="inf"),
    "negative mass": robot(mass="-1"),
    "mass 1e999": robot(mass="1e999"),
    "words in xyz": robot(xyz="a b c"),
    "two numbers in xyz": robot(xyz="0 0"),
    "zero axis": robot(axis="0 0 0"),
    "nan axis": robot(axis="nan 0 1"),
    "cycle": robot(extra='<joint name="j2" type="fixed"><parent link="arm"/>'
                         '<child link="base"/></joint>'),
    "unknown joint type": robot().replace('type="revolute"', 'type="spherical"'),
    "missing child": robot().replace('<child link="arm"/>', ''),
    "child that is no link": robot().replace('<child link="arm"/>', '<child link="nowhere"/>'),
    "mimic on the chain": robot().replace('</joint>', '<mimic joint="j0"/></joint>', 1),
    "external DTD": ('<?xml version="1.0"?><!DOCTYPE robot SYSTEM "e.dtd">'
                     + robot(mass="1&x;")),
    "undefined entity in a name": robot().replace('<child link="arm"/>',
                                                  '<child link="arm&y;"/>'),
    "undefined entity in a number": robot(mass="1&x;"),
}


def _cycle_off_the_root():
    """base -> arm (the chain), and a -> b -> a hung nowhere: every link is some joint's
    child but base, so there is one root, and the cycle is not reached from it."""
    return robot(extra=LINK.format(name="a", mass="1") + LINK.format(name="b", mass="1")
                 + '<joint name="ab" type="revolute"><parent link="a"/><child link="b"/>'
                 '<axis xyz="0 0 1"/></joint><joint name="ba" type="revolute"><parent '
                 'link="b"/><child link="a"/><axis xyz="0 0 1"/></joint>')


def _long_chain(count, kind):
    """``count`` joints of ``kind`` in a row; the links of a long one bare (10,000 joints
    stay under the 1 MB file bound, as the 851 KB file of the probe did), of a short one
    with a mass of 1 kg."""
    body = "<inertial><mass value=\"1\"/></inertial>" if count < 1000 else ""
    links = "".join(f'<link name="l{i}">{body}</link>' for i in range(count + 1))
    joints = "".join(f'<joint name="j{i}" type="{kind}"><parent link="l{i}"/><child '
                     f'link="l{i + 1}"/></joint>' for i in range(count))
    return f'<robot name="long">{links}{joints}</robot>'


@pytest.mark.parametrize("options, words", [
    ({"tip": "a"}, ["cycle", "a -> b"]), ({"base": "a"}, ["cycle"]), ({}, ["cycle"])])
def test_a_joint_cycle_off_the_root_is_refused_not_followed(tmp_path, options, words):
    path = tmp_path / "cycle.urdf"
    path.write_text(_cycle_off_the_root())
    with time_bound(10):
        with pytest.raises(RobotFileError) as caught:
            symdyn.load_robot(path, **options)
    assert all(word in str(caught.value) for word in words), str(caught.value)
    flags = [f"--{key}={value}" for key, value in options.items()]
    assert_refused(run_cli(["derive", path, "--what", "g", *flags], tmp_path), codes=(2,),
                   words=["cycle"])


@pytest.mark.parametrize("count, kind", [(8000, "revolute"), (9000, "fixed")])
def test_huge_urdfs_are_refused_before_the_work(tmp_path, count, kind):
    """The link bound is checked before any link is read or any joint merged: an
    8,000-joint chain (it ran over a minute) and 9,000 fixed joints (a RecursionError)
    are one line, at once."""
    path = tmp_path / "long.urdf"
    path.write_text(_long_chain(count, kind))
    with time_bound(10):
        with pytest.raises(RobotFileError, match="at most 1000 links"):
            symdyn.load_robot(path, tip=f"l{count}")


def test_a_deep_urdf_within_the_bound_is_read_without_recursion(tmp_path):
    """900 fixed joints below the chain's last link: placed with a stack, not recursion."""
    text = _long_chain(900, "fixed").replace('type="fixed"', 'type="revolute"', 1)
    path = tmp_path / "deep.urdf"
    path.write_text(text)
    with time_bound(60):
        model = symdyn.load_robot(path, tip="l1")
    assert model.dof == 1 and float(model.links[0].mass) == 900


@pytest.mark.parametrize("case", list(CASES))
def test_hostile_urdf(case, tmp_path):
    path = tmp_path / "robot.urdf"
    path.write_text(CASES[case], encoding="utf-8")
    with time_bound():
        with pytest.raises(RobotFileError) as caught:
            symdyn.load_robot(path)
    assert str(path) in str(caught.value) and "\n" not in str(caught.value)
    outcome = run_cli(["derive", path, "--what", "g"], tmp_path)
    assert_refused(outcome, codes=(2,), words=[str(path)])


def test_a_huge_robot_name_becomes_a_model_name(tmp_path):
    path = tmp_path / "robot.urdf"
    path.write_text(robot().replace('name="arm">', 'name="Arm-' + "a" * 100_000 + '">', 1))
    with time_bound():
        model = symdyn.load_robot(path)
    assert model.name == "arm_" + "a" * 60


def _mutations(text: str, count: int, seed: int):
    generator = random.Random(seed)
    data = text.encode()
    hostile = [b"<", b">", b'"', b"&amp;", b"nan", b"1e999", b"-", b"\x00", b"\xff",
               b"<!ENTITY", b"</robot>"]
    for _ in range(count):
        mutant = bytearray(data)
        for _ in range(generator.randint(1, 4)):
            choice = generator.random()
            position = generator.randrange(len(mutant))
            if choice < 0.4:
                mutant[position] = generator.randrange(256)
            elif choice < 0.7:
                mutant[position:position] = generator.choice(hostile)
            else:
                del mutant[position:position + generator.randint(1, 200)]
        yield bytes(mutant)


def test_mutated_urdf_files(tmp_path):
    """60 mutations of example-robot-data's UR5: each loads (with finite values) or is
    refused naming the file; every 6th also through the CLI."""
    refused = 0
    for index, data in enumerate(_mutations(UR5, 60, seed=17)):
        path = tmp_path / f"mutant{index}.urdf"
        path.write_bytes(data)
        try:
            with time_bound():
                model = symdyn.load_robot(path)
        except RobotFileError as error:
            refused += 1
            assert str(path) in str(error) and "\n" not in str(error), str(error)
            if index % 6 == 0:
                outcome = run_cli(["derive", path, "--what", "g"], tmp_path)
                assert_refused(outcome, codes=(2,), words=[str(path)])
            continue
        for link in model.links:
            for value in (link.mass, *link.com, *link.inertia):
                if not value.free_symbols:
                    assert math.isfinite(float(value))
    assert refused > 20
