"""Derivation + emission of one robot by two checkouts, and the textbook Lagrangian, in one run.

    python benchmarks/emission_side_by_side.py OLD_ROOT NEW_ROOT [--robot FILE] [--repeats 3]
        [--without-derivatives] [--without-float-facts] [--without-gc-threshold]
        [--textbook-relaxed-gc] [--also ROOT ...]

Each side is :mod:`symdyn.bench.emission_speed`'s child (a fresh interpreter, CPU seconds
from after its imports to the end of the work, cold SymPy caches), the sides alternating
(old, new, textbook; then new, old, textbook; ...), the least of ``--repeats`` kept.
``OLD_ROOT`` and ``NEW_ROOT`` are checkouts put first on ``PYTHONPATH`` (e.g. ``/work/main``
and this one; the children run in a scratch folder, since ``python -c`` puts the current
folder before ``PYTHONPATH``); the textbook U_ij Lagrangian runs from ``NEW_ROOT``, with plain
``sympy.symbols`` and with real joint symbols (as symdyn's), and each side's CPU seconds are
compared with both.  The robot defaults to the float-angle Puma 560 of
``benchmarks/latency_table.py``.  ``--without-derivatives`` adds a fourth side: the new
checkout's emission without dtau and dfd (what opt-in derivatives would give).  ``--also
ROOT`` (repeatable) adds a side per further checkout (e.g. an intermediate branch), named by
its path.  ``--without-float-facts`` adds the new checkout's emission with
:mod:`symdyn.symbolic.float_facts` switched off (SymPy deduces every ``Float``'s facts), to
measure what that table saves; ``--without-gc-threshold`` the new checkout's emission with
the garbage collector's thresholds left as they are (:mod:`symdyn.symbolic.collection`
switched off), and ``--textbook-relaxed-gc`` both textbooks again with the youngest
generation's threshold the emission works under (what the same setting gives the
baseline).  Each child also times a fixed pure-Python loop before its
work (``calibration``, :mod:`symdyn.bench.emission_speed`): its spread is the machine's.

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
import statistics
import subprocess
import sys
import tempfile
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))
sys.path.insert(1, str(HERE.parent))     # the children's code (_CHILD) from this checkout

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

#: The emission with SymPy's own ``Float._new`` throughout (``float_facts`` switched off by
#: its environment variable, so it never installs).
_WITHOUT_FLOAT_FACTS = r"""
import os
os.environ["SYMDYN_FLOAT_FACTS"] = "off"
""" + _CHILD

#: The emission with the garbage collector's thresholds as found
#: (:mod:`symdyn.symbolic.collection` switched off by its environment variable).
_WITHOUT_GC_THRESHOLD = r"""
import os
os.environ["SYMDYN_GC_THRESHOLD"] = "off"
""" + _CHILD

#: The textbook with the youngest generation's threshold the emission works under
#: (:data:`symdyn.symbolic.collection.YOUNG_THRESHOLD`), set for the whole child.
_RELAXED_GC = r"""
import gc
from symdyn.symbolic.collection import YOUNG_THRESHOLD
gc.set_threshold(YOUNG_THRESHOLD, *gc.get_threshold()[1:])
""" + _CHILD


def _cpu_seconds(root: str, code: str, side: str, robot: Path, folder: str,
                 cache_size: int = SYMPY_DEFAULT_CACHE_SIZE) -> tuple:
    """(CPU seconds of the work, CPU seconds of the child's calibration loop)."""
    environment = dict(os.environ, PYTHONPATH=str(Path(root).resolve()),  # the children run elsewhere
                       **sympy_cache_environment(cache_size))
    result = subprocess.run([sys.executable, "-c", code, side, str(robot), folder],
                            capture_output=True, text=True, env=environment, check=False,
                            cwd=Path(folder).parent)       # `-c` puts the cwd first on sys.path
    if result.returncode != 0:
        raise SystemExit(f"{side} from {root} failed: {result.stderr.strip()[-400:]}")
    report = json.loads(result.stdout.strip().splitlines()[-1])
    return report["cpu_seconds"], report.get("calibration", float("nan"))


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("old")
    parser.add_argument("new")
    parser.add_argument("--robot", type=Path, default=None)
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--without-derivatives", action="store_true")
    parser.add_argument("--without-float-facts", action="store_true")
    parser.add_argument("--without-gc-threshold", action="store_true")
    parser.add_argument("--textbook-relaxed-gc", action="store_true")
    parser.add_argument("--also", action="append", default=[], metavar="ROOT")
    parser.add_argument("--sympy-cache-size", type=int, default=SYMPY_DEFAULT_CACHE_SIZE,
                        help="SYMPY_CACHE_SIZE of every child (default: SymPy's own, 1000)")
    arguments = parser.parse_args(argv)
    load_before = os.getloadavg()
    with tempfile.TemporaryDirectory(prefix="symdyn-side-by-side-") as scratch:
        robot = arguments.robot or float_angles_puma(Path(scratch))
        sides = {"old": (arguments.old, _CHILD, "symdyn"),
                 "new": (arguments.new, _CHILD, "symdyn"),
                 "textbook (plain symbols)": (arguments.new, _CHILD, "naive plain"),
                 "textbook (real symbols)": (arguments.new, _CHILD, "naive")}
        for root in arguments.also:
            sides[root] = (root, _CHILD, "symdyn")
        if arguments.without_derivatives:
            sides["new without dtau, dfd"] = (arguments.new, _WITHOUT_DERIVATIVES,
                                                "symdyn")
        if arguments.without_float_facts:
            sides["new without float_facts"] = (arguments.new, _WITHOUT_FLOAT_FACTS,
                                                 "symdyn")
        if arguments.without_gc_threshold:
            sides["new without gc threshold"] = (arguments.new, _WITHOUT_GC_THRESHOLD,
                                                 "symdyn")
        if arguments.textbook_relaxed_gc:
            sides["textbook (plain), gc relaxed"] = (arguments.new, _RELAXED_GC, "naive plain")
            sides["textbook (real), gc relaxed"] = (arguments.new, _RELAXED_GC, "naive")
        runs = {name: [] for name in sides}
        calibrations = {name: [] for name in sides}
        for repeat in range(arguments.repeats):
            order = list(sides) if repeat % 2 == 0 else [list(sides)[1], list(sides)[0],
                                                          *list(sides)[2:]]
            for name in order:
                root, code, side = sides[name]
                folder = str(Path(scratch) / f"out{len(runs[name])}")
                seconds, calibration = _cpu_seconds(root, code, side, robot, folder,
                                                    arguments.sympy_cache_size)
                runs[name].append(seconds)
                calibrations[name].append(calibration)
                print(f"{name}: {seconds:.3f} (calibration {calibration:.3f})", flush=True)
    print(f"\nCPU s, least and median of {arguments.repeats}, load {load_before[0]:.1f} -> "
          f"{os.getloadavg()[0]:.1f}, SYMPY_CACHE_SIZE={arguments.sympy_cache_size} "
          "in every child")
    for statistic, reduce in (("least", min), ("median", statistics.median)):
        value = {name: reduce(values) for name, values in runs.items()}
        plain, real = value["textbook (plain symbols)"], value["textbook (real symbols)"]
        print(f" {statistic}:")
        for name, seconds in value.items():
            print(f"  {name:28s} {seconds:7.3f}  textbook / this: plain {plain / seconds:5.2f}x, "
                  f"real {real / seconds:5.2f}x")
        print(f"  old / new {value['old'] / value['new']:.2f}x")
    print(" runs (CPU s / calibration s):")
    for name in runs:
        print(f"  {name:28s} " + ", ".join(
            f"{seconds:.2f}/{calibration:.2f}"
            for seconds, calibration in zip(runs[name], calibrations[name])))


if __name__ == "__main__":
    main()
