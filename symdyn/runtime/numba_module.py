"""Import a generated numba module from its file and call its functions."""
from __future__ import annotations

import hashlib
import importlib.util
import sys
from pathlib import Path

import numpy as np

from ..files import read_regular_file
from .c_library import check_status
from .caller import Caller
from .threads import run_chunks


def module_alias(path: Path) -> str:
    """The ``sys.modules`` name a generated module file is always registered under."""
    path = Path(path).resolve()
    digest = hashlib.sha256(read_regular_file(path)).hexdigest()[:12]
    return f"symdyn_generated_{path.stem}_{digest}"


def import_module_file(path: Path):
    """Import a generated numba module from ``path`` (no sys.path edits).

    numba's on-disk cache re-imports a module by the name it was compiled under, so the
    module is registered under its plain file stem (``puma560_numba``, the name a user gets
    by a normal import) whenever that name is free or already holds this very file, and
    always also under an alias derived from its content.
    """
    path = Path(path).resolve()
    alias = module_alias(path)
    if alias in sys.modules:
        return sys.modules[alias]
    existing = sys.modules.get(path.stem)
    stem_free = existing is None
    module_name = path.stem if stem_free else alias
    module = executed_module(module_name, path)
    sys.modules[alias] = module
    return module


def executed_module(name: str, path: Path):
    """The module of the file ``path`` imported under ``name``: registered in
    ``sys.modules`` first (numba's cache and the module's own imports find it there) and
    removed again if running it fails."""
    specification = importlib.util.spec_from_file_location(name, path)
    module = importlib.util.module_from_spec(specification)
    sys.modules[name] = module
    try:
        specification.loader.exec_module(module)
    except BaseException:
        del sys.modules[name]
        raise
    return module


class NumbaCaller(Caller):
    """The :class:`~symdyn.runtime.caller.Caller` of a generated numba module.

    A function with ``status`` "count" returns the sum of its per-state statuses (batches
    run state by state through ``FUNC_into``); one with ``status`` "error" raises when a
    state failed (its outputs are NaN, which is how a batch reports it).

    Parameters
    ----------
    module : module
        The imported module (:func:`import_module_file`).
    functions : dict
        The manifest's functions.

    Attributes
    ----------
    module : module
    """

    def __init__(self, module, functions: dict):
        self.module = module
        self.functions = functions
        self._into = {function: getattr(module, f"{function}_into") for function in functions}

    def __call__(self, function, arrays, params, out, batched, threads=1):
        spec = self.functions[function]
        extra = [params] if params is not None else []
        if not batched:
            status = self._into[function](*arrays, *extra, out.reshape(-1))
            if status:
                check_status(function, spec, status, "", arrays)
            return status
        flat_inputs = [a.reshape(-1, a.shape[-1]) for a in arrays]
        if spec.get("status") == "count":
            flat = out.reshape(-1, out.shape[-1])
            return sum(self._into[function](*rows, *extra, target)
                       for *rows, target in zip(*flat_inputs, flat))
        batch = getattr(self.module, f"{function}_batch")

        def work(first, last):
            result = batch(*[a[first:last] for a in flat_inputs], *extra)
            out[first:last] = result.reshape(out[first:last].shape)
            return 0
        if len(flat_inputs[0]):
            run_chunks(len(flat_inputs[0]), threads, work)
        if spec.get("status") != "error":
            return 0
        failed = int(np.isnan(out.reshape(len(flat_inputs[0]), -1)).any(axis=-1).sum())
        check_status(function, spec, failed, f" at {failed} state(s)", arrays)
        return failed
