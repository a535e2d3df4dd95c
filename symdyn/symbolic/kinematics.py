"""Forward kinematics of a DH chain and the Jacobians of each link's centre of mass.

Standard DH (Spong, Corke):   ^{i-1}A_i = Rz(theta_i) Tz(d_i) Tx(a_i) Rx(alpha_i),
joint i moves about z of frame i-1.
Modified DH (Craig):          ^{i-1}A_i = Rx(alpha_{i-1}) Tx(a_{i-1}) Rz(theta_i) Tz(d_i),
joint i moves about z of frame i.

General joint frame (URDF):   ^{i-1}A_i = O_i X_i(q_i) = (O_i A_i) Z_i(q_i) A_i^T,
a rotation about (translation along) the unit axis a_i after the fixed origin O_i, with the
alignment A_i e_z = a_i (:mod:`symdyn.model.joints`).

All three are written as ``A_i = F_i Z_i(q_i) P_i`` with a fixed part F_i before the joint,
the joint motion Z_i = Rz(theta_i + q_i) Tz(d_i) (revolute) or Rz(theta_i) Tz(d_i + q_i)
(prismatic; theta = d = 0 for a general joint), and a fixed part P_i after it.  A base
transform (the robot's mounting in the world frame of gravity) is folded into F_1.  The *joint frame* ^0B_i = ^0T_{i-1} F_i has the
joint axis as its z axis; for the standard convention it is frame i-1, for the modified one
it coincides with frame i up to a translation along and rotation about that axis.
"""
from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import sympy

from ..model.joints import alignment
from ..model.mimic import coupling
from ..model.robot import MODIFIED, Robot
from ..model.spatial import rotation_x, rotation_z, transform, translation
from ..errors import SymdynError
from .products import matrix_product


def _turn_x(angle) -> sympy.Matrix:
    return transform(rotation_x(angle))


def _turn_z(angle) -> sympy.Matrix:
    return transform(rotation_z(angle))


def joint_generator(link) -> sympy.Matrix:
    """Q_i with dZ_i/dq_i = Q_i Z_i: rotation about z (revolute) or translation along z."""
    generator = sympy.zeros(4, 4)
    if link.is_revolute:
        generator[0, 1], generator[1, 0] = -1, 1
    else:
        generator[2, 3] = 1
    return generator


@dataclass(frozen=True)
class ChainKinematics:
    """The transforms of a chain at symbolic joint positions q (all 4x4 SymPy matrices).

    Attributes
    ----------
    local : list
        ``local[i-1]`` = ^{i-1}A_i.
    fixed_before, motion, fixed_after : list
        F_i, Z_i(q_i), P_i with A_i = F_i Z_i P_i.
    link_frames : list
        ``link_frames[i]`` = ^0T_i for i = 0..n (``link_frames[0]`` is the identity).
    joint_frames : list
        ``joint_frames[i-1]`` = ^0B_i = ^0T_{i-1} F_i, whose z axis is joint i's axis.
    """

    local: list
    fixed_before: list
    motion: list
    fixed_after: list
    link_frames: list
    joint_frames: list


def independent_chain(robot: Robot, q) -> tuple:
    """``(robot, q)`` with mimic joints resolved: a robot with mimic joints and its n
    coordinates become the chain with every joint independent at q_full = G q + b
    (:mod:`symdyn.model.mimic`); any other robot (or full-length q) comes back as given."""
    coupled = coupling(robot)
    q = list(q)
    if coupled is None or len(q) != robot.dof:
        return robot, q
    return coupled.full, coupled.positions(q)


def chain_kinematics(robot: Robot, q) -> ChainKinematics:
    """Build all transforms of ``robot`` at joint positions ``q`` (symbols or numbers); a
    robot with mimic joints at its coordinates gives the transforms of every link
    (:func:`independent_chain`).

    The transforms of one robot at one ``q`` are built once (a derivation and the programs
    of its functions ask for them four times); each call gets its own copies of the
    matrices, so a caller that changes one changes nothing the next caller sees."""
    robot, q = independent_chain(robot, q)
    q = tuple(q)
    try:
        built = _built_chain(robot, q)
    except TypeError:                     # an unhashable position: built without the memo
        built = _built_chain.__wrapped__(robot, q)
    return ChainKinematics(*([matrix.copy() for matrix in part] for part in built))


@lru_cache(maxsize=32)
def _built_chain(robot: Robot, q: tuple) -> tuple:
    """The six lists of :class:`ChainKinematics` (shared: copied by the caller)."""
    fixed_before, motion, fixed_after, local = [], [], [], []
    for link, angle in zip(robot.links, q):
        if link.is_revolute:
            joint_motion = matrix_product(_turn_z(link.theta + angle), translation(z=link.d))
        else:
            joint_motion = matrix_product(_turn_z(link.theta), translation(z=link.d + angle))
        if link.is_general:
            aligned = transform(alignment(link.axis))
            before = matrix_product(link.origin.matrix, aligned)
            after = aligned.T
        elif robot.convention == MODIFIED:
            before = matrix_product(_turn_x(link.alpha), translation(x=link.a))
            after = sympy.eye(4)
        else:
            before = sympy.eye(4)
            after = matrix_product(translation(x=link.a), _turn_x(link.alpha))
        if not fixed_before and robot.base is not None:
            before = matrix_product(robot.base.matrix, before)
        fixed_before.append(before)
        motion.append(joint_motion)
        fixed_after.append(after)
        local.append(matrix_product(before, joint_motion, after))
    link_frames = [sympy.eye(4)]
    joint_frames = []
    for i in range(robot.dof):
        joint_frames.append(matrix_product(link_frames[-1], fixed_before[i]))
        link_frames.append(matrix_product(link_frames[-1], local[i]))
    return local, fixed_before, motion, fixed_after, link_frames, joint_frames


def forward_kinematics(robot: Robot, q) -> sympy.Matrix:
    """The pose of the tool frame in the world frame (4x4): ^0T_n times the robot's tool
    transform (the last link frame when it has none), base transform included."""
    robot, q = independent_chain(robot, q)
    pose = chain_kinematics(robot, q).link_frames[-1]
    return pose if robot.tool is None else pose * robot.tool.matrix


def frame_pose(robot: Robot, q, name: str) -> sympy.Matrix:
    """The world pose (4x4) of the named frame ``name`` of ``robot.frames`` (or ``"tool"``,
    the fk frame, unless a named frame is called so) at joint positions ``q``."""
    robot, q = independent_chain(robot, q)
    for frame in robot.frames:
        if frame.name == name:
            chain = chain_kinematics(robot, list(q)[:frame.link] + [0] * (robot.dof
                                                                          - frame.link))
            parent = chain.link_frames[frame.link]
            if frame.link == 0 and robot.base is not None:
                parent = robot.base.matrix
            return parent * frame.origin.matrix
    if name == "tool":
        return forward_kinematics(robot, q)
    raise SymdynError(f"{robot.name} has no frame {name!r} (frames: "
                      f"{', '.join(robot.frame_names) or 'none'}, tool)")


def centre_of_mass_positions(robot: Robot, chain: ChainKinematics) -> list:
    """World positions p_ck = ^0T_k rbar_k of each link's COM, each a 3x1 matrix."""
    positions = []
    for k, link in enumerate(robot.links):
        homogeneous = matrix_product(chain.link_frames[k + 1], sympy.Matrix([*link.com, 1]))
        positions.append(homogeneous[:3, 0])
    return positions


def centre_of_mass_jacobians(robot: Robot, chain: ChainKinematics) -> list:
    """Geometric Jacobians of each link's COM: ``[(A_k, B_k), ...]``, each 3 x n.

    v_ck = A_k dq and omega_k = B_k dq, with columns j <= k:
    revolute j:  A_k[:, j] = z_j x (p_ck - o_j),  B_k[:, j] = z_j;
    prismatic j: A_k[:, j] = z_j,                 B_k[:, j] = 0,
    where z_j, o_j are the axis and origin of joint frame ^0B_j.
    """
    n = robot.dof
    positions = centre_of_mass_positions(robot, chain)
    jacobians = []
    for k in range(n):
        linear = sympy.zeros(3, n)
        angular = sympy.zeros(3, n)
        for j in range(k + 1):
            axis = chain.joint_frames[j][:3, 2]
            origin = chain.joint_frames[j][:3, 3]
            if robot.links[j].is_revolute:
                linear[:, j] = axis.cross(positions[k] - origin)
                angular[:, j] = axis
            else:
                linear[:, j] = axis
        jacobians.append((linear, angular))
    return jacobians
