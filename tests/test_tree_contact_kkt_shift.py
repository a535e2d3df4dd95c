"""The shifted KKT solve (symdyn.programs.tree_contact_kkt.KktInverse.shifted_solve: a
subtree's rows of the first right-hand side moved into the solution by M_TT^-1 before the
solve) on the small floating tree of tests/test_tree_contact_kkt.py (two one-joint legs, a
point foot on each: nv = 8, m = 6), evaluated numerically against numpy's solve of
[M -J^T; J 0] built from the numeric reference's M and J (symdyn.numeric.tree), where it
shifts and where it falls back to solve().  Cheap: one small program."""
import sys
from functools import lru_cache
from pathlib import Path

import numpy as np
import sympy

sys.path.insert(0, str(Path(__file__).parent))

from symdyn.numeric.evaluation import ProgramEvaluator  # noqa: E402
from symdyn.numeric.tree import tree_model_of  # noqa: E402
from test_tree_contact_derivatives import two_hips  # noqa: E402
from test_tree_contact_kkt import SIZE, _numeric_kkt, small_kkt  # noqa: E402
from tree_helpers import assert_close, floating_states  # noqa: E402

#: (first's non-zero rows, second's): the base and the left hip with the left foot's rows
#: (the hip's block moves: 14 x 9 + 10 multiplications against 14 x 10), and the right
#: hip alone with a row of each foot (it would add the base's rows: solve() as it is).
SHIFTED = (tuple(range(7)), (0, 1, 2))
KEPT = ((7,), (0, 3))


@lru_cache(maxsize=None)
def _shifted():
    """(evaluator, symbols, shifts): each pattern's shifted_solve as one program, and
    whether it took the block solve."""
    q, program, mass_matrix, inverse = small_kkt()
    outputs, symbols, shifts = [], list(q), []
    block_solve = inverse._block_solve
    for index, (nonzero_first, nonzero_second) in enumerate((SHIFTED, KEPT)):
        first = [sympy.Symbol(f"first{index}_{i}") if i in nonzero_first else sympy.Integer(0)
                 for i in range(8)]
        second = [sympy.Symbol(f"second{index}_{r}") if r in nonzero_second
                  else sympy.Integer(0) for r in range(SIZE)]
        symbols += [x for x in (*first, *second) if x != 0]
        calls = []
        inverse._block_solve = lambda *arguments: calls.append(1) or block_solve(*arguments)
        x, y = inverse.shifted_solve(first, second, mass_matrix, 6)
        shifts.append(bool(calls))
        outputs += [*x, *y]
    return ProgramEvaluator(program.assignments, outputs, symbols), shifts


def test_shifted_solve_against_numpy():
    evaluator, shifts = _shifted()
    assert shifts == [True, False]
    robot = two_hips()
    model = tree_model_of(robot)
    rng = np.random.default_rng(73)
    for q, _ in floating_states(robot, 3, 74):
        values = [rng.normal(size=len(first) + len(second)) for first, second in (SHIFTED, KEPT)]
        result = np.asarray(evaluator([*q, *np.concatenate(values)]), dtype=float)
        matrix = _numeric_kkt(model, q)
        for index, ((first, second), entries) in enumerate(zip((SHIFTED, KEPT), values)):
            rhs = np.zeros(8 + SIZE)
            rhs[[*first, *(8 + r for r in second)]] = entries
            assert_close(result[index * 14:(index + 1) * 14], np.linalg.solve(matrix, rhs),
                         f"shifted KKT solve, pattern {index}")
