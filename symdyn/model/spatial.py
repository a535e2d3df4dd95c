"""Rotations and homogeneous transforms, symbolic (SymPy) and numeric (numpy): the one
module of spatial helpers.

Conventions: a rotation ``R`` maps child-frame coordinates to parent-frame ones; a
homogeneous transform is ``[[R, p], [0, 1]]`` with ``p`` the child origin in the parent.
The symbolic forms take SymPy (or plain) angles and return ``sympy.Matrix``; the
``numeric_`` forms take floats and return float64 arrays.
"""
from __future__ import annotations

import numpy as np
import sympy

from .exact import cos_sin


def rotation_x(angle) -> sympy.Matrix:
    """Rx(angle), 3x3; a constant angle's cosine and sine are made exact where they
    are within 1e-9 of 0 or +-1 (:func:`symdyn.model.exact.cos_sin`)."""
    c, s = cos_sin(angle)
    return sympy.Matrix([[1, 0, 0], [0, c, -s], [0, s, c]])


def rotation_y(angle) -> sympy.Matrix:
    """Ry(angle), 3x3; a constant angle's cosine and sine are made exact where they
    are within 1e-9 of 0 or +-1 (:func:`symdyn.model.exact.cos_sin`)."""
    c, s = cos_sin(angle)
    return sympy.Matrix([[c, 0, s], [0, 1, 0], [-s, 0, c]])


def rotation_z(angle) -> sympy.Matrix:
    """Rz(angle), 3x3; a constant angle's cosine and sine are made exact where they
    are within 1e-9 of 0 or +-1 (:func:`symdyn.model.exact.cos_sin`)."""
    c, s = cos_sin(angle)
    return sympy.Matrix([[c, -s, 0], [s, c, 0], [0, 0, 1]])


def transform(rotation=None, translation=(0, 0, 0)) -> sympy.Matrix:
    """The 4x4 homogeneous transform ``[[rotation, translation], [0, 1]]``."""
    matrix = sympy.eye(4)
    if rotation is not None:
        matrix[:3, :3] = rotation
    matrix[:3, 3] = sympy.Matrix(list(translation))
    return matrix


def translation(x=0, y=0, z=0) -> sympy.Matrix:
    """The 4x4 transform of a pure translation by (x, y, z)."""
    return transform(None, (x, y, z))


def skew(vector) -> sympy.Matrix:
    """[v]x, the 3x3 matrix with [v]x w = v x w."""
    x, y, z = vector
    return sympy.Matrix([[0, -z, y], [z, 0, -x], [-y, x, 0]])


def rotation_onto(start, end) -> sympy.Matrix:
    """The rotation (3x3) about start x end that turns the unit vector ``start`` onto the
    unit vector ``end``, for start . end > -1 (Rodrigues with sin(angle) = |v|):

        v = start x end,  c = start . end,  R = I + [v]x + [v]x^2 / (1 + c).
    """
    start, end = sympy.Matrix(start), sympy.Matrix(end)
    turn = skew(start.cross(end))
    return sympy.eye(3) + turn + turn * turn / (1 + start.dot(end))


def numeric_rotation_x(angle: float) -> np.ndarray:
    """Rx(angle), 3x3 float64."""
    c, s = np.cos(angle), np.sin(angle)
    return np.array([[1.0, 0, 0], [0, c, -s], [0, s, c]])


def numeric_rotation_y(angle: float) -> np.ndarray:
    """Ry(angle), 3x3 float64."""
    c, s = np.cos(angle), np.sin(angle)
    return np.array([[c, 0, s], [0, 1.0, 0], [-s, 0, c]])


def numeric_rotation_z(angle: float) -> np.ndarray:
    """Rz(angle), 3x3 float64."""
    c, s = np.cos(angle), np.sin(angle)
    return np.array([[c, -s, 0], [s, c, 0], [0, 0, 1.0]])


def numeric_rotation_about(axis, angle: float) -> np.ndarray:
    """The rotation by ``angle`` (rad) about the unit ``axis`` (3,), 3x3 float64
    (Rodrigues: R = I + sin(angle) [a]x + (1 - cos(angle)) [a]x^2)."""
    turn = numeric_skew(axis)
    return np.eye(3) + np.sin(angle) * turn + (1.0 - np.cos(angle)) * (turn @ turn)


def numeric_rpy_rotation(roll: float, pitch: float, yaw: float) -> np.ndarray:
    """Rz(yaw) Ry(pitch) Rx(roll) (URDF's fixed-axis roll, pitch, yaw), 3x3 float64."""
    return numeric_rotation_z(yaw) @ numeric_rotation_y(pitch) @ numeric_rotation_x(roll)


def numeric_z_alignment(axis) -> np.ndarray:
    """A rotation B (3x3 float64) whose third column is the unit ``axis`` (B e_z = axis):
    the first column is a basis vector (e_x, or e_y for an axis near x) made orthogonal to
    it, the second their cross product."""
    axis = np.asarray(axis, dtype=float)
    helper = np.array([1.0, 0, 0]) if abs(axis[0]) < 0.9 else np.array([0, 1.0, 0])
    first = helper - helper @ axis * axis
    first /= np.linalg.norm(first)
    return np.column_stack([first, np.cross(axis, first), axis])


def numeric_transform(rotation=None, translation=(0.0, 0.0, 0.0)) -> np.ndarray:
    """The 4x4 float64 homogeneous transform ``[[rotation, translation], [0, 1]]``."""
    matrix = np.eye(4)
    if rotation is not None:
        matrix[:3, :3] = rotation
    matrix[:3, 3] = translation
    return matrix


def numeric_translation(x: float = 0.0, y: float = 0.0, z: float = 0.0) -> np.ndarray:
    """The 4x4 float64 transform of a pure translation by (x, y, z)."""
    return numeric_transform(None, (x, y, z))


def rotation_rpy(rpy) -> sympy.Matrix:
    """R = Rz(yaw) Ry(pitch) Rx(roll) of ``rpy = (roll, pitch, yaw)`` (URDF's fixed-axis
    angles, rad), 3x3, each angle made exact as a whole and no entry snapped on its own
    (an entry of 4e-10, e.g. of rpy = (0.27931, 5.4949e-5, -1.9159e-4), stays 4e-10)."""
    roll, pitch, yaw = rpy
    if all(angle == 0 for angle in rpy):
        return sympy.eye(3)
    return (rotation_z(yaw) * rotation_y(pitch) * rotation_x(roll)).applyfunc(sympy.expand)


def origin_transform(xyz, rpy) -> sympy.Matrix:
    """The 4x4 transform Trans(xyz) Rz(yaw) Ry(pitch) Rx(roll) of a URDF ``<origin>``."""
    return transform(rotation_rpy(rpy), xyz)


def axis_rotation(axis, angle) -> sympy.Matrix:
    """The rotation by ``angle`` (rad) about the unit ``axis`` (Rodrigues), 3x3:

        R = E + sin(angle) [a]x + (1 - cos(angle)) [a]x^2,

    with the angle made exact as a whole (:func:`symdyn.model.exact.cos_sin`)."""
    x, y, z = axis
    skew = sympy.Matrix([[0, -z, y], [z, 0, -x], [-y, x, 0]])
    cosine, sine = cos_sin(angle)
    return sympy.eye(3) + sine * skew + (1 - cosine) * skew * skew


#: digits of the arithmetic in which a composed rotation is read back as angles
_DIGITS = 50


def rpy_from_rotation(rotation) -> tuple:
    """(roll, pitch, yaw) with Rz(yaw) Ry(pitch) Rx(roll) = ``rotation`` (3x3, exact or
    numeric entries), as SymPy Floats of 50 digits; pitch in [-pi/2, pi/2].

    For a rotation composed of several given ones (fixed joints merged into the next
    joint's origin).  The entries are read as they are, never snapped to 0 or +-1 first:
    near a gimbal lock (pitch = +-pi/2) roll and yaw are recovered from entries of the size
    of cos(pitch) and their error grows like (error of the entries) / cos(pitch); in 50-digit
    arithmetic that stays far below double precision, so the rotation the angles give back
    differs from ``rotation`` by round-off only.  At an exact lock (cos(pitch) below 1e-40)
    yaw is 0 and the roll carries the whole turn about the locked axis.  A rotation with
    free symbols (a DH row with a symbolic twist) gets the exact atan2 forms instead.
    """
    r = sympy.Matrix(rotation)
    if any(sympy.sympify(entry).free_symbols for entry in r):
        return (sympy.atan2(r[2, 1], r[2, 2]),
                sympy.atan2(-r[2, 0], sympy.sqrt(r[0, 0] ** 2 + r[1, 0] ** 2)),
                sympy.atan2(r[1, 0], r[0, 0]))
    r = r.evalf(_DIGITS)
    cosine_pitch = sympy.sqrt(r[0, 0] ** 2 + r[1, 0] ** 2).evalf(_DIGITS)
    pitch = sympy.atan2(-r[2, 0], cosine_pitch).evalf(_DIGITS)
    if abs(cosine_pitch) < 1e-40:
        sign = 1 if pitch > 0 else -1
        roll = sympy.atan2(sign * r[0, 1], r[1, 1]).evalf(_DIGITS)
        return (roll, (sign * sympy.pi / 2).evalf(_DIGITS), sympy.Float(0))
    return (sympy.atan2(r[2, 1], r[2, 2]).evalf(_DIGITS), pitch,
            sympy.atan2(r[1, 0], r[0, 0]).evalf(_DIGITS))


def quaternion_rotation(x, y, z, w) -> sympy.Matrix:
    """The rotation of the unit quaternion (x, y, z, w), 3x3 (Pinocchio's and Eigen's
    coefficient order, scalar last; :func:`numeric_quaternion_rotation` in numpy)."""
    return sympy.Matrix([
        [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
        [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
        [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]])


def numeric_skew(vector) -> np.ndarray:
    """The 3x3 cross-product matrix ``[w]x`` with ``[w]x u = w x u``."""
    x, y, z = vector
    return np.array([[0.0, -z, y], [z, 0.0, -x], [-y, x, 0.0]])


def numeric_vee(matrix) -> np.ndarray:
    """The vector of the skew part of matrices (..., 3, 3): ``w`` with ``[w]x = (A - A^T)/2``
    (the inverse of :func:`numeric_skew` on skew matrices; ``sin(angle) axis`` of a
    rotation), (..., 3)."""
    a = np.asarray(matrix, dtype=float)
    return 0.5 * np.stack([a[..., 2, 1] - a[..., 1, 2], a[..., 0, 2] - a[..., 2, 0],
                           a[..., 1, 0] - a[..., 0, 1]], axis=-1)


def numeric_quaternion_rotation(quaternion) -> np.ndarray:
    """The 3x3 rotation of the unit quaternion ``(x, y, z, w)`` (Pinocchio's and Eigen's
    coefficient order, scalar last)."""
    x, y, z, w = quaternion
    return np.array([
        [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
        [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
        [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]])


def numeric_rotation_quaternion(rotation) -> np.ndarray:
    """The unit quaternion ``(x, y, z, w)`` with ``w >= 0`` of rotations (..., 3, 3), the
    inverse of :func:`numeric_quaternion_rotation`: (..., 4).

    ``4 q q^T`` is a linear function of ``R`` (its diagonal ``1 + 2 R_ii - tr R`` and
    ``1 + tr R``, its off-diagonal entries ``R_ij + R_ji`` and ``R_kj - R_jk``); the row of
    its largest diagonal entry, divided by twice that entry's square root, is ``q``
    (Shepperd's method: no division by a small number at any angle).
    """
    r = np.asarray(rotation, dtype=float)
    trace = r[..., 0, 0] + r[..., 1, 1] + r[..., 2, 2]
    xy, xz, yz = r[..., 0, 1] + r[..., 1, 0], r[..., 0, 2] + r[..., 2, 0], r[..., 1, 2] + r[..., 2, 1]
    wx, wy, wz = r[..., 2, 1] - r[..., 1, 2], r[..., 0, 2] - r[..., 2, 0], r[..., 1, 0] - r[..., 0, 1]
    xx, yy, zz = (1.0 + 2.0 * r[..., i, i] - trace for i in range(3))
    outer = np.stack([np.stack(row, axis=-1) for row in (
        (xx, xy, xz, wx), (xy, yy, yz, wy), (xz, yz, zz, wz), (wx, wy, wz, 1.0 + trace))],
        axis=-2)                                                             # 4 q q^T
    pivot = np.argmax(np.stack([xx, yy, zz, 1.0 + trace], axis=-1), axis=-1)[..., None, None]
    row = np.take_along_axis(outer, pivot, axis=-2)[..., 0, :]
    quaternion = row / (2.0 * np.sqrt(np.take_along_axis(row, pivot[..., 0], axis=-1)))
    return np.where(quaternion[..., 3:] < 0, -quaternion, quaternion)


def numeric_motion_transform(rotation, translation) -> np.ndarray:
    """The 6x6 motion transform of the placement (R, p) of a frame in its parent, rows and
    columns (linear, angular): a twist of the frame in its own coordinates, about its own
    origin, into the parent's, ``[[R, [p]x R], [0, R]]``."""
    return np.block([[rotation, numeric_skew(translation) @ rotation],
                     [np.zeros((3, 3)), rotation]])


def numeric_inverse_motion_transform(rotation, translation) -> np.ndarray:
    """The inverse of :func:`numeric_motion_transform` (a twist in the parent's coordinates
    into the frame's own), ``[[R^T, -R^T [p]x], [0, R^T]]``."""
    transposed = rotation.T
    return np.block([[transposed, -transposed @ numeric_skew(translation)],
                     [np.zeros((3, 3)), transposed]])
