"""The tree's fd method travels with the emitted ``fd`` FunctionSpec
(``symdyn.codegen.tree_forward_dynamics``): the manifest says how the emitted ``fd`` was
made, whatever the equations it is written with request, and the module keeps no state
between calls.  No compile: the manifest document is written from the specs alone."""
from dataclasses import replace
from functools import lru_cache
from types import SimpleNamespace

import sympy
from test_tree_programs import branching_fixed_tree

from symdyn.codegen import tree_forward_dynamics
from symdyn.codegen.emission import manifest_document
from symdyn.codegen.tree_forward_dynamics import DESCRIPTIONS, forward_dynamics_spec
from symdyn.programs.program import Program
from symdyn.programs.tree_dynamics import crba_program, rnea_program
from symdyn.symbolic.tree import derive_tree


def fd_spec(equations):
    reserved = [*equations.q, *equations.v, *equations.a, *equations.tau]
    zeros = [sympy.Integer(0)] * equations.robot.nv
    mass = crba_program(equations.robot, equations.q, Program("wm", reserved))
    bias = rnea_program(equations.robot, equations.q, equations.v, zeros,
                        program=Program("wh", reserved))
    return forward_dynamics_spec(equations, reserved, mass, bias)


@lru_cache(maxsize=None)
def automatic():
    """(equations of the branching tree, its fd spec by "auto": the L^T D L here)."""
    equations = derive_tree(branching_fixed_tree())
    return equations, fd_spec(equations)


def test_the_manifest_says_what_was_emitted():
    equations, automatic_spec = automatic()
    forced = fd_spec(replace(equations, fd_method="aba"))
    assert dict(automatic_spec.manifest_fields)["fd_method"] == "ltdl"
    for spec, method in ((forced, "aba"), (automatic_spec, "ltdl")):
        document = manifest_document(equations, SimpleNamespace(functions=[spec], split={}))
        assert document["fd_method"] == method
        assert document["fd_factorisation"] == DESCRIPTIONS[method]
        assert set(document["fd_operation_counts"]) == (
            {"aba"} if spec is forced else {"aba", "ltdl"})


def test_a_module_without_fd_says_nothing_of_it():
    equations, spec = automatic()
    document = manifest_document(equations, SimpleNamespace(functions=[replace(
        spec, name="other", manifest_fields=())], split={}))
    assert "fd_method" not in document


def test_no_module_level_state():
    names = [name for name, value in vars(tree_forward_dynamics).items()
             if isinstance(value, (dict, list, set)) and not name.startswith("__")
             and name != "DESCRIPTIONS"]
    assert names == []
