"""Every joint of a robot in one numeric form, ^{i-1}T_i = C_i X_i(q_i) P_i, for the numeric
references (RNEA of general joints, energies, the Pinocchio model).

X_i(q) is a rotation by q about the unit axis a_i, or a translation by q along it, in the
frame after the constant C_i; link i's inertial data are given after the constant P_i.  From
the robot's own fields, with numpy, independently of the symbolic kinematics (which turns
every axis onto z instead):

    standard DH   C = Rz(theta) Tz(d),                   a = z,  P = Tx(a) Rx(alpha)
    modified DH   C = Rx(alpha) Tx(a) Rz(theta) Tz(d),   a = z,  P = I
    general       C = Trans(xyz) Rz(yaw) Ry(pitch) Rx(roll),  a = axis,  P = I

(Rz(q) and Tz(q) commute with Rz(theta) Tz(d), so the DH rows are exactly A_i.)  The
*joint frame* J_i is the frame right after X_i; consecutive joint frames are related by the
constant ^{J_{i-1}}K_i = P_{i-1} C_i (P_0 = the base transform) followed by X_i, and link i's
centre of mass and inertia tensor are moved into J_i once.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import sympy

from ..errors import SymdynError
from ..model.spatial import (numeric_rotation_about, numeric_rotation_x, numeric_rotation_z,
                             numeric_rpy_rotation, numeric_transform, numeric_translation)


def numeric_value(value, what: str) -> float:
    """``value`` (a number or a constant SymPy expression) as a float; ``what`` names it in
    the error for one with free parameters."""
    value = sympy.sympify(value)
    if value.free_symbols:
        raise SymdynError(f"{what} has free parameters {sorted(map(str, value.free_symbols))}; "
                          "pass params= to give them values")
    return float(value)


def _rx(angle):
    return numeric_transform(numeric_rotation_x(angle))


def _rz(angle):
    return numeric_transform(numeric_rotation_z(angle))


def origin_matrix(origin) -> np.ndarray:
    """Trans(xyz) Rz(yaw) Ry(pitch) Rx(roll) of a :class:`symdyn.model.joints.Origin`, 4x4."""
    if origin is None:
        return np.eye(4)
    x, y, z = (numeric_value(v, "origin xyz") for v in origin.xyz)
    roll, pitch, yaw = (numeric_value(v, "origin rpy") for v in origin.rpy)
    return numeric_transform(numeric_rpy_rotation(roll, pitch, yaw), (x, y, z))


@dataclass(frozen=True)
class JointFrames:
    """The numeric joint form of a robot (n joints).

    Attributes
    ----------
    before, after : ndarray, (n, 4, 4)
        C_i and P_i.
    constant : ndarray, (n, 4, 4)
        K_i = P_{i-1} C_i with P_0 the base transform: joint frame J_{i-1} to the frame in
        which X_i acts.
    axis : ndarray, (n, 3)
        Unit joint axes a_i.
    prismatic : ndarray, (n,) bool
    mass : ndarray, (n,)
    com : ndarray, (n, 3)
        Centres of mass in the joint frames J_i, m.
    inertia : ndarray, (n, 3, 3)
        Inertia tensors about the centres of mass, J_i axes, kg m^2.
    tool : ndarray, (4, 4)
        The tool frame in the last link's frame.
    """

    before: np.ndarray
    after: np.ndarray
    constant: np.ndarray
    axis: np.ndarray
    prismatic: np.ndarray
    mass: np.ndarray
    com: np.ndarray
    inertia: np.ndarray
    tool: np.ndarray

    def motion(self, i: int, q: float) -> np.ndarray:
        """X_i(q), 4x4."""
        if self.prismatic[i]:
            return numeric_transform(None, self.axis[i] * q)
        return numeric_transform(numeric_rotation_about(self.axis[i], q))

    def joint_poses(self, q) -> list:
        """World poses of the joint frames J_1 .. J_n (each 4x4)."""
        poses, pose = [], np.eye(4)
        for i in range(len(q)):
            pose = pose @ self.constant[i] @ self.motion(i, q[i])
            poses.append(pose)
        return poses


def joint_frames(robot) -> JointFrames:
    """The :class:`JointFrames` of a robot with numeric parameters."""
    before, after, axes = [], [], []
    for link in robot.links:
        theta, d = numeric_value(link.theta, "theta"), numeric_value(link.d, "d")
        a, alpha = numeric_value(link.a, "a"), numeric_value(link.alpha, "alpha")
        if link.is_general:
            before.append(origin_matrix(link.origin))
            after.append(np.eye(4))
        elif robot.convention == "modified":
            before.append(_rx(alpha) @ numeric_translation(x=a) @ _rz(theta)
                          @ numeric_translation(z=d))
            after.append(np.eye(4))
        else:
            before.append(_rz(theta) @ numeric_translation(z=d))
            after.append(numeric_translation(x=a) @ _rx(alpha))
        axes.append([numeric_value(v, "axis") for v in link.axis])
    previous = [origin_matrix(robot.base)] + after[:-1]
    constant = [p @ c for p, c in zip(previous, before)]
    masses, coms, inertias = [], [], []
    for link, moved in zip(robot.links, after):
        rotation, offset = moved[:3, :3], moved[:3, 3]
        com = np.array([numeric_value(c, "com") for c in link.com])
        tensor = np.array(link.inertia_matrix.tolist(), dtype=float)
        masses.append(numeric_value(link.mass, "mass"))
        coms.append(rotation @ com + offset)
        inertias.append(rotation @ tensor @ rotation.T)
    axis = np.array(axes, dtype=float)
    axis /= np.linalg.norm(axis, axis=1)[:, None]
    return JointFrames(before=np.array(before), after=np.array(after),
                       constant=np.array(constant), axis=axis,
                       prismatic=np.array([not link.is_revolute for link in robot.links]),
                       mass=np.array(masses), com=np.array(coms), inertia=np.array(inertias),
                       tool=origin_matrix(robot.tool))
