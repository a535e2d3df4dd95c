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


def _joint_and_link(joint, parent, child, height, effort, damping, friction, com, mass,
                    inertia):
    """A revolute joint about y with its viscous (damping) and Coulomb (friction) terms,
    and the link it carries (inertia: ixx = iyy, izz)."""
    side, axial = inertia
    return f"""
  <joint name="{joint}" type="revolute">
    <parent link="{parent}"/><child link="{child}"/><origin xyz="0 0 {height}"/><axis xyz="0 1 0"/>
    <limit lower="-3" upper="3" effort="{effort}" velocity="3"/>
    <dynamics damping="{damping}" friction="{friction}"/>
  </joint>
  <link name="{child}">
    <inertial><origin xyz="0 0 {com}"/><mass value="{mass}"/>
      <inertia ixx="{side}" iyy="{side}" izz="{axial}" ixy="0" ixz="0" iyz="0"/></inertial>
  </link>"""


#: two revolute joints with viscous (damping) and Coulomb (friction) terms
URDF = ("""<?xml version="1.0"?>
<robot name="rubbing_arm">
  <link name="base"/>"""
        + _joint_and_link("shoulder", "base", "upper", 0.1, 20, 0.5, 0.25, 0.2, 1.5,
                          (0.02, 0.003))
        + _joint_and_link("elbow", "upper", "fore", 0.4, 10, 0.2, 0.125, 0.15, 0.8,
                          (0.01, 0.002))
        + "\n</robot>\n")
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
