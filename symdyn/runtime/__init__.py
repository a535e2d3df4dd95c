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
from .c_library import LibraryCaller, carried_digest, carried_digest_text, symbols
from .caller import Caller
from .compiler import DEFAULT_FLAGS, cache_root
from .distributed import origin_of, restore_dynamics
from .dynamics import Dynamics, QuadrotorDynamics
from .extension import CEntryPoints, accelerate
from .flags import runtime_flags, unit_flags, with_cpu_key
from .frameworks import FRAMEWORK_CALLERS
from .manifest import ManifestError, check_manifest_digest, read_manifest, target_files
from .numba_bridge import NumbaBridges
from .numba_module import NumbaCaller, import_module_file, module_alias
from .tree_dynamics import TreeDynamics
from .units import CompiledUnits

log = logging.getLogger(__name__)

#: The compiled backends (what ``verify`` and ``simulate`` run on).
BACKENDS = ("c", "numba")
#: The framework backends: modules for CasADi and JAX (optional extras).
FRAMEWORK_BACKENDS = tuple(FRAMEWORK_CALLERS)

registry.register("manipulator", dynamics=Dynamics)
registry.register("quadrotor", dynamics=QuadrotorDynamics)
registry.register("tree", dynamics=TreeDynamics)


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
        return folder                              # read_manifest checks it is a file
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
    folder = _folder_of(path_or_name)
    manifest = read_manifest(folder)
    cache = Path(cache_dir) if cache_dir else None
    if backend == "c":
        caller, entry_points = _load_library(folder, manifest, compiler, flags, cache)
    elif backend in FRAMEWORK_CALLERS:
        caller, entry_points = _import_framework_module(folder, manifest, backend), None
    else:
        caller, entry_points = _import_numba_module(folder, manifest, cache)
    functions, parameters = manifest["functions"], manifest["parameters"]
    if entry_points is not None:
        caller = accelerate(caller, functions, len(parameters), entry_points, compiler,
                            cache, extension)
    kind = registry.slot(registry.kind_of(manifest), "dynamics", "loading generated code")
    origin = {"restore": restore, "state": origin_of(folder, manifest, backend, compiler,
                                                     flags, cache, extension)}
    return kind(manifest["robot"], manifest["dof"], parameters, functions, backend, caller,
                origin=origin, **kind.manifest_options(manifest))


def _load_library(folder: Path, manifest: dict, compiler, flags, cache):
    """The caller and entry points of the folder's C code, once its manifest is known to
    describe it: each translation unit compiled into the cache (or found there) and loaded
    with ctypes, the first before this returns and the others in the background
    (:mod:`.units`)."""
    name = manifest["robot"]
    files = target_files(folder, manifest, "c")          # each checked against its sha256
    default = flags is None
    flags = runtime_flags(compiler) if default else with_cpu_key(tuple(flags))
    listed = (manifest.get("units") or {}).get("c")
    if listed:
        by_name = {path.name: path for path in files}
        units = [(by_name[unit["file"]], unit["symbols"], unit["vectorised"],
                  [by_name[piece] for piece in unit.get("parts", ())])    # the pieces
                 for unit in listed]
        headers = [path for path in files if path.suffix == ".h"]
        carried = carried_digest_text(files[0], name)
        where = f"{files[0].name}"
    else:                          # emitted by an older symdyn: one file, its header beside
        units, headers = [(files[0], None, True)], None
    compiled = CompiledUnits(name, units, headers or [],
                             lambda vectorised: unit_flags(flags, vectorised, default, compiler),
                             compiler, cache,
                             known={path: manifest["files"][path.name] for path in files})
    if not listed:
        carried = carried_digest(compiled.first, name)
        where = f"the library compiled from {files[0].name}"
    check_manifest_digest(folder, manifest, carried, where)
    missing = [symbol for symbol in symbols(name, manifest["functions"])
               if not compiled.has(symbol)]
    if missing:
        raise ManifestError(f"the compiled code of {folder} lacks {', '.join(missing[:3])}, "
                            f"which {folder}/manifest.json lists", folder)
    caller = LibraryCaller(compiled, name, manifest["functions"], bool(manifest["parameters"]))
    return caller, CEntryPoints(compiled, name)


def _import_numba_module(folder: Path, manifest: dict, cache):
    """The caller and entry points of the folder's numba module, imported once its
    manifest is known to describe it."""
    path, module = _verified_numba_module(folder, manifest)
    functions = manifest["functions"]
    bridges = NumbaBridges(path, module_alias(path), functions, len(manifest["parameters"]),
                           (cache or cache_root()) / "numba")
    return NumbaCaller(module, functions), bridges


def _import_framework_module(folder: Path, manifest: dict, backend: str):
    """The caller of the folder's CasADi or JAX module (:mod:`.frameworks`), imported once
    its manifest is known to describe it."""
    path = target_files(folder, manifest, backend)[0]
    caller = FRAMEWORK_CALLERS[backend](path, manifest["functions"])
    check_manifest_digest(folder, manifest, getattr(caller.module, "MANIFEST_DIGEST", None),
                          f"the module {path.name}")
    return caller


def import_numba_module(folder, manifest: dict | None = None):
    """The generated numba module of ``folder`` (a plain module of ``numba.njit``
    functions that a user's own njit code can call), imported from its file once the
    folder is verified: the file has the sha256 its manifest lists and carries the
    manifest's digest.

    Parameters
    ----------
    folder : path
        A generated folder (``generated/puma560``).
    manifest : dict, optional
        Its manifest, if already read (:func:`~symdyn.runtime.manifest.read_manifest`).

    Raises
    ------
    ManifestError
        If the folder does not verify.
    """
    folder = Path(folder)
    return _verified_numba_module(folder, read_manifest(folder) if manifest is None
                                  else manifest)[1]


def _verified_numba_module(folder: Path, manifest: dict) -> tuple:
    """``(path, module)`` of the folder's numba module (a module of the same content
    imported before from another folder is that module: its ``__file__`` may be gone)."""
    path = target_files(folder, manifest, "numba")[0]
    module = import_module_file(path)
    check_manifest_digest(folder, manifest, getattr(module, "MANIFEST_DIGEST", None),
                          f"the module {path.name}")
    return path, module


def restore(state: dict) -> Dynamics:
    """Load a pickled module again (``pickle`` calls this; see :mod:`.distributed`)."""
    return restore_dynamics(state, load)


__all__ = ["BACKENDS", "Caller", "DEFAULT_FLAGS", "Dynamics", "FRAMEWORK_BACKENDS", "ManifestError",
           "QuadrotorDynamics", "TreeDynamics", "cache_root", "import_numba_module", "load", "restore"]
