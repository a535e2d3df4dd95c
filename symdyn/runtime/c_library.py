"""Load a compiled C module with ctypes and call its single and batched entry points.

Batches go through the blocked entry points (``NAME_FUNC_blocked``, vectorised across
states) where the library has them, else ``NAME_FUNC_batch``; ``threads`` splits them over
a thread pool (ctypes releases the GIL during the call).
"""
from __future__ import annotations

import ctypes

import numpy as np

from ..errors import SymdynError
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


def open_library(path, name: str) -> ctypes.CDLL:
    """``ctypes.CDLL(path)`` of a library generated for ``name``: what the compile cache
    checks a library with.

    Raises
    ------
    OSError
        If the library does not load.
    AttributeError
        If it lacks ``NAME_manifest_digest`` (not a library symdyn generated for ``name``).
    """
    library = ctypes.CDLL(str(path))
    getattr(library, DIGEST_SYMBOL.format(name=name))
    return library


def carried_digest(library: ctypes.CDLL, name: str):
    """The manifest digest a generated library carries (``NAME_manifest_digest``), or None
    if it has none."""
    try:
        text = (ctypes.c_char * 65).in_dll(library, DIGEST_SYMBOL.format(name=name))
    except ValueError:                                  # ctypes: the symbol is missing
        return None
    return text.value.decode("ascii", "replace")


def missing_symbols(library: ctypes.CDLL, required) -> list:
    """The symbols of ``required`` that ``library`` lacks."""
    return [symbol for symbol in required if not hasattr(library, symbol)]


class LibraryCaller(Caller):
    """The :class:`~symdyn.runtime.caller.Caller` of a C library loaded with ctypes.

    Parameters
    ----------
    library : ctypes.CDLL
    name : str
        The robot's name, the prefix of the library's symbols.
    functions : dict
        The manifest's functions.
    has_params : bool
        Whether the functions take a ``params`` pointer.

    Attributes
    ----------
    library : ctypes.CDLL
    """

    def __init__(self, library: ctypes.CDLL, name: str, functions: dict, has_params: bool):
        self.library = library
        self.integrate = c_integrator(library, name, has_params)
        self._entries = {}
        for function, spec in functions.items():
            count = len(spec["inputs"]) + (1 if has_params else 0) + 1
            single = getattr(library, symbol(name, function))
            single.argtypes = [ctypes.c_void_p] * count
            status = ctypes.c_int if spec.get("status") else None
            single.restype = status
            batch = None
            if spec["inputs"]:
                batch = batch_entry(library, name, function)
                batch.argtypes = [ctypes.c_long] + [ctypes.c_void_p] * count
                batch.restype = status
            self._entries[function] = (single, batch, spec)

    def __call__(self, function, arrays, params, out, batched, threads=1):
        single, batch, spec = self._entries[function]
        pointers = [_address(a) for a in arrays]
        if params is not None:
            pointers.append(_address(params))
        pointers.append(_address(out))
        if batched:
            count = arrays[0].size // arrays[0].shape[-1]
            strides = [a.shape[-1] * 8 for a in arrays] + ([0] if params is not None else [])
            strides.append(out.size // max(count, 1) * 8)

            def work(first, last):
                return batch(last - first, *[pointer + first * stride for pointer, stride
                                             in zip(pointers, strides)]) or 0
            result = run_chunks(count, threads, work) if count else 0
        else:
            result = single(*pointers)
        check_status(function, spec, result, f" at {result} state(s)" if batched else "",
                     arrays)
        return result


def batch_entry(library, name: str, function: str):
    """The blocked entry point of ``function`` if the library has one, else its batch."""
    try:
        return getattr(library, symbol(name, function, "_blocked"))
    except AttributeError:
        return getattr(library, symbol(name, function, "_batch"))
