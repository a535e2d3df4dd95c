"""symdyn.symbolic.float_facts: a new Float's facts from the table are the ones SymPy deduces."""
from __future__ import annotations

import random

import sympy

from symdyn.symbolic import float_facts
from symdyn.symbolic.scope import scoped


SYMPYS_OWN = sympy.Float.__dict__["_new"]


def test_sympy_unpatched_after_import_and_patched_inside_derivations():
    import symdyn  # noqa: F401
    import symdyn.codegen.emission  # noqa: F401
    assert float_facts.usable()
    assert sympy.Float.__dict__["_new"] is SYMPYS_OWN and not float_facts.installed()
    seen = []
    with float_facts.active():
        seen.append(float_facts.installed())
        with float_facts.active():                  # nested: restored at the outermost only
            seen.append(float_facts.installed())
        seen.append(float_facts.installed())
    assert seen == [True, True, True]
    assert sympy.Float.__dict__["_new"] is SYMPYS_OWN


def test_restored_after_an_exception_and_on_inside_symdyns_entry_points(monkeypatch):
    from symdyn.codegen import emission
    from symdyn.programs.optimisation import optimise
    from symdyn.symbolic import derivation

    @scoped
    def failing():
        assert float_facts.installed()
        raise ValueError("inside")

    try:
        failing()
    except ValueError:
        pass
    assert sympy.Float.__dict__["_new"] is SYMPYS_OWN
    seen = []
    monkeypatch.setattr(derivation.registry, "slot",
                        lambda *_: lambda *_: seen.append(float_facts.installed()))
    derivation.derive(object())
    monkeypatch.setattr(emission.registry, "slot",
                        lambda *_: lambda *_: seen.append(float_facts.installed()) or [])
    monkeypatch.setattr(emission, "split_functions", lambda functions, *_: (functions, {}))
    emission.OptimisedModule(object())
    assert seen == [True, True]
    assert sympy.Float.__dict__["_new"] is SYMPYS_OWN
    x = sympy.Symbol("x", real=True)
    expressions = [sympy.sin(x) * sympy.Float(0.3) + sympy.sin(x) ** 2 * sympy.Float(-1.7)]
    unpatched = optimise.__wrapped__(expressions)       # SymPy's own facts throughout
    assert optimise(expressions) == unpatched and sympy.Float.__dict__["_new"] is SYMPYS_OWN


def test_table_facts_equal_sympys_own_over_many_values():
    generator = random.Random(27)
    values = [generator.uniform(-1.0, 1.0) * 10.0 ** generator.randint(-300, 300)
              for _ in range(300)]
    values += [0.5, -0.5, 1.5, -2.25, 1.0e-320, -4.9e-324, 9.81, -0.001]
    with float_facts.active():
        _compare(values, checked_least=150)
    for value in values[:20]:                       # outside: SymPy's own, facts unfilled
        number = sympy.Float(value)
        assert number._assumptions is Float_default()


def _compare(values, checked_least):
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
    assert checked > checked_least


def Float_default():
    return sympy.Float.default_assumptions


def test_arithmetic_results_and_answers_unchanged():
    with float_facts.active():
        _arithmetic()
    _arithmetic()


def _arithmetic():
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
