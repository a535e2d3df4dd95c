"""The emitted ``dfd`` (and ``dtau``) of Solo12 against Pinocchio's C++
``computeABADerivatives`` (``computeRNEADerivatives``), two emitted modules (old and new
code) side by side in one run (issue 23 item 7).

``emit FOLDER``: emit M, ``dtau`` and ``dfd`` of Solo12 on a free flyer (C, what
``symdyn emit --derivatives`` makes of them) with the code on ``PYTHONPATH``; prints the
manifest's operation counts and the emission's seconds.

``time FOLDER/solo12 [...]``: the C timer of each module (single calls and per state of a
blocked batch, :func:`symdyn.bench.tree.generated_tree_command`, the runtime's flags) and
Pinocchio's C++ timer (``--only dfd --only dtau``), the processes in turns (each sees the
same loaded machine), the least of ``--runs`` processes each; prints µs and the ratio
Pinocchio / ours.

    PYTHONPATH=/work/main python benchmarks/tree_dfd_speed.py emit /tmp/old
    PYTHONPATH=$PWD python benchmarks/tree_dfd_speed.py emit /tmp/new
    PYTHONPATH=$PWD python benchmarks/tree_dfd_speed.py time /tmp/old/solo12 /tmp/new/solo12
"""
from __future__ import annotations

import json
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))
sys.path.insert(0, str(Path(__file__).resolve().parent))

from module_timing_cli import emit_and_time_parser  # noqa: E402

URDF = "solo_description/robots/solo12.urdf"
FUNCTIONS = ("dtau", "dfd")


def _robot():
    import pinocchio as pin
    from pinocchio_trees import example_robot, tree_from_pinocchio
    path = example_robot(URDF)
    model = pin.buildModelFromUrdf(str(path), pin.JointModelFreeFlyer())
    return model, tree_from_pinocchio(model, "solo12")[0]


def emit_module(folder: Path) -> None:
    from importlib import import_module
    from symdyn.codegen import emission
    from symdyn.symbolic.tree import derive_tree
    module = import_module("symdyn.codegen.tree_functions")   # the package exports the function
    _, robot = _robot()
    start = time.perf_counter()
    equations = derive_tree(robot, derivatives=True)
    specs = [spec for spec in module.tree_functions(equations)
             if spec.name in ("M", *FUNCTIONS)]
    optimised = emission.OptimisedModule(equations, specs)
    files = emission.render(equations, "c", optimised)
    files["manifest.json"] = emission.manifest(equations, optimised, files)
    target = folder / robot.name
    target.mkdir(parents=True, exist_ok=True)
    for name, text in files.items():
        (target / name).write_text(text)
    seconds = time.perf_counter() - start
    manifest = json.loads(files["manifest.json"])
    for name, counts in manifest["operation_counts"].items():
        print(f"{name}: {counts}")
    print(f"emission {seconds:.1f} s -> {target}")


def time_modules(folders, runs: int, iterations: int, batch: int) -> None:
    from symdyn.bench.pinocchio_timer import state_pattern
    from symdyn.bench.timer_build import best_of_runs
    from symdyn.bench.tree import generated_tree_command, pinocchio_tree_command
    model, _ = _robot()
    state = state_pattern(model)
    with tempfile.TemporaryDirectory(prefix="symdyn-dfd-") as work:
        commands = {}
        for index, folder in enumerate(folders):
            place = Path(work) / f"m{index}"
            place.mkdir()
            commands[str(folder)] = generated_tree_command(Path(folder), state, 7, FUNCTIONS,
                                                           iterations, batch, place)
        commands["pinocchio"] = pinocchio_tree_command(
            model, (), iterations, 7, Path(work),
            [word for key in FUNCTIONS for word in ("--only", key)])
        best = best_of_runs(commands, runs)
    for key in FUNCTIONS:
        theirs = best["pinocchio"][key]
        print(f"{key}: pinocchio {theirs * 1e6:.2f} us")
        for folder in folders:
            single, blocked = best[str(folder)][key], best[str(folder)][key + "_blocked"]
            print(f"  {folder}: {single * 1e6:.2f} us ({theirs / single:.2f}x), blocked "
                  f"{blocked * 1e6:.2f} us per state ({theirs / blocked:.2f}x)")


def main(argv=None):
    parser, _ = emit_and_time_parser(__doc__)
    options = parser.parse_args(argv)
    if options.command == "emit":
        emit_module(options.folder)
    else:
        time_modules(options.folders, options.runs, options.iterations, options.batch)


if __name__ == "__main__":
    main()
