"""Fast symbolic differentiation of large expression DAGs.

``sympy.diff`` walks every shared subtree again and asks for free symbols at each node,
which makes derivatives of unexpanded equations of motion slow.  :class:`Differentiator`
applies the sum, product, power and chain rules itself and memoises the derivative of each
distinct subexpression, so shared subtrees are differentiated once.
"""
from __future__ import annotations

import sympy

_ZERO = sympy.Integer(0)
_ONE = sympy.Integer(1)


class Differentiator:
    """d/d``variable`` with a memo shared by every expression it is asked about."""

    def __init__(self, variable: sympy.Symbol):
        self.variable = variable
        self.memo: dict = {}

    def __call__(self, expression):
        expression = sympy.sympify(expression)
        return self._derivative(expression)

    def _derivative(self, node):
        if node.is_Atom:
            return sympy.Integer(1) if node == self.variable else _ZERO
        cached = self.memo.get(node)
        if cached is not None:
            return cached
        result = self._rule(node)
        self.memo[node] = result
        return result

    def _rule(self, node):
        if node.is_Add:
            return sympy.Add(*[self._derivative(term) for term in node.args])
        if node.is_Mul:
            factors = node.args
            terms = []
            for index, factor in enumerate(factors):
                derivative = self._derivative(factor)
                if derivative == 0:
                    continue
                others = factors[:index] + factors[index + 1:]
                terms.append(sympy.Mul(derivative, *others))
            return sympy.Add(*terms)
        if node.is_Pow:
            base, exponent = node.args
            if exponent.is_Number or not exponent.has(self.variable):
                inner = self._derivative(base)
                if inner == 0:
                    return _ZERO
                return exponent * base ** (exponent - 1) * inner
        if isinstance(node, sympy.sin):
            inner = self._derivative(node.args[0])
            return _ZERO if inner == 0 else sympy.cos(node.args[0]) * inner
        if isinstance(node, sympy.cos):
            inner = self._derivative(node.args[0])
            return _ZERO if inner == 0 else -sympy.sin(node.args[0]) * inner
        if isinstance(node, sympy.sign):
            return _ZERO
        return sympy.diff(node, self.variable)


def gradient(expressions, variables) -> list:
    """``[[d e / d v for v in variables] for e in expressions]`` with shared memos."""
    differentiators = [Differentiator(v) for v in variables]
    return [[d(e) for d in differentiators] for e in expressions]


def sympy_derivative(expression, variable: sympy.Symbol):
    """d ``expression`` / d ``variable``: the expression ``sympy.diff`` gives, built by
    the same rules in the same order (SymPy's ``_eval_derivative`` of ``Add``, ``Mul``,
    ``Pow``, ``sin`` and ``cos``; ``sympy.diff`` itself for any other node), without
    ``Derivative``'s construction at every node (its argument checks, its free-symbol
    quick exit and its final walk for unevaluated derivatives), which is most of the
    time ``sympy.diff`` takes on the small right-hand sides of a straight-line program.

    Parameters
    ----------
    expression : sympy.Expr
    variable : sympy.Symbol

    Returns
    -------
    sympy.Expr
        Equal, as a SymPy expression (same tree), to ``sympy.diff(expression, variable)``.
    """
    if variable not in expression.free_symbols:
        return _ZERO
    return _chain_rule(expression, variable)



#: The functions whose derivative is SymPy's generic chain rule (``Function``'s own
#: ``_eval_derivative``, not overridden): checked at import, so a SymPy that overrides one
#: sends it to ``sympy.diff`` instead.
_GENERIC_FUNCTIONS = tuple(function for function in (sympy.sin, sympy.cos)
                           if function._eval_derivative is sympy.Function._eval_derivative)


def _chain_rule(node, variable):
    """:func:`sympy_derivative` of ``node``, which contains ``variable``."""
    if node.is_Atom:
        return _ONE if node == variable else _ZERO
    kind = type(node)
    if kind is sympy.Add:                          # Add._eval_derivative
        return sympy.Add(*[sympy_derivative(term, variable) for term in node.args])
    if kind is sympy.Mul:                          # Mul._eval_derivative
        factors = list(node.args)
        terms = []
        for index, factor in enumerate(factors):
            derivative = sympy_derivative(factor, variable)
            if derivative:
                product = _ONE
                for item in factors[:index] + [derivative] + factors[index + 1:]:
                    product = product * item
                terms.append(product)
        return sympy.Add.fromiter(terms)
    if kind is sympy.Pow:                          # Pow._eval_derivative
        base, exponent = node.args
        base_derivative = sympy_derivative(base, variable)
        exponent_derivative = sympy_derivative(exponent, variable)
        return node * (exponent_derivative * sympy.log(base)
                       + base_derivative * exponent / base)
    if kind in _GENERIC_FUNCTIONS:                 # Function._eval_derivative
        terms = []
        for position, argument in enumerate(node.args, start=1):
            derivative = sympy_derivative(argument, variable)
            if derivative.is_zero:
                continue
            terms.append(node.fdiff(position) * derivative)
        return sympy.Add(*terms)
    return sympy.diff(node, variable)
