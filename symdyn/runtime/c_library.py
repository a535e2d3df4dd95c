"""Load a compiled C module with ctypes and call its single and batched entry points.

Batches go through the blocked entry points (``NAME_FUNC_blocked``, vectorised across
states) where the module has them, else ``NAME_FUNC_batch``; ``threads`` splits them over
a thread pool (ctypes releases the GIL during the call).  The module's translation units
are libraries of their own (:mod:`.units`), each looked up when first needed.
"""
from __future__ import annotations

import ctypes
import re

import numpy as np

from ..errors import SymdynError
from ..files import read_regular_file
from .caller import Caller
from .integration import c_integrator
from .threads import run_chunks

#: The digest of its manifest that a generated library carries (``NAME_manifest_digest``).
DIGEST_SYMBOL = "{name}_manifest_digest"
#: The entry points of a generated function: one state, a batch, a blocked batch.
ENTRY_FORMS = ("", "_batch", "_blocked")


def symbol(name: str, function: str, form: str = "") -> str:
    """The C symbol of ``function``'s entry point ``form`` (:data:`ENTRY_FORMS`) in the
    library generated for the robot ``name``: ``puma560_tau_blocked``."""
    return f"{name}_{function}{form}"


def _address(array) -> int:
    """The data pointer of a C-contiguous array (``from_buffer`` is about three times
    quicker than ``__array_interface__``; read-only arrays take the slower route)."""
    try:
        return ctypes.addressof(ctypes.c_char.from_buffer(array))
    except (TypeError, ValueError):
        return array.__array_interface__["data"][0]


def check_status(function: str, spec: dict, status, states: str = "", arrays=()) -> None:
    """Raise for a nonzero status of a function whose status counts failed states: with
    the manifest's ``status_message``, or, when an input of the call is not finite (NaN
    or infinite, which fails the same way), saying which input."""
    if spec.get("status") == "error" and status:
        raise SymdynError(status_message(function, spec, arrays, states))


def status_message(function: str, spec: dict, arrays, states: str = "") -> str:
    """``"fd: the mass matrix is not positive definite at 2 state(s)"``, or ``"fd: q is
    not finite (NaN or infinite) at 1 state(s)"`` when an input holds NaN or inf."""
    for name, array in zip(spec.get("inputs", ()), arrays):
        if array is not None and not np.isfinite(array).all():
            bad = int((~np.isfinite(array)).reshape(-1, array.shape[-1]).any(axis=-1).sum())
            where = f" at {bad} state(s)" if states else ""
            return f"{function}: {name} is not finite (NaN or infinite){where}"
    message = spec.get("status_message") or "failed"
    return f"{function}: {message}{states}"


def symbols(name: str, functions: dict) -> list:
    """The symbols a library generated for ``name`` must have: ``<name>_<function>`` and,
    for a function with inputs, ``<name>_<function>_batch``."""
    found = []
    for function, spec in functions.items():
        found.append(symbol(name, function))
        if spec["inputs"]:
            found.append(symbol(name, function, "_batch"))
    return found


def carried_digest(library: ctypes.CDLL, name: str):
    """The manifest digest a generated library carries (``NAME_manifest_digest``), or None
    if it has none."""
    try:
        text = (ctypes.c_char * 65).in_dll(library, DIGEST_SYMBOL.format(name=name))
    except ValueError:                                  # ctypes: the symbol is missing
        return None
    return text.value.decode("ascii", "replace")


def carried_digest_text(source, name: str):
    """The manifest digest the verified C file ``source`` defines (``NAME_manifest_digest``,
    what a module compiled unit by unit carries in the file that includes its units), or
    None if it defines none."""
    found = re.search(rf'{re.escape(DIGEST_SYMBOL.format(name=name))}\[65\] = "([0-9a-f]{{64}})"',
                      read_regular_file(source).decode("ascii", "replace"))
    return found.group(1) if found else None


class LibraryCaller(Caller):
    """The :class:`~symdyn.runtime.caller.Caller` of a C module loaded with ctypes, unit
    by unit (:class:`~symdyn.runtime.units.CompiledUnits`): each function's entry points
    are looked up when it is first called, its batch entry point at its first batch (so a
    single call never waits for the blocked kernels).

    Parameters
    ----------
    units : CompiledUnits
    name : str
        The robot's name, the prefix of the library's symbols.
    functions : dict
        The manifest's functions.
    has_params : bool
        Whether the functions take a ``params`` pointer.

    Attributes
    ----------
    library : ctypes.CDLL
        The library of the first unit (the single-state core).
    units : CompiledUnits
    """

    def __init__(self, units, name: str, functions: dict, has_params: bool):
        self.units = units
        self.library = units.first
        self.name = name
        self.integrate = c_integrator(units, symbol(name, "simulate"), has_params)
        self._functions = functions
        self._has_params = has_params
        self._single = {}
        self._batch = {}

    def _argument_count(self, spec: dict) -> int:
        return len(spec["inputs"]) + (1 if self._has_params else 0) + 1

    def _entry(self, function: str, batched: bool):
        entries = self._batch if batched else self._single
        entry = entries.get(function)
        if entry is None:
            spec = self._functions[function]
            count = self._argument_count(spec)
            entry = self.units.function(self._symbol(function, batched))
            entry.argtypes = ([ctypes.c_long] if batched else []) + [ctypes.c_void_p] * count
            entry.restype = ctypes.c_int if spec.get("status") else None
            entries[function] = entry
        return entry

    def wait_compiled(self) -> None:
        self.units.wait_all()

    def library_path(self, function: str, batched: bool = False):
        return self.units.path_of(self._symbol(function, batched))

    def _symbol(self, function: str, batched: bool) -> str:
        """The symbol a call of ``function`` runs (a batch: :func:`batch_symbol`)."""
        return (batch_symbol(self.units, self.name, function) if batched
                else symbol(self.name, function))

    def __call__(self, function, arrays, params, out, batched, threads=1):
        spec = self._functions[function]
        pointers = [_address(a) for a in arrays]
        if params is not None:
            pointers.append(_address(params))
        pointers.append(_address(out))
        if batched:
            batch = self._entry(function, True)
            count = arrays[0].size // arrays[0].shape[-1]
            strides = [a.shape[-1] * 8 for a in arrays] + ([0] if params is not None else [])
            strides.append(out.size // max(count, 1) * 8)

            def work(first, last):
                return batch(last - first, *[pointer + first * stride for pointer, stride
                                             in zip(pointers, strides)]) or 0
            result = run_chunks(count, threads, work) if count else 0
        else:
            result = self._entry(function, False)(*pointers)
        check_status(function, spec, result, f" at {result} state(s)" if batched else "",
                     arrays)
        return result


def batch_symbol(units, name: str, function: str) -> str:
    """The symbol a batch of ``function`` runs: its blocked entry point if a unit has
    one, else its batch."""
    blocked = symbol(name, function, "_blocked")
    return blocked if units.has(blocked) else symbol(name, function, "_batch")
