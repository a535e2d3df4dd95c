"""``symdyn.runtime.load``: compile (C) or import (numba) a generated module and wrap it.

>>> dyn = load("generated/puma560", backend="c")        # doctest: +SKIP
>>> dyn.tau(q, dq, ddq)                                  # doctest: +SKIP
"""
from __future__ import annotations

import json
import logging
from pathlib import Path

from ..errors import SymdynError
from .c_backend import c_caller
from .c_compiler import DEFAULT_FLAGS, cache_root, compile_shared_library
from .functions import Dynamics, QuadrotorDynamics
from .numba_backend import numba_caller

log = logging.getLogger(__name__)

BACKENDS = ("c", "numba")


def _read_manifest(folder: Path) -> dict:
    path = folder / "manifest.json"
    try:
        return json.loads(path.read_text())
    except FileNotFoundError:
        raise SymdynError(f"{folder} has no manifest.json; emit the robot first "
                          "(symdyn emit ROBOT -o DIR)") from None
    except (OSError, json.JSONDecodeError) as error:
        raise SymdynError(f"cannot read {path}: {error}") from None


def _emit_into_cache(name_or_path) -> Path:
    """Derive and emit a robot (bundled name or robot file) into the cache, once."""
    from ..codegen import emit
    from ..derivation import derive
    from ..robot_file import load_robot
    robot = load_robot(name_or_path)
    from .._version import __version__
    folder = cache_root() / "generated" / f"{__version__}-{robot.hash()[:24]}"
    if not (folder / robot.name / "manifest.json").exists():
        log.info("emitting %s into %s", robot.name, folder)
        emit(derive(robot), "all", folder)
    return folder / robot.name


def load(path_or_name, backend: str = "c", compiler: str | None = None,
         flags=DEFAULT_FLAGS, cache_dir=None) -> Dynamics:
    """Load generated dynamics.

    Parameters
    ----------
    path_or_name : str or os.PathLike
        A folder written by :func:`symdyn.emit` (``generated/puma560``), or a bundled robot
        name / robot file, which is derived and emitted into the cache on first use.
    backend : {"c", "numba"}
    compiler : str, optional
        C compiler (default ``$CC`` or ``cc``).
    flags : tuple of str
        C compiler flags (default ``-O3 -std=c99 -fPIC -shared``).
    cache_dir : path, optional
        Where compiled libraries are cached (default :func:`cache_root`).

    Returns
    -------
    Dynamics
    """
    if backend not in BACKENDS:
        raise SymdynError(f"unknown backend {backend!r}; expected 'c' or 'numba'")
    folder = Path(path_or_name)
    if not (folder.is_dir() and (folder / "manifest.json").exists()):
        if folder.is_dir():
            raise SymdynError(f"{folder} has no manifest.json; emit the robot first")
        folder = _emit_into_cache(path_or_name)
    manifest = _read_manifest(folder)
    name = manifest["robot"]
    functions = manifest["functions"]
    parameters = manifest["parameters"]
    if backend == "c":
        source = folder / f"{name}_dynamics.c"
        if not source.exists():
            raise SymdynError(f"{source} is missing; emit with --target c")
        library = compile_shared_library(source, name, compiler, tuple(flags),
                                         Path(cache_dir) if cache_dir else None)
        caller = c_caller(library, name, functions, bool(parameters))
    else:
        module = folder / f"{name}_numba.py"
        if not module.exists():
            raise SymdynError(f"{module} is missing; emit with --target numba")
        caller = numba_caller(module)
    kind = QuadrotorDynamics if manifest.get("kind") == "quadrotor" else Dynamics
    return kind(name, manifest["dof"], parameters, functions, backend, caller)
