"""General joint frames: a fixed origin transform, then a motion about (or along) a unit axis.

This is URDF's joint model.  For joint i between link i-1 and link i,

    ^{i-1}T_i(q_i) = O_i  X_i(q_i),      O_i = Trans(xyz_i) Rz(yaw_i) Ry(pitch_i) Rx(roll_i),

with X_i a rotation by q_i about the unit axis a_i (revolute) or a translation by q_i along
it (prismatic), a_i given in link frame i (which is also the joint's frame).  Link i's
inertial data are given in frame i.  Denavit–Hartenberg rows are special cases (a_i = z).

The derivations and their programs move every joint about the z axis of its *body frame*;
a general joint gets there through its *alignment*, a constant rotation A_i with
A_i e_z = a_i, since X_i(q) = A_i Z(q) A_i^T (Z the same motion about z):

    ^{i-1}T_i = (O_i A_i) Z(q_i) A_i^T,

i.e. fixed part before F_i = O_i A_i, motion Z(q_i), fixed part after P_i = A_i^T, the form
the kinematics (:mod:`symdyn.symbolic.kinematics`) uses for DH rows too.  For an axis along
+-x, +-y or +-z the alignment is a signed permutation, so exact zeros and ones stay exact and
the generated code is as short as for a DH table.
"""
from __future__ import annotations

from dataclasses import dataclass

import sympy

from .exact import exact_angle, exact_numbers, exact_unit
from .spatial import rotation_onto, rotation_rpy, rpy_from_rotation, transform


def _exact_tuple(values, what: str, angles: bool = False) -> tuple:
    values = tuple(values)
    if len(values) != 3:
        raise ValueError(f"{what}: expected 3 values, got {len(values)}")
    convert = exact_angle if angles else exact_numbers
    return tuple(convert(v) for v in values)


@dataclass(frozen=True)
class Origin:
    """A fixed transform ``Trans(xyz) Rz(yaw) Ry(pitch) Rx(roll)`` (URDF's ``<origin>``).

    Attributes
    ----------
    xyz : tuple of 3 sympy.Expr
        Translation, m.
    rpy : tuple of 3 sympy.Expr
        Roll, pitch, yaw about the fixed x, y, z axes, rad.
    """

    xyz: tuple = (0, 0, 0)
    rpy: tuple = (0, 0, 0)

    def __post_init__(self):
        object.__setattr__(self, "xyz", _exact_tuple(self.xyz, "xyz"))
        object.__setattr__(self, "rpy", _exact_tuple(self.rpy, "rpy", angles=True))

    @classmethod
    def from_matrix(cls, matrix) -> "Origin":
        """The origin of a 4x4 homogeneous transform (a composed one: DH rows in general
        form); its rotation read back as angles by
        :func:`symdyn.model.spatial.rpy_from_rotation`, no entry made exact on its own."""
        matrix = sympy.Matrix(matrix)
        return cls(tuple(exact_unit(matrix[i, 3]) for i in range(3)),
                   rpy_from_rotation(matrix[:3, :3]))

    @property
    def rotation(self) -> sympy.Matrix:
        """Rz(yaw) Ry(pitch) Rx(roll), 3x3 (:func:`symdyn.model.spatial.rotation_rpy`:
        each angle exact as a whole, no entry snapped on its own)."""
        return rotation_rpy(self.rpy)

    @property
    def matrix(self) -> sympy.Matrix:
        """The 4x4 homogeneous transform."""
        return transform(self.rotation, self.xyz)

    @property
    def is_identity(self) -> bool:
        return all(v == 0 for v in (*self.xyz, *self.rpy))

    def expressions(self) -> tuple:
        return (*self.xyz, *self.rpy)

    def substitute(self, function) -> "Origin":
        return Origin(tuple(function(v) for v in self.xyz), tuple(function(v) for v in self.rpy))


def unit_axis(axis) -> tuple:
    """``axis`` scaled to unit length, components within 1e-9 of 0 and +-1 made exact.

    Raises
    ------
    ValueError
        For a zero axis or one with free symbols (the joint axis must be numeric).
    """
    values = _exact_tuple(axis, "axis")
    if any(sympy.sympify(v).free_symbols for v in values):
        raise ValueError("the joint axis must be numeric")
    norm_squared = sum(v * v for v in values)
    if float(norm_squared) < 1e-24:
        raise ValueError("the joint axis is zero")
    if norm_squared != 1:
        if norm_squared.is_Rational and sympy.sqrt(norm_squared).is_Rational:
            norm = sympy.sqrt(norm_squared)
            values = tuple(v / norm for v in values)
        else:
            norm = float(norm_squared) ** 0.5
            values = tuple(sympy.Float(float(v) / norm) for v in values)
    return tuple(exact_unit(v) for v in values)


#: alignments of the six signed basis axes: signed permutations with A e_z = axis
_BASIS_ALIGNMENTS = {
    (0, 0, 1): ((1, 0, 0), (0, 1, 0), (0, 0, 1)),
    (0, 0, -1): ((1, 0, 0), (0, -1, 0), (0, 0, -1)),       # Rx(pi)
    (1, 0, 0): ((0, 0, 1), (0, 1, 0), (-1, 0, 0)),         # Ry(pi/2)
    (-1, 0, 0): ((0, 0, -1), (0, 1, 0), (1, 0, 0)),        # Ry(-pi/2)
    (0, 1, 0): ((1, 0, 0), (0, 0, 1), (0, -1, 0)),         # Rx(-pi/2)
    (0, -1, 0): ((1, 0, 0), (0, 0, -1), (0, 1, 0)),        # Rx(pi/2)
}


def alignment(axis) -> sympy.Matrix:
    """The constant rotation A (3x3) with A e_z = ``axis`` (a unit vector).

    A signed permutation for the six basis directions; otherwise the rotation about
    e_z x axis (Rodrigues), taken from -e_z when the axis points downwards so that it stays
    well conditioned: with u = +-e_z, v = u x a, c = u . a >= 0,
    A = (I + [v]x + [v]x^2 / (1 + c)) S, S = I or Rx(pi)
    (:func:`symdyn.model.spatial.rotation_onto`).
    """
    key = tuple(int(v) if v in (0, 1, -1) else None for v in axis)
    if key in _BASIS_ALIGNMENTS:
        return sympy.Matrix(_BASIS_ALIGNMENTS[key])
    downward = float(axis[2]) < 0
    rotation = rotation_onto([0, 0, -1 if downward else 1], axis)
    if downward:
        rotation = rotation * sympy.diag(1, -1, -1)
    return rotation.applyfunc(lambda e: exact_unit(sympy.expand(e)))


@dataclass(frozen=True)
class Limits:
    """Joint limits (URDF ``<limit>``); None where not given.

    Attributes
    ----------
    lower, upper : float or None
        Position, rad or m (none for a continuous joint).
    velocity : float or None
        rad/s or m/s.
    effort : float or None
        N m or N.
    """

    lower: float | None = None
    upper: float | None = None
    velocity: float | None = None
    effort: float | None = None

    def __post_init__(self):
        for name in ("lower", "upper", "velocity", "effort"):
            value = getattr(self, name)
            if value is not None:
                object.__setattr__(self, name, float(value))

    def as_dict(self) -> dict:
        return {name: getattr(self, name) for name in ("lower", "upper", "velocity", "effort")
                if getattr(self, name) is not None}

    @property
    def is_empty(self) -> bool:
        return not self.as_dict()


@dataclass(frozen=True)
class Frame:
    """A named frame fixed to a link of the chain (a tool flange, a sensor, a fixed URDF
    link).

    Attributes
    ----------
    name : str
    link : int
        0 for the base (world) frame, k for link k's frame.
    origin : Origin
        The frame's pose in that link's frame.
    """

    name: str
    link: int
    origin: Origin = Origin()

