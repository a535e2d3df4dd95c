"""programs.optimisation.constants_to_floats_all: its rebuild (a product whose only change
is its rational coefficient made without Mul's flattening, each shared node once) gives
exactly SymPy's ``xreplace`` of the same constants, on hand-made corner cases and on the
programs of a bundled robot."""
import pytest
import sympy

from helpers import derived
from symdyn.codegen.functions import manipulator_functions
from symdyn.programs import optimisation
from symdyn.programs.optimisation import constants_to_floats_all

x, y, z = sympy.symbols("x y z", real=True)
HALF, THIRD = sympy.Rational(1, 2), sympy.Rational(2159, 5000)


def by_xreplace(expressions, monkeypatch):
    """constants_to_floats_all with SymPy's xreplace for the rebuild."""
    with monkeypatch.context() as patch:
        patch.setattr(optimisation, "_replaced", lambda expression, done: expression.xreplace(
            {key: value for key, value in done.items()}))
        return constants_to_floats_all(expressions)


def assert_same(expressions, monkeypatch):
    ours = constants_to_floats_all(expressions)
    sympys = by_xreplace(expressions, monkeypatch)
    assert [sympy.srepr(e) for e in ours] == [sympy.srepr(e) for e in sympys]


SHARED = THIRD * sympy.cos(x) * y

CORNER_CASES = [
    THIRD * x * y,                                   # the shortcut
    THIRD * sympy.sin(x),
    sympy.Mul(HALF, x + y, evaluate=False),          # two factors, one a sum: distributed
    sympy.Mul(HALF, x + y, z, evaluate=False),
    THIRD * sympy.sqrt(2) * x,                       # a number among the factors: merged
    sympy.sqrt(3) * x,                               # no rational coefficient
    x ** HALF * THIRD,                               # the exponent changes too
    sympy.pi * x * y + THIRD * z,
    SHARED + SHARED * z + sympy.cos(SHARED),         # a subtree shared, visited once
    -THIRD * x + HALF * y * z - 3 * x * y,
    sympy.UnevaluatedExpr(THIRD * x) * y,
    sympy.Mul(THIRD, x, x, evaluate=False),          # unevaluated: bases merged
    sympy.Mul(THIRD, sympy.Mul(x, y, evaluate=False), z, evaluate=False),  # flattened
]


@pytest.mark.parametrize("expression", CORNER_CASES, ids=str)
def test_a_corner_case_is_rebuilt_as_xreplace_does(expression, monkeypatch):
    assert_same([expression, SHARED], monkeypatch)


def test_the_programs_of_a_robot_are_rebuilt_as_xreplace_does(monkeypatch):
    """Every function's program of the SCARA (exact rational constants), as the emission
    hands them to the optimisation."""
    specs = manipulator_functions(derived("scara"), derivatives=False)
    expressions = [e for spec in specs for e in (*spec.expressions,
                                                 *(value for _, value in spec.assignments))]
    assert any(isinstance(e, sympy.Basic) and e.atoms(sympy.Rational) - e.atoms(sympy.Integer)
               for e in expressions)
    assert_same(expressions, monkeypatch)
