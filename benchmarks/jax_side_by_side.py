"""Vmapped batches of two or more emitted JAX modules of one robot (e.g. before and after
a template change) side by side with the C module's blocked batch, in one process.

    python benchmarks/jax_side_by_side.py FOLDER_A FOLDER_B [FOLDER ...]
                                          [--functions M tau fd dfd] [--states 10000]
                                          [--repeat 3] [--rounds 3]

Each FOLDER holds the robot emitted for jax (and, the last, for C: its C module is the
reference); ``benchmarks/frameworks.py`` emits the UR5 and the Panda into its ``--work``
folder.  Per function: CPU ns per state of the module's ``jit(jax.vmap(f))`` over
``--states`` states for each folder and of the C blocked batch, all timed in turn
(``--rounds`` rounds, least of ``--repeat`` runs each; the least round kept), the first batched
call's wall time (trace, compile, one run) and the largest difference from the C module
relative to its largest entry.
"""
from __future__ import annotations

import argparse
import time
from pathlib import Path

import numpy as np

import symdyn
from frameworks import generated_module



def best_of(repeat: int, run) -> float:
    """Least CPU seconds of ``repeat`` runs of ``run()``."""
    times = []
    for _ in range(repeat):
        begin = time.process_time()
        run()
        times.append(time.process_time() - begin)
    return min(times)


def flat(result, count: int) -> np.ndarray:
    parts = result if isinstance(result, tuple) else (result,)
    return np.concatenate([np.asarray(part).reshape(count, -1) for part in parts], axis=-1)


def main(argv=None) -> None:
    import jax
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("folders", nargs="+")
    parser.add_argument("--functions", nargs="+", default=["M", "tau", "fd", "dfd"])
    parser.add_argument("--states", type=int, default=10_000)
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--rounds", type=int, default=3,
                        help="rounds of all batches in turn (more: steadier under load)")
    arguments = parser.parse_args(argv)
    folders = [Path(folder) for folder in arguments.folders]
    modules = [generated_module(folder, "jax") for folder in folders]
    reference = symdyn.runtime.load(folders[-1], backend="c")
    count = arguments.states
    Q, DQ, DDQ = np.random.default_rng(2).uniform(-1, 1, (3, count, reference.n))
    TAU = reference.tau(Q, DQ, DDQ)
    inputs = {"M": (Q,), "tau": (Q, DQ, DDQ), "dtau": (Q, DQ, DDQ)}
    for name in arguments.functions:
        values = inputs.get(name, (Q, DQ, TAU))
        expected = reference.call(name, *values).reshape(count, -1)
        batches, lines = [], []
        for folder, module in zip(folders, modules):
            batch = module.jit(jax.vmap(module.FUNCTIONS[name]))
            begin = time.perf_counter()
            result = flat(jax.block_until_ready(batch(*values)), count)
            first = time.perf_counter() - begin
            error = np.abs(result - expected).max() / np.abs(expected).max()
            batches.append(batch)
            lines.append((folder, first, error))
        rounds = [[] for _ in range(len(batches) + 1)]
        for _ in range(arguments.rounds):
            rounds[0].append(best_of(arguments.repeat, lambda: reference.call(name, *values)))
            for index, batch in enumerate(batches):
                rounds[index + 1].append(best_of(
                    arguments.repeat, lambda: jax.block_until_ready(batch(*values))))
        c_ns = min(rounds[0]) / count * 1e9
        text = [f"{name}: C blocked {c_ns:.0f} ns"]
        for (folder, first, error), times in zip(lines, rounds[1:]):
            ns = min(times) / count * 1e9
            text.append(f"{folder}: {ns:.0f} ns ({ns / c_ns:.1f}x, first call {first:.1f} s, "
                        f"relative difference {error:.0e})")
        print(" | ".join(text), flush=True)


if __name__ == "__main__":
    main()
