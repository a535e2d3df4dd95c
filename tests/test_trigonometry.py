"""Exact trigonometric rewriting used on the code path (values must not change)."""
import numpy as np
import sympy

from helpers import derived
from symdyn.dag_evaluation import DagEvaluator
from symdyn.trigonometry import compact_forms, pythagorean_reduce


def test_pythagorean_identity_cancels():
    a, b = sympy.symbols("a b", real=True)
    assert pythagorean_reduce(sympy.sin(a) ** 2 + sympy.cos(a) ** 2) == 1
    reduced = pythagorean_reduce(sympy.sin(a) ** 4 * sympy.cos(b) + sympy.sin(b))
    assert not any(p.is_Pow and isinstance(p.base, sympy.sin) and p.exp >= 2
                   for p in sympy.preorder_traversal(reduced))
    for x, y in [(0.3, -1.2), (2.0, 0.5)]:
        original = np.sin(x) ** 4 * np.cos(y) + np.sin(y)
        assert float(reduced.subs({a: x, b: y})) == __import__("pytest").approx(original,
                                                                               rel=1e-14)


def test_compact_forms_keep_values():
    eom = derived("puma560", "lagrange")
    entries = list(eom.M) + list(eom.g)
    compact = compact_forms(entries)
    rng = np.random.default_rng(3)
    values = dict(zip(eom.q, rng.uniform(-2, 2, (6, 10))))
    before, after = DagEvaluator(values), DagEvaluator(values)
    for original, reduced in zip(entries, compact):
        np.testing.assert_allclose(after(reduced) * np.ones(10), before(original) * np.ones(10),
                                   rtol=1e-12, atol=1e-13)
