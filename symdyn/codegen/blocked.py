"""The blocked (structure-of-arrays) form of a function, for batches at SIMD speed.

A batch of states is processed ``SYMDYN_BLOCK`` states at a time: the inputs of a block are
gathered into structure-of-arrays buffers (``q[i * SYMDYN_BLOCK + k]`` is joint i of lane
k), and the function's straight-line code runs inside one loop over the lanes, so that a
compiler vectorises it across states without any reordering of the arithmetic (no
``-ffast-math``).  Calls of ``sin`` and ``cos`` would stop that loop from vectorising, so
every call whose arguments depend on the inputs only is hoisted into a pass of its own
before the loop: ``sin``/``cos`` through the template's vectorisable polynomial
(``symdyn_block_sin``/``_cos``; within a few ulp of ``<math.h>``), other functions through
``<math.h>`` in a scalar loop.  Calls that depend on temporaries stay in the body (correct,
but that body is then not vectorised).

:func:`blocked_context` returns what the template ``c/blocked.jinja`` needs.  Only
backends that declare :meth:`~symdyn.codegen.backends.base.Backend.block_slot` get it.
"""
from __future__ import annotations

import sympy

from ..programs.optimisation import Block
from .printers import FastPrinter, symbol_name

#: Functions whose calls stop a loop from vectorising; ``sin`` and ``cos`` have a
#: vectorisable implementation in the template.
HOISTED = (sympy.sin, sympy.cos, sympy.tan, sympy.exp, sympy.log, sympy.atan2)
VECTORISED = {sympy.sin: "sin", sympy.cos: "cos"}


def hoist_calls(block: Block, inputs: set, prefix: str = "z"):
    """Move the calls of :data:`HOISTED` functions of ``inputs`` out of ``block``.

    Parameters
    ----------
    block : Block
    inputs : set of sympy.Symbol
        The symbols of the input vectors (states and parameters).

    Returns
    -------
    calls : list of (sympy.Symbol, sympy.Function)
        Each distinct call once, in order of first use; an assignment whose right-hand
        side is such a call keeps its symbol.
    remaining : Block
        The block with those calls replaced by their symbols (and those assignments
        removed).
    """
    taken = {symbol for symbol, _ in block.assignments}
    for _, value in block.assignments:
        taken |= value.free_symbols
    for value in block.outputs:
        taken |= value.free_symbols
    fresh = sympy.numbered_symbols(prefix, real=True, exclude=taken)
    calls: dict = {}                       # call -> symbol

    def hoistable(node) -> bool:
        return (isinstance(node, HOISTED) and node.free_symbols
                and node.free_symbols <= inputs)

    def replace(value):
        found = [node for node in sympy.preorder_traversal(value) if hoistable(node)]
        if not found:
            return value
        mapping = {}
        for node in found:
            if node not in calls:
                calls[node] = next(fresh)
            mapping[node] = calls[node]
        return value.xreplace(mapping)

    assignments = []
    for symbol, value in block.assignments:
        if hoistable(value) and value not in calls:
            calls[value] = symbol
            continue
        if hoistable(value):                 # the same call made twice
            assignments.append((symbol, calls[value]))
            continue
        assignments.append((symbol, replace(value)))
    outputs = tuple(replace(value) for value in block.outputs)
    ordered = [(symbol, call) for call, symbol in calls.items()]
    return ordered, Block(tuple(assignments), outputs)


def paired_calls(calls, printer):
    """The hoisted ``calls`` as ``(sincos, others)``: ``sincos`` one ``(sine name, cosine
    name, argument code)`` per angle whose sin or cos is taken (a name that no code uses
    is made up for the missing one), ``others`` the remaining ``(name, call code)``."""
    angles, others = {}, []
    for symbol, call in calls:
        if type(call) in VECTORISED:
            angles.setdefault(call.args[0], {})[VECTORISED[type(call)]] = symbol_name(symbol)
        else:
            others.append((symbol_name(symbol), printer.doprint(call)))
    sincos = []
    for argument, names in angles.items():
        stem = names.get("sin") or names.get("cos")
        sincos.append((names.get("sin", stem + "_sin"), names.get("cos", stem + "_cos"),
                       printer.doprint(argument)))
    return sincos, others


def constant_runs(size: int, computed) -> list:
    """``(start, end)`` of each maximal run of the indices in ``range(size)`` that are not
    ``computed``: the entries of a state's row that the entry point copies from the
    constants (the computed ones are scattered over them, so each entry is stored once)."""
    computed = set(computed)
    runs, start = [], None
    for index in range(size + 1):
        constant = index < size and index not in computed
        if constant and start is None:
            start = index
        elif not constant and start is not None:
            runs.append((start, index))
            start = None
    return runs


def compact_outputs(outputs: list) -> dict:
    """The outputs of a ``compact`` kernel: ``stored``, each distinct non-constant code
    once; ``scatter``, ``(output index, stored index)`` of every non-constant output;
    ``constants``, the code of every output (``0.0`` where it is computed);
    ``constant_runs``, :func:`constant_runs` of the constant outputs."""
    stored, where, scatter, constants = [], {}, [], []
    for index, code in enumerate(outputs):
        try:
            constants.append(repr(float(code)))
            continue
        except ValueError:
            constants.append("0.0")
        if code not in where:
            where[code] = len(stored)
            stored.append(code)
        scatter.append((index, where[code]))
    return {"stored": stored, "scatter": scatter, "constants": constants,
            "constant_runs": constant_runs(len(outputs), [index for index, _ in scatter])}


def blocked_context(block: Block, backend, input_symbols: dict, per_state: tuple,
                    compact: bool = False) -> dict:
    """The printed blocked kernel of one function (the templates' ``kernel``).

    Parameters
    ----------
    block : Block
        The optimised function.
    backend : Backend
        Supplies the printer and the block slots (``block_slot``).
    input_symbols : dict
        ``{vector name: symbols}`` of the model (``q``, ``dq``, ..., ``params``).
    per_state : tuple of str
        The vectors that vary from state to state (the function's inputs); the others
        (``params``) are the same for the whole batch.

    Returns
    -------
    dict
        ``vector_calls``: ``[(name, "sin" | "cos", argument code)]``; ``scalar_calls``:
        ``[(name, call code)]``; ``temporaries``: ``[(name, code)]``; ``outputs``: codes;
        with ``compact``, the calls of sin and cos paired (``sincos``, see
        :func:`paired_calls`) and :func:`compact_outputs`'s keys.
    """
    inputs = set()
    slots = {}
    for vector, symbols in input_symbols.items():
        for index, symbol in enumerate(symbols):
            inputs.add(symbol)
            slots[symbol] = backend.block_slot(vector, index, vector in per_state)
    calls, body = hoist_calls(block, inputs)
    for symbol, _ in calls:
        slots[symbol] = backend.block_slot(symbol_name(symbol), None, True)
    printer = FastPrinter(backend.printer(slots))
    if compact:
        sincos, scalar_calls = paired_calls(calls, printer)
        temporaries = [(symbol_name(symbol), printer.doprint(value))
                       for symbol, value in body.assignments]
        outputs = [printer.doprint(value) for value in body.outputs]
        return {"vector_calls": [], "sincos": sincos, "scalar_calls": scalar_calls,
                "temporaries": temporaries, "outputs": outputs, **compact_outputs(outputs)}
    vector_calls, scalar_calls = [], []
    for symbol, call in calls:
        if type(call) in VECTORISED:
            vector_calls.append((symbol_name(symbol), VECTORISED[type(call)],
                                 printer.doprint(call.args[0])))
        else:
            scalar_calls.append((symbol_name(symbol), printer.doprint(call)))
    temporaries = [(symbol_name(symbol), printer.doprint(value)) for symbol, value in body.assignments]
    outputs = [printer.doprint(value) for value in body.outputs]
    return {"vector_calls": vector_calls, "scalar_calls": scalar_calls,
            "temporaries": temporaries, "outputs": outputs}
