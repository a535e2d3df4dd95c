"""Forward dynamics of a tree through the sparse L^T D L factorisation of M, as a
straight-line program (Featherstone, *Rigid Body Dynamics Algorithms*, section 6.5).

The velocity coordinates are numbered so that each one's parent in the tree, lambda(i)
(the previous base coordinate for a floating base's six, the joint of the parent link
or the base's last coordinate for a link), comes before it.  Then M = L^T D L with L unit
lower triangular and non-zero only at (i, j), j an ancestor of i: factoring touches only
the entries on the paths to the root, so there is no fill-in, and

    for k = n-1 .. 0:  for each ancestor i of k:  a = M_ki / M_kk,
                       M_ij -= a M_kj for each j on i's path to the root,  M_ki = a,

then L^T z = b (leaves to root), D w = z, L x = w (root to leaves).  Every value is named
in the program; entries that are exact zeros (the base block's, or two branches') fold
away.  Operations grow with the sum of the squared depths instead of nv^3 / 6.  There is
no positive-definiteness check (a valid tree's M is positive definite; a zero pivot gives
inf or NaN, as Pinocchio's ``aba`` would).
"""
from __future__ import annotations

import sympy

from .program import Program


def velocity_parents(robot) -> list:
    """lambda(i) for each of the nv velocity coordinates (-1 at the root)."""
    base = 6 if robot.floating else 0
    parents = list(range(-1, base - 1))
    for parent in robot.parents:
        parents.append(base + parent if parent >= 0 else base - 1)
    return parents


def ltdl_solve_program(robot, matrix, rhs, program: Program):
    """x = M^-1 rhs by the tree's sparse L^T D L factorisation.

    Parameters
    ----------
    robot : symdyn.model.tree.TreeRobot
    matrix : sympy.Matrix
        M (nv, nv), symmetric, zero off the paths to the root; its lower triangle is read.
    rhs : sequence of nv sympy.Expr
    program : Program
        Extended in place.

    Returns
    -------
    list of nv sympy.Expr
    """
    return ltdl_solve_factored(ltdl_factor_program(robot, matrix, program), rhs, program)


class LtdlFactor:
    """The factor M = L^T D L of :func:`ltdl_factor_program`: ``parents`` (lambda(i)),
    ``entries`` {(i, j): L_ij} (named, j an ancestor of i) and ``inverses`` (1 / D_ii)."""

    def __init__(self, parents, entries, inverses):
        self.parents, self.entries, self.inverses = parents, entries, inverses

    def get(self, i, j):
        return self.entries.get((i, j), sympy.Integer(0))


def ltdl_factor_program(robot, matrix, program: Program) -> LtdlFactor:
    """The tree-sparse factor of M (module docstring), named in ``program``, to solve
    with several right-hand sides (:func:`ltdl_solve_factored`)."""
    return ltdl_factor_over(velocity_parents(robot), matrix, program)


def ltdl_factor_over(parents, matrix, program: Program) -> LtdlFactor:
    """The factor M = L^T D L of a matrix whose entries are zero off the paths to the root
    of ``parents`` (lambda(i) < i, -1 at the root; a chain for a dense matrix), named in
    ``program``."""
    parents = list(parents)
    n = len(parents)
    entries = {(i, j): matrix[i, j] for i in range(n) for j in range(i + 1)
               if matrix[i, j] != 0}

    def get(i, j):
        return entries.get((i, j), sympy.Integer(0))

    inverses = [None] * n
    for k in reversed(range(n)):
        inverse = program.name(1 / get(k, k))
        inverses[k] = inverse
        i = parents[k]
        while i >= 0:
            factor = program.name(get(k, i) * inverse)
            j = i
            while j >= 0:
                value = get(k, j)
                if value != 0:
                    entries[(i, j)] = program.name(get(i, j) - factor * value)
                j = parents[j]
            entries[(k, i)] = factor
            i = parents[i]
    return LtdlFactor(parents, entries, inverses)


def ltdl_solve_factored(factor: LtdlFactor, rhs, program: Program, rows=None) -> list:
    """x = M^-1 rhs with the factor of M: L^T z = rhs, D w = z, L x = w, named in
    ``program`` (exact zeros of ``rhs`` fold away).

    With ``rows``, the rows of X = L^-1 (:func:`inverse_factor_rows`), each x_i of the last
    step is the cheaper of L's recurrence x_i = w_i - sum_j L_ij x_j over i's ancestors and
    x_i = w_i + sum_j X_ij w_j over the ancestors where w is not zero: where the right-hand
    side lives on one branch and the root's path, w is zero on the other branches, whose
    rows then take the root's path only (Solo12: 6 terms instead of 6 to 8).
    """
    parents, get, inverses = factor.parents, factor.get, factor.inverses
    n = len(parents)
    values = [program.name(x) for x in rhs]
    for i in reversed(range(n)):                     # L^T z = b
        j = parents[i]
        while j >= 0:
            if get(i, j) != 0:
                values[j] = program.name(values[j] - get(i, j) * values[i])
            j = parents[j]
    values = [program.name(value * inverses[i]) for i, value in enumerate(values)]
    scaled = list(values)
    for i in range(n):                               # L x = w
        if rows is not None:
            through_rows = [j for j in rows[i] if j != i and scaled[j] != 0]
            through_factor = [j for j in _ancestors(parents, i)
                              if get(i, j) != 0 and values[j] != 0]
            if len(through_rows) < len(through_factor):
                values[i] = program.name(sympy.Add(scaled[i], *(rows[i][j] * scaled[j]
                                                                 for j in through_rows)))
                continue
        j = parents[i]
        while j >= 0:
            if get(i, j) != 0:
                values[i] = program.name(values[i] - get(i, j) * values[j])
            j = parents[j]
    return values


def _ancestors(parents, i) -> list:
    """The ancestors of ``i`` (its parent first)."""
    found, j = [], parents[i]
    while j >= 0:
        found.append(j)
        j = parents[j]
    return found


def inverse_factor_rows(factor: LtdlFactor, program: Program) -> list:
    """The rows of X = L^-1 as ``{j: X_ij}`` (j = i or an ancestor of i, the non-zeros),
    named in ``program``: X is unit lower triangular with L's tree sparsity, and row i of
    L X = I is X_i = e_i - sum over the ancestors k of i of L_ik X_k."""
    rows = []
    for i in range(len(factor.parents)):
        row = {i: sympy.Integer(1)}
        for k in _ancestors(factor.parents, i):
            entry = factor.get(i, k)
            if entry == 0:
                continue
            for j, value in rows[k].items():
                row[j] = row.get(j, sympy.Integer(0)) - entry * value
        rows.append({j: program.name(value) for j, value in row.items() if value != 0})
    return rows

__all__ = ["LtdlFactor", "inverse_factor_rows", "ltdl_factor_over", "ltdl_factor_program",
           "ltdl_solve_factored",
           "ltdl_solve_program", "velocity_parents"]
