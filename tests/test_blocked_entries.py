"""The entry points of compact functions (trees): the blocked ones write each state's row
from the runs of constants and one scatter of the stored values over a whole block, the
single-state M clears a mostly-zero output by one memset (issue 22's speed of M, fk and
the Jacobians).  Checked: the runs and the choice themselves, and on the shared Solo12
module that a batch of one full block and a partial one gives, function by function,
what single states give, its exact zeros exactly."""
from __future__ import annotations

import numpy as np
import pytest

from helpers import loaded
from symdyn.codegen.blocked import compact_outputs, constant_runs
from symdyn.codegen.emission import ZERO_FILL_LEAST, zero_filled
from tree_helpers import assert_close, floating_states, solo12_contact_module

#: One full block of 8 states and a partial one of 3.
STATES = 11


def test_constant_runs_are_the_complement_of_the_computed_entries():
    assert constant_runs(10, [0, 3, 4, 9]) == [(1, 3), (5, 9)]
    assert constant_runs(4, [0, 1, 2, 3]) == []
    assert constant_runs(3, []) == [(0, 3)]
    pieces = compact_outputs(["w1", "0", "1.0", "w1", "w2"])
    assert pieces["scatter"] == [(0, 0), (3, 0), (4, 1)]
    assert pieces["constant_runs"] == [(1, 3)]


def test_zero_fill_only_where_marked_and_mostly_zero():
    zeros = ["0"] * ZERO_FILL_LEAST
    assert zero_filled(True, zeros + ["w1"] * ZERO_FILL_LEAST)
    assert not zero_filled(False, zeros)                 # unmarked: the code stays as it is
    assert not zero_filled(True, zeros[1:])              # too few zeros
    assert not zero_filled(True, zeros + ["w1"] * (ZERO_FILL_LEAST + 1))   # under half


@pytest.fixture(scope="module")
def solo12():
    return solo12_contact_module()


def _as_arrays(value):
    return value if isinstance(value, dict) else {"": value}


def test_blocked_batches_give_the_single_states_and_their_zeros(solo12):
    robot, _, folder = solo12
    dynamics = loaded(folder, "c")
    states = list(floating_states(robot, STATES, seed=81))
    q = np.array([state[0] for state in states])
    v = np.array([state[1] for state in states])
    for name, arguments in (("M", (q,)), ("fk", (q,)), ("jacobian_local", (q,)),
                            ("jacobian_world", (q,)), ("com_jacobian", (q,)),
                            ("centroidal_map", (q,)), ("centroidal_inertia", (q,)),
                            ("drift_local", (q, v)), ("h", (q, v))):
        function = getattr(dynamics, name)
        batch = _as_arrays(function(*arguments))
        singles = [_as_arrays(function(*(x[index] for x in arguments)))
                   for index in range(STATES)]
        for part in singles[0]:
            single = np.array([np.asarray(values[part]) for values in singles])
            assert_close(batch[part], single, f"{name} {part}", tolerance=1e-14)
            # the entries zero at every state (the code's constants) are exact zeros
            # in the batch too: the entry points' runs of constants and the memset
            structural = np.all(single == 0.0, axis=0)
            assert np.all(batch[part][:, structural] == 0.0), (name, part)
