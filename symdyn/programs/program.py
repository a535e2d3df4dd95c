"""Straight-line programs: derivations that name their intermediate results.

A recursive algorithm run on SymPy expressions swells when every step is substituted into
the next (a 6-link Newton–Euler recursion nests dozens of levels deep).  A
:class:`Program` instead gives every non-trivial intermediate value a fresh symbol, so each
assignment stays a handful of operations, exact zeros and ones still fold away at build
time (the structure of a DH table), and identical right-hand sides are named once
(hash-consing).  The code path emits the assignments as they are; dead ones are dropped by
:func:`live_assignments`.
"""
from __future__ import annotations

import sympy


def is_trivial(expression) -> bool:
    """True for values not worth a name: numbers, symbols and a negated symbol."""
    if expression.is_Atom:
        return True
    if expression.is_Mul and len(expression.args) == 2:
        first, second = expression.args
        return first == -1 and second.is_Atom
    return False


def sign_free_key(expression):
    """A key that ``expression`` and ``-expression`` (as SymPy builds it) share: the
    factors of each term without its numeric coefficient (the set of them for a sum).

    Equal keys are necessary, not sufficient, for two expressions to be negatives of each
    other, so a table of the keys of the values named so far tells, without building
    ``-expression`` (for a sum, a new sum of every term negated, the costly part of
    naming), that no value named so far is its negation."""
    if expression.is_Add:
        return frozenset(term.as_coeff_Mul()[1] for term in expression.args)
    return expression.as_coeff_Mul()[1]


class Program:
    """An ordered list of ``(symbol, expression)`` assignments built by :meth:`name`.

    Parameters
    ----------
    prefix : str
        Stem of the generated symbol names (``w0``, ``w1`` ...).
    reserved : iterable of sympy.Symbol
        Symbols the names must not collide with.
    """

    def __init__(self, prefix: str = "w", reserved=()):
        taken = {str(symbol) for symbol in reserved}
        self._names = (sympy.Symbol(f"{prefix}{k}", real=True) for k in range(10 ** 9)
                       if f"{prefix}{k}" not in taken)
        self._known = {}
        self._keys = set()                 # sign_free_key of each value in _known
        self.assignments = []

    def name(self, expression):
        """``expression`` itself if trivial, else the symbol it is assigned to (a repeated
        right-hand side gets the symbol of its first assignment)."""
        expression = sympy.sympify(expression)
        if is_trivial(expression):
            return expression
        key = sign_free_key(expression)
        if key in self._keys:              # else neither it nor -expression is named yet
            negated = -expression
            if negated in self._known:
                return -self._known[negated]
            if expression in self._known:
                return self._known[expression]
        symbol = next(self._names)
        self._known[expression] = symbol
        self._keys.add(key)
        self.assignments.append((symbol, expression))
        return symbol

    def vector(self, entries) -> list:
        """:meth:`name` applied to each entry."""
        return [self.name(entry) for entry in entries]


def live_assignments(assignments, outputs) -> list:
    """The assignments that the ``outputs`` depend on, in their original order."""
    defined = {symbol: index for index, (symbol, _) in enumerate(assignments)}
    needed = set()
    stack = [symbol for output in outputs for symbol in sympy.sympify(output).free_symbols
             if symbol in defined]
    while stack:
        symbol = stack.pop()
        if symbol in needed:
            continue
        needed.add(symbol)
        stack.extend(s for s in assignments[defined[symbol]][1].free_symbols
                     if s in defined and s not in needed)
    return [pair for pair in assignments if pair[0] in needed]


def inline(assignments, outputs) -> list:
    """``outputs`` with every program symbol substituted back (for tests and small models;
    the result can be large)."""
    values = {}
    for symbol, expression in assignments:
        values[symbol] = expression.xreplace(values)
    return [sympy.sympify(output).xreplace(values) for output in outputs]


def value_numbered(assignments, outputs) -> tuple:
    """``(assignments, outputs)`` with every assignment whose right-hand side (after the
    renaming so far) repeats an earlier one, or its negation, or is trivial, replaced by
    that value: value numbering across programs that were named apart (M's, h's and an
    RNEA at another acceleration share their kinematics), so that shared work is done
    once.  The values computed are unchanged."""
    known, keys, renamed, kept = {}, set(), {}, []
    for symbol, value in assignments:
        value = sympy.sympify(value).xreplace(renamed) if renamed else sympy.sympify(value)
        if is_trivial(value):
            renamed[symbol] = value
        elif value in known:
            renamed[symbol] = known[value]
        elif sign_free_key(value) in keys and -value in known:
            renamed[symbol] = -known[-value]
        else:
            known[value] = symbol
            keys.add(sign_free_key(value))
            kept.append((symbol, value))
    return kept, [sympy.sympify(output).xreplace(renamed) for output in outputs]
