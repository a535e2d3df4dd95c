"""The robot description: immutable values, never changed after construction.

A :class:`Robot` is a chain of :class:`Link` rows -- each a Denavit–Hartenberg row or a
general joint frame (a fixed origin, then a motion about a unit axis,
:mod:`symdyn.model.joints`) -- plus the inertial parameters of each link, an optional base
(mounting) transform, tool transform and named frames.  Every number is a SymPy expression,
so that free parameters (``l1``, ``m2`` ...) flow through derivation, code generation and
LaTeX; numbers are made exact as they are stored (:mod:`symdyn.model.exact`).
"""
from __future__ import annotations

import hashlib
from dataclasses import dataclass, field, replace
from typing import ClassVar, Mapping

import sympy

from .exact import exact_angle, exact_numbers
from .joints import Limits, Origin, unit_axis
from .mimic import Mimic, check_mimics, coordinate_indices

REVOLUTE = "revolute"
PRISMATIC = "prismatic"
STANDARD = "standard"
MODIFIED = "modified"
#: the convention of a robot whose links are all general joint frames (no DH rows)
GENERAL = "general"
Z_AXIS = (sympy.Integer(0), sympy.Integer(0), sympy.Integer(1))


def free_parameters(expressions) -> tuple:
    """The free symbols of ``expressions``, sorted by name (the ``params=`` order)."""
    symbols = set()
    for value in expressions:
        symbols |= sympy.sympify(value).free_symbols
    return tuple(sorted(symbols, key=lambda s: s.name))


@dataclass(frozen=True)
class Link:
    """One joint with the inertial data of the link it moves: a row of the DH table or, when
    ``origin`` is given, a general joint frame (:mod:`symdyn.model.joints`).

    Attributes
    ----------
    joint : {"revolute", "prismatic"}
    a, alpha, d, theta : sympy.Expr
        DH parameters (m, rad).  Standard convention: ``a_i, alpha_i``; modified
        (Craig): ``a_{i-1}, alpha_{i-1}``.  For a revolute joint ``theta`` is an offset added
        to q_i; for a prismatic joint ``d`` is an offset added to q_i.  All zero for a
        general joint.
    mass : sympy.Expr
        kg.
    com : tuple of 3 sympy.Expr
        Centre of mass in link frame i (m).
    inertia : tuple of 6 sympy.Expr
        ``(xx, yy, zz, xy, xz, yz)``: entries of the inertia tensor about the COM in the
        axes of frame i (kg m^2); ``xy`` is the (x, y) entry of the tensor, i.e.
        ``-∫ x y dm``.
    viscous, coulomb : sympy.Expr
        Joint-side friction: tau_f = viscous * dq + coulomb * sign(dq).
    motor_inertia, gear_ratio : sympy.Expr
        The rotor inertia reflected through the gear, ``motor_inertia * gear_ratio**2``,
        is added to M_ii.
    origin : Origin or None
        A general joint: ^{i-1}T_i = origin X(q_i), X the rotation about (translation
        along) ``axis``; com and inertia are then in that joint's (child) frame.
    axis : tuple of 3 sympy.Expr
        Unit joint axis in link frame i (general joints; z for DH rows).
    name : str or None
        The joint's name (a URDF joint name), for reports and the manifest.
    limits : Limits
        Position, velocity and effort limits (empty when unknown).
    mimic : Mimic or None
        A mimic joint: its position is ``multiplier q_j + offset`` of the coordinate of
        link ``mimic.joint`` (:mod:`symdyn.model.mimic`), so it is no coordinate itself.
    """

    joint: str
    a: sympy.Expr
    alpha: sympy.Expr
    d: sympy.Expr
    theta: sympy.Expr
    mass: sympy.Expr
    com: tuple
    inertia: tuple
    viscous: sympy.Expr = sympy.Integer(0)
    coulomb: sympy.Expr = sympy.Integer(0)
    motor_inertia: sympy.Expr = sympy.Integer(0)
    gear_ratio: sympy.Expr = sympy.Integer(1)
    origin: Origin | None = None
    axis: tuple = Z_AXIS
    name: str | None = None
    limits: Limits = Limits()
    mimic: Mimic | None = None

    def __post_init__(self):
        # exact numbers before any derivation (symdyn.model.exact): decimals as rationals,
        # angles within 1e-9 of k pi/2 as k pi/2
        for name in ("a", "d", "mass", "viscous", "coulomb", "motor_inertia", "gear_ratio"):
            object.__setattr__(self, name, exact_numbers(getattr(self, name)))
        for name in ("alpha", "theta"):
            object.__setattr__(self, name, exact_angle(getattr(self, name)))
        object.__setattr__(self, "com", tuple(exact_numbers(c) for c in self.com))
        object.__setattr__(self, "inertia", tuple(exact_numbers(c) for c in self.inertia))
        object.__setattr__(self, "axis", unit_axis(self.axis))
        if self.origin is None and self.axis != Z_AXIS:
            raise ValueError("a DH row moves about z; give an origin for another axis")
        if self.origin is not None and any(v != 0 for v in (self.a, self.alpha, self.d,
                                                            self.theta)):
            raise ValueError("a general joint (origin, axis) has no DH parameters")

    @classmethod
    def general(cls, joint, origin, axis, mass, com, inertia, **options) -> "Link":
        """A general joint frame: ^{i-1}T_i = origin X(q_i) about/along ``axis``."""
        zero = sympy.Integer(0)
        return cls(joint, zero, zero, zero, zero, mass, com, inertia, origin=origin,
                   axis=axis, **options)

    @property
    def is_general(self) -> bool:
        """True for a general joint frame (origin and axis), False for a DH row."""
        return self.origin is not None

    @property
    def is_revolute(self) -> bool:
        return self.joint == REVOLUTE

    @property
    def inertia_matrix(self) -> sympy.Matrix:
        """The 3x3 inertia tensor about the COM, frame-i axes (kg m^2)."""
        xx, yy, zz, xy, xz, yz = self.inertia
        return sympy.Matrix([[xx, xy, xz], [xy, yy, yz], [xz, yz, zz]])

    @property
    def reflected_motor_inertia(self) -> sympy.Expr:
        """``motor_inertia * gear_ratio**2``: the rotor inertia seen at the joint."""
        return self.motor_inertia * self.gear_ratio ** 2

    def expressions(self) -> tuple:
        """Every expression of this link, in a fixed order."""
        values = (self.a, self.alpha, self.d, self.theta, self.mass, *self.com, *self.inertia,
                  self.viscous, self.coulomb, self.motor_inertia, self.gear_ratio)
        if self.origin is not None:
            values += (*self.origin.expressions(), *self.axis)
        if self.mimic is not None:
            values += self.mimic.expressions()
        return values

    def substitute(self, function) -> "Link":
        """A copy with ``function`` applied to every expression."""
        return replace(
            self, a=function(self.a), alpha=function(self.alpha), d=function(self.d),
            theta=function(self.theta), mass=function(self.mass),
            com=tuple(function(c) for c in self.com),
            inertia=tuple(function(c) for c in self.inertia), viscous=function(self.viscous),
            coulomb=function(self.coulomb), motor_inertia=function(self.motor_inertia),
            gear_ratio=function(self.gear_ratio),
            origin=None if self.origin is None else self.origin.substitute(function),
            mimic=None if self.mimic is None else self.mimic.substitute(function))


class ParameterisedModel:
    """What every model has (a chain, a tree, a quadrotor): its free parameters, read
    from its ``expressions()``."""

    @property
    def parameters(self) -> tuple:
        """The free symbols of the model, sorted by name (the ``params=`` order)."""
        return free_parameters(self.expressions())

    @property
    def parameter_names(self) -> tuple:
        return tuple(s.name for s in self.parameters)


class LinkedModel(ParameterisedModel):
    """What every model made of :class:`Link` rows has (a chain, a tree): its free
    parameters and whether any joint has friction."""

    @property
    def has_friction(self) -> bool:
        return any(link.viscous != 0 or link.coulomb != 0 for link in self.links)

    @property
    def has_coulomb_friction(self) -> bool:
        return any(link.coulomb != 0 for link in self.links)

    def without_coulomb(self):
        """The same model with every joint's Coulomb friction F_c sign(dq) (``coulomb``, a
        URDF's ``<dynamics friction>``) set to zero, the viscous F_v dq kept: tau_f = F_v dq.
        sign(dq) has no derivative at dq = 0, where trajectories start and stop, so a
        gradient-based solver (IPOPT through CasADi) or ``jax.grad`` needs it gone."""
        return replace(self, links=tuple(replace(link, coulomb=sympy.Integer(0))
                                         for link in self.links))


@dataclass(frozen=True)
class Robot(LinkedModel):
    """A serial manipulator.

    Attributes
    ----------
    name : str
        ``[a-z][a-z0-9_]*``; also the C prefix and module name.
    convention : {"standard", "modified"}
    gravity : tuple of 3 sympy.Expr
        Gravitational acceleration in the base frame (m/s^2), e.g. ``(0, 0, -9.81)``.
    links : tuple of Link
        Base to tip.
    source : str
        Where the robot came from (a path or ``"<generated>"``); not part of its identity.
    base : Origin or None
        The pose of the base frame (frame 0) in the world frame, in which ``gravity`` is
        given (a robot on a wall or a tilted pedestal); None: they coincide.
    tool : Origin or None
        The tool frame in the last link's frame; ``fk`` is its pose.  None: the last link
        frame.
    frames : tuple of Frame
        Named frames fixed to links (URDF fixed links, sensors), for
        :func:`symdyn.symbolic.kinematics.frame_pose`.
    """

    kind: ClassVar[str] = "manipulator"

    name: str
    convention: str
    gravity: tuple
    links: tuple
    source: str = field(default="<memory>", compare=False)
    base: Origin | None = None
    tool: Origin | None = None
    frames: tuple = ()

    def __post_init__(self):
        object.__setattr__(self, "gravity", tuple(exact_numbers(g) for g in self.gravity))
        object.__setattr__(self, "links", tuple(self.links))
        object.__setattr__(self, "frames", tuple(self.frames))
        check_mimics(self.links)
        for origin in ("base", "tool"):
            if getattr(self, origin) is not None and getattr(self, origin).is_identity:
                object.__setattr__(self, origin, None)

    @property
    def dof(self) -> int:
        """Number of generalised coordinates n: the joints that are no mimic joints (all
        of them for most robots; :mod:`symdyn.model.mimic`)."""
        return len(self.coordinates)

    @property
    def coordinates(self) -> tuple:
        """Indices in ``links`` of the joints that are coordinates (no ``mimic``)."""
        return coordinate_indices(self.links)

    @property
    def has_mimic(self) -> bool:
        """True when some joint follows another (:mod:`symdyn.model.mimic`)."""
        return len(self.coordinates) != len(self.links)


    @property
    def joint_names(self) -> tuple:
        """The coordinates' joint names (``joint1`` ... where a link has none), in q's
        order; mimic joints are not coordinates (:attr:`link_joint_names` has every one)."""
        names = self.link_joint_names
        return tuple(names[i] for i in self.coordinates)

    @property
    def link_joint_names(self) -> tuple:
        """The name of every link's joint, mimic joints included."""
        return tuple(link.name or f"joint{i + 1}" for i, link in enumerate(self.links))

    @property
    def frame_names(self) -> tuple:
        return tuple(frame.name for frame in self.frames)

    def expressions(self) -> tuple:
        values = list(self.gravity)
        for link in self.links:
            values.extend(link.expressions())
        for origin in (self.base, self.tool):
            if origin is not None:
                values.extend(origin.expressions())
        return tuple(values)

    def hash(self) -> str:
        """A SHA-256 of the robot's content (stable across runs and SymPy versions)."""
        digest = hashlib.sha256()
        digest.update(f"{self.name}|{self.convention}|".encode())
        for link in self.links:
            digest.update(link.joint.encode())
            if link.is_general:
                digest.update(b"general|")
            if link.mimic is not None:
                digest.update(f"mimic|{link.mimic.joint}|".encode())
        for marker, origin in (("base", self.base), ("tool", self.tool)):
            if origin is not None:
                digest.update(marker.encode())
        for value in self.expressions():
            digest.update(sympy.srepr(sympy.sympify(value)).encode())
            digest.update(b"|")
        for frame in self.frames:
            digest.update(f"frame|{frame.name}|{frame.link}|".encode())
            for value in frame.origin.expressions():
                digest.update(sympy.srepr(value).encode())
        return digest.hexdigest()

    def substitute(self, values: Mapping) -> "Robot":
        """A new robot with free parameters replaced by ``values`` (symbol or name → value)."""
        mapping = {}
        by_name = {s.name: s for s in self.parameters}
        for key, value in values.items():
            symbol = by_name.get(key, key) if isinstance(key, str) else key
            mapping[symbol] = sympy.sympify(value)

        def sub(expression):
            return sympy.sympify(expression).xreplace(mapping)

        links = tuple(link.substitute(sub) for link in self.links)
        base = None if self.base is None else self.base.substitute(sub)
        tool = None if self.tool is None else self.tool.substitute(sub)
        frames = tuple(replace(frame, origin=frame.origin.substitute(sub))
                       for frame in self.frames)
        return replace(self, gravity=tuple(sub(g) for g in self.gravity), links=links,
                       base=base, tool=tool, frames=frames)
