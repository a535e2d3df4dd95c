"""A tree's generated functions against Pinocchio, side by side in one run, both from
compiled code: the generated C called from C (``timers/tree_c_timer.c``, single states and
blocked batches per state) and Pinocchio's C++ algorithms built against the ``pin`` wheel
(``timers/pinocchio_tree_timer.cpp``) on the model Pinocchio's own URDF parser builds
(handed over as a text file of its joints and frames, checked by rnea at the timed state),
at the same state (q = integrate(neutral, step), one pattern on both sides).  Both timers
are compiled with the same flags, the runtime's (:mod:`.timer_build`), and time with the
same loop (``timers/timing.h``).

Each generated function the module has is set beside the Pinocchio call that computes the
same thing (:data:`COUNTERPARTS`: contact sets, the centroidal map and the derivatives
included where a module has them); a ratio above 1 means the generated code is faster.
Times are the best of three runs of each timer in separate processes, the two timers run in
turns (the machine may be shared); no test asserts them.
"""
from __future__ import annotations

import json
import tempfile
import time
from pathlib import Path

import numpy as np

from ..codegen.backends import BACKENDS
from ..errors import SymdynError
from ..runtime.manifest import read_manifest
from .manipulator import machine_description
from ..runtime.flags import STRAIGHT_LINE_LEVEL
from .pinocchio_timer import (CONTACT_OPTIONS, build_timer, checked, cpp_flags, model_text,
                              refuse_jointless, state_pattern, unavailable_reason)
from .timer_build import best_of_runs, build_c_timer, timer_flags

#: One row per generated function and the Pinocchio call that computes the same thing:
#: (generated function, the C++ timer's key, Pinocchio's call, the timer options it needs).
#: A function ending in ``*`` is a family (one row per function of the module whose name
#: starts so, keyed by that name: the contact sets); a row whose function the module lacks
#: is skipped and named in the report (``skipped``), so that functions added to the tree
#: table later (the derivatives) are timed as soon as a module has them.
COUNTERPARTS = (
    ("tau", "tau", "rnea", ()), ("M", "M", "crba", ()), ("fd", "fd", "aba", ()),
    ("h", "h", "nonLinearEffects", ()), ("g", "g", "computeGeneralizedGravity", ()),
    ("fk", "fk", "framesForwardKinematics (all frames)", ()),
    ("jacobian_local", "jacobian_local", "computeJointJacobians + getFrameJacobian (LOCAL)",
     ()),
    ("jacobian_local", "computeFrameJacobian", "computeFrameJacobian per frame (LOCAL)", ()),
    ("jacobian_world", "jacobian_world",
     "computeJointJacobians + getFrameJacobian (LOCAL_WORLD_ALIGNED)", ()),
    ("drift_local", "drift_local",
     "forwardKinematics(q, v, 0) + getFrameClassicalAcceleration (LOCAL)", ()),
    ("drift_world", "drift_world",
     "forwardKinematics(q, v, 0) + getFrameClassicalAcceleration (LOCAL_WORLD_ALIGNED)", ()),
    ("com", "com", "centerOfMass", ()),
    ("com_jacobian", "com_jacobian", "jacobianCenterOfMass", ()),
    ("centroidal_map", "centroidal_map", "computeCentroidalMap", ("--time", "centroidal_map")),
    ("dtau", "dtau", "computeRNEADerivatives (dtau_dq, dtau_dv)", ("--time", "dtau")),
    ("dfd", "dfd", "computeABADerivatives (ddq_dq, ddq_dv, Minv)", ("--time", "dfd")),
    ("contact_dynamics_derivatives_*", "*",
     "constraintDynamics + computeConstraintDynamicsDerivatives (LOCAL, mu = 0)",
     ("--contact-derivatives",)),
    ("contact_dynamics_*", "*",
     "constraintDynamics (LOCAL, mu = 0; initConstraintDynamics once)", ("--contact",)),
    ("impulse_dynamics_*", "*", "impulseDynamics (LOCAL, restitution 0, mu = 0)",
     ("--impulse",)))
#: The rows of a module without contact sets or derivatives: the first pairs of
#: :data:`COUNTERPARTS` as (generated function, key, Pinocchio's call).
PAIRS = tuple(row[:3] for row in COUNTERPARTS if not row[3])
#: Processes of each timer, in turns (best of them all).  Each timed run of a process is
#: short (about a millisecond): on a shared machine a run the scheduler interrupts counts
#: the other processes' time too, and only the best of many short runs is free of that
#: (measured under load 20 on 2 cores: runs of 100 000 calls read tau 5x slower).
RUNS = 9


def pinocchio_tree_model(urdf, floating: bool):
    """Pinocchio's model of a URDF: ``buildModelFromUrdf(path, JointModelFreeFlyer())`` on
    a floating base, the fixed-base model otherwise."""
    import pinocchio
    path = str(urdf)
    if floating:
        return pinocchio.buildModelFromUrdf(path, pinocchio.JointModelFreeFlyer())
    return pinocchio.buildModelFromUrdf(path)


def module_rows(manifest) -> tuple:
    """``(rows, skipped)``: the rows of :data:`COUNTERPARTS` a generated module has, each
    ``(function, key, call, options)`` (a family expanded into its functions, the options
    completed with the function's name and its contact set's text), and the functions of
    :data:`COUNTERPARTS` it lacks.  Without a module: the rows of :data:`PAIRS`."""
    if manifest is None:
        return [(*pair, ()) for pair in PAIRS], []
    functions = manifest["functions"]
    rows, skipped = [], []
    for function, key, call, options in COUNTERPARTS:
        if not function.endswith("*"):
            if function in functions:
                rows.append((function, key, call, options))
            else:
                skipped.append(function)
            continue
        members = sorted(name for name in functions if name.startswith(function[:-1])
                         and not any(name.startswith(other[:-1]) for other, *_ in COUNTERPARTS
                                     if len(other) > len(function) and other.endswith("*")))
        if not members:
            skipped.append(function)
        for name in members:
            text = _contact_set_text(manifest, name)
            if text is None:
                skipped.append(f"{name} (its contact set is not in the manifest)")
            else:
                rows.append((name, name, call, (*options, name, text)))
    return rows, skipped


def _contact_set_text(manifest: dict, name: str):
    """The text of the contact set of ``contact_dynamics_<set>``,
    ``impulse_dynamics_<set>`` or ``contact_dynamics_derivatives_<set>`` (the manifest's
    ``contact_sets``, ``impulse_sets`` or ``contact_derivative_sets``: text -> function),
    or None."""
    for key in ("contact_sets", "impulse_sets", "contact_derivative_sets"):
        for text, function in (manifest.get(key) or {}).items():
            if function == name:
                return text
    return None


def pinocchio_tree_command(model, frames, iterations: int, first: int, work: Path,
                           options=()) -> list:
    """The C++ timer's command line on ``model`` (written into ``work``,
    :func:`.pinocchio_timer.model_text`) with the named ``frames`` and the timer's ``options``
    (``--time KEY``, ``--contact NAME SET``, ``--impulse NAME SET``,
    ``--contact-derivatives NAME SET``); the timer is built
    once and cached (without the contact algorithms where no option times a contact
    set)."""
    executable = build_timer(contacts=any(word in CONTACT_OPTIONS for word in options))
    missing = [frame for frame in frames if not model.existFrame(frame)]
    if missing:
        raise SymdynError(f"Pinocchio's model has no frame {', '.join(missing)}")
    path = Path(work) / "model.txt"
    path.write_text(model_text(model))
    return [str(executable), str(path), str(iterations), str(first), *options, *frames]


def time_pinocchio_tree(model, frames, iterations: int, first: int, options=()) -> dict:
    """Seconds per call of the C++ timer's keys (:data:`COUNTERPARTS`) on ``model`` with the
    named ``frames``; best of three processes."""
    with tempfile.TemporaryDirectory(prefix="symdyn-pinocchio-") as work:
        command = pinocchio_tree_command(model, frames, iterations, first, Path(work),
                                         options)
        timings = best_of_runs({"pinocchio": command})["pinocchio"]
    checked(timings, model)
    return timings


def _c_array(name: str, values) -> str:
    return (f"static const double {name}[] = {{" + ", ".join(repr(float(x)) for x in values)
            + "};")


#: The C timer's variables of each input name: (single state, blocked batch).
TIMER_ARGUMENTS = {"q": ("q", "Q"), "v": ("v", "V"), "a": ("a", "A"), "tau": ("tau", "TAU")}


def timable(manifest: dict, functions) -> list:
    """The ``functions`` the manifest has whose inputs the C timer has
    (:data:`TIMER_ARGUMENTS`)."""
    table = manifest["functions"]
    return [f for f in functions if f in table
            and all(i in TIMER_ARGUMENTS for i in table[f]["inputs"])]


def timed_calls(manifest: dict, state: tuple, first: int, functions) -> str:
    """The timer's ``calls.h``: the state and one single and one blocked call of each of
    ``functions`` the manifest has (those with inputs the timer lacks left out)."""
    name = manifest["robot"]
    table = manifest["functions"]
    functions = timable(manifest, functions)
    sizes = [int(np.prod(table[f]["shape"])) for f in functions]
    q, v, a, tau = state
    lines = ["/* Written by symdyn bench (symdyn/bench/tree.py): do not edit. */",
             "#ifdef TIMED_STATE", f"#define NQ {len(q)}", f"#define NV {len(v)}",
             f"#define FIRST {first}", f"#define OUT_SIZE {max(sizes + [1])}",
             _c_array("Q0", q), _c_array("V0", v), _c_array("A0", a), _c_array("TAU0", tau),
             "#else"]
    for function in functions:
        inputs = table[function]["inputs"]
        single = ", ".join([TIMER_ARGUMENTS[i][0] for i in inputs] + ["out"])
        blocked = ", ".join(["BATCH"] + [TIMER_ARGUMENTS[i][1] for i in inputs] + ["OUT"])
        lines.append(f'TIME("{function}", {name}_{function}({single}))')
        lines.append(f'TIME_BLOCKED("{function}_blocked", {name}_{function}_blocked({blocked}))')
    lines.append("#endif")
    return "\n".join(lines) + "\n"


def generated_tree_command(folder: Path, state: tuple, first: int, functions,
                           iterations: int, batch: int, work: Path) -> list:
    """Compile the C timer (into ``work``) of the generated functions of ``folder``, the
    module's units with the runtime's flags (:func:`.timer_build.build_c_timer`), and
    return its command line."""
    manifest = read_manifest(folder)
    name = manifest["robot"]
    header = folder / BACKENDS["c"].header_name(name)
    declared = header.read_text()
    text = timed_calls(manifest, state, first, functions)
    text = "\n".join(line for line in text.splitlines()       # calls without blocked entries
                     if not line.startswith("TIME_BLOCKED")
                     or line.split(", ", 1)[1].split("(")[0] in declared) + "\n"
    calls = Path(work) / "calls.h"
    calls.write_text(text)
    program = build_c_timer("tree_c_timer.c", folder, [f'-DROBOT_HEADER="{header.name}"',
                                                       f'-DTIMED_CALLS="{calls}"',
                                                       f"-DBATCH={batch}"], Path(work))
    return [str(program), str(iterations)]


def time_generated_tree(folder: Path, state: tuple, first: int, functions, iterations: int,
                        batch: int) -> dict:
    """Seconds per call (``f``) and per state of a blocked call (``f_blocked``) of the
    generated C functions, called from C; best of three processes."""
    with tempfile.TemporaryDirectory(prefix="symdyn-bench-") as work:
        command = generated_tree_command(Path(folder), state, first, functions, iterations,
                                         batch, Path(work))
        return best_of_runs({"symdyn": command})["symdyn"]


def run_tree_benchmark(urdf, floating: bool, folder=None, frames=None, quick: bool = False,
                       batch: int = 256, iterations: int | None = None) -> dict:
    """Pinocchio's C++ algorithms on the URDF's model and, given ``folder`` (a tree's
    generated module), its functions called from C, side by side, both compiled with the
    same flags (:func:`.timer_build.timer_flags`, the runtime's).

    Parameters
    ----------
    urdf : path
    floating : bool
        A free flyer at the root.
    folder : path, optional
        The generated module (its manifest names the Jacobian frames and contact sets).
    frames : sequence of str, optional
        The Jacobian and drift frames (default: the manifest's ``jacobian_frames``).
    quick : bool
        Few iterations (a smoke run).
    batch : int
        States per blocked call.
    iterations : int, optional
        Calls per timed run (default 2000 when ``quick``, else 2e6 / nv).
    """
    reason = unavailable_reason()
    if reason is not None:
        raise SymdynError(f"the Pinocchio C++ timer cannot be built: {reason}")
    model = pinocchio_tree_model(urdf, floating)
    refuse_jointless(model, urdf)
    manifest = read_manifest(Path(folder)) if folder is not None else None
    if frames is None:
        frames = tuple(manifest.get("jacobian_frames", ())) if manifest else ()
    if iterations is None:        # short runs, many processes: see :data:`RUNS`
        iterations = 2000 if quick else max(512, 20_000 // model.nv)
    first = 7 if floating else 0
    rows, skipped = module_rows(manifest)
    report = {"urdf": str(urdf), "floating": floating, "nq": model.nq, "nv": model.nv,
              "bodies": model.nbodies - 1, "frames": list(frames), "batch": batch,
              "quick": quick, "machine": machine_description(), "flags": list(timer_flags()),
              "cpp_flags": list(cpp_flags()), "skipped": skipped, "iterations": iterations}
    if manifest is not None and (manifest.get("nq"), manifest.get("nv")) != (model.nq,
                                                                             model.nv):
        raise SymdynError(f"the module's nq, nv = {manifest.get('nq')}, {manifest.get('nv')}"
                          f" differ from Pinocchio's {model.nq}, {model.nv}")
    options = [word for row in rows for word in row[3]]
    start = time.perf_counter()
    with tempfile.TemporaryDirectory(prefix="symdyn-bench-") as work:
        commands = {}
        if manifest is not None:
            report["robot"] = manifest["robot"]
            functions = tuple(dict.fromkeys(row[0] for row in rows))
            untimable = sorted(set(functions) - set(timable(manifest, functions)))
            report["skipped"] += [f"{f} (inputs the C timer lacks)" for f in untimable]
            commands["symdyn_c"] = generated_tree_command(
                Path(folder), state_pattern(model), first, functions, iterations, batch,
                Path(work))
        commands["pinocchio_cpp"] = pinocchio_tree_command(model, frames, iterations, first,
                                                           Path(work), options)
        report.update(best_of_runs(commands, 3 if quick else RUNS))
    checked(report["pinocchio_cpp"], model)
    report["timing_seconds"] = time.perf_counter() - start
    report["rows"] = _rows(report, rows)
    return report


def _rows(report: dict, rows) -> list:
    """One row per pair of ``rows``: µs of Pinocchio, of the generated single call and per
    state of its blocked call, and the ratios."""
    ours = report.get("symdyn_c", {})
    table = []
    for function, key, algorithm, _ in rows:
        theirs = report["pinocchio_cpp"].get(key)
        row = {"function": function, "pinocchio": algorithm, "pinocchio_us": _us(theirs),
               "c_us": _us(ours.get(function)), "blocked_us": _us(ours.get(f"{function}_blocked"))}
        if theirs is not None and function in ours:
            row["ratio"] = theirs / ours[function]
        if theirs is not None and f"{function}_blocked" in ours:
            row["blocked_ratio"] = theirs / ours[f"{function}_blocked"]
        table.append(row)
    return table


def _us(seconds):
    return None if seconds is None else seconds * 1e6


def _short(function: str, width: int = 15) -> str:
    """A function's name cut to ``width`` characters (a contact set's names are long)."""
    return function if len(function) <= width else function[:width - 3] + "..."


def format_tree_report(report: dict) -> str:
    """The table of a :func:`run_tree_benchmark` report (µs per call / per state)."""
    machine = report["machine"]
    title = report.get("robot", Path(report["urdf"]).stem)
    lines = [f"symdyn bench {title}: nq = {report['nq']}, nv = {report['nv']}, "
             f"{report['bodies']} bodies, {'floating' if report['floating'] else 'fixed'} "
             f"base{' (quick)' if report['quick'] else ''}",
             f"machine: {machine['cpu']}, {machine['cores']} cores; "
             + ", ".join(f"{k} {v}" for k, v in machine["versions"].items()),
             f"flags: symdyn C {' '.join(report['flags'])}; Pinocchio's C++ timer "
             f"{' '.join(report['cpp_flags'])}",
             f"frames (Jacobians, drifts): {', '.join(report['frames']) or 'none'}", "",
             f"{'us/call':<16s}{'symdyn C':>10s}{'blocked':>10s}{'Pinocchio':>11s}"
             f"{'ratio':>8s}{'blocked':>9s}  Pinocchio's call"]

    def cell(value, width, digits=3):
        return f"{value:{width}.{digits}f}" if value is not None else f"{'-':>{width}s}"

    for row in report["rows"]:
        ratio = f"{row['ratio']:7.1f}x" if "ratio" in row else f"{'-':>8s}"
        blocked = f"{row['blocked_ratio']:8.1f}x" if "blocked_ratio" in row else f"{'-':>9s}"
        lines.append(f"{_short(row['function']):<16s}{cell(row['c_us'], 10)}"
                     f"{cell(row['blocked_us'], 10)}{cell(row['pinocchio_us'], 11)}{ratio}"
                     f"{blocked}  {row['pinocchio']}")
    lines.append("")
    lines.append("symdyn C: one state, the generated C called from C; blocked: per state of "
                 f"a blocked call of {report['batch']} states; ratio = Pinocchio / symdyn "
                 "(above 1: symdyn faster).")
    lines.append("Both timers compiled with the runtime's flags "
                 "(symdyn.runtime.flags.code_flags; the generated straight-line units at "
                 f"{STRAIGHT_LINE_LEVEL} as symdyn.runtime.load compiles them); the C++ "
                 "timer without -march=native: Pinocchio's algorithms are the pin wheel's "
                 "prebuilt library for the generic CPU, whose Eigen ABI it must share.")
    contact_rows = [row["function"] for row in report["rows"]
                    if "_dynamics_" in row["function"] and len(row["function"]) > 15]
    if contact_rows:
        lines.append("contact sets: " + ", ".join(contact_rows))
    if report.get("skipped"):
        lines.append("not timed (not in the module): "
                     + ", ".join(report["skipped"]))
    if "symdyn_c" not in report:
        lines.append("symdyn side not timed: no generated module of this tree.")
    return "\n".join(lines)


def tree_report_json(report: dict) -> str:
    return json.dumps(report, indent=1, sort_keys=True)


__all__ = ["COUNTERPARTS", "PAIRS", "format_tree_report", "generated_tree_command",
           "module_rows", "pinocchio_tree_command", "pinocchio_tree_model",
           "run_tree_benchmark", "state_pattern", "timable", "timed_calls",
           "time_generated_tree", "time_pinocchio_tree", "tree_report_json"]
