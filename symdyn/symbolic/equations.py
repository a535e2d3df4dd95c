"""The result of a derivation: :class:`EquationsOfMotion`, whose closed forms of M, C, g and
tau may be computed on first use (:class:`Deferred`)."""
from __future__ import annotations

import threading
import time
from dataclasses import dataclass, field

import sympy

from .scope import working


class Deferred:
    """A value computed on first use: ``Deferred(function)`` calls ``function()`` (no
    arguments) once, inside :func:`symdyn.symbolic.scope.working`, the first time
    :meth:`value` is asked, and keeps the result.  Where a ``timings`` dict is given, the
    seconds of the computation are added to its ``"derive"`` entry (once: a deferred value
    computed while another one is, a part of it, adds nothing of its own).  Thread-safe:
    concurrent first readers wait for the one computation."""

    __slots__ = ("_function", "_value", "_lock", "_timings")

    def __init__(self, function, timings: dict | None = None):
        self._function, self._value, self._timings = function, None, timings
        self._lock = threading.Lock()

    def value(self):
        with self._lock:
            if self._function is not None:
                outermost = not getattr(_computing, "depth", 0)
                _computing.depth = getattr(_computing, "depth", 0) + 1
                start = time.perf_counter()
                try:
                    with working():
                        self._value = self._function()
                finally:
                    _computing.depth -= 1
                self._function = None
                if self._timings is not None and outermost:
                    self._timings["derive"] = (self._timings.get("derive", 0.0)
                                               + time.perf_counter() - start)
        return self._value

    @property
    def computed(self) -> bool:
        """Whether :meth:`value` has been computed."""
        return self._function is None


#: How many :class:`Deferred` computations this thread is inside.
_computing = threading.local()


class _ClosedForm:
    """A field of :class:`EquationsOfMotion` (a dataclass field whose default is this
    descriptor, with no default value: the constructor requires it) that holds a matrix or
    a :class:`Deferred` one; the first read of a deferred one computes it and keeps the
    matrix in its place."""

    def __set_name__(self, owner, name):
        self.name = name

    def __get__(self, instance, owner=None):
        if instance is None:           # the dataclass asks for a default: there is none
            raise AttributeError(self.name)
        value = instance.__dict__[self.name]
        if isinstance(value, Deferred):
            value = instance.__dict__[self.name] = value.value()
        return value

    def __set__(self, instance, value):   # the constructor's only (frozen otherwise)
        instance.__dict__[self.name] = value


@dataclass(frozen=True)
class EquationsOfMotion:
    """Closed-form equations of motion of a manipulator.

    tau = M(q) ddq + C(q, dq) dq + g(q) + friction(dq)

    ``M``, ``C``, ``g`` and ``tau`` may each be given as a :class:`Deferred` matrix:
    :func:`~symdyn.symbolic.derivation.derive` gives them so (the emitted code reads the
    Christoffel symbols and the friction, and builds M, g, tau and h as programs of its own),
    and each is computed, once, when first read; a reader sees the same matrices either way.
    :meth:`computed` says which have been.

    Attributes
    ----------
    robot : Robot
    method : str
        ``"lagrange"``, ``"jacobian"`` or ``"newton-euler"``.
    q, dq, ddq : tuple of sympy.Symbol
        Joint positions (rad or m), velocities and accelerations, each length n.
    params : tuple of sympy.Symbol
        Free parameters of the robot, sorted by name (the ``params=`` order).
    M : sympy.Matrix
        (n, n) joint-space inertia matrix, motor inertia included (kg m^2 or kg).
    C : sympy.Matrix
        (n, n) Coriolis/centrifugal matrix from the Christoffel symbols.
    christoffel : list
        (n, n, n) nested lists, ``christoffel[i][j][k]`` = c_ijk, symmetric in j, k.
    g : sympy.Matrix
        (n, 1) gravity torques dV/dq (N m or N).
    friction : sympy.Matrix
        (n, 1) Fv dq + Fc sign(dq).
    tau : sympy.Matrix
        (n, 1) joint torques/forces.
    timings : dict
        Seconds spent in each stage of the derivation (``derive``: the derivation,
        including the deferred closed forms computed so far).
    """

    robot: object
    method: str
    q: tuple
    dq: tuple
    ddq: tuple
    params: tuple
    M: sympy.Matrix = _ClosedForm()
    C: sympy.Matrix = _ClosedForm()
    christoffel: list
    g: sympy.Matrix = _ClosedForm()
    friction: sympy.Matrix
    tau: sympy.Matrix = _ClosedForm()
    timings: dict = field(default_factory=dict, compare=False)

    #: The fields that may be :class:`Deferred`.
    CLOSED_FORMS = ("M", "C", "g", "tau")

    def computed(self, name: str) -> bool:
        """Whether the closed form ``name`` (one of :data:`CLOSED_FORMS`) is at hand, given
        as a matrix or already computed from a :class:`Deferred` one."""
        if name not in self.CLOSED_FORMS:
            raise ValueError(f"{name!r} is not one of {', '.join(self.CLOSED_FORMS)}")
        value = self.__dict__[name]
        return not isinstance(value, Deferred) or value.computed

    def __getstate__(self) -> dict:
        """The state to pickle or copy: every closed form computed (a :class:`Deferred`
        holds a function)."""
        return {name: getattr(self, name) for name in self.__dict__}

    def __setstate__(self, state: dict) -> None:
        self.__dict__.update(state)

    @property
    def kind(self) -> str:
        """The model kind (``"manipulator"``), from :mod:`symdyn.registry`."""
        return self.robot.kind

    @property
    def dof(self) -> int:
        return len(self.q)

    @property
    def input_symbols(self) -> dict:
        """The symbol vectors generated functions take, by argument name."""
        return {"q": self.q, "dq": self.dq, "ddq": self.ddq, "tau": (), "params": self.params}

    @property
    def name(self) -> str:
        return self.robot.name

    @property
    def h(self) -> sympy.Matrix:
        """h(q, dq) = C dq + g + friction, so that tau = M ddq + h."""
        return self.C * sympy.Matrix(self.dq) + self.g + self.friction
