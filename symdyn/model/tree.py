"""A kinematic tree of rigid bodies on a fixed, floating or planar base, as an immutable
symbolic value (the model kind ``tree``).

Bodies
------
Body 0 is the **base body**: the world for a fixed base, the free-flying root for a
floating base.  Links ``1 .. n`` (``links[0] .. links[n-1]``) are general joint frames
(:class:`symdyn.model.robot.Link` with an ``origin`` and a unit ``axis``), each placed in
its parent's frame: ^{parent}T_k = origin_k X_k(q_k), X the rotation about (translation
along) the axis.  ``parents[k]`` is the index of link ``k``'s parent **among the links**,
or ``-1`` (:data:`symdyn.model.topology.WORLD`) for a link on the base body, so the
parents form a :class:`~symdyn.model.topology.Topology` over the links.  Link k's centre of
mass and inertia are in its own (child) frame, as for a general manipulator joint.

Base
----
``base = "fixed"``: the base body is the world; q = joint positions, v = joint velocities,
nq = nv = n.

``base = "floating"`` (Pinocchio's free flyer, ``JointModelFreeFlyer``): q = (position of
the base frame in the world (m), unit quaternion x y z w of its orientation, joint
positions), v = (linear velocity of the base origin, angular velocity, both in the base
frame, then joint velocities); nq = n + 7, nv = n + 6.  The base body carries ``base_body``
(mass, centre of mass and inertia in the base frame).

A planar base (x, y, yaw) is not a base type of its own: it is two prismatic links and a
revolute link with zero mass, so every algorithm treats it as joints.

Named frames
------------
``frames`` are :class:`~symdyn.model.joints.Frame` values fixed to a body: ``Frame.link``
is 0 for the base body and k for link k (1-based, as for a manipulator).

Rotors
------
``rotors`` (aerial manipulators) are :class:`~symdyn.model.rotor.Rotor` values fixed to a
body (the same numbering as frames); their speeds are inputs ``u`` of the functions
``rotor_forces`` and ``fd_rotors`` besides the joint torques.  A tree without rotors is
exactly what it was before they existed (same expressions, same hash).
"""
from __future__ import annotations

import hashlib
from dataclasses import dataclass, field, replace
from typing import ClassVar, Mapping

import sympy

from .exact import exact_numbers
from .robot import Link, LinkedModel
from .rotor import Rotor
from .topology import WORLD, Topology

FIXED = "fixed"
FLOATING = "floating"
BASES = (FIXED, FLOATING)


@dataclass(frozen=True)
class RigidBody:
    """Inertial data of one body, in its own frame.

    Attributes
    ----------
    mass : sympy.Expr
        kg.
    com : tuple of 3 sympy.Expr
        Centre of mass (m).
    inertia : tuple of 6 sympy.Expr
        ``(xx, yy, zz, xy, xz, yz)`` about the centre of mass (kg m^2), as :class:`Link`.
    """

    mass: sympy.Expr = sympy.Integer(0)
    com: tuple = (0, 0, 0)
    inertia: tuple = (0, 0, 0, 0, 0, 0)

    def __post_init__(self):
        object.__setattr__(self, "mass", exact_numbers(self.mass))
        object.__setattr__(self, "com", tuple(exact_numbers(c) for c in self.com))
        object.__setattr__(self, "inertia", tuple(exact_numbers(c) for c in self.inertia))
        if len(self.com) != 3 or len(self.inertia) != 6:
            raise ValueError("a rigid body has a 3-vector com and 6 inertia entries")

    @property
    def inertia_matrix(self) -> sympy.Matrix:
        xx, yy, zz, xy, xz, yz = self.inertia
        return sympy.Matrix([[xx, xy, xz], [xy, yy, yz], [xz, yz, zz]])

    def expressions(self) -> tuple:
        return (self.mass, *self.com, *self.inertia)

    def substitute(self, function) -> "RigidBody":
        return RigidBody(function(self.mass), tuple(function(c) for c in self.com),
                         tuple(function(c) for c in self.inertia))


@dataclass(frozen=True)
class TreeRobot(LinkedModel):
    """A tree of links on a base body (model kind ``tree``).

    Attributes
    ----------
    name : str
        ``[a-z][a-z0-9_]*``; also the C prefix and module name.
    links : tuple of Link
        General joint frames (``origin`` set), in topological order: every parent before
        its children.
    parents : tuple of int
        ``parents[k]``: the index in ``links`` of link k's parent, ``-1`` for the base body.
    base : {"fixed", "floating"}
    base_body : RigidBody
        Inertial data of the base body (used only for a floating base).
    gravity : tuple of 3 sympy.Expr
        The world's gravitational acceleration (m/s^2).
    frames : tuple of Frame
        Named frames; ``Frame.link`` 0 is the base body, k is link k (1-based).
    base_name : str
        The base body's name (the URDF root link).
    link_names : tuple of str
        The body name of each link (URDF child link names); the joint names are the
        links' ``name``.
    rotors : tuple of Rotor
        Rotors fixed to its bodies (:mod:`symdyn.model.rotor`); empty for most robots.
    source : str
        Where the robot came from; not part of its identity.
    """

    kind: ClassVar[str] = "tree"

    name: str
    links: tuple
    parents: tuple
    base: str = FIXED
    base_body: RigidBody = RigidBody()
    gravity: tuple = (0, 0, sympy.Rational(-981, 100))
    frames: tuple = ()
    base_name: str = "base"
    link_names: tuple = ()
    rotors: tuple = ()
    source: str = field(default="<memory>", compare=False)

    def __post_init__(self):
        set_ = object.__setattr__
        set_(self, "links", tuple(self.links))
        set_(self, "parents", tuple(int(p) for p in self.parents))
        set_(self, "frames", tuple(self.frames))
        set_(self, "rotors", tuple(self.rotors))
        set_(self, "gravity", tuple(exact_numbers(g) for g in self.gravity))
        if not self.link_names:
            set_(self, "link_names", tuple(f"link{k + 1}" for k in range(len(self.links))))
        set_(self, "link_names", tuple(self.link_names))
        if self.base not in BASES:
            raise ValueError(f"base must be one of {', '.join(BASES)}, not {self.base!r}")
        if len(self.parents) != len(self.links) or len(self.link_names) != len(self.links):
            raise ValueError("a tree needs one parent and one body name per link")
        for link in self.links:
            if not isinstance(link, Link) or not link.is_general:
                raise ValueError("tree links are general joint frames (Link with origin)")
        if not self.topology.is_topological:
            raise ValueError("tree links must be in topological order (parents first)")
        for frame in self.frames:
            if not 0 <= frame.link <= len(self.links):
                raise ValueError(f"frame {frame.name!r}: no body {frame.link}")
        for rotor in self.rotors:
            if not isinstance(rotor, Rotor) or not 0 <= rotor.body <= len(self.links):
                raise ValueError(f"rotor {getattr(rotor, 'name', rotor)!r}: not a Rotor on "
                                 "one of the tree's bodies")

    # -- sizes and structure --------------------------------------------------------
    @property
    def topology(self) -> Topology:
        """The links' tree (parents among the links, ``-1`` for the base body)."""
        return Topology(self.parents)

    @property
    def dof(self) -> int:
        """Number of joints n (not counting the base)."""
        return len(self.links)

    @property
    def floating(self) -> bool:
        return self.base == FLOATING

    @property
    def nq(self) -> int:
        """Configuration size: n, or n + 7 on a floating base."""
        return self.dof + (7 if self.floating else 0)

    @property
    def nv(self) -> int:
        """Velocity size: n, or n + 6 on a floating base."""
        return self.dof + (6 if self.floating else 0)

    @property
    def joint_names(self) -> tuple:
        return tuple(link.name or f"joint{k + 1}" for k, link in enumerate(self.links))

    @property
    def body_names(self) -> tuple:
        """The base body's name, then each link's body name (index = ``Frame.link``)."""
        return (self.base_name, *self.link_names)

    @property
    def frame_names(self) -> tuple:
        return tuple(frame.name for frame in self.frames)

    @property
    def is_chain(self) -> bool:
        return self.parents == tuple(range(-1, self.dof - 1))

    # -- parameters and identity ----------------------------------------------------
    def expressions(self) -> tuple:
        values = list(self.gravity)
        if self.floating:
            values.extend(self.base_body.expressions())
        for link in self.links:
            values.extend(link.expressions())
        for frame in self.frames:
            values.extend(frame.origin.expressions())
        for rotor in self.rotors:
            values.extend(rotor.expressions())
        return tuple(values)

    def hash(self) -> str:
        """A SHA-256 of the robot's content (stable across runs and SymPy versions)."""
        digest = hashlib.sha256()
        digest.update(f"tree|{self.name}|{self.base}|{self.parents}|".encode())
        digest.update(f"{self.base_name}|{self.link_names}|".encode())
        for link in self.links:
            digest.update(f"{link.joint}|{link.name}|".encode())
        for value in self.expressions():
            digest.update(sympy.srepr(sympy.sympify(value)).encode())
            digest.update(b"|")
        for frame in self.frames:
            digest.update(f"frame|{frame.name}|{frame.link}|".encode())
        for rotor in self.rotors:
            digest.update(f"rotor|{rotor.name}|{rotor.body}|{rotor.spin}|".encode())
        return digest.hexdigest()

    def substitute(self, values: Mapping) -> "TreeRobot":
        """A new tree with free parameters replaced by ``values`` (symbol or name → value)."""
        by_name = {s.name: s for s in self.parameters}
        mapping = {(by_name.get(k, k) if isinstance(k, str) else k): sympy.sympify(v)
                   for k, v in values.items()}

        def sub(expression):
            return sympy.sympify(expression).xreplace(mapping)

        return replace(self, gravity=tuple(sub(g) for g in self.gravity),
                       base_body=self.base_body.substitute(sub),
                       links=tuple(link.substitute(sub) for link in self.links),
                       frames=tuple(replace(f, origin=f.origin.substitute(sub))
                                    for f in self.frames),
                       rotors=tuple(rotor.substitute(sub) for rotor in self.rotors))


__all__ = ["BASES", "FIXED", "FLOATING", "RigidBody", "Rotor", "TreeRobot", "WORLD"]
