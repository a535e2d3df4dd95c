"""C(q, dq) as a straight-line program: the smaller of two routes.

(a) :func:`christoffel_program`: each distinct non-zero Christoffel symbol c_ikm (k <= m)
of the closed-form model, in Pythagorean-reduced form where smaller, named once; then
C_ik = sum_m c_ikm dq_m.  (b) :func:`symdyn.programs.composite.coriolis_program`: the
composite world-frame program.  :func:`coriolis_code` optimises both (the second only when
its expression graph is small enough to pay) and keeps the shorter.
"""
from __future__ import annotations

import sympy

from ..symbolic.trigonometry import compact_forms, dag_size
from .composite import coriolis_program
from .optimisation import distinct_operations, optimise
from .program import Program, live_assignments


def christoffel_program(eom, program):
    """C(q, dq) as a program: each distinct non-zero Christoffel symbol c_ikm (k <= m) in
    its Pythagorean-reduced form is named once, then C_ik = sum_m c_ikm dq_m.

    Returns the program and the (n, n) matrix of expressions in its symbols."""
    n = eom.dof
    symbols = eom.christoffel
    keys = [(i, k, m) for i in range(n) for k in range(n) for m in range(k, n)
            if symbols[i][k][m] != 0]
    values = compact_forms([symbols[i][k][m] for i, k, m in keys])
    named = {}
    for key, value in zip(keys, values):
        sign = _canonical_sign(value)
        named[key] = sign * program.name(sign * value)

    def entry(i, k, m):
        return named.get((i, min(k, m), max(k, m)), 0)

    matrix = sympy.Matrix(n, n, lambda i, k: sympy.Add(
        *(entry(i, k, m) * eom.dq[m] for m in range(n))))
    return program, matrix


#: The reduced Christoffel program is not built when the distinct subexpressions of the
#: unreduced symbols exceed this multiple of the composite program's operations: the
#: Pythagorean reduction would have to shrink them more than that for the program to be
#: the smaller (measured: the bundled robots whose program is kept have 0.9 - 1.6, the Panda
#: 2.4, random 6- and 9-joint chains 2.2 and 4.6, all of which the full comparison rejects).
UNREDUCED_LIMIT = 2


#: Relative distance from the composite program's estimated operation count within which
#: :func:`coriolis_code` optimises that program to compare with its exact count.
ESTIMATE_MARGIN = 0.05


def coriolis_code(eom, reserved):
    """The optimised block of C: the smaller of the composite world-frame program
    (:func:`symdyn.programs.composite.coriolis_program`) and the model's named,
    reduced Christoffel symbols (:func:`christoffel_program`).  The second is not built
    when the unreduced symbols have more than :data:`UNREDUCED_LIMIT` times as many
    distinct subexpressions as the first has operations (one cheap walk; the reduction is
    the slow part of building it), and only optimised when its expression graph is smaller
    than the first one's code (its common-subexpression search is the slow part for large
    arms).  The first one's operations are read from its unoptimised program
    (:func:`~symdyn.programs.optimisation.distinct_operations`, what its
    repeated-subexpression search leaves), and it is optimised only when it is kept or a
    comparison falls within :data:`ESTIMATE_MARGIN` of that count."""
    program, matrix = coriolis_program(eom.robot, eom.q, eom.dq, Program("wc", reserved))
    outputs = list(matrix)
    composite = _LazyBlock(outputs, program.assignments)
    if composite.exceeds(unreduced_size(eom) / UNREDUCED_LIMIT):
        return composite.block()
    program, matrix = christoffel_program(eom, Program("wk", reserved))
    graph = dag_size(sympy.Tuple(*(v for _, v in program.assignments), *matrix))
    if composite.exceeds(graph):
        return composite.block()
    closed = optimise(list(matrix), assignments=program.assignments)
    return closed if composite.below(closed.operation_counts()["total"]) else composite.block()


class _LazyBlock:
    """The composite program of C, optimised (without the subset search) only when asked
    for or when a comparison with its operation count is too close to call on the
    estimate."""

    def __init__(self, outputs, assignments):
        self.outputs, self.assignments = outputs, assignments
        live = live_assignments(list(assignments), outputs)
        self.estimate = distinct_operations([*(value for _, value in live), *outputs])
        self._block = None

    def block(self):
        if self._block is None:
            self._block = optimise(self.outputs, assignments=self.assignments,
                                   subset_search=False)
        return self._block

    def _size_against(self, value) -> int:
        if abs(value - self.estimate) > ESTIMATE_MARGIN * self.estimate:
            return self.estimate
        return self.block().operation_counts()["total"]

    def exceeds(self, value) -> bool:
        """``value`` > the optimised program's operation count."""
        return value > self._size_against(value)

    def below(self, value) -> bool:
        """``value`` < the optimised program's operation count."""
        return value < self._size_against(value)


def unreduced_size(eom) -> int:
    """Distinct subexpressions of the model's Christoffel symbols c_ikm (k <= m), as
    derived."""
    n = eom.dof
    symbols = eom.christoffel
    return dag_size(sympy.Tuple(*(symbols[i][k][m] for i in range(n) for k in range(n)
                                  for m in range(k, n))))


def _canonical_sign(value) -> int:
    """-1 when the first term of the sum ``value`` (in SymPy's canonical order) is negative,
    else 1: symbols that are negatives of each other are then named once, with the same
    signs, which gives the common-subexpression search consistent terms to find (on the
    Puma 560 and UR5, 5 to 20 % fewer operations in C than naming them as they come)."""
    if not value.is_Add:
        return 1
    first = min(value.args, key=sympy.default_sort_key)
    return -1 if first.could_extract_minus_sign() else 1
