"""What every check shares: :class:`Check`, the relative error, random parameter values
and random states (fixed seeds)."""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

DEFAULT_TOLERANCE = 1e-9
#: Batched (blocked) against single-state results, relative to each state's largest entry:
#: the C backend's blocked entry points evaluate sin and cos by polynomials.
BATCH_TOLERANCE = 1e-13


@dataclass(frozen=True)
class Check:
    """One verification: ``error`` is the worst relative error seen."""

    name: str
    error: float
    tolerance: float

    @property
    def passed(self) -> bool:
        return bool(np.isfinite(self.error) and self.error <= self.tolerance)

    def line(self) -> str:
        status = "ok  " if self.passed else "FAIL"
        return f"{status} {self.name:<44s} {self.error:9.2e}  (tolerance {self.tolerance:.0e})"


def relative_error(value, reference) -> float:
    """max |value - reference| / max(max |reference|, 1e-8)."""
    value, reference = np.asarray(value, float), np.asarray(reference, float)
    scale = max(float(np.max(np.abs(reference))) if reference.size else 0.0, 1e-8)
    return float(np.max(np.abs(value - reference))) / scale


def random_parameter_values(robot, seed: int = 0) -> dict:
    """Positive values in [0.5, 2] for each free parameter (lengths, masses, inertias, g)."""
    rng = np.random.default_rng(seed)
    return {name: float(rng.uniform(0.5, 2.0)) for name in robot.parameter_names}


def symbol_values(params, parameters: dict, *given) -> dict:
    """The values of a model's symbols for a DAG evaluator: each free parameter of
    ``params`` (symbols) from ``parameters`` by name, and for each ``(symbols, values)`` of
    ``given`` whose values are not None, the symbols' entries along the values' last axis
    ((n,) or (count, n) arrays)."""
    values = {symbol: parameters[symbol.name] for symbol in params}
    for symbols, array in given:
        if array is not None:
            values.update(zip(symbols, np.moveaxis(np.asarray(array), -1, 0)))
    return values


def random_states(n: int, count: int, seed: int = 0):
    """``count`` states (q, dq, ddq), each (count, n), uniform in [-2, 2]."""
    rng = np.random.default_rng(seed)
    return rng.uniform(-2.0, 2.0, size=(3, count, n))
