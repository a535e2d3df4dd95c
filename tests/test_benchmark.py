"""The benchmark runs end to end (quick mode) so that it cannot rot; no times asserted."""
import json

from click.testing import CliRunner

from symdyn.cli import main


def test_bench_quick_json():
    result = CliRunner().invoke(main, ["bench", "scara", "--quick", "--json", "--batch", "20"])
    assert result.exit_code == 0, result.stderr
    report = json.loads(result.stdout)
    assert report["robot"] == "scara"
    for function in ("tau", "M", "C", "g", "fd"):
        row = report["seconds"][function]
        assert row["c_python_batch"] > 0 and row["numba_batch"] > 0
        assert "c_from_c" in row
        assert report["operation_counts"][function]["total"] >= 0
    assert report["seconds"]["tau"]["rnea_numba_batch"] > 0
    assert report["derivation_seconds"]["total"] > 0
    assert "cpu" in report["machine"]


def test_bench_quick_table():
    result = CliRunner().invoke(main, ["bench", "scara", "--quick"])
    assert result.exit_code == 0, result.stderr
    assert "ns/state" in result.output and "tau" in result.output
