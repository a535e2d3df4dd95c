"""symdyn.symbolic.float_facts: a new Float's facts from the table are the ones SymPy deduces."""
from __future__ import annotations

import random

import sympy

from symdyn.symbolic import float_facts


def test_installed_with_symdyn_symbolic():
    assert float_facts.installed()
    assert float_facts.install()                    # a second call changes nothing


def test_table_facts_equal_sympys_own_over_many_values():
    generator = random.Random(27)
    values = [generator.uniform(-1.0, 1.0) * 10.0 ** generator.randint(-300, 300)
              for _ in range(300)]
    values += [0.5, -0.5, 1.5, -2.25, 1.0e-320, -4.9e-324, 9.81, -0.001]
    checked = 0
    for value in values:
        number = sympy.Float(value)
        mpf = number._mpf_
        if not (mpf[1] and mpf[2] < 0):             # zero or integer-valued: SymPy's own
            assert number._assumptions is Float_default()
            continue
        checked += 1
        own = float_facts.sympy_facts(mpf)
        assert dict(number._assumptions) == own, value
        assert float_facts.facts_of(number) == own, value
    assert checked > 150


def Float_default():
    return sympy.Float.default_assumptions


def test_arithmetic_results_and_answers_unchanged():
    a, b = sympy.Float(0.3), sympy.Float(-2.1)
    product, total = a * b, a + b
    assert isinstance(product, sympy.Float) and product.is_negative and not product.is_zero
    assert total.is_negative and total.is_finite and total.is_integer is False
    three = sympy.Float(1.5) * 2                    # integer-valued: left to SymPy
    assert three._assumptions is Float_default() and three.is_integer is None
    assert sympy.Float(0.0).is_zero
    x = sympy.Symbol("x", real=True)
    assert sympy.srepr(sympy.Float(0.25) * x + sympy.Float(-0.75) * x) == sympy.srepr(
        sympy.Float(-0.5) * x)
