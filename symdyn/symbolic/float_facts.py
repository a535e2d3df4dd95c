"""SymPy's assumption facts of a new ``Float``, filled in from a table instead of deduced.

A SymPy ``Float`` is a fresh object at every arithmetic step (``Float._new``), with no
facts known: the first question asked of it (``is_zero``, which ``Mul`` asks of its
coefficient every time one is built) copies the class's default facts and deduces them
again, then deduces the implications of the answer, about 70 µs per new ``Float``.
symdyn's expressions carry the robot's constants as doubles, so every product built while
the common subexpressions are searched and rebuilt makes one: measured on the Puma 560's
emission, about a tenth of its CPU time.

For a ``Float`` that is neither zero nor integer-valued (a normalised mpf ``(sign, man,
exp, bc)`` with ``man`` odd is an integer exactly when ``exp >= 0``), every fact SymPy
knows depends only on the sign: it is real, finite, non-zero, not an integer, positive or
negative, and undecided on rationality (SymPy's ``Float`` says nothing there).
The wrapper of ``Float._new`` so that such a ``Float`` starts with the complete
facts of its sign, as SymPy deduced them once for a probe (±1.5); zero and
integer-valued ``Float``\\ s, and every other number, are left to SymPy.  The facts are
the same dictionary SymPy would build (``tests/test_float_facts.py`` compares them over
many values), so no answer and no expression changes, only the time.

The wrapper is in place only while symdyn works: :func:`active` (a context manager)
installs it on entry and puts SymPy's own ``Float._new`` back on leaving, normal or by an exception, so that a user's own SymPy code
before, after or beside symdyn's sees SymPy as installed.  symdyn's entry points carry it
(through :func:`symdyn.symbolic.scope.scoped`, which also enters
:func:`symdyn.symbolic.collection.relaxed`):
:func:`symdyn.symbolic.derivation.derive`, :func:`symdyn.programs.optimisation.optimise`
and, in ``codegen/emission``, the building of the optimised module and each backend's
rendering.  Entries nest (a depth count under a lock): only the outermost one installs
and restores.  While any thread is inside one, the whole process sees the wrapper (it is
a class attribute); the facts are the same, so that changes no answer there either.

:func:`usable` checks first (once) that SymPy's ``Float`` is as this expects (``_new``
with ``(_mpf_, _prec, zero)``, facts in a ``StdFactKB``) and that the table's facts equal
those SymPy deduces for further values of each sign; otherwise nothing is ever installed
and :func:`active` does nothing.

To keep SymPy's own ``Float._new`` throughout (to measure what the table saves, or to rule
it out), set the environment variable ``SYMDYN_FLOAT_FACTS=off`` (also ``0``, ``no``,
``false``; :data:`SWITCH`): :func:`usable` then says no and nothing is installed.  It is
read at each scope's entry, so setting it in ``os.environ`` takes effect at the next one.
"""
from __future__ import annotations

import contextlib
import inspect
import logging

from sympy.core.assumptions import StdFactKB, _assume_defined
from sympy.core.numbers import Float

from .nesting import OutermostScope, said_off

log = logging.getLogger(__name__)

#: Values whose deduced facts must equal the probe's for :func:`usable` to say yes.
CHECKED_VALUES = (0.1, 0.75, 2.5e-7, 12345.678, 1.0e-300)

#: SymPy's own ``Float._new`` (None where SymPy has none: then nothing is installed).
_sympy_new = getattr(Float.__dict__.get("_new"), "__func__", None)
_tables = {}
_usable = []                   # [bool] once :func:`usable` has checked


def sympy_facts(mpf, precision: int = 53) -> dict:
    """Every fact SymPy deduces for the ``Float`` of ``mpf``, asked one by one of a
    ``Float`` made by SymPy's own ``Float._new``."""
    number = _sympy_new(Float, mpf, precision)
    for fact in sorted(_assume_defined):
        getattr(number, "is_" + fact)
    return dict(number._assumptions)


def _table(sign: int) -> StdFactKB:
    table = _tables.get(sign)
    if table is None:
        probe = _sympy_new(Float, (sign, 3, -1, 2), 53)          # -+1.5
        for fact in sorted(_assume_defined):
            getattr(probe, "is_" + fact)
        table = _tables[sign] = probe._assumptions
    return table


def _has_table(mpf) -> bool:
    """A non-zero ``Float`` that is not an integer (``mpf`` normalised)."""
    return bool(mpf[1]) and mpf[2] < 0


def _new(cls, _mpf_, _prec, zero=True):
    number = _sympy_new(cls, _mpf_, _prec, zero)
    if type(number) is Float and _has_table(number._mpf_):
        table = _table(number._mpf_[0])
        facts = StdFactKB.__new__(StdFactKB)          # a copy without deducing again
        dict.update(facts, table)
        facts.rules, facts._generator = table.rules, table._generator
        number._assumptions = facts
    return number


def facts_of(number) -> dict:
    """The facts the table gives the ``Float`` ``number`` (for the tests)."""
    return dict(_table(number._mpf_[0]))


def installed() -> bool:
    """Whether ``Float._new`` is this module's now."""
    return getattr(Float._new, "__func__", None) is _new


#: The environment variable that switches the table off (see the module's docstring).
SWITCH = "SYMDYN_FLOAT_FACTS"


def switched_off() -> bool:
    """Whether :data:`SWITCH` says ``off`` (``0``, ``no``, ``false``, any case)."""
    return said_off(SWITCH)


def usable() -> bool:
    """Whether the table may be installed: not :func:`switched_off`, SymPy's ``Float`` as
    this module expects and the table's facts SymPy's own for :data:`CHECKED_VALUES`
    (checked once); if not, nothing is installed."""
    if switched_off():
        return False
    if not _usable:
        _usable.append(_check())
    return _usable[0]


def _check() -> bool:
    if _sympy_new is None:
        log.debug("SymPy's Float has no _new; its facts are deduced as usual")
        return False
    parameters = list(inspect.signature(_sympy_new).parameters)
    if parameters != ["cls", "_mpf_", "_prec", "zero"] or not isinstance(
            Float(0.5)._assumptions, StdFactKB):
        log.debug("SymPy's Float is not as expected; its facts are deduced as usual")
        return False
    for value in CHECKED_VALUES:
        for signed in (value, -value):
            mpf = Float(signed)._mpf_
            if not _has_table(mpf) or sympy_facts(mpf) != dict(_table(mpf[0])):
                log.debug("SymPy deduces other facts for %r; not installed", signed)
                return False
    return True


def _install():
    found = Float.__dict__["_new"]
    Float._new = classmethod(_new)
    return found


def _put_back(found) -> None:
    Float._new = found


#: The installation, held while any :func:`active` block is open.
_installation = OutermostScope(_install, _put_back)


@contextlib.contextmanager
def active():
    """Within the block a new ``Float`` gets its facts from the table (if :func:`usable`);
    on leaving it, normal or by an exception, the ``Float._new`` found on entry is put
    back.  Nested blocks install and restore once, at the outermost."""
    if not usable():
        yield
        return
    with _installation():
        yield
