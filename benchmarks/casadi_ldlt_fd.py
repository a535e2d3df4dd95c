"""fd in CasADi by the CasADi library's LDL^T solve against the other backends' Cholesky
solve, the same entries (M's lower triangle and h) from the same emitted module: n_nodes,
the VM's time per evaluation and the generate()d code's in a C loop.

    python benchmarks/casadi_ldlt_fd.py [--robots ur5 panda] [--rounds 7]

Issue 24: the CasADi module solves fd and dfd by LDL^T on both targets (``_ldlt``); the C,
numba and JAX backends by the templates' Cholesky (one reciprocal square root per column).
The Cholesky form takes n square roots, each column's on the previous one's result (a
chain of latencies in compiled code); LDL^T takes n divisions instead.  Rows: Cholesky
(built here from the module's entries, sin and cos by libm), LDL^T (the module's fd,
target "vm"), and target "c" (LDL^T with sin/cos by polynomials and squares as products),
timed alternating (each round times every row once; the least of the rounds is kept).
"""
from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

import frameworks
import symdyn
from casadi_targets import compiled


def cholesky_solve(lower, right, n: int):
    """x with M x = right by the templates' Cholesky (the diagonal kept as 1/L_jj), M from
    its lower triangle row by row: the arithmetic of python/straight_line.jinja's
    ``_cholesky`` and ``_solve``, with casadi.sqrt."""
    import casadi
    m = [[None] * n for _ in range(n)]
    entries = iter(lower)
    for i in range(n):
        for j in range(i + 1):
            m[i][j] = next(entries)
    for j in range(n):
        pivot = m[j][j]
        for k in range(j):
            pivot = pivot - m[j][k] * m[j][k]
        m[j][j] = 1.0 / casadi.sqrt(pivot)
        for i in range(j + 1, n):
            value = m[i][j]
            for k in range(j):
                value = value - m[i][k] * m[j][k]
            m[i][j] = value * m[j][j]
    x = list(right)
    for i in range(n):
        for k in range(i):
            x[i] = x[i] - m[i][k] * x[k]
        x[i] = x[i] * m[i][i]
    for i in range(n - 1, -1, -1):
        for k in range(i + 1, n):
            x[i] = x[i] - m[k][i] * x[k]
        x[i] = x[i] * m[i][i]
    return x


def fd_entries(module, n: int):
    """SX symbols q, dq, tau and fd's entries from them, M's lower triangle (row by row)
    and tau - h, taken by running the CasADi ``module``'s ``fd_expressions`` with its
    ``_ldlt`` and ``_ldlt_solve`` replaced by recorders."""
    import casadi
    q, dq, tau = (casadi.SX.sym(name, n) for name in ("q", "dq", "tau"))
    recorded = {}
    factor, solve = module._ldlt, module._ldlt_solve
    module._ldlt = lambda lower, size: recorded.setdefault("lower", lower)
    module._ldlt_solve = lambda table, right, size: recorded.setdefault("right", right)
    try:
        module.fd_expressions(q, dq, tau)
    finally:
        module._ldlt, module._ldlt_solve = factor, solve
    return (q, dq, tau), recorded["lower"], recorded["right"]


def cholesky_function(module, n: int):
    """fd of the CasADi ``module`` solved by Cholesky: its entries (:func:`fd_entries`),
    solved by :func:`cholesky_solve`."""
    import casadi
    symbols, lower, right = fd_entries(module, n)
    x = cholesky_solve(lower, right, n)
    return casadi.Function("fd", list(symbols), [casadi.vertcat(*x)], ["q", "dq", "tau"],
                           ["fd"])


def main(argv=None) -> None:
    import casadi
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--robots", nargs="+", default=["ur5", "panda"],
                        choices=list(frameworks.URDFS))
    parser.add_argument("--rounds", type=int, default=7)
    parser.add_argument("--work", default="/tmp/symdyn-frameworks")
    arguments = parser.parse_args(argv)
    work = Path(arguments.work)
    work.mkdir(parents=True, exist_ok=True)
    count = 1000
    for robot in arguments.robots:
        folder = frameworks.symdyn_folder(robot, work)
        reference = symdyn.runtime.load(folder, backend="c")
        q, dq, ddq = np.random.default_rng(1).uniform(-1, 1, (3, reference.n))
        tau = reference.tau(q, dq, ddq)
        ours = symdyn.runtime.load(folder, backend="casadi")
        forms = {"cholesky": cholesky_function(frameworks.generated_module(folder, "casadi"), reference.n),
                 "ldlt": ours.casadi_function("fd"),
                 "target c": ours.casadi_function("fd", target="c")}
        columns = [casadi.DM(np.tile(value.reshape(-1, 1), (1, count))) for value in (q, dq, tau)]
        rows = {label: {"map": function.map(count), "library": compiled(function, work),
                        "vm": [], "c": []} for label, function in forms.items()}
        for _ in range(arguments.rounds):                 # alternating, as casadi_targets
            for label, row in rows.items():
                row["vm"].append(frameworks.best_of(1, lambda: row["map"].call(columns))
                                 / count * 1e6)
                row["c"].append(frameworks.c_loop_ns(row["library"], "fd", work))
        for label, function in forms.items():
            error = np.abs(np.array(function(q, dq, tau)).reshape(-1)
                           - reference.fd(q, dq, tau)).max()
            print(f"{robot} fd {label:<9s} VM {min(rows[label]['vm']):6.2f} us  C loop "
                  f"{min(rows[label]['c']):6.1f} ns  n_nodes {function.n_nodes():5d}  "
                  f"max |fd - C| {error:.1e}")


if __name__ == "__main__":
    main()
