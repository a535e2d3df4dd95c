"""Euler–Lagrange equations in the matrix form of Uicker / Kahn (Fu, Gonzalez & Lee, ch. 3).

With the joint frames ^0B_j and generators Q_j of :mod:`symdyn.kinematics`:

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

from ..conventions import coriolis_from_christoffel
from ..inertia import pseudo_inertia
from ..kinematics import chain_kinematics, joint_generator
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
    """M, Christoffel symbols, C and g by the matrix Euler–Lagrange form.

    Returns
    -------
    dict
        ``M`` (n x n), ``christoffel`` (n x n x n lists), ``C`` (n x n), ``g`` (n x 1).
    """
    n = robot.dof
    chain = chain_kinematics(robot, q)
    generators = [joint_generator(link) for link in robot.links]
    frames = chain.joint_frames
    # after[j][i] = (^0B_j)^-1 ^0T_i for joint j <= link i (0-based j, i as link number j+1..)
    after = [[None] * (n + 1) for _ in range(n)]
    for j in range(n):
        product = chain.motion[j] * chain.fixed_after[j]
        after[j][j + 1] = product
        for i in range(j + 2, n + 1):
            product = product * chain.local[i - 1]
            after[j][i] = product
    # lead[j] = ^0B_j Q_j
    lead = [frames[j] * generators[j] for j in range(n)]
    # U[i][j]: link i (1..n), joint j (0-based)
    first = {(i, j): lead[j] * after[j][i] for i in range(1, n + 1) for j in range(i)}
    pseudo = [pseudo_inertia(link) for link in robot.links]
    # Y[i][j] = J_i U_ij^T
    weighted = {(i, j): pseudo[i - 1] * first[i, j].T for (i, j) in first}

    mass_matrix = sympy.zeros(n, n)
    for i in progress(range(n), "M", show_progress):
        for j in range(i, n):
            terms = [trace_of_product(first[k, j], weighted[k, i])
                     for k in range(max(i, j) + 1, n + 1)]
            mass_matrix[i, j] = mass_matrix[j, i] = sympy.Add(*terms)
    for i, link in enumerate(robot.links):
        mass_matrix[i, i] += link.reflected_motor_inertia

    # middle[j][k] = ^0B_j Q_j (^0B_j)^-1 ^0B_k Q_k for j <= k
    middle = {}
    for j in range(n):
        for k in range(j, n):
            if k == j:
                middle[j, k] = lead[j] * generators[k]
            else:
                middle[j, k] = lead[j] * after[j][k] * chain.fixed_before[k] * generators[k]
    christoffel = [[[sympy.Integer(0)] * n for _ in range(n)] for _ in range(n)]
    second_cache = {}
    for i in progress(range(n), "Christoffel", show_progress):
        for k in range(n):
            for m in range(k, n):
                terms = []
                for link_number in range(max(i, k, m) + 1, n + 1):
                    key = (link_number, k, m)
                    if key not in second_cache:
                        second_cache[key] = middle[k, m] * after[m][link_number]
                    terms.append(trace_of_product(second_cache[key], weighted[link_number, i]))
                christoffel[i][k][m] = christoffel[i][m][k] = sympy.Add(*terms)
    coriolis = coriolis_from_christoffel(christoffel, dq)

    gravity_vector = sympy.Matrix([*robot.gravity, 0])
    gravity = sympy.zeros(n, 1)
    for i in range(n):
        terms = []
        for link_number in range(i + 1, n + 1):
            moment = pseudo[link_number - 1][:, 3]          # m_j rbar_j
            terms.append(-(gravity_vector.T * first[link_number, i] * moment)[0, 0])
        gravity[i, 0] = sympy.Add(*terms)
    return {"M": mass_matrix, "christoffel": christoffel, "C": coriolis, "g": gravity}
