"""Dynamics.output_parts and output_shape: the manifest's parts of a flat output and its
shape, the public reading of them (runtime/frameworks and the benchmarks use it)."""
import json
from pathlib import Path

import pytest

import symdyn
from symdyn.runtime.caller import Caller
from symdyn.runtime.dynamics import Dynamics, OutputPart

SCARA = Path(__file__).resolve().parents[1] / "generated" / "scara"


def scara() -> Dynamics:
    """The bundled scara's manifest over a caller that is never called (no compile)."""
    manifest = json.loads((SCARA / "manifest.json").read_text())
    return Dynamics("scara", 3, manifest["parameters"], manifest["functions"], "c", Caller())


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
