"""programs.subset_search gives the substitutions of SymPy's own subset search (opt_cse)."""
from __future__ import annotations

import importlib

import pytest
import sympy

from helpers import derived, derived_random
from symdyn.codegen.emission import OptimisedModule
from symdyn.programs import optimisation
from symdyn.programs.subset_search import _leads_with_minus, subset_substitutions

CSE = importlib.import_module("sympy.simplify.cse_main")


def _form(value):
    """A substitution's value, comparable (SymPy's Unevaluated has no equality)."""
    if isinstance(value, CSE.Unevaluated):
        return value.func, tuple(_form(argument) for argument in value.args)
    return value


def assert_as_sympys(expressions):
    ours, theirs = subset_substitutions(expressions), CSE.opt_cse(expressions, "none")
    assert list(ours) == list(theirs)              # the same keys, in the same order
    assert all(_form(ours[key]) == _form(theirs[key]) for key in theirs)


def unevaluated_and_other_nodes() -> list:
    """Unevaluated products (as model/mimic.py builds them), functions, powers, a sign."""
    x, y, z = sympy.symbols("x y z", real=True)
    product = sympy.Mul(2, x + y, evaluate=False)
    return [product * z + x * y, sympy.Mul(y, x, evaluate=False) + x * y * z,
            sympy.Mul(x, x, evaluate=False) - 3 * x * z, sympy.Mul(1, x, z, evaluate=False),
            -x * y + sympy.cos(x) * y - sympy.cos(x) * z, 1 / (x + y) ** 2 + x * y * z,
            sympy.sign(y) * (-2.5 * x * z) + 2.5 * x * z * y]


def test_unevaluated_products_and_other_nodes_as_sympy():
    x, y, z = sympy.symbols("x y z", real=True)
    assert_as_sympys(unevaluated_and_other_nodes())
    a, b = sympy.symbols("a b", commutative=False)
    assert_as_sympys([a * b * x + x * y, b * a * x - x * y * z])        # SymPy's own, whole


@pytest.mark.parametrize("model", ["planar2r", "random"])
def test_the_searches_of_an_emission_as_sympys(model, monkeypatch):
    """Every search of a whole emission (C, fk, V, dtau ...); a mimic robot's unevaluated
    products are the first test's."""
    eom = derived("planar2r") if model == "planar2r" else derived_random(5, 2, "modified")
    searched = []

    def recorded(expressions):
        searched.append(list(expressions))
        return subset_substitutions(expressions)

    monkeypatch.setattr(optimisation, "subset_substitutions", recorded)
    OptimisedModule(eom)
    assert len(searched) >= 3
    for expressions in searched:
        assert_as_sympys(expressions)
    sums = {node for expressions in searched for expression in expressions
            for node in sympy.preorder_traversal(expression) if node.is_Add}
    assert_tie_breaks_as_sympys(sums)


def assert_tie_breaks_as_sympys(sums):
    for total in sums:
        assert _leads_with_minus(total) == bool(total.sort_key() < (-total).sort_key()), total


def test_the_tie_break_of_sums_as_sympys():
    x, y, z = sympy.symbols("x y z", real=True)
    c, s = sympy.cos(x), sympy.sin(y)
    sums = [x - y, y - x, 2.5 * x * y - 1.5 * z, -2.5 * x * y + 1.5 * z, c * s - s ** 2,
            -c * s + s ** 2 * z, 1 - 2 * x, 2 * x - 1, -1.5 + x, sympy.sqrt(2) * x - x,
            x * y ** 2 - x ** 2 * y, -x * y ** 2 + x ** 2 * y, c - s, s - c, x ** -1 - y,
            sympy.pi - x, x - sympy.pi, -0.25 * x * c + 0.75 * y * s + c * s - x * y,
            sympy.Dummy("d") - x, x * z - y * z + 2 - x * y]
    assert_tie_breaks_as_sympys(sums)
