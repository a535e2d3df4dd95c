"""Dynamics.library_path: the file in the compile cache of the library that runs a
function, which exists after a cold build (whose library was mapped from a build folder
removed once it is cached) and after a cached load."""
import ctypes
from pathlib import Path

import numpy as np
import pytest

import symdyn
from helpers import GENERATED, over_a_caller_never_called
from symdyn.runtime.dynamics import QuadrotorDynamics

PLANAR = GENERATED / "planar2r"


def test_the_library_path_is_the_cached_file_after_a_cold_build_and_a_cached_load(tmp_path):
    cold = symdyn.runtime.load(PLANAR, backend="c", cache_dir=tmp_path, extension=False)
    single, batch = cold.library_path("tau"), cold.library_path("tau", batched=True)
    core = cold._caller.units.units[0]
    # the cold core was mapped from its build folder, which is gone; the path is not that
    assert not Path(core.library._name).exists() and core.path == single
    params = np.full(len(cold.param_names), 1.0)
    state = np.linspace(0.1, 0.6, 6).reshape(3, 2)
    expected = cold.tau(*state, params=params)
    warm = symdyn.runtime.load(PLANAR, backend="c", cache_dir=tmp_path, extension=False)
    assert warm.library_path("tau") == single and warm.library_path("tau", batched=True) == batch
    for path, entry in ((single, "planar2r_tau"), (batch, "planar2r_tau_blocked")):
        assert path.is_file() and tmp_path in path.parents
        assert hasattr(ctypes.CDLL(str(path)), entry)
    assert single != batch
    np.testing.assert_array_equal(warm.tau(*state, params=params), expected)


def test_the_library_path_with_the_extension_and_for_other_backends():
    dynamics = symdyn.runtime.load(PLANAR, backend="c")
    assert dynamics.library_path("M").is_file()
    with pytest.raises(symdyn.SymdynError, match="no generated function 'nothing'"):
        dynamics.library_path("nothing")
    assert symdyn.runtime.load(PLANAR, backend="numba").library_path("M") is None


def test_a_function_without_inputs_has_no_batch_library():
    dynamics = over_a_caller_never_called(QuadrotorDynamics, "crazyflie_x", 12)
    with pytest.raises(symdyn.SymdynError, match="hover of crazyflie_x takes no inputs"):
        dynamics.library_path("hover", batched=True)
    assert dynamics.library_path("hover") is None          # a caller without a library
