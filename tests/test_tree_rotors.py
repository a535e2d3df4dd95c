"""Trees with rotors (aerial manipulators, issue 22 part 5): ``rotor_forces(q, u)`` and
``fd_rotors(q, v, tau, u)``, u the rotor speeds (rad/s).

* A single floating body with the Crazyflie's four rotors reproduces the quadrotor kind's
  f(x, u) (``symdyn.load_robot("crazyflie_x")``, derived symbolically by Newton-Euler) at
  random states: attitude ZYX Euler -> quaternion, world velocity -> base-frame velocity,
  the base-frame acceleration dv/dt -> world acceleration R (dv/dt + w x v).
* example-robot-data's borinot_flying_arm_2 and hextilt_flying_arm_5 with the rotor files
  of examples/aerial (plus one rotor on an arm link, so that the wrench crosses joints):
  rotor_forces against sum J_i^T w_i from the numeric reference's LOCAL frame Jacobians at
  the rotors, and fd_rotors against Pinocchio's ``aba`` with the rotor wrenches as ``fext``.
"""
from dataclasses import replace
from functools import lru_cache
from pathlib import Path

import numpy as np
import pytest
import sympy
from helpers import loaded
from pinocchio_trees import example_robot
from tree_helpers import assert_close, random_quaternion

import symdyn
from symdyn.codegen.tree_functions import tree_functions
from symdyn.errors import RobotFileError
from symdyn.model.joints import Frame, Origin
from symdyn.model.rotor import Rotor
from symdyn.model.tree import FLOATING, RigidBody, TreeRobot
from symdyn.numeric import tree
from symdyn.numeric.evaluation import ProgramEvaluator
from symdyn.programs.program import live_assignments
from symdyn.programs.tree_bodies import quaternion_rotation
from symdyn.symbolic.quadrotor import derive_quadrotor
from symdyn.symbolic.tree import derive_tree

EXAMPLES = Path(__file__).resolve().parents[1] / "examples" / "aerial"
AERIAL = {"borinot_flying_arm_2": "borinot_description/urdf/borinot_flying_arm_2.urdf",
          "hextilt_flying_arm_5": "hextilt_description/urdf/hextilt_flying_arm_5.urdf"}
#: an extra rotor on an arm link (frame name, position and axis in it, spin)
ARM_ROTOR = {"borinot_flying_arm_2": ("flying_arm_2__ee", (0.01, 0.02, 0.03), (0.6, 0, 0.8), -1),
             "hextilt_flying_arm_5": ("flying_arm_5__gripper", (0, 0.01, 0.02), (0, 0.6, 0.8), 1)}
STATES = 20


def crazyflie_tree(quadrotor) -> TreeRobot:
    """The quadrotor as a floating body without joints: the same mass and inertia, its
    rotors along base z at its rotor positions; rotor_directions are the reaction moments'
    signs about z, so spin = -direction (symdyn.model.rotor)."""
    rotors = tuple(Rotor(0, tuple(position), (0, 0, 1), quadrotor.thrust_coefficient,
                         quadrotor.drag_coefficient, spin=-direction, name=f"rotor{i + 1}")
                   for i, (position, direction) in enumerate(
                       zip(quadrotor.rotor_positions(), quadrotor.rotor_directions)))
    return TreeRobot("crazyflie_tree", (), (), base=FLOATING,
                     base_body=RigidBody(quadrotor.mass, (0, 0, 0), quadrotor.inertia),
                     gravity=(0, 0, -quadrotor.gravity), rotors=rotors)


def euler_quaternion(phi, theta, psi):
    """(x, y, z, w) of R = Rz(psi) Ry(theta) Rx(phi)."""
    cx, sx = np.cos(phi / 2), np.sin(phi / 2)
    cy, sy = np.cos(theta / 2), np.sin(theta / 2)
    cz, sz = np.cos(psi / 2), np.sin(psi / 2)
    return np.array([sx * cy * cz - cx * sy * sz, cx * sy * cz + sx * cy * sz,
                     cx * cy * sz - sx * sy * cz, cx * cy * cz + sx * sy * sz])


@lru_cache(maxsize=None)
def quadrotor_model():
    return derive_quadrotor(symdyn.load_robot("crazyflie_x"))


@lru_cache(maxsize=None)
def program_functions(robot):
    """{name: (spec, evaluator)} of the tree's functions, each program run numerically."""
    equations = derive_tree(robot)
    inputs = {"q": equations.q, "v": equations.v, "tau": equations.tau, "u": equations.u,
              "a": equations.a}
    return {spec.name: (spec, ProgramEvaluator(
        live_assignments(list(spec.assignments), spec.expressions), spec.expressions,
        [s for name in spec.inputs for s in inputs[name]])) for spec in tree_functions(equations)}


def run(functions, name, **given):
    spec, evaluator = functions[name]
    return np.array(evaluator([x for i in spec.inputs for x in given[i]]), dtype=float)


@pytest.fixture(scope="module")
def emitted(tmp_path_factory):
    folder = tmp_path_factory.mktemp("rotors")
    cache = {}

    def module(robot):
        if robot.name not in cache:
            symdyn.emit(derive_tree(robot), "c", folder)
            cache[robot.name] = loaded(folder / robot.name, "c")
        return cache[robot.name]
    return module


def quadrotor_states(rng, count=STATES):
    for _ in range(count):
        x = np.concatenate([rng.normal(size=3), rng.uniform(-1.2, 1.2, size=3),
                            rng.normal(size=3), rng.normal(size=3) * 3])
        yield x, rng.uniform(0, 3000, size=4)


def tree_state_of(x):
    """(q, v) of the floating body at the quadrotor state x, and R."""
    quaternion = euler_quaternion(*x[3:6])
    rotation = np.array(quaternion_rotation(*quaternion), dtype=float)
    return (np.concatenate([x[:3], quaternion]),
            np.concatenate([rotation.T @ x[6:9], x[9:12]]), rotation)


def test_conversion_is_the_quadrotors_attitude():
    model = quadrotor_model()
    rng = np.random.default_rng(3)
    for x, _ in quadrotor_states(rng, 5):
        expected = np.array(model.rotation.subs(dict(zip(model.x[3:6], x[3:6]))),
                            dtype=float)
        assert_close(tree_state_of(x)[2], expected, "attitude", 1e-14)


@pytest.mark.parametrize("route", ["program", "c"])
def test_a_body_with_the_crazyflies_rotors_is_the_quadrotor(route, emitted):
    """Linear acceleration in the world and angular acceleration, <= 1e-12 relative."""
    model = quadrotor_model()
    f = sympy.lambdify([model.x, model.u], model.f, "numpy")
    robot = crazyflie_tree(model.robot)
    functions = program_functions(robot)
    dynamics = emitted(robot) if route == "c" else None
    rng = np.random.default_rng(11)
    for x, u in quadrotor_states(rng):
        expected = np.asarray(f(x, u), dtype=float).ravel()
        q, v, rotation = tree_state_of(x)
        tau = np.zeros(6)
        a = (dynamics.fd_rotors(q, v, tau, u) if dynamics is not None
             else run(functions, "fd_rotors", q=q, v=v, tau=tau, u=u))
        world = rotation @ (a[:3] + np.cross(v[3:], v[:3]))
        assert_close(world, expected[6:9], f"{route}: world acceleration")
        assert_close(a[3:], expected[9:12], f"{route}: angular acceleration")


@lru_cache(maxsize=None)
def aerial(name):
    path = example_robot(AERIAL[name])
    if path is None:
        pytest.skip("example-robot-data is not installed")
    robot = symdyn.load_robot(path, floating=True,
                              rotors=EXAMPLES / f"{name}_rotors.yaml")
    frame, xyz, axis, spin = ARM_ROTOR[name]
    place = robot.frames[robot.frame_names.index(frame)]
    rotation = place.origin.rotation
    extra = Rotor(place.link, tuple(rotation * sympy.Matrix(xyz) + sympy.Matrix(place.origin.xyz)),
                  tuple(rotation * sympy.Matrix(axis)), sympy.Rational(3, 1000000),
                  sympy.Rational(7, 100000000), spin=spin, name="arm_rotor")
    return path, replace(robot, rotors=robot.rotors + (extra,))


def rotor_wrenches(robot, u):
    """Per rotor: (body, position, force, moment) in its body's frame (doubles)."""
    for rotor, speed in zip(robot.rotors, u):
        axis = np.array(rotor.axis, dtype=float)
        squared = speed * speed
        yield (rotor.body, np.array(rotor.position, dtype=float),
               float(rotor.thrust_coefficient) * squared * axis,
               -rotor.spin * float(rotor.drag_coefficient) * squared * axis)


def aerial_state(rng, robot):
    q = np.concatenate([rng.normal(size=3), random_quaternion(rng),
                        rng.uniform(-np.pi, np.pi, size=robot.dof)])
    return (q, rng.normal(size=robot.nv), rng.normal(size=robot.nv),
            rng.uniform(0, 2000, size=len(robot.rotors)))


def transpose_jacobian_forces(robot, q, u):
    """sum_i J_i^T w_i with J_i the LOCAL Jacobian of a frame at rotor i (body axes)."""
    frames = tuple(Frame(f"at_{rotor.name}", rotor.body, Origin(rotor.position))
                   for rotor in robot.rotors)
    model = tree.tree_model_of(replace(robot, frames=frames, rotors=()))
    total = np.zeros(robot.nv)
    for frame, (_, _, force, moment) in zip(frames, rotor_wrenches(robot, u)):
        total += tree.frame_jacobian(model, q, frame.name, tree.LOCAL).T @ np.concatenate(
            [force, moment])
    return total


def pinocchio_fd(path, robot, q, v, tau, u):
    """pinocchio.aba with each rotor's wrench as fext, in its joint's frame (body k is
    joint k + 1, the free flyer joint 1); the URDF's joint friction (hextilt's damping
    and friction, in symdyn's h, not in Pinocchio's aba) taken off tau."""
    pin = pytest.importorskip("pinocchio")
    model = pin.buildModelFromUrdf(str(path), pin.JointModelFreeFlyer())
    assert tuple(model.names[2:]) == robot.joint_names
    fext = pin.StdVec_Force()
    for _ in range(model.njoints):
        fext.append(pin.Force.Zero())
    for body, position, force, moment in rotor_wrenches(robot, u):
        fext[body + 1] = fext[body + 1] + pin.Force(force, moment + np.cross(position, force))
    friction = np.zeros(robot.nv)
    for k, link in enumerate(robot.links):
        friction[6 + k] = (float(link.viscous) * v[6 + k]
                           + float(link.coulomb) * np.sign(v[6 + k]))
    return pin.aba(model, model.createData(), q, v, tau - friction, fext)


@pytest.mark.parametrize("name", sorted(AERIAL))
def test_aerial_manipulators_programs(name):
    path, robot = aerial(name)
    functions = program_functions(robot)
    rng = np.random.default_rng(5)
    for _ in range(STATES):
        q, v, tau, u = aerial_state(rng, robot)
        assert_close(run(functions, "rotor_forces", q=q, u=u),
                     transpose_jacobian_forces(robot, q, u), f"{name}: rotor_forces")
        assert_close(run(functions, "fd_rotors", q=q, v=v, tau=tau, u=u),
                     pinocchio_fd(path, robot, q, v, tau, u), f"{name}: fd_rotors", 1e-10)


def test_emitted_aerial_manipulator(emitted):
    """The emitted C of borinot (nv = 8) against the same references, single states and
    a batch."""
    path, robot = aerial("borinot_flying_arm_2")
    dynamics = emitted(robot)
    rng = np.random.default_rng(9)
    states = [aerial_state(rng, robot) for _ in range(STATES)]
    for q, v, tau, u in states:
        assert_close(dynamics.rotor_forces(q, u), transpose_jacobian_forces(robot, q, u),
                     "C rotor_forces")
        assert_close(dynamics.fd_rotors(q, v, tau, u), pinocchio_fd(path, robot, q, v, tau, u),
                     "C fd_rotors", 1e-10)
    q, v, tau, u = (np.array(column) for column in zip(*states))
    assert_close(dynamics.fd_rotors(q, v, tau, u),
                 np.array([dynamics.fd_rotors(*state) for state in states]), "batch", 1e-15)


def test_a_tree_without_rotors_emits_what_it_emitted():
    robot = crazyflie_tree(quadrotor_model().robot)
    bare = replace(robot, rotors=())
    names = [spec.name for spec in tree_functions(derive_tree(bare))]
    assert "rotor_forces" not in names and "fd_rotors" not in names
    assert names == [n for n in program_functions(robot) if n not in ("rotor_forces",
                                                                      "fd_rotors")]
    assert derive_tree(bare).u == () and "u" not in derive_tree(bare).input_symbols
    assert bare.hash() != robot.hash()


TREE_FILE = """
name: flyer
base: floating
base_body: {name: hull, mass: 1, inertia: {xx: 0.01, yy: 0.01, zz: 0.02}}
links:
  - {name: shoulder, joint: revolute, origin: {xyz: [0, 0, -0.1]}, axis: [0, 1, 0], mass: 0.1}
rotors:
  - {name: left, link: base, xyz: [0, 0.2, 0], axis: [0, 0, 1], spin: 1,
     thrust_coefficient: 1e-6, drag_coefficient: 1e-8}
  - {name: tool, link: shoulder, xyz: [0.1, 0, 0], axis: [1, 0, 0], spin: -1,
     thrust_coefficient: 2e-6, drag_coefficient: 1e-8}
"""


def test_tree_file_rotors(tmp_path):
    path = tmp_path / "flyer.yaml"
    path.write_text(TREE_FILE)
    robot = symdyn.load_robot(path)
    assert [(r.name, r.body, r.spin) for r in robot.rotors] == [("left", 0, 1), ("tool", 1, -1)]
    assert robot.rotors[1].position == (sympy.Rational(1, 10), 0, 0)
    functions = program_functions(robot)
    rng = np.random.default_rng(1)
    for _ in range(5):
        q, v, tau, u = aerial_state(rng, robot)
        assert_close(run(functions, "rotor_forces", q=q, u=u),
                     transpose_jacobian_forces(robot, q, u), "tree file rotor_forces")


def test_written_tree_reads_back_with_its_rotors(tmp_path):
    from symdyn.io.robot_writer import tree_to_yaml
    _, robot = aerial("hextilt_flying_arm_5")
    path = tmp_path / "hextilt.yaml"
    path.write_text(tree_to_yaml(robot))
    again = symdyn.load_robot(path)
    assert again.rotors == robot.rotors and again.hash() == robot.hash()


@pytest.mark.parametrize("text, key", [
    ("rotors: [{link: nowhere, thrust_coefficient: 1, drag_coefficient: 1}]", "rotors[0].link"),
    ("rotors: [{link: borinot__base_link, spin: 2, thrust_coefficient: 1, "
     "drag_coefficient: 1}]", "rotors[0].spin"),
    ("rotors: [{link: borinot__base_link, drag_coefficient: 1}]",
     "rotors[0].thrust_coefficient"),
    ("rotors: [{link: borinot__base_link, axis: [0, 0, 0], thrust_coefficient: 1, "
     "drag_coefficient: 1}]", "rotors[0].axis"),
    ("rotor: []", "rotor"),
])
def test_bad_rotor_files_are_one_clear_error(tmp_path, text, key):
    path = example_robot(AERIAL["borinot_flying_arm_2"])
    if path is None:
        pytest.skip("example-robot-data is not installed")
    rotors = tmp_path / "rotors.yaml"
    rotors.write_text(text)
    with pytest.raises(RobotFileError) as error:
        symdyn.load_robot(path, floating=True, rotors=rotors)
    assert key in str(error.value) and "rotors.yaml" in str(error.value)


def test_rotors_need_a_urdf_tree(tmp_path):
    with pytest.raises(RobotFileError, match="URDF files only"):
        symdyn.load_robot("crazyflie_x", rotors=tmp_path / "rotors.yaml")


def test_rotors_on_a_fixed_chain_say_floating(tmp_path):
    path = example_robot(AERIAL["borinot_flying_arm_2"])
    if path is None:
        pytest.skip("example-robot-data is not installed")
    with pytest.raises(RobotFileError, match="--floating"):
        symdyn.load_robot(path, rotors=EXAMPLES / "borinot_flying_arm_2_rotors.yaml")


if __name__ == "__main__":          # the worst relative error of each check
    import sys

    from tree_helpers import WORST
    status = pytest.main([__file__, "-q"])
    for what, error in sorted(WORST.items()):
        print(f"{what:45s} {error:.1e}")
    sys.exit(status)
