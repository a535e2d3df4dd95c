"""One huge straight-line C function as several pieces, each a translation unit of its own.

gcc's time and memory on one straight-line function grow faster than its length: TALOS's
contact-dynamics derivatives (248 563 operations, a 4.3 MB function) did not compile at -O2
in 1 017 CPU s and 11.4 GB (issue 23).  Its pieces compile in 267 CPU s, at most 0.63 GB
each.  A single-state function of the ``plain`` form whose
program has more than :data:`SPLIT_LEAST` operations is therefore emitted as
:func:`piece_count` pieces, ``NAME_FUNC_part<k>(inputs, out, w)``, each in its own file
(``NAME_FUNC_part<k>.c``, :mod:`symdyn.codegen.units`), which the runtime compiles to
objects in parallel, each cached by its own text, and links into the function's unit; the
function itself calls its pieces in order.  (The emitted names keep the older word:
files ``NAME_FUNC_part<k>.c``, functions ``NAME_FUNC_part<k>``, the manifest's unit key
``parts``, so that generated folders and the compile cache are unchanged; in the code
"parts" are the parts of a flat output, the manifest's ``outputs``.)

A piece holds a run of the program's temporaries, in program order (the first piece also
the sin and cos of the angles), cut so that the pieces have about the same length of code,
and the stores of the outputs whose last operand it computes.  A value a later piece uses is
passed on through the workspace ``w`` (an array on the function's stack): the piece that
computes it saves it in a slot, each piece that uses it loads it from there first, and a
slot is reused once its value's last user has loaded it (:func:`split_pieces`).  The
arithmetic is the unsplit function's, expression by expression, and so are the bits: the
runtime's flags keep gcc from fusing ``a*b +- c`` pairs (``symdyn.runtime.flags.NO_FMA``),
which otherwise rounded an entry differently depending on the code around it
(tests/test_function_splitting.py compares bit for bit).

gcc's cost depends on a function's size far more than linearly (TALOS's dtau, 63 186
operations whole, did not compile in 1 043 CPU s while Solo12's 52 212 compile in about
100), and the runtime's timeout is per translation unit.  So a function above
:data:`SPLIT_LEAST` is split, and a unit whose whole functions together have more than
:data:`UNIT_BUDGET` operations has its largest splittable functions split too, in pieces of
the same size, until the rest fits (:func:`split_functions`, the one place both rules are
applied).

A split function has no blocked entry point: its batch is the loop over single calls (and a
function another function calls is not split, for the caller's blocked kernel calls its
blocked kernel).  Everything smaller is emitted as before.
"""
from __future__ import annotations

import heapq
import math
from dataclasses import dataclass, replace

#: A ``plain`` single-state function with more operations than this (its program's
#: :meth:`~symdyn.programs.optimisation.Block.operation_counts` total) is split.  Measured
#: for issue 23 (gcc 12.2, the runtime's -O2 flags, 2 loaded cores): gcc's cost grows much
#: faster than a function's size and depends on its shape.  Solo12's contact derivatives,
#: 58 192 operations in one function (52 212 today), compiled in 114 CPU s and 1.43 GB;
#: ANYmal's (54 444) compile whole too; TALOS's dtau, 63 186 operations in one function,
#: had not compiled after 1 043 CPU s and 1.66 GB (so the runtime's 600 s timeout ended its
#: unit), and TALOS's contact derivatives, 248 563, not after 1 017 CPU s and 11.4 GB.  The
#: threshold lies between the largest function known to compile whole and the smallest
#: known not to (58 000: 6.5 % above ANYmal's, 8 % below TALOS's dtau); the largest
#: function of the bundled robots has 7 296 operations, and Solo12's and ANYmal's stay
#: whole (split in three, Solo12's contact derivatives compile in 80 CPU s but run 11 to
#: 13 % slower: 21.9 to 22.4 against 19.7 µs per call).
SPLIT_LEAST = 58_000
#: The operations of one piece, about: the pieces of a split function are
#: ``ceil(operations / PIECE_OPERATIONS)`` (at least two).  TALOS's thirteen pieces of about
#: 19 000 operations compile in 12 to 32 CPU s and at most 0.63 GB each (267 CPU s in all,
#: two at a time: 488 s of wall clock on the loaded machine, against more than 1 017 CPU s
#: unsplit).  At -O1 they would take 225 CPU s and 0.36 GB, and run 7 % slower (91.6 against
#: 85.5 µs per call), so pieces keep the -O2 of straight-line units.
PIECE_OPERATIONS = 20_000
#: The operations of the whole (unsplit) functions of one translation unit together, at
#: most (:func:`split_functions`): a backstop for the runtime's compile timeout, which is
#: per compiler run, that is per unit.  Every function below :data:`SPLIT_LEAST` compiles,
#: but a unit of several large ones adds their times up.  The largest units known to
#: compile whole within the timeout (gcc 12.2, 2 cores at load 7 to 9): TALOS's core with
#: both feet in 6-D contact (96 843 operations; its contact and impulse dynamics 27 151 and
#: 20 848), Solo12's core with two contact sets and two task frames (56 816), TALOS's core
#: (48 844: 43 CPU s and 0.27 GB, its blocked twin 47 CPU s and 0.42 GB), ANYmal's (at most
#: 54 444), every bundled robot's (at most 11 761).  None of them is split by the budget.
UNIT_BUDGET = 120_000


def split_functions(functions, blocks, group, called=(), least: int | None = None,
                    piece: int | None = None, budget: int | None = None) -> tuple[list, dict]:
    """The functions as a compiled backend writes them, and which of them it splits.

    Two rules, in order: a function of more than ``least`` operations (default
    :data:`SPLIT_LEAST`) is split (:func:`compiled_form`, :func:`piece_count`); then, in
    each translation unit (functions of one ``group``) whose whole functions together still
    have more than ``budget`` operations (default :data:`UNIT_BUDGET`), the largest
    :func:`splittable` ones (an ``early_stores`` one giving its marking up) are split too,
    until the rest fits the budget or none is left.  A function of ``called`` (one another
    function calls) is never split.

    Parameters
    ----------
    functions : list of FunctionSpec
        In table order.
    blocks : dict
        ``{function: Block}``, each function's program.
    group : callable
        ``group(spec)``: the group of the function's translation units
        (:func:`symdyn.codegen.units.unit_group`).
    called : iterable of str
        The functions another function calls.
    least, piece, budget : int, optional
        :data:`SPLIT_LEAST`, :data:`PIECE_OPERATIONS`, :data:`UNIT_BUDGET` by default.

    Returns
    -------
    (list of FunctionSpec, dict)
        The functions (``early_stores`` dropped where they are split) in the same order,
        and ``{function: number of pieces}`` of the split ones.
    """
    budget = UNIT_BUDGET if budget is None else budget
    piece = PIECE_OPERATIONS if piece is None else piece
    called = set(called)
    operations = {spec.name: blocks[spec.name].operation_counts()["total"]
                  for spec in functions}                     # counted once per function
    functions = [compiled_form(spec, operations[spec.name], least) for spec in functions]
    split = {spec.name: count for spec in functions if spec.name not in called
             and (count := piece_count(spec, operations[spec.name], least, piece))}
    members = {}
    for spec in functions:
        members.setdefault(group(spec), []).append(spec)
    written = {spec.name: spec for spec in functions}
    for specs in members.values():
        whole = [spec for spec in specs if spec.name not in split]
        total = sum(operations[spec.name] for spec in whole)
        candidates = sorted((spec for spec in whole if spec.name not in called
                             and splittable(replace(spec, early_stores=False))),
                            key=lambda spec: -operations[spec.name])
        for spec in candidates:
            if total <= budget:
                break
            written[spec.name] = replace(spec, early_stores=False)
            split[spec.name] = pieces_of(operations[spec.name], piece)
            total -= operations[spec.name]
    return [written[spec.name] for spec in functions], split


def compiled_form(spec, operations: int, least: int | None = None):
    """``spec`` (FunctionSpec) as the function of ``operations`` operations (its program's
    ``operation_counts()["total"]``) is written: a function marked ``early_stores`` with
    more than ``least`` operations (default :data:`SPLIT_LEAST`) gives the marking up, so
    that it can be split.  Early stores only make a function that compiles faster
    (Solo12's contact derivatives, 52 212 operations); a larger one does not compile whole
    at all (TALOS's, about 240 000)."""
    least = SPLIT_LEAST if least is None else least
    if spec.early_stores and operations > least:
        return replace(spec, early_stores=False)
    return spec


def splittable(spec) -> bool:
    """Whether ``spec`` (FunctionSpec) has the form a split is written for: the ``plain``
    form (no epilogue), inputs, and its stores at the end (not ``early_stores``)."""
    return spec.epilogue is None and bool(spec.inputs) and not spec.early_stores


def piece_count(spec, operations: int, least: int | None = None,
                piece: int | None = None) -> int:
    """The number of pieces of the function ``spec`` of ``operations`` operations (its
    program's ``operation_counts()["total"]``): 0 (not split) unless it is
    :func:`splittable` and has more than ``least`` operations (default
    :data:`SPLIT_LEAST`), else ``ceil(operations / piece)`` (default
    :data:`PIECE_OPERATIONS`), at least 2."""
    least = SPLIT_LEAST if least is None else least
    piece = PIECE_OPERATIONS if piece is None else piece
    if not splittable(spec) or operations <= least:
        return 0
    return pieces_of(operations, piece)


def pieces_of(operations: int, piece: int) -> int:
    """The number of pieces a split function of ``operations`` is written in:
    ``ceil(operations / piece)``, at least 2 (both rules of :func:`split_functions`)."""
    return max(2, math.ceil(operations / piece))


@dataclass(frozen=True)
class Piece:
    """One piece of a split function.

    Attributes
    ----------
    index : int
        Its place, from 0 (the first piece also computes the sin and cos of the angles and
        clears a ``zero_filled`` output).
    loads : tuple of (str, int)
        ``(name, slot)``: the values of earlier pieces it uses, read from ``w[slot]`` first.
    temporaries : tuple of (str, str)
        ``(name, code)``, in program order.
    stores : tuple of (int, str)
        ``(output index, code)``.
    saves : tuple of (str, int)
        ``(name, slot)``: the values it computes that later pieces use, written last.
    """

    index: int
    loads: tuple
    temporaries: tuple
    stores: tuple
    saves: tuple


def _cuts(temporaries, count: int) -> list:
    """The index of the first temporary of each piece: ``count`` runs of about the same
    length of code (a piece may be empty where one temporary is longer than a share)."""
    lengths = [len(code) for _, code in temporaries]
    share = sum(lengths) / count
    cuts, total = [0], 0
    for index, length in enumerate(lengths):
        if total >= share * len(cuts) and len(cuts) < count:
            cuts.append(index)
        total += length
    return cuts + [len(temporaries)] * (count + 1 - len(cuts))


def split_pieces(count: int, temporaries, outputs, operands, first_names=(),
                 skipped=()) -> tuple[list, int]:
    """The pieces of one function and the size of its workspace.

    Parameters
    ----------
    count : int
        The number of pieces (:func:`piece_count`).
    temporaries : list of (str, str)
        The printed temporaries ``(name, code)``, in program order.
    outputs : list of str
        The printed output entries.
    operands : callable
        ``operands(i)``: the names the code of temporary ``i`` reads, and for
        ``i = len(temporaries) + j`` those of output ``j`` (any name; those not computed
        in the function are ignored).
    first_names : iterable of str
        Names the first piece computes before its temporaries (sin and cos of the angles).
    skipped : iterable of int
        Output indices not stored (the exact zeros of a ``zero_filled`` output).

    Returns
    -------
    (list of Piece, int)
        The pieces in order and the number of workspace slots.
    """
    cuts = _cuts(temporaries, count)
    piece_of = dict.fromkeys(first_names, 0)
    for index in range(count):
        for name, _ in temporaries[cuts[index]:cuts[index + 1]]:
            piece_of[name] = index
    used = [set() for _ in range(count)]          # names of earlier pieces each piece reads
    stores = [[] for _ in range(count)]
    for index, (name, _) in enumerate(temporaries):
        place = piece_of[name]
        used[place].update(n for n in operands(index) if piece_of.get(n, place) < place)
    skipped = set(skipped)
    for entry, code in enumerate(outputs):
        if entry in skipped:
            continue
        names = [n for n in operands(len(temporaries) + entry) if n in piece_of]
        place = max((piece_of[n] for n in names), default=0)
        stores[place].append((entry, code))
        used[place].update(n for n in names if piece_of[n] < place)
    last_use = {}
    for index, names in enumerate(used):
        for name in names:
            last_use[name] = index
    slot_of, free, slots = {}, [], 0
    saves = [[] for _ in range(count)]
    order = {name: position for position, name in enumerate(piece_of)}
    for index in range(count):
        for name in sorted(used[index], key=order.__getitem__):
            if last_use[name] == index:           # loaded at the top of this piece: free
                heapq.heappush(free, slot_of[name])
        for name in sorted((n for n in last_use if piece_of[n] == index), key=order.__getitem__):
            slot = heapq.heappop(free) if free else slots
            slots = max(slots, slot + 1)
            slot_of[name] = slot
            saves[index].append((name, slot))
    pieces = [Piece(index, tuple((n, slot_of[n])
                                 for n in sorted(used[index], key=order.__getitem__)),
                    tuple(temporaries[cuts[index]:cuts[index + 1]]), tuple(stores[index]),
                    tuple(saves[index]))
              for index in range(count)]
    return pieces, slots


def piece_file(name: str, function: str, index: int) -> str:
    """``talos_reduced_contact_dynamics_derivatives_..._part3.c``."""
    return f"{name}_{function}_part{index}.c"


def piece_files(name: str, function: str, count: int) -> list:
    """The files of the ``count`` pieces of ``function`` of the robot ``name``."""
    return [piece_file(name, function, index) for index in range(count)]
