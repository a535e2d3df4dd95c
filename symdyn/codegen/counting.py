"""Operation counts of emitted code, counted from what is emitted.

The numba module of a model performs the arithmetic of the C module in the same order: both
print the same optimised blocks, and the two macro libraries (``templates/c/library.jinja``,
``templates/numba/library.jinja``) spell each special form the same way.  Each function's
``NAME_into`` of that module is run once, as plain Python, over *counting numbers*: values
that carry no number and tally every operation made on them.  Loops run as written, so a
Cholesky solve counts what its loops execute, and a function that calls another generated
function (``dfd`` calls ``dtau``) counts the arithmetic of that call.

What is counted (the rules of :meth:`symdyn.programs.optimisation.Block.operation_counts`):

- ``+`` and binary ``-``: additions; ``*``: multiplications; ``/``: divisions;
- a call of a ``math`` function, ``abs`` or the module's ``_sign``, and a power whose
  exponent is not a positive integer: functions (a positive integer power p: p - 1
  multiplications);
- not counted: negation (folded into an addition or a multiplication), comparisons,
  copies, and an operation whose operands are all constants (literals, or temporaries
  computed from literals only): a compiler folds it.

The inputs and every array the code makes hold counting numbers, and a number it stores
into an array becomes one, so that the arithmetic the emitted loops do on a constant entry
(a zero of M, say) is counted as it runs.  The
comparisons take the common path: ``x > 0`` and ``x >= 0`` are true, ``x < 0`` and
``x <= 0`` false (M positive definite, no rotor clamped); a test of a value's truth is an
error, since no emitted code makes one.
"""
from __future__ import annotations

import builtins
import math
import types

import numpy as np

from ..errors import SymdynError

KINDS = ("multiplications", "additions", "divisions", "functions")


class Tally:
    """The operations counted so far, by kind."""

    def __init__(self):
        self.counts = dict.fromkeys(KINDS, 0)

    def add(self, kind: str, count: int = 1) -> None:
        self.counts[kind] += count

    def result(self) -> dict:
        counts = dict(self.counts)
        counts["total"] = sum(counts[kind] for kind in KINDS)
        return counts


class Counted:
    """A counting number: carries no value; each operation on it is added to ``tally``."""

    __slots__ = ("tally",)

    def __init__(self, tally: Tally):
        self.tally = tally

    def _operation(self, kind: str, count: int = 1) -> Counted:
        self.tally.add(kind, count)
        return self

    def __add__(self, other):
        return self._operation("additions")

    __radd__ = __sub__ = __rsub__ = __add__

    def __mul__(self, other):
        return self._operation("multiplications")

    __rmul__ = __mul__

    def __truediv__(self, other):
        return self._operation("divisions")

    __rtruediv__ = __truediv__

    def __pow__(self, exponent):
        if isinstance(exponent, int) and exponent > 0:
            return self._operation("multiplications", exponent - 1)
        return self._operation("functions")

    def __rpow__(self, base):
        return self._operation("functions")

    def __neg__(self):
        return self

    __pos__ = __neg__

    def __abs__(self):
        return self._operation("functions")

    def __gt__(self, other):
        return True

    __ge__ = __gt__

    def __lt__(self, other):
        return False

    __le__ = __lt__

    def __bool__(self):
        raise SymdynError("emitted code tests the truth of a value; its operations cannot "
                          "be counted")


def _counting_namespace(tally: Tally) -> dict:
    """Globals under which the module's source runs: ``math``, ``numpy`` and ``numba`` as
    the module imports them, replaced by counting stand-ins."""

    def counted(value):
        return value if isinstance(value, Counted) else Counted(tally)

    class Cells(np.ndarray):
        """An object array whose stores become counting numbers."""

        def __setitem__(self, key, value):
            super().__setitem__(key, counted(value))

    def cells(shape):
        """An array of counting numbers (what ``np.empty`` and ``np.zeros`` give)."""
        array = np.empty(shape, dtype=object).view(Cells)
        array.fill(Counted(tally))
        return array

    def function(implementation):
        """``implementation`` counted where an argument is a counting number."""
        def call(*arguments):
            if not any(isinstance(argument, Counted) for argument in arguments):
                return implementation(*arguments)
            tally.add("functions")
            return Counted(tally)
        return call

    counting_math = types.SimpleNamespace(**{
        name: (function(value) if callable(value) else value)
        for name, value in vars(math).items() if not name.startswith("_")})
    counting_numpy = types.SimpleNamespace(empty=cells, zeros=cells, nan=math.nan)
    counting_numba = types.SimpleNamespace(njit=lambda *a, **k: (lambda f: f))
    modules = {"math": counting_math, "numpy": counting_numpy, "numba": counting_numba}

    def import_module(name, *arguments, **keywords):
        if name not in modules:
            raise SymdynError(f"emitted code imports {name}; its operations cannot be counted")
        return modules[name]

    return {"__builtins__": dict(vars(builtins), __import__=import_module),
            "__name__": "symdyn_operation_counts", "_counting_cells": cells,
            "_counting_sign": function(lambda x: float((x > 0) - (x < 0)))}


def count_operations(source: str, functions, parameter_count: int) -> dict:
    """The arithmetic per call of each function of an emitted numba module.

    Parameters
    ----------
    source : str
        The module's text, as emitted (``NAME_into(inputs..., [params,] out)`` for each
        function).
    functions : list of FunctionSpec
        The functions to count: ``name``, ``inputs``, ``sizes`` and ``size`` of each.
    parameter_count : int
        The number of free parameters (0: no ``params`` argument).

    Returns
    -------
    dict
        ``{name: {"multiplications", "additions", "divisions", "functions", "total"}}``.
    """
    code = compile(source, "<emitted numba module>", "exec")
    counts = {}
    for spec in functions:
        tally = Tally()
        namespace = _counting_namespace(tally)
        # our own emitted source, under counting stand-ins: defines its functions only
        exec(code, namespace)  # noqa: S102
        namespace["_sign"] = namespace["_counting_sign"]
        cells = namespace["_counting_cells"]
        arguments = [cells(size) for size in spec.sizes]
        if parameter_count:
            arguments.append(cells(parameter_count))
        namespace[f"{spec.name}_into"](*arguments, cells(spec.size))
        counts[spec.name] = tally.result()
    return counts
