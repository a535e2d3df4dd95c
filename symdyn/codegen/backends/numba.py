"""The numba backend: a plain module of ``@numba.njit(cache=True)`` functions, templates
in ``templates/numba``."""
from __future__ import annotations

from sympy.printing.pycode import PythonCodePrinter

from ..printers import PYTHON_SETTINGS, SlotPrinting
from .base import Backend


class NumbaPrinter(SlotPrinting, PythonCodePrinter):
    """Python (for ``numba.njit``) using the ``math`` module, symbols mapped to slots."""

    functions = {"sin": "math.sin", "cos": "math.cos", "tan": "math.tan", "exp": "math.exp",
                 "log": "math.log", "sqrt": "math.sqrt", "atan2": "math.atan2",
                 "Abs": "abs", "sign": "_sign"}

    def __init__(self, slots: dict):
        super().__init__(slots, PYTHON_SETTINGS)

    def _print_sign(self, expression):
        return f"_sign({self._print(expression.args[0])})"

    def _print_Float(self, expression):
        return repr(float(expression))

    def _print_Rational(self, expression):
        return repr(float(expression))


class NumbaBackend(Backend):
    """Functions ``NAME(q, ..., params)``, ``NAME_into(..., out)`` and ``NAME_batch``."""

    name = "numba"
    templates = (("numba/module.py.jinja", "{name}_numba.py"),)

    def printer(self, slots):
        return NumbaPrinter(slots)

    def call_strings(self, inputs, sizes, size, has_params):
        names = list(inputs) + (["params"] if has_params else [])
        batch = [f"{name}[k]" for name in inputs] + (["params"] if has_params else [])
        return {"signature": ", ".join(names), "arguments": ", ".join(names),
                "batch_call": ", ".join(batch)}
