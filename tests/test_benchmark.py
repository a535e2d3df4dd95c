"""The benchmark runs end to end (quick mode) so that it cannot rot; no times asserted."""
import json

from click.testing import CliRunner

from symdyn.cli import main


def test_bench_quick_json():
    result = CliRunner().invoke(main, ["bench", "scara", "--quick", "--json", "--batch", "20"])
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
        assert ("dfd: Pinocchio C++ computeABADerivatives / C batch per state (1 thread)"
                in report["ratios"])
    assert report["derivation_seconds"]["derivatives: programs and common subexpressions"] > 0


def test_bench_quick_table():
    result = CliRunner().invoke(main, ["bench", "scara", "--quick"])
    assert result.exit_code == 0, result.stderr
    assert "ns/state" in result.output and "tau" in result.output


def test_pinocchio_model_file_round_trip():
    """The model file the C++ timer reads holds the same joints, inertias and armature."""
    import numpy as np
    import pytest
    pinocchio = pytest.importorskip("pinocchio")
    import symdyn
    from symdyn.numeric.pinocchio_model import pinocchio_model
    from symdyn.bench.pinocchio_timer import model_text
    model = pinocchio_model(symdyn.load_robot("puma560"))
    lines = model_text(model).splitlines()
    assert int(lines[0]) == 6 and len(lines) == 1 + 6 + 2
    fields = lines[2].split()
    assert fields[0] == "R" and int(fields[1]) == 1
    numbers = np.array([float(v) for v in fields[2:]])
    np.testing.assert_array_equal(numbers[:9], model.jointPlacements[2].rotation.ravel())
    assert numbers[12] == model.inertias[2].mass
    np.testing.assert_array_equal([float(v) for v in lines[-2].split()], model.armature)
    assert isinstance(pinocchio.__version__, str)


def test_bench_of_the_sympybotics_workload_reports_fewer_operations():
    """A robot with free parameters gets derivation times and op counts; on the SymPyBotics
    workload each count is below SymPyBotics' (issue 6), a deterministic property."""
    from pathlib import Path
    path = Path(__file__).resolve().parent.parent / "benchmarks" / \
        "puma560_symbolic_inertia.yaml"
    result = CliRunner().invoke(main, ["bench", str(path), "--json"])
    assert result.exit_code == 0, result.stderr
    report = json.loads(result.stdout)
    assert report["parameters"] == 78 and not report["notes"]
    reference = report["sympybotics_reference"]["operations"]
    for name, limit in reference.items():
        assert report["operation_counts"][name]["total"] < limit, name
    assert report["operation_counts"]["regressor"]["total"] > 0
    assert report["derivation_seconds"]["total"] > 0
