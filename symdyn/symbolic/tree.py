"""The symbols of a kinematic tree (model kind ``tree``): what emission needs of a
"derivation" when every function is a straight-line program over the tree.

A tree is not derived in closed form: its functions are built as programs
(:mod:`symdyn.programs.tree_dynamics`, :mod:`symdyn.programs.tree_kinematics`) when code
is emitted.  :func:`derive_tree` only fixes the input symbols, in Pinocchio's conventions:
``q`` (nq: base position and unit quaternion x y z w for a floating base, then the
joints), ``v``, ``a`` and ``tau`` (nv: base linear and angular velocity in the base frame,
then the joints), the rotor speeds ``u`` of a tree with rotors and the robot's free
parameters.
"""
from __future__ import annotations

import math
import time
from dataclasses import dataclass, field

import sympy


@dataclass(frozen=True)
class TreeEquations:
    """The input symbols of a tree's generated functions.

    Attributes
    ----------
    robot : symdyn.model.tree.TreeRobot
    q : tuple of sympy.Symbol
        nq configuration symbols (m, unitless quaternion, rad or m).
    v, a, tau : tuple of sympy.Symbol
        nv velocity (m/s, rad/s), acceleration and generalised force (N, N m) symbols.
    params : tuple of sympy.Symbol
        Free parameters of the robot, sorted by name (the ``params=`` order).
    method : str
        ``"programs"``: the functions are straight-line programs over the tree.
    jacobian_frames : tuple of str
        The frames whose Jacobians and drifts are emitted (empty: the frames on leaf
        bodies).
    u : tuple of sympy.Symbol
        One rotor speed (rad/s) per rotor of the robot (empty without rotors): the input
        of ``rotor_forces`` and ``fd_rotors``.
    contact_sets : tuple of str
        The contact sets whose constrained dynamics are emitted, one comma-separated
        string of frame names each (``NAME:6d`` for a 6-D contact; see
        :func:`symdyn.runtime.tree_dynamics.contact_set`); each also gets its impulse
        dynamics.
    task_frames : tuple of str
        The frames whose task-space inertia is emitted (``NAME``: 6 x 6 of the LOCAL
        Jacobian; ``NAME:3d``: 3 x 3 of its linear rows; none by default).
    derivatives : bool
        Whether ``dtau`` and ``dfd`` are emitted (:mod:`symdyn.programs.tree_derivatives`;
        asked for, since on Solo12 they take several times the emission of every other
        function together).
    baumgarte : tuple of float
        The Baumgarte gains (Kp 1/s^2, Kd 1/s) of every contact of the contact sets
        (Pinocchio's ``m_baumgarte_parameters``; (0, 0) by default): ``e = Kp e_p + Kd
        e_v`` is added to the contacts' drift (:func:`symdyn.programs.tree_contacts.
        baumgarte_program`).  With Kp > 0 the contact functions take a fourth input,
        :attr:`anchor`.
    fd_method : {"auto", "ltdl", "aba"}
        How ``fd`` is emitted (:mod:`symdyn.codegen.tree_forward_dynamics`): the
        tree-sparse L^T D L of M, the articulated-body algorithm, or (``"auto"``, the
        default) whichever program has fewer operations.
    """

    robot: object
    q: tuple
    v: tuple
    a: tuple
    tau: tuple
    params: tuple
    method: str = "programs"
    jacobian_frames: tuple = ()
    u: tuple = ()
    contact_sets: tuple = ()
    task_frames: tuple = ()
    derivatives: bool = False
    baumgarte: tuple = (0.0, 0.0)
    fd_method: str = "auto"
    timings: dict = field(default_factory=dict, compare=False)

    @property
    def kind(self) -> str:
        return self.robot.kind

    @property
    def name(self) -> str:
        return self.robot.name

    @property
    def dof(self) -> int:
        """The velocity size nv (what M, h, tau and fd are sized by)."""
        return len(self.v)

    @property
    def nq(self) -> int:
        return len(self.q)

    @property
    def input_symbols(self) -> dict:
        """The symbol vectors generated functions take, by argument name."""
        symbols = {"q": self.q, "v": self.v, "a": self.a, "tau": self.tau,
                   "params": self.params}
        if self.u:
            symbols["u"] = self.u
        if self.anchor:
            symbols["anchor"] = self.anchor
        return symbols

    @property
    def anchor(self) -> tuple:
        """The anchor symbols (m) of the contact functions where Kp > 0: 3 world
        coordinates per contact (with Kp > 0 every contact is a point: a 6-D one is
        refused when emitting), as many as the largest set needs (a set of k contacts
        takes the first 3 k); empty where Kp = 0."""
        if not self.contact_sets or not self.baumgarte[0]:
            return ()
        return _symbols("anchor", 3 * max(len(str(text).split(","))
                                          for text in self.contact_sets))


def _symbols(stem: str, count: int) -> tuple:
    return tuple(sympy.Symbol(f"{stem}{k}", real=True) for k in range(count))


def derive_tree(robot, method: str = "programs", show_progress: bool = False,
                jacobian_frames=(), contacts=(), task_frames=(),
                derivatives: bool = False, baumgarte=(0.0, 0.0)) -> TreeEquations:
    """The :class:`TreeEquations` of ``robot`` (a ``TreeRobot``); ``method`` and
    ``show_progress`` are accepted for the kind registry's signature and ignored;
    ``jacobian_frames`` names the frames whose Jacobians and drifts are emitted;
    ``contacts`` is one contact set (``"FL_FOOT,FR_FOOT"``, ``NAME:6d`` for a 6-D
    contact) or a sequence of them, each emitted as its ``contact_dynamics`` function
    (the frames are checked when emitting), with its ``impulse_dynamics``;
    ``task_frames`` names the frames (``NAME`` or ``NAME:3d``) whose
    ``task_space_inertia`` is emitted; ``baumgarte`` = (Kp, Kd) are the Baumgarte gains
    of every contact (:func:`baumgarte_gains`)."""
    start = time.perf_counter()
    equations = TreeEquations(robot, _symbols("q", robot.nq), _symbols("v", robot.nv),
                              _symbols("a", robot.nv), _symbols("tau", robot.nv),
                              tuple(robot.parameters), jacobian_frames=tuple(jacobian_frames),
                              u=_symbols("u", len(robot.rotors)),
                              contact_sets=(contacts,) if isinstance(contacts, str)
                              else tuple(contacts),
                              task_frames=(task_frames,) if isinstance(task_frames, str)
                              else tuple(task_frames),
                              derivatives=bool(derivatives),
                              baumgarte=baumgarte_gains(baumgarte))
    equations.timings["derive"] = time.perf_counter() - start
    return equations


def baumgarte_gains(value) -> tuple:
    """(Kp, Kd) as two finite floats >= 0 from a pair or a text ``"KP,KD"``; else one
    SymdynError."""
    from ..errors import SymdynError
    items = value.split(",") if isinstance(value, str) else value
    try:
        gains = tuple(float(item) for item in items)
    except (TypeError, ValueError):
        gains = ()
    if len(gains) != 2 or not all(math.isfinite(gain) and gain >= 0 for gain in gains):
        raise SymdynError(f"Baumgarte gains: expected KP,KD, two finite numbers >= 0 "
                          f"(1/s^2, 1/s), got {str(value)[:60]!r}")
    return gains


__all__ = ["TreeEquations", "baumgarte_gains", "derive_tree"]
