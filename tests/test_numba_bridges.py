"""The C entry points of a numba module (symdyn.runtime.numba_bridge): a function's batch
cfunc, a second compile of the whole function, is compiled only when a batch first needs
it, then bound, and the batch agrees with single calls bit for bit."""
import numpy as np
import pytest

import symdyn
from helpers import GENERATED
from symdyn.runtime.numba_bridge import NumbaBridges


def test_a_batch_bridge_is_compiled_when_a_batch_first_needs_it():
    pytest.importorskip("numba")
    dynamics = symdyn.runtime.load(GENERATED / "planar2r", backend="numba")
    bridges = getattr(dynamics._caller, "entry_points", None)
    if not isinstance(bridges, NumbaBridges):
        pytest.skip("the native extension is not used here")
    params = np.arange(1.0, 10.0) / 7
    q = np.random.default_rng(3).uniform(-3, 3, (4, 2))
    singles = [dynamics.g(row, params=params) for row in q]
    assert "g" in bridges._compiled and "g" not in bridges._batches
    batch = dynamics.g(q, params=params)
    assert "g" in bridges._batches
    np.testing.assert_array_equal(batch, singles)
    np.testing.assert_array_equal(dynamics.g(q, params=params), singles)
