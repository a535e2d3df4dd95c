"""The trajectory-optimisation examples' options: ``--plot`` without matplotlib (a user
with only ``pip install 'symdyn[casadi]'``) is refused before IPOPT runs, in one line
naming the extra; it used to end a solve of about a minute with a ModuleNotFoundError
traceback.  (Found by running the examples from a fresh ``symdyn[casadi]`` venv.)"""
import sys
from pathlib import Path

import pytest

EXAMPLES = Path(__file__).resolve().parent.parent / "examples"


@pytest.fixture
def trajopt_common(monkeypatch):
    monkeypatch.syspath_prepend(str(EXAMPLES))
    import trajopt_common
    return trajopt_common


def test_plot_without_matplotlib_is_refused_before_the_solve(trajopt_common, monkeypatch,
                                                             capsys):
    monkeypatch.setitem(sys.modules, "matplotlib", None)      # import matplotlib fails
    solved = []
    with pytest.raises(SystemExit) as exit_status:
        trajopt_common.run(lambda *arguments, **options: solved.append(1), None, None,
                           "an example", "ur5_urdf", 8, 1.0, ["--plot", "arm.png"])
    assert exit_status.value.code == 2 and not solved
    error = capsys.readouterr().err.strip().splitlines()[-1]
    assert "--plot needs matplotlib" in error and "symdyn[plot]" in error
    assert "Traceback" not in error


def test_without_plot_matplotlib_is_not_needed(trajopt_common, monkeypatch):
    monkeypatch.setitem(sys.modules, "matplotlib", None)
    arguments = trajopt_common.command_line("an example", "ur5_urdf", 8, 1.0, [])
    assert arguments.plot is None and arguments.intervals == 8
