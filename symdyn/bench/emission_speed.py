"""Derivation + emission of a manipulator against the textbook Lagrangian, in one run.

symdyn's side is what ``symdyn emit ROBOT --target all`` does after its imports: read the
file, derive (``lagrange``), build and optimise every function's program, print C and numba
and write the folder (M, C, g, tau, h, fd, fk, friction, V, dtau, dfd, the blocked kernels
and the manifest).  The baseline is :func:`symdyn.bench.naive_lagrange.naive_lagrangian` of
the same robot, as the same reader gives it: M, C and g only, as SymPy matrices, no code;
once with real joint symbols (as symdyn's) and once with plain ``sympy.symbols``, which
give the same expressions about three times slower.
Each side runs in a fresh interpreter (cold SymPy caches, nothing shared), the two
alternating, and is timed as that process's CPU seconds from after its imports to the end
of its work (what a machine that runs nothing else would take, read on a shared one); the
least of the repeats is kept.  The whole ``symdyn emit`` process, interpreter start and the
command line's imports included, is timed beside them (its CPU seconds, as a child of this
process).
"""
from __future__ import annotations

import json
import os
import resource
import subprocess
import sys
import tempfile
from pathlib import Path

_CHILD = r"""
import json, sys, time
side, source, folder = sys.argv[1:4]
began = time.process_time()
total = 0
for index in range(1_000_000):     # the machine's speed now: a fixed loop, untimed below
    total += index * index % 7
calibration = time.process_time() - began
from symdyn.io.load import load_robot
if side == "symdyn":
    from symdyn.codegen.emission import emit
    from symdyn.symbolic.derivation import derive
    began = time.process_time()
    emit(derive(load_robot(source), "lagrange"), "all", folder)
else:
    from symdyn.bench.naive_lagrange import naive_lagrangian
    robot = load_robot(source)
    began = time.process_time()
    naive_lagrangian(robot, real=side == "naive")
print(json.dumps({"cpu_seconds": time.process_time() - began, "calibration": calibration}))
"""

# _CHILD's ``calibration``: a fixed pure-Python loop (a million turns) before the work, in
# the same process: how fast the machine ran pure Python just before the child's work.
# Measured for issue 27 on the shared 2-core machine: the same emission took 1.44 - 1.59
# CPU s in six fresh interpreters at load 2 (hash seeds 0 and 1 alike; the garbage
# collector 0.07 - 0.09 s of it, two full collections, in every run) and 1.5 - 3.0 s once
# other sessions loaded the machine, when a 3-million-turn loop took 0.37 - 0.82 s.  The
# spread is the machine's (other sessions on the sibling hardware threads, clock changes),
# not the code's.  It changes within one child's run, so the calibration shows a loaded
# moment but does not correct a time; the ratios of sides measured alternately in one run,
# least and median of several, are what the benchmarks report.


def _environment() -> dict:
    root = str(Path(__file__).resolve().parents[2])
    environment = dict(os.environ)
    environment["PYTHONPATH"] = os.pathsep.join(
        [root, *filter(None, [environment.get("PYTHONPATH")])])
    return environment


def _children_cpu() -> float:
    usage = resource.getrusage(resource.RUSAGE_CHILDREN)
    return usage.ru_utime + usage.ru_stime


def _run(arguments: list, timeout: float) -> tuple:
    """(stdout, CPU seconds of the whole child process) of ``python ARGUMENTS``."""
    before = _children_cpu()
    result = subprocess.run([sys.executable, *arguments], capture_output=True, text=True,
                            env=_environment(), timeout=timeout, check=False)
    if result.returncode != 0:
        last = (result.stderr.strip().splitlines() or ["(no output)"])[-1]
        raise RuntimeError(f"python {' '.join(arguments[:3])} failed: {last}")
    return result.stdout, _children_cpu() - before


def emission_against_naive(source, repeats: int = 2, timeout: float = 600.0,
                           whole_process: bool = True) -> dict:
    """CPU seconds of symdyn's derivation + emission of ``source`` (a bundled name or a
    robot file) and of the textbook Lagrangian of the same robot, alternating, least of
    ``repeats`` each, and their ratio; with ``whole_process`` also the whole
    ``symdyn emit`` command's process.

    Returns
    -------
    dict
        ``{"source", "repeats", "symdyn": s, "naive": s, "ratio": naive / symdyn,
        "naive plain": s, "ratio plain": ..., "symdyn emit process": s, "symdyn_runs":
        [...], "naive_runs": [...], "naive_plain_runs": [...]}``: the work after the
        imports (``naive``: the baseline with real joint symbols, as symdyn's;
        ``naive plain``: with plain ``sympy.symbols``) and (with ``whole_process``) the
        whole ``symdyn emit`` process.
    """
    runs = {"symdyn": [], "naive": [], "naive plain": [], "process": []}
    with tempfile.TemporaryDirectory(prefix="symdyn-emission-") as scratch:
        for _ in range(repeats):
            for side in ("symdyn", "naive", "naive plain"):
                output, _ = _run(["-c", _CHILD, side, str(source), scratch], timeout)
                runs[side].append(json.loads(output.strip().splitlines()[-1])["cpu_seconds"])
            if whole_process:
                _, cpu = _run(["-m", "symdyn.cli", "emit", str(source), "--target", "all",
                               "-o", str(Path(scratch) / "cli")], timeout)
                runs["process"].append(cpu)
    symdyn, naive, plain = (min(runs[side]) for side in ("symdyn", "naive", "naive plain"))
    report = {"source": str(source), "repeats": repeats, "symdyn": symdyn, "naive": naive,
              "ratio": naive / symdyn, "naive plain": plain, "ratio plain": plain / symdyn,
              "symdyn_runs": runs["symdyn"], "naive_runs": runs["naive"],
              "naive_plain_runs": runs["naive plain"]}
    if whole_process:
        report["symdyn emit process"] = min(runs["process"])
    return report


def format_emission_report(report: dict) -> str:
    """One paragraph: both CPU times, the ratio and what each side computes."""
    return "\n".join([
        f"derivation + emission of {report['source']} against the textbook Lagrangian "
        f"(CPU s, least of {report['repeats']}, alternating, each in a fresh interpreter)",
        f"  symdyn (load, derive, optimise, print C and numba, write: M, C, g, tau, h, fd, "
        f"fk, V, dtau, dfd, blocked kernels) {report['symdyn']:8.2f}",
        f"  textbook U_ij Lagrangian (M, C, g as SymPy expressions, no code), real joint "
        f"symbols {report['naive']:8.2f}",
        f"  the same with plain sympy.symbols (no assumptions; the same expressions) "
        f"{report['naive plain']:8.2f}",
        f"  ratio textbook / symdyn {report['ratio']:.2f}x (plain symbols "
        f"{report['ratio plain']:.2f}x)"
        + (f"; the whole `symdyn emit` process (interpreter and imports too) "
           f"{report['symdyn emit process']:.2f}" if "symdyn emit process" in report
           else "")])
