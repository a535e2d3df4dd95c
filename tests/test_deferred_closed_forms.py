"""EquationsOfMotion's M, C, g and tau formed when first read: an emission forms none of
them, and read afterwards they are the numeric RNEA's (an independent route)."""
import threading
import time

import pytest

import symdyn
from helpers import robot
from symdyn.checks import random_parameter_values, random_states, rnea_checks
from symdyn.codegen.emission import emit
from symdyn.symbolic import conventions, derivation, lagrange
from symdyn.symbolic.equations import Deferred, EquationsOfMotion

TOLERANCE = 1e-12


@pytest.fixture
def formed(monkeypatch):
    """The names of the closed-form builders called, in order."""
    calls = []

    def counted(module, name):
        original = getattr(module, name)

        def wrapper(*arguments, **keywords):
            calls.append(name)
            return original(*arguments, **keywords)
        monkeypatch.setattr(module, name, wrapper)

    counted(lagrange, "_mass_matrix")
    counted(lagrange, "_gravity")
    counted(derivation, "coriolis_from_christoffel")
    counted(derivation, "assemble_torque")
    return calls


def test_an_emission_forms_no_closed_form_and_reading_them_gives_the_rnea(tmp_path, formed):
    machine = robot("planar2r")
    eom = symdyn.derive(machine, "lagrange")
    emit(eom, "all", tmp_path)
    assert (tmp_path / "planar2r" / "manifest.json").is_file()
    assert formed == []
    assert not any(eom.computed(name) for name in EquationsOfMotion.CLOSED_FORMS)
    eager_seconds = eom.timings["derive"]
    parameters = random_parameter_values(machine, seed=7)
    checks = rnea_checks(eom, parameters, random_states(machine.dof, 4, seed=8), TOLERANCE)
    failed = [check.line() for check in checks if not check.passed]
    assert checks and not failed, "\n".join(failed)
    assert all(eom.computed(name) for name in EquationsOfMotion.CLOSED_FORMS)
    # each formed once, although tau reads M, C and g too and the checks read all four
    assert sorted(formed) == sorted(["_mass_matrix", "_gravity", "coriolis_from_christoffel",
                                     "assemble_torque"])
    assert eom.timings["derive"] > eager_seconds     # the closed forms' time is counted


def test_newton_euler_forms_tau_from_its_own_torques_when_read(formed):
    eom = symdyn.derive(robot("planar2r"), "newton-euler")
    assert formed == [] and not eom.computed("tau")
    tau = eom.tau
    assert "assemble_torque" not in formed
    # the RNEA's torque equals M ddq + C dq + g + friction, formed here from the other three
    assembled = conventions.assemble_torque(eom.M, eom.C, eom.g, eom.friction, eom.dq,
                                            eom.ddq)
    assert (tau - assembled).applyfunc(lambda x: x.expand()).is_zero_matrix


def test_a_deferred_value_is_computed_once_by_concurrent_readers():
    calls = []

    def slow():
        calls.append(1)
        time.sleep(0.05)
        return len(calls)

    deferred = Deferred(slow, {})
    values = []
    threads = [threading.Thread(target=lambda: values.append(deferred.value()))
               for _ in range(4)]
    for thread in threads:
        thread.start()
    for thread in threads:
        thread.join()
    assert calls == [1] and values == [1] * 4 and deferred.computed


def test_computed_refuses_a_name_that_is_not_a_closed_form():
    eom = symdyn.derive(robot("planar2r"), "lagrange")
    with pytest.raises(ValueError, match="christoffel"):
        eom.computed("christoffel")
