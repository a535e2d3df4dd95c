"""The C backend: self-contained C99 (only <math.h>), templates in ``templates/c``.

``NAME_dynamics.c`` includes the translation units (:mod:`symdyn.codegen.units`), which
include ``NAME_support.h``; the runtime compiles each unit on its own."""
from __future__ import annotations

from sympy.printing.c import C99CodePrinter

from ..printers import SlotPrinting, float_text
from .base import Backend


class CPrinter(SlotPrinting, C99CodePrinter):
    """C99 with symbols mapped to array slots."""

    functions = {"sin": "sin", "cos": "cos", "tan": "tan", "exp": "exp", "log": "log",
                 "sqrt": "sqrt", "atan2": "atan2", "Abs": "fabs", "sign": "symdyn_sign"}

    def _print_sign(self, expression):
        return f"symdyn_sign({self._print(expression.args[0])})"

    def _print_Float(self, expression):
        return float_text(expression)


class CBackend(Backend):
    """Functions ``void NAME(const double *q, ..., const double *params, double *out)`` and
    ``NAME_batch(long count, ...)`` over states stored one after another."""

    name = "c"
    templates = (("c/dynamics.c.jinja", "{name}_dynamics.c"),
                 ("c/dynamics.h.jinja", "{name}_dynamics.h"),
                 ("c/support.h.jinja", "{name}_support.h"))
    blocked = True
    unit_template = "c/unit.c.jinja"
    unhashed_templates = ("c/support.h.jinja",)

    def printer(self, slots):
        return CPrinter(slots)

    def header_name(self, robot_name: str) -> str:
        """The header a C program includes to call the module: the file of
        ``c/dynamics.h.jinja`` (``NAME_dynamics.h``)."""
        return dict(self.templates)["c/dynamics.h.jinja"].format(name=robot_name)

    def call_strings(self, inputs, sizes, size, has_params):
        arguments = [f"const double *{name}" for name in inputs]
        batch = [f"{name} + k * {length}" for name, length in zip(inputs, sizes)]
        if has_params:
            arguments.append("const double *params")
            batch.append("params")
        arguments.append("double *out")
        batch.append(f"out + k * {size}")
        names = list(inputs) + (["params"] if has_params else [])
        return {"signature": ", ".join(arguments), "arguments": ", ".join(names),
                "batch_call": ", ".join(batch)}

    def block_slot(self, vector, index, per_state):
        if index is None:
            return f"{vector}[k]"
        if not per_state:
            return f"{vector}[{index}]"
        return f"{vector}[{index} * SYMDYN_BLOCK + k]"
