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
from math import gcd

import sympy
from sympy.polys.domains import QQ

from .constants import ConstantTable
from .forms import (LINE, Factor, NumberFormat, Term, break_lines, common_factor, depth, monomial_key,
                    shortest_pythagorean, sum_chunks, sum_expression, visual_width)
from .notation import joint_latex
from .polynomials import TrigPolynomials


#: a document whose entries would take more lines than this is written with intermediates
FLAT_LINES = 300
#: then, an entry wider than this (letters) is nested through intermediates
NEST_WIDTH = 2 * LINE
#: the most terms (expanded, parameters included) the document's polynomials may have
#: together: beyond it a report would run to thousands of pages
TERM_BUDGET = 100_000
#: an entry this multiple of an earlier one is written as that multiple
ALIAS_RATIOS = (Fraction(1), Fraction(2), Fraction(1, 2))
#: inner sums of this many terms (from, to) are tried for a factored form
FACTOR_TERMS = (3, 10)
#: parts of at most this many terms are written in place, not named
NEST_INLINE = 2
#: an intermediate used once is written in place when it has at most this many terms
INLINE_ONCE = 4
INLINE_DEPTH = 1
INLINE_REFERENCES = False


@dataclass
class Part:
    """``multiplier · polynomial`` within an entry (the multiplier is q̈_j, q̇_j q̇_k or
    nothing); ``family`` names the constants' family, None for coefficients in place."""

    polynomial: object
    family: str | None
    multiplier: list = field(default_factory=list)


@dataclass
class Node:
    """An intermediate quantity A_{j,m}: a part shared by long entries, depending only on
    the angles of joints j, j+1, …"""

    symbol: sympy.Symbol
    latex: str
    joint: int
    factor: Factor
    terms: list
    uses: int = 0
    count: int = 0


def _times(factors, terms) -> list:
    """``factors · Σ terms`` as terms, the sum's common rational factor outside."""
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
    if content.numerator > 12 or content.denominator > 12:
        content = Fraction(1)
    content *= -1 if terms[0].number < 0 else 1
    inner = [Term(t.number / content, t.factors, t.inner, t.after) for t in terms]
    return [Term(content, factors, inner)]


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


def _width(terms, number_format) -> float:
    return sum(visual_width(c) for c in sum_chunks(terms, number_format))


def _shape(part):
    """``(key, first coefficient)``: parts with the same key are rational multiples."""
    items = sorted(part.polynomial.items())
    first = fraction(items[0][1])
    return (part.family, tuple((m, fraction(v) / first) for m, v in items)), first


def fraction(value) -> Fraction:
    return Fraction(int(value.numerator), int(value.denominator))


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
        self.number_format = NumberFormat(digits)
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
        self.entries: list = []
        self._derivatives = {}
        self._factors = {}
        self.angle_pairs = [(a.sine, a.cosine) for a in self.ring.angles.values()]
        self.chains = self._chains() if simplify else []
        self.nest = nest
        self.nest_width = None
        self._shapes: dict = {}
        self._evaluated = None
        self._dummy_symbols = ()
        self._settled = False
        self._node_counts: dict = {}
        self.factoring = False
        self.nodes: dict = {}
        self._levels = None
        self._order: dict = {}

    # ------------------------------------------------------------------ polynomials
    def _chains(self):
        """Chains of joints whose angle sums shorten g and the diagonal of M (the joints
        have parallel axes); a trial stops as soon as it cannot win."""
        sample = sorted(self.g + [self.M[i, i] for i in range(self.n) if (i, i) in self.M],
                        key=len)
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
        multiple (M₃₆ = M₂₆, b₂₁₆ = −b₁₂₆)."""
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
            for node in self._ordered_nodes():
                known[node.symbol] = sum_expression(node.terms).xreplace(known).evalf(30)
            self._evaluated = (key, known)
        known = self._evaluated[1]
        return complex(sympy.sympify(expression).xreplace(known).evalf(30)).real

    # ------------------------------------------------------------------ printing
    def polynomial_terms(self, polynomial, family) -> list:
        """Terms of a polynomial, grouped by constant (or with coefficients in place); an
        entry wider than :data:`NEST_WIDTH` is nested by joint through shared
        intermediate quantities (:meth:`nested_terms`)."""
        split = self.ring.split(polynomial)
        if family is None or not self.grouped:
            return self._in_place_terms(split)
        mapped = {}
        for monomial, coefficient in split.items():
            found = self.table.lookup(family, coefficient)
            if found is None:
                (_, value), = coefficient.items()
                mapped[monomial] = (None, fraction(value))
            else:
                ratio, constant = found
                mapped[monomial] = (constant, ratio)
        terms = self.grouped_terms(mapped)
        if self.nest_width is not None and len(mapped) > NEST_INLINE and \
                _width(terms, self.number_format) > self.nest_width:
            terms = self.nested_terms(mapped, 0)
        return terms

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
            terms.append(self._group_term(constant, part))
        return terms

    def _constant_order(self) -> dict:
        if len(self._order) != len(self.table.created):
            self._order = {id(c): index for index, c in enumerate(self.table.created)}
        return self._order

    # ------------------------------------------------------------------ nesting
    def _blocks(self):
        """Generator indices of each joint that has any, base first: the nesting levels."""
        if self._levels is None:
            by_joint = {}
            for angle in self.ring.angles.values():
                by_joint.setdefault(angle.joints[0], set()).update((angle.sine, angle.cosine))
            for joint, index in self.ring.position_index.items():
                by_joint.setdefault(joint, set()).add(index)
            self._levels = [(joint, frozenset(by_joint[joint])) for joint in sorted(by_joint)]
        return self._levels

    def nested_terms(self, mapped: dict, level: int) -> list:
        """Horner form by joint, base first: Σ_μ μ(θ_L) · (part in the later joints), a
        part of more than :data:`NEST_INLINE` terms named once as an intermediate
        quantity A_{L+1,m} shared by every entry that has it (up to a rational factor)."""
        blocks = self._blocks()
        if len(mapped) <= NEST_INLINE or level >= len(blocks):
            return self.grouped_terms(mapped)
        block = blocks[level][1]
        children = {}
        for monomial, value in mapped.items():
            outer = tuple(e if i in block else 0 for i, e in enumerate(monomial))
            inner = tuple(0 if i in block else e for i, e in enumerate(monomial))
            children.setdefault(outer, {})[inner] = value
        if len(children) == 1:
            (outer, child), = children.items()
            return _times(self.monomial_factors(outer), self.nested_terms(child, level + 1))
        terms = []
        for outer in sorted(children, key=monomial_key):
            child = children[outer]
            factors = self.monomial_factors(outer)
            if len(child) <= NEST_INLINE:
                terms += _times(factors, self.grouped_terms(child))
                continue
            zero = tuple(0 for _ in next(iter(child)))
            constant = {zero: child[zero]} if zero in child else {}
            varying = {m: v for m, v in child.items() if m != zero}
            if len(varying) <= NEST_INLINE:
                terms += _times(factors, self.grouped_terms(child))
                continue
            ratio, node = self.node(varying, level + 1)
            node.uses += 1
            reference = Term(ratio, [node.factor])
            terms += _times(factors, self.grouped_terms(constant) + [reference])
        return terms

    def node(self, mapped: dict, level: int):
        """``(ratio, node)`` with mapped = ratio · node (a new node if none matches); a node
        is named after the first joint it depends on."""
        items = sorted(mapped.items(), key=lambda mv: mv[0])
        ratio = items[0][1][1]
        key = tuple((m, id(c) if c is not None else None, r / ratio) for m, (c, r) in items)
        node = self.nodes.get(key)
        if node is None:
            normalised = {m: (c, r / ratio) for m, (c, r) in items}
            blocks = self._blocks()
            present = {i for m in mapped for i, e in enumerate(m) if e}
            first = next((index for index in range(level, len(blocks))
                          if blocks[index][1] & present), len(blocks) - 1)
            joint = blocks[first][0]
            self._node_counts[joint] = count = self._node_counts.get(joint, 0) + 1
            symbol = sympy.Symbol(f"node_{joint + 1}_{count}", real=True)
            node = Node(symbol, f"A_{{{joint + 1},{count}}}", joint,
                        Factor(f"A_{{{joint + 1},{count}}}", symbol, (5, joint, count)), [],
                        count=count)
            self.nodes[key] = node
            node.terms = self.nested_terms(normalised, first)
        return ratio, node

    def _ordered_nodes(self) -> list:
        return sorted(self.nodes.values(), key=lambda n: (-n.joint, n.count))

    def settle(self):
        """Compute every entry's terms: explicitly (and factored) when the whole fits in
        :data:`FLAT_LINES` lines, else with the long entries nested through intermediate
        quantities; then write in place the intermediates used only once whose definition
        is short (a name would not pay), and number the rest.  Idempotent; call before
        printing."""
        if self._settled:
            return
        self._settled = True
        self.factoring = False                 # first a cheap measure of the explicit form
        widths = [_width(self.terms(e), self.number_format) for e in self.entries]
        if self.nest and sum(widths) / LINE > FLAT_LINES:
            self.nest_width = NEST_WIDTH
            for entry, width in zip(self.entries, widths):
                if width > NEST_WIDTH:
                    entry.terms = None
                    self.terms(entry)
        elif self.simplify:
            self.factoring = True
            for entry in self.entries:
                entry.terms = None
                self.terms(entry)
        inline = {id(n): n for n in self.nodes.values()
                  if n.uses <= 1 and len(n.terms) <= INLINE_ONCE
                  and max((depth(t) for t in n.terms), default=0) <= INLINE_DEPTH
                  and (INLINE_REFERENCES or
                       not any(f.order[0] == 5 for t in n.terms for f in t.factors))}
        if inline:
            for node in self.nodes.values():
                node.terms = self._inline(node.terms, inline)
            for entry in self.entries:
                if entry.terms:
                    entry.terms = self._inline(entry.terms, inline)
            self.nodes = {k: n for k, n in self.nodes.items() if id(n) not in inline}
        counts = {}
        for node in self._ordered_nodes():
            counts[node.joint] = counts.get(node.joint, 0) + 1
            node.count = counts[node.joint]
            node.latex = f"A_{{{node.joint + 1},{node.count}}}"
            node.factor.latex = node.latex
            node.factor.order = (5, node.joint, node.count)

    def _inline(self, terms, inline) -> list:
        out = []
        for term in terms:
            inner = self._inline(term.inner, inline) if term.inner else term.inner
            nodes = [f for f in term.factors if f.order[0] == 5 and
                     any(n.factor is f for n in inline.values())]
            if not nodes:
                out.append(Term(term.number, term.factors, inner, term.after))
                continue
            [factor] = nodes
            node = next(n for n in inline.values() if n.factor is factor)
            rest = [f for f in term.factors if f is not factor]
            body = self._inline(node.terms, inline)
            if len(body) == 1:
                out.append(Term(term.number * body[0].number, rest + body[0].factors,
                                body[0].inner, term.after + body[0].after))
            elif not rest and not term.after and term.number == 1:
                out += body
            else:
                out.append(Term(term.number, rest, body, term.after))
        return out

    def node_equations(self, width: float = LINE) -> list:
        """The ``align*`` lines defining each intermediate quantity, the last joint's
        first (each is defined before it is used)."""
        return [break_lines(node.latex, sum_chunks(node.terms, self.number_format), width)
                for node in self._ordered_nodes()]

    # ------------------------------------------------------------------ factors
    def _group_term(self, constant, polynomial: dict) -> Term:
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
                sums.sort(key=lambda t: _width(t, self.number_format))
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
        if sum(_width(t, self.number_format) + 2 for t in sums) >= \
                _width(self._terms_of(polynomial), self.number_format):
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

    def _in_place_terms(self, split) -> list:
        """Terms with each coefficient written in the link parameters (its common
        parameter factor outside brackets)."""
        terms = []
        for monomial in sorted(split, key=monomial_key):
            coefficient = {m: fraction(v) for m, v in split[monomial].items()}
            factors = self.monomial_factors(monomial)
            if len(coefficient) == 1:
                (m, value), = coefficient.items()
                terms.append(Term(value, self.parameter_factors(m) + factors))
                continue
            common, content, rest = common_factor(coefficient)
            inner = [Term(value, self.parameter_factors(m))
                     for m, value in sorted(rest.items(), key=lambda mv: monomial_key(mv[0]))]
            outer = self.parameter_factors(common) + factors
            if not outer:
                terms += [Term(t.number * content, t.factors) for t in inner]
            else:
                terms.append(Term(content, outer, inner))
        return terms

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
