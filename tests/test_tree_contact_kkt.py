"""The inverse of the contact KKT matrix (symdyn.programs.tree_contact_kkt) on a small
floating tree (two one-joint legs, a point foot on each: nv = 8, m = 6), evaluated
numerically against numpy's inverse of [M -J^T; J 0] built from the numeric reference's M
and J (symdyn.numeric.tree), and its two routes (explicit blocks, factored solve) against
numpy's solve, each where solve() takes it.  Cheap: the derivatives' blocks are checked
against Pinocchio in tests/test_tree_contact_derivatives.py."""
import sys
from functools import lru_cache
from pathlib import Path

import numpy as np
import sympy

sys.path.insert(0, str(Path(__file__).parent))

from symdyn.numeric.evaluation import ProgramEvaluator  # noqa: E402
from symdyn.numeric.tree import crba, frame_jacobian, tree_model_of  # noqa: E402
from symdyn.programs.program import Program  # noqa: E402
from symdyn.programs.tree_contact_kkt import KktInverse  # noqa: E402
from symdyn.programs.tree_contacts import (_cholesky_factor, _delassus,  # noqa: E402
                                           _jacobian_rows)
from symdyn.programs.tree_derivatives import ltdl_inverse  # noqa: E402
from symdyn.programs.tree_factorisation import ltdl_factor_program  # noqa: E402
from symdyn.symbolic.tree import derive_tree  # noqa: E402
from test_tree_contact_derivatives import two_hips  # noqa: E402
from tree_helpers import assert_close, floating_states  # noqa: E402

CONTACTS = (("left_foot", "3d"), ("right_foot", "3d"))
SIZE = 6
#: Right-hand sides (first, second) by their non-zero entries: a dense one, and a sparse
#: one (a leg joint's column: the base rows, its joint, its foot's rows).
DENSE = (tuple(range(8)), tuple(range(SIZE)))
SPARSE = ((0, 4, 6), (3, 5))


def _right_hand_side(pattern):
    stem = f"r{len(pattern[0])}"
    first = [sympy.Symbol(f"{stem}_first_{i}") if i in pattern[0] else sympy.Integer(0)
             for i in range(8)]
    second = [sympy.Symbol(f"{stem}_second_{r}") if r in pattern[1] else sympy.Integer(0)
              for r in range(SIZE)]
    return first, second


def small_kkt():
    """(q symbols, program, M, KktInverse) of the two-hip tree's feet, named in one
    program."""
    robot = two_hips()
    equations = derive_tree(robot)
    program = Program("wt", [*equations.q])
    mass_matrix, rows = _jacobian_rows(robot, equations.q, CONTACTS, program)
    columns, delassus = _delassus(robot, mass_matrix, rows, program)
    factor = ltdl_factor_program(robot, mass_matrix, program)
    inverse = KktInverse(factor, ltdl_inverse(factor, program), rows, columns,
                         _cholesky_factor(program, delassus), program)
    return equations.q, program, mass_matrix, inverse


@lru_cache(maxsize=None)
def _kkt():
    """(evaluator, routes): the blocks K, Z, G^-1 and, for each pattern, its solve by
    solve(), by the explicit blocks and by the factored route, as one program."""
    q, program, _, inverse = small_kkt()
    chosen = {}
    outputs = [*inverse.projected, *(x for row in inverse.coupling for x in row),
               *(x for row in inverse.delassus_inverse for x in row)]
    symbols = list(q)
    for pattern in (DENSE, SPARSE):
        first, second = _right_hand_side(pattern)
        symbols += [x for x in (*first, *second) if x != 0]
        calls = []
        inverse._explicit, explicit = (lambda *arguments: calls.append("explicit")
                                       or explicit(*arguments)), inverse._explicit
        inverse._factored, factored = (lambda *arguments: calls.append("factored")
                                       or factored(*arguments)), inverse._factored
        solved = inverse.solve(first, second)
        inverse._explicit, inverse._factored = explicit, factored
        chosen[pattern] = calls[0]
        for x, y in (solved, explicit(first, second), factored(first, second)):
            outputs += [*x, *y]
    evaluator = ProgramEvaluator(program.assignments, outputs, symbols)
    return evaluator, chosen


def _numeric_kkt(model, q):
    mass = crba(model, q)
    rows = np.vstack([frame_jacobian(model, q, name)[:3]
                      for name, _ in CONTACTS])
    return np.block([[mass, -rows.T], [rows, np.zeros((SIZE, SIZE))]])


def test_blocks_and_both_routes_against_numpy():
    evaluator, chosen = _kkt()
    assert chosen == {DENSE: "factored", SPARSE: "explicit"}
    robot = two_hips()
    model = tree_model_of(robot)
    rng = np.random.default_rng(71)
    for q, _ in floating_states(robot, 3, 72):
        inverse = np.linalg.inv(_numeric_kkt(model, q))
        values = {pattern: [rng.normal(size=len(pattern[0])), rng.normal(size=len(pattern[1]))]
                  for pattern in (DENSE, SPARSE)}
        result = np.asarray(evaluator([*q, *(x for pattern in (DENSE, SPARSE)
                                             for part in values[pattern] for x in part)]),
                            dtype=float)
        projected, coupling = result[:64].reshape(8, 8), result[64:112].reshape(SIZE, 8)
        delassus_inverse = result[112:148].reshape(SIZE, SIZE)
        assert_close(projected, inverse[:8, :8], "K = M^-1 - Y G^-1 Y^T")
        assert_close(coupling, -inverse[8:, :8], "Z = G^-1 Y^T")
        assert_close(delassus_inverse, inverse[8:, 8:], "G^-1")
        assert_close(inverse[:8, 8:], coupling.T, "Z^T")
        start = 148
        for pattern in (DENSE, SPARSE):
            rhs = np.zeros(8 + SIZE)
            rhs[list(pattern[0])] = values[pattern][0]
            rhs[[8 + r for r in pattern[1]]] = values[pattern][1]
            expected = inverse @ rhs
            for route in ("solve", "explicit", "factored"):
                assert_close(result[start:start + 8 + SIZE], expected,
                             f"KKT solve ({route})")
                start += 8 + SIZE
