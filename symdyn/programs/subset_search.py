"""SymPy's search for common subsets of sums and products (``opt_cse``), with two costs
of commutative scalar expressions removed; the substitutions found are the same.

``sympy.cse`` runs ``opt_cse`` and then ``tree_cse``.  ``opt_cse`` walks every node once,
asks each whether a minus sign can be taken out (``could_extract_minus_sign``), collects
the sums and products, and then lets ``match_common_args`` find their common subsets.
:func:`subset_substitutions` is that walk with the same order and the same tests, and then
SymPy's own ``match_common_args``, except:

- **a product is not rebuilt from its commutative factors.**  SymPy builds
  ``Mul(*c)`` of each product's commutative factors ``c`` (``args_cnc``) to hand it to the
  matching; for a product of commutative factors in SymPy's own order and form, that is
  the product itself (:func:`rebuilds_to_itself` tells it from the factors), so the
  product is handed on as it is (measured on the Puma 560's dtau: a third of the walk).
- **each node's sign test is made once, and a sum's without sort keys where possible.**
  A sum's test counts its terms whose sign can be taken out (a product's test builds its
  negation); the terms are nodes of the walk too, so SymPy makes the test of most of them
  twice.  Here each answer is kept for the walk.  Where the count is even, SymPy compares
  the sort keys of the sum and of its negation; :func:`_leads_with_minus` reads the same
  answer off the sum's terms (a third of SymPy's walk on the Puma 560's dtau).

Anything else (a non-commutative factor, a matrix expression, something that is not a
``Basic``) is handed to SymPy's ``opt_cse`` whole.  ``tests/test_subset_substitutions.py``
compares the substitutions with SymPy's on the programs of bundled and random robots.

Adapted from SymPy's ``sympy/simplify/cse_main.py`` (BSD-3-Clause, Copyright (c)
2006-2023 SymPy Development Team).
"""
from __future__ import annotations

import importlib

from sympy import Add, Basic, Mul, Pow, S
from sympy.core.containers import OrderedSet
from sympy.core.exprtools import decompose_power
from sympy.core.sorting import default_sort_key
from sympy.utilities.iterables import topological_sort

#: SymPy's module of the common-subexpression search (``sympy.simplify.cse_main``; the
#: package ``sympy.simplify`` exports a function of the same name, hence the import).
_CSE = importlib.import_module("sympy.simplify.cse_main")


class _Unsupported(Exception):
    """A node the faithful walk does not handle: SymPy's own search takes the whole."""


def subset_substitutions(expressions) -> dict:
    """The substitutions ``sympy.simplify.cse_main.opt_cse(expressions, "none")`` gives.

    Returns
    -------
    dict
        ``{expression: Unevaluated form}``, for ``tree_cse``.
    """
    try:
        return _substitutions(expressions)
    except _Unsupported:
        return _CSE.opt_cse(expressions, "none")


def rebuilds_to_itself(product) -> bool:
    """Whether ``Mul(*factors)`` of the commutative ``product``'s factors is ``product``
    itself, told from its factors, as SymPy orders and merges them: at most one number, the
    first; no product among them; distinct bases; ascending in SymPy's order of a
    product's factors (``Basic.compare``); and not a number times a sum (which ``Mul``
    distributes).  An unevaluated product (``Mul(..., evaluate=False)``) may fail it; it
    is then rebuilt, as SymPy does."""
    factors = product.args
    if len(factors) == 2 and factors[0].is_Number and factors[1].is_Add:
        return False
    bases = set()
    previous = None
    for index, factor in enumerate(factors):
        if factor.is_Mul or (factor.is_Number and (index > 0 or factor in (S.One, S.Zero))):
            return False
        base = factor.base if factor.is_Pow else factor
        if base in bases:
            return False
        bases.add(base)
        if previous is not None and not factor.is_Number and not previous.is_Number \
                and Basic.compare(previous, factor) >= 0:
            return False
        previous = factor
    return True


def _leads_with_minus(total) -> bool:
    """``total.sort_key() < (-total).sort_key()``, SymPy's tie-break of a sum with as
    many terms that carry a minus sign as terms that do not, without building ``-total``
    or either sort key where it can be read off the terms.

    A sum's sort key is its terms' sort keys in the order of ``as_ordered_terms``: by
    their monomials in the sum's generators (sorted by ``default_sort_key``), the
    lexicographically largest first.  ``-total``'s terms are the same terms negated, in
    the same order when no two monomials are equal, and a term's sort key and its
    negation's differ only in the numeric coefficient, the last entry.  So the comparison
    is that of the first term's coefficient c with -c: c < 0.  SymPy's own comparison is
    made where that reading does not hold: equal monomials, a numeric factor that
    ``as_terms`` folds into the coefficient (sqrt(2)), a non-commutative factor or a
    ``Dummy``, and ``as_ordered_terms``' special case of a positive number plus a
    negative multiple of one factor."""
    terms = total.args
    numeric = [term for term in terms if term.is_Number]
    if any(term.is_NumberSymbol for term in terms) or (len(terms) == 2 and numeric and
                                                       any(t.is_Mul for t in terms)):
        return bool(total.sort_key() < (-total).sort_key())
    rows, generators = [], set()
    for term in terms:
        coefficient, rest = term.as_coeff_Mul()
        powers = {}
        if rest is not S.One:
            for factor in Mul.make_args(rest):
                if factor.is_number or not factor.is_commutative or factor.is_Dummy:
                    return bool(total.sort_key() < (-total).sort_key())
                base, exponent = decompose_power(factor)
                powers[base] = exponent
                generators.add(base)
        rows.append((coefficient, powers))
    generators = sorted(generators, key=default_sort_key)
    monomials = [tuple(powers.get(generator, 0) for generator in generators)
                 for _, powers in rows]
    if len(set(monomials)) != len(monomials):
        return bool(total.sort_key() < (-total).sort_key())
    first = max(range(len(rows)), key=monomials.__getitem__)
    return bool(rows[first][0] < 0)


def _substitutions(expressions) -> dict:
    substitutions = {}
    sums, products = OrderedSet(), OrderedSet()
    seen = set()
    collapsible = set()
    signs = {}

    def extracts_minus(node) -> bool:
        known = signs.get(node)
        if known is None:
            if isinstance(node, Add):                  # SymPy's _could_extract_minus_sign
                negative = sum(1 for term in node.args if extracts_minus(term))
                positive = len(node.args) - negative
                known = (negative > positive if negative != positive
                         else _leads_with_minus(node))
            else:
                known = bool(node.could_extract_minus_sign())
            signs[node] = known
        return known

    def find(node):
        if not isinstance(node, Basic):
            raise _Unsupported
        if node.is_Atom or node.is_Order:
            return
        if node in seen:
            return
        if not node.is_commutative or not (node.is_Add or node.is_Mul or node.is_Pow
                                           or node.is_Function):
            raise _Unsupported                          # matrices, non-commutative, ...
        seen.add(node)
        for argument in node.args:
            find(argument)
        if extracts_minus(node):
            negated = Add(*(-term for term in node.args)) if node.is_Add else -node
            if not negated.is_Atom:
                substitutions[node] = _CSE.Unevaluated(Mul, (S.NegativeOne, negated))
                seen.add(negated)
                node = negated
        if node.is_Mul:
            (collapsible if len(node.args) == 1 else products).add(node)
        elif node.is_Add:
            (collapsible if len(node.args) == 1 else sums).add(node)
        elif node.is_Pow:
            base, exponent = node.base, node.exp
            if exponent.could_extract_minus_sign():
                substitutions[node] = _CSE.Unevaluated(Pow, (Pow(base, -exponent), -1))

    for expression in expressions:
        find(expression)
    edges = [(s, s.args[0]) for s in collapsible if s.args[0] in collapsible]
    for node in reversed(topological_sort((collapsible, edges))):
        substitutions[node] = substitutions.get(node.args[0], node.args[0])
    commutative_products = OrderedSet(
        product if rebuilds_to_itself(product) else Mul(*product.args_cnc(cset=False)[0])
        for product in products)
    _CSE.match_common_args(Add, sums, substitutions)
    _CSE.match_common_args(Mul, commutative_products, substitutions)
    return substitutions
