"""Time from a robot file to the first call, stage by stage, and how each stage grows.

What a user waits for after editing a robot file: reading it, deriving the equations,
optimising the straight-line programs, printing C and numba, writing the folder, compiling
and loading the C module (with a cold cache, where the ``symdyn_native`` extension is built
too, and warm: the first translation unit, then, apart, the time until the others, which
compile in the background meanwhile, are loaded too), importing the numba module and its first call (numba compiles there).  Every
stage runs in this process, one after the other, into a temporary folder and a temporary
cache, so nothing of the user's cache is used or changed.

The scaling table runs the same stages over random chains
(:func:`symdyn.model.random_robots.random_robot`) of growing length and fits, for each
stage, the exponent ``p`` of ``seconds ≈ c · n^p`` by least squares on the logarithms.
"""
from __future__ import annotations

import logging
import math
import os
import tempfile
import time
from pathlib import Path

import numpy as np

from .. import runtime
from ..codegen.emission import OptimisedModule, manifest, render
from ..files import replace_folder
from ..io.load import load_robot
from ..model.random_robots import random_robot
from ..runtime.extension import native_module
from ..symbolic.derivation import derive

log = logging.getLogger(__name__)

#: Stages in the order they run (the names of the report's keys).
STAGES = ("load", "derive", "optimise", "print C", "print numba", "write",
          "build extension (cold cache)", "compile + load C", "first call C",
          "other C units (background)", "load C (warm cache)", "load numba",
          "first call numba")

#: Chain lengths of the default scaling table.
SCALING_DOFS = (3, 6, 9, 12)


def _cpu_seconds() -> float:
    """CPU seconds of this process and of its waited-for children (the compilers)."""
    times = os.times()
    return times.user + times.system + times.children_user + times.children_system


class _Stopwatch:
    """Seconds of named stages, in order: wall clock (``seconds``) and CPU (``cpu``: what
    the stage costs a machine that runs nothing else, read on a shared one)."""

    def __init__(self):
        self.seconds = {}
        self.cpu = {}

    def run(self, stage: str, job):
        began, cpu = time.perf_counter(), _cpu_seconds()
        value = job()
        self.seconds[stage] = time.perf_counter() - began
        self.cpu[stage] = _cpu_seconds() - cpu
        log.info("%s: %.3f s (CPU %.3f s)", stage, self.seconds[stage], self.cpu[stage])
        return value


def _first_state(module):
    """The state of the first call of ``tau``: random joint values, on a tree (whose
    module has ``nq``) q at the identity orientation of its base (unit quaternion)."""
    rng = np.random.default_rng(0)
    nv = getattr(module, "nv", module.n)
    nq = getattr(module, "nq", nv)
    q = rng.uniform(-1.0, 1.0, nq)
    if nq == nv + 1:                              # a free flyer: (x y z, quaternion, joints)
        q[3:7] = (0.0, 0.0, 0.0, 1.0)
    return q, rng.uniform(-1.0, 1.0, nv), rng.uniform(-1.0, 1.0, nv)


def robot_latency(robot_or_source, numba: bool = True, load=load_robot) -> dict:
    """Stage-by-stage seconds from a robot file (or a :class:`~symdyn.model.robot.Robot`)
    to the first call of ``tau`` from Python.

    Parameters
    ----------
    robot_or_source : Robot or str or os.PathLike
        A robot, a bundled name or a robot file (YAML or URDF).
    numba : bool
        Also time the numba module's import and first call.
    load : callable, optional
        Reads a source into a robot (default :func:`symdyn.io.load.load_robot`; the CLI
        passes its reader with ``--tip``, ``--lock``, ...).

    Returns
    -------
    dict
        ``{"robot", "dof", "seconds": {stage: s}, "to_first_call_c": s,
        "lines_of_c": int, "operations": int}``; ``to_first_call_c`` adds the stages a user
        waits for before a first C call with the extension already built (load to first
        call C, without printing numba or building the extension).
    """
    watch = _Stopwatch()
    if isinstance(robot_or_source, (str, Path)):
        robot = watch.run("load", lambda: load(robot_or_source))
    else:
        robot = robot_or_source
        watch.seconds["load"] = 0.0
    eom = watch.run("derive", lambda: derive(robot, "lagrange"))
    optimised = watch.run("optimise", lambda: OptimisedModule(eom))
    files = watch.run("print C", lambda: render(eom, "c", optimised))
    numba_files = watch.run("print numba", lambda: render(eom, "numba", optimised))
    files.update(numba_files)
    with tempfile.TemporaryDirectory(prefix="symdyn-latency-") as scratch:
        scratch = Path(scratch)
        cache = scratch / "cache"
        folder = scratch / "generated" / robot.name

        def write():
            everything = dict(files)
            everything["manifest.json"] = manifest(eom, optimised, files)
            replace_folder(folder, everything, marker="manifest.json")

        watch.run("write", write)
        watch.run("build extension (cold cache)", lambda: native_module(None, cache))
        module = watch.run("compile + load C",
                           lambda: runtime.load(folder, backend="c", cache_dir=cache))
        q, dq, ddq = _first_state(module)
        watch.run("first call C", lambda: module.tau(q, dq, ddq))
        watch.run("other C units (background)", module.wait_compiled)
        watch.run("load C (warm cache)",
                  lambda: runtime.load(folder, backend="c", cache_dir=cache))
        if numba:
            numba_module = watch.run("load numba",
                                     lambda: runtime.load(folder, backend="numba",
                                                          cache_dir=cache))
            watch.run("first call numba", lambda: numba_module.tau(q, dq, ddq))
    waited = ("load", "derive", "optimise", "print C", "write", "compile + load C",
              "first call C")
    lines = sum(text.count("\n") for name, text in files.items() if name.endswith(".c"))
    counts = optimised.operation_counts()
    return {"robot": robot.name, "dof": getattr(robot, "nv", robot.dof),
            "seconds": watch.seconds, "cpu_seconds": watch.cpu,
            "to_first_call_c_cpu": sum(watch.cpu.get(stage, 0.0) for stage in waited),
            "to_first_call_c": sum(watch.seconds[stage] for stage in waited),
            "lines_of_c": lines,
            "operations": int(sum(entry["total"] for entry in counts.values()))}


def growth_exponent(sizes, seconds) -> float:
    """The exponent ``p`` of ``seconds ≈ c · size^p`` fitted by least squares on
    ``log seconds = log c + p log size`` (NaN with fewer than two positive times)."""
    points = [(math.log(n), math.log(s)) for n, s in zip(sizes, seconds) if s > 0]
    if len(points) < 2:
        return math.nan
    x, y = np.array(points).T
    return float(np.polyfit(x, y, 1)[0])


def scaling_table(dofs=SCALING_DOFS, seed: int = 1) -> dict:
    """:func:`robot_latency` of random chains of ``dofs`` joints (numba left out: its first
    call compiles every function again and dominates nothing a C user waits for), with the
    growth exponent of each stage, of the lines of C and of the operations."""
    rows = [robot_latency(random_robot(seed, dof, name=f"chain{dof}"), numba=False)
            for dof in dofs]
    stages = [stage for stage in rows[0]["seconds"] if stage != "load"]
    exponents = {stage: growth_exponent(dofs, [row["seconds"][stage] for row in rows])
                 for stage in stages}
    exponents["to first call C"] = growth_exponent(dofs, [row["to_first_call_c"]
                                                         for row in rows])
    exponents["lines of C"] = growth_exponent(dofs, [row["lines_of_c"] for row in rows])
    exponents["operations"] = growth_exponent(dofs, [row["operations"] for row in rows])
    cpu_exponents = {stage: growth_exponent(dofs, [row["cpu_seconds"][stage] for row in rows])
                     for stage in stages}
    cpu_exponents["to first call C"] = growth_exponent(
        dofs, [row["to_first_call_c_cpu"] for row in rows])
    return {"dofs": list(dofs), "seed": seed, "rows": rows, "exponents": exponents,
            "cpu_exponents": cpu_exponents}


def run_latency_benchmark(source, scaling_dofs=SCALING_DOFS, load=load_robot) -> dict:
    """The latency of ``source`` (name, file or Robot, read by ``load``) and, unless
    ``scaling_dofs`` is empty, the scaling table."""
    report = {"latency": robot_latency(source, load=load)}
    if scaling_dofs:
        report["scaling"] = scaling_table(tuple(scaling_dofs))
    return report


def format_latency_report(report: dict) -> str:
    """The latency report as text: one line per stage, then the scaling table."""
    latency = report["latency"]
    lines = [f"symdyn bench {latency['robot']} --latency ({latency['dof']} DOF): robot file "
             "to first call, stage by stage", ""]
    cpu = latency.get("cpu_seconds", {})
    lines.append(f"  {'stage':<36s}{'wall s':>9s}{'CPU s':>9s}")
    for stage, seconds in latency["seconds"].items():
        lines.append(f"  {stage:<36s}{seconds:9.3f}{cpu.get(stage, math.nan):9.3f}")
    lines.append(f"  {'to first call (C, extension built)':<36s}"
                 f"{latency['to_first_call_c']:9.3f}"
                 f"{latency.get('to_first_call_c_cpu', math.nan):9.3f}")
    lines.append(f"  lines of C {latency['lines_of_c']}, operations {latency['operations']}")
    scaling = report.get("scaling")
    if scaling:
        stages = [stage for stage in scaling["rows"][0]["seconds"] if stage != "load"]
        lines += ["", f"random chains (seed {scaling['seed']}): seconds per stage, and the "
                  "exponent p of seconds ~ n^p", ""]
        short = {stage: stage.replace(" (cold cache)", "").replace(" (warm cache)", " warm")
                 for stage in stages}
        header = f"{'stage':<28s}" + "".join(f"{f'n = {n}':>10s}" for n in scaling["dofs"])
        lines.append(header + f"{'p':>8s}")
        for stage in stages:
            values = "".join(f"{row['seconds'][stage]:10.3f}" for row in scaling["rows"])
            lines.append(f"{short[stage]:<28s}{values}{scaling['exponents'][stage]:8.2f}")
        for label, key in (("to first call C", "to_first_call_c"),
                           ("lines of C", "lines_of_c"), ("operations", "operations")):
            values = "".join(f"{row[key]:10.3f}" if isinstance(row[key], float)
                             else f"{row[key]:10d}" for row in scaling["rows"])
            lines.append(f"{label:<28s}{values}{scaling['exponents'][label]:8.2f}")
        if "cpu_exponents" in scaling:
            lines += ["", "the same stages in CPU seconds (this process and the compilers "
                      "it waited for), and their exponents", "", header + f"{'p':>8s}"]
            for stage in stages:
                values = "".join(f"{row['cpu_seconds'][stage]:10.3f}"
                                 for row in scaling["rows"])
                lines.append(f"{short[stage]:<28s}{values}"
                             f"{scaling['cpu_exponents'][stage]:8.2f}")
            values = "".join(f"{row['to_first_call_c_cpu']:10.3f}" for row in scaling["rows"])
            lines.append(f"{'to first call C':<28s}{values}"
                         f"{scaling['cpu_exponents']['to first call C']:8.2f}")
    return "\n".join(lines)
