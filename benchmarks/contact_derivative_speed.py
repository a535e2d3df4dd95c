"""The emitted contact dynamics derivatives of Solo12 (four feet, 3-D) against Pinocchio's
C++ ``constraintDynamics`` + ``computeConstraintDynamicsDerivatives``, and two emitted
modules (old and new code) side by side in one run.

``emit FOLDER``: emit M, ``contact_dynamics_<set>`` and ``contact_dynamics_derivatives_<set>``
of Solo12 with the code on ``PYTHONPATH`` (tests/tree_contact_derivative_cases.emit, the
functions of ``symdyn emit --contacts SET --derivatives``), print the operation counts of
the manifest and the emission's seconds.  ``compile FOLDER/solo12 [--blocked]``: compile
the unit of the derivatives (and its blocked twin) with the runtime's flags, printing the
compiler CPU seconds of each, the object kept for ``time``.

``time FOLDER/solo12 [...]``: the C timer of each module's derivatives function (single
calls, linked with the object of ``compile``; and per state of a blocked batch of
``--batch`` states where ``compile --blocked`` left the blocked twin's object) and
Pinocchio's C++ timer (``--only`` the contact derivatives), the processes in turns (each
sees the same loaded machine), the least of ``--runs`` processes each; prints µs and the
ratio Pinocchio / ours of each folder.

Run from a checkout: ``PYTHONPATH=$PWD python benchmarks/contact_derivative_speed.py
emit /tmp/new``.
"""
from __future__ import annotations

import json
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))
sys.path.insert(0, str(Path(__file__).resolve().parent))

from module_timing_cli import emit_and_time_parser  # noqa: E402

SET = "FL_FOOT,FR_FOOT,HL_FOOT,HR_FOOT"
URDF = "solo_description/robots/solo12.urdf"


def _robot():
    import pinocchio as pin
    from pinocchio_trees import example_robot, tree_from_pinocchio
    path = example_robot(URDF)
    model = pin.buildModelFromUrdf(str(path), pin.JointModelFreeFlyer())
    return path, model, tree_from_pinocchio(model, "solo12")[0]


def emit_module(folder: Path) -> None:
    from symdyn.symbolic.tree import derive_tree
    from tree_contact_derivative_cases import emit
    _, _, robot = _robot()
    start = time.perf_counter()
    path = emit(derive_tree(robot, contacts=SET, derivatives=True), folder, full=False)
    seconds = time.perf_counter() - start
    manifest = json.loads((path / "manifest.json").read_text())
    for name, counts in manifest["operation_counts"].items():
        print(f"{name}: {counts}")
    print(f"emission {seconds:.1f} s -> {path}")


def _derivatives_unit(path: Path, manifest: dict) -> dict:
    """The single-state C unit that holds the set's derivatives function."""
    symbol = f"{manifest['robot']}_{manifest['contact_derivative_sets'][SET]}"
    return next(unit for unit in manifest["units"]["c"]
                if symbol in unit["symbols"] and not unit["vectorised"])


def compile_units(path: Path, blocked: bool) -> None:
    """Compile the derivatives unit (and its blocked twin with ``blocked``) with the
    runtime's flags into ``path/objects``, one at a time; print each one's compiler CPU s."""
    from symdyn.runtime.compiler import find_compiler
    from symdyn.runtime.flags import code_flags, unit_flags
    manifest = json.loads((path / "manifest.json").read_text())
    compiler = find_compiler()
    flags = code_flags(compiler)
    unit = _derivatives_unit(path, manifest)
    units = [unit] + ([{"file": unit["file"].replace(".c", "_blocked.c"), "vectorised": True}]
                      if blocked else [])
    (path / "objects").mkdir(exist_ok=True)
    for unit in units:
        before = resource.getrusage(resource.RUSAGE_CHILDREN)
        subprocess.run([compiler, *unit_flags(flags, unit["vectorised"], True, compiler), "-std=c99",
                        "-I", str(path), "-c", str(path / unit["file"]), "-o",
                        str(path / "objects" / unit["file"].replace(".c", ".o"))], check=True)
        after = resource.getrusage(resource.RUSAGE_CHILDREN)
        cpu = after.ru_utime + after.ru_stime - before.ru_utime - before.ru_stime
        print(f"compile {unit['file']}: {cpu:.1f} CPU s", flush=True)


def _timer(path: Path, state, iterations: int, work: Path, batch: int) -> list:
    """The C timer of the set's derivatives function alone (single calls, and blocked
    batches of ``batch`` states where the blocked twin's object is there), linked with the
    objects :func:`compile_units` made; its command line."""
    from symdyn.bench.timer_build import TIMERS, c_compiler, timer_flags
    from symdyn.codegen.backends import BACKENDS
    from symdyn.bench.tree import timed_calls
    manifest = json.loads((path / "manifest.json").read_text())
    function = manifest["contact_derivative_sets"][SET]
    text = timed_calls(manifest, state, 7, (function,))
    obj = path / "objects" / _derivatives_unit(path, manifest)["file"].replace(".c", ".o")
    objects = [str(obj)]
    twin = obj.with_name(obj.name.replace(".o", "_blocked.o"))
    if twin.exists():
        objects.append(str(twin))
    calls = work / "calls.h"
    calls.write_text("\n".join(line for line in text.splitlines()
                               if twin.exists() or not line.startswith("TIME_BLOCKED"))
                     + "\n")
    header = BACKENDS["c"].header_name(manifest["robot"])
    program = work / "timer"
    subprocess.run([c_compiler(), *timer_flags(), "-std=c99", f'-DROBOT_HEADER="{header}"',
                    f'-DTIMED_CALLS="{calls}"', f"-DBATCH={batch}", "-I", str(path), "-I",
                    str(TIMERS), str(TIMERS / "tree_c_timer.c"), *objects, "-lm", "-o",
                    str(program)], check=True)
    return [str(program), str(iterations)]


def time_modules(folders, runs: int, iterations: int, batch: int = 256) -> None:
    from symdyn.bench.pinocchio_timer import state_pattern
    from symdyn.bench.timer_build import best_of_runs
    from symdyn.bench.tree import pinocchio_tree_command
    _, model, _ = _robot()
    state = state_pattern(model)
    with tempfile.TemporaryDirectory(prefix="symdyn-cds-") as work:
        commands = {}
        for index, folder in enumerate(folders):
            place = Path(work) / f"m{index}"
            place.mkdir()
            commands[str(folder)] = _timer(Path(folder), state, iterations, place, batch)
            key = json.loads((Path(folder) / "manifest.json").read_text())[
                "contact_derivative_sets"][SET]
        commands["pinocchio"] = pinocchio_tree_command(
            model, (), iterations, 7, Path(work),
            ("--only", key, "--contact-derivatives", key, SET))
        best = best_of_runs(commands, runs)
    theirs = best["pinocchio"][key]
    print(f"pinocchio {theirs * 1e6:.2f} us")
    for folder in folders:
        ours = best[str(folder)][key]
        print(f"{folder}: {ours * 1e6:.2f} us, ratio {theirs / ours:.2f}")
        blocked = best[str(folder)].get(key + "_blocked")
        if blocked:
            print(f"{folder} blocked ({batch} states): {blocked * 1e6:.2f} us per state, "
                  f"ratio {theirs / blocked:.2f}, {ours / blocked:.2f} x one call")


def main(argv=None):
    parser, commands = emit_and_time_parser(__doc__)
    compiling = commands.add_parser("compile")
    compiling.add_argument("folder", type=Path, help="the emitted module (its solo12/)")
    compiling.add_argument("--blocked", action="store_true")
    options = parser.parse_args(argv)
    if options.command == "emit":
        emit_module(options.folder)
    elif options.command == "compile":
        compile_units(options.folder, options.blocked)
    else:
        time_modules(options.folders, options.runs, options.iterations, options.batch)


if __name__ == "__main__":
    main()
