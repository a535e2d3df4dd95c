"""The emitted impulse dynamics (``impulse_dynamics_<set>``) and task-space inertia
(``task_space_inertia_<frame>``) of a floating tree (symdyn.programs.tree_contacts) against
Pinocchio 4.1 (``impulseDynamics``, ``computeDelassusMatrix``, and numpy on its ``crba`` and
``getFrameJacobian(LOCAL)``) and the numeric references (symdyn.numeric.contacts,
symdyn.numeric.centroidal) at 20 random states of Solo12, through the one emitted Solo12
module of tree_helpers.solo12_contact_module (C), and both through numba on the small
floating tree of tree_helpers.two_legs_contact_module.

Run as a script, it checks TALOS with both soles as 6-D contacts the same way and prints
how long its emission and compile take (too slow for the suite):
``PYTHONPATH=$PWD:$PWD/tests python tests/test_tree_impulse_task_space.py``."""
import json
import sys
import time

import numpy as np
import pytest

from helpers import loaded
from symdyn.errors import SymdynError
from symdyn.numeric import centroidal, contacts
from symdyn.numeric.tree import LOCAL, tree_model_of
from symdyn.runtime.tree_dynamics import task_frame
from tree_helpers import (FEET, MIXED, TASK_FRAMES, TWO_LEGS_MIXED, TWO_LEGS_TASK_FRAME,
                          WORST, assert_close, floating_states, solo12_contact_module,
                          two_legs_contact_module)

pin = pytest.importorskip("pinocchio")

STATES = 20
TOLERANCE = 1e-10                     # relative to the largest entry of Pinocchio's value


@pytest.fixture(scope="module")
def solo12(tmp_path_factory):
    return solo12_contact_module(tmp_path_factory)


def states(robot, count=STATES, seed=41):
    return floating_states(robot, count, seed)


def pinocchio_constraints(model, items):
    """LOCAL RigidConstraintModels (anchored at the world's identity) of (frame, kind)."""
    constraints = []
    for name, kind in items:
        frame = model.frames[model.getFrameId(name)]
        kind = pin.ContactType.CONTACT_6D if kind == "6d" else pin.ContactType.CONTACT_3D
        constraints.append(pin.RigidConstraintModel(kind, model, frame.parentJoint,
                                                    frame.placement, pin.LOCAL))
    return constraints


def pinocchio_impulse(model, contact_set, q, v):
    """``impulseDynamics`` with r_coeff = 0 and mu = 0: (v+, data.impulse_c)."""
    constraints = pinocchio_constraints(model, [
        (item.partition(":")[0], item.partition(":")[2] or "3d")
        for item in contact_set.split(",")])
    datas = [constraint.createData() for constraint in constraints]
    data = model.createData()
    pin.initConstraintDynamics(model, data, constraints, datas)
    velocity = pin.impulseDynamics(model, data, q, v, constraints, datas, 0.0,
                                   pin.ProximalSettings(1e-12, 1e-12, 0.0, 1))
    return velocity.copy(), data.impulse_c.copy()


def pinocchio_task_space(model, frame, kind, q):
    """(Lambda, J_bar) by numpy from Pinocchio's M and LOCAL frame Jacobian, and the
    inverse of its Delassus matrix of one LOCAL contact on the frame."""
    data = model.createData()
    mass = pin.crba(model, data, q)
    mass = np.triu(mass) + np.triu(mass, 1).T
    jacobian = pin.computeFrameJacobian(model, data, q, model.getFrameId(frame), pin.LOCAL)
    jacobian = jacobian[:3] if kind == "3d" else jacobian
    solved = np.linalg.solve(mass, jacobian.T)
    inertia = np.linalg.inv(jacobian @ solved)
    constraints = pinocchio_constraints(model, [(frame, kind)])
    datas = [constraint.createData() for constraint in constraints]
    delassus = pin.computeDelassusMatrix(model, model.createData(), q, constraints, datas,
                                         0.0)
    return inertia, solved @ inertia, np.linalg.inv(delassus), jacobian, mass


def check_impulse(dynamics, robot, model, contact_set, count=STATES, what=""):
    numeric = tree_model_of(robot, motor_inertia="leave out")
    for q, v in states(robot, count):
        velocity, impulses = dynamics.impulse_dynamics(contact_set, q, v)
        theirs = pinocchio_impulse(model, contact_set, q, v)
        reference = contacts.impulse_dynamics(numeric, q, v, contact_set)
        for name, value, pinocchio, expected in (
                ("v+", velocity, theirs[0], reference.velocity),
                ("impulses", impulses, theirs[1], reference.impulses)):
            assert_close(value, pinocchio, f"{what}{contact_set} {name} vs Pinocchio",
                         TOLERANCE)
            assert_close(value, expected, f"{what}{contact_set} {name} vs reference",
                         TOLERANCE)
        # the equations: M (v+ - v) = J^T Lambda and J v+ = 0
        jacobian = contacts.contact_jacobian(numeric, q, contact_set)
        assert_close(dynamics.M(q) @ (velocity - v), jacobian.T @ impulses,
                     f"{what}M (v+ - v) = J^T Lambda", 1e-10)
        assert np.max(np.abs(jacobian @ velocity)) <= 1e-10 * np.max(np.abs(jacobian @ v))


def check_task_space(dynamics, robot, model, text, count=STATES, what=""):
    frame, kind = task_frame(text)
    numeric = tree_model_of(robot, motor_inertia="leave out")
    rows = centroidal.LINEAR if kind == "3d" else centroidal.SPATIAL
    for q, _ in states(robot, count, seed=43):
        inertia, inverse = dynamics.task_space_inertia(text, q)
        expected, expected_inverse, from_delassus, jacobian, mass = \
            pinocchio_task_space(model, frame, kind, q)
        assert_close(inertia, expected, f"{what}{text} Lambda vs numpy on Pinocchio",
                     TOLERANCE)
        assert_close(inertia, from_delassus, f"{what}{text} Lambda vs Delassus^-1", TOLERANCE)
        assert_close(inertia, centroidal.task_space_inertia(numeric, q, frame, LOCAL, rows),
                     f"{what}{text} Lambda vs reference", TOLERANCE)
        assert_close(inverse, expected_inverse, f"{what}{text} J_bar vs numpy on Pinocchio",
                     TOLERANCE)
        assert_close(inverse, centroidal.dynamically_consistent_inverse(
            numeric, q, frame, LOCAL, rows), f"{what}{text} J_bar vs reference", TOLERANCE)
        assert np.array_equal(inertia, inertia.T)                # symmetric by construction
        assert_close(jacobian @ inverse, np.eye(len(jacobian)), f"{what}J J_bar = 1", 1e-10)
        assert_close(mass @ inverse, jacobian.T @ inertia, f"{what}M J_bar = J^T Lambda",
                     1e-10)


# numba on one set and one frame (both kinds each): a numba function of Solo12's module takes
# a minute to compile; the C checks all of them.  The impulse dynamics and the task-space
# inertia through numba are checked on the small floating tree's mixed set and linear task
# frame (tree_helpers.two_legs_contact_module: the same programs and template; its numba
# module is compiled for the contact and centroidal tests anyway): the size is not the point.
@pytest.mark.parametrize("backend, contact_set", [("c", FEET), ("c", MIXED)])
def test_emitted_impulse_dynamics_against_pinocchio(solo12, backend, contact_set):
    robot, model, folder = solo12
    check_impulse(loaded(folder, backend), robot, model, contact_set, what=f"{backend} ")


def test_numba_impulse_dynamics_against_pinocchio():
    robot, model, folder = two_legs_contact_module()
    check_impulse(loaded(folder, "numba"), robot, model, TWO_LEGS_MIXED, what="numba ")


@pytest.mark.parametrize("backend, text", [("c", TASK_FRAMES[0]), ("c", TASK_FRAMES[1])])
def test_emitted_task_space_inertia_against_pinocchio(solo12, backend, text):
    robot, model, folder = solo12
    check_task_space(loaded(folder, backend), robot, model, text, what=f"{backend} ")


def test_numba_task_space_inertia_against_pinocchio():
    robot, model, folder = two_legs_contact_module()
    check_task_space(loaded(folder, "numba"), robot, model, TWO_LEGS_TASK_FRAME, what="numba ")


def test_batches_and_parts(solo12):
    robot, _, folder = solo12
    dynamics = loaded(folder, "c")
    batch = list(states(robot, count=4, seed=5))
    q = np.array([state[0] for state in batch])
    v = np.array([state[1] for state in batch])
    velocity, impulses = dynamics.impulse_dynamics(FEET, q, v)
    inertia, inverse = dynamics.task_space_inertia("HR_FOOT:3d", q)
    assert velocity.shape == (4, robot.nv) and impulses.shape == (4, 12)
    assert inertia.shape == (4, 3, 3) and inverse.shape == (4, robot.nv, 3)
    for k in range(4):
        one = dynamics.impulse_dynamics(FEET, q[k], v[k])
        assert_close(velocity[k], one[0], "batch v+", 1e-14)
        assert_close(impulses[k], one[1], "batch impulses", 1e-14)
        assert_close(inertia[k], dynamics.task_space_inertia("HR_FOOT:3d", q[k])[0],
                     "batch Lambda", 1e-14)
    general = dynamics.impulse_dynamics(FEET, q[0], v[0], threads=1)  # parts()
    direct = dynamics.impulse_dynamics(FEET, q[0], v[0])             # extension
    assert all(np.array_equal(x, y) for x, y in zip(direct, general))


def test_manifest_names_and_errors(solo12):
    robot, _, folder = solo12
    dynamics = loaded(folder, "c")
    manifest = json.loads((folder / "manifest.json").read_text())
    assert manifest["impulse_sets"] == {
        FEET: "impulse_dynamics_FL_FOOT_FR_FOOT_HL_FOOT_HR_FOOT",
        MIXED: "impulse_dynamics_FL_FOOT_6d_HR_FOOT"}
    assert manifest["task_frames"] == {"FL_FOOT": "task_space_inertia_FL_FOOT",
                                       "HR_FOOT:3d": "task_space_inertia_HR_FOOT_3d"}
    q, v = next(states(robot, count=1))
    with pytest.raises(SymdynError, match="no impulse dynamics emitted for 'FL_FOOT'; "
                                          "emitted: impulse_dynamics_FL_FOOT_6d"):
        dynamics.impulse_dynamics("FL_FOOT", q, v)
    with pytest.raises(SymdynError, match="no task-space inertia emitted for 'FR_FOOT'; "
                                          "emitted: task_space_inertia_FL_FOOT, "):
        dynamics.task_space_inertia("FR_FOOT", q)
    with pytest.raises(SymdynError, match="one frame name"):
        dynamics.task_space_inertia("FL_FOOT,FR_FOOT", q)
    from symdyn.codegen.tree_functions import _task_space_functions
    from symdyn.symbolic.tree import derive_tree
    with pytest.raises(SymdynError, match="task frame 'NOSE:3d': no frame named 'NOSE'"):
        _task_space_functions(derive_tree(robot, task_frames="NOSE:3d"), ())


def test_emit_hands_the_task_frames_to_the_emission(tmp_path, monkeypatch):
    """``symdyn emit --contacts ... --task-frames A,B:3d``: the equations emitted carry the
    sets and the frames, split at the commas (the emission itself is the fixture's)."""
    from pathlib import Path
    from click.testing import CliRunner
    from symdyn.cli import main
    given = []
    monkeypatch.setattr("symdyn.codegen.emission.emit", lambda eom, target, out: given.append(eom) or [])
    walker = Path(__file__).parent / "data" / "walker2.yaml"
    result = CliRunner().invoke(main, ["emit", str(walker), "--contacts", "left_foot",
                                       "--task-frames", "torso, right_foot:3d",
                                       "--task-frames", "left_foot", "-o", str(tmp_path)])
    assert result.exit_code == 0, result.output
    assert given[0].contact_sets == ("left_foot",)
    assert given[0].task_frames == ("torso", "right_foot:3d", "left_foot")


class ProgramModule:
    """The straight-line programs of the emitted impulse dynamics and task-space inertia
    evaluated over numpy (symdyn.numeric.evaluation), with the methods the checks call: the
    same programs the emitted C and numba print, without their compile (TALOS's core C
    unit alone ran past the compiler's 600 s on the shared machine)."""

    def __init__(self, robot, contact_set, task_frame_text):
        from symdyn.numeric.evaluation import ProgramEvaluator
        from symdyn.numeric.tree import tree_model_of
        from symdyn.programs.program import Program
        from symdyn.programs.tree_contacts import (impulse_dynamics_program,
                                                   task_space_inertia_program)
        from symdyn.runtime.tree_dynamics import contact_set as read_set
        from symdyn.symbolic.tree import derive_tree
        equations = derive_tree(robot)
        self.nv = robot.nv
        self.numeric = tree_model_of(robot, motor_inertia="leave out")
        inputs = [*equations.q, *equations.v]
        program = Program("wi", inputs)
        velocity, impulses = impulse_dynamics_program(robot, equations.q, equations.v,
                                                      read_set(contact_set), program)
        self._impulse = ProgramEvaluator(program.assignments, [*velocity, *impulses], inputs)
        program = Program("wo", inputs)
        frame, kind = task_frame(task_frame_text)
        inertia, inverse = task_space_inertia_program(robot, equations.q, frame, kind, program)
        self._task = ProgramEvaluator(program.assignments, [*inertia, *inverse], inputs)
        self.size = int(round(np.sqrt(len(inertia))))

    def impulse_dynamics(self, contact_set, q, v):
        out = np.array(self._impulse([*q, *v]), dtype=float)
        return out[:self.nv], out[self.nv:]

    def task_space_inertia(self, text, q):
        out = np.array(self._task([*q, *np.zeros(self.nv)]), dtype=float)
        size = self.size
        return out[:size * size].reshape(size, size), out[size * size:].reshape(self.nv, size)

    def M(self, q):
        from symdyn.numeric.tree import crba
        return crba(self.numeric, q)


def talos(states_count=STATES):
    """TALOS (example-robot-data's talos_reduced) with both soles as 6-D contacts and one
    sole's task-space inertia: the emitted programs (:class:`ProgramModule`) against
    Pinocchio and the references, with the time to build them."""
    from pinocchio_trees import example_robot, tree_from_pinocchio
    soles = "left_sole_link:6d,right_sole_link:6d"
    model = pin.buildModelFromUrdf(str(example_robot("talos_data/robots/talos_reduced.urdf")),
                                   pin.JointModelFreeFlyer())
    robot, _ = tree_from_pinocchio(model, "talos")
    start = time.perf_counter()
    programs = ProgramModule(robot, soles, "left_sole_link")
    print(f"TALOS (nv {robot.nv}): programs built in {time.perf_counter() - start:.0f} s")
    check_impulse(programs, robot, model, soles, states_count, "TALOS ")
    check_task_space(programs, robot, model, "left_sole_link", states_count, "TALOS ")
    for what, error in sorted(WORST.items()):
        print(f"{what:60s} {error:.2e}")


if __name__ == "__main__":
    talos(int(sys.argv[1]) if len(sys.argv) > 1 else STATES)
