"""Which temporaries of a JAX function's program are computed into arrays of their own.

XLA:CPU fuses a vmapped program into loops over the batch, one loop per array it
writes, and inlines into each loop every operation that loop needs: a temporary with
users in several loops is recomputed in each of them (the Panda's dtau: 50 573 fused
operations for a program of about 4 700).  Passing a temporary through ``_barrier`` (the
module's identity that XLA cannot fuse across) computes it once into an array that its
users read, at the cost of a write and reads of that array.  :func:`materialised` picks
the temporaries for which that pays, in one pass over the program: a temporary of cost c
(its printed operations plus those of the operands it inlines, itself excluded once
materialised) used u times is materialised when ``c (u - 1) >= MATERIALISE_LEAST``.
:func:`with_barriers` inserts the ``_barrier`` statements.  The values are unchanged:
only where XLA computes them.
"""
from __future__ import annotations

import re
from collections import Counter

#: The least estimated saving, in printed operations, for which a temporary is computed
#: into an array of its own (measured on the UR5's and the Panda's M and dtau: 10 to 100
#: give the same times within the noise; above 300 the recomputation is back).
MATERIALISE_LEAST = 30
#: A bound on a temporary's estimated cost (the estimate sums its operands' costs).
_COST_BOUND = 10**6

_NAME = re.compile(r"[A-Za-z_]\w*")
_OPERATION = re.compile(r"[-+*/]|jnp\.\w+")


def materialised(temporaries, outputs, least: int = MATERIALISE_LEAST) -> set:
    """The names of the `temporaries` (``[(name, printed code)]``, in program order) to
    compute into arrays of their own, given the printed `outputs` (each distinct output
    is one array: one loop)."""
    names = {name for name, _ in temporaries}
    operands = [[name for name in set(_NAME.findall(code)) if name in names]
                for _, code in temporaries]
    uses = Counter(name for each in operands for name in each)
    for code in set(outputs):
        uses.update(name for name in set(_NAME.findall(code)) if name in names)
    cost, chosen = {}, set()
    for (name, code), each in zip(temporaries, operands):
        value = max(1, len(_OPERATION.findall(code))) + sum(cost[operand] for operand in each)
        if each and uses[name] >= 2 and value * (uses[name] - 1) >= least:
            chosen.add(name)
            value = 0
        cost[name] = min(value, _COST_BOUND)
    return chosen


def with_barriers(temporaries, chosen) -> list:
    """`temporaries` with a statement ``a, b, = _barrier((a, b,))`` (printed as a
    temporary named ``"a, b,"``) for the `chosen` ones: each group right before the first
    use of one of its members, the last group at the end."""
    result, pending = [], []
    for name, code in temporaries:
        if pending and not set(pending).isdisjoint(_NAME.findall(code)):
            result.append(_barrier(pending))
            pending = []
        result.append((name, code))
        if name in chosen:
            pending.append(name)
    if pending:
        result.append(_barrier(pending))
    return result


def _barrier(names) -> tuple:
    listed = ", ".join(names) + ","
    return listed, f"_barrier(({listed}))"
