"""The benchmark runs end to end (quick mode) so that it cannot rot; no times asserted."""
import json

import pytest
from click.testing import CliRunner

from symdyn.cli import main


@pytest.fixture(scope="module")
def quick_scara():
    """``symdyn bench scara --quick --json --batch 20`` run once: the CLI's result and the
    report :func:`run_benchmark` returned (each run derives, emits, compiles and times scara
    again, so the table test formats this run's report instead of making another)."""
    import symdyn.bench as command                     # the command runs its run_benchmark
    real, reports = command.run_benchmark, []

    def recorded(*arguments, **options):
        reports.append(real(*arguments, **options))
        return reports[-1]
    command.run_benchmark = recorded
    try:
        result = CliRunner().invoke(main, ["bench", "scara", "--quick", "--json", "--batch",
                                           "20"])
    finally:
        command.run_benchmark = real
    return result, reports


def test_bench_quick_json(quick_scara):
    result, _ = quick_scara
    assert result.exit_code == 0, result.stderr
    report = json.loads(result.stdout)
    assert report["robot"] == "scara"
    for function in ("tau", "M", "C", "g", "fd", "dtau", "dfd"):
        row = report["seconds"][function]
        assert row["c_python_batch"] > 0 and row["numba_batch"] > 0
        assert "c_from_c" in row
        assert report["operation_counts"][function]["total"] >= 0
    assert report["seconds"]["tau"]["rnea_numba_batch"] > 0
    assert report["derivation_seconds"]["total"] > 0
    assert "cpu" in report["machine"]
    # With pin and cmeel-eigen (the test extra) the C++ timer is built against the wheel's
    # headers and times every function; elsewhere the report says why not.
    from symdyn.bench.pinocchio_timer import unavailable_reason
    reason = unavailable_reason()
    if reason is not None:
        assert reason in report["pinocchio_cpp"]
    else:
        for function in ("tau", "M", "C", "g", "fd", "dtau", "dfd"):
            assert report["seconds"][function]["pinocchio_cpp"] > 0
        assert "tau: Pinocchio C++ rnea / C from C" in report["ratios"]
        from symdyn.bench.pinocchio_timer import cpp_flags
        assert " ".join(cpp_flags()) in report["pinocchio_cpp"]          # the build's flags
        assert ("dfd: Pinocchio C++ computeABADerivatives / C batch per state (1 thread)"
                in report["ratios"])
    assert report["derivation_seconds"]["derivatives: programs and common subexpressions"] > 0


def test_bench_quick_table(quick_scara, monkeypatch):
    """The table of ``symdyn bench scara --quick``: the CLI as it is, with the benchmark
    itself answered by the JSON test's run (the same robot and quick mode)."""
    import symdyn.bench as command
    _, reports = quick_scara
    assert len(reports) == 1 and reports[0]["quick"]
    asked = []

    def answered(robot, batch, quick):
        asked.append((robot.name, quick))
        return reports[0]
    monkeypatch.setattr(command, "run_benchmark", answered)
    result = CliRunner().invoke(main, ["bench", "scara", "--quick"])
    assert result.exit_code == 0, result.stderr
    assert asked == [("scara", True)]
    assert "ns/state" in result.output and "tau" in result.output


def test_pinocchio_model_file_round_trip():
    """The model file the C++ timer reads (one format for chains and trees) holds the same
    joints, placements, inertias, frames and armature."""
    import numpy as np
    pinocchio = pytest.importorskip("pinocchio")
    import symdyn
    from symdyn.numeric.pinocchio_model import pinocchio_model
    from symdyn.bench.pinocchio_timer import model_text
    model = pinocchio_model(symdyn.load_robot("puma560"))
    model.armature = np.linspace(0.1, 0.6, 6)
    lines = model_text(model).splitlines()
    frames = len(model.frames) - 1
    assert int(lines[0]) == 6 and int(lines[7]) == frames and len(lines) == 1 + 6 + 1 + frames + 2
    for joint in range(1, 7):
        fields = lines[joint].split()
        assert fields[0] == model.joints[joint].shortname()
        assert int(fields[1]) == model.parents[joint]
        numbers = np.array([float(v) for v in fields[2:]])
        placement, inertia = model.jointPlacements[joint], model.inertias[joint]
        np.testing.assert_array_equal(numbers[:9], placement.rotation.ravel())
        np.testing.assert_array_equal(numbers[9:12], placement.translation)
        assert numbers[12] == inertia.mass
        np.testing.assert_array_equal(numbers[13:16], inertia.lever)
        np.testing.assert_array_equal(numbers[16:25], inertia.inertia.ravel())
    tool = lines[8].split()
    assert tool[0] == model.frames[1].name and int(tool[2]) == model.frames[1].parentJoint
    np.testing.assert_array_equal([float(v) for v in lines[-2].split()], model.armature)
    np.testing.assert_array_equal([float(v) for v in lines[-1].split()], model.gravity.linear)
    assert isinstance(pinocchio.__version__, str)


def test_bench_of_the_sympybotics_workload_reports_fewer_operations():
    """A robot with free parameters gets derivation times and op counts; on the SymPyBotics
    workload each count is below SymPyBotics' — measured in the same run where the peer is
    found (shared/peers beside the checkout, as in CI), else as quoted in issue 6 — a
    deterministic property, both counted by symdyn's counter."""
    from pathlib import Path
    path = Path(__file__).resolve().parent.parent / "benchmarks" / \
        "puma560_symbolic_inertia.yaml"
    result = CliRunner().invoke(main, ["bench", str(path), "--json"])
    assert result.exit_code == 0, result.stderr
    report = json.loads(result.stdout)
    assert report["parameters"] == 78 and not report["notes"]
    if "sympybotics" in report:
        peer = report["sympybotics"]
        assert peer["parameters"] == 78 and peer["seconds"] > 0
        reference = {name: counts["total"] for name, counts
                     in peer["operation_counts"].items()}
        assert set(reference) == set(report["operation_counts"])
        from symdyn.bench import format_symbolic_report
        assert "run beside it now" in format_symbolic_report(report)
    else:
        reference = report["sympybotics_quoted"]["operations"]
    for name, limit in reference.items():
        assert report["operation_counts"][name]["total"] < limit, name
    assert report["operation_counts"]["regressor"]["total"] > 0
    assert report["derivation_seconds"]["total"] > 0


def test_latency_bench_reports_every_stage_and_growth_exponents():
    """``symdyn bench --latency``: each stage timed from the robot file to the first call of
    the C and numba modules, into a private cache; the scaling table's fitted exponents."""
    result = CliRunner().invoke(main, ["bench", "planar2r_numeric_for_latency", "--latency"])
    assert result.exit_code == 2                      # an unknown robot: one line, exit 2
    from symdyn.bench.latency import STAGES, growth_exponent, robot_latency, scaling_table
    from symdyn.model.random_robots import random_robot
    report = robot_latency(random_robot(2, 2, name="chain"))
    assert list(report["seconds"]) == list(STAGES)
    assert all(seconds >= 0 for seconds in report["seconds"].values())
    assert report["lines_of_c"] > 100 and report["operations"] > 100
    assert report["to_first_call_c"] < sum(report["seconds"].values())
    table = scaling_table((2, 3))
    assert [row["dof"] for row in table["rows"]] == [2, 3]
    assert table["exponents"]["operations"] > 0
    assert abs(growth_exponent([2, 4, 8], [3.0, 12.0, 48.0]) - 2.0) < 1e-12


def test_the_timer_needed_twice_at_once_is_compiled_once(tmp_path, monkeypatch):
    """Two processes that need the C++ timer together (the suite's workers, two ``symdyn
    bench``) used to compile it twice (minutes each): one compiles, the other waits on the
    lock and finds it built."""
    import threading
    import time
    from concurrent.futures import ThreadPoolExecutor

    from symdyn.bench import pinocchio_timer
    reason = pinocchio_timer.unavailable_reason()
    if reason is not None:
        pytest.skip(reason)
    monkeypatch.setenv("SYMDYN_CACHE_DIR", str(tmp_path))
    calls, both_asked = [], threading.Barrier(2)

    def compile_slowly(compiler, include, link, folder, executable, source):
        calls.append(executable)
        time.sleep(0.5)                          # the other caller arrives meanwhile
        executable.write_text("#!/bin/sh\n")
    monkeypatch.setattr(pinocchio_timer, "_compile", compile_slowly)

    def build(_):
        both_asked.wait()
        return pinocchio_timer.build_timer()
    with ThreadPoolExecutor(2) as pool:
        paths = list(pool.map(build, range(2)))
    assert len(calls) == 1 and paths == [calls[0], calls[0]]
