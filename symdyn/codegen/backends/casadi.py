"""The CasADi backend: a plain Python module that builds ``casadi.Function`` objects from
SX, templates in ``templates/casadi``.

The generated module imports casadi only (never symdyn).  Each function's straight-line
program is printed as Python over SX scalars (``casadi.sin(q[0])``), so a Function has
the same operations as the C function, and CasADi's own AD, ``generate()`` and MX calls
work on it.  Rendering the module needs no casadi; only loading it does.
"""
from __future__ import annotations

from sympy.printing.pycode import PythonCodePrinter

from ..printers import PYTHON_SETTINGS, SlotPrinting
from .base import PythonFunctionBackend


class CasadiPrinter(SlotPrinting, PythonCodePrinter):
    """Python over ``casadi.SX`` scalars, symbols mapped to slots (``q[0]``)."""

    functions = {"sin": "casadi.sin", "cos": "casadi.cos", "tan": "casadi.tan",
                 "exp": "casadi.exp", "log": "casadi.log", "sqrt": "casadi.sqrt",
                 "atan2": "casadi.atan2", "Abs": "casadi.fabs", "sign": "casadi.sign"}

    def __init__(self, slots: dict):
        super().__init__(slots, PYTHON_SETTINGS)

    def _print_Function(self, expression):
        name = self.functions.get(type(expression).__name__)
        if name is None:
            return super()._print_Function(expression)
        return f"{name}({', '.join(self._print(a) for a in expression.args)})"

    _print_sign = _print_Function

    def _print_Float(self, expression):
        return repr(float(expression))

    def _print_Rational(self, expression):
        return repr(float(expression))


class CasadiBackend(PythonFunctionBackend):
    """``NAME_function()`` returns ``casadi.Function("NAME", [q, ..., params], [...])``
    with named inputs and outputs; ``FUNCTIONS`` maps each name to its builder."""

    name = "casadi"
    templates = (("casadi/module.py.jinja", "{name}_casadi.py"),)

    def printer(self, slots):
        return CasadiPrinter(slots)
