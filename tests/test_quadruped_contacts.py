"""Solo12 held at its four feet, through the session's module
(tree_helpers.solo12_contact_module, shared with test_tree_centroidal):

* symdyn.sim.contacts and ``symdyn simulate --contacts`` under soft joint springs: the
  recorded forces against Newton's law for the whole robot (the rate of its linear
  momentum, by central differences of the trajectory), the drift of the feet against the
  step (RK4: fourth order), a 6-D contact's orientation, and the errors (a set the module
  lacks, an initial velocity that moves a contact);
* examples/quadruped_standing.py run quick: the robot stays up, the feet push on the
  ground within the friction cone, the push is rejected, the feet stay put, and the
  controller's KKT solve in numpy agrees with the module's contact dynamics (the Schur
  complement of symdyn.programs.tree_contacts) on the forces the plant feels."""
import csv
import importlib.util
from pathlib import Path

import numpy as np
import pytest
from click.testing import CliRunner

from helpers import loaded
from symdyn.cli import main
from symdyn.errors import SymdynError
from symdyn.sim.contacts import contact_velocity, simulate_contacts
from tree_helpers import FEET, MIXED, solo12_contact_module

EXAMPLE = Path(__file__).resolve().parent.parent / "examples" / "quadruped_standing.py"

#: Solo12's standing pose (its SRDF's): base 0.235 m up, legs FL, FR, HL, HR.
STANDING = np.array([0.0, 0.0, 0.235, 0.0, 0.0, 0.0, 1.0,
                     0.1, 0.8, -1.6, -0.1, 0.8, -1.6, 0.1, -0.8, 1.6, -0.1, -0.8, 1.6])


@pytest.fixture(scope="module")
def solo12(tmp_path_factory):
    _, _, folder = solo12_contact_module(tmp_path_factory)
    return folder, loaded(folder, "c")


def posture(t, q, v):
    """Soft joint springs towards the standing pose (3 N m/rad, 0.05 N m s/rad), too weak
    to hold the weight: the robot sags some 3 cm in 0.2 s, the legs spreading."""
    tau = np.zeros(len(v))
    tau[6:] = 3.0 * (STANDING[7:] - q[7:]) - 0.05 * v[6:]
    return tau


def test_forces_obey_newton_s_law_for_the_whole_robot(solo12):
    _, dynamics = solo12
    dt = 1e-3
    trajectory = simulate_contacts(dynamics, FEET, STANDING, np.zeros(dynamics.nv),
                                   posture, 0.1, dt)
    assert trajectory.forces.shape == (101, 12) and trajectory.placements.shape == (101, 4, 4, 4)
    mass = dynamics.M(STANDING)[0, 0]
    weight = np.array([0.0, 0.0, -9.81 * mass])
    momentum = mass * np.einsum("kij,kj->ki", dynamics.com_jacobian(trajectory.q),
                                trajectory.dq)
    rate = (momentum[2:] - momentum[:-2]) / (2 * dt)
    total = trajectory.world_forces.reshape(-1, 4, 3).sum(axis=1)[1:-1] + weight
    assert np.abs(rate - total).max() < 1e-4 * np.abs(total).max()
    assert np.abs(trajectory.normal_forces - trajectory.world_forces[:, 2::3]).max() == 0
    # the robot moved (the check above is not of a robot at rest)
    assert np.abs(trajectory.q[-1, 2] - STANDING[2]) > 5e-3
    assert np.abs(trajectory.energy_residual).max() < 1e-6


def test_the_feet_drift_at_the_fourth_order_of_the_step(solo12):
    _, dynamics = solo12
    drifts = []
    for dt in (4e-3, 2e-3):
        trajectory = simulate_contacts(dynamics, FEET, STANDING, np.zeros(dynamics.nv),
                                       posture, 0.2, dt)
        drifts.append(trajectory.position_drift[-1].max())
        assert np.abs(contact_velocity(dynamics, FEET, trajectory.q[-1],
                                       trajectory.dq[-1])).max() < 1e-7
    assert 0 < drifts[1] < drifts[0] / 12           # 2^4 = 16 for RK4
    assert drifts[0] < 1e-7


def test_a_six_d_contact_holds_its_orientation(solo12):
    _, dynamics = solo12
    trajectory = simulate_contacts(dynamics, MIXED, STANDING, np.zeros(dynamics.nv),
                                   posture, 0.05, 1e-3)
    assert trajectory.forces.shape == (51, 9) and trajectory.world_forces.shape == (51, 9)
    rotation = trajectory.orientation_drift
    assert rotation[:, 0].max() < 1e-9                  # FL_FOOT:6d
    assert rotation[:, 1].max() > 1e-4                  # HR_FOOT, a point contact, turns
    assert trajectory.position_drift.max() < 1e-9


def test_what_cannot_be_simulated_is_refused(solo12):
    _, dynamics = solo12
    with pytest.raises(SymdynError, match="no contact dynamics emitted for 'FL_FOOT'; "
                       "emitted: contact_dynamics_FL_FOOT_6d_HR_FOOT, contact_dynamics_FL"):
        simulate_contacts(dynamics, "FL_FOOT", STANDING, np.zeros(dynamics.nv))
    moving = np.zeros(dynamics.nv)
    moving[1] = 0.1                                     # the base sideways, feet along
    with pytest.raises(SymdynError, match="v0 moves the contacts"):
        simulate_contacts(dynamics, FEET, STANDING, moving)


def test_the_command_on_a_generated_folder(solo12, tmp_path):
    folder, _ = solo12
    q0 = ",".join(f"{x:g}" for x in STANDING)
    table, picture = tmp_path / "run.csv", tmp_path / "run.png"
    result = CliRunner().invoke(main, ["simulate", str(folder), "--contacts", FEET, "--q0", q0,
                                       "--t", "0.02", "-o", str(table), "--plot", str(picture)])
    assert result.exit_code == 0, result.output
    assert "contacts FL_FOOT,FR_FOOT,HL_FOOT,HR_FOOT" in result.output
    assert "contact FL_FOOT (3d): world z force" in result.output
    assert "contact drift (held by acceleration only, uncorrected)" in result.output
    with open(table) as file:
        rows = list(csv.DictReader(file))
    assert len(rows) == 21 and float(rows[0]["HR_FOOT_fz"]) > 0
    assert picture.stat().st_size > 10_000
    missing = CliRunner().invoke(main, ["simulate", str(folder), "--contacts", "FL_FOOT",
                                        "--q0", q0, "--t", "0.02"])
    assert missing.exit_code == 2
    assert (f"emitted without the contact set 'FL_FOOT'; its sets: {FEET}; {MIXED}"
            in missing.output)
    options = CliRunner().invoke(main, ["simulate", str(folder), "--floating", "--t", "0.02"])
    assert options.exit_code == 2 and "not to a generated folder" in options.output


# -- the example --------------------------------------------------------------------
def example():
    specification = importlib.util.spec_from_file_location("quadruped_standing", EXAMPLE)
    module = importlib.util.module_from_spec(specification)
    specification.loader.exec_module(module)
    return module


@pytest.fixture(scope="module")
def quick_run(solo12, tmp_path_factory):
    """(the example module, its result, its plot, the loaded module) of ``--quick --folder
    <the session's Solo12>``."""
    folder, dynamics = solo12
    standing = example()
    plot = tmp_path_factory.mktemp("quadruped") / "standing.png"
    result = standing.main(["--quick", "--folder", str(folder), "--plot", str(plot)])
    return standing, result, plot, dynamics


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


def test_the_plot_and_the_summary(quick_run):
    standing, result, plot, _ = quick_run
    assert plot.stat().st_size > 10_000
    text = standing.report(result, "solo12")
    assert "normal forces: min" in text and "all positive: True" in text
    assert "friction cone mu = 0.7: True" in text
