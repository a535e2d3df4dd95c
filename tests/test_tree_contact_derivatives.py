"""The derivatives of the contact dynamics (symdyn.programs.tree_contact_derivatives,
emitted as ``contact_dynamics_derivatives_<set>`` with ``--contacts SET --derivatives``)
against Pinocchio 4.1's ``computeConstraintDynamicsDerivatives`` (LOCAL contacts, mu = 0,
the free flyer's configuration in the tangent space) and the numeric reference
(symdyn.numeric.contact_derivatives), on small floating trees (cheap: Solo12's emission
with derivatives takes minutes, tests/tree_contact_derivative_cases.py runs Solo12 and
TALOS by hand):

- the program, evaluated numerically, on a floating base with two one-joint legs (point
  feet; one foot 6-D);
- the emitted C (the function, the manifest entry and ``dyn.contact_dynamics_derivatives``)
  on a free-floating body with a point contact off its centre, against Pinocchio and central
  differences of the emitted ``contact_dynamics``.
"""
import sys
from functools import lru_cache
from pathlib import Path

import numpy as np
import pytest
import sympy

sys.path.insert(0, str(Path(__file__).parent))

from symdyn.model.joints import Frame, Origin  # noqa: E402
from symdyn.model.robot import Link  # noqa: E402
from symdyn.model.tree import RigidBody, TreeRobot  # noqa: E402
from symdyn.numeric import contact_derivatives  # noqa: E402
from symdyn.numeric.tree import tree_model_of  # noqa: E402
from symdyn.runtime.configuration import integrate  # noqa: E402
from symdyn.runtime.manifest import read_manifest  # noqa: E402
from symdyn.runtime.tree_dynamics import contact_set  # noqa: E402
from symdyn.symbolic.tree import derive_tree  # noqa: E402
from tree_contact_derivative_cases import (BLOCKS, ProgramFunctions, emit,  # noqa: E402
                                           pinocchio_contact_derivatives)
from tree_helpers import assert_close, floating_states  # noqa: E402

pin = pytest.importorskip("pinocchio")
from test_tree_numeric import to_pinocchio  # noqa: E402

R = sympy.Rational
TOLERANCE = 1e-11                # relative to the largest entry of Pinocchio's block
BASE = RigidBody(5, (R(1, 50), 0, R(1, 20)), (R(1, 10), R(1, 8), R(1, 6), R(1, 100), 0, 0))


def two_hips() -> TreeRobot:
    """A floating base with two one-joint legs (one tilted hip axis), a foot on each."""
    def leg(side, sign, axis):
        return Link.general("revolute", Origin((R(1, 20), sign * R(1, 10), R(-1, 20))), axis,
                            1, (0, R(1, 50), R(-1, 10)),
                            (R(1, 50), R(1, 40), R(1, 100), 0, R(1, 300), 0),
                            name=f"{side}_hip")
    frames = (Frame("left_foot", 1, Origin((0, 0, R(-3, 10)))),
              Frame("right_foot", 2, Origin((R(1, 20), 0, R(-3, 10)), (R(1, 5), 0, 0))))
    return TreeRobot("two_hips", (leg("left", 1, (R(3, 5), 0, R(-4, 5))),
                                  leg("right", -1, (0, 1, 0))), (-1, -1), base="floating",
                     base_body=BASE, frames=frames)


def free_body() -> TreeRobot:
    """One floating rigid body, a contact point off its centre of mass."""
    return TreeRobot("free_body", (), (), base="floating", base_body=BASE,
                     frames=(Frame("toe", 0, Origin((R(1, 10), R(-1, 20), R(-1, 5)),
                                                    (R(1, 7), 0, R(1, 3)))),))


def _pinocchio(robot):
    return to_pinocchio(tree_model_of(robot))[0]


def _states(robot, count, seed):
    rng = np.random.default_rng(seed)
    for q, v in floating_states(robot, count, seed):
        yield q, v, rng.normal(size=robot.nv)


@lru_cache(maxsize=None)
def _program(text):
    return ProgramFunctions(derive_tree(two_hips()), text)


@pytest.mark.parametrize("text", ["left_foot,right_foot", "left_foot:6d"])
def test_program_against_pinocchio_and_the_numeric_reference(text):
    robot = two_hips()
    pin_model, model = _pinocchio(robot), tree_model_of(robot)
    for q, v, tau in _states(robot, 4, 61):
        ours = _program(text).parts(q, v, tau)
        acceleration, forces, blocks = pinocchio_contact_derivatives(
            pin_model, contact_set(text), q, v, tau)
        reference = contact_derivatives.contact_dynamics_derivatives(model, q, v, tau, text)
        for name, mine, theirs, numeric in zip(("acceleration", "forces", *BLOCKS), ours,
                                               [acceleration, forces, *blocks],
                                               [None, None, *reference]):
            assert_close(mine, theirs, f"contact {name} against Pinocchio", TOLERANCE)
            if numeric is not None:
                assert_close(mine, numeric, f"contact {name} against the reference",
                             TOLERANCE)


@pytest.fixture(scope="module")
def free_body_module(tmp_path_factory):
    import symdyn
    equations = derive_tree(free_body(), contacts="toe", derivatives=True)
    path = emit(equations, tmp_path_factory.mktemp("contact-derivatives"), full=False)
    return symdyn.runtime.load(path, backend="c"), read_manifest(path)


def test_emitted_against_pinocchio_and_differences(free_body_module):
    (dyn, manifest), robot = free_body_module, free_body()
    pin_model = _pinocchio(robot)
    assert manifest["contact_derivative_sets"] == {
        "toe": "contact_dynamics_derivatives_toe"}
    assert {unit["file"]: unit["vectorised"] for unit in manifest["units"]["c"]
            if "free_body_contact_dynamics_derivatives_toe" in unit["symbols"]
            or "free_body_contact_dynamics_derivatives_toe_blocked" in unit["symbols"]} == {
        "free_body_contact_dynamics_derivatives_toe.c": False,
        "free_body_contact_dynamics_derivatives_toe_blocked.c": True}
    step = 1e-6
    for q, v, tau in _states(robot, 3, 62):
        ours = dyn.contact_dynamics_derivatives("toe", q, v, tau)
        assert [block.shape for block in ours] == [(6, 6)] * 3 + [(3, 6)] * 3
        _, _, blocks = pinocchio_contact_derivatives(pin_model, contact_set("toe"), q, v, tau)
        for name, mine, theirs in zip(BLOCKS, ours, blocks):
            assert_close(mine, theirs, f"emitted contact {name}", TOLERANCE)
        parts = dyn.parts("contact_dynamics_derivatives_toe", q, v, tau)
        for name, value in zip(("acceleration", "forces"), dyn.contact_dynamics("toe", q, v,
                                                                                tau)):
            assert_close(parts[name], value, f"emitted contact {name}", 1e-14)

        def solved(q_, v_, tau_):
            return np.concatenate(dyn.contact_dynamics("toe", q_, v_, tau_))

        direction = np.random.default_rng(63).normal(size=robot.nv)
        expected = [(solved(integrate(q, direction, step, True), v, tau)
                     - solved(integrate(q, direction, -step, True), v, tau)) / (2 * step),
                    (solved(q, v + step * direction, tau)
                     - solved(q, v - step * direction, tau)) / (2 * step),
                    (solved(q, v, tau + step * direction)
                     - solved(q, v, tau - step * direction)) / (2 * step)]
        for index, difference in enumerate(expected):
            assert_close(np.concatenate([ours[index], ours[index + 3]]) @ direction,
                         difference, "contact derivatives by central differences", 1e-7)


def test_a_set_emitted_without_derivatives_is_refused_in_one_line(free_body_module):
    from symdyn.errors import SymdynError
    with pytest.raises(SymdynError, match="no contact dynamics derivatives emitted for "
                                          "'other'.*emitted: contact_dynamics_derivatives_toe"):
        free_body_module[0].contact_dynamics_derivatives("other", np.zeros(7), np.zeros(6),
                                                      np.zeros(6))


def test_tree_functions_emit_one_per_set_with_the_derivatives(monkeypatch):
    """``derive_tree(robot, contacts=..., derivatives=True)`` adds the function of each set
    in units of its own, with Pinocchio's block names as parts (dtau and dfd,
    left out here, are test_tree_derivatives_emitted's)."""
    from importlib import import_module
    module = import_module("symdyn.codegen.tree_functions")
    monkeypatch.setattr(module, "_derivative_functions", lambda *arguments: [])
    robot = free_body()
    specs = {spec.name: spec for spec in module.tree_functions(
        derive_tree(robot, contacts="toe:6d", derivatives=True))}
    spec = specs["contact_dynamics_derivatives_toe_6d"]
    assert (spec.inputs, spec.unit, spec.returns) == (("q", "v", "tau"), "own", BLOCKS)
    assert spec.outputs == (("acceleration", (6,)), ("forces", (6,)),
                            *((block, (6, 6)) for block in BLOCKS))
