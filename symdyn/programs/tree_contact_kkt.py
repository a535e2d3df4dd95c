"""The inverse of a contact set's KKT matrix from the pieces of its Schur-complement solve
(:mod:`symdyn.programs.tree_contacts`), as a straight-line program, and its products with
the right-hand sides of the contact dynamics' derivatives
(:mod:`symdyn.programs.tree_contact_derivatives`).

The system [M -J^T; J 0] [x; y] = [r1; r2] (M = L^T D L tree-sparse, Y = M^-1 J^T,
G = J Y = C C^T Cholesky, m contact rows) has the solution

    y = G^-1 (r2 - Y^T r1),   x = M^-1 (r1 + J^T y)                     (factored)

or, with the inverse's blocks,

    x = K r1 + Z^T r2,        y = -Z r1 + G^-1 r2                       (explicit)
    W = C^-1 Y^T (m x nv),  Z = G^-1 Y^T = C^-T W,  K = M^-1 - Y G^-1 Y^T = M^-1 - W^T W,

K symmetric (its lower triangle formed, mirrored), G^-1 = C^-T C^-1 likewise, M^-1 from
the factor's sparse inverse (:func:`symdyn.programs.tree_derivatives.ltdl_inverse`).  K and
-Z are the derivatives with respect to tau (r1 = e_j, r2 = 0): x = ddq_dtau e_j,
y = dlambda_dtau e_j.  The explicit product costs (nv + m) multiplications per non-zero of
(r1, r2); the factored solve m per non-zero of r1 plus a fixed cost (the m x m
substitutions, J^T y, the L^T D L solve of a dense vector); :meth:`KktInverse.solve`
takes the cheaper for each right-hand side (on Solo12 with four feet, nv = 18, m = 12: the
explicit product for a leg joint's columns, 12 non-zeros, the factored solve for the
dense base-velocity columns).  :meth:`KktInverse.shifted_solve` first moves the rows of
a subtree T (a leg) out of r1 into the solution, u = M_TT^-1 r1_T by T's block of the
factor, leaving r1 - M u (zero on T) and r2 - J u to solve (on Solo12 a leg joint's column
keeps 6 + 3 non-zeros instead of 9 + 3; 57 167 -> 54 967 operations of the program).
"""
from __future__ import annotations

import sympy

from .program import Program
from .tree_factorisation import LtdlFactor, _ancestors, ltdl_solve_factored

ZERO = sympy.Integer(0)


def _dot(left, right):
    return sum((x * y for x, y in zip(left, right) if x != 0 and y != 0), ZERO)


def forward_substitute(program: Program, lower, inverses, rhs) -> list:
    """C^-1 rhs, C lower triangular (``lower`` its rows, ``inverses`` 1 / diag C)."""
    result = []
    for i in range(len(rhs)):
        value = rhs[i] - sum((lower[i][k] * result[k] for k in range(i)), ZERO)
        result.append(program.name(value * inverses[i]))
    return result


def back_substitute(program: Program, lower, inverses, rhs) -> list:
    """C^-T rhs, C lower triangular (``lower`` its rows, ``inverses`` 1 / diag C)."""
    size = len(rhs)
    result = [ZERO] * size
    for i in reversed(range(size)):
        value = rhs[i] - sum((lower[k][i] * result[k] for k in range(i + 1, size)), ZERO)
        result[i] = program.name(value * inverses[i])
    return result


class KktInverse:
    """The blocks of the inverse of [M -J^T; J 0] (module docstring), named in one program.

    Parameters
    ----------
    factor : LtdlFactor
        M = L^T D L.
    inverse_mass : sympy.Matrix
        M^-1 (nv, nv) from the factor.
    rows : list of m rows of nv entries
        J.
    columns : list of m columns of nv entries
        Y = M^-1 J^T.
    cholesky : (lower, inverses)
        G = C C^T: C's rows and 1 / diag C.
    program : Program
        Receives every value.

    Attributes
    ----------
    projected : sympy.Matrix
        K = M^-1 - Y G^-1 Y^T (nv, nv), symmetric.
    coupling : list of m rows of nv entries
        Z = G^-1 Y^T.
    delassus_inverse : list of m rows of m entries
        G^-1, symmetric.
    """

    def __init__(self, factor: LtdlFactor, inverse_mass, rows, columns, cholesky,
                 program: Program):
        self.factor, self.rows, self.columns, self.program = factor, rows, columns, program
        self.lower, self.inverses = cholesky
        nv, size = len(factor.parents), len(rows)
        whitened = [forward_substitute(program, self.lower, self.inverses,
                                       [column[i] for column in columns]) for i in range(nv)]
        coupled = [back_substitute(program, self.lower, self.inverses, w) for w in whitened]
        self.coupling = [[coupled[i][r] for i in range(nv)] for r in range(size)]
        self.projected = sympy.zeros(nv, nv)
        for i in range(nv):
            for k in range(i + 1):
                value = program.name(inverse_mass[i, k] - _dot(whitened[i], whitened[k]))
                self.projected[i, k] = self.projected[k, i] = value
        unit = [forward_substitute(program, self.lower, self.inverses,
                                   [sympy.Integer(int(r == s)) for r in range(size)])
                for s in range(size)]                   # unit[s] = column s of C^-1
        self.delassus_inverse = [[None] * size for _ in range(size)]
        for r in range(size):
            for s in range(r + 1):
                value = program.name(_dot(unit[r], unit[s]))
                self.delassus_inverse[r][s] = self.delassus_inverse[s][r] = value
        self._costs = self._fixed_costs()

    def _fixed_costs(self) -> tuple:
        """Multiplications of the factored solve that do not depend on the right-hand side:
        the two m x m substitutions, J^T y and the L^T D L solve of a dense vector."""
        size = len(self.rows)
        rows = sum(1 for row in self.rows for entry in row if entry != 0)
        factor = sum(1 for entry in self.factor.entries.values() if entry != 0)
        nv = len(self.factor.parents)
        return size * (size + 1) + rows + 2 * (factor - nv) + nv, nv + size

    def solve(self, first, second) -> tuple:
        """(x, y) of [M -J^T; J 0] [x; y] = [first; second] (nv and m entries), by the
        explicit blocks or the factored solve, whichever multiplies less."""
        explicit, factored = self._multiplications(sum(1 for entry in first if entry != 0),
                                                   sum(1 for entry in second if entry != 0))
        if explicit <= factored:
            return self._explicit(first, second)
        return self._factored(first, second)

    def _multiplications(self, nonzero_first: int, nonzero_second: int) -> tuple:
        """(explicit, factored): what the two ways of :meth:`solve` multiply for right-hand
        sides with these numbers of non-zeros."""
        fixed, outputs = self._costs
        return (outputs * (nonzero_first + nonzero_second),
                fixed + len(self.rows) * nonzero_first)

    def shifted_solve(self, first, second, mass_matrix, root: int) -> tuple:
        """:meth:`solve` after moving a subtree's part of ``first`` into the solution.

        With T the rows of ``first`` past the ``root`` rows of the root's body (a floating
        base's six) where it is not zero, if T is closed under descendants (a leg joint's
        column: its leg's rows), u = M_TT^-1 first_T (:meth:`_block_solve`) gives

            x = u + x',   y = y',   [M -J^T; J 0] [x'; y'] = [first - M u; second - J u],

        whose first part is zero on T (M u lives on T and its ancestors, J u on the contact
        rows that reach T), so the solve multiplies |T| (nv + m) fewer times; taken where
        that saves more than u, M u and J u cost (Solo12: a leg joint's column, 9 + 3
        non-zeros -> 6 + 3).  ``mass_matrix`` is M (the factor's entries are L's)."""
        nv, parents = len(first), self.factor.parents
        subtree = [i for i in range(root, nv) if first[i] != 0]
        chosen = set(subtree)
        closed = all(i in chosen for i in range(nv) for j in _ancestors(parents, i)
                     if j in chosen)
        if not subtree or not closed:
            return self.solve(first, second)
        coupled = [i for i in range(nv) if i not in chosen
                   and any(mass_matrix[i, k] != 0 for k in subtree)]
        touched = [r for r, row in enumerate(self.rows) if any(row[k] != 0 for k in subtree)]
        inner = sum(1 for i in subtree for j in _ancestors(parents, i) if j in chosen
                    and self.factor.get(i, j) != 0)
        cost = (len(subtree) + 2 * inner + len(coupled) * len(subtree)
                + len(touched) * len(subtree))
        after = self._multiplications(
            sum(1 for i, entry in enumerate(first)
                if i not in chosen and (entry != 0 or i in coupled)),
            sum(1 for r, entry in enumerate(second) if entry != 0 or r in touched))
        before = self._multiplications(sum(1 for entry in first if entry != 0),
                                       sum(1 for entry in second if entry != 0))
        if min(after) + cost >= min(before):
            return self.solve(first, second)
        program = self.program
        first, second = program.vector(first), program.vector(second)
        shift = dict(zip(subtree, self._block_solve(subtree, [first[i] for i in subtree])))
        values = [shift[k] for k in subtree]
        reduced = [ZERO if i in chosen else
                   program.name(first[i] - _dot([mass_matrix[i, k] for k in subtree], values))
                   for i in range(nv)]
        remaining = [program.name(s - _dot([row[k] for k in subtree], values))
                     for s, row in zip(second, self.rows)]
        x, y = self.solve(reduced, remaining)
        return [program.name(x[i] + shift[i]) if i in chosen else x[i] for i in range(nv)], y

    def _block_solve(self, subtree, rhs) -> list:
        """M_TT^-1 rhs for T = ``subtree`` (ascending, closed under descendants): the rows
        of M = L^T D L in T take L's rows of T and their descendants only, all in T, so
        M_TT = L_TT^T D_TT L_TT and the solve is the factor's, restricted to T."""
        parents, get, inverses = self.factor.parents, self.factor.get, self.factor.inverses
        program, chosen = self.program, set(subtree)
        values = dict(zip(subtree, rhs))
        for i in reversed(subtree):                           # L_TT^T z = rhs
            for j in _ancestors(parents, i):
                if j in chosen and get(i, j) != 0:
                    values[j] = program.name(values[j] - get(i, j) * values[i])
        for i in subtree:                                     # D w = z
            values[i] = program.name(values[i] * inverses[i])
        for i in subtree:                                     # L_TT x = w
            for j in _ancestors(parents, i):
                if j in chosen and get(i, j) != 0:
                    values[i] = program.name(values[i] - get(i, j) * values[j])
        return [values[i] for i in subtree]

    def _explicit(self, first, second) -> tuple:
        program, nv = self.program, len(first)
        first, second = program.vector(first), program.vector(second)
        x = [program.name(_dot(self.projected[i, :], first)
                          + _dot([row[i] for row in self.coupling], second))
             for i in range(nv)]
        y = [program.name(_dot(self.delassus_inverse[r], second)
                          - _dot(self.coupling[r], first)) for r in range(len(second))]
        return x, y

    def _factored(self, first, second) -> tuple:
        program, nv = self.program, len(first)
        first = program.vector(first)
        right = program.vector([s - _dot([column[i] for i in range(nv)], first)
                                for s, column in zip(second, self.columns)])
        change = back_substitute(program, self.lower, self.inverses,
                                 forward_substitute(program, self.lower, self.inverses,
                                                    right))
        torque = [first[i] + _dot([row[i] for row in self.rows], change) for i in range(nv)]
        return ltdl_solve_factored(self.factor, torque, program), change


__all__ = ["KktInverse", "back_substitute", "forward_substitute"]
