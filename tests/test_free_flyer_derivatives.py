"""A free flyer's columns of dtau and dfd in closed form (symdyn.programs.tree_derivatives,
its docstring's *free flyer*): the base placement and linear velocity enter the RNEA only
through the base's classical acceleration, so dtau_dq[:, 3:6] = M[:, 0:3] [c]x, dtau_dv[:,
0:3] = M[:, 0:3] [w]x and ddq_dq[:, 3:6], ddq_dv[:, 0:3] are -[c]x, -[w]x in the linear
rows.  Checked against the general route (the reverse mode over the quaternion and v_lin
times the tangent map, ``tree_torque_derivatives``) on a floating two-leg tree with
armature and friction, and against Pinocchio's ``computeABADerivatives`` on Solo12 at 100
random states; the programs are evaluated as emitted (no compile: the emitted modules are
checked in test_tree_derivatives_emitted.py)."""
import sys
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
import sympy

sys.path.insert(0, str(Path(__file__).parent))

from symdyn.numeric.evaluation import ProgramEvaluator  # noqa: E402
from symdyn.programs.program import Program  # noqa: E402
from symdyn.programs.tree_derivatives import (base_gravity, free_flyer_columns,  # noqa: E402
                                              tree_torque_derivatives,
                                              tree_torque_derivatives_program)
from symdyn.programs.tree_dynamics import rnea_program  # noqa: E402
from symdyn.symbolic.tree import derive_tree  # noqa: E402
from test_tree_programs import case  # noqa: E402
from tree_helpers import assert_close, floating_states  # noqa: E402

pin = pytest.importorskip("pinocchio")


def test_closed_form_columns_are_the_tangent_map_route():
    """On the floating two-leg tree (armature, viscous and Coulomb friction): the closed
    form's dtau (what is emitted) against the general route's, entry by entry."""
    robot = case("two_legs")[0]
    equations = derive_tree(robot)
    q, v, a = equations.q, equations.v, equations.a
    reserved = [*q, *v, *a]
    closed, closed_dq, closed_dv = tree_torque_derivatives_program(robot, q, v, a, reserved)
    steps, torques = rnea_program(robot, q, v, a, program=Program("xr", reserved))
    general, general_dq, general_dv = tree_torque_derivatives(
        robot, q, v, (steps.assignments, torques),
        Program("x", [*reserved, *(s for s, _ in steps.assignments)]))
    assert all(entry == 0 for entry in closed_dq[:, 0:3])          # no base position
    ours = ProgramEvaluator(closed.assignments, [*closed_dq, *closed_dv], reserved)
    theirs = ProgramEvaluator(general.assignments, [*general_dq, *general_dv], reserved)
    rng = np.random.default_rng(5)
    for q_value, v_value in floating_states(robot, 10, seed=7):
        state = [*q_value, *v_value, *rng.normal(size=robot.nv)]
        assert_close(np.array(ours(state), dtype=float), np.array(theirs(state), dtype=float),
                     "two_legs closed-form dtau", 1e-12)


def test_dfd_columns_against_pinocchio_on_solo12():
    """ddq_dq[:, 0:6] and ddq_dv[:, 0:3] of :func:`free_flyer_columns` against
    ``computeABADerivatives`` at 100 random states (the base has no friction, so
    Pinocchio's columns are ours).  The closed form is exact; Pinocchio's -M^-1 (M[:, 0:3]
    [c]x) loses digits to M^-1 (about 1e-12 relative on Solo12), hence the issue's 1e-10."""
    robot, model, _ = case("solo12")
    equations = derive_tree(robot)
    q, v = equations.q, equations.v
    program = Program("x", [*q, *v])
    by_rotation, by_velocity = free_flyer_columns(robot, q, v, program)
    evaluate = ProgramEvaluator(program.assignments, [*by_rotation, *by_velocity], [*q, *v])
    data = model.createData()
    rng = np.random.default_rng(11)
    for q_value, v_value in floating_states(robot, 100, seed=13):
        tau = rng.normal(size=robot.nv)
        pin.computeABADerivatives(model, data, q_value, v_value, tau)
        values = np.array(evaluate([*q_value, *v_value]), dtype=float)
        nv = robot.nv
        assert_close(values[:6 * nv].reshape(nv, 6), data.ddq_dq[:, :6],
                     "solo12 ddq_dq base columns", 1e-10)
        assert_close(values[6 * nv:].reshape(nv, 3), data.ddq_dv[:, :3],
                     "solo12 ddq_dv linear columns", 1e-10)


def test_no_gravity_leaves_the_rotation_columns_zero():
    robot = replace(case("two_legs")[0], gravity=(0, 0, 0))
    q = derive_tree(robot).q
    assert base_gravity(robot, q, Program("x", list(q))) == [sympy.Integer(0)] * 3
