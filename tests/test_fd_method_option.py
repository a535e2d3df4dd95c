"""``--fd-method auto|aba|ltdl`` of ``symdyn emit``, ``bench`` and ``simulate``
(``symdyn.cli.common.fd_method_option``, ``with_emit_options``): a tree's equations get
it as ``TreeEquations.fd_method``; a chain robot refuses it in one line (exit 2), since
its fd is always the Cholesky solve of M.  Nothing is emitted: ``emit`` is replaced by a
recorder."""
from pathlib import Path

import pytest
from click.testing import CliRunner

from symdyn.cli import main
from symdyn.cli.common import FD_METHOD_CHOICES
from symdyn.codegen.tree_forward_dynamics import FD_METHODS

WALKER = str(Path(__file__).parent / "data" / "walker2.yaml")


def invoke(*arguments):
    return CliRunner().invoke(main, list(arguments))


@pytest.fixture
def emitted(monkeypatch):
    """The equations ``symdyn emit`` would emit, recorded instead of emitted."""
    recorded = []

    def record(equations, target="c", out_dir="generated"):
        recorded.append(equations)
        return []
    monkeypatch.setattr("symdyn.codegen.emission.emit", record)
    return recorded


@pytest.mark.parametrize("arguments, method", ((("--fd-method", "aba"), "aba"),
                                               (("--fd-method", "ltdl"), "ltdl"),
                                               ((), "auto")))
def test_a_tree_is_emitted_by_the_method_asked_for(emitted, tmp_path, arguments, method):
    result = invoke("emit", WALKER, "-o", str(tmp_path), *arguments)
    assert result.exit_code == 0, result.output
    assert [equations.fd_method for equations in emitted] == [method]


@pytest.mark.parametrize("command", (("emit", "planar2r"), ("bench", "planar2r"),
                                     ("simulate", "planar2r")))
def test_a_chain_robot_refuses_it_in_one_line(emitted, command):
    result = invoke(*command, "--fd-method", "aba")
    assert result.exit_code == 2
    assert result.output.strip() == ("symdyn: error: planar2r: --fd-method is for kinematic "
                                     "trees (this is a manipulator, whose fd is always the "
                                     "Cholesky solve of M)")
    assert emitted == []


def test_a_bad_method_is_a_usage_error():
    result = invoke("emit", WALKER, "--fd-method", "featherstone")
    assert result.exit_code == 2 and "'featherstone' is not one of" in result.output


@pytest.mark.parametrize("command", ("emit", "bench", "simulate"))
def test_the_help_documents_it(command):
    result = invoke(command, "--help")
    assert "--fd-method [auto|aba|ltdl]" in result.output
    assert "articulated-body" in result.output


def test_the_choices_are_the_code_generator_s():
    assert set(FD_METHOD_CHOICES) == set(FD_METHODS)
