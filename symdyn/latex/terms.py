"""Printed terms of polynomials: grouped by constant, or with coefficients in place.

:class:`TermWriter` turns a polynomial of :mod:`symdyn.latex.polynomials` into the
:class:`~symdyn.latex.forms.Term` objects an entry is printed from: each constant K of
:mod:`symdyn.latex.constants` times its small polynomial P_K (in its shorter Pythagorean
form, common factor outside, factored where shorter), or every coefficient written in the
link parameters; and it makes the factors of monomials (shorthands s₂₃, prismatic q_j,
parameters).
"""
from __future__ import annotations

from fractions import Fraction

import sympy

from .forms import (Factor, Term, common_factor, monomial_key, shortest_pythagorean,
                    sum_chunks, sum_expression, times, width)
from .notation import joint_latex

#: inner sums of this many terms (from, to) are tried for a factored form
FACTOR_TERMS = (3, 10)


def fraction(value) -> Fraction:
    """A ring coefficient (rational) as a Fraction."""
    return Fraction(int(value.numerator), int(value.denominator))


class TermWriter:
    """See the module docstring.

    Parameters
    ----------
    ring : TrigPolynomials
    table : ConstantTable
    notation : Notation
    printer : RobotLatexPrinter
    number_format : NumberFormat
    simplify : bool
        Choose the shorter Pythagorean form of each P_K.

    Attributes
    ----------
    factoring : bool
        Try factored forms of P_K (set for explicit documents, where it pays).
    """

    def __init__(self, ring, table, notation, printer, number_format, simplify: bool = True):
        self.ring = ring
        self.table = table
        self.notation = notation
        self.printer = printer
        self.number_format = number_format
        self.simplify = simplify
        self.factoring = False
        self.angle_pairs = [(a.sine, a.cosine) for a in ring.angles.values()]
        self._factors = {}
        self._order: dict = {}
        self._dummy_symbols = ()

    def mapped(self, split: dict, family: str) -> dict:
        """``{monomial: (constant, ratio)}`` of a split polynomial (constant None and the
        value for a structural number such as 2)."""
        mapped = {}
        for monomial, coefficient in split.items():
            found = self.table.lookup(family, coefficient)
            if found is None:
                (_, value), = coefficient.items()
                mapped[monomial] = (None, fraction(value))
            else:
                ratio, constant = found
                mapped[monomial] = (constant, ratio)
        return mapped

    def grouped_terms(self, mapped: dict) -> list:
        """``{monomial: (constant, ratio)}`` as one term per constant K: K · P_K."""
        groups = {}
        structural = []
        for monomial, (constant, ratio) in mapped.items():
            if constant is None:
                structural.append((monomial, ratio))
            else:
                groups.setdefault(id(constant), (constant, {}))[1][monomial] = ratio
        terms = [Term(value, self.monomial_factors(monomial))
                 for monomial, value in sorted(structural, key=lambda mv: monomial_key(mv[0]))]
        order = self._constant_order()

        def group_order(key):
            constant, part = groups[key]
            return (len(part) > 1, min(sum(m) for m in part), order[key])

        for key in sorted(groups, key=group_order):
            constant, part = groups[key]
            terms.append(self.group_term(constant, part))
        return terms

    def _constant_order(self) -> dict:
        if len(self._order) != len(self.table.created):
            self._order = {id(c): index for index, c in enumerate(self.table.created)}
        return self._order

    def group_term(self, constant, polynomial: dict) -> Term:
        """K · P_K: P_K in its shorter Pythagorean form, its common factor outside, and
        factored where that is shorter (explicit documents only)."""
        if self.simplify:
            polynomial = shortest_pythagorean(polynomial, self.angle_pairs)
        common, content, rest = common_factor(polynomial)
        number, factors = self._constant_factors(constant)
        factors = factors + self.monomial_factors(common)
        if len(rest) == 1:
            return Term(number * content, factors)
        if self.factoring and FACTOR_TERMS[0] <= len(rest) <= FACTOR_TERMS[1]:
            product = self._factored(rest)
            if product is not None:
                number_factor, sums = product
                sums.sort(key=lambda t: width(t, self.number_format))
                first, *others = sums
                extra = [Factor(f"({''.join(sum_chunks(t, self.number_format)).strip()})",
                                sum_expression(t), (6, index)) for index, t in enumerate(others)]
                return Term(number * content * number_factor, factors, first, extra)
        inner = self._terms_of(rest)
        return Term(number * content, factors, inner)

    def _terms_of(self, polynomial: dict) -> list:
        return [Term(value, self.monomial_factors(monomial))
                for monomial, value in sorted(polynomial.items(),
                                              key=lambda mv: monomial_key(mv[0]))]

    def _factored(self, polynomial: dict):
        """``(number, [terms of each sum factor])`` when P factors into sums with fewer
        terms in all than P has, else None (SymPy's factor over the rationals)."""
        size = len(next(iter(polynomial)))
        dummies = self._dummies(size)
        expression = sympy.Add(*[sympy.Rational(v.numerator, v.denominator) *
                                 sympy.Mul(*[d ** e for d, e in zip(dummies, m) if e])
                                 for m, v in polynomial.items()])
        number, parts = sympy.factor_list(expression)
        sums = [(base, power) for base, power in parts]
        if len(sums) < 2 or any(power != 1 for _, power in sums):
            return None
        polynomials = []
        for base, _ in sums:
            poly = sympy.Poly(base, *dummies)
            polynomials.append({m: Fraction(int(c.p), int(c.q)) for m, c in poly.terms()})
        sums = [self._terms_of(p) for p in polynomials]
        if sum(width(t, self.number_format) + 2 for t in sums) >= \
                width(self._terms_of(polynomial), self.number_format):
            return None
        return Fraction(int(number.p), int(number.q)), sums

    def _dummies(self, size):
        if len(self._dummy_symbols) != size:
            self._dummy_symbols = sympy.symbols(f"x0:{size}")
        return self._dummy_symbols

    def _constant_factors(self, constant):
        """(number, factors) printing a constant: its symbol, or its value in place."""
        if constant.symbol is not None:
            return Fraction(1), [Factor(constant.latex, constant.symbol,
                                        (0, constant.family, constant.index))]
        (monomial, value), = constant.key        # unnamed: a number or one parameter
        return constant.content * value, self.parameter_factors(monomial)

    def in_place_terms(self, split) -> list:
        """Terms with each coefficient written in the link parameters (its common
        parameter factor outside brackets)."""
        terms = []
        for monomial in sorted(split, key=monomial_key):
            coefficient = {m: fraction(v) for m, v in split[monomial].items()}
            terms += times(self.monomial_factors(monomial), self.parameter_terms(coefficient))
        return terms

    def parameter_terms(self, polynomial: dict) -> list:
        """Terms of a polynomial in the parameters (``{monomial: Fraction}``), its common
        monomial and small content outside brackets: g (l_1 m_2 + l_{c1} m_1)."""
        common, factor, rest = common_factor(polynomial)
        inner = [Term(value, self.parameter_factors(monomial))
                 for monomial, value in sorted(rest.items(), key=lambda mv: monomial_key(mv[0]))]
        if len(inner) == 1:
            return [Term(factor * inner[0].number, self.parameter_factors(common)
                         + inner[0].factors)]
        if not any(common) and factor == 1:
            return inner
        return [Term(factor, self.parameter_factors(common), inner)]

    def parameter_factors(self, monomial) -> list:
        """Factors of a monomial in the parameter atoms."""
        atoms = self.ring.generators[self.ring.joint_generators:]
        return [Factor(self.printer.doprint(atom ** power), atom ** power, (1, index))
                for index, (atom, power) in enumerate(zip(atoms, monomial)) if power]

    def monomial_factors(self, monomial) -> list:
        """Factors of a joint monomial: prismatic positions, then shorthands by joint."""
        return [self._generator_factor(index, power)
                for index, power in enumerate(monomial) if power]

    def _generator_factor(self, index: int, power: int) -> Factor:
        key = (index, power)
        factor = self._factors.get(key)
        if factor is not None:
            return factor
        ring = self.ring
        for joint, position in ring.position_index.items():
            if position == index:
                symbol = ring.q[joint]
                base, order = joint_latex(symbol), (2, (joint,), 0)
                break
        else:
            for angle in ring.angles.values():
                if index in (angle.sine, angle.cosine):
                    function = sympy.sin if index == angle.sine else sympy.cos
                    offset = sum((ring.offset(j) for j in angle.joints), sympy.Integer(0))
                    symbol = self.notation.angle(function, angle.joints, offset)
                    base = self.notation.latex[symbol]
                    order = (3, angle.joints, 0 if index == angle.sine else 1)
                    break
        text = f"{base}^{{{power}}}" if power > 1 else base
        factor = Factor(text, symbol ** power, order)
        self._factors[key] = factor
        return factor
