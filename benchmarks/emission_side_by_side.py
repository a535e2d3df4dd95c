"""Derivation + emission of one robot by two checkouts, and the textbook Lagrangian, in one run.

    python benchmarks/emission_side_by_side.py OLD_ROOT NEW_ROOT [--robot FILE] [--repeats 3]
        [--without-derivatives] [--also ROOT ...]

Each side is :mod:`symdyn.bench.emission_speed`'s child (a fresh interpreter, CPU seconds
from after its imports to the end of the work, cold SymPy caches), the sides alternating
(old, new, textbook; then new, old, textbook; ...), the least of ``--repeats`` kept.
``OLD_ROOT`` and ``NEW_ROOT`` are checkouts put first on ``PYTHONPATH`` (e.g. ``/work/main``
and this one; the children run in a scratch folder, since ``python -c`` puts the current
folder before ``PYTHONPATH``); the textbook U_ij Lagrangian (plain ``sympy.symbols``) runs from
``NEW_ROOT``.  The robot defaults to the float-angle Puma 560 of
``benchmarks/latency_table.py``.  ``--without-derivatives`` adds a fourth side: the new
checkout's emission without dtau and dfd (what opt-in derivatives would give).  ``--also
ROOT`` (repeatable) adds a side per further checkout (e.g. an intermediate branch), named by
its path.

SymPy's cache size moves the textbook side most (its expression trees are rebuilt from the
same products again and again: 9.1 s with the default 1000 entries, 3.6 s with
``SYMPY_CACHE_SIZE=50000`` in one measurement), so every child runs with
``SYMPY_CACHE_SIZE`` set explicitly, to SymPy's default (1000) unless
``--sympy-cache-size`` says otherwise, and ``SYMPY_USE_CACHE=yes``, whatever the calling
shell has: the ratio is then that of SymPy as installed, on both sides alike.
"""
from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))

from latency_table import (SYMPY_DEFAULT_CACHE_SIZE, float_angles_puma,  # noqa: E402
                           sympy_cache_environment)
from symdyn.bench.emission_speed import _CHILD  # noqa: E402

#: The emission without dtau and dfd: the manipulator table without its derivatives.
_WITHOUT_DERIVATIVES = r"""
from symdyn import registry
from symdyn.codegen import functions
registry.register("manipulator", functions=lambda eom: functions.manipulator_functions(
    eom, derivatives=False))
""" + _CHILD


def _cpu_seconds(root: str, code: str, side: str, robot: Path, folder: str,
                 cache_size: int = SYMPY_DEFAULT_CACHE_SIZE) -> float:
    environment = dict(os.environ, PYTHONPATH=str(Path(root).resolve()),  # the children run elsewhere
                       **sympy_cache_environment(cache_size))
    result = subprocess.run([sys.executable, "-c", code, side, str(robot), folder],
                            capture_output=True, text=True, env=environment, check=False,
                            cwd=Path(folder).parent)       # `-c` puts the cwd first on sys.path
    if result.returncode != 0:
        raise SystemExit(f"{side} from {root} failed: {result.stderr.strip()[-400:]}")
    return json.loads(result.stdout.strip().splitlines()[-1])["cpu_seconds"]


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("old")
    parser.add_argument("new")
    parser.add_argument("--robot", type=Path, default=None)
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--without-derivatives", action="store_true")
    parser.add_argument("--also", action="append", default=[], metavar="ROOT")
    parser.add_argument("--sympy-cache-size", type=int, default=SYMPY_DEFAULT_CACHE_SIZE,
                        help="SYMPY_CACHE_SIZE of every child (default: SymPy's own, 1000)")
    arguments = parser.parse_args(argv)
    load_before = os.getloadavg()
    with tempfile.TemporaryDirectory(prefix="symdyn-side-by-side-") as scratch:
        robot = arguments.robot or float_angles_puma(Path(scratch))
        sides = {"old": (arguments.old, _CHILD, "symdyn"),
                 "new": (arguments.new, _CHILD, "symdyn"),
                 "textbook (plain symbols)": (arguments.new, _CHILD, "naive plain")}
        for root in arguments.also:
            sides[root] = (root, _CHILD, "symdyn")
        if arguments.without_derivatives:
            sides["new without dtau, dfd"] = (arguments.new, _WITHOUT_DERIVATIVES,
                                                "symdyn")
        runs = {name: [] for name in sides}
        for repeat in range(arguments.repeats):
            order = list(sides) if repeat % 2 == 0 else [list(sides)[1], list(sides)[0],
                                                          *list(sides)[2:]]
            for name in order:
                root, code, side = sides[name]
                folder = str(Path(scratch) / f"out{len(runs[name])}")
                runs[name].append(_cpu_seconds(root, code, side, robot, folder,
                                               arguments.sympy_cache_size))
                print(f"{name}: {runs[name][-1]:.3f}", flush=True)
    least = {name: min(values) for name, values in runs.items()}
    textbook = least["textbook (plain symbols)"]
    print(f"\nCPU s, least of {arguments.repeats}, load {load_before[0]:.1f} -> "
          f"{os.getloadavg()[0]:.1f}, SYMPY_CACHE_SIZE={arguments.sympy_cache_size} "
          "in every child")
    for name, value in least.items():
        print(f"  {name:28s} {value:7.3f}  textbook / this {textbook / value:5.2f}x  "
              f"(runs: {', '.join(f'{v:.2f}' for v in runs[name])})")
    print(f"  old / new {least['old'] / least['new']:.2f}x")


if __name__ == "__main__":
    main()
