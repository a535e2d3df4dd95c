"""The product of SymPy matrices entry by entry, without SymPy's matrix machinery.

SymPy's dense product multiplies every pair, zeros included, and a zero times an expression
asks the expression whether it is finite (``Mul`` returns nan for 0 * oo): an assumption
query through the whole of a large entry.  :func:`matrix_product` skips the pairs with a
zero factor and sums the rest in the same order, which gives the same entries.
"""
from __future__ import annotations

import sympy


def matrix_product(*factors) -> sympy.Matrix:
    """The product of matrices, left to right, entry by entry: entry (i, j) is
    ``Add(a_i0 b_0j, a_i1 b_1j, ...)`` over the pairs where neither factor is zero, what
    SymPy's sparse product gives, without its conversions and without its test of every
    entry for finiteness (an assumption query through each large expression)."""
    left = factors[0]
    if len(factors) == 1:
        return left
    a, shape = left.tolist(), left.shape
    for right in factors[1:]:                # the partial products as lists, one Matrix
        b = right.tolist()
        inner, columns = right.shape
        if shape[1] != inner:
            raise ValueError(f"matrix shapes {shape} and {right.shape} do not match")
        product = []
        for row in a:
            entries = []
            for j in range(columns):
                terms = [x * b[k][j] for k, x in enumerate(row) if x and b[k][j]]
                entries.append(sympy.Add(*terms) if terms else sympy.S.Zero)
            product.append(entries)
        a, shape = product, (shape[0], columns)
    return sympy.Matrix(shape[0], shape[1], [x for row in a for x in row])
