"""The faster routes of derivation and emission give what the SymPy routes they replace give
(generated/ checks the bundled robots byte for byte; these check the pieces on their own)."""
import sympy

from symdyn.codegen.backends import BACKENDS
from symdyn.codegen.printers import FastPrinter, slot_map
from symdyn.programs.optimisation import constants_to_floats, constants_to_floats_all
from symdyn.symbolic.lagrange import matrix_product

x, y, z = sympy.symbols("x y z", real=True)


def test_matrix_product_equals_sympys_product():
    a = sympy.Matrix([[sympy.cos(x), -sympy.sin(x), 0, sympy.Rational(1, 3)],
                      [sympy.sin(x), sympy.cos(x), 0, 0], [0, 0, 1, y], [0, 0, 0, 1]])
    b = sympy.Matrix([[1, 0, 0, 0.25], [0, sympy.cos(z), -sympy.sin(z), 0],
                      [0, sympy.sin(z), sympy.cos(z), x * y], [0, 0, 0, 1]])
    c = sympy.Matrix([[2, 0, 0, 0], [0, 0, -1, 0], [0, 1, 0, 0], [0, 0, 0, 0]])
    assert matrix_product(a, b, c) == a * b * c
    assert matrix_product(a, b.T) == a * b.T
    assert matrix_product(sympy.Matrix([[x, 0, 1, 0]]), a[:, 3]) == sympy.Matrix([[x, 0, 1, 0]]) * a[:, 3]


def test_constants_become_the_same_doubles_in_one_walk():
    shared = sympy.sqrt(2) * x + sympy.pi * y
    expressions = [shared + sympy.Rational(1, 3), shared * sympy.sqrt(2) / 7,
                   sympy.cos(sympy.pi / 5 + x) * 2, sympy.Integer(3), z]
    assert constants_to_floats_all(expressions) == [constants_to_floats(e) for e in expressions]
    assert not any(node.is_Rational and node.q != 1 or isinstance(node, sympy.NumberSymbol)
                   for e in constants_to_floats_all(expressions)
                   for node in sympy.preorder_traversal(e))


class SympyArithmeticPrinter(FastPrinter):
    """The printer as it was: the sign of a term by SymPy's ``could_extract_minus_sign``
    and ``-term``, the coefficient by ``as_coeff_mul``."""

    def _add(self, node) -> str:
        pieces = []
        for index, term in enumerate(node.args):
            negative = term.could_extract_minus_sign() and (term.is_Number or term.is_Mul)
            body = self._wrapped(-term if negative else term, 1 + (1 if negative else 0))
            if index == 0:
                pieces.append(f"-{body}" if negative else body)
            else:
                pieces.append(f" - {body}" if negative else f" + {body}")
        return "".join(pieces)

    def _mul(self, node):
        coefficient, factors = node.as_coeff_mul()
        if coefficient.is_negative:
            text, _ = self._mul_positive(-coefficient, factors)
            return f"-{text}", 1
        return self._mul_positive(coefficient, factors)


def test_signs_and_coefficients_print_as_before():
    printer = BACKENDS["c"].printer(slot_map({"q": (x, y)}))
    fast, reference = FastPrinter(printer), SympyArithmeticPrinter(printer)
    cases = [x - y, -x - 2 * y, x - sympy.Float(2.5) * y * z, -sympy.Rational(1, 2) * x * y,
             z - sympy.Float(1.0) * x, y - 3, x / (y + z) - y, -x, -sympy.Float(0.5),
             z * (x - y) - sympy.Float(-2.0) * x + sympy.Rational(-3, 4) * sympy.cos(x) / y,
             -(x + y) ** 2 / z - sympy.Float(1e-3) * sympy.sin(y) * x]
    for expression in cases:
        assert fast.doprint(expression) == reference.doprint(expression), expression
    assert fast.doprint(x - sympy.Float(2.5) * y * z) == "q[0] - 2.5*q[1]*z"
