"""The quadrotor description (``kind: quadrotor``): a rigid body driven by four rotors.

Thrust of rotor i is f_i = k_f w_i^2 along body z, its reaction moment k_m w_i^2 about body
z with the sign of ``rotor_directions[i]``; the file keys are read by
:mod:`symdyn.io.quadrotor_file`.
"""
from __future__ import annotations

import hashlib
from dataclasses import dataclass, field
from typing import ClassVar

import sympy

from .robot import ParameterisedModel

#: The 12 states: world position, ZYX Euler angles (R = Rz(psi) Ry(theta) Rx(phi)), world
#: velocity, body angular velocity.
STATE_NAMES = ("x", "y", "z", "phi", "theta", "psi", "vx", "vy", "vz", "p", "q", "r")


@dataclass(frozen=True)
class Quadrotor(ParameterisedModel):
    """A rigid body driven by four rotors.

    Attributes
    ----------
    name : str
    mass : sympy.Expr
        kg.
    inertia : tuple of 6 sympy.Expr
        ``(xx, yy, zz, xy, xz, yz)`` about the COM, body axes (kg m^2).
    arm_length : sympy.Expr
        Distance of each rotor from the centre (m).
    thrust_coefficient, drag_coefficient : sympy.Expr
        k_f (N s^2) and k_m (N m s^2).
    configuration : {"plus", "x"}
    rotor_directions : tuple of four of +1 / -1
        Sign of each rotor's reaction moment about body z.
    gravity : sympy.Expr
        Magnitude (m/s^2), acting along -z of the world.
    """

    name: str
    mass: sympy.Expr
    inertia: tuple
    arm_length: sympy.Expr
    thrust_coefficient: sympy.Expr
    drag_coefficient: sympy.Expr
    configuration: str
    rotor_directions: tuple
    gravity: sympy.Expr
    source: str = field(default="<memory>", compare=False)
    kind: ClassVar[str] = "quadrotor"

    @property
    def inertia_matrix(self) -> sympy.Matrix:
        xx, yy, zz, xy, xz, yz = self.inertia
        return sympy.Matrix([[xx, xy, xz], [xy, yy, yz], [xz, yz, zz]])

    def expressions(self) -> tuple:
        return (self.mass, *self.inertia, self.arm_length, self.thrust_coefficient,
                self.drag_coefficient, self.gravity)

    @property
    def dof(self) -> int:
        return 6

    def rotor_positions(self) -> list:
        """Rotor centres in the body frame: plus at (l,0,0), (0,l,0), (-l,0,0), (0,-l,0);
        x rotated by +45 degrees about body z."""
        l = self.arm_length
        if self.configuration == "plus":
            return [sympy.Matrix(p) for p in ((l, 0, 0), (0, l, 0), (-l, 0, 0), (0, -l, 0))]
        h = l / sympy.sqrt(2)
        return [sympy.Matrix(p) for p in ((h, h, 0), (-h, h, 0), (-h, -h, 0), (h, -h, 0))]

    def hash(self) -> str:
        digest = hashlib.sha256(f"quadrotor|{self.name}|{self.configuration}|".encode())
        digest.update(repr(self.rotor_directions).encode())
        for value in self.expressions():
            digest.update(sympy.srepr(sympy.sympify(value)).encode() + b"|")
        return digest.hexdigest()

