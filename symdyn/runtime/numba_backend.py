"""Import a generated numba module from its file and call its functions."""
from __future__ import annotations

import hashlib
import importlib.util
import sys
from pathlib import Path

import numpy as np

from ..errors import SymdynError


def import_module_file(path: Path):
    """Import ``path`` as a module with a name derived from its content (no sys.path edits)."""
    path = Path(path)
    digest = hashlib.sha256(path.read_bytes()).hexdigest()[:12]
    module_name = f"symdyn_generated_{path.stem}_{digest}"
    if module_name in sys.modules:
        return sys.modules[module_name]
    specification = importlib.util.spec_from_file_location(module_name, path)
    module = importlib.util.module_from_spec(specification)
    sys.modules[module_name] = module
    try:
        specification.loader.exec_module(module)
    except BaseException:
        del sys.modules[module_name]
        raise
    return module


def numba_caller(path: Path):
    module = import_module_file(path)

    def call(function, arrays, params, out, batched):
        arguments = list(arrays) + ([params] if params is not None else [])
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

    call.module = module
    return call
