"""The reading model of one manipulator document: its polynomials, constants and entries.

:class:`Report` reads M and g into one ring of trigonometric polynomials
(:mod:`symdyn.latex.polynomials`), forms the Christoffel symbols there by differentiating
M (c_ijk = ½(∂M_ij/∂q_k + ∂M_ik/∂q_j − ∂M_jk/∂q_i), so their coefficients line up with M's
constants), picks for each entry the angle sums that make it shortest, and keeps the
entries in document order.  Sections first *add* their entries (which counts every
coefficient, :mod:`symdyn.latex.constants`), then :meth:`Report.finish` names the
constants, then each entry is *printed* (:meth:`Report.lines`) and its display expression
(:meth:`Report.display`) can be mapped back to the exact value through
:meth:`Report.meaning`.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from fractions import Fraction

import sympy
from sympy.polys.domains import QQ

from .constants import ConstantTable
from .forms import LINE, Factor, NumberFormat, Term, break_lines, sum_chunks, sum_expression, width
from .intermediates import NEST_INLINE, Intermediates
from .polynomials import TrigPolynomials
from .terms import TermWriter, fraction


#: a document whose entries would take more lines than this is written with intermediates
FLAT_LINES = 300
#: then, an entry wider than this (letters) is nested through intermediates
NEST_WIDTH = 2 * LINE
#: the most terms (expanded, parameters included) the document's polynomials may have
#: together: beyond it a report would run to thousands of pages
TERM_BUDGET = 100_000
#: an entry this multiple of an earlier one is written as that multiple
ALIAS_RATIOS = (Fraction(1), Fraction(2), Fraction(1, 2))


@dataclass
class Part:
    """``multiplier · polynomial`` within an entry (the multiplier is q̈_j, q̇_j q̇_k or
    nothing); ``family`` names the constants' family, None for coefficients in place."""

    polynomial: object
    family: str | None
    multiplier: list = field(default_factory=list)


@dataclass
class Entry:
    """One printed equation ``label = Σ parts (+ extra)``."""

    label: str
    parts: list
    extra_latex: str = ""
    extra_expression: sympy.Expr = sympy.Integer(0)
    terms: list | None = None
    alias: tuple | None = None          # (ratio, earlier entry) when a multiple of one
    key: tuple | None = None            # what the entry is, e.g. ("M", i, j)


def _largest(polynomials) -> float:
    """The largest coefficient magnitude of some polynomials (the round-off scale)."""
    return max((abs(float(c)) for p in polynomials for c in p.values()), default=0.0)


def _shape(part):
    """``(key, first coefficient)``: parts with the same key are rational multiples."""
    items = sorted(part.polynomial.items())
    first = fraction(items[0][1])
    return (part.family, tuple((m, fraction(v) / first) for m, v in items)), first


class Report:
    """See the module docstring.

    Parameters
    ----------
    eom : EquationsOfMotion
    notation : Notation
    printer : RobotLatexPrinter
    grouped : bool
        Name grouped constants (else every coefficient is written in the link parameters).
    inertia : bool
        Read M (needed for M, the Coriolis terms and τ; not for g or the pose alone).
    simplify : bool
        Try angle sums and both Pythagorean forms (else the plain expanded form).
    extra : sequence of sympy.Expr
        Further expressions to be read (e.g. the tool pose).
    """

    def __init__(self, eom, notation, printer, digits: int = 4, grouped: bool = True,
                 simplify: bool = True, extra=(), nest: bool = True, inertia: bool = True):
        self.eom = eom
        self.notation = notation
        self.printer = printer
        number_format = NumberFormat(digits)
        self.grouped = grouped
        self.simplify = simplify
        n = eom.dof
        self.n = n
        upper = [(i, j) for i in range(n) for j in range(i, n)] if inertia else []
        extra = [sympy.sympify(e) for e in extra]
        expressions = [eom.M[i, j] for i, j in upper] + list(eom.g) + extra
        self.ring = TrigPolynomials(eom.q, expressions, budget=TERM_BUDGET)
        polynomials = [self.ring.read(e) for e in expressions]
        self.scale_M = _largest(polynomials[:len(upper)])
        self.scale_g = _largest(polynomials[len(upper):len(upper) + n])
        self.M = {}
        for (i, j), polynomial in zip(upper, polynomials):
            self.M[i, j] = self.M[j, i] = self.ring.clean(polynomial, self.scale_M)
        self.g = [self.ring.clean(p, self.scale_g) for p in polynomials[len(upper):len(upper) + n]]
        self.extra = polynomials[len(upper) + n:]
        self.table = ConstantTable(self.ring.parameter_expression)
        self.writer = TermWriter(self.ring, self.table, notation, printer, number_format,
                                 simplify)
        self.intermediates = Intermediates(self.ring, self.writer)
        self.entries: list = []
        self._derivatives = {}
        self.chains = self._chains() if simplify else []
        self.nest = nest
        self.nest_width = None
        self._shapes: dict = {}
        self._evaluated = None
        self._settled = False

    @property
    def number_format(self) -> NumberFormat:
        """How numbers are printed (shared by every part of the document)."""
        return self.writer.number_format

    @number_format.setter
    def number_format(self, value: NumberFormat):
        self.writer.number_format = value

    # ------------------------------------------------------------------ polynomials
    def _chains(self):
        """Chains of joints whose angle sums shorten g, the diagonal of M and the pose (the
        joints have parallel axes); a trial stops as soon as it cannot win."""
        sample = sorted(self.g + [self.M[i, i] for i in range(self.n) if (i, i) in self.M]
                        + self.extra, key=len)
        sample = [p for p in sample if p]
        plain = sum(len(self.ring.split(p)) for p in sample)
        candidates = set()
        for pair in self.ring.adjacent_pairs():
            for basis in self.ring.bases(pair)[1:]:
                size = 0
                for polynomial in sample:
                    size += len(self.ring.split(self.ring.in_basis(polynomial, pair, basis)))
                    if size >= plain:
                        break
                if size < plain:
                    candidates.add(pair)
                    break
        return self.ring.chains(candidates)

    def best(self, polynomial):
        """``polynomial`` in the angle sums that make it shortest."""
        for chain in self.chains:
            options = [self.ring.in_basis(polynomial, chain, basis)
                       for basis in self.ring.bases(chain)]
            polynomial = min(options, key=lambda p: (len(self.ring.split(p)), len(p)))
        return polynomial

    def derivative(self, i: int, j: int, k: int):
        """∂M_ij/∂q_k."""
        key = (min(i, j), max(i, j), k)
        if key not in self._derivatives:
            self._derivatives[key] = self.ring.derivative(self.M[i, j], k)
        return self._derivatives[key]

    def christoffel(self, i: int, j: int, k: int):
        """c_ijk = ½(∂M_ij/∂q_k + ∂M_ik/∂q_j − ∂M_jk/∂q_i), in single-joint angles."""
        total = self.derivative(i, j, k) + self.derivative(i, k, j) - self.derivative(j, k, i)
        return self.ring.clean(total * QQ(1, 2), self.scale_M)

    # ------------------------------------------------------------------ entries
    def add(self, label: str, parts, extra_latex: str = "",
            extra_expression=sympy.Integer(0), key=None, scope=None) -> Entry | None:
        """Register an entry (its parts already in their best angles); None if zero.

        ``key`` identifies what it is (e.g. ``("M", i, j)``); an entry that is a small
        multiple of an earlier one of the same ``scope`` (section) is written as that
        multiple (b₁₃₄ = b₁₂₄, b₂₁₆ = −b₁₂₆)."""
        parts = [part for part in parts if part.polynomial]
        if not parts and not extra_latex:
            return None
        simple = len(parts) == 1 and not parts[0].multiplier and not extra_latex \
            and len(self.ring.split(parts[0].polynomial)) > 1
        alias = self._alias(parts[0], scope) if simple else None
        if alias is None:
            for part in parts:
                if part.family is not None and self.grouped:
                    for coefficient in self.ring.split(part.polynomial).values():
                        self.table.observe(part.family, coefficient)
        entry = Entry(label, parts, extra_latex, extra_expression, alias=alias, key=key)
        if alias is None and simple:
            shape, first = _shape(parts[0])
            self._shapes.setdefault((scope, shape), (entry, first))
        self.entries.append(entry)
        return entry

    def _alias(self, part, scope):
        """``(ratio, entry)`` when the part is a small multiple of an earlier entry."""
        shape, first = _shape(part)
        found = self._shapes.get((scope, shape))
        if found is None:
            return None
        entry, other = found
        ratio = first / other
        return (ratio, entry) if abs(ratio) in ALIAS_RATIOS else None

    def finish(self):
        """Name the constants (after every entry was added)."""
        self.table.finish()

    def terms(self, entry: Entry) -> list:
        """The entry's printed terms (computed once)."""
        if entry.alias is not None:
            return []
        if entry.terms is None:
            terms = []
            for part in entry.parts:
                part_terms = self.polynomial_terms(part.polynomial, part.family)
                if not part.multiplier:
                    terms += part_terms
                elif len(part_terms) == 1:
                    part_terms[0].factors += part.multiplier
                    terms += part_terms
                else:
                    terms.append(Term(Fraction(1), [], part_terms, list(part.multiplier)))
            entry.terms = terms
        return entry.terms

    def lines(self, entry: Entry, width: float = LINE) -> list:
        """The ``align*`` lines of an entry."""
        if entry.alias is not None:
            ratio, other = entry.alias
            term = Term(ratio, [Factor(other.label, sympy.Integer(1), (0,))])
            return break_lines(entry.label, sum_chunks([term], self.number_format), width)
        chunks = sum_chunks(self.terms(entry), self.number_format) if entry.parts else []
        if entry.extra_latex:
            extra = entry.extra_latex
            if chunks:
                extra = f" - {extra[1:].lstrip()}" if extra.startswith("-") else f" + {extra}"
            chunks.append(extra)
        return break_lines(entry.label, chunks, width)

    def display(self, entry: Entry):
        """The display expression of an entry (over constants and shorthands)."""
        if entry.alias is not None:
            ratio, other = entry.alias
            return sympy.Rational(ratio.numerator, ratio.denominator) * self.display(other)
        return sum_expression(self.terms(entry)) + entry.extra_expression

    def meaning(self) -> dict:
        """``{display symbol: what it stands for}``: shorthands, constants and the
        intermediate quantities (whose meanings hold other display symbols)."""
        meaning = dict(self.notation.meaning)
        meaning.update(self.table.values())
        for node in self.nodes.values():
            meaning[node.symbol] = sum_expression(node.terms)
        return meaning

    def evaluate(self, expression, values: dict) -> float:
        """The value of a display expression at ``values`` (joint positions, velocities,
        parameters): shorthands, constants and intermediate quantities resolved (30
        digits; the resolved symbols are kept for further calls with the same values)."""
        key = tuple(sorted((s.name, float(v)) for s, v in values.items()))
        if self._evaluated is None or self._evaluated[0] != key:
            known = {s: sympy.Float(v, 30) for s, v in values.items()}
            for symbol, meaning in self.notation.meaning.items():
                known[symbol] = meaning.xreplace(known).evalf(30)
            for symbol, value in self.table.values().items():
                known[symbol] = value.xreplace(known).evalf(30)
            for node in self.intermediates.ordered():
                known[node.symbol] = sum_expression(node.terms).xreplace(known).evalf(30)
            self._evaluated = (key, known)
        known = self._evaluated[1]
        return complex(sympy.sympify(expression).xreplace(known).evalf(30)).real

    # ------------------------------------------------------------------ printing
    def polynomial_terms(self, polynomial, family) -> list:
        """Terms of a polynomial, grouped by constant (or with coefficients in place); an
        entry wider than ``nest_width`` is nested by joint through shared intermediate
        quantities (:mod:`symdyn.latex.intermediates`)."""
        split = self.ring.split(polynomial)
        if family is None or not self.grouped:
            return self.writer.in_place_terms(split)
        mapped = self.writer.mapped(split, family)
        terms = self.writer.grouped_terms(mapped)
        if self.nest_width is not None and len(mapped) > NEST_INLINE and \
                width(terms, self.number_format) > self.nest_width:
            terms = self.intermediates.nested_terms(mapped, 0)
        return terms

    @property
    def nodes(self) -> dict:
        """The intermediate quantities (``Node`` objects by their normalised part)."""
        return self.intermediates.nodes

    def node_equations(self, width: float = LINE) -> list:
        """The ``align*`` lines defining each intermediate quantity, the last joint's
        first (each is defined before it is used)."""
        return self.intermediates.equations(width)

    def settle(self):
        """Compute every entry's terms: explicitly (and factored) when the whole fits in
        :data:`FLAT_LINES` lines, else with the long entries nested through intermediate
        quantities; then write in place the intermediates used only once whose definition
        is short (a name would not pay), and number the rest.  Idempotent; call before
        printing."""
        if self._settled:
            return
        self._settled = True
        self.writer.factoring = False          # first a cheap measure of the explicit form
        widths = [width(self.terms(e), self.number_format) for e in self.entries]
        if self.nest and sum(widths) / LINE > FLAT_LINES:
            self.nest_width = NEST_WIDTH
            for entry, size in zip(self.entries, widths):
                if size > NEST_WIDTH:
                    entry.terms = None
                    self.terms(entry)
        elif self.simplify:
            self.writer.factoring = True
            for entry in self.entries:
                entry.terms = None
                self.terms(entry)
        rewritten = self.intermediates.inline_single_use([e.terms for e in self.entries])
        for entry, terms in zip(self.entries, rewritten):
            entry.terms = terms
