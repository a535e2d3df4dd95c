"""Compile generated C into a shared library, cached by a hash of source, compiler and flags.

The library is compiled and loaded in a temporary folder beside its cache entry, stamped
with its sha256 and renamed into place (:mod:`symdyn.runtime.cache`), so a crash
mid-compile leaves no broken library, two processes that compile at once both end with a
complete one, and a cached library that is damaged or does not load is rebuilt.  Compiler
failures are raised with the compiler's full output.
"""
from __future__ import annotations

import atexit
import ctypes
import hashlib
import logging
import os
import shutil
import signal
import subprocess
import threading
from functools import lru_cache
from pathlib import Path

from ..errors import CompilationError
from ..files import read_regular_file
from .cache import cached_library

log = logging.getLogger(__name__)

#: The compiler processes running now (those of background builds are ended when the
#: interpreter exits, see :func:`end_compilers`).  Each is started in a session (and so a
#: process group) of its own, and ended with its group: the ``cc`` driver's ``cc1`` and
#: ``as`` with it.
_running: set = set()
_running_lock = threading.Lock()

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


def cache_entry(source: Path, compiler_path: str, flags, cache_dir: Path | None = None,
                headers=None, known=None) -> Path:
    """The cache folder of the library of ``source``: ``<cache>/c/<key>``, the key a hash
    of the sha256 of the source and of the files it includes (``headers``; default its
    ``.h`` beside it, if there is one), the compiler's identity and the flags.

    ``known``: ``{path: sha256 hex}`` of files already verified (a generated folder's,
    against its manifest), which are then not read again."""
    source = Path(source)
    known = {str(path): digest for path, digest in (known or {}).items()}
    digest = hashlib.sha256()
    try:
        if headers is None:
            headers = [header for header in [source.with_suffix(".h")] if header.exists()]
        for file in (source, *headers):
            text = known.get(str(file)) or hashlib.sha256(read_regular_file(file)).hexdigest()
            digest.update(text.encode() + b"\n")
    except OSError as error:
        raise CompilationError(f"cannot read {source}: {error.strerror or error}") from None
    digest.update(compiler_identity(compiler_path).encode())
    digest.update(" ".join(tuple(flags) + LINK_FLAGS).encode())
    return (cache_dir or cache_root()) / "c" / digest.hexdigest()[:24]


def library_name(name: str) -> str:
    """The file name of the library ``name`` in its cache entry: ``lib<name>.so``."""
    return f"lib{name}.so"


def build_shared_library(source: Path, name: str, compiler: str | None = None,
                         flags=DEFAULT_FLAGS, cache_dir: Path | None = None,
                         check=None, headers=None, known=None,
                         objects=()) -> tuple[Path, object]:
    """:func:`compile_shared_library`, also returning the loaded library.

    Parameters
    ----------
    check : callable, optional
        ``check(path) -> library``: loads the library and raises ``OSError`` or
        ``AttributeError`` if it does not load or lacks a symbol (default: ``ctypes.CDLL``).
        A cached library that fails it is deleted and rebuilt once.
    headers : list of path, optional
        The files ``source`` includes, which join the cache key (default: its ``.h``
        beside it, if there is one).
    known : dict, optional
        The sha256 of files already verified (:func:`cache_entry`).
    objects : list of path, optional
        Object files linked into the library (:func:`build_object`'s, whose sources the
        caller puts into ``headers``, so that they join the key).

    Returns
    -------
    (pathlib.Path, object)
        The cached library and what ``check`` returned for it.
    """
    compiler_path = find_compiler(compiler)
    source = Path(source)
    entry = cache_entry(source, compiler_path, flags, cache_dir, headers, known)

    def build(target: Path) -> None:
        _compile([compiler_path, *flags, "-I", str(source.parent), "-o", str(target),
                  str(source), *(str(path) for path in objects), *LINK_FLAGS])

    return cached_library(entry, library_name(name), build,
                          check or (lambda path: ctypes.CDLL(str(path))))


#: The flags of a library that an object file does not take.
LIBRARY_FLAGS = ("-shared",)


def object_name(name: str) -> str:
    """The file name of the object ``name`` in its cache entry: ``<name>.o``."""
    return f"{name}.o"


def build_object(source: Path, compiler: str | None = None, flags=DEFAULT_FLAGS,
                 cache_dir: Path | None = None, headers=None, known=None) -> Path:
    """Compile ``source`` into an object file (``cc -c``; ``flags`` without ``-shared``)
    in the cache, keyed as :func:`cache_entry` keys a library with the flags ``-c`` and
    ``flags``; the cached object if an intact one is there.  What a library made of several
    translation units (a split function's parts) links.

    Returns
    -------
    pathlib.Path
        The cached object file.
    """
    compiler_path = find_compiler(compiler)
    source = Path(source)
    flags = tuple(flag for flag in flags if flag not in LIBRARY_FLAGS) + ("-c",)
    entry = cache_entry(source, compiler_path, flags, cache_dir, headers, known)

    def build(target: Path) -> None:
        _compile([compiler_path, *flags, "-I", str(source.parent), "-o", str(target),
                  str(source)])

    return cached_library(entry, object_name(source.stem), build, lambda path: path)[0]


def _compile(command: list) -> None:
    """Run one compiler command; a CompilationError with its output if it fails."""
    log.info("compiling %s", " ".join(command))
    returncode, output = run_compiler(command)
    if returncode != 0:
        raise CompilationError(
            f"C compilation failed (exit {returncode}): {' '.join(command)}\n{output}")


#: The environment variable that sets how long one compiler run may take (seconds).
TIMEOUT_VARIABLE = "SYMDYN_COMPILE_TIMEOUT"
#: The time limit of one compiler run without :data:`TIMEOUT_VARIABLE` (seconds).
DEFAULT_TIMEOUT = 600.0


def compile_timeout() -> float | None:
    """The time limit of one compiler run: ``$SYMDYN_COMPILE_TIMEOUT`` seconds (``0``:
    none), else :data:`DEFAULT_TIMEOUT`; one CompilationError naming the variable for a
    value that is not a number >= 0."""
    text = os.environ.get(TIMEOUT_VARIABLE, "").strip()
    if not text:
        return DEFAULT_TIMEOUT
    try:
        seconds = float(text)
    except ValueError:
        seconds = -1.0
    if not seconds >= 0 or seconds == float("inf"):
        raise CompilationError(f"{TIMEOUT_VARIABLE}={text!r} is not a number of seconds "
                               "(>= 0; 0: no limit)")
    return seconds or None


def run_compiler(command: list, timeout: float | None = None) -> tuple[int, str]:
    """Run a compiler command: ``(exit status, stdout and stderr)``.

    ``timeout``: seconds it may run (default :func:`compile_timeout`:
    ``$SYMDYN_COMPILE_TIMEOUT``, else 600); past it the compiler is ended and a
    CompilationError says how to raise the limit.  The compiler runs in a process group of
    its own, which is ended whole (:func:`end_compiler`) at the time limit, on an interrupt
    (Ctrl-C no longer reaches it from the terminal) and at exit."""
    if timeout is None:
        timeout = compile_timeout()
    try:
        process = subprocess.Popen(command, stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                                   text=True, start_new_session=True)
    except OSError as error:
        raise CompilationError(f"could not run {' '.join(command)}: {error}") from None
    with _running_lock:
        _running.add(process)
    try:
        output, _ = process.communicate(timeout=timeout)
    except subprocess.TimeoutExpired:
        end_compiler(process)
        process.communicate()
        raise CompilationError(
            f"{' '.join(command)} ran longer than {timeout:g} s and was stopped; a large "
            f"unit on a busy machine may need more: set {TIMEOUT_VARIABLE}=SECONDS (0: no "
            "limit)") from None
    except BaseException:                 # an interrupt: the compiler is not left running
        end_compiler(process)
        raise
    finally:
        with _running_lock:
            _running.discard(process)
    return process.returncode, output


def end_compiler(process) -> None:
    """Kill a compiler started by :func:`run_compiler` with its process group: the driver
    and what it runs (``cc1``, ``as``, ``collect2``), which would otherwise run on, holding
    the output pipe open; nothing where the group has already ended."""
    try:
        os.killpg(process.pid, signal.SIGKILL)      # its own group: pgid = its pid
    except (ProcessLookupError, PermissionError):
        pass                                        # the whole group has ended
    except (AttributeError, OSError):               # no process groups here
        try:
            process.kill()
        except OSError:
            pass


@atexit.register
def end_compilers() -> None:
    """End the compilers still running when the interpreter exits (background builds of
    units nobody waited for), each with its process group (:func:`end_compiler`): a
    killed build leaves no cache entry, only a temporary folder that the next build
    removes."""
    with _running_lock:
        running = list(_running)
    for process in running:
        end_compiler(process)
