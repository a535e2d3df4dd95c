"""Euler–Lagrange equations in the matrix form of Uicker / Kahn (Fu, Gonzalez & Lee, ch. 3).

With the joint frames ^0B_j and generators Q_j of :mod:`symdyn.symbolic.kinematics`:

    U_ij  = d(^0T_i)/dq_j          = ^0B_j Q_j (^0B_j)^-1 ^0T_i              (j <= i)
    U_ijk = d^2(^0T_i)/dq_j dq_k   = ^0B_j Q_j (^0B_j)^-1 ^0B_k Q_k (^0B_k)^-1 ^0T_i   (j <= k <= i)

(for the standard convention ^0B_j = ^0T_{j-1}, so U_ij = ^0T_{j-1} Q_j ^{j-1}T_i.)

    M_ij    = sum_{k >= max(i,j)} Tr(U_kj J_k U_ki^T)            (+ motor inertia on the diagonal)
    h_ikm   = sum_{j >= max(i,k,m)} Tr(U_jkm J_j U_ji^T)        (= Christoffel c_ikm)
    g_i     = - sum_{j >= i} m_j g0^T U_ji rbar_j

with J_j the pseudo-inertia, g0 = [g; 0] and rbar_j the homogeneous COM in frame j.
Products are kept unexpanded (shared subtrees), which keeps the derivation fast; common
subexpressions are collected when code is emitted.
"""
from __future__ import annotations

import sympy

from ..model.inertia import pseudo_inertia
from .kinematics import chain_kinematics, joint_generator
from .products import matrix_product
from ..progress import progress


def trace_of_product(left: sympy.Matrix, right: sympy.Matrix):
    """Tr(left @ right) without forming the product; zero entries are skipped."""
    total = []
    rows, inner = left.shape
    for a in range(rows):
        for b in range(inner):
            x = left[a, b]
            if x == 0:
                continue
            y = right[b, a]
            if y == 0:
                continue
            total.append(x * y)
    return sympy.Add(*total)


def derive_lagrange(robot, q, dq, show_progress=False) -> dict:
    """The Christoffel symbols by the matrix Euler–Lagrange form, and how to form M and g
    by it.

    Every U in one trace shares the left factor ^0B_a Z_a(q_a) of the lowest joint a
    involved (Q_a commutes with Z_a), and U = ^0B_a Z_a W with W's last row zero, so
    Tr(^0B_a Z_a W J V^T (^0B_a Z_a)^T) = Tr(W J V^T) (only the orthogonal rotation acts
    on W).  The traces are therefore formed in the frame just after joint a, which removes
    q_1..q_a from M_ij and c_ikm identically, without any trigonometric simplification.

    Returns
    -------
    dict
        ``christoffel`` (n x n x n lists); ``M`` and ``g``: functions of no arguments that
        give M (n x n) and g (n x 1), from the same factors as the Christoffel symbols
        (:func:`~symdyn.symbolic.derivation.derive` forms them when first read: the
        emitted code needs only the Christoffel symbols).
    """
    factors = _Factors(robot, q)
    christoffel = _christoffel(factors, show_progress)
    return {"christoffel": christoffel,
            "M": lambda: _mass_matrix(factors, robot, show_progress),
            "g": lambda: _gravity(factors, robot)}


class _Factors:
    """The factors of the traces, each formed once: for joint j (0-based) and link number
    i > j, ``after[j][i]`` = (^0B_j)^-1 ^0T_i and ``beyond[j][i]`` = (^0B_j Z_j)^-1 ^0T_i;
    the pseudo-inertias J_i; and the first and second derivatives of the link frames in the
    frame just after joint a."""

    def __init__(self, robot, q):
        n = self.n = robot.dof
        self.chain = chain = chain_kinematics(robot, q)
        self.generators = [joint_generator(link) for link in robot.links]
        self.pseudo = [pseudo_inertia(link) for link in robot.links]
        self.after = [[None] * (n + 1) for _ in range(n)]
        self.beyond = [[None] * (n + 1) for _ in range(n)]
        for j in range(n):
            product = chain.fixed_after[j]
            self.beyond[j][j + 1] = product
            for i in range(j + 2, n + 1):
                product = matrix_product(product, chain.local[i - 1])
                self.beyond[j][i] = product
            for i in range(j + 1, n + 1):
                self.after[j][i] = matrix_product(chain.motion[j], self.beyond[j][i])
        self._first, self._weighted, self._second, self._lead = {}, {}, {}, {}

    def lead(self, a, j):
        """(^0B_a Z_a)^-1 ^0B_j Q_j Z_j for joint j >= a (just Q_a when j == a), formed
        once per (a, j)."""
        if a == j:
            return self.generators[a]
        key = (a, j)
        if key not in self._lead:
            chain = self.chain
            self._lead[key] = matrix_product(self.beyond[a][j], chain.fixed_before[j],
                                             self.generators[j], chain.motion[j])
        return self._lead[key]

    def tail(self, j, link):
        """(^0B_j Z_j)^-1 ^0T_link."""
        return self.beyond[j][link]

    def first(self, a, link, j):
        """(^0B_a Z_a)^-1 U_{link, j}, for a <= j < link (Q_j Z_j = Z_j Q_j)."""
        key = (a, link, j)
        if key not in self._first:
            self._first[key] = matrix_product(self.lead(a, j), self.tail(j, link))
        return self._first[key]

    def weighted(self, a, link, i):
        """J_link ((^0B_a)^-1 U_{link, i})^T."""
        key = (a, link, i)
        if key not in self._weighted:
            self._weighted[key] = matrix_product(self.pseudo[link - 1],
                                                 self.first(a, link, i).T)
        return self._weighted[key]

    def second(self, a, k, m, link):
        """(^0B_a Z_a)^-1 U_{link, k, m}, for a <= k <= m < link."""
        key = (a, k, m, link)
        if key not in self._second:
            if k == m:
                value = matrix_product(self.lead(a, k), self.generators[k],
                                       self.tail(k, link))
            else:
                value = matrix_product(self.lead(a, k), self.lead(k, m), self.tail(m, link))
            self._second[key] = value
        return self._second[key]


def _mass_matrix(factors: _Factors, robot, show_progress) -> sympy.Matrix:
    """M_ij = sum_{k > max(i, j)} Tr(U_kj J_k U_ki^T) (+ the motor inertia on the diagonal)."""
    n = factors.n
    mass_matrix = sympy.zeros(n, n)
    for i in progress(range(n), "M", show_progress):
        for j in range(i, n):
            terms = [trace_of_product(factors.first(i, k, j), factors.weighted(i, k, i))
                     for k in range(j + 1, n + 1)]
            mass_matrix[i, j] = mass_matrix[j, i] = sympy.Add(*terms)
    for i, link in enumerate(robot.links):
        mass_matrix[i, i] += link.reflected_motor_inertia
    return mass_matrix


def _christoffel(factors: _Factors, show_progress) -> list:
    """c_ikm = sum_{j > max(i, k, m)} Tr(U_jkm J_j U_ji^T), n x n x n nested lists."""
    n = factors.n
    christoffel = [[[sympy.Integer(0)] * n for _ in range(n)] for _ in range(n)]
    for i in progress(range(n), "Christoffel", show_progress):
        for k in range(n):
            for m in range(k, n):
                a = min(i, k)
                terms = [trace_of_product(factors.second(a, k, m, link_number),
                                          factors.weighted(a, link_number, i))
                         for link_number in range(max(i, m) + 1, n + 1)]
                christoffel[i][k][m] = christoffel[i][m][k] = sympy.Add(*terms)
    return christoffel


def _gravity(factors: _Factors, robot) -> sympy.Matrix:
    """g_i = - sum_{j > i} m_j g0^T U_ji rbar_j, n x 1."""
    n = factors.n
    gravity_vector = sympy.Matrix([[*robot.gravity, 0]])
    gravity = sympy.zeros(n, 1)
    for i in range(n):
        row = matrix_product(gravity_vector, factors.chain.joint_frames[i],
                             factors.generators[i])
        moment = sympy.zeros(4, 1)
        for link_number in range(i + 1, n + 1):
            moment += matrix_product(factors.after[i][link_number],
                                     factors.pseudo[link_number - 1][:, 3])
        gravity[i, 0] = -matrix_product(row, moment)[0, 0]
    return gravity
