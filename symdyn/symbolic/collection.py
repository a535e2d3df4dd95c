"""Python's cyclic garbage collector run less often while symdyn derives, optimises and
emits.

symdyn's symbolic work makes SymPy expression trees by the hundred thousand, most of which
live until the emission ends.  CPython's collector (``gc``) examines its youngest generation
every 700 net new container objects and the older ones every tenth time, so it walks the
same long-lived trees again and again and finds little to free: measured on the float-angle
Puma 560's derivation + emission (issue 27), 142 young, 13 middle and 1 full collection,
0.10 - 0.14 of its 1.4 - 1.6 CPU s; with a young threshold of 10,000, 9 young collections
and 0.02 s.  (The textbook Lagrangian of ``symdyn.bench.naive_lagrange`` spends 0.04 s of
2.6 s and 0.16 s of 8 s there: 2 %.)

:func:`relaxed` (a context manager) raises the youngest generation's threshold to
:data:`YOUNG_THRESHOLD` on entry (never lowers it; the older generations' thresholds are
kept) and puts back the thresholds it found on leaving, normal or by an exception, unless
the thresholds were set to others meanwhile (those are kept).  Entries
nest (a depth count under a lock): only the outermost one sets and restores.  The collector
stays enabled, so cyclic garbage is still freed, in larger batches; a collector the caller
disabled stays disabled.  The thresholds are the process's, so while any thread is inside
a scope the whole process collects so.  ``SYMDYN_GC_THRESHOLD=off`` (also ``0``, ``no``,
``false``; :data:`SWITCH`) leaves the collector's thresholds alone, read at each outermost
entry.
"""
from __future__ import annotations

import gc

from .nesting import OutermostScope, said_off

#: The youngest generation's threshold inside :func:`relaxed` (CPython's default: 700).
YOUNG_THRESHOLD = 10_000
#: The environment variable that leaves the collector alone (see the module's docstring).
SWITCH = "SYMDYN_GC_THRESHOLD"


def switched_off() -> bool:
    """Whether :data:`SWITCH` says ``off`` (``0``, ``no``, ``false``, any case)."""
    return said_off(SWITCH)


def _raise():
    """(the thresholds found, the thresholds set), the youngest raised (None: switched
    off, nothing changed)."""
    if switched_off():
        return None
    found = gc.get_threshold()
    young, *older = found
    gc.set_threshold(max(young, YOUNG_THRESHOLD), *older)
    return found, gc.get_threshold()


def _put_back(token) -> None:
    """The thresholds found put back, unless someone (the application, another thread)
    set others meanwhile: theirs are kept."""
    if token is None:
        return
    found, set_here = token
    if gc.get_threshold() == set_here:
        gc.set_threshold(*found)


#: The raised threshold, held while any :func:`relaxed` block is open.
_raised = OutermostScope(_raise, _put_back)


def relaxed():
    """``with relaxed():``: within the block the youngest generation is collected every
    :data:`YOUNG_THRESHOLD` net new objects at most often (unless :func:`switched_off` when
    the outermost block opens); on leaving the outermost block the thresholds found on
    entering it are put back."""
    return _raised()
