"""Generated C and numba modules agree with the symbolic model and the numeric RNEA
(1e-12 relative, 1e-10 for fd), batched equals single, for bundled and random robots.

The C module of every bundled arm is checked; the numba modules (one template, printed
from the same blocks) on the arms that cover what varies between them: planar2r (free
parameters), scara (a prismatic joint, Coulomb friction's sign) and puma560 (six joints),
and on the random robots (both conventions, prismatic joints). The Panda's, the UR5's and
ur5_urdf's numba modules (each a numba compile of a large module) add no case the others
lack: their expressions are checked through their C modules, the numba printer on the
others, and test_generated checks that each committed module is what emit writes."""
from pathlib import Path

import numpy as np
import pytest

import symdyn
from helpers import (BUNDLED_MANIPULATORS, EMITTED_RANDOM_ROBOTS, derived, derived_random,
                     generated, loaded, random)
from symdyn.checks import backend_checks

ROOT = Path(__file__).resolve().parent.parent
RANDOM = EMITTED_RANDOM_ROBOTS
NUMBA_ARMS = ["planar2r", "puma560", "scara"]
CASES = ([(name, "c") for name in BUNDLED_MANIPULATORS]
         + [(name, "numba") for name in NUMBA_ARMS])


def assert_passed(checks):
    failed = [c.line() for c in checks if not c.passed]
    assert not failed, "\n".join(failed)


@pytest.mark.parametrize("name, backend", CASES)
def test_bundled(name, backend):
    dynamics = generated(name, backend)
    assert dynamics.n == symdyn.load_robot(name).dof
    assert_passed(backend_checks(derived(name, "lagrange"), dynamics, count=6, seed=3))


def test_the_numba_arms_cover_parameters_prismatic_joints_and_six_joints():
    robots = [symdyn.load_robot(name) for name in NUMBA_ARMS]
    assert any(robot.parameter_names for robot in robots)
    assert any(not link.is_revolute and link.coulomb != 0 for robot in robots
               for link in robot.links)
    assert max(robot.dof for robot in robots) == 6


@pytest.mark.parametrize("spec", RANDOM)
def test_random_robots(spec, random_modules):
    robot = random(*spec)
    eom = derived_random(*spec, "lagrange")
    for backend in ("c", "numba"):
        dynamics = loaded(random_modules / robot.name, backend)
        assert_passed(backend_checks(eom, dynamics, count=5, seed=4))


def test_random_set_covers_prismatic_and_both_conventions():
    robots = [random(*spec) for spec in RANDOM]
    assert {r.convention for r in robots} == {"standard", "modified"}
    for convention in ("standard", "modified"):
        assert any(not link.is_revolute for r in robots if r.convention == convention
                   for link in r.links)


def test_free_parameters_are_a_keyword():
    dynamics = generated("planar2r", "c")
    assert dynamics.param_names == ("I1", "I2", "g", "l1", "l2", "lc1", "lc2", "m1", "m2")
    values = dict(I1=0.1, I2=0.2, g=9.81, l1=1.0, l2=0.8, lc1=0.5, lc2=0.4, m1=1.5, m2=1.2)
    by_vector = dynamics.g([0.3, 0.4], params=[values[p] for p in dynamics.param_names])
    by_dict = dynamics.g([0.3, 0.4], params=values)
    reference = symdyn.rnea(symdyn.load_robot("planar2r"), [0.3, 0.4], [0, 0], [0, 0],
                            params=values)
    np.testing.assert_allclose(by_vector, reference, rtol=1e-13)
    np.testing.assert_array_equal(by_vector, by_dict)
    with pytest.raises(symdyn.InputShapeError, match="params"):
        dynamics.g([0.3, 0.4])
    with pytest.raises(symdyn.InputShapeError, match="params"):
        dynamics.g([0.3, 0.4], params=[1.0, 2.0])


def test_numba_module_is_usable_from_user_njit_code():
    import numba
    from symdyn.runtime.numba_module import import_module_file
    module = import_module_file(ROOT / "generated" / "scara" / "scara_numba.py")

    @numba.njit
    def twice_tau(q, dq, ddq):
        return 2.0 * module.tau(q, dq, ddq)

    q = np.array([0.1, 0.2, 0.03])
    expected = 2.0 * symdyn.rnea(symdyn.load_robot("scara"), q, q, q)
    np.testing.assert_allclose(twice_tau(q, q, q), expected, rtol=1e-13)
    source = (ROOT / "generated" / "scara" / "scara_numba.py").read_text()
    assert "import symdyn" not in source and "from symdyn" not in source
