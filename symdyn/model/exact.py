"""Exact numbers for the derivation: decimals as the rationals they are written as, and
angles, axis components and their sines and cosines within 1e-9 of the special values
(multiples of pi/2; 0 and +-1) made exactly those values.

Why: a robot file written ``alpha: 1.5707963267948966`` (what converters write) or
``a: 0.4318`` must give the same, exact cancellations as ``alpha: pi/2`` and the rational
4318/10000; in doubles, cos(alpha) = 6e-17 and sums that cancel leave round-off residue
constants such as 8.67e-19 that cost operations and clutter the LaTeX.  Numbers become
doubles only when code is printed (:func:`symdyn.programs.optimisation.constants_to_floats`).

The rule (docs/DESIGN.md, "Robot file"): a numeric angle within ``TOLERANCE`` of k pi/2
becomes k pi/2 (as a whole: its sine and cosine are never snapped apart from it); a numeric
axis component within ``TOLERANCE`` of 0, 1 or -1 becomes that integer.  A rotation is never
moved by more than ``TOLERANCE`` and never re-read through Euler angles where it was given
as such.  Every other number is taken as given.
"""
from __future__ import annotations

import math
import re

import sympy

from ..errors import ExpressionError

TOLERANCE = 1e-9


_DECIMAL = re.compile(r"^([+-]?)(\d*)(?:\.(\d*))?(?:[eE]([+-]?\d+))?$")
MAX_EXPONENT = 400


def rational_from_decimal(text: str) -> sympy.Rational:
    """The exact rational a decimal numeral stands for: ``"0.4318"`` -> 2159/5000,
    ``"1.5e-3"`` -> 3/2000.

    Raises
    ------
    ExpressionError
        If ``text`` is not a decimal numeral, or its exponent is beyond +-400 (out of the
        range of doubles, and too large to hold exactly).
    """
    match = _DECIMAL.match(text.strip())
    if match is None or not (match.group(2) or match.group(3)):
        raise ExpressionError(f"not a decimal number: {text!r}")
    sign, whole, fraction, exponent = match.groups()
    fraction = fraction or ""
    power = int(exponent or 0) - len(fraction)
    if abs(int(exponent or 0)) > MAX_EXPONENT:
        raise ExpressionError(f"{text!r} is beyond the range of doubles (exponent over "
                         f"{MAX_EXPONENT})")
    digits = int((whole or "0") + fraction)
    value = sympy.Integer(digits) * sympy.Integer(10) ** power
    return -value if sign == "-" else value


def exact_decimal(value) -> sympy.Expr:
    """A float (Python or SymPy, double precision) as the exact rational of its shortest
    decimal form: ``0.4318`` -> 2159/5000, ``1.48e-3`` -> 37/25000.  Integers, rationals
    and expressions without floats come back unchanged."""
    if isinstance(value, bool):
        raise TypeError("a bool is not a number")
    if isinstance(value, float):
        return _from_double(value)
    value = sympy.sympify(value)
    if value.is_Float:
        return _from_double(float(value))
    return value


def _from_double(value: float) -> sympy.Expr:
    if not math.isfinite(value):
        raise ExpressionError(f"not a finite number: {value!r}")
    return rational_from_decimal(repr(value))


def exact_numbers(expression) -> sympy.Expr:
    """``expression`` with every Float replaced by :func:`exact_decimal` of it."""
    expression = sympy.sympify(expression)
    if expression.is_Rational:
        return expression
    if expression.is_Float:
        return exact_decimal(expression)
    floats = expression.atoms(sympy.Float)
    if not floats:
        return expression
    return expression.xreplace({f: exact_decimal(f) for f in floats})


def _numeric(expression) -> float | None:
    """The float value of a constant real expression, or None (free symbols, not real)."""
    if expression.is_Rational or expression.is_Float:
        value = float(expression)
        return value if math.isfinite(value) else None
    if expression.free_symbols:
        return None
    try:
        value = complex(expression.evalf(30))
    except (TypeError, ValueError):
        return None
    if value.imag != 0 or not math.isfinite(value.real):
        return None
    return value.real


def exact_angle(angle) -> sympy.Expr:
    """A numeric angle within 1e-9 of a multiple k pi/2 as exactly k pi/2 (rad; -pi as pi);
    anything else (symbols, other angles) as :func:`exact_numbers` of it."""
    angle = exact_numbers(angle)
    value = _numeric(angle)
    if value is None:
        return angle
    quarter = round(value / (math.pi / 2))
    if abs(value - quarter * math.pi / 2) <= TOLERANCE:
        # -pi and pi are one rotation: written pi, so that an angle read as written and the
        # same rotation read back from a matrix agree (URDF's "-3.14159265359")
        return sympy.pi if quarter == -2 else sympy.Rational(quarter, 2) * sympy.pi
    return angle


def exact_unit(value) -> sympy.Expr:
    """A numeric value within 1e-9 of 0, 1 or -1 as exactly that integer (axis components,
    rotation entries, cosines and sines); anything else unchanged."""
    value = sympy.sympify(value)
    number = _numeric(value)
    if number is None:
        return value
    for special in (0, 1, -1):
        if abs(number - special) <= TOLERANCE:
            return sympy.Integer(special)
    return value


def cos_sin(angle) -> tuple:
    """(cos, sin) of an angle made exact by :func:`exact_angle` (rad).

    The angle is made exact only as a whole: within 1e-9 of k pi/2 it becomes k pi/2 and
    its cosine and sine are then exactly 0 or +-1.  A cosine or sine is never snapped on its
    own -- cos(1.5708) = -3.67e-6 stays what it is although sin(1.5708) is within 1e-9 of 1
    -- because that would turn the rotation into one that is not orthogonal and, at a
    gimbal lock, move it by far more than 1e-9 once it is composed and read back.  A
    numeric angle whose cosine SymPy leaves unevaluated (cos(3/10)) gets double-precision
    values; a symbolic angle gets ``cos(angle), sin(angle)``.
    """
    angle = exact_angle(angle)
    cosine, sine = sympy.cos(angle), sympy.sin(angle)
    if angle.free_symbols:
        return cosine, sine
    if cosine.has(sympy.cos, sympy.sin) or sine.has(sympy.cos, sympy.sin):
        cosine, sine = sympy.Float(float(cosine)), sympy.Float(float(sine))
    return cosine, sine
