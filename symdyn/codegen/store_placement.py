"""Where a compiled function's output stores go: after all its temporaries (the default), or
each right after the temporary it stores (``FunctionSpec.early_stores``).

A wide straight-line function (a tree's ``dfd``: 990 outputs, about 10 000 temporaries)
whose stores all come at its end keeps every output value live until then: the compiler
spills each one to the stack and loads it back for its store (gcc keeps the source order
of the stores, which may alias the inputs).  A store printed right after the temporary it
writes (``out[i] = t;`` or ``out[i] = -t;``) ends that value's life at once; the other
stores (numbers, sums of temporaries, inputs) stay at the end.  What is computed, and in
which order, is unchanged; the stores move only, so ``out`` must not overlap the inputs (as
for a ``zero_filled`` function), and the definition says so to the compiler: its pointer
parameters are ``restrict`` (:func:`restricted`), so that loads of the inputs need not wait
for the stores before them.  The temporaries are also put in the order the outputs demand
them (:func:`demand_ordered`), which shortens the lives of values a derivation made long
before their use.  Measured on Solo12's dfd (gcc 12, -O2, one call, side by side in one
run of ``benchmarks/tree_dfd_speed.py``): 5.56 -> 4.99 us, blocked 1.83 -> 1.68 us per
state; the numbers and what was tried are in :mod:`symdyn.programs.tree_derivatives`.
"""
from __future__ import annotations

import re

from ..programs.optimisation import Block

#: A stored code that is one temporary, possibly negated (``t12``, ``-wdf3``).
_TEMPORARY = re.compile(r"-?([A-Za-z_]\w*)")


def interleaved_stores(temporaries, stores) -> tuple:
    """The temporaries with the stores that follow each, and the stores left for the end.

    Parameters
    ----------
    temporaries : sequence of (name, code)
        In their order of computation.
    stores : sequence of (target, code)
        ``target`` the printed index of the store, ``code`` the printed value.

    Returns
    -------
    steps : list of (name, code, list of (target, code))
        Each temporary and the stores of its value (in their order in ``stores``).
    late : list of (target, code)
        The stores whose value is not one temporary (numbers, expressions, inputs).
    """
    index = {name: position for position, (name, _) in enumerate(temporaries)}
    following = [[] for _ in temporaries]
    late = []
    for target, code in stores:
        match = _TEMPORARY.fullmatch(code.strip())
        if match and match.group(1) in index:
            following[index[match.group(1)]].append((target, code))
        else:
            late.append((target, code))
    steps = [(name, code, following[position])
             for position, (name, code) in enumerate(temporaries)]
    return steps, late


def demand_ordered(block):
    """``block`` (:class:`~symdyn.programs.optimisation.Block`) with its assignments in the
    order the outputs demand them: the outputs taken in the order of the assignments that
    are them (then the others), each preceded by those of its operands not yet computed,
    depth first.  Every assignment still comes after its operands, and each is computed
    right before the first consumer chain that needs it, instead of where the derivation
    made it (a forward-mode program makes every direction's tangent of one step together,
    and the solves that consume them come last), so that fewer values are live at once."""
    assignments = list(block.assignments)
    position = {symbol: index for index, (symbol, _) in enumerate(assignments)}
    operands = [sorted((position[s] for s in value.free_symbols if s in position))
                for _, value in assignments]
    roots = sorted({position[output] for output in block.outputs if output in position})
    rest = [position[s] for output in block.outputs
            for s in sorted(getattr(output, "free_symbols", ()), key=str) if s in position]
    done, order = [False] * len(assignments), []
    for root in [*roots, *rest, *range(len(assignments))]:
        stack = [(root, 0)]
        while stack:
            index, next_operand = stack.pop()
            if done[index]:
                continue
            if next_operand < len(operands[index]):
                stack.append((index, next_operand + 1))
                operand = operands[index][next_operand]
                if not done[operand]:
                    stack.append((operand, 0))
                continue
            done[index] = True
            order.append(index)
    return Block(tuple(assignments[index] for index in order), block.outputs)


def restricted(signature: str) -> str:
    """A C parameter list with every pointer ``restrict``-qualified (``const double *q``
    -> ``const double *restrict q``): the definition of an ``early_stores`` function, whose
    ``out`` must not overlap its inputs (a top-level qualifier of a parameter, so the
    header's declaration without it declares the same function)."""
    return re.sub(r"\*\s*(?!restrict\b)", "*restrict ", signature)


__all__ = ["demand_ordered", "interleaved_stores", "restricted"]
