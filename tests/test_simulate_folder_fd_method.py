"""``symdyn simulate FOLDER --fd-method X`` of a tree's generated folder whose fd was
emitted by the other method (``symdyn.cli.simulate.simulate_folder``): one line naming
the folder and both methods, exit status 2, no traceback, nothing loaded.  The folder is
the shared two-legged module (``tree_helpers.two_legs_contact_module``, emitted once for
the run); the refusal comes before anything is compiled."""
import json

import pytest
from click.testing import CliRunner

from symdyn.cli import main
from symdyn.codegen.tree_forward_dynamics import FD_METHODS
from tree_helpers import two_legs_contact_module


@pytest.fixture(scope="module")
def folder():
    return two_legs_contact_module()[2]


def test_the_other_method_is_refused_in_one_line(folder, monkeypatch):
    emitted = json.loads((folder / "manifest.json").read_text())["fd_method"]
    other = next(method for method in FD_METHODS if method not in ("auto", emitted))
    loaded = []
    monkeypatch.setattr("symdyn.runtime.load", lambda *a, **k: loaded.append(a))
    result = CliRunner().invoke(main, ["simulate", str(folder), "--fd-method", other,
                                       "--t", "0.01"])
    assert result.exit_code == 2, result.output
    assert isinstance(result.exception, SystemExit)             # no traceback
    assert result.output == (f"symdyn: error: {folder}: --fd-method {other}: its fd was "
                             f"emitted by {emitted} (symdyn emit ROBOT --fd-method {other} "
                             "emits it so)\n")
    assert loaded == []


def test_the_emitted_method_and_auto_pass_the_check(folder, monkeypatch):
    """The same folder asked for its own method, or auto, gets past the check (to the
    loading, stopped here by a stand-in)."""
    from symdyn.errors import SymdynError
    emitted = json.loads((folder / "manifest.json").read_text())["fd_method"]
    loaded = []

    def load(*arguments, **options):
        loaded.append(arguments)
        raise SymdynError("the stand-in of load")
    monkeypatch.setattr("symdyn.runtime.load", load)
    for method in (emitted, "auto"):
        result = CliRunner().invoke(main, ["simulate", str(folder), "--fd-method", method,
                                           "--t", "0.01"])
        assert result.output == "symdyn: error: the stand-in of load\n", result.output
    assert len(loaded) == 2
