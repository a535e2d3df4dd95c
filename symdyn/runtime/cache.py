"""Entries of the compile cache that heal themselves.

An entry is a folder ``<cache>/c/<key>/`` holding one library and ``<library>.sha256``,
the digest of the library as it was built.  :func:`cached_library`:

- uses an entry only if the library's sha256 matches its stamp (a truncated library
  would otherwise crash the process with SIGBUS when it is mapped, which no ``try`` can
  catch) and it loads with every symbol it must have;
- otherwise deletes the entry and builds it again, once: the library is built in a
  temporary folder beside the entry, checked to be a whole library before it is mapped
  (:mod:`.library_file`: a compiler that wrote a truncated file and exited 0 would
  otherwise crash the process with SIGBUS), loaded, stamped, and the folder is renamed
  into place in one step, so other processes see the old entry, no entry or the whole
  new one;
- removes its temporary folder on any exception (an interrupt included), and the
  temporary folders of processes that were killed the next time it builds.
"""
from __future__ import annotations

import errno
import logging
import os
import secrets
import shutil
import tempfile
from pathlib import Path
from typing import Callable

from ..errors import CompilationError
from ..files import abandoned, read_regular_file
from .library_file import incomplete_library
from .manifest import sha256_of

log = logging.getLogger(__name__)

STAMP_SUFFIX = ".sha256"
_BUILD, _DISCARD = ".build-", ".discard-"


def intact(entry: Path, file_name: str) -> bool:
    """Whether ``entry/file_name`` exists and has the sha256 of its stamp."""
    library = entry / file_name
    try:
        expected = read_regular_file(entry / (file_name + STAMP_SUFFIX), 64).decode().strip()
        return sha256_of(library) == expected
    except (OSError, UnicodeDecodeError):
        return False


def discard(entry: Path) -> None:
    """Remove a cache entry: renamed aside first (atomic for other processes), then
    deleted.  A library another process has loaded stays valid (it is mapped)."""
    aside = entry.parent / f".{entry.name}{_DISCARD}{os.getpid()}-{secrets.token_hex(4)}"
    try:
        os.rename(entry, aside)
    except FileNotFoundError:
        return
    except OSError:
        aside = entry
    shutil.rmtree(aside, ignore_errors=True)


def _clean_abandoned(folder: Path) -> None:
    """Remove the build and discard folders of processes that no longer run."""
    try:
        entries = list(folder.iterdir())
    except OSError:
        return
    for entry in entries:
        for marker in (_BUILD, _DISCARD):
            index = entry.name.find(marker)
            if entry.name.startswith(".") and index > 0:
                if abandoned(entry, entry.name[:index + len(marker)]):
                    shutil.rmtree(entry, ignore_errors=True)


def cached_library(entry: Path, file_name: str, build: Callable[[Path], None],
                   check: Callable[[Path], object]) -> tuple[Path, object]:
    """The library ``entry/file_name`` and what ``check`` returned for it (the loaded
    library), built if the entry is missing or broken.

    Parameters
    ----------
    entry : pathlib.Path
        The cache entry folder (``<cache>/c/<key>``).
    file_name : str
        The library's file name (``libpuma560.so``).
    build : callable
        ``build(path)`` writes the library at ``path`` (raises on failure).
    check : callable
        ``check(path)`` loads the library and returns it; raises ``OSError`` or
        ``AttributeError`` if it does not load or lacks a symbol.

    Raises
    ------
    CompilationError
        If the library cannot be built, or a freshly built one does not load.
    """
    library = entry / file_name
    if intact(entry, file_name):
        try:
            return library, check(library)
        except (OSError, AttributeError) as error:
            log.warning("the cached library %s does not load (%s); rebuilding it", library,
                        error)
    elif entry.exists():
        log.warning("the cached library %s is damaged or incomplete; rebuilding it", library)
    discard(entry)
    return _build(entry, file_name, build, check)


def _build(entry: Path, file_name: str, build, check) -> tuple[Path, object]:
    try:
        entry.parent.mkdir(parents=True, exist_ok=True)
        _clean_abandoned(entry.parent)
        temporary = Path(tempfile.mkdtemp(dir=entry.parent,
                                          prefix=f".{entry.name}{_BUILD}{os.getpid()}-"))
    except OSError as error:
        raise CompilationError(f"cannot use the cache folder {entry.parent}: "
                               f"{error.strerror or error}") from None
    try:
        built = temporary / file_name
        build(built)
        try:
            problem = incomplete_library(built)
        except OSError as error:
            problem = f"it cannot be read ({error.strerror or error})"
        if problem is not None:
            raise CompilationError(f"the compiler reported success but did not write a whole "
                                   f"library at {built}: {problem}")
        try:
            loaded = check(built)                     # loaded from its temporary name
        except (OSError, AttributeError) as error:
            raise CompilationError(f"the library just built from the generated code does "
                                   f"not load: {error}") from None
        (temporary / (file_name + STAMP_SUFFIX)).write_text(sha256_of(built) + "\n")
        for attempt in range(2):
            try:
                os.rename(temporary, entry)
                return entry / file_name, loaded
            except OSError as error:
                if error.errno not in (errno.EEXIST, errno.ENOTEMPTY):
                    raise
            if intact(entry, file_name):              # another process was quicker
                return entry / file_name, loaded
            discard(entry)
        raise CompilationError(f"cannot place the library in the cache entry {entry}")
    except OSError as error:
        raise CompilationError(f"cannot write the cache entry {entry}: "
                               f"{error.strerror or error}") from None
    finally:
        shutil.rmtree(temporary, ignore_errors=True)
