"""The scope of symdyn's symbolic work: what is in place while it derives, optimises and
emits, and put back afterwards.

:func:`working` (a context manager) and :func:`scoped` (a decorator of the same, on
:func:`symdyn.symbolic.derivation.derive`, :func:`symdyn.programs.optimisation.optimise`,
``codegen/emission``'s ``OptimisedModule`` and ``render``, and the first reading of a
deferred closed form, :class:`symdyn.symbolic.equations.Deferred`) enter both of:

- :func:`symdyn.symbolic.float_facts.active`: a new SymPy ``Float`` gets its facts from a
  table instead of deducing them (the same facts; ``SYMDYN_FLOAT_FACTS=off`` leaves SymPy
  as it is);
- :func:`symdyn.symbolic.collection.relaxed`: Python's garbage collector examines its
  youngest generation less often (``SYMDYN_GC_THRESHOLD=off`` leaves it as it is).

Neither changes anything computed, only the time; each nests and restores on leaving the
outermost scope, normal or by an exception.
"""
from __future__ import annotations

import contextlib
import functools

from .collection import relaxed
from .float_facts import active


@contextlib.contextmanager
def working():
    """:func:`~symdyn.symbolic.float_facts.active` and
    :func:`~symdyn.symbolic.collection.relaxed` together."""
    with active(), relaxed():
        yield


def scoped(function):
    """``function`` run inside :func:`working` (a decorator of symdyn's entry points)."""
    @functools.wraps(function)
    def wrapper(*arguments, **keywords):
        with working():
            return function(*arguments, **keywords)
    return wrapper
