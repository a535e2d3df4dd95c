"""symdyn's CasADi Functions for both targets ("vm", "c") beside adam-robotics' on the UR5,
timed alternating: each round times every row once, the least over the rounds is kept, so
that a change of the machine's load falls on all rows alike.

    python benchmarks/casadi_targets.py [--rounds 7] [--work /tmp/symdyn-frameworks]

The rows and their timing are those of :mod:`frameworks` (the VM: a ``Function.map`` over
1000 states with ``casadi.DM`` inputs; compiled: ``generate()`` + ``gcc -O3 -march=native``
timed by its C loop over 1000 states, CPU time); only the order differs: ``frameworks``
times each row's repeats together, one row after another.  Prints per row the least VM µs
and C-loop ns and the ratios adam / symdyn for each target.
"""
from __future__ import annotations

import argparse
import os
import subprocess
from pathlib import Path

import numpy as np

import frameworks
import symdyn

FUNCTIONS = ("M", "tau", "fd", "J_fd")


def compiled(function, work: Path) -> Path:
    """The shared library of ``function``'s ``generate()``d C, by gcc -O3 -march=native."""
    source = work / f"alternating_{function.name()}_{abs(hash(function.serialize())) % 10**8}.c"
    library = source.with_suffix(".so")
    if not library.is_file():
        Path(function.generate(source.name)).replace(source)
        subprocess.run(["gcc", "-O3", "-march=native", "-fPIC", "-shared", str(source), "-o",
                        str(library), "-lm"], check=True, capture_output=True, timeout=1200)
    return library


def main(argv=None) -> None:
    import casadi
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--rounds", type=int, default=7)
    parser.add_argument("--work", default="/tmp/symdyn-frameworks")
    arguments = parser.parse_args(argv)
    work = Path(arguments.work)
    work.mkdir(parents=True, exist_ok=True)
    folder = frameworks.symdyn_folder("ur5", work)
    ours = symdyn.runtime.load(folder, backend="casadi")
    reference = symdyn.runtime.load(folder, backend="c")
    q, dq, ddq = np.random.default_rng(1).uniform(-1, 1, (3, ours.n))
    tau = reference.tau(q, dq, ddq)
    libraries = {"adam": frameworks.adam_functions("ur5", frameworks.joint_names(folder))}
    for target in ("vm", "c"):
        libraries[target] = {name: ours.casadi_function(name, target=target)
                             for name in ("M", "tau", "fd")}
    for functions in libraries.values():
        functions["J_fd"] = frameworks.jacobian_of(functions["fd"])
    inputs = {"M": [q], "tau": [q, dq, ddq], "fd": [q, dq, tau], "J_fd": [q, dq, tau]}
    count = 1000
    rows = {}
    for library, functions in libraries.items():
        for name in FUNCTIONS:
            columns = [casadi.DM(np.tile(np.asarray(a).reshape(-1, 1), (1, count)))
                       for a in inputs[name]]
            rows[(library, name)] = {"function": functions[name].map(count),
                                     "columns": columns, "library": compiled(
                                         functions[name], work), "vm": [], "c": []}
    load = os.getloadavg()
    for _ in range(arguments.rounds):
        for (library, name), row in rows.items():
            row["vm"].append(frameworks.best_of(1, lambda: row["function"].call(
                row["columns"])) / count * 1e6)
            row["c"].append(frameworks.c_loop_ns(row["library"],
                                                 libraries[library][name].name(), work))
    print(f"UR5, least of {arguments.rounds} alternating rounds; load average at the start "
          f"{', '.join(f'{x:.1f}' for x in load)}, at the end "
          f"{', '.join(f'{x:.1f}' for x in os.getloadavg())}")
    print(f"{'function':<8s}{'VM vm':>8s}{'VM c':>8s}{'VM adam':>9s}{'adam/vm':>9s}"
          f"{'gcc vm':>9s}{'gcc c':>9s}{'gcc adam':>10s}{'adam/vm':>9s}{'adam/c':>8s}")
    for name in FUNCTIONS:
        best = {library: {kind: min(rows[(library, name)][kind]) for kind in ("vm", "c")}
                for library in libraries}
        print(f"{name:<8s}{best['vm']['vm']:>8.2f}{best['c']['vm']:>8.2f}"
              f"{best['adam']['vm']:>9.2f}{best['adam']['vm'] / best['vm']['vm']:>8.1f}x"
              f"{best['vm']['c']:>9.1f}{best['c']['c']:>9.1f}{best['adam']['c']:>10.1f}"
              f"{best['adam']['c'] / best['vm']['c']:>8.1f}x"
              f"{best['adam']['c'] / best['c']['c']:>7.1f}x")


if __name__ == "__main__":
    main()
