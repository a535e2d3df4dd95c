"""Trigonometric polynomials of the joint angles, the exact form the reading path works in.

An entry of M, g or a Christoffel symbol of a serial arm is a polynomial in the sines and
cosines of the joint angles θ_j = q_j + o_j (revolute joints; o_j a constant offset found in
the expressions), in the positions q_j of prismatic joints and in the robot's free
parameters.  :class:`TrigPolynomials` reads SymPy expressions into one sparse polynomial ring
over those generators (exact rational coefficients) and keeps each polynomial in the
canonical form in which no sine has a power above one (s² = 1 − c²), so that equal functions
have equal polynomials.  It also differentiates (∂s_j/∂q_j = c_j, ∂c_j/∂q_j = −s_j) and
rewrites a polynomial in angle sums θ_23 = θ_2 + θ_3 (s_23, c_23), the form in which the
entries of arms with parallel joint axes are short.

Numbers that are not rational (sqrt(2)/2, a cosine SymPy left as a double) are taken as the
exact rationals of their doubles; the polynomials are then *inexact* and a term whose
coefficient is below round-off relative to its entry is dropped (:meth:`clean`, with the
code path's rule: :data:`symdyn.symbolic.ring_reader.ROUND_OFF`).  Expressions are read by
the reader the code path uses too (:class:`symdyn.symbolic.ring_reader.RingReader`).
"""
from __future__ import annotations

import itertools
from collections import Counter, defaultdict
from dataclasses import dataclass
from math import comb

import sympy
from sympy.polys.domains import QQ
from sympy.polys.rings import ring

from ..model.exact import cos_sin
from ..symbolic.ring_reader import NotPolynomial, RingReader, drop_round_off

#: angle sums of at most this many joints are tried
LONGEST_RUN = 3


class TooManyTerms(ValueError):
    """The expanded polynomials outgrew the budget given to :class:`TrigPolynomials`."""


class NotTrigonometricPolynomial(NotPolynomial):
    """An expression that is not a polynomial in the sines and cosines of the joint angles
    (e.g. a revolute angle outside sin/cos, or a non-integer multiple of an angle)."""


@dataclass(frozen=True)
class Angle:
    """θ_A = Σ_{j in joints} (q_j + o_j): a joint angle or a sum of consecutive ones.

    ``joints`` are 0-based joint indices in increasing order; ``sine`` and ``cosine`` are the
    indices of its generators in the ring."""

    joints: tuple
    sine: int
    cosine: int


class TrigPolynomials:
    """The ring of one document's polynomials (see the module docstring).

    Parameters
    ----------
    q : sequence of sympy.Symbol
        Joint positions q1..qn.
    expressions : iterable of sympy.Expr
        Every expression that will be read (to find the angles, offsets, prismatic joints
        and parameter atoms).
    budget : int, optional
        The most terms the polynomials read may have together, intermediate expansions
        included (:class:`TooManyTerms` beyond it, raised as soon as it is passed).
    """

    def __init__(self, q, expressions, budget: int | None = None):
        self.q = tuple(q)
        self.budget = budget
        self.terms_read = 0
        self.joint_of = {symbol: index for index, symbol in enumerate(self.q)}
        expressions = [sympy.sympify(e) for e in expressions]
        scan = _Scan(self.joint_of)
        for expression in expressions:
            scan.visit(expression)
        if scan.bare & scan.angular:
            joint = min(scan.bare & scan.angular)
            raise NotTrigonometricPolynomial(
                f"q{joint + 1} occurs both inside and outside sin/cos")
        self.revolute = tuple(sorted(scan.angular))
        self.prismatic = tuple(sorted(scan.bare))
        self.offsets = {j: _offset(scan.offsets[j]) for j in self.revolute}
        runs = [(j,) for j in self.revolute]
        for length in range(2, LONGEST_RUN + 1):
            runs += [tuple(self.revolute[i:i + length])
                     for i in range(len(self.revolute) - length + 1)]
        generators = []
        self.angles = {}
        for run in runs:
            self.angles[run] = Angle(run, len(generators), len(generators) + 1)
            generators += [sympy.sin(sum(self._theta(j) for j in run)),
                           sympy.cos(sum(self._theta(j) for j in run))]
        self.position_index = {}
        for j in self.prismatic:
            self.position_index[j] = len(generators)
            generators.append(self.q[j])
        self.joint_generators = len(generators)
        atoms = sorted(scan.atoms, key=sympy.default_sort_key)
        self.atom_index = {}
        for atom in atoms:
            self.atom_index[atom] = len(generators)
            generators.append(atom)
        self.generators = tuple(generators)
        self.ring, *self._gens = ring([sympy.Dummy(f"x{k}") for k in range(len(generators))],
                                      QQ)
        pairs = [(a.sine, a.cosine) for a in self.angles.values()]
        for atom in atoms:
            if isinstance(atom, sympy.sin) and sympy.cos(atom.args[0]) in self.atom_index:
                pairs.append((self.atom_index[atom],
                              self.atom_index[sympy.cos(atom.args[0])]))
        self.pairs = tuple(pairs)
        self.inexact = False
        self._cache = {}
        self._reader = _Reader(self)

    # ------------------------------------------------------------------ reading
    def _theta(self, joint):
        return self.q[joint] + self.offsets.get(joint, 0)

    def offset(self, joint):
        """o_j of a revolute joint (0 when the expressions have none)."""
        return self.offsets.get(joint, sympy.Integer(0))

    def read(self, expression):
        """The canonical polynomial of ``expression``.

        Raises
        ------
        NotTrigonometricPolynomial
        """
        value = self.clean(self.reduce(self._reader.read(sympy.sympify(expression))))
        self.terms_read += len(value)
        self._check(0)
        return value

    def _check(self, size: int):
        if self.budget is not None and self.terms_read + size > self.budget:
            raise TooManyTerms(f"more than {self.budget} terms once expanded")

    def _number(self, node):
        if node.is_Rational:
            return QQ(int(node.p), int(node.q))
        value = complex(node.evalf(30))
        if value.imag:
            raise NotTrigonometricPolynomial(f"complex constant {node}")
        self.inexact = True
        numerator, denominator = float(value.real).as_integer_ratio()
        return QQ(numerator, denominator)

    def _trigonometric(self, argument):
        """(cos, sin) of ``argument`` = Σ k_j q_j + r as ring elements."""
        multiples, rest = _linear(argument, self.joint_of)
        if not multiples:
            raise NotTrigonometricPolynomial(f"unexpected constant angle {argument}")
        cosine, sine = self.ring.one, self.ring.zero
        for joint, multiple in multiples.items():
            angle = self.angles[(joint,)]
            c, s = self._gens[angle.cosine], self._gens[angle.sine]
            if multiple < 0:
                s, multiple = -s, -multiple
            for _ in range(multiple):
                cosine, sine = cosine * c - sine * s, sine * c + cosine * s
        residual = sympy.expand(rest - sum((m * self.offset(j) for j, m in multiples.items()),
                                           sympy.Integer(0)))
        if residual != 0:
            if residual.free_symbols:
                if sympy.sin(residual) not in self.atom_index:
                    raise NotTrigonometricPolynomial(f"cannot read the angle {argument}")
                c = self._gens[self.atom_index[sympy.cos(residual)]]
                s = self._gens[self.atom_index[sympy.sin(residual)]]
            else:
                c_value, s_value = cos_sin(residual)
                c, s = self.ring(self._number(c_value)), self.ring(self._number(s_value))
            cosine, sine = cosine * c - sine * s, sine * c + cosine * s
        return cosine, sine

    # ------------------------------------------------------------------ algebra
    def reduce(self, polynomial):
        """Every s^k (k >= 2) rewritten as s^(k mod 2) (1 − c²)^(k div 2), for each angle
        and each pair sin(x), cos(x) of parameter atoms."""
        for sine, cosine in self.pairs:
            if not any(monomial[sine] >= 2 for monomial in polynomial):
                continue
            out = defaultdict(lambda: QQ(0))
            for monomial, coefficient in polynomial.items():
                power = monomial[sine]
                if power < 2:
                    out[monomial] += coefficient
                    continue
                half, remainder = divmod(power, 2)
                exponents = list(monomial)
                exponents[sine] = remainder
                for k in range(half + 1):
                    shifted = list(exponents)
                    shifted[cosine] += 2 * k
                    out[tuple(shifted)] += coefficient * (comb(half, k) * (-1) ** k)
            polynomial = self.ring({m: c for m, c in out.items() if c})
        return polynomial

    def clean(self, polynomial, scale: float = 0.0):
        """``polynomial`` without terms below round-off relative to its largest one, or to
        ``scale`` (the largest coefficient of the matrix it belongs to) when that is larger;
        only when some constant was inexact (in exact arithmetic nothing is dropped)."""
        if not self.inexact:
            return polynomial
        return drop_round_off(self.ring, polynomial, scale)

    def derivative(self, polynomial, joint: int):
        """∂/∂q_joint of a polynomial in the single-joint angles (canonical form)."""
        if joint in self.position_index:
            return polynomial.diff(self._gens[self.position_index[joint]])
        if joint not in self.offsets:
            return self.ring.zero
        angle = self.angles[(joint,)]
        out = defaultdict(lambda: QQ(0))
        for monomial, coefficient in polynomial.items():
            s, c = monomial[angle.sine], monomial[angle.cosine]
            if s:
                exponents = list(monomial)
                exponents[angle.sine] -= 1
                exponents[angle.cosine] += 1
                out[tuple(exponents)] += coefficient * s
            if c:
                exponents = list(monomial)
                exponents[angle.cosine] -= 1
                exponents[angle.sine] += 1
                out[tuple(exponents)] -= coefficient * c
        return self.clean(self.reduce(self.ring({m: v for m, v in out.items() if v})))

    # ------------------------------------------------------------------ angle sums
    def chains(self, candidates):
        """Maximal runs of consecutive revolute joints linked by ``candidates`` (pairs of
        consecutive revolute joints), each at most :data:`LONGEST_RUN` long."""
        chains, current = [], []
        for joint in self.revolute:
            if current and (current[-1], joint) in candidates and len(current) < LONGEST_RUN:
                current.append(joint)
            else:
                if len(current) > 1:
                    chains.append(tuple(current))
                current = [joint]
        if len(current) > 1:
            chains.append(tuple(current))
        return chains

    def adjacent_pairs(self):
        """Pairs of consecutive revolute joints."""
        return list(zip(self.revolute, self.revolute[1:]))

    def bases(self, chain):
        """Every basis of the chain's angles made of runs of consecutive joints (each a
        tuple of runs whose indicator vectors form a unimodular matrix), the plain joint
        angles first."""
        runs = [run for run in self.angles if set(run) <= set(chain)
                and tuple(sorted(run)) == run
                and chain[chain.index(run[0]):chain.index(run[0]) + len(run)] == run]
        found = []
        for choice in itertools.combinations(runs, len(chain)):
            matrix = sympy.Matrix([[1 if j in run else 0 for j in chain] for run in choice])
            if abs(matrix.det()) == 1:
                found.append(choice)
        plain = tuple((j,) for j in chain)
        found.sort(key=lambda basis: (basis != plain, sum(len(r) for r in basis)))
        return found

    def in_basis(self, polynomial, chain, basis):
        """``polynomial`` (in single-joint angles) rewritten in the angles of ``basis``."""
        plain = tuple((j,) for j in chain)
        if basis == plain:
            return polynomial
        key = (chain, basis)
        substitution = self._cache.get(key)
        if substitution is None:
            substitution = self._substitution(chain, basis)
            self._cache[key] = substitution
        cached_powers = {}
        out = defaultdict(lambda: QQ(0))
        indices = [(self.angles[(j,)].sine, self.angles[(j,)].cosine) for j in chain]
        for monomial, coefficient in polynomial.items():
            exponents = list(monomial)
            factor = self.ring.one
            for (sine, cosine), (sine_value, cosine_value) in zip(indices, substitution):
                a, b = exponents[sine], exponents[cosine]
                if a or b:
                    power_key = (sine, a, b)
                    power = cached_powers.get(power_key)
                    if power is None:
                        power = sine_value ** a * cosine_value ** b
                        cached_powers[power_key] = power
                    factor = factor * power
                    exponents[sine] = exponents[cosine] = 0
            rest = tuple(exponents)
            for m, c in factor.items():
                out[tuple(x + y for x, y in zip(m, rest))] += c * coefficient
        return self.clean(self.reduce(self.ring({m: c for m, c in out.items() if c})))

    def _substitution(self, chain, basis):
        """(sin θ_j, cos θ_j) of each joint of the chain in the basis angles."""
        matrix = sympy.Matrix([[1 if j in run else 0 for j in chain] for run in basis])
        inverse = matrix.inv()          # θ_plain = inverse · θ_basis
        values = []
        for row in range(len(chain)):
            cosine, sine = self.ring.one, self.ring.zero
            for column, run in enumerate(basis):
                multiple = int(inverse[row, column])
                if not multiple:
                    continue
                angle = self.angles[run]
                c, s = self._gens[angle.cosine], self._gens[angle.sine]
                if multiple < 0:
                    s, multiple = -s, -multiple
                for _ in range(multiple):
                    cosine, sine = cosine * c - sine * s, sine * c + cosine * s
            values.append((self.reduce(sine), self.reduce(cosine)))
        return values

    # ------------------------------------------------------------------ splitting
    def split(self, polynomial):
        """``{joint monomial: {parameter monomial: coefficient}}``: the polynomial as a
        polynomial in the joint generators whose coefficients are polynomials in the
        parameter atoms."""
        cut = self.joint_generators
        out = defaultdict(dict)
        for monomial, coefficient in polynomial.items():
            out[monomial[:cut]][monomial[cut:]] = coefficient
        return dict(out)

    def parameter_expression(self, coefficient: dict):
        """A coefficient of :meth:`split` as a SymPy expression in the parameter atoms."""
        atoms = self.generators[self.joint_generators:]
        terms = []
        for monomial, value in coefficient.items():
            factors = [atom ** power for atom, power in zip(atoms, monomial) if power]
            terms.append(sympy.Mul(sympy.Rational(int(value.numerator),
                                                  int(value.denominator)), *factors))
        return sympy.Add(*terms)

    def expression(self, polynomial):
        """A polynomial as a SymPy expression in sin/cos of the angles, prismatic q_j and
        the parameter atoms (exact; for checks)."""
        terms = []
        for monomial, value in polynomial.items():
            factors = [g ** p for g, p in zip(self.generators, monomial) if p]
            terms.append(sympy.Mul(sympy.Rational(int(value.numerator),
                                                  int(value.denominator)), *factors))
        return sympy.Add(*terms)


def _offset(candidates: Counter):
    """The offset most joint-angle arguments of one joint carry (0 on a tie)."""
    if not candidates:
        return sympy.Integer(0)
    best = max(candidates.values())
    tied = [value for value, count in candidates.items() if count == best]
    return sympy.Integer(0) if 0 in tied else sorted(tied, key=sympy.default_sort_key)[0]


def _linear(argument, joint_of):
    """``({joint: integer multiple}, rest)`` of a trigonometric argument Σ k_j q_j + rest.

    Raises
    ------
    NotTrigonometricPolynomial
        If a joint's multiple is not an integer or the argument is not linear in q.
    """
    multiples = Counter()
    rest = []
    for term in sympy.Add.make_args(sympy.expand(argument)):
        coefficient, factor = term.as_coeff_Mul()
        if factor in joint_of:
            if not coefficient.is_Integer:
                raise NotTrigonometricPolynomial(f"non-integer multiple of an angle: {term}")
            multiples[joint_of[factor]] += int(coefficient)
        elif term.free_symbols & set(joint_of):
            raise NotTrigonometricPolynomial(f"argument not linear in q: {argument}")
        else:
            rest.append(term)
    return {j: k for j, k in multiples.items() if k}, sympy.Add(*rest)


class _Scan:
    """One walk over the expressions: which joints are angles (inside sin/cos) and which
    positions (outside), the offsets of single-joint arguments, and the parameter atoms."""

    def __init__(self, joint_of):
        self.joint_of = joint_of
        self.angular, self.bare = set(), set()
        self.offsets = defaultdict(Counter)
        self.atoms = set()
        self.seen = set()

    def visit(self, node):
        stack = [node]
        while stack:
            node = stack.pop()
            if node in self.seen:
                continue
            self.seen.add(node)
            if node.is_Symbol:
                if node in self.joint_of:
                    self.bare.add(self.joint_of[node])
                else:
                    self.atoms.add(node)
            elif node.is_number:
                continue
            elif node.is_Add or node.is_Mul or (node.is_Pow and node.exp.is_Integer
                                                and node.exp >= 0):
                stack.extend(node.args)
            elif isinstance(node, (sympy.sin, sympy.cos)) and \
                    node.args[0].free_symbols & set(self.joint_of):
                multiples, rest = _linear(node.args[0], self.joint_of)
                self.angular.update(multiples)
                if len(multiples) == 1 and list(multiples.values())[0] == 1:
                    self.offsets[list(multiples)[0]][rest] += 1
                if rest.free_symbols:
                    stack.extend([sympy.sin(rest), sympy.cos(rest)])
            elif node.free_symbols & set(self.joint_of):
                raise NotTrigonometricPolynomial(f"cannot read {node}")
            else:
                self.atoms.add(node)
                if isinstance(node, sympy.sin):
                    self.atoms.add(sympy.cos(node.args[0]))


class _Reader(RingReader):
    """The reader of :class:`TrigPolynomials`: its angle, position and parameter-atom
    generators as leaves, sin and cos of joint angles expanded by angle addition, numbers
    as exact rationals (of their doubles where they are not rational), the term budget
    watched as products grow."""

    error = NotTrigonometricPolynomial

    def __init__(self, polynomials: TrigPolynomials):
        super().__init__(polynomials.ring)
        self.polynomials = polynomials

    def leaf(self, node):
        polynomials = self.polynomials
        if node in polynomials.atom_index:
            return polynomials._gens[polynomials.atom_index[node]]
        if node.is_Symbol:
            joint = polynomials.joint_of.get(node)
            if joint is None or joint not in polynomials.position_index:
                raise NotTrigonometricPolynomial(f"unexpected symbol {node}")
            return polynomials._gens[polynomials.position_index[joint]]
        return None

    def constant(self, node):
        return self.polynomials._number(node)

    def function(self, node):
        if isinstance(node, (sympy.sin, sympy.cos)):
            cosine, sine = self.polynomials._trigonometric(node.args[0])
            return sine if isinstance(node, sympy.sin) else cosine
        raise NotTrigonometricPolynomial(f"cannot read {node}")

    def grown(self, value) -> None:
        self.polynomials._check(len(value))
