"""Printing optimised blocks: the fast printer shared by every backend.

A symbol prints as its array slot (``q[2]``, ``params[0]``); temporaries print by name.
``sign`` prints as a helper that the templates define.  Powers reaching the printer have
already been rewritten (see :mod:`symdyn.programs.optimisation`).  Each backend's own
SymPy printer (:mod:`symdyn.codegen.backends`) fixes function names and handles the rare
node the fast printer does not know.
"""
from __future__ import annotations

import sympy


def slot_map(eom_inputs: dict) -> dict:
    """``{symbol: "name[index]"}`` for each input vector ``{name: symbols}``."""
    mapping = {}
    for name, symbols in eom_inputs.items():
        for index, symbol in enumerate(symbols):
            mapping[symbol] = f"{name}[{index}]"
    return mapping


#: The settings of the Python-printing backends' SymPy printers (numba, CasADi, JAX).
PYTHON_SETTINGS = {"standard": "python3", "fully_qualified_modules": True}


class SlotPrinting:
    """What every backend's SymPy printer shares, mixed in before the SymPy printer
    (``class CPrinter(SlotPrinting, C99CodePrinter)``): the symbols of the input vectors
    printed as their array slots (``slots``: symbol -> text, :func:`slot_map`), which
    :class:`FastPrinter` reads too; any other symbol by name."""

    def __init__(self, slots: dict, settings: dict | None = None):
        super().__init__(settings)
        self.slots = slots

    def _print_Symbol(self, expression):
        slot = self.slots.get(expression)
        return slot if slot is not None else super()._print_Symbol(expression)


_ADD, _MUL, _ATOM = 1, 2, 3


def float_text(value: float) -> str:
    """A float as C and Python read it back exactly (``repr``, with ``.0`` where it would
    print as an integer)."""
    text = repr(float(value))
    return text if ("." in text or "e" in text or "n" in text) else text + ".0"


class FastPrinter:
    """Prints the small post-CSE expressions of a block about ten times faster than SymPy's
    printers: sums, products, quotients, numbers, symbols and the calls of
    ``printer.functions``; anything else is handed to ``printer`` (a backend's printer),
    which also fixes the function names and symbol slots."""

    def __init__(self, printer):
        self.printer = printer
        self.slots = printer.slots
        self.functions = printer.functions

    def doprint(self, expression) -> str:
        return self._code(expression)[0]

    def _wrapped(self, expression, level: int) -> str:
        text, precedence = self._code(expression)
        return text if precedence >= level else f"({text})"

    def _code(self, node):
        if isinstance(node, sympy.UnevaluatedExpr):
            return self._code(node.args[0])
        if node.is_Symbol:
            slot = self.slots.get(node)
            return (slot if slot is not None else node.name), _ATOM
        if node.is_Integer:
            return str(int(node)), (_ATOM if node >= 0 else _ADD)
        if node.is_Rational or node.is_Float:
            text = float_text(node)
            return text, (_ATOM if not text.startswith("-") else _ADD)
        if node.is_Add:
            return self._add(node), _ADD
        if node.is_Mul:
            return self._mul(node)
        if node.is_Pow:
            return self._pow(node)
        if node.is_Function and type(node).__name__ in self.functions:
            arguments = ", ".join(self._code(a)[0] for a in node.args)
            return f"{self.functions[type(node).__name__]}({arguments})", _ATOM
        return f"({self.printer.doprint(node)})", _ATOM

    def _add(self, node) -> str:
        pieces = []
        for index, term in enumerate(node.args):
            negated = _negated(term)
            if negated is None:
                body = self._wrapped(term, _ADD)
            else:
                body = self._negated_code(negated, _MUL)
            if index == 0:
                pieces.append(body if negated is None else f"-{body}")
            else:
                pieces.append(f" + {body}" if negated is None else f" - {body}")
        return "".join(pieces)

    def _negated_code(self, negated, level: int) -> str:
        """The code of ``-term`` from :func:`_negated`'s parts, wrapped below ``level``."""
        if isinstance(negated, tuple):
            text, precedence = self._mul_positive(*negated)
        else:
            text, precedence = self._code(negated)
        return text if precedence >= level else f"({text})"

    def _mul(self, node):
        coefficient, factors = _coefficient_and_factors(node)
        if coefficient.is_negative:
            text, _ = self._mul_positive(-coefficient, factors)
            return f"-{text}", _ADD
        return self._mul_positive(coefficient, factors)

    def _mul_positive(self, coefficient, factors):
        numerator, denominator = [], []
        if coefficient != 1:
            numerator.append(self._wrapped(coefficient, _ATOM))
        for factor in factors:
            if factor.is_Pow and factor.exp.is_Integer and factor.exp < 0:
                base = factor.base
                denominator.append(base if factor.exp == -1 else sympy.Pow(base, -factor.exp))
            else:
                numerator.append(self._wrapped(factor, _MUL))
        text = "*".join(numerator) if numerator else "1.0"
        for factor in denominator:
            text += "/" + self._wrapped(factor, _ATOM)
        return text, _MUL

    def _pow(self, node):
        base, exponent = node.base, node.exp
        if exponent == -1:
            return f"1.0/{self._wrapped(base, _ATOM)}", _MUL
        if exponent == sympy.Rational(1, 2):
            return f"{self.functions['sqrt']}({self._code(base)[0]})", _ATOM
        if exponent == sympy.Rational(-1, 2):
            return f"1.0/{self.functions['sqrt']}({self._code(base)[0]})", _MUL
        if exponent.is_Integer and exponent > 1:
            return "*".join([self._wrapped(base, _MUL)] * int(exponent)), _MUL
        if exponent.is_Integer and exponent < -1:
            product = "*".join([self._wrapped(base, _MUL)] * int(-exponent))
            return f"1.0/({product})", _MUL
        return f"({self.printer.doprint(node)})", _ATOM


def _coefficient_and_factors(node):
    """``node.as_coeff_mul()`` of a product, read from its arguments (no SymPy arithmetic,
    no cache): a rational leading factor is the coefficient; a negative float one is -1
    times its absolute value; anything else has the coefficient 1."""
    first = node.args[0]
    if first.is_Number:
        if first.is_Rational:
            return first, node.args[1:]
        if first.is_extended_negative:
            return sympy.S.NegativeOne, (-first, *node.args[1:])
    return sympy.S.One, node.args


def _negated(term):
    """What ``-term`` prints as, for a term that SymPy would print with a minus sign (a
    negative number, or a product with a negative leading number), else None: the
    negated number, the one remaining factor, or ``(coefficient, factors)`` of the
    negated product — what ``Mul.__neg__`` builds, without building it."""
    if term.is_Number:
        return -term if term.is_extended_negative else None
    if not term.is_Mul:
        return None
    first, rest = term.args[0], term.args[1:]
    if not (first.is_Number and first.is_extended_negative):
        return None
    if first.is_Rational:
        if first == -1:
            return rest[0] if len(rest) == 1 else (sympy.S.One, rest)
        return (-first, rest)
    return (sympy.S.One, (-first, *rest))        # a float leads: it stays a factor


def symbol_name(symbol) -> str:
    """``str(symbol)``: a plain Symbol's name read directly (SymPy's ``str`` sets up a
    printer for each call, a tenth of the printing time of a block's temporaries)."""
    return symbol.name if type(symbol) is sympy.Symbol else str(symbol)


def print_block(printer, block) -> tuple[list, list]:
    """Printed ``(temporaries, outputs)``: ``[(name, code)]`` and ``[code]``."""
    fast = FastPrinter(printer)
    temporaries = [(symbol_name(symbol), fast.doprint(value))
                   for symbol, value in block.assignments]
    outputs = [fast.doprint(value) for value in block.outputs]
    return temporaries, outputs
