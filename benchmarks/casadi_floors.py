"""Floors under the CasADi cells of issue 24 that stay below 3x adam: what a part of the
function costs when the rest is taken away, timed alternating like :mod:`casadi_targets`
(each round times every row once; the least of the rounds is kept).

    python benchmarks/casadi_floors.py [--robot ur5] [--rounds 9] [--work /tmp/symdyn-frameworks]

Rows, for ``--robot``'s emitted CasADi module:

* compiled (``generate()`` + gcc -O3 -march=native, the C loop of :mod:`frameworks`):
  M for target "c" as built; the same M with each angle's sin and cos replaced by two
  placeholder operations (x/2, x + 1/4: wrong values, the cost of M's other operations);
  sin and cos of the angles M uses alone, by target "c"'s polynomial and by libm; and
  adam's M.  3x adam's M leaves ``adam / 3`` ns for the whole of M;
* the VM (``Function.map`` over 1000 states): fd as built; its entries alone (M's lower
  triangle and tau - h, without the LDL^T solve); and, for comparison only, the same
  entries solved by CasADi's native ``"ldl"`` linear solver in an MX Function (which
  refuses SX arguments: ``eval_sx not defined``, so it cannot be the module's fd); and
  adam's fd.
"""
from __future__ import annotations

import argparse
import os
from pathlib import Path

import numpy as np

import frameworks
from casadi_ldlt_fd import fd_entries
from casadi_targets import compiled
from frameworks import adam_robot, with_friction


def placeholder(x):
    """Two cheap operations in place of (sin x, cos x): the cost of M without its trig."""
    return 0.5 * x, x + 0.25


def angles_used(function) -> list:
    """Input nonzeros (input, index) whose sin or cos ``function`` takes, in order."""
    import casadi
    inputs, angles = {}, []
    for k in range(function.n_instructions()):
        operation = function.instruction_id(k)
        if operation == casadi.OP_INPUT:
            inputs[function.instruction_output(k)[0]] = tuple(function.instruction_input(k))
        elif operation in (casadi.OP_SIN, casadi.OP_COS):
            angle = inputs.get(function.instruction_input(k)[0])
            if angle is not None and angle not in angles:
                angles.append(angle)
    return angles


def entries_function(module, n: int):
    """fd's entries (M's lower triangle, then tau - h) as an SX Function."""
    import casadi
    symbols, lower, right = fd_entries(module, n)
    return casadi.Function("entries", list(symbols), [casadi.vertcat(*lower),
                                                      casadi.vertcat(*right)])


def native_solve(entries, n: int):
    """MX fd: the entries' M (made whole in SX) and right side solved by CasADi's "ldl"
    linear solver."""
    import casadi
    symbols = [casadi.SX.sym(name, n) for name in ("q", "dq", "tau")]
    lower, right = entries(*symbols)
    mass = casadi.SX(n, n)
    for index, (i, j) in enumerate(zip(*np.tril_indices(n))):
        mass[i, j] = lower[index]
        mass[j, i] = lower[index]
    whole = casadi.Function("whole", symbols, [mass, right])
    q, dq, tau = (casadi.MX.sym(name, n) for name in ("q", "dq", "tau"))
    matrix, vector = whole(q, dq, tau)
    return casadi.Function("fd", [q, dq, tau], [casadi.solve(matrix, vector, "ldl")])


def main(argv=None) -> None:
    import casadi
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--robot", default="ur5", choices=list(frameworks.URDFS))
    parser.add_argument("--rounds", type=int, default=9)
    parser.add_argument("--work", default="/tmp/symdyn-frameworks")
    arguments = parser.parse_args(argv)
    work = Path(arguments.work).resolve()
    work.mkdir(parents=True, exist_ok=True)
    folder = frameworks.symdyn_folder(arguments.robot, work)
    module = frameworks.generated_module(folder, "casadi")
    n = module.DOF
    import symdyn
    ours = symdyn.runtime.load(folder, backend="casadi")
    adam = with_friction(frameworks.adam_functions(adam_robot(arguments.robot, work),
                                                   frameworks.joint_names(folder)),
                         ours.casadi_function("friction"))
    mass = module.M_function(target="c")
    kernel = module._sincos_polynomial
    module._sincos_polynomial = placeholder
    try:
        body = module.M_function(target="c")
    finally:
        module._sincos_polynomial = kernel
    q = casadi.SX.sym("q", n)
    angles = angles_used(module.M_function())
    trigonometry = casadi.Function("trigonometry", [q], [casadi.vertcat(
        *[casadi.sin(q[i]) for _, i in angles], *[casadi.cos(q[i]) for _, i in angles])])
    compiled_rows = {"M, target c": mass, "M without its sin/cos": body,
                     f"sin, cos of M's {len(angles)} angles, polynomial":
                         module.for_target(trigonometry, "c"),
                     f"sin, cos of M's {len(angles)} angles, libm": trigonometry,
                     "adam M": adam["M"]}
    libraries = {label: compiled(function, work) for label, function in compiled_rows.items()}
    entries = entries_function(module, n)
    vm_rows = {"fd": module.fd_function(), "fd's entries, no solve": entries,
               "entries + native ldl (MX)": native_solve(entries, n), "adam fd": adam["fd"]}
    count = 1000
    generator = np.random.default_rng(1)
    columns = [casadi.DM(generator.uniform(-1, 1, (n, count))) for _ in range(3)]
    maps = {label: function.map(count) for label, function in vm_rows.items()}
    times = {label: [] for label in [*compiled_rows, *vm_rows]}
    load = os.getloadavg()
    for _ in range(arguments.rounds):
        for label, function in compiled_rows.items():
            times[label].append(frameworks.c_loop_ns(libraries[label], function.name(), work))
        for label, mapped in maps.items():
            times[label].append(frameworks.best_of(1, lambda: mapped.call(columns)) / count * 1e6)
    print(f"{arguments.robot}, least of {arguments.rounds} alternating rounds; load average "
          f"{load[0]:.1f} at the start, {os.getloadavg()[0]:.1f} at the end")
    for label, function in compiled_rows.items():
        print(f"compiled  {label:<40s}{min(times[label]):8.1f} ns"
              f"{function.n_instructions():8d} instructions")
    print(f"compiled  3x adam's M leaves{min(times['adam M']) / 3:8.1f} ns")
    for label, function in vm_rows.items():
        print(f"VM        {label:<40s}{min(times[label]):8.2f} us"
              f"{function.n_instructions():8d} instructions")
    print(f"VM        3x adam's fd leaves{min(times['adam fd']) / 3:8.2f} us")


if __name__ == "__main__":
    main()
