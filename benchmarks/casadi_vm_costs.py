"""What an instruction costs in CasADi's virtual machine (issue 24: the UR5's VM fd), timed
as :mod:`casadi_targets` times the VM (a ``Function.map`` over 1000 states, ``casadi.DM``
inputs), alternating: each round times every row once, the least of the rounds is kept.

    python benchmarks/casadi_vm_costs.py [--rounds 9] [--instructions 600]

Rows: a trivial Function (what a state costs besides its instructions: the map's call of
the function, its inputs and outputs), then Functions of ``--instructions`` operations of
one kind on six lanes (lane k = lane k op lane k+1: no lane waits on the one before it),
each operation's ns beside the trivial Function's; a product less a new constant
beside a product less a lane (the difference: an OP_CONST each); one lane (every operation on
the one before: latency); and a random mix of products, sums and differences beside the
same operations sorted by kind (the same instructions, a different order: what the VM's
dispatch of each instruction costs when the next kind cannot be predicted).
"""
from __future__ import annotations

import argparse
import random

import numpy as np

from frameworks import best_of

COUNT = 1000


def lanes_function(kinds, lanes: int = 6):
    """An SX Function of 6 inputs: operation kinds[i] ("mul", "add", "sub", "div",
    "sin"; "mul, less a constant": the product less a new constant, "mul, less a lane":
    the product less the lane) applied in turn to lane i % lanes and the next lane."""
    import casadi
    x = casadi.SX.sym("x", 6)
    values = [x[i] for i in range(6)]
    for index, kind in enumerate(kinds):
        k = index % lanes
        a, other = values[k], values[(k + 1) % 6]
        constant = casadi.SX(1.0 + 1e-6 * (index + 1))
        values[k] = {"mul": lambda: a * other, "add": lambda: a + other,
                     "sub": lambda: a - other, "div": lambda: a / other,
                     "sin": lambda: casadi.sin(a),
                     "mul, less a constant": lambda: a * other - constant,
                     "mul, less a lane": lambda: a * other - a}[kind]()
    return casadi.Function("f", [x], [casadi.vertcat(*values)])


def mapped_call(function):
    """A call of ``function.map(COUNT)`` on DM inputs, built once."""
    import casadi
    columns = [casadi.DM(np.random.default_rng(0).uniform(0.1, 0.9, (function.nnz_in(i), COUNT)))
               for i in range(function.n_in())]
    mapped = function.map(COUNT)
    return lambda: mapped.call(columns)


def main(argv=None) -> None:
    import casadi
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--rounds", type=int, default=9)
    parser.add_argument("--instructions", type=int, default=600)
    arguments = parser.parse_args(argv)
    n = arguments.instructions
    generator = random.Random(1)
    mixed = [generator.choice(["mul", "mul", "add", "sub"]) for _ in range(n)]
    x = casadi.SX.sym("x", 6)
    rows = {"trivial": casadi.Function("f", [x], [x])}
    for kind in ("mul", "add", "sub", "div", "sin"):
        rows[kind] = lanes_function([kind] * n)
    for kind in ("mul, less a constant", "mul, less a lane"):    # the difference: OP_CONST
        rows[kind] = lanes_function([kind] * (n // 3))
    rows["mul, one lane"] = lanes_function(["mul"] * n, lanes=1)
    rows["mixed"] = lanes_function(mixed)
    rows["mixed, sorted"] = lanes_function(sorted(mixed))
    calls = {label: mapped_call(function) for label, function in rows.items()}
    times = {label: [] for label in rows}
    for _ in range(arguments.rounds):
        for label, call in calls.items():
            times[label].append(best_of(3, call) / COUNT * 1e9)
    trivial = min(times["trivial"])
    print(f"least of {arguments.rounds} alternating rounds; ns per state, and per instruction "
          f"beside the trivial Function's {trivial:.0f} ns")
    for label, function in rows.items():
        least = min(times[label])
        instructions = function.n_instructions() - rows["trivial"].n_instructions()
        each = (least - trivial) / instructions if instructions else float("nan")
        print(f"{label:<22s}{function.n_instructions():>6d} instructions {least:>8.0f} ns"
              f"{each:>8.2f} ns each")


if __name__ == "__main__":
    main()
