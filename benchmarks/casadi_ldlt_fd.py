"""fd in CasADi with the templates' Cholesky solve against an LDL^T solve (no square
root), the same entries (M's lower triangle and h) from the same emitted module: n_nodes,
the VM's time per evaluation and the generate()d code's in a C loop.

    python benchmarks/casadi_ldlt_fd.py [--robots ur5 panda] [--repeat 5]

Issue 24: the CasADi module's target "c" (``casadi_function("fd", target="c")``) solves
by LDL^T; target "vm" and every other backend keep the Cholesky form (what the manifest
counts).  The Cholesky form takes n square roots, each column's on the previous one's
result (a chain of latencies in compiled code); LDL^T takes n divisions instead and
n (n - 1) / 2 more multiplications.  Rows: Cholesky (target "vm"), LDL^T alone, and
target "c" (LDL^T with sin/cos by polynomials and squares as products).
"""
from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

import frameworks
import symdyn
from symdyn.runtime.numba_module import import_module_file


def ldlt_function(module, n: int):
    """fd of the CasADi ``module`` solved by LDL^T (the module's ``_ldlt``, as its
    target "c" does) but not rebuilt for C: the solve alone differs from target "vm"."""
    import casadi
    q, dq, tau = (casadi.SX.sym(name, n) for name in ("q", "dq", "tau"))
    entries = module.fd_expressions(q, dq, tau, target="c")
    return casadi.Function("fd", [q, dq, tau], [casadi.vertcat(*entries)],
                           ["q", "dq", "tau"], ["fd"])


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
        ours = symdyn.runtime.load(folder, backend="casadi")
        forms = {"cholesky": ours.casadi_function("fd"),
                 "ldlt": ldlt_function(import_module_file(path), reference.n),
                 "target c": ours.casadi_function("fd", target="c")}
        for label, function in forms.items():
            error = np.abs(np.array(function(q, dq, tau)).reshape(-1)
                           - reference.fd(q, dq, tau)).max()
            times = frameworks.casadi_timings(function, [q, dq, tau], arguments.repeat, work)
            print(f"{robot} fd {label:<9s} VM {times['vm_us']:6.2f} us  C loop "
                  f"{times['c_loop_ns']:6.0f} ns  n_nodes {times['n_nodes']:5d}  "
                  f"max |fd - C| {error:.1e}")


if __name__ == "__main__":
    main()
