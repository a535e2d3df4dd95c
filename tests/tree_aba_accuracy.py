"""How close a tree's emitted ``fd`` is to Pinocchio's ``aba`` and to the exact solution,
by the L^T D L of M and by the articulated-body algorithm (issue 22; run by hand: each
robot's two modules take minutes to emit).

For each robot (example-robot-data's URDF on a free flyer) the module of ``fd`` alone of
each method (``benchmarks/tree_fd_methods.py``'s, kept in ``--out``) is loaded as C and
called at random states (joints uniform in [-pi, pi], the base position and v, tau
normal, the quaternion uniform on the sphere).  References: Pinocchio's ``aba`` (at tau
less the URDF's joint friction, which symdyn's fd includes and Pinocchio leaves out); the
*exact* fd of symdyn's model at the same double inputs -- the ABA program evaluated in
40-digit mpmath arithmetic (``symdyn.numeric.evaluation``); and a long-double
(80-bit) solve of Pinocchio's own double M and tau - h (``crba``, ``nonLinearEffects``),
which says how much of Pinocchio's difference is its data's rounding.  Each number is the
worst over the states of max |x - y| / max |y|; ``cond eps`` is cond(M) 2^-53 (max norm).
Exits 1 where the ABA's fd is more than 1e-12 from the exact one.  On TALOS one state of
the 100 has Pinocchio's ``aba`` (and the long-double solve of its own M and tau - h, which
agree with symdyn's to 1.6e-15) 6e-12 from the exact fd, which both of symdyn's methods
meet to 1.4e-14: Pinocchio's data's rounding times the conditioning of M.

    PYTHONPATH=$PWD python tests/tree_aba_accuracy.py --robots solo12,talos_reduced,g1
"""
from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))
sys.path.insert(0, str(HERE.parent / "benchmarks"))

KEYS = ("ltdl vs aba(pin)", "aba vs aba(pin)", "ltdl vs exact", "aba vs exact",
        "aba(pin) vs exact", "long double vs exact", "cond eps")


def random_states(robot, count: int, seed: int):
    rng = np.random.default_rng(seed)
    for _ in range(count):
        q = rng.uniform(-np.pi, np.pi, robot.nq)
        q[:3] = rng.normal(size=3)
        quaternion = rng.normal(size=4)
        q[3:7] = quaternion / np.linalg.norm(quaternion)
        yield q, rng.normal(size=robot.nv), rng.normal(size=robot.nv)


def exact_evaluator(robot, digits: int = 40):
    """fd(q, v, tau) of the ABA program in mpmath at ``digits`` digits, as doubles."""
    import mpmath
    import sympy
    from symdyn.numeric.evaluation import ProgramEvaluator
    from symdyn.programs.program import live_assignments
    from symdyn.programs.tree_articulated import aba_program
    from symdyn.symbolic.tree import derive_tree
    equations = derive_tree(robot)
    program, outputs = aba_program(robot, equations.q, equations.v, equations.tau)
    evaluator = ProgramEvaluator(live_assignments(program.assignments, outputs), outputs,
                                 [*equations.q, *equations.v, *equations.tau])
    functions = {sympy.sin: mpmath.sin, sympy.cos: mpmath.cos, sympy.sign: mpmath.sign}

    def number(constant):
        return mpmath.mpf(str(sympy.N(constant, digits + 10)))

    def evaluate(q, v, tau):
        with mpmath.workdps(digits):
            values = [mpmath.mpf(float(x)) for x in (*q, *v, *tau)]
            return np.array([float(x) for x in evaluator(values, number=number,
                                                          functions=functions)])
    return evaluate


def relative(actual, expected) -> float:
    return float(np.abs(actual - expected).max() / np.abs(expected).max())


def measure(case, folder: Path, out: Path, count: int, seed: int = 22) -> dict:
    import pinocchio as pin
    import symdyn
    from symdyn import runtime
    from symdyn.checks.tree_references import friction
    from tree_emitted_cases import _long_solve
    from tree_fd_methods import METHODS, emit_fd_module
    path = folder / case.path
    robot = symdyn.load_robot(path, floating=True)
    modules = {}
    for method in METHODS:
        emit_fd_module(robot, method, out / f"{case.name}-{method}")
        modules[method] = runtime.load(out / f"{case.name}-{method}" / robot.name,
                                       backend="c")
    model = pin.buildModelFromUrdf(str(path), pin.JointModelFreeFlyer())
    data = model.createData()
    exact = exact_evaluator(robot)
    worst = dict.fromkeys(KEYS, 0.0)
    eps = np.finfo(float).eps / 2
    for q, v, tau in random_states(robot, count, seed):
        rubbing = friction(robot, v)                # the URDF's; Pinocchio has none
        theirs = pin.aba(model, data, q, v, tau - rubbing)
        truth = exact(q, v, tau)
        mass = pin.crba(model, data, q)
        mass = np.triu(mass) + np.triu(mass, 1).T
        right = tau - rubbing - pin.nonLinearEffects(model, data, q, v)
        ours = {method: np.asarray(modules[method].fd(q, v, tau)) for method in METHODS}
        values = {"ltdl vs aba(pin)": relative(ours["ltdl"], theirs),
                  "aba vs aba(pin)": relative(ours["aba"], theirs),
                  "ltdl vs exact": relative(ours["ltdl"], truth),
                  "aba vs exact": relative(ours["aba"], truth),
                  "aba(pin) vs exact": relative(theirs, truth),
                  "long double vs exact": relative(_long_solve(mass, right), truth),
                  "cond eps": np.linalg.cond(mass, np.inf) * eps}
        for key, value in values.items():
            worst[key] = max(worst[key], float(value))
    return worst


def main(argv=None) -> int:
    from tree_fd_methods import arguments_and_cases
    arguments, folder, cases = arguments_and_cases(
        __doc__.splitlines()[0], "solo12,talos_reduced,g1", argv, (("--states", int, 100),))
    if folder is None:
        return 1
    print(f"{'robot':<15s}" + "".join(f"{key:>22s}" for key in KEYS))
    failed = False
    for name in arguments.robots.split(","):
        worst = measure(cases[name], folder, arguments.out, arguments.states)
        print(f"{name:<15s}" + "".join(f"{worst[key]:22.2e}" for key in KEYS), flush=True)
        failed |= worst["aba vs exact"] > 1e-12
    return int(failed)


if __name__ == "__main__":
    sys.exit(main())
