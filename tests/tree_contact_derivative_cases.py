"""The emitted derivatives of the contact dynamics (``contact_dynamics_derivatives_<set>``,
:mod:`symdyn.programs.tree_contact_derivatives`) in C against Pinocchio 4.1's
``computeConstraintDynamicsDerivatives`` (after ``constraintDynamics``, LOCAL contacts,
``ProximalSettings(1e-12, 1e-12, 0, 1)``: mu = 0, Kp = Kd = 0) at random states, entry by
entry (the free flyer's configuration in the tangent space), and against central
differences of the emitted ``contact_dynamics`` along random directions (q through
``integrate``).

Robots: Solo12 with its four feet as point contacts, TALOS reduced with both soles as 6-D
contacts (example-robot-data's URDFs on a free flyer, the trees of
:func:`pinocchio_trees.tree_from_pinocchio`, which carry no friction, so Pinocchio's
equations are the emitted ones).  ``--full`` emits the whole module (``derive_tree(robot,
contacts=SET, derivatives=True)``, as ``symdyn emit --contacts SET --derivatives``, with
``dtau`` and ``dfd``, which take most of the time); by default only ``M``,
``contact_dynamics_<set>`` and ``contact_dynamics_derivatives_<set>`` are emitted (the same
functions, the same code); ``--program`` emits nothing and evaluates the program the code
is printed from (:class:`symdyn.numeric.evaluation.ProgramEvaluator`, no common
subexpressions, no compiler: for a machine too busy to emit TALOS).  ``--bench`` then times the module against Pinocchio's C++
(``symdyn.bench.tree.run_tree_benchmark``, the derivatives row included); ``--time`` times
one call from Python (the compiled extension's ``dyn.contact_dynamics_derivatives``
against ``constraintDynamics`` + ``computeConstraintDynamicsDerivatives`` through
Pinocchio's bindings, best of repeated ``timeit`` runs in one process), a rougher
comparison than ``--bench``'s C++ one that needs no second compilation.

Not a test (emission takes minutes): ``python tests/tree_contact_derivative_cases.py
[--robots solo12,anymal,talos_reduced] [--states 100] [--full | --program] [--bench] [--time]
[--keep FOLDER | --emitted FOLDER] [--differences 5]``; TALOS's contact derivatives are
emitted split into parts (:mod:`symdyn.codegen.splitting`), which the runtime compiles in
parallel;
tests/test_tree_contact_derivatives.py checks a small floating tree the same way.  Prints
the worst relative error (``max |ours - Pinocchio| / max |Pinocchio|`` per state) of each
block, and (emitted C) ``blocked vs single``: the batch of all states (the blocked entry
point, vectorised across states) against the single calls.
"""
from __future__ import annotations

import argparse
import sys
import tempfile
import time
from dataclasses import replace
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).parent))

#: robot -> (example-robot-data URDF, contact set)
CASES = {"solo12": ("solo_description/robots/solo12.urdf", "FL_FOOT,FR_FOOT,HL_FOOT,HR_FOOT"),
         "anymal": ("anymal_b_simple_description/robots/anymal.urdf",
                    "LF_FOOT,RF_FOOT,LH_FOOT,RH_FOOT"),
         "talos_reduced": ("talos_data/robots/talos_reduced.urdf",
                           "left_sole_link:6d,right_sole_link:6d")}
BLOCKS = ("ddq_dq", "ddq_dv", "ddq_dtau", "dlambda_dq", "dlambda_dv", "dlambda_dtau")
STEP = 1e-6


def pinocchio_contacts(pin_model, contacts) -> tuple:
    """(models, datas, data, settings) of ((frame, kind), ...): LOCAL
    RigidConstraintModels on the frames, initConstraintDynamics done, mu = 0."""
    import pinocchio as pin
    models = []
    for name, kind in contacts:
        frame = pin_model.frames[pin_model.getFrameId(name)]
        contact = pin.ContactType.CONTACT_3D if kind == "3d" else pin.ContactType.CONTACT_6D
        models.append(pin.RigidConstraintModel(contact, pin_model, frame.parentJoint,
                                               frame.placement, 0, pin.SE3.Identity(),
                                               pin.LOCAL))
    datas = [model.createData() for model in models]
    data = pin_model.createData()
    pin.initConstraintDynamics(pin_model, data, models, datas)
    return models, datas, data, pin.ProximalSettings(1e-12, 1e-12, 0.0, 1)


def pinocchio_contact_derivatives(pin_model, contacts, q, v, tau):
    """(a, lambda, the six blocks) of Pinocchio with LOCAL contacts, mu = 0."""
    import pinocchio as pin
    models, datas, data, settings = pinocchio_contacts(pin_model, contacts)
    acceleration = pin.constraintDynamics(pin_model, data, q, v, tau, models, datas,
                                          settings).copy()
    forces = data.lambda_c.copy()
    blocks = pin.computeConstraintDynamicsDerivatives(pin_model, data, models, datas,
                                                      settings)
    return acceleration, forces, [np.array(block, copy=True) for block in blocks]


def emitted_functions(equations) -> list:
    """M, the set's contact dynamics and its derivatives (not dtau and dfd, which take
    most of a full emission), as :func:`symdyn.codegen.tree_functions.tree_functions`
    makes them."""
    from importlib import import_module
    from symdyn.runtime.tree_dynamics import contact_function_name
    module = import_module("symdyn.codegen.tree_functions")   # the package exports the function
    robot = equations.robot
    wanted = {"M", *(contact_function_name(text) for text in equations.contact_sets)}
    core = [spec for spec in module.tree_functions(replace(equations, derivatives=False))
            if spec.name in wanted]
    reserved = [*equations.q, *equations.v, *equations.a, *equations.tau, *equations.params]
    sizes = {"q": robot.nq, "v": robot.nv, "a": robot.nv, "tau": robot.nv}
    return core + [module._sized(spec, sizes)
                   for spec in module._contact_derivative_functions(equations, reserved)]


def emit(equations, folder: Path, full: bool) -> Path:
    """Write the C module of ``equations`` into ``folder`` (all functions with ``full``)."""
    import symdyn
    from symdyn.codegen import emission
    if full:
        symdyn.emit(equations, "c", folder)
        return folder / equations.robot.name
    optimised = emission.OptimisedModule(equations, emitted_functions(equations))
    files = emission.render(equations, "c", optimised)
    files["manifest.json"] = emission.manifest(equations, optimised, files)
    target = folder / equations.robot.name
    target.mkdir(parents=True, exist_ok=True)
    for name, text in files.items():
        (target / name).write_text(text)
    return target


class ProgramFunctions:
    """``contact_dynamics`` and ``contact_dynamics_derivatives`` of one set by evaluating
    the program (what :func:`emit` would print), with the runtime's signatures."""

    def __init__(self, equations, text):
        from symdyn.numeric.evaluation import ProgramEvaluator
        from symdyn.programs.tree_contact_derivatives import \
            contact_dynamics_derivatives_program
        from symdyn.runtime.tree_dynamics import contact_set
        robot = equations.robot
        reserved = [*equations.q, *equations.v, *equations.a, *equations.tau]
        assignments, result = contact_dynamics_derivatives_program(
            robot, equations.q, equations.v, equations.tau, equations.a, contact_set(text),
            reserved)
        outputs = [*result.acceleration, *result.forces, *(x for m in result[2:] for x in m)]
        self._evaluate = ProgramEvaluator(assignments, outputs, [*equations.q, *equations.v,
                                                                 *equations.tau])
        self._shapes = [(robot.nv,), (len(result.forces),)] + [(robot.nv, robot.nv)] * 3 \
            + [(len(result.forces), robot.nv)] * 3

    def parts(self, q, v, tau):
        """(a, lambda, the six blocks) at one state."""
        values = np.asarray(self._evaluate([*q, *v, *tau]), dtype=float)
        parts, start = [], 0
        for shape in self._shapes:
            count = int(np.prod(shape))
            parts.append(values[start:start + count].reshape(shape))
            start += count
        return parts

    def contact_dynamics(self, text, q, v, tau):
        return tuple(self.parts(q, v, tau)[:2])

    def contact_dynamics_derivatives(self, text, q, v, tau):
        return tuple(self.parts(q, v, tau)[2:])


def relative(ours, theirs) -> float:
    scale = float(np.max(np.abs(theirs), initial=0.0))
    return float(np.max(np.abs(ours - theirs), initial=0.0)) / max(scale, 1e-300)


def check_robot(name: str, states: int, folder: Path, full: bool = False, seed: int = 5,
                differences: int = 5, program: bool = False, timed: bool = False,
                emitted: Path | None = None) -> dict:
    """Emit, load and compare one robot of :data:`CASES`; ``{quantity: worst error}`` and
    the stage times.  ``emitted``: the robot's module emitted before (by ``--keep``), loaded
    instead of emitting one."""
    import pinocchio as pin
    import symdyn
    from pinocchio_trees import example_robot, tree_from_pinocchio
    from symdyn.runtime.configuration import integrate
    from symdyn.runtime.tree_dynamics import contact_set
    from symdyn.symbolic.tree import derive_tree
    from tree_helpers import floating_states
    relative_path, text = CASES[name]
    pin_model = pin.buildModelFromUrdf(str(example_robot(relative_path)),
                                       pin.JointModelFreeFlyer())
    robot, _ = tree_from_pinocchio(pin_model, name)
    contacts = contact_set(text)
    start = time.perf_counter()
    if emitted is not None:
        path = emitted
    elif program:
        dyn, path = ProgramFunctions(derive_tree(robot, contacts=text, derivatives=True),
                                     text), None
    else:
        path = emit(derive_tree(robot, contacts=text, derivatives=True), folder, full)
    emission_seconds = time.perf_counter() - start
    start = time.perf_counter()
    if not program:
        dyn = symdyn.runtime.load(path, backend="c")
    neutral = np.zeros(robot.nq)
    neutral[6] = 1.0
    dyn.contact_dynamics_derivatives(text, neutral, np.zeros(robot.nv), np.zeros(robot.nv))
    loaded = time.perf_counter() - start
    worst = {key: 0.0 for key in ("acceleration", "forces", *BLOCKS)}
    rng = np.random.default_rng(seed + 1)
    inputs, singles = [], []
    for index, (q, v) in enumerate(floating_states(robot, states, seed)):
        tau = rng.normal(size=robot.nv)
        acceleration, forces, blocks = pinocchio_contact_derivatives(pin_model, contacts, q,
                                                                     v, tau)
        ours = dyn.contact_dynamics_derivatives(text, q, v, tau)
        inputs.append((q, v, tau))
        singles.append(ours)
        solved = dyn.contact_dynamics(text, q, v, tau)
        for key, mine, theirs in zip(worst, [*solved, *ours], [acceleration, forces, *blocks]):
            worst[key] = max(worst[key], relative(mine, theirs))
        if index < differences:
            _differences(dyn, text, q, v, tau, ours, rng, worst, integrate)
    if not program:                   # the batch: the blocked entry point against one call
        batch = dyn.contact_dynamics_derivatives(text, *(np.array(x) for x in zip(*inputs)))
        worst["blocked vs single"] = max(relative(block[index], single[part])
                                         for part, block in enumerate(batch)
                                         for index, single in enumerate(singles))
    if timed and not program:
        worst.update(_python_times(dyn, pin_model, contacts, text, q, v, tau))
    return {"robot": name, "nv": robot.nv, "contacts": text, "states": states,
            "route": "program" if program else "emitted C",
            "emit_seconds": emission_seconds, "load_seconds": loaded, "path": str(path),
            **worst}


def _python_times(dyn, pin_model, contacts, text, q, v, tau, number: int = 2000,
                  repeat: int = 15) -> dict:
    """µs per call from Python, best of ``repeat`` runs of ``number`` calls: ours (the
    extension) and Pinocchio's two calls on one prepared data (its bindings)."""
    import timeit

    import pinocchio as pin
    models, datas, data, settings = pinocchio_contacts(pin_model, contacts)

    def theirs():
        pin.constraintDynamics(pin_model, data, q, v, tau, models, datas, settings)
        pin.computeConstraintDynamicsDerivatives(pin_model, data, models, datas, settings)

    def ours():
        dyn.contact_dynamics_derivatives(text, q, v, tau)

    times = {}
    for _ in range(repeat):                       # in turns: each sees the same machine
        for key, function in (("python us symdyn", ours), ("python us pinocchio", theirs)):
            value = timeit.timeit(function, number=number) / number * 1e6
            times[key] = min(times.get(key, value), value)
    times["python ratio"] = times["python us pinocchio"] / times["python us symdyn"]
    return times


def _differences(dyn, text, q, v, tau, ours, rng, worst, integrate):
    """Central differences of the emitted contact_dynamics along random directions of q
    (tangent), v and tau, against the derivatives times the direction."""
    def solved(q_, v_, tau_):
        return np.concatenate(dyn.contact_dynamics(text, q_, v_, tau_))

    direction = rng.normal(size=len(v))
    for key, (top, bottom), forward, backward in (
            ("difference dq", (ours[0], ours[3]),
             solved(integrate(q, direction, STEP, True), v, tau),
             solved(integrate(q, direction, -STEP, True), v, tau)),
            ("difference dv", (ours[1], ours[4]), solved(q, v + STEP * direction, tau),
             solved(q, v - STEP * direction, tau)),
            ("difference dtau", (ours[2], ours[5]), solved(q, v, tau + STEP * direction),
             solved(q, v, tau - STEP * direction))):
        expected = (forward - backward) / (2 * STEP)
        worst[key] = max(worst.get(key, 0.0),
                         relative(np.concatenate([top, bottom]) @ direction, expected))


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--robots", default=",".join(CASES))
    parser.add_argument("--states", type=int, default=100)
    parser.add_argument("--full", action="store_true",
                        help="emit the whole module (dtau, dfd too), as symdyn emit does")
    parser.add_argument("--program", action="store_true",
                        help="evaluate the program instead of emitting C")
    parser.add_argument("--time", action="store_true",
                        help="time one call from Python against Pinocchio's bindings")
    parser.add_argument("--bench", action="store_true",
                        help="time the module against Pinocchio's C++ (symdyn bench's)")
    parser.add_argument("--keep", type=Path, help="emit into this folder and keep it")
    parser.add_argument("--emitted", type=Path,
                        help="load the robot's module from this folder (FOLDER/ROBOT, "
                             "emitted before with --keep FOLDER) instead of emitting it")
    parser.add_argument("--differences", type=int, default=5,
                        help="states at which the central differences are checked")
    options = parser.parse_args(argv)
    with tempfile.TemporaryDirectory(prefix="symdyn-contact-derivatives-") as work:
        folder = options.keep or Path(work)
        for name in options.robots.split(","):
            report = check_robot(name, options.states, folder, options.full,
                                 differences=options.differences, program=options.program,
                                 timed=options.time,
                                 emitted=options.emitted and options.emitted / name)
            print(" ".join(f"{key} {value:.3g}" if isinstance(value, float)
                           else f"{key} {value}" for key, value in report.items()), flush=True)
            if options.bench and not options.program:
                from symdyn.bench.tree import format_tree_report, run_tree_benchmark
                from pinocchio_trees import example_robot
                bench = run_tree_benchmark(example_robot(CASES[name][0]), True,
                                           Path(report["path"]))
                print(format_tree_report(bench), flush=True)


if __name__ == "__main__":
    main()
