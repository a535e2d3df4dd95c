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

    def native(self, function: str, target: str = "vm"):
        """The ``casadi.Function`` of ``function`` built for ``target`` (``"vm"``: CasADi's
        virtual machine; ``"c"``: ``generate()`` and a C compiler, the module's
        ``TARGETS``)."""
        targets = getattr(self.module, "TARGETS", ("vm",))
        if target not in targets:
            raise SymdynError(f"casadi target {target!r}: expected one of "
                              f"{', '.join(targets)} (a module emitted before targets "
                              "has 'vm' only; emit it again)")
        key = (function, target)
        if key not in self._built:
            builder = self.module.FUNCTIONS[function]
            self._built[key] = builder() if target == "vm" else builder(target=target)
        return self._built[key]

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
    classic fusion emitters, 512-bit vectors where the CPU has them) where it has one."""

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


def c_jax_function(dynamics, function: str):
    """Generated ``function`` of a C module as a JAX function (opt-in, CPU only).

    The result calls ``dynamics`` (a module loaded with ``backend="c"``) through
    ``jax.pure_callback``: ``jax.jit`` and ``jax.vmap`` compose with it (a vmapped call
    hands the whole batch, shape (..., size), to the C blocked batch in one call), and
    for ``tau`` and ``fd`` first derivatives are defined by ``jax.custom_jvp`` from the
    emitted analytic ones, so ``jax.jacfwd``, ``jax.jacrev`` and ``jax.grad`` work:

    * ``tau(q, dq, ddq)``: d tau = (dtau/dq) dq' + (dtau/ddq) dq'' + M ddq' (``dtau``, ``M``);
    * ``fd(q, dq, tau)``: d ddq = (ddq/dq) q' + (ddq/ddq) dq' + M^-1 tau' (``dfd``).

    It differs from the pure ``jax.numpy`` functions of ``backend="jax"``, so it is never
    a default: it runs on the host CPU only (on a GPU each call copies its inputs to the
    host), XLA cannot fuse through it, it cannot be exported or serialised with
    ``jax.export``, derivatives of other functions and second derivatives raise, and a
    state where ``fd``'s M is not positive definite raises (the C status) instead of
    giving NaN.  Robots with free parameters are not supported here.

    Parameters
    ----------
    dynamics : Dynamics
        A module loaded with ``symdyn.runtime.load(folder, backend="c")``.
    function : str
        A generated function's name, e.g. ``"fd"``.

    Returns
    -------
    callable
        ``f(*inputs)`` with 1-D inputs (or batches under ``jax.vmap``) returning a float64
        ``jax.Array`` of ``dynamics.call(function, ...)``'s shape.
    """
    _require("jax")
    import jax.numpy as jnp

    _check_c_module(dynamics, function)
    shape = dynamics.output_shape(function)
    evaluate = _host_function(dynamics, function)

    def plain(*inputs):
        inputs = [jnp.asarray(x, dtype=jnp.float64) for x in inputs]
        flat = evaluate(*inputs)
        return flat.reshape(flat.shape[:-1] + shape)

    derivative = {"tau": "dtau", "fd": "dfd"}.get(function)
    if derivative not in dynamics.function_names:
        return plain
    return _with_analytic_jvp(dynamics, function, plain, derivative)


def _check_c_module(dynamics, function: str) -> None:
    """One SymdynError unless ``dynamics`` is a C module with ``function`` and no free
    parameters (what :func:`c_jax_function` supports)."""
    if dynamics.backend != "c":
        raise SymdynError(f"{dynamics.name}: c_jax_function needs a module loaded with "
                          f"backend='c', not {dynamics.backend!r}")
    if function not in dynamics.function_names:
        raise SymdynError(f"{dynamics.name} has no generated function {function!r}")
    if dynamics.param_names:
        raise SymdynError(f"{dynamics.name} has free parameters: c_jax_function does not "
                          "support them yet (use backend='jax')")


def _host_function(dynamics, name: str):
    """``name`` of the C module ``dynamics`` through ``jax.pure_callback``: inputs of
    shape (..., size_k), a float64 output of shape (..., size), the flat output; under
    ``jax.vmap`` the whole batch goes to one C call (``vmap_method="broadcast_all"``)."""
    import jax
    import jax.numpy as jnp
    size = int(np.prod(dynamics.output_shape(name), dtype=int))

    def evaluate(*arrays):
        arrays = [np.asarray(a, dtype=np.float64) for a in arrays]
        return np.asarray(dynamics.call(name, *arrays), dtype=np.float64).reshape(
            arrays[0].shape[:-1] + (size,))

    def call(*inputs):
        batch = jnp.broadcast_shapes(*(jnp.shape(x)[:-1] for x in inputs))
        result = jax.ShapeDtypeStruct(batch + (size,), jnp.float64)
        return jax.pure_callback(evaluate, result, *inputs, vmap_method="broadcast_all")
    return call


def _with_analytic_jvp(dynamics, function: str, plain, derivative: str):
    """``plain`` (``tau`` or ``fd`` of :func:`c_jax_function`) with a ``jax.custom_jvp``
    from the emitted first derivatives ``derivative``, read by the manifest's output parts
    (``dtau``: dtau/dq, dtau/dv, with M for the acceleration; ``dfd``: ddq, then ddq/dq,
    ddq/dv, M^-1): tangent = A_q q' + A_dq dq' + A_last last'."""
    import jax
    import jax.numpy as jnp
    derivatives = _host_function(dynamics, derivative)
    parts = dynamics.output_parts(derivative)
    mass = _host_function(dynamics, "M") if function == "tau" else None
    mass_shape = dynamics.output_shape("M") if function == "tau" else None

    def part(flat, offset, size, shape):
        return flat[..., offset:offset + size].reshape(flat.shape[:-1] + shape)

    def mass_matrix(q):
        flat = mass(q)
        return flat.reshape(flat.shape[:-1] + mass_shape)

    @jax.custom_jvp
    def differentiable(q, dq, last):
        return plain(q, dq, last)

    @differentiable.defjvp
    def _(primals, tangents):
        q, dq, last = (jnp.asarray(x, dtype=jnp.float64) for x in primals)
        flat = derivatives(q, dq, last)
        blocks = [part(flat, layout.offset, layout.size, layout.shape) for layout in parts]
        if function == "tau":                                    # dtau/dq, dtau/dv; M
            value = plain(q, dq, last)
            blocks.append(mass_matrix(q))
        else:                                                    # ddq; ddq/dq, /dv, /dtau
            value = blocks.pop(0)
        tangent = sum(jnp.einsum("...ij,...j->...i", block, direction)
                      for block, direction in zip(blocks, tangents))
        return value, tangent

    return differentiable
