"""The translation units of a compiled backend's module: which functions each one holds.

A backend with a ``unit_template`` (C) writes, besides the file that includes everything
(``NAME_dynamics.c``, what a user compiles with one ``cc`` line), one file per group of
:data:`~symdyn.codegen.functions.UNITS` and form: the single-state and batch entry points
of the group's functions (``NAME_core.c``), and, for a backend with blocked kernels, their
blocked entry points (``NAME_core_blocked.c``).  The group of a function is its
``FunctionSpec.unit``; nothing here tests a function's name.  The batched simulation goes
into the blocked unit that holds the kernels it calls.  The manifest lists the units
(``units``: file, symbols, whether vectorised) and the runtime compiles each into a
library of its own, keyed by its own text, the ``core`` unit first
(:mod:`symdyn.runtime.units`).

Units carry no robot hash and no manifest digest (those are in ``NAME_dynamics.c``), so a
change of one function recompiles only the units that hold it.

A function split into pieces (:mod:`symdyn.codegen.splitting`; ``split``: ``{function:
number of pieces}``) has its pieces' files listed with its single-state unit (the manifest's
``parts``), which the runtime compiles each on its own and links into that unit's library,
and no blocked entry point.
"""
from __future__ import annotations

from dataclasses import dataclass

from ..runtime.c_library import symbol
from .functions import OWN_UNIT, UNITS
from .splitting import piece_files


@dataclass(frozen=True)
class TranslationUnit:
    """One separately compiled file.

    Attributes
    ----------
    file : str
        Its file name (``puma560_core_blocked.c``).
    group : str
        The ``FunctionSpec.unit`` of its functions.
    vectorised : bool
        It holds blocked kernels (compiled with the vectorising flags).
    functions : tuple of str
        Its functions, in table order.
    simulation : bool
        It holds the batched simulation ``NAME_simulate``.
    symbols : tuple of str
        The entry points it defines (``puma560_M``, ``puma560_M_batch``, ...).
    pieces : tuple of str
        The files of the pieces of its split functions, compiled each on its own and linked
        with it (none for a unit without split functions).
    """

    file: str
    group: str
    vectorised: bool
    functions: tuple
    simulation: bool
    symbols: tuple
    pieces: tuple = ()

    def manifest_entry(self) -> dict:
        entry = {"file": self.file, "symbols": list(self.symbols),
                 "vectorised": self.vectorised}
        if self.pieces:
            entry["parts"] = list(self.pieces)         # the manifest's key, as before
        return entry


def unit_file(name: str, group: str, vectorised: bool) -> str:
    """``puma560_core.c`` / ``puma560_core_blocked.c``."""
    return f"{name}_{group}{'_blocked' if vectorised else ''}.c"


def unit_group(spec) -> str:
    """The group of a function's units: its ``unit``, or its name for
    :data:`~symdyn.codegen.functions.OWN_UNIT` (the one rule of a function's group)."""
    return spec.name if spec.unit == OWN_UNIT else spec.unit


def unit_groups(functions) -> list:
    """The groups of units, in the order the runtime compiles them: those of
    :data:`~symdyn.codegen.functions.UNITS`, then the other :func:`unit_group` of each of
    ``functions``, in table order."""
    groups = list(UNITS)
    for spec in functions:
        group = unit_group(spec)
        if group not in groups:
            groups.append(group)
    return groups


def _forms(backend) -> tuple:
    """Whether each unit of a group holds blocked kernels: single-state (and batch) entry
    points, then, for a backend with blocked kernels, the blocked ones."""
    return (False, True) if backend.blocked else (False,)


def unit_files(backend, name: str, functions=(), split=None) -> list:
    """The unit files of ``backend`` for the robot ``name`` (none without a unit template),
    one per :func:`unit_groups` of ``functions`` and form, each followed by the files of
    its pieces (``split``: ``{function: number of pieces}``)."""
    return [file for unit in translation_units(backend, name, functions, split=split)
            for file in (unit.file, *unit.pieces)]


def translation_units(backend, name: str, functions, simulation=None, split=None) -> list:
    """The :class:`TranslationUnit` list of ``backend`` for ``functions`` (FunctionSpec
    list, in table order) and the kind's ``SimulationSpec`` (or None), in the order the
    runtime compiles them (``core`` first), the files of :func:`unit_files`; ``split``:
    ``{function: number of pieces}`` of the split functions (none by default)."""
    if not backend.unit_template:
        return []
    split = split or {}
    units = []
    for group in unit_groups(functions):
        for vectorised in _forms(backend):
            members = [spec for spec in functions if unit_group(spec) == group
                       and (spec.inputs or not vectorised)
                       and not (vectorised and split.get(spec.name))]
            pieces = () if vectorised else tuple(
                file for spec in members
                for file in piece_files(name, spec.name, split.get(spec.name, 0)))
            units.append(_unit(name, group, vectorised, members, simulation, pieces))
    return units


def _unit(name: str, group: str, vectorised: bool, members, simulation,
          pieces=()) -> TranslationUnit:
    """The unit of ``group`` and form holding ``members``, with its entry points."""
    symbols = []
    for spec in members:
        if vectorised:
            symbols.append(symbol(name, spec.name, "_blocked"))
        else:
            symbols.append(symbol(name, spec.name))
            if spec.inputs:
                symbols.append(symbol(name, spec.name, "_batch"))
    simulated = vectorised and _holds_simulation(members, simulation)
    if simulated:
        symbols.append(symbol(name, "simulate"))
    return TranslationUnit(unit_file(name, group, vectorised), group, vectorised,
                           tuple(spec.name for spec in members), simulated, tuple(symbols),
                           tuple(pieces))


def _holds_simulation(members, simulation) -> bool:
    """Whether the blocked kernels of ``members`` include every function the simulation
    calls."""
    if simulation is None:
        return False
    names = {spec.name for spec in members}
    return {simulation.acceleration, simulation.friction, simulation.mass,
            simulation.potential} <= names
