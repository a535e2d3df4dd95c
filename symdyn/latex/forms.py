"""Printed forms of entries: sums of terms ``number · constant · monomial · (inner sum)``.

An entry's polynomial (:mod:`symdyn.latex.polynomials`) is grouped by its constants
(:mod:`symdyn.latex.constants`): each constant K multiplies a small polynomial P_K in the
sines, cosines and prismatic positions with small rational coefficients, written with its
common factor taken out and, angle by angle, in whichever of s² = 1 − c² or c² = 1 − s²
gives fewer terms (Ī₂₀ s₅² (1 + c₄²) rather than four expanded terms).

Each :class:`Term` gives both its LaTeX (as *chunks* that a line may be broken between) and
its *display expression*: a SymPy expression over display symbols (constants, shorthands
s₂₃) which the document's symbol map turns back into the exact entry — the way the printed
equations are checked without parsing LaTeX.
"""
from __future__ import annotations

import re
from dataclasses import dataclass, field
from fractions import Fraction
from math import comb, gcd

import sympy

#: numbers with numerator and denominator at most this (and a denominator dividing it) are
#: printed exactly (2, 1/2, 3/4); others as decimals
EXACT_LIMIT = 12


class NumberFormat:
    """LaTeX of positive rationals: small fractions exactly, others to ``digits``
    significant digits."""

    def __init__(self, digits: int):
        self.digits = digits

    def __call__(self, value: Fraction) -> str:
        value = abs(value)
        if value.denominator == 1 and value.numerator <= 10 ** self.digits:
            return str(value.numerator)
        if value.numerator <= EXACT_LIMIT and EXACT_LIMIT % value.denominator == 0:
            return rf"\tfrac{{{value.numerator}}}{{{value.denominator}}}"
        text = f"{float(value):.{self.digits}g}"
        if "e" in text:
            mantissa, exponent = text.split("e")
            return rf"{mantissa} \cdot 10^{{{int(exponent)}}}"
        return text

    def is_one(self, value: Fraction) -> bool:
        return abs(value) == 1


@dataclass
class Factor:
    """One printed factor: ``latex`` and its display ``expression``; ``order`` sorts the
    factors of a product (constants, parameters, positions, angles)."""

    latex: str
    expression: sympy.Expr
    order: tuple


@dataclass
class Term:
    """number × factors × (inner sum), the factors' powers included in their LaTeX."""

    number: Fraction
    factors: list = field(default_factory=list)
    inner: list | None = None
    after: list = field(default_factory=list)      # factors printed after the inner sum

    def expression(self):
        value = sympy.Rational(self.number.numerator, self.number.denominator)
        product = sympy.Mul(value, *[f.expression for f in self.factors + self.after])
        if self.inner:
            product = product * sum_expression(self.inner)
        return product


def sum_expression(terms) -> sympy.Expr:
    """The display expression of a sum of terms."""
    return sympy.Add(*[t.expression() for t in terms])


#: a bracketed term narrower than this (letters) is never broken across lines
UNBROKEN = 24

BRACKETS = (("(", ")"), (r"\bigl(", r"\bigr)"), (r"\Bigl(", r"\Bigr)"))


def depth(term: Term) -> int:
    """How many brackets deep a term's inner sums go (0: none)."""
    return 1 + max(depth(t) for t in term.inner) if term.inner else 0


def term_chunks(term: Term, number_format: NumberFormat, first: bool) -> list:
    """The LaTeX of one term as unbreakable chunks, the first carrying the sign
    (``" + "``/``" - "``, or a bare ``-`` for the first term of a sum).  Brackets grow
    with what they hold: (), \\bigl(\\bigr), \\Bigl(\\Bigr)."""
    negative = term.number < 0
    sign = ("-" if negative else "") if first else (" - " if negative else " + ")
    factors = " ".join(f.latex for f in sorted(term.factors, key=lambda f: f.order))
    number = "" if (number_format.is_one(term.number) and (factors or term.inner)) \
        else number_format(term.number)
    head = " ".join(part for part in (number, factors) if part)
    if not term.inner:
        return [sign + head]
    inner = sum_chunks(term.inner, number_format)
    if sum(visual_width(chunk) for chunk in inner) <= UNBROKEN:
        inner = ["".join(inner)]
    opening, closing = BRACKETS[min(depth(term) - 1, len(BRACKETS) - 1)]
    inner[0] = f"{head} {opening}{inner[0]}" if head else f"{opening}{inner[0]}"
    after = " ".join(f.latex for f in sorted(term.after, key=lambda f: f.order))
    inner[-1] = inner[-1] + closing + (f" {after}" if after else "")
    inner[0] = sign + inner[0]
    return inner


def times(factors, terms) -> list:
    """``factors · Σ terms`` as terms, the sum's small common rational factor outside."""
    if not factors:
        return terms
    if len(terms) == 1:
        return [Term(terms[0].number, terms[0].factors + factors, terms[0].inner,
                     terms[0].after)]
    numerator, denominator = 0, 1
    for term in terms:
        numerator = gcd(numerator, term.number.numerator)
        denominator = denominator * term.number.denominator // gcd(denominator,
                                                                   term.number.denominator)
    content = Fraction(numerator, denominator)
    if content.numerator > EXACT_LIMIT or content.denominator > EXACT_LIMIT:
        content = Fraction(1)
    content *= -1 if terms[0].number < 0 else 1
    inner = [Term(t.number / content, t.factors, t.inner, t.after) for t in terms]
    return [Term(content, factors, inner)]


def width(terms, number_format: NumberFormat) -> float:
    """The printed width (letters) of a sum of terms on one line."""
    return sum(visual_width(chunk) for chunk in sum_chunks(terms, number_format))


def sum_chunks(terms, number_format: NumberFormat) -> list:
    """Chunks of a sum of terms."""
    chunks = []
    for index, term in enumerate(terms):
        chunks += term_chunks(term, number_format, index == 0)
    return chunks or ["0"]


_COMMAND = re.compile(r"\\(bar|dot|ddot|mathit|mathrm|operatorname|left|right|bigl|bigr|"
                      r"Bigl|Bigr)\b")
_SCRIPT = re.compile(r"[_^]\{([^{}]*)\}")


def visual_width(latex: str) -> float:
    """A rough printed width in letters (sub- and superscripts count 0.6, binary
    operators with their spacing 2.4)."""
    text = _COMMAND.sub("", latex)
    width = 0.0
    for match in _SCRIPT.finditer(text):
        width += 0.6 * len(re.sub(r"\\[a-z]+|[{}]", "x", match.group(1)))
    text = _SCRIPT.sub("", text)
    text = re.sub(r"\\t?frac\{([^{}]*)\}\{([^{}]*)\}",
                  lambda m: "x" * max(1, round(0.7 * max(len(m.group(1)), len(m.group(2))))),
                  text)
    operators = len(re.findall(r" [-+=] ", text))
    text = re.sub(r" [-+=] ", "", text)
    text = re.sub(r"\\(cdot|quad)", "x", text)
    text = re.sub(r"\\[A-Za-z]+", "x", text)
    text = re.sub(r"[{}\s&]", "", text)
    return width + len(text) + 2.4 * operators


#: letters (as :func:`visual_width` counts them) of one line of an A4 page, 2 cm margins
LINE = 76


def break_lines(left: str, chunks, width: float = LINE) -> list:
    """``align*`` lines ``left &= …`` filled with chunks up to about ``width`` letters;
    continuation lines start with ``&\\quad``."""
    lines, current, used = [], "", visual_width(left) + 3
    for chunk in chunks:
        size = visual_width(chunk)
        if current and used + size > width:
            lines.append(current)
            current, used = chunk.lstrip(), 4 + size
        else:
            current += chunk
            used += size
    lines.append(current)
    body = [f"{left} &= {lines[0].strip()}"]
    body += [rf"&\quad {line.strip()}" for line in lines[1:]]
    return [line + r" \\" for line in body[:-1]] + [body[-1]]


# ---------------------------------------------------------------------- small polynomials
def swap_pythagorean(polynomial: dict, sine: int, cosine: int) -> dict:
    """c^k → c^(k mod 2) (1 − s²)^(k div 2) in a ``{monomial: Fraction}`` polynomial
    whose sine powers are at most one; the result has cosine powers at most one."""
    out: dict = {}
    for monomial, value in polynomial.items():
        power = monomial[cosine]
        if power < 2:
            out[monomial] = out.get(monomial, 0) + value
            continue
        half, remainder = divmod(power, 2)
        for k in range(half + 1):
            exponents = list(monomial)
            exponents[cosine] = remainder
            exponents[sine] += 2 * k
            key = tuple(exponents)
            out[key] = out.get(key, 0) + value * comb(half, k) * (-1) ** k
    return {m: v for m, v in out.items() if v}


def shortest_pythagorean(polynomial: dict, pairs) -> dict:
    """``polynomial`` with, angle by angle, s² or c² kept, whichever gives fewer terms."""
    for sine, cosine in pairs:
        if not any(m[cosine] >= 2 for m in polynomial):
            continue
        swapped = swap_pythagorean(polynomial, sine, cosine)
        if len(swapped) < len(polynomial):
            polynomial = swapped
    return polynomial


def common_factor(polynomial: dict):
    """``(monomial, content, rest)``: the largest monomial and the small positive rational
    (numerator and denominator at most :data:`EXACT_LIMIT`) dividing every term, the sign
    of the first term moved into the content."""
    monomials = list(polynomial)
    common = tuple(min(m[i] for m in monomials) for i in range(len(monomials[0])))
    numerator, denominator = 0, 1
    for value in polynomial.values():
        numerator = gcd(numerator, value.numerator)
        denominator = denominator * value.denominator // gcd(denominator, value.denominator)
    content = Fraction(numerator, denominator)
    if content.numerator > EXACT_LIMIT or content.denominator > EXACT_LIMIT:
        content = Fraction(1)                     # only small factors are taken out
    ordered = sorted(polynomial, key=monomial_key)
    if polynomial[ordered[0]] < 0:
        content = -content
    rest = {tuple(a - b for a, b in zip(m, common)): v / content
            for m, v in polynomial.items()}
    return common, content, rest


def monomial_key(monomial) -> tuple:
    """Lower total degree first, then lexicographic: the order terms are printed in."""
    return (sum(monomial), tuple(-e for e in monomial))
