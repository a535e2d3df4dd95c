"""Printers for the C and numba backends (subclasses of SymPy's code printers).

A symbol prints as its array slot (``q[2]``, ``params[0]``); temporaries print by name.
``sign`` prints as a helper that the templates define.  Powers reaching the printer have
already been rewritten (see :mod:`symdyn.codegen.optimisation`).
"""
from __future__ import annotations

import sympy
from sympy.printing.c import C99CodePrinter
from sympy.printing.pycode import PythonCodePrinter


def slot_map(eom_inputs: dict) -> dict:
    """``{symbol: "name[index]"}`` for each input vector ``{name: symbols}``."""
    mapping = {}
    for name, symbols in eom_inputs.items():
        for index, symbol in enumerate(symbols):
            mapping[symbol] = f"{name}[{index}]"
    return mapping


class CPrinter(C99CodePrinter):
    """C99 with symbols mapped to array slots."""

    def __init__(self, slots: dict):
        super().__init__()
        self.slots = slots

    def _print_Symbol(self, expression):
        slot = self.slots.get(expression)
        return slot if slot is not None else super()._print_Symbol(expression)

    def _print_sign(self, expression):
        return f"symdyn_sign({self._print(expression.args[0])})"

    def _print_Float(self, expression):
        text = repr(float(expression))
        return text if ("." in text or "e" in text or "n" in text) else text + ".0"


class NumbaPrinter(PythonCodePrinter):
    """Python (for ``numba.njit``) using the ``math`` module, symbols mapped to slots."""

    def __init__(self, slots: dict):
        super().__init__({"standard": "python3", "fully_qualified_modules": True})
        self.slots = slots

    def _print_Symbol(self, expression):
        slot = self.slots.get(expression)
        return slot if slot is not None else super()._print_Symbol(expression)

    def _print_sign(self, expression):
        return f"_sign({self._print(expression.args[0])})"

    def _print_Float(self, expression):
        return repr(float(expression))

    def _print_Rational(self, expression):
        return repr(float(expression))


def print_block(printer, block) -> tuple[list, list]:
    """Printed ``(temporaries, outputs)``: ``[(name, code)]`` and ``[code]``."""
    temporaries = [(str(symbol), printer.doprint(value)) for symbol, value in block.assignments]
    outputs = [printer.doprint(value) for value in block.outputs]
    return temporaries, outputs
