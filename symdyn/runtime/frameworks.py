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
from .caller import Caller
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


class CasadiCaller(Caller):
    """A caller over the ``casadi.Function`` objects of the module at ``path``.

    Each Function is built from SX on first use and kept.  A batch is evaluated by
    ``Function.map`` over the states (``"thread"`` parallel for ``threads`` > 1); its
    outputs, column blocks per state, are laid out row-major as the C code's.
    """

    def __init__(self, path, functions: dict):
        _require("casadi")
        self.module = import_module_file(path)
        self.functions = functions
        self._built: dict = {}

    def native(self, function: str):
        """The ``casadi.Function`` of ``function``."""
        if function not in self._built:
            self._built[function] = self.module.FUNCTIONS[function]()
        return self._built[function]

    def __call__(self, function, arrays, params, out, batched, threads=1):
        spec = self.functions[function]
        casadi_function = self.native(function)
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


class JaxCaller(Caller):
    """A caller over the JAX functions of the module at ``path``: each is jitted (and, for
    batches, ``jax.vmap``-ed over the states, the parameters shared) on first use, by the
    module's own ``jit`` (``jax.jit`` with the module's ``COMPILER_OPTIONS``: XLA:CPU's
    classic fusion emitters) where it has one."""

    def __init__(self, path, functions: dict):
        _require("jax")
        self.module = import_module_file(path)
        self.functions = functions
        self._compiled: dict = {}

    def native(self, function: str):
        """The pure ``jax.numpy`` function of ``function`` (not jitted)."""
        return self.module.FUNCTIONS[function]

    def _jitted(self, function, batched, has_params):
        import jax
        key = (function, batched)
        if key not in self._compiled:
            pure = self.module.FUNCTIONS[function]
            if batched:
                axes = (0,) * len(self.functions[function]["inputs"]) + (
                    (None,) if has_params else ())
                pure = jax.vmap(pure, in_axes=axes)
            self._compiled[key] = getattr(self.module, "jit", jax.jit)(pure)
        return self._compiled[key]

    def __call__(self, function, arrays, params, out, batched, threads=1):
        spec = self.functions[function]
        extra = [params] if params is not None else []
        batch = arrays[0].shape[:-1] if batched else ()
        count = int(np.prod(batch, dtype=int))
        if batched and count == 0:
            return 0
        inputs = [a.reshape(count, a.shape[-1]) for a in arrays] if batched else arrays
        result = self._jitted(function, batched, bool(extra))(*inputs, *extra)
        parts = list(result) if isinstance(result, tuple) else [result]
        counts = np.asarray(parts.pop()) if spec.get("status") == "count" else 0
        pieces = [np.asarray(part, dtype=np.float64).reshape(count, -1) for part in parts]
        values = np.concatenate(pieces, axis=-1) if len(pieces) > 1 else pieces[0]
        out[...] = values.reshape(out.shape)
        return _finish(function, spec, out, counts)


#: The framework backends' callers, by backend name.
FRAMEWORK_CALLERS = {"casadi": CasadiCaller, "jax": JaxCaller}
