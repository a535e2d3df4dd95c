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


def numeric_rotation_x(angle: float) -> np.ndarray:
    """Rx(angle), 3x3 float64."""
    c, s = np.cos(angle), np.sin(angle)
    return np.array([[1.0, 0, 0], [0, c, -s], [0, s, c]])


def numeric_rotation_z(angle: float) -> np.ndarray:
    """Rz(angle), 3x3 float64."""
    c, s = np.cos(angle), np.sin(angle)
    return np.array([[c, -s, 0], [s, c, 0], [0, 0, 1.0]])


def numeric_transform(rotation=None, translation=(0.0, 0.0, 0.0)) -> np.ndarray:
    """The 4x4 float64 homogeneous transform ``[[rotation, translation], [0, 1]]``."""
    matrix = np.eye(4)
    if rotation is not None:
        matrix[:3, :3] = rotation
    matrix[:3, 3] = translation
    return matrix


def numeric_skew(vector) -> np.ndarray:
    """The 3x3 cross-product matrix ``[w]x`` with ``[w]x u = w x u``."""
    x, y, z = vector
    return np.array([[0.0, -z, y], [z, 0.0, -x], [-y, x, 0.0]])


def numeric_axis_rotation(axis, angle: float) -> np.ndarray:
    """The 3x3 rotation by ``angle`` (rad) about the unit ``axis`` (Rodrigues):
    ``R = I + sin(angle) [a]x + (1 - cos(angle)) [a]x^2``."""
    skew = numeric_skew(axis)
    return np.eye(3) + np.sin(angle) * skew + (1.0 - np.cos(angle)) * (skew @ skew)


def numeric_quaternion_rotation(quaternion) -> np.ndarray:
    """The 3x3 rotation of the unit quaternion ``(x, y, z, w)`` (Pinocchio's and Eigen's
    coefficient order, scalar last)."""
    x, y, z, w = quaternion
    return np.array([
        [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
        [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
        [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]])
