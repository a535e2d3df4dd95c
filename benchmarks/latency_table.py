"""Issue 27's table in one run: derivation, emission and robot file to first call.

    python benchmarks/latency_table.py [--repeats 2] [--scaling 3,6,9,12] [--json FILE]

1. Derivation + emission of the Puma 560 written with float angles (as converters write
   them) against the textbook U_ij Lagrangian of M, C and g of the same robot
   (:mod:`symdyn.bench.emission_speed`; CPU seconds, fresh interpreters, alternating).
2. The SymPyBotics workload (``benchmarks/puma560_symbolic_inertia.yaml``) beside
   SymPyBotics, both in CPU seconds (:mod:`symdyn.bench.symbolic`; SymPyBotics from
   ``$SYMPYBOTICS_PATH`` or ``shared/peers`` beside the checkout).
3. Robot file to first call of ``tau`` from Python, C, the extension already built, for
   the Puma 560 and the Panda, and the scaling table over random chains (its 12-joint row
   is the 12-joint target) (:mod:`symdyn.bench.latency`, numba left out).

Every child process runs with SymPy's cache fixed at its default size
(``SYMPY_CACHE_SIZE=1000``, ``SYMPY_USE_CACHE=yes``, whatever the shell has): the textbook
side's time depends on it most (``benchmarks/emission_side_by_side.py``).  The machine's
load (``os.getloadavg``) is printed before and after.  About 3 minutes of
CPU on a quiet machine.
"""
from __future__ import annotations

import argparse
import json
import math
import os
import sys
import tempfile
import time
from pathlib import Path

from symdyn.bench.emission_speed import emission_against_naive, format_emission_report
from symdyn.bench.latency import format_latency_report, robot_latency, scaling_table
from symdyn.bench.symbolic import format_symbolic_report, run_symbolic_benchmark
from symdyn.io.load import load_robot
from symdyn.io import bundled_robot_path

HERE = Path(__file__).resolve().parent
TARGETS = {"puma560": 5.0, "panda": 10.0}
CHAIN_TARGET = 60.0


#: SymPy's default cache size (``sympy/core/cache.py``: ``SYMPY_CACHE_SIZE`` unset is 1000).
SYMPY_DEFAULT_CACHE_SIZE = 1000


def sympy_cache_environment(size: int = SYMPY_DEFAULT_CACHE_SIZE) -> dict:
    """The environment variables that fix SymPy's cache in a child: on, ``size`` entries."""
    return {"SYMPY_USE_CACHE": "yes", "SYMPY_CACHE_SIZE": str(size)}


def float_angles_puma(folder: Path) -> Path:
    """The bundled Puma 560 with its angles written as doubles, in ``folder``."""
    text = bundled_robot_path("puma560").read_text()
    head, links = text.split("links:", 1)
    links = links.replace("-pi/2", repr(-math.pi / 2)).replace("pi/2", repr(math.pi / 2))
    path = folder / "puma560.yaml"
    path.write_text(head + "links:" + links)
    return path


def _load() -> str:
    return "load average " + ", ".join(f"{value:.2f}" for value in os.getloadavg())


def run(repeats: int, dofs: tuple) -> dict:
    report = {"load_before": _load(), "cores": os.cpu_count()}
    began = time.perf_counter()
    with tempfile.TemporaryDirectory(prefix="symdyn-latency-table-") as scratch:
        report["emission"] = emission_against_naive(float_angles_puma(Path(scratch)), repeats)
    report["symbolic"] = run_symbolic_benchmark(
        load_robot(HERE / "puma560_symbolic_inertia.yaml"))
    report["first_call"] = {name: robot_latency(name, numba=False) for name in TARGETS}
    if dofs:
        report["scaling"] = scaling_table(dofs)
    report["seconds"] = time.perf_counter() - began
    report["load_after"] = _load()
    return report


def format_table(report: dict) -> str:
    lines = [f"{report['cores']} cores, {report['load_before']} (before), "
             f"{report['load_after']} (after); {report['seconds']:.0f} s wall", "",
             format_emission_report(report["emission"]), "",
             format_symbolic_report(report["symbolic"]), "",
             "robot file to first call of tau from Python (C, extension built), CPU s "
             "(wall s)"]
    rows = dict(report["first_call"])
    scaling = report.get("scaling")
    if scaling and 12 in scaling["dofs"]:
        rows["random 12-joint chain"] = scaling["rows"][scaling["dofs"].index(12)]
    targets = {**TARGETS, "random 12-joint chain": CHAIN_TARGET}
    for name, row in rows.items():
        cpu = row["to_first_call_c_cpu"]
        lines.append(f"  {name:<24s}{cpu:8.2f} ({row['to_first_call_c']:6.1f})  target "
                     f"<= {targets[name]:.0f} s: {'holds' if cpu <= targets[name] else 'MISSED'}"
                     f"; lines of C {row['lines_of_c']}, operations {row['operations']}")
    if scaling:
        lines += ["", format_latency_report({"latency": report["first_call"]["puma560"],
                                             "scaling": scaling})]
    return "\n".join(lines)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=2,
                        help="runs of each side of the emission comparison (least kept)")
    parser.add_argument("--scaling", default="3,6,9,12",
                        help="joint counts of the random chains ('' for none)")
    parser.add_argument("--json", type=Path, help="also write the report as JSON")
    arguments = parser.parse_args()
    dofs = tuple(int(n) for n in arguments.scaling.split(",") if n.strip())
    os.environ.update(sympy_cache_environment())           # inherited by every child
    report = run(arguments.repeats, dofs)
    print(format_table(report))
    if arguments.json:
        arguments.json.write_text(json.dumps(report, indent=1, default=str))
    sys.stdout.flush()


if __name__ == "__main__":
    main()
