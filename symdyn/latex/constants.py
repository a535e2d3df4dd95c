"""Grouped constants: every number or parameter combination that multiplies a trigonometric
monomial, named once (Ī₁, Ī₂, … inertial; ḡ₁, ḡ₂, … gravitational) as Armstrong, Khatib and
Burdick did for the Puma 560 (ICRA 1986), so that the entries read as short sums.

A coefficient is a polynomial in the robot's free parameters with rational coefficients (a
plain number for a numeric robot).  Two coefficients share a constant when one is a small
rational multiple of the other (±1, ±2, ±1/2, ±3, …: the factors differentiation and the
Christoffel sums bring in), so that b₁₁₂ = −2 Ī₃ s₂ c₂ reads with the Ī₃ of M₁₁.

Which coefficients are named (:meth:`ConstantTable.finish`): a combination of parameters
that is not a single parameter always; a number when it occurs more than once (a number
used once is shown in place, it would gain nothing from a name) — four times or more when
that would make a table of hundreds (arms without structure); small rationals such as 2
or 1/2 never.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from fractions import Fraction
from math import gcd

import sympy

#: ratios between coefficients that share a constant
SMALL_RATIOS = tuple(sorted({Fraction(a, b) for a in (1, 2, 3, 4) for b in (1, 2, 3, 4)}))
#: a number whose numerator and denominator are at most this is structural, never named
STRUCTURAL = 12

FAMILIES = {"inertial": r"\bar{I}", "gravity": r"\bar{g}"}
#: a number is named when it occurs this often ...
NUMBER_USES = 2
#: ... or, when that would name more than MANY_NAMES constants (two pages of the table),
#: this often: a name saves about five letters a use, its row in the table costs twenty
NUMBER_USES_WHEN_MANY = 4
MANY_NAMES = 300


@dataclass
class Constant:
    """One named constant: ``value`` = ``content`` × the class's primitive polynomial.

    Attributes
    ----------
    family : str
        ``"inertial"`` or ``"gravity"``.
    key : tuple
        The primitive polynomial in the parameters (sorted ``(monomial, coefficient)``).
    content : Fraction
        Positive rational factor.
    uses : int
        Terms of the document that carry it.
    symbol : sympy.Symbol or None
        Its display symbol once named (:meth:`ConstantTable.finish`).
    """

    family: str
    key: tuple
    content: Fraction
    uses: int = 0
    symbol: sympy.Symbol | None = None
    index: int = 0
    latex: str = ""
    value: sympy.Expr = field(default=sympy.Integer(0))


def _primitive(coefficient: dict):
    """``(key, content)``: coefficient = content · primitive, content > 0 rational, the
    primitive's first coefficient positive and its coefficients coprime integers."""
    items = sorted((monomial, Fraction(int(v.numerator), int(v.denominator)))
                   for monomial, v in coefficient.items() if v)
    numerator = 0
    denominator = 1
    for _, value in items:
        numerator = gcd(numerator, value.numerator)
        denominator = denominator * value.denominator // gcd(denominator, value.denominator)
    content = Fraction(numerator, denominator)
    if items[0][1] < 0:
        content = -content
    key = tuple((monomial, value / content) for monomial, value in items)
    return key, content


class ConstantTable:
    """The grouped constants of one document.

    Use: :meth:`observe` every coefficient (in document order), :meth:`finish`, then
    :meth:`lookup` each coefficient to print it.

    Parameters
    ----------
    parameter_expression : callable
        Turns a coefficient (``{parameter monomial: rational}``) into a SymPy expression.
    """

    def __init__(self, parameter_expression):
        self.parameter_expression = parameter_expression
        self.classes: dict = {}          # (family, key) -> {content: Constant}
        self._memo: dict = {}
        self._found: dict = {}
        self.created: list = []          # every constant, in the order first observed
        self.named: list = []

    def _find(self, family, key, content, create: bool):
        memo_key = (family, key, content)
        found = self._found.get(memo_key)
        if found is not None:
            return found
        found = self._search(family, key, content, create)
        if found is not None:
            self._found[memo_key] = found
        return found

    def _search(self, family, key, content, create: bool):
        by_content = self.classes.setdefault((family, key), {})
        magnitude = abs(content)
        for ratio in SMALL_RATIOS:
            constant = by_content.get(magnitude / ratio)
            if constant is not None:
                return content / constant.content, constant
        if not create:
            return None
        symbolic = any(any(monomial) for monomial, _ in key)
        representative = Fraction(1) if symbolic and magnitude in SMALL_RATIOS else magnitude
        constant = Constant(family, key, representative)
        by_content[representative] = constant
        self.created.append(constant)
        return content / constant.content, constant

    def _classify(self, family, coefficient: dict):
        """(key, content) of a coefficient, memoised (entries share coefficients)."""
        items = tuple(sorted(coefficient.items()))
        found = self._memo.get(items)
        if found is None:
            found = _primitive(coefficient)
            self._memo[items] = found
        return found

    def observe(self, family: str, coefficient: dict, uses: int = 1):
        """Count one more use of ``coefficient`` (creating its constant if new)."""
        if _structural(coefficient):
            return
        key, content = self._classify(family, coefficient)
        _, constant = self._find(family, key, content, create=True)
        constant.uses += uses

    def finish(self):
        """Name the constants that earn a name (see the module docstring), numbered in the
        order they were first observed, per family."""
        counters = {family: 0 for family in FAMILIES}
        uses = NUMBER_USES
        if sum(_deserves_name(c, uses) for c in self.created) > MANY_NAMES:
            uses = NUMBER_USES_WHEN_MANY
        for constant in self.created:
            if not _deserves_name(constant, uses):
                continue
            counters[constant.family] += 1
            index = counters[constant.family]
            constant.index = index
            constant.symbol = sympy.Symbol(f"constant_{constant.family}_{index}", real=True)
            constant.latex = f"{FAMILIES[constant.family]}_{{{index}}}"
            primitive = {monomial: value for monomial, value in constant.key}
            constant.value = sympy.Rational(constant.content.numerator,
                                            constant.content.denominator) * \
                self.parameter_expression(primitive)
            self.named.append(constant)

    def lookup(self, family: str, coefficient: dict):
        """``(ratio, constant)`` with coefficient = ratio · constant (named or shown in
        place: ``constant.symbol`` is None then), or ``None`` for a structural number."""
        if _structural(coefficient):
            return None
        key, content = self._classify(family, coefficient)
        return self._find(family, key, content, create=True)

    def values(self) -> dict:
        """``{symbol: exact value}`` of every named constant."""
        return {c.symbol: c.value for c in self.named}


def _structural(coefficient: dict) -> bool:
    """A small rational number (2, 1/2, 3/4), not a physical constant."""
    if len(coefficient) != 1:
        return False
    (monomial, value), = coefficient.items()
    if any(monomial):
        return False
    value = Fraction(int(value.numerator), int(value.denominator))
    return abs(value.numerator) <= STRUCTURAL and value.denominator <= STRUCTURAL \
        and STRUCTURAL % value.denominator == 0


def _deserves_name(constant: Constant, uses: int = 2) -> bool:
    monomials = [monomial for monomial, _ in constant.key]
    if not any(any(m) for m in monomials):
        return constant.uses >= uses                 # a number
    if len(monomials) == 1 and sum(monomials[0]) == 1:
        return False                                 # a single parameter: shown in place
    return True
