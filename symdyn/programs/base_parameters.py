"""Base parameters: the combinations of standard parameters that the torques determine.

tau = Y(q, dq, ddq) beta for the standard parameters beta
(:mod:`symdyn.model.standard_parameters`), but Y has dependent columns: a parameter that
never moves (link 1's inertia off its axis) has a zero column, and parts of a link's mass
distribution move exactly as the link before it (Khalil & Gautier's regrouping).  With
Y stacked over random states and its columns scaled to unit norm, the numeric rank r is the
number of diagonal entries of R in the column-pivoted QR factorisation Y P = Q R with

    |R_ii| > RANK_TOLERANCE * |R_11|       (RANK_TOLERANCE = 1e-8),

a threshold seven orders of magnitude above the rounding of the double-precision
regressor (|R_ii| / |R_11| <= 1e-15 for every dependent column of the bundled arms) and
as far below their physical effects (the smallest independent |R_ii| / |R_11| is 0.12,
planar2r, to 0.43, Puma 560); a spectrum with entries between 1e-12 and 1e-6 is reported
as ambiguous (logged), and the exact rank (below) must agree.

The base parameters then follow Gautier's construction (Gautier 1990, "Numerical
calculation of the base inertial parameters of robots"): choose r independent columns
Y_1 (greedily in :data:`PRIORITY` order, so that, as in Khalil's rules, a link's YY, MZ
and M are the ones regrouped into the links before it), write the others as
Y_2 = Y_1 K, and then

    tau = Y_1 (beta_1 + K beta_2) = Y_b beta_b,     beta_b = beta_1 + K beta_2.

K is found *exactly*: the regressor is evaluated in rational arithmetic at states whose
cosines and sines are rational (cos = (1 - t^2)/(1 + t^2), sin = 2t/(1 + t^2)), with the
robot's decimal numbers taken as the exact decimals they are written as, and free
parameters of the geometry (``l1``, ``g`` ...) kept as symbols (rational functions over
them); a reduced row echelon form of that stacked matrix gives K with exact entries,
e.g. ``ZZR2 = ZZ2 + XX3 + a2^2 M3``.  Where the robot has numbers that are not exact
(an angle of 0.3 rad, whose cosine is transcendental), K comes from least squares on the
numeric regressor instead (``exact`` is then False).
"""
from __future__ import annotations

import logging
import math
import random
from dataclasses import dataclass
from fractions import Fraction
from functools import lru_cache

import numpy as np
import sympy
from sympy.polys.matrices import DomainMatrix

from ..errors import SymdynError
from ..model.standard_parameters import (OFFSET_KIND, StandardParameters, parameter_kind,
                                         parameter_link)
from ..numeric.evaluation import NotExact, ProgramEvaluator, exact_number
from ..symbolic.conventions import joint_symbols
from .regressor import regressor_program

log = logging.getLogger(__name__)

#: |R_ii| / |R_11| above this counts towards the rank (columns scaled to unit norm).
RANK_TOLERANCE = 1e-8
#: Ratios between these two are ambiguous (neither rounding nor a physical effect).
AMBIGUOUS = (1e-12, 1e-6)
#: Within a link, the order in which columns are chosen as independent: parameters late in
#: this order are the ones regrouped into others (Khalil: YY, MZ, M of a revolute link).
PRIORITY = ("XX", "XY", "XZ", "YZ", "ZZ", "MX", "MY", "YY", "MZ", "M", "IA", "FV", "FC",
            OFFSET_KIND)


@dataclass(frozen=True, eq=False)
class BaseParameters:
    """The base parameters of a robot and its base regressor.

    Attributes
    ----------
    standard : StandardParameters
        The standard parameters beta (``standard.names``, ``standard.symbols``).
    q, dq, ddq : tuple of sympy.Symbol
    assignments : tuple of (sympy.Symbol, sympy.Expr)
        The regressor program (forward-differentiated Newton–Euler).
    regressor : sympy.Matrix
        (n, P) standard regressor Y in terms of the program's symbols.
    rank : int
        Numeric rank r of Y (= the number of base parameters).
    independent : tuple of int
        Indices into beta of the r columns kept, in the order of the base parameters.
    combination : sympy.Matrix
        (r, P): beta_b = combination * beta (exact rationals or rational functions of the
        geometry's free parameters when ``exact``; floats otherwise).
    names : tuple of str
        ``ZZR2`` for ZZ2 with others regrouped into it, ``XY3`` for a parameter alone.
    exact : bool
    spectrum : tuple of float
        |R_ii| / |R_11| of the pivoted QR of the column-scaled stacked regressor.
    zero_columns : tuple of str
        Standard parameters that have no effect on tau at all.
    """

    standard: StandardParameters
    q: tuple
    dq: tuple
    ddq: tuple
    assignments: tuple
    regressor: sympy.Matrix
    rank: int
    independent: tuple
    combination: sympy.Matrix
    names: tuple
    exact: bool
    spectrum: tuple
    zero_columns: tuple

    @property
    def count(self) -> int:
        return len(self.names)

    @property
    def robot(self):
        return self.standard.robot

    @property
    def symbols(self) -> tuple:
        return tuple(sympy.Symbol(name, real=True) for name in self.names)

    @property
    def base_regressor(self) -> sympy.Matrix:
        """Y_b (n, r): the independent columns of Y, in program symbols."""
        return self.regressor.extract(list(range(self.regressor.rows)), list(self.independent))

    @property
    def expressions(self) -> tuple:
        """beta_b as expressions in the standard symbols."""
        beta = sympy.Matrix(self.standard.symbols)
        return tuple(sympy.expand(e) for e in self.combination * beta)

    def formatted(self) -> tuple:
        """Each base parameter as text, ``"ZZ2 + IA2 - 0.18645124*M2 - ..."``: its own
        standard parameter first, then the others in standard order; terminating fractions
        are printed as the exact decimals they are."""
        out = []
        for i, index in enumerate(self.independent):
            row = self.combination.row(i)
            order = [index] + [j for j in range(self.standard.count)
                               if j != index and row[j] != 0]
            out.append(format_combination([(row[j], self.standard.names[j]) for j in order]))
        return tuple(out)

    @property
    def parameters(self) -> tuple:
        """Free parameters of the geometry that Y_b and the combination depend on."""
        return self.robot.parameters

    def combination_matrix(self, parameter_values=None) -> np.ndarray:
        """The combination as floats, (r, P); ``parameter_values`` gives the geometry's free
        parameters (by name) when it has any."""
        matrix = self.combination
        if self.parameters:
            if not parameter_values:
                raise SymdynError(f"{self.robot.name} has free parameters "
                                  f"{', '.join(self.robot.parameter_names)}; give their values")
            by_name = {s.name: s for s in self.parameters}
            matrix = matrix.xreplace({by_name[k]: sympy.Float(v)
                                      for k, v in parameter_values.items() if k in by_name})
        return np.array(matrix.evalf(), dtype=float)

    def values(self, standard_values, parameter_values=None) -> np.ndarray:
        """beta_b of a standard parameter vector, (r,)."""
        return self.combination_matrix(parameter_values) @ np.asarray(standard_values, float)

    def evaluator(self, base: bool = True) -> ProgramEvaluator:
        """An evaluator of Y_b (or Y) at numeric q, dq, ddq (and geometry parameters),
        entries row-major; see :func:`evaluate_regressor`."""
        return _evaluator(self, base)

    def evaluate(self, q, dq, ddq, parameter_values=None, base: bool = True) -> np.ndarray:
        """Y_b(q, dq, ddq) (or Y), shape (N, n, r) for states of shape (N, n)."""
        return evaluate_regressor(self, q, dq, ddq, parameter_values, base)


@lru_cache(maxsize=16)
def _evaluator(base_parameters, base):
    matrix = base_parameters.base_regressor if base else base_parameters.regressor
    inputs = [*base_parameters.q, *base_parameters.dq, *base_parameters.ddq,
              *base_parameters.parameters]
    return ProgramEvaluator(base_parameters.assignments, list(matrix), inputs)


def evaluate_regressor(base_parameters, q, dq, ddq, parameter_values=None, base=True):
    """Y_b (or Y) at a batch of states: (N, n, r) (or (N, n, P)) float64."""
    q, dq, ddq = (np.atleast_2d(np.asarray(x, dtype=float)) for x in (q, dq, ddq))
    n = base_parameters.standard.dof
    if q.shape[-1] != n or q.shape != dq.shape or q.shape != ddq.shape:
        raise SymdynError(f"q, dq, ddq: expected equal shapes (N, {n}), got {q.shape}, "
                          f"{dq.shape}, {ddq.shape}")
    count = q.shape[0]
    extra = []
    for symbol in base_parameters.parameters:
        if not parameter_values or symbol.name not in parameter_values:
            raise SymdynError(f"{base_parameters.robot.name}: no value for the free "
                              f"parameter {symbol.name}")
        extra.append(float(parameter_values[symbol.name]))
    columns = base_parameters.count if base else base_parameters.standard.count
    values = _evaluator(base_parameters, base)([*q.T, *dq.T, *ddq.T, *extra])
    out = np.empty((count, n * columns))
    for index, value in enumerate(values):
        out[:, index] = value
    return out.reshape(count, n, columns)


def standard_regressor(standard: StandardParameters, robot=None):
    """(assignments, Y (n, P)) of the standard parameters, offsets included as constant
    columns; ``robot`` replaces the described robot's geometry (its exact twin)."""
    parametrised = StandardParameters(robot or standard.robot, standard.rotor,
                                      standard.friction, standard.offset).parametrised_robot()
    q, dq, ddq = joint_symbols(standard.dof)
    program, matrix = regressor_program(parametrised, q, dq, ddq,
                                        standard.regressor_symbols())
    columns = []
    regressor_columns = {s: j for j, s in enumerate(standard.regressor_symbols())}
    for symbol in standard.symbols:
        if parameter_kind(symbol.name) == OFFSET_KIND:
            column = sympy.zeros(standard.dof, 1)
            column[parameter_link(symbol.name) - 1] = 1
        else:
            column = matrix[:, regressor_columns[symbol]]
        columns.append(column)
    return tuple(program.assignments), sympy.ImmutableMatrix(sympy.Matrix.hstack(*columns))


def _decimal(value) -> str | None:
    """The exact decimal of a rational whose denominator is 2^a 5^b, else None."""
    denominator, twos, fives = int(value.q), 0, 0
    while denominator % 2 == 0:
        denominator, twos = denominator // 2, twos + 1
    while denominator % 5 == 0:
        denominator, fives = denominator // 5, fives + 1
    if denominator != 1:
        return None
    digits = max(twos, fives)
    scaled = abs(int(value.p)) * 10 ** digits // int(value.q)
    text = str(scaled).rjust(digits + 1, "0")
    return f"{text[:-digits]}.{text[-digits:]}" if digits else text


def format_combination(terms) -> str:
    """``[(coefficient, name), ...]`` as ``"ZZ2 + 0.5*M3 - l1**2*M2 + (l1 + l2)*M3"``."""
    pieces = []
    for coefficient, name in terms:
        coefficient = sympy.sympify(coefficient)
        negative = coefficient.could_extract_minus_sign()
        size = -coefficient if negative else coefficient
        if size == 1:
            text = name
        elif size.is_Rational:
            text = f"{_decimal(size) or size}*{name}"
        elif size.is_Float:
            text = f"{float(size):.17g}*{name}"
        elif size.is_Add:
            text = f"({size})*{name}"
        else:
            text = f"{size}*{name}"
        sign = "-" if negative else "+"
        pieces.append((sign, text))
    if not pieces:
        return "0"
    first_sign, first = pieces[0]
    out = ("-" if first_sign == "-" else "") + first
    for sign, text in pieces[1:]:
        out += f" {sign} {text}"
    return out


def priority_order(standard: StandardParameters) -> list:
    """Column indices of beta in the order independent columns are chosen."""
    rank = {kind: i for i, kind in enumerate(PRIORITY)}
    keyed = [(parameter_link(name), rank[parameter_kind(name)], index)
             for index, name in enumerate(standard.names)]
    return [index for _, _, index in sorted(keyed)]


def random_states(robot, count: int, seed: int = 0):
    """``count`` states spread over the joint space: q uniform in [-pi, pi] (revolute) or
    [-1, 1] m (prismatic), dq and ddq uniform in [-2, 2]."""
    generator = np.random.default_rng(seed)
    n = robot.dof
    span = np.array([math.pi if link.is_revolute else 1.0 for link in robot.links])
    q = generator.uniform(-1, 1, (count, n)) * span
    dq = generator.uniform(-2, 2, (count, n))
    ddq = generator.uniform(-2, 2, (count, n))
    return q, dq, ddq


def numeric_rank(matrix: np.ndarray):
    """(rank, spectrum, column norms) of a stacked regressor (rows, P) by column-pivoted QR
    of its unit-norm columns (zero columns are left out)."""
    try:
        from scipy.linalg import qr
    except ImportError:
        raise SymdynError("base parameters need scipy: pip install 'symdyn[identify]'") \
            from None
    norms = np.linalg.norm(matrix, axis=0)
    largest = norms.max() if norms.size else 0.0
    if largest == 0:
        return 0, (), norms
    nonzero = norms > 1e-13 * largest
    scaled = matrix[:, nonzero] / norms[nonzero]
    _, r, _ = qr(scaled, mode="economic", pivoting=True)
    diagonal = np.abs(np.diag(r))
    spectrum = diagonal / diagonal[0]
    rank = int(np.sum(spectrum > RANK_TOLERANCE))
    ambiguous = spectrum[(spectrum > AMBIGUOUS[0]) & (spectrum < AMBIGUOUS[1])]
    if ambiguous.size:
        log.warning("the rank decision is not clear-cut: |R_ii|/|R_11| = %s lie between "
                    "%g and %g (rank taken as %d with tolerance %g)",
                    ", ".join(f"{x:.3g}" for x in ambiguous), *AMBIGUOUS, rank,
                    RANK_TOLERANCE)
    return rank, tuple(float(x) for x in spectrum), norms


def _greedy_independent(matrix: np.ndarray, order, norms) -> list:
    """The first columns in ``order`` that are independent of those chosen before them
    (Gram–Schmidt with reorthogonalisation on unit-norm columns)."""
    basis = np.zeros((matrix.shape[0], 0))
    chosen = []
    largest = norms.max()
    for index in order:
        if norms[index] <= 1e-13 * largest:
            continue
        column = matrix[:, index] / norms[index]
        residual = column - basis @ (basis.T @ column)
        residual = residual - basis @ (basis.T @ residual)
        size = np.linalg.norm(residual)
        if size > 1e-10:
            basis = np.column_stack([basis, residual / size])
            chosen.append(index)
    return chosen


def _rational_point(generator) -> tuple:
    """(cos, sin) of an angle with both rational: t = tan(angle / 2) rational."""
    t = Fraction(generator.randint(-12, 12), generator.randint(1, 7))
    return (1 - t * t) / (1 + t * t), 2 * t / (1 + t * t)


def _rational(generator, low=-3, high=3) -> Fraction:
    value = Fraction(0)
    while value == 0:
        value = Fraction(generator.randint(low * 8, high * 8), generator.randint(1, 8))
    return value


class _ExactInputs:
    """The inputs of the exact regressor evaluation: sin/cos of each revolute joint (as
    atoms), sign(dq) (as atoms), dq, ddq, prismatic q and the geometry's symbols."""

    def __init__(self, robot, assignments, matrix, q, dq, ddq, domain):
        self.domain = domain
        atoms = set()
        for _, value in assignments:
            atoms |= value.atoms(sympy.sin, sympy.cos, sympy.sign)
        for value in matrix:
            atoms |= sympy.sympify(value).atoms(sympy.sin, sympy.cos, sympy.sign)
        self.trig = {}                       # atom -> (joint, func, cos(delta), sin(delta))
        self.signs = {}                      # atom -> joint
        offsets = {}
        for atom in sorted(atoms, key=sympy.default_sort_key):
            argument = atom.args[0]
            if atom.func is sympy.sign:
                if argument not in dq:
                    raise NotExact(f"sign of {argument}")
                self.signs[atom] = dq.index(argument)
                continue
            joints = [k for k, symbol in enumerate(q) if symbol in argument.free_symbols]
            if len(joints) != 1 or not robot.links[joints[0]].is_revolute:
                if not argument.free_symbols & set(q):
                    raise NotExact(f"the constant {atom}")
                raise NotExact(f"{atom}")
            k = joints[0]
            offset = sympy.expand(argument - q[k])
            if offset.has(q[k]):
                raise NotExact(f"{atom}")
            reference = offsets.setdefault(k, offset)
            delta = offset - reference
            cosine, sine = sympy.cos(delta), sympy.sin(delta)
            if not (cosine.is_Rational and sine.is_Rational):
                raise NotExact(f"{atom} next to another offset of joint {k + 1}")
            self.trig[atom] = (k, atom.func, cosine, sine)
        prismatic = [q[k] for k, link in enumerate(robot.links) if not link.is_revolute]
        self.geometry = list(robot.parameters)
        self.inputs = [*self.trig, *self.signs, *prismatic, *dq, *ddq, *self.geometry]
        self.prismatic = [k for k, link in enumerate(robot.links) if not link.is_revolute]
        self.generators = ([domain.from_sympy(s) for s in self.geometry]
                           if self.geometry else [])

    def values(self, generator, n) -> list:
        point = [_rational_point(generator) for _ in range(n)]
        dq = [_rational(generator) for _ in range(n)]
        ddq = [_rational(generator) for _ in range(n)]
        q = {k: _rational(generator, -1, 1) for k in self.prismatic}
        convert = self._convert
        values = []
        for atom, (k, function, cosine, sine) in self.trig.items():
            c, s = point[k]
            cd, sd = Fraction(int(cosine.p), int(cosine.q)), Fraction(int(sine.p), int(sine.q))
            if function is sympy.cos:
                values.append(convert(c * cd - s * sd))
            else:
                values.append(convert(s * cd + c * sd))
        values += [convert(Fraction(1 if dq[k] > 0 else -1)) for k in self.signs.values()]
        values += [convert(q[k]) for k in self.prismatic]
        values += [convert(x) for x in dq] + [convert(x) for x in ddq]
        values += self.generators
        return values

    def _convert(self, fraction):
        return self.domain.convert(sympy.Rational(fraction.numerator, fraction.denominator))


def _exact_combination(standard, rank, order, seed):
    """(independent, combination) from an exact reduced row echelon form, or None where
    the robot's numbers are not exact."""
    robot = standard.robot           # its numbers exact already (Link, Robot: model.exact)
    geometry = list(robot.parameters)
    domain = sympy.QQ.frac_field(*geometry) if geometry else sympy.QQ
    try:
        assignments, matrix = standard_regressor(standard, robot)
        q, dq, ddq = joint_symbols(standard.dof)
        inputs = _ExactInputs(robot, assignments, matrix, q, dq, ddq, domain)
        evaluator = ProgramEvaluator(assignments, list(matrix), inputs.inputs)
    except (NotExact, KeyError) as error:
        log.info("base parameters of %s from floats: not exact (%s)", standard.robot.name,
                 error)
        return None
    generator = random.Random(seed)
    n, columns = standard.dof, standard.count
    number = exact_number(domain)
    rows = []
    states = max(2, -(-rank // n) + 2)
    for _ in range(8):
        while len(rows) < states * n:
            try:
                values = evaluator(inputs.values(generator, n), number=number, functions={})
            except NotExact as error:
                log.info("base parameters of %s from floats: %s", standard.robot.name, error)
                return None
            for i in range(n):
                rows.append([values[i * columns + order[j]] for j in range(columns)])
        echelon, pivots = DomainMatrix(rows, (len(rows), columns), domain).rref()
        if len(pivots) >= rank:
            break
        states += 2
    if len(pivots) != rank:
        raise SymdynError(f"{standard.robot.name}: the exact rank ({len(pivots)}) differs from "
                          f"the numeric rank ({rank}); please report this robot")
    dense = echelon.to_Matrix()
    independent = tuple(order[j] for j in pivots)
    combination = sympy.zeros(rank, columns)
    for i in range(rank):
        for j in range(columns):
            value = dense[i, j]
            if value != 0:
                combination[i, order[j]] = sympy.factor(value) if geometry else value
    return independent, sympy.ImmutableMatrix(combination)


def _float_combination(matrix, norms, order, rank, standard):
    independent = _greedy_independent(matrix, order, norms)
    if len(independent) != rank:
        raise SymdynError(f"{standard.robot.name}: {len(independent)} columns chosen for a "
                          f"numeric rank of {rank}; the rank decision is not clear-cut")
    dependent = [j for j in range(standard.count) if j not in independent]
    combination = np.zeros((rank, standard.count))
    combination[np.arange(rank), independent] = 1.0
    if dependent:
        solution = np.linalg.lstsq(matrix[:, independent], matrix[:, dependent], rcond=None)[0]
        scale = norms[dependent][None, :] / np.maximum(norms[independent][:, None], 1e-300)
        solution[np.abs(solution) < 1e-10 * scale] = 0.0
        combination[:, dependent] = solution
    return tuple(independent), sympy.ImmutableMatrix(combination)


def _names(standard, independent, combination) -> tuple:
    names = []
    for i, index in enumerate(independent):
        name = standard.names[index]
        others = [j for j in range(standard.count) if j != index and combination[i, j] != 0]
        names.append(f"{parameter_kind(name)}R{parameter_link(name)}" if others else name)
    return tuple(names)


def base_parameters(robot, rotor: bool = True, friction: bool = True, offset: bool = False,
                    seed: int = 0) -> BaseParameters:
    """The base parameters of ``robot`` (cached).

    Parameters
    ----------
    robot : symdyn.model.Robot
        Its geometry may have free parameters (they stay symbolic in the result).
    rotor, friction, offset : bool
        Which columns besides the ten inertial parameters of each link (rotor inertia,
        viscous and Coulomb friction, torque offset).
    seed : int
        Seed of the random states.

    Returns
    -------
    BaseParameters
    """
    return _base_parameters(StandardParameters(robot, rotor, friction, offset), seed)


@lru_cache(maxsize=16)
def _base_parameters(standard: StandardParameters, seed: int) -> BaseParameters:
    assignments, matrix = standard_regressor(standard)
    q, dq, ddq = joint_symbols(standard.dof)
    geometry = list(standard.robot.parameters)
    evaluator = ProgramEvaluator(assignments, list(matrix), [*q, *dq, *ddq, *geometry])
    n, columns = standard.dof, standard.count
    count = max(30, -(-4 * columns // n))
    states = random_states(standard.robot, count, seed)
    generator = np.random.default_rng(seed + 1)
    extra = [generator.uniform(0.5, 1.5) for _ in geometry]
    values = evaluator([*states[0].T, *states[1].T, *states[2].T, *extra])
    stacked = np.empty((count, n * columns))
    for index, value in enumerate(values):
        stacked[:, index] = value
    stacked = stacked.reshape(count * n, columns)
    rank, spectrum, norms = numeric_rank(stacked)
    largest = norms.max() if norms.size else 0.0
    zero = tuple(standard.names[j] for j in range(columns) if norms[j] <= 1e-13 * largest)
    order = priority_order(standard)
    exact = _exact_combination(standard, rank, order, seed)
    if exact is None:
        independent, combination = _float_combination(stacked, norms, order, rank, standard)
    else:
        independent, combination = exact
    log.info("%s: %d standard parameters, rank %d (%s)", standard.robot.name, columns, rank,
             "exact combinations" if exact else "float combinations")
    return BaseParameters(standard, q, dq, ddq, assignments, matrix, rank, independent,
                          combination, _names(standard, independent, combination),
                          exact is not None, spectrum, zero)
