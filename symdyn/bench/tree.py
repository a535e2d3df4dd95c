"""A tree's generated functions against Pinocchio, side by side in one run, both from
compiled code: the generated C called from C (``timers/tree_c_timer.c``, single states and
blocked batches per state) and Pinocchio's C++ algorithms built against the ``pin`` wheel
(``timers/pinocchio_tree_timer.cpp``) on the model Pinocchio's own URDF parser builds, at
the same state (q = integrate(neutral, step), one pattern on both sides).

Each generated function is set beside the Pinocchio call that computes the same thing
(:data:`PAIRS`); a ratio above 1 means the generated code is faster.  Times are the best
of three runs of each timer in separate processes, the two timers run in turns (the
machine may be shared); no test asserts them.
"""
from __future__ import annotations

import json
import os
import shutil
import subprocess
import tempfile
import time
from pathlib import Path

import numpy as np

from ..errors import SymdynError
from ..runtime.manifest import read_manifest
from .manipulator import machine_description
from .pinocchio_timer import TREE_TIMER, build_timer, unavailable_reason

C_TIMER = Path(__file__).resolve().parent / "timers" / "tree_c_timer.c"
#: (generated function, what Pinocchio computes it with: the timer's key, its description)
PAIRS = (("tau", "tau", "rnea"), ("M", "M", "crba"), ("fd", "fd", "aba"),
         ("h", "h", "nonLinearEffects"), ("g", "g", "computeGeneralizedGravity"),
         ("fk", "fk", "framesForwardKinematics (all frames)"),
         ("jacobian_local", "jacobian_local",
          "computeJointJacobians + getFrameJacobian (LOCAL)"),
         ("jacobian_local", "computeFrameJacobian", "computeFrameJacobian per frame (LOCAL)"),
         ("jacobian_world", "jacobian_world",
          "computeJointJacobians + getFrameJacobian (LOCAL_WORLD_ALIGNED)"),
         ("drift_local", "drift_local",
          "forwardKinematics(q, v, 0) + getFrameClassicalAcceleration (LOCAL)"),
         ("drift_world", "drift_world",
          "forwardKinematics(q, v, 0) + getFrameClassicalAcceleration (LOCAL_WORLD_ALIGNED)"),
         ("com", "com", "centerOfMass"), ("com_jacobian", "com_jacobian",
                                           "jacobianCenterOfMass"))
#: The timer libraries of the wheel the tree timer links with.
TREE_TIMER_LIBRARIES = ("pinocchio_default", "boost_serialization")


def pinocchio_tree_model(urdf, floating: bool):
    """Pinocchio's model of a URDF: ``buildModelFromUrdf(path, JointModelFreeFlyer())`` on
    a floating base, the fixed-base model otherwise."""
    import pinocchio
    path = str(urdf)
    if floating:
        return pinocchio.buildModelFromUrdf(path, pinocchio.JointModelFreeFlyer())
    return pinocchio.buildModelFromUrdf(path)


def state_pattern(model) -> tuple:
    """The timed state (the C++ timer computes the same one): ``q = integrate(neutral,
    0.1 (i mod 7 + 1))``, ``v_i = 0.2 - 0.05 (i mod 9)``, ``a_i = 0.3``, ``tau_i = 0.3``."""
    import pinocchio
    index = np.arange(model.nv)
    step = 0.1 * (index % 7 + 1)
    q = pinocchio.integrate(model, pinocchio.neutral(model), step)
    v = 0.2 - 0.05 * (index % 9)
    return np.asarray(q), v, np.full(model.nv, 0.3), np.full(model.nv, 0.3)


def pinocchio_tree_command(model, frames, iterations: int, first: int, work: Path) -> list:
    """The C++ timer's command line on ``model`` (written into ``work`` as Pinocchio's
    text archive) with the named ``frames``; the timer is built once and cached."""
    executable = build_timer(TREE_TIMER, TREE_TIMER_LIBRARIES)
    missing = [frame for frame in frames if not model.existFrame(frame)]
    if missing:
        raise SymdynError(f"Pinocchio's model has no frame {', '.join(missing)}")
    path = Path(work) / "model.txt"
    model.saveToText(str(path))
    return [str(executable), str(path), str(iterations), str(first), *frames]


def time_pinocchio_tree(model, frames, iterations: int, first: int) -> dict:
    """Seconds per call of the C++ timer's keys (:data:`PAIRS`) on ``model`` with the
    named ``frames``; best of three processes."""
    with tempfile.TemporaryDirectory(prefix="symdyn-pinocchio-") as work:
        command = pinocchio_tree_command(model, frames, iterations, first, Path(work))
        return _best_of_runs({"pinocchio": command})["pinocchio"]


def _best_of_runs(commands: dict, runs: int = 3) -> dict:
    """``{name: {key: seconds}}``: the best of ``runs`` processes of each command (which
    prints "key ns" lines), the commands run in turns so that each sees the same (shared,
    noisy) machine."""
    best = {name: {} for name in commands}
    for _ in range(runs):
        for name, command in commands.items():
            output = subprocess.run(command, check=True, capture_output=True, text=True,
                                    timeout=1200).stdout
            for line in output.splitlines():
                key, value = line.split()[0], float(line.split()[1]) * 1e-9
                best[name][key] = min(best[name].get(key, value), value)
    return best


def _c_array(name: str, values) -> str:
    return (f"static const double {name}[] = {{" + ", ".join(repr(float(x)) for x in values)
            + "};")


def timed_calls(manifest: dict, state: tuple, first: int, functions) -> str:
    """The timer's ``calls.h``: the state and one single and one blocked call of each of
    ``functions`` the manifest has."""
    name = manifest["robot"]
    table = manifest["functions"]
    arguments = {"q": ("q", "Q"), "v": ("v", "V"), "a": ("a", "A"), "tau": ("tau", "TAU")}
    sizes = [int(np.prod(table[f]["shape"])) for f in functions if f in table]
    q, v, a, tau = state
    lines = ["/* Written by symdyn bench (symdyn/bench/tree.py): do not edit. */",
             "#ifdef TIMED_STATE", f"#define NQ {len(q)}", f"#define NV {len(v)}",
             f"#define FIRST {first}", f"#define OUT_SIZE {max(sizes + [1])}",
             _c_array("Q0", q), _c_array("V0", v), _c_array("A0", a), _c_array("TAU0", tau),
             "#else"]
    for function in functions:
        spec = table.get(function)
        if spec is None:
            continue
        if any(i not in arguments for i in spec["inputs"]):
            raise SymdynError(f"{function}: unknown inputs {spec['inputs']} in the manifest")
        single = ", ".join([arguments[i][0] for i in spec["inputs"]] + ["out"])
        blocked = ", ".join(["BATCH"] + [arguments[i][1] for i in spec["inputs"]] + ["OUT"])
        lines.append(f'TIME("{function}", {name}_{function}({single}))')
        lines.append(f'TIME_BLOCKED("{function}_blocked", {name}_{function}_blocked({blocked}))')
    lines.append("#endif")
    return "\n".join(lines) + "\n"


def generated_tree_command(folder: Path, state: tuple, first: int, functions,
                           iterations: int, batch: int, work: Path) -> list:
    """Compile the C timer (into ``work``) of the generated functions of ``folder`` and
    return its command line."""
    manifest = read_manifest(folder)
    name = manifest["robot"]
    compiler = shutil.which(os.environ.get("CC", "cc"))
    if compiler is None:
        raise SymdynError("no C compiler (set CC)")
    header = folder / f"{name}_dynamics.h"
    declared = header.read_text()
    text = timed_calls(manifest, state, first, functions)
    text = "\n".join(line for line in text.splitlines()       # calls without blocked entries
                     if not line.startswith("TIME_BLOCKED")
                     or line.split(", ", 1)[1].split("(")[0] in declared) + "\n"
    calls = Path(work) / "calls.h"
    calls.write_text(text)
    program = Path(work) / "tree_c_timer"
    command = [compiler, "-O3", "-std=c99", f'-DROBOT_HEADER="{header.name}"',
               f'-DTIMED_CALLS="{calls}"', f"-DBATCH={batch}", "-I", str(folder), str(C_TIMER),
               str(folder / f"{name}_dynamics.c"), "-lm", "-o", str(program)]
    result = subprocess.run(command, capture_output=True, text=True, timeout=1800)
    if result.returncode != 0:
        raise SymdynError("compiling the C timer failed:\n" + result.stderr[-2000:])
    return [str(program), str(iterations)]


def time_generated_tree(folder: Path, state: tuple, first: int, functions, iterations: int,
                        batch: int) -> dict:
    """Seconds per call (``f``) and per state of a blocked call (``f_blocked``) of the
    generated C functions, called from C; best of three processes."""
    with tempfile.TemporaryDirectory(prefix="symdyn-bench-") as work:
        command = generated_tree_command(Path(folder), state, first, functions, iterations,
                                         batch, Path(work))
        return _best_of_runs({"symdyn": command})["symdyn"]


def run_tree_benchmark(urdf, floating: bool, folder=None, frames=None, quick: bool = False,
                       batch: int = 256) -> dict:
    """Pinocchio's C++ algorithms on the URDF's model and, given ``folder`` (a tree's
    generated module), its functions called from C, side by side.

    Parameters
    ----------
    urdf : path
    floating : bool
        A free flyer at the root.
    folder : path, optional
        The generated module (its manifest names the Jacobian frames).
    frames : sequence of str, optional
        The Jacobian and drift frames (default: the manifest's ``jacobian_frames``).
    quick : bool
        Few iterations (a smoke run).
    batch : int
        States per blocked call.
    """
    reason = unavailable_reason()
    if reason is not None:
        raise SymdynError(f"the Pinocchio C++ timer cannot be built: {reason}")
    model = pinocchio_tree_model(urdf, floating)
    manifest = read_manifest(Path(folder)) if folder is not None else None
    if frames is None:
        frames = tuple(manifest.get("jacobian_frames", ())) if manifest else ()
    iterations = 2000 if quick else 100_000
    first = 7 if floating else 0
    report = {"urdf": str(urdf), "floating": floating, "nq": model.nq, "nv": model.nv,
              "bodies": model.nbodies - 1, "frames": list(frames), "batch": batch,
              "quick": quick, "machine": machine_description()}
    if manifest is not None and (manifest.get("nq"), manifest.get("nv")) != (model.nq,
                                                                             model.nv):
        raise SymdynError(f"the module's nq, nv = {manifest.get('nq')}, {manifest.get('nv')}"
                          f" differ from Pinocchio's {model.nq}, {model.nv}")
    start = time.perf_counter()
    with tempfile.TemporaryDirectory(prefix="symdyn-bench-") as work:
        commands = {"pinocchio_cpp": pinocchio_tree_command(model, frames, iterations, first,
                                                            Path(work))}
        if manifest is not None:
            report["robot"] = manifest["robot"]
            functions = tuple(dict.fromkeys(pair[0] for pair in PAIRS))
            commands["symdyn_c"] = generated_tree_command(
                Path(folder), state_pattern(model), first, functions, iterations, batch,
                Path(work))
        report.update(_best_of_runs(commands))
    report["timing_seconds"] = time.perf_counter() - start
    report["rows"] = _rows(report)
    return report


def _rows(report: dict) -> list:
    """One row per pair of :data:`PAIRS`: µs of Pinocchio, of the generated single call
    and per state of its blocked call, and the ratios."""
    ours = report.get("symdyn_c", {})
    rows = []
    for function, key, algorithm in PAIRS:
        theirs = report["pinocchio_cpp"].get(key)
        row = {"function": function, "pinocchio": algorithm, "pinocchio_us": _us(theirs),
               "c_us": _us(ours.get(function)), "blocked_us": _us(ours.get(f"{function}_blocked"))}
        if theirs is not None and function in ours:
            row["ratio"] = theirs / ours[function]
        if theirs is not None and f"{function}_blocked" in ours:
            row["blocked_ratio"] = theirs / ours[f"{function}_blocked"]
        rows.append(row)
    return rows


def _us(seconds):
    return None if seconds is None else seconds * 1e6


def format_tree_report(report: dict) -> str:
    """The table of a :func:`run_tree_benchmark` report (µs per call / per state)."""
    machine = report["machine"]
    title = report.get("robot", Path(report["urdf"]).stem)
    lines = [f"symdyn bench {title}: nq = {report['nq']}, nv = {report['nv']}, "
             f"{report['bodies']} bodies, {'floating' if report['floating'] else 'fixed'} "
             f"base{' (quick)' if report['quick'] else ''}",
             f"machine: {machine['cpu']}, {machine['cores']} cores; "
             + ", ".join(f"{k} {v}" for k, v in machine["versions"].items()),
             f"frames (Jacobians, drifts): {', '.join(report['frames']) or 'none'}", "",
             f"{'us/call':<16s}{'symdyn C':>10s}{'blocked':>10s}{'Pinocchio':>11s}"
             f"{'ratio':>8s}{'blocked':>9s}  Pinocchio's call"]

    def cell(value, width, digits=3):
        return f"{value:{width}.{digits}f}" if value is not None else f"{'-':>{width}s}"

    for row in report["rows"]:
        ratio = f"{row['ratio']:7.1f}x" if "ratio" in row else f"{'-':>8s}"
        blocked = f"{row['blocked_ratio']:8.1f}x" if "blocked_ratio" in row else f"{'-':>9s}"
        lines.append(f"{row['function']:<16s}{cell(row['c_us'], 10)}{cell(row['blocked_us'], 10)}"
                     f"{cell(row['pinocchio_us'], 11)}{ratio}{blocked}  {row['pinocchio']}")
    lines.append("")
    lines.append("symdyn C: one state, the generated C called from C; blocked: per state of "
                 f"a blocked call of {report['batch']} states; ratio = Pinocchio / symdyn "
                 "(above 1: symdyn faster).  Pinocchio: C++ against the pin wheel, -O3.")
    if "symdyn_c" not in report:
        lines.append("symdyn side not timed: no generated module of this tree.")
    return "\n".join(lines)


def tree_report_json(report: dict) -> str:
    return json.dumps(report, indent=1, sort_keys=True)


__all__ = ["PAIRS", "format_tree_report", "generated_tree_command", "pinocchio_tree_command",
           "pinocchio_tree_model", "run_tree_benchmark", "state_pattern", "timed_calls",
           "time_generated_tree", "time_pinocchio_tree", "tree_report_json"]
