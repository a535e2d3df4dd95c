"""Benchmarks, side by side in one run: derivation stages, generated C and numba code (single
calls from Python through the compiled extension and through ctypes / numba dispatchers,
blocked batches, and C called from C), the numeric RNEA (numpy and numba), Pinocchio (if
installed) from Python and C++, for the dynamics and their derivatives (dtau against
Pinocchio's computeRNEADerivatives, dfd against computeABADerivatives), batches over two
threads and the batched simulation (:mod:`.scaling`).  Reports ratios, the machine,
versions and operation counts.

Timings are the best of several repeats (the machine may be shared); no test asserts them.
"""
from __future__ import annotations

import copy
import json
import os
import platform
import shutil
import subprocess
import tempfile
import time
from pathlib import Path

import numpy as np

from ..codegen.backends import BACKENDS
from ..codegen.emission import OptimisedModule, emit, render
from ..codegen.functions import derivative_functions, manipulator_functions
from ..errors import SymdynError
from ..io.load import load_robot
from ..numeric.pinocchio_model import pinocchio_model
from ..numeric.rnea import rnea, rnea_numpy
from ..runtime import import_numba_module, load
from ..symbolic.derivation import derive
from .pinocchio_timer import cpp_flags, time_pinocchio_cpp, unavailable_reason
from .scaling import simulation_rates, thread_scaling
from .timer_build import best_of_runs, build_c_timer

FUNCTIONS = ("tau", "M", "C", "g", "fd", "dtau", "dfd")
#: The generated function of each row, its Pinocchio algorithm (for the ratios).
ALGORITHMS = (("tau", "rnea"), ("M", "crba"), ("C", "computeCoriolisMatrix"),
              ("g", "computeGeneralizedGravity"), ("fd", "aba"),
              ("dtau", "computeRNEADerivatives"), ("dfd", "computeABADerivatives"))


def _best(function, repeats: int, number: int) -> float:
    """Best seconds per call of ``function()`` over ``repeats`` runs of ``number`` calls."""
    best = float("inf")
    for _ in range(repeats):
        start = time.perf_counter()
        for _ in range(number):
            function()
        best = min(best, (time.perf_counter() - start) / number)
    return best


def _interleaved_best(functions: dict, repeats: int, number: int) -> dict:
    """Best seconds per call of each of ``functions`` (``{key: callable}``), timed in turns
    so that each sees the same (shared, noisy) machine."""
    best = {key: float("inf") for key in functions}
    for _ in range(repeats):
        for key, function in functions.items():
            best[key] = min(best[key], _best(function, 1, number))
    return best


def machine_description() -> dict:
    cpu = platform.processor() or platform.machine()
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    versions = {}
    for module in ("numpy", "sympy", "numba"):
        try:
            versions[module] = __import__(module).__version__
        except ImportError:
            pass
    try:
        import pinocchio
        versions["pinocchio"] = pinocchio.__version__
    except ImportError:
        versions["pinocchio"] = None
    compiler = shutil.which(os.environ.get("CC", "cc"))
    if compiler:
        versions["cc"] = subprocess.run([compiler, "--version"], capture_output=True,
                                        text=True).stdout.splitlines()[0]
    return {"cpu": cpu, "cores": os.cpu_count(), "python": platform.python_version(),
            "system": platform.platform(), "versions": versions}


def _c_from_c(folder: Path, name: str, dof: int, has_params: bool, iterations: int) -> dict:
    """ns per call of the generated C functions called from C (timers/c_timer.c)."""
    if has_params or shutil.which(os.environ.get("CC", "cc")) is None:
        return {}
    header = BACKENDS["c"].header_name(name)
    with tempfile.TemporaryDirectory(prefix="symdyn-bench-") as work:
        program = build_c_timer("c_timer.c", folder, [f"-DPREFIX={name}", f"-DDOF={dof}",
                                                      f'-DROBOT_HEADER="{header}"'],
                                Path(work))
        # separate processes: the best of three runs
        return best_of_runs({"c": [str(program), str(iterations)]}, 3, scale=1.0)["c"]


def _pinocchio_calls(robot, q, dq, ddq) -> dict:
    """Pinocchio's Python calls of the functions of :data:`FUNCTIONS` (and ``model``), or
    ``{}``."""
    try:
        import pinocchio
    except ImportError:
        return {}
    model = pinocchio_model(robot, z_axes=True)
    data = model.createData()
    rnea_call, crba, coriolis = pinocchio.rnea, pinocchio.crba, pinocchio.computeCoriolisMatrix
    gravity, aba = pinocchio.computeGeneralizedGravity, pinocchio.aba
    rnea_derivatives = pinocchio.computeRNEADerivatives
    aba_derivatives = pinocchio.computeABADerivatives
    return {"tau": lambda: rnea_call(model, data, q, dq, ddq),
            "M": lambda: crba(model, data, q), "C": lambda: coriolis(model, data, q, dq),
            "g": lambda: gravity(model, data, q), "fd": lambda: aba(model, data, q, dq, ddq),
            "dtau": lambda: rnea_derivatives(model, data, q, dq, ddq),
            "dfd": lambda: aba_derivatives(model, data, q, dq, ddq),
            "model": model}


def _pinocchio_cpp(model, results: dict, iterations: int) -> dict:
    """Add Pinocchio's C++ timings to ``results`` (``pinocchio_cpp``) where the timer can be
    built; returns the report's ``pinocchio_cpp`` note."""
    reason = unavailable_reason()
    if reason is not None:
        return {"pinocchio_cpp": f"not timed: {reason}"}
    try:
        timings = time_pinocchio_cpp(model, iterations)
    except (RuntimeError, OSError, subprocess.SubprocessError) as error:
        return {"pinocchio_cpp": f"not timed: {str(error).splitlines()[0]}"}
    for function, seconds in timings.items():
        results[function]["pinocchio_cpp"] = seconds
    return {"pinocchio_cpp": "C++ timer built against the wheel's headers "
                             "(symdyn/bench/timers/pinocchio_tree_timer.cpp; most of the "
                             "algorithms are the wheel's prebuilt library), flags "
                             + " ".join(cpp_flags()) + " (the C timer's without those "
                             "that target this CPU, as the wheel's library)"}


def _restricted(optimised, names):
    """``optimised`` with only the functions ``names`` (to time their rendering apart)."""
    view = copy.copy(optimised)
    view.functions = [spec for spec in optimised.functions if spec.name in names]
    return view


def _derivation_stages(eom) -> tuple:
    """Seconds of each stage of deriving and emitting, the functions without derivatives and
    the derivatives (dtau, dfd) apart; returns (stages, optimised module)."""
    stages = {}
    start = time.perf_counter()
    base = manipulator_functions(eom, derivatives=False)
    base_table = time.perf_counter() - start
    start = time.perf_counter()
    derivatives = derivative_functions(eom, base)
    derivative_table = time.perf_counter() - start
    optimised = OptimisedModule(eom, base + derivatives)
    names = ({spec.name for spec in base}, {spec.name for spec in derivatives})
    seconds = [sum(optimised.function_seconds[name] for name in group) for group in names]
    renders = []
    for group in names:
        view = _restricted(optimised, group)
        start = time.perf_counter()
        for target in ("c", "numba"):
            render(eom, target, view)
        renders.append(time.perf_counter() - start)
    stages["common subexpressions"] = base_table + seconds[0]
    stages["render C and numba"] = renders[0]
    stages["derivatives: programs and common subexpressions"] = derivative_table + seconds[1]
    stages["derivatives: render C and numba"] = renders[1]
    return stages, optimised


class _Settings:
    """How long each part of a run takes: full, or ``quick`` (a smoke run)."""

    def __init__(self, batch: int, quick: bool, thread_states: int, simulation_states: int):
        self.quick = quick
        self.repeats, self.number = (2, 20) if quick else (7, 2000)
        self.batch = min(batch, 50) if quick else batch
        self.thread_states = min(thread_states, 2000) if quick else thread_states
        self.simulation_states = min(simulation_states, 16) if quick else simulation_states
        self.c_iterations = 2000 if quick else 200000


class _Modules:
    """One robot's module loaded four ways: C and numba through the compiled extension,
    ctypes and numba dispatchers without it, and the numba module itself (as a user's njit
    code imports it: :func:`symdyn.runtime.import_numba_module`)."""

    def __init__(self, folder: Path):
        self.c = load(folder, backend="c")
        self.c.wait_compiled()           # every unit, so that no timing includes a compile
        self.numba = load(folder, backend="numba")
        self.ctypes = load(folder, backend="c", extension=False)
        self.dispatcher = load(folder, backend="numba", extension=False)
        self.numba_module = import_numba_module(folder)

    def extension_used(self) -> dict:
        return {backend: type(dynamics.tau).__name__ == "builtin_function_or_method"
                for backend, dynamics in (("c", self.c), ("numba", self.numba))}


def _derive_and_emit(robot, folder: Path, report: dict) -> tuple:
    """Derive and emit into ``folder``, timing each stage into ``report``; returns (stages,
    the loaded modules)."""
    stages = {}
    start = time.perf_counter()
    eom = derive(robot, "lagrange")
    stages["derive (lagrange: M, C, g, tau)"] = time.perf_counter() - start
    more, optimised = _derivation_stages(eom)
    stages.update(more)
    stages["total"] = sum(stages.values())
    report["derivation_seconds"] = stages
    report["operation_counts"] = optimised.operation_counts()
    start = time.perf_counter()
    emit(eom, "all", folder.parent)
    modules = _Modules(folder)
    report["derivation_seconds"]["compile C"] = time.perf_counter() - start
    report["extension"] = modules.extension_used()
    return stages, modules


def _arguments(n: int, batch: int) -> tuple:
    """One state and a batch of ``batch`` states of each function's inputs."""
    rng = np.random.default_rng(0)
    q, dq, ddq = rng.uniform(-1, 1, (3, n))
    Q, DQ, DDQ = rng.uniform(-1, 1, (3, batch, n))
    single = {"tau": (q, dq, ddq), "M": (q,), "C": (q, dq), "g": (q,), "fd": (q, dq, ddq),
              "dtau": (q, dq, ddq), "dfd": (q, dq, ddq)}
    many = {"tau": (Q, DQ, DDQ), "M": (Q,), "C": (Q, DQ), "g": (Q,), "fd": (Q, DQ, DDQ),
            "dtau": (Q, DQ, DDQ), "dfd": (Q, DQ, DDQ)}
    return single, many


def _time_functions(modules: _Modules, single: dict, many: dict, pinocchio_calls: dict,
                    settings: _Settings) -> dict:
    """Seconds per state of every function of :data:`FUNCTIONS`, each way it can be
    called from Python."""
    repeats, number, batch = settings.repeats, settings.number, settings.batch
    module = modules.numba_module
    for function in FUNCTIONS:
        # compile before timing what is timed: FUNC_into (through the dispatchers), the
        # batch and the cfunc bridges; not the module's allocating FUNC, which no row times
        # (1.6 of scara's 7 CPU s of numba)
        getattr(modules.dispatcher, function)(*single[function])
        getattr(module, f"{function}_batch")(*many[function])
        getattr(modules.numba, function)(*single[function])
    results = {}
    for function in FUNCTIONS:
        one, all_states = single[function], many[function]
        c_method = getattr(modules.c, function)
        numba_method = getattr(modules.numba, function)
        # the single calls that are compared with each other are timed in turns, each
        # through one lambda around a bound function
        calls = {"c_python_single": lambda: c_method(*one),
                 "numba_python_single": lambda: numba_method(*one)}
        if function in pinocchio_calls:
            calls["pinocchio_python_single"] = pinocchio_calls[function]
        row = _interleaved_best(calls, 2 * repeats, number)
        ctypes_method = getattr(modules.ctypes, function)
        dispatcher_method = getattr(modules.dispatcher, function)
        numba_batch = getattr(module, f"{function}_batch")
        row.update({
            "c_python_batch": _best(lambda: c_method(*all_states), repeats,
                                    max(1, number // 50)) / batch,
            "c_ctypes_single": _best(lambda: ctypes_method(*one), repeats,
                                     max(1, number // 4)),
            "numba_dispatcher_single": _best(lambda: dispatcher_method(*one), repeats,
                                             max(1, number // 4)),
            "numba_batch": _best(lambda: numba_batch(*all_states), repeats,
                                 max(1, number // 50)) / batch,
        })
        results[function] = row
    return results


def _time_rnea(robot, single: dict, many: dict, results: dict, settings: _Settings) -> None:
    """The numeric RNEA (numba, single and batch; numpy) into ``results["tau"]``."""
    repeats, number, batch = settings.repeats, settings.number, settings.batch
    (q, dq, ddq), (Q, DQ, DDQ) = single["tau"], many["tau"]
    rnea(robot, q, dq, ddq)                                     # compile before timing
    rnea(robot, Q, DQ, DDQ)
    tau = results["tau"]
    tau["rnea_numba_single"] = _best(lambda: rnea(robot, q, dq, ddq), repeats, number)
    tau["rnea_numba_batch"] = _best(lambda: rnea(robot, Q, DQ, DDQ), repeats,
                                    max(1, number // 50)) / batch
    tau["rnea_numpy_single"] = _best(lambda: rnea_numpy(robot, q, dq, ddq), repeats,
                                     max(1, number // 20))


def _ratios(results: dict, stages: dict) -> dict:
    """The ratios of the report: C against the RNEA, Pinocchio, ctypes and itself."""
    ratios = {}
    tau = results["tau"]
    ratios["tau: numba RNEA batch / C batch"] = tau["rnea_numba_batch"] / tau["c_python_batch"]
    if "c_from_c" in tau:
        ratios["tau: C single state called from C / C blocked batch per state"] = (
            tau["c_from_c"] / tau["c_python_batch"])
    for function, algorithm in ALGORITHMS:
        row = results[function]
        if "pinocchio_cpp" in row and "c_from_c" in row:
            ratios[f"{function}: Pinocchio C++ {algorithm} / C from C"] = (
                row["pinocchio_cpp"] / row["c_from_c"])
    for function, algorithm in (("tau", "rnea"), ("M", "crba"), ("fd", "aba"),
                                ("dtau", "computeRNEADerivatives"),
                                ("dfd", "computeABADerivatives")):
        row = results[function]
        if "pinocchio_cpp" in row:
            ratios[f"{function}: Pinocchio C++ {algorithm} / C batch per state (1 thread)"] = (
                row["pinocchio_cpp"] / row["c_python_batch"])
    base = sum(stages[key] for key in ("derive (lagrange: M, C, g, tau)",
                                       "common subexpressions", "render C and numba"))
    ratios["derivation and emission: derivatives (dtau, dfd) / the other functions"] = (
        (stages["derivatives: programs and common subexpressions"]
         + stages["derivatives: render C and numba"]) / base)
    if "pinocchio_python_single" in tau:
        ratios["tau: Pinocchio rnea (Python call) / C tau (Python call)"] = (
            tau["pinocchio_python_single"] / tau["c_python_single"])
        ratios["tau: Pinocchio rnea (Python call) / numba tau (Python call)"] = (
            tau["pinocchio_python_single"] / tau["numba_python_single"])
        ratios["fd: Pinocchio aba (Python call) / C fd batch per state"] = (
            results["fd"]["pinocchio_python_single"] / results["fd"]["c_python_batch"])
    ratios["tau: ctypes call / C tau (Python call)"] = (
        tau["c_ctypes_single"] / tau["c_python_single"])
    return ratios


def _scaling(dynamics, report: dict, ratios: dict, settings: _Settings) -> None:
    """Batches over two threads and the batched simulation, into ``report`` and
    ``ratios``."""
    report["threads"] = thread_scaling(dynamics, settings.thread_states,
                                       3 if settings.quick else 7)
    for function, row in report["threads"]["functions"].items():
        ratios[f"{function}: 1 thread / 2 threads, N = {settings.thread_states}"] = (
            row["speedup"])
    report["simulation"] = simulation_rates(dynamics, settings.simulation_states,
                                            0.05 if settings.quick else 0.5,
                                            1 if settings.quick else 3)
    batch_rk4 = report["simulation"].get("rk4, batch in C, 1 thread")
    if batch_rk4:
        ratios["rk4 steps/s: batch in C (1 thread) / single state"] = (
            batch_rk4 / report["simulation"]["rk4, single state (Python loop)"])


def run_benchmark(robot_name: str = "puma560", batch: int = 1000, quick: bool = False,
                  thread_states: int = 200_000, simulation_states: int = 256) -> dict:
    """Run every benchmark for one robot (a name, a path or a loaded Robot); returns a
    JSON-ready report."""
    settings = _Settings(batch, quick, thread_states, simulation_states)
    robot = load_robot(robot_name) if isinstance(robot_name, (str, os.PathLike)) else robot_name
    if robot.parameters:
        raise SymdynError(f"{robot.name} has free parameters; benchmark a robot with "
                          "numeric parameters")
    report = {"robot": robot.name, "dof": robot.dof, "batch": settings.batch, "quick": quick,
              "machine": machine_description()}
    folder = Path(tempfile.mkdtemp(prefix="symdyn-bench-")) / robot.name
    try:
        stages, modules = _derive_and_emit(robot, folder, report)
        single, many = _arguments(robot.dof, settings.batch)
        pinocchio_calls = _pinocchio_calls(robot, *single["tau"])
        results = _time_functions(modules, single, many, pinocchio_calls, settings)
        _time_rnea(robot, single, many, results, settings)
        for function, value in _c_from_c(folder, robot.name, robot.dof, False,
                                         settings.c_iterations).items():
            results[function]["c_from_c"] = value * 1e-9
        if pinocchio_calls:
            report["pinocchio"] = "Python calls of the PyPI wheel"
            report.update(_pinocchio_cpp(pinocchio_calls["model"], results,
                                         settings.c_iterations))
        else:
            report["pinocchio"] = "not installed (pip install 'symdyn[bench]')"
        report["seconds"] = results
        ratios = _ratios(results, stages)
        _scaling(modules.c, report, ratios, settings)
        report["ratios"] = ratios
    finally:
        shutil.rmtree(folder.parent, ignore_errors=True)
    return report


def format_report(report: dict) -> str:
    """A plain-text table of a :func:`run_benchmark` report (times in ns per state)."""
    lines = [f"symdyn bench {report['robot']} ({report['dof']} DOF), batch {report['batch']}"
             f"{' (quick)' if report['quick'] else ''}",
             f"machine: {report['machine']['cpu']}, {report['machine']['cores']} cores, "
             f"Python {report['machine']['python']}",
             "versions: " + ", ".join(f"{k} {v}" for k, v in
                                      report["machine"]["versions"].items()), ""]
    lines.append("derivation (s): " + ", ".join(
        f"{k} {v:.2f}" for k, v in report["derivation_seconds"].items()))
    lines.append("")
    columns = [("c_from_c", "C from C"), ("c_python_single", "C call"),
               ("c_ctypes_single", "ctypes"), ("c_python_batch", "C batch"),
               ("numba_python_single", "numba call"), ("numba_dispatcher_single", "dispatch"),
               ("numba_batch", "numba batch"), ("rnea_numba_single", "RNEA numba"),
               ("rnea_numba_batch", "RNEA batch"), ("rnea_numpy_single", "RNEA numpy"),
               ("pinocchio_python_single", "Pin. call"), ("pinocchio_cpp", "Pin. C++")]
    lines.append(f"{'ns/state':<9s}" + "".join(f"{label:>12s}" for _, label in columns)
                 + f"{'ops':>6s}")
    for function in FUNCTIONS:
        row = report["seconds"][function]
        cells = "".join(f"{row[key] * 1e9:12.0f}" if key in row else f"{'-':>12s}"
                        for key, _ in columns)
        lines.append(f"{function:<9s}{cells}{report['operation_counts'][function]['total']:6d}")
    lines.append("")
    lines.append("C call, numba call: through the compiled extension (symdyn_native); ctypes, "
                 "dispatch: without it.  C batch: the blocked entry points, one thread.")
    threads = report.get("threads")
    if threads:
        lines.append("")
        lines.append(f"threads, N = {threads['states']} states into out= (ns/state): "
                     + "; ".join(f"{function} {row['1 thread'] * 1e9:.1f} (1), "
                                 f"{row['2 threads'] * 1e9:.1f} (2), x{row['speedup']:.2f}"
                                 f"{'' if row['identical'] else ' RESULTS DIFFER'}"
                                 for function, row in threads["functions"].items()))
    simulation = report.get("simulation")
    if simulation:
        lines.append(f"simulation, {simulation['states']} states x {simulation['steps']} "
                     "steps (steps/s): " + "; ".join(
                         f"{key} {value:.3g}" for key, value in simulation.items()
                         if key not in ("states", "steps")))
    lines.append("")
    for key, value in report["ratios"].items():
        lines.append(f"{key}: {value:.1f}x")
    lines.append(f"Pinocchio: {report['pinocchio']}; "
                 f"C++: {report.get('pinocchio_cpp', 'not timed')}")
    return "\n".join(lines)


def report_json(report: dict) -> str:
    return json.dumps(report, indent=1, sort_keys=True)
