"""The common-subexpression search without SymPy's subset search (``optimise(...,
subset_search=False)``, what the manipulators' programs of M, g, tau and h get): the same
values as the program it optimises and as the search with subsets, every repeated
subexpression named once, and what the subset search adds is only the subsets."""
import random

import sympy

from symdyn.programs.optimisation import optimise
from symdyn.programs.program import Program, inline

x, y, z = sympy.symbols("x y z", real=True)


def _program():
    """A small straight-line program with shared products, sums and negations."""
    program = Program("w", (x, y, z))
    s = program.name(sympy.sin(x) * sympy.cos(y))
    c = program.name(sympy.cos(x) * sympy.cos(y))
    u = program.name(s * z + c * y - sympy.Rational(1, 3) * x * y * z)
    v = program.name(-s * z - c * y + x * y)
    outputs = [u * v + s * z, u - v * x * y * z, sympy.sin(x) * sympy.cos(y) * u, x * y * z]
    return program, outputs


def _values(block, point):
    values = dict(point)
    for symbol, value in block.assignments:
        values[symbol] = float(value.xreplace(values))
    return [float(value.xreplace(values)) for value in block.outputs]


def test_the_search_without_subsets_computes_the_same_values():
    program, outputs = _program()
    reference = inline(program.assignments, outputs)
    plain = optimise(outputs, assignments=program.assignments, subset_search=False)
    full = optimise(outputs, assignments=program.assignments)
    rng = random.Random(0)
    for _ in range(5):
        point = {symbol: rng.uniform(-2.0, 2.0) for symbol in (x, y, z)}
        expected = [float(value.xreplace(point)) for value in reference]
        for block in (plain, full):
            got = _values(block, point)
            assert all(abs(a - b) <= 1e-12 * (1.0 + abs(b)) for a, b in zip(got, expected))


def test_every_repeated_subexpression_is_named_once_without_subsets():
    # x*y*z appears whole in two outputs: named once; x*y alone inside one: not a subset
    # of x*y*z to be found without the subset search.
    outputs = [x * y * z + sympy.sin(x * y * z), sympy.cos(x * y * z) * x * y, x * y + z]
    plain = optimise(outputs, subset_search=False)
    values = [value for _, value in plain.assignments]
    assert x * y * z in values
    assert len(values) == len(set(values))
    full = optimise(outputs)
    assert plain.operation_counts()["total"] >= full.operation_counts()["total"]


def test_only_the_subset_search_finds_a_shared_part_of_two_products():
    outputs = [x * y * z, x * y * sympy.sin(z)]
    assert optimise(outputs, subset_search=False).assignments == ()
    assert [value for _, value in optimise(outputs).assignments] == [x * y]
