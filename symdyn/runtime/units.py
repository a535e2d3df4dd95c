"""The translation units of a generated C module, each compiled into a library of its own.

The manifest lists a module's units (``units``: each file, the symbols it defines and
whether it holds vectorised kernels; :mod:`symdyn.codegen.units` writes them).  Each unit
is compiled into the self-healing cache (:mod:`.cache`) keyed by its own text, the header
it includes, the compiler and its flags, so re-emitting an unchanged robot compiles
nothing and a change to one function compiles the units that hold it.

:class:`CompiledUnits` compiles the first unit (the ``core``: the single-state functions
a first call needs) in the calling thread, and, once it is loaded, every other unit in the
background, on a pool of one compiler process per available core shared by all modules,
so that loading returns as soon as the core is loaded (a core that does not compile
starts nothing else).  A symbol of another unit is looked up
when it is first needed: its unit is waited for then (a compiler error is raised there).
Compilers still running when the interpreter exits are ended
(:func:`~symdyn.runtime.compiler.end_compilers`).

A unit whose manifest entry lists ``parts`` (the pieces of a split function,
:mod:`symdyn.codegen.splitting`) is linked from its own file and its pieces' object files:
each piece is compiled on its own (in parallel, one compiler per available core) and cached
by its own text, and the unit's key includes the pieces' texts.

A manifest without ``units`` (emitted by an older symdyn) has one unit, the file its
``targets`` list first.
"""
from __future__ import annotations

import ctypes
import heapq
import itertools
import logging
import os
import threading
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

from ..errors import SymdynError
from .compiler import (build_object, build_shared_library, cache_entry, find_compiler,
                       library_name)

log = logging.getLogger(__name__)


def background_workers() -> int:
    """The compiler processes the background pool runs at once: one per available core."""
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except (AttributeError, OSError):
        return os.cpu_count() or 1


class _Pool:
    """Daemon threads running builds in order of priority (then of submission); unlike
    ``concurrent.futures``, the interpreter does not wait for them when it exits."""

    def __init__(self):
        self._jobs = []
        self._order = itertools.count()
        self._condition = threading.Condition()
        self._threads = 0

    def submit(self, priority: int, job) -> None:
        with self._condition:
            heapq.heappush(self._jobs, (priority, next(self._order), job))
            if self._threads < background_workers():
                self._threads += 1
                threading.Thread(target=self._work, name="symdyn-compile", daemon=True).start()
            self._condition.notify()

    def _work(self) -> None:
        while True:
            with self._condition:
                while not self._jobs:
                    self._condition.wait()
                _, _, job = heapq.heappop(self._jobs)
            job()


_POOL = _Pool()
_entry_locks: dict = {}
_entry_locks_lock = threading.Lock()


def _entry_lock(entry: Path) -> threading.Lock:
    """The lock of one cache entry in this process, so that two loads of the same module
    compile each unit once (other processes are the cache's concern, :mod:`.cache`)."""
    with _entry_locks_lock:
        return _entry_locks.setdefault(str(entry), threading.Lock())


class Unit:
    """One translation unit: its file, the symbols it defines, and its library once built.

    Attributes
    ----------
    file : pathlib.Path
    symbols : tuple of str or None
        None: every symbol (a module of one unit).
    vectorised : bool
    pieces : tuple of pathlib.Path
        The files compiled each on its own and linked with it (a split function's pieces,
        the manifest's ``parts``).
    library : ctypes.CDLL or None
        Set when the unit is built and loaded.
    path : pathlib.Path or None
        The library's file in the compile cache, set with ``library``.  A library just
        built was mapped from its build folder, which is gone once the library is cached:
        this is the cached copy, which stays.
    """

    def __init__(self, file: Path, symbols, vectorised: bool, pieces=()):
        self.file = file
        self.symbols = None if symbols is None else tuple(symbols)
        self.vectorised = vectorised
        self.pieces = tuple(pieces)
        self.library = None
        self.path = None
        self.error = None
        self._done = threading.Event()
        self._callbacks = []
        self._lock = threading.Lock()

    @property
    def ready(self) -> bool:
        return self._done.is_set()

    def finish(self, library=None, error=None, path=None) -> None:
        """Record the built library and its cached file (or the error), run the
        callbacks, then wake waiters."""
        with self._lock:
            self.library, self.error, self.path = library, error, path
            callbacks, self._callbacks = self._callbacks, []
        if library is not None:
            for callback in callbacks:
                callback(library)
        self._done.set()

    def when_ready(self, callback) -> None:
        """``callback(library)`` once the unit is loaded (at once if it is; never if it
        fails)."""
        with self._lock:
            if not self._done.is_set() and self.library is None and self.error is None:
                self._callbacks.append(callback)
                return
        if self.library is not None:
            callback(self.library)

    def wait(self):
        """The unit's library, waiting for its build; its build error is raised here."""
        self._done.wait()
        if self.error is not None:
            raise self.error
        return self.library


class CompiledUnits:
    """The libraries of one module's translation units, and its symbols by name.

    Parameters
    ----------
    name : str
        The robot's name (``lib<unit>.so`` in the cache).
    units : list of (pathlib.Path, symbols or None, bool[, pieces])
        Each unit's verified file, its symbols (None: all), whether it is vectorised and,
        optionally, the verified files of its pieces, the one to compile first first.
    headers : list of pathlib.Path
        The files the units include (they join each unit's cache key).
    flags : callable
        ``flags(vectorised) -> tuple`` of compiler flags.
    compiler, cache_dir
        As :func:`~symdyn.runtime.compiler.build_shared_library` takes them.
    background : bool
        Compile the other units in the background now (else each when first needed).
    known : dict, optional
        ``{path: sha256 hex}`` of the files, verified against the manifest (not read again
        for the cache keys).
    """

    def __init__(self, name: str, units, headers, flags, compiler=None, cache_dir=None,
                 background: bool = True, known=None):
        self.name = name
        self._known = dict(known or {})
        self.units = [Unit(*unit) for unit in units]
        self._headers = list(headers)
        self._flags = flags
        self._compiler = find_compiler(compiler)        # once, not once per unit
        self._cache_dir = cache_dir
        self._unit_of = {}
        for unit in self.units:
            for symbol in unit.symbols or ():
                self._unit_of.setdefault(symbol, unit)
        self._queued, self._claimed = set(), set()
        self._lock = threading.Lock()
        first, *others = self.units
        self._start(first, background=False)
        first.wait()
        if background:
            for unit in others:
                if not self._cached(unit):
                    self._start(unit, background=True)

    def _start(self, unit: Unit, background: bool) -> None:
        """Queue the unit's build (``background``), or build it now in this thread unless
        a build of it is running already (a queued one is taken over, so what is needed
        now never waits behind the queue)."""
        with self._lock:
            if id(unit) in self._claimed:
                return
            if background:
                if id(unit) in self._queued:
                    return
                self._queued.add(id(unit))
            else:
                self._claimed.add(id(unit))
        if background:
            _POOL.submit(1, lambda: self._claim_and_build(unit))
        else:
            self._build(unit)

    def _claim_and_build(self, unit: Unit) -> None:
        with self._lock:
            if id(unit) in self._claimed:
                return
            self._claimed.add(id(unit))
        self._build(unit)

    def _cached(self, unit: Unit) -> bool:
        """Whether the unit's library is in the cache (it is then loaded when first
        needed, which takes a millisecond, not compiled in the background)."""
        try:
            entry = cache_entry(unit.file, self._compiler, self._flags(unit.vectorised),
                                self._cache_dir, [*self._headers, *unit.pieces], self._known)
        except SymdynError:
            return False
        return (entry / library_name(unit.file.stem)).is_file()

    def _build(self, unit: Unit) -> None:
        def check(path):
            library = ctypes.CDLL(str(path))
            for symbol in unit.symbols or ():
                getattr(library, symbol)
            return library

        flags = self._flags(unit.vectorised)
        headers = [*self._headers, *unit.pieces]
        try:
            entry = cache_entry(unit.file, self._compiler, flags, self._cache_dir, headers,
                                self._known)
            with _entry_lock(entry):     # another module of this process builds it: wait
                objects = self._objects(unit, flags) if unit.pieces else ()
                path, library = build_shared_library(
                    unit.file, unit.file.stem, self._compiler, flags, self._cache_dir,
                    check=check, headers=headers, known=self._known, objects=objects)
        except (SymdynError, OSError) as error:
            unit.finish(error=error)
            return
        log.info("loaded %s", path)
        unit.finish(library=library, path=path)

    def _objects(self, unit: Unit, flags) -> list:
        """The object files of the unit's pieces (from the cache, or compiled there, one
        compiler per available core at once), in order; the first error is raised."""
        def build(piece):
            entry = cache_entry(piece, self._compiler, flags, self._cache_dir, self._headers,
                                self._known)
            with _entry_lock(entry):
                return build_object(piece, self._compiler, flags, self._cache_dir,
                                    self._headers, self._known)

        with ThreadPoolExecutor(min(background_workers(), len(unit.pieces))) as pool:
            return list(pool.map(build, unit.pieces))

    @property
    def first(self) -> ctypes.CDLL:
        """The library of the first unit (loaded before the constructor returns)."""
        return self.units[0].library

    def unit_of(self, symbol: str):
        """The unit that defines ``symbol``, or None (a module of one unit: that unit)."""
        if self.units[0].symbols is None:
            return self.units[0]
        return self._unit_of.get(symbol)

    def has(self, symbol: str) -> bool:
        """Whether a unit defines ``symbol`` (for a module of one unit: whether its library
        has it)."""
        unit = self.unit_of(symbol)
        if unit is None:
            return False
        return unit.symbols is not None or hasattr(unit.library, symbol)

    def function(self, symbol: str):
        """The ctypes function ``symbol``, waiting for (and starting) its unit.

        Raises
        ------
        AttributeError
            If no unit defines it.
        CompilationError
            If its unit did not compile.
        """
        unit = self.unit_of(symbol)
        if unit is None:
            raise AttributeError(f"no translation unit of {self.name} defines {symbol}")
        self._start(unit, background=False)
        return getattr(unit.wait(), symbol)

    def address(self, symbol: str):
        """The address of ``symbol`` (waiting for its unit), or None if no unit has it."""
        if not self.has(symbol):
            return None
        return ctypes.cast(self.function(symbol), ctypes.c_void_p).value

    def ready(self, symbol: str) -> bool:
        """Whether the unit of ``symbol`` is loaded."""
        unit = self.unit_of(symbol)
        return unit is not None and unit.ready and unit.library is not None

    def when_ready(self, symbol: str, callback) -> None:
        """``callback(address)`` once the unit of ``symbol`` is loaded."""
        unit = self.unit_of(symbol)
        if unit is not None:
            unit.when_ready(lambda library: callback(
                ctypes.cast(getattr(library, symbol), ctypes.c_void_p).value))

    def path_of(self, symbol: str) -> Path:
        """The file in the compile cache of the library that defines ``symbol`` (waiting
        for, and starting, its unit; :attr:`Unit.path`)."""
        self.function(symbol)
        return self.unit_of(symbol).path

    def wait_all(self) -> None:
        """Wait for every unit (starting any not started); raises the first build error."""
        for unit in self.units:
            self._start(unit, background=False)
        for unit in self.units:
            unit.wait()
