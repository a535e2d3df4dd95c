"""A tree's ``fd`` by the L^T D L of M and by the articulated-body algorithm, side by side
in one run against Pinocchio's ``aba`` (issue 22: which is cheaper, counted and measured).

For each robot (example-robot-data URDFs on a free flyer) a module holding ``fd`` alone is
emitted (C) once per method (``TreeEquations.fd_method`` = ``"ltdl"``, ``"aba"``) into
``--out``; then the generated C timer of each module (``symdyn.bench.tree``: single
state and per state of a blocked batch) and Pinocchio's C++ timer (``--only fd``) run in
turns, ``--rounds`` times ``RUNS`` processes each, the least time of each kept (the
machine may be shared).  Prints the operations of both programs (what the choice counts)
and of the emitted code (the manifest's), the microseconds and the ratios.

    PYTHONPATH=$PWD python benchmarks/tree_fd_methods.py --robots solo12,talos_reduced
"""
from __future__ import annotations

import argparse
import json
import sys
import tempfile
import time
from dataclasses import replace
from pathlib import Path

import sympy

TESTS = Path(__file__).resolve().parent.parent / "tests"
METHODS = ("ltdl", "aba")


def emit_fd_module(robot, method: str, target: Path) -> dict:
    """Emit ``fd`` alone (C) of ``robot`` by ``method`` into ``target`` (kept where its
    manifest exists); returns the manifest."""
    manifest_path = target / robot.name / "manifest.json"
    if manifest_path.is_file():
        return json.loads(manifest_path.read_text())
    import symdyn
    from symdyn.codegen.emission import OptimisedModule, manifest, render
    from symdyn.codegen.tree_forward_dynamics import forward_dynamics_spec
    from symdyn.files import replace_folder
    from symdyn.programs.program import Program
    from symdyn.programs.tree_dynamics import crba_program, rnea_program
    equations = replace(symdyn.derive(robot), fd_method=method)
    q, v = equations.q, equations.v
    reserved = [*q, *v, *equations.a, *equations.tau, *equations.params]
    zeros = [sympy.Integer(0)] * robot.nv
    mass = crba_program(robot, q, Program("wm", reserved))
    bias = rnea_program(robot, q, v, zeros, program=Program("wh", reserved))
    spec = forward_dynamics_spec(equations, reserved, mass, bias)
    spec = replace(spec, sizes=(robot.nq, robot.nv, robot.nv), compact=True)
    optimised = OptimisedModule(equations, [spec])
    files = render(equations, "c", optimised)
    text = manifest(equations, optimised, files)
    replace_folder(target / robot.name, {**files, "manifest.json": text},
                   marker="manifest.json")
    return json.loads(text)


def bench_robot(case, folder: Path, out: Path, rounds: int, batch: int) -> dict:
    import symdyn
    from symdyn.bench import tree as bench
    from symdyn.bench.timer_build import best_of_runs
    from symdyn.bench.pinocchio_timer import checked, state_pattern
    path = folder / case.path
    robot = symdyn.load_robot(path, floating=True)
    manifests, seconds = {}, {}
    for method in METHODS:
        start = time.perf_counter()
        manifests[method] = emit_fd_module(robot, method, out / f"{case.name}-{method}")
        seconds[method] = time.perf_counter() - start
        print(f"{case.name}: {method} module in {seconds[method]:.0f} s", file=sys.stderr,
              flush=True)
    model = bench.pinocchio_tree_model(path, True)
    iterations = max(512, 20_000 // model.nv)
    state = state_pattern(model)
    best = {}
    with tempfile.TemporaryDirectory(prefix="symdyn-fd-methods-") as work:
        commands = {}
        for method in METHODS:
            (Path(work) / method).mkdir()
            commands[method] = bench.generated_tree_command(
                out / f"{case.name}-{method}" / robot.name, state, 7, ("fd",), iterations,
                batch, Path(work) / method)
        commands["pinocchio"] = bench.pinocchio_tree_command(
            model, (), iterations, 7, Path(work), ("--only", "fd"))
        for round_ in range(rounds):
            order = dict(reversed(list(commands.items()))) if round_ % 2 else commands
            timings = best_of_runs(order, bench.RUNS)
            for name, values in timings.items():
                for key, value in values.items():
                    best.setdefault(name, {})[key] = min(best.get(name, {}).get(key, value),
                                                         value)
    checked(best["pinocchio"], model)
    return {"robot": case.name, "nv": model.nv, "manifests": manifests, "best": best,
            "emission_seconds": seconds}


def report(result: dict) -> str:
    best, manifests = result["best"], result["manifests"]
    aba = best["pinocchio"]["fd"] * 1e6
    lines = [f"{result['robot']} (nv = {result['nv']}): Pinocchio aba {aba:.3f} us"]
    for method in METHODS:
        manifest = manifests[method]
        single = best[method]["fd"] * 1e6
        blocked = best[method].get("fd_blocked", float("nan")) * 1e6
        counted = manifest["fd_operation_counts"][method]
        emitted = manifest["operation_counts"]["fd"]["total"]
        lines.append(f"  fd by {method:4s}: {single:7.3f} us ({aba / single:4.2f}x), blocked "
                     f"{blocked:7.3f} us/state ({aba / blocked:4.2f}x); program "
                     f"{counted} operations, emitted {emitted}")
    return "\n".join(lines)


def arguments_and_cases(description: str, robots: str, argv=None, options=()) -> tuple:
    """(parsed arguments: ``--robots``, ``--out`` and ``options`` ((flag, type, default),
    ...); example-robot-data's robots/ folder; tests/tree_urdf_cases.py's cases by name),
    the folder None where example-robot-data is not installed."""
    sys.path.insert(0, str(TESTS))
    from tree_urdf_cases import CASES
    from urdf_chains import robots_folder
    parser = argparse.ArgumentParser(description=description)
    parser.add_argument("--robots", default=robots)
    for flag, kind, default in options:
        parser.add_argument(flag, type=kind, default=default)
    parser.add_argument("--out", type=Path, default=Path(tempfile.gettempdir())
                        / "symdyn-fd-methods")
    folder = robots_folder()
    if folder is None:
        print("example-robot-data is not installed", file=sys.stderr)
    return parser.parse_args(argv), folder, {case.name: case for case in CASES}


def main(argv=None) -> int:
    arguments, folder, cases = arguments_and_cases(
        __doc__.splitlines()[0], "solo12,talos_reduced", argv,
        (("--rounds", int, 3), ("--batch", int, 256)))
    if folder is None:
        return 1
    for name in arguments.robots.split(","):
        result = bench_robot(cases[name], folder, arguments.out, arguments.rounds,
                             arguments.batch)
        print(report(result), flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
