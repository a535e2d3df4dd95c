"""``symdyn emit --no-coulomb``: a URDF's ``<dynamics friction>`` is Coulomb friction
F_c sign(dq) in tau, h and fd, which has no derivative at dq = 0, where point-to-point
trajectories start and end.  IPOPT on the CasADi fd of example-robot-data's xArm7 (friction
1 N m on every joint) stopped at its 3000-iteration limit; the same problem with the
Coulomb term left out solved in 5 iterations (``benchmarks/fresh_install_flows.py``).  The
option leaves it out and keeps the viscous term, checked here on the emitted CasADi
module's friction, fd and the model."""
from dataclasses import replace

import numpy as np
import pytest
import sympy

import symdyn
from fuzzing import assert_refused, run_cli

casadi = pytest.importorskip("casadi")

#: two revolute joints with viscous (damping) and Coulomb (friction) terms
URDF = """<?xml version="1.0"?>
<robot name="rubbing_arm">
  <link name="base"/>
  <joint name="shoulder" type="revolute">
    <parent link="base"/><child link="upper"/><origin xyz="0 0 0.1"/><axis xyz="0 1 0"/>
    <limit lower="-3" upper="3" effort="20" velocity="3"/>
    <dynamics damping="0.5" friction="0.25"/>
  </joint>
  <link name="upper">
    <inertial><origin xyz="0 0 0.2"/><mass value="1.5"/>
      <inertia ixx="0.02" iyy="0.02" izz="0.003" ixy="0" ixz="0" iyz="0"/></inertial>
  </link>
  <joint name="elbow" type="revolute">
    <parent link="upper"/><child link="fore"/><origin xyz="0 0 0.4"/><axis xyz="0 1 0"/>
    <limit lower="-3" upper="3" effort="10" velocity="3"/>
    <dynamics damping="0.2" friction="0.125"/>
  </joint>
  <link name="fore">
    <inertial><origin xyz="0 0 0.15"/><mass value="0.8"/>
      <inertia ixx="0.01" iyy="0.01" izz="0.002" ixy="0" ixz="0" iyz="0"/></inertial>
  </link>
</robot>
"""
VISCOUS, COULOMB = np.array([0.5, 0.2]), np.array([0.25, 0.125])


def _emit(tmp_path, *options):
    tmp_path.mkdir()
    (tmp_path / "arm.urdf").write_text(URDF)
    outcome = run_cli(["emit", "arm.urdf", "--target", "casadi", "-o", "out", *options],
                      tmp_path, allowed=("out",))
    assert outcome.exit_code == 0, outcome.stderr
    return symdyn.runtime.load(tmp_path / "out" / "rubbing_arm", backend="casadi")


def test_no_coulomb_keeps_the_viscous_term_only(tmp_path):
    kept = _emit(tmp_path / "kept")
    left_out = _emit(tmp_path / "left_out", "--no-coulomb")
    rng = np.random.default_rng(3)
    for _ in range(5):
        q, dq, tau = rng.uniform(-1, 1, (3, 2))
        np.testing.assert_allclose(kept.friction(dq), VISCOUS * dq + COULOMB * np.sign(dq),
                                   rtol=1e-14, atol=1e-15)
        np.testing.assert_allclose(left_out.friction(dq), VISCOUS * dq, rtol=1e-14,
                                   atol=1e-15)
        # fd = M^-1 (tau - h): the same bias but for the Coulomb term
        expected = kept.fd(q, dq, tau + COULOMB * np.sign(dq))
        np.testing.assert_allclose(left_out.fd(q, dq, tau), expected, rtol=1e-12)
    module = (tmp_path / "left_out" / "out" / "rubbing_arm" / "rubbing_arm_casadi.py")
    assert "casadi.sign(" not in module.read_text()


def test_the_model_without_coulomb():
    robot = symdyn.load_robot("puma560")                  # Corke's Coulomb and viscous terms
    assert robot.has_coulomb_friction
    smooth = robot.without_coulomb()
    assert not smooth.has_coulomb_friction and smooth.has_friction
    assert smooth.links == tuple(replace(link, coulomb=sympy.Integer(0))
                                 for link in robot.links)
    assert smooth.name == robot.name and smooth.gravity == robot.gravity


def test_no_coulomb_on_a_quadrotor_is_one_line(tmp_path):
    outcome = run_cli(["emit", "crazyflie_x", "--no-coulomb", "-o", "out"], tmp_path)
    assert_refused(outcome, codes=(2,), words=("--no-coulomb", "crazyflie_x", "quadrotor"))
