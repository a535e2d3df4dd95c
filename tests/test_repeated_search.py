"""programs.repeated_search gives what SymPy's own repeated-subexpression search (tree_cse,
order "none") gives: the same replacements, in order, and the same reduced expressions."""
from __future__ import annotations

import importlib

import pytest
import sympy

from helpers import derived, derived_random
from symdyn.codegen.emission import OptimisedModule
from symdyn.programs import optimisation
from symdyn.programs.repeated_search import repeated_substitutions
from symdyn.programs.subset_search import subset_substitutions
from test_subset_substitutions import unevaluated_and_other_nodes

CSE = importlib.import_module("sympy.simplify.cse_main")


def assert_as_sympys(expressions, opt_subs):
    taken = set().union(*(sympy.sympify(e).free_symbols for e in expressions))
    ours = repeated_substitutions(
        expressions, sympy.numbered_symbols("t", real=True, exclude=taken), dict(opt_subs))
    theirs = CSE.tree_cse(expressions, sympy.numbered_symbols("t", real=True, exclude=taken),
                          dict(opt_subs), order="none")
    assert sympy.srepr(ours) == sympy.srepr(theirs)


def test_unevaluated_products_and_other_nodes_as_sympy():
    x, y, z = sympy.symbols("x y z", real=True)
    expressions = unevaluated_and_other_nodes() + [
        sympy.Tuple(x * y, x * y * z), sympy.cos(x * y) * sympy.sin(x * y) + x * y]
    for opt_subs in ({}, subset_substitutions(expressions)):
        assert_as_sympys(expressions, opt_subs)
    a, b = sympy.symbols("a b", commutative=False)
    assert_as_sympys([a * b * x + x * y, b * a * x - x * y * z, a * b * x], {})


@pytest.mark.parametrize("model", ["planar2r", "random"])
def test_the_searches_of_an_emission_as_sympys(model, monkeypatch):
    """Every search of a whole emission (M, C, tau, h, fk, V, dtau ...), with and without
    the subset search's substitutions."""
    eom = derived("planar2r") if model == "planar2r" else derived_random(5, 2, "modified")
    searched = []

    def recorded(expressions, symbols, opt_subs=None):
        searched.append((list(expressions), dict(opt_subs or {})))
        return repeated_substitutions(expressions, symbols, opt_subs)

    monkeypatch.setattr(optimisation, "repeated_substitutions", recorded)
    OptimisedModule(eom)
    assert len(searched) >= 5 and any(opt_subs for _, opt_subs in searched)
    for expressions, opt_subs in searched:
        assert_as_sympys(expressions, opt_subs)
