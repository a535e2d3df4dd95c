"""coriolis_code's choice of route: the composite program's operations read before it is
optimised (symdyn.programs.christoffel._LazyBlock, optimisation.distinct_operations)."""
from __future__ import annotations

import pytest
import sympy

from helpers import derived, derived_random
from symdyn.programs.christoffel import _LazyBlock
from symdyn.programs.composite import coriolis_program
from symdyn.programs.optimisation import distinct_operations, optimise
from symdyn.programs.program import Program, live_assignments


@pytest.mark.parametrize("model", ["scara", "planar2r", (14, 4, "modified"), (12, 3, "modified")])
def test_distinct_operations_is_the_composite_blocks_count(model):
    """What the repeated-subexpression search leaves of the composite C program, counted
    on the unoptimised program, equals the optimised block's count (the route choice
    relies on it)."""
    eom = derived(model) if isinstance(model, str) else derived_random(*model)
    program, matrix = coriolis_program(eom.robot, eom.q, eom.dq,
                                       Program("wc", [*eom.q, *eom.dq]))
    outputs = list(matrix)
    block = optimise(outputs, assignments=program.assignments, subset_search=False)
    live = live_assignments(list(program.assignments), outputs)
    estimate = distinct_operations([*(value for _, value in live), *outputs])
    assert estimate == block.operation_counts()["total"] > 0


def test_a_close_comparison_is_made_on_the_optimised_count():
    """sqrt(2) x y: 3 operations as written (the square root a call), 2 once sqrt(2) is a
    double; a comparison with 3 is too close to call on the estimate."""
    x, y = sympy.symbols("x y", real=True)
    lazy = _LazyBlock([sympy.sqrt(2) * x * y], ())
    assert lazy.estimate == 3
    assert lazy.exceeds(3) and not lazy.below(3)      # against the optimised count, 2
    assert lazy.block().operation_counts()["total"] == 2
    far = _LazyBlock([sympy.sqrt(2) * x * y], ())
    assert far.exceeds(4) and far._block is None        # decided on the estimate
