"""The emitted centroidal functions of a floating tree (``centroidal_map``,
``centroidal_drift``, ``centroidal_inertia``; symdyn.programs.tree_centroidal) and its
contact dynamics (``contact_dynamics_<set>``; symdyn.programs.tree_contacts) against the
numeric references (symdyn.numeric.centroidal, symdyn.numeric.contacts) and Pinocchio 4.1
(``computeCentroidalMap``, ``computeCentroidalMapTimeVariation``, ``ccrba``,
``constraintDynamics``) at 100 random states of Solo12 through its emitted C module, and of
the small floating tree of tree_helpers.two_legs_contact_module through its numba module."""
import json

import numpy as np
import pytest

import symdyn
from symdyn.symbolic.tree import derive_tree
from helpers import loaded
from symdyn.errors import SymdynError
from symdyn.numeric import centroidal, contacts
from symdyn.numeric.tree import tree_model_of
from symdyn.programs.program import Program
from symdyn.programs.tree_centroidal import centroidal_map_program
from tree_helpers import (FEET, MIXED, TWO_LEGS_MIXED, assert_close, floating_states,
                          solo12_contact_module, two_legs_contact_module)

pin = pytest.importorskip("pinocchio")

STATES = 100
TOLERANCE = 1e-12                     # relative to the largest entry of Pinocchio's value
CONTACT_TOLERANCE = 1e-10             # the issue's, for the KKT solve


@pytest.fixture(scope="module")
def solo12(tmp_path_factory):
    """(robot, Pinocchio model, emitted folder): Solo12 on a free flyer, emitted once per
    session (tree_helpers.solo12_contact_module, shared with test_quadruped_contacts and
    test_tree_impulse_task_space)."""
    return solo12_contact_module(tmp_path_factory)


def states(robot, count=STATES, seed=23):
    return floating_states(robot, count, seed)


def pinocchio_values(model, q, v):
    data = model.createData()
    momentum_map = pin.computeCentroidalMap(model, data, q).copy()
    rate = pin.computeCentroidalMapTimeVariation(model, data, q, v).copy() @ v
    pin.ccrba(model, data, q, v)
    return momentum_map, rate, data.Ig.matrix().copy()


#: Each numba function of Solo12's module takes a minute of CPU to compile: the numba
#: module checked here is the small floating tree's (tree_helpers.two_legs_contact_module:
#: the same programs and template; its mixed set has both kinds of contact), the C one
#: Solo12's.
def modules(solo12, backend):
    """(robot, Pinocchio model, folder) of the module checked through ``backend``."""
    return two_legs_contact_module() if backend == "numba" else solo12


@pytest.mark.parametrize("backend", ["c", "numba"])
def test_emitted_centroidal_functions_against_pinocchio(solo12, backend):
    robot, model, folder = modules(solo12, backend)
    dynamics = loaded(folder, backend)
    numeric = tree_model_of(robot, motor_inertia="leave out")
    for q, v in states(robot):
        ours = (dynamics.centroidal_map(q), dynamics.centroidal_drift(q, v),
                dynamics.centroidal_inertia(q))
        reference = (centroidal.centroidal_map(numeric, q),
                     centroidal.centroidal_drift(numeric, q, v),
                     centroidal.centroidal_inertia(numeric, q))
        for name, value, expected, theirs in zip(
                ("A_G", "A_G' v", "I_G"), ours, reference, pinocchio_values(model, q, v)):
            assert_close(value, theirs, f"{backend} {name} vs Pinocchio", TOLERANCE)
            assert_close(value, expected, f"{backend} {name} vs reference", TOLERANCE)
        # h_G = A_G v is the momentum, and its linear part is m times the CoM velocity
        assert_close(ours[0] @ v, centroidal.centroidal_momentum(numeric, q, v),
                     f"{backend} A_G v vs momentum", TOLERANCE)
        mass = ours[2][0, 0]
        assert_close(ours[0][:3] @ v / mass, dynamics.com_jacobian(q) @ v,
                     f"{backend} CoM velocity", TOLERANCE)


def test_batches_give_each_state_s_value(solo12):
    robot, _, folder = solo12
    dynamics = loaded(folder, "c")
    batch = list(states(robot, count=5, seed=5))
    q = np.array([state[0] for state in batch])
    v = np.array([state[1] for state in batch])
    maps, drifts = dynamics.centroidal_map(q), dynamics.centroidal_drift(q, v)
    inertias = dynamics.centroidal_inertia(q)
    assert maps.shape == (5, 6, robot.nv) and drifts.shape == (5, 6)
    for k in range(5):        # the batch loop may contract differently (FMA): not bitwise
        assert_close(maps[k], dynamics.centroidal_map(q[k]), "batch A_G", 1e-14)
        assert_close(drifts[k], dynamics.centroidal_drift(q[k], v[k]), "batch drift", 1e-14)
        assert_close(inertias[k], dynamics.centroidal_inertia(q[k]), "batch I_G", 1e-14)


def test_a_fixed_base_has_no_centroidal_functions():
    from test_tree_programs import branching_fixed_tree
    from symdyn.codegen.tree_functions import tree_functions
    robot = branching_fixed_tree()
    names = {spec.name for spec in tree_functions(symdyn.derive(robot))}
    assert "com" in names and not names & {"centroidal_map", "centroidal_drift",
                                           "centroidal_inertia"}
    with pytest.raises(SymdynError, match="floating base only"):
        centroidal_map_program(robot, symdyn.derive(robot).q, None, Program())


def pinocchio_contact_dynamics(model, contact_set, q, v, tau):
    """Pinocchio's ``constraintDynamics`` with LOCAL contacts on the frames (anchored at
    the world's identity, no Baumgarte terms) and its default ProximalSettings."""
    models = []
    for item in contact_set.split(","):
        name, _, kind = item.partition(":")
        frame = model.frames[model.getFrameId(name)]
        kind = pin.ContactType.CONTACT_6D if kind == "6d" else pin.ContactType.CONTACT_3D
        models.append(pin.RigidConstraintModel(kind, model, frame.parentJoint,
                                               frame.placement, pin.LOCAL))
    datas = [constraint.createData() for constraint in models]
    data = model.createData()
    pin.initConstraintDynamics(model, data, models, datas)
    acceleration = pin.constraintDynamics(model, data, q, v, tau, models, datas,
                                          pin.ProximalSettings())
    return acceleration.copy(), data.lambda_c.copy()


# numba on a mixed set alone (both kinds of contact), of the small floating tree (the C
# checks both of Solo12's sets)
@pytest.mark.parametrize("backend, contact_set", [("c", FEET), ("c", MIXED),
                                                  ("numba", TWO_LEGS_MIXED)])
def test_emitted_contact_dynamics_against_pinocchio(solo12, backend, contact_set):
    robot, model, folder = modules(solo12, backend)
    dynamics = loaded(folder, backend)
    numeric = tree_model_of(robot, motor_inertia="leave out")
    rng = np.random.default_rng(29)
    for q, v in states(robot, seed=31):
        tau = rng.normal(size=robot.nv)
        acceleration, forces = dynamics.contact_dynamics(contact_set, q, v, tau)
        reference = contacts.contact_dynamics(numeric, q, v, tau, contact_set)
        theirs = pinocchio_contact_dynamics(model, contact_set, q, v, tau)
        for what, value, expected, pinocchio in (
                ("a", acceleration, reference.acceleration, theirs[0]),
                ("lambda", forces, reference.forces, theirs[1])):
            assert_close(value, pinocchio, f"{backend} {contact_set} {what} vs Pinocchio",
                         CONTACT_TOLERANCE)
            assert_close(value, expected, f"{backend} {contact_set} {what} vs reference",
                         CONTACT_TOLERANCE)


def test_contact_sets_are_named_and_checked(solo12):
    robot, _, folder = solo12
    dynamics = loaded(folder, "c")
    q, v = next(states(robot, count=1))
    tau = np.linspace(-1, 1, robot.nv)
    direct = dynamics.contact_dynamics(FEET, q, v, tau)        # the extension's, as views
    general = dynamics.contact_dynamics(FEET, q, v, tau, threads=1)    # through parts()
    assert all(np.array_equal(x, y) for x, y in zip(direct, general))
    manifest = json.loads((folder / "manifest.json").read_text())
    assert manifest["contact_sets"] == {FEET: "contact_dynamics_FL_FOOT_FR_FOOT_HL_FOOT_HR_FOOT",
                                        MIXED: "contact_dynamics_FL_FOOT_6d_HR_FOOT"}
    with pytest.raises(SymdynError, match="no contact dynamics emitted for 'FL_FOOT'"):
        dynamics.contact_dynamics("FL_FOOT", q, v, np.zeros(robot.nv))
    with pytest.raises(SymdynError, match="NAME:3d / NAME:6d"):
        dynamics.contact_dynamics("FL_FOOT:7d", q, v, np.zeros(robot.nv))
    from symdyn.codegen.tree_functions import _contact_functions
    with pytest.raises(SymdynError, match="no frame named 'NOSE'"):
        _contact_functions(derive_tree(robot, contacts="FL_FOOT,NOSE"), ())


@pytest.mark.parametrize("option", ["--contacts", "--task-frames"])
def test_emit_refuses_tree_options_for_a_manipulator(tmp_path, option):
    from click.testing import CliRunner
    from symdyn.cli import main
    result = CliRunner().invoke(main, ["emit", "planar2r", option, "tool",
                                       "-o", str(tmp_path)])
    assert result.exit_code != 0 and f"{option} is for kinematic trees" in result.output
    assert not (tmp_path / "planar2r").exists()
