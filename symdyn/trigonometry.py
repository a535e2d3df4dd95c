"""Exact trigonometric rewriting shared by the code and reading paths.

``pythagorean_reduce`` rewrites every sin(x)^k (k >= 2) as sin(x)^(k-2) (1 - cos(x)^2) and
expands, so s^2 + c^2 = 1 cancels by itself: a canonical polynomial form in sin and cos of
each angle.  ``compact_form`` uses it where it makes an expression smaller.
"""
from __future__ import annotations

import sympy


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
    """``expressions`` or their per-entry :func:`compact_form`, whichever has fewer distinct
    subexpressions as a whole (entries share subexpressions, so the choice is made for the
    set, not entry by entry)."""
    expressions = [sympy.sympify(e) for e in expressions]
    candidates = [compact_form(e, limit) for e in expressions]
    if dag_size(sympy.Tuple(*candidates)) < dag_size(sympy.Tuple(*expressions)):
        return candidates
    return expressions
