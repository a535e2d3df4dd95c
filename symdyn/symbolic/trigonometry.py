"""Exact trigonometric rewriting shared by the code and reading paths.

``pythagorean_reduce`` rewrites every sin(x)^k (k >= 2) as sin(x)^(k-2) (1 - cos(x)^2) and
expands, so s^2 + c^2 = 1 cancels by itself: a canonical polynomial form in sin and cos of
each angle.  ``compact_form`` uses it where it makes an expression smaller.
"""
from __future__ import annotations

import sympy
from sympy.polys.domains import QQ, RR
from sympy.polys.rings import ring

from .ring_reader import NotPolynomial, RingReader, drop_round_off


def dag_size(expression) -> int:
    """Number of distinct subexpressions (cheap, unlike ``count_ops`` on shared trees)."""
    seen = set()
    stack = [expression]
    while stack:
        node = stack.pop()
        if node in seen:
            continue
        seen.add(node)
        stack.extend(node.args)
    return len(seen)


def pythagorean_reduce(expression):
    """Expanded ``expression`` with no squared sine left (exact rewriting)."""
    expression = sympy.expand(expression)
    for _ in range(8):
        powers = {node for node in sympy.preorder_traversal(expression)
                  if node.is_Pow and isinstance(node.base, sympy.sin) and node.exp.is_Integer
                  and node.exp >= 2}
        if not powers:
            return expression
        replacements = {node: node.base ** (node.exp - 2)
                        * (1 - sympy.cos(node.base.args[0]) ** 2) for node in powers}
        expression = sympy.expand(expression.xreplace(replacements))
    return expression


class ReductionTooLarge(Exception):
    """The reduced forms outgrew their budget (the unreduced ones are smaller)."""


def polynomial_reduce(expressions, budget: int | None = None):
    """:func:`pythagorean_reduce` of many expressions at once, in a sparse polynomial ring.

    Each expression is read into one ring whose generators are the sines and cosines that
    occur and the other free symbols (products are expanded by dictionary arithmetic, not
    by ``sympy.expand``), every sin(x)^k (k >= 2) is rewritten as sin(x)^(k-2) (1 - cos(x)^2)
    there, and the result is turned back into an expression.  Coefficients are rational
    where every constant is; otherwise constants are rounded to doubles first (the code path
    prints doubles anyway).

    ``budget`` caps the total number of terms: once the reduced forms have more, the
    reduction stops (they would not be the smaller form).

    Returns
    -------
    list or None
        The reduced expressions, or None if one of them is not a polynomial in sines,
        cosines and symbols (the caller then keeps the expressions as they are).

    Raises
    ------
    ReductionTooLarge
        When the budget is exceeded.
    """
    expressions = [sympy.sympify(e) for e in expressions]
    trigonometric, symbols, exact = _scan(expressions)
    if not (trigonometric or symbols):
        return expressions
    generators_of = {atom: index for index, atom in enumerate([*trigonometric, *symbols])}
    pairs = [(index, trigonometric.index(sympy.cos(function.args[0])))
             for index, function in enumerate(trigonometric)
             if isinstance(function, sympy.sin)]
    for domain in ((QQ, RR) if exact else (RR,)):
        polynomial_ring, *generators = ring(
            [sympy.Dummy(f"x{k}") for k in range(len(generators_of))], domain)
        reader = _RingReader(polynomial_ring, generators, generators_of, domain)
        values = []
        terms = 0
        for expression in expressions:
            value = reader.read_or_none(expression)
            if value is None:
                if reader.inexact and domain == QQ:
                    break                            # an irrational constant: use doubles
                return None
            for sine, cosine in pairs:
                value = _lower_sine_powers(polynomial_ring, value, sine, generators[cosine])
            if domain == RR and not symbols:
                value = drop_round_off(polynomial_ring, value)
            terms += len(value)
            if budget is not None and terms > budget:
                raise ReductionTooLarge(f"more than {budget} terms")
            values.append(value)
        else:
            atoms = [*trigonometric, *symbols]
            return [_polynomial_expression(value, atoms, domain) for value in values]
    return None


def _scan(expressions):
    """The sines and cosines (each sine with its cosine), the other free symbols, and
    whether every number is rational, of ``expressions`` (one walk over shared nodes)."""
    trigonometric, symbols, seen = set(), set(), set()
    exact = True
    stack = list(expressions)
    while stack:
        node = stack.pop()
        if node in seen:
            continue
        seen.add(node)
        if isinstance(node, (sympy.sin, sympy.cos)):
            trigonometric.add(node)
            if isinstance(node, sympy.sin):
                trigonometric.add(sympy.cos(node.args[0]))
            continue
        if node.is_Symbol:
            symbols.add(node)
        elif node.is_Float:
            exact = False
        stack.extend(node.args)
    key = sympy.default_sort_key
    return sorted(trigonometric, key=key), sorted(symbols, key=key), exact


class _RingReader(RingReader):
    """Sines, cosines and symbols as generators; constants exact (QQ, where a float or an
    irrational constant makes the reading ``inexact`` and fail) or doubles (RR)."""

    def __init__(self, polynomial_ring, generators, generators_of, domain):
        super().__init__(polynomial_ring)
        self.generators, self.index = generators, generators_of
        self.domain = domain
        self.inexact = False

    def read_or_none(self, expression):
        """The ring element of ``expression``, or None where it is not a polynomial."""
        try:
            return self.read(expression)
        except NotPolynomial:
            return None

    def leaf(self, node):
        index = self.index.get(node)
        return None if index is None else self.generators[index]

    def constant(self, node):
        if node.is_Rational:
            return self.domain.convert(node)
        if self.domain == QQ:
            self.inexact = True
            raise NotPolynomial(f"the constant {node}")
        return self.domain.convert(float(node.evalf(20)))


def _polynomial_expression(value, atoms, domain):
    """A ring element as a SymPy sum of coefficient * monomial."""
    terms = []
    for monomial, coefficient in value.terms():
        factors = [atom ** exponent if exponent > 1 else atom
                   for atom, exponent in zip(atoms, monomial) if exponent]
        number = domain.to_sympy(coefficient)
        terms.append(sympy.Mul(number, *factors))
    return sympy.Add(*terms)


def _lower_sine_powers(polynomial_ring, value, sine: int, cosine):
    """Rewrite s^k -> s^(k-2) (1 - c^2) until no power of generator ``sine`` exceeds 1."""
    while any(monomial[sine] >= 2 for monomial in value.keys()):
        kept, lowered = {}, {}
        for monomial, coefficient in value.items():
            if monomial[sine] >= 2:
                exponents = list(monomial)
                exponents[sine] -= 2
                lowered[tuple(exponents)] = coefficient
            else:
                kept[monomial] = coefficient
        base = polynomial_ring(lowered)
        value = polynomial_ring(kept) + base - base * cosine ** 2
    return value


def compact_form(expression, limit: int = 400):
    """The smaller (by distinct subexpressions) of ``expression`` and its Pythagorean
    reduction; expressions larger than ``limit`` are left alone (their expansion would
    swell and cost time)."""
    expression = sympy.sympify(expression)
    size = dag_size(expression)
    if size > limit or expression.is_Atom:
        return expression
    reduced = pythagorean_reduce(expression)
    return reduced if dag_size(reduced) < size else expression


def compact_forms(expressions, limit: int = 400) -> list:
    """``expressions`` or their Pythagorean reductions, whichever has fewer distinct
    subexpressions as a whole (entries share subexpressions, so the choice is made for the
    set, not entry by entry).  The reduction runs in a polynomial ring
    (:func:`polynomial_reduce`); where that does not apply, entries up to ``limit``
    distinct subexpressions are reduced one by one by :func:`compact_form`."""
    expressions = [sympy.sympify(e) for e in expressions]
    size = dag_size(sympy.Tuple(*expressions))
    try:
        candidates = polynomial_reduce(expressions, budget=size)
    except ReductionTooLarge:
        return expressions
    if candidates is None:
        candidates = [compact_form(e, limit) for e in expressions]
    if dag_size(sympy.Tuple(*candidates)) < size:
        return candidates
    return expressions
