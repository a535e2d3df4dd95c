"""A whitelist parser for the expression strings of robot files.

Grammar (nothing else is accepted; no ``eval``, no ``sympify`` of raw text)::

    expression := term (('+' | '-') term)*
    term       := unary (('*' | '/') unary)*
    unary      := ('+' | '-') unary | power
    power      := atom ('**' unary)?
    atom       := NUMBER | 'pi' | IDENTIFIER | FUNCTION '(' expression ')' | '(' expression ')'
    FUNCTION   := 'sqrt' | 'sin' | 'cos'

An identifier becomes a real SymPy symbol: a free parameter that is kept through the
derivation, the generated code and the LaTeX.  Names that would collide with the joint
variables (``q1``, ``dq2``, ``ddq3`` ...) or that start with an underscore are rejected.

Bounds, checked while parsing so that SymPy never starts on a hostile expression:

- at most ``MAX_LENGTH`` characters, ASCII digits only (``\\d`` would accept ``٣``);
- at most ``MAX_DEPTH`` levels of parentheses, function calls, signs and powers (deeper
  nesting would end in a ``RecursionError``);
- a power ``a**b`` with a numeric base and exponent is refused before it is evaluated when
  its result would have more than ``MAX_POWER_DIGITS`` decimal digits (or fewer than
  ``-MAX_POWER_DIGITS``: ``9**9**9**9`` or ``2**1000000000`` would run for hours); the
  exponent of a base with free symbols is at most ``MAX_SYMBOLIC_EXPONENT`` in magnitude;
- an expression may expand to at most ``MAX_TERMS`` terms (a sum of products of symbols
  or radicals: ``(x + 1)**100000`` would expand to 100001 terms during derivation and code
  generation, ``(sqrt(2)+sqrt(3)+sqrt(5)-sqrt(7)-2)**60`` to 635376 in the pseudo-inertia).
"""
from __future__ import annotations

import math
import re
from typing import Callable

import sympy

from ..errors import ExpressionError
from ..model.exact import exact_decimal, rational_from_decimal

_TOKEN = re.compile(
    r"\s*(?:(?P<number>(?:\d+\.\d*|\.\d+|\d+)(?:[eE][+-]?\d+)?)"
    r"|(?P<name>[A-Za-z_][A-Za-z0-9_]*)"
    r"|(?P<op>\*\*|[-+*/()]))",
    re.ASCII,
)
_FUNCTIONS: dict[str, Callable[[sympy.Expr], sympy.Expr]] = {
    "sqrt": sympy.sqrt,
    "sin": sympy.sin,
    "cos": sympy.cos,
}
_RESERVED = re.compile(r"(?:q|dq|ddq)[0-9]+")
MAX_LENGTH = 1000
MAX_DEPTH = 40
MAX_POWER_DIGITS = 300
MAX_SYMBOLIC_EXPONENT = 64
MAX_TERMS = 64
_MAX_LENGTH = MAX_LENGTH                       # the name before the bounds were public


def symbol(name: str) -> sympy.Symbol:
    """The real SymPy symbol that the identifier ``name`` stands for."""
    return sympy.Symbol(name, real=True)


def _tokenize(text: str) -> list[tuple[str, str]]:
    tokens = []
    position = 0
    stripped = text.rstrip()
    while position < len(stripped):
        match = _TOKEN.match(stripped, position)
        if match is None or match.end() == position:
            bad = stripped[position:].lstrip()[:1]
            raise ExpressionError(
                f"unexpected character {bad!r} in expression {_shown(text)}")
        kind = match.lastgroup
        tokens.append((kind, match.group(kind)))
        position = match.end()
    return tokens


def _shown(text: str) -> str:
    """An expression quoted in a message: at most 60 characters."""
    return repr(text) if len(text) <= 60 else repr(text[:57] + "...")


def _log10_magnitude(value: sympy.Expr) -> float:
    """log10 |value| of a number without free symbols, without evaluating big powers
    (exact integers and rationals by ``math.log10`` of their parts)."""
    if value.is_Rational:
        numerator, denominator = abs(int(value.p)), int(value.q)
        if numerator == 0:
            return -math.inf
        return math.log10(numerator) - math.log10(denominator)
    magnitude = abs(complex(value.evalf(20)))
    if magnitude == 0:
        return -math.inf
    if not math.isfinite(magnitude):
        return math.inf
    return math.log10(magnitude)


def _check_power(base: sympy.Expr, exponent: sympy.Expr, text: str) -> None:
    """Refuse ``base**exponent`` before SymPy evaluates it if it would be huge."""
    if exponent.free_symbols:
        return
    size = _log10_magnitude(exponent)
    if base.free_symbols:
        if size > math.log10(MAX_SYMBOLIC_EXPONENT):
            raise ExpressionError(
                f"the exponent of an expression with parameters may be at most "
                f"{MAX_SYMBOLIC_EXPONENT} in magnitude, in {_shown(text)}")
        return
    if size > 12:
        raise ExpressionError(f"an exponent in {_shown(text)} is too large")
    if base in (0, 1, -1):
        return
    scale = abs(_log10_magnitude(base)) * abs(complex(exponent.evalf(20)))
    if scale > MAX_POWER_DIGITS:
        raise ExpressionError(f"a power in {_shown(text)} has a result beyond "
                              f"10**±{MAX_POWER_DIGITS}")


def _expanded_terms(expression: sympy.Expr, limit: int) -> int:
    """An upper bound of the number of terms of ``sympy.expand(expression)``, counted
    without expanding (capped a little above ``limit``)."""
    if expression.is_Add:
        total = 0
        for argument in expression.args:
            total += _expanded_terms(argument, limit)
            if total > limit:
                return limit + 1
        return total
    if expression.is_Mul:
        total = 1
        for argument in expression.args:
            total *= _expanded_terms(argument, limit)
            if total > limit:
                return limit + 1
        return total
    if expression.is_Pow and expression.exp.is_Integer:
        terms = _expanded_terms(expression.base, limit)
        power = abs(int(expression.exp))
        if terms == 1:
            return 1
        if power > limit:
            return limit + 1
        return min(math.comb(terms + power - 1, power), limit + 1)
    for argument in expression.args:                # inside sqrt, sin, cos
        if _expanded_terms(argument, limit) > limit:
            return limit + 1
    return 1


class _Parser:
    def __init__(self, text: str):
        self.text = text
        self.tokens = _tokenize(text)
        self.index = 0
        self.depth = 0

    def descend(self) -> None:
        self.depth += 1
        if self.depth > MAX_DEPTH:
            raise ExpressionError(f"expression {_shown(self.text)} is nested more than "
                                  f"{MAX_DEPTH} levels deep")

    def peek(self) -> tuple[str, str] | None:
        return self.tokens[self.index] if self.index < len(self.tokens) else None

    def take(self) -> tuple[str, str]:
        token = self.peek()
        if token is None:
            raise ExpressionError(f"expression {_shown(self.text)} ends too early")
        self.index += 1
        return token

    def expect(self, value: str) -> None:
        token = self.take()
        if token[1] != value:
            raise ExpressionError(f"expected {value!r} but found {_shown(token[1])} in "
                                  f"{_shown(self.text)}")

    def parse(self) -> sympy.Expr:
        if not self.tokens:
            raise ExpressionError("empty expression")
        value = self.expression()
        if self.peek() is not None:
            raise ExpressionError(f"unexpected {_shown(self.peek()[1])} in expression "
                                  f"{_shown(self.text)}")
        return value

    def expression(self) -> sympy.Expr:
        value = self.term()
        while self.peek() is not None and self.peek()[1] in "+-" and self.peek()[0] == "op":
            operator = self.take()[1]
            right = self.term()
            value = value + right if operator == "+" else value - right
        return value

    def term(self) -> sympy.Expr:
        value = self.unary()
        while self.peek() is not None and self.peek()[1] in ("*", "/"):
            operator = self.take()[1]
            right = self.unary()
            if operator == "*":
                value = value * right
            else:
                if right == 0:
                    raise ExpressionError(f"division by zero in expression {_shown(self.text)}")
                value = value / right
        return value

    def unary(self) -> sympy.Expr:
        token = self.peek()
        if token is not None and token[1] in ("+", "-"):
            self.take()
            self.descend()
            operand = self.unary()
            self.depth -= 1
            return operand if token[1] == "+" else -operand
        return self.power()

    def power(self) -> sympy.Expr:
        base = self.atom()
        token = self.peek()
        if token is not None and token[1] == "**":
            self.take()
            self.descend()
            exponent = self.unary()
            self.depth -= 1
            _check_power(base, exponent, self.text)
            return base ** exponent
        return base

    def atom(self) -> sympy.Expr:
        kind, value = self.take()
        if kind == "number":
            if value.isdigit():
                return sympy.Integer(int(value))
            try:                    # the exact decimal: 0.4318 = 4318/10000 (symdyn.model.exact)
                return rational_from_decimal(value)
            except ValueError as error:
                raise ExpressionError(f"{error} in expression {self.text!r}") from None
        if kind == "name":
            if value == "pi":
                return sympy.pi
            if value in _FUNCTIONS:
                self.expect("(")
                self.descend()
                argument = self.expression()
                self.depth -= 1
                self.expect(")")
                return _FUNCTIONS[value](argument)
            following = self.peek()
            if following is not None and following[1] == "(":
                raise ExpressionError(
                    f"unknown function {_shown(value)} in {_shown(self.text)} "
                    "(allowed: sqrt, sin, cos)")
            if value.startswith("_"):
                raise ExpressionError(f"identifier {_shown(value)} may not start with '_'")
            if _RESERVED.fullmatch(value):
                raise ExpressionError(
                    f"identifier {_shown(value)} is reserved for the joint variables")
            return symbol(value)
        if value == "(":
            self.descend()
            inner = self.expression()
            self.depth -= 1
            self.expect(")")
            return inner
        raise ExpressionError(f"unexpected {_shown(value)} in expression {_shown(self.text)}")


def parse_expression(text: str) -> sympy.Expr:
    """Parse a robot-file expression string into a SymPy expression.

    Parameters
    ----------
    text : str
        For example ``"0.4318"``, ``"pi/2"``, ``"l1 - lc1"`` or ``"m2*sqrt(2)/3"``.

    Returns
    -------
    sympy.Expr
        Identifiers become real symbols (see :func:`symbol`).

    Raises
    ------
    ExpressionError
        If the text is not in the grammar of this module or breaks one of its bounds (see
        the module docstring); also for any failure of SymPy while building the value.
    """
    if not isinstance(text, str):
        raise ExpressionError(f"expected a string, got {type(text).__name__}")
    if len(text) > MAX_LENGTH:
        raise ExpressionError(f"expression longer than {MAX_LENGTH} characters")
    try:
        value = _Parser(text).parse()
    except ExpressionError:
        raise
    except RecursionError:
        raise ExpressionError(f"expression {_shown(text)} is nested too deeply") from None
    except (ArithmeticError, TypeError, ValueError, MemoryError) as error:
        raise ExpressionError(f"cannot evaluate {_shown(text)}: "
                              f"{type(error).__name__}") from None
    if _expanded_terms(value, MAX_TERMS) > MAX_TERMS:
        raise ExpressionError(f"expression {_shown(text)} expands to more than {MAX_TERMS} "
                              "terms")
    return value


def to_expression(value: object) -> sympy.Expr:
    """Turn a YAML scalar (int, float or expression string) into a SymPy expression."""
    if isinstance(value, bool):
        raise ExpressionError(f"expected a number or an expression, got {value!r}")
    if isinstance(value, int):
        return sympy.Integer(value)
    if isinstance(value, float):
        if value != value or value in (float("inf"), float("-inf")):
            raise ExpressionError(f"expected a finite number, got {value!r}")
        return exact_decimal(value)
    if isinstance(value, str):
        return parse_expression(value)
    raise ExpressionError(
        f"expected a number or an expression string, got {type(value).__name__}")
