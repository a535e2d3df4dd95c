"""Expression-level optimisation for emitted code, and operation counts.

Common subexpressions are collected with ``sympy.cse`` over all outputs of a function (so
sin/cos of each joint angle and every shared product are computed once per call); for a
straight-line program, whose right-hand sides are already named once, optionally without
SymPy's search for common subsets of the terms of sums and the factors of products (which
finds little there and is most of the search's time); then
small integer powers are rewritten to products (``x**2`` → ``x*x``) with
``sympy.codegen.rewriting.create_expand_pow_optimization`` — expression rewriting, never
regex on printed text.
"""
from __future__ import annotations

from dataclasses import dataclass

import sympy
from sympy.codegen.rewriting import create_expand_pow_optimization

from ..symbolic.scope import scoped
from .program import live_assignments
from .repeated_search import repeated_substitutions
from .subset_search import rebuilds_to_itself, subset_substitutions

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
        stack.extend(_count_node(stack.pop(), counts))


def distinct_operations(expressions) -> int:
    """:meth:`Block.operation_counts`' total of ``expressions`` with each distinct
    subexpression counted once: what the repeated-subexpression search (``tree_cse``, no
    subsets) leaves of them, since it names every repeated node once and changes nothing
    else (one walk; on the composite C programs of the bundled and random robots it equals
    the optimised block's count)."""
    counts = {"multiplications": 0, "additions": 0, "divisions": 0, "functions": 0}
    seen = set()
    stack = list(expressions)
    while stack:
        node = stack.pop()
        if node not in seen:
            seen.add(node)
            stack.extend(_count_node(node, counts))
    return sum(counts.values())


def _count_node(node, counts) -> list:
    """Add the arithmetic of ``node`` itself (not of its arguments) to ``counts``; returns
    the subexpressions whose arithmetic is still to be counted."""
    if node.is_Atom:
        return []
    if isinstance(node, sympy.UnevaluatedExpr):
        return list(node.args)
    if node.is_Add:
        counts["additions"] += len(node.args) - 1
    elif node.is_Mul:
        factors = list(node.args)
        if factors and factors[0] == -1:
            factors = factors[1:]          # a negation, folded into an add/sub
        divisions = [f for f in factors if f.is_Pow and f.exp == -1]
        counts["divisions"] += len(divisions)
        counts["multiplications"] += max(len(factors) - 1 - len(divisions), 0)
        return [factor.base for factor in divisions] + [f for f in factors
                                                         if f not in divisions]
    elif node.is_Pow:
        exponent = node.exp
        if exponent.is_Integer and exponent > 0:
            counts["multiplications"] += int(exponent) - 1
        elif exponent == -1:
            counts["divisions"] += 1
        else:
            counts["functions"] += 1
        return [node.base]
    elif isinstance(node, sympy.Function):
        counts["functions"] += 1
    return list(node.args)


def constants_to_floats(expression):
    """Replace every constant subexpression (pi, sqrt(2), 2**-3 ...) by its double value, so
    the C code needs only ``<math.h>`` functions and no non-standard ``M_PI``.

    The walk visits each distinct node once (derived expressions share subtrees)."""
    return constants_to_floats_all([expression])[0]


#: SymPy's generic ``Expr.is_number`` (all arguments are numbers), computed here once per
#: distinct node instead of again below every node that asks.
_GENERIC_IS_NUMBER = sympy.Expr.is_number


def constants_to_floats_all(expressions) -> list:
    """:func:`constants_to_floats` of each of ``expressions``, with one walk over the
    distinct nodes of them all (the entries of a program share subtrees): each node's
    ``is_number`` is worked out once, from its arguments', where SymPy's own would walk
    the whole subtree below every node it is asked of."""
    numbers = {}                                 # node -> is_number, each distinct node once

    def is_number(node) -> bool:
        known = numbers.get(node)
        if known is not None:
            return known
        if getattr(type(node), "is_number") is not _GENERIC_IS_NUMBER:
            value = bool(node.is_number)
        else:                                    # all(args), children first, no recursion
            pending = [node]
            while pending:
                top = pending[-1]
                if top in numbers:
                    pending.pop()
                    continue
                if getattr(type(top), "is_number") is not _GENERIC_IS_NUMBER:
                    numbers[top] = bool(top.is_number)
                    pending.pop()
                    continue
                unknown = [a for a in top.args if a not in numbers]
                if unknown:
                    pending.extend(unknown)
                    continue
                numbers[top] = all(numbers[a] for a in top.args)
                pending.pop()
            value = numbers[node]
        numbers[node] = value
        return value

    mapping = {}
    seen = set()
    stack = list(expressions)
    while stack:
        node = stack.pop()
        if node in seen or node.is_Atom and not node.is_number:
            continue
        seen.add(node)
        if is_number(node):
            if not node.is_Integer and not node.is_Float and (not node.is_Rational
                                                              or node.q != 1):
                mapping[node] = sympy.Float(node.evalf(20), 17)
            continue
        stack.extend(node.args)
    if not mapping:
        return list(expressions)
    return [_replaced(expression, mapping) for expression in expressions]


def _replaced(expression, done: dict):
    """``expression.xreplace(mapping)`` for :func:`constants_to_floats_all`'s ``mapping``
    (constants to their doubles; ``done`` holds it and what each node visited so far
    became, so that a subtree shared by several expressions is visited once), where each
    rebuilt node is SymPy's ``node.func(*args)``
    except a product whose only changed argument is its leading rational coefficient and
    which ``Mul`` would give back as it is (:func:`coefficient_only`): that one is the new
    coefficient and the same factors, as SymPy's ``Mul`` would give it (no factor to merge
    with a number, none to distribute over), made without ``Mul``'s flattening (most of the
    rebuilt nodes: the robot's exact constants are such coefficients;
    ``tests/test_constant_coefficients.py`` compares both on whole emissions)."""
    known = done.get(expression)
    if known is not None:
        return known
    arguments = getattr(expression, "args", ())
    if not arguments:
        return expression
    changed = [_replaced(argument, done) for argument in arguments]
    if all(new is old for new, old in zip(changed, arguments)):
        result = expression
    elif coefficient_only(expression, changed):
        result = sympy.Mul._from_args(changed, expression.is_commutative)
    else:
        result = expression.func(*changed)
    done[expression] = result
    return result


def coefficient_only(product, changed) -> bool:
    """Whether ``changed`` (the new arguments of ``product``) differs from its arguments
    only in a leading rational coefficient made a ``Float``, in a product that SymPy's
    ``Mul`` would give back as it is (:func:`~.subset_search.rebuilds_to_itself`: no other
    number, no nested product, distinct bases in order, not a number times a sum), so
    that the new product can be built without ``Mul``'s flattening (:func:`_replaced`'s
    shortcut)."""
    arguments = product.args
    return (product.is_Mul and product.is_commutative and arguments[0].is_Rational
            and changed[0].is_Float
            and all(new is old for new, old in zip(changed[1:], arguments[1:]))
            and rebuilds_to_itself(product))


@scoped
def optimise(expressions, reserved_symbols=(), assignments=(),
             subset_search: bool = True) -> Block:
    """CSE over ``expressions`` and power expansion; temporaries are named t0, t1, ...

    ``assignments`` is an optional straight-line program, ``(symbol, expression)`` pairs
    (:class:`~symdyn.programs.program.Program`), that ``expressions`` refer to: its dead
    assignments are dropped and the CSE runs over its right-hand sides and the outputs
    together, so a product formed in two places is computed once.

    With ``subset_search`` (what ``sympy.cse`` does) the search also looks for common
    subsets of the terms of sums and the factors of products, and takes negations apart
    (SymPy's ``opt_cse``, through :func:`~symdyn.programs.subset_search.subset_substitutions`,
    which gives its substitutions faster); without it, only repeated subexpressions are named (SymPy's
    ``tree_cse``, through :func:`~symdyn.programs.repeated_search.repeated_substitutions`,
    which gives its result without rebuilding unchanged products).  On the programs of M, tau, h and the composite C of the Puma 560 and
    the Panda the subset search saves 0 - 3 % of the operations (dtau: 2 - 5 %) and is
    half to four fifths of the search's time; on closed forms it saves more (the Panda's
    ``fk`` and ``V``: 17 - 18 %).
    """
    expressions = [sympy.sympify(e) for e in expressions]
    live = live_assignments(list(assignments), expressions)
    converted = constants_to_floats_all([*expressions,
                                         *(sympy.sympify(value) for _, value in live)])
    expressions = converted[:len(expressions)]
    assignments = [(symbol, value)
                   for (symbol, _), value in zip(live, converted[len(expressions):])]
    taken = set(reserved_symbols)
    for expression in expressions:
        taken |= expression.free_symbols
    for symbol, value in assignments:
        taken |= value.free_symbols | {symbol}
    temporaries = sympy.numbered_symbols("t", real=True, exclude=taken)
    values = [value for _, value in assignments]
    if subset_search:          # sympy.cse: its subset search, then tree_cse
        searched = values + expressions
        replacements, reduced = repeated_substitutions(searched, temporaries,
                                                       subset_substitutions(searched))
    else:                       # sympy.cse without its opt_cse: the same, less the subsets
        replacements, reduced = repeated_substitutions(values + expressions, temporaries)
    program = [(symbol, value) for (symbol, _), value in zip(assignments, reduced)]
    ordered = _dependency_order(replacements, program)
    assignments = tuple((symbol, _EXPAND_POWERS(value)) for symbol, value in ordered)
    outputs = tuple(_EXPAND_POWERS(value) for value in reduced[len(values):])
    return Block(assignments, outputs)


def _dependency_order(replacements, program) -> list:
    """CSE replacements interleaved with a program's assignments so that every symbol is
    assigned before its first use (each replacement just before the first assignment that
    needs it)."""
    if not program:
        return list(replacements)
    pending = dict(replacements)
    ordered = []

    def emit_needs(value):
        for symbol in sorted(value.free_symbols & pending.keys(), key=str):
            if symbol in pending:
                needed = pending.pop(symbol)
                emit_needs(needed)
                ordered.append((symbol, needed))

    for symbol, value in program:
        emit_needs(value)
        ordered.append((symbol, value))
    for symbol, value in list(pending.items()):
        if symbol in pending:
            pending.pop(symbol)
            emit_needs(value)
            ordered.append((symbol, value))
    return ordered


def concatenate(first: Block, second: Block) -> Block:
    """One block computing the outputs of ``first`` then those of ``second``.

    The temporaries of ``second`` are renamed apart from those of ``first``, and an
    assignment of ``second`` whose right-hand side (after renaming) equals one already made
    reuses that symbol instead (value numbering), so shared work is done once."""
    known = {value: symbol for symbol, value in first.assignments}
    taken = {symbol for symbol, _ in first.assignments}
    for _, value in [*first.assignments, *second.assignments]:
        taken |= value.free_symbols
    taken |= {symbol for symbol, _ in second.assignments}
    fresh = sympy.numbered_symbols("t", real=True, exclude=taken)
    renamed = {}
    assignments = list(first.assignments)
    for symbol, value in second.assignments:
        value = value.xreplace(renamed)
        if value in known:
            renamed[symbol] = known[value]
            continue
        new = next(fresh)
        renamed[symbol] = new
        known[value] = new
        assignments.append((new, value))
    outputs = first.outputs + tuple(value.xreplace(renamed) for value in second.outputs)
    return Block(tuple(assignments), outputs)
