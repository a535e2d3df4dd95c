"""Every bundled robot and a set of random robots: the three derivations agree with each
other and with the numeric RNEA, and satisfy the identities of rigid-body dynamics."""
import numpy as np
import pytest
import sympy

import symdyn
from helpers import BUNDLED_MANIPULATORS, RANDOM_ROBOTS, derived, derived_random, random, robot
from symdyn.checks import (agreement_checks, property_checks, random_parameter_values,
                                 random_states, rnea_checks)

BUNDLED = BUNDLED_MANIPULATORS
METHODS = ["lagrange", "jacobian", "newton-euler"]
TOLERANCE = 1e-9


def _cases():
    for name in BUNDLED:
        yield pytest.param(("bundled", name), id=name)
    for spec in RANDOM_ROBOTS:
        yield pytest.param(("random", spec), id=f"random-{spec[0]}-{spec[1]}dof-{spec[2]}")


CASES = list(_cases())


def model(case, method):
    kind, spec = case
    if kind == "bundled":
        return robot(spec), derived(spec, method)
    return random(*spec), derived_random(*spec, method)


def assert_passed(checks):
    failed = [c.line() for c in checks if not c.passed]
    assert not failed, "\n".join(failed)
    assert checks


@pytest.mark.parametrize("case", CASES)
@pytest.mark.parametrize("method", METHODS)
def test_against_numeric_rnea(case, method):
    machine, eom = model(case, method)
    parameters = random_parameter_values(machine, seed=1)
    assert_passed(rnea_checks(eom, parameters, random_states(machine.dof, 6, seed=2),
                              TOLERANCE))


@pytest.mark.parametrize("case", CASES)
@pytest.mark.parametrize("method", METHODS)
def test_properties(case, method):
    machine, eom = model(case, method)
    parameters = random_parameter_values(machine, seed=3)
    assert_passed(property_checks(eom, parameters, random_states(machine.dof, 6, seed=4),
                                  TOLERANCE))


@pytest.mark.parametrize("case", CASES)
@pytest.mark.parametrize("method", ["jacobian", "newton-euler"])
def test_methods_agree(case, method):
    machine, reference = model(case, "lagrange")
    _, other = model(case, method)
    parameters = random_parameter_values(machine, seed=5)
    assert_passed(agreement_checks(reference, other, parameters,
                                   random_states(machine.dof, 6, seed=6), TOLERANCE))


def test_random_robots_cover_prismatic_and_both_conventions():
    robots = [random(*spec) for spec in RANDOM_ROBOTS]
    assert {r.convention for r in robots} == {"standard", "modified"}
    assert any(not link.is_revolute for r in robots for link in r.links)
    assert any(link.inertia[3] != 0 for r in robots for link in r.links)


def test_checks_catch_a_wrong_model():
    """A deliberately wrong M (one inertia changed) must fail the RNEA comparison."""
    eom = derived("scara", "lagrange")
    wrong = eom.M + sympy.diag(0, sympy.Float(0.01), 0)
    from dataclasses import replace
    bad = replace(eom, M=sympy.ImmutableMatrix(wrong))
    checks = rnea_checks(bad, {}, random_states(3, 4, seed=0), TOLERANCE)
    assert any(not c.passed for c in checks if "M vs" in c.name)


def test_christoffel_symmetry_and_definition():
    eom = derived("scara", "lagrange")
    n = eom.dof
    from symdyn.numeric.equations import numeric_equations
    numeric = numeric_equations(eom)
    q, dq, _ = random_states(n, 3, seed=9)
    c = numeric.christoffel(q)
    assert np.allclose(c, np.swapaxes(c, -1, -2), rtol=0, atol=1e-14)
    C = np.einsum("kijl,kl->kij", c, dq)
    assert np.allclose(C, numeric.C(q, dq), rtol=0, atol=1e-13)


def test_motor_inertia_adds_to_diagonal():
    machine = robot("scara")
    without = machine.substitute({})  # same robot
    eom = derived("scara", "lagrange")
    from dataclasses import replace
    bare = replace(without, links=tuple(replace(l, motor_inertia=sympy.Integer(0))
                                        for l in without.links))
    bare_eom = symdyn.derive(bare, "lagrange")
    difference = (eom.M - bare_eom.M).applyfunc(sympy.nsimplify)
    expected = [float(l.reflected_motor_inertia) for l in machine.links]
    assert [float(difference[i, i]) for i in range(3)] == pytest.approx(expected, rel=1e-12)
    assert all(difference[i, j] == 0 for i in range(3) for j in range(3) if i != j)


def test_friction_term():
    eom = derived("scara", "lagrange")
    machine = robot("scara")
    for link, value, v in zip(machine.links, eom.friction, eom.dq):
        assert sympy.simplify(value - (link.viscous * v + link.coulomb * sympy.sign(v))) == 0
