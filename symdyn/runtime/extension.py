"""The compiled extension that makes a single call from Python about as cheap as from C.

``symdyn_native`` (``native/symdyn_native.c``, a CPython extension module using the C API
and numpy's) is compiled once into the cache, keyed like every compiled file by its
source, the compiler and the flags, which name the Python ABI and the numpy version (so a
new Python or numpy gets its own build).  It calls a generated function's entry points by
address: the C library's ``NAME_FUNC`` and ``NAME_FUNC_blocked`` (or ``_batch``), or the
numba module's cfunc bridges (:mod:`.numba_bridge`), with the checks a call needs done in C
and everything unusual handed back to the Python implementation.

Without Python's headers (a Debian or Ubuntu system without ``python3-dev``), without a C
compiler (numba backend) or with ``SYMDYN_NO_EXTENSION=1`` in the environment, loading
works as before through ctypes / the numba dispatchers, after a one-line notice.
"""
from __future__ import annotations

import importlib.machinery
import importlib.util
import logging
import os
import sys
import sysconfig
import threading
from functools import lru_cache
from pathlib import Path

from ..errors import CompilationError, SymdynError
from .c_library import check_status, status_message, symbol
from .caller import Caller, EntryPoints
from .compiler import compile_shared_library, find_compiler

log = logging.getLogger(__name__)

NATIVE_SOURCE = Path(__file__).resolve().parent / "native" / "symdyn_native.c"
EXTENSION_FLAGS = ("-O2", "-std=c11", "-fPIC", "-shared", "-pthread", "-ffp-contract=off")
STATUS_KINDS = {None: 0, "error": 1, "count": 2}

_noticed: set = set()
_lock = threading.Lock()


def notice(reason: str) -> None:
    """Say once per process, in one line on stderr, why calls go through the slower route:
    a warning of this module's logger, which Python's last-resort handler prints when the
    application has configured no logging (the package's logger has a NullHandler)."""
    if reason in _noticed:
        return
    _noticed.add(reason)
    if _configured(log):
        log.warning("symdyn: %s", reason)
    elif logging.lastResort is not None:
        logging.lastResort.handle(log.makeRecord(log.name, logging.WARNING, __file__, 0,
                                                 "symdyn: %s", (reason,), None))


def _configured(logger) -> bool:
    """Whether a handler other than a NullHandler would see the logger's records."""
    while logger is not None:
        if any(not isinstance(h, logging.NullHandler) for h in logger.handlers):
            return True
        if not logger.propagate:
            return False
        logger = logger.parent
    return False


def headers():
    """``(Python include folder, numpy include folder)``, or a string saying what is
    missing."""
    include = sysconfig.get_paths().get("include") or ""
    if not (Path(include) / "Python.h").is_file():
        return (f"the Python headers are missing ({Path(include) / 'Python.h'}), so generated "
                "functions are called through ctypes / numba dispatchers, about 10x slower "
                "per single call; install them (Debian/Ubuntu: python3-dev)")
    import numpy
    numpy_include = numpy.get_include()
    if not (Path(numpy_include) / "numpy" / "arrayobject.h").is_file():
        return (f"numpy's headers are missing ({numpy_include}); generated functions are "
                "called through ctypes / numba dispatchers (reinstall numpy)")
    return include, numpy_include


def _build_flags(include: str, numpy_include: str) -> tuple:
    import numpy
    abi = sysconfig.get_config_var("EXT_SUFFIX") or sys.implementation.cache_tag
    platform = ("-undefined", "dynamic_lookup") if sys.platform == "darwin" else ()
    return EXTENSION_FLAGS + platform + (
        "-I", include, "-I", numpy_include,
        f"-DSYMDYN_PYTHON_ABI={abi.strip('.').replace('.', '_').replace('-', '_')}",
        f"-DSYMDYN_PYTHON_VERSION={sys.hexversion:#x}",
        f"-DSYMDYN_NUMPY_VERSION={numpy.__version__.replace('.', '_').replace('+', '_')}")


def _import(path: Path):
    loader = importlib.machinery.ExtensionFileLoader("symdyn_native", str(path))
    specification = importlib.util.spec_from_file_location("symdyn_native", str(path),
                                                           loader=loader)
    module = importlib.util.module_from_spec(specification)
    loader.exec_module(module)
    return module


@lru_cache(maxsize=8)
def native_module(compiler: str | None = None, cache_dir: Path | None = None):
    """The ``symdyn_native`` module (compiled into the cache on first use), or None after
    a one-line notice when it cannot be built here."""
    if os.environ.get("SYMDYN_NO_EXTENSION", "").strip() not in ("", "0"):
        return None
    if not NATIVE_SOURCE.is_file():
        notice(f"{NATIVE_SOURCE} is missing (reinstall symdyn); generated functions are "
               "called through ctypes / numba dispatchers")
        return None
    found = headers()
    if isinstance(found, str):
        notice(found)
        return None
    try:
        find_compiler(compiler)
    except CompilationError:
        notice("no C compiler, so numba functions are called through numba's dispatchers "
               "(slower single calls); install gcc or clang, or set CC")
        return None
    flags = _build_flags(*found)
    for attempt in (1, 2):
        try:
            path = compile_shared_library(NATIVE_SOURCE, "symdyn_native", compiler, flags,
                                          cache_dir)
        except CompilationError as error:
            log.debug("%s", error)
            notice("the symdyn_native extension did not compile, so generated functions "
                   f"are called through ctypes / numba dispatchers: {str(error).splitlines()[0]}")
            return None
        try:
            return _import(path)
        except (ImportError, OSError) as error:
            if attempt == 2:
                notice(f"the symdyn_native extension ({path}) does not load ({error}); "
                       "generated functions are called through ctypes / numba dispatchers")
                return None
            log.info("rebuilding %s, which does not load: %s", path, error)
            try:
                path.unlink()
            except OSError:
                return None
    return None


class CEntryPoints(EntryPoints):
    """``entry_points(function)`` of a generated C module loaded unit by unit
    (:class:`~symdyn.runtime.units.CompiledUnits`): the addresses of ``NAME_FUNC`` and of
    ``NAME_FUNC_blocked`` (else ``NAME_FUNC_batch``).  A blocked entry point whose unit is
    still compiling is given as None (batches then take the slower route, which waits for
    it, :meth:`wait_batch`), and :meth:`when_batch_ready` binds it once it is there."""

    def __init__(self, units, name: str):
        self.units = units
        self.name = name

    def _blocked(self, function: str):
        blocked = symbol(self.name, function, "_blocked")
        return blocked if self.units.has(blocked) else None

    def __call__(self, function: str):
        single = self.units.address(symbol(self.name, function))
        if single is None:
            raise SymdynError(f"the compiled library has no function "
                              f"{symbol(self.name, function)}")
        blocked = self._blocked(function)
        if blocked is None:
            batch = self.units.address(symbol(self.name, function, "_batch"))
        else:
            batch = self.units.address(blocked) if self.units.ready(blocked) else None
        return single, batch, self.units

    def when_batch_ready(self, function: str, callback) -> None:
        """``callback(address)`` once the blocked entry point of ``function`` is loaded
        (nothing for a function whose batch is in the single-state unit)."""
        blocked = self._blocked(function)
        if blocked is not None:
            self.units.when_ready(blocked, callback)

    def wait_batch(self, function: str) -> None:
        """Wait for (and build, if not started) the unit of ``function``'s batch."""
        blocked = self._blocked(function)
        if blocked is not None:
            self.units.function(blocked)


def signature_text(function: str, spec: dict, parts: bool = False) -> str:
    """The docstring of a direct function, with the text signature ``inspect`` reads."""
    inputs = ", ".join(spec["inputs"])
    separator = ", " if inputs else ""
    if parts:
        return (f"{function}($self, {inputs}{separator}params=None, *, threads=None)\n"
                f"--\n\n{spec.get('description', '')}.\n\nInputs of shape (n,) or (N, n); "
                "returns a tuple of arrays (views of one output); threads= for batches.")
    return (f"{function}($self, {inputs}{separator}params=None, *, out=None, threads=None)\n"
            f"--\n\n{spec.get('description', '')}.\n\nInputs of shape (n,) or (N, n); "
            "out= an array to write into; threads= for batches.")


class NativeCaller(Caller):
    """The :class:`~symdyn.runtime.caller.Caller` through ``symdyn_native``, in front of
    the caller it speeds up (ctypes or numba), whose batched simulation it keeps.

    Parameters
    ----------
    base : Caller
        The caller it stands in front of.
    native : module
        ``symdyn_native``.
    functions : dict
        The manifest's functions.
    parameter_count : int
    entry_points : EntryPoints
        ``entry_points(function) -> (single address, batch address or None, keep-alive)``;
        called when a function is first used (numba compiles its bridges then); a batch
        entry point given as None is bound when it is ready
        (:meth:`~symdyn.runtime.caller.EntryPoints.when_batch_ready`), and a batch waits for
        it (:meth:`~symdyn.runtime.caller.EntryPoints.wait_batch`).
    """

    def __init__(self, base, native, functions: dict, parameter_count: int,
                 entry_points: EntryPoints):
        self.base = base
        self.integrate = base.integrate
        self.native = native
        self.functions = functions
        self.parameter_count = parameter_count
        self.entry_points = entry_points
        self._specs = {}

    def _spec(self, function: str, fallback, parts=None):
        spec = self.functions[function]
        extra = {} if parts is None else {"parts": tuple(
            (int(offset), tuple(int(extent) for extent in shape)) for offset, shape in parts)}

        def binder(native_spec):
            single, batch, owner = self.entry_points(function)
            native_spec.bind(single, batch, owner)
            if batch is None:
                self.entry_points.when_batch_ready(function, lambda address: native_spec.bind(
                    single, address, owner))

        def failure(inputs, status, batched):
            return status_message(function, spec, inputs,
                                  f" at {status} state(s)" if batched else "")

        return self.native.Spec(
            single=None, batch=None, returns_int=bool(spec.get("status")),
            sizes=tuple(int(size) for size in (spec.get("sizes") or [])),
            parameter_count=self.parameter_count if self.parameter_count else -1,
            shape=tuple(int(extent) for extent in spec["shape"]),
            status=STATUS_KINDS.get(spec.get("status"), 0), name=function,
            failure=failure, error=SymdynError, fallback=fallback, binder=binder, owner=None,
            doc=signature_text(function, spec, parts is not None), **extra)

    def __call__(self, function, arrays, params, out, batched, threads=1):
        spec = self._specs.get(function)
        if spec is None:
            with _lock:
                spec = self._specs.get(function) or self._spec(function, _no_fallback)
                self._specs[function] = spec
        if batched:
            self.entry_points.wait_batch(function)
        status = spec.run(tuple(arrays), params, out, threads)
        check_status(function, self.functions[function], status,
                     f" at {status} state(s)" if batched else "", arrays)
        return status

    def wait_compiled(self) -> None:
        self.base.wait_compiled()

    def library_path(self, function: str, batched: bool = False):
        return self.base.library_path(function, batched)

    def direct(self, function: str, fallback, parts=None):
        """The compiled function itself (a builtin) for ``function``, handing whatever it
        does not take on the fast path to ``fallback`` (the Python method).  ``parts``:
        ``[(offset, shape), ...]`` within one state's flat output, to return a tuple of
        views of it instead (each (shape) or (N, shape))."""
        if len(self.functions[function]["inputs"]) > self.native.MAX_INPUTS:
            return None
        return self.native.function(self._spec(function, fallback, parts))


def _no_fallback(*arguments, **keywords):
    raise SymdynError("internal error: the checked call was given arrays it cannot take")


def accelerate(base: Caller, functions: dict, parameter_count: int, entry_points,
               compiler: str | None = None, cache_dir: Path | None = None,
               enabled=True) -> Caller:
    """``base`` behind :class:`NativeCaller` if the extension can be used here, else
    ``base`` itself."""
    if not enabled:
        return base
    native = native_module(compiler, cache_dir)
    if native is None:
        return base
    return NativeCaller(base, native, functions, parameter_count, entry_points)
