"""examples/quadruped_standing.py, run quick on the session's Solo12 module
(tree_helpers.solo12_contact_module): the robot stays up, the feet push on the ground
within the friction cone, the push is rejected, the feet stay put, and the controller's
KKT solve in numpy agrees with the module's contact dynamics (the Schur complement of
symdyn.programs.tree_contacts) on the forces the plant feels."""
import importlib.util
from pathlib import Path

import numpy as np
import pytest

from helpers import loaded
from tree_helpers import solo12_contact_module

EXAMPLE = Path(__file__).resolve().parent.parent / "examples" / "quadruped_standing.py"


def example():
    specification = importlib.util.spec_from_file_location("quadruped_standing", EXAMPLE)
    module = importlib.util.module_from_spec(specification)
    specification.loader.exec_module(module)
    return module


@pytest.fixture(scope="module")
def quick_run(tmp_path_factory):
    """(the example module, its result) of ``--quick --folder <the session's Solo12>``."""
    _, _, folder = solo12_contact_module(tmp_path_factory)
    standing = example()
    plot = tmp_path_factory.mktemp("quadruped") / "standing.png"
    result = standing.main(["--quick", "--folder", str(folder), "--plot", str(plot)])
    return standing, result, plot, loaded(folder, "c")


def test_the_robot_stays_up_and_rejects_the_push(quick_run):
    standing, result, _, _ = quick_run
    trajectory = result["trajectory"]
    assert trajectory.t[-1] == pytest.approx(standing.QUICK_DURATION)
    # the push moved the base (so the rest is not vacuous) ...
    assert result["max_lateral_deviation"] > 2e-3 and result["max_base_speed"] > 0.05
    # ... the height held within 1 mm, and the base came back to rest at its pose
    assert result["max_height_deviation"] < 1e-3
    assert result["max_lateral_deviation"] < 0.03
    assert result["final_base_speed"] < 0.01 and result["final_pose_error"] < 5e-3
    np.testing.assert_allclose(np.linalg.norm(trajectory.q[:, 3:7], axis=1), 1.0, atol=1e-14)


def test_the_feet_push_within_the_friction_cone_and_stay_put(quick_run):
    standing, result, _, _ = quick_run
    trajectory = result["trajectory"]
    normal = trajectory.normal_forces
    assert normal.shape == (len(trajectory.t), 4)
    assert result["min_normal_force"] > 1.0                 # N: every foot pushes, always
    assert result["max_friction_ratio"] < standing.FRICTION
    # standing still, the feet carry the weight (2.5 kg): 24.5 N between them
    weight = 2.5 * 9.81
    assert normal[0].sum() == pytest.approx(weight, rel=1e-3)
    assert result["max_foot_drift"] < 1e-6                  # m, uncorrected, over 0.8 s


def test_the_controller_s_plan_is_what_the_plant_does(quick_run):
    """Away from the push the plant's forces and accelerations (the module's
    contact_dynamics under the controller's torques) are the ones the controller planned
    with its own numpy KKT solve."""
    standing, result, _, dynamics = quick_run
    trajectory, controller = result["trajectory"], result["controller"]
    after = np.flatnonzero(trajectory.t > standing.PUSH_START + standing.PUSH_DURATION)
    for k in after[::40]:
        q, v = trajectory.q[k], trajectory.dq[k]
        tau, planned, forces = controller.solve(q, v)
        np.testing.assert_allclose(tau, trajectory.tau[k], rtol=0, atol=1e-12)
        acceleration, felt = dynamics.contact_dynamics(standing.FEET, q, v, tau)
        scale = np.abs(felt).max()
        assert np.abs(felt - forces).max() <= 1e-9 * scale
        assert np.abs(trajectory.forces[k] - felt).max() <= 1e-12 * scale
        assert np.abs(acceleration - planned).max() <= 1e-9 * max(np.abs(planned).max(), 1)


def test_the_plot_and_the_summary(quick_run, capsys):
    standing, result, plot, _ = quick_run
    assert plot.stat().st_size > 10_000
    text = standing.report(result, "solo12")
    assert "normal forces: min" in text and "all positive: True" in text
    assert "friction cone mu = 0.7: True" in text
