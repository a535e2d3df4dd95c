"""Dynamics.inputs: the names and sizes of a generated function's inputs, read from the
manifest (its ``inputs`` and ``sizes``), the public reading of them."""
import pytest

import symdyn
from helpers import over_a_caller_never_called
from symdyn.runtime.dynamics import Dynamics, FunctionInput, QuadrotorDynamics


def test_inputs_follow_the_manifest():
    scara = over_a_caller_never_called(Dynamics, "scara", 3)
    assert scara.inputs("tau") == (FunctionInput("q", 3), FunctionInput("dq", 3),
                                   FunctionInput("ddq", 3))
    assert scara.inputs("friction") == (FunctionInput("dq", 3),)
    quadrotor = over_a_caller_never_called(QuadrotorDynamics, "crazyflie_x", 12)
    assert quadrotor.inputs("f") == (("x", 12), ("u", 4))       # sizes of their own
    assert quadrotor.inputs("rotor_speeds") == (("wrench", 4),)
    assert quadrotor.inputs("hover") == ()
    for dynamics in (scara, quadrotor):
        with pytest.raises(symdyn.SymdynError, match="no generated function 'nothing'"):
            dynamics.inputs("nothing")


def test_calls_take_the_inputs_it_names():
    """What ``inputs`` says is what ``call`` checks: the count and each array's size."""
    quadrotor = over_a_caller_never_called(QuadrotorDynamics, "crazyflie_x", 12)
    with pytest.raises(symdyn.SymdynError, match="f takes x, u; got 1 arrays"):
        quadrotor.call("f", [0.0] * 12)
    with pytest.raises(symdyn.SymdynError, match=r"u: expected shape \(4,\)"):
        quadrotor.call("f", [0.0] * 12, [0.0] * 12)
