"""Compile generated C into a shared library, cached by a hash of source, compiler and flags.

The library is compiled and loaded in a temporary folder beside its cache entry, stamped
with its sha256 and renamed into place (:mod:`symdyn.runtime.cache`), so a crash
mid-compile leaves no broken library, two processes that compile at once both end with a
complete one, and a cached library that is damaged or does not load is rebuilt.  Compiler
failures are raised with the compiler's full output.
"""
from __future__ import annotations

import ctypes
import hashlib
import logging
import os
import shutil
import subprocess
from functools import lru_cache
from pathlib import Path

from ..errors import CompilationError
from ..files import read_regular_file
from .cache import cached_library

log = logging.getLogger(__name__)

DEFAULT_FLAGS = ("-O3", "-std=c99", "-fPIC", "-shared")
LINK_FLAGS = ("-lm",)


def cache_root() -> Path:
    """``$SYMDYN_CACHE_DIR``, else ``$XDG_CACHE_HOME/symdyn``, else ``~/.cache/symdyn``."""
    explicit = os.environ.get("SYMDYN_CACHE_DIR")
    if explicit:
        return Path(explicit)
    base = os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache")
    return Path(base) / "symdyn"


def find_compiler(compiler: str | None = None) -> str:
    """The C compiler to use: ``compiler``, else ``$CC``, else ``cc``; an error if absent."""
    name = compiler or os.environ.get("CC") or "cc"
    path = shutil.which(name)
    if path is None:
        raise CompilationError(f"no C compiler found (looked for {name!r}); install gcc or "
                               "clang, or set CC to a compiler")
    return path


@lru_cache(maxsize=8)
def compiler_identity(path: str) -> str:
    try:
        result = subprocess.run([path, "--version"], capture_output=True, text=True,
                                timeout=60)
        return path + "\n" + result.stdout
    except (OSError, subprocess.SubprocessError) as error:
        raise CompilationError(f"cannot run the C compiler {path}: {error}") from None


def compile_shared_library(source: Path, name: str, compiler: str | None = None,
                           flags=DEFAULT_FLAGS, cache_dir: Path | None = None) -> Path:
    """Compile ``source`` (its header beside it) into ``lib<name>.so`` in the cache.

    Returns
    -------
    pathlib.Path
        The cached library (compiled only if no intact library with the same key exists).
    """
    return build_shared_library(source, name, compiler, flags, cache_dir)[0]


def build_shared_library(source: Path, name: str, compiler: str | None = None,
                         flags=DEFAULT_FLAGS, cache_dir: Path | None = None,
                         check=None) -> tuple[Path, object]:
    """:func:`compile_shared_library`, also returning the loaded library.

    Parameters
    ----------
    check : callable, optional
        ``check(path) -> library``: loads the library and raises ``OSError`` or
        ``AttributeError`` if it does not load or lacks a symbol (default: ``ctypes.CDLL``).
        A cached library that fails it is deleted and rebuilt once.

    Returns
    -------
    (pathlib.Path, object)
        The cached library and what ``check`` returned for it.
    """
    compiler_path = find_compiler(compiler)
    source = Path(source)
    digest = hashlib.sha256()
    try:
        digest.update(read_regular_file(source))
        header = source.with_suffix(".h")
        if header.exists():
            digest.update(read_regular_file(header))
    except OSError as error:
        raise CompilationError(f"cannot read {source}: {error.strerror or error}") from None
    digest.update(compiler_identity(compiler_path).encode())
    digest.update(" ".join(flags + LINK_FLAGS).encode())
    key = digest.hexdigest()[:24]
    entry = (cache_dir or cache_root()) / "c" / key

    def build(target: Path) -> None:
        command = [compiler_path, *flags, "-I", str(source.parent), "-o", str(target),
                   str(source), *LINK_FLAGS]
        log.info("compiling %s", " ".join(command))
        try:
            result = subprocess.run(command, capture_output=True, text=True, timeout=600)
        except (OSError, subprocess.SubprocessError) as error:
            raise CompilationError(f"could not run {' '.join(command)}: {error}") from None
        if result.returncode != 0:
            raise CompilationError(
                f"C compilation failed (exit {result.returncode}): {' '.join(command)}\n"
                f"{result.stdout}{result.stderr}")

    return cached_library(entry, f"lib{name}.so", build,
                          check or (lambda path: ctypes.CDLL(str(path))))
