"""Expression-level optimisation for emitted code, and operation counts.

Common subexpressions are collected with ``sympy.cse`` over all outputs of a function (so
sin/cos of each joint angle and every shared product are computed once per call), then
small integer powers are rewritten to products (``x**2`` → ``x*x``) with
``sympy.codegen.rewriting.create_expand_pow_optimization`` — expression rewriting, never
regex on printed text.
"""
from __future__ import annotations

from dataclasses import dataclass

import sympy
from sympy.codegen.rewriting import create_expand_pow_optimization

_EXPAND_POWERS = create_expand_pow_optimization(4)


@dataclass(frozen=True)
class Block:
    """Straight-line code: temporaries then outputs.

    ``assignments`` is a tuple of (symbol, expression); ``outputs`` the output entries.
    """

    assignments: tuple
    outputs: tuple

    def operation_counts(self) -> dict:
        counts = {"multiplications": 0, "additions": 0, "divisions": 0, "functions": 0}
        for _, expression in self.assignments:
            _count(expression, counts)
        for expression in self.outputs:
            _count(expression, counts)
        counts["total"] = sum(counts[k] for k in ("multiplications", "additions", "divisions",
                                                  "functions"))
        return counts


def _count(expression, counts) -> None:
    """Add the arithmetic of one (tree-shaped, post-CSE) expression to ``counts``."""
    stack = [expression]
    while stack:
        node = stack.pop()
        if node.is_Atom:
            continue
        if isinstance(node, sympy.UnevaluatedExpr):
            stack.extend(node.args)
            continue
        if node.is_Add:
            counts["additions"] += len(node.args) - 1
        elif node.is_Mul:
            factors = list(node.args)
            if factors and factors[0] == -1:
                factors = factors[1:]          # a negation, folded into an add/sub
            divisions = [f for f in factors if f.is_Pow and f.exp == -1]
            counts["divisions"] += len(divisions)
            counts["multiplications"] += max(len(factors) - 1 - len(divisions), 0)
            for factor in divisions:
                stack.append(factor.base)
            stack.extend(f for f in factors if f not in divisions)
            continue
        elif node.is_Pow:
            exponent = node.exp
            if exponent.is_Integer and exponent > 0:
                counts["multiplications"] += int(exponent) - 1
            elif exponent == -1:
                counts["divisions"] += 1
            else:
                counts["functions"] += 1
            stack.append(node.base)
            continue
        elif isinstance(node, sympy.Function):
            counts["functions"] += 1
        stack.extend(node.args)


def constants_to_floats(expression):
    """Replace every constant subexpression (pi, sqrt(2), 2**-3 ...) by its double value, so
    the C code needs only ``<math.h>`` functions and no non-standard ``M_PI``."""
    mapping = {}
    traversal = sympy.preorder_traversal(expression)
    for node in traversal:
        if node.is_number and not node.is_Integer and not node.is_Float:
            if not node.is_Rational or node.q != 1:
                mapping[node] = sympy.Float(node.evalf(20), 17)
            traversal.skip()
    return expression.xreplace(mapping) if mapping else expression


def optimise(expressions, reserved_symbols=()) -> Block:
    """CSE over ``expressions`` and power expansion; temporaries are named t0, t1, ..."""
    expressions = [constants_to_floats(sympy.sympify(e)) for e in expressions]
    taken = set(reserved_symbols)
    for expression in expressions:
        taken |= expression.free_symbols
    temporaries = sympy.numbered_symbols("t", real=True, exclude=taken)
    replacements, reduced = sympy.cse(expressions, symbols=temporaries, order="canonical")
    assignments = tuple((symbol, _EXPAND_POWERS(value)) for symbol, value in replacements)
    outputs = tuple(_EXPAND_POWERS(value) for value in reduced)
    return Block(assignments, outputs)


def cholesky_operation_counts(n: int) -> dict:
    """Arithmetic of the template's in-place Cholesky and two triangular solves."""
    multiplications = sum(j + (n - j - 1) * j for j in range(n)) + 2 * (n * (n - 1) // 2)
    additions = multiplications + n                       # tau - h
    return {"multiplications": multiplications, "additions": additions,
            "divisions": n * (n - 1) // 2 + 2 * n, "functions": n}
