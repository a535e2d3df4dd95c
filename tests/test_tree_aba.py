"""fd by the articulated-body algorithm (``symdyn.programs.tree_articulated``) and the
choice between it and the L^T D L of M (``symdyn.codegen.tree_forward_dynamics``).

The ABA program, evaluated numerically at 100 random states (random unit quaternions),
against Pinocchio's ``aba`` on a branching fixed tree (tilted axes, a prismatic joint,
armature, viscous and Coulomb friction), a floating two-leg tree and Solo12; the same
program emitted as C (the two-leg tree, ``fd`` alone), single states and a blocked batch;
the choice: the cheaper program by its counted operations, recorded in the manifest.
TALOS and G1 are checked by hand (``python tests/tree_aba_accuracy.py``: too slow here).
"""
from dataclasses import replace
from functools import lru_cache

import numpy as np
import pytest
import sympy
from test_tree_programs import _friction, case, random_state

from symdyn.codegen.tree_forward_dynamics import (ABA_WEIGHT, arithmetic,
                                                  forward_dynamics_spec)
from symdyn.errors import SymdynError
from symdyn.numeric.evaluation import ProgramEvaluator
from symdyn.programs.program import Program, live_assignments
from symdyn.programs.tree_articulated import aba_program
from symdyn.programs.tree_dynamics import crba_program, rnea_program
from symdyn.symbolic.tree import derive_tree

pin = pytest.importorskip("pinocchio")

STATES = 100
TOLERANCE = 1e-12


@lru_cache(maxsize=None)
def articulated(name):
    """(equations, ABA program, its outputs) of a case."""
    robot = case(name)[0]
    equations = derive_tree(robot)
    program, accelerations = aba_program(robot, equations.q, equations.v, equations.tau,
                                         Program("wa", [*equations.q, *equations.v,
                                                        *equations.tau]))
    return equations, program, accelerations


def states(robot, count=STATES, seed=5):
    rng = np.random.default_rng(seed)
    return [random_state(rng, robot) for _ in range(count)]


def pinocchio_aba(name, q, v, tau):
    """Pinocchio's aba at tau less the friction the robot has (Pinocchio has none)."""
    robot, model, _ = case(name)
    return pin.aba(model, model.createData(), q, v, tau - _friction(robot, v))


def worst_relative(actual, expected) -> float:
    """The largest, over states (rows), of max |actual - expected| / max |expected|."""
    actual, expected = np.asarray(actual), np.asarray(expected)
    return float(np.max(np.abs(actual - expected).max(axis=1)
                        / np.abs(expected).max(axis=1)))


@pytest.mark.parametrize("name", ("branching", "two_legs", "solo12"))
def test_the_program_is_pinocchios_aba(name):
    equations, program, accelerations = articulated(name)
    robot = equations.robot
    inputs = [*equations.q, *equations.v, *equations.tau]
    evaluator = ProgramEvaluator(live_assignments(program.assignments, accelerations),
                                 accelerations, inputs)
    sampled = states(robot)
    columns = np.array([np.concatenate([q, v, tau]) for q, v, _, tau in sampled]).T
    ours = np.array([np.broadcast_to(np.asarray(x, dtype=float), (STATES,))
                     for x in evaluator(list(columns))]).T          # all states at once
    theirs = np.array([pinocchio_aba(name, q, v, tau) for q, v, _, tau in sampled])
    assert worst_relative(ours, theirs) <= TOLERANCE


def _mass_and_bias(equations, reserved):
    zeros = [sympy.Integer(0)] * equations.robot.nv
    return (crba_program(equations.robot, equations.q, Program("wm", reserved)),
            rnea_program(equations.robot, equations.q, equations.v, zeros,
                         program=Program("wh", reserved)))


def test_the_cheaper_program_is_chosen_and_recorded():
    equations = articulated("two_legs")[0]
    reserved = [*equations.q, *equations.v, *equations.a, *equations.tau]
    mass, bias = _mass_and_bias(equations, reserved)
    specs = {method: forward_dynamics_spec(replace(equations, fd_method=method), reserved,
                                           mass, bias) for method in ("ltdl", "aba")}
    counts = {method: arithmetic(spec.assignments, spec.expressions)
              for method, spec in specs.items()}
    chosen = forward_dynamics_spec(equations, reserved, mass, bias)
    expected = "aba" if counts["aba"] * ABA_WEIGHT < counts["ltdl"] else "ltdl"
    assert chosen.expressions == specs[expected].expressions
    assert dict(chosen.manifest_fields) == {
        "fd_method": expected, "fd_operation_counts": counts,
        "fd_factorisation": dict(specs[expected].manifest_fields)["fd_factorisation"]}
    assert dict(specs["aba"].manifest_fields)["fd_operation_counts"] == {
        "aba": counts["aba"]}
    assert "articulated-body" in specs["aba"].description
    with pytest.raises(SymdynError, match="two_legs: fd_method 'featherstone'"):
        forward_dynamics_spec(replace(equations, fd_method="featherstone"), reserved, mass,
                              bias)


@pytest.fixture(scope="module")
def emitted_aba(tmp_path_factory):
    """The two-leg tree's ``fd`` by the ABA alone, emitted as C and loaded."""
    from symdyn import runtime
    from symdyn.codegen.emission import OptimisedModule, manifest, render
    from symdyn.files import replace_folder
    equations = replace(articulated("two_legs")[0], fd_method="aba")
    robot = equations.robot
    reserved = [*equations.q, *equations.v, *equations.a, *equations.tau]
    spec = forward_dynamics_spec(equations, reserved, *_mass_and_bias(equations, reserved))
    spec = replace(spec, sizes=(robot.nq, robot.nv, robot.nv), compact=True)
    optimised = OptimisedModule(equations, [spec])
    files = render(equations, "c", optimised)
    folder = tmp_path_factory.mktemp("aba") / robot.name
    replace_folder(folder, {**files, "manifest.json": manifest(equations, optimised, files)},
                   marker="manifest.json")
    return runtime.load(folder, backend="c"), folder


def test_the_emitted_c_is_pinocchios_aba(emitted_aba):
    import json
    dynamics, folder = emitted_aba
    assert json.loads((folder / "manifest.json").read_text())["fd_method"] == "aba"
    sampled = states(case("two_legs")[0], seed=9)
    theirs = np.array([pinocchio_aba("two_legs", q, v, tau) for q, v, _, tau in sampled])
    single = np.array([dynamics.fd(q, v, tau) for q, v, _, tau in sampled])
    assert worst_relative(single, theirs) <= TOLERANCE
    blocked = np.asarray(dynamics.fd(*(np.array([state[i] for state in sampled])
                                       for i in (0, 1, 3))))
    assert worst_relative(blocked, theirs) <= TOLERANCE
