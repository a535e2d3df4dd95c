"""Reading values out of a parsed robot file, with errors that name the file, link and key.

Shared by every robot-file format (:mod:`symdyn.io.manipulator_file`,
:mod:`symdyn.io.quadrotor_file`): a value is a number or a whitelist expression
(:mod:`symdyn.io.expressions`), never evaluated code.  After evaluation every number is
real, finite and within ``MAX_MAGNITUDE`` (so that no derived constant overflows a double),
or the file is refused with the key named (:func:`value_problem`).
"""
from __future__ import annotations

import math
import warnings

import numpy as np
import sympy

from ..errors import ExpressionError, InertiaWarning, RobotFileError, bounded_repr
from ..files import MAX_NAME_LENGTH, NAME_PATTERN
from ..model.inertia import judge_inertia
from .expressions import to_expression

#: Largest magnitude of a number in a robot file (and of any constant inside an expression).
MAX_MAGNITUDE = 1e15


def numeric_value(expression) -> float | None:
    """``float(expression)``, or None if it has free symbols."""
    if expression.free_symbols:
        return None
    return float(expression)


def _number_problem(node) -> str | None:
    """Why a SymPy number (no free symbols) is not a usable real double, or None."""
    try:
        number = complex(node.evalf(30, chop=True))
    except (TypeError, ValueError, ArithmeticError, RecursionError):
        return "the value cannot be evaluated to a number"
    if number.imag != 0:
        return (f"the value is not real ({number.real:.6g}{number.imag:+.6g}j; a root of a "
                "negative number?)")
    real = number.real
    if not math.isfinite(real) or abs(real) > MAX_MAGNITUDE:
        return f"the value is beyond ±{MAX_MAGNITUDE:g}"
    if real == 0 and not node.is_zero:
        return "the value is too small for double precision (it would be 0)"
    return None


def value_problem(expression) -> str | None:
    """Why an evaluated robot-file value is unusable, or None.

    A number must be real, finite and within ±``MAX_MAGNITUDE``; an expression with free
    symbols must not contain a number that is not (``sqrt(-2)*m``, ``1e999*l``)."""
    if expression.has(sympy.zoo, sympy.nan, sympy.oo, -sympy.oo):
        return "the value is not finite"
    if not expression.free_symbols:
        return _number_problem(expression)
    for node in sympy.preorder_traversal(expression):
        if node.free_symbols:
            continue
        if node.is_Number or node.is_Pow or node.is_Function or node is sympy.I:
            problem = _number_problem(node)
            if problem is not None:
                return problem.replace("the value", f"the number {bounded_repr(str(node))}")
    return None


class Reader:
    """Reads values with errors that carry the file, link and key.

    ``strict``: refuse inertia tensors that break the triangle inequality instead of
    warning about them (:meth:`inertia`)."""

    def __init__(self, path: str, strict: bool = False):
        self.path = path
        self.strict = strict
        #: an identified parameter set marked as not physically consistent
        #: (``identified: {physically_consistent: false}``): its physical problems are
        #: collected into one warning instead of refused (:meth:`physical`)
        self.unphysical_allowed = False
        self.unphysical: list = []

    def physical(self, problem: str, link=None, key=None) -> None:
        """A value no body can have (a negative mass, an indefinite inertia, negative
        friction): refused, unless the file is an identified set marked as not physically
        consistent (and not ``strict``), where it is collected for :meth:`warn_unphysical`."""
        if not self.unphysical_allowed or self.strict:
            self.fail(problem, link=link, key=key)
        self.unphysical.append(str(RobotFileError(problem, link=link, key=key)))

    def warn_unphysical(self) -> None:
        """One warning for all the collected physical problems of an identified set."""
        if not self.unphysical:
            return
        more = f" and {len(self.unphysical) - 1} more" if len(self.unphysical) > 1 else ""
        warnings.warn(f"{self.path}: an identified parameter set that is not physically "
                      f"consistent ({self.unphysical[0]}{more}): loaded anyway, its torques "
                      "are the identified ones but M(q) may not be positive definite "
                      "(identify --physical writes a consistent set; --strict refuses it)",
                      InertiaWarning, stacklevel=4)

    def fail(self, message, link=None, key=None):
        raise RobotFileError(message, path=self.path, link=link, key=key)

    def unknown_keys(self, mapping, allowed, link=None, prefix=""):
        for key in mapping:
            if key not in allowed:
                self.fail(f"unknown key (allowed: {', '.join(sorted(allowed))})",
                          link=link, key=f"{prefix}{key}")

    def name(self, raw, key="name") -> str:
        """A model name: ``[a-z][a-z0-9_]*``, the whole string, at most ``MAX_NAME_LENGTH``
        characters (also the C prefix, the module name and the folder name)."""
        if (not isinstance(raw, str) or not NAME_PATTERN.fullmatch(raw)
                or len(raw) > MAX_NAME_LENGTH):
            self.fail(f"expected a name matching [a-z][a-z0-9_]* of at most "
                      f"{MAX_NAME_LENGTH} characters, got {bounded_repr(raw)}", key=key)
        return raw

    def value(self, raw, link=None, key=None):
        """A number or whitelist expression: real, finite and within ±``MAX_MAGNITUDE``
        (:func:`value_problem`)."""
        try:
            expression = to_expression(raw)
            problem = value_problem(expression)
        except ExpressionError as error:
            self.fail(f"bad expression: {error}", link=link, key=key)
        except (RecursionError, ArithmeticError, TypeError, ValueError, MemoryError) as error:
            self.fail(f"cannot evaluate {bounded_repr(raw)}: {type(error).__name__}",
                      link=link, key=key)
        if problem is not None:
            self.fail(problem, link=link, key=key)
        return expression

    def vector(self, raw, length, link=None, key=None):
        if not isinstance(raw, (list, tuple)) or len(raw) != length:
            self.fail(f"expected a list of {length} values, got {bounded_repr(raw)}",
                      link=link, key=key)
        return tuple(self.value(v, link, f"{key}[{i}]") for i, v in enumerate(raw))

    def mapping(self, raw, link, key):
        if not isinstance(raw, dict):
            self.fail(f"expected a mapping, got {bounded_repr(raw)}", link=link, key=key)
        return raw

    def inertia(self, inertia: sympy.Matrix, link=None, key="inertia") -> None:
        """Refuse a numeric inertia tensor that cannot be a body's, and warn of one that is
        indefinite by rounding or breaks the triangle inequality
        (:func:`symdyn.model.inertia.judge_inertia`; :class:`~symdyn.errors.InertiaWarning`,
        an error when ``strict``)."""
        try:
            problem, message = judge_inertia(inertia)
        except (np.linalg.LinAlgError, ArithmeticError, TypeError, ValueError):
            problem = "the inertia tensor cannot be checked numerically (entries too large?)"
            self.fail(problem, link=link, key=key)
        if problem is not None:
            self.physical(problem, link=link, key=key)
            return
        if message is None or self.unphysical_allowed:
            return
        if self.strict:
            self.fail(f"{message} (refused: strict)", link=link, key=key)
        warning = RobotFileError(f"{message}; loaded anyway (strict=True or --strict "
                                 "refuses it)", path=self.path, link=link, key=key)
        warnings.warn(str(warning), InertiaWarning, stacklevel=2)
