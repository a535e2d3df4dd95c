"""The trajectory optimisation examples, run small: IPOPT on the CasADi model solves them,
the optimal inputs respect the bounds, and the generated C module, simulating them on a
finer step, reaches the goal."""
import importlib.util
import sys
from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("casadi")

EXAMPLES = Path(__file__).resolve().parent.parent / "examples"


def example(name):
    if str(EXAMPLES) not in sys.path:        # the examples import trajopt_common beside them
        sys.path.insert(0, str(EXAMPLES))
    specification = importlib.util.spec_from_file_location(f"example_{name}",
                                                           EXAMPLES / f"{name}.py")
    module = importlib.util.module_from_spec(specification)
    specification.loader.exec_module(module)
    return module


def test_arm_point_to_point_within_limits_reaches_the_goal(tmp_path):
    trajopt = example("trajopt_arm")
    goal = np.array([0.4, -0.3, 0.3, -0.4, 0.3, 0.2])
    result = trajopt.solve("ur5_urdf", intervals=8, duration=1.0, substeps=4, goal=goal)
    assert result["status"] == "Solve_Succeeded"
    limits = result["limits"]
    assert np.all(np.abs(result["tau"]) <= limits["effort"] * (1 + 1e-7))
    assert np.all(np.abs(result["dq"]) <= limits["velocity"] * (1 + 1e-7))
    np.testing.assert_allclose(result["q"][-1], result["goal"], atol=1e-8)
    # the C module's simulation of the optimal torques on a step 8 times finer
    assert result["end_position_error"] < 1e-3
    assert result["end_velocity_error"] < 1e-3
    # the same scheme as the problem's: only the solver's tolerance apart
    same = trajopt.check("ur5_urdf", result["start"], result["goal"], result["tau"],
                         result["h"], substeps=4)
    assert same["end_position_error"] < 1e-7
    trajopt.plot(result, tmp_path / "arm.png")
    assert (tmp_path / "arm.png").stat().st_size > 10_000


def test_quadrotor_reaches_the_waypoint_with_bounded_rotors(tmp_path):
    trajopt = example("trajopt_quadrotor")
    result = trajopt.solve("crazyflie_x", intervals=12, duration=0.8, substeps=2)
    assert result["status"] == "Solve_Succeeded"
    assert np.all(result["u"] >= -1e-9)
    assert np.all(result["u"] <= result["maximum"] * (1 + 1e-9))
    assert result["end_position_error"] < 1e-3
    trajopt.plot(result, tmp_path / "quadrotor.png")
    assert (tmp_path / "quadrotor.png").stat().st_size > 10_000
