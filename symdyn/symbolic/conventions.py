"""The conventions every part of symdyn shares (one module owns them; tests pin them).

- Joint variables are real symbols ``q1..qn``, ``dq1..dqn``, ``ddq1..ddqn``; arrays are
  0-based, so ``q[0]`` is ``q1``.
- tau = M(q) ddq + C(q, dq) dq + g(q) + Fv dq + Fc sign(dq), motor inertia folded into M.
- C is built from the Christoffel symbols of the first kind,
  c_ijk = 1/2 (dM_ij/dq_k + dM_ik/dq_j - dM_jk/dq_i),  C_ij = sum_k c_ijk dq_k,
  so that dM/dt - 2C is skew-symmetric.
- g(q) = dV/dq.
"""
from __future__ import annotations

import sympy

from .differentiation import Differentiator


def joint_symbols(dof: int) -> tuple[tuple, tuple, tuple]:
    """The symbol vectors ``(q, dq, ddq)``, each a tuple of ``dof`` real symbols."""
    q = tuple(sympy.Symbol(f"q{i + 1}", real=True) for i in range(dof))
    dq = tuple(sympy.Symbol(f"dq{i + 1}", real=True) for i in range(dof))
    ddq = tuple(sympy.Symbol(f"ddq{i + 1}", real=True) for i in range(dof))
    return q, dq, ddq


def christoffel_from_mass_matrix(mass_matrix: sympy.Matrix, q) -> list:
    """Christoffel symbols of the first kind of M.

    c[i][j][k] = 1/2 (dM_ij/dq_k + dM_ik/dq_j - dM_jk/dq_i)   (0-based indices)

    Returns
    -------
    list of list of list of sympy.Expr
        Shape (n, n, n), symmetric in the last two indices.
    """
    n = mass_matrix.shape[0]
    derivative = [[[None] * n for _ in range(n)] for _ in range(n)]
    differentiators = [Differentiator(variable) for variable in q]
    for i in range(n):
        for j in range(i, n):
            for k in range(n):
                value = differentiators[k](mass_matrix[i, j])
                derivative[i][j][k] = derivative[j][i][k] = value
    symbols = [[[sympy.Integer(0)] * n for _ in range(n)] for _ in range(n)]
    for i in range(n):
        for j in range(n):
            for k in range(j, n):
                value = (derivative[i][j][k] + derivative[i][k][j] - derivative[j][k][i]) / 2
                symbols[i][j][k] = symbols[i][k][j] = value
    return symbols


def coriolis_from_christoffel(christoffel, dq) -> sympy.Matrix:
    """C_ij = sum_k c_ijk dq_k (each entry one sum of its terms, not added pairwise)."""
    n = len(dq)
    return sympy.Matrix(n, n, lambda i, j: sympy.Add(
        *(christoffel[i][j][k] * dq[k] for k in range(n) if christoffel[i][j][k] != 0)))


def friction_vector(robot, dq) -> sympy.Matrix:
    """Joint friction Fv dq + Fc sign(dq), shape (n, 1)."""
    return sympy.Matrix([link.viscous * v + link.coulomb * sympy.sign(v)
                         for link, v in zip(robot.links, dq)])


def assemble_torque(mass_matrix, coriolis, gravity, friction, dq, ddq) -> sympy.Matrix:
    """tau = M ddq + C dq + g + friction, shape (n, 1).

    Each entry is built as one sum of products (a matrix product would add its large
    entries pairwise, merging like terms at every step)."""
    n = len(dq)
    return sympy.Matrix([
        sympy.Add(*[mass_matrix[i, j] * ddq[j] for j in range(n)],
                  *[coriolis[i, j] * dq[j] for j in range(n)], gravity[i], friction[i])
        for i in range(n)])
