"""Import a generated numba module from its file and call its functions."""
from __future__ import annotations

import hashlib
import importlib.util
import sys
from pathlib import Path

import numpy as np

from ..errors import SymdynError


def import_module_file(path: Path):
    """Import a generated numba module from ``path`` (no sys.path edits).

    numba's on-disk cache re-imports a module by the name it was compiled under, so the
    module is registered under its plain file stem (``puma560_numba``, the name a user gets
    by a normal import) whenever that name is free or already holds this very file, and
    always also under an alias derived from its content.
    """
    path = Path(path).resolve()
    digest = hashlib.sha256(path.read_bytes()).hexdigest()[:12]
    alias = f"symdyn_generated_{path.stem}_{digest}"
    if alias in sys.modules:
        return sys.modules[alias]
    existing = sys.modules.get(path.stem)
    stem_free = existing is None
    module_name = path.stem if stem_free else alias
    specification = importlib.util.spec_from_file_location(module_name, path)
    module = importlib.util.module_from_spec(specification)
    sys.modules[module_name] = module
    try:
        specification.loader.exec_module(module)
    except BaseException:
        del sys.modules[module_name]
        raise
    sys.modules[alias] = module
    return module


def numba_caller(path: Path):
    module = import_module_file(path)

    def call(function, arrays, params, out, batched):
        arguments = list(arrays) + ([params] if params is not None else [])
        if batched and function == "rotor_speeds":
            into = getattr(module, f"{function}_into")
            flat = out.reshape(-1, out.shape[-1])
            extra = [params] if params is not None else []
            return sum(into(row, *extra, target) for row, target in
                       zip(arrays[0].reshape(-1, arrays[0].shape[-1]), flat))
        status = 0
        if batched:
            flat_inputs = [a.reshape(-1, a.shape[-1]) for a in arrays]
            arguments = flat_inputs + ([params] if params is not None else [])
            result = getattr(module, f"{function}_batch")(*arguments)
            out[...] = result.reshape(out.shape)
        else:
            into = getattr(module, f"{function}_into")
            status = into(*arguments, out.reshape(-1))
            if function == "fd" and status:
                raise SymdynError("fd: the mass matrix is not positive definite")
        if function == "fd" and batched and np.isnan(out).any():
            raise SymdynError("fd: the mass matrix is not positive definite at "
                              f"{int(np.isnan(out).any(axis=-1).sum())} state(s)")
        return status

    call.module = module
    return call
