"""Batches over threads for the Python-side callers (ctypes, numba dispatchers).

The compiled extension (:mod:`symdyn.runtime.extension`) splits batches over POSIX threads
itself; the fallbacks split them here, over a shared thread pool, into contiguous chunks
of states that each call processes with the GIL released (ctypes releases it for a foreign
call; the generated numba batch functions are compiled ``nogil``).  Each state is computed
the same way whichever chunk it falls in, so the results do not depend on ``threads``.
"""
from __future__ import annotations

import os
import threading
from concurrent.futures import ThreadPoolExecutor

from ..errors import InputShapeError, bounded_repr

#: Fewer states than this per thread are not worth a thread (a thread costs ~30 µs, a
#: state of a blocked call 20-100 ns); the batched simulation, whose states cost far more,
#: passes its own minimum.
STATES_PER_THREAD = 1024

#: The most threads a call accepts (the compiled extension's ``MAX_THREAD_REQUEST``).
MAX_THREADS = 4096

_pool = None
_pool_lock = threading.Lock()


def thread_count(threads) -> int:
    """``threads`` as an int from 1 to :data:`MAX_THREADS` (None: 1); an
    :class:`~symdyn.errors.InputShapeError` (a ``ValueError``) otherwise."""
    if threads is None:
        return 1
    if (isinstance(threads, bool) or not isinstance(threads, int) or threads < 1
            or threads > MAX_THREADS):
        raise InputShapeError(f"threads: expected an integer from 1 to {MAX_THREADS}, got "
                              f"{bounded_repr(threads)}")
    return int(threads)


def chunks(count: int, threads: int, minimum: int = STATES_PER_THREAD) -> list:
    """Contiguous ``(first, last)`` ranges of ``count`` states for up to ``threads``
    threads, at least ``minimum`` states each and a multiple of 8 (a block) but the last."""
    threads = max(1, min(threads, count // max(minimum, 1)))
    size = -(-count // threads)
    size = -(-size // 8) * 8
    return [(first, min(first + size, count)) for first in range(0, count, size)] or [(0, 0)]


def _executor() -> ThreadPoolExecutor:
    global _pool
    with _pool_lock:
        if _pool is None:
            _pool = ThreadPoolExecutor(max_workers=max(2, os.cpu_count() or 2),
                                       thread_name_prefix="symdyn")
        return _pool


def run_chunks(count: int, threads: int, work, minimum: int = STATES_PER_THREAD) -> int:
    """Call ``work(first, last)`` over the chunks of ``count`` states, on ``threads``
    threads; returns the sum of what the calls return."""
    ranges = chunks(count, threads, minimum)
    if len(ranges) == 1:
        return work(*ranges[0])
    futures = [_executor().submit(work, first, last) for first, last in ranges[1:]]
    total = work(*ranges[0])
    return total + sum(future.result() for future in futures)
