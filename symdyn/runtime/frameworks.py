"""Loading the modules of the framework backends, ``casadi`` and ``jax``.

A generated ``<name>_casadi.py`` builds ``casadi.Function`` objects from SX; a
``<name>_jax.py`` holds pure ``jax.numpy`` functions.  Each is imported from its file and
wrapped in a caller with the same protocol as the C and numba ones, ``(function, arrays,
params, out, batched, threads) -> status``, so the kind's ``Dynamics`` class evaluates it
numerically (every method, ``linearize`` and ``discretize`` included); the caller's
``native(function)`` gives the framework's own object (a ``casadi.Function``, or the JAX
function) for use inside an NLP or a training loop.

casadi and jax are optional (``symdyn[casadi]``, ``symdyn[jax]``): they are imported here
only, inside the loaders, when that backend is asked for; the rest of symdyn never
imports them.
"""
from __future__ import annotations

import numpy as np

from ..errors import SymdynError
from .c_library import check_status
from .numba_module import import_module_file


def _require(package: str) -> None:
    """Import ``package`` or say how to install it."""
    try:
        __import__(package)
    except ImportError:
        raise SymdynError(f"the {package} backend needs {package}: pip install "
                          f"'symdyn[{package}]'") from None


def _finish(function: str, spec: dict, out: np.ndarray, counts) -> int:
    """The status of a call whose outputs are in ``out``: NaN states of a function whose
    status is ``error`` raise; ``count`` returns the sum of ``counts``."""
    status = spec.get("status")
    if status == "count":
        return int(np.sum(counts))
    if status == "error":
        rows = out.reshape(-1, int(np.prod(spec["shape"], dtype=int)))
        failed = int(np.isnan(rows).any(axis=-1).sum())
        if failed:
            check_status(function, spec, failed, f" at {failed} state(s)" if out.ndim > 1
                         and rows.shape[0] > 1 else "")
    return 0


def casadi_caller(path, functions: dict):
    """A caller over the ``casadi.Function`` objects of the module at ``path``.

    Each Function is built from SX on first use and kept.  A batch is evaluated by
    ``Function.map`` over the states (``"thread"`` parallel for ``threads`` > 1); its
    outputs, column blocks per state, are laid out row-major as the C code's.
    """
    _require("casadi")
    module = import_module_file(path)
    built: dict = {}

    def native(function: str):
        if function not in built:
            built[function] = module.FUNCTIONS[function]()
        return built[function]

    def call(function, arrays, params, out, batched, threads=1):
        spec = functions[function]
        casadi_function = native(function)
        extra = [params] if params is not None else []
        count = int(np.prod(arrays[0].shape[:-1], dtype=int)) if batched else 1
        if batched and count == 0:
            return 0
        if batched:
            flat = [a.reshape(count, a.shape[-1]).T for a in arrays]
            mapped = (casadi_function.map(count, "thread", threads) if threads > 1
                      else casadi_function.map(count))
            results = mapped.call([*flat, *extra])
        else:
            results = casadi_function.call([*arrays, *extra])
        pieces = []
        for result in results:
            array = np.array(result, dtype=np.float64)        # (rows, columns * count)
            rows = array.shape[0]
            pieces.append(array.reshape(rows, count, -1).transpose(1, 0, 2).reshape(count, -1))
        counts = pieces.pop()[:, 0] if spec.get("status") == "count" else 0
        values = np.concatenate(pieces, axis=-1) if len(pieces) > 1 else pieces[0]
        out[...] = values.reshape(out.shape)
        return _finish(function, spec, out, counts)

    call.native = native
    call.module = module
    return call


def jax_caller(path, functions: dict):
    """A caller over the JAX functions of the module at ``path``: each is jitted (and, for
    batches, ``jax.vmap``-ed over the states, the parameters shared) on first use."""
    _require("jax")
    module = import_module_file(path)
    import jax

    single: dict = {}
    mapped: dict = {}

    def native(function: str):
        return module.FUNCTIONS[function]

    def compiled(function, batched, has_params):
        table = mapped if batched else single
        if function not in table:
            pure = module.FUNCTIONS[function]
            if batched:
                axes = (0,) * len(functions[function]["inputs"]) + ((None,) if has_params
                                                                     else ())
                pure = jax.vmap(pure, in_axes=axes)
            table[function] = jax.jit(pure)
        return table[function]

    def call(function, arrays, params, out, batched, threads=1):
        spec = functions[function]
        extra = [params] if params is not None else []
        batch = arrays[0].shape[:-1] if batched else ()
        count = int(np.prod(batch, dtype=int))
        if batched and count == 0:
            return 0
        inputs = [a.reshape(count, a.shape[-1]) for a in arrays] if batched else arrays
        result = compiled(function, batched, bool(extra))(*inputs, *extra)
        parts = list(result) if isinstance(result, tuple) else [result]
        counts = np.asarray(parts.pop()) if spec.get("status") == "count" else 0
        pieces = [np.asarray(part, dtype=np.float64).reshape(count, -1) for part in parts]
        values = np.concatenate(pieces, axis=-1) if len(pieces) > 1 else pieces[0]
        out[...] = values.reshape(out.shape)
        return _finish(function, spec, out, counts)

    call.native = native
    call.module = module
    return call
