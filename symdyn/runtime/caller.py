"""What a loaded module calls its generated functions through: :class:`Caller`.

:class:`~symdyn.runtime.dynamics.Dynamics` validates the arrays of a call and hands them
to its caller, one of: the ctypes caller of a C library
(:class:`~symdyn.runtime.c_library.LibraryCaller`), the caller of a numba module's
dispatchers (:class:`~symdyn.runtime.numba_module.NumbaCaller`), or the compiled
extension in front of either (:class:`~symdyn.runtime.extension.NativeCaller`).  Each
declares the same three things, so nothing is probed with ``getattr``.  The extension finds
the compiled code through an :class:`EntryPoints` (a C module's units, a numba module's
cfunc bridges), declared the same way.
"""
from __future__ import annotations

from pathlib import Path
from typing import Callable, Optional


class Caller:
    """The calls into one generated module.

    Attributes
    ----------
    integrate : callable or None
        The generated C's batched simulation (:func:`symdyn.runtime.integration.c_integrator`),
        or None where the module has none (numba, or a model without one).
    """

    integrate: Optional[Callable] = None

    def __call__(self, function: str, arrays: list, params, out, batched: bool,
                 threads: int = 1) -> int:
        """Run ``function`` on validated arrays.

        Parameters
        ----------
        function : str
            A function of the manifest.
        arrays : list of ndarray
            The inputs: C-contiguous aligned float64, (size,) or (N, size) each.
        params : ndarray (p,) or None
        out : ndarray
            C-contiguous float64 of the output's shape (with the batch's leading axis).
        batched : bool
            Whether the inputs are (N, size) batches.
        threads : int
            Threads to split a batch over.

        Returns
        -------
        int
            What the function returned (its manifest's ``status``); a failed state of a
            function whose status is ``error`` raises instead.
        """
        raise NotImplementedError

    def direct(self, function: str, fallback: Callable, parts=None) -> Optional[Callable]:
        """A compiled function that takes the place of the method ``fallback`` (handing it
        whatever it does not take itself), or None where there is none (the default).

        ``parts``: ``[(offset, shape), ...]`` within one state's flat output, to return a
        tuple of those parts instead of the output."""
        return None

    def library_path(self, function: str, batched: bool = False) -> Optional[Path]:
        """The file in the compile cache of the compiled library that runs ``function``
        (its batches where ``batched``), waiting for its build; None where the module has
        no library of its own (the default: numba, CasADi, JAX)."""
        return None

    def wait_compiled(self) -> None:
        """Wait until every part of the module is compiled and loaded (a C module's
        translation units after the first compile in the background); nothing to wait for
        by default."""


class EntryPoints:
    """The addresses of one generated module's compiled entry points, which the compiled
    extension calls (:class:`~symdyn.runtime.extension.NativeCaller`): a C module's
    (:class:`~symdyn.runtime.extension.CEntryPoints`) or a numba module's cfunc bridges
    (:class:`~symdyn.runtime.numba_bridge.NumbaBridges`)."""

    def __call__(self, function: str) -> tuple:
        """``(single address, batch address or None, keep-alive)`` of ``function``; called
        when it is first used.  A batch address given as None is not ready yet: batches
        wait for it (:meth:`wait_batch`) and :meth:`when_batch_ready` binds it."""
        raise NotImplementedError

    def when_batch_ready(self, function: str, callback: Callable) -> None:
        """``callback(address)`` once the batch entry point of ``function`` is ready; nothing
        by default (every batch address is given at once)."""

    def wait_batch(self, function: str) -> None:
        """Wait for (and build, if not started) the batch entry point of ``function``;
        nothing to wait for by default."""
