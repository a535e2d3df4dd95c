"""Load a compiled C module with ctypes and call its single and batched entry points.

Batches go through the blocked entry points (``NAME_FUNC_blocked``, vectorised across
states) where the library has them, else ``NAME_FUNC_batch``; ``threads`` splits them over
a thread pool (ctypes releases the GIL during the call).
"""
from __future__ import annotations

import ctypes

from ..errors import SymdynError
from .integration import c_integrator
from .threads import run_chunks


def _address(array) -> int:
    """The data pointer of a C-contiguous array (``from_buffer`` is about three times
    quicker than ``__array_interface__``; read-only arrays take the slower route)."""
    try:
        return ctypes.addressof(ctypes.c_char.from_buffer(array))
    except (TypeError, ValueError):
        return array.__array_interface__["data"][0]


def check_status(function: str, spec: dict, status, states: str = "") -> None:
    """Raise for a nonzero status of a function whose status counts failed states."""
    if spec.get("status") == "error" and status:
        message = spec.get("status_message") or "failed"
        raise SymdynError(f"{function}: {message}{states}")


def symbols(name: str, functions: dict) -> list:
    """The symbols a library generated for ``name`` must have: ``<name>_<function>`` and,
    for a function with inputs, ``<name>_<function>_batch``."""
    found = []
    for function, spec in functions.items():
        found.append(f"{name}_{function}")
        if spec["inputs"]:
            found.append(f"{name}_{function}_batch")
    return found


def load_library(path, required) -> ctypes.CDLL:
    """``ctypes.CDLL(path)``, with every symbol in ``required``.

    Raises
    ------
    OSError
        If the library does not load.
    AttributeError
        If a symbol is missing.
    """
    library = ctypes.CDLL(str(path))
    for symbol in required:
        getattr(library, symbol)
    return library


def c_caller(library_path, name: str, functions: dict, has_params: bool):
    """A caller ``(function, arrays, params, out, batched)`` over the library's symbols
    (``library_path``: a library file, or a library already loaded with ctypes)."""
    library = (library_path if isinstance(library_path, ctypes.CDLL)
               else ctypes.CDLL(str(library_path)))
    entries = {}
    for function, spec in functions.items():
        count = len(spec["inputs"]) + (1 if has_params else 0) + 1
        single = getattr(library, f"{name}_{function}")
        single.argtypes = [ctypes.c_void_p] * count
        status = ctypes.c_int if spec.get("status") else None
        single.restype = status
        batch = None
        if spec["inputs"]:
            batch = batch_entry(library, name, function)
            batch.argtypes = [ctypes.c_long] + [ctypes.c_void_p] * count
            batch.restype = status
        entries[function] = (single, batch, spec)

    def call(function, arrays, params, out, batched, threads=1):
        single, batch, spec = entries[function]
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
        check_status(function, spec, result, f" at {result} state(s)")
        return result

    call.library = library
    call.integrate = c_integrator(library, name, has_params)
    return call


def batch_entry(library, name: str, function: str):
    """The blocked entry point of ``function`` if the library has one, else its batch."""
    try:
        return getattr(library, f"{name}_{function}_blocked")
    except AttributeError:
        return getattr(library, f"{name}_{function}_batch")
