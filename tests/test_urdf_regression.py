"""The URDF regression suite (tests/urdf_chains.py): every serial chain of 1-10 joints of
every example-robot-data URDF, symdyn's reader and numeric RNEA and mass matrix against
Pinocchio's parser and reduced model at 1e-10 relative; a chain symdyn refuses is refused
with one line for a reason the suite checks on its own."""
from __future__ import annotations

import pytest

import urdf_chains

pytest.importorskip("pinocchio")
FOLDER = urdf_chains.robots_folder()
pytestmark = pytest.mark.skipif(FOLDER is None, reason="example-robot-data is not installed "
                                "(it is in the test extra)")


def test_every_chain_of_example_robot_data_agrees_with_pinocchio_or_is_refused():
    results = urdf_chains.run(FOLDER)
    counts = {outcome: sum(1 for value in results.values() if value[0] == outcome)
              for outcome in ("pass", "refused", "fail")}
    report = (f"{len(results)} chains: {counts['pass']} pass, {counts['refused']} refused, "
              f"{counts['fail']} fail")
    print(report)
    failures = {label: detail for label, (outcome, detail) in results.items()
                if outcome == "fail"}
    assert not failures, f"{report}: {failures}"
    assert len(results) > 300 and counts["pass"] > 310, report
    for label, (outcome, detail) in results.items():
        if outcome == "refused":
            assert "\n" not in detail, label


def test_the_suite_picks_serial_chains_to_leaves():
    """so101's chains: five joints to the gripper's frame, six to the moving jaw."""
    cases = urdf_chains.cases(FOLDER)
    so101 = {case.tip: case.joints for case in cases if case.path.name == "so101.urdf"}
    assert so101["gripper_frame_link"] == ("shoulder_pan", "shoulder_lift", "elbow_flex",
                                           "wrist_flex", "wrist_roll")
    assert len(so101["moving_jaw_so101_v1_link"]) == 6
    assert all(1 <= len(case.joints) <= urdf_chains.MOST_JOINTS for case in cases)


@pytest.mark.parametrize("path_name, tip", [
    ("so101.urdf", "gripper_frame_link"),        # shoulder_lift at rpy (-1.5708, -1.5708, 0)
    ("tiago.urdf", "arm_7_link"),                # antennas indefinite by rounding
    ("g1_29dof_rev_1_0.urdf", "logo_link"),      # a rotation entry of 4e-10 kept
])
def test_the_cases_of_the_issue_agree_with_pinocchio(path_name, tip):
    """so101 was 3.7e-6 off (its gimbal-locked origin re-read through Euler angles), TIAGo
    refused (antennas indefinite by 3.5e-8 kg m^2), g1's arms 3.3e-10 off (a rotation entry
    of 4e-10 snapped to 0)."""
    outcome, detail = urdf_chains.check(urdf_chains.chain_to(FOLDER, path_name, tip))
    assert outcome == "pass", detail


@pytest.mark.parametrize("path_name, tip, outcome, words", [
    # the finger tip joint mimics the finger joint, both on the chain: 9 coordinates, 10 joints
    ("pr2.urdf", "r_gripper_l_finger_tip_link", "pass", "relative error"),
    # the other finger (off the chain) mimics the chain's finger joint: held, as by Pinocchio
    ("panda.urdf", "panda_leftfinger", "pass", "relative error"),
    # a mimic joint on the chain following one off it: a tree; Pinocchio refuses it too
    ("panda.urdf", "panda_rightfinger", "refused", "both refuse"),
])
def test_chains_with_mimic_joints(path_name, tip, outcome, words):
    result = urdf_chains.check(urdf_chains.chain_to(FOLDER, path_name, tip))
    assert result[0] == outcome and words in result[1], result
