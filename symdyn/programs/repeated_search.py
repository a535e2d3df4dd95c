"""SymPy's search for repeated subexpressions (``tree_cse`` with ``order="none"``), without
rebuilding the products it would rebuild unchanged; the same replacements and the same
reduced expressions.

``sympy.cse`` names every repeated subexpression with ``tree_cse``: one walk finds the
repeated nodes, a second rebuilds every expression from its rebuilt arguments.  The second
walk compares the rebuilt arguments, a list, with the node's own, a tuple, so the test
never holds and every node is built again (``node.func(*arguments)``), the same node where
nothing below it changed: a product is flattened and sorted again (measured on the
Puma 560's emission: about a sixth of its optimisation).  :func:`repeated_substitutions` is
that function with one change: a commutative product whose rebuilt factors are its own
(the same objects) and that rebuilds to itself
(:func:`~symdyn.programs.subset_search.rebuilds_to_itself`, told from its factors) is kept
as it is.  Every other node is rebuilt as SymPy does (sums, functions, powers,
``Unevaluated`` forms and unevaluated products such as ``model/mimic.py``'s), so what
SymPy's rebuild would change, it changes.  ``tests/test_repeated_search.py`` compares the
results with SymPy's ``tree_cse`` on the searches of whole emissions.

Adapted from SymPy's ``sympy/simplify/cse_main.py`` (BSD-3-Clause, Copyright (c)
2006-2023 SymPy Development Team).
"""
from __future__ import annotations

import importlib

from sympy import Basic, Mul
from sympy.matrices.expressions import MatrixExpr, MatrixSymbol
from sympy.matrices.expressions.matexpr import MatrixElement
from sympy.polys.rootoftools import RootOf
from sympy.utilities.iterables import iterable

from .subset_search import rebuilds_to_itself

#: SymPy's module of the common-subexpression search (see :mod:`.subset_search`).
_CSE = importlib.import_module("sympy.simplify.cse_main")


def repeated_substitutions(expressions, symbols, opt_subs=None) -> tuple:
    """``sympy.simplify.cse_main.tree_cse(expressions, symbols, opt_subs, order="none")``.

    Returns
    -------
    replacements : list of (sympy.Symbol, expression)
    reduced : list
        ``expressions`` in terms of the replacements' symbols.
    """
    opt_subs = opt_subs or {}
    to_eliminate, seen, excluded = set(), set(), set()

    def find_repeated(expression):
        if not isinstance(expression, (Basic, _CSE.Unevaluated)):
            return
        if isinstance(expression, RootOf):
            return
        if isinstance(expression, Basic) and (
                expression.is_Atom or expression.is_Order
                or isinstance(expression, (MatrixSymbol, MatrixElement))):
            if expression.is_Symbol:
                excluded.add(expression.name)
            return
        if iterable(expression):
            arguments = expression
        else:
            if expression in seen:
                to_eliminate.add(expression)
                return
            seen.add(expression)
            if expression in opt_subs:
                expression = opt_subs[expression]
            arguments = expression.args
        for argument in arguments:
            find_repeated(argument)

    for expression in expressions:
        if isinstance(expression, Basic):
            find_repeated(expression)

    symbols = (symbol for symbol in symbols if symbol.name not in excluded)
    replacements = []
    named = {}

    def rebuild(expression):
        if not isinstance(expression, (Basic, _CSE.Unevaluated)):
            return expression
        if not expression.args:
            return expression
        if iterable(expression):
            return expression.func(*[rebuild(argument) for argument in expression.args])
        if expression in named:
            return named[expression]
        original = expression
        if expression in opt_subs:
            expression = opt_subs[expression]
        arguments = expression.args
        rebuilt = [rebuild(argument) for argument in arguments]
        if (type(expression) is Mul and expression.is_commutative
                and all(new is old for new, old in zip(rebuilt, arguments))
                and rebuilds_to_itself(expression)):
            value = expression                     # SymPy's rebuild gives it back
        else:                                      # SymPy rebuilds every node
            value = expression.func(*rebuilt)
        if original in to_eliminate:
            symbol = next(symbols)
            if isinstance(original, MatrixExpr):
                symbol = MatrixSymbol(symbol.name, original.rows, original.cols)
            named[original] = symbol
            replacements.append((symbol, value))
            return symbol
        return value

    reduced = [rebuild(expression) if isinstance(expression, Basic) else expression
               for expression in expressions]
    return replacements, reduced
