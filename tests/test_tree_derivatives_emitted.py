"""The emitted derivatives of a tree (``dtau``, ``dfd``; symdyn.programs.tree_derivatives)
in C and numba, against Pinocchio 4.1's ``computeRNEADerivatives`` and
``computeABADerivatives`` (the free flyer's columns in the tangent space, entry by entry),
against central differences of the emitted ``tau`` and ``fd`` along random tangent
directions (through ``runtime.configuration.integrate``), on a branching fixed tree
(armature, viscous and Coulomb friction), a floating two-leg tree and Solo12; and the
manipulator methods a tree module refuses in one line.

Run as a script (``python tests/test_tree_derivatives_emitted.py [--robots
solo12,anymal,talos_reduced] [--states 100] [--differences 5] [--keep FOLDER | --emitted
FOLDER]``) it checks Solo12 (C and numba), ANYmal and TALOS (C) at ``SCRIPT_STATES`` random
states and prints the largest relative error of each quantity."""
import json
import sys
from functools import lru_cache
from pathlib import Path

import numpy as np
import pytest

sys.path.insert(0, str(Path(__file__).parent))

import symdyn  # noqa: E402
from helpers import loaded  # noqa: E402
from symdyn.errors import SymdynError  # noqa: E402
from symdyn.model.joints import Origin  # noqa: E402
from symdyn.model.robot import Link  # noqa: E402
from symdyn.model.tree import TreeRobot  # noqa: E402
from symdyn.numeric.evaluation import ProgramEvaluator  # noqa: E402
from symdyn.programs.tree_derivatives import tree_torque_derivatives_program  # noqa: E402
from symdyn.runtime.configuration import integrate  # noqa: E402
from symdyn.symbolic.tree import derive_tree  # noqa: E402
from test_tree_programs import _friction, case  # noqa: E402
from tree_helpers import WORST, assert_close, random_quaternion  # noqa: E402

pin = pytest.importorskip("pinocchio")

TOLERANCE = 1e-12                      # relative to the largest entry of Pinocchio's value
#: fd's derivatives: the issue's; M^-1 (condition number about 1e4 on Solo12's light legs)
#: costs both routes digits (Solo12 at 100 states: 1.2e-12 at worst)
DFD_TOLERANCE = 1e-10
STATES = {"branching": 20, "two_legs": 20, "solo12": 5}
SCRIPT_STATES = 100
STEP = 1e-6                            # central differences: error ~ STEP^2 and round-off
DIFFERENCE_TOLERANCE = 1e-7


@lru_cache(maxsize=None)
def emitted(name: str, folder: Path) -> Path:
    symdyn.emit(derive_tree(case(name)[0], derivatives=True), ("c", "numba"), folder)
    return folder / case(name)[0].name


@pytest.fixture(scope="module")
def modules(tmp_path_factory):
    folder = tmp_path_factory.mktemp("tree-derivatives")
    return lambda name: emitted(name, folder)


def states(robot, count, seed=21):
    rng = np.random.default_rng(seed)
    for _ in range(count):
        q = rng.uniform(-np.pi, np.pi, robot.nq)
        if robot.floating:
            q[:3] = rng.normal(size=3)
            q[3:7] = random_quaternion(rng)
        yield q, rng.normal(size=robot.nv), rng.normal(size=robot.nv), rng.normal(size=robot.nv)


def viscous(robot) -> np.ndarray:
    """d(friction)/dv: the viscous coefficients on the diagonal (Pinocchio's RNEA has no
    friction; ours is in tau and h)."""
    return np.diag([0.0] * (6 if robot.floating else 0)
                   + [float(link.viscous) for link in robot.links])


def check_against_pinocchio(dynamics, name, count, label):
    robot, model, _ = case(name)
    check_model_against_pinocchio(dynamics, robot, model, count, label)


def check_model_against_pinocchio(dynamics, robot, model, count, label):
    """dtau and dfd of the loaded module ``dynamics`` of ``robot`` against Pinocchio's
    ``model`` (the same joints in the same order) at ``count`` random states."""
    data = model.createData()
    damping = viscous(robot)
    for q, v, a, tau in states(robot, count):
        dtau_dq, dtau_dv = dynamics.dtau(q, v, a)
        theirs = pin.computeRNEADerivatives(model, data, q, v, a)
        assert_close(dtau_dq, theirs[0], f"{label} dtau_dq", TOLERANCE)
        assert_close(dtau_dv, theirs[1] + damping, f"{label} dtau_dv", TOLERANCE)
        # Pinocchio's fd without friction at tau - friction(v) is ours at tau
        ddq_dq, ddq_dv, ddq_dtau = dynamics.dfd(q, v, tau)
        da_dq, da_dv, da_dtau = pin.computeABADerivatives(model, data, q, v,
                                                          tau - _friction(robot, v))
        assert_close(ddq_dq, da_dq, f"{label} ddq_dq", DFD_TOLERANCE)
        assert_close(ddq_dv, da_dv - da_dtau @ damping, f"{label} ddq_dv", DFD_TOLERANCE)
        assert_close(ddq_dtau, da_dtau, f"{label} ddq_dtau", DFD_TOLERANCE)
        parts = dynamics.parts("dfd", q, v, tau)
        assert_close(parts["ddq"], dynamics.fd(q, v, tau), f"{label} dfd's ddq", DFD_TOLERANCE)


# numba on the smaller tree (the floating one's numba is the same printer of the same
# programs; its first calls compile for a minute)
@pytest.mark.parametrize("name, backend", [("branching", "c"), ("two_legs", "c"),
                                           ("branching", "numba")])
def test_emitted_derivatives_against_pinocchio(modules, name, backend):
    check_against_pinocchio(loaded(modules(name), backend), name, STATES[name],
                            f"{name} {backend}")


def test_solo12_torque_derivatives_program_against_pinocchio():
    """Solo12's dtau program evaluated as it is emitted (its emitted C and numba take
    minutes to emit and compile: ``python tests/test_tree_derivatives_emitted.py`` checks
    them at SCRIPT_STATES states)."""
    robot, model, _ = case("solo12")
    equations = derive_tree(robot)
    reserved = [*equations.q, *equations.v, *equations.a]
    program, dtau_dq, dtau_dv = tree_torque_derivatives_program(
        robot, equations.q, equations.v, equations.a, reserved)
    evaluate = ProgramEvaluator(program.assignments, [*dtau_dq, *dtau_dv], reserved)
    data = model.createData()
    for q, v, a, _ in states(robot, STATES["solo12"]):
        values = np.array(evaluate([*q, *v, *a]), dtype=float).reshape(2, robot.nv, robot.nv)
        theirs = pin.computeRNEADerivatives(model, data, q, v, a)
        assert_close(values[0], theirs[0], "solo12 program dtau_dq", TOLERANCE)
        assert_close(values[1], theirs[1], "solo12 program dtau_dv", TOLERANCE)


@pytest.mark.parametrize("name", ["branching", "two_legs"])
def test_emitted_derivatives_against_central_differences(modules, name):
    check_against_differences(loaded(modules(name), "c"), case(name)[0], 5, name)


def check_against_differences(dynamics, robot, count, label, tolerance=DIFFERENCE_TOLERANCE):
    """Along random tangent directions d at ``count`` random states: dtau_dq d = d/de
    tau(integrate(q, e d)), the same for fd, and dtau_dv d, ddq_dv d, ddq_dtau d by
    differences in v and tau."""
    rng = np.random.default_rng(5)
    for q, v, a, tau in states(robot, count, seed=8):
        v = v + 0.5 * np.sign(v)              # away from v = 0, where Coulomb jumps
        direction = rng.normal(size=robot.nv)

        def along(function, shift):
            return (function(shift(STEP)) - function(shift(-STEP))) / (2 * STEP)

        moved = (lambda e: integrate(q, e * direction, floating=robot.floating))
        dtau_dq, dtau_dv = dynamics.dtau(q, v, a)
        ddq_dq, ddq_dv, ddq_dtau = dynamics.dfd(q, v, tau)
        for value, difference, what in (
                (dtau_dq @ direction, along(lambda x: dynamics.tau(x, v, a), moved), "dtau_dq"),
                (dtau_dv @ direction,
                 along(lambda x: dynamics.tau(q, x, a), lambda e: v + e * direction), "dtau_dv"),
                (ddq_dq @ direction, along(lambda x: dynamics.fd(x, v, tau), moved), "ddq_dq"),
                (ddq_dv @ direction,
                 along(lambda x: dynamics.fd(q, x, tau), lambda e: v + e * direction), "ddq_dv"),
                (ddq_dtau @ direction,
                 along(lambda x: dynamics.fd(q, v, x), lambda e: tau + e * direction),
                 "ddq_dtau")):
            assert_close(value, difference, f"{label} {what} vs differences", tolerance)


def test_derivatives_have_the_manipulators_parts_in_their_own_unit(modules):
    """One contract for both kinds: the part names of a manipulator's dtau and dfd, what the
    methods return, and the derivatives translation unit (not waited for by a first call)."""
    folder = modules("two_legs")
    dynamics = loaded(folder, "c")
    units = {symbol: entry["file"] for entry in
             json.loads((folder / "manifest.json").read_text())["units"]["c"]
             for symbol in entry["symbols"]}
    manipulator = symdyn.runtime.load(Path(__file__).parents[1] / "generated" / "planar2r",
                                      backend="numba")
    for function in ("dtau", "dfd"):
        assert [part.name for part in dynamics.output_parts(function)] == \
            [part.name for part in manipulator.output_parts(function)]
        assert dynamics.returned_parts(function) == manipulator.returned_parts(function)
        assert units[f"two_legs_{function}"] == "two_legs_derivatives.c"
    nq, nv = case("two_legs")[0].nq, case("two_legs")[0].nv
    assert dynamics.inputs("dtau") == (("q", nq), ("v", nv), ("a", nv))
    assert dynamics.inputs("dfd") == (("q", nq), ("v", nv), ("tau", nv))
    q, v, a, tau = next(states(case("two_legs")[0], 1))
    batch = dynamics.dtau(np.stack([q, q]), np.stack([v, v]), np.stack([a, a]))
    assert batch[0].shape == (2, nv, nv)
    assert_close(batch[1][1], dynamics.dtau(q, v, a)[1], "batch dtau_dv", 0.0)


@pytest.mark.parametrize("method, arguments", [
    ("C", 2), ("friction", 1), ("V", 1), ("linearize", 3), ("discretize", 4)])
def test_a_tree_refuses_what_it_does_not_emit_in_one_line(modules, method, arguments):
    dynamics = loaded(modules("two_legs"), "numba")
    robot = case("two_legs")[0]
    values = [np.zeros(robot.nq)] + [np.zeros(robot.nv)] * 2 + [0.01]
    with pytest.raises(SymdynError, match=f"{method} is not emitted for a tree: "):
        getattr(dynamics, method)(*values[:arguments])


def test_a_module_without_derivatives_says_how_to_emit_them(tmp_path):
    """The default emission has no dtau and dfd; asking for them says how to emit them."""
    link = Link.general("revolute", Origin((0, 0, 0)), (0, 0, 1), 1, (0.1, 0, 0),
                        (0.01, 0.01, 0.01, 0, 0, 0), name="joint")
    robot = TreeRobot("one_link", (link,), (-1,))
    symdyn.emit(derive_tree(robot), "numba", tmp_path)
    dynamics = symdyn.runtime.load(tmp_path / robot.name, backend="numba")
    assert "dtau" not in dynamics.function_names and "dfd" not in dynamics.function_names
    for method in ("dtau", "dfd"):
        with pytest.raises(SymdynError, match="derivatives=True"):
            getattr(dynamics, method)([0.1], [0.2], [0.3])


ONE_LINK_TREE = """name: pendulum_tree
gravity: [0, 0, -9.81]
links:
  - {name: swing, body: bob, joint: revolute, axis: [0, 1, 0], mass: 1, com: [0, 0, -0.5],
     inertia: {xx: 0.01, yy: 0.01, zz: 0.01}, parent: base}
"""


def test_emit_command_asks_for_the_derivatives(tmp_path):
    from click.testing import CliRunner
    from symdyn.cli import main
    robot_file = tmp_path / "pendulum_tree.yaml"
    robot_file.write_text(ONE_LINK_TREE)
    result = CliRunner().invoke(main, ["emit", str(robot_file), "--derivatives", "--target",
                                       "numba", "-o", str(tmp_path / "out")])
    assert result.exit_code == 0, result.output
    manifest = json.loads((tmp_path / "out" / "pendulum_tree" / "manifest.json").read_text())
    assert {"dtau", "dfd"} <= set(manifest["functions"])
    result = CliRunner().invoke(main, ["emit", "crazyflie_x", "--derivatives",
                                       "-o", str(tmp_path / "quadrotor")])
    assert result.exit_code != 0 and "--derivatives is for kinematic trees" in result.output
    assert not (tmp_path / "quadrotor" / "crazyflie_x").exists()


#: URDF trees of example-robot-data checked by the script (``--robots``), on a free flyer
URDF_ROBOTS = {"anymal": "anymal_b_simple_description/robots/anymal.urdf",
               "talos_reduced": "talos_data/robots/talos_reduced.urdf"}


def main():
    """The emitted dtau and dfd of Solo12 (C and numba) and of ``--robots`` (C; by default
    ANYmal and TALOS from example-robot-data) at ``--states`` random states (default
    SCRIPT_STATES) against Pinocchio and at ``--differences`` states against central
    differences; prints the seconds of each robot's emission and loading (every unit
    compiled), the CPU seconds and peak memory of this process and of its compilers, and,
    robot by robot, the largest relative error of each quantity.  ``--keep FOLDER`` emits
    into FOLDER and keeps it; ``--emitted FOLDER`` loads FOLDER/ROBOT, emitted before, instead
    of emitting it."""
    import argparse
    import resource
    import tempfile
    import time

    from pinocchio_trees import example_robot, tree_from_pinocchio

    def usage(what):
        own = resource.getrusage(resource.RUSAGE_SELF)
        children = resource.getrusage(resource.RUSAGE_CHILDREN)
        return (f"{what}: CPU {own.ru_utime + own.ru_stime:.0f} s here, "
                f"{children.ru_utime + children.ru_stime:.0f} s in compilers; peak memory "
                f"{own.ru_maxrss / 1e6:.2f} GB here, {children.ru_maxrss / 1e6:.2f} GB "
                "in the largest compiler")

    parser = argparse.ArgumentParser(description=main.__doc__)
    parser.add_argument("--robots", default="solo12," + ",".join(URDF_ROBOTS))
    parser.add_argument("--states", type=int, default=SCRIPT_STATES)
    parser.add_argument("--differences", type=int, default=5)
    parser.add_argument("--keep", type=Path, help="emit into this folder and keep it")
    parser.add_argument("--emitted", type=Path, help="load FOLDER/ROBOT instead of emitting")
    options = parser.parse_args()
    with tempfile.TemporaryDirectory() as scratch:
        out = options.keep or Path(scratch)
        for name in options.robots.split(","):
            start = time.perf_counter()
            if name == "solo12":
                robot, model, _ = case(name)
                folder, backends = emitted("solo12", out), ("c", "numba")
            else:
                model = pin.buildModelFromUrdf(str(example_robot(URDF_ROBOTS[name])),
                                               pin.JointModelFreeFlyer())
                robot, _ = tree_from_pinocchio(model, name)
                if options.emitted is None:
                    symdyn.emit(derive_tree(robot, derivatives=True), "c", out)
                folder, backends = (options.emitted or out) / robot.name, ("c",)
            emitted_at = time.perf_counter()
            print(usage(f"{name}: emitted in {emitted_at - start:.0f} s"), flush=True)
            for backend in backends:
                loading = time.perf_counter()
                dynamics = symdyn.runtime.load(folder, backend=backend)
                dynamics.wait_compiled()                 # every unit, timed here
                print(usage(f"{name}: {backend} loaded in "
                            f"{time.perf_counter() - loading:.0f} s"), flush=True)
                check_model_against_pinocchio(dynamics, robot, model, options.states,
                                              f"{name} {backend}")
                check_against_differences(dynamics, robot, options.differences,
                                          f"{name} {backend}")
                for what, error in sorted(WORST.items()):
                    if what.startswith(f"{name} {backend} "):
                        print(f"{what:40s} {error:.2e}", flush=True)


if __name__ == "__main__":
    main()
