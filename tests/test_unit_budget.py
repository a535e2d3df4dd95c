"""The per-unit operation budget of symdyn/codegen/splitting.py (issue 23): gcc's time and
memory are per translation unit, the split threshold is per function, so a unit whose whole
functions together exceed ``UNIT_BUDGET`` has its largest splittable functions split until
the rest fits (TALOS's ``derivatives`` unit: dtau whole, below the per-function threshold).
On synthetic programs of known size (a chain of additions), with small thresholds; the
split itself (pieces give the whole function's bits) is tests/test_function_splitting.py's.
"""
from __future__ import annotations

import sympy

from symdyn.codegen import splitting
from symdyn.codegen.functions import FunctionSpec
from symdyn.codegen.units import unit_group
from symdyn.programs.optimisation import Block

Q = sympy.symbols("q0:4")


def _function(name: str, operations: int, unit: str = "core", **fields):
    """A function of ``operations`` additions (one output, a chain of temporaries)."""
    symbols = sympy.symbols(f"{name}_0:{operations}")
    assignments = tuple((symbol, (symbols[index - 1] if index else Q[0]) + Q[1])
                        for index, symbol in enumerate(symbols))
    block = Block(assignments, (symbols[-1],))
    assert block.operation_counts()["total"] == operations
    return FunctionSpec(name, ("q",), (1,), (), name, sizes=(4,), block=block, unit=unit,
                        **fields)


def _split(functions, **thresholds):
    return splitting.split_functions(functions, {spec.name: spec.block for spec in functions},
                                     unit_group,
                                     {name for spec in functions for name in spec.calls},
                                     **thresholds)


def test_a_unit_over_its_budget_has_its_largest_functions_split():
    """Three functions below the per-function threshold (100) in one unit of 140
    operations against a budget of 90: the largest (60) is split, in ceil(60 / 25) = 3
    pieces, and the rest (80) fits; the other unit (70) is untouched."""
    functions = [_function("small", 30), _function("large", 60), _function("middle", 50),
                 _function("elsewhere", 70, unit="derivatives")]
    written, split = _split(functions, least=100, piece=25, budget=90)
    assert split == {"large": 3}
    assert [spec.name for spec in written] == [spec.name for spec in functions]
    written, split = _split(functions, least=100, piece=25, budget=50)
    assert split == {"large": 3, "middle": 2, "elsewhere": 3}


def test_a_unit_within_its_budget_is_written_as_before():
    functions = [_function("small", 30), _function("large", 60)]
    written, split = _split(functions, least=100, piece=25, budget=90)
    assert split == {} and written == functions
    assert _split(functions, least=50, piece=25, budget=1000)[1] == {"large": 3}


def test_the_budget_splits_no_called_function_nor_an_epilogue_and_drops_early_stores():
    """What cannot be split counts towards the unit but stays whole: a function another
    calls (its caller's blocked kernel calls its blocked kernel) and one with an epilogue;
    an ``early_stores`` function is split with its stores at the end."""
    functions = [_function("callee", 80), _function("solver", 70, epilogue="cholesky_solve",
                                                    calls=("callee",)),
                 _function("marked", 20, early_stores=True), _function("plain", 10)]
    written, split = _split(functions, least=1000, piece=25, budget=100)
    assert split == {"marked": 2, "plain": 2}
    assert not any(spec.early_stores for spec in written)
    written, split = _split(functions, least=1000, piece=25, budget=160)
    assert split == {"marked": 2} and written[3] is functions[3]


def test_emission_applies_the_budget(monkeypatch):
    """The module every backend renders splits by the budget (OptimisedModule.split), not by
    the per-function threshold only."""
    from symdyn.codegen.emission import OptimisedModule
    monkeypatch.setattr(splitting, "SPLIT_LEAST", 100)
    monkeypatch.setattr(splitting, "PIECE_OPERATIONS", 25)
    monkeypatch.setattr(splitting, "UNIT_BUDGET", 90)
    functions = [_function("small", 30), _function("large", 60), _function("middle", 50)]
    assert OptimisedModule(None, functions).split == {"large": 3}
    monkeypatch.setattr(splitting, "UNIT_BUDGET", 140)
    assert OptimisedModule(None, functions).split == {}


def test_solo12_stays_whole():
    """Solo12's largest unit (its core with two contact sets and two task frames, 56 816
    operations) is within the budget: split, its functions run 11 to 13 % slower (the
    shared module of the suite, emitted once for every test that uses it)."""
    import json

    from tree_helpers import solo12_module
    folder = solo12_module()
    units = json.loads((folder / "manifest.json").read_text())["units"]["c"]
    assert units and not any(unit.get("parts") for unit in units)
