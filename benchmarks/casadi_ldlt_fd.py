"""fd in CasADi with the templates' Cholesky solve against an LDL^T solve (no square
root), the same entries (M's lower triangle and h) from the same emitted module: n_nodes,
the VM's time per evaluation and the generate()d code's in a C loop.

    python benchmarks/casadi_ldlt_fd.py [--robots ur5 panda] [--repeat 5]

A measurement for issue 24 only (the templates keep the Cholesky form; changing it means
changing the solve in every backend's macro library and generated/).  The Cholesky form
takes n square roots, each column's on the previous one's result (a chain of latencies in
compiled code); LDL^T takes n divisions instead and n (n - 1) / 2 more multiplications.
"""
from __future__ import annotations

import argparse
import types
from pathlib import Path

import numpy as np

import frameworks
import symdyn


def ldlt_factor(lower, n):
    """Unit lower L and D of M = L D L^T from M's lower triangle (row by row), in one
    table: below the diagonal L, on it 1/D_jj."""
    m = [[None] * n for _ in range(n)]
    index = 0
    for i in range(n):
        for j in range(i + 1):
            m[i][j] = lower[index]
            index += 1
    pivots = [None] * n
    for j in range(n):
        scaled = [m[j][k] * pivots[k] for k in range(j)]          # L_jk D_kk
        pivot = m[j][j]
        for k in range(j):
            pivot = pivot - m[j][k] * scaled[k]
        pivots[j] = pivot
        reciprocal = 1.0 / pivot
        m[j][j] = reciprocal
        for i in range(j + 1, n):
            value = m[i][j]
            for k in range(j):
                value = value - m[i][k] * scaled[k]
            m[i][j] = value * reciprocal
    return m


def ldlt_solve(m, right, n):
    """x with L D L^T x = right (m from :func:`ldlt_factor`)."""
    x = list(right)
    for i in range(n):
        for k in range(i):
            x[i] = x[i] - m[i][k] * x[k]
    x = [x[i] * m[i][i] for i in range(n)]
    for i in range(n - 1, -1, -1):
        for k in range(i + 1, n):
            x[i] = x[i] - m[k][i] * x[k]
    return x


def ldlt_module(path: Path):
    """A fresh copy of the CasADi module at ``path`` whose fd solves by LDL^T."""
    module = types.ModuleType(path.stem + "_ldlt")
    exec(compile(path.read_text(), str(path), "exec"), module.__dict__)
    module._cholesky, module._solve = ldlt_factor, ldlt_solve
    return module


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--robots", nargs="+", default=["ur5", "panda"],
                        choices=list(frameworks.URDFS))
    parser.add_argument("--repeat", type=int, default=5)
    parser.add_argument("--work", default="/tmp/symdyn-frameworks")
    arguments = parser.parse_args(argv)
    work = Path(arguments.work)
    work.mkdir(parents=True, exist_ok=True)
    for robot in arguments.robots:
        folder = frameworks.symdyn_folder(robot, work)
        path = next(folder.glob("*_casadi.py"))
        reference = symdyn.runtime.load(folder, backend="c")
        q, dq, ddq = np.random.default_rng(1).uniform(-1, 1, (3, reference.n))
        tau = reference.tau(q, dq, ddq)
        forms = {"cholesky": symdyn.runtime.load(folder, backend="casadi").casadi_function("fd"),
                 "ldlt": ldlt_module(path).fd_function()}
        for label, function in forms.items():
            error = np.abs(np.array(function(q, dq, tau)).reshape(-1)
                           - reference.fd(q, dq, tau)).max()
            times = frameworks.casadi_timings(function, [q, dq, tau], arguments.repeat, work)
            print(f"{robot} fd {label:<9s} VM {times['vm_us']:6.2f} us  C loop "
                  f"{times['c_loop_ns']:6.0f} ns  n_nodes {times['n_nodes']:5d}  "
                  f"max |fd - C| {error:.1e}")


if __name__ == "__main__":
    main()
