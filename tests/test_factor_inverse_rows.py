"""The rows of X = L^-1 of the tree-sparse L^T D L factor
(``symdyn.programs.tree_factorisation.inverse_factor_rows``) and the solve whose last step
takes them where the right-hand side is zero on other branches (``ltdl_solve_factored(...,
rows)``, what dfd's solves use): against numpy on a random M with a tree's sparsity."""
import sys
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import sympy

sys.path.insert(0, str(Path(__file__).parent))

from symdyn.numeric.evaluation import ProgramEvaluator  # noqa: E402
from symdyn.programs.program import Program, inline  # noqa: E402
from symdyn.programs.tree_factorisation import (inverse_factor_rows,  # noqa: E402
                                                ltdl_factor_program, ltdl_solve_factored,
                                                velocity_parents)
from test_dfd_pieces import tree_mass_matrix  # noqa: E402

#: a floating base with two legs of three joints and one of one: nv = 13
ROBOT = SimpleNamespace(floating=True, parents=[-1, 0, 1, -1, 3, 4, -1])


def test_rows_are_the_inverse_of_the_factor():
    parents = velocity_parents(ROBOT)
    mass = tree_mass_matrix(parents, np.random.default_rng(4))
    program = Program("w")
    factor = ltdl_factor_program(ROBOT, sympy.Matrix(mass), program)
    rows = inverse_factor_rows(factor, program)
    n = len(parents)
    entries = [(i, j) for i in range(n) for j in rows[i]]
    values = np.array(inline(program.assignments, [rows[i][j] for i, j in entries]),
                      dtype=float)
    inverse = np.zeros((n, n))
    for (i, j), value in zip(entries, values):
        inverse[i, j] = value
    lower = np.array([[float(inline(program.assignments, [factor.get(i, j)])[0])
                       if j != i else 1.0 for j in range(n)] for i in range(n)])
    assert np.max(np.abs(inverse @ lower - np.eye(n))) <= 1e-12


def symbolic_mass(parents):
    """M (symmetric) with one symbol per entry on the tree's paths, and its symbols."""
    n = len(parents)
    matrix, symbols = sympy.zeros(n, n), []
    for i in range(n):
        j = i
        while j >= 0:
            matrix[i, j] = matrix[j, i] = sympy.Symbol(f"m{i}_{j}")
            symbols.append((i, j, matrix[i, j]))
            j = parents[j]
    return matrix, symbols


def test_solve_through_the_rows_is_numpys_solve_and_cheaper():
    """A right-hand side on the base and one leg (a leg joint's column of dtau): the same x
    as numpy's solve, with fewer operations than L's recurrence alone; a dense one the same
    operations as without the rows."""
    parents = velocity_parents(ROBOT)
    n = len(parents)
    mass = tree_mass_matrix(parents, np.random.default_rng(6))
    matrix, entries = symbolic_mass(parents)
    b = sympy.symbols(f"b0:{n}", real=True)
    one_leg = [*b[:9], *[sympy.Integer(0)] * 4]          # base (6) and the first leg (3)
    rng = np.random.default_rng(8)
    numbers = {symbol: mass[i, j] for i, j, symbol in entries}
    numbers.update(zip(b, rng.normal(size=n)))
    for rhs in (one_leg, list(b)):
        counts = []
        for with_rows in (True, False):
            program = Program("w")
            factor = ltdl_factor_program(ROBOT, matrix, program)
            rows = inverse_factor_rows(factor, program) if with_rows else None
            before = len(program.assignments)
            solution = ltdl_solve_factored(factor, rhs, program, rows)
            inputs = list(numbers)
            evaluate = ProgramEvaluator(program.assignments, solution, inputs)
            values = np.array(evaluate([numbers[symbol] for symbol in inputs]), dtype=float)
            expected = np.linalg.solve(mass, [float(sympy.sympify(x).subs(numbers))
                                              for x in rhs])
            assert np.max(np.abs(values - expected)) <= 1e-12 * np.max(np.abs(expected))
            counts.append(sum(sympy.count_ops(value) for _, value
                              in program.assignments[before:]))
        if rhs is one_leg:
            assert counts[0] < counts[1]
        else:
            assert counts[0] == counts[1]
