"""Dynamics.output_parts and output_shape: the manifest's parts of a flat output and its
shape, the public reading of them (runtime/frameworks and the benchmarks use it)."""
import pytest

import symdyn
from helpers import over_a_caller_never_called
from symdyn.runtime.dynamics import Dynamics, OutputPart


def scara() -> Dynamics:
    """The bundled scara's manifest over a caller that is never called (no compile)."""
    return over_a_caller_never_called(Dynamics, "scara", 3)


def test_output_parts_follow_the_manifest():
    dynamics = scara()
    assert dynamics.output_parts("dfd") == (
        OutputPart("ddq", 0, 3, (3,)), OutputPart("ddq_dq", 3, 9, (3, 3)),
        OutputPart("ddq_dv", 12, 9, (3, 3)), OutputPart("ddq_dtau", 21, 9, (3, 3)))
    assert [part.name for part in dynamics.output_parts("dtau")] == ["dtau_dq", "dtau_dv"]
    assert dynamics.output_parts("M") == ()
    assert dynamics.output_shape("M") == (3, 3) and dynamics.output_shape("dfd") == (30,)
    with pytest.raises(symdyn.SymdynError, match="no generated function 'nothing'"):
        dynamics.output_parts("nothing")
    with pytest.raises(symdyn.SymdynError, match="no generated function 'nothing'"):
        dynamics.output_shape("nothing")
