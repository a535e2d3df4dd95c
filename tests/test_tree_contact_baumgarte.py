"""Baumgarte gains in the emitted contact dynamics (``derive_tree(robot, contacts=...,
baumgarte=(Kp, Kd))``, ``symdyn emit --contacts SET --baumgarte KP,KD``): the C of a small
floating tree (Solo12 with its front legs' hip and knee pitch joints only, nv = 10) against
Pinocchio 4.1's ``constraintDynamics`` with the same ``m_baumgarte_parameters`` and anchors
(``joint2_placement``) and against the numeric reference (symdyn.numeric.contacts) at 100
random states; Kd on a 6-D contact through its program; the anchor input, the manifest and
the refusals."""
import json
from functools import lru_cache

import numpy as np
import pytest

from symdyn.errors import SymdynError
from symdyn.numeric import contacts
from symdyn.numeric.tree import tree_model_of
from symdyn.symbolic.tree import baumgarte_gains, derive_tree
from tree_contact_cases import Reference, contact_errors
from tree_helpers import assert_close

pin = pytest.importorskip("pinocchio")

GAINS = (400.0, 40.0)                 # 1/s^2, 1/s: critically damped at 20 rad/s
POINTS = "FL_FOOT,FR_FOOT"
MIXED = "FL_FOOT:6d,FR_FOOT"
TOLERANCE = 1e-10
#: what the module needs: M (the loader's nq), the contact dynamics, and what
#: symdyn.sim.contacts reads
FUNCTIONS = ("M", "h", "g", "fk", "jacobian_local", "com", "com_jacobian",
             "contact_dynamics_FL_FOOT_FR_FOOT")


@lru_cache(maxsize=None)
def front_legs(*others):
    """(TreeRobot, Pinocchio model): Solo12 on a free flyer with every joint but FL_HFE,
    FL_KFE, FR_HFE, FR_KFE and ``others`` locked at zero."""
    from pinocchio_trees import tree_from_pinocchio
    from tree_helpers import solo12_path
    full = pin.buildModelFromUrdf(str(solo12_path()), pin.JointModelFreeFlyer())
    kept = ("root_joint", "FL_HFE", "FL_KFE", "FR_HFE", "FR_KFE", *others)
    locked = [full.getJointId(name) for name in full.names[1:] if name not in kept]
    model = pin.buildReducedModel(full, locked, pin.neutral(full))
    return tree_from_pinocchio(model, "solo_front")[0], model


def emitted(parent):
    """(C module, robot, Pinocchio model, folder): :data:`FUNCTIONS` of the front legs
    with :data:`GAINS` on :data:`POINTS` (the functions alone, not the whole tree's:
    seconds, not a minute), emitted below ``parent``."""
    from symdyn import runtime
    from symdyn.codegen.emission import OptimisedModule, manifest, render
    from symdyn.codegen.tree_functions import tree_functions
    from symdyn.files import replace_folder
    robot, model = front_legs()
    equations = derive_tree(robot, contacts=POINTS, baumgarte=GAINS)
    functions = [spec for spec in tree_functions(equations) if spec.name in FUNCTIONS]
    optimised = OptimisedModule(equations, functions)
    files = render(equations, "c", optimised)
    folder = parent / robot.name
    replace_folder(folder, {**files, "manifest.json": manifest(equations, optimised, files)},
                   marker="manifest.json")
    return runtime.load(folder, backend="c"), robot, model, folder


@pytest.fixture(scope="module")
def module(tmp_path_factory):
    return emitted(tmp_path_factory.mktemp("baumgarte"))


def states(robot, count=100, seed=3):
    from symdyn.checks.tree import random_tree_states
    return random_tree_states(robot, count, seed)


def test_gains_against_pinocchio_and_the_reference(module):
    import pinocchio_contacts
    dynamics, robot, model, _ = module
    numeric = tree_model_of(robot, motor_inertia="leave out")
    rng = np.random.default_rng(11)
    for count, (q, v, _, tau) in enumerate(states(robot)):
        anchors = rng.standard_normal((2, 3))
        acceleration, forces = dynamics.contact_dynamics(POINTS, q, v, tau, anchor=anchors)
        theirs = pinocchio_contacts.constraint_dynamics(model, POINTS, q, v, tau, GAINS,
                                                        anchors)
        assert_close(acceleration, theirs[0], "Baumgarte a vs Pinocchio", TOLERANCE)
        assert_close(forces, theirs[1], "Baumgarte lambda vs Pinocchio", TOLERANCE)
        if count % 5 == 0:                  # the numeric reference at 20 of the states
            held = [contacts.Contact(frame, "3d", position_gain=GAINS[0],
                                     velocity_gain=GAINS[1], anchor=(np.eye(3), anchor))
                    for frame, anchor in zip(POINTS.split(","), anchors)]
            reference = contacts.contact_dynamics(numeric, q, v, tau, held)
            assert_close(acceleration, reference.acceleration, "Baumgarte a vs reference",
                         TOLERANCE)
            assert_close(forces, reference.forces, "Baumgarte lambda vs reference", TOLERANCE)
        # the gains act: without them Pinocchio's forces differ
        plain = pinocchio_contacts.constraint_dynamics(model, POINTS, q, v, tau)[1]
        assert np.abs(plain - theirs[1]).max() > 1e-3 * np.abs(theirs[1]).max()
    # tree_contact_cases' comparison of the same function: its own random anchors
    errors = contact_errors(dynamics, Reference(model, robot), states(robot, 10, 4), POINTS,
                            GAINS)
    assert max(errors.values()) <= TOLERANCE, errors


def test_velocity_gain_on_a_6d_contact():
    """Kd alone (no anchor) on a set with a 6-D contact: the program over numpy against
    Pinocchio (a 6-D contact's drift term is its LOCAL twist).  FL_HAA is free too: with
    pitch joints alone the 6-D foot and the point foot hold the robot in dependent ways
    (J M^-1 J^T singular)."""
    import pinocchio_contacts
    from symdyn.numeric.evaluation import ProgramEvaluator
    from symdyn.programs.program import Program
    from symdyn.programs.tree_contacts import contact_dynamics_program
    from symdyn.runtime.tree_dynamics import contact_set
    robot, model = front_legs("FL_HAA")
    equations = derive_tree(robot)
    inputs = [*equations.q, *equations.v, *equations.tau]
    program = Program("wq", inputs)
    gains = (0.0, GAINS[1])
    acceleration, forces = contact_dynamics_program(robot, equations.q, equations.v,
                                                    equations.tau, contact_set(MIXED),
                                                    program, gains)
    evaluate = ProgramEvaluator(program.assignments, [*acceleration, *forces], inputs)
    for q, v, _, tau in states(robot, 10, 5):
        ours = np.array(evaluate([*q, *v, *tau]), dtype=float)
        theirs = pinocchio_contacts.constraint_dynamics(model, MIXED, q, v, tau, gains)
        assert_close(ours[:robot.nv], theirs[0], "Kd 6-D a vs Pinocchio", TOLERANCE)
        assert_close(ours[robot.nv:], theirs[1], "Kd 6-D lambda vs Pinocchio", TOLERANCE)


def test_the_anchor_input_and_the_manifest(module):
    dynamics, robot, _, folder = module
    text = json.loads((folder / "manifest.json").read_text())
    assert text["baumgarte"] == {"Kp": GAINS[0], "Kd": GAINS[1]}
    spec = text["functions"]["contact_dynamics_FL_FOOT_FR_FOOT"]
    assert spec["inputs"] == ["q", "v", "tau", "anchor"] and spec["sizes"][3] == 6
    assert dynamics.baumgarte == GAINS
    batch = states(robot, 3, 9)
    q, v, tau = (np.array([state[k] for state in batch]) for k in (0, 1, 3))
    anchors = np.arange(18.0).reshape(3, 2, 3) / 10
    flat = dynamics.contact_dynamics(POINTS, q[0], v[0], tau[0], anchor=anchors[0].ravel())
    paired = dynamics.contact_dynamics(POINTS, q[0], v[0], tau[0], anchor=anchors[0])
    assert all(np.array_equal(x, y) for x, y in zip(flat, paired))
    accelerations, forces = dynamics.contact_dynamics(POINTS, q, v, tau, anchor=anchors)
    repeated = dynamics.contact_dynamics(POINTS, q, v, tau, anchor=anchors[0])
    for k in range(3):
        one = dynamics.contact_dynamics(POINTS, q[k], v[k], tau[k], anchor=anchors[k])
        assert_close(accelerations[k], one[0], "batch a", 1e-14)
        assert_close(forces[k], one[1], "batch lambda", 1e-14)
        assert_close(repeated[1][k], dynamics.contact_dynamics(
            POINTS, q[k], v[k], tau[k], anchor=anchors[0])[1], "one anchor, batch", 1e-14)
    with pytest.raises(SymdynError, match=r"takes anchor=, the world positions \(k, 3\).*"
                                          r"Kp = 400 > 0"):
        dynamics.contact_dynamics(POINTS, q[0], v[0], tau[0])


def test_a_module_without_position_gain_takes_no_anchor():
    from helpers import loaded
    from tree_helpers import FEET, solo12_contact_module
    robot, _, folder = solo12_contact_module()
    dynamics = loaded(folder, "c")
    q, v, _, tau = states(robot, 1)[0]
    assert dynamics.baumgarte == (0.0, 0.0)
    with pytest.raises(SymdynError, match="takes no anchor: emitted with Baumgarte Kp = 0"):
        dynamics.contact_dynamics(FEET, q, v, tau, anchor=np.zeros((4, 3)))


def test_simulation_anchors_the_contacts_where_they_start(module):
    """symdyn.sim.contacts with a Kp > 0 module: the anchors default to the contact points
    at q0; anchors given elsewhere pull the points towards them.  (The legs are bent
    differently: with pitch joints only, feet side by side hold the base's rotation about
    the line through them twice, J M^-1 J^T singular.)"""
    from symdyn.sim.contacts import simulate_contacts
    dynamics, robot, _, _ = module
    q0 = np.zeros(robot.nq)
    q0[2], q0[6] = 0.3, 1.0
    q0[7:] = (0.8, -1.6, 0.4, -1.0)
    start = dynamics.fk(q0)
    feet = np.array([start[frame][:3, 3] for frame in POINTS.split(",")])
    held = simulate_contacts(dynamics, POINTS, q0, np.zeros(robot.nv), t_end=0.05, dt=2e-3)
    assert held.position_drift.max() < 1e-9
    target = feet + [0.0, 0.0, -1e-4]
    pulled = simulate_contacts(dynamics, POINTS, q0, np.zeros(robot.nv), t_end=0.3, dt=2e-3,
                               anchor=target, drift_tolerance=np.inf)
    final = pulled.placements[-1, :, :3, 3]
    assert np.abs(final - target).max() < 0.1 * 1e-4 < np.abs(feet - target).max()


def test_gains_are_read_and_refused():
    assert baumgarte_gains("30, 5") == (30.0, 5.0)
    assert baumgarte_gains((0, 2)) == (0.0, 2.0)
    for bad in ("30", "1,2,3", "-1,0", "nan,0", "a,b", None):
        with pytest.raises(SymdynError, match="expected KP,KD"):
            baumgarte_gains(bad)
    from symdyn.codegen.tree_functions import tree_functions
    robot, _ = front_legs()
    with pytest.raises(SymdynError, match="contact set 'FL_FOOT:6d,FR_FOOT': Baumgarte Kp > 0 "
                                          "on the 6-D contact 'FL_FOOT' is not emitted"):
        tree_functions(derive_tree(robot, contacts=MIXED, baumgarte=(1.0, 0.0)))


def test_the_command_line(tmp_path, monkeypatch):
    from pathlib import Path
    from click.testing import CliRunner
    from symdyn.cli import main
    walker = str(Path(__file__).parent / "data" / "walker2.yaml")
    runner = CliRunner()
    result = runner.invoke(main, ["emit", walker, "--baumgarte", "1,2", "-o", str(tmp_path)])
    assert result.exit_code != 0 and "--baumgarte applies to the contact sets" in result.output
    result = runner.invoke(main, ["emit", walker, "--contacts", "left_foot:6d",
                                  "--baumgarte", "1,0", "-o", str(tmp_path)])
    assert result.exit_code != 0 and "Kp > 0 on the 6-D contact 'left_foot'" in result.output
    given = []
    monkeypatch.setattr("symdyn.codegen.emission.emit", lambda eom, target, out: given.append(eom) or [])
    result = runner.invoke(main, ["emit", walker, "--contacts", "left_foot,right_foot",
                                  "--baumgarte", "30,5", "-o", str(tmp_path)])
    assert result.exit_code == 0, result.output
    assert given[0].baumgarte == (30.0, 5.0) and len(given[0].anchor) == 6
    assert "anchor" in given[0].input_symbols


def test_simulate_refuses_other_gains_than_the_folder_s(module):
    from click.testing import CliRunner
    from symdyn.cli import main
    _, _, _, folder = module
    runner = CliRunner()
    result = runner.invoke(main, ["simulate", str(folder), "--contacts", POINTS,
                                  "--baumgarte", "1,2", "--t", "0.01"])
    assert result.exit_code != 0
    assert "emitted with Kp = 400, Kd = 40" in result.output, result.output
    result = runner.invoke(main, ["simulate", str(folder), "--baumgarte", "1,2"])
    assert result.exit_code != 0 and "--baumgarte applies to --contacts" in result.output


if __name__ == "__main__":          # the worst errors of the checks against Pinocchio
    import tempfile
    from pathlib import Path
    from tree_helpers import WORST
    with tempfile.TemporaryDirectory() as scratch:
        test_gains_against_pinocchio_and_the_reference(emitted(Path(scratch)))
        test_velocity_gain_on_a_6d_contact()
    for what, error in sorted(WORST.items()):
        print(f"{what:40s} {error:.2e}")
