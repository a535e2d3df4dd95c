"""Identification on simulated data: torques from the numeric RNEA (which shares no code
with the regressor) along excitation trajectories, noiseless and with 1 % noise, checked
against the known parameters and on a different trajectory; bad data; the CLI."""
from __future__ import annotations

import json
import os
import subprocess
from functools import lru_cache

import numpy as np
import pytest

import symdyn
from helpers import robot
from symdyn.identification import (excite, identify, joint_limits, read_measurements,
                                   simulate_measurements, write_measurements)
from symdyn.identification.physical import physical_parameters, typical_scales
from symdyn.identification.trajectory import FourierTrajectory
from symdyn.numeric.rnea import rnea


@lru_cache(maxsize=None)
def excitation(name, seed=0, iterations=25):
    return excite(robot(name), harmonics=5, period=10.0, seed=seed, starts=1,
                  iterations=iterations)


@lru_cache(maxsize=None)
def validation(name):
    """A different, barely optimised trajectory and its noiseless torques."""
    trajectory = excitation(name, seed=7, iterations=1).trajectory
    return simulate_measurements(robot(name), trajectory, rate=50)


def relative_rms(predicted, measured):
    return np.sqrt(np.mean((predicted - measured) ** 2, axis=0)) / np.std(measured, axis=0)


def test_excitation_is_at_rest_at_both_ends_and_keeps_its_limits(tmp_path):
    model = robot("scara")
    limits = joint_limits(model, position=[1.2, 1.0, 0.08], velocity=[1.0, 1.5, 0.2],
                          acceleration=[4.0, 5.0, 0.5])
    start = excite(model, harmonics=4, period=6.0, seed=3, starts=1, iterations=1,
                   limits=limits)
    result = excite(model, harmonics=4, period=6.0, seed=3, starts=2, limits=limits)
    assert result.condition_number < start.condition_number
    trajectory = result.trajectory
    t = np.linspace(0, trajectory.period, 20001)
    q, dq, ddq = trajectory.sample(t)
    assert np.abs(dq[[0, -1]]).max() < 1e-12 and np.abs(ddq[[0, -1]]).max() < 1e-12
    assert np.abs(q[0] - q[-1]).max() < 1e-12
    assert np.all(q <= limits.upper + 1e-9) and np.all(q >= limits.lower - 1e-9)
    assert np.all(np.abs(dq) <= limits.velocity + 1e-9)
    assert np.all(np.abs(ddq) <= limits.acceleration + 1e-9)
    # finite differences of the sampled positions agree with the series' derivatives
    step = t[1] - t[0]
    assert np.abs(np.gradient(q, step, axis=0)[1:-1] - dq[1:-1]).max() < 1e-5
    path = tmp_path / "traj.csv"
    result.to_csv(path, rate=50)
    lines = path.read_text().splitlines()
    assert lines[0] == "t,q1,q2,q3,dq1,dq2,dq3,ddq1,ddq2,ddq3" and len(lines) == 302
    again = FourierTrajectory.from_dict(json.loads(json.dumps(trajectory.to_dict())))
    assert np.allclose(again.sample(t[:50])[0], q[:50], rtol=0, atol=1e-15)


def test_noiseless_data_recover_the_base_parameters_to_1e_9():
    model = robot("puma560")
    data = simulate_measurements(model, excitation("puma560").trajectory, rate=100)
    result = identify("puma560", data)
    truth = result.base.values(result.base.standard.values())
    error = np.abs(result.estimate.values - truth)
    columns = np.linalg.norm(result.base.evaluate(data.q, data.dq, data.ddq), axis=(0, 1))
    torque = np.linalg.norm(data.tau)
    # every parameter's error moves the torques by at most 1e-9 of their size ...
    assert np.max(error * columns) <= 1e-9 * torque
    # ... and each parameter that matters (>= 1e-6 of the torques) is within 1e-9 of itself
    matters = np.abs(truth) * columns >= 1e-6 * torque
    assert matters.sum() > result.base.count // 2          # the check is not vacuous
    assert np.max(error[matters] / np.abs(truth[matters])) <= 1e-9
    assert np.max(result.estimate.residual_rms / result.estimate.torque_spread) < 1e-10
    assert not result.problems                       # the robot file's own values come back


@pytest.mark.parametrize("weighted", [False, True])
def test_one_percent_noise_predicts_another_trajectory_within_two_percent(weighted, tmp_path):
    model = robot("puma560")
    data = simulate_measurements(model, excitation("puma560").trajectory, rate=100,
                                 noise=0.01, seed=11)
    result = identify("puma560", data, weighted=weighted, physical=True, out_dir=tmp_path)
    check = validation("puma560")
    predicted = result.predict(check.q, check.dq, check.ddq)
    assert np.all(relative_rms(predicted, check.tau) < 0.02)
    # the standard deviations are honest: the truth lies within 4 sigma nearly always
    truth = result.base.values(result.base.standard.values())
    within = np.abs(result.estimate.values - truth) <= 4 * result.estimate.standard_deviations
    assert within.mean() >= 0.95
    # --physical: a consistent set that the robot-file reader accepts, and it predicts too
    assert result.problems == [] and result.physical.problems == []
    identified = symdyn.load_robot(tmp_path / "robot.yaml")
    assert identified.name == "puma560_identified"
    tau = rnea(identified, check.q, check.dq, check.ddq)
    assert np.all(relative_rms(tau, check.tau) < 0.02)
    document = json.loads((tmp_path / "base_parameters.json").read_text())
    for key in ("count", "rank", "names", "expressions", "values", "standard_deviations",
                "condition_number", "residual_rms"):
        assert key in document
    assert document["count"] == document["rank"] == 52
    assert document["standard_parameters"]["physically_consistent"]
    assert (tmp_path / "report.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_velocities_and_accelerations_from_positions_alone(tmp_path):
    model = robot("puma560")
    data = simulate_measurements(model, excitation("puma560").trajectory, rate=200,
                                 noise=0.01, seed=12)
    path = tmp_path / "data.csv"
    write_measurements(data, path, derivatives=False)
    assert read_measurements(path, 6).dq is None
    result = identify("puma560", path, weighted=True)
    assert "Butterworth" in result.measurements.derived
    check = validation("puma560")
    predicted = result.predict(check.q, check.dq, check.ddq)
    assert np.all(relative_rms(predicted, check.tau) < 0.02)


def test_without_physical_the_standard_set_gives_the_estimate_exactly():
    model = robot("puma560")
    data = simulate_measurements(model, excitation("puma560").trajectory, rate=50,
                                 noise=0.01, seed=13)
    result = identify(model, data)
    combination = result.base.combination_matrix()
    assert np.allclose(combination @ result.standard_values, result.estimate.values,
                       rtol=1e-9, atol=1e-12 * np.abs(result.estimate.values).max())


def test_both_physical_solvers_agree():
    """The LMI (cvxpy) optimum, and the log-Cholesky fit (scipy) a few per cent above it
    (some 5-10 % here, where links sit on the boundary of the physical set): both
    physically consistent."""
    model = robot("puma560")
    data = simulate_measurements(model, excitation("puma560").trajectory, rate=50,
                                 noise=0.01, seed=14)
    result = identify(model, data)
    standard = result.base.standard
    prior = standard.values()
    fits = {method: physical_parameters(standard, result.base.combination_matrix(),
                                        result.estimate, prior, typical_scales(standard, prior),
                                        method=method)
            for method in ("lmi", "log-cholesky")}
    assert all(not fit.problems for fit in fits.values())
    assert fits["lmi"].objective <= fits["log-cholesky"].objective * (1 + 1e-6)
    assert fits["log-cholesky"].objective <= 1.25 * fits["lmi"].objective


# --- bad data: one clear error saying what to change ---------------------------------

def _scara_data(tmp_path, rows=None, header=None):
    model = robot("scara")
    trajectory = excitation("scara", iterations=5).trajectory
    data = simulate_measurements(model, trajectory, rate=40)
    path = tmp_path / "data.csv"
    write_measurements(data, path)
    lines = path.read_text().splitlines()
    if header is not None:
        lines[0] = header
    if rows is not None:
        lines = [lines[0]] + rows(lines[1:])
    path.write_text("\n".join(lines) + "\n")
    return path


@pytest.mark.parametrize("change,message", [
    (dict(rows=lambda r: r[:5] + [",".join(["nan"] * 13)] + r[5:]), "NaN"),
    (dict(rows=lambda r: r[:3] + ["1,2,3"] + r[3:]), "do not have 13 values"),
    (dict(rows=lambda r: r[:4] + [r[4].replace(r[4].split(",")[2], "abc", 1)] + r[5:]),
     "not numbers"),
    (dict(header="t,q1,q2,q3,q4,dq1,dq2,dq3,ddq1,ddq2,ddq3,tau1,tau2"), "unexpected q4"),
    (dict(header="t,q1,q2,dq1,dq2,dq3,ddq1,ddq2,ddq3,tau1,tau2,tau3,x"), "missing q3"),
    (dict(rows=lambda r: r[:3]), "samples"),
    (dict(rows=lambda r: list(reversed(r))), "does not increase"),
])
def test_bad_data_is_one_clear_error(tmp_path, change, message):
    path = _scara_data(tmp_path, **change)
    with pytest.raises(symdyn.SymdynError, match=message):
        identify("scara", path)


def test_a_trajectory_that_moves_one_joint_is_rank_deficient(tmp_path):
    model = robot("scara")
    t = np.linspace(0, 5, 501)
    q = np.zeros((501, 3))
    q[:, 0] = 0.5 * np.sin(2 * np.pi * t / 5)
    dq, ddq = np.gradient(q, t, axis=0), np.gradient(np.gradient(q, t, axis=0), t, axis=0)
    tau = rnea(model, q, dq, ddq)
    with pytest.raises(symdyn.SymdynError, match="does not excite every base parameter"):
        identify(model, {"t": t, "q": q, "dq": dq, "ddq": ddq, "tau": tau})


def test_the_cli_excites_identifies_and_the_result_derives(tmp_path):
    def run(*arguments):
        return _run(arguments, tmp_path)

    done = run("excite", "scara", "-o", "traj.csv", "--harmonics", "4", "--period", "6",
               "--starts", "1", "--position-limit", "1.2,1.0,0.08", "--velocity-limit",
               "1,1.5,0.2", "--acceleration-limit", "4,5,0.5", "--coefficients", "traj.json")
    assert done.returncode == 0, done.stderr
    assert "condition number" in done.stdout and "limits (options)" in done.stdout
    trajectory = FourierTrajectory.from_dict(json.loads((tmp_path / "traj.json").read_text()))
    data = simulate_measurements(robot("scara"), trajectory, rate=100, noise=0.005, seed=2)
    write_measurements(data, tmp_path / "data.csv")
    done = run("identify", "scara", "data.csv", "-o", "out", "--physical")
    assert done.returncode == 0, done.stderr
    assert "13 base parameters" in done.stdout
    for name in ("robot.yaml", "base_parameters.json", "report.png"):
        assert (tmp_path / "out" / name).is_file()
    identified = symdyn.load_robot(tmp_path / "out" / "robot.yaml")
    eom = symdyn.derive(identified)
    q = np.array([0.3, -0.2, 0.01])
    assert np.allclose(np.array(eom.g.subs(dict(zip(eom.q, q))), dtype=float).ravel(),
                       rnea(identified, q, np.zeros(3), np.zeros(3), friction=False),
                       rtol=1e-9, atol=1e-9)
    done = run("regressor", "scara", "-o", "code", "--target", "c")
    assert done.returncode == 0, done.stderr
    assert "ZZR1 = ZZ1" in done.stdout and (tmp_path / "code" / "scara_regressor").is_dir()
    bad = tmp_path / "bad.csv"
    bad.write_text("t,q1,tau1\n0,0,0\n")
    done = run("identify", "scara", "bad.csv", "-o", "out2")
    assert done.returncode == 2 and done.stderr.count("\n") == 1
    assert "missing q2" in done.stderr and not (tmp_path / "out2").exists()


def test_excitation_limits_come_from_the_robot_file():
    """ur5_urdf carries the URDF's <limit> values (position and velocity): they are used
    where no option is given; acceleration has no robot value and takes the default."""
    model = symdyn.load_robot("ur5_urdf")
    limits = joint_limits(model)
    assert limits.source == "robot + defaults"
    expected = [link.limits for link in model.links]
    np.testing.assert_allclose(limits.lower, [e.lower for e in expected])
    np.testing.assert_allclose(limits.upper, [e.upper for e in expected])
    np.testing.assert_allclose(limits.velocity, [e.velocity for e in expected])
    assert limits.velocity[0] == pytest.approx(3.15)
    limits = joint_limits(model, velocity=1.0)
    assert np.all(limits.velocity == 1.0) and "options" in limits.source


# --- what identify writes loads, and it writes only where emit would (issue 26) --------

@lru_cache(maxsize=None)
def _noisy_scara_data(folder):
    """A CSV of scara along a barely optimised trajectory with 5 % noise: the consistent
    set nearest the file's values is then not physically consistent (a negative rotor
    inertia), deterministically (seeded)."""
    from pathlib import Path
    trajectory = excite(robot("scara"), harmonics=4, period=6.0, seed=3, starts=1,
                        iterations=1).trajectory
    data = simulate_measurements(robot("scara"), trajectory, rate=100, noise=0.05, seed=2)
    path = Path(folder) / "data.csv"
    write_measurements(data, path)
    return path


def test_identify_without_physical_writes_a_file_that_loads_and_emits(tmp_path):
    import warnings

    from symdyn.errors import InertiaWarning
    data = _noisy_scara_data(str(tmp_path))
    result = identify("scara", data, out_dir=tmp_path / "out")
    assert result.problems, "the data were meant to give an inconsistent set"
    text = (tmp_path / "out" / "robot.yaml").read_text()
    assert "identified: {physically_consistent: false}" in text
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        identified = symdyn.load_robot(tmp_path / "out" / "robot.yaml")
    messages = [str(w.message) for w in caught if issubclass(w.category, InertiaWarning)]
    assert len(messages) == 1 and "not physically consistent" in messages[0]
    # its torques are the identified ones: the estimate's base parameters exactly
    q, dq, ddq = np.random.default_rng(4).uniform(-1, 1, (3, 5, 3))
    np.testing.assert_allclose(rnea(identified, q, dq, ddq), result.predict(q, dq, ddq),
                               rtol=1e-9, atol=1e-9)
    paths = symdyn.emit(symdyn.derive(identified), target="numba", out_dir=tmp_path / "gen")
    assert any(path.name == "manifest.json" for path in paths)


def _run(arguments, folder):
    """``symdyn ARGUMENTS`` in ``folder`` as the current folder, in this process (click's
    CliRunner, as the fuzz tests run it; test_packaging runs ``python -m symdyn.cli`` as a
    process): a new process per call derived scara's regressor again each time, some
    40 CPU s of this file on a cold cache; here ``base_parameters`` caches it.  What an
    exiting process shows: the exit code, stdout and stderr (warnings included, one line
    each through the CLI's own ``showwarning``); an exception that escaped the CLI's
    handlers is raised, as a process would have printed its traceback; a call that hangs
    (a FIFO read) fails after 900 s, as the process's timeout did."""
    from click.testing import CliRunner

    from fuzzing import time_bound
    from symdyn.cli import main
    old = os.getcwd()
    os.chdir(folder)
    try:
        with time_bound(900.0):
            result = CliRunner().invoke(main, [str(argument) for argument in arguments])
    finally:
        os.chdir(old)
    if result.exception is not None and not isinstance(result.exception, SystemExit):
        raise result.exception
    return subprocess.CompletedProcess(arguments, result.exit_code, result.stdout,
                                       result.stderr)


def test_identify_keeps_the_users_files(tmp_path):
    """-o . where the input robot.yaml lies, and an out/ the user wrote, are refused
    (exit 1, one line) as emit refuses a folder it did not write; a folder identify wrote
    is replaced."""
    _noisy_scara_data(str(tmp_path))
    source = symdyn.io.bundled_robot_path("scara").read_text()
    (tmp_path / "robot.yaml").write_text(source)
    done = _run(["identify", "robot.yaml", "data.csv", "-o", "."], tmp_path)
    assert done.returncode == 1 and done.stderr.count("\n") == 1, done.stderr
    assert (tmp_path / "robot.yaml").read_text() == source
    (tmp_path / "mine").mkdir()
    (tmp_path / "mine" / "robot.yaml").write_text("my notes\n")
    done = _run(["identify", "scara", "data.csv", "-o", "mine"], tmp_path)
    assert done.returncode == 1 and "not a folder symdyn wrote" in done.stderr, done.stderr
    assert (tmp_path / "mine" / "robot.yaml").read_text() == "my notes\n"
    for _ in range(2):                                     # its own folder: replaced
        done = _run(["identify", "scara", "data.csv", "-o", "out"], tmp_path)
        assert done.returncode == 0, done.stderr
    assert {p.name for p in (tmp_path / "out").iterdir()} == {
        "robot.yaml", "base_parameters.json", "report.png"}
    done = _run(["identify", "out/robot.yaml", "data.csv", "-o", "out"], tmp_path)
    assert done.returncode == 1 and "is the robot file read" in done.stderr, done.stderr


def test_identify_refuses_data_that_is_no_file(tmp_path):
    import os
    os.mkfifo(tmp_path / "fifo.csv")
    for data, words in (("fifo.csv", "FIFO"), ("/dev/zero", "device")):
        done = _run(["identify", "scara", data, "-o", "out"], tmp_path)
        assert done.returncode == 2 and words in done.stderr, done.stderr
        assert done.stderr.count("\n") == 1 and not (tmp_path / "out").exists()


def test_huge_torques_are_refused_not_written_as_null(tmp_path):
    data = read_measurements(_noisy_scara_data(str(tmp_path)), 3)
    with pytest.raises(symdyn.errors.SymdynError, match="beyond"):
        identify("scara", {"t": data.t, "q": data.q, "tau": data.tau * 1e300})
