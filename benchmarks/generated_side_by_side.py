"""The batched run time of two emitted C modules of one robot, side by side.

    python benchmarks/generated_side_by_side.py FOLDER_A FOLDER_B [--states 2000]
                                                [--repeats 61]

FOLDER_A and FOLDER_B are emitted folders (``generated/puma560`` of two checkouts, say).
Each is loaded with its own private cache, together with a copy of FOLDER_A as a third
module (an A/A control: the spread of two builds of the same code, which is what a ratio of
A and B has to exceed to mean anything).  tau, M, C, fd, dtau and dfd (those the modules
have) are called in turns over the same random states, each module in an order that
alternates from one repeat to the next; the best time of each is reported in ns per state,
with B / A, A' / A and the largest difference of the outputs relative to their size.
"""
from __future__ import annotations

import argparse
import shutil
import tempfile
import time
from pathlib import Path

import numpy as np

from symdyn import runtime

CALLS = {
    "tau": lambda module, q, dq, ddq: module.tau(q, dq, ddq),
    "M": lambda module, q, dq, ddq: module.M(q),
    "C": lambda module, q, dq, ddq: module.C(q, dq),
    "fd": lambda module, q, dq, ddq: module.fd(q, dq, ddq),
    "dtau": lambda module, q, dq, ddq: module.dtau(q, dq, ddq),
    "dfd": lambda module, q, dq, ddq: module.dfd(q, dq, ddq),
}


def _parts(value) -> tuple:
    return value if isinstance(value, tuple) else (value,)


def side_by_side(first, second, states: int = 2000, repeats: int = 61) -> list[dict]:
    """One row per function both modules have: ``{"function", "a", "b", "control"}`` in
    ns per state (best of ``repeats``) and ``"difference"`` (max |a - b| / (1 + max |a|))."""
    with tempfile.TemporaryDirectory(prefix="symdyn-side-by-side-") as scratch:
        copy = Path(scratch) / "control" / Path(first).name
        shutil.copytree(first, copy)
        modules = {}
        for key, folder in (("a", first), ("b", second), ("control", copy)):
            modules[key] = runtime.load(folder, backend="c", cache_dir=Path(scratch) / key)
            modules[key].wait_compiled()
        rng = np.random.default_rng(0)
        q, dq, ddq = (rng.uniform(-1.0, 1.0, (states, modules["a"].n)) for _ in range(3))
        rows = []
        for name, call in CALLS.items():
            if not all(hasattr(module, name) for module in modules.values()):
                continue
            a, b = (_parts(call(modules[key], q, dq, ddq)) for key in ("a", "b"))
            difference = max(float(np.max(np.abs(x - y)) / (1.0 + np.max(np.abs(x))))
                             for x, y in zip(a, b))
            best = dict.fromkeys(modules, float("inf"))
            for repeat in range(repeats):
                order = ("a", "b", "control") if repeat % 2 == 0 else ("control", "b", "a")
                for key in order:
                    began = time.perf_counter()
                    call(modules[key], q, dq, ddq)
                    best[key] = min(best[key], time.perf_counter() - began)
            rows.append({"function": name, "difference": difference,
                         **{key: seconds / states * 1e9 for key, seconds in best.items()}})
    return rows


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("first", type=Path)
    parser.add_argument("second", type=Path)
    parser.add_argument("--states", type=int, default=2000)
    parser.add_argument("--repeats", type=int, default=61)
    arguments = parser.parse_args()
    print(f"{'function':<9s}{'A ns':>9s}{'B ns':>9s}{'B/A':>8s}{'A/A':>8s}{'max diff':>10s}")
    for row in side_by_side(arguments.first, arguments.second, arguments.states,
                            arguments.repeats):
        print(f"{row['function']:<9s}{row['a']:9.1f}{row['b']:9.1f}{row['b'] / row['a']:8.3f}"
              f"{row['control'] / row['a']:8.3f}{row['difference']:10.1e}")


if __name__ == "__main__":
    main()
