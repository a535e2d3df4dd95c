"""tests/tree_emitted_cases.py (the emitted code of whole URDF trees against Pinocchio's
model of the same file) run on one small tree, so that the script cannot rot: a floating
torso with two legs written as a URDF (a tilted hip, a continuous knee that Pinocchio reads
as (cos, sin), a prismatic ankle, joint damping and Coulomb friction, fixed foot links
folded in, named as Allegro's links are, `left_foot.0`), emitted as a user would, loaded in C and compared at 20 random states; and
the comparison must see a wrong model (one mass changed in Pinocchio's)."""
import numpy as np
import pytest

from tree_emitted_cases import (FUNCTIONS, PinocchioOfFile, TreeCase, check_robot,
                                compare_module, failures)

pytest.importorskip("pinocchio")

LEG = """
  <link name="{side}_thigh">
    <inertial><origin xyz="0 0 -0.15" rpy="0 0 0"/><mass value="1.5"/>
      <inertia ixx="0.02" iyy="0.021" izz="0.003" ixy="0.001" ixz="0" iyz="0.0005"/>
    </inertial>
  </link>
  <joint name="{side}_hip" type="revolute">
    <parent link="torso"/><child link="{side}_thigh"/>
    <origin xyz="0.05 {y} -0.05" rpy="0.1 0 0"/><axis xyz="0 1 0"/>
    <limit lower="-1.5" upper="1.5" effort="10" velocity="10"/>
    <dynamics damping="0.1" friction="0.05"/>
  </joint>
  <link name="{side}_shank">
    <inertial><origin xyz="0 0.01 -0.2" rpy="0 0 0"/><mass value="0.8"/>
      <inertia ixx="0.01" iyy="0.011" izz="0.001" ixy="0" ixz="0.0002" iyz="0"/>
    </inertial>
  </link>
  <joint name="{side}_knee" type="continuous">
    <parent link="{side}_thigh"/><child link="{side}_shank"/>
    <origin xyz="0 0 -0.3" rpy="0 0 0"/><axis xyz="0 1 0"/>
    <dynamics damping="0.2"/>
  </joint>
  <link name="{side}_ankle">
    <inertial><origin xyz="0 0 -0.02" rpy="0 0 0"/><mass value="0.3"/>
      <inertia ixx="0.001" iyy="0.001" izz="0.0005" ixy="0" ixz="0" iyz="0"/>
    </inertial>
  </link>
  <joint name="{side}_slide" type="prismatic">
    <parent link="{side}_shank"/><child link="{side}_ankle"/>
    <origin xyz="0 0 -0.4" rpy="0 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-0.05" upper="0.05" effort="100" velocity="1"/>
  </joint>
  <link name="{side}_foot.0"/>
  <joint name="{side}_foot_fixed" type="fixed">
    <parent link="{side}_ankle"/><child link="{side}_foot.0"/>
    <origin xyz="0 0 -0.05" rpy="0 0 0"/>
  </joint>
"""

URDF = f"""<?xml version="1.0"?>
<robot name="walker">
  <link name="torso">
    <inertial><origin xyz="0 0 0.1" rpy="0 0 0"/><mass value="8"/>
      <inertia ixx="0.2" iyy="0.25" izz="0.1" ixy="0.01" ixz="0" iyz="0"/>
    </inertial>
  </link>
{LEG.format(side="left", y=0.1)}{LEG.format(side="right", y=-0.1)}
</robot>
"""


@pytest.fixture(scope="module")
def walker(tmp_path_factory):
    """(case, folder of its URDF, check_robot's result): the walker emitted once, C only."""
    folder = tmp_path_factory.mktemp("walker")
    (folder / "walker.urdf").write_text(URDF)
    case = TreeCase("walker", "walker.urdf", "floating")
    return case, folder, check_robot(case, folder, folder / "generated", states=20,
                                     backends=("c",), identity_states=3)


def test_the_emitted_walker_matches_pinocchio_s_model_of_its_urdf(walker):
    _, _, result = walker
    emitted = result["emitted"]
    assert (emitted.robot.nq, emitted.robot.nv, emitted.bodies) == (13, 12, 7)
    assert failures(result) == []
    errors = result["errors"]["c"]
    assert set(FUNCTIONS) <= set(errors)
    assert errors["fd"] <= 1e-12 and errors["M not positive definite"] == 0
    assert emitted.lines_of_c > 0 and emitted.operations["tau"] > 0
    assert {"read", "optimise", "compile + load C", "first call C"} <= set(emitted.seconds)
    module = emitted.modules["c"]
    q = np.zeros(emitted.robot.nq)
    q[6] = 1.0
    assert {"left_foot.0", "right_foot.0"} <= set(module.fk(q))
    assert set(module.jacobian_local(q)) == set(module.drift_world(q, np.zeros(12)))


def test_the_comparison_sees_a_wrong_mass(walker):
    case, folder, result = walker
    reference = PinocchioOfFile(case, folder, result["emitted"].robot)
    shank = reference.model.getJointId("left_knee")
    reference.model.inertias[shank].mass *= 1.001
    reference.data = reference.model.createData()
    from symdyn.checks.tree import random_tree_states
    states = random_tree_states(result["emitted"].robot, 3, seed=1)
    worst = compare_module(result["emitted"].modules["c"], reference, states)
    assert worst["M"] > 1e-6 and worst["tau"] > 1e-6 and worst["com"] > 1e-6
    assert worst["fk"] < 1e-12                  # the kinematics do not see a mass
    assert np.isfinite(worst["cond(M)"])
