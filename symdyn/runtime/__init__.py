"""``symdyn.runtime.load``: compile (C) or import (numba, casadi, jax) a generated module
and wrap it.

A leaf of the package: it imports numpy, ctypes and numba but neither SymPy nor jinja2 nor
the symbolic side, so a controller that loads generated code stays light; casadi and jax
are imported only when their backend is loaded (:mod:`.frameworks`).

>>> dyn = load("generated/puma560", backend="c")        # doctest: +SKIP
>>> dyn.tau(q, dq, ddq)                                  # doctest: +SKIP
"""
from __future__ import annotations

import logging
from pathlib import Path

from .. import registry
from ..errors import SymdynError, bounded_repr
from .c_library import c_caller, load_library, symbols
from .compiler import DEFAULT_FLAGS, build_shared_library, cache_root
from .distributed import origin_of, restore_dynamics
from .dynamics import Dynamics, QuadrotorDynamics
from .extension import accelerate, c_entry_points
from .flags import runtime_flags, with_cpu_key
from .frameworks import casadi_caller, jax_caller
from .manifest import ManifestError, read_manifest, verify_sources
from .numba_bridge import NumbaBridges
from .numba_module import module_alias, numba_caller

log = logging.getLogger(__name__)

#: The compiled backends (what ``verify`` and ``simulate`` run on).
BACKENDS = ("c", "numba")
#: The framework backends: modules for CasADi and JAX (optional extras).
FRAMEWORK_BACKENDS = {"casadi": casadi_caller, "jax": jax_caller}

registry.register("manipulator", dynamics=Dynamics)
registry.register("quadrotor", dynamics=QuadrotorDynamics)


def _folder_of(path_or_name) -> Path:
    """A generated folder as given, or the one the composition root makes for a robot name
    or robot file (``registry.HOOKS["generated_folder"]``: derived and emitted into the
    cache once)."""
    folder = Path(path_or_name)
    try:
        is_folder = folder.is_dir()
    except (OSError, ValueError):                    # a name too long for a path, say
        is_folder = False
    if is_folder:
        if not (folder / "manifest.json").exists():
            raise SymdynError(f"{folder} has no manifest.json; emit the robot first")
        return folder
    make = registry.HOOKS.get("generated_folder")
    if make is None:
        raise SymdynError(f"{folder} is not a folder of generated code")
    return make(path_or_name)


def load(path_or_name, backend: str = "c", compiler: str | None = None,
         flags=None, cache_dir=None, extension: bool = True) -> Dynamics:
    """Load generated dynamics.

    Parameters
    ----------
    path_or_name : str or os.PathLike
        A folder written by :func:`symdyn.emit` (``generated/puma560``), or a bundled robot
        name / robot file, which is derived and emitted into the cache on first use (that
        step imports the symbolic side).
    backend : {"c", "numba", "casadi", "jax"}
        ``"casadi"`` and ``"jax"`` need those packages (``symdyn[casadi]``, ``symdyn[jax]``)
        and a folder emitted with ``--target casadi`` / ``jax``; the module's own objects
        are ``dyn.casadi_function(name)`` / ``dyn.jax_function(name)``, and the methods
        (``dyn.fd(q, dq, tau)``, ...) evaluate them numerically.
    compiler : str, optional
        C compiler (default ``$CC`` or ``cc``).
    flags : tuple of str, optional
        C compiler flags (default :func:`~symdyn.runtime.flags.runtime_flags`:
        ``-O3 -std=c99 -fPIC -shared``, the value-preserving vectorisation flags and
        ``-march=native``, the CPU's identity joining the cache key).
    cache_dir : path, optional
        Where compiled libraries are cached (default :func:`cache_root`).
    extension : bool
        Call through the compiled extension ``symdyn_native`` (:mod:`.extension`) where it
        can be built; ``False``: ctypes / numba dispatchers only.

    Returns
    -------
    Dynamics
        The class of the manifest's model kind (``Dynamics``, ``QuadrotorDynamics``).

    Raises
    ------
    ManifestError
        If the manifest is not valid, or a source file of ``backend`` does not have the
        sha256 the manifest lists (edited, or left from another emission): the folder is
        checked once here, never per call.
    CompilationError
        If the C code does not compile.
    """
    if backend not in BACKENDS and backend not in FRAMEWORK_BACKENDS:
        raise SymdynError(f"unknown backend {bounded_repr(backend)}; expected one of "
                          f"{', '.join((*BACKENDS, *FRAMEWORK_BACKENDS))}")
    given_flags = flags
    folder = _folder_of(path_or_name)
    manifest = read_manifest(folder)
    name = manifest["robot"]
    functions = manifest["functions"]
    parameters = manifest["parameters"]
    cache = Path(cache_dir) if cache_dir else None
    if backend == "c":
        source, _ = verify_sources(folder, manifest, [f"{name}_dynamics.c",
                                                      f"{name}_dynamics.h"], "c")
        flags = runtime_flags(compiler) if flags is None else with_cpu_key(tuple(flags))
        required = symbols(name, functions)
        _, library = build_shared_library(source, name, compiler, flags, cache,
                                          check=lambda path: load_library(path, required))
        caller = c_caller(library, name, functions, bool(parameters))
        entry_points = c_entry_points(caller.library, name)
    elif backend in FRAMEWORK_BACKENDS:
        module, = verify_sources(folder, manifest, [f"{name}_{backend}.py"], backend)
        caller = FRAMEWORK_BACKENDS[backend](module, functions)
        entry_points = None
    else:
        module, = verify_sources(folder, manifest, [f"{name}_numba.py"], "numba")
        caller = numba_caller(module, functions)
        entry_points = NumbaBridges(module, module_alias(module), functions,
                                    len(parameters), (cache or cache_root()) / "numba"
                                    ).entry_points
    if entry_points is not None:
        caller = accelerate(caller, functions, len(parameters), entry_points, compiler, cache,
                            extension)
    kind = registry.slot(registry.kind_of(manifest), "dynamics", "loading generated code")
    dynamics = kind(name, manifest["dof"], parameters, functions, backend, caller)
    dynamics._origin = {"restore": restore, "state": origin_of(
        folder, name, backend, compiler, given_flags, cache, extension)}
    return dynamics


def restore(state: dict) -> Dynamics:
    """Load a pickled module again (``pickle`` calls this; see :mod:`.distributed`)."""
    return restore_dynamics(state, load)


__all__ = ["BACKENDS", "DEFAULT_FLAGS", "FRAMEWORK_BACKENDS", "Dynamics", "ManifestError", "QuadrotorDynamics",
           "cache_root", "load", "restore"]
